/* core/gbuffer.c -- the surface sample of each pixel of a camera view (include/ltcir/scene.h).
 *
 * Two passes through the port over a fixed partition of the pixels (GB_GRAIN pixels per task, row-major):
 * the first traces each pixel's rays and keeps its hit (triangle, barycentrics) in arena scratch and the
 * task's count of covered pixels; prefix sums of the counts (in task order, on the calling thread) give each
 * task its first point; the second pass writes the points' attributes. So points are in pixel order and the
 * result does not depend on the worker count or the order tasks run in.
 */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "ltcir/scene.h"
#include "ltcir/texture.h"
#include "vec.h"

#define GB_GRAIN 64u
#define GB_FLOAT_ARRAYS 22 /* coverage, position 3, geometric normal 3, normal 3, view 3, uv 2, base 3, r, m,
                             barycentric 2 */

typedef struct gb_job {
    const ltc_scene *scene;
    const ltc_camera *cam;
    unsigned ss;
    size_t pixels;
    float cam_origin[3];
    ltc_gbuffer *gb;
    uint32_t *hit_tri; /* per pixel: the triangle, UINT32_MAX for none */
    float *hit_b1, *hit_b2;
    uint32_t *task_first; /* per task: covered pixels, then (prefix sums) the task's first point */
} gb_job;

/* ---- sizes ---------------------------------------------------------------------------------------------- */

static size_t add_cost(size_t at, size_t count, size_t elem)
{
    size_t c;
    if (at == SIZE_MAX || (elem && count > SIZE_MAX / elem))
        return SIZE_MAX;
    c = ltc_arena_cost(at, count * elem, 0);
    return c > SIZE_MAX - at ? SIZE_MAX : at + c;
}

size_t ltc_gbuffer_bytes(uint32_t width, uint32_t height, unsigned workers)
{
    size_t n = (size_t)width * (size_t)height, at = 0;
    int k;
    (void)workers; /* no per-worker memory */
    if (width == 0 || height == 0 || n / width != height || n > UINT32_MAX)
        return SIZE_MAX;
    at = add_cost(at, n, sizeof(float));    /* coverage */
    at = add_cost(at, n, sizeof(uint32_t)); /* pixel */
    for (k = 1; k < GB_FLOAT_ARRAYS; k++)
        at = add_cost(at, n, sizeof(float));
    at = add_cost(at, n, sizeof(uint32_t)); /* triangle */
    /* scratch */
    at = add_cost(at, n, sizeof(uint32_t));
    at = add_cost(at, n, sizeof(float));
    at = add_cost(at, n, sizeof(float));
    at = add_cost(at, ltc_partition_count(n, GB_GRAIN), sizeof(uint32_t));
    return at;
}

/* ---- pass 1: rays --------------------------------------------------------------------------------------- */

static void trace_task(void *arg, size_t task, unsigned worker)
{
    gb_job *j = (gb_job *)arg;
    const ltc_bvh *bvh = &j->scene->bvh;
    uint32_t W = j->cam->width, covered = 0;
    unsigned s = j->ss, a, b;
    int odd = (int)(s & 1u);
    size_t px, begin, end;
    (void)worker;
    ltc_partition_range(j->pixels, GB_GRAIN, task, &begin, &end);
    for (px = begin; px < end; px++) {
        uint32_t row = (uint32_t)(px / W), col = (uint32_t)(px % W), hits = 0, best_d2 = UINT32_MAX;
        float o[3], d[3];
        ltc_ray_hit centre, h, pick;
        int centre_hit;
        ltc_camera_ray(j->cam, (float)col + 0.5f, (float)row + 0.5f, o, d);
        centre_hit = ltc_bvh_intersect(bvh, o, d, 0.0f, FLT_MAX, &centre);
        pick = centre;
        for (a = 0; a < s; a++)
            for (b = 0; b < s; b++) {
                int hit;
                if (odd && a == s / 2u && b == s / 2u) { /* the centre ray itself */
                    hit = centre_hit;
                    h = centre;
                } else {
                    ltc_camera_ray(j->cam, (float)col + ((float)b + 0.5f) / (float)s,
                                   (float)row + ((float)a + 0.5f) / (float)s, o, d);
                    hit = ltc_bvh_intersect(bvh, o, d, 0.0f, FLT_MAX, &h);
                }
                if (!hit)
                    continue;
                hits++;
                if (!centre_hit) { /* the hitting subsample nearest the centre, first in row-major order on ties */
                    uint32_t dx = 2u * b + 1u > s ? 2u * b + 1u - s : s - 2u * b - 1u;
                    uint32_t dy = 2u * a + 1u > s ? 2u * a + 1u - s : s - 2u * a - 1u;
                    if (dx * dx + dy * dy < best_d2)
                        best_d2 = dx * dx + dy * dy, pick = h;
                }
            }
        j->gb->coverage[px] = (float)hits / (float)(s * s);
        if (centre_hit || hits) {
            j->hit_tri[px] = pick.triangle;
            j->hit_b1[px] = pick.b1;
            j->hit_b2[px] = pick.b2;
            covered++;
        } else {
            j->hit_tri[px] = UINT32_MAX;
        }
    }
    j->task_first[task] = covered;
}

