/* core/light_fit.c -- fitting gradation lights to equirectangular maps (least squares over the pixels'
 * footprints, non-negative), refining their meshes by longest-edge bisection where the fit is worst, and
 * rendering lights back to maps (include/ltcir/light_fit.h). */
#include <math.h>
#include <string.h>

#include "ltcir/light_fit.h"
#include "ltcir/texture.h"
#include "vec.h"
#include "internal.h"

#define FIT_TRI_GRAIN 16u /* triangles per task of the fit's passes */
#define FIT_ROW_GRAIN 2u  /* pixel rows per task of the export */
#define FIT_NSUM 17       /* per-triangle sums: 6 of w_k w_l, 9 of m_ch w_k, weight, |m|^2 */

/* ---- the sample grid ------------------------------------------------------------------------------- */

/* A map of W x H pixels cut into rows = H s sub-rows and cols = W s sub-columns; sample (r, c) is the centre of
 * its sub-cell: elevation (0.5 - (r + 0.5) / rows) pi, azimuth (0.5 - (c + 0.5) / cols) 2 pi (texture.h's
 * mapping), weight the sub-cell's solid angle (2 pi / cols) 2 cos(elevation) sin(pi / (2 rows)), which is
 * (2 pi / cols)(sin top - sin bottom) written without the cancellation. */
typedef struct grid {
    uint32_t W, H, s, rows, cols;
    float *se, *ce, *wr; /* per sub-row: sin, cos of the elevation, weight */
    float *cp, *sp;      /* per sub-column: cos, sin of the azimuth */
} grid;

static void grid_fill(grid *g)
{
    uint32_t r, c;
    float half = sinf(0.5f * LTC__PI_F / (float)g->rows), dphi = 2.0f * LTC__PI_F / (float)g->cols;
    for (r = 0; r < g->rows; r++) {
        float el = (0.5f - ((float)r + 0.5f) / (float)g->rows) * LTC__PI_F;
        g->se[r] = sinf(el);
        g->ce[r] = cosf(el);
        g->wr[r] = dphi * 2.0f * g->ce[r] * half;
    }
    for (c = 0; c < g->cols; c++) {
        float phi = (0.5f - ((float)c + 0.5f) / (float)g->cols) * 2.0f * LTC__PI_F;
        g->cp[c] = cosf(phi);
        g->sp[c] = sinf(phi);
    }
}

/* ---- one triangle on the grid ---------------------------------------------------------------------- */

/* A triangle's edge normals, a box of sub-rows and sub-columns holding every sample it contains, and four
 * coefficients per vertex (the fit: vertex k's weight w_k(u) = f[k][0] + f[k][1..3] . u) or per channel (the
 * export: the channel's radiance). */
typedef struct tri_raster {
    float n[3][3];
    float f[3][4];
    float omega;            /* solid angle */
    int32_t r0, r1, c0, c1; /* sub-rows r0..r1; sub-columns c0..c1, c0 in [0, cols), c1 < c0 + cols (wraps) */
    uint32_t tie;           /* bit k: edge k owns the samples exactly on it */
} tri_raster;

/* 1 when the first non-zero component of n is positive: of two triangles sharing an edge (normals n and -n,
 * bit for bit) exactly one takes the samples on it */
static uint32_t lex_positive(const float n[3])
{
    if (n[0] != 0.0f)
        return n[0] > 0.0f;
    if (n[1] != 0.0f)
        return n[1] > 0.0f;
    return n[2] > 0.0f;
}

static float clampf(float x, float lo, float hi) { return x < lo ? lo : x > hi ? hi : x; }

/* x - round(x), in [-0.5, 0.5] */
static float wrap_half(float x) { return x - floorf(x + 0.5f); }

/* Edge normals from the vertices as given (their bits decide ownership); the box from their unit copies u. */
static void raster_setup(tri_raster *tr, const float v[3][3], uint32_t rows, uint32_t cols)
{
    float u[3][3], zmax = -1.0f, zmin = 1.0f, el_hi, el_lo, lon[3];
    int k, north = 1, south = 1;
    tr->tie = 0;
    for (k = 0; k < 3; k++) {
        ltc__cross3(v[k], v[(k + 1) % 3], tr->n[k]);
        tr->tie |= lex_positive(tr->n[k]) << k;
        north &= tr->n[k][2] >= 0.0f;
        south &= tr->n[k][2] <= 0.0f;
        u[k][0] = u[k][1] = 0.0f, u[k][2] = 1.0f;
        ltc__normalize3(v[k], u[k]);
    }
    for (k = 0; k < 3; k++) {
        const float *a = u[k], *b = u[(k + 1) % 3], *n = tr->n[k];
        float l2 = ltc__dot3(n, n), p[3], na[3], bn[3], pa, pb, pz;
        zmax = u[k][2] > zmax ? u[k][2] : zmax;
        zmin = u[k][2] < zmin ? u[k][2] : zmin;
        if (!(l2 > 0.0f))
            continue;
        /* the highest point of the edge's great circle, z - (z.n) n / |n|^2, and its height; on the arc a -> b
         * when it is on the positive side of both n x a and b x n (its antipode is the lowest) */
        p[0] = -n[2] * n[0] / l2, p[1] = -n[2] * n[1] / l2, p[2] = 1.0f - n[2] * n[2] / l2;
        pz = sqrtf(clampf(p[2], 0.0f, 1.0f));
        ltc__cross3(n, a, na);
        ltc__cross3(b, n, bn);
        pa = ltc__dot3(p, na), pb = ltc__dot3(p, bn);
        if (pa >= 0.0f && pb >= 0.0f)
            zmax = pz > zmax ? pz : zmax;
        if (pa <= 0.0f && pb <= 0.0f)
            zmin = -pz < zmin ? -pz : zmin;
    }
    if (north)
        zmax = 1.0f;
    if (south)
        zmin = -1.0f;
    /* margins for rounding (near a pole asin amplifies the error in z) and one sub-row either side */
    el_hi = asinf(clampf(zmax + 1e-6f, -1.0f, 1.0f)) + 1e-5f;
    el_lo = asinf(clampf(zmin - 1e-6f, -1.0f, 1.0f)) - 1e-5f;
    {
        float r0 = floorf((0.5f - el_hi / LTC__PI_F) * (float)rows - 0.5f) - 1.0f;
        float r1 = ceilf((0.5f - el_lo / LTC__PI_F) * (float)rows - 0.5f) + 1.0f;
        tr->r0 = (int32_t)clampf(r0, 0.0f, (float)rows - 1.0f);
        tr->r1 = (int32_t)clampf(r1, 0.0f, (float)rows - 1.0f);
    }
    tr->c0 = 0, tr->c1 = (int32_t)cols - 1;
    if (north || south)
        return;
    /* Longitude is monotonic along an arc through no pole, so a triangle without a pole spans the longitudes
     * of its vertices, lifted along its edges (each the short way round); lifting all the way round must come
     * back (else a pole is inside, or rounding says so: all columns). */
    for (k = 0; k < 3; k++)
        lon[k] = 0.5f - atan2f(u[k][1], u[k][0]) / (2.0f * LTC__PI_F);
    {
        float d1 = wrap_half(lon[1] - lon[0]), d2 = wrap_half(lon[2] - lon[1]), d3 = wrap_half(lon[0] - lon[2]);
        float lo = 0.0f, hi = 0.0f, c0, c1;
        if (fabsf(d1 + d2 + d3) > 0.25f)
            return;
        lo = d1 < lo ? d1 : lo, hi = d1 > hi ? d1 : hi;
        lo = d1 + d2 < lo ? d1 + d2 : lo, hi = d1 + d2 > hi ? d1 + d2 : hi;
        c0 = floorf((lon[0] + lo - 1e-4f) * (float)cols - 0.5f) - 1.0f;
        c1 = ceilf((lon[0] + hi + 1e-4f) * (float)cols - 0.5f) + 1.0f;
        if (!(c1 - c0 + 1.0f < (float)cols))
            return;
        {
            long a = (long)c0, b = (long)c1, n = (long)cols;
            long q = a >= 0 ? a / n : -((-a + n - 1) / n);
            tr->c0 = (int32_t)(a - q * n);
            tr->c1 = (int32_t)(b - q * n);
        }
    }
}

/* The per-row form of the edge tests and of four coefficients: x . (ce cp, ce sp, se) = P + Q cp + R sp. Two
 * triangles sharing an edge get exactly negated edge coefficients, so each sample near it passes one test. */
