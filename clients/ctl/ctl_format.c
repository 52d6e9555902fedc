/* ctl_format.c — JSON Lines and CSV for fieldsim-ctl watch (ctl_format.h). */
#include "ctl_format.h"

#include <inttypes.h>
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int ctl_format_parse(const char *name)
{
    if (!strcmp(name, "text"))
        return CTL_FORMAT_TEXT;
    if (!strcmp(name, "jsonl"))
        return CTL_FORMAT_JSONL;
    if (!strcmp(name, "csv"))
        return CTL_FORMAT_CSV;
    return -1;
}

static json_t *number(double v)
{
    return isfinite(v) ? json_real(v) : json_null(); /* JSON has no NaN or infinity */
}

void ctl_print_jsonl(const fs_wire_types *t, const void *sample)
{
    const fieldsim_StateHeader *h = fs_wire_state_hdr(t, (void *)sample);
    json_t *o = json_pack("{s:I,s:o,s:I}", "step", (json_int_t)h->step, "sim_time",
                          number(h->sim_time), "cmd_seq", (json_int_t)h->cmd_seq);
    for (unsigned i = 0; i < t->n_state_fields; i++) {
        const fs_field *f = &t->state_fields[i];
        const char *p = (const char *)sample + f->offset;
        json_t *v = f->count > 1 ? json_array() : NULL;
        for (unsigned k = 0; k < f->count; k++) {
            json_t *x = f->type == FS_FIELD_F64 ? number(((const double *)p)[k])
                                                : json_integer(((const uint32_t *)p)[k]);
            if (v)
                json_array_append_new(v, x);
            else
                v = x;
        }
        json_object_set_new(o, f->name, v);
    }
    char *text = json_dumps(o, JSON_COMPACT | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(17));
    printf("%s\n", text ? text : "{}");
    free(text);
    json_decref(o);
    fflush(stdout);
}

/* Header cells are quoted (RFC 4180): some units hold commas ("m, rad"). */
void ctl_print_csv_header(const fs_wire_types *t)
{
    printf("\"step\",\"sim_time [s]\",\"cmd_seq\"");
    for (unsigned i = 0; i < t->n_state_fields; i++) {
        const fs_field *f = &t->state_fields[i];
        for (unsigned k = 0; k < f->count; k++) {
            printf(",\"%s", f->name);
            if (f->count > 1)
                printf("[%u]", k);
            if (f->unit && f->unit[0])
                printf(" [%s]", f->unit); /* units hold no double quotes */
            printf("\"");
        }
    }
    printf("\n");
}

void ctl_print_csv(const fs_wire_types *t, const void *sample)
{
    const fieldsim_StateHeader *h = fs_wire_state_hdr(t, (void *)sample);
    printf("%" PRIu64 ",%.17g,%" PRIu64, h->step, h->sim_time, h->cmd_seq);
    for (unsigned i = 0; i < t->n_state_fields; i++) {
        const fs_field *f = &t->state_fields[i];
        const char *p = (const char *)sample + f->offset;
        for (unsigned k = 0; k < f->count; k++) {
            if (f->type == FS_FIELD_F64) {
                double v = ((const double *)p)[k];
                if (isfinite(v))
                    printf(",%.17g", v);
                else
                    printf(","); /* empty: no number */
            } else {
                printf(",%" PRIu32, ((const uint32_t *)p)[k]);
            }
        }
    }
    printf("\n");
    fflush(stdout);
}
