// plugins/gltf/gltf.cc -- glTF 2.0 through tinygltf 2.7 (the one TINYGLTF_IMPLEMENTATION in a program),
// flattened to an ltc_mesh in arena memory; .glb writer. See ltcir/plugin_gltf.h for the contract.
#include <fstream> // tinygltf 2.7 with TINYGLTF_NO_FS still uses std::ofstream in its file writers
#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_FS
#include <tiny_gltf.h>

#include "ltcir/texture.h"

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "ltcir/plugin_draco.h"
#include "ltcir/plugin_file.h"
#include "ltcir/plugin_gltf.h"
#include "ltcir/plugin_jpeg.h"
#include "ltcir/plugin_png.h"

namespace {

const uint32_t kGltfPluginVersion = 1;
const int kMaxJsonDepth = 256;

struct LoadError {
    ltc_status status;
    std::string msg;
};

#define GLTF_FAIL(st, ...)                                                                                  \
    do {                                                                                                    \
        ltc_error_set(err, (st), __VA_ARGS__);                                                              \
        return (st);                                                                                        \
    } while (0)

uint32_t rd32(const unsigned char *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

// GLB container check done before tinygltf parses it.
ltc_status check_glb(const unsigned char *d, size_t n, size_t *json_off, size_t *json_len, ltc_error *err)
{
    if (n < 20)
        GLTF_FAIL(LTC_ERR_FORMAT, "glb: %zu bytes is shorter than the 20-byte header", n);
    if (rd32(d + 4) != 2)
        GLTF_FAIL(LTC_ERR_VERSION, "glb: container version %u (only 2)", rd32(d + 4));
    uint64_t length = rd32(d + 8);
    if (length > n)
        GLTF_FAIL(LTC_ERR_FORMAT, "glb: header length %lu exceeds the %zu-byte file (truncated)",
                  (unsigned long)length, n);
    if (length < 20)
        GLTF_FAIL(LTC_ERR_FORMAT, "glb: header length %lu too small", (unsigned long)length);
    uint64_t c0 = rd32(d + 12);
    if (rd32(d + 16) != 0x4E4F534Au)
        GLTF_FAIL(LTC_ERR_FORMAT, "glb: first chunk is not JSON");
    if (c0 == 0 || 20 + c0 > length)
        GLTF_FAIL(LTC_ERR_FORMAT, "glb: JSON chunk length %lu exceeds the file", (unsigned long)c0);
    uint64_t off = 20 + c0;
    if (off + 8 <= length) {
        uint64_t c1 = rd32(d + off);
        if (off + 8 + c1 > length)
            GLTF_FAIL(LTC_ERR_FORMAT, "glb: chunk at %lu of length %lu exceeds the file", (unsigned long)off,
                      (unsigned long)c1);
    } else if (off != length && off + 8 > length && off < length) {
        GLTF_FAIL(LTC_ERR_FORMAT, "glb: %lu trailing bytes after the JSON chunk", (unsigned long)(length - off));
    }
    *json_off = 20;
    *json_len = (size_t)c0;
    return LTC_OK;
}

// Deepest nesting of [ and { outside strings.
ltc_status check_json_depth(const unsigned char *s, size_t n, ltc_error *err)
{
    int depth = 0, in_str = 0;
    for (size_t i = 0; i < n; i++) {
        unsigned char c = s[i];
        if (in_str) {
            if (c == '\\')
                i++;
            else if (c == '"')
                in_str = 0;
        } else if (c == '"') {
            in_str = 1;
        } else if (c == '[' || c == '{') {
            if (++depth > kMaxJsonDepth)
                GLTF_FAIL(LTC_ERR_LIMIT, "gltf: JSON nested deeper than %d at byte %zu", kMaxJsonDepth, i);
        } else if (c == ']' || c == '}') {
            depth--;
        }
    }
    return LTC_OK;
}


// tinygltf 2.7 refuses a primitive whose indices accessor has no bufferView -- exactly what
// KHR_draco_mesh_compression primitives have. Before tinygltf sees the JSON, move such "indices" out of the
// way (remembered here, per mesh and primitive) and rebuild the GLB container around the edited JSON.
struct DracoIndices {
    std::map<std::pair<size_t, size_t>, int> indices;
};

ltc_status strip_draco_indices(const unsigned char *json_bytes, size_t json_len, DracoIndices *out,
                               std::string *edited, bool *changed, ltc_error *err)
{
    *changed = false;
    nlohmann::json j = nlohmann::json::parse(json_bytes, json_bytes + json_len, nullptr, false);
    if (j.is_discarded())
        GLTF_FAIL(LTC_ERR_FORMAT, "gltf: the JSON does not parse");
    if (!j.is_object() || !j.contains("meshes") || !j["meshes"].is_array())
        return LTC_OK;
    nlohmann::json &meshes = j["meshes"];
    for (size_t mi = 0; mi < meshes.size(); mi++) {
        nlohmann::json &mesh = meshes[mi];
        if (!mesh.is_object() || !mesh.contains("primitives") || !mesh["primitives"].is_array())
            continue;
        nlohmann::json &prims = mesh["primitives"];
        for (size_t pi = 0; pi < prims.size(); pi++) {
            nlohmann::json &p = prims[pi];
            if (!p.is_object() || !p.contains("extensions") || !p["extensions"].is_object() ||
                !p["extensions"].contains("KHR_draco_mesh_compression") || !p.contains("indices"))
                continue;
            if (p["indices"].is_number_integer())
                out->indices[{mi, pi}] = p["indices"].get<int>();
            p.erase("indices");
            *changed = true;
        }
    }
    if (*changed)
        *edited = j.dump();
    return LTC_OK;
}

// ---- file-system callbacks: everything through the caller's io, contained in its folder ----
struct FsCtx {
    const ltc_io *io;
    uint64_t max_bytes;   // for all external files together (a file may be referenced many times)
    std::string last_error;
    uint64_t total = 0;
};

// tinygltf joins its (empty) base directory as "./" in front of every URI: take it off again, so that an
// absolute URI is seen as absolute.
std::string strip_dot(const std::string &p)
{
    size_t i = 0;
    while (p.compare(i, 2, "./") == 0)
        i += 2;
    return p.substr(i);
}

bool fs_exists(const std::string &path_in, void *user)
{
    const std::string path = strip_dot(path_in);
    FsCtx *c = static_cast<FsCtx *>(user);
    if (!c->io || !c->io->open) {
        c->last_error = "external file '" + path + "' refused (memory load: no folder)";
        return false;
    }
    if (!ltc_path_is_contained(path.c_str())) {
        c->last_error = "external URI '" + path + "' refused: absolute or outside the file's folder";
        return false;
    }
    ltc_io sub;
    ltc_error e;
    ltc_error_clear(&e);
    if (c->io->open(c->io->user, path.c_str(), &sub, &e) != LTC_OK) {
        c->last_error = e.message;
        return false;
    }
    if (sub.close)
        sub.close(&sub);
    return true;
}

std::string fs_expand(const std::string &path, void *)
{
    return path;
}

bool fs_read(std::vector<unsigned char> *out, std::string *errstr, const std::string &path_in, void *user)
{
    const std::string path = strip_dot(path_in);
    FsCtx *c = static_cast<FsCtx *>(user);
    if (!c->io || !c->io->open) {
        if (errstr)
            *errstr += "external file '" + path + "' refused: loading from memory has no folder\n";
        c->last_error = "external file '" + path + "' refused (memory load)";
        return false;
    }
    if (!ltc_path_is_contained(path.c_str())) {
        if (errstr)
            *errstr += "external file '" + path + "' refused: absolute or outside the file's folder\n";
        c->last_error = "external URI '" + path + "' refused: absolute or outside the file's folder";
        return false;
    }
    ltc_io sub;
    ltc_error e;
    ltc_error_clear(&e);
    if (c->io->open(c->io->user, path.c_str(), &sub, &e) != LTC_OK) {
        c->last_error = e.message;
        if (errstr)
            *errstr += std::string(e.message) + "\n";
        return false;
    }
    void *data = nullptr;
    size_t size = 0;
    ltc_status s = ltc_io_read_heap(&sub, c->max_bytes - c->total, &data, &size, &e);
    if (sub.close)
        sub.close(&sub);
    if (s != LTC_OK) {
        c->last_error = e.message;
        if (errstr)
            *errstr += std::string(e.message) + "\n";
        return false;
    }
    c->total += size;
    out->assign(static_cast<unsigned char *>(data), static_cast<unsigned char *>(data) + size);
    std::free(data);
    return true;
}

bool fs_write(std::string *, const std::string &, const std::vector<unsigned char> &, void *)
{
    return false;
}

// Keep the encoded bytes; we decode (with limits) ourselves. tinygltf 2.7 hands an image's bufferView to this
// callback without checking it against its buffer (found by fuzzing: a heap overflow reading past the BIN
// chunk), so check it here, before touching the bytes: `user` is the model being filled, whose buffers and
// bufferViews are complete when images are parsed.
bool keep_image(tinygltf::Image *image, const int index, std::string *err, std::string *, int, int,
                const unsigned char *bytes, int size, void *user)
{
    const tinygltf::Model *m = static_cast<const tinygltf::Model *>(user);
    if (size < 0)
        return false;
    if (image->bufferView >= 0) {
        bool ok = m && (size_t)image->bufferView < m->bufferViews.size();
        if (ok) {
            const tinygltf::BufferView &bv = m->bufferViews[image->bufferView];
            ok = bv.buffer >= 0 && (size_t)bv.buffer < m->buffers.size() &&
                 bv.byteOffset <= m->buffers[bv.buffer].data.size() &&
                 bv.byteLength <= m->buffers[bv.buffer].data.size() - bv.byteOffset && (size_t)size == bv.byteLength;
        }
        if (!ok) {
            if (err)
                *err += "image[" + std::to_string(index) + "] bufferView exceeds its buffer\n";
            return false;
        }
    }
    image->image.assign(bytes, bytes + size);
    image->width = image->height = image->component = image->bits = -1;
    return true;
}

// ---- matrices: column-major 4x4 doubles, as glTF ----
struct Mat4 {
    double m[16];
};

Mat4 identity()
{
    Mat4 r;
    for (int i = 0; i < 16; i++)
        r.m[i] = (i % 5 == 0) ? 1.0 : 0.0;
    return r;
}

Mat4 mul(const Mat4 &a, const Mat4 &b)
{
    Mat4 r;
    for (int c = 0; c < 4; c++)
        for (int rr = 0; rr < 4; rr++) {
            double s = 0;
            for (int k = 0; k < 4; k++)
                s += a.m[k * 4 + rr] * b.m[c * 4 + k];
            r.m[c * 4 + rr] = s;
        }
    return r;
}

bool node_local(const tinygltf::Node &n, Mat4 *out)
{
    if (n.matrix.size() == 16) {
        for (int i = 0; i < 16; i++)
            out->m[i] = n.matrix[i];
    } else {
        double t[3] = {0, 0, 0}, q[4] = {0, 0, 0, 1}, s[3] = {1, 1, 1};
        if (n.translation.size() == 3)
            for (int i = 0; i < 3; i++)
                t[i] = n.translation[i];
        if (n.rotation.size() == 4)
            for (int i = 0; i < 4; i++)
                q[i] = n.rotation[i];
        if (n.scale.size() == 3)
            for (int i = 0; i < 3; i++)
                s[i] = n.scale[i];
        double len = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
        if (!(len > 0) || !std::isfinite(len))
            return false;
        double x = q[0] / len, y = q[1] / len, z = q[2] / len, w = q[3] / len;
        double R[9] = {1 - 2 * (y * y + z * z), 2 * (x * y + z * w),     2 * (x * z - y * w),
                       2 * (x * y - z * w),     1 - 2 * (x * x + z * z), 2 * (y * z + x * w),
                       2 * (x * z + y * w),     2 * (y * z - x * w),     1 - 2 * (x * x + y * y)};
        // R is column-major: R[c*3 + r]
        *out = identity();
        for (int c = 0; c < 3; c++)
            for (int r = 0; r < 3; r++)
                out->m[c * 4 + r] = R[c * 3 + r] * s[c];
        for (int r = 0; r < 3; r++)
            out->m[12 + r] = t[r];
    }
    for (int i = 0; i < 16; i++)
        if (!std::isfinite(out->m[i]))
            return false;
    return true;
}

// ---- accessors ----
size_t comp_size(int ct)
{
    switch (ct) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_INT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    default: return 0;
    }
}

int type_comps(int t)
{
    switch (t) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4: return 4;
    default: return 0;
    }
}

