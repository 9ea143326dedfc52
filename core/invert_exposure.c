/* core/invert_exposure.c -- the views' exposures. A photograph is its view's exposure times the radiance; the
 * data term holds every photograph divided by its exposure (1 for HDR views, the given relative exposure -- EXIF's
 * -- over the views' geometric mean, or an unknown of the light step), and the loss weights of those values.
 * With unknowns the light step alternates: the light's non-negative solve for the current scales, then each
 * unknown view's scale in closed form for that light (the model is linear in both), on the step's own normal
 * equations. */
#include <math.h>
#include <string.h>

#include "internal.h"
#include "invert_internal.h"
#include "ltcir/brdf.h"
#include "ltcir/invert.h"

#define EXPOSURE_SCALE_MIN 1e-4f   /* a scale's range (1 / exposure, relative) */
#define EXPOSURE_SCALE_MAX 1e4f

void ltc__invert_exposure_view(ltc_invert *inv, uint32_t v, const ltc_invert_view_data *view)
{
    int c;
    for (c = 0; c < 3; c++) /* the given exposure for now; ltc__invert_exposure_normalise makes it a scale */
        inv->exposure_scale[3u * v + (uint32_t)c] = view->exposure > 0.0f ? view->exposure : 0.0f;
    inv->exposure_solved[v] = (uint8_t)ltc__invert_exposure_unknown(&inv->cfg, view);
}

void ltc__invert_exposure_normalise(ltc_invert *inv)
{
    const uint32_t n = inv->plan.view_count;
    double lsum = 0.0, G;
    uint32_t v, given = 0;
    int c;
    for (v = 0; v < n; v++)
        if (inv->exposure_scale[3u * v] > 0.0f) {
            lsum += log((double)inv->exposure_scale[3u * v]);
            given++;
        }
    G = given ? exp(lsum / (double)given) : 1.0;
    for (v = 0; v < n; v++) {
        float e = inv->exposure_scale[3u * v], s = e > 0.0f ? (float)(G / (double)e) : 1.0f;
        for (c = 0; c < 3; c++)
            inv->exposure_scale[3u * v + (uint32_t)c] = s;
    }
}

void ltc__invert_loss_weights(ltc_invert *inv)
{
    const size_t P = inv->plan.point_count, B = inv->plan.background_count;
    const ltc_invert_config *cfg = &inv->cfg;
    double sum_obj = 0.0, sum_bg = 0.0;
    size_t i;
    int k;
    for (i = 0; i < P; i++)
        for (k = 0; k < 3; k++)
            sum_obj += inv->target[k][i] > 0.0f ? (double)inv->target[k][i] : 0.0;
    for (i = 0; i < B; i++)
        for (k = 0; k < 3; k++)
            sum_bg += inv->bg_target[3u * i + (size_t)k] > 0.0f ? (double)inv->bg_target[3u * i + (size_t)k] : 0.0;
    inv->eps = (double)cfg->loss_epsilon * (sum_obj / (3.0 * (double)P));
    if (!(inv->eps > 0.0))
        inv->eps = (double)cfg->loss_epsilon;
    inv->bg_scale = B ? sum_bg / (3.0 * (double)B) : sum_obj / (3.0 * (double)P);
    if (!(inv->bg_scale > 0.0))
        inv->bg_scale = 1.0;
    for (i = 0; i < P; i++) {
        double m = 0.0;
        for (k = 0; k < 3; k++)
            m += inv->target[k][i] > 0.0f ? (double)inv->target[k][i] : 0.0;
        m = m / 3.0 + inv->eps;
        inv->weight[i] = (float)(1.0 / (m * m));
    }
    for (i = 0; i < B; i++) {
        double m = 0.0, e = (double)cfg->loss_epsilon * inv->bg_scale;
        for (k = 0; k < 3; k++)
            m += inv->bg_target[3u * i + (size_t)k] > 0.0f ? (double)inv->bg_target[3u * i + (size_t)k] : 0.0;
        m = m / 3.0 + e;
        inv->bg_loss_weight[i] = (float)(1.0 / (m * m));
    }
}

