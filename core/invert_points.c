/* core/invert_points.c -- the passes over the points: the per-point tables of the current light (diffuse,
 * specular and Fresnel at the roughness knots) and the light step's rows. */
#include <math.h>
#include <string.h>

#include "internal.h"
#include "invert_internal.h"
#include "shade_internal.h"
#include "ltcir/brdf.h"
#include "ltcir/integrate.h"
#include "ltcir/invert.h"
#include "ltcir/ltc.h"
#include "vec.h"

/* ---- passes over the points --------------------------------------------------------------------------- */

/* The shading frame of point p and its incidence angle; 0 when the point is seen from below its surface (it has
 * no lobe). */
static int point_frame(const ltc_invert *inv, size_t p, float frame[9], float *theta)
{
    float n[3], v[3], cosv;
    int k;
    for (k = 0; k < 3; k++) {
        n[k] = inv->normal[k][p];
        v[k] = inv->view[k][p];
    }
    cosv = ltc__dot3(n, v);
    *theta = 0.0f;
    if (!(cosv > 0.0f))
        return 0;
    if (cosv > 1.0f)
        cosv = 1.0f;
    if (ltc_shading_frame(n, v, frame, NULL) != LTC_OK)
        return 0;
    *theta = acosf(cosv);
    return 1;
}

/* lobe i of a batch of mapper outputs, in the world frame of `frame` (amplitude 1: the Fresnel terms weigh it) */
static ltc_status lobe_of(const ltc_lobe_params_soa *o, size_t i, const float frame[9], ltc_lobe *lobe)
{
    ltc_status st = ltc_lobe_from_params(lobe, o->theta_t[i], 1.0f, o->m11[i], o->m22[i], o->m31[i], NULL);
    if (st == LTC_OK)
        ltc_lobe_to_world(lobe, frame, lobe);
    return st;
}

/* the diffuse lobe in the world frame, amplitude 1, and its albedo: glTF's clipped cosine (1), or the LTC of the
 * mapper's model for (theta, roughness) */
static ltc_status diffuse_lobe(const ltc_invert *inv, float theta, float roughness, const float frame[9],
                               ltc_lobe *lobe, float *amp)
{
    ltc_lobe_params p;
    ltc_status st;
    *amp = 1.0f;
    if (ltc_mapper_diffuse_is_cosine(inv->mapper)) {
        ltc_lobe_identity(lobe);
        ltc_lobe_to_world(lobe, frame, lobe);
        return LTC_OK;
    }
    if ((st = ltc_mapper_eval_diffuse(inv->mapper, theta, roughness, &p, NULL, NULL)) != LTC_OK ||
        (st = ltc_lobe_from_params(lobe, p.theta_t, 1.0f, p.m11, p.m22, p.m31, NULL)) != LTC_OK)
        return st;
    ltc_lobe_to_world(lobe, frame, lobe);
    *amp = p.amplitude;
    return LTC_OK;
}

/* mapper outputs for up to BATCH_STATES states, on the stack of a task */
#define BATCH_STATES (POINT_GRAIN * LTC_INVERT_KNOTS)
typedef struct lobe_batch {
    float theta[BATCH_STATES], rough[BATCH_STATES];
    float a[7][BATCH_STATES];
    ltc_lobe_params_soa soa;
} lobe_batch;

static ltc_status lobe_batch_eval(const ltc_invert *inv, lobe_batch *b, size_t n)
{
    b->soa.theta_t = b->a[0];
    b->soa.amplitude = b->a[1];
    b->soa.m11 = b->a[2];
    b->soa.m22 = b->a[3];
    b->soa.m31 = b->a[4];
    b->soa.fresnel_a = b->a[5];
    b->soa.fresnel_b = b->a[6];
    return ltc_mapper_eval_batch(inv->mapper, n, b->theta, b->rough, &b->soa, NULL, NULL);
}

/* one worker's arrays for the integrals of one lobe against every light triangle */
typedef struct lobe_arrays {
    float *e, *px, *py, *pz;
    uint8_t *vis;               /* a point's visibility row, decoded */
} lobe_arrays;

static ltc_status integrate_lobe(const ltc_invert *inv, const ltc_lobe *lobe, const lobe_arrays *a)
{
    ltc_tri_soa tris;
    int k;
    for (k = 0; k < 9; k++)
        tris.v[k] = inv->soup.vertex[k];
    return ltc_integrate_batch(inv->backend, lobe, &tris, inv->soup.triangle_count, 0u, a->e, a->px, a->py, a->pz,
                               NULL);
}

