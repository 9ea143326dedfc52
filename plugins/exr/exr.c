/* plugins/exr/exr.c -- OpenEXR through OpenEXRCore's C API: read any scanline/tiled part-0 image to RGBA
 * float in arena memory; write RGBA half/float scanline files. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <openexr.h>

#include "ltcir/plugin_exr.h"
#include "ltcir/plugin_file.h"

#define EXR_PLUGIN_VERSION 1u

/* ---------------------------------------------------------------------------------------------------- */
typedef struct rd_state {
    const ltc_io *io;
    uint64_t size;
    char msg[200];
    int have_msg;
} rd_state;

static void on_error(exr_const_context_t ctxt, exr_result_t code, const char *msg)
{
    void *ud = NULL;
    (void)code;
    if (exr_get_user_data(ctxt, &ud) == EXR_ERR_SUCCESS && ud) {
        rd_state *s = (rd_state *)ud;
        size_t n = msg ? strlen(msg) : 0;
        if (n >= sizeof s->msg)
            n = sizeof s->msg - 1;
        if (n)
            memcpy(s->msg, msg, n);
        s->msg[n] = 0;
        s->have_msg = 1;
    }
}

static int64_t on_read(exr_const_context_t ctxt, void *ud, void *buf, uint64_t sz, uint64_t off,
                       exr_stream_error_func_ptr_t error_cb)
{
    rd_state *s = (rd_state *)ud;
    size_t got = 0;
    (void)ctxt;
    (void)error_cb;
    if (sz > (uint64_t)INT64_MAX || sz > (uint64_t)SIZE_MAX)
        return -1;
    if (s->io->read(s->io->user, off, buf, (size_t)sz, &got) != LTC_OK)
        return -1;
    return (int64_t)got;
}

static int64_t on_size(exr_const_context_t ctxt, void *ud)
{
    (void)ctxt;
    return (int64_t)((rd_state *)ud)->size;
}

static ltc_status exr_fail(ltc_error *err, const rd_state *st, const char *name, const char *what,
                           exr_result_t rv)
{
    ltc_status s = LTC_ERR_FORMAT;
    if (rv == EXR_ERR_FEATURE_NOT_IMPLEMENTED)
        s = LTC_ERR_UNSUPPORTED;
    else if (rv == EXR_ERR_OUT_OF_MEMORY)
        s = LTC_ERR_NOMEM;
    else if (rv == EXR_ERR_READ_IO || rv == EXR_ERR_FILE_ACCESS)
        s = LTC_ERR_IO;
    return ltc_error_set(err, s, "%s: %s: %s%s%s", name, what, exr_get_error_code_as_string(rv),
                         st->have_msg ? ": " : "", st->have_msg ? st->msg : "");
}

enum { SLOT_R, SLOT_G, SLOT_B, SLOT_A, SLOT_Y, SLOT_RY, SLOT_BY, SLOT_COUNT };
static const char *const slot_names[SLOT_COUNT] = {"R", "G", "B", "A", "Y", "RY", "BY"};

static const char *comp_name(exr_compression_t c)
{
    static const char *const n[] = {"NONE", "RLE", "ZIPS", "ZIP", "PIZ", "PXR24", "B44", "B44A", "DWAA",
                                    "DWAB"};
    return (unsigned)c < sizeof n / sizeof n[0] ? n[c] : "unknown";
}

/* number of multiples of s in [a, b) for a <= b, s >= 1 */
static int64_t count_multiples(int64_t a, int64_t b, int64_t s)
{
    int64_t fa, fb;
    if (b <= a)
        return 0;
    /* floor division */
    fa = (a >= 0) ? (a + s - 1) / s : -((-a) / s);        /* ceil(a / s) */
    fb = (b >= 0) ? (b + s - 1) / s : -((-b) / s);        /* ceil(b / s) */
    return fb - fa;
}

typedef struct chan_plan {
    int index;       /* channel index in the file, -1 absent */
    int xs, ys;      /* sampling */
    float *plane;    /* subsampled channels: a plane of pw x ph samples */
    int64_t pw, ph;
} chan_plan;

typedef struct read_job {
    exr_context_t ctx;
    rd_state *st;
    const char *name;
    int64_t x0, y0, w, h;
    float *rgba;               /* w * h * 4 */
    float *scratch;            /* one chunk, every channel planar (see bind_chunk) */
    int64_t scratch_n;
    chan_plan slot[SLOT_COUNT];
} read_job;

/* Point every decoder channel at its own plane of the chunk scratch buffer (planar, float, pixel stride 4).
 * Planar output also avoids OpenEXRCore 3.1.5's interleaved fast paths: with NULL pointers for skipped
 * channels they crash (v1.7.test.1.exr), and for an interleaved RGBA destination they write the channels
 * in the file's alphabetical order A, B, G, R (2by2.exr came out reversed). We scatter the planes
 * ourselves (scatter_chunk). Checks that the chunk lies inside the data window. */
