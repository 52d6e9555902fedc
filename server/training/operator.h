/* operator.h — scripted operators for exercises: a "good" one (the
 * machine's own controllers: the shovel's autopilot, the forwarder's
 * set-point joystick steered by a gentle proportional law, or its
 * Cartesian tip-velocity mode towards the zones) and a "careless" one
 * (full deflections, bang-bang, random jerks from a seeded generator).
 * They stand in for trainees in tests and demos: a scoring that cannot tell
 * them apart is wrong.
 *
 * Pure: the command is a function of the exercise, the latest observation,
 * the time and the operator's own small state (plain struct).
 * Threading: one operator per thread.
 */
#ifndef FS_OPERATOR_H
#define FS_OPERATOR_H

#include <stdint.h>

#include "exercise.h"

typedef enum { FS_OPERATOR_GOOD, FS_OPERATOR_CARELESS } fs_operator_kind;

typedef struct fs_operator {
    fs_operator_kind kind;
    uint64_t rng;       /* xorshift state (careless) */
    double next_change; /* careless: when the random jerk changes [s] */
    double jerk[3];
} fs_operator;

/* Parse "good" / "careless". Returns 0 or -1. */
int fs_operator_parse(const char *name, fs_operator_kind *kind);

void fs_operator_init(fs_operator *op, fs_operator_kind kind, uint64_t seed);

/* The command to send now, from t [s since the start], the latest
 * observation, the zones reached so far (what a trainee sees on the
 * station) and the command in force (modified in place). Returns 0, or -1
 * when the operator does not know this machine/task. */
int fs_operator_command(fs_operator *op, const fs_exercise *ex, double t, const void *obs,
                        unsigned zones_reached, void *command);

#endif
