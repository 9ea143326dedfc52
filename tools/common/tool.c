/* tools/common/tool.c */
#include "tool.h"
#include "tool_args.h"

#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#ifdef LTC_TOOL_HAVE_PTHREAD
#  include "ltcir/port_pthread.h"
#endif
#include "ltcir/port_serial.h"

int tool_arena_init(tool_arena *t, size_t bytes)
{
    t->block = malloc(bytes ? bytes : 1);
    if (!t->block) {
        fprintf(stderr, "ltcir: out of memory allocating %zu bytes\n", bytes);
        return 1;
    }
    ltc_arena_init(&t->arena, t->block, bytes);
    return 0;
}

void tool_arena_free(tool_arena *t)
{
    free(t->block);
    t->block = NULL;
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
