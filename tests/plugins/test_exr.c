/* tests/plugins/test_exr.c -- the OpenEXR plugin against the upstream golden values (OpenEXR testSampleImages
 * XOR checksums, tinyexr pixel values, the SOURCES.md checks made with the OpenEXR C++ library), every
 * malformed file, the DWA message, limits, and write -> read round trips. */
#include "plug_test.h"
#include "ltcir/texture.h"
#include "ltcir/plugin_exr.h"
#include "ltcir/plugin_file.h"

#include <openexr.h>

/* tests/data/rel into *img (zeroed first: after a failure it is an empty image) */
static ltc_status load(const char *rel, ltc_image *img, ltc_error *err, const ltc_load_options *opt)
{
    ltc_io io;
    ltc_status s;
    memset(img, 0, sizeof *img);
    s = ltc_file_io_open(data_path(rel), &io, err);
    if (s != LTC_OK)
        return s;
    s = ltc_exr_load_io(&io, opt, plug_arena(), img, err);
    ltc_file_io_close(&io);
    return s;
}

static unsigned xor_rgba(const ltc_image *img)
{
    size_t i, n = (size_t)img->width * img->height * 4;
    unsigned x = 0;
    for (i = 0; i < n; i++)
        x ^= half_bits(img->data[i]);
    return x;
}

/* XOR of the half bit patterns of R, G, B, A over all pixels, as OpenEXR's RgbaInputFile returns them
 * (checked with the OpenEXR 3.1.5 C++ library; testSampleImages' 24988 / 46515). Left out of tests/data for
 * size (tests/data/SOURCES.md): comp_zips (1.3 MB; ZIPS is decoded in uint_channel), comp_dwaa_piz (1.2 MB; PIZ:
 * comp_b44_piz and seven smaller files) and the 1024x512 lat-long maps KernerEnvLatLong / OrientationLatLong
 * (3.2 MB; a tiled mip-map: ColorCodedLevels; ZIP: BrightRingsNanInf, test.exr). */
static void golden_xor(void)
{
    static const struct { const char *file; unsigned w, h, x; } g[] = {
        {"exr/openexr-images/DisplayWindow/t08.exr", 400, 300, 15360},
        {"exr/openexr-images/LuminanceChroma/Garden.exr", 874, 493, 7242},
        {"exr/openexr-images/MultiResolution/ColorCodedLevels.exr", 512, 512, 11264}, /* a mip-map: level 0 */
        {"exr/openexr-images/TestImages/AllHalfValues.exr", 256, 256, 0},
        {"exr/openexr-images/TestImages/BrightRingsNanInf.exr", 800, 800, 1024},
        {"exr/openexr-images/TestImages/GammaChart.exr", 800, 800, 0},
        {"exr/openexr-images/TestImages/GrayRampsHorizontal.exr", 800, 800, 30772},
        {"exr/openexr-images/TestImages/WideFloatRange.exr", 500, 500, 0},
        {"exr/openexr-images/TestImages/stripes.exr", 100, 50, 0},
        {"exr/openexr/src/test/OpenEXRTest/comp_b44_piz.exr", 586, 674, 30666},
        {"exr/openexr/src/test/OpenEXRTest/comp_rle.exr", 587, 675, 24988},
        {"exr/openexr/src/test/OpenEXRTest/lineOrder_decreasing.exr", 237, 119, 46515},
        {"exr/openexr/src/test/OpenEXRTest/v1.7.test.1.exr", 178, 155, 7707},
        {"exr/openexr/src/test/OpenEXRTest/v1.7.test.tiled.exr", 217, 197, 1393},
        {"exr/openexr/src/wrappers/python/tests/test.exr", 10, 20, 3646},
        {"exr/openexr/website/downloads/sample.exr", 4, 3, 14169},
        {"exr/tinyexr/test/unit/regression/2by2.exr", 2, 2, 803},
        {"exr/tinyexr/test/unit/regression/issue-160-piz-decode.exr", 420, 32, 6856},
        {"exr/tinyexr/test/unit/regression/piz-bug-issue-100.exr", 35, 1, 0},
        {"exr/tinyexr/test/unit/regression/tiled_half_1x1_alpha.exr", 1, 1, 15360},
    };
    size_t i;
    for (i = 0; i < sizeof g / sizeof g[0]; i++) {
        ltc_image img;
        ltc_error err = {LTC_OK, ""};
        ltc_status s = load(g[i].file, &img, &err, NULL);
        CHECK_MSG(s == LTC_OK, "%s: %s", g[i].file, err.message);
        if (s != LTC_OK)
            continue;
        CHECK_MSG(img.width == g[i].w && img.height == g[i].h && img.channels == 4, "%s: %ux%ux%u", g[i].file,
                  img.width, img.height, img.channels);
        CHECK_MSG(xor_rgba(&img) == g[i].x, "%s: xor %u, golden %u", g[i].file, xor_rgba(&img), g[i].x);
    }
}

