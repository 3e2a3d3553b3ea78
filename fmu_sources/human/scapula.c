/* Scapulothoracic contact and conoid ligament (see scapula.h). */
#include <math.h>

#include "rotation.h"
#include "scapula.h"

void thorax_contact(const ThoraxContact *c, const double p[3], const double v[3],
                    PointContact *out) {
    /* Position and velocity in the ellipsoid's frame: x = R^T (p - c), R^T v. */
    double x[3], vel[3];
    mat_t_vec(c->rotation, (const double[3]){p[0] - c->centre[0], p[1] - c->centre[1],
                                             p[2] - c->centre[2]}, x);
    mat_t_vec(c->rotation, v, vel);

    /* f, its gradient 2 x_i / r_i^2 and its (diagonal) Hessian 2 / r_i^2. */
    double f = -1, grad[3], hess[3], G2 = 0;
    for (int i = 0; i < 3; i++) {
        double r2 = c->radii[i] * c->radii[i];
        f += x[i] * x[i] / r2;
        grad[i] = 2 * x[i] / r2;
        hess[i] = 2 / r2;
        G2 += grad[i] * grad[i];
    }
    /* Only the centre itself has no gradient; there the depth is the smallest radius. */
    double G = sqrt(G2);
    if (!(G > 1e-12)) {
        double r_min = fmin(c->radii[0], fmin(c->radii[1], c->radii[2]));
        G = 1 / r_min;
        grad[0] = 0, grad[1] = 0, grad[2] = G;
    }
    /* grad g = grad f / G - f (H grad f) / G^3 */
    double grad_g[3], n[3];
    for (int i = 0; i < 3; i++) {
        n[i] = grad[i] / G;
        grad_g[i] = n[i] - f * hess[i] * grad[i] / (G * G * G);
    }
    double d = -f / G, e = c->smoothing, root = sqrt(d * d + e * e);
    double d_smooth = 0.5 * (d + root);
    double d_rate = -(n[0] * vel[0] + n[1] * vel[1] + n[2] * vel[2]);
    /* The damping may at most cancel the elastic normal force: the thorax does not pull. */
    double damping = c->damping * d_rate;
    if (damping < -1) damping = -1;
    double local_force[3];
    for (int i = 0; i < 3; i++)
        local_force[i] = c->stiffness * d_smooth * (grad_g[i] + damping * n[i]);
    mat_vec(c->rotation, local_force, out->force);
    out->depth = d;
    out->energy = 0.25 * c->stiffness * (d * d + d * root + e * e * asinh(d / e));
    /* d d~/dd = (1 + d / root) / 2; the curvature of g is left out of the stiffness. */
    double G_world[3], n_world[3];
    mat_vec(c->rotation, grad_g, G_world);
    mat_vec(c->rotation, n, n_world);
    double k_normal = c->stiffness * 0.5 * (1 + d / root);
    double c_normal = damping > -1 ? c->stiffness * d_smooth * c->damping : 0;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            out->stiffness[3 * i + j] = -k_normal * G_world[i] * G_world[j];
            out->damping[3 * i + j] = -c_normal * n_world[i] * n_world[j];
        }
}

void ligament_evaluate(const Ligament *l, const double a[3], const double b[3],
                       LigamentForce *out) {
    double x[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    double length = sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
    double stretch = length - l->rest_length;
    if (stretch <= 0 || length <= 0) {
        *out = (LigamentForce){0};
        return;
    }
    double tension = l->stiffness * stretch, e[3] = {x[0] / length, x[1] / length, x[2] / length};
    for (int i = 0; i < 3; i++) out->force[i] = -tension * e[i];
    out->tension = tension;
    out->energy = 0.5 * l->stiffness * stretch * stretch;
    /* -k (e e^T + (stretch / length) (I - e e^T)) */
    double lateral = stretch / length;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            out->stiffness[3 * i + j] =
                -l->stiffness * ((1 - lateral) * e[i] * e[j] + lateral * (i == j));
}
