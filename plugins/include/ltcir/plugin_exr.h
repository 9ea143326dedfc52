/* ltcir/plugin_exr.h -- OpenEXR images through OpenEXRCore (library ltcir::plugin_exr).
 *
 * Reading: part 0 of a scanline or tiled file (level 0 of a mip/rip-mapped one), any channel pixel type
 * (half, float, uint -> float), every compression the linked OpenEXRCore decodes (Debian's 3.1.5: NONE, RLE,
 * ZIPS, ZIP, PIZ, PXR24, B44, B44A; DWAA/DWAB give LTC_ERR_UNSUPPORTED saying so). The result is always a
 * 4-channel RGBA float image of the data window, row 0 at the top, linear: channels R, G, B, A by name
 * (without a layer prefix; when the file has no such channel, the first layer "name.R" ... is used), a
 * luminance-only file gives R = G = B = Y, a luminance/chroma file (Y, RY, BY, chroma possibly subsampled and
 * replicated to full resolution) is converted with Rec. 709 weights as OpenEXR's RgbaYca does for default
 * chromaticities; A = 1 when absent, a missing colour channel reads 0. Deep parts: LTC_ERR_UNSUPPORTED.
 * Caps: ltc_load_limits (image width, height, pixels, file bytes) are handed to OpenEXRCore as its context
 * limits before the header is parsed, and the library learns the file size through a size callback so chunk
 * tables and chunk sizes are validated against it.
 *
 * Writing: an RGBA (4 channels: R G B A; 3: R G B; 1: Y; 2: Y A) scanline file, HALF (default) or FLOAT,
 * compression ZIP (default), PIZ or NONE, through an ltc_writer (ltc_file_writer_open makes it atomic).
 */
#ifndef LTCIR_PLUGIN_EXR_H
#define LTCIR_PLUGIN_EXR_H

#include "ltcir/plugin.h"

#ifdef __cplusplus
extern "C" {
#endif

const ltc_plugin *ltc_plugin_exr(void);

ltc_status ltc_exr_load_memory(const void *data, size_t size, const ltc_load_options *opt, ltc_arena *arena,
                               ltc_image *out, ltc_error *err);
ltc_status ltc_exr_load_io(const ltc_io *io, const ltc_load_options *opt, ltc_arena *arena, ltc_image *out,
                           ltc_error *err);
ltc_status ltc_exr_write(const ltc_image *img, const ltc_write_options *opt, const ltc_writer *w,
                         ltc_error *err);

#ifdef __cplusplus
}
#endif
#endif
