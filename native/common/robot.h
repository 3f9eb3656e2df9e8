/* robot.h -- the Orthoglide model in C, a faithful port of src/orthoglide_model (geometry.py,
 * kinematics.py, dynamics.py, integrator.py, parameters.py), shared by the plant (true robot) and
 * the controllers' computed-torque inner loop (nominal model).
 *
 * Conventions as in the Python package: frame origin where the three actuator axes meet,
 * actuator i moves along e_i (i = 0, 1, 2 are x, y, z), gravity along -y, SI units (m, m/s, m/s^2,
 * kg, N). Every function is written in the same floating-point operation order as its Python
 * original, so that both flavours compute the same doubles
 * (tests/native/twins/test_plant_native.py).
 * No allocation, no I/O: everything here may run inside fmi2DoStep. A function that can fail
 * returns 1 on success and 0 on failure, and writes the Python flavour's message into `msg`
 * (capacity `cap`) when msg is not NULL.
 */
#ifndef ORTHOGLIDE_ROBOT_H
#define ORTHOGLIDE_ROBOT_H

#include <stddef.h>

/* GENERATED at build time from orthoglide_model.parameters (src/native_fmus/robot_constants.py):
 * OG_NOMINAL_LEG_LENGTH, and the tables of the parameters (name, nominal value, sign), of the
 * workspace bounds and of the checks, from which the struct, og_robot_nominal and og_robot_check
 * are built. A robot parameter is declared once, in Python. */
#include "robot_parameters.h"

/* Validity domain of the model (orthoglide_model.parameters.Workspace): cube_min, cube_max bound
 * the platform coordinates x, y, z [m], joint_min, joint_max the actuator positions [m]. */
typedef struct OgWorkspace {
#define OG_WORKSPACE_MEMBER(name, nominal) double name;
    OG_WORKSPACE_BOUNDS(OG_WORKSPACE_MEMBER)
#undef OG_WORKSPACE_MEMBER
} OgWorkspace;

/* One robot, nominal or "true" (orthoglide_model.parameters.RobotParameters): the leg lengths
 * L_i [m], then one double per parameter of OG_ROBOT_SCALARS (platform_mass m_p [kg], ...,
 * friction_velocity v_eps [m/s], gravity g [m/s^2] along -y), then the workspace. */
typedef struct OgRobot {
    double leg_length[3];
#define OG_ROBOT_MEMBER(name, nominal, positive) double name;
    OG_ROBOT_SCALARS(OG_ROBOT_MEMBER)
#undef OG_ROBOT_MEMBER
    OgWorkspace workspace;
} OgRobot;

/* The proposed nominal parameter set (RobotParameters.nominal()). */
void og_robot_nominal(OgRobot *r);

/* For callers that do not see the struct (the ctypes tests): its size, and the robot of
 * OG_ROBOT_N_VALUES values in the order of native_fmus.robot_constants.robot_value_names()
 * (the three leg lengths, OG_ROBOT_SCALARS, OG_WORKSPACE_BOUNDS). */
size_t og_robot_size(void);
void og_robot_from_values(OgRobot *r, const double values[OG_ROBOT_N_VALUES]);

/* The model parameters of a model's FMU variables (`variables`, a const ModelVariables *: every
 * OG_ROBOT_SCALARS name is an FMU variable, leg_length the one length of the three legs) into the
 * robot `robot` (an OgRobot *). */
#define OG_ROBOT_FROM_VARIABLES(robot, variables)                                    \
    do {                                                                             \
        OgRobot *const og_to_ = (robot);                                             \
        const ModelVariables *const og_from_ = (variables);                          \
        og_to_->leg_length[0] = og_to_->leg_length[1] = og_to_->leg_length[2] = og_from_->leg_length; \
        OG_ROBOT_SCALARS(OG_ROBOT_FROM_VARIABLE_)                                    \
    } while (0)
#define OG_ROBOT_FROM_VARIABLE_(name, nominal, positive) og_to_->name = og_from_->name;

/* RobotParameters.__post_init__: positive and non-negative fields, legs long enough for the cube. */
int og_robot_check(const OgRobot *r, char *msg, size_t cap);

/* Constant mass terms of one robot and load (dynamics._masses). */
typedef struct OgMasses {
    double mq; /* m_q = m_a + m_l/3 [kg], m_a = carriage + rotor */
    double mu; /* mu = m_l/6 [kg] */
    double mP; /* m_P = m_p + load + m_l [kg] */
    double wq; /* G_q = g (m_c + m_l/2): weight on the y actuator [N]; the reflected rotor mass has none */
    double wp; /* weight acting on the platform [N] */
} OgMasses;

