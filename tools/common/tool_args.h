/* tools/common/tool_args.h -- the one command-line parser of the ltcir tools. Each command describes its
 * options in a table (name, value, help line, where the value goes, its range); the table drives the
 * parsing (--flag, --flag VALUE, --flag=VALUE, -h/--help anywhere), the checks (ranges, required options,
 * mutually exclusive groups, positional arguments) and the --help text, so the help lists exactly what
 * the parser accepts.
 *
 * Conventions (every tool): exit status 0 success, 1 failure, 2 usage error; --help and -h print to stdout
 * and exit 0; a usage error is one line on stderr that names the option or argument, ending
 * "(see PROG --help)"; a value given as a separate argument may not start with "--" (write --out=--x);
 * "--" ends the options. */
#ifndef LTC_TOOL_ARGS_H
#define LTC_TOOL_ARGS_H

#include <math.h>
#include <stddef.h>
#include <stdio.h>

typedef enum tool_opt_type {
    TOOL_OPT_FLAG,   /* no value: *(int *)dst = 1 */
    TOOL_OPT_UINT,   /* *(unsigned long *)dst, a whole number in [lo, hi] */
    TOOL_OPT_REAL,   /* *(double *)dst, a finite number in [lo, hi] (hi may be HUGE_VAL) */
    TOOL_OPT_REALS,  /* (double *)dst[count], exactly count comma-separated finite numbers */
    TOOL_OPT_STRING  /* *(const char **)dst, a non-empty string */
} tool_opt_type;

#define TOOL_OPT_REQUIRED 1u       /* must be given */
#define TOOL_OPT_OPTIONAL_VALUE 2u /* the value may be left out: the next argument is the value only when it
                                    * does not start with '-' (or as --flag=VALUE) */
#define TOOL_OPT_EVEN 4u           /* UINT: even */
#define TOOL_OPT_ABOVE_LO 8u       /* REAL: strictly above lo */
#define TOOL_OPT_NO_RANGE 16u      /* help: the help line describes the range itself */
#define TOOL_OPT_NO_DEFAULT 32u    /* help: print no "default" */

typedef struct tool_opt {
    const char *name;  /* "--size" */
    const char *meta;  /* the value's name in the help ("N", "FILE"); NULL for flags */
    tool_opt_type type;
    void *dst;
    double lo, hi;     /* UINT, REAL */
    unsigned count;    /* REALS */
    unsigned flags;    /* TOOL_OPT_* */
    int group;         /* > 0: at most one option of each group may be given */
    const char *help;  /* one line; the range and the default (dst's value before parsing) are appended */
    int given;         /* set by tool_args_parse: how many times the option was given */
} tool_opt;

/* Table entries. The ternaries make the compiler check dst's type. */
#define TOOL_OPTION(name, meta, type, dst, lo, hi, count, flags, group, help) \
    {name, meta, type, (void *)(dst), lo, hi, count, flags, group, help, 0}
#define TOOL_FLAG(name, dst, help) \
    TOOL_OPTION(name, NULL, TOOL_OPT_FLAG, 1 ? (dst) : (int *)0, 0.0, 0.0, 0u, 0u, 0, help)
#define TOOL_FLAG_IN(group, name, dst, help) \
    TOOL_OPTION(name, NULL, TOOL_OPT_FLAG, 1 ? (dst) : (int *)0, 0.0, 0.0, 0u, 0u, group, help)
#define TOOL_UINT(name, meta, dst, lo, hi, help) \
    TOOL_OPTION(name, meta, TOOL_OPT_UINT, 1 ? (dst) : (unsigned long *)0, lo, hi, 0u, 0u, 0, help)
#define TOOL_REAL(name, meta, dst, lo, hi, help) \
    TOOL_OPTION(name, meta, TOOL_OPT_REAL, 1 ? (dst) : (double *)0, lo, hi, 0u, 0u, 0, help)
#define TOOL_REAL_ABOVE(name, meta, dst, lo, help) /* strictly above lo */ \
    TOOL_OPTION(name, meta, TOOL_OPT_REAL, 1 ? (dst) : (double *)0, lo, HUGE_VAL, 0u, TOOL_OPT_ABOVE_LO, 0, help)
#define TOOL_REALS(name, meta, dst, count, help) \
    TOOL_OPTION(name, meta, TOOL_OPT_REALS, 1 ? (dst) : (double *)0, 0.0, 0.0, count, 0u, 0, help)
#define TOOL_STRING(name, meta, dst, help) \
    TOOL_OPTION(name, meta, TOOL_OPT_STRING, 1 ? (dst) : (const char **)0, 0.0, 0.0, 0u, 0u, 0, help)
/* --threads N, the same for every tool (see tool_threads in tool.h) */
#define TOOL_THREADS(dst)                                                                                   \
    TOOL_OPTION("--threads", "N", TOOL_OPT_UINT, 1 ? (dst) : (unsigned long *)0, 0.0, 4294967295.0, 0u,     \
                TOOL_OPT_NO_RANGE, 0, "worker threads, 0 = one per CPU; more than the CPUs are clamped")

/* A subcommand of a dispatcher (ltcir, ltcir-bench). run gets argv[0] = the subcommand's name. */
typedef struct tool_subcommand {
    const char *name;
    const char *summary;
    int (*run)(int argc, char **argv);
} tool_subcommand;

typedef struct tool_cmd {
    const char *prog;        /* "ltcir demo": the messages' prefix and the usage line */
    const char *about;       /* a paragraph after the usage line, or NULL */
    tool_opt *opts;
    size_t n_opts;
    const char *args;        /* the positional arguments in the usage line ("FILE"), or NULL */
    unsigned min_args, max_args;
    const char **arg;        /* receives the positional arguments (max_args entries) */
    const char *more;        /* text after the options, or NULL */
    const tool_subcommand *subs; /* a dispatcher: the first positional argument is a subcommand, listed in
                                  * the help; parsing stops there (argi) */
    size_t n_subs;
    unsigned n_args;         /* set by tool_args_parse: positional arguments received */
    int argi;                /* set by tool_args_parse with subs: index of the subcommand (argc if none) */
} tool_cmd;

/* A command with options (an array) and no positional arguments, or with neither; set the other fields
 * before parsing where a command has them. */
#define TOOL_CMD(prog, about, opts) \
    {prog, about, opts, sizeof(opts) / sizeof((opts)[0]), NULL, 0u, 0u, NULL, NULL, NULL, 0, 0u, 0}
#define TOOL_CMD_NO_OPTIONS(prog, about) {prog, about, NULL, 0, NULL, 0u, 0u, NULL, NULL, NULL, 0, 0u, 0}

#define TOOL_ARGS_RUN (-1)

/* Parse argv[1..argc-1] (argv[0] is the command's name). Returns TOOL_ARGS_RUN to go on, else the exit
 * status: 0 after printing the help (stdout), 2 after a usage error (one line on stderr). */
int tool_args_parse(tool_cmd *cmd, int argc, char **argv);
/* The help text, generated from the table. */
void tool_args_help(const tool_cmd *cmd, FILE *f);
/* How many times the named option was given. */
int tool_args_given(const tool_cmd *cmd, const char *name);
/* A usage error found after parsing: prints "PROG: message (see PROG --help)" on stderr, returns 2. */
int tool_usage_error(const tool_cmd *cmd, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
/* The subcommand called name, or NULL. */
const tool_subcommand *tool_args_find_sub(const tool_cmd *cmd, const char *name);

/* "PROG: note: message" on stderr (a clamped value, say). */
void tool_note(const char *prog, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

#endif
