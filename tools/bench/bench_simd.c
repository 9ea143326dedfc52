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

int bench_simd(int argc, char **argv)
{
    simd_arg *a;
    double scalar_s = 0.0;
    int b;
    size_t i;
    tool_cmd c = TOOL_CMD_NO_OPTIONS("ltcir-bench simd",
                                     "The SIMD scaffold's normalise kernel (4096 SoA vectors per call), every "
                                     "supported back end against scalar.");
    int rc = tool_args_parse(&c, argc, argv);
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
