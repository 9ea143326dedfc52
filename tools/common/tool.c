/* tools/common/tool.c */
#include "tool.h"
#include "tool_args.h"

#include <signal.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#ifdef LTC_TOOL_HAVE_PTHREAD
#  include "ltcir/port_pthread.h"
#endif
#include "ltcir/port_serial.h"
#ifdef LTC_TOOL_HAVE_PLUGINS
#  include "ltcir/plugin_file.h"
#endif

/* A block: a header (the block before it, this block's size, and once a newer block has taken its place, its
 * arena as it was then), then the arena's buffer with the slack ltc_arena_init may skip to align its base to
 * LTC_ARENA_BASE_ALIGN (malloc aligns to 16): an arena of `bytes` holds a job of `bytes`. */
typedef struct block_header {
    void *older;
    size_t bytes;
    ltc_arena saved;
} block_header;
#define BLOCK_HEADER ((sizeof(block_header) + 15u) & ~(size_t)15u)
#define BLOCK_SLACK (LTC_ARENA_BASE_ALIGN - 1u)

static void block_pop(tool_arena *t)
{
    block_header *h = (block_header *)t->block;
    t->block = h->older;
    t->reserved -= h->bytes;
    free(h);
    if (t->block)
        t->arena = ((block_header *)t->block)->saved;
    else
        ltc_arena_init(&t->arena, NULL, 0);
}

static void *block_new(size_t bytes, tool_arena *t)
{
    block_header *h;
    if (t->block && ltc_arena_used(&t->arena) == 0) /* nothing in it (rewound): replaced, not kept */
        block_pop(t);
    h = bytes <= SIZE_MAX - BLOCK_HEADER - BLOCK_SLACK ? (block_header *)malloc(BLOCK_HEADER + BLOCK_SLACK + bytes) : NULL;
    if (!h) {
        fprintf(stderr, "ltcir: out of memory allocating %zu bytes\n", bytes);
        return NULL; /* the arena keeps the blocks it has */
    }
    if (t->block)
        ((block_header *)t->block)->saved = t->arena; /* it stays where it is, with what it holds */
    h->older = t->block;
    h->bytes = bytes;
    t->block = h;
    t->reserved += bytes;
    ltc_arena_init(&t->arena, (unsigned char *)h + BLOCK_HEADER, bytes + BLOCK_SLACK);
    return h;
}

int tool_arena_init(tool_arena *t, size_t bytes)
{
    memset(t, 0, sizeof *t);
    return block_new(bytes, t) ? 0 : 1;
}

int tool_arena_reserve(tool_arena *t, size_t bytes)
{
    size_t at;
    if (t->block) {
        /* the job starts at the next 64-aligned offset, where its *_bytes() figure holds */
        at = ltc_arena_next(ltc_arena_used(&t->arena), 0, LTC_ARENA_BASE_ALIGN);
        if (at <= t->arena.capacity && t->arena.capacity - at >= bytes) {
            void *p;
            ltc_arena_alloc(&t->arena, 0, LTC_ARENA_BASE_ALIGN, &p);
            return 0;
        }
    }
    return block_new(bytes, t) ? 0 : 1;
}

ltc_status tool_arena_room(tool_arena *t, size_t bytes, ltc_error *err)
{
    if (tool_arena_reserve(t, bytes))
        return ltc_error_set(err, LTC_ERR_NOMEM, "out of memory: no block of %zu bytes", bytes);
    return LTC_OK;
}

tool_arena_mark tool_arena_save(const tool_arena *t)
{
    tool_arena_mark m;
    m.block = t->block;
    m.used = ltc_arena_used(&t->arena);
    return m;
}

void tool_arena_rewind(tool_arena *t, tool_arena_mark m)
{
    block_header *h;
    for (h = (block_header *)t->block; h && h != m.block; h = (block_header *)h->older)
        ;
    if (!h && m.block)
        return; /* not a mark of this arena's blocks */
    while (t->block != m.block)
        block_pop(t);
    if (t->block) {
        ltc_arena_mark am;
        am.used = m.used;
        ltc_arena_rewind(&t->arena, am);
    }
}

size_t tool_arena_peak(const tool_arena *t)
{
    const block_header *h;
    size_t peak = t->block ? ltc_arena_high_water(&t->arena) : 0u;
    for (h = t->block ? (const block_header *)((const block_header *)t->block)->older : NULL; h;
         h = (const block_header *)h->older)
        peak += ltc_arena_high_water(&h->saved);
    return peak;
}

void tool_arena_free(tool_arena *t)
{
    while (t->block)
        block_pop(t);
    memset(t, 0, sizeof *t);
}

