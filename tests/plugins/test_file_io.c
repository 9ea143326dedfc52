/* tests/plugins/test_file_io.c -- the plugins' file layer (plugins/common/file_io.c) against the file system:
 * a writer whose commit fails reports the target once with the errno text; FIFOs (and other non-regular
 * files) are refused at once, as the file itself and as a glTF buffer, a glTF image or a dataset frame; the
 * writer's temporary files carry its process and are recognised; a watched load names every file it opens; a
 * PNG says its encoding by its chunks (read back here). Every input is made here, in LTC_TEST_OUT_DIR. */
#define _POSIX_C_SOURCE 200809L /* mkdir, mkfifo, opendir, alarm */
#include <dirent.h>
#include <errno.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

#include "plug_test.h"
#include "ltcir/plugin_file.h"
#include "ltcir/ltcir.h"
#include "ltcir/plugin_png.h"

/* occurrences of `needle` in `hay` */
static int count_of(const char *hay, const char *needle)
{
    int n = 0;
    size_t l = strlen(needle);
    const char *p = hay;
    while (l && (p = strstr(p, needle)) != NULL)
        n++, p += l;
    return n;
}

/* the entries of `dir` other than . and .. */
static int entries_in(const char *dir)
{
    DIR *d = opendir(dir);
    struct dirent *e;
    int n = 0;
    if (!d)
        return -1;
    while ((e = readdir(d)) != NULL)
        if (strcmp(e->d_name, ".") && strcmp(e->d_name, ".."))
            n++;
    closedir(d);
    return n;
}

/* The EXR, PNG and glTF writers, each with a target that is an existing directory: the rename into place
 * fails with EISDIR. The status is LTC_ERR_IO, the message names the target exactly once and says why
 * (strerror), and the temporary file is gone. (The message used to be built from the path the commit had
 * just freed: garbage, and a heap-use-after-free under ASan.) */
