/* core/ggx.c -- the float GGX reference (include/ltcir/ggx.h); formulas in core/ggx_impl.h. */
#include <math.h>

#include "ltcir/ggx.h"

#define G_REAL float
#define G_C(x) ((float)(x))
#define G_SQRT sqrtf
#define G_COS cosf
#define G_SIN sinf
#define G_FN(name) name
#define G_ALPHA_MIN LTC_GGX_ALPHA_MIN
#include "ggx_impl.h"
