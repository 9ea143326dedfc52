/* core/shade.c -- shading points under gradation light meshes (include/ltcir/shade.h). */
#include <math.h>
#include <string.h>

#include "ltcir/shade.h"
#include "shade_internal.h"
#include "vec.h"

#define SHADE_SCRATCH_ARRAYS 4 /* e, phi x/y/z per triangle */

/* ---- shading ---------------------------------------------------------------------------------------- */

size_t ltc_shade_scratch_bytes(size_t n)
{
    size_t off = 0;
    int k;
    if (n > SIZE_MAX / sizeof(float))
        return SIZE_MAX;
    for (k = 0; k < SHADE_SCRATCH_ARRAYS; k++) {
        size_t c = ltc_arena_cost(off, n * sizeof(float), 0);
        if (c > SIZE_MAX - off)
            return SIZE_MAX;
        off += c;
    }
    return off;
}

static int in01(float x) { return x >= 0.0f && x <= 1.0f; }

/* sum over triangles of c e + g.phi per channel (phi in the world frame), in triangle order, each triangle
 * weighted by its visibility / 255 when a visibility row is given. Written as a loop over channels inside the
 * loop over triangles, GCC -O2 kept the sums in memory and reloaded the 15 pointers every triangle (2x slower
 * than at -O3, which vectorises the terms). So: the arrays in locals, the terms of a block of ACC_BLOCK
 * triangles first (a loop of a constant count, which -O2 vectorises too), then their sums in order. Same
 * operations, same order, same bits. */
#define ACC_BLOCK 16
void ltc__shade_accumulate(const ltc_light_mesh *mesh, const uint8_t *vis, const float *e, const float *px,
                           const float *py, const float *pz, float out[3])
{
    const float *c0 = mesh->constant[0], *c1 = mesh->constant[1], *c2 = mesh->constant[2];
    const float *g0x = mesh->slope[0][0], *g0y = mesh->slope[0][1], *g0z = mesh->slope[0][2];
    const float *g1x = mesh->slope[1][0], *g1y = mesh->slope[1][1], *g1z = mesh->slope[1][2];
    const float *g2x = mesh->slope[2][0], *g2y = mesh->slope[2][1], *g2z = mesh->slope[2][2];
    const size_t n = mesh->triangle_count;
    float s0 = 0.0f, s1 = 0.0f, s2 = 0.0f, t0[ACC_BLOCK], t1[ACC_BLOCK], t2[ACC_BLOCK];
    size_t i = 0, j;
    if (!vis) {
        for (; i + ACC_BLOCK <= n; i += ACC_BLOCK) {
            for (j = 0; j < ACC_BLOCK; j++) {
                const size_t k = i + j;
                t0[j] = c0[k] * e[k] + g0x[k] * px[k] + g0y[k] * py[k] + g0z[k] * pz[k];
                t1[j] = c1[k] * e[k] + g1x[k] * px[k] + g1y[k] * py[k] + g1z[k] * pz[k];
                t2[j] = c2[k] * e[k] + g2x[k] * px[k] + g2y[k] * py[k] + g2z[k] * pz[k];
            }
            for (j = 0; j < ACC_BLOCK; j++) {
                s0 += t0[j];
                s1 += t1[j];
                s2 += t2[j];
            }
        }
        for (; i < n; i++) {
            s0 += c0[i] * e[i] + g0x[i] * px[i] + g0y[i] * py[i] + g0z[i] * pz[i];
            s1 += c1[i] * e[i] + g1x[i] * px[i] + g1y[i] * py[i] + g1z[i] * pz[i];
            s2 += c2[i] * e[i] + g2x[i] * px[i] + g2y[i] * py[i] + g2z[i] * pz[i];
        }
    } else {
        /* a hidden triangle adds nothing (its terms are skipped, not multiplied by 0) */
        for (; i < n; i++) {
            float w = (float)vis[i] * (1.0f / 255.0f);
            if (vis[i] == 0)
                continue;
            s0 += w * (c0[i] * e[i] + g0x[i] * px[i] + g0y[i] * py[i] + g0z[i] * pz[i]);
            s1 += w * (c1[i] * e[i] + g1x[i] * px[i] + g1y[i] * py[i] + g1z[i] * pz[i]);
            s2 += w * (c2[i] * e[i] + g2x[i] * px[i] + g2y[i] * py[i] + g2z[i] * pz[i]);
        }
    }
    out[0] = s0, out[1] = s1, out[2] = s2;
}

