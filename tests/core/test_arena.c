/* tests/core/test_arena.c -- the arena: alignment, exhaustion, rewind, high-water, exact sizing. */
#include <stdint.h>

#include "ltcir/arena.h"
#include "ltc_test.h"

static unsigned char buf[1 << 16];

static void t_alignment(void)
{
    ltc_arena a;
    size_t align;
    void *p;
    /* an unaligned buffer start: the base is rounded up, allocations honour any power of two */
    CHECK(ltc_arena_init(&a, buf + 3, sizeof buf - 3) == LTC_OK);
    CHECK(((uintptr_t)a.base % LTC_ARENA_BASE_ALIGN) == 0);
    CHECK(ltc_arena_alloc(&a, 1, 1, &p) == LTC_OK);
    CHECK(ltc_arena_alloc(&a, 5, 0, &p) == LTC_OK);
    CHECK(((uintptr_t)p % LTC_ARENA_DEFAULT_ALIGN) == 0);
    for (align = 1; align <= 4096; align *= 2) {
        CHECK(ltc_arena_alloc(&a, 3, align, &p) == LTC_OK);
        CHECK_MSG(((uintptr_t)p % align) == 0, "align %zu gave %p", align, p);
    }
    /* not a power of two */
    CHECK(ltc_arena_alloc(&a, 8, 24, &p) == LTC_ERR_INVALID_ARG);
    CHECK(p == NULL);
    /* size 0 gives an aligned non-NULL pointer and no space */
    {
        size_t before = ltc_arena_used(&a);
        CHECK(ltc_arena_alloc(&a, 0, 16, &p) == LTC_OK);
        CHECK(p != NULL && ((uintptr_t)p % 16) == 0);
        CHECK(ltc_arena_used(&a) - before < 16);
    }
    CHECK(ltc_arena_init(NULL, buf, 10) == LTC_ERR_INVALID_ARG);
    CHECK(ltc_arena_init(&a, NULL, 10) == LTC_ERR_INVALID_ARG);
    CHECK(ltc_arena_init(&a, NULL, 0) == LTC_OK);
    CHECK(ltc_arena_alloc(&a, 1, 0, &p) == LTC_ERR_NOMEM);
    CHECK(ltc_arena_alloc(NULL, 1, 0, &p) == LTC_ERR_INVALID_ARG);
}

static void t_exhaustion(void)
{
    ltc_arena a;
    void *p, *q;
    CHECK(ltc_arena_init(&a, buf, 256) == LTC_OK); /* buf is 64-aligned? not guaranteed: use capacity */
    CHECK(ltc_arena_alloc(&a, a.capacity + 1, 1, &p) == LTC_ERR_NOMEM);
    CHECK(p == NULL);
    CHECK(ltc_arena_used(&a) == 0);
    CHECK(a.failed == 1);
    CHECK(ltc_arena_needed(&a) == a.capacity + 1);
    /* still usable after the failure */
    CHECK(ltc_arena_alloc(&a, 16, 0, &p) == LTC_OK);
    CHECK(p != NULL);
    memset(p, 0xAB, 16);
    /* fill exactly to capacity, then one byte more fails */
    CHECK(ltc_arena_alloc(&a, ltc_arena_remaining(&a), 1, &q) == LTC_OK);
    CHECK(ltc_arena_remaining(&a) == 0);
    CHECK(ltc_arena_alloc(&a, 1, 1, &q) == LTC_ERR_NOMEM);
    /* overflow in count * size is refused, not wrapped */
    CHECK(ltc_arena_alloc_array(&a, SIZE_MAX / 2, 4, 0, &q) == LTC_ERR_LIMIT);
    CHECK(q == NULL);
    CHECK(ltc_arena_alloc(&a, SIZE_MAX, 1, &q) == LTC_ERR_NOMEM);
    ltc_arena_reset(&a);
    CHECK(ltc_arena_alloc(&a, SIZE_MAX - 3, 64, &q) == LTC_ERR_NOMEM);
    CHECK(ltc_arena_used(&a) == 0);
}

static void t_rewind(void)
{
    ltc_arena a, child;
    ltc_arena_mark m, late;
    void *p, *q, *r;
    int *z;
    size_t i;
    CHECK(ltc_arena_init(&a, buf, sizeof buf) == LTC_OK);
    CHECK(ltc_arena_alloc(&a, 100, 0, &p) == LTC_OK);
    m = ltc_arena_save(&a);
    CHECK(ltc_arena_alloc(&a, 1000, 0, &q) == LTC_OK);
    late = ltc_arena_save(&a);
    CHECK(ltc_arena_rewind(&a, m) == LTC_OK);
    CHECK(ltc_arena_used(&a) == m.used);
    /* the same allocation after a rewind returns the same memory */
    CHECK(ltc_arena_alloc(&a, 1000, 0, &r) == LTC_OK);
    CHECK(r == q);
    CHECK(ltc_arena_rewind(&a, m) == LTC_OK);
    /* a mark past the current position is refused */
    CHECK(ltc_arena_rewind(&a, late) == LTC_ERR_INVALID_ARG);
    CHECK(ltc_arena_used(&a) == m.used);
    /* calloc zero-fills memory that was dirty */
    memset(q, 0xFF, 1000);
    CHECK(ltc_arena_calloc(&a, 250, sizeof(int), 0, (void **)&z) == LTC_OK);
    for (i = 0; i < 250; i++)
        CHECK(z[i] == 0);
    /* split: a child arena inside the parent */
    CHECK(ltc_arena_split(&a, 512, &child) == LTC_OK);
    CHECK(child.capacity == 512);
    CHECK(ltc_arena_alloc(&child, 513, 1, &p) == LTC_ERR_NOMEM);
    CHECK(ltc_arena_alloc(&child, 512, 1, &p) == LTC_OK);
    CHECK((unsigned char *)p >= a.base && (unsigned char *)p + 512 <= a.base + a.used);
}