/* The targets from the photographs' values and the scales. With unknowns from the raw copies, every time; without,
 * in place, once (at init: a view of scale 1 is not touched, so the HDR path's targets are the photographs'). */
void ltc__invert_exposure_apply(ltc_invert *inv)
{
    const uint32_t n = inv->plan.view_count;
    const int raw = inv->raw_target[0] != NULL;
    uint32_t v;
    size_t i;
    int c;
    for (v = 0; v < n; v++) {
        const float *s = inv->exposure_scale + 3u * v;
        if (!raw && s[0] == 1.0f && s[1] == 1.0f && s[2] == 1.0f)
            continue;
        for (i = inv->view_first_point[v]; i < inv->view_first_point[v + 1u]; i++)
            for (c = 0; c < 3; c++)
                inv->target[c][i] = (raw ? inv->raw_target[c][i] : inv->target[c][i]) * s[c];
        for (i = inv->view_first_bg[v]; i < inv->view_first_bg[v + 1u]; i++)
            for (c = 0; c < 3; c++) {
                float *t = inv->bg_target + 3u * i + (size_t)c;
                *t = (raw ? inv->bg_raw[3u * i + (size_t)c] : *t) * s[c];
            }
    }
    ltc__invert_loss_weights(inv);
}

size_t ltc__invert_exposure_work_bytes(const ltc_invert_plan *plan)
{
    size_t V = plan->light_vertices, N = plan->view_count, off = 0;
    off = ltc_arena_next(off, N * 3u * V * sizeof(double), 0); /* b: each view's right-hand sides, raw values */
    off = ltc_arena_next(off, N * 3u * sizeof(double), 0);     /* q: each view's weighted squares of raw values */
    off = ltc_arena_next(off, N * 3u * sizeof(double), 0);     /* the columns' scales, then the scales' numerators */
    off = ltc_arena_next(off, N * 3u * sizeof(double), 0);     /* the columns' products with the light */
    off = ltc_arena_next(off, N * 3u * sizeof(uint32_t), 0);   /* the columns' views and channels */
    off = ltc_arena_next(off, 3u * V * sizeof(double), 0);     /* the columns' squares per coordinate */
    return ltc_arena_next(off, V * sizeof(uint32_t), 0);       /* a row's nonzero entries */
}

/* the geometric mean of the solved views' scales of channel c (every channel's, c < 0), or 0 without one */
static double solved_geomean(const ltc_invert *inv, int c)
{
    double l = 0.0;
    uint32_t v, n = 0;
    int k;
    for (v = 0; v < inv->plan.view_count; v++)
        if (inv->exposure_solved[v])
            for (k = c < 0 ? 0 : c; k <= (c < 0 ? 2 : c); k++) {
                l += log((double)inv->exposure_scale[3u * v + (uint32_t)k]);
                n++;
            }
    return n ? exp(l / (double)n) : 0.0;
}

/* every unknown view's least-squares scale num / den (per channel with white balance; of the channels' sums
 * without), within its range; with every view solved, their geometric mean 1 (the light takes the rest) */
