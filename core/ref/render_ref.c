/* core/ref/render_ref.c -- the Monte Carlo reference of the forward model in double precision (see
 * core/ref/render_ref.h): counter-based random numbers, spherical-triangle sampling, the light-mesh and
 * equirectangular radiance sources, the MIS estimator and its port driver. */
#include <math.h>
#include <string.h>

#include "render_ref.h"

#include "ltcir/brdf.h"
#include "ltcir/ggx.h"
#include "ltcir/texture.h"
#include "internal.h"


static double d3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

static void x3(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

/* 1 and the unit vector, or 0 (u untouched) for a zero or non-finite a */
static int unit3(const double a[3], double u[3])
{
    double l2 = d3(a, a), inv;
    if (!(l2 > 1e-300) || !(l2 < 1e300))
        return 0;
    inv = 1.0 / sqrt(l2);
    u[0] = a[0] * inv, u[1] = a[1] * inv, u[2] = a[2] * inv;
    return 1;
}

static int finite3(const double a[3]) { return a[0] - a[0] == 0.0 && a[1] - a[1] == 0.0 && a[2] - a[2] == 0.0; }

static double luminance(const double rgb[3]) { return 0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2]; }

/* ---- random numbers --------------------------------------------------------------------------------- */

uint64_t ltc__ref_mix64(uint64_t z)
{
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

static uint64_t key3(uint64_t seed, uint64_t point, uint64_t index)
{
    uint64_t k = ltc__ref_mix64(seed + 0x9E3779B97F4A7C15ull);
    k = ltc__ref_mix64(k ^ (point + 0x632BE59BD9B4E019ull));
    return ltc__ref_mix64(k ^ (index + 0x8CB92BA72F3D8DD7ull));
}

static double u01_of(uint64_t k) { return (double)(k >> 11) * (1.0 / 9007199254740992.0); }

double ltc__ref_rng_u01(uint64_t seed, uint64_t point, uint64_t index, uint32_t dim)
{
    return u01_of(ltc__ref_mix64(key3(seed, point, index) ^ ((uint64_t)dim * 0xD6E8FEB86659FD93ull + 1u)));
}

/* Kensler's (2013) hashed permutation of [0, l), l >= 1: a bijection chosen by the pattern p. */
static uint32_t permute(uint32_t i, uint32_t l, uint32_t p)
{
    uint32_t w = l - 1u;
    w |= w >> 1;
    w |= w >> 2;
    w |= w >> 4;
    w |= w >> 8;
    w |= w >> 16;
    do {
        i ^= p;
        i *= 0xe170893du;
        i ^= p >> 16;
        i ^= (i & w) >> 4;
        i ^= p >> 8;
        i *= 0x0929eb3fu;
        i ^= p >> 23;
        i ^= (i & w) >> 1;
        i *= 1u | p >> 27;
        i *= 0x6935fa69u;
        i ^= (i & w) >> 11;
        i *= 0x74dcb303u;
        i ^= (i & w) >> 2;
        i *= 0x9e501cc3u;
        i ^= (i & w) >> 2;
        i *= 0xc860a3dfu;
        i &= w;
        i ^= i >> 5;
    } while (i >= l);
    return (uint32_t)(((uint64_t)i + p) % l);
}

/* The 2-D sample of round r for strategy s. Stratified: the rounds of each batch (rounds / batches of them) form
 * a correlated multi-jittered pattern (m x k cells, m k >= its size, with the canonical arrangement's
 * shuffles) of the batch's own random permutations, shifted by the batch's random toroidal offset so that
 * every sample is uniform on [0,1)^2. Otherwise two independent uniforms. */
static void sample2(const ltc__ref_mc_options *o, uint64_t id, uint32_t r, unsigned s, double u[2])
{
    uint64_t kr = key3(o->seed, id, (uint64_t)r * 4u + s);
    double j0 = u01_of(ltc__ref_mix64(kr ^ 1u)), j1 = u01_of(ltc__ref_mix64(kr ^ 2u));
    if (o->stratify) {
        uint32_t n = o->rounds / o->batches, b = r / n, q = r % n, m = (uint32_t)sqrt((double)n), k, p, sx, sy, cx,
                 cy;
        uint64_t kp = key3(o->seed, id, 0xFFFFFFFF00000000ull + (uint64_t)b * 4u + s);
        double x, y;
        p = (uint32_t)kp;
        if (m < 1u)
            m = 1u;
        while ((uint64_t)m * m > n) /* floor(sqrt(n)) exactly */
            m--;
        while ((uint64_t)(m + 1u) * (m + 1u) <= n)
            m++;
        k = (n + m - 1u) / m;
        cx = q % m, cy = q / m;
        sx = permute(cx, m, p * 0xa511e9b3u);
        sy = permute(cy, k, p * 0x63d83595u);
        x = ((double)cx + ((double)sy + j0) / (double)k) / (double)m;
        y = ((double)cy + ((double)sx + j1) / (double)m) / (double)k;
        x += u01_of(ltc__ref_mix64(kp ^ 1u));
        y += u01_of(ltc__ref_mix64(kp ^ 2u));
        x -= floor(x);
        y -= floor(y);
        /* rounding can reach 1 */
        u[0] = x < 1.0 ? x : 0x1.fffffffffffffp-1;
        u[1] = y < 1.0 ? y : 0x1.fffffffffffffp-1;
    } else {
        u[0] = j0, u[1] = j1;
    }
}

/* ---- spherical triangles ---------------------------------------------------------------------------- */

double ltc__ref_sph_tri_solid_angle(const double a[3], const double b[3], const double c[3])
{
    double ua[3], ub[3], uc[3], bc[3], num, den;
    if (!unit3(a, ua) || !unit3(b, ub) || !unit3(c, uc))
        return 0.0;
    x3(ub, uc, bc);
    num = fabs(d3(ua, bc));
    den = 1.0 + d3(ua, ub) + d3(ub, uc) + d3(uc, ua);
    return 2.0 * atan2(num, den);
}

/* the angle between unit vectors, accurate near 0 and pi */
static double angle_between(const double a[3], const double b[3])
{
    double s[3], l;
    if (d3(a, b) < 0.0) {
        s[0] = a[0] + b[0], s[1] = a[1] + b[1], s[2] = a[2] + b[2];
        l = sqrt(d3(s, s)) * 0.5;
        return LTC__PI_D - 2.0 * asin(l > 1.0 ? 1.0 : l);
    }
    s[0] = a[0] - b[0], s[1] = a[1] - b[1], s[2] = a[2] - b[2];
    l = sqrt(d3(s, s)) * 0.5;
    return 2.0 * asin(l > 1.0 ? 1.0 : l);
}

void ltc__ref_sph_tri_moment(const double a[3], const double b[3], const double c[3], double m[3])
{
    const double *v[3];
    double u[3][3], s = 0.0;
    int k;
    m[0] = m[1] = m[2] = 0.0;
    v[0] = a, v[1] = b, v[2] = c;
    for (k = 0; k < 3; k++)
        if (!unit3(v[k], u[k]))
            return;
    /* Stokes: int_T w dw = 1/2 sum_edges theta_e n_e (n_e the unit normal of the edge's great circle,
     * oriented by the winding); the sign below makes it point into T whichever the winding */
    for (k = 0; k < 3; k++) {
        double n[3], nu[3];
        x3(u[k], u[(k + 1) % 3], n);
        if (!unit3(n, nu))
            continue;
        s = 0.5 * angle_between(u[k], u[(k + 1) % 3]);
        m[0] += s * nu[0], m[1] += s * nu[1], m[2] += s * nu[2];
    }
    s = m[0] * (u[0][0] + u[1][0] + u[2][0]) + m[1] * (u[0][1] + u[1][1] + u[2][1]) +
        m[2] * (u[0][2] + u[1][2] + u[2][2]);
    if (s < 0.0)
        m[0] = -m[0], m[1] = -m[1], m[2] = -m[2];
}

/* c - (c.a) a, normalised; 0 if c is along a */
static int ortho_unit(const double c[3], const double a[3], double out[3])
{
    double t = d3(c, a), g[3];
    g[0] = c[0] - t * a[0], g[1] = c[1] - t * a[1], g[2] = c[2] - t * a[2];
    return unit3(g, out);
}

int ltc__ref_sph_tri_sample(const double a[3], const double b[3], const double c[3], double u1, double u2,
                            double w[3])
{
    double nab[3], nbc[3], nca[3], t[3], mnca[3], mnab[3], mnbc[3], al, be, ga, api, appi, ca, sa, sphi, cphi, k1,
        k2, cbp, sbp, cp[3], e[3], dd[3], one_minus, ct, st;
    int k;
    x3(a, b, t);
    if (!unit3(t, nab))
        return 0;
    x3(b, c, t);
    if (!unit3(t, nbc))
        return 0;
    x3(c, a, t);
    if (!unit3(t, nca))
        return 0;
    for (k = 0; k < 3; k++)
        mnca[k] = -nca[k], mnab[k] = -nab[k], mnbc[k] = -nbc[k];
    /* the triangle's interior angles; its area is al + be + ga - pi */
    al = angle_between(nab, mnca);
    be = angle_between(nbc, mnab);
    ga = angle_between(nca, mnbc);
    api = al + be + ga;
    if (!(api > LTC__PI_D))
        return 0;
    /* Arvo: the sub-triangle a b' c' of area u1 * area fixes c' on the arc a..c */
    appi = LTC__PI_D + u1 * (api - LTC__PI_D);
    ca = cos(al), sa = sin(al);
    sphi = sin(appi) * ca - cos(appi) * sa;
    cphi = cos(appi) * ca + sin(appi) * sa;
    k1 = cphi + ca;
    k2 = sphi - sa * d3(a, b);
    cbp = (k2 + (k2 * cphi - k1 * sphi) * ca) / ((k2 * sphi + k1 * cphi) * sa);
    cbp = cbp > 1.0 ? 1.0 : cbp < -1.0 ? -1.0 : cbp;
    sbp = sqrt(1.0 - cbp * cbp);
    if (!ortho_unit(c, a, e))
        return 0;
    for (k = 0; k < 3; k++)
        cp[k] = cbp * a[k] + sbp * e[k];
    /* then w uniformly in cos on the arc b..c' */
    for (k = 0; k < 3; k++)
        dd[k] = cp[k] - b[k];
    one_minus = u2 * 0.5 * d3(dd, dd); /* 1 - cos theta, with 1 - c'.b = |c' - b|^2 / 2 */
    ct = 1.0 - one_minus;
    st = sqrt(one_minus * (2.0 - one_minus));
    if (!ortho_unit(cp, b, e)) {
        w[0] = b[0], w[1] = b[1], w[2] = b[2];
        return 1;
    }
    for (k = 0; k < 3; k++)
        t[k] = ct * b[k] + st * e[k];
    if (!unit3(t, w))
        return 0;
    return 1;
}

/* ---- sources ---------------------------------------------------------------------------------------- */

void ltc__ref_source_radiance(const ltc__ref_source *src, const double w[3], double rgb[3])
{
    (void)src->lookup(src->self, w, rgb);
}

double ltc__ref_source_pdf(const ltc__ref_source *src, const double w[3])
{
    double rgb[3];
    return src->lookup(src->self, w, rgb);
}

/* index of the bin of u in a cumulative table c[0] = 0 <= ... <= c[n] = 1: the largest i < n with c[i] <= u
 * (so never a bin of zero width) */
static size_t cdf_find(const double *c, size_t n, double u)
{
    size_t lo = 0, hi = n; /* c[lo] <= u < c[hi] */
    while (hi - lo > 1u) {
        size_t mid = lo + (hi - lo) / 2u;
        if (c[mid] <= u)
            lo = mid;
        else
            hi = mid;
    }
    return lo;
}

/* u within bin i, rescaled to [0, 1) */
static double cdf_remap(const double *c, size_t i, double u)
{
    double w = c[i + 1] - c[i], r = w > 0.0 ? (u - c[i]) / w : 0.0;
    return r < 0.0 ? 0.0 : r < 1.0 ? r : 0x1.fffffffffffffp-1;
}

/* turn n non-negative weights (at c[1 .. n]) into a cumulative table c[0 .. n] ending at exactly 1; returns 0
 * if they sum to zero (c unchanged) */
static int cdf_build(double *c, size_t n)
{
    double s = 0.0;
    size_t i;
    for (i = 1; i <= n; i++)
        s += c[i];
    if (!(s > 0.0))
        return 0;
    c[0] = 0.0;
    for (i = 1; i <= n; i++)
        c[i] = c[i - 1] + c[i] / s;
    for (i = n; i > 0 && c[i] > 1.0; i--) /* rounding: no entry above 1 */
        c[i] = 1.0;
    c[n] = 1.0;
    return 1;
}

/* -- the light mesh -- */

static void mesh_vertices(const ltc_light_mesh *m, size_t i, double v[3][3])
{
    int k, c;
    for (k = 0; k < 3; k++) {
        double p[3];
        for (c = 0; c < 3; c++)
            p[c] = (double)m->vertex[3 * k + c][i];
        if (!unit3(p, v[k]))
            v[k][0] = v[k][1] = v[k][2] = 0.0;
    }
}

static void mesh_gradation(const ltc_light_mesh *m, size_t i, const double w[3], double rgb[3])
{
    int ch;
    for (ch = 0; ch < 3; ch++)
        rgb[ch] = (double)m->constant[ch][i] + (double)m->slope[ch][0][i] * w[0] + (double)m->slope[ch][1][i] * w[1] +
                  (double)m->slope[ch][2][i] * w[2];
}

size_t ltc__ref_mesh_source_bytes(size_t n)
{
    size_t a, b;
    if (n >= SIZE_MAX / sizeof(double) - 1u)
        return SIZE_MAX;
    a = ltc_arena_cost(0, (n + 1u) * sizeof(double), 0);
    b = ltc_arena_cost(a, n * sizeof(double), 0);
    return a == SIZE_MAX || b == SIZE_MAX || b > SIZE_MAX - a ? SIZE_MAX : a + b;
}

double ltc__ref_mesh_source_prob(const ltc__ref_mesh_source *ms, size_t t)
{
    return ms->cdf[t + 1] - ms->cdf[t];
}

ltc_status ltc__ref_mesh_source_init(ltc__ref_mesh_source *ms, const ltc_light_locator *loc, double floor_rel,
                                     ltc_arena *arena, ltc_error *err)
{
    const ltc_light_mesh *m;
    ltc_arena_mark mark;
    ltc_status st;
    double total_omega = 0.0, total_y = 0.0, fl;
    size_t n, i;
    if (!ms || !loc || !loc->mesh || !arena)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "mc mesh source: NULL argument");
    m = loc->mesh;
    n = m->triangle_count;
    if (n == 0)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "mc mesh source: empty light mesh");
    if (!(floor_rel >= 0.0) || !(floor_rel < 1e300))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "mc mesh source: floor %g is not a finite value >= 0", floor_rel);
    memset(ms, 0, sizeof *ms);
    mark = ltc_arena_save(arena);
    st = ltc_arena_alloc_array(arena, n + 1u, sizeof(double), 0, (void **)&ms->cdf);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(arena, n, sizeof(double), 0, (void **)&ms->solid_angle);
    if (st != LTC_OK) {
        ltc_arena_rewind(arena, mark);
        memset(ms, 0, sizeof *ms);
        return ltc_error_set(err, st, "mc mesh source: %zu triangles need %zu arena bytes, %zu left", n,
                             ltc__ref_mesh_source_bytes(n), ltc_arena_remaining(arena));
    }
    /* cdf[1 + i] first holds the mean luminance of triangle i */
    for (i = 0; i < n; i++) {
        double v[3][3], mom[3], c[3], g[3][3], y, om;
        int ch, k;
        for (ch = 0; ch < 3; ch++) {
            c[ch] = (double)m->constant[ch][i];
            for (k = 0; k < 3; k++)
                g[k][ch] = (double)m->slope[ch][k][i];
        }
        if (!finite3(c) || !finite3(g[0]) || !finite3(g[1]) || !finite3(g[2])) {
            ltc_arena_rewind(arena, mark);
            memset(ms, 0, sizeof *ms);
            return ltc_error_set(err, LTC_ERR_NOT_FINITE, "mc mesh source: triangle %zu: radiance not finite", i);
        }
        mesh_vertices(m, i, v);
        om = ltc__ref_sph_tri_solid_angle(v[0], v[1], v[2]);
        ltc__ref_sph_tri_moment(v[0], v[1], v[2], mom);
        /* mean of Y(c + g.w) over T: Y(c) + Y(g) . int_T w / Omega */
        y = om > 0.0 ? luminance(c) + (luminance(g[0]) * mom[0] + luminance(g[1]) * mom[1] + luminance(g[2]) * mom[2]) / om
                     : 0.0;
        y = y > 0.0 ? y : 0.0;
        ms->solid_angle[i] = om;
        ms->cdf[1 + i] = y;
        total_omega += om;
        total_y += om * y;
    }
    fl = total_omega > 0.0 ? floor_rel * total_y / total_omega : 0.0;
    for (i = 0; i < n; i++)
        ms->cdf[1 + i] = ms->solid_angle[i] * (ms->cdf[1 + i] + fl);
    if (!cdf_build(ms->cdf, n)) {
        for (i = 0; i < n; i++) /* black: by solid angle */
            ms->cdf[1 + i] = ms->solid_angle[i];
        if (!cdf_build(ms->cdf, n)) {
            ltc_arena_rewind(arena, mark);
            memset(ms, 0, sizeof *ms);
            return ltc_error_set(err, LTC_ERR_DEGENERATE, "mc mesh source: every triangle is degenerate");
        }
    }
    ms->locator = loc;
    ms->mesh = m;
    return LTC_OK;
}

