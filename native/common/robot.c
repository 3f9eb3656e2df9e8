/* robot.c -- the Orthoglide model, ported operation by operation from src/orthoglide_model. */
#include "robot.h"

#include <math.h>
#include <stdio.h>

#include "repr.h" /* model_repr: messages that read like Python's */

#define MESSAGE(...)                          \
    do {                                      \
        if (msg != NULL) {                    \
            snprintf(msg, cap, __VA_ARGS__);  \
        }                                     \
    } while (0)

void og_robot_nominal(OgRobot *r)
{
    r->leg_length[0] = r->leg_length[1] = r->leg_length[2] = OG_NOMINAL_LEG_LENGTH;
#define NOMINAL(name, nominal, positive) r->name = nominal;
    OG_ROBOT_SCALARS(NOMINAL)
#undef NOMINAL
#define NOMINAL_BOUND(name, nominal) r->workspace.name = nominal;
    OG_WORKSPACE_BOUNDS(NOMINAL_BOUND)
#undef NOMINAL_BOUND
}

size_t og_robot_size(void)
{
    return sizeof(OgRobot);
}

void og_robot_from_values(OgRobot *r, const double values[OG_ROBOT_N_VALUES])
{
    size_t k = 0;
    int i;
    for (i = 0; i < 3; i++) {
        r->leg_length[i] = values[k++];
    }
#define TAKE(name, nominal, positive) r->name = values[k++];
    OG_ROBOT_SCALARS(TAKE)
#undef TAKE
#define TAKE_BOUND(name, nominal) r->workspace.name = values[k++];
    OG_WORKSPACE_BOUNDS(TAKE_BOUND)
#undef TAKE_BOUND
}

static int require(const char *name, double value, int strictly_positive, char *msg, size_t cap)
{
    char text[32];
    if (!isfinite(value)) {
        MESSAGE("%s = %s must be a finite number", name, model_repr(value, text));
        return 0;
    }
    if (strictly_positive ? !(value > 0.0) : value < 0.0) {
        MESSAGE("%s = %s must be %s 0", name, model_repr(value, text), strictly_positive ? ">" : ">=");
        return 0;
    }
    return 1;
}

int og_robot_check(const OgRobot *r, char *msg, size_t cap)
{
    const double a = fmax(fabs(r->workspace.cube_min), fabs(r->workspace.cube_max));
    const double needed = sqrt(2.0) * a;
    char text[32];
    int i;
    /* the order of parameters._POSITIVE_FIELDS, then _NON_NEGATIVE_FIELDS (OG_ROBOT_CHECKS) */
#define REQUIRE(name, member, positive) &&require(#name, r->member, positive, msg, cap)
    if (!(1 OG_ROBOT_CHECKS(REQUIRE))) {
        return 0;
    }
#undef REQUIRE
    for (i = 0; i < 3; i++) {
        if (r->leg_length[i] <= needed) {
            MESSAGE("leg_length_%d = %s m is too short for the workspace: it must exceed %.6g m (the largest "
                    "sqrt(p_j\xc2\xb2 + p_k\xc2\xb2) over the cube)", i + 1, model_repr(r->leg_length[i], text), needed);
            return 0;
        }
    }
    return 1;
}

void og_masses(const OgRobot *r, double load_mass, OgMasses *m)
{
    const double ml = r->leg_mass;
    const double ma = r->carriage_mass + r->rotor_mass; /* actuator_mass */
    const double mp = r->platform_mass + load_mass;
    const double g = r->gravity;
    m->mq = ma + ml / 3.0;
    m->mu = ml / 6.0;
    m->mP = mp + ml;
    m->wq = g * (r->carriage_mass + 0.5 * ml); /* the reflected rotor mass has no weight */
    m->wp = g * (mp + 1.5 * ml);
}

/* ---- geometry ----------------------------------------------------------------------------------- */

static void pose_message(const OgRobot *r, const double p[3], char *msg, size_t cap)
{
    char l1[32], l2[32], l3[32];
    MESSAGE("pose p = (%.6g, %.6g, %.6g) m cannot be reached by legs of length (%s, %s, %s) m", p[0], p[1], p[2],
            model_repr(r->leg_length[0], l1), model_repr(r->leg_length[1], l2), model_repr(r->leg_length[2], l3));
}

