/* tests/plugins/test_mesh.c -- Draco, glTF and PNG: every model / bitstream of tests/data with its
 * expected counts (SOURCES.md: draco_decoder 1.5.5 counts, glTF accessor counts), plain vs Draco agreement,
 * tinygltf's BoundsChecking expectations, hostile and edge-case files, node transforms and the Y-up -> Z-up
 * mapping on generated files, index types and strips / fans, external-URI containment, and the .glb round
 * trip with textures. */
#include <math.h>

#include "plug_test.h"
#include "ltcir/texture.h"
#include "ltcir/plugin_all.h"
#include "ltcir/plugin_draco.h"
#include "ltcir/plugin_exr.h"
#include "ltcir/plugin_file.h"
#include "ltcir/plugin_gltf.h"
#include "ltcir/plugin_png.h"

/* path into *a with every plugin (a is zeroed first: after a failure it is an empty asset) */
static ltc_status load_asset_with(const char *path, const ltc_load_options *opt, ltc_arena *arena, ltc_asset *a,
                                  ltc_error *err)
{
    memset(a, 0, sizeof *a);
    return ltc_load_file(plug_registry(), path, opt, arena, a, err);
}

static ltc_status load_asset(const char *path, ltc_asset *a, ltc_error *err)
{
    return load_asset_with(path, NULL, plug_arena(), a, err);
}

static void drc_counts(void)
{
    static const struct { const char *f; unsigned v, t; } d[] = {
        {"javascript/example/models/bunny.drc", 34834, 69451},
        {"testdata/bunny_gltf.drc", 34834, 69451},
        {"testdata/car.drc", 1856, 1744},
        {"testdata/cube_att.drc", 24, 12},
        {"testdata/cube_att.obj.edgebreaker.cl10.2.2.drc", 24, 12},
        {"testdata/cube_att.obj.edgebreaker.cl4.2.2.drc", 24, 12},
        {"testdata/cube_att.obj.sequential.cl3.2.2.drc", 24, 12},
        {"testdata/cube_att_sub_o_2.drc", 26, 12},
        {"testdata/cube_att_sub_o_no_metadata.drc", 26, 12},
        {"testdata/cube_pc.drc", 24, 0},
        {"testdata/octagon_preserved.drc", 16, 6},
        {"testdata/pc_color.drc", 7733, 0},
        {"testdata/pc_kd_color.drc", 7733, 0},
        {"testdata/point_cloud_no_qp.drc", 21, 0},
        {"testdata/test_nm.obj.edgebreaker.0.10.0.drc", 99, 170},
        {"testdata/test_nm.obj.edgebreaker.0.9.1.drc", 99, 170},
        {"testdata/test_nm.obj.edgebreaker.1.0.0.drc", 99, 170},
        {"testdata/test_nm.obj.edgebreaker.1.1.0.drc", 99, 170},
        {"testdata/test_nm.obj.edgebreaker.cl10.2.2.drc", 99, 170},
        {"testdata/test_nm.obj.edgebreaker.cl4.2.2.drc", 99, 170},
        {"testdata/test_nm.obj.sequential.0.10.0.drc", 97, 170},
        {"testdata/test_nm.obj.sequential.0.9.1.drc", 97, 170},
        {"testdata/test_nm.obj.sequential.1.0.0.drc", 97, 170},
        {"testdata/test_nm.obj.sequential.1.1.0.drc", 97, 170},
        {"testdata/test_nm.obj.sequential.cl3.2.2.drc", 97, 170},
        {"testdata/test_nm_quant.0.9.0.drc", 99, 170},
    };
    size_t i;
    for (i = 0; i < sizeof d / sizeof d[0]; i++) {
        char rel[512];
        ltc_asset a;
        ltc_error err = {LTC_OK, ""};
        ltc_status s;
        snprintf(rel, sizeof rel, "drc/google-draco/%s", d[i].f);
        s = load_asset(data_path(rel), &a, &err);
        CHECK_MSG(s == LTC_OK, "%s: %s", d[i].f, err.message);
        if (s != LTC_OK)
            continue;
        CHECK(a.kind == LTC_ASSET_MESH && strcmp(a.format, "drc") == 0);
        CHECK_MSG(a.mesh.vertex_count == d[i].v && a.mesh.index_count == 3 * d[i].t, "%s: %u / %u", d[i].f,
                  a.mesh.vertex_count, a.mesh.index_count / 3);
        CHECK(ltc_mesh_validate(&a.mesh, NULL) == LTC_OK);
    }
    /* cube_att: the unit cube of cube_att.obj, normals unit length, uvs present */
    {
        ltc_asset a;
        ltc_error err = {LTC_OK, ""};
        uint32_t v;
        CHECK(load_asset(data_path("drc/google-draco/testdata/cube_att.drc"), &a, &err) == LTC_OK);
        CHECK(a.mesh.normals && a.mesh.uvs); /* a failed load leaves both NULL */
        for (v = 0; v < a.mesh.vertex_count && a.mesh.normals; v++) {
            const float *n = &a.mesh.normals[3 * v];
            CHECK_NEAR(sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]), 1.0, 2e-3, 0);
        }
    }
}

/* Draco must refuse corrupted and truncated bitstreams cleanly. */
static void drc_hostile(void)
{
    size_t n, cut, i;
    unsigned char *d = (unsigned char *)read_file(data_path("drc/google-draco/testdata/car.drc"), &n);
    ltc_test_rng rng;
    CHECK(d != NULL);
    if (!d)
        return;
    for (cut = 0; cut < n; cut += n / 53 + 1) {
        ltc_mesh m;
        ltc_error err = {LTC_OK, ""};
        ltc_status s = ltc_draco_load_mesh(d, cut, NULL, plug_arena(), &m, &err);
        CHECK_MSG(s != LTC_OK && err.message[0], "truncated at %zu loaded", cut);
    }
    rng.s = 5;
    for (i = 0; i < 200; i++) { /* random byte flips: must not crash; when they load, the mesh is valid */
        unsigned char *c = (unsigned char *)malloc(n);
        ltc_mesh m;
        ltc_error err = {LTC_OK, ""};
        int k;
        memcpy(c, d, n);
        for (k = 0; k < 4; k++)
            c[(size_t)(ltc_test_uniform(&rng) * (double)n)] ^= (unsigned char)(1u + (unsigned)(ltc_test_uniform(&rng) * 255));
        if (ltc_draco_load_mesh(c, n, NULL, plug_arena(), &m, &err) == LTC_OK)
            CHECK(ltc_mesh_validate(&m, NULL) == LTC_OK);
        else
            CHECK(err.message[0] != 0);
        free(c);
    }
    {
        ltc_load_options opt;
        ltc_mesh m;
        ltc_error err = {LTC_OK, ""};
        memset(&opt, 0, sizeof opt);
        opt.limits.max_vertices = 1000;
        CHECK(ltc_draco_load_mesh(d, n, &opt, plug_arena(), &m, &err) == LTC_ERR_LIMIT);
    }
    free(d);
}

