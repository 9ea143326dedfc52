/* tools/bench/bench_grazing.c -- ltcir-bench integrate --grazing [FILE.exr]: where LTC shading loses against a
 * double-precision reference of the same BRDF under the same light, per incidence angle and roughness, with the
 * candidate causes separated (docs/integrate.md, "Grazing incidence").
 *
 * A point (specular only: metal with gold F0, and a dielectric with F0 0.04) with normal n and view v at angle
 * theta from n, under four lights:
 *   sky     constant radiance 1 over the whole sphere (a 320-triangle icosphere), n = +z
 *   ground  1 above the plane z = 0, 0 below (sampled at the vertices of a 1280-triangle icosphere), n = +z
 *   tri     one triangle of angular radius 0.15 rad, radiance 1, centred on the mirror direction, n = +z
 *   studio  the gradation light fitted to FILE.exr (default: tests/data's sphere_tiles training map, adaptive,
 *           1280 triangles), NCFG normals spread over the sphere, v at theta from n in a pseudo-random azimuth
 * Truth: the project's Monte Carlo reference of the glTF BRDF (core/ref/render_ref.h; GGX with Schlick's Fresnel,
 * zero below the surface) under the light mesh. Columns, relative error of the specular rgb sum in %, mean |e|
 * over the configurations (mc_se: the reference's own relative standard error):
 *   lib      ltc_shade_point as it is (the mapper's lobe and Fresnel terms, the kernels)
 *   fres     the mapper's Fresnel terms replaced by their integrals F0 A + (1 - F0) B (ltc_ggx_albedo_d, 512^2)
 *   grad     and the kernels' gradation moments replaced by quadrature of int D L (ltc__ref_ltc): no gradation
 *            approximation
 *   sub4     instead of grad: the kernels on the light with every triangle cut into 4 (the same gradation)
 *   hor      grad with the lobe restricted to the surface's hemisphere and renormalised there
 *            (ltc__ref_ltc_horizon divided by the lobe's mass above the surface, (1 + p.z)/2, p = normalize(M^T n))
 *   fitL2    grad with the per-state best LTC of the lobe metric (Nelder-Mead, ltc__fit_state) for the mapper's
 *   fitL1    grad with the per-state best LTC of the L1 objective int |albedo D - f| / int f (ltc__metric_l1)
 *   splitL2  Schlick's F split: F0 A D_f + (1 - F0) B D_b with D_b the best LTC of the Fresnel moment's lobe
 *            f (1 - v.h)^5 (ltc__metric_set_target), both lobes fitted to the lobe metric
 *   splitL1  the same, both lobes fitted to the L1 objective
 * The first table gives, per state, the lobe metric (docs/conventions.md) and the L1 objective of the mapper's
 * lobe and of the fits (16384 samples), and the mapper's Fresnel terms minus their integrals. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench_grazing.h"
#include "ltcir/ggx.h"
#include "ltcir/integrate.h"
#include "ltcir/light_fit.h"
#include "ltcir/mapper.h"
#include "ltcir/shade.h"
#include "ref/integrate_ref.h"
#include "ref/mapper_ref.h"
#include "ref/render_ref.h"
#include "tool.h"
#ifdef LTC_BENCH_HAVE_EXR
#include "ltcir/plugin_exr.h"
#endif

#define GZ_PI 3.14159265358979323846
#define NCFG 12
#define NVAR 9
#define NMAT 2
#define NTH 10
#define NR 7

static const double gz_theta[NTH] = {0, 30, 50, 60, 70, 75, 80, 84, 87, 89};
static const double gz_rough[NR] = {0.05, 0.1, 0.2, 0.35, 0.5, 0.7, 1.0};
static const float gz_f0[3] = {0.85f, 0.75f, 0.45f}, gz_green[3] = {0.1f, 0.55f, 0.2f};
static const char *const gz_var[NVAR] = {"lib", "fres", "grad", "sub4", "hor", "fitL2", "fitL1", "splitL2", "splitL1"};
static const char *const gz_mat[NMAT] = {"metal (gold F0)", "dielectric (F0 0.04)"};

typedef struct gz_light {
    const char *name;
    ltc_light_mesh mesh, sub; /* sub: every triangle cut into 4, the same gradation */
    ltc_light_locator loc;
    ltc__ref_mesh_source ms;
    int fixed_normal; /* 1: n = +z, v in the x-z plane; 0: NCFG configurations */
} gz_light;

