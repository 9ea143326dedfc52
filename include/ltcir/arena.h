/* ltcir/arena.h -- fixed memory from the caller: an aligned bump allocator with marks and a high-water mark.
 *
 * ltcir never allocates. Every object that needs memory takes an ltc_arena built on a buffer the caller
 * owns (a static array on a microcontroller, one malloc in a desktop tool) and either tells its size up
 * front (`*_bytes()` functions) or can be measured: run it once in a large arena and read
 * ltc_arena_high_water(). Sizes are exact and reproducible because the arena aligns every allocation
 * relative to its own base, which ltc_arena_init rounds up to LTC_ARENA_BASE_ALIGN: a job that measured
 * N bytes runs in a buffer of N bytes aligned to LTC_ARENA_BASE_ALIGN (or of N + LTC_ARENA_BASE_ALIGN - 1
 * bytes at any address) and fails with LTC_ERR_NOMEM in one byte less.
 *
 * Usage:
 *     static unsigned char mem[1 << 16];
 *     ltc_arena a;
 *     float *xs;
 *     ltc_arena_init(&a, mem, sizeof mem);
 *     if (ltc_arena_alloc_array(&a, n, sizeof *xs, 0, (void **)&xs) != LTC_OK) { ...too small... }
 *     ltc_arena_mark m = ltc_arena_save(&a);
 *     ... scratch allocations ...
 *     ltc_arena_rewind(&a, m);            (frees everything allocated after the mark)
 *
 * An arena is not thread-safe; give each thread its own (or carve sub-arenas with ltc_arena_split).
 */
#ifndef LTCIR_ARENA_H
#define LTCIR_ARENA_H

#include <stddef.h>
#include "status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Default alignment of an allocation (a cache line; enough for AVX-512 loads). */
#define LTC_ARENA_DEFAULT_ALIGN 64u
/* ltc_arena_init skips up to LTC_ARENA_BASE_ALIGN - 1 bytes to align the base; alignments up to this value
 * therefore give address-independent sizes. Larger power-of-two alignments work but their padding depends
 * on the buffer's address. */
#define LTC_ARENA_BASE_ALIGN 64u

typedef struct ltc_arena {
    unsigned char *base;  /* aligned start of the usable buffer (NULL for an empty arena) */
    size_t capacity;      /* usable bytes from base */
    size_t used;          /* bytes in use, padding included */
    size_t high_water;    /* the largest `used` ever reached */
    size_t needed;        /* the largest `used` any request would have reached, refused ones included */
    size_t failed;        /* number of requests refused with LTC_ERR_NOMEM since init */
} ltc_arena;

/* A position to rewind to. */
typedef struct ltc_arena_mark {
    size_t used;
} ltc_arena_mark;

/* Build an arena on `buffer` of `size` bytes. `buffer` may be NULL only with size 0 (an arena that refuses
 * every non-empty request, useful to probe sizes). Returns LTC_ERR_INVALID_ARG for a NULL arena or a NULL
 * buffer with a non-zero size. */
ltc_status ltc_arena_init(ltc_arena *arena, void *buffer, size_t size);

/* Allocate `size` bytes aligned to `align` (0 means LTC_ARENA_DEFAULT_ALIGN; otherwise a power of two).
 * On success *out points to the block (contents undefined). On LTC_ERR_NOMEM, *out is NULL, nothing is
 * allocated, and the arena stays usable; `needed` records what the request would have needed, so one
 * run in a too-small arena still tells a size that would have been enough for the allocations so far.
 * size 0 returns a valid, aligned, non-dereferenceable pointer. */
ltc_status ltc_arena_alloc(ltc_arena *arena, size_t size, size_t align, void **out);

/* ltc_arena_alloc for `count` elements of `elem_size` bytes, refusing (LTC_ERR_LIMIT) a product that
 * overflows size_t. Use this for every size that comes from a file. */
ltc_status ltc_arena_alloc_array(ltc_arena *arena, size_t count, size_t elem_size, size_t align, void **out);

/* As ltc_arena_alloc_array, and the block is zero-filled. */
ltc_status ltc_arena_calloc(ltc_arena *arena, size_t count, size_t elem_size, size_t align, void **out);

/* Carve `size` bytes from `parent` into a fresh arena `child` (e.g. per-thread scratch). */
ltc_status ltc_arena_split(ltc_arena *parent, size_t size, ltc_arena *child);

ltc_arena_mark ltc_arena_save(const ltc_arena *arena);
/* Release everything allocated after `mark`. A mark from a later position than the current one, or from
 * another arena, is ignored (LTC_ERR_INVALID_ARG). */
ltc_status ltc_arena_rewind(ltc_arena *arena, ltc_arena_mark mark);
/* Release everything; the high-water mark is kept. */
void ltc_arena_reset(ltc_arena *arena);

size_t ltc_arena_used(const ltc_arena *arena);
size_t ltc_arena_remaining(const ltc_arena *arena);
size_t ltc_arena_high_water(const ltc_arena *arena);
size_t ltc_arena_needed(const ltc_arena *arena);

/* Bytes that `size` bytes at `align` occupy in an arena currently at `offset` (padding included): the
 * building block of the `*_bytes()` sizing functions. Saturates at SIZE_MAX. */
size_t ltc_arena_cost(size_t offset, size_t size, size_t align);
/* offset + ltc_arena_cost(offset, size, align): where the next allocation starts, saturating at SIZE_MAX (an
 * offset or size of SIZE_MAX gives SIZE_MAX). Chain it to size a sequence of allocations. */
size_t ltc_arena_next(size_t offset, size_t size, size_t align);

#ifdef __cplusplus
}
#endif
#endif /* LTCIR_ARENA_H */
