/* core/invert_state.c -- checkpoints: the solver's state in a portable little-endian layout with a header that
 * ties it to its problem and a checksum. */
#include <math.h>
#include <string.h>

#include "internal.h"
#include "invert_internal.h"
#include "ltcir/invert.h"

/* ---- checkpoints -------------------------------------------------------------------------------------- */

#define STATE_MAGIC "LTCIRINV"
#define STATE_VERSION 7u
#define STATE_HEADER_U32 43u /* version + the counts and the configuration below */

typedef struct cursor {
    unsigned char *w;       /* writing, or NULL */
    const unsigned char *r; /* reading */
    size_t at, size;
} cursor;

static void put_u32(cursor *c, uint32_t v)
{
    int k;
    for (k = 0; k < 4; k++)
        c->w[c->at++] = (unsigned char)(v >> (8 * k));
}
static void put_u64(cursor *c, uint64_t v)
{
    put_u32(c, (uint32_t)v);
    put_u32(c, (uint32_t)(v >> 32));
}
static void put_f32(cursor *c, float f)
{
    uint32_t v;
    memcpy(&v, &f, 4);
    put_u32(c, v);
}
static void put_f64(cursor *c, double d)
{
    uint64_t v;
    memcpy(&v, &d, 8);
    put_u64(c, v);
}
static uint32_t get_u32(cursor *c)
{
    uint32_t v = 0;
    int k;
    for (k = 0; k < 4; k++)
        v |= (uint32_t)c->r[c->at++] << (8 * k);
    return v;
}
static uint64_t get_u64(cursor *c)
{
    uint64_t lo = get_u32(c);
    return lo | (uint64_t)get_u32(c) << 32;
}
static float get_f32(cursor *c)
{
    uint32_t v = get_u32(c);
    float f;
    memcpy(&f, &v, 4);
    return f;
}
static double get_f64(cursor *c)
{
    uint64_t v = get_u64(c);
    double d;
    memcpy(&d, &v, 8);
    return d;
}

static uint64_t fnv1a(const unsigned char *p, size_t n)
{
    uint64_t h = 0xcbf29ce484222325ull;
    size_t i;
    for (i = 0; i < n; i++)
        h = (h ^ p[i]) * 0x100000001b3ull;
    return h;
}

/* FNV-1a over 32-bit words taken as little-endian bytes (the same digest on every byte order) */
static uint64_t fnv1a_words(uint64_t h, const void *words, size_t n)
{
    const unsigned char *p = (const unsigned char *)words;
    size_t i;
    for (i = 0; i < n; i++) {
        uint32_t v;
        int k;
        memcpy(&v, p + 4u * i, 4);
        for (k = 0; k < 4; k++)
            h = (h ^ (unsigned char)(v >> (8 * k))) * 0x100000001b3ull;
    }
    return h;
}

/* A digest of what the photographs gave the problem: every point's target, weight, coverage, view and texel
 * footprint, every background pixel's target. A state saved from other pixels (a frame, a mask or an exposure
 * changed since) does not load although its counts match. */
static uint64_t data_digest(const ltc_invert *inv)
{
    const size_t P = inv->plan.point_count, B = inv->plan.background_count;
    uint64_t h = 0xcbf29ce484222325ull;
    int k;
    for (k = 0; k < 3; k++) /* the photographs' values as read (with unknown exposures the targets move with them) */
        h = fnv1a_words(h, inv->raw_target[0] ? inv->raw_target[k] : inv->target[k], P);
    if (!inv->raw_target[0]) /* else the weights follow from those values and the exposures (ltc__invert_loss_weights) */
        h = fnv1a_words(h, inv->weight, P);
    h = fnv1a_words(h, inv->coverage, P);
    h = fnv1a_words(h, inv->point_view, P);
    h = fnv1a_words(h, inv->texel, 4u * P);
    h = fnv1a_words(h, inv->texel_weight, 4u * P);
    return fnv1a_words(h, inv->bg_raw ? inv->bg_raw : inv->bg_target, 3u * B);
}

