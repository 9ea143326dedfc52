/* tools/common/tool_outputs.c -- the one rule for every file an ltcir command writes (tool_outputs.h). */
#define _XOPEN_SOURCE 700 /* realpath */
#include "tool_outputs.h"
#include "tool.h"
#include "tool_args.h"

#include <dirent.h>
#include <errno.h>
#include <limits.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

#define PATH_BYTES 4096
#define MANIFEST_MAX_BYTES ((size_t)16 << 20)
#define SCAN_MAX_DEPTH 64

/* ---- output locations (mkdir -p) ---- */

static int out_error(const char *prog, const char *path, const char *what, int e)
{
    fprintf(stderr, "%s: %s: %s: %s\n", prog, tool_esc(path), what, strerror(e));
    return 1;
}

/* mkdir -p; errno on failure */
static int make_dirs(const char *dir)
{
    char buf[PATH_BYTES];
    size_t n = strlen(dir), i;
    struct stat st;
    if (n == 0 || n >= sizeof buf) {
        errno = n ? ENAMETOOLONG : ENOENT;
        return -1;
    }
    memcpy(buf, dir, n + 1);
    for (i = 1; i <= n; i++) {
        if (buf[i] != '/' && buf[i] != '\0')
            continue;
        if (buf[i - 1] == '/') /* "a//b", a trailing "/" */
            continue;
        buf[i] = '\0';
        if (mkdir(buf, 0777) != 0) {
            int e = errno;
            if (e != EEXIST) {
                errno = e;
                return -1;
            }
            if (stat(buf, &st) != 0)
                return -1;
            if (!S_ISDIR(st.st_mode)) {
                errno = ENOTDIR;
                return -1;
            }
        }
        if (i < n)
            buf[i] = '/';
    }
    return 0;
}

int tool_out_dir(const char *prog, const char *dir)
{
    if (make_dirs(dir) != 0)
        return out_error(prog, dir, "cannot create the output folder", errno);
    if (access(dir, W_OK | X_OK) != 0)
        return out_error(prog, dir, "cannot write to the output folder", errno);
    return 0;
}

/* path's folder into dir ("." for a bare name, "/" for "/x") */
static int folder_of(const char *path, char *dir, size_t size)
{
    const char *slash = strrchr(path, '/');
    size_t n = !slash ? 1 : slash == path ? 1 : (size_t)(slash - path);
    if (n >= size)
        return 0;
    memcpy(dir, slash ? path : ".", n);
    dir[n] = '\0';
    return 1;
}

int tool_out_file(const char *prog, const char *path)
{
    char dir[PATH_BYTES];
    struct stat st;
    if (!*path)
        return out_error(prog, path, "cannot write", ENOENT);
    if (stat(path, &st) == 0 && S_ISDIR(st.st_mode))
        return out_error(prog, path, "cannot write", EISDIR);
    if (!folder_of(path, dir, sizeof dir))
        return out_error(prog, path, "cannot write", ENAMETOOLONG);
    if (make_dirs(dir) != 0)
        return out_error(prog, path, "cannot create its folder", errno);
    if (access(dir, W_OK | X_OK) != 0)
        return out_error(prog, path, "cannot write to its folder", errno);
    return 0;
}

/* ---- names ---- */

static char *dup_n(const char *s, size_t n)
{
    char *d = (char *)malloc(n + 1);
    if (d) {
        memcpy(d, s, n);
        d[n] = '\0';
    }
    return d;
}

static int has_control(const char *s)
{
    for (; *s; s++)
        if ((unsigned char)*s < 0x20 || (unsigned char)*s == 0x7f)
            return 1;
    return 0;
}

/* a contained relative name without "." / "" components and with ".." resolved, into out; 0 if it is none */
static int normalise(const char *rel, char *out, size_t size)
{
    size_t at = 0;
    const char *p = rel;
    if (!ltc_path_is_contained(rel) || has_control(rel))
        return 0;
    while (*p) {
        const char *e = strchr(p, '/');
        size_t n = e ? (size_t)(e - p) : strlen(p);
        if (n == 2 && p[0] == '.' && p[1] == '.') { /* contained: there is a component to drop */
            while (at > 0 && out[at - 1] != '/')
                at--;
            if (at > 0)
                at--;
        } else if (n > 0 && !(n == 1 && p[0] == '.')) {
            if (at + (at > 0) + n + 1 > size)
                return 0;
            if (at > 0)
                out[at++] = '/';
            memcpy(out + at, p, n);
            at += n;
        }
        p += n;
        if (*p == '/')
            p++;
    }
    out[at] = '\0';
    return at > 0;
}

