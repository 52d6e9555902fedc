/* dds_uri.c — default Cyclone configuration (dds_qos.h). */
#include "dds_qos.h"

#include <limits.h>
#include <stdio.h>
#include <stdlib.h>

#include "fs_paths.h"

void fs_dds_default_uri(void)
{
    if (getenv("CYCLONEDDS_URI"))
        return;
    /* /etc/fieldsim/cyclonedds.xml (the administrator's), else the shipped
     * <prefix>/share/fieldsim/config/cyclonedds.xml; found from this
     * library's own location, never the working directory. */
    char path[PATH_MAX], uri[PATH_MAX + 8];
    if (fs_paths_config("cyclonedds.xml", path, sizeof path) == 0) {
        snprintf(uri, sizeof uri, "file://%s", path);
        setenv("CYCLONEDDS_URI", uri, 0);
    }
}
