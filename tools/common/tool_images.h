/* tools/common/tool_images.h -- writing rendered frames as the tools do: an RGBA float EXR, an sRGB PNG preview
 * beside it, and a contact sheet of every frame's preview. */
#ifndef LTC_TOOL_IMAGES_H
#define LTC_TOOL_IMAGES_H

#include "ltcir/ltcir.h"
#include "ltcir/plugin.h"

/* DIR/NAME.exr (RGBA float) and DIR/NAME.png (the opaque sRGB preview, ltc_image_preview); NAME is a frame's
 * file_path (relative, with or without an extension: a trailing .exr / .png is dropped; a leading ./ too), and
 * its folders are created. 0 on success, else 1 after one line on stderr "PROG: PATH: reason". */
int tool_write_frame(const char *prog, const ltc_registry *reg, const char *dir, const char *name,
                     const ltc_image *rgba);

/* A grid of previews: `count` cells of width x height, as square as it comes, in a malloc'd image. */
typedef struct tool_sheet {
    ltc_image image;  /* RGB, sRGB-encoded */
    uint32_t cols, rows, cell_w, cell_h;
} tool_sheet;
int tool_sheet_init(tool_sheet *s, size_t count, uint32_t width, uint32_t height); /* 0 on success */
/* The same with `cols` columns (cell i at column i % cols, row i / cols). */
int tool_sheet_init_grid(tool_sheet *s, uint32_t cols, size_t count, uint32_t width, uint32_t height);
/* The preview of rgba (linear) into cell i. */
void tool_sheet_put(tool_sheet *s, size_t i, const ltc_image *rgba);
/* Write the sheet as PNG to path. 0 on success, else 1 after one line on stderr. */
int tool_sheet_write(const char *prog, const ltc_registry *reg, const tool_sheet *s, const char *path);
void tool_sheet_free(tool_sheet *s);
/* An error heat map of a against b (same size) into cell i: the mean absolute difference of the first three
 * channels over full_scale, clamped to [0, 1], as black -> red -> yellow -> white. */
void tool_sheet_put_error(tool_sheet *s, size_t i, const ltc_image *a, const ltc_image *b, float full_scale);

#endif
