/* tests/fuzz/fuzz_png.c -- libFuzzer harness for the PNG loader (both decode modes; the clip flags in the
 * linearising one, counted again). */
#include "fuzz_common.h"
#include "ltcir/plugin_png.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    ltc_load_options opt;
    ltc_error err = {LTC_OK, ""};
    ltc_image img;
    ltc_ldr_info ldr;
    ltc_arena *arena = ltc_fuzz_arena();
    ltc_status s;
    int mode;
    ltc_fuzz_options(&opt);
    for (mode = 0; mode < 2; mode++) {
        s = ltc_png_load_ldr(data, size, (ltc_png_mode)mode, &opt, arena, &img, mode ? NULL : &ldr, &err);
        ltc_fuzz_check_status(s, &err);
        if (s == LTC_OK) {
            ltc_fuzz_check_image(&img);
            if (!mode) {
                size_t i, n = (size_t)img.width * img.height;
                uint32_t sat = 0, black = 0;
                LTC_FUZZ_ASSERT(ldr.clip != NULL && (ldr.bits == 8 || ldr.bits == 16));
                for (i = 0; i < n; i++) {
                    sat += (ldr.clip[i] & LTC_CLIP_SATURATED) != 0;
                    black += (ldr.clip[i] & LTC_CLIP_BLACK) != 0;
                }
                LTC_FUZZ_ASSERT(sat == ldr.saturated_count && black == ldr.black_count);
            }
        }
    }
    return 0;
}
