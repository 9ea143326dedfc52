/* core/internal.h -- private helpers shared by core's translation units. Not installed. */
#ifndef LTC_CORE_INTERNAL_H
#define LTC_CORE_INTERNAL_H

#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include "ltcir/status.h"

/* vsnprintf-like formatter of status.h's subset, without stdio. */
size_t ltc__vformat(char *buf, size_t size, const char *fmt, va_list ap);

/* ltc_error_set with a va_list. */
ltc_status ltc__verror(ltc_error *err, ltc_status status, const char *fmt, va_list ap);

#define LTC__UNUSED(x) ((void)(x))

/* One step of splitmix64 (Steele, Lea, Flood 2014): advances *s and returns the next 64-bit word. Core's one
 * copy, for its seeded draws and the reference library's. */
static inline uint64_t ltc__splitmix64(uint64_t *s)
{
    uint64_t z = (*s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

/* pi, once for core: float and double (the double one only where core's double paths use it) */
#define LTC__PI_F 3.14159265358979323846f
#define LTC__PI_D 3.14159265358979323846

#endif
