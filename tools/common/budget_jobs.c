/* tools/common/budget_jobs.c -- the typical jobs whose arena bytes ltcir documents (`ltcir budget`).
 * Each job runs entirely inside the arena it is given and reports the first failing status; its `bytes`
 * function uses the library's own sizing functions, never a measured constant. */
#include "budget.h"

#include <stdlib.h>
#include <string.h>

#include "ltcir/light_fit.h"
#include "ltcir/mapper.h"
#include "ltcir/render.h"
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

/* ---- rendering: a light fitted to a map; a frame of a sphere under a light -------------------------------- */

/* each component in its own 64-aligned split of its exact size, so the total is the sum of their costs */
static size_t add_split(size_t off, size_t bytes) { return ltc_arena_next(off, bytes, LTC_ARENA_BASE_ALIGN); }

#define MAP_W 256u
#define MAP_H 128u

static void map_fill(ltc_image *m)
{
    uint32_t r, c;
    for (r = 0; r < m->height; r++)
        for (c = 0; c < m->width; c++) {
            float *px = m->data + ((size_t)r * m->width + c) * 3u;
            float d[3], rgb[3];
            ltc_equirect_direction(((float)c + 0.5f) / (float)m->width, 1.0f - ((float)r + 0.5f) / (float)m->height, d);
            sky(NULL, d, rgb);
            px[0] = rgb[0] + (c / 32u == 3u && r < 40u ? 8.0f : 0.0f); /* a soft box */
            px[1] = rgb[1], px[2] = rgb[2];
        }
}

typedef struct light_fit_cfg {
    unsigned level;
    uint32_t budget;
} light_fit_cfg;

static size_t light_fit_job_bytes(const void *cfg)
{
    const light_fit_cfg *c = (const light_fit_cfg *)cfg;
    return add_split(add_split(0, ltc_image_bytes(MAP_W, MAP_H, 3)),
                     ltc_light_from_map_bytes(MAP_W, MAP_H, c->level, c->budget));
}

static ltc_status light_fit_job_run(ltc_arena *a, const void *cfg)
{
    const light_fit_cfg *c = (const light_fit_cfg *)cfg;
    ltc_arena am, al;
    ltc_image map;
    ltc_light light;
    ltc_status st;
    if ((st = ltc_arena_split(a, ltc_image_bytes(MAP_W, MAP_H, 3), &am)) != LTC_OK ||
        (st = ltc_image_alloc(&map, &am, MAP_W, MAP_H, 3, NULL)) != LTC_OK)
        return st;
    map_fill(&map);
    if ((st = ltc_arena_split(a, ltc_light_from_map_bytes(MAP_W, MAP_H, c->level, c->budget), &al)) != LTC_OK)
        return st;
    return ltc_light_from_map(&light, &map, c->level, c->budget, LTC_GRADATION_DEFAULT, NULL, &al, NULL, NULL);
}

static const light_fit_cfg fit_l3 = {3, 0}, fit_b1280 = {0, 1280};

#define FRAME 64u
#define SPHERE_RINGS 16u
#define SPHERE_SEGMENTS 32u
typedef struct frame_cfg {
    unsigned subdiv, shadows;
} frame_cfg;

/* the sphere of the frame and inversion jobs: the library's UV sphere of radius 1 (960 triangles), one rough
 * dielectric material */
static ltc_status sphere_mesh(ltc_mesh *m, ltc_arena *a)
{
    ltc_status st = ltc_mesh_uv_sphere(m, SPHERE_RINGS, SPHERE_SEGMENTS, 1.0f, 0, a, NULL);
    if (st == LTC_OK)
        m->materials[0].roughness = 0.4f, m->materials[0].metallic = 0.0f;
    return st;
}

/* the inputs of a frame job, each in its own split: the mesh, the scene, the soup, its locator, the output */
typedef struct frame_inputs {
    ltc_mesh mesh;
    ltc_scene scene;
    ltc_light_mesh soup;
    ltc_light_locator loc;
    ltc_image out;
} frame_inputs;

