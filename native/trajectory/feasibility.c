/* See feasibility.h; the Python reference is orthoglide_model.trajectories.check_feasible. */
#include "feasibility.h"

#include <math.h>
#include <stdio.h>

#include "model.h"


int traj_check_feasible(const traj_path *path, const OgRobot *robot, double force_limit,
                        double sample_time, double *peak_out, char *msg, size_t size)
{
    char text[160], what[512], a[32];
    OgInverse inverse;
    double duration = traj_duration(path), peak = 0.0, worst_t = 0.0;
    int n, k, worst_axis = 1;
    if (!isfinite(force_limit)) {
        snprintf(msg, size, "force_limit = %s N must be a finite number", model_repr(force_limit, a));
        return -1;
    }
    if (force_limit < 0.0) {
        snprintf(msg, size, "force_limit = %s N must be >= 0 (0 disables the check)", model_repr(force_limit, a));
        return -1;
    }
    og_inverse_init(&inverse, robot, 0.0);
    n = (int)ceil(duration / sample_time);
    if (n < 1)
        n = 1;
    for (k = 0; k <= n; k++) {
        double t = path->start_delay + duration * k / n;
        double p[3], pd[3], pdd[3], q[3], rho[3], K[3][3], qd[3], cc[3], Kp[3], qdd[3], force[3];
        int i;
        traj_state(path, t, p, pd, pdd);
        if (!og_check_pose(robot, p, "p", what, sizeof what) || !og_igm(robot, p, q, what, sizeof what)
            || !og_check_joints(robot, q, "q", what, sizeof what)) {
            snprintf(msg, size, "%s leaves the workspace at t = %.6g s: %s", traj_describe(path, text, sizeof text), t,
                     what);
            return -1;
        }
        og_leg_radii(robot, p, rho, NULL, 0);
        og_inverse_jacobian_from_radii(p, rho, K);
        og_matvec3(K, pd, qd);
        og_second_order_term(rho, pd, qd, cc);
        og_matvec3(K, pdd, Kp);
        for (i = 0; i < 3; i++)
            qdd[i] = Kp[i] + cc[i];
        if (!og_inverse(&inverse, q, qd, qdd, NULL, force, what, sizeof what)) {
            snprintf(msg, size, "%s leaves the workspace at t = %.6g s: %s", traj_describe(path, text, sizeof text), t,
                     what);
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
                 "max_acceleration = %.6g m/s2 on the %s needs an actuator force of %.4g N (axis %d, t = %.6g s), beyond "
                 "force_limit = %.6g N; lower max_acceleration or raise force_limit",
                 path->max_acceleration, traj_describe(path, text, sizeof text), peak, worst_axis, worst_t, force_limit);
        return -1;
    }
    if (peak_out)
        *peak_out = peak;
    return 0;
}
