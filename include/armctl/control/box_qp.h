#ifndef ARMCTL_CONTROL_BOX_QP_H_
#define ARMCTL_CONTROL_BOX_QP_H_

/* The quadratic program of a model predictive controller, in C99 without allocation: the
 * library's MPC (control/mpc.hpp) and the exported C units run this same file.
 *
 *   minimise    f(z) = 1/2 z' H z + c' z + 1/2 w sum_i max(0, G_i z - h_i)^2
 *   subject to  lo <= z <= hi
 *
 * H (n x n) is symmetric positive definite, G (m x n) holds the soft rows (a state box
 * violated at a price, so that the problem always has a solution) and w >= 0 is their
 * penalty. f is convex and continuously differentiable with a piecewise constant Hessian.
 *
 * Without soft rows (m = 0) the method is a primal active-set method on the bounds (Nocedal &
 * Wright, Numerical Optimization, 2nd ed., algorithm 16.3): a working set of variables fixed at
 * a bound; each iteration minimises f exactly over the others (a Cholesky solve), steps towards
 * that minimiser as far as the box allows and fixes the variable it stops at (every free
 * variable at a bound that the step would push out, at once), or, at the face's minimiser,
 * frees the bound whose multiplier has the wrong sign. It ends in finitely many iterations:
 * from a warm start whose active bounds are the solution's, in one; from a cold start, in about
 * one per active bound.
 *
 * With soft rows it is Bertsekas's projected Newton method (SIAM J. Control Optim. 20(2),
 * 1982), f being only piecewise quadratic: at each iteration the bounds that are active (within
 * eps of the bound, the gradient pushing out) are held, a Newton step on the generalised Hessian
 * H + w sum_{G_i z > h_i} G_i' G_i is taken in the free variables, and an Armijo search along
 * the projection arc z(a) = P(z + a d) accepts it. Once the active bounds and the violated rows
 * are those of the solution, the full step lands on it.
 *
 * The result is optimal (ARMCTL_QP_SOLVED) when its projected gradient (grad f, its entries at a
 * bound that push outwards dropped) is at most `tolerance` times the gradient's scale
 * ||c||_inf + ||grad f - c||_inf, a test in the gradient's units that no scaling of the problem
 * changes; or when the Newton step's predicted decrease is below the rounding of f itself (64
 * eps times the size of its terms): optimal to working precision (with soft rows when the arc
 * search finds no decrease; on the box alone at a face's minimiser whose multipliers are all
 * right). */

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* armctl export: the types begin (an exported unit copies them, renamed). */
/* What a solve reports. */
typedef enum {
  ARMCTL_QP_SOLVED = 0,          /* the projected gradient is within the tolerance */
  ARMCTL_QP_ITERATION_LIMIT = 1, /* max_iterations done: z is feasible (in the box), not optimal */
  ARMCTL_QP_NOT_CONVEX = 2,      /* a Cholesky factorisation failed: H is not positive definite */
  ARMCTL_QP_STALLED = 3,         /* the arc search found no decrease: z is feasible, not optimal */
  ARMCTL_QP_INVALID_INPUT = 4    /* c, h or the start is not finite: z is the start, projected */
} armctl_qp_status;

/* A problem's fixed data (every array row-major; the arrays are read, never written). */
typedef struct {
  int n;              /* variables, >= 1 */
  int m;              /* soft rows, >= 0 */
  const double* H;    /* n x n, symmetric positive definite */
  const double* G;    /* m x n; may be NULL when m = 0 */
  double w;           /* >= 0: the price of a squared violation of a soft row */
  const double* lo;   /* n, lo[i] <= hi[i] */
  const double* hi;   /* n */
  int max_iterations; /* >= 1 */
  double tolerance;   /* relative, e.g. 1e-10 */
} armctl_qp_problem;

/* What a solve did. */
typedef struct {
  armctl_qp_status status;
  int iterations;            /* iterations taken (working-set changes, or Newton steps) */
  int active_bounds;         /* entries of z on a bound at the end */
  int violated_rows;         /* soft rows with G_i z > h_i at the end: the problem was softened */
  double max_violation;      /* max_i (G_i z - h_i), 0 when none is violated */
  double projected_gradient; /* ||projected grad f||_inf at the end (see above) */
} armctl_qp_report;
/* armctl export: the types end. */

/* The workspace a solve needs, in doubles and in ints. */
size_t armctl_qp_work_doubles(int n, int m);
size_t armctl_qp_work_ints(int n);

/* Solves the problem for the gradient term c (n) and the soft rows' bounds h (m; NULL when
 * m = 0). z (n) holds the start on entry (projected onto the box first) and the result on
 * return. work and iwork hold at least armctl_qp_work_doubles(n, m) and
 * armctl_qp_work_ints(n) entries. Returns the report's status. */
armctl_qp_status armctl_qp_solve(const armctl_qp_problem* p, const double* c, const double* h,
                                 double* z, double* work, int* iwork, armctl_qp_report* report);

#ifdef __cplusplus
}
#endif

#endif /* ARMCTL_CONTROL_BOX_QP_H_ */
