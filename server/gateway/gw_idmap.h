/* gw_idmap.h — a fixed-capacity open-addressing map from a nonzero 64-bit
 * instance id to a pointer, for the backends' state listeners (looked up on
 * every publication, so no allocation and no scan). Not thread-safe: the
 * owner guards it with its own mutex. */
#ifndef FS_GW_IDMAP_H
#define FS_GW_IDMAP_H

#include <stdint.h>

#define GW_IDMAP_CAP 8192u /* power of two; at most half of it in use */

typedef struct gw_idmap_slot {
    uint64_t id; /* 0 empty, UINT64_MAX deleted */
    void *value;
} gw_idmap_slot;

typedef struct gw_idmap {
    gw_idmap_slot slot[GW_IDMAP_CAP];
    unsigned used, tombs;
} gw_idmap;

void *gw_idmap_get(const gw_idmap *m, uint64_t id);
/* Insert or replace. Returns 0, or -1 when full (GW_IDMAP_CAP / 2 entries). */
int gw_idmap_put(gw_idmap *m, uint64_t id, void *value);
void gw_idmap_del(gw_idmap *m, uint64_t id);

#endif
