/* core/ref/env_ref.c -- double-precision diffuse and GGX references under an equirectangular map taken as
 * piecewise-constant pixels (core/ref/env_ref.h). */
#include <math.h>
#include <string.h>

#include "env_ref.h"
#include "ltcir/ggx.h"
#include "ltcir/texture.h"
#include "internal.h"


static size_t cost_add(size_t off, size_t count, size_t size)
{
    size_t c;
    if (off == SIZE_MAX || (size && count > SIZE_MAX / size))
        return SIZE_MAX;
    c = ltc_arena_cost(off, count * size, 0);
    return c == SIZE_MAX || c > SIZE_MAX - off ? SIZE_MAX : off + c;
}

size_t ltc__ref_env_bytes(uint32_t width, uint32_t height)
{
    size_t n = (size_t)width * height, off;
    off = cost_add(0, n * 3u, sizeof(double));
    off = cost_add(off, n + 1u, sizeof(double));
    off = cost_add(off, height, sizeof(double));
    off = cost_add(off, height, sizeof(double));
    off = cost_add(off, (size_t)height + 1u, sizeof(double));
    off = cost_add(off, width, sizeof(double));
    return cost_add(off, width, sizeof(double));
}

static double mean_rgb(const float *p)
{
    double m = ((double)p[0] + (double)p[1] + (double)p[2]) / 3.0;
    return m > 0.0 ? m : 0.0;
}

ltc_status ltc__ref_env_init(ltc__ref_env *env, const ltc_image *map, ltc_arena *arena, ltc_error *err)
{
    uint32_t W, H, i, j;
    size_t n;
    ltc_arena_mark mark;
    ltc_status st;
    double acc = 0.0;
    if (!env || !map || !arena)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "env reference: NULL argument");
    if ((st = ltc_equirect_check(map, err)) != LTC_OK)
        return st;
    memset(env, 0, sizeof *env);
    W = map->width, H = map->height, n = (size_t)W * H;
    mark = ltc_arena_save(arena);
    st = ltc_arena_alloc_array(arena, n * 3u, sizeof(double), 0, (void **)&env->lo);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(arena, n + 1u, sizeof(double), 0, (void **)&env->cdf);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(arena, H, sizeof(double), 0, (void **)&env->se);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(arena, H, sizeof(double), 0, (void **)&env->ce);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(arena, (size_t)H + 1u, sizeof(double), 0, (void **)&env->zt);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(arena, W, sizeof(double), 0, (void **)&env->cp);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(arena, W, sizeof(double), 0, (void **)&env->sp);
    if (st != LTC_OK) {
        ltc_arena_rewind(arena, mark);
        memset(env, 0, sizeof *env);
        return ltc_error_set(err, st, "env reference: a %ux%u map needs %zu arena bytes", (unsigned)W, (unsigned)H,
                             ltc__ref_env_bytes(W, H));
    }
    env->map = map, env->W = W, env->H = H;
    for (i = 0; i <= H; i++)
        env->zt[i] = sin((0.5 - (double)i / H) * LTC__PI_D);
    for (i = 0; i < H; i++) {
        double el = (0.5 - (i + 0.5) / H) * LTC__PI_D;
        env->se[i] = sin(el), env->ce[i] = cos(el);
    }
    for (j = 0; j < W; j++) {
        double phi = (0.5 - (j + 0.5) / W) * 2.0 * LTC__PI_D;
        env->cp[j] = cos(phi), env->sp[j] = sin(phi);
    }
    env->cdf[0] = 0.0;
    for (i = 0; i < H; i++) {
        /* (2 pi / W)(sin top - sin bottom), written as 2 cos(centre) sin(half height) */
        double omega = 2.0 * LTC__PI_D / W * 2.0 * env->ce[i] * sin(0.5 * LTC__PI_D / H);
        for (j = 0; j < W; j++) {
            size_t p = (size_t)i * W + j;
            const float *px = map->data + p * map->channels;
            int c;
            for (c = 0; c < 3; c++)
                env->lo[3 * p + (size_t)c] = (double)px[c] * omega;
            acc += mean_rgb(px) * omega;
            env->cdf[p + 1] = acc;
        }
    }
    env->total = acc;
    if (acc > 0.0)
        for (n = 1; n <= (size_t)W * H; n++)
            env->cdf[n] /= acc;
    return LTC_OK;
}

