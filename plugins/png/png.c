/* plugins/png/png.c -- PNG read/write with libpng's simplified API, results in arena memory. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <png.h>

#include "ltcir/ltcir.h"
#include "ltcir/plugin_file.h"
#include "ltcir/plugin_png.h"

#define PNG_PLUGIN_VERSION 1u

static const unsigned char png_magic[8] = {0x89, 'P', 'N', 'G', 0x0d, 0x0a, 0x1a, 0x0a};

/* 1 when the chunks before the first IDAT include colour-space information (gAMA, sRGB, iCCP, cHRM): then
 * libpng's 16-bit linear output is decoded through it; without, libpng takes 16-bit samples for linear
 * values and returns the stored codes. Stops at a chunk that leaves the data. */
static int has_colorspace_chunk(const unsigned char *p, size_t n)
{
    size_t o = 8;
    while (n >= 12 && o <= n - 12) {
        uint32_t len = (uint32_t)p[o] << 24 | (uint32_t)p[o + 1] << 16 | (uint32_t)p[o + 2] << 8 | p[o + 3];
        const unsigned char *t = p + o + 4;
        if (memcmp(t, "IDAT", 4) == 0)
            return 0;
        if (memcmp(t, "gAMA", 4) == 0 || memcmp(t, "sRGB", 4) == 0 || memcmp(t, "iCCP", 4) == 0 ||
            memcmp(t, "cHRM", 4) == 0)
            return 1;
        if (len > n - o - 12)
            return 0;
        o += 12u + (size_t)len;
    }
    return 0;
}

/* the clip flags of one pixel's colour channels (alpha excluded) against the top code `top` */
static void clip_pixel(ltc_ldr_info *ldr, size_t pixel, const uint32_t *code, uint32_t colour, uint32_t top)
{
    uint32_t c, any_hi = 0, all_lo = 1;
    for (c = 0; c < colour; c++) {
        any_hi |= code[c] >= top;
        all_lo &= code[c] == 0;
    }
    ldr->clip[pixel] = (uint8_t)((any_hi ? LTC_CLIP_SATURATED : 0u) | (all_lo ? LTC_CLIP_BLACK : 0u));
    ldr->saturated_count += any_hi;
    ldr->black_count += all_lo;
}

ltc_status ltc_png_load_memory(const void *data, size_t size, ltc_png_mode mode, const ltc_load_options *opt,
                               ltc_arena *arena, ltc_image *out, ltc_error *err)
{
    return ltc_png_load_ldr(data, size, mode, opt, arena, out, NULL, err);
}

