/* joy_mapfile.h — the mapping file of a machine (config/joystick-<machine>.json)
 * and its check against the machine's command field table.
 *
 * Format (docs/rigs.md has the full description):
 *   {
 *     "machine": "forwarder",
 *     "rate_hz": 50,                          command send rate [50]
 *     "create_params": {"control": "joystick"},  parameter overrides used when
 *                                             the station creates the instance
 *     "axes": [ {"field": "axis", "index": 0, "source": "leftx",
 *                "minus": "lefttrigger", "deadband": 0.08, "expo": 0.2,
 *                "scale": 1, "invert": false, "rate_limit": 4,
 *                "neutral": 0, "label": "swing"}, ... ],
 *     "buttons": [ {"button": "rightshoulder", "field": "trip",
 *                   "kind": "event" | "toggle" | "hold", "label": "dump"} ]
 *   }
 * Unknown keys are errors (a typo must not silently leave a stick unmapped).
 *
 * Ownership: joy_config is plain values. Threading: none.
 */
#ifndef FS_JOY_MAPFILE_H
#define FS_JOY_MAPFILE_H

#include <stddef.h>

#include "joy_map.h"
#include "model.h"

#define JOY_PARAMS_MAX 512

typedef struct joy_config {
    joy_mapping map;
    double rate_hz;                     /* commands per second (DEFAULT 50) */
    char create_params[JOY_PARAMS_MAX]; /* compact JSON object, "{}" if none */
} joy_config;

/* Parse JSON text / a file. 0, or -1 with a one-line reason in err. */
int joy_config_parse(const char *text, joy_config *cfg, char *err, size_t errlen);
int joy_config_load(const char *path, joy_config *cfg, char *err, size_t errlen);

/* Check every binding against a command field table (model.h): the field
 * exists, the index is inside it, axis bindings target F64 fields, event /
 * toggle / hold bindings target U32 fields, and no element is bound twice.
 * 0, or -1 with the first problem in err. */
int joy_mapping_check(const joy_mapping *m, const fs_field *fields, unsigned n, char *err,
                      size_t errlen);

/* Write the output of one tick into a command struct laid out by `fields`
 * (the DDS path; the WebSocket path sends names). Axis values are stored,
 * event counters are incremented by out->events, levels are stored. The
 * mapping must have passed joy_mapping_check for these fields. */
void joy_apply_to_command(const joy_mapping *m, const joy_output *out, const fs_field *fields,
                          unsigned n, void *cmd);

#endif
