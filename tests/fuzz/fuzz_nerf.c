/* tests/fuzz/fuzz_nerf.c -- libFuzzer harness for the dataset reader: the input is the transforms JSON; every
 * frame name that stays inside the folder opens a small valid 2 x 2 image held in memory (made once with the
 * writers): NAME.exr an RGBA EXR, NAME.jpg a JPEG, NAME.png a grey PNG (a mask, or a frame), so path
 * resolution, frame loading, clip flags, masks and the camera checks all run; a second pass skips the frames,
 * a third takes the alpha as the mask. */
#include "fuzz_common.h"
#include "ltcir/plugin_exr.h"
#include "ltcir/plugin_file.h"
#include "ltcir/plugin_jpeg.h"
#include "ltcir/plugin_nerf.h"
#include "ltcir/plugin_png.h"

static void *frame_exr, *frame_jpg, *mask_png;
static size_t frame_exr_size, frame_jpg_size, mask_png_size;

static int ends_with(const char *s, size_t n, const char *ext)
{
    return n >= 4 && strcmp(s + n - 4, ext) == 0;
}

static ltc_status fake_open(void *user, const char *rel, ltc_io *out, ltc_error *err)
{
    size_t n;
    (void)user;
    if (!ltc_path_is_contained(rel))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "refusing '%s'", rel);
    n = strlen(rel);
    if (ends_with(rel, n, ".exr"))
        ltc_fuzz_open_memory(out, frame_exr, frame_exr_size, "frame.exr");
    else if (ends_with(rel, n, ".jpg"))
        ltc_fuzz_open_memory(out, frame_jpg, frame_jpg_size, "frame.jpg");
    else if (ends_with(rel, n, ".png"))
        ltc_fuzz_open_memory(out, mask_png, mask_png_size, "mask.png");
    else
        return ltc_error_set(err, LTC_ERR_IO, "%s: no such file", rel);
    return LTC_OK;
}

static void make_frame(void)
{
    static float px[2 * 2 * 4] = {1, 0, 0, 1, 0, 1, 0, 1, 0, 0, 1, 1, 1, 1, 1, 0.5f};
    static float rgb[2 * 2 * 3] = {1, 0, 0, 0, 1, 0, 0, 0, 0, 1, 1, 1}, grey[4] = {1, 0, 1, 0.25f};
    ltc_image img;
    ltc_writer w;
    img.width = img.height = 2;
    img.channels = 4;
    img.encoding = LTC_IMAGE_LINEAR;
    img.data = px;
    if (ltc_memory_writer_open(&w, &frame_exr, &frame_exr_size, NULL) != LTC_OK ||
        ltc_exr_write(&img, NULL, &w, NULL) != LTC_OK)
        abort();
    img.channels = 3;
    img.data = rgb;
    if (ltc_jpeg_encode(&img, 90, &frame_jpg, &frame_jpg_size, NULL) != LTC_OK)
        abort();
    img.channels = 1;
    img.data = grey;
    if (ltc_png_encode(&img, &mask_png, &mask_png_size, NULL) != LTC_OK)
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
    for (pass = 0; pass < 3; pass++) {
        opt.flags = pass == 1 ? LTC_LOAD_SKIP_FRAMES : pass == 2 ? LTC_LOAD_ALPHA_MASK : 0u;
        s = ltc_nerf_load(data, size, &io, &opt, arena, &ds, &err);
        ltc_fuzz_check_status(s, &err);
        if (s == LTC_OK) {
            int same = 1;
            LTC_FUZZ_ASSERT(ds.frame_count >= 1 && (ds.width == 0) == (ds.height == 0));
            for (i = 1; i < ds.frame_count; i++)
                same &= ds.frames[i].camera.width == ds.frames[0].camera.width &&
                        ds.frames[i].camera.height == ds.frames[0].camera.height;
            /* one size for all: that size; frames of several sizes: 0 x 0 */
            LTC_FUZZ_ASSERT(same ? ds.width == ds.frames[0].camera.width : ds.width == 0);
            for (i = 0; i < ds.frame_count; i++) {
                LTC_FUZZ_ASSERT(ltc_camera_validate(&ds.frames[i].camera, NULL) == LTC_OK);
                if (pass != 1) {
                    const ltc_frame *f = &ds.frames[i];
                    LTC_FUZZ_ASSERT(f->image.width == f->camera.width && f->image.height == f->camera.height);
                    LTC_FUZZ_ASSERT(!ds.width || f->image.width == ds.width);
                    ltc_fuzz_check_image(&f->image);
                    if (f->mask.data) {
                        LTC_FUZZ_ASSERT(f->mask.width == f->image.width && f->mask.channels == 1);
                        ltc_fuzz_check_image(&f->mask);
                    }
                }
            }
        }
    }
    return 0;
}
