/* tests/plugins/test_loaders.c -- the photogrammetry inputs: JPEG and 16-bit PNG frames with their clip flags
 * and EXIF, COLMAP models (text and binary) against the NeRF dataset they were made from, per-frame intrinsics
 * and masks in transforms JSON, the JSON reader's memory (bounded by what it keeps), OBJ and PLY meshes against
 * the glTF they were written from (G-buffers), JPEG textures in glTF, and bad input of every kind with the
 * message it must give. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <sys/resource.h>
#include <sys/stat.h>

#include <png.h>

#include "plug_test.h"
#include "ltcir/plugin_colmap.h"
#include "ltcir/plugin_dataset.h"
#include "ltcir/plugin_file.h"
#include "ltcir/plugin_frame.h"
#include "ltcir/plugin_gltf.h"
#include "ltcir/plugin_jpeg.h"
#include "ltcir/plugin_nerf.h"
#include "ltcir/plugin_obj.h"
#include "ltcir/plugin_ply.h"
#include "ltcir/plugin_png.h"
#include "ltcir/scene.h"

static void write_bytes(const char *path, const void *p, size_t n)
{
    FILE *f = fopen(path, "wb");
    CHECK_MSG(f != NULL, "cannot write %s", path);
    if (f) {
        CHECK(fwrite(p, 1, n, f) == n);
        fclose(f);
    }
}

static void out_dir(char *dir, size_t cap, const char *name)
{
    char cmd[1200];
    snprintf(dir, cap, "%s/%s", LTC_TEST_OUT_DIR, name);
    if (snprintf(cmd, sizeof cmd, "rm -rf '%s' && mkdir -p '%s'", dir, dir) >= (int)sizeof cmd) {
        CHECK_MSG(0, "output folder name too long: %s", dir);
        return;
    }
    CHECK(system(cmd) == 0);
}

static ltc_load_options options(uint32_t flags)
{
    ltc_load_options o;
    memset(&o, 0, sizeof o);
    o.flags = flags;
    return o;
}

/* ---- JPEG ------------------------------------------------------------------------------------------------ */

/* The committed JPEG frames (quality 90 of the clamped, sRGB-encoded EXR test frames) decode to within JPEG's
 * error of the EXR's clamped radiance; their clip flags agree with a count of the code values; and the flags
 * find the pixels the EXR says are clipped (some channel >= 1), which measures LTC_JPEG_CLIP_MARGIN. */
static void jpeg_frames(void)
{
    ltc_arena *a = plug_arena();
    ltc_asset exr;
    ltc_error err = {LTC_OK, ""};
    uint32_t f;
    double sum_err = 0.0, n_err = 0.0;
    uint64_t truly = 0, found = 0, false_pos = 0, below = 0, margin_hits[9] = {0}, margin_false[9] = {0};
    CHECK_MSG(ltc_load_file(plug_registry(), data_path("blender/sphere_tiles/transforms_test.json"), NULL, a, &exr,
                            &err) == LTC_OK, "%s", err.message);
    for (f = 0; f < 8 && exr.kind == LTC_ASSET_DATASET; f++) {
        char name[256];
        size_t n = 0, i;
        void *bytes;
        ltc_image lin, codes;
        ltc_ldr_info ldr;
        uint32_t sat = 0, black = 0;
        const ltc_image *ref = &exr.dataset.frames[f].image;
        snprintf(name, sizeof name, "colmap/sphere_tiles/images/r_%03u.jpg", f);
        bytes = read_file(data_path(name), &n);
        CHECK_MSG(bytes != NULL, "missing test input: %s", data_path(name));
        if (!bytes)
            continue;
        CHECK_MSG(ltc_jpeg_load_memory(bytes, n, LTC_LDR_LINEARIZE, NULL, a, &lin, &ldr, &err) == LTC_OK, "%s",
                  err.message);
        CHECK(ltc_jpeg_load_memory(bytes, n, LTC_LDR_CODE_VALUES, NULL, a, &codes, NULL, &err) == LTC_OK);
        free(bytes);
        CHECK(lin.width == 128 && lin.height == 128 && lin.channels == 3 && lin.encoding == LTC_IMAGE_LINEAR);
        CHECK(codes.encoding == LTC_IMAGE_SRGB && ldr.bits == 8 && ldr.margin == LTC_JPEG_CLIP_MARGIN);
        if (lin.width != 128 || codes.width != 128)
            continue;
        for (i = 0; i < 128u * 128u; i++) {
            int c, any_hi = 0, all_lo = 1, ref_clip = 0, ref_low = 1, m;
            int maxcode = 0;
            for (c = 0; c < 3; c++) {
                int code = (int)lrintf(codes.data[3 * i + c] * 255.0f);
                float r = ref->data[4 * i + c], want = r < 0 ? 0 : r > 1 ? 1 : r;
                any_hi |= code >= 255 - (int)LTC_JPEG_CLIP_MARGIN;
                all_lo &= code <= (int)LTC_JPEG_CLIP_MARGIN;
                maxcode = code > maxcode ? code : maxcode;
                ref_clip |= r >= 1.0f;
                ref_low &= r < 0.9f;
                CHECK(fabsf(lin.data[3 * i + c] - ltc_srgb_to_linear(codes.data[3 * i + c])) < 1e-6f);
                sum_err += fabs((double)lin.data[3 * i + c] - want);
                n_err++;
            }
            sat += any_hi;
            black += all_lo;
            CHECK(((ldr.clip[i] & LTC_CLIP_SATURATED) != 0) == any_hi);
            CHECK(((ldr.clip[i] & LTC_CLIP_BLACK) != 0) == all_lo);
            if (ref_clip) {
                truly++;
                found += (ldr.clip[i] & LTC_CLIP_SATURATED) != 0;
                for (m = 0; m <= 8; m++)
                    margin_hits[m] += maxcode >= 255 - m;
            } else if (ref_low) {
                below++;
                false_pos += (ldr.clip[i] & LTC_CLIP_SATURATED) != 0;
                for (m = 0; m <= 8; m++)
                    margin_false[m] += maxcode >= 255 - m;
            }
        }
        CHECK(sat == ldr.saturated_count && black == ldr.black_count);
    }
    printf("jpeg q90 vs EXR: mean |error| %.4f (linear); %llu clipped pixels, %llu flagged (%.1f %%); flagged "
           "among %llu pixels below 0.9: %llu\n", sum_err / n_err, (unsigned long long)truly,
           (unsigned long long)found, 100.0 * (double)found / (double)(truly ? truly : 1), (unsigned long long)below,
           (unsigned long long)false_pos);
    printf("margin 0..8: clipped pixels flagged");
    for (f = 0; f <= 8; f++)
        printf(" %.1f%%", 100.0 * (double)margin_hits[f] / (double)(truly ? truly : 1));
    printf("; pixels below 0.9 flagged");
    for (f = 0; f <= 8; f++)
        printf(" %llu", (unsigned long long)margin_false[f]);
    printf("\n");
    CHECK_MSG(sum_err / n_err < 0.01, "mean JPEG error %.4f", sum_err / n_err);
    CHECK(truly > 1000);
    /* measured: 95.6 % found, 2 of 126 711 pixels below 0.9 flagged (docs/plugins.md, "LDR photographs") */
    CHECK_MSG((double)found >= 0.95 * (double)truly, "only %llu of %llu clipped pixels flagged", (unsigned long long)found,
              (unsigned long long)truly);
    CHECK_MSG(false_pos <= 4, "%llu pixels below 0.9 flagged saturated", (unsigned long long)false_pos);
}

/* A JPEG cut short anywhere after its header fails (never a crash, never a grey-filled image) with a message;
 * through the frame loader the message names the file. */
static void jpeg_truncated(void)
{
    size_t n = 0, cut;
    unsigned char *bytes = (unsigned char *)read_file(data_path("colmap/sphere_tiles/images/r_003.jpg"), &n);
    ltc_arena *a = plug_arena();
    int fails = 0, tried = 0;
    CHECK_MSG(bytes != NULL, "missing test input: %s", data_path("colmap/sphere_tiles/images/r_003.jpg"));
    if (!bytes)
        return;
    for (cut = 0; cut + 2 < n; cut += 37) {
        ltc_image img;
        ltc_error err = {LTC_OK, ""};
        ltc_status s = ltc_jpeg_load_memory(bytes, cut, LTC_LDR_LINEARIZE, NULL, a, &img, NULL, &err);
        tried++;
        if (s != LTC_OK) {
            fails++;
            CHECK(err.message[0] != 0 && img.data == NULL);
        }
    }
    CHECK_MSG(fails == tried, "%d of %d truncations loaded", tried - fails, tried);
    {
        ltc_image img;
        ltc_error err = {LTC_OK, ""};
        CHECK(ltc_jpeg_load_memory(bytes, n - 200, LTC_LDR_LINEARIZE, NULL, a, &img, NULL, &err) == LTC_ERR_FORMAT);
        CHECK_MSG(strstr(err.message, "ends early") != NULL, "%s", err.message);
    }
    /* as a dataset frame: the file is named */
    {
        char dir[1100], path[1200];
        ltc_io io;
        ltc_frame fr;
        ltc_error err = {LTC_OK, ""};
        out_dir(dir, sizeof dir, "jpeg_truncated");
        snprintf(path, sizeof path, "%s/cut.jpg", dir);
        write_bytes(path, bytes, n / 2);
        CHECK(ltc_file_io_open(path, &io, &err) == LTC_OK);
        memset(&fr, 0, sizeof fr);
        CHECK(ltc_frame_load_image(&io, "cut.jpg", NULL, a, &fr, &err) == LTC_ERR_FORMAT);
        CHECK_MSG(strstr(err.message, "cut.jpg") && strstr(err.message, "ends early"), "%s", err.message);
        ltc_file_io_close(&io);
    }
    free(bytes);
}

