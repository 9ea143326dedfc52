/* core/invert_job.c -- the whole inversion: one stage on a uniform light, or a first stage, the light's topology
 * refined where the first light and the backgrounds have edges, and a second stage on it from the first
 * stage's material (include/ltcir/invert.h, "the whole job"). */
#include <string.h>

#include "internal.h"
#include "invert_internal.h"
#include "ltcir/invert.h"
#include "ltcir/light_fit.h"

/* the first light's export to a map: sub-samples per pixel axis */
#define JOB_EXPORT_SUBSAMPLES 4u

void ltc_invert_job_config_init(ltc_invert_job_config *cfg)
{
    if (!cfg)
        return;
    memset(cfg, 0, sizeof *cfg);
    ltc_invert_config_init(&cfg->solver);
    cfg->light_level = 3;
    cfg->light_budget = 1280;
    cfg->first_outer_iterations = 2;
    cfg->map_width = 512;
}

ltc_status ltc_invert_job_config_validate(const ltc_invert_job_config *cfg, ltc_error *err)
{
    const char *bad = NULL;
    ltc_status st;
    if (!cfg)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert job: NULL configuration");
    if ((st = ltc_invert_config_validate(&cfg->solver, err)) != LTC_OK)
        return st;
    if (cfg->light_level > LTC_ICOSPHERE_MAX_SUBDIV)
        bad = "light_level (0..LTC_ICOSPHERE_MAX_SUBDIV)";
    else if (cfg->light_budget && (cfg->light_budget < 20u || cfg->light_budget > (1u << 22)))
        bad = "light_budget (0, or 20..2^22)";
    else if (cfg->light_budget && (cfg->first_outer_iterations < 1u ||
                                   cfg->first_outer_iterations > cfg->solver.outer_iterations))
        bad = "first_outer_iterations (1..solver.outer_iterations)";
    else if (cfg->light_budget && (cfg->map_width < 16u || cfg->map_width > 8192u || cfg->map_width % 2u))
        bad = "map_width (16..8192, even)";
    if (bad)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert job: configuration field %s out of range", bad);
    return LTC_OK;
}

/* the stages' solver configurations */
static void stage_configs(const ltc_invert_job_config *cfg, uint32_t stages, ltc_invert_config out[2])
{
    out[0] = out[1] = cfg->solver;
    if (stages == 2u)
        out[0].outer_iterations = cfg->first_outer_iterations;
}

/* the first stage's light: its capacities */
static void level_counts(unsigned level, uint32_t *vertices, uint32_t *triangles)
{
    *vertices = (uint32_t)ltc_icosphere_vertices(level);
    *triangles = (uint32_t)ltc_icosphere_triangles(level);
}

size_t ltc_invert_job_plan_bytes(uint32_t width, uint32_t height, const ltc_invert_job_config *cfg, unsigned workers)
{
    uint32_t V, T;
    size_t off;
    if (!cfg || cfg->light_level > LTC_ICOSPHERE_MAX_SUBDIV)
        return SIZE_MAX;
    level_counts(cfg->light_level, &V, &T);
    off = ltc_arena_next(0, ltc_light_bytes(V, T), LTC_ARENA_BASE_ALIGN);
    return ltc_arena_next(off, ltc_invert_plan_bytes(width, height, T, workers), LTC_ARENA_BASE_ALIGN);
}

size_t ltc_invert_job_plan_scratch_bytes(const ltc_scene *scene, uint32_t width, uint32_t height,
                                         const ltc_invert_job_config *cfg, unsigned workers)
{
    uint32_t V, T;
    size_t off = 0;
    ltc_invert_config c0[2];
    ltc_invert_plan d;
    if (!cfg || !scene || !scene->mesh || ltc_invert_job_config_validate(cfg, NULL) != LTC_OK)
        return SIZE_MAX;
    if (!cfg->solver.max_bytes)
        return ltc_invert_job_plan_bytes(width, height, cfg, workers);
    level_counts(cfg->light_level, &V, &T);
    stage_configs(cfg, cfg->light_budget ? 2u : 1u, c0);
    memset(&d, 0, sizeof d);
    if (ltc__invert_resolve_domain(&c0[0], scene->mesh, &d, NULL) != LTC_OK)
        return SIZE_MAX;
    /* the histograms, the first light, the scan's */
    off = ltc__invert_plan_hist_bytes();
    off = ltc_arena_next(off, ltc_light_bytes(V, T), LTC_ARENA_BASE_ALIGN);
    return ltc__invert_plan_scratch_at(off, width, height, T, workers, d.texel_count, 1);
}