static void set_scales(ltc_invert *inv, const double *num, const double *den, int wb, uint32_t any_fixed)
{
    const uint32_t N = inv->plan.view_count;
    uint32_t v;
    int c;
    for (v = 0; v < N; v++) {
        if (!inv->exposure_solved[v])
            continue;
        for (c = 0; c < 3; c++) {
            const double *nv = num + 3u * v, *dv = den + 3u * v;
            double nn = wb ? nv[c] : nv[0] + nv[1] + nv[2], dd = wb ? dv[c] : dv[0] + dv[1] + dv[2];
            if (dd > 0.0 && nn > 0.0)
                inv->exposure_scale[3u * v + (uint32_t)c] =
                    ltc__invert_clampf((float)(nn / dd), EXPOSURE_SCALE_MIN, EXPOSURE_SCALE_MAX);
        }
    }
    if (!any_fixed)
        for (c = 0; c < 3; c++) {
            double m = solved_geomean(inv, wb ? c : -1);
            if (m > 0.0)
                for (v = 0; v < N; v++)
                    if (inv->exposure_solved[v])
                        inv->exposure_scale[3u * v + (uint32_t)c] =
                            (float)((double)inv->exposure_scale[3u * v + (uint32_t)c] / m);
            if (!wb)
                break;
        }
    if (!wb)
        for (v = 0; v < N; v++)
            inv->exposure_scale[3u * v + 1u] = inv->exposure_scale[3u * v + 2u] = inv->exposure_scale[3u * v];
}

