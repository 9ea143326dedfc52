/* tests/plugins/test_nerf.c -- the dataset reader on both Blender datasets (docs/conventions.md checked
 * with the cameras' geometry), PNG frames (sRGB-decoded) and extension-less paths on a generated dataset,
 * and malformed JSON. */
#include <math.h>

#include "plug_test.h"
#include "ltcir/plugin_all.h"
#include "ltcir/plugin_exr.h"
#include "ltcir/plugin_file.h"
#include "ltcir/plugin_nerf.h"
#include "ltcir/plugin_png.h"

/* Every camera of all three splits of both scenes; the frames (EXR) of the test splits, the frames tests/data
 * holds (the train and relight splits' cameras are read with LTC_LOAD_SKIP_FRAMES). */
static void blender_datasets(void)
{
    static const struct { const char *f; unsigned frames; int images; } d[] = {
        {"blender/sphere_tiles/transforms_train.json", 24, 0}, {"blender/sphere_tiles/transforms_test.json", 8, 1},
        {"blender/sphere_tiles/transforms_relight.json", 8, 0}, {"blender/suzanne_tiles/transforms_train.json", 24, 0},
        {"blender/suzanne_tiles/transforms_test.json", 8, 1}, {"blender/suzanne_tiles/transforms_relight.json", 8, 0}};
    size_t i;
    for (i = 0; i < 6; i++) {
        ltc_asset a;
        ltc_error err = {LTC_OK, ""};
        ltc_load_options opt;
        uint32_t f;
        ltc_status s;
        memset(&opt, 0, sizeof opt);
        opt.flags = d[i].images ? 0 : LTC_LOAD_SKIP_FRAMES;
        s = ltc_load_file(plug_registry(), data_path(d[i].f), &opt, plug_arena(), &a, &err);
        CHECK_MSG(s == LTC_OK, "%s: %s", d[i].f, err.message);
        if (s != LTC_OK)
            continue;
        CHECK(a.kind == LTC_ASSET_DATASET && a.dataset.frame_count == d[i].frames);
        CHECK(a.dataset.width == 128 && a.dataset.height == 128);
        CHECK_NEAR(a.dataset.camera_angle_x, 40.0 * 3.14159265358979 / 180.0, 1e-6, 0); /* 40 degrees */
        for (f = 0; f < a.dataset.frame_count; f++) {
            const ltc_frame *fr = &a.dataset.frames[f];
            const ltc_camera *c = &fr->camera;
            float o[3], dir[3], x, y, depth, zero[3] = {0, 0, 0}, p[3];
            double r;
            if (d[i].images)
                CHECK(fr->image.width == 128 && fr->image.channels == 4 && fr->image.data != NULL);
            CHECK_NEAR(c->fx, 64.0 / tan(20.0 * 3.14159265358979 / 180.0), 1e-3, 1e-6);
            CHECK(c->cx == 64.0f && c->cy == 64.0f);
            /* 4.2 units from the origin, looking at it: the origin projects near the image centre */
            r = sqrt((double)c->c2w[3] * c->c2w[3] + (double)c->c2w[7] * c->c2w[7] + (double)c->c2w[11] * c->c2w[11]);
            CHECK_NEAR(r, 4.2, 1e-3, 0);
            CHECK(ltc_camera_project(c, zero, &x, &y, &depth) == 1);
            CHECK_NEAR(x, 64.0, 2.0, 0);
            CHECK_NEAR(y, 64.0, 2.0, 0);
            CHECK_NEAR(depth, 4.2, 0.05, 0);
            /* ray through a pixel centre and back */
            ltc_camera_ray(c, 10.5f, 100.5f, o, dir);
            p[0] = o[0] + 3 * dir[0];
            p[1] = o[1] + 3 * dir[1];
            p[2] = o[2] + 3 * dir[2];
            CHECK(ltc_camera_project(c, p, &x, &y, &depth) == 1);
            CHECK_NEAR(x, 10.5, 1e-3, 0);
            CHECK_NEAR(y, 100.5, 1e-3, 0);
        }
        /* coverage A: the object covers the image centre of every frame, not the corners */
        for (f = 0; d[i].images && f < a.dataset.frame_count; f++) {
            const float *px = a.dataset.frames[f].image.data;
            if (!px)
                continue;
            CHECK_MSG(px[(64 * 128 + 64) * 4 + 3] > 0.99f, "%s frame %u: centre coverage", d[i].f, f);
            CHECK_MSG(px[3] < 0.01f && px[(128 * 128 - 1) * 4 + 3] < 0.01f, "%s frame %u: corner coverage", d[i].f, f);
        }
    }
}

static void write_bytes(const char *path, const void *p, size_t n)
{
    FILE *f = fopen(path, "wb");
    CHECK(f != NULL);
    if (f) {
        fwrite(p, 1, n, f);
        fclose(f);
    }
}

/* A generated dataset: PNG frames referenced without extension (NeRF-synthetic style), intrinsics given
 * by fl_x / cx / cy. */
