/* tools/bench/main.c -- `ltcir-bench [BENCH [options]]`: one benchmark, or every benchmark with no name. */
#include <stdio.h>

#include "bench.h"
#include "tool_args.h"

static const tool_subcommand benches[] = {
    {"simd", "the SIMD scaffold (normalise SoA vectors), every back end vs scalar (--rounds R: interleaved)", bench_simd},
    /* integration kernels */
    {"integrate", "LTC integrals of spherical triangles per back end (--rounds R: interleaved; --approx: the gradation error)", bench_integrate},
    /* mapper */
    {"mapper", "LTC mapper cost per lobe: MLP (scalar, SIMD) vs the classic LUT (--rounds R: interleaved)", bench_mapper},
    /* scene */
    {"bvh", "BVH build, primary / occlusion rays per second, visibility per 128x128 frame", bench_bvh},
    /* renderer */
    {"render", "ms per 128x128 frame per light and shadows, 1 vs 2 workers, the parts, ns per point-triangle (--quick)", bench_render},
};
#define N_BENCHES (sizeof benches / sizeof benches[0])

int main(int argc, char **argv)
{
    const tool_subcommand *b;
    size_t i;
    int rc;
    tool_cmd c = {"ltcir-bench",
                  "Speed: items/s, ns and cycles per item for the scalar reference and every supported SIMD back "
                  "end, with the ratios measured in the same run; never a pass/fail on time. Without BENCH: every "
                  "benchmark with its defaults. Exit status: 0 success, 1 failure, 2 usage error.",
                  NULL, 0, "[BENCH [options]]", 0, 0, NULL, "`ltcir-bench BENCH --help` prints a benchmark's options.",
                  benches, N_BENCHES, 0, 0};
    rc = tool_args_parse(&c, argc, argv);
    if (rc != TOOL_ARGS_RUN)
        return rc;
    if (c.argi < argc) {
        b = tool_args_find_sub(&c, argv[c.argi]);
        if (!b)
            return tool_usage_error(&c, "unknown benchmark %s", argv[c.argi]);
        return b->run(argc - c.argi, argv + c.argi);
    }
    for (i = 0; i < N_BENCHES; i++) {
        char *bench_argv[2];
        bench_argv[0] = (char *)benches[i].name;
        bench_argv[1] = NULL;
        printf("== %s ==\n", benches[i].name);
        fflush(stdout);
        rc |= benches[i].run(1, bench_argv);
    }
    return rc ? 1 : 0;
}
