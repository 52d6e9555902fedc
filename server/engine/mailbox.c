/* mailbox.c — triple-buffer latest-wins mailbox (see mailbox.h). */
#include "mailbox.h"

#include <string.h>

#define FS_MAILBOX_FRESH 4u
#define SLOT_HEADER      ((sizeof(fs_mailbox_slot) + 15u) & ~(size_t)15u)

static size_t slot_stride(size_t size)
{
    return (SLOT_HEADER + size + 15u) & ~(size_t)15u;
}

static fs_mailbox_slot *slot(const fs_mailbox *m, unsigned i)
{
    return (fs_mailbox_slot *)(m->slots + (size_t)i * m->stride);
}

size_t fs_mailbox_bytes(size_t size)
{
    return 3u * slot_stride(size);
}

void fs_mailbox_init(fs_mailbox *m, void *memory, size_t size, const void *initial)
{
    m->slots = memory;
    m->size = size;
    m->stride = slot_stride(size);
    for (unsigned i = 0; i < 3; i++) {
        fs_mailbox_slot *s = slot(m, i);
        s->seq = 0;
        s->client = 0;
        memcpy((unsigned char *)s + SLOT_HEADER, initial, size);
    }
    m->front = 0;
    atomic_init(&m->middle, 1u); /* not fresh: nothing posted yet */
    m->back = 2;
}

void fs_mailbox_post(fs_mailbox *m, uint64_t seq, uint64_t client, const void *command)
{
    fs_mailbox_slot *s = slot(m, m->back);
    s->seq = seq;
    s->client = client;
    memcpy((unsigned char *)s + SLOT_HEADER, command, m->size);
    /* Release our writes with the slot; acquire the slot we get back (the
     * consumer's old front, whose reads must be finished before we write). */
    unsigned old =
        atomic_exchange_explicit(&m->middle, m->back | FS_MAILBOX_FRESH, memory_order_acq_rel);
    m->back = old & 3u;
}

int fs_mailbox_fresh(const fs_mailbox *m)
{
    return (atomic_load_explicit(&m->middle, memory_order_relaxed) & FS_MAILBOX_FRESH) != 0;
}

int fs_mailbox_take(fs_mailbox *m)
{
    if (!(atomic_load_explicit(&m->middle, memory_order_relaxed) & FS_MAILBOX_FRESH))
        return 0;
    unsigned old = atomic_exchange_explicit(&m->middle, m->front, memory_order_acq_rel);
    m->front = old & 3u;
    return 1;
}

const void *fs_mailbox_front(const fs_mailbox *m, uint64_t *seq, uint64_t *client)
{
    const fs_mailbox_slot *s = slot(m, m->front);
    if (seq)
        *seq = s->seq;
    if (client)
        *client = s->client;
    return (const unsigned char *)s + SLOT_HEADER;
}

void *fs_mailbox_front_mut(fs_mailbox *m)
{
    return (unsigned char *)slot(m, m->front) + SLOT_HEADER;
}
