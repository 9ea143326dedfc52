// plugins/draco/draco.cc -- Draco decoding behind a C ABI; results in arena memory, every index checked.
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <memory>
#include <new>
#include <string>

#include <draco/compression/decode.h>
#include <draco/compression/mesh/mesh_edgebreaker_decoder.h>
#include <draco/compression/mesh/mesh_sequential_decoder.h>
#include <draco/compression/point_cloud/point_cloud_kd_tree_decoder.h>
#include <draco/compression/point_cloud/point_cloud_sequential_decoder.h>
#include <draco/mesh/mesh.h>
#include <draco/point_cloud/point_cloud.h>

#include "ltcir/plugin_draco.h"
#include "ltcir/plugin_file.h"

namespace {

const uint32_t kDracoPluginVersion = 1;

const draco::PointAttribute *pick(const draco::PointCloud &pc, int32_t id, int by_type,
                                  draco::GeometryAttribute::Type type)
{
    if (id >= 0)
        return pc.GetAttributeByUniqueId(static_cast<uint32_t>(id));
    if (by_type)
        return pc.GetNamedAttribute(type);
    return nullptr;
}

// Reads one component of Draco type `dt` at p as float. Draco's own ConvertValue is not used: it loads the
// attribute's `normalized_` bool, which a hostile bitstream leaves holding 3 (found by fuzzing: UBSan "load
// of value 3, which is not a valid value for type bool" in geometry_attribute.h). Integer attributes are
// therefore read as unnormalised integers (POSITION / NORMAL / TEXCOORD arrive as float after Draco's
// dequantisation and octahedral transforms in every encoder configuration we know of).
bool read_component(const uint8_t *p, draco::DataType dt, float *out)
{
    switch (dt) {
    case draco::DT_FLOAT32: std::memcpy(out, p, 4); return true;
    case draco::DT_FLOAT64: { double d; std::memcpy(&d, p, 8); *out = static_cast<float>(d); return true; }
    case draco::DT_INT8: *out = static_cast<float>(static_cast<int8_t>(p[0])); return true;
    case draco::DT_UINT8: *out = static_cast<float>(p[0]); return true;
    case draco::DT_INT16: { int16_t v; std::memcpy(&v, p, 2); *out = v; return true; }
    case draco::DT_UINT16: { uint16_t v; std::memcpy(&v, p, 2); *out = v; return true; }
    case draco::DT_INT32: { int32_t v; std::memcpy(&v, p, 4); *out = static_cast<float>(v); return true; }
    case draco::DT_UINT32: { uint32_t v; std::memcpy(&v, p, 4); *out = static_cast<float>(v); return true; }
    default: return false;
    }
}

ltc_status copy_attr(const draco::PointAttribute *att, const char *what, int comps, uint32_t npoints,
                     ltc_arena *arena, float **out, ltc_error *err)
{
    void *p = nullptr;
    ltc_status s;
    const draco::DataType dt = att->data_type();
    const int64_t csize = draco::DataTypeLength(dt);
    const draco::DataBuffer *buf = att->buffer();
    if (att->num_components() < comps)
        return ltc_error_set(err, LTC_ERR_FORMAT, "draco: %s attribute has %d components, need %d", what,
                             (int)att->num_components(), comps);
    if (csize <= 0 || csize > 8 || !buf)
        return ltc_error_set(err, LTC_ERR_UNSUPPORTED, "draco: %s attribute of data type %d", what, (int)dt);
    s = ltc_arena_alloc_array(arena, static_cast<size_t>(npoints) * static_cast<size_t>(comps), sizeof(float),
                              0, &p);
    if (s != LTC_OK)
        return ltc_error_set(err, s, "draco: %s (%u points) does not fit the arena", what, npoints);
    float *dst = static_cast<float *>(p);
    const size_t nvalues = att->size();
    const int64_t bsize = static_cast<int64_t>(buf->data_size());
    for (uint32_t i = 0; i < npoints; i++) {
        const draco::AttributeValueIndex vi = att->mapped_index(draco::PointIndex(i));
        if (vi.value() >= nvalues)
            return ltc_error_set(err, LTC_ERR_FORMAT, "draco: %s of point %u maps to value %u of %zu", what, i,
                                 (unsigned)vi.value(), nvalues);
        const int64_t pos = att->GetBytePos(vi);
        if (pos < 0 || pos > bsize || csize * comps > bsize - pos)
            return ltc_error_set(err, LTC_ERR_FORMAT, "draco: %s value %u lies outside its buffer", what,
                                 (unsigned)vi.value());
        for (int k = 0; k < comps; k++) {
            float v = 0;
            if (!read_component(buf->data() + pos + k * csize, dt, &v))
                return ltc_error_set(err, LTC_ERR_UNSUPPORTED, "draco: %s data type %d", what, (int)dt);
            if (!(v - v == 0.0f))
                return ltc_error_set(err, LTC_ERR_NOT_FINITE, "draco: %s of point %u is not finite", what, i);
            dst[static_cast<size_t>(i) * comps + k] = v;
        }
    }
    *out = dst;
    return LTC_OK;
}

// Draco decodes the connectivity (which fixes the point and face counts) before the attributes, and the
// attribute decoders loop over the declared point count with no regard to the input size: a fuzzed 337-byte
// file declared enough points to spend 7 s in MeshPredictionSchemeTexCoordsPortableDecoder. So we run Draco's
// own decoder classes with one hook: after the connectivity, before any attribute, the counts are checked
// against our limits.
template <class Base>
class Capped : public Base {
 public:
    Capped(uint64_t max_points, uint64_t max_indices) : max_points_(max_points), max_indices_(max_indices) {}
    bool over = false;
    uint64_t points = 0, indices = 0;

