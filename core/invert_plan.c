/* core/invert_plan.c -- the inversion's configuration, its plan (what the views see) and its memory layout
 * (include/ltcir/invert.h). */
#include <math.h>
#include <string.h>

#include "internal.h"
#include "invert_internal.h"
#include "ltcir/invert.h"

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
    cfg->max_bytes = 0;
    cfg->cell_points = 0;
    cfg->cell_background = 0;
    cfg->exposure = LTC_INVERT_EXPOSURE_GIVEN;
    cfg->white_balance = 0;
    cfg->brdf = LTC_BRDF_GLTF;
    cfg->light_chroma_smoothness = 0.0f; /* the light's priors: measured to cost base colour (docs/invert.md) */
    cfg->light_neutral = 0.0f;
    cfg->light_unseen_smoothness = 0.0f;
    cfg->metallic_binary = 0.0f; /* no measured gain on sphere_tiles, a loss on tests/invert's tiles */
    cfg->smoothness_joint = 1;
    cfg->fill_unseen = 1;
    cfg->validation_every = 0; /* measured to cost base colour on sphere_tiles (docs/invert.md) */
    cfg->validation_candidates = 5;
    cfg->validation_ratio = 3.0f;
    cfg->validation_outer = 1;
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
    else if (c->cell_points > 256u)
        bad = "cell_points (0..256)";
    else if (c->cell_background > 256u)
        bad = "cell_background (0..256)";
    else if (c->exposure > LTC_INVERT_EXPOSURE_ALL)
        bad = "exposure (LTC_INVERT_EXPOSURE_GIVEN, _UNKNOWN or _ALL)";
    else if (c->white_balance > 1u)
        bad = "white_balance (0 or 1)";
    else if (c->brdf >= LTC_BRDF_MODEL_COUNT)
        bad = "brdf (LTC_BRDF_GLTF or LTC_BRDF_PRINCIPLED)";
    else if (!in_range(c->light_chroma_smoothness, 0.0f, 1e6f))
        bad = "light_chroma_smoothness (0..1e6)";
    else if (!in_range(c->light_neutral, 0.0f, 1e6f))
        bad = "light_neutral (0..1e6)";
    else if (!in_range(c->light_unseen_smoothness, 0.0f, 1e6f))
        bad = "light_unseen_smoothness (0..1e6)";
    else if (!in_range(c->metallic_binary, 0.0f, 1e6f))
        bad = "metallic_binary (0..1e6)";
    else if (c->smoothness_joint > 1)
        bad = "smoothness_joint (0 or 1)";
    else if (c->fill_unseen > 1)
        bad = "fill_unseen (0 or 1)";
    else if (c->validation_every == 1 || c->validation_every > 64)
        bad = "validation_every (0, or 2..64)";
    else if (c->validation_candidates < 1 || c->validation_candidates > LTC_INVERT_MAX_CANDIDATES)
        bad = "validation_candidates (1..LTC_INVERT_MAX_CANDIDATES)";
    else if (!(c->validation_ratio > 1.0f && c->validation_ratio <= 1e3f))
        bad = "validation_ratio (above 1, at most 1000)";
    else if (c->validation_outer > 1000)
        bad = "validation_outer (0..1000)";
    if (bad)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert: configuration field %s out of range", bad);
    return LTC_OK;
}

uint32_t ltc_invert_total_steps(const ltc_invert_config *cfg)
{
    return cfg ? cfg->outer_iterations * cfg->material_steps : 0u;
}

/* err's message prefixed with "invert: <what> <index>: " (copied first: the message is rewritten in place) */
ltc_status ltc__invert_prefix_error(ltc_error *err, ltc_status st, const char *what, unsigned index, const char *fallback)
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

/* the light's geometry alone: as ltc_light_validate with the radiance ignored */
ltc_status ltc__invert_check_light(const ltc_light *light, ltc_error *err)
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
void ltc__invert_mark_points(const ltc_gbuffer *gb, uint8_t *flag)
{
    uint32_t p;
    memset(flag, 0, (size_t)gb->width * gb->height);
    for (p = 0; p < gb->point_count; p++)
        if (gb->coverage[gb->pixel[p]] > 0.0f)
            flag[gb->pixel[p]] = 1;
}

