/* gw_sendq.h — a client's FIFO of replies, errors and events. These are never
 * dropped; instead the queue has a byte bound, and a client that lets it
 * overflow (sends requests but never reads) is closed. State messages do not
 * go here: they live in per-subscription latest-wins slots (gw_session.h).
 * Service thread only. */
#ifndef FS_GW_SENDQ_H
#define FS_GW_SENDQ_H

#include <stddef.h>

#include "gw_msg.h"

typedef struct gw_qnode {
    gw_msg *msg;
    struct gw_qnode *next;
} gw_qnode;

typedef struct gw_sendq {
    gw_qnode *head, *tail;
    size_t bytes, count;
    size_t limit_bytes;
} gw_sendq;

void gw_sendq_init(gw_sendq *q, size_t limit_bytes);
/* Append (takes a new reference). Returns 0, or -1 when the queue is not
 * empty and the bound would be exceeded, or memory is out: the caller closes
 * the client. */
int gw_sendq_push(gw_sendq *q, gw_msg *m);
/* Remove the head; the caller owns the returned reference. NULL if empty. */
gw_msg *gw_sendq_pop(gw_sendq *q);
void gw_sendq_clear(gw_sendq *q);

#endif
