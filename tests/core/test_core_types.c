/* tests/core/test_core_types.c -- the types the renderer takes as input, without the plugins, so the
 * constrained builds (Cortex-M, s390x, minimal) test them too: meshes (allocation, validation, bounds, the glTF
 * frame), cameras (intrinsics, rays, projection, validation) and the plugin registry (adding, finding,
 * probing, loading through a fake plugin). */
#include <stdint.h>

#include "ltcir/camera.h"
#include "ltcir/mesh.h"
#include "ltcir/plugin.h"
#include "ltc_test.h"

static unsigned char mem_raw[(1 << 16) + 64];

static ltc_arena arena(void)
{
    ltc_arena a;
    ltc_arena_init(&a, ltc_test_align64(mem_raw), (size_t)1 << 16);
    return a;
}

static void t_mesh(void)
{
    ltc_arena a = arena();
    ltc_mesh m;
    ltc_error err;
    static const float pos[9] = {0, 0, 0, 1, 0, 0, 0, 2, -1};
    static const uint32_t idx[3] = {0, 1, 2};
    float w[3], g[3];
    static const float gl[3] = {1.0f, 2.0f, 3.0f};
    CHECK(ltc_mesh_alloc(&m, &a, 3, 3, 1, 1, 0, 1, 1, &err) == LTC_OK);
    CHECK(ltc_arena_used(&a) == ltc_mesh_bytes(3, 3, 1, 1, 0, 1, 1));
    CHECK(m.normals && m.uvs && m.materials[0].roughness == 1.0f && m.materials[0].base_color_texture.image == -1);
    memcpy(m.positions, pos, sizeof pos);
    memcpy(m.indices, idx, sizeof idx);
    m.primitives[0].vertex_count = 3, m.primitives[0].index_count = 3;
    ltc_mesh_update_bounds(&m);
    CHECK(m.bbox_min[2] == -1.0f && m.bbox_max[1] == 2.0f);
    CHECK_MSG(ltc_mesh_validate(&m, &err) == LTC_OK, "%s", err.message);
    m.indices[1] = 3; /* out of range */
    CHECK(ltc_mesh_validate(&m, &err) != LTC_OK);
    m.indices[1] = 1;
    m.positions[4] = NAN;
    CHECK(ltc_mesh_validate(&m, &err) == LTC_ERR_NOT_FINITE);
    m.positions[4] = 0.0f;
    m.primitives[0].material = 5; /* no such material */
    CHECK(ltc_mesh_validate(&m, &err) != LTC_OK);
    /* glTF's Y up to the world's Z up and back */
    ltc_gltf_to_world(gl, w);
    CHECK(w[0] == 1.0f && w[1] == -3.0f && w[2] == 2.0f);
    ltc_world_to_gltf(w, g);
    CHECK(g[0] == gl[0] && g[1] == gl[1] && g[2] == gl[2]);
    CHECK(ltc_mesh_bytes(0xffffffffu, 0xffffffffu, 1, 1, 0, 1, 1) == SIZE_MAX || sizeof(size_t) > 4);
}

static void t_camera(void)
{
    ltc_camera cam;
    ltc_error err;
    float o[3], d[3], x, y, depth, p[3];
    memset(&cam, 0, sizeof cam);
    CHECK(ltc_camera_intrinsics(&cam, 100, 80, 1.0f, 0, 0, 0, 0, &err) == LTC_OK);
    CHECK_NEAR(cam.fx, 50.0 / tan(0.5), 1e-4, 1e-6);
    CHECK(cam.fy == cam.fx && cam.cx == 50.0f && cam.cy == 40.0f);
    CHECK(ltc_camera_intrinsics(&cam, 0, 80, 1.0f, 0, 0, 0, 0, &err) == LTC_ERR_INVALID_ARG);
    CHECK(ltc_camera_intrinsics(&cam, 100, 80, 4.0f, 0, 0, 0, 0, &err) == LTC_ERR_INVALID_ARG);
    CHECK(ltc_camera_intrinsics(&cam, 100, 80, 1.0f, 0, 0, 0, 0, &err) == LTC_OK);
    /* camera at (0, 0, 5) looking down -z (the identity rotation) */
    cam.c2w[0] = cam.c2w[5] = cam.c2w[10] = cam.c2w[15] = 1.0f;
    cam.c2w[11] = 5.0f;
    CHECK_MSG(ltc_camera_validate(&cam, &err) == LTC_OK, "%s", err.message);
    ltc_camera_ray(&cam, 50.0f, 40.0f, o, d); /* the principal point */
    CHECK(o[2] == 5.0f && fabs(d[0]) < 1e-7 && fabs(d[1]) < 1e-7 && d[2] == -1.0f);
    ltc_camera_ray(&cam, 75.5f, 10.5f, o, d); /* right and up of the centre: +x, +y */
    CHECK(d[0] > 0.0f && d[1] > 0.0f && fabs(d[0] * d[0] + d[1] * d[1] + d[2] * d[2] - 1.0) < 1e-6);
    /* projecting a point on that ray gives the pixel back */
    p[0] = o[0] + 3.0f * d[0], p[1] = o[1] + 3.0f * d[1], p[2] = o[2] + 3.0f * d[2];
    CHECK(ltc_camera_project(&cam, p, &x, &y, &depth) == 1);
    CHECK_NEAR(x, 75.5, 1e-3, 0);
    CHECK_NEAR(y, 10.5, 1e-3, 0);
    p[2] = 6.0f; /* behind the camera */
    CHECK(ltc_camera_project(&cam, p, &x, &y, &depth) == 0);
    cam.c2w[0] = 2.0f; /* not a rotation */
    CHECK(ltc_camera_validate(&cam, &err) != LTC_OK);
    cam.c2w[0] = 1.0f;
    cam.c2w[14] = 0.5f; /* last row not 0 0 0 1 */
    CHECK(ltc_camera_validate(&cam, &err) != LTC_OK);
}

