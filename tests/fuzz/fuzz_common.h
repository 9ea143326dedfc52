/* tests/fuzz/fuzz_common.h -- shared by the fuzz harnesses: one arena (allocated once), tight limits so a
 * hostile header cannot make a run slow or huge, and invariant checks that abort (a finding) when a loader
 * returns LTC_OK with an inconsistent object or fails without a message. */
#ifndef LTC_FUZZ_COMMON_H
#define LTC_FUZZ_COMMON_H

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ltcir/plugin.h"

#define LTC_FUZZ_ARENA_BYTES ((size_t)96 << 20)

static inline ltc_arena *ltc_fuzz_arena(void)
{
    static ltc_arena arena;
    static void *block;
    if (!block) {
        block = malloc(LTC_FUZZ_ARENA_BYTES);
        if (!block)
            abort();
    }
    ltc_arena_init(&arena, block, LTC_FUZZ_ARENA_BYTES);
    return &arena;
}

static inline void ltc_fuzz_options(ltc_load_options *opt)
{
    memset(opt, 0, sizeof *opt);
    opt->version = LTC_PLUGIN_ABI_VERSION;
    opt->limits.max_file_bytes = 16u << 20;
    opt->limits.max_image_width = 4096;
    opt->limits.max_image_height = 4096;
    opt->limits.max_image_pixels = 1u << 20;
    opt->limits.max_vertices = 1u << 20;
    opt->limits.max_indices = 3u << 20;
    opt->limits.max_primitives = 1024;
    opt->limits.max_materials = 256;
    opt->limits.max_textures = 16;
    opt->limits.max_frames = 64;
    opt->limits.max_nodes = 1024;
}

#define LTC_FUZZ_ASSERT(cond)                                                            \
    do {                                                                                 \
        if (!(cond)) {                                                                   \
            fprintf(stderr, "fuzz invariant failed: %s (%s:%d)\n", #cond, __FILE__, __LINE__); \
            abort();                                                                     \
        }                                                                                \
    } while (0)

static inline void ltc_fuzz_check_status(ltc_status s, const ltc_error *err)
{
    if (s != LTC_OK) {
        LTC_FUZZ_ASSERT(s < LTC_STATUS_COUNT);
        LTC_FUZZ_ASSERT(err->status == s);
        LTC_FUZZ_ASSERT(err->message[0] != '\0');
        LTC_FUZZ_ASSERT(memchr(err->message, 0, sizeof err->message) != NULL);
    }
}

static inline void ltc_fuzz_check_image(const ltc_image *img)
{
    size_t i, n;
    volatile float sink = 0.0f;
    LTC_FUZZ_ASSERT(ltc_image_validate(img, NULL) == LTC_OK);
    n = (size_t)img->width * img->height * img->channels;
    for (i = 0; i < n; i++) /* touches every sample: ASan finds a short buffer, MSan-like use of garbage */
        sink += img->data[i];
    (void)sink;
}

static inline void ltc_fuzz_check_mesh(const ltc_mesh *m)
{
    uint32_t t;
    LTC_FUZZ_ASSERT(ltc_mesh_validate(m, NULL) == LTC_OK);
    for (t = 0; t < m->texture_count; t++)
        if (m->textures[t].data)
            ltc_fuzz_check_image(&m->textures[t]);
}

/* An io over `size` bytes at `data` for a harness's io->open (closed by its io->close; the bytes must outlive
 * it). */
typedef struct ltc_fuzz_file {
    uint64_t mem[4];
} ltc_fuzz_file;

static inline void ltc_fuzz_file_close(ltc_io *io)
{
    free(io->user);
}

static inline void ltc_fuzz_open_memory(ltc_io *out, const void *data, size_t size, const char *name)
{
    ltc_fuzz_file *st = (ltc_fuzz_file *)malloc(sizeof *st);
    if (!st)
        abort();
    ltc_io_memory(out, data, size, st->mem);
    out->user = st->mem;
    out->close = ltc_fuzz_file_close;
    out->name = name;
}

#endif
