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
#include "scene_ray.h"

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

/* ---- the occluder map ----------------------------------------------------------------------------------- *
 *
 * For one point: origin o (the offset ray origin) and geometric normal n. A ray of the visibility has d.n > 0,
 * so it stays in the half-space (x - o).n >= 0 and can only hit what reaches into it. The map is a cube map
 * of directions in the world frame (6 faces of VIS_MAP_N x VIS_MAP_N cells; face 2a + s is axis a, s = 1 for
 * its negative side; on it u = d[a+1] / |d[a]|, v = d[a+2] / |d[a]|, cells of width 2 / N over [-1, 1]) and
 * each cell holds a list of what can be hit by a ray whose direction lies in it: BVH nodes (a ray then
 * traverses that subtree) and single triangles. It is built by a traversal of the BVH from o:
 *   - a node whose box lies below the plane (x - o).n = -eps_h is dropped (every corner below it);
 *   - a node whose box does not hold o and whose conservative projection covers at most VIS_MAP_AGG cells
 *     goes into those cells' lists (far geometry: a few cells per node);
 *   - other inner nodes are opened; the triangles of other leaves are clipped to the half-space, projected
 *     face by face (central projection maps segments to segments) and rasterised row by row into the cells
 *     they touch (near geometry, e.g. the walls of a crease).
 * Every projection is widened by a margin larger than the rounding of the ray-triangle test (pad: a few ulps
 * of the scene's largest coordinate, over the distance from o), so a ray that the BVH would find blocked by
 * a triangle meets that triangle in its cell's list: the answer from the map is the BVH's, bit for bit (tested
 * against the BVH on every pair of the scene tests and the Blender frames). A cell with an empty list answers
 * "open" without a ray; a point whose map is empty (a convex neighbourhood: nothing reaches above its plane)
 * answers every triangle above its horizon with 255 without looking at its rays. When the list pool of a
 * point overflows, or o lies within the margin of a triangle, the point is traced through the whole BVH. */

#ifndef VIS_MAP_N
#define VIS_MAP_N 16u
#endif
#define VIS_MAP_CELLS (6u * VIS_MAP_N * VIS_MAP_N)
#ifndef VIS_MAP_AGG
#define VIS_MAP_AGG 4u
#endif
#define VIS_MAP_AGG_X            /* an inner node covering at most this many cells is one entry per cell */
#ifndef VIS_MAP_AGG_LEAF
#define VIS_MAP_AGG_LEAF 16u
#endif
#define VIS_MAP_AGG_LEAF_X      /* a leaf (or a triangle) covering at most this many cells likewise */
#ifndef VIS_MAP_NEAR
#define VIS_MAP_NEAR 0.25f         /* an inner node wider than this times its distance from o is opened without its
                                     rectangles (it would cover more than VIS_MAP_AGG cells) */
#endif
#ifndef VIS_MAP_NEAR_LEAF
#define VIS_MAP_NEAR_LEAF 0.5f    /* likewise a leaf (VIS_MAP_AGG_LEAF cells): its triangles are mapped one by one */
#endif
#define VIS_MAP_POOL 16384u       /* list entries per worker */
#define VIS_MAP_EMPTY UINT32_MAX
#define VIS_NONE UINT32_MAX
#define VIS_MAP_TRI 0x80000000u   /* an entry naming a triangle (else a node) */
#define VIS_MAP_UV_MARGIN 1e-4f   /* of the float divisions in (u, v) */
#define VIS_MAP_FRUSTUM 1.001f    /* faces' frusta, widened for the clipping's rounding */
#define VIS_DIR_GRAIN 64u         /* light triangles per task of the direction table */

/* the cell of direction d (nonzero): the face of its largest |component| (the lowest axis on ties) */
static uint32_t cube_cell(const float d[3])
{
    float ax = fabsf(d[0]), ay = fabsf(d[1]), az = fabsf(d[2]), w, u, v;
    unsigned a = ax >= ay ? (ax >= az ? 0u : 2u) : (ay >= az ? 1u : 2u), f;
    int i, j;
    w = fabsf(d[a]);
    if (!(w > 0.0f))
        return 0;
    u = d[(a + 1u) % 3u] / w;
    v = d[(a + 2u) % 3u] / w;
    f = 2u * a + (d[a] < 0.0f ? 1u : 0u);
    i = (int)((u + 1.0f) * (0.5f * (float)VIS_MAP_N));
    j = (int)((v + 1.0f) * (0.5f * (float)VIS_MAP_N));
    i = i < 0 ? 0 : i >= (int)VIS_MAP_N ? (int)VIS_MAP_N - 1 : i;
    j = j < 0 ? 0 : j >= (int)VIS_MAP_N ? (int)VIS_MAP_N - 1 : j;
    return (f * VIS_MAP_N + (unsigned)j) * VIS_MAP_N + (unsigned)i;
}

/* the cell index range [*c0, *c1] of the coordinate interval [lo, hi] (already widened); 0 when it misses
 * [-1, 1] */
