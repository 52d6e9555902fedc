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

int fw_verb_bogie(fw_cli *c, int argc, char **argv)
{
    double d1 = -1.0, d2 = -1.0;
    for (int i = 1; i < argc; i++) {
        const char *v;
        int r;
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            fputs(help, stdout);
            fputs(fw_common_help, stdout);
            return 0;
        }
        if ((r = fw_opt(c, argc, argv, &i, "--d1", &v)) != 0) {
            if (r < 0 || fw_number(c, "--d1", v, 0.0, 10.0, &d1))
                return 2;
            continue;
        }
        if ((r = fw_opt(c, argc, argv, &i, "--d2", &v)) != 0) {
            if (r < 0 || fw_number(c, "--d2", v, 0.0, 10.0, &d2))
                return 2;
            continue;
        }
        if ((r = fw_common_option(c, argc, argv, &i)) != 0) {
            if (r < 0)
                return 2;
            continue;
        }
        return fw_fail(c, "unknown option '%s' (try --help)", argv[i]);
    }
    if (d1 < 0.0 || d2 < 0.0)
        return fw_fail(c, "--d1 and --d2 are required");
    if (fw_finalize(c))
        return 2;
    const fs_fw_bogie_geom g = {c->p.bogie_b, c->p.bogie_link, c->p.bogie_radius};
    double d, theta, phi1, phi2;
    if (fs_fw_bogie_from_gauges(&g, d1, d2, &d, &theta) != 0)
        return fw_fail(c, "no consistent link position for d1 = %g, d2 = %g m", d1, d2);
    if (fs_fw_bogie_angles(&g, theta, &phi1, &phi2) != 0)
        return fw_fail(c, "the side links cannot close at theta = %g rad", theta);
    printf("{\"d\": %.12g, \"theta\": %.12g, \"phi1\": %.12g, \"phi2\": %.12g}\n", d, theta, phi1,
           phi2);
    return 0;
}
