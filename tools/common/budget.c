/* tools/common/budget.c -- running a budget job inside an exact arena. */
#include "budget.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tool.h"

#define CANARY 256u
#define CANARY_BYTE 0xA5u

/* A heap block with `size` usable bytes at a 64-byte-aligned address, CANARY bytes of 0xA5 either side. */
typedef struct framed {
    unsigned char *raw;
    unsigned char *buf;
    size_t size;
} framed;

static int framed_alloc(framed *f, size_t size)
{
    uintptr_t p;
    f->raw = (unsigned char *)malloc(size + 2 * CANARY + LTC_ARENA_BASE_ALIGN);
    if (!f->raw)
        return 0;
    p = (uintptr_t)(f->raw + CANARY);
    p = (p + LTC_ARENA_BASE_ALIGN - 1u) & ~(uintptr_t)(LTC_ARENA_BASE_ALIGN - 1u);
    f->buf = (unsigned char *)p;
    f->size = size;
    memset(f->buf - CANARY, CANARY_BYTE, CANARY);
    memset(f->buf + size, CANARY_BYTE, CANARY);
    return 1;
}

static int framed_intact(const framed *f)
{
    size_t i;
    for (i = 0; i < CANARY; i++)
        if (f->buf[-(ptrdiff_t)CANARY + (ptrdiff_t)i] != CANARY_BYTE || f->buf[f->size + i] != CANARY_BYTE)
            return 0;
    return 1;
}

static ltc_status run_in(const budget_job *job, size_t size, size_t *high_water, int *intact, double *secs)
{
    framed f;
    ltc_arena a;
    ltc_status st;
    double t0;
    if (!framed_alloc(&f, size))
        return LTC_ERR_NOMEM;
    ltc_arena_init(&a, size ? f.buf : NULL, size);
    t0 = tool_seconds();
    st = job->run(&a, job->cfg);
    if (secs)
        *secs = tool_seconds() - t0;
    if (high_water)
        *high_water = ltc_arena_high_water(&a);
    *intact = *intact && framed_intact(&f);
    free(f.raw);
    return st;
}

int budget_verify(const budget_job *job, budget_result *res, char *msg, size_t msg_size)
{
    budget_result r;
    ltc_status big;
    memset(&r, 0, sizeof r);
    r.canaries_ok = 1;
    r.predicted = job->bytes(job->cfg);
    big = run_in(job, 2 * r.predicted + 4096, &r.high_water, &r.canaries_ok, NULL);
    r.exact = run_in(job, r.predicted, NULL, &r.canaries_ok, &r.seconds);
    r.one_less = r.predicted ? run_in(job, r.predicted - 1, NULL, &r.canaries_ok, NULL) : LTC_ERR_NOMEM;
    if (res)
        *res = r;
    if (big != LTC_OK)
        return snprintf(msg, msg_size, "%s: fails in a large arena: %s", job->name, ltc_status_str(big)), 0;
    if (r.high_water != r.predicted)
        return snprintf(msg, msg_size, "%s: predicted %zu bytes, measured %zu", job->name, r.predicted,
                        r.high_water),
               0;
    if (r.exact != LTC_OK)
        return snprintf(msg, msg_size, "%s: fails in exactly %zu bytes: %s", job->name, r.predicted,
                        ltc_status_str(r.exact)),
               0;
    if (r.one_less != LTC_ERR_NOMEM)
        return snprintf(msg, msg_size, "%s: in %zu - 1 bytes returned '%s', not 'arena too small'", job->name,
                        r.predicted, ltc_status_str(r.one_less)),
               0;
    if (!r.canaries_ok)
        return snprintf(msg, msg_size, "%s: wrote outside its buffer", job->name), 0;
    snprintf(msg, msg_size, "%s: %zu bytes, exact", job->name, r.predicted);
    return 1;
}

const budget_job *budget_job_find(const char *name)
{
    size_t i;
    for (i = 0; i < budget_job_count(); i++)
        if (!strcmp(budget_job_at(i)->name, name))
            return budget_job_at(i);
    return NULL;
}
