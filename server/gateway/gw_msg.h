/* gw_msg.h — an encoded outgoing WebSocket text message, reference counted so
 * one state encoding can sit in the queues of many subscribers (fan-out).
 * Service thread only: the count is a plain int. */
#ifndef FS_GW_MSG_H
#define FS_GW_MSG_H

#include <stddef.h>
#include <jansson.h>

typedef struct gw_msg {
    int refs;
    int binary;          /* sent as a binary frame (else text) */
    size_t len;          /* payload bytes, after the LWS_PRE headroom */
    unsigned char buf[]; /* GW_MSG_PRE bytes of headroom, then the payload */
} gw_msg;

/* Headroom libwebsockets needs before a payload (LWS_PRE, checked in gw_msg.c). */
#define GW_MSG_PRE 16

/* Compact JSON encoding of j (reals with 10 significant digits), refs = 1.
 * NULL on out of memory. */
gw_msg *gw_msg_from_json(const json_t *j);
static inline unsigned char *gw_msg_payload(gw_msg *m)
{
    return m->buf + GW_MSG_PRE;
}
static inline gw_msg *gw_msg_ref(gw_msg *m)
{
    m->refs++;
    return m;
}
void gw_msg_unref(gw_msg *m); /* NULL ok */

#endif