/* the material's domain, its values per channel and the vertex domain's room for smoothness pairs */
/* the total area of the mesh's uv triangles */
static float uv_area(const ltc_mesh *mesh)
{
    double a = 0.0;
    uint32_t t;
    if (!mesh->uvs)
        return 0.0f;
    for (t = 0; t < mesh->index_count / 3u; t++) {
        const float *u0 = mesh->uvs + 2u * (size_t)mesh->indices[3u * t], *u1 = mesh->uvs + 2u * (size_t)mesh->indices[3u * t + 1u];
        const float *u2 = mesh->uvs + 2u * (size_t)mesh->indices[3u * t + 2u];
        double c = ((double)u1[0] - (double)u0[0]) * ((double)u2[1] - (double)u0[1]) -
                   ((double)u2[0] - (double)u0[0]) * ((double)u1[1] - (double)u0[1]);
        a += 0.5 * fabs(c);
    }
    return (float)a;
}

ltc_status ltc__invert_resolve_domain(const ltc_invert_config *cfg, const ltc_mesh *mesh, ltc_invert_plan *plan,
                                      ltc_error *err)
{
    uint64_t pairs;
    int degenerate;
    if (cfg->domain == LTC_INVERT_DOMAIN_TEXTURE && !mesh->uvs)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG,
                             "invert: the mesh has no texture coordinates (TEXCOORD_0), so its material cannot be "
                             "recovered as textures (the vertex domain can: LTC_INVERT_DOMAIN_VERTEX or _AUTO)");
    plan->uv_area = uv_area(mesh);
    degenerate = mesh->uvs && !(plan->uv_area >= LTC_INVERT_MIN_UV_AREA);
    if (cfg->domain == LTC_INVERT_DOMAIN_TEXTURE && degenerate)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG,
                             "invert: the mesh's uvs are degenerate: its triangles cover %.3g of the uv square (at "
                             "least %g needed), so its material cannot be recovered as textures (the vertex domain "
                             "can: LTC_INVERT_DOMAIN_VERTEX or _AUTO)",
                             (double)plan->uv_area, (double)LTC_INVERT_MIN_UV_AREA);
    plan->domain_fallback = 0;
    if (cfg->domain == LTC_INVERT_DOMAIN_TEXTURE || (cfg->domain == LTC_INVERT_DOMAIN_AUTO && mesh->uvs && !degenerate)) {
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
    plan->domain_fallback = cfg->domain == LTC_INVERT_DOMAIN_AUTO && degenerate;
    plan->texel_count = mesh->vertex_count;
    plan->pair_capacity = (uint32_t)pairs;
    return LTC_OK;
}

/* The median of the finite pixels' mean RGB over every view, from a histogram of log2 in quarter stops over
 * 2^-128 .. 2^128 (the centre of the median's bin); 0 when no pixel is positive. */
#define MEDIAN_BINS 1024
typedef struct median_hist {
    uint64_t bin[MEDIAN_BINS], positive, nonpositive;
} median_hist;

static void median_add(median_hist *m, const ltc_image *img)
{
    size_t n = (size_t)img->width * img->height, p;
    int b;
    for (p = 0; p < n; p++) {
        const float *px = img->data + p * img->channels;
        float v;
        if (!ltc__invert_finite_rgb(px))
            continue;
        v = (px[0] + px[1] + px[2]) / 3.0f;
        if (!(v > 0.0f)) {
            m->nonpositive++;
            continue;
        }
        b = (int)floor(4.0 * log2((double)v)) + MEDIAN_BINS / 2;
        m->bin[b < 0 ? 0 : b >= MEDIAN_BINS ? MEDIAN_BINS - 1 : b]++;
        m->positive++;
    }
}

static float median_of(const median_hist *m)
{
    uint64_t acc, half;
    int b;
    if (m->positive == 0)
        return 0.0f;
    half = (m->positive + m->nonpositive + 1u) / 2u; /* the non-positive pixels sit below every bin */
    if (m->nonpositive >= half)
        return 0.0f;
    for (b = 0, acc = m->nonpositive; b < MEDIAN_BINS; b++)
        if ((acc += m->bin[b]) >= half)
            break;
    return (float)exp2(((double)(b - MEDIAN_BINS / 2) + 0.5) / 4.0);
}

/* a view whose exposure the light step solves */
int ltc__invert_exposure_unknown(const ltc_invert_config *cfg, const ltc_invert_view_data *v)
{
    return cfg->exposure == LTC_INVERT_EXPOSURE_ALL || (cfg->exposure == LTC_INVERT_EXPOSURE_UNKNOWN && !(v->exposure > 0.0f));
}

/* The first pass over the views: each one read and checked, the photographs' median, the masks and the exposure
 * unknowns. */