static double gz_d3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

static void gz_unit(double a[3])
{
    double l = sqrt(gz_d3(a, a));
    a[0] /= l, a[1] /= l, a[2] /= l;
}

static void ground_radiance(void *user, const float d[3], float rgb[3])
{
    (void)user;
    rgb[0] = rgb[1] = rgb[2] = d[2] > 0.0f ? 1.0f : 0.0f;
}

static void one_radiance(void *user, const float d[3], float rgb[3])
{
    (void)user, (void)d;
    rgb[0] = rgb[1] = rgb[2] = 1.0f;
}

/* the same light with each triangle cut at its (normalised) edge midpoints, coefficients copied */
static int subdivide(const ltc_light_mesh *in, ltc_light_mesh *out, ltc_arena *a)
{
    size_t i, n = in->triangle_count;
    int k, c, ch;
    if (ltc_light_mesh_alloc(out, 4 * n, in->model, a, NULL) != LTC_OK)
        return 1;
    for (i = 0; i < n; i++) {
        float v[6][3];
        static const int tri[4][3] = {{0, 3, 5}, {3, 1, 4}, {5, 4, 2}, {3, 4, 5}};
        for (k = 0; k < 3; k++)
            for (c = 0; c < 3; c++)
                v[k][c] = in->vertex[3 * k + c][i];
        for (k = 0; k < 3; k++) {
            double m[3];
            for (c = 0; c < 3; c++)
                m[c] = (double)v[k][c] + (double)v[(k + 1) % 3][c];
            gz_unit(m);
            for (c = 0; c < 3; c++)
                v[3 + k][c] = (float)m[c];
        }
        for (k = 0; k < 4; k++) {
            size_t o = 4 * i + (size_t)k;
            int j;
            for (j = 0; j < 3; j++)
                for (c = 0; c < 3; c++)
                    out->vertex[3 * j + c][o] = v[tri[k][j]][c];
            for (ch = 0; ch < 3; ch++) {
                out->constant[ch][o] = in->constant[ch][i];
                for (c = 0; c < 3; c++)
                    out->slope[ch][c][o] = in->slope[ch][c][i];
            }
        }
    }
    return 0;
}

static int light_finish(gz_light *l, ltc_arena *a)
{
    ltc_error err;
    ltc_error_clear(&err);
    if (subdivide(&l->mesh, &l->sub, a) || ltc_light_locator_build(&l->loc, &l->mesh, a, &err) != LTC_OK ||
        ltc__ref_mesh_source_init(&l->ms, &l->loc, 0.1, a, &err) != LTC_OK) {
        fprintf(stderr, "ltcir-bench integrate --grazing: light %s: %s\n", l->name, err.message);
        return 1;
    }
    return 0;
}

/* one triangle of radius rho around the mirror direction of v = (sin t, 0, cos t), constant 1 */
static int tri_light(gz_light *l, double theta, double rho, ltc_arena *a)
{
    double c[3] = {-sin(theta), 0.0, cos(theta)}, t1[3] = {0.0, 1.0, 0.0}, t2[3];
    int k, j, ch;
    t2[0] = c[1] * t1[2] - c[2] * t1[1], t2[1] = c[2] * t1[0] - c[0] * t1[2], t2[2] = c[0] * t1[1] - c[1] * t1[0];
    if (ltc_light_mesh_alloc(&l->mesh, 1, LTC_GRADATION_AFFINE, a, NULL) != LTC_OK)
        return 1;
    for (k = 0; k < 3; k++) {
        double ang = 2.0 * GZ_PI * k / 3.0 + 0.3, p[3];
        for (j = 0; j < 3; j++)
            p[j] = c[j] + tan(rho) * (cos(ang) * t1[j] + sin(ang) * t2[j]);
        gz_unit(p);
        for (j = 0; j < 3; j++)
            l->mesh.vertex[3 * k + j][0] = (float)p[j];
    }
    {
        double v[3][3];
        for (k = 0; k < 9; k++)
            v[k / 3][k % 3] = (double)l->mesh.vertex[k][0];
        if (ltc__ref_orientation((const double(*)[3])v) < 0) /* counter-clockwise from outside */
            for (j = 0; j < 3; j++) {
                float t = l->mesh.vertex[3 + j][0];
                l->mesh.vertex[3 + j][0] = l->mesh.vertex[6 + j][0];
                l->mesh.vertex[6 + j][0] = t;
            }
    }
    for (ch = 0; ch < 3; ch++) {
        l->mesh.constant[ch][0] = 1.0f;
        for (j = 0; j < 3; j++)
            l->mesh.slope[ch][j][0] = 0.0f;
    }
    return light_finish(l, a);
}