static void golden_pixels(void)
{
    ltc_image img;
    ltc_error err = {LTC_OK, ""};
    /* tinyexr: 2by2.exr as float RGBA */
    static const float p[4][4] = {{1, 1, 1, 1}, {1, 0, 0, 1}, {0, 0.447021f, 1, 0.250977f}, {0, 0, 0, 1}};
    int i, k;
    CHECK(load("exr/tinyexr/test/unit/regression/2by2.exr", &img, &err, NULL) == LTC_OK);
    for (i = 0; i < 4 && img.width == 2 && img.height == 2; i++)
        for (k = 0; k < 4; k++)
            CHECK_NEAR(img.data[4 * i + k], p[i][k], 1e-6, 0);
    /* piz-bug-issue-100.exr: single Y, Y[0..33] = 0, Y[34] = 1 -> R = G = B = Y, A = 1 */
    CHECK(load("exr/tinyexr/test/unit/regression/piz-bug-issue-100.exr", &img, &err, NULL) == LTC_OK);
    CHECK(img.width == 35 && img.height == 1);
    for (i = 0; i < 35 && img.width == 35; i++) {
        float y = i == 34 ? 1.0f : 0.0f;
        CHECK(img.data[4 * i] == y && img.data[4 * i + 1] == y && img.data[4 * i + 2] == y && img.data[4 * i + 3] == 1.0f);
    }
}

/* Lossy B44 against its PIZ reference. comp_b44 stores Y, RY, BY with 2x2-subsampled chroma (reconstructed
 * here by replication, OpenEXR's RgbaInputFile filters), so compare luminance, which is stored at full
 * resolution: (x + 0.01) / (y + 0.01) in [0.9, 1.1] as testSampleImages does channel-wise. */
static void lossy_b44(void)
{
    ltc_image a, b;
    ltc_error err = {LTC_OK, ""};
    ltc_arena *arena = plug_arena();
    void *d1, *d2;
    size_t n1, n2, i, bad = 0, n;
    d1 = read_file(data_path("exr/openexr/src/test/OpenEXRTest/comp_b44.exr"), &n1);
    d2 = read_file(data_path("exr/openexr/src/test/OpenEXRTest/comp_b44_piz.exr"), &n2);
    CHECK(d1 && d2);
    if (!d1 || !d2)
        return;
    CHECK(ltc_exr_load_memory(d1, n1, NULL, arena, &a, &err) == LTC_OK);
    CHECK(ltc_exr_load_memory(d2, n2, NULL, arena, &b, &err) == LTC_OK);
    CHECK(a.width == b.width && a.height == b.height);
    /* rows 672-673 (the last, 2-line chunk) come out of OpenEXRCore 3.1.5's B44 decoder as NaN / huge values
     * (reproduced with OpenEXRCore alone, see docs/plugins.md): counted separately, not compared */
    n = (size_t)a.width * 672u;
    {
        size_t tail_bad = 0;
        for (i = n; i < (size_t)a.width * a.height && a.height == b.height; i++)
            if (!(fabsf(a.data[4 * i + 1] - b.data[4 * i + 1]) < 1.0f))
                tail_bad++;
        printf("comp_b44 rows 672-673: %zu of %u pixels off\n", tail_bad, 2 * a.width);
    }
    for (i = 0; i < n && a.width == b.width && a.height == b.height; i++) {
        const float *x = a.data + 4 * i, *y = b.data + 4 * i;
        double lx = 0.2126 * x[0] + 0.7152 * x[1] + 0.0722 * x[2];
        double ly = 0.2126 * y[0] + 0.7152 * y[1] + 0.0722 * y[2];
        double r = (lx + 0.01) / (ly + 0.01);
        if (!(r >= 0.9 && r <= 1.1))
            bad++;
    }
    printf("comp_b44 luminance outside [0.9, 1.1] of the PIZ reference: %zu of %zu pixels\n", bad, n);
    CHECK(bad * 1000 < n); /* under 0.1 % */
    free(d1);
    free(d2);
}

