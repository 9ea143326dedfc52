// plugins/obj/obj.cc -- Wavefront OBJ through tinyobjloader 2.0 rc10 (the one TINYOBJLOADER_IMPLEMENTATION in a
// program), into an ltc_mesh in arena memory. See ltcir/plugin_obj.h for the contract.
#define TINYOBJLOADER_IMPLEMENTATION
#include <tiny_obj_loader.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <map>
#include <new>
#include <sstream>
#include <string>
#include <unordered_map>
#include <vector>

#include "ltcir/plugin_file.h"
#include "ltcir/plugin_jpeg.h"
#include "ltcir/plugin_obj.h"
#include "ltcir/plugin_png.h"

namespace {

const uint32_t kObjPluginVersion = 1;

// Pm / Pr given per material name (tinyobjloader's defaults, 0, cannot tell "absent" from 0)
struct PbrGiven {
    bool metallic = false, roughness = false;
};

// .mtl files through the caller's io, relative to the OBJ's folder
class IoMaterialReader : public tinyobj::MaterialReader {
  public:
    IoMaterialReader(const ltc_io *io, const ltc_load_options *opt, const char *name, uint64_t max_bytes)
        : io_(io), opt_(opt), name_(name), max_bytes_(max_bytes) {}
    bool operator()(const std::string &mat_id, std::vector<tinyobj::material_t> *materials,
                    std::map<std::string, int> *mat_map, std::string *warn, std::string *err) override
    {
        (void)warn;
        if (!io_ || !io_->open) {
            ltc_load_warn(opt_, "%s: mtllib %s not read (no file access): its materials are dropped", name_,
                          mat_id.c_str());
            return false;
        }
        ltc_io sub;
        ltc_error e;
        ltc_error_clear(&e);
        if (io_->open(io_->user, mat_id.c_str(), &sub, &e) != LTC_OK) {
            ltc_load_warn(opt_, "%s: mtllib %s not read (%s): its materials are dropped", name_, mat_id.c_str(),
                          e.message);
            return false;
        }
        void *data = nullptr;
        size_t size = 0;
        ltc_status s = ltc_io_read_heap(&sub, max_bytes_, &data, &size, &e);
        if (sub.close)
            sub.close(&sub);
        if (s != LTC_OK) {
            ltc_load_warn(opt_, "%s: mtllib %s not read (%s): its materials are dropped", name_, mat_id.c_str(),
                          e.message);
            return false;
        }
        std::string text(static_cast<const char *>(data), size);
        std::free(data);
        scan_pbr(text);
        std::istringstream in(text);
        std::string w, er;
        tinyobj::LoadMtl(mat_map, materials, &in, &w, &er);
        if (err && !er.empty())
            *err += er;
        return true;
    }
    std::map<std::string, PbrGiven> given;

