/* ltcir-bench mapper -- LTC mapper cost per lobe: the MLP (scalar reference and every supported SIMD back end)
 * against the classic LUT (bilinear lookup), with and without the roughness derivatives, in one run. The
 * ratio column is against the first row (the LUT, scalar). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench.h"
#include "ltcir/ltcir.h"
#include "ltcir/mapper.h"
#include "tool_args.h"

#define BN 4096

typedef struct mapper_arg {
    ltc_mapper m;
    float th[BN], r[BN], o[7][BN], d[7][BN];
    ltc_lobe_params_soa so, sd;
    int with_d;
} mapper_arg;

static void run_once(void *p)
{
    mapper_arg *a = (mapper_arg *)p;
    ltc_mapper_eval_batch(&a->m, BN, a->th, a->r, &a->so, a->with_d ? &a->sd : NULL, NULL);
}

/* --rounds R: the MLP on every supported back end, interleaved over R rounds (see bench_rounds) */
typedef struct rounds_arg {
    mapper_arg *a;
    ltc_simd_backend be[LTC_SIMD_BACKEND_COUNT];
} rounds_arg;

static void rounds_set(void *p, int v)
{
    rounds_arg *r = (rounds_arg *)p;
    ltc_mapper_set_backend(&r->a->m, r->be[v], NULL);
}

static void rounds_run(void *p)
{
    run_once(((rounds_arg *)p)->a);
}

static void rounds_study(mapper_arg *a, int rounds)
{
    static const ltc_simd_backend order[LTC_SIMD_BACKEND_COUNT] = {LTC_SIMD_SCALAR, LTC_SIMD_SSE2, LTC_SIMD_NEON,
                                                                   LTC_SIMD_AVX2, LTC_SIMD_AVX512};
    const char *names[LTC_SIMD_BACKEND_COUNT];
    rounds_arg r;
    int nb = 0, b;
    r.a = a;
    for (b = 0; b < LTC_SIMD_BACKEND_COUNT; b++) /* in order of width */
        if (ltc_simd_supported(order[b])) {
            r.be[nb] = order[b];
            names[nb++] = ltc_simd_name(order[b]);
        }
    printf("--rounds %d: the MLP's back ends interleaved (alternating order), thread CPU time per lobe, best of\n"
           "3 x 20 ms per back end and round; median [min, max] over the rounds; ratios taken within each round,\n"
           "against the first row and against the row above\n", rounds);
    ltc_mapper_init_mlp(&a->m, NULL, NULL);
    for (a->with_d = 0; a->with_d < 2; a->with_d++)
        bench_rounds(a->with_d ? "mlp +d/dr" : "mlp", nb, names, rounds_set, rounds_run, &r, BN, rounds);
}

int bench_mapper(int argc, char **argv)
{
    mapper_arg *a;
    double base = 0.0;
    int b, wd, k;
    size_t i;
    char label[64];
    unsigned long rounds = 11;
    tool_opt opts[] = {
        TOOL_OPTION("--rounds", "R", TOOL_OPT_UINT, &rounds, 1.0, 1000.0, 0u, TOOL_OPT_OPTIONAL_VALUE, 0,
                    "interleave the MLP's back ends over R rounds: medians and ranges of the within-round ratios"),
    };
    tool_cmd c = TOOL_CMD("ltcir-bench mapper",
                          "LTC mapper cost per lobe (4096 lobes per batch call): the MLP on the scalar reference and "
                          "every supported SIMD back end against the classic LUT, with and without the roughness "
                          "derivatives.",
                          opts);
    int rc = tool_args_parse(&c, argc, argv);
    if (rc != TOOL_ARGS_RUN)
        return rc;
    a = (mapper_arg *)malloc(sizeof *a);
    if (!a)
        return 1;
    for (i = 0; i < BN; i++) { /* a fixed pseudo-random set of states */
        a->th[i] = 1.56f * (float)((i * 2654435761u) % 10007u) / 10007.0f;
        a->r[i] = (float)((i * 40503u) % 9973u) / 9973.0f;
    }
    a->so.theta_t = a->o[0]; a->so.amplitude = a->o[1]; a->so.m11 = a->o[2]; a->so.m22 = a->o[3];
    a->so.m31 = a->o[4]; a->so.fresnel_a = a->o[5]; a->so.fresnel_b = a->o[6];
    a->sd.theta_t = a->d[0]; a->sd.amplitude = a->d[1]; a->sd.m11 = a->d[2]; a->sd.m22 = a->d[3];
    a->sd.m31 = a->d[4]; a->sd.fresnel_a = a->d[5]; a->sd.fresnel_b = a->d[6];
    if (tool_args_given(&c, "--rounds")) {
        rounds_study(a, (int)rounds);
        free(a);
        return 0;
    }
    printf("mapper: %d lobes per call (batch API); MLP widths", BN);
    {
        ltc_mlp w;
        ltc_mlp_default(&w);
        for (k = 0; k <= LTC_MLP_LAYERS; k++)
            printf(" %u", w.width[k]);
        printf(" (%zu parameters); cycles are %s; ratio vs the LUT row\n", ltc_mlp_param_count(&w),
               bench_cycles_unit());
    }
    for (wd = 0; wd < 2; wd++) {
        double cyc, s;
        a->with_d = wd;
        ltc_mapper_init_lut(&a->m, NULL);
        ltc_mapper_set_backend(&a->m, LTC_SIMD_SCALAR, NULL);
        s = bench_time(run_once, a, 0.3, &cyc);
        if (wd == 0)
            base = s;
        snprintf(label, sizeof label, "lut scalar%s", wd ? " +d/dr" : "");
        bench_row(label, BN, s, cyc, base);
        for (b = 0; b < LTC_SIMD_BACKEND_COUNT; b++) {
            if (!ltc_simd_supported((ltc_simd_backend)b))
                continue;
            ltc_mapper_init_mlp(&a->m, NULL, NULL);
            ltc_mapper_set_backend(&a->m, (ltc_simd_backend)b, NULL);
            s = bench_time(run_once, a, 0.3, &cyc);
            snprintf(label, sizeof label, "mlp %s%s", ltc_simd_name((ltc_simd_backend)b), wd ? " +d/dr" : "");
            bench_row(label, BN, s, cyc, base);
        }
    }
    free(a);
    return 0;
}
