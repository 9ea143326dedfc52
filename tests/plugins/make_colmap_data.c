/* tests/plugins/make_colmap_data.c -- makes tests/data/colmap/sphere_tiles from the Blender dataset's test
 * split (tests/data/blender/sphere_tiles/transforms_test.json and its EXR frames): the COLMAP form of its
 * cameras (sparse/0: cameras.txt, images.txt, points3D.txt; sparse_bin/0: the same as .bin), its frames as
 * JPEG photographs at quality 90 (images/r_NNN.jpg: the linear radiance clamped to [0, 1] and sRGB-encoded;
 * the environment stays visible), the frames' coverage as COLMAP-style masks (masks/r_NNN.jpg.png, 255 where
 * the coverage is at least 0.5, else 0) and a transforms JSON of the same photographs with mask_path
 * (transforms_jpeg.json). Run by tests/data/colmap/make.sh; plugins.colmap_data_current runs it again into a
 * scratch folder and compares the COLMAP files byte for byte with the committed ones.
 *
 *     make_colmap_data DATA_DIR OUT_DIR
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "ltcir/plugin_all.h"
#include "ltcir/plugin_file.h"
#include "ltcir/plugin_jpeg.h"
#include "ltcir/plugin_png.h"

static int write_file(const char *path, const void *p, size_t n)
{
    FILE *f = fopen(path, "wb");
    if (!f || fwrite(p, 1, n, f) != n) {
        fprintf(stderr, "cannot write %s\n", path);
        if (f)
            fclose(f);
        return 1;
    }
    return fclose(f) != 0;
}

static void put_u32(FILE *f, uint32_t v)
{
    unsigned char b[4] = {(unsigned char)v, (unsigned char)(v >> 8), (unsigned char)(v >> 16), (unsigned char)(v >> 24)};
    fwrite(b, 1, 4, f);
}

static void put_u64(FILE *f, uint64_t v)
{
    unsigned char b[8];
    int i;
    for (i = 0; i < 8; i++)
        b[i] = (unsigned char)(v >> (8 * i));
    fwrite(b, 1, 8, f);
}

static void put_f64(FILE *f, double d)
{
    uint64_t v;
    memcpy(&v, &d, 8);
    put_u64(f, v);
}

/* world-to-camera rotation (row-major) -> unit quaternion (w, x, y, z), w >= 0 */
static void quat_of(const double R[9], double q[4])
{
    double tr = R[0] + R[4] + R[8], s;
    if (tr > 0) {
        s = sqrt(tr + 1.0) * 2;
        q[0] = 0.25 * s, q[1] = (R[7] - R[5]) / s, q[2] = (R[2] - R[6]) / s, q[3] = (R[3] - R[1]) / s;
    } else if (R[0] > R[4] && R[0] > R[8]) {
        s = sqrt(1.0 + R[0] - R[4] - R[8]) * 2;
        q[0] = (R[7] - R[5]) / s, q[1] = 0.25 * s, q[2] = (R[1] + R[3]) / s, q[3] = (R[2] + R[6]) / s;
    } else if (R[4] > R[8]) {
        s = sqrt(1.0 + R[4] - R[0] - R[8]) * 2;
        q[0] = (R[2] - R[6]) / s, q[1] = (R[1] + R[3]) / s, q[2] = 0.25 * s, q[3] = (R[5] + R[7]) / s;
    } else {
        s = sqrt(1.0 + R[8] - R[0] - R[4]) * 2;
        q[0] = (R[3] - R[1]) / s, q[1] = (R[2] + R[6]) / s, q[2] = (R[5] + R[7]) / s, q[3] = 0.25 * s;
    }
    if (q[0] < 0)
        q[0] = -q[0], q[1] = -q[1], q[2] = -q[2], q[3] = -q[3];
}