static ltc_status views_first_pass(const ltc_invert_view_source *src, const ltc_invert_config *cfg, ltc_invert_plan *plan,
                                   ltc_error *err)
{
    static const median_hist zero;
    median_hist m = zero;
    ltc_invert_view_data v;
    ltc_status st;
    uint32_t i;
    for (i = 0; i < src->view_count; i++) {
        st = ltc__invert_read_view(src, i, plan->width, plan->height, &v, err);
        if (st != LTC_OK)
            return st;
        if (i == 0) {
            plan->width = v.camera->width;
            plan->height = v.camera->height;
        }
        median_add(&m, v.image);
        plan->masked_views += v.mask != NULL;
        plan->exposure_unknowns += (uint32_t)ltc__invert_exposure_unknown(cfg, &v);
        ltc__invert_release_view(src, i);
    }
    plan->median = median_of(&m);
    return LTC_OK;
}

/* the scratch of a plan from offset off, in its order: the light's soup, the G-buffer, the flags, the sample's
 * cell counters (with a bound); the histograms of the sample, when there are any, come before off */
size_t ltc__invert_plan_scratch_at(size_t off, uint32_t width, uint32_t height, uint32_t triangles, unsigned workers,
                                   size_t texels, int sample)
{
    size_t g = ltc_gbuffer_bytes(width, height, workers);
    if (g == SIZE_MAX || triangles == 0 || workers == 0 || off == SIZE_MAX)
        return SIZE_MAX;
    off = ltc_arena_next(off, ltc_light_mesh_bytes(triangles), LTC_ARENA_BASE_ALIGN);
    off = ltc_arena_next(off, g, LTC_ARENA_BASE_ALIGN);
    off = ltc_arena_next(off, (size_t)width * height, 0);
    if (sample) {
        off = ltc_arena_next(off, texels * sizeof(uint32_t), 0);
        off = ltc_arena_next(off, (size_t)LTC__INVERT_BG_CELLS * sizeof(uint32_t), 0);
    }
    return off;
}

size_t ltc__invert_plan_hist_bytes(void)
{
    return ltc_arena_next(0, 3u * (size_t)LTC__INVERT_KEYS * sizeof(uint32_t), 0);
}

static size_t plan_scratch(uint32_t width, uint32_t height, uint32_t triangles, unsigned workers, size_t texels, int sample)
{
    return ltc__invert_plan_scratch_at(sample ? ltc__invert_plan_hist_bytes() : 0u, width, height, triangles, workers,
                                       texels, sample);
}

size_t ltc_invert_plan_bytes(uint32_t width, uint32_t height, uint32_t triangles, unsigned workers)
{
    return plan_scratch(width, height, triangles, workers, 0, 0);
}

size_t ltc_invert_plan_scratch_bytes(const ltc_scene *scene, uint32_t width, uint32_t height, uint32_t triangles,
                                     const ltc_invert_config *cfg, unsigned workers)
{
    ltc_invert_plan d;
    if (!scene || !scene->mesh || !cfg || ltc_invert_config_validate(cfg, NULL) != LTC_OK)
        return SIZE_MAX;
    memset(&d, 0, sizeof d);
    if (!cfg->max_bytes)
        return plan_scratch(width, height, triangles, workers, 0, 0);
    if (ltc__invert_resolve_domain(cfg, scene->mesh, &d, NULL) != LTC_OK)
        return SIZE_MAX;
    return plan_scratch(width, height, triangles, workers, d.texel_count, 1);
}

/* the plan's counts for P points (F of them coverage 1) and B background pixels, and what follows from them */
static void plan_counts(ltc_invert_plan *plan, const ltc_invert_config *cfg, uint64_t P, uint64_t F, uint64_t B)
{
    plan->point_count = (uint32_t)P;
    plan->full_points = (uint32_t)F;
    plan->background_count = (uint32_t)B;
    plan->visibility_bits = ltc__invert_visibility_bits(cfg->shadows, cfg->shadow_rays);
    plan->visibility_bytes = (size_t)P * ltc__invert_visibility_row(plan->light_triangles, plan->visibility_bits);
}

