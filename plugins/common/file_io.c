/* plugins/common/file_io.c -- POSIX file I/O for the plugins: contained relative opens, atomic writes. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "ltcir/plugin_file.h"

typedef struct file_state {
    int fd;
    uint64_t size;
    char *dir;   /* folder of the file, with a trailing '/', or "" */
    char *name;  /* the path as given */
    const ltc_file_watch *watch; /* told of this file and of every external one it opens, or NULL */
} file_state;

int ltc_path_is_contained(const char *rel)
{
    const char *p = rel;
    long depth = 0;
    if (!rel || !rel[0] || rel[0] == '/' || strchr(rel, '\\'))
        return 0;
    while (*p) {
        const char *e = strchr(p, '/');
        size_t n = e ? (size_t)(e - p) : strlen(p);
        if (n == 2 && p[0] == '.' && p[1] == '.') {
            if (--depth < 0)
                return 0;
        } else if (n == 1 && p[0] == '.') {
            /* stays */
        } else if (n > 0) {
            depth++;
        }
        p += n;
        if (*p == '/')
            p++;
    }
    return depth > 0;
}

static ltc_status fs_size(void *user, uint64_t *size)
{
    *size = ((file_state *)user)->size;
    return LTC_OK;
}

static ltc_status fs_read(void *user, uint64_t offset, void *dst, size_t n, size_t *got)
{
    file_state *f = (file_state *)user;
    size_t done = 0;
    *got = 0;
    while (done < n) {
        ssize_t r;
        if (offset + done > (uint64_t)INT64_MAX)
            break;
        r = pread(f->fd, (char *)dst + done, n - done, (off_t)(offset + done));
        if (r < 0) {
            if (errno == EINTR)
                continue;
            return LTC_ERR_IO;
        }
        if (r == 0)
            break;
        done += (size_t)r;
    }
    *got = done;
    return LTC_OK;
}

static ltc_status open_path(const char *path, const ltc_file_watch *watch, ltc_io *io, ltc_error *err);

static ltc_status fs_open(void *user, const char *rel, ltc_io *out, ltc_error *err)
{
    file_state *f = (file_state *)user;
    char *full;
    size_t a, b;
    ltc_status s;
    if (!ltc_path_is_contained(rel))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "%s: refusing external file '%s' (absolute or outside "
                             "the file's folder)", f->name, rel ? rel : "(null)");
    a = strlen(f->dir);
    b = strlen(rel);
    full = (char *)malloc(a + b + 1);
    if (!full)
        return ltc_error_set(err, LTC_ERR_NOMEM, "out of heap memory");
    memcpy(full, f->dir, a);
    memcpy(full + a, rel, b + 1);
    s = open_path(full, f->watch, out, err);
    free(full);
    return s;
}

static void fs_close(ltc_io *io)
{
    ltc_file_io_close(io);
}

static const char *file_type(mode_t m)
{
    if (S_ISDIR(m))
        return "a directory";
    if (S_ISFIFO(m))
        return "a FIFO";
    if (S_ISCHR(m))
        return "a character device";
    if (S_ISBLK(m))
        return "a block device";
    if (S_ISSOCK(m))
        return "a socket";
    return "not a file";
}

/* The one place the plugins open a file for reading (ltc_file_io_open, and through io->open every external
 * file: glTF buffers and images, dataset frames): only regular files, never blocking in open(). */