typedef struct row_coef {
    float a[3], b[3], c[3]; /* edge k: a cp + b sp + c */
    float p[3], q[3], r[3]; /* coefficient set k: p + q cp + r sp */
} row_coef;

static void row_setup(const tri_raster *tr, float ce, float se, row_coef *rc)
{
    int k;
    for (k = 0; k < 3; k++) {
        rc->a[k] = tr->n[k][0] * ce;
        rc->b[k] = tr->n[k][1] * ce;
        rc->c[k] = tr->n[k][2] * se;
        rc->p[k] = tr->f[k][0] + tr->f[k][3] * se;
        rc->q[k] = tr->f[k][1] * ce;
        rc->r[k] = tr->f[k][2] * ce;
    }
}

static inline int row_owns(const row_coef *rc, uint32_t tie, float cp, float sp)
{
    float s0 = rc->a[0] * cp + rc->b[0] * sp + rc->c[0];
    float s1 = rc->a[1] * cp + rc->b[1] * sp + rc->c[1];
    float s2 = rc->a[2] * cp + rc->b[2] * sp + rc->c[2];
    return (s0 > 0.0f || (s0 == 0.0f && (tie & 1u))) && (s1 > 0.0f || (s1 == 0.0f && (tie & 2u))) &&
           (s2 > 0.0f || (s2 == 0.0f && (tie & 4u)));
}

/* compensated summation: per-row partial sums are added to a triangle's totals with Kahan's correction */
static void kahan_add(float *s, float *c, float x)
{
    float y = x - *c, t = *s + y;
    *c = (t - *s) - y;
    *s = t;
}

/* ---- sizes ----------------------------------------------------------------------------------------- */

static size_t cost_add(size_t off, size_t count, size_t size)
{
    size_t c;
    if (off == SIZE_MAX || (size && count > SIZE_MAX / size))
        return SIZE_MAX;
    c = ltc_arena_cost(off, count * size, 0);
    if (c == SIZE_MAX || c > SIZE_MAX - off)
        return SIZE_MAX;
    return off + c;
}

unsigned ltc_light_fit_default_subsamples(uint32_t width) { return width <= 512u ? 4u : width <= 1024u ? 2u : 1u; }

/* the grid of a W x H map with s sub-samples (0: the default); 0 when the sizes are out of range */
static int grid_dims(uint32_t W, uint32_t H, unsigned s, grid *g)
{
    memset(g, 0, sizeof *g);
    if (s == 0)
        s = ltc_light_fit_default_subsamples(W);
    if (W == 0 || H == 0 || s > LTC_LIGHT_FIT_MAX_SUBSAMPLES || W > LTC_LIGHT_FIT_MAX_GRID / s ||
        H > LTC_LIGHT_FIT_MAX_GRID / s)
        return 0;
    g->W = W, g->H = H, g->s = s, g->rows = H * s, g->cols = W * s;
    return 1;
}

static size_t grid_bytes(size_t off, const grid *g)
{
    off = cost_add(off, g->rows, sizeof(float));
    off = cost_add(off, g->rows, sizeof(float));
    off = cost_add(off, g->rows, sizeof(float));
    off = cost_add(off, g->cols, sizeof(float));
    return cost_add(off, g->cols, sizeof(float));
}

static ltc_status grid_alloc(grid *g, ltc_arena *a)
{
    ltc_status st = ltc_arena_alloc_array(a, g->rows, sizeof(float), 0, (void **)&g->se);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(a, g->rows, sizeof(float), 0, (void **)&g->ce);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(a, g->rows, sizeof(float), 0, (void **)&g->wr);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(a, g->cols, sizeof(float), 0, (void **)&g->cp);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(a, g->cols, sizeof(float), 0, (void **)&g->sp);
    if (st == LTC_OK)
        grid_fill(g);
    return st;
}

/* ---- the fit's workspace ----------------------------------------------------------------------------- */

typedef struct tri_sums {
    float sum[FIT_NSUM]; /* w_k w_l (00 01 02 11 12 22), m_ch w_k (ch major), weight, |m|^2 */
    float e;             /* residual energy after the solve */
    uint32_t n;          /* samples */
} tri_sums;

/* Arrays sized for vcap vertices and tcap triangles, so one workspace serves every round of a refinement. The
 * normal matrix keeps its diagonal apart and its off-diagonal entries in compressed rows (at most 2 per
 * incident triangle corner, 6 per triangle in all). */
typedef struct fit_ws {
    uint32_t vcap, tcap;
    grid g;
    tri_raster *tri;
    tri_sums *sums;
    uint32_t *vstart, *vtri;       /* triangles incident to each vertex */
    uint32_t *rowptr, *col;        /* off-diagonal structure */
    float *val, *diag, *b, *x;     /* matrix values, right-hand sides and solution (3 per vertex) */
} fit_ws;

static size_t ws_bytes(size_t off, const grid *g, uint32_t vcap, uint32_t tcap)
{
    off = grid_bytes(off, g);
    off = cost_add(off, tcap, sizeof(tri_raster));
    off = cost_add(off, tcap, sizeof(tri_sums));
    off = cost_add(off, (size_t)vcap + 1u, sizeof(uint32_t));
    off = cost_add(off, (size_t)tcap * 3u, sizeof(uint32_t));
    off = cost_add(off, (size_t)vcap + 1u, sizeof(uint32_t));
    off = cost_add(off, (size_t)tcap * 6u, sizeof(uint32_t));
    off = cost_add(off, (size_t)tcap * 6u, sizeof(float));
    off = cost_add(off, vcap, sizeof(float));
    off = cost_add(off, (size_t)vcap * 3u, sizeof(float));
    return cost_add(off, (size_t)vcap * 3u, sizeof(float));
}

static ltc_status ws_alloc(fit_ws *ws, const grid *g, uint32_t vcap, uint32_t tcap, ltc_arena *a)
{
    ltc_status st;
    ws->vcap = vcap, ws->tcap = tcap, ws->g = *g;
    st = grid_alloc(&ws->g, a);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(a, tcap, sizeof(tri_raster), 0, (void **)&ws->tri);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(a, tcap, sizeof(tri_sums), 0, (void **)&ws->sums);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(a, (size_t)vcap + 1u, sizeof(uint32_t), 0, (void **)&ws->vstart);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(a, (size_t)tcap * 3u, sizeof(uint32_t), 0, (void **)&ws->vtri);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(a, (size_t)vcap + 1u, sizeof(uint32_t), 0, (void **)&ws->rowptr);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(a, (size_t)tcap * 6u, sizeof(uint32_t), 0, (void **)&ws->col);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(a, (size_t)tcap * 6u, sizeof(float), 0, (void **)&ws->val);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(a, vcap, sizeof(float), 0, (void **)&ws->diag);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(a, (size_t)vcap * 3u, sizeof(float), 0, (void **)&ws->b);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(a, (size_t)vcap * 3u, sizeof(float), 0, (void **)&ws->x);
    return st;
}

size_t ltc_light_fit_bytes(uint32_t width, uint32_t height, unsigned subsamples, uint32_t vertex_count,
                           uint32_t triangle_count)
{
    grid g;
    if (!grid_dims(width, height, subsamples, &g))
        return SIZE_MAX;
    return ws_bytes(0, &g, vertex_count, triangle_count);
}

/* ---- checks ---------------------------------------------------------------------------------------- */

void ltc_light_fit_options_init(ltc_light_fit_options *opt)
{
    if (!opt)
        return;
    opt->subsamples = 0;
    opt->smoothness = 1e-6f;
    opt->tolerance = 1e-6f;
    opt->max_sweeps = 2000;
    opt->warm_start = 0;
}

static ltc_status check_options(const ltc_light_fit_options *o, ltc_error *err)
{
    if (o->subsamples > LTC_LIGHT_FIT_MAX_SUBSAMPLES)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "light fit: subsamples %u outside 0..%u", o->subsamples,
                             LTC_LIGHT_FIT_MAX_SUBSAMPLES);
    if (!(o->smoothness >= 0.0f) || o->smoothness - o->smoothness != 0.0f)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "light fit: smoothness %g is not a finite value >= 0",
                             (double)o->smoothness);
    if (!(o->tolerance > 0.0f) || o->tolerance - o->tolerance != 0.0f)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "light fit: tolerance %g is not a finite value > 0",
                             (double)o->tolerance);
    if (o->max_sweeps < 1u)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "light fit: max_sweeps is 0");
    return LTC_OK;
}