/* ---- pass 2: surface attributes ------------------------------------------------------------------------- */

static float clamp01(float x) { return x > 0.0f ? (x < 1.0f ? x : 1.0f) : 0.0f; }

static int tex_usable(const ltc_mesh *m, const ltc_texture_ref *r)
{
    const ltc_image *im;
    if (r->image < 0 || (uint32_t)r->image >= m->texture_count)
        return 0;
    im = &m->textures[r->image];
    return im->data && im->width && im->height && im->channels >= 1u && im->channels <= 4u;
}

/* sample a texture; linear data (metallic-roughness, normals) ignore the image's sRGB flag */
static void tex_sample(const ltc_image *img, const ltc_texture_ref *r, int linear, const float uv[2], float out[4])
{
    ltc_image im = *img;
    if (linear)
        im.encoding = LTC_IMAGE_LINEAR;
    out[0] = out[1] = out[2] = 0.0f;
    out[3] = 1.0f;
    ltc_texture_sample(&im, (ltc_wrap_mode)r->wrap_s, (ltc_wrap_mode)r->wrap_t, uv[0], uv[1], out);
    if (im.channels < 3u)
        out[1] = out[2] = out[0];
}

void ltc_material_sample(const ltc_mesh *mesh, const ltc_material *mat, const float uv[2], float base[3],
                         float *roughness, float *metallic)
{
    float tx[4];
    int k;
    for (k = 0; k < 3; k++)
        base[k] = mat->base_color[k];
    *roughness = mat->roughness;
    *metallic = mat->metallic;
    if (tex_usable(mesh, &mat->base_color_texture)) {
        tex_sample(&mesh->textures[mat->base_color_texture.image], &mat->base_color_texture, 0, uv, tx);
        for (k = 0; k < 3; k++)
            base[k] *= tx[k];
    }
    if (tex_usable(mesh, &mat->metallic_roughness_texture) &&
        mesh->textures[mat->metallic_roughness_texture.image].channels >= 3u) {
        tex_sample(&mesh->textures[mat->metallic_roughness_texture.image], &mat->metallic_roughness_texture, 1, uv, tx);
        *roughness *= tx[1];
        *metallic *= tx[2];
    }
}

/* tangent-space normal map (glTF: +x along +u, +y towards the image's top, i.e. along -v) on a per-triangle
 * tangent frame from the uv derivatives, orthogonalised against the shading normal n (updated in place) */