static ltc_status open_path(const char *path, const ltc_file_watch *watch, ltc_io *io, ltc_error *err)
{
    file_state *f;
    struct stat st;
    const char *slash;
    size_t dn, pn;
    int fd;
    if (!path || !io)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "open: NULL path");
    /* O_NONBLOCK: opening a FIFO for reading would otherwise wait for a writer (forever); the type is
     * checked on the open descriptor (no race with a rename), then reads block again as usual */
    fd = open(path, O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
    if (fd < 0)
        return ltc_error_set(err, LTC_ERR_IO, "%s: cannot open (%s)", path, strerror(errno));
    if (fstat(fd, &st) != 0) {
        int e = errno;
        close(fd);
        return ltc_error_set(err, LTC_ERR_IO, "%s: cannot stat (%s)", path, strerror(e));
    }
    if (!S_ISREG(st.st_mode)) {
        close(fd);
        return ltc_error_set(err, LTC_ERR_IO, "%s: not a regular file (%s)", path, file_type(st.st_mode));
    }
    {
        int fl = fcntl(fd, F_GETFL);
        if (fl < 0 || fcntl(fd, F_SETFL, fl & ~O_NONBLOCK) != 0) {
            int e = errno;
            close(fd);
            return ltc_error_set(err, LTC_ERR_IO, "%s: cannot open (%s)", path, strerror(e));
        }
    }
    if (watch && watch->opened)
        watch->opened(watch->user, path, (uint64_t)st.st_dev, (uint64_t)st.st_ino);
    pn = strlen(path);
    slash = strrchr(path, '/');
    dn = slash ? (size_t)(slash - path) + 1 : 0;
    f = (file_state *)calloc(1, sizeof *f + dn + 1 + pn + 1);
    if (!f) {
        close(fd);
        return ltc_error_set(err, LTC_ERR_NOMEM, "out of heap memory");
    }
    f->fd = fd;
    f->watch = watch;
    f->size = (uint64_t)st.st_size;
    f->dir = (char *)(f + 1);
    memcpy(f->dir, path, dn);
    f->dir[dn] = 0;
    f->name = f->dir + dn + 1;
    memcpy(f->name, path, pn + 1);
    memset(io, 0, sizeof *io);
    io->version = LTC_PLUGIN_ABI_VERSION;
    io->user = f;
    io->name = f->name;
    io->size = fs_size;
    io->read = fs_read;
    io->open = fs_open;
    io->close = fs_close;
    return LTC_OK;
}

ltc_status ltc_file_io_open(const char *path, ltc_io *io, ltc_error *err)
{
    return open_path(path, NULL, io, err);
}

ltc_status ltc_file_io_open_watched(const char *path, const ltc_file_watch *watch, ltc_io *io, ltc_error *err)
{
    return open_path(path, watch, io, err);
}

void ltc_file_io_close(ltc_io *io)
{
    file_state *f;
    if (!io || io->read != fs_read || !io->user)
        return;
    f = (file_state *)io->user;
    close(f->fd);
    free(f);
    io->user = NULL;
}

/* ---- atomic file writer ---- */

#define TEMP_MARK ".tmp."

int ltc_file_temp_path(const char *path, char *buf, size_t n)
{
    const char *slash, *base;
    size_t dn;
    int k;
    if (!path || !buf || !n)
        return 0;
    slash = strrchr(path, '/');
    base = slash ? slash + 1 : path;
    dn = slash ? (size_t)(slash - path) + 1 : 0;
    if (!*base || !strcmp(base, ".") || !strcmp(base, ".."))
        return 0;
    k = snprintf(buf, n, "%.*s.%s" TEMP_MARK "%lu.XXXXXX", (int)dn, path, base, (unsigned long)getpid());
    return k > 0 && (size_t)k < n;
}

int ltc_file_temp_parse(const char *name, unsigned long *pid, size_t *target_len)
{
    size_t n, i, j, digits = 0;
    unsigned long v = 0;
    if (!name || name[0] != '.')
        return 0;
    n = strlen(name);
    /* ... ".tmp." digits "." six characters of mkstemp's alphabet */
    if (n < 1 + 1 + 5 + 1 + 1 + 6 || name[n - 7] != '.')
        return 0;
    for (i = n - 6; i < n; i++)
        if (!((name[i] >= '0' && name[i] <= '9') || (name[i] >= 'a' && name[i] <= 'z') ||
              (name[i] >= 'A' && name[i] <= 'Z')))
            return 0;
    j = n - 7; /* the dot before the six */
    while (j > 0 && name[j - 1] >= '0' && name[j - 1] <= '9')
        j--, digits++;
    if (digits == 0 || digits > 10 || j < 1 + 1 + 5 || memcmp(name + j - 5, TEMP_MARK, 5) != 0)
        return 0;
    for (i = j; i < n - 7; i++)
        v = v * 10u + (unsigned long)(name[i] - '0');
    if (pid)
        *pid = v;
    if (target_len)
        *target_len = j - 5 - 1;
    return 1;
}
typedef struct writer_state {
    int fd;
    int failed;
    int err_no;          /* errno of the first call that failed, and that call (for the message) */
    const char *err_op;
    char *path;
    char *tmp;
} writer_state;

