/* tools/ltcir/main.c -- `ltcir <command> [options]`; with no command, `ltcir demo`. */
#include <stdio.h>
#include <string.h>

#include "commands.h"

static const cli_command commands[] = {
    {"demo", "run the built-in demonstration job (the default)", cmd_demo},
    {"version", "print the library version and build configuration", cmd_version},
    {"budget", "arena bytes of each typical job, verified to be exact", cmd_budget},
    /* integration kernels (issue 3) */
    {"integrate", "evaluate one spherical-triangle integral (clipped cosine, tau11, gradation, LTC)", cmd_integrate},
    /* plugins (issue 5): #ifdef LTC_CLI_HAVE_PLUGINS */
#ifdef LTC_CLI_HAVE_PLUGINS
    {"info", "print what the plugins read from a mesh, image or dataset file", cmd_info},
#endif
    /* mapper (issue 4) */
#ifdef LTC_CLI_HAVE_LIGHT_FIT
    {"light-fit", "fit a gradation light to an equirectangular EXR (--level N | --budget K), with --report", cmd_light_fit},
#endif
#ifdef LTC_CLI_HAVE_MAPPER
    {"mapper", "print the LTC lobe of one state (--theta DEG --roughness R)", cmd_mapper},
    {"mapper-report", "DESIGN 5 lobe error of the MLP and LUT mappers, side by side", cmd_mapper_report},
    {"fit-lut", "regenerate the classic 64x64 LTC table (Nelder-Mead per cell)", cmd_fit_lut},
    {"fit-mapper", "train the LTC mapper MLP (--seed N)", cmd_fit_mapper},
#endif
};
#define N_COMMANDS (sizeof commands / sizeof commands[0])

static void usage(FILE *f)
{
    size_t i;
    fprintf(f, "usage: ltcir <command> [options]   (ltcir <command> --help for its options)\n\ncommands:\n");
    for (i = 0; i < N_COMMANDS; i++)
        fprintf(f, "  %-16s %s\n", commands[i].name, commands[i].summary);
}

int main(int argc, char **argv)
{
    size_t i;
    char *demo_argv[] = {"demo", NULL};
    if (argc < 2)
        return cmd_demo(1, demo_argv);
    if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h") || !strcmp(argv[1], "help")) {
        usage(stdout);
        return 0;
    }
    for (i = 0; i < N_COMMANDS; i++)
        if (!strcmp(argv[1], commands[i].name))
            return commands[i].run(argc - 1, argv + 1);
    fprintf(stderr, "ltcir: unknown command '%s'\n", argv[1]);
    usage(stderr);
    return 2;
}