/* the header words that tie a state to its problem */
static void header_words(const ltc_invert *inv, uint32_t w[STATE_HEADER_U32])
{
    const ltc_invert_config *c = &inv->cfg;
    const float f[10] = {c->learning_rate,      c->trust_radius,       c->loss_epsilon,    c->background_weight,
                         c->light_smoothness,   c->texture_smoothness, c->roughness_prior, c->metallic_prior,
                         c->damping,            c->texture_smoothness_delta};
    int k;
    w[0] = STATE_VERSION;
    w[1] = inv->plan.point_count;
    w[2] = inv->plan.background_count;
    w[3] = inv->plan.full_points;
    w[4] = inv->plan.light_vertices;
    w[5] = inv->plan.light_triangles;
    w[6] = c->tex_res;
    w[7] = inv->plan.view_count;
    w[8] = c->outer_iterations;
    w[9] = c->material_steps;
    w[10] = inv->plan.width;
    w[11] = inv->plan.height;
    w[12] = c->shadows;
    w[13] = c->shadow_rays;
    w[14] = c->supersample;
    w[15] = c->light_rows;
    for (k = 0; k < 10; k++)
        memcpy(&w[16 + k], &f[k], 4);
    w[26] = c->optimizer;
    w[27] = inv->plan.domain;
    w[28] = inv->plan.texel_count;
    w[29] = c->brdf;
    {
        const float g[5] = {c->light_chroma_smoothness, c->light_neutral, c->light_unseen_smoothness, c->metallic_binary,
                            c->validation_ratio};
        for (k = 0; k < 5; k++)
            memcpy(&w[30 + k], &g[k], 4);
    }
    w[35] = c->smoothness_joint;
    w[36] = c->fill_unseen;
    w[37] = c->validation_every;
    w[38] = c->validation_candidates;
    w[39] = c->validation_outer;
    w[40] = c->exposure;
    w[41] = c->white_balance;
    w[42] = inv->plan.sample_threshold ^ (inv->plan.background_threshold << 16);
    /* the seed follows as its own field */
}

size_t ltc_invert_state_bytes(const ltc_invert *inv)
{
    size_t X, V;
    if (!inv)
        return 0;
    X = inv->plan.texel_count;
    V = inv->plan.light_vertices;
    return 8u + 4u * STATE_HEADER_U32 + 8u + 8u /* magic, header, seed, the data's digest */
           + 4u + 4u + 4u + 8u + 4u + 4u + 8u * 3u /* step, light steps, given, background loss, last */
           + 4u + 4u * 5u + (4u + 8u) * LTC_INVERT_MAX_CANDIDATES /* the smoothness and its choice */
           + 4u * (3u * V + (3u * LTC_INVERT_CHANNELS + 1u) * X) + 4u * 3u * (size_t)inv->plan.view_count /* exposures */
           + 8u;
}

ltc_status ltc_invert_state_save(const ltc_invert *inv, void *out, size_t size, ltc_error *err)
{
    uint32_t hw[STATE_HEADER_U32];
    cursor c;
    size_t X, i, n = ltc_invert_state_bytes(inv);
    int k;
    if (!inv || !out || size < n)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert state: NULL or a buffer under %zu bytes", n);
    X = inv->plan.texel_count;
    memset(&c, 0, sizeof c);
    c.w = (unsigned char *)out;
    memcpy(c.w, STATE_MAGIC, 8);
    c.at = 8;
    header_words(inv, hw);
    for (k = 0; k < (int)STATE_HEADER_U32; k++)
        put_u32(&c, hw[k]);
    put_u64(&c, inv->cfg.seed);
    put_u64(&c, data_digest(inv));
    put_u32(&c, inv->step);
    put_u32(&c, inv->light_steps);
    put_u32(&c, (uint32_t)inv->material_given);
    put_f64(&c, inv->background_loss);
    put_u32(&c, inv->last.step);
    put_u32(&c, inv->last.outer);
    put_f64(&c, inv->last.loss);
    put_f64(&c, inv->last.data_loss);
    put_f64(&c, inv->last.psnr);
    put_f32(&c, inv->smoothness);
    put_u32(&c, inv->choice.made);
    put_u32(&c, inv->choice.candidates);
    put_u32(&c, inv->choice.chosen);
    put_u32(&c, inv->choice.validation_views);
    put_u32(&c, inv->choice.validation_points);
    for (k = 0; k < (int)LTC_INVERT_MAX_CANDIDATES; k++) {
        put_f32(&c, inv->choice.weight[k]);
        put_f64(&c, inv->choice.psnr[k]);
    }
    for (i = 0; i < 3u * (size_t)inv->plan.light_vertices; i++)
        put_f32(&c, inv->light->radiance[i]);
    for (k = 0; k < LTC_INVERT_CHANNELS; k++)
        for (i = 0; i < X; i++)
            put_f32(&c, inv->texels[k][i]);
    for (k = 0; k < LTC_INVERT_CHANNELS; k++)
        for (i = 0; i < X; i++)
            put_f32(&c, inv->adam_m[k][i]);
    for (k = 0; k < LTC_INVERT_CHANNELS; k++)
        for (i = 0; i < X; i++)
            put_f32(&c, inv->adam_v[k][i]);
    for (i = 0; i < X; i++)
        put_f32(&c, inv->rough0[i]);
    for (i = 0; i < 3u * (size_t)inv->plan.view_count; i++)
        put_f32(&c, inv->exposure_scale[i]);
    put_u64(&c, fnv1a(c.w, c.at));
    return LTC_OK;
}

