/* Hill-type muscle with a rigid tendon (see muscle.h). */
#include <math.h>
#include <stdbool.h>
#include <stddef.h>

#include "muscle.h"

/* De Groote et al. (2016), supplement: active force-length as a sum of three Gaussians
 * b1 exp(-(l - b2)^2 / (2 (b3 + b4 l)^2)). */
static const double GAUSSIANS[3][4] = {
    {0.814483478343008, 1.055033428970575, 0.162384573599574, 0.063303448465465},
    {0.433004984392647, 0.716775413397760, -0.029947116970696, 0.200356847296188},
    {0.100, 1.000, 0.353553390593274, 0.000},
};

/* Force-velocity d1 asinh(d2 v + d3) + d4 (De Groote et al. 2016). */
static const double FV_D1 = -0.318323436899127, FV_D2 = -8.149156043475250,
                    FV_D3 = -0.374121508647863, FV_D4 = 0.885644059915004;

/* Passive force-length (exp(kpe (x - 1) / e0) - 1) / (exp(kpe) - 1) (De Groote et al. 2016) of
 * x = l̃ / s, up to PASSIVE_MAX (F_max units), the level of DAS's passive curves beyond 1.6 s. */
static const double PASSIVE_KPE = 4.0, PASSIVE_E0 = 0.6, PASSIVE_MAX = 2.0;

/* The sum of the Gaussians and its derivative. */
static double gaussians(double l, double *slope) {
    double sum = 0, d = 0;
    for (int k = 0; k < 3; k++) {
        const double *b = GAUSSIANS[k];
        double width = b[2] + b[3] * l, x = (l - b[1]) / width;
        double g = b[0] * exp(-0.5 * x * x);
        sum += g;
        d += g * (-x / width + x * x * b[3] / width); /* d/dl of -x^2/2 is -x dx/dl */
    }
    if (slope) *slope = d;
    return sum;
}

static double force_velocity_raw(double v, double *slope) {
    double a = FV_D2 * v + FV_D3;
    if (slope) *slope = FV_D1 * FV_D2 / sqrt(a * a + 1);
    return FV_D1 * asinh(a) + FV_D4;
}

/* The published fits give f_L(1) = 0.9994 and f_V(0) = 1.0021; dividing by these values makes the
 * isometric force at the optimal fibre length exactly F_max cos(alpha_opt), as the DAS parameters
 * define it. Each is computed on first use (every caller computes the same value). */
static double active_force_length(double l, double *slope) {
    static double at_optimum = 0;
    if (at_optimum == 0) at_optimum = gaussians(1.0, NULL);
    double f = gaussians(l, slope) / at_optimum;
    if (slope) *slope /= at_optimum;
    return f;
}

/* Shortening faster than v_max gives no force (the fit would turn negative there). */
static double force_velocity(double v, double *slope) {
    static double isometric = 0;
    if (isometric == 0) isometric = force_velocity_raw(0.0, NULL);
    double f = force_velocity_raw(v, slope) / isometric;
    if (slope) *slope = f > 0 ? *slope / isometric : 0;
    return f > 0 ? f : 0;
}

/* Where the exponential reaches PASSIVE_MAX, in units of the passive slack length; computed on
 * first use (every caller computes the same value). */
static double passive_level_stretch(void) {
    static double level = 0;
    if (level == 0)
        level = 1 + PASSIVE_E0 / PASSIVE_KPE * log(PASSIVE_MAX * (exp(PASSIVE_KPE) - 1) + 1);
    return level;
}

/* The fit is negative below the slack length; fibres do not push, so it is cut at zero there. */
static double passive_force_length(double l, double slack, double *slope) {
    const double scale = 1 / (exp(PASSIVE_KPE) - 1);
    double x = l / slack;
    if (x <= 1 || x >= passive_level_stretch()) {
        if (slope) *slope = 0;
        return x <= 1 ? 0 : PASSIVE_MAX;
    }
    double e = exp(PASSIVE_KPE * (x - 1) / PASSIVE_E0);
    if (slope) *slope = PASSIVE_KPE / PASSIVE_E0 * e * scale / slack;
    return (e - 1) * scale;
}

double muscle_active_force_length(double l) { return active_force_length(l, NULL); }
double muscle_force_velocity(double v) { return force_velocity(v, NULL); }
double muscle_passive_force_length(double l, double slack) {
    return passive_force_length(l, slack, NULL);
}

