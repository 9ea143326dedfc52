/* core/invert.c -- inverse rendering: light steps (non-negative least squares on the vertex radiances) and
 * material steps (Adam on the texels) over what the views see (include/ltcir/invert.h). */
#include <math.h>
#include <string.h>

#include "internal.h"
#include "shade_internal.h"
#include "ltcir/brdf.h"
#include "ltcir/integrate.h"
#include "ltcir/invert.h"
#include "ltcir/ltc.h"
#include "ltcir/texture.h"
#include "vec.h"

#define POINT_GRAIN 64u   /* points per task of the passes over points */
#define ADAM_BETA1 0.9
#define ADAM_BETA2 0.999
#define ADAM_EPS 1e-8
#define LIGHT_SWEEPS 300u /* coordinate-descent sweeps of a light step */

/* ---- configuration ---------------------------------------------------------------------------------- */

void ltc_invert_config_init(ltc_invert_config *cfg)
{
    if (!cfg)
        return;
    memset(cfg, 0, sizeof *cfg);
    cfg->tex_res = 128;
    cfg->domain = LTC_INVERT_DOMAIN_AUTO;
    cfg->supersample = 4;
    cfg->shadows = 1;
    cfg->shadow_rays = 2;
    cfg->outer_iterations = 4;
    cfg->material_steps = 100;
    cfg->light_rows = 8192;
    cfg->optimizer = LTC_INVERT_GAUSS_NEWTON;
    cfg->damping = 0.1f;
    cfg->learning_rate = 0.02f;
    cfg->trust_radius = 0.25f;
    cfg->loss_epsilon = 2.0f;
    cfg->background_weight = 1.0f;
    cfg->light_smoothness = 1e-4f;
    cfg->texture_smoothness = 1.0f;
    cfg->texture_smoothness_delta = 0.02f;
    cfg->roughness_prior = 1e-4f;
    cfg->metallic_prior = 1e-3f;
    cfg->seed = 1;
}

static int in_range(float x, float lo, float hi) { return x >= lo && x <= hi; }

ltc_status ltc_invert_config_validate(const ltc_invert_config *c, ltc_error *err)
{
    const char *bad = NULL;
    if (!c)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert: NULL configuration");
    if (c->tex_res < 4 || c->tex_res > 4096)
        bad = "tex_res (4..4096)";
    else if (c->domain > LTC_INVERT_DOMAIN_VERTEX)
        bad = "domain (LTC_INVERT_DOMAIN_AUTO, _TEXTURE or _VERTEX)";
    else if (c->supersample < 1 || c->supersample > 16)
        bad = "supersample (1..16)";
    else if (c->shadows > 1)
        bad = "shadows (0 or 1)";
    else if (c->shadows && (c->shadow_rays < 1 || c->shadow_rays > 64))
        bad = "shadow_rays (1..64)";
    else if (c->outer_iterations < 1 || c->outer_iterations > 1000)
        bad = "outer_iterations (1..1000)";
    else if (c->material_steps < 1 || c->material_steps > 100000)
        bad = "material_steps (1..100000)";
    else if (c->light_rows < 1 || c->light_rows > (1u << 24))
        bad = "light_rows (1..2^24)";
    else if (c->optimizer != LTC_INVERT_GAUSS_NEWTON && c->optimizer != LTC_INVERT_ADAM)
        bad = "optimizer (LTC_INVERT_GAUSS_NEWTON or LTC_INVERT_ADAM)";
    else if (!in_range(c->damping, 1e-6f, 1e6f))
        bad = "damping (1e-6..1e6)";
    else if (!in_range(c->learning_rate, 1e-6f, 1.0f))
        bad = "learning_rate (1e-6..1)";
    else if (!in_range(c->trust_radius, 1e-3f, 0.5f))
        bad = "trust_radius (0.001..0.5)";
    else if (!in_range(c->loss_epsilon, 1e-6f, 1e3f))
        bad = "loss_epsilon (1e-6..1000)";
    else if (!in_range(c->background_weight, 0.0f, 1e6f))
        bad = "background_weight (0..1e6)";
    else if (!in_range(c->light_smoothness, 0.0f, 1e6f))
        bad = "light_smoothness (0..1e6)";
    else if (!in_range(c->texture_smoothness, 0.0f, 1e6f))
        bad = "texture_smoothness (0..1e6)";
    else if (!in_range(c->texture_smoothness_delta, 0.0f, 1.0f))
        bad = "texture_smoothness_delta (0..1)";
    else if (!in_range(c->roughness_prior, 0.0f, 1e6f))
        bad = "roughness_prior (0..1e6)";
    else if (!in_range(c->metallic_prior, 0.0f, 1e6f))
        bad = "metallic_prior (0..1e6)";
    if (bad)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert: configuration field %s out of range", bad);
    return LTC_OK;
}

uint32_t ltc_invert_total_steps(const ltc_invert_config *cfg)
{
    return cfg ? cfg->outer_iterations * cfg->material_steps : 0u;
}

/* ---- small helpers ---------------------------------------------------------------------------------- */

static int finite_rgb(const float *p)
{
    return p[0] - p[0] == 0.0f && p[1] - p[1] == 0.0f && p[2] - p[2] == 0.0f;
}

static float clampf(float x, float lo, float hi) { return x < lo ? lo : x > hi ? hi : x; }

/* the pixel's background direction weights: the light triangle containing d and the weights of its three
 * vertex radiances (constant + slope . d of the gradation basis) */
static int background_weights(const ltc_invert *inv, const float d[3], uint32_t vtx[3], float w[3])
{
    long t = ltc_light_locate(&inv->locator, d);
    const float *b;
    int k;
    if (t < 0)
        return 0;
    b = inv->basis + (size_t)t * 12u;
    for (k = 0; k < 3; k++) {
        vtx[k] = inv->light->triangles[3u * (size_t)t + (size_t)k];
        w[k] = b[k] + b[3 + k] * d[0] + b[6 + k] * d[1] + b[9 + k] * d[2];
    }
    return 1;
}

/* err's message prefixed with "invert: <what> <index>: " (copied first: the message is rewritten in place) */
static ltc_status prefix_error(ltc_error *err, ltc_status st, const char *what, unsigned index, const char *fallback)
{
    char msg[sizeof err->message];
    const char *src;
    size_t i;
    if (!err)
        return st;
    src = err->message[0] ? err->message : fallback;
    for (i = 0; i + 1 < sizeof msg && src[i]; i++)
        msg[i] = src[i];
    msg[i] = '\0';
    if (index == ~0u)
        return ltc_error_set(err, st, "invert: %s: %s", what, msg);
    return ltc_error_set(err, st, "invert: %s %u: %s", what, index, msg);
}

static ltc_status check_views(const ltc_invert_view *views, uint32_t n, ltc_error *err)
{
    uint32_t i;
    ltc_status st;
    if (!views || n == 0)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert: no views");
    for (i = 0; i < n; i++) {
        const ltc_invert_view *v = &views[i];
        if (!v->camera || !v->image || !v->image->data || v->image->channels < 3)
            return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert: view %u: NULL camera or image, or fewer than 3 channels",
                                 (unsigned)i);
        if ((st = ltc_camera_validate(v->camera, err)) != LTC_OK)
            return prefix_error(err, st, "camera of view", (unsigned)i, "invalid");
        if (v->image->width != v->camera->width || v->image->height != v->camera->height)
            return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert: view %u: image %ux%u, camera %ux%u", (unsigned)i,
                                 (unsigned)v->image->width, (unsigned)v->image->height, (unsigned)v->camera->width,
                                 (unsigned)v->camera->height);
        if (v->camera->width != views[0].camera->width || v->camera->height != views[0].camera->height)
            return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert: view %u is %ux%u, view 0 %ux%u", (unsigned)i,
                                 (unsigned)v->camera->width, (unsigned)v->camera->height,
                                 (unsigned)views[0].camera->width, (unsigned)views[0].camera->height);
    }
    return LTC_OK;
}

/* the light's geometry alone: as ltc_light_validate with the radiance ignored */
static ltc_status check_light(const ltc_light *light, ltc_error *err)
{
    uint32_t i;
    if (!light || !light->direction || !light->triangles || light->triangle_count == 0)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert: no light geometry");
    for (i = 0; i < 3u * light->triangle_count; i++)
        if (light->triangles[i] >= light->vertex_count)
            return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert: light triangle %u: vertex index out of range",
                                 (unsigned)(i / 3u));
    return LTC_OK;
}

/* ---- plan ------------------------------------------------------------------------------------------- */

size_t ltc_invert_plan_bytes(uint32_t width, uint32_t height, uint32_t triangles, unsigned workers)
{
    size_t g = ltc_gbuffer_bytes(width, height, workers), off;
    if (g == SIZE_MAX || triangles == 0)
        return SIZE_MAX;
    off = ltc_arena_next(0, ltc_light_mesh_bytes(triangles), LTC_ARENA_BASE_ALIGN);
    off = ltc_arena_next(off, g, LTC_ARENA_BASE_ALIGN);
    return ltc_arena_next(off, (size_t)width * height, 0);
}

/* the soup's vertices from the light (its radiance coefficients are not touched) */
static void soup_geometry(const ltc_light *light, ltc_light_mesh *soup)
{
    uint32_t t;
    int k, c;
    soup->triangle_count = light->triangle_count;
    for (t = 0; t < light->triangle_count; t++)
        for (k = 0; k < 3; k++)
            for (c = 0; c < 3; c++)
                soup->vertex[3 * k + c][t] = light->direction[3u * light->triangles[3u * t + (uint32_t)k] + (uint32_t)c];
}

/* which pixels of a G-buffer hold an object point (coverage > 0): flag[pixel] = 1 + point index below 255, or
 * simply nonzero */
static void mark_points(const ltc_gbuffer *gb, uint8_t *flag)
{
    uint32_t p;
    memset(flag, 0, (size_t)gb->width * gb->height);
    for (p = 0; p < gb->point_count; p++)
        if (gb->coverage[gb->pixel[p]] > 0.0f)
            flag[gb->pixel[p]] = 1;
}

/* the material's domain, its values per channel and the vertex domain's room for smoothness pairs */
static ltc_status resolve_domain(const ltc_invert_config *cfg, const ltc_mesh *mesh, ltc_invert_plan *plan,
                                 ltc_error *err)
{
    uint64_t pairs;
    if (cfg->domain == LTC_INVERT_DOMAIN_TEXTURE && !mesh->uvs)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG,
                             "invert: the mesh has no texture coordinates (TEXCOORD_0), so its material cannot be "
                             "recovered as textures (the vertex domain can: LTC_INVERT_DOMAIN_VERTEX or _AUTO)");
    if (cfg->domain == LTC_INVERT_DOMAIN_TEXTURE || (cfg->domain == LTC_INVERT_DOMAIN_AUTO && mesh->uvs)) {
        plan->domain = LTC_INVERT_DOMAIN_TEXTURE;
        plan->texel_count = cfg->tex_res * cfg->tex_res;
        plan->pair_capacity = 0;
        return LTC_OK;
    }
    pairs = 3u * (uint64_t)(mesh->index_count / 3u) + mesh->vertex_count;
    if (mesh->vertex_count == 0 || pairs > UINT32_MAX / 2u)
        return ltc_error_set(err, LTC_ERR_LIMIT, "invert: %u vertices are out of the vertex domain's range",
                             (unsigned)mesh->vertex_count);
    plan->domain = LTC_INVERT_DOMAIN_VERTEX;
    plan->texel_count = mesh->vertex_count;
    plan->pair_capacity = (uint32_t)pairs;
    return LTC_OK;
}

