/* core/vec.h -- the small float vector helpers core's translation units share. Not installed. */
#ifndef LTC_CORE_VEC_H
#define LTC_CORE_VEC_H

#include <math.h>

static inline float ltc__dot3(const float a[3], const float b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

static inline void ltc__cross3(const float a[3], const float b[3], float c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

/* 1 when every component is finite (x - x is 0 only for finite x) */
static inline int ltc__finite3(const float a[3])
{
    return a[0] - a[0] == 0.0f && a[1] - a[1] == 0.0f && a[2] - a[2] == 0.0f;
}

/* 1 and the unit vector, or 0 (u untouched) for a zero, tiny (|a|^2 <= 1e-30) or non-finite a */
static inline int ltc__normalize3(const float a[3], float u[3])
{
    float l2 = ltc__dot3(a, a), inv;
    if (!(l2 > 1e-30f) || !(l2 < 3.0e38f))
        return 0;
    inv = 1.0f / sqrtf(l2);
    u[0] = a[0] * inv, u[1] = a[1] * inv, u[2] = a[2] * inv;
    return 1;
}

#endif