static void wr_note(writer_state *w, const char *op, int e)
{
    if (!w->err_op) {
        w->err_op = op;
        w->err_no = e;
    }
}

static void wr_free(writer_state *w)
{
    free(w->path);
    free(w->tmp);
    free(w);
}

static ltc_status wr_write(void *user, const void *data, size_t n)
{
    writer_state *w = (writer_state *)user;
    const char *p = (const char *)data;
    while (n && !w->failed) {
        ssize_t r = write(w->fd, p, n);
        if (r < 0) {
            if (errno == EINTR)
                continue;
            wr_note(w, "write", errno);
            w->failed = 1;
            break;
        }
        p += r;
        n -= (size_t)r;
    }
    return w->failed ? LTC_ERR_IO : LTC_OK;
}

static void wr_abort(void *user)
{
    writer_state *w = (writer_state *)user;
    close(w->fd);
    unlink(w->tmp);
    wr_free(w);
}

/* fsync, close, rename into place; on failure the temporary file is removed and `err` names the target and
 * the call that failed with its errno text. Frees the state (and the path the message is built from: the
 * message is written first). errno is left as the failing call set it. */
static ltc_status wr_finish(writer_state *w, ltc_error *err)
{
    ltc_status s = LTC_OK;
    if (w->failed)
        s = LTC_ERR_IO;
    else if (fsync(w->fd) != 0)
        wr_note(w, "fsync", errno), s = LTC_ERR_IO;
    if (close(w->fd) != 0 && s == LTC_OK)
        wr_note(w, "close", errno), s = LTC_ERR_IO;
    if (s == LTC_OK && rename(w->tmp, w->path) != 0)
        wr_note(w, "rename into place", errno), s = LTC_ERR_IO;
    if (s != LTC_OK) {
        int e = w->err_op ? w->err_no : EIO;
        ltc_error_set(err, s, "%s: cannot write the file (%s: %s)", w->path, w->err_op ? w->err_op : "write",
                      strerror(e));
        unlink(w->tmp);
        wr_free(w);
        errno = e;
        return s;
    }
    wr_free(w);
    return s;
}

static ltc_status wr_commit(void *user)
{
    return wr_finish((writer_state *)user, NULL);
}

ltc_status ltc_file_writer_open(const char *path, ltc_writer *out, ltc_error *err)
{
    writer_state *w;
    size_t n;
    if (!path || !path[0] || !out)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "writer: NULL path");
    n = strlen(path);
    w = (writer_state *)calloc(1, sizeof *w);
    if (!w)
        return ltc_error_set(err, LTC_ERR_NOMEM, "out of heap memory");
    w->path = (char *)malloc(n + 1);
    w->tmp = (char *)malloc(n + 40);
    if (!w->path || !w->tmp) {
        wr_free(w);
        return ltc_error_set(err, LTC_ERR_NOMEM, "out of heap memory");
    }
    memcpy(w->path, path, n + 1);
    if (!ltc_file_temp_path(path, w->tmp, n + 40)) {
        wr_free(w);
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "%s: not a file name", path);
    }
    w->fd = mkstemp(w->tmp);
    if (w->fd < 0) {
        ltc_status s = ltc_error_set(err, LTC_ERR_IO, "%s: cannot create a temporary file (%s)", path,
                                     strerror(errno));
        wr_free(w);
        return s;
    }
    fchmod(w->fd, 0644);
    memset(out, 0, sizeof *out);
    out->version = LTC_PLUGIN_ABI_VERSION;
    out->user = w;
    out->name = w->path;
    out->write = wr_write;
    out->commit = wr_commit;
    out->abort = wr_abort;
    return LTC_OK;
}

