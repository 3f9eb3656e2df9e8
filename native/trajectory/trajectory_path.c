/* See trajectory_path.h; the Python reference is orthoglide_model.trajectories. */
#include "trajectory_path.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "model.h"
#include "trajectory_peaks.h" /* generated at build time */


#define TRAJ_PI 3.14159265358979323846 /* math.pi */
#define TWO_PI (2.0 * TRAJ_PI)

const char *const TRAJ_SHAPES_TEXT = "triangle, circle, hold";
const char *const TRAJ_PLANES_TEXT = "xy, yz, zx";

void traj_quintic(double tau, double out[3])
{
    double t2 = tau * tau;
    out[0] = t2 * tau * (10.0 + tau * (-15.0 + 6.0 * tau));
    out[1] = t2 * (30.0 + tau * (-60.0 + 30.0 * tau));
    out[2] = tau * (60.0 + tau * (-180.0 + 120.0 * tau));
}

static void embed(const double c[3], int iu, int iv, double u, double v, double out[3])
{
    out[0] = c[0];
    out[1] = c[1];
    out[2] = c[2];
    out[iu] += u;
    out[iv] += v;
}

static int fail(char *msg, size_t size, const char *name, double value, const char *unit, const char *rule)
{
    char r[40];
    snprintf(msg, size, "%s = %s %s %s", name, model_repr(value, r), unit, rule);
    return -1;
}

int traj_init(traj_path *path, const char *shape, double max_acceleration, double size,
              const double center[3], const char *plane, double start_delay, char *msg, size_t msg_size)
{
    static const char *const axis_names[3] = {"center_x", "center_y", "center_z"};
    int i, k;
    memset(path, 0, sizeof *path);
    if (shape == NULL || (strcmp(shape, "triangle") && strcmp(shape, "circle") && strcmp(shape, "hold"))) {
        snprintf(msg, msg_size, "shape = '%s' is not allowed; allowed: %s", shape ? shape : "", TRAJ_SHAPES_TEXT);
        return -1;
    }
    path->shape = !strcmp(shape, "triangle") ? TRAJ_TRIANGLE : !strcmp(shape, "circle") ? TRAJ_CIRCLE : TRAJ_HOLD;
    if (plane != NULL && !strcmp(plane, "xy")) {
        path->iu = 0; path->iv = 1;
    } else if (plane != NULL && !strcmp(plane, "yz")) {
        path->iu = 1; path->iv = 2;
    } else if (plane != NULL && !strcmp(plane, "zx")) {
        path->iu = 2; path->iv = 0;
    } else {
        snprintf(msg, msg_size, "plane = '%s' is not allowed; allowed: %s", plane ? plane : "", TRAJ_PLANES_TEXT);
        return -1;
    }
    for (i = 0; i < 3; i++) {
        if (!isfinite(center[i]))
            return fail(msg, msg_size, axis_names[i], center[i], "m", "must be a finite number");
        path->center[i] = center[i];
    }
    if (!isfinite(start_delay))
        return fail(msg, msg_size, "start_delay", start_delay, "s", "must be a finite number");
    if (start_delay < 0.0)
        return fail(msg, msg_size, "start_delay", start_delay, "s", "must be >= 0");
    path->start_delay = start_delay;
    if (path->shape != TRAJ_HOLD) {
        if (!isfinite(max_acceleration))
            return fail(msg, msg_size, "max_acceleration", max_acceleration, "m/s2", "must be a finite number");
        if (max_acceleration <= 0.0)
            return fail(msg, msg_size, "max_acceleration", max_acceleration, "m/s2", "must be > 0 (and finite)");
        if (!isfinite(size))
            return fail(msg, msg_size, "size", size, "m", "must be a finite number");
        if (size <= 0.0)
            return fail(msg, msg_size, "size", size, "m", "must be > 0 (and finite)");
    }
    path->max_acceleration = max_acceleration;
    path->size = size;
    if (path->shape == TRAJ_TRIANGLE) {
        double radius = size / sqrt(3.0);
        path->segment_time = sqrt(TRAJ_TRIANGLE_PEAK * size / max_acceleration);
        for (k = 0; k < 3; k++) {
            double angle = 0.5 * TRAJ_PI + k * TWO_PI / 3.0;
            embed(path->center, path->iu, path->iv, radius * cos(angle), radius * sin(angle), path->vertices[k]);
        }
        memcpy(path->vertices[3], path->vertices[0], sizeof path->vertices[0]);
    } else if (path->shape == TRAJ_CIRCLE) {
        path->segment_time = sqrt(TRAJ_CIRCLE_PEAK * 0.5 * size / max_acceleration);
        embed(path->center, path->iu, path->iv, 0.5 * size, 0.0, path->vertices[0]);
    } else {
        path->segment_time = 0.0;
        memcpy(path->vertices[0], path->center, sizeof path->vertices[0]);
    }
    return 0;
}

