/* tools/ltcir/commands.h -- the subcommands of `ltcir`. Each lives in its own cmd_*.c file and returns the
 * process exit status (0 success, 1 failure of the job or its input, 2 a usage error). */
#ifndef LTC_CLI_COMMANDS_H
#define LTC_CLI_COMMANDS_H

typedef struct cli_command {
    const char *name;
    const char *summary;
    int (*run)(int argc, char **argv); /* argv[0] is the subcommand's name */
} cli_command;

int cmd_demo(int argc, char **argv);
int cmd_version(int argc, char **argv);
int cmd_budget(int argc, char **argv);
/* integration kernels (issue 3) */
int cmd_integrate(int argc, char **argv);
/* plugins (issue 5) */
int cmd_info(int argc, char **argv);
/* light fitting (plugins and core's double references) */
int cmd_light_fit(int argc, char **argv);
/* mapper (issue 4) */
int cmd_mapper(int argc, char **argv);
int cmd_mapper_report(int argc, char **argv);
int cmd_fit_lut(int argc, char **argv);
int cmd_fit_mapper(int argc, char **argv);

#endif