static void write_to_directory(void)
{
    static const char *const plugins[] = {"exr", "png", "gltf"};
    char dir[1024], path[1100], sub[1200];
    ltc_asset img, mesh;
    ltc_arena *arena = plug_arena();
    ltc_error err = {LTC_OK, ""};
    const char *why = strerror(EISDIR);
    size_t i;
    memset(&img, 0, sizeof img);
    img.kind = LTC_ASSET_IMAGE;
    CHECK(ltc_image_alloc(&img.image, arena, 4, 2, 4, NULL) == LTC_OK);
    for (i = 0; i < 4 * 2 * 4; i++)
        img.image.data[i] = 0.25f;
    CHECK_MSG(ltc_load_file(plug_registry(), data_path("gltf/Box/glTF/Box.gltf"), NULL, arena, &mesh, &err) ==
                  LTC_OK, "%s", err.message);
    snprintf(dir, sizeof dir, "%s/write_to_directory", LTC_TEST_OUT_DIR);
    mkdir(dir, 0755);
    for (i = 0; i < 3; i++) {
        ltc_status s;
        snprintf(path, sizeof path, "%s/out.%s", dir, plugins[i]);
        mkdir(path, 0755); /* the target is a directory */
        snprintf(sub, sizeof sub, "%s/keep", path);
        mkdir(sub, 0755); /* not empty: rename(2) cannot replace it whatever the platform allows */
        ltc_error_clear(&err);
        s = ltc_write_file(plug_registry(), plugins[i], i < 2 ? &img : &mesh, NULL, path, &err);
        CHECK_MSG(s == LTC_ERR_IO, "%s: status %s", plugins[i], ltc_status_str(s));
        CHECK_MSG(count_of(err.message, path) == 1, "%s: the message names the target once: %s", plugins[i],
                  err.message);
        CHECK_MSG(strstr(err.message, why) != NULL, "%s: no '%s' in: %s", plugins[i], why, err.message);
        CHECK_MSG(err.status == LTC_ERR_IO, "%s: err.status %d", plugins[i], (int)err.status);
    }
    CHECK_MSG(entries_in(dir) == 3, "%d entries in %s: a temporary file was left", entries_in(dir), dir);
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

static void make_fifo(const char *path)
{
    remove(path);
    CHECK_MSG(mkfifo(path, 0644) == 0, "mkfifo %s: %s", path, strerror(errno));
}

/* Reading a FIFO used to block in open() until a writer came (forever). Now every load that meets one --
 * the file named, a glTF buffer or image URI, a dataset frame -- fails (or for a glTF image, whose failure
 * tinygltf forgives, at least returns) at once; alarm() turns a regression into a failure, not a hang. */
static void fifo_refused(void)
{
    char dir[1024], path[1100], fifo[1100];
    ltc_asset a;
    ltc_error err = {LTC_OK, ""};
    ltc_status s;
    static const char *const gltf_buffer =
        "{\"asset\":{\"version\":\"2.0\"},\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0}}]}],"
        "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"}],"
        "\"bufferViews\":[{\"buffer\":0,\"byteLength\":36}],\"buffers\":[{\"byteLength\":36,\"uri\":\"buf.bin\"}]}";
    static const char *const gltf_image =
        "{\"asset\":{\"version\":\"2.0\"},\"images\":[{\"uri\":\"tex.png\"}]}";
    static const char *const nerf =
        "{\"camera_angle_x\": 0.5, \"frames\": [{\"file_path\": \"./frame.png\", \"transform_matrix\": "
        "[[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}]}";
    alarm(60); /* a blocking open would hang here */
    snprintf(dir, sizeof dir, "%s/fifo", LTC_TEST_OUT_DIR);
    mkdir(dir, 0755);
    /* the file itself, by every plugin's name */
    {
        static const char *const names[] = {"f.exr", "f.png", "f.gltf", "f.glb", "f.drc", "transforms_f.json"};
        size_t i;
        for (i = 0; i < sizeof names / sizeof names[0]; i++) {
            snprintf(fifo, sizeof fifo, "%s/%s", dir, names[i]);
            make_fifo(fifo);
            ltc_error_clear(&err);
            s = ltc_load_file(plug_registry(), fifo, NULL, plug_arena(), &a, &err);
            CHECK_MSG(s == LTC_ERR_IO, "%s: %s", names[i], ltc_status_str(s));
            CHECK_MSG(strstr(err.message, fifo) && strstr(err.message, "not a regular file"), "%s", err.message);
        }
    }
    /* a directory is refused the same way */
    ltc_error_clear(&err);
    CHECK(ltc_load_file(plug_registry(), dir, NULL, plug_arena(), &a, &err) == LTC_ERR_IO);
    CHECK_MSG(strstr(err.message, "not a regular file") != NULL, "%s", err.message);
    /* a glTF buffer URI naming a FIFO */
    snprintf(fifo, sizeof fifo, "%s/buf.bin", dir);
    make_fifo(fifo);
    snprintf(path, sizeof path, "%s/buffer.gltf", dir);
    write_text(path, gltf_buffer);
    ltc_error_clear(&err);
    CHECK(ltc_load_file(plug_registry(), path, NULL, plug_arena(), &a, &err) != LTC_OK);
    CHECK_MSG(strstr(err.message, "buf.bin") && strstr(err.message, "not a regular file"), "%s", err.message);
    /* a glTF image URI naming a FIFO: returns (tinygltf keeps a missing image as a reference) */
    snprintf(fifo, sizeof fifo, "%s/tex.png", dir);
    make_fifo(fifo);
    snprintf(path, sizeof path, "%s/image.gltf", dir);
    write_text(path, gltf_image);
    ltc_error_clear(&err);
    s = ltc_load_file(plug_registry(), path, NULL, plug_arena(), &a, &err);
    CHECK_MSG(s == LTC_OK || err.message[0], "%s", ltc_status_str(s));
    if (s == LTC_OK)
        CHECK(a.mesh.texture_count == 1 && a.mesh.textures[0].data == NULL);
    /* a dataset frame naming a FIFO */
    snprintf(fifo, sizeof fifo, "%s/frame.png", dir);
    make_fifo(fifo);
    snprintf(path, sizeof path, "%s/transforms_fifo.json", dir);
    write_text(path, nerf);
    ltc_error_clear(&err);
    CHECK(ltc_load_file(plug_registry(), path, NULL, plug_arena(), &a, &err) != LTC_OK);
    CHECK_MSG(strstr(err.message, "frame.png") && strstr(err.message, "not a regular file"), "%s", err.message);
    alarm(0);
}


/* The writer's temporary file is ".NAME.tmp.PID.XXXXXX" beside the target while it is written (what a later run
 * recognises as a killed run's leftover, and whose), gone after commit and abort; ltc_file_temp_parse takes that
 * form and nothing like it. */