 protected:
    bool DecodePointAttributes() override
    {
        const draco::PointCloud *pc = this->point_cloud();
        const draco::Mesh *m = dynamic_cast<const draco::Mesh *>(pc);
        points = pc->num_points();
        indices = m ? static_cast<uint64_t>(m->num_faces()) * 3u : 0u;
        if (points > max_points_ || indices > max_indices_) {
            over = true;
            return false;
        }
        return Base::DecodePointAttributes();
    }

 private:
    uint64_t max_points_, max_indices_;
};

template <class D, class G>
ltc_status run_decoder(D &dec, draco::DecoderBuffer *buf, G *out, const ltc_load_limits &lim,
                       ltc_error *err)
{
    draco::DecoderOptions opts;
    draco::Status st = dec.Decode(opts, buf, out);
    if (dec.over)
        return ltc_error_set(err, LTC_ERR_LIMIT, "draco: bitstream declares %lu points / %lu indices (limits %u / %u)",
                             (unsigned long)dec.points, (unsigned long)dec.indices, lim.max_vertices,
                             lim.max_indices);
    if (!st.ok())
        return ltc_error_set(err, LTC_ERR_FORMAT, "draco: %s", st.error_msg());
    return LTC_OK;
}

// Draco sizes its corner table from the face / vertex counts of the connectivity header before our hook runs
// (found by fuzzing: a 776-byte file made CornerTable::Reset allocate 6.6 GB). Read those counts ourselves
// where the layout is known -- checked against every file of Draco's testdata -- and refuse them above the
// limits: sequential meshes of any version, edgebreaker meshes of 1.x and >= 2.2, after skipping metadata
// (2.0 / 2.1 edgebreaker headers differ and are left to Draco).
bool read_varint(const unsigned char *b, size_t n, size_t *i, uint64_t *out)
{
    uint64_t v = 0;
    for (int shift = 0; shift < 64; shift += 7) {
        if (*i >= n)
            return false;
        unsigned char c = b[(*i)++];
        v |= (uint64_t)(c & 0x7f) << shift;
        if (!(c & 0x80)) {
            *out = v;
            return true;
        }
    }
    return false;
}

// Skip one Draco metadata block (entries: u8 name length, name, varint size, bytes; then sub-metadata: u8
// name length, name, block), as MetadataDecoder reads it. Layout checked on Draco's two testdata files
// with metadata. false when it runs off the end or nests deeper than 32.
bool skip_metadata(const unsigned char *b, size_t n, size_t *i, int depth)
{
    uint64_t ne = 0, ns = 0, sz = 0;
    if (depth > 32 || !read_varint(b, n, i, &ne))
        return false;
    for (uint64_t k = 0; k < ne; k++) {
        if (*i >= n)
            return false;
        *i += 1u + b[*i];
        if (*i > n || !read_varint(b, n, i, &sz) || sz > n - *i)
            return false;
        *i += (size_t)sz;
    }
    if (!read_varint(b, n, i, &ns))
        return false;
    for (uint64_t k = 0; k < ns; k++) {
        if (*i >= n)
            return false;
        *i += 1u + b[*i];
        if (*i > n || !skip_metadata(b, n, i, depth + 1))
            return false;
    }
    return true;
}

ltc_status precheck_counts(const unsigned char *b, size_t n, const ltc_load_limits &lim, ltc_error *err)
{
    if (n < 11)
        return LTC_OK; // Draco reports the short header itself
    const unsigned maj = b[5], mi = b[6], type = b[7], method = b[8];
    const unsigned flags = b[9] | (b[10] << 8);
    const unsigned ver = maj * 256 + mi;
    uint64_t faces = 0, verts = 0;
    size_t i = 11;
    bool known = false;
    if (type != 1)
        return LTC_OK;
    if ((flags & 0x8000) && ver >= 0x0103) { // Draco reads metadata from bitstream 1.3 on
        uint64_t na = 0, uid = 0;
        if (!read_varint(b, n, &i, &na))
            return LTC_OK;
        for (uint64_t k = 0; k < na; k++)
            if (!read_varint(b, n, &i, &uid) || !skip_metadata(b, n, &i, 0))
                return LTC_OK; // malformed metadata: Draco will say so
        if (!skip_metadata(b, n, &i, 0))
            return LTC_OK;
    }
    auto u32 = [&](uint64_t *out) {
        if (i + 4 > n)
            return false;
        *out = (uint64_t)b[i] | ((uint64_t)b[i + 1] << 8) | ((uint64_t)b[i + 2] << 16) | ((uint64_t)b[i + 3] << 24);
        i += 4;
        return true;
    };
    uint64_t skip = 0;
    if (method == 0) {
        known = ver >= 0x0202 ? read_varint(b, n, &i, &faces) && read_varint(b, n, &i, &verts)
                              : u32(&faces) && u32(&verts);
    } else if (method == 1 && ver >= 0x0202) {
        i++; // traversal decoder type
        known = read_varint(b, n, &i, &verts) && read_varint(b, n, &i, &faces);
    } else if (method == 1 && ver < 0x0200) {
        i++; // traversal decoder type
        known = u32(&skip) && u32(&verts) && u32(&faces);
    }
    if (known && (faces * 3u > lim.max_indices || verts > lim.max_vertices))
        return ltc_error_set(err, LTC_ERR_LIMIT, "draco: header declares %lu faces / %lu vertices (limits %u indices "
                             "/ %u vertices)", (unsigned long)faces, (unsigned long)verts, lim.max_indices,
                             lim.max_vertices);
    return LTC_OK;
}

ltc_status decode(const void *data, size_t size, const ltc_draco_request *req, const ltc_load_limits *limits,
                  ltc_arena *arena, ltc_draco_result *out, ltc_error *err)
{
    ltc_load_limits lim;
    ltc_load_limits_resolve(limits, &lim);
    std::memset(out, 0, sizeof *out);
    if (size < 5 || std::memcmp(data, "DRACO", 5) != 0)
        return ltc_error_set(err, LTC_ERR_FORMAT, "draco: bad magic (not a Draco bitstream)");
    if (static_cast<uint64_t>(size) > lim.max_file_bytes)
        return ltc_error_set(err, LTC_ERR_LIMIT, "draco: %zu bytes exceed the file limit", size);
    draco::DecoderBuffer buf;
    buf.Init(static_cast<const char *>(data), size);
    ltc_status pre = precheck_counts(static_cast<const unsigned char *>(data), size, lim, err);
    if (pre != LTC_OK)
        return pre;
    draco::DracoHeader hdr;
    {
        draco::DecoderBuffer peek;
        peek.Init(static_cast<const char *>(data), size);
        draco::Status hs = draco::PointCloudDecoder::DecodeHeader(&peek, &hdr);
        if (!hs.ok())
            return ltc_error_set(err, LTC_ERR_FORMAT, "draco: %s", hs.error_msg());
    }
    std::unique_ptr<draco::PointCloud> pc;
    const draco::Mesh *mesh = nullptr;
    ltc_status ds;
    if (hdr.encoder_type == draco::TRIANGULAR_MESH) {
        std::unique_ptr<draco::Mesh> m(new draco::Mesh());
        if (hdr.encoder_method == draco::MESH_SEQUENTIAL_ENCODING) {
            Capped<draco::MeshSequentialDecoder> dec(lim.max_vertices, lim.max_indices);
            ds = run_decoder(dec, &buf, m.get(), lim, err);
        } else if (hdr.encoder_method == draco::MESH_EDGEBREAKER_ENCODING) {
            Capped<draco::MeshEdgebreakerDecoder> dec(lim.max_vertices, lim.max_indices);
            ds = run_decoder(dec, &buf, m.get(), lim, err);
        } else {
            return ltc_error_set(err, LTC_ERR_UNSUPPORTED, "draco: mesh encoding method %d", (int)hdr.encoder_method);
        }
        if (ds != LTC_OK)
            return ds;
        mesh = m.get();
        pc = std::move(m);
    } else if (hdr.encoder_type == draco::POINT_CLOUD) {
        pc.reset(new draco::PointCloud());
        if (hdr.encoder_method == draco::POINT_CLOUD_SEQUENTIAL_ENCODING) {
            Capped<draco::PointCloudSequentialDecoder> dec(lim.max_vertices, lim.max_indices);
            ds = run_decoder(dec, &buf, pc.get(), lim, err);
        } else if (hdr.encoder_method == draco::POINT_CLOUD_KD_TREE_ENCODING) {
            Capped<draco::PointCloudKdTreeDecoder> dec(lim.max_vertices, lim.max_indices);
            ds = run_decoder(dec, &buf, pc.get(), lim, err);
        } else {
            return ltc_error_set(err, LTC_ERR_UNSUPPORTED, "draco: point cloud encoding method %d",
                                 (int)hdr.encoder_method);
        }
        if (ds != LTC_OK)
            return ds;
        out->point_cloud = 1;
    } else {
        return ltc_error_set(err, LTC_ERR_UNSUPPORTED, "draco: geometry type %d", (int)hdr.encoder_type);
    }
    if (!pc)
        return ltc_error_set(err, LTC_ERR_FORMAT, "draco: decoder returned no geometry");
    const uint32_t npoints = pc->num_points();
    if (npoints > lim.max_vertices)
        return ltc_error_set(err, LTC_ERR_LIMIT, "draco: %u points exceed the vertex limit %u", npoints,
                             lim.max_vertices);
    uint64_t nidx = mesh ? static_cast<uint64_t>(mesh->num_faces()) * 3u : 0u;
    if (nidx > lim.max_indices)
        return ltc_error_set(err, LTC_ERR_LIMIT, "draco: %lu indices exceed the index limit %u",
                             (unsigned long)nidx, lim.max_indices);
    ltc_draco_request all = {-1, -1, -1, 1};
    if (!req)
        req = &all;
    const draco::PointAttribute *pos = pick(*pc, req->position_id, req->by_type, draco::GeometryAttribute::POSITION);
    const draco::PointAttribute *nor = pick(*pc, req->normal_id, req->by_type, draco::GeometryAttribute::NORMAL);
    const draco::PointAttribute *tex = pick(*pc, req->texcoord_id, req->by_type, draco::GeometryAttribute::TEX_COORD);
    if (!pos)
        return ltc_error_set(err, LTC_ERR_FORMAT, "draco: no POSITION attribute (id %d)", (int)req->position_id);
    if (req->normal_id >= 0 && !nor)
        return ltc_error_set(err, LTC_ERR_FORMAT, "draco: no attribute with id %d (NORMAL)", (int)req->normal_id);
    if (req->texcoord_id >= 0 && !tex)
        return ltc_error_set(err, LTC_ERR_FORMAT, "draco: no attribute with id %d (TEXCOORD_0)",
                             (int)req->texcoord_id);
    ltc_status s = copy_attr(pos, "POSITION", 3, npoints, arena, &out->positions, err);
    if (s == LTC_OK && nor)
        s = copy_attr(nor, "NORMAL", 3, npoints, arena, &out->normals, err);
    if (s == LTC_OK && tex)
        s = copy_attr(tex, "TEXCOORD_0", 2, npoints, arena, &out->uvs, err);
    if (s != LTC_OK)
        return s;
    if (nidx) {
        void *p = nullptr;
        s = ltc_arena_alloc_array(arena, static_cast<size_t>(nidx), sizeof(uint32_t), 0, &p);
        if (s != LTC_OK)
            return ltc_error_set(err, s, "draco: %lu indices do not fit the arena", (unsigned long)nidx);
        uint32_t *idx = static_cast<uint32_t *>(p);
        for (draco::FaceIndex f(0); f < mesh->num_faces(); ++f) {
            const draco::Mesh::Face &face = mesh->face(f);
            for (int k = 0; k < 3; k++) {
                uint32_t v = face[k].value();
                if (v >= npoints)
                    return ltc_error_set(err, LTC_ERR_FORMAT, "draco: face %u index %u >= %u points",
                                         (unsigned)f.value(), v, npoints);
                idx[3u * f.value() + k] = v;
            }
        }
        out->indices = idx;
    }
    out->point_count = npoints;
    out->index_count = static_cast<uint32_t>(nidx);
    return LTC_OK;
}

}  // namespace

