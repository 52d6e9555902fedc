/* gw_idmap.c — linear probing with tombstones, rebuilt in place when the
 * tombstones pile up. */
#include "gw_idmap.h"

#include <stdlib.h>
#include <string.h>

#define TOMB UINT64_MAX

static unsigned hash(uint64_t id)
{
    id ^= id >> 33;
    id *= 0xff51afd7ed558ccdull;
    id ^= id >> 33;
    return (unsigned)id & (GW_IDMAP_CAP - 1);
}

void *gw_idmap_get(const gw_idmap *m, uint64_t id)
{
    for (unsigned i = hash(id), k = 0; k < GW_IDMAP_CAP; k++, i = (i + 1) & (GW_IDMAP_CAP - 1)) {
        if (m->slot[i].id == id)
            return m->slot[i].value;
        if (m->slot[i].id == 0)
            return NULL;
    }
    return NULL;
}

static void rebuild(gw_idmap *m)
{
    gw_idmap_slot *old = malloc(sizeof m->slot);
    if (!old)
        return;
    memcpy(old, m->slot, sizeof m->slot);
    memset(m->slot, 0, sizeof m->slot);
    m->used = m->tombs = 0;
    for (unsigned i = 0; i < GW_IDMAP_CAP; i++)
        if (old[i].id != 0 && old[i].id != TOMB)
            gw_idmap_put(m, old[i].id, old[i].value);
    free(old);
}

int gw_idmap_put(gw_idmap *m, uint64_t id, void *value)
{
    if (id == 0 || id == TOMB)
        return -1;
    if (m->used + m->tombs >= GW_IDMAP_CAP * 3 / 4)
        rebuild(m);
    unsigned i = hash(id), free_slot = GW_IDMAP_CAP;
    for (unsigned k = 0; k < GW_IDMAP_CAP; k++, i = (i + 1) & (GW_IDMAP_CAP - 1)) {
        if (m->slot[i].id == id) {
            m->slot[i].value = value;
            return 0;
        }
        if (m->slot[i].id == TOMB && free_slot == GW_IDMAP_CAP)
            free_slot = i;
        if (m->slot[i].id == 0) {
            if (free_slot == GW_IDMAP_CAP)
                free_slot = i;
            break;
        }
    }
    if (free_slot == GW_IDMAP_CAP || m->used >= GW_IDMAP_CAP / 2)
        return -1;
    if (m->slot[free_slot].id == TOMB)
        m->tombs--;
    m->slot[free_slot].id = id;
    m->slot[free_slot].value = value;
    m->used++;
    return 0;
}

void gw_idmap_del(gw_idmap *m, uint64_t id)
{
    for (unsigned i = hash(id), k = 0; k < GW_IDMAP_CAP; k++, i = (i + 1) & (GW_IDMAP_CAP - 1)) {
        if (m->slot[i].id == id) {
            m->slot[i].id = TOMB;
            m->slot[i].value = NULL;
            m->used--;
            m->tombs++;
            return;
        }
        if (m->slot[i].id == 0)
            return;
    }
}