/* the second stage's plan: the first's points with the refined light's capacity */
static void second_stage(const ltc_invert_job_config *cfg, ltc_invert_job_plan *plan)
{
    uint32_t vc, tc;
    ltc_light_refine_capacity(cfg->light_budget, &vc, &tc);
    ltc__invert_plan_for_light(&plan->stage[0], vc, tc, &plan->stage_config[1], &plan->stage[1]);
}

typedef struct job_fit {
    const ltc_invert_job_config *cfg;
    const ltc_invert_job_plan *plan;
    unsigned workers;
} job_fit;

/* the job's bytes with this first-stage plan */
static size_t job_bytes_of(const ltc_invert_plan *stage0, const void *user)
{
    const job_fit *f = (const job_fit *)user;
    ltc_invert_job_plan t = *f->plan;
    t.stage[0] = *stage0;
    if (t.stages == 2u)
        second_stage(f->cfg, &t);
    return ltc_invert_job_bytes(&t, f->cfg, f->workers);
}

ltc_status ltc_invert_job_plan_compute_source(ltc_invert_job_plan *plan, const ltc_scene *scene,
                                              const ltc_invert_view_source *views, const ltc_invert_job_config *cfg,
                                              const ltc_port *port, ltc_arena *scratch, ltc_error *err)
{
    ltc_arena la;
    ltc_arena_mark mark;
    ltc_light light;
    ltc_status st;
    uint32_t V, T, *hist = NULL;
    job_fit fit;
    if (!plan || !scratch || !cfg)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert job plan: NULL argument");
    memset(plan, 0, sizeof *plan);
    if ((st = ltc_invert_job_config_validate(cfg, err)) != LTC_OK || (st = ltc__invert_check_source(views, err)) != LTC_OK)
        return st;
    if (!scene || !scene->mesh)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert plan: NULL argument or the scene has no mesh");
    plan->stages = cfg->light_budget ? 2u : 1u;
    stage_configs(cfg, plan->stages, plan->stage_config);
    level_counts(cfg->light_level, &V, &T);
    mark = ltc_arena_save(scratch);
    /* the scratch's order (ltc_invert_job_plan_scratch_bytes): the histograms, the first light, the scan's */
    st = cfg->solver.max_bytes ? ltc_arena_alloc_array(scratch, 3u * (size_t)LTC__INVERT_KEYS, sizeof(uint32_t), 0,
                                                       (void **)&hist)
                               : LTC_OK;
    if (st == LTC_OK)
        st = ltc_arena_split(scratch, ltc_light_bytes(V, T), &la);
    if (st != LTC_OK) {
        ltc_arena_rewind(scratch, mark);
        return ltc_error_set(err, st, "invert job plan: the scratch is too small (ltc_invert_job_plan_scratch_bytes)");
    }
    st = ltc_light_alloc(&light, V, T, LTC_GRADATION_DEFAULT, &la, err);
    if (st == LTC_OK)
        st = ltc_light_set_icosphere(&light, cfg->light_level, err);
    if (st == LTC_OK)
        st = ltc__invert_plan_scan(&plan->stage[0], scene, views, &light, &plan->stage_config[0], port, scratch, hist, err);
    fit.cfg = cfg;
    fit.plan = plan;
    fit.workers = ltc_port_workers(port) > LTC_INVERT_SAMPLE_WORKERS ? ltc_port_workers(port) : LTC_INVERT_SAMPLE_WORKERS;
    if (st == LTC_OK)
        st = ltc__invert_plan_fit(&plan->stage[0], &plan->stage_config[0], hist, job_bytes_of, &fit, err);
    ltc_arena_rewind(scratch, mark);
    if (st != LTC_OK)
        return st;
    if (!plan->stage[0].sampled &&
        (plan->stage[0].candidate_points > UINT32_MAX / 2u || plan->stage[0].candidate_background > UINT32_MAX / 2u))
        return ltc_error_set(err, LTC_ERR_LIMIT, "invert: more than 2^31 points or background pixels (a memory bound "
                             "samples them)");
    plan->total_steps = ltc_invert_total_steps(&plan->stage_config[0]);
    if (plan->stages == 2u) {
        second_stage(cfg, plan);
        plan->total_steps += ltc_invert_total_steps(&plan->stage_config[1]);
    }
    return LTC_OK;
}

