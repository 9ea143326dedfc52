/* core/ref/ggx_ref.c -- the double GGX reference (the _d functions of include/ltcir/ggx.h); formulas in
 * core/ggx_impl.h. */
#include <math.h>

#include "ltcir/ggx.h"

#define G_REAL double
#define G_C(x) (x)
#define G_SQRT sqrt
#define G_COS cos
#define G_SIN sin
#define G_FN(name) name##_d
#define G_ALPHA_MIN ((double)LTC_GGX_ALPHA_MIN)
#include "../ggx_impl.h"
