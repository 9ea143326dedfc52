/* plugins/jpeg/jpeg.c -- JPEG read (libjpeg-turbo's libjpeg API) into arena memory with clip flags and EXIF,
 * and a small JPEG writer. libjpeg reports errors through error_exit, which must not return: it longjmps back
 * here, so every object touched after setjmp is volatile or set before it. */
#include <setjmp.h>
#include <stdint.h>
#include <stdio.h> /* jpeglib.h needs FILE */
#include <stdlib.h>
#include <string.h>

#include <jerror.h>
#include <jpeglib.h>

#include "ltcir/plugin_file.h"
#include "ltcir/plugin_jpeg.h"

#define JPEG_PLUGIN_VERSION 1u
#define JPEG_WORK_BYTES ((size_t)64 << 20)

typedef struct jerr {
    struct jpeg_error_mgr pub;
    jmp_buf jump;
    char message[JMSG_LENGTH_MAX];
    char warning[JMSG_LENGTH_MAX];
    int truncated;
    unsigned warnings;
} jerr;

static void on_error_exit(j_common_ptr cinfo)
{
    jerr *e = (jerr *)cinfo->err;
    (*cinfo->err->format_message)(cinfo, e->message);
    longjmp(e->jump, 1);
}

static void on_emit_message(j_common_ptr cinfo, int level)
{
    jerr *e = (jerr *)cinfo->err;
    if (level >= 0)
        return; /* trace messages */
    if (cinfo->err->msg_code == JWRN_JPEG_EOF)
        e->truncated = 1;
    if (e->warnings++ == 0)
        (*cinfo->err->format_message)(cinfo, e->warning);
}

/* progressive files: stop a file of very many scans (each one decodes over the whole coefficient buffer) */
static void on_progress(j_common_ptr cinfo)
{
    if (cinfo->is_decompressor && ((j_decompress_ptr)cinfo)->input_scan_number > (int)LTC_JPEG_MAX_SCANS) {
        jerr *e = (jerr *)cinfo->err;
        snprintf(e->message, sizeof e->message, "more than %u progressive scans", LTC_JPEG_MAX_SCANS);
        longjmp(e->jump, 1);
    }
}

static void read_exif(j_decompress_ptr ci, const ltc_load_options *opt, ltc_ldr_info *ldr)
{
    jpeg_saved_marker_ptr m;
    for (m = ci->marker_list; m; m = m->next)
        if (m->marker == JPEG_APP0 + 1 && m->data_length >= 6 && memcmp(m->data, "Exif\0\0", 6) == 0) {
            ltc_error e;
            ltc_error_clear(&e);
            if (ltc_exif_parse(m->data + 6, m->data_length - 6, &ldr->exif, &e) != LTC_OK)
                ltc_load_warn(opt, "jpeg: damaged EXIF ignored past its fault (%s)", e.message);
            return; /* the first Exif segment only */
        }
}

typedef struct jdec {
    const void *data;
    size_t size;
    ltc_ldr_mode mode;
    const ltc_load_options *opt;
    ltc_load_limits lim;
    int header_only;
    ltc_arena *arena;
    ltc_image *out;
    ltc_ldr_info *ldr;
    ltc_error *err;
    jerr je;
} jdec;

/* The decode proper. libjpeg's errors longjmp to the setjmp below; only `d` (memory the caller owns) and
 * `ci` (address taken) are used after it. The caller rewinds the arena on failure. */