/* Build the inputs; sizes (NULL or 5 entries) receives each component's size (the scene's and the locator's
 * depend on the geometry, so the sizing function builds them on the heap to ask). */
static ltc_status frame_inputs_build(frame_inputs *f, unsigned subdiv, ltc_arena *a, size_t sizes[5])
{
    ltc_arena part;
    ltc_status st;
    size_t sz[5];
    sz[0] = ltc_mesh_uv_sphere_bytes(SPHERE_RINGS, SPHERE_SEGMENTS, 0);
    if ((st = ltc_arena_split(a, sz[0], &part)) != LTC_OK || (st = sphere_mesh(&f->mesh, &part)) != LTC_OK)
        return st;
    sz[1] = ltc_scene_bytes(&f->mesh);
    if ((st = ltc_arena_split(a, sz[1], &part)) != LTC_OK ||
        (st = ltc_scene_build(&f->scene, &f->mesh, &part, NULL)) != LTC_OK)
        return st;
    sz[2] = ltc_light_mesh_bytes(ltc_icosphere_triangles(subdiv));
    if ((st = ltc_arena_split(a, sz[2], &part)) != LTC_OK ||
        (st = ltc_light_icosphere(&f->soup, subdiv, LTC_GRADATION_DEFAULT, sky, NULL, &part, NULL)) != LTC_OK)
        return st;
    sz[3] = ltc_light_locator_bytes(f->soup.triangle_count);
    if ((st = ltc_arena_split(a, sz[3], &part)) != LTC_OK ||
        (st = ltc_light_locator_build(&f->loc, &f->soup, &part, NULL)) != LTC_OK)
        return st;
    sz[4] = ltc_image_bytes(FRAME, FRAME, 4);
    if ((st = ltc_arena_split(a, sz[4], &part)) != LTC_OK ||
        (st = ltc_image_alloc(&f->out, &part, FRAME, FRAME, 4, NULL)) != LTC_OK)
        return st;
    if (sizes)
        memcpy(sizes, sz, sizeof sz);
    return LTC_OK;
}

static size_t frame_job_bytes(const void *cfg)
{
    const frame_cfg *c = (const frame_cfg *)cfg;
    size_t sizes[5], off = 0, heap = (size_t)64 << 20;
    void *block = malloc(heap);
    ltc_render_config rc;
    frame_inputs f;
    ltc_arena t;
    int k;
    if (!block)
        return SIZE_MAX;
    ltc_arena_init(&t, block, heap);
    if (frame_inputs_build(&f, c->subdiv, &t, sizes) != LTC_OK) {
        free(block);
        return SIZE_MAX;
    }
    free(block);
    for (k = 0; k < 5; k++)
        off = add_split(off, sizes[k]);
    ltc_render_config_init(&rc);
    rc.shadows = c->shadows;
    return add_split(off, ltc_render_frame_bytes(FRAME, FRAME, ltc_icosphere_triangles(c->subdiv), 1, &rc));
}

static ltc_status frame_job_run(ltc_arena *a, const void *cfg)
{
    /* 4 units along -y looking at the origin along +y, z up */
    static const float c2w[16] = {1, 0, 0, 0, 0, 0, -1, -4, 0, 1, 0, 0, 0, 0, 0, 1};
    const frame_cfg *c = (const frame_cfg *)cfg;
    frame_inputs f;
    ltc_render_config rc;
    ltc_mapper mp;
    ltc_camera cam;
    ltc_arena fa;
    ltc_status st;
    if ((st = frame_inputs_build(&f, c->subdiv, a, NULL)) != LTC_OK || (st = ltc_mapper_init_mlp(&mp, NULL, NULL)) != LTC_OK)
        return st;
    ltc_render_config_init(&rc);
    rc.shadows = c->shadows;
    if ((st = ltc_arena_split(a, ltc_render_frame_bytes(FRAME, FRAME, f.soup.triangle_count, 1, &rc), &fa)) != LTC_OK)
        return st;
    memset(&cam, 0, sizeof cam);
    if ((st = ltc_camera_intrinsics(&cam, FRAME, FRAME, 0.6981317f, 0, 0, 0, 0, NULL)) != LTC_OK)
        return st;
    memcpy(cam.c2w, c2w, sizeof c2w);
    return ltc_render_frame(&f.scene, &cam, &mp, ltc_simd_best(), &f.soup, &f.loc, &rc, NULL, &fa, &f.out, NULL, NULL);
}