ltc_status ltc_png_load_ldr(const void *data, size_t size, ltc_png_mode mode, const ltc_load_options *opt,
                            ltc_arena *arena, ltc_image *out, ltc_ldr_info *ldr, ltc_error *err)
{
    png_image im;
    ltc_load_limits lim;
    uint32_t channels, c;
    size_t n, i;
    int sixteen, decode16 = 0;
    ltc_status s;
    unsigned char *tmp = NULL;
    void *p = NULL;
    ltc_arena_mark mark;
    float lut[256];
    if (!data || !out || (!arena && !(opt && (opt->flags & LTC_LOAD_HEADER_ONLY))))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "png: NULL argument");
    memset(out, 0, sizeof *out);
    if (ldr)
        memset(ldr, 0, sizeof *ldr);
    ltc_load_limits_resolve(opt ? &opt->limits : NULL, &lim);
    if ((uint64_t)size > lim.max_file_bytes)
        return ltc_error_set(err, LTC_ERR_LIMIT, "png: %zu bytes exceed the file limit", size);
    if (size < 8 || memcmp(data, png_magic, 8) != 0)
        return ltc_error_set(err, LTC_ERR_FORMAT, "png: not a PNG file (bad signature)");
    memset(&im, 0, sizeof im);
    im.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_memory(&im, data, size))
        return ltc_error_set(err, LTC_ERR_FORMAT, "png: %s", im.message);
    if (im.width == 0 || im.height == 0 || im.width > lim.max_image_width || im.height > lim.max_image_height ||
        (uint64_t)im.width * im.height > lim.max_image_pixels) {
        s = ltc_error_set(err, im.width && im.height ? LTC_ERR_LIMIT : LTC_ERR_FORMAT,
                          "png: %ux%u pixels outside the image limits", (unsigned)im.width, (unsigned)im.height);
        png_image_free(&im);
        return s;
    }
    channels = ((im.format & PNG_FORMAT_FLAG_COLOR) ? 3u : 1u) + ((im.format & PNG_FORMAT_FLAG_ALPHA) ? 1u : 0u);
    /* A 16-bit file read as 8-bit output would be taken for linear data and sRGB-encoded by libpng (8 bits
     * lost); it is read as libpng's 16-bit linear format instead: the stored values when the file has no
     * colour-space chunk (then sRGB-decoded here for LTC_PNG_LINEARIZE, as 8-bit files are), libpng's linear
     * decoding through its gAMA / sRGB / iCCP / cHRM otherwise; colour comes premultiplied by alpha, which is
     * undone below. */
    sixteen = (im.format & PNG_FORMAT_FLAG_LINEAR) != 0;
    if (sixteen && mode == LTC_PNG_LINEARIZE)
        decode16 = !has_colorspace_chunk((const unsigned char *)data, size);
    im.format = (channels == 1) ? PNG_FORMAT_GRAY
              : (channels == 2) ? PNG_FORMAT_GA
              : (channels == 3) ? PNG_FORMAT_RGB
                                : PNG_FORMAT_RGBA;
    if (sixteen)
        im.format |= PNG_FORMAT_FLAG_LINEAR;
    if (opt && (opt->flags & LTC_LOAD_HEADER_ONLY)) {
        out->width = im.width;
        out->height = im.height;
        out->channels = channels;
        out->encoding = mode == LTC_PNG_CODE_VALUES ? LTC_IMAGE_SRGB : LTC_IMAGE_LINEAR;
        png_image_free(&im);
        return LTC_OK;
    }
    s = ltc_image_alloc(out, arena, im.width, im.height, channels, err);
    if (s != LTC_OK) {
        png_image_free(&im);
        return s;
    }
    if (ldr) {
        s = ltc_arena_calloc(arena, (size_t)im.width * im.height, 1, 1, &p);
        if (s != LTC_OK) {
            png_image_free(&im);
            memset(out, 0, sizeof *out);
            return ltc_error_set(err, s, "png: %ux%u clip flags do not fit the arena", (unsigned)im.width,
                                 (unsigned)im.height);
        }
        ldr->clip = (uint8_t *)p;
        ldr->bits = sixteen ? 16u : 8u;
    }
    n = (size_t)im.width * im.height * channels;
    mark = ltc_arena_save(arena);
    s = ltc_arena_alloc_array(arena, n, sixteen ? 2u : 1u, 0, &p);
    if (s != LTC_OK) {
        png_image_free(&im);
        return ltc_error_set(err, s, "png: %zu-byte decode buffer does not fit the arena", n);
    }
    tmp = (unsigned char *)p;
    if (!png_image_finish_read(&im, NULL, tmp, (png_int_32)(im.width * channels), NULL)) {
        s = ltc_error_set(err, LTC_ERR_FORMAT, "png: %s", im.message);
        png_image_free(&im);
        ltc_arena_rewind(arena, mark);
        return s;
    }
    png_image_free(&im);
    if (sixteen) {
        const png_uint_16 *t16 = (const png_uint_16 *)p;
        int has_alpha = channels == 2 || channels == 4;
        uint32_t colour = has_alpha ? channels - 1u : channels;
        for (i = 0; i < n; i += channels) {
            float a = has_alpha ? (float)t16[i + channels - 1u] / 65535.0f : 1.0f;
            uint32_t code[4];
            for (c = 0; c < channels; c++) {
                float v = (float)t16[i + c] / 65535.0f;
                if (has_alpha && c + 1u < channels)
                    v = a > 0.0f ? (v < a ? v / a : 1.0f) : 0.0f;
                code[c] = (uint32_t)(v * 65535.0f + 0.5f); /* the straight (un-premultiplied) code */
                if (decode16 && c < colour)
                    v = ltc_srgb_to_linear(v);
                out->data[i + c] = v;
            }
            if (ldr)
                clip_pixel(ldr, i / channels, code, colour, 65535u);
        }
        out->encoding = mode == LTC_PNG_CODE_VALUES ? LTC_IMAGE_SRGB : LTC_IMAGE_LINEAR;
        ltc_arena_rewind(arena, mark);
        return LTC_OK;
    }
    for (i = 0; i < 256; i++)
        lut[i] = mode == LTC_PNG_CODE_VALUES ? (float)i / 255.0f : ltc_srgb_to_linear((float)i / 255.0f);
    for (i = 0; i < n; i += channels) {
        for (c = 0; c < channels; c++) {
            int alpha = (channels == 2 && c == 1) || (channels == 4 && c == 3);
            out->data[i + c] = alpha ? (float)tmp[i + c] / 255.0f : lut[tmp[i + c]];
        }
        if (ldr) {
            uint32_t code[4], colour = channels == 2 || channels == 4 ? channels - 1u : channels;
            for (c = 0; c < colour; c++)
                code[c] = tmp[i + c];
            clip_pixel(ldr, i / channels, code, colour, 255u);
        }
    }
    out->encoding = mode == LTC_PNG_CODE_VALUES ? LTC_IMAGE_SRGB : LTC_IMAGE_LINEAR;
    ltc_arena_rewind(arena, mark);
    return LTC_OK;
}

