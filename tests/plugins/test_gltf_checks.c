/* tests/plugins/test_gltf_checks.c -- what the glTF loader refuses, what it drops with a warning, and empty
 * meshes: on glTF files made here (one triangle, data-URI buffers) and on shared regression files. These used
 * to load with exit 0 and no word: a VEC2 NORMAL read as (x, y, 0), an all-zero or zero-scale node matrix
 * (collapsed geometry, zero normals), a mesh whose "primitives" is not an array, POINTS / LINES primitives
 * dropped silently, a file without triangles. */
#include "plug_test.h"
#include "ltcir/plugin_file.h"
#include "ltcir/plugin_gltf.h"

/* the warnings of one load */
typedef struct warnings {
    char msg[8][LTC_ERROR_MESSAGE_MAX];
    int n;
} warnings;

static void on_warning(void *user, const char *message)
{
    warnings *w = (warnings *)user;
    if (w->n < 8)
        snprintf(w->msg[w->n], sizeof w->msg[0], "%s", message);
    w->n++;
}

static int warned(const warnings *w, const char *a, const char *b)
{
    int i;
    for (i = 0; i < w->n && i < 8; i++)
        if (strstr(w->msg[i], a) && (!b || strstr(w->msg[i], b)))
            return 1;
    return 0;
}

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

/* One buffer: a triangle's positions (accessor 0, VEC3), its normals (accessor 1, VEC3) and the same bytes
 * read as VEC2 (accessor 2). `nodes` and `primitives` are the JSON of those arrays. */
static ltc_status load_gltf(const char *nodes, const char *primitives, const ltc_load_options *opt, ltc_mesh *out,
                            ltc_error *err)
{
    static const float data[18] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 1, 0, 0, 1};
    static char json[8192];
    char b[200];
    b64((const unsigned char *)data, sizeof data, b);
    snprintf(json, sizeof json,
             "{\"asset\":{\"version\":\"2.0\"},\"scene\":0,\"scenes\":[{\"nodes\":[0]}],\"nodes\":%s,"
             "\"meshes\":[{\"primitives\":%s}],"
             "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\","
             "\"min\":[0,0,0],\"max\":[1,1,0]},"
             "{\"bufferView\":1,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"},"
             "{\"bufferView\":1,\"componentType\":5126,\"count\":3,\"type\":\"VEC2\"}],"
             "\"bufferViews\":[{\"buffer\":0,\"byteOffset\":0,\"byteLength\":36},"
             "{\"buffer\":0,\"byteOffset\":36,\"byteLength\":36}],"
             "\"buffers\":[{\"byteLength\":72,\"uri\":\"data:application/octet-stream;base64,%s\"}]}",
             nodes, primitives, b);
    ltc_error_clear(err);
    return ltc_gltf_load_memory(json, strlen(json), NULL, opt, plug_arena(), out, NULL, err);
}

#define ONE_NODE "[{\"mesh\":0}]"
#define TRIANGLE "{\"attributes\":{\"POSITION\":0,\"NORMAL\":1}}"

