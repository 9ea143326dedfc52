/* core/invert_light.c -- the light step: non-negative least squares on the vertex radiances (the normal
 * equations of the object rows, the background pixels and the smoothness term, projected coordinate descent). */
#include <math.h>
#include <string.h>

#include "internal.h"
#include "invert_internal.h"
#include "ltcir/invert.h"

/* ---- light step --------------------------------------------------------------------------------------- */

/* add w a a^T to the upper triangle of H (V x V, row-major) and w a y to g, for the nonzero entries of a */
static void rank_update(double *H, double *g, size_t V, const double *a, const uint32_t *nz, size_t nnz, double w,
                        double y)
{
    size_t i, j;
    for (i = 0; i < nnz; i++) {
        size_t r = nz[i];
        double wa = w * a[r];
        double *row = H + r * V;
        g[r] += wa * y;
        for (j = i; j < nnz; j++)
            row[nz[j]] += wa * a[nz[j]];
    }
}

/* the background term of the objective for the current light */
static double background_loss(const ltc_invert *inv)
{
    double s = 0.0;
    size_t b;
    int c, k;
    if (inv->plan.background_count == 0)
        return 0.0;
    for (b = 0; b < inv->plan.background_count; b++) {
        double e2 = 0.0;
        for (c = 0; c < 3; c++) {
            double pred = 0.0, d;
            for (k = 0; k < 3; k++)
                pred += (double)inv->bg_weight[3u * b + (size_t)k] *
                        (double)inv->light->radiance[3u * inv->bg_vertex[3u * b + (size_t)k] + (size_t)c];
            d = pred - (double)inv->bg_target[3u * b + (size_t)c];
            e2 += d * d;
        }
        s += (double)inv->bg_loss_weight[b] * e2;
    }
    return (double)inv->cfg.background_weight * s / (double)inv->plan.background_count;
}

/* ---- the light's priors where the backgrounds are silent ------------------------------------------------ */

/* How much of a background pixel's weight falls on each vertex (the pixels' gradation weights summed): 0 for a
 * vertex no background pixel saw, about the number of pixels around it for one they saw. */
void ltc__invert_light_seen(ltc_invert *inv)
{
    size_t b, V = inv->plan.light_vertices;
    int k;
    memset(inv->light_seen, 0, V * sizeof(float));
    memset(inv->light_object, 0, V * sizeof(float));
    for (b = 0; b < inv->plan.background_count; b++)
        for (k = 0; k < 3; k++) {
            float w = inv->bg_weight[3u * b + (size_t)k];
            inv->light_seen[inv->bg_vertex[3u * b + (size_t)k]] += w > 0.0f ? w : 0.0f;
        }
}

/* how much a vertex is unseen: 1 when no background pixel saw it, 0 from one pixel's weight on */
static double unseen_weight(const ltc_invert *inv, size_t v)
{
    double s = (double)inv->light_seen[v];
    return s < 1.0 ? 1.0 - s : 0.0;
}

/* The chroma priors (docs/invert.md, "Priors"), with C(L) = L - mean_c(L) (1, 1, 1) the chroma of a radiance:
 *     light_chroma_smoothness / (s^2 edges) x sum over edges |C(L_i) - C(L_j)|^2
 *   + light_neutral / (s^2 vertices) x sum over vertices u_v |C(L_v)|^2      (u_v = unseen_weight)
 * |C(d)|^2 = sum_c d_c^2 - (sum_c d_c)^2 / 3 couples the channels. The light step solves channel by channel with
 * the other two held (rounds of block coordinate descent): each channel's normal matrix gets the part in its own
 * channel, 2/3 of the terms (prior_diagonal), and its right-hand side the coupling to the others' current values,
 * 1/3 of the terms times their sum (prior_coupling). */
static void prior_weights(const ltc_invert *inv, double *chroma, double *neutral)
{
    const double s2 = inv->bg_scale * inv->bg_scale;
    *chroma = inv->edge_count ? (double)inv->cfg.light_chroma_smoothness / (s2 * (double)inv->edge_count) : 0.0;
    *neutral = (double)inv->cfg.light_neutral / (s2 * (double)inv->plan.light_vertices);
}

/* the chroma priors couple the channels */
static int has_priors(const ltc_invert *inv)
{
    return inv->cfg.light_chroma_smoothness > 0.0f || inv->cfg.light_neutral > 0.0f;
}

