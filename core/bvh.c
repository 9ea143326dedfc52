/* core/bvh.c -- a binned-SAH bounding volume hierarchy over a triangle mesh and watertight ray queries
 * (include/ltcir/scene.h).
 *
 * Build (one thread, deterministic): every triangle's box in arena scratch; an explicit stack of node ranges
 * (depth-first, left first); at each node the binned surface area heuristic (BVH_BINS bins per axis over the
 * triangles' centroid bounds, cost 1 per traversal step and 1 per triangle test) chooses an axis and a plane,
 * and the node's range of triangle_order is partitioned in place. A node of at most BVH_LEAF_MAX triangles
 * becomes a leaf when the SAH finds no cheaper split; a larger one is always split (at the middle of its range
 * when every centroid is the same). Below depth BVH_SAH_DEPTH the SAH is no longer asked: ranges are halved,
 * so no leaf is deeper than BVH_SAH_DEPTH + ceil(log2(2^31 / BVH_LEAF_MAX)) = 32 + 29 = 61
 * (LTC_BVH_MAX_DEPTH), and the traversal stack (one entry per level on the path) never holds more than 61 of
 * its LTC_BVH_STACK = 64 entries.
 *
 * Ray-triangle test: Woop, Benthin, Wald, "Watertight ray/triangle intersection", JCGT 2(1) 2013. The vertices
 * are translated to the ray origin, sheared and scaled so that the ray is the +z axis (per ray: the dominant
 * axis kz, kx and ky swapped for a negative direction to keep the winding); the 2D edge functions U, V, W of
 * the projected triangle decide the hit. A vertex shared by two triangles is transformed by the same
 * operations, so a shared edge has bitwise opposite edge functions in its two triangles; an edge function
 * that is exactly 0 in float is recomputed in double (exact: the products of two floats are exact in double),
 * or, in builds without core's double paths (LTC_CORE_DOUBLE off, single-precision FPUs), kept in float, where
 * a ray through a vertex or an edge may then be missed in rare cases. Every product is a statement of its
 * own so that no compiler fuses a*b - c*d into an FMA (which would break the antisymmetry): C99 mode
 * (-std=c99, GCC's -ffp-contract=off) or Clang's default (it contracts only within one expression).
 * Both faces are hit.
 *
 * Boxes: the slab test with the far distances scaled by 1 + 2 gamma(3) (Ize, "Robust BVH ray traversal",
 * JCGT 2(2) 2013), so rounding never culls a box the ray touches; a zero direction component gives
 * 1/d = +-inf and a NaN slab distance (origin on the slab's plane), which the comparisons ignore.
 */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "ltcir/scene.h"
#include "scene_internal.h"
#include "vec.h"

#define BVH_BINS 16
#define BVH_LEAF_MAX 4u
#define BVH_SAH_DEPTH 32u
#define BVH_FAR_SCALE 1.0000004f /* 1 + 2 gamma(3), gamma(n) = n eps / (1 - n eps), eps = 2^-24 */

/* the per-ray work of the traversal loops, inlined into them */
#if defined(__GNUC__) || defined(__clang__)
#  define BVH_INLINE static inline __attribute__((always_inline))
#else
#  define BVH_INLINE static inline
#endif

typedef struct build_item {
    uint32_t node, begin, end, depth;
} build_item;

typedef struct bin {
    float lo[3], hi[3];
    uint32_t count;
} bin;

/* ---- sizes ---------------------------------------------------------------------------------------------- */

static size_t add_cost(size_t at, size_t count, size_t elem)
{
    size_t c;
    if (at == SIZE_MAX || (elem && count > SIZE_MAX / elem))
        return SIZE_MAX;
    c = ltc_arena_cost(at, count * elem, 0);
    return c > SIZE_MAX - at ? SIZE_MAX : at + c;
}

/* The node array holds 2n nodes of which node -1 is padding: nodes[0] sits at byte 32 of a 64-byte line, so
 * every pair of children (2k + 1, 2k + 2) shares one cache line. */