static ltc_status jpeg_decode(jdec *d)
{
    struct jpeg_decompress_struct ci;
    struct jpeg_progress_mgr progress;
    ltc_arena_mark row_mark;
    uint32_t w, h, ch, x, y, c;
    size_t n;
    uint8_t *codes;
    float lut[256];
    void *p = NULL;
    ltc_status s;
    ci.err = jpeg_std_error(&d->je.pub);
    d->je.pub.error_exit = on_error_exit;
    d->je.pub.emit_message = on_emit_message;
    if (setjmp(d->je.jump)) {
        jpeg_destroy_decompress(&ci);
        return ltc_error_set(d->err, LTC_ERR_FORMAT, "jpeg: %s", d->je.message);
    }
    jpeg_create_decompress(&ci);
    ci.mem->max_memory_to_use = (long)JPEG_WORK_BYTES;
    progress.progress_monitor = on_progress;
    ci.progress = &progress;
    jpeg_mem_src(&ci, (const unsigned char *)d->data, (unsigned long)d->size);
    if (d->ldr)
        jpeg_save_markers(&ci, JPEG_APP0 + 1, 0xffff);
    jpeg_read_header(&ci, TRUE);
    w = ci.image_width;
    h = ci.image_height;
    if (w == 0 || h == 0 || w > d->lim.max_image_width || h > d->lim.max_image_height ||
        (uint64_t)w * h > d->lim.max_image_pixels) {
        jpeg_destroy_decompress(&ci);
        return ltc_error_set(d->err, w && h ? LTC_ERR_LIMIT : LTC_ERR_FORMAT, "jpeg: %lux%lu pixels outside the "
                             "image limits", (unsigned long)w, (unsigned long)h);
    }
    if (ci.jpeg_color_space == JCS_CMYK || ci.jpeg_color_space == JCS_YCCK) {
        jpeg_destroy_decompress(&ci);
        return ltc_error_set(d->err, LTC_ERR_UNSUPPORTED, "jpeg: CMYK / YCCK files are not supported");
    }
    ch = ci.num_components == 1 ? 1u : 3u;
    ci.out_color_space = ch == 1 ? JCS_GRAYSCALE : JCS_RGB;
    if (d->ldr) {
        read_exif(&ci, d->opt, d->ldr);
        d->ldr->bits = 8;
        d->ldr->margin = LTC_JPEG_CLIP_MARGIN;
    }
    if (d->header_only) {
        jpeg_destroy_decompress(&ci);
        d->out->width = w;
        d->out->height = h;
        d->out->channels = ch;
        d->out->encoding = d->mode == LTC_LDR_CODE_VALUES ? LTC_IMAGE_SRGB : LTC_IMAGE_LINEAR;
        return LTC_OK;
    }
    /* libjpeg's whole-image buffers (progressive coefficients) grow with the pixels */
    ci.mem->max_memory_to_use = (long)(JPEG_WORK_BYTES + (size_t)w * h * 8u);
    s = ltc_image_alloc(d->out, d->arena, w, h, ch, d->err);
    if (s == LTC_OK && d->ldr) {
        s = ltc_arena_calloc(d->arena, (size_t)w * h, 1, 1, &p);
        if (s != LTC_OK)
            s = ltc_error_set(d->err, s, "jpeg: %lux%lu clip flags do not fit the arena", (unsigned long)w,
                              (unsigned long)h);
        else
            d->ldr->clip = (uint8_t *)p;
    }
    n = (size_t)w * ch;
    row_mark = ltc_arena_save(d->arena);
    if (s == LTC_OK) {
        s = ltc_arena_alloc_array(d->arena, n, 1, 0, &p);
        if (s != LTC_OK)
            s = ltc_error_set(d->err, s, "jpeg: a %zu-byte row does not fit the arena", n);
    }
    if (s != LTC_OK) {
        jpeg_destroy_decompress(&ci);
        return s;
    }
    codes = (uint8_t *)p;
    for (x = 0; x < 256; x++)
        lut[x] = d->mode == LTC_LDR_CODE_VALUES ? (float)x / 255.0f : ltc_srgb_to_linear((float)x / 255.0f);
    jpeg_start_decompress(&ci);
    if (ci.output_width != w || ci.output_height != h || (uint32_t)ci.output_components != ch) {
        snprintf(d->je.message, sizeof d->je.message, "decoder output %ux%ux%d differs from the header",
                 (unsigned)ci.output_width, (unsigned)ci.output_height, ci.output_components);
        longjmp(d->je.jump, 1);
    }
    for (y = 0; y < h; y++) {
        JSAMPROW row = (JSAMPROW)codes;
        float *dst = d->out->data + (size_t)y * n;
        if (jpeg_read_scanlines(&ci, &row, 1) != 1) {
            snprintf(d->je.message, sizeof d->je.message, "no data for row %lu", (unsigned long)y);
            longjmp(d->je.jump, 1);
        }
        if (d->je.truncated)
            break; /* libjpeg filled the rest with grey: the file ended early */
        for (x = 0; x < n; x++)
            dst[x] = lut[codes[x]];
        if (d->ldr) {
            uint8_t *cl = d->ldr->clip + (size_t)y * w;
            const unsigned hi = 255u - LTC_JPEG_CLIP_MARGIN, lo = LTC_JPEG_CLIP_MARGIN;
            for (x = 0; x < w; x++) {
                const uint8_t *px = codes + (size_t)x * ch;
                unsigned any_hi = 0, all_lo = 1;
                for (c = 0; c < ch; c++) {
                    any_hi |= px[c] >= hi;
                    all_lo &= px[c] <= lo;
                }
                cl[x] = (uint8_t)((any_hi ? LTC_CLIP_SATURATED : 0u) | (all_lo ? LTC_CLIP_BLACK : 0u));
                d->ldr->saturated_count += any_hi;
                d->ldr->black_count += all_lo;
            }
        }
    }
    if (d->je.truncated) {
        snprintf(d->je.message, sizeof d->je.message, "the file ends early, in row %lu of %lu (libjpeg: Premature "
                 "end of JPEG file)", (unsigned long)y, (unsigned long)h);
        longjmp(d->je.jump, 1);
    }
    jpeg_finish_decompress(&ci);
    if (d->je.truncated) {
        snprintf(d->je.message, sizeof d->je.message, "the file ends early, after its last row (libjpeg: Premature "
                 "end of JPEG file)");
        longjmp(d->je.jump, 1);
    }
    jpeg_destroy_decompress(&ci);
    d->out->encoding = d->mode == LTC_LDR_CODE_VALUES ? LTC_IMAGE_SRGB : LTC_IMAGE_LINEAR;
    ltc_arena_rewind(d->arena, row_mark); /* the row buffer; the image and the clip flags stay */
    return LTC_OK;
}

