/* dds_uri.c — default Cyclone configuration (dds_qos.h). */
#include "dds_qos.h"

#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

#ifndef FS_SOURCE_DIR
#define FS_SOURCE_DIR "."
#endif

void fs_dds_default_uri(void)
{
    if (getenv("CYCLONEDDS_URI"))
        return;
    static const char *const candidates[] = {"config/cyclonedds.xml",
                                             FS_SOURCE_DIR "/config/cyclonedds.xml"};
    for (size_t i = 0; i < sizeof candidates / sizeof candidates[0]; i++) {
        if (access(candidates[i], R_OK) == 0) {
            char uri[4096];
            char *abs = realpath(candidates[i], NULL);
            snprintf(uri, sizeof uri, "file://%s", abs ? abs : candidates[i]);
            free(abs);
            setenv("CYCLONEDDS_URI", uri, 0);
            return;
        }
    }
}
