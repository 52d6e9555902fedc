/* params.c — one immutable params copy per distinct (model, params bytes),
 * shared by the instances created with it.
 *
 * Why: a step reads its params (masses, geometry, valve and controller
 * tables: 20 kB for the forwarder, 5 kB for the shovel). With a private copy
 * per instance, 1000 instances on a worker are 13 MB of params walked every
 * millisecond: far beyond a core's L2, so each step starts with its params
 * out of cache. Instances created from the same variant have byte-identical
 * params; one shared copy stays hot. Params are const for every model entry
 * (model.h) and the engine never writes them after create, so sharing
 * changes no result.
 *
 * The list is searched linearly under params_mu at create (a hash refuses
 * most non-matches without a memcmp); the number of distinct blocks is the
 * number of distinct variants in use, not the number of instances.
 */
#include "engine_internal.h"

#include <stdlib.h>
#include <string.h>

#define ALIGN64(n) (((n) + 63u) & ~(size_t)63u)

static uint64_t fnv1a(const void *p, size_t n)
{
    const unsigned char *b = p;
    uint64_t h = 1469598103934665603ull;
    for (size_t i = 0; i < n; i++) {
        h ^= b[i];
        h *= 1099511628211ull;
    }
    return h;
}

fs_params_block *fs_params_acquire(struct fs_engine *e, const fs_model *m, const void *params)
{
    size_t size = m->params_size;
    uint64_t h = fnv1a(params, size);
    pthread_mutex_lock(&e->params_mu);
    if (!e->cfg.private_params) {
        for (fs_params_block *b = e->params_list; b; b = b->next) {
            if (b->model == m && b->hash == h && memcmp(b->data, params, size) == 0) {
                atomic_fetch_add_explicit(&b->sharers, 1, memory_order_relaxed);
                pthread_mutex_unlock(&e->params_mu);
                return b;
            }
        }
    }
    size_t head = ALIGN64(sizeof(fs_params_block));
    size_t total = head + ALIGN64(size ? size : 1);
    unsigned char *mem = aligned_alloc(64, total);
    fs_params_block *b = (fs_params_block *)mem;
    if (b) {
        memset(b, 0, head);
        b->model = m;
        b->hash = h;
        b->serial = e->params_serial++;
        b->bytes = total;
        b->data = mem + head;
        memcpy(b->data, params, size);
        atomic_init(&b->sharers, 1u);
        b->next = e->params_list;
        e->params_list = b;
    }
    pthread_mutex_unlock(&e->params_mu);
    return b;
}

void fs_params_release(struct fs_engine *e, fs_params_block *b)
{
    if (!b)
        return;
    pthread_mutex_lock(&e->params_mu);
    if (atomic_fetch_sub_explicit(&b->sharers, 1, memory_order_relaxed) == 1) {
        for (fs_params_block **p = &e->params_list; *p; p = &(*p)->next) {
            if (*p == b) {
                *p = b->next;
                break;
            }
        }
        free(b);
    }
    pthread_mutex_unlock(&e->params_mu);
}