ltc_status ltc__invert_exposure_light_step(ltc_invert *inv, double *H, double *g, double *tmp, size_t R,
                                           const float *rows, const float *coef, const uint32_t *row_pt,
                                           ltc_error *err)
{
    const size_t V = inv->plan.light_vertices, N = inv->plan.view_count, B = inv->plan.background_count;
    const int wb = inv->cfg.white_balance != 0;
    double *b, *q, *num, *z, *usq, best = -1.0;
    uint32_t *nz, *col, v, anchor = UINT32_MAX, any_fixed = 0, K = 0, sweep;
    float *rad = inv->light->radiance;
    size_t i, j, r;
    ltc_status st;
    int c, k;
    (void)tmp;
    st = ltc_arena_alloc_array(&inv->scratch, N * 3u * V, sizeof(double), 0, (void **)&b);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(&inv->scratch, N * 3u, sizeof(double), 0, (void **)&q);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(&inv->scratch, N * 3u, sizeof(double), 0, (void **)&num);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(&inv->scratch, N * 3u, sizeof(double), 0, (void **)&z);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(&inv->scratch, N * 3u, sizeof(uint32_t), 0, (void **)&col);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(&inv->scratch, 3u * V, sizeof(double), 0, (void **)&usq);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(&inv->scratch, V, sizeof(uint32_t), 0, (void **)&nz);
    if (st != LTC_OK)
        return ltc_error_set(err, st, "invert: the exposures' scratch (internal sizing error)");
    memset(b, 0, N * 3u * V * sizeof(double));
    memset(q, 0, N * 3u * sizeof(double));
    /* each view's share of the normal equations' right-hand side and of the targets' squares, on the raw values
     * (the light step's rows and weights: g = sum over views of scale x b) */
    for (r = 0; r < R; r++) {
        const float *rd = rows + 2u * V * r, *rs = rd + V, *cf = coef + 7u * r;
        const uint32_t p = row_pt[r];
        const double w = (double)cf[0] / (double)R;
        size_t nnz = 0;
        v = inv->point_view[p];
        for (i = 0; i < V; i++)
            if (rd[i] != 0.0f || rs[i] != 0.0f)
                nz[nnz++] = (uint32_t)i;
        for (c = 0; c < 3; c++) {
            const double y = (double)inv->raw_target[c][p];
            double *bv = b + ((size_t)v * 3u + (size_t)c) * V;
            for (i = 0; i < nnz; i++)
                bv[nz[i]] += w * ((double)cf[1 + c] * (double)rd[nz[i]] + (double)cf[4 + c] * (double)rs[nz[i]]) * y;
            q[3u * v + (uint32_t)c] += w * y * y;
        }
    }
    for (v = 0; v < N; v++)
        for (r = inv->view_first_bg[v]; r < inv->view_first_bg[v + 1u]; r++) {
            const double ww = (double)inv->cfg.background_weight * (double)inv->bg_loss_weight[r] / (double)B;
            for (c = 0; c < 3; c++) {
                const double y = (double)inv->bg_raw[3u * r + (size_t)c];
                double *bv = b + ((size_t)v * 3u + (size_t)c) * V;
                for (k = 0; k < 3; k++)
                    bv[inv->bg_vertex[3u * r + (size_t)k]] += ww * (double)inv->bg_weight[3u * r + (size_t)k] * y;
                q[3u * v + (uint32_t)c] += ww * y * y;
            }
        }
    /* Variable projection: for a light x every unknown scale has its closed form s = x.b / q, and what remains of
     * the objective is x^T (H - sum u u^T) x - 2 x.g0, u = b / sqrt(q) of each unknown view (one column a view
     * over the three channels, or one a channel with white balance), g0 = g without the unknown views' share.
     * Without a view of given exposure one unknown one keeps its scale (the anchor: the one with the most data),
     * the rest follow it, then all are scaled to a geometric mean of 1 with the light. */
    for (v = 0; v < N; v++) {
        double d = q[3u * v] + q[3u * v + 1u] + q[3u * v + 2u];
        any_fixed |= !inv->exposure_solved[v];
        if (inv->exposure_solved[v] && d > best)
            best = d, anchor = v;
    }
    if (any_fixed)
        anchor = UINT32_MAX;
    for (v = 0; v < N; v++) {
        if (!inv->exposure_solved[v] || v == anchor)
            continue;
        for (c = 0; c < 3; c++) { /* g0 */
            const double s = (double)inv->exposure_scale[3u * v + (uint32_t)c], *bv = b + ((size_t)v * 3u + (size_t)c) * V;
            for (i = 0; i < V; i++)
                g[(size_t)c * V + i] -= s * bv[i];
        }
        for (c = 0; c < (wb ? 3 : 1); c++) { /* the columns: u = b scaled by 1 / sqrt(q) of the channel or of all */
            double qq = wb ? q[3u * v + (uint32_t)c] : q[3u * v] + q[3u * v + 1u] + q[3u * v + 2u];
            if (!(qq > 0.0))
                continue;
            col[K] = 3u * v + (uint32_t)c;
            z[K] = 1.0 / sqrt(qq); /* the column's scale for now */
            K++;
        }
    }
    /* the columns' squares per coordinate and, per column, u.x */
    memset(usq, 0, 3u * V * sizeof(double));
    for (k = 0; k < (int)K; k++) {
        const uint32_t vv = col[k] / 3u, cc = col[k] % 3u;
        const double sc = z[k];
        for (c = wb ? (int)cc : 0; c < (wb ? (int)cc + 1 : 3); c++) {
            const double *bv = b + ((size_t)vv * 3u + (size_t)c) * V;
            for (i = 0; i < V; i++)
                usq[(size_t)c * V + i] += sc * sc * bv[i] * bv[i];
        }
    }
    for (k = 0; k < (int)K; k++) { /* z_k = u_k . x; the scale moves into num */
        const uint32_t vv = col[k] / 3u, cc = col[k] % 3u;
        double d = 0.0;
        for (c = wb ? (int)cc : 0; c < (wb ? (int)cc + 1 : 3); c++) {
            const double *bv = b + ((size_t)vv * 3u + (size_t)c) * V;
            for (i = 0; i < V; i++)
                d += bv[i] * (double)rad[3u * i + (size_t)c];
        }
        num[k] = z[k];
        z[k] = num[k] * d;
    }
    /* projected coordinate descent on the reduced objective, from the current light: G = H x - g0 kept per
     * channel, the columns' part computed where it is needed */
    for (c = 0; c < 3; c++) {
        const double *Hc = H + (size_t)c * V * V, *gc = g + (size_t)c * V;
        double *G = tmp + (size_t)c * V;
        for (i = 0; i < V; i++) {
            double s = -gc[i];
            for (j = 0; j < V; j++)
                s += Hc[i * V + j] * (double)rad[3u * j + (size_t)c];
            G[i] = s;
        }
    }
    for (sweep = 0; sweep < LIGHT_SWEEPS; sweep++) {
        double moved = 0.0, xmax = 0.0;
        for (c = 0; c < 3; c++) {
            const double *Hc = H + (size_t)c * V * V;
            double *G = tmp + (size_t)c * V;
            for (i = 0; i < V; i++) {
                double hii = Hc[i * V + i] - usq[(size_t)c * V + i], x = (double)rad[3u * i + (size_t)c], gr = G[i], xn, dx;
                for (k = 0; k < (int)K; k++) {
                    const uint32_t vv = col[k] / 3u, cc = col[k] % 3u;
                    if (!wb || (int)cc == c)
                        gr -= num[k] * b[((size_t)vv * 3u + (size_t)c) * V + i] * z[k];
                }
                if (!(hii > 0.0))
                    continue;
                xn = x - gr / hii;
                if (xn < 0.0)
                    xn = 0.0;
                dx = (double)(float)xn - x;
                if (dx == 0.0)
                    continue;
                rad[3u * i + (size_t)c] = (float)xn;
                for (j = 0; j < V; j++)
                    G[j] += dx * Hc[i * V + j];
                for (k = 0; k < (int)K; k++) {
                    const uint32_t vv = col[k] / 3u, cc = col[k] % 3u;
                    if (!wb || (int)cc == c)
                        z[k] += dx * num[k] * b[((size_t)vv * 3u + (size_t)c) * V + i];
                }
                if (fabs(dx) > moved)
                    moved = fabs(dx);
                if (xn > xmax)
                    xmax = xn;
            }
        }
        if (moved <= 1e-6 * xmax)
            break;
    }
    /* the unknown scales for that light; the anchor keeps its own */
    for (v = 0; v < N; v++)
        for (c = 0; c < 3; c++) {
            const double *bv = b + ((size_t)v * 3u + (size_t)c) * V;
            double nn = 0.0;
            for (i = 0; i < V; i++)
                nn += (double)rad[3u * i + (size_t)c] * bv[i];
            num[3u * v + (uint32_t)c] = nn;
        }
    if (anchor != UINT32_MAX) { /* the anchor as it was: its numerator is its scale times its squares */
        for (c = 0; c < 3; c++)
            num[3u * anchor + (uint32_t)c] = (double)inv->exposure_scale[3u * anchor + (uint32_t)c] * q[3u * anchor + (uint32_t)c];
    }
    set_scales(inv, num, q, wb, 1u);
    if (!any_fixed) /* every view solved: their geometric mean 1, the light scaled with them */
        for (c = 0; c < 3; c++) {
            double m = solved_geomean(inv, wb ? c : -1);
            if (!(m > 0.0))
                continue;
            for (v = 0; v < N; v++) /* one gain (no white balance): all three channels' */
                if (inv->exposure_solved[v])
                    for (k = wb ? c : 0; k < (wb ? c + 1 : 3); k++)
                        inv->exposure_scale[3u * v + (uint32_t)k] =
                            (float)((double)inv->exposure_scale[3u * v + (uint32_t)k] / m);
            for (i = 0; i < V; i++)
                for (k = wb ? c : 0; k < (wb ? c + 1 : 3); k++)
                    rad[3u * i + (size_t)k] = (float)((double)rad[3u * i + (size_t)k] / m);
            if (!wb)
                break;
        }
    ltc__invert_exposure_apply(inv);
    return LTC_OK;
}