double read_comp(const unsigned char *p, int ct, bool normalized)
{
    switch (ct) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
        float f;
        std::memcpy(&f, p, 4);
        return f;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? p[0] / 255.0 : p[0];
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
        double v = (int8_t)p[0];
        return normalized ? std::max(v / 127.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        uint16_t v;
        std::memcpy(&v, p, 2);
        return normalized ? v / 65535.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
        int16_t v;
        std::memcpy(&v, p, 2);
        return normalized ? std::max(v / 32767.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
        uint32_t v;
        std::memcpy(&v, p, 4);
        return v;
    }
    case TINYGLTF_COMPONENT_TYPE_INT: {
        int32_t v;
        std::memcpy(&v, p, 4);
        return v;
    }
    }
    return 0;
}

// Bounds-checked view of `count` elements of `esize` bytes in a bufferView.
ltc_status view_bytes(const tinygltf::Model &m, int bv_index, size_t byte_offset, size_t count, size_t esize,
                      const unsigned char **base, size_t *stride, const char *what, ltc_error *err)
{
    if (bv_index < 0 || (size_t)bv_index >= m.bufferViews.size())
        GLTF_FAIL(LTC_ERR_FORMAT, "gltf: %s: bufferView %d out of range", what, bv_index);
    const tinygltf::BufferView &bv = m.bufferViews[bv_index];
    if (bv.buffer < 0 || (size_t)bv.buffer >= m.buffers.size())
        GLTF_FAIL(LTC_ERR_FORMAT, "gltf: %s: bufferView %d buffer %d out of range", what, bv_index, bv.buffer);
    const std::vector<unsigned char> &buf = m.buffers[bv.buffer].data;
    uint64_t bvo = bv.byteOffset, bvl = bv.byteLength;
    if (bvo > buf.size() || bvl > buf.size() - bvo)
        GLTF_FAIL(LTC_ERR_FORMAT, "gltf: %s: bufferView %d (offset %lu, length %lu) exceeds buffer %d (%zu bytes)",
                  what, bv_index, (unsigned long)bvo, (unsigned long)bvl, bv.buffer, buf.size());
    uint64_t st = bv.byteStride ? (uint64_t)bv.byteStride : esize;
    if (st < esize || (bv.byteStride && st > 252))
        GLTF_FAIL(LTC_ERR_FORMAT, "gltf: %s: byteStride %lu for %zu-byte elements", what, (unsigned long)st, esize);
    if (count) {
        uint64_t end = (uint64_t)byte_offset + (uint64_t)(count - 1) * st + esize;
        if ((uint64_t)byte_offset > bvl || end > bvl)
            GLTF_FAIL(LTC_ERR_FORMAT, "gltf: %s: %zu elements at offset %zu exceed bufferView %d (%lu bytes)", what,
                      count, byte_offset, bv_index, (unsigned long)bvl);
    }
    *base = buf.data() + bvo + byte_offset;
    *stride = (size_t)st;
    return LTC_OK;
}