/* the first index whose name is >= key (names sorted by strcmp) */
static size_t lower_bound(const tool_outputs *o, const char *key)
{
    size_t lo = 0, hi = o->n_names;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (strcmp(o->names[mid], key) < 0)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo;
}

static int listed(const tool_outputs *o, const char *name)
{
    size_t i = lower_bound(o, name);
    return i < o->n_names && !strcmp(o->names[i], name);
}

/* 1 if some listed name lies below the folder `rel` (its names share the prefix "rel/": one range) */
static int listed_below(const tool_outputs *o, const char *rel)
{
    char key[PATH_BYTES];
    size_t i, n = strlen(rel);
    if (n + 2 > sizeof key)
        return 0;
    memcpy(key, rel, n);
    key[n] = '/';
    key[n + 1] = '\0';
    i = lower_bound(o, key);
    return i < o->n_names && !strncmp(o->names[i], key, n + 1);
}

/* add a normalised name; 0, or 1 out of memory */
static int add_name(tool_outputs *o, const char *name)
{
    size_t i = lower_bound(o, name);
    char *d;
    if (i < o->n_names && !strcmp(o->names[i], name))
        return 0;
    if (o->n_names == o->cap_names) {
        size_t cap = o->cap_names ? 2 * o->cap_names : 64;
        char **p = (char **)realloc(o->names, cap * sizeof *p);
        if (!p)
            return 1;
        o->names = p;
        o->cap_names = cap;
    }
    d = dup_n(name, strlen(name));
    if (!d)
        return 1;
    memmove(o->names + i + 1, o->names + i, (o->n_names - i) * sizeof *o->names);
    o->names[i] = d;
    o->n_names++;
    o->dirty = 1;
    return 0;
}

/* ---- the manifest ---- */

/* the manifest of folder `dir` into o's names (a missing one is empty); 0, or 1 after a message */
static int manifest_read(tool_outputs *o, const char *dir)
{
    char path[PATH_BYTES], norm[PATH_BYTES];
    FILE *f;
    char *buf, *p;
    size_t n;
    if (snprintf(path, sizeof path, "%s/" TOOL_MANIFEST, dir) >= (int)sizeof path)
        return out_error(o->prog, dir, "cannot read its manifest", ENAMETOOLONG);
    f = fopen(path, "rb");
    if (!f) {
        if (errno == ENOENT)
            return 0;
        return out_error(o->prog, path, "cannot read", errno);
    }
    buf = (char *)malloc(MANIFEST_MAX_BYTES + 1);
    if (!buf) {
        fclose(f);
        fprintf(stderr, "%s: out of memory reading %s\n", o->prog, tool_esc(path));
        return 1;
    }
    n = fread(buf, 1, MANIFEST_MAX_BYTES + 1, f);
    fclose(f);
    if (n > MANIFEST_MAX_BYTES) {
        free(buf);
        fprintf(stderr, "%s: %s: larger than %zu bytes: not a manifest of ltcir's\n", o->prog, tool_esc(path),
                MANIFEST_MAX_BYTES);
        return 1;
    }
    buf[n] = '\0';
    o->dirty = 0;
    for (p = buf; *p;) {
        char *e = strchr(p, '\n');
        if (e)
            *e = '\0';
        /* comments and lines that name nothing inside the folder are passed over */
        if (*p != '#' && normalise(p, norm, sizeof norm) && add_name(o, norm)) {
            free(buf);
            fprintf(stderr, "%s: out of memory reading %s\n", o->prog, tool_esc(path));
            return 1;
        }
        if (!e)
            break;
        p = e + 1;
    }
    free(buf);
    o->dirty = 0; /* as read */
    return 0;
}