size_t tool_parts_bytes(const size_t *parts, size_t n)
{
    size_t i, sum = 0;
    for (i = 0; i < n; i++) {
        size_t p = parts[i] == SIZE_MAX ? 0u : parts[i]; /* input the library refuses: its own call says why */
        if (p > SIZE_MAX - (LTC_ARENA_BASE_ALIGN - 1u) || sum > SIZE_MAX - (LTC_ARENA_BASE_ALIGN - 1u) - p)
            return SIZE_MAX;
        sum += p + (LTC_ARENA_BASE_ALIGN - 1u);
    }
    return sum;
}

size_t tool_measure(tool_load_fn load, void *user, size_t first_bytes)
{
    size_t cap = first_bytes ? first_bytes : 1u;
    for (;;) {
        ltc_arena a;
        ltc_error err;
        ltc_status st;
        size_t need, next;
        void *mem = malloc(cap);
        if (!mem)
            return cap; /* the caller's block of this size fails too, with its message */
        ltc_arena_init(&a, mem, cap);
        ltc_error_clear(&err);
        st = load(user, &a, &err);
        free(mem);
        need = ltc_arena_needed(&a) > ltc_arena_high_water(&a) ? ltc_arena_needed(&a) : ltc_arena_high_water(&a);
        if (st != LTC_ERR_NOMEM || a.failed == 0)
            return need; /* loaded, or failed for another reason than this arena (which then recurs) */
        /* the arena ran out: grow, at least to what the refused request would have reached */
        next = cap <= SIZE_MAX / 2u ? 2u * cap : SIZE_MAX;
        if (need < SIZE_MAX / 2u && need + need / 2u > next)
            next = need + need / 2u;
        if (next == cap)
            return SIZE_MAX;
        cap = next;
    }
}

#ifdef LTC_TOOL_HAVE_PLUGINS
typedef struct file_load {
    const ltc_registry *reg;
    const char *path;
    const ltc_load_options *opt;
} file_load;

static ltc_status load_file(void *user, ltc_arena *arena, ltc_error *err)
{
    const file_load *f = (const file_load *)user;
    ltc_load_options o;
    ltc_asset out;
    if (f->opt)
        o = *f->opt;
    else
        memset(&o, 0, sizeof o);
    if (!o.registry)
        o.registry = f->reg; /* a dataset's frames, as the registry loads them */
    o.warning = NULL;        /* the caller's own load reports them */
    return ltc_load_file(f->reg, f->path, &o, arena, &out, err);
}

size_t tool_load_bytes(const ltc_registry *reg, const char *path, const ltc_load_options *opt)
{
    file_load f;
    f.reg = reg;
    f.path = path;
    f.opt = opt;
    return tool_measure(load_file, &f, TOOL_LOAD_FIRST_BYTES(tool_file_size(path)));
}
#endif

size_t tool_file_size(const char *path)
{
    struct stat sb;
    if (stat(path, &sb) != 0 || !S_ISREG(sb.st_mode) || sb.st_size <= 0)
        return 0;
    return (uint64_t)sb.st_size < SIZE_MAX / 8u ? (size_t)sb.st_size : SIZE_MAX / 8u;
}

int tool_port_start(tool_port *t, unsigned threads)
{
    memset(t, 0, sizeof *t);
#ifdef LTC_TOOL_HAVE_PTHREAD
    {
        ltc_error err;
        ltc_pthread_pool *pool = NULL;
        size_t n;
        if (threads == 0)
            threads = ltc_pthread_cpu_count();
        if (threads > 1) {
            n = ltc_pthread_pool_bytes(threads);
            t->mem = malloc(n);
            if (!t->mem || ltc_pthread_pool_start(&pool, threads, t->mem, n, &err) != LTC_OK) {
                fprintf(stderr, "ltcir: cannot start %u threads: %s\n", threads,
                        t->mem ? err.message : "out of memory");
                free(t->mem);
                t->mem = NULL;
                return 1;
            }
            t->pool = pool;
            ltc_pthread_pool_port(pool, &t->port);
            return 0;
        }
    }
#else
    (void)threads;
#endif
    ltc_port_serial(&t->port);
    return 0;
}

unsigned tool_threads(const char *prog, unsigned long requested)
{
    unsigned long cpus = 1;
    const char *why = "built without the pthread port";
#ifdef LTC_TOOL_HAVE_PTHREAD
    cpus = ltc_pthread_cpu_count(); /* 1..LTC_PTHREAD_MAX_WORKERS */
    why = "the CPU count";
#endif
    if (requested == 0)
        return (unsigned)cpus;
    if (requested > cpus) {
        tool_note(prog, "--threads %lu clamped to %lu (%s)", requested, cpus, why);
        return (unsigned)cpus;
    }
    return (unsigned)requested;
}