  private:
    void scan_pbr(const std::string &t)
    {
        std::istringstream in(t);
        std::string line, cur;
        while (std::getline(in, line)) {
            size_t a = line.find_first_not_of(" \t");
            if (a == std::string::npos)
                continue;
            if (line.compare(a, 7, "newmtl ") == 0) {
                cur = line.substr(a + 7);
                while (!cur.empty() && (cur.back() == '\r' || cur.back() == ' ' || cur.back() == '\t'))
                    cur.pop_back();
                size_t b = cur.find_first_not_of(" \t");
                cur = b == std::string::npos ? std::string() : cur.substr(b);
            } else if (line.compare(a, 3, "Pm ") == 0 || line.compare(a, 3, "Pm\t") == 0) {
                given[cur].metallic = true;
            } else if (line.compare(a, 3, "Pr ") == 0 || line.compare(a, 3, "Pr\t") == 0) {
                given[cur].roughness = true;
            }
        }
    }
    const ltc_io *io_;
    const ltc_load_options *opt_;
    const char *name_;
    uint64_t max_bytes_;
};

// counts of the text's v / vt / vn lines and face corners, before tinyobjloader takes memory for them
void count_text(const char *p, size_t n, uint64_t *verts, uint64_t *corners)
{
    const char *end = p + n;
    *verts = *corners = 0;
    while (p < end) {
        const char *e = static_cast<const char *>(std::memchr(p, '\n', static_cast<size_t>(end - p)));
        if (!e)
            e = end;
        while (p < e && (*p == ' ' || *p == '\t'))
            p++;
        if (e - p >= 2 && p[0] == 'v' && (p[1] == ' ' || p[1] == '\t' || ((p[1] == 't' || p[1] == 'n') && e - p >= 3 &&
                                                                          (p[2] == ' ' || p[2] == '\t'))))
            (*verts)++;
        else if (e - p >= 2 && p[0] == 'f' && (p[1] == ' ' || p[1] == '\t')) {
            const char *q = p + 2;
            while (q < e) {
                while (q < e && (*q == ' ' || *q == '\t' || *q == '\r'))
                    q++;
                if (q < e)
                    (*corners)++;
                while (q < e && !(*q == ' ' || *q == '\t' || *q == '\r'))
                    q++;
            }
        }
        p = e + 1;
    }
}

// tinyobjloader 2.0 rc10 converts a `vw` (vertex skin weight) line's joint id from float to int unchecked
// (found by fuzzing: UBSan, "inf is outside the range of representable values of type 'int'"); ltcir reads no
// weights, so those lines are turned into comments before it parses the text
void drop_weight_lines(std::string *t)
{
    size_t p = 0, n = t->size();
    while (p < n) {
        size_t q = p;
        while (q < n && ((*t)[q] == ' ' || (*t)[q] == '\t'))
            q++;
        if (q + 2 < n && (*t)[q] == 'v' && (*t)[q + 1] == 'w' && ((*t)[q + 2] == ' ' || (*t)[q + 2] == '\t'))
            (*t)[q] = '#';
        size_t e = t->find('\n', q);
        if (e == std::string::npos)
            break;
        p = e + 1;
    }
}

struct Key {
    int v, t, n;
    bool operator==(const Key &o) const { return v == o.v && t == o.t && n == o.n; }
};
struct KeyHash {
    size_t operator()(const Key &k) const
    {
        uint64_t h = (uint64_t)(uint32_t)k.v * 0x9e3779b97f4a7c15ull ^ (uint64_t)(uint32_t)k.t * 0xc2b2ae3d27d4eb4full ^
                     (uint64_t)(uint32_t)k.n * 0x165667b19e3779f9ull;
        return (size_t)(h ^ (h >> 29));
    }
};

struct Prim {
    int material;
    std::vector<Key> verts;
    std::vector<uint32_t> tri;
    bool all_n = true, all_t = true;
};

float len2(const float *a, const float *b)
{
    float d0 = a[0] - b[0], d1 = a[1] - b[1], d2 = a[2] - b[2];
    return d0 * d0 + d1 * d1 + d2 * d2;
}

ltc_status load(const void *data, size_t size, const char *name, const ltc_io *io, const ltc_load_options *opt,
                ltc_arena *arena, ltc_mesh *out, ltc_error *err)
{
    ltc_load_limits lim;
    ltc_load_limits_resolve(opt ? &opt->limits : nullptr, &lim);
    if (static_cast<uint64_t>(size) > lim.max_file_bytes)
        return ltc_error_set(err, LTC_ERR_LIMIT, "%s: %zu bytes exceed the file limit", name, size);
    uint64_t nverts = 0, ncorners = 0;
    count_text(static_cast<const char *>(data), size, &nverts, &ncorners);
    if (nverts > lim.max_vertices * 3ull)
        return ltc_error_set(err, LTC_ERR_LIMIT, "%s: %llu v / vt / vn lines (at most %u vertices)", name,
                             (unsigned long long)nverts, lim.max_vertices);
    if (ncorners * 3u > lim.max_indices * 2ull)
        return ltc_error_set(err, LTC_ERR_LIMIT, "%s: %llu face corners (at most %u indices; a quad takes 6)", name,
                             (unsigned long long)ncorners, lim.max_indices);
    tinyobj::attrib_t attrib;
    std::vector<tinyobj::shape_t> shapes;
    std::vector<tinyobj::material_t> materials;
    std::string warn, perr;
    IoMaterialReader mr(io, opt, name, lim.max_file_bytes);
    {
        std::string text(static_cast<const char *>(data), size);
        drop_weight_lines(&text);
        std::istringstream in(text);
        if (!tinyobj::LoadObj(&attrib, &shapes, &materials, &warn, &perr, &in, &mr, false, false)) {
            while (!perr.empty() && (perr.back() == '\n' || perr.back() == '\r'))
                perr.pop_back();
            return ltc_error_set(err, LTC_ERR_FORMAT, "%s: %s", name, perr.empty() ? "does not parse" : perr.c_str());
        }
    }
    const size_t nv = attrib.vertices.size() / 3, nt = attrib.texcoords.size() / 2, nn = attrib.normals.size() / 3;
    const bool colours = !attrib.colors.empty() && attrib.colors.size() == attrib.vertices.size();
    const bool zup = opt && (opt->flags & LTC_LOAD_MESH_Z_UP);
    // faces, checked, then grouped by material in the order of first use
    struct FaceRef {
        const tinyobj::mesh_t *m;
        size_t first;
        unsigned fv;
    };
    std::vector<Prim> prims;
    std::vector<std::vector<FaceRef>> faces_of;
    std::map<int, size_t> prim_of;
    uint64_t face_no = 0;
    for (const tinyobj::shape_t &sh : shapes) {
        const tinyobj::mesh_t &m = sh.mesh;
        size_t c = 0, total = 0;
        for (unsigned char k : m.num_face_vertices)
            total += k;
        if (total != m.indices.size())
            return ltc_error_set(err, LTC_ERR_FORMAT, "%s: shape '%.40s' has a face of more than 255 vertices", name,
                                 sh.name.c_str());
        for (size_t f = 0; f < m.num_face_vertices.size(); f++, face_no++) {
            unsigned fv = m.num_face_vertices[f];
            if (fv != 3 && fv != 4)
                return ltc_error_set(err, LTC_ERR_FORMAT, "%s: face %llu has %u vertices (triangles and quads are read)",
                                     name, (unsigned long long)face_no, fv);
            for (unsigned k = 0; k < fv; k++) {
                const tinyobj::index_t &ix = m.indices[c + k];
                if (ix.vertex_index < 0 || (size_t)ix.vertex_index >= nv)
                    return ltc_error_set(err, LTC_ERR_FORMAT, "%s: face %llu vertex %d of %zu", name,
                                         (unsigned long long)face_no, ix.vertex_index + 1, nv);
                if (ix.texcoord_index >= 0 && (size_t)ix.texcoord_index >= nt)
                    return ltc_error_set(err, LTC_ERR_FORMAT, "%s: face %llu texture coordinate %d of %zu", name,
                                         (unsigned long long)face_no, ix.texcoord_index + 1, nt);
                if (ix.normal_index >= 0 && (size_t)ix.normal_index >= nn)
                    return ltc_error_set(err, LTC_ERR_FORMAT, "%s: face %llu normal %d of %zu", name,
                                         (unsigned long long)face_no, ix.normal_index + 1, nn);
            }
            int mat = f < m.material_ids.size() ? m.material_ids[f] : -1;
            if (mat < -1 || mat >= (int)materials.size())
                mat = -1;
            auto it = prim_of.find(mat);
            if (it == prim_of.end()) {
                it = prim_of.emplace(mat, prims.size()).first;
                prims.push_back(Prim());
                prims.back().material = mat;
                faces_of.emplace_back();
            }
            faces_of[it->second].push_back(FaceRef{&m, c, fv});
            c += fv;
        }
    }
    for (size_t k = 0; k < prims.size(); k++) {
        Prim &p = prims[k];
        std::unordered_map<Key, uint32_t, KeyHash> index_of;
        for (const FaceRef &fr : faces_of[k]) {
            uint32_t corner[4];
            for (unsigned j = 0; j < fr.fv; j++) {
                const tinyobj::index_t &ix = fr.m->indices[fr.first + j];
                Key key{ix.vertex_index, ix.texcoord_index < 0 ? -1 : ix.texcoord_index,
                        ix.normal_index < 0 ? -1 : ix.normal_index};
                p.all_n = p.all_n && key.n >= 0;
                p.all_t = p.all_t && key.t >= 0;
                auto f2 = index_of.find(key);
                if (f2 == index_of.end()) {
                    if (p.verts.size() >= lim.max_vertices)
                        return ltc_error_set(err, LTC_ERR_LIMIT, "%s: more than %u vertices", name, lim.max_vertices);
                    f2 = index_of.emplace(key, (uint32_t)p.verts.size()).first;
                    p.verts.push_back(key);
                }
                corner[j] = f2->second;
            }
            if (fr.fv == 3) {
                p.tri.insert(p.tri.end(), {corner[0], corner[1], corner[2]});
            } else {
                const float *P0 = &attrib.vertices[3 * (size_t)p.verts[corner[0]].v];
                const float *P1 = &attrib.vertices[3 * (size_t)p.verts[corner[1]].v];
                const float *P2 = &attrib.vertices[3 * (size_t)p.verts[corner[2]].v];
                const float *P3 = &attrib.vertices[3 * (size_t)p.verts[corner[3]].v];
                if (len2(P0, P2) <= len2(P1, P3))
                    p.tri.insert(p.tri.end(), {corner[0], corner[1], corner[2], corner[0], corner[2], corner[3]});
                else
                    p.tri.insert(p.tri.end(), {corner[0], corner[1], corner[3], corner[1], corner[2], corner[3]});
            }
        }
        // vertices in the order of the file's v lines (then vt, vn): a mesh written one v / vt / vn per vertex
        // comes back in its own order
        std::vector<uint32_t> order(p.verts.size()), rank(p.verts.size());
        for (size_t j = 0; j < order.size(); j++)
            order[j] = (uint32_t)j;
        std::sort(order.begin(), order.end(), [&p](uint32_t x, uint32_t y) {
            const Key &a = p.verts[x], &b = p.verts[y];
            return a.v != b.v ? a.v < b.v : a.t != b.t ? a.t < b.t : a.n < b.n;
        });
        std::vector<Key> sorted(p.verts.size());
        for (size_t j = 0; j < order.size(); j++) {
            rank[order[j]] = (uint32_t)j;
            sorted[j] = p.verts[order[j]];
        }
        p.verts.swap(sorted);
        for (uint32_t &t : p.tri)
            t = rank[t];
    }
    uint64_t total_v = 0, total_i = 0;
    bool any_n = false, any_t = false;
    for (const Prim &p : prims) {
        total_v += p.verts.size();
        total_i += p.tri.size();
        any_n = any_n || p.all_n;
        any_t = any_t || p.all_t;
    }
    if (total_v > lim.max_vertices || total_i > lim.max_indices)
        return ltc_error_set(err, LTC_ERR_LIMIT, "%s: %llu vertices, %llu indices (at most %u, %u)", name,
                             (unsigned long long)total_v, (unsigned long long)total_i, lim.max_vertices, lim.max_indices);
    if (prims.size() > lim.max_primitives || materials.size() > lim.max_materials)
        return ltc_error_set(err, LTC_ERR_LIMIT, "%s: %zu materials (at most %u)", name, materials.size(),
                             lim.max_materials);
    // textures: one slot per distinct map_Kd name
    std::vector<std::string> tex_names;
    std::map<std::string, int> tex_of;
    for (const tinyobj::material_t &m : materials)
        if (!m.diffuse_texname.empty() && !tex_of.count(m.diffuse_texname)) {
            tex_of[m.diffuse_texname] = (int)tex_names.size();
            tex_names.push_back(m.diffuse_texname);
        }
    if (tex_names.size() > lim.max_textures)
        return ltc_error_set(err, LTC_ERR_LIMIT, "%s: %zu textures (at most %u)", name, tex_names.size(),
                             lim.max_textures);
    ltc_status s = ltc_mesh_alloc(out, arena, (uint32_t)total_v, (uint32_t)total_i, (uint32_t)prims.size(),
                                  (uint32_t)materials.size(), (uint32_t)tex_names.size(), any_n, any_t, err);
    if (s != LTC_OK)
        return s;
    if (colours) {
        void *p = nullptr;
        s = ltc_arena_alloc_array(arena, total_v ? (size_t)total_v * 4u : 4u, sizeof(float), 0, &p);
        if (s != LTC_OK)
            return ltc_error_set(err, s, "%s: vertex colours do not fit the arena", name);
        out->colors = static_cast<float *>(p);
    }
    uint32_t v0 = 0, i0 = 0;
    for (size_t k = 0; k < prims.size(); k++) {
        const Prim &p = prims[k];
        ltc_primitive &lp = out->primitives[k];
        lp.first_vertex = v0;
        lp.vertex_count = (uint32_t)p.verts.size();
        lp.first_index = i0;
        lp.index_count = (uint32_t)p.tri.size();
        lp.material = p.material;
        lp.has_normals = p.all_n ? 1u : 0u;
        lp.has_uvs = p.all_t ? 1u : 0u;
        lp.has_colors = colours ? 1u : 0u;
        for (size_t j = 0; j < p.verts.size(); j++) {
            const Key &key = p.verts[j];
            const uint32_t v = v0 + (uint32_t)j;
            float pos[3] = {attrib.vertices[3 * (size_t)key.v], attrib.vertices[3 * (size_t)key.v + 1],
                            attrib.vertices[3 * (size_t)key.v + 2]};
            if (zup)
                std::memcpy(out->positions + 3 * (size_t)v, pos, sizeof pos);
            else
                ltc_gltf_to_world(pos, out->positions + 3 * (size_t)v);
            if (any_n) {
                float n[3] = {0.0f, 0.0f, 0.0f};
                if (p.all_n)
                    for (int c = 0; c < 3; c++)
                        n[c] = attrib.normals[3 * (size_t)key.n + c];
                if (zup)
                    std::memcpy(out->normals + 3 * (size_t)v, n, sizeof n);
                else
                    ltc_gltf_to_world(n, out->normals + 3 * (size_t)v);
            }
            if (any_t) {
                out->uvs[2 * (size_t)v] = p.all_t ? attrib.texcoords[2 * (size_t)key.t] : 0.0f;
                out->uvs[2 * (size_t)v + 1] = p.all_t ? 1.0f - attrib.texcoords[2 * (size_t)key.t + 1] : 0.0f;
            }
            if (colours) {
                for (int c = 0; c < 3; c++)
                    out->colors[4 * (size_t)v + c] = ltc_srgb_to_linear(attrib.colors[3 * (size_t)key.v + c]);
                out->colors[4 * (size_t)v + 3] = 1.0f;
            }
        }
        for (size_t j = 0; j < p.tri.size(); j++)
            out->indices[i0 + j] = v0 + p.tri[j];
        v0 += (uint32_t)p.verts.size();
        i0 += (uint32_t)p.tri.size();
    }
    for (size_t k = 0; k < materials.size(); k++) {
        const tinyobj::material_t &m = materials[k];
        ltc_material &lm = out->materials[k];
        ltc_material_default(&lm);
        std::snprintf(lm.name, sizeof lm.name, "%s", m.name.c_str());
        auto g = mr.given.find(m.name);
        PbrGiven pg = g == mr.given.end() ? PbrGiven() : g->second;
        lm.metallic = pg.metallic && std::isfinite(m.metallic) ? std::fmin(std::fmax(m.metallic, 0.0f), 1.0f) : 0.0f;
        lm.roughness = pg.roughness && std::isfinite(m.roughness) ? std::fmin(std::fmax(m.roughness, 0.0f), 1.0f) : 1.0f;
        if (!m.diffuse_texname.empty()) {
            lm.base_color[0] = lm.base_color[1] = lm.base_color[2] = 1.0f;
            lm.base_color_texture.image = tex_of[m.diffuse_texname];
            lm.base_color_texture.texcoord = 0;
        } else {
            for (int c = 0; c < 3; c++)
                lm.base_color[c] = std::isfinite(m.diffuse[c]) ? std::fmin(std::fmax(m.diffuse[c], 0.0f), 1.0f) : 1.0f;
        }
        lm.base_color[3] = 1.0f;
    }
    for (size_t k = 0; k < tex_names.size(); k++) {
        ltc_image *t = &out->textures[k];
        std::memset(t, 0, sizeof *t);
        if (opt && (opt->flags & LTC_LOAD_SKIP_TEXTURES))
            continue;
        ltc_io sub;
        ltc_error e;
        ltc_error_clear(&e);
        if (!io || !io->open || io->open(io->user, tex_names[k].c_str(), &sub, &e) != LTC_OK) {
            ltc_load_warn(opt, "%s: texture %s not read (%s)", name, tex_names[k].c_str(),
                          e.message[0] ? e.message : "no file access");
            continue;
        }
        void *bytes = nullptr;
        size_t n = 0;
        s = ltc_io_read_heap(&sub, lim.max_file_bytes, &bytes, &n, &e);
        if (sub.close)
            sub.close(&sub);
        if (s == LTC_OK) {
            ltc_load_options o;
            std::memset(&o, 0, sizeof o);
            o.limits = lim;
            const unsigned char *b = static_cast<const unsigned char *>(bytes);
            if (n >= 8 && b[0] == 0x89 && b[1] == 'P')
                s = ltc_png_load_memory(bytes, n, LTC_PNG_CODE_VALUES, &o, arena, t, &e);
            else if (n >= 3 && b[0] == 0xff && b[1] == 0xd8)
                s = ltc_jpeg_load_memory(bytes, n, LTC_LDR_CODE_VALUES, &o, arena, t, nullptr, &e);
            else
                s = ltc_error_set(&e, LTC_ERR_UNSUPPORTED, "neither PNG nor JPEG");
            if (s == LTC_OK)
                t->encoding = LTC_IMAGE_SRGB;
        }
        std::free(bytes);
        if (s != LTC_OK) {
            std::memset(t, 0, sizeof *t);
            ltc_load_warn(opt, "%s: texture %s not read (%s)", name, tex_names[k].c_str(), e.message);
        }
    }
    if (!warn.empty() && warn.size() < 2000) {
        while (!warn.empty() && (warn.back() == '\n' || warn.back() == '\r'))
            warn.pop_back();
        size_t nl = warn.find('\n');
        ltc_load_warn(opt, "%s: %s%s", name, warn.substr(0, nl).c_str(), nl == std::string::npos ? "" : " (and more)");
    }
    ltc_mesh_update_bounds(out);
    if ((s = ltc_mesh_validate(out, err)) != LTC_OK) {
        char msg[LTC_ERROR_MESSAGE_MAX];
        std::memcpy(msg, err ? err->message : "", err ? sizeof msg : 1);
        return ltc_error_set(err, s, "%s: %s", name, msg);
    }
    return ltc_load_check_triangles(opt, name, out, "no faces", err);
}

} // namespace

