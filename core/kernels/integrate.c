/* core/kernels/integrate.c -- LTC integration of spherical triangles, compiled once per SIMD back end.
 *
 * One lane computes, for one (lobe, triangle) pair:
 *   q_k = M^-1 v_k / |M^-1 v_k|          (the triangle in the lobe's cosine space)
 *   P  = {q} clipped to z >= 0           (edge by edge: each original edge keeps its part above the horizon,
 *                                          plus one horizon arc from the exit to the entry point)
 *   E  = (1/2pi) sum_e l_e (n_e . z)     (the clipped-cosine integral; l = atan2(|a x b|, a.b), evaluated as
 *                                          l (n.z) = (theta / sin theta) (a x b).z, a polynomial below)
 * and, for the moments, the cosine-weighted mean vector of P (Arvo's double axial moment with v = z)
 *   mu = int_P u (z.u) du = (1/3) [ z Omega(P) + sum_e (n_e.z) I_e ],
 *   I_e = int_e u ds = tan(l/2)(a + b) = (b - a) x n_e   (the first for short arcs, the second for long)
 *   Omega(P) = sum_e 2 atan2((a x b).z, 1 + a.z + b.z + a.b)       (apex z; Van Oosterom-Strackee)
 * from which Phi = amplitude |E| R normalize(M mu) approximates int_T D(w) w dw (the gradation-specular
 * approximation with m' = mu/|mu| and the Jacobian correction R of the size, see include/ltcir/integrate.h).
 * Every back end runs these same steps, with the same IEEE operations in the same order, so the results are
 * bit-identical across back ends.
 */
#include "../simd/simd.h"
#include "../simd/simd_math.h"
#include "../simd/kernels.h"

/* Plain multiply-then-add everywhere (no FMA): every back end computes bit-identical results, lane by lane,
 * as the scalar reference does (tests/integrate, case simd_agree, checks equality). */
#define FMA(a, b, c) ltc_v_add(ltc_v_mul((a), (b)), (c))
#define DOT3(ax, ay, az, bx, by, bz) FMA((ax), (bx), FMA((ay), (by), ltc_v_mul((az), (bz))))

#define INV_2PI 0.159154943092f
#define INV_PI 0.318309886184f

/* theta/sin(theta) as a function of x = cos(theta) in [0, 1]: a degree-9 polynomial in u = 1 - x (its own
 * Chebyshev interpolation of acos(x)/sqrt(1 - x^2); max relative error 2e-8 in exact arithmetic, 1.1e-7
 * evaluated in float). For x < 0, theta/sin(theta) = pi/sin(theta) - P(1 + x). */
LTC_KERNEL_INLINE ltc_vf theta_over_sin(ltc_vf u)
{
    ltc_vf p = FMA(u, ltc_v_set1(1.116282400e-02f), ltc_v_set1(-3.259168938e-02f));
    p = FMA(u, p, ltc_v_set1(5.097575858e-02f));
    p = FMA(u, p, ltc_v_set1(-3.355299681e-02f));
    p = FMA(u, p, ltc_v_set1(3.005917557e-02f));
    p = FMA(u, p, ltc_v_set1(2.016348951e-02f));
    p = FMA(u, p, ltc_v_set1(5.797780305e-02f));
    p = FMA(u, p, ltc_v_set1(1.332665682e-01f));
    p = FMA(u, p, ltc_v_set1(3.333353698e-01f));
    return FMA(u, p, ltc_v_set1(1.0f));
}

typedef struct lv3 {
    ltc_vf x, y, z;
} lv3;

LTC_KERNEL_INLINE lv3 lv3_mat(const ltc_vf a[9], ltc_vf x, ltc_vf y, ltc_vf z)
{
    lv3 r;
    r.x = FMA(a[0], x, FMA(a[1], y, ltc_v_mul(a[2], z)));
    r.y = FMA(a[3], x, FMA(a[4], y, ltc_v_mul(a[5], z)));
    r.z = FMA(a[6], x, FMA(a[7], y, ltc_v_mul(a[8], z)));
    return r;
}

LTC_KERNEL_INLINE lv3 lv3_sel(ltc_vm m, lv3 a, lv3 b)
{
    lv3 r;
    r.x = ltc_v_select(m, a.x, b.x);
    r.y = ltc_v_select(m, a.y, b.y);
    r.z = ltc_v_select(m, a.z, b.z);
    return r;
}

/* One step of bringing a vector's largest component s into [2^-32, 2^32]: multiply by 2^-64 where s > 2^32,
 * by 2^64 where s < 2^-32, in the lanes of `m` only. Powers of two: the direction is kept exactly (bar
 * components more than 2^90 below the largest, which may lose bits as subnormals). */
