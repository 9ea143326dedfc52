/* ltcir light-fit -- fit a gradation light to an equirectangular EXR (ltcir/light_fit.h) or to the procedural
 * sharp-ring map: a uniform icosphere level or an adaptive mesh under a triangle budget (with the mesh's edges
 * on the map's edges, or by bisection alone), and measure it:
 *   fit error       the light rendered back to the map's size (4 x 4 samples a pixel) against the map:
 *                   relative RMS (solid-angle weighted, RGB) and the largest pixel error;
 *   rendered error  a sphere of --normals normals (a Fibonacci lattice, each seen along its normal) shaded with
 *                   ltc_shade_point under the fitted light -- diffuse (Lambert, base 1) and GGX specular at
 *                   roughness 0.1 / 0.3 / 0.6 (metallic 1, base 1) -- against double-precision references of
 *                   the same shading under the true map (core/ref/env_ref.h: the exact pixel sum for diffuse,
 *                   MIS of the GGX lobe and the map for specular): relative RMS over the normals.
 * --report runs the table: levels 1-4, and budgets 320, 1280, 5120 refined both ways. --floor splits the
 * specular error: the
 * references under the fitted light (rendered to the map's size) against the true map's is the light's share,
 * the LTC shading against that reference is the LTC lobe's. A thin client: the maths are in the library. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../common/tool.h"
#include "tool_args.h"
#include "tool_outputs.h"
#include "commands.h"
#include "ltcir/light_fit.h"
#include "ltcir/ltcir.h"
#include "ltcir/plugin_all.h"
#include "ltcir/plugin_file.h"
#include "ltcir/shade.h"
#include "ref/env_ref.h"

#define N_ROUGH 3
static const float roughness[N_ROUGH] = {0.1f, 0.3f, 0.6f};

typedef struct lf_ctx {
    const ltc_image *env;
    ltc_gradation_model model;
    unsigned subsamples, samples, start_level;
    float growth, edge_threshold, edge_share, edge_gain;
    int edges;                /* the refinement: map edges first (1) or bisection alone (0) */
    size_t n;                 /* normals */
    float *normal, *view;     /* 3 n */
    double *ref_d, *ref_s;    /* the true map's references: 3 n, 3 n N_ROUGH */
    const ltc_port *port;
    ltc_mapper mapper;
    int floor;
    tool_outputs *outs;       /* --out: a lone output that may not replace --env */
} lf_ctx;

typedef struct lf_row {
    uint32_t triangles;
    double fit_s;
    ltc_light_fit_stats fit;
    ltc_light_refine_stats refine; /* budgets only */
    ltc_equirect_error map;
    double diffuse, spec[N_ROUGH];         /* relative RMS against the true map's references */
    double spec_light[N_ROUGH], spec_ltc[N_ROUGH]; /* --floor */
} lf_row;

/* sqrt(sum |a - b|^2 / sum |b|^2) over n RGB triples (a float, b double) */
static double rel_rms(const float *a, size_t stride_a, const double *b, size_t stride_b, size_t n)
{
    double e = 0.0, m = 0.0;
    size_t i;
    int c;
    for (i = 0; i < n; i++)
        for (c = 0; c < 3; c++) {
            double d = (double)a[i * stride_a + (size_t)c] - b[i * stride_b + (size_t)c];
            e += d * d, m += b[i * stride_b + (size_t)c] * b[i * stride_b + (size_t)c];
        }
    return m > 0.0 ? sqrt(e / m) : 0.0;
}

static double rel_rms_dd(const double *a, const double *b, size_t stride, size_t n)
{
    double e = 0.0, m = 0.0;
    size_t i;
    int c;
    for (i = 0; i < n; i++)
        for (c = 0; c < 3; c++) {
            double d = a[i * stride + (size_t)c] - b[i * stride + (size_t)c];
            e += d * d, m += b[i * stride + (size_t)c] * b[i * stride + (size_t)c];
        }
    return m > 0.0 ? sqrt(e / m) : 0.0;
}

