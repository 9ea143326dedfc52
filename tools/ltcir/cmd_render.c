/* ltcir render -- render a mesh from a dataset's cameras under a light fitted to an environment map
 * (ltcir/render.h), or with --reference-mc SPP the double-precision Monte Carlo reference of the same model
 * (core/ref/render_ref.h). One RGBA float EXR per frame, named like the frame's file_path, a PNG preview beside
 * it and a contact sheet (contact.png). The output folder and every output are checked before any work starts
 * (tools/common/tool_outputs.h: --out is created or must hold only ltcir's files unless --force, no frame is
 * named outside it or over an input); the arena bytes of a frame are computed before it and checked against the
 * arena's peak after it. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../common/tool.h"
#include "commands.h"
#include "ltcir/light_fit.h"
#include "ltcir/ltcir.h"
#include "ltcir/plugin_all.h"
#include "ltcir/plugin_file.h"
#include "ref/render_ref.h"
#include "tool_args.h"
#include "tool_dataset.h"
#include "tool_images.h"
#include "tool_pixel.h"

#define PROG "ltcir render"

/* Load FILE through the registry as the given kind, its files registered as inputs; one error line naming it. */
static int load_kind(tool_outputs *outs, const ltc_registry *reg, const char *path, const ltc_load_options *opt,
                     ltc_arena *arena, ltc_asset_kind kind, const char *what, ltc_asset *out)
{
    ltc_error err;
    ltc_error_clear(&err);
    if (tool_outputs_load(outs, reg, path, opt, arena, out, &err) != LTC_OK) {
        if (strstr(err.message, path))
            fprintf(stderr, PROG ": %s\n", tool_esc(err.message));
        else
            fprintf(stderr, PROG ": %s: %s\n", tool_esc(path), tool_esc(err.message));
        return 1;
    }
    if (out->kind != kind) {
        fprintf(stderr, PROG ": %s: not %s\n", tool_esc(path), what);
        return 1;
    }
    return 0;
}

/* "frame F (FILE_PATH)", what the messages about a frame's outputs name */
static const char *frame_what(char *buf, size_t n, uint32_t f, const ltc_frame *fr)
{
    snprintf(buf, n, "frame %u (%s)", f, fr->file_path);
    return buf;
}

void render_job_init(render_job *job)
{
    memset(job, 0, sizeof *job);
    job->source_s = "light";
    job->shadows_s = "on";
    job->pixel_filter_s = "auto";
    job->brdf_s = "gltf";
    job->level = 3;
    job->budget = 1280; /* an adaptive light: +0.8 dB test, +6.6 dB relight over the level-3 icosphere of the same
                           size on sphere_tiles (docs/render.md) */
    job->supersample = 4;
    job->shadow_rays = 4;
    job->shadows = 1;
    job->mesh_up = "y";
    job->world_up = "z";
    job->bounces = 1; /* with shadows: Suzanne +1.65 dB test, +1.93 dB relight against Cycles for 2x the CPU time;
                         nothing on a convex mesh, +32 % time (docs/render.md); 0 when --shadows off */
}

int render_job_check(const tool_cmd *c, render_job *job)
{
    if (!strcmp(job->shadows_s, "on"))
        job->shadows = 1;
    else if (!strcmp(job->shadows_s, "off"))
        job->shadows = 0;
    else
        return tool_usage_error(c, "--shadows %s: expected on or off", job->shadows_s);
    if (ltc_brdf_model_parse(job->brdf_s) < 0)
        return tool_usage_error(c, "--brdf %s: expected gltf or principled", job->brdf_s);
    job->brdf = (unsigned)ltc_brdf_model_parse(job->brdf_s);
    if (!job->shadows && !tool_args_given(c, "--bounces"))
        job->bounces = 0; /* the default bounce comes with the shadows */
    if (job->bounces && !job->shadows)
        return tool_usage_error(c, "--bounces %lu needs --shadows on (the bounce is light the object blocks)", job->bounces);
    if (tool_args_given(c, "--light-level"))
        job->budget = 0; /* the uniform light instead of the default adaptive one */
    if (strcmp(job->pixel_filter_s, "auto") && strcmp(job->pixel_filter_s, "point") && strcmp(job->pixel_filter_s, "box"))
        return tool_usage_error(c, "--pixel-filter %s: expected auto, point or box", job->pixel_filter_s);
    if (strcmp(job->mesh_up, "y") && strcmp(job->mesh_up, "z"))
        return tool_usage_error(c, "--mesh-up %s: expected y or z", job->mesh_up);
    if (strcmp(job->world_up, "z") && strcmp(job->world_up, "y") && strcmp(job->world_up, "-y") &&
        strcmp(job->world_up, "auto"))
        return tool_usage_error(c, "--world-up %s: expected z, y, -y or auto", job->world_up);
    return 0;
}

