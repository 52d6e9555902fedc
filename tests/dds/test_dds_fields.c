/* test_dds_fields.c — the IDL types and the models' field tables agree
 * (static check: every model field has an IDL member of the same name, count
 * and type, and every IDL member is a model field), and a value written
 * through the map comes back unchanged on the other side. */
#include "fs_test.h"

#include <stdlib.h>
#include <string.h>

#include "catalog.h"
#include "wire.h"

static void test_tables_agree(void **st)
{
    (void)st;
    int checked = 0;
    for (int i = 0; i < FS_WIRE_N_MACHINES; i++) {
        const fs_model *m = fs_catalog_find(fs_wire_machines[i].machine);
        if (!m) {
            fprintf(stderr, "note: %s not built; its IDL types are unchecked\n",
                    fs_wire_machines[i].machine);
            continue;
        }
        fs_wire_map map;
        char err[1024];
        int bad = fs_wire_map_build(&map, m, &fs_wire_machines[i], err, sizeof err);
        if (bad)
            fail_msg("%s: %d mismatches: %s", m->name, bad, err);
        assert_int_equal(map.n_obs, m->n_obs_fields);
        assert_int_equal(map.n_cmd, m->n_command_fields);
        checked++;
    }
    assert_true(checked > 0);
}

/* Fill every model obs field with a distinct pattern, convert to the IDL
 * sample and back, and compare with the original bytes field by field. */
static void test_round_trip(void **st)
{
    (void)st;
    for (int i = 0; i < FS_WIRE_N_MACHINES; i++) {
        const fs_model *m = fs_catalog_find(fs_wire_machines[i].machine);
        if (!m)
            continue;
        fs_wire_map map;
        char err[1024];
        fs_wire_map_build(&map, m, &fs_wire_machines[i], err, sizeof err);
        unsigned char *obs = calloc(1, m->obs_size), *back = calloc(1, m->obs_size);
        unsigned char *wire = calloc(1, fs_wire_machines[i].state_size);
        for (unsigned f = 0; f < m->n_obs_fields; f++) {
            const fs_field *fd = &m->obs_fields[f];
            for (unsigned k = 0; k < fd->count; k++) {
                if (fd->type == FS_FIELD_F64)
                    ((double *)(obs + fd->offset))[k] = 1000.0 * f + k + 0.25;
                else
                    ((uint32_t *)(obs + fd->offset))[k] = 1000u * f + k;
            }
        }
        fs_wire_obs_to_state(&map, obs, wire);
        fs_wire_state_to_obs(&map, wire, back);
        for (unsigned f = 0; f < m->n_obs_fields; f++) {
            const fs_field *fd = &m->obs_fields[f];
            size_t bytes = fd->count * (fd->type == FS_FIELD_F64 ? 8 : 4);
            if (memcmp(obs + fd->offset, back + fd->offset, bytes) != 0)
                fail_msg("%s: obs field %s did not survive the wire", m->name, fd->name);
        }
        /* commands: a NaN on the wire never reaches the model */
        unsigned char *cmd = calloc(1, m->command_size);
        unsigned char *cwire = calloc(1, fs_wire_machines[i].command_size);
        for (unsigned f = 0; f < fs_wire_machines[i].n_command_fields; f++) {
            const fs_field *fd = &fs_wire_machines[i].command_fields[f];
            if (fd->type == FS_FIELD_F64)
                ((double *)(cwire + fd->offset))[0] = NAN;
        }
        fs_wire_command_from_wire(&map, cwire, cmd);
        for (unsigned f = 0; f < m->n_command_fields; f++) {
            const fs_field *fd = &m->command_fields[f];
            if (fd->type == FS_FIELD_F64)
                assert_true(isfinite(((double *)(cmd + fd->offset))[0]));
        }
        free(obs);
        free(back);
        free(wire);
        free(cmd);
        free(cwire);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_tables_agree),
        cmocka_unit_test(test_round_trip),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