LTC_KERNEL_INLINE void lv3_rescale_step(lv3 *v, ltc_vf *s, ltc_vm m)
{
    const ltc_vf one = ltc_v_set1(1.0f);
    ltc_vf f = ltc_v_select(ltc_v_gt(*s, ltc_v_set1(0x1p32f)), ltc_v_set1(0x1p-64f), one);
    f = ltc_v_select(ltc_v_lt(*s, ltc_v_set1(0x1p-32f)), ltc_v_set1(0x1p64f), f);
    f = ltc_v_select(m, f, one);
    v->x = ltc_v_mul(v->x, f);
    v->y = ltc_v_mul(v->y, f);
    v->z = ltc_v_mul(v->z, f);
    *s = ltc_v_mul(*s, f);
}

/* The vectors k with !good[k] in some lane: rescaled there (two steps), their squared lengths, good[k] and
 * r[k] = |v[k]| recomputed. The rare path: out of line in the vector back ends, where inline its code cost
 * the common path about 4 % (register pressure); inline in the scalar one, where the call cost 30 %
 * (ltcir-bench integrate, min of 6 runs). */
#if LTC_VW > 1
LTC_KERNEL_NOINLINE void lv3_rescale3(lv3 *v, ltc_vf *r, ltc_vm *good)
#else
LTC_KERNEL_INLINE void lv3_rescale3(lv3 *v, ltc_vf *r, ltc_vm *good)
#endif
{
    const ltc_vf one = ltc_v_set1(1.0f);
    int k;
    LTC_UNROLL
    for (k = 0; k < 3; k++) {
        ltc_vm out = ltc_m_not(good[k]);
        ltc_vf s = ltc_v_max(ltc_v_abs(v[k].x), ltc_v_max(ltc_v_abs(v[k].y), ltc_v_abs(v[k].z))), l2;
        lv3_rescale_step(&v[k], &s, out);
        lv3_rescale_step(&v[k], &s, out);
        l2 = DOT3(v[k].x, v[k].y, v[k].z, v[k].x, v[k].y, v[k].z);
        good[k] = ltc_m_and(ltc_v_ge(l2, ltc_v_set1(1e-20f)), ltc_v_le(l2, ltc_v_set1(1e20f)));
        r[k] = ltc_v_select(out, ltc_v_sqrt(ltc_v_select(good[k], l2, one)), r[k]);
    }
}

/* Normalise three vectors with one division (1/|a| = |b||c| / (|a||b||c|)). A vector whose squared length is
 * outside [1e-20, 1e20] (where the squares and the products would leave float's range) is first scaled by
 * powers of two until its largest component is in [2^-32, 2^32] (two steps reach that from any finite
 * non-zero float); vectors in range are left exactly as they are, so the result of every lane depends on
 * that lane alone (bit-identical back ends). *ok is cleared in lanes where a vector is zero or not finite. */
LTC_KERNEL_INLINE void lv3_unit3(lv3 *v, ltc_vm *ok)
{
    const ltc_vf one = ltc_v_set1(1.0f);
    ltc_vf r[3], p, ip, inv[3];
    ltc_vm good[3], all;
    int k;
    LTC_UNROLL
    for (k = 0; k < 3; k++) {
        ltc_vf l2 = DOT3(v[k].x, v[k].y, v[k].z, v[k].x, v[k].y, v[k].z);
        good[k] = ltc_m_and(ltc_v_ge(l2, ltc_v_set1(1e-20f)), ltc_v_le(l2, ltc_v_set1(1e20f)));
        r[k] = ltc_v_sqrt(ltc_v_select(good[k], l2, one));
    }
    all = ltc_m_and(good[0], ltc_m_and(good[1], good[2]));
    if (!ltc_m_all(all)) { /* rare: very long or short vectors (or zero ones) in some lane */
        lv3 vc[3];
        ltc_vf rc[3];
        ltc_vm gc[3];
        LTC_UNROLL
        for (k = 0; k < 3; k++) /* copies: the hot path's own values keep no address (registers) */
            vc[k] = v[k], rc[k] = r[k], gc[k] = good[k];
        lv3_rescale3(vc, rc, gc);
        LTC_UNROLL
        for (k = 0; k < 3; k++)
            v[k] = vc[k], r[k] = rc[k], good[k] = gc[k];
        all = ltc_m_and(good[0], ltc_m_and(good[1], good[2]));
    }
    *ok = ltc_m_and(*ok, all);
    p = ltc_v_mul(ltc_v_mul(r[0], r[1]), r[2]);
    ip = ltc_v_div(one, p);
    inv[0] = ltc_v_mul(ltc_v_mul(r[1], r[2]), ip);
    inv[1] = ltc_v_mul(ltc_v_mul(r[0], r[2]), ip);
    inv[2] = ltc_v_mul(ltc_v_mul(r[0], r[1]), ip);
    LTC_UNROLL
    for (k = 0; k < 3; k++) {
        v[k].x = ltc_v_mul(v[k].x, inv[k]);
        v[k].y = ltc_v_mul(v[k].y, inv[k]);
        v[k].z = ltc_v_mul(v[k].z, inv[k]);
    }
}

