/* ltcir/mesh.h -- a triangle mesh with glTF metallic-roughness materials, in caller (arena) memory.
 *
 * Frame: the world frame of docs/conventions.md (Blender's, Z up). Loaders of glTF files (Y up) flatten node
 * transforms and map every glTF point (x, y, z) to (x, -z, y) -- normals likewise.
 * Storage: every primitive's vertices are appended to one vertex array; `indices` holds 3 vertex indices per
 * triangle into that array (already offset: primitive p uses vertices [first_vertex, first_vertex +
 * vertex_count)). Arrays are interleaved: positions[3 * v + k], normals[3 * v + k], uvs[2 * v + k]
 * (glTF's texture convention: u to the right, v down from the top row of the image).
 * `normals` and `uvs` are NULL when no primitive has them; a primitive without them in a mesh where others
 * have them gets zero normals / zero uvs and its `has_normals` / `has_uvs` flag says so.
 * Per-vertex material (docs/conventions.md, "Per-vertex material"): `colors` (colors[4 * v + k], linear RGBA,
 * glTF's COLOR_0) and `roughness_metallic` (roughness_metallic[2 * v] = perceptual roughness,
 * [2 * v + 1] = metallic; ltcir's glTF attributes _ROUGHNESS and _METALLIC) multiply the material's factor x
 * texture at each point, interpolated barycentrically like the uvs (the G-buffer, ltcir/scene.h, ignores the
 * alpha). Each is NULL when no primitive has it; a primitive without it in a mesh where others have it holds
 * 1s there and its `has_colors` / `has_roughness_metallic` flag is 0.
 */
#ifndef LTCIR_MESH_H
#define LTCIR_MESH_H

#include <stddef.h>
#include <stdint.h>
#include "arena.h"
#include "image.h"
#include "status.h"