static void t_high_water(void)
{
    ltc_arena a;
    ltc_arena_mark m;
    void *p;
    CHECK(ltc_arena_init(&a, buf, sizeof buf) == LTC_OK);
    m = ltc_arena_save(&a);
    CHECK(ltc_arena_alloc(&a, 3000, 1, &p) == LTC_OK);
    CHECK(ltc_arena_high_water(&a) == 3000);
    CHECK(ltc_arena_rewind(&a, m) == LTC_OK);
    CHECK(ltc_arena_alloc(&a, 100, 1, &p) == LTC_OK);
    CHECK(ltc_arena_high_water(&a) == 3000); /* the peak survives rewinds */
    CHECK(ltc_arena_alloc(&a, 4000, 64, &p) == LTC_OK);
    CHECK(ltc_arena_high_water(&a) == 128 + 4000); /* 100 rounded up to 128, then 4000 */
    ltc_arena_reset(&a);
    CHECK(ltc_arena_used(&a) == 0);
    CHECK(ltc_arena_high_water(&a) == 4128);
    /* a refused request raises `needed`, not `high_water` */
    CHECK(ltc_arena_alloc(&a, sizeof buf + 1, 1, &p) == LTC_ERR_NOMEM);
    CHECK(ltc_arena_high_water(&a) == 4128);
    CHECK(ltc_arena_needed(&a) == sizeof buf + 1);
}

/* A "job" with mixed sizes and alignments: measured once, it runs in exactly that many bytes (on an
 * aligned buffer) and fails cleanly with one byte less. ltc_arena_cost predicts the same number. */
static ltc_status job(ltc_arena *a, size_t *predicted)
{
    static const size_t sizes[] = {7, 130, 1, 64, 4095, 33, 0, 900};
    static const size_t aligns[] = {0, 4, 1, 16, 64, 8, 32, 2};
    size_t i, off = 0, next = 0;
    void *p;
    for (i = 0; i < sizeof sizes / sizeof sizes[0]; i++) {
        ltc_status st = ltc_arena_alloc(a, sizes[i], aligns[i], &p);
        off += ltc_arena_cost(off, sizes[i], aligns[i]);
        next = ltc_arena_next(next, sizes[i], aligns[i]);
        CHECK(next == off);
        if (st != LTC_OK)
            return st;
        memset(p, (int)i, sizes[i]);
    }
    if (predicted)
        *predicted = off;
    return LTC_OK;
}

static void t_exact_size(void)
{
    static unsigned char big[1 << 15];
    ltc_arena a;
    size_t need, predicted = 0, shift;
    unsigned char *aligned = big + ((LTC_ARENA_BASE_ALIGN - ((uintptr_t)big % LTC_ARENA_BASE_ALIGN)) % LTC_ARENA_BASE_ALIGN);
    ltc_arena_init(&a, aligned, 1 << 14);
    CHECK(job(&a, &predicted) == LTC_OK);
    need = ltc_arena_high_water(&a);
    CHECK_EQ_INT(need, predicted);
    ltc_arena_init(&a, aligned, need);
    CHECK(job(&a, NULL) == LTC_OK);
    ltc_arena_init(&a, aligned, need - 1);
    CHECK(job(&a, NULL) == LTC_ERR_NOMEM);
    /* ltc_arena_next saturates */
    CHECK(ltc_arena_next(SIZE_MAX, 1, 0) == SIZE_MAX && ltc_arena_next(0, SIZE_MAX, 0) == SIZE_MAX);
    CHECK(ltc_arena_next(SIZE_MAX - 8, 64, 0) == SIZE_MAX);
    /* at any address, need + BASE_ALIGN - 1 bytes are enough */
    for (shift = 0; shift < LTC_ARENA_BASE_ALIGN; shift += 7) {
        ltc_arena_init(&a, aligned + shift, need + LTC_ARENA_BASE_ALIGN - 1);
        CHECK(job(&a, NULL) == LTC_OK);
    }
}

LTC_TEST_MAIN({"alignment", t_alignment}, {"exhaustion", t_exhaustion}, {"rewind", t_rewind},
              {"high_water", t_high_water}, {"exact_size", t_exact_size})