double traj_duration(const traj_path *path)
{
    return path->shape == TRAJ_TRIANGLE ? 3.0 * path->segment_time : path->segment_time;
}

double traj_end_time(const traj_path *path)
{
    return path->start_delay + traj_duration(path);
}

static void set3(double *out, double a, double b, double c)
{
    if (out) {
        out[0] = a;
        out[1] = b;
        out[2] = c;
    }
}

void traj_state(const traj_path *path, double t, double p[3], double pd[3], double pdd[3])
{
    static const double zero[3] = {0.0, 0.0, 0.0};
    double tm = t - path->start_delay, T = path->segment_time, s[3];
    if (path->shape == TRAJ_HOLD || tm <= 0.0 || tm >= traj_duration(path)) {
        const double *v = path->vertices[0];
        set3(p, v[0], v[1], v[2]);
        set3(pd, 0.0, 0.0, 0.0);
        set3(pdd, 0.0, 0.0, 0.0);
        return;
    }
    if (path->shape == TRAJ_TRIANGLE) {
        int edge = (int)(tm / T);
        const double *a, *b;
        double d[3], k1, k2;
        if (edge > 2)
            edge = 2;
        traj_quintic((tm - edge * T) / T, s);
        a = path->vertices[edge];
        b = path->vertices[edge + 1];
        d[0] = b[0] - a[0];
        d[1] = b[1] - a[1];
        d[2] = b[2] - a[2];
        k1 = s[1] / T;
        k2 = s[2] / (T * T);
        set3(p, a[0] + s[0] * d[0], a[1] + s[0] * d[1], a[2] + s[0] * d[2]);
        set3(pd, k1 * d[0], k1 * d[1], k1 * d[2]);
        set3(pdd, k2 * d[0], k2 * d[1], k2 * d[2]);
        return;
    }
    {   /* circle */
        double R = 0.5 * path->size, theta, w, wd, c, sn, out[3];
        traj_quintic(tm / T, s);
        theta = TWO_PI * s[0];
        w = TWO_PI * s[1] / T;
        wd = TWO_PI * s[2] / (T * T);
        c = cos(theta);
        sn = sin(theta);
        embed(path->center, path->iu, path->iv, R * c, R * sn, out);
        set3(p, out[0], out[1], out[2]);
        embed(zero, path->iu, path->iv, -R * w * sn, R * w * c, out);
        set3(pd, out[0], out[1], out[2]);
        embed(zero, path->iu, path->iv, -R * (wd * sn + w * w * c), R * (wd * c - w * w * sn), out);
        set3(pdd, out[0], out[1], out[2]);
    }
}

char *traj_describe(const traj_path *path, char *buf, size_t size)
{
    static const char *const plane_names[3] = {"xy", "yz", "zx"};
    const double *c = path->center;
    if (path->shape == TRAJ_HOLD) {
        snprintf(buf, size, "hold at (%.6g, %.6g, %.6g) m", c[0], c[1], c[2]);
        return buf;
    }
    snprintf(buf, size, "%s (%s size = %.6g m, plane %s) centred at (%.6g, %.6g, %.6g) m",
             path->shape == TRAJ_TRIANGLE ? "triangle" : "circle", path->shape == TRAJ_TRIANGLE ? "edge" : "diameter",
             path->size, plane_names[path->iu], c[0], c[1], c[2]);
    return buf;
}