static double mesh_lookup(const void *self, const double w[3], double rgb[3])
{
    const ltc__ref_mesh_source *ms = (const ltc__ref_mesh_source *)self;
    float wf[3];
    long t;
    size_t i;
    wf[0] = (float)w[0], wf[1] = (float)w[1], wf[2] = (float)w[2];
    t = ltc_light_locate(ms->locator, wf);
    if (t < 0) {
        rgb[0] = rgb[1] = rgb[2] = 0.0;
        return 0.0;
    }
    i = (size_t)t;
    mesh_gradation(ms->mesh, i, w, rgb);
    return ms->solid_angle[i] > 0.0 ? ltc__ref_mesh_source_prob(ms, i) / ms->solid_angle[i] : 0.0;
}

static double mesh_sample(const void *self, double u1, double u2, double w[3], double rgb[3])
{
    const ltc__ref_mesh_source *ms = (const ltc__ref_mesh_source *)self;
    size_t n = ms->mesh->triangle_count, i = cdf_find(ms->cdf, n, u1);
    double v[3][3], p = ltc__ref_mesh_source_prob(ms, i);
    if (!(p > 0.0) || !(ms->solid_angle[i] > 0.0))
        return 0.0;
    mesh_vertices(ms->mesh, i, v);
    if (!ltc__ref_sph_tri_sample(v[0], v[1], v[2], cdf_remap(ms->cdf, i, u1), u2, w))
        return 0.0;
    mesh_gradation(ms->mesh, i, w, rgb);
    return p / ms->solid_angle[i];
}