size_t ltc__bvh_bytes_at(size_t at, uint32_t n)
{
    if (n == 0 || n > (UINT32_C(1) << 31))
        return SIZE_MAX;
    at = add_cost(at, 2u * (size_t)n, sizeof(ltc_bvh_node));
    at = add_cost(at, n, sizeof(uint32_t));
    /* scratch, released before the build returns */
    at = add_cost(at, 6u * (size_t)n, sizeof(float));
    at = add_cost(at, 3u * BVH_BINS, sizeof(bin));
    at = add_cost(at, LTC_BVH_STACK, sizeof(build_item));
    return at;
}

size_t ltc_bvh_bytes(uint32_t triangle_count) { return ltc__bvh_bytes_at(0, triangle_count); }

/* ---- build ---------------------------------------------------------------------------------------------- */

static void box_empty(float lo[3], float hi[3])
{
    lo[0] = lo[1] = lo[2] = FLT_MAX;
    hi[0] = hi[1] = hi[2] = -FLT_MAX;
}

static void box_grow(float lo[3], float hi[3], const float blo[3], const float bhi[3])
{
    int k;
    for (k = 0; k < 3; k++) {
        lo[k] = blo[k] < lo[k] ? blo[k] : lo[k];
        hi[k] = bhi[k] > hi[k] ? bhi[k] : hi[k];
    }
}

/* half the surface area (0 for an empty box) */
static float box_area(const float lo[3], const float hi[3])
{
    float dx = hi[0] - lo[0], dy = hi[1] - lo[1], dz = hi[2] - lo[2];
    if (!(dx >= 0.0f) || !(dy >= 0.0f) || !(dz >= 0.0f))
        return 0.0f;
    return dx * dy + dy * dz + dz * dx;
}

static float centroid(const float *tb, uint32_t t, int axis)
{
    return 0.5f * (tb[6u * t + (unsigned)axis] + tb[6u * t + 3u + (unsigned)axis]);
}

static int bin_of(float c, float lo, float scale)
{
    int k = (int)((c - lo) * scale);
    return k < 0 ? 0 : k >= BVH_BINS ? BVH_BINS - 1 : k;
}

/* 1 when the float edge cross product (v1 - v0) x (v2 - v0) is exactly zero */
static int degenerate(const float *a, const float *b, const float *c)
{
    float e1[3], e2[3], n[3];
    int k;
    for (k = 0; k < 3; k++)
        e1[k] = b[k] - a[k], e2[k] = c[k] - a[k];
    ltc__cross3(e1, e2, n);
    return n[0] == 0.0f && n[1] == 0.0f && n[2] == 0.0f;
}

