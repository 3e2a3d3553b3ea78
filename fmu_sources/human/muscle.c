/* Hill-type muscle with a rigid tendon (see muscle.h). */
#include <math.h>
#include <pthread.h>
#include <stdbool.h>
#include <stddef.h>

#include "muscle.h"
#include "variables.h" /* generated: the law's constants (model.yaml) */

/* DAS's curves are the cubic splines of OpenSim's SimmSpline (Forsythe, Malcolm, Moler 1977,
 * "Computer Methods for Mathematical Computations", routine spline: end conditions from the third
 * divided differences; straight lines beyond the end knots) through the knots below, as
 * das4_v4.osim gives them to its Schutte1993Muscle_Deprecated elements (model.yaml's constants). */
#define MAX_KNOTS 21

typedef struct {
    int n;
    double x[MAX_KNOTS], y[MAX_KNOTS];
    double b[MAX_KNOTS], c[MAX_KNOTS], d[MAX_KNOTS];
    double area[MAX_KNOTS]; /* integral from x[0] to x[k] */
} Spline;

typedef struct {
    Spline active, passive;
    double passive_slack; /* where the passive spline leaves zero (its own knots) */
    double slack_area;    /* the passive spline's integral from its first knot to passive_slack */
} CurveSet;

/* MUSCLE_CURVES_DAS3: DAS3's 138 elements give no active curve, so OpenSim's default for the class
 * holds; each gives the passive knots below stretched by its passive slack length.
 * MUSCLE_CURVES_DAS4_FOREARM: the curves DAS4 gives its forearm and hand muscles. */
static const struct {
    int n_active, n_passive;
    double active[2][MAX_KNOTS], passive[2][MAX_KNOTS], passive_slack;
} KNOTS[MUSCLE_CURVE_SETS] = {
    {MUSCLE_DAS3_ACTIVE_X_COUNT, MUSCLE_DAS3_PASSIVE_X_COUNT,
     {MUSCLE_DAS3_ACTIVE_X, MUSCLE_DAS3_ACTIVE_Y}, {MUSCLE_DAS3_PASSIVE_X, MUSCLE_DAS3_PASSIVE_Y},
     MUSCLE_DAS3_PASSIVE_SLACK},
    {MUSCLE_DAS4_FOREARM_ACTIVE_X_COUNT, MUSCLE_DAS4_FOREARM_PASSIVE_X_COUNT,
     {MUSCLE_DAS4_FOREARM_ACTIVE_X, MUSCLE_DAS4_FOREARM_ACTIVE_Y},
     {MUSCLE_DAS4_FOREARM_PASSIVE_X, MUSCLE_DAS4_FOREARM_PASSIVE_Y}, MUSCLE_DAS4_FOREARM_PASSIVE_SLACK},
};

/* Schutte (1992) force-velocity as OpenSim's Schutte1993Muscle_Deprecated inverts it (fibre
 * velocity in units of l_opt / time_scale = v_max l_opt): the Hill hyperbola KV (1 + v) / (KV - v)
 * shortening, (FV_ECCENTRIC v + k) / (v + k) with k = FV_SLOPE KV / (KV + 1) lengthening, and a
 * parallel damping d v (MuscleParameters.fibre_damping) that acts at any activation. */
static const double FV_KV = MUSCLE_FV_KV, FV_SLOPE = MUSCLE_FV_SLOPE, FV_ECCENTRIC = MUSCLE_FV_ECCENTRIC;

