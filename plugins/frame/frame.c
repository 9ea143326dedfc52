/* plugins/frame/frame.c -- a dataset frame's image (EXR, PNG, JPEG, or what the registry reads) and mask. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "ltcir/plugin_exr.h"
#include "ltcir/plugin_file.h"
#include "ltcir/plugin_frame.h"
#include "ltcir/plugin_jpeg.h"
#include "ltcir/plugin_png.h"

enum { KIND_OTHER, KIND_EXR, KIND_PNG, KIND_JPEG };

static int kind_of(const unsigned char *h, size_t n)
{
    if (n >= 4 && h[0] == 0x76 && h[1] == 0x2f && h[2] == 0x31 && h[3] == 0x01)
        return KIND_EXR;
    if (n >= 8 && h[0] == 0x89 && h[1] == 'P' && h[2] == 'N' && h[3] == 'G')
        return KIND_PNG;
    if (n >= 3 && h[0] == 0xff && h[1] == 0xd8 && h[2] == 0xff)
        return KIND_JPEG;
    return KIND_OTHER;
}

static char *arena_strdup(ltc_arena *arena, const char *s)
{
    size_t n = strlen(s);
    void *p = NULL;
    if (ltc_arena_alloc_array(arena, n + 1, 1, 1, &p) != LTC_OK)
        return NULL;
    memcpy(p, s, n + 1);
    return (char *)p;
}

/* prefix `err`'s message with the file name unless it names it already */
static ltc_status name_error(ltc_error *err, ltc_status s, const char *path)
{
    char msg[LTC_ERROR_MESSAGE_MAX];
    if (!err)
        return s;
    if (strstr(err->message, path))
        return s;
    memcpy(msg, err->message, sizeof msg);
    msg[sizeof msg - 1] = 0;
    return ltc_error_set(err, s, "%s: %s", path, msg[0] ? msg : ltc_status_str(s));
}

/* Decode `path` into *img; LDR files also fill *ldr (when ldr is not NULL) and *kind. */
static ltc_status load_any(const ltc_io *dir, const char *path, ltc_ldr_mode mode, const ltc_load_options *opt,
                           ltc_arena *arena, ltc_image *img, ltc_ldr_info *ldr, int *kind, ltc_error *err)
{
    ltc_io sub;
    ltc_status s;
    unsigned char head[8];
    size_t got = 0;
    memset(img, 0, sizeof *img);
    if (ldr)
        memset(ldr, 0, sizeof *ldr);
    if (!dir || !dir->open)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "%s: no file access (io->open) to read it", path);
    s = dir->open(dir->user, path, &sub, err);
    if (s != LTC_OK)
        return name_error(err, s, path);
    if (sub.read(sub.user, 0, head, sizeof head, &got) != LTC_OK) {
        s = ltc_error_set(err, LTC_ERR_IO, "%s: cannot read", path);
    } else {
        *kind = kind_of(head, got);
        if (*kind == KIND_EXR) {
            s = ltc_exr_load_io(&sub, opt, arena, img, err);
        } else if (*kind == KIND_PNG || *kind == KIND_JPEG) {
            void *data = NULL;
            size_t size = 0;
            s = ltc_io_read_heap_opt(&sub, opt, &data, &size, err);
            if (s == LTC_OK && *kind == KIND_PNG)
                s = ltc_png_load_ldr(data, size, (ltc_png_mode)mode, opt, arena, img, ldr, err);
            else if (s == LTC_OK)
                s = ltc_jpeg_load_memory(data, size, mode, opt, arena, img, ldr, err);
            free(data);
        } else if (opt && opt->registry) {
            ltc_asset a;
            s = ltc_registry_load_io(opt->registry, &sub, opt, arena, &a, err);
            if (s == LTC_OK && a.kind != LTC_ASSET_IMAGE)
                s = ltc_error_set(err, LTC_ERR_FORMAT, "%s: not an image", path);
            if (s == LTC_OK)
                *img = a.image;
        } else {
            s = ltc_error_set(err, LTC_ERR_UNSUPPORTED, "%s: neither EXR, PNG nor JPEG", path);
        }
    }
    if (sub.close)
        sub.close(&sub);
    return s == LTC_OK ? s : name_error(err, s, path);
}

ltc_status ltc_frame_load_image(const ltc_io *dir, const char *path, const ltc_load_options *opt, ltc_arena *arena,
                                ltc_frame *f, ltc_error *err)
{
    ltc_ldr_info ldr;
    int kind = KIND_OTHER;
    ltc_status s;
    if (!path || !f)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "frame: NULL argument");
    s = load_any(dir, path, LTC_LDR_LINEARIZE, opt, arena, &f->image, &ldr, &kind, err);
    f->clip = NULL;
    f->saturated_count = f->black_count = 0;
    memset(&f->exif, 0, sizeof f->exif);
    f->exposure = 0.0f;
    if (s != LTC_OK)
        return s;
    if (kind == KIND_PNG || kind == KIND_JPEG) {
        f->clip = ldr.clip;
        f->saturated_count = ldr.saturated_count;
        f->black_count = ldr.black_count;
        f->exif = ldr.exif;
        if (ldr.exif.present & LTC_EXIF_EXPOSURE_TIME) {
            float e = ldr.exif.exposure_time;
            if (ldr.exif.present & LTC_EXIF_ISO)
                e *= ldr.exif.iso / 100.0f;
            if (ldr.exif.present & LTC_EXIF_F_NUMBER)
                e /= ldr.exif.f_number * ldr.exif.f_number;
            f->exposure = e - e == 0.0f && e > 0.0f ? e : 0.0f;
        }
    }
    return LTC_OK;
}