/* an equirectangular map with finite samples (ltc_equirect_check names the first bad pixel); `what` names the
 * map in messages */
static ltc_status check_map(const ltc_image *map, const char *what, ltc_error *err)
{
    ltc_error e1;
    ltc_error_clear(&e1);
    if (!map)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "%s: NULL map", what);
    if (ltc_equirect_check(map, &e1) != LTC_OK)
        return ltc_error_set(err, e1.status, "%s: %s", what, e1.message);
    return LTC_OK;
}

static ltc_status check_light(const ltc_light *l, ltc_error *err)
{
    uint32_t i, t;
    if (!l->direction || !l->radiance || !l->triangles)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "light fit: the light is not allocated");
    if (l->triangle_count == 0 || l->vertex_count > l->vertex_capacity || l->triangle_count > l->triangle_capacity)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "light fit: %u vertices, %u triangles (capacities %u, %u)",
                             (unsigned)l->vertex_count, (unsigned)l->triangle_count, (unsigned)l->vertex_capacity,
                             (unsigned)l->triangle_capacity);
    for (i = 0; i < l->vertex_count; i++)
        if (!ltc__finite3(&l->direction[3 * i]))
            return ltc_error_set(err, LTC_ERR_NOT_FINITE, "light fit: vertex %u direction is not finite", (unsigned)i);
    for (t = 0; t < l->triangle_count; t++) {
        const uint32_t *v = &l->triangles[3 * t];
        if (v[0] >= l->vertex_count || v[1] >= l->vertex_count || v[2] >= l->vertex_count)
            return ltc_error_set(err, LTC_ERR_INVALID_ARG,
                                 "light fit: triangle %u has a vertex index out of range (%u vertices)",
                                 (unsigned)t, (unsigned)l->vertex_count);
    }
    return LTC_OK;
}

/* ---- the fit ----------------------------------------------------------------------------------------- */

typedef struct fit_job {
    const fit_ws *ws;
    const ltc_light *light;
    const ltc_image *map;
} fit_job;

