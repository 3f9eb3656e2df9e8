/* See feasibility.h; the Python reference is orthoglide_model.trajectories.check_feasible. */
#include "feasibility.h"

#include <math.h>
#include <stdio.h>

#include "pyfmt.h"

static void matvec3(const double K[3][3], const double v[3], double out[3])
{
    int i;
    for (i = 0; i < 3; i++)
        out[i] = K[i][0] * v[0] + K[i][1] * v[1] + K[i][2] * v[2];
}

int traj_check_feasible(const traj_path *path, const robot_params *robot, double force_limit,
                        double sample_time, double *peak_out, char *msg, size_t size)
{
    char text[160], what[512], a[32], b[32], c[32], d[32];
    double duration = traj_duration(path), peak = 0.0, worst_t = 0.0;
    int n, k, worst_axis = 1;
    if (!isfinite(force_limit)) {
        snprintf(msg, size, "force_limit = %s N must be a finite number", py_repr(a, sizeof a, force_limit));
        return -1;
    }
    if (force_limit < 0.0) {
        snprintf(msg, size, "force_limit = %s N must be >= 0 (0 disables the check)", py_repr(a, sizeof a, force_limit));
        return -1;
    }
    n = (int)ceil(duration / sample_time);
    if (n < 1)
        n = 1;
    for (k = 0; k <= n; k++) {
        double t = path->start_delay + duration * k / n;
        double p[3], pd[3], pdd[3], q[3], rho[3], K[3][3], qd[3], cc[3], Kp[3], qdd[3], force[3];
        int i;
        traj_state(path, t, p, pd, pdd);
        if (robot_check_pose(robot, p, "p", what, sizeof what) || robot_igm(robot, p, q, what, sizeof what)
            || robot_check_joints(robot, q, "q", what, sizeof what)) {
            snprintf(msg, size, "%s leaves the workspace at t = %s s: %s", traj_describe(path, text, sizeof text),
                     py_g(a, sizeof a, t, 6), what);
            return -1;
        }
        robot_leg_radii(robot, p, rho, what, sizeof what);
        robot_inverse_jacobian_from_radii(p, rho, K);
        matvec3(K, pd, qd);
        robot_second_order_term(rho, pd, qd, cc);
        matvec3(K, pdd, Kp);
        for (i = 0; i < 3; i++)
            qdd[i] = Kp[i] + cc[i];
        if (robot_inverse_dynamics(robot, q, qd, qdd, force, what, sizeof what)) {
            snprintf(msg, size, "%s leaves the workspace at t = %s s: %s", traj_describe(path, text, sizeof text),
                     py_g(a, sizeof a, t, 6), what);
            return -1;
        }
        for (i = 0; i < 3; i++)
            if (fabs(force[i]) > peak) {
                peak = fabs(force[i]);
                worst_t = t;
                worst_axis = i + 1;
            }
    }
    if (force_limit > 0.0 && peak > force_limit) {
        snprintf(msg, size,
                 "max_acceleration = %s m/s2 on the %s needs an actuator force of %s N (axis %d, t = %s s), beyond "
                 "force_limit = %s N; lower max_acceleration or raise force_limit",
                 py_g(a, sizeof a, path->max_acceleration, 6), traj_describe(path, text, sizeof text),
                 py_g(b, sizeof b, peak, 4), worst_axis, py_g(c, sizeof c, worst_t, 6), py_g(d, sizeof d, force_limit, 6));
        return -1;
    }
    if (peak_out)
        *peak_out = peak;
    return 0;
}