typedef struct model_expect {
    const char *file;
    int ok;
    unsigned v, t, prims, mats, tex;
    int draco;
} model_expect;

static void gltf_models(void)
{
    static const model_expect e[] = {
        {"gltf/Box/glTF-Binary/Box.glb", 1, 24, 12, 1, 1, 0, 0},
        {"gltf/Box/glTF-Draco-Binary/Box_Draco.glb", 1, 24, 12, 1, 1, 0, 1},
        {"gltf/Box/glTF-Draco/BoxDraco.gltf", 1, 24, 12, 1, 1, 0, 1},
        {"gltf/Box/glTF-Embedded/Box.gltf", 1, 24, 12, 1, 1, 0, 0},
        {"gltf/Box/glTF/Box.gltf", 1, 24, 12, 1, 1, 0, 0},
        {"gltf/BoxMeta/glTF-Draco/BoxMetaDraco.gltf", 1, 36, 12, 1, 1, 2, 1},
        {"gltf/BoxMeta/glTF/BoxMeta.gltf", 1, 36, 12, 1, 1, 2, 0},
        {"gltf/BoxTextured/glTF-Binary/BoxTextured.glb", 1, 24, 12, 1, 1, 1, 0},
        {"gltf/BoxTextured/glTF/BoxTextured.gltf", 1, 24, 12, 1, 1, 1, 0},
        {"gltf/DracoSparseMesh/glTF-Draco/DracoSparseMesh.gltf", 1, 62, 102, 1, 0, 0, 1},
        {"gltf/Sphere/glTF/sphere.gltf", 1, 231, 224, 1, 1, 2, 0},
        {"blender/sphere_tiles/mesh.glb", 1, 4751, 9024, 1, 0, 0, 0},
        {"blender/sphere_tiles/gt.glb", 1, 4751, 9024, 1, 1, 2, 0},
        {"blender/suzanne_tiles/mesh.glb", 1, 8157, 15744, 1, 0, 0, 0},
        {"blender/suzanne_tiles/gt.glb", 1, 8157, 15744, 1, 1, 2, 0},
        /* tinygltf's own expectations: the four BoundsChecking files fail, these two load */
        {"gltf-regression/tinygltf/models/BoundsChecking/integer-out-of-bounds.gltf", 0, 0, 0, 0, 0, 0, 0},
        {"gltf-regression/tinygltf/models/BoundsChecking/invalid-buffer-index.gltf", 0, 0, 0, 0, 0, 0, 0},
        {"gltf-regression/tinygltf/models/BoundsChecking/invalid-buffer-view-index.gltf", 0, 0, 0, 0, 0, 0, 0},
        {"gltf-regression/tinygltf/models/BoundsChecking/invalid-primitive-indices.gltf", 0, 0, 0, 0, 0, 0, 0},
        {"gltf-regression/tinygltf/tests/issue-492.glb", 1, 0, 0, 0, 0, 0, 0},
        {"gltf-regression/tinygltf/models/regression/zero-sized-bin-chunk-issue-440.glb", 1, 3, 1, 1, 1, 0, 0},
        /* assimp's regression files */
        {"gltf-regression/assimp/test/models/glTF2/BoxBadNormals-glTF-Binary/BoxBadNormals.glb", 1, 24, 12, 1, 1, 0, 0},
        {"gltf-regression/assimp/test/models/glTF2/BoxWithInfinites-glTF-Binary/BoxWithInfinites.glb", 0, 0, 0, 0, 0, 0, 0},
        {"gltf-regression/assimp/test/models/glTF2/IndexOutOfRange/AllIndicesOutOfRange.gltf", 0, 0, 0, 0, 0, 0, 0},
        {"gltf-regression/assimp/test/models/glTF2/IndexOutOfRange/IndexOutOfRange.gltf", 0, 0, 0, 0, 0, 0, 0},
        {"gltf-regression/assimp/test/models/glTF2/MissingBin/BoxTextured.gltf", 0, 0, 0, 0, 0, 0, 0},
        {"gltf-regression/assimp/test/models/glTF2/RecursiveNodes/RecursiveNodes.gltf", 0, 0, 0, 0, 0, 0, 0},
        {"gltf-regression/assimp/test/models/glTF2/SchemaFailures/sceneWrongType.gltf", 0, 0, 0, 0, 0, 0, 0},
        {"gltf-regression/assimp/test/models/glTF2/TestNoRootNode/NoScene.gltf", 1, 0, 0, 0, 0, 0, 0},
        {"gltf-regression/assimp/test/models/glTF2/TestNoRootNode/SceneWithoutNodes.gltf", 1, 0, 0, 0, 0, 0, 0},
        {"gltf-regression/tinygltf/tests/issue-416.gltf", 1, 0, 0, 0, 0, 1, 0},
    };
    size_t i;
    for (i = 0; i < sizeof e / sizeof e[0]; i++) {
        ltc_asset a;
        ltc_error err = {LTC_OK, ""};
        ltc_status s = load_asset(data_path(e[i].file), &a, &err);
        if (!e[i].ok) {
            CHECK_MSG(s != LTC_OK, "%s loaded, expected a failure", e[i].file);
            CHECK_MSG(err.message[0] != 0, "%s: failure without a message", e[i].file);
            continue;
        }
        CHECK_MSG(s == LTC_OK, "%s: %s", e[i].file, err.message);
        if (s != LTC_OK)
            continue;
        CHECK_MSG(a.mesh.vertex_count == e[i].v && a.mesh.index_count == 3 * e[i].t &&
                      a.mesh.primitive_count == e[i].prims && a.mesh.material_count == e[i].mats &&
                      a.mesh.texture_count == e[i].tex,
                  "%s: %u v %u t %u p %u m %u tex", e[i].file, a.mesh.vertex_count, a.mesh.index_count / 3,
                  a.mesh.primitive_count, a.mesh.material_count, a.mesh.texture_count);
        CHECK_MSG((strstr(a.format, "draco") != NULL) == (e[i].draco != 0), "%s: format %s", e[i].file, a.format);
        CHECK(ltc_mesh_validate(&a.mesh, NULL) == LTC_OK);
    }
}

