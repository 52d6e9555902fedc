/* fieldsim-model — offline uses of the model library: simulate, inverse
 * dynamics, profiles, valve sizing, URDF export, benchmarks. */
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "fs_version.h"

static void usage(FILE *f)
{
    fprintf(f, "usage: fieldsim-model <forwarder|shovel> <verb> [options]\n"
               "       fieldsim-model <machine> --help   lists the verbs of a machine\n"
               "       fieldsim-model replay FILE.mcap [--instance ID] [--check]\n"
               "       fieldsim-model score FILE.mcap --exercise FILE.json [--instance ID]\n"
               "       fieldsim-model report FILE.mcap --exercise FILE.json --html OUT.html "
               "[--json OUT.json]\n"
               "       fieldsim-model exercise check FILE.json...\n"
               "       fieldsim-model exercise run FILE.json --record OUT.mcap "
               "[--operator good|careless]\n");
}

int main(int argc, char **argv)
{
    /* only as the first argument: "fieldsim-model forwarder --help" is the
     * machine's own help */
    if (argc >= 2 && (!strcmp(argv[1], "--version") || !strcmp(argv[1], "-V"))) {
        FS_PRINT_VERSION("fieldsim-model");
        return 0;
    }
    if (argc < 2 || !strcmp(argv[1], "--help") || !strcmp(argv[1], "-h")) {
        usage(argc < 2 ? stderr : stdout);
        return argc < 2 ? 2 : 0;
    }
    if (!strcmp(argv[1], "forwarder"))
        return forwarder_cli(argc - 1, argv + 1);
    if (!strcmp(argv[1], "shovel"))
        return shovel_cli(argc - 1, argv + 1);
    if (!strcmp(argv[1], "replay"))
        return replay_cli(argc - 1, argv + 1);
    if (!strcmp(argv[1], "score"))
        return score_cli(argc - 1, argv + 1);
    if (!strcmp(argv[1], "report"))
        return report_cli(argc - 1, argv + 1);
    if (!strcmp(argv[1], "exercise"))
        return exercise_cli(argc - 1, argv + 1);
    fprintf(stderr, "fieldsim-model: unknown machine '%s' (expected forwarder or shovel)\n",
            argv[1]);
    return 2;
}
