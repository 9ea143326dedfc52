/* ltcir/ltcir.h -- the umbrella header: every core header this build of core has, the version and the build's
 * configuration (ltcir/config.h, generated when ltcir was configured: invert.h and metrics.h are included where
 * core has its double-precision paths, LTC_CORE_DOUBLE). (The ports' and plugins' headers, port_serial.h,
 * port_pthread.h and plugins' plugin_*.h, belong to their own libraries.)
 *
 * ltcir is a C99 library for multiview inverse rendering with Linearly Transformed Cosines. Core (this
 * header and what it includes; library ltcir::core) uses no heap, no stdio, no threads and no mutable
 * globals: memory comes from caller arenas (arena.h), parallelism from a port (port.h). Plugins (file
 * formats) and ports (threads) are separate libraries with their own headers.
 */
#ifndef LTCIR_H
#define LTCIR_H

#define LTC_VERSION_MAJOR 0
#define LTC_VERSION_MINOR 1
#define LTC_VERSION_PATCH 0
/* MAJOR * 10000 + MINOR * 100 + PATCH, for #if comparisons */
#define LTC_VERSION_NUMBER (LTC_VERSION_MAJOR * 10000 + LTC_VERSION_MINOR * 100 + LTC_VERSION_PATCH)

#include "ltcir/config.h"
#if LTC_CONFIG_VERSION_NUMBER != LTC_VERSION_NUMBER
#error "ltcir/config.h is from another version of ltcir than ltcir/ltcir.h (two installations on the include path?)"
#endif
#include "status.h"
#include "arena.h"
#include "port.h"
#include "simd.h"
#include "ltc.h"
#include "brdf.h"
#include "integrate.h"
#include "ggx.h"
#include "lut.h"
#include "mlp.h"
#include "mapper.h"
#include "light.h"
#include "light_fit.h"
#include "render.h"
#include "scene.h"
#include "shade.h"
#include "texture.h"
#ifdef LTC_CORE_DOUBLE
#include "invert.h"
#include "metrics.h"
#endif
#include "image.h"
#include "mesh.h"
#include "camera.h"
#include "plugin.h"

#ifdef __cplusplus
extern "C" {
#endif

/* "MAJOR.MINOR.PATCH" of the library linked (which may differ from the header's LTC_VERSION_*). */
const char *ltc_version(void);
/* LTC_VERSION_NUMBER of the library linked. */
int ltc_version_number(void);

#ifdef __cplusplus
}
#endif
#endif /* LTCIR_H */