static ltc_status bind_chunk(read_job *j, exr_decode_pipeline_t *dec, int64_t cx, int64_t cy, int64_t cw,
                             int64_t ch, ltc_error *err)
{
    int c;
    int64_t off = 0;
    if (cw <= 0 || ch <= 0 || cx < j->x0 || cy < j->y0 || cx - j->x0 + cw > j->w || cy - j->y0 + ch > j->h)
        return ltc_error_set(err, LTC_ERR_FORMAT, "%s: chunk (%ld, %ld) %ldx%ld outside the data window",
                             j->name, (long)cx, (long)cy, (long)cw, (long)ch);
    for (c = 0; c < dec->channel_count; c++) {
        exr_coding_channel_info_t *ci = &dec->channels[c];
        /* a subsampled channel gets pixel stride 8: OpenEXRCore 3.1.5 picks a planar fast path that ignores
         * subsampling when every channel has the same stride (comp_b44.exr decoded to garbage); unequal
         * strides force its generic unpacker */
        int stride = (ci->x_samples > 1 || ci->y_samples > 1) ? 2 : 1;
        /* every channel gets a whole chunk's worth of room (x2): in the last, partial chunk of a subsampled
         * file OpenEXRCore writes more chroma lines than the chunk holds (comp_b44.exr row 672 came out as
         * NaN when the planes were packed tightly) */
        int64_t n = cw * ch * 2;
        if (ci->width < 0 || ci->height < 0 || ci->width > cw || ci->height > ch || n > j->scratch_n - off)
            return ltc_error_set(err, LTC_ERR_FORMAT, "%s: channel %s chunk %dx%d does not fit the %ldx%ld chunk",
                                 j->name, ci->channel_name ? ci->channel_name : "?", ci->width, ci->height,
                                 (long)cw, (long)ch);
        if (ci->bytes_per_element != 2 && ci->bytes_per_element != 4)
            return ltc_error_set(err, LTC_ERR_FORMAT, "%s: channel %s has %d bytes per element", j->name,
                                 ci->channel_name ? ci->channel_name : "?", (int)ci->bytes_per_element);
        ci->user_bytes_per_element = 4;
        ci->user_data_type = EXR_PIXEL_FLOAT;
        ci->user_pixel_stride = 4 * stride;
        ci->user_line_stride = 4 * stride * ci->width;
        ci->decode_to_ptr = (uint8_t *)(j->scratch + off);
        off += n;
    }
    return LTC_OK;
}

/* Copy the decoded planes of a chunk at (cx, cy) into the RGBA image and the subsampled planes. */
static ltc_status scatter_chunk(read_job *j, const exr_decode_pipeline_t *dec, int64_t cx, int64_t cy,
                                ltc_error *err)
{
    int c, k;
    for (c = 0; c < dec->channel_count; c++) {
        const exr_coding_channel_info_t *ci = &dec->channels[c];
        const float *src = (const float *)(const void *)ci->decode_to_ptr;
        const int64_t st = ci->user_pixel_stride / 4;
        int64_t x, y;
        for (k = 0; k < SLOT_COUNT; k++) {
            chan_plan *p = &j->slot[k];
            if (p->index < 0 || !ci->channel_name || strcmp(ci->channel_name, slot_names[k]) != 0)
                continue;
            if (p->plane) {
                int64_t row = count_multiples(j->y0, cy, p->ys), col = count_multiples(j->x0, cx, p->xs);
                if (row + ci->height > p->ph || col + ci->width > p->pw)
                    return ltc_error_set(err, LTC_ERR_FORMAT, "%s: subsampled channel %s outside its plane",
                                         j->name, slot_names[k]);
                for (y = 0; y < ci->height; y++)
                    for (x = 0; x < ci->width; x++)
                        p->plane[(row + y) * p->pw + col + x] = src[(y * ci->width + x) * st];
            } else {
                int off = k < 4 ? k : 1; /* Y goes to G first, spread to R and B after decoding */
                for (y = 0; y < ci->height; y++) {
                    float *dst = j->rgba + ((cy - j->y0 + y) * j->w + (cx - j->x0)) * 4 + off;
                    for (x = 0; x < ci->width; x++)
                        dst[4 * x] = src[(y * ci->width + x) * st];
                }
            }
        }
    }
    return LTC_OK;
}

