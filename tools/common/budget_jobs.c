/* tools/common/budget_jobs.c -- the typical jobs whose arena bytes ltcir documents (`ltcir budget`).
 * Each job runs entirely inside the arena it is given and reports the first failing status; its `bytes`
 * function uses the library's own sizing functions, never a measured constant. */
#include "budget.h"

#include <string.h>

#include "simd/kernels.h"

/* ---- foundation: normalise a batch of SoA vectors (the demo's kernel) ----------------------------- */
typedef struct vec_cfg {
    size_t n;
} vec_cfg;

static size_t vec_bytes(const void *cfg)
{
    size_t n = ((const vec_cfg *)cfg)->n, off = 0;
    int k;
    for (k = 0; k < 4; k++)
        off += ltc_arena_cost(off, n * sizeof(float), 0);
    return off;
}

static ltc_status vec_run(ltc_arena *a, const void *cfg)
{
    size_t n = ((const vec_cfg *)cfg)->n, i;
    float *v[4];
    int k;
    for (k = 0; k < 4; k++) {
        ltc_status st = ltc_arena_alloc_array(a, n, sizeof(float), 0, (void **)&v[k]);
        if (st != LTC_OK)
            return st;
    }
    for (i = 0; i < n; i++) {
        v[0][i] = (float)i;
        v[1][i] = 1.0f;
        v[2][i] = -2.0f;
    }
    ltc__normalize3_scalar(n, v[0], v[1], v[2], v[3]);
    return LTC_OK;
}

static const vec_cfg vec_4096 = {4096};

static const budget_job jobs[] = {
    {"normalize_4096", "normalise 4096 SoA 3-vectors with their lengths (the foundation's demo kernel)",
     vec_bytes, vec_run, &vec_4096},
    /* integration kernels (issue 3), mapper (issue 4): their jobs go here */
};

size_t budget_job_count(void) { return sizeof jobs / sizeof jobs[0]; }

const budget_job *budget_job_at(size_t i) { return i < budget_job_count() ? &jobs[i] : NULL; }
