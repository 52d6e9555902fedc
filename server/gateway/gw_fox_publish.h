/* gw_fox_publish.h — commands over the Foxglove WebSocket protocol's
 * client publishing (capability clientPublish, docs/protocol.md): a client
 * advertises a channel on an instance's command topic
 * `/fieldsim/<id>/command` (encoding json), which takes the instance's
 * control lease as fieldsim.v1's take_control does (operator role and up,
 * never by force), and sends Client Message Data frames whose JSON payload
 * `{"fields": {...}, "events": [...]}` is applied like a fieldsim.v1
 * command (latest wins, fields by name). Unadvertising, or closing the
 * connection, releases the lease (the instance holds still). Anything
 * refused or malformed is answered with a status message and changes
 * nothing. Service thread only. */
#ifndef FS_GW_FOX_PUBLISH_H
#define FS_GW_FOX_PUBLISH_H

#include <stddef.h>
#include <stdint.h>
#include <jansson.h>

struct gw_conn;
typedef struct gw_fox_clients gw_fox_clients;

/* The client's advertise / unadvertise op (msg is the whole message). */
void gw_fox_client_advertise(struct gw_conn *c, gw_fox_clients **cl, const json_t *msg);
void gw_fox_client_unadvertise(struct gw_conn *c, gw_fox_clients **cl, const json_t *msg);
/* A Client Message Data frame (opcode 0x01, channel id, payload), whole. */
void gw_fox_client_data(struct gw_conn *c, gw_fox_clients *cl, const unsigned char *data,
                        size_t len);
/* Free the client channels (at close; the session's leases go with it). */
void gw_fox_clients_free(gw_fox_clients *cl);

/* Implemented in gw_foxglove.c: a status message (level 0 info, 1 warning,
 * 2 error). */
void gw_fox_status(struct gw_conn *c, int level, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

#endif
