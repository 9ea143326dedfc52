/* core/scene_ray.h -- the ray primitives of core/bvh.c, shared with core/visibility.c (which traces rays
 * against parts of the BVH): the per-ray set-up, the Woop-Benthin-Wald watertight triangle test and the
 * conservative slab test (the reasons for each are in core/bvh.c's header). Not installed. Every product is a
 * statement of its own (no FMA contraction; core/bvh.c). */
#ifndef LTC_CORE_SCENE_RAY_H
#define LTC_CORE_SCENE_RAY_H

#include <math.h>
#include <stddef.h>
#include <stdint.h>

#include "ltcir/scene.h"

#define LTC__BVH_FAR_SCALE 1.0000004f /* 1 + 2 gamma(3), gamma(n) = n eps / (1 - n eps), eps = 2^-24 */

/* the per-ray work of the traversal loops, inlined into them */
#if defined(__GNUC__) || defined(__clang__)
#  define LTC__RAY_INLINE static inline __attribute__((always_inline))
#else
#  define LTC__RAY_INLINE static inline
#endif

typedef struct ltc__ray {
    float o[3], inv[3];
    int kx, ky, kz;
    float okx, oky, okz; /* the origin's coordinates kx, ky, kz */
    float sx, sy, sz;
} ltc__ray;

static inline void ltc__ray_setup(ltc__ray *r, const float o[3], const float d[3])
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
LTC__RAY_INLINE void ltc__ray_space(const ltc__ray *r, const float *p, float out[3])
{
    float az = p[r->kz] - r->okz;
    float sxz = r->sx * az;
    float syz = r->sy * az;
    out[0] = (p[r->kx] - r->okx) - sxz;
    out[1] = (p[r->ky] - r->oky) - syz;
    out[2] = az;
}

/* x0 y1 - y0 x1, exact in sign: recomputed in double when the float result is 0 */
LTC__RAY_INLINE float ltc__edge(float x0, float y0, float x1, float y1)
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

LTC__RAY_INLINE int ltc__tri_test(const ltc__ray *r, const float *p0, const float *p1, const float *p2, float t_min, float t_max,
                    float *t_out, float *b1, float *b2)
{
    float A[3], B[3], C[3], U, V, W, det, T, rcp, t, az, bz, cz;
    ltc__ray_space(r, p0, A);
    ltc__ray_space(r, p1, B);
    ltc__ray_space(r, p2, C);
    U = ltc__edge(C[0], C[1], B[0], B[1]);
    V = ltc__edge(A[0], A[1], C[0], C[1]);
    W = ltc__edge(B[0], B[1], A[0], A[1]);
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

/* 1 and the entry distance when the node's box meets the ray within [t_min, t_max]. Per axis the slab's two
 * distances are ordered by one comparison, so that a NaN (the origin on a slab plane of a direction parallel
 * to it: 0 x inf) stays where the comparisons below ignore it; no branches. (The ordering makes an inverted
 * box look like a real one: only an all-degenerate BVH's root is empty, and the queries skip that BVH.) */
LTC__RAY_INLINE int ltc__box_test(const ltc__ray *r, const ltc_bvh_node *nd, float t_min, float t_max, float *t_enter)
{
    float tn = t_min, tf = t_max;
    int k;
    for (k = 0; k < 3; k++) {
        float a = (nd->box_min[k] - r->o[k]) * r->inv[k];
        float b = (nd->box_max[k] - r->o[k]) * r->inv[k];
        float lo = a > b ? b : a, hi = a > b ? a : b;
        hi *= LTC__BVH_FAR_SCALE;
        tn = lo > tn ? lo : tn;
        tf = hi < tf ? hi : tf;
    }
    *t_enter = tn;
    return tn <= tf;
}

LTC__RAY_INLINE const float *ltc__bvh_vtx(const ltc_bvh *bvh, uint32_t tri, int k)
{
    return bvh->positions + 3u * (size_t)bvh->indices[3u * (size_t)tri + (unsigned)k];
}

/* core/bvh.c: any hit below node idx (its box tested first), the triangle hit in *tri when tri is not NULL --
 * ltc_bvh_occluded is this from the root */
int ltc__bvh_occluded_from(const ltc_bvh *bvh, const ltc__ray *r, uint32_t idx, float t_min, float t_max, uint32_t *tri);
/* core/bvh.c: the canonical closest hit (the smallest t; of equal t the smallest triangle index: what a brute
 * force loop over the triangles in index order keeps) below node idx, or of one triangle, folded into *h and
 * *found (with !*found, h->t is the far limit) */
void ltc__bvh_closest_from(const ltc_bvh *bvh, const ltc__ray *r, uint32_t idx, float t_min, ltc_ray_hit *h, int *found);
void ltc__bvh_closest_tri(const ltc_bvh *bvh, const ltc__ray *r, uint32_t tri, float t_min, ltc_ray_hit *h, int *found);

#endif