/* accumulate(), and each blocked part of a triangle lit by its occluder's radiance: + (1 - w) occluder_c e */
static void accumulate_occluded(const ltc_light_mesh *mesh, const uint8_t *vis, const float *occl, const float *e,
                                const float *px, const float *py, const float *pz, float out[3])
{
    const size_t n = mesh->triangle_count;
    float s[3] = {0.0f, 0.0f, 0.0f};
    size_t i;
    int ch;
    for (i = 0; i < n; i++) {
        float w = (float)vis[i] * (1.0f / 255.0f), b = 1.0f - w;
        for (ch = 0; ch < 3; ch++) {
            float direct = vis[i] ? mesh->constant[ch][i] * e[i] + mesh->slope[ch][0][i] * px[i] +
                                        mesh->slope[ch][1][i] * py[i] + mesh->slope[ch][2][i] * pz[i]
                                  : 0.0f;
            s[ch] += w * direct + b * occl[3u * i + (size_t)ch] * e[i];
        }
    }
    out[0] = s[0], out[1] = s[1], out[2] = s[2];
}

ltc_status ltc_shade_point(const ltc_mapper *mapper, const ltc_light_mesh *mesh, ltc_simd_backend backend,
                           const float n[3], const float v[3], const ltc_surface *mat, ltc_arena *scratch,
                           float rgb[3], ltc_brdf_terms *terms, ltc_error *err)
{
    return ltc_shade_point_visible(mapper, mesh, backend, n, v, mat, NULL, scratch, rgb, terms, err);
}

/* The diffuse lobe of the mapper's surface model in the world frame, amplitude 1, with its albedo in *amp (and, when
 * dlobe is not NULL, the lobe's roughness tangent and the albedo's derivative): glTF's clipped cosine (albedo 1,
 * derivatives 0), or the LTC the mapper gives for (theta, roughness). */
static ltc_status diffuse_lobe(const ltc_mapper *mapper, float theta, float roughness, const float frame[9],
                               ltc_lobe *lobe, float *amp, ltc_lobe *dlobe, float *damp, ltc_error *err)
{
    ltc_lobe_params p, dp;
    ltc_status st;
    if (ltc_mapper_diffuse_is_cosine(mapper)) {
        ltc_lobe_identity(lobe);
        ltc_lobe_to_world(lobe, frame, lobe);
        *amp = 1.0f;
        if (dlobe) {
            memset(dlobe, 0, sizeof *dlobe);
            *damp = 0.0f;
        }
        return LTC_OK;
    }
    if ((st = ltc_mapper_eval_diffuse(mapper, theta, roughness, &p, dlobe ? &dp : NULL, err)) != LTC_OK)
        return st;
    if (dlobe)
        st = ltc_lobe_from_params_tangent(lobe, dlobe, p.theta_t, 1.0f, p.m11, p.m22, p.m31, dp.theta_t, 0.0f, dp.m11,
                                          dp.m22, dp.m31, err);
    else
        st = ltc_lobe_from_params(lobe, p.theta_t, 1.0f, p.m11, p.m22, p.m31, err);
    if (st != LTC_OK)
        return st;
    ltc_lobe_to_world(lobe, frame, lobe);
    if (dlobe) {
        ltc_lobe_to_world(dlobe, frame, dlobe);
        *damp = dp.amplitude;
    }
    *amp = p.amplitude;
    return LTC_OK;
}

/* The checks every shading entry point makes (`who` names it in the messages), then the shading frame and the
 * incidence angle. LTC_OK with *above = 0 for a point seen from below its surface (black). */
