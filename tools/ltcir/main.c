/* tools/ltcir/main.c -- `ltcir <command> [options]`; `ltcir`, `ltcir --help` and `ltcir help` list the
 * commands, `ltcir help CMD` is `ltcir CMD --help`, `ltcir --version` is `ltcir version`. */
#include <stdio.h>
#include <string.h>

#include "commands.h"
#include "tool_args.h"

static int cmd_help(int argc, char **argv);

static const tool_subcommand commands[] = {
    {"demo", "run the built-in demonstration job: a tiled sphere under a gradation light", cmd_demo},
    {"version", "print the library version and the SIMD back ends", cmd_version},
    {"budget", "arena bytes of each typical job, verified to be exact", cmd_budget},
    /* integration kernels */
    {"integrate", "evaluate one spherical-triangle integral (clipped cosine, tau11, gradation, LTC)", cmd_integrate},
    /* plugins: #ifdef LTC_CLI_HAVE_PLUGINS */
#ifdef LTC_CLI_HAVE_PLUGINS
    {"info", "print what the plugins read from a mesh, image or dataset file", cmd_info},
#endif
#ifdef LTC_CLI_HAVE_RENDER
    {"render", "render a mesh from a dataset's cameras under a light fitted to an EXR (LTC, or --reference-mc)",
     cmd_render},
    {"eval", "PSNR, SSIM and scale-aligned PSNR of rendered frames against a dataset's", cmd_eval},
    {"invert", "recover the material (textures, or per vertex) and the light from a dataset's photographs of a mesh", cmd_invert},
    {"relight", "render an `ltcir invert` result (DIR/result.glb) under another light from a dataset's cameras",
     cmd_relight},
#endif
#ifdef LTC_CLI_HAVE_LIGHT_FIT
    {"light-fit", "fit a gradation light to an equirectangular EXR (--level N | --budget K), with --report", cmd_light_fit},
#endif
    /* mapper */
#ifdef LTC_CLI_HAVE_MAPPER
    {"mapper", "print the LTC lobe of one state (--theta DEG --roughness R)", cmd_mapper},
    {"mapper-report", "lobe error of the MLP and LUT mappers, side by side (docs/conventions.md)", cmd_mapper_report},
    {"fit-lut", "regenerate the classic 64x64 LTC table (Nelder-Mead per cell)", cmd_fit_lut},
    {"fit-mapper", "train the LTC mapper MLP (--seed N)", cmd_fit_mapper},
    {"fit-principled", "regenerate the table of the Principled BSDF v1 lobes (Burley diffuse LTC, Fresnel terms)", cmd_fit_principled},
#endif
    {"help", "list the commands, or print one command's options (help CMD = CMD --help)", cmd_help},
};
#define N_COMMANDS (sizeof commands / sizeof commands[0])

static int version = 0;
static tool_opt main_opts[] = {
    TOOL_FLAG("--version", &version, "print the version and the SIMD back ends (= ltcir version) and exit"),
};
static tool_cmd main_cmd = {"ltcir",
                            "Inverse rendering with Linearly Transformed Cosines. Exit status: 0 success, 1 failure, "
                            "2 usage error.",
                            main_opts, sizeof main_opts / sizeof main_opts[0], "COMMAND [options]", 0, 0, NULL,
                            "`ltcir COMMAND --help` (or `ltcir help COMMAND`) prints a command's options.",
                            commands, N_COMMANDS, 0, 0};

static int cmd_help(int argc, char **argv)
{
    const char *name = NULL;
    char *help_argv[3];
    const tool_subcommand *sub;
    tool_cmd c = TOOL_CMD_NO_OPTIONS("ltcir help", "Without COMMAND: the list of commands, as ltcir --help prints "
                                                   "it. With COMMAND: its options, as ltcir COMMAND --help prints "
                                                   "them.");
    int rc;
    c.args = "[COMMAND]";
    c.max_args = 1;
    c.arg = &name;
    rc = tool_args_parse(&c, argc, argv);
    if (rc != TOOL_ARGS_RUN)
        return rc;
    if (!name) {
        tool_args_help(&main_cmd, stdout);
        return 0;
    }
    sub = tool_args_find_sub(&main_cmd, name);
    if (!sub)
        return tool_usage_error(&main_cmd, "unknown command %s", name);
    help_argv[0] = (char *)sub->name;
    help_argv[1] = (char *)"--help";
    help_argv[2] = NULL;
    return sub->run(2, help_argv);
}

int main(int argc, char **argv)
{
    const tool_subcommand *sub;
    int rc = tool_args_parse(&main_cmd, argc, argv);
    if (rc != TOOL_ARGS_RUN)
        return rc;
    if (version) {
        char *version_argv[] = {(char *)"version", NULL};
        if (main_cmd.argi < argc)
            return tool_usage_error(&main_cmd, "--version takes no command (%s)", argv[main_cmd.argi]);
        return cmd_version(1, version_argv);
    }
    if (main_cmd.argi >= argc) { /* no command: a usage error, and no work done */
        tool_args_help(&main_cmd, stderr);
        return 2;
    }
    sub = tool_args_find_sub(&main_cmd, argv[main_cmd.argi]);
    if (!sub)
        return tool_usage_error(&main_cmd, "unknown command %s", argv[main_cmd.argi]);
    return sub->run(argc - main_cmd.argi, argv + main_cmd.argi);
}