static void png_dataset(void)
{
    char dir[1024], path[1200], cmd[1300];
    ltc_image img;
    ltc_arena *arena = plug_arena();
    ltc_asset a;
    ltc_error err = {LTC_OK, ""};
    void *png = NULL;
    size_t n = 0, i;
    const char *json = "{\"fl_x\": 100, \"cx\": 4.5, \"cy\": 2.5,\n \"frames\": [\n"
                       "  {\"file_path\": \"./img/f0\", \"transform_matrix\": [[1,0,0,0],[0,1,0,0],[0,0,1,5],[0,0,0,1]]},\n"
                       "  {\"file_path\": \"img/f1.png\", \"transform_matrix\": [[0,0,1,5],[1,0,0,0],[0,1,0,0],[0,0,0,1]]}]}";
    snprintf(dir, sizeof dir, "%s/png_ds", LTC_TEST_OUT_DIR);
    snprintf(cmd, sizeof cmd, "mkdir -p '%s/img'", dir);
    CHECK(system(cmd) == 0);
    CHECK(ltc_image_alloc(&img, arena, 8, 6, 3, NULL) == LTC_OK);
    for (i = 0; i < 8 * 6 * 3; i++)
        img.data[i] = (float)(i % 256) / 255.0f;
    CHECK(ltc_png_encode(&img, &png, &n, &err) == LTC_OK);
    snprintf(path, sizeof path, "%s/img/f0.png", dir);
    write_bytes(path, png, n);
    snprintf(path, sizeof path, "%s/img/f1.png", dir);
    write_bytes(path, png, n);
    free(png);
    snprintf(path, sizeof path, "%s/transforms_train.json", dir);
    write_bytes(path, json, strlen(json));
    CHECK_MSG(ltc_load_file(plug_registry(), path, NULL, arena, &a, &err) == LTC_OK, "%s", err.message);
    CHECK(a.dataset.frame_count == 2 && a.dataset.width == 8 && a.dataset.height == 6);
    if (a.dataset.frame_count == 2) {
        CHECK(strcmp(a.dataset.frames[0].resolved_path, "img/f0.png") == 0);
        CHECK(a.dataset.frames[0].camera.fx == 100.0f && a.dataset.frames[0].camera.fy == 100.0f);
        CHECK(a.dataset.frames[0].camera.cx == 4.5f);
        CHECK_NEAR(a.dataset.camera_angle_x, 2 * atan(4.0 / 100.0), 1e-6, 0);
        for (i = 0; i < 8 * 6 * 3; i++) { /* sRGB-decoded */
            double v = (double)(i % 256) / 255.0;
            double want = v <= 0.04045 ? v / 12.92 : pow((v + 0.055) / 1.055, 2.4);
            CHECK_NEAR(a.dataset.frames[1].image.data[i], want, 1e-6, 1e-5);
        }
    }
    /* cameras only */
    {
        ltc_load_options opt;
        memset(&opt, 0, sizeof opt);
        opt.flags = LTC_LOAD_SKIP_FRAMES;
        CHECK(ltc_load_file(plug_registry(), path, &opt, arena, &a, &err) == LTC_OK);
        CHECK(a.dataset.width == 8 && a.dataset.frames[0].image.data == NULL);
    }
}

static void malformed_json(void)
{
    static const char *bad[] = {
        "", "{", "[]", "{\"frames\": []}", "{\"camera_angle_x\": 0.5}",
        "{\"camera_angle_x\": 0.5, \"w\": 4, \"h\": 4, \"frames\": [{\"file_path\": 3}]}",
        "{\"camera_angle_x\": 0.5, \"w\": 4, \"h\": 4, \"frames\": [{\"file_path\": \"a\", \"transform_matrix\": [[1,0,0]]}]}",
        "{\"camera_angle_x\": 0.5, \"w\": 4, \"h\": 4, \"frames\": [{\"file_path\": \"a\", \"transform_matrix\": "
        "[[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,1,1]]}]}",
        "{\"camera_angle_x\": 0.5, \"w\": 4, \"h\": 4, \"frames\": [{\"file_path\": \"a\", \"transform_matrix\": "
        "[[2,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}]}",
        "{\"camera_angle_x\": 7, \"w\": 4, \"h\": 4, \"frames\": [{\"file_path\": \"a\", \"transform_matrix\": "
        "[[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}]}",
        "{\"camera_angle_x\": 0.5, \"w\": -4, \"h\": 4, \"frames\": [{\"file_path\": \"a\", \"transform_matrix\": "
        "[[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}]}",
        "{\"camera_angle_x\": \"wide\", \"w\": 4, \"h\": 4, \"frames\": []}",
    };
    size_t i;
    ltc_load_options opt;
    memset(&opt, 0, sizeof opt);
    opt.flags = LTC_LOAD_SKIP_FRAMES;
    for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        ltc_dataset ds;
        ltc_error err = {LTC_OK, ""};
        ltc_status s = ltc_nerf_load(bad[i], strlen(bad[i]), NULL, &opt, plug_arena(), &ds, &err);
        CHECK_MSG(s != LTC_OK && err.message[0], "case %zu loaded", i);
    }
    /* a good one in memory, cameras only */
    {
        const char *good = "{\"camera_angle_x\": 0.5, \"w\": 4, \"h\": 3, \"frames\": [{\"file_path\": \"a\", "
                           "\"transform_matrix\": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}]}";
        ltc_dataset ds;
        ltc_error err = {LTC_OK, ""};
        CHECK(ltc_nerf_load(good, strlen(good), NULL, &opt, plug_arena(), &ds, &err) == LTC_OK);
        CHECK(ds.frame_count == 1 && ds.width == 4 && ds.height == 3);
        opt.limits.max_frames = 0;
        opt.flags = 0; /* frames need io */
        CHECK(ltc_nerf_load(good, strlen(good), NULL, &opt, plug_arena(), &ds, &err) == LTC_ERR_INVALID_ARG);
    }
}