int main(int argc, char **argv)
{
    char path[2048], cmd[4200];
    ltc_registry reg;
    ltc_asset a;
    ltc_error err = {LTC_OK, ""};
    static unsigned char block[64u << 20];
    ltc_arena arena;
    FILE *ct, *it, *cb, *ib, *js;
    uint32_t f;
    const ltc_camera *c0;
    if (argc != 3) {
        fprintf(stderr, "usage: make_colmap_data DATA_DIR OUT_DIR\n");
        return 2;
    }
    ltc_arena_init(&arena, block, sizeof block);
    ltc_registry_init(&reg);
    if (ltc_plugins_register_all(&reg, &err) != LTC_OK)
        return 1;
    snprintf(path, sizeof path, "%s/blender/sphere_tiles/transforms_test.json", argv[1]);
    if (ltc_load_file(&reg, path, NULL, &arena, &a, &err) != LTC_OK) {
        fprintf(stderr, "%s\n", err.message);
        return 1;
    }
    snprintf(cmd, sizeof cmd, "mkdir -p '%s/sparse/0' '%s/sparse_bin/0' '%s/images' '%s/masks'", argv[2], argv[2],
             argv[2], argv[2]);
    if (system(cmd) != 0)
        return 1;
    c0 = &a.dataset.frames[0].camera;
#define OPEN(fp, name, mode)                                                                              \
    snprintf(path, sizeof path, "%s/%s", argv[2], name);                                                 \
    if (!(fp = fopen(path, mode))) {                                                                     \
        fprintf(stderr, "cannot write %s\n", path);                                                      \
        return 1;                                                                                        \
    }
    OPEN(ct, "sparse/0/cameras.txt", "w")
    OPEN(it, "sparse/0/images.txt", "w")
    OPEN(cb, "sparse_bin/0/cameras.bin", "wb")
    OPEN(ib, "sparse_bin/0/images.bin", "wb")
    OPEN(js, "transforms_jpeg.json", "w")
    fprintf(ct, "# Camera list with one line of data per camera:\n#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
                "# Number of cameras: 1\n1 PINHOLE %u %u %.17g %.17g %.17g %.17g\n", c0->width, c0->height,
            (double)c0->fx, (double)c0->fy, (double)c0->cx, (double)c0->cy);
    put_u64(cb, 1);
    put_u32(cb, 1);
    put_u32(cb, 1); /* PINHOLE */
    put_u64(cb, c0->width);
    put_u64(cb, c0->height);
    put_f64(cb, c0->fx), put_f64(cb, c0->fy), put_f64(cb, c0->cx), put_f64(cb, c0->cy);
    fprintf(it, "# Image list with two lines of data per image:\n#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, "
                "NAME\n#   POINTS2D[] as (X, Y, POINT3D_ID)\n# Number of images: %u, mean observations per image: 0\n",
            a.dataset.frame_count);
    put_u64(ib, a.dataset.frame_count);
    fprintf(js, "{\n \"camera_angle_x\": %.17g,\n \"w\": %u,\n \"h\": %u,\n \"frames\": [\n",
            (double)a.dataset.camera_angle_x, c0->width, c0->height);
    for (f = 0; f < a.dataset.frame_count; f++) {
        const ltc_frame *fr = &a.dataset.frames[f];
        const float *m = fr->camera.c2w;
        double Rc[9], R[9], C[3], t[3], q[4];
        char name[64];
        int i, k;
        ltc_image rgb, mask;
        void *bytes = NULL;
        size_t n = 0, p;
        const char *slash = strrchr(fr->file_path, '/'), *base = slash ? slash + 1 : fr->file_path;
        snprintf(name, sizeof name, "%.*s.jpg", (int)(strcspn(base, ".")), base);
        /* COLMAP's camera axes in world: ltcir's c2w columns with Y and Z negated; R = their transpose */
        for (i = 0; i < 3; i++) {
            Rc[3 * i + 0] = m[4 * i + 0];
            Rc[3 * i + 1] = -(double)m[4 * i + 1];
            Rc[3 * i + 2] = -(double)m[4 * i + 2];
            C[i] = m[4 * i + 3];
        }
        for (i = 0; i < 3; i++)
            for (k = 0; k < 3; k++)
                R[3 * i + k] = Rc[3 * k + i];
        for (i = 0; i < 3; i++)
            t[i] = -(R[3 * i] * C[0] + R[3 * i + 1] * C[1] + R[3 * i + 2] * C[2]);
        quat_of(R, q);
        fprintf(it, "%u %.17g %.17g %.17g %.17g %.17g %.17g %.17g 1 %s\n\n", f + 1, q[0], q[1], q[2], q[3], t[0], t[1],
                t[2], name);
        put_u32(ib, f + 1);
        for (i = 0; i < 4; i++)
            put_f64(ib, q[i]);
        for (i = 0; i < 3; i++)
            put_f64(ib, t[i]);
        put_u32(ib, 1);
        fwrite(name, 1, strlen(name) + 1, ib);
        put_u64(ib, 0);
        fprintf(js, "  {\"file_path\": \"images/%s\", \"mask_path\": \"masks/%s.png\", \"transform_matrix\": [", name,
                name);
        for (i = 0; i < 4; i++)
            fprintf(js, "[%.9g, %.9g, %.9g, %.9g]%s", (double)m[4 * i], (double)m[4 * i + 1], (double)m[4 * i + 2],
                    (double)m[4 * i + 3], i < 3 ? ", " : "");
        fprintf(js, "]}%s\n", f + 1 < a.dataset.frame_count ? "," : "");
        /* the photograph and the mask */
        if (ltc_image_alloc(&rgb, &arena, fr->image.width, fr->image.height, 3, &err) != LTC_OK ||
            ltc_image_alloc(&mask, &arena, fr->image.width, fr->image.height, 1, &err) != LTC_OK)
            return 1;
        for (p = 0; p < (size_t)rgb.width * rgb.height; p++) {
            for (k = 0; k < 3; k++)
                rgb.data[3 * p + k] = ltc_linear_to_srgb(fr->image.data[4 * p + k]);
            mask.data[p] = fr->image.data[4 * p + 3] >= 0.5f ? 1.0f : 0.0f;
        }
        if (ltc_jpeg_encode(&rgb, 90, &bytes, &n, &err) != LTC_OK)
            return 1;
        snprintf(path, sizeof path, "%s/images/%s", argv[2], name);
        if (write_file(path, bytes, n))
            return 1;
        free(bytes);
        if (ltc_png_encode(&mask, &bytes, &n, &err) != LTC_OK)
            return 1;
        snprintf(path, sizeof path, "%s/masks/%s.png", argv[2], name);
        if (write_file(path, bytes, n))
            return 1;
        free(bytes);
    }
    fprintf(js, " ]\n}\n");
    fclose(ct), fclose(it), fclose(cb), fclose(ib), fclose(js);
    snprintf(path, sizeof path, "%s/sparse/0/points3D.txt", argv[2]);
    {
        static const char pts[] = "# 3D point list with one line of data per point:\n"
                                  "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n"
                                  "# Number of points: 0, mean track length: 0\n";
        static const unsigned char zero[8] = {0};
        if (write_file(path, pts, sizeof pts - 1))
            return 1;
        snprintf(path, sizeof path, "%s/sparse_bin/0/points3D.bin", argv[2]);
        if (write_file(path, zero, 8))
            return 1;
    }
    printf("wrote %u frames to %s\n", a.dataset.frame_count, argv[2]);
    return 0;
}
