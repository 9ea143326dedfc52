/* tools/common/budget_jobs.c -- the typical jobs whose arena bytes ltcir documents (`ltcir budget`).
 * Each job runs entirely inside the arena it is given and reports the first failing status; its `bytes`
 * function uses the library's own sizing functions, never a measured constant. */
#include "budget.h"

#include <string.h>

#include "ltcir/mapper.h"
#include "ltcir/shade.h"
#include "simd/kernels.h"

/* ---- foundation: normalise a batch of SoA vectors (the demo's kernel) ----------------------------- */
typedef struct vec_cfg {
    size_t n;
} vec_cfg;

static size_t vec_bytes(const void *cfg)
{
    size_t n = ((const vec_cfg *)cfg)->n, off = 0;
    int k;
    for (k = 0; k < 4; k++)
        off += ltc_arena_cost(off, n * sizeof(float), 0);
    return off;
}

static ltc_status vec_run(ltc_arena *a, const void *cfg)
{
    size_t n = ((const vec_cfg *)cfg)->n, i;
    float *v[4];
    int k;
    for (k = 0; k < 4; k++) {
        ltc_status st = ltc_arena_alloc_array(a, n, sizeof(float), 0, (void **)&v[k]);
        if (st != LTC_OK)
            return st;
    }
    for (i = 0; i < n; i++) {
        v[0][i] = (float)i;
        v[1][i] = 1.0f;
        v[2][i] = -2.0f;
    }
    ltc__normalize3_scalar(n, v[0], v[1], v[2], v[3]);
    return LTC_OK;
}

static const vec_cfg vec_4096 = {4096};

/* ---- shading: one point, or a batch, under an icosphere gradation light ------------------------------ */
typedef struct shade_cfg {
    unsigned subdiv; /* 20 * 4^subdiv light triangles */
    size_t points;   /* 0: one ltc_shade_point call */
} shade_cfg;

static void sky(void *user, const float d[3], float rgb[3])
{
    (void)user;
    rgb[0] = 0.2f + 0.8f * (d[2] > 0.0f ? d[2] : 0.0f);
    rgb[1] = 0.3f + 0.7f * (d[2] > 0.0f ? d[2] : 0.0f);
    rgb[2] = 0.5f + 0.5f * (d[2] > 0.0f ? d[2] : 0.0f);
}

static size_t shade_bytes(const void *cfg)
{
    const shade_cfg *c = (const shade_cfg *)cfg;
    size_t n = ltc_icosphere_triangles(c->subdiv), off = ltc_light_mesh_bytes(n);
    int k;
    if (c->points == 0)
        return off + ltc_shade_scratch_bytes(n); /* the scratch follows the mesh at an aligned offset */
    for (k = 0; k < LTC_SHADE_POINT_ARRAYS; k++)
        off += ltc_arena_cost(off, c->points * sizeof(float), 0);
    return off + ltc_shade_batch_bytes(c->points, n, 1);
}

static ltc_status shade_run(ltc_arena *a, const void *cfg)
{
    const shade_cfg *c = (const shade_cfg *)cfg;
    ltc_mapper mp;
    ltc_light_mesh mesh;
    ltc_status st;
    ltc_simd_backend be = ltc_simd_best();
    if ((st = ltc_mapper_init_mlp(&mp, NULL, NULL)) != LTC_OK)
        return st;
    if ((st = ltc_light_icosphere(&mesh, c->subdiv, LTC_GRADATION_LINEAR, sky, NULL, a, NULL)) != LTC_OK)
        return st;
    if (c->points == 0) {
        static const float n[3] = {0.0f, 0.0f, 1.0f}, v[3] = {0.5f, 0.1f, 0.8f};
        static const ltc_surface m = {{0.8f, 0.5f, 0.3f}, 0.4f, 0.0f};
        float rgb[3];
        return ltc_shade_point(&mp, &mesh, be, n, v, &m, a, rgb, NULL, NULL);
    } else {
        float *arr[LTC_SHADE_POINT_ARRAYS];
        ltc_shade_points p;
        size_t i;
        int k;
        for (k = 0; k < LTC_SHADE_POINT_ARRAYS; k++)
            if ((st = ltc_arena_alloc_array(a, c->points, sizeof(float), 0, (void **)&arr[k])) != LTC_OK)
                return st;
        for (i = 0; i < c->points; i++) {
            float t = (float)i / (float)c->points;
            arr[0][i] = 0.0f, arr[1][i] = 0.0f, arr[2][i] = 1.0f;              /* normal */
            arr[3][i] = t, arr[4][i] = 0.2f, arr[5][i] = 1.0f;                 /* view */
            arr[6][i] = 0.8f, arr[7][i] = 0.5f, arr[8][i] = 0.3f;              /* base colour */
            arr[9][i] = 0.1f + 0.8f * t, arr[10][i] = i % 2 ? 1.0f : 0.0f;     /* roughness, metallic */
        }
        ltc_shade_points_bind(&p, c->points, arr);
        return ltc_shade_batch(&mp, &mesh, be, &p, NULL, a, NULL);
    }
}