ltc_status ltc_bvh_build(ltc_bvh *bvh, const float *positions, uint32_t vertex_count, const uint32_t *indices,
                         uint32_t triangle_count, ltc_arena *arena, ltc_error *err)
{
    ltc_arena_mark mark, scratch_mark;
    ltc_bvh_node *nodes;
    uint32_t *order, n = triangle_count, t, kept, node_count = 1, max_depth = 0;
    float *tb;
    bin *bins;
    build_item *stack;
    size_t sp = 0;
    ltc_status st;
    void *p;
    if (!bvh || !arena || (n && (!positions || !indices)))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "bvh: NULL argument");
    if (n == 0)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "bvh: no triangles");
    if (n > (UINT32_C(1) << 31))
        return ltc_error_set(err, LTC_ERR_LIMIT, "bvh: %lu triangles (at most 2^31)", (unsigned long)n);
    for (t = 0; t < 3u * n; t++)
        if (indices[t] >= vertex_count)
            return ltc_error_set(err, LTC_ERR_INVALID_ARG, "bvh: triangle %lu: vertex index %lu out of range (%lu vertices)",
                                 (unsigned long)(t / 3u), (unsigned long)indices[t], (unsigned long)vertex_count);
    for (t = 0; t < 3u * n; t++)
        if (!ltc__finite3(positions + 3u * (size_t)indices[t]))
            return ltc_error_set(err, LTC_ERR_NOT_FINITE, "bvh: triangle %lu: vertex %lu position is not finite",
                                 (unsigned long)(t / 3u), (unsigned long)indices[t]);
    mark = ltc_arena_save(arena);
    st = ltc_arena_alloc_array(arena, 2u * (size_t)n, sizeof(ltc_bvh_node), 0, &p);
    nodes = (ltc_bvh_node *)p + 1;
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(arena, n, sizeof(uint32_t), 0, (void **)&order);
    scratch_mark = ltc_arena_save(arena);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(arena, 6u * (size_t)n, sizeof(float), 0, (void **)&tb);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(arena, 3u * BVH_BINS, sizeof(bin), 0, (void **)&bins);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(arena, LTC_BVH_STACK, sizeof(build_item), 0, (void **)&stack);
    if (st != LTC_OK) {
        ltc_arena_rewind(arena, mark);
        return ltc_error_set(err, st, "bvh: %lu triangles need %zu arena bytes", (unsigned long)n, ltc_bvh_bytes(n));
    }
    /* triangle boxes; degenerate triangles go to the end of the order, outside every leaf */
    kept = 0;
    for (t = 0; t < n; t++) {
        const float *v0 = positions + 3u * (size_t)indices[3u * t], *v1 = positions + 3u * (size_t)indices[3u * t + 1u],
                    *v2 = positions + 3u * (size_t)indices[3u * t + 2u];
        float *b = tb + 6u * (size_t)t;
        int k;
        for (k = 0; k < 3; k++) {
            float lo = v0[k] < v1[k] ? v0[k] : v1[k], hi = v0[k] > v1[k] ? v0[k] : v1[k];
            b[k] = v2[k] < lo ? v2[k] : lo;
            b[3 + k] = v2[k] > hi ? v2[k] : hi;
        }
        if (!degenerate(v0, v1, v2))
            order[kept++] = t;
    }
    {
        uint32_t d = kept;
        for (t = 0; t < n; t++) {
            const uint32_t *ix = indices + 3u * (size_t)t;
            if (degenerate(positions + 3u * (size_t)ix[0], positions + 3u * (size_t)ix[1], positions + 3u * (size_t)ix[2]))
                order[d++] = t;
        }
    }
    stack[sp].node = 0, stack[sp].begin = 0, stack[sp].end = kept, stack[sp].depth = 0;
    sp++;
    while (sp > 0) {
        build_item it = stack[--sp];
        ltc_bvh_node *nd = &nodes[it.node];
        uint32_t m = it.end - it.begin, i, mid = it.begin;
        float clo[3], chi[3];
        int split = 0, k;
        box_empty(nd->box_min, nd->box_max);
        box_empty(clo, chi);
        for (i = it.begin; i < it.end; i++) {
            const float *b = tb + 6u * (size_t)order[i];
            float c[3];
            box_grow(nd->box_min, nd->box_max, b, b + 3);
            for (k = 0; k < 3; k++)
                c[k] = centroid(tb, order[i], k);
            box_grow(clo, chi, c, c);
        }
        if (it.depth > max_depth)
            max_depth = it.depth;
        if (m > 1u && it.depth >= BVH_SAH_DEPTH) {
            if (m > BVH_LEAF_MAX)
                split = 1, mid = it.begin + m / 2u;
        } else if (m > 1u) {
            float best = FLT_MAX, best_scale = 0.0f, node_area = box_area(nd->box_min, nd->box_max);
            int best_axis = -1, best_plane = 0, axis;
            for (axis = 0; axis < 3; axis++) {
                float ext = chi[axis] - clo[axis], scale, llo[3], lhi[3], area_l[BVH_BINS], rlo[3], rhi[3];
                uint32_t count_l[BVH_BINS], nr = 0;
                bin *bs = bins + axis * BVH_BINS;
                int b;
                if (!(ext > 0.0f))
                    continue;
                scale = (float)BVH_BINS * 0.99999f / ext;
                if (!(scale <= FLT_MAX))
                    continue;
                for (b = 0; b < BVH_BINS; b++) {
                    box_empty(bs[b].lo, bs[b].hi);
                    bs[b].count = 0;
                }
                for (i = it.begin; i < it.end; i++) {
                    const float *tbox = tb + 6u * (size_t)order[i];
                    bin *x = &bs[bin_of(centroid(tb, order[i], axis), clo[axis], scale)];
                    box_grow(x->lo, x->hi, tbox, tbox + 3);
                    x->count++;
                }
                /* plane b (1..BINS-1) puts bins [0, b) left */
                box_empty(llo, lhi);
                for (b = 0; b < BVH_BINS - 1; b++) {
                    box_grow(llo, lhi, bs[b].lo, bs[b].hi);
                    area_l[b + 1] = box_area(llo, lhi);
                    count_l[b + 1] = (b ? count_l[b] : 0u) + bs[b].count;
                }
                box_empty(rlo, rhi);
                for (b = BVH_BINS - 1; b >= 1; b--) {
                    float cost;
                    box_grow(rlo, rhi, bs[b].lo, bs[b].hi);
                    nr += bs[b].count;
                    if (count_l[b] == 0 || nr == 0)
                        continue;
                    cost = area_l[b] * (float)count_l[b] + box_area(rlo, rhi) * (float)nr;
                    if (cost < best || (cost == best && (axis < best_axis || (axis == best_axis && b < best_plane)))) {
                        best = cost, best_axis = axis, best_plane = b, best_scale = scale;
                    }
                }
            }
            if (best_axis < 0) {
                if (m > BVH_LEAF_MAX)
                    split = 1, mid = it.begin + m / 2u; /* every centroid the same */
            } else if (m > BVH_LEAF_MAX || node_area + best < node_area * (float)m) {
                /* partition [begin, end) by bin < best_plane */
                uint32_t lo_i = it.begin, hi_i = it.end;
                while (lo_i < hi_i) {
                    if (bin_of(centroid(tb, order[lo_i], best_axis), clo[best_axis], best_scale) < best_plane) {
                        lo_i++;
                    } else {
                        uint32_t tmp = order[lo_i];
                        order[lo_i] = order[--hi_i];
                        order[hi_i] = tmp;
                    }
                }
                mid = lo_i;
                split = mid > it.begin && mid < it.end;
                if (!split && m > BVH_LEAF_MAX)
                    split = 1, mid = it.begin + m / 2u; /* cannot happen: bins 0 and BINS-1 are never empty */
            }
        }
        if (!split) {
            nd->first = it.begin;
            nd->count = m;
            continue;
        }
        if (sp + 2u > LTC_BVH_STACK) { /* unreachable: depth <= LTC_BVH_MAX_DEPTH */
            ltc_arena_rewind(arena, mark);
            return ltc_error_set(err, LTC_ERR_INTERNAL, "bvh: build stack overflow at depth %lu", (unsigned long)it.depth);
        }
        nd->first = node_count;
        nd->count = 0;
        stack[sp].node = node_count + 1u, stack[sp].begin = mid, stack[sp].end = it.end, stack[sp].depth = it.depth + 1u;
        sp++;
        stack[sp].node = node_count, stack[sp].begin = it.begin, stack[sp].end = mid, stack[sp].depth = it.depth + 1u;
        sp++;
        node_count += 2u;
    }
    ltc_arena_rewind(arena, scratch_mark);
    bvh->triangle_count = n;
    bvh->node_count = node_count;
    bvh->depth = max_depth;
    bvh->leaf_triangle_count = kept;
    bvh->nodes = nodes;
    bvh->triangle_order = order;
    bvh->positions = positions;
    bvh->indices = indices;
    return LTC_OK;
}

