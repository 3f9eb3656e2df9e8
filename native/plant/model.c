/* model.c of OrthoglidePlant: the Orthoglide as a simulated plant (orthoglide_model.plant and
 * plant_fmu/OrthoglidePlant.py): direct dynamics (eq. 20) with friction, parameter and leg-length
 * errors, a step load on the platform, RK4 sub-steps, the workspace check and Gaussian sensor
 * noise. Outputs depend on the state only (no direct feedthrough). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "model.h"

/* orthoglide_model.plant.MAX_SUBSTEPS: a longer communication step is refused at once */
#define PLANT_MAX_SUBSTEPS 100000

/* RobotParameters of the FMU's parameters: the nominal set (validated), then with_errors. */
static ModelStatus true_robot(Model *m)
{
    const ModelVariables *v = &m->v;
    OgRobot *r = &m->s.robot;
    char *msg = m->s.message;
    const size_t cap = sizeof m->s.message;
    og_robot_nominal(r); /* the workspace */
    OG_ROBOT_FROM_VARIABLES(r, v);
    if (!og_robot_check(r, msg, cap)) {
        return model_fail(m, "%s", msg);
    }
    /* relative errors (true = nominal (1 + error)), then the absolute leg-length errors */
    r->platform_mass = r->platform_mass * (1.0 + v->platform_mass_error);
    r->carriage_mass = r->carriage_mass * (1.0 + v->carriage_mass_error);
    r->rotor_mass = r->rotor_mass * (1.0 + v->rotor_mass_error);
    r->leg_mass = r->leg_mass * (1.0 + v->leg_mass_error);
    r->viscous_friction = r->viscous_friction * (1.0 + v->viscous_friction_error);
    r->coulomb_friction = r->coulomb_friction * (1.0 + v->coulomb_friction_error);
    r->leg_length[0] = r->leg_length[0] + v->leg_length_error_1;
    r->leg_length[1] = r->leg_length[1] + v->leg_length_error_2;
    r->leg_length[2] = r->leg_length[2] + v->leg_length_error_3;
    if (!og_robot_check(r, msg, cap)) {
        return model_fail(m, "%s", msg);
    }
    return MODEL_OK;
}

/* The state p, p' and the joint values derived from it once (rho_i = q_i - p_i). */
static void set_state(struct ModelState *s, const double p[3], const double pd[3], const double rho[3])
{
    double K[3][3];
    int i;
    for (i = 0; i < 3; i++) {
        s->p[i] = p[i];
        s->pd[i] = pd[i];
        s->q[i] = p[i] + rho[i];
    }
    og_inverse_jacobian_from_radii(p, rho, K);
    og_matvec3(K, pd, s->qd);
}

/* Draw the sensor noise of the current communication point and publish every output. */
static void measure_and_publish(Model *m)
{
    struct ModelState *s = &m->s;
    ModelVariables *v = &m->v;
    const double vq = v->position_noise_variance, vv = v->velocity_noise_variance;
    v->q_1 = s->q[0];
    v->q_2 = s->q[1];
    v->q_3 = s->q[2];
    v->qd_1 = s->qd[0];
    v->qd_2 = s->qd[1];
    v->qd_3 = s->qd[2];
    v->q_meas_1 = s->q[0] + og_noise_sample(&s->noise, vq);
    v->q_meas_2 = s->q[1] + og_noise_sample(&s->noise, vq);
    v->q_meas_3 = s->q[2] + og_noise_sample(&s->noise, vq);
    v->qd_meas_1 = s->qd[0] + og_noise_sample(&s->noise, vv);
    v->qd_meas_2 = s->qd[1] + og_noise_sample(&s->noise, vv);
    v->qd_meas_3 = s->qd[2] + og_noise_sample(&s->noise, vv);
    v->x = s->p[0];
    v->y = s->p[1];
    v->z = s->p[2];
}

void model_reset(Model *m)
{
    memset(&m->s, 0, sizeof m->s);
}

