/* ltcir/plugin.h -- file-format plugins: a versioned loader/writer vtable, caller I/O callbacks, size caps
 * and a fixed-size registry (no heap).
 *
 * A plugin turns bytes into core objects (ltc_image, ltc_mesh, ltc_dataset) in the caller's arena and back.
 * Core never calls a plugin by name: the caller registers the vtables it linked (e.g. ltcir::plugin_exr's
 * ltc_plugin_exr()) in an ltc_registry and asks the registry to probe and load.
 *
 * Every loader must, for truncated, oversized, inconsistent or hostile input, return a status (FORMAT,
 * LIMIT, UNSUPPORTED, IO, NOMEM) with a message naming the problem in `err` -- never crash, abort, read or
 * write out of bounds, or allocate a size taken from the file before checking it against ltc_load_limits.
 * On failure the arena may hold partial allocations: rewind it to a mark taken before the call.
 */
#ifndef LTCIR_PLUGIN_H
#define LTCIR_PLUGIN_H

#include <stddef.h>
#include <stdint.h>
#include "arena.h"
#include "camera.h"
#include "image.h"
#include "mesh.h"
#include "status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Version of the ltc_plugin / ltc_io / ltc_writer structs. A registry refuses a plugin whose `version`
 * field differs (LTC_ERR_VERSION). */
#define LTC_PLUGIN_ABI_VERSION 1u

/* ---- caller I/O ------------------------------------------------------------------------------------ */

/* A readable, seekable byte source. `read` reads up to n bytes at `offset` into dst and stores the count
 * in *got (short only at end of data); it must be safe to call from several threads at once. `open` (may be
 * NULL) opens another file named relative to this one -- a glTF's external buffers, a dataset's frames --
 * and must refuse absolute names and names that leave the folder of the first file (LTC_ERR_INVALID_ARG).
 * `close` (may be NULL) releases one returned by `open`. */
typedef struct ltc_io ltc_io;
struct ltc_io {
    uint32_t version;                  /* LTC_PLUGIN_ABI_VERSION */
    void *user;
    const char *name;                  /* for messages (file name), may be NULL */
    ltc_status (*size)(void *user, uint64_t *size);
    ltc_status (*read)(void *user, uint64_t offset, void *dst, size_t n, size_t *got);
    ltc_status (*open)(void *user, const char *relative_name, ltc_io *out, ltc_error *err);
    void (*close)(ltc_io *io);
};

/* A byte sink. `write` appends n bytes; `commit` makes the output visible (a file writer renames its
 * temporary file into place); `abort` discards it. Exactly one of commit / abort is called last. */
typedef struct ltc_writer {
    uint32_t version;                  /* LTC_PLUGIN_ABI_VERSION */
    void *user;
    const char *name;
    ltc_status (*write)(void *user, const void *data, size_t n);
    ltc_status (*commit)(void *user);
    void (*abort)(void *user);
} ltc_writer;

/* An ltc_io over a memory buffer (no `open`). The buffer must outlive the io. */
void ltc_io_memory(ltc_io *io, const void *data, size_t size, void *state_storage);
/* state_storage: LTC_IO_MEMORY_STATE_BYTES bytes, pointer-aligned, owned by the caller. */
#define LTC_IO_MEMORY_STATE_BYTES (2 * sizeof(void *) + sizeof(uint64_t))

/* Read all of `io` into arena memory (at most max_bytes: LTC_ERR_LIMIT above it). */
ltc_status ltc_io_read_all(const ltc_io *io, ltc_arena *arena, uint64_t max_bytes, void **data, size_t *size,
                           ltc_error *err);

/* ---- limits and options ---------------------------------------------------------------------------- */