/* The wrongTypes variants of BoxTextured: tinygltf 2.7 is lenient with some; whatever it does, the result is a
 * status with a message or a valid mesh -- never a crash. */
static void gltf_wrong_types(void)
{
    static const char *f[] = {"badArray", "badExtension", "badNumber", "badObject", "badString", "badUint"};
    size_t i;
    for (i = 0; i < sizeof f / sizeof f[0]; i++) {
        char rel[256];
        ltc_asset a;
        ltc_error err = {LTC_OK, ""};
        ltc_status s;
        snprintf(rel, sizeof rel, "gltf-regression/assimp/test/models/glTF2/wrongTypes/%s.gltf", f[i]);
        s = load_asset(data_path(rel), &a, &err);
        printf("%s: %s%s%s\n", f[i], ltc_status_str(s), s ? ": " : "", s ? err.message : "");
        if (s == LTC_OK)
            CHECK(ltc_mesh_validate(&a.mesh, NULL) == LTC_OK);
        else
            CHECK(err.message[0] != 0);
    }
}

/* Every Draco triangle matches a triangle of the plain file within the quantisation step: the largest vertex
 * distance is printed and must stay below 1e-3 of the bounding-box diagonal. */
static double match_meshes(const ltc_mesh *plain, const ltc_mesh *dr)
{
    double worst = 0, diag = 0;
    uint32_t t, u, k;
    for (k = 0; k < 3; k++)
        diag += (double)(plain->bbox_max[k] - plain->bbox_min[k]) * (plain->bbox_max[k] - plain->bbox_min[k]);
    diag = sqrt(diag);
    for (t = 0; t < dr->index_count; t += 3) {
        double best = 1e300;
        for (u = 0; u < plain->index_count; u += 3) {
            /* same triangle up to rotation of its vertices */
            int r;
            for (r = 0; r < 3; r++) {
                double d = 0;
                for (k = 0; k < 3; k++) {
                    const float *a = &dr->positions[3 * dr->indices[t + k]];
                    const float *b = &plain->positions[3 * plain->indices[u + (k + (unsigned)r) % 3]];
                    double dd = sqrt((double)(a[0] - b[0]) * (a[0] - b[0]) + (double)(a[1] - b[1]) * (a[1] - b[1]) +
                                     (double)(a[2] - b[2]) * (a[2] - b[2]));
                    if (dd > d)
                        d = dd;
                }
                if (d < best)
                    best = d;
            }
        }
        if (best > worst)
            worst = best;
    }
    return worst / diag;
}

static void draco_agrees(void)
{
    static const char *pairs[][2] = {
        {"gltf/Box/glTF/Box.gltf", "gltf/Box/glTF-Draco-Binary/Box_Draco.glb"},
        {"gltf/Box/glTF/Box.gltf", "gltf/Box/glTF-Draco/BoxDraco.gltf"},
        {"gltf/BoxMeta/glTF/BoxMeta.gltf", "gltf/BoxMeta/glTF-Draco/BoxMetaDraco.gltf"},
    };
    size_t i;
    for (i = 0; i < 3; i++) {
        ltc_asset a, b;
        ltc_error err = {LTC_OK, ""};
        ltc_arena *arena = plug_arena();
        double d;
        ltc_status sa = load_asset_with(data_path(pairs[i][0]), NULL, arena, &a, &err);
        ltc_status sb = load_asset_with(data_path(pairs[i][1]), NULL, arena, &b, &err);
        CHECK(sa == LTC_OK && sb == LTC_OK);
        if (sa != LTC_OK || sb != LTC_OK || a.kind != LTC_ASSET_MESH || b.kind != LTC_ASSET_MESH)
            continue;
        CHECK(a.mesh.index_count == b.mesh.index_count);
        d = match_meshes(&a.mesh, &b.mesh);
        printf("%s vs %s: largest vertex distance %.3g of the bbox diagonal\n", pairs[i][0], pairs[i][1], d);
        CHECK(d < 1e-3);
        d = match_meshes(&b.mesh, &a.mesh);
        CHECK(d < 1e-3);
    }
}