static size_t put16(unsigned char *p, int big, unsigned v)
{
    p[big ? 0 : 1] = (unsigned char)(v >> 8), p[big ? 1 : 0] = (unsigned char)v;
    return 2;
}
static size_t put32(unsigned char *p, int big, uint32_t v)
{
    int i;
    for (i = 0; i < 4; i++)
        p[big ? i : 3 - i] = (unsigned char)(v >> (24 - 8 * i));
    return 4;
}

/* A TIFF block: IFD0 {Orientation 6, ExifIFD} and the Exif IFD {ExposureTime 1/250, FNumber 28/10, ISO 400,
 * WhiteBalance 1}, in either byte order. Returns its length. */
static size_t make_exif(unsigned char *t, int big)
{
    size_t o = 0, ifd0 = 8, exif = ifd0 + 2 + 2 * 12 + 4, rat = exif + 2 + 4 * 12 + 4;
    memset(t, 0, 256);
    t[0] = t[1] = big ? 'M' : 'I';
    put16(t + 2, big, 42);
    put32(t + 4, big, (uint32_t)ifd0);
    o = ifd0;
    o += put16(t + o, big, 2);
    o += put16(t + o, big, 0x0112), o += put16(t + o, big, 3), o += put32(t + o, big, 1), o += put16(t + o, big, 6), o += 2;
    o += put16(t + o, big, 0x8769), o += put16(t + o, big, 4), o += put32(t + o, big, 1), o += put32(t + o, big, (uint32_t)exif);
    o += 4;
    o += put16(t + o, big, 4);
    o += put16(t + o, big, 0x829a), o += put16(t + o, big, 5), o += put32(t + o, big, 1), o += put32(t + o, big, (uint32_t)rat);
    o += put16(t + o, big, 0x829d), o += put16(t + o, big, 5), o += put32(t + o, big, 1), o += put32(t + o, big, (uint32_t)rat + 8);
    o += put16(t + o, big, 0x8827), o += put16(t + o, big, 3), o += put32(t + o, big, 1), o += put16(t + o, big, 400), o += 2;
    o += put16(t + o, big, 0xa403), o += put16(t + o, big, 3), o += put32(t + o, big, 1), o += put16(t + o, big, 1), o += 2;
    o += 4;
    o += put32(t + o, big, 1), o += put32(t + o, big, 250);
    o += put32(t + o, big, 28), o += put32(t + o, big, 10);
    return o;
}

/* JPEG bytes with an APP1 Exif segment holding `tiff` inserted after SOI (malloc'd) */
static unsigned char *with_app1(const unsigned char *jpg, size_t n, const unsigned char *tiff, size_t tn, size_t *out_n)
{
    unsigned char *o = (unsigned char *)malloc(n + tn + 10);
    size_t seg = tn + 8;
    memcpy(o, jpg, 2);
    o[2] = 0xff, o[3] = 0xe1, o[4] = (unsigned char)(seg >> 8), o[5] = (unsigned char)seg;
    memcpy(o + 6, "Exif\0\0", 6);
    memcpy(o + 12, tiff, tn);
    memcpy(o + 12 + tn, jpg + 2, n - 2);
    *out_n = n + tn + 10;
    return o;
}

static unsigned warnings_seen;
static char last_warning[LTC_ERROR_MESSAGE_MAX];
static void count_warning(void *user, const char *msg)
{
    (void)user;
    warnings_seen++;
    snprintf(last_warning, sizeof last_warning, "%s", msg);
}

/* EXIF in both byte orders; the frame's relative exposure t ISO / (100 N^2); a damaged EXIF block is ignored
 * with a warning and the pixels still load; every truncation of the TIFF block fails cleanly or reads less. */
static void jpeg_exif(void)
{
    size_t n = 0, k, tn, jn;
    unsigned char *jpg = (unsigned char *)read_file(data_path("colmap/sphere_tiles/images/r_000.jpg"), &n), tiff[256];
    ltc_arena *a = plug_arena();
    int big;
    CHECK_MSG(jpg != NULL, "missing test input: %s", data_path("colmap/sphere_tiles/images/r_000.jpg"));
    if (!jpg)
        return;
    for (big = 0; big < 2; big++) {
        ltc_exif ex;
        ltc_error err = {LTC_OK, ""};
        unsigned char *j;
        ltc_image img;
        ltc_ldr_info ldr;
        tn = make_exif(tiff, big);
        CHECK_MSG(ltc_exif_parse(tiff, tn, &ex, &err) == LTC_OK, "%s", err.message);
        CHECK(ex.present == (LTC_EXIF_EXPOSURE_TIME | LTC_EXIF_F_NUMBER | LTC_EXIF_ISO | LTC_EXIF_WHITE_BALANCE |
                             LTC_EXIF_ORIENTATION));
        CHECK_NEAR(ex.exposure_time, 1.0 / 250.0, 1e-9, 1e-6);
        CHECK_NEAR(ex.f_number, 2.8, 0, 1e-6);
        CHECK(ex.iso == 400.0f && ex.white_balance == 1 && ex.orientation == 6);
        j = with_app1(jpg, n, tiff, tn, &jn);
        CHECK_MSG(ltc_jpeg_load_memory(j, jn, LTC_LDR_LINEARIZE, NULL, a, &img, &ldr, &err) == LTC_OK, "%s",
                  err.message);
        CHECK(ldr.exif.present == ex.present && ldr.exif.iso == 400.0f);
        if (big) { /* through the frame loader: the exposure */
            char dir[1100], path[1200];
            ltc_io io;
            ltc_frame fr;
            out_dir(dir, sizeof dir, "jpeg_exif");
            snprintf(path, sizeof path, "%s/exif.jpg", dir);
            write_bytes(path, j, jn);
            CHECK(ltc_file_io_open(path, &io, &err) == LTC_OK);
            memset(&fr, 0, sizeof fr);
            CHECK_MSG(ltc_frame_load_image(&io, "exif.jpg", NULL, a, &fr, &err) == LTC_OK, "%s", err.message);
            CHECK_NEAR(fr.exposure, (1.0 / 250.0) * 4.0 / (2.8 * 2.8), 0, 1e-5);
            CHECK(fr.clip != NULL && fr.exif.orientation == 6);
            ltc_file_io_close(&io);
        }
        free(j);
        /* every truncation of the TIFF block: an error or fewer fields, never a read outside it */
        for (k = 0; k < tn; k++) {
            ltc_exif e2;
            ltc_status s = ltc_exif_parse(tiff, k, &e2, &err);
            CHECK(s == LTC_OK || (s == LTC_ERR_FORMAT && err.message[0]));
            CHECK((e2.present & ~ex.present) == 0);
        }
    }
    /* a damaged Exif IFD offset: loads, with one warning naming the fault */
    {
        ltc_load_options o = options(0);
        ltc_error err = {LTC_OK, ""};
        unsigned char *j;
        ltc_image img;
        ltc_ldr_info ldr;
        tn = make_exif(tiff, 0);
        put32(tiff + 8 + 2 + 12 + 8, 0, 100000); /* ExifIFDPointer far outside */
        j = with_app1(jpg, n, tiff, tn, &jn);
        o.warning = count_warning;
        warnings_seen = 0;
        CHECK(ltc_jpeg_load_memory(j, jn, LTC_LDR_LINEARIZE, &o, a, &img, &ldr, &err) == LTC_OK);
        CHECK_MSG(warnings_seen == 1 && strstr(last_warning, "EXIF"), "%u warnings: %s", warnings_seen, last_warning);
        CHECK(ldr.exif.present == LTC_EXIF_ORIENTATION); /* what came before the fault */
        free(j);
    }
    free(jpg);
}

/* ---- 16-bit PNG ------------------------------------------------------------------------------------------- */