static ltc_status alloc_scratch(read_job *j, ltc_arena *arena, int64_t chunk_pixels, int nchannels,
                                const ltc_load_limits *lim, ltc_error *err)
{
    void *p = NULL;
    int64_t n;
    ltc_status s;
    if (nchannels < 1 || nchannels > 4096 ||
        (uint64_t)chunk_pixels * (uint64_t)nchannels > 2u * lim->max_image_pixels)
        return ltc_error_set(err, LTC_ERR_LIMIT, "%s: %d channels x %ld-pixel chunks exceed the limits", j->name,
                             nchannels, (long)chunk_pixels);
    n = chunk_pixels * nchannels * 2;
    s = ltc_arena_alloc_array(arena, (size_t)n, sizeof(float), 0, &p);
    if (s != LTC_OK)
        return ltc_error_set(err, s, "%s: chunk scratch buffer (%ld floats) does not fit the arena", j->name,
                             (long)n);
    j->scratch = (float *)p;
    j->scratch_n = n;
    return LTC_OK;
}

static ltc_status decode_chunk(read_job *j, exr_decode_pipeline_t *dec, int *initialised,
                               const exr_chunk_info_t *ci, int64_t cx, int64_t cy, uint64_t file_size,
                               ltc_error *err)
{
    exr_result_t rv;
    ltc_status s;
    if (ci->packed_size > file_size || ci->data_offset > file_size ||
        ci->unpacked_size > (uint64_t)1 << 31)
        return ltc_error_set(err, LTC_ERR_FORMAT, "%s: chunk %d claims %lu packed / %lu unpacked bytes in a "
                             "%lu-byte file", j->name, (int)ci->idx, (unsigned long)ci->packed_size,
                             (unsigned long)ci->unpacked_size, (unsigned long)file_size);
    if (!*initialised) {
        rv = exr_decoding_initialize(j->ctx, 0, ci, dec);
        if (rv != EXR_ERR_SUCCESS)
            return exr_fail(err, j->st, j->name, "decoder init", rv);
        *initialised = 1;
        s = bind_chunk(j, dec, cx, cy, ci->width, ci->height, err);
        if (s != LTC_OK)
            return s;
        rv = exr_decoding_choose_default_routines(j->ctx, 0, dec);
        if (rv != EXR_ERR_SUCCESS)
            return exr_fail(err, j->st, j->name, "decoder setup", rv);
    } else {
        rv = exr_decoding_update(j->ctx, 0, ci, dec);
        if (rv != EXR_ERR_SUCCESS)
            return exr_fail(err, j->st, j->name, "decoder update", rv);
        s = bind_chunk(j, dec, cx, cy, ci->width, ci->height, err);
        if (s != LTC_OK)
            return s;
    }
    rv = exr_decoding_run(j->ctx, 0, dec);
    if (rv != EXR_ERR_SUCCESS) {
        if (rv == EXR_ERR_FEATURE_NOT_IMPLEMENTED)
            return ltc_error_set(err, LTC_ERR_UNSUPPORTED, "%s: %s compression is not implemented by this "
                                 "OpenEXRCore (%s)", j->name, comp_name((exr_compression_t)ci->compression),
                                 exr_get_error_code_as_string(rv));
        return exr_fail(err, j->st, j->name, "decoding", rv);
    }
    return scatter_chunk(j, dec, cx, cy, err);
}

