/* shovel_id.c — `fieldsim-model shovel inverse-dynamics`: one JSON object
 * per input line, {"q": [θ1, θ3, d4], "qd": [...], "qdd": [...], "F5": [Fx5,
 * Fz5], "payload": kg} → one JSON object per output line, {"tau": [τ1, τ3,
 * f4], "motor": [T_s, T_h, T_c]} (and "M" on request).
 *
 * tau: the joint generalized forces of thesis Ch. 4, Eq. 4.1–4.62, docs/models.md S4 (RNE with
 * gravity, the bucket force F5 acting ON the bucket in {5}, the payload as a point mass at {5});
 * motor: the motor-shaft load torques Gᵀτ through the transmission
 * (rope/pinion, or gear-only with --set transmission=gear). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "json_util.h"
#include "shovel/shovel_body.h"
#include "shovel/shovel_trans.h"
#include "shovel_verbs.h"

static void help(void)
{
    printf("usage: fieldsim-model shovel inverse-dynamics [options] < lines.jsonl\n"
           "  input, one JSON object per line: {\"q\": [3], \"qd\": [3], \"qdd\": [3],\n"
           "    \"F5\": [Fx5, Fz5], \"payload\": kg}  (qd, qdd, F5, payload default 0)\n"
           "    q = (θ1 rad, θ3 rad, d4 m); F5: force ON the bucket in frame {5}, N\n"
           "    (Fx5 < 0 resists hoisting; thesis end of dig: [-713775.16, 92089.9])\n"
           "  output, one line each: {\"tau\": [τ1 N·m, τ3 N·m, f4 N],\n"
           "    \"motor\": [swing, hoist, crowd motor-shaft load torque N·m]}\n"
           "  --mass-matrix    also print M(q)\n"
           "%s",
           sh_common_help);
}

static void print_vec(const char *key, const double *v, int n)
{
    printf("\"%s\": [", key);
    for (int i = 0; i < n; i++)
        printf("%s%.17g", i ? ", " : "", v[i]);
    printf("]");
}

static int read_line(const json_t *j, double *q, double *qd, double *qdd, double *F5,
                     double *payload, char *err, size_t errlen)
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
    static const char *const known[] = {"q", "qd", "qdd", "F5", "payload"};
    const char *key;
    json_t *val;
    json_object_foreach((json_t *)j, key, val)
    {
        int ok = 0;
        for (int k = 0; k < 5; k++)
            ok |= !strcmp(key, known[k]);
        if (!ok) {
            snprintf(err, errlen, "unknown member \"%s\"", key);
            return -1;
        }
    }
    if (fs_json_numbers(jq, "q", 3, q, err, errlen))
        return -1;
    if (json_object_get(j, "qd") &&
        fs_json_numbers(json_object_get(j, "qd"), "qd", 3, qd, err, errlen))
        return -1;
    if (json_object_get(j, "qdd") &&
        fs_json_numbers(json_object_get(j, "qdd"), "qdd", 3, qdd, err, errlen))
        return -1;
    if (json_object_get(j, "F5") &&
        fs_json_numbers(json_object_get(j, "F5"), "F5", 2, F5, err, errlen))
        return -1;
    if (fs_json_opt_number(j, "payload", payload, err, errlen))
        return -1;
    if (*payload < 0 || *payload > 1e5) {
        snprintf(err, errlen, "payload = %g kg is outside [0, 1e5]", *payload);
        return -1;
    }
    if (q[2] <= 0) {
        snprintf(err, errlen, "q[2] = d4 = %g m must be > 0", q[2]);
        return -1;
    }
    return 0;
}

enum { OPT_MASS_MATRIX = FS_CLI_VERB_ID };

static const struct option options[] = {
    {"mass-matrix", no_argument, NULL, OPT_MASS_MATRIX},
    {NULL, 0, NULL, 0},
};

int sh_verb_inverse_dynamics(sh_cli *c, int argc, char **argv)
{
    int want_m = 0;
    fs_cli_parser g;
    if (sh_begin(c, &g, argc, argv, NULL, options))
        return 2;
    for (int id; (id = fs_cli_next(&g)) != FS_CLI_END;) {
        int r = sh_common_option(c, id, g.arg);
        if (r < 0)
            return 2;
        if (r)
            continue;
        switch (id) {
        case FS_CLI_HELP:
            help();
            return 0;
        case OPT_MASS_MATRIX:
            want_m = 1;
            break;
        default: /* FS_CLI_USAGE, printed */
            return 2;
        }
    }
    if (sh_finalize(c))
        return 2;
    const fs_shovel_params *p = &c->p;
    char *line = NULL;
    size_t cap = 0;
    long lineno = 0;
    int status = 0;
    while (getline(&line, &cap, stdin) > 0) {
        lineno++;
        if (strspn(line, " \t\r\n") == strlen(line))
            continue;
        char err[200];
        json_error_t je;
        json_t *j = json_loads(line, 0, &je);
        if (!j) {
            status = sh_fail(c, "line %ld: malformed JSON: %s", lineno, je.text);
            break;
        }
        double q[3] = {0}, qd[3] = {0}, qdd[3] = {0}, F5[2] = {0}, payload = 0;
        int bad = read_line(j, q, qd, qdd, F5, &payload, err, sizeof err);
        json_decref(j);
        if (bad) {
            status = sh_fail(c, "line %ld: %s", lineno, err);
            break;
        }
        double tau[3], G[9], gdw[3], qdm[3], motor[3], wm0[3] = {0, 0, 0};
        fs_sh_inverse_dynamics(p, q, qd, qdd, F5, payload, tau);
        fs_sh_trans_map(p, q, wm0, G, qdm, gdw);
        for (int k = 0; k < 3; k++)
            motor[k] = G[k] * tau[0] + G[3 + k] * tau[1] + G[6 + k] * tau[2];
        printf("{");
        print_vec("tau", tau, 3);
        printf(", ");
        print_vec("motor", motor, 3);
        if (want_m) {
            double h[3], M[9];
            fs_sh_dynamics(p, q, qd, F5, payload, h, M);
            printf(", ");
            print_vec("M", M, 9);
        }
        printf("}\n");
    }
    free(line);
    fflush(stdout);
    return status;
}