/* configuration k of a light: normal and view (world) */
static void config(const gz_light *l, int k, double theta, double n[3], double v[3])
{
    double t1[3], t2[3], phi;
    if (l->fixed_normal) {
        n[0] = 0.0, n[1] = 0.0, n[2] = 1.0;
        v[0] = sin(theta), v[1] = 0.0, v[2] = cos(theta);
        return;
    }
    { /* a Fibonacci set of normals */
        double z = 1.0 - (2.0 * k + 1.0) / NCFG, r = sqrt(1.0 - z * z), a = 2.39996322972865332 * k;
        n[0] = r * cos(a), n[1] = r * sin(a), n[2] = z;
    }
    if (fabs(n[0]) < 0.9)
        t1[0] = 0.0, t1[1] = -n[2], t1[2] = n[1];
    else
        t1[0] = n[2], t1[1] = 0.0, t1[2] = -n[0];
    gz_unit(t1);
    t2[0] = n[1] * t1[2] - n[2] * t1[1], t2[1] = n[2] * t1[0] - n[0] * t1[2], t2[2] = n[0] * t1[1] - n[1] * t1[0];
    phi = 2.0 * GZ_PI * fmod(0.618033988749895 * (k + 1) * 7.0, 1.0);
    for (k = 0; k < 3; k++)
        v[k] = cos(theta) * n[k] + sin(theta) * (cos(phi) * t1[k] + sin(phi) * t2[k]);
    gz_unit(v);
}

/* sum over the mesh of the exact int D L (per channel), or restricted to h.w >= 0 when h is not NULL */
static void quad_spec(const ltc_light_mesh *m, const ltc__ref_lobe *rl, const double *h, double out[3])
{
    size_t i;
    int k, ch;
    out[0] = out[1] = out[2] = 0.0;
    for (i = 0; i < m->triangle_count; i++) {
        double v[3][3], t[3];
        for (k = 0; k < 9; k++)
            v[k / 3][k % 3] = (double)m->vertex[k][i];
        /* triangles entirely below the lobe's own horizon contribute nothing */
        for (k = 0; k < 3; k++)
            if (rl->minv[6] * v[k][0] + rl->minv[7] * v[k][1] + rl->minv[8] * v[k][2] >= 0.0)
                break;
        if (k == 3)
            continue;
        for (ch = 0; ch < 3; ch++) {
            double g[3];
            for (k = 0; k < 3; k++)
                g[k] = (double)m->slope[ch][k][i];
            t[ch] = h ? ltc__ref_ltc_horizon(rl, (const double(*)[3])v, h, (double)m->constant[ch][i], g, NULL)
                      : ltc__ref_ltc(rl, (const double(*)[3])v, (double)m->constant[ch][i], g, NULL);
            out[ch] += t[ch];
        }
    }
}

/* the lobe's mass above the surface: the cosine integral over z >= 0 and p.w0 >= 0 in its space, (1 + p.z)/2 */
static double mass_above(const ltc__ref_lobe *rl, const double n[3])
{
    double p[3];
    int k;
    for (k = 0; k < 3; k++)
        p[k] = rl->m[k] * n[0] + rl->m[3 + k] * n[1] + rl->m[6 + k] * n[2];
    gz_unit(p);
    return 0.5 * (1.0 + p[2]);
}