static size_t write_png16(const char *path, uint32_t w, uint32_t h, int channels, const uint16_t *px, int gamma_chunk)
{
    FILE *f = fopen(path, "wb");
    png_structp p = png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
    png_infop info = png_create_info_struct(p);
    uint32_t y;
    long size;
    if (!f || !p || !info || setjmp(png_jmpbuf(p))) {
        CHECK(0);
        return 0;
    }
    png_init_io(p, f);
    png_set_IHDR(p, info, w, h, 16, channels == 4 ? PNG_COLOR_TYPE_RGB_ALPHA : PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    if (gamma_chunk)
        png_set_gAMA(p, info, 1.0);
    png_write_info(p, info);
    png_set_swap(p); /* our samples are host (little-endian) order */
    for (y = 0; y < h; y++)
        png_write_row(p, (png_const_bytep)(px + (size_t)y * w * channels));
    png_write_end(p, info);
    png_destroy_write_struct(&p, &info);
    size = ftell(f);
    fclose(f);
    return (size_t)size;
}

/* 16-bit samples keep their precision: without a colour-space chunk they are sRGB-decoded codes v / 65535
 * (within 2e-6 of the double formula), with gAMA 1.0 libpng's linear values v / 65535; the clip flags mark
 * 65535 and all-zero pixels; alpha stays linear. */
static void png16(void)
{
    enum { W = 64, H = 4 };
    static uint16_t px[W * H * 4];
    char dir[1100], path[1200];
    int x, c, chunk, ch;
    out_dir(dir, sizeof dir, "png16");
    for (x = 0; x < W * H; x++)
        for (c = 0; c < 4; c++)
            px[4 * x + c] = (uint16_t)(c == 3 ? 65535 : (x * 1031 + c * 9973) % 65536);
    px[4 * 5 + 1] = 65535;              /* pixel 5 saturated */
    px[4 * 7] = px[4 * 7 + 1] = px[4 * 7 + 2] = 0; /* pixel 7 black */
    for (chunk = 0; chunk < 2; chunk++) {
        ltc_image img;
        ltc_ldr_info ldr;
        ltc_error err = {LTC_OK, ""};
        size_t n = 0;
        void *bytes;
        static uint16_t rgb[W * H * 3];
        for (ch = 3; ch <= 4; ch++) {
            const uint16_t *src = px;
            if (ch == 3) {
                for (x = 0; x < W * H; x++)
                    for (c = 0; c < 3; c++)
                        rgb[3 * x + c] = px[4 * x + c];
                src = rgb;
            }
            snprintf(path, sizeof path, "%s/p%d%d.png", dir, chunk, ch);
            write_png16(path, W, H, ch, src, chunk);
            bytes = read_file(path, &n);
            CHECK(bytes != NULL);
            if (!bytes)
                continue;
            CHECK_MSG(ltc_png_load_ldr(bytes, n, LTC_PNG_LINEARIZE, NULL, plug_arena(), &img, &ldr, &err) == LTC_OK,
                      "%s", err.message);
            free(bytes);
            CHECK(img.channels == (uint32_t)ch && ldr.bits == 16);
            if (img.channels != (uint32_t)ch)
                continue;
            for (x = 0; x < W * H; x++)
                for (c = 0; c < ch; c++) {
                    double v = px[4 * x + c] / 65535.0;
                    double want = c == 3 || chunk ? v : v <= 0.04045 ? v / 12.92 : pow((v + 0.055) / 1.055, 2.4);
                    CHECK_NEAR(img.data[ch * x + c], want, 2e-6, 1e-5);
                }
            CHECK(ldr.saturated_count >= 1 && (ldr.clip[5] & LTC_CLIP_SATURATED) && (ldr.clip[7] & LTC_CLIP_BLACK));
            CHECK(!(ldr.clip[6] & (LTC_CLIP_SATURATED | LTC_CLIP_BLACK)));
        }
    }
}

/* ---- NeRF: per-frame intrinsics, masks, memory ---------------------------------------------------------- */

/* Per-frame w / h / fl_x / cx / cy and OPENCV distortion override the dataset's; frames of different sizes
 * give width = height = 0; camera_model, k3, duplicates and bad per-frame values are refused by name. */
static void nerf_per_frame(void)
{
    static const char *const good =
        "{\"camera_angle_x\": 0.8, \"w\": 40, \"h\": 30, \"k1\": 0.01, \"camera_model\": \"OPENCV\", \"frames\": [\n"
        " {\"file_path\": \"a\", \"transform_matrix\": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]},\n"
        " {\"file_path\": \"b\", \"w\": 80, \"h\": 60, \"fl_x\": 70, \"fl_y\": 71, \"cx\": 41, \"cy\": 29.5, \"k1\": -0.1,"
        "  \"k2\": 0.02, \"p1\": 0.001, \"p2\": -0.002, \"extra\": {\"deep\": [1, [2, {\"x\": null}]]},"
        "  \"transform_matrix\": [[0,0,1,5],[1,0,0,0],[0,1,0,0],[0,0,0,1]]}],\n"
        " \"unused\": [1, 2, \"three\", {\"four\": [4]}]}";
    ltc_load_options o = options(LTC_LOAD_SKIP_FRAMES);
    ltc_dataset ds;
    ltc_error err = {LTC_OK, ""};
    CHECK_MSG(ltc_nerf_load(good, strlen(good), NULL, &o, plug_arena(), &ds, &err) == LTC_OK, "%s", err.message);
    if (ds.frame_count == 2) {
        const ltc_camera *c0 = &ds.frames[0].camera, *c1 = &ds.frames[1].camera;
        CHECK(ds.width == 0 && ds.height == 0);
        CHECK(c0->width == 40 && c0->height == 30 && c0->cx == 20.0f && c0->distortion[0] == 0.01f &&
              c0->distortion[1] == 0.0f);
        CHECK_NEAR(c0->fx, 20.0 / tan(0.4), 1e-4, 1e-6);
        CHECK(c1->width == 80 && c1->fx == 70.0f && c1->fy == 71.0f && c1->cx == 41.0f && c1->cy == 29.5f);
        CHECK(c1->distortion[0] == -0.1f && c1->distortion[1] == 0.02f && c1->distortion[2] == 0.001f &&
              c1->distortion[3] == -0.002f);
    }
    {
        static const struct {
            const char *json, *name;
            ltc_status st;
        } bad[] = {
            {"{\"camera_angle_x\": 0.5, \"w\": 4, \"h\": 4, \"camera_model\": \"OPENCV_FISHEYE\", \"frames\": [%s]}",
             "OPENCV_FISHEYE", LTC_ERR_UNSUPPORTED},
            {"{\"camera_angle_x\": 0.5, \"w\": 4, \"h\": 4, \"k3\": 0.1, \"frames\": [%s]}", "'k3'", LTC_ERR_UNSUPPORTED},
            {"{\"camera_angle_x\": 0.5, \"w\": 4, \"w\": 4, \"h\": 4, \"frames\": [%s]}", "'w' appears twice",
             LTC_ERR_FORMAT},
            {"{\"camera_angle_x\": 0.5, \"w\": 4, \"h\": 4, \"frames\": [%s], \"frames\": []}", "'frames' appears twice",
             LTC_ERR_FORMAT},
            {"{\"camera_angle_x\": 0.5, \"w\": 4, \"h\": 4, \"frames\": [%s, {\"file_path\": \"b\", \"fl_x\": -3, "
             "\"transform_matrix\": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}]}", "frame 1 'fl_x'", LTC_ERR_FORMAT},
            {"{\"camera_angle_x\": 0.5, \"w\": 4, \"h\": 4, \"frames\": [%s, {\"file_path\": \"b\", \"w\": 8, "
             "\"transform_matrix\": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}]}", "frame 1 'w' is given without 'h'",
             LTC_ERR_FORMAT},
            {"{\"camera_angle_x\": 0.5, \"w\": 4, \"h\": 4, \"k1\": \"big\", \"frames\": [%s]}", "'k1'", LTC_ERR_FORMAT},
            {"{\"camera_angle_x\": 0.5, \"w\": 4, \"h\": 4, \"frames\": [%s]} trailing", "after the top-level",
             LTC_ERR_FORMAT},
            {"{\"camera_angle_x\": 0.5, \"w\": 4, \"h\": 4, \"frames\": [%s,]}", "','", LTC_ERR_FORMAT},
            {"{\"camera_angle_x\": 0.5, \"w\": 4, \"h\": 4, \"x\": \"\\ud800\", \"frames\": [%s]}", "surrogate",
             LTC_ERR_FORMAT},
            {"{\"camera_angle_x\": 0.5, \"w\": 4, \"h\": 4, \"x\": 01, \"frames\": [%s]}", "byte", LTC_ERR_FORMAT},
        };
        static const char *const frame = "{\"file_path\": \"a\", \"transform_matrix\": [[1,0,0,0],[0,1,0,0],[0,0,1,0],"
                                         "[0,0,0,1]]}";
        size_t i;
        for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
            char json[1024];
            ltc_status s;
            snprintf(json, sizeof json, bad[i].json, frame);
            s = ltc_nerf_load(json, strlen(json), NULL, &o, plug_arena(), &ds, &err);
            CHECK_MSG(s == bad[i].st && strstr(err.message, bad[i].name), "case %zu: %s: %s", i, ltc_status_str(s),
                      err.message);
        }
    }
}

/* A transforms JSON with an unused 25-million-element array (50 MB) loads in memory that does not
 * grow with the array (getrusage's peak rises by less than 16 MiB beyond the text; cJSON built a 64-byte node
 * per element: 1.6 GB), and a nesting 100 000 deep inside an unused member fails cleanly. */
static void nerf_json_memory(void)
{
    const size_t elems = 25u << 20;
    static const char head[] = "{\"camera_angle_x\": 0.5, \"w\": 4, \"h\": 4, \"unused\": [";
    static const char tail[] = "0], \"frames\": [{\"file_path\": \"a\", \"transform_matrix\": [[1,0,0,0],[0,1,0,0],"
                               "[0,0,1,0],[0,0,0,1]]}]}";
    size_t n = sizeof head - 1 + 2 * elems + sizeof tail - 1, i, o = 0;
    char *json = (char *)malloc(n);
    struct rusage before, after;
    ltc_load_options opt = options(LTC_LOAD_SKIP_FRAMES);
    ltc_dataset ds;
    ltc_error err = {LTC_OK, ""};
    long grew_kb;
    CHECK(json != NULL);
    if (!json)
        return;
    memcpy(json, head, sizeof head - 1), o = sizeof head - 1;
    for (i = 0; i < elems; i++)
        json[o++] = '0', json[o++] = ',';
    memcpy(json + o, tail, sizeof tail - 1);
    plug_arena();
    getrusage(RUSAGE_SELF, &before);
    CHECK_MSG(ltc_nerf_load(json, n, NULL, &opt, plug_arena(), &ds, &err) == LTC_OK, "%s", err.message);
    getrusage(RUSAGE_SELF, &after);
    grew_kb = after.ru_maxrss - before.ru_maxrss;
    printf("a %zu-byte JSON with a %zu-element unused array: peak RSS grew by %ld KiB while it loaded\n", n, elems,
           grew_kb);
    CHECK_MSG(grew_kb < 16 * 1024, "peak RSS grew by %ld KiB", grew_kb);
    CHECK(ds.frame_count == 1);
    free(json);
    {
        const size_t depth = 100000;
        static const char h2[] = "{\"x\": ";
        char *deep = (char *)malloc(depth + 64);
        memcpy(deep, h2, sizeof h2 - 1);
        memset(deep + sizeof h2 - 1, '[', depth);
        CHECK(ltc_nerf_load(deep, depth + sizeof h2 - 1, NULL, &opt, plug_arena(), &ds, &err) == LTC_ERR_FORMAT);
        CHECK_MSG(strstr(err.message, "deeper"), "%s", err.message);
        free(deep);
    }
}

