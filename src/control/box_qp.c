/* The projected Newton method for the MPC's quadratic program (armctl/control/box_qp.h). C99,
 * no allocation, no library beyond libm: the exported units compile this file as it is. */

#include "armctl/control/box_qp.h"

#include <float.h>
#include <math.h>

/* armctl export: the solver begins (an exported unit copies it, renamed and static). */
/* The Armijo search's sufficient decrease and step reduction (Bertsekas 1982, section 2). */
#define ARMCTL_QP_ARMIJO 1e-4
#define ARMCTL_QP_SHRINK 0.5
#define ARMCTL_QP_ARC_STEPS 60
/* The widest band about a bound within which a variable pushed outwards is held (eps). */
#define ARMCTL_QP_BAND 1e-3

static double Clamp(double v, double lo, double hi) {
  if (v < lo) return lo;
  if (v > hi) return hi;
  return v;
}

/* f(z), leaving H z in hz and the soft rows' residuals G z - h in r. */
static double Objective(const armctl_qp_problem* p, const double* c, const double* h,
                        const double* z, double* hz, double* r) {
  const int n = p->n;
  double quadratic = 0.0, penalty = 0.0;
  int i, j;
  for (i = 0; i < n; ++i) {
    const double* Hi = p->H + (size_t)i * (size_t)n;
    double s = 0.0;
    for (j = 0; j < n; ++j) s += Hi[j] * z[j];
    hz[i] = s;
    quadratic += z[i] * (0.5 * s + c[i]);
  }
  for (i = 0; i < p->m; ++i) {
    const double* Gi = p->G + (size_t)i * (size_t)n;
    double s = -h[i];
    for (j = 0; j < n; ++j) s += Gi[j] * z[j];
    r[i] = s;
    if (s > 0.0) penalty += s * s;
  }
  return quadratic + 0.5 * p->w * penalty;
}

/* grad f = H z + c + w G' max(0, r), from Objective's hz and r. */
static void Gradient(const armctl_qp_problem* p, const double* c, const double* hz,
                     const double* r, double* g) {
  const int n = p->n;
  int i, j;
  for (i = 0; i < n; ++i) g[i] = hz[i] + c[i];
  for (i = 0; i < p->m; ++i) {
    if (r[i] > 0.0) {
      const double* Gi = p->G + (size_t)i * (size_t)n;
      const double s = p->w * r[i];
      for (j = 0; j < n; ++j) g[j] += s * Gi[j];
    }
  }
}

/* ||z - P(z - g)||_inf, in z's units: the width of the band of held bounds. */
static double ProjectedStep(const armctl_qp_problem* p, const double* z, const double* g) {
  double worst = 0.0;
  int i;
  for (i = 0; i < p->n; ++i) {
    const double e = fabs(z[i] - Clamp(z[i] - g[i], p->lo[i], p->hi[i]));
    if (!(e <= worst)) worst = e;
  }
  return worst;
}

/* The projected gradient's largest entry, in g's units: g_i where z_i is inside its bounds, and
 * at a bound only the part pushing inwards. Zero exactly at a minimiser; NaN propagates. */
static double ProjectedGradient(const armctl_qp_problem* p, const double* z, const double* g) {
  double worst = 0.0;
  int i;
  for (i = 0; i < p->n; ++i) {
    double e = g[i];
    if (z[i] <= p->lo[i] && e > 0.0) e = 0.0;
    if (z[i] >= p->hi[i] && e < 0.0) e = 0.0;
    e = fabs(e);
    if (!(e <= worst)) worst = e;
  }
  return worst;
}

/* The size of f's terms at z, sum |c_i z_i| + 1/2 |z_i (H z)_i| + 1/2 w r_i^2: what its rounding
 * is relative to. */
