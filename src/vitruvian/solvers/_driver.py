"""The C source of the compiled SQP iteration (appended to CasADi's generated evaluation code).

The generated part defines two functions: ``VT_EVAL`` (x, p, λ_g) → (f, ∇f, g, ∂g/∂xᵀ, ∇²L)
with L = f + λ_gᵀg, and ``VT_FG`` (x, p) → (f, g), all outputs dense and column-major. This
driver runs the whole SQP loop on them, with DAQP (Arnström, Bemporad & Axehill 2022, a dual
active-set QP method) for the subproblems, and is called once per solve. Kept as a Python
string so that it ships inside the wheel like any module.

Multipliers follow CasADi's and IPOPT's convention: ∇f + Jᵀλ_g + λ_x = 0 at a KKT point, a
positive multiplier where the upper side of a bound or constraint is active.
"""

from __future__ import annotations

#: Status codes returned in ``info[0]``.
STATUS_TEXT = {
    0: "converged",
    1: "maximum iterations",
    2: "QP subproblem infeasible",
    3: "line search failed",
    4: "Hessian regularisation failed",
    5: "evaluation returned NaN or an error",
    6: "out of memory",
    7: "stationary, but not a minimum (negative curvature left on the free DOFs)",
}

#: Layout of the settings vector passed to the solve.
SETTINGS = ("max_iterations", "step_tolerance", "constraint_tolerance", "accept_step",
            "qp_primal_tolerance", "min_step_length", "screen_radius", "kkt_tolerance")

#: The QP screens its inequality rows (and ``SQPOptions(hessian="auto")`` leaves their
#: curvature out) when there are at least this many.
SCREEN_ROWS = 24

#: Layout of the information vector returned by the solve.
INFO = ("status", "iterations", "f", "violation", "kkt", "rho", "shift", "qp_iterations",
        "line_search_steps")

