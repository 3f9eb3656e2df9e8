/* Platform reference trajectories of the paper's experiments (§5.2): triangle, circle and hold.
 *
 * C port of src/orthoglide_model/trajectories.py (the reference; same operations in the same order,
 * so that both flavours agree to rounding). Each shape lies in one coordinate plane through `center`
 * (plane "xy", the paper's, "yz" or "zx"; first letter the in-plane axis u, second v):
 *  - triangle: equilateral, edge `size` [m], centroid at `center`, first vertex on +v, edges
 *    counter-clockwise in (u, v), each edge a quintic rest-to-rest s = 10τ³ - 15τ⁴ + 6τ⁵;
 *  - circle: diameter `size` [m], starts at center + R e_u, angle θ = 2π s(t/T);
 *  - hold: stays at `center` (duration 0).
 * The duration makes the peak platform acceleration equal `max_acceleration` [m/s²]
 * (T_edge = sqrt(k_tri size / a), T = sqrt(k_circ R / a); k_tri = 10/√3 and k_circ = (15π/4)²:
 * TRAJ_TRIANGLE_PEAK and TRAJ_CIRCLE_PEAK, the doubles of orthoglide_model.trajectories, written
 * into the generated trajectory_peaks.h at build time: no state shared by the instances).
 * Time t [s] is the trajectory's clock: rest at the start point for t < start_delay, motion during
 * the duration, rest at the end point afterwards. No allocation anywhere. */
#ifndef ORTHOGLIDE_TRAJECTORY_PATH_H
#define ORTHOGLIDE_TRAJECTORY_PATH_H

#include <stddef.h>

typedef enum { TRAJ_TRIANGLE = 0, TRAJ_CIRCLE = 1, TRAJ_HOLD = 2 } traj_shape;

typedef struct {
    traj_shape shape;
    int iu, iv;                /* indices of the in-plane axes u and v */
    double max_acceleration;   /* [m/s²] */
    double size;               /* triangle edge / circle diameter [m] */
    double center[3];          /* [m] */
    double start_delay;        /* [s] */
    double segment_time;       /* one triangle edge, or the whole circle [s] */
    double vertices[4][3];     /* triangle vertices, first repeated; start point otherwise [m] */
} traj_path;

/* Names accepted by traj_parse_shape / traj_parse_plane, as in the Python flavour. */
extern const char *const TRAJ_SHAPES_TEXT;  /* "triangle, circle, hold" */
extern const char *const TRAJ_PLANES_TEXT;  /* "xy, yz, zx" */

/* Quintic s(τ) and its derivatives s', s'' into out[3]. */
void traj_quintic(double tau, double out[3]);


/* Validate the arguments and fill *path. Returns 0, or -1 with the Python flavour's message
 * (ParameterError text) in msg. */
int traj_init(traj_path *path, const char *shape, double max_acceleration, double size,
              const double center[3], const char *plane, double start_delay, char *msg, size_t msg_size);

double traj_duration(const traj_path *path);  /* [s] */
double traj_end_time(const traj_path *path);  /* start_delay + duration [s] */

/* Position p [m], velocity pd [m/s] and acceleration pdd [m/s²] at time t [s]; any may be NULL. */
void traj_state(const traj_path *path, double t, double p[3], double pd[3], double pdd[3]);

/* "triangle (edge size = 0.05 m, plane xy) centred at (0, 0, 0) m" or "hold at (...) m". */
char *traj_describe(const traj_path *path, char *buf, size_t size);

#endif
