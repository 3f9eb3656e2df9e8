/* model_state.h of OrthoglidePlant: the true robot, its state and the sensor-noise generator. */
#ifndef ORTHOGLIDE_PLANT_STATE_H
#define ORTHOGLIDE_PLANT_STATE_H

#include "rng.h"
#include "robot.h"

struct ModelState {
    OgRobot robot;         /* the true robot: nominal parameters with the errors applied */
    OgForward free_load;   /* eq. 20 without the extra load */
    OgForward with_load;   /* eq. 20 with load_mass on the platform */
    GaussianNoise noise;   /* sensor noise, seeded by the parameter `seed` */
    double p[3], pd[3];    /* platform position [m] and velocity [m/s] */
    double q[3], qd[3];    /* true actuator positions [m] and velocities [m/s] (derived from p, pd) */
    char message[1024];    /* text of the last refusal, formatted without allocation */
};

/* The fields of its FMU state (fmu_support.state_format.LAYOUTS["plant"], generated state_layout.h):
 * what changes after initialisation; the robot and the dynamics are rebuilt from the parameters. */
#define STATE_FIELD_p(m) ((m)->s.p)
#define STATE_FIELD_pd(m) ((m)->s.pd)
#define STATE_FIELD_q(m) ((m)->s.q)
#define STATE_FIELD_qd(m) ((m)->s.qd)
#define STATE_FIELD_noise_state(m) ((m)->s.noise.s)
#define STATE_FIELD_noise_spare(m) (&(m)->s.noise.spare)
#define STATE_FIELD_noise_has_spare(m) (&(m)->s.noise.has_spare)

#endif