/* ---- generated glTF files ---- */
static const char b64chars[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
static void b64(const unsigned char *in, size_t n, char *out)
{
    size_t i, o = 0;
    for (i = 0; i < n; i += 3) {
        unsigned v = (unsigned)in[i] << 16 | (i + 1 < n ? (unsigned)in[i + 1] << 8 : 0u) | (i + 2 < n ? in[i + 2] : 0u);
        out[o++] = b64chars[(v >> 18) & 63];
        out[o++] = b64chars[(v >> 12) & 63];
        out[o++] = i + 1 < n ? b64chars[(v >> 6) & 63] : '=';
        out[o++] = i + 2 < n ? b64chars[v & 63] : '=';
    }
    out[o] = 0;
}

/* A quad (4 vertices) in the glTF xy plane drawn with the given mode and index type, under a node with a
 * translation / rotation / scale, inside a parent node with a translation. */
static ltc_status make_gltf(int mode, int ctype, ltc_mesh *out, ltc_error *err)
{
    static const float pos[12] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
    static const unsigned tri_idx[6] = {0, 1, 2, 0, 2, 3}, strip_idx[4] = {0, 1, 3, 2}, fan_idx[4] = {0, 1, 2, 3};
    const unsigned *idx = mode == 4 ? tri_idx : mode == 5 ? strip_idx : fan_idx;
    size_t ni = mode == 4 ? 6 : 4, isz = ctype == 5121 ? 1 : ctype == 5123 ? 2 : 4, i, n;
    unsigned char buf[48 + 24];
    char b[200], json[4096];
    memcpy(buf, pos, 48);
    for (i = 0; i < ni; i++) {
        unsigned v = idx[i];
        memcpy(buf + 48 + i * isz, &v, isz); /* little endian */
    }
    n = 48 + ni * isz;
    b64(buf, n, b);
    snprintf(json, sizeof json,
             "{\"asset\":{\"version\":\"2.0\"},\"scene\":0,\"scenes\":[{\"nodes\":[0]}],"
             "\"nodes\":[{\"translation\":[10,0,0],\"children\":[1]},"
             "{\"translation\":[0,0,5],\"rotation\":[0,0,0.70710678,0.70710678],\"scale\":[2,2,2],\"mesh\":0}],"
             "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":1,\"mode\":%d}]}],"
             "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":4,\"type\":\"VEC3\","
             "\"min\":[0,0,0],\"max\":[1,1,0]},"
             "{\"bufferView\":1,\"componentType\":%d,\"count\":%zu,\"type\":\"SCALAR\"}],"
             "\"bufferViews\":[{\"buffer\":0,\"byteOffset\":0,\"byteLength\":48},"
             "{\"buffer\":0,\"byteOffset\":48,\"byteLength\":%zu}],"
             "\"buffers\":[{\"byteLength\":%zu,\"uri\":\"data:application/octet-stream;base64,%s\"}]}",
             mode, ctype, ni, ni * isz, n, b);
    return ltc_gltf_load_memory(json, strlen(json), NULL, NULL, plug_arena(), out, NULL, err);
}

static void gltf_transforms(void)
{
    static const int modes[] = {4, 5, 6}, ctypes[] = {5121, 5123, 5125};
    size_t mi, ci;
    for (mi = 0; mi < 3; mi++)
        for (ci = 0; ci < 3; ci++) {
            ltc_mesh m;
            ltc_error err = {LTC_OK, ""};
            uint32_t v, t;
            ltc_status s = make_gltf(modes[mi], ctypes[ci], &m, &err);
            CHECK_MSG(s == LTC_OK, "mode %d ctype %d: %s", modes[mi], ctypes[ci], err.message);
            if (s != LTC_OK)
                continue;
            CHECK(m.vertex_count == 4 && m.index_count == 6);
            /* glTF point p: world_gl = (10,0,0) + (0,0,5) + Rz(90deg) * 2p ; Rz(90) (x,y) -> (-y, x);
             * then (x, y, z) -> (x, -z, y) */
            for (v = 0; v < 4; v++) {
                static const float pos[12] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
                double gx = 10 - 2 * pos[3 * v + 1], gy = 2 * pos[3 * v], gz = 5;
                CHECK_NEAR(m.positions[3 * v + 0], gx, 1e-5, 0);
                CHECK_NEAR(m.positions[3 * v + 1], -gz, 1e-5, 0);
                CHECK_NEAR(m.positions[3 * v + 2], gy, 1e-5, 0);
            }
            /* both triangles keep the quad's orientation: world normal = (0,-1,0)... of glTF +z = world -y */
            for (t = 0; t < 6; t += 3) {
                const float *a = &m.positions[3 * m.indices[t]], *b = &m.positions[3 * m.indices[t + 1]],
                            *c = &m.positions[3 * m.indices[t + 2]];
                double e1[3], e2[3], ny;
                int k;
                for (k = 0; k < 3; k++) {
                    e1[k] = b[k] - a[k];
                    e2[k] = c[k] - a[k];
                }
                ny = e1[2] * e2[0] - e1[0] * e2[2];
                CHECK_MSG(ny < 0, "mode %d triangle %u flipped", modes[mi], t / 3);
            }
        }
}

static void write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "wb");
    CHECK(f != NULL);
    if (f) {
        fputs(text, f);
        fclose(f);
    }
}

/* External URIs: inside the folder they load, outside (.. or absolute) they are refused by name. */
static void gltf_uri_containment(void)
{
    char dir[1024], path[1100], bin[1100];
    ltc_asset a;
    ltc_error err = {LTC_OK, ""};
    static const float tri[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    FILE *f;
    const char *fmt = "{\"asset\":{\"version\":\"2.0\"},\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0}}]}],"
                      "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"}],"
                      "\"bufferViews\":[{\"buffer\":0,\"byteLength\":36}],"
                      "\"buffers\":[{\"byteLength\":36,\"uri\":\"%s\"}]}";
    char json[4096];
    snprintf(dir, sizeof dir, "%s/uri", LTC_TEST_OUT_DIR);
    snprintf(bin, sizeof bin, "%s/tri.bin", dir);
    {
        char cmd[1200];
        snprintf(cmd, sizeof cmd, "mkdir -p '%s/sub'", dir);
        CHECK(system(cmd) == 0);
    }
    f = fopen(bin, "wb");
    CHECK(f != NULL);
    if (!f)
        return;
    fwrite(tri, 1, sizeof tri, f);
    fclose(f);
    snprintf(path, sizeof path, "%s/ok.gltf", dir);
    snprintf(json, sizeof json, fmt, "tri.bin");
    write_text(path, json);
    CHECK_MSG(load_asset(path, &a, &err) == LTC_OK, "%s", err.message);
    CHECK(a.mesh.vertex_count == 3);
    snprintf(path, sizeof path, "%s/sub/up.gltf", dir);
    snprintf(json, sizeof json, fmt, "../tri.bin");
    write_text(path, json);
    CHECK(load_asset(path, &a, &err) != LTC_OK);
    CHECK_MSG(strstr(err.message, "../tri.bin") && strstr(err.message, "refused"), "%s", err.message);
    snprintf(path, sizeof path, "%s/abs.gltf", dir);
    snprintf(json, sizeof json, fmt, bin);
    write_text(path, json);
    CHECK(load_asset(path, &a, &err) != LTC_OK);
    CHECK_MSG(strstr(err.message, "refused") != NULL, "%s", err.message);
    /* the same external file referenced again and again: the bytes of all external files count together */
    {
        static unsigned char big[1000];
        ltc_load_options opt;
        char many[2048];
        FILE *g;
        snprintf(path, sizeof path, "%s/big.bin", dir);
        g = fopen(path, "wb");
        CHECK(g != NULL);
        if (g) {
            fwrite(big, 1, sizeof big, g);
            fclose(g);
        }
        snprintf(many, sizeof many, "{\"asset\":{\"version\":\"2.0\"},\"buffers\":["
                 "{\"byteLength\":1000,\"uri\":\"big.bin\"},{\"byteLength\":1000,\"uri\":\"big.bin\"},"
                 "{\"byteLength\":1000,\"uri\":\"big.bin\"},{\"byteLength\":1000,\"uri\":\"big.bin\"}]}");
        snprintf(path, sizeof path, "%s/many.gltf", dir);
        write_text(path, many);
        CHECK_MSG(load_asset(path, &a, &err) == LTC_OK, "%s", err.message);
        memset(&opt, 0, sizeof opt);
        opt.limits.max_file_bytes = 2500;
        CHECK(ltc_load_file(plug_registry(), path, &opt, plug_arena(), &a, &err) != LTC_OK);
        CHECK_MSG(strstr(err.message, "limit") != NULL, "%s", err.message);
    }
    /* from memory there is no folder at all */
    snprintf(json, sizeof json, fmt, "tri.bin");
    CHECK(ltc_gltf_load_memory(json, strlen(json), NULL, NULL, plug_arena(), &a.mesh, NULL, &err) != LTC_OK);
    CHECK(ltc_path_is_contained("a/b.bin") && ltc_path_is_contained("a/../b.bin") && ltc_path_is_contained("./b"));
    CHECK(!ltc_path_is_contained("../b") && !ltc_path_is_contained("a/../../b") && !ltc_path_is_contained("/etc/x") &&
          !ltc_path_is_contained("") && !ltc_path_is_contained("a\\..\\..\\b") && !ltc_path_is_contained("a/.."));
}