/* sums of one triangle's samples: per row in plain float, then into the totals with compensation */
static void tri_moments(const fit_job *j, uint32_t t)
{
    const tri_raster *tr = &j->ws->tri[t];
    const grid *g = &j->ws->g;
    const uint32_t C = j->map->channels, s = g->s, cols = g->cols;
    float tot[FIT_NSUM], cmp[FIT_NSUM];
    uint32_t n = 0;
    int32_t r, cc;
    int k;
    memset(tot, 0, sizeof tot);
    memset(cmp, 0, sizeof cmp);
    for (r = tr->r0; r <= tr->r1; r++) {
        float part[FIT_NSUM], wr = g->wr[r];
        const float *prow = j->map->data + (size_t)((uint32_t)r / s) * j->map->width * C;
        row_coef rc;
        uint32_t nrow = 0;
        row_setup(tr, g->ce[r], g->se[r], &rc);
        memset(part, 0, sizeof part);
        for (cc = tr->c0; cc <= tr->c1; cc++) {
            uint32_t c = (uint32_t)cc >= cols ? (uint32_t)cc - cols : (uint32_t)cc;
            float cp = g->cp[c], sp = g->sp[c], w0, w1, w2, x0, x1, x2;
            const float *m;
            if (!row_owns(&rc, tr->tie, cp, sp))
                continue;
            w0 = rc.p[0] + rc.q[0] * cp + rc.r[0] * sp;
            w1 = rc.p[1] + rc.q[1] * cp + rc.r[1] * sp;
            w2 = rc.p[2] + rc.q[2] * cp + rc.r[2] * sp;
            x0 = wr * w0, x1 = wr * w1, x2 = wr * w2;
            m = prow + (size_t)(c / s) * C;
            part[0] += x0 * w0, part[1] += x0 * w1, part[2] += x0 * w2;
            part[3] += x1 * w1, part[4] += x1 * w2, part[5] += x2 * w2;
            for (k = 0; k < 3; k++) {
                part[6 + 3 * k] += m[k] * x0;
                part[7 + 3 * k] += m[k] * x1;
                part[8 + 3 * k] += m[k] * x2;
            }
            part[16] += wr * (m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
            nrow++;
        }
        if (!nrow)
            continue;
        part[15] = wr * (float)nrow;
        for (k = 0; k < FIT_NSUM; k++)
            kahan_add(&tot[k], &cmp[k], part[k]);
        n += nrow;
    }
    memcpy(j->ws->sums[t].sum, tot, sizeof tot);
    j->ws->sums[t].n = n;
}

/* the residual energy of one triangle under the solution ws->x */
static void tri_residual(const fit_job *j, uint32_t t)
{
    const fit_ws *ws = j->ws;
    const grid *g = &ws->g;
    const uint32_t C = j->map->channels, s = g->s, cols = g->cols;
    const uint32_t *vi = &j->light->triangles[3 * t];
    tri_raster L = ws->tri[t]; /* the same edges; f becomes the fitted radiance per channel */
    float tot = 0.0f, cmp = 0.0f;
    int32_t r, cc;
    int k, ch, a;
    for (ch = 0; ch < 3; ch++)
        for (a = 0; a < 4; a++) {
            float v = 0.0f;
            for (k = 0; k < 3; k++)
                v += ws->x[3 * vi[k] + (uint32_t)ch] * ws->tri[t].f[k][a];
            L.f[ch][a] = v;
        }
    for (r = L.r0; r <= L.r1; r++) {
        float part = 0.0f, wr = g->wr[r];
        const float *prow = j->map->data + (size_t)((uint32_t)r / s) * j->map->width * C;
        row_coef rc;
        row_setup(&L, g->ce[r], g->se[r], &rc);
        for (cc = L.c0; cc <= L.c1; cc++) {
            uint32_t c = (uint32_t)cc >= cols ? (uint32_t)cc - cols : (uint32_t)cc;
            float cp = g->cp[c], sp = g->sp[c], d0, d1, d2;
            const float *m;
            if (!row_owns(&rc, L.tie, cp, sp))
                continue;
            m = prow + (size_t)(c / s) * C;
            d0 = rc.p[0] + rc.q[0] * cp + rc.r[0] * sp - m[0];
            d1 = rc.p[1] + rc.q[1] * cp + rc.r[1] * sp - m[1];
            d2 = rc.p[2] + rc.q[2] * cp + rc.r[2] * sp - m[2];
            part += d0 * d0 + d1 * d1 + d2 * d2;
        }
        kahan_add(&tot, &cmp, wr * part);
    }
    ws->sums[t].e = tot;
}

static void moments_task(void *arg, size_t task, unsigned worker)
{
    const fit_job *j = (const fit_job *)arg;
    size_t b, e, t;
    (void)worker;
    ltc_partition_range(j->light->triangle_count, FIT_TRI_GRAIN, task, &b, &e);
    for (t = b; t < e; t++)
        tri_moments(j, (uint32_t)t);
}

static void residual_task(void *arg, size_t task, unsigned worker)
{
    const fit_job *j = (const fit_job *)arg;
    size_t b, e, t;
    (void)worker;
    ltc_partition_range(j->light->triangle_count, FIT_TRI_GRAIN, task, &b, &e);
    for (t = b; t < e; t++)
        tri_residual(j, (uint32_t)t);
}

/* the triangles incident to each vertex (counting sort, ascending triangle order) */
static void build_incidence(fit_ws *ws, const ltc_light *l)
{
    uint32_t V = l->vertex_count, T = l->triangle_count, i, t;
    memset(ws->vstart, 0, ((size_t)V + 1u) * sizeof(uint32_t));
    for (t = 0; t < 3u * T; t++)
        ws->vstart[l->triangles[t] + 1u]++;
    for (i = 0; i < V; i++)
        ws->vstart[i + 1] += ws->vstart[i];
    for (t = 0; t < 3u * T; t++)
        ws->vtri[ws->vstart[l->triangles[t]]++] = t / 3u;
    for (i = V; i > 0; i--)
        ws->vstart[i] = ws->vstart[i - 1];
    ws->vstart[0] = 0;
}

/* off-diagonal structure: each vertex's neighbours through its triangles, ascending */
static void build_structure(fit_ws *ws, const ltc_light *l)
{
    uint32_t V = l->vertex_count, i, q, pos = 0;
    for (i = 0; i < V; i++) {
        uint32_t begin = pos, n = 0, a, b;
        ws->rowptr[i] = begin;
        for (q = ws->vstart[i]; q < ws->vstart[i + 1]; q++) {
            const uint32_t *tv = &l->triangles[3 * ws->vtri[q]];
            int k;
            for (k = 0; k < 3; k++)
                if (tv[k] != i)
                    ws->col[begin + n++] = tv[k];
        }
        for (a = 1; a < n; a++) { /* insertion sort, then drop repeats */
            uint32_t x = ws->col[begin + a];
            for (b = a; b > 0 && ws->col[begin + b - 1] > x; b--)
                ws->col[begin + b] = ws->col[begin + b - 1];
            ws->col[begin + b] = x;
        }
        for (a = 0; a < n; a++)
            if (a == 0 || ws->col[begin + a] != ws->col[pos - 1])
                ws->col[pos++] = ws->col[begin + a];
    }
    ws->rowptr[V] = pos;
}

static float *entry(fit_ws *ws, uint32_t i, uint32_t j)
{
    uint32_t q;
    for (q = ws->rowptr[i]; q < ws->rowptr[i + 1]; q++)
        if (ws->col[q] == j)
            return &ws->val[q];
    return NULL; /* not reached: j shares a triangle with i */
}

static void add_pair(fit_ws *ws, uint32_t i, uint32_t j, float v)
{
    float *p;
    if (i == j) {
        ws->diag[i] += v;
        return;
    }
    if ((p = entry(ws, i, j)) != NULL)
        *p += v;
    if ((p = entry(ws, j, i)) != NULL)
        *p += v;
}

/* The normal equations (data + smoothness), in triangle order. */
static void assemble(fit_ws *ws, const ltc_light *l, float eps)
{
    uint32_t V = l->vertex_count, T = l->triangle_count, t;
    static const int gi[3][3] = {{0, 1, 2}, {1, 3, 4}, {2, 4, 5}};
    int k, m, ch;
    memset(ws->val, 0, (size_t)ws->rowptr[V] * sizeof(float));
    memset(ws->diag, 0, (size_t)V * sizeof(float));
    memset(ws->b, 0, (size_t)V * 3u * sizeof(float));
    for (t = 0; t < T; t++) {
        const uint32_t *tv = &l->triangles[3 * t];
        const float *S = ws->sums[t].sum;
        float kap = eps * ws->tri[t].omega / 3.0f;
        for (k = 0; k < 3; k++) {
            for (m = k; m < 3; m++)
                add_pair(ws, tv[k], tv[m], S[gi[k][m]]);
            for (ch = 0; ch < 3; ch++)
                ws->b[3 * tv[k] + (uint32_t)ch] += S[6 + 3 * ch + k];
        }
        if (kap > 0.0f)
            for (k = 0; k < 3; k++) {
                uint32_t a = tv[k], b = tv[(k + 1) % 3];
                ws->diag[a] += kap;
                ws->diag[b] += kap;
                add_pair(ws, a, b, -kap);
            }
    }
}

/* Projected Gauss-Seidel on the normal equations, three channels at once, in vertex order. */
static void solve(fit_ws *ws, const ltc_light *l, const ltc_light_fit_options *o, ltc_light_fit_stats *st)
{
    uint32_t V = l->vertex_count, i, q, sweep;
    float change = 0.0f;
    int ch;
    if (o->warm_start) {
        for (i = 0; i < 3u * V; i++) {
            float x = l->radiance[i];
            ws->x[i] = x > 0.0f ? x : 0.0f; /* NaN too */
        }
    } else { /* lumped: b_i over the row sum (the data rows sum to sum weight w_i sum_k w_k; smoothness rows to 0) */
        for (i = 0; i < V; i++) {
            float rs = ws->diag[i];
            for (q = ws->rowptr[i]; q < ws->rowptr[i + 1]; q++)
                rs += ws->val[q];
            for (ch = 0; ch < 3; ch++) {
                float x = rs > 0.0f ? ws->b[3 * i + (uint32_t)ch] / rs : 0.0f;
                ws->x[3 * i + (uint32_t)ch] = x > 0.0f ? x : 0.0f;
            }
        }
    }
    /* A value's change is measured against the magnitude of the terms of its update,
     * (|b_i| + sum_j |N_ij x_j|) / N_ii >= |x_i|: relative to its own size where it dominates its row, and to what
     * its neighbours feed in where they do (a dim vertex beside a sun), which is as far as float rounding lets the
     * update settle. */
    st->converged = 0;
    for (sweep = 0; sweep < o->max_sweeps; sweep++) {
        change = 0.0f;
        for (i = 0; i < V; i++) {
            float s[3], m[3], d = ws->diag[i];
            for (ch = 0; ch < 3; ch++) {
                s[ch] = ws->b[3 * i + (uint32_t)ch];
                m[ch] = fabsf(s[ch]);
            }
            for (q = ws->rowptr[i]; q < ws->rowptr[i + 1]; q++) {
                const float a = ws->val[q], *xj = &ws->x[3 * ws->col[q]];
                for (ch = 0; ch < 3; ch++) {
                    float t = a * xj[ch];
                    s[ch] -= t;
                    m[ch] += fabsf(t);
                }
            }
            for (ch = 0; ch < 3; ch++) {
                float x = d > 0.0f ? s[ch] / d : 0.0f, dx, scale;
                x = x > 0.0f ? x : 0.0f; /* NaN too */
                dx = fabsf(x - ws->x[3 * i + (uint32_t)ch]);
                scale = d > 0.0f ? m[ch] / d : 0.0f;
                if (dx > 0.0f) {
                    float rel = scale > 0.0f ? dx / scale : 1.0f;
                    change = rel > change ? rel : change;
                }
                ws->x[3 * i + (uint32_t)ch] = x;
            }
        }
        if (change <= o->tolerance) {
            st->converged = 1;
            sweep++;
            break;
        }
    }
    st->sweeps = sweep;
    st->last_change = change;
}

/* One fit of l's current geometry with the workspace (sized for at least its counts). */
static ltc_status fit_run(fit_ws *ws, ltc_light *l, const ltc_image *map, const ltc_light_fit_options *o,
                          const ltc_port *port, float *residual, ltc_light_fit_stats *stats, ltc_error *err)
{
    fit_job job;
    ltc_light_fit_stats st;
    uint32_t t, i;
    size_t tasks = ltc_partition_count(l->triangle_count, FIT_TRI_GRAIN);
    float e = 0.0f, ec = 0.0f, m = 0.0f, mc = 0.0f;
    ltc_status s;
    memset(&st, 0, sizeof st);
    for (t = 0; t < l->triangle_count; t++) {
        float v[3][3], basis[4][3];
        tri_raster *tr = &ws->tri[t];
        int k, a;
        ltc_error e1;
        ltc_error_clear(&e1);
        for (k = 0; k < 3; k++)
            memcpy(v[k], &l->direction[3 * l->triangles[3 * t + (uint32_t)k]], sizeof v[k]);
        if ((s = ltc_light_gradation_basis(l, t, basis, &e1)) != LTC_OK)
            return ltc_error_set(err, s, "light fit: triangle %u: %s", (unsigned)t, e1.message);
        for (k = 0; k < 3; k++)
            for (a = 0; a < 4; a++)
                tr->f[k][a] = basis[a][k];
        raster_setup(tr, (const float(*)[3])v, ws->g.rows, ws->g.cols);
        tr->omega = ltc_sph_solid_angle(v[0], v[1], v[2]);
    }
    job.ws = ws, job.light = l, job.map = map;
    if ((s = ltc_port_run(port, tasks, moments_task, &job)) != LTC_OK)
        return ltc_error_set(err, s, "light fit: the port failed to run %zu tasks", tasks);
    build_incidence(ws, l);
    build_structure(ws, l);
    assemble(ws, l, o->smoothness);
    solve(ws, l, o, &st);
    if ((s = ltc_port_run(port, tasks, residual_task, &job)) != LTC_OK)
        return ltc_error_set(err, s, "light fit: the port failed to run %zu tasks", tasks);
    memcpy(l->radiance, ws->x, (size_t)l->vertex_count * 3u * sizeof(float));
    for (i = 0; i < 3u * l->vertex_count; i++)
        st.zero_values += ws->x[i] == 0.0f;
    st.samples = (size_t)ws->g.rows * ws->g.cols;
    for (t = 0; t < l->triangle_count; t++) {
        kahan_add(&e, &ec, ws->sums[t].e);
        kahan_add(&m, &mc, ws->sums[t].sum[16]);
        st.samples_covered += ws->sums[t].n;
        st.empty_triangles += ws->sums[t].n == 0;
        if (residual)
            residual[t] = ws->sums[t].e;
    }
    st.objective = e;
    st.map_energy = m;
    st.rms_relative = m > 0.0f ? sqrtf(e / m) : 0.0f;
    if (stats)
        *stats = st;
    return LTC_OK;
}

static ltc_status resolve_options(const ltc_light_fit_options *opt, const ltc_image *map,
                                  ltc_light_fit_options *o, grid *g, ltc_error *err)
{
    ltc_status st;
    if (opt)
        *o = *opt;
    else
        ltc_light_fit_options_init(o);
    if ((st = check_options(o, err)) != LTC_OK)
        return st;
    if (!grid_dims(map->width, map->height, o->subsamples, g))
        return ltc_error_set(err, LTC_ERR_LIMIT,
                             "light fit: a %ux%u map with %u sub-samples exceeds the %u-sample grid",
                             (unsigned)map->width, (unsigned)map->height, o->subsamples, LTC_LIGHT_FIT_MAX_GRID);
    o->subsamples = g->s;
    return LTC_OK;
}

ltc_status ltc_light_fit(ltc_light *light, const ltc_image *map, const ltc_light_fit_options *opt,
                         const ltc_port *port, ltc_arena *arena, float *triangle_residual,
                         ltc_light_fit_stats *stats, ltc_error *err)
{
    ltc_light_fit_options o;
    fit_ws ws;
    grid g;
    ltc_arena_mark mark;
    ltc_status st;
    if (!light || !map || !arena)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "light fit: NULL %s", !light ? "light" : !map ? "map" : "arena");
    if ((st = check_map(map, "light fit: environment map", err)) != LTC_OK)
        return st;
    if ((st = resolve_options(opt, map, &o, &g, err)) != LTC_OK)
        return st;
    if ((st = check_light(light, err)) != LTC_OK)
        return st;
    if (port && (st = ltc_port_validate(port, err)) != LTC_OK)
        return st;
    mark = ltc_arena_save(arena);
    if ((st = ws_alloc(&ws, &g, light->vertex_count, light->triangle_count, arena)) != LTC_OK) {
        ltc_arena_rewind(arena, mark);
        return ltc_error_set(err, st,
                             "light fit: %u vertices and %u triangles on a %ux%u map (s = %u) need %zu arena bytes, "
                             "%zu left",
                             (unsigned)light->vertex_count, (unsigned)light->triangle_count, (unsigned)map->width,
                             (unsigned)map->height, (unsigned)g.s,
                             ltc_light_fit_bytes(map->width, map->height, g.s, light->vertex_count,
                                                 light->triangle_count),
                             ltc_arena_remaining(arena));
    }
    st = fit_run(&ws, light, map, &o, port, triangle_residual, stats, err);
    ltc_arena_rewind(arena, mark);
    return st;
}