ltc_status ltc_invert_plan_compute(ltc_invert_plan *plan, const ltc_scene *scene, const ltc_invert_view *views,
                                   uint32_t view_count, const ltc_light *light, const ltc_invert_config *cfg,
                                   const ltc_port *port, ltc_arena *scratch, ltc_error *err)
{
    ltc_status st;
    ltc_arena_mark mark;
    ltc_arena gb_arena;
    ltc_light_mesh soup;
    uint8_t *flag;
    uint32_t v, w, h;
    uint64_t points = 0, full = 0, bg = 0, masked = 0;
    unsigned workers = ltc_port_workers(port);
    if (!plan || !scene || !scratch)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert plan: NULL argument");
    memset(plan, 0, sizeof *plan);
    if ((st = ltc_invert_config_validate(cfg, err)) != LTC_OK || (st = check_views(views, view_count, err)) != LTC_OK ||
        (st = check_light(light, err)) != LTC_OK)
        return st;
    if (!scene->mesh)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert plan: the scene has no mesh");
    if ((st = resolve_domain(cfg, scene->mesh, plan, err)) != LTC_OK)
        return st;
    w = views[0].camera->width;
    h = views[0].camera->height;
    mark = ltc_arena_save(scratch);
    st = ltc_arena_split(scratch, ltc_light_mesh_bytes(light->triangle_count), &gb_arena);
    if (st == LTC_OK)
        st = ltc_light_mesh_alloc(&soup, light->triangle_count, light->model, &gb_arena, err);
    if (st == LTC_OK) {
        soup_geometry(light, &soup);
        plan->locator_bytes = ltc_light_locator_bytes(&soup);
        st = ltc_arena_split(scratch, ltc_gbuffer_bytes(w, h, workers), &gb_arena);
    }
    if (st == LTC_OK)
        st = ltc_arena_alloc(scratch, (size_t)w * h, 0, (void **)&flag);
    if (st != LTC_OK) {
        ltc_arena_rewind(scratch, mark);
        return ltc_error_set(err, st, "invert plan: %zu scratch bytes needed",
                             ltc_invert_plan_bytes(w, h, light->triangle_count, workers));
    }
    for (v = 0; v < view_count; v++) {
        ltc_gbuffer gb;
        uint32_t p, view_points = 0;
        const ltc_image *img = views[v].image;
        ltc_arena_reset(&gb_arena);
        if ((st = ltc_gbuffer_render(&gb, scene, views[v].camera, cfg->supersample, port, &gb_arena, err)) != LTC_OK) {
            ltc_arena_rewind(scratch, mark);
            return prefix_error(err, st, "view", (unsigned)v, "G-buffer");
        }
        mark_points(&gb, flag);
        for (p = 0; p < w * h; p++) {
            const float *px = img->data + (size_t)p * img->channels;
            if (!finite_rgb(px)) {
                masked++;
                continue;
            }
            if (flag[p]) {
                points++;
                view_points++;
                if (gb.coverage[p] >= 1.0f)
                    full++;
            } else
                bg++;
        }
        if (view_points == 0)
            plan->empty_views++;
    }
    ltc_arena_rewind(scratch, mark);
    if (points == 0)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert: no view sees the mesh (check the cameras and the mesh's frame)");
    if (points > UINT32_MAX / 2u || bg > UINT32_MAX / 2u)
        return ltc_error_set(err, LTC_ERR_LIMIT, "invert: more than 2^31 points or background pixels");
    if (plan->locator_bytes == SIZE_MAX)
        return ltc_error_set(err, LTC_ERR_LIMIT, "invert: the light's locator is too large");
    plan->view_count = view_count;
    plan->width = w;
    plan->height = h;
    plan->point_count = (uint32_t)points;
    plan->full_points = (uint32_t)full;
    plan->background_count = (uint32_t)bg;
    plan->masked_pixels = (uint32_t)(masked > UINT32_MAX ? UINT32_MAX : masked);
    plan->light_vertices = light->vertex_count;
    plan->light_triangles = light->triangle_count;
    plan->visibility_bytes = cfg->shadows ? (size_t)points * light->triangle_count : 0u;
    return LTC_OK;
}

/* ---- memory layout ---------------------------------------------------------------------------------- */

/* the persistent arrays in allocation order; `inv` NULL: sizes only */
typedef struct slot {
    void **ptr;
    size_t count, size;
} slot;

#define MAX_SLOTS 64

static size_t worker_scratch_bytes(uint32_t triangles)
{
    size_t off = 0;
    int k;
    for (k = 0; k < 4; k++)
        off = ltc_arena_next(off, (size_t)triangles * sizeof(float), 0);
    return off;
}

static uint32_t light_rows_of(const ltc_invert_plan *plan, const ltc_invert_config *cfg)
{
    return cfg->light_rows < plan->full_points ? cfg->light_rows : plan->full_points;
}

/* scratch of the phases (each resets the scratch arena): init (G-buffer, flags, visibility of one view),
 * passes (one scratch per worker), light step (rows and normal matrices) */
static size_t scratch_bytes(const ltc_invert_plan *plan, const ltc_invert_config *cfg, unsigned workers)
{
    size_t init = 0, pass = 0, light = 0, V = plan->light_vertices, T = plan->light_triangles, rows, w;
    size_t ws = worker_scratch_bytes(plan->light_triangles);
    init = ltc_arena_next(init, ltc_gbuffer_bytes(plan->width, plan->height, workers), LTC_ARENA_BASE_ALIGN);
    init = ltc_arena_next(init, (size_t)plan->width * plan->height, 0);
    if (cfg->shadows)
        init = ltc_arena_next(init, ltc_visibility_bytes(plan->width * plan->height, plan->light_triangles, workers),
                              LTC_ARENA_BASE_ALIGN);
    pass = ltc_arena_next(pass, (size_t)workers * sizeof(ltc_arena), 0);
    for (w = 0; w < workers; w++)
        pass = ltc_arena_next(pass, ws, LTC_ARENA_BASE_ALIGN);
    pass = ltc_arena_next(pass, ltc_partition_count(plan->point_count, POINT_GRAIN) * sizeof(ltc_status), 0);
    rows = light_rows_of(plan, cfg);
    light = pass; /* the rows are computed by a pass */
    light = ltc_arena_next(light, rows * V * 2u * sizeof(float), 0);      /* diffuse and specular rows */
    light = ltc_arena_next(light, rows * 7u * sizeof(float), 0);          /* weight, alpha[3], beta[3] */
    light = ltc_arena_next(light, rows * sizeof(uint32_t), 0);            /* the rows' points */
    light = ltc_arena_next(light, (size_t)plan->full_points * sizeof(uint32_t), 0); /* the draw */
    light = ltc_arena_next(light, 3u * V * V * sizeof(double), 0);        /* normal matrices */
    light = ltc_arena_next(light, 3u * V * sizeof(double), 0);            /* right-hand sides */
    light = ltc_arena_next(light, 3u * V * sizeof(double), 0);            /* gradients */
    (void)T;
    if (plan->domain == LTC_INVERT_DOMAIN_VERTEX) /* the vertices sorted by position (the welded pairs) */
        init = init > (size_t)plan->texel_count * sizeof(uint32_t) ? init : (size_t)plan->texel_count * sizeof(uint32_t);
    return init > light ? init : light;
}

static int layout(ltc_invert *inv, const ltc_invert_plan *plan, const ltc_invert_config *cfg, slot *s)
{
    int n = 0, k;
    size_t P = plan->point_count, B = plan->background_count, T = plan->light_triangles, V = plan->light_vertices;
    size_t X = plan->texel_count;
#define SLOT(p, c, z)                                                                                               \
    do {                                                                                                            \
        s[n].ptr = (void **)(p);                                                                                    \
        s[n].count = (c);                                                                                           \
        s[n].size = (z);                                                                                            \
        n++;                                                                                                        \
    } while (0)
    ltc_invert dummy, *d = inv ? inv : &dummy;
    SLOT(&d->basis, T * 12u, sizeof(float));
    SLOT(&d->edges, T * 6u, sizeof(uint32_t));
    for (k = 0; k < 3; k++) {
        SLOT(&d->normal[k], P, sizeof(float));
        SLOT(&d->view[k], P, sizeof(float));
        SLOT(&d->target[k], P, sizeof(float));
        SLOT(&d->background[k], P, sizeof(float));
    }
    SLOT(&d->coverage, P, sizeof(float));
    SLOT(&d->weight, P, sizeof(float));
    SLOT(&d->texel, P * 4u, sizeof(uint32_t));
    SLOT(&d->texel_weight, P * 4u, sizeof(float));
    SLOT(&d->point_view, P, sizeof(uint32_t));
    SLOT(&d->full_index, plan->full_points, sizeof(uint32_t));
    SLOT(&d->pt_bg_vertex, P * 3u, sizeof(uint32_t));
    SLOT(&d->pt_bg_weight, P * 3u, sizeof(float));
    if (cfg->shadows)
        SLOT(&d->visibility, P * T, 1u);
    SLOT(&d->diffuse, P * 3u, sizeof(float));
    SLOT(&d->knot_r, P, sizeof(float));
    SLOT(&d->knot_delta, P, sizeof(float));
    SLOT(&d->knot_spec, P * 9u, sizeof(float));
    SLOT(&d->knot_fresnel, P * 6u, sizeof(float));
    SLOT(&d->bg_vertex, B * 3u, sizeof(uint32_t));
    SLOT(&d->bg_weight, B * 3u, sizeof(float));
    SLOT(&d->bg_target, B * 3u, sizeof(float));
    SLOT(&d->bg_direction, B * 3u, sizeof(float));
    SLOT(&d->bg_loss_weight, B, sizeof(float));
    for (k = 0; k < LTC_INVERT_CHANNELS; k++) {
        SLOT(&d->texels[k], X, sizeof(float));
        SLOT(&d->adam_m[k], X, sizeof(float));
        SLOT(&d->adam_v[k], X, sizeof(float));
        SLOT(&d->grad[k], X, sizeof(float));
        SLOT(&d->hess[k], X, sizeof(float));
    }
    SLOT(&d->rough0, X, sizeof(float));
    if (plan->domain == LTC_INVERT_DOMAIN_VERTEX)
        SLOT(&d->pairs, (size_t)plan->pair_capacity * 2u, sizeof(uint32_t));
    SLOT(&d->texel_seen, X, sizeof(float));
    SLOT(&d->point_grad, P * LTC_INVERT_CHANNELS, sizeof(float));
    SLOT(&d->point_hess, P * LTC_INVERT_CHANNELS, sizeof(float));
    SLOT(&d->point_loss, P * 2u, sizeof(float));
#undef SLOT
    (void)V;
    return n;
}

size_t ltc_invert_bytes(const ltc_invert_plan *plan, const ltc_invert_config *cfg, unsigned workers)
{
    slot s[MAX_SLOTS];
    size_t off = 0, loc, soup;
    int n, i;
    if (!plan || !cfg || plan->light_triangles == 0 || workers == 0)
        return SIZE_MAX;
    n = layout(NULL, plan, cfg, s);
    soup = ltc_light_mesh_bytes(plan->light_triangles);
    loc = plan->locator_bytes;
    off = ltc_arena_next(off, soup, LTC_ARENA_BASE_ALIGN);
    off = ltc_arena_next(off, loc, LTC_ARENA_BASE_ALIGN);
    for (i = 0; i < n; i++) {
        if (s[i].size && s[i].count > SIZE_MAX / s[i].size)
            return SIZE_MAX;
        off = ltc_arena_next(off, s[i].count * s[i].size, 0);
    }
    return ltc_arena_next(off, scratch_bytes(plan, cfg, workers), LTC_ARENA_BASE_ALIGN);
}

/* ---- passes over the points --------------------------------------------------------------------------- */

/* The shading frame of point p and its incidence angle; 0 when the point is seen from below its surface (it has
 * no lobe). */
static int point_frame(const ltc_invert *inv, size_t p, float frame[9], float *theta)
{
    float n[3], v[3], cosv;
    int k;
    for (k = 0; k < 3; k++) {
        n[k] = inv->normal[k][p];
        v[k] = inv->view[k][p];
    }
    cosv = ltc__dot3(n, v);
    *theta = 0.0f;
    if (!(cosv > 0.0f))
        return 0;
    if (cosv > 1.0f)
        cosv = 1.0f;
    if (ltc_shading_frame(n, v, frame, NULL) != LTC_OK)
        return 0;
    *theta = acosf(cosv);
    return 1;
}

/* lobe i of a batch of mapper outputs, in the world frame of `frame` (amplitude 1: the Fresnel terms weigh it) */
static ltc_status lobe_of(const ltc_lobe_params_soa *o, size_t i, const float frame[9], ltc_lobe *lobe)
{
    ltc_status st = ltc_lobe_from_params(lobe, o->theta_t[i], 1.0f, o->m11[i], o->m22[i], o->m31[i], NULL);
    if (st == LTC_OK)
        ltc_lobe_to_world(lobe, frame, lobe);
    return st;
}

/* the diffuse lobe in the world frame */
static void diffuse_lobe(const float frame[9], ltc_lobe *lobe)
{
    ltc_lobe_identity(lobe);
    ltc_lobe_to_world(lobe, frame, lobe);
}

/* mapper outputs for up to BATCH_STATES states, on the stack of a task */
#define BATCH_STATES (POINT_GRAIN * LTC_INVERT_KNOTS)
typedef struct lobe_batch {
    float theta[BATCH_STATES], rough[BATCH_STATES];
    float a[7][BATCH_STATES];
    ltc_lobe_params_soa soa;
} lobe_batch;

static ltc_status lobe_batch_eval(const ltc_invert *inv, lobe_batch *b, size_t n)
{
    b->soa.theta_t = b->a[0];
    b->soa.amplitude = b->a[1];
    b->soa.m11 = b->a[2];
    b->soa.m22 = b->a[3];
    b->soa.m31 = b->a[4];
    b->soa.fresnel_a = b->a[5];
    b->soa.fresnel_b = b->a[6];
    return ltc_mapper_eval_batch(inv->mapper, n, b->theta, b->rough, &b->soa, NULL, NULL);
}

/* one worker's arrays for the integrals of one lobe against every light triangle */
typedef struct lobe_arrays {
    float *e, *px, *py, *pz;
} lobe_arrays;

static ltc_status integrate_lobe(const ltc_invert *inv, const ltc_lobe *lobe, const lobe_arrays *a)
{
    ltc_tri_soa tris;
    int k;
    for (k = 0; k < 9; k++)
        tris.v[k] = inv->soup.vertex[k];
    return ltc_integrate_batch(inv->backend, lobe, &tris, inv->soup.triangle_count, 0u, a->e, a->px, a->py, a->pz,
                               NULL);
}

static void sum_radiance(const ltc_invert *inv, const uint8_t *vis, const lobe_arrays *a, float out[3])
{
    ltc__shade_accumulate(&inv->soup, vis, a->e, a->px, a->py, a->pz, out);
}

/* row[v] += visibility x (basis constant_k e + basis slope_k . phi) for every vertex v = triangle's vertex k */
static void scatter_row(const ltc_invert *inv, const uint8_t *vis, const lobe_arrays *a, float *row)
{
    const uint32_t *tri = inv->light->triangles;
    size_t i;
    int k;
    memset(row, 0, (size_t)inv->plan.light_vertices * sizeof(float));
    for (i = 0; i < inv->soup.triangle_count; i++) {
        const float *b = inv->basis + i * 12u;
        float w = vis ? (float)vis[i] * (1.0f / 255.0f) : 1.0f;
        if (vis && vis[i] == 0)
            continue;
        for (k = 0; k < 3; k++)
            row[tri[3u * i + (size_t)k]] += w * (b[k] * a->e[i] + b[3 + k] * a->px[i] + b[6 + k] * a->py[i] + b[9 + k] * a->pz[i]);
    }
}

static const uint8_t *point_vis(const ltc_invert *inv, size_t p)
{
    return inv->visibility ? inv->visibility + p * inv->plan.light_triangles : NULL;
}

typedef struct pass_job {
    ltc_invert *inv;
    ltc_arena *scratch;       /* one per worker */
    ltc_status *status;       /* one per task */
    size_t count;             /* items */
    /* light step rows */
    const uint32_t *row_point;
    float *rows;              /* 2 x V per row: diffuse then specular */
    float *row_coef;          /* 7 per row: weight, alpha[3], beta[3] */
} pass_job;

static ltc_status worker_arrays(ltc_arena *a, size_t n, lobe_arrays *out)
{
    ltc_status st;
    ltc_arena_reset(a);
    if ((st = ltc_arena_alloc_array(a, n, sizeof(float), 0, (void **)&out->e)) != LTC_OK ||
        (st = ltc_arena_alloc_array(a, n, sizeof(float), 0, (void **)&out->px)) != LTC_OK ||
        (st = ltc_arena_alloc_array(a, n, sizeof(float), 0, (void **)&out->py)) != LTC_OK)
        return st;
    return ltc_arena_alloc_array(a, n, sizeof(float), 0, (void **)&out->pz);
}

/* the roughness of point p from the texels */
static float point_roughness(const ltc_invert *inv, const float *tex, size_t p)
{
    const uint32_t *t = inv->texel + 4u * p;
    const float *w = inv->texel_weight + 4u * p;
    return w[0] * tex[t[0]] + w[1] * tex[t[1]] + w[2] * tex[t[2]] + w[3] * tex[t[3]];
}

/* the knots of point p: its middle knot and spacing, from the trust region's centre */
static void point_knots(const ltc_invert *inv, size_t p, float delta, float *mid)
{
    float r = point_roughness(inv, inv->rough0, p);
    *mid = clampf(r, LTC_INVERT_ROUGHNESS_MIN + delta, 1.0f - delta);
}

static float trust_delta(const ltc_invert *inv)
{
    uint32_t o = inv->light_steps ? inv->light_steps - 1u : 0u;
    float d = inv->cfg.trust_radius;
    for (; o > 0 && d > 0.01f; o--)
        d *= 0.5f;
    if (d > 0.5f * (1.0f - LTC_INVERT_ROUGHNESS_MIN))
        d = 0.5f * (1.0f - LTC_INVERT_ROUGHNESS_MIN);
    return d;
}

static void table_task(void *arg, size_t task, unsigned worker)
{
    pass_job *j = (pass_job *)arg;
    ltc_invert *inv = j->inv;
    lobe_arrays a;
    lobe_batch lb;
    float frames[POINT_GRAIN][9], delta = trust_delta(inv);
    int above[POINT_GRAIN];
    size_t b, e, p, i;
    int k;
    ltc_status st = worker_arrays(&j->scratch[worker], inv->plan.light_triangles, &a);
    ltc_partition_range(j->count, POINT_GRAIN, task, &b, &e);
    for (p = b; p < e; p++) {
        float mid, theta;
        i = p - b;
        point_knots(inv, p, delta, &mid);
        inv->knot_r[p] = mid;
        inv->knot_delta[p] = delta;
        above[i] = point_frame(inv, p, frames[i], &theta);
        for (k = 0; k < LTC_INVERT_KNOTS; k++) {
            lb.theta[LTC_INVERT_KNOTS * i + (size_t)k] = theta;
            lb.rough[LTC_INVERT_KNOTS * i + (size_t)k] = mid + (float)(k - 1) * delta;
        }
    }
    if (st == LTC_OK && e > b)
        st = lobe_batch_eval(inv, &lb, LTC_INVERT_KNOTS * (e - b));
    for (p = b; p < e && st == LTC_OK; p++) {
        ltc_lobe lobe;
        i = p - b;
        if (!above[i]) {
            memset(inv->diffuse + 3u * p, 0, 3u * sizeof(float));
            memset(inv->knot_spec + 9u * p, 0, 9u * sizeof(float));
            memset(inv->knot_fresnel + 6u * p, 0, 6u * sizeof(float));
            continue;
        }
        diffuse_lobe(frames[i], &lobe);
        if ((st = integrate_lobe(inv, &lobe, &a)) != LTC_OK)
            break;
        sum_radiance(inv, point_vis(inv, p), &a, inv->diffuse + 3u * p);
        for (k = 0; k < LTC_INVERT_KNOTS && st == LTC_OK; k++) {
            size_t q = LTC_INVERT_KNOTS * i + (size_t)k;
            if ((st = lobe_of(&lb.soa, q, frames[i], &lobe)) != LTC_OK || (st = integrate_lobe(inv, &lobe, &a)) != LTC_OK)
                break;
            sum_radiance(inv, point_vis(inv, p), &a, inv->knot_spec + 9u * p + 3u * (size_t)k);
            inv->knot_fresnel[6u * p + 2u * (size_t)k] = lb.soa.fresnel_a[q];
            inv->knot_fresnel[6u * p + 2u * (size_t)k + 1u] = lb.soa.fresnel_b[q];
        }
    }
    j->status[task] = st;
}

/* the material of point p */
static void point_material(const ltc_invert *inv, size_t p, float base[3], float *r, float *m)
{
    int k;
    for (k = 0; k < 3; k++)
        base[k] = point_roughness(inv, inv->texels[k], p);
    *r = point_roughness(inv, inv->texels[3], p);
    *m = point_roughness(inv, inv->texels[4], p);
}

/* the light step's two rows of each drawn point (diffuse and specular radiance per unit vertex radiance) and its
 * coefficients: weight, alpha_c = (1 - m) b_c, beta_c = F0_c fresnel_a + (1 - F0_c) fresnel_b */
static void row_task(void *arg, size_t task, unsigned worker)
{
    pass_job *j = (pass_job *)arg;
    ltc_invert *inv = j->inv;
    const size_t V = inv->plan.light_vertices;
    lobe_arrays a;
    lobe_batch lb;
    float frames[POINT_GRAIN][9], base[POINT_GRAIN][3], metal[POINT_GRAIN];
    int above[POINT_GRAIN];
    size_t b, e, r, i;
    int c;
    ltc_status st = worker_arrays(&j->scratch[worker], inv->plan.light_triangles, &a);
    ltc_partition_range(j->count, POINT_GRAIN, task, &b, &e);
    for (r = b; r < e; r++) {
        size_t p = j->row_point[r];
        i = r - b;
        point_material(inv, p, base[i], &lb.rough[i], &metal[i]);
        above[i] = point_frame(inv, p, frames[i], &lb.theta[i]);
    }
    if (st == LTC_OK && e > b)
        st = lobe_batch_eval(inv, &lb, e - b);
    for (r = b; r < e && st == LTC_OK; r++) {
        size_t p = j->row_point[r];
        float *rd = j->rows + 2u * V * r, *rs = rd + V, *cf = j->row_coef + 7u * r, m;
        ltc_lobe lobe;
        i = r - b;
        m = metal[i];
        cf[0] = inv->weight[p];
        if (!above[i]) {
            memset(rd, 0, 2u * V * sizeof(float));
            memset(cf + 1, 0, 6u * sizeof(float));
            continue;
        }
        diffuse_lobe(frames[i], &lobe);
        if ((st = integrate_lobe(inv, &lobe, &a)) != LTC_OK)
            break;
        scatter_row(inv, point_vis(inv, p), &a, rd);
        if ((st = lobe_of(&lb.soa, i, frames[i], &lobe)) != LTC_OK || (st = integrate_lobe(inv, &lobe, &a)) != LTC_OK)
            break;
        scatter_row(inv, point_vis(inv, p), &a, rs);
        {
            ltc_surface mat;
            for (c = 0; c < 3; c++)
                mat.base_color[c] = base[i][c];
            mat.roughness = lb.rough[i];
            mat.metallic = m;
            ltc_brdf_weights(&mat, lb.soa.fresnel_a[i], lb.soa.fresnel_b[i], cf + 1, cf + 4);
        }
    }
    j->status[task] = st;
}

/* carve the pass's worker scratches and task statuses from inv->scratch (sized for every point: the same
 * bytes for every pass) */
static ltc_status pass_setup(ltc_invert *inv, pass_job *job, ltc_error *err)
{
    unsigned workers = ltc_port_workers(inv->port), w;
    size_t tasks = ltc_partition_count(inv->plan.point_count, POINT_GRAIN);
    ltc_status st;
    memset(job, 0, sizeof *job);
    job->inv = inv;
    st = ltc_arena_alloc_array(&inv->scratch, workers, sizeof(ltc_arena), 0, (void **)&job->scratch);
    for (w = 0; st == LTC_OK && w < workers; w++)
        st = ltc_arena_split(&inv->scratch, worker_scratch_bytes(inv->plan.light_triangles), &job->scratch[w]);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(&inv->scratch, tasks, sizeof(ltc_status), 0, (void **)&job->status);
    if (st != LTC_OK)
        return ltc_error_set(err, st, "invert: scratch too small (internal sizing error)");
    return LTC_OK;
}

static ltc_status pass_run(ltc_invert *inv, pass_job *job, size_t count, ltc_task_fn fn, ltc_error *err)
{
    size_t tasks = ltc_partition_count(count, POINT_GRAIN), t;
    ltc_status st;
    job->count = count;
    if (count == 0)
        return LTC_OK;
    if ((st = ltc_port_run(inv->port, tasks, fn, job)) != LTC_OK)
        return ltc_error_set(err, st, "invert: the port failed to run %zu tasks", tasks);
    for (t = 0; t < tasks; t++)
        if (job->status[t] != LTC_OK)
            return ltc_error_set(err, job->status[t], "invert: a point of %zu..%zu: %s", t * POINT_GRAIN,
                                 t * POINT_GRAIN + POINT_GRAIN - 1u, ltc_status_str(job->status[t]));
    return LTC_OK;
}

/* ---- init --------------------------------------------------------------------------------------------- */

/* the light's edges (each shared edge once: from the triangle that lists it as (a, b) with a < b) */
/* the vertex domain's footprint of a point: its triangle's vertices and barycentric weights (the fourth entry
 * repeats the first with weight 0) */
static void vertex_footprint(const ltc_mesh *mesh, uint32_t tri, float b1, float b2, uint32_t texel[4],
                             float weight[4])
{
    int c;
    for (c = 0; c < 3; c++)
        texel[c] = mesh->indices[3u * (size_t)tri + (unsigned)c];
    texel[3] = texel[0];
    weight[0] = 1.0f - b1 - b2;
    weight[1] = b1;
    weight[2] = b2;
    weight[3] = 0.0f;
}

/* vertex order by position (x, then y, then z), ties by index: a total order, so the sort is deterministic */
static int vertex_before(const float *pos, uint32_t a, uint32_t b)
{
    const float *p = pos + 3u * (size_t)a, *q = pos + 3u * (size_t)b;
    int k;
    for (k = 0; k < 3; k++)
        if (p[k] != q[k])
            return p[k] < q[k];
    return a < b;
}

static void sift_down(const float *pos, uint32_t *o, size_t root, size_t n)
{
    for (;;) {
        size_t child = 2u * root + 1u;
        uint32_t t;
        if (child >= n)
            return;
        if (child + 1u < n && vertex_before(pos, o[child], o[child + 1u]))
            child++;
        if (!vertex_before(pos, o[root], o[child]))
            return;
        t = o[root], o[root] = o[child], o[child] = t;
        root = child;
    }
}

/* The vertex domain's smoothness pairs: each triangle's three edges (an edge two triangles share counts twice,
 * a degenerate one not at all) and, for vertices at the same position (a seam or a split normal), a chain
 * through them, so the regulariser joins what the mesh's topology splits. `order` is scratch of one index per
 * vertex (heapsorted by position). */
static uint32_t vertex_pairs(const ltc_mesh *mesh, uint32_t *pairs, uint32_t *order)
{
    const uint32_t V = mesh->vertex_count, T = mesh->index_count / 3u;
    uint32_t n = 0, t, i;
    size_t k;
    for (t = 0; t < T; t++) {
        const uint32_t *v = mesh->indices + 3u * (size_t)t;
        int c;
        for (c = 0; c < 3; c++) {
            uint32_t a = v[c], b = v[(c + 1) % 3];
            if (a == b)
                continue;
            pairs[2u * n] = a < b ? a : b;
            pairs[2u * n + 1u] = a < b ? b : a;
            n++;
        }
    }
    for (i = 0; i < V; i++)
        order[i] = i;
    for (k = V / 2u; k-- > 0;)
        sift_down(mesh->positions, order, k, V);
    for (k = V; k-- > 1;) {
        uint32_t x = order[0];
        order[0] = order[k], order[k] = x;
        sift_down(mesh->positions, order, 0, k);
    }
    for (i = 1; i < V; i++) {
        const float *p = mesh->positions + 3u * (size_t)order[i - 1u], *q = mesh->positions + 3u * (size_t)order[i];
        if (p[0] == q[0] && p[1] == q[1] && p[2] == q[2]) {
            pairs[2u * n] = order[i - 1u];
            pairs[2u * n + 1u] = order[i];
            n++;
        }
    }
    return n;
}

static uint32_t light_edges(const ltc_light *light, uint32_t *edges)
{
    uint32_t t, n = 0;
    int k;
    for (t = 0; t < light->triangle_count; t++)
        for (k = 0; k < 3; k++) {
            uint32_t a = light->triangles[3u * t + (uint32_t)k], b = light->triangles[3u * t + (uint32_t)((k + 1) % 3)];
            if (a < b) {
                edges[2u * n] = a;
                edges[2u * n + 1u] = b;
                n++;
            }
        }
    return n;
}

/* rebuild the soup's coefficients from the light's radiance and the background of the partial points */
static ltc_status light_changed(ltc_invert *inv, ltc_error *err)
{
    ltc_status st;
    size_t p;
    int c, k;
    if ((st = ltc_light_to_mesh(inv->light, &inv->soup, inv->plan.light_triangles, err)) != LTC_OK)
        return st;
    for (p = 0; p < inv->plan.point_count; p++)
        for (c = 0; c < 3; c++) {
            float s = 0.0f;
            for (k = 0; k < 3; k++)
                s += inv->pt_bg_weight[3u * p + (size_t)k] * inv->light->radiance[3u * inv->pt_bg_vertex[3u * p + (size_t)k] + (size_t)c];
            inv->background[c][p] = s;
        }
    inv->tables_valid = 0;
    return LTC_OK;
}

ltc_status ltc_invert_init(ltc_invert *inv, const ltc_invert_plan *plan, const ltc_scene *scene,
                           const ltc_invert_view *views, uint32_t view_count, ltc_light *light,
                           const ltc_mapper *mapper, ltc_simd_backend backend, const ltc_invert_config *cfg,
                           const ltc_port *port, ltc_arena *arena, ltc_error *err)
{
    slot s[MAX_SLOTS];
    unsigned workers = ltc_port_workers(port);
    size_t need, P = 0, B = 0, F = 0, X, i;
    double sum_obj = 0.0, sum_bg = 0.0;
    ltc_arena_mark mark;
    ltc_status st;
    uint32_t v, t, w, h;
    int n, k;
    if (!inv || !plan || !scene || !light || !mapper || !arena)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert init: NULL argument");
    if ((st = ltc_invert_config_validate(cfg, err)) != LTC_OK || (st = check_views(views, view_count, err)) != LTC_OK ||
        (st = check_light(light, err)) != LTC_OK)
        return st;
    if (plan->view_count != view_count || plan->light_triangles != light->triangle_count ||
        plan->light_vertices != light->vertex_count || plan->width != views[0].camera->width ||
        plan->height != views[0].camera->height)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert init: the plan is of other views or another light");
    {
        ltc_invert_plan d;
        memset(&d, 0, sizeof d);
        if (!scene->mesh || (st = resolve_domain(cfg, scene->mesh, &d, err)) != LTC_OK)
            return scene->mesh ? st : ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert init: the scene has no mesh");
        if (d.domain != plan->domain || d.texel_count != plan->texel_count || d.pair_capacity != plan->pair_capacity)
            return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert init: the plan is of another mesh or material domain");
    }
    need = ltc_invert_bytes(plan, cfg, workers);
    if (ltc_arena_remaining(arena) < need)
        return ltc_error_set(err, LTC_ERR_NOMEM, "invert: the arena has %zu bytes free, %zu needed",
                             ltc_arena_remaining(arena), need);
    memset(inv, 0, sizeof *inv);
    inv->cfg = *cfg;
    inv->plan = *plan;
    inv->scene = scene;
    inv->mapper = mapper;
    inv->backend = backend;
    inv->port = port;
    inv->light = light;
    w = plan->width;
    h = plan->height;
    X = plan->texel_count;
    mark = ltc_arena_save(arena);
    /* the layout of ltc_invert_bytes, in its order */
    st = ltc_light_mesh_alloc(&inv->soup, plan->light_triangles, light->model, arena, err);
    for (i = 0; st == LTC_OK && i < 3u * light->vertex_count; i++)
        light->radiance[i] = 0.0f;
    if (st == LTC_OK)
        st = ltc_light_to_mesh(light, &inv->soup, plan->light_triangles, err);
    if (st == LTC_OK && ltc_light_locator_bytes(&inv->soup) != plan->locator_bytes)
        st = ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert init: the plan is of another light");
    if (st == LTC_OK)
        st = ltc_light_locator_build(&inv->locator, &inv->soup, arena, err);
    n = layout(inv, plan, cfg, s);
    for (k = 0; st == LTC_OK && k < n; k++)
        st = ltc_arena_alloc_array(arena, s[k].count, s[k].size, 0, s[k].ptr);
    if (st == LTC_OK)
        st = ltc_arena_split(arena, scratch_bytes(plan, cfg, workers), &inv->scratch);
    if (st != LTC_OK) {
        ltc_arena_rewind(arena, mark);
        return prefix_error(err, st, "init", ~0u, "arena");
    }
    for (t = 0; t < light->triangle_count; t++) {
        float b[4][3];
        if ((st = ltc_light_gradation_basis(light, t, b, err)) != LTC_OK) {
            ltc_arena_rewind(arena, mark);
            return st;
        }
        for (k = 0; k < 4; k++)
            memcpy(inv->basis + 12u * t + 3u * (uint32_t)k, b[k], 3u * sizeof(float));
    }
    inv->edge_count = light_edges(light, inv->edges);
    /* the views: points, their visibility, the background pixels */
    for (v = 0; v < view_count; v++) {
        const ltc_camera *cam = views[v].camera;
        const ltc_image *img = views[v].image;
        ltc_gbuffer gb;
        ltc_visibility vis;
        ltc_arena gba, visa;
        uint8_t *flag;
        uint32_t p, px;
        ltc_arena_reset(&inv->scratch);
        st = ltc_arena_split(&inv->scratch, ltc_gbuffer_bytes(w, h, workers), &gba);
        if (st == LTC_OK)
            st = ltc_arena_alloc(&inv->scratch, (size_t)w * h, 0, (void **)&flag);
        if (st == LTC_OK && cfg->shadows)
            st = ltc_arena_split(&inv->scratch, ltc_visibility_bytes(w * h, plan->light_triangles, workers), &visa);
        if (st == LTC_OK)
            st = ltc_gbuffer_render(&gb, scene, cam, cfg->supersample, port, &gba, err);
        if (st == LTC_OK && cfg->shadows)
            st = ltc_visibility_compute(&vis, scene, &gb, &inv->soup, cfg->shadow_rays, port, &visa, err);
        if (st != LTC_OK) {
            ltc_arena_rewind(arena, mark);
            return prefix_error(err, st, "view", (unsigned)v, "G-buffer or visibility");
        }
        mark_points(&gb, flag);
        for (p = 0; p < gb.point_count; p++) {
            uint32_t pix = gb.pixel[p];
            const float *y = img->data + (size_t)pix * img->channels;
            float o[3], d[3], cov = gb.coverage[pix];
            if (!(cov > 0.0f) || !finite_rgb(y))
                continue;
            if (P >= plan->point_count) {
                ltc_arena_rewind(arena, mark);
                return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert init: the plan is of other views");
            }
            for (k = 0; k < 3; k++) {
                inv->normal[k][P] = gb.normal[k][p];
                inv->view[k][P] = gb.view[k][p];
                inv->target[k][P] = y[k];
                sum_obj += y[k] > 0.0f ? (double)y[k] : 0.0;
            }
            inv->coverage[P] = cov;
            inv->point_view[P] = v;
            if (plan->domain == LTC_INVERT_DOMAIN_TEXTURE)
                ltc_texture_footprint(cfg->tex_res, cfg->tex_res, LTC_INVERT_WRAP_S, LTC_INVERT_WRAP_T, gb.uv[0][p],
                                      gb.uv[1][p], inv->texel + 4u * P, inv->texel_weight + 4u * P);
            else
                vertex_footprint(scene->mesh, gb.triangle[p], gb.barycentric[0][p], gb.barycentric[1][p],
                                 inv->texel + 4u * P, inv->texel_weight + 4u * P);
            ltc_camera_ray(cam, (float)(pix % w) + 0.5f, (float)(pix / w) + 0.5f, o, d);
            if (!background_weights(inv, d, inv->pt_bg_vertex + 3u * P, inv->pt_bg_weight + 3u * P)) {
                memset(inv->pt_bg_vertex + 3u * P, 0, 3u * sizeof(uint32_t));
                memset(inv->pt_bg_weight + 3u * P, 0, 3u * sizeof(float));
            }
            if (cov >= 1.0f && F < plan->full_points)
                inv->full_index[F++] = (uint32_t)P;
            if (cfg->shadows)
                memcpy(inv->visibility + P * plan->light_triangles, vis.fraction + (size_t)p * plan->light_triangles,
                       plan->light_triangles);
            P++;
        }
        for (px = 0; px < w * h; px++) {
            const float *y = img->data + (size_t)px * img->channels;
            float o[3], d[3];
            if (flag[px] || !finite_rgb(y))
                continue;
            if (B >= plan->background_count) {
                ltc_arena_rewind(arena, mark);
                return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert init: the plan is of other views");
            }
            ltc_camera_ray(cam, (float)(px % w) + 0.5f, (float)(px / w) + 0.5f, o, d);
            memcpy(inv->bg_direction + 3u * B, d, sizeof d);
            if (!background_weights(inv, d, inv->bg_vertex + 3u * B, inv->bg_weight + 3u * B)) {
                memset(inv->bg_vertex + 3u * B, 0, 3u * sizeof(uint32_t));
                memset(inv->bg_weight + 3u * B, 0, 3u * sizeof(float));
            }
            for (k = 0; k < 3; k++) {
                inv->bg_target[3u * B + (size_t)k] = y[k];
                sum_bg += y[k] > 0.0f ? (double)y[k] : 0.0;
            }
            B++;
        }
    }
    ltc_arena_reset(&inv->scratch);
    if (P != plan->point_count || B != plan->background_count || F != plan->full_points) {
        ltc_arena_rewind(arena, mark);
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert init: the plan is of other views");
    }
    /* the loss weights */
    inv->eps = (double)cfg->loss_epsilon * (sum_obj / (3.0 * (double)P));
    if (!(inv->eps > 0.0))
        inv->eps = (double)cfg->loss_epsilon;
    inv->bg_scale = B ? sum_bg / (3.0 * (double)B) : sum_obj / (3.0 * (double)P);
    if (!(inv->bg_scale > 0.0))
        inv->bg_scale = 1.0;
    for (i = 0; i < P; i++) {
        double m = 0.0;
        for (k = 0; k < 3; k++)
            m += inv->target[k][i] > 0.0f ? (double)inv->target[k][i] : 0.0;
        m = m / 3.0 + inv->eps;
        inv->weight[i] = (float)(1.0 / (m * m));
    }
    for (i = 0; i < B; i++) {
        double m = 0.0, e = (double)cfg->loss_epsilon * inv->bg_scale;
        for (k = 0; k < 3; k++)
            m += inv->bg_target[3u * i + (size_t)k] > 0.0f ? (double)inv->bg_target[3u * i + (size_t)k] : 0.0;
        m = m / 3.0 + e;
        inv->bg_loss_weight[i] = (float)(1.0 / (m * m));
    }
    if (plan->domain == LTC_INVERT_DOMAIN_VERTEX) {
        uint32_t *order;
        if ((st = ltc_arena_alloc_array(&inv->scratch, X, sizeof(uint32_t), 0, (void **)&order)) != LTC_OK) {
            ltc_arena_rewind(arena, mark);
            return prefix_error(err, st, "init", ~0u, "arena");
        }
        inv->pair_count = vertex_pairs(scene->mesh, inv->pairs, order);
        ltc_arena_reset(&inv->scratch);
    }
    /* the initial material */
    for (i = 0; i < X; i++) {
        for (k = 0; k < LTC_INVERT_CHANNELS; k++) {
            inv->texels[k][i] = k < 4 ? 0.5f : 0.0f;
            inv->adam_m[k][i] = inv->adam_v[k][i] = 0.0f;
        }
        inv->rough0[i] = 0.5f;
        inv->texel_seen[i] = 0.0f;
    }
    for (i = 0; i < P; i++)
        for (k = 0; k < 4; k++)
            inv->texel_seen[inv->texel[4u * i + (size_t)k]] += inv->texel_weight[4u * i + (size_t)k];
    for (i = 0; i < X; i++)
        inv->texels_seen += inv->texel_seen[i] >= LTC_INVERT_SEEN_WEIGHT;
    if ((st = light_changed(inv, err)) != LTC_OK) {
        ltc_arena_rewind(arena, mark);
        return st;
    }
    inv->last.total_steps = ltc_invert_total_steps(cfg);
    return LTC_OK;
}

/* ---- light step --------------------------------------------------------------------------------------- */

/* add w a a^T to the upper triangle of H (V x V, row-major) and w a y to g, for the nonzero entries of a */
static void rank_update(double *H, double *g, size_t V, const double *a, const uint32_t *nz, size_t nnz, double w,
                        double y)
{
    size_t i, j;
    for (i = 0; i < nnz; i++) {
        size_t r = nz[i];
        double wa = w * a[r];
        double *row = H + r * V;
        g[r] += wa * y;
        for (j = i; j < nnz; j++)
            row[nz[j]] += wa * a[nz[j]];
    }
}

/* the background term of the objective for the current light */
static double background_loss(const ltc_invert *inv)
{
    double s = 0.0;
    size_t b;
    int c, k;
    if (inv->plan.background_count == 0)
        return 0.0;
    for (b = 0; b < inv->plan.background_count; b++) {
        double e2 = 0.0;
        for (c = 0; c < 3; c++) {
            double pred = 0.0, d;
            for (k = 0; k < 3; k++)
                pred += (double)inv->bg_weight[3u * b + (size_t)k] *
                        (double)inv->light->radiance[3u * inv->bg_vertex[3u * b + (size_t)k] + (size_t)c];
            d = pred - (double)inv->bg_target[3u * b + (size_t)c];
            e2 += d * d;
        }
        s += (double)inv->bg_loss_weight[b] * e2;
    }
    return (double)inv->cfg.background_weight * s / (double)inv->plan.background_count;
}

static ltc_status light_step(ltc_invert *inv, ltc_error *err)
{
    const size_t V = inv->plan.light_vertices;
    const int use_objects = inv->light_steps > 0 || inv->material_given;
    const size_t R = use_objects ? light_rows_of(&inv->plan, &inv->cfg) : 0u;
    pass_job job;
    float *rows, *coef;
    uint32_t *row_pt, *draw, *nz;
    double *H, *g, *tmp, lap;
    size_t i, j, r, F = inv->plan.full_points;
    unsigned sweep;
    ltc_status st;
    int c, k;
    ltc_arena_reset(&inv->scratch);
    if ((st = pass_setup(inv, &job, err)) != LTC_OK)
        return st;
    st = ltc_arena_alloc_array(&inv->scratch, R * V * 2u, sizeof(float), 0, (void **)&rows);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(&inv->scratch, R * 7u, sizeof(float), 0, (void **)&coef);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(&inv->scratch, R, sizeof(uint32_t), 0, (void **)&row_pt);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(&inv->scratch, F, sizeof(uint32_t), 0, (void **)&draw);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(&inv->scratch, 3u * V * V, sizeof(double), 0, (void **)&H);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(&inv->scratch, 3u * V, sizeof(double), 0, (void **)&g);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(&inv->scratch, 3u * V, sizeof(double), 0, (void **)&tmp);
    if (st != LTC_OK)
        return ltc_error_set(err, st, "invert: light step scratch (internal sizing error)");
    /* the object rows: R coverage-1 points drawn without replacement (partial Fisher-Yates, seeded by the
     * seed and the light step) */
    if (R) {
        uint64_t rng = inv->cfg.seed * 0x9E3779B97F4A7C15ull + inv->light_steps;
        memcpy(draw, inv->full_index, F * sizeof(uint32_t));
        for (r = 0; r < R; r++) {
            size_t pick = r + (size_t)(ltc__splitmix64(&rng) % (uint64_t)(F - r));
            uint32_t tswap = draw[r];
            draw[r] = draw[pick];
            draw[pick] = tswap;
            row_pt[r] = draw[r];
        }
        job.row_point = row_pt;
        job.rows = rows;
        job.row_coef = coef;
        if ((st = pass_run(inv, &job, R, row_task, err)) != LTC_OK)
            return st;
    }
    /* the normal equations per channel (upper triangles; `draw` is reused for the nonzero indices) */
    memset(H, 0, 3u * V * V * sizeof(double));
    memset(g, 0, 3u * V * sizeof(double));
    nz = draw;
    for (r = 0; r < R; r++) {
        const float *rd = rows + 2u * V * r, *rs = rd + V, *cf = coef + 7u * r;
        size_t nnz = 0;
        uint32_t p = row_pt[r];
        for (i = 0; i < V; i++)
            if (rd[i] != 0.0f || rs[i] != 0.0f)
                nz[nnz++] = (uint32_t)i;
        for (c = 0; c < 3; c++) {
            for (i = 0; i < nnz; i++)
                tmp[nz[i]] = (double)cf[1 + c] * (double)rd[nz[i]] + (double)cf[4 + c] * (double)rs[nz[i]];
            rank_update(H + (size_t)c * V * V, g + (size_t)c * V, V, tmp, nz, nnz, (double)cf[0] / (double)R,
                        (double)inv->target[c][p]);
        }
    }
    for (r = 0; r < inv->plan.background_count; r++) {
        double ww = (double)inv->cfg.background_weight * (double)inv->bg_loss_weight[r] / (double)inv->plan.background_count;
        const uint32_t *bv = inv->bg_vertex + 3u * r;
        const float *bw = inv->bg_weight + 3u * r;
        for (c = 0; c < 3; c++) {
            double *Hc = H + (size_t)c * V * V;
            for (k = 0; k < 3; k++) {
                int l;
                g[(size_t)c * V + bv[k]] += ww * (double)bw[k] * (double)inv->bg_target[3u * r + (size_t)c];
                for (l = 0; l < 3; l++) /* the vertices of a triangle are distinct: one term per entry */
                    if (bv[l] >= bv[k])
                        Hc[(size_t)bv[k] * V + bv[l]] += ww * (double)bw[k] * (double)bw[l];
            }
        }
    }
    lap = inv->edge_count ? (double)inv->cfg.light_smoothness / (inv->bg_scale * inv->bg_scale * (double)inv->edge_count) : 0.0;
    for (c = 0; c < 3; c++) {
        double *Hc = H + (size_t)c * V * V;
        for (i = 0; i < inv->edge_count; i++) {
            size_t a = inv->edges[2u * i], b = inv->edges[2u * i + 1u];
            Hc[a * V + a] += lap;
            Hc[b * V + b] += lap;
            Hc[(a < b ? a : b) * V + (a < b ? b : a)] -= lap;
        }
        for (i = 0; i < V; i++) /* mirror the upper triangle */
            for (j = i + 1; j < V; j++)
                Hc[j * V + i] = Hc[i * V + j];
    }
    /* non-negative least squares by projected coordinate descent from the current radiance: the gradient
     * G = H x - g is kept up to date column by column */
    for (c = 0; c < 3; c++) {
        double *Hc = H + (size_t)c * V * V, *gc = g + (size_t)c * V, *G = tmp + (size_t)c * V, xmax = 0.0;
        float *rad = inv->light->radiance;
        for (i = 0; i < V; i++) {
            double s = -gc[i];
            for (j = 0; j < V; j++)
                s += Hc[i * V + j] * (double)rad[3u * j + (size_t)c];
            G[i] = s;
        }
        for (sweep = 0; sweep < LIGHT_SWEEPS; sweep++) {
            double moved = 0.0;
            for (i = 0; i < V; i++) {
                double hii = Hc[i * V + i], x = (double)rad[3u * i + (size_t)c], xn, dx;
                if (!(hii > 0.0))
                    continue;
                xn = x - G[i] / hii;
                if (xn < 0.0)
                    xn = 0.0;
                dx = (double)(float)xn - x;
                if (dx == 0.0)
                    continue;
                rad[3u * i + (size_t)c] = (float)xn;
                for (j = 0; j < V; j++)
                    G[j] += dx * Hc[i * V + j];
                if (fabs(dx) > moved)
                    moved = fabs(dx);
                if (xn > xmax)
                    xmax = xn;
            }
            if (moved <= 1e-6 * xmax)
                break;
        }
    }
    inv->light_steps++;
    inv->background_loss = background_loss(inv);
    ltc_arena_reset(&inv->scratch);
    return light_changed(inv, err);
}

/* ---- material steps ----------------------------------------------------------------------------------- */

static ltc_status tables(ltc_invert *inv, ltc_error *err)
{
    pass_job job;
    ltc_status st;
    ltc_arena_reset(&inv->scratch);
    if ((st = pass_setup(inv, &job, err)) == LTC_OK)
        st = pass_run(inv, &job, inv->plan.point_count, table_task, err);
    ltc_arena_reset(&inv->scratch);
    if (st == LTC_OK)
        inv->tables_valid = 1;
    return st;
}

/* the quadratic through the knots f(-1), f(0), f(1) at t, and its derivative in t */
static void quadratic(float fm, float f0, float fp, float t, float *f, float *df)
{
    float a = 0.5f * (fp - fm), b = 0.5f * (fp - 2.0f * f0 + fm);
    *f = f0 + (a + b * t) * t;
    *df = a + 2.0f * b * t;
}

/* The model at point p for material (base, r, m): the surface radiance, and its derivatives with respect to
 * base_c (d_base[c], for channel c alone), r and m (per channel). */
typedef struct point_model {
    float surf[3], d_base[3], d_r[3], d_m[3];
} point_model;

static void model_point(const ltc_invert *inv, size_t p, const float base[3], float r, float m, point_model *o)
{
    const float *ks = inv->knot_spec + 9u * p, *kf = inv->knot_fresnel + 6u * p, *dif = inv->diffuse + 3u * p;
    float delta = inv->knot_delta[p], t = (r - inv->knot_r[p]) / delta, rgb[3], d_rgb[5][3];
    ltc_brdf_terms tm, dtm;
    ltc_surface mat;
    int c;
    quadratic(kf[0], kf[2], kf[4], t, &tm.fresnel_a, &dtm.fresnel_a);
    quadratic(kf[1], kf[3], kf[5], t, &tm.fresnel_b, &dtm.fresnel_b);
    dtm.fresnel_a /= delta;
    dtm.fresnel_b /= delta;
    for (c = 0; c < 3; c++) {
        quadratic(ks[c], ks[3 + c], ks[6 + c], t, &tm.specular[c], &dtm.specular[c]);
        dtm.specular[c] /= delta;
        tm.diffuse[c] = dif[c];
        dtm.diffuse[c] = 0.0f; /* the diffuse lobe does not depend on the roughness */
        mat.base_color[c] = base[c];
    }
    mat.roughness = r;
    mat.metallic = m;
    ltc_brdf_rgb_gradient(&tm, &dtm, &mat, rgb, d_rgb);
    for (c = 0; c < 3; c++) {
        o->surf[c] = rgb[c];
        o->d_base[c] = d_rgb[c][c];
        o->d_r[c] = d_rgb[3][c];
        o->d_m[c] = d_rgb[4][c];
    }
}

static void material_task(void *arg, size_t task, unsigned worker)
{
    pass_job *j = (pass_job *)arg;
    ltc_invert *inv = j->inv;
    size_t b, e, p;
    (void)worker;
    ltc_partition_range(j->count, POINT_GRAIN, task, &b, &e);
    for (p = b; p < e; p++) {
        float base[3], r, m, cov = inv->coverage[p], w = inv->weight[p], loss = 0.0f, sq = 0.0f;
        float *g = inv->point_grad + LTC_INVERT_CHANNELS * p, *h = inv->point_hess + LTC_INVERT_CHANNELS * p;
        point_model pm;
        int c;
        point_material(inv, p, base, &r, &m);
        model_point(inv, p, base, r, m, &pm);
        g[3] = g[4] = h[3] = h[4] = 0.0f;
        for (c = 0; c < 3; c++) {
            float pred = cov * pm.surf[c] + (1.0f - cov) * inv->background[c][p], res = pred - inv->target[c][p];
            float k = 2.0f * w * res * cov, kk = 2.0f * w * cov * cov;
            loss += w * res * res;
            g[c] = k * pm.d_base[c];
            g[3] += k * pm.d_r[c];
            g[4] += k * pm.d_m[c];
            h[c] = kk * pm.d_base[c] * pm.d_base[c]; /* Gauss-Newton: J^T W J, diagonal */
            h[3] += kk * pm.d_r[c] * pm.d_r[c];
            h[4] += kk * pm.d_m[c] * pm.d_m[c];
            if (cov >= 1.0f) {
                float d = clampf(pred, 0.0f, 1.0f) - clampf(inv->target[c][p], 0.0f, 1.0f);
                sq += d * d;
            }
        }
        inv->point_loss[2u * p] = loss;
        inv->point_loss[2u * p + 1u] = sq;
    }
    j->status[task] = LTC_OK;
}

/* One smoothness pair's value, with its gradient and a stable diagonal (the row sums of the pair's |Hessian|)
 * added to channel k. The penalty is Huber's: d^2 up to |d| = delta, 2 delta |d| - delta^2 beyond (continuous
 * with its derivative), so a material edge costs in proportion to its height, not its square, and the
 * smoothing can be strong inside a region without blurring its borders; there the diagonal is the penalty's
 * secant curvature 2 delta / |d| (iteratively reweighted least squares). delta 0: squares everywhere. */
static double smooth_pair(ltc_invert *inv, int k, size_t i0, size_t i1, double ls, double delta)
{
    const double d = (double)inv->texels[k][i0] - (double)inv->texels[k][i1], ad = fabs(d);
    double g, h, v;
    if (delta > 0.0 && ad > delta) {
        g = 2.0 * ls * delta * (d > 0.0 ? 1.0 : -1.0);
        h = 4.0 * ls * delta / ad;
        v = ls * (2.0 * delta * ad - delta * delta);
    } else {
        g = 2.0 * ls * d;
        h = 4.0 * ls;
        v = ls * d * d;
    }
    inv->grad[k][i0] += (float)g;
    inv->grad[k][i1] -= (float)g;
    inv->hess[k][i0] += (float)h;
    inv->hess[k][i1] += (float)h;
    return v;
}

/* the regularisers of the texels: their value, and their gradient added to inv->grad */
static double regularise(ltc_invert *inv)
{
    const size_t X = inv->plan.texel_count;
    const double delta = (double)inv->cfg.texture_smoothness_delta;
    double value = 0.0;
    size_t i;
    int k;
    if (inv->plan.domain == LTC_INVERT_DOMAIN_TEXTURE) {
        const uint32_t R = inv->cfg.tex_res;
        const double ls = (double)inv->cfg.texture_smoothness / (double)(2u * (size_t)R * (R - 1u));
        uint32_t y, x;
        for (k = 0; k < LTC_INVERT_CHANNELS; k++)
            for (y = 0; y < R; y++)
                for (x = 0; x < R; x++) {
                    size_t i0 = (size_t)y * R + x;
                    if (x + 1 < R)
                        value += smooth_pair(inv, k, i0, i0 + 1u, ls, delta);
                    if (y + 1 < R)
                        value += smooth_pair(inv, k, i0, i0 + R, ls, delta);
                }
    } else if (inv->pair_count) {
        const double ls = (double)inv->cfg.texture_smoothness / (double)inv->pair_count;
        for (k = 0; k < LTC_INVERT_CHANNELS; k++)
            for (i = 0; i < inv->pair_count; i++)
                value += smooth_pair(inv, k, inv->pairs[2u * i], inv->pairs[2u * i + 1u], ls, delta);
    }
    for (i = 0; i < X; i++) {
        double dr = (double)inv->texels[3][i] - 0.5;
        value += (double)inv->cfg.roughness_prior * dr * dr / (double)X + (double)inv->cfg.metallic_prior * (double)inv->texels[4][i] / (double)X;
        inv->grad[3][i] += (float)(2.0 * (double)inv->cfg.roughness_prior * dr / (double)X);
        inv->hess[3][i] += (float)(2.0 * (double)inv->cfg.roughness_prior / (double)X);
        inv->grad[4][i] += (float)((double)inv->cfg.metallic_prior / (double)X);
    }
    return value;
}

/* the objective at the current texels and its gradient with respect to them in inv->grad; the PSNR of the
 * coverage-1 points */
static ltc_status evaluate(ltc_invert *inv, double *loss, double *data_loss, double *psnr, ltc_error *err)
{
    const size_t P = inv->plan.point_count, X = inv->plan.texel_count;
    const double invP = 1.0 / (double)P;
    pass_job job;
    double data = 0.0, sq = 0.0, reg;
    ltc_status st;
    size_t p;
    int k, q;
    if (!inv->tables_valid && (st = tables(inv, err)) != LTC_OK)
        return st;
    ltc_arena_reset(&inv->scratch);
    if ((st = pass_setup(inv, &job, err)) == LTC_OK)
        st = pass_run(inv, &job, P, material_task, err);
    ltc_arena_reset(&inv->scratch);
    if (st != LTC_OK)
        return st;
    for (k = 0; k < LTC_INVERT_CHANNELS; k++) {
        memset(inv->grad[k], 0, X * sizeof(float));
        memset(inv->hess[k], 0, X * sizeof(float));
    }
    /* scatter in point order (the Hessian's diagonal lumped: each point's J^T W J spread by its footprint
     * weights, which bounds the coupled diagonal from above) */
    for (p = 0; p < P; p++) {
        const float *g = inv->point_grad + LTC_INVERT_CHANNELS * p, *h = inv->point_hess + LTC_INVERT_CHANNELS * p;
        data += (double)inv->point_loss[2u * p];
        sq += (double)inv->point_loss[2u * p + 1u];
        for (q = 0; q < 4; q++) {
            uint32_t t = inv->texel[4u * p + (size_t)q];
            float w = inv->texel_weight[4u * p + (size_t)q] * (float)invP;
            for (k = 0; k < LTC_INVERT_CHANNELS; k++) {
                inv->grad[k][t] += w * g[k];
                inv->hess[k][t] += w * h[k];
            }
        }
    }
    data *= invP;
    reg = regularise(inv);
    *loss = data + inv->background_loss + reg;
    *data_loss = data;
    *psnr = inv->plan.full_points && sq > 0.0 ? 10.0 * log10(3.0 * (double)inv->plan.full_points / sq) : 99.0;
    return LTC_OK;
}

ltc_status ltc_invert_evaluate(ltc_invert *inv, double *loss, ltc_error *err)
{
    double d, p, l;
    ltc_status st;
    if (!inv || !inv->light)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert evaluate: not initialised");
    if (inv->light_steps == 0)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert evaluate: no light step yet (run a step first)");
    st = evaluate(inv, &l, &d, &p, err);
    if (st == LTC_OK && loss)
        *loss = l;
    return st;
}

static ltc_status material_step(ltc_invert *inv, ltc_error *err)
{
    const size_t X = inv->plan.texel_count;
    double loss, data, psnr, b1t, b2t;
    float delta = trust_delta(inv), lr;
    ltc_status st;
    size_t i;
    int k;
    /* the step size decays exponentially to a tenth over the run: Adam at a constant step keeps jittering at
     * about that step's size */
    lr = (float)((double)inv->cfg.learning_rate * pow(0.1, (double)inv->step / (double)ltc_invert_total_steps(&inv->cfg)));
    if ((st = evaluate(inv, &loss, &data, &psnr, err)) != LTC_OK)
        return st;
    b1t = 1.0 - pow(ADAM_BETA1, (double)(inv->step + 1u));
    b2t = 1.0 - pow(ADAM_BETA2, (double)(inv->step + 1u));
    for (k = 0; k < LTC_INVERT_CHANNELS; k++) {
        double hmean = 0.0;
        size_t nseen = 0;
        if (inv->cfg.optimizer == LTC_INVERT_GAUSS_NEWTON) {
            for (i = 0; i < X; i++)
                if (inv->texel_seen[i] > 0.0f) {
                    hmean += (double)inv->hess[k][i];
                    nseen++;
                }
            hmean = nseen ? hmean / (double)nseen : 1.0;
            if (!(hmean > 0.0))
                hmean = 1e-30;
        }
        for (i = 0; i < X; i++) {
            float g = inv->grad[k][i], *a = &inv->texels[k][i], lo = 0.0f, hi = 1.0f;
            double step;
            if (inv->cfg.optimizer == LTC_INVERT_GAUSS_NEWTON) {
                /* a damped Gauss-Newton step on the lumped diagonal (Levenberg-Marquardt with the damping
                 * relative to the channel's mean curvature), at most LTC_INVERT_MAX_STEP */
                step = -(double)g / ((double)inv->hess[k][i] + (double)inv->cfg.damping * hmean);
                if (step > LTC_INVERT_MAX_STEP)
                    step = LTC_INVERT_MAX_STEP;
                if (step < -LTC_INVERT_MAX_STEP)
                    step = -LTC_INVERT_MAX_STEP;
            } else {
                double mh, vh;
                inv->adam_m[k][i] = (float)(ADAM_BETA1 * (double)inv->adam_m[k][i] + (1.0 - ADAM_BETA1) * (double)g);
                inv->adam_v[k][i] = (float)(ADAM_BETA2 * (double)inv->adam_v[k][i] + (1.0 - ADAM_BETA2) * (double)g * (double)g);
                mh = (double)inv->adam_m[k][i] / b1t;
                vh = (double)inv->adam_v[k][i] / b2t;
                step = -(double)lr * mh / (sqrt(vh) + ADAM_EPS);
            }
            *a = (float)((double)*a + step);
            if (k == 3) {
                lo = inv->rough0[i] - delta;
                hi = inv->rough0[i] + delta;
                if (lo < LTC_INVERT_ROUGHNESS_MIN)
                    lo = LTC_INVERT_ROUGHNESS_MIN;
                if (hi > 1.0f)
                    hi = 1.0f;
            }
            *a = clampf(*a, lo, hi);
        }
    }
    inv->step++;
    inv->last.step = inv->step;
    inv->last.outer = inv->light_steps;
    inv->last.data_loss = data;
    inv->last.loss = loss;
    inv->last.psnr = psnr;
    return LTC_OK;
}

/* ---- the run ------------------------------------------------------------------------------------------ */

int ltc_invert_done(const ltc_invert *inv)
{
    return inv && inv->step >= ltc_invert_total_steps(&inv->cfg) && inv->light_steps > inv->cfg.outer_iterations;
}

ltc_status ltc_invert_run(ltc_invert *inv, uint32_t until, ltc_invert_progress_fn progress, void *user,
                          ltc_error *err)
{
    const uint32_t total = ltc_invert_total_steps(inv ? &inv->cfg : NULL), M = inv ? inv->cfg.material_steps : 1u;
    ltc_status st;
    if (!inv || !inv->light)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert run: not initialised");
    if (until > total)
        until = total;
    while (inv->step < until) {
        uint32_t o = inv->step / M;
        if (inv->light_steps == o) { /* an outer iteration starts: its light step, the trust region's centre */
            if ((st = light_step(inv, err)) != LTC_OK)
                return st;
            memcpy(inv->rough0, inv->texels[3], (size_t)inv->plan.texel_count * sizeof(float));
        }
        if (!inv->tables_valid && (st = tables(inv, err)) != LTC_OK)
            return st;
        if ((st = material_step(inv, err)) != LTC_OK)
            return st;
        if (progress && progress(user, &inv->last))
            return LTC_OK;
    }
    if (inv->step >= total && inv->light_steps == inv->cfg.outer_iterations)
        return light_step(inv, err);
    return LTC_OK;
}

ltc_status ltc_invert_textures(const ltc_invert *inv, ltc_image *base_color, ltc_image *metallic_roughness,
                               ltc_error *err)
{
    const uint32_t R = inv ? inv->cfg.tex_res : 0u;
    size_t i, X = (size_t)R * R;
    int k;
    if (!inv)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert textures: NULL");
    if (inv->plan.domain != LTC_INVERT_DOMAIN_TEXTURE)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG,
                             "invert textures: the material is per vertex (ltc_invert_vertex_material)");
    if ((base_color && (base_color->width != R || base_color->height != R || base_color->channels < 3 || !base_color->data)) ||
        (metallic_roughness && (metallic_roughness->width != R || metallic_roughness->height != R ||
                                metallic_roughness->channels < 3 || !metallic_roughness->data)))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert textures: images must be %ux%u with 3 or 4 channels",
                             (unsigned)R, (unsigned)R);
    for (i = 0; i < X; i++) {
        if (base_color) {
            float *px = base_color->data + i * base_color->channels;
            for (k = 0; k < 3; k++)
                px[k] = inv->texels[k][i];
            if (base_color->channels == 4)
                px[3] = 1.0f;
        }
        if (metallic_roughness) {
            float *px = metallic_roughness->data + i * metallic_roughness->channels;
            px[0] = 1.0f;
            px[1] = inv->texels[3][i];
            px[2] = inv->texels[4][i];
            if (metallic_roughness->channels == 4)
                px[3] = 1.0f;
        }
    }
    if (base_color)
        base_color->encoding = LTC_IMAGE_LINEAR;
    if (metallic_roughness)
        metallic_roughness->encoding = LTC_IMAGE_LINEAR;
    return LTC_OK;
}