/* the names as the manifest of `dir`, atomically; 0, or 1 after a message */
static int manifest_write(const char *prog, const char *dir, char *const *names, size_t n)
{
    static const char head[] = "# ltcir manifest: the files ltcir wrote in this folder, one a line (docs/conventions.md,\n"
                               "# \"What ltcir writes and what it refuses\"); ltcir writes into a folder that holds "
                               "nothing else\n";
    char path[PATH_BYTES];
    ltc_writer w;
    ltc_error err;
    size_t i;
    ltc_error_clear(&err);
    if (snprintf(path, sizeof path, "%s/" TOOL_MANIFEST, dir) >= (int)sizeof path)
        return out_error(prog, dir, "cannot write its manifest", ENAMETOOLONG);
    if (ltc_file_writer_open(path, &w, &err) != LTC_OK) {
        fprintf(stderr, "%s: %s\n", prog, tool_esc(err.message));
        return 1;
    }
    if (ltc_writer_write(&w, head, sizeof head - 1, &err) != LTC_OK)
        goto fail;
    for (i = 0; i < n; i++)
        if (ltc_writer_write(&w, names[i], strlen(names[i]), &err) != LTC_OK || ltc_writer_write(&w, "\n", 1, &err) != LTC_OK)
            goto fail;
    if (ltc_writer_commit(&w, &err) != LTC_OK) {
        fprintf(stderr, "%s: %s\n", prog, tool_esc(err.message));
        return 1;
    }
    return 0;
fail:
    w.abort(w.user);
    fprintf(stderr, "%s: %s\n", prog, tool_esc(err.message));
    return 1;
}

/* ---- temporary files ---- */

/* 1 if entry `name` of `dir` is a temporary file of ltcir's whose process no longer runs (this process has
 * none open when it looks), 0 if it is one of a running process, -1 if it is no temporary file */
static int temp_state(const char *name)
{
    unsigned long pid;
    if (!ltc_file_temp_parse(name, &pid, NULL) || pid == 0 || pid > (unsigned long)INT_MAX)
        return -1;
    if ((pid_t)pid == getpid())
        return 1;
    if (kill((pid_t)pid, 0) == 0 || errno == EPERM)
        return 0;
    return errno == ESRCH ? 1 : 0;
}

static void remove_stale(const char *prog, const char *path)
{
    struct stat st;
    if (lstat(path, &st) == 0 && S_ISREG(st.st_mode) && unlink(path) == 0)
        tool_note(prog, "removed %s, left by an interrupted ltcir run", tool_esc(path));
}

/* ---- inputs ---- */

static int same_as_input(const tool_outputs *o, uint64_t dev, uint64_t ino)
{
    size_t i;
    for (i = 0; i < o->n_inputs; i++)
        if (o->inputs[i].dev == dev && o->inputs[i].ino == ino)
            return (int)i + 1;
    return 0;
}

static void add_input(tool_outputs *o, const char *path, uint64_t dev, uint64_t ino)
{
    if (same_as_input(o, dev, ino))
        return;
    if (o->n_inputs == o->cap_inputs) {
        size_t cap = o->cap_inputs ? 2 * o->cap_inputs : 16;
        tool_file_id *p = (tool_file_id *)realloc(o->inputs, cap * sizeof *p);
        if (!p) {
            o->failed = 1;
            return;
        }
        o->inputs = p;
        o->cap_inputs = cap;
    }
    o->inputs[o->n_inputs].dev = dev;
    o->inputs[o->n_inputs].ino = ino;
    o->inputs[o->n_inputs].path = dup_n(path, strlen(path));
    if (!o->inputs[o->n_inputs].path) {
        o->failed = 1;
        return;
    }
    o->n_inputs++;
}

static void on_opened(void *user, const char *path, uint64_t dev, uint64_t ino)
{
    add_input((tool_outputs *)user, path, dev, ino);
}

void tool_outputs_init(tool_outputs *o, const char *prog, int force)
{
    memset(o, 0, sizeof *o);
    o->prog = prog;
    o->force = force;
    o->watch.opened = on_opened;
    o->watch.user = o;
}

void tool_outputs_free(tool_outputs *o)
{
    size_t i;
    for (i = 0; i < o->n_inputs; i++)
        free(o->inputs[i].path);
    for (i = 0; i < o->n_names; i++)
        free(o->names[i]);
    free(o->inputs);
    free(o->names);
    free(o->dir);
    free(o->real);
    memset(o, 0, sizeof *o);
}

