/* tools/ltcir/commands.h -- the subcommands of `ltcir`. Each lives in its own cmd_*.c file, parses its
 * options with tools/common/tool_args.h and returns the process exit status (0 success, 1 failure of the
 * job or its input, 2 a usage error). argv[0] is the subcommand's name. */
#ifndef LTC_CLI_COMMANDS_H
#define LTC_CLI_COMMANDS_H

#include <stddef.h>
#include <stdint.h>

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
    const char *shadows_s; /* --shadows as given ("on" / "off"); render_job_check sets `shadows` from it */
    const char *pixel_filter_s; /* --pixel-filter as given: auto, point or box (tools/common/tool_pixel.h) */
    const char *brdf_s;         /* --brdf as given: gltf or principled; render_job_check sets `brdf` from it */
    const char *mesh_up;        /* --mesh-up as given: y or z */
    const char *images_dir, *similarity, *world_up; /* of --cameras (tools/common/tool_dataset.h) */
    unsigned brdf;              /* ltc_brdf_model */
    unsigned long level, budget, spp, threads, supersample, shadow_rays, bounces;
    unsigned shadows;
    int quiet, force; /* force: --force (tools/common/tool_outputs.h) */
} render_job;
/* The defaults of both commands: no paths, an adaptive light of 1280 triangles (--light-level N: the uniform level
 * instead), LTC (no --reference-mc; its source the
 * light), the pixel filter read from the frames (a box of 4 x 4 rays without them), shadows on with 4 rays, one
 * thread per CPU, the progress bar, no --force. */
void render_job_init(render_job *job);
/* The option rows (tools/common/tool_args.h) ltcir render and ltcir relight share, writing into *job (their
 * defaults in help are render_job_init's): the cameras; the light's budget (group 1, with each command's
 * --light-level), --shadows, its rays and the coverage; the threads, --quiet and --force. */
#define RENDER_JOB_CAMERAS_ROW(job)                                                                            \
    TOOL_OPTION("--cameras", "transforms.json|MODEL", TOOL_OPT_STRING, &(job)->cams_path, 0.0, 0.0, 0u,        \
                TOOL_OPT_REQUIRED, 0,                                                                          \
                "a transforms JSON or a COLMAP model: its cameras, and its frames' names name the outputs"),   \
        TOOL_STRING("--images", "DIR", &(job)->images_dir,                                            \
                    "COLMAP: the photographs' folder (their alpha sets --pixel-filter auto; default: COLMAP's layout)"), \
        TOOL_STRING("--similarity", "FILE", &(job)->similarity,                                       \
                    "COLMAP: a 3x4 or 4x4 similarity (s R | t) from the model to the mesh's frame"),           \
        TOOL_STRING("--world-up", "z|y|-y|auto", &(job)->world_up,                                    \
                    "COLMAP: the model's direction that becomes the world's +Z (auto: the cameras' mean up)"), \
        TOOL_STRING("--mesh-up", "y|z", &(job)->mesh_up,                                                       \
                    "OBJ / PLY meshes: Y up as a glTF, or Z-up coordinates as they are (with a COLMAP model the mesh " \
                    "then follows its cameras)")
#define RENDER_JOB_LIGHT_ROWS(job)                                                                             \
    TOOL_OPTION("--light-budget", "K", TOOL_OPT_UINT, &(job)->budget, 20.0, 4194304.0, 0u, 0u, 1,              \
                "the light: adaptive refinement under K triangles (edge-aware)"),                              \
        TOOL_STRING("--shadows", "on|off", &(job)->shadows_s,                                                  \
                    "self-shadowing: the visibility of each light triangle"),                                  \
        TOOL_UINT("--shadow-rays", "N", &(job)->shadow_rays, 1, 64,                                            \
                  "rays per (point, light triangle) for the visibility"),                                      \
        TOOL_UINT("--bounces", "B", &(job)->bounces, 0, 1,                                                     \
                  "interreflection: 1 = light the object sends onto itself once, the diffuse part (needs shadows; " \
                  "0 by default with --shadows off)"),                                                         \
        TOOL_STRING("--pixel-filter", "auto|point|box", &(job)->pixel_filter_s,                                \
                    "what a pixel integrates: the ray through its centre, or a box of S x S rays (auto: as the " \
                    "cameras' frames show it in their alpha, box without frames)"),                            \
        TOOL_UINT("--supersample", "S", &(job)->supersample, 1, 16, "the box filter's S x S rays per pixel")
