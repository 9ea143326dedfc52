/* tests/fuzz/fuzz_png.c -- libFuzzer harness for the PNG loader (both decode modes). */
#include "fuzz_common.h"
#include "ltcir/plugin_png.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    ltc_load_options opt;
    ltc_error err = {LTC_OK, ""};
    ltc_image img;
    ltc_arena *arena = ltc_fuzz_arena();
    ltc_status s;
    int mode;
    ltc_fuzz_options(&opt);
    for (mode = 0; mode < 2; mode++) {
        s = ltc_png_load_memory(data, size, (ltc_png_mode)mode, &opt, arena, &img, &err);
        ltc_fuzz_check_status(s, &err);
        if (s == LTC_OK)
            ltc_fuzz_check_image(&img);
    }
    return 0;
}