int og_leg_radii(const OgRobot *r, const double p[3], double rho[3], char *msg, size_t cap)
{
    const double x = p[0], y = p[1], z = p[2];
    const double L1 = r->leg_length[0], L2 = r->leg_length[1], L3 = r->leg_length[2];
    const double r1 = L1 * L1 - y * y - z * z;
    const double r2 = L2 * L2 - x * x - z * z;
    const double r3 = L3 * L3 - x * x - y * y;
    if (r1 <= 0.0 || r2 <= 0.0 || r3 <= 0.0) {
        pose_message(r, p, msg, cap);
        return 0;
    }
    rho[0] = sqrt(r1);
    rho[1] = sqrt(r2);
    rho[2] = sqrt(r3);
    return 1;
}

int og_igm(const OgRobot *r, const double p[3], double q[3], char *msg, size_t cap)
{
    double rho[3];
    if (!og_leg_radii(r, p, rho, msg, cap)) {
        return 0;
    }
    q[0] = p[0] + rho[0];
    q[1] = p[1] + rho[1];
    q[2] = p[2] + rho[2];
    return 1;
}

int og_dgm(const OgRobot *r, const double q[3], double p[3], char *msg, size_t cap)
{
    const double q1 = q[0], q2 = q[1], q3 = q[2];
    double L1, L2, L3, b1, b2, b3, a1, a2, a3, qa, qb, qc, disc, s;
    if (q1 <= 0.0 || q2 <= 0.0 || q3 <= 0.0) {
        MESSAGE("joint vector q = (%.6g, %.6g, %.6g) m must be positive", q1, q2, q3);
        return 0;
    }
    L1 = r->leg_length[0];
    L2 = r->leg_length[1];
    L3 = r->leg_length[2];
    b1 = 0.5 / q1;
    b2 = 0.5 / q2;
    b3 = 0.5 / q3;
    a1 = (q1 * q1 - L1 * L1) * b1;
    a2 = (q2 * q2 - L2 * L2) * b2;
    a3 = (q3 * q3 - L3 * L3) * b3;
    qa = b1 * b1 + b2 * b2 + b3 * b3;
    qb = 2.0 * (a1 * b1 + a2 * b2 + a3 * b3) - 1.0;
    qc = a1 * a1 + a2 * a2 + a3 * a3;
    disc = qb * qb - 4.0 * qa * qc;
    if (disc < 0.0 || qb >= 0.0) {
        MESSAGE("joint vector q = (%.6g, %.6g, %.6g) m has no real assembly in the working mode (discriminant %.3g)",
                q1, q2, q3, disc);
        return 0;
    }
    s = 2.0 * qc / (-qb + sqrt(disc));
    p[0] = a1 + b1 * s;
    p[1] = a2 + b2 * s;
    p[2] = a3 + b3 * s;
    if (q1 - p[0] <= 0.0 || q2 - p[1] <= 0.0 || q3 - p[2] <= 0.0) {
        MESSAGE("joint vector q = (%.6g, %.6g, %.6g) m leaves the working branch q_i - p_i > 0", q1, q2, q3);
        return 0;
    }
    return 1;
}

int og_check_pose(const OgRobot *r, const double p[3], const char *name, char *msg, size_t cap)
{
    const OgWorkspace *ws = &r->workspace;
    char text[32], lo[32], hi[32];
    int i;
    for (i = 0; i < 3; i++) {
        if (!(isfinite(p[i]) && ws->cube_min <= p[i] && p[i] <= ws->cube_max)) {
            MESSAGE("%s_%c = %s m is outside the workspace cube [%s, %s] m", name, "xyz"[i], model_repr(p[i], text),
                    model_repr(ws->cube_min, lo), model_repr(ws->cube_max, hi));
            return 0;
        }
    }
    return 1;
}

int og_check_joints(const OgRobot *r, const double q[3], const char *name, char *msg, size_t cap)
{
    const OgWorkspace *ws = &r->workspace;
    char text[32], lo[32], hi[32];
    int i;
    for (i = 0; i < 3; i++) {
        if (!(isfinite(q[i]) && ws->joint_min <= q[i] && q[i] <= ws->joint_max)) {
            MESSAGE("%s_%d = %s m is outside the joint range [%s, %s] m", name, i + 1, model_repr(q[i], text),
                    model_repr(ws->joint_min, lo), model_repr(ws->joint_max, hi));
            return 0;
        }
    }
    return 1;
}