static ltc_status point_setup(const char *who, const float n[3], const float v[3], const ltc_surface *mat,
                              float frame[9], float *theta, int *above, ltc_error *err)
{
    float nn[3], vv[3], cosv;
    *above = 0;
    if (!ltc__finite3(n) || !ltc__finite3(v) || !ltc__finite3(mat->base_color) || mat->roughness - mat->roughness != 0.0f ||
        mat->metallic - mat->metallic != 0.0f)
        return ltc_error_set(err, LTC_ERR_NOT_FINITE, "%s: %s is not finite", who,
                             !ltc__finite3(n) ? "normal" : !ltc__finite3(v) ? "view" : "material");
    if (!in01(mat->roughness) || !in01(mat->metallic) || !in01(mat->base_color[0]) || !in01(mat->base_color[1]) ||
        !in01(mat->base_color[2]))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG,
                             "%s: material outside [0, 1] (base %g %g %g, roughness %g, metallic %g)", who,
                             (double)mat->base_color[0], (double)mat->base_color[1], (double)mat->base_color[2],
                             (double)mat->roughness, (double)mat->metallic);
    if (!ltc__normalize3(n, nn) || !ltc__normalize3(v, vv))
        return ltc_error_set(err, LTC_ERR_DEGENERATE, "%s: zero-length %s", who, ltc__normalize3(n, nn) ? "view" : "normal");
    cosv = ltc__dot3(nn, vv);
    if (!(cosv > 0.0f)) /* seen from below the surface */
        return LTC_OK;
    if (cosv > 1.0f)
        cosv = 1.0f;
    *theta = acosf(cosv);
    *above = 1;
    return ltc_shading_frame(nn, vv, frame, err);
}

ltc_status ltc_shade_point_visible(const ltc_mapper *mapper, const ltc_light_mesh *mesh, ltc_simd_backend backend,
                                   const float n[3], const float v[3], const ltc_surface *mat,
                                   const uint8_t *visibility, ltc_arena *scratch, float rgb[3],
                                   ltc_brdf_terms *terms, ltc_error *err)
{
    return ltc_shade_point_occluded(mapper, mesh, backend, n, v, mat, visibility, NULL, scratch, rgb, terms, err);
}

ltc_status ltc_shade_point_occluded(const ltc_mapper *mapper, const ltc_light_mesh *mesh, ltc_simd_backend backend,
                                    const float n[3], const float v[3], const ltc_surface *mat,
                                    const uint8_t *visibility, const float *occluder, ltc_arena *scratch,
                                    float rgb[3], ltc_brdf_terms *terms, ltc_error *err)
{
    float frame[9], theta;
    float *arr[SHADE_SCRATCH_ARRAYS];
    ltc_lobe diffuse, spec;
    ltc_lobe_params ml;
    ltc_brdf_terms t;
    ltc_arena_mark mark;
    ltc_status st = LTC_OK;
    float damp = 1.0f;
    int k, above;
    if (!mapper || !mesh || !n || !v || !mat || !scratch || !rgb || (occluder && !visibility))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "shade point: NULL argument%s",
                             occluder && !visibility ? " (occluders without visibility)" : "");
    if ((st = point_setup("shade point", n, v, mat, frame, &theta, &above, err)) != LTC_OK)
        return st;
    memset(&t, 0, sizeof t);
    rgb[0] = rgb[1] = rgb[2] = 0.0f;
    if (!above) {
        if (terms)
            *terms = t;
        return LTC_OK;
    }
    /* both lobes expressed in the world frame: the light triangles are integrated as they are */
    if ((st = ltc_mapper_eval(mapper, theta, mat->roughness, &ml, NULL, err)) != LTC_OK)
        return st;
    if ((st = ltc_lobe_from_params(&spec, ml.theta_t, 1.0f, ml.m11, ml.m22, ml.m31, err)) != LTC_OK)
        return st;
    ltc_lobe_to_world(&spec, frame, &spec);
    if ((st = diffuse_lobe(mapper, theta, mat->roughness, frame, &diffuse, &damp, NULL, NULL, err)) != LTC_OK)
        return st;
    mark = ltc_arena_save(scratch);
    for (k = 0; k < SHADE_SCRATCH_ARRAYS; k++) {
        st = ltc_arena_alloc_array(scratch, mesh->triangle_count, sizeof(float), 0, (void **)&arr[k]);
        if (st != LTC_OK) {
            ltc_arena_rewind(scratch, mark);
            return ltc_error_set(err, st, "shade point: scratch arena too small (%zu bytes needed for %zu triangles)",
                                 ltc_shade_scratch_bytes(mesh->triangle_count), mesh->triangle_count);
        }
    }
    {
        ltc_tri_soa tris;
        for (k = 0; k < 9; k++)
            tris.v[k] = mesh->vertex[k];
        st = ltc_integrate_batch(backend, &diffuse, &tris, mesh->triangle_count, 0u, arr[0], arr[1], arr[2], arr[3], err);
        if (st == LTC_OK) {
            if (occluder)
                accumulate_occluded(mesh, visibility, occluder, arr[0], arr[1], arr[2], arr[3], t.diffuse);
            else
                ltc__shade_accumulate(mesh, visibility, arr[0], arr[1], arr[2], arr[3], t.diffuse);
            st = ltc_integrate_batch(backend, &spec, &tris, mesh->triangle_count, 0u, arr[0], arr[1], arr[2], arr[3], err);
        }
        if (st == LTC_OK) {
            if (occluder)
                accumulate_occluded(mesh, visibility, occluder, arr[0], arr[1], arr[2], arr[3], t.specular);
            else
                ltc__shade_accumulate(mesh, visibility, arr[0], arr[1], arr[2], arr[3], t.specular);
        }
    }
    ltc_arena_rewind(scratch, mark);
    if (st != LTC_OK)
        return st;
    if (damp != 1.0f) /* a diffuse lobe of another model than the clipped cosine: its albedo */
        for (k = 0; k < 3; k++)
            t.diffuse[k] *= damp;
    t.fresnel_a = ml.fresnel_a;
    t.fresnel_b = ml.fresnel_b;
    ltc_brdf_rgb(&t, mat, rgb);
    if (terms)
        *terms = t;
    return LTC_OK;
}

