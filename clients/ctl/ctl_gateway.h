/* ctl_gateway.h — fieldsim-ctl's record / replay commands, sent to a
 * gateway over WebSocket (ctl_gateway.c). */
#ifndef FS_CTL_GATEWAY_H
#define FS_CTL_GATEWAY_H

/* cmd is "record", "replay" or "replay-seek"; argv its arguments. Returns
 * the exit status (0 ok, 1 refused, 2 usage, 3 no gateway / no reply). */
int ctl_gateway(const char *cmd, int argc, char **argv, double timeout);

#endif