/* The horizon crossings of the three edges (q_k, q_k+1) where q_k.z and q_k+1.z have opposite signs:
 * |p.z| q + |q.z| p on z = 0, normalised (three at once, one division). Lanes without a crossing compute a
 * harmless value (p when q.z = 0, (1, 0, 0) when both are 0), masked later. */
LTC_KERNEL_INLINE void crossings(const lv3 *q, lv3 *X)
{
    const ltc_vf one = ltc_v_set1(1.0f), zero = ltc_v_zero();
    ltc_vf r[3], p, ip, inv[3];
    int k;
    LTC_UNROLL
    for (k = 0; k < 3; k++) {
        const lv3 *a = &q[k], *b = &q[(k + 1) % 3];
        ltc_vf wa = ltc_v_abs(b->z), wb = ltc_v_abs(a->z), l2;
        ltc_vm good;
        X[k].x = FMA(wb, b->x, ltc_v_mul(wa, a->x));
        X[k].y = FMA(wb, b->y, ltc_v_mul(wa, a->y));
        X[k].z = zero;
        l2 = FMA(X[k].x, X[k].x, ltc_v_mul(X[k].y, X[k].y));
        good = ltc_v_gt(l2, ltc_v_set1(1e-24f));
        X[k].x = ltc_v_select(good, X[k].x, one);
        X[k].y = ltc_v_select(good, X[k].y, zero);
        r[k] = ltc_v_sqrt(ltc_v_select(good, l2, one));
    }
    p = ltc_v_mul(ltc_v_mul(r[0], r[1]), r[2]);
    ip = ltc_v_div(one, p);
    inv[0] = ltc_v_mul(ltc_v_mul(r[1], r[2]), ip);
    inv[1] = ltc_v_mul(ltc_v_mul(r[0], r[2]), ip);
    inv[2] = ltc_v_mul(ltc_v_mul(r[0], r[1]), ip);
    LTC_UNROLL
    for (k = 0; k < 3; k++) {
        X[k].x = ltc_v_mul(X[k].x, inv[k]);
        X[k].y = ltc_v_mul(X[k].y, inv[k]);
    }
}

typedef struct edge_acc {
    ltc_vf e;          /* sum l (n.z) */
    ltc_vf om;         /* sum of apex-z solid angles / 2 */
    ltc_vf mx, my, mz; /* sum (a x b).z (a + b) / (1 + a.b) */
} edge_acc;

/* Add the arc from a to b (unit vectors) in lanes `on`. `horizon`: both ends on z = 0, where the apex-z
 * solid angle of the arc equals its signed length. The moment term uses I_e = int_e u ds = (b - a) x n
 * for arcs longer than pi/2 (exact for an arc of the great circle with normal n, and better conditioned
 * there than the equivalent tan(l/2)(a + b)), so n.z I_e = c.z ((b - a) x c)/|c|^2 with c = a x b; shorter
 * arcs use n.z tan(l/2)(a + b) = c.z (a + b)/(1 + a.b), better conditioned for short ones. */
