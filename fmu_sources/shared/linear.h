/* Small dense linear systems: the implicit steps of the human and of the monolithic algorithm. */
#ifndef EXOCOSIM_LINEAR_H
#define EXOCOSIM_LINEAR_H

#include <stdbool.h>

/* Solves A x = b (n x n, row-major; A is overwritten, b becomes x) by Gaussian elimination with
 * partial pivoting; false if A is singular. */
bool solve_linear(int n, double *A, double *b);

#endif