/* ---- checkpoints -------------------------------------------------------------------------------------- */

#define STATE_MAGIC "LTCIRINV"
#define STATE_VERSION 3u
#define STATE_HEADER_U32 29u /* version + the counts and the configuration below */

typedef struct cursor {
    unsigned char *w;       /* writing, or NULL */
    const unsigned char *r; /* reading */
    size_t at, size;
} cursor;

static void put_u32(cursor *c, uint32_t v)
{
    int k;
    for (k = 0; k < 4; k++)
        c->w[c->at++] = (unsigned char)(v >> (8 * k));
}
static void put_u64(cursor *c, uint64_t v)
{
    put_u32(c, (uint32_t)v);
    put_u32(c, (uint32_t)(v >> 32));
}
static void put_f32(cursor *c, float f)
{
    uint32_t v;
    memcpy(&v, &f, 4);
    put_u32(c, v);
}
static void put_f64(cursor *c, double d)
{
    uint64_t v;
    memcpy(&v, &d, 8);
    put_u64(c, v);
}
static uint32_t get_u32(cursor *c)
{
    uint32_t v = 0;
    int k;
    for (k = 0; k < 4; k++)
        v |= (uint32_t)c->r[c->at++] << (8 * k);
    return v;
}
static uint64_t get_u64(cursor *c)
{
    uint64_t lo = get_u32(c);
    return lo | (uint64_t)get_u32(c) << 32;
}
static float get_f32(cursor *c)
{
    uint32_t v = get_u32(c);
    float f;
    memcpy(&f, &v, 4);
    return f;
}
static double get_f64(cursor *c)
{
    uint64_t v = get_u64(c);
    double d;
    memcpy(&d, &v, 8);
    return d;
}