int tool_outputs_input(tool_outputs *o, const char *path)
{
    struct stat st;
    if (path && stat(path, &st) == 0)
        add_input(o, path, (uint64_t)st.st_dev, (uint64_t)st.st_ino);
    return 0;
}

ltc_status tool_outputs_load(tool_outputs *o, const ltc_registry *reg, const char *path, const ltc_load_options *opt,
                             ltc_arena *arena, ltc_asset *out, ltc_error *err)
{
    return ltc_load_file_watched(reg, path, opt, &o->watch, arena, out, err);
}

int tool_outputs_dataset_frames(tool_outputs *o, const char *json_path, const ltc_dataset *ds)
{
    static const char *const exts[] = {"", ".png", ".exr"};
    char dir[PATH_BYTES], path[2 * PATH_BYTES];
    uint32_t f;
    int k;
    if (!folder_of(json_path, dir, sizeof dir))
        return 0;
    for (f = 0; f < ds->frame_count; f++) {
        const char *name = ds->frames[f].file_path;
        if (!name)
            continue;
        while (name[0] == '.' && name[1] == '/')
            name += 2;
        if (!ltc_path_is_contained(name))
            continue; /* never opened by the loader; an output named by it is refused */
        for (k = 0; k < 3; k++)
            if (snprintf(path, sizeof path, "%s/%s%s", dir, name, exts[k]) < (int)sizeof path)
                tool_outputs_input(o, path);
    }
    return 0;
}

/* ---- the folder ---- */

typedef struct scan_state {
    char first[PATH_BYTES]; /* the first entry ltcir did not write */
    size_t foreign;
} scan_state;

static int is_ltcir_folder(const char *path)
{
    char m[PATH_BYTES];
    struct stat st;
    return snprintf(m, sizeof m, "%s/" TOOL_MANIFEST, path) < (int)sizeof m && lstat(m, &st) == 0 && S_ISREG(st.st_mode);
}

/* the folder abs (relative name rel, "" for the output folder): stale temporary files removed, entries the
 * manifest does not account for counted */
static void scan(tool_outputs *o, const char *abs, const char *rel, int depth, scan_state *s)
{
    DIR *d = opendir(abs);
    struct dirent *e;
    if (!d)
        return;
    while ((e = readdir(d)) != NULL) {
        char path[PATH_BYTES], name[PATH_BYTES];
        struct stat st;
        int t, isdir;
        if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, ".."))
            continue;
        if (!strcmp(e->d_name, TOOL_MANIFEST))
            continue; /* this folder's, or that of an ltcir folder inside it */
        if (snprintf(path, sizeof path, "%s/%s", abs, e->d_name) >= (int)sizeof path ||
            snprintf(name, sizeof name, "%s%s%s", rel, *rel ? "/" : "", e->d_name) >= (int)sizeof name) {
            s->foreign++;
            continue;
        }
        t = temp_state(e->d_name);
        if (t == 1) {
            remove_stale(o->prog, path);
            continue;
        }
        if (t == 0)
            continue; /* another ltcir's, still being written */
        if (listed(o, name))
            continue;
        isdir = lstat(path, &st) == 0 && S_ISDIR(st.st_mode);
        if (isdir) {
            if (listed_below(o, name) && depth < SCAN_MAX_DEPTH) {
                scan(o, path, name, depth + 1, s);
                continue;
            }
            if (is_ltcir_folder(path))
                continue; /* a folder ltcir wrote, inside this one */
        }
        if (s->foreign++ == 0)
            snprintf(s->first, sizeof s->first, "%s%s", name, isdir ? "/" : "");
    }
    closedir(d);
}