LTC_KERNEL_INLINE void edge(edge_acc *acc, lv3 a, lv3 b, ltc_vm on, int moments, int horizon)
{
    const ltc_vf zero = ltc_v_zero(), one = ltc_v_set1(1.0f);
    ltc_vf dx = ltc_v_sub(b.x, a.x), dy = ltc_v_sub(b.y, a.y), dz = ltc_v_sub(b.z, a.z);
    /* a x b computed as a x (b - a): accurate for short edges */
    ltc_vf cx = FMA(a.y, dz, ltc_v_neg(ltc_v_mul(a.z, dy)));
    ltc_vf cy = FMA(a.z, dx, ltc_v_neg(ltc_v_mul(a.x, dz)));
    ltc_vf cz = FMA(a.x, dy, ltc_v_neg(ltc_v_mul(a.y, dx)));
    ltc_vf d = DOT3(a.x, a.y, a.z, b.x, b.y, b.z);
    ltc_vf s2 = DOT3(cx, cy, cz, cx, cy, cz);
    ltc_vm nz = ltc_m_and(on, ltc_v_gt(s2, ltc_v_set1(1e-37f)));
    ltc_vm obtuse = ltc_v_lt(d, zero);
    /* l (n . z) = (theta / sin theta) c.z for unit a, b (|c| = sin theta) */
    ltc_vf f = theta_over_sin(ltc_v_sub(one, ltc_v_abs(d))), le;
    if (ltc_m_any(ltc_m_and(nz, obtuse))) { /* arcs longer than pi/2: pi/sin(theta) - P(1 + x) */
        ltc_vf s = ltc_v_sqrt(ltc_v_select(nz, s2, one));
        f = ltc_v_select(obtuse, ltc_v_sub(ltc_v_div(ltc_v_set1(3.14159265359f), s), f), f);
    }
    le = ltc_v_select(nz, ltc_v_mul(f, cz), zero);
    acc->e = ltc_v_add(acc->e, le);
    if (moments) {
        ltc_vf tx, ty, tz;
        if (horizon)
            acc->om = FMA(le, ltc_v_set1(0.5f), acc->om);
        else
            acc->om = ltc_v_add(acc->om, ltc_v_select(nz, ltc_v_atan2(cz, ltc_v_add(ltc_v_add(ltc_v_add(one, d), a.z), b.z)), zero));
        /* arcs up to pi/2: tan(l/2)(a + b) = |c| (a + b)/(1 + a.b); longer ones: (b - a) x n */
        ltc_vm shortarc = ltc_v_ge(d, zero);
        ltc_vf den = ltc_v_select(shortarc, ltc_v_add(one, d), s2);
        f = ltc_v_select(nz, ltc_v_div(cz, ltc_v_select(nz, den, one)), zero);
        tx = ltc_v_select(shortarc, ltc_v_add(a.x, b.x), FMA(dy, cz, ltc_v_neg(ltc_v_mul(dz, cy))));
        ty = ltc_v_select(shortarc, ltc_v_add(a.y, b.y), FMA(dz, cx, ltc_v_neg(ltc_v_mul(dx, cz))));
        tz = ltc_v_select(shortarc, ltc_v_add(a.z, b.z), FMA(dx, cy, ltc_v_neg(ltc_v_mul(dy, cx))));
        acc->mx = FMA(f, tx, acc->mx);
        acc->my = FMA(f, ty, acc->my);
        acc->mz = FMA(f, tz, acc->mz);
    }
}

/* The front of a lane group: q_k = M^-1 v_k normalised, `ok` cleared where a transformed vertex is degenerate,
 * up[k] = q_k.z >= 0. */
static inline void tri_front(const ltc_vf A[9], const ltc_vf v[9], ltc_vm *ok, lv3 q[3], ltc_vm up[3])
{
    const ltc_vf zero = ltc_v_zero();
    int k;
    LTC_UNROLL
    for (k = 0; k < 3; k++)
        q[k] = lv3_mat(A, v[3 * k], v[3 * k + 1], v[3 * k + 2]);
    lv3_unit3(q, ok);
    LTC_UNROLL
    for (k = 0; k < 3; k++)
        up[k] = ltc_v_ge(q[k].z, zero);
}

/* The lanes with work: inputs fine and some vertex above the lobe's horizon. */
static inline ltc_vm tri_active(ltc_vm ok, const ltc_vm up[3])
{
    return ltc_m_and(ok, ltc_m_or(up[0], ltc_m_or(up[1], up[2])));
}

/* E of a lane without work: the same bits as the full path gives it (amplitude * ltc_v_abs(+0), which is -0
 * with SSE max semantics, where the input is fine; +0 where not), and Phi = +0. */
static inline ltc_vf tri_idle_e(ltc_vf amp, ltc_vm ok)
{
    const ltc_vf zero = ltc_v_zero();
    return ltc_v_select(ok, ltc_v_mul(amp, ltc_v_abs(zero)), zero);
}

static inline void tri_back(const ltc_vf M[9], ltc_vf amp, const lv3 q[3], const ltc_vm up[3], ltc_vm ok,
                            int two_sided, int moments, ltc_vf *E, ltc_vf *px, ltc_vf *py, ltc_vf *pz);

/* One lane group: lobe (A = M^-1, M, amplitude), triangle v[9] = x0,y0,z0,x1,...; `ok` is the lanes whose
 * inputs are finite. Writes E and (moments) Phi. Plain `static inline` on purpose: forced into its eight
 * callers (tris_body / lobes_body x flags) it made the kernels 3x larger for a few per cent. */