/* references (diffuse, specular) of an image for the context's normals */
static int references(const lf_ctx *c, const ltc_image *map, uint64_t seed, double *d, double *s)
{
    tool_arena ta;
    ltc__ref_env env;
    ltc_error err;
    int rc = 1;
    if (tool_arena_init(&ta, ltc__ref_env_bytes(map->width, map->height) + LTC_ARENA_BASE_ALIGN))
        return 1;
    if (ltc__ref_env_init(&env, map, &ta.arena, &err) != LTC_OK)
        fprintf(stderr, "ltcir light-fit: reference: %s\n", err.message);
    else if (ltc__ref_env_shade(&env, c->n, c->normal, c->view, roughness, N_ROUGH, c->samples, seed, c->port, d, s) !=
             LTC_OK)
        fprintf(stderr, "ltcir light-fit: reference: the port failed\n");
    else
        rc = 0;
    tool_arena_free(&ta);
    return rc;
}

/* Fit one configuration (level, or budget > 0) and measure it. out_path: write the light rendered to the map's
 * size. */
static int run_config(lf_ctx *c, unsigned level, uint32_t budget, const char *out_path, ltc_registry *reg,
                      lf_row *row)
{
    const ltc_image *env = c->env;
    uint32_t vc, tc;
    size_t need, pts = c->n * N_ROUGH;
    tool_arena ta;
    ltc_light light;
    ltc_light_mesh mesh;
    ltc_asset img;
    ltc_error err;
    double t0;
    int rc = 1, k;
    float *arr[LTC_SHADE_POINT_ARRAYS], *dif = NULL;
    memset(row, 0, sizeof *row);
    if (budget) {
        ltc_light_refine_capacity(budget, &vc, &tc);
    } else {
        vc = (uint32_t)ltc_icosphere_vertices(level);
        tc = (uint32_t)ltc_icosphere_triangles(level);
    }
    /* one arena for everything, in sequence: an upper bound of the peak */
    need = ltc_light_bytes(vc, tc) + LTC_ARENA_BASE_ALIGN;
    need += budget ? ltc_light_refine_bytes(env->width, env->height, c->subsamples, budget)
                   : ltc_light_fit_bytes(env->width, env->height, c->subsamples, vc, tc);
    need += ltc_image_bytes(env->width, env->height, 4) + ltc_light_to_equirect_bytes(tc, env->width, env->height, 4);
    need += ltc_light_mesh_bytes(tc) + ltc_shade_batch_bytes(pts, tc, ltc_port_workers(c->port)) +
            ltc_shade_scratch_bytes(tc) + (LTC_SHADE_POINT_ARRAYS + 1) * (pts * sizeof(float) + 64u) + 65536u;
    if (tool_arena_init(&ta, need))
        return 1;
    ltc_error_clear(&err);
    if (ltc_light_alloc(&light, vc, tc, c->model, &ta.arena, &err) != LTC_OK)
        goto fail;
    t0 = tool_seconds();
    if (budget) {
        ltc_light_refine_options ro;
        ltc_light_refine_stats rs;
        ltc_light_refine_options_init(&ro);
        ro.fit.subsamples = c->subsamples;
        ro.start_level = c->start_level;
        ro.growth = c->growth;
        ro.edges = c->edges;
        ro.edge_threshold = c->edge_threshold;
        ro.edge_share = c->edge_share;
        ro.edge_gain = c->edge_gain;
        if (ltc_light_fit_adaptive(&light, env, budget, &ro, c->port, &ta.arena, NULL, &rs, &err) != LTC_OK)
            goto fail;
        row->fit = rs.fit;
        row->refine = rs;
    } else {
        ltc_light_fit_options o;
        ltc_light_fit_options_init(&o);
        o.subsamples = c->subsamples;
        if (ltc_light_set_icosphere(&light, level, &err) != LTC_OK ||
            ltc_light_fit(&light, env, &o, c->port, &ta.arena, NULL, &row->fit, &err) != LTC_OK)
            goto fail;
    }
    row->fit_s = tool_seconds() - t0;
    row->triangles = light.triangle_count;
    /* the fit error: the light rendered back */
    memset(&img, 0, sizeof img);
    img.kind = LTC_ASSET_IMAGE;
    if (ltc_image_alloc(&img.image, &ta.arena, env->width, env->height, 4, &err) != LTC_OK ||
        ltc_light_to_equirect(&light, 4, c->port, &ta.arena, &img.image, &err) != LTC_OK ||
        ltc_equirect_compare(&img.image, env, &row->map, &err) != LTC_OK)
        goto fail;
    if (out_path) {
        ltc_write_options wo;
        char path[4096];
        memset(&wo, 0, sizeof wo);
        wo.version = LTC_PLUGIN_ABI_VERSION;
        wo.pixel_type = LTC_PIXEL_FLOAT;
        if (tool_outputs_path(c->outs, out_path, "--out", path, sizeof path)) {
            tool_arena_free(&ta);
            return 1;
        }
        if (ltc_write_file(reg, "exr", &img, &wo, path, &err) != LTC_OK)
            goto fail;
        printf("wrote %s\n", out_path);
    }
    if (c->n == 0) {
        rc = 0;
        goto done;
    }
    /* the rendered error */
    if (ltc_light_mesh_alloc(&mesh, light.triangle_count, light.model, &ta.arena, &err) != LTC_OK ||
        ltc_light_to_mesh(&light, &mesh, light.triangle_count, &err) != LTC_OK)
        goto fail;
    for (k = 0; k < LTC_SHADE_POINT_ARRAYS; k++)
        if (ltc_arena_alloc_array(&ta.arena, pts, sizeof(float), 0, (void **)&arr[k]) != LTC_OK)
            goto nomem;
    if (ltc_arena_alloc_array(&ta.arena, c->n * 3u, sizeof(float), 0, (void **)&dif) != LTC_OK)
        goto nomem;
    {
        ltc_shade_points sp;
        size_t i, r;
        ltc_simd_backend be = ltc_simd_best();
        ltc_arena scratch;
        for (i = 0; i < c->n; i++)
            for (r = 0; r < N_ROUGH; r++) {
                size_t q = i * N_ROUGH + r;
                for (k = 0; k < 3; k++) {
                    arr[k][q] = c->normal[3 * i + (size_t)k];
                    arr[3 + k][q] = c->view[3 * i + (size_t)k];
                    arr[6 + k][q] = 1.0f;
                }
                arr[9][q] = roughness[r];
                arr[10][q] = 1.0f;
            }
        ltc_shade_points_bind(&sp, pts, arr);
        if (ltc_shade_batch(&c->mapper, &mesh, be, &sp, c->port, &ta.arena, &err) != LTC_OK)
            goto fail;
        /* the diffuse term (the same for any roughness): ltc_shade_point's terms */
        if (ltc_arena_split(&ta.arena, ltc_shade_scratch_bytes(mesh.triangle_count), &scratch) != LTC_OK)
            goto nomem;
        for (i = 0; i < c->n; i++) {
            ltc_surface m = {{1.0f, 1.0f, 1.0f}, 0.5f, 0.0f};
            ltc_brdf_terms t;
            float rgb[3];
            if (ltc_shade_point(&c->mapper, &mesh, be, &c->normal[3 * i], &c->view[3 * i], &m, &scratch, rgb, &t,
                                &err) != LTC_OK)
                goto fail;
            memcpy(&dif[3 * i], t.diffuse, sizeof t.diffuse);
        }
        row->diffuse = rel_rms(dif, 3, c->ref_d, 3, c->n);
        for (r = 0; r < N_ROUGH; r++) {
            double e = 0.0, mm = 0.0;
            for (i = 0; i < c->n; i++)
                for (k = 0; k < 3; k++) {
                    double ref = c->ref_s[(i * N_ROUGH + r) * 3u + (size_t)k];
                    double d = (double)sp.rgb[k][i * N_ROUGH + r] - ref;
                    e += d * d, mm += ref * ref;
                }
            row->spec[r] = mm > 0.0 ? sqrt(e / mm) : 0.0;
        }
        if (c->floor) { /* the references under the fitted light, rendered to the map's size */
            double *fd = (double *)malloc(c->n * 3u * sizeof(double)), *fs = (double *)malloc(pts * 3u * sizeof(double));
            if (!fd || !fs || references(c, &img.image, 0x5eedULL, fd, fs)) {
                free(fd), free(fs);
                goto done;
            }
            for (r = 0; r < N_ROUGH; r++) {
                double e = 0.0, mm = 0.0, el = 0.0, ml = 0.0;
                for (i = 0; i < c->n; i++)
                    for (k = 0; k < 3; k++) {
                        size_t q = (i * N_ROUGH + r) * 3u + (size_t)k;
                        double d = fs[q] - c->ref_s[q], dl = (double)sp.rgb[k][i * N_ROUGH + r] - fs[q];
                        e += d * d, mm += c->ref_s[q] * c->ref_s[q];
                        el += dl * dl, ml += fs[q] * fs[q];
                    }
                row->spec_light[r] = mm > 0.0 ? sqrt(e / mm) : 0.0;
                row->spec_ltc[r] = ml > 0.0 ? sqrt(el / ml) : 0.0;
            }
            free(fd), free(fs);
        }
    }
    rc = 0;
    goto done;
nomem:
    fprintf(stderr, "ltcir light-fit: arena sizing is wrong (internal error)\n");
    goto done;
fail:
    fprintf(stderr, "ltcir light-fit: %s\n", tool_esc(err.message));
done:
    tool_arena_free(&ta);
    return rc;
}