ltc__ref_source ltc__ref_mesh_source_view(const ltc__ref_mesh_source *ms)
{
    ltc__ref_source s;
    s.self = ms;
    s.lookup = mesh_lookup;
    s.sample = mesh_sample;
    return s;
}

/* -- the equirectangular map -- */

size_t ltc__ref_equirect_source_bytes(uint32_t width, uint32_t height)
{
    size_t h = height, w1 = (size_t)width + 1u, a, b, c;
    if (w1 > SIZE_MAX / sizeof(double) / (h + 1u))
        return SIZE_MAX;
    a = ltc_arena_cost(0, (h + 1u) * sizeof(double), 0);
    b = ltc_arena_cost(a, h * w1 * sizeof(double), 0);
    if (b > SIZE_MAX - a)
        return SIZE_MAX;
    c = ltc_arena_cost(a + b, h * sizeof(double), 0);
    return c > SIZE_MAX - a - b ? SIZE_MAX : a + b + c;
}

/* elevation sin of the top of row i of h rows */
static double row_top_z(uint32_t h, uint32_t i) { return sin((0.5 - (double)i / (double)h) * LTC__PI_D); }

void ltc__ref_equirect_pixel(uint32_t width, uint32_t height, const double w[3], uint32_t *row, uint32_t *col)
{
    double l = sqrt(d3(w, w)), z = l > 0.0 ? w[2] / l : 0.0, u, v, x, y;
    z = z > 1.0 ? 1.0 : z < -1.0 ? -1.0 : z;
    u = 0.5 - atan2(w[1], w[0]) / (2.0 * LTC__PI_D);
    v = 0.5 + asin(z) / LTC__PI_D;
    x = floor(u * (double)width);
    y = floor((1.0 - v) * (double)height);
    x = x < 0.0 ? 0.0 : x;
    y = y < 0.0 ? 0.0 : y;
    *col = x >= (double)width ? 0u : (uint32_t)x; /* u = 1 is u = 0 */
    *row = y >= (double)height ? height - 1u : (uint32_t)y;
}

