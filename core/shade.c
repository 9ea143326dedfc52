/* core/shade.c -- gradation light meshes and shading points under them (include/ltcir/shade.h). */
#include <math.h>
#include <string.h>

#include "ltcir/shade.h"

#define SHADE_SCRATCH_ARRAYS 4 /* e, phi x/y/z per triangle */
#define LIGHT_ARRAYS 21         /* 9 vertex coordinates, 3 constants, 9 gradients */
#define ICO_MAX_SUBDIV 6u

static float dot3(const float a[3], const float b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

static void cross3(const float a[3], const float b[3], float c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

static int finite3(const float a[3])
{
    return a[0] - a[0] == 0.0f && a[1] - a[1] == 0.0f && a[2] - a[2] == 0.0f;
}

/* 1 and the unit vector, or 0 for a zero, tiny or non-finite one */
static int normalize3(const float a[3], float u[3])
{
    float l2 = dot3(a, a), inv;
    if (!(l2 > 1e-30f) || !(l2 < 3.0e38f))
        return 0;
    inv = 1.0f / sqrtf(l2);
    u[0] = a[0] * inv, u[1] = a[1] * inv, u[2] = a[2] * inv;
    return 1;
}

/* ---- light meshes ----------------------------------------------------------------------------------- */

size_t ltc_icosphere_triangles(unsigned subdiv)
{
    size_t n = 20;
    unsigned k;
    if (subdiv > ICO_MAX_SUBDIV)
        return 0;
    for (k = 0; k < subdiv; k++)
        n *= 4;
    return n;
}

size_t ltc_light_mesh_bytes(size_t n)
{
    size_t off = 0;
    int k;
    if (n > SIZE_MAX / sizeof(float))
        return SIZE_MAX;
    for (k = 0; k < LIGHT_ARRAYS; k++) {
        size_t c = ltc_arena_cost(off, n * sizeof(float), 0);
        if (c > SIZE_MAX - off)
            return SIZE_MAX;
        off += c;
    }
    return off;
}

static ltc_status light_alloc(ltc_light_mesh *mesh, size_t n, ltc_arena *arena)
{
    float **arrays[LIGHT_ARRAYS];
    int k, j;
    ltc_status st;
    for (k = 0; k < 9; k++)
        arrays[k] = &mesh->v[k];
    for (k = 0; k < 3; k++)
        arrays[9 + k] = &mesh->c[k];
    for (k = 0; k < 3; k++)
        for (j = 0; j < 3; j++)
            arrays[12 + 3 * k + j] = &mesh->g[k][j];
    for (k = 0; k < LIGHT_ARRAYS; k++) {
        st = ltc_arena_alloc_array(arena, n, sizeof(float), 0, (void **)arrays[k]);
        if (st != LTC_OK)
            return st;
    }
    mesh->n = n;
    return LTC_OK;
}

/* The 12 vertices (0, +-1, +-phi) and 20 faces of an icosahedron; faces are re-wound counter-clockwise
 * seen from outside by the caller, so this table's orientation does not matter. */
static const float ico_v[12][3] = {
    {-1.0f, 1.618034f, 0.0f}, {1.0f, 1.618034f, 0.0f},  {-1.0f, -1.618034f, 0.0f}, {1.0f, -1.618034f, 0.0f},
    {0.0f, -1.0f, 1.618034f}, {0.0f, 1.0f, 1.618034f},  {0.0f, -1.0f, -1.618034f}, {0.0f, 1.0f, -1.618034f},
    {1.618034f, 0.0f, -1.0f}, {1.618034f, 0.0f, 1.0f},  {-1.618034f, 0.0f, -1.0f}, {-1.618034f, 0.0f, 1.0f},
};
static const unsigned char ico_f[20][3] = {
    {0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
    {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
    {3, 8, 9},  {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1},
};

typedef struct ico_ctx {
    ltc_light_mesh *mesh;
    size_t next;
    ltc_radiance_fn radiance;
    void *user;
    ltc_error *err;
} ico_ctx;

static ltc_status ico_emit(ico_ctx *ctx, const float a[3], const float b[3], const float c[3])
{
    const float *p[3];
    float tri[3][3], rad[3][3];
    ltc_light_mesh *m = ctx->mesh;
    size_t i = ctx->next++;
    int k, ch;
    p[0] = a, p[1] = b, p[2] = c;
    for (k = 0; k < 3; k++) {
        ctx->radiance(ctx->user, p[k], rad[k]);
        if (!finite3(rad[k]))
            return ltc_error_set(ctx->err, LTC_ERR_NOT_FINITE,
                                 "light icosphere: radiance at direction (%g, %g, %g) is not finite", (double)p[k][0],
                                 (double)p[k][1], (double)p[k][2]);
        memcpy(tri[k], p[k], sizeof tri[k]);
        m->v[3 * k + 0][i] = p[k][0];
        m->v[3 * k + 1][i] = p[k][1];
        m->v[3 * k + 2][i] = p[k][2];
    }
    for (ch = 0; ch < 3; ch++) {
        float r[3];
        ltc_grad L;
        ltc_status st;
        r[0] = rad[0][ch], r[1] = rad[1][ch], r[2] = rad[2][ch];
        st = ltc_grad_fit((const float(*)[3])tri, r, m->model, &L, ctx->err);
        if (st != LTC_OK)
            return st;
        m->c[ch][i] = L.c;
        m->g[ch][0][i] = L.g[0];
        m->g[ch][1][i] = L.g[1];
        m->g[ch][2][i] = L.g[2];
    }
    return LTC_OK;
}

/* Split abc into four (midpoints pushed to the sphere) `depth` times; children keep abc's orientation. */
static ltc_status ico_subdivide(ico_ctx *ctx, const float a[3], const float b[3], const float c[3], unsigned depth)
{
    float ab[3], bc[3], ca[3], t[3];
    int k;
    ltc_status st;
    if (depth == 0)
        return ico_emit(ctx, a, b, c);
    for (k = 0; k < 3; k++)
        t[k] = a[k] + b[k];
    normalize3(t, ab);
    for (k = 0; k < 3; k++)
        t[k] = b[k] + c[k];
    normalize3(t, bc);
    for (k = 0; k < 3; k++)
        t[k] = c[k] + a[k];
    normalize3(t, ca);
    if ((st = ico_subdivide(ctx, a, ab, ca, depth - 1)) != LTC_OK)
        return st;
    if ((st = ico_subdivide(ctx, ab, b, bc, depth - 1)) != LTC_OK)
        return st;
    if ((st = ico_subdivide(ctx, ca, bc, c, depth - 1)) != LTC_OK)
        return st;
    return ico_subdivide(ctx, ab, bc, ca, depth - 1);
}

ltc_status ltc_light_icosphere(ltc_light_mesh *mesh, unsigned subdiv, ltc_grad_model model,
                               ltc_radiance_fn radiance, void *user, ltc_arena *arena, ltc_error *err)
{
    ltc_arena_mark mark;
    ico_ctx ctx;
    ltc_status st;
    size_t n, f;
    if (!mesh || !radiance || !arena)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "light icosphere: NULL %s",
                             !mesh ? "mesh" : !radiance ? "radiance callback" : "arena");
    if (subdiv > ICO_MAX_SUBDIV)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "light icosphere: subdiv %u outside 0..%u", subdiv,
                             ICO_MAX_SUBDIV);
    if (model != LTC_GRAD_LINEAR && model != LTC_GRAD_AFFINE)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "light icosphere: unknown gradation model %d", (int)model);
    n = ltc_icosphere_triangles(subdiv);
    mark = ltc_arena_save(arena);
    memset(mesh, 0, sizeof *mesh);
    mesh->model = model;
    st = light_alloc(mesh, n, arena);
    if (st != LTC_OK) {
        ltc_arena_rewind(arena, mark);
        memset(mesh, 0, sizeof *mesh);
        return ltc_error_set(err, st, "light icosphere: %zu triangles need %zu arena bytes, %zu left", n,
                             ltc_light_mesh_bytes(n), ltc_arena_remaining(arena));
    }
    ctx.mesh = mesh;
    ctx.next = 0;
    ctx.radiance = radiance;
    ctx.user = user;
    ctx.err = err;
    for (f = 0; f < 20; f++) {
        float a[3], b[3], c[3], bxc[3];
        normalize3(ico_v[ico_f[f][0]], a);
        normalize3(ico_v[ico_f[f][1]], b);
        normalize3(ico_v[ico_f[f][2]], c);
        cross3(b, c, bxc);
        st = dot3(a, bxc) > 0.0f ? ico_subdivide(&ctx, a, b, c, subdiv) : ico_subdivide(&ctx, a, c, b, subdiv);
        if (st != LTC_OK) {
            ltc_arena_rewind(arena, mark);
            memset(mesh, 0, sizeof *mesh);
            return st;
        }
    }
    return LTC_OK;
}

void ltc_light_mesh_radiance(const ltc_light_mesh *mesh, const float d[3], float rgb[3])
{
    size_t i;
    int ch;
    rgb[0] = rgb[1] = rgb[2] = 0.0f;
    if (!mesh)
        return;
    for (i = 0; i < mesh->n; i++) {
        float a[3], b[3], c[3], t[3];
        a[0] = mesh->v[0][i], a[1] = mesh->v[1][i], a[2] = mesh->v[2][i]; /* spelled out: -O2 does not unroll */
        b[0] = mesh->v[3][i], b[1] = mesh->v[4][i], b[2] = mesh->v[5][i];
        c[0] = mesh->v[6][i], c[1] = mesh->v[7][i], c[2] = mesh->v[8][i];
        cross3(a, b, t);
        if (dot3(d, t) < 0.0f)
            continue;
        cross3(b, c, t);
        if (dot3(d, t) < 0.0f)
            continue;
        cross3(c, a, t);
        if (dot3(d, t) < 0.0f)
            continue;
        for (ch = 0; ch < 3; ch++)
            rgb[ch] = mesh->c[ch][i] + mesh->g[ch][0][i] * d[0] + mesh->g[ch][1][i] * d[1] + mesh->g[ch][2][i] * d[2];
        return;
    }
}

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

/* sum over triangles of c e + g.phi per channel (phi in the world frame), in triangle order. Written as a
 * loop over channels inside the loop over triangles, GCC -O2 kept the sums in memory and reloaded the 15
 * pointers every triangle (2x slower than at -O3, which vectorises the terms). So: the arrays in locals, the
 * terms of a block of ACC_BLOCK triangles first (a loop of a constant count, which -O2 vectorises too), then
 * their sums in order. Same operations, same order, same bits. */
#define ACC_BLOCK 16
static void accumulate(const ltc_light_mesh *mesh, const float *e, const float *px, const float *py,
                       const float *pz, float out[3])
{
    const float *c0 = mesh->c[0], *c1 = mesh->c[1], *c2 = mesh->c[2];
    const float *g0x = mesh->g[0][0], *g0y = mesh->g[0][1], *g0z = mesh->g[0][2];
    const float *g1x = mesh->g[1][0], *g1y = mesh->g[1][1], *g1z = mesh->g[1][2];
    const float *g2x = mesh->g[2][0], *g2y = mesh->g[2][1], *g2z = mesh->g[2][2];
    const size_t n = mesh->n;
    float s0 = 0.0f, s1 = 0.0f, s2 = 0.0f, t0[ACC_BLOCK], t1[ACC_BLOCK], t2[ACC_BLOCK];
    size_t i = 0, j;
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
    out[0] = s0, out[1] = s1, out[2] = s2;
}

ltc_status ltc_shade_point(const ltc_mapper *mapper, const ltc_light_mesh *mesh, ltc_simd_backend backend,
                           const float n[3], const float v[3], const ltc_surface *mat, ltc_arena *scratch,
                           float rgb[3], ltc_shade_terms *terms, ltc_error *err)
{
    float nn[3], vv[3], frame[9], cosv;
    float *arr[SHADE_SCRATCH_ARRAYS];
    ltc_lobe diffuse, spec;
    ltc_mapper_lobe ml;
    ltc_shade_terms t;
    ltc_arena_mark mark;
    ltc_status st = LTC_OK;
    int k, ch;
    if (!mapper || !mesh || !n || !v || !mat || !scratch || !rgb)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "shade point: NULL argument");
    if (!finite3(n) || !finite3(v) || !finite3(mat->base_color) || mat->roughness - mat->roughness != 0.0f ||
        mat->metallic - mat->metallic != 0.0f)
        return ltc_error_set(err, LTC_ERR_NOT_FINITE, "shade point: %s is not finite",
                             !finite3(n) ? "normal" : !finite3(v) ? "view" : "material");
    if (!in01(mat->roughness) || !in01(mat->metallic) || !in01(mat->base_color[0]) || !in01(mat->base_color[1]) ||
        !in01(mat->base_color[2]))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG,
                             "shade point: material outside [0, 1] (base %g %g %g, roughness %g, metallic %g)",
                             (double)mat->base_color[0], (double)mat->base_color[1], (double)mat->base_color[2],
                             (double)mat->roughness, (double)mat->metallic);
    if (!normalize3(n, nn) || !normalize3(v, vv))
        return ltc_error_set(err, LTC_ERR_DEGENERATE, "shade point: zero-length %s", normalize3(n, nn) ? "view" : "normal");
    memset(&t, 0, sizeof t);
    rgb[0] = rgb[1] = rgb[2] = 0.0f;
    cosv = dot3(nn, vv);
    if (!(cosv > 0.0f)) { /* seen from below the surface */
        if (terms)
            *terms = t;
        return LTC_OK;
    }
    if (cosv > 1.0f)
        cosv = 1.0f;
    /* both lobes expressed in the world frame: the light triangles are integrated as they are */
    if ((st = ltc_shading_frame(nn, vv, frame, err)) != LTC_OK)
        return st;
    if ((st = ltc_mapper_eval(mapper, acosf(cosv), mat->roughness, &ml, NULL, err)) != LTC_OK)
        return st;
    if ((st = ltc_lobe_from_params(&spec, ml.theta_t, 1.0f, ml.m11, ml.m22, ml.m31, err)) != LTC_OK)
        return st;
    ltc_lobe_to_world(&spec, frame, &spec);
    ltc_lobe_identity(&diffuse);
    ltc_lobe_to_world(&diffuse, frame, &diffuse);
    mark = ltc_arena_save(scratch);
    for (k = 0; k < SHADE_SCRATCH_ARRAYS; k++) {
        st = ltc_arena_alloc_array(scratch, mesh->n, sizeof(float), 0, (void **)&arr[k]);
        if (st != LTC_OK) {
            ltc_arena_rewind(scratch, mark);
            return ltc_error_set(err, st, "shade point: scratch arena too small (%zu bytes needed for %zu triangles)",
                                 ltc_shade_scratch_bytes(mesh->n), mesh->n);
        }
    }
    {
        ltc_tri_soa tris;
        for (k = 0; k < 9; k++)
            tris.v[k] = mesh->v[k];
        st = ltc_integrate_batch(backend, &diffuse, &tris, mesh->n, 0u, arr[0], arr[1], arr[2], arr[3], err);
        if (st == LTC_OK) {
            accumulate(mesh, arr[0], arr[1], arr[2], arr[3], t.diffuse);
            st = ltc_integrate_batch(backend, &spec, &tris, mesh->n, 0u, arr[0], arr[1], arr[2], arr[3], err);
        }
        if (st == LTC_OK)
            accumulate(mesh, arr[0], arr[1], arr[2], arr[3], t.specular);
    }
    ltc_arena_rewind(scratch, mark);
    if (st != LTC_OK)
        return st;
    t.fresnel_a = ml.fresnel_a;
    t.fresnel_b = ml.fresnel_b;
    for (ch = 0; ch < 3; ch++) {
        float base = mat->base_color[ch];
        float f0 = 0.04f * (1.0f - mat->metallic) + base * mat->metallic;
        rgb[ch] = (1.0f - mat->metallic) * base * t.diffuse[ch] +
                  (f0 * ml.fresnel_a + (1.0f - f0) * ml.fresnel_b) * t.specular[ch];
    }
    if (terms)
        *terms = t;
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
        n[k] = p->n[k][i];
        v[k] = p->v[k][i];
        m->base_color[k] = p->base_color[k][i];
    }
    m->roughness = p->roughness[i];
    m->metallic = p->metallic[i];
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
        st = ltc_shade_point(j->mapper, j->mesh, j->backend, n, v, &m, &j->scratch[worker], rgb, NULL, NULL);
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
        points->n[k] = arrays[k];
        points->v[k] = arrays[3 + k];
        points->base_color[k] = arrays[6 + k];
        points->rgb[k] = arrays[11 + k];
    }
    points->roughness = arrays[9];
    points->metallic = arrays[10];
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
        if (!points->n[k] || !points->v[k] || !points->base_color[k] || !points->rgb[k])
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
        st = ltc_arena_split(arena, ltc_shade_scratch_bytes(mesh->n), &job.scratch[w]);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(arena, tasks, sizeof(task_result), 0, (void **)&job.results);
    if (st != LTC_OK) {
        ltc_arena_rewind(arena, mark);
        return ltc_error_set(err, st, "shade batch: %zu points x %zu triangles with %u workers need %zu arena bytes",
                             points->count, mesh->n, workers, ltc_shade_batch_bytes(points->count, mesh->n, workers));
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
            st = ltc_shade_point(mapper, mesh, backend, n, v, &m, &job.scratch[0], rgb, NULL, &e1);
            ltc_arena_rewind(arena, mark);
            return ltc_error_set(err, job.results[t].status, "shade batch: point %zu: %s", i, e1.message);
        }
    }
    ltc_arena_rewind(arena, mark);
    return LTC_OK;
}