static ltc_status read_image(const ltc_io *io, const ltc_load_options *opt, ltc_arena *arena, ltc_image *out,
                             ltc_error *err)
{
    ltc_load_limits lim;
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    exr_context_t ctx = NULL;
    rd_state st;
    read_job job;
    exr_result_t rv;
    exr_storage_t storage;
    exr_attr_box2i_t dw;
    const exr_attr_chlist_t *chl = NULL;
    exr_decode_pipeline_t dec = EXR_DECODE_PIPELINE_INITIALIZER;
    int initialised = 0, nparts = 0, c, k, have_colour;
    const char *name = io->name ? io->name : "exr";
    char prefix[256];
    size_t prefix_len = 0;
    ltc_status s = LTC_OK;
    uint64_t fsize = 0;
    int64_t i, npix;

    ltc_load_limits_resolve(opt ? &opt->limits : NULL, &lim);
    if (io->size(io->user, &fsize) != LTC_OK)
        return ltc_error_set(err, LTC_ERR_IO, "%s: cannot query the size", name);
    if (fsize > lim.max_file_bytes)
        return ltc_error_set(err, LTC_ERR_LIMIT, "%s: %lu bytes exceed the file limit", name, (unsigned long)fsize);
    memset(&st, 0, sizeof st);
    st.io = io;
    st.size = fsize;
    init.user_data = &st;
    init.read_fn = on_read;
    init.size_fn = on_size;
    init.error_handler_fn = on_error;
    init.max_image_width = lim.max_image_width > INT32_MAX ? INT32_MAX : (int)lim.max_image_width;
    init.max_image_height = lim.max_image_height > INT32_MAX ? INT32_MAX : (int)lim.max_image_height;
    init.max_tile_width = init.max_image_width;
    init.max_tile_height = init.max_image_height;
    init.flags = EXR_CONTEXT_FLAG_DISABLE_CHUNK_RECONSTRUCTION;
    rv = exr_start_read(&ctx, name, &init);
    if (rv != EXR_ERR_SUCCESS) {
        s = exr_fail(err, &st, name, "header", rv);
        goto done;
    }
    if (exr_get_count(ctx, &nparts) != EXR_ERR_SUCCESS || nparts < 1) {
        s = ltc_error_set(err, LTC_ERR_FORMAT, "%s: no image part", name);
        goto done;
    }
    rv = exr_get_storage(ctx, 0, &storage);
    if (rv != EXR_ERR_SUCCESS) {
        s = exr_fail(err, &st, name, "storage", rv);
        goto done;
    }
    if (storage != EXR_STORAGE_SCANLINE && storage != EXR_STORAGE_TILED) {
        s = ltc_error_set(err, LTC_ERR_UNSUPPORTED, "%s: deep images are not supported", name);
        goto done;
    }
    rv = exr_get_data_window(ctx, 0, &dw);
    if (rv == EXR_ERR_SUCCESS)
        rv = exr_get_channels(ctx, 0, &chl);
    if (rv != EXR_ERR_SUCCESS || !chl) {
        s = exr_fail(err, &st, name, "data window / channels", rv);
        goto done;
    }
    memset(&job, 0, sizeof job);
    job.ctx = ctx;
    job.st = &st;
    job.name = name;
    job.x0 = dw.min.x;
    job.y0 = dw.min.y;
    job.w = (int64_t)dw.max.x - dw.min.x + 1;
    job.h = (int64_t)dw.max.y - dw.min.y + 1;
    if (job.w <= 0 || job.h <= 0) {
        s = ltc_error_set(err, LTC_ERR_FORMAT, "%s: empty data window", name);
        goto done;
    }
    if (job.w > (int64_t)lim.max_image_width || job.h > (int64_t)lim.max_image_height ||
        (uint64_t)job.w * (uint64_t)job.h > lim.max_image_pixels) {
        s = ltc_error_set(err, LTC_ERR_LIMIT, "%s: %ldx%ld pixels exceed the image limits", name, (long)job.w,
                          (long)job.h);
        goto done;
    }
    /* channel plan: bare names first, else the first layer that has R, G, B, A or Y */
    for (k = 0; k < SLOT_COUNT; k++)
        job.slot[k].index = -1;
    for (c = 0; c < chl->num_channels; c++) {
        const char *nm = chl->entries[c].name.str;
        for (k = 0; k < SLOT_COUNT; k++)
            if (nm && strcmp(nm, slot_names[k]) == 0)
                job.slot[k].index = c;
    }
    have_colour = 0;
    for (k = 0; k < SLOT_COUNT; k++)
        have_colour |= job.slot[k].index >= 0;
    if (!have_colour) {
        for (c = 0; c < chl->num_channels && !prefix_len; c++) {
            const char *nm = chl->entries[c].name.str;
            const char *dot = nm ? strrchr(nm, '.') : NULL;
            if (dot && (size_t)(dot - nm) + 1 < sizeof prefix)
                for (k = 0; k < SLOT_A + 1; k++)
                    if (strcmp(dot + 1, slot_names[k]) == 0) {
                        prefix_len = (size_t)(dot - nm) + 1;
                        memcpy(prefix, nm, prefix_len);
                    }
        }
        if (prefix_len)
            for (c = 0; c < chl->num_channels; c++) {
                const char *nm = chl->entries[c].name.str;
                if (nm && strncmp(nm, prefix, prefix_len) == 0)
                    for (k = 0; k < SLOT_COUNT; k++)
                        if (strcmp(nm + prefix_len, slot_names[k]) == 0)
                            job.slot[k].index = c;
            }
    }
    if (job.slot[SLOT_R].index >= 0 || job.slot[SLOT_G].index >= 0 || job.slot[SLOT_B].index >= 0)
        job.slot[SLOT_Y].index = job.slot[SLOT_RY].index = job.slot[SLOT_BY].index = -1;
    else if (job.slot[SLOT_Y].index < 0 && job.slot[SLOT_A].index < 0) {
        /* nothing this loader reads (a depth-only file): refuse rather than invent black with A = 1. An alpha-only
         * matte keeps its data in A (black colour, as OpenEXR's RgbaInputFile reads it). */
        char list[160];
        size_t used = 0;
        list[0] = 0;
        for (c = 0; c < chl->num_channels && used + 8 < sizeof list; c++) {
            const char *nm = chl->entries[c].name.str ? chl->entries[c].name.str : "?";
            used += ltc_format(list + used, sizeof list - used, "%s%s", c ? ", " : "", nm);
            if (used >= sizeof list)
                used = sizeof list - 1;
        }
        if (c < chl->num_channels && used + 4 < sizeof list)
            ltc_format(list + used, sizeof list - used, ", ...");
        s = ltc_error_set(err, LTC_ERR_UNSUPPORTED, "%s: no colour channels: %s (none of R, G, B, Y or A)", name,
                          chl->num_channels ? list : "none");
        goto done;
    }
    if (opt && (opt->flags & LTC_LOAD_HEADER_ONLY)) {
        out->width = (uint32_t)job.w;
        out->height = (uint32_t)job.h;
        out->channels = 4;
        out->encoding = LTC_IMAGE_LINEAR;
        out->data = NULL;
        goto done;
    }
    s = ltc_image_alloc(out, arena, (uint32_t)job.w, (uint32_t)job.h, 4, err);
    if (s != LTC_OK)
        goto done;
    job.rgba = out->data;
    npix = job.w * job.h;
    for (i = 0; i < npix; i++) {
        job.rgba[4 * i + 0] = job.rgba[4 * i + 1] = job.rgba[4 * i + 2] = 0.0f;
        job.rgba[4 * i + 3] = 1.0f;
    }
    for (k = 0; k < SLOT_COUNT; k++) {
        chan_plan *p = &job.slot[k];
        const exr_attr_chlist_entry_t *e;
        if (p->index < 0)
            continue;
        e = &chl->entries[p->index];
        p->xs = e->x_sampling;
        p->ys = e->y_sampling;
        if (p->xs < 1 || p->ys < 1 || p->xs > job.w || p->ys > job.h) {
            s = ltc_error_set(err, LTC_ERR_FORMAT, "%s: channel %s sampling %dx%d", name, slot_names[k], p->xs,
                              p->ys);
            goto done;
        }
        if (p->xs != 1 || p->ys != 1 || k == SLOT_RY || k == SLOT_BY) {
            void *mem = NULL;
            if (storage == EXR_STORAGE_TILED && (p->xs != 1 || p->ys != 1)) {
                s = ltc_error_set(err, LTC_ERR_FORMAT, "%s: subsampled channel %s in a tiled file", name,
                                  slot_names[k]);
                goto done;
            }
            p->pw = count_multiples(job.x0, job.x0 + job.w, p->xs);
            p->ph = count_multiples(job.y0, job.y0 + job.h, p->ys);
            if (p->pw < 1 || p->ph < 1) {
                s = ltc_error_set(err, LTC_ERR_FORMAT, "%s: channel %s has no samples", name, slot_names[k]);
                goto done;
            }
            s = ltc_arena_calloc(arena, (size_t)(p->pw * p->ph), sizeof(float), 0, &mem);
            if (s != LTC_OK) {
                s = ltc_error_set(err, s, "%s: subsampled plane does not fit the arena", name);
                goto done;
            }
            p->plane = (float *)mem;
        }
    }
    if (job.slot[SLOT_Y].index >= 0 && job.slot[SLOT_Y].plane) {
        s = ltc_error_set(err, LTC_ERR_UNSUPPORTED, "%s: subsampled luminance channel", name);
        goto done;
    }
    for (k = SLOT_R; k <= SLOT_A; k++)
        if (job.slot[k].plane) {
            s = ltc_error_set(err, LTC_ERR_UNSUPPORTED, "%s: subsampled %s channel", name, slot_names[k]);
            goto done;
        }

    if (storage == EXR_STORAGE_SCANLINE) {
        int32_t spc = 0;
        int64_t y;
        rv = exr_get_scanlines_per_chunk(ctx, 0, &spc);
        if (rv != EXR_ERR_SUCCESS || spc < 1) {
            s = exr_fail(err, &st, name, "scanlines per chunk", rv);
            goto done;
        }
        s = alloc_scratch(&job, arena, job.w * (spc < job.h ? spc : job.h), chl->num_channels, &lim, err);
        if (s != LTC_OK)
            goto done;
        for (y = job.y0; y < job.y0 + job.h; y += spc) {
            exr_chunk_info_t ci;
            rv = exr_read_scanline_chunk_info(ctx, 0, (int)y, &ci);
            if (rv != EXR_ERR_SUCCESS) {
                s = exr_fail(err, &st, name, "scanline chunk", rv);
                goto done;
            }
            s = decode_chunk(&job, &dec, &initialised, &ci, job.x0, ci.start_y, fsize, err);
            if (s != LTC_OK)
                goto done;
        }
    } else {
        uint32_t tw, th;
        int32_t lw = 0, lh = 0, tx, ty, ntx, nty;
        exr_tile_level_mode_t lm;
        exr_tile_round_mode_t rm;
        rv = exr_get_tile_descriptor(ctx, 0, &tw, &th, &lm, &rm);
        if (rv == EXR_ERR_SUCCESS)
            rv = exr_get_level_sizes(ctx, 0, 0, 0, &lw, &lh);
        if (rv != EXR_ERR_SUCCESS || tw < 1 || th < 1) {
            s = exr_fail(err, &st, name, "tile description", rv);
            goto done;
        }
        if (lw != job.w || lh != job.h) {
            s = ltc_error_set(err, LTC_ERR_FORMAT, "%s: level 0 is %dx%d, data window %ldx%ld", name, lw, lh,
                              (long)job.w, (long)job.h);
            goto done;
        }
        s = alloc_scratch(&job, arena, ((int64_t)tw < job.w ? (int64_t)tw : job.w) *
                                           ((int64_t)th < job.h ? (int64_t)th : job.h), chl->num_channels, &lim, err);
        if (s != LTC_OK)
            goto done;
        ntx = (int32_t)((job.w + tw - 1) / tw);
        nty = (int32_t)((job.h + th - 1) / th);
        for (ty = 0; ty < nty; ty++)
            for (tx = 0; tx < ntx; tx++) {
                exr_chunk_info_t ci;
                rv = exr_read_tile_chunk_info(ctx, 0, tx, ty, 0, 0, &ci);
                if (rv != EXR_ERR_SUCCESS) {
                    s = exr_fail(err, &st, name, "tile chunk", rv);
                    goto done;
                }
                s = decode_chunk(&job, &dec, &initialised, &ci, job.x0 + (int64_t)tx * tw,
                                 job.y0 + (int64_t)ty * th, fsize, err);
                if (s != LTC_OK)
                    goto done;
            }
    }
    /* luminance / chroma */
    if (job.slot[SLOT_Y].index >= 0 && job.slot[SLOT_R].index < 0 && job.slot[SLOT_G].index < 0 &&
        job.slot[SLOT_B].index < 0) {
        const chan_plan *ry = &job.slot[SLOT_RY], *by = &job.slot[SLOT_BY];
        int64_t x, yy;
        for (yy = 0; yy < job.h; yy++)
            for (x = 0; x < job.w; x++) {
                float *p = job.rgba + (yy * job.w + x) * 4;
                float Y = p[1], r = Y, b = Y;
                if (ry->index >= 0 && by->index >= 0) {
                    float vr, vb;
                    if (ry->plane) {
                        int64_t ri = count_multiples(job.y0, job.y0 + yy + 1, ry->ys) - 1;
                        int64_t rc = count_multiples(job.x0, job.x0 + x + 1, ry->xs) - 1;
                        vr = ry->plane[(ri < 0 ? 0 : ri) * ry->pw + (rc < 0 ? 0 : rc)];
                    } else {
                        vr = 0.0f; /* full-resolution RY was not bound (never happens: slots R..A only) */
                    }
                    if (by->plane) {
                        int64_t bi = count_multiples(job.y0, job.y0 + yy + 1, by->ys) - 1;
                        int64_t bc = count_multiples(job.x0, job.x0 + x + 1, by->xs) - 1;
                        vb = by->plane[(bi < 0 ? 0 : bi) * by->pw + (bc < 0 ? 0 : bc)];
                    } else {
                        vb = 0.0f;
                    }
                    r = (vr + 1.0f) * Y;
                    b = (vb + 1.0f) * Y;
                    p[0] = r;
                    p[2] = b;
                    p[1] = (Y - r * 0.2126f - b * 0.0722f) / 0.7152f;
                    /* chroma that cannot be applied (Y = 0, infinite ratios): grey, as RgbaYca does for 0 */
                    if (Y == 0.0f || !(p[0] - p[0] == 0.0f && p[1] - p[1] == 0.0f && p[2] - p[2] == 0.0f))
                        p[0] = p[1] = p[2] = Y;
                } else {
                    p[0] = p[2] = Y;
                }
            }
    }
done:
    if (initialised)
        exr_decoding_destroy(ctx, &dec);
    if (ctx)
        exr_finish(&ctx);
    return s;
}