ltc_status ltc__invert_plan_scan(ltc_invert_plan *plan, const ltc_scene *scene, const ltc_invert_view_source *src,
                                 const ltc_light *light, const ltc_invert_config *cfg, const ltc_port *port,
                                 ltc_arena *scratch, uint32_t *hist, ltc_error *err)
{
    ltc_status st;
    ltc_arena_mark mark;
    ltc_arena gb_arena;
    ltc_light_mesh soup;
    ltc__invert_leftout lo;
    uint8_t *flag;
    uint32_t *cells_pt = NULL, *cells_bg = NULL, *hpt = hist, *hfull = hist ? hist + LTC__INVERT_KEYS : NULL;
    uint32_t *hbg = hist ? hist + 2u * LTC__INVERT_KEYS : NULL, v, w, h;
    uint64_t points = 0, full = 0, bg = 0;
    unsigned workers = ltc_port_workers(port);
    if (!plan || !scene || !scratch)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert plan: NULL argument");
    memset(plan, 0, sizeof *plan);
    if ((st = ltc_invert_config_validate(cfg, err)) != LTC_OK || (st = ltc__invert_check_source(src, err)) != LTC_OK ||
        (st = ltc__invert_check_light(light, err)) != LTC_OK)
        return st;
    if (!scene->mesh)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert plan: the scene has no mesh");
    if ((st = ltc__invert_resolve_domain(cfg, scene->mesh, plan, err)) != LTC_OK)
        return st;
    if ((st = views_first_pass(src, cfg, plan, err)) != LTC_OK)
        return st;
    if (!(plan->median > 0.0f))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG,
                             "invert: the photographs hold no light: the median pixel is not positive (all black, "
                             "negative or not finite)");
    plan->out_of_range = plan->median * 1048576.0f;
    w = plan->width;
    h = plan->height;
    mark = ltc_arena_save(scratch);
    st = ltc_arena_split(scratch, ltc_light_mesh_bytes(light->triangle_count), &gb_arena);
    if (st == LTC_OK)
        st = ltc_light_mesh_alloc(&soup, light->triangle_count, light->model, &gb_arena, err);
    if (st == LTC_OK) {
        soup_geometry(light, &soup);
        plan->locator_bytes = ltc_light_locator_bytes(soup.triangle_count);
        st = ltc_arena_split(scratch, ltc_gbuffer_bytes(w, h, workers), &gb_arena);
    }
    if (st == LTC_OK)
        st = ltc_arena_alloc(scratch, (size_t)w * h, 0, (void **)&flag);
    if (st == LTC_OK && hist)
        st = ltc_arena_alloc_array(scratch, plan->texel_count, sizeof(uint32_t), 0, (void **)&cells_pt);
    if (st == LTC_OK && hist)
        st = ltc_arena_alloc_array(scratch, LTC__INVERT_BG_CELLS, sizeof(uint32_t), 0, (void **)&cells_bg);
    if (st != LTC_OK) {
        ltc_arena_rewind(scratch, mark);
        return ltc_error_set(err, st, "invert plan: %zu scratch bytes needed",
                             plan_scratch(w, h, light->triangle_count, workers, plan->texel_count, hist != NULL));
    }
    if (hist)
        memset(hist, 0, 3u * (size_t)LTC__INVERT_KEYS * sizeof(uint32_t));
    memset(&lo, 0, sizeof lo);
    for (v = 0; v < src->view_count; v++) {
        ltc_invert_view_data view;
        ltc_gbuffer gb;
        uint32_t p, view_points = 0;
        ltc_arena_reset(&gb_arena);
        if ((st = ltc__invert_read_view(src, v, w, h, &view, err)) != LTC_OK) {
            ltc_arena_rewind(scratch, mark);
            return st;
        }
        if ((st = ltc_gbuffer_render(&gb, scene, view.camera, cfg->supersample, port, &gb_arena, err)) != LTC_OK) {
            ltc__invert_release_view(src, v);
            ltc_arena_rewind(scratch, mark);
            return ltc__invert_prefix_error(err, st, "view", (unsigned)v, "G-buffer");
        }
        ltc__invert_mark_points(&gb, flag);
        if (hist)
            ltc__invert_count_cells(plan, cfg, scene->mesh, view.camera, &view, &gb, flag, cells_pt, cells_bg);
        for (p = 0; p < gb.point_count; p++) {
            uint32_t px = gb.pixel[p];
            float cov = gb.coverage[px];
            if (!(cov > 0.0f) || !ltc__invert_pixel_use(&view, px, cov, plan->out_of_range, &lo))
                continue;
            points++;
            view_points++;
            full += cov >= 1.0f;
            if (hist) {
                uint32_t c = ltc__invert_point_cell(plan, cfg, scene->mesh, &gb, p);
                uint32_t key = ltc__invert_sample_key(cfg->seed, v, px, cells_pt[c]);
                if (key < LTC__INVERT_KEYS) {
                    hpt[key]++;
                    hfull[key] += cov >= 1.0f;
                }
            }
        }
        for (p = 0; p < w * h; p++) {
            if (flag[p] || !ltc__invert_pixel_use(&view, p, 0.0f, plan->out_of_range, &lo))
                continue;
            bg++;
            if (hist) {
                float o[3], d[3];
                uint32_t key;
                ltc_camera_ray(view.camera, (float)(p % w) + 0.5f, (float)(p / w) + 0.5f, o, d);
                key = ltc__invert_sample_key(cfg->seed ^ 0xB5u, v, p, cells_bg[ltc__invert_direction_cell(d)]);
                if (key < LTC__INVERT_KEYS)
                    hbg[key]++;
            }
        }
        if (view_points == 0)
            plan->empty_views++;
        ltc__invert_release_view(src, v);
    }
    ltc_arena_rewind(scratch, mark);
    if (hist) /* the histograms stay in the caller's part of the scratch */
        (void)0;
    if (points == 0)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert: no view sees the mesh (check the cameras and the mesh's frame)");
    if (plan->locator_bytes == SIZE_MAX)
        return ltc_error_set(err, LTC_ERR_LIMIT, "invert: the light's locator is too large");
    plan->view_count = src->view_count;
    plan->masked_pixels = (uint32_t)(lo.masked > UINT32_MAX ? UINT32_MAX : lo.masked);
    plan->masked_out_of_range = (uint32_t)(lo.out_of_range > UINT32_MAX ? UINT32_MAX : lo.out_of_range);
    plan->clipped_saturated = (uint32_t)(lo.saturated > UINT32_MAX ? UINT32_MAX : lo.saturated);
    plan->clipped_black = (uint32_t)(lo.black > UINT32_MAX ? UINT32_MAX : lo.black);
    plan->mask_object_only = (uint32_t)(lo.object_only > UINT32_MAX ? UINT32_MAX : lo.object_only);
    plan->mask_mesh_only = (uint32_t)(lo.mesh_only > UINT32_MAX ? UINT32_MAX : lo.mesh_only);
    plan->light_vertices = light->vertex_count;
    plan->light_triangles = light->triangle_count;
    plan->candidate_points = points;
    plan->candidate_full = (uint32_t)(full > UINT32_MAX ? UINT32_MAX : full);
    plan->candidate_background = bg;
    plan->sample_threshold = plan->background_threshold = LTC__INVERT_KEYS;
    plan_counts(plan, cfg, points, full, bg);
    return LTC_OK;
}