/* The committed JPEG transforms (frames images/r_NNN.jpg, masks masks/r_NNN.jpg.png): the masks load, with
 * masked_count = the EXR frames' pixels of coverage below 0.5 (how the generator made them); a mask of another
 * size is refused naming both files; LTC_LOAD_ALPHA_MASK on frames without alpha is refused naming the frame. */
static void nerf_masks(void)
{
    ltc_arena *a = plug_arena();
    ltc_asset exr, jpg;
    ltc_error err = {LTC_OK, ""};
    uint32_t f;
    CHECK_MSG(ltc_load_file(plug_registry(), data_path("blender/sphere_tiles/transforms_test.json"), NULL, a, &exr,
                            &err) == LTC_OK, "%s", err.message);
    CHECK_MSG(ltc_load_file(plug_registry(), data_path("colmap/sphere_tiles/transforms_jpeg.json"), NULL, a, &jpg,
                            &err) == LTC_OK, "%s", err.message);
    for (f = 0; f < 8 && jpg.kind == LTC_ASSET_DATASET && exr.kind == LTC_ASSET_DATASET; f++) {
        const ltc_frame *j = &jpg.dataset.frames[f];
        uint32_t i, want = 0;
        for (i = 0; i < 128u * 128u; i++)
            want += exr.dataset.frames[f].image.data[4 * i + 3] < 0.5f;
        CHECK(j->mask.data != NULL && j->mask.channels == 1 && j->mask_path && strstr(j->mask_path, "masks/"));
        CHECK_MSG(j->masked_count == want, "frame %u: %u masked, coverage says %u", f, j->masked_count, want);
        CHECK(j->clip != NULL && j->image.channels == 3);
    }
    {
        char dir[1100], path[1200], json[1024];
        ltc_image small;
        void *png = NULL;
        size_t n = 0;
        ltc_asset d;
        ltc_load_options o = options(LTC_LOAD_ALPHA_MASK);
        out_dir(dir, sizeof dir, "nerf_masks");
        snprintf(path, sizeof path, "cp '%s' '%s/f.jpg'", data_path("colmap/sphere_tiles/images/r_000.jpg"), dir);
        CHECK(system(path) == 0);
        CHECK(ltc_image_alloc(&small, a, 64, 64, 1, NULL) == LTC_OK);
        ltc_image_fill(&small, 1.0f);
        CHECK(ltc_png_encode(&small, &png, &n, NULL) == LTC_OK);
        snprintf(path, sizeof path, "%s/m.png", dir);
        write_bytes(path, png, n);
        free(png);
        snprintf(json, sizeof json, "{\"camera_angle_x\": 0.7, \"frames\": [{\"file_path\": \"f.jpg\", \"mask_path\": "
                 "\"m.png\", \"transform_matrix\": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}]}");
        snprintf(path, sizeof path, "%s/transforms.json", dir);
        write_bytes(path, json, strlen(json));
        CHECK(ltc_load_file(plug_registry(), path, NULL, a, &d, &err) == LTC_ERR_FORMAT);
        CHECK_MSG(strstr(err.message, "m.png") && strstr(err.message, "64x64") && strstr(err.message, "f.jpg") &&
                  strstr(err.message, "128x128"), "%s", err.message);
        snprintf(json, sizeof json, "{\"camera_angle_x\": 0.7, \"frames\": [{\"file_path\": \"f.jpg\", "
                 "\"transform_matrix\": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}]}");
        write_bytes(path, json, strlen(json));
        CHECK(ltc_load_file(plug_registry(), path, &o, a, &d, &err) == LTC_ERR_FORMAT);
        CHECK_MSG(strstr(err.message, "f.jpg") && strstr(err.message, "alpha"), "%s", err.message);
        snprintf(json, sizeof json, "{\"camera_angle_x\": 0.7, \"frames\": [{\"file_path\": \"f.jpg\", \"mask_path\": "
                 "\"../m.png\", \"transform_matrix\": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}]}");
        write_bytes(path, json, strlen(json));
        CHECK(ltc_load_file(plug_registry(), path, NULL, a, &d, &err) == LTC_ERR_INVALID_ARG);
        CHECK_MSG(strstr(err.message, "mask_path"), "%s", err.message);
    }
}

/* ---- COLMAP -------------------------------------------------------------------------------------------------- */

/* the largest difference between two cameras' rays over a grid of pixels (origins and unit directions) */
static double ray_difference(const ltc_camera *a, const ltc_camera *b)
{
    double worst = 0.0;
    int i, j, k;
    for (i = 0; i <= 16; i++)
        for (j = 0; j <= 16; j++) {
            float oa[3], da[3], ob[3], db[3];
            float x = (float)a->width * (float)j / 16.0f, y = (float)a->height * (float)i / 16.0f;
            ltc_camera_ray(a, x, y, oa, da);
            ltc_camera_ray(b, x, y, ob, db);
            for (k = 0; k < 3; k++) {
                worst = fmax(worst, fabs((double)oa[k] - ob[k]));
                worst = fmax(worst, fabs((double)da[k] - db[k]));
            }
        }
    return worst;
}

/* The COLMAP form of sphere_tiles' test split (text and binary, through every way of naming it) gives the
 * transforms' cameras: rays within 1e-5 (measured: printed); the JPEG frames and masks load with them. */
static void colmap_cameras(void)
{
    static const char *const paths[] = {"colmap/sphere_tiles/sparse/0", "colmap/sphere_tiles/sparse_bin/0",
                                        "colmap/sphere_tiles", "colmap/sphere_tiles/sparse/0/images.txt",
                                        "colmap/sphere_tiles/sparse_bin/0/cameras.bin"};
    ltc_arena *a = plug_arena();
    ltc_asset ref;
    ltc_error err = {LTC_OK, ""};
    ltc_load_options skip = options(LTC_LOAD_SKIP_FRAMES);
    size_t p;
    double worst = 0.0;
    CHECK_MSG(ltc_load_file(plug_registry(), data_path("blender/sphere_tiles/transforms_test.json"), &skip, a, &ref,
                            &err) == LTC_OK, "%s", err.message);
    for (p = 0; p < sizeof paths / sizeof paths[0]; p++) {
        ltc_dataset ds;
        ltc_dataset_options dopt;
        ltc_load_options o = options(p == 0 ? 0u : LTC_LOAD_SKIP_FRAMES);
        uint32_t f;
        memset(&dopt, 0, sizeof dopt);
        CHECK_MSG(ltc_load_dataset_path(plug_registry(), data_path(paths[p]), &dopt, &o, a, &ds, &err) == LTC_OK,
                  "%s: %s", paths[p], err.message);
        CHECK(strcmp(dopt.format, "colmap") == 0 && dopt.colmap.binary == (p == 1 || p == 4 ? 1u : 0u));
        CHECK_MSG(ds.frame_count == 8 && ds.width == 128 && ds.height == 128, "%s: %u frames", paths[p],
                  ds.frame_count);
        CHECK(dopt.colmap.cameras == 1 && dopt.colmap.model_frames[1] == 8);
        for (f = 0; f < ds.frame_count && f < ref.dataset.frame_count; f++) {
            const ltc_frame *fr = &ds.frames[f];
            char want[32];
            double d = ray_difference(&fr->camera, &ref.dataset.frames[f].camera);
            snprintf(want, sizeof want, "r_%03u.jpg", f);
            CHECK_STR(fr->file_path, want);
            CHECK_MSG(d < 1e-5, "%s frame %u: rays differ by %.3g", paths[p], f, d);
            worst = fmax(worst, d);
            if (p == 0) {
                CHECK(fr->image.width == 128 && fr->image.channels == 3 && fr->clip != NULL);
                CHECK(fr->mask.data != NULL && fr->masked_count > 0);
            }
        }
        if (p == 0)
            CHECK(dopt.colmap.masks == 8 && strstr(dopt.images_found, "images"));
    }
    printf("COLMAP (text, binary) vs transforms_test.json: rays agree within %.3g\n", worst);
}

/* the sphere_tiles model's two files, text */
static void *model_text(const char *file, size_t *n)
{
    char p[256];
    void *d;
    snprintf(p, sizeof p, "colmap/sphere_tiles/sparse/0/%s", file);
    d = read_file(data_path(p), n);
    CHECK_MSG(d != NULL, "missing test input: %s", data_path(p));
    return d;
}

/* an io whose open serves the committed JPEG frames (images) or masks */
static ltc_status images_open(void *user, const char *rel, ltc_io *out, ltc_error *err)
{
    char p[2048];
    snprintf(p, sizeof p, "%s/%s", (const char *)user, rel);
    if (!ltc_path_is_contained(rel))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "refusing %s", rel);
    return ltc_file_io_open(p, out, err);
}

static ltc_status load_variant(const char *cams, const char *imgs, const char *image_dir, ltc_dataset *ds,
                               ltc_error *err)
{
    ltc_io io;
    memset(&io, 0, sizeof io);
    io.version = LTC_PLUGIN_ABI_VERSION;
    io.user = (void *)image_dir;
    io.open = images_open;
    return ltc_colmap_load_memory(cams, strlen(cams), imgs, strlen(imgs), 0, NULL, &io, NULL, NULL, NULL, plug_arena(),
                                  ds, NULL, err);
}