ltc_status ltc_exr_load_io(const ltc_io *io, const ltc_load_options *opt, ltc_arena *arena, ltc_image *out,
                           ltc_error *err)
{
    if (!io || !io->read || !io->size || !out || (!arena && !(opt && (opt->flags & LTC_LOAD_HEADER_ONLY))))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "exr: NULL argument");
    if (io->version != LTC_PLUGIN_ABI_VERSION || (opt && opt->version && opt->version != LTC_PLUGIN_ABI_VERSION))
        return ltc_error_set(err, LTC_ERR_VERSION, "exr: io/options version mismatch");
    memset(out, 0, sizeof *out);
    return read_image(io, opt, arena, out, err);
}

ltc_status ltc_exr_load_memory(const void *data, size_t size, const ltc_load_options *opt, ltc_arena *arena,
                               ltc_image *out, ltc_error *err)
{
    ltc_io io;
    uint64_t state[4];
    if (!data && size)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "exr: NULL data");
    ltc_io_memory(&io, data, size, state);
    io.name = "exr (memory)";
    return ltc_exr_load_io(&io, opt, arena, out, err);
}

/* ---- writer: the library writes at offsets (the chunk table last), so collect in a heap buffer ---- */
typedef struct wr_buf {
    unsigned char *p;
    size_t size, cap;
    int failed;
} wr_buf;