/* Caps every loader checks before it allocates. 0 in a field means "use the default". */
typedef struct ltc_load_limits {
    uint64_t max_file_bytes;     /* default 1 GiB */
    uint32_t max_image_width;    /* default 16384 */
    uint32_t max_image_height;   /* default 16384 */
    uint64_t max_image_pixels;   /* default 64 Mi pixels */
    uint32_t max_vertices;       /* default 16 Mi */
    uint32_t max_indices;        /* default 48 Mi (16 Mi triangles) */
    uint32_t max_primitives;     /* default 65536 */
    uint32_t max_materials;      /* default 4096 */
    uint32_t max_textures;       /* default 256 */
    uint32_t max_frames;         /* default 4096 */
    uint32_t max_nodes;          /* default 65536; also the deepest node hierarchy followed */
} ltc_load_limits;

/* The defaults above; ltc_load_limits_resolve replaces each 0 field by its default. */
void ltc_load_limits_default(ltc_load_limits *limits);
void ltc_load_limits_resolve(const ltc_load_limits *in, ltc_load_limits *out);

enum {
    LTC_LOAD_SKIP_TEXTURES = 1u << 0, /* meshes: leave textures empty (data NULL) but keep references */
    LTC_LOAD_SKIP_FRAMES = 1u << 1,   /* datasets: cameras only, no frame images */
    LTC_LOAD_HEADER_ONLY = 1u << 2,   /* images: width/height/channels only, data NULL */
    LTC_LOAD_REQUIRE_TRIANGLES = 1u << 3, /* meshes: refuse (LTC_ERR_FORMAT) a mesh without triangles */
    LTC_LOAD_MESH_Z_UP = 1u << 4,  /* OBJ / PLY meshes: Z-up coordinates, used as they are (default: Y up as a
                                      glTF, mapped (x, y, z) -> (x, -z, y)); glTF and Draco ignore it */
    LTC_LOAD_ALPHA_MASK = 1u << 5, /* datasets: a frame's alpha is its mask (frames without a mask image) */
    LTC_LOAD_RESOLVE_FRAMES = 1u << 6 /* datasets, with LTC_LOAD_SKIP_FRAMES: each frame's image (resolved_path) and
                                         mask (mask_path) found as a full load finds them, but not read
                                         (ltc_dataset_load_frame reads one frame at a time) */
};

/* A loader's report of something it loads anyway but that the caller should hear about: what it drops
 * (glTF POINTS / LINES primitives) and an empty mesh. One NUL-terminated line that names the file; valid
 * during the call only. May be called several times per load, also for a load that then fails. */
typedef void (*ltc_warning_fn)(void *user, const char *message);

/* Empty meshes: a valid file may hold no triangles at all (a glTF without meshes, only points or lines; a
 * Draco point cloud). Loaders return it (index_count 0, LTC_OK) with a warning, so that tools can inspect it;
 * whoever needs triangles -- a renderer -- sets LTC_LOAD_REQUIRE_TRIANGLES (or checks index_count). */
typedef struct ltc_load_options {
    uint32_t version;                  /* LTC_PLUGIN_ABI_VERSION, or 0 (same) */
    uint32_t flags;                    /* LTC_LOAD_* */
    ltc_load_limits limits;            /* zero fields take defaults */
    const struct ltc_registry *registry; /* for loaders that load other files (a dataset's frames, glTF
                                            textures); NULL: the plugin uses the ones it links */
    ltc_warning_fn warning;            /* NULL: warnings are dropped */
    void *warning_user;
} ltc_load_options;

typedef enum ltc_pixel_type { LTC_PIXEL_HALF = 1, LTC_PIXEL_FLOAT = 2 } ltc_pixel_type;
typedef enum ltc_compression {
    LTC_COMPRESSION_DEFAULT = 0,       /* EXR: ZIP */
    LTC_COMPRESSION_NONE = 1,
    LTC_COMPRESSION_ZIP = 2,
    LTC_COMPRESSION_PIZ = 3
} ltc_compression;

typedef struct ltc_write_options {
    uint32_t version;                  /* LTC_PLUGIN_ABI_VERSION, or 0 */
    uint32_t pixel_type;               /* ltc_pixel_type for EXR; 0 = half */
    uint32_t compression;              /* ltc_compression */
} ltc_write_options;

/* ---- assets ------------------------------------------------------------------------------------------ */