/* Hostile GLB containers: chunk lengths that overflow, truncation, nesting bombs. */
static void gltf_hostile(void)
{
    size_t n, cut;
    unsigned char *d = (unsigned char *)read_file(data_path("gltf/BoxTextured/glTF-Binary/BoxTextured.glb"), &n);
    ltc_mesh m;
    ltc_error err = {LTC_OK, ""};
    CHECK(d != NULL);
    if (!d)
        return;
    for (cut = 0; cut < n; cut += 37) {
        ltc_status s = ltc_gltf_load_memory(d, cut, NULL, NULL, plug_arena(), &m, NULL, &err);
        CHECK_MSG(s != LTC_OK && err.message[0], "cut at %zu loaded", cut);
    }
    {
        unsigned char *c = (unsigned char *)malloc(n);
        memcpy(c, d, n);
        c[12] = 0xf0; c[13] = 0xff; c[14] = 0xff; c[15] = 0xff; /* JSON chunk length 0xfffffff0: 20 + len wraps */
        CHECK(ltc_gltf_load_memory(c, n, NULL, NULL, plug_arena(), &m, NULL, &err) == LTC_ERR_FORMAT);
        memcpy(c, d, n);
        c[8] = 0xff; c[9] = 0xff; c[10] = 0xff; c[11] = 0x7f; /* total length beyond the file */
        CHECK(ltc_gltf_load_memory(c, n, NULL, NULL, plug_arena(), &m, NULL, &err) == LTC_ERR_FORMAT);
        free(c);
    }
    {
        size_t depth = 100000, i;
        char *j = (char *)malloc(2 * depth + 64);
        strcpy(j, "{\"asset\":{\"version\":\"2.0\"},\"extras\":");
        n = strlen(j);
        for (i = 0; i < depth; i++)
            j[n++] = '[';
        for (i = 0; i < depth; i++)
            j[n++] = ']';
        j[n++] = '}';
        CHECK(ltc_gltf_load_memory(j, n, NULL, NULL, plug_arena(), &m, NULL, &err) == LTC_ERR_LIMIT);
        free(j);
    }
    {
        ltc_load_options opt;
        ltc_asset a;
        memset(&opt, 0, sizeof opt);
        opt.limits.max_vertices = 10; /* Box has 24 */
        CHECK(load_asset_with(data_path("gltf/Box/glTF-Binary/Box.glb"), &opt, plug_arena(), &a, &err) == LTC_ERR_LIMIT);
    }
    free(d);
}

static int images_equal(const ltc_image *a, const ltc_image *b)
{
    size_t n = (size_t)a->width * a->height * a->channels;
    return a->width == b->width && a->height == b->height && a->channels == b->channels &&
           memcmp(a->data, b->data, n * sizeof(float)) == 0;
}

/* the largest difference of two images' samples (2 for different sizes) */
static double images_max_diff(const ltc_image *a, const ltc_image *b)
{
    size_t n = (size_t)a->width * a->height * a->channels, i;
    double m = 0.0;
    if (a->width != b->width || a->height != b->height || a->channels != b->channels)
        return 2.0;
    for (i = 0; i < n; i++)
        m = fabs((double)a->data[i] - b->data[i]) > m ? fabs((double)a->data[i] - b->data[i]) : m;
    return m;
}

/* .glb write -> read keeps the mesh (bit for bit: the frame mapping only moves and negates) and the
 * textures (8-bit code values, exact; the writer's PNGs are 8-bit, so a 16-bit texture -- gt.glb's
 * metallic-roughness -- comes back rounded to the nearest 8-bit code). */