static void pct(char *b, size_t n, double x) { snprintf(b, n, "%.3g %%", 100.0 * x); }

static void print_header(const lf_ctx *c)
{
    printf("| light | model | triangles | edge runs | fit s | sweeps | map rel RMS | max pixel (rel) |");
    if (c->n)
        printf(" diffuse | spec 0.1 | spec 0.3 | spec 0.6 |");
    if (c->floor)
        printf(" light 0.1 / 0.3 / 0.6 | LTC 0.1 / 0.3 / 0.6 |");
    printf("\n|---|---|---|---|---|---|---|---|");
    if (c->n)
        printf("---|---|---|---|");
    if (c->floor)
        printf("---|---|");
    printf("\n");
}

static void print_row(const lf_ctx *c, const char *name, const lf_row *r)
{
    char a[32], b[32], d[32], s0[32], s1[32], s2[32];
    pct(a, sizeof a, r->map.rms_relative);
    pct(b, sizeof b, r->map.max_relative);
    printf("| %s | %s | %u | %u | %.3f | %u%s | %s | %s |", name, c->model == LTC_GRADATION_AFFINE ? "affine" : "linear",
           (unsigned)r->triangles, (unsigned)r->refine.edge_runs, r->fit_s, r->fit.sweeps,
           r->fit.converged ? "" : " (not converged)", a, b);
    if (c->n) {
        pct(d, sizeof d, r->diffuse);
        pct(s0, sizeof s0, r->spec[0]);
        pct(s1, sizeof s1, r->spec[1]);
        pct(s2, sizeof s2, r->spec[2]);
        printf(" %s | %s | %s | %s |", d, s0, s1, s2);
    }
    if (c->floor)
        printf(" %.3g / %.3g / %.3g %% | %.3g / %.3g / %.3g %% |", 100.0 * r->spec_light[0], 100.0 * r->spec_light[1],
               100.0 * r->spec_light[2], 100.0 * r->spec_ltc[0], 100.0 * r->spec_ltc[1], 100.0 * r->spec_ltc[2]);
    printf("\n");
    fflush(stdout);
}

