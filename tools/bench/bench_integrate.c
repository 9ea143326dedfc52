/* ltcir-bench integrate -- LTC integration kernels per SIMD back end (one core), and with --approx the error
 * of the gradation-specular approximation against quadrature over roughness x incidence x triangle size. */
#define _POSIX_C_SOURCE 200809L /* clock_gettime(CLOCK_THREAD_CPUTIME_ID) */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <time.h>
#include <stdlib.h>
#include <string.h>

#include "bench.h"
#include "bench_grazing.h" /* before ltcir/config.h: a declaration only, used under LTC_CORE_DOUBLE */
#include "ltcir/integrate.h"
#include "ltcir/shade.h"
#include "ltcir/texture.h"
#include "simd/kernels.h"
#include "tool_args.h"
#ifdef LTC_CORE_DOUBLE
#include "ref/integrate_ref.h"
#endif
#ifdef LTC_BENCH_HAVE_EXR
#include "ltcir/plugin_exr.h"
#include "tool.h"
#endif

#define PI_D 3.14159265358979323846

typedef struct int_arg {
    ltc_simd_backend backend;
    int moments, lobes;
    size_t n;
    const float *v[9];
    const float *minv[9], *m[9], *amp;
    float tri1[9];
    ltc_lobe lobe;
    float *e, *px, *py, *pz;
} int_arg;

static void run_once(void *p)
{
    int_arg *a = (int_arg *)p;
    if (a->lobes)
        ltc__int_lobes_on(a->backend, a->minv, a->m, a->amp, 0, a->n, a->tri1, a->e, a->moments ? a->px : NULL,
                          a->moments ? a->py : NULL, a->moments ? a->pz : NULL);
    else
        ltc__int_tris_on(a->backend, a->lobe.minv, a->lobe.m, a->lobe.amplitude, 0, a->n, a->v, a->e,
                         a->moments ? a->px : NULL, a->moments ? a->py : NULL, a->moments ? a->pz : NULL);
}

/* Seconds of this thread's CPU time per call, the best of 5 runs of >= 0.05 s each: on a shared machine the
 * wall clock (bench_time) also counts the time other processes hold the core. */
static double cpu_time(void (*fn)(void *), void *arg)
{
    return bench_cpu_time(fn, arg, 5, 0.05);
}