/* ---- refinement ------------------------------------------------------------------------------------ */

void ltc_light_refine_options_init(ltc_light_refine_options *opt)
{
    if (!opt)
        return;
    ltc_light_fit_options_init(&opt->fit);
    opt->start_level = LTC_LIGHT_REFINE_AUTO_LEVEL;
    opt->growth = 1.5f;
    opt->min_pixels = 0.5f;
}

void ltc_light_refine_capacity(uint32_t budget, uint32_t *vertex_capacity, uint32_t *triangle_capacity)
{
    if (vertex_capacity)
        *vertex_capacity = budget / 2u + 2u;
    if (triangle_capacity)
        *triangle_capacity = budget & ~1u;
}

static unsigned auto_level(uint32_t budget)
{
    unsigned l = 0;
    while (l < LTC_ICOSPHERE_MAX_SUBDIV && ltc_icosphere_triangles(l + 1) <= budget / 4u)
        l++;
    return l;
}

/* the refinement's own arrays, then the fit's workspace at the capacities */
static size_t refine_bytes(const grid *g, uint32_t vcap, uint32_t tcap)
{
    size_t off = cost_add(0, (size_t)tcap * 3u, sizeof(uint32_t)); /* neighbours */
    off = cost_add(off, tcap, 1);                                   /* split flags */
    off = cost_add(off, tcap, sizeof(float));                       /* scores */
    off = cost_add(off, tcap, sizeof(float));                       /* solid angles */
    off = cost_add(off, tcap, sizeof(uint32_t));                    /* the heap */
    off = cost_add(off, tcap, sizeof(uint32_t));                    /* heap positions */
    return ws_bytes(off, g, vcap, tcap);
}

size_t ltc_light_refine_bytes(uint32_t width, uint32_t height, unsigned subsamples, uint32_t budget)
{
    grid g;
    uint32_t vcap, tcap;
    if (!grid_dims(width, height, subsamples, &g))
        return SIZE_MAX;
    ltc_light_refine_capacity(budget, &vcap, &tcap);
    return refine_bytes(&g, vcap, tcap);
}

/* The triangles a round may split, most residual first (ties: lower index), in a binary max-heap with each
 * triangle's position (HEAP_NONE: not in it). */
#define HEAP_NONE 0xffffffffu

typedef struct refiner {
    ltc_light *l;
    uint32_t *nbr;         /* nbr[3 t + k]: the triangle across edge k (from vertex k to vertex k + 1) */
    unsigned char *split;  /* set when a bisection changes a triangle (index) */
    float *score;          /* residual energy, halved for each child of a bisection until the next fit */
    float *area;           /* solid angle */
    uint32_t *heap, *pos, heap_n;
    float min_area;
    uint32_t tmax;
    uint32_t bisections;
} refiner;

static int heap_before(const refiner *R, uint32_t a, uint32_t b)
{
    return R->score[a] > R->score[b] || (R->score[a] == R->score[b] && a < b);
}

static void heap_set(refiner *R, uint32_t i, uint32_t t)
{
    R->heap[i] = t;
    R->pos[t] = i;
}

static void heap_sift(refiner *R, uint32_t i)
{
    uint32_t t = R->heap[i];
    while (i > 0 && heap_before(R, t, R->heap[(i - 1) / 2])) {
        heap_set(R, i, R->heap[(i - 1) / 2]);
        i = (i - 1) / 2;
    }
    for (;;) {
        uint32_t c = 2 * i + 1;
        if (c >= R->heap_n)
            break;
        if (c + 1 < R->heap_n && heap_before(R, R->heap[c + 1], R->heap[c]))
            c++;
        if (!heap_before(R, R->heap[c], t))
            break;
        heap_set(R, i, R->heap[c]);
        i = c;
    }
    heap_set(R, i, t);
}

/* put t in, move it, or take it out, as its score and size now say */
static void heap_refresh(refiner *R, uint32_t t)
{
    int want = R->area[t] > R->min_area && R->score[t] > 0.0f;
    uint32_t i = R->pos[t];
    if (want && i == HEAP_NONE) {
        heap_set(R, R->heap_n++, t);
        heap_sift(R, R->heap_n - 1);
    } else if (want) {
        heap_sift(R, i);
    } else if (i != HEAP_NONE) {
        uint32_t last = R->heap[--R->heap_n];
        R->pos[t] = HEAP_NONE;
        if (last != t) {
            heap_set(R, i, last);
            heap_sift(R, i);
        }
    }
}

static float edge_len2(const ltc_light *l, uint32_t a, uint32_t b)
{
    const float *p = &l->direction[3 * a], *q = &l->direction[3 * b];
    float d0 = p[0] - q[0], d1 = p[1] - q[1], d2 = p[2] - q[2];
    return d0 * d0 + d1 * d1 + d2 * d2;
}

/* 1 when edge (a, b) is longer than edge (c, d): chord length, then the larger and the smaller vertex index
 * (a strict total order on the edges, the same from both their triangles) */
static int edge_longer(const ltc_light *l, uint32_t a, uint32_t b, uint32_t c, uint32_t d)
{
    float x = edge_len2(l, a, b), y = edge_len2(l, c, d);
    uint32_t hi1 = a > b ? a : b, lo1 = a > b ? b : a, hi2 = c > d ? c : d, lo2 = c > d ? d : c;
    if (x != y)
        return x > y;
    if (hi1 != hi2)
        return hi1 > hi2;
    return lo1 > lo2;
}

