/* forwarder_bogie.c — `fieldsim-model forwarder bogie`: the base kinematics
 * of thesis Sec. 2.2.1 (fw_bogie.h) from two gauge readings. */
#include <stdio.h>
#include <string.h>

#include "forwarder/fw_bogie.h"
#include "forwarder_verbs.h"

static const char help[] =
    "usage: fieldsim-model forwarder bogie --d1 METRES --d2 METRES [options]\n"
    "Gauge readings d1 (AD) and d2 (BC) to the connecting link's shift d and\n"
    "turn theta (thesis Sec. 2.2.1, Eq. 2.9, 2.11, the cubic 2.14) and the\n"
    "bogie angles phi1, phi2 (Eq. 2.30-2.48). Geometry: bogie_b (0.946 m,\n"
    "thesis), bogie_link and bogie_radius (proposed defaults; --set to change).\n"
    "Output: one JSON object {d, theta, phi1, phi2} [m, rad].\n";

enum { OPT_D1 = FS_CLI_VERB_ID, OPT_D2 };

static const struct option options[] = {
    {"d1", required_argument, NULL, OPT_D1},
    {"d2", required_argument, NULL, OPT_D2},
    {NULL, 0, NULL, 0},
};

int fw_verb_bogie(fw_cli *c, int argc, char **argv)
{
    double d1 = -1.0, d2 = -1.0;
    fs_cli_parser g;
    if (fw_begin(c, &g, argc, argv, NULL, options))
        return 2;
    for (int id; (id = fs_cli_next(&g)) != FS_CLI_END;) {
        int r = fw_common_option(c, id, g.arg);
        if (r < 0)
            return 2;
        if (r)
            continue;
        switch (id) {
        case FS_CLI_HELP:
            fputs(help, stdout);
            fputs(fw_common_help, stdout);
            return 0;
        case OPT_D1:
            if (fw_number(c, "--d1", g.arg, 0.0, 10.0, &d1))
                return 2;
            break;
        case OPT_D2:
            if (fw_number(c, "--d2", g.arg, 0.0, 10.0, &d2))
                return 2;
            break;
        default: /* FS_CLI_USAGE, printed */
            return 2;
        }
    }
    if (d1 < 0.0 || d2 < 0.0)
        return fw_fail(c, "--d1 and --d2 are required");
    if (fw_finalize(c))
        return 2;
    const fs_fw_bogie_geom geom = {c->p.bogie_b, c->p.bogie_link, c->p.bogie_radius};
    double d, theta, phi1, phi2;
    if (fs_fw_bogie_from_gauges(&geom, d1, d2, &d, &theta) != 0)
        return fw_fail(c, "no consistent link position for d1 = %g, d2 = %g m", d1, d2);
    if (fs_fw_bogie_angles(&geom, theta, &phi1, &phi2) != 0)
        return fw_fail(c, "the side links cannot close at theta = %g rad", theta);
    printf("{\"d\": %.12g, \"theta\": %.12g, \"phi1\": %.12g, \"phi2\": %.12g}\n", d, theta, phi1,
           phi2);
    return 0;
}