int tool_outputs_folder(tool_outputs *o, const char *dir)
{
    scan_state s;
    char real[PATH_MAX];
    size_t n = strlen(dir);
    while (n > 1 && dir[n - 1] == '/')
        n--;
    if (tool_out_dir(o->prog, dir))
        return 1;
    if (!realpath(dir, real))
        return out_error(o->prog, dir, "cannot resolve the output folder", errno);
    free(o->dir);
    free(o->real);
    o->dir = dup_n(dir, n);
    o->real = dup_n(real, strlen(real));
    if (!o->dir || !o->real) {
        fprintf(stderr, "%s: out of memory\n", o->prog);
        return 1;
    }
    if (manifest_read(o, o->dir))
        return 1;
    memset(&s, 0, sizeof s);
    scan(o, o->dir, "", 0, &s);
    if (s.foreign && !o->force) {
        char more[64] = "";
        if (s.foreign > 1)
            snprintf(more, sizeof more, " and %zu more", s.foreign - 1);
        fprintf(stderr, "%s: %s: holds files ltcir did not write (%s%s; %s lists what ltcir wrote there): write into "
                        "an empty or new folder, or add --force to write into this one\n",
                o->prog, tool_esc(o->dir), tool_esc(s.first), more, TOOL_MANIFEST);
        return 1;
    }
    return 0;
}

/* ---- claims ---- */

/* "PROG: WHAT: " or "PROG: " */
static void say(const tool_outputs *o, const char *what)
{
    if (what)
        fprintf(stderr, "%s: %s: ", o->prog, tool_esc(what));
    else
        fprintf(stderr, "%s: ", o->prog);
}

/* refuse path (lstat st) when it is an input, by its own identity or, for a link, its target's */
static int check_inputs(const tool_outputs *o, const char *what, const char *path, const struct stat *st)
{
    struct stat t;
    int k = same_as_input(o, (uint64_t)st->st_dev, (uint64_t)st->st_ino);
    if (!k && S_ISLNK(st->st_mode) && stat(path, &t) == 0)
        k = same_as_input(o, (uint64_t)t.st_dev, (uint64_t)t.st_ino);
    if (!k)
        return 0;
    say(o, what);
    if (!strcmp(o->inputs[k - 1].path, path))
        fprintf(stderr, "%s: is an input of this command: ltcir never writes over its inputs (choose another output)\n",
                tool_esc(path));
    else
        fprintf(stderr, "%s: is the same file as %s, an input of this command: ltcir never writes over its inputs "
                        "(choose another output)\n",
                tool_esc(path), tool_esc(o->inputs[k - 1].path));
    return 1;
}

/* a folder set's claim of normalised name norm (path = dir/norm) */
static int claim_in_folder(tool_outputs *o, const char *norm, const char *what, const char *path)
{
    char sub[PATH_BYTES];
    struct stat st;
    size_t dn = strlen(o->dir), i;
    /* the folders on the way: a symbolic link among them must stay inside the output folder */
    for (i = 0; norm[i]; i++) {
        char real[PATH_MAX];
        size_t rn = strlen(o->real);
        if (norm[i] != '/')
            continue;
        snprintf(sub, sizeof sub, "%.*s", (int)(dn + 1 + i), path);
        if (lstat(sub, &st) != 0)
            break; /* the rest is created as folders */
        if (S_ISLNK(st.st_mode)) {
            if (!realpath(sub, real) || strncmp(real, o->real, rn) != 0 || (real[rn] != '/' && real[rn] != '\0')) {
                say(o, what);
                fprintf(stderr, "%s: a symbolic link that leads out of the output folder %s: refused\n", tool_esc(sub),
                        tool_esc(o->dir));
                return 1;
            }
            if (stat(sub, &st) != 0)
                break;
        }
        if (!S_ISDIR(st.st_mode)) {
            say(o, what);
            fprintf(stderr, "%s: not a folder: cannot write %s\n", tool_esc(sub), tool_esc(path));
            return 1;
        }
    }
    if (lstat(path, &st) == 0) {
        if (S_ISDIR(st.st_mode)) {
            say(o, what);
            fprintf(stderr, "%s: is a folder: cannot write a file there\n", tool_esc(path));
            return 1;
        }
        if (check_inputs(o, what, path, &st))
            return 1;
        if (!listed(o, norm) && !o->force) {
            say(o, what);
            fprintf(stderr, "%s: exists and ltcir did not write it (%s/%s does not list it): add --force to replace it\n",
                    tool_esc(path), tool_esc(o->dir), TOOL_MANIFEST);
            return 1;
        }
    }
    if (add_name(o, norm)) {
        fprintf(stderr, "%s: out of memory\n", o->prog);
        return 1;
    }
    return 0;
}

