/* tests/fuzz/fuzz_jpeg.c -- libFuzzer harness for the JPEG loader (both decode modes, with the clip flags and
 * EXIF) and, for inputs that are not a JPEG, the EXIF (TIFF) parser on its own. */
#include "fuzz_common.h"
#include "ltcir/plugin_jpeg.h"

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
    if (size < 2 || data[0] != 0xff || data[1] != 0xd8) {
        ltc_exif ex;
        s = ltc_exif_parse(data, size, &ex, &err);
        ltc_fuzz_check_status(s, &err);
        LTC_FUZZ_ASSERT(!(ex.present & LTC_EXIF_ORIENTATION) || (ex.orientation >= 1 && ex.orientation <= 8));
        LTC_FUZZ_ASSERT(!(ex.present & LTC_EXIF_EXPOSURE_TIME) || ex.exposure_time > 0.0f);
        return 0;
    }
    for (mode = 0; mode < 2; mode++) {
        s = ltc_jpeg_load_memory(data, size, (ltc_ldr_mode)mode, &opt, arena, &img, mode ? NULL : &ldr, &err);
        ltc_fuzz_check_status(s, &err);
        if (s == LTC_OK) {
            size_t i, n = (size_t)img.width * img.height;
            uint32_t sat = 0, black = 0;
            ltc_fuzz_check_image(&img);
            LTC_FUZZ_ASSERT(img.channels == 1 || img.channels == 3);
            if (!mode) {
                LTC_FUZZ_ASSERT(ldr.clip != NULL);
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