static void dwa_unsupported(void)
{
    ltc_image img;
    ltc_error err = {LTC_OK, ""};
    ltc_status s = load("exr/openexr/src/test/OpenEXRTest/comp_dwaa_v2.exr", &img, &err, NULL);
    CHECK(s == LTC_ERR_UNSUPPORTED);
    CHECK_MSG(strstr(err.message, "DWAA") != NULL, "%s", err.message);
    s = load("exr/openexr/src/test/OpenEXRTest/comp_dwab_v2.exr", &img, &err, NULL);
    CHECK(s == LTC_ERR_UNSUPPORTED);
    CHECK_MSG(strstr(err.message, "DWAB") != NULL, "%s", err.message);
}

/* Every damaged / malformed / truncated file fails with a status and a message. Four of them the OpenEXR C++
 * library still decodes (it repairs headers); OpenEXRCore 3.1.5 rejects their headers, and so do we. */
static void malformed(void)
{
    static const char *bad[] = {
        "exr/openexr-images/Damaged/asan_heap-oob_4cb169_255_cc7ac9cde4b8634b31cb41c8fe89b92d_exr",
        "exr/openexr-images/Damaged/clusterfuzz-testcase-minimized-openexr_deepscanlines_fuzzer-6200187410972672",
        "exr/openexr-images/Damaged/clusterfuzz-testcase-minimized-openexr_exrcheck_fuzzer-4675763792117760",
        "exr/openexr-images/Damaged/clusterfuzz-testcase-minimized-openexr_exrenvmap_fuzzer-6210287474311168",
        "exr/openexr-images/Damaged/clusterfuzz-testcase-minimized-openexr_exrheader_fuzzer-5714896743038976",
        "exr/openexr-images/Damaged/clusterfuzz-testcase-minimized-openexr_scanlines_fuzzer-5087823085174784",
        "exr/openexr-images/Damaged/clusterfuzz-testcase-minimized-openexr_scanlines_fuzzer-5153119208734720",
        "exr/openexr-images/Damaged/clusterfuzz-testcase-minimized-openexr_tiles_fuzzer-5767570687524864",
        "exr/openexr-images/Damaged/clusterfuzz-testcase-minimized-openexr_tiles_fuzzer-6295699059376128",
        "exr/openexr-images/Damaged/heap_overflow_exr",
        "exr/openexr-images/Damaged/memory_DOS_1",
        "exr/openexr-images/Damaged/oom_exr",
        "exr/openexr-images/Damaged/openexr_2.2.0_heap_buffer_overflow_exr",
        "exr/openexr-images/Damaged/openexr_2.5.1_null_deref_error",
        "exr/openexr-images/Damaged/poc-2b68475a090117f033df54c2de31546f7a1927ecadd9d0aa9b6bb8daad8ea971_min",
        "exr/openexr-images/Damaged/poc-a905d63836959293bed720ab7d242bd07b7b7ec81ee3ee1e14e89853344dafbf_min",
        "exr/openexr/src/test/OpenEXRTest/comp_bad_bounds_piz.exr",
        "exr/openexr/src/test/OpenEXRTest/comp_bad_neg_bounds_pxr24.exr",
        "exr/openexr/src/test/OpenEXRTest/comp_bad_pos_bounds_piz.exr",
        "exr/openexr/src/test/OpenEXRTest/comp_bad_pos_bounds_pxr24.exr",
        "exr/openexr/src/test/OpenEXRTest/comp_early_eof_piz.exr",
        "exr/openexr/src/test/OpenEXRTest/comp_invalid_unknown.exr",
        "exr/openexr/src/test/OpenEXRTest/comp_short_decode_piz.exr",
        "exr/openexr/src/test/OpenEXRTest/invalid.exr",
        "exr/openexr/src/test/OpenEXRTest/invalid_shared_attrs_multipart.exr",
        "exr/openexr/src/test/OpenEXRTest/scanline_with_tiledimage_type.exr",
        "exr/openexr/src/test/OpenEXRTest/tiled.exr",
        "exr/tinyexr/test/unit/regression/poc-24322747c47e87a10e4407528b779a1a763a48135384909b3d1010bbba1d4c28_min",
        "exr/tinyexr/test/unit/regression/poc-255456016cca60ddb5c5ed6898182e13739bf687b17d1411e97bb60ad95e7a84_min",
        "exr/tinyexr/test/unit/regression/poc-3f1f642c3356fd8e8d2a0787613ec09a56572b3a1e38c9629b6db9e8dead1117_min",
        "exr/tinyexr/test/unit/regression/poc-5ace655ef080932dcc7e4abc9eab1d4f82c845453464993dfa3eb6c5822a1621",
        "exr/tinyexr/test/unit/regression/poc-d5c9c893e559277a3320c196523095b94db93985620ac338d037487e0e613047_min",
        "exr/tinyexr/test/unit/regression/poc-df76d1f27adb8927a1446a603028272140905c168a336128465a1162ec7af270.mini",
        "exr/tinyexr/test/unit/regression/poc-eedff3a9e99eb1c0fd3a3b0989e7c44c0a69f04f10b23e5264f362a4773f4397_min",
        "exr/tinyexr/test/unit/regression/poc-efe9007bfdcbbe8a1569bf01fa9acadb8261ead49cb83f6e91fcdc4dae2e99a3_min",
    };
    size_t i;
    for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        ltc_image img;
        ltc_error err = {LTC_OK, ""};
        ltc_status s = load(bad[i], &img, &err, NULL);
        CHECK_MSG(s != LTC_OK, "%s loaded", bad[i]);
        CHECK_MSG(err.status == s && err.message[0], "%s: no message", bad[i]);
    }
    /* truncations of a good file at every 97th byte: each fails cleanly or (tail cut) still loads */
    {
        size_t n, cut;
        unsigned char *d = (unsigned char *)read_file(data_path("exr/openexr/src/wrappers/python/tests/test.exr"), &n);
        CHECK(d != NULL);
        for (cut = 0; d && cut < n; cut += 97) {
            ltc_image img;
            ltc_error err = {LTC_OK, ""};
            ltc_status s = ltc_exr_load_memory(d, cut, NULL, plug_arena(), &img, &err);
            CHECK_MSG(s != LTC_OK && err.message[0], "cut at %zu of %zu loaded", cut, n);
        }
        free(d);
    }
}

