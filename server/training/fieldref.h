/* fieldref.h — a reference to one value or one vector of a machine's
 * observation or command record, by the names of the model's field tables
 * (model.h), so exercises and scoring never know a machine's structs.
 *
 * Spelling: "stability", "q[3]" (one element), "q" (every element: a
 * vector), "cmd.axis" / "cmd.axis[1]" (the command record instead of the
 * observation).
 *
 * Threading: pure. Ownership: a resolved reference points into the model's
 * static field table.
 */
#ifndef FS_FIELDREF_H
#define FS_FIELDREF_H

#include <stddef.h>

#include "model.h"

typedef struct fs_fieldref {
    const fs_field *field; /* entry of the model's obs or command table */
    int command;           /* 1: in the command record, 0: in the observation */
    int index;             /* element, or -1 for the whole vector */
} fs_fieldref;

/* Resolve text against model's tables. Returns 0, or -1 with a reason
 * (unknown field, index past the end, malformed) in err. */
int fs_fieldref_parse(const fs_model *model, const char *text, fs_fieldref *ref, char *err,
                      size_t errlen);

/* How many values the reference covers (1 for an element). */
unsigned fs_fieldref_count(const fs_fieldref *ref);

/* Value i (0 <= i < fs_fieldref_count) read from the record the reference
 * names: obs (an observation struct) or cmd (a command struct); U32 fields
 * read as doubles. */
double fs_fieldref_value(const fs_fieldref *ref, const void *obs, const void *cmd, unsigned i);

/* Euclidean norm over the covered values (|v| for one element). */
double fs_fieldref_norm(const fs_fieldref *ref, const void *obs, const void *cmd);

#endif