/* Bad COLMAP models: each fails with a message naming the file and the item (camera, line, image, size). */
static void colmap_bad(void)
{
    char images_dir[1100];
    size_t cn = 0, in = 0, i;
    char *cams = (char *)model_text("cameras.txt", &cn), *imgs = (char *)model_text("images.txt", &in);
    static const char *const line1 = "1 0.5 0.5 0.5 0.5 0 0 4 1 r_000.jpg\n\n";
    static const struct {
        const char *cams, *imgs, *want[3];
        ltc_status st;
    } bad[] = {
        {"1 PINHOLE 128 128 100 100 64 64\n", "1 1 0 0 0 0 0 4 7 r_000.jpg\n\n",
         {"images.txt line 1", "camera 7", "cameras.txt lacks"}, LTC_ERR_FORMAT},
        {"1 FOO 128 128 100 100 64 64\n", "", {"cameras.txt line 1", "unknown model 'FOO'", ""}, LTC_ERR_UNSUPPORTED},
        {"3 OPENCV_FISHEYE 128 128 100 100 64 64 0 0 0 0\n", "", {"camera 3", "OPENCV_FISHEYE", ""},
         LTC_ERR_UNSUPPORTED},
        {"1 PINHOLE 128 128 100 64 64\n", "", {"cameras.txt line 1", "3 parameters, not 4", ""}, LTC_ERR_FORMAT},
        {"1 PINHOLE 64 64 100 100 32 32\n", "1 1 0 0 0 0 0 4 1 r_000.jpg\n\n",
         {"r_000.jpg is 128x128", "camera 1", "64x64"}, LTC_ERR_FORMAT},
        {"1 PINHOLE 128 128 -100 100 64 64\n", "", {"camera 1 parameter 0", "focal", ""}, LTC_ERR_FORMAT},
        {"1 PINHOLE 128 128 100 100 64 64\n1 PINHOLE 128 128 100 100 64 64\n", "1 1 0 0 0 0 0 4 1 r_000.jpg\n\n",
         {"camera id 1 appears twice", "", ""}, LTC_ERR_FORMAT},
        {"1 PINHOLE 128 128 100 100 64 64\n", "1 1 0 0 0 0 0 4 1 r_000.jpg\n\n2 1 0 0 0 0 0 4 1 r_000.jpg\n\n",
         {"'r_000.jpg' appears twice", "", ""}, LTC_ERR_FORMAT},
        {"1 PINHOLE 128 128 100 100 64 64\n", "1 0 0 0 0 0 0 4 1 r_000.jpg\n\n", {"zero quaternion", "r_000.jpg", ""},
         LTC_ERR_FORMAT},
        {"1 PINHOLE 128 128 100 100 64 64\n", "1 1 0 0 0 0 0 4 1 ../r_000.jpg\n\n", {"../r_000.jpg", "leaves", ""},
         LTC_ERR_INVALID_ARG},
        {"1 PINHOLE 128 128 100 100 64 64\n", "1 1 0 0 x 0 0 4 1 r_000.jpg\n\n", {"images.txt line 1", "'x'", ""},
         LTC_ERR_FORMAT},
        {"1 PINHOLE 128 128 100 100 64 64\n", "# nothing\n", {"lists no image", "", ""}, LTC_ERR_FORMAT},
    };
    snprintf(images_dir, sizeof images_dir, "%s", data_path("colmap/sphere_tiles/images"));
    for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        ltc_dataset ds;
        ltc_error err = {LTC_OK, ""};
        ltc_status s = load_variant(bad[i].cams, bad[i].imgs[0] ? bad[i].imgs : line1, images_dir, &ds, &err);
        int k, named = 1;
        for (k = 0; k < 3; k++)
            named &= strstr(err.message, bad[i].want[k]) != NULL;
        CHECK_MSG(s == bad[i].st && named, "case %zu: %s: %s", i, ltc_status_str(s), err.message);
        CHECK(ds.frames == NULL && ds.frame_count == 0);
    }
    /* a truncated JPEG among the photographs: the message names it */
    {
        char dir[1100], path[1200];
        size_t n = 0;
        void *j = read_file(data_path("colmap/sphere_tiles/images/r_001.jpg"), &n);
        ltc_dataset ds;
        ltc_error err = {LTC_OK, ""};
        out_dir(dir, sizeof dir, "colmap_bad");
        snprintf(path, sizeof path, "%s/r_000.jpg", dir);
        if (j)
            write_bytes(path, j, n / 3);
        free(j);
        CHECK(load_variant("1 PINHOLE 128 128 100 100 64 64\n", line1, dir, &ds, &err) == LTC_ERR_FORMAT);
        CHECK_MSG(strstr(err.message, "r_000.jpg") && strstr(err.message, "ends early"), "%s", err.message);
    }
    /* every prefix of the real model's files fails cleanly or loads fewer images; every prefix of the binary
     * files likewise (never a read past the end) */
    if (cams && imgs) {
        size_t cut;
        int ok = 0;
        for (cut = 0; cut <= in; cut += 29) {
            ltc_dataset ds;
            ltc_error err = {LTC_OK, ""};
            ltc_load_options o = options(LTC_LOAD_SKIP_FRAMES);
            ltc_status s = ltc_colmap_load_memory(cams, cn, imgs, cut, 0, NULL, NULL, NULL, NULL, &o, plug_arena(), &ds,
                                                  NULL, &err);
            CHECK(s == LTC_OK ? ds.frame_count <= 8 : err.message[0] != 0);
            ok += s == LTC_OK;
        }
        CHECK(ok > 0);
    }
    {
        size_t bc = 0, bi = 0, cut;
        void *cb = read_file(data_path("colmap/sphere_tiles/sparse_bin/0/cameras.bin"), &bc);
        void *ib = read_file(data_path("colmap/sphere_tiles/sparse_bin/0/images.bin"), &bi);
        CHECK(cb && ib);
        for (cut = 0; cb && ib && cut < bi; cut++) {
            ltc_dataset ds;
            ltc_error err = {LTC_OK, ""};
            ltc_load_options o = options(LTC_LOAD_SKIP_FRAMES);
            ltc_status s = ltc_colmap_load_memory(cb, bc, ib, cut, 1, NULL, NULL, NULL, NULL, &o, plug_arena(), &ds, NULL,
                                                  &err);
            CHECK_MSG(s == LTC_ERR_FORMAT && strstr(err.message, "images.bin"), "cut %zu: %s", cut, err.message);
        }
        for (cut = 0; cb && ib && cut < bc; cut++) {
            ltc_dataset ds;
            ltc_error err = {LTC_OK, ""};
            ltc_load_options o = options(LTC_LOAD_SKIP_FRAMES);
            ltc_status s = ltc_colmap_load_memory(cb, cut, ib, bi, 1, NULL, NULL, NULL, NULL, &o, plug_arena(), &ds, NULL,
                                                  &err);
            CHECK_MSG(s != LTC_OK && strstr(err.message, "cameras.bin"), "cut %zu: %s", cut, err.message);
        }
        free(cb);
        free(ib);
    }
    free(cams);
    free(imgs);
}

/* A similarity x' = s Q x + T moves every camera centre so and turns its axes by Q; world up -y, y and auto
 * turn the world as documented (auto: the cameras' mean up becomes +Z); the similarity parser refuses what is
 * not a rotation times a positive scale. */
static void colmap_similarity(void)
{
    size_t cn = 0, in = 0, f;
    char *cams = (char *)model_text("cameras.txt", &cn), *imgs = (char *)model_text("images.txt", &in);
    ltc_arena *a = plug_arena();
    ltc_load_options o = options(LTC_LOAD_SKIP_FRAMES);
    ltc_dataset base, moved, up;
    ltc_colmap_options copt;
    ltc_error err = {LTC_OK, ""};
    static const char sim_text[] = "# a turn of 90 degrees about z, scale 2, then a shift\n0 -2 0 1\n2 0 0 -3\n"
                                   "0, 0, 2, 0.5\n0 0 0 1\n";
    double S[16];
    int w;
    if (!cams || !imgs)
        return;
    CHECK_MSG(ltc_similarity_parse(sim_text, strlen(sim_text), "sim.txt", S, &err) == LTC_OK, "%s", err.message);
    CHECK(ltc_colmap_load_memory(cams, cn, imgs, in, 0, NULL, NULL, NULL, NULL, &o, a, &base, NULL, &err) == LTC_OK);
    memset(&copt, 0, sizeof copt);
    memcpy(copt.similarity, S, sizeof S);
    copt.has_similarity = 1;
    CHECK_MSG(ltc_colmap_load_memory(cams, cn, imgs, in, 0, NULL, NULL, NULL, &copt, &o, a, &moved, NULL, &err) ==
              LTC_OK, "%s", err.message);
    for (f = 0; f < base.frame_count && f < moved.frame_count; f++) {
        const float *b = base.frames[f].camera.c2w, *m = moved.frames[f].camera.c2w;
        int r, c;
        for (r = 0; r < 3; r++) {
            double want = S[4 * r] * b[3] + S[4 * r + 1] * b[7] + S[4 * r + 2] * b[11] + S[4 * r + 3];
            CHECK_NEAR(m[4 * r + 3], want, 1e-5, 1e-6);
            for (c = 0; c < 3; c++) { /* axes turned by Q = S / 2 */
                double axis = (S[4 * r] * b[c] + S[4 * r + 1] * b[4 + c] + S[4 * r + 2] * b[8 + c]) / 2.0;
                CHECK_NEAR(m[4 * r + c], axis, 1e-6, 0);
            }
        }
        CHECK(copt.applied[0] == S[0] && copt.applied[3] == S[3]);
    }
    for (w = LTC_WORLD_UP_Y; w <= LTC_WORLD_UP_AUTO; w++) {
        double mean[3] = {0, 0, 0}, l;
        memset(&copt, 0, sizeof copt);
        copt.world_up = (uint32_t)w;
        CHECK_MSG(ltc_colmap_load_memory(cams, cn, imgs, in, 0, NULL, NULL, NULL, &copt, &o, a, &up, NULL, &err) ==
                  LTC_OK, "%s", err.message);
        for (f = 0; f < up.frame_count; f++) {
            const float *b = base.frames[f].camera.c2w, *u = up.frames[f].camera.c2w;
            int k;
            for (k = 0; k < 3; k++)
                mean[k] += u[4 * k + 1];
            if (w == LTC_WORLD_UP_Y) { /* (x, y, z) -> (x, -z, y) */
                CHECK_NEAR(u[3], b[3], 1e-5, 0);
                CHECK_NEAR(u[7], -b[11], 1e-5, 0);
                CHECK_NEAR(u[11], b[7], 1e-5, 0);
            } else if (w == LTC_WORLD_UP_NEG_Y) { /* (x, y, z) -> (x, z, -y) */
                CHECK_NEAR(u[7], b[11], 1e-5, 0);
                CHECK_NEAR(u[11], -b[7], 1e-5, 0);
            }
        }
        l = sqrt(mean[0] * mean[0] + mean[1] * mean[1] + mean[2] * mean[2]);
        if (w == LTC_WORLD_UP_AUTO)
            CHECK_MSG(fabs(mean[0] / l) < 1e-5 && fabs(mean[1] / l) < 1e-5 && mean[2] > 0, "mean up %g %g %g",
                      mean[0] / l, mean[1] / l, mean[2] / l);
    }
    {
        static const char *const bad[] = {"1 0 0 0 0 1 0 0 0 0 -1 0", "1 0 0 0 0 2 0 0 0 0 1 0",
                                          "1 0 0 0 0 1 0 0 0 0 1", "1 0 0 0 0 1 0 0 0 0 1 0 0 0 1 1",
                                          "1 0 0 0 0 1 0 0 0 0 1 zero"};
        static const char *const why[] = {"reflection", "not a rotation", "11 numbers", "last row", "'zero'"};
        size_t i;
        for (i = 0; i < 5; i++) {
            CHECK(ltc_similarity_parse(bad[i], strlen(bad[i]), "s.txt", S, &err) == LTC_ERR_FORMAT);
            CHECK_MSG(strstr(err.message, "s.txt") && strstr(err.message, why[i]), "%zu: %s", i, err.message);
        }
    }
    free(cams);
    free(imgs);
}