/* Constant-thickness pennation: the fibres' projection on the line of action is
 * x = l_MT - l_slack and their height h = l_opt sin(alpha_opt) is constant, so the fibre length is
 * sqrt(x^2 + h^2), cos(alpha) = x / fibre length and, with a rigid tendon, the fibre velocity is
 * cos(alpha) l̇_MT. Returns false for a slack musculotendon (x <= 0). */
typedef struct {
    double fibre_length; /* [m] */
    double cos_alpha;
    double dcos_alpha;   /* d cos(alpha) / d l_MT = h^2 / fibre length^3 [1/m] */
} FibreGeometry;

static bool fibre_geometry(const MuscleParameters *p, double length, FibreGeometry *g) {
    double x = length - p->l_slack;
    if (x <= 0) return false;
    double h = p->l_opt * sin(p->pennation);
    double l_f = sqrt(x * x + h * h);
    *g = (FibreGeometry){.fibre_length = l_f, .cos_alpha = x / l_f,
                         .dcos_alpha = h * h / (l_f * l_f * l_f)};
    return true;
}

void muscle_evaluate(const MuscleParameters *p, double u, double length, double velocity,
                     MuscleState *out) {
    FibreGeometry g;
    u = u < 0 ? 0 : (u > 1 ? 1 : u);
    if (!fibre_geometry(p, length, &g)) {
        *out = (MuscleState){0};
        return;
    }
    double c = g.cos_alpha, speed_unit = p->v_max * p->l_opt;
    double l = g.fibre_length / p->l_opt, v = c * velocity / speed_unit;
    double dfL, dfV, dfP;
    double fL = active_force_length(l, &dfL), fV = force_velocity(v, &dfV);
    double fP = passive_force_length(l, p->passive_slack, &dfP);
    double active = p->f_max * fL * fV * c, passive = p->f_max * fP * c;
    /* dl̃/dl_MT = cos(alpha) / l_opt; dṽ/dl_MT = l̇_MT dcos(alpha) / (v_max l_opt). */
    double dl = c / p->l_opt, dv = velocity * g.dcos_alpha / speed_unit;
    double stiffness = p->f_max * ((u * dfL * fV + dfP) * dl * c + u * fL * dfV * dv * c +
                                   (u * fL * fV + fP) * g.dcos_alpha);
    *out = (MuscleState){.force = u * active + passive, .psi = active, .fibre_length = l,
                         .fibre_speed = v, .stiffness = stiffness,
                         .damping = p->f_max * u * fL * dfV * c * c / speed_unit};
}

/* F_max l_opt times the integral of f_P from s to l̃: d(energy)/d(l_MT) = F_max f_P cos(alpha)
 * because d(l̃)/d(l_MT) = cos(alpha) / l_opt. With x = l̃ / s the integral is s times that of the
 * exponential over x, linear beyond the level. */
double muscle_passive_energy(const MuscleParameters *p, double length) {
    FibreGeometry g;
    if (!fibre_geometry(p, length, &g)) return 0;
    double x = g.fibre_length / p->l_opt / p->passive_slack, level = passive_level_stretch();
    if (x <= 1) return 0;
    double stretch = fmin(x, level) - 1;
    double integral = ((PASSIVE_E0 / PASSIVE_KPE) * (exp(PASSIVE_KPE * stretch / PASSIVE_E0) - 1) -
                       stretch) / (exp(PASSIVE_KPE) - 1);
    if (x > level) integral += PASSIVE_MAX * (x - level);
    return p->f_max * p->l_opt * p->passive_slack * integral;
}

const char *muscle_parameters_problem(const MuscleParameters *p) {
    if (!(p->f_max >= 0) || !isfinite(p->f_max)) return "maximum force must be >= 0";
    if (!(p->l_opt > 0) || !isfinite(p->l_opt)) return "optimal fibre length must be > 0";
    if (!(p->l_slack >= 0) || !isfinite(p->l_slack)) return "tendon slack length must be >= 0";
    if (!(p->pennation >= 0 && p->pennation < 0.5 * 3.141592653589793))
        return "pennation must be in [0, pi/2)";
    if (!(p->v_max > 0) || !isfinite(p->v_max)) return "maximum contraction velocity must be > 0";
    if (!(p->passive_slack > 0) || !isfinite(p->passive_slack))
        return "passive slack length must be > 0";
    return NULL;
}
