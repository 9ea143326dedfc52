/* ltcir version */
#include <stdio.h>

#include "commands.h"
#include "ltcir/ltcir.h"

int cmd_version(int argc, char **argv)
{
    int b;
    (void)argc, (void)argv;
    printf("ltcir %s\n", ltc_version());
    printf("simd_best %s\n", ltc_simd_name(ltc_simd_best()));
    printf("simd_built");
    for (b = 0; b < LTC_SIMD_BACKEND_COUNT; b++)
        if (ltc_simd_built((ltc_simd_backend)b))
            printf(" %s", ltc_simd_name((ltc_simd_backend)b));
    printf("\n");
    return 0;
}
