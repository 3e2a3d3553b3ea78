/* Scapulothoracic gliding, part of h_H in eq. (3): the scapula's points TS (trigonum spinae) and
 * AI (angulus inferior) are kept on or outside an ellipsoid fitted to the thorax by a penalty
 * force, and the conoid ligament holds the scapula to the clavicle (DAS3 real-time model,
 * Chadwick et al. 2014, which gives the numbers).
 *
 * Contact of a point p with the ellipsoid (centre c, radii r, rotation R; p' = R^T (p - c)):
 *   f(p)  = sum_i (p'_i / r_i)^2 - 1                  ellipsoid function, < 0 inside
 *   g(p)  = f / |grad f|                              first-order signed distance [m]
 *   d     = -g                                        penetration depth, > 0 inside
 *   d~    = (d + sqrt(d^2 + eps^2)) / 2               smooth max(d, 0)
 *   U     = k (d^2 + d sqrt(d^2 + eps^2) + eps^2 asinh(d / eps)) / 4,   dU/dd = k d~
 *   F     = -grad U = k d~ grad g  (+ normal damping k d~ c ḋ n, ḋ = -n.v, n = grad f / |grad f|)
 * The elastic part is the gradient of U, so the contact stores and returns energy exactly; the
 * damping part vanishes with d~ (Hunt-Crossley) and only dissipates.
 *
 * Pure C (no MuJoCo): the caller turns the point forces into joint torques. */
#ifndef EXOCOSIM_SCAPULA_H
#define EXOCOSIM_SCAPULA_H

typedef struct {
    double centre[3];   /* ellipsoid centre, world [m] */
    double rotation[9]; /* ellipsoid axes in world coordinates (row-major R, columns = axes) */
    double radii[3];    /* semi-axes along its own axes [m] */
    double stiffness;   /* k [N/m] */
    double smoothing;   /* eps [m] */
    double damping;     /* c [s/m], Hunt-Crossley coefficient; 0: conservative */
} ThoraxContact;

typedef struct {
    double force[3];     /* on the point, world [N] */
    double depth;        /* d [m], positive inside the thorax */
    double energy;       /* U [J] (zero at d = 0) */
    double stiffness[9]; /* ∂force/∂p, its normal part -k d~' grad g grad g^T (row-major) [N/m] */
    double damping[9];   /* ∂force/∂v [N s/m] */
} PointContact;

/* Contact force on a point with world position p and velocity v. */
void thorax_contact(const ThoraxContact *c, const double p[3], const double v[3],
                    PointContact *out);

/* The conoid ligament: a tension-only linear spring between a clavicle and a scapula point. */
typedef struct {
    double stiffness;   /* [N/m] */
    double rest_length; /* [m] */
} Ligament;

typedef struct {
    double force[3];     /* on the second point (scapula), world [N]; the first gets the opposite */
    double tension;      /* [N], >= 0 */
    double energy;       /* [J] */
    double stiffness[9]; /* ∂force/∂(b - a) (row-major) [N/m] */
} LigamentForce;

void ligament_evaluate(const Ligament *l, const double a[3], const double b[3], LigamentForce *out);

#endif