static inline void tri_lanes(const ltc_vf A[9], const ltc_vf M[9], ltc_vf amp, const ltc_vf v[9], ltc_vm ok,
                             int two_sided, int moments, ltc_vf *E, ltc_vf *px, ltc_vf *py, ltc_vf *pz)
{
    const ltc_vf zero = ltc_v_zero();
    lv3 q[3];
    ltc_vm up[3];
    tri_front(A, v, &ok, q, up);
    if (!ltc_m_any(tri_active(ok, up))) { /* every lane below the horizon (half of an environment, typically) */
        *E = tri_idle_e(amp, ok);
        if (moments)
            *px = *py = *pz = zero;
        return;
    }
    tri_back(M, amp, q, up, ok, two_sided, moments, E, px, py, pz);
}

/* The rest of a lane group after tri_front: clipping, edges, E and Phi. */
static inline void tri_back(const ltc_vf M[9], ltc_vf amp, const lv3 q[3], const ltc_vm up[3], ltc_vm ok,
                            int two_sided, int moments, ltc_vf *E, ltc_vf *px, ltc_vf *py, ltc_vf *pz)
{
    const ltc_vf zero = ltc_v_zero();
    lv3 X[3], xout, xin;
    ltc_vm anyexit = ltc_v_lt(zero, zero);
    edge_acc acc;
    ltc_vf e, sgn;
    int k;
    crossings(q, X);
    acc.e = acc.om = acc.mx = acc.my = acc.mz = zero;
    xout = X[0];
    xin = X[0];
    LTC_UNROLL
    for (k = 0; k < 3; k++) {
        int k1 = (k + 1) % 3;
        ltc_vm ex = ltc_m_and(up[k], ltc_m_not(up[k1])), en = ltc_m_and(ltc_m_not(up[k]), up[k1]);
        lv3 a = lv3_sel(up[k], q[k], X[k]), b = lv3_sel(up[k1], q[k1], X[k]);
        edge(&acc, a, b, ltc_m_or(up[k], up[k1]), moments, 0);
        xout = lv3_sel(ex, X[k], xout);
        xin = lv3_sel(en, X[k], xin);
        anyexit = ltc_m_or(anyexit, ex);
    }
    edge(&acc, xout, xin, anyexit, moments, 1); /* the horizon arc */
    e = ltc_v_mul(acc.e, ltc_v_set1(INV_2PI));
    /* orientation: clockwise polygons have E < 0 */
    sgn = ltc_v_select(ltc_v_lt(e, zero), ltc_v_set1(-1.0f), ltc_v_set1(1.0f));
    if (!two_sided)
        ok = ltc_m_and(ok, ltc_v_ge(e, zero));
    *E = ltc_v_select(ok, ltc_v_mul(amp, ltc_v_abs(e)), zero);
    if (moments) {
        const ltc_vf third = ltc_v_set1(1.0f / 3.0f);
        ltc_vf mx = ltc_v_mul(ltc_v_mul(acc.mx, third), sgn);
        ltc_vf my = ltc_v_mul(ltc_v_mul(acc.my, third), sgn);
        ltc_vf mz = ltc_v_mul(ltc_v_mul(FMA(acc.om, ltc_v_set1(2.0f), acc.mz), third), sgn);
        lv3 w = lv3_mat(M, mx, my, mz), mtw;
        ltc_vf lm2 = DOT3(mx, my, mz, mx, my, mz), lw2 = DOT3(w.x, w.y, w.z, w.x, w.y, w.z);
        ltc_vm good = ltc_m_and(ok, ltc_m_and(ltc_v_gt(lm2, ltc_v_set1(1e-30f)), ltc_v_gt(lw2, ltc_v_set1(1e-30f))));
        ltc_vf inv_lw, inv_lw2, mf2, j2, ea, pmag, f;
        /* phi = amplitude |E| R normalize(M mu): R carries the resultant length |mu|/(pi |E|) of T0's
         * cosine-weighted directions through the Jacobian J of w0 -> M w0/|M w0| at mu/|mu| (see the header):
         * |E| R = |E| - (|E| - |mu|/pi) |J|_F^2 / 2, |J|_F^2 = (|M|_F^2 - |M^T W|^2/|W|^2) |mu|^2/|W|^2, W = M mu */
        lm2 = ltc_v_select(good, lm2, ltc_v_set1(1.0f));
        lw2 = ltc_v_select(good, lw2, ltc_v_set1(1.0f));
        inv_lw = ltc_v_div(ltc_v_set1(1.0f), ltc_v_sqrt(lw2));
        inv_lw2 = ltc_v_mul(inv_lw, inv_lw);
        mtw.x = FMA(M[0], w.x, FMA(M[3], w.y, ltc_v_mul(M[6], w.z)));
        mtw.y = FMA(M[1], w.x, FMA(M[4], w.y, ltc_v_mul(M[7], w.z)));
        mtw.z = FMA(M[2], w.x, FMA(M[5], w.y, ltc_v_mul(M[8], w.z)));
        mf2 = DOT3(M[0], M[1], M[2], M[0], M[1], M[2]);
        mf2 = ltc_v_add(mf2, DOT3(M[3], M[4], M[5], M[3], M[4], M[5]));
        mf2 = ltc_v_add(mf2, DOT3(M[6], M[7], M[8], M[6], M[7], M[8]));
        j2 = ltc_v_mul(ltc_v_sub(mf2, ltc_v_mul(DOT3(mtw.x, mtw.y, mtw.z, mtw.x, mtw.y, mtw.z), inv_lw2)),
                       ltc_v_mul(lm2, inv_lw2));
        ea = ltc_v_abs(e);
        pmag = ltc_v_sub(ea, ltc_v_mul(ltc_v_sub(ea, ltc_v_mul(ltc_v_sqrt(lm2), ltc_v_set1(INV_PI))),
                                       ltc_v_mul(j2, ltc_v_set1(0.5f))));
        pmag = ltc_v_clamp(pmag, zero, ea);
        f = ltc_v_mul(ltc_v_mul(amp, pmag), inv_lw);
        *px = ltc_v_select(good, ltc_v_mul(f, w.x), zero);
        *py = ltc_v_select(good, ltc_v_mul(f, w.y), zero);
        *pz = ltc_v_select(good, ltc_v_mul(f, w.z), zero);
    }
}

