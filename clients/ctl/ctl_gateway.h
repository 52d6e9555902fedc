/* ctl_gateway.h — fieldsim-ctl's record / replay commands, sent to a
 * gateway over WebSocket (ctl_gateway.c). */
#ifndef FS_CTL_GATEWAY_H
#define FS_CTL_GATEWAY_H

/* argv[0] is the command ("record", "replay" or "replay-seek"), argv[1..]
 * its arguments (parsed with getopt_long, which may reorder them). Returns
 * the exit status (0 ok, 1 refused, 2 usage, 3 no gateway / no reply). */
int ctl_gateway(int argc, char **argv, double timeout);

#endif
