/* tests/fuzz/fuzz_obj.c -- libFuzzer harness for the OBJ reader (tinyobjloader behind ltc_obj_load_memory). An
 * input holding the line "@@mtl" is split there: the rest is what every mtllib name opens (a memory .mtl), and
 * every texture name ending in .png opens a small valid PNG, so materials and textures run too. */
#include "fuzz_common.h"
#include "ltcir/plugin_file.h"
#include "ltcir/plugin_obj.h"
#include "ltcir/plugin_png.h"

static void *tex_png;
static size_t tex_png_size;
static const uint8_t *mtl_data;
static size_t mtl_size;

static ltc_status fake_open(void *user, const char *rel, ltc_io *out, ltc_error *err)
{
    size_t n;
    int png;
    (void)user;
    if (!ltc_path_is_contained(rel))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "refusing '%s'", rel);
    n = strlen(rel);
    png = n >= 4 && strcmp(rel + n - 4, ".png") == 0;
    if (!png && !mtl_data)
        return ltc_error_set(err, LTC_ERR_IO, "%s: no such file", rel);
    ltc_fuzz_open_memory(out, png ? tex_png : mtl_data, png ? tex_png_size : mtl_size, rel);
    return LTC_OK;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    ltc_load_options opt;
    ltc_error err = {LTC_OK, ""};
    ltc_mesh m;
    ltc_io io;
    ltc_arena *arena = ltc_fuzz_arena();
    ltc_status s;
    size_t i, obj_size = size;
    if (!tex_png) {
        static float px[4 * 4 * 3];
        ltc_image img;
        for (i = 0; i < 4 * 4 * 3; i++)
            px[i] = (float)(i % 5) / 4.0f;
        img.width = img.height = 4;
        img.channels = 3;
        img.encoding = LTC_IMAGE_SRGB;
        img.data = px;
        if (ltc_png_encode(&img, &tex_png, &tex_png_size, NULL) != LTC_OK)
            abort();
    }
    mtl_data = NULL;
    mtl_size = 0;
    for (i = 0; i + 6 <= size; i++)
        if (memcmp(data + i, "\n@@mtl", 6) == 0) {
            obj_size = i + 1;
            mtl_data = data + i + 6;
            mtl_size = size - i - 6;
            break;
        }
    memset(&io, 0, sizeof io);
    io.version = LTC_PLUGIN_ABI_VERSION;
    io.name = "fuzz.obj";
    io.open = fake_open;
    ltc_fuzz_options(&opt);
    s = ltc_obj_load_memory(data, obj_size, "fuzz.obj", &io, &opt, arena, &m, &err);
    ltc_fuzz_check_status(s, &err);
    if (s == LTC_OK)
        ltc_fuzz_check_mesh(&m);
    return 0;
}