static void sum_radiance(const ltc_invert *inv, const uint8_t *vis, const lobe_arrays *a, float out[3])
{
    ltc__shade_accumulate(&inv->soup, vis, a->e, a->px, a->py, a->pz, out);
}

/* row[v] += visibility x (basis constant_k e + basis slope_k . phi) for every vertex v = triangle's vertex k */
static void scatter_row(const ltc_invert *inv, const uint8_t *vis, const lobe_arrays *a, float *row)
{
    const uint32_t *tri = inv->light->triangles;
    size_t i;
    int k;
    memset(row, 0, (size_t)inv->plan.light_vertices * sizeof(float));
    for (i = 0; i < inv->soup.triangle_count; i++) {
        const float *b = inv->basis + i * 12u;
        float w = vis ? (float)vis[i] * (1.0f / 255.0f) : 1.0f;
        if (vis && vis[i] == 0)
            continue;
        for (k = 0; k < 3; k++)
            row[tri[3u * i + (size_t)k]] += w * (b[k] * a->e[i] + b[3 + k] * a->px[i] + b[6 + k] * a->py[i] + b[9 + k] * a->pz[i]);
    }
}

static const uint8_t *point_vis(const ltc_invert *inv, size_t p, const lobe_arrays *a)
{
    return ltc__invert_point_vis(inv, p, a->vis);
}

static ltc_status worker_arrays(ltc_arena *a, size_t n, lobe_arrays *out)
{
    ltc_status st;
    ltc_arena_reset(a);
    if ((st = ltc_arena_alloc_array(a, n, sizeof(float), 0, (void **)&out->e)) != LTC_OK ||
        (st = ltc_arena_alloc_array(a, n, sizeof(float), 0, (void **)&out->px)) != LTC_OK ||
        (st = ltc_arena_alloc_array(a, n, sizeof(float), 0, (void **)&out->py)) != LTC_OK ||
        (st = ltc_arena_alloc_array(a, n, sizeof(float), 0, (void **)&out->pz)) != LTC_OK)
        return st;
    return ltc_arena_alloc_array(a, n, 1, 0, (void **)&out->vis);
}

/* the roughness of point p from the texels */
static float point_roughness(const ltc_invert *inv, const float *tex, size_t p)
{
    const uint32_t *t = inv->texel + 4u * p;
    const float *w = inv->texel_weight + 4u * p;
    return w[0] * tex[t[0]] + w[1] * tex[t[1]] + w[2] * tex[t[2]] + w[3] * tex[t[3]];
}

/* the knots of point p: its middle knot and spacing, from the trust region's centre */
static void point_knots(const ltc_invert *inv, size_t p, float delta, float *mid)
{
    float r = point_roughness(inv, inv->rough0, p);
    *mid = ltc__invert_clampf(r, LTC_INVERT_ROUGHNESS_MIN + delta, 1.0f - delta);
}

float ltc__invert_trust_delta(const ltc_invert *inv)
{
    uint32_t o = inv->light_steps ? inv->light_steps - 1u : 0u;
    float d = inv->cfg.trust_radius;
    for (; o > 0 && d > 0.01f; o--)
        d *= 0.5f;
    if (d > 0.5f * (1.0f - LTC_INVERT_ROUGHNESS_MIN))
        d = 0.5f * (1.0f - LTC_INVERT_ROUGHNESS_MIN);
    return d;
}