/* The smoothness among the unseen vertices, each channel alone:
 *     light_unseen_smoothness / (s^2 edges) x sum over edges u_i u_j |L_i - L_j|^2
 * (an edge from a seen vertex has the plain light_smoothness only: a sharp feature the backgrounds saw, a soft box,
 * is not smeared into the directions beside it that they did not see) */
static void unseen_smoothness(const ltc_invert *inv, double *Hc)
{
    const size_t V = inv->plan.light_vertices;
    const double lu = inv->edge_count ? (double)inv->cfg.light_unseen_smoothness /
                                            (inv->bg_scale * inv->bg_scale * (double)inv->edge_count)
                                      : 0.0;
    size_t i;
    for (i = 0; lu > 0.0 && i < inv->edge_count; i++) {
        size_t a = inv->edges[2u * i], b = inv->edges[2u * i + 1u];
        double w = lu * unseen_weight(inv, a) * unseen_weight(inv, b);
        Hc[a * V + a] += w;
        Hc[b * V + b] += w;
        Hc[a * V + b] -= w;
        Hc[b * V + a] -= w;
    }
}

/* add the priors' own-channel part to a channel's (full, symmetric) normal matrix */
static void prior_diagonal(const ltc_invert *inv, double *Hc)
{
    const size_t V = inv->plan.light_vertices;
    double chroma, neutral;
    size_t i;
    unseen_smoothness(inv, Hc);
    prior_weights(inv, &chroma, &neutral);
    for (i = 0; chroma > 0.0 && i < inv->edge_count; i++) {
        size_t a = inv->edges[2u * i], b = inv->edges[2u * i + 1u];
        double w = chroma * 2.0 / 3.0;
        Hc[a * V + a] += w;
        Hc[b * V + b] += w;
        Hc[a * V + b] -= w;
        Hc[b * V + a] -= w;
    }
    for (i = 0; neutral > 0.0 && i < V; i++)
        Hc[i * V + i] += neutral * unseen_weight(inv, i) * 2.0 / 3.0;
}

/* gc = g + the coupling of channel c to the other two channels' current radiance */
static void prior_coupling(const ltc_invert *inv, int c, const double *g, double *gc)
{
    const size_t V = inv->plan.light_vertices;
    const float *rad = inv->light->radiance;
    double chroma, neutral;
    size_t i;
    prior_weights(inv, &chroma, &neutral);
    memcpy(gc, g, V * sizeof(double));
    for (i = 0; chroma > 0.0 && i < inv->edge_count; i++) {
        size_t a = inv->edges[2u * i], b = inv->edges[2u * i + 1u];
        double d = 0.0;
        int k;
        for (k = 0; k < 3; k++)
            if (k != c)
                d += (double)rad[3u * a + (size_t)k] - (double)rad[3u * b + (size_t)k];
        gc[a] += chroma / 3.0 * d;
        gc[b] -= chroma / 3.0 * d;
    }
    for (i = 0; neutral > 0.0 && i < V; i++) {
        double o = 0.0;
        int k;
        for (k = 0; k < 3; k++)
            if (k != c)
                o += (double)rad[3u * i + (size_t)k];
        gc[i] += neutral * unseen_weight(inv, i) / 3.0 * o;
    }
}

/* the object rows' curvature on each vertex (the mean of the three channels' diagonals), in units of one
 * background pixel's at the mean background radiance */
static void object_curvature(ltc_invert *inv, const double *H)
{
    const size_t V = inv->plan.light_vertices;
    const double m = inv->bg_scale * (1.0 + (double)inv->cfg.loss_epsilon);
    const double unit = 1.0 / ((double)(inv->plan.background_count ? inv->plan.background_count : 1u) * m * m);
    size_t i;
    int c;
    for (i = 0; i < V; i++) {
        double d = 0.0;
        for (c = 0; c < 3; c++)
            d += H[(size_t)c * V * V + i * V + i];
        inv->light_object[i] = (float)(d / 3.0 / unit);
    }
}

/* rounds of the channels' solves when the priors couple them: at most this many, until a round moves no
 * radiance by more than 1e-4 of the largest */
#define PRIOR_ROUNDS 12u

/* non-negative least squares by projected coordinate descent from the current radiance: the gradient G = H x - g
 * is kept up to date column by column; with the chroma priors, rounds over the channels (each channel's right-hand
 * side with its coupling to the other two's current values) */
