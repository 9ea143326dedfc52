/* core/mapper_internal.h -- internal: the LTC mapper's private pieces, the table's (lut_internal.h) and the
 * MLP's (mlp_internal.h). Not installed. */
#ifndef LTC_CORE_MAPPER_INTERNAL_H
#define LTC_CORE_MAPPER_INTERNAL_H

#include "lut_internal.h"
#include "mlp_internal.h"


#endif