static inline int cell_range(float lo, float hi, int *c0, int *c1)
{
    float s = 0.5f * (float)VIS_MAP_N;
    if (!(hi >= -1.0f) || !(lo <= 1.0f) || !(lo <= hi))
        return 0;
    lo = lo < -1.0f ? -1.0f : lo;
    hi = hi > 1.0f ? 1.0f : hi;
    *c0 = (int)((lo + 1.0f) * s);
    *c1 = (int)((hi + 1.0f) * s);
    *c0 = *c0 >= (int)VIS_MAP_N ? (int)VIS_MAP_N - 1 : *c0;
    *c1 = *c1 >= (int)VIS_MAP_N ? (int)VIS_MAP_N - 1 : *c1;
    return 1;
}

typedef struct vis_map {
    uint32_t *head;   /* VIS_MAP_CELLS */
    uint32_t *pool;   /* VIS_MAP_POOL x (item, next) */
    uint32_t *stack;  /* LTC_BVH_STACK */
    uint32_t used, nodes;
    int full;
} vis_map;

static int map_add(vis_map *m, uint32_t cell, uint32_t item)
{
    uint32_t e = m->used;
    if (e >= VIS_MAP_POOL) {
        m->full = 1;
        return 0;
    }
    m->pool[2u * e] = item;
    m->pool[2u * e + 1u] = m->head[cell];
    m->head[cell] = e;
    m->used = e + 1u;
    return 1;
}

/* item into every cell of the rectangles rect[f] with area[f] > 0 */
static int map_rects(vis_map *m, int rect[6][4], const uint32_t area[6], uint32_t item)
{
    unsigned f;
    for (f = 0; f < 6u; f++) {
        int i, j;
        if (!area[f])
            continue;
        for (j = rect[f][2]; j <= rect[f][3]; j++)
            for (i = rect[f][0]; i <= rect[f][1]; i++)
                if (!map_add(m, (f * VIS_MAP_N + (unsigned)j) * VIS_MAP_N + (unsigned)i, item))
                    return 0;
    }
    return 1;
}

/* face f's (x, y, w) coordinates of q */
static void face_coords(unsigned f, const float q[3], float out[3])
{
    unsigned a = f >> 1;
    out[0] = q[(a + 1u) % 3u];
    out[1] = q[(a + 2u) % 3u];
    out[2] = (f & 1u) ? -q[a] : q[a];
}

/* 0 when no point with w <= w1, x in [x0, x1], y in [y0, y1] lies in a face's (widened) frustum
 * |x|, |y| <= VIS_MAP_FRUSTUM w: the smallest |x| or |y| of the box exceeds that at w1 */
static inline int face_reachable(float w1, float x0, float x1, float y0, float y1)
{
    float ax = x0 > 0.0f ? x0 : x1 < 0.0f ? -x1 : 0.0f, ay = y0 > 0.0f ? y0 : y1 < 0.0f ? -y1 : 0.0f, lim = VIS_MAP_FRUSTUM * w1;
    return ax <= lim && ay <= lim;
}

/* the rectangle of a box (relative to o, widened) on a face whose coordinates span x in [x0, x1], y in [y0, y1],
 * w in [w0, w1]: its cell count, or 0 */
static inline uint32_t face_rect(float x0, float x1, float y0, float y1, float w0, float w1, int r[4])
{
    float wmin, u0, u1, v0, v1;
    if (!(w1 > 0.0f) || !face_reachable(w1, x0, x1, y0, y1))
        return 0;
    wmin = w0 > 0.0f ? w0 : 0.0f;
    u0 = x0 >= 0.0f ? x0 / w1 : wmin > 0.0f ? x0 / wmin : -2.0f;
    u1 = x1 <= 0.0f ? x1 / w1 : wmin > 0.0f ? x1 / wmin : 2.0f;
    v0 = y0 >= 0.0f ? y0 / w1 : wmin > 0.0f ? y0 / wmin : -2.0f;
    v1 = y1 <= 0.0f ? y1 / w1 : wmin > 0.0f ? y1 / wmin : 2.0f;
    if (!cell_range(u0 - VIS_MAP_UV_MARGIN, u1 + VIS_MAP_UV_MARGIN, &r[0], &r[1]) ||
        !cell_range(v0 - VIS_MAP_UV_MARGIN, v1 + VIS_MAP_UV_MARGIN, &r[2], &r[3]))
        return 0;
    return (uint32_t)(r[1] - r[0] + 1) * (uint32_t)(r[3] - r[2] + 1);
}

/* the box's rectangles on the six faces (area[f] cells on face f); the cells in all */
static uint32_t box_rects(const float lo[3], const float hi[3], int rect[6][4], uint32_t area[6])
{
    /* face 2a + s: x = axis a + 1, y = axis a + 2 (mod 3), w = +-axis a (face_coords) */
    area[0] = face_rect(lo[1], hi[1], lo[2], hi[2], lo[0], hi[0], rect[0]);
    area[1] = face_rect(lo[1], hi[1], lo[2], hi[2], -hi[0], -lo[0], rect[1]);
    area[2] = face_rect(lo[2], hi[2], lo[0], hi[0], lo[1], hi[1], rect[2]);
    area[3] = face_rect(lo[2], hi[2], lo[0], hi[0], -hi[1], -lo[1], rect[3]);
    area[4] = face_rect(lo[0], hi[0], lo[1], hi[1], lo[2], hi[2], rect[4]);
    area[5] = face_rect(lo[0], hi[0], lo[1], hi[1], -hi[2], -lo[2], rect[5]);
    return area[0] + area[1] + area[2] + area[3] + area[4] + area[5];
}

