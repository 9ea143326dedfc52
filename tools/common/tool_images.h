/* tools/common/tool_images.h -- writing rendered frames as the tools do: an RGBA float EXR, an sRGB PNG preview
 * beside it, and contact sheets of previews with their error heat maps. Every file goes through the command's
 * output set (tool_outputs.h). */
#ifndef LTC_TOOL_IMAGES_H
#define LTC_TOOL_IMAGES_H

#include "ltcir/ltcir.h"
#include "ltcir/plugin.h"
#include "tool_outputs.h"

/* NAME.exr (RGBA float) and NAME.png (the opaque sRGB preview, ltc_image_preview) in the output set; NAME is a
 * frame's file_path (relative, with or without an extension: a trailing .exr / .png is dropped; a leading ./
 * too), its folders are created. `what` names the frame in the messages (NULL: the name). 0 on success, else 1
 * after one line on stderr. */
int tool_write_frame(tool_outputs *o, const ltc_registry *reg, const char *name, const char *what,
                     const ltc_image *rgba);
/* Claim both files of a frame in the output set before the work (tool_outputs_claim). */
int tool_claim_frame(tool_outputs *o, const char *name, const char *what);

/* The smallest side of a cell of a sheet: views are enlarged by a whole factor (nearest neighbour) to at
 * least this many pixels, so that a person sees their errors. */
#define TOOL_SHEET_MIN_CELL 256u
/* ... unless the sheet would then pass this many pixels (a sheet of thousands of frames): then the largest factor
 * that stays below, at least 1. */
#define TOOL_SHEET_MAX_PIXELS 16777216.0
/* The height of the scale below a sheet with error heat maps: the colour bar and its numbers. */
#define TOOL_SHEET_LEGEND_HEIGHT 40u

/* A grid of previews: `count` cells as square as it comes, each view `scale` times its size, in a malloc'd
 * image. */
typedef struct tool_sheet {
    ltc_image image;  /* RGB, sRGB-encoded: the cells */
    uint32_t cols, rows, cell_w, cell_h, scale;
    float error_scale; /* the heat maps' full scale (tool_sheet_put_error), 0 without any */
} tool_sheet;
/* scale = the smallest whole factor that makes min(width, height) >= TOOL_SHEET_MIN_CELL, lowered while the sheet
 * would pass TOOL_SHEET_MAX_PIXELS. 0 on success, 1 out of memory or for an empty or too large sheet. */
int tool_sheet_init(tool_sheet *s, size_t count, uint32_t width, uint32_t height);
/* The same with `cols` columns (cell i at column i % cols, row i / cols). */
int tool_sheet_init_grid(tool_sheet *s, uint32_t cols, size_t count, uint32_t width, uint32_t height);
/* The preview of rgba (linear) into cell i, enlarged. rgba is the size the sheet was made for. */
void tool_sheet_put(tool_sheet *s, size_t i, const ltc_image *rgba);
/* An error heat map of a against b (same size) into cell i, enlarged: the mean absolute difference of the first
 * three channels over full_scale, clamped to [0, 1], as black -> red -> yellow -> white. The sheet's scale (the
 * last full_scale) is drawn below the cells when it is written. */
void tool_sheet_put_error(tool_sheet *s, size_t i, const ltc_image *a, const ltc_image *b, float full_scale);
/* Write the sheet as PNG to output `name` of the set: the cells and, when it holds heat maps, a strip of
 * TOOL_SHEET_LEGEND_HEIGHT pixels below them with the colour bar and the errors it spans (0, half and the full
 * scale, printed with %g). 0 on success, else 1 after one line on stderr. */
int tool_sheet_write(tool_outputs *o, const ltc_registry *reg, const tool_sheet *s, const char *name);
void tool_sheet_free(tool_sheet *s);

/* Draw `text` (digits and . - + e; other characters leave a gap) into an RGB float image with its top-left
 * corner at (x, y), a 5 x 7 font enlarged `size` times, advancing 6 * size pixels a character, clipped to the
 * image. Returns the width drawn. */
uint32_t tool_draw_text(ltc_image *img, int32_t x, int32_t y, const char *text, uint32_t size, const float rgb[3]);

#endif