static void spline_fit(Spline *s, int n, const double *x, const double *y) {
    double *b = s->b, *c = s->c, *d = s->d;
    s->n = n;
    for (int i = 0; i < n; i++) s->x[i] = x[i], s->y[i] = y[i];
    d[0] = x[1] - x[0];
    c[1] = (y[1] - y[0]) / d[0];
    for (int i = 1; i < n - 1; i++) {
        d[i] = x[i + 1] - x[i];
        b[i] = 2 * (d[i - 1] + d[i]);
        c[i + 1] = (y[i + 1] - y[i]) / d[i];
        c[i] = c[i + 1] - c[i];
    }
    b[0] = -d[0];
    b[n - 1] = -d[n - 2];
    c[0] = c[n - 1] = 0;
    if (n > 3) {
        c[0] = c[2] / (x[3] - x[1]) - c[1] / (x[2] - x[0]);
        c[n - 1] = c[n - 2] / (x[n - 1] - x[n - 3]) - c[n - 3] / (x[n - 2] - x[n - 4]);
        c[0] = c[0] * d[0] * d[0] / (x[3] - x[0]);
        c[n - 1] = -c[n - 1] * d[n - 2] * d[n - 2] / (x[n - 1] - x[n - 4]);
    }
    for (int i = 1; i < n; i++) { /* forward elimination */
        double t = d[i - 1] / b[i - 1];
        b[i] -= t * d[i - 1];
        c[i] -= t * c[i - 1];
    }
    c[n - 1] /= b[n - 1];
    for (int i = n - 2; i >= 0; i--) c[i] = (c[i] - d[i] * c[i + 1]) / b[i];
    b[n - 1] = (y[n - 1] - y[n - 2]) / d[n - 2] + d[n - 2] * (c[n - 2] + 2 * c[n - 1]);
    for (int i = 0; i < n - 1; i++) {
        b[i] = (y[i + 1] - y[i]) / d[i] - d[i] * (c[i + 1] + 2 * c[i]);
        d[i] = (c[i + 1] - c[i]) / d[i];
        c[i] *= 3;
    }
    c[n - 1] *= 3;
    d[n - 1] = d[n - 2];
    s->area[0] = 0;
    for (int i = 0; i < n - 1; i++) {
        double h = x[i + 1] - x[i];
        s->area[i + 1] = s->area[i] + h * (y[i] + h * (b[i] / 2 + h * (c[i] / 3 + h * d[i] / 4)));
    }
}

/* The segment of u: -1 before the first knot, n - 1 beyond the last (straight lines there). */
static int spline_segment(const Spline *s, double u) {
    if (u < s->x[0]) return -1;
    int lo = 0, hi = s->n - 1;
    if (u >= s->x[hi]) return hi;
    while (hi - lo > 1) {
        int mid = (lo + hi) / 2;
        if (u >= s->x[mid]) lo = mid; else hi = mid;
    }
    return lo;
}

static double spline_value(const Spline *s, double u, double *slope) {
    int i = spline_segment(s, u);
    if (i < 0 || i == s->n - 1) {
        int k = i < 0 ? 0 : i;
        if (slope) *slope = s->b[k];
        return s->y[k] + (u - s->x[k]) * s->b[k];
    }
    double h = u - s->x[i];
    if (slope) *slope = s->b[i] + h * (2 * s->c[i] + 3 * h * s->d[i]);
    return s->y[i] + h * (s->b[i] + h * (s->c[i] + h * s->d[i]));
}

/* The integral of the spline from x[0] to u (u >= x[0]). */
static double spline_area(const Spline *s, double u) {
    int i = spline_segment(s, u);
    double h = u - s->x[i];
    if (i == s->n - 1) return s->area[i] + h * (s->y[i] + h * s->b[i] / 2);
    return s->area[i] + h * (s->y[i] + h * (s->b[i] / 2 + h * (s->c[i] / 3 + h * s->d[i] / 4)));
}

/* The splines' coefficients, fitted once per process on first use (every caller fits the same
 * ones): pthread_once, as instances may start in parallel threads (a master that steps its FMUs
 * concurrently). */
static CurveSet curve_sets[MUSCLE_CURVE_SETS];
static pthread_once_t curve_sets_fitted = PTHREAD_ONCE_INIT;

static void fit_curve_sets(void) {
    for (int k = 0; k < MUSCLE_CURVE_SETS; k++) {
        CurveSet *set = &curve_sets[k];
        spline_fit(&set->active, KNOTS[k].n_active, KNOTS[k].active[0], KNOTS[k].active[1]);
        spline_fit(&set->passive, KNOTS[k].n_passive, KNOTS[k].passive[0], KNOTS[k].passive[1]);
        set->passive_slack = KNOTS[k].passive_slack;
        set->slack_area = spline_area(&set->passive, set->passive_slack);
    }
}

static const CurveSet *curve_set(int which) {
    pthread_once(&curve_sets_fitted, fit_curve_sets);
    return &curve_sets[which];
}

/* OpenSim sets a negative active spline value to zero. */
static double active_force_length(int curves, double l, double *slope) {
    double f = spline_value(&curve_set(curves)->active, l, slope);
    if (f <= 0 && slope) *slope = 0;
    return f > 0 ? f : 0;
}