LTC_KERNEL_INLINE ltc_vm finite_mask(const ltc_vf *v, int n)
{
    const ltc_vf zero = ltc_v_zero();
    ltc_vm ok = ltc_v_eq(zero, zero);
    int k;
    LTC_UNROLL
    for (k = 0; k < n; k++)
        ok = ltc_m_and(ok, ltc_v_eq(ltc_v_sub(v[k], v[k]), zero));
    return ok;
}

#define FLAG_TWO_SIDED 1

/* the r <= LTC_VW results of lanes i .. i + r - 1: E to pe (when not NULL), Phi to px, py, pz (with moments) */
LTC_KERNEL_INLINE void store_lanes(ltc_vf E, ltc_vf X, ltc_vf Y, ltc_vf Z, int moments, size_t i, size_t r, float *pe,
                               float *px, float *py, float *pz)
{
    if (r == (size_t)LTC_VW) {
        if (pe)
            ltc_v_store_u(pe + i, E);
        if (moments) {
            ltc_v_store_u(px + i, X);
            ltc_v_store_u(py + i, Y);
            ltc_v_store_u(pz + i, Z);
        }
    } else { /* partial vectors: masked stores on AVX-512, a padded copy elsewhere (core/simd/simd.h) */
        if (pe)
            ltc_v_store_n(pe + i, E, r);
        if (moments) {
            ltc_v_store_n(px + i, X, r);
            ltc_v_store_n(py + i, Y, r);
            ltc_v_store_n(pz + i, Z, r);
        }
    }
}

/* Many triangles (SoA v[0..8][i]) against one lobe. pe may be NULL with moments (then only Phi). */
LTC_KERNEL_INLINE void tris_body(const float *minv, const float *m, float amplitude, int two_sided, int moments,
                             size_t n, const float *const *v, float *pe, float *px, float *py, float *pz)
{
    ltc_vf A[9], M[9], amp = ltc_v_set1(amplitude);
    size_t i = 0, k;
    LTC_UNROLL
    for (k = 0; k < 9; k++) {
        A[k] = ltc_v_set1(minv[k]);
        M[k] = ltc_v_set1(m[k]);
    }
    for (; i < n; i += LTC_VW) {
        ltc_vf vv[9], E, X = ltc_v_zero(), Y = X, Z = X;
        ltc_vm ok;
        size_t r = n - i < (size_t)LTC_VW ? n - i : (size_t)LTC_VW;
        if (r == (size_t)LTC_VW) {
            LTC_UNROLL
            for (k = 0; k < 9; k++)
                vv[k] = ltc_v_load_u(v[k] + i);
        } else { /* the tail goes through the same code, zero-padded (zero vertices: ok is cleared) */
            for (k = 0; k < 9; k++)
                vv[k] = ltc_v_load_n(v[k] + i, r);
        }
        ok = finite_mask(vv, 9);
        LTC_UNROLL
        for (k = 0; k < 9; k++) /* keep NaN/Inf lanes out of the arithmetic */
            vv[k] = ltc_v_select(ok, vv[k], ltc_v_zero());
        tri_lanes(A, M, amp, vv, ok, two_sided, moments, &E, &X, &Y, &Z);
        store_lanes(E, X, Y, Z, moments, i, r, pe, px, py, pz);
    }
}