extern "C" ltc_status ltc_draco_decode(const void *data, size_t size, const ltc_draco_request *req,
                                       const ltc_load_limits *limits, ltc_arena *arena, ltc_draco_result *out,
                                       ltc_error *err)
{
    if (!data || !arena || !out)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "draco: NULL argument");
    try {
        return decode(data, size, req, limits, arena, out, err);
    } catch (const std::bad_alloc &) {
        return ltc_error_set(err, LTC_ERR_NOMEM, "draco: the decoder ran out of heap memory (hostile counts?)");
    } catch (const std::exception &e) {
        return ltc_error_set(err, LTC_ERR_FORMAT, "draco: decoder exception: %s", e.what());
    } catch (...) {
        return ltc_error_set(err, LTC_ERR_FORMAT, "draco: decoder exception");
    }
}

namespace {

ltc_status load_mesh(const void *data, size_t size, const ltc_load_options *opt, ltc_arena *arena, ltc_mesh *out,
                     const char *name, ltc_error *err)
{
    ltc_draco_result r;
    ltc_status s;
    if (!out || !arena)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "draco: NULL argument");
    std::memset(out, 0, sizeof *out);
    s = ltc_draco_decode(data, size, nullptr, opt ? &opt->limits : nullptr, arena, &r, err);
    if (s != LTC_OK)
        return s;
    void *p = nullptr;
    s = ltc_arena_calloc(arena, 1, sizeof(ltc_primitive), 0, &p);
    if (s != LTC_OK)
        return ltc_error_set(err, s, "draco: primitive does not fit the arena");
    ltc_primitive *prim = static_cast<ltc_primitive *>(p);
    prim->vertex_count = r.point_count;
    prim->index_count = r.index_count;
    prim->material = -1;
    prim->has_normals = r.normals != nullptr;
    prim->has_uvs = r.uvs != nullptr;
    prim->draco = 1;
    out->vertex_count = r.point_count;
    out->index_count = r.index_count;
    out->primitive_count = 1;
    out->positions = r.positions;
    out->normals = r.normals;
    out->uvs = r.uvs;
    out->indices = r.indices;
    out->primitives = prim;
    ltc_mesh_update_bounds(out);
    s = ltc_mesh_validate(out, err);
    if (s != LTC_OK)
        return s;
    return ltc_load_check_triangles(opt, name, out, r.point_cloud ? "a point cloud" : "no faces", err);
}

}  // namespace

