/* ltcir invert -- recover a mesh's material (textures, or per vertex) and the environment light from a dataset's
 * photographs (ltcir/invert.h); ltcir relight -- render the recovered object under another light (ltcir render
 * on DIR/result.glb).
 *
 * Outputs in --out: result.glb (the mesh with the recovered base-colour and metallic-roughness textures, or with
 * per-vertex COLOR_0 / _ROUGHNESS / _METALLIC), base_color.png / metallic_roughness.png (the textures; not in
 * the vertex domain), env.exr + env.png (the recovered light,
 * equirectangular), report.json (settings, plan, memory, the loss / PSNR curve with times), checkpoint.bin
 * (the solver's state, written atomically every --checkpoint-every steps, at the end and on SIGINT) and
 * contact.png (per training view: photograph | the recovered model rendered | error heat map). */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cjson/cJSON.h>

#include "../common/tool.h"
#include "commands.h"
#include "ltcir/light_fit.h"
#include "ltcir/ltcir.h"
#include "ltcir/plugin_all.h"
#include "ltcir/plugin_file.h"
#include "ltcir/plugin_gltf.h"
#include "tool_args.h"
#include "tool_dataset.h"
#include "tool_images.h"
#include "tool_pixel.h"

#include <math.h>
#include <sys/resource.h>

#define PROG "ltcir invert"
#define CURVE_MAX 100000u

static volatile sig_atomic_t interrupted;
static void on_sigint(int sig)
{
    (void)sig;
    interrupted = 1;
}

typedef struct curve_point {
    uint32_t stage, step;
    double seconds, loss, data_loss, psnr;
} curve_point;

typedef struct run_state {
    curve_point *curve;
    uint32_t n;
    double t0;              /* this invocation's first step */
    uint32_t step0;         /* the job's step then */
    int tty, quiet;
} run_state;

static int on_progress(void *user, const ltc_invert_job_progress *p)
{
    run_state *r = (run_state *)user;
    double t = tool_seconds() - r->t0;
    if (r->n < CURVE_MAX) {
        curve_point *c = &r->curve[r->n++];
        c->stage = p->stage;
        c->step = p->step;
        c->seconds = t;
        c->loss = p->solver.loss;
        c->data_loss = p->solver.data_loss;
        c->psnr = p->solver.psnr;
    }
    if (!r->quiet) {
        uint32_t done = p->step - r->step0;
        double eta = done ? t / done * (double)(p->total_steps - p->step) : 0.0;
        if (r->tty)
            fprintf(stderr, "\rstage %u: step %5u/%u  outer %u  loss %.5g  PSNR %.2f dB  %.0f s, ETA %.0f s   ",
                    (unsigned)p->stage, (unsigned)p->step, (unsigned)p->total_steps, (unsigned)p->solver.outer,
                    p->solver.loss, p->solver.psnr, t, eta);
        else if (p->step % 25u == 0 || p->step == p->total_steps)
            fprintf(stderr, "stage %u step %u/%u outer %u loss %.6g psnr %.3f seconds %.1f\n", (unsigned)p->stage,
                    (unsigned)p->step, (unsigned)p->total_steps, (unsigned)p->solver.outer, p->solver.loss,
                    p->solver.psnr, t);
    }
    return interrupted != 0;
}

static int write_bytes_atomic(const char *path, const void *data, size_t n)
{
    ltc_writer w;
    ltc_error err;
    ltc_error_clear(&err);
    if (ltc_file_writer_open(path, &w, &err) != LTC_OK) {
        fprintf(stderr, PROG ": %s\n", err.message);
        return 1;
    }
    if (ltc_writer_write(&w, data, n, &err) != LTC_OK) {
        w.abort(w.user);
        fprintf(stderr, PROG ": %s\n", err.message);
        return 1;
    }
    if (ltc_writer_commit(&w, &err) != LTC_OK) {
        fprintf(stderr, PROG ": %s\n", err.message);
        return 1;
    }
    return 0;
}

static int save_checkpoint(const ltc_invert_job *job, const char *dir)
{
    char path[4096];
    size_t n = ltc_invert_job_state_bytes(job);
    void *buf = malloc(n);
    ltc_error err;
    int rc;
    ltc_error_clear(&err);
    if (!buf) {
        fprintf(stderr, PROG ": out of memory for the checkpoint\n");
        return 1;
    }
    snprintf(path, sizeof path, "%s/checkpoint.bin", dir);
    rc = ltc_invert_job_state_save(job, buf, n, &err) != LTC_OK ? (fprintf(stderr, PROG ": %s\n", err.message), 1)
                                                               : write_bytes_atomic(path, buf, n);
    free(buf);
    return rc;
}

/* 0 loaded, 1 failed (message printed), -1 no checkpoint file */
static int load_checkpoint(ltc_invert_job *job, const char *dir)
{
    char path[4096];
    struct stat sb;
    FILE *f = NULL;
    int fd;
    long size;
    void *buf;
    ltc_error err;
    int rc = 0;
    snprintf(path, sizeof path, "%s/checkpoint.bin", dir);
    /* opened without blocking (a FIFO would wait for a writer) and without following a link, then checked */
    fd = open(path, O_RDONLY | O_NONBLOCK | O_NOFOLLOW);
    if (fd < 0 && errno == ENOENT)
        return -1;
    if (fd < 0 || fstat(fd, &sb) != 0 || !S_ISREG(sb.st_mode) || fcntl(fd, F_SETFL, 0) != 0 || !(f = fdopen(fd, "rb"))) {
        fprintf(stderr, PROG ": %s: %s; --resume reads only the regular file ltcir wrote\n", tool_esc(path),
                fd < 0 ? strerror(errno) : "not a regular file");
        if (fd >= 0)
            close(fd);
        return 1;
    }
    ltc_error_clear(&err);
    if (fseek(f, 0, SEEK_END) != 0 || (size = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) != 0) {
        fclose(f);
        fprintf(stderr, PROG ": %s: cannot read\n", path);
        return 1;
    }
    buf = malloc((size_t)size + 1u);
    if (!buf || fread(buf, 1, (size_t)size, f) != (size_t)size) {
        fprintf(stderr, PROG ": %s: cannot read\n", path);
        rc = 1;
    } else if (ltc_invert_job_state_load(job, buf, (size_t)size, &err) != LTC_OK) {
        fprintf(stderr, PROG ": %s: %s\n", path, err.message);
        rc = 1;
    }
    free(buf);
    fclose(f);
    return rc;
}

/* DIR/result.glb: the recovered object (sRGB base colour textures; per vertex, the factors viewers show) */
int invert_write_result_glb(const char *dir, const ltc_invert *inv, const ltc_mesh *in, ltc_arena *arena)
{
    char path[4096];
    ltc_mesh m;
    ltc_writer w;
    ltc_error err;
    ltc_error_clear(&err);
    if (ltc_invert_recovered_mesh(inv, in, LTC_INVERT_RESULT_SRGB | LTC_INVERT_RESULT_VIEWER_FACTORS, arena, &m, &err) !=
        LTC_OK) {
        fprintf(stderr, PROG ": the recovered object: %s\n", err.message);
        return 1;
    }
    snprintf(path, sizeof path, "%s/result.glb", dir);
    if (ltc_file_writer_open(path, &w, &err) != LTC_OK || ltc_gltf_write_glb(&m, &w, &err) != LTC_OK) {
        fprintf(stderr, PROG ": %s\n", err.message);
        return 1;
    }
    return 0;
}

static int write_image(const ltc_registry *reg, const char *dir, const char *name, const char *plugin,
                       const ltc_image *img)
{
    char path[4096];
    ltc_asset a;
    ltc_write_options wo;
    ltc_error err;
    ltc_error_clear(&err);
    memset(&a, 0, sizeof a);
    memset(&wo, 0, sizeof wo);
    a.kind = LTC_ASSET_IMAGE;
    a.image = *img;
    wo.version = LTC_PLUGIN_ABI_VERSION;
    wo.pixel_type = LTC_PIXEL_FLOAT;
    snprintf(path, sizeof path, "%s/%s", dir, name);
    if (ltc_write_file(reg, plugin, &a, &wo, path, &err) != LTC_OK) {
        fprintf(stderr, PROG ": %s\n", err.message);
        return 1;
    }
    return 0;
}

/* ---- report.json (cJSON; every field is described in docs/invert.md, "report.json") -------------------------- */

/* the options as the command line has them: every option of the table by its name (--light-budget as
 * "light_budget"), its value as parsed (the default when not given: UINT and REAL as numbers, STRING as a string
 * or null, FLAG as a boolean), and the names given */
static cJSON *json_settings(const tool_opt *opts, size_t n)
{
    cJSON *o = cJSON_CreateObject(), *given = cJSON_CreateArray();
    size_t i;
    for (i = 0; o && given && i < n; i++) {
        char key[64];
        size_t k;
        const tool_opt *t = &opts[i];
        for (k = 0; t->name[k + 2] && k + 1 < sizeof key; k++)
            key[k] = t->name[k + 2] == '-' ? '_' : t->name[k + 2];
        key[k] = '\0';
        switch (t->type) {
        case TOOL_OPT_UINT: cJSON_AddNumberToObject(o, key, (double)*(const unsigned long *)t->dst); break;
        case TOOL_OPT_REAL: { /* a default that came from a float: at float precision (0.1, not 0.10000000149) */
            double v = *(const double *)t->dst;
            char num[32];
            if (!t->given) {
                snprintf(num, sizeof num, "%.7g", v);
                v = strtod(num, NULL);
            }
            cJSON_AddNumberToObject(o, key, v);
            break;
        }
        case TOOL_OPT_FLAG: cJSON_AddBoolToObject(o, key, *(const int *)t->dst); break;
        case TOOL_OPT_STRING:
            if (*(const char *const *)t->dst)
                cJSON_AddStringToObject(o, key, *(const char *const *)t->dst);
            else
                cJSON_AddNullToObject(o, key);
            break;
        default: break;
        }
        if (t->given)
            cJSON_AddItemToArray(given, cJSON_CreateString(key));
    }
    if (o && given)
        cJSON_AddItemToObject(o, "given", given);
    else
        cJSON_Delete(given);
    return o;
}

/* a number or null (JSON has no NaN or infinity) */
static void json_number(cJSON *o, const char *key, double v)
{
    if (v - v == 0.0)
        cJSON_AddNumberToObject(o, key, v);
    else
        cJSON_AddNullToObject(o, key);
}

/* a float as the shortest decimal of 9 significant digits that reads back as it (not the 17 digits of its double:
 * 1.13421941, not 1.1342194080352783) */
static double json_float(float f)
{
    char b[32];
    snprintf(b, sizeof b, "%.9g", (double)f);
    return strtod(b, NULL);
}

static cJSON *json_object(cJSON *parent, const char *key)
{
    cJSON *o = cJSON_CreateObject();
    if (o)
        cJSON_AddItemToObject(parent, key, o);
    return o;
}