double ltc__ref_equirect_source_prob(const ltc__ref_equirect_source *es, uint32_t row, uint32_t col)
{
    const double *c = es->col_cdf + (size_t)row * ((size_t)es->width + 1u);
    return (es->row_cdf[row + 1] - es->row_cdf[row]) * (c[col + 1] - c[col]);
}

ltc_status ltc__ref_equirect_source_init(ltc__ref_equirect_source *es, const ltc_image *img,
                                         ltc__ref_equirect_filter filter, double floor_rel, ltc_arena *arena,
                                         ltc_error *err)
{
    ltc_arena_mark mark;
    ltc_status st;
    uint32_t W, H, i, j, ch;
    size_t w1;
    double total_y = 0.0, fl;
    if (!es || !img || !arena)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "mc map source: NULL argument");
    if ((st = ltc_equirect_check(img, err)) != LTC_OK)
        return st;
    if (filter != LTC__REF_EQUIRECT_NEAREST && filter != LTC__REF_EQUIRECT_BILINEAR)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "mc map source: unknown filter %d", (int)filter);
    if (!(floor_rel >= 0.0) || !(floor_rel < 1e300))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "mc map source: floor %g is not a finite value >= 0", floor_rel);
    W = img->width, H = img->height, w1 = (size_t)W + 1u;
    memset(es, 0, sizeof *es);
    mark = ltc_arena_save(arena);
    st = ltc_arena_alloc_array(arena, (size_t)H + 1u, sizeof(double), 0, (void **)&es->row_cdf);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(arena, (size_t)H * w1, sizeof(double), 0, (void **)&es->col_cdf);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(arena, H, sizeof(double), 0, (void **)&es->pixel_solid_angle);
    if (st != LTC_OK) {
        ltc_arena_rewind(arena, mark);
        memset(es, 0, sizeof *es);
        return ltc_error_set(err, st, "mc map source: %ux%u needs %zu arena bytes, %zu left", (unsigned)W, (unsigned)H,
                             ltc__ref_equirect_source_bytes(W, H), ltc_arena_remaining(arena));
    }
    /* pass 1: luminances into col_cdf[.. + 1 + j], the mean luminance over the sphere */
    for (i = 0; i < H; i++) {
        double *c = es->col_cdf + (size_t)i * w1, om = 2.0 * LTC__PI_D / (double)W * (row_top_z(H, i) - row_top_z(H, i + 1u));
        es->pixel_solid_angle[i] = om;
        for (j = 0; j < W; j++) {
            const float *px = img->data + ((size_t)i * W + j) * img->channels;
            double rgb[3], y;
            for (ch = 0; ch < 3; ch++)
                rgb[ch] = (double)px[ch];
            if (!finite3(rgb)) {
                ltc_arena_rewind(arena, mark);
                memset(es, 0, sizeof *es);
                return ltc_error_set(err, LTC_ERR_NOT_FINITE, "mc map source: pixel (%u, %u) not finite", (unsigned)i,
                                     (unsigned)j);
            }
            y = luminance(rgb);
            c[1 + j] = y > 0.0 ? y : 0.0;
            total_y += om * c[1 + j];
        }
    }
    fl = floor_rel * total_y / (4.0 * LTC__PI_D);
    /* pass 2: per row the conditional CDF over columns, the row weight (sum of weights x solid angle) */
    for (i = 0; i < H; i++) {
        double *c = es->col_cdf + (size_t)i * w1, s = 0.0;
        for (j = 0; j < W; j++) {
            c[1 + j] += fl;
            s += c[1 + j];
        }
        es->row_cdf[1 + i] = s * es->pixel_solid_angle[i];
        if (!cdf_build(c, W)) { /* a black row: uniform, its probability is 0 (or set below) */
            for (j = 0; j < W; j++)
                c[1 + j] = 1.0;
            (void)cdf_build(c, W);
        }
    }
    if (!cdf_build(es->row_cdf, H)) { /* a black map: by solid angle */
        for (i = 0; i < H; i++)
            es->row_cdf[1 + i] = es->pixel_solid_angle[i];
        (void)cdf_build(es->row_cdf, H);
    }
    es->image = img;
    es->width = W;
    es->height = H;
    es->filter = filter;
    return LTC_OK;
}