void ltc__ref_env_diffuse(const ltc__ref_env *env, const double n[3], double rgb[3])
{
    double s[3] = {0.0, 0.0, 0.0};
    uint32_t i, j;
    for (i = 0; i < env->H; i++) {
        double a = env->ce[i] * n[0], b = env->ce[i] * n[1], c = env->se[i] * n[2];
        const double *lo = env->lo + (size_t)i * env->W * 3u;
        for (j = 0; j < env->W; j++) {
            double cosv = a * env->cp[j] + b * env->sp[j] + c;
            if (cosv > 0.0) {
                s[0] += lo[3 * j] * cosv;
                s[1] += lo[3 * j + 1] * cosv;
                s[2] += lo[3 * j + 2] * cosv;
            }
        }
    }
    rgb[0] = s[0] / LTC__PI_D, rgb[1] = s[1] / LTC__PI_D, rgb[2] = s[2] / LTC__PI_D;
}

/* ---- sampling ------------------------------------------------------------------------------------- */

typedef struct rng {
    uint64_t s;
} rng;

static uint64_t rng_next(rng *r)
{
    uint64_t z = (r->s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

static double rng_uniform(rng *r) { return (double)(rng_next(r) >> 11) * (1.0 / 9007199254740992.0); }

static double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

/* the pixel that contains direction d (unit) */
static size_t pixel_of(const ltc__ref_env *env, const double d[3])
{
    double u = 0.5 - atan2(d[1], d[0]) / (2.0 * LTC__PI_D), z = d[2] > 1.0 ? 1.0 : d[2] < -1.0 ? -1.0 : d[2];
    double v = 0.5 + asin(z) / LTC__PI_D;
    long j = (long)floor(u * env->W), i = (long)floor((1.0 - v) * env->H);
    j = j < 0 ? 0 : j >= (long)env->W ? (long)env->W - 1 : j;
    i = i < 0 ? 0 : i >= (long)env->H ? (long)env->H - 1 : i;
    return (size_t)i * env->W + (size_t)j;
}

/* the light-sampling density of pixel p per steradian */
static double light_pdf(const ltc__ref_env *env, size_t p)
{
    return env->total > 0.0 ? mean_rgb(env->map->data + p * env->map->channels) / env->total : 0.0;
}

/* the first p with cdf[p + 1] > x */
static size_t cdf_find(const ltc__ref_env *env, double x)
{
    size_t lo = 0, hi = (size_t)env->W * env->H - 1u;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2u;
        if (env->cdf[mid + 1] > x)
            hi = mid;
        else
            lo = mid + 1u;
    }
    return lo;
}

void ltc__ref_env_specular(const ltc__ref_env *env, const double n[3], const double v[3], double roughness,
                           unsigned samples, uint64_t seed, double rgb[3])
{
    double alpha = ltc_ggx_alpha_d(roughness), x[3], y[3], vl[3], s[3] = {0.0, 0.0, 0.0}, nn[3], vv[3], len, nb, nl;
    unsigned k, i, j, q;
    const unsigned C = env->map->channels;
    rng r;
    int c;
    rgb[0] = rgb[1] = rgb[2] = 0.0;
    len = sqrt(dot3(n, n));
    nb = sqrt(dot3(v, v));
    if (samples == 0 || !(len > 0.0) || !(nb > 0.0))
        return;
    for (c = 0; c < 3; c++)
        nn[c] = n[c] / len, vv[c] = v[c] / nb;
    n = nn, v = vv;
    if (!(dot3(n, v) > 0.0))
        return;
    r.s = seed;
    /* shading frame: z = n, x along v's tangent part, or any tangent when v is (nearly) n */
    for (c = 0; c < 3; c++)
        x[c] = v[c] - dot3(v, n) * n[c];
    len = sqrt(dot3(x, x));
    if (len < 1e-6) {
        double t[3] = {1.0, 0.0, 0.0};
        if (fabs(n[0]) > 0.6)
            t[0] = 0.0, t[1] = 1.0;
        for (c = 0; c < 3; c++)
            x[c] = t[c] - dot3(t, n) * n[c];
        len = sqrt(dot3(x, x));
    }
    for (c = 0; c < 3; c++)
        x[c] /= len;
    y[0] = n[1] * x[2] - n[2] * x[1], y[1] = n[2] * x[0] - n[0] * x[2], y[2] = n[0] * x[1] - n[1] * x[0];
    vl[0] = dot3(v, x), vl[1] = dot3(v, y), vl[2] = dot3(v, n);
    for (k = 1; k * k < samples; k++)
        ;
    nb = (double)k * k;
    nl = env->total > 0.0 ? (double)samples : 0.0;
    /* the lobe's samples, k x k jittered strata */
    for (i = 0; i < k; i++)
        for (j = 0; j < k; j++) {
            double u1 = (i + rng_uniform(&r)) / k, u2 = (j + rng_uniform(&r)) / k, ll[3], l[3], pb, f, w;
            const float *px;
            size_t p;
            pb = ltc_ggx_sample_d(alpha, vl, u1, u2, ll);
            if (!(pb > 0.0) || ll[2] <= 0.0)
                continue;
            f = ltc_ggx_lobe_d(alpha, vl, ll);
            for (c = 0; c < 3; c++)
                l[c] = ll[0] * x[c] + ll[1] * y[c] + ll[2] * n[c];
            p = pixel_of(env, l);
            px = env->map->data + p * C;
            w = f / (nb * pb + nl * light_pdf(env, p));
            for (c = 0; c < 3; c++)
                s[c] += w * (double)px[c];
        }
    /* the map's samples: strata of the distribution, uniform in solid angle within the pixel */
    for (q = 0; nl > 0.0 && q < samples; q++) {
        size_t p = cdf_find(env, (q + rng_uniform(&r)) / samples);
        uint32_t pi = (uint32_t)(p / env->W), pj = (uint32_t)(p % env->W);
        double z = env->zt[pi + 1] + (env->zt[pi] - env->zt[pi + 1]) * rng_uniform(&r);
        double phi = (0.5 - (pj + rng_uniform(&r)) / env->W) * 2.0 * LTC__PI_D, ce = sqrt(1.0 - z * z);
        double l[3], ll[3], f, pb, w;
        const float *px = env->map->data + p * C;
        l[0] = ce * cos(phi), l[1] = ce * sin(phi), l[2] = z;
        ll[0] = dot3(l, x), ll[1] = dot3(l, y), ll[2] = dot3(l, n);
        if (ll[2] <= 0.0)
            continue;
        f = ltc_ggx_lobe_d(alpha, vl, ll);
        if (!(f > 0.0))
            continue;
        pb = ltc_ggx_pdf_d(alpha, vl, ll);
        w = f / (nb * pb + nl * light_pdf(env, p));
        for (c = 0; c < 3; c++)
            s[c] += w * (double)px[c];
    }
    rgb[0] = s[0], rgb[1] = s[1], rgb[2] = s[2];
}

/* ---- batches --------------------------------------------------------------------------------------- */

typedef struct shade_job {
    const ltc__ref_env *env;
    const float *normal, *view, *roughness;
    unsigned n_rough, samples;
    uint64_t seed;
    double *diffuse, *specular;
    size_t count;
} shade_job;

#define ER_GRAIN 8u

static void shade_task(void *arg, size_t task, unsigned worker)
{
    const shade_job *j = (const shade_job *)arg;
    size_t b, e, i;
    unsigned r;
    (void)worker;
    ltc_partition_range(j->count, ER_GRAIN, task, &b, &e);
    for (i = b; i < e; i++) {
        double n[3], v[3];
        int c;
        for (c = 0; c < 3; c++)
            n[c] = (double)j->normal[3 * i + (size_t)c], v[c] = (double)j->view[3 * i + (size_t)c];
        ltc__ref_env_diffuse(j->env, n, &j->diffuse[3 * i]);
        for (r = 0; r < j->n_rough; r++)
            ltc__ref_env_specular(j->env, n, v, (double)j->roughness[r], j->samples,
                                  j->seed ^ ((uint64_t)i * 0x100000001B3ull + r + 1u) * 0x9E3779B97F4A7C15ull,
                                  &j->specular[(i * j->n_rough + r) * 3u]);
    }
}

ltc_status ltc__ref_env_shade(const ltc__ref_env *env, size_t count, const float *normal, const float *view,
                              const float *roughness, unsigned n_rough, unsigned samples, uint64_t seed,
                              const ltc_port *port, double *diffuse, double *specular)
{
    shade_job j;
    if (!env || !normal || !view || !diffuse || (n_rough && (!roughness || !specular)))
        return LTC_ERR_INVALID_ARG;
    j.env = env, j.normal = normal, j.view = view, j.roughness = roughness, j.n_rough = n_rough;
    j.samples = samples, j.seed = seed, j.diffuse = diffuse, j.specular = specular, j.count = count;
    return ltc_port_run(port, ltc_partition_count(count, ER_GRAIN), shade_task, &j);
}
