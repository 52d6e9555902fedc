/* joy_dds_none.c — the DDS transport in a build without the DDS client. */
#include <stdio.h>

#include "joy_transport.h"

int joy_transport_dds(joy_transport *t, int domain, char *err, size_t errlen)
{
    (void)t;
    (void)domain;
    snprintf(err, errlen, "this build has no DDS client");
    return -1;
}