/* a fake plugin: "fake" files start with FAKE and load as a 1x1 image of their second byte's value */
static int fake_probe(void *user, const void *head, size_t n, const char *hint)
{
    (void)user, (void)hint;
    return n >= 4 && memcmp(head, "FAKE", 4) == 0 ? 100 : 0;
}

static ltc_status fake_load(void *user, const void *data, size_t size, const ltc_load_options *opt, ltc_arena *arena,
                            ltc_asset *out, ltc_error *err)
{
    ltc_status st;
    (void)user, (void)opt;
    if (size < 5)
        return ltc_error_set(err, LTC_ERR_FORMAT, "fake: truncated (%zu bytes)", size);
    memset(out, 0, sizeof *out);
    out->kind = LTC_ASSET_IMAGE;
    memcpy(out->format, "fake", 5);
    if ((st = ltc_image_alloc(&out->image, arena, 1, 1, 1, err)) != LTC_OK)
        return st;
    out->image.data[0] = (float)((const unsigned char *)data)[4];
    return LTC_OK;
}

static void t_registry(void)
{
    static ltc_plugin fake, other, dup;
    ltc_registry reg;
    ltc_arena a = arena();
    ltc_asset asset;
    ltc_error err;
    unsigned k;
    memset(&fake, 0, sizeof fake);
    fake.version = LTC_PLUGIN_ABI_VERSION;
    fake.name = "fake";
    fake.kinds = LTC_ASSET_IMAGE;
    fake.probe = fake_probe;
    fake.load_memory = fake_load;
    other = fake;
    other.name = "other";
    dup = fake;
    ltc_registry_init(&reg);
    CHECK(reg.count == 0 && ltc_registry_find(&reg, "fake") == NULL);
    CHECK_MSG(ltc_registry_add(&reg, &fake, &err) == LTC_OK, "%s", err.message);
    CHECK(ltc_registry_add(&reg, &dup, &err) == LTC_ERR_INVALID_ARG); /* the name is taken */
    dup.version = LTC_PLUGIN_ABI_VERSION + 1;
    dup.name = "newer";
    CHECK(ltc_registry_add(&reg, &dup, &err) == LTC_ERR_VERSION);
    CHECK(ltc_registry_add(&reg, &other, &err) == LTC_OK);
    CHECK(ltc_registry_find(&reg, "other") == &other);
    /* ties go to the one registered first */
    CHECK(ltc_registry_probe(&reg, "FAKE!", 5, NULL, 0) == &fake);
    CHECK(ltc_registry_probe(&reg, "JUNK!", 5, NULL, 0) == NULL);
    CHECK(ltc_registry_probe(&reg, "FAKE!", 5, NULL, LTC_ASSET_MESH) == NULL);
    CHECK(ltc_registry_load_memory(&reg, "FAKE*", 5, "x.fake", NULL, &a, &asset, &err) == LTC_OK);
    CHECK(asset.kind == LTC_ASSET_IMAGE && asset.image.data[0] == (float)'*');
    CHECK(ltc_registry_load_memory(&reg, "NOPE!", 5, "x.nope", NULL, &a, &asset, &err) == LTC_ERR_UNSUPPORTED);
    CHECK(strstr(err.message, "x.nope") != NULL);
    CHECK(ltc_registry_load_memory(&reg, "FAKE", 4, "x.fake", NULL, &a, &asset, &err) == LTC_ERR_FORMAT);
    /* the registry is full at LTC_REGISTRY_MAX */
    {
        static ltc_plugin many[LTC_REGISTRY_MAX];
        static char names[LTC_REGISTRY_MAX][8];
        ltc_status last = LTC_OK;
        for (k = 0; k < LTC_REGISTRY_MAX; k++) {
            many[k] = fake;
            names[k][0] = 'p', names[k][1] = (char)('a' + k), names[k][2] = '\0';
            many[k].name = names[k];
            last = ltc_registry_add(&reg, &many[k], &err);
            if (last != LTC_OK)
                break;
        }
        CHECK(last == LTC_ERR_LIMIT && reg.count == LTC_REGISTRY_MAX);
    }
}

LTC_TEST_MAIN({"mesh", t_mesh}, {"camera", t_camera}, {"registry", t_registry})