/* The sharp-ring map (docs/light.md, "The maps"): a dim sky, (0.05, 0.06, 0.08) + (0.10, 0.12, 0.20) max(0, z), and
 * four annuli with hard edges, each adding its radiance where the angle from its centre (azimuth, elevation in
 * degrees) is in [inner, outer); every pixel takes the value at its centre's direction, so the edges are pixel
 * staircases, as in the Blender maps. */
static void sharp_ring(ltc_image *img)
{
    static const double ring[4][7] = {
        /* azimuth, elevation, inner, outer (degrees), radiance */
        {30.0, 35.0, 8.0, 12.0, 6.0, 5.0, 4.0},
        {-100.0, 15.0, 15.0, 18.0, 2.0, 3.0, 5.0},
        {160.0, 55.0, 3.0, 5.0, 20.0, 18.0, 14.0},
        {-20.0, -30.0, 20.0, 22.0, 1.5, 1.5, 1.5},
    };
    const double deg = 3.14159265358979323846 / 180.0;
    uint32_t i, j;
    int k, ch;
    for (i = 0; i < img->height; i++)
        for (j = 0; j < img->width; j++) {
            float d[3], *p = img->data + ((size_t)i * img->width + j) * img->channels;
            double up, rgb[3];
            ltc_equirect_direction(((float)j + 0.5f) / (float)img->width, 1.0f - ((float)i + 0.5f) / (float)img->height,
                                   d);
            up = d[2] > 0.0f ? (double)d[2] : 0.0;
            rgb[0] = 0.05 + 0.10 * up, rgb[1] = 0.06 + 0.12 * up, rgb[2] = 0.08 + 0.20 * up;
            for (k = 0; k < 4; k++) {
                double az = ring[k][0] * deg, el = ring[k][1] * deg, cth, th;
                cth = cos(el) * cos(az) * (double)d[0] + cos(el) * sin(az) * (double)d[1] + sin(el) * (double)d[2];
                th = acos(cth > 1.0 ? 1.0 : cth < -1.0 ? -1.0 : cth) / deg;
                if (th >= ring[k][2] && th < ring[k][3])
                    for (ch = 0; ch < 3; ch++)
                        rgb[ch] += ring[k][4 + ch];
            }
            for (ch = 0; ch < 3; ch++)
                p[ch] = (float)rgb[ch];
        }
}