static void apply_normal_map(const float *p[3], const float *uv[3], const float tn[3], float n[3])
{
    float e1[3], e2[3], t[3], bv[3], tt[3], bt[3], m[3], q, sgn, r;
    float du1 = uv[1][0] - uv[0][0], dv1 = uv[1][1] - uv[0][1], du2 = uv[2][0] - uv[0][0], dv2 = uv[2][1] - uv[0][1];
    int k;
    r = du1 * dv2 - du2 * dv1;
    if (!(fabsf(r) > 1e-20f) || r - r != 0.0f)
        return;
    r = 1.0f / r;
    for (k = 0; k < 3; k++) {
        e1[k] = p[1][k] - p[0][k];
        e2[k] = p[2][k] - p[0][k];
        t[k] = (e1[k] * dv2 - e2[k] * dv1) * r;  /* dp/du */
        bv[k] = (e2[k] * du1 - e1[k] * du2) * r; /* dp/dv */
    }
    q = ltc__dot3(n, t);
    for (k = 0; k < 3; k++)
        tt[k] = t[k] - n[k] * q;
    if (!ltc__normalize3(tt, tt))
        return;
    ltc__cross3(n, tt, bt);
    sgn = ltc__dot3(bt, bv) > 0.0f ? -1.0f : 1.0f; /* the map's +y is along -dp/dv */
    for (k = 0; k < 3; k++)
        m[k] = tt[k] * tn[0] + sgn * bt[k] * tn[1] + n[k] * tn[2];
    if (ltc__normalize3(m, m))
        n[0] = m[0], n[1] = m[1], n[2] = m[2];
}

void ltc_scene_surface(const ltc_scene *scene, uint32_t tri, float b1, float b2, const float eye[3],
                       ltc_surface_point *out)
{
    const ltc_mesh *mesh = scene->mesh;
    ltc_material def;
    uint32_t prim, vi[3];
    const ltc_material *mat = &def;
    const float *p[3], *uvp[3];
    float w[3], pos[3], e1[3], e2[3], ng[3], n[3], view[3], uv[2] = {0.0f, 0.0f}, base[3], rough, metal, tx[4];
    int k, c, has_n, has_uv, has_col, has_rm;
    ltc_material_default(&def);
    prim = scene->triangle_primitive[tri];
    if (prim != LTC_SCENE_NO_PRIMITIVE && mesh->primitives[prim].material >= 0)
        mat = &mesh->materials[mesh->primitives[prim].material];
    has_n = mesh->normals && (prim == LTC_SCENE_NO_PRIMITIVE || mesh->primitives[prim].has_normals);
    has_uv = mesh->uvs && (prim == LTC_SCENE_NO_PRIMITIVE || mesh->primitives[prim].has_uvs);
    has_col = mesh->colors && (prim == LTC_SCENE_NO_PRIMITIVE || mesh->primitives[prim].has_colors);
    has_rm = mesh->roughness_metallic && (prim == LTC_SCENE_NO_PRIMITIVE || mesh->primitives[prim].has_roughness_metallic);
    w[1] = b1;
    w[2] = b2;
    w[0] = 1.0f - w[1] - w[2];
    for (c = 0; c < 3; c++) {
        vi[c] = mesh->indices[3u * (size_t)tri + (unsigned)c];
        p[c] = mesh->positions + 3u * (size_t)vi[c];
        uvp[c] = has_uv ? mesh->uvs + 2u * (size_t)vi[c] : NULL;
    }
    for (k = 0; k < 3; k++) {
        pos[k] = w[0] * p[0][k] + w[1] * p[1][k] + w[2] * p[2][k];
        e1[k] = p[1][k] - p[0][k];
        e2[k] = p[2][k] - p[0][k];
        view[k] = eye[k] - pos[k];
    }
    ltc__cross3(e1, e2, ng);
    if (!ltc__normalize3(view, view)) /* cannot happen for t > 0; keep the point usable */
        view[0] = 0.0f, view[1] = 0.0f, view[2] = 1.0f;
    if (!ltc__normalize3(ng, ng))
        ng[0] = view[0], ng[1] = view[1], ng[2] = view[2];
    n[0] = ng[0], n[1] = ng[1], n[2] = ng[2];
    if (has_n) {
        float s[3];
        for (k = 0; k < 3; k++)
            s[k] = w[0] * mesh->normals[3u * (size_t)vi[0] + (unsigned)k] + w[1] * mesh->normals[3u * (size_t)vi[1] + (unsigned)k] +
                   w[2] * mesh->normals[3u * (size_t)vi[2] + (unsigned)k];
        if (ltc__normalize3(s, s))
            n[0] = s[0], n[1] = s[1], n[2] = s[2];
    }
    if (has_uv)
        for (k = 0; k < 2; k++)
            uv[k] = w[0] * uvp[0][k] + w[1] * uvp[1][k] + w[2] * uvp[2][k];
    if (has_uv && tex_usable(mesh, &mat->normal_texture) && mesh->textures[mat->normal_texture.image].channels >= 3u) {
        float tn[3];
        tex_sample(&mesh->textures[mat->normal_texture.image], &mat->normal_texture, 1, uv, tx);
        tn[0] = (2.0f * tx[0] - 1.0f) * mat->normal_scale;
        tn[1] = (2.0f * tx[1] - 1.0f) * mat->normal_scale;
        tn[2] = 2.0f * tx[2] - 1.0f;
        if (ltc__normalize3(tn, tn))
            apply_normal_map(p, uvp, tn, n);
    }
    if (ltc__dot3(ng, view) < 0.0f) /* face the viewer; the shading normal follows */
        for (k = 0; k < 3; k++)
            ng[k] = -ng[k], n[k] = -n[k];
    if (has_uv)
        ltc_material_sample(mesh, mat, uv, base, &rough, &metal);
    else {
        for (k = 0; k < 3; k++)
            base[k] = mat->base_color[k];
        rough = mat->roughness;
        metal = mat->metallic;
    }
    if (has_col) /* COLOR_0 rgb (its alpha is ignored, like the material's) */
        for (k = 0; k < 3; k++)
            base[k] *= w[0] * mesh->colors[4u * (size_t)vi[0] + (unsigned)k] +
                       w[1] * mesh->colors[4u * (size_t)vi[1] + (unsigned)k] +
                       w[2] * mesh->colors[4u * (size_t)vi[2] + (unsigned)k];
    if (has_rm) {
        const float *r0 = mesh->roughness_metallic + 2u * (size_t)vi[0];
        const float *r1 = mesh->roughness_metallic + 2u * (size_t)vi[1];
        const float *r2 = mesh->roughness_metallic + 2u * (size_t)vi[2];
        rough *= w[0] * r0[0] + w[1] * r1[0] + w[2] * r2[0];
        metal *= w[0] * r0[1] + w[1] * r1[1] + w[2] * r2[1];
    }
    for (k = 0; k < 3; k++) {
        out->position[k] = pos[k];
        out->geometric_normal[k] = ng[k];
        out->normal[k] = n[k];
        out->view[k] = view[k];
        out->material.base_color[k] = clamp01(base[k]);
    }
    out->uv[0] = uv[0];
    out->uv[1] = uv[1];
    out->material.roughness = clamp01(rough);
    out->material.metallic = clamp01(metal);
}