ltc_status ltc_writer_write(const ltc_writer *w, const void *data, size_t n, ltc_error *err)
{
    const char *name;
    int e;
    ltc_status s;
    if (!w || !w->write || (!data && n))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "write: NULL writer or data");
    name = w->name ? w->name : "output";
    errno = 0;
    s = w->write(w->user, data, n);
    e = errno;
    if (s == LTC_OK)
        return LTC_OK;
    if (w->write == wr_write) {
        const writer_state *ws = (const writer_state *)w->user;
        if (ws->err_op)
            return ltc_error_set(err, s, "%s: cannot write the file (%s: %s)", name, ws->err_op,
                                 strerror(ws->err_no));
    }
    if (e)
        return ltc_error_set(err, s, "%s: write failed (%s)", name, strerror(e));
    return ltc_error_set(err, s, "%s: write failed (%s)", name, ltc_status_str(s));
}

ltc_status ltc_writer_commit(const ltc_writer *w, ltc_error *err)
{
    char name[LTC_ERROR_MESSAGE_MAX];
    size_t n;
    int e;
    ltc_status s;
    if (!w || !w->commit)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "commit: NULL writer");
    if (w->commit == wr_commit)
        return wr_finish((writer_state *)w->user, err);
    /* the name may live in the state commit frees: copy it first */
    n = w->name ? strlen(w->name) : 0;
    if (n >= sizeof name)
        n = sizeof name - 1;
    memcpy(name, w->name ? w->name : "", n);
    name[n] = 0;
    errno = 0;
    s = w->commit(w->user);
    e = errno;
    if (s == LTC_OK)
        return LTC_OK;
    if (e)
        return ltc_error_set(err, s, "%s: commit failed (%s)", n ? name : "output", strerror(e));
    return ltc_error_set(err, s, "%s: commit failed (%s)", n ? name : "output", ltc_status_str(s));
}

/* ---- memory writer ---- */
typedef struct mem_writer {
    unsigned char *buf;
    size_t size, cap;
    int failed;
    void **out_data;
    size_t *out_size;
} mem_writer;

static ltc_status mw_write(void *user, const void *data, size_t n)
{
    mem_writer *m = (mem_writer *)user;
    if (m->failed)
        return LTC_ERR_IO;
    if (n > SIZE_MAX - m->size) {
        m->failed = 1;
        return LTC_ERR_LIMIT;
    }
    if (m->size + n > m->cap) {
        size_t cap = m->cap ? m->cap : 4096;
        unsigned char *p;
        while (cap < m->size + n)
            cap = cap > SIZE_MAX / 2 ? m->size + n : cap * 2;
        p = (unsigned char *)realloc(m->buf, cap);
        if (!p) {
            m->failed = 1;
            return LTC_ERR_NOMEM;
        }
        m->buf = p;
        m->cap = cap;
    }
    if (n)
        memcpy(m->buf + m->size, data, n);
    m->size += n;
    return LTC_OK;
}

static void mw_abort(void *user)
{
    mem_writer *m = (mem_writer *)user;
    free(m->buf);
    *m->out_data = NULL;
    *m->out_size = 0;
    free(m);
}

static ltc_status mw_commit(void *user)
{
    mem_writer *m = (mem_writer *)user;
    if (m->failed) {
        mw_abort(user);
        return LTC_ERR_IO;
    }
    *m->out_data = m->buf;
    *m->out_size = m->size;
    free(m);
    return LTC_OK;
}

ltc_status ltc_memory_writer_open(ltc_writer *w, void **data, size_t *size, ltc_error *err)
{
    mem_writer *m;
    if (!w || !data || !size)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "memory writer: NULL argument");
    m = (mem_writer *)calloc(1, sizeof *m);
    if (!m)
        return ltc_error_set(err, LTC_ERR_NOMEM, "out of heap memory");
    m->out_data = data;
    m->out_size = size;
    *data = NULL;
    *size = 0;
    memset(w, 0, sizeof *w);
    w->version = LTC_PLUGIN_ABI_VERSION;
    w->user = m;
    w->name = "memory";
    w->write = mw_write;
    w->commit = mw_commit;
    w->abort = mw_abort;
    return LTC_OK;
}

void ltc_load_warn(const ltc_load_options *opt, const char *fmt, ...)
{
    char msg[LTC_ERROR_MESSAGE_MAX];
    va_list ap;
    if (!opt || !opt->warning || !fmt)
        return;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    opt->warning(opt->warning_user, msg);
}