static void limits(void)
{
    ltc_image img;
    ltc_error err = {LTC_OK, ""};
    ltc_load_options opt;
    memset(&opt, 0, sizeof opt);
    opt.limits.max_image_width = 256; /* level 0 is 512 wide, level 1 would fit */
    CHECK(load("exr/openexr-images/MultiResolution/ColorCodedLevels.exr", &img, &err, &opt) != LTC_OK);
    memset(&opt, 0, sizeof opt);
    opt.limits.max_image_pixels = 1000;
    CHECK(load("exr/openexr/src/test/OpenEXRTest/comp_rle.exr", &img, &err, &opt) == LTC_ERR_LIMIT);
    memset(&opt, 0, sizeof opt);
    opt.limits.max_file_bytes = 100;
    CHECK(load("exr/openexr/src/test/OpenEXRTest/comp_rle.exr", &img, &err, &opt) == LTC_ERR_LIMIT);
    /* header only */
    memset(&opt, 0, sizeof opt);
    opt.flags = LTC_LOAD_HEADER_ONLY;
    CHECK(load("exr/openexr/src/test/OpenEXRTest/comp_rle.exr", &img, &err, &opt) == LTC_OK);
    CHECK(img.width == 587 && img.height == 675 && img.data == NULL);
    /* an arena one byte too small for the pixels */
    {
        static unsigned char small[4096];
        ltc_arena a;
        size_t n;
        void *d = read_file(data_path("exr/tinyexr/test/unit/regression/2by2.exr"), &n);
        ltc_arena_init(&a, small, 64);
        CHECK(d && ltc_exr_load_memory(d, n, NULL, &a, &img, &err) == LTC_ERR_NOMEM);
        free(d);
    }
}