static void temp_names(void)
{
    static const char *const not_temp[] = {"r_000.exr", ".r_000.exr", "r_000.exr.tmp.123.abcdef", ".x.tmp.123.abcde",
                                           ".x.tmp.123.abcdefg", ".x.tmp..abcdef", ".x.tmp.12a.abcdef", "..tmp.1.abcdef",
                                           ".x.tmp.123.abc-ef", ".x.tmp.12345678901.abcdef", ".x.tmq.123.abcdef"};
    char dir[1024], path[1100], tmpl[1200], want[1200];
    unsigned long pid = 0;
    size_t len = 0, i;
    ltc_writer w;
    ltc_error err = {LTC_OK, ""};
    DIR *d;
    struct dirent *e;
    int seen = 0;
    CHECK(ltc_file_temp_parse(".r_000.exr.tmp.4242.aB3dE9", &pid, &len) == 1 && pid == 4242 && len == 9);
    CHECK(ltc_file_temp_parse(".a.tmp.b.tmp.7.000000", &pid, &len) == 1 && pid == 7 && len == 7); /* "a.tmp.b" */
    for (i = 0; i < sizeof not_temp / sizeof not_temp[0]; i++)
        CHECK_MSG(ltc_file_temp_parse(not_temp[i], &pid, &len) == 0, "%s taken for a temporary file", not_temp[i]);
    CHECK(ltc_file_temp_path("a/b/c.png", tmpl, sizeof tmpl) == 1);
    snprintf(want, sizeof want, "a/b/.c.png.tmp.%lu.XXXXXX", (unsigned long)getpid());
    CHECK_MSG(!strcmp(tmpl, want), "template %s, expected %s", tmpl, want);
    CHECK(ltc_file_temp_path("a/", tmpl, sizeof tmpl) == 0 && ltc_file_temp_path("x.png", tmpl, 8) == 0);
    snprintf(dir, sizeof dir, "%s/temp_names", LTC_TEST_OUT_DIR);
    mkdir(dir, 0755);
    snprintf(path, sizeof path, "%s/out.bin", dir);
    remove(path);
    CHECK_MSG(ltc_file_writer_open(path, &w, &err) == LTC_OK, "%s", err.message);
    CHECK(ltc_writer_write(&w, "abc", 3, &err) == LTC_OK);
    d = opendir(dir);
    CHECK(d != NULL);
    while (d && (e = readdir(d)) != NULL)
        if (ltc_file_temp_parse(e->d_name, &pid, &len)) {
            seen++;
            CHECK_MSG(pid == (unsigned long)getpid() && len == 7 && !strncmp(e->d_name, ".out.bin.tmp.", 13), "%s",
                      e->d_name);
        }
    if (d)
        closedir(d);
    CHECK_MSG(seen == 1, "%d temporary files while writing", seen);
    CHECK(ltc_writer_commit(&w, &err) == LTC_OK);
    CHECK_MSG(entries_in(dir) == 1, "%d entries after the commit", entries_in(dir));
    CHECK_MSG(ltc_file_writer_open(path, &w, &err) == LTC_OK, "%s", err.message);
    w.abort(w.user);
    CHECK_MSG(entries_in(dir) == 1, "%d entries after an abort", entries_in(dir));
}

typedef struct opened_files {
    char path[4][1100];
    uint64_t dev[4], ino[4];
    int n;
} opened_files;

static void on_open(void *user, const char *path, uint64_t dev, uint64_t ino)
{
    opened_files *o = (opened_files *)user;
    if (o->n < 4) {
        snprintf(o->path[o->n], sizeof o->path[0], "%s", path);
        o->dev[o->n] = dev;
        o->ino[o->n] = ino;
    }
    o->n++;
}