static int64_t on_write(exr_const_context_t ctxt, void *ud, const void *buf, uint64_t sz, uint64_t off,
                        exr_stream_error_func_ptr_t error_cb)
{
    wr_buf *b = (wr_buf *)ud;
    uint64_t end = off + sz;
    (void)ctxt;
    (void)error_cb;
    if (end < off || end > (uint64_t)SIZE_MAX / 2) {
        b->failed = 1;
        return -1;
    }
    if (end > b->cap) {
        size_t cap = b->cap ? b->cap : 65536;
        unsigned char *p;
        while (cap < end)
            cap *= 2;
        p = (unsigned char *)realloc(b->p, cap);
        if (!p) {
            b->failed = 1;
            return -1;
        }
        memset(p + b->cap, 0, cap - b->cap);
        b->p = p;
        b->cap = cap;
    }
    memcpy(b->p + off, buf, (size_t)sz);
    if (end > b->size)
        b->size = (size_t)end;
    return (int64_t)sz;
}

ltc_status ltc_exr_write(const ltc_image *img, const ltc_write_options *opt, const ltc_writer *w,
                         ltc_error *err)
{
    static const char *const names4[] = {"R", "G", "B", "A"}, *const names3[] = {"R", "G", "B"},
                             *const names2[] = {"Y", "A"}, *const names1[] = {"Y"};
    const char *const *names;
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    exr_context_t ctx = NULL;
    exr_encode_pipeline_t enc = EXR_ENCODE_PIPELINE_INITIALIZER;
    exr_compression_t comp = EXR_COMPRESSION_ZIP;
    exr_pixel_type_t pt = EXR_PIXEL_HALF;
    wr_buf buf;
    rd_state st;
    exr_result_t rv;
    ltc_status s = LTC_OK;
    int part = 0, initialised = 0, c, k;
    int32_t spc = 0, y;
    uint32_t nc;
    const char *name;
    if (!w || !w->write || !w->commit || !w->abort)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "exr write: incomplete writer");
    name = w->name ? w->name : "exr";
    s = ltc_image_validate(img, err);
    if (s != LTC_OK) {
        w->abort(w->user);
        return s;
    }
    if (img->width > INT32_MAX / 2 || img->height > INT32_MAX / 2) {
        w->abort(w->user);
        return ltc_error_set(err, LTC_ERR_LIMIT, "%s: image too large for EXR", name);
    }
    if (opt && opt->pixel_type == LTC_PIXEL_FLOAT)
        pt = EXR_PIXEL_FLOAT;
    else if (opt && opt->pixel_type && opt->pixel_type != LTC_PIXEL_HALF) {
        w->abort(w->user);
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "%s: unknown pixel type %u", name, opt->pixel_type);
    }
    if (opt) {
        switch (opt->compression) {
        case LTC_COMPRESSION_DEFAULT:
        case LTC_COMPRESSION_ZIP: comp = EXR_COMPRESSION_ZIP; break;
        case LTC_COMPRESSION_PIZ: comp = EXR_COMPRESSION_PIZ; break;
        case LTC_COMPRESSION_NONE: comp = EXR_COMPRESSION_NONE; break;
        default:
            w->abort(w->user);
            return ltc_error_set(err, LTC_ERR_INVALID_ARG, "%s: unknown compression %u", name, opt->compression);
        }
    }
    nc = img->channels;
    names = nc == 4 ? names4 : nc == 3 ? names3 : nc == 2 ? names2 : names1;
    memset(&buf, 0, sizeof buf);
    memset(&st, 0, sizeof st);
    init.user_data = &buf;
    init.write_fn = on_write;
    init.error_handler_fn = NULL;
    rv = exr_start_write(&ctx, name, EXR_WRITE_FILE_DIRECTLY, &init);
    if (rv == EXR_ERR_SUCCESS)
        rv = exr_add_part(ctx, NULL, EXR_STORAGE_SCANLINE, &part);
    if (rv == EXR_ERR_SUCCESS)
        rv = exr_initialize_required_attr_simple(ctx, part, (int32_t)img->width, (int32_t)img->height, comp);
    if (rv == EXR_ERR_SUCCESS) /* the mark by which ltcir's tools know a file it wrote (tools/common/tool_outputs.h) */
        rv = exr_attr_set_string(ctx, part, "software", "ltcir");
    for (c = 0; c < (int)nc && rv == EXR_ERR_SUCCESS; c++)
        rv = exr_add_channel(ctx, part, names[c], pt, EXR_PERCEPTUALLY_LOGARITHMIC, 1, 1);
    if (rv == EXR_ERR_SUCCESS)
        rv = exr_write_header(ctx);
    if (rv == EXR_ERR_SUCCESS)
        rv = exr_get_scanlines_per_chunk(ctx, part, &spc);
    if (rv != EXR_ERR_SUCCESS) {
        s = exr_fail(err, &st, name, "write header", rv);
        goto done;
    }
    for (y = 0; y < (int32_t)img->height; y += spc) {
        exr_chunk_info_t ci;
        rv = exr_write_scanline_chunk_info(ctx, part, y, &ci);
        if (rv != EXR_ERR_SUCCESS)
            break;
        if (!initialised) {
            rv = exr_encoding_initialize(ctx, part, &ci, &enc);
            if (rv != EXR_ERR_SUCCESS)
                break;
            initialised = 1;
        } else {
            rv = exr_encoding_update(ctx, part, &ci, &enc);
            if (rv != EXR_ERR_SUCCESS)
                break;
        }
        for (c = 0; c < enc.channel_count; c++) {
            exr_coding_channel_info_t *ch = &enc.channels[c];
            for (k = 0; k < (int)nc; k++)
                if (strcmp(ch->channel_name, names[k]) == 0) {
                    ch->user_bytes_per_element = 4;
                    ch->user_data_type = EXR_PIXEL_FLOAT;
                    ch->user_pixel_stride = (int32_t)(4 * nc);
                    ch->user_line_stride = (int32_t)(4 * nc * img->width);
                    ch->encode_from_ptr =
                        (const uint8_t *)(img->data + ((size_t)ci.start_y * img->width) * nc + (size_t)k);
                }
        }
        if (initialised == 1) {
            rv = exr_encoding_choose_default_routines(ctx, part, &enc);
            if (rv != EXR_ERR_SUCCESS)
                break;
            initialised = 2;
        }
        rv = exr_encoding_run(ctx, part, &enc);
        if (rv != EXR_ERR_SUCCESS)
            break;
    }
    if (rv != EXR_ERR_SUCCESS) {
        s = exr_fail(err, &st, name, "encoding", rv);
        goto done;
    }