static uint64_t fnv1a(const unsigned char *p, size_t n)
{
    uint64_t h = 0xcbf29ce484222325ull;
    size_t i;
    for (i = 0; i < n; i++)
        h = (h ^ p[i]) * 0x100000001b3ull;
    return h;
}

/* the header words that tie a state to its problem */
static void header_words(const ltc_invert *inv, uint32_t w[STATE_HEADER_U32])
{
    const ltc_invert_config *c = &inv->cfg;
    const float f[10] = {c->learning_rate,      c->trust_radius,       c->loss_epsilon,    c->background_weight,
                         c->light_smoothness,   c->texture_smoothness, c->roughness_prior, c->metallic_prior,
                         c->damping,            c->texture_smoothness_delta};
    int k;
    w[0] = STATE_VERSION;
    w[1] = inv->plan.point_count;
    w[2] = inv->plan.background_count;
    w[3] = inv->plan.full_points;
    w[4] = inv->plan.light_vertices;
    w[5] = inv->plan.light_triangles;
    w[6] = c->tex_res;
    w[7] = inv->plan.view_count;
    w[8] = c->outer_iterations;
    w[9] = c->material_steps;
    w[10] = inv->plan.width;
    w[11] = inv->plan.height;
    w[12] = c->shadows;
    w[13] = c->shadow_rays;
    w[14] = c->supersample;
    w[15] = c->light_rows;
    for (k = 0; k < 10; k++)
        memcpy(&w[16 + k], &f[k], 4);
    w[26] = c->optimizer;
    w[27] = inv->plan.domain;
    w[28] = inv->plan.texel_count;
    /* the seed follows as its own field */
}