static double Magnitude(const armctl_qp_problem* p, const double* c, const double* z,
                        const double* hz, const double* r) {
  double s = 0.0;
  int i;
  for (i = 0; i < p->n; ++i) s += fabs(c[i] * z[i]) + 0.5 * fabs(z[i] * hz[i]);
  for (i = 0; i < p->m; ++i) {
    if (r[i] > 0.0) s += 0.5 * p->w * r[i] * r[i];
  }
  return s;
}

/* 1 when every entry of v (k of them) is finite. */
static int AllFinite(const double* v, int k) {
  int i;
  for (i = 0; i < k; ++i) {
    if (!(fabs(v[i]) <= DBL_MAX)) return 0;
  }
  return 1;
}

/* The generalised Hessian on the free variables (lower triangle of the nf x nf matrix L):
 * H_FF + w sum_{r_i > 0} G_iF' G_iF. */
static void ReducedHessian(const armctl_qp_problem* p, const double* r, const int* free_set,
                           int nf, double* L) {
  const int n = p->n;
  int a, b, i;
  for (a = 0; a < nf; ++a) {
    const double* Ha = p->H + (size_t)free_set[a] * (size_t)n;
    for (b = 0; b <= a; ++b) L[(size_t)a * (size_t)nf + (size_t)b] = Ha[free_set[b]];
  }
  for (i = 0; i < p->m; ++i) {
    const double* Gi;
    if (!(r[i] > 0.0)) continue;
    Gi = p->G + (size_t)i * (size_t)n;
    for (a = 0; a < nf; ++a) {
      const double ga = p->w * Gi[free_set[a]];
      if (ga == 0.0) continue;
      for (b = 0; b <= a; ++b) L[(size_t)a * (size_t)nf + (size_t)b] += ga * Gi[free_set[b]];
    }
  }
}

/* In place: the lower triangle of A (nf x nf) becomes L with A = L L'. 0 when A is not
 * positive definite. */
static int Cholesky(double* A, int nf) {
  int i, j, k;
  for (j = 0; j < nf; ++j) {
    double* Aj = A + (size_t)j * (size_t)nf;
    double s = Aj[j];
    for (k = 0; k < j; ++k) s -= Aj[k] * Aj[k];
    if (!(s > 0.0)) return 0;
    Aj[j] = sqrt(s);
    for (i = j + 1; i < nf; ++i) {
      double* Ai = A + (size_t)i * (size_t)nf;
      double t = Ai[j];
      for (k = 0; k < j; ++k) t -= Ai[k] * Aj[k];
      Ai[j] = t / Aj[j];
    }
  }
  return 1;
}

/* x = (L L')^{-1} x in place. */
static void CholeskySolve(const double* L, int nf, double* x) {
  int i, k;
  for (i = 0; i < nf; ++i) {
    const double* Li = L + (size_t)i * (size_t)nf;
    double s = x[i];
    for (k = 0; k < i; ++k) s -= Li[k] * x[k];
    x[i] = s / Li[i];
  }
  for (i = nf - 1; i >= 0; --i) {
    double s = x[i];
    for (k = i + 1; k < nf; ++k) s -= L[(size_t)k * (size_t)nf + (size_t)i] * x[k];
    x[i] = s / L[(size_t)i * (size_t)nf + (size_t)i];
  }
}

/* The report of the final z (its residuals r and projected gradient pg). */
static armctl_qp_status Report(const armctl_qp_problem* p, const double* z, const double* r,
                               double pg, int iterations, armctl_qp_status status,
                               armctl_qp_report* report) {
  int i;
  if (report == NULL) return status;
  report->status = status;
  report->iterations = iterations;
  report->active_bounds = 0;
  report->violated_rows = 0;
  report->max_violation = 0.0;
  report->projected_gradient = pg;
  for (i = 0; i < p->n; ++i) {
    if (z[i] == p->lo[i] || z[i] == p->hi[i]) ++report->active_bounds;
  }
  for (i = 0; i < p->m; ++i) {
    if (r[i] > 0.0) {
      ++report->violated_rows;
      if (r[i] > report->max_violation) report->max_violation = r[i];
    }
  }
  return status;
}

