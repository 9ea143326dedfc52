/* ltcir/plugin_jpeg.h -- JPEG photographs through Debian's libjpeg-turbo (its libjpeg API; library
 * ltcir::plugin_jpeg).
 *
 * Reading gives 1 (greyscale) or 3 (colour: YCbCr or RGB files) float channels from the 8-bit samples;
 * CMYK / YCCK files are refused (LTC_ERR_UNSUPPORTED). LTC_LDR_LINEARIZE (the plugin vtable's and the datasets'
 * mode) sRGB-decodes them, LTC_LDR_CODE_VALUES keeps v / 255 (glTF textures). The size is checked against
 * ltc_load_limits after the header and before any pixel memory; libjpeg's own memory is capped (its working
 * memory at 64 MiB plus 8 bytes per pixel: a larger need is an error, never a temporary file) and so is the
 * number of progressive scans (LTC_JPEG_MAX_SCANS: a file of thousands of tiny scans would take minutes).
 * Errors (a corrupt marker, a bad Huffman table, a file that ends early: libjpeg's "Premature end of JPEG
 * file") fail with LTC_ERR_FORMAT and libjpeg's message; libjpeg's other warnings (corrupt data it decodes
 * around) are passed on once per file through ltc_load_options' warning callback.
 *
 * EXIF: the first APP1 "Exif" segment's IFD0 Orientation and Exif IFD ExposureTime, FNumber,
 * PhotographicSensitivity (ISO) and WhiteBalance, both byte orders, every offset and count bounds-checked
 * (ltc_exif_parse; a damaged EXIF block is ignored with a warning, the pixels still load).
 *
 * Writing (for tests and previews): 8-bit baseline JPEG of 1 or 3 channels (4: the alpha is dropped), code =
 * round(255 x clamp(v, 0, 1)) of the stored values (no transfer function), 4:2:0 chroma, quality 90.
 */
#ifndef LTCIR_PLUGIN_JPEG_H
#define LTCIR_PLUGIN_JPEG_H

#include "ltcir/plugin.h"
#include "ltcir/plugin_ldr.h"

#ifdef __cplusplus
extern "C" {
#endif

/* JPEG's clip margin (ltc_ldr_info.margin): lossy coding moves a clipped code by a few levels, so a sample
 * within this many codes of 255 (or 0) counts as clipped. (docs/plugins.md has the measurement.) */
#define LTC_JPEG_CLIP_MARGIN 4u
#define LTC_JPEG_MAX_SCANS 256u

const ltc_plugin *ltc_plugin_jpeg(void);

/* `ldr` may be NULL. */
ltc_status ltc_jpeg_load_memory(const void *data, size_t size, ltc_ldr_mode mode, const ltc_load_options *opt,
                                ltc_arena *arena, ltc_image *out, ltc_ldr_info *ldr, ltc_error *err);
/* The same from an io (read into the heap within the options' file limit, decoded, freed). */
ltc_status ltc_jpeg_load_io(const ltc_io *io, ltc_ldr_mode mode, const ltc_load_options *opt, ltc_arena *arena,
                            ltc_image *out, ltc_ldr_info *ldr, ltc_error *err);
/* The exposure fields of a TIFF structure (what follows "Exif\0\0" in APP1) into *out (zeroed first).
 * LTC_ERR_FORMAT (with the offending offset in the message) for a structure that leaves its n bytes or is
 * not TIFF; the fields read before the fault stay in *out. */
ltc_status ltc_exif_parse(const void *tiff, size_t n, ltc_exif *out, ltc_error *err);
/* Encode to a malloc'd JPEG (*jpeg / *jpeg_size; free() it) at `quality` 1..100 (0: 90). */
ltc_status ltc_jpeg_encode(const ltc_image *img, int quality, void **jpeg, size_t *jpeg_size, ltc_error *err);

#ifdef __cplusplus
}
#endif
#endif