int cmd_light_fit(int argc, char **argv)
{
    const char *env_path = NULL, *out_path = NULL, *synthetic = NULL, *refine_name = "edges";
    unsigned long level = 3, budget = 0, threads = 0, subsamples = 0, normals = 2000, samples = 1024, start = 0;
    unsigned long size = 512;
    int report = 0, have_level = 0, ref_check = 0, models = 1, rc = 1, m, force = 0;
    double growth = 1.5, edge_threshold, edge_share, edge_gain;
    ltc_light_refine_options defaults;
    ltc_gradation_model model = LTC_GRADATION_AFFINE;
    ltc_registry reg;
    ltc_asset env;
    tool_arena env_arena;
    tool_port tp;
    ltc_error err;
    lf_ctx c;
    tool_outputs outs;
    memset(&c, 0, sizeof c);
    c.start_level = LTC_LIGHT_REFINE_AUTO_LEVEL;
    ltc_light_refine_options_init(&defaults);
    edge_threshold = defaults.edge_threshold;
    edge_share = defaults.edge_share;
    edge_gain = defaults.edge_gain;
    {
        const char *model_name = "affine";
        tool_opt opts[] = {
            TOOL_OPTION("--env", "FILE.exr", TOOL_OPT_STRING, &env_path, 0.0, 0.0, 0u, 0u, 2,
                        "the equirectangular map (linear RGB, 2:1)"),
            TOOL_OPTION("--synthetic", "NAME", TOOL_OPT_STRING, &synthetic, 0.0, 0.0, 0u, 0u, 2,
                        "a procedural map instead of --env: sharp-ring (four hard-edged annuli on a dim sky, "
                        "docs/light.md)"),
            TOOL_UINT("--size", "W", &size, 8, 8192, "the procedural map's width (its height is W / 2)"),
            TOOL_OPTION("--level", "N", TOOL_OPT_UINT, &level, 0.0, (double)LTC_ICOSPHERE_MAX_SUBDIV, 0u, 0u, 1,
                        "a uniform icosphere of level N, 20 * 4^N triangles"),
            TOOL_OPTION("--budget", "K", TOOL_OPT_UINT, &budget, 20.0, 4194304.0, 0u, TOOL_OPT_NO_DEFAULT, 1,
                        "adaptive refinement under K triangles"),
            TOOL_STRING("--model", "M", &model_name, "gradation model: affine, linear or both"),
            TOOL_STRING("--out", "FILE.exr", &out_path, "write the fitted light back as an equirectangular map"),
            TOOL_FLAG("--force", &force, "--out may replace a file ltcir did not write (never --env)"),
            TOOL_STRING("--refine", "M", &refine_name,
                        "the refinement under --budget: edges (mesh edges on the map's edges, then bisection) or "
                        "bisect (bisection alone)"),
            TOOL_REAL_ABOVE("--edge-threshold", "T", &edge_threshold, 0.0,
                            "a pixel boundary is a map edge where its squared RGB step is at least T times the map's "
                            "mean squared radiance"),
            TOOL_REAL("--edge-share", "F", &edge_share, 0.0, 1.0,
                      "the part of the vertices left after the start level that map edges may take"),
            TOOL_OPTION("--edge-gain", "G", TOOL_OPT_REAL, &edge_gain, 0.0, 1.0, 0u, TOOL_OPT_ABOVE_LO, 0,
                        "map edges are kept only when they bring the fit objective below G times bisection's"),
            TOOL_FLAG("--report", &report,
                      "the table: levels 1-4, and budgets 320, 1280, 5120 with both refinements (no --level, "
                      "--budget, --out, --refine)"),
            TOOL_FLAG("--floor", &c.floor, "split the specular error into the light's and the LTC lobe's share"),
            TOOL_THREADS(&threads),
            TOOL_UINT("--subsamples", "S", &subsamples, 0, LTC_LIGHT_FIT_MAX_SUBSAMPLES,
                      "S x S sub-samples of each pixel's footprint, 0 = by the map's width"),
            TOOL_UINT("--normals", "N", &normals, 0, 1000000, "normals of the test sphere, 0 = no rendered error"),
            TOOL_UINT("--samples", "N", &samples, 1, 1u << 24, "reference MIS samples per strategy and point"),
            TOOL_OPTION("--start-level", "L", TOOL_OPT_UINT, &start, 0.0, (double)LTC_ICOSPHERE_MAX_SUBDIV, 0u,
                        TOOL_OPT_NO_DEFAULT, 0, "the uniform level refinement starts from (default: by the budget)"),
            TOOL_OPTION("--growth", "G", TOOL_OPT_REAL, &growth, 1.0, HUGE_VAL, 0u, TOOL_OPT_ABOVE_LO, 0,
                        "triangles grow by this factor per refinement round"),
            TOOL_FLAG("--ref-check", &ref_check, "run the specular reference twice (two seeds) and print its noise"),
        };
        tool_cmd cmd = TOOL_CMD("ltcir light-fit",
                                "Fit a gradation light to an equirectangular EXR (or a procedural map) by least squares "
                                "over the pixels' footprints (radiance kept non-negative), uniformly or under a "
                                "triangle budget, with the mesh's edges put on the map's edges and refined where the fit "
                                "is worst; print the fit error and the error of a shaded test sphere against "
                                "double-precision references under the true map (docs/light.md).",
                                opts);
        rc = tool_args_parse(&cmd, argc, argv);
        if (rc != TOOL_ARGS_RUN)
            return rc;
        rc = 1;
        have_level = tool_args_given(&cmd, "--level");
        if (tool_args_given(&cmd, "--start-level"))
            c.start_level = (unsigned)start;
        if (!env_path == !synthetic)
            return tool_usage_error(&cmd, "give the map: --env FILE.exr or --synthetic sharp-ring");
        if (synthetic && strcmp(synthetic, "sharp-ring"))
            return tool_usage_error(&cmd, "--synthetic %s: the procedural map is sharp-ring", synthetic);
        if (size % 2u)
            return tool_usage_error(&cmd, "--size %lu: the width of a 2:1 map is even", size);
        if (!strcmp(refine_name, "edges"))
            c.edges = 1;
        else if (strcmp(refine_name, "bisect"))
            return tool_usage_error(&cmd, "--refine %s: expected edges or bisect", refine_name);
        if (report && tool_args_given(&cmd, "--refine"))
            return tool_usage_error(&cmd, "--report runs both refinements (no --refine)");
        if (!strcmp(model_name, "affine"))
            model = LTC_GRADATION_AFFINE;
        else if (!strcmp(model_name, "linear"))
            model = LTC_GRADATION_LINEAR;
        else if (!strcmp(model_name, "both"))
            models = 2;
        else
            return tool_usage_error(&cmd, "--model %s: expected affine, linear or both", model_name);
        if (report && (have_level || budget || out_path))
            return tool_usage_error(&cmd, "--report runs its own levels and budgets (no --level, --budget, --out)");
        if (c.floor && normals == 0)
            return tool_usage_error(&cmd, "--floor needs --normals > 0");
        if (out_path && tool_out_file("ltcir light-fit", out_path)) /* before any work; the rule once --env is read */
            return 1;
    }
    tool_outputs_init(&outs, "ltcir light-fit", force);
    c.outs = &outs;
    ltc_error_clear(&err);
    ltc_registry_init(&reg);
    if (ltc_plugins_register_all(&reg, &err) != LTC_OK) {
        fprintf(stderr, "ltcir light-fit: plugins: %s\n", err.message);
        return 1;
    }
    if (tool_arena_init(&env_arena, synthetic ? ltc_image_bytes((uint32_t)size, (uint32_t)size / 2u, 3) + LTC_ARENA_BASE_ALIGN
                                              : tool_load_bytes(&reg, env_path, NULL)))
        return 1;
    if (synthetic) {
        memset(&env, 0, sizeof env);
        env.kind = LTC_ASSET_IMAGE;
        if (ltc_image_alloc(&env.image, &env_arena.arena, (uint32_t)size, (uint32_t)size / 2u, 3, &err) != LTC_OK) {
            fprintf(stderr, "ltcir light-fit: %s\n", err.message);
            tool_arena_free(&env_arena);
            tool_outputs_free(&outs);
            return 1;
        }
        sharp_ring(&env.image);
        env_path = "sharp-ring";
    } else if (tool_outputs_load(&outs, &reg, env_path, NULL, &env_arena.arena, &env, &err) != LTC_OK ||
               env.kind != LTC_ASSET_IMAGE) {
        fprintf(stderr, "ltcir light-fit: %s: %s\n", tool_esc(env_path), err.message[0] ? tool_esc(err.message) : "not an image");
        tool_arena_free(&env_arena);
        tool_outputs_free(&outs);
        return 1;
    }
    if (out_path && tool_outputs_claim(&outs, out_path, "--out")) {
        tool_arena_free(&env_arena);
        tool_outputs_free(&outs);
        return 1;
    }
    if (tool_port_start(&tp, tool_threads("ltcir light-fit", threads))) {
        tool_arena_free(&env_arena);
        tool_outputs_free(&outs);
        return 1;
    }
    c.env = &env.image;
    c.subsamples = subsamples ? (unsigned)subsamples : ltc_light_fit_default_subsamples(env.image.width);
    c.samples = (unsigned)samples;
    c.growth = (float)growth;
    c.edge_threshold = (float)edge_threshold;
    c.edge_share = (float)edge_share;
    c.edge_gain = (float)edge_gain;
    c.n = normals;
    c.port = &tp.port;
    if (ltc_equirect_check_radiance(c.env, &err) != LTC_OK || ltc_mapper_init_mlp(&c.mapper, NULL, &err) != LTC_OK) {
        fprintf(stderr, "ltcir light-fit: %s: %s\n", tool_esc(env_path), tool_esc(err.message));
        goto out;
    }
    printf("map %s: %ux%u, %u x %u sub-samples a pixel, %u workers, SIMD %s\n", env_path, (unsigned)c.env->width, (unsigned)c.env->height,
           c.subsamples, c.subsamples, ltc_port_workers(c.port), ltc_simd_name(ltc_simd_best()));
    if (c.n) { /* the test sphere and the true map's references */
        size_t k;
        double t0 = tool_seconds();
        c.normal = (float *)malloc(c.n * 3u * sizeof(float));
        c.view = (float *)malloc(c.n * 3u * sizeof(float));
        c.ref_d = (double *)malloc(c.n * 3u * sizeof(double));
        c.ref_s = (double *)malloc(c.n * 3u * N_ROUGH * sizeof(double));
        if (!c.normal || !c.view || !c.ref_d || !c.ref_s) {
            fprintf(stderr, "ltcir light-fit: out of memory\n");
            goto out;
        }
        for (k = 0; k < c.n; k++) { /* Fibonacci lattice: uniform over the sphere */
            double z = 1.0 - 2.0 * ((double)k + 0.5) / (double)c.n, r = sqrt(1.0 - z * z);
            double phi = (double)k * 2.39996322972865332;
            c.normal[3 * k] = c.view[3 * k] = (float)(r * cos(phi));
            c.normal[3 * k + 1] = c.view[3 * k + 1] = (float)(r * sin(phi));
            c.normal[3 * k + 2] = c.view[3 * k + 2] = (float)z;
        }
        if (references(&c, c.env, 0x1234ULL, c.ref_d, c.ref_s))
            goto out;
        printf("references: %zu normals (views along the normals), diffuse by the pixel sum, specular by MIS of %u lobe + "
               "%u map samples: %.2f s\n", c.n, c.samples, c.samples, tool_seconds() - t0);
        if (ref_check) {
            double *d2 = (double *)malloc(c.n * 3u * sizeof(double)), *s2 = (double *)malloc(c.n * 3u * N_ROUGH * sizeof(double));
            unsigned r;
            if (!d2 || !s2 || references(&c, c.env, 0x9876ULL, d2, s2)) {
                free(d2), free(s2);
                goto out;
            }
            for (r = 0; r < N_ROUGH; r++) /* two independent estimates: one's noise is their difference / sqrt 2 */
                printf("reference noise, specular roughness %.1f: %.3g %% relative RMS\n", (double)roughness[r],
                       100.0 * rel_rms_dd(s2 + 3 * r, c.ref_s + 3 * r, 3 * N_ROUGH, c.n) / sqrt(2.0));
            free(d2), free(s2);
        }
    }
    if (report)
        printf("\n");
    for (m = 0; m < models; m++) {
        c.model = models == 2 ? (m == 0 ? LTC_GRADATION_AFFINE : LTC_GRADATION_LINEAR) : model;
        if (m == 0)
            print_header(&c);
        if (report) {
            static const uint32_t budgets[] = {320, 1280, 5120};
            unsigned l;
            size_t b;
            for (l = 1; l <= 4; l++) {
                lf_row row;
                char name[32];
                if (run_config(&c, l, 0, NULL, &reg, &row))
                    goto out;
                snprintf(name, sizeof name, "level %u", l);
                print_row(&c, name, &row);
            }
            for (b = 0; b < 6; b++) {
                lf_row row;
                char name[32];
                c.edges = (int)(b % 2u);
                if (run_config(&c, 0, budgets[b / 2u], NULL, &reg, &row))
                    goto out;
                snprintf(name, sizeof name, "%s %u", c.edges ? "edges" : "bisect", (unsigned)budgets[b / 2u]);
                print_row(&c, name, &row);
            }
        } else {
            lf_row row;
            char name[32];
            if (run_config(&c, (unsigned)level, (uint32_t)budget, m == models - 1 ? out_path : NULL, &reg, &row))
                goto out;
            if (budget)
                snprintf(name, sizeof name, "%s %lu", c.edges ? "edges" : "bisect", budget);
            else
                snprintf(name, sizeof name, "level %lu", level);
            print_row(&c, name, &row);
        }
    }
    rc = 0;
out:
    free(c.normal), free(c.view), free(c.ref_d), free(c.ref_s);
    tool_port_stop(&tp);
    tool_arena_free(&env_arena);
    tool_outputs_free(&outs);
    return rc;
}