static void fill(ltc_image *img, ltc_arena *arena, uint32_t w, uint32_t h, uint32_t c, unsigned seed)
{
    ltc_test_rng rng;
    size_t i, n = (size_t)w * h * c;
    rng.s = seed;
    CHECK(ltc_image_alloc(img, arena, w, h, c, NULL) == LTC_OK);
    for (i = 0; i < n; i++) /* a wide range: tiny, negative, large */
        img->data[i] = (float)((ltc_test_uniform(&rng) - 0.3) * pow(10.0, 6.0 * ltc_test_uniform(&rng) - 4.0));
}

static void roundtrip(void)
{
    static const uint32_t comps[] = {LTC_COMPRESSION_NONE, LTC_COMPRESSION_ZIP, LTC_COMPRESSION_PIZ};
    static const uint32_t chans[] = {4, 3, 1, 2};
    size_t ci, ki;
    for (ci = 0; ci < 3; ci++)
        for (ki = 0; ki < 4; ki++) {
            ltc_arena *arena = plug_arena();
            ltc_image src, back;
            ltc_writer w;
            ltc_write_options wo;
            void *bytes = NULL;
            size_t n = 0, i, px;
            int type;
            ltc_error err = {LTC_OK, ""};
            fill(&src, arena, 67, 41, chans[ki], (unsigned)(ci * 10 + ki));
            for (type = LTC_PIXEL_HALF; type <= LTC_PIXEL_FLOAT; type++) {
                double worst = 0;
                memset(&wo, 0, sizeof wo);
                wo.pixel_type = (uint32_t)type;
                wo.compression = comps[ci];
                CHECK(ltc_memory_writer_open(&w, &bytes, &n, NULL) == LTC_OK);
                CHECK_MSG(ltc_exr_write(&src, &wo, &w, &err) == LTC_OK, "%s", err.message);
                CHECK(ltc_exr_load_memory(bytes, n, NULL, arena, &back, &err) == LTC_OK);
                CHECK(back.width == 67 && back.height == 41);
                for (px = 0; px < 67u * 41u; px++)
                    for (i = 0; i < 4; i++) {
                        float want, got = back.data[4 * px + i];
                        uint32_t c = chans[ki];
                        if (c == 4 || c == 3)
                            want = i < c ? src.data[c * px + i] : 1.0f;
                        else
                            want = i < 3 ? src.data[c * px] : (c == 2 ? src.data[c * px + 1] : 1.0f);
                        if (type == LTC_PIXEL_FLOAT) {
                            if (got != want)
                                worst = 1;
                        } else {
                            /* half: round to nearest, relative 2^-11 for normals, 2^-25 absolute below 2^-14 */
                            double e = fabs((double)got - want), tol = fabs(want) * (1.0 / 2048) + 3.0e-8;
                            if (fabs(want) > 65504.0)
                                e = isinf(got) ? 0 : 1;
                            if (e > tol)
                                worst = 1;
                        }
                    }
                CHECK_MSG(worst == 0, "round trip %s comp %u chans %u", type == LTC_PIXEL_FLOAT ? "float" : "half",
                          comps[ci], chans[ki]);
                free(bytes);
            }
        }
}

