/* A hash map from the user's ids (node and element numbers, positive longs)
 * to indices, for meshes with millions of entities. */
#ifndef FLEXCMS_IDMAP_H
#define FLEXCMS_IDMAP_H

#include <stddef.h>

#include "flexcms/base.h"

typedef struct fx_idmap fx_idmap;

FX_NODISCARD fx_code fx_idmap_create(fx_idmap **out, size_t expected, fx_ctx *ctx);
/* Inserts id -> value; returns FX_EINVAL (without a message) if id is
 * already present, leaving the old value, so callers report duplicates in
 * their own words. */
FX_NODISCARD fx_code fx_idmap_put(fx_idmap *map, long id, long value, fx_ctx *ctx);
/* The value stored for id, or -1. */
long fx_idmap_get(const fx_idmap *map, long id);
void fx_idmap_destroy(fx_idmap **map);

/* Grows a dynamic array *p of *cap elements of elsize bytes to hold at
 * least need elements (doubling). */
FX_NODISCARD fx_code fx_grow(void **p, size_t *cap, size_t need, size_t elsize,
                             fx_ctx *ctx);

#endif
