/* core/visibility.c -- the visible fraction of each light triangle from each G-buffer point
 * (include/ltcir/scene.h).
 *
 * Directions: Arvo, "Stratified sampling of spherical triangles", SIGGRAPH 1995: (u1, u2) in [0, 1)^2 maps to
 * a direction uniform in the triangle's solid angle (u1 picks the sub-triangle of area u1 x area with a vertex
 * C' on arc AC, u2 the point on arc B C'). The strata are a centred Hammersley set, the same for every point
 * and triangle: u1 = (k + 1/2) / rays, u2 = radical_inverse_2(k) + 1 / (2 m), m the smallest power of two
 * >= rays (for rays a power of two every elementary interval of area 1/rays holds one point).
 *
 * Work: a fixed partition of the points (VIS_GRAIN per task) through the port; within a task, triangle by
 * triangle (the triangle's directions are computed once per task, in the worker's scratch, on the first
 * point that needs them), point by point. Every fraction depends only on its point and triangle, so the
 * result is bitwise the same for any worker count.
 */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "ltcir/scene.h"
#include "vec.h"
#include "internal.h"

#define VIS_GRAIN 16u
#define VIS_MAX_RAYS 64u

/* ---- directions ----------------------------------------------------------------------------------------- */

void ltc_visibility_stratum(unsigned rays, unsigned k, float *u1, float *u2)
{
    unsigned m = 1, r = 0, bits = 0, x = k;
    if (rays == 0)
        rays = 1;
    while (m < rays)
        m <<= 1, bits++;
    while (bits--) { /* reverse the low bits of k */
        r = (r << 1) | (x & 1u);
        x >>= 1;
    }
    *u1 = ((float)k + 0.5f) / (float)rays;
    *u2 = ((float)r + 0.5f) / (float)m;
}

/* the unit component of v orthogonal to unit a; 0 when v is (anti)parallel to a */
static int ortho(const float v[3], const float a[3], float out[3])
{
    float d = ltc__dot3(v, a), w[3];
    w[0] = v[0] - d * a[0], w[1] = v[1] - d * a[1], w[2] = v[2] - d * a[2];
    return ltc__normalize3(w, out);
}

typedef struct arvo_tri {
    float a[3], b[3], c_perp[3]; /* c_perp: the unit tangent at A of arc AC */
    float area, alpha, cos_alpha, sin_alpha, cos_c;
    float fallback[3];           /* where a degenerate triangle's samples go */
    int ok;
} arvo_tri;

static void arvo_setup(arvo_tri *t, const float a[3], const float b[3], const float c[3])
{
    float ab[3], ac[3], bc[3], na[3], nb[3], nc[3], s, num, den, sum[3];
    int k;
    t->ok = 0;
    for (k = 0; k < 3; k++)
        sum[k] = a[k] + b[k] + c[k];
    if (!ltc__normalize3(sum, t->fallback) && !ltc__normalize3(a, t->fallback))
        t->fallback[0] = 0.0f, t->fallback[1] = 0.0f, t->fallback[2] = 1.0f;
    if (!ltc__normalize3(a, na) || !ltc__normalize3(b, nb) || !ltc__normalize3(c, nc))
        return;
    for (k = 0; k < 3; k++)
        t->a[k] = na[k], t->b[k] = nb[k];
    /* the angle at A between arcs AB and AC */
    if (!ortho(nb, na, ab) || !ortho(nc, na, ac) || !ortho(nc, nb, bc))
        return;
    t->cos_alpha = ltc__dot3(ab, ac);
    {
        float x[3];
        ltc__cross3(ab, ac, x);
        t->sin_alpha = sqrtf(ltc__dot3(x, x));
    }
    t->alpha = atan2f(t->sin_alpha, t->cos_alpha);
    t->cos_c = ltc__dot3(na, nb);
    /* solid angle (Van Oosterom and Strackee): tan(area / 2) = |a . (b x c)| / (1 + a.b + b.c + c.a) */
    {
        float x[3];
        ltc__cross3(nb, nc, x);
        num = fabsf(ltc__dot3(na, x));
        den = 1.0f + ltc__dot3(na, nb) + ltc__dot3(nb, nc) + ltc__dot3(nc, na);
        s = 2.0f * atan2f(num, den);
    }
    if (!(s > 0.0f) || !(t->sin_alpha > 0.0f))
        return;
    t->area = s;
    for (k = 0; k < 3; k++)
        t->c_perp[k] = ac[k];
    t->ok = 1;
}

