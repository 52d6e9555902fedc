/* shovel_ident_cli.c — `fieldsim-model shovel identify` and `spectrum`:
 * the shovel thesis's identification procedures (ident.h) over a recorded
 * run: a CSV file (a header row of column names, as `shovel simulate` writes)
 * or an MCAP recording of fieldsimd (rec_columns.h). */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ident.h"
#include "rec_columns.h"
#include "shovel/shovel_motor.h"
#include "shovel_verbs.h"

/* The recorded run: a CSV file or an MCAP recording (rec_columns.h), the
 * instance in it (0 = the first) and whether --dt was given. */
typedef struct run_source {
    const char *path;
    uint32_t instance;
    int dt_given;
} run_source;

static int run_columns(const run_source *src, const char *const *names, int nnames, double **cols,
                       char *err, size_t errlen)
{
    return fs_read_columns(src->path, src->instance, names, nnames, cols, err, errlen);
}

/* The sample interval: --dt if given, else a recording's own (its states'
 * sim_time steps), else the CSV default *dt stays. */
static int run_interval(sh_cli *c, const run_source *src, double *dt)
{
    if (src->dt_given || !fs_file_is_mcap(src->path))
        return 0;
    const char *names[1] = {"t"};
    double *t;
    char err[256];
    int n = run_columns(src, names, 1, &t, err, sizeof err);
    if (n < 0)
        return sh_fail(c, "%s", err);
    const double h = fs_columns_interval(t, n);
    free(t);
    if (!(h > 0))
        return sh_fail(c, "%s: fewer than two recorded states", src->path);
    *dt = h;
    return 0;
}

/* The options of a recorded run, shared by identify and spectrum. */
enum {
    OPT_FILE = FS_CLI_VERB_ID,
    OPT_INSTANCE,
    OPT_DT,
    OPT_INPUT, /* identify: the input column; spectrum: the ETFE's input */
    OPT_MLE,
    OPT_INPUT_FROM_ROW,
    OPT_VOLTAGE,
    OPT_SPEED,
    OPT_CURRENT,
    OPT_DRIVE,
    OPT_OUTPUT,
    OPT_NA,
    OPT_NB,
    OPT_NK,
    OPT_COLUMN,
    OPT_DIG,
    OPT_LAG,
};

#define SOURCE_OPTIONS                                                                             \
    {"csv", required_argument, NULL, OPT_FILE}, {"mcap", required_argument, NULL, OPT_FILE},       \
        {"file", required_argument, NULL, OPT_FILE},                                               \
        {"instance", required_argument, NULL, OPT_INSTANCE},                                       \
        {"dt", required_argument, NULL, OPT_DT},                                                   \
    {                                                                                              \
        "input", required_argument, NULL, OPT_INPUT                                                \
    }

/* Apply a source option (--csv/--mcap/--file, --instance): 1 consumed, 0 not
 * one, -1 error (printed). */
static int source_option(sh_cli *c, int id, const char *v, run_source *src)
{
    double num;
    switch (id) {
    case OPT_FILE:
        src->path = v;
        return 1;
    case OPT_INSTANCE:
        if (sh_number(c, "--instance", v, 0, 4294967295.0, &num))
            return -1;
        src->instance = (uint32_t)num;
        return 1;
    }
    return 0;
}

static const char identify_help[] =
    "usage: fieldsim-model shovel identify --csv FILE --input COL --output COL [options]\n"
    "FILE is CSV (a header row of column names) or an MCAP recording of fieldsimd\n"
    "(--mcap and --file are the same option; --instance ID picks an instance of a\n"
    "recording, default the first; columns are state fields, name[k] for element k;\n"
    "--dt defaults to the recording's own state interval).\n"
    "Least-squares ARX model A(q) y = B(q) u(k-nk) + e of a drive from a recorded\n"
    "run (shovel thesis Ch. 7, Eq. 7.1-7.19; the drive models 7.14/7.16/7.18 are\n"
    "na = 3, nb = 3, nk = 1 on 100 Hz samples of armature voltage -> position).\n"
    "  --na N --nb N --nk N   orders (default 3 3 1)\n"
    "Output: JSON {a, b, a_se, b_se, a_ci95, b_ci95, sigma, n}\n"
    "\n"
    "usage: fieldsim-model shovel identify --mle --csv FILE --voltage COL --speed COL\n"
    "         --current COL [--drive swing|hoist|crowd] [--dt SECONDS] [--input-from-row]\n"
    "Output-error (maximum-likelihood) fit of the drive model w' = -a22 w + a23 i,\n"
    "i' = -a32 w - a33 i + b3 v (thesis Sec. 7.3) to a record of the drive moving\n"
    "freely (--dt: the rows' interval, default 0.01 s), started from the model's\n"
    "own coefficients of that drive. A row's voltage is taken as the one applied over\n"
    "the interval that ends at the row, as the recorder and `simulate` write it (the\n"
    "state after a step with the input that drove it); --input-from-row: it is held\n"
    "from the row to the next instead. Output: JSON {theta: [a22, a23, a32, a33, b3],\n"
    "se, ci95, sigma_w, sigma_i}.\n";

