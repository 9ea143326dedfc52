/* tools/ltcir/commands.h -- the subcommands of `ltcir`. Each lives in its own cmd_*.c file, parses its
 * options with tools/common/tool_args.h and returns the process exit status (0 success, 1 failure of the
 * job or its input, 2 a usage error). argv[0] is the subcommand's name. */
#ifndef LTC_CLI_COMMANDS_H
#define LTC_CLI_COMMANDS_H

#include <stddef.h>

int cmd_demo(int argc, char **argv);
int cmd_version(int argc, char **argv);
int cmd_budget(int argc, char **argv);
/* integration kernels */
int cmd_integrate(int argc, char **argv);
/* plugins */
int cmd_info(int argc, char **argv);
/* rendering and evaluation (plugins and core's double paths) */
int cmd_render(int argc, char **argv);
/* ltcir render's job, parsed (ltcir relight runs it on an inversion's result.glb) */
typedef struct render_job {
    const char *mesh_path, *env_path, *cams_path, *out_dir, *source_s;
    const char *shadows_s; /* --shadows as given ("on" / "off"); render_job_shadows sets `shadows` from it */
    unsigned long level, budget, spp, threads, supersample, shadow_rays;
    unsigned shadows;
    int quiet;
} render_job;
/* The defaults of both commands: no paths, light level 3 (no budget), LTC (no --reference-mc; its source the
 * light), 4 x 4 coverage rays, shadows on with 4 rays, one thread per CPU, the progress bar. */
void render_job_init(render_job *job);
/* The option rows (tools/common/tool_args.h) ltcir render and ltcir relight share, writing into *job (their
 * defaults in help are render_job_init's): the cameras; the light's budget (group 1, with each command's
 * --light-level), --shadows, its rays and the coverage; the threads and --quiet. */
#define RENDER_JOB_CAMERAS_ROW(job)                                                                            \
    TOOL_OPTION("--cameras", "transforms.json", TOOL_OPT_STRING, &(job)->cams_path, 0.0, 0.0, 0u,              \
                TOOL_OPT_REQUIRED, 0, "a NeRF-style dataset: its cameras, and its frames' file_path names the outputs")
#define RENDER_JOB_LIGHT_ROWS(job)                                                                             \
    TOOL_OPTION("--light-budget", "K", TOOL_OPT_UINT, &(job)->budget, 20.0, 4194304.0, 0u, TOOL_OPT_NO_DEFAULT, \
                1, "the light: adaptive refinement under K triangles (edge-aware)"),                           \
        TOOL_STRING("--shadows", "on|off", &(job)->shadows_s,                                                  \
                    "self-shadowing: the visibility of each light triangle"),                                  \
        TOOL_UINT("--shadow-rays", "N", &(job)->shadow_rays, 1, 64,                                            \
                  "rays per (point, light triangle) for the visibility"),                                      \
        TOOL_UINT("--supersample", "S", &(job)->supersample, 1, 16, "S x S rays per pixel for the coverage")
#define RENDER_JOB_RUN_ROWS(job) TOOL_THREADS(&(job)->threads), TOOL_FLAG("--quiet", &(job)->quiet, "no progress bar")
/* After parsing: job->shadows from job->shadows_s. 0, or 2 after a usage error of command c. */
struct tool_cmd;
int render_job_shadows(const struct tool_cmd *c, render_job *job);
int render_job_run(const render_job *job);
int cmd_eval(int argc, char **argv);
/* inverse rendering */
int cmd_invert(int argc, char **argv);
int cmd_relight(int argc, char **argv);
struct ltc_mesh;
struct ltc_image;
struct ltc_arena;
struct ltc_invert;
/* The recovered object: `in` with the inversion's material on every primitive, its geometry shared. Texture
 * domain: one material of the textures of ltc_invert_textures (the base colour sRGB-encoded when `srgb`, as glTF stores
 * it, else linear); vertex domain: glTF's default material (factors of 1) over per-vertex arrays of
 * ltc_invert_vertex_material (any colours the input carried are replaced). From `arena`. 0, or 1 after a
 * message. */
int invert_recovered_mesh(const struct ltc_invert *inv, const struct ltc_mesh *in, int srgb, struct ltc_arena *arena,
                          struct ltc_mesh *out);
/* The arena bytes invert_recovered_mesh takes (a bound: each allocation padded as tool_parts_bytes pads it). */
size_t invert_recovered_mesh_bytes(const struct ltc_invert *inv, const struct ltc_mesh *in);
/* Start an inversion (before its first step) from a recovered object of the same domain (invert_recovered_mesh
 * with srgb 0). 0, or 1 after a message. */
int invert_start_from(struct ltc_invert *inv, const struct ltc_mesh *rec);
/* DIR/result.glb: invert_recovered_mesh of `mesh` (sRGB base colour textures) with the material named
 * "recovered"; in the vertex domain its roughness and metallic factors are the mean values and _ROUGHNESS /
 * _METALLIC are relative to them (what viewers that ignore those attributes show). Scratch from `arena`. 0, or
 * 1 after a message. */
int invert_write_result_glb(const char *dir, const struct ltc_invert *inv, const struct ltc_mesh *mesh,
                            struct ltc_arena *arena);
/* light fitting (plugins and core's double references) */
int cmd_light_fit(int argc, char **argv);
/* mapper */
int cmd_mapper(int argc, char **argv);
int cmd_mapper_report(int argc, char **argv);
int cmd_fit_lut(int argc, char **argv);
int cmd_fit_mapper(int argc, char **argv);

#endif
