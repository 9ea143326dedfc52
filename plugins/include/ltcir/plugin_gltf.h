/* ltcir/plugin_gltf.h -- glTF 2.0 (.gltf with external or data-URI buffers, .glb) through Debian's tinygltf
 * 2.7 in one C++ translation unit behind this C ABI (library ltcir::plugin_gltf, which also links
 * ltcir::plugin_draco for KHR_draco_mesh_compression and ltcir::plugin_png for textures).
 *
 * Loading flattens the default scene (else scene 0; with no scene the root nodes; with no node every mesh
 * once, untransformed): every node's TRS or matrix is composed down the hierarchy, every triangle primitive
 * (mode TRIANGLES, TRIANGLE_STRIP and TRIANGLE_FAN; POINTS and LINES primitives are dropped, each with a
 * warning through ltc_load_options' callback) of every mesh instance is appended with positions transformed
 * by the node's world matrix and normals by its inverse transpose (renormalised), then both mapped from
 * glTF's Y-up to the world frame (x, y, z) -> (x, -z, y) of docs/conventions.md. A node with a singular transform (an
 * all-zero matrix, a zero scale: LTC_ERR_DEGENERATE naming the node), a mesh without primitives, and a
 * POSITION / NORMAL accessor that is not VEC3 or a TEXCOORD_0 that is not VEC2 are refused. A file with no
 * triangles at all (no mesh, or only points and lines) loads as an empty mesh with a warning, or fails
 * under LTC_LOAD_REQUIRE_TRIANGLES (ltcir/plugin.h).
 * Indices may be unsigned byte / short / int or absent (sequential); attributes float or (KHR_mesh_quantization)
 * normalised / integer byte and short; an accessor without a bufferView reads as zeros; sparse accessors are
 * applied. Draco primitives are decoded from the extension's bufferView with ltc_draco_decode using the
 * extension's attribute ids (attributes outside the Draco map are read from their accessors) and must agree
 * with the accessors' counts. The per-vertex material (docs/conventions.md, "Per-vertex material") is read into
 * ltc_mesh's colors / roughness_metallic: COLOR_0 (VEC3 or VEC4 of FLOAT, or of normalised UNSIGNED_BYTE /
 * UNSIGNED_SHORT; VEC3 gets alpha 1; linear, no sRGB decoding) and ltcir's _ROUGHNESS / _METALLIC (SCALAR FLOAT,
 * either alone, the other 1), each with POSITION's count -- another type, component type or count is
 * LTC_ERR_FORMAT naming the primitive and attribute; a primitive without them gets 1s and its flags 0. Those
 * attributes of a Draco primitive that are inside its Draco buffer are not decoded: the primitive loads
 * without them, with a warning. Materials keep the metallic-roughness factors and texture references;
 * textures (PNG, JPEG) are decoded to code values v / 255 (ltc_png_load_memory with LTC_PNG_CODE_VALUES,
 * ltc_jpeg_load_memory with LTC_LDR_CODE_VALUES; other image types stay empty with data NULL).
 *
 * Hardening: the GLB header and chunk table and the JSON nesting depth (at most 256) are checked before
 * tinygltf sees the bytes (tinygltf 2.7 trusts a GLB chunk length that overflows 32-bit arithmetic and
 * recurses without limit in extras); every accessor, bufferView, buffer, index and reference is bounds
 * checked; vertex, index, primitive, material, texture and node counts are checked against ltc_load_limits
 * before allocation; node cycles and nodes reached twice are refused; external URIs go through io->open,
 * which refuses absolute names and names leaving the file's folder (a memory load has no external files).
 *
 * Writing produces a .glb: one buffer, one node, one mesh with a primitive per ltc_primitive that has
 * triangles (positions mapped back to Y-up, normals, uvs, COLOR_0 as VEC4 FLOAT and _ROUGHNESS / _METALLIC
 * as SCALAR FLOAT for the primitives flagged with them, u32 indices, POSITION min/max; a mesh without
 * triangles gives a file without mesh and node), the materials, and every texture PNG-encoded
 * (ltc_png_encode) into the binary chunk with a sampler of the wrap modes of the first material reference to it
 * (REPEAT when none references it).
 */
#ifndef LTCIR_PLUGIN_GLTF_H
#define LTCIR_PLUGIN_GLTF_H

#include "ltcir/plugin.h"

#ifdef __cplusplus
extern "C" {
#endif

const ltc_plugin *ltc_plugin_gltf(void);

/* Load a .glb or .gltf from memory; external files are refused unless `io` (may be NULL) has an open. */
ltc_status ltc_gltf_load_memory(const void *data, size_t size, const ltc_io *io, const ltc_load_options *opt,
                                ltc_arena *arena, ltc_mesh *out, int *used_draco, ltc_error *err);
ltc_status ltc_gltf_write_glb(const ltc_mesh *mesh, const ltc_writer *w, ltc_error *err);

#ifdef __cplusplus
}
#endif
#endif