static int identify_mle(sh_cli *c, const run_source *src, const char *vc, const char *wc,
                        const char *ic, int drive, double dt, int input_from_row)
{
    const char *names[3] = {vc, wc, ic};
    double *cols[3];
    char err[256];
    int n = run_columns(src, names, 3, cols, err, sizeof err);
    if (n < 0)
        return sh_fail(c, "%s", err);
    if (sh_finalize(c)) {
        for (int k = 0; k < 3; k++)
            free(cols[k]);
        return 2;
    }
    const fs_sh_motor *m = &c->p.motor[drive];
    const double th0[5] = {m->a22, m->a23, m->a32, m->a33, m->b3};
    fs_motor_oe_fit fit;
    int sub = (int)ceil(dt / 1e-3);
    /* The fit holds v[k] over [t_k, t_k+1]; a recorded row k carries the
     * voltage of [t_k-1, t_k], so row k + 1's is the one held from row k. */
    const int shift = input_from_row ? 0 : 1;
    int rc = n - shift < 2 ? -1
                           : fs_motor_oe_identify(cols[0] + shift, cols[1], cols[2], n - shift, dt,
                                                  sub < 1 ? 1 : sub, th0, &fit);
    for (int k = 0; k < 3; k++)
        free(cols[k]);
    if (rc != 0)
        return sh_fail(c, "the output-error fit did not converge");
    printf("{\"theta\": [");
    for (int k = 0; k < 5; k++)
        printf("%s%.10g", k ? ", " : "", fit.theta[k]);
    printf("], \"se\": [");
    for (int k = 0; k < 5; k++)
        printf("%s%.4g", k ? ", " : "", fit.se[k]);
    printf("], \"ci95\": [");
    for (int k = 0; k < 5; k++)
        printf("%s[%.10g, %.10g]", k ? ", " : "", fit.theta[k] - 1.96 * fit.se[k],
               fit.theta[k] + 1.96 * fit.se[k]);
    printf("], \"sigma_w\": %.6g, \"sigma_i\": %.6g, \"iterations\": %d}\n", fit.sigma_w,
           fit.sigma_i, fit.iterations);
    return 0;
}

static const struct option identify_options[] = {
    SOURCE_OPTIONS,
    {"mle", no_argument, NULL, OPT_MLE},
    {"input-from-row", no_argument, NULL, OPT_INPUT_FROM_ROW},
    {"voltage", required_argument, NULL, OPT_VOLTAGE},
    {"speed", required_argument, NULL, OPT_SPEED},
    {"current", required_argument, NULL, OPT_CURRENT},
    {"drive", required_argument, NULL, OPT_DRIVE},
    {"output", required_argument, NULL, OPT_OUTPUT},
    {"na", required_argument, NULL, OPT_NA},
    {"nb", required_argument, NULL, OPT_NB},
    {"nk", required_argument, NULL, OPT_NK},
    {NULL, 0, NULL, 0},
};

