/* Rotations for the FMUs that do not link MuJoCo: unit quaternions (w, x, y, z) and 3x3 matrices
 * stored row-major. */
#ifndef EXOCOSIM_ROTATION_H
#define EXOCOSIM_ROTATION_H

/* Rotation matrix of a quaternion; the quaternion is normalized first (a zero one gives I). */
void quat_to_matrix(const double q[4], double R[9]);

/* y = R x and y = R^T x. */
void mat_vec(const double R[9], const double x[3], double y[3]);
void mat_t_vec(const double R[9], const double x[3], double y[3]);

/* C = A^T B. */
void mat_t_mat(const double A[9], const double B[9], double C[9]);

void cross(const double a[3], const double b[3], double c[3]);
double dot3(const double a[3], const double b[3]);

#endif
