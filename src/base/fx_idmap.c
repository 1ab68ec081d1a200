/* Open-addressing hash map from ids to indices, and array growth. */
#include <stdint.h>
#include <stdlib.h>

#include "flexcms/idmap.h"

struct fx_idmap {
    long *keys;          /* 0 marks an empty slot: ids are never 0 here */
    long *vals;
    size_t cap;          /* a power of two */
    size_t count;
};

static size_t slot_of(long id, size_t cap)
{
    uint64_t h = (uint64_t)id * 0x9E3779B97F4A7C15ULL;   /* Fibonacci hashing */
    return (size_t)(h ^ (h >> 29)) & (cap - 1);
}

fx_code fx_idmap_create(fx_idmap **out, size_t expected, fx_ctx *ctx)
{
    fx_idmap *m = fx_calloc(ctx, 1, sizeof *m);
    if (!m) return fx_ctx_code(ctx);
    size_t cap = 16;
    while (cap < 2 * expected) cap *= 2;
    m->keys = fx_calloc(ctx, cap, sizeof *m->keys);
    m->vals = fx_malloc(ctx, cap, sizeof *m->vals);
    if (!m->keys || !m->vals) {
        fx_idmap_destroy(&m);
        return fx_ctx_code(ctx);
    }
    m->cap = cap;
    *out = m;
    return FX_OK;
}

static fx_code rehash(fx_idmap *m, fx_ctx *ctx)
{
    size_t cap = 2 * m->cap;
    long *keys = fx_calloc(ctx, cap, sizeof *keys);
    long *vals = fx_malloc(ctx, cap, sizeof *vals);
    if (!keys || !vals) {
        free(keys);
        free(vals);
        return fx_ctx_code(ctx);
    }
    for (size_t s = 0; s < m->cap; s++) {
        if (!m->keys[s]) continue;
        size_t t = slot_of(m->keys[s], cap);
        while (keys[t]) t = (t + 1) & (cap - 1);
        keys[t] = m->keys[s];
        vals[t] = m->vals[s];
    }
    free(m->keys);
    free(m->vals);
    m->keys = keys;
    m->vals = vals;
    m->cap = cap;
    return FX_OK;
}

fx_code fx_idmap_put(fx_idmap *m, long id, long value, fx_ctx *ctx)
{
    if (id == 0) return FX_FAIL(ctx, FX_EINVAL, "id 0 is reserved");
    if (2 * (m->count + 1) > m->cap) {
        fx_code rc = rehash(m, ctx);
        if (rc) return rc;
    }
    size_t s = slot_of(id, m->cap);
    while (m->keys[s]) {
        if (m->keys[s] == id) return FX_EINVAL;
        s = (s + 1) & (m->cap - 1);
    }
    m->keys[s] = id;
    m->vals[s] = value;
    m->count++;
    return FX_OK;
}

long fx_idmap_get(const fx_idmap *m, long id)
{
    if (id == 0) return -1;
    size_t s = slot_of(id, m->cap);
    while (m->keys[s]) {
        if (m->keys[s] == id) return m->vals[s];
        s = (s + 1) & (m->cap - 1);
    }
    return -1;
}

void fx_idmap_destroy(fx_idmap **pm)
{
    if (!pm || !*pm) return;
    free((*pm)->keys);
    free((*pm)->vals);
    free(*pm);
    *pm = NULL;
}

fx_code fx_grow(void **p, size_t *cap, size_t need, size_t elsize, fx_ctx *ctx)
{
    if (need <= *cap) return FX_OK;
    size_t c = *cap ? *cap : 8;
    while (c < need) c *= 2;
    void *q = fx_realloc(ctx, *p, c, elsize);
    if (!q) return fx_ctx_code(ctx);
    *p = q;
    *cap = c;
    return FX_OK;
}
