/* core/plugin.c -- the plugin registry (fixed size), memory I/O, load limits. */
#include <stdint.h>
#include <string.h>

#include "ltcir/plugin.h"

void ltc_load_limits_default(ltc_load_limits *l)
{
    l->max_file_bytes = (uint64_t)1 << 30;
    l->max_image_width = 16384;
    l->max_image_height = 16384;
    l->max_image_pixels = (uint64_t)64 << 20;
    l->max_vertices = 16u << 20;
    l->max_indices = 48u << 20;
    l->max_primitives = 65536;
    l->max_materials = 4096;
    l->max_textures = 256;
    l->max_frames = 4096;
    l->max_nodes = 65536;
}

void ltc_load_limits_resolve(const ltc_load_limits *in, ltc_load_limits *out)
{
    ltc_load_limits d;
    ltc_load_limits_default(&d);
    if (!in) {
        *out = d;
        return;
    }
#define LTC__PICK(f) out->f = in->f ? in->f : d.f
    LTC__PICK(max_file_bytes);
    LTC__PICK(max_image_width);
    LTC__PICK(max_image_height);
    LTC__PICK(max_image_pixels);
    LTC__PICK(max_vertices);
    LTC__PICK(max_indices);
    LTC__PICK(max_primitives);
    LTC__PICK(max_materials);
    LTC__PICK(max_textures);
    LTC__PICK(max_frames);
    LTC__PICK(max_nodes);
#undef LTC__PICK
}

/* ---- memory io ---- */
typedef struct mem_state {
    const unsigned char *data;
    void *pad;
    uint64_t size;
} mem_state;

static ltc_status mem_size(void *user, uint64_t *size)
{
    *size = ((const mem_state *)user)->size;
    return LTC_OK;
}

static ltc_status mem_read(void *user, uint64_t offset, void *dst, size_t n, size_t *got)
{
    const mem_state *m = (const mem_state *)user;
    uint64_t avail;
    *got = 0;
    if (offset >= m->size)
        return LTC_OK;
    avail = m->size - offset;
    if ((uint64_t)n > avail)
        n = (size_t)avail;
    if (n)
        memcpy(dst, m->data + offset, n);
    *got = n;
    return LTC_OK;
}

void ltc_io_memory(ltc_io *io, const void *data, size_t size, void *state_storage)
{
    mem_state *m = (mem_state *)state_storage;
    m->data = (const unsigned char *)data;
    m->pad = NULL;
    m->size = data ? (uint64_t)size : 0;
    memset(io, 0, sizeof *io);
    io->version = LTC_PLUGIN_ABI_VERSION;
    io->user = m;
    io->name = "memory";
    io->size = mem_size;
    io->read = mem_read;
}

ltc_status ltc_io_read_all(const ltc_io *io, ltc_arena *arena, uint64_t max_bytes, void **data, size_t *size,
                           ltc_error *err)
{
    uint64_t n = 0;
    size_t got = 0;
    void *p = NULL;
    ltc_status s;
    const char *name;
    if (!io || !io->read || !io->size || !arena || !data || !size)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "read_all: NULL argument");
    name = io->name ? io->name : "input";
    s = io->size(io->user, &n);
    if (s != LTC_OK)
        return ltc_error_set(err, s, "%s: cannot query the size", name);
    if (n > max_bytes || n > (uint64_t)SIZE_MAX)
        return ltc_error_set(err, LTC_ERR_LIMIT, "%s: %lu bytes exceed the limit of %lu", name,
                             (unsigned long)n, (unsigned long)max_bytes);
    s = ltc_arena_alloc_array(arena, (size_t)n + 1u, 1, 0, &p); /* +1: a NUL after text files */
    if (s != LTC_OK)
        return ltc_error_set(err, s, "%s: %lu bytes do not fit the arena", name, (unsigned long)n);
    if (n) {
        s = io->read(io->user, 0, p, (size_t)n, &got);
        if (s != LTC_OK)
            return ltc_error_set(err, s, "%s: read failed", name);
        if (got != (size_t)n)
            return ltc_error_set(err, LTC_ERR_IO, "%s: short read (%zu of %lu bytes)", name, got,
                                 (unsigned long)n);
    }
    ((unsigned char *)p)[n] = 0;
    *data = p;
    *size = (size_t)n;
    return LTC_OK;
}

/* ---- registry ---- */
void ltc_registry_init(ltc_registry *reg)
{
    if (reg)
        memset(reg, 0, sizeof *reg);
}

