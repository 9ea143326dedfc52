/* tests/fuzz/replay_main.c -- the standalone replay driver linked with each harness instead of libFuzzer:
 * `replay_<loader> FILE_OR_DIR...` feeds every regular file (recursively) to LLVMFuzzerTestOneInput and
 * prints how many it ran. A crash or an invariant failure aborts (the CTest test fails); a path that is not
 * there fails it with "missing test input: PATH". */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static unsigned long ran;

static int run_file(const char *path)
{
    FILE *f = fopen(path, "rb");
    unsigned char *buf;
    long n;
    if (!f)
        return fprintf(stderr, "replay: cannot open %s\n", path), 1;
    if (fseek(f, 0, SEEK_END) != 0 || (n = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) != 0) {
        fclose(f);
        return fprintf(stderr, "replay: cannot size %s\n", path), 1;
    }
    buf = (unsigned char *)malloc((size_t)n + 1);
    if (!buf || fread(buf, 1, (size_t)n, f) != (size_t)n) {
        free(buf);
        fclose(f);
        return fprintf(stderr, "replay: cannot read %s\n", path), 1;
    }
    fclose(f);
    LLVMFuzzerTestOneInput(buf, (size_t)n);
    free(buf);
    ran++;
    return 0;
}

static int run_path(const char *path)
{
    struct stat st;
    if (stat(path, &st) != 0)
        return fprintf(stderr, "missing test input: %s\n", path), 1;
    if (S_ISDIR(st.st_mode)) {
        DIR *d = opendir(path);
        struct dirent *e;
        int bad = 0;
        if (!d)
            return 1;
        while ((e = readdir(d)) != NULL) {
            char *sub;
            size_t a, b;
            if (e->d_name[0] == '.')
                continue;
            a = strlen(path);
            b = strlen(e->d_name);
            sub = (char *)malloc(a + b + 2);
            if (!sub)
                return 1;
            memcpy(sub, path, a);
            sub[a] = '/';
            memcpy(sub + a + 1, e->d_name, b + 1);
            bad |= run_path(sub);
            free(sub);
        }
        closedir(d);
        return bad;
    }
    if (!S_ISREG(st.st_mode))
        return 0;
    fprintf(stderr, "replay: %s\n", path);
    return run_file(path);
}

int main(int argc, char **argv)
{
    int i, bad = 0;
    for (i = 1; i < argc; i++)
        bad |= run_path(argv[i]);
    printf("replayed %lu inputs\n", ran);
    return bad;
}