static void table_task(void *arg, size_t task, unsigned worker)
{
    ltc__invert_pass_job *j = (ltc__invert_pass_job *)arg;
    ltc_invert *inv = j->inv;
    lobe_arrays a;
    lobe_batch lb;
    float frames[POINT_GRAIN][9], thetas[POINT_GRAIN], delta = ltc__invert_trust_delta(inv);
    const size_t DK = inv->diffuse_knots;
    int above[POINT_GRAIN];
    size_t b, e, p, i;
    int k;
    ltc_status st = worker_arrays(&j->scratch[worker], inv->plan.light_triangles, &a);
    ltc_partition_range(j->count, POINT_GRAIN, task, &b, &e);
    for (p = b; p < e; p++) {
        float mid, theta;
        i = p - b;
        point_knots(inv, p, delta, &mid);
        inv->knot_r[p] = mid;
        inv->knot_delta[p] = delta;
        above[i] = point_frame(inv, p, frames[i], &theta);
        thetas[i] = theta;
        for (k = 0; k < LTC_INVERT_KNOTS; k++) {
            lb.theta[LTC_INVERT_KNOTS * i + (size_t)k] = theta;
            lb.rough[LTC_INVERT_KNOTS * i + (size_t)k] = mid + (float)(k - 1) * delta;
        }
    }
    if (st == LTC_OK && e > b)
        st = lobe_batch_eval(inv, &lb, LTC_INVERT_KNOTS * (e - b));
    for (p = b; p < e && st == LTC_OK; p++) {
        ltc_lobe lobe;
        const uint8_t *vis;
        i = p - b;
        if (!above[i]) {
            memset(inv->diffuse + 3u * DK * p, 0, 3u * DK * sizeof(float));
            memset(inv->knot_spec + 9u * p, 0, 9u * sizeof(float));
            memset(inv->knot_fresnel + 6u * p, 0, 6u * sizeof(float));
            continue;
        }
        vis = point_vis(inv, p, &a);
        for (k = 0; k < (int)DK && st == LTC_OK; k++) { /* the diffuse lobe: one, or at each knot */
            float amp, *dst = inv->diffuse + 3u * (DK * p + (size_t)k);
            int c;
            if ((st = diffuse_lobe(inv, thetas[i], lb.rough[LTC_INVERT_KNOTS * i + (size_t)k + (DK == 1u)], frames[i],
                                   &lobe, &amp)) != LTC_OK ||
                (st = integrate_lobe(inv, &lobe, &a)) != LTC_OK)
                break;
            sum_radiance(inv, vis, &a, dst);
            if (amp != 1.0f)
                for (c = 0; c < 3; c++)
                    dst[c] *= amp;
        }
        for (k = 0; k < LTC_INVERT_KNOTS && st == LTC_OK; k++) {
            size_t q = LTC_INVERT_KNOTS * i + (size_t)k;
            if ((st = lobe_of(&lb.soa, q, frames[i], &lobe)) != LTC_OK || (st = integrate_lobe(inv, &lobe, &a)) != LTC_OK)
                break;
            sum_radiance(inv, vis, &a, inv->knot_spec + 9u * p + 3u * (size_t)k);
            inv->knot_fresnel[6u * p + 2u * (size_t)k] = lb.soa.fresnel_a[q];
            inv->knot_fresnel[6u * p + 2u * (size_t)k + 1u] = lb.soa.fresnel_b[q];
        }
    }
    j->status[task] = st;
}

/* the material of point p */
void ltc__invert_point_material(const ltc_invert *inv, size_t p, float base[3], float *r, float *m)
{
    int k;
    for (k = 0; k < 3; k++)
        base[k] = point_roughness(inv, inv->texels[k], p);
    *r = point_roughness(inv, inv->texels[3], p);
    *m = point_roughness(inv, inv->texels[4], p);
}

/* the light step's two rows of each drawn point (diffuse and specular radiance per unit vertex radiance) and its
 * coefficients: weight, alpha_c = (1 - m) b_c, beta_c = F0_c fresnel_a + (1 - F0_c) fresnel_b */