ltc_status ltc_invert_state_load(ltc_invert *inv, const void *data, size_t size, ltc_error *err)
{
    uint32_t hw[STATE_HEADER_U32];
    cursor c;
    size_t X, i, n;
    uint32_t step, light_steps, given;
    int k;
    if (!inv || !data)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert state: NULL");
    n = ltc_invert_state_bytes(inv);
    if (size != n)
        return ltc_error_set(err, LTC_ERR_FORMAT, "invert state: %zu bytes, this problem's state has %zu (truncated or of another problem)",
                             size, n);
    memset(&c, 0, sizeof c);
    c.r = (const unsigned char *)data;
    if (memcmp(c.r, STATE_MAGIC, 8) != 0)
        return ltc_error_set(err, LTC_ERR_FORMAT, "invert state: not an ltcir inversion state (bad magic)");
    c.at = n - 8u;
    if (get_u64(&c) != fnv1a(c.r, n - 8u))
        return ltc_error_set(err, LTC_ERR_FORMAT, "invert state: checksum mismatch (corrupt)");
    c.at = 8;
    header_words(inv, hw);
    for (k = 0; k < (int)STATE_HEADER_U32; k++)
        if (get_u32(&c) != hw[k])
            return ltc_error_set(err, LTC_ERR_FORMAT, "invert state: header word %d differs: %s", k,
                                 k == 0 ? "another format version" : "of another problem or configuration");
    if (get_u64(&c) != inv->cfg.seed)
        return ltc_error_set(err, LTC_ERR_FORMAT, "invert state: of another configuration (the seed)");
    if (get_u64(&c) != data_digest(inv))
        return ltc_error_set(err, LTC_ERR_FORMAT, "invert state: of other photographs (the pixels' digest differs: a "
                                                  "frame, mask or exposure changed since it was saved)");
    step = get_u32(&c);
    light_steps = get_u32(&c);
    given = get_u32(&c);
    if (given > 1u || step > ltc_invert_total_steps(&inv->cfg) || light_steps > inv->cfg.outer_iterations + 1u ||
        light_steps < (step + inv->cfg.material_steps - 1u) / inv->cfg.material_steps)
        return ltc_error_set(err, LTC_ERR_FORMAT, "invert state: inconsistent counters (step %u, light steps %u)",
                             (unsigned)step, (unsigned)light_steps);
    X = inv->plan.texel_count;
    inv->step = step;
    inv->light_steps = light_steps;
    inv->material_given = (int)given;
    inv->background_loss = get_f64(&c);
    inv->last.step = get_u32(&c);
    inv->last.outer = get_u32(&c);
    inv->last.loss = get_f64(&c);
    inv->last.data_loss = get_f64(&c);
    inv->last.psnr = get_f64(&c);
    inv->smoothness = get_f32(&c);
    inv->choice.made = get_u32(&c);
    inv->choice.candidates = get_u32(&c);
    inv->choice.chosen = get_u32(&c);
    inv->choice.validation_views = get_u32(&c);
    inv->choice.validation_points = get_u32(&c);
    for (k = 0; k < (int)LTC_INVERT_MAX_CANDIDATES; k++) {
        inv->choice.weight[k] = get_f32(&c);
        inv->choice.psnr[k] = get_f64(&c);
    }
    if (!(inv->smoothness >= 0.0f && inv->smoothness <= 1e9f) || inv->choice.made > 1u ||
        inv->choice.candidates > LTC_INVERT_MAX_CANDIDATES ||
        (inv->choice.candidates && inv->choice.chosen >= inv->choice.candidates))
        return ltc_error_set(err, LTC_ERR_FORMAT, "invert state: the smoothness or its choice is out of range");
    for (i = 0; i < 3u * (size_t)inv->plan.light_vertices; i++)
        inv->light->radiance[i] = get_f32(&c);
    for (k = 0; k < LTC_INVERT_CHANNELS; k++)
        for (i = 0; i < X; i++)
            inv->texels[k][i] = get_f32(&c);
    for (k = 0; k < LTC_INVERT_CHANNELS; k++)
        for (i = 0; i < X; i++)
            inv->adam_m[k][i] = get_f32(&c);
    for (k = 0; k < LTC_INVERT_CHANNELS; k++)
        for (i = 0; i < X; i++)
            inv->adam_v[k][i] = get_f32(&c);
    for (i = 0; i < X; i++)
        inv->rough0[i] = get_f32(&c);
    for (i = 0; i < 3u * (size_t)inv->plan.view_count; i++) {
        float e = get_f32(&c);
        if (!(e > 0.0f) || e - e != 0.0f)
            return ltc_error_set(err, LTC_ERR_FORMAT, "invert state: exposure %zu is not a positive number", i);
        if (!inv->plan.exposure_unknowns && e != inv->exposure_scale[i])
            return ltc_error_set(err, LTC_ERR_FORMAT, "invert state: exposure %zu differs from the views' (another problem)", i);
        inv->exposure_scale[i] = e;
    }
    if (inv->plan.exposure_unknowns)
        ltc__invert_exposure_apply(inv);
    for (k = 0; k < LTC_INVERT_CHANNELS; k++)
        for (i = 0; i < X; i++)
            if (!(inv->texels[k][i] >= 0.0f && inv->texels[k][i] <= 1.0f) || !(inv->adam_v[k][i] >= 0.0f) ||
                inv->adam_m[k][i] - inv->adam_m[k][i] != 0.0f || !(inv->rough0[i] >= 0.0f && inv->rough0[i] <= 1.0f))
                return ltc_error_set(err, LTC_ERR_FORMAT, "invert state: texel %zu of channel %d out of range", i, k);
    for (i = 0; i < 3u * (size_t)inv->plan.light_vertices; i++)
        if (!(inv->light->radiance[i] >= 0.0f) || inv->light->radiance[i] - inv->light->radiance[i] != 0.0f)
            return ltc_error_set(err, LTC_ERR_FORMAT, "invert state: light radiance %zu is negative or not finite", i);
    return ltc__invert_light_changed(inv, err);
}

