/* plugins/all/all.c -- one call that registers every plugin. */
#include "ltcir/plugin_all.h"
#include "ltcir/plugin_colmap.h"
#include "ltcir/plugin_draco.h"
#include "ltcir/plugin_exr.h"
#include "ltcir/plugin_gltf.h"
#include "ltcir/plugin_jpeg.h"
#include "ltcir/plugin_nerf.h"
#include "ltcir/plugin_obj.h"
#include "ltcir/plugin_ply.h"
#include "ltcir/plugin_png.h"

ltc_status ltc_plugins_register_all(ltc_registry *reg, ltc_error *err)
{
    const ltc_plugin *const p[] = {ltc_plugin_exr(), ltc_plugin_png(), ltc_plugin_draco(), ltc_plugin_gltf(),
                                   ltc_plugin_nerf(), ltc_plugin_jpeg(), ltc_plugin_colmap(), ltc_plugin_ply(), ltc_plugin_obj()};
    size_t i;
    for (i = 0; i < sizeof p / sizeof p[0]; i++) {
        ltc_status s = ltc_registry_add(reg, p[i], err);
        if (s != LTC_OK)
            return s;
    }
    return LTC_OK;
}