static int longest_edge(const ltc_light *l, uint32_t t)
{
    const uint32_t *v = &l->triangles[3 * t];
    int k, best = 0;
    for (k = 1; k < 3; k++)
        if (edge_longer(l, v[k], v[(k + 1) % 3], v[best], v[(best + 1) % 3]))
            best = k;
    return best;
}

/* the edge index of triangle u that is directed edge (a, b), or -1 */
static int edge_index(const ltc_light *l, uint32_t u, uint32_t a, uint32_t b)
{
    const uint32_t *v = &l->triangles[3 * u];
    int k;
    for (k = 0; k < 3; k++)
        if (v[k] == a && v[(k + 1) % 3] == b)
            return k;
    return -1;
}

static void set_nbr_back(refiner *R, uint32_t u, uint32_t from, uint32_t to)
{
    int k;
    for (k = 0; k < 3; k++)
        if (R->nbr[3 * u + (uint32_t)k] == from) {
            R->nbr[3 * u + (uint32_t)k] = to;
            return;
        }
}

static void put_tri(refiner *R, uint32_t t, uint32_t a, uint32_t b, uint32_t c, uint32_t nab, uint32_t nbc,
                    uint32_t nca, float score)
{
    const float *d = R->l->direction;
    uint32_t *v = &R->l->triangles[3 * t], *n = &R->nbr[3 * t];
    v[0] = a, v[1] = b, v[2] = c;
    n[0] = nab, n[1] = nbc, n[2] = nca;
    R->split[t] = 1;
    R->score[t] = score;
    R->area[t] = ltc_sph_solid_angle(&d[3 * a], &d[3 * b], &d[3 * c]);
}

/* Split the edge k1 of t1 (a -> b), shared with t2 (b -> a at its edge k2), at m = normalize(a + b):
 * t1 = (a, b, c) becomes (a, m, c) and (m, b, c), t2 = (b, a, d) becomes (b, m, d) and (m, a, d). */
static void bisect(refiner *R, uint32_t t1, int k1, uint32_t t2, int k2)
{
    ltc_light *l = R->l;
    uint32_t a = l->triangles[3 * t1 + (uint32_t)k1], b = l->triangles[3 * t1 + (uint32_t)(k1 + 1) % 3];
    uint32_t c = l->triangles[3 * t1 + (uint32_t)(k1 + 2) % 3], d = l->triangles[3 * t2 + (uint32_t)(k2 + 2) % 3];
    uint32_t nbc = R->nbr[3 * t1 + (uint32_t)(k1 + 1) % 3], nca = R->nbr[3 * t1 + (uint32_t)(k1 + 2) % 3];
    uint32_t nad = R->nbr[3 * t2 + (uint32_t)(k2 + 1) % 3], ndb = R->nbr[3 * t2 + (uint32_t)(k2 + 2) % 3];
    uint32_t m = l->vertex_count++, n1 = l->triangle_count, n2 = n1 + 1u;
    float s[3], h1 = 0.5f * R->score[t1], h2 = 0.5f * R->score[t2];
    int k;
    l->triangle_count += 2u;
    for (k = 0; k < 3; k++) {
        s[k] = l->direction[3 * a + (uint32_t)k] + l->direction[3 * b + (uint32_t)k];
        l->radiance[3 * m + (uint32_t)k] = 0.5f * (l->radiance[3 * a + (uint32_t)k] + l->radiance[3 * b + (uint32_t)k]);
    }
    ltc__normalize3(s, &l->direction[3 * m]); /* a and b are not antipodal: they share a triangle */
    put_tri(R, t1, a, m, c, n2, n1, nca, h1);
    put_tri(R, n1, m, b, c, t2, nbc, t1, h1);
    put_tri(R, t2, b, m, d, n1, n2, ndb, h2);
    put_tri(R, n2, m, a, d, t1, nad, t2, h2);
    set_nbr_back(R, nbc, t1, n1);
    set_nbr_back(R, nad, t2, n2);
    R->pos[n1] = R->pos[n2] = HEAP_NONE;
    heap_refresh(R, t1);
    heap_refresh(R, n1);
    heap_refresh(R, t2);
    heap_refresh(R, n2);
    R->bisections++;
}

/* Rivara: bisect the terminal edge of t's longest-edge propagation path until t itself is split. Returns 1,
 * 0 when the budget stops it first, -1 for broken adjacency (not reached on a mesh this file built). */
static int refine_triangle(refiner *R, uint32_t t)
{
    R->split[t] = 0;
    while (!R->split[t]) {
        uint32_t cur = t, steps;
        if (R->l->triangle_count + 2u > R->tmax)
            return 0;
        for (steps = 0;; steps++) {
            int k = longest_edge(R->l, cur), k2;
            uint32_t nb = R->nbr[3 * cur + (uint32_t)k];
            const uint32_t *v = &R->l->triangles[3 * cur];
            if (nb >= R->l->triangle_count || steps > R->l->triangle_count)
                return -1;
            if ((k2 = edge_index(R->l, nb, v[(k + 1) % 3], v[k])) < 0)
                return -1;
            if (longest_edge(R->l, nb) == k2) { /* the longest edge of both: terminal */
                bisect(R, cur, k, nb, k2);
                break;
            }
            cur = nb; /* the path goes on to a strictly longer edge, so it ends */
        }
    }
    return 1;
}

static ltc_status build_neighbours(refiner *R, const fit_ws *ws)
{
    const ltc_light *l = R->l;
    uint32_t t, q;
    int k;
    for (t = 0; t < l->triangle_count; t++)
        for (k = 0; k < 3; k++) {
            uint32_t a = l->triangles[3 * t + (uint32_t)k], b = l->triangles[3 * t + (uint32_t)(k + 1) % 3];
            uint32_t found = UINT32_MAX;
            for (q = ws->vstart[a]; q < ws->vstart[a + 1] && found == UINT32_MAX; q++)
                if (edge_index(l, ws->vtri[q], b, a) >= 0)
                    found = ws->vtri[q];
            if (found == UINT32_MAX)
                return LTC_ERR_INTERNAL;
            R->nbr[3 * t + (uint32_t)k] = found;
        }
    return LTC_OK;
}

