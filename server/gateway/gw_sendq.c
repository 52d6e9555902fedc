/* gw_sendq.c — bounded FIFO of shared messages. */
#include "gw_sendq.h"

#include <stdlib.h>

void gw_sendq_init(gw_sendq *q, size_t limit_bytes)
{
    q->head = q->tail = NULL;
    q->bytes = q->count = 0;
    q->limit_bytes = limit_bytes;
}

int gw_sendq_push(gw_sendq *q, gw_msg *m)
{
    /* One message always fits (a large directory listing must get through);
     * it is a backlog beyond the bound that marks a client that does not read. */
    if (q->count && q->bytes + m->len > q->limit_bytes)
        return -1;
    gw_qnode *n = malloc(sizeof *n);
    if (!n)
        return -1;
    n->msg = gw_msg_ref(m);
    n->next = NULL;
    if (q->tail)
        q->tail->next = n;
    else
        q->head = n;
    q->tail = n;
    q->bytes += m->len;
    q->count++;
    return 0;
}

gw_msg *gw_sendq_pop(gw_sendq *q)
{
    gw_qnode *n = q->head;
    if (!n)
        return NULL;
    q->head = n->next;
    if (!q->head)
        q->tail = NULL;
    gw_msg *m = n->msg;
    q->bytes -= m->len;
    q->count--;
    free(n);
    return m;
}

void gw_sendq_clear(gw_sendq *q)
{
    gw_msg *m;
    while ((m = gw_sendq_pop(q)))
        gw_msg_unref(m);
}
