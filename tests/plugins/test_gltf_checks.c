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

LTC_TEST_MAIN({"gltf_refused", gltf_refused}, {"gltf_dropped_warned", gltf_dropped_warned},
              {"empty_mesh", empty_mesh})