/* a fixed pseudo-random number in [0, 1) for index i */
static double rnd_unit(int i)
{
    uint64_t x = (uint64_t)(i + 1) * 0x9e3779b97f4a7c15ull;
    x ^= x >> 31, x *= 0xbf58476d1ce4e5b9ull, x ^= x >> 27;
    return (double)(x >> 11) * (1.0 / 9007199254740992.0);
}

/* COLMAP's own projection, written out here in double (X_cam = R(q) X + t, its camera looking down +Z with +Y
 * down; OPENCV / RADIAL / SIMPLE_RADIAL distortion of (X/Z, Y/Z); pixel = f (u', v') + c), against the loaded
 * cameras' ltc_camera_project (within 2e-3 px at 1600 x 1200) and ltc_camera_ray (the ray of that pixel passes the
 * point within 1e-5 of its distance). */
static void colmap_distortion(void)
{
    static const char cams[] = "1 OPENCV 1600 1200 1210.5 1190.25 801.5 598.75 -0.12 0.035 0.0009 -0.0006\n"
                               "2 RADIAL 1600 1200 1300 800 600 0.05 -0.01\n"
                               "3 SIMPLE_RADIAL 1600 1200 1250 799 601 -0.08\n";
    static const char imgs[] = "1 0.9 0.1 -0.3 0.2 0.3 -0.2 4.5 1 a.jpg\n\n"
                               "2 0.2 0.7 0.4 -0.5 -0.4 0.1 5 2 b.jpg\n\n"
                               "3 0.6 -0.5 0.5 0.3 0.2 0.3 4 3 c.jpg\n\n";
    static const double K[3][8] = {{1210.5, 1190.25, 801.5, 598.75, -0.12, 0.035, 0.0009, -0.0006},
                                   {1300, 1300, 800, 600, 0.05, -0.01, 0, 0},
                                   {1250, 1250, 799, 601, -0.08, 0, 0, 0}};
    static const double Q[3][7] = {{0.9, 0.1, -0.3, 0.2, 0.3, -0.2, 4.5}, {0.2, 0.7, 0.4, -0.5, -0.4, 0.1, 5},
                                   {0.6, -0.5, 0.5, 0.3, 0.2, 0.3, 4}};
    ltc_load_options o = options(LTC_LOAD_SKIP_FRAMES);
    ltc_dataset ds;
    ltc_error err = {LTC_OK, ""};
    uint32_t f;
    int hit = 0;
    double worst_px = 0.0, worst_ray = 0.0;
    CHECK_MSG(ltc_colmap_load_memory(cams, strlen(cams), imgs, strlen(imgs), 0, NULL, NULL, NULL, NULL, &o, plug_arena(),
                                     &ds, NULL, &err) == LTC_OK, "%s", err.message);
    for (f = 0; f < ds.frame_count; f++) {
        const ltc_camera *c = &ds.frames[f].camera;
        const double *k = K[f], *q = Q[f];
        double n = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
        double w = q[0] / n, x = q[1] / n, y = q[2] / n, z = q[3] / n, R[9], C[3];
        int i, m;
        R[0] = 1 - 2 * (y * y + z * z), R[1] = 2 * (x * y - w * z), R[2] = 2 * (x * z + w * y);
        R[3] = 2 * (x * y + w * z), R[4] = 1 - 2 * (x * x + z * z), R[5] = 2 * (y * z - w * x);
        R[6] = 2 * (x * z - w * y), R[7] = 2 * (y * z + w * x), R[8] = 1 - 2 * (x * x + y * y);
        for (m = 0; m < 3; m++)
            C[m] = -(R[m] * q[4] + R[3 + m] * q[5] + R[6 + m] * q[6]);
        for (i = 0; i < 3; i++)
            CHECK_NEAR(c->c2w[4 * i + 3], C[i], 1e-5, 1e-6);
        for (i = 0; i < 400; i++) {
            double X[3], Xc[3], u, v, r2, s, ud, vd, px, py, t = 0, d2 = 0;
            float p[3], fx, fy, depth, o3[3], d3[3];
            /* a point in COLMAP's camera frame, inside the lens's monotonic range (|(u, v)| <= 1), to the world */
            Xc[2] = 1.0 + 4.0 * rnd_unit(i * 7 + 100 * (int)f);
            Xc[0] = Xc[2] * 1.4 * (rnd_unit(i * 7 + 1 + 100 * (int)f) - 0.5);
            Xc[1] = Xc[2] * 1.4 * (rnd_unit(i * 7 + 2 + 100 * (int)f) - 0.5);
            for (m = 0; m < 3; m++) /* X = R^T (Xc - t) */
                X[m] = R[m] * (Xc[0] - q[4]) + R[3 + m] * (Xc[1] - q[5]) + R[6 + m] * (Xc[2] - q[6]);
            for (m = 0; m < 3; m++) /* and back through the float point the camera will see */
                X[m] = (float)X[m];
            for (m = 0; m < 3; m++)
                Xc[m] = R[3 * m] * X[0] + R[3 * m + 1] * X[1] + R[3 * m + 2] * X[2] + q[4 + m];
            u = Xc[0] / Xc[2], v = Xc[1] / Xc[2];
            r2 = u * u + v * v;
            s = k[4] * r2 + k[5] * r2 * r2;
            ud = u + u * s + 2 * k[6] * u * v + k[7] * (r2 + 2 * u * u);
            vd = v + v * s + 2 * k[7] * u * v + k[6] * (r2 + 2 * v * v);
            px = k[0] * ud + k[2], py = k[1] * vd + k[3];
            if (px < 0 || py < 0 || px > 1600 || py > 1200)
                continue;
            hit++;
            for (m = 0; m < 3; m++)
                p[m] = (float)X[m];
            CHECK(ltc_camera_project(c, p, &fx, &fy, &depth) == 1);
            worst_px = fmax(worst_px, fmax(fabs(fx - px), fabs(fy - py)));
            ltc_camera_ray(c, (float)px, (float)py, o3, d3);
            for (m = 0; m < 3; m++)
                t += (X[m] - o3[m]) * d3[m];
            for (m = 0; m < 3; m++)
                d2 += (o3[m] + t * d3[m] - X[m]) * (o3[m] + t * d3[m] - X[m]);
            worst_ray = fmax(worst_ray, sqrt(d2) / t);
        }
    }
    printf("COLMAP's projection vs the loaded cameras: %d points, %.3g px, rays within %.3g of the distance\n", hit,
           worst_px, worst_ray);
    CHECK(hit > 600);
    CHECK_MSG(worst_px < 2e-3, "%.3g px", worst_px);
    CHECK_MSG(worst_ray < 1e-5, "%.3g", worst_ray);
}

/* The committed COLMAP files are what tests/plugins/make_colmap_data.c makes (run again into a scratch folder,
 * compared byte for byte). */
static void colmap_data_current(void)
{
    static const char *const files[] = {"sparse/0/cameras.txt", "sparse/0/images.txt", "sparse/0/points3D.txt",
                                        "sparse_bin/0/cameras.bin", "sparse_bin/0/images.bin",
                                        "sparse_bin/0/points3D.bin", "transforms_jpeg.json"};
    char dir[1100], cmd[3000], p[2300];
    size_t i;
    out_dir(dir, sizeof dir, "colmap_data");
    snprintf(cmd, sizeof cmd, "'%s' '%s' '%s/gen' >/dev/null", LTC_MAKE_COLMAP_DATA, data_dir(), dir);
    CHECK(system(cmd) == 0);
    for (i = 0; i < sizeof files / sizeof files[0]; i++) {
        size_t na = 0, nb = 0;
        void *x, *y;
        char rel[256];
        snprintf(p, sizeof p, "%s/gen/%s", dir, files[i]);
        x = read_file(p, &na);
        snprintf(rel, sizeof rel, "colmap/sphere_tiles/%s", files[i]);
        y = read_file(data_path(rel), &nb);
        CHECK_MSG(x && y && na == nb && memcmp(x, y, na) == 0, "%s differs from what make_colmap_data writes",
                  files[i]);
        free(x);
        free(y);
    }
}

/* ---- OBJ and PLY ------------------------------------------------------------------------------------------- */