static void gltf_refused(void)
{
    static const struct {
        const char *nodes, *prims, *say1, *say2;
        ltc_status status;
    } bad[] = {
        {ONE_NODE, "[{\"attributes\":{\"POSITION\":0,\"NORMAL\":2}}]", "NORMAL accessor 2", "VEC2", LTC_ERR_FORMAT},
        {ONE_NODE, "[{\"attributes\":{\"POSITION\":2}}]", "POSITION accessor 2", "VEC2", LTC_ERR_FORMAT},
        {ONE_NODE, "[{\"attributes\":{\"POSITION\":0,\"TEXCOORD_0\":1}}]", "TEXCOORD_0 accessor 1", "VEC3",
         LTC_ERR_FORMAT},
        {"[{\"mesh\":0,\"matrix\":[0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0]}]", "[" TRIANGLE "]", "node 0", "singular",
         LTC_ERR_DEGENERATE},
        {"[{\"mesh\":0,\"matrix\":[1,0,0,0,0,1,0,0,0,0,0,0,0,0,0,1]}]", "[" TRIANGLE "]", "node 0", "singular",
         LTC_ERR_DEGENERATE},
        {"[{\"children\":[1]},{\"mesh\":0,\"scale\":[1,0,1]}]", "[" TRIANGLE "]", "node 1", "singular",
         LTC_ERR_DEGENERATE},
        {ONE_NODE, "[]", "mesh 0", "no primitives", LTC_ERR_FORMAT},
    };
    size_t i;
    for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        ltc_mesh m;
        ltc_error err;
        ltc_status s = load_gltf(bad[i].nodes, bad[i].prims, NULL, &m, &err);
        CHECK_MSG(s == bad[i].status, "case %zu: %s (%s)", i, ltc_status_str(s), err.message);
        CHECK_MSG(strstr(err.message, bad[i].say1) && strstr(err.message, bad[i].say2), "case %zu: %s", i,
                  err.message);
    }
    /* the regular forms of the same still load: a uniform tiny scale is not singular */
    {
        ltc_mesh m;
        ltc_error err;
        CHECK_MSG(load_gltf("[{\"mesh\":0,\"scale\":[1e-6,1e-6,1e-6]}]", "[" TRIANGLE "]", NULL, &m, &err) == LTC_OK,
                  "%s", err.message);
        CHECK(m.index_count == 3 && m.normals != NULL);
    }
    /* assimp's wrongTypes/badArray.gltf: "primitives" is an object, which tinygltf 2.7 reads as none */
    {
        ltc_asset a;
        ltc_error err = {LTC_OK, ""};
        ltc_status s = ltc_load_file(plug_registry(),
                                     data_path("gltf-regression/assimp/test/models/glTF2/wrongTypes/badArray.gltf"),
                                     NULL, plug_arena(), &a, &err);
        CHECK_MSG(s == LTC_ERR_FORMAT && strstr(err.message, "no primitives"), "%s: %s", ltc_status_str(s),
                  err.message);
    }
}

/* POINTS and LINES primitives are dropped, each with a warning naming it; the triangles load. */
static void gltf_dropped_warned(void)
{
    ltc_load_options opt;
    warnings w;
    ltc_mesh m;
    ltc_error err;
    memset(&opt, 0, sizeof opt);
    memset(&w, 0, sizeof w);
    opt.warning = on_warning;
    opt.warning_user = &w;
    CHECK_MSG(load_gltf(ONE_NODE, "[{\"attributes\":{\"POSITION\":0},\"mode\":0}," TRIANGLE
                        ",{\"attributes\":{\"POSITION\":0},\"mode\":1},{\"attributes\":{\"POSITION\":0},\"mode\":3}]",
                        &opt, &m, &err) == LTC_OK, "%s", err.message);
    CHECK(m.index_count == 3 && m.primitive_count == 1);
    CHECK_EQ_INT(w.n, 3);
    CHECK_MSG(warned(&w, "mesh 0 primitive 0", "POINTS primitive dropped"), "%s", w.msg[0]);
    CHECK_MSG(warned(&w, "mesh 0 primitive 2", "LINES primitive dropped"), "%s", w.msg[1]);
    CHECK_MSG(warned(&w, "mesh 0 primitive 3", "LINE_STRIP primitive dropped"), "%s", w.msg[2]);
    CHECK(!warned(&w, "no triangles", NULL));
    /* no callback: the same load, silently */
    CHECK(load_gltf(ONE_NODE, "[{\"attributes\":{\"POSITION\":0},\"mode\":0}," TRIANGLE "]", NULL, &m, &err) ==
          LTC_OK);
}

/* A file without triangles loads as an empty mesh with a warning -- for inspection -- and is refused under
 * LTC_LOAD_REQUIRE_TRIANGLES (what a renderer asks for). */