static void glb_roundtrip(void)
{
    static const char *files[] = {"blender/sphere_tiles/gt.glb", "gltf/BoxTextured/glTF/BoxTextured.gltf",
                                  "gltf/Box/glTF-Draco-Binary/Box_Draco.glb", "gltf/Sphere/glTF/sphere.gltf"};
    size_t f;
    for (f = 0; f < 4; f++) {
        ltc_asset a, b;
        ltc_error err = {LTC_OK, ""};
        char out[1024];
        uint32_t i;
        ltc_arena *arena = plug_arena();
        ltc_status s = load_asset_with(data_path(files[f]), NULL, arena, &a, &err);
        CHECK_MSG(s == LTC_OK, "%s: %s", files[f], err.message);
        if (s != LTC_OK)
            continue;
        snprintf(out, sizeof out, "%s/roundtrip_%zu.glb", LTC_TEST_OUT_DIR, f);
        CHECK_MSG(ltc_write_file(plug_registry(), "gltf", &a, NULL, out, &err) == LTC_OK, "%s", err.message);
        s = load_asset_with(out, NULL, arena, &b, &err);
        CHECK_MSG(s == LTC_OK, "%s: %s", out, err.message);
        if (s != LTC_OK)
            continue;
        CHECK(strcmp(b.format, "glb") == 0);
        CHECK(a.mesh.vertex_count == b.mesh.vertex_count && a.mesh.index_count == b.mesh.index_count &&
              a.mesh.primitive_count == b.mesh.primitive_count && a.mesh.material_count == b.mesh.material_count &&
              a.mesh.texture_count == b.mesh.texture_count);
        if (a.mesh.vertex_count != b.mesh.vertex_count || a.mesh.index_count != b.mesh.index_count)
            continue;
        CHECK(memcmp(a.mesh.positions, b.mesh.positions, 12u * a.mesh.vertex_count) == 0);
        CHECK(memcmp(a.mesh.indices, b.mesh.indices, 4u * a.mesh.index_count) == 0);
        if (a.mesh.normals) { /* renormalised on every load: equal to float rounding */
            CHECK(b.mesh.normals != NULL);
            for (i = 0; b.mesh.normals && i < 3 * a.mesh.vertex_count; i++)
                CHECK_NEAR(a.mesh.normals[i], b.mesh.normals[i], 1e-6, 0);
        }
        if (a.mesh.uvs)
            CHECK(b.mesh.uvs && memcmp(a.mesh.uvs, b.mesh.uvs, 8u * a.mesh.vertex_count) == 0);
        for (i = 0; i < a.mesh.texture_count && a.mesh.texture_count == b.mesh.texture_count; i++) {
            int sixteen_bit = f == 0 && i == 1;
            CHECK_MSG(sixteen_bit ? images_max_diff(&a.mesh.textures[i], &b.mesh.textures[i]) <= 0.5 / 255.0 + 1e-6
                                  : images_equal(&a.mesh.textures[i], &b.mesh.textures[i]),
                      "%s texture %u", files[f], i);
        }
        for (i = 0; i < a.mesh.material_count && a.mesh.material_count == b.mesh.material_count; i++) {
            const ltc_material *x = &a.mesh.materials[i], *y = &b.mesh.materials[i];
            CHECK(x->metallic == y->metallic && x->roughness == y->roughness &&
                  memcmp(x->base_color, y->base_color, sizeof x->base_color) == 0 &&
                  x->base_color_texture.image == y->base_color_texture.image &&
                  x->metallic_roughness_texture.image == y->metallic_roughness_texture.image);
            /* the samplers' wrap modes come back */
            CHECK_MSG(x->base_color_texture.image < 0 || (x->base_color_texture.wrap_s == y->base_color_texture.wrap_s &&
                                                           x->base_color_texture.wrap_t == y->base_color_texture.wrap_t),
                      "%s material %u: wrap %u %u came back as %u %u", files[f], i, x->base_color_texture.wrap_s,
                      x->base_color_texture.wrap_t, y->base_color_texture.wrap_s, y->base_color_texture.wrap_t);
        }
    }
    /* a clamped v axis survives the round trip (one sampler per texture, from its first reference) */
    {
        ltc_asset a, b;
        ltc_error err = {LTC_OK, ""};
        char out[1024];
        ltc_arena *arena = plug_arena();
        ltc_status s = load_asset_with(data_path(files[0]), NULL, arena, &a, &err);
        CHECK_MSG(s == LTC_OK, "%s: %s", files[0], err.message);
        if (s != LTC_OK || a.mesh.material_count == 0)
            return;
        a.mesh.materials[0].base_color_texture.wrap_t = LTC_WRAP_CLAMP_TO_EDGE;
        a.mesh.materials[0].metallic_roughness_texture.wrap_s = LTC_WRAP_MIRRORED_REPEAT;
        snprintf(out, sizeof out, "%s/roundtrip_wrap.glb", LTC_TEST_OUT_DIR);
        CHECK_MSG(ltc_write_file(plug_registry(), "gltf", &a, NULL, out, &err) == LTC_OK, "%s", err.message);
        s = load_asset_with(out, NULL, arena, &b, &err);
        CHECK_MSG(s == LTC_OK && b.mesh.material_count == 1, "%s: %s", out, err.message);
        if (s != LTC_OK || b.mesh.material_count == 0)
            return;
        CHECK(b.mesh.materials[0].base_color_texture.wrap_s == LTC_WRAP_REPEAT &&
              b.mesh.materials[0].base_color_texture.wrap_t == LTC_WRAP_CLAMP_TO_EDGE);
        CHECK(b.mesh.materials[0].metallic_roughness_texture.wrap_s == LTC_WRAP_MIRRORED_REPEAT &&
              b.mesh.materials[0].metallic_roughness_texture.wrap_t == LTC_WRAP_REPEAT);
    }
}

/* the JSON chunk of a .glb as a NUL-terminated string (malloc'd), NULL if it is not one */
static char *glb_json(const unsigned char *d, size_t n)
{
    uint32_t len;
    char *j;
    if (n < 20 || memcmp(d, "glTF", 4) != 0)
        return NULL;
    len = (uint32_t)d[12] | (uint32_t)d[13] << 8 | (uint32_t)d[14] << 16 | (uint32_t)d[15] << 24;
    if (len > n - 20)
        return NULL;
    j = (char *)malloc(len + 1u);
    memcpy(j, d + 20, len);
    j[len] = 0;
    return j;
}

/* The per-vertex material survives .glb write -> read bit for bit: a made mesh of three primitives (both
 * attributes; colours only; neither) with values outside [0, 1] too, and sphere_tiles/mesh.glb with
 * ltc_mesh_add_vertex_material's arrays filled with random values. The file holds COLOR_0 as VEC4 float and
 * _ROUGHNESS / _METALLIC as SCALAR float. */
