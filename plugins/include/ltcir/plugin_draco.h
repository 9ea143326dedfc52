/* ltcir/plugin_draco.h -- Draco meshes and point clouds through Debian's libdraco (library
 * ltcir::plugin_draco; C++ behind this C ABI, linked against the static libdraco.a so that libdraco.so's own
 * copy of tinygltf never enters a program that also links ltcir::plugin_gltf).
 *
 * ltc_draco_decode decodes one Draco bitstream (a .drc file, or the bufferView of a glTF primitive's
 * KHR_draco_mesh_compression extension) and copies the requested attributes, dequantised by Draco's
 * attribute transforms, into arena memory: positions (3 floats), normals (3), uvs (2) per point, and 3
 * indices per triangle (a point cloud gives 0 triangles). Attributes are chosen by Draco unique id (the
 * glTF extension's "attributes" map) or, with id -1 and by_type set, by Draco's semantic type. Every face
 * index is checked against the point count, every point's attribute-value index against the attribute's
 * size, and the counts against ltc_load_limits, before anything is copied. Coordinates are returned as
 * stored (the glTF plugin applies node transforms and the Y-up -> Z-up mapping; a .drc file has no frame).
 * Draco itself sizes some internal buffers from the bitstream; std::bad_alloc and any other exception are
 * caught and reported as LTC_ERR_FORMAT / LTC_ERR_NOMEM (see docs/plugins.md).
 */
#ifndef LTCIR_PLUGIN_DRACO_H
#define LTCIR_PLUGIN_DRACO_H

#include "ltcir/plugin.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct ltc_draco_request {
    int32_t position_id, normal_id, texcoord_id; /* Draco unique attribute ids, -1: absent / by type */
    int by_type;                                 /* 1: take absent ids from the first attribute of the type */
} ltc_draco_request;

typedef struct ltc_draco_result {
    uint32_t point_count;
    uint32_t index_count;  /* 3 * triangles */
    float *positions;      /* 3 * point_count (never NULL on success unless point_count == 0) */
    float *normals;        /* 3 * point_count, or NULL */
    float *uvs;            /* 2 * point_count, or NULL */
    uint32_t *indices;     /* index_count */
    int point_cloud;       /* 1 for a point cloud */
} ltc_draco_result;

const ltc_plugin *ltc_plugin_draco(void);

ltc_status ltc_draco_decode(const void *data, size_t size, const ltc_draco_request *req,
                            const ltc_load_limits *limits, ltc_arena *arena, ltc_draco_result *out,
                            ltc_error *err);

/* A .drc file as an ltc_mesh (one primitive, default material, coordinates as stored). A point cloud loads
 * as a mesh without triangles, with a warning (or fails under LTC_LOAD_REQUIRE_TRIANGLES; ltcir/plugin.h). */
ltc_status ltc_draco_load_mesh(const void *data, size_t size, const ltc_load_options *opt, ltc_arena *arena,
                               ltc_mesh *out, ltc_error *err);

#ifdef __cplusplus
}
#endif
#endif
