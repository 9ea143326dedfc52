/* tools/common/budget.h -- the memory-budget mechanism: every "typical job" of ltcir, with the sizing
 * function that predicts its arena bytes, and a check that the job runs inside exactly that many bytes and
 * fails cleanly (LTC_ERR_NOMEM, nothing written outside the buffer) with one byte less.
 *
 * `ltcir budget` prints the table (docs and README quote it); tests/targets runs budget_verify on every
 * job. A new module adds its jobs to tools/common/budget_jobs.c; nothing else changes. */
#ifndef LTC_TOOL_BUDGET_H
#define LTC_TOOL_BUDGET_H

#include <stddef.h>

#include "ltcir/ltcir.h"

typedef struct budget_job {
    const char *name;        /* short identifier, e.g. "shade_point_80" */
    const char *description; /* what the job does, for the table */
    /* the bytes the library's sizing functions predict for this job */
    size_t (*bytes)(const void *cfg);
    /* the whole job, all memory from `arena`; returns the first failing status */
    ltc_status (*run)(ltc_arena *arena, const void *cfg);
    const void *cfg;
} budget_job;

size_t budget_job_count(void);
const budget_job *budget_job_at(size_t i);
const budget_job *budget_job_find(const char *name);

typedef struct budget_result {
    size_t predicted;      /* job->bytes() */
    size_t high_water;     /* measured in a 2x arena */
    ltc_status exact;      /* status of the run in exactly `predicted` bytes */
    ltc_status one_less;   /* status of the run in predicted - 1 bytes (LTC_ERR_NOMEM expected) */
    int canaries_ok;       /* no byte written outside the buffers */
    double seconds;        /* wall time of the exact run */
} budget_result;

/* Runs the job three times (2x arena, exact, one byte less) on 64-byte-aligned heap buffers framed by
 * canary bytes. Returns 1 when: measured == predicted, the exact run succeeds, the one-less run returns
 * LTC_ERR_NOMEM, and every canary is intact; 0 otherwise (with the reason in msg). */
int budget_verify(const budget_job *job, budget_result *res, char *msg, size_t msg_size);

#endif
