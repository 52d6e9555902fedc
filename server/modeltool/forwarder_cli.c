/* forwarder_cli.c — placeholder until the forwarder verbs land: says so and fails. */
#include <stdio.h>

#include "cli.h"

int forwarder_cli(int argc, char **argv)
{
    (void)argc, (void)argv;
    fprintf(stderr, "fieldsim-model: the forwarder verbs are not built yet\n");
    return 1;
}
