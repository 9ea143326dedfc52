/* tools/common/tool_args.c */
#include "tool_args.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#define HELP_WIDTH 100 /* the usage line wraps here */

static void vusage_error(const tool_cmd *c, const char *fmt, va_list ap)
{
    fprintf(stderr, "%s: ", c->prog);
    vfprintf(stderr, fmt, ap);
    fprintf(stderr, " (see %s --help)\n", c->prog);
}

int tool_usage_error(const tool_cmd *cmd, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vusage_error(cmd, fmt, ap);
    va_end(ap);
    return 2;
}

void tool_note(const char *prog, const char *fmt, ...)
{
    va_list ap;
    fprintf(stderr, "%s: note: ", prog);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
}

/* ---- values ---- */

/* "8..4096", "[0, 90]", "(0, 1]", "> 0" */
static void range_text(const tool_opt *o, char *buf, size_t n)
{
    buf[0] = '\0';
    if (o->type == TOOL_OPT_UINT)
        snprintf(buf, n, "%.0f..%.0f", o->lo, o->hi);
    else if (o->type == TOOL_OPT_REAL && o->hi == HUGE_VAL)
        snprintf(buf, n, "%s %g", o->flags & TOOL_OPT_ABOVE_LO ? ">" : ">=", o->lo);
    else if (o->type == TOOL_OPT_REAL)
        snprintf(buf, n, "%c%g, %g]", o->flags & TOOL_OPT_ABOVE_LO ? '(' : '[', o->lo, o->hi);
}

static int parse_value(const tool_cmd *c, tool_opt *o, const char *v)
{
    char *end, range[64];
    range_text(o, range, sizeof range);
    switch (o->type) {
    case TOOL_OPT_UINT: {
        unsigned long x;
        int ok;
        errno = 0;
        x = strtoul(v, &end, 10);
        ok = v[0] >= '0' && v[0] <= '9' && !*end && !errno && (double)x >= o->lo && (double)x <= o->hi &&
             !((o->flags & TOOL_OPT_EVEN) && x % 2);
        if (!ok)
            return tool_usage_error(c, "%s %s: expected %s whole number in %s", o->name, v,
                                    o->flags & TOOL_OPT_EVEN ? "an even" : "a", range);
        *(unsigned long *)o->dst = x;
        return 0;
    }
    case TOOL_OPT_REAL: {
        double x;
        int ok;
        errno = 0;
        x = strtod(v, &end);
        ok = end != v && !*end && errno != ERANGE && isfinite(x) && x >= o->lo && x <= o->hi &&
             !((o->flags & TOOL_OPT_ABOVE_LO) && x == o->lo);
        if (!ok)
            return tool_usage_error(c, "%s %s: expected a number %s%s", o->name, v,
                                    o->hi == HUGE_VAL ? "" : "in ", range);
        *(double *)o->dst = x;
        return 0;
    }
    case TOOL_OPT_REALS: {
        double *out = (double *)o->dst;
        const char *p = v;
        unsigned k;
        for (k = 0; k < o->count; k++) {
            errno = 0;
            out[k] = strtod(p, &end);
            if (end == p || errno == ERANGE || !isfinite(out[k]))
                break;
            p = end;
            while (*p == ' ')
                p++;
            if (k + 1 < o->count) {
                if (*p != ',')
                    break;
                p++;
            }
        }
        if (k < o->count || *p)
            return tool_usage_error(c, "%s %s: expected %u comma-separated finite numbers", o->name, v, o->count);
        return 0;
    }
    case TOOL_OPT_STRING:
        *(const char **)o->dst = v;
        return 0;
    case TOOL_OPT_FLAG:
        break;
    }
    return 0;
}

/* ---- parsing ---- */

static tool_opt *find_opt(tool_cmd *c, const char *name, size_t len)
{
    size_t i;
    for (i = 0; i < c->n_opts; i++)
        if (strlen(c->opts[i].name) == len && !strncmp(c->opts[i].name, name, len))
            return &c->opts[i];
    return NULL;
}