ltc_status ltc_jpeg_load_memory(const void *data, size_t size, ltc_ldr_mode mode, const ltc_load_options *opt,
                                ltc_arena *arena, ltc_image *out, ltc_ldr_info *ldr, ltc_error *err)
{
    jdec d;
    ltc_arena_mark mark;
    ltc_status s;
    const int header_only = opt && (opt->flags & LTC_LOAD_HEADER_ONLY);
    if (!data || !out || (!arena && !header_only))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "jpeg: NULL argument");
    memset(out, 0, sizeof *out);
    if (ldr)
        memset(ldr, 0, sizeof *ldr);
    memset(&d, 0, sizeof d);
    ltc_load_limits_resolve(opt ? &opt->limits : NULL, &d.lim);
    if ((uint64_t)size > d.lim.max_file_bytes)
        return ltc_error_set(err, LTC_ERR_LIMIT, "jpeg: %zu bytes exceed the file limit", size);
    if (size < 3 || ((const uint8_t *)data)[0] != 0xff || ((const uint8_t *)data)[1] != 0xd8)
        return ltc_error_set(err, LTC_ERR_FORMAT, "jpeg: not a JPEG file (no SOI marker)");
    d.data = data;
    d.size = size;
    d.mode = mode;
    d.opt = opt;
    d.header_only = header_only;
    d.arena = arena;
    d.out = out;
    d.ldr = ldr;
    d.err = err;
    if (arena)
        mark = ltc_arena_save(arena);
    s = jpeg_decode(&d);
    if (s != LTC_OK) {
        if (arena)
            ltc_arena_rewind(arena, mark);
        memset(out, 0, sizeof *out);
        if (ldr)
            memset(ldr, 0, sizeof *ldr);
        return s;
    }
    if (d.je.warnings)
        ltc_load_warn(opt, "jpeg: %s (%u warning%s, decoded anyway)", d.je.warning, d.je.warnings,
                      d.je.warnings == 1 ? "" : "s");
    return LTC_OK;
}

ltc_status ltc_jpeg_load_io(const ltc_io *io, ltc_ldr_mode mode, const ltc_load_options *opt, ltc_arena *arena,
                            ltc_image *out, ltc_ldr_info *ldr, ltc_error *err)
{
    void *data = NULL;
    size_t size = 0;
    ltc_status s = ltc_io_read_heap_opt(io, opt, &data, &size, err);
    if (s != LTC_OK)
        return s;
    s = ltc_jpeg_load_memory(data, size, mode, opt, arena, out, ldr, err);
    free(data);
    return s;
}

/* ---- writing ---------------------------------------------------------------------------------------- */