/* libpng's write callbacks into a growing heap buffer; errors longjmp back to ltc_png_encode */
typedef struct png_out {
    unsigned char *buf;
    size_t size, cap;
    int nomem;
    char message[128];
} png_out;

static void out_write(png_structp png, png_bytep data, size_t n)
{
    png_out *o = (png_out *)png_get_io_ptr(png);
    if (n > SIZE_MAX / 2 - o->size) {
        o->nomem = 1;
        png_error(png, "image too large");
    }
    if (o->size + n > o->cap) {
        size_t cap = o->cap ? o->cap : 65536;
        unsigned char *p;
        while (cap < o->size + n)
            cap *= 2;
        p = (unsigned char *)realloc(o->buf, cap);
        if (!p) {
            o->nomem = 1;
            png_error(png, "out of heap memory");
        }
        o->buf = p;
        o->cap = cap;
    }
    memcpy(o->buf + o->size, data, n);
    o->size += n;
}

static void out_flush(png_structp png)
{
    (void)png;
}

static void out_error(png_structp png, png_const_charp msg)
{
    png_out *o = (png_out *)png_get_error_ptr(png);
    snprintf(o->message, sizeof o->message, "%s", msg ? msg : "libpng error");
    png_longjmp(png, 1);
}

static void out_warning(png_structp png, png_const_charp msg)
{
    (void)png;
    (void)msg;
}

/* the rows of an image, already 8-bit, written with libpng's full API: the simplified API marks every 8-bit
 * file sRGB (or gamma 1/2.2), which linear data is not */
static ltc_status encode_rows(const ltc_image *img, const unsigned char *buf, png_out *out, ltc_error *err)
{
    static const int types[4] = {PNG_COLOR_TYPE_GRAY, PNG_COLOR_TYPE_GRAY_ALPHA, PNG_COLOR_TYPE_RGB,
                                 PNG_COLOR_TYPE_RGB_ALPHA};
    png_structp png;
    png_infop info = NULL;
    png_text text;
    char key[] = "Software", value[64];
    uint32_t y;
    png = png_create_write_struct(PNG_LIBPNG_VER_STRING, out, out_error, out_warning);
    if (!png)
        return ltc_error_set(err, LTC_ERR_NOMEM, "png encode: out of heap memory");
    info = png_create_info_struct(png);
    if (!info) {
        png_destroy_write_struct(&png, NULL);
        return ltc_error_set(err, LTC_ERR_NOMEM, "png encode: out of heap memory");
    }
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        return ltc_error_set(err, out->nomem ? LTC_ERR_NOMEM : LTC_ERR_INTERNAL, "png encode: %s", out->message);
    }
    png_set_write_fn(png, out, out_write, out_flush);
    png_set_IHDR(png, info, img->width, img->height, 8, types[img->channels - 1], PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    /* the encoding: sRGB code values say so; linear data (metallic-roughness, say) carries no colour-space
     * chunk at all: a gAMA of 1.0 would make libpng's readers (ours among them) and browsers convert the codes,
     * and glTF tells readers to ignore these chunks anyway */
    if (img->encoding == LTC_IMAGE_SRGB)
        png_set_sRGB(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
    snprintf(value, sizeof value, "ltcir %s", ltc_version());
    memset(&text, 0, sizeof text);
    text.compression = PNG_TEXT_COMPRESSION_NONE;
    text.key = key;
    text.text = value;
    png_set_text(png, info, &text, 1);
    png_write_info(png, info);
    for (y = 0; y < img->height; y++)
        png_write_row(png, buf + (size_t)y * img->width * img->channels);
    png_write_end(png, info);
    png_destroy_write_struct(&png, &info);
    return LTC_OK;
}

ltc_status ltc_png_encode(const ltc_image *img, void **png, size_t *png_size, ltc_error *err)
{
    unsigned char *buf;
    size_t n, i;
    png_out out;
    ltc_status s = ltc_image_validate(img, err);
    if (s != LTC_OK)
        return s;
    if (!png || !png_size)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "png encode: NULL output");
    if (img->width > 0x7fffffffu / 4u || img->height > 0x7fffffffu)
        return ltc_error_set(err, LTC_ERR_LIMIT, "png encode: image too large");
    n = (size_t)img->width * img->height * img->channels;
    buf = (unsigned char *)malloc(n);
    if (!buf)
        return ltc_error_set(err, LTC_ERR_NOMEM, "png encode: out of heap memory");
    for (i = 0; i < n; i++) {
        float v = img->data[i];
        v = v > 0.0f ? (v < 1.0f ? v : 1.0f) : 0.0f; /* NaN -> 0 */
        buf[i] = (unsigned char)(v * 255.0f + 0.5f);
    }
    memset(&out, 0, sizeof out);
    s = encode_rows(img, buf, &out, err);
    free(buf);
    if (s != LTC_OK) {
        free(out.buf);
        return s;
    }
    *png = out.buf;
    *png_size = out.size;
    return LTC_OK;
}