/* ---- derivatives with respect to the material ------------------------------------------------------- */

/* c e + g.phi of triangle i's radiance in channel ch */
static float tri_radiance_moments(const ltc_light_mesh *mesh, int ch, size_t i, const ltc_moments *mo)
{
    return mesh->constant[ch][i] * mo->e + mesh->slope[ch][0][i] * mo->phi[0] + mesh->slope[ch][1][i] * mo->phi[1] +
           mesh->slope[ch][2][i] * mo->phi[2];
}

ltc_status ltc_shade_point_droughness(const ltc_mapper *mapper, const ltc_light_mesh *mesh, const float n[3],
                                      const float v[3], const ltc_surface *mat, const uint8_t *visibility,
                                      ltc_brdf_terms *terms, ltc_brdf_terms *d_terms, ltc_error *err)
{
    float frame[9], theta, damp = 1.0f, d_damp = 0.0f;
    ltc_lobe diffuse, ddiffuse, spec, dspec;
    ltc_lobe_params ml, dml;
    ltc_brdf_terms t, dt;
    ltc_status st;
    size_t i;
    int k, ch, above, moving;
    if (!mapper || !mesh || !n || !v || !mat || !d_terms)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "shade point droughness: NULL argument");
    if ((st = point_setup("shade point droughness", n, v, mat, frame, &theta, &above, err)) != LTC_OK)
        return st;
    memset(&t, 0, sizeof t);
    memset(&dt, 0, sizeof dt);
    if (above) {
        if ((st = ltc_mapper_eval(mapper, theta, mat->roughness, &ml, &dml, err)) != LTC_OK)
            return st;
        /* the specular lobe has amplitude 1 (shade.h): only M moves with the roughness */
        if ((st = ltc_lobe_from_params_tangent(&spec, &dspec, ml.theta_t, 1.0f, ml.m11, ml.m22, ml.m31, dml.theta_t,
                                               0.0f, dml.m11, dml.m22, dml.m31, err)) != LTC_OK)
            return st;
        ltc_lobe_to_world(&spec, frame, &spec);
        ltc_lobe_to_world(&dspec, frame, &dspec); /* linear: the tangent goes with the same frame */
        if ((st = diffuse_lobe(mapper, theta, mat->roughness, frame, &diffuse, &damp, &ddiffuse, &d_damp, err)) != LTC_OK)
            return st;
        moving = !ltc_mapper_diffuse_is_cosine(mapper); /* the diffuse lobe moves with the roughness too */
        /* per triangle, in triangle order and with the weights of accumulate() (so the diffuse sums have
         * ltc_shade_point_visible's bits) */
        for (i = 0; i < mesh->triangle_count; i++) {
            float tri[3][3], w = visibility ? (float)visibility[i] * (1.0f / 255.0f) : 1.0f;
            ltc_moments md, dmd, ms, dms;
            if (visibility && visibility[i] == 0)
                continue;
            for (k = 0; k < 9; k++)
                tri[k / 3][k % 3] = mesh->vertex[k][i];
            if (moving)
                ltc_integrate_moments_tangent(&diffuse, &ddiffuse, (const float(*)[3])tri, 0u, &md, &dmd);
            else
                ltc_integrate_moments(&diffuse, (const float(*)[3])tri, 0u, &md);
            ltc_integrate_moments_tangent(&spec, &dspec, (const float(*)[3])tri, 0u, &ms, &dms);
            for (ch = 0; ch < 3; ch++) {
                float a = tri_radiance_moments(mesh, ch, i, &md), b = tri_radiance_moments(mesh, ch, i, &ms);
                float db = tri_radiance_moments(mesh, ch, i, &dms), da = moving ? tri_radiance_moments(mesh, ch, i, &dmd) : 0.0f;
                if (visibility)
                    a *= w, b *= w, db *= w, da *= w;
                t.diffuse[ch] += a;
                dt.diffuse[ch] += da;
                t.specular[ch] += b;
                dt.specular[ch] += db;
            }
        }
        if (moving) /* d (amp S) = d amp S + amp dS */
            for (ch = 0; ch < 3; ch++) {
                dt.diffuse[ch] = d_damp * t.diffuse[ch] + damp * dt.diffuse[ch];
                t.diffuse[ch] *= damp;
            }
        t.fresnel_a = ml.fresnel_a;
        t.fresnel_b = ml.fresnel_b;
        dt.fresnel_a = dml.fresnel_a;
        dt.fresnel_b = dml.fresnel_b;
    }
    if (terms)
        *terms = t;
    *d_terms = dt;
    return LTC_OK;
}