// Read an accessor into doubles (count x comps), applying sparse substitution. `want` = expected comps
// (reads min(comps, want) and zero-fills).
ltc_status read_accessor(const tinygltf::Model &m, int index, int want, uint32_t max_count,
                         std::vector<double> *out, size_t *count_out, const char *what, ltc_error *err)
{
    if (index < 0 || (size_t)index >= m.accessors.size())
        GLTF_FAIL(LTC_ERR_FORMAT, "gltf: %s: accessor %d out of range (%zu accessors)", what, index,
                  m.accessors.size());
    const tinygltf::Accessor &a = m.accessors[index];
    int comps = type_comps(a.type);
    size_t cs = comp_size(a.componentType);
    if (!comps || !cs)
        GLTF_FAIL(LTC_ERR_FORMAT, "gltf: %s: accessor %d has type %d / componentType %d", what, index, a.type,
                  a.componentType);
    if (a.count > max_count)
        GLTF_FAIL(LTC_ERR_LIMIT, "gltf: %s: accessor %d count %zu exceeds the limit %u", what, index, a.count,
                  max_count);
    size_t n = a.count;
    out->assign(n * (size_t)want, 0.0);
    int take = comps < want ? comps : want;
    if (a.bufferView >= 0) {
        const unsigned char *base;
        size_t stride;
        ltc_status s = view_bytes(m, a.bufferView, a.byteOffset, n, cs * comps, &base, &stride, what, err);
        if (s != LTC_OK)
            return s;
        for (size_t i = 0; i < n; i++)
            for (int k = 0; k < take; k++)
                (*out)[i * want + k] = read_comp(base + i * stride + k * cs, a.componentType, a.normalized);
    }
    if (a.sparse.isSparse) {
        size_t sn = (size_t)a.sparse.count;
        if (a.sparse.count < 0 || sn > n)
            GLTF_FAIL(LTC_ERR_FORMAT, "gltf: %s: sparse count %d for %zu elements", what, a.sparse.count, n);
        int ict = a.sparse.indices.componentType;
        size_t ics = comp_size(ict);
        if (ict != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && ict != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
            ict != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
            GLTF_FAIL(LTC_ERR_FORMAT, "gltf: %s: sparse index componentType %d", what, ict);
        const unsigned char *ib, *vb;
        size_t istride, vstride;
        ltc_status s = view_bytes(m, a.sparse.indices.bufferView, a.sparse.indices.byteOffset, sn, ics, &ib,
                                  &istride, what, err);
        if (s == LTC_OK)
            s = view_bytes(m, a.sparse.values.bufferView, a.sparse.values.byteOffset, sn, cs * comps, &vb,
                           &vstride, what, err);
        if (s != LTC_OK)
            return s;
        for (size_t i = 0; i < sn; i++) {
            uint64_t t = (uint64_t)read_comp(ib + i * ics, ict, false);
            if (t >= n)
                GLTF_FAIL(LTC_ERR_FORMAT, "gltf: %s: sparse index %lu >= count %zu", what, (unsigned long)t, n);
            for (int k = 0; k < take; k++)
                (*out)[t * want + k] = read_comp(vb + i * cs * comps + k * cs, a.componentType, a.normalized);
        }
    }
    for (double v : *out)
        if (!std::isfinite(v))
            GLTF_FAIL(LTC_ERR_NOT_FINITE, "gltf: %s: accessor %d holds a NaN or infinity", what, index);
    *count_out = n;
    return LTC_OK;
}

ltc_status read_indices(const tinygltf::Model &m, int index, uint32_t max_count, std::vector<uint32_t> *out,
                        const char *what, ltc_error *err)
{
    if (index < 0 || (size_t)index >= m.accessors.size())
        GLTF_FAIL(LTC_ERR_FORMAT, "gltf: %s: indices accessor %d out of range", what, index);
    const tinygltf::Accessor &a = m.accessors[index];
    if (a.type != TINYGLTF_TYPE_SCALAR ||
        (a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
         a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
         a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT))
        GLTF_FAIL(LTC_ERR_FORMAT, "gltf: %s: indices accessor %d is not an unsigned scalar", what, index);
    std::vector<double> tmp;
    size_t n = 0;
    ltc_status s = read_accessor(m, index, 1, max_count, &tmp, &n, what, err);
    if (s != LTC_OK)
        return s;
    out->resize(n);
    for (size_t i = 0; i < n; i++)
        (*out)[i] = (uint32_t)tmp[i];
    return LTC_OK;
}

// One primitive, ready to be transformed: local positions / normals / uvs and triangle indices.
struct Prim {
    std::vector<double> pos, nor, uv;
    std::vector<double> col, rough, metal; // COLOR_0 as RGBA; _ROUGHNESS, _METALLIC (empty: absent, read as 1)
    std::vector<uint32_t> tri;
    size_t nverts = 0;
    bool has_n = false, has_uv = false, has_col = false, has_rm = false, draco = false;
    int material = -1;
    std::string draco_unread; // vertex-material attributes inside the Draco buffer (not decoded)
};

int find_attr(const tinygltf::Primitive &p, const char *name)
{
    auto it = p.attributes.find(name);
    return it == p.attributes.end() ? -1 : it->second;
}

const char *type_name(int t)
{
    switch (t) {
    case TINYGLTF_TYPE_SCALAR: return "SCALAR";
    case TINYGLTF_TYPE_VEC2: return "VEC2";
    case TINYGLTF_TYPE_VEC3: return "VEC3";
    case TINYGLTF_TYPE_VEC4: return "VEC4";
    case TINYGLTF_TYPE_MAT2: return "MAT2";
    case TINYGLTF_TYPE_MAT3: return "MAT3";
    case TINYGLTF_TYPE_MAT4: return "MAT4";
    default: return "of an unknown type";
    }
}

// The glTF attribute semantics fix the accessor type: POSITION and NORMAL are VEC3, TEXCOORD_n VEC2 (a VEC2
// NORMAL used to be read as (x, y, 0)). The index itself is checked by read_accessor.
ltc_status check_attr_type(const tinygltf::Model &m, int index, int type, const char *attr, const char *what,
                           ltc_error *err)
{
    if (index >= 0 && (size_t)index < m.accessors.size() && m.accessors[index].type != type)
        GLTF_FAIL(LTC_ERR_FORMAT, "gltf: %s: %s accessor %d is %s, glTF requires %s", what, attr, index,
                  type_name(m.accessors[index].type), type_name(type));
    return LTC_OK;
}

const char *mode_name(int mode)
{
    static const char *const n[] = {"POINTS", "LINES", "LINE_LOOP", "LINE_STRIP", "TRIANGLES", "TRIANGLE_STRIP",
                                    "TRIANGLE_FAN"};
    return mode >= 0 && mode <= 6 ? n[mode] : "unknown";
}

ltc_status decode_draco_prim(const tinygltf::Model &m, const tinygltf::Primitive &p, const tinygltf::Value &ext,
                             int draco_indices, const ltc_load_limits &lim, ltc_arena *scratch, Prim *out,
                             const char *what, ltc_error *err)
{
    if (!ext.IsObject() || !ext.Has("bufferView") || !ext.Get("bufferView").IsInt() || !ext.Has("attributes") ||
        !ext.Get("attributes").IsObject())
        GLTF_FAIL(LTC_ERR_FORMAT, "gltf: %s: malformed KHR_draco_mesh_compression object", what);
    int bv = ext.Get("bufferView").Get<int>();
    const tinygltf::Value &attrs = ext.Get("attributes");
    auto id_of = [&](const char *name) -> int32_t {
        if (!attrs.Has(name) || !attrs.Get(name).IsInt())
            return -1;
        int v = attrs.Get(name).Get<int>();
        return v < 0 ? -2 : v;
    };
    ltc_draco_request req = {id_of("POSITION"), id_of("NORMAL"), id_of("TEXCOORD_0"), 0};
    if (req.position_id < 0 || req.normal_id == -2 || req.texcoord_id == -2)
        GLTF_FAIL(LTC_ERR_FORMAT, "gltf: %s: Draco attribute map lacks POSITION or has a negative id", what);
    if (bv < 0 || (size_t)bv >= m.bufferViews.size())
        GLTF_FAIL(LTC_ERR_FORMAT, "gltf: %s: Draco bufferView %d out of range", what, bv);
    const unsigned char *bytes;
    size_t stride;
    size_t len = m.bufferViews[bv].byteLength;
    ltc_status s = view_bytes(m, bv, 0, len ? 1 : 0, len, &bytes, &stride, what, err);
    if (s != LTC_OK)
        return s;
    if (len == 0)
        GLTF_FAIL(LTC_ERR_FORMAT, "gltf: %s: empty Draco bufferView", what);
    ltc_arena_mark mark = ltc_arena_save(scratch);
    ltc_draco_result r;
    s = ltc_draco_decode(bytes, len, &req, &lim, scratch, &r, err);
    if (s != LTC_OK) {
        ltc_arena_rewind(scratch, mark);
        return s;
    }
    if (r.point_cloud) {
        ltc_arena_rewind(scratch, mark);
        GLTF_FAIL(LTC_ERR_FORMAT, "gltf: %s: Draco buffer holds a point cloud", what);
    }
    out->nverts = r.point_count;
    out->pos.assign(r.positions, r.positions + 3 * (size_t)r.point_count);
    if (r.normals) {
        out->nor.assign(r.normals, r.normals + 3 * (size_t)r.point_count);
        out->has_n = true;
    }
    if (r.uvs) {
        out->uv.assign(r.uvs, r.uvs + 2 * (size_t)r.point_count);
        out->has_uv = true;
    }
    out->tri.assign(r.indices, r.indices + r.index_count);
    ltc_arena_rewind(scratch, mark);
    out->draco = true;
    // consistency with the accessors (the spec requires equal counts)
    int pa = find_attr(p, "POSITION");
    if (pa >= 0 && (size_t)pa < m.accessors.size() && m.accessors[pa].count != out->nverts)
        GLTF_FAIL(LTC_ERR_FORMAT, "gltf: %s: Draco decoded %zu points, POSITION accessor says %zu", what,
                  out->nverts, m.accessors[pa].count);
    if (draco_indices >= 0 && (size_t)draco_indices < m.accessors.size() &&
        m.accessors[draco_indices].count != out->tri.size())
        GLTF_FAIL(LTC_ERR_FORMAT, "gltf: %s: Draco decoded %zu indices, indices accessor says %zu", what,
                  out->tri.size(), m.accessors[draco_indices].count);
    return LTC_OK;
}

// The per-vertex material of a primitive: COLOR_0 (VEC3 or VEC4; FLOAT, or normalised UNSIGNED_BYTE /
// UNSIGNED_SHORT, as glTF allows; VEC3 gets alpha 1) and ltcir's _ROUGHNESS / _METALLIC (SCALAR FLOAT, either
// may come alone). Each must have POSITION's count. Attributes that a Draco primitive keeps in its compressed
// buffer are not decoded (their accessors hold no data): they are named in out->draco_unread and read as 1.
ltc_status load_vertex_material(const tinygltf::Model &m, const tinygltf::Primitive &p, const tinygltf::Value *draco,
                                const ltc_load_limits &lim, Prim *out, const char *what, ltc_error *err)
{
    auto in_draco = [&](const char *name) {
        return draco && draco->IsObject() && draco->Has("attributes") && draco->Get("attributes").IsObject() &&
               draco->Get("attributes").Has(name);
    };
    // present with any index (a negative one is out of range, not absent)
    auto index_of = [&](const char *name, bool *present) {
        auto it = p.attributes.find(name);
        *present = it != p.attributes.end();
        return *present ? it->second : -1;
    };
    size_t cnt = 0;
    bool present = false;
    int ca = index_of("COLOR_0", &present);
    if (present && in_draco("COLOR_0")) {
        out->draco_unread += out->draco_unread.empty() ? "COLOR_0" : ", COLOR_0";
    } else if (present) {
        if (ca < 0 || (size_t)ca >= m.accessors.size())
            GLTF_FAIL(LTC_ERR_FORMAT, "gltf: %s: COLOR_0 accessor %d out of range (%zu accessors)", what, ca,
                      m.accessors.size());
        const tinygltf::Accessor &a = m.accessors[ca];
        if (a.type != TINYGLTF_TYPE_VEC3 && a.type != TINYGLTF_TYPE_VEC4)
            GLTF_FAIL(LTC_ERR_FORMAT, "gltf: %s: COLOR_0 accessor %d is %s, glTF requires VEC3 or VEC4", what, ca,
                      type_name(a.type));
        if (a.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT &&
            !((a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
               a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) && a.normalized))
            GLTF_FAIL(LTC_ERR_FORMAT, "gltf: %s: COLOR_0 accessor %d has componentType %d%s, glTF requires FLOAT or "
                      "normalized UNSIGNED_BYTE / UNSIGNED_SHORT", what, ca, a.componentType,
                      a.normalized ? " (normalized)" : "");
        std::string w = std::string(what) + ": COLOR_0";
        ltc_status s = read_accessor(m, ca, 4, lim.max_vertices, &out->col, &cnt, w.c_str(), err);
        if (s != LTC_OK)
            return s;
        if (cnt != out->nverts)
            GLTF_FAIL(LTC_ERR_FORMAT, "gltf: %s: COLOR_0 count %zu != POSITION count %zu", what, cnt, out->nverts);
        if (a.type == TINYGLTF_TYPE_VEC3)
            for (size_t v = 0; v < cnt; v++)
                out->col[4 * v + 3] = 1.0;
        out->has_col = true;
    }
    static const char *const names[2] = {"_ROUGHNESS", "_METALLIC"};
    std::vector<double> *dst[2] = {&out->rough, &out->metal};
    for (int k = 0; k < 2; k++) {
        int ia = index_of(names[k], &present);
        if (!present)
            continue;
        if (in_draco(names[k])) {
            out->draco_unread += out->draco_unread.empty() ? names[k] : std::string(", ") + names[k];
            continue;
        }
        if (ia < 0 || (size_t)ia >= m.accessors.size())
            GLTF_FAIL(LTC_ERR_FORMAT, "gltf: %s: %s accessor %d out of range (%zu accessors)", what, names[k], ia,
                      m.accessors.size());
        const tinygltf::Accessor &a = m.accessors[ia];
        if (a.type != TINYGLTF_TYPE_SCALAR || a.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT)
            GLTF_FAIL(LTC_ERR_FORMAT, "gltf: %s: %s accessor %d is %s of componentType %d, ltcir requires SCALAR "
                      "FLOAT (5126)", what, names[k], ia, type_name(a.type), a.componentType);
        std::string w = std::string(what) + ": " + names[k];
        ltc_status s = read_accessor(m, ia, 1, lim.max_vertices, dst[k], &cnt, w.c_str(), err);
        if (s != LTC_OK)
            return s;
        if (cnt != out->nverts)
            GLTF_FAIL(LTC_ERR_FORMAT, "gltf: %s: %s count %zu != POSITION count %zu", what, names[k], cnt,
                      out->nverts);
        out->has_rm = true;
    }
    return LTC_OK;
}

ltc_status load_prim(const tinygltf::Model &m, const tinygltf::Primitive &p, int draco_indices,
                     const ltc_load_limits &lim, ltc_arena *scratch, Prim *out, bool *skipped, const char *what,
                     ltc_error *err)
{
    *skipped = false;
    int mode = p.mode < 0 ? TINYGLTF_MODE_TRIANGLES : p.mode;
    if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP && mode != TINYGLTF_MODE_TRIANGLE_FAN) {
        if (mode < 0 || mode > 6)
            GLTF_FAIL(LTC_ERR_FORMAT, "gltf: %s: primitive mode %d", what, mode);
        *skipped = true;
        return LTC_OK;
    }
    if (p.material < -1 || (p.material >= 0 && (size_t)p.material >= m.materials.size()))
        GLTF_FAIL(LTC_ERR_FORMAT, "gltf: %s: material %d out of range", what, p.material);
    out->material = p.material;
    std::vector<uint32_t> raw;
    auto dr = p.extensions.find("KHR_draco_mesh_compression");
    if (dr != p.extensions.end()) {
        ltc_status s = decode_draco_prim(m, p, dr->second, draco_indices, lim, scratch, out, what, err);
        if (s != LTC_OK)
            return s;
        raw.swap(out->tri);
    } else {
        int pa = find_attr(p, "POSITION");
        if (pa < 0)
            GLTF_FAIL(LTC_ERR_FORMAT, "gltf: %s: primitive without POSITION", what);
        size_t n = 0;
        ltc_status s = check_attr_type(m, pa, TINYGLTF_TYPE_VEC3, "POSITION", what, err);
        if (s == LTC_OK)
            s = read_accessor(m, pa, 3, lim.max_vertices, &out->pos, &n, what, err);
        if (s != LTC_OK)
            return s;
        out->nverts = n;
        if (p.indices >= 0) {
            s = read_indices(m, p.indices, lim.max_indices, &raw, what, err);
            if (s != LTC_OK)
                return s;
        } else {
            if (n > lim.max_indices)
                GLTF_FAIL(LTC_ERR_LIMIT, "gltf: %s: %zu implicit indices exceed the limit", what, n);
            raw.resize(n);
            for (size_t i = 0; i < n; i++)
                raw[i] = (uint32_t)i;
        }
    }
    // attributes not decoded by Draco come from their accessors
    int na = find_attr(p, "NORMAL"), ta = find_attr(p, "TEXCOORD_0");
    size_t cnt = 0;
    if (!out->has_n && na >= 0) {
        ltc_status s = check_attr_type(m, na, TINYGLTF_TYPE_VEC3, "NORMAL", what, err);
        if (s == LTC_OK)
            s = read_accessor(m, na, 3, lim.max_vertices, &out->nor, &cnt, what, err);
        if (s != LTC_OK)
            return s;
        if (cnt != out->nverts)
            GLTF_FAIL(LTC_ERR_FORMAT, "gltf: %s: NORMAL count %zu != POSITION count %zu", what, cnt, out->nverts);
        out->has_n = true;
    }
    if (!out->has_uv && ta >= 0) {
        ltc_status s = check_attr_type(m, ta, TINYGLTF_TYPE_VEC2, "TEXCOORD_0", what, err);
        if (s == LTC_OK)
            s = read_accessor(m, ta, 2, lim.max_vertices, &out->uv, &cnt, what, err);
        if (s != LTC_OK)
            return s;
        if (cnt != out->nverts)
            GLTF_FAIL(LTC_ERR_FORMAT, "gltf: %s: TEXCOORD_0 count %zu != POSITION count %zu", what, cnt,
                      out->nverts);
        out->has_uv = true;
    }
    ltc_status s = load_vertex_material(m, p, dr != p.extensions.end() ? &dr->second : nullptr, lim, out, what, err);
    if (s != LTC_OK)
        return s;
    for (uint32_t v : raw)
        if (v >= out->nverts)
            GLTF_FAIL(LTC_ERR_FORMAT, "gltf: %s: index %u out of range (%zu vertices)", what, v, out->nverts);
    out->tri.clear();
    if (mode == TINYGLTF_MODE_TRIANGLES) {
        if (raw.size() % 3)
            GLTF_FAIL(LTC_ERR_FORMAT, "gltf: %s: %zu indices is not a multiple of 3", what, raw.size());
        out->tri.swap(raw);
    } else {
        for (size_t i = 2; i < raw.size(); i++) {
            uint32_t a, b, c;
            if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
                a = raw[i - 2];
                b = (i % 2) ? raw[i] : raw[i - 1];
                c = (i % 2) ? raw[i - 1] : raw[i];
            } else {
                a = raw[0];
                b = raw[i - 1];
                c = raw[i];
            }
            out->tri.push_back(a);
            out->tri.push_back(b);
            out->tri.push_back(c);
        }
    }
    return LTC_OK;
}