static void map_radiance(const ltc__ref_equirect_source *es, uint32_t row, uint32_t col, const double w[3],
                         double rgb[3])
{
    if (es->filter == LTC__REF_EQUIRECT_NEAREST) {
        const float *px = es->image->data + ((size_t)row * es->width + col) * es->image->channels;
        rgb[0] = (double)px[0], rgb[1] = (double)px[1], rgb[2] = (double)px[2];
    } else {
        float wf[3], r[3];
        wf[0] = (float)w[0], wf[1] = (float)w[1], wf[2] = (float)w[2];
        ltc_equirect_lookup(es->image, wf, r);
        rgb[0] = (double)r[0], rgb[1] = (double)r[1], rgb[2] = (double)r[2];
    }
}

static double map_lookup(const void *self, const double w[3], double rgb[3])
{
    const ltc__ref_equirect_source *es = (const ltc__ref_equirect_source *)self;
    uint32_t row, col;
    ltc__ref_equirect_pixel(es->width, es->height, w, &row, &col);
    map_radiance(es, row, col, w, rgb);
    return ltc__ref_equirect_source_prob(es, row, col) / es->pixel_solid_angle[row];
}

static double map_sample(const void *self, double u1, double u2, double w[3], double rgb[3])
{
    const ltc__ref_equirect_source *es = (const ltc__ref_equirect_source *)self;
    size_t row = cdf_find(es->row_cdf, es->height, u1), col;
    const double *c = es->col_cdf + row * ((size_t)es->width + 1u);
    double p, z0, z1, z, r, phi;
    col = cdf_find(c, es->width, u2);
    p = ltc__ref_equirect_source_prob(es, (uint32_t)row, (uint32_t)col);
    if (!(p > 0.0))
        return 0.0;
    /* uniform in solid angle within the pixel: z = sin(elevation) and the azimuth uniform */
    z1 = row_top_z(es->height, (uint32_t)row);
    z0 = row_top_z(es->height, (uint32_t)row + 1u);
    z = z0 + cdf_remap(es->row_cdf, row, u1) * (z1 - z0);
    phi = (0.5 - ((double)col + cdf_remap(c, col, u2)) / (double)es->width) * 2.0 * LTC__PI_D;
    r = sqrt(1.0 - z * z > 0.0 ? 1.0 - z * z : 0.0);
    w[0] = r * cos(phi), w[1] = r * sin(phi), w[2] = z;
    map_radiance(es, (uint32_t)row, (uint32_t)col, w, rgb);
    return p / es->pixel_solid_angle[row];
}

ltc__ref_source ltc__ref_equirect_source_view(const ltc__ref_equirect_source *es)
{
    ltc__ref_source s;
    s.self = es;
    s.lookup = map_lookup;
    s.sample = map_sample;
    return s;
}

/* ---- the estimator ---------------------------------------------------------------------------------- */

void ltc__ref_mc_options_default(ltc__ref_mc_options *opt)
{
    memset(opt, 0, sizeof *opt);
    opt->seed = 1u;
    opt->rounds = 1024u;
    opt->strategies = LTC__REF_STRATEGY_ALL;
    opt->heuristic = LTC__REF_MIS_POWER;
    opt->stratify = 1;
    opt->batches = 16u;
    opt->occluded = NULL;
    opt->occluded_user = NULL;
    opt->ray_offset = 0.0;
    opt->bounce_rounds = 2u;
}

double ltc__ref_mis_weight(ltc__ref_mis heuristic, unsigned n, const double count[], const double pdf[], unsigned i)
{
    double s = 0.0, wi = 0.0;
    unsigned j;
    for (j = 0; j < n; j++) {
        double q = count[j] > 0.0 && pdf[j] > 0.0 ? count[j] * pdf[j] : 0.0;
        if (heuristic == LTC__REF_MIS_POWER)
            q *= q;
        s += q;
        if (j == i)
            wi = q;
    }
    return wi > 0.0 ? wi / s : 0.0;
}

