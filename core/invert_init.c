/* core/invert_init.c -- building what the geometry determines: points, footprints, visibility, background
 * weights, the vertex domain's smoothness pairs, the initial state (include/ltcir/invert.h). */
#include <math.h>
#include <string.h>

#include "internal.h"
#include "invert_internal.h"
#include "ltcir/brdf.h"
#include "ltcir/invert.h"
#include "ltcir/texture.h"
#include "vec.h"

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

/* the chunk of points whose visibility is computed together: their positions and geometric normals, as a
 * G-buffer of those points alone (ltc_visibility_compute reads no other field) */
typedef struct vis_chunk {
    float *pos[3], *gn[3];
    size_t n, first;             /* points gathered; the index of the first */
    ltc_arena arena;             /* ltc_visibility_bytes of a chunk */
} vis_chunk;

static ltc_status vis_flush(ltc_invert *inv, vis_chunk *c, ltc_error *err)
{
    ltc_gbuffer g;
    ltc_visibility vis;
    ltc_status st;
    int k;
    if (c->n == 0)
        return LTC_OK;
    memset(&g, 0, sizeof g);
    g.point_count = (uint32_t)c->n;
    for (k = 0; k < 3; k++) {
        g.position[k] = c->pos[k];
        g.geometric_normal[k] = c->gn[k];
    }
    ltc_arena_reset(&c->arena);
    st = ltc_visibility_compute(&vis, inv->scene, &g, &inv->soup, inv->cfg.shadow_rays, inv->port, &c->arena, err);
    if (st == LTC_OK && ltc__invert_pack_visibility(inv, c->first, vis.fraction, c->n) != LTC_OK)
        st = ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert init: a visibility fraction %u rays cannot give (internal)",
                           (unsigned)inv->cfg.shadow_rays);
    c->first += c->n;
    c->n = 0;
    return st;
}

/* The views, one at a time: the points and background pixels the plan keeps (its sample), their data, the
 * points' visibility in chunks; the raw photograph values in the targets (the exposures divide them out after). */