void ltc__invert_light_solve(ltc_invert *inv, const double *H, const double *g, double *tmp)
{
    const size_t V = inv->plan.light_vertices;
    size_t i, j;
    unsigned sweep, round;
    int c;
    for (round = 0; round < (has_priors(inv) ? PRIOR_ROUNDS : 1u); round++) {
        double round_moved = 0.0, round_max = 0.0;
        for (c = 0; c < 3; c++) {
            const double *Hc = H + (size_t)c * V * V, *gc = g + (size_t)c * V;
            double *G = tmp + (size_t)c * V, xmax = 0.0;
            float *rad = inv->light->radiance;
            if (has_priors(inv)) { /* the right-hand side with the other channels' coupling, in G (each G[i] below
                                      reads its own entry alone) */
                prior_coupling(inv, c, gc, G);
                gc = G;
            }
            for (i = 0; i < V; i++) {
                double s = -gc[i];
                for (j = 0; j < V; j++)
                    s += Hc[i * V + j] * (double)rad[3u * j + (size_t)c];
                G[i] = s;
            }
            for (sweep = 0; sweep < LIGHT_SWEEPS; sweep++) {
                double moved = 0.0;
                for (i = 0; i < V; i++) {
                    double hii = Hc[i * V + i], x = (double)rad[3u * i + (size_t)c], xn, dx;
                    if (!(hii > 0.0))
                        continue;
                    xn = x - G[i] / hii;
                    if (xn < 0.0)
                        xn = 0.0;
                    dx = (double)(float)xn - x;
                    if (dx == 0.0)
                        continue;
                    rad[3u * i + (size_t)c] = (float)xn;
                    for (j = 0; j < V; j++)
                        G[j] += dx * Hc[i * V + j];
                    if (fabs(dx) > moved)
                        moved = fabs(dx);
                    if (xn > xmax)
                        xmax = xn;
                }
                if (moved > round_moved)
                    round_moved = moved;
                if (moved <= 1e-6 * xmax)
                    break;
            }
            if (xmax > round_max)
                round_max = xmax;
        }
        if (round_moved <= 1e-4 * round_max)
            break;
    }
}

