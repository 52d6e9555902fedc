/* ctl_format.h — fieldsim-ctl watch output for other programs: JSON Lines
 * (one object per state, encoded with jansson; a non-finite number is null,
 * never `nan`) or CSV with the units in the header line. Field names, units
 * and layout come from the machine's wire field table. */
#ifndef FS_CTL_FORMAT_H
#define FS_CTL_FORMAT_H

#include "wire.h"

typedef enum { CTL_FORMAT_TEXT, CTL_FORMAT_JSONL, CTL_FORMAT_CSV } ctl_format;

/* "text" / "jsonl" / "csv" -> format; -1 if none. */
int ctl_format_parse(const char *name);
/* The CSV header line ("step,sim_time [s],cmd_seq,q[0] [rad],..."). */
void ctl_print_csv_header(const fs_wire_types *t);
/* One state sample as a JSON Lines object or a CSV row, with its newline. */
void ctl_print_jsonl(const fs_wire_types *t, const void *sample);
void ctl_print_csv(const fs_wire_types *t, const void *sample);

#endif