/* clip the polygon p[0..n) (3 floats each) to a.q + b >= 0 (a 3-vector), into out; the new count */
static unsigned clip_poly(const float *p, unsigned n, const float a[3], float b, float *out)
{
    unsigned i, m = 0;
    for (i = 0; i < n; i++) {
        const float *P = p + 3u * i, *Q = p + 3u * ((i + 1u) % n);
        float dp = ltc__dot3(a, P) + b, dq = ltc__dot3(a, Q) + b;
        int k;
        if (dp >= 0.0f) {
            for (k = 0; k < 3; k++)
                out[3u * m + (unsigned)k] = P[k];
            m++;
        }
        if ((dp >= 0.0f) != (dq >= 0.0f)) {
            float s = dp / (dp - dq);
            for (k = 0; k < 3; k++)
                out[3u * m + (unsigned)k] = P[k] + s * (Q[k] - P[k]);
            m++;
        }
    }
    return m;
}

/* the triangle q[0..3) (relative to o) clipped to the half-space (q.n >= -eps_h) into the cells it touches on
 * every face, widened by mu in (u, v); 0 when the pool overflowed */
static int map_triangle(vis_map *m, uint32_t tri, const float q[9], const float n[3], float eps_h, float mu)
{
    float poly[3 * 4], fp[3 * 12], tmp[3 * 12], uv[2 * 12];
    unsigned np = clip_poly(q, 3, n, eps_h, poly), f, i, k;
    if (np < 3u)
        return 1;
    for (f = 0; f < 6u; f++) {
        static const float planes[4][3] = {{-1, 0, VIS_MAP_FRUSTUM}, {1, 0, VIS_MAP_FRUSTUM}, {0, -1, VIS_MAP_FRUSTUM}, {0, 1, VIS_MAP_FRUSTUM}};
        unsigned nf = np;
        float vmin = 2.0f, vmax = -2.0f, blo[3] = {FLT_MAX, FLT_MAX, FLT_MAX}, bhi[3] = {-FLT_MAX, -FLT_MAX, -FLT_MAX};
        int j0, j1, j, unbounded = 0;
        for (i = 0; i < np; i++) {
            face_coords(f, poly + 3u * i, fp + 3u * i);
            for (k = 0; k < 3u; k++) {
                blo[k] = fp[3u * i + k] < blo[k] ? fp[3u * i + k] : blo[k];
                bhi[k] = fp[3u * i + k] > bhi[k] ? fp[3u * i + k] : bhi[k];
            }
        }
        if (!(bhi[2] > 0.0f) || !face_reachable(bhi[2], blo[0], bhi[0], blo[1], bhi[1]))
            continue; /* (the polygon's box misses the face's frustum) */
        for (k = 0; k < 4u && nf >= 3u; k++) {
            nf = clip_poly(fp, nf, planes[k], 0.0f, tmp);
            memcpy(fp, tmp, 3u * nf * sizeof(float));
        }
        if (nf < 3u)
            continue;
        for (i = 0; i < nf; i++) {
            float w = fp[3u * i + 2u];
            if (!(w > 0.0f)) {
                unbounded = 1;
                break;
            }
            uv[2u * i] = fp[3u * i] / w;
            uv[2u * i + 1u] = fp[3u * i + 1u] / w;
            vmin = uv[2u * i + 1u] < vmin ? uv[2u * i + 1u] : vmin;
            vmax = uv[2u * i + 1u] > vmax ? uv[2u * i + 1u] : vmax;
        }
        if (unbounded) { /* a vertex at the apex (rounding): the whole face */
            uint32_t c;
            for (c = f * VIS_MAP_N * VIS_MAP_N; c < (f + 1u) * VIS_MAP_N * VIS_MAP_N; c++)
                if (!map_add(m, c, VIS_MAP_TRI | tri))
                    return 0;
            continue;
        }
        if (!cell_range(vmin - mu, vmax + mu, &j0, &j1))
            continue;
        for (j = j0; j <= j1; j++) {
            float lo = -1.0f + 2.0f * (float)j / (float)VIS_MAP_N - mu, hi = -1.0f + 2.0f * (float)(j + 1) / (float)VIS_MAP_N + mu;
            float umin = 2.0f, umax = -2.0f;
            int i0, i1, c;
            for (i = 0; i < nf; i++) { /* the edge (P, Q) clipped to the row's band lo <= v <= hi */
                const float *P = uv + 2u * i, *Q = uv + 2u * ((i + 1u) % nf);
                float s0 = 0.0f, s1 = 1.0f, dv = Q[1] - P[1];
                if (dv != 0.0f) {
                    float a = (lo - P[1]) / dv, b = (hi - P[1]) / dv;
                    if (a > b) {
                        float t = a;
                        a = b, b = t;
                    }
                    s0 = a > 0.0f ? a : 0.0f;
                    s1 = b < 1.0f ? b : 1.0f;
                    if (s0 > s1)
                        continue;
                } else if (P[1] < lo || P[1] > hi) {
                    continue;
                }
                {
                    float ua = P[0] + s0 * (Q[0] - P[0]), ub = P[0] + s1 * (Q[0] - P[0]);
                    umin = ua < umin ? ua : umin;
                    umin = ub < umin ? ub : umin;
                    umax = ua > umax ? ua : umax;
                    umax = ub > umax ? ub : umax;
                }
            }
            if (!cell_range(umin - mu, umax + mu, &i0, &i1))
                continue;
            for (c = i0; c <= i1; c++)
                if (!map_add(m, (f * VIS_MAP_N + (unsigned)j) * VIS_MAP_N + (unsigned)c, VIS_MAP_TRI | tri))
                    return 0;
        }
    }
    return 1;
}