int tool_args_parse(tool_cmd *c, int argc, char **argv)
{
    int i, options_end = 0;
    size_t k;
    c->n_args = 0;
    c->argi = argc;
    for (k = 0; k < c->n_opts; k++)
        c->opts[k].given = 0;
    for (i = 1; i < argc; i++) {
        const char *a = argv[i], *eq, *val = NULL;
        size_t len;
        tool_opt *o;
        if (options_end || a[0] != '-' || !a[1]) { /* a positional argument ("-" is one too) */
            if (c->subs) {
                c->argi = i;
                break;
            }
            if (c->n_args >= c->max_args)
                return tool_usage_error(c, "unexpected argument %s", a);
            c->arg[c->n_args++] = a;
            continue;
        }
        if (!strcmp(a, "--")) {
            options_end = 1;
            continue;
        }
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            tool_args_help(c, stdout);
            return 0;
        }
        eq = strchr(a, '=');
        len = eq ? (size_t)(eq - a) : strlen(a);
        o = find_opt(c, a, len);
        if (!o)
            return tool_usage_error(c, "unknown option %.*s", (int)len, a);
        if (o->group > 0) {
            for (k = 0; k < c->n_opts; k++)
                if (&c->opts[k] != o && c->opts[k].group == o->group && c->opts[k].given)
                    return tool_usage_error(c, "%s and %s cannot be used together", c->opts[k].name, o->name);
        }
        o->given++;
        if (o->type == TOOL_OPT_FLAG) {
            if (eq)
                return tool_usage_error(c, "%s takes no value", o->name);
            *(int *)o->dst = 1;
            continue;
        }
        if (eq)
            val = eq + 1;
        else if (o->flags & TOOL_OPT_OPTIONAL_VALUE)
            val = i + 1 < argc && argv[i + 1][0] != '-' ? argv[++i] : NULL;
        else if (i + 1 < argc && strncmp(argv[i + 1], "--", 2) != 0)
            val = argv[++i];
        else
            return tool_usage_error(c, "%s needs a value", o->name);
        if (val && !*val)
            return tool_usage_error(c, "%s needs a value, not an empty string", o->name);
        if (val && parse_value(c, o, val))
            return 2;
    }
    for (k = 0; k < c->n_opts; k++)
        if ((c->opts[k].flags & TOOL_OPT_REQUIRED) && !c->opts[k].given)
            return tool_usage_error(c, "%s %s is required", c->opts[k].name, c->opts[k].meta ? c->opts[k].meta : "");
    if (!c->subs && c->n_args < c->min_args)
        return tool_usage_error(c, "missing %s", c->args ? c->args : "argument");
    return TOOL_ARGS_RUN;
}

int tool_args_given(const tool_cmd *cmd, const char *name)
{
    size_t i;
    for (i = 0; i < cmd->n_opts; i++)
        if (!strcmp(cmd->opts[i].name, name))
            return cmd->opts[i].given;
    return 0;
}

const tool_subcommand *tool_args_find_sub(const tool_cmd *cmd, const char *name)
{
    size_t i;
    for (i = 0; i < cmd->n_subs; i++)
        if (!strcmp(cmd->subs[i].name, name))
            return &cmd->subs[i];
    return NULL;
}

/* ---- help ---- */

/* "--size N", "--approx [N]", "--quiet" */
static void opt_synopsis(const tool_opt *o, char *buf, size_t n)
{
    if (!o->meta)
        snprintf(buf, n, "%s", o->name);
    else if (o->flags & TOOL_OPT_OPTIONAL_VALUE)
        snprintf(buf, n, "%s [%s]", o->name, o->meta);
    else
        snprintf(buf, n, "%s %s", o->name, o->meta);
}

/* appends a word to the usage line, wrapping at HELP_WIDTH */
static void usage_word(FILE *f, const char *w, size_t *col, size_t indent)
{
    size_t n = strlen(w);
    if (*col + 1 + n > HELP_WIDTH && *col > indent) {
        fprintf(f, "\n%*s", (int)indent, "");
        *col = indent;
    } else {
        fputc(' ', f);
        (*col)++;
    }
    fputs(w, f);
    *col += n;
}

/* one line of len chars, wrapped at spaces before HELP_WIDTH, continued after indent spaces */
static void print_line(FILE *f, const char *p, size_t len, size_t indent)
{
    const char *end = p + len;
    size_t col = 0;
    while ((size_t)(end - p) > HELP_WIDTH - col) {
        const char *brk = p + (HELP_WIDTH - col);
        while (brk > p && *brk != ' ')
            brk--;
        if (brk == p) /* one long word */
            break;
        fprintf(f, "%.*s\n%*s", (int)(brk - p), p, (int)indent, "");
        col = indent;
        p = brk + 1;
    }
    fprintf(f, "%.*s\n", (int)(end - p), p);
}

