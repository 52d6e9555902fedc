/* mailbox.h — a latest-wins command mailbox: a triple buffer.
 *
 * One consumer (the worker stepping the instance) and producers that the
 * caller serializes among themselves (engine.c holds the instance's producer
 * mutex). The consumer never waits and never sees a half-written command:
 * the producer fills its private back slot, then atomically swaps it with the
 * shared middle slot (marking it fresh); the consumer swaps its front slot
 * with the middle one only when it is fresh. Every slot carries the command's
 * sequence number and client id with it. Memory is owned by the caller
 * (fs_mailbox_bytes tells how much) so an instance is one allocation.
 */
#ifndef FS_ENGINE_MAILBOX_H
#define FS_ENGINE_MAILBOX_H

#include <stdatomic.h>
#include <stddef.h>
#include <stdint.h>

typedef struct fs_mailbox_slot {
    uint64_t seq;
    uint64_t client;
    /* followed by the command bytes (aligned to 16) */
} fs_mailbox_slot;

typedef struct fs_mailbox {
    unsigned char *slots; /* 3 slots of `stride` bytes */
    size_t size;          /* command bytes */
    size_t stride;
    atomic_uint middle; /* slot index | FS_MAILBOX_FRESH */
    unsigned back;      /* producer side (under the producers' lock) */
    unsigned front;     /* consumer side (worker only) */
} fs_mailbox;

/* Bytes of slot memory for a command of `size` bytes. */
size_t fs_mailbox_bytes(size_t size);
/* Set up over `memory` (fs_mailbox_bytes(size) bytes, 16-byte aligned); every
 * slot starts as `initial` with seq 0 and client 0. */
void fs_mailbox_init(fs_mailbox *m, void *memory, size_t size, const void *initial);
/* Producer: publish a command (copied). Producers must be serialized. */
void fs_mailbox_post(fs_mailbox *m, uint64_t seq, uint64_t client, const void *command);
/* Consumer: take the newest command if one arrived since the last take.
 * Returns 1 when the front slot changed. Wait-free. */
int fs_mailbox_take(fs_mailbox *m);
/* Consumer: whether a command arrived since the last take (what
 * fs_mailbox_take would take now). Wait-free. */
int fs_mailbox_fresh(const fs_mailbox *m);
/* Consumer: the command in effect (front slot) and its seq / client. */
const void *fs_mailbox_front(const fs_mailbox *m, uint64_t *seq, uint64_t *client);
/* Consumer: the front slot's command bytes, to replace the command in effect
 * in place (the hold); producers never touch the front slot. */
void *fs_mailbox_front_mut(fs_mailbox *m);

#endif
