/* joy_models.h — the machines this build knows, by name, for the stations and
 * rigs that need a machine's command layout (the DDS path, the mapping check).
 * A machine whose model has not landed in the tree yet is simply absent. */
#ifndef FS_JOY_MODELS_H
#define FS_JOY_MODELS_H

#include "model.h"

/* "forwarder" / "shovel" -> the static descriptor, or NULL. */
const fs_model *joy_model_named(const char *name);

#endif