/* A present w, h, fl_x, fl_y, cx, cy or camera_angle_x with a bad value is refused by name; it used to be taken
 * for "absent" when negative ("w": -128 loaded, the size then came from the frames or the error named
 * something else). Cameras only, from memory: nothing else can fail. */
static void bad_intrinsics(void)
{
    static const struct {
        const char *fields, *name;
    } bad[] = {
        {"\"camera_angle_x\": 0.5, \"w\": -128, \"h\": 4", "'w'"},
        {"\"camera_angle_x\": 0.5, \"w\": 0, \"h\": 4", "'w'"},
        {"\"camera_angle_x\": 0.5, \"w\": 4.5, \"h\": 4", "'w'"},
        {"\"camera_angle_x\": 0.5, \"w\": 1e12, \"h\": 4", "'w'"},
        {"\"camera_angle_x\": 0.5, \"w\": 4, \"h\": -3", "'h'"},
        {"\"camera_angle_x\": 0.5, \"w\": 4, \"h\": 0.25", "'h'"},
        {"\"camera_angle_x\": 0.5, \"w\": 4, \"h\": 99999999", "'h'"},
        {"\"camera_angle_x\": 0.5, \"w\": 4", "'w'"},
        {"\"camera_angle_x\": 0.5, \"h\": 4", "'h'"},
        {"\"camera_angle_x\": 0.5, \"w\": 4, \"h\": 4, \"fl_x\": -100", "'fl_x'"},
        {"\"w\": 4, \"h\": 4, \"fl_x\": 0", "'fl_x'"},
        {"\"camera_angle_x\": 0.5, \"w\": 4, \"h\": 4, \"fl_y\": -1", "'fl_y'"},
        {"\"camera_angle_x\": 0.5, \"w\": 4, \"h\": 4, \"cx\": -2", "'cx'"},
        {"\"camera_angle_x\": 0.5, \"w\": 4, \"h\": 4, \"cy\": -0.5", "'cy'"},
        {"\"camera_angle_x\": -0.5, \"w\": 4, \"h\": 4, \"fl_x\": 100", "'camera_angle_x'"},
    };
    static const char *const frames = ", \"frames\": [{\"file_path\": \"a\", \"transform_matrix\": "
                                      "[[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}]}";
    ltc_load_options opt;
    size_t i;
    memset(&opt, 0, sizeof opt);
    opt.flags = LTC_LOAD_SKIP_FRAMES;
    for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        char json[512];
        ltc_dataset ds;
        ltc_error err = {LTC_OK, ""};
        ltc_status s;
        snprintf(json, sizeof json, "{%s%s", bad[i].fields, frames);
        s = ltc_nerf_load(json, strlen(json), NULL, &opt, plug_arena(), &ds, &err);
        CHECK_MSG(s == LTC_ERR_FORMAT, "{%s}: %s (%s)", bad[i].fields, ltc_status_str(s), err.message);
        CHECK_MSG(strstr(err.message, bad[i].name) != NULL, "{%s}: the message does not name %s: %s",
                  bad[i].fields, bad[i].name, err.message);
    }
    /* the valid forms still load: positive intrinsics, fl_x without camera_angle_x */
    {
        const char *good = "{\"w\": 4, \"h\": 3, \"fl_x\": 100, \"fl_y\": 90, \"cx\": 2, \"cy\": 1.5, \"frames\": "
                           "[{\"file_path\": \"a\", \"transform_matrix\": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}]}";
        ltc_dataset ds;
        ltc_error err = {LTC_OK, ""};
        CHECK_MSG(ltc_nerf_load(good, strlen(good), NULL, &opt, plug_arena(), &ds, &err) == LTC_OK, "%s",
                  err.message);
        CHECK(ds.width == 4 && ds.height == 3 && ds.frames[0].camera.fx == 100.0f && ds.frames[0].camera.fy == 90.0f &&
              ds.frames[0].camera.cx == 2.0f && ds.frames[0].camera.cy == 1.5f);
    }
}

LTC_TEST_MAIN({"blender_datasets", blender_datasets}, {"png_dataset", png_dataset},
              {"malformed_json", malformed_json}, {"bad_intrinsics", bad_intrinsics})