/* ---- the job's checkpoints ------------------------------------------------------------------------------ */

#define JOB_MAGIC "LTCIRJOB"
#define JOB_VERSION 1u

/* the bytes before the solver's state: magic, version, stages, stage, level, budget, the solver state's
 * length, and in the second stage the refined light (counts, directions, triangles) and the refinement's
 * figures */
static size_t job_head_bytes(const ltc_invert_job *job)
{
    size_t n = 8u + 4u * 5u + 8u;
    if (job->stage == 2u)
        n += 8u + 12u * (size_t)job->light[1].vertex_count + 12u * (size_t)job->light[1].triangle_count + 4u * 5u;
    return n;
}

size_t ltc_invert_job_state_bytes(const ltc_invert_job *job)
{
    return job ? job_head_bytes(job) + ltc_invert_state_bytes(job->inv) + 8u : 0u;
}

ltc_status ltc_invert_job_state_save(const ltc_invert_job *job, void *out, size_t size, ltc_error *err)
{
    size_t n = ltc_invert_job_state_bytes(job), s, i;
    cursor c;
    ltc_status st;
    if (!job || !out || size < n)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert job state: NULL or a buffer under %zu bytes", n);
    s = ltc_invert_state_bytes(job->inv);
    memset(&c, 0, sizeof c);
    c.w = (unsigned char *)out;
    memcpy(c.w, JOB_MAGIC, 8);
    c.at = 8;
    put_u32(&c, JOB_VERSION);
    put_u32(&c, job->plan.stages);
    put_u32(&c, job->stage);
    put_u32(&c, job->cfg.light_level);
    put_u32(&c, job->cfg.light_budget);
    put_u64(&c, (uint64_t)s);
    if (job->stage == 2u) {
        const ltc_light *l = &job->light[1];
        put_u32(&c, l->vertex_count);
        put_u32(&c, l->triangle_count);
        for (i = 0; i < 3u * (size_t)l->vertex_count; i++)
            put_f32(&c, l->direction[i]);
        for (i = 0; i < 3u * (size_t)l->triangle_count; i++)
            put_u32(&c, l->triangles[i]);
        put_u32(&c, job->refinement.observed_texels);
        put_u32(&c, job->refinement.map_texels);
        put_u32(&c, job->refinement.start_level);
        put_u32(&c, job->refinement.bisections);
        put_f32(&c, job->refinement.fit_rms_relative);
    }
    if ((st = ltc_invert_state_save(job->inv, c.w + c.at, s, err)) != LTC_OK)
        return st;
    c.at += s;
    put_u64(&c, fnv1a(c.w, c.at));
    return LTC_OK;
}