/* text as given, lines longer than HELP_WIDTH wrapped (continued with the line's indentation) */
static void print_wrapped(FILE *f, const char *text)
{
    while (*text) {
        size_t len = strcspn(text, "\n");
        print_line(f, text, len, strspn(text, " "));
        text += len + (text[len] == '\n');
    }
}

void tool_args_help(const tool_cmd *c, FILE *f)
{
    size_t i, j, col, indent, width = 10; /* "-h, --help" */
    char word[512], syn[128], line[1024];
    fprintf(f, "usage: %s", c->prog);
    indent = col = strlen("usage: ") + strlen(c->prog);
    for (i = 0; i < c->n_opts; i++) {
        const tool_opt *o = &c->opts[i];
        int first_of_group = 1;
        for (j = 0; j < i && o->group > 0; j++)
            first_of_group &= c->opts[j].group != o->group;
        if (!first_of_group)
            continue;
        if (o->group > 0) { /* [--a | --b] */
            size_t at = 0;
            at += (size_t)snprintf(word + at, sizeof word - at, "[");
            for (j = i; j < c->n_opts; j++)
                if (c->opts[j].group == o->group) {
                    opt_synopsis(&c->opts[j], syn, sizeof syn);
                    at += (size_t)snprintf(word + at, sizeof word - at, "%s%s", j == i ? "" : " | ", syn);
                    if (at >= sizeof word)
                        at = sizeof word - 1;
                }
            snprintf(word + at, sizeof word - at, "]");
        } else {
            opt_synopsis(o, syn, sizeof syn);
            snprintf(word, sizeof word, o->flags & TOOL_OPT_REQUIRED ? "%s" : "[%s]", syn);
        }
        usage_word(f, word, &col, indent);
    }
    if (c->args)
        usage_word(f, c->args, &col, indent);
    fputc('\n', f);
    if (c->about) {
        fputc('\n', f);
        print_wrapped(f, c->about);
    }
    if (c->subs) {
        size_t w = 0;
        for (i = 0; i < c->n_subs; i++)
            w = strlen(c->subs[i].name) > w ? strlen(c->subs[i].name) : w;
        fprintf(f, "\ncommands:\n");
        for (i = 0; i < c->n_subs; i++)
            fprintf(f, "  %-*s  %s\n", (int)w, c->subs[i].name, c->subs[i].summary);
    }
    for (i = 0; i < c->n_opts; i++) {
        opt_synopsis(&c->opts[i], syn, sizeof syn);
        width = strlen(syn) > width ? strlen(syn) : width;
    }
    fprintf(f, "\noptions:\n");
    for (i = 0; i < c->n_opts; i++) {
        const tool_opt *o = &c->opts[i];
        char range[64], extra[160];
        size_t at = 0;
        opt_synopsis(o, syn, sizeof syn);
        range_text(o, range, sizeof range);
        extra[0] = '\0';
        if (o->flags & TOOL_OPT_REQUIRED)
            at += (size_t)snprintf(extra + at, sizeof extra - at, "required");
        if (range[0] && !(o->flags & TOOL_OPT_NO_RANGE) && at < sizeof extra)
            at += (size_t)snprintf(extra + at, sizeof extra - at, "%s%s%s", at ? "; " : "",
                                   o->flags & TOOL_OPT_EVEN ? "even, " : "", range);
        if (!(o->flags & (TOOL_OPT_NO_DEFAULT | TOOL_OPT_REQUIRED)) && o->type != TOOL_OPT_FLAG && at < sizeof extra) {
            const char *sep = at ? "; " : "";
            if (o->type == TOOL_OPT_UINT)
                snprintf(extra + at, sizeof extra - at, "%sdefault %lu", sep, *(const unsigned long *)o->dst);
            else if (o->type == TOOL_OPT_REAL)
                snprintf(extra + at, sizeof extra - at, "%sdefault %g", sep, *(const double *)o->dst);
            else if (o->type == TOOL_OPT_STRING && *(const char *const *)o->dst)
                snprintf(extra + at, sizeof extra - at, "%sdefault %s", sep, *(const char *const *)o->dst);
        }
        snprintf(line, sizeof line, "  %-*s  %s%s%s%s", (int)width, syn, o->help, extra[0] ? " (" : "", extra,
                 extra[0] ? ")" : "");
        print_line(f, line, strlen(line), width + 4);
    }
    fprintf(f, "  %-*s  %s\n", (int)width, "-h, --help", "print this help and exit");
    if (c->more) {
        fputc('\n', f);
        print_wrapped(f, c->more);
    }
}
