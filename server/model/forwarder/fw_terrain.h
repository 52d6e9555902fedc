/* fw_terrain.h — the ground the forwarder stands on.
 *
 * One plain value inside fs_fw_params (so an instance's copy of its params
 * carries its ground and nothing is shared or freed): level ground, a plane
 * with a slope and the heading of its steepest ascent, or a height field on
 * a regular grid (bilinear between nodes, held constant beyond the edges).
 * The machine stands at (place_x, place_y) with heading place_yaw in the
 * terrain's own coordinates; everything the model computes is in the machine
 * frame (x forward, z up at home), so the terrain is queried through that
 * placement and its height is given relative to the placement point.
 *
 * A grid comes from text (CSV: rows of comma-separated heights [m]; rows
 * separated by newlines or ';') through fs_fw_params_set("terrain_grid", …),
 * or from a file (CSV, or a PGM P2/P5 image whose grey levels times
 * terrain_scale are heights) with fs_fw_terrain_load_file() — tools only: a
 * network client names no server file. The first row is y = 0, the first
 * column x = 0; nodes are terrain_cell apart.
 *
 * Threading: pure functions over const data. Units: m, rad.
 */
#ifndef FS_FW_TERRAIN_H
#define FS_FW_TERRAIN_H

#include <stddef.h>

#define FS_FW_TERRAIN_MAX 64 /* nodes per side of a height field (params are per instance) */

typedef enum {
    FS_FW_GROUND_LEVEL = 0, /* horizontal plane */
    FS_FW_GROUND_PLANE = 1, /* slope and heading */
    FS_FW_GROUND_GRID = 2   /* height field */
} fs_fw_ground_kind;

typedef struct fs_fw_terrain {
    int kind;         /* fs_fw_ground_kind */
    double slope;     /* plane: inclination [rad], [0, 1.4] */
    double heading;   /* plane: direction of steepest ascent, from terrain x [rad] */
    double place_x;   /* machine position in terrain coordinates [m] */
    double place_y;   /* */
    double place_yaw; /* machine heading: its x axis from terrain x [rad] */
    double cell;      /* grid: node spacing [m] */
    double scale;     /* PGM files: metres per grey level */
    int nx, ny;       /* grid size (columns, rows); 0 = none loaded */
    float h[FS_FW_TERRAIN_MAX * FS_FW_TERRAIN_MAX]; /* row-major, row = y index */
    /* derived by fs_fw_terrain_finalize */
    double cyaw, syaw; /* cos, sin of place_yaw */
    double gx, gy;     /* plane: height gradient in the machine frame */
    double h0;         /* height at the placement point (terrain coordinates) */
} fs_fw_terrain;

/* Validate and derive. Returns 0, or -1 with a reason in err. */
int fs_fw_terrain_finalize(fs_fw_terrain *t, char *err, size_t errlen);

/* Ground height at machine-frame (x, y), relative to the placement point,
 * and its gradient (dh/dx, dh/dy) in the machine frame. */
void fs_fw_terrain_height(const fs_fw_terrain *t, double x, double y, double *h, double *hx,
                          double *hy);

/* Parse CSV heights (see above) into t's grid. Returns 0 or -1 (err). */
int fs_fw_terrain_parse_csv(fs_fw_terrain *t, const char *text, char *err, size_t errlen);

/* Load a CSV or PGM (P2/P5, 8 or 16 bit) file into t's grid and set kind to
 * grid. For tools and configuration files on the server's own disk. */
int fs_fw_terrain_load_file(fs_fw_terrain *t, const char *path, char *err, size_t errlen);

#endif
