/* TrajectoryGenerator: the platform reference trajectories of the paper (§5.2) as a native FMU.
 *
 * Twin of src/trajectory_fmu/TrajectoryGenerator.py. No inputs; the outputs at the communication
 * point t_k = t0 + k Te are the platform reference p(k Te) [m], q_ref = IGM(p(k Te)) [m] and the
 * preview q_ref_preview = IGM(p((k + preview_steps) Te)) [m] for the controllers' reference FIFO
 * (docs/design.md §5). The figure (trajectory_path.c) and its feasibility check (feasibility.c) are
 * plain C without FMI; this file only maps the FMU variables onto them. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "feasibility.h"
#include "model.h"

void model_reset(Model *m)
{
    memset(&m->s, 0, sizeof m->s);
}

/* x_ref.. q_ref.. q_ref_preview.. of sample `index`; 0 with a message, outputs untouched, when the
 * IGM has no solution there (the figure was checked at every sample, so only a defect gets here:
 * the outputs are never NaN) */
static int publish(Model *m, long index, char *msg, size_t size)
{
    const double Te = m->v.sample_time;
    double p[3], q[3], ahead[3], qa[3];
    traj_state(&m->s.path, (double)index * Te, p, NULL, NULL);
    traj_state(&m->s.path, (double)(index + m->v.preview_steps) * Te, ahead, NULL, NULL);
    if (!og_igm(&m->s.robot, p, q, msg, size) || !og_igm(&m->s.robot, ahead, qa, msg, size))
        return 0;
    m->v.x_ref = p[0];
    m->v.y_ref = p[1];
    m->v.z_ref = p[2];
    m->v.q_ref_1 = q[0];
    m->v.q_ref_2 = q[1];
    m->v.q_ref_3 = q[2];
    m->v.q_ref_preview_1 = qa[0];
    m->v.q_ref_preview_2 = qa[1];
    m->v.q_ref_preview_3 = qa[2];
    return 1;
}

ModelStatus model_initialize(Model *m)
{
    const double Te = m->v.sample_time;
    const int P = m->v.preview_steps;
    const double center[3] = {m->v.center_x, m->v.center_y, m->v.center_z};
    char msg[1024], a[32], b[32];
    m->s.ready = 0;
    if (m->v.start_delay < P * Te * (1.0 - 1e-9))
        return model_fail(m, "start_delay = %s s is too short: it must be >= preview_steps * sample_time = %d * %s s "
                             "= %.6g s, so that the controller's reference FIFO is filled at rest",
                          model_repr(m->v.start_delay, a), P, model_repr(Te, b), P * Te);
    og_robot_nominal(&m->s.robot);  /* RobotParameters(leg_length_i = leg_length): nominal otherwise */
    m->s.robot.leg_length[0] = m->s.robot.leg_length[1] = m->s.robot.leg_length[2] = m->v.leg_length;
    if (!og_robot_check(&m->s.robot, msg, sizeof msg))
        return model_fail(m, "%s", msg);
    if (traj_init(&m->s.path, m->v.shape, m->v.max_acceleration, m->v.size, center, m->v.plane, m->v.start_delay,
                  msg, sizeof msg))
        return model_fail(m, "%s", msg);
    /* checked at the samples the FMU outputs: the reference exists only there */
    if (traj_check_feasible(&m->s.path, &m->s.robot, m->v.force_limit, Te, NULL, msg, sizeof msg))
        return model_fail(m, "%s", msg);
    if (!publish(m, 0, msg, sizeof msg))
        return model_fail(m, "%s", msg);
    m->s.index = 0;
    m->s.ready = 1;
    return MODEL_OK;
}

void model_evaluate(Model *m)
{
    (void)m;  /* no inputs: the outputs depend on the sample index only */
}

ModelStatus model_do_step(Model *m, double time, double step_size)
{
    const double Te = m->v.sample_time;
    char b[32], c[32], msg[512];
    if (fabs(step_size - Te) > 1e-9 * Te) {
        model_log(m, MODEL_ERROR, MODEL_NAME " '%s' at t = %.6g s: communication step %s s differs from sample_time = %s s: "
                  "the reference is sampled at a fixed sample time", m->instance_name, time + step_size,
                  model_repr(step_size, b), model_repr(Te, c));
        return MODEL_DISCARD;
    }
    if (!publish(m, m->s.index + 1, msg, sizeof msg)) {  /* the sample is refused, the state kept */
        model_log(m, MODEL_ERROR, MODEL_NAME " '%s' at t = %.6g s: %s", m->instance_name, time + step_size, msg);
        return MODEL_DISCARD;
    }
    m->s.index += 1;
    return MODEL_OK;
}