/* ---- a first estimate of the unknown exposures: the photographs' consistency ---------------------------------
 *
 * A surface point's radiance is much the same from every view that sees it (exactly for a diffuse surface), so the
 * log of a coverage-1 point's value is about its view's log gain plus its texel's log radiance. The least squares of
 * that two-way layout, by alternating means (the texels' for the gains, the gains' for the texels), gives every
 * unknown view's gain up to the one scale the given views (or, without any, the gains' geometric mean of 1) fix. A
 * start for the light step, which then solves them with the light. */
#define EXPOSURE_INIT_SWEEPS 100u
#define EXPOSURE_INIT_TOLERANCE 1e-6
#define EXPOSURE_INIT_BINS 2048u      /* a view's residuals' histogram: log gain offsets in [-4, 4) */
#define EXPOSURE_INIT_RANGE 4.0

size_t ltc__invert_exposure_initial_bytes(const ltc_invert_plan *plan)
{
    size_t off = ltc_arena_next(0, (size_t)plan->texel_count * 6u * sizeof(double), 0); /* per texel: sums, counts */
    off = ltc_arena_next(off, (size_t)plan->view_count * 9u * sizeof(double), 0);       /* per view: log gains */
    return ltc_arena_next(off, (size_t)plan->view_count * EXPOSURE_INIT_BINS * sizeof(uint32_t), 0); /* histograms */
}

