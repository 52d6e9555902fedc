/* fs_test.h — shared helpers for cmocka tests: relative/absolute tolerance
 * checks that print both numbers when they fail. */
#ifndef FS_TEST_H
#define FS_TEST_H

#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include <cmocka.h>

/* |got - want| <= tol * max(|want|, floor). */
#define assert_close_rel(got, want, tol, floor_)                                                 \
    do {                                                                                       \
        double g_ = (got), w_ = (want);                                                        \
        double s_ = fabs(w_) > (floor_) ? fabs(w_) : (floor_);                                 \
        if (!(fabs(g_ - w_) <= (tol) * s_))                                                    \
            fail_msg("%s = %.12g, expected %.12g (rel tol %g)", #got, g_, w_, (double)(tol)); \
    } while (0)

#define assert_close_abs(got, want, tol)                                                       \
    do {                                                                                       \
        double g_ = (got), w_ = (want);                                                        \
        if (!(fabs(g_ - w_) <= (tol)))                                                         \
            fail_msg("%s = %.12g, expected %.12g (abs tol %g)", #got, g_, w_, (double)(tol)); \
    } while (0)

#endif
