/* Hill-type muscle with a rigid tendon: the force law F_M = f(u, l_M, l̇_M) of eq. (4) and its
 * force-activation slope Ψ = ∂f/∂u of eq. (10).
 *
 * The curves are those of De Groote, Kinney, Rao, Fregly (2016), Ann. Biomed. Eng. 44:2922-2936:
 * active force-length (three Gaussians), force-velocity (inverse sinh), passive force-length
 * (exponential). The passive curve is stretched, as DAS does it, by each element's passive slack
 * length s (the fibre length where passive force starts, 1.0-1.6 l_opt in DAS) and stays at
 * 2 F_max beyond the length where it reaches it, where DAS's passive curves level off too:
 * f_P(l̃) = min(2, g(l̃ / s)), g De Groote's exponential. The tendon is rigid, so the fibre length
 * follows from the musculotendon length; the fibres are pennated with a constant muscle thickness
 * l_opt sin(alpha_opt).
 *
 *   F_M = F_max (u f_L(l̃) f_V(ṽ) + f_P(l̃)) cos(alpha),   Ψ = F_max f_L(l̃) f_V(ṽ) cos(alpha)
 *
 * with l̃ = fibre length / l_opt and ṽ = fibre velocity / (v_max l_opt), lengthening positive.
 * Pure C (no MuJoCo), so the law can be tested on its own. */
#ifndef EXOCOSIM_MUSCLE_H
#define EXOCOSIM_MUSCLE_H

/* One muscle element's parameters (DAS3/DAS4 numbers, from the model file's tendon user data). */
typedef struct {
    double f_max;     /* maximum isometric force [N], including the strength scale */
    double l_opt;     /* optimal fibre length [m] */
    double l_slack;   /* tendon slack length [m] */
    double pennation; /* pennation angle at the optimal fibre length [rad] */
    double v_max;     /* maximum contraction velocity [optimal fibre lengths/s] */
    double passive_slack; /* fibre length where the passive force starts [optimal fibre lengths] */
} MuscleParameters;

/* The muscle's state of force at one instant. */
typedef struct {
    double force;        /* F_M: tension along the musculotendon path [N], >= 0 */
    double psi;          /* Ψ = ∂F_M/∂u [N], >= 0 (eq. 10) */
    double fibre_length; /* l̃: fibre length / l_opt [1] */
    double fibre_speed;  /* ṽ: fibre velocity / (v_max l_opt) [1], lengthening positive */
    double stiffness;    /* ∂F_M/∂l_M at constant u and l̇_M [N/m] */
    double damping;      /* ∂F_M/∂l̇_M at constant u and l_M [N s/m], >= 0 */
} MuscleState;

/* The normalized curves: f_L(1) = 1, f_V(0) = 1, f_P(l̃ <= s) = 0, f_P <= 2. */
double muscle_active_force_length(double fibre_length);
double muscle_force_velocity(double fibre_speed);
double muscle_passive_force_length(double fibre_length, double passive_slack);

/* F_M, Ψ and the derivatives of F_M for activation u (clipped to [0, 1]), musculotendon length
 * [m] and velocity [m/s]. Shorter than its tendon slack length, a musculotendon is slack: all 0. */
void muscle_evaluate(const MuscleParameters *p, double u, double length, double velocity,
                     MuscleState *out);

/* Elastic energy stored in the passive fibres [J]: its derivative with respect to the
 * musculotendon length is the passive part of F_M, so passive muscles conserve energy. */
double muscle_passive_energy(const MuscleParameters *p, double length);

/* A parameter set that cannot describe a muscle (non-positive length, force or speed, pennation
 * outside [0, 90 deg)): returns a static description of the first problem, or NULL if valid. */
const char *muscle_parameters_problem(const MuscleParameters *p);

#endif
