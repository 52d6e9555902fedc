/* replay_cli.c — `fieldsim-model replay FILE.mcap [--instance ID] [--check]`:
 * re-simulate recorded instances (server/record/replay.h) and, with
 * --check, verify that every recorded state is reproduced bit for bit.
 * Exit status: 0 reproduced (or replayed), 1 a state differed, 2 usage or
 * an unreadable / inconsistent recording. */
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catalog.h"
#include "cli.h"
#include "replay.h"

static void usage(FILE *f)
{
    fprintf(f,
            "usage: fieldsim-model replay FILE.mcap [--instance ID] [--check]\n"
            "  re-simulate a recording from its params, initial state, commands and resets\n"
            "  --instance ID  only this instance (default: every instance in the file)\n"
            "  --check        compare every recorded state bit for bit (exit 1 if one differs)\n");
}

static int replay_one(const char *path, uint32_t id, int check)
{
    char err[300];
    fs_replay *rp = fs_replay_load(path, id, fs_catalog_find, err, sizeof err);
    if (!rp) {
        fprintf(stderr, "fieldsim-model replay: %s\n", err);
        return 2;
    }
    fs_replay_report rep;
    int rc = fs_replay_run(rp, check, &rep, err, sizeof err);
    fs_replay_free(rp);
    if (rc != 0) {
        fprintf(stderr, "fieldsim-model replay: instance %u: %s\n", id, err);
        return 2;
    }
    double sps = rep.wall_s > 0 ? (double)rep.steps / rep.wall_s : 0;
    printf("instance %u (%s): %llu steps (%.3f s simulated), %llu commands, %llu resets, "
           "%llu states",
           rep.instance, rep.machine, (unsigned long long)rep.steps, rep.sim_s,
           (unsigned long long)rep.commands, (unsigned long long)rep.resets,
           (unsigned long long)rep.states);
    if (check)
        printf(", %llu bit-identical", (unsigned long long)rep.states_matched);
    printf("; %.0f steps/s (%.0fx real time)%s\n", sps,
           rep.wall_s > 0 ? rep.sim_s / rep.wall_s : 0.0,
           rep.truncated ? "; the file ends early (a crash): replayed up to its last chunk" : "");
    if (check && rep.mismatch) {
        printf("instance %u: MISMATCH: the state at step %llu differs from the recording\n",
               rep.instance, (unsigned long long)rep.first_mismatch_step);
        return 1;
    }
    return 0;
}

int replay_cli(int argc, char **argv)
{
    static const struct option opts[] = {{"instance", required_argument, NULL, 'i'},
                                         {"check", no_argument, NULL, 'c'},
                                         {"help", no_argument, NULL, 'h'},
                                         {NULL, 0, NULL, 0}};
    unsigned long id = 0;
    int check = 0, c;
    optind = 1;
    while ((c = getopt_long(argc, argv, "i:ch", opts, NULL)) != -1) {
        switch (c) {
        case 'i': {
            char *end;
            id = strtoul(optarg, &end, 10);
            if (*end || id == 0 || id > UINT32_MAX) {
                fprintf(stderr, "fieldsim-model replay: --instance wants an instance id > 0\n");
                return 2;
            }
            break;
        }
        case 'c':
            check = 1;
            break;
        case 'h':
            usage(stdout);
            return 0;
        default:
            usage(stderr);
            return 2;
        }
    }
    if (optind != argc - 1) {
        usage(stderr);
        return 2;
    }
    const char *path = argv[optind];
    if (id)
        return replay_one(path, (uint32_t)id, check);
    char err[300];
    uint32_t ids[256];
    int n = fs_replay_instances(path, ids, 256, err, sizeof err);
    if (n < 0) {
        fprintf(stderr, "fieldsim-model replay: %s\n", err);
        return 2;
    }
    if (n == 0) {
        fprintf(stderr, "fieldsim-model replay: %s holds no recorded instance\n", path);
        return 2;
    }
    int worst = 0;
    for (int i = 0; i < n && i < 256; i++) {
        int rc = replay_one(path, ids[i], check);
        worst = rc > worst ? rc : worst;
    }
    return worst;
}
