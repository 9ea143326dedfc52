/* tools/common/tool_outputs.h -- the one rule for every file an ltcir command writes (docs/conventions.md,
 * "What ltcir writes and what it refuses"). A command keeps one output set:
 *
 *  - its inputs, registered by device and inode as they are opened (tool_outputs_load: every file a load
 *    reads, external ones included; tool_outputs_input, tool_outputs_dataset_frames for files named but not
 *    read). No output ever replaces one, whatever spelling reaches it (another path, a hard link, a symbolic
 *    link), --force or not;
 *  - an output folder (--out DIR, tool_outputs_folder): created, or taken when everything in it is ltcir's.
 *    ltcir lists what it writes in a folder in DIR/.ltcir-manifest (written atomically, before the files); a
 *    folder holding anything else -- a file, a folder, a link the manifest does not list, other than a nested
 *    folder with a manifest of its own -- is refused unless --force. Every output is named relative to DIR;
 *    names that come from a dataset are checked (ltc_path_is_contained, no control characters, no symbolic
 *    link on the way that leads out of DIR) and refused naming the frame;
 *  - lone output files (light-fit --out, eval --sheet, the mapper's generators: a set without a folder): an
 *    existing file is replaced only when ltcir wrote it -- its folder's manifest lists it, or it carries the
 *    mark ltcir writes into that format (tool_file_has_mark) -- or with --force. A lone output into a folder
 *    that has a manifest is added to it.
 *
 * Writes are atomic (plugins/common: a temporary ".NAME.tmp.PID.XXXXXX" beside the target, renamed into
 * place). A killed run leaves its temporary file; the next run into the same folder (or onto the same lone
 * file) removes those whose PID no longer runs, and only those.
 *
 * Every function prints one line on stderr, "PROG: ... reason", when it refuses or fails and returns 1;
 * 0 on success. */
#ifndef LTC_TOOL_OUTPUTS_H
#define LTC_TOOL_OUTPUTS_H

#include <stddef.h>
#include <stdint.h>

#include "ltcir/ltcir.h"
#include "ltcir/plugin.h"
#include "ltcir/plugin_file.h"

#define TOOL_MANIFEST ".ltcir-manifest"

typedef struct tool_file_id {
    uint64_t dev, ino;
    char *path; /* as the command opened it, for the messages */
} tool_file_id;

typedef struct tool_outputs {
    const char *prog;
    int force;                /* --force: folders and files ltcir did not write may be written into / replaced */
    char *dir;                /* the output folder as given (no trailing '/'), NULL for lone outputs */
    char *real;               /* its canonical path */
    tool_file_id *inputs;
    size_t n_inputs, cap_inputs;
    char **names;             /* the folder's manifest: what ltcir wrote or is about to write there */
    size_t n_names, cap_names;
    int dirty;                /* names were added since the manifest was written */
    int failed;               /* out of memory registering an input: every output is refused */
    ltc_file_watch watch;     /* registers the files a load opens */
} tool_outputs;

/* An empty set for command `prog` (the messages' prefix); force as --force says. */
void tool_outputs_init(tool_outputs *o, const char *prog, int force);
void tool_outputs_free(tool_outputs *o);

/* The output folder: created (with its parents) or checked (a writable folder); its manifest read; stale
 * temporary files of ltcir's in it (and in its folders the manifest lists) removed; refused when it holds
 * anything ltcir did not write, unless force. Call before the work starts. */
int tool_outputs_folder(tool_outputs *o, const char *dir);

/* Register an input by the file `path` names (following symbolic links); a missing file is no input. */
int tool_outputs_input(tool_outputs *o, const char *path);
/* ltc_load_file, every file it opens registered as an input. */
ltc_status tool_outputs_load(tool_outputs *o, const ltc_registry *reg, const char *path, const ltc_load_options *opt,
                             ltc_arena *arena, ltc_asset *out, ltc_error *err);
/* The frames a dataset names (loaded with LTC_LOAD_SKIP_FRAMES, so not opened): each frame's file as the
 * loader would resolve it (file_path relative to the folder of json_path, as given or with .png / .exr)
 * registered as an input where it exists. */
int tool_outputs_dataset_frames(tool_outputs *o, const char *json_path, const ltc_dataset *ds);

/* Check that output `name` may be written, and record it: in a folder set, name is relative to the folder
 * (a leading "./" is dropped) and must stay inside it; in a lone set, name is the file's path. Refused when
 * it would replace an input, a folder, or (without force) a file ltcir did not write. `what` says where the
 * name came from for the messages ("frame 3 (./test/r_003)"; NULL: the name itself); it may hold text from
 * a dataset: it is printed escaped. */
int tool_outputs_claim(tool_outputs *o, const char *name, const char *what);
/* Write the folder's manifest when claims added names (atomically). Lone sets: nothing to do. */
int tool_outputs_commit(tool_outputs *o);
/* What every write calls first: claim `name` (again: the inputs may have grown), commit, and the path to
 * write into `path` (n bytes). */
int tool_outputs_path(tool_outputs *o, const char *name, const char *what, char *path, size_t n);
/* The path of a temporary file for output `name` for writers that cannot use ltc_file_writer_open (they
 * write it whole and rename it over the path tool_outputs_path gives): "DIR/.NAME.tmp.PID.000000", a name
 * the next run recognises as ltcir's. Claims `name` as tool_outputs_path does. */
int tool_outputs_temp_path(tool_outputs *o, const char *name, const char *what, char *path, size_t n);
/* tool_outputs_path, then `size` bytes written to it atomically. */
int tool_outputs_write_bytes(tool_outputs *o, const char *name, const char *what, const void *data, size_t size);

/* 1 if the file at `path` carries the mark ltcir writes into its formats: a PNG's tEXt "Software" beginning
 * "ltcir", an OpenEXR header's string attribute "software" beginning "ltcir", a .glb's asset.generator "ltcir",
 * an .ltcmlp weights file (LTCMLPW1), the generated C sources' "GENERATED, do not edit" header naming ltcir;
 * 0 otherwise (or when it cannot be read). */
int tool_file_has_mark(const char *path);

/* Output locations without the rule above (the primitives it uses): tool_out_dir creates dir and its parents
 * (mkdir -p) and checks that it is a writable folder; tool_out_file does that for path's folder and checks that
 * path is not a folder. 0 on success, else 1 after one line on stderr: "PROG: PATH: reason (errno text)". */
int tool_out_dir(const char *prog, const char *dir);
int tool_out_file(const char *prog, const char *path);

#endif