/* ---- queries -------------------------------------------------------------------------------------------- */

typedef struct ray_pre {
    float o[3], inv[3];
    int kx, ky, kz;
    float okx, oky, okz; /* the origin's coordinates kx, ky, kz */
    float sx, sy, sz;
} ray_pre;

static void ray_setup(ray_pre *r, const float o[3], const float d[3])
{
    int k;
    float ad[3];
    for (k = 0; k < 3; k++) {
        r->o[k] = o[k];
        r->inv[k] = d[k] != 0.0f ? 1.0f / d[k] : copysignf(INFINITY, d[k]);
        ad[k] = fabsf(d[k]);
    }
    r->kz = ad[0] >= ad[1] ? (ad[0] >= ad[2] ? 0 : 2) : (ad[1] >= ad[2] ? 1 : 2);
    r->kx = r->kz == 2 ? 0 : r->kz + 1;
    r->ky = r->kx == 2 ? 0 : r->kx + 1;
    if (d[r->kz] < 0.0f) {
        int s = r->kx;
        r->kx = r->ky;
        r->ky = s;
    }
    r->okx = o[r->kx];
    r->oky = o[r->ky];
    r->okz = o[r->kz];
    r->sx = d[r->kx] / d[r->kz];
    r->sy = d[r->ky] / d[r->kz];
    r->sz = 1.0f / d[r->kz];
}