void ltc__invert_row_task(void *arg, size_t task, unsigned worker)
{
    ltc__invert_pass_job *j = (ltc__invert_pass_job *)arg;
    ltc_invert *inv = j->inv;
    const size_t V = inv->plan.light_vertices;
    lobe_arrays a;
    lobe_batch lb;
    float frames[POINT_GRAIN][9], base[POINT_GRAIN][3], metal[POINT_GRAIN];
    int above[POINT_GRAIN];
    size_t b, e, r, i;
    int c;
    ltc_status st = worker_arrays(&j->scratch[worker], inv->plan.light_triangles, &a);
    ltc_partition_range(j->count, POINT_GRAIN, task, &b, &e);
    for (r = b; r < e; r++) {
        size_t p = j->row_point[r];
        i = r - b;
        ltc__invert_point_material(inv, p, base[i], &lb.rough[i], &metal[i]);
        above[i] = point_frame(inv, p, frames[i], &lb.theta[i]);
    }
    if (st == LTC_OK && e > b)
        st = lobe_batch_eval(inv, &lb, e - b);
    for (r = b; r < e && st == LTC_OK; r++) {
        size_t p = j->row_point[r];
        float *rd = j->rows + 2u * V * r, *rs = rd + V, *cf = j->row_coef + 7u * r, m, damp = 1.0f;
        const uint8_t *vis;
        ltc_lobe lobe;
        i = r - b;
        m = metal[i];
        cf[0] = inv->weight[p];
        if (!above[i]) {
            memset(rd, 0, 2u * V * sizeof(float));
            memset(cf + 1, 0, 6u * sizeof(float));
            continue;
        }
        vis = point_vis(inv, p, &a);
        if ((st = diffuse_lobe(inv, lb.theta[i], lb.rough[i], frames[i], &lobe, &damp)) != LTC_OK ||
            (st = integrate_lobe(inv, &lobe, &a)) != LTC_OK)
            break;
        scatter_row(inv, vis, &a, rd);
        if ((st = lobe_of(&lb.soa, i, frames[i], &lobe)) != LTC_OK || (st = integrate_lobe(inv, &lobe, &a)) != LTC_OK)
            break;
        scatter_row(inv, vis, &a, rs);
        {
            ltc_surface mat;
            for (c = 0; c < 3; c++)
                mat.base_color[c] = base[i][c];
            mat.roughness = lb.rough[i];
            mat.metallic = m;
            ltc_brdf_weights(&mat, lb.soa.fresnel_a[i], lb.soa.fresnel_b[i], cf + 1, cf + 4);
            if (damp != 1.0f) /* the diffuse lobe's albedo, for a model other than the clipped cosine */
                for (c = 0; c < 3; c++)
                    cf[1 + c] *= damp;
        }
    }
    j->status[task] = st;
}

/* carve the pass's worker scratches and task statuses from inv->scratch (sized for every point: the same
 * bytes for every pass) */
ltc_status ltc__invert_pass_setup(ltc_invert *inv, ltc__invert_pass_job *job, ltc_error *err)
{
    unsigned workers = ltc_port_workers(inv->port), w;
    size_t tasks = ltc_partition_count(inv->plan.point_count, POINT_GRAIN);
    ltc_status st;
    memset(job, 0, sizeof *job);
    job->inv = inv;
    st = ltc_arena_alloc_array(&inv->scratch, workers, sizeof(ltc_arena), 0, (void **)&job->scratch);
    for (w = 0; st == LTC_OK && w < workers; w++)
        st = ltc_arena_split(&inv->scratch, ltc__invert_worker_scratch_bytes(inv->plan.light_triangles), &job->scratch[w]);
    if (st == LTC_OK)
        st = ltc_arena_alloc_array(&inv->scratch, tasks, sizeof(ltc_status), 0, (void **)&job->status);
    if (st != LTC_OK)
        return ltc_error_set(err, st, "invert: scratch too small (internal sizing error)");
    return LTC_OK;
}

ltc_status ltc__invert_pass_run(ltc_invert *inv, ltc__invert_pass_job *job, size_t count, ltc_task_fn fn, ltc_error *err)
{
    size_t tasks = ltc_partition_count(count, POINT_GRAIN), t;
    ltc_status st;
    job->count = count;
    if (count == 0)
        return LTC_OK;
    if ((st = ltc_port_run(inv->port, tasks, fn, job)) != LTC_OK)
        return ltc_error_set(err, st, "invert: the port failed to run %zu tasks", tasks);
    for (t = 0; t < tasks; t++)
        if (job->status[t] != LTC_OK)
            return ltc_error_set(err, job->status[t], "invert: a point of %zu..%zu: %s", t * POINT_GRAIN,
                                 t * POINT_GRAIN + POINT_GRAIN - 1u, ltc_status_str(job->status[t]));
    return LTC_OK;
}

/* the per-point tables of the current light (diffuse, and the specular knots) */
ltc_status ltc__invert_tables(ltc_invert *inv, ltc_error *err)
{
    ltc__invert_pass_job job;
    ltc_status st;
    ltc_arena_reset(&inv->scratch);
    if ((st = ltc__invert_pass_setup(inv, &job, err)) == LTC_OK)
        st = ltc__invert_pass_run(inv, &job, inv->plan.point_count, table_task, err);
    ltc_arena_reset(&inv->scratch);
    if (st == LTC_OK)
        inv->tables_valid = 1;
    return st;
}