done:
    if (initialised)
        exr_encoding_destroy(ctx, &enc);
    if (ctx) {
        rv = exr_finish(&ctx);
        if (s == LTC_OK && rv != EXR_ERR_SUCCESS)
            s = exr_fail(err, &st, name, "finish", rv);
    }
    if (s == LTC_OK && buf.failed)
        s = ltc_error_set(err, LTC_ERR_NOMEM, "%s: out of heap memory while encoding", name);
    if (s == LTC_OK)
        s = ltc_writer_write(w, buf.p, buf.size, err);
    free(buf.p);
    if (s == LTC_OK)
        s = ltc_writer_commit(w, err); /* frees the file writer's name: `name` is not used after it */
    else
        w->abort(w->user);
    return s;
}

/* ---- plugin vtable ---- */
static int exr_probe(void *user, const void *head, size_t n, const char *hint)
{
    const unsigned char *h = (const unsigned char *)head;
    (void)user;
    if (n >= 4 && h[0] == 0x76 && h[1] == 0x2f && h[2] == 0x31 && h[3] == 0x01)
        return 100;
    if (hint) {
        size_t l = strlen(hint);
        if (l >= 4 && (strcmp(hint + l - 4, ".exr") == 0 || strcmp(hint + l - 4, ".EXR") == 0))
            return 10;
    }
    return 0;
}