typedef enum ltc_asset_kind {
    LTC_ASSET_NONE = 0,
    LTC_ASSET_IMAGE = 1u << 0,
    LTC_ASSET_MESH = 1u << 1,
    LTC_ASSET_DATASET = 1u << 2
} ltc_asset_kind;

typedef struct ltc_asset {
    uint32_t kind;                     /* one ltc_asset_kind */
    ltc_image image;
    ltc_mesh mesh;
    ltc_dataset dataset;
    char format[16];                   /* e.g. "exr", "glb", "gltf", "drc", "png", "nerf" */
} ltc_asset;

/* ---- the plugin vtable --------------------------------------------------------------------------------- */

typedef struct ltc_plugin {
    uint32_t version;                  /* LTC_PLUGIN_ABI_VERSION */
    const char *name;                  /* "exr", "gltf", "draco", "png", "nerf" */
    uint32_t plugin_version;           /* the plugin's own version, for messages */
    uint32_t kinds;                    /* ltc_asset_kind bits it loads */
    uint32_t write_kinds;              /* ltc_asset_kind bits it writes (0: none) */
    void *user;
    /* How sure the plugin is that `head` (the first n bytes, n may be short) and the name `hint` (may be
     * NULL) are its format: 0 (not mine) .. 100 (magic bytes match). Must not read past n. */
    int (*probe)(void *user, const void *head, size_t n, const char *hint);
    /* Load from a memory buffer. NULL if unsupported. */
    ltc_status (*load_memory)(void *user, const void *data, size_t size, const ltc_load_options *opt,
                              ltc_arena *arena, ltc_asset *out, ltc_error *err);
    /* Load through caller I/O (external files through io->open). NULL if unsupported. */
    ltc_status (*load_io)(void *user, const ltc_io *io, const ltc_load_options *opt, ltc_arena *arena,
                          ltc_asset *out, ltc_error *err);
    /* Write `asset` to `w` (calls w->commit on success, w->abort on failure). NULL if unsupported. */
    ltc_status (*write)(void *user, const ltc_asset *asset, const ltc_write_options *opt, const ltc_writer *w,
                        ltc_error *err);
} ltc_plugin;

/* ---- registry ----------------------------------------------------------------------------------------- */

#define LTC_REGISTRY_MAX 16u

typedef struct ltc_registry {
    const ltc_plugin *plugins[LTC_REGISTRY_MAX];
    uint32_t count;
} ltc_registry;

void ltc_registry_init(ltc_registry *reg);
/* Add a plugin. LTC_ERR_VERSION for another ABI version, LTC_ERR_INVALID_ARG for a missing name / probe or
 * a name already registered, LTC_ERR_LIMIT when LTC_REGISTRY_MAX plugins are registered. */
ltc_status ltc_registry_add(ltc_registry *reg, const ltc_plugin *plugin, ltc_error *err);
/* The plugin called `name`, or NULL. */
const ltc_plugin *ltc_registry_find(const ltc_registry *reg, const char *name);
/* The plugin with the highest probe score (> 0) loading one of `kinds` (0: any); ties go to the one
 * registered first. NULL when none claims the bytes. */
const ltc_plugin *ltc_registry_probe(const ltc_registry *reg, const void *head, size_t n, const char *hint,
                                     uint32_t kinds);
/* The plugin that writes `kind` and whose name is `name` (NULL: the first that writes kind). */
const ltc_plugin *ltc_registry_writer(const ltc_registry *reg, uint32_t kind, const char *name);

/* Probe, then load from memory (LTC_ERR_UNSUPPORTED naming the hint when no plugin claims the data). */
ltc_status ltc_registry_load_memory(const ltc_registry *reg, const void *data, size_t size, const char *hint,
                                    const ltc_load_options *opt, ltc_arena *arena, ltc_asset *out,
                                    ltc_error *err);
/* Probe the first bytes of io, then load through it. */
ltc_status ltc_registry_load_io(const ltc_registry *reg, const ltc_io *io, const ltc_load_options *opt,
                                ltc_arena *arena, ltc_asset *out, ltc_error *err);

#ifdef __cplusplus
}
#endif
#endif /* LTCIR_PLUGIN_H */