/* ---- kinematics --------------------------------------------------------------------------------- */

void og_inverse_jacobian_from_radii(const double p[3], const double rho[3], double K[3][3])
{
    const double x = p[0], y = p[1], z = p[2];
    K[0][0] = 1.0;
    K[0][1] = -y / rho[0];
    K[0][2] = -z / rho[0];
    K[1][0] = -x / rho[1];
    K[1][1] = 1.0;
    K[1][2] = -z / rho[1];
    K[2][0] = -x / rho[2];
    K[2][1] = -y / rho[2];
    K[2][2] = 1.0;
}

void og_matvec3(double K[3][3], const double v[3], double out[3])
{
    const double a = v[0], b = v[1], c = v[2];
    out[0] = K[0][0] * a + K[0][1] * b + K[0][2] * c;
    out[1] = K[1][0] * a + K[1][1] * b + K[1][2] * c;
    out[2] = K[2][0] * a + K[2][1] * b + K[2][2] * c;
}

void og_tmatvec3(double K[3][3], const double v[3], double out[3])
{
    const double a = v[0], b = v[1], c = v[2];
    out[0] = K[0][0] * a + K[1][0] * b + K[2][0] * c;
    out[1] = K[0][1] * a + K[1][1] * b + K[2][1] * c;
    out[2] = K[0][2] * a + K[1][2] * b + K[2][2] * c;
}

void og_inv3(double K[3][3], double out[3][3])
{
    const double a = K[0][0], b = K[0][1], c = K[0][2];
    const double d = K[1][0], e = K[1][1], f = K[1][2];
    const double g = K[2][0], h = K[2][1], i = K[2][2];
    const double A = e * i - f * h;
    const double B = f * g - d * i;
    const double C = d * h - e * g;
    const double det = a * A + b * B + c * C;
    const double s = 1.0 / det;
    out[0][0] = A * s;
    out[0][1] = (c * h - b * i) * s;
    out[0][2] = (b * f - c * e) * s;
    out[1][0] = B * s;
    out[1][1] = (a * i - c * g) * s;
    out[1][2] = (c * d - a * f) * s;
    out[2][0] = C * s;
    out[2][1] = (b * g - a * h) * s;
    out[2][2] = (a * e - b * d) * s;
}

void og_second_order_term(const double rho[3], const double pd[3], const double qd[3], double c[3])
{
    const double x = pd[0], y = pd[1], z = pd[2];
    const double xx = x * x, yy = y * y, zz = z * z;
    const double d1 = qd[0] - x, d2 = qd[1] - y, d3 = qd[2] - z;
    c[0] = -(yy + zz + d1 * d1) / rho[0];
    c[1] = -(xx + zz + d2 * d2) / rho[1];
    c[2] = -(xx + yy + d3 * d3) / rho[2];
}

/* ---- dynamics ----------------------------------------------------------------------------------- */

void og_friction_force(const OgRobot *r, const double qd[3], double out[3])
{
    const double fv = r->viscous_friction, fc = r->coulomb_friction, ve = r->friction_velocity;
    out[0] = fv * qd[0] + fc * tanh(qd[0] / ve);
    out[1] = fv * qd[1] + fc * tanh(qd[1] / ve);
    out[2] = fv * qd[2] + fc * tanh(qd[2] / ve);
}

void og_forward_init(OgForward *f, const OgRobot *r, double load_mass)
{
    f->robot = r;
    f->L1s = r->leg_length[0] * r->leg_length[0];
    f->L2s = r->leg_length[1] * r->leg_length[1];
    f->L3s = r->leg_length[2] * r->leg_length[2];
    og_masses(r, load_mass, &f->m);
    f->fv = r->viscous_friction;
    f->fc = r->coulomb_friction;
    f->ve = r->friction_velocity;
    f->a_diag = 2.0 * f->m.mu + f->m.mP;
}

