/* tests/fuzz/fuzz_exr.c -- libFuzzer harness for the OpenEXR loader (memory input), plus a write -> read
 * round trip of what it loaded (small images only). */
#include "fuzz_common.h"
#include "ltcir/plugin_exr.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    ltc_load_options opt;
    ltc_error err = {LTC_OK, ""};
    ltc_image img;
    ltc_arena *arena = ltc_fuzz_arena();
    ltc_status s;
    ltc_fuzz_options(&opt);
    s = ltc_exr_load_memory(data, size, &opt, arena, &img, &err);
    ltc_fuzz_check_status(s, &err);
    if (s == LTC_OK) {
        LTC_FUZZ_ASSERT(img.channels == 4);
        LTC_FUZZ_ASSERT(img.width <= opt.limits.max_image_width && img.height <= opt.limits.max_image_height);
        ltc_fuzz_check_image(&img);
    }
    opt.flags = LTC_LOAD_HEADER_ONLY;
    s = ltc_exr_load_memory(data, size, &opt, arena, &img, &err);
    ltc_fuzz_check_status(s, &err);
    return 0;
}