static void shade_task(void *arg, size_t task, unsigned worker)
{
    gb_job *j = (gb_job *)arg;
    ltc_gbuffer *gb = j->gb;
    uint32_t slot = j->task_first[task];
    size_t px, begin, end;
    (void)worker;
    ltc_partition_range(j->pixels, GB_GRAIN, task, &begin, &end);
    for (px = begin; px < end; px++) {
        uint32_t tri = j->hit_tri[px];
        ltc_surface_point sp;
        int k;
        if (tri == UINT32_MAX)
            continue;
        ltc_scene_surface(j->scene, tri, j->hit_b1[px], j->hit_b2[px], j->cam_origin, &sp);
        gb->pixel[slot] = (uint32_t)px;
        for (k = 0; k < 3; k++) {
            gb->position[k][slot] = sp.position[k];
            gb->geometric_normal[k][slot] = sp.geometric_normal[k];
            gb->normal[k][slot] = sp.normal[k];
            gb->view[k][slot] = sp.view[k];
            gb->base_color[k][slot] = sp.material.base_color[k];
        }
        gb->uv[0][slot] = sp.uv[0];
        gb->uv[1][slot] = sp.uv[1];
        gb->roughness[slot] = sp.material.roughness;
        gb->metallic[slot] = sp.material.metallic;
        gb->barycentric[0][slot] = j->hit_b1[px];
        gb->barycentric[1][slot] = j->hit_b2[px];
        gb->triangle[slot] = tri;
        slot++;
    }
}

/* ---- driver --------------------------------------------------------------------------------------------- */