/* the world-space lobe of the parameters at (n, v) */
static int world_lobe(double theta_t, double m11, double m22, double m31, const double n[3], const double v[3],
                      ltc_lobe *fl, ltc__ref_lobe *rl)
{
    float nf[3] = {(float)n[0], (float)n[1], (float)n[2]}, vf[3] = {(float)v[0], (float)v[1], (float)v[2]}, fr[9];
    if (ltc_lobe_from_params(fl, (float)theta_t, 1.0f, (float)m11, (float)m22, (float)m31, NULL) != LTC_OK ||
        ltc_shading_frame(nf, vf, fr, NULL) != LTC_OK)
        return 1;
    ltc_lobe_to_world(fl, fr, fl);
    ltc__ref_lobe_of(rl, fl);
    return 0;
}

/* the specular terms of the library's kernels (ltc_shade_point's spec integral) for one lobe and light */
static void kernel_spec(const ltc_light_mesh *m, const ltc_lobe *fl, float *scratch, double out[3])
{
    ltc_tri_soa tris;
    float *e = scratch, *px = e + m->triangle_count, *py = px + m->triangle_count, *pz = py + m->triangle_count;
    size_t i;
    int k, ch;
    for (k = 0; k < 9; k++)
        tris.v[k] = m->vertex[k];
    (void)ltc_integrate_batch(LTC_SIMD_SCALAR, fl, &tris, m->triangle_count, 0u, e, px, py, pz, NULL);
    for (ch = 0; ch < 3; ch++) {
        double s = 0.0;
        for (i = 0; i < m->triangle_count; i++)
            s += (double)m->constant[ch][i] * e[i] + (double)m->slope[ch][0][i] * px[i] +
                 (double)m->slope[ch][1][i] * py[i] + (double)m->slope[ch][2][i] * pz[i];
        out[ch] = s;
    }
}

static const ltc__ref_source *src_of(const gz_light *l, ltc__ref_source *s)
{
    *s = ltc__ref_mesh_source_view(&l->ms);
    return s;
}

static double sum3(const double a[3], const double w[3]) { return a[0] * w[0] + a[1] * w[1] + a[2] * w[2]; }

typedef struct gz_fit {
    ltc_lobe_params mp;            /* the mapper's */
    ltc__lobe_d best, best1;       /* per-state fits of f: the L2 lobe metric, the L1 objective */
    ltc__lobe_d bestb, best1b;     /* the same for the Fresnel moment's lobe f (1 - v.h)^5 */
    double e_map, e_best, e_map1, e_best1, e_best1_l2; /* lobe metric (L2) and L1 objective, 16384 samples */
    double fa, fb;                 /* exact Fresnel terms */
} gz_fit;

static int fit_state(const ltc_mapper *mp, double theta, double r, ltc_arena *a, gz_fit *out)
{
    ltc__metric m, mr;
    ltc__lobe_d p, q;
    ltc_arena_mark mk = ltc_arena_save(a);
    double e1, e2;
    if (ltc_mapper_eval(mp, (float)theta, (float)r, &out->mp, NULL, NULL) != LTC_OK ||
        ltc__metric_init(&m, a, theta, r, 1024, 77) != LTC_OK || ltc__metric_init(&mr, a, theta, r, 8192, 5) != LTC_OK)
        return 1;
    p.theta_t = out->mp.theta_t, p.m11 = out->mp.m11, p.m22 = out->mp.m22, p.m31 = out->mp.m31;
    p.amp = out->mp.amplitude;
    q = p;
    out->e_map = ltc__metric_eval(&mr, &p, 0, NULL);
    out->e_map1 = ltc__metric_l1(&mr, &p);
    ltc__fit_state(&m, &p, 600);
    out->best = p;
    out->e_best = ltc__metric_eval(&mr, &p, 1, NULL);
    m.objective = LTC__OBJ_L1;
    e1 = ltc__fit_state(&m, &q, 600); /* from the mapper's lobe */
    e2 = ltc__fit_state(&m, &p, 600); /* from the L2 fit */
    out->best1 = e1 <= e2 ? q : p;
    out->e_best1 = ltc__metric_l1(&mr, &out->best1);
    out->e_best1_l2 = ltc__metric_eval(&mr, &out->best1, 1, NULL);
    /* the Fresnel moment's lobe, from the fits of f */
    ltc__metric_set_target(&m, LTC__TARGET_FB);
    m.objective = LTC__OBJ_L2;
    q = out->best;
    ltc__fit_state(&m, &q, 600);
    out->bestb = q;
    m.objective = LTC__OBJ_L1;
    q = out->best1;
    ltc__fit_state(&m, &q, 600);
    out->best1b = q;
    ltc_ggx_albedo_d(ltc_ggx_alpha_d(r), cos(theta), 512, &out->fa, &out->fb);
    ltc_arena_rewind(a, mk);
    return 0;
}