ltc_status ltc_load_check_triangles(const ltc_load_options *opt, const char *name, const ltc_mesh *mesh,
                                    const char *why, ltc_error *err)
{
    if (!mesh)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "mesh check: NULL mesh");
    if (mesh->index_count > 0)
        return LTC_OK;
    if (opt && (opt->flags & LTC_LOAD_REQUIRE_TRIANGLES))
        return ltc_error_set(err, LTC_ERR_FORMAT, "%s: no triangles, the mesh is empty (%s)", name ? name : "mesh",
                             why ? why : "nothing to load");
    ltc_load_warn(opt, "%s: no triangles, the mesh is empty (%s)", name ? name : "mesh", why ? why : "nothing to load");
    return LTC_OK;
}

ltc_status ltc_load_file(const ltc_registry *reg, const char *path, const ltc_load_options *opt,
                         ltc_arena *arena, ltc_asset *out, ltc_error *err)
{
    return ltc_load_file_watched(reg, path, opt, NULL, arena, out, err);
}

ltc_status ltc_load_file_watched(const ltc_registry *reg, const char *path, const ltc_load_options *opt,
                                 const ltc_file_watch *watch, ltc_arena *arena, ltc_asset *out, ltc_error *err)
{
    ltc_io io;
    ltc_status s = open_path(path, watch, &io, err);
    if (s != LTC_OK)
        return s;
    s = ltc_registry_load_io(reg, &io, opt, arena, out, err);
    ltc_file_io_close(&io);
    return s;
}

ltc_status ltc_write_file(const ltc_registry *reg, const char *plugin_name, const ltc_asset *asset,
                          const ltc_write_options *opt, const char *path, ltc_error *err)
{
    const ltc_plugin *p;
    ltc_writer w;
    ltc_status s;
    if (!reg || !asset || !path)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "write: NULL argument");
    p = ltc_registry_writer(reg, asset->kind, plugin_name);
    if (!p)
        return ltc_error_set(err, LTC_ERR_UNSUPPORTED, "%s: no registered plugin writes this asset%s%s", path,
                             plugin_name ? " as " : "", plugin_name ? plugin_name : "");
    s = ltc_file_writer_open(path, &w, err);
    if (s != LTC_OK)
        return s;
    return p->write(p->user, asset, opt, &w, err);
}

ltc_status ltc_io_read_heap(const ltc_io *io, uint64_t max_bytes, void **data, size_t *size, ltc_error *err)
{
    uint64_t n = 0;
    size_t got = 0;
    unsigned char *p;
    const char *name;
    if (!io || !io->read || !io->size || !data || !size)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "read: NULL argument");
    name = io->name ? io->name : "input";
    if (io->size(io->user, &n) != LTC_OK)
        return ltc_error_set(err, LTC_ERR_IO, "%s: cannot query the size", name);
    if (n > max_bytes || n >= (uint64_t)SIZE_MAX)
        return ltc_error_set(err, LTC_ERR_LIMIT, "%s: %lu bytes exceed the file limit of %lu", name,
                             (unsigned long)n, (unsigned long)max_bytes);
    p = (unsigned char *)malloc((size_t)n + 1);
    if (!p)
        return ltc_error_set(err, LTC_ERR_NOMEM, "%s: out of heap memory for %lu bytes", name, (unsigned long)n);
    if (n && (io->read(io->user, 0, p, (size_t)n, &got) != LTC_OK || got != (size_t)n)) {
        free(p);
        return ltc_error_set(err, LTC_ERR_IO, "%s: read failed (%zu of %lu bytes)", name, got, (unsigned long)n);
    }
    p[n] = 0;
    *data = p;
    *size = (size_t)n;
    return LTC_OK;
}

ltc_status ltc_io_read_heap_opt(const ltc_io *io, const ltc_load_options *opt, void **data, size_t *size,
                                ltc_error *err)
{
    ltc_load_limits lim;
    ltc_load_limits_resolve(opt ? &opt->limits : NULL, &lim);
    return ltc_io_read_heap(io, lim.max_file_bytes, data, size, err);
}
