/* ltcir/plugin_file.h -- files for the plugins (library ltcir::plugin_common): an ltc_io over a POSIX file
 * whose `open` serves names relative to the file's folder and refuses escapes, an atomic file writer
 * (temporary file in the destination folder, fsync, rename), and path-safety helpers. These use the heap
 * and the OS; core does not. */
#ifndef LTCIR_PLUGIN_FILE_H
#define LTCIR_PLUGIN_FILE_H

#include <stddef.h>
#include <stdint.h>
#include "ltcir/plugin.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Open `path` for reading. On success *io is usable until ltc_file_io_close(io). External names given to
 * io->open are resolved relative to the folder of `path` (see ltc_path_is_contained). Only regular files
 * are opened, `path` and every external name alike: a FIFO, directory, device or socket is refused with
 * LTC_ERR_IO ("...: not a regular file (a FIFO)") without waiting (the open does not block). */
ltc_status ltc_file_io_open(const char *path, ltc_io *io, ltc_error *err);
void ltc_file_io_close(ltc_io *io);

/* Who wants to know which files a load reads (ltcir's tools: no output may replace an input). `opened` is called
 * for every regular file an io opens, the first and every external one (glTF buffers and images, dataset frames),
 * with the path it was opened by and the device and inode of the open descriptor. The watch must outlive the io. */
typedef struct ltc_file_watch {
    void (*opened)(void *user, const char *path, uint64_t dev, uint64_t ino);
    void *user;
} ltc_file_watch;
/* ltc_file_io_open telling `watch` (NULL: nobody) of each file opened through the io. */
ltc_status ltc_file_io_open_watched(const char *path, const ltc_file_watch *watch, ltc_io *io, ltc_error *err);

/* 1 if the relative name `rel` stays inside its base folder: not empty, not absolute, no NUL/backslash
 * tricks, and no ".." component that climbs above the base at any point ("a/../b" is fine, "../x",
 * "a/../../x" are not). 0 otherwise. */
int ltc_path_is_contained(const char *rel);

/* Create an atomic writer for `path`: bytes go to a temporary file beside it (same folder, so rename is
 * atomic), named ".NAME.tmp.PID.XXXXXX" (NAME the target's file name, PID this process, XXXXXX mkstemp's);
 * commit fsyncs and renames it over `path` (a symbolic link there is replaced, not followed); abort (or a
 * failed write) deletes it. The state is freed by commit or abort. A process killed while writing leaves the
 * temporary file behind: ltc_file_temp_parse recognises it and its PID. */
ltc_status ltc_file_writer_open(const char *path, ltc_writer *w, ltc_error *err);
/* The writer's temporary-file template for `path` into buf: "DIR/.NAME.tmp.PID.XXXXXX". 1 on success, 0 when
 * it does not fit or `path` names no file. */
int ltc_file_temp_path(const char *path, char *buf, size_t n);
/* 1 if the directory entry `name` (no '/') has the form of the writer's temporary files, ".NAME.tmp.PID.SIX"
 * (SIX: six letters or digits), with *pid its PID and *target_len the length of NAME (either may be NULL);
 * 0 otherwise. */
int ltc_file_temp_parse(const char *name, unsigned long *pid, size_t *target_len);

/* What a plugin's writer calls instead of w->write / w->commit: the same, and on failure `err` names the
 * target (w->name) once with the reason. For a file writer that is the call that failed and its errno text,
 * e.g. "out/demo.exr: cannot write the file (rename into place: Is a directory)"; for another writer, the
 * errno its callback left, else the status. ltc_writer_commit never reads w->name after the commit (the file
 * writer's commit frees it). After a failed ltc_writer_write the caller still calls w->abort. */
ltc_status ltc_writer_write(const ltc_writer *w, const void *data, size_t n, ltc_error *err);
ltc_status ltc_writer_commit(const ltc_writer *w, ltc_error *err);

/* A writer into a growing heap buffer (for tests and in-memory round trips): after commit, *data / *size
 * hold the bytes (free() them); after abort they are NULL / 0. */
ltc_status ltc_memory_writer_open(ltc_writer *w, void **data, size_t *size, ltc_error *err);

/* Read all of `io` into a malloc'd buffer (free() it) with a NUL after the last byte; LTC_ERR_LIMIT above
 * max_bytes. */
ltc_status ltc_io_read_heap(const ltc_io *io, uint64_t max_bytes, void **data, size_t *size, ltc_error *err);
/* The same with the file-size limit of `opt` (NULL: the default limits): what a load_io that decodes from
 * memory reads first. */
ltc_status ltc_io_read_heap_opt(const ltc_io *io, const ltc_load_options *opt, void **data, size_t *size,
                                ltc_error *err);

/* Warnings (ltcir/plugin.h): format one line and pass it to opt->warning (nothing when opt or the callback
 * is NULL). */
void ltc_load_warn(const ltc_load_options *opt, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
/* What a mesh loader does last with a mesh that has no triangles (nothing for one that has): warn
 * "NAME: no triangles, the mesh is empty (WHY)" and return LTC_OK, or under LTC_LOAD_REQUIRE_TRIANGLES fail
 * with LTC_ERR_FORMAT and that text. */
ltc_status ltc_load_check_triangles(const ltc_load_options *opt, const char *name, const ltc_mesh *mesh,
                                    const char *why, ltc_error *err);

/* Open `path` and load it with the registry (probing by content and file name). */
ltc_status ltc_load_file(const ltc_registry *reg, const char *path, const ltc_load_options *opt,
                         ltc_arena *arena, ltc_asset *out, ltc_error *err);
/* The same, telling `watch` (NULL: nobody) of every file the load opens. */
ltc_status ltc_load_file_watched(const ltc_registry *reg, const char *path, const ltc_load_options *opt,
                                 const ltc_file_watch *watch, ltc_arena *arena, ltc_asset *out, ltc_error *err);

/* Write `asset` to `path` atomically with the named plugin (or the first that writes its kind). */
ltc_status ltc_write_file(const ltc_registry *reg, const char *plugin_name, const ltc_asset *asset,
                          const ltc_write_options *opt, const char *path, ltc_error *err);

#ifdef __cplusplus
}
#endif
#endif