static void glb_vertex_material(void)
{
    ltc_arena *arena = plug_arena();
    ltc_test_rng rng;
    int which;
    rng.s = 11;
    for (which = 0; which < 2; which++) {
        ltc_asset a, b;
        ltc_error err = {LTC_OK, ""};
        char out[1024], *json;
        unsigned char *bytes;
        size_t n, k;
        uint32_t v, p;
        memset(&a, 0, sizeof a);
        if (which == 0) {
            static const float pos[10][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {2, 0, 0},
                                             {3, 0, 0}, {2, 1, 0}, {4, 0, 0}, {5, 0, 0}, {4, 1, 0}};
            static const uint32_t idx[12] = {0, 1, 2, 0, 2, 3, 4, 5, 6, 7, 8, 9};
            ltc_mesh *m = &a.mesh;
            a.kind = LTC_ASSET_MESH;
            CHECK(ltc_mesh_alloc(m, arena, 10, 12, 3, 1, 0, 1, 0, &err) == LTC_OK);
            memcpy(m->positions, pos, sizeof pos);
            memcpy(m->indices, idx, sizeof idx);
            for (v = 0; v < 10; v++)
                m->normals[3 * v + 2] = 1.0f;
            m->primitives[0].vertex_count = 4, m->primitives[0].index_count = 6;
            m->primitives[1].first_vertex = 4, m->primitives[1].vertex_count = 3;
            m->primitives[1].first_index = 6, m->primitives[1].index_count = 3;
            m->primitives[2].first_vertex = 7, m->primitives[2].vertex_count = 3;
            m->primitives[2].first_index = 9, m->primitives[2].index_count = 3;
            for (p = 0; p < 3; p++)
                m->primitives[p].has_normals = 1, m->primitives[p].material = 0;
            ltc_mesh_update_bounds(m);
        } else {
            CHECK_MSG(load_asset_with(data_path("blender/sphere_tiles/mesh.glb"), NULL, arena, &a, &err) == LTC_OK,
                      "%s", err.message);
            CHECK(a.mesh.colors == NULL && a.mesh.roughness_metallic == NULL);
        }
        CHECK_MSG(ltc_mesh_add_vertex_material(&a.mesh, arena, &err) == LTC_OK, "%s", err.message);
        if (!a.mesh.colors || !a.mesh.roughness_metallic)
            continue;
        for (k = 0; k < 4u * a.mesh.vertex_count; k++)
            a.mesh.colors[k] = (float)(1.5 * ltc_test_uniform(&rng) - 0.25);
        for (k = 0; k < 2u * a.mesh.vertex_count; k++)
            a.mesh.roughness_metallic[k] = (float)ltc_test_uniform(&rng);
        if (which == 0) {
            a.mesh.primitives[1].has_roughness_metallic = 0;
            a.mesh.primitives[2].has_colors = a.mesh.primitives[2].has_roughness_metallic = 0;
            for (v = 4; v < 10; v++) /* what a loader leaves where the flag is 0 */
                a.mesh.roughness_metallic[2 * v] = a.mesh.roughness_metallic[2 * v + 1] = 1.0f;
            for (k = 4 * 7; k < 40; k++)
                a.mesh.colors[k] = 1.0f;
        }
        snprintf(out, sizeof out, "%s/vertex_material_%d.glb", LTC_TEST_OUT_DIR, which);
        CHECK_MSG(ltc_write_file(plug_registry(), "gltf", &a, NULL, out, &err) == LTC_OK, "%s", err.message);
        bytes = (unsigned char *)read_file(out, &n);
        json = bytes ? glb_json(bytes, n) : NULL;
        CHECK(json && strstr(json, "\"COLOR_0\"") && strstr(json, "\"_ROUGHNESS\"") && strstr(json, "\"_METALLIC\"") &&
              strstr(json, "\"VEC4\""));
        free(json);
        free(bytes);
        CHECK_MSG(load_asset_with(out, NULL, arena, &b, &err) == LTC_OK, "%s: %s", out, err.message);
        CHECK(b.mesh.vertex_count == a.mesh.vertex_count && b.mesh.primitive_count == a.mesh.primitive_count);
        CHECK(b.mesh.colors && b.mesh.roughness_metallic);
        if (b.mesh.vertex_count != a.mesh.vertex_count || b.mesh.primitive_count != a.mesh.primitive_count ||
            !b.mesh.colors || !b.mesh.roughness_metallic)
            continue;
        CHECK(memcmp(a.mesh.colors, b.mesh.colors, 16u * a.mesh.vertex_count) == 0);
        CHECK(memcmp(a.mesh.roughness_metallic, b.mesh.roughness_metallic, 8u * a.mesh.vertex_count) == 0);
        for (k = 0; k < 3u * a.mesh.vertex_count; k++) /* equal (a zero may come back as -0: y -> -z -> y) */
            CHECK(a.mesh.positions[k] == b.mesh.positions[k]);
        for (p = 0; p < a.mesh.primitive_count; p++)
            CHECK_MSG(a.mesh.primitives[p].has_colors == b.mesh.primitives[p].has_colors &&
                          a.mesh.primitives[p].has_roughness_metallic == b.mesh.primitives[p].has_roughness_metallic,
                      "mesh %d primitive %u: flags %u %u came back as %u %u", which, p, a.mesh.primitives[p].has_colors,
                      a.mesh.primitives[p].has_roughness_metallic, b.mesh.primitives[p].has_colors,
                      b.mesh.primitives[p].has_roughness_metallic);
    }
    /* a mesh without them writes none and reads back without them */
    {
        ltc_asset a, b;
        ltc_error err = {LTC_OK, ""};
        char out[1024];
        CHECK(load_asset_with(data_path("gltf/Box/glTF/Box.gltf"), NULL, arena, &a, &err) == LTC_OK);
        snprintf(out, sizeof out, "%s/vertex_material_none.glb", LTC_TEST_OUT_DIR);
        CHECK_MSG(ltc_write_file(plug_registry(), "gltf", &a, NULL, out, &err) == LTC_OK, "%s", err.message);
        memset(&b, 0, sizeof b); /* a failed load leaves it as it was: no primitive to look at */
        CHECK(load_asset_with(out, NULL, arena, &b, &err) == LTC_OK);
        CHECK(b.mesh.colors == NULL && b.mesh.roughness_metallic == NULL && b.mesh.primitive_count > 0 &&
              !b.mesh.primitives[0].has_colors);
    }
}

/* gt.glb's textures are the dataset's PNG files: the same code values. */
static void textures_match_png(void)
{
    ltc_asset a;
    ltc_image p;
    ltc_error err = {LTC_OK, ""};
    size_t n;
    void *d;
    ltc_arena *arena = plug_arena();
    int found = 0;
    uint32_t t;
    CHECK(load_asset_with(data_path("blender/sphere_tiles/gt.glb"), NULL, arena, &a, &err) == LTC_OK);
    d = read_file(data_path("blender/sphere_tiles/gt_basecolor.png"), &n);
    memset(&p, 0, sizeof p);
    CHECK(d && ltc_png_load_memory(d, n, LTC_PNG_CODE_VALUES, NULL, arena, &p, &err) == LTC_OK);
    for (t = 0; p.data && t < a.mesh.texture_count; t++)
        found |= images_equal(&a.mesh.textures[t], &p);
    CHECK(found);
    CHECK(a.mesh.material_count == 1 && a.mesh.materials[0].base_color_texture.image >= 0); /* 0 when not loaded */
    free(d);
}