/* orthonormal t, b with n (Duff et al. 2017) */
static void onb(const double n[3], double t[3], double b[3])
{
    double sg = n[2] >= 0.0 ? 1.0 : -1.0, a = -1.0 / (sg + n[2]), c = n[0] * n[1] * a;
    t[0] = 1.0 + sg * n[0] * n[0] * a, t[1] = sg * c, t[2] = -sg * n[0];
    b[0] = c, b[1] = sg + n[1] * n[1] * a, b[2] = -n[1];
}

static int in01(double x) { return x >= 0.0 && x <= 1.0; }

/* Welford running mean and sum of squared deviations of the 9 values (diffuse, specular, total) of the rounds
 * (independent) or of the batch means (stratified) */
typedef struct mc_acc {
    double mean[9], m2[9];
    uint32_t n;
} mc_acc;

static void acc_add(mc_acc *a, const double y[9])
{
    int k;
    a->n++;
    for (k = 0; k < 9; k++) {
        double d = y[k] - a->mean[k];
        a->mean[k] += d / (double)a->n;
        a->m2[k] += d * (y[k] - a->mean[k]);
    }
}

static ltc_status check_options(const ltc__ref_source *src, const ltc__ref_mc_options *o, ltc_error *err)
{
    if (!src || !src->lookup || !src->sample)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "mc: NULL source");
    if (o->rounds < 2u)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "mc: %u rounds (at least 2 for an error estimate)",
                             (unsigned)o->rounds);
    if (o->stratify && (o->batches < 2u || o->rounds % o->batches != 0u))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG,
                             "mc: %u rounds in %u batches (stratified: at least 2 batches, rounds a multiple of them)",
                             (unsigned)o->rounds, (unsigned)o->batches);
    if ((o->strategies & LTC__REF_STRATEGY_ALL) == 0u || (o->strategies & ~(unsigned)LTC__REF_STRATEGY_ALL) != 0u)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "mc: strategy set 0x%x", o->strategies);
    if (o->heuristic != LTC__REF_MIS_BALANCE && o->heuristic != LTC__REF_MIS_POWER)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "mc: unknown heuristic %d", (int)o->heuristic);
    if (!(o->ray_offset >= 0.0) || !(o->ray_offset < 1e300))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "mc: ray offset %g", o->ray_offset);
    if (o->brdf >= LTC_BRDF_MODEL_COUNT)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "mc: unknown BRDF model %u", o->brdf);
    if (o->bounces && (!o->hit || !o->occluded || o->bounce_rounds < 2u || o->bounces > 8u))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG,
                             "mc: %u bounces need the occlusion and hit callbacks and at least 2 rounds (at most 8)",
                             o->bounces);
    return LTC_OK;
}

/* The radiance the surface blocking direction w from origin sends back: the estimator at the hit, seen from
 * origin, with the options' bounce rounds and one bounce less, keyed by (point, round, strategy). LTC_OK with L,
 * or not (no surface met: L untouched, the direction skipped). */
static ltc_status bounce_radiance(const ltc__ref_source *src, const ltc__ref_mc_options *opt, uint64_t point_id,
                                  uint32_t round, unsigned strategy, const double origin[3], const double w[3],
                                  double L[3], ltc_error *err)
{
    ltc_surface_point sp;
    ltc__ref_mc_options o2 = *opt;
    ltc__ref_mc_result res;
    double pos[3], n[3], ng[3], v[3];
    ltc_status st;
    int k;
    if (!opt->hit(opt->hit_user, origin, w, &sp))
        return LTC_ERR_STATE;
    for (k = 0; k < 3; k++) {
        pos[k] = (double)sp.position[k];
        n[k] = (double)sp.normal[k];
        ng[k] = (double)sp.geometric_normal[k];
        v[k] = -w[k];
    }
    o2.bounces = opt->bounces - 1u;
    o2.rounds = opt->bounce_rounds;
    o2.stratify = 0;
    o2.seed = ltc__ref_mix64(opt->seed * 0x9E3779B97F4A7C15ull + 0xB5AD4ECEDA1CE2A9ull * (opt->bounces + 1u));
    st = ltc__ref_shade_mc(src, &o2, ltc__ref_mix64(point_id * 0x100000001B3ull + (uint64_t)round * 3u + strategy), pos,
                           n, ng, v, &sp.material, &res, err);
    if (st != LTC_OK)
        return st;
    for (k = 0; k < 3; k++)
        L[k] = opt->bounce_diffuse_only ? res.diffuse[k] : res.rgb[k];
    return LTC_OK;
}

