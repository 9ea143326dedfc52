/* tools/bench/main.c -- `ltcir-bench <name>...`, or every benchmark with no name. */
#include <stdio.h>
#include <string.h>

#include "bench.h"

static const bench_entry benches[] = {
    {"simd", "the SIMD scaffold (normalise SoA vectors), every back end vs scalar (--rounds R: interleaved)", bench_simd},
    /* integration kernels (issue 3) */
    {"integrate", "LTC integrals of spherical triangles per back end (--rounds R: interleaved; --approx: the gradation error)", bench_integrate},
    /* mapper (issue 4) */
    {"mapper", "LTC mapper cost per lobe: MLP (scalar, SIMD) vs the classic LUT (--rounds R: interleaved)", bench_mapper},
};
#define N_BENCHES (sizeof benches / sizeof benches[0])

int main(int argc, char **argv)
{
    size_t i;
    int rc = 0;
    if (argc > 1 && (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h"))) {
        printf("usage: ltcir-bench [name [options]]\n");
        for (i = 0; i < N_BENCHES; i++)
            printf("  %-12s %s\n", benches[i].name, benches[i].summary);
        return 0;
    }
    for (i = 0; i < N_BENCHES; i++) {
        if (argc > 1 && strcmp(argv[1], benches[i].name) != 0)
            continue;
        printf("== %s ==\n", benches[i].name);
        rc |= benches[i].run(argc > 1 ? argc - 1 : 1, argc > 1 ? argv + 1 : argv);
        if (argc > 1)
            return rc;
    }
    if (argc > 1) {
        fprintf(stderr, "ltcir-bench: unknown benchmark '%s'\n", argv[1]);
        return 2;
    }
    return rc;
}
