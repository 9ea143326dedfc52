/* tests/plugins/test_file_io.c -- the plugins' file layer (plugins/common/file_io.c) against the file system:
 * a writer whose commit fails reports the target once with the errno text. Every input is made here, in
 * LTC_TEST_OUT_DIR. */
#define _POSIX_C_SOURCE 200809L /* mkdir, opendir */
#include <dirent.h>
#include <errno.h>
#include <sys/stat.h>
#include <sys/types.h>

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

LTC_TEST_MAIN({"write_to_directory", write_to_directory})
