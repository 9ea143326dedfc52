/* tests/fuzz/fuzz_colmap.c -- libFuzzer harness for the COLMAP reader. The input is one byte of mode (bit 0:
 * binary files; bit 1: LTC_LOAD_SKIP_FRAMES; bit 2: LTC_LOAD_ALPHA_MASK; bit 3: a similarity and bits 4-5 the
 * world up), a 4-byte little-endian length L, the cameras file (L bytes) and the images file (the rest). Every
 * image name that stays inside the folder opens a small valid 8 x 8 JPEG held in memory, every mask name
 * NAME.png an 8 x 8 PNG, so frame loading, size checks and masks all run (seeds: tests/fuzz/corpus/colmap/,
 * made by make_colmap_seeds.sh). */
#include "fuzz_common.h"
#include "ltcir/plugin_colmap.h"
#include "ltcir/plugin_file.h"
#include "ltcir/plugin_jpeg.h"
#include "ltcir/plugin_png.h"

static void *frame_jpg, *mask_png;
static size_t frame_jpg_size, mask_png_size;

static ltc_status fake_open(void *user, const char *rel, ltc_io *out, ltc_error *err)
{
    size_t n;
    int mask = user != NULL;
    if (!ltc_path_is_contained(rel))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "refusing '%s'", rel);
    n = strlen(rel);
    if (mask ? (n < 4 || strcmp(rel + n - 4, ".png") != 0) : (n < 4 || strcmp(rel + n - 4, ".jpg") != 0))
        return ltc_error_set(err, LTC_ERR_IO, "%s: no such file", rel);
    ltc_fuzz_open_memory(out, mask ? mask_png : frame_jpg, mask ? mask_png_size : frame_jpg_size, rel);
    return LTC_OK;
}

static void make_files(void)
{
    static float px[8 * 8 * 3], m[8 * 8];
    ltc_image img;
    int i;
    for (i = 0; i < 8 * 8 * 3; i++)
        px[i] = (float)(i % 7) / 6.0f;
    for (i = 0; i < 8 * 8; i++)
        m[i] = (float)(i % 2);
    img.width = img.height = 8;
    img.channels = 3;
    img.encoding = LTC_IMAGE_LINEAR;
    img.data = px;
    if (ltc_jpeg_encode(&img, 90, &frame_jpg, &frame_jpg_size, NULL) != LTC_OK)
        abort();
    img.channels = 1;
    img.data = m;
    if (ltc_png_encode(&img, &mask_png, &mask_png_size, NULL) != LTC_OK)
        abort();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static int mask_tag;
    ltc_load_options opt;
    ltc_error err = {LTC_OK, ""};
    ltc_dataset ds;
    ltc_io images, masks;
    ltc_colmap_options copt;
    ltc_colmap_summary sum;
    ltc_arena *arena = ltc_fuzz_arena();
    ltc_status s;
    uint32_t i, len;
    uint8_t mode;
    if (!frame_jpg)
        make_files();
    if (size < 5)
        return 0;
    mode = data[0];
    len = (uint32_t)data[1] | (uint32_t)data[2] << 8 | (uint32_t)data[3] << 16 | (uint32_t)data[4] << 24;
    data += 5, size -= 5;
    if (len > size)
        len = (uint32_t)size;
    memset(&images, 0, sizeof images);
    images.version = LTC_PLUGIN_ABI_VERSION;
    images.name = "images";
    images.open = fake_open;
    masks = images;
    masks.name = "masks";
    masks.user = &mask_tag;
    ltc_fuzz_options(&opt);
    opt.flags = ((mode & 2) ? LTC_LOAD_SKIP_FRAMES : 0u) | ((mode & 4) ? LTC_LOAD_ALPHA_MASK : 0u);
    memset(&copt, 0, sizeof copt);
    if (mode & 8) {
        static const double sim[16] = {0, -2, 0, 1, 2, 0, 0, -3, 0, 0, 2, 0.5, 0, 0, 0, 1};
        memcpy(copt.similarity, sim, sizeof sim);
        copt.has_similarity = 1;
    }
    copt.world_up = (uint32_t)(mode >> 4) & 3u;
    s = ltc_colmap_load_memory(data, len, data + len, size - len, mode & 1, NULL, &images, &masks, &copt, &opt, arena,
                               &ds, &sum, &err);
    ltc_fuzz_check_status(s, &err);
    if (s == LTC_OK) {
        LTC_FUZZ_ASSERT(ds.frame_count >= 1);
        for (i = 0; i < ds.frame_count; i++) {
            const ltc_frame *f = &ds.frames[i];
            LTC_FUZZ_ASSERT(ltc_camera_validate(&f->camera, NULL) == LTC_OK);
            LTC_FUZZ_ASSERT(f->file_path != NULL);
            if (!(mode & 2)) {
                LTC_FUZZ_ASSERT(f->image.width == f->camera.width && f->image.height == f->camera.height);
                ltc_fuzz_check_image(&f->image);
                if (f->mask.data) {
                    LTC_FUZZ_ASSERT(f->mask.width == f->image.width && f->mask.channels == 1);
                    ltc_fuzz_check_image(&f->mask);
                }
            }
        }
    }
    return 0;
}