int sh_verb_identify(sh_cli *c, int argc, char **argv)
{
    const char *in = NULL, *outc = NULL, *vc = NULL, *wc = NULL, *ic = NULL;
    run_source src = {0};
    double na = 3, nb = 3, nk = 1, dt = 0.01;
    int mle = 0, drive = 1, input_from_row = 0;
    fs_cli_parser g;
    if (fs_cli_begin(&g, "fieldsim-model shovel identify", argc, argv, NULL, identify_options,
                     NULL))
        return 2;
    for (int id; (id = fs_cli_next(&g)) != FS_CLI_END;) {
        const char *v = g.arg;
        int r = source_option(c, id, v, &src);
        if (r < 0)
            return 2;
        if (r)
            continue;
        switch (id) {
        case FS_CLI_HELP:
            fputs(identify_help, stdout);
            return 0;
        case OPT_MLE:
            mle = 1;
            break;
        case OPT_INPUT_FROM_ROW:
            input_from_row = 1;
            break;
        case OPT_VOLTAGE:
            vc = v;
            break;
        case OPT_SPEED:
            wc = v;
            break;
        case OPT_CURRENT:
            ic = v;
            break;
        case OPT_DRIVE:
            if (!strcmp(v, "swing"))
                drive = 0;
            else if (!strcmp(v, "hoist"))
                drive = 1;
            else if (!strcmp(v, "crowd"))
                drive = 2;
            else
                return sh_fail(c, "--drive swing|hoist|crowd, not '%s'", v);
            break;
        case OPT_DT:
            if (sh_number(c, "--dt", v, 1e-6, 10, &dt))
                return 2;
            src.dt_given = 1;
            break;
        case OPT_INPUT:
            in = v;
            break;
        case OPT_OUTPUT:
            outc = v;
            break;
        case OPT_NA:
            if (sh_number(c, "--na", v, 0, FS_ARX_MAX, &na))
                return 2;
            break;
        case OPT_NB:
            if (sh_number(c, "--nb", v, 1, FS_ARX_MAX, &nb))
                return 2;
            break;
        case OPT_NK:
            if (sh_number(c, "--nk", v, 0, 100, &nk))
                return 2;
            break;
        default: /* FS_CLI_USAGE, printed */
            return 2;
        }
    }
    if (mle) {
        if (!src.path || !vc || !wc || !ic)
            return sh_fail(
                c, "--mle needs --csv, --voltage, --speed and --current (--mcap for a recording)");
        if (run_interval(c, &src, &dt))
            return 2;
        return identify_mle(c, &src, vc, wc, ic, drive, dt, input_from_row);
    }
    if (!src.path || !in || !outc)
        return sh_fail(c, "--csv, --input and --output are required (--mcap for a recording)");
    const char *names[2] = {in, outc};
    double *cols[2];
    char err[256];
    int n = run_columns(&src, names, 2, cols, err, sizeof err);
    if (n < 0)
        return sh_fail(c, "%s", err);
    fs_arx_fit fit;
    int rc = fs_arx_identify(cols[0], cols[1], n, (int)na, (int)nb, (int)nk, &fit);
    free(cols[0]);
    free(cols[1]);
    if (rc != 0)
        return sh_fail(c, "no fit (too few rows for the orders, or a singular regression)");
    printf("{\"na\": %d, \"nb\": %d, \"nk\": %d, \"n\": %d, \"sigma\": %.10g", fit.na, fit.nb,
           fit.nk, fit.n_used, fit.sigma);
    const char *keys[2] = {"a", "b"};
    for (int s = 0; s < 2; s++) {
        const int m = s ? fit.nb : fit.na;
        const double *v = s ? fit.b : fit.a, *se = s ? fit.b_se : fit.a_se;
        printf(", \"%s\": [", keys[s]);
        for (int i = 0; i < m; i++)
            printf("%s%.10g", i ? ", " : "", v[i]);
        printf("], \"%s_se\": [", keys[s]);
        for (int i = 0; i < m; i++)
            printf("%s%.4g", i ? ", " : "", se[i]);
        printf("], \"%s_ci95\": [", keys[s]);
        for (int i = 0; i < m; i++)
            printf("%s[%.10g, %.10g]", i ? ", " : "", v[i] - 1.96 * se[i], v[i] + 1.96 * se[i]);
        printf("]");
    }
    printf("}\n");
    return 0;
}

static const char spectrum_help[] =
    "usage: fieldsim-model shovel spectrum --csv FILE --column COL [options]\n"
    "FILE is CSV or an MCAP recording (--mcap, --instance ID; see identify --help).\n"
    "Spectra of a recorded signal (shovel thesis Sec. 8.2): SPA (Blackman-Tukey,\n"
    "Hamming lag window) and ETFE (|Y/U| with --input, else the periodogram).\n"
    "  --input COL     input signal for the ETFE\n"
    "  --lag M         SPA lag window (default 150, the thesis's)\n"
    "  --dt SECONDS    sample interval (default 0.01, or a recording's own)\n"
    "  --dig COL       also the diggability indices (Eq. 9.75-9.76) of the hoist\n"
    "                  and crowd: COL is the phase column, rows with value 1 (dig)\n"
    "                  are used; needs voltage_reported[1], current_reported[1],\n"
    "                  voltage_reported[2], current_reported[2]\n"
    "Output: CSV f,spa,etfe (SPA on the ETFE's frequency grid); with --dig a\n"
    "first line '# hdi=... cdi=... hvdi=... hcdi=... cvdi=... ccdi=...'.\n";

