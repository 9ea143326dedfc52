/* tests/plugins/test_file_io.c -- the plugins' file layer (plugins/common/file_io.c) against the file system:
 * a writer whose commit fails reports the target once with the errno text; FIFOs (and other non-regular
 * files) are refused at once, as the file itself and as a glTF buffer, a glTF image or a dataset frame.
 * Every input is made here, in LTC_TEST_OUT_DIR. */
#define _POSIX_C_SOURCE 200809L /* mkdir, mkfifo, opendir, alarm */
#include <dirent.h>
#include <errno.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

#include "plug_test.h"
#include "ltcir/plugin_file.h"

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

LTC_TEST_MAIN({"write_to_directory", write_to_directory}, {"fifo_refused", fifo_refused})
