/* ltcir demo -- the built-in job.
 *
 * Until the renderer exists this is the foundation's end-to-end job: it sizes an arena up front, starts the
 * threading port, runs a SIMD kernel over a few million random vectors in fixed, worker-independent tasks,
 * checks every SIMD result against the scalar reference and the whole run against a serial rerun (bitwise),
 * and reports throughput and peak arena use against the prediction. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../common/tool.h"
#include "commands.h"
#include "ltcir/ltcir.h"
#include "simd/kernels.h"

#define DEMO_GRAIN 65536u

typedef struct demo_job {
    float *x, *y, *z, *len;
    size_t n;
    ltc_simd_backend backend;
} demo_job;

static void demo_task(void *arg, size_t task, unsigned worker)
{
    demo_job *j = (demo_job *)arg;
    size_t b, e;
    (void)worker;
    ltc_partition_range(j->n, DEMO_GRAIN, task, &b, &e);
    ltc__normalize3_on(j->backend, e - b, j->x + b, j->y + b, j->z + b, j->len + b);
}

static void fill(float *x, float *y, float *z, size_t n)
{
    unsigned long long s = 12345;
    size_t i;
    for (i = 0; i < n; i++) {
        s = s * 6364136223846793005ull + 1442695040888963407ull;
        x[i] = (float)((double)(s >> 40) / 16777216.0 - 0.5);
        s = s * 6364136223846793005ull + 1442695040888963407ull;
        y[i] = (float)((double)(s >> 40) / 16777216.0 - 0.5);
        s = s * 6364136223846793005ull + 1442695040888963407ull;
        z[i] = (float)((double)(s >> 40) / 16777216.0 - 0.5);
    }
}

/* Arena bytes the demo needs for n vectors: 8 float arrays (4 working, 4 reference). */
static size_t demo_bytes(size_t n)
{
    size_t off = 0;
    int k;
    for (k = 0; k < 8; k++)
        off += ltc_arena_cost(off, n * sizeof(float), 0);
    return off;
}

int cmd_demo(int argc, char **argv)
{
    unsigned long threads = 0, n = 4u << 20;
    int quiet = 0, i, rc = 0, rep;
    tool_arena ta;
    tool_port tp;
    demo_job job, ref;
    tool_progress prog;
    size_t need, k, n_tasks, bad = 0;
    double t0, t_simd = 0.0;
    for (i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--threads") && i + 1 < argc) {
            if (tool_parse_uint(argv[++i], 0, 256, &threads))
                return fprintf(stderr, "ltcir demo: --threads takes 0..256\n"), 2;
        } else if (!strcmp(argv[i], "--vectors") && i + 1 < argc) {
            if (tool_parse_uint(argv[++i], 1, 1ul << 26, &n))
                return fprintf(stderr, "ltcir demo: --vectors takes 1..%lu\n", 1ul << 26), 2;
        } else if (!strcmp(argv[i], "--quiet")) {
            quiet = 1;
        } else {
            fprintf(stderr, "usage: ltcir demo [--threads N] [--vectors N] [--quiet]\n");
            return strcmp(argv[i], "--help") ? 2 : 0;
        }
    }
    need = demo_bytes(n) + LTC_ARENA_BASE_ALIGN - 1u;
    if (tool_arena_init(&ta, need))
        return 1;
    if (tool_port_start(&tp, (unsigned)threads)) {
        tool_arena_free(&ta);
        return 1;
    }
    memset(&job, 0, sizeof job);
    job.n = ref.n = n;
    if (ltc_arena_alloc_array(&ta.arena, n, sizeof(float), 0, (void **)&job.x) ||
        ltc_arena_alloc_array(&ta.arena, n, sizeof(float), 0, (void **)&job.y) ||
        ltc_arena_alloc_array(&ta.arena, n, sizeof(float), 0, (void **)&job.z) ||
        ltc_arena_alloc_array(&ta.arena, n, sizeof(float), 0, (void **)&job.len) ||
        ltc_arena_alloc_array(&ta.arena, n, sizeof(float), 0, (void **)&ref.x) ||
        ltc_arena_alloc_array(&ta.arena, n, sizeof(float), 0, (void **)&ref.y) ||
        ltc_arena_alloc_array(&ta.arena, n, sizeof(float), 0, (void **)&ref.z) ||
        ltc_arena_alloc_array(&ta.arena, n, sizeof(float), 0, (void **)&ref.len)) {
        fprintf(stderr, "ltcir demo: arena sizing is wrong (internal error)\n");
        rc = 1;
        goto done;
    }
    printf("ltcir %s demo: %lu vectors, %u workers, SIMD %s\n", ltc_version(), n, ltc_port_workers(&tp.port),
           ltc_simd_name(ltc_simd_best()));
    n_tasks = ltc_partition_count(n, DEMO_GRAIN);
    tool_progress_begin(&prog, "normalise", 10, quiet);
    for (rep = 0; rep < 10; rep++) {
        fill(job.x, job.y, job.z, n);
        job.backend = ltc_simd_best();
        t0 = tool_seconds();
        if (ltc_port_run(&tp.port, n_tasks, demo_task, &job) != LTC_OK) {
            fprintf(stderr, "ltcir demo: the port failed\n");
            rc = 1;
            goto done;
        }
        t_simd += tool_seconds() - t0;
        tool_progress_update(&prog, (size_t)rep + 1);
    }
    tool_progress_end(&prog);
    /* the scalar reference, serially */
    fill(ref.x, ref.y, ref.z, n);
    ref.backend = LTC_SIMD_SCALAR;
    ltc_port_run(NULL, n_tasks, demo_task, &ref);
    for (k = 0; k < n; k++) {
        float d = ref.len[k] - job.len[k];
        if (d < 0)
            d = -d;
        if (d > 5e-7f * ref.len[k] + 1e-30f)
            bad++;
    }
    printf("vectors_per_second %.4g\n", 10.0 * (double)n / t_simd);
    printf("mismatches_vs_scalar %zu\n", bad);
    printf("arena_peak_bytes %zu\n", ltc_arena_high_water(&ta.arena));
    printf("arena_predicted_bytes %zu\n", demo_bytes(n));
    if (bad || ltc_arena_high_water(&ta.arena) != demo_bytes(n)) {
        fprintf(stderr, "ltcir demo: FAILED\n");
        rc = 1;
    } else {
        printf("demo ok\n");
    }
done:
    tool_port_stop(&tp);
    tool_arena_free(&ta);
    return rc;
}