struct Instance {
    int mesh;
    Mat4 world;
};

// The upper 3x3 of a transform is singular (or numerically so): its determinant is 0 relative to the product
// of its column lengths (scale-free: a tiny but regular scale is fine, an all-zero matrix or a zero scale or
// coplanar columns are not).
bool singular(const Mat4 &t)
{
    const double *c0 = t.m, *c1 = t.m + 4, *c2 = t.m + 8;
    double det = c0[0] * (c1[1] * c2[2] - c1[2] * c2[1]) - c1[0] * (c0[1] * c2[2] - c0[2] * c2[1]) +
                 c2[0] * (c0[1] * c1[2] - c0[2] * c1[1]);
    double l0 = std::sqrt(c0[0] * c0[0] + c0[1] * c0[1] + c0[2] * c0[2]);
    double l1 = std::sqrt(c1[0] * c1[0] + c1[1] * c1[1] + c1[2] * c1[2]);
    double l2 = std::sqrt(c2[0] * c2[0] + c2[1] * c2[1] + c2[2] * c2[2]);
    double vol = l0 * l1 * l2;
    return !(vol > 0) || !(std::fabs(det) > 1e-12 * vol);
}

ltc_status collect_instances(const tinygltf::Model &m, const ltc_load_limits &lim, std::vector<Instance> *out,
                             ltc_error *err)
{
    if (m.nodes.size() > lim.max_nodes)
        GLTF_FAIL(LTC_ERR_LIMIT, "gltf: %zu nodes exceed the limit %u", m.nodes.size(), lim.max_nodes);
    std::vector<int> roots;
    if (!m.scenes.empty()) {
        int sc = m.defaultScene >= 0 ? m.defaultScene : 0;
        if ((size_t)sc >= m.scenes.size())
            GLTF_FAIL(LTC_ERR_FORMAT, "gltf: default scene %d out of range", sc);
        roots = m.scenes[sc].nodes;
    } else if (!m.nodes.empty()) {
        std::vector<char> is_child(m.nodes.size(), 0);
        for (const auto &n : m.nodes)
            for (int c : n.children)
                if (c >= 0 && (size_t)c < m.nodes.size())
                    is_child[c] = 1;
        for (size_t i = 0; i < m.nodes.size(); i++)
            if (!is_child[i])
                roots.push_back((int)i);
    } else {
        for (size_t i = 0; i < m.meshes.size(); i++)
            out->push_back(Instance{(int)i, identity()});
        return LTC_OK;
    }
    std::vector<char> seen(m.nodes.size(), 0);
    std::vector<std::pair<int, Mat4>> stack;
    for (int r : roots)
        stack.push_back({r, identity()});
    while (!stack.empty()) {
        std::pair<int, Mat4> top = stack.back();
        stack.pop_back();
        int ni = top.first;
        if (ni < 0 || (size_t)ni >= m.nodes.size())
            GLTF_FAIL(LTC_ERR_FORMAT, "gltf: node %d out of range", ni);
        if (seen[ni])
            GLTF_FAIL(LTC_ERR_FORMAT, "gltf: node %d reached twice (the node hierarchy is not a tree)", ni);
        seen[ni] = 1;
        const tinygltf::Node &n = m.nodes[ni];
        Mat4 local;
        if (!node_local(n, &local))
            GLTF_FAIL(LTC_ERR_FORMAT, "gltf: node %d has a non-finite or degenerate transform", ni);
        if (singular(local))
            GLTF_FAIL(LTC_ERR_DEGENERATE, "gltf: node %d has a singular %s (its geometry would collapse and its "
                      "normals cannot be transformed)", ni, n.matrix.size() == 16 ? "matrix" : "scale");
        Mat4 world = mul(top.second, local);
        if (n.mesh >= 0) {
            if ((size_t)n.mesh >= m.meshes.size())
                GLTF_FAIL(LTC_ERR_FORMAT, "gltf: node %d mesh %d out of range", ni, n.mesh);
            out->push_back(Instance{n.mesh, world});
        } else if (n.mesh < -1) {
            GLTF_FAIL(LTC_ERR_FORMAT, "gltf: node %d mesh %d", ni, n.mesh);
        }
        for (int c : n.children)
            stack.push_back({c, world});
        if (stack.size() > lim.max_nodes)
            GLTF_FAIL(LTC_ERR_LIMIT, "gltf: node hierarchy exceeds %u nodes", lim.max_nodes);
    }
    return LTC_OK;
}

