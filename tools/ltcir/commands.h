/* tools/ltcir/commands.h -- the subcommands of `ltcir`. Each lives in its own cmd_*.c file, parses its
 * options with tools/common/tool_args.h and returns the process exit status (0 success, 1 failure of the
 * job or its input, 2 a usage error). argv[0] is the subcommand's name. */
#ifndef LTC_CLI_COMMANDS_H
#define LTC_CLI_COMMANDS_H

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
    unsigned long level, budget, spp, threads, supersample, shadow_rays;
    unsigned shadows;
    int quiet;
} render_job;
int render_job_run(const render_job *job);
int cmd_eval(int argc, char **argv);
/* inverse rendering */
int cmd_invert(int argc, char **argv);
int cmd_relight(int argc, char **argv);
/* DIR/result.glb: `mesh` with one material of the recovered textures (base colour linear RGB, metallic-roughness
 * as ltc_invert_textures writes them) on every primitive; scratch from `arena`. 0, or 1 after a message. */
struct ltc_mesh;
struct ltc_image;
struct ltc_arena;
int invert_write_result_glb(const char *dir, const struct ltc_mesh *mesh, const struct ltc_image *base_lin,
                            const struct ltc_image *mr, struct ltc_arena *arena);
/* light fitting (plugins and core's double references) */
int cmd_light_fit(int argc, char **argv);
/* mapper */
int cmd_mapper(int argc, char **argv);
int cmd_mapper_report(int argc, char **argv);
int cmd_fit_lut(int argc, char **argv);
int cmd_fit_mapper(int argc, char **argv);

#endif