ModelStatus model_initialize(Model *m)
{
    struct ModelState *s = &m->s;
    const ModelVariables *v = &m->v;
    const double p0[3] = {v->initial_x, v->initial_y, v->initial_z};
    const double rest[3] = {0.0, 0.0, 0.0};
    double q0[3], rho[3];
    if (true_robot(m) != MODEL_OK) {
        return MODEL_ERROR;
    }
    if (!og_check_pose(&s->robot, p0, "initial_position", s->message, sizeof s->message) ||
        !og_igm(&s->robot, p0, q0, s->message, sizeof s->message) ||
        !og_check_joints(&s->robot, q0, "initial q", s->message, sizeof s->message) ||
        !og_leg_radii(&s->robot, p0, rho, s->message, sizeof s->message)) {
        return model_fail(m, "%s", s->message);
    }
    og_noise_seed(&s->noise, (unsigned long long)v->seed);
    og_forward_init(&s->free_load, &s->robot, 0.0);
    og_forward_init(&s->with_load, &s->robot, v->load_mass);
    set_state(s, p0, rest, rho);
    measure_and_publish(m);
    return MODEL_OK;
}

void model_evaluate(Model *m)
{
    (void)m; /* outputs depend on the state only: published by model_initialize and model_do_step */
}

/* Refuse the step (fmi2Discard, state unchanged) with the Python flavour's message. */
static ModelStatus refuse(Model *m, double end_time, const char *reason)
{
    model_log(m, MODEL_ERROR, "%s '%s' at t = %.6g s: %s", MODEL_NAME, m->instance_name, end_time, reason);
    return MODEL_DISCARD;
}

ModelStatus model_do_step(Model *m, double time, double step_size)
{
    struct ModelState *s = &m->s;
    const ModelVariables *v = &m->v;
    const double force[3] = {v->force_1, v->force_2, v->force_3};
    const OgForward *dynamics = time >= v->load_time ? &s->with_load : &s->free_load;
    const int n = og_substep_count(step_size, v->max_substep);
    const double h = step_size / n;
    double p[3], pd[3], rho[3], q[3];
    char why[sizeof s->message - 64];
    int k;
    if (!(isfinite(force[0]) && isfinite(force[1]) && isfinite(force[2]))) {
        char a[32], b[32], c[32];
        snprintf(s->message, sizeof s->message, "force = (%s, %s, %s) N must be finite", model_repr(force[0], a),
                 model_repr(force[1], b), model_repr(force[2], c));
        return refuse(m, time + step_size, s->message);
    }
    if (step_size / v->max_substep * (1.0 - 1e-12) > PLANT_MAX_SUBSTEPS) {  /* the ratio of og_substep_count */
        char a[32], b[32];
        snprintf(s->message, sizeof s->message, "communication step %s s would need more than %d RK4 sub-steps of "
                 "max_substep = %s s", model_repr(step_size, a), PLANT_MAX_SUBSTEPS, model_repr(v->max_substep, b));
        return refuse(m, time + step_size, s->message);
    }
    memcpy(p, s->p, sizeof p);
    memcpy(pd, s->pd, sizeof pd);
    for (k = 0; k < n; k++) {
        if (!og_rk4_step(dynamics, force, p, pd, h, why, sizeof why)) {
            break;
        }
    }
    if (k < n || !og_check_pose(&s->robot, p, "p", why, sizeof why) ||
        !og_leg_radii(&s->robot, p, rho, why, sizeof why) ||
        (q[0] = p[0] + rho[0], q[1] = p[1] + rho[1], q[2] = p[2] + rho[2],
         !og_check_joints(&s->robot, q, "q", why, sizeof why))) {
        snprintf(s->message, sizeof s->message, "the platform left the workspace: %s", why);
        return refuse(m, time + step_size, s->message);
    }
    set_state(s, p, pd, rho);
    measure_and_publish(m);
    return MODEL_OK;
}