ltc_status ltc_gbuffer_render(ltc_gbuffer *gb, const ltc_scene *scene, const ltc_camera *camera,
                              unsigned supersample, const ltc_port *port, ltc_arena *arena, ltc_error *err)
{
    ltc_arena_mark mark, scratch_mark;
    ltc_error e1;
    ltc_gbuffer out;
    gb_job job;
    ltc_status st;
    size_t n, tasks, t;
    float *fa[GB_FLOAT_ARRAYS];
    uint32_t total = 0;
    float d[3];
    int k;
    if (!gb || !scene || !camera || !arena)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "gbuffer: NULL argument");
    if (!scene->mesh || !scene->bvh.nodes || !scene->triangle_primitive)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "gbuffer: the scene is not built");
    if (supersample < 1u || supersample > 16u)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "gbuffer: supersample %u outside 1..16", supersample);
    ltc_error_clear(&e1);
    if (ltc_camera_validate(camera, &e1) != LTC_OK)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "gbuffer: bad camera: %s", e1.message);
    if (port && (st = ltc_port_validate(port, err)) != LTC_OK)
        return st;
    n = (size_t)camera->width * (size_t)camera->height;
    if (n / camera->width != camera->height || n > UINT32_MAX)
        return ltc_error_set(err, LTC_ERR_LIMIT, "gbuffer: %lux%lu pixels (at most 2^32 - 1)", (unsigned long)camera->width,
                             (unsigned long)camera->height);
    tasks = ltc_partition_count(n, GB_GRAIN);
    mark = ltc_arena_save(arena);
    memset(&out, 0, sizeof out);
    st = ltc_arena_alloc_array(arena, n, sizeof(float), 0, (void **)&fa[0]);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(arena, n, sizeof(uint32_t), 0, (void **)&out.pixel);
    for (k = 1; st == LTC_OK && k < GB_FLOAT_ARRAYS; k++)
        st = ltc_arena_alloc_array(arena, n, sizeof(float), 0, (void **)&fa[k]);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(arena, n, sizeof(uint32_t), 0, (void **)&out.triangle);
    scratch_mark = ltc_arena_save(arena);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(arena, n, sizeof(uint32_t), 0, (void **)&job.hit_tri);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(arena, n, sizeof(float), 0, (void **)&job.hit_b1);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(arena, n, sizeof(float), 0, (void **)&job.hit_b2);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(arena, tasks, sizeof(uint32_t), 0, (void **)&job.task_first);
    if (st != LTC_OK) {
        ltc_arena_rewind(arena, mark);
        return ltc_error_set(err, st, "gbuffer: %lux%lu pixels need %zu arena bytes", (unsigned long)camera->width,
                             (unsigned long)camera->height, ltc_gbuffer_bytes(camera->width, camera->height, 1));
    }
    out.width = camera->width;
    out.height = camera->height;
    out.supersample = supersample;
    out.coverage = fa[0];
    for (k = 0; k < 3; k++) {
        out.position[k] = fa[1 + k];
        out.geometric_normal[k] = fa[4 + k];
        out.normal[k] = fa[7 + k];
        out.view[k] = fa[10 + k];
        out.base_color[k] = fa[15 + k];
    }
    out.uv[0] = fa[13];
    out.uv[1] = fa[14];
    out.roughness = fa[18];
    out.metallic = fa[19];
    out.barycentric[0] = fa[20];
    out.barycentric[1] = fa[21];
    job.scene = scene;
    job.cam = camera;
    job.ss = supersample;
    job.pixels = n;
    job.gb = &out;
    ltc_camera_ray(camera, 0.5f, 0.5f, job.cam_origin, d);
    st = ltc_port_run(port, tasks, trace_task, &job);
    for (t = 0; st == LTC_OK && t < tasks; t++) {
        uint32_t c = job.task_first[t];
        job.task_first[t] = total;
        total += c;
    }
    if (st == LTC_OK)
        st = ltc_port_run(port, tasks, shade_task, &job);
    if (st != LTC_OK) {
        ltc_arena_rewind(arena, mark);
        return ltc_error_set(err, st, "gbuffer: the port failed to run %zu tasks", tasks);
    }
    ltc_arena_rewind(arena, scratch_mark);
    out.point_count = total;
    *gb = out;
    return LTC_OK;
}
