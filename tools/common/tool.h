/* tools/common/tool.h -- what the ltcir tools share: heap-backed arenas sized from the job, a port from
 * --threads, a terminal progress bar, and a uniform "name value" output (the command line itself: tool_args.h).
 * Tools may use the heap and stdio; core may not. */
#ifndef LTC_TOOL_H
#define LTC_TOOL_H

#include <stddef.h>
#include <stdio.h>

#include "ltcir/ltcir.h"

/* An arena on malloc'd blocks, each sized from what the job needs: the library's *_bytes() figures, or for a file
 * the bytes its load takes (tool_load_bytes). No tool reserves memory it was not asked for, so a tool runs under
 * an address-space limit (ulimit -v) its job fits in (tests/tools/memory_limit.sh).
 *   tool_arena_init     one block that holds a job of `bytes` (a *_bytes() figure) at any address (what the arena
 *                       held before is not freed: init an empty one)
 *   tool_arena_reserve  room for a job of `bytes` more (a *_bytes() figure, which holds from a 64-aligned start):
 *                       when the current block has less left, a new block of `bytes` becomes `arena`'s buffer;
 *                       the earlier blocks and what they hold stay valid (a current block that holds nothing is
 *                       freed instead). A zeroed tool_arena is empty: reserve gives it its first block.
 *   tool_arena_room     tool_arena_reserve as an ltc_status, for chains of library calls: LTC_ERR_NOMEM with a
 *                       message in err when the block cannot be had
 *   tool_arena_save / _rewind  marks across blocks: rewinding frees the blocks added since the mark (an
 *                       ltc_arena_mark of `arena` is only good within one block)
 *   tool_arena_peak     every block's high-water mark, summed; tool_arena_free frees every block. */
typedef struct tool_arena {
    ltc_arena arena;   /* the current block's: what the library allocates from */
    void *block;       /* the current block (NULL: none yet); it links to the block before it */
    size_t reserved;   /* bytes of every block */
} tool_arena;
typedef struct tool_arena_mark {
    void *block;
    size_t used;
} tool_arena_mark;
int tool_arena_init(tool_arena *t, size_t bytes);    /* 0 on success, prints to stderr on failure */
int tool_arena_reserve(tool_arena *t, size_t bytes); /* the same */
ltc_status tool_arena_room(tool_arena *t, size_t bytes, ltc_error *err);
tool_arena_mark tool_arena_save(const tool_arena *t);
void tool_arena_rewind(tool_arena *t, tool_arena_mark m);
size_t tool_arena_peak(const tool_arena *t);
void tool_arena_free(tool_arena *t);
/* The bytes of jobs that run one after the other in one arena: each *_bytes() figure counts from a 64-aligned
 * start, so each part is given LTC_ARENA_BASE_ALIGN - 1 bytes of padding. A part of SIZE_MAX (input the library
 * will refuse, e.g. ltc_scene_bytes of a mesh without triangles) counts 0: its own call then says what is wrong.
 * SIZE_MAX on overflow. E.g. tool_parts_bytes((size_t[]){ltc_scene_bytes(m), ltc_light_bytes(v, t)}, 2). */
size_t tool_parts_bytes(const size_t *parts, size_t n);

/* What a job whose size is not known before it runs -- a file's load -- takes: tool_measure runs load(user, arena,
 * err) in a heap block of first_bytes, and again in a larger one -- doubled, and at least 1.5 times what the
 * refused request would have reached -- while it fails with LTC_ERR_NOMEM from that arena; the block is freed
 * after each run. Returns the last run's peak (ltc_arena_needed): the bytes the job takes when it succeeds, and
 * when it fails for another reason, the bytes it reached, so that the caller's own run in that much memory fails
 * the same way (0 for a job that fails before it allocates, e.g. a file that does not open). A block that cannot
 * be allocated ends it: its size is returned, which the caller's tool_arena_init / reserve then refuses with a
 * message. The job runs at least twice (measured, then for real): loads are cheap beside what the tools then do
 * with them (docs/constrained.md, "The tools' arenas", has the measured cost). */
typedef ltc_status (*tool_load_fn)(void *user, ltc_arena *arena, ltc_error *err);
size_t tool_measure(tool_load_fn load, void *user, size_t first_bytes);
/* tool_measure of ltc_load_file(reg, path, opt, ...), from TOOL_LOAD_FIRST_BYTES(the file's size); opt NULL: the
 * default options; a NULL registry in them is `reg` (a dataset's frames are loaded through it). The loader's
 * warnings are not reported here (the caller's own load reports them). Needs the plugins (LTC_TOOL_HAVE_PLUGINS). */
size_t tool_load_bytes(const ltc_registry *reg, const char *path, const ltc_load_options *opt);
#define TOOL_LOAD_FIRST_BYTES(file_bytes) (4u * (size_t)(file_bytes) + ((size_t)1 << 20))
/* The size of a regular file (at most SIZE_MAX / 8), 0 for anything else (a folder: a COLMAP model). */
size_t tool_file_size(const char *path);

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
