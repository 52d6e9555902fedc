/* ctl_record.h — `fieldsim-ctl record start|stop INSTANCE` over DDS
 * (OP_RECORD_START / OP_RECORD_STOP, admin; docs/dds.md). */
#ifndef FS_CTL_RECORD_H
#define FS_CTL_RECORD_H

/* argv[0] = "record"; domain and timeout from fieldsim-ctl's own options.
 * Prints the reply as one JSON line; fieldsim-ctl's exit status. */
int ctl_record_dds(int domain, double timeout, int argc, char **argv);

/* Does a record command name a gateway (--gateway / --token), so it goes
 * through ctl_gateway.c instead? */
int ctl_record_wants_gateway(int argc, char **argv);

#endif