size_t ltc_invert_state_bytes(const ltc_invert *inv)
{
    size_t X, V;
    if (!inv)
        return 0;
    X = inv->plan.texel_count;
    V = inv->plan.light_vertices;
    return 8u + 4u * STATE_HEADER_U32 + 8u /* magic, header, seed */
           + 4u + 4u + 4u + 8u + 4u + 4u + 8u * 3u /* step, light steps, given, background loss, last */
           + 4u * (3u * V + (3u * LTC_INVERT_CHANNELS + 1u) * X) + 8u;
}

ltc_status ltc_invert_state_save(const ltc_invert *inv, void *out, size_t size, ltc_error *err)
{
    uint32_t hw[STATE_HEADER_U32];
    cursor c;
    size_t X, i, n = ltc_invert_state_bytes(inv);
    int k;
    if (!inv || !out || size < n)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert state: NULL or a buffer under %zu bytes", n);
    X = inv->plan.texel_count;
    memset(&c, 0, sizeof c);
    c.w = (unsigned char *)out;
    memcpy(c.w, STATE_MAGIC, 8);
    c.at = 8;
    header_words(inv, hw);
    for (k = 0; k < (int)STATE_HEADER_U32; k++)
        put_u32(&c, hw[k]);
    put_u64(&c, inv->cfg.seed);
    put_u32(&c, inv->step);
    put_u32(&c, inv->light_steps);
    put_u32(&c, (uint32_t)inv->material_given);
    put_f64(&c, inv->background_loss);
    put_u32(&c, inv->last.step);
    put_u32(&c, inv->last.outer);
    put_f64(&c, inv->last.loss);
    put_f64(&c, inv->last.data_loss);
    put_f64(&c, inv->last.psnr);
    for (i = 0; i < 3u * (size_t)inv->plan.light_vertices; i++)
        put_f32(&c, inv->light->radiance[i]);
    for (k = 0; k < LTC_INVERT_CHANNELS; k++)
        for (i = 0; i < X; i++)
            put_f32(&c, inv->texels[k][i]);
    for (k = 0; k < LTC_INVERT_CHANNELS; k++)
        for (i = 0; i < X; i++)
            put_f32(&c, inv->adam_m[k][i]);
    for (k = 0; k < LTC_INVERT_CHANNELS; k++)
        for (i = 0; i < X; i++)
            put_f32(&c, inv->adam_v[k][i]);
    for (i = 0; i < X; i++)
        put_f32(&c, inv->rough0[i]);
    put_u64(&c, fnv1a(c.w, c.at));
    return LTC_OK;
}