static const struct option spectrum_options[] = {
    SOURCE_OPTIONS,
    {"column", required_argument, NULL, OPT_COLUMN},
    {"dig", required_argument, NULL, OPT_DIG},
    {"lag", required_argument, NULL, OPT_LAG},
    {NULL, 0, NULL, 0},
};

int sh_verb_spectrum(sh_cli *c, int argc, char **argv)
{
    const char *colname = NULL, *in = NULL, *dig = NULL;
    run_source src = {0};
    double lag = 150, dt = 0.01;
    fs_cli_parser g;
    if (fs_cli_begin(&g, "fieldsim-model shovel spectrum", argc, argv, NULL, spectrum_options,
                     NULL))
        return 2;
    for (int id; (id = fs_cli_next(&g)) != FS_CLI_END;) {
        const char *v = g.arg;
        int r = source_option(c, id, v, &src);
        if (r < 0)
            return 2;
        if (r)
            continue;
        switch (id) {
        case FS_CLI_HELP:
            fputs(spectrum_help, stdout);
            return 0;
        case OPT_COLUMN:
            colname = v;
            break;
        case OPT_INPUT:
            in = v;
            break;
        case OPT_DIG:
            dig = v;
            break;
        case OPT_LAG:
            if (sh_number(c, "--lag", v, 1, 1e6, &lag))
                return 2;
            break;
        case OPT_DT:
            if (sh_number(c, "--dt", v, 1e-9, 1e3, &dt))
                return 2;
            src.dt_given = 1;
            break;
        default: /* FS_CLI_USAGE, printed */
            return 2;
        }
    }
    if (!src.path || !colname)
        return sh_fail(c, "--csv and --column are required (--mcap for a recording)");
    if (run_interval(c, &src, &dt))
        return 2;
    const char *names[7] = {colname, in ? in : colname};
    int nn = 2;
    if (dig) {
        names[2] = dig, names[3] = "voltage_reported[1]", names[4] = "current_reported[1]";
        names[5] = "voltage_reported[2]", names[6] = "current_reported[2]";
        nn = 7;
    }
    double *cols[7];
    char err[256];
    int n = run_columns(&src, names, nn, cols, err, sizeof err);
    if (n < 0)
        return sh_fail(c, "%s", err);
    int rc = 0;
    const int M = (int)lag;
    if (n < 4 || M >= n) {
        rc = sh_fail(c, "%d rows: too few for lag %d", n, M);
        goto done;
    }
    if (dig) {
        /* the indices over the rows of the last dig (contiguous phase = 1, FS_SH_PHASE_DIG) */
        int end = -1, start = -1;
        for (int k = n - 1; k >= 0 && start < 0; k--) {
            if (cols[2][k] == 1.0 && end < 0)
                end = k;
            if (end >= 0 && (k == 0 || cols[2][k - 1] != 1.0))
                start = k;
        }
        if (end < 0) {
            rc = sh_fail(c, "no dig rows (phase = 1) in %s", src.path);
            goto done;
        }
        const int m = end - start + 1;
        double idx[4];
        for (int j = 0; j < 4; j++)
            idx[j] = fs_dig_index(cols[3 + j] + start, m, dt);
        printf("# hdi=%.6g cdi=%.6g hvdi=%.6g hcdi=%.6g cvdi=%.6g ccdi=%.6g rows=%d\n",
               idx[0] * idx[1], idx[2] * idx[3], idx[0], idx[1], idx[2], idx[3], m);
    }
    {
        int nfft = 1;
        while (nfft < n)
            nfft *= 2;
        if (nfft < 2 * M)
            nfft = 2 * M;
        double *spa = malloc(sizeof(double) * (size_t)(nfft / 2 + 1));
        double *et = malloc(sizeof(double) * (size_t)(n / 2 + 1));
        if (!spa || !et || fs_spa_psd(cols[0], n, dt, M, nfft, spa) ||
            fs_etfe(in ? cols[1] : NULL, cols[0], n, dt, et)) {
            free(spa);
            free(et);
            rc = sh_fail(c, "spectrum failed");
            goto done;
        }
        printf("f,spa,etfe\n");
        for (int j = 0; j <= n / 2; j++) {
            const double f = j / (n * dt);
            /* SPA on this grid: nearest of its own bins (it is smooth on 1/(M dt)) */
            int js = (int)lround(f * nfft * dt);
            if (js > nfft / 2)
                js = nfft / 2;
            printf("%.8g,%.8g,%.8g\n", f, spa[js], et[j]);
        }
        free(spa);
        free(et);
    }
done:
    for (int i = 0; i < nn; i++)
        free(cols[i]);
    return rc;
}