ltc_status ltc_invert_job_plan_compute(ltc_invert_job_plan *plan, const ltc_scene *scene, const ltc_invert_view *views,
                                       uint32_t view_count, const ltc_invert_job_config *cfg, const ltc_port *port,
                                       ltc_arena *scratch, ltc_error *err)
{
    ltc_invert_view_source src;
    ltc__invert_array_source(views, view_count, &src);
    return ltc_invert_job_plan_compute_source(plan, scene, &src, cfg, port, scratch, err);
}

/* ---- memory ------------------------------------------------------------------------------------------- */

/* The job's arena, in its order: the job, the first light, [the refined light, the handed-over material, the
 * two maps,] the region. Each part but the job is a split (aligned to LTC_ARENA_BASE_ALIGN). */
typedef struct job_layout {
    size_t light[2], handover, map, region;
} job_layout;

static size_t region_bytes(const ltc_invert_job_plan *plan, const ltc_invert_job_config *cfg, unsigned workers,
                           const ltc_invert_plan *stage2)
{
    size_t r1 = ltc_invert_bytes(&plan->stage[0], &plan->stage_config[0], workers), r = r1, x;
    if (plan->stages == 2u) {
        ltc_light_refine_options ro;
        const uint32_t mw = cfg->map_width, mh = cfg->map_width / 2u;
        ltc_light_refine_options_init(&ro);
        /* the first solver and the export of its light; the refinement; the second solver */
        r = ltc_arena_next(r1, ltc_light_to_equirect_bytes(plan->stage[0].light_triangles, mw, mh, JOB_EXPORT_SUBSAMPLES),
                           LTC_ARENA_BASE_ALIGN);
        x = ltc_light_refine_bytes(mw, mh, ro.fit.subsamples, cfg->light_budget);
        r = x > r ? x : r;
        x = ltc_invert_bytes(stage2 ? stage2 : &plan->stage[1], &plan->stage_config[1], workers);
        r = x > r ? x : r;
    }
    return r;
}

static job_layout layout_of(const ltc_invert_job_plan *plan, const ltc_invert_job_config *cfg, unsigned workers)
{
    job_layout L;
    uint32_t V, T;
    memset(&L, 0, sizeof L);
    level_counts(cfg->light_level, &V, &T);
    L.light[0] = ltc_light_bytes(V, T);
    if (plan->stages == 2u) {
        uint32_t vc, tc;
        ltc_light_refine_capacity(cfg->light_budget, &vc, &tc);
        L.light[1] = ltc_light_bytes(vc, tc);
        int k;
        for (k = 0; k < LTC_INVERT_CHANNELS; k++)
            L.handover = ltc_arena_next(L.handover, (size_t)plan->stage[0].texel_count * sizeof(float), 0);
        L.handover = ltc_arena_next(L.handover, (size_t)plan->stage[0].view_count * 3u * sizeof(float), 0);
        L.map = ltc_image_bytes(cfg->map_width, cfg->map_width / 2u, 4);
    }
    L.region = region_bytes(plan, cfg, workers, NULL);
    return L;
}

size_t ltc_invert_job_bytes(const ltc_invert_job_plan *plan, const ltc_invert_job_config *cfg, unsigned workers)
{
    job_layout L;
    size_t off;
    if (!plan || !cfg || (plan->stages != 1u && plan->stages != 2u) || workers == 0)
        return SIZE_MAX;
    L = layout_of(plan, cfg, workers);
    off = ltc_arena_next(0, sizeof(struct ltc_invert_job), 0);
    off = ltc_arena_next(off, L.light[0], LTC_ARENA_BASE_ALIGN);
    if (plan->stages == 2u) {
        off = ltc_arena_next(off, L.light[1], LTC_ARENA_BASE_ALIGN);
        off = ltc_arena_next(off, L.handover, LTC_ARENA_BASE_ALIGN);
        off = ltc_arena_next(off, L.map, LTC_ARENA_BASE_ALIGN);
        off = ltc_arena_next(off, L.map, LTC_ARENA_BASE_ALIGN);
    }
    return ltc_arena_next(off, L.region, LTC_ARENA_BASE_ALIGN);
}

