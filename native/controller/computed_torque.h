/* Computed-torque control with an RST outer loop per axis (paper Fig. 1-2): the run-time law of
 * every controller FMU (CTC, GPC and RGPC differ only in their RST polynomials).
 *
 * Inner loop (eq. 1-2): Γ = Â(q) w + ĥ(q, q̇) with the NOMINAL model (identified friction estimate
 * included), evaluated at the measured joint velocity; outer loop, axis i: S Δw_i = -R q_i + T r_i.
 * C port of orthoglide_control.computed_torque.ComputedTorqueController. No allocation. */
#ifndef ORTHOGLIDE_COMPUTED_TORQUE_H
#define ORTHOGLIDE_COMPUTED_TORQUE_H

#include <stddef.h>

#include "robot.h"
#include "rst.h"

typedef struct {
    rst_design design;     /* the outer loop's polynomials (same on the three axes) */
    OgRobot model;         /* nominal model of the inner loop */
    OgInverse inverse;     /* its inverse dynamics Â(q) w + ĥ(q, q̇) (points at model) */
    int preview_steps;     /* P: the reference input is r(t+P) [m] */
    double force_limit;    /* saturation of each |Γ_i| [N], 0 = none */
    int started;           /* histories filled by the first commit */
    rst_filter axes[3];
} ctc_controller;

/* Bind the design (copied) and the model; the histories start at the first commit. */
void ctc_init(ctc_controller *c, const rst_design *design, const OgRobot *model, int preview_steps,
              double force_limit);

/* Actuator forces Γ [N] for the inputs of the current sample (pure). Returns 0, or -1 with a
 * message when the inverse dynamics cannot be evaluated (q without assembly). Before the first
 * commit the law runs on histories at rest at the current inputs. */
int ctc_forces(const ctc_controller *c, const double q_meas[3], const double qd_meas[3], const double r_newest[3],
               double gamma[3], char *msg, size_t size);

/* Advance every axis by one sample with the inputs of that sample. */
void ctc_commit(ctc_controller *c, const double q_meas[3], const double r_newest[3]);

#endif