/* the stale temporary files of `base` in `dir` (a lone output's) */
static void clean_temps_of(const tool_outputs *o, const char *dir, const char *base)
{
    DIR *d = opendir(dir);
    struct dirent *e;
    size_t bn = strlen(base);
    if (!d)
        return;
    while ((e = readdir(d)) != NULL) {
        size_t tn;
        char path[PATH_BYTES];
        if (ltc_file_temp_parse(e->d_name, NULL, &tn) && tn == bn && !strncmp(e->d_name + 1, base, bn) &&
            temp_state(e->d_name) == 1 && snprintf(path, sizeof path, "%s/%s", dir, e->d_name) < (int)sizeof path)
            remove_stale(o->prog, path);
    }
    closedir(d);
}

/* a lone output file */
static int claim_lone(tool_outputs *o, const char *path, const char *what)
{
    char dir[PATH_BYTES];
    const char *slash = strrchr(path, '/'), *base = slash ? slash + 1 : path;
    struct stat st;
    tool_outputs folder;
    int rc = 0;
    if (tool_out_file(o->prog, path))
        return 1;
    if (!*base || !strcmp(base, ".") || !strcmp(base, "..")) {
        say(o, what);
        fprintf(stderr, "%s: names no file\n", tool_esc(path));
        return 1;
    }
    folder_of(path, dir, sizeof dir); /* fits: tool_out_file checked */
    tool_outputs_init(&folder, o->prog, 0);
    if (manifest_read(&folder, dir)) {
        tool_outputs_free(&folder);
        return 1;
    }
    if (lstat(path, &st) == 0) {
        if (check_inputs(o, what, path, &st))
            rc = 1;
        else if (!o->force && !listed(&folder, base) && !tool_file_has_mark(path)) {
            say(o, what);
            fprintf(stderr, "%s: exists and is not a file ltcir wrote (it has no mark of ltcir's and %s/%s does not list it): "
                            "add --force to replace it\n",
                    tool_esc(path), tool_esc(dir), TOOL_MANIFEST);
            rc = 1;
        }
    }
    if (!rc) {
        clean_temps_of(o, dir, base);
        if (is_ltcir_folder(dir) && !listed(&folder, base)) { /* an ltcir folder: it keeps the account */
            if (add_name(&folder, base) || manifest_write(o->prog, dir, folder.names, folder.n_names))
                rc = 1;
        }
    }
    tool_outputs_free(&folder);
    return rc;
}

int tool_outputs_claim(tool_outputs *o, const char *name, const char *what)
{
    char norm[PATH_BYTES], path[PATH_BYTES];
    if (o->failed) {
        say(o, what);
        fprintf(stderr, "out of memory registering the inputs: no output is written\n");
        return 1;
    }
    if (!name || !*name) {
        say(o, what);
        fprintf(stderr, "an empty output name\n");
        return 1;
    }
    if (!o->dir)
        return claim_lone(o, name, what);
    while (name[0] == '.' && name[1] == '/')
        name += 2;
    if (!normalise(name, norm, sizeof norm)) {
        say(o, what);
        if (has_control(name))
            fprintf(stderr, "output name '%s' holds control characters: refused\n", tool_esc(name));
        else
            fprintf(stderr, "output name '%s' is absolute or leaves the output folder %s: refused\n", tool_esc(name),
                    tool_esc(o->dir));
        return 1;
    }
    if (snprintf(path, sizeof path, "%s/%s", o->dir, norm) >= (int)sizeof path) {
        say(o, what);
        fprintf(stderr, "%s/%s: %s\n", tool_esc(o->dir), tool_esc(norm), strerror(ENAMETOOLONG));
        return 1;
    }
    return claim_in_folder(o, norm, what, path);
}

int tool_outputs_commit(tool_outputs *o)
{
    if (!o->dir || !o->dirty)
        return 0;
    if (manifest_write(o->prog, o->dir, o->names, o->n_names))
        return 1;
    o->dirty = 0;
    return 0;
}

int tool_outputs_path(tool_outputs *o, const char *name, const char *what, char *path, size_t n)
{
    char norm[PATH_BYTES];
    int k;
    if (tool_outputs_claim(o, name, what) || tool_outputs_commit(o))
        return 1;
    if (!o->dir)
        k = snprintf(path, n, "%s", name);
    else {
        while (name[0] == '.' && name[1] == '/')
            name += 2;
        normalise(name, norm, sizeof norm); /* the claim checked it */
        k = snprintf(path, n, "%s/%s", o->dir, norm);
    }
    if (k < 0 || (size_t)k >= n) {
        say(o, what);
        fprintf(stderr, "%s: %s\n", tool_esc(name), strerror(ENAMETOOLONG));
        return 1;
    }
    return 0;
}