/* ---- init ---------------------------------------------------------------------------------------------- */

ltc_status ltc_invert_job_init(ltc_invert_job **out, const ltc_invert_job_plan *plan, const ltc_scene *scene,
                               const ltc_invert_view *views, uint32_t view_count, const ltc_mapper *mapper,
                               ltc_simd_backend backend, const ltc_invert_job_config *cfg, const ltc_port *port,
                               ltc_arena *arena, ltc_error *err)
{
    ltc_invert_view_source src;
    ltc__invert_array_source(views, view_count, &src);
    return ltc_invert_job_init_source(out, plan, scene, &src, mapper, backend, cfg, port, arena, err);
}

ltc_status ltc_invert_job_init_source(ltc_invert_job **out, const ltc_invert_job_plan *plan, const ltc_scene *scene,
                                      const ltc_invert_view_source *views, const ltc_mapper *mapper,
                                      ltc_simd_backend backend, const ltc_invert_job_config *cfg, const ltc_port *port,
                                      ltc_arena *arena, ltc_error *err)
{
    const unsigned workers = ltc_port_workers(port);
    ltc_invert_job *job;
    ltc_arena_mark mark;
    ltc_arena part;
    job_layout L;
    ltc_status st;
    size_t need;
    uint32_t V, T;
    int k;
    if (!out || !plan || !scene || !mapper || !cfg || !arena)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert job init: NULL argument");
    *out = NULL;
    ltc_error_clear(err); /* a message below is this call's */
    if ((st = ltc_invert_job_config_validate(cfg, err)) != LTC_OK || (st = ltc__invert_check_source(views, err)) != LTC_OK)
        return st;
    if (plan->stages != (cfg->light_budget ? 2u : 1u))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert job init: the plan is of another configuration");
    need = ltc_invert_job_bytes(plan, cfg, workers);
    if (need == SIZE_MAX || ltc_arena_remaining(arena) < need)
        return ltc_error_set(err, LTC_ERR_NOMEM, "invert job: the arena has %zu bytes free, %zu needed",
                             ltc_arena_remaining(arena), need);
    L = layout_of(plan, cfg, workers);
    mark = ltc_arena_save(arena);
    st = ltc_arena_alloc(arena, sizeof *job, 0, (void **)&job);
    if (st != LTC_OK)
        return ltc_error_set(err, st, "invert job: %zu arena bytes needed", need);
    memset(job, 0, sizeof *job);
    job->cfg = *cfg;
    job->plan = *plan;
    job->scene = scene;
    job->views = *views;
    job->mapper = mapper;
    job->backend = backend;
    job->port = port;
    job->stage = 1;
    level_counts(cfg->light_level, &V, &T);
    st = ltc_arena_split(arena, L.light[0], &part);
    if (st == LTC_OK)
        st = ltc_light_alloc(&job->light[0], V, T, LTC_GRADATION_DEFAULT, &part, err);
    if (st == LTC_OK)
        st = ltc_light_set_icosphere(&job->light[0], cfg->light_level, err);
    if (st == LTC_OK && plan->stages == 2u) {
        uint32_t vc, tc;
        ltc_light_refine_capacity(cfg->light_budget, &vc, &tc);
        st = ltc_arena_split(arena, L.light[1], &part);
        if (st == LTC_OK)
            st = ltc_light_alloc(&job->light[1], vc, tc, LTC_GRADATION_DEFAULT, &part, err);
        if (st == LTC_OK)
            st = ltc_arena_split(arena, L.handover, &part);
        for (k = 0; st == LTC_OK && k < LTC_INVERT_CHANNELS; k++)
            st = ltc_arena_alloc_array(&part, plan->stage[0].texel_count, sizeof(float), 0, (void **)&job->handover[k]);
        if (st == LTC_OK)
            st = ltc_arena_alloc_array(&part, (size_t)plan->stage[0].view_count * 3u, sizeof(float), 0,
                                       (void **)&job->handover_exposure);
        if (st == LTC_OK)
            st = ltc_arena_split(arena, L.map, &part);
        if (st == LTC_OK)
            st = ltc_image_alloc(&job->lmap, &part, cfg->map_width, cfg->map_width / 2u, 4, err);
        if (st == LTC_OK)
            st = ltc_arena_split(arena, L.map, &part);
        if (st == LTC_OK)
            st = ltc_image_alloc(&job->omap, &part, cfg->map_width, cfg->map_width / 2u, 4, err);
    }
    job->persistent = ltc_arena_used(arena) - mark.used;
    if (st == LTC_OK)
        st = ltc_arena_split(arena, L.region, &job->region);
    if (st == LTC_OK)
        st = ltc_invert_init_source(&job->inv, &plan->stage[0], scene, &job->views, &job->light[0], mapper, backend,
                                    &plan->stage_config[0], port, &job->region, err);
    if (st != LTC_OK) {
        ltc_arena_rewind(arena, mark);
        return err && err->message[0] ? st : ltc_error_set(err, st, "invert job init: %zu arena bytes needed", need);
    }
    *out = job;
    return LTC_OK;
}