/* 1 when every one of the n variables is fixed at a bound (side[i] != 0). */
static int AllFixed(const double* side, int n) {
  int i;
  for (i = 0; i < n; ++i) {
    if (side[i] == 0.0) return 0;
  }
  return 1;
}

/* The box alone (no soft rows): a primal active-set method (Nocedal & Wright, Numerical
 * Optimization, 2nd ed., algorithm 16.3, on bounds). The working set holds variables fixed at a
 * bound (side[i] -1 at lo, +1 at hi, 0 free); each iteration minimises f over the free ones
 * exactly (a Cholesky solve on H_FF), steps towards that minimiser as far as the box allows and
 * fixes the variable it stops at, or, at the minimiser of the face, frees the bound whose
 * multiplier has the wrong sign (its gradient pointing into the box). f never rises, so the
 * working sets do not repeat: it ends in finitely many iterations, and from a warm start whose
 * active bounds are the solution's, in one. */
static armctl_qp_status SolveBox(const armctl_qp_problem* p, const double* c, double* z, double* g,
                                 double* hz, double* side, double* step, double* L, int* free_set,
                                 double* r, armctl_qp_report* report) {
  const int n = p->n;
  double pg = INFINITY, scale = 0.0;
  int iteration, i, at_face_minimum = 0, refining = 0;
  (void)Objective(p, c, NULL, z, hz, r);
  for (i = 0; i < n; ++i) {
    g[i] = hz[i] + c[i];
    if (fabs(c[i]) > scale) scale = fabs(c[i]);
    side[i] = (z[i] <= p->lo[i] && g[i] > 0.0) ? -1.0 : (z[i] >= p->hi[i] && g[i] < 0.0) ? 1.0 : 0.0;
  }
  for (iteration = 0;; ++iteration) {
    double hz_size = 0.0, reach = 1.0, blocking_side = 0.0;
    int nf = 0, a, blocking = -1;

    /* Optimality: the projected gradient within the tolerance of the gradient's scale. */
    for (i = 0; i < n; ++i) {
      g[i] = hz[i] + c[i];
      if (fabs(hz[i]) > hz_size) hz_size = fabs(hz[i]);
    }
    pg = ProjectedGradient(p, z, g);
    if (pg <= p->tolerance * (scale + hz_size)) {
      return Report(p, z, r, pg, iteration, ARMCTL_QP_SOLVED, report);
    }
    if (!(pg <= DBL_MAX)) return Report(p, z, r, pg, iteration, ARMCTL_QP_INVALID_INPUT, report);
    if (iteration >= p->max_iterations) {
      return Report(p, z, r, pg, iteration, ARMCTL_QP_ITERATION_LIMIT, report);
    }

    /* At the face's minimiser (a face of every variable fixed is a point): free the fixed
     * variable whose multiplier is the most negative. */
    refining = 0;
    if (at_face_minimum || AllFixed(side, n)) {
      double worst = 0.0;
      int k = -1;
      for (i = 0; i < n; ++i) {
        const double multiplier = side[i] < 0.0 ? g[i] : side[i] > 0.0 ? -g[i] : 0.0;
        if (multiplier < worst) {
          worst = multiplier;
          k = i;
        }
      }
      if (k >= 0) {
        side[k] = 0.0;
      } else {
        refining = 1; /* every multiplier right: the face's minimiser again, to rounding */
      }
    }

    /* The minimiser of f over the free variables, the fixed ones where they are. */
    for (i = 0; i < n; ++i) {
      if (side[i] == 0.0) free_set[nf++] = i;
    }
    if (nf == 0) return Report(p, z, r, pg, iteration, ARMCTL_QP_STALLED, report);
    ReducedHessian(p, r, free_set, nf, L);
    if (!Cholesky(L, nf)) return Report(p, z, r, pg, iteration, ARMCTL_QP_NOT_CONVEX, report);
    for (a = 0; a < nf; ++a) step[a] = -g[free_set[a]];
    CholeskySolve(L, nf, step);
    /* At the face's minimiser with every multiplier right, a step that promises less than the
     * rounding of f: optimal to working precision (an ill-conditioned face's gradient stays
     * above the tolerance by rounding alone). */
    if (refining) {
      double promised = 0.0;
      for (a = 0; a < nf; ++a) promised -= 0.5 * g[free_set[a]] * step[a];
      if (promised <= 64.0 * DBL_EPSILON * (Magnitude(p, c, z, hz, r) + 1.0)) {
        return Report(p, z, r, pg, iteration, ARMCTL_QP_SOLVED, report);
      }
    }

    /* The free variables at a bound that the step would push out of the box: all fixed at
     * once, without a move (each would stop the step where it is). */
    {
      int fixed = 0;
      for (a = 0; a < nf; ++a) {
        const int k = free_set[a];
        if (step[a] < 0.0 && z[k] <= p->lo[k]) {
          side[k] = -1.0;
          fixed = 1;
        } else if (step[a] > 0.0 && z[k] >= p->hi[k]) {
          side[k] = 1.0;
          fixed = 1;
        }
      }
      if (fixed) {
        at_face_minimum = 0;
        continue;
      }
    }

    /* Towards it as far as the first bound in the way, which is then fixed. */
    for (a = 0; a < nf; ++a) {
      const int k = free_set[a];
      if (step[a] > 0.0 && z[k] + reach * step[a] > p->hi[k]) {
        reach = (p->hi[k] - z[k]) / step[a];
        blocking = k;
        blocking_side = 1.0;
      } else if (step[a] < 0.0 && z[k] + reach * step[a] < p->lo[k]) {
        reach = (p->lo[k] - z[k]) / step[a];
        blocking = k;
        blocking_side = -1.0;
      }
    }
    if (!(reach >= 0.0)) reach = 0.0;
    for (a = 0; a < nf; ++a) {
      const int k = free_set[a];
      z[k] = Clamp(z[k] + reach * step[a], p->lo[k], p->hi[k]);
    }
    at_face_minimum = blocking < 0;
    if (blocking >= 0) {
      z[blocking] = blocking_side > 0.0 ? p->hi[blocking] : p->lo[blocking];
      side[blocking] = blocking_side;
    }
    (void)Objective(p, c, NULL, z, hz, r);
  }
}