/* sphere_tiles' mesh.glb written as OBJ (v / vt / vn per vertex) and as PLY (ASCII and binary little / big
 * endian), in glTF's frame as glTF stores it; all load to the same mesh and give the same G-buffers from the
 * dataset's cameras (coverage exactly, positions / normals / uvs within 1e-5). And the same files' coordinates
 * as Z up (LTC_LOAD_MESH_Z_UP) are the glTF coordinates themselves. */
static void write_obj_ply(const ltc_mesh *m, const char *dir)
{
    char path[1200];
    FILE *f;
    uint32_t v, t;
    int fmt;
    snprintf(path, sizeof path, "%s/mesh.obj", dir);
    f = fopen(path, "w");
    CHECK(f != NULL);
    if (!f)
        return;
    fprintf(f, "# sphere_tiles mesh.glb, Y up as glTF stores it\n");
    for (v = 0; v < m->vertex_count; v++) {
        float g[3], n[3];
        ltc_world_to_gltf(m->positions + 3 * v, g);
        ltc_world_to_gltf(m->normals + 3 * v, n);
        fprintf(f, "v %.9g %.9g %.9g\nvt %.9g %.9g\nvn %.9g %.9g %.9g\n", g[0], g[1], g[2], m->uvs[2 * v],
                1.0 - (double)m->uvs[2 * v + 1], n[0], n[1], n[2]);
    }
    for (t = 0; t < m->index_count / 3; t++) {
        const uint32_t *i = m->indices + 3 * t;
        fprintf(f, "f %u/%u/%u %u/%u/%u %u/%u/%u\n", i[0] + 1, i[0] + 1, i[0] + 1, i[1] + 1, i[1] + 1, i[1] + 1, i[2] + 1,
                i[2] + 1, i[2] + 1);
    }
    fclose(f);
    for (fmt = 0; fmt < 3; fmt++) {
        static const char *const names[3] = {"ascii", "binary_little_endian", "binary_big_endian"};
        snprintf(path, sizeof path, "%s/mesh_%d.ply", dir, fmt);
        f = fopen(path, "wb");
        CHECK(f != NULL);
        if (!f)
            return;
        fprintf(f, "ply\nformat %s 1.0\ncomment sphere_tiles mesh.glb\nelement vertex %u\nproperty float x\n"
                   "property float y\nproperty float z\nproperty float nx\nproperty float ny\nproperty float nz\n"
                   "property float s\nproperty float t\nelement face %u\nproperty list uchar int vertex_indices\n"
                   "end_header\n", names[fmt], m->vertex_count, m->index_count / 3);
        for (v = 0; v < m->vertex_count; v++) {
            float vals[8];
            ltc_world_to_gltf(m->positions + 3 * v, vals);
            ltc_world_to_gltf(m->normals + 3 * v, vals + 3);
            vals[6] = m->uvs[2 * v];
            vals[7] = 1.0f - m->uvs[2 * v + 1];
            if (fmt == 0) {
                fprintf(f, "%.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g\n", vals[0], vals[1], vals[2], vals[3], vals[4],
                        vals[5], vals[6], vals[7]);
            } else {
                int k, b;
                for (k = 0; k < 8; k++) {
                    unsigned char by[4];
                    uint32_t u;
                    memcpy(&u, &vals[k], 4);
                    for (b = 0; b < 4; b++)
                        by[fmt == 1 ? b : 3 - b] = (unsigned char)(u >> (8 * b));
                    fwrite(by, 1, 4, f);
                }
            }
        }
        for (t = 0; t < m->index_count / 3; t++) {
            const uint32_t *i = m->indices + 3 * t;
            if (fmt == 0) {
                fprintf(f, "3 %u %u %u\n", i[0], i[1], i[2]);
            } else {
                int k, b;
                fputc(3, f);
                for (k = 0; k < 3; k++) {
                    unsigned char by[4];
                    for (b = 0; b < 4; b++)
                        by[fmt == 1 ? b : 3 - b] = (unsigned char)(i[k] >> (8 * b));
                    fwrite(by, 1, 4, f);
                }
            }
        }
        fclose(f);
    }
}

static void obj_ply_gbuffers(void)
{
    static const char *const files[] = {"mesh.obj", "mesh_0.ply", "mesh_1.ply", "mesh_2.ply"};
    ltc_arena *a = plug_arena();
    ltc_asset glb, cams;
    ltc_error err = {LTC_OK, ""};
    ltc_load_options skip = options(LTC_LOAD_SKIP_FRAMES);
    char dir[1100], path[1200];
    ltc_scene ref_scene;
    size_t k;
    uint32_t f;
    double worst = 0.0;
    CHECK_MSG(ltc_load_file(plug_registry(), data_path("blender/sphere_tiles/mesh.glb"), NULL, a, &glb, &err) == LTC_OK,
              "%s", err.message);
    CHECK(ltc_load_file(plug_registry(), data_path("blender/sphere_tiles/transforms_test.json"), &skip, a, &cams,
                        &err) == LTC_OK);
    if (glb.kind != LTC_ASSET_MESH || !glb.mesh.normals || !glb.mesh.uvs || cams.kind != LTC_ASSET_DATASET)
        return;
    out_dir(dir, sizeof dir, "obj_ply");
    write_obj_ply(&glb.mesh, dir);
    CHECK_MSG(ltc_scene_build(&ref_scene, &glb.mesh, a, &err) == LTC_OK, "%s", err.message);
    for (k = 0; k < sizeof files / sizeof files[0]; k++) {
        ltc_asset m, zup;
        ltc_load_options oz = options(LTC_LOAD_MESH_Z_UP);
        ltc_scene sc;
        uint32_t v;
        snprintf(path, sizeof path, "%s/%s", dir, files[k]);
        CHECK_MSG(ltc_load_file(plug_registry(), path, NULL, a, &m, &err) == LTC_OK, "%s", err.message);
        CHECK_MSG(m.kind == LTC_ASSET_MESH && m.mesh.vertex_count == glb.mesh.vertex_count &&
                  m.mesh.index_count == glb.mesh.index_count, "%s: %u vertices, %u indices", files[k],
                  m.mesh.vertex_count, m.mesh.index_count);
        if (m.mesh.vertex_count != glb.mesh.vertex_count || m.mesh.index_count != glb.mesh.index_count)
            continue;
        CHECK_MSG(memcmp(m.mesh.indices, glb.mesh.indices, glb.mesh.index_count * sizeof(uint32_t)) == 0, "%s: indices",
                  files[k]);
        for (v = 0; v < 3 * m.mesh.vertex_count; v++) {
            CHECK(m.mesh.positions[v] == glb.mesh.positions[v]);
            CHECK_NEAR(m.mesh.normals[v], glb.mesh.normals[v], 1e-6, 0);
        }
        for (v = 0; v < 2 * m.mesh.vertex_count; v++)
            CHECK_NEAR(m.mesh.uvs[v], glb.mesh.uvs[v], 1e-6, 0);
        CHECK(ltc_load_file(plug_registry(), path, &oz, a, &zup, &err) == LTC_OK);
        for (v = 0; v < m.mesh.vertex_count && zup.kind == LTC_ASSET_MESH; v++) {
            float g[3];
            ltc_world_to_gltf(glb.mesh.positions + 3 * v, g);
            CHECK_MSG(zup.mesh.positions[3 * v] == g[0] && zup.mesh.positions[3 * v + 1] == g[1] &&
                      zup.mesh.positions[3 * v + 2] == g[2], "%s vertex %u: %.9g %.9g %.9g vs %.9g %.9g %.9g", files[k],
                      v, zup.mesh.positions[3 * v], zup.mesh.positions[3 * v + 1], zup.mesh.positions[3 * v + 2], g[0],
                      g[1], g[2]);
        }
        CHECK_MSG(ltc_scene_build(&sc, &m.mesh, a, &err) == LTC_OK, "%s", err.message);
        for (f = 0; f < 3; f++) {
            ltc_gbuffer g0, g1;
            ltc_arena_mark mk = ltc_arena_save(a);
            uint32_t p;
            int c;
            CHECK(ltc_gbuffer_render(&g0, &ref_scene, &cams.dataset.frames[f].camera, 2, NULL, a, &err) == LTC_OK);
            CHECK(ltc_gbuffer_render(&g1, &sc, &cams.dataset.frames[f].camera, 2, NULL, a, &err) == LTC_OK);
            CHECK(g0.point_count == g1.point_count && g0.point_count > 1000);
            CHECK(memcmp(g0.coverage, g1.coverage, sizeof(float) * g0.width * g0.height) == 0);
            for (p = 0; p < g0.point_count && p < g1.point_count; p++) {
                CHECK(g0.pixel[p] == g1.pixel[p] && g0.triangle[p] == g1.triangle[p]);
                for (c = 0; c < 3; c++) {
                    worst = fmax(worst, fabs((double)g0.position[c][p] - g1.position[c][p]));
                    worst = fmax(worst, fabs((double)g0.normal[c][p] - g1.normal[c][p]));
                }
                for (c = 0; c < 2; c++)
                    worst = fmax(worst, fabs((double)g0.uv[c][p] - g1.uv[c][p]));
            }
            ltc_arena_rewind(a, mk);
        }
    }
    printf("OBJ / PLY vs glTF G-buffers (3 views each): largest difference %.3g\n", worst);
    CHECK_MSG(worst < 1e-5, "G-buffers differ by %.3g", worst);
}