ltc_status ltc_registry_add(ltc_registry *reg, const ltc_plugin *plugin, ltc_error *err)
{
    uint32_t i;
    if (!reg || !plugin)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "registry: NULL registry or plugin");
    if (plugin->version != LTC_PLUGIN_ABI_VERSION)
        return ltc_error_set(err, LTC_ERR_VERSION, "registry: plugin ABI version %lu, this build knows %lu",
                             (unsigned long)plugin->version, (unsigned long)LTC_PLUGIN_ABI_VERSION);
    if (!plugin->name || !plugin->name[0] || !plugin->probe)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "registry: plugin without a name or probe function");
    for (i = 0; i < reg->count; i++)
        if (strcmp(reg->plugins[i]->name, plugin->name) == 0)
            return ltc_error_set(err, LTC_ERR_INVALID_ARG, "registry: plugin '%s' already registered",
                                 plugin->name);
    if (reg->count >= LTC_REGISTRY_MAX)
        return ltc_error_set(err, LTC_ERR_LIMIT, "registry: full (%u plugins)", LTC_REGISTRY_MAX);
    reg->plugins[reg->count++] = plugin;
    return LTC_OK;
}

const ltc_plugin *ltc_registry_find(const ltc_registry *reg, const char *name)
{
    uint32_t i;
    if (!reg || !name)
        return NULL;
    for (i = 0; i < reg->count; i++)
        if (strcmp(reg->plugins[i]->name, name) == 0)
            return reg->plugins[i];
    return NULL;
}

const ltc_plugin *ltc_registry_probe(const ltc_registry *reg, const void *head, size_t n, const char *hint,
                                     uint32_t kinds)
{
    uint32_t i;
    int best = 0;
    const ltc_plugin *found = NULL;
    if (!reg || (!head && n))
        return NULL;
    for (i = 0; i < reg->count; i++) {
        const ltc_plugin *p = reg->plugins[i];
        int score;
        if (kinds && !(p->kinds & kinds))
            continue;
        score = p->probe(p->user, head, n, hint);
        if (score > best) {
            best = score;
            found = p;
        }
    }
    return found;
}

const ltc_plugin *ltc_registry_writer(const ltc_registry *reg, uint32_t kind, const char *name)
{
    uint32_t i;
    if (!reg)
        return NULL;
    for (i = 0; i < reg->count; i++) {
        const ltc_plugin *p = reg->plugins[i];
        if (!p->write || !(p->write_kinds & kind))
            continue;
        if (!name || strcmp(p->name, name) == 0)
            return p;
    }
    return NULL;
}

ltc_status ltc_registry_load_memory(const ltc_registry *reg, const void *data, size_t size, const char *hint,
                                    const ltc_load_options *opt, ltc_arena *arena, ltc_asset *out,
                                    ltc_error *err)
{
    const ltc_plugin *p;
    if (!reg || (!data && size) || !arena || !out)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "load: NULL argument");
    p = ltc_registry_probe(reg, data, size, hint, 0);
    if (!p)
        return ltc_error_set(err, LTC_ERR_UNSUPPORTED, "%s: no registered plugin recognises the data",
                             hint ? hint : "input");
    if (!p->load_memory)
        return ltc_error_set(err, LTC_ERR_UNSUPPORTED, "%s: plugin '%s' cannot load from memory",
                             hint ? hint : "input", p->name);
    return p->load_memory(p->user, data, size, opt, arena, out, err);
}

ltc_status ltc_registry_load_io(const ltc_registry *reg, const ltc_io *io, const ltc_load_options *opt,
                                ltc_arena *arena, ltc_asset *out, ltc_error *err)
{
    unsigned char head[64];
    size_t got = 0;
    const ltc_plugin *p;
    ltc_status s;
    const char *name;
    if (!reg || !io || !io->read || !arena || !out)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "load: NULL argument");
    if (io->version != LTC_PLUGIN_ABI_VERSION)
        return ltc_error_set(err, LTC_ERR_VERSION, "load: io version %lu, this build knows %lu",
                             (unsigned long)io->version, (unsigned long)LTC_PLUGIN_ABI_VERSION);
    name = io->name ? io->name : "input";
    s = io->read(io->user, 0, head, sizeof head, &got);
    if (s != LTC_OK)
        return ltc_error_set(err, s, "%s: cannot read", name);
    p = ltc_registry_probe(reg, head, got, io->name, 0);
    if (!p)
        return ltc_error_set(err, LTC_ERR_UNSUPPORTED, "%s: not a format any registered plugin reads", name);
    if (!p->load_io)
        return ltc_error_set(err, LTC_ERR_UNSUPPORTED, "%s: plugin '%s' cannot load through I/O callbacks",
                             name, p->name);
    return p->load_io(p->user, io, opt, arena, out, err);
}