/* Solve [[a,b,c],[b,d,e],[c,e,f]] x = r by cofactors (dynamics._solve_sym3). */
static void solve_sym3(double a, double b, double c, double d, double e, double f, double r1, double r2, double r3,
                       double x[3])
{
    const double c11 = d * f - e * e;
    const double c12 = c * e - b * f;
    const double c13 = b * e - c * d;
    const double c22 = a * f - c * c;
    const double c23 = b * c - a * e;
    const double c33 = a * d - b * b;
    const double s = 1.0 / (a * c11 + b * c12 + c * c13);
    x[0] = (c11 * r1 + c12 * r2 + c13 * r3) * s;
    x[1] = (c12 * r1 + c22 * r2 + c23 * r3) * s;
    x[2] = (c13 * r1 + c23 * r2 + c33 * r3) * s;
}

int og_forward(const OgForward *F, const double p[3], const double pd[3], const double force[3], double pdd[3],
               char *msg, size_t cap)
{
    const double x = p[0], y = p[1], z = p[2];
    const double xx = x * x, yy = y * y, zz = z * z;
    const double s1 = F->L1s - yy - zz, s2 = F->L2s - xx - zz, s3 = F->L3s - xx - yy;
    double r1, r2, r3, k12, k13, k21, k23, k31, k32, vx, vy, vz, qd1, qd2, qd3, vxx, vyy, vzz, d1, d2, d3;
    double c1, c2, c3, mq, mu, fv, fc, ve, f1, f2, f3, b1, b2, b3, ad, a11, a22, a33, a12, a13, a23;
    if (s1 <= 0.0 || s2 <= 0.0 || s3 <= 0.0) {
        pose_message(F->robot, p, msg, cap);
        return 0;
    }
    r1 = sqrt(s1);
    r2 = sqrt(s2);
    r3 = sqrt(s3);
    k12 = -y / r1;
    k13 = -z / r1;
    k21 = -x / r2;
    k23 = -z / r2;
    k31 = -x / r3;
    k32 = -y / r3;
    vx = pd[0];
    vy = pd[1];
    vz = pd[2];
    qd1 = vx + k12 * vy + k13 * vz;
    qd2 = k21 * vx + vy + k23 * vz;
    qd3 = k31 * vx + k32 * vy + vz;
    vxx = vx * vx;
    vyy = vy * vy;
    vzz = vz * vz;
    d1 = qd1 - vx;
    d2 = qd2 - vy;
    d3 = qd3 - vz;
    c1 = -(vyy + vzz + d1 * d1) / r1; /* eq. 19 */
    c2 = -(vxx + vzz + d2 * d2) / r2;
    c3 = -(vxx + vyy + d3 * d3) / r3;
    mq = F->m.mq;
    mu = F->m.mu;
    fv = F->fv;
    fc = F->fc;
    ve = F->ve;
    f1 = force[0] - fv * qd1 - fc * tanh(qd1 / ve) - mq * c1;
    f2 = force[1] - fv * qd2 - fc * tanh(qd2 / ve) - F->m.wq - mq * c2;
    f3 = force[2] - fv * qd3 - fc * tanh(qd3 / ve) - mq * c3;
    b1 = f1 + k21 * f2 + k31 * f3 - mu * c1; /* K^T f - mu c + G_p */
    b2 = k12 * f1 + f2 + k32 * f3 - mu * c2 - F->m.wp;
    b3 = k13 * f1 + k23 * f2 + f3 - mu * c3;
    ad = F->a_diag; /* A_p = m_q K^T K + mu (K + K^T) + m_P I */
    a11 = mq * (1.0 + k21 * k21 + k31 * k31) + ad;
    a22 = mq * (k12 * k12 + 1.0 + k32 * k32) + ad;
    a33 = mq * (k13 * k13 + k23 * k23 + 1.0) + ad;
    a12 = mq * (k12 + k21 + k31 * k32) + mu * (k12 + k21);
    a13 = mq * (k13 + k21 * k23 + k31) + mu * (k13 + k31);
    a23 = mq * (k12 * k13 + k23 + k32) + mu * (k23 + k32);
    solve_sym3(a11, a12, a13, a22, a23, a33, b1, b2, b3, pdd);
    return 1;
}

void og_inverse_init(OgInverse *inv, const OgRobot *r, double load_mass)
{
    inv->robot = r;
    og_masses(r, load_mass, &inv->m);
}