ltc_status ltc__ref_shade_mc(const ltc__ref_source *src, const ltc__ref_mc_options *opt, uint64_t point_id,
                             const double position[3], const double n_in[3], const double ng_in[3],
                             const double v_in[3], const ltc_surface *mat, ltc__ref_mc_result *out, ltc_error *err)
{
    ltc_brdf_material_d bm;
    double n[3], ng[3], v[3], t[3], b[3], vl[3], alpha, count[LTC__REF_STRATEGIES], kd_max = 0.0,
        origin[3];
    unsigned active = 0u, s;
    uint32_t r;
    mc_acc acc;
    double bsum[9];
    uint32_t per;
    ltc_status st;
    int ch, k;
    if (!opt || !position || !n_in || !v_in || !mat || !out)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "mc: NULL argument");
    if ((st = check_options(src, opt, err)) != LTC_OK)
        return st;
    memset(out, 0, sizeof *out);
    {
        double bc[3];
        bc[0] = (double)mat->base_color[0], bc[1] = (double)mat->base_color[1], bc[2] = (double)mat->base_color[2];
        if (!finite3(position) || !finite3(n_in) || !finite3(v_in) || (ng_in && !finite3(ng_in)) || !finite3(bc) ||
            mat->roughness - mat->roughness != 0.0f || mat->metallic - mat->metallic != 0.0f)
            return ltc_error_set(err, LTC_ERR_NOT_FINITE, "mc: %s is not finite",
                                 !finite3(position) ? "position"
                                 : !finite3(n_in)   ? "normal"
                                 : !finite3(v_in)   ? "view"
                                 : (ng_in && !finite3(ng_in)) ? "geometric normal"
                                                              : "material");
        if (!in01(bc[0]) || !in01(bc[1]) || !in01(bc[2]) || !in01((double)mat->roughness) ||
            !in01((double)mat->metallic))
            return ltc_error_set(err, LTC_ERR_INVALID_ARG,
                                 "mc: material outside [0, 1] (base %g %g %g, roughness %g, metallic %g)", bc[0], bc[1],
                                 bc[2], (double)mat->roughness, (double)mat->metallic);
        ltc_brdf_material_d_init(&bm, opt->brdf, mat);
        for (ch = 0; ch < 3; ch++)
            kd_max = bm.kd[ch] > kd_max ? bm.kd[ch] : kd_max;
    }
    if (!unit3(n_in, n) || !unit3(v_in, v) || (ng_in && !unit3(ng_in, ng)))
        return ltc_error_set(err, LTC_ERR_DEGENERATE, "mc: zero-length %s",
                             !unit3(n_in, n) ? "normal" : !unit3(v_in, v) ? "view" : "geometric normal");
    if (!ng_in)
        ng[0] = n[0], ng[1] = n[1], ng[2] = n[2];
    if (!(d3(n, v) > 0.0))
        return LTC_OK; /* seen from below: black */
    onb(n, t, b);
    vl[0] = d3(t, v), vl[1] = d3(b, v), vl[2] = d3(n, v);
    alpha = bm.alpha;
    if (opt->strategies & LTC__REF_STRATEGY_LIGHT)
        active |= LTC__REF_STRATEGY_LIGHT;
    if (opt->strategies & LTC__REF_STRATEGY_GGX)
        active |= LTC__REF_STRATEGY_GGX;
    if ((opt->strategies & LTC__REF_STRATEGY_COSINE) && kd_max > 0.0)
        active |= LTC__REF_STRATEGY_COSINE;
    if (!active)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "mc: no sampling strategy left (cosine alone on a black diffuse)");
    for (s = 0; s < LTC__REF_STRATEGIES; s++)
        count[s] = (active >> s) & 1u ? 1.0 : 0.0;
    for (k = 0; k < 3; k++)
        origin[k] = position[k] + opt->ray_offset * ng[k];
    memset(&acc, 0, sizeof acc);
    memset(bsum, 0, sizeof bsum);
    per = opt->stratify ? opt->rounds / opt->batches : 1u;
    for (r = 0; r < opt->rounds; r++) {
        double y[9];
        memset(y, 0, sizeof y);
        for (s = 0; s < LTC__REF_STRATEGIES; s++) {
            double u[2], w[3], l[3], L[3], pdf[LTC__REF_STRATEGIES], ps, fd[3], fsp[3], wt, sc;
            int have_l = 0;
            if (!((active >> s) & 1u))
                continue;
            sample2(opt, point_id, r, s, u);
            if (s == 0u) { /* the source */
                ps = src->sample(src->self, u[0], u[1], w, L);
                pdf[0] = ps;
            } else if (s == 1u) { /* GGX visible normals, in the local frame */
                ps = ltc_ggx_sample_d(alpha, vl, u[0], u[1], l);
                pdf[1] = ps;
                have_l = 1;
            } else { /* cosine */
                double rr = sqrt(u[0]), phi = 2.0 * LTC__PI_D * u[1];
                l[0] = rr * cos(phi), l[1] = rr * sin(phi), l[2] = sqrt(1.0 - u[0]);
                ps = l[2] / LTC__PI_D;
                pdf[2] = ps;
                have_l = 1;
            }
            if (!(ps > 0.0))
                continue;
            if (have_l) {
                for (k = 0; k < 3; k++)
                    w[k] = l[0] * t[k] + l[1] * b[k] + l[2] * n[k];
            } else {
                l[0] = d3(t, w), l[1] = d3(b, w), l[2] = d3(n, w);
            }
            if (!(l[2] > 0.0))
                continue;
            if (s != 0u)
                pdf[0] = src->lookup(src->self, w, L);
            if (!opt->bounces && L[0] == 0.0 && L[1] == 0.0 && L[2] == 0.0)
                continue; /* (with bounces a dark direction may still be blocked by a lit surface) */
            if (s != 1u)
                pdf[1] = ltc_ggx_pdf_d(alpha, vl, l);
            if (s != 2u)
                pdf[2] = l[2] / LTC__PI_D;
            wt = ltc__ref_mis_weight(opt->heuristic, LTC__REF_STRATEGIES, count, pdf, s);
            if (!(wt > 0.0))
                continue;
            if (opt->occluded) {
                if (!(d3(ng, w) > 0.0))
                    continue; /* below the geometric surface: the surface itself */
                if (opt->occluded(opt->occluded_user, origin, w)) {
                    if (!opt->bounces || bounce_radiance(src, opt, point_id, r, s, origin, w, L, err) != LTC_OK)
                        continue;
                } else if (L[0] == 0.0 && L[1] == 0.0 && L[2] == 0.0)
                    continue;
            }
            sc = wt / ps;
            ltc_brdf_eval_d(&bm, vl, l, sc, fd, fsp); /* the BRDF x cos, weighted */
            for (ch = 0; ch < 3; ch++) {
                y[ch] += fd[ch] * L[ch];
                y[3 + ch] += fsp[ch] * L[ch];
            }
        }
        for (ch = 0; ch < 3; ch++)
            y[6 + ch] = y[ch] + y[3 + ch];
        if (per == 1u) {
            acc_add(&acc, y);
        } else {
            for (k = 0; k < 9; k++)
                bsum[k] += y[k];
            if ((r + 1u) % per == 0u) {
                for (k = 0; k < 9; k++)
                    bsum[k] /= (double)per;
                acc_add(&acc, bsum);
                memset(bsum, 0, sizeof bsum);
            }
        }
    }
    for (ch = 0; ch < 3; ch++) {
        double nn = (double)acc.n, den = nn * (nn - 1.0);
        out->diffuse[ch] = acc.mean[ch];
        out->specular[ch] = acc.mean[3 + ch];
        out->rgb[ch] = acc.mean[6 + ch];
        out->diffuse_se[ch] = sqrt(acc.m2[ch] / den);
        out->specular_se[ch] = sqrt(acc.m2[3 + ch] / den);
        out->rgb_se[ch] = sqrt(acc.m2[6 + ch] / den);
    }
    out->samples = (uint64_t)opt->rounds *
                   (uint64_t)(((active >> 0) & 1u) + ((active >> 1) & 1u) + ((active >> 2) & 1u));
    return LTC_OK;
}