/* The passive spline in the units of its own knots, x = l̃ s_0 / s for an element whose passive
 * force starts at s; zero (fibres do not push) up to s, where DAS's knots are zero. */
static double passive_stretch(const CurveSet *set, double l, double slack) {
    return l * set->passive_slack / slack;
}

static double passive_force_length(int curves, double l, double slack, double *slope) {
    const CurveSet *set = curve_set(curves);
    double x = passive_stretch(set, l, slack), dx = set->passive_slack / slack;
    if (x <= set->passive_slack) {
        if (slope) *slope = 0;
        return 0;
    }
    double f = spline_value(&set->passive, x, slope);
    if (f <= 0) f = 0, dx = 0;
    if (slope) *slope *= dx;
    return f;
}

/* f_V of the fibre speed ṽ (lengthening positive): no force shortening faster than v_max. At
 * ṽ = 0 the slope is that of the shortening branch. */
static double force_velocity(double v, double *slope) {
    if (v <= -1) {
        if (slope) *slope = 0;
        return 0;
    }
    if (v <= 0) {
        if (slope) *slope = FV_KV * (1 + FV_KV) / ((FV_KV - v) * (FV_KV - v));
        return FV_KV * (1 + v) / (FV_KV - v);
    }
    const double k = FV_SLOPE * FV_KV / (FV_KV + 1);
    if (slope) *slope = (FV_ECCENTRIC - 1) * k / ((v + k) * (v + k));
    return (FV_ECCENTRIC * v + k) / (v + k);
}

double muscle_active_force_length(int curves, double l) {
    return active_force_length(curves, l, NULL);
}
double muscle_force_velocity(double v) { return force_velocity(v, NULL); }
double muscle_passive_force_length(int curves, double l, double slack) {
    return passive_force_length(curves, l, slack, NULL);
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
    double fL = active_force_length(p->curves, l, &dfL), fV = force_velocity(v, &dfV);
    double fP = passive_force_length(p->curves, l, p->passive_slack, &dfP);
    /* The parallel damping belongs to the passive part: it acts at any activation. */
    double damped = fP + p->fibre_damping * v;
    double active = p->f_max * fL * fV * c, passive = p->f_max * damped * c;
    double force = u * active + passive;
    if (force <= 0) { /* fibres do not push */
        *out = (MuscleState){.psi = active, .fibre_length = l, .fibre_speed = v};
        return;
    }
    /* dl̃/dl_MT = cos(alpha) / l_opt; dṽ/dl_MT = l̇_MT dcos(alpha) / (v_max l_opt). */
    double dl = c / p->l_opt, dv = velocity * g.dcos_alpha / speed_unit;
    double stiffness = p->f_max * ((u * dfL * fV + dfP) * dl * c + (u * fL * dfV + p->fibre_damping) * dv * c +
                                   (u * fL * fV + damped) * g.dcos_alpha);
    *out = (MuscleState){.force = force, .psi = active, .fibre_length = l, .fibre_speed = v,
                         .stiffness = stiffness,
                         .damping = p->f_max * (u * fL * dfV + p->fibre_damping) * c * c / speed_unit};
}

/* F_max l_opt times the integral of f_P from s to l̃: d(energy)/d(l_MT) = F_max f_P cos(alpha)
 * because d(l̃)/d(l_MT) = cos(alpha) / l_opt. In the spline's own units x = l̃ s_0 / s the
 * integral is s / s_0 times that of the spline from s_0 to x. */
double muscle_passive_energy(const MuscleParameters *p, double length) {
    FibreGeometry g;
    if (!fibre_geometry(p, length, &g)) return 0;
    const CurveSet *set = curve_set(p->curves);
    double x = passive_stretch(set, g.fibre_length / p->l_opt, p->passive_slack);
    if (x <= set->passive_slack) return 0;
    double integral = spline_area(&set->passive, x) - set->slack_area;
    return p->f_max * p->l_opt * p->passive_slack / set->passive_slack * integral;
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
    if (!(p->fibre_damping >= 0) || !isfinite(p->fibre_damping)) return "fibre damping must be >= 0";
    if (p->curves < 0 || p->curves >= MUSCLE_CURVE_SETS) return "unknown set of muscle curves";
    return NULL;
}