#ifdef __cplusplus
extern "C" {
#endif

#define LTC_MESH_NAME_MAX 64u

typedef enum ltc_alpha_mode { LTC_ALPHA_OPAQUE = 0, LTC_ALPHA_MASK = 1, LTC_ALPHA_BLEND = 2 } ltc_alpha_mode;

/* A reference to a texture of the mesh: `image` indexes ltc_mesh.textures, -1 for none; `texcoord` is the
 * glTF TEXCOORD_n set it uses (only set 0 is loaded into uvs); wrap_s / wrap_t are its sampler's wrap modes
 * (ltcir/texture.h's ltc_wrap_mode, glTF's default REPEAT when the texture has no sampler). */
typedef struct ltc_texture_ref {
    int32_t image;
    uint32_t texcoord;
    uint32_t wrap_s, wrap_t;
} ltc_texture_ref;

/* glTF 2.0 pbrMetallicRoughness with glTF's defaults (base colour 1, metallic 1, roughness 1). Texture
 * channels as glTF: base colour RGB(A) sRGB-encoded; metallic-roughness G = roughness, B = metallic, linear. */
typedef struct ltc_material {
    char name[LTC_MESH_NAME_MAX];     /* NUL-terminated, truncated */
    float base_color[4];              /* linear RGBA factor */
    float metallic;                   /* factor in [0, 1] */
    float roughness;                  /* perceptual roughness factor in [0, 1] (alpha = roughness^2) */
    float emissive[3];
    float normal_scale;
    float alpha_cutoff;
    uint32_t alpha_mode;              /* ltc_alpha_mode */
    uint32_t double_sided;
    ltc_texture_ref base_color_texture;
    ltc_texture_ref metallic_roughness_texture;
    ltc_texture_ref normal_texture;
    ltc_texture_ref occlusion_texture;
    ltc_texture_ref emissive_texture;
} ltc_material;

typedef struct ltc_primitive {
    uint32_t first_vertex, vertex_count;
    uint32_t first_index, index_count; /* into ltc_mesh.indices; index_count = 3 * triangles */
    int32_t material;                  /* index into ltc_mesh.materials, -1 for glTF's default material */
    uint32_t has_normals, has_uvs;
    uint32_t has_colors, has_roughness_metallic; /* its vertices carry COLOR_0 / _ROUGHNESS, _METALLIC */
    uint32_t draco;                    /* 1 if decoded from Draco (KHR_draco_mesh_compression or .drc) */
} ltc_primitive;

typedef struct ltc_mesh {
    uint32_t vertex_count;
    uint32_t index_count;              /* 3 * triangle count */
    uint32_t primitive_count;
    uint32_t material_count;
    uint32_t texture_count;
    float *positions;                  /* 3 * vertex_count */
    float *normals;                    /* 3 * vertex_count or NULL */
    float *uvs;                        /* 2 * vertex_count or NULL */
    float *colors;                     /* 4 * vertex_count (linear RGBA, x base colour) or NULL */
    float *roughness_metallic;         /* 2 * vertex_count (x roughness, x metallic) or NULL */
    uint32_t *indices;                 /* index_count, each < vertex_count */
    ltc_primitive *primitives;
    ltc_material *materials;
    ltc_image *textures;               /* decoded textures (see image.h for their encoding) */
    float bbox_min[3], bbox_max[3];    /* of the positions (0 for an empty mesh) */
} ltc_mesh;

/* glTF's default material (what a primitive without a material uses). */
void ltc_material_default(ltc_material *m);

/* Allocate the arrays of a mesh with the given counts (normals / uvs only when the flags are non-zero)
 * and zero them; materials are set to the default, textures to empty images. No per-vertex material:
 * colors and roughness_metallic are NULL, every primitive's flags 0 (ltc_mesh_add_vertex_material adds it). */
ltc_status ltc_mesh_alloc(ltc_mesh *mesh, ltc_arena *arena, uint32_t vertices, uint32_t indices,
                          uint32_t primitives, uint32_t materials, uint32_t textures, int with_normals,
                          int with_uvs, ltc_error *err);

/* Bytes ltc_mesh_alloc takes from an arena at offset 0 (SIZE_MAX on overflow). */
size_t ltc_mesh_bytes(uint32_t vertices, uint32_t indices, uint32_t primitives, uint32_t materials,
                      uint32_t textures, int with_normals, int with_uvs);

/* Arena bytes of ltc_mesh_add_vertex_material for a mesh of `vertices` vertices, taken from an arena whose
 * used bytes are a multiple of LTC_ARENA_DEFAULT_ALIGN (e.g. 0; after other allocations, round their end up
 * to that multiple first: ltc_mesh_alloc + this call take ltc_arena_next(ltc_mesh_bytes(...), 0, 0) + this).
 * SIZE_MAX on overflow. */
size_t ltc_mesh_vertex_material_bytes(uint32_t vertices);
/* Give the mesh a per-vertex material that changes nothing yet: allocates `colors` (every vertex 1, 1, 1, 1)
 * and `roughness_metallic` (1, 1) for all mesh->vertex_count vertices and sets has_colors and
 * has_roughness_metallic on every primitive. The caller then writes the values. LTC_ERR_INVALID_ARG for
 * NULL arguments or a mesh that already has either array, LTC_ERR_NOMEM (the arena and the mesh are left as
 * they were). */
ltc_status ltc_mesh_add_vertex_material(ltc_mesh *mesh, ltc_arena *arena, ltc_error *err);

/* Recompute bbox_min / bbox_max from the positions. */
void ltc_mesh_update_bounds(ltc_mesh *mesh);

/* Check every invariant a loader promises: index_count % 3 == 0, every index < vertex_count, primitives
 * inside the arrays and in order, material / texture references in range, finite positions, colours and
 * roughness / metallic values (LTC_ERR_NOT_FINITE names the vertex), no primitive flagged has_colors /
 * has_roughness_metallic in a mesh without that array (LTC_ERR_FORMAT). Loaders call it before returning a
 * mesh. */
ltc_status ltc_mesh_validate(const ltc_mesh *mesh, ltc_error *err);

/* ---- procedural meshes and materials (the demo's object, tests, benchmarks) ------------------------------ */

#define LTC_UV_SPHERE_MAX_RINGS 4096u
#define LTC_UV_SPHERE_MAX_SEGMENTS 8192u

/* A UV sphere of `radius` centred at the origin (world frame, poles on the Z axis): `rings` bands of latitude
 * (2..LTC_UV_SPHERE_MAX_RINGS) by `segments` of longitude (3..LTC_UV_SPHERE_MAX_SEGMENTS). Vertex (i, j),
 * i = 0..rings from the +Z pole, j = 0..segments, has index i (segments + 1) + j, colatitude pi i / rings and
 * longitude 2 pi j / segments (from +X towards +Y); column j = segments repeats column 0's position and normal
 * bit for bit (a closed seam), the pole rows are exactly (0, 0, +-radius). Normals: the unit radial direction.
 * uvs (glTF's convention): u = j / segments, v = i / rings (v = 0 at the +Z pole, the image's top). Triangles
 * wind counter-clockwise seen from outside and none is degenerate: the bands at the poles have one triangle per
 * segment, the others two, 2 segments (rings - 1) in all. One primitive (all of it, normals and uvs) using
 * material 0, glTF's default until the caller changes it; `textures` empty texture slots for the caller
 * (ltc_material_set_tiles fills two). The arena takes exactly ltc_mesh_uv_sphere_bytes (SIZE_MAX for counts
 * out of range). LTC_ERR_INVALID_ARG for counts out of range or a radius that is not finite and positive,
 * LTC_ERR_NOMEM (the arena is left as it was). */
size_t ltc_mesh_uv_sphere_bytes(uint32_t rings, uint32_t segments, uint32_t textures);
ltc_status ltc_mesh_uv_sphere(ltc_mesh *mesh, uint32_t rings, uint32_t segments, float radius, uint32_t textures,
                              ltc_arena *arena, ltc_error *err);

/* One tile of a tiled glTF metallic-roughness material. */
typedef struct ltc_material_tile {
    float base_color[3]; /* linear */
    float roughness;     /* perceptual */
    float metallic;
} ltc_material_tile;

/* Arena bytes of ltc_material_set_tiles's two textures, size x size RGB float each (SIZE_MAX on overflow). */
size_t ltc_material_tiles_bytes(uint32_t size);
/* Make material `material` of `mesh` a grid of cols x rows tiles in uv space, glTF-style: tile k = r cols + c
 * (row r from the image's top) covers u in [c / cols, (c + 1) / cols), v in [r / rows, (r + 1) / rows) and has
 * tiles[k]'s base colour, roughness and metallic. Two size x size RGB images are allocated from `arena` into
 * mesh->textures[first_texture] (base colour, LTC_IMAGE_LINEAR) and [first_texture + 1] (metallic-roughness:
 * R 0, G roughness, B metallic); the material references them (texcoord 0, u wraps REPEAT, v CLAMP_TO_EDGE so
 * the poles of a UV sphere do not blend the top tiles with the bottom ones) and its factors become 1 (base
 * colour RGBA 1, roughness 1, metallic 1), everything else glTF's default. size is a multiple of cols and of
 * rows, so tile borders fall on texel borders: the renderer's bilinear lookup returns a tile's values exactly
 * inside it and blends neighbours only within half a texel of a border. Values are stored as given (the
 * G-buffer clamps them to [0, 1]); the material keeps its name. LTC_ERR_INVALID_ARG (NULLs, a material or
 * texture slot out of range, zero counts, size not a multiple or above 65535, a non-finite tile value),
 * LTC_ERR_NOMEM (the arena is left as it was). */
ltc_status ltc_material_set_tiles(ltc_mesh *mesh, uint32_t material, uint32_t first_texture,
                                  const ltc_material_tile *tiles, uint32_t cols, uint32_t rows, uint32_t size,
                                  ltc_arena *arena, ltc_error *err);

/* Map a glTF (Y-up) vector to the world frame (Z-up): (x, y, z) -> (x, -z, y). */
void ltc_gltf_to_world(const float in[3], float out[3]);
/* The inverse: (x, y, z) -> (x, z, -y). */
void ltc_world_to_gltf(const float in[3], float out[3]);

#ifdef __cplusplus
}
#endif
#endif /* LTCIR_MESH_H */