static void empty_mesh(void)
{
    static const char *const files[] = {"gltf-regression/assimp/test/models/glTF2/TestNoRootNode/NoScene.gltf",
                                        "drc/google-draco/testdata/cube_pc.drc"};
    ltc_load_options opt;
    warnings w;
    ltc_mesh m;
    ltc_error err;
    size_t i;
    memset(&opt, 0, sizeof opt);
    memset(&w, 0, sizeof w);
    opt.warning = on_warning;
    opt.warning_user = &w;
    CHECK_MSG(load_gltf(ONE_NODE, "[{\"attributes\":{\"POSITION\":0},\"mode\":1}]", &opt, &m, &err) == LTC_OK, "%s",
              err.message);
    CHECK(m.index_count == 0);
    CHECK_EQ_INT(w.n, 2);
    CHECK_MSG(warned(&w, "LINES primitive dropped", NULL), "%s", w.msg[0]);
    CHECK_MSG(warned(&w, "no triangles", "1 point / line primitive dropped"), "%s", w.msg[1]);
    opt.flags = LTC_LOAD_REQUIRE_TRIANGLES;
    CHECK(load_gltf(ONE_NODE, "[{\"attributes\":{\"POSITION\":0},\"mode\":1}]", &opt, &m, &err) == LTC_ERR_FORMAT);
    CHECK_MSG(strstr(err.message, "no triangles") != NULL, "%s", err.message);
    CHECK(load_gltf(ONE_NODE, "[" TRIANGLE "]", &opt, &m, &err) == LTC_OK && m.index_count == 3);
    for (i = 0; i < sizeof files / sizeof files[0]; i++) {
        ltc_asset a;
        const char *path = data_path(files[i]);
        memset(&w, 0, sizeof w);
        opt.flags = 0;
        ltc_error_clear(&err);
        CHECK_MSG(ltc_load_file(plug_registry(), path, &opt, plug_arena(), &a, &err) == LTC_OK, "%s: %s", files[i],
                  err.message);
        CHECK(a.kind == LTC_ASSET_MESH && a.mesh.index_count == 0);
        CHECK_MSG(w.n == 1 && warned(&w, path, "no triangles"), "%s: %d warnings: %s", files[i], w.n, w.msg[0]);
        opt.flags = LTC_LOAD_REQUIRE_TRIANGLES;
        CHECK_MSG(ltc_load_file(plug_registry(), path, &opt, plug_arena(), &a, &err) == LTC_ERR_FORMAT, "%s",
                  files[i]);
        CHECK_MSG(strstr(err.message, path) && strstr(err.message, "no triangles"), "%s", err.message);
    }
}

/* ---- the per-vertex material: COLOR_0, _ROUGHNESS, _METALLIC ---- */

static const float vm_rgba[12] = {0.1f, 0.2f, 0.3f, 0.4f, 0.5f, 0.6f, 0.7f, 0.8f, 0.9f, 1.0f, 0.25f, 0.5f};
static const unsigned char vm_u8[12] = {0, 128, 255, 51, 10, 20, 30, 40, 255, 255, 255, 255};
static const uint16_t vm_u16[12] = {0, 32768, 65535, 0, 1000, 2000, 3000, 0, 65535, 0, 1, 0}; /* stride 8 */
static const float vm_rough[3] = {0.25f, 0.5f, 0.75f}, vm_metal[3] = {0.0f, 0.125f, 1.0f};
static const float vm_rgb[9] = {0.3f, 0.6f, 0.9f, 0.1f, 0.1f, 0.1f, 1.0f, 0.0f, 0.5f};

/* One triangle (accessor 0) and its vertex attributes in every form: 1 COLOR_0 VEC4 float, 2 VEC4 normalised
 * UNSIGNED_BYTE, 3 VEC3 normalised UNSIGNED_SHORT, 4 / 5 SCALAR float (roughness / metallic), 10 VEC3 float;
 * malformed: 6 SCALAR float of count 2, 7 VEC2 float, 8 VEC4 UNSIGNED_BYTE not normalised, 9 SCALAR normalised
 * UNSIGNED_BYTE, 11 VEC4 float of count 2, 12 VEC4 normalised BYTE. `primitives` is the JSON array. */