/* vertex p in ray space: (x, y) after the shear, z unscaled (the test scales it once) */
BVH_INLINE void ray_space(const ray_pre *r, const float *p, float out[3])
{
    float az = p[r->kz] - r->okz;
    float sxz = r->sx * az;
    float syz = r->sy * az;
    out[0] = (p[r->kx] - r->okx) - sxz;
    out[1] = (p[r->ky] - r->oky) - syz;
    out[2] = az;
}

/* x0 y1 - y0 x1, exact in sign: recomputed in double when the float result is 0 */
BVH_INLINE float edge(float x0, float y0, float x1, float y1)
{
    float p = x0 * y1;
    float q = y0 * x1;
    float e = p - q;
#ifdef LTC_CORE_DOUBLE
    if (e == 0.0f) {
        double pd = (double)x0 * (double)y1;
        double qd = (double)y0 * (double)x1;
        e = (float)(pd - qd);
    }
#endif
    return e;
}

BVH_INLINE int tri_test(const ray_pre *r, const float *p0, const float *p1, const float *p2, float t_min, float t_max,
                    float *t_out, float *b1, float *b2)
{
    float A[3], B[3], C[3], U, V, W, det, T, rcp, t, az, bz, cz;
    ray_space(r, p0, A);
    ray_space(r, p1, B);
    ray_space(r, p2, C);
    U = edge(C[0], C[1], B[0], B[1]);
    V = edge(A[0], A[1], C[0], C[1]);
    W = edge(B[0], B[1], A[0], A[1]);
    if ((U < 0.0f || V < 0.0f || W < 0.0f) && (U > 0.0f || V > 0.0f || W > 0.0f))
        return 0;
    det = U + V + W;
    if (det == 0.0f)
        return 0;
    az = r->sz * A[2];
    bz = r->sz * B[2];
    cz = r->sz * C[2];
    T = U * az;
    T += V * bz;
    T += W * cz;
    rcp = 1.0f / det;
    t = T * rcp;
    if (!(t > t_min && t < t_max))
        return 0;
    *t_out = t;
    *b1 = V * rcp;
    *b2 = W * rcp;
    return 1;
}

int ltc_ray_triangle(const float origin[3], const float dir[3], const float v0[3], const float v1[3],
                     const float v2[3], float t_min, float t_max, ltc_ray_hit *hit)
{
    ray_pre r;
    float t, b1, b2;
    ray_setup(&r, origin, dir);
    if (!tri_test(&r, v0, v1, v2, t_min, t_max, &t, &b1, &b2))
        return 0;
    if (hit)
        hit->t = t, hit->b1 = b1, hit->b2 = b2;
    return 1;
}

/* 1 and the entry distance when the node's box meets the ray within [t_min, t_max]. Per axis the slab's two
 * distances are ordered by one comparison, so that a NaN (the origin on a slab plane of a direction parallel
 * to it: 0 x inf) stays where the comparisons below ignore it; no branches. (The ordering makes an inverted
 * box look like a real one: only an all-degenerate BVH's root is empty, and the queries skip that BVH.) */
BVH_INLINE int box_test(const ray_pre *r, const ltc_bvh_node *nd, float t_min, float t_max, float *t_enter)
{
    float tn = t_min, tf = t_max;
    int k;
    for (k = 0; k < 3; k++) {
        float a = (nd->box_min[k] - r->o[k]) * r->inv[k];
        float b = (nd->box_max[k] - r->o[k]) * r->inv[k];
        float lo = a > b ? b : a, hi = a > b ? a : b;
        hi *= BVH_FAR_SCALE;
        tn = lo > tn ? lo : tn;
        tf = hi < tf ? hi : tf;
    }
    *t_enter = tn;
    return tn <= tf;
}