/* Bad meshes: each fails naming the file and the item; truncations of a binary PLY fail cleanly. */
static void mesh_bad(void)
{
    static const char ply_head[] = "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nproperty float y\n"
                                   "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
                                   "0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n";
    static const struct {
        int obj;
        const char *text, *want;
    } bad[] = {
        {0, "5 0 1 2 3 4\n", "mesh.ply: face 0 has 5 vertices"},
        {0, "2 0 1\n", "face 0 has 2 vertices"},
        {0, "3 0 1 7\n", "face 0 vertex index 7"},
        {0, "3 0 1 x\n", "face 0: a"},
        {0, "3 0 1\n", "face 0: the data ends early"},
        {1, "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 3 4 5\n", "mesh.obj: face 1 has 5 vertices"},
        {1, "v 0 0 0\nv 1 0 0\nf 1 2 9\n", "face 0 vertex 9 of 2"},
        {1, "v 0 0 0\nv 1 0 0\nv 1 1 0\nvt 0 0\nf 1/1 2/5 3/1\n", "face 0 texture coordinate 5 of 1"},
        {1, "v 0 0 1e999\nv 1 0 0\nv 1 1 0\nf 1 2 3\n", "vertex 0 position is not finite"},
    };
    size_t i;
    for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        char text[1024];
        ltc_mesh m;
        ltc_error err = {LTC_OK, ""};
        ltc_status s;
        if (bad[i].obj) {
            s = ltc_obj_load_memory(bad[i].text, strlen(bad[i].text), "mesh.obj", NULL, NULL, plug_arena(), &m, &err);
        } else {
            snprintf(text, sizeof text, "%s%s", ply_head, bad[i].text);
            s = ltc_ply_load_memory(text, strlen(text), "mesh.ply", NULL, plug_arena(), &m, &err);
        }
        CHECK_MSG(s != LTC_OK && strstr(err.message, bad[i].want), "case %zu: %s: %s", i, ltc_status_str(s),
                  err.message);
    }
    /* limits: counts refused before memory is taken */
    {
        static const char big[] = "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\n"
                                  "property float y\nproperty float z\nend_header\n";
        ltc_mesh m;
        ltc_error err = {LTC_OK, ""};
        ltc_load_options o = options(0);
        CHECK(ltc_ply_load_memory(big, sizeof big - 1, "big.ply", NULL, plug_arena(), &m, &err) == LTC_ERR_LIMIT);
        o.limits.max_vertices = 1000;
        CHECK(ltc_ply_load_memory(big, sizeof big - 1, "big.ply", &o, plug_arena(), &m, &err) == LTC_ERR_LIMIT);
        CHECK_MSG(strstr(err.message, "4000000000 vertices"), "%s", err.message);
    }
    /* a binary PLY cut anywhere */
    {
        char dir[1100], path[1200];
        size_t n = 0, cut;
        unsigned char *bytes;
        ltc_arena *a = plug_arena();
        ltc_asset glb;
        ltc_error err = {LTC_OK, ""};
        int failed = 0, tried = 0;
        CHECK(ltc_load_file(plug_registry(), data_path("blender/sphere_tiles/mesh.glb"), NULL, a, &glb, &err) == LTC_OK);
        out_dir(dir, sizeof dir, "mesh_bad");
        if (glb.kind == LTC_ASSET_MESH)
            write_obj_ply(&glb.mesh, dir);
        snprintf(path, sizeof path, "%s/mesh_1.ply", dir);
        bytes = (unsigned char *)read_file(path, &n);
        CHECK(bytes != NULL);
        for (cut = 0; bytes && cut < n; cut += 997) {
            ltc_mesh m;
            ltc_status s = ltc_ply_load_memory(bytes, cut, "cut.ply", NULL, a, &m, &err);
            tried++;
            failed += s != LTC_OK && err.message[0] && strstr(err.message, "cut.ply");
        }
        CHECK_MSG(failed == tried, "%d of %d cuts loaded or failed without naming the file", tried - failed, tried);
        free(bytes);
    }
}

/* ltc_mesh_apply_similarity: positions by the matrix, normals by its rotation. */
static void mesh_similarity(void)
{
    static const char ply[] = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                              "property float z\nproperty float nx\nproperty float ny\nproperty float nz\nelement face 1\n"
                              "property list uchar int vertex_indices\nend_header\n1 0 0 0 0 1\n0 1 0 0 0 1\n0 0 1 0 0 1\n"
                              "3 0 1 2\n";
    static const double S[16] = {0, -2, 0, 1, 2, 0, 0, -3, 0, 0, 2, 0.5, 0, 0, 0, 1};
    ltc_load_options o = options(LTC_LOAD_MESH_Z_UP);
    ltc_mesh m;
    ltc_error err = {LTC_OK, ""};
    CHECK(ltc_ply_load_memory(ply, sizeof ply - 1, "s.ply", &o, plug_arena(), &m, &err) == LTC_OK);
    CHECK(ltc_mesh_apply_similarity(&m, S, &err) == LTC_OK);
    CHECK(m.positions[0] == 1.0f && m.positions[1] == -1.0f && m.positions[2] == 0.5f); /* (1,0,0) */
    CHECK(m.positions[3] == -1.0f && m.positions[4] == -3.0f);                         /* (0,1,0) */
    CHECK(m.normals[2] == 1.0f && m.normals[0] == 0.0f && m.bbox_max[2] == 2.5f);
    {
        double R[16];
        memcpy(R, S, sizeof R);
        R[10] = -2;
        CHECK(ltc_mesh_apply_similarity(&m, R, &err) == LTC_ERR_INVALID_ARG);
    }
}

/* A glTF whose base-colour texture is a JPEG (BoxTextured with its PNG re-encoded at quality 95): the texture
 * decodes (code values, sRGB) to within JPEG's error of the PNG's. */
static void gltf_jpeg_texture(void)
{
    ltc_arena *a = plug_arena();
    char dir[1100], path[1200];
    size_t n = 0, i, k;
    char *gltf = (char *)read_file(data_path("gltf/BoxTextured/glTF/BoxTextured.gltf"), &n), *at;
    ltc_asset png_mesh, jpg_mesh;
    ltc_error err = {LTC_OK, ""};
    ltc_image rgb;
    void *jpg = NULL;
    size_t jn = 0;
    double worst = 0.0, mean = 0.0;
    CHECK_MSG(gltf != NULL, "missing test input: %s", data_path("gltf/BoxTextured/glTF/BoxTextured.gltf"));
    if (!gltf)
        return;
    CHECK_MSG(ltc_load_file(plug_registry(), data_path("gltf/BoxTextured/glTF/BoxTextured.gltf"), NULL, a, &png_mesh,
                            &err) == LTC_OK, "%s", err.message);
    if (png_mesh.kind != LTC_ASSET_MESH || png_mesh.mesh.texture_count != 1 || !png_mesh.mesh.textures[0].data) {
        CHECK(0);
        free(gltf);
        return;
    }
    {
        const ltc_image *t = &png_mesh.mesh.textures[0];
        CHECK(ltc_image_alloc(&rgb, a, t->width, t->height, 3, NULL) == LTC_OK);
        for (i = 0; i < (size_t)t->width * t->height; i++)
            for (k = 0; k < 3; k++)
                rgb.data[3 * i + k] = t->data[i * t->channels + k];
    }
    CHECK(ltc_jpeg_encode(&rgb, 95, &jpg, &jn, &err) == LTC_OK);
    out_dir(dir, sizeof dir, "gltf_jpeg");
    snprintf(path, sizeof path, "%s/logo.jpg", dir);
    write_bytes(path, jpg, jn);
    free(jpg);
    snprintf(path, sizeof path, "cp '%s' '%s/'", data_path("gltf/BoxTextured/glTF/BoxTextured0.bin"), dir);
    CHECK(system(path) == 0);
    gltf[n] = 0; /* read_file leaves room for it */
    at = strstr(gltf, "CesiumLogoFlat.png");
    CHECK(at != NULL);
    if (at) {
        snprintf(path, sizeof path, "%s/box.gltf", dir);
        {
            FILE *f = fopen(path, "w");
            CHECK(f != NULL);
            if (f) {
                fwrite(gltf, 1, (size_t)(at - gltf), f);
                fputs("logo.jpg", f);
                fwrite(at + strlen("CesiumLogoFlat.png"), 1, n - (size_t)(at - gltf) - strlen("CesiumLogoFlat.png"), f);
                fclose(f);
            }
        }
        CHECK_MSG(ltc_load_file(plug_registry(), path, NULL, a, &jpg_mesh, &err) == LTC_OK, "%s", err.message);
        if (jpg_mesh.kind == LTC_ASSET_MESH && jpg_mesh.mesh.texture_count == 1) {
            const ltc_image *t = &jpg_mesh.mesh.textures[0];
            CHECK(t->data && t->width == rgb.width && t->height == rgb.height && t->channels == 3 &&
                  t->encoding == LTC_IMAGE_SRGB);
            for (i = 0; t->data && i < (size_t)rgb.width * rgb.height * 3; i++) {
                double d = fabs((double)t->data[i] - rgb.data[i]);
                worst = fmax(worst, d);
                mean += d;
            }
            mean /= (double)rgb.width * rgb.height * 3;
            printf("glTF JPEG texture (quality 95) vs its PNG: mean |error| %.4f, largest %.3f (code values)\n", mean,
                   worst);
            CHECK(mean < 0.01);
        }
    }
    free(gltf);
}

LTC_TEST_MAIN({"jpeg_frames", jpeg_frames}, {"jpeg_truncated", jpeg_truncated}, {"jpeg_exif", jpeg_exif},
              {"png16", png16}, {"nerf_per_frame", nerf_per_frame}, {"nerf_json_memory", nerf_json_memory},
              {"nerf_masks", nerf_masks}, {"colmap_cameras", colmap_cameras}, {"colmap_bad", colmap_bad},
              {"colmap_similarity", colmap_similarity}, {"colmap_data_current", colmap_data_current},
              {"obj_ply_gbuffers", obj_ply_gbuffers}, {"mesh_bad", mesh_bad}, {"mesh_similarity", mesh_similarity},
              {"gltf_jpeg_texture", gltf_jpeg_texture}, {"colmap_distortion", colmap_distortion})
