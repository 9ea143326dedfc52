/* placeholder: regenerate with ltcir fit-mapper */
#include "../mapper_internal.h"
const unsigned ltc__mlp_default_width[LTC_MLP_LAYERS + 1] = {2, 32, 32, 32, 32, 7};
const float ltc__mlp_default_params[3495] = {0};