SOURCE = f"#define VT_SCREEN_ROWS {SCREEN_ROWS}\n" + r"""
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "daqp/api.h"
/* The driver is small: compile it optimised even when the generated functions above it are
   built at -O0 or -O1 to keep a large NLP's compile time down (GCC; other compilers use the
   command-line level). */
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC optimize ("O2")
#endif

#define VT_INFO_SIZE 9
#define VT_ACTIVE 1
#define VT_LOWER 2
#define VT_IMMUTABLE 4

typedef struct {
  const casadi_real** arg;
  casadi_real** res;
  casadi_int* iw;
  casadi_real* w;
} vt_work;

typedef struct {            /* scratch of the screened QP (see vt_qp_screened) */
  int *keep, *rows, *sense, *cold, *gcoupled, *coupled, *cidx;
  double *A, *G, *f, *lo, *up, *lam, *d;
} vt_screen;

static int vt_work_init(vt_work* wk, casadi_int sz_arg, casadi_int sz_res, casadi_int sz_iw,
                        casadi_int sz_w) {
  wk->arg = (const casadi_real**) calloc(sz_arg > 0 ? sz_arg : 1, sizeof(casadi_real*));
  wk->res = (casadi_real**) calloc(sz_res > 0 ? sz_res : 1, sizeof(casadi_real*));
  wk->iw = (casadi_int*) calloc(sz_iw > 0 ? sz_iw : 1, sizeof(casadi_int));
  wk->w = (casadi_real*) calloc(sz_w > 0 ? sz_w : 1, sizeof(casadi_real));
  return !(wk->arg && wk->res && wk->iw && wk->w);
}

static void vt_work_free(vt_work* wk) {
  free((void*) wk->arg); free(wk->res); free(wk->iw); free(wk->w);
}

/* Cholesky test of the symmetric n x n matrix G (row-major); L is scratch, first n ints of
   scratch. 0 if positive definite with every pivot above tiny. Profile (envelope) form
   (George & Liu 1981, Ch. 4): row i of L is zero left of row i's first nonzero of G, so the
   sums skip those terms; the pivots are those of the dense algorithm (the terms skipped are
   exact zeros), and a Hessian that couples few DOFs (the rest diagonal) costs little. */
static int vt_cholesky(const double* G, double* L, int n, double tiny, int* first) {
  int i, j, k;
  for (i = 0; i < n; ++i) {
    for (k = 0; k < i && G[i * n + k] == 0.0; ++k) {}
    first[i] = k;
  }
  for (j = 0; j < n; ++j) {
    double s = G[j * n + j];
    for (k = first[j]; k < j; ++k) s -= L[j * n + k] * L[j * n + k];
    if (!(s > tiny)) return 1;
    s = sqrt(s);
    L[j * n + j] = s;
    for (i = j + 1; i < n; ++i) {
      if (first[i] > j) continue;            /* L[i][j] is zero and never read */
      double t = G[i * n + j];
      for (k = first[i] > first[j] ? first[i] : first[j]; k < j; ++k)
        t -= L[i * n + k] * L[j * n + k];
      L[i * n + j] = t / s;
    }
  }
  return 0;
}

/* Modified Cholesky (Gill, Murray & Wright 1981, Sec. 4.4.2.2): factors G + E, E >= 0
   diagonal and as small as the pivots allow; adds E to G's diagonal and returns the largest
   entry of E. Negative curvature is bent upwards only in the coordinates that carry it. */
static double vt_modified_cholesky(double* G, double* L, int n, double tiny) {
  int i, j, k;
  double gamma = 0.0, xi = 0.0, largest = 0.0;
  for (j = 0; j < n; ++j) {
    if (fabs(G[j * n + j]) > gamma) gamma = fabs(G[j * n + j]);
    for (i = j + 1; i < n; ++i) if (fabs(G[i * n + j]) > xi) xi = fabs(G[i * n + j]);
  }
  double beta2 = gamma;
  if (n > 1 && xi / sqrt((double) n * n - 1.0) > beta2) beta2 = xi / sqrt((double) n * n - 1.0);
  if (beta2 < 1e-16) beta2 = 1e-16;
  for (j = 0; j < n; ++j) {
    double s = G[j * n + j], theta = 0.0;
    for (k = 0; k < j; ++k) s -= L[j * n + k] * L[j * n + k];
    for (i = j + 1; i < n; ++i) {
      double c = G[i * n + j];
      for (k = 0; k < j; ++k) c -= L[i * n + k] * L[j * n + k];
      L[i * n + j] = c;                      /* unscaled for now */
      if (fabs(c) > theta) theta = fabs(c);
    }
    double dj = fabs(s);
    if (theta * theta / beta2 > dj) dj = theta * theta / beta2;
    if (tiny > dj) dj = tiny;
    double e = dj - s;
    if (e > 0.0) { G[j * n + j] += e; if (e > largest) largest = e; }
    double root = sqrt(dj);
    L[j * n + j] = root;
    for (i = j + 1; i < n; ++i) L[i * n + j] /= root;
  }
  return largest;
}

static double vt_violation(const double* g, const double* lbg, const double* ubg, int m,
                           double* sum) {
  double worst = 0.0, total = 0.0;
  int i;
  for (i = 0; i < m; ++i) {
    double v = 0.0;
    if (lbg[i] - g[i] > v) v = lbg[i] - g[i];
    if (g[i] - ubg[i] > v) v = g[i] - ubg[i];
    total += v;
    if (v > worst) worst = v;
  }
  if (sum) *sum = total;
  return worst;
}

static int vt_finite(const double* v, int n) {
  int i;
  for (i = 0; i < n; ++i) if (!isfinite(v[i])) return 0;
  return 1;
}

/* One QP: min 1/2 d'G d + grad'd, lo <= d <= up (n), blo <= A d <= bup (m rows of A).
   sense: warm start in, active set out. Returns the DAQP exit flag. */
/* Second-order test at a stationary point reached with a shifted Hessian: the Hessian of the
   Lagrangian H must be positive definite on the directions the active constraints leave free
   (Nocedal & Wright 2006, Thm. 12.6). Coordinates held at a bound by a multiplier larger than
   tol (scaled) are removed; the equality rows and the inequality rows held at a bound by such
   a multiplier enter as r * A'A with r raised until H + r A'A factors (the augmented
   Lagrangian form of the test). W, Lw: n x n scratch; AtA: n x n, overwritten. 1 if it
   holds. */
static int vt_second_order(int n, int m, const double* H, const double* At, const int* eq,
                           const double* x, const double* lbx, const double* ubx,
                           const double* lam_x, const double* lam_g, const double* g,
                           const double* lbg, const double* ubg, double sf, double tol,
                           double con_tol, double scale, double* W, double* Lw, double* AtA,
                           int* first) {
  int i, j, k;
  double amax = 0.0;
  memset(AtA, 0, sizeof(double) * n * n);
  for (i = 0; i < m; ++i) {
    int active = eq[i] || ((fabs(g[i] - lbg[i]) <= con_tol || fabs(ubg[i] - g[i]) <= con_tol)
                           && fabs(lam_g[i]) * sf > tol);
    if (!active) continue;
    const double* row = At + i * n;
    for (j = 0; j < n; ++j) {
      if (row[j] == 0.0) continue;
      for (k = 0; k < n; ++k) AtA[j * n + k] += row[j] * row[k];
    }
  }
  for (j = 0; j < n; ++j) if (AtA[j * n + j] > amax) amax = AtA[j * n + j];
  for (int tries = 0; tries < 8; ++tries) {
    double r = tries == 0 || amax <= 0.0 ? 0.0 : 1e-3 * scale / amax * pow(10.0, tries - 1);
    if (tries > 0 && amax <= 0.0) break;
    for (k = 0; k < n * n; ++k) W[k] = H[k] + r * AtA[k];
    for (j = 0; j < n; ++j) {          /* a held coordinate leaves the test: row and column */
      double span = 1e-9 * (1.0 + fabs(x[j]));
      if (!((x[j] - lbx[j] <= span || ubx[j] - x[j] <= span) && fabs(lam_x[j]) * sf > tol))
        continue;
      for (k = 0; k < n; ++k) { W[j * n + k] = 0.0; W[k * n + j] = 0.0; }
      W[j * n + j] = 1.0;
    }
    if (!vt_cholesky(W, Lw, n, 1e-14 * scale, first)) return 1;
  }
  return 0;
}

static int vt_qp(int n, int m, double* G, double* grad, double* A, double* blo, double* bup,
                 int* sense, int* cold, double* d, double* lam, double tol, int* iterations) {
  DAQPProblem qp;
  DAQPSettings settings;
  DAQPResult result;
  int k, flag;
  daqp_default_settings(&settings);
  settings.primal_tol = tol;
  for (int attempt = 0; attempt < 2; ++attempt) {
    qp.n = n; qp.m = n + m; qp.ms = n;
    qp.H = G; qp.f = grad; qp.A = A; qp.bupper = bup; qp.blower = blo;
    qp.sense = sense;
    result.x = d; result.lam = lam;
    daqp_quadprog(&result, &qp, &settings);
    flag = result.exitflag;
    *iterations += result.iter;
    if (flag >= 0 || attempt == 1) break;
    for (k = 0; k < n + m; ++k) sense[k] = cold[k];     /* a stale active set: solve cold */
  }
  if (flag >= 0) {
    for (k = 0; k < n + m; ++k) {
      if (cold[k] & VT_IMMUTABLE) { sense[k] = cold[k]; continue; }
      sense[k] = lam[k] > 0 ? VT_ACTIVE : (lam[k] < 0 ? (VT_ACTIVE | VT_LOWER) : 0);
    }
  }
  return flag;
}

/* The same QP, made smaller in two exact ways (for many self-collision pairs, few of them
   near contact, on a body whose Hessian couples only the DOFs of the reaching chains):
   1. Rows: most inequality rows are left out while they are far from their bounds. Kept:
      the equalities, the rows of the last active set, and every row within `radius` of a
      bound for a step of that size (|slack| <= radius * |A_i|_1). After a solve the rows
      left out are checked at the step; any it violates join and the QP is solved again,
      warm. The step returned satisfies every row, so it is the unique minimiser of the
      strictly convex full QP (a relaxation's minimiser that is feasible for the full QP).
   2. DOFs: a DOF that no kept row involves and that G does not couple to another (its row
      of G is diagonal) separates from the rest: d_j = clip(-grad_j / G_jj) to its bounds,
      in closed form; DAQP solves the coupled DOFs only.
   Multipliers of the rows left out are 0. */
static int vt_qp_screened(int n, int m, const double* G, const double* grad,
                          const double* At, const double* blo, const double* bup, int* sense,
                          const int* cold, double* d, double* lam, double tol, double radius,
                          int* iterations, vt_screen* sc) {
  int i, j, k, a, b, kept = 0, flag = 1;
  for (j = 0; j < n; ++j) {                   /* DOFs that G couples to another */
    int c = 0;
    for (k = 0; k < n && !c; ++k) c = k != j && G[j * n + k] != 0.0;
    sc->gcoupled[j] = c;
  }
  for (i = 0; i < m; ++i) {
    int keep = (cold[n + i] & VT_IMMUTABLE) || (sense[n + i] & VT_ACTIVE);
    if (!keep) {
      double norm = 0.0;
      for (j = 0; j < n; ++j) norm += fabs(At[i * n + j]);
      double reach = radius * norm;
      keep = blo[n + i] > -reach || bup[n + i] < reach;
    }
    sc->keep[i] = keep;
    kept += keep;
  }
  for (int round = 0; round <= m; ++round) {
    int nc = 0;
    for (j = 0; j < n; ++j) sc->coupled[j] = sc->gcoupled[j];
    for (i = 0; i < m; ++i) {
      if (!sc->keep[i]) continue;
      const double* row = At + (size_t) i * n;
      for (j = 0; j < n; ++j) if (row[j] != 0.0) sc->coupled[j] = 1;
    }
    for (j = 0; j < n; ++j) if (sc->coupled[j]) sc->cidx[nc++] = j;
    if (nc == 0 && kept > 0) {               /* rows without coefficients: keep them all */
      for (j = 0; j < n; ++j) { sc->coupled[j] = 1; sc->cidx[j] = j; }
      nc = n;
    }
    /* the reduced QP: coupled DOFs (bounds first), then the kept rows */
    for (a = 0; a < nc; ++a) {
      int ja = sc->cidx[a];
      sc->f[a] = grad[ja]; sc->lo[a] = blo[ja]; sc->up[a] = bup[ja];
      sc->sense[a] = sense[ja]; sc->cold[a] = cold[ja];
      for (b = 0; b < nc; ++b) sc->G[a * nc + b] = G[ja * n + sc->cidx[b]];
    }
    k = 0;
    for (i = 0; i < m; ++i) {
      if (!sc->keep[i]) continue;
      sc->rows[k] = i;
      for (a = 0; a < nc; ++a) sc->A[(size_t) k * nc + a] = At[(size_t) i * n + sc->cidx[a]];
      sc->lo[nc + k] = blo[n + i]; sc->up[nc + k] = bup[n + i];
      sc->sense[nc + k] = sense[n + i]; sc->cold[nc + k] = cold[n + i];
      ++k;
    }
    if (nc > 0) {
      flag = vt_qp(nc, k, sc->G, sc->f, sc->A, sc->lo, sc->up, sc->sense, sc->cold, sc->d,
                   sc->lam, tol, iterations);
      if (flag < 0) return flag;
    }
    /* the separated DOFs in closed form; DAQP's sign: G d + grad + lam = 0 */
    for (j = 0; j < n; ++j) {
      if (sc->coupled[j]) continue;
      double gjj = G[j * n + j], v = -grad[j] / gjj, mu = 0.0;
      if (v < blo[j]) v = blo[j];
      if (v > bup[j]) v = bup[j];
      if (v != -grad[j] / gjj) mu = -(gjj * v + grad[j]);
      d[j] = v; lam[j] = mu;
      sense[j] = mu > 0 ? VT_ACTIVE : (mu < 0 ? (VT_ACTIVE | VT_LOWER) : 0);
    }
    for (a = 0; a < nc; ++a) {
      int ja = sc->cidx[a];
      d[ja] = sc->d[a]; lam[ja] = sc->lam[a]; sense[ja] = sc->sense[a];
    }
    /* the active set found, scattered back (rows left out are inactive) */
    for (i = 0; i < m; ++i) {
      if (!(cold[n + i] & VT_IMMUTABLE)) sense[n + i] = 0;
      lam[n + i] = 0.0;
    }
    for (k = 0; k < kept; ++k) { sense[n + sc->rows[k]] = sc->sense[nc + k];
                                 lam[n + sc->rows[k]] = sc->lam[nc + k]; }
    /* the rows left out, at the step: add those it violates */
    int added = 0;
    for (i = 0; i < m; ++i) {
      if (sc->keep[i]) continue;
      double r = 0.0;
      const double* row = At + (size_t) i * n;
      for (j = 0; j < n; ++j) r += row[j] * d[j];
      if (r < blo[n + i] - tol || r > bup[n + i] + tol) { sc->keep[i] = 1; ++added; }
    }
    if (!added) break;
    kept += added;
  }
  return flag;
}

/* The SQP. settings: see SETTINGS; info: see INFO. sense (n + m ints) and memory (1 double,
   the last regularisation) persist between solves of one solver object. */
CASADI_SYMBOL_EXPORT int VT_SOLVE(const double* x0, const double* p, const double* lbx,
    const double* ubx, const double* lbg, const double* ubg, const double* lam_g0,
    const double* lam_x0, const double* settings, double* x_out, double* lam_g_out,
    double* lam_x_out, double* info, int* sense, double* memory) {
  const int n = VT_N, m = VT_NG;
  const int max_iter = (int) settings[0];
  const double step_tol = settings[1], con_tol = settings[2], accept_step = settings[3];
  const double qp_tol = settings[4], min_t = settings[5], radius = settings[6];
  const double kkt_tol = settings[7];
  casadi_int a1, r1, i1, w1, a2, r2, i2, w2;
  vt_work ev, fg;
  int status = 1, it = 0, qp_iterations = 0, ls_steps = 0, i, j, k;
  double f = 0.0, nu = 1.0, rho = memory[0], shift = 0.0, viol = 0.0, kkt = 0.0;
  double objective_scale = 1.0;
  /* one block of doubles for everything */
  size_t nd = (size_t) (7 * n + 3 * (n + m) + 4 * m + 4 * n * n + 2 * m * n + 8);
  double* block = (double*) calloc(nd, sizeof(double));
  int* cold = (int*) calloc((size_t) (n + m) + 1, sizeof(int));
  int* eq = (int*) calloc((size_t) m + 1, sizeof(int));
  int* rows_eq = (int*) calloc((size_t) m + 1, sizeof(int));
  int* first = (int*) calloc((size_t) n + 1, sizeof(int));
  double *x, *grad, *g, *At, *H, *G, *L, *JtJ, *d, *mult, *blo, *bup, *lam_g, *lam_x;
  double *x_t, *g_t, *lg_new, *lx_new, *gq, *Aq;
  double f_t = 0.0;
  vt_screen sc;
  int screening = 0;
  memset(info, 0, VT_INFO_SIZE * sizeof(double));
  VT_EVAL_WORK(&a1, &r1, &i1, &w1);
  VT_FG_WORK(&a2, &r2, &i2, &w2);
  if (!block || !cold || !eq || !rows_eq || !first || vt_work_init(&ev, a1, r1, i1, w1)
      || vt_work_init(&fg, a2, r2, i2, w2)) {
    free(block); free(cold); free(eq); free(rows_eq); free(first);
    info[0] = 6;
    return 6;
  }
  x = block; grad = x + n; g = grad + n; At = g + m; H = At + m * n; G = H + n * n;
  L = G + n * n; JtJ = L + n * n; d = JtJ + n * n; mult = d + n; blo = mult + n + m;
  bup = blo + n + m; lam_g = bup + n + m; lam_x = lam_g + m; x_t = lam_x + n; g_t = x_t + n;
  lg_new = g_t + m; lx_new = lg_new + m; gq = lx_new + n; Aq = gq + n;
  int n_eq = 0;
  for (i = 0; i < m; ++i) {
    if (lbg[i] == ubg[i]) { eq[i] = 1; cold[n + i] = VT_ACTIVE | VT_IMMUTABLE;
                            rows_eq[n_eq++] = i; }
  }
  /* many inequality rows (e.g. self-collision pairs): screen them (see vt_qp_screened) */
  memset(&sc, 0, sizeof(sc));
  if (radius > 0.0 && m - n_eq >= VT_SCREEN_ROWS) {
    size_t nm = (size_t) (n + m);
    sc.keep = (int*) calloc(4 * nm + 3 * (size_t) n + 4, sizeof(int));
    sc.A = (double*) calloc((size_t) m * n + (size_t) n * n + 2 * (size_t) n + 3 * nm + 4,
                            sizeof(double));
    if (!sc.keep || !sc.A) {
      free(sc.keep); free(sc.A); vt_work_free(&ev); vt_work_free(&fg);
      free(block); free(cold); free(eq); free(rows_eq); free(first);
      info[0] = 6;
      return 6;
    }
    sc.rows = sc.keep + nm; sc.sense = sc.rows + nm; sc.cold = sc.sense + nm;
    sc.gcoupled = sc.cold + nm; sc.coupled = sc.gcoupled + n; sc.cidx = sc.coupled + n;
    sc.G = sc.A + (size_t) m * n; sc.f = sc.G + (size_t) n * n; sc.lo = sc.f + n;
    sc.up = sc.lo + nm; sc.lam = sc.up + nm; sc.d = sc.lam + nm;
    screening = 1;
  }
  for (i = 0; i < n + m; ++i) if (cold[i] & VT_IMMUTABLE) sense[i] = cold[i];
  for (j = 0; j < n; ++j) {
    double v = x0[j];
    x[j] = v < lbx[j] ? lbx[j] : (v > ubx[j] ? ubx[j] : v);
    lam_x[j] = lam_x0 ? lam_x0[j] : 0.0;
  }
  for (i = 0; i < m; ++i) lam_g[i] = lam_g0 ? lam_g0[i] : 0.0;

  for (it = 1; it <= max_iter; ++it) {
    /* evaluation: f, grad f, g, dg/dx (as A, row-major), Hessian of the Lagrangian */
    ev.arg[0] = x; ev.arg[1] = p; ev.arg[2] = lam_g;
    ev.res[0] = &f; ev.res[1] = grad; ev.res[2] = g; ev.res[3] = At; ev.res[4] = H;
    if (VT_EVAL(ev.arg, ev.res, ev.iw, ev.w, 0) || !isfinite(f) || !vt_finite(grad, n)
        || !vt_finite(g, m) || !vt_finite(H, n * n) || !vt_finite(At, m * n)) {
      status = 5; break;
    }
    /* convexify: H, else H + rho Jeq'Jeq (unchanged on the linearised equality set), else a
       diagonal shift */
    double scale = 1.0;
    for (j = 0; j < n; ++j) {
      for (k = j + 1; k < n; ++k) {
        double s = 0.5 * (H[j * n + k] + H[k * n + j]);
        H[j * n + k] = s; H[k * n + j] = s;
      }
      if (fabs(H[j * n + j]) > scale) scale = fabs(H[j * n + j]);
    }
    double tiny = 1e-12 * scale, jtj_max = 0.0;
    if (n_eq) {
      memset(JtJ, 0, sizeof(double) * n * n);
      for (int e = 0; e < n_eq; ++e) {               /* rank-one updates, equality rows only */
        const double* row = At + rows_eq[e] * n;
        for (j = 0; j < n; ++j) {
          if (row[j] == 0.0) continue;
          for (k = j; k < n; ++k) JtJ[j * n + k] += row[j] * row[k];
        }
      }
      for (j = 0; j < n; ++j) for (k = j + 1; k < n; ++k) JtJ[k * n + j] = JtJ[j * n + k];
      for (j = 0; j < n; ++j) if (JtJ[j * n + j] > jtj_max) jtj_max = JtJ[j * n + j];
    }
    int ok = 0;
    shift = 0.0;
    if (rho > 0.0 && n_eq) {
      for (k = 0; k < n * n; ++k) G[k] = H[k] + rho * JtJ[k];
      ok = !vt_cholesky(G, L, n, tiny, first);
    }
    if (!ok) {
      memcpy(G, H, sizeof(double) * n * n);
      ok = !vt_cholesky(G, L, n, tiny, first);
      if (ok) rho = 0.0;
    }
    if (!ok && n_eq && jtj_max > 0.0) {
      double r = 1e-3 * scale / jtj_max;
      for (int tries = 0; tries < 4 && !ok; ++tries, r *= 10.0) {
        for (k = 0; k < n * n; ++k) G[k] = H[k] + r * JtJ[k];
        ok = !vt_cholesky(G, L, n, tiny, first);
        if (ok) rho = r;
      }
    }
    if (!ok) {
      /* far from a solution: bend the negative curvature of H + rho Jeq'Jeq up where it is */
      if (rho > 0.0 && n_eq) for (k = 0; k < n * n; ++k) G[k] = H[k] + rho * JtJ[k];
      else memcpy(G, H, sizeof(double) * n * n);
      shift = vt_modified_cholesky(G, L, n, 1e-8 * scale);
      ok = !vt_cholesky(G, L, n, tiny, first);
    }
    if (!ok) {
      rho = 0.0;
      double s = 1e-6 * scale;
      for (int tries = 0; tries < 40 && !ok; ++tries, s *= 4.0) {
        memcpy(G, H, sizeof(double) * n * n);
        for (j = 0; j < n; ++j) G[j * n + j] += s;
        ok = !vt_cholesky(G, L, n, tiny, first);
        if (ok) shift = s;
      }
    }
    if (!ok) { status = 4; break; }
    /* the QP, with the linearised constraints relaxed (Powell) until it is feasible */
    static const double thetas[6] = {1.0, 0.5, 0.25, 0.1, 0.03, 0.01};
    double theta = 1.0;
    int flag = -1;
    for (int relax = 0; relax < 6; ++relax) {
      theta = thetas[relax];
      for (j = 0; j < n; ++j) { blo[j] = lbx[j] - x[j]; bup[j] = ubx[j] - x[j];
                                if (blo[j] > 0.0) blo[j] = 0.0;
                                if (bup[j] < 0.0) bup[j] = 0.0;
                                if (blo[j] < -DAQP_INF) blo[j] = -DAQP_INF;
                                if (bup[j] > DAQP_INF) bup[j] = DAQP_INF; }
      for (i = 0; i < m; ++i) {
        double lo = lbg[i] - g[i], up = ubg[i] - g[i];
        if (eq[i]) { lo = up = -theta * g[i] + theta * lbg[i]; }
        else {
          if (lo > 0.0) lo *= theta;
          if (up < 0.0) up *= theta;
          if (!isfinite(lbg[i]) || lbg[i] < -1e29) lo = -DAQP_INF;
          if (!isfinite(ubg[i]) || ubg[i] > 1e29) up = DAQP_INF;
        }
        blo[n + i] = lo; bup[n + i] = up;
      }
      if (screening) {
        flag = vt_qp_screened(n, m, G, grad, At, blo, bup, sense, cold, d, mult, qp_tol,
                              radius, &qp_iterations, &sc);
      } else {
        memcpy(gq, grad, sizeof(double) * n);
        memcpy(L, G, sizeof(double) * n * n);     /* DAQP gets copies: A, H, f may be scaled */
        if (m) memcpy(Aq, At, sizeof(double) * m * n);
        flag = vt_qp(n, m, L, gq, Aq, blo, bup, sense, cold, d, mult, qp_tol,
                     &qp_iterations);
      }
      if (flag >= 0) break;
    }
    if (flag < 0) { status = 2; break; }
    for (j = 0; j < n; ++j) lx_new[j] = mult[j];
    for (i = 0; i < m; ++i) {
      lg_new[i] = mult[n + i];
      /* rho Jeq'Jeq d adds rho * Jeq d = -rho*theta*(g - lbg) to the equality multipliers */
      if (eq[i] && rho > 0.0) lg_new[i] -= rho * theta * (g[i] - lbg[i]);
    }
    double l1;
    viol = vt_violation(g, lbg, ubg, m, &l1);
    double step = 0.0;
    for (j = 0; j < n; ++j) if (fabs(d[j]) > step) step = fabs(d[j]);
    /* stationarity at x with the QP's multipliers, |grad f + A'lam_g + lam_x| (equal to the
       unshifted part of the QP's curvature times d), scaled as IPOPT scales its objective
       (gradient-based, at the start: Wachter & Biegler 2006). A small step alone
       is not enough: where the Hessian had to be shifted far (the negative curvature of a
       joint-limit penalty at a joint held on its limit), steps are small long before x is
       stationary. */
    if (it == 1) {
      double largest = 0.0;
      for (j = 0; j < n; ++j) if (fabs(grad[j]) > largest) largest = fabs(grad[j]);
      objective_scale = largest > 100.0 ? 100.0 / largest : 1.0;
    }
    /* only a step small enough for one of the convergence tests below needs it */
    int stationary = 0;
    if (step <= fmax(step_tol, accept_step)) {
      double stationarity = 0.0;
      for (j = 0; j < n; ++j) {
        double r = grad[j] + lx_new[j];
        for (i = 0; i < m; ++i) r += At[i * n + j] * lg_new[i];
        if (fabs(r) > stationarity) stationarity = fabs(r);
      }
      stationary = stationarity * objective_scale <= kkt_tol;
    }
    /* a shifted Hessian can make the iteration stop at a saddle point or on a joint held at
       the flat maximum of its limit penalty: there, check the second-order condition */
    int minimum = 1;
    if (stationary && shift > 0.0 && viol <= con_tol)
      minimum = vt_second_order(n, m, H, At, eq, x, lbx, ubx, lx_new, lg_new, g, lbg, ubg,
                                objective_scale, kkt_tol, con_tol, scale, G, L, JtJ, first);
    if (step <= step_tol && viol <= con_tol && stationary) {
      memcpy(lam_g, lg_new, sizeof(double) * m);
      memcpy(lam_x, lx_new, sizeof(double) * n);
      status = minimum ? 0 : 7; break;
    }
    /* l1 merit line search; the penalty stays above the multipliers */
    double lmax = 0.0;
    for (i = 0; i < m; ++i) if (fabs(lg_new[i]) > lmax) lmax = fabs(lg_new[i]);
    nu = fmax(fmax(0.5 * nu, 1.1 * lmax), 1e-3);
    double phi0 = f + nu * l1;
    double slope = -nu * l1;
    for (j = 0; j < n; ++j) slope += grad[j] * d[j];
    double t = 1.0, phi = 0.0, l1_t = 0.0, viol_t = 0.0;
    int accepted = 0;
    while (1) {
      for (j = 0; j < n; ++j) {
        double v = x[j] + t * d[j];
        x_t[j] = v < lbx[j] ? lbx[j] : (v > ubx[j] ? ubx[j] : v);
      }
      fg.arg[0] = x_t; fg.arg[1] = p; fg.res[0] = &f_t; fg.res[1] = g_t;
      ++ls_steps;
      if (!VT_FG(fg.arg, fg.res, fg.iw, fg.w, 0) && isfinite(f_t) && vt_finite(g_t, m)) {
        viol_t = vt_violation(g_t, lbg, ubg, m, &l1_t);
        phi = f_t + nu * l1_t;
        if (phi <= phi0 + 1e-4 * t * fmin(slope, 0.0)) { accepted = 1; break; }
      }
      if (t < min_t) break;
      t *= 0.5;
    }
    if (!accepted) {
      /* a step this small that no fraction of lowers the merit: the merit is flat to
         rounding (e.g. a start at another solver's solution without its multipliers);
         x is the solution to within the step, as the full-step test below accepts */
      if (step <= accept_step && viol <= con_tol && stationary) {
        memcpy(lam_g, lg_new, sizeof(double) * m);
        memcpy(lam_x, lx_new, sizeof(double) * n);
        status = minimum ? 0 : 7; break;
      }
      status = 3; break;
    }
    memcpy(x, x_t, sizeof(double) * n);
    for (i = 0; i < m; ++i) lam_g[i] += t * (lg_new[i] - lam_g[i]);
    for (j = 0; j < n; ++j) lam_x[j] += t * (lx_new[j] - lam_x[j]);
    f = f_t; viol = viol_t;
    /* a full step this small leaves an error of its square (quadratic convergence) */
    if (t == 1.0 && step <= accept_step && viol_t <= con_tol && stationary) {
      status = minimum ? 0 : 7; break;
    }
  }
  if (it > max_iter) it = max_iter;
  /* KKT residual of the QP multipliers at the last linearisation: |grad + A'lam_g + lam_x| */
  kkt = 0.0;
  if (status == 0 || status == 1) {
    for (j = 0; j < n; ++j) {
      double r = grad[j] + lam_x[j];
      for (i = 0; i < m; ++i) r += At[i * n + j] * lam_g[i];
      if (fabs(r) > kkt) kkt = fabs(r);
    }
  }
  memcpy(x_out, x, sizeof(double) * n);
  memcpy(lam_g_out, lam_g, sizeof(double) * m);
  memcpy(lam_x_out, lam_x, sizeof(double) * n);
  memory[0] = rho;
  info[0] = status; info[1] = it; info[2] = f; info[3] = viol; info[4] = kkt; info[5] = rho;
  info[6] = shift; info[7] = qp_iterations; info[8] = ls_steps;
  vt_work_free(&ev); vt_work_free(&fg);
  free(block); free(cold); free(eq); free(rows_eq); free(first); free(sc.keep);
  free(sc.A);
  return status;
}
"""
