/* shovel_cli.c — placeholder until the shovel verbs land: says so and fails. */
#include <stdio.h>

#include "cli.h"

int shovel_cli(int argc, char **argv)
{
    (void)argc, (void)argv;
    fprintf(stderr, "fieldsim-model: the shovel verbs are not built yet\n");
    return 1;
}