/* A watched load tells of every file it opens, the external ones too, with their device and inode. */
static void watched_load(void)
{
    static const char *const names[2] = {"gltf/Box/glTF/Box.gltf", "gltf/Box/glTF/Box0.bin"};
    opened_files o;
    ltc_file_watch watch;
    ltc_asset a;
    ltc_error err = {LTC_OK, ""};
    int k;
    memset(&o, 0, sizeof o);
    watch.opened = on_open;
    watch.user = &o;
    CHECK_MSG(ltc_load_file_watched(plug_registry(), data_path(names[0]), NULL, &watch, plug_arena(), &a, &err) ==
                  LTC_OK, "%s", err.message);
    /* each open is told (the loader may open a file more than once): both files, and no other */
    CHECK_MSG(o.n >= 2 && o.n <= 4, "%d opens", o.n);
    for (k = 0; k < 2; k++) {
        struct stat st;
        int j, found = 0;
        CHECK(stat(data_path(names[k]), &st) == 0);
        for (j = 0; j < o.n && j < 4; j++)
            if (o.dev[j] == (uint64_t)st.st_dev && o.ino[j] == (uint64_t)st.st_ino) {
                found++;
                CHECK_MSG(strstr(o.path[j], strrchr(names[k], '/') + 1) != NULL, "%s told as %s", names[k], o.path[j]);
            }
        CHECK_MSG(found >= 1, "%s was not told", names[k]);
    }
    for (k = 0; k < o.n && k < 4; k++)
        CHECK_MSG(strstr(o.path[k], "Box.gltf") || strstr(o.path[k], "Box0.bin"), "another file: %s", o.path[k]);
}

/* the chunk types of a PNG in memory before IDAT, as a string of 4-letter names; *software: its tEXt Software */
static void png_chunk_types(const unsigned char *p, size_t n, char *types, size_t tn, char *software, size_t sn)
{
    size_t at = 8, used = 0;
    software[0] = types[0] = '\0';
    while (at + 12 <= n) {
        size_t len = (size_t)p[at] << 24 | (size_t)p[at + 1] << 16 | (size_t)p[at + 2] << 8 | p[at + 3];
        if (!memcmp(p + at + 4, "IDAT", 4) || len > n - at - 12)
            break;
        if (used + 5 < tn) {
            memcpy(types + used, p + at + 4, 4);
            types[used + 4] = ' ';
            used += 5;
            types[used] = '\0';
        }
        if (!memcmp(p + at + 4, "tEXt", 4) && len > 9 && !memcmp(p + at + 8, "Software", 9))
            snprintf(software, sn, "%.*s", (int)(len - 9), (const char *)p + at + 17);
        at += 12 + len;
    }
}

/* The PNG writer says the image's encoding: an sRGB chunk for sRGB code values, no colour-space chunk at all for
 * linear data (the metallic-roughness texture); both carry ltcir's Software mark; linear codes read back exactly. */
static void png_encoding_chunks(void)
{
    ltc_image img, back;
    ltc_error err = {LTC_OK, ""};
    ltc_arena *arena = plug_arena();
    char types[256], software[64];
    int pass;
    size_t i;
    CHECK(ltc_image_alloc(&img, arena, 5, 3, 3, NULL) == LTC_OK);
    for (i = 0; i < 5 * 3 * 3; i++)
        img.data[i] = (float)((i * 37) % 256) / 255.0f;
    for (pass = 0; pass < 2; pass++) {
        void *png = NULL;
        size_t n = 0;
        img.encoding = pass ? LTC_IMAGE_SRGB : LTC_IMAGE_LINEAR;
        CHECK_MSG(ltc_png_encode(&img, &png, &n, &err) == LTC_OK, "%s", err.message);
        if (!png)
            continue;
        png_chunk_types((const unsigned char *)png, n, types, sizeof types, software, sizeof software);
        CHECK_MSG(!strncmp(types, "IHDR ", 5), "chunks %s", types);
        if (pass) {
            CHECK_MSG(strstr(types, "sRGB") != NULL, "an sRGB image without an sRGB chunk: %s", types);
        } else {
            CHECK_MSG(!strstr(types, "sRGB") && !strstr(types, "gAMA") && !strstr(types, "cHRM") && !strstr(types, "iCCP"),
                      "a linear image with colour-space chunks: %s", types);
        }
        CHECK_MSG(!strncmp(software, "ltcir ", 6) && !strcmp(software + 6, ltc_version()), "Software '%s'", software);
        CHECK(ltc_png_load_memory(png, n, LTC_PNG_CODE_VALUES, NULL, arena, &back, &err) == LTC_OK);
        for (i = 0; i < 5 * 3 * 3; i++)
            CHECK_MSG(back.data[i] == img.data[i], "%s sample %zu: %g, wrote %g", pass ? "sRGB" : "linear", i,
                      (double)back.data[i], (double)img.data[i]);
        free(png);
    }
}

LTC_TEST_MAIN({"write_to_directory", write_to_directory}, {"fifo_refused", fifo_refused}, {"temp_names", temp_names},
              {"watched_load", watched_load}, {"png_encoding_chunks", png_encoding_chunks})
