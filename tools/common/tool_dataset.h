/* tools/common/tool_dataset.h -- a dataset as the commands take it (invert --data, render and relight --cameras,
 * eval --ref): a transforms JSON or a COLMAP model (its folder .../sparse/0, a project folder holding one, or one of
 * its files) through ltc_load_dataset_path, with COLMAP's options as `ltcir info` has them; every file it names is
 * registered as an input of the command's output set (tool_outputs.h) before any work, and its frames are read one
 * at a time, so that no command holds every photograph at once. */
#ifndef LTC_TOOL_DATASET_H
#define LTC_TOOL_DATASET_H

#include "ltcir/ltcir.h"
#include "ltcir/plugin_dataset.h"
#include "tool.h"
#include "tool_args.h"
#include "tool_outputs.h"

/* The options of a dataset path, as given. */
typedef struct tool_dataset_args {
    const char *images_dir, *masks_dir, *similarity, *world_up;
    int alpha_mask;
} tool_dataset_args;

/* No folders, no similarity, world up z, no alpha mask. */
void tool_dataset_args_init(tool_dataset_args *a);
/* The option rows (tools/common/tool_args.h) writing into *a. */
#define TOOL_DATASET_ROWS(a)                                                                                    \
    TOOL_STRING("--images", "DIR", &(a)->images_dir,                                                            \
                "COLMAP: the photographs' folder (default: `images` beside the model's `sparse` folder, as "   \
                "COLMAP lays it out)"),                                                                         \
        TOOL_STRING("--masks", "DIR", &(a)->masks_dir,                                                          \
                    "COLMAP: the masks' folder, NAME.png per photograph (default: `masks` beside the image "    \
                    "folder, when it exists)"),                                                                 \
        TOOL_FLAG("--alpha-mask", &(a)->alpha_mask, "a frame's alpha is its mask (frames without a mask image)"), \
        TOOL_STRING("--similarity", "FILE", &(a)->similarity,                                                   \
                    "COLMAP: a 3x4 or 4x4 similarity (s R | t) from the model to the mesh's frame, applied to the " \
                    "cameras"),                                                                                 \
        TOOL_STRING("--world-up", "z|y|-y|auto", &(a)->world_up,                                                \
                    "COLMAP: the model's direction that becomes the world's +Z, after the similarity (auto: the " \
                    "cameras' mean up)")
/* --world-up checked: 0, or 2 after a usage message of command c. */
int tool_dataset_args_check(const tool_cmd *c, const tool_dataset_args *a);

/* A dataset loaded with its cameras; its frames read one at a time. */
typedef struct tool_dataset {
    const char *path;
    ltc_dataset ds;
    ltc_dataset_options dopt;
    ltc_load_options lo;      /* the frames' */
    tool_outputs *outs;
    int found;                /* the frames were found (their files exist), so they can be read */
    tool_arena frame;         /* one frame's arena (tool_dataset_measure) */
    size_t frame_peak;        /* the largest frame's arena, measured */
    size_t largest_file;      /* the largest frame file's bytes (a frame's file is read whole into the heap) */
} tool_dataset;

/* Load `path` into *d (the cameras in `arena`). With `frames` 1 the frames must be there: each one's image and
 * mask are found (LTC_LOAD_RESOLVE_FRAMES), else it is an error naming the frame; with 2 the same, but a dataset
 * whose frames are not all there fails without a message; with 0 the cameras alone (the frames, where they exist,
 * registered as inputs as they would be found). The dataset's own files, the similarity,
 * and every frame and mask are registered as inputs of `outs`. 0, or 1 after one line on stderr ("PROG: ..."). */
int tool_dataset_load(tool_dataset *d, tool_outputs *outs, const ltc_registry *reg, const char *prog, const char *path,
                      const tool_dataset_args *a, int frames, ltc_arena *arena);
/* Read every frame once (frames found): the largest frame arena (d->frame_peak), the largest frame file, and the
 * frames' alpha census (may be NULL); then d->frame is that arena, for tool_dataset_frame. A frame that does not
 * read is named. 0, or 1 after a message. */
int tool_dataset_measure(tool_dataset *d, const char *prog, ltc_alpha_census *census);
/* Frame f into *out: the dataset's frame (its camera and names) with its image, clip flags, EXIF, exposure and mask,
 * in d->frame (reused by the next call). 0, or 1 after a message naming the frame. */
int tool_dataset_frame(tool_dataset *d, const char *prog, uint32_t f, ltc_frame *out);
/* The same without a message of its own: the status, and in err "frame F (FILE_PATH): why" (after
 * tool_dataset_measure). */
ltc_status tool_dataset_read(tool_dataset *d, uint32_t f, ltc_frame *out, ltc_error *err);
void tool_dataset_free(tool_dataset *d);

#endif