/* What the report holds besides the settings. */
typedef struct report_data {
    int argc;
    char **argv;
    const tool_opt *opts;
    size_t nopts;
    const ltc_invert_job_plan *jplan;
    const ltc_invert_job *job;
    const ltc_invert *inv;
    const ltc_invert_plan *plan;
    const ltc_invert_config *cfg;
    unsigned workers;
    uint32_t light_budget;
    size_t arena_bytes;
    uint64_t memory_bound;                 /* --memory (0: none) */
    size_t inversion_bound, store_bytes, frame_bytes, outputs_bytes; /* what --memory was split into */
    double load_seconds, solve_seconds, total_seconds;
    int resumed;
    const char *truth_path, *truth_env_path;
    const ltc_invert_material_error *me; /* NULL without --truth */
    const ltc_invert_light_error *le;    /* NULL without --truth-env */
    const invert_confidence_stats *cs;
    const invert_light_stats *ls;
    const ltc_invert_confidence_error *ce; /* NULL without --truth */
    const curve_point *curve;
    uint32_t curve_n;
} report_data;

static int write_report(tool_outputs *outs, const report_data *r)
{
    cJSON *root = cJSON_CreateObject(), *o, *a;
    const ltc_invert_plan *pl = r->plan;
    const ltc_invert_progress *fin = ltc_invert_get_progress(r->inv);
    ltc_invert_job_refinement jr;
    char path[4096], *text;
    uint32_t i;
    int k, rc;
    if (!root)
        return 1;
    cJSON_AddStringToObject(root, "ltcir_version", ltc_version());
    a = cJSON_AddArrayToObject(root, "command_line");
    cJSON_AddItemToArray(a, cJSON_CreateString("ltcir"));
    for (k = 0; k < r->argc; k++)
        cJSON_AddItemToArray(a, cJSON_CreateString(r->argv[k]));
    cJSON_AddItemToObject(root, "settings", json_settings(r->opts, r->nopts));
    o = json_object(root, "resolved"); /* what the settings came to */
    cJSON_AddStringToObject(o, "material", pl->domain == LTC_INVERT_DOMAIN_TEXTURE ? "texture" : "vertex");
    cJSON_AddNumberToObject(o, "supersample", r->cfg->supersample);
    cJSON_AddNumberToObject(o, "workers", r->workers);
    cJSON_AddNumberToObject(o, "stages", r->jplan->stages);
    cJSON_AddNumberToObject(o, "light_budget", r->jplan->stages == 2u ? r->light_budget : 0);
    cJSON_AddNumberToObject(o, "total_steps", r->jplan->total_steps);
    cJSON_AddNumberToObject(o, "outer_iterations", r->cfg->outer_iterations);
    cJSON_AddNumberToObject(o, "material_steps_per_outer", r->cfg->material_steps);
    cJSON_AddNumberToObject(o, "light_vertices", pl->light_vertices);
    cJSON_AddNumberToObject(o, "light_triangles", pl->light_triangles);
    ltc_invert_job_get_refinement(r->job, &jr);
    if (r->jplan->stages == 2u) {
        cJSON *f = json_object(root, "refinement");
        cJSON_AddNumberToObject(f, "observed_map_texels", jr.observed_texels);
        cJSON_AddNumberToObject(f, "map_texels", jr.map_texels);
        cJSON_AddNumberToObject(f, "start_level", jr.start_level);
        cJSON_AddNumberToObject(f, "bisections", jr.bisections);
        json_number(f, "fit_rms_relative", json_float(jr.fit_rms_relative));
    }
    o = json_object(root, "plan");
    cJSON_AddNumberToObject(o, "views", pl->view_count);
    cJSON_AddNumberToObject(o, "width_pixels", pl->width);
    cJSON_AddNumberToObject(o, "height_pixels", pl->height);
    cJSON_AddNumberToObject(o, "object_points", pl->point_count);
    cJSON_AddNumberToObject(o, "full_points", pl->full_points);
    cJSON_AddNumberToObject(o, "background_pixels", pl->background_count);
    cJSON_AddNumberToObject(o, "masked_pixels", pl->masked_pixels);
    cJSON_AddNumberToObject(o, "masked_out_of_range_pixels", pl->masked_out_of_range);
    json_number(o, "median_radiance", json_float(pl->median));
    cJSON_AddNumberToObject(o, "empty_views", pl->empty_views);
    cJSON_AddNumberToObject(o, "texels", pl->texel_count);
    cJSON_AddNumberToObject(o, "texels_seen", ltc_invert_get_texels_seen(r->inv));
    cJSON_AddBoolToObject(o, "domain_fallback", pl->domain_fallback != 0);
    cJSON_AddNumberToObject(o, "saturated_pixels", pl->clipped_saturated);
    cJSON_AddNumberToObject(o, "black_pixels", pl->clipped_black);
    cJSON_AddNumberToObject(o, "mask_object_only_pixels", pl->mask_object_only);
    cJSON_AddNumberToObject(o, "mask_mesh_only_pixels", pl->mask_mesh_only);
    cJSON_AddBoolToObject(o, "sampled", pl->sampled != 0);
    cJSON_AddNumberToObject(o, "candidate_points", (double)pl->candidate_points);
    cJSON_AddNumberToObject(o, "candidate_background_pixels", (double)pl->candidate_background);
    json_number(o, "point_quota_per_cell", pl->sample_threshold / 256.0);
    json_number(o, "background_quota_per_cell", pl->background_threshold / 256.0);
    cJSON_AddNumberToObject(o, "visibility_bits", pl->visibility_bits);
    o = json_object(root, "memory");
    cJSON_AddNumberToObject(o, "arena_bytes", (double)r->arena_bytes);
    cJSON_AddNumberToObject(o, "arena_peak_bytes", (double)ltc_invert_job_peak_bytes(r->job));
    cJSON_AddNumberToObject(o, "visibility_bytes", (double)pl->visibility_bytes);
    cJSON_AddNumberToObject(o, "bound_bytes", (double)r->memory_bound);
    cJSON_AddNumberToObject(o, "inversion_bound_bytes", (double)r->inversion_bound);
    cJSON_AddNumberToObject(o, "store_bytes", (double)r->store_bytes);
    cJSON_AddNumberToObject(o, "frame_bytes", (double)r->frame_bytes);
    cJSON_AddNumberToObject(o, "outputs_bytes", (double)r->outputs_bytes);
    o = json_object(root, "timings");
    json_number(o, "load_seconds", r->load_seconds);
    json_number(o, "solve_seconds", r->solve_seconds);
    json_number(o, "total_seconds", r->total_seconds);
    cJSON_AddBoolToObject(o, "resumed", r->resumed);
    a = cJSON_AddArrayToObject(root, "exposures"); /* each view's gains (photograph = gain x radiance), solved or given */
    for (i = 0; a && i < pl->view_count; i++) {
        float g[3] = {1.0f, 1.0f, 1.0f};
        cJSON *e = cJSON_CreateArray();
        ltc_invert_get_exposure(r->inv, i, g, NULL);
        for (k = 0; e && k < 3; k++)
            cJSON_AddItemToArray(e, cJSON_CreateNumber(json_float(g[k])));
        cJSON_AddItemToArray(a, e);
    }
    cJSON_AddNumberToObject(root, "exposures_solved", pl->exposure_unknowns);
    o = json_object(root, "final");
    json_number(o, "loss", fin->loss);
    json_number(o, "data_loss", fin->data_loss);
    json_number(o, "training_psnr_db", fin->psnr);
    {
        ltc_invert_choice ch;
        uint32_t c;
        o = json_object(root, "smoothness");
        json_number(o, "texture_smoothness_used", ltc_invert_get_smoothness(r->inv));
        ltc_invert_get_choice(r->inv, &ch);
        cJSON_AddBoolToObject(o, "chosen_by_validation", ch.made != 0);
        if (ch.made) {
            cJSON *cand = cJSON_AddArrayToObject(o, "candidates");
            cJSON_AddNumberToObject(o, "validation_views", ch.validation_views);
            cJSON_AddNumberToObject(o, "validation_points", ch.validation_points);
            cJSON_AddNumberToObject(o, "chosen_index", ch.chosen);
            for (c = 0; cand && c < ch.candidates; c++) {
                cJSON *e = cJSON_CreateObject();
                json_number(e, "texture_smoothness", ch.weight[c]);
                json_number(e, "validation_psnr_db", ch.psnr[c]);
                cJSON_AddItemToArray(cand, e);
            }
        }
    }
    if (r->me) {
        const ltc_invert_material_error *me = r->me;
        double n = me->texels ? (double)me->texels : 1.0;
        cJSON *t, *w, *m;
        o = json_object(root, "material_error");
        cJSON_AddStringToObject(o, "truth", r->truth_path);
        cJSON_AddNumberToObject(o, "texels_seen", me->texels);
        t = json_object(o, "tolerance");
        cJSON_AddNumberToObject(t, "base_color", 0.03);
        cJSON_AddNumberToObject(t, "roughness", 0.08);
        cJSON_AddNumberToObject(t, "metallic", 0.1);
        w = json_object(o, "within_tolerance_fraction");
        cJSON_AddNumberToObject(w, "base_color", me->base_color_within / n);
        cJSON_AddNumberToObject(w, "roughness", me->roughness_within / n);
        cJSON_AddNumberToObject(w, "metallic", me->metallic_within / n);
        m = json_object(o, "mean_abs_error");
        json_number(m, "base_color", me->base_color_mean);
        json_number(m, "roughness", me->roughness_mean);
        json_number(m, "metallic", me->metallic_mean);
    }
    if (r->le) {
        const ltc_invert_light_error *le = r->le;
        cJSON *t;
        o = json_object(root, "light_error");
        cJSON_AddStringToObject(o, "truth_env", r->truth_env_path);
        json_number(o, "seen_solid_angle_fraction", le->seen_fraction);
        cJSON_AddNumberToObject(o, "seen_map_texels", le->seen_texels);
        cJSON_AddNumberToObject(o, "unseen_map_texels", le->unseen_texels);
        t = json_object(o, "chroma_distance");
        json_number(t, "seen", le->chroma_seen);
        json_number(t, "unseen", le->chroma_unseen);
        t = json_object(o, "radiance_ratio");
        json_number(t, "seen", le->radiance_ratio_seen);
        json_number(t, "unseen", le->radiance_ratio_unseen);
    }
    {
        const char *names[3] = {"base_color", "roughness", "metallic"};
        cJSON *m, *h;
        o = json_object(root, "confidence");
        cJSON_AddNumberToObject(o, "texels_seen", r->cs->texels);
        m = json_object(o, "mean");
        h = json_object(o, "at_least_half_fraction");
        for (k = 0; k < 3; k++) {
            json_number(m, names[k], r->cs->mean[k]);
            json_number(h, names[k], r->cs->above_half[k]);
        }
        if (r->ce) {
            cJSON *t = json_object(o, "against_truth");
            cJSON_AddNumberToObject(t, "low_fraction", 0.2);
            cJSON_AddNumberToObject(t, "low_texels", r->ce->low_texels);
            json_number(t, "low_confidence_at_most", r->ce->low_confidence);
            json_number(t, "low_mean_base_color_error", r->ce->low_mean);
            json_number(t, "rest_mean_base_color_error", r->ce->rest_mean);
            json_number(t, "error_ratio", r->ce->rest_mean > 0.0 ? r->ce->low_mean / r->ce->rest_mean : 0.0);
        }
        o = json_object(root, "light_confidence");
        cJSON_AddNumberToObject(o, "vertices", r->ls->vertices);
        cJSON_AddNumberToObject(o, "observed", r->ls->count[LTC_INVERT_LIGHT_OBSERVED]);
        cJSON_AddNumberToObject(o, "through_object", r->ls->count[LTC_INVERT_LIGHT_OBJECT]);
        cJSON_AddNumberToObject(o, "unconstrained", r->ls->count[LTC_INVERT_LIGHT_UNCONSTRAINED]);
    }
    a = cJSON_AddArrayToObject(root, "curve");
    for (i = 0; a && i < r->curve_n; i++) {
        cJSON *c = cJSON_CreateObject();
        if (!c)
            break;
        cJSON_AddNumberToObject(c, "stage", r->curve[i].stage);
        cJSON_AddNumberToObject(c, "step", r->curve[i].step);
        json_number(c, "seconds", r->curve[i].seconds);
        json_number(c, "loss", r->curve[i].loss);
        json_number(c, "data_loss", r->curve[i].data_loss);
        json_number(c, "training_psnr_db", r->curve[i].psnr);
        cJSON_AddItemToArray(a, c);
    }
    text = cJSON_Print(root);
    cJSON_Delete(root);
    if (!text) {
        fprintf(stderr, PROG ": report.json: out of memory\n");
        return 1;
    }
    rc = tool_outputs_path(outs, "report.json", NULL, path, sizeof path) || write_bytes_atomic(path, text, strlen(text));
    cJSON_free(text);
    return rc;
}

