/* joy_models.c — see joy_models.h. FS_JOY_HAVE_* come from CMake, which looks
 * for each machine's descriptor the same way the gateway does. */
#include "joy_models.h"

#include <string.h>

#ifdef FS_JOY_HAVE_FORWARDER
extern const fs_model fs_forwarder_model;
#endif
#ifdef FS_JOY_HAVE_SHOVEL
extern const fs_model fs_shovel_model;
#endif

const fs_model *joy_model_named(const char *name)
{
    if (!name)
        return NULL;
#ifdef FS_JOY_HAVE_FORWARDER
    if (strcmp(name, "forwarder") == 0)
        return &fs_forwarder_model;
#endif
#ifdef FS_JOY_HAVE_SHOVEL
    if (strcmp(name, "shovel") == 0)
        return &fs_shovel_model;
#endif
    return NULL;
}