/* ---- batches ---------------------------------------------------------------------------------------- */

typedef struct task_result {
    ltc_status status;
    size_t index; /* first failing point of the task */
} task_result;

typedef struct batch_job {
    const ltc_mapper *mapper;
    const ltc_light_mesh *mesh;
    ltc_simd_backend backend;
    const ltc_shade_points *pts;
    ltc_arena *scratch; /* one per worker */
    task_result *results;
} batch_job;

static void point_inputs(const ltc_shade_points *p, size_t i, float n[3], float v[3], ltc_surface *m)
{
    int k;
    for (k = 0; k < 3; k++) {
        n[k] = p->normal[k][i];
        v[k] = p->view[k][i];
        m->base_color[k] = p->base_color[k][i];
    }
    m->roughness = p->roughness[i];
    m->metallic = p->metallic[i];
}

static const uint8_t *point_visibility(const ltc_shade_points *p, const ltc_light_mesh *mesh, size_t i)
{
    return p->visibility ? p->visibility + i * mesh->triangle_count : NULL;
}

static const float *point_occluder(const ltc_shade_points *p, const ltc_light_mesh *mesh, size_t i)
{
    return p->occluder && p->visibility ? p->occluder + 3u * i * mesh->triangle_count : NULL;
}

static void batch_task(void *arg, size_t task, unsigned worker)
{
    batch_job *j = (batch_job *)arg;
    size_t b, e, i;
    task_result r;
    r.status = LTC_OK;
    r.index = 0;
    ltc_partition_range(j->pts->count, LTC_SHADE_GRAIN, task, &b, &e);
    for (i = b; i < e; i++) {
        float n[3], v[3], rgb[3];
        ltc_surface m;
        ltc_status st;
        point_inputs(j->pts, i, n, v, &m);
        st = ltc_shade_point_occluded(j->mapper, j->mesh, j->backend, n, v, &m, point_visibility(j->pts, j->mesh, i),
                                      point_occluder(j->pts, j->mesh, i), &j->scratch[worker], rgb, NULL, NULL);
        if (st != LTC_OK) {
            rgb[0] = rgb[1] = rgb[2] = 0.0f;
            if (r.status == LTC_OK)
                r.status = st, r.index = i;
        }
        j->pts->rgb[0][i] = rgb[0];
        j->pts->rgb[1][i] = rgb[1];
        j->pts->rgb[2][i] = rgb[2];
    }
    j->results[task] = r;
}

