/* fw_terrain.c — level, plane and height-field ground (fw_terrain.h).
 *
 * The PGM and CSV readers are hand-written: a few dozen lines for two
 * trivial formats, where a library (netpbm) would add a dependency to the
 * model library for one call at load time. */
#include "fw_terrain.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Bilinear height in terrain coordinates and its gradient there. */
static void grid_height(const fs_fw_terrain *t, double X, double Y, double *h, double *hX,
                        double *hY)
{
    const double u = X / t->cell, v = Y / t->cell;
    const int nx = t->nx, ny = t->ny;
    /* Beyond the edges the border heights continue flat. */
    double uc = fmin(fmax(u, 0.0), (double)(nx - 1)), vc = fmin(fmax(v, 0.0), (double)(ny - 1));
    int i = (int)uc, j = (int)vc;
    if (i > nx - 2)
        i = nx > 1 ? nx - 2 : 0;
    if (j > ny - 2)
        j = ny > 1 ? ny - 2 : 0;
    const int i1 = nx > 1 ? i + 1 : i, j1 = ny > 1 ? j + 1 : j;
    const double fu = uc - i, fv = vc - j;
    const double h00 = t->h[j * nx + i], h10 = t->h[j * nx + i1];
    const double h01 = t->h[j1 * nx + i], h11 = t->h[j1 * nx + i1];
    *h = (1 - fv) * ((1 - fu) * h00 + fu * h10) + fv * ((1 - fu) * h01 + fu * h11);
    const int inside_u = u > 0.0 && u<nx - 1, inside_v = v> 0.0 && v < ny - 1;
    *hX = inside_u ? ((1 - fv) * (h10 - h00) + fv * (h11 - h01)) / t->cell : 0.0;
    *hY = inside_v ? ((1 - fu) * (h01 - h00) + fu * (h11 - h10)) / t->cell : 0.0;
}

int fs_fw_terrain_finalize(fs_fw_terrain *t, char *err, size_t errlen)
{
    if (t->kind < FS_FW_GROUND_LEVEL || t->kind > FS_FW_GROUND_GRID) {
        snprintf(err, errlen, "ground must be level, plane or grid");
        return -1;
    }
    if (t->kind == FS_FW_GROUND_GRID && (t->nx < 1 || t->ny < 1)) {
        snprintf(err, errlen, "ground = grid needs a height field (terrain_grid or a file)");
        return -1;
    }
    t->cyaw = cos(t->place_yaw), t->syaw = sin(t->place_yaw);
    t->gx = t->gy = t->h0 = 0.0;
    if (t->kind == FS_FW_GROUND_PLANE) {
        const double tb = tan(t->slope);
        t->gx = tb * cos(t->heading - t->place_yaw);
        t->gy = tb * sin(t->heading - t->place_yaw);
    } else if (t->kind == FS_FW_GROUND_GRID) {
        double hx, hy;
        grid_height(t, t->place_x, t->place_y, &t->h0, &hx, &hy);
    }
    return 0;
}

void fs_fw_terrain_height(const fs_fw_terrain *t, double x, double y, double *h, double *hx,
                          double *hy)
{
    if (t->kind == FS_FW_GROUND_PLANE) {
        *h = t->gx * x + t->gy * y, *hx = t->gx, *hy = t->gy;
        return;
    }
    if (t->kind != FS_FW_GROUND_GRID) {
        *h = *hx = *hy = 0.0;
        return;
    }
    const double X = t->place_x + t->cyaw * x - t->syaw * y;
    const double Y = t->place_y + t->syaw * x + t->cyaw * y;
    double hX, hY;
    grid_height(t, X, Y, h, &hX, &hY);
    *h -= t->h0;
    /* Chain rule back to the machine frame. */
    *hx = hX * t->cyaw + hY * t->syaw;
    *hy = -hX * t->syaw + hY * t->cyaw;
}