static const frame_cfg frame_320 = {2, 0}, frame_320_shadows = {2, 1};

#ifdef LTC_CORE_DOUBLE
/* ---- inversion: two 32x32 photographs of the sphere (with uvs), a level-1 light, 16x16 textures ---------- */

#define INV_VIEW 32u
#define INV_VIEWS 2u

typedef struct invert_inputs {
    ltc_mesh mesh;
    ltc_scene scene;
    ltc_light light;
    ltc_camera cams[INV_VIEWS];
    ltc_image images[INV_VIEWS];
    ltc_invert_view views[INV_VIEWS];
    ltc_invert_plan plan;
    ltc_invert_config cfg;
} invert_inputs;

/* the inputs, the plan (its scratch in its own split); sizes (NULL or 5 entries): mesh, scene, light, images,
 * plan scratch */
static ltc_status invert_inputs_build(invert_inputs *f, ltc_arena *a, size_t sizes[5])
{
    static const float c2w[INV_VIEWS][16] = {{1, 0, 0, 0, 0, 0, -1, -4, 0, 1, 0, 0, 0, 0, 0, 1},
                                             {0, 0, 1, 4, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 1}};
    ltc_arena part;
    ltc_status st;
    size_t sz[5];
    uint32_t v, i;
    ltc_invert_config_init(&f->cfg);
    f->cfg.tex_res = 16;
    f->cfg.outer_iterations = 2;
    f->cfg.material_steps = 2;
    f->cfg.light_rows = 64;
    f->cfg.shadow_rays = 1;
    sz[0] = ltc_mesh_uv_sphere_bytes(SPHERE_RINGS, SPHERE_SEGMENTS, 0);
    if ((st = ltc_arena_split(a, sz[0], &part)) != LTC_OK || (st = sphere_mesh(&f->mesh, &part)) != LTC_OK)
        return st;
    sz[1] = ltc_scene_bytes(&f->mesh);
    if ((st = ltc_arena_split(a, sz[1], &part)) != LTC_OK || (st = ltc_scene_build(&f->scene, &f->mesh, &part, NULL)) != LTC_OK)
        return st;
    sz[2] = ltc_light_bytes((uint32_t)ltc_icosphere_vertices(1), (uint32_t)ltc_icosphere_triangles(1));
    if ((st = ltc_arena_split(a, sz[2], &part)) != LTC_OK ||
        (st = ltc_light_alloc(&f->light, (uint32_t)ltc_icosphere_vertices(1), (uint32_t)ltc_icosphere_triangles(1),
                              LTC_GRADATION_DEFAULT, &part, NULL)) != LTC_OK ||
        (st = ltc_light_set_icosphere(&f->light, 1, NULL)) != LTC_OK)
        return st;
    sz[3] = 0;
    for (v = 0; v < INV_VIEWS; v++)
        sz[3] = ltc_arena_next(sz[3], ltc_image_bytes(INV_VIEW, INV_VIEW, 4), 0);
    if ((st = ltc_arena_split(a, sz[3], &part)) != LTC_OK)
        return st;
    for (v = 0; v < INV_VIEWS; v++) {
        if ((st = ltc_image_alloc(&f->images[v], &part, INV_VIEW, INV_VIEW, 4, NULL)) != LTC_OK ||
            (st = ltc_camera_intrinsics(&f->cams[v], INV_VIEW, INV_VIEW, 0.6981317f, 0, 0, 0, 0, NULL)) != LTC_OK)
            return st;
        memcpy(f->cams[v].c2w, c2w[v], sizeof c2w[v]);
        for (i = 0; i < INV_VIEW * INV_VIEW * 4u; i++)
            f->images[v].data[i] = 0.4f;
        f->views[v].camera = &f->cams[v];
        f->views[v].image = &f->images[v];
    }
    sz[4] = ltc_invert_plan_bytes(INV_VIEW, INV_VIEW, f->light.triangle_count, 1);
    if ((st = ltc_arena_split(a, sz[4], &part)) != LTC_OK ||
        (st = ltc_invert_plan_compute(&f->plan, &f->scene, f->views, INV_VIEWS, &f->light, &f->cfg, NULL, &part, NULL)) !=
            LTC_OK)
        return st;
    if (sizes)
        memcpy(sizes, sz, sizeof sz);
    return LTC_OK;
}

