/* fmt_double.h — doubles as JSON number text with 17 significant digits,
 * the text printf's "%.17g" writes, fast.
 *
 * Every recorded state is ~100 numbers, and glibc's printf spends ~2800
 * instructions on each one (exact multi-precision arithmetic): 80 % of the
 * recorder's cost per message (callgrind, docs/recording.md). Debian has no
 * C library for fast exact number text (double-conversion is C++), hence
 * this. Pure; any thread.
 */
#ifndef FS_FMT_DOUBLE_H
#define FS_FMT_DOUBLE_H

/* Longest text written, with the terminating NUL. */
#define FS_FMT_DOUBLE_MAX 32

/* Write finite v into out (NUL-terminated) in the layout of "%.17g": 17
 * significant digits, trailing zeros and a bare point dropped, fixed
 * notation for decimal exponents -4..16, else d.ddde±XX. The text reads
 * back (strtod) to v bit for bit. The digits are those of v scaled by a
 * power of ten in long double (64-bit mantissa) and rounded, so a value
 * whose exact digits lie within 0.006 of the last digit's half-way point
 * may get the other neighbour of printf's correctly rounded last digit
 * (about 0.15 % of values): both read back to v (17 digits leave a margin
 * of ten times that error). Outside |v| in
 * [1e-10, 1e43), on targets whose long double has fewer than 64 mantissa
 * bits, and for non-finite v, printf itself writes the text. Returns the
 * length. */
int fs_fmt_double(double v, char out[FS_FMT_DOUBLE_MAX]);

/* Unsigned integers in decimal (no printf). Returns the length. */
int fs_fmt_u64(unsigned long long v, char out[24]);

#endif
