/* wire.h — the correspondence between the DDS types and the models' command
 * and observation structs.
 *
 * The machine types of the IDL and their member tables (wire_tables.c, by
 * name, offset, count, type, unit and doc) are generated at build time from
 * the models' field tables by fs_wiregen (wire_gen.c), so they agree by
 * construction. At start-up a fs_wire_map pairs the two tables by name, so
 * converting a sample is a loop of small memcpy's; tests/dds/test_dds_fields
 * checks the pairing and tests/dds (dds_wire_compat) that the generated types
 * serialize exactly like the released ones.
 *
 * A DDS client needs only these tables to name the fields of a sample; it
 * does not have to link the physics.
 *
 * Ownership: plain values; a map is built once and then only read. Threading:
 * the conversion functions are pure and reentrant.
 */
#ifndef FS_DDS_WIRE_H
#define FS_DDS_WIRE_H

#include <stddef.h>
#include <stdint.h>

#include "model.h"
#include "fieldsim.h"
#include "wire_machines.h" /* generated: fs_wire_machine */

#define FS_WIRE_MAX_FIELDS 96

/* The IDL side of one machine. */
typedef struct fs_wire_types {
    const char *machine; /* "forwarder" | "shovel" = fs_model.name */
    const dds_topic_descriptor_t *state_desc, *command_desc;
    const char *state_topic, *command_topic;
    size_t state_size, command_size;
    /* offsets of the common members */
    size_t state_instance_off, state_hdr_off;
    size_t command_instance_off, command_hdr_off;
    const fs_field *state_fields; /* offsets into the IDL state struct */
    unsigned n_state_fields;
    const fs_field *command_fields; /* offsets into the IDL command struct */
    unsigned n_command_fields;
} fs_wire_types;

extern const fs_wire_types fs_wire_machines[FS_WIRE_N_MACHINES];

/* The IDL types of a machine by name, or NULL. */
const fs_wire_types *fs_wire_find(const char *machine);

/* One pair of copy ranges. */
typedef struct fs_wire_pair {
    size_t model_off, wire_off, bytes;
    int is_f64;
} fs_wire_pair;

/* A model paired with its IDL types. */
typedef struct fs_wire_map {
    const fs_model *model;
    const fs_wire_types *types;
    fs_wire_pair obs[FS_WIRE_MAX_FIELDS];
    unsigned n_obs;
    fs_wire_pair cmd[FS_WIRE_MAX_FIELDS];
    unsigned n_cmd;
} fs_wire_map;

/* Pair model fields with IDL members by name. Fields present on one side
 * only, or with a different count or type, are reported in err (the first
 * few) and left out of the map; returns the number of such mismatches (0 =
 * exact agreement). The map is usable either way. */
int fs_wire_map_build(fs_wire_map *m, const fs_model *model, const fs_wire_types *types, char *err,
                      size_t errlen);

/* obs struct -> IDL state sample (machine members only; header untouched). */
void fs_wire_obs_to_state(const fs_wire_map *m, const void *obs, void *state_sample);
/* IDL state sample -> obs struct (clients that want the model's view). */
void fs_wire_state_to_obs(const fs_wire_map *m, const void *state_sample, void *obs);
/* IDL command sample -> command struct. Non-finite doubles are replaced by
 * the value already in cmd (the caller passes the neutral or last command),
 * so nothing a peer sends can put a NaN into a model. */
void fs_wire_command_from_wire(const fs_wire_map *m, const void *command_sample, void *cmd);
/* command struct -> IDL command sample (clients). */
void fs_wire_command_to_wire(const fs_wire_map *m, const void *cmd, void *command_sample);

/* The start command a lease reply carries (Reply.start_command, docs/dds.md
 * "Starting from the hold"): the command struct's fields in the model's
 * table order, every value as a double (U32 counters exactly). flatten
 * returns the number of values written, or -1 if they are more than cap.
 * unflatten writes cmd only when v has exactly the table's number of values,
 * all finite and each counter an integer in [0, 2^32); otherwise -1 and cmd
 * untouched (a peer's reply is not trusted). */
int fs_wire_command_flatten(const fs_model *model, const void *cmd, double *out, unsigned cap);
int fs_wire_command_unflatten(const fs_model *model, const double *v, unsigned n, void *cmd);

/* Common header access on an IDL sample of the machine. */
static inline uint64_t *fs_wire_state_instance(const fs_wire_types *t, void *s)
{
    return (uint64_t *)((char *)s + t->state_instance_off);
}
static inline fieldsim_StateHeader *fs_wire_state_hdr(const fs_wire_types *t, void *s)
{
    return (fieldsim_StateHeader *)((char *)s + t->state_hdr_off);
}
static inline uint64_t *fs_wire_command_instance(const fs_wire_types *t, void *s)
{
    return (uint64_t *)((char *)s + t->command_instance_off);
}
static inline fieldsim_CommandHeader *fs_wire_command_hdr(const fs_wire_types *t, void *s)
{
    return (fieldsim_CommandHeader *)((char *)s + t->command_hdr_off);
}

#endif