/* --memory SIZE: bytes, or a number with a suffix K, M, G or T (powers of 1024; an optional "iB" or "B" after it).
 * 0, or 1 for a malformed size. */
static int parse_memory(const char *s, uint64_t *out)
{
    char *end = NULL;
    double v = strtod(s, &end), m = 1.0;
    if (!end || end == s || !(v > 0.0) || v != v)
        return 1;
    switch (*end) {
    case '\0': break;
    case 'k': case 'K': m = 1024.0; end++; break;
    case 'm': case 'M': m = 1048576.0; end++; break;
    case 'g': case 'G': m = 1073741824.0; end++; break;
    case 't': case 'T': m = 1099511627776.0; end++; break;
    default: return 1;
    }
    if (m > 1.0 && (!strcmp(end, "iB") || !strcmp(end, "B")))
        end += strlen(end);
    if (*end || v * m > 1.8e19 || v * m < 1.0)
        return 1;
    *out = (uint64_t)(v * m);
    return 0;
}

/* The views for the inversion: the dataset's frames read one at a time (tools/common/tool_dataset.h). An HDR frame
 * (no clip flags: EXR) has exposure 1, an LDR one its EXIF exposure, or 0 (unknown) without. */
typedef struct invert_frames {
    tool_dataset *d;
    ltc_frame frame;
} invert_frames;

static ltc_status frames_read(void *user, uint32_t i, ltc_invert_view_data *v, ltc_error *err)
{
    invert_frames *r = (invert_frames *)user;
    ltc_status st = tool_dataset_read(r->d, i, &r->frame, err);
    if (st != LTC_OK)
        return st;
    v->camera = &r->d->ds.frames[i].camera;
    v->image = &r->frame.image;
    v->mask = r->frame.mask.data ? &r->frame.mask : NULL;
    v->clip = r->frame.clip;
    v->exposure = r->frame.clip ? r->frame.exposure : 1.0f;
    return LTC_OK;
}

/* What the outputs take once the solve is done (the job's arena is still held then): the light's maps and previews,
 * the recovered object twice (linear, and as result.glb stores it), the contact sheet's renders and its pixels (with
 * the copy its legend needs and one cell's scratch), bounded before the run. */
static size_t outputs_bytes(uint32_t w, uint32_t h, uint32_t tex, uint32_t triangles, uint32_t shown, size_t recovered,
                            const ltc_render_config *rc, unsigned workers, uint32_t scale)
{
    size_t off = 0, sheet;
    off = ltc_arena_next(off, ltc_image_bytes(256, 128, 4), 0);
    off = ltc_arena_next(off, ltc_light_to_equirect_bytes(triangles, 256, 128, 4), 0);
    off = ltc_arena_next(off, 2u * recovered, 0);
    off = ltc_arena_next(off, ltc_image_bytes(tex, tex, 3), 0);
    off = ltc_arena_next(off, ltc_image_bytes(256, 128, 3), 0);
    off = ltc_arena_next(off, ltc_light_mesh_bytes(triangles), LTC_ARENA_BASE_ALIGN);
    off = ltc_arena_next(off, ltc_light_locator_bytes(triangles), LTC_ARENA_BASE_ALIGN);
    off = ltc_arena_next(off, ltc_image_bytes(w, h, 4), 0);
    off = ltc_arena_next(off, ltc_render_frame_bytes(w, h, triangles, workers, rc), LTC_ARENA_BASE_ALIGN);
    off = ltc_arena_next(off, ltc_image_bytes(tex, tex, 3), 0);   /* confidence.png, confidence_base_color.png */
    off = ltc_arena_next(off, ltc_image_bytes(256, 128, 4), 0);   /* light_confidence.png */
    sheet = (size_t)4u * shown * w * h * scale * scale;         /* pixels: photograph | model | error | confidence */
    return off + sheet * (2u * 3u * sizeof(float) + 4u) + (size_t)w * h * 3u * sizeof(float) + LTC_ARENA_BASE_ALIGN;
}

/* The contact sheet's views: the first 8, fewer when they are large (the sheet at most 4 Mi pixels). */
static uint32_t sheet_views(uint32_t n, uint32_t w, uint32_t h, uint32_t *scale)
{
    uint32_t side = w < h ? w : h, s = (TOOL_SHEET_MIN_CELL + side - 1u) / side, k = n < 8u ? n : 8u;
    while (k > 1u && (double)4u * k * w * h * s * s > 4194304.0)
        k--;
    *scale = s;
    return k;
}

/* what a stage's solver is given, as the plan says */
static void print_stage(const char *name, const ltc_invert_plan *plan, const ltc_invert_config *cfg, unsigned workers,
                        const char *light)
{
    printf("%s: %u light triangles (%s), %u outer iterations x %u %s steps, %u object rows per light step, arena %zu "
           "bytes (visibility %zu)\n",
           name, plan->light_triangles, light, cfg->outer_iterations, cfg->material_steps,
           cfg->optimizer == LTC_INVERT_ADAM ? "Adam" : "Gauss-Newton",
           cfg->light_rows < plan->full_points ? cfg->light_rows : plan->full_points,
           ltc_invert_bytes(plan, cfg, workers), plan->visibility_bytes);
}

/* What ltcir invert holds beside the inversion, and the inversion's part of --memory. */
typedef struct invert_memory_split {
    uint64_t memory;        /* --memory in bytes, 0 without */
    const char *memory_s;   /* as given */
    size_t store, frame, frame_decoding, frame_file, outputs, curve, inversion;
} invert_memory_split;

/* The plan as ltcir invert prints it: what the views gave (points, pixels, what was left out and why), masks,
 * exposures, the memory and the sample it chose, the unknowns, each stage's solver, the arena. */
static void print_plan(const ltc_invert_job_plan *jplan, const ltc_invert_config *cfg, unsigned workers, size_t bytes,
                       const char *mesh_path, const invert_memory_split *m)
{
    const ltc_invert_plan *plan = &jplan->stage[0];
    printf("plan: %u views %ux%u: %u object points (%u full coverage), %u background pixels, %u left out (%u with a "
           "NaN or Inf, %u above 2^20 x the median %.4g, %u saturated, %u black, %u where the mask and the mesh "
           "disagree), %u views see nothing\n",
           plan->view_count, plan->width, plan->height, plan->point_count, plan->full_points, plan->background_count,
           plan->masked_pixels,
           plan->masked_pixels - plan->masked_out_of_range - plan->clipped_saturated - plan->clipped_black -
               plan->mask_object_only - plan->mask_mesh_only,
           plan->masked_out_of_range, (double)plan->median, plan->clipped_saturated, plan->clipped_black,
           plan->mask_object_only + plan->mask_mesh_only, plan->empty_views);
    if (plan->masked_views)
        printf("masks: %u views; %u pixels the mask calls object where the mesh is not (a stand, a misregistration), "
               "%u the mesh covers where the mask does not\n",
               plan->masked_views, plan->mask_object_only, plan->mask_mesh_only);
    if (plan->exposure_unknowns)
        printf("exposure: %u views' exposures are unknowns of the light step (%s)\n", plan->exposure_unknowns,
               cfg->white_balance ? "three gains each: exposure and white balance" : "one gain each");
    if (m->memory) {
        printf("memory: --memory %s = %llu bytes: mesh, scene and cameras %zu + one frame %zu (its decoding %zu, its file "
               "%zu) + outputs %zu + the loss curve %zu + the inversion's bound %zu\n",
               m->memory_s, (unsigned long long)m->memory, m->store, m->frame, m->frame_decoding, m->frame_file,
               m->outputs, m->curve, m->inversion);
        if (plan->sampled)
            printf("sample: %u of %llu object points (%.1f %%), %u of %llu background pixels (%.1f %%): quotas of %.3g "
                   "points per (texel, view) and %.3g pixels per (direction cell, view); every candidate would take %llu "
                   "bytes\n",
                   plan->point_count, (unsigned long long)plan->candidate_points,
                   100.0 * plan->point_count / (double)plan->candidate_points, plan->background_count,
                   (unsigned long long)plan->candidate_background,
                   100.0 * plan->background_count / (double)(plan->candidate_background ? plan->candidate_background : 1u),
                   plan->sample_threshold / 256.0, plan->background_threshold / 256.0,
                   (unsigned long long)plan->unbounded_bytes);
        else
            printf("sample: none, every point and pixel fits (%llu bytes)\n", (unsigned long long)plan->unbounded_bytes);
    }
    if (plan->domain_fallback)
        tool_note(PROG, "%s: its uvs are degenerate (they cover %.3g of the uv square): the material is recovered "
                        "per vertex (--material auto)",
                  mesh_path, (double)plan->uv_area);
    if (plan->domain == LTC_INVERT_DOMAIN_TEXTURE)
        printf("unknowns: light vertices x RGB; material %ux%u texels x 5 (base colour, roughness, metallic)\n",
               cfg->tex_res, cfg->tex_res);
    else
        printf("unknowns: light vertices x RGB; material per mesh vertex: %u vertices x 5 (base colour, roughness, "
               "metallic)\n",
               plan->texel_count);
    print_stage(jplan->stages == 2u ? "stage 1" : "solver", plan, &jplan->stage_config[0], workers, "uniform");
    if (jplan->stages == 2u)
        print_stage("stage 2", &jplan->stage[1], &jplan->stage_config[1], workers, "refined; at most, as the arena");
    printf("shadows %s (%u rays), %u workers, SIMD %s\n", cfg->shadows ? "on" : "off", cfg->shadow_rays, workers,
           ltc_simd_name(ltc_simd_best()));
    printf("arena_bytes %zu (%s)\n", bytes, jplan->stages == 2u ? "a bound: the second stage's light is refined from "
                                                                 "the first's result" : "exact");
}

/* What ltcir invert prints and reports of its result beside the files: the material against --truth, how well
 * the photographs determine the material (confidence, allocated into conf) and the light, and the light against
 * --truth-env. truth / truth_env NULL when not given. 0, or 1 after a message. */