ltc_status ltc__invert_light_step(ltc_invert *inv, ltc_error *err)
{
    const size_t V = inv->plan.light_vertices;
    const int use_objects = inv->light_steps > 0 || inv->material_given;
    const size_t R = use_objects ? ltc__invert_light_rows(&inv->plan, &inv->cfg) : 0u;
    ltc__invert_pass_job job;
    float *rows, *coef;
    uint32_t *row_pt, *draw, *nz;
    double *H, *g, *tmp, lap;
    size_t i, j, r, F = inv->plan.full_points;
    ltc_status st;
    int c, k;
    ltc_arena_reset(&inv->scratch);
    if ((st = ltc__invert_pass_setup(inv, &job, err)) != LTC_OK)
        return st;
    st = ltc_arena_alloc_array(&inv->scratch, R * V * 2u, sizeof(float), 0, (void **)&rows);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(&inv->scratch, R * 7u, sizeof(float), 0, (void **)&coef);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(&inv->scratch, R, sizeof(uint32_t), 0, (void **)&row_pt);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(&inv->scratch, F, sizeof(uint32_t), 0, (void **)&draw);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(&inv->scratch, 3u * V * V, sizeof(double), 0, (void **)&H);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(&inv->scratch, 3u * V, sizeof(double), 0, (void **)&g);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(&inv->scratch, 3u * V, sizeof(double), 0, (void **)&tmp);
    if (st != LTC_OK)
        return ltc_error_set(err, st, "invert: light step scratch (internal sizing error)");
    /* the object rows: R coverage-1 points drawn without replacement (partial Fisher-Yates, seeded by the
     * seed and the light step) */
    if (R) {
        uint64_t rng = inv->cfg.seed * 0x9E3779B97F4A7C15ull + inv->light_steps;
        memcpy(draw, inv->full_index, F * sizeof(uint32_t));
        for (r = 0; r < R; r++) {
            size_t pick = r + (size_t)(ltc__splitmix64(&rng) % (uint64_t)(F - r));
            uint32_t tswap = draw[r];
            draw[r] = draw[pick];
            draw[pick] = tswap;
            row_pt[r] = draw[r];
        }
        job.row_point = row_pt;
        job.rows = rows;
        job.row_coef = coef;
        if ((st = ltc__invert_pass_run(inv, &job, R, ltc__invert_row_task, err)) != LTC_OK)
            return st;
    }
    /* the normal equations per channel (upper triangles; `draw` is reused for the nonzero indices) */
    memset(H, 0, 3u * V * V * sizeof(double));
    memset(g, 0, 3u * V * sizeof(double));
    nz = draw;
    for (r = 0; r < R; r++) {
        const float *rd = rows + 2u * V * r, *rs = rd + V, *cf = coef + 7u * r;
        size_t nnz = 0;
        uint32_t p = row_pt[r];
        for (i = 0; i < V; i++)
            if (rd[i] != 0.0f || rs[i] != 0.0f)
                nz[nnz++] = (uint32_t)i;
        for (c = 0; c < 3; c++) {
            for (i = 0; i < nnz; i++)
                tmp[nz[i]] = (double)cf[1 + c] * (double)rd[nz[i]] + (double)cf[4 + c] * (double)rs[nz[i]];
            rank_update(H + (size_t)c * V * V, g + (size_t)c * V, V, tmp, nz, nnz, (double)cf[0] / (double)R,
                        (double)inv->target[c][p]);
        }
    }
    object_curvature(inv, H);
    for (r = 0; r < inv->plan.background_count; r++) {
        double ww = (double)inv->cfg.background_weight * (double)inv->bg_loss_weight[r] / (double)inv->plan.background_count;
        const uint32_t *bv = inv->bg_vertex + 3u * r;
        const float *bw = inv->bg_weight + 3u * r;
        for (c = 0; c < 3; c++) {
            double *Hc = H + (size_t)c * V * V;
            for (k = 0; k < 3; k++) {
                int l;
                g[(size_t)c * V + bv[k]] += ww * (double)bw[k] * (double)inv->bg_target[3u * r + (size_t)c];
                for (l = 0; l < 3; l++) /* the vertices of a triangle are distinct: one term per entry */
                    if (bv[l] >= bv[k])
                        Hc[(size_t)bv[k] * V + bv[l]] += ww * (double)bw[k] * (double)bw[l];
            }
        }
    }
    lap = inv->edge_count ? (double)inv->cfg.light_smoothness / (inv->bg_scale * inv->bg_scale * (double)inv->edge_count) : 0.0;
    for (c = 0; c < 3; c++) {
        double *Hc = H + (size_t)c * V * V;
        for (i = 0; i < inv->edge_count; i++) {
            size_t a = inv->edges[2u * i], b = inv->edges[2u * i + 1u];
            Hc[a * V + a] += lap;
            Hc[b * V + b] += lap;
            Hc[(a < b ? a : b) * V + (a < b ? b : a)] -= lap;
        }
        for (i = 0; i < V; i++) /* mirror the upper triangle */
            for (j = i + 1; j < V; j++)
                Hc[j * V + i] = Hc[i * V + j];
        if (has_priors(inv))
            prior_diagonal(inv, Hc);
        else
            unseen_smoothness(inv, Hc);
    }
    /* ---- the exposures (invert_exposure.c): with views whose exposure is unknown, the solve alternates with
     * their scales; otherwise it is the light's alone ---- */
    if (inv->plan.exposure_unknowns && R) {
        if ((st = ltc__invert_exposure_light_step(inv, H, g, tmp, R, rows, coef, row_pt, err)) != LTC_OK)
            return st;
    } else
        ltc__invert_light_solve(inv, H, g, tmp);
    inv->light_steps++;
    inv->background_loss = background_loss(inv);
    ltc_arena_reset(&inv->scratch);
    return ltc__invert_light_changed(inv, err);
}

ltc_status ltc__invert_light_changed(ltc_invert *inv, ltc_error *err)
{
    ltc_status st;
    size_t p;
    int c, k;
    if ((st = ltc_light_to_mesh(inv->light, &inv->soup, inv->plan.light_triangles, err)) != LTC_OK)
        return st;
    for (p = 0; p < inv->plan.point_count; p++)
        for (c = 0; c < 3; c++) {
            float s = 0.0f;
            for (k = 0; k < 3; k++)
                s += inv->pt_bg_weight[3u * p + (size_t)k] * inv->light->radiance[3u * inv->pt_bg_vertex[3u * p + (size_t)k] + (size_t)c];
            inv->background[c][p] = s;
        }
    inv->tables_valid = 0;
    return LTC_OK;
}