ltc_texture_ref tex_ref(const tinygltf::Model &m, int texture, int texcoord, bool *bad)
{
    ltc_texture_ref r;
    r.image = -1;
    r.texcoord = texcoord > 0 ? (uint32_t)texcoord : 0u;
    r.wrap_s = r.wrap_t = LTC_WRAP_REPEAT;
    if (texture < 0)
        return r;
    if ((size_t)texture >= m.textures.size()) {
        *bad = true;
        return r;
    }
    int src = m.textures[texture].source;
    if (src < -1 || (src >= 0 && (size_t)src >= m.images.size())) {
        *bad = true;
        return r;
    }
    r.image = src;
    int smp = m.textures[texture].sampler;
    if (smp >= 0 && (size_t)smp < m.samplers.size()) {
        r.wrap_s = (uint32_t)m.samplers[smp].wrapS;
        r.wrap_t = (uint32_t)m.samplers[smp].wrapT;
    } else if (smp >= 0) {
        *bad = true;
    }
    return r;
}

float clamp01(double v)
{
    return std::isfinite(v) ? (float)(v < 0 ? 0 : v > 1 ? 1 : v) : 0.0f;
}

ltc_status load_model(const unsigned char *data, size_t size, const ltc_io *io, const ltc_load_options *opt,
                      ltc_arena *arena, ltc_mesh *mesh, int *used_draco, ltc_error *err)
{
    ltc_load_limits lim;
    ltc_load_limits_resolve(opt ? &opt->limits : nullptr, &lim);
    const char *name = io && io->name ? io->name : "gltf";
    if ((uint64_t)size > lim.max_file_bytes)
        GLTF_FAIL(LTC_ERR_LIMIT, "%s: %zu bytes exceed the file limit", name, size);
    if (size > 0xffffffffu)
        GLTF_FAIL(LTC_ERR_LIMIT, "%s: larger than 4 GiB", name);
    bool glb = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
    size_t jo = 0, jl = size;
    ltc_status s;
    if (glb) {
        s = check_glb(data, size, &jo, &jl, err);
        if (s != LTC_OK)
            return s;
    }
    s = check_json_depth(data + jo, jl, err);
    if (s != LTC_OK)
        return s;

    DracoIndices draco;
    std::string edited, rebuilt;
    bool changed = false;
    s = strip_draco_indices(data + jo, jl, &draco, &edited, &changed, err);
    if (s != LTC_OK)
        return s;
    if (changed) {
        if (!glb) {
            data = reinterpret_cast<const unsigned char *>(edited.data());
            size = edited.size();
        } else {
            while (edited.size() % 4)
                edited.push_back(' ');
            size_t rest = 20 + jl; // what followed the JSON chunk (BIN chunk etc.), up to the header length
            size_t total = rd32(data + 8);
            size_t tail = total > rest ? total - rest : 0;
            rebuilt.resize(20 + edited.size() + tail);
            unsigned char *o = reinterpret_cast<unsigned char *>(&rebuilt[0]);
            std::memcpy(o, data, 12);
            uint32_t newlen = (uint32_t)rebuilt.size(), jlen = (uint32_t)edited.size();
            for (int k = 0; k < 4; k++) {
                o[8 + k] = (unsigned char)(newlen >> (8 * k));
                o[12 + k] = (unsigned char)(jlen >> (8 * k));
            }
            std::memcpy(o + 16, data + 16, 4);
            std::memcpy(o + 20, edited.data(), edited.size());
            if (tail)
                std::memcpy(o + 20 + edited.size(), data + rest, tail);
            data = o;
            size = rebuilt.size();
        }
    }
    tinygltf::TinyGLTF loader;
    FsCtx fsctx{io, lim.max_file_bytes, std::string(), 0};
    tinygltf::FsCallbacks fs = {fs_exists, fs_expand, fs_read, fs_write, &fsctx};
    loader.SetFsCallbacks(fs);
    tinygltf::Model model;
    loader.SetImageLoader(keep_image, &model);
    std::string terr, twarn;
    bool ok = glb ? loader.LoadBinaryFromMemory(&model, &terr, &twarn, data, (unsigned)size, "")
                  : loader.LoadASCIIFromString(&model, &terr, &twarn, reinterpret_cast<const char *>(data),
                                               (unsigned)size, "");
    if (!ok) {
        std::string e = !fsctx.last_error.empty() ? fsctx.last_error : terr;
        while (!e.empty() && (e.back() == '\n' || e.back() == '\r'))
            e.pop_back();
        for (char &c : e)
            if (c == '\n')
                c = ';';
        GLTF_FAIL(LTC_ERR_FORMAT, "%s: %s", name, e.empty() ? "tinygltf could not parse the file" : e.c_str());
    }
    for (const std::string &r : model.extensionsRequired)
        if (r != "KHR_draco_mesh_compression" && r != "KHR_mesh_quantization" && r != "KHR_materials_emissive_strength" &&
            r != "KHR_texture_transform")
            GLTF_FAIL(LTC_ERR_UNSUPPORTED, "%s: required extension %s is not supported", name, r.c_str());
    if (model.materials.size() > lim.max_materials)
        GLTF_FAIL(LTC_ERR_LIMIT, "%s: %zu materials exceed the limit %u", name, model.materials.size(),
                  lim.max_materials);
    if (model.images.size() > lim.max_textures)
        GLTF_FAIL(LTC_ERR_LIMIT, "%s: %zu images exceed the limit %u", name, model.images.size(), lim.max_textures);

    std::vector<Instance> inst;
    s = collect_instances(model, lim, &inst, err);
    if (s != LTC_OK)
        return s;
    // decode each referenced mesh's primitives once (scratch arena for Draco: the end of the caller's arena)
    std::vector<std::vector<Prim>> meshes(model.meshes.size());
    std::vector<char> loaded(model.meshes.size(), 0);
    uint64_t total_v = 0, total_i = 0, total_p = 0;
    bool any_n = false, any_uv = false, any_col = false, any_rm = false;
    int draco_used = 0;
    unsigned dropped = 0;
    char what[96];
    for (const Instance &in : inst) {
        if (!loaded[in.mesh]) {
            loaded[in.mesh] = 1;
            const tinygltf::Mesh &tm = model.meshes[in.mesh];
            if (tm.primitives.size() > lim.max_primitives)
                GLTF_FAIL(LTC_ERR_LIMIT, "%s: mesh %d has %zu primitives (limit %u)", name, in.mesh,
                          tm.primitives.size(), lim.max_primitives);
            if (tm.primitives.empty()) // required, at least one (tinygltf 2.7 passes a non-array as none)
                GLTF_FAIL(LTC_ERR_FORMAT, "%s: mesh %d has no primitives (glTF requires a non-empty primitives array)",
                          name, in.mesh);
            for (size_t pi = 0; pi < tm.primitives.size(); pi++) {
                Prim p;
                bool skipped = false;
                ltc_format(what, sizeof what, "mesh %d primitive %zu", in.mesh, pi);
                auto di = draco.indices.find({(size_t)in.mesh, pi});
                s = load_prim(model, tm.primitives[pi], di == draco.indices.end() ? -1 : di->second, lim, arena,
                              &p, &skipped, what, err);
                if (s != LTC_OK)
                    return s;
                if (skipped) {
                    int mode = tm.primitives[pi].mode;
                    dropped++;
                    ltc_load_warn(opt, "%s: %s: %s primitive dropped (only triangles are loaded)", name, what,
                                  mode_name(mode));
                } else {
                    if (!p.draco_unread.empty())
                        ltc_load_warn(opt, "%s: %s: %s inside the Draco buffer not read (the per-vertex material "
                                      "of Draco primitives is not decoded; read as 1)", name, what,
                                      p.draco_unread.c_str());
                    meshes[in.mesh].push_back(std::move(p));
                }
            }
        }
        for (const Prim &p : meshes[in.mesh]) {
            total_v += p.nverts;
            total_i += p.tri.size();
            total_p++;
            any_n |= p.has_n;
            any_uv |= p.has_uv;
            any_col |= p.has_col;
            any_rm |= p.has_rm;
            draco_used |= p.draco;
        }
        if (total_v > lim.max_vertices || total_i > lim.max_indices || total_p > lim.max_primitives)
            GLTF_FAIL(LTC_ERR_LIMIT, "%s: flattened scene exceeds the limits (%lu vertices, %lu indices, %lu primitives)",
                      name, (unsigned long)total_v, (unsigned long)total_i, (unsigned long)total_p);
    }
    s = ltc_mesh_alloc(mesh, arena, (uint32_t)total_v, (uint32_t)total_i, (uint32_t)total_p,
                       (uint32_t)model.materials.size(), (uint32_t)model.images.size(), any_n, any_uv, err);
    if (s != LTC_OK)
        return s;
    // the per-vertex material, 1 where a primitive does not have it
    float **vm[2] = {&mesh->colors, &mesh->roughness_metallic};
    const bool any_vm[2] = {any_col, any_rm};
    const size_t vm_comps[2] = {4, 2};
    for (int k = 0; k < 2; k++) {
        if (!any_vm[k])
            continue;
        void *q = nullptr;
        s = ltc_arena_alloc_array(arena, (size_t)total_v, vm_comps[k] * sizeof(float), 0, &q);
        if (s != LTC_OK)
            GLTF_FAIL(s, "%s: vertex %s (%lu vertices) do not fit the arena", name,
                      k ? "roughness / metallic" : "colours", (unsigned long)total_v);
        *vm[k] = static_cast<float *>(q);
        for (size_t i = 0; i < vm_comps[k] * (size_t)total_v; i++)
            (*vm[k])[i] = 1.0f;
    }
    // materials
    for (size_t i = 0; i < model.materials.size(); i++) {
        const tinygltf::Material &tm = model.materials[i];
        ltc_material &mm = mesh->materials[i];
        bool bad = false;
        size_t nl = tm.name.size() < LTC_MESH_NAME_MAX - 1 ? tm.name.size() : LTC_MESH_NAME_MAX - 1;
        std::memcpy(mm.name, tm.name.data(), nl);
        mm.name[nl] = 0;
        const auto &pbr = tm.pbrMetallicRoughness;
        for (int k = 0; k < 4; k++)
            mm.base_color[k] = pbr.baseColorFactor.size() == 4 ? clamp01(pbr.baseColorFactor[k]) : 1.0f;
        mm.metallic = clamp01(pbr.metallicFactor);
        mm.roughness = clamp01(pbr.roughnessFactor);
        for (int k = 0; k < 3; k++)
            mm.emissive[k] = tm.emissiveFactor.size() == 3 && std::isfinite(tm.emissiveFactor[k])
                                 ? (float)tm.emissiveFactor[k] : 0.0f;
        mm.normal_scale = std::isfinite(tm.normalTexture.scale) ? (float)tm.normalTexture.scale : 1.0f;
        mm.alpha_cutoff = std::isfinite(tm.alphaCutoff) ? (float)tm.alphaCutoff : 0.5f;
        mm.alpha_mode = tm.alphaMode == "MASK" ? LTC_ALPHA_MASK : tm.alphaMode == "BLEND" ? LTC_ALPHA_BLEND
                                                                                          : LTC_ALPHA_OPAQUE;
        mm.double_sided = tm.doubleSided ? 1u : 0u;
        mm.base_color_texture = tex_ref(model, pbr.baseColorTexture.index, pbr.baseColorTexture.texCoord, &bad);
        mm.metallic_roughness_texture =
            tex_ref(model, pbr.metallicRoughnessTexture.index, pbr.metallicRoughnessTexture.texCoord, &bad);
        mm.normal_texture = tex_ref(model, tm.normalTexture.index, tm.normalTexture.texCoord, &bad);
        mm.occlusion_texture = tex_ref(model, tm.occlusionTexture.index, tm.occlusionTexture.texCoord, &bad);
        mm.emissive_texture = tex_ref(model, tm.emissiveTexture.index, tm.emissiveTexture.texCoord, &bad);
        if (bad)
            GLTF_FAIL(LTC_ERR_FORMAT, "%s: material %zu references a missing texture or image", name, i);
    }
    // textures (images)
    for (size_t i = 0; i < model.images.size(); i++) {
        const tinygltf::Image &im = model.images[i];
        ltc_image *t = &mesh->textures[i];
        std::memset(t, 0, sizeof *t);
        if ((opt && (opt->flags & LTC_LOAD_SKIP_TEXTURES)) || im.image.size() < 8)
            continue;
        static const unsigned char png_magic[8] = {0x89, 'P', 'N', 'G', 0x0d, 0x0a, 0x1a, 0x0a};
        const bool png = std::memcmp(im.image.data(), png_magic, 8) == 0;
        const bool jpeg = im.image[0] == 0xff && im.image[1] == 0xd8 && im.image[2] == 0xff;
        if (!png && !jpeg)
            continue; // other image types: kept as references only
        ltc_load_options o;
        std::memset(&o, 0, sizeof o);
        o.limits = lim;
        ltc_error e2;
        ltc_error_clear(&e2);
        if (png)
            s = ltc_png_load_memory(im.image.data(), im.image.size(), LTC_PNG_CODE_VALUES, &o, arena, t, &e2);
        else
            s = ltc_jpeg_load_memory(im.image.data(), im.image.size(), LTC_LDR_CODE_VALUES, &o, arena, t, NULL, &e2);
        if (s != LTC_OK)
            GLTF_FAIL(s, "%s: image %zu: %s", name, i, e2.message);
        if (im.name.empty() && false)
            continue;
    }
    // flatten
    uint32_t v0 = 0, i0 = 0, pidx = 0;
    for (const Instance &in : inst) {
        const double *M = in.world.m;
        // normal matrix: inverse transpose of the upper 3x3 (cofactor matrix; sign fixes orientation)
        double a = M[0], b = M[4], c = M[8], d = M[1], e = M[5], f = M[9], g = M[2], h = M[6], k = M[10];
        double C[9] = {e * k - f * h, -(d * k - f * g), d * h - e * g, -(b * k - c * h), a * k - c * g,
                       -(a * h - b * g), b * f - c * e, -(a * f - c * d), a * e - b * d};
        double det = a * C[0] + b * C[1] + c * C[2];
        for (const Prim &p : meshes[in.mesh]) {
            ltc_primitive &lp = mesh->primitives[pidx++];
            lp.first_vertex = v0;
            lp.vertex_count = (uint32_t)p.nverts;
            lp.first_index = i0;
            lp.index_count = (uint32_t)p.tri.size();
            lp.material = p.material;
            lp.has_normals = p.has_n;
            lp.has_uvs = p.has_uv;
            lp.has_colors = p.has_col;
            lp.has_roughness_metallic = p.has_rm;
            lp.draco = p.draco;
            for (size_t v = 0; v < p.nverts; v++) {
                double x = p.pos[3 * v], y = p.pos[3 * v + 1], z = p.pos[3 * v + 2];
                float gl[3], w[3];
                for (int r = 0; r < 3; r++)
                    gl[r] = (float)(M[r] * x + M[4 + r] * y + M[8 + r] * z + M[12 + r]);
                ltc_gltf_to_world(gl, w);
                for (int r = 0; r < 3; r++) {
                    if (!std::isfinite(w[r]))
                        GLTF_FAIL(LTC_ERR_NOT_FINITE, "%s: transformed vertex is not finite", name);
                    mesh->positions[3 * (size_t)(v0 + v) + r] = w[r];
                }
                if (mesh->normals && p.has_n) {
                    double nx = p.nor[3 * v], ny = p.nor[3 * v + 1], nz = p.nor[3 * v + 2], o[3];
                    // rows of the cofactor matrix C (C[r*3+c] = cof(r, c)) applied as (M^-T) * n * det
                    for (int r = 0; r < 3; r++)
                        o[r] = C[r * 3 + 0] * nx + C[r * 3 + 1] * ny + C[r * 3 + 2] * nz;
                    double len = std::sqrt(o[0] * o[0] + o[1] * o[1] + o[2] * o[2]);
                    if (det < 0)
                        len = -len;
                    for (int r = 0; r < 3; r++)
                        gl[r] = len != 0 && std::isfinite(len) ? (float)(o[r] / len) : 0.0f;
                    ltc_gltf_to_world(gl, w);
                    for (int r = 0; r < 3; r++)
                        mesh->normals[3 * (size_t)(v0 + v) + r] = w[r];
                }
                if (mesh->uvs && p.has_uv)
                    for (int r = 0; r < 2; r++)
                        mesh->uvs[2 * (size_t)(v0 + v) + r] = (float)p.uv[2 * v + r];
                if (mesh->colors && p.has_col)
                    for (int r = 0; r < 4; r++)
                        mesh->colors[4 * (size_t)(v0 + v) + r] = (float)p.col[4 * v + r];
                if (mesh->roughness_metallic && !p.rough.empty())
                    mesh->roughness_metallic[2 * (size_t)(v0 + v)] = (float)p.rough[v];
                if (mesh->roughness_metallic && !p.metal.empty())
                    mesh->roughness_metallic[2 * (size_t)(v0 + v) + 1] = (float)p.metal[v];
            }
            for (size_t t = 0; t < p.tri.size(); t++)
                mesh->indices[i0 + t] = v0 + p.tri[t];
            v0 += (uint32_t)p.nverts;
            i0 += (uint32_t)p.tri.size();
        }
    }
    ltc_mesh_update_bounds(mesh);
    if (used_draco)
        *used_draco = draco_used;
    s = ltc_mesh_validate(mesh, err);
    if (s != LTC_OK)
        return s;
    char why[96];
    if (inst.empty())
        ltc_format(why, sizeof why, "no mesh in the scene");
    else if (dropped)
        ltc_format(why, sizeof why, "%u point / line primitive%s dropped", dropped, dropped == 1 ? "" : "s");
    else
        ltc_format(why, sizeof why, "its primitives hold no triangles");
    return ltc_load_check_triangles(opt, name, mesh, why, err);
}

}  // namespace