/* the point's dominant texel (largest footprint weight) */
static uint32_t point_texel(const ltc_invert *inv, size_t p)
{
    const float *w = inv->texel_weight + 4u * p;
    int k, best = 0;
    for (k = 1; k < 4; k++)
        if (w[k] > w[best])
            best = k;
    return inv->texel[4u * p + (size_t)best];
}

/* the log value of point p in channel group c (the channels' mean without white balance), 0 when it has none */
static int point_log(const ltc_invert *inv, size_t p, int c, int wb, double *l)
{
    double y = wb ? (double)inv->raw_target[c][p]
                  : ((double)inv->raw_target[0][p] + (double)inv->raw_target[1][p] + (double)inv->raw_target[2][p]) / 3.0;
    if (!(inv->coverage[p] >= 1.0f) || !(y > 1e-6 * (double)inv->plan.median))
        return 0;
    *l = log(y);
    return 1;
}

void ltc__invert_exposure_initial(ltc_invert *inv)
{
    const size_t N = inv->plan.view_count, X = inv->plan.texel_count;
    const int wb = inv->cfg.white_balance != 0, groups = wb ? 3 : 1;
    double *ts, *tn, *vs, *vn, *gam;
    uint32_t *hist, v, sweep, any_fixed = 0;
    size_t i;
    int c;
    ltc_arena_reset(&inv->scratch);
    if (ltc_arena_alloc_array(&inv->scratch, X * 6u, sizeof(double), 0, (void **)&ts) != LTC_OK ||
        ltc_arena_alloc_array(&inv->scratch, N * 9u, sizeof(double), 0, (void **)&vs) != LTC_OK ||
        ltc_arena_alloc_array(&inv->scratch, N * EXPOSURE_INIT_BINS, sizeof(uint32_t), 0, (void **)&hist) != LTC_OK)
        return; /* sized by ltc__invert_exposure_initial_bytes */
    tn = ts + X * 3u;
    vn = vs + N * 3u;
    gam = vn + N * 3u;
    for (v = 0; v < N; v++) {
        any_fixed |= !inv->exposure_solved[v];
        for (c = 0; c < 3; c++)
            gam[3u * v + (uint32_t)c] = -log((double)inv->exposure_scale[3u * v + (uint32_t)c]);
    }
    for (c = 0; c < groups; c++)
        for (sweep = 0; sweep < EXPOSURE_INIT_SWEEPS; sweep++) {
            double moved = 0.0, mean = 0.0;
            uint32_t solved = 0;
            memset(ts, 0, X * 6u * sizeof(double));
            for (v = 0; v < N; v++) /* the texels' log radiance for these gains */
                for (i = inv->view_first_point[v]; i < inv->view_first_point[v + 1u]; i++) {
                    double l;
                    uint32_t t;
                    if (!point_log(inv, i, c, wb, &l))
                        continue;
                    t = point_texel(inv, i);
                    ts[t] += l - gam[3u * v + (uint32_t)c];
                    tn[t] += 1.0;
                }
            memset(vn, 0, N * 3u * sizeof(double));
            memset(hist, 0, N * EXPOSURE_INIT_BINS * sizeof(uint32_t));
            /* the unknown views' log gains for those texels: the median of their points' residuals (a highlight, which
             * one view sees and its neighbours do not, moves a mean, not the median) */
            for (v = 0; v < N; v++)
                if (inv->exposure_solved[v])
                    for (i = inv->view_first_point[v]; i < inv->view_first_point[v + 1u]; i++) {
                        double l, d;
                        uint32_t t;
                        long bin;
                        if (!point_log(inv, i, c, wb, &l))
                            continue;
                        t = point_texel(inv, i);
                        if (tn[t] < 2.0)
                            continue; /* a texel one point sees says nothing of its view's gain */
                        d = l - ts[t] / tn[t] - gam[3u * v + (uint32_t)c];
                        bin = (long)floor((d + EXPOSURE_INIT_RANGE) / (2.0 * EXPOSURE_INIT_RANGE) * EXPOSURE_INIT_BINS);
                        hist[v * EXPOSURE_INIT_BINS + (uint32_t)(bin < 0 ? 0 : bin >= (long)EXPOSURE_INIT_BINS
                                                                               ? (long)EXPOSURE_INIT_BINS - 1
                                                                               : bin)]++;
                        vn[v] += 1.0;
                    }
            for (v = 0; v < N; v++)
                if (inv->exposure_solved[v] && vn[v] > 0.0) {
                    double acc = 0.0, g;
                    uint32_t bin = 0;
                    for (; bin < EXPOSURE_INIT_BINS; bin++)
                        if ((acc += (double)hist[v * EXPOSURE_INIT_BINS + bin]) >= 0.5 * vn[v])
                            break;
                    g = gam[3u * v + (uint32_t)c] +
                        ((double)bin + 0.5) / EXPOSURE_INIT_BINS * 2.0 * EXPOSURE_INIT_RANGE - EXPOSURE_INIT_RANGE;
                    if (fabs(g - gam[3u * v + (uint32_t)c]) > moved)
                        moved = fabs(g - gam[3u * v + (uint32_t)c]);
                    gam[3u * v + (uint32_t)c] = g;
                    mean += g;
                    solved++;
                }
            if (!any_fixed && solved) /* the gains' geometric mean 1 */
                for (v = 0; v < N; v++)
                    if (inv->exposure_solved[v])
                        gam[3u * v + (uint32_t)c] -= mean / (double)solved;
            if (moved <= EXPOSURE_INIT_TOLERANCE)
                break;
        }
    for (v = 0; v < N; v++)
        if (inv->exposure_solved[v])
            for (c = 0; c < 3; c++)
                inv->exposure_scale[3u * v + (uint32_t)c] =
                    ltc__invert_clampf((float)exp(-gam[3u * v + (uint32_t)(wb ? c : 0)]), EXPOSURE_SCALE_MIN, EXPOSURE_SCALE_MAX);
    ltc_arena_reset(&inv->scratch);
}