#define RENDER_JOB_RUN_ROWS(job)                                                                               \
    TOOL_STRING("--brdf", "gltf|principled", &(job)->brdf_s,                                                   \
                "the surface model: glTF 2.0 metallic-roughness, or Blender's Principled BSDF v1 as Cycles 3.x " \
                "renders it (ltcir/brdf.h)"),                                                                  \
        TOOL_THREADS(&(job)->threads), TOOL_FLAG("--quiet", &(job)->quiet, "no progress bar"),                 \
        TOOL_FLAG("--force", &(job)->force,                                                                    \
                  "write into an output folder that holds files ltcir did not write (never over an input)")
/* After parsing: job->shadows from job->shadows_s, and job->pixel_filter_s checked. 0, or 2 after a usage error
 * of command c. */
struct tool_cmd;
int render_job_check(const struct tool_cmd *c, render_job *job);
int render_job_run(const render_job *job);
int cmd_eval(int argc, char **argv);
/* inverse rendering */
int cmd_invert(int argc, char **argv);
int cmd_relight(int argc, char **argv);
struct ltc_mesh;
struct ltc_image;
struct ltc_arena;
struct ltc_invert;
/* DIR/result.glb: ltc_invert_recovered_mesh of `mesh` with LTC_INVERT_RESULT_SRGB (glTF's base colour encoding)
 * and _VIEWER_FACTORS (per vertex: what viewers that ignore _ROUGHNESS / _METALLIC show). Scratch from `arena`.
 * 0, or 1 after a message. */
int invert_write_result_glb(const char *dir, const struct ltc_invert *inv, const struct ltc_mesh *mesh,
                            struct ltc_arena *arena);
/* What invert and the demo show of an inversion besides the material and the light (invert_outputs.c). */
struct ltc_scene;
struct ltc_camera;
struct ltc_port;
/* the solver's confidence, per texel (vertex) and channel (ltc_invert_confidence): five malloc'd arrays */
typedef struct invert_confidence {
    float *value[5];
    size_t count;
} invert_confidence;
int invert_confidence_alloc(struct ltc_invert *inv, invert_confidence *c); /* 0, or 1 after a message */
void invert_confidence_free(invert_confidence *c);
/* over the seen texels: the mean confidence and the fraction at 0.5 or more, of the base colour (its least certain
 * channel), the roughness and the metallic */
typedef struct invert_confidence_stats {
    uint32_t texels;
    double mean[3], above_half[3];
} invert_confidence_stats;
void invert_confidence_summary(const struct ltc_invert *inv, const invert_confidence *c, invert_confidence_stats *s);
/* tex_res x tex_res images (texture domain; 1 otherwise): RGB = the base colour's least certain channel's, the
 * roughness's and the metallic's confidence; and the base colour's three channels' */
int invert_confidence_image(const struct ltc_invert *inv, const invert_confidence *c, struct ltc_image *img);
int invert_confidence_base_image(const struct ltc_invert *inv, const invert_confidence *c, struct ltc_image *img);
/* a view of the object with its confidence as colour (RGB as invert_confidence_image, over black; A = coverage);
 * out RGBA of the camera's size. 0, or 1 after a message */
int invert_confidence_view(const struct ltc_scene *scene, const struct ltc_camera *cam, const struct ltc_invert *inv,
                           const invert_confidence *c, unsigned supersample, const struct ltc_port *port,
                           struct ltc_image *out);
/* the light vertices of each class (ltc_invert_light_class) */
typedef struct invert_light_stats {
    uint32_t vertices, count[3];
} invert_light_stats;
void invert_light_summary(const struct ltc_invert *inv, invert_light_stats *s);
/* the light's classes as an equirectangular RGBA map (allocated, 2:1): observed white, lit only through the object
 * amber, unconstrained dark red, blended across the triangles as the light's radiance is */
int invert_light_class_map(const struct ltc_invert *inv, const struct ltc_port *port, struct ltc_image *map);
/* light fitting (plugins and core's double references) */
int cmd_light_fit(int argc, char **argv);
/* mapper */
int cmd_mapper(int argc, char **argv);
int cmd_mapper_report(int argc, char **argv);
int cmd_fit_lut(int argc, char **argv);
int cmd_fit_mapper(int argc, char **argv);
int cmd_fit_principled(int argc, char **argv);

#endif
