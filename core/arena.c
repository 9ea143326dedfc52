/* core/arena.c -- aligned bump allocation in caller memory. */
#include <stdint.h>
#include <string.h>

#include "ltcir/arena.h"

static int is_pow2(size_t x) { return x && !(x & (x - 1)); }

ltc_status ltc_arena_init(ltc_arena *arena, void *buffer, size_t size)
{
    uintptr_t p, aligned;
    if (!arena)
        return LTC_ERR_INVALID_ARG;
    memset(arena, 0, sizeof *arena);
    if (!buffer)
        return size ? LTC_ERR_INVALID_ARG : LTC_OK;
    p = (uintptr_t)buffer;
    aligned = (p + (LTC_ARENA_BASE_ALIGN - 1u)) & ~(uintptr_t)(LTC_ARENA_BASE_ALIGN - 1u);
    if (aligned - p >= size)
        return LTC_OK; /* too small to hold one aligned byte: an empty, valid arena */
    arena->base = (unsigned char *)buffer + (aligned - p);
    arena->capacity = size - (size_t)(aligned - p);
    return LTC_OK;
}

size_t ltc_arena_cost(size_t offset, size_t size, size_t align)
{
    size_t pad;
    if (align == 0)
        align = LTC_ARENA_DEFAULT_ALIGN;
    pad = (align - (offset & (align - 1u))) & (align - 1u);
    if (pad > SIZE_MAX - size)
        return SIZE_MAX;
    return pad + size;
}

ltc_status ltc_arena_alloc(ltc_arena *arena, size_t size, size_t align, void **out)
{
    size_t offset, cost, end;
    if (out)
        *out = NULL;
    if (!arena || !out)
        return LTC_ERR_INVALID_ARG;
    if (align == 0)
        align = LTC_ARENA_DEFAULT_ALIGN;
    if (!is_pow2(align))
        return LTC_ERR_INVALID_ARG;
    offset = arena->used;
    if (align > LTC_ARENA_BASE_ALIGN && arena->base) {
        /* padding depends on the real address */
        uintptr_t at = (uintptr_t)(arena->base + offset);
        size_t pad = (size_t)((align - (at & (align - 1u))) & (align - 1u));
        cost = pad > SIZE_MAX - size ? SIZE_MAX : pad + size;
    } else {
        cost = ltc_arena_cost(offset, size, align);
    }
    end = cost > SIZE_MAX - offset ? SIZE_MAX : offset + cost;
    if (end > arena->needed)
        arena->needed = end;
    if (end > arena->capacity || (size > 0 && !arena->base) || end == SIZE_MAX) {
        arena->failed++;
        return LTC_ERR_NOMEM;
    }
    if (!arena->base) { /* size 0 in an empty arena: any aligned non-NULL pointer will do */
        *out = (void *)(uintptr_t)align;
        return LTC_OK;
    }
    *out = arena->base + (end - size);
    arena->used = end;
    if (end > arena->high_water)
        arena->high_water = end;
    return LTC_OK;
}

ltc_status ltc_arena_alloc_array(ltc_arena *arena, size_t count, size_t elem_size, size_t align, void **out)
{
    if (out)
        *out = NULL;
    if (elem_size && count > SIZE_MAX / elem_size) {
        if (arena)
            arena->failed++;
        return LTC_ERR_LIMIT;
    }
    return ltc_arena_alloc(arena, count * elem_size, align, out);
}

ltc_status ltc_arena_calloc(ltc_arena *arena, size_t count, size_t elem_size, size_t align, void **out)
{
    ltc_status st = ltc_arena_alloc_array(arena, count, elem_size, align, out);
    if (st == LTC_OK && count != 0 && elem_size != 0)
        memset(*out, 0, count * elem_size);
    return st;
}

ltc_status ltc_arena_split(ltc_arena *parent, size_t size, ltc_arena *child)
{
    void *mem;
    ltc_status st;
    if (!child)
        return LTC_ERR_INVALID_ARG;
    st = ltc_arena_alloc(parent, size, LTC_ARENA_BASE_ALIGN, &mem);
    if (st != LTC_OK) {
        memset(child, 0, sizeof *child);
        return st;
    }
    return ltc_arena_init(child, size ? mem : NULL, size);
}

ltc_arena_mark ltc_arena_save(const ltc_arena *arena)
{
    ltc_arena_mark m;
    m.used = arena ? arena->used : 0;
    return m;
}

ltc_status ltc_arena_rewind(ltc_arena *arena, ltc_arena_mark mark)
{
    if (!arena || mark.used > arena->used)
        return LTC_ERR_INVALID_ARG;
    arena->used = mark.used;
    return LTC_OK;
}

void ltc_arena_reset(ltc_arena *arena)
{
    if (arena)
        arena->used = 0;
}

size_t ltc_arena_used(const ltc_arena *arena) { return arena ? arena->used : 0; }
size_t ltc_arena_remaining(const ltc_arena *arena) { return arena ? arena->capacity - arena->used : 0; }
size_t ltc_arena_high_water(const ltc_arena *arena) { return arena ? arena->high_water : 0; }
size_t ltc_arena_needed(const ltc_arena *arena) { return arena ? arena->needed : 0; }

size_t ltc_arena_next(size_t offset, size_t size, size_t align)
{
    size_t c;
    if (offset == SIZE_MAX || size == SIZE_MAX)
        return SIZE_MAX;
    c = ltc_arena_cost(offset, size, align);
    return c > SIZE_MAX - offset ? SIZE_MAX : offset + c;
}
