/* holdlog.c — see holdlog.h. Events arrive on engine workers and control
 * threads, so the per-instance "holds seen" counters are atomics; one line
 * is written by whichever thread first sees a count grow. */
#include "holdlog.h"

#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>

typedef struct seen {
    atomic_uint_least64_t key; /* id << 32 | holds logged, 0 = empty */
} seen;

struct fs_holdlog {
    fs_engine *e;
    int handle;
    unsigned cap;
    seen *slots;
};

static void on_event(void *user, fs_lifecycle_event ev, const fs_instance_info *info)
{
    fs_holdlog *h = user;
    if (ev != FS_EVENT_CHANGED || info->hold_reason == FS_HOLD_NONE || info->holds == 0)
        return;
    /* Ids are unique per slot of the registry, so (id - 1) % cap never
     * collides between two live instances. */
    seen *s = &h->slots[(info->id - 1) % h->cap];
    uint64_t want = (uint64_t)info->id << 32 | (info->holds & 0xFFFFFFFFu);
    uint64_t old = atomic_load(&s->key);
    do {
        if (old >> 32 == info->id && (old & 0xFFFFFFFFu) >= (info->holds & 0xFFFFFFFFu))
            return; /* this hold is logged already */
    } while (!atomic_compare_exchange_weak(&s->key, &old, want));
    fprintf(stderr, "fieldsimd: instance %u (%s) held: %s at t = %.3f s\n", info->id,
            info->model->name, fs_hold_reason_name(info->hold_reason), info->held_since);
}

fs_holdlog *fs_holdlog_start(fs_engine *e, unsigned capacity)
{
    fs_holdlog *h = calloc(1, sizeof *h);
    if (!h)
        return NULL;
    h->e = e;
    h->cap = capacity ? capacity : 4096;
    h->slots = calloc(h->cap, sizeof *h->slots);
    fs_listener l = {.on_event = on_event, .user = h};
    if (!h->slots || (h->handle = fs_engine_add_listener(e, &l)) < 0) {
        free(h->slots);
        free(h);
        return NULL;
    }
    return h;
}

void fs_holdlog_stop(fs_holdlog *h)
{
    if (!h)
        return;
    fs_engine_remove_listener(h->e, h->handle);
    free(h->slots);
    free(h);
}