/* ---- the passage to the second stage ------------------------------------------------------------------- */

ltc_status ltc__invert_job_stage2(ltc_invert_job *job, ltc_error *err)
{
    ltc_status st;
    ltc_arena_reset(&job->region);
    ltc__invert_plan_for_light(&job->plan.stage[0], job->light[1].vertex_count, job->light[1].triangle_count,
                               &job->plan.stage_config[1], &job->stage2);
    job->inv = NULL;
    st = ltc_invert_init_source(&job->inv, &job->stage2, job->scene, &job->views, &job->light[1], job->mapper,
                                job->backend, &job->plan.stage_config[1], job->port, &job->region, err);
    if (st != LTC_OK)
        return st;
    job->stage = 2;
    return LTC_OK;
}

/* the first stage's light and the backgrounds as a map, the light refined on it, the second stage set up from
 * the first's material */
static ltc_status passage(ltc_invert_job *job, ltc_error *err)
{
    const ltc_invert *inv = job->inv;
    const size_t X = inv->plan.texel_count;
    ltc_light_refine_options ro;
    ltc_light_refine_stats rst;
    ltc_arena ex;
    ltc_status st;
    uint32_t seen = 0;
    int k;
    st = ltc_arena_split(&job->region, ltc_light_to_equirect_bytes(job->light[0].triangle_count, job->lmap.width,
                                                                   job->lmap.height, JOB_EXPORT_SUBSAMPLES),
                         &ex);
    if (st == LTC_OK)
        st = ltc_light_to_equirect(&job->light[0], JOB_EXPORT_SUBSAMPLES, job->port, &ex, &job->lmap, err);
    if (st == LTC_OK)
        st = ltc_invert_observed_map(inv, &job->lmap, &job->omap, &seen, err);
    if (st != LTC_OK)
        return ltc__invert_prefix_error(err, st, "the first stage's light", ~0u, "export");
    for (k = 0; k < LTC_INVERT_CHANNELS; k++)
        memcpy(job->handover[k], inv->texels[k], X * sizeof(float));
    memcpy(job->handover_exposure, inv->exposure_scale, (size_t)inv->plan.view_count * 3u * sizeof(float));
    ltc_arena_reset(&job->region);
    job->inv = NULL;
    ltc_light_refine_options_init(&ro);
    memset(&rst, 0, sizeof rst);
    if ((st = ltc_light_fit_adaptive(&job->light[1], &job->omap, job->cfg.light_budget, &ro, job->port, &job->region,
                                     NULL, &rst, err)) != LTC_OK)
        return ltc__invert_prefix_error(err, st, "refining the light", ~0u, "refinement");
    job->refinement.observed_texels = seen;
    job->refinement.map_texels = job->omap.width * job->omap.height;
    job->refinement.start_level = rst.start_level;
    job->refinement.bisections = rst.bisections;
    job->refinement.fit_rms_relative = rst.fit.rms_relative;
    if ((st = ltc__invert_job_stage2(job, err)) != LTC_OK)
        return st;
    ltc__invert_copy_material(job->inv, job->handover);
    if (job->inv->plan.exposure_unknowns) { /* the exposures the first stage solved */
        memcpy(job->inv->exposure_scale, job->handover_exposure, (size_t)job->inv->plan.view_count * 3u * sizeof(float));
        ltc__invert_exposure_apply(job->inv);
    }
    return LTC_OK;
}

