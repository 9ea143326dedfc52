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
#include "ltcir/invert.h"

#define EXPOSURE_ALTERNATIONS 8u   /* light solves and scale updates per light step, at most */
#define EXPOSURE_TOLERANCE 1e-5    /* ... until no scale moves by more than this, relatively */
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
    off = ltc_arena_next(off, N * 3u * sizeof(float), 0);      /* the scales g was built with */
    off = ltc_arena_next(off, V * sizeof(uint32_t), 0);        /* a row's nonzero entries */
    return ltc_arena_next(off, V * sizeof(double), 0);         /* a row of one channel */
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

ltc_status ltc__invert_exposure_light_step(ltc_invert *inv, double *H, double *g, double *tmp, size_t R,
                                           const float *rows, const float *coef, const uint32_t *row_pt,
                                           ltc_error *err)
{
    const size_t V = inv->plan.light_vertices, N = inv->plan.view_count, B = inv->plan.background_count;
    const int wb = inv->cfg.white_balance != 0;
    double *b, *q, *arow;
    float *s0;
    uint32_t *nz, v, alt, any_fixed = 0;
    size_t i, r;
    ltc_status st;
    int c, k;
    st = ltc_arena_alloc_array(&inv->scratch, N * 3u * V, sizeof(double), 0, (void **)&b);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(&inv->scratch, N * 3u, sizeof(double), 0, (void **)&q);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(&inv->scratch, N * 3u, sizeof(float), 0, (void **)&s0);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(&inv->scratch, V, sizeof(uint32_t), 0, (void **)&nz);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(&inv->scratch, V, sizeof(double), 0, (void **)&arow);
    if (st != LTC_OK)
        return ltc_error_set(err, st, "invert: the exposures' scratch (internal sizing error)");
    memset(b, 0, N * 3u * V * sizeof(double));
    memset(q, 0, N * 3u * sizeof(double));
    memcpy(s0, inv->exposure_scale, N * 3u * sizeof(float));
    for (v = 0; v < N; v++)
        any_fixed |= !inv->exposure_solved[v];
    /* each view's share of the normal equations' right-hand side, on the raw values (the light step's rows and
     * weights: g = sum over views of scale x b) */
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
    for (alt = 0;; alt++) {
        double moved = 0.0;
        ltc__invert_light_solve(inv, H, g, tmp);
        if (alt == EXPOSURE_ALTERNATIONS)
            break;
        /* each unknown view's scale for this light: the least-squares s of sum w (a.x - s y)^2 */
        for (v = 0; v < N; v++) {
            double num[3] = {0.0, 0.0, 0.0};
            if (!inv->exposure_solved[v])
                continue;
            for (c = 0; c < 3; c++) {
                const double *bv = b + ((size_t)v * 3u + (size_t)c) * V;
                for (i = 0; i < V; i++)
                    num[c] += (double)inv->light->radiance[3u * i + (size_t)c] * bv[i];
            }
            for (c = 0; c < 3; c++) {
                double nn = wb ? num[c] : num[0] + num[1] + num[2];
                double dd = wb ? q[3u * v + (uint32_t)c] : q[3u * v] + q[3u * v + 1u] + q[3u * v + 2u];
                float sn;
                if (!(dd > 0.0) || !(nn > 0.0))
                    continue;
                sn = ltc__invert_clampf((float)(nn / dd), EXPOSURE_SCALE_MIN, EXPOSURE_SCALE_MAX);
                inv->exposure_scale[3u * v + (uint32_t)c] = sn;
            }
        }
        /* every view solved: their scales' geometric mean is 1 (the light takes the rest) */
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
        /* the right-hand side for the new scales */
        for (v = 0; v < N; v++)
            for (c = 0; c < 3; c++) {
                const float sn = inv->exposure_scale[3u * v + (uint32_t)c];
                const double ds = (double)sn - (double)s0[3u * v + (uint32_t)c];
                const double *bv = b + ((size_t)v * 3u + (size_t)c) * V;
                double rel = fabs((double)sn - (double)s0[3u * v + (uint32_t)c]) / (double)sn;
                if (ds == 0.0)
                    continue;
                for (i = 0; i < V; i++)
                    g[(size_t)c * V + i] += ds * bv[i];
                if (rel > moved)
                    moved = rel;
                s0[3u * v + (uint32_t)c] = sn;
            }
        if (moved <= EXPOSURE_TOLERANCE) {
            ltc__invert_light_solve(inv, H, g, tmp);
            break;
        }
    }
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