int og_inverse(const OgInverse *inv, const double q[3], const double qd[3], const double qdd[3],
               const double *friction_velocity, double force[3], char *msg, size_t cap)
{
    const OgMasses *M = &inv->m;
    double p[3], rho[3], K[3][3], J[3][3], pd[3], c[3], e[3], pdd[3], ff[3], w[3], Jv[3];
    if (!og_dgm(inv->robot, q, p, msg, cap)) {
        return 0;
    }
    rho[0] = q[0] - p[0];
    rho[1] = q[1] - p[1];
    rho[2] = q[2] - p[2];
    og_inverse_jacobian_from_radii(p, rho, K);
    og_inv3(K, J);
    og_matvec3(J, qd, pd);
    og_second_order_term(rho, pd, qd, c);
    e[0] = qdd[0] - c[0];
    e[1] = qdd[1] - c[1];
    e[2] = qdd[2] - c[2];
    og_matvec3(J, e, pdd);
    og_friction_force(inv->robot, friction_velocity != NULL ? friction_velocity : qd, ff);
    w[0] = M->mu * qdd[0] + M->mP * pdd[0];
    w[1] = M->mu * qdd[1] + M->mP * pdd[1] + M->wp;
    w[2] = M->mu * qdd[2] + M->mP * pdd[2];
    og_tmatvec3(J, w, Jv);
    force[0] = M->mq * qdd[0] + ff[0] + M->mu * pdd[0] + Jv[0];
    force[1] = M->mq * qdd[1] + ff[1] + M->wq + M->mu * pdd[1] + Jv[1];
    force[2] = M->mq * qdd[2] + ff[2] + M->mu * pdd[2] + Jv[2];
    return 1;
}

int og_mass_matrix(const OgRobot *r, const double q[3], double load_mass, double A[3][3], char *msg, size_t cap)
{
    double p[3], rho[3], K[3][3], J[3][3];
    OgMasses M;
    int i, j, k;
    if (!og_dgm(r, q, p, msg, cap)) {
        return 0;
    }
    rho[0] = q[0] - p[0];
    rho[1] = q[1] - p[1];
    rho[2] = q[2] - p[2];
    og_inverse_jacobian_from_radii(p, rho, K);
    og_inv3(K, J);
    og_masses(r, load_mass, &M);
    for (i = 0; i < 3; i++) {
        for (j = 0; j < 3; j++) {
            double sum = 0.0; /* Python's sum() starts from 0 and adds left to right */
            for (k = 0; k < 3; k++) {
                sum += J[k][i] * J[k][j];
            }
            A[i][j] = (i == j ? M.mq : 0.0) + M.mu * (J[i][j] + J[j][i]) + M.mP * sum;
        }
    }
    return 1;
}

/* ---- integration -------------------------------------------------------------------------------- */

int og_substep_count(double step_size, double max_substep)
{
    /* the relative slack keeps h = n * max_substep from rounding up to n + 1 */
    const double n = ceil(step_size / max_substep * (1.0 - 1e-12));
    if (!(n >= 1.0)) {
        return 1;
    }
    return n > 1e9 ? 1000000000 : (int)n;
}

int og_rk4_step(const OgForward *f, const double force[3], double p[3], double v[3], double h, char *msg,
                size_t cap)
{
    const double hh = 0.5 * h;
    const double s = h / 6.0;
    double a1[3], a2[3], a3[3], a4[3], p2[3], v2[3], p3[3], v3[3], p4[3], v4[3];
    int i;
    if (!og_forward(f, p, v, force, a1, msg, cap)) {
        return 0;
    }
    for (i = 0; i < 3; i++) {
        p2[i] = p[i] + hh * v[i];
        v2[i] = v[i] + hh * a1[i];
    }
    if (!og_forward(f, p2, v2, force, a2, msg, cap)) {
        return 0;
    }
    for (i = 0; i < 3; i++) {
        p3[i] = p[i] + hh * v2[i];
        v3[i] = v[i] + hh * a2[i];
    }
    if (!og_forward(f, p3, v3, force, a3, msg, cap)) {
        return 0;
    }
    for (i = 0; i < 3; i++) {
        p4[i] = p[i] + h * v3[i];
        v4[i] = v[i] + h * a3[i];
    }
    if (!og_forward(f, p4, v4, force, a4, msg, cap)) {
        return 0;
    }
    for (i = 0; i < 3; i++) {
        p[i] = p[i] + s * (v[i] + 2.0 * (v2[i] + v3[i]) + v4[i]);
        v[i] = v[i] + s * (a1[i] + 2.0 * (a2[i] + a3[i]) + a4[i]);
    }
    return 1;
}