/* Atomic file write: the file appears complete under its name, no temporary remains; an aborted write
 * leaves nothing. */
static void atomic_write(void)
{
    ltc_arena *arena = plug_arena();
    ltc_image src, back;
    ltc_error err = {LTC_OK, ""};
    ltc_registry reg;
    ltc_asset a;
    char path[1024];
    FILE *f;
    ltc_writer w;
    fill(&src, arena, 16, 8, 4, 7);
    snprintf(path, sizeof path, "%s/atomic.exr", LTC_TEST_OUT_DIR);
    remove(path);
    ltc_registry_init(&reg);
    CHECK(ltc_registry_add(&reg, ltc_plugin_exr(), NULL) == LTC_OK);
    memset(&a, 0, sizeof a);
    a.kind = LTC_ASSET_IMAGE;
    a.image = src;
    CHECK_MSG(ltc_write_file(&reg, "exr", &a, NULL, path, &err) == LTC_OK, "%s", err.message);
    CHECK(ltc_load_file(&reg, path, NULL, arena, &a, &err) == LTC_OK);
    back = a.image;
    CHECK(back.width == 16 && back.height == 8);
    /* abort: nothing at the destination */
    snprintf(path, sizeof path, "%s/aborted.exr", LTC_TEST_OUT_DIR);
    remove(path);
    CHECK(ltc_file_writer_open(path, &w, NULL) == LTC_OK);
    CHECK(w.write(w.user, "junk", 4) == LTC_OK);
    w.abort(w.user);
    f = fopen(path, "rb");
    CHECK(f == NULL);
    if (f)
        fclose(f);
}


/* A UINT channel (none of the shared files has one): a 5x3 file with Y (UINT) and A (HALF), written here with
 * OpenEXRCore's own writer into memory, reads back as R = G = B = (float)Y, A. */
typedef struct membuf {
    unsigned char p[65536];
    size_t n;
} membuf;

static int64_t mem_write(exr_const_context_t c, void *ud, const void *buf, uint64_t sz, uint64_t off,
                         exr_stream_error_func_ptr_t e)
{
    membuf *m = (membuf *)ud;
    (void)c;
    (void)e;
    if (off + sz > sizeof m->p)
        return -1;
    memcpy(m->p + off, buf, (size_t)sz);
    if (off + sz > m->n)
        m->n = (size_t)(off + sz);
    return (int64_t)sz;
}