static ltc_status read_views(ltc_invert *inv, const ltc_invert_view_source *src, size_t *nP, size_t *nB, size_t *nF,
                             ltc_error *err)
{
    const ltc_invert_plan *plan = &inv->plan;
    const ltc_invert_config *cfg = &inv->cfg;
    const ltc_scene *scene = inv->scene;
    const unsigned workers = ltc_port_workers(inv->port);
    const uint32_t w = plan->width, h = plan->height;
    const uint32_t thr = plan->sampled ? plan->sample_threshold : LTC__INVERT_KEYS + 1u;
    const uint32_t thr_bg = plan->sampled ? plan->background_threshold : LTC__INVERT_KEYS + 1u;
    size_t P = 0, B = 0, F = 0;
    uint32_t v;
    int k;
    ltc_status st = LTC_OK;
    for (v = 0; v < plan->view_count && st == LTC_OK; v++) {
        ltc_invert_view_data view;
        const ltc_camera *cam;
        ltc_gbuffer gb;
        ltc_arena gba;
        vis_chunk vc;
        uint8_t *flag = NULL;
        uint32_t *cells_pt = NULL, *cells_bg = NULL, p, px;
        ltc_arena_reset(&inv->scratch);
        memset(&vc, 0, sizeof vc);
        if ((st = ltc__invert_read_view(src, v, w, h, &view, err)) != LTC_OK)
            return st;
        cam = view.camera;
        st = ltc_arena_split(&inv->scratch, ltc_gbuffer_bytes(w, h, workers), &gba);
        if (st == LTC_OK)
            st = ltc_arena_alloc(&inv->scratch, (size_t)w * h, 0, (void **)&flag);
        if (st == LTC_OK && plan->sampled)
            st = ltc_arena_alloc_array(&inv->scratch, plan->texel_count, sizeof(uint32_t), 0, (void **)&cells_pt);
        if (st == LTC_OK && plan->sampled)
            st = ltc_arena_alloc_array(&inv->scratch, LTC__INVERT_BG_CELLS, sizeof(uint32_t), 0, (void **)&cells_bg);
        for (k = 0; st == LTC_OK && cfg->shadows && k < 3; k++) {
            st = ltc_arena_alloc_array(&inv->scratch, LTC__INVERT_VIS_CHUNK, sizeof(float), 0, (void **)&vc.pos[k]);
            if (st == LTC_OK)
                st = ltc_arena_alloc_array(&inv->scratch, LTC__INVERT_VIS_CHUNK, sizeof(float), 0, (void **)&vc.gn[k]);
        }
        if (st == LTC_OK && cfg->shadows)
            st = ltc_arena_split(&inv->scratch, ltc_visibility_bytes(LTC__INVERT_VIS_CHUNK, plan->light_triangles, workers),
                                 &vc.arena);
        if (st == LTC_OK)
            st = ltc_gbuffer_render(&gb, scene, cam, cfg->supersample, inv->port, &gba, err);
        if (st != LTC_OK) {
            ltc__invert_release_view(src, v);
            return ltc__invert_prefix_error(err, st, "view", (unsigned)v, "G-buffer");
        }
        ltc__invert_exposure_view(inv, v, &view);
        ltc__invert_mark_points(&gb, flag);
        if (plan->sampled)
            ltc__invert_count_cells(plan, cfg, scene->mesh, cam, &view, &gb, flag, cells_pt, cells_bg);
        inv->view_first_point[v] = (uint32_t)P;
        inv->view_first_bg[v] = (uint32_t)B;
        vc.first = P;
        for (p = 0; p < gb.point_count && st == LTC_OK; p++) {
            const float *y;
            float o[3], d[3], cov;
            uint32_t pix = gb.pixel[p];
            cov = gb.coverage[pix];
            if (!(cov > 0.0f) || !ltc__invert_pixel_use(&view, pix, cov, plan->out_of_range, NULL))
                continue;
            if (plan->sampled &&
                ltc__invert_sample_key(cfg->seed, v, pix, cells_pt[ltc__invert_point_cell(plan, cfg, scene->mesh, &gb, p)]) >=
                    thr)
                continue;
            if (P >= plan->point_count) {
                st = ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert init: the plan is of other views");
                break;
            }
            y = view.image->data + (size_t)pix * view.image->channels;
            for (k = 0; k < 3; k++) {
                inv->normal[k][P] = gb.normal[k][p];
                inv->view[k][P] = gb.view[k][p];
                inv->target[k][P] = y[k];
                if (inv->raw_target[k])
                    inv->raw_target[k][P] = y[k];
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
            if (cfg->shadows) {
                for (k = 0; k < 3; k++) {
                    vc.pos[k][vc.n] = gb.position[k][p];
                    vc.gn[k][vc.n] = gb.geometric_normal[k][p];
                }
                if (++vc.n == LTC__INVERT_VIS_CHUNK)
                    st = vis_flush(inv, &vc, err);
            }
            P++;
        }
        if (st == LTC_OK && cfg->shadows)
            st = vis_flush(inv, &vc, err);
        for (px = 0; px < w * h && st == LTC_OK; px++) {
            const float *y = view.image->data + (size_t)px * view.image->channels;
            float o[3], d[3];
            if (flag[px] || !ltc__invert_pixel_use(&view, px, 0.0f, plan->out_of_range, NULL))
                continue;
            ltc_camera_ray(cam, (float)(px % w) + 0.5f, (float)(px / w) + 0.5f, o, d);
            if (plan->sampled &&
                ltc__invert_sample_key(cfg->seed ^ 0xB5u, v, px, cells_bg[ltc__invert_direction_cell(d)]) >= thr_bg)
                continue;
            if (B >= plan->background_count) {
                st = ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert init: the plan is of other views");
                break;
            }
            memcpy(inv->bg_direction + 3u * B, d, sizeof d);
            if (!background_weights(inv, d, inv->bg_vertex + 3u * B, inv->bg_weight + 3u * B)) {
                memset(inv->bg_vertex + 3u * B, 0, 3u * sizeof(uint32_t));
                memset(inv->bg_weight + 3u * B, 0, 3u * sizeof(float));
            }
            for (k = 0; k < 3; k++) {
                inv->bg_target[3u * B + (size_t)k] = y[k];
                if (inv->bg_raw)
                    inv->bg_raw[3u * B + (size_t)k] = y[k];
            }
            B++;
        }
        ltc__invert_release_view(src, v);
    }
    inv->view_first_point[plan->view_count] = (uint32_t)P;
    inv->view_first_bg[plan->view_count] = (uint32_t)B;
    ltc_arena_reset(&inv->scratch);
    *nP = P;
    *nB = B;
    *nF = F;
    return st;
}

ltc_status ltc_invert_init_source(ltc_invert **out, const ltc_invert_plan *plan, const ltc_scene *scene,
                                  const ltc_invert_view_source *views, ltc_light *light, const ltc_mapper *mapper,
                                  ltc_simd_backend backend, const ltc_invert_config *cfg, const ltc_port *port,
                                  ltc_arena *arena, ltc_error *err)
{
    ltc__invert_slot s[LTC__INVERT_MAX_SLOTS];
    ltc_invert *inv;
    unsigned workers = ltc_port_workers(port);
    size_t need, P = 0, B = 0, F = 0, X, i;
    ltc_arena_mark mark;
    ltc_status st;
    uint32_t t;
    int n, k;
    if (!out || !plan || !scene || !light || !mapper || !arena)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert init: NULL argument");
    *out = NULL;
    if ((st = ltc_invert_config_validate(cfg, err)) != LTC_OK || (st = ltc__invert_check_source(views, err)) != LTC_OK ||
        (st = ltc__invert_check_light(light, err)) != LTC_OK)
        return st;
    if (plan->view_count != views->view_count || plan->light_triangles != light->triangle_count ||
        plan->light_vertices != light->vertex_count || plan->width == 0 || plan->height == 0 ||
        plan->visibility_bits != ltc__invert_visibility_bits(cfg->shadows, cfg->shadow_rays) ||
        (plan->sampled && (plan->sample_threshold > LTC__INVERT_KEYS || plan->background_threshold > LTC__INVERT_KEYS)))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert init: the plan is of other views or another light");
    {
        ltc_invert_plan d;
        memset(&d, 0, sizeof d);
        if (!scene->mesh || (st = ltc__invert_resolve_domain(cfg, scene->mesh, &d, err)) != LTC_OK)
            return scene->mesh ? st : ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert init: the scene has no mesh");
        if (d.domain != plan->domain || d.texel_count != plan->texel_count || d.pair_capacity != plan->pair_capacity)
            return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert init: the plan is of another mesh or material domain");
    }
    if (mapper->brdf != cfg->brdf)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG,
                             "invert init: the mapper gives the lobes of the %s model, the configuration asks for %s",
                             ltc_brdf_model_name(mapper->brdf) ? ltc_brdf_model_name(mapper->brdf) : "an unknown",
                             ltc_brdf_model_name(cfg->brdf));
    need = ltc_invert_bytes(plan, cfg, workers);
    if (need == SIZE_MAX || ltc_arena_remaining(arena) < need)
        return ltc_error_set(err, LTC_ERR_NOMEM, "invert: the arena has %zu bytes free, %zu needed",
                             ltc_arena_remaining(arena), need);
    mark = ltc_arena_save(arena);
    if ((st = ltc_arena_alloc(arena, sizeof *inv, 0, (void **)&inv)) != LTC_OK)
        return ltc__invert_prefix_error(err, st, "init", ~0u, "arena");
    memset(inv, 0, sizeof *inv);
    inv->cfg = *cfg;
    inv->plan = *plan;
    inv->scene = scene;
    inv->mapper = mapper;
    inv->backend = backend;
    inv->port = port;
    inv->light = light;
    inv->diffuse_knots = ltc__invert_diffuse_knots(cfg);
    inv->smoothness = cfg->texture_smoothness;
    X = plan->texel_count;
    inv->vis_row = ltc__invert_visibility_row(plan->light_triangles, plan->visibility_bits);
    ltc__invert_visibility_codes(cfg->shadow_rays, inv->vis_code, inv->vis_value);
    /* the layout of ltc_invert_bytes, in its order */
    st = ltc_light_mesh_alloc(&inv->soup, plan->light_triangles, light->model, arena, err);
    for (i = 0; st == LTC_OK && i < 3u * light->vertex_count; i++)
        light->radiance[i] = 0.0f;
    if (st == LTC_OK)
        st = ltc_light_to_mesh(light, &inv->soup, plan->light_triangles, err);
    if (st == LTC_OK && ltc_light_locator_bytes(inv->soup.triangle_count) != plan->locator_bytes)
        st = ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert init: the plan is of another light");
    if (st == LTC_OK)
        st = ltc_light_locator_build(&inv->locator, &inv->soup, arena, err);
    n = ltc__invert_layout(inv, plan, cfg, s);
    for (k = 0; st == LTC_OK && k < n; k++)
        st = ltc_arena_alloc_array(arena, s[k].count, s[k].size, 0, s[k].ptr);
    if (st == LTC_OK)
        st = ltc_arena_split(arena, ltc__invert_scratch_bytes(plan, cfg, workers), &inv->scratch);
    if (st != LTC_OK) {
        ltc_arena_rewind(arena, mark);
        return ltc__invert_prefix_error(err, st, "init", ~0u, "arena");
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
    if ((st = read_views(inv, views, &P, &B, &F, err)) != LTC_OK) {
        ltc_arena_rewind(arena, mark);
        return st;
    }
    if (P != plan->point_count || B != plan->background_count || F != plan->full_points) {
        ltc_arena_rewind(arena, mark);
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert init: the plan is of other views");
    }
    /* the exposures divided out, then the loss weights */
    ltc__invert_exposure_normalise(inv);
    if (plan->exposure_unknowns)
        ltc__invert_exposure_initial(inv);
    ltc__invert_exposure_apply(inv);
    ltc__invert_light_seen(inv);
    if (plan->domain == LTC_INVERT_DOMAIN_VERTEX) {
        uint32_t *order;
        if ((st = ltc_arena_alloc_array(&inv->scratch, X, sizeof(uint32_t), 0, (void **)&order)) != LTC_OK) {
            ltc_arena_rewind(arena, mark);
            return ltc__invert_prefix_error(err, st, "init", ~0u, "arena");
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
    if ((st = ltc__invert_light_changed(inv, err)) != LTC_OK) {
        ltc_arena_rewind(arena, mark);
        return st;
    }
    inv->last.total_steps = ltc_invert_total_steps(cfg);
    *out = inv;
    return LTC_OK;
}

ltc_status ltc_invert_init(ltc_invert **out, const ltc_invert_plan *plan, const ltc_scene *scene,
                           const ltc_invert_view *views, uint32_t view_count, ltc_light *light,
                           const ltc_mapper *mapper, ltc_simd_backend backend, const ltc_invert_config *cfg,
                           const ltc_port *port, ltc_arena *arena, ltc_error *err)
{
    ltc_invert_view_source src;
    ltc__invert_array_source(views, view_count, &src);
    return ltc_invert_init_source(out, plan, scene, &src, light, mapper, backend, cfg, port, arena, err);
}
