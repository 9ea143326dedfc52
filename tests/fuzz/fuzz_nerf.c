/* tests/fuzz/fuzz_nerf.c -- libFuzzer harness for the dataset reader: the input is the transforms JSON; every
 * frame name that stays inside the folder opens a small valid EXR held in memory (made once with the EXR
 * writer), so path resolution, frame loading and the camera checks all run. */
#include "fuzz_common.h"
#include "ltcir/plugin_exr.h"
#include "ltcir/plugin_file.h"
#include "ltcir/plugin_nerf.h"

static void *frame_exr;
static size_t frame_exr_size;

static ltc_status fake_open(void *user, const char *rel, ltc_io *out, ltc_error *err)
{
    size_t n;
    (void)user;
    if (!ltc_path_is_contained(rel))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "refusing '%s'", rel);
    n = strlen(rel);
    if (n < 4 || strcmp(rel + n - 4, ".exr") != 0)
        return ltc_error_set(err, LTC_ERR_IO, "%s: no such file", rel);
    ltc_fuzz_open_memory(out, frame_exr, frame_exr_size, "frame.exr");
    return LTC_OK;
}

static void make_frame(void)
{
    static float px[2 * 2 * 4] = {1, 0, 0, 1, 0, 1, 0, 1, 0, 0, 1, 1, 1, 1, 1, 0.5f};
    ltc_image img;
    ltc_writer w;
    img.width = img.height = 2;
    img.channels = 4;
    img.encoding = LTC_IMAGE_LINEAR;
    img.data = px;
    if (ltc_memory_writer_open(&w, &frame_exr, &frame_exr_size, NULL) != LTC_OK ||
        ltc_exr_write(&img, NULL, &w, NULL) != LTC_OK)
        abort();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    ltc_load_options opt;
    ltc_error err = {LTC_OK, ""};
    ltc_dataset ds;
    ltc_io io;
    ltc_arena *arena = ltc_fuzz_arena();
    ltc_status s;
    uint32_t i;
    int pass;
    if (!frame_exr)
        make_frame();
    memset(&io, 0, sizeof io);
    io.version = LTC_PLUGIN_ABI_VERSION;
    io.name = "transforms.json";
    io.open = fake_open;
    ltc_fuzz_options(&opt);
    for (pass = 0; pass < 2; pass++) {
        opt.flags = pass ? LTC_LOAD_SKIP_FRAMES : 0;
        s = ltc_nerf_load(data, size, &io, &opt, arena, &ds, &err);
        ltc_fuzz_check_status(s, &err);
        if (s == LTC_OK) {
            LTC_FUZZ_ASSERT(ds.frame_count >= 1 && ds.width && ds.height);
            for (i = 0; i < ds.frame_count; i++) {
                LTC_FUZZ_ASSERT(ltc_camera_validate(&ds.frames[i].camera, NULL) == LTC_OK);
                if (!pass) {
                    LTC_FUZZ_ASSERT(ds.frames[i].image.width == ds.width);
                    ltc_fuzz_check_image(&ds.frames[i].image);
                }
            }
        }
    }
    return 0;
}