static size_t invert_job_bytes(const void *cfg)
{
    size_t sizes[5], off = 0, heap = (size_t)64 << 20;
    void *block = malloc(heap);
    invert_inputs *f = (invert_inputs *)malloc(sizeof *f);
    ltc_arena t;
    int k;
    (void)cfg;
    if (!block || !f) {
        free(block);
        free(f);
        return SIZE_MAX;
    }
    ltc_arena_init(&t, block, heap);
    if (invert_inputs_build(f, &t, sizes) != LTC_OK) {
        free(block);
        free(f);
        return SIZE_MAX;
    }
    for (k = 0; k < 5; k++)
        off = add_split(off, sizes[k]);
    off = add_split(off, ltc_invert_bytes(&f->plan, &f->cfg, 1));
    free(block);
    free(f);
    return off;
}

static ltc_status invert_job_run(ltc_arena *a, const void *cfg)
{
    invert_inputs *f = (invert_inputs *)malloc(sizeof *f); /* the job's small structs; its memory is the arena */
    ltc_invert *inv = NULL;
    ltc_mapper mp;
    ltc_arena ia;
    ltc_status st;
    (void)cfg;
    if (!f)
        return LTC_ERR_NOMEM;
    if ((st = invert_inputs_build(f, a, NULL)) == LTC_OK && (st = ltc_mapper_init_mlp(&mp, NULL, NULL)) == LTC_OK &&
        (st = ltc_arena_split(a, ltc_invert_bytes(&f->plan, &f->cfg, 1), &ia)) == LTC_OK &&
        (st = ltc_invert_init(&inv, &f->plan, &f->scene, f->views, INV_VIEWS, &f->light, &mp, ltc_simd_best(), &f->cfg, NULL,
                              &ia, NULL)) == LTC_OK)
        st = ltc_invert_run(inv, UINT32_MAX, NULL, NULL, NULL);
    free(f);
    return st;
}

#  define INVERT_JOB \
    {"invert_32x2_80", "invert two 32x32 photographs of the sphere (with uvs) for 16x16 textures and an 80-triangle " \
                       "light, shadows on, 2 x 2 steps (inputs, plan scratch and the solver in the arena), one worker", \
     invert_job_bytes, invert_job_run, NULL},
#else
#  define INVERT_JOB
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
    {"light_fit_level3", "fit a 1280-triangle icosphere light to a 256x128 equirectangular map (the map in the "
                         "arena too; the fit's scratch released afterwards)",
     light_fit_job_bytes, light_fit_job_run, &fit_l3},
    {"light_fit_budget1280", "the same light refined under a budget of 1280 triangles", light_fit_job_bytes,
     light_fit_job_run, &fit_b1280},
    {"render_frame_64_320", "render a 64x64 frame of a 960-triangle sphere under 320 light triangles, unshadowed "
                            "(mesh, BVH, light, locator and output in the arena), one worker",
     frame_job_bytes, frame_job_run, &frame_320},
    {"render_frame_64_320_shadows", "the same with shadows (visibility rows for a chunk of 4096 points)",
     frame_job_bytes, frame_job_run, &frame_320_shadows},
    INVERT_JOB
    TRAIN_JOB
};

size_t budget_job_count(void) { return sizeof jobs / sizeof jobs[0]; }

const budget_job *budget_job_at(size_t i) { return i < budget_job_count() ? &jobs[i] : NULL; }