/* ---- the run ------------------------------------------------------------------------------------------- */

static uint32_t steps_before(const ltc_invert_job *job)
{
    return job->stage == 2u ? ltc_invert_total_steps(&job->plan.stage_config[0]) : 0u;
}

uint32_t ltc_invert_job_step(const ltc_invert_job *job)
{
    return job ? steps_before(job) + job->inv->step : 0u;
}

int ltc_invert_job_done(const ltc_invert_job *job)
{
    return job && job->stage == job->plan.stages && ltc_invert_done(job->inv);
}

typedef struct relay {
    const ltc_invert_job *job;
    ltc_invert_job_progress_fn fn;
    void *user;
    int stopped;
} relay;

static int relay_progress(void *user, const ltc_invert_progress *p)
{
    relay *r = (relay *)user;
    ltc_invert_job_progress jp;
    jp.stage = r->job->stage;
    jp.step = steps_before(r->job) + p->step;
    jp.total_steps = r->job->plan.total_steps;
    jp.solver = *p;
    if (r->fn && r->fn(r->user, &jp))
        r->stopped = 1;
    return r->stopped;
}

ltc_status ltc_invert_job_run(ltc_invert_job *job, uint32_t until, ltc_invert_job_progress_fn progress, void *user,
                              ltc_error *err)
{
    relay r;
    ltc_status st;
    if (!job || !job->inv)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "invert job run: not initialised");
    r.job = job;
    r.fn = progress;
    r.user = user;
    r.stopped = 0;
    for (;;) {
        uint32_t before = steps_before(job);
        if (ltc_invert_done(job->inv)) {
            if (job->stage == job->plan.stages)
                return LTC_OK;
            if ((st = passage(job, err)) != LTC_OK)
                return st;
            continue;
        }
        if (until <= before + job->inv->step)
            return LTC_OK;
        if ((st = ltc_invert_run(job->inv, until - before, relay_progress, &r, err)) != LTC_OK)
            return st;
        if (r.stopped || !ltc_invert_done(job->inv))
            return LTC_OK;
    }
}

/* ---- accessors ------------------------------------------------------------------------------------------ */

uint32_t ltc_invert_job_stage(const ltc_invert_job *job) { return job ? job->stage : 0u; }
ltc_invert *ltc_invert_job_solver(const ltc_invert_job *job) { return job ? job->inv : NULL; }
const ltc_light *ltc_invert_job_light(const ltc_invert_job *job)
{
    return job ? &job->light[job->stage - 1u] : NULL;
}
const ltc_invert_plan *ltc_invert_job_stage_plan(const ltc_invert_job *job)
{
    return job ? (job->stage == 2u ? &job->stage2 : &job->plan.stage[0]) : NULL;
}
size_t ltc_invert_job_exact_bytes(const ltc_invert_job *job)
{
    size_t r;
    if (!job)
        return SIZE_MAX;
    r = region_bytes(&job->plan, &job->cfg, ltc_port_workers(job->port), job->stage == 2u ? &job->stage2 : NULL);
    return ltc_arena_next(job->persistent, r, LTC_ARENA_BASE_ALIGN);
}

size_t ltc_invert_job_peak_bytes(const ltc_invert_job *job)
{
    return job ? ltc_arena_next(job->persistent, ltc_arena_high_water(&job->region), LTC_ARENA_BASE_ALIGN) : 0u;
}

void ltc_invert_job_get_refinement(const ltc_invert_job *job, ltc_invert_job_refinement *out)
{
    if (!out)
        return;
    if (job)
        *out = job->refinement;
    else
        memset(out, 0, sizeof *out);
}