/* a geodesic sphere: 20 * 4^level triangles, CCW from outside -- an environment's light mesh */
static size_t geosphere(int level, float *v[9], size_t cap)
{
    static const int f[20][3] = {{0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                                 {11, 10, 2}, {10, 7, 6}, {7, 1, 8}, {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8},
                                 {3, 8, 9}, {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
    double t = (1 + sqrt(5.0)) / 2, ico[12][3] = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                                                  {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
    size_t n = 20, i, lv;
    int k, j;
    for (i = 0; i < 20; i++)
        for (k = 0; k < 3; k++) {
            double *p = ico[f[i][k]], l = sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
            for (j = 0; j < 3; j++)
                v[3 * k + j][i] = (float)(p[j] / l);
        }
    for (lv = 0; lv < (size_t)level && n * 4 <= cap; lv++) {
        size_t m = n;
        for (i = 0; i < m; i++) {
            float P[6][3];
            int q;
            for (k = 0; k < 3; k++)
                for (j = 0; j < 3; j++)
                    P[k][j] = v[3 * k + j][i];
            for (k = 0; k < 3; k++) {
                float s = 0;
                for (j = 0; j < 3; j++)
                    P[3 + k][j] = P[k][j] + P[(k + 1) % 3][j], s += P[3 + k][j] * P[3 + k][j];
                for (j = 0; j < 3; j++)
                    P[3 + k][j] /= sqrtf(s);
            }
            {
                /* children: (0,3,5) (3,1,4) (5,4,2) (3,4,5) */
                static const int ch[4][3] = {{0, 3, 5}, {3, 1, 4}, {5, 4, 2}, {3, 4, 5}};
                size_t dst[4];
                dst[0] = i, dst[1] = n, dst[2] = n + 1, dst[3] = n + 2;
                for (q = 0; q < 4; q++)
                    for (k = 0; k < 3; k++)
                        for (j = 0; j < 3; j++)
                            v[3 * k + j][dst[q]] = P[ch[q][k]][j];
            }
            n += 3;
        }
    }
    return n;
}

/* splitmix64 -> uniform in [0, 1) */
static double urand(unsigned long long *s)
{
    unsigned long long z = (*s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return (double)(z >> 11) * (1.0 / 9007199254740992.0);
}

#ifdef LTC_CORE_DOUBLE
/* ---- --approx: the gradation-specular approximation against quadrature ---- */
static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static int approx_study(int ntri)
{
    static const double rough[] = {0.1, 0.25, 0.5, 0.75, 1.0}, theta_deg[] = {0, 30, 60, 80},
                        radius[] = {0.05, 0.2, 0.5};
    /* the variants: double closed forms of each choice, then the float kernel (the library) */
    static const int modes[] = {LTC__MP_MEAN, LTC__MP_CENTROID, LTC__MP_EFULL, LTC__MP_GEO, LTC__MP_QUAD, LTC__MP_JAC};
    static const char *const names[] = {"m'=mu/|mu|", "m'=centroid", "|phi|=E", "|phi|=sqrt(E|mu|/pi)",
                                        "1/|Mw| 4-point", "Jacobian R (lib)", "float kernel"};
    enum { NV = 7 };
    unsigned long long seed = 1234;
    size_t ri, ti, si;
    double *err = (double *)malloc(sizeof(double) * (size_t)ntri * NV), all[NV][3];
    int cells = 0, vi;
    if (!err)
        return 1;
    memset(all, 0, sizeof all);
    printf("gradation-specular approximation: relative error of int D L (affine model, vertex radiances uniform in "
           "[0,1]) against double quadrature.\nLobe per (roughness r, incidence theta): M = R(theta) diag(a, a, 1), "
           "a = r^2 (an isotropic stand-in for the fitted LTC); %d triangles per cell, centred on directions drawn "
           "from D, angular radius rho.\nColumns: median / p95 / max relative error in %% of each variant (double "
           "closed forms; the last: the float kernel, which implements the Jacobian R).\n",
           ntri);
    printf("%4s %3s %4s", "r", "th", "rho");
    for (vi = 0; vi < NV; vi++)
        printf(" | %20s", names[vi]);
    printf("\n");
    for (ri = 0; ri < sizeof rough / sizeof rough[0]; ri++)
        for (ti = 0; ti < sizeof theta_deg / sizeof theta_deg[0]; ti++)
            for (si = 0; si < sizeof radius / sizeof radius[0]; si++) {
                double a = rough[ri] * rough[ri], th = theta_deg[ti] * PI_D / 180.0;
                ltc_lobe fl;
                ltc__ref_lobe rl;
                int i, n = 0;
                (void)ltc_lobe_from_params(&fl, (float)th, 1.0f, (float)a, (float)a, 0.0f, NULL);
                ltc__ref_lobe_of(&rl, &fl);
                for (i = 0; i < ntri; i++) {
                    float c[3], fv[3][3], rad[3];
                    double dv[3][3], t1[3], t2[3], ref, g[3], l;
                    ltc_gradation L;
                    int k, j;
                    ltc_lobe_sample(&fl, (float)urand(&seed), (float)urand(&seed), c);
                    /* tangent frame at c */
                    if (fabs((double)c[0]) < 0.9)
                        t1[0] = 0, t1[1] = -(double)c[2], t1[2] = (double)c[1];
                    else
                        t1[0] = (double)c[2], t1[1] = 0, t1[2] = -(double)c[0];
                    l = sqrt(t1[0] * t1[0] + t1[1] * t1[1] + t1[2] * t1[2]);
                    for (j = 0; j < 3; j++)
                        t1[j] /= l;
                    t2[0] = (double)c[1] * t1[2] - (double)c[2] * t1[1];
                    t2[1] = (double)c[2] * t1[0] - (double)c[0] * t1[2];
                    t2[2] = (double)c[0] * t1[1] - (double)c[1] * t1[0];
                    for (k = 0; k < 3; k++) {
                        double ang = 2 * PI_D * k / 3 + urand(&seed), rr = tan(radius[si]);
                        double p[3];
                        for (j = 0; j < 3; j++)
                            p[j] = (double)c[j] + rr * (cos(ang) * t1[j] + sin(ang) * t2[j]);
                        l = sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
                        for (j = 0; j < 3; j++)
                            fv[k][j] = (float)(p[j] / l), dv[k][j] = (double)fv[k][j];
                        rad[k] = (float)urand(&seed);
                    }
                    if (ltc__ref_orientation((const double(*)[3])dv) < 0)
                        for (j = 0; j < 3; j++) {
                            float tf = fv[1][j];
                            double td = dv[1][j];
                            fv[1][j] = fv[2][j], fv[2][j] = tf, dv[1][j] = dv[2][j], dv[2][j] = td;
                            if (j == 0)
                                tf = rad[1], rad[1] = rad[2], rad[2] = tf;
                        }
                    if (ltc_gradation_fit((const float(*)[3])fv, rad, LTC_GRADATION_AFFINE, &L, NULL) != LTC_OK)
                        continue;
                    for (j = 0; j < 3; j++)
                        g[j] = (double)L.slope[j];
                    ref = ltc__ref_ltc(&rl, (const double(*)[3])dv, (double)L.constant, g, NULL);
                    if (!(fabs(ref) > 1e-12))
                        continue;
                    for (vi = 0; vi + 1 < NV; vi++) {
                        double e, phi[3];
                        ltc__ref_moments_closed(&rl, (const double(*)[3])dv, modes[vi], &e, phi);
                        err[vi * ntri + n] =
                            fabs((double)L.constant * e + g[0] * phi[0] + g[1] * phi[1] + g[2] * phi[2] - ref) / fabs(ref);
                    }
                    err[(NV - 1) * ntri + n] =
                        fabs((double)ltc_integrate_gradation(&fl, (const float(*)[3])fv, &L, 0) - ref) / fabs(ref);
                    n++;
                }
                if (!n)
                    continue;
                printf("%4.2f %3.0f %4.2f", rough[ri], theta_deg[ti], radius[si]);
                for (vi = 0; vi < NV; vi++) {
                    double *e = err + vi * ntri;
                    qsort(e, (size_t)n, sizeof(double), cmp_d);
                    printf(" | %6.2f %6.2f %6.2f", 100 * e[n / 2], 100 * e[(n * 95) / 100], 100 * e[n - 1]);
                    all[vi][0] += e[n / 2], all[vi][1] += e[(n * 95) / 100], all[vi][2] += e[n - 1];
                }
                printf("\n");
                cells++;
            }
    if (cells) {
        printf("mean over the %d cells of median / p95 / max (%%):\n", cells);
        for (vi = 0; vi < NV; vi++)
            printf("  %-22s %7.3f %7.3f %7.3f\n", names[vi], 100 * all[vi][0] / cells, 100 * all[vi][1] / cells,
                   100 * all[vi][2] / cells);
    }
    free(err);
    return 0;
}

/* ---- --models: linear vs affine gradation on a smooth environment with a sun ---- */
/* an equirectangular environment (bilinear, ltc_equirect_lookup; Rec. 709 luminance), when loaded */
static const ltc_image *env_img;
static unsigned env_w, env_h;

static double env_map(const double u[3])
{
    float d[3] = {(float)u[0], (float)u[1], (float)u[2]}, rgb[3];
    ltc_equirect_lookup(env_img, d, rgb);
    return 0.2126 * (double)rgb[0] + 0.7152 * (double)rgb[1] + 0.0722 * (double)rgb[2];
}

static double env_true(const double u[3])
{
    static const double sdir[3] = {0.31234752, 0.20823168, 0.92684898}; /* normalize(0.3, 0.2, 0.89) */
    double d = u[0] * sdir[0] + u[1] * sdir[1] + u[2] * sdir[2];
    if (env_img)
        return env_map(u);
    return 0.2 + 0.3 * (1.0 + u[2]) + 4.0 * exp(60.0 * (d - 1.0)) +
           0.15 * (1.0 + sin(4.0 * u[0] + 1.0) * cos(3.0 * u[1]));
}

typedef struct env_ctx {
    const double *n;
} env_ctx;

static double f_env_diffuse(const double u[3], void *ctx)
{
    const env_ctx *c = (const env_ctx *)ctx;
    double z = u[0] * c->n[0] + u[1] * c->n[1] + u[2] * c->n[2];
    return z > 0.0 ? env_true(u) * z / PI_D : 0.0;
}

/* rotate w into the frame whose +z is n */
static void to_frame(const double n[3], const double w[3], float out[3])
{
    double t1[3], t2[3], l;
    if (fabs(n[0]) < 0.9)
        t1[0] = 0, t1[1] = -n[2], t1[2] = n[1];
    else
        t1[0] = n[2], t1[1] = 0, t1[2] = -n[0];
    l = sqrt(t1[0] * t1[0] + t1[1] * t1[1] + t1[2] * t1[2]);
    t1[0] /= l, t1[1] /= l, t1[2] /= l;
    t2[0] = n[1] * t1[2] - n[2] * t1[1], t2[1] = n[2] * t1[0] - n[0] * t1[2], t2[2] = n[0] * t1[1] - n[1] * t1[0];
    out[0] = (float)(w[0] * t1[0] + w[1] * t1[1] + w[2] * t1[2]);
    out[1] = (float)(w[0] * t2[0] + w[1] * t2[1] + w[2] * t2[2]);
    out[2] = (float)(w[0] * n[0] + w[1] * n[1] + w[2] * n[2]);
}

#ifdef LTC_BENCH_HAVE_EXR
/* the arena of an EXR decoded from memory, measured by a first decode (tools/common/tool.h) */
typedef struct exr_memory {
    const void *data;
    size_t size;
} exr_memory;

static ltc_status exr_memory_load(void *user, ltc_arena *arena, ltc_error *err)
{
    const exr_memory *m = (const exr_memory *)user;
    ltc_load_options lo;
    ltc_image img;
    memset(&lo, 0, sizeof lo);
    return ltc_exr_load_memory(m->data, m->size, &lo, arena, &img, err);
}

static size_t exr_memory_bytes(const void *data, size_t size)
{
    exr_memory m;
    m.data = data;
    m.size = size;
    return tool_measure(exr_memory_load, &m, TOOL_LOAD_FIRST_BYTES(size));
}
#endif

static int models_study(const char *exr_path)
{
    enum { CAPM = 20 * 256, NN = 16 };
    float *buf = (float *)malloc(sizeof(float) * CAPM * 9);
    float *v[9];
    double normals[NN][3], ref[NN];
    unsigned long long seed = 99;
    int level, k, j, i;
#ifdef LTC_BENCH_HAVE_EXR
    tool_arena ta;
    void *file = NULL;
    ta.block = NULL;
    if (exr_path) {
        FILE *f;
        long size;
        ltc_image img;
        ltc_load_options lo;
        ltc_error err = {0};
        errno = 0;
        f = fopen(exr_path, "rb");
        if (!f || fseek(f, 0, SEEK_END) || (size = ftell(f)) <= 0 || fseek(f, 0, SEEK_SET) ||
            !(file = malloc((size_t)size)) || fread(file, 1, (size_t)size, f) != (size_t)size) {
            fprintf(stderr, "ltcir-bench integrate: %s: cannot read: %s\n", exr_path,
                    errno ? strerror(errno) : "empty or short file");
            if (f)
                fclose(f);
            free(file);
            free(buf);
            return 1;
        }
        fclose(f);
        memset(&lo, 0, sizeof lo);
        if (tool_arena_init(&ta, exr_memory_bytes(file, (size_t)size)) ||
            ltc_exr_load_memory(file, (size_t)size, &lo, &ta.arena, &img, &err) != LTC_OK) {
            fprintf(stderr, "ltcir-bench integrate: %s: %s\n", exr_path, err.message);
            free(file);
            free(buf);
            tool_arena_free(&ta);
            return 1;
        }
        if (ltc_equirect_check(&img, &err) != LTC_OK) {
            fprintf(stderr, "ltcir-bench integrate --models: %s: %s\n", exr_path, err.message);
            free(file);
            free(buf);
            tool_arena_free(&ta);
            return 1;
        }
        env_img = &img, env_w = img.width, env_h = img.height;
        printf("environment %s\n", exr_path);
    }
#else
    if (exr_path) {
        fprintf(stderr, "ltcir-bench integrate --models FILE.exr needs the EXR plugin (LTC_BUILD_PLUGINS)\n");
        free(buf);
        return 2;
    }
#endif
    if (!buf)
        return 1;
    for (k = 0; k < 9; k++)
        v[k] = buf + (size_t)k * CAPM;
    for (i = 0; i < NN; i++) {
        double z = 2 * urand(&seed) - 1, p = 2 * PI_D * urand(&seed), r = sqrt(1 - z * z);
        normals[i][0] = r * cos(p), normals[i][1] = r * sin(p), normals[i][2] = z;
    }
    /* the reference: int L_true (n.u)+ / pi over the sphere: the exact sum over the map's pixels (constant
     * over each), or adaptive quadrature over a level-4 mesh for the analytic sky */
    if (env_img) {
        unsigned pi_, pj;
        for (i = 0; i < NN; i++)
            ref[i] = 0.0;
        for (pi_ = 0; pi_ < env_h; pi_++) {
            double lat_t = (0.5 - (double)pi_ / env_h) * PI_D, lat_b = (0.5 - (double)(pi_ + 1) / env_h) * PI_D;
            double lat = 0.5 * (lat_t + lat_b), dom = 2 * PI_D / env_w * (sin(lat_t) - sin(lat_b));
            for (pj = 0; pj < env_w; pj++) {
                double phi = (0.5 - (pj + 0.5) / env_w) * 2 * PI_D, d[3], L;
                d[0] = cos(lat) * cos(phi), d[1] = cos(lat) * sin(phi), d[2] = sin(lat);
                L = env_map(d);
                for (i = 0; i < NN; i++) {
                    double z = d[0] * normals[i][0] + d[1] * normals[i][1] + d[2] * normals[i][2];
                    if (z > 0)
                        ref[i] += L * z / PI_D * dom;
                }
            }
        }
    } else {
        size_t n = geosphere(4, v, CAPM), t;
        for (i = 0; i < NN; i++) {
            env_ctx c;
            c.n = normals[i];
            ref[i] = 0.0;
            for (t = 0; t < n; t++) {
                double tri[3][3], p[4][3];
                int m;
                for (k = 0; k < 9; k++)
                    tri[k / 3][k % 3] = (double)v[k][t];
                m = ltc__ref_clip((const double(*)[3])tri, 3, normals[i], p);
                for (k = 1; k + 1 < m; k++)
                    ref[i] += ltc__ref_quad_tri(p[0], p[k], p[k + 1], f_env_diffuse, &c, 1e-10);
            }
        }
    }
    if (env_img)
        printf("gradation models on an environment map (%ux%u, luminance, constant per pixel), geodesic light meshes:\n",
               env_w, env_h);
    else
        printf("gradation models on a smooth environment with a sun (L = 0.2 + 0.3 (1 + z) + 4 exp(60 (s.u - 1)) + "
               "0.15 (1 + sin(4x + 1) cos(3y))), geodesic light meshes:\n");
    printf(
"  fit: relative RMS of L_model - L over each triangle (centroid and 3 interior points, solid-angle "
           "weighted); at centroid: mean relative error at the centroids\n"
           "  diffuse: relative error of the exact diffuse integral of the model vs quadrature of L, %d normals "
           "(mean / max)\n", NN);
    printf("%5s %6s | %-26s | %-26s | %-26s\n", "level", "tris", "constant (vertex mean)", "linear g.u",
           "affine c + g.u");
    printf("%5s %6s | %8s %8s %8s | %8s %8s %8s | %8s %8s %8s\n", "", "", "fit%", "ctr%", "diff%", "fit%", "ctr%",
           "diff%", "fit%", "ctr%", "diff%");
    for (level = 0; level <= 4; level++) {
        size_t n = geosphere(level, v, CAPM), t;
        double fit_num[3] = {0, 0, 0}, fit_den = 0, ctr[3] = {0, 0, 0}, dmean[3] = {0, 0, 0}, dmax[3] = {0, 0, 0};
        int model;
        for (t = 0; t < n; t++) {
            float fv[3][3], rad[3];
            double dv[3][3], om;
            ltc_gradation L[3];
            static const double bary[4][3] = {{1.0 / 3, 1.0 / 3, 1.0 / 3}, {0.6, 0.2, 0.2}, {0.2, 0.6, 0.2},
                                              {0.2, 0.2, 0.6}};
            for (k = 0; k < 9; k++)
                fv[k / 3][k % 3] = v[k][t], dv[k / 3][k % 3] = (double)v[k][t];
            for (k = 0; k < 3; k++)
                rad[k] = (float)env_true(dv[k]);
            L[0].constant = (rad[0] + rad[1] + rad[2]) / 3.0f, L[0].slope[0] = L[0].slope[1] = L[0].slope[2] = 0.0f;
            (void)ltc_gradation_fit((const float(*)[3])fv, rad, LTC_GRADATION_LINEAR, &L[1], NULL);
            (void)ltc_gradation_fit((const float(*)[3])fv, rad, LTC_GRADATION_AFFINE, &L[2], NULL);
            om = (double)ltc_sph_solid_angle(fv[0], fv[1], fv[2]);
            for (j = 0; j < 4; j++) {
                double p[3], l, lt;
                float pf[3];
                for (k = 0; k < 3; k++)
                    p[k] = bary[j][0] * dv[0][k] + bary[j][1] * dv[1][k] + bary[j][2] * dv[2][k];
                l = sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
                for (k = 0; k < 3; k++)
                    p[k] /= l, pf[k] = (float)p[k];
                lt = env_true(p);
                for (model = 0; model < 3; model++) {
                    double d = (double)ltc_gradation_radiance(&L[model], pf) - lt;
                    fit_num[model] += om * d * d / 4;
                    if (j == 0)
                        ctr[model] += fabs(d) / lt / (double)n;
                }
                fit_den += om * lt * lt / 4;
            }
        }
        for (i = 0; i < NN; i++) {
            double sum[3] = {0, 0, 0};
            for (t = 0; t < n; t++) {
                float fv[3][3], rad[3];
                double dv[3][3];
                ltc_gradation L[3];
                for (k = 0; k < 9; k++)
                    dv[k / 3][k % 3] = (double)v[k][t];
                for (k = 0; k < 3; k++) {
                    to_frame(normals[i], dv[k], fv[k]);
                    rad[k] = (float)env_true(dv[k]);
                }
                L[0].constant = (rad[0] + rad[1] + rad[2]) / 3.0f, L[0].slope[0] = L[0].slope[1] = L[0].slope[2] = 0.0f;
                (void)ltc_gradation_fit((const float(*)[3])fv, rad, LTC_GRADATION_LINEAR, &L[1], NULL);
                (void)ltc_gradation_fit((const float(*)[3])fv, rad, LTC_GRADATION_AFFINE, &L[2], NULL);
                for (model = 0; model < 3; model++)
                    sum[model] += (double)ltc_gradation_diffuse((const float(*)[3])fv, &L[model], 0);
            }
            for (model = 0; model < 3; model++) {
                double e = fabs(sum[model] - ref[i]) / ref[i];
                dmean[model] += e / NN;
                if (e > dmax[model])
                    dmax[model] = e;
            }
        }
        printf("%5d %6u |", level, (unsigned)n);
        for (model = 0; model < 3; model++)
            printf(" %8.3f %8.3f %8.3f%s", 100 * sqrt(fit_num[model] / fit_den), 100 * ctr[model], 100 * dmean[model],
                   model < 2 ? " |" : "\n");
        printf("%5s %6s |", "", "");
        for (model = 0; model < 3; model++)
            printf(" %8s %8s %8.3f%s", "", "max", 100 * dmax[model], model < 2 ? " |" : "\n");
    }
    free(buf);
#ifdef LTC_BENCH_HAVE_EXR
    if (exr_path) {
        env_img = NULL;
        free(file);
        tool_arena_free(&ta);
    }
#endif
    return 0;
}
#endif

/* --rounds R: the supported back ends interleaved over R rounds, per workload (see bench_rounds) */
typedef struct rounds_arg {
    int_arg *a;
    int nb;
    ltc_simd_backend be[LTC_SIMD_BACKEND_COUNT];
} rounds_arg;

static void rounds_set(void *p, int v)
{
    rounds_arg *r = (rounds_arg *)p;
    r->a->backend = r->be[v];
}

static void rounds_run(void *p)
{
    run_once(((rounds_arg *)p)->a);
}

static int rounds_study(int_arg *a, int rounds)
{
    static const char *const wl[6] = {"tris const", "tris grad", "lobes const", "lobes grad", "tris const upper",
                                      "tris grad upper"};
    const char *names[LTC_SIMD_BACKEND_COUNT];
    rounds_arg r;
    size_t n_all = a->n, n_up = 0, i;
    const float *v_all[9];
    float *up = (float *)malloc(sizeof(float) * 9 * a->n);
    int k, w, b;
    if (!up)
        return 1;
    /* the upper hemisphere of the mesh: triangles with every vertex at z >= 0 (no horizon culling) */
    for (k = 0; k < 9; k++)
        v_all[k] = a->v[k];
    for (i = 0; i < n_all; i++)
        if (v_all[2][i] >= 0.0f && v_all[5][i] >= 0.0f && v_all[8][i] >= 0.0f) {
            for (k = 0; k < 9; k++)
                up[(size_t)k * n_all + n_up] = v_all[k][i];
            n_up++;
        }
    r.a = a;
    r.nb = 0;
    for (b = 0; b < LTC_SIMD_BACKEND_COUNT; b++) { /* in order of width */
        static const ltc_simd_backend order[LTC_SIMD_BACKEND_COUNT] = {LTC_SIMD_SCALAR, LTC_SIMD_SSE2, LTC_SIMD_NEON,
                                                                       LTC_SIMD_AVX2, LTC_SIMD_AVX512};
        if (ltc_simd_supported(order[b])) {
            r.be[r.nb] = order[b];
            names[r.nb++] = ltc_simd_name(order[b]);
        }
    }
    printf("--rounds %d: back ends interleaved (alternating order), thread CPU time per item, best of 3 x 20 ms per\n"
           "back end and round; median [min, max] over the rounds; ratios taken within each round, against the\n"
           "first row and against the row above. 'upper': the %u triangles with every vertex at z >= 0\n",
           rounds, (unsigned)n_up);
    for (w = 0; w < 6; w++) {
        a->moments = w & 1;
        a->lobes = w == 2 || w == 3;
        for (k = 0; k < 9; k++)
            a->v[k] = w >= 4 ? up + (size_t)k * n_all : v_all[k];
        a->n = w >= 4 ? n_up : n_all;
        bench_rounds(wl[w], r.nb, names, rounds_set, rounds_run, &r, (double)a->n, rounds);
    }
    for (k = 0; k < 9; k++)
        a->v[k] = v_all[k];
    a->n = n_all;
    free(up);
    return 0;
}

/* ---- --tangent: the forward-mode derivative against the forward integrals, and the shading derivative ---- */

typedef struct tangent_arg {
    const int_arg *a;
    ltc_lobe dlobe;
    ltc_moments *out, *dout;
} tangent_arg;

static void tangent_once(void *p)
{
    tangent_arg *t = (tangent_arg *)p;
    size_t i;
    int k;
    for (i = 0; i < t->a->n; i++) {
        float v[3][3];
        for (k = 0; k < 9; k++)
            v[k / 3][k % 3] = t->a->v[k][i];
        ltc_integrate_moments_tangent(&t->a->lobe, &t->dlobe, (const float(*)[3])v, 0u, &t->out[i], &t->dout[i]);
    }
}

enum { SHADE_POINTS = 64 };
typedef struct shade_arg {
    const ltc_mapper *mapper;
    const ltc_light_mesh *mesh;
    ltc_arena *scratch;
    float n[SHADE_POINTS][3], v[SHADE_POINTS][3];
    ltc_surface m[SHADE_POINTS];
    int mode; /* 0 ltc_shade_point on the best back end, 1 on scalar, 2 ltc_shade_point_droughness */
    float sink;
} shade_arg;

static void shade_once(void *p)
{
    shade_arg *s = (shade_arg *)p;
    int i;
    for (i = 0; i < SHADE_POINTS; i++) {
        ltc_brdf_terms t, dt;
        float rgb[3];
        if (s->mode == 2) {
            (void)ltc_shade_point_droughness(s->mapper, s->mesh, s->n[i], s->v[i], &s->m[i], NULL, &t, &dt, NULL);
            s->sink += dt.specular[0];
        } else {
            (void)ltc_shade_point(s->mapper, s->mesh, s->mode ? LTC_SIMD_SCALAR : ltc_simd_best(), s->n[i], s->v[i],
                                  &s->m[i], s->scratch, rgb, &t, NULL);
            s->sink += rgb[0];
        }
    }
}

static void sky_radiance(void *user, const float d[3], float rgb[3])
{
    float up = d[2] > 0.0f ? d[2] : 0.0f;
    (void)user;
    rgb[0] = 0.2f + 0.6f * up, rgb[1] = 0.25f + 0.7f * up, rgb[2] = 0.3f + 0.9f * up + 0.2f * d[0];
}

static int tangent_study(int_arg *a)
{
    tangent_arg t;
    shade_arg *s = (shade_arg *)calloc(1, sizeof(shade_arg));
    ltc_moments *mom = (ltc_moments *)malloc(sizeof(ltc_moments) * 2 * a->n);
    ltc_mapper mp;
    ltc_light_mesh mesh;
    ltc_arena arena, scratch;
    unsigned long long seed = 5;
    size_t need_mesh = ltc_light_mesh_bytes(ltc_icosphere_triangles(3)), need_scratch;
    unsigned char *mem = (unsigned char *)malloc(need_mesh + ltc_shade_scratch_bytes(ltc_icosphere_triangles(3)) + 128);
    double fwd_s, fwd_b, tan_s, sh[3];
    ltc_lobe l;
    int i, k;
    if (!s || !mom || !mem) {
        free(s), free(mom), free(mem);
        return 1;
    }
    t.a = a;
    t.out = mom, t.dout = mom + a->n;
    /* the benchmark's lobe (0.6, 0.9, 0.09, 0.1, 0.01) moving along a roughness-like direction */
    (void)ltc_lobe_from_params_tangent(&l, &t.dlobe, 0.6f, 0.9f, 0.09f, 0.1f, 0.01f, 0.3f, -0.1f, 0.6f, 0.6f, 0.05f, NULL);
    a->moments = 1, a->lobes = 0;
    a->backend = LTC_SIMD_SCALAR;
    fwd_s = cpu_time(run_once, a);
    a->backend = ltc_simd_best();
    fwd_b = cpu_time(run_once, a);
    tan_s = cpu_time(tangent_once, &t);
    printf("--tangent: thread CPU time per item, best of 5 x 50 ms\n"
           "LTC moments (e, phi) of the %u triangles of a geodesic sphere (half below the horizon) against one lobe:\n",
           (unsigned)a->n);
    printf("  %-44s %9.2f ns/triangle\n", "forward, scalar (ltc_integrate_batch)", 1e9 * fwd_s / (double)a->n);
    printf("  %-44s %9.2f ns/triangle  (%s)\n", "forward, best SIMD", 1e9 * fwd_b / (double)a->n,
           ltc_simd_name(ltc_simd_best()));
    printf("  %-44s %9.2f ns/triangle  %.2fx forward scalar, %.2fx forward %s\n",
           "tangent, scalar (ltc_integrate_moments_tangent)", 1e9 * tan_s / (double)a->n, tan_s / fwd_s,
           tan_s / fwd_b, ltc_simd_name(ltc_simd_best()));
    /* shading: points under an icosphere light, the MLP mapper */
    if (ltc_mapper_init_mlp(&mp, NULL, NULL) != LTC_OK) {
        free(s), free(mom), free(mem);
        return 1;
    }
    ltc_arena_init(&arena, mem, need_mesh + 64);
    if (ltc_light_icosphere(&mesh, 3, LTC_GRADATION_AFFINE, sky_radiance, NULL, &arena, NULL) != LTC_OK) {
        free(s), free(mom), free(mem);
        return 1;
    }
    need_scratch = ltc_shade_scratch_bytes(mesh.triangle_count);
    ltc_arena_init(&scratch, mem + need_mesh + 64, need_scratch + 64);
    s->mapper = &mp, s->mesh = &mesh, s->scratch = &scratch;
    for (i = 0; i < SHADE_POINTS; i++) { /* normals near +z, views above them, materials across the range */
        double th = 1.4 * urand(&seed), ph = 2 * PI_D * urand(&seed);
        s->n[i][0] = (float)(0.2 * urand(&seed) - 0.1), s->n[i][1] = (float)(0.2 * urand(&seed) - 0.1);
        s->n[i][2] = 1.0f;
        s->v[i][0] = (float)(sin(th) * cos(ph)), s->v[i][1] = (float)(sin(th) * sin(ph)), s->v[i][2] = (float)cos(th);
        for (k = 0; k < 3; k++)
            s->m[i].base_color[k] = (float)urand(&seed);
        s->m[i].roughness = (float)(0.05 + 0.9 * urand(&seed));
        s->m[i].metallic = (float)urand(&seed);
    }
    for (k = 0; k < 3; k++) {
        s->mode = k;
        sh[k] = cpu_time(shade_once, s) / ((double)SHADE_POINTS * (double)mesh.triangle_count);
    }
    printf("shading %d points (views 0..80 deg, roughness 0.05..0.95) under a %u-triangle icosphere light, per "
           "(point, triangle):\n", SHADE_POINTS, (unsigned)mesh.triangle_count);
    printf("  %-44s %9.2f ns  (%s)\n", "ltc_shade_point, best SIMD", 1e9 * sh[0], ltc_simd_name(ltc_simd_best()));
    printf("  %-44s %9.2f ns\n", "ltc_shade_point, scalar", 1e9 * sh[1]);
    printf("  %-44s %9.2f ns  %.2fx ltc_shade_point best, %.2fx scalar\n", "ltc_shade_point_droughness (terms + d/dr)",
           1e9 * sh[2], sh[2] / sh[0], sh[2] / sh[1]);
    free(s), free(mom), free(mem);
    return 0;
}

int bench_integrate(int argc, char **argv)
{
    enum { CAP = 20 * 256 };
    float *buf;
    float *v[9];
    int_arg a;
    size_t n, i;
    int k, b, mode, approx = 0, models = 0, tangent = 0, rc;
    unsigned long ntri = 200, rounds = 11, grazing_rounds = 2048;
    const char *exr_path = NULL, *grazing_path = NULL;
    tool_opt opts[] = {
        TOOL_OPTION("--rounds", "R", TOOL_OPT_UINT, &rounds, 1.0, 1000.0, 0u, TOOL_OPT_OPTIONAL_VALUE, 1,
                    "interleave the back ends over R rounds: medians and ranges of the within-round ratios"),
        TOOL_OPTION("--approx", "N", TOOL_OPT_UINT, 1 ? &ntri : (unsigned long *)0, 1.0, 1000000.0, 0u,
                    TOOL_OPT_OPTIONAL_VALUE, 1,
                    "instead: the gradation-specular approximation's error against quadrature, N triangles "
                    "per cell"),
        TOOL_FLAG_IN(1, "--tangent", &tangent,
                     "instead: ns per triangle of the tangent moments (ltc_integrate_moments_tangent) against the "
                     "forward ones, and of ltc_shade_point_droughness against ltc_shade_point"),
        TOOL_OPTION("--models", "FILE.exr", TOOL_OPT_STRING, 1 ? &exr_path : (const char **)0, 0.0, 0.0, 0u,
                    TOOL_OPT_OPTIONAL_VALUE, 1,
                    "instead: linear vs affine gradation on a smooth sky with a sun, or on this environment map"),
        TOOL_OPTION("--grazing", "FILE.exr", TOOL_OPT_STRING, 1 ? &grazing_path : (const char **)0, 0.0, 0.0, 0u,
                    TOOL_OPT_OPTIONAL_VALUE, 1,
                    "instead: LTC shading against the Monte Carlo reference per incidence angle and roughness, the "
                    "causes separated (the studio light fitted to FILE.exr, by default the sphere_tiles training map)"),
        TOOL_OPTION("--grazing-rounds", "N", TOOL_OPT_UINT, &grazing_rounds, 16.0, 16777216.0, 0u, 0u, 0,
                    "--grazing: the reference's rounds per point"),
    };
    tool_cmd c = TOOL_CMD("ltcir-bench integrate",
                          "LTC integrals of spherical triangles per SIMD back end, one core: 5120 triangles against "
                          "one lobe and 5120 lobes against one triangle, constant and gradation lights.",
                          opts);
    rc = tool_args_parse(&c, argc, argv);
    if (rc != TOOL_ARGS_RUN)
        return rc;
    approx = tool_args_given(&c, "--approx") > 0;
    models = tool_args_given(&c, "--models") > 0;
    if (tool_args_given(&c, "--grazing") > 0) {
#ifdef LTC_CORE_DOUBLE
        return bench_grazing_study(grazing_path, (unsigned)grazing_rounds);
#else
        return tool_usage_error(&c, "--grazing needs LTC_CORE_DOUBLE");
#endif
    }
    if (models) {
#ifdef LTC_CORE_DOUBLE
        return models_study(exr_path);
#else
        return tool_usage_error(&c, "--models needs LTC_CORE_DOUBLE");
#endif
    }
    if (approx) {
#ifdef LTC_CORE_DOUBLE
        return approx_study((int)ntri);
#else
        return tool_usage_error(&c, "--approx needs LTC_CORE_DOUBLE");
#endif
    }
    buf = (float *)malloc(sizeof(float) * CAP * (9 + 4 + 19));
    if (!buf)
        return 1;
    memset(&a, 0, sizeof a);
    for (k = 0; k < 9; k++)
        v[k] = buf + (size_t)k * CAP;
    n = geosphere(4, v, CAP); /* 5120 triangles around the whole sphere: half below the horizon, some across */
    for (k = 0; k < 9; k++)
        a.v[k] = v[k];
    a.e = buf + 9 * (size_t)CAP;
    a.px = a.e + CAP, a.py = a.px + CAP, a.pz = a.py + CAP;
    (void)ltc_lobe_from_params(&a.lobe, 0.6f, 0.9f, 0.09f, 0.1f, 0.01f, NULL); /* roughness ~0.3, 35 degrees */
    {
        /* lobes for the many-lobes kernel: a sweep of roughness and incidence */
        float *lb = a.pz + CAP;
        for (k = 0; k < 9; k++) {
            a.minv[k] = lb + (size_t)k * CAP;
            a.m[k] = lb + (size_t)(9 + k) * CAP;
        }
        a.amp = lb + 18 * (size_t)CAP;
        for (i = 0; i < n; i++) {
            ltc_lobe l;
            float r = 0.05f + 0.95f * (float)(i % 97) / 96.0f, th = 1.5f * (float)(i % 89) / 88.0f;
            (void)ltc_lobe_from_params(&l, th, 1.0f, r * r, r * r, 0.0f, NULL);
            for (k = 0; k < 9; k++)
                ((float *)a.minv[k])[i] = l.minv[k], ((float *)a.m[k])[i] = l.m[k];
            ((float *)a.amp)[i] = 1.0f;
        }
        for (k = 0; k < 9; k++) /* a light triangle near the zenith, 0.05 sr */
            a.tri1[k] = (float[9]){0.1f, 0.0f, 1.0f, -0.1f, 0.12f, 1.0f, -0.1f, -0.12f, 1.0f}[k];
    }
    a.n = n;
    if (tangent) {
        rc = tangent_study(&a);
        free(buf);
        return rc;
    }
    if (tool_args_given(&c, "--rounds")) {
        rc = rounds_study(&a, (int)rounds);
        free(buf);
        return rc;
    }
    printf("LTC integrals of spherical triangles, one core, %u items per call; cycles are %s\n", (unsigned)n,
           bench_cycles_unit());
    printf("  tris: %u triangles of a geodesic sphere (half below the horizon) against one lobe (the shading loop)\n"
           "  lobes: %u lobes (roughness 0.05..1, incidence 0..86 deg) against one triangle\n"
           "  const = int D (clip + 4 edges); grad = the moments e, phi of a gradation light (+ solid angle, mean)\n",
           (unsigned)n, (unsigned)n);
    for (mode = 0; mode < 4; mode++) {
        double scalar_s = 0.0, scalar_cs = 0.0;
        a.moments = mode & 1;
        a.lobes = mode >> 1;
        for (b = 0; b < LTC_SIMD_BACKEND_COUNT; b++) {
            double cyc, s, cs;
            char label[64];
            if (!ltc_simd_supported((ltc_simd_backend)b))
                continue;
            a.backend = (ltc_simd_backend)b;
            s = bench_time(run_once, &a, 0.4, &cyc);
            cs = cpu_time(run_once, &a);
            if (b == LTC_SIMD_SCALAR)
                scalar_s = s, scalar_cs = cs;
            snprintf(label, sizeof label, "%s %s %s", a.lobes ? "lobes" : "tris", a.moments ? "grad" : "const",
                     ltc_simd_name((ltc_simd_backend)b));
            bench_row(label, (double)n, s, cyc, scalar_s);
            printf("%-28s %12.4g items/s %9.3f ns/item (thread CPU time) %7.2fx scalar\n", "", (double)n / cs,
                   1e9 * cs / (double)n, scalar_cs / cs);
        }
    }
    free(buf);
    return 0;
}