int bench_grazing_study(const char *exr_path, unsigned rounds)
{
    static const char *const lnames[4] = {"sky", "ground", "tri", "studio"};
    const char *path = exr_path;
    tool_arena ta;
    ltc_mapper mp;
    gz_light L[4];
    gz_fit *fits;
    float *scratch;
    ltc__ref_mc_options o;
    ltc_error err;
    int li, ti, ri, k, ch, nl = 4;
    static double acc[NMAT][4][NTH][NR][NVAR + 1];
    ltc_error_clear(&err);
    if (tool_arena_init(&ta, (size_t)512 << 20))
        return 1;
    fits = (gz_fit *)calloc(NTH * NR, sizeof *fits);
    scratch = (float *)malloc(sizeof(float) * 4 * 4 * 8192);
    if (!fits || !scratch || ltc_mapper_init_mlp(&mp, NULL, &err) != LTC_OK) {
        fprintf(stderr, "ltcir-bench integrate --grazing: %s\n", err.message[0] ? err.message : "out of memory");
        free(fits), free(scratch), tool_arena_free(&ta);
        return 1;
    }
    memset(L, 0, sizeof L);
    memset(acc, 0, sizeof acc);
    for (li = 0; li < 4; li++)
        L[li].name = lnames[li], L[li].fixed_normal = li < 3;
    if (ltc_light_icosphere(&L[0].mesh, 2, LTC_GRADATION_AFFINE, one_radiance, NULL, &ta.arena, &err) != LTC_OK ||
        light_finish(&L[0], &ta.arena) ||
        ltc_light_icosphere(&L[1].mesh, 3, LTC_GRADATION_AFFINE, ground_radiance, NULL, &ta.arena, &err) != LTC_OK ||
        light_finish(&L[1], &ta.arena)) {
        fprintf(stderr, "ltcir-bench integrate --grazing: %s\n", err.message);
        free(fits), free(scratch), tool_arena_free(&ta);
        return 1;
    }
#ifdef LTC_BENCH_HAVE_EXR
    {
        ltc_image img;
        ltc_light light;
        ltc_load_options lo;
        FILE *f;
        long size;
        void *file = NULL;
        if (!path)
            path = LTC_BENCH_DATA_DIR "/blender/sphere_tiles/env_train.exr";
        f = fopen(path, "rb");
        if (!f || fseek(f, 0, SEEK_END) || (size = ftell(f)) <= 0 || fseek(f, 0, SEEK_SET) ||
            !(file = malloc((size_t)size)) || fread(file, 1, (size_t)size, f) != (size_t)size) {
            fprintf(stderr, "ltcir-bench integrate --grazing: %s: cannot read\n", path);
            if (f)
                fclose(f);
            free(file), free(fits), free(scratch), tool_arena_free(&ta);
            return 1;
        }
        fclose(f);
        memset(&lo, 0, sizeof lo);
        if (ltc_exr_load_memory(file, (size_t)size, &lo, &ta.arena, &img, &err) != LTC_OK ||
            ltc_light_from_map(&light, &img, 0, 1280, LTC_GRADATION_DEFAULT, NULL, &ta.arena, NULL, &err) != LTC_OK ||
            ltc_light_mesh_alloc(&L[3].mesh, light.triangle_count, light.model, &ta.arena, &err) != LTC_OK ||
            ltc_light_to_mesh(&light, &L[3].mesh, light.triangle_count, &err) != LTC_OK || light_finish(&L[3], &ta.arena)) {
            fprintf(stderr, "ltcir-bench integrate --grazing: %s: %s\n", path, err.message);
            free(file), free(fits), free(scratch), tool_arena_free(&ta);
            return 1;
        }
        free(file);
    }
#else
    (void)path;
    nl = 3;
#endif
    ltc__ref_mc_options_default(&o);
    o.rounds = rounds;
    printf("LTC shading of a specular point against the Monte Carlo reference of the same BRDF and light "
           "(%u rounds); relative error of the specular rgb sum, %%, mean |e| over configurations\n", rounds);
    printf("lobe metric L2 (docs/conventions.md) and the L1 objective int |albedo D - f| / int f (%%, 16384 "
           "samples): map = the mapper's lobe, L2fit / L1fit = per-state fits of each; Fresnel terms against 512^2 "
           "samples\n");
    printf("%5s %4s | %7s %7s %7s | %7s %7s | %8s %8s\n", "r", "th", "L2 map", "L2fit", "L1fit", "L1 map", "L1fit",
           "fa-A", "fb-B");
    for (ri = 0; ri < NR; ri++)
        for (ti = 0; ti < NTH; ti++) {
            gz_fit *g = &fits[ti * NR + ri];
            if (fit_state(&mp, gz_theta[ti] * GZ_PI / 180.0, gz_rough[ri], &ta.arena, g)) {
                fprintf(stderr, "ltcir-bench integrate --grazing: fit failed\n");
                free(fits), free(scratch), tool_arena_free(&ta);
                return 1;
            }
            printf("%5.2f %4.0f | %7.3f %7.3f %7.3f | %7.3f %7.3f | %8.5f %8.5f\n", gz_rough[ri], gz_theta[ti],
                   100 * g->e_map, 100 * g->e_best, 100 * g->e_best1_l2, 100 * g->e_map1, 100 * g->e_best1,
                   (double)g->mp.fresnel_a - g->fa, (double)g->mp.fresnel_b - g->fb);
        }
    fflush(stdout);
    for (li = 0; li < nl; li++) {
        printf("\nlight %s (%zu triangles); m = %s, d = %s\n%-2s %5s %4s", L[li].name,
               li == 2 ? (size_t)1 : L[li].mesh.triangle_count, gz_mat[0], gz_mat[1], "", "r", "th");
        for (k = 0; k < NVAR; k++)
            printf(" %7s", gz_var[k]);
        printf(" %7s\n", "mc_se");
        for (ri = 0; ri < NR; ri++)
            for (ti = 0; ti < NTH; ti++) {
                const gz_fit *g = &fits[ti * NR + ri];
                double th = gz_theta[ti] * GZ_PI / 180.0;
                int ncfg = L[li].fixed_normal ? 1 : NCFG, c;
                ltc_arena_mark mk = ltc_arena_save(&ta.arena);
                gz_light *lt = &L[li];
                gz_light tl;
                if (li == 2) {
                    memset(&tl, 0, sizeof tl);
                    tl.name = "tri", tl.fixed_normal = 1;
                    if (tri_light(&tl, th, 0.15, &ta.arena))
                        return 1;
                    lt = &tl;
                }
                for (c = 0; c < ncfg; c++) {
                    double n[3], v[3], pos[3] = {0, 0, 0}, fx[3], fA[3], fB[3], S[3], r0, res[NVAR];
                    double SK[3], SQ[3], SK4[3], SH[3], SL2[3], SL1[3], SB2[3], SB1[3], N;
                    float nf[3], vf[3], rgb[3];
                    ltc_surface mat;
                    ltc_brdf_terms t;
                    ltc__ref_mc_result ref;
                    ltc__ref_source src;
                    ltc_lobe fl;
                    ltc__ref_lobe rl;
                    int mi;
                    config(lt, c, th, n, v);
                    for (k = 0; k < 3; k++)
                        nf[k] = (float)n[k], vf[k] = (float)v[k];
                    /* the specular integrals of each lobe (per channel), shared by both materials */
                    mat.roughness = (float)gz_rough[ri];
                    mat.metallic = 1.0f;
                    mat.base_color[0] = mat.base_color[1] = mat.base_color[2] = 1.0f;
                    if (ltc_shade_point(&mp, &lt->mesh, LTC_SIMD_SCALAR, nf, vf, &mat, &ta.arena, rgb, &t, &err) != LTC_OK) {
                        fprintf(stderr, "ltcir-bench integrate --grazing: %s\n", err.message);
                        return 1;
                    }
                    for (ch = 0; ch < 3; ch++)
                        SK[ch] = (double)t.specular[ch];
                    (void)world_lobe(g->mp.theta_t, g->mp.m11, g->mp.m22, g->mp.m31, n, v, &fl, &rl);
                    quad_spec(&lt->mesh, &rl, NULL, SQ);
                    kernel_spec(&lt->sub, &fl, scratch, SK4);
                    quad_spec(&lt->mesh, &rl, n, SH);
                    N = mass_above(&rl, n);
                    for (ch = 0; ch < 3; ch++)
                        SH[ch] /= N;
                    (void)world_lobe(g->best.theta_t, g->best.m11, g->best.m22, g->best.m31, n, v, &fl, &rl);
                    quad_spec(&lt->mesh, &rl, NULL, SL2);
                    (void)world_lobe(g->best1.theta_t, g->best1.m11, g->best1.m22, g->best1.m31, n, v, &fl, &rl);
                    quad_spec(&lt->mesh, &rl, NULL, SL1);
                    (void)world_lobe(g->bestb.theta_t, g->bestb.m11, g->bestb.m22, g->bestb.m31, n, v, &fl, &rl);
                    quad_spec(&lt->mesh, &rl, NULL, SB2);
                    (void)world_lobe(g->best1b.theta_t, g->best1b.m11, g->best1b.m22, g->best1b.m31, n, v, &fl, &rl);
                    quad_spec(&lt->mesh, &rl, NULL, SB1);
                    for (mi = 0; mi < NMAT; mi++) {
                        double *a = acc[mi][li][ti][ri];
                        for (k = 0; k < 3; k++)
                            mat.base_color[k] = mi == 0 ? gz_f0[k] : gz_green[k];
                        mat.metallic = mi == 0 ? 1.0f : 0.0f;
                        if (ltc__ref_shade_mc(src_of(lt, &src), &o, (uint64_t)(c + 1000 * ti + 100000 * ri), pos, n, NULL, v,
                                              &mat, &ref, &err) != LTC_OK) {
                            fprintf(stderr, "ltcir-bench integrate --grazing: %s\n", err.message);
                            return 1;
                        }
                        r0 = ref.specular[0] + ref.specular[1] + ref.specular[2];
                        if (!(r0 > 1e-9))
                            continue;
                        for (ch = 0; ch < 3; ch++) {
                            double f0 = mi == 0 ? (double)gz_f0[ch] : 0.04;
                            fx[ch] = f0 * (double)t.fresnel_a + (1.0 - f0) * (double)t.fresnel_b;
                            fA[ch] = f0 * g->fa;
                            fB[ch] = (1.0 - f0) * g->fb;
                            S[ch] = fA[ch] + fB[ch];
                        }
                        res[0] = sum3(fx, SK);
                        res[1] = sum3(S, SK);
                        res[2] = sum3(S, SQ);
                        res[3] = sum3(S, SK4);
                        res[4] = sum3(S, SH);
                        res[5] = sum3(S, SL2);
                        res[6] = sum3(S, SL1);
                        res[7] = sum3(fA, SL2) + sum3(fB, SB2);
                        res[8] = sum3(fA, SL1) + sum3(fB, SB1);
                        for (k = 0; k < NVAR; k++)
                            a[k] += fabs(res[k] / r0 - 1.0) / ncfg;
                        a[NVAR] += sqrt(ref.specular_se[0] * ref.specular_se[0] + ref.specular_se[1] * ref.specular_se[1] +
                                        ref.specular_se[2] * ref.specular_se[2]) / r0 / ncfg;
                    }
                }
                ltc_arena_rewind(&ta.arena, mk);
                for (k = 0; k < NMAT; k++) {
                    const double *a = acc[k][li][ti][ri];
                    int j;
                    printf("%-2s %5.2f %4.0f", k == 0 ? "m" : "d", gz_rough[ri], gz_theta[ti]);
                    for (j = 0; j <= NVAR; j++)
                        printf(" %7.3f", 100 * a[j]);
                    printf("\n");
                }
                fflush(stdout);
            }
    }
    free(fits);
    free(scratch);
    tool_arena_free(&ta);
    return 0;
}