#ifdef LTC_SIMD_HAS_COMPRESS
/* The same, with lane compaction (AVX-512): of a chunk of triangles, pass 1 transforms and normalises every
 * vertex and packs the q of the triangles with work (some vertex above the lobe's horizon) together; pass 2
 * runs tri_back on full groups of those only; pass 3 expands the results back into place, with the idle
 * lanes' bits (tri_idle_e, Phi = 0) in between. Lanes are independent and tri_back sees the same q, up and
 * ok (true) as in tris_body, so every result has the same bits; but where half of the triangles are below the
 * horizon, a group of 16 with a single triangle above no longer runs 16 lanes of clipping and edges. */
#define CHUNK 256 /* 14 KiB of staging on the stack; 512 measured no faster (within 1 %) */
static inline void tris_body_compact(const float *minv, const float *m, float amplitude, int two_sided,
                                     int moments, size_t n, const float *const *v, float *pe, float *px, float *py,
                                     float *pz)
{
    const ltc_vf zero = ltc_v_zero();
    ltc_vf A[9], M[9], amp = ltc_v_set1(amplitude);
    float sq[9][CHUNK + LTC_VW], so[4][CHUNK + LTC_VW]; /* staged q_k.x/y/z, staged E, Phi */
    ltc_vm act[CHUNK / LTC_VW], okm[CHUNK / LTC_VW];
    size_t c, k;
    for (k = 0; k < 9; k++) {
        A[k] = ltc_v_set1(minv[k]);
        M[k] = ltc_v_set1(m[k]);
    }
    for (c = 0; c < n; c += CHUNK) {
        size_t cn = n - c < (size_t)CHUNK ? n - c : (size_t)CHUNK, ns = 0, i, g, s;
        for (g = 0, i = 0; i < cn; i += LTC_VW, g++) { /* pass 1 */
            size_t r = cn - i < (size_t)LTC_VW ? cn - i : (size_t)LTC_VW;
            ltc_vf vv[9];
            lv3 q[3];
            ltc_vm ok, up[3], a;
            for (k = 0; k < 9; k++)
                vv[k] = r == (size_t)LTC_VW ? ltc_v_load_u(v[k] + c + i) : ltc_v_load_n(v[k] + c + i, r);
            ok = finite_mask(vv, 9);
            for (k = 0; k < 9; k++)
                vv[k] = ltc_v_select(ok, vv[k], zero);
            tri_front(A, vv, &ok, q, up);
            a = tri_active(ok, up);
            act[g] = a;
            okm[g] = ok;
            for (k = 0; k < 3; k++) { /* full stores: the staging rows have LTC_VW floats of slack */
                ltc_v_store_u(sq[3 * k] + ns, ltc_v_compress(a, q[k].x));
                ltc_v_store_u(sq[3 * k + 1] + ns, ltc_v_compress(a, q[k].y));
                ltc_v_store_u(sq[3 * k + 2] + ns, ltc_v_compress(a, q[k].z));
            }
            ns += ltc_m_count(a);
        }
        for (s = 0; s < ns; s += LTC_VW) { /* pass 2: the lanes with work, packed */
            size_t r = ns - s < (size_t)LTC_VW ? ns - s : (size_t)LTC_VW;
            ltc_vf E, X = zero, Y = zero, Z = zero;
            lv3 q[3];
            ltc_vm up[3];
            for (k = 0; k < 3; k++) {
                q[k].x = ltc_v_load_n(sq[3 * k] + s, r);
                q[k].y = ltc_v_load_n(sq[3 * k + 1] + s, r);
                q[k].z = ltc_v_load_n(sq[3 * k + 2] + s, r);
                up[k] = ltc_v_ge(q[k].z, zero);
            }
            tri_back(M, amp, q, up, ltc_m_first(r), two_sided, moments, &E, &X, &Y, &Z);
            ltc_v_store_u(so[0] + s, E);
            if (moments) {
                ltc_v_store_u(so[1] + s, X);
                ltc_v_store_u(so[2] + s, Y);
                ltc_v_store_u(so[3] + s, Z);
            }
        }
        for (g = 0, i = 0, s = 0; i < cn; i += LTC_VW, g++) { /* pass 3: back into place */
            size_t r = cn - i < (size_t)LTC_VW ? cn - i : (size_t)LTC_VW, na = ltc_m_count(act[g]);
            ltc_vf E = ltc_v_expand(act[g], ltc_v_load_n(so[0] + s, na), tri_idle_e(amp, okm[g]));
            ltc_vf X = zero, Y = zero, Z = zero;
            if (moments) {
                X = ltc_v_expand(act[g], ltc_v_load_n(so[1] + s, na), zero);
                Y = ltc_v_expand(act[g], ltc_v_load_n(so[2] + s, na), zero);
                Z = ltc_v_expand(act[g], ltc_v_load_n(so[3] + s, na), zero);
            }
            store_lanes(E, X, Y, Z, moments, c + i, r, pe, px, py, pz);
            s += na;
        }
    }
}
#undef CHUNK
#define TRIS_BODY tris_body_compact
#else
#define TRIS_BODY tris_body
#endif

