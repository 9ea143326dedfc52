/* A downstream program of a double build (tests/consumer/run.sh compiles it with nothing but
 * `pkg-config --cflags --libs ltcir`): the umbrella header alone must declare the inversion and the metrics,
 * because the installed ltcir/config.h says core has its double-precision paths -- no -DLTC_CORE_DOUBLE. */
#include <stdio.h>

#include <ltcir/ltcir.h>
#ifndef LTC_CORE_DOUBLE
#  error "ltcir/ltcir.h did not define LTC_CORE_DOUBLE from ltcir/config.h in a double build"
#endif
#ifndef LTCIR_INVERT_H
#  error "ltcir/ltcir.h did not include ltcir/invert.h in a double build"
#endif
#include <ltcir/invert.h> /* and directly, after the umbrella: include guards */
#include <ltcir/metrics.h>

int main(void)
{
    ltc_invert_config cfg;
    ltc_error err;
    size_t compare = ltc_image_compare_bytes(16, 8);
    ltc_invert_config_init(&cfg);
    if (ltc_invert_config_validate(&cfg, &err) != LTC_OK) {
        fprintf(stderr, "consumer_invert: the default configuration is refused: %s\n", err.message);
        return 1;
    }
    cfg.tex_res = 1; /* below the documented 4..4096: the library must say so */
    if (ltc_invert_config_validate(&cfg, &err) == LTC_OK) {
        fprintf(stderr, "consumer_invert: tex_res 1 accepted\n");
        return 1;
    }
    printf("consumer_invert: ltcir %s (%s), double paths: inversion (tex_res 1 refused: %s), metrics (compare "
           "16x8: %zu bytes), SIMD built: %s\n",
           ltc_version(), LTC_CONFIG_VERSION_STRING, err.message, compare, LTC_CONFIG_SIMD_BACKENDS);
    return compare > 0 ? 0 : 1;
}
