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
#include "scene_ray.h"
#include "vec.h"

#define BVH_BINS 16
#define BVH_LEAF_MAX 4u
#define BVH_SAH_DEPTH 32u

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

int ltc_ray_triangle(const float origin[3], const float dir[3], const float v0[3], const float v1[3],
                     const float v2[3], float t_min, float t_max, ltc_ray_hit *hit)
{
    ltc__ray r;
    float t, b1, b2;
    ltc__ray_setup(&r, origin, dir);
    if (!ltc__tri_test(&r, v0, v1, v2, t_min, t_max, &t, &b1, &b2))
        return 0;
    if (hit)
        hit->t = t, hit->b1 = b1, hit->b2 = b2;
    return 1;
}

/* the step into inner node nd's children: the nearer one met next (*idx), the farther one pushed (with its entry
 * distance when stack_t is not NULL); 0 when the ray meets neither */
LTC__RAY_INLINE int descend(const ltc_bvh *bvh, const ltc__ray *r, const ltc_bvh_node *nd, float t_min, float t_max,
                            uint32_t *stack, float *stack_t, size_t *sp, uint32_t *idx)
{
    float tl, tr;
    uint32_t l = nd->first;
    int hl = ltc__box_test(r, &bvh->nodes[l], t_min, t_max, &tl), hr = ltc__box_test(r, &bvh->nodes[l + 1u], t_min, t_max, &tr);
    if (hl && hr && *sp < LTC_BVH_STACK) {
        int right_first = tr < tl;
        stack[*sp] = right_first ? l : l + 1u;
        if (stack_t)
            stack_t[*sp] = right_first ? tl : tr;
        (*sp)++;
        *idx = right_first ? l + 1u : l;
        return 1;
    }
    if (hl || hr) {
        *idx = hl ? l : l + 1u;
        return 1;
    }
    return 0;
}

int ltc_bvh_intersect(const ltc_bvh *bvh, const float origin[3], const float dir[3], float t_min, float t_max,
                      ltc_ray_hit *hit)
{
    ltc__ray r;
    uint32_t stack[LTC_BVH_STACK], idx = 0;
    float stack_t[LTC_BVH_STACK], best = t_max, tn;
    size_t sp = 0;
    int found = 0;
    ltc_ray_hit h;
    if (!bvh || !bvh->nodes || bvh->leaf_triangle_count == 0 || !origin || !dir)
        return 0;
    ltc__ray_setup(&r, origin, dir);
    if (!ltc__box_test(&r, &bvh->nodes[0], t_min, best, &tn))
        return 0;
    h.t = 0.0f, h.triangle = 0, h.b1 = h.b2 = 0.0f;
    for (;;) {
        const ltc_bvh_node *nd = &bvh->nodes[idx];
        if (nd->count) {
            uint32_t i;
            for (i = nd->first; i < nd->first + nd->count; i++) {
                uint32_t tri = bvh->triangle_order[i];
                float t, b1, b2;
                if (ltc__tri_test(&r, ltc__bvh_vtx(bvh, tri, 0), ltc__bvh_vtx(bvh, tri, 1), ltc__bvh_vtx(bvh, tri, 2), t_min, best, &t, &b1, &b2)) {
                    best = t;
                    h.t = t, h.triangle = tri, h.b1 = b1, h.b2 = b2;
                    found = 1;
                }
            }
        } else if (descend(bvh, &r, nd, t_min, best, stack, stack_t, &sp, &idx)) {
            continue;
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

/* any hit below node `idx` (its own box tested first); the triangle hit in *tri (when tri is not NULL) */
int ltc__bvh_occluded_from(const ltc_bvh *bvh, const ltc__ray *r, uint32_t idx, float t_min, float t_max, uint32_t *tri_hit)
{
    uint32_t stack[LTC_BVH_STACK];
    size_t sp = 0;
    float tn;
    if (!ltc__box_test(r, &bvh->nodes[idx], t_min, t_max, &tn))
        return 0;
    for (;;) {
        const ltc_bvh_node *nd = &bvh->nodes[idx];
        if (nd->count) {
            uint32_t i;
            for (i = nd->first; i < nd->first + nd->count; i++) {
                uint32_t tri = bvh->triangle_order[i];
                float t, b1, b2;
                if (ltc__tri_test(r, ltc__bvh_vtx(bvh, tri, 0), ltc__bvh_vtx(bvh, tri, 1), ltc__bvh_vtx(bvh, tri, 2), t_min, t_max, &t, &b1, &b2)) {
                    if (tri_hit)
                        *tri_hit = tri;
                    return 1;
                }
            }
        } else if (descend(bvh, r, nd, t_min, t_max, stack, NULL, &sp, &idx)) {
            continue;
        }
        if (sp == 0)
            return 0;
        idx = stack[--sp];
    }
}

int ltc_bvh_occluded(const ltc_bvh *bvh, const float origin[3], const float dir[3], float t_min, float t_max)
{
    ltc__ray r;
    if (!bvh || !bvh->nodes || bvh->leaf_triangle_count == 0 || !origin || !dir)
        return 0;
    ltc__ray_setup(&r, origin, dir);
    return ltc__bvh_occluded_from(bvh, &r, 0, t_min, t_max, NULL);
}

/* triangle `tri` against the canonical closest hit *h (smallest t, then smallest triangle index) */
LTC__RAY_INLINE void closest_try(const ltc_bvh *bvh, const ltc__ray *r, uint32_t tri, float t_min, ltc_ray_hit *h, int *found)
{
    float t, b1, b2, t_lim = *found ? nextafterf(h->t, INFINITY) : h->t;
    if (ltc__tri_test(r, ltc__bvh_vtx(bvh, tri, 0), ltc__bvh_vtx(bvh, tri, 1), ltc__bvh_vtx(bvh, tri, 2), t_min, t_lim, &t, &b1, &b2) &&
        (!*found || t < h->t || tri < h->triangle)) {
        h->t = t, h->triangle = tri, h->b1 = b1, h->b2 = b2;
        *found = 1;
    }
}

void ltc__bvh_closest_tri(const ltc_bvh *bvh, const ltc__ray *r, uint32_t tri, float t_min, ltc_ray_hit *h, int *found)
{
    closest_try(bvh, r, tri, t_min, h, found);
}

/* the canonical closest hit below node `idx` (its own box tested first), folded into *h / *found; on entry
 * h->t is the far limit when !*found */
void ltc__bvh_closest_from(const ltc_bvh *bvh, const ltc__ray *r, uint32_t idx, float t_min, ltc_ray_hit *h, int *found)
{
    uint32_t stack[LTC_BVH_STACK];
    float stack_t[LTC_BVH_STACK], tn;
    size_t sp = 0;
    if (!ltc__box_test(r, &bvh->nodes[idx], t_min, h->t, &tn))
        return;
    for (;;) {
        const ltc_bvh_node *nd = &bvh->nodes[idx];
        if (nd->count) {
            uint32_t i;
            for (i = nd->first; i < nd->first + nd->count; i++)
                closest_try(bvh, r, bvh->triangle_order[i], t_min, h, found);
        } else if (descend(bvh, r, nd, t_min, h->t, stack, stack_t, &sp, &idx)) {
            continue;
        }
        for (;;) {
            if (sp == 0)
                return;
            sp--;
            if (stack_t[sp] <= h->t) /* the box may still hold a closer (or an equally close) hit */
                break;
        }
        idx = stack[sp];
    }
}
