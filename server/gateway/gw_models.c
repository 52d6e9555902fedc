/* gw_models.c — the machines this gateway can create, by name. The built-in
 * ones are found at configure time (server/gateway/CMakeLists.txt defines
 * FS_GW_HAVE_FORWARDER / FS_GW_HAVE_SHOVEL when their descriptors exist);
 * fs_gateway_add_model() adds more (tests use a small test machine). */
#include "gw_internal.h"

#include <string.h>

#ifdef FS_GW_HAVE_FORWARDER
extern const fs_model fs_forwarder_model;
#endif
#ifdef FS_GW_HAVE_SHOVEL
extern const fs_model fs_shovel_model;
#endif

#define GW_MAX_MODELS 16

/* Written only before any gateway starts (see gateway.h); read-only after. */
static const fs_model *models[GW_MAX_MODELS] = {
#ifdef FS_GW_HAVE_FORWARDER
    &fs_forwarder_model,
#endif
#ifdef FS_GW_HAVE_SHOVEL
    &fs_shovel_model,
#endif
    NULL};

int fs_gateway_add_model(const fs_model *m)
{
    for (unsigned i = 0; i < GW_MAX_MODELS; i++) {
        if (models[i] == m)
            return 0;
        if (!models[i]) {
            models[i] = m;
            return 0;
        }
    }
    return -1;
}

const fs_model *gw_model_named(const char *name)
{
    for (unsigned i = 0; name && i < GW_MAX_MODELS && models[i]; i++)
        if (strcmp(models[i]->name, name) == 0)
            return models[i];
    return NULL;
}

json_t *gw_models_describe(void)
{
    json_t *a = json_array();
    for (unsigned i = 0; i < GW_MAX_MODELS && models[i]; i++) {
        const fs_model *m = models[i];
        json_array_append_new(
            a, json_pack("{s:s, s:o, s:o}", "name", m->name, "command_fields",
                         gw_describe_fields(m->command_fields, m->n_command_fields), "state_fields",
                         gw_describe_fields(m->obs_fields, m->n_obs_fields)));
    }
    return a;
}