BVH_INLINE const float *vtx(const ltc_bvh *bvh, uint32_t tri, int k)
{
    return bvh->positions + 3u * (size_t)bvh->indices[3u * (size_t)tri + (unsigned)k];
}

int ltc_bvh_intersect(const ltc_bvh *bvh, const float origin[3], const float dir[3], float t_min, float t_max,
                      ltc_ray_hit *hit)
{
    ray_pre r;
    uint32_t stack[LTC_BVH_STACK], idx = 0;
    float stack_t[LTC_BVH_STACK], best = t_max, tn;
    size_t sp = 0;
    int found = 0;
    ltc_ray_hit h;
    if (!bvh || !bvh->nodes || bvh->leaf_triangle_count == 0 || !origin || !dir)
        return 0;
    ray_setup(&r, origin, dir);
    if (!box_test(&r, &bvh->nodes[0], t_min, best, &tn))
        return 0;
    h.t = 0.0f, h.triangle = 0, h.b1 = h.b2 = 0.0f;
    for (;;) {
        const ltc_bvh_node *nd = &bvh->nodes[idx];
        if (nd->count) {
            uint32_t i;
            for (i = nd->first; i < nd->first + nd->count; i++) {
                uint32_t tri = bvh->triangle_order[i];
                float t, b1, b2;
                if (tri_test(&r, vtx(bvh, tri, 0), vtx(bvh, tri, 1), vtx(bvh, tri, 2), t_min, best, &t, &b1, &b2)) {
                    best = t;
                    h.t = t, h.triangle = tri, h.b1 = b1, h.b2 = b2;
                    found = 1;
                }
            }
        } else {
            float tl, tr;
            uint32_t l = nd->first;
            int hl = box_test(&r, &bvh->nodes[l], t_min, best, &tl), hr = box_test(&r, &bvh->nodes[l + 1u], t_min, best, &tr);
            if (hl && hr && sp < LTC_BVH_STACK) {
                int right_first = tr < tl;
                stack[sp] = right_first ? l : l + 1u;
                stack_t[sp] = right_first ? tl : tr;
                sp++;
                idx = right_first ? l + 1u : l;
                continue;
            }
            if (hl || hr) {
                idx = hl ? l : l + 1u;
                continue;
            }
        }
        for (;;) {
            if (sp == 0) {
                if (found && hit)
                    *hit = h;
                return found;
            }
            sp--;
            if (stack_t[sp] <= best) /* the box may still hold a closer hit */
                break;
        }
        idx = stack[sp];
    }
}

int ltc_bvh_occluded(const ltc_bvh *bvh, const float origin[3], const float dir[3], float t_min, float t_max)
{
    ray_pre r;
    uint32_t stack[LTC_BVH_STACK], idx = 0;
    size_t sp = 0;
    float tn;
    if (!bvh || !bvh->nodes || bvh->leaf_triangle_count == 0 || !origin || !dir)
        return 0;
    ray_setup(&r, origin, dir);
    if (!box_test(&r, &bvh->nodes[0], t_min, t_max, &tn))
        return 0;
    for (;;) {
        const ltc_bvh_node *nd = &bvh->nodes[idx];
        if (nd->count) {
            uint32_t i;
            for (i = nd->first; i < nd->first + nd->count; i++) {
                uint32_t tri = bvh->triangle_order[i];
                float t, b1, b2;
                if (tri_test(&r, vtx(bvh, tri, 0), vtx(bvh, tri, 1), vtx(bvh, tri, 2), t_min, t_max, &t, &b1, &b2))
                    return 1;
            }
        } else {
            float tl, tr;
            uint32_t l = nd->first;
            int hl = box_test(&r, &bvh->nodes[l], t_min, t_max, &tl), hr = box_test(&r, &bvh->nodes[l + 1u], t_min, t_max, &tr);
            if (hl && hr && sp < LTC_BVH_STACK) {
                int right_first = tr < tl;
                stack[sp++] = right_first ? l : l + 1u;
                idx = right_first ? l + 1u : l;
                continue;
            }
            if (hl || hr) {
                idx = hl ? l : l + 1u;
                continue;
            }
        }
        if (sp == 0)
            return 0;
        idx = stack[--sp];
    }
}