/* ---- after a material step: the scales for the model's prediction ----------------------------------------
 *
 * For the light held and the material just stepped, each unknown view's scale is the least squares of the data
 * term over its object points: s = sum w pred y / sum w y^2 (raw values y). */

/* the knots' quadratic at t (the material steps' model, invert_material.c) */
static float knot_value(float fm, float f0, float fp, float t)
{
    return f0 + (0.5f * (fp - fm) + 0.5f * (fp - 2.0f * f0 + fm) * t) * t;
}

/* point p's prediction, coverage and background composited, into g[0..2]; w y_c pred_c into g[0..2] */
static void exposure_task(void *arg, size_t task, unsigned worker)
{
    ltc__invert_pass_job *j = (ltc__invert_pass_job *)arg;
    ltc_invert *inv = j->inv;
    size_t b, e, p;
    (void)worker;
    ltc_partition_range(j->count, POINT_GRAIN, task, &b, &e);
    for (p = b; p < e; p++) {
        const float *ks = inv->knot_spec + 9u * p, *kf = inv->knot_fresnel + 6u * p, cov = inv->coverage[p];
        float base[3], r, m, t, rgb[3], *out = inv->point_grad + LTC_INVERT_CHANNELS * p;
        ltc_brdf_terms tm;
        ltc_surface mat;
        int c;
        ltc__invert_point_material(inv, p, base, &r, &m);
        t = (r - inv->knot_r[p]) / inv->knot_delta[p];
        tm.fresnel_a = knot_value(kf[0], kf[2], kf[4], t);
        tm.fresnel_b = knot_value(kf[1], kf[3], kf[5], t);
        for (c = 0; c < 3; c++) {
            tm.specular[c] = knot_value(ks[c], ks[3 + c], ks[6 + c], t);
            tm.diffuse[c] = inv->diffuse[3u * p + (size_t)c];
            mat.base_color[c] = base[c];
        }
        mat.roughness = r;
        mat.metallic = m;
        ltc_brdf_rgb(&tm, &mat, rgb);
        for (c = 0; c < 3; c++)
            out[c] = inv->weight[p] * inv->raw_target[c][p] * (cov * rgb[c] + (1.0f - cov) * inv->background[c][p]);
    }
    j->status[task] = LTC_OK;
}

