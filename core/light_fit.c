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
    opt->edges = 1;
    opt->edge_threshold = 0.02f;
    opt->edge_share = 0.9f;
    opt->edge_gain = 0.8f;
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

/* The triangles a round may split, most residual first (ties: lower index), in a binary max-heap with each
 * triangle's position (HEAP_NONE: not in it). */
#define HEAP_NONE 0xffffffffu

typedef struct refiner {
    ltc_light *l;
    uint32_t *nbr;         /* nbr[3 t + k]: the triangle across edge k (from vertex k to vertex k + 1) */
    unsigned char *split;  /* set when a bisection changes a triangle (index) */
    unsigned char *cons;   /* bit k: edge k of triangle t lies on a side of a map edge (never flipped) */
    float *score;          /* residual energy, halved for each child of a bisection until the next fit */
    float *area;           /* solid angle */
    uint32_t *heap, *pos, heap_n;
    uint32_t *vt;          /* a triangle incident to each vertex */
    unsigned char *vfeat;  /* 1 for a vertex the edge stage placed (not moved again) */
    uint32_t *stack, stack_n; /* the Delaunay flips' queue of edges, 4 t + k */
    uint32_t *cross;       /* the edges a constrained segment crosses, as vertex pairs */
    float min_area;
    uint32_t tmax, vmax;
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

/* bit k of a triangle's constraint flags: edge k (k = 0, 1, 2) */
static unsigned cons_bit(const refiner *R, uint32_t t, int k) { return (R->cons[t] >> k) & 1u; }

/* (Re)write triangle t: vertices, neighbours across its edges, constraint bits (bit k: edge k), score */
static void put_tri(refiner *R, uint32_t t, uint32_t a, uint32_t b, uint32_t c, uint32_t nab, uint32_t nbc,
                    uint32_t nca, unsigned cons, float score)
{
    const float *d = R->l->direction;
    uint32_t *v = &R->l->triangles[3 * t], *n = &R->nbr[3 * t];
    v[0] = a, v[1] = b, v[2] = c;
    n[0] = nab, n[1] = nbc, n[2] = nca;
    R->split[t] = 1;
    R->cons[t] = (unsigned char)cons;
    R->score[t] = score;
    R->area[t] = ltc_sph_solid_angle(&d[3 * a], &d[3 * b], &d[3 * c]);
    R->vt[a] = R->vt[b] = R->vt[c] = t;
}

/* Split the edge k1 of t1 (a -> b), shared with t2 (b -> a at its edge k2), at the new vertex m with direction
 * p (unit, on the arc) and radiance rad: t1 = (a, b, c) becomes (a, m, c) and (m, b, c), t2 = (b, a, d) becomes
 * (b, m, d) and (m, a, d). The halves of a constrained edge stay constrained. */
static uint32_t split_edge(refiner *R, uint32_t t1, int k1, uint32_t t2, int k2, const float p[3], const float rad[3])
{
    ltc_light *l = R->l;
    uint32_t a = l->triangles[3 * t1 + (uint32_t)k1], b = l->triangles[3 * t1 + (uint32_t)(k1 + 1) % 3];
    uint32_t c = l->triangles[3 * t1 + (uint32_t)(k1 + 2) % 3], d = l->triangles[3 * t2 + (uint32_t)(k2 + 2) % 3];
    uint32_t nbc = R->nbr[3 * t1 + (uint32_t)(k1 + 1) % 3], nca = R->nbr[3 * t1 + (uint32_t)(k1 + 2) % 3];
    uint32_t nad = R->nbr[3 * t2 + (uint32_t)(k2 + 1) % 3], ndb = R->nbr[3 * t2 + (uint32_t)(k2 + 2) % 3];
    uint32_t m = l->vertex_count++, n1 = l->triangle_count, n2 = n1 + 1u;
    unsigned cab = cons_bit(R, t1, k1), cbc = cons_bit(R, t1, (k1 + 1) % 3), cca = cons_bit(R, t1, (k1 + 2) % 3);
    unsigned cad = cons_bit(R, t2, (k2 + 1) % 3), cdb = cons_bit(R, t2, (k2 + 2) % 3);
    float h1 = 0.5f * R->score[t1], h2 = 0.5f * R->score[t2];
    l->triangle_count += 2u;
    memcpy(&l->direction[3 * m], p, 3 * sizeof(float));
    memcpy(&l->radiance[3 * m], rad, 3 * sizeof(float));
    R->vfeat[m] = 0;
    put_tri(R, t1, a, m, c, n2, n1, nca, cab | (cca << 2), h1);
    put_tri(R, n1, m, b, c, t2, nbc, t1, cab | (cbc << 1), h1);
    put_tri(R, t2, b, m, d, n1, n2, ndb, cab | (cdb << 2), h2);
    put_tri(R, n2, m, a, d, t1, nad, t2, cab | (cad << 1), h2);
    set_nbr_back(R, nbc, t1, n1);
    set_nbr_back(R, nad, t2, n2);
    R->pos[n1] = R->pos[n2] = HEAP_NONE;
    heap_refresh(R, t1);
    heap_refresh(R, n1);
    heap_refresh(R, t2);
    heap_refresh(R, n2);
    return m;
}

/* Bisect edge k1 of t1 (shared with t2's edge k2) at m = normalize(a + b), the great-circle midpoint (the same
 * bits from either side), its radiance the mean of the edge's. */
static void bisect(refiner *R, uint32_t t1, int k1, uint32_t t2, int k2)
{
    const ltc_light *l = R->l;
    uint32_t a = l->triangles[3 * t1 + (uint32_t)k1], b = l->triangles[3 * t1 + (uint32_t)(k1 + 1) % 3];
    float s[3], p[3] = {0.0f, 0.0f, 1.0f}, rad[3];
    int k;
    for (k = 0; k < 3; k++) {
        s[k] = l->direction[3 * a + (uint32_t)k] + l->direction[3 * b + (uint32_t)k];
        rad[k] = 0.5f * (l->radiance[3 * a + (uint32_t)k] + l->radiance[3 * b + (uint32_t)k]);
    }
    ltc__normalize3(s, p); /* a and b are not antipodal: they share a triangle */
    split_edge(R, t1, k1, t2, k2, p, rad);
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

/* ---- editing the mesh: points, flips, constrained edges ------------------------------------------------ */

#define EDGE_STACK_CAP 4096u /* Delaunay flips waiting to be checked (more are dropped: the mesh stays valid) */
#define EDGE_CROSS_CAP 256u  /* mesh edges one constrained segment may cross (more: the segment is left out) */
#define EDGE_FLIP_ROUNDS 8u  /* a constrained segment's flips: at most this many passes over its crossings */

/* ((b - a) x (c - a)) . a: twice the planar area of abc, positive when it is counter-clockwise from outside
 * (ltc_light_validate's test); from differences, so it keeps its accuracy for small triangles */
static float orient3(const float a[3], const float b[3], const float c[3])
{
    float e1[3], e2[3], n[3];
    int k;
    for (k = 0; k < 3; k++)
        e1[k] = b[k] - a[k], e2[k] = c[k] - a[k];
    ltc__cross3(e1, e2, n);
    return ltc__dot3(n, a);
}

static float dist2(const float a[3], const float b[3])
{
    float d0 = a[0] - b[0], d1 = a[1] - b[1], d2 = a[2] - b[2];
    return d0 * d0 + d1 * d1 + d2 * d2;
}

/* abc is a usable triangle: counter-clockwise with its smallest angle's sine above 1e-4 (a strip along a map edge,
 * 1/8 pixel across runs of at most H / 16 pixels, has 1/64 on a map 128 high and 1/256 on one 512 high; a
 * fold-over or a needle is refused) */
static int tri_ok(const float a[3], const float b[3], const float c[3])
{
    float o = orient3(a, b, c), ab = dist2(a, b), bc = dist2(b, c), ca = dist2(c, a);
    /* the smallest angle is between the two longest sides: sin^2 = o^2 / (their squared lengths' product) */
    float m = ab < bc ? (ab < ca ? bc * ca : ab * bc) : (bc < ca ? ab * ca : ab * bc);
    return o > 0.0f && o * o > 1e-8f * m;
}

static const float *vdir(const refiner *R, uint32_t v) { return &R->l->direction[3 * v]; }

/* (a x b) . p over |a x b|: the signed distance (sine) of p from the great circle through a and b, positive on
 * the left of a -> b (inside a counter-clockwise triangle) */
static float side(const float a[3], const float b[3], const float p[3])
{
    float n[3], l;
    ltc__cross3(a, b, n);
    l = sqrtf(ltc__dot3(n, n));
    return l > 0.0f ? ltc__dot3(n, p) / l : 0.0f;
}

/* The index of vertex v in triangle t, or -1 */
static int vertex_index(const ltc_light *l, uint32_t t, uint32_t v)
{
    int k;
    for (k = 0; k < 3; k++)
        if (l->triangles[3 * t + (uint32_t)k] == v)
            return k;
    return -1;
}

/* The triangle holding p (every edge's side >= 0), walking from `start` across the edge p is farthest outside;
 * if the walk does not end within the triangle count, the triangle whose worst side is largest. */
static uint32_t locate(const refiner *R, uint32_t start, const float p[3])
{
    const ltc_light *l = R->l;
    uint32_t t = start < l->triangle_count ? start : 0u, steps, best = 0;
    float best_s = -2.0f;
    for (steps = 0; steps <= l->triangle_count; steps++) {
        const uint32_t *v = &l->triangles[3 * t];
        float s[3];
        int k, worst = 0;
        for (k = 0; k < 3; k++)
            s[k] = side(vdir(R, v[k]), vdir(R, v[(k + 1) % 3]), p);
        for (k = 1; k < 3; k++)
            if (s[k] < s[worst])
                worst = k;
        if (s[worst] >= 0.0f)
            return t;
        t = R->nbr[3 * t + (uint32_t)worst];
    }
    for (t = 0; t < l->triangle_count; t++) {
        const uint32_t *v = &l->triangles[3 * t];
        float w = 2.0f;
        int k;
        for (k = 0; k < 3; k++) {
            float s = side(vdir(R, v[k]), vdir(R, v[(k + 1) % 3]), p);
            w = s < w ? s : w;
        }
        if (w > best_s)
            best_s = w, best = t;
    }
    return best;
}

static void push_edge(refiner *R, uint32_t t, int k)
{
    if (R->stack_n < EDGE_STACK_CAP)
        R->stack[R->stack_n++] = 4u * t + (uint32_t)k;
}

/* Flip the edge k1 of t1 = (a, b, c), shared with t2 = (b, a, d): they become (a, d, c) and (b, c, d). */
static void flip(refiner *R, uint32_t t1, int k1, uint32_t t2, int k2)
{
    const ltc_light *l = R->l;
    uint32_t a = l->triangles[3 * t1 + (uint32_t)k1], b = l->triangles[3 * t1 + (uint32_t)(k1 + 1) % 3];
    uint32_t c = l->triangles[3 * t1 + (uint32_t)(k1 + 2) % 3], d = l->triangles[3 * t2 + (uint32_t)(k2 + 2) % 3];
    uint32_t nbc = R->nbr[3 * t1 + (uint32_t)(k1 + 1) % 3], nca = R->nbr[3 * t1 + (uint32_t)(k1 + 2) % 3];
    uint32_t nad = R->nbr[3 * t2 + (uint32_t)(k2 + 1) % 3], ndb = R->nbr[3 * t2 + (uint32_t)(k2 + 2) % 3];
    unsigned cbc = cons_bit(R, t1, (k1 + 1) % 3), cca = cons_bit(R, t1, (k1 + 2) % 3);
    unsigned cad = cons_bit(R, t2, (k2 + 1) % 3), cdb = cons_bit(R, t2, (k2 + 2) % 3);
    put_tri(R, t1, a, d, c, nad, t2, nca, cad | (cca << 2), R->score[t1]);
    put_tri(R, t2, b, c, d, nbc, t1, ndb, cbc | (cdb << 2), R->score[t2]);
    set_nbr_back(R, nad, t2, t1);
    set_nbr_back(R, nbc, t1, t2);
}

/* Lawson's flips toward the spherical Delaunay triangulation: an edge ab (not constrained) of (a, b, c) and
 * (b, a, d) is flipped when d is inside abc's circumcircle, (d - a) . ((b - a) x (c - a)) > 0 (beyond the plane of
 * a, b, c), and the flip gives two usable triangles. Runs until the queue is empty. */
static void delaunay_flips(refiner *R)
{
    const ltc_light *l = R->l;
    uint32_t guard = 0;
    while (R->stack_n > 0 && guard++ < 16u * EDGE_STACK_CAP) {
        uint32_t e = R->stack[--R->stack_n], t1 = e >> 2, t2;
        int k1 = (int)(e & 3u), k2;
        const float *a, *b, *c, *d;
        float e1[3], e2[3], n[3], dd[3], in, scale;
        int j;
        if (t1 >= l->triangle_count || cons_bit(R, t1, k1))
            continue;
        t2 = R->nbr[3 * t1 + (uint32_t)k1];
        k2 = edge_index(l, t2, l->triangles[3 * t1 + (uint32_t)(k1 + 1) % 3], l->triangles[3 * t1 + (uint32_t)k1]);
        if (k2 < 0)
            continue;
        a = vdir(R, l->triangles[3 * t1 + (uint32_t)k1]);
        b = vdir(R, l->triangles[3 * t1 + (uint32_t)(k1 + 1) % 3]);
        c = vdir(R, l->triangles[3 * t1 + (uint32_t)(k1 + 2) % 3]);
        d = vdir(R, l->triangles[3 * t2 + (uint32_t)(k2 + 2) % 3]);
        for (j = 0; j < 3; j++)
            e1[j] = b[j] - a[j], e2[j] = c[j] - a[j], dd[j] = d[j] - a[j];
        ltc__cross3(e1, e2, n);
        in = ltc__dot3(n, dd);
        scale = sqrtf(ltc__dot3(n, n) * ltc__dot3(dd, dd));
        if (!(in > 1e-5f * scale) || !tri_ok(a, d, c) || !tri_ok(b, c, d))
            continue;
        flip(R, t1, k1, t2, k2);
        /* t1 = (a, d, c), t2 = (b, c, d): their outer edges */
        push_edge(R, t1, 0);
        push_edge(R, t1, 2);
        push_edge(R, t2, 0);
        push_edge(R, t2, 2);
    }
    R->stack_n = 0;
}

/* Move vertex w to p when every triangle around it stays usable; 1 when moved. */
static int move_vertex(refiner *R, uint32_t w, const float p[3])
{
    const ltc_light *l = R->l;
    uint32_t t = R->vt[w], t0 = t, steps = 0;
    do {
        int k = vertex_index(l, t, w);
        const float *b, *c;
        if (k < 0 || steps++ > l->triangle_count)
            return 0;
        b = vdir(R, l->triangles[3 * t + (uint32_t)(k + 1) % 3]);
        c = vdir(R, l->triangles[3 * t + (uint32_t)(k + 2) % 3]);
        if (!tri_ok(p, b, c))
            return 0;
        t = R->nbr[3 * t + (uint32_t)(k + 2) % 3]; /* across the edge into w: the next triangle around it */
    } while (t != t0);
    memcpy(&R->l->direction[3 * w], p, 3 * sizeof(float));
    t = t0;
    do { /* the triangles' solid angles, and their outer edges for the Delaunay flips */
        int k = vertex_index(l, t, w);
        const uint32_t *v = &l->triangles[3 * t];
        R->area[t] = ltc_sph_solid_angle(vdir(R, v[0]), vdir(R, v[1]), vdir(R, v[2]));
        push_edge(R, t, (k + 1) % 3);
        t = R->nbr[3 * t + (uint32_t)(k + 2) % 3];
    } while (t != t0);
    return 1;
}

/* Insert the point p (unit): an existing vertex within sqrt(snap2) (chord) that no map edge placed is moved onto
 * it, else the triangle holding it is split in three (or, when p is too close to one of its edges for three
 * usable triangles, that edge in two); then Delaunay flips. Returns the vertex, or UINT32_MAX when the point
 * cannot be placed (no room, or no usable triangles); *how: 0 a new vertex, 1 a moved one, 2 a vertex already
 * there. *hint: where the search starts and the last triangle. */
static uint32_t insert_point(refiner *R, const float p[3], float snap2, uint32_t *hint, int *how)
{
    ltc_light *l = R->l;
    uint32_t t = locate(R, *hint, p), v[3], m;
    const float *d[3];
    static const float zero[3] = {0.0f, 0.0f, 0.0f};
    int k, nearest = -1;
    float best = snap2;
    *how = 0;
    for (k = 0; k < 3; k++) {
        float q;
        v[k] = l->triangles[3 * t + (uint32_t)k];
        d[k] = vdir(R, v[k]);
        q = dist2(d[k], p);
        if (q == 0.0f) {
            *how = 2;
            return v[k];
        }
        if (!R->vfeat[v[k]] && q < best)
            best = q, nearest = k;
    }
    *hint = t;
    if (nearest >= 0 && move_vertex(R, v[nearest], p)) {
        R->vfeat[v[nearest]] = 1;
        *how = 1;
        delaunay_flips(R);
        return v[nearest];
    }
    R->stack_n = 0;
    if (l->triangle_count + 2u > R->tmax || l->vertex_count + 1u > R->vmax)
        return UINT32_MAX;
    if (tri_ok(d[0], d[1], p) && tri_ok(d[1], d[2], p) && tri_ok(d[2], d[0], p)) {
        uint32_t n1 = l->triangle_count, n2 = n1 + 1u, nab = R->nbr[3 * t], nbc = R->nbr[3 * t + 1u];
        uint32_t nca = R->nbr[3 * t + 2u];
        unsigned c0 = cons_bit(R, t, 0), c1 = cons_bit(R, t, 1), c2 = cons_bit(R, t, 2);
        m = l->vertex_count++;
        l->triangle_count += 2u;
        memcpy(&l->direction[3 * m], p, 3 * sizeof(float));
        memcpy(&l->radiance[3 * m], zero, 3 * sizeof(float));
        put_tri(R, t, v[0], v[1], m, nab, n1, n2, c0, 0.0f);
        put_tri(R, n1, v[1], v[2], m, nbc, n2, t, c1, 0.0f);
        put_tri(R, n2, v[2], v[0], m, nca, t, n1, c2, 0.0f);
        set_nbr_back(R, nbc, t, n1);
        set_nbr_back(R, nca, t, n2);
        R->pos[n1] = R->pos[n2] = HEAP_NONE;
        push_edge(R, t, 0);
        push_edge(R, n1, 0);
        push_edge(R, n2, 0);
    } else {
        /* on (or next to) an edge: split the edge nearest p if the four triangles are usable */
        uint32_t t2;
        int e = 0, e2;
        float s0 = side(d[0], d[1], p), s1 = side(d[1], d[2], p), s2 = side(d[2], d[0], p);
        const float *o;
        e = s0 <= s1 && s0 <= s2 ? 0 : s1 <= s2 ? 1 : 2;
        t2 = R->nbr[3 * t + (uint32_t)e];
        e2 = edge_index(l, t2, v[(e + 1) % 3], v[e]);
        if (e2 < 0)
            return UINT32_MAX;
        o = vdir(R, l->triangles[3 * t2 + (uint32_t)(e2 + 2) % 3]);
        if (!tri_ok(d[e], p, d[(e + 2) % 3]) || !tri_ok(p, d[(e + 1) % 3], d[(e + 2) % 3]) ||
            !tri_ok(d[(e + 1) % 3], p, o) || !tri_ok(p, d[e], o))
            return UINT32_MAX;
        m = split_edge(R, t, e, t2, e2, p, zero);
        push_edge(R, t, 2);
        push_edge(R, l->triangle_count - 2u, 1);
        push_edge(R, t2, 2);
        push_edge(R, l->triangle_count - 1u, 1);
    }
    R->vfeat[m] = 1;
    delaunay_flips(R);
    return m;
}

/* The triangle and edge index of the directed edge a -> b, found around a; 0 when there is none. */
static int find_edge(const refiner *R, uint32_t a, uint32_t b, uint32_t *tout, int *kout)
{
    const ltc_light *l = R->l;
    uint32_t t = R->vt[a], t0 = t, steps = 0;
    do {
        int k = vertex_index(l, t, a);
        if (k < 0 || steps++ > l->triangle_count)
            return 0;
        if (l->triangles[3 * t + (uint32_t)(k + 1) % 3] == b) {
            *tout = t, *kout = k;
            return 1;
        }
        t = R->nbr[3 * t + (uint32_t)(k + 2) % 3];
    } while (t != t0);
    return 0;
}

static void set_constrained(refiner *R, uint32_t t, int k)
{
    uint32_t t2 = R->nbr[3 * t + (uint32_t)k];
    int k2 = edge_index(R->l, t2, R->l->triangles[3 * t + (uint32_t)(k + 1) % 3], R->l->triangles[3 * t + (uint32_t)k]);
    R->cons[t] |= (unsigned char)(1u << k);
    if (k2 >= 0)
        R->cons[t2] |= (unsigned char)(1u << k2);
}

/* 1 when the arcs ab and xy cross at a point inside both (neighbouring arcs of a small region) */
static int arcs_cross(const float a[3], const float b[3], const float x[3], const float y[3])
{
    float sx = side(a, b, x), sy = side(a, b, y), sa = side(x, y, a), sb = side(x, y, b);
    return ((sx > 0.0f && sy < 0.0f) || (sx < 0.0f && sy > 0.0f)) &&
           ((sa > 0.0f && sb < 0.0f) || (sa < 0.0f && sb > 0.0f));
}

/* Make a -> b an edge of the mesh and mark it constrained: the mesh edges it crosses are flipped away (Sloan
 * 1993; each flip needs a strictly convex quadrilateral), then Delaunay flips around the new edges. 0 when it
 * cannot be done (it would cross a constrained edge or pass through a vertex, crosses too many edges, or the
 * flips do not clear it); the mesh is valid either way. */
static int insert_segment(refiner *R, uint32_t a, uint32_t b)
{
    const ltc_light *l = R->l;
    const float *pa = vdir(R, a), *pb = vdir(R, b);
    uint32_t t, t0, n = 0, head = 0, count, steps = 0, p = 0, q = 0, pass;
    int k;
    if (a == b)
        return 0;
    if (find_edge(R, a, b, &t, &k)) {
        set_constrained(R, t, k);
        return 1;
    }
    /* the triangle (a, p, q) around a whose wedge holds b; its edge p -> q is the first one crossed */
    t = t0 = R->vt[a];
    for (;;) {
        int i = vertex_index(l, t, a);
        if (i < 0 || steps++ > l->triangle_count)
            return 0;
        p = l->triangles[3 * t + (uint32_t)(i + 1) % 3];
        q = l->triangles[3 * t + (uint32_t)(i + 2) % 3];
        if (side(pa, vdir(R, p), pb) > 0.0f && side(vdir(R, q), pa, pb) > 0.0f && side(vdir(R, p), vdir(R, q), pb) < 0.0f)
            break;
        t = R->nbr[3 * t + (uint32_t)(i + 2) % 3];
        if (t == t0)
            return 0; /* b lies along an edge out of a: it passes through a vertex */
    }
    /* walk across the edges the segment crosses, p on its right, q on its left */
    for (;;) {
        uint32_t u;
        int e = edge_index(l, t, p, q), e2;
        float s;
        if (e < 0 || n >= EDGE_CROSS_CAP)
            return 0;
        if (cons_bit(R, t, e))
            return 0;
        R->cross[2 * n] = p, R->cross[2 * n + 1] = q, n++;
        u = R->nbr[3 * t + (uint32_t)e];
        e2 = edge_index(l, u, q, p);
        if (e2 < 0)
            return 0;
        t = u;
        u = l->triangles[3 * t + (uint32_t)(e2 + 2) % 3];
        if (u == b)
            break;
        s = side(pa, pb, vdir(R, u));
        if (s == 0.0f)
            return 0;
        if (s < 0.0f)
            p = u;
        else
            q = u;
    }
    /* flip them away: a crossing edge in a convex quadrilateral is flipped; if the new edge still crosses it goes
     * back in the queue */
    count = n;
    for (pass = 0; count > 0 && pass < EDGE_FLIP_ROUNDS * (n + 4u); pass++) {
        uint32_t u = R->cross[2 * head], v = R->cross[2 * head + 1], t2, x, y;
        int e, e2;
        head = head + 1u == n ? 0u : head + 1u;
        count--;
        if (!find_edge(R, u, v, &t, &e))
            return 0;
        if (cons_bit(R, t, e))
            return 0;
        t2 = R->nbr[3 * t + (uint32_t)e];
        e2 = edge_index(l, t2, v, u);
        if (e2 < 0)
            return 0;
        x = l->triangles[3 * t + (uint32_t)(e + 2) % 3];
        y = l->triangles[3 * t2 + (uint32_t)(e2 + 2) % 3];
        if (tri_ok(vdir(R, u), vdir(R, y), vdir(R, x)) && tri_ok(vdir(R, v), vdir(R, x), vdir(R, y))) {
            flip(R, t, e, t2, e2);
            if ((x == a || x == b || y == a || y == b) || !arcs_cross(pa, pb, vdir(R, x), vdir(R, y)))
                continue;
            u = x, v = y;
        }
        /* back in the queue (the slot just freed, at the tail) */
        {
            uint32_t tail = head + count >= n ? head + count - n : head + count;
            R->cross[2 * tail] = u, R->cross[2 * tail + 1] = v;
            count++;
        }
    }
    if (count > 0 || !find_edge(R, a, b, &t, &k))
        return 0;
    set_constrained(R, t, k);
    /* Delaunay flips around the triangles beside the new edge */
    {
        uint32_t t2 = R->nbr[3 * t + (uint32_t)k];
        push_edge(R, t, (k + 1) % 3);
        push_edge(R, t, (k + 2) % 3);
        push_edge(R, t2, 0);
        push_edge(R, t2, 1);
        push_edge(R, t2, 2);
        delaunay_flips(R);
    }
    return 1;
}

/* ---- the map's edges: pixel boundaries with a large step ------------------------------------------------- */

/* The map is piecewise constant, so its edges are runs of pixel boundaries: corner (x, y) of the pixel grid is
 * at image coordinates (x, y) (x = 0..W-1 around, wrapping; y = 0..H top to bottom; rows 0 and H are the poles).
 * A boundary segment is an edge when the squared RGB step across it is at least tau times the map's mean squared
 * radiance (solid-angle weighted). Edges touching a pole row are left out. The edge segments form a graph on the
 * corners; its chains (between corners of degree 1, 3 or 4, or closed loops) are simplified into straight runs
 * between kept corners, each run within `tol` pixels of the chain's corners, at most `lmax` pixels long and with
 * its great-circle arc within `bow` pixels of the straight run. Each kept run becomes two constrained mesh edges,
 * one on either side of the run, `eps` pixels from it, so that the step sits in a thin strip no sample reaches. */

#define EG_RIGHT 1u   /* the segment (x, y) -> (x + 1, y) */
#define EG_DOWN 2u    /* the segment (x, y) -> (x, y + 1) */
#define EG_SEEN_R 4u  /* walked */
#define EG_SEEN_D 8u
#define EG_LADDER_TAU 8u  /* thresholds tried: tau, 4 tau, 16 tau, ... */
#define EG_LADDER_TOL 3u  /* tolerances tried at each: 0, 0.75, 1.5 pixels */

typedef struct edge_graph {
    uint32_t W, H;
    unsigned char *flag;          /* per corner, at y W + x */
    uint32_t *key, *key_node, nkey; /* corners of degree 1, 3, 4 in scan order, and their nodes */
    int32_t *nx, *ny;             /* kept nodes: a corner, x as the chain that made it saw it (unwrapped) */
    uint32_t nn, cap;             /* nodes; capacity of nodes and of edges */
    uint32_t *e0, *e1;            /* edges: node indices */
    int32_t *edx, *edy;           /* the edge's step from e0 to e1 in pixels */
    uint32_t ne, emax;            /* edges; the most allowed (the vertex allowance over 2) */
    uint32_t *vert;               /* per edge 4 mesh vertices: end 0 after / before, end 1 after / before */
    uint32_t *nstart, *inc;       /* incidences (2 e + end) bucketed by node */
    int32_t *win;                 /* the simplifier's corners since its anchor (x, y pairs) */
    uint32_t wcap, wn;
    int32_t ax, ay;               /* the anchor */
    uint32_t anode;
    float tol, lmax, bow;
    int store, overflow;
} edge_graph;

/* The graph's arrays, in allocation order: the one table graph_bytes and graph_alloc both read */
#define EG_ARRAYS 13

typedef struct graph_array {
    void **p;
    size_t count, size;
} graph_array;

static void graph_layout(edge_graph *G, uint32_t W, uint32_t H, uint32_t cap, graph_array a[EG_ARRAYS])
{
    const size_t c = cap;
    int k = 0;
    memset(G, 0, sizeof *G);
    G->W = W, G->H = H, G->cap = cap;
    G->wcap = 2u * (H / 16u + 4u) + 4u; /* a run's corners: at most twice its longest length, H / 16 or 4 */
#define EG_ARRAY(ptr, n, sz) (a[k].p = (void **)(ptr), a[k].count = (n), a[k].size = (sz), k++)
    EG_ARRAY(&G->flag, (size_t)W * (H + 1u), 1);
    EG_ARRAY(&G->key, c, sizeof(uint32_t));
    EG_ARRAY(&G->key_node, c, sizeof(uint32_t));
    EG_ARRAY(&G->nx, c, sizeof(int32_t));
    EG_ARRAY(&G->ny, c, sizeof(int32_t));
    EG_ARRAY(&G->e0, c, sizeof(uint32_t));
    EG_ARRAY(&G->e1, c, sizeof(uint32_t));
    EG_ARRAY(&G->edx, c, sizeof(int32_t));
    EG_ARRAY(&G->edy, c, sizeof(int32_t));
    EG_ARRAY(&G->vert, c * 4u, sizeof(uint32_t));
    EG_ARRAY(&G->nstart, c + 1u, sizeof(uint32_t));
    EG_ARRAY(&G->inc, c * 2u, sizeof(uint32_t));
    EG_ARRAY(&G->win, (size_t)G->wcap * 2u, sizeof(int32_t));
#undef EG_ARRAY
}

static size_t graph_bytes(size_t off, uint32_t W, uint32_t H, uint32_t cap)
{
    edge_graph G;
    graph_array a[EG_ARRAYS];
    int k;
    graph_layout(&G, W, H, cap, a);
    for (k = 0; k < EG_ARRAYS; k++)
        off = cost_add(off, a[k].count, a[k].size);
    return off;
}

static ltc_status graph_alloc(edge_graph *G, uint32_t W, uint32_t H, uint32_t cap, ltc_arena *arena)
{
    graph_array a[EG_ARRAYS];
    ltc_status st = LTC_OK;
    int k;
    graph_layout(G, W, H, cap, a);
    for (k = 0; k < EG_ARRAYS && st == LTC_OK; k++)
        st = ltc_arena_alloc_array(arena, a[k].count, a[k].size, 0, a[k].p);
    return st;
}

/* the unit direction of image point (x, y) (texture.h's mapping; x may be outside 0..W) */
static void pixel_dir(uint32_t W, uint32_t H, float x, float y, float d[3])
{
    float el = (0.5f - y / (float)H) * LTC__PI_F, az = (0.5f - x / (float)W) * 2.0f * LTC__PI_F;
    float ce = cosf(el);
    d[0] = ce * cosf(az), d[1] = ce * sinf(az), d[2] = sinf(el);
}

static unsigned char *corner(const edge_graph *G, int32_t x, int32_t y)
{
    int32_t W = (int32_t)G->W, xx = x % W;
    return &G->flag[(size_t)y * G->W + (size_t)(xx < 0 ? xx + W : xx)];
}

/* the segment from (x, y) in direction dir (0 right, 1 down, 2 left, 3 up): its corner's flag byte and bits */
static unsigned char *segment(const edge_graph *G, int32_t x, int32_t y, int dir, unsigned *bit)
{
    if (dir == 0 || dir == 1) {
        *bit = dir == 0 ? EG_RIGHT : EG_DOWN;
        return corner(G, x, y);
    }
    if (dir == 2) {
        *bit = EG_RIGHT;
        return corner(G, x - 1, y);
    }
    *bit = EG_DOWN;
    return y > 0 ? corner(G, x, y - 1) : NULL;
}

static int seg_at(const edge_graph *G, int32_t x, int32_t y, int dir)
{
    unsigned bit;
    const unsigned char *f = segment(G, x, y, dir, &bit);
    return f && (*f & bit);
}

static int seg_seen(const edge_graph *G, int32_t x, int32_t y, int dir)
{
    unsigned bit;
    const unsigned char *f = segment(G, x, y, dir, &bit);
    return f && (*f & (bit << 2));
}

static void seg_mark(edge_graph *G, int32_t x, int32_t y, int dir)
{
    unsigned bit;
    unsigned char *f = segment(G, x, y, dir, &bit);
    if (f)
        *f |= (unsigned char)(bit << 2);
}

/* the edge segments at corner (x, y), 0 <= x < W, 1 <= y < H (right, down, left, up) */
static int degree(const edge_graph *G, int32_t x, int32_t y)
{
    const unsigned char *f = G->flag + (size_t)y * G->W;
    uint32_t xl = x > 0 ? (uint32_t)x - 1u : G->W - 1u;
    return (f[x] & EG_RIGHT) + ((f[x] & EG_DOWN) >> 1) + (f[xl] & EG_RIGHT) + ((f[(int32_t)x - (int32_t)G->W] & EG_DOWN) >> 1);
}

static const int32_t dir_dx[4] = {1, 0, -1, 0}, dir_dy[4] = {0, 1, 0, -1};

/* Mark the edge segments for threshold thr (on the squared RGB step); the walked bits are cleared. */
static void graph_mark(edge_graph *G, const ltc_image *map, float thr)
{
    const uint32_t W = G->W, H = G->H, C = map->channels;
    uint32_t x, y;
    memset(G->flag, 0, (size_t)W * (H + 1u));
    for (y = 1; y < H; y++)
        for (x = 0; x < W; x++) {
            const float *up = map->data + ((size_t)(y - 1u) * W + x) * C, *dn = map->data + ((size_t)y * W + x) * C;
            const float *rt = map->data + ((size_t)y * W + (x + 1u == W ? 0u : x + 1u)) * C;
            float dv = 0.0f, dh = 0.0f;
            int c;
            for (c = 0; c < 3; c++) {
                dv += (up[c] - dn[c]) * (up[c] - dn[c]);
                dh += (dn[c] - rt[c]) * (dn[c] - rt[c]);
            }
            if (dv >= thr)
                G->flag[(size_t)y * W + x] |= EG_RIGHT; /* between pixel rows y - 1 and y */
            if (y + 1u < H && dh >= thr)  /* between columns x and x + 1 of pixel row y: from corner (x + 1, y) */
                G->flag[(size_t)y * W + (x + 1u == W ? 0u : x + 1u)] |= EG_DOWN;
        }
}

/* ---- simplifying a chain into runs ---- */

static uint32_t graph_node(edge_graph *G, int32_t x, int32_t y)
{
    if (G->nn >= G->cap) {
        G->overflow = 1;
        return 0;
    }
    if (G->store)
        G->nx[G->nn] = x, G->ny[G->nn] = y;
    return G->nn++;
}

static void graph_edge(edge_graph *G, uint32_t a, uint32_t b, int32_t dx, int32_t dy)
{
    if (G->ne >= G->emax) {
        G->overflow = 1;
        return;
    }
    if (G->store)
        G->e0[G->ne] = a, G->e1[G->ne] = b, G->edx[G->ne] = dx, G->edy[G->ne] = dy;
    G->ne++;
}

/* the run from the anchor to (x, y) keeps every corner since the anchor within tol, is at most lmax long, and its
 * great-circle arc's midpoint is within bow of the run's */
static int run_ok(const edge_graph *G, int32_t x, int32_t y)
{
    int64_t dx = (int64_t)x - G->ax, dy = (int64_t)y - G->ay, L2 = dx * dx + dy * dy;
    uint32_t i;
    if (G->wn == 0)
        return 1;
    if ((float)L2 > G->lmax * G->lmax || G->wn >= G->wcap)
        return 0;
    for (i = 0; i < G->wn; i++) {
        int64_t cx = (int64_t)G->win[2 * i] - G->ax, cy = (int64_t)G->win[2 * i + 1] - G->ay;
        int64_t cr = dx * cy - dy * cx, dot = cx * dx + cy * dy;
        if (dot < 0 || dot > L2)
            return 0;
        if (G->tol == 0.0f ? cr != 0 : (float)cr * (float)cr > G->tol * G->tol * (float)L2)
            return 0;
    }
    if (dx != 0) { /* meridians are great circles; elsewhere compare the arc's midpoint with the run's */
        float pa[3], pb[3], m[3], u[3] = {0.0f, 0.0f, 1.0f}, xm, ym, xc, yc, el, az;
        pixel_dir(G->W, G->H, (float)G->ax, (float)G->ay, pa);
        pixel_dir(G->W, G->H, (float)x, (float)y, pb);
        m[0] = pa[0] + pb[0], m[1] = pa[1] + pb[1], m[2] = pa[2] + pb[2];
        if (!ltc__normalize3(m, u))
            return 0;
        el = atan2f(u[2], sqrtf(u[0] * u[0] + u[1] * u[1]));
        az = atan2f(u[1], u[0]);
        xc = 0.5f * ((float)G->ax + (float)x), yc = 0.5f * ((float)G->ay + (float)y);
        ym = (0.5f - el / LTC__PI_F) * (float)G->H;
        xm = (0.5f - az / (2.0f * LTC__PI_F)) * (float)G->W;
        xm += (float)G->W * floorf((xc - xm) / (float)G->W + 0.5f);
        if ((xm - xc) * (xm - xc) + (ym - yc) * (ym - yc) > G->bow * G->bow)
            return 0;
    }
    return 1;
}

static void simp_begin(edge_graph *G, int32_t x, int32_t y, uint32_t node)
{
    G->ax = x, G->ay = y, G->anode = node, G->wn = 0;
}

/* the run from the anchor to the window's last corner is kept; that corner becomes the anchor */
static void simp_cut(edge_graph *G)
{
    int32_t kx = G->win[2 * (G->wn - 1u)], ky = G->win[2 * (G->wn - 1u) + 1u];
    uint32_t k = graph_node(G, kx, ky);
    graph_edge(G, G->anode, k, kx - G->ax, ky - G->ay);
    simp_begin(G, kx, ky, k);
}

static void simp_push(edge_graph *G, int32_t x, int32_t y)
{
    if (!run_ok(G, x, y))
        simp_cut(G);
    G->win[2 * G->wn] = x, G->win[2 * G->wn + 1u] = y;
    G->wn++;
}

static void simp_end(edge_graph *G, int32_t x, int32_t y, uint32_t node)
{
    if (!run_ok(G, x, y))
        simp_cut(G);
    graph_edge(G, G->anode, node, x - G->ax, y - G->ay);
}

static uint32_t key_lookup(const edge_graph *G, uint32_t id)
{
    uint32_t lo = 0, hi = G->nkey;
    while (lo < hi) {
        uint32_t mid = lo + (hi - lo) / 2u;
        if (G->key[mid] < id)
            lo = mid + 1u;
        else
            hi = mid;
    }
    return lo < G->nkey && G->key[lo] == id ? G->key_node[lo] : UINT32_MAX;
}

/* Walk the chain leaving corner (x0, y0) (node n0) in direction dir, to a key corner or back to (x0, y0). */
static void walk_chain(edge_graph *G, int32_t x0, int32_t y0, uint32_t n0, int dir)
{
    int32_t x = x0, y = y0, ux = x0;
    simp_begin(G, x0, y0, n0);
    for (;;) {
        int d;
        seg_mark(G, x, y, dir);
        x += dir_dx[dir], y += dir_dy[dir], ux += dir_dx[dir];
        x = x < 0 ? x + (int32_t)G->W : x >= (int32_t)G->W ? x - (int32_t)G->W : x;
        if (degree(G, x, y) != 2) {
            uint32_t n = key_lookup(G, (uint32_t)y * G->W + (uint32_t)x);
            simp_end(G, ux, y, n == UINT32_MAX ? 0u : n);
            return;
        }
        if (x == x0 && y == y0) {
            simp_end(G, ux, y, n0);
            return;
        }
        simp_push(G, ux, y);
        for (d = 0; d < 4; d++)
            if (d != ((dir + 2) & 3) && seg_at(G, x, y, d) && !seg_seen(G, x, y, d))
                break;
        if (d == 4) { /* not reached: a corner of degree 2 has one other segment */
            simp_end(G, ux, y, graph_node(G, ux, y));
            return;
        }
        dir = d;
    }
}

/* Walk every chain (marks set by graph_mark): from the key corners in scan order, then the closed loops. Nodes
 * and edges are stored when G->store, else only counted; G->overflow when they pass their capacities. */
static void graph_walk(edge_graph *G)
{
    const uint32_t W = G->W, H = G->H;
    uint32_t x, y, i;
    int d;
    G->nn = G->ne = G->nkey = 0;
    G->overflow = 0;
    for (y = 1; y < H && !G->overflow; y++)
        for (x = 0; x < W; x++) {
            int deg = degree(G, (int32_t)x, (int32_t)y);
            if (deg == 0 || deg == 2)
                continue;
            if (G->nkey >= G->cap) {
                G->overflow = 1;
                break;
            }
            G->key[G->nkey] = y * W + x;
            G->key_node[G->nkey] = graph_node(G, (int32_t)x, (int32_t)y);
            G->nkey++;
        }
    for (i = 0; i < G->nkey && !G->overflow; i++) {
        int32_t kx = (int32_t)(G->key[i] % W), ky = (int32_t)(G->key[i] / W);
        for (d = 0; d < 4 && !G->overflow; d++)
            if (seg_at(G, kx, ky, d) && !seg_seen(G, kx, ky, d))
                walk_chain(G, kx, ky, G->key_node[i], d);
    }
    for (y = 1; y < H && !G->overflow; y++)
        for (x = 0; x < W && !G->overflow; x++)
            for (d = 0; d < 2; d++)
                if (seg_at(G, (int32_t)x, (int32_t)y, d) && !seg_seen(G, (int32_t)x, (int32_t)y, d)) {
                    uint32_t n = graph_node(G, (int32_t)x, (int32_t)y);
                    if (!G->overflow)
                        walk_chain(G, (int32_t)x, (int32_t)y, n, d);
                    break;
                }
}

/* half-plane then cross product: the angle order of integer directions, counter-clockwise from +x */
static int dir_before(int32_t ax, int32_t ay, int32_t bx, int32_t by)
{
    int ha = ay < 0 || (ay == 0 && ax < 0), hb = by < 0 || (by == 0 && bx < 0);
    if (ha != hb)
        return ha < hb;
    return (int64_t)ax * by - (int64_t)ay * bx > 0;
}

static void inc_dir(const edge_graph *G, uint32_t q, int32_t *dx, int32_t *dy)
{
    uint32_t e = q >> 1;
    int32_t s = (q & 1u) ? -1 : 1;
    *dx = s * G->edx[e], *dy = s * G->edy[e];
}

/* Bucket the incidences by node and sort each node's by angle. */
static void graph_sectors(edge_graph *G)
{
    uint32_t i, e;
    memset(G->nstart, 0, ((size_t)G->nn + 1u) * sizeof(uint32_t));
    for (e = 0; e < G->ne; e++)
        G->nstart[G->e0[e] + 1u]++, G->nstart[G->e1[e] + 1u]++;
    for (i = 0; i < G->nn; i++)
        G->nstart[i + 1u] += G->nstart[i];
    for (e = 0; e < G->ne; e++) {
        G->inc[G->nstart[G->e0[e]]++] = 2u * e;
        G->inc[G->nstart[G->e1[e]]++] = 2u * e + 1u;
    }
    for (i = G->nn; i > 0; i--)
        G->nstart[i] = G->nstart[i - 1u];
    G->nstart[0] = 0;
    for (i = 0; i < G->nn; i++) { /* insertion sort: a node has at most 4 incidences */
        uint32_t b = G->nstart[i], n = G->nstart[i + 1u] - b, j, k;
        for (j = 1; j < n; j++) {
            uint32_t q = G->inc[b + j];
            int32_t qx, qy;
            inc_dir(G, q, &qx, &qy);
            for (k = j; k > 0; k--) {
                int32_t px, py;
                inc_dir(G, G->inc[b + k - 1u], &px, &py);
                if (!dir_before(qx, qy, px, py))
                    break;
                G->inc[b + k] = G->inc[b + k - 1u];
            }
            G->inc[b + k] = q;
        }
    }
}

/* The image position of the vertex of node i's sector from incidence j to the next (counter-clockwise): eps from
 * both runs along the sector's bisector (at most 4 eps away; the node itself for a chain's end). */
static void sector_point(const edge_graph *G, uint32_t i, uint32_t j, float eps, float *x, float *y)
{
    uint32_t b = G->nstart[i], n = G->nstart[i + 1u] - b;
    int32_t ax, ay, bx, by;
    float la, lb, nax, nay, nbx, nby, den, mx, my, ml;
    *x = (float)G->nx[i], *y = (float)G->ny[i];
    if (n < 2u)
        return;
    inc_dir(G, G->inc[b + j], &ax, &ay);
    inc_dir(G, G->inc[b + (j + 1u) % n], &bx, &by);
    la = sqrtf((float)ax * (float)ax + (float)ay * (float)ay);
    lb = sqrtf((float)bx * (float)bx + (float)by * (float)by);
    nax = -(float)ay / la, nay = (float)ax / la; /* a turned toward the sector */
    nbx = (float)by / lb, nby = -(float)bx / lb; /* b turned toward the sector */
    den = 1.0f + nax * nbx + nay * nby;          /* 1 - cos(sector angle) */
    mx = nax + nbx, my = nay + nby;
    ml = sqrtf(mx * mx + my * my);
    if (!(ml > 1e-6f)) {
        /* a straight-back pair cannot occur between distinct runs; keep the node */
        return;
    }
    if (den < 0.25f * ml) /* miter longer than 4: a sharp spike */
        den = 0.25f * ml;
    *x += eps * mx / den, *y += eps * my / den;
}

/* ---- the edge stage ---- */

/* the map's mean squared radiance over the sphere, sum_p Omega_p |m_p|^2 / (4 pi) (RGB summed) */
static float mean_square(const ltc_image *map)
{
    float e = 0.0f, ec = 0.0f;
    uint32_t i, j;
    for (i = 0; i < map->height; i++) {
        float row = 0.0f;
        for (j = 0; j < map->width; j++) {
            const float *p = map->data + ((size_t)i * map->width + j) * map->channels;
            row += p[0] * p[0] + p[1] * p[1] + p[2] * p[2];
        }
        kahan_add(&e, &ec, ltc_equirect_pixel_solid_angle(map->width, map->height, i) * row);
    }
    return e / (4.0f * LTC__PI_F);
}

/* Which of the map's edges to follow: segments whose squared step is at least tau times the map's mean square,
 * runs within tol pixels of them. */
typedef struct edge_choice {
    float tau, tol;
} edge_choice;

static const float edge_tols[EG_LADDER_TOL] = {0.0f, 0.75f, 1.5f};

/* The first threshold tau0 4^i (i = 0..7) and tolerance 0, 0.75, 1.5 pixels whose runs need at most the graph's
 * allowance (2 emax vertices), with the tolerance as the inner loop (finer thresholds first: more of the map's
 * edges, simplified) or as the outer one (exact runs first: fewer edges, every pixel corner kept). 0 when none. */
static int edge_choose(edge_graph *G, const ltc_image *map, float ebar, float tau0, int tol_outer, edge_choice *c)
{
    unsigned i, j, ni = tol_outer ? EG_LADDER_TOL : EG_LADDER_TAU, nj = tol_outer ? EG_LADDER_TAU : EG_LADDER_TOL;
    for (i = 0; i < ni; i++)
        for (j = 0; j < nj; j++) {
            unsigned it = tol_outer ? j : i, jt = tol_outer ? i : j, k;
            float tau = tau0;
            for (k = 0; k < it; k++)
                tau *= 4.0f;
            G->tol = edge_tols[jt];
            graph_mark(G, map, tau * ebar);
            G->store = 0;
            graph_walk(G);
            if (G->ne == 0 && !G->overflow) {
                if (tol_outer)
                    break; /* no edges at this threshold, nor at any higher one */
                return 0;
            }
            if (!G->overflow) {
                c->tau = tau, c->tol = edge_tols[jt];
                return 1;
            }
        }
    return 0;
}

/* Put mesh edges on both sides of the chosen runs (header comment): the vertices of every node's sectors are
 * inserted (or existing ones moved onto them), then the constrained edges. */
static void edge_insert(refiner *R, edge_graph *G, const ltc_image *map, float ebar, float eps, const edge_choice *c,
                        ltc_light_refine_stats *rs)
{
    const uint32_t W = map->width, H = map->height;
    float px = LTC__PI_F / (float)H, snap2 = 2.25f * px * px;
    uint32_t i, e, hint = 0;
    G->tol = c->tol;
    graph_mark(G, map, c->tau * ebar);
    G->store = 1;
    graph_walk(G);
    if (G->overflow || G->ne == 0)
        return;
    graph_sectors(G);
    rs->edge_threshold = c->tau;
    rs->edge_tolerance = c->tol;
    rs->edge_runs = G->ne;
    /* the vertices: one per sector of every node */
    for (i = 0; i < G->nn; i++) {
        uint32_t b = G->nstart[i], n = G->nstart[i + 1u] - b, sv[4], j;
        n = n < 4u ? n : 4u; /* a corner has at most 4 segments (the rest, if any, would keep no vertex) */
        for (j = 0; j < n; j++) {
            float x, y, d[3];
            int how;
            sector_point(G, i, j, eps, &x, &y);
            pixel_dir(W, H, x, y, d);
            sv[j] = insert_point(R, d, snap2, &hint, &how);
            if (sv[j] == UINT32_MAX)
                rs->edge_points_failed++;
            else if (how == 1)
                rs->edge_snapped++;
            else if (how == 0)
                rs->edge_vertices++;
        }
        for (j = 0; j < n; j++) {
            uint32_t q = G->inc[b + j];
            G->vert[4u * (q >> 1) + 2u * (q & 1u)] = sv[j];
            G->vert[4u * (q >> 1) + 2u * (q & 1u) + 1u] = sv[(j + n - 1u) % n];
        }
    }
    /* the constrained edges: both sides of every run */
    for (e = 0; e < G->ne; e++) {
        const uint32_t *v = &G->vert[4u * e];
        uint32_t side_a[2], side_b[2];
        int k;
        side_a[0] = v[0], side_a[1] = v[3];
        side_b[0] = v[1], side_b[1] = v[2];
        for (k = 0; k < 2; k++) {
            const uint32_t *sd = k ? side_b : side_a;
            if (sd[0] == UINT32_MAX || sd[1] == UINT32_MAX || sd[0] == sd[1])
                continue;
            if (insert_segment(R, sd[0], sd[1]))
                rs->edge_segments++;
            else
                rs->edge_segments_failed++;
        }
    }
}

/* the refinement's own arrays, the edge stage's graph, then the fit's workspace at the capacities */
static size_t refine_bytes(const grid *g, uint32_t vcap, uint32_t tcap)
{
    size_t off = cost_add(0, (size_t)tcap * 3u, sizeof(uint32_t)); /* neighbours */
    off = cost_add(off, tcap, 1);                                   /* split flags */
    off = cost_add(off, tcap, 1);                                   /* constraint bits */
    off = cost_add(off, tcap, sizeof(float));                       /* scores */
    off = cost_add(off, tcap, sizeof(float));                       /* solid angles */
    off = cost_add(off, tcap, sizeof(uint32_t));                    /* the heap */
    off = cost_add(off, tcap, sizeof(uint32_t));                    /* heap positions */
    off = cost_add(off, vcap, sizeof(uint32_t));                    /* a triangle at each vertex */
    off = cost_add(off, vcap, 1);                                   /* vertices the edge stage placed */
    off = cost_add(off, EDGE_STACK_CAP, sizeof(uint32_t));          /* the flips' queue */
    off = cost_add(off, 2u * EDGE_CROSS_CAP, sizeof(uint32_t));     /* a segment's crossings */
    off = graph_bytes(off, g->W, g->H, vcap);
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

/* One refinement: the start icosphere, the chosen map edges (none: NULL), then rounds of fits and bisections
 * until the budget (header comment). rs is filled. */
static ltc_status refine_run(refiner *R, edge_graph *G, fit_ws *ws, ltc_light *light, const ltc_image *map,
                             const ltc_light_refine_options *ro, const ltc_light_fit_options *fit, unsigned level,
                             const edge_choice *edges, float ebar, float eps, const ltc_port *port,
                             ltc_light_refine_stats *rs, ltc_error *err)
{
    ltc_light_fit_options fo = *fit;
    uint32_t tcap = R->tmax, vcap = R->vmax, t;
    ltc_status st;
    memset(rs, 0, sizeof *rs);
    rs->start_level = level;
    if ((st = ltc_light_set_icosphere(light, level, err)) != LTC_OK)
        return st;
    R->l = light;
    R->bisections = 0;
    R->heap_n = 0;
    build_incidence(ws, light);
    if ((st = build_neighbours(R, ws)) != LTC_OK)
        return ltc_error_set(err, st, "light refine: the start mesh is not closed");
    memset(R->cons, 0, tcap);
    memset(R->vfeat, 0, vcap);
    memset(G->vert, 0xff, (size_t)G->cap * 4u * sizeof(uint32_t));
    for (t = 0; t < tcap; t++)
        R->pos[t] = HEAP_NONE, R->score[t] = 0.0f;
    for (t = 0; t < light->triangle_count; t++) {
        const uint32_t *v = &light->triangles[3 * t];
        R->vt[v[0]] = R->vt[v[1]] = R->vt[v[2]] = t;
        R->area[t] = ltc_sph_solid_angle(vdir(R, v[0]), vdir(R, v[1]), vdir(R, v[2]));
    }
    if (edges)
        edge_insert(R, G, map, ebar, eps, edges, rs);
    fo.warm_start = 0;
    for (;;) {
        uint32_t T, target, q, before;
        if ((st = fit_run(ws, light, map, &fo, port, NULL, &rs->fit, err)) != LTC_OK)
            return st;
        T = light->triangle_count;
        if (T + 2u > tcap)
            break;
        {
            float want = ceilf((float)T * ro->growth);
            target = want >= (float)tcap ? tcap : (uint32_t)want;
            target = target < T + 2u ? T + 2u : target;
        }
        /* this round: split the most residual triangle, its children inheriting half its score each, until
         * the count reaches the target (a sharp feature can be split several times over in one round) */
        R->heap_n = 0;
        for (q = 0; q < T; q++) {
            R->score[q] = ws->sums[q].e;
            R->area[q] = ws->tri[q].omega;
            R->pos[q] = HEAP_NONE;
            heap_refresh(R, q);
        }
        before = R->bisections;
        while (R->heap_n > 0 && light->triangle_count < target) {
            uint32_t tt = R->heap[0];
            int done = refine_triangle(R, tt);
            if (done < 0)
                return ltc_error_set(err, LTC_ERR_INTERNAL, "light refine: broken adjacency at triangle %u", (unsigned)tt);
            if (!done)
                break;
        }
        if (R->bisections == before)
            break;
        fo.warm_start = 1;
        rs->rounds++;
    }
    rs->bisections = R->bisections;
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
    edge_graph G;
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
    if (!(ro.edge_threshold > 0.0f) || ro.edge_threshold - ro.edge_threshold != 0.0f || !(ro.edge_share >= 0.0f) ||
        !(ro.edge_share <= 1.0f) || !(ro.edge_gain > 0.0f) || !(ro.edge_gain <= 1.0f))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG,
                             "light refine: edge_threshold %g must be a finite value > 0, edge_share %g in 0..1 and "
                             "edge_gain %g in (0, 1]",
                             (double)ro.edge_threshold, (double)ro.edge_share, (double)ro.edge_gain);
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
        st = ltc_arena_alloc_array(arena, tcap, 1, 0, (void **)&R.cons);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(arena, tcap, sizeof(float), 0, (void **)&R.score);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(arena, tcap, sizeof(float), 0, (void **)&R.area);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(arena, tcap, sizeof(uint32_t), 0, (void **)&R.heap);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(arena, tcap, sizeof(uint32_t), 0, (void **)&R.pos);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(arena, vcap, sizeof(uint32_t), 0, (void **)&R.vt);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(arena, vcap, 1, 0, (void **)&R.vfeat);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(arena, EDGE_STACK_CAP, sizeof(uint32_t), 0, (void **)&R.stack);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(arena, 2u * EDGE_CROSS_CAP, sizeof(uint32_t), 0, (void **)&R.cross);
    if (st == LTC_OK)
        st = graph_alloc(&G, g.W, g.H, vcap, arena);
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
    R.tmax = tcap;
    R.vmax = vcap;
    R.min_area = ro.min_pixels * 4.0f * LTC__PI_F / ((float)map->width * (float)map->height);
    {
        /* the candidates: bisection alone, then the map's edges chosen exact-first and finest-first (when they
         * differ); the lowest final objective wins (the earlier on a tie; the edges only below edge_gain times
         * bisection's) and is run again unless it was last */
        edge_choice ch[3];
        float ebar = mean_square(map), eps = 1.0f / (4.0f * (float)(g.s > 4u ? g.s : 4u)), best_obj = 0.0f;
        float bisect_obj = 0.0f;
        uint32_t v0 = (uint32_t)ltc_icosphere_vertices(level), allow = 0;
        int n = 1, c, best = 0;
        ch[0].tau = 0.0f, ch[0].tol = -1.0f; /* no edges */
        G.lmax = g.H / 16u > 4u ? (float)(g.H / 16u) : 4.0f;
        G.bow = 0.5f * eps;
        if (vcap > v0)
            allow = (uint32_t)(ro.edge_share * (float)(vcap - v0));
        G.emax = allow / 2u < G.cap ? allow / 2u : G.cap;
        if (ro.edges && ebar > 0.0f && G.emax > 0) {
            if (edge_choose(&G, map, ebar, ro.edge_threshold, 1, &ch[n]))
                n++;
            if (edge_choose(&G, map, ebar, ro.edge_threshold, 0, &ch[n]) &&
                (n == 1 || ch[n].tau != ch[n - 1].tau || ch[n].tol != ch[n - 1].tol))
                n++;
        }
        for (c = 0; c < n; c++) {
            if ((st = refine_run(&R, &G, &ws, light, map, &ro, &fo, level, ch[c].tol >= 0.0f ? &ch[c] : NULL, ebar, eps,
                                 port, &rs, err)) != LTC_OK)
                goto out;
            if (c == 0)
                best = 0, best_obj = bisect_obj = rs.fit.objective;
            else if (rs.fit.objective < best_obj && rs.fit.objective < ro.edge_gain * bisect_obj)
                best = c, best_obj = rs.fit.objective;
        }
        if (best != n - 1 &&
            (st = refine_run(&R, &G, &ws, light, map, &ro, &fo, level, ch[best].tol >= 0.0f ? &ch[best] : NULL, ebar,
                             eps, port, &rs, err)) != LTC_OK)
            goto out;
        rs.candidates = (unsigned)n;
    }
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
