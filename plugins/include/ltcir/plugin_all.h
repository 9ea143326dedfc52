/* ltcir/plugin_all.h -- register every plugin this build has (library ltcir::plugin_all):
 * exr, png, draco, gltf, nerf, in that order. */
#ifndef LTCIR_PLUGIN_ALL_H
#define LTCIR_PLUGIN_ALL_H

#include "ltcir/plugin.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Adds every plugin to `reg`, which ltc_registry_init must have prepared. */
ltc_status ltc_plugins_register_all(ltc_registry *reg, ltc_error *err);

#ifdef __cplusplus
}
#endif
#endif