ltc_status ltc_invert_state_load(ltc_invert *inv, const void *data, size_t size, ltc_error *err)
{
    uint32_t hw[STATE_HEADER_U32];
    cursor c;
    size_t X, i, n;
    uint32_t step, light_steps, given;
    int k;
    if (!inv || !data)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert state: NULL");
    n = ltc_invert_state_bytes(inv);
    if (size != n)
        return ltc_error_set(err, LTC_ERR_FORMAT, "invert state: %zu bytes, this problem's state has %zu (truncated or of another problem)",
                             size, n);
    memset(&c, 0, sizeof c);
    c.r = (const unsigned char *)data;
    if (memcmp(c.r, STATE_MAGIC, 8) != 0)
        return ltc_error_set(err, LTC_ERR_FORMAT, "invert state: not an ltcir inversion state (bad magic)");
    c.at = n - 8u;
    if (get_u64(&c) != fnv1a(c.r, n - 8u))
        return ltc_error_set(err, LTC_ERR_FORMAT, "invert state: checksum mismatch (corrupt)");
    c.at = 8;
    header_words(inv, hw);
    for (k = 0; k < (int)STATE_HEADER_U32; k++)
        if (get_u32(&c) != hw[k])
            return ltc_error_set(err, LTC_ERR_FORMAT, "invert state: header word %d differs: %s", k,
                                 k == 0 ? "another format version" : "of another problem or configuration");
    if (get_u64(&c) != inv->cfg.seed)
        return ltc_error_set(err, LTC_ERR_FORMAT, "invert state: of another configuration (the seed)");
    step = get_u32(&c);
    light_steps = get_u32(&c);
    given = get_u32(&c);
    if (given > 1u || step > ltc_invert_total_steps(&inv->cfg) || light_steps > inv->cfg.outer_iterations + 1u ||
        light_steps < (step + inv->cfg.material_steps - 1u) / inv->cfg.material_steps)
        return ltc_error_set(err, LTC_ERR_FORMAT, "invert state: inconsistent counters (step %u, light steps %u)",
                             (unsigned)step, (unsigned)light_steps);
    X = inv->plan.texel_count;
    inv->step = step;
    inv->light_steps = light_steps;
    inv->material_given = (int)given;
    inv->background_loss = get_f64(&c);
    inv->last.step = get_u32(&c);
    inv->last.outer = get_u32(&c);
    inv->last.loss = get_f64(&c);
    inv->last.data_loss = get_f64(&c);
    inv->last.psnr = get_f64(&c);
    for (i = 0; i < 3u * (size_t)inv->plan.light_vertices; i++)
        inv->light->radiance[i] = get_f32(&c);
    for (k = 0; k < LTC_INVERT_CHANNELS; k++)
        for (i = 0; i < X; i++)
            inv->texels[k][i] = get_f32(&c);
    for (k = 0; k < LTC_INVERT_CHANNELS; k++)
        for (i = 0; i < X; i++)
            inv->adam_m[k][i] = get_f32(&c);
    for (k = 0; k < LTC_INVERT_CHANNELS; k++)
        for (i = 0; i < X; i++)
            inv->adam_v[k][i] = get_f32(&c);
    for (i = 0; i < X; i++)
        inv->rough0[i] = get_f32(&c);
    for (k = 0; k < LTC_INVERT_CHANNELS; k++)
        for (i = 0; i < X; i++)
            if (!(inv->texels[k][i] >= 0.0f && inv->texels[k][i] <= 1.0f) || !(inv->adam_v[k][i] >= 0.0f) ||
                inv->adam_m[k][i] - inv->adam_m[k][i] != 0.0f || !(inv->rough0[i] >= 0.0f && inv->rough0[i] <= 1.0f))
                return ltc_error_set(err, LTC_ERR_FORMAT, "invert state: texel %zu of channel %d out of range", i, k);
    for (i = 0; i < 3u * (size_t)inv->plan.light_vertices; i++)
        if (!(inv->light->radiance[i] >= 0.0f) || inv->light->radiance[i] - inv->light->radiance[i] != 0.0f)
            return ltc_error_set(err, LTC_ERR_FORMAT, "invert state: light radiance %zu is negative or not finite", i);
    return light_changed(inv, err);
}