ltc_status ltc_jpeg_encode(const ltc_image *img, int quality, void **jpeg, size_t *jpeg_size, ltc_error *err)
{
    struct jpeg_compress_struct ci;
    jerr je;
    unsigned char *volatile mem = NULL;
    unsigned long mem_size = 0;
    unsigned char *volatile row = NULL;
    uint32_t ch, x, y, c;
    ltc_status s = ltc_image_validate(img, err);
    if (s != LTC_OK)
        return s;
    if (!jpeg || !jpeg_size)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "jpeg encode: NULL output");
    if (quality < 0 || quality > 100)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "jpeg encode: quality %d outside 1..100", quality);
    if (img->width > 65500u || img->height > 65500u)
        return ltc_error_set(err, LTC_ERR_LIMIT, "jpeg encode: %ux%u exceeds JPEG's 65500 pixels", img->width,
                             img->height);
    ch = img->channels >= 3 ? 3u : 1u;
    row = (unsigned char *)malloc((size_t)img->width * ch);
    if (!row)
        return ltc_error_set(err, LTC_ERR_NOMEM, "jpeg encode: out of heap memory");
    memset(&je, 0, sizeof je);
    ci.err = jpeg_std_error(&je.pub);
    je.pub.error_exit = on_error_exit;
    if (setjmp(je.jump)) {
        jpeg_destroy_compress(&ci);
        free(row);
        free(mem);
        return ltc_error_set(err, LTC_ERR_INTERNAL, "jpeg encode: %s", je.message);
    }
    jpeg_create_compress(&ci);
    jpeg_mem_dest(&ci, (unsigned char **)&mem, &mem_size);
    ci.image_width = img->width;
    ci.image_height = img->height;
    ci.input_components = (int)ch;
    ci.in_color_space = ch == 3 ? JCS_RGB : JCS_GRAYSCALE;
    jpeg_set_defaults(&ci);
    jpeg_set_quality(&ci, quality ? quality : 90, TRUE);
    jpeg_start_compress(&ci, TRUE);
    for (y = 0; y < img->height; y++) {
        JSAMPROW r = (JSAMPROW)row;
        const float *src = img->data + (size_t)y * img->width * img->channels;
        for (x = 0; x < img->width; x++)
            for (c = 0; c < ch; c++) {
                float v = src[(size_t)x * img->channels + (img->channels == 2 ? 0 : c)];
                v = v > 0.0f ? (v < 1.0f ? v : 1.0f) : 0.0f; /* NaN -> 0 */
                row[(size_t)x * ch + c] = (unsigned char)(v * 255.0f + 0.5f);
            }
        jpeg_write_scanlines(&ci, &r, 1);
    }
    jpeg_finish_compress(&ci);
    jpeg_destroy_compress(&ci);
    free(row);
    /* libjpeg's buffer came from malloc (jpeg_mem_dest); hand it over as it is */
    *jpeg = mem;
    *jpeg_size = (size_t)mem_size;
    return LTC_OK;
}

/* ---- the plugin ------------------------------------------------------------------------------------- */

static int jpeg_probe(void *user, const void *head, size_t n, const char *hint)
{
    const uint8_t *h = (const uint8_t *)head;
    (void)user;
    if (n >= 3 && h[0] == 0xff && h[1] == 0xd8 && h[2] == 0xff)
        return 100;
    if (hint) {
        size_t l = strlen(hint);
        if ((l >= 4 && (strcmp(hint + l - 4, ".jpg") == 0 || strcmp(hint + l - 4, ".JPG") == 0)) ||
            (l >= 5 && (strcmp(hint + l - 5, ".jpeg") == 0 || strcmp(hint + l - 5, ".JPEG") == 0)))
            return 10;
    }
    return 0;
}

static ltc_status jpeg_p_load_memory(void *user, const void *data, size_t size, const ltc_load_options *opt,
                                     ltc_arena *arena, ltc_asset *out, ltc_error *err)
{
    (void)user;
    memset(out, 0, sizeof *out);
    out->kind = LTC_ASSET_IMAGE;
    memcpy(out->format, "jpeg", 5);
    return ltc_jpeg_load_memory(data, size, LTC_LDR_LINEARIZE, opt, arena, &out->image, NULL, err);
}

static ltc_status jpeg_p_load_io(void *user, const ltc_io *io, const ltc_load_options *opt, ltc_arena *arena,
                                 ltc_asset *out, ltc_error *err)
{
    (void)user;
    memset(out, 0, sizeof *out);
    out->kind = LTC_ASSET_IMAGE;
    memcpy(out->format, "jpeg", 5);
    return ltc_jpeg_load_io(io, LTC_LDR_LINEARIZE, opt, arena, &out->image, NULL, err);
}

static ltc_status jpeg_p_write(void *user, const ltc_asset *asset, const ltc_write_options *opt,
                               const ltc_writer *w, ltc_error *err)
{
    void *mem = NULL;
    size_t n = 0;
    ltc_status s;
    (void)user;
    (void)opt;
    if (!w || !w->write || !w->commit || !w->abort)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "jpeg write: incomplete writer");
    if (!asset || asset->kind != LTC_ASSET_IMAGE) {
        w->abort(w->user);
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "jpeg write: not an image asset");
    }
    s = ltc_jpeg_encode(&asset->image, 90, &mem, &n, err);
    if (s == LTC_OK)
        s = ltc_writer_write(w, mem, n, err);
    free(mem);
    if (s != LTC_OK) {
        w->abort(w->user);
        return s;
    }
    return ltc_writer_commit(w, err);
}

static const ltc_plugin jpeg_plugin = {
    LTC_PLUGIN_ABI_VERSION, "jpeg", JPEG_PLUGIN_VERSION, LTC_ASSET_IMAGE, LTC_ASSET_IMAGE, NULL,
    jpeg_probe, jpeg_p_load_memory, jpeg_p_load_io, jpeg_p_write};

const ltc_plugin *ltc_plugin_jpeg(void)
{
    return &jpeg_plugin;
}