void ltc_shade_points_bind(ltc_shade_points *points, size_t count, float *const arrays[LTC_SHADE_POINT_ARRAYS])
{
    int k;
    points->count = count;
    for (k = 0; k < 3; k++) {
        points->normal[k] = arrays[k];
        points->view[k] = arrays[3 + k];
        points->base_color[k] = arrays[6 + k];
        points->rgb[k] = arrays[11 + k];
    }
    points->roughness = arrays[9];
    points->metallic = arrays[10];
    points->visibility = NULL;
    points->occluder = NULL;
}

size_t ltc_shade_batch_bytes(size_t points, size_t n, unsigned workers)
{
    size_t off = 0, scratch = ltc_shade_scratch_bytes(n), tasks = ltc_partition_count(points, LTC_SHADE_GRAIN), w;
    if (workers == 0)
        workers = 1;
    if (scratch == SIZE_MAX)
        return SIZE_MAX;
    off += ltc_arena_cost(off, workers * sizeof(ltc_arena), 0);
    for (w = 0; w < workers; w++) {
        size_t c = ltc_arena_cost(off, scratch, LTC_ARENA_BASE_ALIGN);
        if (c > SIZE_MAX - off)
            return SIZE_MAX;
        off += c;
    }
    return off + ltc_arena_cost(off, tasks * sizeof(task_result), 0);
}

ltc_status ltc_shade_batch(const ltc_mapper *mapper, const ltc_light_mesh *mesh, ltc_simd_backend backend,
                           const ltc_shade_points *points, const ltc_port *port, ltc_arena *arena,
                           ltc_error *err)
{
    batch_job job;
    ltc_arena_mark mark;
    unsigned workers = ltc_port_workers(port), w;
    size_t tasks, t;
    ltc_status st;
    int k;
    if (!mapper || !mesh || !points || !arena)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "shade batch: NULL argument");
    if (points->count == 0)
        return LTC_OK;
    for (k = 0; k < 3; k++)
        if (!points->normal[k] || !points->view[k] || !points->base_color[k] || !points->rgb[k])
            return ltc_error_set(err, LTC_ERR_INVALID_ARG, "shade batch: a NULL array (axis/channel %d)", k);
    if (!points->roughness || !points->metallic)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "shade batch: NULL roughness or metallic array");
    if (port && (st = ltc_port_validate(port, err)) != LTC_OK)
        return st;
    tasks = ltc_partition_count(points->count, LTC_SHADE_GRAIN);
    mark = ltc_arena_save(arena);
    job.mapper = mapper;
    job.mesh = mesh;
    job.backend = backend;
    job.pts = points;
    st = ltc_arena_alloc_array(arena, workers, sizeof(ltc_arena), 0, (void **)&job.scratch);
    for (w = 0; st == LTC_OK && w < workers; w++)
        st = ltc_arena_split(arena, ltc_shade_scratch_bytes(mesh->triangle_count), &job.scratch[w]);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(arena, tasks, sizeof(task_result), 0, (void **)&job.results);
    if (st != LTC_OK) {
        ltc_arena_rewind(arena, mark);
        return ltc_error_set(err, st, "shade batch: %zu points x %zu triangles with %u workers need %zu arena bytes",
                             points->count, mesh->triangle_count, workers, ltc_shade_batch_bytes(points->count, mesh->triangle_count, workers));
    }
    st = ltc_port_run(port, tasks, batch_task, &job);
    if (st != LTC_OK) {
        ltc_arena_rewind(arena, mark);
        return ltc_error_set(err, st, "shade batch: the port failed to run %zu tasks", tasks);
    }
    for (t = 0; t < tasks; t++) {
        if (job.results[t].status != LTC_OK) {
            /* shade the failing point again to get its message */
            size_t i = job.results[t].index;
            float n[3], v[3], rgb[3];
            ltc_surface m;
            ltc_error e1;
            ltc_error_clear(&e1);
            point_inputs(points, i, n, v, &m);
            st = ltc_shade_point_occluded(mapper, mesh, backend, n, v, &m, point_visibility(points, mesh, i),
                                          point_occluder(points, mesh, i), &job.scratch[0], rgb, NULL, &e1);
            ltc_arena_rewind(arena, mark);
            return ltc_error_set(err, job.results[t].status, "shade batch: point %zu: %s", i, e1.message);
        }
    }
    ltc_arena_rewind(arena, mark);
    return LTC_OK;
}