static ltc_status load_vm(const char *primitives, const ltc_load_options *opt, ltc_mesh *out, ltc_error *err)
{
    static const float pos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    static unsigned char buf[180];
    static char json[16384], b[260];
    memcpy(buf, pos, 36);
    memcpy(buf + 36, vm_rgba, 48);
    memcpy(buf + 84, vm_u8, 12);
    memcpy(buf + 96, vm_u16, 24);
    memcpy(buf + 120, vm_rough, 12);
    memcpy(buf + 132, vm_metal, 12);
    memcpy(buf + 144, vm_rgb, 36);
    b64(buf, sizeof buf, b);
    snprintf(json, sizeof json,
             "{\"asset\":{\"version\":\"2.0\"},\"scene\":0,\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0}],"
             "\"meshes\":[{\"primitives\":%s}],\"accessors\":["
             "{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\",\"min\":[0,0,0],\"max\":[1,1,0]},"
             "{\"bufferView\":1,\"componentType\":5126,\"count\":3,\"type\":\"VEC4\"},"
             "{\"bufferView\":2,\"componentType\":5121,\"normalized\":true,\"count\":3,\"type\":\"VEC4\"},"
             "{\"bufferView\":3,\"componentType\":5123,\"normalized\":true,\"count\":3,\"type\":\"VEC3\"},"
             "{\"bufferView\":4,\"componentType\":5126,\"count\":3,\"type\":\"SCALAR\"},"
             "{\"bufferView\":5,\"componentType\":5126,\"count\":3,\"type\":\"SCALAR\"},"
             "{\"bufferView\":4,\"componentType\":5126,\"count\":2,\"type\":\"SCALAR\"},"
             "{\"bufferView\":1,\"componentType\":5126,\"count\":3,\"type\":\"VEC2\"},"
             "{\"bufferView\":2,\"componentType\":5121,\"count\":3,\"type\":\"VEC4\"},"
             "{\"bufferView\":2,\"componentType\":5121,\"normalized\":true,\"count\":3,\"type\":\"SCALAR\"},"
             "{\"bufferView\":6,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"},"
             "{\"bufferView\":1,\"componentType\":5126,\"count\":2,\"type\":\"VEC4\"},"
             "{\"bufferView\":2,\"componentType\":5120,\"normalized\":true,\"count\":3,\"type\":\"VEC4\"}],"
             "\"bufferViews\":[{\"buffer\":0,\"byteOffset\":0,\"byteLength\":36},"
             "{\"buffer\":0,\"byteOffset\":36,\"byteLength\":48},{\"buffer\":0,\"byteOffset\":84,\"byteLength\":12},"
             "{\"buffer\":0,\"byteOffset\":96,\"byteLength\":24,\"byteStride\":8},"
             "{\"buffer\":0,\"byteOffset\":120,\"byteLength\":12},{\"buffer\":0,\"byteOffset\":132,\"byteLength\":12},"
             "{\"buffer\":0,\"byteOffset\":144,\"byteLength\":36}],"
             "\"buffers\":[{\"byteLength\":180,\"uri\":\"data:application/octet-stream;base64,%s\"}]}",
             primitives, b);
    ltc_error_clear(err);
    return ltc_gltf_load_memory(json, strlen(json), NULL, opt, plug_arena(), out, NULL, err);
}

/* COLOR_0 in the forms glTF allows (VEC3 gets alpha 1, normalised integers divided by 255 / 65535), _ROUGHNESS
 * and _METALLIC alone or together (the missing one 1), a primitive without them in a mesh where another has
 * them (1s, flag 0); none of them: both arrays NULL */