static const shade_cfg shade_80 = {1, 0}, shade_320 = {2, 0}, shade_1280 = {3, 0}, shade_4096 = {2, 4096};

/* ---- mapper inference: a batch of 4096 states through the MLP ---------------------------------------- */
#define MAPPER_STATES 4096
#define MAPPER_ARRAYS 9 /* theta, roughness in; 7 lobe outputs */

static size_t mapper_bytes(const void *cfg)
{
    size_t off = 0;
    int k;
    (void)cfg;
    for (k = 0; k < MAPPER_ARRAYS; k++)
        off += ltc_arena_cost(off, MAPPER_STATES * sizeof(float), 0);
    return off;
}

static ltc_status mapper_run(ltc_arena *a, const void *cfg)
{
    float *arr[MAPPER_ARRAYS];
    ltc_mapper mp;
    ltc_lobe_params_soa out;
    ltc_status st;
    size_t i;
    int k;
    (void)cfg;
    if ((st = ltc_mapper_init_mlp(&mp, NULL, NULL)) != LTC_OK)
        return st;
    for (k = 0; k < MAPPER_ARRAYS; k++)
        if ((st = ltc_arena_alloc_array(a, MAPPER_STATES, sizeof(float), 0, (void **)&arr[k])) != LTC_OK)
            return st;
    for (i = 0; i < MAPPER_STATES; i++) {
        arr[0][i] = 1.5f * (float)(i % 64) / 64.0f;
        arr[1][i] = (float)(i / 64) / 63.0f;
    }
    out.theta_t = arr[2], out.amplitude = arr[3], out.m11 = arr[4], out.m22 = arr[5], out.m31 = arr[6];
    out.fresnel_a = arr[7], out.fresnel_b = arr[8];
    return ltc_mapper_eval_batch(&mp, MAPPER_STATES, arr[0], arr[1], &out, NULL, NULL);
}

/* ---- mapper training: the trainer of `ltcir fit-mapper` with its default configuration ------------------- */
#ifdef LTC_CORE_DOUBLE
#  include "ref/mapper_ref.h"

static size_t train_bytes(const void *cfg)
{
    ltc__train_cfg c;
    (void)cfg;
    ltc__train_cfg_default(&c);
    return ltc__train_bytes(&c, 1);
}

/* All of the trainer's memory is taken at init; the job also fits the first row of states (the scratch of
 * the per-state fits is used there) so that a wrong scratch size would show. */
static ltc_status train_run(ltc_arena *a, const void *cfg)
{
    ltc__train_cfg c;
    ltc__trainer *t;
    ltc_status st;
    (void)cfg;
    ltc__train_cfg_default(&c);
    if ((st = ltc__train_init(&t, &c, 1, a)) != LTC_OK)
        return st;
    return ltc__train_fit_rows(t, NULL, 0, 1);
}
#  define TRAIN_JOB                                                                                          \
      {"mapper_training", "train the MLP mapper, `ltcir fit-mapper` defaults (40 x 32 states, hidden width 56), " \
                          "one worker (each further worker adds one fit scratch)",                           \
       train_bytes, train_run, NULL},
#else
#  define TRAIN_JOB
#endif

static const budget_job jobs[] = {
    {"normalize_4096", "normalise 4096 SoA 3-vectors with their lengths (the foundation's demo kernel)",
     vec_bytes, vec_run, &vec_4096},
    {"shade_point_80", "shade one point against 80 gradation triangles (icosphere 1, MLP mapper)", shade_bytes,
     shade_run, &shade_80},
    {"shade_point_320", "shade one point against 320 gradation triangles (icosphere 2)", shade_bytes, shade_run,
     &shade_320},
    {"shade_point_1280", "shade one point against 1280 gradation triangles (icosphere 3)", shade_bytes, shade_run,
     &shade_1280},
    {"shade_batch_4096", "shade 4096 points (SoA in the arena) against 320 triangles, one worker (each further "
                         "worker adds one point's scratch, ltc_shade_scratch_bytes, and an ltc_arena)",
     shade_bytes, shade_run, &shade_4096},
    {"mapper_batch_4096", "evaluate the MLP mapper for 4096 states (SoA inputs and outputs in the arena; the "
                          "weights are static data)",
     mapper_bytes, mapper_run, NULL},
    TRAIN_JOB
};

size_t budget_job_count(void) { return sizeof jobs / sizeof jobs[0]; }

const budget_job *budget_job_at(size_t i) { return i < budget_job_count() ? &jobs[i] : NULL; }