extern "C" ltc_status ltc_draco_load_mesh(const void *data, size_t size, const ltc_load_options *opt,
                                          ltc_arena *arena, ltc_mesh *out, ltc_error *err)
{
    return load_mesh(data, size, opt, arena, out, "draco", err);
}

namespace {

int drc_probe(void *, const void *head, size_t n, const char *hint)
{
    if (n >= 5 && std::memcmp(head, "DRACO", 5) == 0)
        return 100;
    if (hint) {
        size_t l = std::strlen(hint);
        if (l >= 4 && std::strcmp(hint + l - 4, ".drc") == 0)
            return 10;
    }
    return 0;
}

ltc_status drc_load_memory(void *, const void *data, size_t size, const ltc_load_options *opt, ltc_arena *arena,
                           ltc_asset *out, ltc_error *err)
{
    std::memset(out, 0, sizeof *out);
    out->kind = LTC_ASSET_MESH;
    std::memcpy(out->format, "drc", 4);
    return ltc_draco_load_mesh(data, size, opt, arena, &out->mesh, err);
}

ltc_status drc_load_io(void *user, const ltc_io *io, const ltc_load_options *opt, ltc_arena *arena,
                       ltc_asset *out, ltc_error *err)
{
    void *data = nullptr;
    size_t size = 0;
    ltc_status s = ltc_io_read_heap_opt(io, opt, &data, &size, err);
    if (s != LTC_OK)
        return s;
    (void)user;
    std::memset(out, 0, sizeof *out);
    out->kind = LTC_ASSET_MESH;
    std::memcpy(out->format, "drc", 4);
    s = load_mesh(data, size, opt, arena, &out->mesh, io->name ? io->name : "draco", err);
    std::free(data);
    return s;
}

const ltc_plugin drc_plugin = {LTC_PLUGIN_ABI_VERSION, "draco", kDracoPluginVersion, LTC_ASSET_MESH, 0, nullptr,
                               drc_probe, drc_load_memory, drc_load_io, nullptr};

}  // namespace

extern "C" const ltc_plugin *ltc_plugin_draco(void)
{
    return &drc_plugin;
}