static void vertex_material_load(void)
{
    ltc_mesh m;
    ltc_error err;
    uint32_t v;
    int k;
    CHECK_MSG(load_vm("[{\"attributes\":{\"POSITION\":0}}]", NULL, &m, &err) == LTC_OK, "%s", err.message);
    CHECK(m.colors == NULL && m.roughness_metallic == NULL && !m.primitives[0].has_colors &&
          !m.primitives[0].has_roughness_metallic);
    CHECK_MSG(load_vm("[{\"attributes\":{\"POSITION\":0,\"COLOR_0\":1,\"_ROUGHNESS\":4,\"_METALLIC\":5}}]", NULL, &m,
                      &err) == LTC_OK, "%s", err.message);
    CHECK(m.colors && m.roughness_metallic && m.primitives[0].has_colors && m.primitives[0].has_roughness_metallic);
    if (m.colors && m.roughness_metallic) {
        CHECK(memcmp(m.colors, vm_rgba, sizeof vm_rgba) == 0);
        for (v = 0; v < 3; v++)
            CHECK(m.roughness_metallic[2 * v] == vm_rough[v] && m.roughness_metallic[2 * v + 1] == vm_metal[v]);
    }
    CHECK_MSG(load_vm("[{\"attributes\":{\"POSITION\":0,\"COLOR_0\":2,\"_METALLIC\":5}}]", NULL, &m, &err) == LTC_OK,
              "%s", err.message);
    CHECK(m.colors && m.roughness_metallic && m.primitives[0].has_roughness_metallic);
    for (v = 0; m.colors && m.roughness_metallic && v < 3; v++) {
        for (k = 0; k < 4; k++)
            CHECK(m.colors[4 * v + (unsigned)k] == (float)(vm_u8[4 * v + (unsigned)k] / 255.0));
        CHECK(m.roughness_metallic[2 * v] == 1.0f && m.roughness_metallic[2 * v + 1] == vm_metal[v]);
    }
    CHECK_MSG(load_vm("[{\"attributes\":{\"POSITION\":0,\"COLOR_0\":3,\"_ROUGHNESS\":4}}]", NULL, &m, &err) == LTC_OK,
              "%s", err.message);
    for (v = 0; m.colors && m.roughness_metallic && v < 3; v++) {
        for (k = 0; k < 3; k++)
            CHECK(m.colors[4 * v + (unsigned)k] == (float)(vm_u16[4 * v + (unsigned)k] / 65535.0));
        CHECK(m.colors[4 * v + 3] == 1.0f);
        CHECK(m.roughness_metallic[2 * v] == vm_rough[v] && m.roughness_metallic[2 * v + 1] == 1.0f);
    }
    CHECK(m.colors && m.colors[1] == (float)(32768 / 65535.0) && m.colors[2] == 1.0f);
    /* VEC3 float; a second primitive without the attributes */
    CHECK_MSG(load_vm("[{\"attributes\":{\"POSITION\":0,\"COLOR_0\":10}},{\"attributes\":{\"POSITION\":0,"
                      "\"_ROUGHNESS\":4}}]", NULL, &m, &err) == LTC_OK, "%s", err.message);
    CHECK(m.vertex_count == 6 && m.primitive_count == 2 && m.colors && m.roughness_metallic);
    if (m.vertex_count == 6 && m.primitive_count == 2 && m.colors && m.roughness_metallic) {
        CHECK(m.primitives[0].has_colors && !m.primitives[0].has_roughness_metallic);
        CHECK(!m.primitives[1].has_colors && m.primitives[1].has_roughness_metallic);
        for (v = 0; v < 3; v++) {
            for (k = 0; k < 3; k++)
                CHECK(m.colors[4 * v + (unsigned)k] == vm_rgb[3 * v + (unsigned)k]);
            CHECK(m.colors[4 * v + 3] == 1.0f);
            CHECK(m.roughness_metallic[2 * v] == 1.0f && m.roughness_metallic[2 * v + 1] == 1.0f);
            for (k = 0; k < 4; k++)
                CHECK(m.colors[4 * (v + 3) + (unsigned)k] == 1.0f);
            CHECK(m.roughness_metallic[2 * (v + 3)] == vm_rough[v] && m.roughness_metallic[2 * (v + 3) + 1] == 1.0f);
        }
        CHECK(ltc_mesh_validate(&m, NULL) == LTC_OK);
    }
}

/* malformed vertex-material attributes: LTC_ERR_FORMAT naming the attribute, never a crash */
static void vertex_material_refused(void)
{
    static const struct {
        const char *attrs, *say1, *say2;
    } bad[] = {
        {"\"COLOR_0\":11", "COLOR_0 count 2", "POSITION count 3"},
        {"\"COLOR_0\":7", "COLOR_0 accessor 7 is VEC2", "VEC3 or VEC4"},
        {"\"COLOR_0\":4", "COLOR_0 accessor 4 is SCALAR", "VEC3 or VEC4"},
        {"\"COLOR_0\":8", "COLOR_0 accessor 8", "componentType 5121"},
        {"\"COLOR_0\":12", "COLOR_0 accessor 12", "componentType 5120 (normalized)"},
        {"\"COLOR_0\":99", "COLOR_0 accessor 99", "out of range"},
        {"\"_ROUGHNESS\":9", "_ROUGHNESS accessor 9 is SCALAR of componentType 5121", "SCALAR FLOAT"},
        {"\"_ROUGHNESS\":7", "_ROUGHNESS accessor 7 is VEC2", "SCALAR FLOAT"},
        {"\"_METALLIC\":1", "_METALLIC accessor 1 is VEC4", "SCALAR FLOAT"},
        {"\"_METALLIC\":6", "_METALLIC count 2", "POSITION count 3"},
        {"\"_ROUGHNESS\":4,\"_METALLIC\":6", "_METALLIC count 2", "POSITION count 3"},
        {"\"_ROUGHNESS\":-1", "_ROUGHNESS accessor -1", "out of range"},
    };
    size_t i;
    for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        char prims[256];
        ltc_mesh m;
        ltc_error err;
        ltc_status s;
        snprintf(prims, sizeof prims, "[{\"attributes\":{\"POSITION\":0,%s}}]", bad[i].attrs);
        s = load_vm(prims, NULL, &m, &err);
        CHECK_MSG(s == LTC_ERR_FORMAT, "case %zu (%s): %s (%s)", i, bad[i].attrs, ltc_status_str(s), err.message);
        CHECK_MSG(strstr(err.message, bad[i].say1) && strstr(err.message, bad[i].say2) &&
                      strstr(err.message, "mesh 0 primitive 0"),
                  "case %zu: %s", i, err.message);
    }
}

