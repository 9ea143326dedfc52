/* ltcir/plugin_ply.h -- PLY meshes, ASCII and binary (either byte order), read by a parser of ltcir's own
 * (library ltcir::plugin_ply; Debian has no maintained PLY library).
 *
 * Read: the `vertex` element's x, y, z (required), nx, ny, nz (all three or none), red, green, blue (and
 * alpha: all of r, g, b or none) as the per-vertex colour, and texture coordinates as s / t, u / v,
 * texture_u / texture_v or texture_s / texture_t (v up from the image's bottom, as PLY writers store them;
 * flipped to glTF's v down). Colours of an integer type are divided by the type's maximum (255, 65535, ...),
 * float ones taken as they are; both are sRGB-encoded display values, as photogrammetry tools write them, and
 * decoded to the linear COLOR_0 of docs/conventions.md ("Per-vertex material"); alpha stays linear (1 when
 * absent). The `face` element's vertex_indices (or vertex_index) list: triangles as they are, quads split
 * into two triangles along their shorter diagonal, any other count refused (LTC_ERR_FORMAT naming the file
 * and the face: "face 7 has 5 vertices (triangles and quads are read)"). Every other element and property is
 * read through and ignored (per-face texcoord lists with a warning: they are not supported).
 * Frame: as a glTF by default (Y up: (x, y, z) -> (x, -z, y), normals likewise), or the coordinates as they
 * are with LTC_LOAD_MESH_Z_UP (a Z-up reconstruction's own frame). One primitive, glTF's default material.
 *
 * Checks: a header of at most 64 KiB, 32 elements and 32 properties per element (names of at most 31
 * bytes); every count against ltc_load_limits (vertices, indices: quads count 6) and against the bytes left
 * (each record's least size) before memory is taken; binary records inside the file; ASCII numbers well
 * formed and integers whole; indices in range; non-finite positions refused (ltc_mesh_validate). Faces of
 * fewer than three vertices are refused like the others.
 */
#ifndef LTCIR_PLUGIN_PLY_H
#define LTCIR_PLUGIN_PLY_H

#include "ltcir/plugin.h"

#ifdef __cplusplus
extern "C" {
#endif

const ltc_plugin *ltc_plugin_ply(void);

/* `name` names the file in messages (NULL: "ply"). */
ltc_status ltc_ply_load_memory(const void *data, size_t size, const char *name, const ltc_load_options *opt,
                               ltc_arena *arena, ltc_mesh *out, ltc_error *err);

#ifdef __cplusplus
}
#endif
#endif