static void uint_channel(void)
{
    static membuf m;
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    exr_context_t ctx;
    exr_encode_pipeline_t enc = EXR_ENCODE_PIPELINE_INITIALIZER;
    exr_chunk_info_t ci;
    uint32_t y[15];
    uint16_t a[15];
    int part = 0, c, i;
    ltc_image img;
    ltc_error err = {LTC_OK, ""};
    for (i = 0; i < 15; i++) {
        y[i] = (uint32_t)(i * 1000003u);
        a[i] = 0x3800; /* half 0.5 */
    }
    m.n = 0;
    init.user_data = &m;
    init.write_fn = mem_write;
    CHECK(exr_start_write(&ctx, "uint.exr", EXR_WRITE_FILE_DIRECTLY, &init) == EXR_ERR_SUCCESS);
    CHECK(exr_add_part(ctx, NULL, EXR_STORAGE_SCANLINE, &part) == EXR_ERR_SUCCESS);
    CHECK(exr_initialize_required_attr_simple(ctx, part, 5, 3, EXR_COMPRESSION_ZIPS) == EXR_ERR_SUCCESS);
    CHECK(exr_add_channel(ctx, part, "A", EXR_PIXEL_HALF, EXR_PERCEPTUALLY_LINEAR, 1, 1) == EXR_ERR_SUCCESS);
    CHECK(exr_add_channel(ctx, part, "Y", EXR_PIXEL_UINT, EXR_PERCEPTUALLY_LINEAR, 1, 1) == EXR_ERR_SUCCESS);
    CHECK(exr_write_header(ctx) == EXR_ERR_SUCCESS);
    for (i = 0; i < 3; i++) { /* ZIPS: one line per chunk */
        CHECK(exr_write_scanline_chunk_info(ctx, part, i, &ci) == EXR_ERR_SUCCESS);
        if (i == 0)
            CHECK(exr_encoding_initialize(ctx, part, &ci, &enc) == EXR_ERR_SUCCESS);
        else
            CHECK(exr_encoding_update(ctx, part, &ci, &enc) == EXR_ERR_SUCCESS);
        for (c = 0; c < enc.channel_count; c++) {
            int isy = enc.channels[c].channel_name[0] == 'Y';
            enc.channels[c].user_bytes_per_element = isy ? 4 : 2;
            enc.channels[c].user_data_type = isy ? EXR_PIXEL_UINT : EXR_PIXEL_HALF;
            enc.channels[c].user_pixel_stride = isy ? 4 : 2;
            enc.channels[c].user_line_stride = isy ? 20 : 10;
            enc.channels[c].encode_from_ptr = isy ? (const uint8_t *)(y + 5 * i) : (const uint8_t *)(a + 5 * i);
        }
        if (i == 0)
            CHECK(exr_encoding_choose_default_routines(ctx, part, &enc) == EXR_ERR_SUCCESS);
        CHECK(exr_encoding_run(ctx, part, &enc) == EXR_ERR_SUCCESS);
    }
    exr_encoding_destroy(ctx, &enc);
    CHECK(exr_finish(&ctx) == EXR_ERR_SUCCESS);
    CHECK_MSG(ltc_exr_load_memory(m.p, m.n, NULL, plug_arena(), &img, &err) == LTC_OK, "%s", err.message);
    CHECK(img.width == 5 && img.height == 3);
    for (i = 0; i < 15 && img.width == 5; i++) {
        CHECK(img.data[4 * i] == (float)y[i] && img.data[4 * i + 1] == (float)y[i] && img.data[4 * i + 2] == (float)y[i]);
        CHECK(img.data[4 * i + 3] == 0.5f);
    }
}

/* A depth-only file (one FLOAT channel Z, written here into memory): refused by name ("no colour channels: Z"),
 * also for a header-only load, instead of an image of black with A = 1. */