/* ---- many points ------------------------------------------------------------------------------------ */

typedef struct mc_task_result {
    ltc_status status;
    size_t index;
} mc_task_result;

typedef struct mc_job {
    const ltc__ref_source *src;
    const ltc__ref_mc_options *opt;
    const ltc__ref_mc_points *pts;
    mc_task_result *results;
} mc_job;

static void get3(const float *const a[3], size_t i, double out[3])
{
    out[0] = (double)a[0][i], out[1] = (double)a[1][i], out[2] = (double)a[2][i];
}

static void put3(double *const a[3], size_t i, const double v[3])
{
    if (a[0] && a[1] && a[2])
        a[0][i] = v[0], a[1][i] = v[1], a[2][i] = v[2];
}

static void mc_task(void *arg, size_t task, unsigned worker)
{
    mc_job *j = (mc_job *)arg;
    const ltc__ref_mc_points *p = j->pts;
    size_t b, e, i;
    mc_task_result res;
    (void)worker;
    res.status = LTC_OK;
    res.index = 0;
    ltc_partition_range(p->count, LTC__REF_MC_GRAIN, task, &b, &e);
    for (i = b; i < e; i++) {
        double pos[3], n[3], ng[3], v[3];
        ltc_surface m;
        ltc__ref_mc_result r;
        ltc_status st;
        int has_ng = p->geo_normal[0] && p->geo_normal[1] && p->geo_normal[2];
        get3(p->position, i, pos);
        get3(p->normal, i, n);
        get3(p->view, i, v);
        if (has_ng)
            get3(p->geo_normal, i, ng);
        m.base_color[0] = p->base_color[0][i], m.base_color[1] = p->base_color[1][i];
        m.base_color[2] = p->base_color[2][i];
        m.roughness = p->roughness[i], m.metallic = p->metallic[i];
        st = ltc__ref_shade_mc(j->src, j->opt, p->id ? p->id[i] : p->first_id + i, pos, n, has_ng ? ng : NULL, v, &m,
                               &r, NULL);
        if (st != LTC_OK) {
            memset(&r, 0, sizeof r);
            if (res.status == LTC_OK)
                res.status = st, res.index = i;
        }
        put3(p->rgb, i, r.rgb);
        put3(p->rgb_se, i, r.rgb_se);
        put3(p->diffuse, i, r.diffuse);
        put3(p->specular, i, r.specular);
    }
    j->results[task] = res;
}

size_t ltc__ref_shade_mc_points_bytes(size_t count)
{
    size_t tasks = ltc_partition_count(count, LTC__REF_MC_GRAIN);
    if (tasks > SIZE_MAX / sizeof(mc_task_result))
        return SIZE_MAX;
    return ltc_arena_cost(0, tasks * sizeof(mc_task_result), 0);
}

ltc_status ltc__ref_shade_mc_points(const ltc__ref_source *src, const ltc__ref_mc_options *opt,
                                    const ltc__ref_mc_points *pts, const ltc_port *port, ltc_arena *arena,
                                    ltc_error *err)
{
    size_t tasks, t;
    ltc_arena_mark mark;
    mc_job job;
    ltc_status st;
    int k;
    if (!opt || !pts || !arena)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "mc points: NULL argument");
    if ((st = check_options(src, opt, err)) != LTC_OK)
        return st;
    if (pts->count == 0)
        return LTC_OK;
    for (k = 0; k < 3; k++)
        if (!pts->position[k] || !pts->normal[k] || !pts->view[k] || !pts->base_color[k] || !pts->rgb[k])
            return ltc_error_set(err, LTC_ERR_INVALID_ARG, "mc points: NULL array");
    if (!pts->roughness || !pts->metallic)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "mc points: NULL array");
    if (port && (st = ltc_port_validate(port, err)) != LTC_OK)
        return st;
    tasks = ltc_partition_count(pts->count, LTC__REF_MC_GRAIN);
    mark = ltc_arena_save(arena);
    st = ltc_arena_alloc_array(arena, tasks, sizeof(mc_task_result), 0, (void **)&job.results);
    if (st != LTC_OK)
        return ltc_error_set(err, st, "mc points: %zu points need %zu arena bytes, %zu left", pts->count,
                             ltc__ref_shade_mc_points_bytes(pts->count), ltc_arena_remaining(arena));
    job.src = src;
    job.opt = opt;
    job.pts = pts;
    st = ltc_port_run(port, tasks, mc_task, &job);
    if (st != LTC_OK) {
        ltc_arena_rewind(arena, mark);
        return ltc_error_set(err, st, "mc points: the port failed (%s)", ltc_status_str(st));
    }
    for (t = 0; t < tasks; t++) {
        if (job.results[t].status != LTC_OK) {
            mc_task_result r = job.results[t];
            ltc_arena_rewind(arena, mark);
            return ltc_error_set(err, r.status, "mc points: point %zu: %s", r.index, ltc_status_str(r.status));
        }
    }
    ltc_arena_rewind(arena, mark);
    return LTC_OK;
}