typedef enum map_kind { MAP_EMPTY, MAP_LISTS, MAP_FALLBACK } map_kind;

/* the map of the point at o with normal n; pad: the rounding allowance of a coordinate, eps_h: the plane's */
static map_kind map_build(vis_map *m, const ltc_bvh *bvh, const float o[3], const float n[3], float pad, float eps_h)
{
    uint32_t sp = 0;
    float on = ltc__dot3(o, n);
    memset(m->head, 0xff, VIS_MAP_CELLS * sizeof(uint32_t));
    m->used = 0;
    m->nodes = 0;
    m->full = 0;
    if (!bvh->nodes || bvh->leaf_triangle_count == 0)
        return MAP_EMPTY;
    m->stack[sp++] = 0;
    while (sp > 0) {
        uint32_t idx = m->stack[--sp];
        const ltc_bvh_node *nd = &bvh->nodes[idx];
        float lo[3], hi[3], top = -on, bottom = -on, gap2 = 0.0f, ext = 0.0f;
        int k, inside = 1;
        m->nodes++;
        for (k = 0; k < 3; k++) {
            float g;
            top += n[k] * (n[k] >= 0.0f ? nd->box_max[k] : nd->box_min[k]);
            bottom += n[k] * (n[k] >= 0.0f ? nd->box_min[k] : nd->box_max[k]);
            lo[k] = nd->box_min[k] - o[k] - pad;
            hi[k] = nd->box_max[k] - o[k] + pad;
            g = lo[k] > 0.0f ? lo[k] : hi[k] < 0.0f ? -hi[k] : 0.0f;
            inside &= g == 0.0f;
            gap2 += g * g;
            ext = hi[k] - lo[k] > ext ? hi[k] - lo[k] : ext;
        }
        if (top < -eps_h)
            continue; /* the whole box below the plane */
        /* (a box wider than VIS_MAP_NEAR x its distance covers more cells than a list entry may: opened unasked) */
        {
            float near = nd->count ? VIS_MAP_NEAR_LEAF : VIS_MAP_NEAR;
            if (!inside && ext * ext > near * near * gap2)
                inside = 1;
        }
        if (!inside && !nd->count && (bottom >= -eps_h || top >= -bottom)) { /* a far inner node at least half above the plane */
            int rect[6][4];
            uint32_t area[6];
            if (box_rects(lo, hi, rect, area) <= VIS_MAP_AGG) {
                if (!map_rects(m, rect, area, idx))
                    return MAP_FALLBACK;
                continue;
            }
        }
        if (!nd->count) {
            if (sp + 2u > LTC_BVH_STACK) /* cannot happen: depth <= LTC_BVH_MAX_DEPTH */
                return MAP_FALLBACK;
            { /* the nearer child pushed first, so that the farther one is listed first and the lists (last in,
                 first out) hold their nearer entries first: a blocked ray meets its blocker sooner */
                const ltc_bvh_node *c0 = &bvh->nodes[nd->first], *c1 = c0 + 1;
                float d0 = 0.0f, d1 = 0.0f;
                for (k = 0; k < 3; k++) {
                    float e0 = 0.5f * (c0->box_min[k] + c0->box_max[k]) - o[k], e1 = 0.5f * (c1->box_min[k] + c1->box_max[k]) - o[k];
                    d0 += e0 * e0, d1 += e1 * e1;
                }
                m->stack[sp++] = d0 <= d1 ? nd->first : nd->first + 1u;
                m->stack[sp++] = d0 <= d1 ? nd->first + 1u : nd->first;
            }
            continue;
        }
        if (!inside) { /* a leaf with a triangle above the plane and a small projection: one entry per cell */
            uint32_t i, area[6];
            int rect[6][4], any = 0;
            for (i = nd->first; i < nd->first + nd->count && !any; i++) {
                int c;
                for (c = 0; c < 3; c++) {
                    const float *v = ltc__bvh_vtx(bvh, bvh->triangle_order[i], c);
                    float h = n[0] * (v[0] - o[0]) + n[1] * (v[1] - o[1]) + n[2] * (v[2] - o[2]);
                    any |= !(h < -eps_h);
                }
            }
            if (!any)
                continue;
            if (box_rects(lo, hi, rect, area) <= VIS_MAP_AGG_LEAF) {
                if (!map_rects(m, rect, area, idx))
                    return MAP_FALLBACK;
                continue;
            }
        }
        {
            uint32_t i;
            for (i = nd->first; i < nd->first + nd->count; i++) {
                uint32_t tri = bvh->triangle_order[i];
                float q[9], tlo[3], thi[3], d2 = 0.0f, mu;
                int c, below = 1;
                for (c = 0; c < 3; c++) {
                    const float *v = ltc__bvh_vtx(bvh, tri, c);
                    for (k = 0; k < 3; k++)
                        q[3 * c + k] = v[k] - o[k];
                    below &= ltc__dot3(q + 3 * c, n) < -eps_h;
                }
                if (below)
                    continue;
                for (k = 0; k < 3; k++) {
                    float a = q[k] < q[3 + k] ? q[k] : q[3 + k], b = q[k] > q[3 + k] ? q[k] : q[3 + k], g;
                    tlo[k] = (q[6 + k] < a ? q[6 + k] : a) - pad;
                    thi[k] = (q[6 + k] > b ? q[6 + k] : b) + pad;
                    g = tlo[k] > 0.0f ? tlo[k] : thi[k] < 0.0f ? -thi[k] : 0.0f;
                    d2 += g * g;
                }
                {
                    /* a lower bound of o's distance to the triangle: to its box, or to its plane */
                    float e1[3], e2[3], nt[3], l2, dist = sqrtf(d2);
                    for (k = 0; k < 3; k++)
                        e1[k] = q[3 + k] - q[k], e2[k] = q[6 + k] - q[k];
                    ltc__cross3(e1, e2, nt);
                    l2 = ltc__dot3(nt, nt);
                    if (l2 > 0.0f) {
                        float dp = fabsf(ltc__dot3(nt, q)) / sqrtf(l2) - pad;
                        dist = dp > dist ? dp : dist;
                    }
                    if (!(dist > 2.0f * pad))
                        return MAP_FALLBACK; /* o (nearly) on the triangle */
                    mu = VIS_MAP_UV_MARGIN + 3.5f * pad / dist;
                }
                if (d2 > 0.0f) { /* o outside the triangle's box: the box's rectangles when they are small */
                    int rect[6][4];
                    uint32_t area[6];
                    if (box_rects(tlo, thi, rect, area) <= VIS_MAP_AGG_LEAF) {
                        if (!map_rects(m, rect, area, VIS_MAP_TRI | tri))
                            return MAP_FALLBACK;
                        continue;
                    }
                }
                if (!map_triangle(m, tri, q, n, eps_h, mu))
                    return MAP_FALLBACK;
            }
        }
    }
    return m->used ? MAP_LISTS : MAP_EMPTY;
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

void ltc_visibility_config_init(ltc_visibility_config *cfg)
{
    if (!cfg)
        return;
    memset(cfg, 0, sizeof *cfg);
    cfg->rays = 4;
    cfg->method = LTC_VISIBILITY_OCCLUDER_MAP;
}

/* the layout: fractions, hit means; scratch: the direction table (table_rays per triangle), its cells, each
 * worker's map and counters */
static size_t vis_bytes(uint32_t point_count, uint32_t triangle_count, unsigned workers, unsigned table_rays,
                        unsigned channels)
{
    size_t at, pairs, dirs;
    if (workers == 0)
        workers = 1;
    if (triangle_count && (size_t)point_count > SIZE_MAX / triangle_count)
        return SIZE_MAX;
    pairs = (size_t)point_count * triangle_count;
    dirs = (size_t)triangle_count;
    dirs = dirs > SIZE_MAX / table_rays ? SIZE_MAX : dirs * table_rays;
    at = add_cost(0, pairs, 1);
    if (channels) {
        if (pairs > SIZE_MAX / channels)
            return SIZE_MAX;
        at = add_cost(at, pairs * channels, sizeof(float));
    }
    at = add_cost(at, dirs, 3u * sizeof(float));
    at = add_cost(at, dirs, sizeof(uint16_t));
    at = add_cost(at, workers, sizeof(ltc_visibility_stats));
    at = add_cost(at, (size_t)workers * (VIS_MAP_CELLS + 2u * VIS_MAP_POOL + LTC_BVH_STACK), sizeof(uint32_t));
    return at;
}

size_t ltc_visibility_bytes(uint32_t point_count, uint32_t triangle_count, unsigned workers)
{
    return vis_bytes(point_count, triangle_count, workers, VIS_MAX_RAYS, 0);
}

size_t ltc_visibility_config_bytes(uint32_t point_count, uint32_t triangle_count, unsigned workers,
                                   const ltc_visibility_config *cfg)
{
    if (!cfg || cfg->rays < 1u || cfg->rays > VIS_MAX_RAYS ||
        (cfg->hit_attribute && (cfg->hit_channels < 1u || cfg->hit_channels > LTC_VISIBILITY_MAX_CHANNELS)))
        return SIZE_MAX;
    return vis_bytes(point_count, triangle_count, workers, cfg->rays, cfg->hit_attribute ? cfg->hit_channels : 0u);
}

/* ---- the work ------------------------------------------------------------------------------------------- */

typedef struct vis_job {
    const ltc_bvh *bvh;
    const ltc_gbuffer *gb;
    const ltc_light_mesh *light;
    unsigned rays, channels;
    ltc_visibility_method method;
    const float *attr;
    float offset, pad, eps_h;
    float *dirs;       /* rays x 3 per light triangle */
    uint16_t *cells;   /* rays per light triangle */
    uint32_t *maps;    /* per worker: heads, pool, stack */
    ltc_visibility_stats *stats; /* per worker */
    uint8_t *out;
    float *hit;
} vis_job;

static void dir_task(void *arg, size_t task, unsigned worker)
{
    vis_job *j = (vis_job *)arg;
    const ltc_light_mesh *L = j->light;
    size_t begin, end, t;
    unsigned r;
    int k;
    (void)worker;
    ltc_partition_range(L->triangle_count, VIS_DIR_GRAIN, task, &begin, &end);
    for (t = begin; t < end; t++) {
        float v[3][3];
        arvo_tri at;
        for (k = 0; k < 9; k++)
            v[k / 3][k % 3] = L->vertex[k][t];
        arvo_setup(&at, v[0], v[1], v[2]);
        for (r = 0; r < j->rays; r++) {
            float u1, u2, *d = j->dirs + 3u * (t * j->rays + r);
            ltc_visibility_stratum(j->rays, r, &u1, &u2);
            arvo_sample(&at, u1, u2, d);
            j->cells[t * j->rays + r] = (uint16_t)cube_cell(d);
        }
    }
}

/* the attribute at a hit, added to sum */
static void add_attribute(const vis_job *j, const ltc_ray_hit *h, float *sum)
{
    const uint32_t *ix = j->bvh->indices + 3u * (size_t)h->triangle;
    const float *a0 = j->attr + (size_t)ix[0] * j->channels, *a1 = j->attr + (size_t)ix[1] * j->channels,
                *a2 = j->attr + (size_t)ix[2] * j->channels;
    float w0 = 1.0f - h->b1 - h->b2;
    unsigned c;
    for (c = 0; c < j->channels; c++) {
        float x = w0 * a0[c];
        float y = h->b1 * a1[c];
        float z = h->b2 * a2[c];
        sum[c] += x + y + z;
    }
}

/* 1 when the ray hits what a list item names (a triangle or a subtree) */
static int item_occluded(const ltc_bvh *bvh, const ltc__ray *r, uint32_t item)
{
    if (item & VIS_MAP_TRI) {
        uint32_t tri = item & ~VIS_MAP_TRI;
        float t, b1, b2;
        return ltc__tri_test(r, ltc__bvh_vtx(bvh, tri, 0), ltc__bvh_vtx(bvh, tri, 1), ltc__bvh_vtx(bvh, tri, 2), 0.0f, FLT_MAX,
                             &t, &b1, &b2);
    }
    return ltc__bvh_occluded_from(bvh, r, item, 0.0f, FLT_MAX, NULL);
}

/* one ray from o along d: 1 when blocked (and, with an attribute, the canonical closest hit in *h). cell:
 * d's cell in the map, or the whole BVH when map is NULL. *last: the list item that blocked the point's last
 * blocked ray (VIS_NONE at first), tried first -- a hit on it is a hit (any hit will do) */
static int trace(const vis_job *j, const vis_map *map, uint32_t cell, const float o[3], const float d[3], ltc_ray_hit *h,
                 uint32_t *last)
{
    ltc__ray r;
    uint32_t e;
    int found = 0;
    if (j->bvh->leaf_triangle_count == 0) /* an all-degenerate mesh: nothing to hit */
        return 0;
    ltc__ray_setup(&r, o, d);
    if (!j->attr) {
        if (!map)
            return ltc__bvh_occluded_from(j->bvh, &r, 0, 0.0f, FLT_MAX, NULL);
        if (*last != VIS_NONE && item_occluded(j->bvh, &r, *last))
            return 1;
        for (e = map->head[cell]; e != VIS_MAP_EMPTY; e = map->pool[2u * e + 1u]) {
            uint32_t item = map->pool[2u * e];
            if (item != *last && item_occluded(j->bvh, &r, item)) {
                *last = item;
                return 1;
            }
        }
        return 0;
    }
    h->t = FLT_MAX;
    if (!map) {
        ltc__bvh_closest_from(j->bvh, &r, 0, 0.0f, h, &found);
        return found;
    }
    for (e = map->head[cell]; e != VIS_MAP_EMPTY; e = map->pool[2u * e + 1u]) {
        uint32_t item = map->pool[2u * e];
        if (item & VIS_MAP_TRI)
            ltc__bvh_closest_tri(j->bvh, &r, item & ~VIS_MAP_TRI, 0.0f, h, &found);
        else
            ltc__bvh_closest_from(j->bvh, &r, item, 0.0f, h, &found);
    }
    return found;
}

static void vis_task(void *arg, size_t task, unsigned worker)
{
    vis_job *j = (vis_job *)arg;
    const ltc_gbuffer *gb = j->gb;
    const ltc_light_mesh *L = j->light;
    size_t T = L->triangle_count, begin, end, p, t;
    unsigned rays = j->rays, r, C = j->channels;
    uint32_t *mw = j->maps + (size_t)worker * (VIS_MAP_CELLS + 2u * VIS_MAP_POOL + LTC_BVH_STACK);
    ltc_visibility_stats *st = j->stats + worker;
    vis_map map;
    int k;
    map.head = mw;
    map.pool = mw + VIS_MAP_CELLS;
    map.stack = mw + VIS_MAP_CELLS + 2u * VIS_MAP_POOL;
    ltc_partition_range(gb->point_count, VIS_GRAIN, task, &begin, &end);
    for (p = begin; p < end; p++) {
        float o[3], n[3], sum[LTC_VISIBILITY_MAX_CHANNELS];
        map_kind kind = MAP_FALLBACK;
        const vis_map *mp = NULL;
        uint32_t last = VIS_NONE;
        for (k = 0; k < 3; k++) {
            n[k] = gb->geometric_normal[k][p];
            o[k] = gb->position[k][p] + j->offset * n[k];
        }
        if (j->method == LTC_VISIBILITY_OCCLUDER_MAP)
            kind = map_build(&map, j->bvh, o, n, j->pad, j->eps_h);
        if (kind == MAP_LISTS)
            mp = &map;
        st->points_empty += kind == MAP_EMPTY;
        st->points_fallback += kind == MAP_FALLBACK && j->method == LTC_VISIBILITY_OCCLUDER_MAP;
        st->map_entries += kind == MAP_LISTS ? map.used : 0u;
        st->map_nodes += j->method == LTC_VISIBILITY_OCCLUDER_MAP ? map.nodes : 0u;
        /* every triangle: 255 when it reaches above the horizon, else 0 (the answer for an empty map) */
        {
            const float *x0 = L->vertex[0], *y0 = L->vertex[1], *z0 = L->vertex[2], *x1 = L->vertex[3], *y1 = L->vertex[4],
                        *z1 = L->vertex[5], *x2 = L->vertex[6], *y2 = L->vertex[7], *z2 = L->vertex[8];
            uint8_t *row = j->out + p * T;
            for (t = 0; t < T; t++) {
                float h0 = x0[t] * n[0] + y0[t] * n[1] + z0[t] * n[2], h1 = x1[t] * n[0] + y1[t] * n[1] + z1[t] * n[2],
                      h2 = x2[t] * n[0] + y2[t] * n[1] + z2[t] * n[2];
                row[t] = (uint8_t)(((h0 > 0.0f) | (h1 > 0.0f) | (h2 > 0.0f)) ? 255u : 0u);
            }
            if (C)
                memset(j->hit + p * T * C, 0, T * C * sizeof(float));
        }
        if (kind == MAP_EMPTY)
            continue;
        for (t = 0; t < T; t++) {
            float v[3][3], h0, h1, h2, *hm = C ? j->hit + (p * T + t) * C : NULL;
            unsigned up = 0, open = 0, c;
            const float *dirs = j->dirs + 3u * t * rays;
            const uint16_t *cells = j->cells + t * rays;
            uint8_t *out = j->out + p * T + t;
            ltc_ray_hit h;
            if (!*out) /* entirely below the horizon */
                continue;
            for (c = 0; c < C; c++)
                sum[c] = 0.0f;
            for (r = 0; r < rays; r++) {
                const float *d = dirs + 3u * r;
                if (!(ltc__dot3(d, n) > 0.0f))
                    continue;
                up++;
                st->directions++;
                if (mp && mp->head[cells[r]] == VIS_MAP_EMPTY) {
                    open++;
                    continue;
                }
                st->traced++;
                if (trace(j, mp, cells[r], o, d, &h, &last)) {
                    if (C)
                        add_attribute(j, &h, sum);
                } else {
                    open++;
                }
            }
            if (up == 0) { /* no direction above the horizon: ask the triangle's highest vertex */
                const float *d;
                float dn[3];
                for (k = 0; k < 9; k++)
                    v[k / 3][k % 3] = L->vertex[k][t];
                h0 = ltc__dot3(v[0], n), h1 = ltc__dot3(v[1], n), h2 = ltc__dot3(v[2], n);
                d = h0 >= h1 && h0 >= h2 ? v[0] : h1 >= h2 ? v[1] : v[2];
                up = 1;
                st->directions++;
                if (ltc__normalize3(d, dn)) {
                    uint32_t cell = cube_cell(dn);
                    if (mp && mp->head[cell] == VIS_MAP_EMPTY) {
                        open = 1;
                    } else {
                        st->traced++;
                        if (trace(j, mp, cell, o, dn, &h, &last)) {
                            if (C)
                                add_attribute(j, &h, sum);
                        } else {
                            open = 1;
                        }
                    }
                }
            }
            *out = (uint8_t)((255u * open + up / 2u) / up);
            if (C && open < up)
                for (c = 0; c < C; c++)
                    hm[c] = sum[c] / (float)(up - open);
        }
    }
}

static ltc_status vis_run(ltc_visibility *vis, const ltc_scene *scene, const ltc_gbuffer *gb,
                          const ltc_light_mesh *light, const ltc_visibility_config *cfg, unsigned table_rays,
                          const ltc_port *port, ltc_arena *arena, ltc_error *err)
{
    ltc_arena_mark mark, scratch_mark;
    vis_job job;
    ltc_status st;
    size_t T, P, t, need, pairs;
    unsigned workers = ltc_port_workers(port), rays, C, w;
    int k;
    if (!vis || !scene || !gb || !light || !arena || !cfg)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "visibility: NULL argument");
    if (!scene->bvh.nodes || !scene->mesh)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "visibility: the scene is not built");
    rays = cfg->rays;
    if (rays < 1u || rays > VIS_MAX_RAYS)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "visibility: rays %u outside 1..%u", rays, VIS_MAX_RAYS);
    if (cfg->method != LTC_VISIBILITY_OCCLUDER_MAP && cfg->method != LTC_VISIBILITY_BVH_RAYS)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "visibility: unknown method %d", (int)cfg->method);
    C = cfg->hit_attribute ? cfg->hit_channels : 0u;
    if (cfg->hit_attribute && (C < 1u || C > LTC_VISIBILITY_MAX_CHANNELS))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "visibility: hit_channels %u outside 1..%u", cfg->hit_channels,
                             LTC_VISIBILITY_MAX_CHANNELS);
    if (C) {
        size_t i, n = (size_t)scene->mesh->vertex_count * C;
        for (i = 0; i < n; i++)
            if (!(cfg->hit_attribute[i] - cfg->hit_attribute[i] == 0.0f))
                return ltc_error_set(err, LTC_ERR_NOT_FINITE, "visibility: hit_attribute of vertex %zu channel %zu is not finite",
                                     i / C, i % C);
    }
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
    need = vis_bytes((uint32_t)P, (uint32_t)T, workers, table_rays, C);
    if (need == SIZE_MAX)
        return ltc_error_set(err, LTC_ERR_LIMIT, "visibility: %zu points x %zu triangles overflow", P, T);
    pairs = P * T;
    memset(&job, 0, sizeof job);
    mark = ltc_arena_save(arena);
    st = ltc_arena_alloc_array(arena, pairs, 1, 0, (void **)&job.out);
    if (st == LTC_OK && C)
        st = ltc_arena_alloc_array(arena, pairs * C, sizeof(float), 0, (void **)&job.hit);
    scratch_mark = ltc_arena_save(arena);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(arena, T * table_rays, 3u * sizeof(float), 0, (void **)&job.dirs);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(arena, T * table_rays, sizeof(uint16_t), 0, (void **)&job.cells);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(arena, workers, sizeof(ltc_visibility_stats), 0, (void **)&job.stats);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(arena, (size_t)workers * (VIS_MAP_CELLS + 2u * VIS_MAP_POOL + LTC_BVH_STACK),
                                   sizeof(uint32_t), 0, (void **)&job.maps);
    if (st != LTC_OK) {
        ltc_arena_rewind(arena, mark);
        return ltc_error_set(err, st, "visibility: %zu points x %zu triangles with %u workers need %zu arena bytes", P, T,
                             workers, need);
    }
    memset(job.stats, 0, workers * sizeof(ltc_visibility_stats));
    job.bvh = &scene->bvh;
    job.gb = gb;
    job.light = light;
    job.rays = rays;
    job.channels = C;
    job.method = cfg->method;
    job.attr = C ? cfg->hit_attribute : NULL;
    job.offset = 1e-4f * scene->scale;
    {
        /* pad: a few ulps of the largest coordinate the rays meet (the mesh's and the points' origins are
         * within scale of its box); eps_h: a tenth of the ray offset plus that */
        const ltc_bvh_node *root = &scene->bvh.nodes[0];
        float mx = 0.0f;
        for (k = 0; k < 3; k++) {
            float a = fabsf(root->box_min[k]), b = fabsf(root->box_max[k]);
            mx = a > mx ? a : mx;
            mx = b > mx ? b : mx;
        }
        if (!(mx <= FLT_MAX))
            mx = 0.0f; /* an all-degenerate mesh's empty root box */
        mx += scene->scale;
        job.pad = 8.0f * FLT_EPSILON * mx;
        job.eps_h = 1e-5f * scene->scale + 4.0f * job.pad;
    }
    st = LTC_OK;
    if (T && P)
        st = ltc_port_run(port, ltc_partition_count(T, VIS_DIR_GRAIN), dir_task, &job);
    if (st == LTC_OK && T)
        st = ltc_port_run(port, ltc_partition_count(P, VIS_GRAIN), vis_task, &job);
    if (st != LTC_OK) {
        ltc_arena_rewind(arena, mark);
        return ltc_error_set(err, st, "visibility: the port failed");
    }
    memset(&vis->stats, 0, sizeof vis->stats);
    for (w = 0; w < workers; w++) {
        vis->stats.directions += job.stats[w].directions;
        vis->stats.traced += job.stats[w].traced;
        vis->stats.points_empty += job.stats[w].points_empty;
        vis->stats.points_fallback += job.stats[w].points_fallback;
        vis->stats.map_entries += job.stats[w].map_entries;
        vis->stats.map_nodes += job.stats[w].map_nodes;
    }
    ltc_arena_rewind(arena, scratch_mark);
    vis->point_count = (uint32_t)P;
    vis->triangle_count = (uint32_t)T;
    vis->rays = rays;
    vis->fraction = job.out;
    vis->hit_channels = C;
    vis->hit_mean = job.hit;
    return LTC_OK;
}

ltc_status ltc_visibility_compute(ltc_visibility *vis, const ltc_scene *scene, const ltc_gbuffer *gb,
                                  const ltc_light_mesh *light, unsigned rays, const ltc_port *port,
                                  ltc_arena *arena, ltc_error *err)
{
    ltc_visibility_config cfg;
    ltc_visibility_config_init(&cfg);
    cfg.rays = rays;
    return vis_run(vis, scene, gb, light, &cfg, VIS_MAX_RAYS, port, arena, err);
}

ltc_status ltc_visibility_compute_config(ltc_visibility *vis, const ltc_scene *scene, const ltc_gbuffer *gb,
                                         const ltc_light_mesh *light, const ltc_visibility_config *cfg,
                                         const ltc_port *port, ltc_arena *arena, ltc_error *err)
{
    if (!cfg)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "visibility: NULL config");
    return vis_run(vis, scene, gb, light, cfg, cfg->rays, port, arena, err);
}