static void depth_only(void)
{
    static membuf m;
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    exr_context_t ctx;
    exr_encode_pipeline_t enc = EXR_ENCODE_PIPELINE_INITIALIZER;
    exr_chunk_info_t ci;
    float z[8] = {1, 2, 3, 4, 5, 6, 7, 8};
    int part = 0, i;
    ltc_image img;
    ltc_load_options opt;
    ltc_error err = {LTC_OK, ""};
    m.n = 0;
    init.user_data = &m;
    init.write_fn = mem_write;
    CHECK(exr_start_write(&ctx, "depth.exr", EXR_WRITE_FILE_DIRECTLY, &init) == EXR_ERR_SUCCESS);
    CHECK(exr_add_part(ctx, NULL, EXR_STORAGE_SCANLINE, &part) == EXR_ERR_SUCCESS);
    CHECK(exr_initialize_required_attr_simple(ctx, part, 4, 2, EXR_COMPRESSION_NONE) == EXR_ERR_SUCCESS);
    CHECK(exr_add_channel(ctx, part, "Z", EXR_PIXEL_FLOAT, EXR_PERCEPTUALLY_LINEAR, 1, 1) == EXR_ERR_SUCCESS);
    CHECK(exr_write_header(ctx) == EXR_ERR_SUCCESS);
    for (i = 0; i < 2; i++) { /* NONE: one line per chunk */
        CHECK(exr_write_scanline_chunk_info(ctx, part, i, &ci) == EXR_ERR_SUCCESS);
        if (i == 0)
            CHECK(exr_encoding_initialize(ctx, part, &ci, &enc) == EXR_ERR_SUCCESS);
        else
            CHECK(exr_encoding_update(ctx, part, &ci, &enc) == EXR_ERR_SUCCESS);
        enc.channels[0].user_bytes_per_element = 4;
        enc.channels[0].user_data_type = EXR_PIXEL_FLOAT;
        enc.channels[0].user_pixel_stride = 4;
        enc.channels[0].user_line_stride = 16;
        enc.channels[0].encode_from_ptr = (const uint8_t *)(z + 4 * i);
        if (i == 0)
            CHECK(exr_encoding_choose_default_routines(ctx, part, &enc) == EXR_ERR_SUCCESS);
        CHECK(exr_encoding_run(ctx, part, &enc) == EXR_ERR_SUCCESS);
    }
    exr_encoding_destroy(ctx, &enc);
    CHECK(exr_finish(&ctx) == EXR_ERR_SUCCESS);
    CHECK(ltc_exr_load_memory(m.p, m.n, NULL, plug_arena(), &img, &err) == LTC_ERR_UNSUPPORTED);
    CHECK_MSG(strstr(err.message, "no colour channels: Z") != NULL, "%s", err.message);
    memset(&opt, 0, sizeof opt);
    opt.flags = LTC_LOAD_HEADER_ONLY;
    ltc_error_clear(&err);
    CHECK(ltc_exr_load_memory(m.p, m.n, &opt, plug_arena(), &img, &err) == LTC_ERR_UNSUPPORTED);
    CHECK_MSG(strstr(err.message, "no colour channels: Z") != NULL, "%s", err.message);
}

/* ltc_equirect_check (ltcir/texture.h): a 2:1 lat-long EXR passes; another aspect (naming the size found),
 * sRGB values, a non-finite sample and an invalid image are refused. */
static void equirect_check(void)
{
    ltc_image img, bad;
    ltc_error err = {LTC_OK, ""};
    if (load("blender/sphere_tiles/env_train.exr", &img, &err, NULL) != LTC_OK ||
        load("exr/tinyexr/test/unit/regression/2by2.exr", &bad, &err, NULL) != LTC_OK) {
        CHECK_MSG(0, "%s", err.message);
        return;
    }
    CHECK_MSG(ltc_equirect_check(&img, &err) == LTC_OK, "%s", err.message);
    CHECK(ltc_equirect_check(&bad, &err) == LTC_ERR_INVALID_ARG);
    CHECK_MSG(strstr(err.message, "2x2") && strstr(err.message, "not 2:1"), "%s", err.message);
    bad = img;
    bad.width = img.width / 2; /* 1:1 over the same pixels */
    CHECK(ltc_equirect_check(&bad, &err) == LTC_ERR_INVALID_ARG);
    CHECK_MSG(strstr(err.message, "128x128") != NULL, "%s", err.message);
    bad = img;
    bad.encoding = LTC_IMAGE_SRGB;
    CHECK(ltc_equirect_check(&bad, &err) == LTC_ERR_INVALID_ARG);
    CHECK_MSG(strstr(err.message, "sRGB") != NULL, "%s", err.message);
    img.data[(5 * img.width + 7) * img.channels + 1] = (float)NAN;
    CHECK(ltc_equirect_check(&img, &err) == LTC_ERR_NOT_FINITE);
    CHECK_MSG(strstr(err.message, "pixel (row 5, column 7) channel G") != NULL, "%s", err.message);
    CHECK(ltc_equirect_check(NULL, &err) == LTC_ERR_INVALID_ARG);
}

LTC_TEST_MAIN({"golden_xor", golden_xor}, {"golden_pixels", golden_pixels}, {"lossy_b44", lossy_b44},
              {"dwa_unsupported", dwa_unsupported}, {"malformed", malformed}, {"limits", limits},
              {"roundtrip", roundtrip}, {"atomic_write", atomic_write}, {"uint_channel", uint_channel},
              {"depth_only", depth_only}, {"equirect_check", equirect_check})
