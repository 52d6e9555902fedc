/* forwarder_id.c — `fieldsim-model forwarder inverse-dynamics`: one JSON
 * object per input line, {"q": [...], "qd": [...], "qdd": [...], "load": kg},
 * → one JSON object per output line, {"tau": [...]} (and "M" on request).
 *
 * tau are the raw generalized forces of thesis Sec. 3.1, Eq. 3.4–3.31; Sec. 3.3, Eq. 3.53–3.72,
 * App. B, docs/models.md F3 in the variant's coordinate order ([z, qx, qy,] q1 …): gravity
 * included, no tire forces and, unless --friction, no joint friction — the quantity the R-values of
 * docs/models.md F7 call "NE". */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "forwarder/fw_dynamics.h"
#include "forwarder_verbs.h"
#include "json_util.h"

static void help(void)
{
    printf("usage: fieldsim-model forwarder inverse-dynamics [options] < lines.jsonl\n"
           "  input, one JSON object per line: {\"q\": [n], \"qd\": [n], \"qdd\": [n],\n"
           "    \"load\": kg}  (qd, qdd default 0; load: tip load (3/6-dof) or tree at\n"
           "    frame 6 (5/8-dof), default the parameters' tip_load/tree_mass).\n"
           "    n = 3, 5, 6 or 8 in the order [z, qx, qy,] q1..; SI units, rad.\n"
           "  output, one line each: {\"tau\": [n]}  (+ \"M\" with --mass-matrix)\n"
           "  --friction       add the viscous joint friction b_i qd_i\n"
           "  --mass-matrix    also print M(q) (thesis symmetrisation in faithful mode)\n"
           "%s",
           fw_common_help);
}

static void print_vec(const char *key, const double *v, int n)
{
    printf("\"%s\": [", key);
    for (int i = 0; i < n; i++)
        printf("%s%.17g", i ? ", " : "", v[i]);
    printf("]");
}

/* One input object → q, q̇, q̈ (n each) and the load. Returns 0 or -1. */
static int read_line(const json_t *j, int n, double *q, double *qd, double *qdd, double *load,
                     char *err, size_t errlen)
{
    if (!json_is_object(j)) {
        snprintf(err, errlen, "expected a JSON object");
        return -1;
    }
    const json_t *jq = json_object_get(j, "q");
    if (!jq) {
        snprintf(err, errlen, "missing \"q\"");
        return -1;
    }
    if (fs_json_numbers(jq, "q", n, q, err, errlen))
        return -1;
    if (json_object_get(j, "qd") &&
        fs_json_numbers(json_object_get(j, "qd"), "qd", n, qd, err, errlen))
        return -1;
    if (json_object_get(j, "qdd") &&
        fs_json_numbers(json_object_get(j, "qdd"), "qdd", n, qdd, err, errlen))
        return -1;
    if (fs_json_opt_number(j, "load", load, err, errlen))
        return -1;
    if (*load < 0 || *load > 1e5) {
        snprintf(err, errlen, "load = %g kg is outside [0, 1e5]", *load);
        return -1;
    }
    return 0;
}

enum { OPT_FRICTION = FS_CLI_VERB_ID, OPT_MASS_MATRIX };

static const struct option options[] = {
    {"friction", no_argument, NULL, OPT_FRICTION},
    {"mass-matrix", no_argument, NULL, OPT_MASS_MATRIX},
    {NULL, 0, NULL, 0},
};

int fw_verb_inverse_dynamics(fw_cli *c, int argc, char **argv)
{
    int friction = 0, want_m = 0;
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
            help();
            return 0;
        case OPT_FRICTION:
            friction = 1;
            break;
        case OPT_MASS_MATRIX:
            want_m = 1;
            break;
        default: /* FS_CLI_USAGE, printed */
            return 2;
        }
    }
    if (fw_finalize(c))
        return 2;
    const fs_fw_params *p = &c->p;
    const int n = p->n;
    double load0 = p->n_arm == 3 ? p->tip_load + p->tree_mass : p->tree_mass;

    char *line = NULL;
    size_t cap = 0;
    long lineno = 0;
    int status = 0;
    while (getline(&line, &cap, stdin) > 0) {
        lineno++;
        if (strspn(line, " \t\r\n") == strlen(line))
            continue; /* blank line */
        char err[200];
        json_error_t je;
        json_t *j = json_loads(line, 0, &je);
        if (!j) {
            status = fw_fail(c, "line %ld: malformed JSON: %s", lineno, je.text);
            break;
        }
        double q[FS_FW_NMAX] = {0}, qd[FS_FW_NMAX] = {0}, qdd[FS_FW_NMAX] = {0};
        double load = load0;
        int bad = read_line(j, n, q, qd, qdd, &load, err, sizeof err);
        json_decref(j);
        if (bad) {
            status = fw_fail(c, "line %ld: %s (variant %s has %d coordinates)", lineno, err,
                             fw_variant_name(p->variant), n);
            break;
        }
        fs_fw_mech m;
        fs_fw_mech_build(p, load, &m);
        double tau[FS_FW_NMAX];
        fs_fw_ne(&m, q, qd, qdd, m.g, tau);
        if (friction)
            for (int i = 0; i < m.n_arm; i++)
                tau[m.nb + i] += m.bj[i] * qd[m.nb + i];
        printf("{");
        print_vec("tau", tau, n);
        if (want_m) {
            double M[FS_FW_NMAX * FS_FW_NMAX];
            fs_fw_mass_matrix(&m, q, p->compliant && p->base_mode == FS_FW_BASE_FAITHFUL, M);
            printf(", \"M\": [");
            for (int r = 0; r < n; r++) {
                printf("%s[", r ? ", " : "");
                for (int k = 0; k < n; k++)
                    printf("%s%.17g", k ? ", " : "", M[r * n + k]);
                printf("]");
            }
            printf("]");
        }
        printf("}\n");
    }
    free(line);
    fflush(stdout);
    return status;
}