ltc_status ltc_light_fit_adaptive(ltc_light *light, const ltc_image *map, uint32_t budget,
                                  const ltc_light_refine_options *opt, const ltc_port *port, ltc_arena *arena,
                                  float *triangle_residual, ltc_light_refine_stats *stats, ltc_error *err)
{
    ltc_light_refine_options ro;
    ltc_light_fit_options fo;
    ltc_light_refine_stats rs;
    fit_ws ws;
    grid g;
    refiner R;
    uint32_t vcap, tcap;
    unsigned level;
    ltc_arena_mark mark;
    ltc_status st;
    if (!light || !map || !arena)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "light refine: NULL %s",
                             !light ? "light" : !map ? "map" : "arena");
    if (opt)
        ro = *opt;
    else
        ltc_light_refine_options_init(&ro);
    if ((st = check_map(map, "light refine: environment map", err)) != LTC_OK)
        return st;
    if ((st = resolve_options(&ro.fit, map, &fo, &g, err)) != LTC_OK)
        return st;
    if (!(ro.growth > 1.0f) || ro.growth - ro.growth != 0.0f || !(ro.min_pixels >= 0.0f) ||
        ro.min_pixels - ro.min_pixels != 0.0f)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "light refine: growth %g must be > 1 and min_pixels %g >= 0",
                             (double)ro.growth, (double)ro.min_pixels);
    level = ro.start_level == LTC_LIGHT_REFINE_AUTO_LEVEL ? auto_level(budget) : ro.start_level;
    if (level > LTC_ICOSPHERE_MAX_SUBDIV)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "light refine: start level %u outside 0..%u", level,
                             LTC_ICOSPHERE_MAX_SUBDIV);
    if (budget < ltc_icosphere_triangles(level))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG,
                             "light refine: budget %u is below start level %u's %zu triangles",
                             (unsigned)budget, level, ltc_icosphere_triangles(level));
    if (!light->direction || !light->radiance || !light->triangles)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "light refine: the light is not allocated");
    ltc_light_refine_capacity(budget, &vcap, &tcap);
    if (light->vertex_capacity < vcap || light->triangle_capacity < tcap)
        return ltc_error_set(err, LTC_ERR_LIMIT,
                             "light refine: a budget of %u triangles needs capacities of %u vertices and %u triangles, "
                             "the light holds %u and %u",
                             (unsigned)budget, (unsigned)vcap, (unsigned)tcap, (unsigned)light->vertex_capacity,
                             (unsigned)light->triangle_capacity);
    if (port && (st = ltc_port_validate(port, err)) != LTC_OK)
        return st;
    mark = ltc_arena_save(arena);
    memset(&R, 0, sizeof R);
    st = ltc_arena_alloc_array(arena, (size_t)tcap * 3u, sizeof(uint32_t), 0, (void **)&R.nbr);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(arena, tcap, 1, 0, (void **)&R.split);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(arena, tcap, sizeof(float), 0, (void **)&R.score);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(arena, tcap, sizeof(float), 0, (void **)&R.area);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(arena, tcap, sizeof(uint32_t), 0, (void **)&R.heap);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(arena, tcap, sizeof(uint32_t), 0, (void **)&R.pos);
    if (st == LTC_OK)
        st = ws_alloc(&ws, &g, vcap, tcap, arena);
    if (st != LTC_OK) {
        ltc_arena_rewind(arena, mark);
        return ltc_error_set(err, st,
                             "light refine: a budget of %u triangles on a %ux%u map (s = %u) needs %zu arena bytes, "
                             "%zu left",
                             (unsigned)budget, (unsigned)map->width, (unsigned)map->height, (unsigned)g.s,
                             refine_bytes(&g, vcap, tcap), ltc_arena_remaining(arena));
    }
    memset(&rs, 0, sizeof rs);
    rs.start_level = level;
    if ((st = ltc_light_set_icosphere(light, level, err)) != LTC_OK)
        goto out;
    R.l = light;
    R.tmax = tcap;
    build_incidence(&ws, light);
    if ((st = build_neighbours(&R, &ws)) != LTC_OK) {
        st = ltc_error_set(err, st, "light refine: the start mesh is not closed");
        goto out;
    }
    R.min_area = ro.min_pixels * 4.0f * LTC__PI_F / ((float)map->width * (float)map->height);
    fo.warm_start = 0;
    for (;;) {
        uint32_t T, target, q, before;
        if ((st = fit_run(&ws, light, map, &fo, port, NULL, &rs.fit, err)) != LTC_OK)
            goto out;
        T = light->triangle_count;
        if (T + 2u > tcap)
            break;
        {
            float want = ceilf((float)T * ro.growth);
            target = want >= (float)tcap ? tcap : (uint32_t)want;
            target = target < T + 2u ? T + 2u : target;
        }
        /* this round: split the most residual triangle, its children inheriting half its score each, until
         * the count reaches the target (a sharp feature can be split several times over in one round) */
        R.heap_n = 0;
        for (q = 0; q < T; q++) {
            R.score[q] = ws.sums[q].e;
            R.area[q] = ws.tri[q].omega;
            R.pos[q] = HEAP_NONE;
            heap_refresh(&R, q);
        }
        before = R.bisections;
        while (R.heap_n > 0 && light->triangle_count < target) {
            uint32_t t = R.heap[0];
            int done = refine_triangle(&R, t);
            if (done < 0) {
                st = ltc_error_set(err, LTC_ERR_INTERNAL, "light refine: broken adjacency at triangle %u", (unsigned)t);
                goto out;
            }
            if (!done)
                break;
        }
        if (R.bisections == before)
            break;
        fo.warm_start = 1;
        rs.rounds++;
    }
    rs.bisections = R.bisections;
    if (triangle_residual) {
        uint32_t t;
        for (t = 0; t < light->triangle_count; t++)
            triangle_residual[t] = ws.sums[t].e;
    }
    if (stats)
        *stats = rs;
out:
    ltc_arena_rewind(arena, mark);
    return st;
}

/* ---- export ---------------------------------------------------------------------------------------- */

static size_t export_bytes(size_t off, size_t T, const grid *g)
{
    off = cost_add(off, T, sizeof(tri_raster));
    return grid_bytes(off, g);
}

size_t ltc_light_mesh_to_equirect_bytes(size_t triangle_count, uint32_t width, uint32_t height, unsigned subsamples)
{
    grid g;
    if (!grid_dims(width, height, subsamples, &g))
        return SIZE_MAX;
    return export_bytes(0, triangle_count, &g);
}

size_t ltc_light_to_equirect_bytes(uint32_t triangle_count, uint32_t width, uint32_t height, unsigned subsamples)
{
    grid g;
    if (!grid_dims(width, height, subsamples, &g))
        return SIZE_MAX;
    return export_bytes(ltc_light_mesh_bytes(triangle_count), triangle_count, &g);
}

typedef struct export_job {
    const tri_raster *tri;
    size_t T;
    const grid *g;
    ltc_image *out;
} export_job;

static void export_task(void *arg, size_t task, unsigned worker)
{
    const export_job *j = (const export_job *)arg;
    const grid *g = j->g;
    const uint32_t C = j->out->channels, W = j->out->width, s = g->s, cols = g->cols;
    size_t i0, i1, i, t;
    int32_t ra, rb, r, cc;
    (void)worker;
    ltc_partition_range(j->out->height, FIT_ROW_GRAIN, task, &i0, &i1);
    for (i = i0; i < i1; i++)
        memset(j->out->data + i * W * C, 0, (size_t)W * C * sizeof(float));
    ra = (int32_t)(i0 * s), rb = (int32_t)(i1 * s) - 1;
    for (t = 0; t < j->T; t++) {
        const tri_raster *tr = &j->tri[t];
        int32_t a = tr->r0 > ra ? tr->r0 : ra, b = tr->r1 < rb ? tr->r1 : rb;
        for (r = a; r <= b; r++) {
            float wr = g->wr[r], *prow = j->out->data + (size_t)((uint32_t)r / s) * W * C;
            row_coef rc;
            row_setup(tr, g->ce[r], g->se[r], &rc);
            for (cc = tr->c0; cc <= tr->c1; cc++) {
                uint32_t c = (uint32_t)cc >= cols ? (uint32_t)cc - cols : (uint32_t)cc;
                float cp = g->cp[c], sp = g->sp[c], *px;
                if (!row_owns(&rc, tr->tie, cp, sp))
                    continue;
                px = prow + (size_t)(c / s) * C;
                px[0] += wr * (rc.p[0] + rc.q[0] * cp + rc.r[0] * sp);
                px[1] += wr * (rc.p[1] + rc.q[1] * cp + rc.r[1] * sp);
                px[2] += wr * (rc.p[2] + rc.q[2] * cp + rc.r[2] * sp);
            }
        }
    }
    for (i = i0; i < i1; i++) {
        float wsum = 0.0f, *p = j->out->data + i * W * C;
        uint32_t k, x;
        for (k = 0; k < s; k++)
            wsum += g->wr[i * s + k];
        wsum *= (float)s;
        for (x = 0; x < W; x++, p += C) {
            p[0] /= wsum, p[1] /= wsum, p[2] /= wsum;
            if (C == 4u)
                p[3] = 1.0f;
        }
    }
}

