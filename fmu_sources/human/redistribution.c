/* The redistributed demand (see redistribution.h). */
#include <math.h>
#include <string.h>

#include "linear.h"
#include "redistribution.h"

#define NQ HUMAN_DOF
#define NM HUMAN_MUSCLES

#define REGULARIZATION 1e-6 /* ε relative to the mean diagonal of Σ r_i r_i^T */
#define MAX_ITERATIONS 50
#define ARMIJO 0.25         /* sufficient decrease of the line search */

/* The dual problem in λ: rows r_i = Ψ_i J_M,i, so that u_d,i = max(0, r_i λ). A muscle crosses
 * only some joints: each row also lists its nonzero entries. */
typedef struct {
    double r[NM][NQ];
    int nonzero[NM][NQ], count[NM];
    double b[NQ]; /* tau_d - J_M^T F_P */
    double eps;
} Dual;

static double row_dot(const double r[NQ], const double x[NQ]) {
    double sum = 0;
    for (int j = 0; j < NQ; j++) sum += r[j] * x[j];
    return sum;
}

static double muscle_dot(const Dual *p, int i, const double x[NQ]) {
    double sum = 0;
    for (int k = 0; k < p->count[i]; k++) sum += p->r[i][p->nonzero[i][k]] * x[p->nonzero[i][k]];
    return sum;
}

/* u_d,i = max(0, r_i λ) */
static double activation_of(double s) { return s > 0 ? s : 0; }

/* φ(λ) = ½ Σ max(0, r_i λ)² + ½ ε |λ|² - b λ */
static double objective(const Dual *p, const double lambda[NQ]) {
    double phi = 0;
    for (int i = 0; i < NM; i++) {
        double s = muscle_dot(p, i, lambda);
        if (s > 0) phi += 0.5 * s * s;
    }
    return phi + 0.5 * p->eps * row_dot(lambda, lambda) - row_dot(p->b, lambda);
}

/* Newton's system at λ: H = Σ_pulling r_i r_i^T + ε I and the gradient of φ; the pulling set
 * (every muscle if `everyone`, for the first step). */
static void newton_system(const Dual *p, const double lambda[NQ], bool everyone, double H[NQ * NQ],
                          double gradient[NQ], bool pulling[NM]) {
    memset(H, 0, sizeof(double) * NQ * NQ);
    for (int j = 0; j < NQ; j++) {
        H[j * NQ + j] = p->eps;
        gradient[j] = p->eps * lambda[j] - p->b[j];
    }
    for (int i = 0; i < NM; i++) {
        double s = muscle_dot(p, i, lambda);
        pulling[i] = everyone || s > 0;
        for (int k = 0; k < p->count[i]; k++) {
            int a = p->nonzero[i][k];
            gradient[a] += p->r[i][a] * activation_of(s);
            if (pulling[i])
                for (int l = 0; l < p->count[i]; l++) {
                    int c = p->nonzero[i][l];
                    H[a * NQ + c] += p->r[i][a] * p->r[i][c];
                }
        }
    }
}

/* Minimises φ from the given λ; from λ = 0 the first step is taken as if every muscle pulled (the
 * weighted pseudo-inverse C² J_M (J_M^T C² J_M + ε)^-1 with C = Ψ). On return H is Newton's
 * matrix at λ (not factorized) and pulling its set. */
static bool solve_dual(const Dual *p, double lambda[NQ], double H[NQ * NQ], bool pulling[NM]) {
    double gradient[NQ], step[NQ], M[NQ * NQ], trial[NQ];
    bool cold = row_dot(lambda, lambda) == 0;
    for (int iteration = 0; iteration < MAX_ITERATIONS; iteration++) {
        newton_system(p, lambda, cold && iteration == 0, H, gradient, pulling);
        memcpy(M, H, sizeof M);
        for (int j = 0; j < NQ; j++) step[j] = -gradient[j];
        if (!solve_linear(NQ, M, step)) return false;
        /* A full step that keeps the set lands on the stationary point of this set's quadratic,
         * which then is the minimum of φ; otherwise the line search. */
        bool same = true;
        for (int j = 0; j < NQ; j++) trial[j] = lambda[j] + step[j];
        for (int i = 0; i < NM && same; i++) same = (muscle_dot(p, i, trial) > 0) == pulling[i];
        if (same) { /* H and pulling are those of the new λ too */
            memcpy(lambda, trial, sizeof(double) * NQ);
            return true;
        }
        double phi = objective(p, lambda), slope = row_dot(gradient, step), t = 1.0;
        for (int k = 0; k < 60; k++, t *= 0.5) {
            for (int j = 0; j < NQ; j++) trial[j] = lambda[j] + t * step[j];
            if (objective(p, trial) <= phi + ARMIJO * t * slope) break;
        }
        memcpy(lambda, trial, sizeof(double) * NQ);
    }
    return false;
}

bool redistribute_demand(const double J_M[NM][NQ], const double psi[NM], const double passive[NM],
                         bool derivatives, double lambda[NQ], DesiredForces *desired) {
    Dual p;
    double trace = 0;
    for (int j = 0; j < NQ; j++) p.b[j] = 0;
    for (int i = 0; i < NM; i++) {
        p.count[i] = 0;
        for (int j = 0; j < NQ; j++) {
            p.r[i][j] = psi[i] * J_M[i][j];
            if (p.r[i][j] != 0) p.nonzero[i][p.count[i]++] = j;
            trace += p.r[i][j] * p.r[i][j];
            p.b[j] += J_M[i][j] * (desired->F_Md[i] - passive[i]);
        }
    }
    double H[NQ * NQ];
    bool pulling[NM] = {false}, converged = true;
    if (trace > 0) { /* else no muscle can pull: F_d = F_P */
        p.eps = REGULARIZATION * trace / NQ;
        converged = solve_dual(&p, lambda, H, pulling);
    }
    if (derivatives) {
        /* Y = H^-1 J_M^T [∂F_Md/∂q  ∂F_Md/∂q̇] (12 x 24); the derivative rows are Ψ_i r_i Y
         * for the pulling muscles, zero for the others (all of them when none can pull). */
        double Y[NQ * 2 * NQ] = {0};
        for (int i = 0; i < NM && trace > 0; i++)
            for (int a = 0; a < NQ; a++) {
                if (J_M[i][a] == 0) continue;
                for (int c = 0; c < NQ; c++) {
                    Y[a * 2 * NQ + c] += J_M[i][a] * desired->dq[i][c];
                    Y[a * 2 * NQ + NQ + c] += J_M[i][a] * desired->dqd[i][c];
                }
            }
        if (trace > 0) converged = solve_linear_many(NQ, H, Y, 2 * NQ) && converged;
        for (int i = 0; i < NM; i++)
            for (int c = 0; c < NQ; c++) {
                double dq = 0, dqd = 0;
                for (int k = 0; k < p.count[i] && pulling[i]; k++) {
                    int a = p.nonzero[i][k];
                    dq += p.r[i][a] * Y[a * 2 * NQ + c];
                    dqd += p.r[i][a] * Y[a * 2 * NQ + NQ + c];
                }
                desired->dq[i][c] = psi[i] * dq;
                desired->dqd[i][c] = psi[i] * dqd;
            }
    }
    for (int i = 0; i < NM; i++) {
        desired->F_Md[i] = passive[i] + psi[i] * activation_of(muscle_dot(&p, i, lambda));
    }
    return converged;
}
