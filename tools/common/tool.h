/* tools/common/tool.h -- what the ltcir tools share: heap-backed arenas, a port from --threads, a terminal
 * progress bar, and a uniform "name value" output (the command line itself: tool_args.h). Tools may use the
 * heap and stdio; core may not. */
#ifndef LTC_TOOL_H
#define LTC_TOOL_H

#include <stddef.h>
#include <stdio.h>

#include "ltcir/ltcir.h"

/* An arena on one malloc'd block. */
typedef struct tool_arena {
    ltc_arena arena;
    void *block;
} tool_arena;
int tool_arena_init(tool_arena *t, size_t bytes); /* 0 on success, prints to stderr on failure */
void tool_arena_free(tool_arena *t);

/* A port for --threads N (0 = all CPUs; 1 = serial). Uses the pthread pool where built. */
typedef struct tool_port {
    ltc_port port;
    void *pool;
    void *mem;
} tool_port;
int tool_port_start(tool_port *t, unsigned threads); /* 0 on success */
/* The workers for --threads N: 0 = one per CPU; more than the CPUs (more than 1 without the pthread port)
 * are clamped, with one "PROG: note: --threads N clamped to M (...)" line on stderr. */
unsigned tool_threads(const char *prog, unsigned long requested);
void tool_port_stop(tool_port *t);

/* Progress on stderr when it is a terminal, silent when piped or when quiet is set. */
typedef struct tool_progress {
    const char *label;
    size_t total;
    int enabled;
    int last_permille;
} tool_progress;
void tool_progress_begin(tool_progress *p, const char *label, size_t total, int quiet);
void tool_progress_update(tool_progress *p, size_t done);
void tool_progress_end(tool_progress *p);

/* One "name value" line with 9 significant digits, the probes' output format. */
void tool_print_value(const char *name, double value);

/* Monotonic seconds. */
double tool_seconds(void);

/* Text from input files (frame names, file paths, messages that quote a file's content, glTF names) as it may
 * reach a terminal: control characters (C0, DEL and C1, U+0080..U+009F) and bytes that are not UTF-8 written
 * as \xHH; valid UTF-8 text otherwise as it is. The result lives in one of 8 static buffers used in turn (a
 * message may escape up to 8 strings), cut with "..." past 16 KiB. NULL gives "(null)". */
const char *tool_esc(const char *s);

/* s as a JSON string (quotes included) on f: '"', '\\' and control characters escaped, bytes that are not UTF-8
 * written as the code points of their values (the output is valid JSON whatever s holds). */
void tool_print_json_string(FILE *f, const char *s);

/* SIGINT and SIGTERM both to `handler` (a job's "stop at the next safe point"), or both back to SIG_DFL. */
void tool_catch_stop_signals(void (*handler)(int));

#endif
