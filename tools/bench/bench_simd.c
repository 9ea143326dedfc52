/* ltcir-bench simd -- the SIMD scaffold's normalise kernel, per back end. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench.h"
#include "ltcir/ltcir.h"
#include "simd/kernels.h"
#include "tool_args.h"

#define BN 4096

typedef struct simd_arg {
    ltc_simd_backend backend;
    ltc_simd_backend be[LTC_SIMD_BACKEND_COUNT]; /* --rounds: the supported back ends in order of width */
    float x[BN], y[BN], z[BN], l[BN];
    float sx[BN], sy[BN], sz[BN];
} simd_arg;

static void run_once(void *p)
{
    simd_arg *a = (simd_arg *)p;
    /* restore the un-normalised inputs so each call does the same work */
    memcpy(a->x, a->sx, sizeof a->x);
    memcpy(a->y, a->sy, sizeof a->y);
    memcpy(a->z, a->sz, sizeof a->z);
    ltc__normalize3_on(a->backend, BN, a->x, a->y, a->z, a->l);
}

static void rounds_set(void *p, int v)
{
    simd_arg *a = (simd_arg *)p;
    a->backend = a->be[v];
}

int bench_simd(int argc, char **argv)
{
    simd_arg *a;
    double scalar_s = 0.0;
    int b, rc;
    size_t i;
    unsigned long rounds = 11;
    tool_opt opts[] = {
        TOOL_OPTION("--rounds", "R", TOOL_OPT_UINT, &rounds, 1.0, 1000.0, 0u, TOOL_OPT_OPTIONAL_VALUE, 0,
                    "interleave the back ends over R rounds: medians and ranges of the within-round ratios"),
    };
    tool_cmd c = TOOL_CMD("ltcir-bench simd",
                          "The SIMD scaffold's normalise kernel (4096 SoA vectors per call), every supported back end "
                          "against scalar.",
                          opts);
    rc = tool_args_parse(&c, argc, argv);
    if (rc != TOOL_ARGS_RUN)
        return rc;
    a = (simd_arg *)malloc(sizeof *a);
    if (!a)
        return 1;
    for (i = 0; i < BN; i++) {
        a->sx[i] = (float)(i % 7) - 3.0f;
        a->sy[i] = (float)(i % 5) + 0.5f;
        a->sz[i] = (float)(i % 3) - 1.0f;
    }
    if (tool_args_given(&c, "--rounds")) { /* interleaved, see bench_rounds */
        static const ltc_simd_backend order[LTC_SIMD_BACKEND_COUNT] = {LTC_SIMD_SCALAR, LTC_SIMD_SSE2, LTC_SIMD_NEON,
                                                                       LTC_SIMD_AVX2, LTC_SIMD_AVX512};
        const char *names[LTC_SIMD_BACKEND_COUNT];
        int nb = 0;
        for (b = 0; b < LTC_SIMD_BACKEND_COUNT; b++)
            if (ltc_simd_supported(order[b])) {
                a->be[nb] = order[b];
                names[nb++] = ltc_simd_name(order[b]);
            }
        printf("--rounds: back ends interleaved, thread CPU time per vector (with the memcpy refill), median [min, max]\n");
        bench_rounds("normalise3", nb, names, rounds_set, run_once, a, BN, (int)rounds);
        free(a);
        return 0;
    }
    printf("normalise3 (SoA, %d vectors per call, includes a memcpy refill of the inputs); cycles are %s\n", BN,
           bench_cycles_unit());
    for (b = 0; b < LTC_SIMD_BACKEND_COUNT; b++) {
        double cyc, s;
        if (!ltc_simd_supported((ltc_simd_backend)b))
            continue;
        a->backend = (ltc_simd_backend)b;
        s = bench_time(run_once, a, 0.3, &cyc);
        if (b == LTC_SIMD_SCALAR)
            scalar_s = s;
        bench_row(ltc_simd_name((ltc_simd_backend)b), BN, s, cyc, scalar_s);
    }
    free(a);
    return 0;
}