void tool_port_stop(tool_port *t)
{
#ifdef LTC_TOOL_HAVE_PTHREAD
    if (t->pool)
        ltc_pthread_pool_stop((ltc_pthread_pool *)t->pool);
#endif
    free(t->mem);
    t->pool = NULL;
    t->mem = NULL;
}

void tool_progress_begin(tool_progress *p, const char *label, size_t total, int quiet)
{
    p->label = label;
    p->total = total ? total : 1;
    p->enabled = !quiet && isatty(fileno(stderr));
    p->last_permille = -1;
    tool_progress_update(p, 0);
}

void tool_progress_update(tool_progress *p, size_t done)
{
    int permille, bar, i;
    if (!p->enabled)
        return;
    permille = (int)((double)done * 1000.0 / (double)p->total);
    if (permille > 1000)
        permille = 1000;
    if (permille == p->last_permille)
        return;
    p->last_permille = permille;
    bar = permille * 30 / 1000;
    fprintf(stderr, "\r%-12s [", p->label);
    for (i = 0; i < 30; i++)
        fputc(i < bar ? '#' : '.', stderr);
    fprintf(stderr, "] %5.1f%%", permille / 10.0);
    fflush(stderr);
}

void tool_progress_end(tool_progress *p)
{
    if (!p->enabled)
        return;
    tool_progress_update(p, p->total);
    fputc('\n', stderr);
}

void tool_print_value(const char *name, double value)
{
    printf("%s %.9g\n", name, value);
}

double tool_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

#define ESC_BUFFERS 8
#define ESC_BYTES 16384

/* the length of the valid UTF-8 sequence at p that is no C1 control (1..4), or 0 */
static size_t utf8_printable(const unsigned char *p)
{
    unsigned c = p[0];
    if (c < 0x80)
        return c >= 0x20 && c != 0x7f;
    if (c >= 0xc2 && c <= 0xdf)
        return (p[1] & 0xc0) == 0x80 && !(c == 0xc2 && p[1] < 0xa0) ? 2 : 0; /* C2 80..C2 9F: C1 controls */
    if (c >= 0xe0 && c <= 0xef) {
        if ((p[1] & 0xc0) != 0x80 || (p[2] & 0xc0) != 0x80 || (c == 0xe0 && p[1] < 0xa0) || (c == 0xed && p[1] >= 0xa0))
            return 0; /* overlong, or a surrogate */
        return 3;
    }
    if (c >= 0xf0 && c <= 0xf4) {
        if ((p[1] & 0xc0) != 0x80 || (p[2] & 0xc0) != 0x80 || (p[3] & 0xc0) != 0x80 || (c == 0xf0 && p[1] < 0x90) ||
            (c == 0xf4 && p[1] >= 0x90))
            return 0;
        return 4;
    }
    return 0;
}

const char *tool_esc(const char *s)
{
    static char buf[ESC_BUFFERS][ESC_BYTES];
    static unsigned next;
    static const char hex[] = "0123456789abcdef";
    char *out = buf[next++ % ESC_BUFFERS];
    const unsigned char *p = (const unsigned char *)(s ? s : "(null)");
    size_t at = 0;
    while (*p) {
        size_t k = utf8_printable(p); /* reads no further than the NUL: a NUL fails every continuation test */
        if (at + (k ? k : 4) + 4 >= ESC_BYTES) {
            memcpy(out + at, "...", 3);
            at += 3;
            break;
        }
        if (k) {
            memcpy(out + at, p, k);
            at += k;
            p += k;
        } else {
            out[at++] = '\\';
            out[at++] = 'x';
            out[at++] = hex[*p >> 4];
            out[at++] = hex[*p & 15];
            p++;
        }
    }
    out[at] = '\0';
    return out;
}

void tool_print_json_string(FILE *f, const char *s)
{
    const unsigned char *p = (const unsigned char *)(s ? s : "");
    fputc('"', f);
    while (*p) {
        size_t k = utf8_printable(p);
        if (*p == '"' || *p == '\\')
            fprintf(f, "\\%c", *p++);
        else if (k) {
            fwrite(p, 1, k, f);
            p += k;
        } else
            fprintf(f, "\\u%04x", (unsigned)*p++);
    }
    fputc('"', f);
}

void tool_catch_stop_signals(void (*handler)(int))
{
    signal(SIGINT, handler);
    signal(SIGTERM, handler);
}
