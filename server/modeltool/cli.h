/* cli.h — the verbs of fieldsim-model, one entry point per machine.
 * Each returns the process exit status (0 ok, 1 runtime error, 2 usage or bad
 * input) and prints a one-line error naming the problem on stderr. */
#ifndef FS_CLI_H
#define FS_CLI_H

int forwarder_cli(int argc, char **argv); /* argv[0] = "forwarder" */
int shovel_cli(int argc, char **argv);    /* argv[0] = "shovel" */
/* fieldsim-model replay FILE.mcap ... (argv[0] = "replay"; replay_cli.c) */
int replay_cli(int argc, char **argv);
/* fieldsim-model score FILE.mcap --exercise FILE.json, fieldsim-model
 * exercise check|run ... (training_cli.c) */
int score_cli(int argc, char **argv);
int report_cli(int argc, char **argv);
int exercise_cli(int argc, char **argv);

#endif