/* the thresholds at quota b (x 256) under the caps of cfg */
static uint32_t cap_of(uint32_t b, uint32_t cap)
{
    return cap && b > 256u * cap ? 256u * cap : b;
}

/* the kept counts at quota b */
static void kept_at(const uint32_t *hist, const ltc_invert_config *cfg, uint32_t b, uint64_t *P, uint64_t *F, uint64_t *B)
{
    const uint32_t bp = cap_of(b, cfg->cell_points), bb = cap_of(b, cfg->cell_background);
    uint32_t k;
    *P = *F = *B = 0;
    for (k = 0; k < bp; k++) {
        *P += hist[k];
        *F += hist[LTC__INVERT_KEYS + k];
    }
    for (k = 0; k < bb; k++)
        *B += hist[2u * LTC__INVERT_KEYS + k];
}

ltc_status ltc__invert_plan_fit(ltc_invert_plan *plan, const ltc_invert_config *cfg, const uint32_t *hist,
                                size_t (*bytes)(const ltc_invert_plan *, const void *), const void *user, ltc_error *err)
{
    ltc_invert_plan t;
    uint64_t P, F, B;
    uint32_t lo = 0, hi = LTC__INVERT_KEYS;
    size_t all;
    if (!cfg->max_bytes)
        return LTC_OK;
    if (plan->candidate_points > UINT32_MAX / 2u || plan->candidate_background > UINT32_MAX / 2u)
        all = SIZE_MAX; /* beyond what one arena holds: a sample is needed */
    else
        all = bytes(plan, user);
    plan->unbounded_bytes = all;
    if (all <= cfg->max_bytes)
        return LTC_OK;
    /* the largest quota whose sample fits (the bytes grow with the quota) */
    t = *plan;
    t.sampled = 1; /* a sample's init holds its cell counters (ltc__invert_scratch_bytes): they count */
    plan_counts(&t, cfg, 0, 0, 0);
    if (bytes(&t, user) > cfg->max_bytes)
        return ltc_error_set(err, LTC_ERR_NOMEM,
                             "invert: a memory bound of %zu bytes is below the inversion's fixed part (%zu bytes: the "
                             "light, the texels, the scratch of one view)",
                             (size_t)cfg->max_bytes, bytes(&t, user));
    while (lo < hi) {
        uint32_t mid = lo + (hi - lo + 1u) / 2u;
        kept_at(hist, cfg, mid, &P, &F, &B);
        plan_counts(&t, cfg, P, F, B);
        if (P <= UINT32_MAX / 2u && B <= UINT32_MAX / 2u && bytes(&t, user) <= cfg->max_bytes)
            lo = mid;
        else
            hi = mid - 1u;
    }
    kept_at(hist, cfg, lo, &P, &F, &B);
    if (P == 0)
        return ltc_error_set(err, LTC_ERR_NOMEM,
                             "invert: a memory bound of %zu bytes keeps no object point (%zu bytes hold everything)",
                             (size_t)cfg->max_bytes, all);
    plan_counts(plan, cfg, P, F, B);
    plan->sampled = 1;
    plan->sample_threshold = cap_of(lo, cfg->cell_points);
    plan->background_threshold = cap_of(lo, cfg->cell_background);
    return LTC_OK;
}