ltc_status ltc_png_write(const ltc_image *img, const ltc_writer *w, ltc_error *err)
{
    void *mem = NULL;
    size_t n = 0;
    ltc_status s;
    if (!w || !w->write || !w->commit || !w->abort)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "png write: incomplete writer");
    s = ltc_png_encode(img, &mem, &n, err);
    if (s == LTC_OK)
        s = ltc_writer_write(w, mem, n, err);
    free(mem);
    if (s != LTC_OK) {
        w->abort(w->user);
        return s;
    }
    return ltc_writer_commit(w, err);
}

static int png_probe(void *user, const void *head, size_t n, const char *hint)
{
    (void)user;
    if (n >= 8 && memcmp(head, png_magic, 8) == 0)
        return 100;
    if (hint) {
        size_t l = strlen(hint);
        if (l >= 4 && (strcmp(hint + l - 4, ".png") == 0 || strcmp(hint + l - 4, ".PNG") == 0))
            return 10;
    }
    return 0;
}

static ltc_status png_p_load_memory(void *user, const void *data, size_t size, const ltc_load_options *opt,
                                    ltc_arena *arena, ltc_asset *out, ltc_error *err)
{
    (void)user;
    memset(out, 0, sizeof *out);
    out->kind = LTC_ASSET_IMAGE;
    memcpy(out->format, "png", 4);
    return ltc_png_load_memory(data, size, LTC_PNG_LINEARIZE, opt, arena, &out->image, err);
}

ltc_status ltc_png_load_io(const ltc_io *io, ltc_png_mode mode, const ltc_load_options *opt, ltc_arena *arena,
                           ltc_image *out, ltc_error *err)
{
    void *data = NULL;
    size_t size = 0;
    ltc_status s = ltc_io_read_heap_opt(io, opt, &data, &size, err);
    if (s != LTC_OK)
        return s;
    s = ltc_png_load_memory(data, size, mode, opt, arena, out, err);
    free(data);
    return s;
}

static ltc_status png_p_load_io(void *user, const ltc_io *io, const ltc_load_options *opt, ltc_arena *arena,
                                ltc_asset *out, ltc_error *err)
{
    (void)user;
    memset(out, 0, sizeof *out);
    out->kind = LTC_ASSET_IMAGE;
    memcpy(out->format, "png", 4);
    return ltc_png_load_io(io, LTC_PNG_LINEARIZE, opt, arena, &out->image, err);
}

static ltc_status png_p_write(void *user, const ltc_asset *asset, const ltc_write_options *opt,
                              const ltc_writer *w, ltc_error *err)
{
    (void)user;
    (void)opt;
    if (!asset || asset->kind != LTC_ASSET_IMAGE) {
        if (w && w->abort)
            w->abort(w->user);
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "png write: not an image asset");
    }
    return ltc_png_write(&asset->image, w, err);
}

static const ltc_plugin png_plugin = {
    LTC_PLUGIN_ABI_VERSION, "png", PNG_PLUGIN_VERSION, LTC_ASSET_IMAGE, LTC_ASSET_IMAGE, NULL,
    png_probe, png_p_load_memory, png_p_load_io, png_p_write};

const ltc_plugin *ltc_plugin_png(void)
{
    return &png_plugin;
}