typedef struct invert_assessment {
    ltc_invert_material_error me;      /* with --truth (have_truth) */
    ltc_invert_confidence_error cerr;  /* with --truth (have_conf_error) */
    ltc_invert_light_error le;         /* with --truth-env (have_light_error) */
    invert_confidence_stats cstats;
    invert_light_stats lstats;
    int have_truth, have_conf_error, have_light_error;
} invert_assessment;

static int assess_result(ltc_invert *inv, const ltc_light *final_light, const ltc_mesh *truth, const char *truth_path,
                         const ltc_image *truth_env, const char *truth_env_path, tool_port *tp, invert_confidence *conf,
                         invert_assessment *x)
{
    const ltc_invert_plan *plan = ltc_invert_get_plan(inv);
    ltc_error err;
    memset(x, 0, sizeof *x);
    ltc_error_clear(&err);
    if (truth) {
        if (ltc_invert_compare_material(inv, truth, &x->me, &err) != LTC_OK) {
            fprintf(stderr, PROG ": %s: %s\n", truth_path, err.message);
            return 1;
        }
        x->have_truth = 1;
        printf("material vs %s over %u seen %s: base colour within 0.03 %.1f %% (mean error %.4f), roughness within "
               "0.08 %.1f %% (%.4f), metallic within 0.1 %.1f %% (%.4f)\n",
               truth_path, x->me.texels, plan->domain == LTC_INVERT_DOMAIN_TEXTURE ? "texels" : "vertices",
               100.0 * x->me.base_color_within / (x->me.texels ? x->me.texels : 1), x->me.base_color_mean,
               100.0 * x->me.roughness_within / (x->me.texels ? x->me.texels : 1), x->me.roughness_mean,
               100.0 * x->me.metallic_within / (x->me.texels ? x->me.texels : 1), x->me.metallic_mean);
    }
    { /* how well the photographs determine the material and the light */
        double tc = tool_seconds();
        if (invert_confidence_alloc(inv, conf))
            return 1;
        invert_confidence_summary(inv, conf, &x->cstats);
        invert_light_summary(inv, &x->lstats);
        printf("confidence over %u seen %s (%.1f s): at least 0.5 for base colour %.1f %%, roughness %.1f %%, metallic "
               "%.1f %%; light vertices: %u observed by the backgrounds, %u only through the object, %u unconstrained\n",
               x->cstats.texels, plan->domain == LTC_INVERT_DOMAIN_TEXTURE ? "texels" : "vertices", tool_seconds() - tc,
               100.0 * x->cstats.above_half[0], 100.0 * x->cstats.above_half[1], 100.0 * x->cstats.above_half[2],
               x->lstats.count[LTC_INVERT_LIGHT_OBSERVED], x->lstats.count[LTC_INVERT_LIGHT_OBJECT],
               x->lstats.count[LTC_INVERT_LIGHT_UNCONSTRAINED]);
        if (x->have_truth) {
            tool_arena ca;
            if (tool_arena_init(&ca, 8u * (size_t)plan->texel_count + 2u * LTC_ARENA_BASE_ALIGN))
                return 1;
            if (ltc_invert_compare_confidence(inv, truth, (const float *const *)conf->value, 0.2f, &ca.arena, &x->cerr,
                                              &err) != LTC_OK) {
                fprintf(stderr, PROG ": %s: %s\n", truth_path, err.message);
                tool_arena_free(&ca);
                return 1;
            }
            tool_arena_free(&ca);
            x->have_conf_error = 1;
            printf("confidence vs %s: the %u seen %s of lowest base-colour confidence (up to %.3f) have a mean error "
                   "of %.4f, the other %u %.4f (%.2fx)\n",
                   truth_path, x->cerr.low_texels, plan->domain == LTC_INVERT_DOMAIN_TEXTURE ? "texels" : "vertices",
                   x->cerr.low_confidence, x->cerr.low_mean, x->cerr.texels - x->cerr.low_texels, x->cerr.rest_mean,
                   x->cerr.rest_mean > 0.0 ? x->cerr.low_mean / x->cerr.rest_mean : 0.0);
        }
    }
    if (truth_env) {
        tool_arena la;
        ltc_image rec_env;
        const ltc_image *te = truth_env;
        if (tool_arena_init(&la, ltc_image_bytes(te->width, te->height, 4) +
                                     ltc_light_to_equirect_bytes(final_light->triangle_count, te->width, te->height, 4) +
                                     (size_t)te->width * te->height + 4u * LTC_ARENA_BASE_ALIGN))
            return 1;
        if (ltc_image_alloc(&rec_env, &la.arena, te->width, te->height, 4, &err) != LTC_OK ||
            ltc_light_to_equirect(final_light, 4, &tp->port, &la.arena, &rec_env, &err) != LTC_OK ||
            ltc_invert_compare_light(inv, &rec_env, te, &la.arena, &x->le, &err) != LTC_OK) {
            fprintf(stderr, PROG ": %s: %s\n", truth_env_path, err.message);
            tool_arena_free(&la);
            return 1;
        }
        tool_arena_free(&la);
        x->have_light_error = 1;
        printf("light vs %s: chroma error %.4f where the backgrounds saw it (%.1f %% of the sphere), %.4f where they "
               "did not; radiance ratio %.3f / %.3f\n",
               truth_env_path, x->le.chroma_seen, 100.0 * x->le.seen_fraction, x->le.chroma_unseen, x->le.radiance_ratio_seen,
               x->le.radiance_ratio_unseen);
    }
    return 0;
}

/* What ltcir invert writes once the solve is done (report.json apart): result.glb and env.exr, the previews of
 * the textures and the light, the confidence images and the contact sheet (photograph | the recovered model |
 * error | confidence for the first views), in an arena of its own sized by outputs_bytes. 0, or 1 after a message. */
typedef struct invert_outputs_job {
    tool_outputs *outs;
    const ltc_registry *reg;
    const char *out_dir;
    const ltc_invert *inv;
    ltc_mesh *mesh;       /* the input mesh */
    ltc_scene *scene;     /* its scene: the contact sheet renders the recovered object through it */
    const ltc_mapper *mapper;
    const ltc_light *light; /* the final light */
    tool_port *tp;
    tool_dataset *data;   /* the photographs, read again for the sheet */
    invert_confidence *conf;
    uint32_t shown;       /* views in the contact sheet */
    size_t out_bytes;     /* the outputs' bound (outputs_bytes) */
} invert_outputs_job;

static int write_outputs(const invert_outputs_job *o)
{
    const ltc_invert *inv = o->inv;
    const ltc_invert_plan *plan = ltc_invert_get_plan(inv);
    const ltc_invert_config *cfg = ltc_invert_get_config(inv);
    const ltc_light *final_light = o->light;
    ltc_mesh *mesh = o->mesh;
    ltc_scene *scene = o->scene;
    const ltc_mapper *mapper = o->mapper;
    tool_port *tp = o->tp;
    tool_dataset *data = o->data;
    invert_confidence *conf = o->conf;
    ltc_error err;
    tool_arena outa;
    ltc_image env;
    ltc_mesh rec; /* the recovered object, base colour linear */
    tool_sheet sheet;
    ltc_render_config rcfg;
    ltc_light_mesh soup;
    ltc_light_locator loc;
    ltc_image frame;
    char path[4096];
    uint32_t i;
    size_t out_arena = o->out_bytes;
    memset(&sheet, 0, sizeof sheet);
    {   /* the recovered object's exact bytes, now that the solver is there */
        size_t rec_bytes = ltc_invert_recovered_mesh_bytes(inv, mesh);
        size_t est = 2u * ltc_image_bytes(cfg->tex_res, cfg->tex_res, 4) + (size_t)mesh->vertex_count * 6u * sizeof(float) +
                     ((size_t)1 << 20);
        if (rec_bytes > est) /* beyond the bound the budget counted (a mesh of many primitives or textures) */
            out_arena += 2u * (rec_bytes - est);
    }
    if (tool_arena_init(&outa, out_arena))
        return 1;
    if (ltc_image_alloc(&env, &outa.arena, 256, 128, 4, &err) != LTC_OK ||
        ltc_light_to_equirect(final_light, 4, &tp->port, &outa.arena, &env, &err) != LTC_OK) {
        fprintf(stderr, PROG ": outputs: %s\n", err.message);
        tool_arena_free(&outa);
        return 1;
    }
    if (ltc_invert_recovered_mesh(inv, mesh, 0u, &outa.arena, &rec, &err) != LTC_OK) {
        fprintf(stderr, PROG ": the recovered object: %s\n", err.message);
        tool_arena_free(&outa);
        return 1;
    }
    if (tool_outputs_path(o->outs, "result.glb", NULL, path, sizeof path) ||
        invert_write_result_glb(o->out_dir, inv, mesh, &outa.arena) ||
        write_image(o->reg, o->out_dir, "env.exr", "exr", &env)) {
        tool_arena_free(&outa);
        return 1;
    }
    {
        ltc_image prev;
        if (plan->domain == LTC_INVERT_DOMAIN_TEXTURE) { /* the textures' previews (the vertex domain has none) */
            const ltc_image *base = &rec.textures[0];
            if (ltc_image_alloc(&prev, &outa.arena, base->width, base->height, 3, &err) != LTC_OK) {
                tool_arena_free(&outa);
                return 1;
            }
            for (i = 0; i < base->width * base->height * 3u; i++)
                prev.data[i] = ltc_linear_to_srgb(base->data[i]);
            prev.encoding = LTC_IMAGE_SRGB;
            if (write_image(o->reg, o->out_dir, "base_color.png", "png", &prev) ||
                write_image(o->reg, o->out_dir, "metallic_roughness.png", "png", &rec.textures[1])) {
                tool_arena_free(&outa);
                return 1;
            }
        }
        if (ltc_image_alloc(&prev, &outa.arena, env.width, env.height, 3, &err) != LTC_OK ||
            ltc_image_preview(&env, 1.0f, &prev, &err) != LTC_OK || write_image(o->reg, o->out_dir, "env.png", "png", &prev)) {
            tool_arena_free(&outa);
            return 1;
        }
        /* the confidence beside the material (linear data, as metallic_roughness.png) and the light's */
        if (plan->domain == LTC_INVERT_DOMAIN_TEXTURE) {
            if (ltc_image_alloc(&prev, &outa.arena, cfg->tex_res, cfg->tex_res, 3, &err) != LTC_OK ||
                invert_confidence_image(inv, conf, &prev) || write_image(o->reg, o->out_dir, "confidence.png", "png", &prev) ||
                invert_confidence_base_image(inv, conf, &prev) ||
                write_image(o->reg, o->out_dir, "confidence_base_color.png", "png", &prev)) {
                tool_arena_free(&outa);
                return 1;
            }
        }
        if (ltc_image_alloc(&prev, &outa.arena, env.width, env.height, 4, &err) != LTC_OK ||
            invert_light_class_map(inv, &tp->port, &prev) ||
            write_image(o->reg, o->out_dir, "light_confidence.png", "png", &prev)) {
            tool_arena_free(&outa);
            return 1;
        }
    }
    /* contact sheet: photograph | the recovered model | error | confidence, for the first views */
    ltc_render_config_init(&rcfg);
    rcfg.shadows = cfg->shadows;
    rcfg.shadow_rays = cfg->shadow_rays;
    rcfg.supersample = cfg->supersample;
    if (ltc_light_mesh_alloc(&soup, final_light->triangle_count, final_light->model, &outa.arena, &err) != LTC_OK ||
        ltc_light_to_mesh(final_light, &soup, soup.triangle_count, &err) != LTC_OK ||
        tool_arena_room(&outa, ltc_light_locator_bytes(soup.triangle_count), &err) != LTC_OK ||
        ltc_light_locator_build(&loc, &soup, &outa.arena, &err) != LTC_OK ||
        ltc_image_alloc(&frame, &outa.arena, plan->width, plan->height, 4, &err) != LTC_OK ||
        tool_sheet_init_grid(&sheet, 4, 4u * o->shown, plan->width, plan->height)) {
        fprintf(stderr, PROG ": contact sheet: %s\n", err.message);
        tool_arena_free(&outa);
        return 1;
    }
    {
        size_t fb = ltc_render_frame_bytes(plan->width, plan->height, soup.triangle_count, ltc_port_workers(&tp->port), &rcfg);
        ltc_arena fa;
        if (ltc_arena_split(&outa.arena, fb, &fa) != LTC_OK) {
            fprintf(stderr, PROG ": contact sheet: out of memory\n");
            tool_arena_free(&outa);
            return 1;
        }
        scene->mesh = &rec;
        rcfg.background = NULL;
        for (i = 0; i < o->shown; i++) {
            ltc_frame photo;
            ltc_arena_reset(&fa);
            if (ltc_render_frame(scene, &data->ds.frames[i].camera, mapper, ltc_simd_best(), &soup, &loc, &rcfg,
                                 &tp->port, &fa, &frame, NULL, &err) != LTC_OK ||
                tool_dataset_read(data, i, &photo, &err) != LTC_OK) {
                fprintf(stderr, PROG ": contact sheet: %s\n", tool_esc(err.message));
                scene->mesh = mesh;
                tool_sheet_free(&sheet);
                tool_arena_free(&outa);
                return 1;
            }
            tool_sheet_put(&sheet, 4u * i, &photo.image);
            tool_sheet_put(&sheet, 4u * i + 1u, &frame);
            tool_sheet_put_error(&sheet, 4u * i + 2u, &frame, &photo.image, 0.1f);
            if (invert_confidence_view(scene, &data->ds.frames[i].camera, inv, conf, cfg->supersample, &tp->port,
                                       &frame)) {
                scene->mesh = mesh;
                tool_sheet_free(&sheet);
                tool_arena_free(&outa);
                return 1;
            }
            tool_sheet_put(&sheet, 4u * i + 3u, &frame);
        }
        scene->mesh = mesh;
        if (tool_sheet_write(o->outs, o->reg, &sheet, "contact.png")) {
            tool_sheet_free(&sheet);
            tool_arena_free(&outa);
            return 1;
        }
        tool_sheet_free(&sheet);
    }
    tool_arena_free(&outa);
    return 0;
}