static size_t solver_bytes(const ltc_invert_plan *plan, const void *user)
{
    const uintptr_t *u = (const uintptr_t *)user; /* the configuration, the workers */
    return ltc_invert_bytes(plan, (const ltc_invert_config *)u[0], (unsigned)u[1]);
}

ltc_status ltc_invert_plan_compute_source(ltc_invert_plan *plan, const ltc_scene *scene,
                                          const ltc_invert_view_source *views, const ltc_light *light,
                                          const ltc_invert_config *cfg, const ltc_port *port, ltc_arena *scratch,
                                          ltc_error *err)
{
    ltc_arena_mark mark;
    uint32_t *hist = NULL;
    uintptr_t user[2];
    ltc_status st;
    if (!plan || !scratch || !cfg)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert plan: NULL argument");
    mark = ltc_arena_save(scratch);
    if (cfg->max_bytes &&
        (st = ltc_arena_alloc_array(scratch, 3u * (size_t)LTC__INVERT_KEYS, sizeof(uint32_t), 0, (void **)&hist)) != LTC_OK)
        return ltc_error_set(err, st, "invert plan: the scratch holds no histograms of the sample");
    st = ltc__invert_plan_scan(plan, scene, views, light, cfg, port, scratch, hist, err);
    user[0] = (uintptr_t)cfg;
    user[1] = (uintptr_t)(ltc_port_workers(port) > LTC_INVERT_SAMPLE_WORKERS ? ltc_port_workers(port)
                                                                              : LTC_INVERT_SAMPLE_WORKERS);
    if (st == LTC_OK)
        st = ltc__invert_plan_fit(plan, cfg, hist, solver_bytes, user, err);
    ltc_arena_rewind(scratch, mark);
    if (st == LTC_OK && (plan->point_count > UINT32_MAX / 2u || plan->background_count > UINT32_MAX / 2u ||
                         plan->candidate_points > UINT32_MAX / 2u || plan->candidate_background > UINT32_MAX / 2u) &&
        !plan->sampled)
        st = ltc_error_set(err, LTC_ERR_LIMIT, "invert: more than 2^31 points or background pixels (a memory bound "
                           "samples them)");
    return st;
}

ltc_status ltc_invert_plan_compute(ltc_invert_plan *plan, const ltc_scene *scene, const ltc_invert_view *views,
                                   uint32_t view_count, const ltc_light *light, const ltc_invert_config *cfg,
                                   const ltc_port *port, ltc_arena *scratch, ltc_error *err)
{
    ltc_invert_view_source src;
    ltc__invert_array_source(views, view_count, &src);
    return ltc_invert_plan_compute_source(plan, scene, &src, light, cfg, port, scratch, err);
}

/* ---- memory layout ---------------------------------------------------------------------------------- */

size_t ltc__invert_worker_scratch_bytes(uint32_t triangles)
{
    size_t off = 0;
    int k;
    for (k = 0; k < 4; k++)
        off = ltc_arena_next(off, (size_t)triangles * sizeof(float), 0);
    return ltc_arena_next(off, triangles, 0); /* a point's visibility row, decoded */
}

uint32_t ltc__invert_light_rows(const ltc_invert_plan *plan, const ltc_invert_config *cfg)
{
    return cfg->light_rows < plan->full_points ? cfg->light_rows : plan->full_points;
}

/* scratch of the phases (each resets the scratch arena): init (G-buffer, flags, visibility of one view),
 * passes (one scratch per worker), light step (rows and normal matrices) */