/* Draco primitives: COLOR_0 (or _ROUGHNESS / _METALLIC) inside the compressed buffer is not decoded -- the
 * mesh loads without it, with a warning naming it */
static void vertex_material_draco(void)
{
    char dir[1024], path[1200];
    size_t n, nb;
    char *j = (char *)read_file(data_path("gltf/Box/glTF-Draco/BoxDraco.gltf"), &n);
    void *bin = read_file(data_path("gltf/Box/glTF-Draco/0.bin"), &nb);
    const char *attrs = "\"NORMAL\": 1,", *ext = "\"NORMAL\": 0,";
    char *a, *e, *edited;
    FILE *f;
    ltc_load_options opt;
    warnings w;
    ltc_asset as;
    ltc_error err = {LTC_OK, ""};
    CHECK(j && bin);
    if (!j || !bin) {
        free(j);
        free(bin);
        return;
    }
    j[n] = 0;
    a = strstr(j, attrs);
    e = a ? strstr(a + 1, ext) : NULL;
    CHECK(a && e);
    if (!a || !e) {
        free(j);
        free(bin);
        return;
    }
    edited = (char *)malloc(n + 128);
    /* "COLOR_0": 1 in the primitive's attributes (accessor 1, VEC3 float), "COLOR_0": 0 and "_ROUGHNESS": 0 in
     * the Draco map */
    snprintf(edited, n + 128, "%.*s\"COLOR_0\": 1, \"_ROUGHNESS\": 1, %.*s\"COLOR_0\": 0, \"_ROUGHNESS\": 0, %s",
             (int)(a - j), j, (int)(e - a), a, e);
    snprintf(dir, sizeof dir, "%s/draco_color", LTC_TEST_OUT_DIR);
    snprintf(path, sizeof path, "mkdir -p '%s'", dir);
    CHECK(system(path) == 0);
    snprintf(path, sizeof path, "%s/0.bin", dir);
    f = fopen(path, "wb");
    CHECK(f != NULL);
    if (f) {
        fwrite(bin, 1, nb, f);
        fclose(f);
    }
    snprintf(path, sizeof path, "%s/BoxDracoColor.gltf", dir);
    f = fopen(path, "wb");
    CHECK(f != NULL);
    if (f) {
        fputs(edited, f);
        fclose(f);
    }
    memset(&opt, 0, sizeof opt);
    memset(&w, 0, sizeof w);
    opt.warning = on_warning;
    opt.warning_user = &w;
    memset(&as, 0, sizeof as);
    CHECK_MSG(ltc_load_file(plug_registry(), path, &opt, plug_arena(), &as, &err) == LTC_OK, "%s", err.message);
    CHECK(as.mesh.vertex_count == 24 && as.mesh.colors == NULL && as.mesh.roughness_metallic == NULL);
    CHECK(strstr(as.format, "draco") != NULL);
    CHECK_MSG(w.n == 1 && warned(&w, "COLOR_0, _ROUGHNESS", "not read"), "%d warnings: %s", w.n, w.msg[0]);
    free(edited);
    free(j);
    free(bin);
}

LTC_TEST_MAIN({"gltf_refused", gltf_refused}, {"gltf_dropped_warned", gltf_dropped_warned},
              {"empty_mesh", empty_mesh}, {"vertex_material_load", vertex_material_load},
              {"vertex_material_refused", vertex_material_refused}, {"vertex_material_draco", vertex_material_draco})