int tool_outputs_temp_path(tool_outputs *o, const char *name, const char *what, char *path, size_t n)
{
    char target[PATH_BYTES];
    size_t k;
    if (tool_outputs_path(o, name, what, target, sizeof target))
        return 1;
    if (!ltc_file_temp_path(target, path, n)) {
        say(o, what);
        fprintf(stderr, "%s: %s\n", tool_esc(target), strerror(ENAMETOOLONG));
        return 1;
    }
    k = strlen(path);
    memcpy(path + k - 6, "000000", 6); /* the XXXXXX of mkstemp's template: one fixed name per process */
    return 0;
}

int tool_outputs_write_bytes(tool_outputs *o, const char *name, const char *what, const void *data, size_t size)
{
    char path[PATH_BYTES];
    ltc_writer w;
    ltc_error err;
    ltc_error_clear(&err);
    if (tool_outputs_path(o, name, what, path, sizeof path))
        return 1;
    if (ltc_file_writer_open(path, &w, &err) != LTC_OK)
        goto fail;
    if (ltc_writer_write(&w, data, size, &err) != LTC_OK) {
        w.abort(w.user);
        goto fail;
    }
    if (ltc_writer_commit(&w, &err) != LTC_OK)
        goto fail;
    return 0;
fail:
    fprintf(stderr, "%s: %s\n", o->prog, tool_esc(err.message));
    return 1;
}

/* ---- ltcir's marks ---- */

static int find_bytes(const unsigned char *h, size_t n, const char *needle, size_t k)
{
    size_t i;
    for (i = 0; k && i + k <= n; i++)
        if (h[i] == (unsigned char)needle[0] && !memcmp(h + i, needle, k))
            return (int)i + 1;
    return 0;
}

static uint32_t be32(const unsigned char *p)
{
    return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3];
}

int tool_file_has_mark(const char *path)
{
    static const unsigned char png_magic[8] = {0x89, 'P', 'N', 'G', 0x0d, 0x0a, 0x1a, 0x0a};
    static const unsigned char exr_magic[4] = {0x76, 0x2f, 0x31, 0x01};
    enum { HEAD = 1 << 20 };
    unsigned char *h;
    size_t n;
    int mark = 0;
    FILE *f = fopen(path, "rb");
    if (!f)
        return 0;
    h = (unsigned char *)malloc(HEAD);
    n = h ? fread(h, 1, HEAD, f) : 0;
    fclose(f);
    if (!h)
        return 0;
    if (n >= 8 && !memcmp(h, png_magic, 8)) { /* the chunks before the image data: a tEXt "Software" of ltcir's */
        size_t at = 8;
        while (!mark && at + 12 <= n) {
            uint32_t len = be32(h + at);
            const unsigned char *type = h + at + 4, *data = h + at + 8;
            if (!memcmp(type, "IDAT", 4) || len > n - at - 12)
                break;
            mark = !memcmp(type, "tEXt", 4) && len >= 14 && !memcmp(data, "Software\0ltcir", 14);
            at += 12u + len;
        }
    } else if (n >= 4 && !memcmp(h, exr_magic, 4)) { /* a header attribute: software, string, its length, ltcir */
        int at = find_bytes(h, n, "software\0string\0", 16);
        mark = at && (size_t)at - 1 + 16 + 4 + 5 <= n && !memcmp(h + at - 1 + 16 + 4, "ltcir", 5);
    } else if (n >= 20 && !memcmp(h, "glTF", 4)) {
        mark = find_bytes(h, n, "\"generator\":\"ltcir", 18) != 0;
    } else if (n >= 8 && !memcmp(h, "LTCMLPW1", 8)) {
        mark = 1;
    } else { /* the generated C sources: their first lines say so */
        size_t k = n < 512 ? n : 512;
        mark = find_bytes(h, k, "-- GENERATED, do not edit.", 26) && find_bytes(h, k, "ltcir fit-", 10);
    }
    free(h);
    return mark;
}