int cmd_render(int argc, char **argv)
{
    render_job job;
    int rc;
    tool_opt opts[] = {
        TOOL_OPTION("--mesh", "M.glb", TOOL_OPT_STRING, &job.mesh_path, 0.0, 0.0, 0u, TOOL_OPT_REQUIRED, 0,
                    "the mesh and its glTF PBR material (.glb, .gltf, .drc)"),
        TOOL_OPTION("--env", "E.exr", TOOL_OPT_STRING, &job.env_path, 0.0, 0.0, 0u, TOOL_OPT_REQUIRED, 0,
                    "the equirectangular environment: the light is fitted to it and the background shows it"),
        RENDER_JOB_CAMERAS_ROW(&job),
        TOOL_OPTION("--out", "DIR", TOOL_OPT_STRING, &job.out_dir, 0.0, 0.0, 0u, TOOL_OPT_REQUIRED, 0,
                    "the output folder, created if missing"),
        TOOL_OPTION("--light-level", "N", TOOL_OPT_UINT, &job.level, 0.0, (double)LTC_ICOSPHERE_MAX_SUBDIV, 0u,
                    TOOL_OPT_NO_DEFAULT, 1, "the light: a uniform icosphere of level N, 20 * 4^N triangles, instead"),
        RENDER_JOB_LIGHT_ROWS(&job),
        TOOL_OPTION("--reference-mc", "SPP", TOOL_OPT_UINT, &job.spp, 2.0, 1048576.0, 0u, TOOL_OPT_NO_DEFAULT, 0,
                    "the Monte Carlo reference of the same model instead, SPP rounds per pixel (double precision)"),
        TOOL_STRING("--reference-source", "light|map", &job.source_s,
                    "what the reference integrates: the fitted light, or the map itself (the fit's error then shows)"),
        RENDER_JOB_RUN_ROWS(&job),
    };
    tool_cmd c = TOOL_CMD(PROG,
                          "Render a mesh from a dataset's cameras under a gradation light fitted to an environment "
                          "map: LTC shading, self-shadowing, compositing over the map (A = coverage). Writes one RGBA "
                          "float EXR per frame named like its file_path, a PNG preview of each and contact.png.",
                          opts);
    render_job_init(&job);
    rc = tool_args_parse(&c, argc, argv);
    if (rc != TOOL_ARGS_RUN)
        return rc;
    if (render_job_check(&c, &job))
        return 2;
    if (strcmp(job.source_s, "light") && strcmp(job.source_s, "map"))
        return tool_usage_error(&c, "--reference-source %s: expected light or map", job.source_s);
    if (!job.spp && tool_args_given(&c, "--reference-source"))
        return tool_usage_error(&c, "--reference-source needs --reference-mc");
    return render_job_run(&job);
}

/* The data arena: the three inputs, each load measured by a first load (tools/common/tool.h, tool_load_bytes). */
static size_t input_bytes(const ltc_registry *reg, const render_job *job)
{
    ltc_load_options o;
    size_t parts[3];
    memset(&o, 0, sizeof o);
    o.registry = reg;
    parts[0] = tool_load_bytes(reg, job->mesh_path, &o);
    parts[1] = tool_load_bytes(reg, job->env_path, &o);
    o.flags = LTC_LOAD_SKIP_FRAMES;
    parts[2] = tool_load_bytes(reg, job->cams_path, &o);
    return tool_parts_bytes(parts, 3);
}