extern "C" ltc_status ltc_gltf_load_memory(const void *data, size_t size, const ltc_io *io,
                                           const ltc_load_options *opt, ltc_arena *arena, ltc_mesh *out,
                                           int *used_draco, ltc_error *err)
{
    if (!data || !arena || !out)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "gltf: NULL argument");
    std::memset(out, 0, sizeof *out);
    if (used_draco)
        *used_draco = 0;
    try {
        return load_model(static_cast<const unsigned char *>(data), size, io, opt, arena, out, used_draco, err);
    } catch (const std::bad_alloc &) {
        return ltc_error_set(err, LTC_ERR_NOMEM, "gltf: out of heap memory");
    } catch (const std::exception &e) {
        return ltc_error_set(err, LTC_ERR_FORMAT, "gltf: %s", e.what());
    } catch (...) {
        return ltc_error_set(err, LTC_ERR_FORMAT, "gltf: unexpected exception");
    }
}

// ---- writer ----
namespace {

void append(std::vector<unsigned char> *buf, const void *p, size_t n)
{
    const unsigned char *c = static_cast<const unsigned char *>(p);
    buf->insert(buf->end(), c, c + n);
    while (buf->size() % 4)
        buf->push_back(0);
}

int add_view(tinygltf::Model *m, size_t offset, size_t length, int target)
{
    tinygltf::BufferView bv;
    bv.buffer = 0;
    bv.byteOffset = offset;
    bv.byteLength = length;
    bv.target = target;
    m->bufferViews.push_back(bv);
    return (int)m->bufferViews.size() - 1;
}

// an accessor of `count` elements of `type` (float components unless `component` says otherwise) in buffer
// view `view` from byte `offset`
tinygltf::Accessor make_accessor(int view, size_t offset, int type, size_t count,
                                 int component = TINYGLTF_COMPONENT_TYPE_FLOAT)
{
    tinygltf::Accessor a;
    a.bufferView = view;
    a.byteOffset = offset;
    a.componentType = component;
    a.type = type;
    a.count = count;
    return a;
}

int add_accessor(tinygltf::Model *m, const tinygltf::Accessor &a)
{
    m->accessors.push_back(a);
    return (int)m->accessors.size() - 1;
}

ltc_status write_glb(const ltc_mesh *mesh, std::string *out, ltc_error *err)
{
    ltc_status s = ltc_mesh_validate(mesh, err);
    if (s != LTC_OK)
        return s;
    tinygltf::Model m;
    m.asset.version = "2.0";
    m.asset.generator = "ltcir";
    std::vector<unsigned char> bin;
    // vertex arrays in glTF's frame
    std::vector<float> pos(3 * (size_t)mesh->vertex_count), nor;
    for (uint32_t v = 0; v < mesh->vertex_count; v++)
        ltc_world_to_gltf(&mesh->positions[3 * (size_t)v], &pos[3 * (size_t)v]);
    if (mesh->normals) {
        nor.resize(3 * (size_t)mesh->vertex_count);
        for (uint32_t v = 0; v < mesh->vertex_count; v++)
            ltc_world_to_gltf(&mesh->normals[3 * (size_t)v], &nor[3 * (size_t)v]);
    }
    size_t pos_off = bin.size();
    append(&bin, pos.data(), pos.size() * 4);
    size_t nor_off = bin.size();
    if (!nor.empty())
        append(&bin, nor.data(), nor.size() * 4);
    size_t uv_off = bin.size();
    if (mesh->uvs)
        append(&bin, mesh->uvs, 2 * (size_t)mesh->vertex_count * 4);
    // the per-vertex material of the primitives that have it: COLOR_0 as stored (VEC4 float), roughness and
    // metallic de-interleaved into two SCALAR float arrays (_ROUGHNESS, _METALLIC)
    size_t nv = mesh->vertex_count;
    bool write_col = false, write_rm = false;
    for (uint32_t pi = 0; pi < mesh->primitive_count; pi++)
        if (mesh->primitives[pi].vertex_count && mesh->primitives[pi].index_count) {
            write_col |= mesh->colors && mesh->primitives[pi].has_colors;
            write_rm |= mesh->roughness_metallic && mesh->primitives[pi].has_roughness_metallic;
        }
    size_t col_off = bin.size();
    if (write_col)
        append(&bin, mesh->colors, 4 * nv * 4);
    std::vector<float> rough, metal;
    if (write_rm) {
        rough.resize(nv);
        metal.resize(nv);
        for (size_t v = 0; v < nv; v++) {
            rough[v] = mesh->roughness_metallic[2 * v];
            metal[v] = mesh->roughness_metallic[2 * v + 1];
        }
    }
    size_t rough_off = bin.size();
    if (!rough.empty())
        append(&bin, rough.data(), nv * 4);
    size_t metal_off = bin.size();
    if (!metal.empty())
        append(&bin, metal.data(), nv * 4);
    int vpos = add_view(&m, pos_off, pos.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER);
    int vnor = nor.empty() ? -1 : add_view(&m, nor_off, nor.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER);
    int vuv = mesh->uvs ? add_view(&m, uv_off, 2 * (size_t)mesh->vertex_count * 4, TINYGLTF_TARGET_ARRAY_BUFFER) : -1;
    int vcol = write_col ? add_view(&m, col_off, 4 * nv * 4, TINYGLTF_TARGET_ARRAY_BUFFER) : -1;
    int vrough = !rough.empty() ? add_view(&m, rough_off, nv * 4, TINYGLTF_TARGET_ARRAY_BUFFER) : -1;
    int vmetal = !metal.empty() ? add_view(&m, metal_off, nv * 4, TINYGLTF_TARGET_ARRAY_BUFFER) : -1;
    tinygltf::Mesh tm;
    for (uint32_t pi = 0; pi < mesh->primitive_count; pi++) {
        const ltc_primitive &lp = mesh->primitives[pi];
        if (lp.vertex_count == 0 || lp.index_count == 0) // glTF has no empty accessors or bufferViews
            continue;
        tinygltf::Primitive prim;
        prim.mode = TINYGLTF_MODE_TRIANGLES;
        prim.material = lp.material;
        tinygltf::Accessor a = make_accessor(vpos, (size_t)lp.first_vertex * 12, TINYGLTF_TYPE_VEC3, lp.vertex_count);
        a.minValues.assign(3, 1e300);
        a.maxValues.assign(3, -1e300);
        for (uint32_t v = lp.first_vertex; v < lp.first_vertex + lp.vertex_count; v++)
            for (int k = 0; k < 3; k++) {
                a.minValues[k] = std::min(a.minValues[k], (double)pos[3 * (size_t)v + k]);
                a.maxValues[k] = std::max(a.maxValues[k], (double)pos[3 * (size_t)v + k]);
            }
        prim.attributes["POSITION"] = add_accessor(&m, a);
        if (vnor >= 0 && lp.has_normals)
            prim.attributes["NORMAL"] = add_accessor(
                &m, make_accessor(vnor, (size_t)lp.first_vertex * 12, TINYGLTF_TYPE_VEC3, lp.vertex_count));
        if (vuv >= 0 && lp.has_uvs)
            prim.attributes["TEXCOORD_0"] = add_accessor(
                &m, make_accessor(vuv, (size_t)lp.first_vertex * 8, TINYGLTF_TYPE_VEC2, lp.vertex_count));
        if (vcol >= 0 && lp.has_colors)
            prim.attributes["COLOR_0"] = add_accessor(
                &m, make_accessor(vcol, (size_t)lp.first_vertex * 16, TINYGLTF_TYPE_VEC4, lp.vertex_count));
        if (vrough >= 0 && lp.has_roughness_metallic) {
            prim.attributes["_ROUGHNESS"] = add_accessor(
                &m, make_accessor(vrough, (size_t)lp.first_vertex * 4, TINYGLTF_TYPE_SCALAR, lp.vertex_count));
            prim.attributes["_METALLIC"] = add_accessor(
                &m, make_accessor(vmetal, (size_t)lp.first_vertex * 4, TINYGLTF_TYPE_SCALAR, lp.vertex_count));
        }
        std::vector<uint32_t> idx(lp.index_count);
        for (uint32_t i = 0; i < lp.index_count; i++)
            idx[i] = mesh->indices[lp.first_index + i] - lp.first_vertex;
        size_t io = bin.size();
        append(&bin, idx.data(), idx.size() * 4);
        int vidx = add_view(&m, io, idx.size() * 4, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
        prim.indices = add_accessor(
            &m, make_accessor(vidx, 0, TINYGLTF_TYPE_SCALAR, idx.size(), TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT));
        tm.primitives.push_back(prim);
    }
    // textures as PNG, each with a sampler of the wrap modes of the first material reference to it (REPEAT,
    // glTF's default, for a texture no material references)
    for (uint32_t t = 0; t < mesh->texture_count; t++) {
        tinygltf::Sampler smp;
        smp.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
        smp.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR;
        smp.wrapS = smp.wrapT = LTC_WRAP_REPEAT;
        bool found = false;
        for (uint32_t i = 0; i < mesh->material_count && !found; i++) {
            const ltc_material &mm = mesh->materials[i];
            const ltc_texture_ref *refs[5] = {&mm.base_color_texture, &mm.metallic_roughness_texture, &mm.normal_texture,
                                              &mm.occlusion_texture, &mm.emissive_texture};
            for (int k = 0; k < 5 && !found; k++)
                if (refs[k]->image == (int32_t)t) {
                    if (refs[k]->wrap_s == LTC_WRAP_REPEAT || refs[k]->wrap_s == LTC_WRAP_CLAMP_TO_EDGE ||
                        refs[k]->wrap_s == LTC_WRAP_MIRRORED_REPEAT)
                        smp.wrapS = (int)refs[k]->wrap_s;
                    if (refs[k]->wrap_t == LTC_WRAP_REPEAT || refs[k]->wrap_t == LTC_WRAP_CLAMP_TO_EDGE ||
                        refs[k]->wrap_t == LTC_WRAP_MIRRORED_REPEAT)
                        smp.wrapT = (int)refs[k]->wrap_t;
                    found = true;
                }
        }
        m.samplers.push_back(smp);
    }
    for (uint32_t t = 0; t < mesh->texture_count; t++) {
        void *png = nullptr;
        size_t n = 0;
        s = ltc_png_encode(&mesh->textures[t], &png, &n, err);
        if (s != LTC_OK)
            return ltc_error_set(err, s, "glb write: texture %u: %s", t, err ? err->message : "");
        size_t off = bin.size();
        append(&bin, png, n);
        std::free(png);
        tinygltf::Image im;
        im.bufferView = add_view(&m, off, n, 0);
        im.mimeType = "image/png";
        m.images.push_back(im);
        tinygltf::Texture tx;
        tx.sampler = (int)t;
        tx.source = (int)t;
        m.textures.push_back(tx);
    }
    for (uint32_t i = 0; i < mesh->material_count; i++) {
        const ltc_material &mm = mesh->materials[i];
        tinygltf::Material tmat;
        tmat.name = mm.name;
        tmat.pbrMetallicRoughness.baseColorFactor.assign(mm.base_color, mm.base_color + 4);
        tmat.pbrMetallicRoughness.metallicFactor = mm.metallic;
        tmat.pbrMetallicRoughness.roughnessFactor = mm.roughness;
        tmat.pbrMetallicRoughness.baseColorTexture.index = mm.base_color_texture.image;
        tmat.pbrMetallicRoughness.baseColorTexture.texCoord = (int)mm.base_color_texture.texcoord;
        tmat.pbrMetallicRoughness.metallicRoughnessTexture.index = mm.metallic_roughness_texture.image;
        tmat.pbrMetallicRoughness.metallicRoughnessTexture.texCoord = (int)mm.metallic_roughness_texture.texcoord;
        tmat.normalTexture.index = mm.normal_texture.image;
        tmat.normalTexture.scale = mm.normal_scale;
        tmat.occlusionTexture.index = mm.occlusion_texture.image;
        tmat.emissiveTexture.index = mm.emissive_texture.image;
        tmat.emissiveFactor.assign(mm.emissive, mm.emissive + 3);
        tmat.alphaMode = mm.alpha_mode == LTC_ALPHA_MASK ? "MASK" : mm.alpha_mode == LTC_ALPHA_BLEND ? "BLEND" : "OPAQUE";
        tmat.alphaCutoff = mm.alpha_cutoff;
        tmat.doubleSided = mm.double_sided != 0;
        m.materials.push_back(tmat);
    }
    if (!bin.empty()) { // an empty BIN chunk is refused by readers (tinygltf: "GLB with empty BIN chunk")
        tinygltf::Buffer b;
        b.data = bin;
        m.buffers.push_back(b);
    } else {
        m.bufferViews.clear();
    }
    if (!tm.primitives.empty()) { // an empty mesh is written as a file without meshes (glTF: a mesh has primitives)
        m.meshes.push_back(tm);
        tinygltf::Node node;
        node.mesh = 0;
        m.nodes.push_back(node);
        tinygltf::Scene scene;
        scene.nodes.push_back(0);
        m.scenes.push_back(scene);
        m.defaultScene = 0;
    }
    std::ostringstream ss;
    tinygltf::TinyGLTF w;
    if (!w.WriteGltfSceneToStream(&m, ss, false, true))
        return ltc_error_set(err, LTC_ERR_INTERNAL, "glb write: tinygltf failed to serialise");
    *out = ss.str();
    return LTC_OK;
}

}  // namespace

extern "C" ltc_status ltc_gltf_write_glb(const ltc_mesh *mesh, const ltc_writer *w, ltc_error *err)
{
    if (!w || !w->write || !w->commit || !w->abort)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "glb write: incomplete writer");
    ltc_status s;
    std::string bytes;
    try {
        s = write_glb(mesh, &bytes, err);
    } catch (const std::bad_alloc &) {
        s = ltc_error_set(err, LTC_ERR_NOMEM, "glb write: out of heap memory");
    } catch (...) {
        s = ltc_error_set(err, LTC_ERR_INTERNAL, "glb write: exception");
    }
    if (s == LTC_OK)
        s = ltc_writer_write(w, bytes.data(), bytes.size(), err);
    if (s != LTC_OK) {
        w->abort(w->user);
        return s;
    }
    return ltc_writer_commit(w, err);
}