/* ---- the arenas of cmd_invert, from the *_bytes() functions (tools/common/tool.h) ---- */

int cmd_invert(int argc, char **argv)
{
    const char *mesh_path = NULL, *data_path = NULL, *out_dir = NULL, *shadows_s = "on", *truth_path = NULL;
    const char *truth_env_path = NULL;
    ltc_asset truth_env;
    invert_assessment assessed;     /* the result against --truth / --truth-env, its confidence */
    invert_confidence conf;          /* per texel and channel, after the run */
    const char *optimizer_s = "gn", *domain_s = "auto", *pixel_filter_s = "auto", *brdf_s = "gltf";
    const char *memory_s = NULL, *exposure_s = "auto", *wb_s = "fixed", *mesh_up = "y";
    tool_dataset_args da;
    tool_dataset data;
    invert_frames ifr;
    ltc_invert_view_source src;
    uint64_t memory = 0;
    size_t store_bytes = 0, frame_bytes = 0, out_bytes = 0, job_bound = 0, curve_bytes = 0;
    uint32_t shown = 1, sheet_scale = 1;
    unsigned long cell_points, cell_background;
    ltc_asset truth;
    unsigned long stop_after = 0, level = 3, budget = 1280, steps, outer, tex_res, threads = 0, shadow_rays, every = 50, seed, light_rows, box_ss;
    double lr, trust, eps, bgw, lsmooth, tsmooth, tdelta, rprior, mprior, damping;
    double lchroma, lneutral, lunseen, mbinary; /* the priors where the data is silent */
    unsigned long val_every, val_n;              /* the smoothness chosen by held-out views */
    double val_ratio;
    const char *joint_s, *fill_s;
    int quiet = 0, resume = 0, dry = 0, force = 0, rc = 1;
    tool_outputs outs; /* tools/common/tool_outputs.h: --out, the inputs, every output */
    ltc_registry reg;
    ltc_error err;
    ltc_asset mesh;
    ltc_load_options lo;
    tool_arena store, work;
    tool_port tp;
    curve_point *curve = NULL;
    ltc_scene scene;
    ltc_mapper mapper;
    ltc_invert_job_config jcfg;
    ltc_invert_config cfg;
    ltc_invert_job_plan jplan;
    ltc_invert_job *job = NULL;
    ltc_invert *inv;
    const ltc_invert_plan *plan;
    const ltc_light *final_light;
    run_state rs;
    size_t bytes = 0;
    unsigned workers;
    double t_start, t_setup, t_run = 0.0;
    uint32_t f, nv;
    ltc_invert_config_init(&cfg);
    steps = cfg.outer_iterations * cfg.material_steps;
    outer = cfg.outer_iterations;
    tex_res = cfg.tex_res;
    shadow_rays = cfg.shadow_rays;
    box_ss = cfg.supersample;
    light_rows = cfg.light_rows;
    seed = (unsigned long)cfg.seed;
    lr = cfg.learning_rate;
    damping = cfg.damping;
    trust = cfg.trust_radius;
    eps = cfg.loss_epsilon;
    bgw = cfg.background_weight;
    lsmooth = cfg.light_smoothness;
    tsmooth = cfg.texture_smoothness;
    tdelta = cfg.texture_smoothness_delta;
    rprior = cfg.roughness_prior;
    mprior = cfg.metallic_prior;
    lchroma = cfg.light_chroma_smoothness;
    lneutral = cfg.light_neutral;
    lunseen = cfg.light_unseen_smoothness;
    val_every = cfg.validation_every;
    val_n = cfg.validation_candidates;
    val_ratio = cfg.validation_ratio;
    mbinary = cfg.metallic_binary;
    joint_s = cfg.smoothness_joint ? "on" : "off";
    fill_s = cfg.fill_unseen ? "on" : "off";
    cell_points = cfg.cell_points;
    cell_background = cfg.cell_background;
    tool_dataset_args_init(&da);
    memset(&data, 0, sizeof data);
    tool_opt opts[] = {
        TOOL_OPTION("--mesh", "M.glb", TOOL_OPT_STRING, &mesh_path, 0.0, 0.0, 0u, TOOL_OPT_REQUIRED, 0,
                    "the mesh (its geometry and uvs, if any; any material is ignored)"),
        TOOL_OPTION("--data", "transforms.json|MODEL", TOOL_OPT_STRING, &data_path, 0.0, 0.0, 0u, TOOL_OPT_REQUIRED, 0,
                    "the photographs: a NeRF-style transforms JSON or a COLMAP model (.../sparse/0); EXR, PNG or JPEG "
                    "frames, read one at a time"),
        TOOL_DATASET_ROWS(&da),
        TOOL_STRING("--mesh-up", "y|z", &mesh_up,
                    "OBJ / PLY meshes: y = Y up as a glTF; z = Z-up coordinates used as they are (a reconstruction's "
                    "own: with a COLMAP model the mesh then follows its cameras' similarity and world up)"),
        TOOL_OPTION("--memory", "SIZE", TOOL_OPT_STRING, &memory_s, 0.0, 0.0, 0u, TOOL_OPT_NO_DEFAULT, 0,
                    "bound the run's memory: bytes, or with a suffix K, M, G, T (powers of 1024: 512M, 4G); the plan "
                    "keeps the largest stratified sample of points and pixels that fits, and says so (default: no "
                    "bound, every point)"),
        TOOL_UINT("--cell-points", "N", &cell_points, 0, 256,
                  "with --memory: at most N object points per (texel, view) (0: as the memory allows)"),
        TOOL_UINT("--cell-background", "N", &cell_background, 0, 256,
                  "with --memory: at most N background pixels per (direction cell, view) (0: as the memory allows)"),
        TOOL_STRING("--exposure", "auto|given|solve", &exposure_s,
                    "the views' exposures: auto solves those of LDR photographs (PNG, JPEG) without an EXIF exposure, "
                    "the others as given (EXIF's relative exposure, HDR frames 1); given: every view as given (1 "
                    "where unknown); solve: every view's"),
        TOOL_STRING("--white-balance", "fixed|solve", &wb_s,
                    "a solved exposure: one gain (fixed white balance), or three (the white balance too)"),
        TOOL_OPTION("--out", "DIR", TOOL_OPT_STRING, &out_dir, 0.0, 0.0, 0u, TOOL_OPT_REQUIRED, 0,
                    "the output folder, created if missing"),
        TOOL_UINT("--steps", "N", &steps, 1, 1000000, "material steps in all, split over the outer iterations"),
        TOOL_UINT("--outer", "K", &outer, 1, 1000, "outer iterations: light step, tables, material steps"),
        TOOL_OPTION("--light-level", "L", TOOL_OPT_UINT, &level, 0.0, (double)LTC_ICOSPHERE_MAX_SUBDIV, 0u, 0u, 0,
                    "the light: a uniform icosphere of level L (with --light-budget: the first stage's)"),
        TOOL_OPTION("--light-budget", "K", TOOL_OPT_UINT, &budget, 0.0, 1048576.0, 0u, 0u, 0,
                    "two stages: invert on level L, refine the light's topology to K triangles where the first light "
                    "and the backgrounds have edges, invert again (0: the uniform level alone)"),
        TOOL_STRING("--material", "auto|texture|vertex", &domain_s,
                    "where the material lives: textures in the mesh's uv space, or per mesh vertex (auto: textures "
                    "when the mesh has uvs)"),
        TOOL_UINT("--tex-res", "R", &tex_res, 4, 4096, "texture resolution R x R"),
        TOOL_STRING("--shadows", "on|off", &shadows_s, "self-shadowing: the visibility of each light triangle"),
        TOOL_UINT("--shadow-rays", "N", &shadow_rays, 1, 64, "rays per (point, light triangle)"),
        TOOL_STRING("--pixel-filter", "auto|point|box", &pixel_filter_s,
                    "what a pixel of the photographs integrates: the ray through its centre, or a box of S x S rays "
                    "(auto: as the photographs' alpha shows it, a box without alpha)"),
        TOOL_UINT("--supersample", "S", &box_ss, 1, 16, "the box filter's S x S rays per pixel"),
        TOOL_UINT("--light-rows", "N", &light_rows, 1, 16777216, "object points in each light step"),
        TOOL_STRING("--brdf", "gltf|principled", &brdf_s,
                    "the surface model fitted: glTF 2.0 metallic-roughness, or Blender's Principled BSDF v1 as Cycles "
                    "3.x renders it (ltcir/brdf.h; result.glb holds the same parameters either way)"),
        TOOL_STRING("--optimizer", "gn|adam", &optimizer_s,
                    "material steps: damped Gauss-Newton on the lumped diagonal, or Adam"),
        TOOL_REAL("--damping", "X", &damping, 1e-6, 1e6, "Gauss-Newton: the damping, relative to the mean curvature"),
        TOOL_REAL("--learning-rate", "X", &lr, 1e-6, 1.0, "Adam: the step on the [0, 1] material values"),
        TOOL_REAL("--trust-radius", "X", &trust, 1e-3, 0.5, "the first outer iteration's roughness trust radius (halved each)"),
        TOOL_REAL("--loss-epsilon", "X", &eps, 1e-6, 1e3, "the loss weights 1 / (y + eps)^2: eps, times the mean radiance"),
        TOOL_REAL("--background-weight", "X", &bgw, 0.0, 1e6, "weight of the background pixels' term"),
        TOOL_REAL("--light-smoothness", "X", &lsmooth, 0.0, 1e6, "weight of the light's smoothness (squared edge differences)"),
        TOOL_REAL("--texture-smoothness", "X", &tsmooth, 0.0, 1e6, "weight of the material's smoothness"),
        TOOL_REAL("--texture-smoothness-delta", "X", &tdelta, 0.0, 1.0,
                  "the smoothness's Huber threshold: larger differences cost linearly, keeping edges (0: squares)"),
        TOOL_REAL("--roughness-prior", "X", &rprior, 0.0, 1e6, "weight of (roughness - 0.5)^2"),
        TOOL_REAL("--metallic-prior", "X", &mprior, 0.0, 1e6, "weight of the mean metallic"),
        TOOL_REAL("--light-chroma-smoothness", "X", &lchroma, 0.0, 1e6,
                  "weight of the light's chroma smoothness (RGB minus its mean, over the light's edges): the colours "
                  "the backgrounds saw continue into the directions they did not"),
        TOOL_REAL("--light-neutral", "X", &lneutral, 0.0, 1e6,
                  "weight of the pull of the unseen light vertices' chroma toward grey (the object's colours do not "
                  "leak into the environment)"),
        TOOL_REAL("--light-unseen-smoothness", "X", &lunseen, 0.0, 1e6,
                  "weight of the light's smoothness over the edges that reach a vertex no background pixel saw"),
        TOOL_REAL("--metallic-binary", "X", &mbinary, 0.0, 1e6,
                  "weight of the mean m (1 - m): metallic pulled toward 0 or 1 (metals and dielectrics)"),
        TOOL_STRING("--smoothness-joint", "on|off", &joint_s,
                    "the smoothness's Huber penalty on the five channels' joint difference (shared borders), or on each"),
        TOOL_STRING("--fill-unseen", "on|off", &fill_s,
                    "texels no view sees take their seen neighbours' values, or keep the start"),
        TOOL_UINT("--validation-every", "K", &val_every, 0, 64,
                  "choose the texture smoothness by leaving out every K-th training view and predicting it (0: use "
                  "--texture-smoothness as given)"),
        TOOL_UINT("--validation-candidates", "N", &val_n, 1, LTC_INVERT_MAX_CANDIDATES,
                  "the smoothness weights tried: --texture-smoothness x R^(i - (N - 1) / 2)"),
        TOOL_REAL_ABOVE("--validation-ratio", "R", &val_ratio, 1.0, "the ratio R between the weights tried"),
        TOOL_UINT("--checkpoint-every", "N", &every, 1, 1000000, "write checkpoint.bin every N steps"),
        TOOL_UINT("--seed", "S", &seed, 0, 4294967295.0, "the light steps' draw of object points"),
        TOOL_OPTION("--stop-after", "N", TOOL_OPT_UINT, &stop_after, 1.0, 1e9, 0u, TOOL_OPT_NO_DEFAULT, 0,
                    "stop after N more steps (of the checkpointed stage), write the checkpoint and exit; --resume goes on"),
        TOOL_FLAG("--resume", &resume, "continue from DIR/checkpoint.bin (to the same result as an uninterrupted run)"),
        TOOL_FLAG("--dry-run", &dry, "print the plan and the arena bytes, then exit"),
        TOOL_STRING("--truth", "GT.glb", &truth_path,
                    "the same mesh with its true material: report the recovered material's errors (and in report.json)"),
        TOOL_STRING("--truth-env", "E.exr", &truth_env_path,
                    "the environment the photographs were taken under: report the recovered light's chroma and "
                    "radiance errors where the backgrounds saw it and where they did not (and in report.json)"),
        TOOL_THREADS(&threads),
        TOOL_FLAG("--quiet", &quiet, "no progress"),
        TOOL_FLAG("--force", &force, "write into an output folder that holds files ltcir did not write (never over an input)"),
    };
    tool_cmd c = TOOL_CMD(PROG,
                          "Recover a mesh's glTF metallic-roughness material (textures in its UV space, or per vertex "
                          "for a mesh without uvs) and the environment light (a gradation light mesh) from calibrated "
                          "HDR photographs: alternating non-negative least-squares light steps and Gauss-Newton (or "
                          "Adam) material steps on the LTC model. Writes result.glb, env.exr, the textures, their "
                          "confidence (confidence.png, confidence_base_color.png), light_confidence.png, "
                          "report.json, checkpoint.bin and contact.png. Each default is the best measured on the "
                          "Blender sphere_tiles dataset (docs/invert.md); the priors and the held-out choice of the "
                          "smoothness that did not help there are off (0).",
                          opts);
    rc = tool_args_parse(&c, argc, argv);
    if (rc != TOOL_ARGS_RUN)
        return rc;
    rc = 1;
    if (!strcmp(shadows_s, "on"))
        cfg.shadows = 1;
    else if (!strcmp(shadows_s, "off"))
        cfg.shadows = 0;
    else
        return tool_usage_error(&c, "--shadows %s: expected on or off", shadows_s);
    if (strcmp(pixel_filter_s, "auto") && strcmp(pixel_filter_s, "point") && strcmp(pixel_filter_s, "box"))
        return tool_usage_error(&c, "--pixel-filter %s: expected auto, point or box", pixel_filter_s);
    if (ltc_brdf_model_parse(brdf_s) < 0)
        return tool_usage_error(&c, "--brdf %s: expected gltf or principled", brdf_s);
    cfg.brdf = (unsigned)ltc_brdf_model_parse(brdf_s);
    if (budget && budget < 20u)
        return tool_usage_error(&c, "--light-budget %lu: at least 20 triangles (or 0 for the uniform level)", budget);
    if (!strcmp(optimizer_s, "gn"))
        cfg.optimizer = LTC_INVERT_GAUSS_NEWTON;
    else if (!strcmp(optimizer_s, "adam"))
        cfg.optimizer = LTC_INVERT_ADAM;
    else
        return tool_usage_error(&c, "--optimizer %s: expected gn or adam", optimizer_s);
    if (!strcmp(domain_s, "auto"))
        cfg.domain = LTC_INVERT_DOMAIN_AUTO;
    else if (!strcmp(domain_s, "texture"))
        cfg.domain = LTC_INVERT_DOMAIN_TEXTURE;
    else if (!strcmp(domain_s, "vertex"))
        cfg.domain = LTC_INVERT_DOMAIN_VERTEX;
    else
        return tool_usage_error(&c, "--material %s: expected auto, texture or vertex", domain_s);
    if (memory_s && parse_memory(memory_s, &memory))
        return tool_usage_error(&c, "--memory %s: expected bytes, or a number with K, M, G or T (512M, 4G)", memory_s);
    if (!memory && (tool_args_given(&c, "--cell-points") || tool_args_given(&c, "--cell-background")))
        return tool_usage_error(&c, "--cell-points and --cell-background bound a sample: they need --memory");
    if (!strcmp(exposure_s, "auto"))
        cfg.exposure = LTC_INVERT_EXPOSURE_UNKNOWN; /* the frames say which are unknown (frames_read) */
    else if (!strcmp(exposure_s, "given"))
        cfg.exposure = LTC_INVERT_EXPOSURE_GIVEN;
    else if (!strcmp(exposure_s, "solve"))
        cfg.exposure = LTC_INVERT_EXPOSURE_ALL;
    else
        return tool_usage_error(&c, "--exposure %s: expected auto, given or solve", exposure_s);
    if (!strcmp(wb_s, "fixed") || !strcmp(wb_s, "solve"))
        cfg.white_balance = !strcmp(wb_s, "solve");
    else
        return tool_usage_error(&c, "--white-balance %s: expected fixed or solve", wb_s);
    if (strcmp(mesh_up, "y") && strcmp(mesh_up, "z"))
        return tool_usage_error(&c, "--mesh-up %s: expected y or z", mesh_up);
    if (tool_dataset_args_check(&c, &da))
        return 2;
    cfg.damping = (float)damping;
    cfg.outer_iterations = (unsigned)outer;
    {
        if (steps < cfg.outer_iterations)
            return tool_usage_error(&c, "--steps %lu: fewer than the %u outer iterations", steps, cfg.outer_iterations);
        cfg.material_steps = (unsigned)(steps / cfg.outer_iterations);
        if (steps % cfg.outer_iterations)
            tool_note(PROG, "--steps %lu is not a multiple of %u outer iterations: %u steps", steps,
                      cfg.outer_iterations, cfg.material_steps * cfg.outer_iterations);
    }
    cfg.tex_res = (uint32_t)tex_res;
    cfg.shadow_rays = (unsigned)shadow_rays;
    cfg.light_rows = (uint32_t)light_rows;
    cfg.seed = seed;
    cfg.learning_rate = (float)lr;
    cfg.trust_radius = (float)trust;
    cfg.loss_epsilon = (float)eps;
    cfg.background_weight = (float)bgw;
    cfg.light_smoothness = (float)lsmooth;
    cfg.texture_smoothness = (float)tsmooth;
    cfg.texture_smoothness_delta = (float)tdelta;
    cfg.roughness_prior = (float)rprior;
    cfg.metallic_prior = (float)mprior;
    cfg.light_chroma_smoothness = (float)lchroma;
    cfg.light_neutral = (float)lneutral;
    cfg.light_unseen_smoothness = (float)lunseen;
    if (val_every == 1)
        return tool_usage_error(&c, "--validation-every 1 would leave out every view (0, or 2..64)");
    cfg.validation_every = (unsigned)val_every;
    cfg.validation_candidates = (unsigned)val_n;
    cfg.validation_ratio = (float)val_ratio;
    cfg.metallic_binary = (float)mbinary;
    if (strcmp(joint_s, "on") && strcmp(joint_s, "off"))
        return tool_usage_error(&c, "--smoothness-joint %s: expected on or off", joint_s);
    if (strcmp(fill_s, "on") && strcmp(fill_s, "off"))
        return tool_usage_error(&c, "--fill-unseen %s: expected on or off", fill_s);
    cfg.smoothness_joint = !strcmp(joint_s, "on");
    cfg.fill_unseen = !strcmp(fill_s, "on");
    ltc_invert_job_config_init(&jcfg);
    jcfg.solver = cfg;
    jcfg.light_level = (unsigned)level;
    jcfg.light_budget = (uint32_t)budget;
    if (jcfg.first_outer_iterations > cfg.outer_iterations)
        jcfg.first_outer_iterations = cfg.outer_iterations;
    tool_outputs_init(&outs, PROG, force);
    if (!dry && tool_outputs_folder(&outs, out_dir)) {
        tool_outputs_free(&outs);
        return 1;
    }
    memset(&tp, 0, sizeof tp);
    memset(&work, 0, sizeof work);
    memset(&rs, 0, sizeof rs);
    ltc_error_clear(&err);
    t_start = tool_seconds();
    ltc_registry_init(&reg);
    if (ltc_plugins_register_all(&reg, &err) != LTC_OK) {
        fprintf(stderr, PROG ": plugins: %s\n", err.message);
        return 1;
    }
    /* the mesh, the cameras (the frames found, not read) and the truth, in a store as large as they need: tried at
     * 64 MiB, doubled until they fit (within --memory) */
    memset(&mesh, 0, sizeof mesh);
    memset(&truth, 0, sizeof truth);
    memset(&truth_env, 0, sizeof truth_env);
    memset(&conf, 0, sizeof conf);
    memset(&store, 0, sizeof store);
    {
        size_t cap = (size_t)64 << 20;
        for (;;) {
            ltc_status ls;
            if (tool_arena_init(&store, cap))
                goto out;
            memset(&lo, 0, sizeof lo);
            lo.registry = &reg;
            lo.flags = LTC_LOAD_SKIP_TEXTURES | (!strcmp(mesh_up, "z") ? LTC_LOAD_MESH_Z_UP : 0u);
            ltc_error_clear(&err);
            ls = tool_outputs_load(&outs, &reg, mesh_path, &lo, &store.arena, &mesh, &err);
            if (ls == LTC_OK && mesh.kind != LTC_ASSET_MESH) {
                fprintf(stderr, PROG ": %s: not a mesh\n", tool_esc(mesh_path));
                goto out;
            }
            if (ls == LTC_OK && truth_path) { /* checked before any work starts */
                ltc_load_options tlo;
                memset(&tlo, 0, sizeof tlo);
                tlo.registry = &reg;
                ls = tool_outputs_load(&outs, &reg, truth_path, &tlo, &store.arena, &truth, &err);
                if (ls == LTC_OK && truth.kind != LTC_ASSET_MESH) {
                    fprintf(stderr, PROG ": %s: not a mesh\n", tool_esc(truth_path));
                    goto out;
                }
                if (ls != LTC_OK && ls != LTC_ERR_NOMEM) {
                    fprintf(stderr, PROG ": %s: %s\n", tool_esc(truth_path), tool_esc(err.message));
                    goto out;
                }
            } else if (ls != LTC_OK && ls != LTC_ERR_NOMEM) {
                fprintf(stderr, PROG ": %s: %s\n", tool_esc(mesh_path), tool_esc(err.message));
                goto out;
            }
            if (ls == LTC_OK && tool_dataset_load(&data, &outs, &reg, PROG, data_path, &da, 1, &store.arena))
                goto out; /* the cameras take little (a 35 MB images.txt: 50 KiB) */
            if (ls == LTC_OK && (ls = ltc_scene_build(&scene, &mesh.mesh, &store.arena, &err)) != LTC_OK &&
                ls != LTC_ERR_NOMEM) {
                fprintf(stderr, PROG ": %s: %s\n", tool_esc(mesh_path), tool_esc(err.message));
                goto out;
            }
            if (ls == LTC_OK)
                break;
            tool_arena_free(&store);
            if ((memory && cap >= memory) || cap >= ((size_t)1 << 40)) {
                fprintf(stderr, PROG ": the mesh, the cameras and the truth do not fit %zu bytes\n", cap);
                goto out;
            }
            cap *= 2u;
        }
        store_bytes = ltc_arena_high_water(&store.arena);
    }
    if (!strcmp(mesh_up, "z") && !strcmp(data.dopt.format, "colmap") &&
        ltc_mesh_apply_similarity(&mesh.mesh, data.dopt.applied, &err) != LTC_OK) {
        fprintf(stderr, PROG ": %s: %s\n", tool_esc(mesh_path), err.message);
        goto out;
    }
    if (!strcmp(mesh_up, "z") && !strcmp(data.dopt.format, "colmap") &&
        ltc_scene_build(&scene, &mesh.mesh, &store.arena, &err) != LTC_OK) { /* the mesh moved: its hierarchy again */
        fprintf(stderr, PROG ": %s: %s\n", tool_esc(mesh_path), err.message);
        goto out;
    }
    if (truth_env_path) { /* checked before any work starts */
        if (tool_arena_reserve(&store, tool_load_bytes(&reg, truth_env_path, NULL)))
            goto out;
        if (tool_outputs_load(&outs, &reg, truth_env_path, NULL, &store.arena, &truth_env, &err) != LTC_OK ||
            truth_env.kind != LTC_ASSET_IMAGE ||
            (truth_env.image.channels < 3 && ltc_error_set(&err, LTC_ERR_FORMAT, "fewer than 3 channels")) ||
            ltc_equirect_check_shape(&truth_env.image, &err) != LTC_OK) {
            fprintf(stderr, PROG ": %s: %s\n", tool_esc(truth_env_path), err.message[0] ? tool_esc(err.message) : "not an image");
            goto out;
        }
    }
    nv = data.ds.frame_count;
    if (data.ds.width == 0) {
        fprintf(stderr, PROG ": %s: the frames differ in size (the inversion needs one size)\n", tool_esc(data_path));
        goto out;
    }
    if (!dry) { /* every output, before the work: none over an input, none over a file ltcir did not write */
        static const char *const names[] = {"result.glb", "env.exr", "env.png", "base_color.png", "metallic_roughness.png",
                                            "contact.png", "report.json", "checkpoint.bin", "confidence.png",
                                            "confidence_base_color.png", "light_confidence.png"};
        for (f = 0; f < sizeof names / sizeof names[0]; f++)
            if (tool_outputs_claim(&outs, names[f], NULL))
                goto out;
        if (tool_outputs_commit(&outs))
            goto out;
    }
    if (resume) { /* a checkpoint that cannot be read is refused before the work (load_checkpoint checks again) */
        struct stat sb;
        char cp[4096];
        snprintf(cp, sizeof cp, "%s/checkpoint.bin", out_dir);
        if (lstat(cp, &sb) == 0 && !S_ISREG(sb.st_mode)) {
            fprintf(stderr, PROG ": %s: not a regular file; --resume reads only the regular file ltcir wrote\n",
                    tool_esc(cp));
            goto out;
        }
    }
    { /* every frame read once: the largest frame's memory, and the pixel filter from their alpha */
        unsigned ss = 1;
        ltc_alpha_census census;
        memset(&census, 0, sizeof census);
        if (tool_dataset_measure(&data, PROG, &census))
            goto out;
        frame_bytes = data.frame_peak + data.largest_file;
        tool_pixel_filter_census(PROG, pixel_filter_s, (unsigned)box_ss, &census, nv, &ss); /* the mode is checked */
        cfg.supersample = jcfg.solver.supersample = ss;
    }
    curve = (curve_point *)calloc(CURVE_MAX, sizeof *curve);
    curve_bytes = CURVE_MAX * sizeof *curve;
    if (!curve) {
        fprintf(stderr, PROG ": out of memory\n");
        goto out;
    }
    if (ltc_mapper_init_mlp(&mapper, NULL, &err) != LTC_OK || ltc_mapper_set_brdf(&mapper, cfg.brdf, &err) != LTC_OK) {
        fprintf(stderr, PROG ": mapper: %s\n", err.message);
        goto out;
    }
    if (tool_port_start(&tp, tool_threads(PROG, threads)))
        goto out;
    workers = ltc_port_workers(&tp.port);
    rs.curve = curve;
    rs.quiet = quiet;
    rs.tty = isatty(fileno(stderr));
    ifr.d = &data;
    memset(&src, 0, sizeof src);
    src.version = LTC_INVERT_VIEW_SOURCE_VERSION;
    src.view_count = nv;
    src.user = &ifr;
    src.read = frames_read;
    /* the memory: what the tool holds beside the inversion, and the inversion's bound from --memory */
    {
        ltc_render_config orc;
        uint32_t tcap = jcfg.light_budget ? jcfg.light_budget : (uint32_t)ltc_icosphere_triangles(jcfg.light_level);
        size_t rec = (size_t)2u * ltc_image_bytes(cfg.tex_res, cfg.tex_res, 4) +
                     (size_t)mesh.mesh.vertex_count * 6u * sizeof(float) + ((size_t)1 << 20); /* the recovered object */
        ltc_render_config_init(&orc);
        orc.shadows = cfg.shadows;
        orc.shadow_rays = cfg.shadow_rays;
        orc.supersample = cfg.supersample;
        shown = sheet_views(nv, data.ds.width, data.ds.height, &sheet_scale);
        out_bytes = outputs_bytes(data.ds.width, data.ds.height, cfg.tex_res, tcap, shown, rec, &orc, workers, sheet_scale);
        if (memory) {
            size_t held = store_bytes + frame_bytes + out_bytes + curve_bytes;
            if (held >= memory) {
                fprintf(stderr, PROG ": --memory %s: the mesh and cameras (%zu bytes), a frame (%zu) and the outputs "
                                "(%zu) alone take %zu bytes\n",
                        memory_s, store_bytes, frame_bytes, out_bytes, held);
                goto out;
            }
            job_bound = (size_t)memory - held;
            cfg.max_bytes = jcfg.solver.max_bytes = job_bound;
            cfg.cell_points = jcfg.solver.cell_points = (uint32_t)cell_points;
            cfg.cell_background = jcfg.solver.cell_background = (uint32_t)cell_background;
        }
    }
    /* the plan: what the views see, the stages, the memory */
    {
        size_t pb = ltc_invert_job_plan_scratch_bytes(&scene, data.ds.width, data.ds.height, &jcfg, workers);
        if (pb == SIZE_MAX || tool_arena_init(&work, pb + LTC_ARENA_BASE_ALIGN))
            goto out;
        if (memory && pb > job_bound + out_bytes) {
            fprintf(stderr, PROG ": --memory %s: the plan's scratch (%zu bytes: a view's G-buffer) does not fit\n",
                    memory_s, pb);
            goto out;
        }
        if (ltc_invert_job_plan_compute_source(&jplan, &scene, &src, &jcfg, &tp.port, &work.arena, &err) != LTC_OK) {
            fprintf(stderr, PROG ": %s\n", tool_esc(err.message));
            goto out;
        }
        tool_arena_free(&work);
        memset(&work, 0, sizeof work);
    }
    plan = &jplan.stage[0];
    bytes = ltc_invert_job_bytes(&jplan, &jcfg, workers);
    {
        invert_memory_split ms;
        ms.memory = memory;
        ms.memory_s = memory_s;
        ms.store = store_bytes;
        ms.frame = frame_bytes;
        ms.frame_decoding = data.frame_peak;
        ms.frame_file = data.largest_file;
        ms.outputs = out_bytes;
        ms.curve = curve_bytes;
        ms.inversion = job_bound;
        print_plan(&jplan, &cfg, workers, bytes, mesh_path, &ms);
    }
    if (dry)
        goto done_ok;
    if (plan->empty_views)
        tool_note(PROG, "%u views see no object point (their background pixels still count)", plan->empty_views);
    if (plan->masked_pixels)
        tool_note(PROG, "%u pixels are left out (the plan line says why)", plan->masked_pixels);
    if (tool_arena_init(&work, bytes + LTC_ARENA_BASE_ALIGN))
        goto out;
    {
        double t0 = tool_seconds();
        if (ltc_invert_job_init_source(&job, &jplan, &scene, &src, &mapper, ltc_simd_best(), &jcfg, &tp.port, &work.arena,
                                       &err) != LTC_OK) {
            fprintf(stderr, PROG ": %s\n", tool_esc(err.message));
            goto out;
        }
        printf("init_seconds %.3g (G-buffers, visibility, footprints)\n", tool_seconds() - t0);
    }
    if (resume) {
        int r = load_checkpoint(job, out_dir);
        if (r > 0)
            goto out;
        if (r < 0)
            tool_note(PROG, "--resume: no %s/checkpoint.bin, starting from the beginning", out_dir);
        else
            printf("resumed at step %u of %u (stage %u)\n", (unsigned)ltc_invert_job_step(job),
                   (unsigned)jplan.total_steps, (unsigned)ltc_invert_job_stage(job));
    }
    tool_catch_stop_signals(on_sigint);
    t_setup = tool_seconds() - t_start;
    rs.t0 = tool_seconds();
    rs.step0 = ltc_invert_job_step(job);
    {
        uint32_t stop_at = stop_after ? ltc_invert_job_step(job) + (uint32_t)stop_after : UINT32_MAX, stage = 0;
        while (!ltc_invert_job_done(job)) {
            uint32_t until = ltc_invert_job_step(job) + (uint32_t)every;
            if (until > stop_at)
                until = stop_at;
            if (ltc_invert_job_step(job) >= stop_at) {
                if (rs.tty && !quiet)
                    fputc('\n', stderr);
                printf("stopped after step %u (--stop-after): checkpoint written to %s/checkpoint.bin; continue with "
                       "--resume\n",
                       (unsigned)ltc_invert_job_step(job), out_dir);
                rc = 0;
                goto out;
            }
            if (ltc_invert_job_run(job, until, on_progress, &rs, &err) != LTC_OK) {
                if (rs.tty && !quiet)
                    fputc('\n', stderr);
                fprintf(stderr, PROG ": step %u: %s\n", (unsigned)ltc_invert_job_step(job), err.message);
                goto out;
            }
            if (ltc_invert_job_stage(job) != stage) {
                stage = ltc_invert_job_stage(job);
                if (stage == 2u) {
                    ltc_invert_job_refinement jr;
                    ltc_invert_job_get_refinement(job, &jr);
                    if (rs.tty && !quiet)
                        fputc('\n', stderr);
                    printf("light: %u triangles refined from level %u (%u bisections) on stage 1's light and the %u "
                           "map texels the backgrounds saw (of %u); stage 2 arena %zu bytes\n",
                           ltc_invert_job_light(job)->triangle_count, jr.start_level, jr.bisections, jr.observed_texels,
                           jr.map_texels, ltc_invert_bytes(ltc_invert_job_stage_plan(job), &jplan.stage_config[1], workers));
                }
            }
            if (save_checkpoint(job, out_dir))
                goto out;
            if (interrupted) {
                if (rs.tty && !quiet)
                    fputc('\n', stderr);
                fprintf(stderr, PROG ": interrupted at step %u: checkpoint written to %s/checkpoint.bin; continue with "
                                "--resume\n",
                        (unsigned)ltc_invert_job_step(job), out_dir);
                rc = 130;
                goto out;
            }
        }
    }
    if (rs.tty && !quiet)
        fputc('\n', stderr);
    tool_catch_stop_signals(SIG_DFL);
    t_run = tool_seconds() - rs.t0;
    inv = ltc_invert_job_solver(job);
    plan = ltc_invert_job_stage_plan(job);
    final_light = ltc_invert_job_light(job);
    if (!resume && ltc_invert_job_peak_bytes(job) != ltc_invert_job_exact_bytes(job)) {
        fprintf(stderr, PROG ": arena peak %zu, predicted %zu (internal error)\n", ltc_invert_job_peak_bytes(job),
                ltc_invert_job_exact_bytes(job));
        goto out;
    }
    printf("solve_seconds %.4g\nfinal_loss %.6g\nfinal_psnr %.4g\narena_peak %zu\n", t_run,
           ltc_invert_get_progress(inv)->loss, ltc_invert_get_progress(inv)->psnr, ltc_invert_job_peak_bytes(job));
    {
        struct rusage ru;
        if (getrusage(RUSAGE_SELF, &ru) == 0) /* the whole process, with --memory or without */
            printf("peak_rss_bytes %llu\ncpu_seconds %.4g\n", (unsigned long long)ru.ru_maxrss * 1024ull,
                   (double)ru.ru_utime.tv_sec + 1e-6 * (double)ru.ru_utime.tv_usec + (double)ru.ru_stime.tv_sec +
                       1e-6 * (double)ru.ru_stime.tv_usec);
    }
    if (plan->exposure_unknowns) { /* the solved exposures, relative (their geometric mean 1 when all are solved) */
        float gmin[3] = {1e30f, 1e30f, 1e30f}, gmax[3] = {0.0f, 0.0f, 0.0f}, g[3];
        int k;
        for (f = 0; f < nv; f++)
            if (ltc_invert_get_exposure(inv, f, g, NULL) == LTC_OK)
                for (k = 0; k < 3; k++) {
                    gmin[k] = g[k] < gmin[k] ? g[k] : gmin[k];
                    gmax[k] = g[k] > gmax[k] ? g[k] : gmax[k];
                }
        printf("exposures: %u solved; gains %.4g..%.4g (R), %.4g..%.4g (G), %.4g..%.4g (B); each view's in "
               "report.json\n",
               plan->exposure_unknowns, (double)gmin[0], (double)gmax[0], (double)gmin[1], (double)gmax[1],
               (double)gmin[2], (double)gmax[2]);
    }
    if (assess_result(inv, final_light, truth_path ? &truth.mesh : NULL, truth_path,
                      truth_env_path ? &truth_env.image : NULL, truth_env_path, &tp, &conf, &assessed))
        goto out;
    {
        invert_outputs_job oj;
        oj.outs = &outs;
        oj.reg = &reg;
        oj.out_dir = out_dir;
        oj.inv = inv;
        oj.mesh = &mesh.mesh;
        oj.scene = &scene;
        oj.mapper = &mapper;
        oj.light = final_light;
        oj.tp = &tp;
        oj.data = &data;
        oj.conf = &conf;
        oj.shown = shown;
        oj.out_bytes = out_bytes;
        if (write_outputs(&oj))
            goto out;
    }
    {
        report_data r;
        memset(&r, 0, sizeof r);
        r.argc = argc;
        r.argv = argv;
        r.opts = opts;
        r.nopts = sizeof opts / sizeof opts[0];
        r.jplan = &jplan;
        r.job = job;
        r.inv = inv;
        r.plan = plan;
        r.cfg = ltc_invert_get_config(inv);
        r.workers = ltc_port_workers(&tp.port);
        r.light_budget = jcfg.light_budget;
        r.arena_bytes = bytes;
        r.memory_bound = memory;
        r.inversion_bound = job_bound;
        r.store_bytes = store_bytes;
        r.frame_bytes = frame_bytes;
        r.outputs_bytes = out_bytes;
        r.load_seconds = t_setup;
        r.solve_seconds = t_run;
        r.total_seconds = tool_seconds() - t_start;
        r.resumed = resume;
        r.truth_path = truth_path;
        r.truth_env_path = truth_env_path;
        r.me = assessed.have_truth ? &assessed.me : NULL;
        r.le = assessed.have_light_error ? &assessed.le : NULL;
        r.cs = &assessed.cstats;
        r.ls = &assessed.lstats;
        r.ce = assessed.have_conf_error ? &assessed.cerr : NULL;
        r.curve = rs.curve;
        r.curve_n = rs.n;
        if (write_report(&outs, &r))
            goto out;
    }
    printf("wrote result.glb, env.exr, env.png, %slight_confidence.png, contact.png, report.json, checkpoint.bin to %s\n",
           plan->domain == LTC_INVERT_DOMAIN_TEXTURE
               ? "base_color.png, metallic_roughness.png, confidence.png, confidence_base_color.png, "
               : "",
           out_dir);
done_ok:
    rc = 0;
out:
    invert_confidence_free(&conf);
    tool_catch_stop_signals(SIG_DFL);
    tool_port_stop(&tp);
    if (work.block)
        tool_arena_free(&work);
    tool_dataset_free(&data);
    if (store.block)
        tool_arena_free(&store);
    free(curve);
    tool_outputs_free(&outs);
    return rc;
}

