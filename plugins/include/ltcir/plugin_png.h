/* ltcir/plugin_png.h -- PNG images through libpng's simplified API (library ltcir::plugin_png).
 *
 * Reading gives 1 (grey), 2 (grey + alpha), 3 (RGB) or 4 (RGBA) float channels as the file has them (a
 * palette image gives RGB or RGBA). 8-bit files come from libpng's 8-bit sRGB-encoded output (files with a
 * gAMA / iCCP other than sRGB are converted to sRGB codes by libpng); 16-bit files from libpng's 16-bit output
 * at full precision, colour un-premultiplied by alpha. Mode LTC_PNG_LINEARIZE (the plugin vtable's default,
 * used by the dataset reader) gives linear colour (alpha stays linear, v / 255 or v / 65535): 8-bit codes are
 * sRGB-decoded; 16-bit samples are sRGB-decoded when the file has no gAMA / sRGB / iCCP / cHRM chunk (as 8-bit
 * files are: photographs are sRGB), else decoded by libpng through that chunk. LTC_PNG_CODE_VALUES keeps the
 * stored values, v / 255 (v / 65535 for a 16-bit file) and marks the image LTC_IMAGE_SRGB (glTF textures, so
 * that write -> read is exact). The width and height are checked against ltc_load_limits before any pixel
 * memory is taken. ltc_png_load_ldr also reports the clip flags of ltcir/plugin_ldr.h (margin 0: saturated =
 * some colour channel at 255 / 65535, black = every colour channel at 0).
 *
 * Writing: 8-bit PNG of 1..4 channels, code = round(255 * clamp(v, 0, 1)) of the stored values (no
 * transfer function is applied: store sRGB codes in base-colour textures, linear data in metallic-roughness).
 * The file says what the codes are by the image's `encoding`: LTC_IMAGE_SRGB writes an sRGB chunk, LTC_IMAGE_LINEAR
 * no colour-space chunk at all (no sRGB, gAMA, cHRM or iCCP: a gAMA of 1.0 would make libpng-based readers,
 * this one included, convert the codes, and glTF readers ignore such chunks). Every file carries a tEXt chunk
 * "Software" = "ltcir VERSION", the mark by which ltcir knows a file it wrote.
 */
#ifndef LTCIR_PLUGIN_PNG_H
#define LTCIR_PLUGIN_PNG_H

#include "ltcir/plugin.h"
#include "ltcir/plugin_ldr.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum ltc_png_mode { LTC_PNG_LINEARIZE = 0, LTC_PNG_CODE_VALUES = 1 } ltc_png_mode;

const ltc_plugin *ltc_plugin_png(void);

ltc_status ltc_png_load_memory(const void *data, size_t size, ltc_png_mode mode, const ltc_load_options *opt,
                               ltc_arena *arena, ltc_image *out, ltc_error *err);
/* The same with the clip flags into *ldr (NULL: as ltc_png_load_memory); ldr->exif stays empty. */
ltc_status ltc_png_load_ldr(const void *data, size_t size, ltc_png_mode mode, const ltc_load_options *opt,
                            ltc_arena *arena, ltc_image *out, ltc_ldr_info *ldr, ltc_error *err);
/* The same from an io (read into the heap within the options' file limit, decoded, freed). */
ltc_status ltc_png_load_io(const ltc_io *io, ltc_png_mode mode, const ltc_load_options *opt, ltc_arena *arena,
                           ltc_image *out, ltc_error *err);
/* Encode to a malloc'd PNG in memory (*png / *png_size; free() it). */
ltc_status ltc_png_encode(const ltc_image *img, void **png, size_t *png_size, ltc_error *err);
ltc_status ltc_png_write(const ltc_image *img, const ltc_writer *w, ltc_error *err);

#ifdef __cplusplus
}
#endif
#endif
