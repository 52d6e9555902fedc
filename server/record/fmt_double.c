/* fmt_double.c — fast "%.17g" (fmt_double.h).
 *
 * v = a · 10^k with a in [1, 10): the 17 digits are round(|v| · 10^(16−k)),
 * an integer in [10^16, 10^17). With 10^n exact in long double (5^n < 2^64
 * for n <= 27) the scaling is one multiplication or division, rounded once
 * to 64 bits: a relative error below 2^-64, i.e. under 0.006 of the last
 * digit. Seventeen digits read back to the same double as long as the
 * decimal error stays under half a binary ulp, which leaves at least 0.055
 * of the last digit beyond the rounding's 0.5 — ten times the scaling
 * error. */
#include "fmt_double.h"

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

/* 10^0 .. 10^27, each exact in a 64-bit mantissa. */
static const long double P10[28] = {1e0L,  1e1L,  1e2L,  1e3L,  1e4L,  1e5L,  1e6L,
                                    1e7L,  1e8L,  1e9L,  1e10L, 1e11L, 1e12L, 1e13L,
                                    1e14L, 1e15L, 1e16L, 1e17L, 1e18L, 1e19L, 1e20L,
                                    1e21L, 1e22L, 1e23L, 1e24L, 1e25L, 1e26L, 1e27L};

int fs_fmt_u64(unsigned long long v, char out[24])
{
    char t[24];
    int n = 0;
    do {
        t[n++] = (char)('0' + v % 10);
        v /= 10;
    } while (v);
    for (int i = 0; i < n; i++)
        out[i] = t[n - 1 - i];
    out[n] = 0;
    return n;
}

/* round(a · 10^s) in long double. */
static long double scaled(double a, int s)
{
    return s >= 0 ? (long double)a * P10[s] : (long double)a / P10[-s];
}

static int fallback(double v, char *out)
{
    return snprintf(out, FS_FMT_DOUBLE_MAX, "%.17g", v);
}

int fs_fmt_double(double v, char out[FS_FMT_DOUBLE_MAX])
{
    if (LDBL_MANT_DIG < 64 || !isfinite(v))
        return fallback(v, out);
    if (v == 0.0) {
        memcpy(out, signbit(v) ? "-0" : "0", signbit(v) ? 3 : 2);
        return signbit(v) ? 2 : 1;
    }
    double a = fabs(v);
    if (!(a >= 1e-10 && a < 1e43))
        return fallback(v, out);
    int e2;
    frexp(a, &e2); /* a in [2^(e2-1), 2^e2) */
    /* floor(log10(2^(e2-1))): k or one below it */
    int k = (int)floor((e2 - 1) * 0.30102999566398119521);
    /* 10^(16-k) must stay in the table, also after the correction below */
    if (16 - k > 26 || 16 - k < -26)
        return fallback(v, out);
    long double d = scaled(a, 16 - k);
    if (d >= 1e17L) {
        k++;
        d = scaled(a, 16 - k);
    } else if (d < 1e16L) { /* never by the bound above; kept for safety */
        k--;
        d = scaled(a, 16 - k);
    }
    uint64_t m = (uint64_t)llroundl(d);
    if (m >= 100000000000000000ull) { /* rounded up to 10^17 */
        m /= 10;
        k++;
    }
    char dig[17];
    for (int i = 16; i >= 0; i--) {
        dig[i] = (char)('0' + m % 10);
        m /= 10;
    }
    int nd = 17;
    while (nd > 1 && dig[nd - 1] == '0')
        nd--;
    int n = 0;
    if (v < 0)
        out[n++] = '-';
    if (k < -4 || k >= 17) {
        out[n++] = dig[0];
        if (nd > 1) {
            out[n++] = '.';
            memcpy(out + n, dig + 1, (size_t)nd - 1);
            n += nd - 1;
        }
        out[n++] = 'e';
        out[n++] = k < 0 ? '-' : '+';
        int x = k < 0 ? -k : k;
        if (x >= 100)
            out[n++] = (char)('0' + x / 100);
        out[n++] = (char)('0' + x / 10 % 10);
        out[n++] = (char)('0' + x % 10);
    } else if (k >= 0) {
        memcpy(out + n, dig, (size_t)k + 1); /* integer part */
        n += k + 1;
        if (nd > k + 1) {
            out[n++] = '.';
            memcpy(out + n, dig + k + 1, (size_t)(nd - k - 1));
            n += nd - k - 1;
        }
    } else {
        out[n++] = '0';
        out[n++] = '.';
        for (int i = 0; i < -k - 1; i++)
            out[n++] = '0';
        memcpy(out + n, dig, (size_t)nd);
        n += nd;
    }
    out[n] = 0;
    return n;
}