ltc_status ltc_light_mesh_to_equirect(const ltc_light_mesh *mesh, unsigned subsamples, const ltc_port *port,
                                      ltc_arena *arena, ltc_image *out, ltc_error *err)
{
    ltc_error e1;
    ltc_arena_mark mark;
    export_job job;
    tri_raster *tri = NULL;
    grid g;
    size_t t, tasks;
    ltc_status st;
    ltc_error_clear(&e1);
    if (!mesh || !arena || !out)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "light export: NULL %s",
                             !mesh ? "mesh" : !arena ? "arena" : "image");
    if (ltc_equirect_check_shape(out, &e1) != LTC_OK)
        return ltc_error_set(err, e1.status, "light export: %s", e1.message);
    if (subsamples > LTC_LIGHT_FIT_MAX_SUBSAMPLES)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "light export: subsamples %u outside 0..%u", subsamples,
                             LTC_LIGHT_FIT_MAX_SUBSAMPLES);
    if (!grid_dims(out->width, out->height, subsamples, &g))
        return ltc_error_set(err, LTC_ERR_LIMIT, "light export: a %ux%u image with %u sub-samples exceeds the grid",
                             (unsigned)out->width, (unsigned)out->height, subsamples);
    if (port && (st = ltc_port_validate(port, err)) != LTC_OK)
        return st;
    mark = ltc_arena_save(arena);
    st = ltc_arena_alloc_array(arena, mesh->triangle_count, sizeof(tri_raster), 0, (void **)&tri);
    if (st == LTC_OK)
        st = grid_alloc(&g, arena);
    if (st != LTC_OK) {
        ltc_arena_rewind(arena, mark);
        return ltc_error_set(err, st, "light export: %zu triangles to a %ux%u image need %zu arena bytes, %zu left",
                             mesh->triangle_count, (unsigned)out->width, (unsigned)out->height,
                             ltc_light_mesh_to_equirect_bytes(mesh->triangle_count, out->width, out->height, g.s),
                             ltc_arena_remaining(arena));
    }
    for (t = 0; t < mesh->triangle_count; t++) {
        float v[3][3];
        int k, ch;
        for (k = 0; k < 3; k++) {
            v[k][0] = mesh->vertex[3 * k][t];
            v[k][1] = mesh->vertex[3 * k + 1][t];
            v[k][2] = mesh->vertex[3 * k + 2][t];
        }
        for (ch = 0; ch < 3; ch++) {
            tri[t].f[ch][0] = mesh->constant[ch][t];
            for (k = 0; k < 3; k++)
                tri[t].f[ch][k + 1] = mesh->slope[ch][k][t];
        }
        raster_setup(&tri[t], (const float(*)[3])v, g.rows, g.cols);
        tri[t].omega = 0.0f;
    }
    job.tri = tri, job.T = mesh->triangle_count, job.g = &g, job.out = out;
    tasks = ltc_partition_count(out->height, FIT_ROW_GRAIN);
    st = ltc_port_run(port, tasks, export_task, &job);
    ltc_arena_rewind(arena, mark);
    if (st != LTC_OK)
        return ltc_error_set(err, st, "light export: the port failed to run %zu tasks", tasks);
    return LTC_OK;
}

ltc_status ltc_light_to_equirect(const ltc_light *light, unsigned subsamples, const ltc_port *port,
                                 ltc_arena *arena, ltc_image *out, ltc_error *err)
{
    ltc_light_mesh mesh;
    ltc_arena_mark mark;
    ltc_status st;
    if (!light || !arena || !out)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "light export: NULL %s",
                             !light ? "light" : !arena ? "arena" : "image");
    mark = ltc_arena_save(arena);
    if ((st = ltc_light_mesh_alloc(&mesh, light->triangle_count, light->model, arena, err)) != LTC_OK)
        return st;
    if ((st = ltc_light_to_mesh(light, &mesh, light->triangle_count, err)) == LTC_OK)
        st = ltc_light_mesh_to_equirect(&mesh, subsamples, port, arena, out, err);
    ltc_arena_rewind(arena, mark);
    return st;
}

/* ---- comparing maps -------------------------------------------------------------------------------- */

ltc_status ltc_equirect_compare(const ltc_image *a, const ltc_image *reference, ltc_equirect_error *out,
                                ltc_error *err)
{
    ltc_equirect_error r;
    float e = 0.0f, ec = 0.0f, m = 0.0f, mc = 0.0f, top = 0.0f;
    uint32_t i, j;
    ltc_status st;
    if (!a || !reference || !out)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "map compare: NULL argument");
    if ((st = check_map(a, "map compare: first map", err)) != LTC_OK ||
        (st = check_map(reference, "map compare: reference", err)) != LTC_OK)
        return st;
    if (a->width != reference->width || a->height != reference->height)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "map compare: %ux%u against a %ux%u reference",
                             (unsigned)a->width, (unsigned)a->height, (unsigned)reference->width,
                             (unsigned)reference->height);
    memset(&r, 0, sizeof r);
    for (i = 0; i < a->height; i++) {
        float omega = ltc_equirect_pixel_solid_angle(a->width, a->height, i), pe = 0.0f, pm = 0.0f;
        for (j = 0; j < a->width; j++) {
            const float *p = a->data + ((size_t)i * a->width + j) * a->channels;
            const float *q = reference->data + ((size_t)i * a->width + j) * reference->channels;
            int c;
            for (c = 0; c < 3; c++) {
                float d = p[c] - q[c], ad = fabsf(d);
                pe += d * d, pm += q[c] * q[c];
                top = q[c] > top ? q[c] : top;
                if (ad > r.max_abs)
                    r.max_abs = ad, r.max_row = i, r.max_col = j;
            }
        }
        kahan_add(&e, &ec, omega * pe);
        kahan_add(&m, &mc, omega * pm);
    }
    r.rms_relative = m > 0.0f ? sqrtf(e / m) : 0.0f;
    r.max_relative = top > 0.0f ? r.max_abs / top : 0.0f;
    *out = r;
    return LTC_OK;
}

/* ---- one call ----------------------------------------------------------------------------------------- */

static void from_map_counts(unsigned level, uint32_t budget, uint32_t *vc, uint32_t *tc)
{
    if (budget) {
        ltc_light_refine_capacity(budget, vc, tc);
    } else {
        *vc = (uint32_t)ltc_icosphere_vertices(level);
        *tc = (uint32_t)ltc_icosphere_triangles(level);
    }
}

size_t ltc_light_from_map_bytes(uint32_t width, uint32_t height, unsigned level, uint32_t budget)
{
    uint32_t vc, tc;
    size_t light, fit;
    if (!budget && level > LTC_ICOSPHERE_MAX_SUBDIV)
        return SIZE_MAX;
    from_map_counts(level, budget, &vc, &tc);
    light = ltc_light_bytes(vc, tc);
    fit = budget ? ltc_light_refine_bytes(width, height, 0, budget) : ltc_light_fit_bytes(width, height, 0, vc, tc);
    if (light == SIZE_MAX || fit == SIZE_MAX)
        return SIZE_MAX;
    /* the scratch starts where the light ends: its own padding from that offset */
    return ltc_arena_next(light, fit, LTC_ARENA_BASE_ALIGN);
}

ltc_status ltc_light_from_map(ltc_light *light, const ltc_image *map, unsigned level, uint32_t budget,
                              ltc_gradation_model model, const ltc_port *port, ltc_arena *arena,
                              ltc_light_refine_stats *stats, ltc_error *err)
{
    uint32_t vc, tc;
    ltc_arena_mark mark, after_light;
    ltc_arena scratch;
    ltc_status st;
    size_t fit;
    if (!light || !map || !arena)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "light from map: NULL argument");
    if (!budget && level > LTC_ICOSPHERE_MAX_SUBDIV)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "light from map: level %u outside 0..%u", level,
                             LTC_ICOSPHERE_MAX_SUBDIV);
    if ((st = ltc_equirect_check(map, err)) != LTC_OK)
        return st;
    from_map_counts(level, budget, &vc, &tc);
    fit = budget ? ltc_light_refine_bytes(map->width, map->height, 0, budget)
                 : ltc_light_fit_bytes(map->width, map->height, 0, vc, tc);
    if (fit == SIZE_MAX)
        return ltc_error_set(err, LTC_ERR_LIMIT, "light from map: a %ux%u map with %u triangles is too large",
                             (unsigned)map->width, (unsigned)map->height, (unsigned)tc);
    mark = ltc_arena_save(arena);
    if ((st = ltc_light_alloc(light, vc, tc, model, arena, err)) != LTC_OK)
        return st;
    /* the fit's scratch as its own arena after the light's arrays, released at the end */
    after_light = ltc_arena_save(arena);
    if ((st = ltc_arena_split(arena, fit, &scratch)) != LTC_OK) {
        ltc_arena_rewind(arena, mark);
        return ltc_error_set(err, st, "light from map: %zu arena bytes needed",
                             ltc_light_from_map_bytes(map->width, map->height, level, budget));
    }
    if (budget) {
        st = ltc_light_fit_adaptive(light, map, budget, NULL, port, &scratch, NULL, stats, err);
    } else {
        ltc_light_fit_stats fs;
        st = ltc_light_set_icosphere(light, level, err);
        if (st == LTC_OK)
            st = ltc_light_fit(light, map, NULL, port, &scratch, NULL, &fs, err);
        if (st == LTC_OK && stats) {
            memset(stats, 0, sizeof *stats);
            stats->start_level = level;
            stats->fit = fs;
        }
    }
    if (st != LTC_OK) {
        ltc_arena_rewind(arena, mark);
        return st;
    }
    ltc_arena_rewind(arena, after_light);
    return LTC_OK;
}