size_t ltc__invert_scratch_bytes(const ltc_invert_plan *plan, const ltc_invert_config *cfg, unsigned workers)
{
    size_t init = 0, pass = 0, light = 0, V = plan->light_vertices, T = plan->light_triangles, rows, w;
    size_t ws = ltc__invert_worker_scratch_bytes(plan->light_triangles);
    init = ltc_arena_next(init, ltc_gbuffer_bytes(plan->width, plan->height, workers), LTC_ARENA_BASE_ALIGN);
    init = ltc_arena_next(init, (size_t)plan->width * plan->height, 0);
    if (plan->sampled) { /* the sample's cell counters */
        init = ltc_arena_next(init, (size_t)plan->texel_count * sizeof(uint32_t), 0);
        init = ltc_arena_next(init, (size_t)LTC__INVERT_BG_CELLS * sizeof(uint32_t), 0);
    }
    if (cfg->shadows) { /* the visibility of a chunk of points: their positions and normals, the fractions */
        init = ltc_arena_next(init, 6u * (size_t)LTC__INVERT_VIS_CHUNK * sizeof(float), 0);
        init = ltc_arena_next(init, ltc_visibility_bytes(LTC__INVERT_VIS_CHUNK, plan->light_triangles, workers),
                              LTC_ARENA_BASE_ALIGN);
    }
    pass = ltc_arena_next(pass, (size_t)workers * sizeof(ltc_arena), 0);
    for (w = 0; w < workers; w++)
        pass = ltc_arena_next(pass, ws, LTC_ARENA_BASE_ALIGN);
    pass = ltc_arena_next(pass, ltc_partition_count(plan->point_count, POINT_GRAIN) * sizeof(ltc_status), 0);
    rows = ltc__invert_light_rows(plan, cfg);
    light = pass; /* the rows are computed by a pass */
    light = ltc_arena_next(light, rows * V * 2u * sizeof(float), 0);      /* diffuse and specular rows */
    light = ltc_arena_next(light, rows * 7u * sizeof(float), 0);          /* weight, alpha[3], beta[3] */
    light = ltc_arena_next(light, rows * sizeof(uint32_t), 0);            /* the rows' points */
    light = ltc_arena_next(light, (size_t)plan->full_points * sizeof(uint32_t), 0); /* the draw */
    light = ltc_arena_next(light, 3u * V * V * sizeof(double), 0);        /* normal matrices */
    light = ltc_arena_next(light, 3u * V * sizeof(double), 0);            /* right-hand sides */
    light = ltc_arena_next(light, 3u * V * sizeof(double), 0);            /* gradients */
    if (plan->exposure_unknowns)
        light = ltc_arena_next(light, ltc__invert_exposure_work_bytes(plan), 0);
    (void)T;
    if (plan->exposure_unknowns) /* the exposures' first estimate */
        init = init > ltc__invert_exposure_initial_bytes(plan) ? init : ltc__invert_exposure_initial_bytes(plan);
    if (plan->domain == LTC_INVERT_DOMAIN_VERTEX) /* the vertices sorted by position (the welded pairs) */
        init = init > (size_t)plan->texel_count * sizeof(uint32_t) ? init : (size_t)plan->texel_count * sizeof(uint32_t);
    if (cfg->fill_unseen && ltc__invert_fill_scratch_bytes(plan) > init) /* the fill of the unseen texels */
        init = ltc__invert_fill_scratch_bytes(plan);
    if (ltc__invert_confidence_scratch_bytes(plan) > init) /* ltc_invert_confidence */
        init = ltc__invert_confidence_scratch_bytes(plan);
    return init > light ? init : light;
}

int ltc__invert_layout(ltc_invert *inv, const ltc_invert_plan *plan, const ltc_invert_config *cfg, ltc__invert_slot *s)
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
        SLOT(&d->visibility, P * ltc__invert_visibility_row(plan->light_triangles, plan->visibility_bits), 1u);
    SLOT(&d->diffuse, P * 3u * ltc__invert_diffuse_knots(cfg), sizeof(float));
    SLOT(&d->knot_r, P, sizeof(float));
    SLOT(&d->knot_delta, P, sizeof(float));
    SLOT(&d->knot_spec, P * 9u, sizeof(float));
    SLOT(&d->knot_fresnel, P * 6u, sizeof(float));
    SLOT(&d->bg_vertex, B * 3u, sizeof(uint32_t));
    SLOT(&d->bg_weight, B * 3u, sizeof(float));
    SLOT(&d->bg_target, B * 3u, sizeof(float));
    SLOT(&d->bg_direction, B * 3u, sizeof(float));
    SLOT(&d->bg_loss_weight, B, sizeof(float));
    SLOT(&d->light_seen, V, sizeof(float));
    SLOT(&d->light_object, V, sizeof(float));
    for (k = 0; k < LTC_INVERT_CHANNELS; k++) {
        SLOT(&d->texels[k], X, sizeof(float));
        SLOT(&d->adam_m[k], X, sizeof(float));
        SLOT(&d->adam_v[k], X, sizeof(float));
        SLOT(&d->grad[k], X, sizeof(float));
        SLOT(&d->hess[k], X, sizeof(float));
    }
    SLOT(&d->rough0, X, sizeof(float));
    if (cfg->validation_every)
        for (k = 0; k < LTC_INVERT_CHANNELS; k++)
            SLOT(&d->saved[k], X, sizeof(float));
    if (plan->domain == LTC_INVERT_DOMAIN_VERTEX)
        SLOT(&d->pairs, (size_t)plan->pair_capacity * 2u, sizeof(uint32_t));
    SLOT(&d->texel_seen, X, sizeof(float));
    SLOT(&d->point_grad, P * LTC_INVERT_CHANNELS, sizeof(float));
    SLOT(&d->point_hess, P * LTC_INVERT_CHANNELS, sizeof(float));
    SLOT(&d->point_loss, P * 2u, sizeof(float));
    SLOT(&d->exposure_scale, (size_t)plan->view_count * 3u, sizeof(float));
    SLOT(&d->exposure_solved, plan->view_count, 1u);
    if (plan->exposure_unknowns) {
        for (k = 0; k < 3; k++)
            SLOT(&d->raw_target[k], P, sizeof(float));
        SLOT(&d->bg_raw, B * 3u, sizeof(float));
    }
    SLOT(&d->view_first_point, (size_t)plan->view_count + 1u, sizeof(uint32_t));
    SLOT(&d->view_first_bg, (size_t)plan->view_count + 1u, sizeof(uint32_t));
