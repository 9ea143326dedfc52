/* ltcir/plugin_obj.h -- Wavefront OBJ meshes through Debian's tinyobjloader 2.0 (rc10; its implementation
 * compiled once in plugins/obj/obj.cc) behind this C ABI (library ltcir::plugin_obj).
 *
 * Read: v (with the optional r g b of MeshLab-style vertex colours, only when every vertex has them), vt, vn
 * and f (negative, relative indices resolved by tinyobjloader). Each distinct (v, vt, vn) triple of a face
 * corner becomes one vertex, in the order of v (then vt, vn): a file with one v / vt / vn per vertex keeps its
 * order. Faces: triangles as they are, quads split along their shorter diagonal (as
 * ltcir/plugin_ply.h does), other counts refused naming the file and the face ("face 7 has 5 vertices").
 * One primitive per material, in the order of the materials' first use; a primitive has normals (uvs) when
 * every corner of its faces has a vn (vt), else zeros and its flag 0. Texture coordinates: OBJ's v points up
 * from the image's bottom; flipped to glTF's v down. Vertex colours are sRGB display values, decoded to the
 * linear COLOR_0 (docs/conventions.md, "Per-vertex material"), alpha 1.
 * Materials: `mtllib` files are read through io->open (a memory load has none: materials are then dropped
 * with a warning); for each material the base colour is Kd (a linear factor, as Blender's importer takes it)
 * or, with a map_Kd, factor 1 and that texture (PNG or JPEG, code values, sRGB: as glTF base-colour
 * textures); metallic = Pm and roughness = Pr where the .mtl gives them, else metallic 0 and roughness 1
 * (a rough dielectric); everything else (Ks, Ns, bump, ...) is ignored. A texture that cannot be read leaves
 * its slot empty (data NULL) with a warning; LTC_LOAD_SKIP_TEXTURES leaves every slot empty.
 * Frame: as a glTF by default (Y up: (x, y, z) -> (x, -z, y), normals likewise), or as they are with
 * LTC_LOAD_MESH_Z_UP.
 *
 * Checks: before tinyobjloader parses the text, its v / vt / vn lines and face corners are counted against
 * ltc_load_limits (vertices; indices, a quad counting 6), so its vectors stay within them; afterwards every
 * index against the arrays it indexes, the face sizes against the index count (tinyobjloader keeps a face's
 * size in a byte: more than 255 corners would wrap), non-finite values (ltc_mesh_validate); `mtllib` and
 * texture names are opened relative to the OBJ's folder and refused when they leave it.
 */
#ifndef LTCIR_PLUGIN_OBJ_H
#define LTCIR_PLUGIN_OBJ_H

#include "ltcir/plugin.h"

#ifdef __cplusplus
extern "C" {
#endif

const ltc_plugin *ltc_plugin_obj(void);

/* `io` (may be NULL) opens the .mtl files and textures; `name` names the file in messages (NULL: "obj"). */
ltc_status ltc_obj_load_memory(const void *data, size_t size, const char *name, const ltc_io *io,
                               const ltc_load_options *opt, ltc_arena *arena, ltc_mesh *out, ltc_error *err);

#ifdef __cplusplus
}
#endif
#endif