ltc_status ltc_frame_load_mask(const ltc_io *dir, const char *path, const ltc_load_options *opt, ltc_arena *arena,
                               ltc_frame *f, ltc_error *err)
{
    ltc_image m;
    ltc_arena_mark mark;
    ltc_load_options o;
    uint32_t masked = 0;
    size_t i, n;
    int kind = KIND_OTHER;
    ltc_status s;
    if (!path || !f || !arena)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "frame mask: NULL argument");
    if (!f->image.width || !f->image.height)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "%s: the frame's image must be loaded before its mask", path);
    memset(&f->mask, 0, sizeof f->mask);
    f->masked_count = 0;
    f->mask_path = arena_strdup(arena, path);
    if (!f->mask_path)
        return ltc_error_set(err, LTC_ERR_NOMEM, "%s: the mask's name does not fit the arena", path);
    memset(&o, 0, sizeof o);
    if (opt)
        o = *opt;
    {
        /* the header first: a mask of another size is refused before its pixels take memory */
        o.flags |= LTC_LOAD_HEADER_ONLY;
        s = load_any(dir, path, LTC_LDR_CODE_VALUES, &o, arena, &m, NULL, &kind, err);
        if (s != LTC_OK)
            return s;
        if (m.width != f->image.width || m.height != f->image.height)
            return ltc_error_set(err, LTC_ERR_FORMAT, "mask %s is %ux%u, its frame %s is %ux%u", path, m.width,
                                 m.height, f->resolved_path ? f->resolved_path : "(frame)", f->image.width,
                                 f->image.height);
        o.flags &= ~(uint32_t)LTC_LOAD_HEADER_ONLY;
    }
    s = ltc_image_alloc(&f->mask, arena, f->image.width, f->image.height, 1, err);
    if (s != LTC_OK)
        return name_error(err, s, path);
    mark = ltc_arena_save(arena);
    s = load_any(dir, path, LTC_LDR_CODE_VALUES, &o, arena, &m, NULL, &kind, err);
    if (s == LTC_OK && (m.width != f->mask.width || m.height != f->mask.height || !m.data))
        s = ltc_error_set(err, LTC_ERR_FORMAT, "mask %s is %ux%u, its frame %s is %ux%u", path, m.width, m.height,
                          f->resolved_path ? f->resolved_path : "(frame)", f->mask.width, f->mask.height);
    if (s != LTC_OK) {
        ltc_arena_rewind(arena, mark);
        memset(&f->mask, 0, sizeof f->mask);
        return s;
    }
    n = (size_t)m.width * m.height;
    for (i = 0; i < n; i++) {
        float v = m.data[i * m.channels];
        v = v > 0.0f ? (v < 1.0f ? v : 1.0f) : 0.0f;
        f->mask.data[i] = v;
        masked += v < 0.5f;
    }
    f->mask.encoding = LTC_IMAGE_LINEAR;
    f->masked_count = masked;
    ltc_arena_rewind(arena, mark); /* the decoded mask image; f->mask stays */
    return LTC_OK;
}

ltc_status ltc_frame_mask_from_alpha(ltc_frame *f, ltc_arena *arena, ltc_error *err)
{
    const ltc_image *im;
    size_t i, n;
    uint32_t masked = 0;
    ltc_status s;
    if (!f || !arena)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "frame mask: NULL argument");
    im = &f->image;
    if (!im->data)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "%s: no image to take the alpha of",
                             f->resolved_path ? f->resolved_path : "frame");
    if (im->channels != 2 && im->channels != 4)
        return ltc_error_set(err, LTC_ERR_FORMAT, "%s has no alpha channel to be its mask (%u channels)",
                             f->resolved_path ? f->resolved_path : "frame", im->channels);
    s = ltc_image_alloc(&f->mask, arena, im->width, im->height, 1, err);
    if (s != LTC_OK)
        return s;
    n = (size_t)im->width * im->height;
    for (i = 0; i < n; i++) {
        float v = im->data[i * im->channels + im->channels - 1u];
        v = v > 0.0f ? (v < 1.0f ? v : 1.0f) : 0.0f;
        f->mask.data[i] = v;
        masked += v < 0.5f;
    }
    f->mask.encoding = LTC_IMAGE_LINEAR;
    f->mask_path = NULL;
    f->masked_count = masked;
    return LTC_OK;
}
