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

int bench_mapper(int argc, char **argv)
{
    mapper_arg *a;
    double base = 0.0;
    int b, wd, k;
    size_t i;
    char label[64];
    tool_cmd c = TOOL_CMD_NO_OPTIONS("ltcir-bench mapper",
                                     "LTC mapper cost per lobe (4096 lobes per batch call): the MLP on the scalar "
                                     "reference and every supported SIMD back end against the classic LUT, with and "
                                     "without the roughness derivatives.");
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