/* ---- a first estimate of the light, and a given starting material ------------------------------------- */

ltc_status ltc_invert_observed_map(const ltc_invert *inv, const ltc_image *fallback, ltc_image *map,
                                   uint32_t *observed, ltc_error *err)
{
    size_t i, n, b;
    uint32_t seen = 0;
    ltc_status st;
    if (!inv || !map || !map->data || map->channels != 4)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert observed map: NULL, or the map is not RGBA");
    if ((st = ltc_equirect_check_shape(map, err)) != LTC_OK)
        return st;
    if (fallback && (fallback->width != map->width || fallback->height != map->height || fallback->channels < 3 ||
                     !fallback->data))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert observed map: the fallback must be %ux%u with RGB",
                             (unsigned)map->width, (unsigned)map->height);
    n = (size_t)map->width * map->height;
    memset(map->data, 0, n * 4u * sizeof(float));
    for (b = 0; b < inv->plan.background_count; b++) {
        float u, v, *px;
        uint32_t col, row;
        int c;
        ltc_equirect_uv(inv->bg_direction + 3u * b, &u, &v);
        col = (uint32_t)(u * (float)map->width);
        row = (uint32_t)((1.0f - v) * (float)map->height);
        if (col >= map->width)
            col = map->width - 1u;
        if (row >= map->height)
            row = map->height - 1u;
        px = map->data + ((size_t)row * map->width + col) * 4u;
        for (c = 0; c < 3; c++)
            px[c] += inv->bg_target[3u * b + (size_t)c];
        px[3] += 1.0f;
    }
    for (i = 0; i < n; i++) {
        float *px = map->data + i * 4u;
        int c;
        if (px[3] > 0.0f) {
            for (c = 0; c < 3; c++)
                px[c] /= px[3];
            seen++;
        } else
            for (c = 0; c < 3; c++)
                px[c] = fallback ? fallback->data[i * fallback->channels + (size_t)c] : 0.0f;
        px[3] = 1.0f;
    }
    map->encoding = LTC_IMAGE_LINEAR;
    if (observed)
        *observed = seen;
    return LTC_OK;
}