static void arvo_sample(const arvo_tri *t, float u1, float u2, float out[3])
{
    float ah, s, c, u, v, q, den, ch[3], r, z, w[3], x;
    int k;
    if (!t->ok) {
        out[0] = t->fallback[0], out[1] = t->fallback[1], out[2] = t->fallback[2];
        return;
    }
    ah = u1 * t->area;
    s = sinf(ah - t->alpha);
    c = cosf(ah - t->alpha);
    u = c - t->cos_alpha;
    v = s + t->sin_alpha * t->cos_c;
    den = (v * s + u * c) * t->sin_alpha;
    q = den != 0.0f ? ((v * c - u * s) * t->cos_alpha - v) / den : 1.0f;
    q = q > 1.0f ? 1.0f : q < -1.0f ? -1.0f : q == q ? q : 1.0f;
    r = sqrtf(1.0f - q * q);
    for (k = 0; k < 3; k++)
        ch[k] = q * t->a[k] + r * t->c_perp[k];
    z = 1.0f - u2 * (1.0f - ltc__dot3(ch, t->b));
    z = z > 1.0f ? 1.0f : z < -1.0f ? -1.0f : z;
    if (!ortho(ch, t->b, w)) {
        out[0] = t->b[0], out[1] = t->b[1], out[2] = t->b[2];
        return;
    }
    x = sqrtf(1.0f - z * z);
    for (k = 0; k < 3; k++)
        w[k] = z * t->b[k] + x * w[k];
    if (!ltc__normalize3(w, out))
        out[0] = t->fallback[0], out[1] = t->fallback[1], out[2] = t->fallback[2];
}

void ltc_spherical_triangle_sample(const float a[3], const float b[3], const float c[3], float u1, float u2,
                                   float out[3])
{
    arvo_tri t;
    arvo_setup(&t, a, b, c);
    arvo_sample(&t, u1, u2, out);
}

/* ---- sizes ---------------------------------------------------------------------------------------------- */

static size_t add_cost(size_t at, size_t count, size_t elem)
{
    size_t c;
    if (at == SIZE_MAX || (elem && count > SIZE_MAX / elem))
        return SIZE_MAX;
    c = ltc_arena_cost(at, count * elem, 0);
    return c > SIZE_MAX - at ? SIZE_MAX : at + c;
}

size_t ltc_visibility_bytes(uint32_t point_count, uint32_t triangle_count, unsigned workers)
{
    size_t at;
    if (workers == 0)
        workers = 1;
    if (triangle_count && (size_t)point_count > SIZE_MAX / triangle_count)
        return SIZE_MAX;
    at = add_cost(0, (size_t)point_count * triangle_count, 1);
    /* scratch: each worker's directions of one triangle (64 bytes aligned, so workers share no cache line) */
    return add_cost(at, (size_t)workers * VIS_MAX_RAYS * 3u, sizeof(float));
}

/* ---- the work ------------------------------------------------------------------------------------------- */

typedef struct vis_job {
    const ltc_bvh *bvh;
    const ltc_gbuffer *gb;
    const ltc_light_mesh *light;
    unsigned rays;
    float offset;
    float *dirs; /* VIS_MAX_RAYS * 3 per worker */
    uint8_t *out;
} vis_job;

static void vis_task(void *arg, size_t task, unsigned worker)
{
    vis_job *j = (vis_job *)arg;
    const ltc_gbuffer *gb = j->gb;
    const ltc_light_mesh *L = j->light;
    size_t T = L->triangle_count, begin, end, p, t;
    float org[VIS_GRAIN][3], ng[VIS_GRAIN][3], *dirs = j->dirs + (size_t)worker * VIS_MAX_RAYS * 3u;
    unsigned rays = j->rays, r;
    int k;
    ltc_partition_range(gb->point_count, VIS_GRAIN, task, &begin, &end);
    for (p = begin; p < end; p++)
        for (k = 0; k < 3; k++) {
            ng[p - begin][k] = gb->geometric_normal[k][p];
            org[p - begin][k] = gb->position[k][p] + j->offset * ng[p - begin][k];
        }
    for (t = 0; t < T; t++) {
        float v[3][3];
        int ready = 0;
        for (k = 0; k < 9; k++)
            v[k / 3][k % 3] = L->vertex[k][t];
        for (p = begin; p < end; p++) {
            const float *n = ng[p - begin];
            float h0 = ltc__dot3(v[0], n), h1 = ltc__dot3(v[1], n), h2 = ltc__dot3(v[2], n);
            unsigned up = 0, open = 0;
            uint8_t *o = j->out + p * T + t;
            if (!(h0 > 0.0f) && !(h1 > 0.0f) && !(h2 > 0.0f)) { /* entirely below the horizon */
                *o = 0;
                continue;
            }
            if (!ready) {
                arvo_tri at;
                arvo_setup(&at, v[0], v[1], v[2]);
                for (r = 0; r < rays; r++) {
                    float u1, u2;
                    ltc_visibility_stratum(rays, r, &u1, &u2);
                    arvo_sample(&at, u1, u2, dirs + 3u * r);
                }
                ready = 1;
            }
            for (r = 0; r < rays; r++) {
                const float *d = dirs + 3u * r;
                if (!(ltc__dot3(d, n) > 0.0f))
                    continue;
                up++;
                open += !ltc_bvh_occluded(j->bvh, org[p - begin], d, 0.0f, FLT_MAX);
            }
            if (up == 0) { /* no direction above the horizon: ask the triangle's highest vertex */
                const float *d = h0 >= h1 && h0 >= h2 ? v[0] : h1 >= h2 ? v[1] : v[2];
                float dn[3];
                up = 1;
                if (ltc__normalize3(d, dn))
                    open = !ltc_bvh_occluded(j->bvh, org[p - begin], dn, 0.0f, FLT_MAX);
            }
            *o = (uint8_t)((255u * open + up / 2u) / up);
        }
    }
}