#undef SLOT
    return n;
}

size_t ltc_invert_bytes(const ltc_invert_plan *plan, const ltc_invert_config *cfg, unsigned workers)
{
    ltc__invert_slot s[LTC__INVERT_MAX_SLOTS];
    size_t off = 0, loc, soup;
    int n, i;
    if (!plan || !cfg || plan->light_triangles == 0 || workers == 0)
        return SIZE_MAX;
    n = ltc__invert_layout(NULL, plan, cfg, s);
    soup = ltc_light_mesh_bytes(plan->light_triangles);
    loc = plan->locator_bytes;
    off = ltc_arena_next(off, sizeof(struct ltc_invert), 0); /* the solver itself */
    off = ltc_arena_next(off, soup, LTC_ARENA_BASE_ALIGN);
    off = ltc_arena_next(off, loc, LTC_ARENA_BASE_ALIGN);
    for (i = 0; i < n; i++) {
        if (s[i].size && s[i].count > SIZE_MAX / s[i].size)
            return SIZE_MAX;
        off = ltc_arena_next(off, s[i].count * s[i].size, 0);
    }
    return ltc_arena_next(off, ltc__invert_scratch_bytes(plan, cfg, workers), LTC_ARENA_BASE_ALIGN);
}

/* ---- accessors ---------------------------------------------------------------------------------------- */

const ltc_invert_config *ltc_invert_get_config(const ltc_invert *inv) { return inv ? &inv->cfg : NULL; }
const ltc_invert_plan *ltc_invert_get_plan(const ltc_invert *inv) { return inv ? &inv->plan : NULL; }
uint32_t ltc_invert_get_step(const ltc_invert *inv) { return inv ? inv->step : 0u; }
const ltc_invert_progress *ltc_invert_get_progress(const ltc_invert *inv) { return inv ? &inv->last : NULL; }
uint32_t ltc_invert_get_texels_seen(const ltc_invert *inv) { return inv ? inv->texels_seen : 0u; }
const float *ltc_invert_get_texel_weights(const ltc_invert *inv) { return inv ? inv->texel_seen : NULL; }
float ltc_invert_get_smoothness(const ltc_invert *inv) { return inv ? inv->smoothness : 0.0f; }
void ltc_invert_get_choice(const ltc_invert *inv, ltc_invert_choice *out)
{
    if (!out)
        return;
    if (inv)
        *out = inv->choice;
    else
        memset(out, 0, sizeof *out);
}
const ltc_light *ltc_invert_get_light(const ltc_invert *inv) { return inv ? inv->light : NULL; }

void ltc__invert_plan_for_light(const ltc_invert_plan *from, uint32_t vertices, uint32_t triangles,
                                const ltc_invert_config *cfg, ltc_invert_plan *out)
{
    *out = *from;
    out->light_vertices = vertices;
    out->light_triangles = triangles;
    out->locator_bytes = ltc_light_locator_bytes(triangles);
    out->visibility_bits = ltc__invert_visibility_bits(cfg->shadows, cfg->shadow_rays);
    out->visibility_bytes = (size_t)from->point_count * ltc__invert_visibility_row(triangles, out->visibility_bits);
}