ltc_status ltc_invert_set_material(ltc_invert *inv, const ltc_image *base_color, const ltc_image *metallic_roughness,
                                   ltc_error *err)
{
    const uint32_t R = inv ? inv->cfg.tex_res : 0u;
    size_t i, X = (size_t)R * R;
    int k;
    if (!inv || !base_color || !metallic_roughness || !base_color->data || !metallic_roughness->data)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert set material: NULL");
    if (inv->step != 0 || inv->light_steps != 0)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert set material: only before the first step");
    if (inv->plan.domain != LTC_INVERT_DOMAIN_TEXTURE)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG,
                             "invert set material: the material is per vertex (ltc_invert_set_vertex_material)");
    if (base_color->width != R || base_color->height != R || base_color->channels < 3 || metallic_roughness->width != R ||
        metallic_roughness->height != R || metallic_roughness->channels < 3)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert set material: the images must be %ux%u with 3 or 4 channels",
                             (unsigned)R, (unsigned)R);
    for (i = 0; i < X; i++) {
        const float *b = base_color->data + i * base_color->channels, *mr = metallic_roughness->data + i * metallic_roughness->channels;
        for (k = 0; k < 3; k++)
            if (!(b[k] >= 0.0f && b[k] <= 1.0f))
                return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert set material: base colour texel %zu outside [0, 1]", i);
        if (!(mr[1] >= 0.0f && mr[1] <= 1.0f) || !(mr[2] >= 0.0f && mr[2] <= 1.0f))
            return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert set material: metallic-roughness texel %zu outside [0, 1]", i);
    }
    for (i = 0; i < X; i++) {
        const float *b = base_color->data + i * base_color->channels, *mr = metallic_roughness->data + i * metallic_roughness->channels;
        for (k = 0; k < 3; k++)
            inv->texels[k][i] = b[k];
        inv->texels[3][i] = clampf(mr[1], LTC_INVERT_ROUGHNESS_MIN, 1.0f);
        inv->texels[4][i] = mr[2];
        inv->rough0[i] = inv->texels[3][i];
    }
    inv->material_given = 1;
    return LTC_OK;
}

/* a mesh that can hold the vertex domain's material */
static ltc_status check_vertex_mesh(const ltc_invert *inv, const ltc_mesh *mesh, const char *what, ltc_error *err)
{
    if (!inv || !mesh)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert %s: NULL", what);
    if (inv->plan.domain != LTC_INVERT_DOMAIN_VERTEX)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert %s: the material is textures (ltc_invert_textures)", what);
    if (mesh->vertex_count != inv->plan.texel_count || !mesh->colors || !mesh->roughness_metallic)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG,
                             "invert %s: the mesh must have %u vertices and per-vertex material arrays "
                             "(ltc_mesh_add_vertex_material)",
                             what, (unsigned)inv->plan.texel_count);
    return LTC_OK;
}

ltc_status ltc_invert_vertex_material(const ltc_invert *inv, ltc_mesh *mesh, ltc_error *err)
{
    ltc_status st = check_vertex_mesh(inv, mesh, "vertex material", err);
    size_t i;
    int k;
    if (st != LTC_OK)
        return st;
    for (i = 0; i < inv->plan.texel_count; i++) {
        for (k = 0; k < 3; k++)
            mesh->colors[4u * i + (size_t)k] = inv->texels[k][i];
        mesh->colors[4u * i + 3u] = 1.0f;
        mesh->roughness_metallic[2u * i] = inv->texels[3][i];
        mesh->roughness_metallic[2u * i + 1u] = inv->texels[4][i];
    }
    for (i = 0; i < mesh->primitive_count; i++)
        mesh->primitives[i].has_colors = mesh->primitives[i].has_roughness_metallic = 1u;
    return LTC_OK;
}

ltc_status ltc_invert_set_vertex_material(ltc_invert *inv, const ltc_mesh *mesh, ltc_error *err)
{
    ltc_status st = check_vertex_mesh(inv, mesh, "set vertex material", err);
    size_t i;
    int k;
    if (st != LTC_OK)
        return st;
    if (inv->step != 0 || inv->light_steps != 0)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert set vertex material: only before the first step");
    for (i = 0; i < inv->plan.texel_count; i++) {
        const float *c = mesh->colors + 4u * i, *rm = mesh->roughness_metallic + 2u * i;
        for (k = 0; k < 3; k++)
            if (!(c[k] >= 0.0f && c[k] <= 1.0f))
                return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert set vertex material: vertex %zu's colour outside [0, 1]", i);
        if (!(rm[0] >= 0.0f && rm[0] <= 1.0f) || !(rm[1] >= 0.0f && rm[1] <= 1.0f))
            return ltc_error_set(err, LTC_ERR_INVALID_ARG,
                                 "invert set vertex material: vertex %zu's roughness or metallic outside [0, 1]", i);
    }
    for (i = 0; i < inv->plan.texel_count; i++) {
        for (k = 0; k < 3; k++)
            inv->texels[k][i] = mesh->colors[4u * i + (size_t)k];
        inv->texels[3][i] = clampf(mesh->roughness_metallic[2u * i], LTC_INVERT_ROUGHNESS_MIN, 1.0f);
        inv->texels[4][i] = mesh->roughness_metallic[2u * i + 1u];
        inv->rough0[i] = inv->texels[3][i];
    }
    inv->material_given = 1;
    return LTC_OK;
}

/* ---- comparing with a known material ------------------------------------------------------------------ */

ltc_status ltc_invert_compare_material(const ltc_invert *inv, const ltc_mesh *truth, ltc_invert_material_error *out,
                                       ltc_error *err)
{
    ltc_material def;
    const ltc_material *m;
    size_t i, X;
    double sb = 0.0, sr = 0.0, sm = 0.0;
    int vertex;
    if (!inv || !truth || !out)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert compare: NULL");
    memset(out, 0, sizeof *out);
    X = inv->plan.texel_count;
    vertex = inv->plan.domain == LTC_INVERT_DOMAIN_VERTEX;
    if (vertex && truth->vertex_count != X)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG,
                             "invert compare: the material is per vertex and the ground truth has %u vertices, not %u",
                             (unsigned)truth->vertex_count, (unsigned)X);
    ltc_material_default(&def);
    m = truth->primitive_count && truth->primitives[0].material >= 0 &&
                (uint32_t)truth->primitives[0].material < truth->material_count
            ? &truth->materials[truth->primitives[0].material]
            : &def;
    for (i = 0; i < X; i++) {
        float base[3], uv[2], r, mt, eb = 0.0f, er, em;
        int k;
        if (!(inv->texel_seen[i] >= LTC_INVERT_SEEN_WEIGHT))
            continue;
        if (!vertex) {
            uv[0] = ((float)(i % inv->cfg.tex_res) + 0.5f) / (float)inv->cfg.tex_res;
            uv[1] = ((float)(i / inv->cfg.tex_res) + 0.5f) / (float)inv->cfg.tex_res;
        } else {
            uv[0] = truth->uvs ? truth->uvs[2u * i] : 0.0f;
            uv[1] = truth->uvs ? truth->uvs[2u * i + 1u] : 0.0f;
        }
        if (!vertex || truth->uvs)
            ltc_material_sample(truth, m, uv, base, &r, &mt);
        else {
            for (k = 0; k < 3; k++)
                base[k] = m->base_color[k];
            r = m->roughness;
            mt = m->metallic;
        }
        if (vertex && truth->colors)
            for (k = 0; k < 3; k++)
                base[k] *= truth->colors[4u * i + (size_t)k];
        if (vertex && truth->roughness_metallic) {
            r *= truth->roughness_metallic[2u * i];
            mt *= truth->roughness_metallic[2u * i + 1u];
        }
        for (k = 0; k < 3; k++) {
            float e = fabsf(inv->texels[k][i] - clampf(base[k], 0.0f, 1.0f));
            eb = e > eb ? e : eb;
        }
        er = fabsf(inv->texels[3][i] - clampf(r, 0.0f, 1.0f));
        em = fabsf(inv->texels[4][i] - clampf(mt, 0.0f, 1.0f));
        out->texels++;
        out->base_color_within += eb <= 0.03f;
        out->roughness_within += er <= 0.08f;
        out->metallic_within += em <= 0.1f;
        sb += (double)eb;
        sr += (double)er;
        sm += (double)em;
    }
    if (out->texels) {
        out->base_color_mean = sb / out->texels;
        out->roughness_mean = sr / out->texels;
        out->metallic_mean = sm / out->texels;
    }
    return LTC_OK;
}