ltc_status ltc_visibility_compute(ltc_visibility *vis, const ltc_scene *scene, const ltc_gbuffer *gb,
                                  const ltc_light_mesh *light, unsigned rays, const ltc_port *port,
                                  ltc_arena *arena, ltc_error *err)
{
    ltc_arena_mark mark, scratch_mark;
    vis_job job;
    ltc_status st;
    size_t T, P, t, need;
    unsigned workers = ltc_port_workers(port);
    int k;
    if (!vis || !scene || !gb || !light || !arena)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "visibility: NULL argument");
    if (!scene->bvh.nodes)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "visibility: the scene is not built");
    if (rays < 1u || rays > VIS_MAX_RAYS)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "visibility: rays %u outside 1..%u", rays, VIS_MAX_RAYS);
    T = light->triangle_count;
    P = gb->point_count;
    if (T > UINT32_MAX)
        return ltc_error_set(err, LTC_ERR_LIMIT, "visibility: %zu light triangles (at most 2^32 - 1)", T);
    for (k = 0; k < 3 && P; k++)
        if (!gb->position[k] || !gb->geometric_normal[k])
            return ltc_error_set(err, LTC_ERR_INVALID_ARG, "visibility: the G-buffer has a NULL position / normal array");
    for (k = 0; k < 9 && T; k++)
        if (!light->vertex[k])
            return ltc_error_set(err, LTC_ERR_INVALID_ARG, "visibility: the light has a NULL vertex array");
    for (t = 0; t < T; t++)
        for (k = 0; k < 3; k++) {
            float d[3], u[3];
            d[0] = light->vertex[3 * k][t], d[1] = light->vertex[3 * k + 1][t], d[2] = light->vertex[3 * k + 2][t];
            if (!ltc__finite3(d))
                return ltc_error_set(err, LTC_ERR_NOT_FINITE, "visibility: light triangle %zu vertex %d is not finite", t, k);
            if (!ltc__normalize3(d, u))
                return ltc_error_set(err, LTC_ERR_INVALID_ARG, "visibility: light triangle %zu vertex %d is zero", t, k);
        }
    if (port && (st = ltc_port_validate(port, err)) != LTC_OK)
        return st;
    need = ltc_visibility_bytes((uint32_t)P, (uint32_t)T, workers);
    if (need == SIZE_MAX)
        return ltc_error_set(err, LTC_ERR_LIMIT, "visibility: %zu points x %zu triangles overflow", P, T);
    mark = ltc_arena_save(arena);
    st = ltc_arena_alloc_array(arena, P * T, 1, 0, (void **)&job.out);
    scratch_mark = ltc_arena_save(arena);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(arena, (size_t)workers * VIS_MAX_RAYS * 3u, sizeof(float), 0, (void **)&job.dirs);
    if (st != LTC_OK) {
        ltc_arena_rewind(arena, mark);
        return ltc_error_set(err, st, "visibility: %zu points x %zu triangles with %u workers need %zu arena bytes", P, T,
                             workers, need);
    }
    job.bvh = &scene->bvh;
    job.gb = gb;
    job.light = light;
    job.rays = rays;
    job.offset = 1e-4f * scene->scale;
    st = T ? ltc_port_run(port, ltc_partition_count(P, VIS_GRAIN), vis_task, &job) : LTC_OK;
    if (st != LTC_OK) {
        ltc_arena_rewind(arena, mark);
        return ltc_error_set(err, st, "visibility: the port failed");
    }
    ltc_arena_rewind(arena, scratch_mark);
    vis->point_count = (uint32_t)P;
    vis->triangle_count = (uint32_t)T;
    vis->rays = rays;
    vis->fraction = job.out;
    return LTC_OK;
}
