/* ltcir version (also ltcir --version) */
#include <stdio.h>

#include "commands.h"
#include "ltcir/ltcir.h"
#include "tool_args.h"

int cmd_version(int argc, char **argv)
{
    int b, rc;
    tool_cmd c = TOOL_CMD_NO_OPTIONS("ltcir version",
                                     "Prints `ltcir VERSION`, then `simd_best NAME` (the back end this CPU runs) and "
                                     "`simd_built NAME...` (the back ends in this build).");
    rc = tool_args_parse(&c, argc, argv);
    if (rc != TOOL_ARGS_RUN)
        return rc;
    printf("ltcir %s\n", ltc_version());
    printf("simd_best %s\n", ltc_simd_name(ltc_simd_best()));
    printf("simd_built");
    for (b = 0; b < LTC_SIMD_BACKEND_COUNT; b++)
        if (ltc_simd_built((ltc_simd_backend)b))
            printf(" %s", ltc_simd_name((ltc_simd_backend)b));
    printf("\n");
    return 0;
}
