/* test_cart.h — a tiny machine for the gateway tests: a cart on a line
 * pushed by a force, with a brake event and a two-element set-point. Its
 * behaviour is simple enough that a test can predict it (the cart moves in
 * the direction it is pushed; a brake event stops it). */
#ifndef FS_TEST_CART_H
#define FS_TEST_CART_H

#include "model.h"

typedef struct {
    double mass;    /* kg */
    double damping; /* N s/m */
} test_cart_params;

typedef struct {
    double x, v;
    uint32_t brakes_seen;
} test_cart_state;

typedef struct {
    double force;     /* N */
    double target[2]; /* m, only echoed: exercises array fields */
    uint32_t brake;   /* event counter */
} test_cart_command;

typedef struct {
    double x, v, force;
    double target[2];
    uint32_t brakes;
} test_cart_obs;

extern const fs_model test_cart_model;

#endif