void LTC_SIMD_FN(ltc__int_tris)(const float *minv, const float *m, float amplitude, int flags, size_t n,
                                const float *const *v, float *e, float *px, float *py, float *pz)
{
    int two = (flags & FLAG_TWO_SIDED) != 0;
    /* one copy of the loop per flag combination, the flags constants in each (tri_lanes branches on them) */
    if (!px) {
        if (two)
            TRIS_BODY(minv, m, amplitude, 1, 0, n, v, e, NULL, NULL, NULL);
        else
            TRIS_BODY(minv, m, amplitude, 0, 0, n, v, e, NULL, NULL, NULL);
    } else {
        if (two)
            TRIS_BODY(minv, m, amplitude, 1, 1, n, v, e, px, py, pz);
        else
            TRIS_BODY(minv, m, amplitude, 0, 1, n, v, e, px, py, pz);
    }
}

/* Many lobes (SoA minv[0..8][i], m[0..8][i], amp[i]) against one triangle v[9]. */
LTC_KERNEL_INLINE void lobes_body(const float *const *minv, const float *const *m, const float *amp, int two_sided,
                              int moments, size_t n, const float *v, float *pe, float *px, float *py, float *pz)
{
    ltc_vf V[9];
    size_t i = 0, k;
    ltc_vm vok;
    LTC_UNROLL
    for (k = 0; k < 9; k++)
        V[k] = ltc_v_set1(v[k]);
    vok = finite_mask(V, 9);
    LTC_UNROLL
    for (k = 0; k < 9; k++)
        V[k] = ltc_v_select(vok, V[k], ltc_v_zero());
    for (; i < n; i += LTC_VW) {
        ltc_vf A[10], M[9], E, X = ltc_v_zero(), Y = X, Z = X;
        ltc_vm ok;
        size_t r = n - i < (size_t)LTC_VW ? n - i : (size_t)LTC_VW;
        if (r == (size_t)LTC_VW) {
            LTC_UNROLL
            for (k = 0; k < 9; k++) {
                A[k] = ltc_v_load_u(minv[k] + i);
                M[k] = moments ? ltc_v_load_u(m[k] + i) : ltc_v_zero();
            }
            A[9] = ltc_v_load_u(amp + i);
        } else { /* the tail: lanes >= r get identity matrices and amplitude 0 */
            ltc_vm in = ltc_m_first(r);
            for (k = 0; k < 9; k++) {
                ltc_vf pad = ltc_v_set1(k % 4 == 0 ? 1.0f : 0.0f);
                A[k] = ltc_v_select(in, ltc_v_load_n(minv[k] + i, r), pad);
                M[k] = moments ? ltc_v_select(in, ltc_v_load_n(m[k] + i, r), pad) : pad;
            }
            A[9] = ltc_v_load_n(amp + i, r);
        }
        ok = ltc_m_and(vok, finite_mask(A, 10));
        if (moments)
            ok = ltc_m_and(ok, finite_mask(M, 9));
        LTC_UNROLL
        for (k = 0; k < 10; k++)
            A[k] = ltc_v_select(ok, A[k], ltc_v_zero());
        LTC_UNROLL
        for (k = 0; k < 9; k++)
            M[k] = ltc_v_select(ok, M[k], ltc_v_zero());
        tri_lanes(A, M, A[9], V, ok, two_sided, moments, &E, &X, &Y, &Z);
        store_lanes(E, X, Y, Z, moments, i, r, pe, px, py, pz);
    }
}

void LTC_SIMD_FN(ltc__int_lobes)(const float *const *minv, const float *const *m, const float *amp, int flags,
                                 size_t n, const float *v, float *e, float *px, float *py, float *pz)
{
    int two = (flags & FLAG_TWO_SIDED) != 0;
    if (!px) {
        if (two)
            lobes_body(minv, m, amp, 1, 0, n, v, e, NULL, NULL, NULL);
        else
            lobes_body(minv, m, amp, 0, 0, n, v, e, NULL, NULL, NULL);
    } else {
        if (two)
            lobes_body(minv, m, amp, 1, 1, n, v, e, px, py, pz);
        else
            lobes_body(minv, m, amp, 0, 1, n, v, e, px, py, pz);
    }
}
