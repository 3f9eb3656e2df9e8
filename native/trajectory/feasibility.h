/* Feasibility of a reference trajectory (orthoglide_model.trajectories.check_feasible): every
 * sample of the motion inside the workspace cube and the joint range, and the nominal inverse
 * dynamics Γ = A(q) q̈ + h(q, q̇) (eq. 1), with q̇ = K ṗ and q̈ = K p̈ + c (eq. 17-19), within
 * force_limit. Initialisation only. */
#ifndef ORTHOGLIDE_FEASIBILITY_H
#define ORTHOGLIDE_FEASIBILITY_H

#include <stddef.h>

#include "robot.h"
#include "trajectory_path.h"

/* Check the motion sampled every sample_time [s] (and at its end). force_limit [N], 0 disables
 * the force check. Returns 0 (and the largest |Γ_i| [N] in *peak when non-NULL), or -1 with the
 * Python flavour's message in msg. */
int traj_check_feasible(const traj_path *path, const OgRobot *robot, double force_limit,
                        double sample_time, double *peak, char *msg, size_t size);

#endif