static void png_roundtrip(void)
{
    uint32_t c;
    for (c = 1; c <= 4; c++) {
        ltc_arena *arena = plug_arena();
        ltc_image img, back, lin;
        void *png = NULL;
        size_t n = 0, i;
        ltc_error err = {LTC_OK, ""};
        CHECK(ltc_image_alloc(&img, arena, 37, 23, c, NULL) == LTC_OK);
        for (i = 0; i < 37u * 23u * c; i++)
            img.data[i] = (float)((i * 7919u) % 256u) / 255.0f;
        CHECK(ltc_png_encode(&img, &png, &n, &err) == LTC_OK);
        CHECK(ltc_png_load_memory(png, n, LTC_PNG_CODE_VALUES, NULL, arena, &back, &err) == LTC_OK);
        CHECK(images_equal(&img, &back));
        CHECK(back.encoding == LTC_IMAGE_SRGB);
        CHECK(ltc_png_load_memory(png, n, LTC_PNG_LINEARIZE, NULL, arena, &lin, &err) == LTC_OK);
        for (i = 0; i < 37u * 23u * c; i++) {
            int alpha = (c == 2 && i % 2 == 1) || (c == 4 && i % 4 == 3);
            double v = img.data[i], want = alpha ? v : (v <= 0.04045 ? v / 12.92 : pow((v + 0.055) / 1.055, 2.4));
            CHECK_NEAR(lin.data[i], want, 1e-6, 1e-5);
        }
        free(png);
        /* corrupt: truncated */
        CHECK(ltc_png_load_memory(png ? "\x89PNG\r\n\x1a\n\0\0" : "", 10, LTC_PNG_CODE_VALUES, NULL, arena, &back, &err) != LTC_OK);
    }
}

static void registry_rules(void)
{
    ltc_registry r;
    ltc_error err = {LTC_OK, ""};
    ltc_plugin fake;
    static const unsigned char exr_magic[4] = {0x76, 0x2f, 0x31, 0x01};
    uint32_t i;
    ltc_registry_init(&r);
    CHECK(ltc_plugins_register_all(&r, &err) == LTC_OK);
    CHECK(r.count == 9);
    CHECK(ltc_registry_add(&r, ltc_plugin_exr(), &err) == LTC_ERR_INVALID_ARG); /* duplicate name */
    fake = *ltc_plugin_exr();
    fake.version = LTC_PLUGIN_ABI_VERSION + 1;
    fake.name = "future";
    CHECK(ltc_registry_add(&r, &fake, &err) == LTC_ERR_VERSION);
    fake.version = LTC_PLUGIN_ABI_VERSION;
    fake.probe = NULL;
    CHECK(ltc_registry_add(&r, &fake, &err) == LTC_ERR_INVALID_ARG);
    CHECK(strcmp(ltc_registry_probe(&r, exr_magic, 4, NULL, 0)->name, "exr") == 0);
    CHECK(strcmp(ltc_registry_probe(&r, "glTF", 4, NULL, 0)->name, "gltf") == 0);
    CHECK(strcmp(ltc_registry_probe(&r, "DRACO", 5, NULL, 0)->name, "draco") == 0);
    CHECK(strcmp(ltc_registry_probe(&r, "{", 1, "x/transforms_train.json", 0)->name, "nerf") == 0);
    CHECK(strcmp(ltc_registry_probe(&r, "{", 1, "x/model.gltf", 0)->name, "gltf") == 0);
    CHECK(ltc_registry_probe(&r, "hello", 5, "x.txt", 0) == NULL);
    CHECK(ltc_registry_writer(&r, LTC_ASSET_MESH, NULL) == ltc_plugin_gltf());
    CHECK(ltc_registry_writer(&r, LTC_ASSET_IMAGE, "png") == ltc_plugin_png());
    CHECK(ltc_registry_find(&r, "nerf") != NULL && ltc_registry_find(&r, "nope") == NULL);
    /* full registry */
    fake = *ltc_plugin_exr();
    for (i = r.count; i < LTC_REGISTRY_MAX; i++) {
        static char names[LTC_REGISTRY_MAX][8];
        static ltc_plugin copies[LTC_REGISTRY_MAX];
        snprintf(names[i], sizeof names[i], "p%u", i);
        copies[i] = fake;
        copies[i].name = names[i];
        CHECK(ltc_registry_add(&r, &copies[i], &err) == LTC_OK);
    }
    fake.name = "one-too-many";
    CHECK(ltc_registry_add(&r, &fake, &err) == LTC_ERR_LIMIT);
    CHECK(ltc_registry_load_memory(&r, "hello", 5, "x.txt", NULL, plug_arena(), NULL, &err) != LTC_OK);
}

/* Normals go through the same frame mapping as positions: on the unit sphere of sphere_tiles they point
 * along the position (flat-shading error at most a few degrees), and a node rotation of the generated file
 * rotates the normal too. */
static void normals_world(void)
{
    ltc_asset a;
    ltc_error err = {LTC_OK, ""};
    uint32_t v;
    double worst = 1;
    CHECK(load_asset(data_path("blender/sphere_tiles/mesh.glb"), &a, &err) == LTC_OK);
    CHECK(a.mesh.normals != NULL); /* NULL, and the loop empty, when not loaded */
    for (v = 0; a.mesh.normals && v < a.mesh.vertex_count; v++) {
        const float *p = &a.mesh.positions[3 * v], *n = &a.mesh.normals[3 * v];
        double r = sqrt((double)p[0] * p[0] + (double)p[1] * p[1] + (double)p[2] * p[2]);
        double d = (p[0] * n[0] + p[1] * n[1] + p[2] * n[2]) / r;
        if (d < worst)
            worst = d;
    }
    printf("sphere: smallest cos(normal, radial) = %.6f\n", worst);
    CHECK(worst > 0.99);
}

LTC_TEST_MAIN({"drc_counts", drc_counts}, {"drc_hostile", drc_hostile}, {"gltf_models", gltf_models},
              {"gltf_wrong_types", gltf_wrong_types}, {"draco_agrees", draco_agrees},
              {"gltf_transforms", gltf_transforms}, {"gltf_uri_containment", gltf_uri_containment},
              {"gltf_hostile", gltf_hostile}, {"glb_roundtrip", glb_roundtrip}, {"glb_vertex_material", glb_vertex_material},
              {"textures_match_png", textures_match_png}, {"png_roundtrip", png_roundtrip},
              {"registry_rules", registry_rules}, {"normals_world", normals_world})
