/* latency_dds_none.c — --dds in a build without the DDS client. */
#include <stdio.h>

#include "latency_rig.h"

int lat_dds_init(const opts *o, char *err, size_t errlen)
{
    (void)o;
    snprintf(err, errlen, "this build has no DDS client");
    return -1;
}
void lat_dds_fini(void) {}
int lat_dds_setup(ctl *c, char *err, size_t errlen)
{
    (void)c;
    snprintf(err, errlen, "this build has no DDS client");
    return -1;
}
int lat_dds_send(ctl *c, uint64_t seq)
{
    (void)c;
    (void)seq;
    return -1;
}
void lat_dds_teardown(ctl *c)
{
    (void)c;
}
int lat_dds_wait(ctl *c, double deadline)
{
    (void)c;
    (void)deadline;
    return -1;
}
