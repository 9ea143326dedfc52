/* ltcir/plugin_frame.h -- a dataset frame's image and mask, for the dataset readers (library
 * ltcir::plugin_frame; ltcir/plugin_nerf.h and ltcir/plugin_colmap.h use it).
 *
 * Frames are EXR (linear RGBA: ltcir/plugin_exr.h), PNG (8- or 16-bit) or JPEG, told apart by their first
 * bytes; PNG and JPEG are sRGB-decoded to linear and get the clip flags and counts of ltcir/plugin_ldr.h in
 * the ltc_frame (JPEG also its EXIF and the relative exposure, ltcir/camera.h). Any other format goes to the
 * registry of the load options when there is one (then it is an image without clip flags), else it is
 * refused (LTC_ERR_UNSUPPORTED). Every failure's message starts with the file's name.
 */
#ifndef LTCIR_PLUGIN_FRAME_H
#define LTCIR_PLUGIN_FRAME_H

#include "ltcir/plugin.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Load the image `path` (a name `dir->open` serves) into f->image (and its clip flags, EXIF, exposure).
 * With LTC_LOAD_HEADER_ONLY in opt->flags only its size and channels (data NULL). */
ltc_status ltc_frame_load_image(const ltc_io *dir, const char *path, const ltc_load_options *opt, ltc_arena *arena,
                                ltc_frame *f, ltc_error *err);

/* Load the mask image `path` into f->mask: its first channel's code values v / max (no sRGB decoding), 0 =
 * leave the pixel out; it must have f->image's size (LTC_ERR_FORMAT naming both files and sizes otherwise).
 * Sets f->mask_path (arena copy) and f->masked_count (pixels below 0.5). */
ltc_status ltc_frame_load_mask(const ltc_io *dir, const char *path, const ltc_load_options *opt, ltc_arena *arena,
                               ltc_frame *f, ltc_error *err);

/* f->mask from the alpha of f->image (LTC_LOAD_ALPHA_MASK): a PNG / JPEG frame without alpha is refused
 * (LTC_ERR_FORMAT naming it); an EXR frame without alpha has A = 1, a mask that keeps every pixel. */
ltc_status ltc_frame_mask_from_alpha(ltc_frame *f, ltc_arena *arena, ltc_error *err);

#ifdef __cplusplus
}
#endif
#endif