int fs_fw_terrain_parse_csv(fs_fw_terrain *t, const char *text, char *err, size_t errlen)
{
    int nx = 0, ny = 0, col = 0;
    const char *s = text;
    for (;;) {
        while (*s == ' ' || *s == '\t' || *s == '\r')
            s++;
        if (*s == '\0' || *s == '\n' || *s == ';') {
            if (col > 0) {
                if (ny == 0)
                    nx = col;
                else if (col != nx) {
                    snprintf(err, errlen, "terrain grid: row %d has %d values, row 0 has %d", ny,
                             col, nx);
                    return -1;
                }
                ny++;
                col = 0;
            }
            if (*s == '\0')
                break;
            s++;
            continue;
        }
        if (*s == '#') { /* comment to the end of the line */
            while (*s && *s != '\n')
                s++;
            continue;
        }
        errno = 0;
        char *end;
        double v = strtod(s, &end);
        if (end == s || errno || !isfinite(v) || fabs(v) > 1e4) {
            snprintf(err, errlen, "terrain grid: bad height at row %d, column %d", ny, col);
            return -1;
        }
        if (col >= FS_FW_TERRAIN_MAX || ny >= FS_FW_TERRAIN_MAX) {
            snprintf(err, errlen, "terrain grid: at most %d x %d nodes", FS_FW_TERRAIN_MAX,
                     FS_FW_TERRAIN_MAX);
            return -1;
        }
        /* Row-major with the row stride of the final width: rows after the
         * first are checked against it, so store at [ny * width + col] once
         * the width is known (row 0 sets it). */
        t->h[ny * FS_FW_TERRAIN_MAX + col] = (float)v;
        col++;
        s = end;
        while (*s == ' ' || *s == '\t')
            s++;
        if (*s == ',')
            s++;
    }
    if (nx < 1 || ny < 1) {
        snprintf(err, errlen, "terrain grid: no heights");
        return -1;
    }
    /* Compact from stride FS_FW_TERRAIN_MAX to stride nx (rows only move
     * forward, so in place is safe). */
    for (int j = 0; j < ny; j++)
        memmove(&t->h[j * nx], &t->h[j * FS_FW_TERRAIN_MAX], sizeof(float) * (size_t)nx);
    t->nx = nx, t->ny = ny;
    return 0;
}

/* Next PGM header token (skipping whitespace and # comments). */
static int pgm_int(FILE *f, long *out)
{
    int ch;
    for (;;) {
        ch = fgetc(f);
        if (ch == '#')
            while (ch != '\n' && ch != EOF)
                ch = fgetc(f);
        if (ch == EOF)
            return -1;
        if (ch != ' ' && ch != '\t' && ch != '\r' && ch != '\n')
            break;
    }
    long v = 0;
    int digits = 0;
    while (ch >= '0' && ch <= '9' && digits < 9) {
        v = 10 * v + (ch - '0');
        digits++;
        ch = fgetc(f);
    }
    if (!digits)
        return -1;
    *out = v;
    return 0; /* the one whitespace after the token is consumed */
}

static int load_pgm(fs_fw_terrain *t, FILE *f, int binary, char *err, size_t errlen)
{
    long w, h, maxv;
    if (pgm_int(f, &w) || pgm_int(f, &h) || pgm_int(f, &maxv) || w < 1 || h < 1 || maxv < 1 ||
        maxv > 65535) {
        snprintf(err, errlen, "terrain PGM: bad header");
        return -1;
    }
    if (w > FS_FW_TERRAIN_MAX || h > FS_FW_TERRAIN_MAX) {
        snprintf(err, errlen, "terrain PGM: %ldx%ld is larger than %d x %d", w, h,
                 FS_FW_TERRAIN_MAX, FS_FW_TERRAIN_MAX);
        return -1;
    }
    for (long k = 0; k < w * h; k++) {
        long v;
        if (binary) {
            int a = fgetc(f), b = maxv > 255 ? fgetc(f) : 0;
            if (a == EOF || b == EOF) {
                snprintf(err, errlen, "terrain PGM: short data");
                return -1;
            }
            v = maxv > 255 ? (a << 8 | b) : a;
        } else if (pgm_int(f, &v)) {
            snprintf(err, errlen, "terrain PGM: short data");
            return -1;
        }
        t->h[k] = (float)(v * t->scale);
    }
    t->nx = (int)w, t->ny = (int)h;
    return 0;
}

int fs_fw_terrain_load_file(fs_fw_terrain *t, const char *path, char *err, size_t errlen)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        snprintf(err, errlen, "terrain file %s: %s", path, strerror(errno));
        return -1;
    }
    char magic[2] = {0, 0};
    int rc;
    if (fread(magic, 1, 2, f) == 2 && magic[0] == 'P' && (magic[1] == '2' || magic[1] == '5')) {
        rc = load_pgm(t, f, magic[1] == '5', err, errlen);
    } else {
        /* CSV: at most 64 rows of 64 numbers of a few dozen bytes each. */
        static const size_t cap = 256 * 1024;
        char *buf = malloc(cap + 1);
        if (!buf) {
            fclose(f);
            snprintf(err, errlen, "out of memory");
            return -1;
        }
        rewind(f);
        size_t n = fread(buf, 1, cap + 1, f);
        buf[n > cap ? cap : n] = '\0';
        if (n > cap) {
            snprintf(err, errlen, "terrain file %s: larger than %zu bytes", path, cap);
            rc = -1;
        } else {
            rc = fs_fw_terrain_parse_csv(t, buf, err, errlen);
        }
        free(buf);
    }
    fclose(f);
    if (rc == 0)
        t->kind = FS_FW_GROUND_GRID;
    return rc;
}