armctl_qp_status armctl_qp_solve(const armctl_qp_problem* p, const double* c, const double* h,
                                 double* z, double* work, int* iwork, armctl_qp_report* report) {
  const int n = p->n;
  double* g = work;
  double* d = g + n;
  double* zt = d + n;
  double* hz = zt + n;
  double* hzt = hz + n;
  double* diag = hzt + n;
  double* rhs = diag + n;
  double* r = rhs + n;
  double* rt = r + p->m;
  double* L = rt + p->m;
  int* free_set = iwork;
  double f, pg = INFINITY, scale, step_width;
  int iteration, i;

  /* Start: the warm start projected onto the box; inputs that are not finite refused. */
  for (i = 0; i < n; ++i) z[i] = Clamp(z[i], p->lo[i], p->hi[i]);
  if (!AllFinite(c, n) || (p->m > 0 && !AllFinite(h, p->m)) || !AllFinite(z, n)) {
    for (i = 0; i < p->m; ++i) r[i] = 0.0;
    return Report(p, z, r, NAN, 0, ARMCTL_QP_INVALID_INPUT, report);
  }
  if (p->m == 0) return SolveBox(p, c, z, g, hz, diag, rhs, L, free_set, r, report);
  f = Objective(p, c, h, z, hz, r);
  scale = 0.0;
  for (i = 0; i < n; ++i) {
    if (fabs(c[i]) > scale) scale = fabs(c[i]);
  }

  for (iteration = 0;; ++iteration) {
    double eps, predicted_free = 0.0, alpha = 1.0, ft = 0.0, hz_size = 0.0;
    int nf = 0, step, accepted = 0;

    /* Optimality: the projected gradient within the tolerance of the gradient's scale. */
    Gradient(p, c, hz, r, g);
    pg = ProjectedGradient(p, z, g);
    for (i = 0; i < n; ++i) {
      if (fabs(g[i] - c[i]) > hz_size) hz_size = fabs(g[i] - c[i]);
    }
    if (pg <= p->tolerance * (scale + hz_size)) {
      return Report(p, z, r, pg, iteration, ARMCTL_QP_SOLVED, report);
    }
    if (!(pg <= DBL_MAX)) return Report(p, z, r, pg, iteration, ARMCTL_QP_INVALID_INPUT, report);
    if (iteration >= p->max_iterations) {
      return Report(p, z, r, pg, iteration, ARMCTL_QP_ITERATION_LIMIT, report);
    }
    step_width = ProjectedStep(p, z, g);

    /* The bounds held this iteration: within eps of the bound, the gradient pushing out. */
    eps = step_width < ARMCTL_QP_BAND ? step_width : ARMCTL_QP_BAND;
    for (i = 0; i < n; ++i) {
      const int held = (z[i] <= p->lo[i] + eps && g[i] > 0.0) ||
                       (z[i] >= p->hi[i] - eps && g[i] < 0.0);
      diag[i] = held ? 1.0 : 0.0;
      if (!held) free_set[nf++] = i;
    }

    /* The Newton step in the free variables, a scaled gradient step in the held ones. */
    ReducedHessian(p, r, free_set, nf, L);
    if (!Cholesky(L, nf)) return Report(p, z, r, pg, iteration, ARMCTL_QP_NOT_CONVEX, report);
    for (i = 0; i < nf; ++i) rhs[i] = -g[free_set[i]];
    CholeskySolve(L, nf, rhs);
    for (i = 0; i < n; ++i) {
      if (diag[i] != 0.0) d[i] = -g[i] / p->H[(size_t)i * (size_t)n + (size_t)i];
    }
    for (i = 0; i < nf; ++i) {
      d[free_set[i]] = rhs[i];
      predicted_free -= g[free_set[i]] * rhs[i];
    }

    /* The Armijo search along the projection arc z(alpha) = P(z + alpha d). */
    for (step = 0; step < ARMCTL_QP_ARC_STEPS; ++step) {
      double predicted = alpha * predicted_free;
      for (i = 0; i < n; ++i) {
        zt[i] = Clamp(z[i] + alpha * d[i], p->lo[i], p->hi[i]);
        if (diag[i] != 0.0) predicted += g[i] * (z[i] - zt[i]);
      }
      ft = Objective(p, c, h, zt, hzt, rt);
      if (f - ft >= ARMCTL_QP_ARMIJO * predicted) {
        accepted = 1;
        break;
      }
      alpha *= ARMCTL_QP_SHRINK;
    }
    if (!accepted) {
      /* No decrease to find: optimal to working precision when the Newton step promised less
       * than the rounding of f itself, else stalled. */
      const armctl_qp_status why =
          predicted_free <= 64.0 * DBL_EPSILON * (Magnitude(p, c, z, hz, r) + 1.0)
              ? ARMCTL_QP_SOLVED
              : ARMCTL_QP_STALLED;
      return Report(p, z, r, pg, iteration, why, report);
    }

    /* The accepted point becomes the iterate. */
    for (i = 0; i < n; ++i) {
      z[i] = zt[i];
      hz[i] = hzt[i];
    }
    for (i = 0; i < p->m; ++i) r[i] = rt[i];
    f = ft;
  }
}

/* armctl export: the solver ends. An exported unit's workspace sizes are constants. */

size_t armctl_qp_work_doubles(int n, int m) {
  const size_t nn = (size_t)n;
  return 7 * nn + 2 * (size_t)m + nn * nn;
}

size_t armctl_qp_work_ints(int n) { return (size_t)n; }