/* ... then the light fitted to the map (its fit's scratch included), its soup (at most `budget` or the level's
 * triangles), the scene and the reference's source: the data arena's second block (the locator's size depends on
 * the light's geometry: reserved once the soup is there). */
static size_t build_bytes(const render_job *job, const ltc_image *env, const ltc_mesh *mesh)
{
    size_t tris = job->budget ? (size_t)job->budget : ltc_icosphere_triangles((unsigned)job->level);
    size_t parts[4];
    parts[0] = ltc_light_from_map_bytes(env->width, env->height, (unsigned)job->level, (uint32_t)job->budget);
    parts[1] = ltc_light_mesh_bytes(tris);
    parts[2] = ltc_scene_bytes(mesh);
    parts[3] = !job->spp ? 0u
               : strcmp(job->source_s, "map") ? ltc__ref_mesh_source_bytes(tris)
                                               : ltc__ref_equirect_source_bytes(env->width, env->height);
    return tool_parts_bytes(parts, 4);
}

int render_job_run(const render_job *job)
{
    const char *mesh_path = job->mesh_path, *env_path = job->env_path, *cams_path = job->cams_path;
    const char *out_dir = job->out_dir, *source_s = job->source_s;
    unsigned long level = job->level, budget = job->budget, spp = job->spp, threads = job->threads;
    unsigned long shadow_rays = job->shadow_rays;
    unsigned supersample = 1;
    unsigned shadows = job->shadows;
    int quiet = job->quiet, rc = 1;
    ltc_registry reg;
    ltc_error err;
    ltc_asset mesh, env;
    tool_dataset cams;
    tool_dataset_args da;
    ltc_load_options lo;
    tool_arena data, work;
    tool_port tp;
    tool_progress prog;
    tool_sheet sheet;
    ltc_light light;
    ltc_light_mesh soup;
    ltc_light_locator loc;
    ltc_light_refine_stats rs;
    ltc_scene scene;
    ltc_mapper mapper;
    ltc_render_config cfg;
    ltc__ref_mesh_source msrc;
    ltc__ref_equirect_source esrc;
    ltc__ref_source src;
    ltc__ref_frame_options ro;
    ltc_image frame;
    size_t frame_bytes, need;
    ltc_arena_mark base;
    uint32_t f;
    double t0, t_frames = 0.0;
    tool_outputs outs;
    char what[4200];
    tool_outputs_init(&outs, PROG, job->force);
    if (tool_outputs_folder(&outs, out_dir)) {
        tool_outputs_free(&outs);
        return 1;
    }
    memset(&tp, 0, sizeof tp);
    memset(&sheet, 0, sizeof sheet);
    memset(&work, 0, sizeof work);
    ltc_error_clear(&err);
    ltc_registry_init(&reg);
    if (ltc_plugins_register_all(&reg, &err) != LTC_OK) {
        fprintf(stderr, PROG ": plugins: %s\n", err.message);
        tool_outputs_free(&outs);
        return 1;
    }
    if (tool_arena_init(&data, input_bytes(&reg, job))) {
        tool_outputs_free(&outs);
        return 1;
    }
    memset(&lo, 0, sizeof lo);
    memset(&cams, 0, sizeof cams);
    lo.registry = &reg;
    tool_dataset_args_init(&da);
    da.images_dir = job->images_dir;
    da.similarity = job->similarity;
    da.world_up = job->world_up;
    if (load_kind(&outs, &reg, env_path, &lo, &data.arena, LTC_ASSET_IMAGE, "an image", &env))
        goto out;
    lo.flags = !strcmp(job->mesh_up, "z") ? LTC_LOAD_MESH_Z_UP : 0u;
    if (load_kind(&outs, &reg, mesh_path, &lo, &data.arena, LTC_ASSET_MESH, "a mesh", &mesh))
        goto out;
    lo.flags = 0;
    /* the cameras, their frames registered as inputs where they exist (the dataset's own frames are never written
     * over, though not read) */
    if (tool_dataset_load(&cams, &outs, &reg, PROG, cams_path, &da, 0, &data.arena))
        goto out;
    if (!strcmp(job->mesh_up, "z") && !strcmp(cams.dopt.format, "colmap") &&
        ltc_mesh_apply_similarity(&mesh.mesh, cams.dopt.applied, &err) != LTC_OK) {
        fprintf(stderr, PROG ": %s: %s\n", tool_esc(mesh_path), err.message);
        goto out;
    }
    if (cams.ds.width == 0) {
        fprintf(stderr, PROG ": %s: the frames differ in size\n", tool_esc(cams_path));
        goto out;
    }
    /* the outputs, before any work: a frame named outside --out, or over an input, is refused naming it */
    for (f = 0; f < cams.ds.frame_count; f++)
        if (tool_claim_frame(&outs, cams.ds.frames[f].file_path, frame_what(what, sizeof what, f, &cams.ds.frames[f])))
            goto out;
    if (tool_outputs_claim(&outs, "contact.png", NULL) || tool_outputs_commit(&outs))
        goto out;
    if (ltc_equirect_check_radiance(&env.image, &err) != LTC_OK) {
        fprintf(stderr, PROG ": %s: %s\n", tool_esc(env_path), tool_esc(err.message));
        goto out;
    }
    {
        /* cameras that all miss the mesh would write frames of background only: refused before any work */
        uint32_t seeing = 0;
        for (f = 0; f < cams.ds.frame_count; f++)
            seeing += (uint32_t)ltc_camera_sees_box(&cams.ds.frames[f].camera, mesh.mesh.bbox_min,
                                                    mesh.mesh.bbox_max);
        if (seeing == 0) {
            fprintf(stderr,
                    PROG ": no camera of %s sees the mesh %s (its box [%g %g %g] - [%g %g %g]): are they in the same "
                         "frame (axes, scale)?\n",
                    tool_esc(cams_path), tool_esc(mesh_path), (double)mesh.mesh.bbox_min[0],
                    (double)mesh.mesh.bbox_min[1], (double)mesh.mesh.bbox_min[2], (double)mesh.mesh.bbox_max[0],
                    (double)mesh.mesh.bbox_max[1], (double)mesh.mesh.bbox_max[2]);
            goto out;
        }
    }
    {
        /* the pixel filter: with auto, from the frames' alpha when the dataset's frames are there (read one at a
         * time) */
        tool_dataset frames;
        tool_arena fa;
        ltc_alpha_census census;
        uint32_t read = 0;
        memset(&census, 0, sizeof census);
        memset(&frames, 0, sizeof frames);
        if (!strcmp(job->pixel_filter_s, "auto") && !tool_arena_init(&fa, (size_t)64 << 20)) {
            if (!tool_dataset_load(&frames, &outs, &reg, PROG, cams_path, &da, 2, &fa.arena) &&
                !tool_dataset_measure(&frames, PROG, &census))
                read = frames.ds.frame_count;
            tool_dataset_free(&frames);
            tool_arena_free(&fa);
        }
        tool_pixel_filter_census(PROG, job->pixel_filter_s, (unsigned)job->supersample, read ? &census : NULL, read,
                                 &supersample); /* checked */
    }
    if (tool_port_start(&tp, tool_threads(PROG, threads)) ||
        tool_arena_reserve(&data, build_bytes(job, &env.image, &mesh.mesh)))
        goto out;
    /* the light, its soup and locator, the scene, the mapper */
    t0 = tool_seconds();
    if (ltc_light_from_map(&light, &env.image, (unsigned)level, (uint32_t)budget, LTC_GRADATION_DEFAULT, &tp.port,
                           &data.arena, &rs, &err) != LTC_OK ||
        ltc_light_mesh_alloc(&soup, light.triangle_count, light.model, &data.arena, &err) != LTC_OK ||
        ltc_light_to_mesh(&light, &soup, soup.triangle_count, &err) != LTC_OK ||
        tool_arena_room(&data, ltc_light_locator_bytes(soup.triangle_count), &err) != LTC_OK ||
        ltc_light_locator_build(&loc, &soup, &data.arena, &err) != LTC_OK) {
        fprintf(stderr, PROG ": the light from %s: %s\n", tool_esc(env_path), tool_esc(err.message));
        goto out;
    }
    printf("light %u triangles (%s), fitted to %s in %.3g s: relative RMS %.4g\n", light.triangle_count,
           budget ? "adaptive" : "uniform", env_path, tool_seconds() - t0, (double)rs.fit.rms_relative);
    if (ltc_scene_build(&scene, &mesh.mesh, &data.arena, &err) != LTC_OK) {
        fprintf(stderr, PROG ": %s: %s\n", tool_esc(mesh_path), tool_esc(err.message));
        goto out;
    }
    if (ltc_mapper_init_mlp(&mapper, NULL, &err) != LTC_OK || ltc_mapper_set_brdf(&mapper, job->brdf, &err) != LTC_OK) {
        fprintf(stderr, PROG ": mapper: %s\n", err.message);
        goto out;
    }
    ltc_render_config_init(&cfg);
    cfg.supersample = supersample;
    cfg.shadows = shadows;
    cfg.shadow_rays = (unsigned)shadow_rays;
    cfg.background = &env.image;
    if (job->bounces && !spp) { /* the vertices' radiance, once for every frame */
        size_t vb = ltc_render_vertex_radiance_bytes(mesh.mesh.vertex_count, soup.triangle_count,
                                                     ltc_port_workers(&tp.port), &cfg);
        ltc_arena va;
        float *vr;
        double tv = tool_seconds();
        if (vb == SIZE_MAX ||
            tool_arena_room(&data, tool_parts_bytes((size_t[]){3u * sizeof(float) * mesh.mesh.vertex_count, vb}, 2), &err) ||
            ltc_arena_alloc_array(&data.arena, 3u * (size_t)mesh.mesh.vertex_count, sizeof(float), 0, (void **)&vr) != LTC_OK ||
            ltc_arena_split(&data.arena, vb, &va) != LTC_OK ||
            ltc_render_vertex_radiance(&scene, &mapper, ltc_simd_best(), &soup, &cfg, &tp.port, &va, vr, &err) != LTC_OK) {
            fprintf(stderr, PROG ": the bounce: %s\n", err.message[0] ? tool_esc(err.message) : "out of memory");
            goto out;
        }
        cfg.bounces = 1;
        cfg.vertex_radiance = vr;
        printf("bounce: the radiance of %u vertices in %.3g s\n", mesh.mesh.vertex_count, tool_seconds() - tv);
    }
    memset(&ro, 0, sizeof ro);
    if (spp) {
        if (!strcmp(source_s, "map")) {
            if (ltc__ref_equirect_source_init(&esrc, &env.image, LTC__REF_EQUIRECT_NEAREST, 0.1, &data.arena, &err) !=
                LTC_OK) {
                fprintf(stderr, PROG ": the reference's map source: %s\n", err.message);
                goto out;
            }
            src = ltc__ref_equirect_source_view(&esrc);
        } else {
            if (ltc__ref_mesh_source_init(&msrc, &loc, 0.1, &data.arena, &err) != LTC_OK) {
                fprintf(stderr, PROG ": the reference's light source: %s\n", err.message);
                goto out;
            }
            src = ltc__ref_mesh_source_view(&msrc);
        }
        ltc__ref_mc_options_default(&ro.mc);
        ro.mc.rounds = (uint32_t)spp;
        if (ro.mc.rounds % ro.mc.batches)
            ro.mc.stratify = 0; /* stratified batches need a multiple of the batch count */
        ro.supersample = supersample;
        ro.mc.brdf = job->brdf;
        ro.mc.bounces = (unsigned)job->bounces;
        ro.shadows = shadows;
        ro.background = &env.image;
    }
    /* every frame's memory, known before the first one */
    frame_bytes = spp ? ltc__ref_render_frame_bytes(cams.ds.width, cams.ds.height, ltc_port_workers(&tp.port))
                      : ltc_render_frame_bytes(cams.ds.width, cams.ds.height, soup.triangle_count,
                                               ltc_port_workers(&tp.port), &cfg);
    need = frame_bytes + ltc_image_bytes(cams.ds.width, cams.ds.height, 4) + LTC_ARENA_BASE_ALIGN;
    printf("%u frames %ux%u, %s, shadows %s, %u workers, SIMD %s; arena per frame %zu bytes\n",
           cams.ds.frame_count, cams.ds.width, cams.ds.height,
           spp ? "Monte Carlo reference" : "LTC", shadows ? "on" : "off", ltc_port_workers(&tp.port),
           ltc_simd_name(ltc_simd_best()), frame_bytes);
    if (spp)
        printf("reference: %lu rounds per pixel (light, GGX and cosine sampling with MIS) under the %s\n", spp,
               strcmp(source_s, "map") ? "fitted light" : "map itself");
    else if (shadows)
        printf("visibility: 1 byte per (point, light triangle), %zu bytes for a chunk of %u points\n",
               (size_t)LTC_RENDER_CHUNK * soup.triangle_count, LTC_RENDER_CHUNK);
    if (tool_arena_init(&work, need) ||
        tool_sheet_init(&sheet, cams.ds.frame_count, cams.ds.width, cams.ds.height))
        goto out;
    if (ltc_image_alloc(&frame, &work.arena, cams.ds.width, cams.ds.height, 4, &err) != LTC_OK) {
        fprintf(stderr, PROG ": %s\n", err.message);
        goto out;
    }
    base = ltc_arena_save(&work.arena);
    tool_progress_begin(&prog, "rendering", cams.ds.frame_count, quiet);
    for (f = 0; f < cams.ds.frame_count; f++) {
        const ltc_frame *fr = &cams.ds.frames[f];
        ltc_arena fa;
        ltc_render_info info;
        ltc_status st;
        double t1 = tool_seconds();
        ltc_arena_rewind(&work.arena, base); /* every frame's arena at the same offset */
        if (ltc_arena_split(&work.arena, frame_bytes, &fa) != LTC_OK) {
            tool_progress_end(&prog);
            fprintf(stderr, PROG ": no room for a frame's arena (internal error)\n");
            goto out;
        }
        st = spp ? ltc__ref_render_frame(&scene, &fr->camera, &src, &loc, &ro, &tp.port, &fa, &frame, &err)
                 : ltc_render_frame(&scene, &fr->camera, &mapper, ltc_simd_best(), &soup, &loc, &cfg, &tp.port, &fa,
                                    &frame, &info, &err);
        if (st != LTC_OK) {
            tool_progress_end(&prog);
            fprintf(stderr, PROG ": frame %u (%s): %s\n", f, tool_esc(fr->file_path), tool_esc(err.message));
            goto out;
        }
        if (ltc_arena_high_water(&fa) != frame_bytes) {
            tool_progress_end(&prog);
            fprintf(stderr, PROG ": frame %u: arena peak %zu, predicted %zu (internal error)\n", f,
                    ltc_arena_high_water(&fa), frame_bytes);
            goto out;
        }
        t_frames += tool_seconds() - t1;
        if (tool_write_frame(&outs, &reg, fr->file_path, frame_what(what, sizeof what, f, fr), &frame)) {
            tool_progress_end(&prog);
            goto out;
        }
        tool_sheet_put(&sheet, f, &frame);
        tool_progress_update(&prog, f + 1);
    }
    tool_progress_end(&prog);
    if (tool_sheet_write(&outs, &reg, &sheet, "contact.png"))
        goto out;
    printf("frames_seconds %.4g\nseconds_per_frame %.4g\narena_frame_bytes %zu\nwrote %u frames and contact.png to %s\n",
           t_frames, t_frames / cams.ds.frame_count, frame_bytes, cams.ds.frame_count, out_dir);
    rc = 0;
out:
    tool_sheet_free(&sheet);
    tool_port_stop(&tp);
    if (work.block)
        tool_arena_free(&work);
    tool_dataset_free(&cams);
    tool_arena_free(&data);
    tool_outputs_free(&outs);
    return rc;
}
