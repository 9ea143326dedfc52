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
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "../common/tool.h"
#include "commands.h"
#include "ltcir/light_fit.h"
#include "ltcir/ltcir.h"
#include "ltcir/plugin_all.h"
#include "ltcir/plugin_file.h"
#include "ltcir/plugin_gltf.h"
#include "tool_args.h"
#include "tool_images.h"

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
    double t0, seconds;     /* the stage's start; the stages' solve time so far */
    uint32_t stage;         /* 1 or 2 with --light-budget, else 0 */
    int tty, quiet;
    uint32_t total;
} run_state;

static int on_progress(void *user, const ltc_invert_progress *p)
{
    run_state *r = (run_state *)user;
    double t = r->seconds + (tool_seconds() - r->t0); /* solve time since the first stage's first step */
    if (r->n < CURVE_MAX) {
        curve_point *c = &r->curve[r->n++];
        c->stage = r->stage;
        c->step = p->step;
        c->seconds = t;
        c->loss = p->loss;
        c->data_loss = p->data_loss;
        c->psnr = p->psnr;
    }
    if (!r->quiet) {
        double ts = tool_seconds() - r->t0, eta = p->step ? ts / p->step * (double)(r->total - p->step) : 0.0;
        if (r->tty)
            fprintf(stderr, "\r%sstep %5u/%u  outer %u  loss %.5g  PSNR %.2f dB  %.0f s, ETA %.0f s   ",
                    r->stage == 1 ? "stage 1: " : r->stage == 2 ? "stage 2: " : "", (unsigned)p->step,
                    (unsigned)r->total, (unsigned)p->outer, p->loss, p->psnr, t, eta);
        else if (p->step % 25u == 0 || p->step == r->total)
            fprintf(stderr, "stage %u step %u/%u outer %u loss %.6g psnr %.3f seconds %.1f\n", (unsigned)r->stage,
                    (unsigned)p->step,
                    (unsigned)r->total, (unsigned)p->outer, p->loss, p->psnr, t);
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

static int save_checkpoint(const ltc_invert *inv, const char *dir)
{
    char path[4096];
    size_t n = ltc_invert_state_bytes(inv);
    void *buf = malloc(n);
    ltc_error err;
    int rc;
    ltc_error_clear(&err);
    if (!buf) {
        fprintf(stderr, PROG ": out of memory for the checkpoint\n");
        return 1;
    }
    snprintf(path, sizeof path, "%s/checkpoint.bin", dir);
    rc = ltc_invert_state_save(inv, buf, n, &err) != LTC_OK ? (fprintf(stderr, PROG ": %s\n", err.message), 1)
                                                             : write_bytes_atomic(path, buf, n);
    free(buf);
    return rc;
}

/* 0 loaded, 1 failed (message printed), -1 no checkpoint file */
static int load_checkpoint(ltc_invert *inv, const char *dir)
{
    char path[4096];
    FILE *f;
    long size;
    void *buf;
    ltc_error err;
    int rc = 0;
    snprintf(path, sizeof path, "%s/checkpoint.bin", dir);
    f = fopen(path, "rb");
    if (!f)
        return -1;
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
    } else if (ltc_invert_state_load(inv, buf, (size_t)size, &err) != LTC_OK) {
        fprintf(stderr, PROG ": %s: %s\n", path, err.message);
        rc = 1;
    }
    free(buf);
    fclose(f);
    return rc;
}

/* `in` with one material (glTF's default, from `arena`) on every primitive and neither textures nor per-vertex
 * material: the geometry is shared, the material and the primitives come from `arena`. 0, or 1 when the arena
 * is full (no message). */
static int one_material_copy(const ltc_mesh *in, ltc_arena *arena, ltc_mesh *out)
{
    ltc_material *mat;
    ltc_primitive *prims;
    uint32_t k;
    if (ltc_arena_alloc(arena, sizeof *mat, 0, (void **)&mat) != LTC_OK ||
        ltc_arena_alloc_array(arena, in->primitive_count ? in->primitive_count : 1u, sizeof *prims, 0,
                              (void **)&prims) != LTC_OK)
        return 1;
    ltc_material_default(mat);
    for (k = 0; k < in->primitive_count; k++) {
        prims[k] = in->primitives[k];
        prims[k].material = 0;
        prims[k].has_colors = prims[k].has_roughness_metallic = 0;
    }
    *out = *in;
    out->primitives = prims;
    out->materials = mat;
    out->material_count = 1;
    out->textures = NULL;
    out->texture_count = 0;
    out->colors = NULL; /* whatever material the input carried is replaced */
    out->roughness_metallic = NULL;
    return 0;
}

/* what invert_recovered_mesh takes from its arena (commands.h): one_material_copy's material and primitives,
 * then the two textures or the per-vertex material */
size_t invert_recovered_mesh_bytes(const ltc_invert *inv, const ltc_mesh *in)
{
    size_t parts[3];
    parts[0] = ltc_arena_next(sizeof(ltc_material), (in->primitive_count ? in->primitive_count : 1u) * sizeof(ltc_primitive), 0);
    if (inv->plan.domain == LTC_INVERT_DOMAIN_TEXTURE) {
        parts[1] = 2u * sizeof(ltc_image);
        parts[2] = 2u * ltc_arena_next(ltc_image_bytes(inv->cfg.tex_res, inv->cfg.tex_res, 3), 0, 0);
    } else {
        parts[1] = ltc_mesh_vertex_material_bytes(in->vertex_count);
        parts[2] = 0;
    }
    return tool_parts_bytes(parts, 3);
}

/* the recovered object, for rendering and for result.glb (commands.h) */
int invert_recovered_mesh(const ltc_invert *inv, const ltc_mesh *in, int srgb, ltc_arena *arena, ltc_mesh *out)
{
    ltc_error err;
    ltc_error_clear(&err);
    if (one_material_copy(in, arena, out)) {
        fprintf(stderr, PROG ": the recovered object: out of memory\n");
        return 1;
    }
    if (inv->plan.domain == LTC_INVERT_DOMAIN_TEXTURE) {
        /* texture 0 the base colour, 1 the metallic-roughness, wrapped as the inversion's texels */
        ltc_material *mat = &out->materials[0];
        ltc_image *tex;
        size_t i;
        if (ltc_arena_alloc_array(arena, 2, sizeof *tex, 0, (void **)&tex) != LTC_OK ||
            ltc_image_alloc(&tex[0], arena, inv->cfg.tex_res, inv->cfg.tex_res, 3, &err) != LTC_OK ||
            ltc_image_alloc(&tex[1], arena, inv->cfg.tex_res, inv->cfg.tex_res, 3, &err) != LTC_OK ||
            ltc_invert_textures(inv, &tex[0], &tex[1], &err) != LTC_OK) {
            fprintf(stderr, PROG ": the recovered textures: %s\n", err.message[0] ? err.message : "out of memory");
            return 1;
        }
        if (srgb) {
            for (i = 0; i < 3u * (size_t)tex[0].width * tex[0].height; i++)
                tex[0].data[i] = ltc_linear_to_srgb(tex[0].data[i]);
            tex[0].encoding = LTC_IMAGE_SRGB;
        }
        mat->base_color_texture.image = 0;
        mat->metallic_roughness_texture.image = 1;
        mat->base_color_texture.wrap_s = mat->metallic_roughness_texture.wrap_s = LTC_INVERT_WRAP_S;
        mat->base_color_texture.wrap_t = mat->metallic_roughness_texture.wrap_t = LTC_INVERT_WRAP_T;
        out->textures = tex;
        out->texture_count = 2;
    } else if (ltc_mesh_add_vertex_material(out, arena, &err) != LTC_OK || /* factors of 1: the values are it */
               ltc_invert_vertex_material(inv, out, &err) != LTC_OK) {
        fprintf(stderr, PROG ": the recovered vertex material: %s\n", err.message);
        return 1;
    }
    return 0;
}

int invert_start_from(ltc_invert *inv, const ltc_mesh *rec)
{
    ltc_error err;
    ltc_status st;
    ltc_error_clear(&err);
    if (inv->plan.domain == LTC_INVERT_DOMAIN_TEXTURE)
        st = rec->texture_count >= 2u ? ltc_invert_set_material(inv, &rec->textures[0], &rec->textures[1], &err)
                                      : ltc_error_set(&err, LTC_ERR_INVALID_ARG, "no recovered textures");
    else
        st = ltc_invert_set_vertex_material(inv, rec, &err);
    if (st != LTC_OK) {
        fprintf(stderr, PROG ": the starting material: %s\n", err.message);
        return 1;
    }
    return 0;
}

int invert_write_result_glb(const char *dir, const ltc_invert *inv, const ltc_mesh *in, ltc_arena *arena)
{
    char path[4096];
    ltc_mesh m;
    ltc_writer w;
    ltc_error err;
    ltc_error_clear(&err);
    if (invert_recovered_mesh(inv, in, 1, arena, &m))
        return 1;
    if (m.roughness_metallic) {
        /* viewers that ignore _ROUGHNESS / _METALLIC (Blender's importer, for one) see the factors alone: make
         * them the mean values and the attributes relative to them (factor x attribute = the fitted value, to
         * within a rounding) rather than glTF's default of a fully rough metal */
        double mean[2] = {0.0, 0.0};
        size_t v;
        int k;
        for (v = 0; v < m.vertex_count; v++)
            for (k = 0; k < 2; k++)
                mean[k] += (double)m.roughness_metallic[2u * v + (size_t)k];
        for (k = 0; k < 2; k++) {
            float f = (float)(mean[k] / (double)(m.vertex_count ? m.vertex_count : 1u));
            if (!(f > 0.0f))
                continue; /* every value 0: a factor of 1 keeps them */
            for (v = 0; v < m.vertex_count; v++)
                m.roughness_metallic[2u * v + (size_t)k] /= f;
            if (k == 0)
                m.materials[0].roughness = f;
            else
                m.materials[0].metallic = f;
        }
    }
    snprintf(m.materials[0].name, sizeof m.materials[0].name, "recovered");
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

static void json_string(FILE *f, const char *s)
{
    fputc('"', f);
    for (; *s; s++) {
        if (*s == '"' || *s == '\\')
            fputc('\\', f);
        if ((unsigned char)*s < 0x20)
            fprintf(f, "\\u%04x", (unsigned)(unsigned char)*s);
        else
            fputc(*s, f);
    }
    fputc('"', f);
}

typedef struct stage_ctx {
    const ltc_scene *scene;
    const ltc_invert_view *views;
    uint32_t nv;
    const ltc_mapper *mapper;
    const ltc_port *port;
    const char *out_dir;
    int quiet, dry, resume;
    uint32_t every;
    uint32_t stop_after;     /* 0, or the steps this invocation runs in the checkpointed stage */
} stage_ctx;

/* One inversion: plan, arena, init (from a material when given), --resume, the run with checkpoints (when
 * `checkpoints`). 0 done (or planned, with --dry-run), 1 failed (message printed), 130 interrupted. */
static int run_stage(const stage_ctx *x, const char *name, ltc_light *light, const ltc_invert_config *cfg,
                     const ltc_mesh *start, int checkpoints, tool_arena *work, ltc_invert *inv,
                     ltc_invert_plan *plan, size_t *bytes, run_state *rs)
{
    ltc_error err;
    size_t plan_bytes;
    unsigned workers = ltc_port_workers(x->port);
    double t0;
    ltc_error_clear(&err);
    plan_bytes = ltc_invert_plan_bytes(x->views[0].camera->width, x->views[0].camera->height, light->triangle_count, workers);
    if (tool_arena_init(work, plan_bytes + LTC_ARENA_BASE_ALIGN))
        return 1;
    if (ltc_invert_plan_compute(plan, x->scene, x->views, x->nv, light, cfg, x->port, &work->arena, &err) != LTC_OK) {
        fprintf(stderr, PROG ": %s\n", err.message);
        return 1;
    }
    tool_arena_free(work);
    memset(work, 0, sizeof *work);
    *bytes = ltc_invert_bytes(plan, cfg, workers);
    printf("%s%splan: %u views %ux%u: %u object points (%u full coverage), %u background pixels, %u masked (NaN/Inf), "
           "%u views see nothing\n",
           name, *name ? " " : "", plan->view_count, plan->width, plan->height, plan->point_count, plan->full_points,
           plan->background_count, plan->masked_pixels, plan->empty_views);
    if (plan->domain == LTC_INVERT_DOMAIN_TEXTURE)
        printf("unknowns: light %u vertices x RGB (%u triangles); material %ux%u texels x 5 (base colour, roughness, "
               "metallic)\n",
               plan->light_vertices, plan->light_triangles, cfg->tex_res, cfg->tex_res);
    else
        printf("unknowns: light %u vertices x RGB (%u triangles); material per mesh vertex: %u vertices x 5 (base "
               "colour, roughness, metallic)\n",
               plan->light_vertices, plan->light_triangles, plan->texel_count);
    printf("solver: %u outer iterations x %u %s steps, %u object rows per light step, shadows %s (%u rays), "
           "%u workers, SIMD %s\n",
           cfg->outer_iterations, cfg->material_steps, cfg->optimizer == LTC_INVERT_ADAM ? "Adam" : "Gauss-Newton",
           cfg->light_rows < plan->full_points ? cfg->light_rows : plan->full_points,
           cfg->shadows ? "on" : "off", cfg->shadow_rays, workers, ltc_simd_name(ltc_simd_best()));
    printf("arena_bytes %zu (visibility %zu)\nplan_arena_bytes %zu\n", *bytes, plan->visibility_bytes, plan_bytes);
    if (x->dry)
        return 0;
    if (plan->empty_views)
        tool_note(PROG, "%u views see no object point (their background pixels still count)", plan->empty_views);
    if (plan->masked_pixels)
        tool_note(PROG, "%u pixels with a NaN or Inf are masked", plan->masked_pixels);
    if (tool_arena_init(work, *bytes + LTC_ARENA_BASE_ALIGN))
        return 1;
    t0 = tool_seconds();
    if (ltc_invert_init(inv, plan, x->scene, x->views, x->nv, light, x->mapper, ltc_simd_best(), cfg, x->port, &work->arena,
                        &err) != LTC_OK) {
        fprintf(stderr, PROG ": %s\n", err.message);
        return 1;
    }
    if (start && invert_start_from(inv, start))
        return 1;
    printf("init_seconds %.3g (G-buffers, visibility, footprints)\n", tool_seconds() - t0);
    if (checkpoints && x->resume) {
        int r = load_checkpoint(inv, x->out_dir);
        if (r > 0)
            return 1;
        if (r < 0)
            tool_note(PROG, "--resume: no %s/checkpoint.bin, starting from the beginning", x->out_dir);
        else
            printf("resumed at step %u of %u\n", (unsigned)inv->step, (unsigned)ltc_invert_total_steps(cfg));
    }
    rs->t0 = tool_seconds();
    rs->total = ltc_invert_total_steps(cfg);
    {
        uint32_t stop_at = checkpoints && x->stop_after ? inv->step + x->stop_after : UINT32_MAX;
    while (!ltc_invert_done(inv)) {
        uint32_t until = inv->step + x->every;
        if (until > stop_at)
            until = stop_at;
        if (inv->step >= stop_at) {
            if (rs->tty && !x->quiet)
                fputc('\n', stderr);
            printf("stopped after step %u (--stop-after): checkpoint written to %s/checkpoint.bin; continue with --resume\n",
                   (unsigned)inv->step, x->out_dir);
            return 3;
        }
        if (ltc_invert_run(inv, until, on_progress, rs, &err) != LTC_OK) {
            if (rs->tty && !x->quiet)
                fputc('\n', stderr);
            fprintf(stderr, PROG ": step %u: %s\n", (unsigned)inv->step, err.message);
            return 1;
        }
        if (checkpoints && save_checkpoint(inv, x->out_dir))
            return 1;
        if (interrupted) {
            if (rs->tty && !x->quiet)
                fputc('\n', stderr);
            if (checkpoints)
                fprintf(stderr, PROG ": interrupted at step %u: checkpoint written to %s/checkpoint.bin; continue with --resume\n",
                        (unsigned)inv->step, x->out_dir);
            else
                fprintf(stderr, PROG ": interrupted in %s (no checkpoint: it is rerun with --resume)\n", name);
            return 130;
        }
    }
    }
    if (rs->tty && !x->quiet)
        fputc('\n', stderr);
    rs->seconds += tool_seconds() - rs->t0;
    if (ltc_arena_high_water(&work->arena) != *bytes) {
        fprintf(stderr, PROG ": arena peak %zu, predicted %zu (internal error)\n", ltc_arena_high_water(&work->arena), *bytes);
        return 1;
    }
    return 0;
}

/* ---- the arenas of cmd_invert, from the *_bytes() functions (tools/common/tool.h) ---- */

/* the store's first block: the mesh (textures skipped) and the dataset, each load measured by a first load */
static size_t input_bytes(const ltc_registry *reg, const char *mesh_path, const char *data_path)
{
    ltc_load_options o;
    size_t parts[2];
    memset(&o, 0, sizeof o);
    o.registry = reg;
    o.flags = LTC_LOAD_SKIP_TEXTURES;
    parts[0] = tool_load_bytes(reg, mesh_path, &o);
    o.flags = 0;
    parts[1] = tool_load_bytes(reg, data_path, &o);
    return tool_parts_bytes(parts, 2);
}

/* stage 2's: the two maps, the refined light, stage 1's light drawn into its map, stage 1's recovered object */
static size_t stage2_bytes(const ltc_invert *inv, const ltc_mesh *mesh, const ltc_light *light1, uint32_t vc,
                           uint32_t tc)
{
    size_t parts[5];
    parts[0] = ltc_image_bytes(512, 256, 4);
    parts[1] = ltc_image_bytes(512, 256, 4);
    parts[2] = ltc_light_bytes(vc, tc);
    parts[3] = ltc_light_to_equirect_bytes(light1->triangle_count, 512, 256, 4);
    parts[4] = invert_recovered_mesh_bytes(inv, mesh);
    return tool_parts_bytes(parts, 5);
}

/* the outputs': the recovered light's map and its drawing, the recovered object for the contact sheet and for
 * result.glb, the previews, the light's soup, a frame and its renderer (the soup's locator depends on its
 * geometry: reserved once the soup is there) */
static size_t outputs_bytes(const ltc_invert *inv, const ltc_mesh *mesh, const ltc_light *light,
                            const ltc_invert_config *cfg, unsigned workers)
{
    ltc_render_config rc;
    size_t parts[9];
    ltc_render_config_init(&rc);
    rc.shadows = cfg->shadows;
    rc.shadow_rays = cfg->shadow_rays;
    rc.supersample = cfg->supersample;
    parts[0] = ltc_image_bytes(256, 128, 4);
    parts[1] = ltc_light_to_equirect_bytes(light->triangle_count, 256, 128, 4);
    parts[2] = invert_recovered_mesh_bytes(inv, mesh);
    parts[3] = invert_recovered_mesh_bytes(inv, mesh);
    parts[4] = ltc_image_bytes(inv->cfg.tex_res, inv->cfg.tex_res, 3);
    parts[5] = ltc_image_bytes(256, 128, 3);
    parts[6] = ltc_light_mesh_bytes(light->triangle_count);
    parts[7] = ltc_image_bytes(inv->plan.width, inv->plan.height, 4);
    parts[8] = ltc_render_frame_bytes(inv->plan.width, inv->plan.height, light->triangle_count, workers, &rc);
    return tool_parts_bytes(parts, 9);
}

int cmd_invert(int argc, char **argv)
{
    const char *mesh_path = NULL, *data_path = NULL, *out_dir = NULL, *shadows_s = "on", *truth_path = NULL;
    const char *optimizer_s = "gn", *domain_s = "auto";
    ltc_asset truth;
    ltc_invert_material_error me;
    int have_truth = 0;
    unsigned long stop_after = 0, level = 3, budget = 1280, steps, outer, tex_res, threads = 0, shadow_rays, every = 50, seed, light_rows;
    double lr, trust, eps, bgw, lsmooth, tsmooth, tdelta, rprior, mprior, damping;
    int quiet = 0, resume = 0, dry = 0, rc = 1;
    ltc_registry reg;
    ltc_error err;
    ltc_asset mesh, data;
    ltc_load_options lo;
    tool_arena store, work;
    tool_port tp;
    ltc_light light, light2, *final_light = &light;
    stage_ctx x;
    curve_point *curve = NULL;
    ltc_scene scene;
    ltc_mapper mapper;
    ltc_invert_config cfg;
    ltc_invert_plan plan;
    ltc_invert inv;
    ltc_invert_view *views = NULL;
    run_state rs;
    size_t bytes = 0;
    double t_start, t_setup, t_run = 0.0;
    uint32_t f, nv, V, T;
    ltc_invert_config_init(&cfg);
    steps = cfg.outer_iterations * cfg.material_steps;
    outer = cfg.outer_iterations;
    tex_res = cfg.tex_res;
    shadow_rays = cfg.shadow_rays;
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
    tool_opt opts[] = {
        TOOL_OPTION("--mesh", "M.glb", TOOL_OPT_STRING, &mesh_path, 0.0, 0.0, 0u, TOOL_OPT_REQUIRED, 0,
                    "the mesh (its geometry and uvs, if any; any material is ignored)"),
        TOOL_OPTION("--data", "transforms.json", TOOL_OPT_STRING, &data_path, 0.0, 0.0, 0u, TOOL_OPT_REQUIRED, 0,
                    "the photographs: a NeRF-style dataset of RGBA float EXR frames"),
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
        TOOL_UINT("--light-rows", "N", &light_rows, 1, 16777216, "object points in each light step"),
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
        TOOL_UINT("--checkpoint-every", "N", &every, 1, 1000000, "write checkpoint.bin every N steps"),
        TOOL_UINT("--seed", "S", &seed, 0, 4294967295.0, "the light steps' draw of object points"),
        TOOL_OPTION("--stop-after", "N", TOOL_OPT_UINT, &stop_after, 1.0, 1e9, 0u, TOOL_OPT_NO_DEFAULT, 0,
                    "stop after N more steps (of the checkpointed stage), write the checkpoint and exit; --resume goes on"),
        TOOL_FLAG("--resume", &resume, "continue from DIR/checkpoint.bin (to the same result as an uninterrupted run)"),
        TOOL_FLAG("--dry-run", &dry, "print the plan and the arena bytes, then exit"),
        TOOL_STRING("--truth", "GT.glb", &truth_path,
                    "the same mesh with its true material: report the recovered material's errors (and in report.json)"),
        TOOL_THREADS(&threads),
        TOOL_FLAG("--quiet", &quiet, "no progress"),
    };
    tool_cmd c = TOOL_CMD(PROG,
                          "Recover a mesh's glTF metallic-roughness material (textures in its UV space, or per vertex "
                          "for a mesh without uvs) and the environment light (a gradation light mesh) from calibrated "
                          "HDR photographs: alternating non-negative least-squares light steps and Gauss-Newton (or "
                          "Adam) material steps on the LTC model. Writes result.glb, env.exr, the textures, "
                          "report.json, checkpoint.bin and contact.png.",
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
    if (!dry && tool_out_dir(PROG, out_dir))
        return 1;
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
    if (tool_arena_init(&store, input_bytes(&reg, mesh_path, data_path)))
        return 1;
    memset(&mesh, 0, sizeof mesh);
    memset(&data, 0, sizeof data);
    memset(&truth, 0, sizeof truth);
    memset(&lo, 0, sizeof lo);
    lo.registry = &reg;
    lo.flags = LTC_LOAD_SKIP_TEXTURES;
    if (ltc_load_file(&reg, mesh_path, &lo, &store.arena, &mesh, &err) != LTC_OK || mesh.kind != LTC_ASSET_MESH) {
        fprintf(stderr, PROG ": %s: %s\n", mesh_path, err.message[0] ? err.message : "not a mesh");
        goto out;
    }
    lo.flags = 0;
    if (ltc_load_file(&reg, data_path, &lo, &store.arena, &data, &err) != LTC_OK || data.kind != LTC_ASSET_DATASET) {
        fprintf(stderr, PROG ": %s: %s\n", data_path, err.message[0] ? err.message : "not a dataset");
        goto out;
    }
    nv = data.dataset.frame_count;
    if (nv == 0) {
        fprintf(stderr, PROG ": %s: no frames\n", data_path);
        goto out;
    }
    views = (ltc_invert_view *)calloc(nv, sizeof *views);
    curve = (curve_point *)calloc(CURVE_MAX, sizeof *curve);
    if (!views || !curve) {
        fprintf(stderr, PROG ": out of memory\n");
        goto out;
    }
    for (f = 0; f < nv; f++) {
        views[f].camera = &data.dataset.frames[f].camera;
        views[f].image = &data.dataset.frames[f].image;
    }
    V = (uint32_t)ltc_icosphere_vertices((unsigned)level);
    T = (uint32_t)ltc_icosphere_triangles((unsigned)level);
    if (tool_arena_reserve(&store, tool_parts_bytes((size_t[]){ltc_light_bytes(V, T), ltc_scene_bytes(&mesh.mesh)}, 2)))
        goto out;
    if (ltc_light_alloc(&light, V, T, LTC_GRADATION_DEFAULT, &store.arena, &err) != LTC_OK ||
        ltc_light_set_icosphere(&light, (unsigned)level, &err) != LTC_OK) {
        fprintf(stderr, PROG ": light: %s\n", err.message);
        goto out;
    }
    if (ltc_scene_build(&scene, &mesh.mesh, &store.arena, &err) != LTC_OK) {
        fprintf(stderr, PROG ": %s: %s\n", mesh_path, err.message);
        goto out;
    }
    if (ltc_mapper_init_mlp(&mapper, NULL, &err) != LTC_OK) {
        fprintf(stderr, PROG ": mapper: %s\n", err.message);
        goto out;
    }
    if (tool_port_start(&tp, tool_threads(PROG, threads)))
        goto out;
    memset(&x, 0, sizeof x);
    x.scene = &scene;
    x.views = views;
    x.nv = nv;
    x.mapper = &mapper;
    x.port = &tp.port;
    x.out_dir = out_dir;
    x.quiet = quiet;
    x.dry = dry;
    x.resume = resume;
    x.every = (uint32_t)every;
    x.stop_after = (uint32_t)stop_after;
    rs.curve = curve;
    rs.quiet = quiet;
    rs.tty = isatty(fileno(stderr));
    signal(SIGINT, on_sigint);
    t_setup = tool_seconds() - t_start;
    if (budget) {
        /* stage 1: a coarse inversion on the uniform level; its light and the background pixels give the map the
         * edge-aware refinement fits; stage 2 inverts on the refined topology from stage 1's material */
        ltc_invert_config c1 = cfg;
        ltc_light_refine_options ro;
        ltc_light_refine_stats rst;
        ltc_image lmap, omap;
        ltc_mesh rec1;
        uint32_t vc, tc, seen;
        size_t bytes1;
        c1.outer_iterations = cfg.outer_iterations > 2u ? 2u : cfg.outer_iterations;
        printf("stage 1: level %lu, %u outer iterations x %u steps\n", level, c1.outer_iterations, c1.material_steps);
        rs.stage = 1;
        rc = run_stage(&x, "stage 1", &light, &c1, NULL, 0, &work, &inv, &plan, &bytes1, &rs);
        if (rc)
            goto out;
        if (dry) {
            printf("stage 2: %lu light triangles refined from stage 1's light: its arena is known once the topology is "
                   "(about %zu bytes)\n",
                   budget, bytes1 / light.triangle_count * (size_t)budget);
            goto out;
        }
        ltc_light_refine_capacity((uint32_t)budget, &vc, &tc);
        if (tool_arena_room(&store, stage2_bytes(&inv, &mesh.mesh, &light, vc, tc), &err) != LTC_OK ||
            ltc_image_alloc(&lmap, &store.arena, 512, 256, 4, &err) != LTC_OK ||
            ltc_image_alloc(&omap, &store.arena, 512, 256, 4, &err) != LTC_OK ||
            ltc_light_alloc(&light2, vc, tc, light.model, &store.arena, &err) != LTC_OK ||
            ltc_light_to_equirect(&light, 4, &tp.port, &store.arena, &lmap, &err) != LTC_OK ||
            ltc_invert_observed_map(&inv, &lmap, &omap, &seen, &err) != LTC_OK) {
            fprintf(stderr, PROG ": stage 1's light: %s\n", err.message);
            rc = 1;
            goto out;
        }
        if (invert_recovered_mesh(&inv, &mesh.mesh, 0, &store.arena, &rec1)) {
            rc = 1;
            goto out;
        }
        tool_arena_free(&work);
        memset(&work, 0, sizeof work);
        ltc_light_refine_options_init(&ro);
        {
            tool_arena fa;
            size_t fb = ltc_light_refine_bytes(omap.width, omap.height, ro.fit.subsamples, (uint32_t)budget);
            if (fb == SIZE_MAX || tool_arena_init(&fa, fb + LTC_ARENA_BASE_ALIGN)) {
                rc = 1;
                goto out;
            }
            if (ltc_light_fit_adaptive(&light2, &omap, (uint32_t)budget, &ro, &tp.port, &fa.arena, NULL, &rst, &err) != LTC_OK) {
                tool_arena_free(&fa);
                fprintf(stderr, PROG ": refining the light: %s\n", err.message);
                rc = 1;
                goto out;
            }
            tool_arena_free(&fa);
        }
        printf("light: %u triangles refined from level %u (%u bisections) on stage 1's light and the %u map texels the "
               "backgrounds saw (of %u)\n",
               light2.triangle_count, rst.start_level, rst.bisections, seen, omap.width * omap.height);
        printf("stage 2: %u light triangles, %u outer iterations x %u steps\n", light2.triangle_count,
               cfg.outer_iterations, cfg.material_steps);
        final_light = &light2;
        rs.stage = 2;
        rc = run_stage(&x, "stage 2", &light2, &cfg, &rec1, 1, &work, &inv, &plan, &bytes, &rs);
    } else
        rc = run_stage(&x, "", &light, &cfg, NULL, 1, &work, &inv, &plan, &bytes, &rs);
    if (rc == 3) { /* --stop-after: the checkpoint is written, the outputs come with the last invocation */
        rc = 0;
        goto out;
    }
    if (rc || dry)
        goto out;
    rc = 1;
    signal(SIGINT, SIG_DFL);
    t_run = rs.seconds;
    printf("solve_seconds %.4g\nfinal_loss %.6g\nfinal_psnr %.4g\narena_peak %zu\n", t_run, inv.last.loss, inv.last.psnr,
           ltc_arena_high_water(&work.arena));
    V = final_light->vertex_count;
    T = final_light->triangle_count;
    if (truth_path) {
        ltc_load_options tlo;
        memset(&tlo, 0, sizeof tlo);
        tlo.registry = &reg;
        if (tool_arena_reserve(&store, tool_load_bytes(&reg, truth_path, &tlo)))
            goto out;
        if (ltc_load_file(&reg, truth_path, &tlo, &store.arena, &truth, &err) != LTC_OK || truth.kind != LTC_ASSET_MESH ||
            ltc_invert_compare_material(&inv, &truth.mesh, &me, &err) != LTC_OK) {
            fprintf(stderr, PROG ": %s: %s\n", truth_path, err.message[0] ? err.message : "not a mesh");
            goto out;
        }
        have_truth = 1;
        printf("material vs %s over %u seen %s: base colour within 0.03 %.1f %% (mean error %.4f), roughness within "
               "0.08 %.1f %% (%.4f), metallic within 0.1 %.1f %% (%.4f)\n",
               truth_path, me.texels, plan.domain == LTC_INVERT_DOMAIN_TEXTURE ? "texels" : "vertices", 100.0 * me.base_color_within / (me.texels ? me.texels : 1), me.base_color_mean,
               100.0 * me.roughness_within / (me.texels ? me.texels : 1), me.roughness_mean,
               100.0 * me.metallic_within / (me.texels ? me.texels : 1), me.metallic_mean);
    }
    {
        /* the outputs */
        tool_arena outa;
        ltc_image env;
        ltc_mesh rec; /* the recovered object, base colour linear */
        tool_sheet sheet;
        ltc_render_config rcfg;
        ltc_light_mesh soup;
        ltc_light_locator loc;
        ltc_image frame;
        char path[4096];
        FILE *jf;
        uint32_t i, shown = nv < 8u ? nv : 8u;
        memset(&sheet, 0, sizeof sheet);
        if (tool_arena_init(&outa, outputs_bytes(&inv, &mesh.mesh, final_light, &cfg, ltc_port_workers(&tp.port))))
            goto out;
        if (ltc_image_alloc(&env, &outa.arena, 256, 128, 4, &err) != LTC_OK ||
            ltc_light_to_equirect(final_light, 4, &tp.port, &outa.arena, &env, &err) != LTC_OK) {
            fprintf(stderr, PROG ": outputs: %s\n", err.message);
            tool_arena_free(&outa);
            goto out;
        }
        if (invert_recovered_mesh(&inv, &mesh.mesh, 0, &outa.arena, &rec) ||
            invert_write_result_glb(out_dir, &inv, &mesh.mesh, &outa.arena) ||
            write_image(&reg, out_dir, "env.exr", "exr", &env)) {
            tool_arena_free(&outa);
            goto out;
        }
        {
            ltc_image prev;
            if (plan.domain == LTC_INVERT_DOMAIN_TEXTURE) { /* the textures' previews (the vertex domain has none) */
                const ltc_image *base = &rec.textures[0];
                if (ltc_image_alloc(&prev, &outa.arena, base->width, base->height, 3, &err) != LTC_OK) {
                    tool_arena_free(&outa);
                    goto out;
                }
                for (i = 0; i < base->width * base->height * 3u; i++)
                    prev.data[i] = ltc_linear_to_srgb(base->data[i]);
                prev.encoding = LTC_IMAGE_SRGB;
                if (write_image(&reg, out_dir, "base_color.png", "png", &prev) ||
                    write_image(&reg, out_dir, "metallic_roughness.png", "png", &rec.textures[1])) {
                    tool_arena_free(&outa);
                    goto out;
                }
            }
            if (ltc_image_alloc(&prev, &outa.arena, env.width, env.height, 3, &err) != LTC_OK ||
                ltc_image_preview(&env, 1.0f, &prev, &err) != LTC_OK || write_image(&reg, out_dir, "env.png", "png", &prev)) {
                tool_arena_free(&outa);
                goto out;
            }
        }
        /* contact sheet: photograph | the recovered model | error, for the first views */
        ltc_render_config_init(&rcfg);
        rcfg.shadows = cfg.shadows;
        rcfg.shadow_rays = cfg.shadow_rays;
        rcfg.supersample = cfg.supersample;
        if (ltc_light_mesh_alloc(&soup, final_light->triangle_count, final_light->model, &outa.arena, &err) != LTC_OK ||
            ltc_light_to_mesh(final_light, &soup, soup.triangle_count, &err) != LTC_OK ||
            tool_arena_room(&outa, ltc_light_locator_bytes(&soup), &err) != LTC_OK ||
            ltc_light_locator_build(&loc, &soup, &outa.arena, &err) != LTC_OK ||
            ltc_image_alloc(&frame, &outa.arena, plan.width, plan.height, 4, &err) != LTC_OK ||
            tool_sheet_init_grid(&sheet, 3, 3u * shown, plan.width, plan.height)) {
            fprintf(stderr, PROG ": contact sheet: %s\n", err.message);
            tool_arena_free(&outa);
            goto out;
        }
        {
            size_t fb = ltc_render_frame_bytes(plan.width, plan.height, soup.triangle_count, ltc_port_workers(&tp.port), &rcfg);
            ltc_arena fa;
            if (ltc_arena_split(&outa.arena, fb, &fa) != LTC_OK) {
                fprintf(stderr, PROG ": contact sheet: out of memory\n");
                tool_arena_free(&outa);
                goto out;
            }
            scene.mesh = &rec;
            rcfg.background = NULL;
            for (i = 0; i < shown; i++) {
                ltc_arena_reset(&fa);
                if (ltc_render_frame(&scene, views[i].camera, &mapper, ltc_simd_best(), &soup, &loc, &rcfg, &tp.port, &fa,
                                     &frame, NULL, &err) != LTC_OK) {
                    fprintf(stderr, PROG ": contact sheet: %s\n", err.message);
                    scene.mesh = &mesh.mesh;
                    tool_sheet_free(&sheet);
                    tool_arena_free(&outa);
                    goto out;
                }
                tool_sheet_put(&sheet, 3u * i, views[i].image);
                tool_sheet_put(&sheet, 3u * i + 1u, &frame);
                tool_sheet_put_error(&sheet, 3u * i + 2u, &frame, views[i].image, 0.1f);
            }
            scene.mesh = &mesh.mesh;
            snprintf(path, sizeof path, "%s/contact.png", out_dir);
            if (tool_sheet_write(PROG, &reg, &sheet, path)) {
                tool_sheet_free(&sheet);
                tool_arena_free(&outa);
                goto out;
            }
            tool_sheet_free(&sheet);
        }
        tool_arena_free(&outa);
        /* report.json */
        snprintf(path, sizeof path, "%s/report.json.tmp", out_dir); /* written whole, then renamed into place */
        jf = fopen(path, "w");
        if (!jf) {
            fprintf(stderr, PROG ": %s: cannot write\n", path);
            goto out;
        }
        fprintf(jf, "{\n  \"mesh\": ");
        json_string(jf, mesh_path);
        fprintf(jf, ",\n  \"data\": ");
        json_string(jf, data_path);
        fprintf(jf, ",\n  \"settings\": {\"material\": \"%s\", \"tex_res\": %u, \"light_level\": %lu, \"light_vertices\": %u, \"light_triangles\": %u, "
                    "\"outer_iterations\": %u, \"material_steps\": %u, \"light_rows\": %u, \"shadows\": %u, \"shadow_rays\": %u, "
                    "\"supersample\": %u, \"optimizer\": \"%s\", \"damping\": %g, \"learning_rate\": %g, \"trust_radius\": %g, \"loss_epsilon\": %g, "
                    "\"background_weight\": %g, \"light_smoothness\": %g, \"texture_smoothness\": %g, \"texture_smoothness_delta\": %g, \"roughness_prior\": %g, "
                    "\"metallic_prior\": %g, \"seed\": %lu, \"workers\": %u},\n",
                plan.domain == LTC_INVERT_DOMAIN_TEXTURE ? "texture" : "vertex", cfg.tex_res, level, plan.light_vertices,
                plan.light_triangles, cfg.outer_iterations, cfg.material_steps,
                cfg.light_rows, cfg.shadows, cfg.shadow_rays, cfg.supersample, optimizer_s, (double)cfg.damping,
                (double)cfg.learning_rate,
                (double)cfg.trust_radius, (double)cfg.loss_epsilon, (double)cfg.background_weight,
                (double)cfg.light_smoothness, (double)cfg.texture_smoothness, (double)cfg.texture_smoothness_delta,
                (double)cfg.roughness_prior,
                (double)cfg.metallic_prior, seed, ltc_port_workers(&tp.port));
        fprintf(jf, "  \"plan\": {\"views\": %u, \"width\": %u, \"height\": %u, \"object_points\": %u, \"full_points\": %u, "
                    "\"background_pixels\": %u, \"masked_pixels\": %u, \"empty_views\": %u, \"texels_seen\": %u},\n",
                plan.view_count, plan.width, plan.height, plan.point_count, plan.full_points, plan.background_count,
                plan.masked_pixels, plan.empty_views, inv.texels_seen);
        fprintf(jf, "  \"memory\": {\"arena_bytes\": %zu, \"arena_peak\": %zu, \"visibility_bytes\": %zu},\n", bytes,
                ltc_arena_high_water(&work.arena), plan.visibility_bytes);
        fprintf(jf, "  \"timings\": {\"load_seconds\": %.4g, \"solve_seconds\": %.4g, \"total_seconds\": %.4g%s},\n",
                t_setup, t_run, tool_seconds() - t_start, resume ? ", \"resumed\": true" : "");
        if (have_truth)
            fprintf(jf, "  \"material_error\": {\"truth\": \"%s\", \"texels\": %u, \"base_color_within_0.03\": %.6g, "
                        "\"roughness_within_0.08\": %.6g, \"metallic_within_0.1\": %.6g, \"base_color_mean\": %.6g, "
                        "\"roughness_mean\": %.6g, \"metallic_mean\": %.6g},\n",
                    truth_path, me.texels, (double)me.base_color_within / (me.texels ? me.texels : 1),
                    (double)me.roughness_within / (me.texels ? me.texels : 1),
                    (double)me.metallic_within / (me.texels ? me.texels : 1), me.base_color_mean, me.roughness_mean,
                    me.metallic_mean);
        fprintf(jf, "  \"final\": {\"loss\": %.9g, \"data_loss\": %.9g, \"psnr\": %.6g},\n", inv.last.loss, inv.last.data_loss,
                inv.last.psnr);
        fprintf(jf, "  \"curve\": [");
        for (i = 0; i < rs.n; i++)
            fprintf(jf, "%s\n    {\"stage\": %u, \"step\": %u, \"seconds\": %.4g, \"loss\": %.9g, \"data_loss\": %.9g, "
                        "\"psnr\": %.5g}",
                    i ? "," : "", (unsigned)rs.curve[i].stage, (unsigned)rs.curve[i].step, rs.curve[i].seconds,
                    rs.curve[i].loss, rs.curve[i].data_loss, rs.curve[i].psnr);
        fprintf(jf, "\n  ]\n}\n");
        if (ferror(jf) | fclose(jf)) {
            fprintf(stderr, PROG ": %s: cannot write\n", path);
            remove(path);
            goto out;
        }
        {
            char final_path[4096];
            snprintf(final_path, sizeof final_path, "%s/report.json", out_dir);
            if (rename(path, final_path) != 0) {
                fprintf(stderr, PROG ": %s: cannot rename into place\n", final_path);
                remove(path);
                goto out;
            }
        }
    }
    printf("wrote result.glb, env.exr, env.png, %scontact.png, report.json, checkpoint.bin to %s\n",
           plan.domain == LTC_INVERT_DOMAIN_TEXTURE ? "base_color.png, metallic_roughness.png, " : "", out_dir);
    rc = 0;
out:
    signal(SIGINT, SIG_DFL);
    tool_port_stop(&tp);
    if (work.block)
        tool_arena_free(&work);
    tool_arena_free(&store);
    free(views);
    free(curve);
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
        TOOL_OPTION("--light-level", "N", TOOL_OPT_UINT, &job.level, 0.0, (double)LTC_ICOSPHERE_MAX_SUBDIV, 0u, 0u, 1,
                    "the light: a uniform icosphere of level N fitted to the environment"),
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
    if (render_job_shadows(&c, &job))
        return 2;
    snprintf(mesh, sizeof mesh, "%s/result.glb", dir);
    if (access(mesh, R_OK) != 0) {
        fprintf(stderr, "ltcir relight: %s: no result.glb there (run ltcir invert first)\n", dir);
        return 1;
    }
    job.mesh_path = mesh;
    return render_job_run(&job);
}