ltc_status ltc_invert_job_state_load(ltc_invert_job *job, const void *data, size_t size, ltc_error *err)
{
    cursor c;
    uint32_t stages, stage, V, T;
    uint64_t s;
    size_t i;
    ltc_status st;
    if (!job || !data)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert job state: NULL");
    if (job->stage != 1u || job->inv->step != 0u || job->inv->light_steps != 0u)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert job state: only into a job that has not run");
    memset(&c, 0, sizeof c);
    c.r = (const unsigned char *)data;
    if (size < 8u + 4u * 5u + 8u + 8u || memcmp(c.r, JOB_MAGIC, 8) != 0)
        return ltc_error_set(err, LTC_ERR_FORMAT, "invert job state: not an ltcir inversion checkpoint (bad magic or %zu bytes)",
                             size);
    c.at = size - 8u;
    if (get_u64(&c) != fnv1a(c.r, size - 8u))
        return ltc_error_set(err, LTC_ERR_FORMAT, "invert job state: checksum mismatch (corrupt or truncated)");
    c.at = 8;
    if (get_u32(&c) != JOB_VERSION)
        return ltc_error_set(err, LTC_ERR_FORMAT, "invert job state: another format version");
    stages = get_u32(&c);
    stage = get_u32(&c);
    if (stages != job->plan.stages || get_u32(&c) != job->cfg.light_level || get_u32(&c) != job->cfg.light_budget)
        return ltc_error_set(err, LTC_ERR_FORMAT, "invert job state: of another configuration (stages, light level or budget)");
    if (stage < 1u || stage > stages)
        return ltc_error_set(err, LTC_ERR_FORMAT, "invert job state: stage %u of %u", (unsigned)stage, (unsigned)stages);
    s = get_u64(&c);
    if (stage == 2u) {
        ltc_light *l = &job->light[1];
        if (size - c.at < 8u)
            return ltc_error_set(err, LTC_ERR_FORMAT, "invert job state: truncated");
        V = get_u32(&c);
        T = get_u32(&c);
        if (V > l->vertex_capacity || T > l->triangle_capacity || V < 3u || T == 0u ||
            (uint64_t)(size - c.at) < 12u * (uint64_t)V + 12u * (uint64_t)T + 20u + s + 8u)
            return ltc_error_set(err, LTC_ERR_FORMAT,
                                 "invert job state: a refined light of %u vertices and %u triangles (capacity %u and %u) or truncated",
                                 (unsigned)V, (unsigned)T, (unsigned)l->vertex_capacity, (unsigned)l->triangle_capacity);
        l->vertex_count = V;
        l->triangle_count = T;
        for (i = 0; i < 3u * (size_t)V; i++)
            l->direction[i] = get_f32(&c);
        for (i = 0; i < 3u * (size_t)T; i++)
            l->triangles[i] = get_u32(&c);
        for (i = 0; i < 3u * (size_t)V; i++)
            l->radiance[i] = 0.0f;
        if ((st = ltc_light_validate(l, err)) != LTC_OK) {
            l->vertex_count = l->triangle_count = 0;
            return ltc__invert_prefix_error(err, LTC_ERR_FORMAT, "state's refined light", ~0u, "invalid");
        }
        job->refinement.observed_texels = get_u32(&c);
        job->refinement.map_texels = get_u32(&c);
        job->refinement.start_level = get_u32(&c);
        job->refinement.bisections = get_u32(&c);
        job->refinement.fit_rms_relative = get_f32(&c);
    }
    if (s != (uint64_t)(size - 8u - c.at))
        return ltc_error_set(err, LTC_ERR_FORMAT, "invert job state: the solver's state is %llu bytes, %zu left",
                             (unsigned long long)s, size - 8u - c.at);
    if (stage == 2u && (st = ltc__invert_job_stage2(job, err)) != LTC_OK)
        return st;
    return ltc_invert_state_load(job->inv, c.r + c.at, (size_t)s, err);
}
