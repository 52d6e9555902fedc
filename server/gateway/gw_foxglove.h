/* gw_foxglove.h — the Foxglove WebSocket protocol (subprotocol
 * foxglove.websocket.v1, docs/protocol.md "Foxglove WebSocket protocol") on
 * the gateway's port, next to fieldsim.v1. A Foxglove connection is a
 * gw_conn with a session of its own (authenticated at the upgrade, freed
 * when the connection closes) whose subscriptions are ordinary gw_subs, so
 * the fan-out, the send queue bounds and the latest-wins state slots are
 * the same as for fieldsim.v1. Hand-written: no C library of the protocol
 * is packaged in Debian. Service thread only. */
#ifndef FS_GW_FOXGLOVE_H
#define FS_GW_FOXGLOVE_H

#include <stddef.h>
#include <stdint.h>

#include "gw_msg.h"

struct fs_gateway;
struct gw_conn;
struct gw_inst;
struct gw_sub;
struct lws;

#define GW_FOX_SUBPROTOCOL "foxglove.websocket.v1"
/* The subprotocol-list entry that carries a token: "fieldsim-token.<token>". */
#define GW_FOX_TOKEN_PREFIX "fieldsim-token."
/* State rate of a Foxglove subscription (the protocol has no rate field);
 * DEFAULT, the recording's default rate, capped at the gateway's max_rate_hz. */
#define GW_FOX_RATE_HZ 50.0

/* Whether the upgrade request's credentials are acceptable (FILTER stage):
 * local mode, or a known token in the subprotocol list or an
 * "Authorization: Bearer" header. */
int gw_fox_upgrade_allowed(struct fs_gateway *gw, struct lws *wsi);
/* After the upgrade: the session, serverInfo and the advertisements.
 * -1: refuse the connection (c is then closed by the caller). */
int gw_fox_open(struct gw_conn *c, struct lws *wsi);
/* One whole message from the client. */
void gw_fox_receive(struct gw_conn *c, const unsigned char *data, size_t len, int binary);
/* The connection's Foxglove part (at close). */
void gw_fox_free(struct gw_conn *c);
/* The instance list changed: advertise new instances, unadvertise gone ones
 * on every Foxglove connection (after their subscriptions were dropped). */
void gw_fox_directory_changed(struct fs_gateway *gw);
/* The messageData frame of in's latest state for subscription sub (refs 1;
 * NULL on out of memory). The JSON payload is encoded once per publication
 * and kept in in->fox_state. */
gw_msg *gw_fox_state_msg(struct gw_inst *in, const struct gw_sub *sub);

#endif