void og_masses(const OgRobot *r, double load_mass, OgMasses *m);

/* ---- geometry (geometry.py) ---- */
/* rho_i = q_i - p_i = sqrt(L_i^2 - p_j^2 - p_k^2) [m]; 0 if a leg cannot reach p. */
int og_leg_radii(const OgRobot *r, const double p[3], double rho[3], char *msg, size_t cap);
/* IGM: q [m] of p [m]. */
int og_igm(const OgRobot *r, const double p[3], double q[3], char *msg, size_t cap);
/* DGM (eq. 16, unequal legs): p [m] of q [m], working assembly mode. */
int og_dgm(const OgRobot *r, const double q[3], double p[3], char *msg, size_t cap);
/* p inside the workspace cube; `name` as in the Python messages ("p", "initial_position"). */
int og_check_pose(const OgRobot *r, const double p[3], const char *name, char *msg, size_t cap);
/* q inside the joint range; `name` as in the Python messages ("q", "initial q"). */
int og_check_joints(const OgRobot *r, const double q[3], const char *name, char *msg, size_t cap);

/* ---- kinematics (kinematics.py, eq. 17-19) ---- */
/* K = J^-1 (rows): K_ii = 1, K_ij = -p_j / rho_i. */
void og_inverse_jacobian_from_radii(const double p[3], const double rho[3], double K[3][3]);
/* The matrices are read only, but not declared const: C99 does not convert double (*)[3] to
 * const double (*)[3] implicitly, and -Wpedantic rejects every caller's plain matrix. */
void og_matvec3(double K[3][3], const double v[3], double out[3]);
void og_tmatvec3(double K[3][3], const double v[3], double out[3]);
/* Inverse by cofactors (1/det is inf for a singular matrix, as Python would raise). */
void og_inv3(double K[3][3], double out[3][3]);
/* c of q'' = K p'' + c (eq. 19). */
void og_second_order_term(const double rho[3], const double pd[3], const double qd[3], double c[3]);

/* ---- dynamics (dynamics.py) ---- */
/* Actuator friction f_v qd + f_c tanh(qd / v_eps) [N]. */
void og_friction_force(const OgRobot *r, const double qd[3], double out[3]);

/* Direct dynamics (eq. 20) of one robot and load, constants precomputed (ForwardDynamics). */
typedef struct OgForward {
    const OgRobot *robot; /* for the message of an unreachable pose */
    double L1s, L2s, L3s;
    OgMasses m;
    double fv, fc, ve, a_diag;
} OgForward;

void og_forward_init(OgForward *f, const OgRobot *r, double load_mass);
/* p'' [m/s^2] of p [m], p' [m/s] and the forces [N]; 0 (with the message) if a leg cannot reach p. */
int og_forward(const OgForward *f, const double p[3], const double pd[3], const double force[3], double pdd[3],
               char *msg, size_t cap);

/* Inverse dynamics (eq. 1) Gamma = A(q) q'' + h(q, q') [N] (InverseDynamics). */
typedef struct OgInverse {
    const OgRobot *robot;
    OgMasses m;
} OgInverse;

void og_inverse_init(OgInverse *inv, const OgRobot *r, double load_mass);
/* friction_velocity: velocity fed to the friction model (NULL: qd). 0 if q has no assembly. */
int og_inverse(const OgInverse *inv, const double q[3], const double qd[3], const double qdd[3],
               const double *friction_velocity, double force[3], char *msg, size_t cap);

/* Actuator-space inertia matrix A(q) = m_q I + mu (J + J^T) + m_P J^T J [kg]. */
int og_mass_matrix(const OgRobot *r, const double q[3], double load_mass, double A[3][3], char *msg, size_t cap);

/* ---- integration (integrator.py) ---- */
/* ceil(step_size / max_substep) sub-steps (at least 1; h = n max_substep gives n). */
int og_substep_count(double step_size, double max_substep);
/* One RK4 step of p' = v, v' = accel(p, v) with the forward dynamics f and forces held constant;
 * 0 (with the message) if a stage leaves the reachable set. */
int og_rk4_step(const OgForward *f, const double force[3], double p[3], double v[3], double h, char *msg,
                size_t cap);

#endif