static ltc_status exr_p_load_memory(void *user, const void *data, size_t size, const ltc_load_options *opt,
                                    ltc_arena *arena, ltc_asset *out, ltc_error *err)
{
    (void)user;
    memset(out, 0, sizeof *out);
    out->kind = LTC_ASSET_IMAGE;
    memcpy(out->format, "exr", 4);
    return ltc_exr_load_memory(data, size, opt, arena, &out->image, err);
}

static ltc_status exr_p_load_io(void *user, const ltc_io *io, const ltc_load_options *opt, ltc_arena *arena,
                                ltc_asset *out, ltc_error *err)
{
    (void)user;
    memset(out, 0, sizeof *out);
    out->kind = LTC_ASSET_IMAGE;
    memcpy(out->format, "exr", 4);
    return ltc_exr_load_io(io, opt, arena, &out->image, err);
}

static ltc_status exr_p_write(void *user, const ltc_asset *asset, const ltc_write_options *opt,
                              const ltc_writer *w, ltc_error *err)
{
    (void)user;
    if (!asset || asset->kind != LTC_ASSET_IMAGE) {
        if (w && w->abort)
            w->abort(w->user);
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "exr write: not an image asset");
    }
    return ltc_exr_write(&asset->image, opt, w, err);
}

static const ltc_plugin exr_plugin = {
    LTC_PLUGIN_ABI_VERSION, "exr", EXR_PLUGIN_VERSION, LTC_ASSET_IMAGE, LTC_ASSET_IMAGE, NULL,
    exr_probe, exr_p_load_memory, exr_p_load_io, exr_p_write};

const ltc_plugin *ltc_plugin_exr(void)
{
    return &exr_plugin;
}