ltc_status ltc__invert_exposure_points(ltc_invert *inv, ltc_error *err)
{
    const size_t N = inv->plan.view_count, P = inv->plan.point_count;
    const int wb = inv->cfg.white_balance != 0;
    const double wp = 1.0 / (double)P;
    ltc__invert_pass_job job;
    double *num, *den;
    uint32_t v, any_fixed = 0;
    size_t i;
    ltc_status st;
    int c;
    if (!inv->tables_valid)
        return LTC_OK; /* after a light step, before its tables: the next step's */
    ltc_arena_reset(&inv->scratch);
    if ((st = ltc__invert_pass_setup(inv, &job, err)) == LTC_OK)
        st = ltc__invert_pass_run(inv, &job, P, exposure_task, err);
    if (st == LTC_OK && (st = ltc_arena_alloc_array(&inv->scratch, 6u * N, sizeof(double), 0, (void **)&num)) != LTC_OK)
        st = ltc_error_set(err, st, "invert: the exposures' scratch (internal sizing error)");
    if (st != LTC_OK) {
        ltc_arena_reset(&inv->scratch);
        return st;
    }
    den = num + 3u * N;
    memset(num, 0, 6u * N * sizeof(double));
    /* sum w (prediction) y and sum w y^2 per view and channel, in point order. The object points alone: the
     * background term ties a view's scale to the light its background shows, and with the light held during the
     * material steps it would hold the scale there too; the next light step solves scales and light together
     * (measured on the tests' fixture: within 1 % after 4 x 100 steps, against 4.5 % with the background term) */
    for (v = 0; v < N; v++) {
        any_fixed |= !inv->exposure_solved[v];
        for (i = inv->view_first_point[v]; i < inv->view_first_point[v + 1u]; i++)
            for (c = 0; c < 3; c++) {
                double y = (double)inv->raw_target[c][i];
                num[3u * v + (uint32_t)c] += wp * (double)inv->point_grad[LTC_INVERT_CHANNELS * i + (size_t)c];
                den[3u * v + (uint32_t)c] += wp * (double)inv->weight[i] * y * y;
            }
    }
    ltc_arena_reset(&inv->scratch);
    set_scales(inv, num, den, wb, any_fixed);
    ltc__invert_exposure_apply(inv);
    return LTC_OK;
}

ltc_status ltc_invert_get_exposure(const ltc_invert *inv, uint32_t view, float gain[3], ltc_error *err)
{
    int c;
    if (!inv || !gain)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert exposure: NULL");
    if (view >= inv->plan.view_count)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert exposure: view %u of %u", (unsigned)view,
                             (unsigned)inv->plan.view_count);
    for (c = 0; c < 3; c++)
        gain[c] = 1.0f / inv->exposure_scale[3u * view + (uint32_t)c];
    return LTC_OK;
}
