/* tests/plugins/plug_test.h -- helpers for the plugin tests: a big arena, a registry of every plugin, file
 * reading, test-input paths, half-float bit patterns (IEEE binary16, round to nearest even -- what OpenEXR's
 * half(float) does). */
#ifndef LTC_PLUG_TEST_H
#define LTC_PLUG_TEST_H

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ltc_test.h"
#include "ltcir/plugin.h"
#include "ltcir/plugin_all.h"

static unsigned char *plug_block;
static ltc_arena plug_arena_storage;

static inline ltc_arena *plug_arena(void)
{
    const size_t n = (size_t)512 << 20;
    if (!plug_block) {
        plug_block = (unsigned char *)malloc(n);
        if (!plug_block) {
            fprintf(stderr, "no memory for the test arena\n");
            exit(2);
        }
    }
    ltc_arena_init(&plug_arena_storage, plug_block, n);
    return &plug_arena_storage;
}

/* one registry with every plugin (link ltcir_plugin_all), built on first use */
static inline ltc_registry *plug_registry(void)
{
    static ltc_registry reg;
    static int ready;
    if (!ready) {
        ltc_registry_init(&reg);
        if (ltc_plugins_register_all(&reg, NULL) != LTC_OK)
            abort();
        ready = 1;
    }
    return &reg;
}

/* the test inputs' folder and paths (tests/ltc_test.h) */
#define data_dir ltc_test_data_dir
#define data_path ltc_test_data_path

/* The whole file in malloc'd memory (free it), or NULL with *n = 0 when it cannot be read. */
static inline void *read_file(const char *path, size_t *n)
{
    FILE *f = fopen(path, "rb");
    long len;
    void *p;
    *n = 0;
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    len = ftell(f);
    fseek(f, 0, SEEK_SET);
    p = malloc((size_t)len + 1);
    if (p && fread(p, 1, (size_t)len, f) != (size_t)len) {
        free(p);
        p = NULL;
    }
    fclose(f);
    if (p)
        *n = (size_t)len;
    return p;
}

static inline uint16_t half_bits(float f)
{
    uint32_t x, sign, exp, mant;
    memcpy(&x, &f, 4);
    sign = (x >> 16) & 0x8000u;
    exp = (x >> 23) & 0xffu;
    mant = x & 0x7fffffu;
    if (exp == 0xff) /* inf / nan: keep the top mantissa bits, force a NaN to stay a NaN */
        return (uint16_t)(sign | 0x7c00u | (mant ? ((mant >> 13) | (mant >> 13 ? 0 : 1)) : 0));
    {
        int e = (int)exp - 127 + 15;
        if (e >= 31)
            return (uint16_t)(sign | 0x7c00u);
        if (e <= 0) { /* subnormal half (or zero) */
            uint32_t m, shift, r, half;
            if (e < -10)
                return (uint16_t)sign;
            m = mant | 0x800000u;
            shift = (uint32_t)(14 - e);
            r = m >> shift;
            half = 1u << (shift - 1);
            if ((m & ((1u << shift) - 1)) > half || ((m & ((1u << shift) - 1)) == half && (r & 1u)))
                r++;
            return (uint16_t)(sign | r);
        }
        {
            uint32_t h = ((uint32_t)e << 10) | (mant >> 13), rem = mant & 0x1fffu;
            if (rem > 0x1000u || (rem == 0x1000u && (h & 1u)))
                h++; /* may carry into the exponent, up to infinity: correct */
            return (uint16_t)(sign | h);
        }
    }
}

#endif