namespace {

int gltf_probe(void *, const void *head, size_t n, const char *hint)
{
    const char *h = static_cast<const char *>(head);
    if (n >= 4 && std::memcmp(h, "glTF", 4) == 0)
        return 100;
    if (hint) {
        size_t l = std::strlen(hint);
        if (l >= 5 && std::strcmp(hint + l - 5, ".gltf") == 0)
            return 60;
        if (l >= 4 && std::strcmp(hint + l - 4, ".glb") == 0)
            return 20;
    }
    // JSON with an "asset" member near the start
    for (size_t i = 0; i < n; i++) {
        if (h[i] == ' ' || h[i] == '\n' || h[i] == '\r' || h[i] == '\t')
            continue;
        return h[i] == '{' ? 5 : 0;
    }
    return 0;
}

ltc_status gltf_p_load_memory(void *, const void *data, size_t size, const ltc_load_options *opt, ltc_arena *arena,
                              ltc_asset *out, ltc_error *err)
{
    int d = 0;
    std::memset(out, 0, sizeof *out);
    out->kind = LTC_ASSET_MESH;
    bool glb = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
    std::memcpy(out->format, glb ? "glb" : "gltf", glb ? 4 : 5);
    ltc_status s = ltc_gltf_load_memory(data, size, nullptr, opt, arena, &out->mesh, &d, err);
    if (d)
        std::memcpy(out->format, glb ? "glb+draco" : "gltf+draco", glb ? 10 : 11);
    return s;
}

ltc_status gltf_p_load_io(void *, const ltc_io *io, const ltc_load_options *opt, ltc_arena *arena, ltc_asset *out,
                          ltc_error *err)
{
    void *data = nullptr;
    size_t size = 0;
    ltc_status s = ltc_io_read_heap_opt(io, opt, &data, &size, err);
    if (s != LTC_OK)
        return s;
    int d = 0;
    std::memset(out, 0, sizeof *out);
    out->kind = LTC_ASSET_MESH;
    bool glb = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
    std::memcpy(out->format, glb ? "glb" : "gltf", glb ? 4 : 5);
    s = ltc_gltf_load_memory(data, size, io, opt, arena, &out->mesh, &d, err);
    if (d)
        std::memcpy(out->format, glb ? "glb+draco" : "gltf+draco", glb ? 10 : 11);
    std::free(data);
    return s;
}

ltc_status gltf_p_write(void *, const ltc_asset *asset, const ltc_write_options *, const ltc_writer *w,
                        ltc_error *err)
{
    if (!asset || asset->kind != LTC_ASSET_MESH) {
        if (w && w->abort)
            w->abort(w->user);
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "glb write: not a mesh asset");
    }
    return ltc_gltf_write_glb(&asset->mesh, w, err);
}

const ltc_plugin gltf_plugin = {LTC_PLUGIN_ABI_VERSION, "gltf", kGltfPluginVersion, LTC_ASSET_MESH, LTC_ASSET_MESH,
                                nullptr, gltf_probe, gltf_p_load_memory, gltf_p_load_io, gltf_p_write};

}  // namespace

extern "C" const ltc_plugin *ltc_plugin_gltf(void)
{
    return &gltf_plugin;
}