/* ltcir relight DIR --env E.exr --cameras T.json --out DIR2 [options]: ltcir render's job on DIR/result.glb */
int cmd_relight(int argc, char **argv)
{
    const char *dir = NULL;
    char mesh[4096];
    int rc;
    render_job job;
    tool_opt opts[] = {
        TOOL_OPTION("--env", "E.exr", TOOL_OPT_STRING, &job.env_path, 0.0, 0.0, 0u, TOOL_OPT_REQUIRED, 0,
                    "the new environment (DIR/env.exr: the recovered light, for novel views)"),
        RENDER_JOB_CAMERAS_ROW(&job),
        TOOL_OPTION("--out", "DIR2", TOOL_OPT_STRING, &job.out_dir, 0.0, 0.0, 0u, TOOL_OPT_REQUIRED, 0,
                    "the output folder, created if missing"),
        TOOL_OPTION("--light-level", "N", TOOL_OPT_UINT, &job.level, 0.0, (double)LTC_ICOSPHERE_MAX_SUBDIV, 0u,
                    TOOL_OPT_NO_DEFAULT, 1, "the light: a uniform icosphere of level N fitted to the environment, instead"),
        RENDER_JOB_LIGHT_ROWS(&job),
        RENDER_JOB_RUN_ROWS(&job),
    };
    tool_cmd c = TOOL_CMD("ltcir relight",
                          "Render the object `ltcir invert` recovered (DIR/result.glb: the mesh and its recovered "
                          "textures) under a new environment from a dataset's cameras, as ltcir render does; with "
                          "--env DIR/env.exr and test cameras, novel views under the recovered light.",
                          opts);
    c.args = "DIR";
    c.min_args = c.max_args = 1;
    c.arg = &dir;
    render_job_init(&job);
    rc = tool_args_parse(&c, argc, argv);
    if (rc != TOOL_ARGS_RUN)
        return rc;
    if (render_job_check(&c, &job))
        return 2;
    snprintf(mesh, sizeof mesh, "%s/result.glb", dir);
    if (access(mesh, R_OK) != 0) {
        fprintf(stderr, "ltcir relight: %s: no result.glb there (run ltcir invert first)\n", dir);
        return 1;
    }
    job.mesh_path = mesh;
    return render_job_run(&job);
}
