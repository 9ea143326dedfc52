/* core/mlp_internal.h -- internal: the LTC mapper's MLP, shared by core/mlp.c, core/mapper.c, the SIMD kernel
 * core/kernels/mapper_mlp.c and the double trainer (core/ref/train_ref.c). Not installed. */
#ifndef LTC_CORE_MLP_INTERNAL_H
#define LTC_CORE_MLP_INTERNAL_H

#include <math.h>

#include "ltcir/mapper.h"

/* The committed weights (core/data/ltc_mlp_default.c): widths and parameters in weights-file order (layer by layer, W row-major then b) */
extern const unsigned ltc__mlp_default_width[LTC_MLP_LAYERS + 1];
extern const float ltc__mlp_default_params[];

/* The width check behind ltc_mlp_widths_valid, with the error: `code` (LTC_ERR_INVALID_ARG for weights in
 * memory, LTC_ERR_FORMAT for a file) and a message naming `who` and the first bad width. */
ltc_status ltc__mlp_check_widths(const unsigned width[LTC_MLP_LAYERS + 1], ltc_status code, const char *who,
                                 ltc_error *err);

/* Scalar MLP evaluation: the 7 mapper outputs in ltc_lobe_params order, and their derivatives with respect
 * to roughness (dout may be NULL). theta, roughness already clamped. */
void ltc__mlp_eval(const ltc_mlp *mlp, float theta, float roughness, float out[7], float dout[7]);

/* the MLP's first input from theta in [0, LTC_MAPPER_THETA_MAX] (see ltcir/mapper.h) */
static inline float ltc__mlp_input0(float theta)
{
    /* ln(cos(89.5 deg)) = -4.74182...: 0.5 / that */
    return 2.0f * (0.5f * theta / LTC_MAPPER_THETA_MAX + logf(cosf(theta)) * (-0.10544517f)) - 1.0f;
}

/* the activations, float, with the same operations in the same order as the batch kernel
 * (core/kernels/mapper_mlp.c), so that its scalar instance gives these bits.
 * s(x) = 0.5 + 0.5 x / sqrt(1 + x^2); *d = s'(x) */
static inline float ltc__act_s(float x, float *d)
{
    float r = 1.0f / sqrtf(x * x + 1.0f);
    if (d)
        *d = 0.5f * (r * (r * r));
    return 0.5f * x * r + 0.5f;
}
/* E(x) = (1 + x/256)^256, x clamped to [-200, 60]; *d = E'(x) (0 where clamped) */
static inline float ltc__act_e(float x, float *d)
{
    float c = x < -200.0f ? -200.0f : (x > 60.0f ? 60.0f : x), t = 1.0f + c * (1.0f / 256.0f), e = t;
    int k;
    for (k = 0; k < 8; k++)
        e = e * e;
    if (d)
        *d = (x == c) ? e / t : 0.0f;
    return e;
}

#endif