extern "C" ltc_status ltc_obj_load_memory(const void *data, size_t size, const char *name, const ltc_io *io,
                                          const ltc_load_options *opt, ltc_arena *arena, ltc_mesh *out, ltc_error *err)
{
    if (!data || !arena || !out)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "obj: NULL argument");
    std::memset(out, 0, sizeof *out);
    name = name ? name : "obj";
    ltc_arena_mark mark = ltc_arena_save(arena);
    ltc_status s;
    try {
        s = load(data, size, name, io, opt, arena, out, err);
    } catch (const std::bad_alloc &) {
        s = ltc_error_set(err, LTC_ERR_NOMEM, "%s: out of heap memory", name);
    } catch (const std::exception &e) {
        s = ltc_error_set(err, LTC_ERR_FORMAT, "%s: %s", name, e.what());
    }
    if (s != LTC_OK) {
        ltc_arena_rewind(arena, mark);
        std::memset(out, 0, sizeof *out);
    }
    return s;
}

namespace {

int obj_probe(void *, const void *, size_t, const char *hint)
{
    if (hint) {
        size_t l = std::strlen(hint);
        if (l >= 4 && (std::strcmp(hint + l - 4, ".obj") == 0 || std::strcmp(hint + l - 4, ".OBJ") == 0))
            return 60;
    }
    return 0;
}

ltc_status obj_p_load_memory(void *, const void *data, size_t size, const ltc_load_options *opt, ltc_arena *arena,
                             ltc_asset *out, ltc_error *err)
{
    std::memset(out, 0, sizeof *out);
    out->kind = LTC_ASSET_MESH;
    std::memcpy(out->format, "obj", 4);
    return ltc_obj_load_memory(data, size, nullptr, nullptr, opt, arena, &out->mesh, err);
}

ltc_status obj_p_load_io(void *, const ltc_io *io, const ltc_load_options *opt, ltc_arena *arena, ltc_asset *out,
                         ltc_error *err)
{
    void *data = nullptr;
    size_t size = 0;
    ltc_status s = ltc_io_read_heap_opt(io, opt, &data, &size, err);
    if (s != LTC_OK)
        return s;
    std::memset(out, 0, sizeof *out);
    out->kind = LTC_ASSET_MESH;
    std::memcpy(out->format, "obj", 4);
    s = ltc_obj_load_memory(data, size, io->name, io, opt, arena, &out->mesh, err);
    std::free(data);
    return s;
}

const ltc_plugin obj_plugin = {LTC_PLUGIN_ABI_VERSION, "obj", kObjPluginVersion, LTC_ASSET_MESH, 0, nullptr,
                               obj_probe, obj_p_load_memory, obj_p_load_io, nullptr};

} // namespace

extern "C" const ltc_plugin *ltc_plugin_obj(void)
{
    return &obj_plugin;
}
