r"""An SQP whose whole iteration runs in compiled C: Python is crossed once per solve.

For the NLP

.. math::

   \min_x f(x, p) \quad \text{s.t.} \quad l_g \le g(x, p) \le u_g,\quad l_x \le x \le u_x

CasADi generates C for f, ∇f, g, ∂g/∂x and the exact Hessian of the Lagrangian
L = f + λ_gᵀg; a hand-written C driver (:mod:`vitruvian.solvers._driver`) runs the SQP loop
on them (Nocedal & Wright 2006, Algorithm 18.3): the Hessian made positive definite where it is
not (first H + ρ J_eqᵀJ_eq, which leaves the QP unchanged on the linearised equality set and so
keeps the exact-Hessian step whenever the reduced Hessian is positive definite, then a
diagonal shift); the QP subproblem solved by DAQP (Arnström, Bemporad & Axehill 2022, a dual
active-set method), warm-started from the last active set, with Powell's relaxation of the
linearised constraints when they are inconsistent with the bounds; an l1 merit line search
(Han 1977) with Armijo backtracking. DAQP is linked statically from the copy CasADi ships.

Large problems (the whole body: 105 DOFs, two reaches, 156 self-collision sphere pairs) stay
fast in three exact ways. The curvature of the many inequality rows is left out of the
Hessian (``SQPOptions(hessian="auto")``; their gradients stay in the QP, the KKT point is the
same). Each QP keeps only the inequality rows near their bounds, adds any row the step
violates and solves again (so its solution is the full QP's), and solves in closed form the
DOFs that neither the Hessian nor a kept row couples to others; Cholesky tests skip the
structural zeros of the Hessian (profile form). The generated evaluation is split into
several C functions (objective and constraints, blocks of the Jacobian, the Hessian), which
GCC compiles at -Og in about 30 s of CPU time for the whole body (as one 173,000-instruction
function: 124 s at -O1, or 20 s at -O0 for code 2-3 times slower); the hand-written driver is
compiled at -O2 whatever the level of the generated code.

Everything is compiled once per machine and NLP (cached, see :mod:`vitruvian._codegen`).
A solve that does not converge says so (``converged`` False and the reason); the caller falls
back to a robust solver (IPOPT).

>>> import casadi, numpy as np
>>> x, p = casadi.SX.sym("x", 2), casadi.SX.sym("p", 1)
>>> nlp = {"x": x, "p": p, "f": casadi.sumsqr(x), "g": x[0] + x[1] - p}
>>> solver = CompiledSQP(nlp, [-1, -1], [1, 1], [0.0], [0.0])   # doctest: +SKIP
>>> solver(np.zeros(2), [1.0]).x                                # doctest: +SKIP
array([0.5, 0.5])
"""

from __future__ import annotations

import ctypes
import hashlib
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import casadi
import numpy as np

from vitruvian import _backend as B
from vitruvian._codegen import compile_source, compiler
from vitruvian.errors import MissingDependency, ProblemError
from vitruvian.solvers._driver import INFO, SCREEN_ROWS, SETTINGS, SOURCE, STATUS_TEXT


@dataclass(frozen=True)
class SQPOptions:
    """Settings of :class:`CompiledSQP`.

    Args:
        max_iterations: SQP iterations before giving up.
        step_tolerance: Converged when the QP step's largest component [x units] is at most
            this and the constraints are met.
        constraint_tolerance: Largest constraint violation accepted [g units].
        accept_step: Also converged after a full step no larger than this with the
            constraints met (the remaining error is of the order of its square).
        qp_primal_tolerance: DAQP's primal feasibility tolerance.
        min_step_length: The line search gives up below this step length.
        hessian: ``"full"``: the Hessian of f + λᵀg over all constraints; ``"equality"``:
            only the equality constraints' curvature (many inequalities, such as
            self-collision pairs, enter through their gradients only: cheaper to evaluate
            and to compile; the KKT point is the same, convergence is superlinear while
            they are inactive); ``"auto"``: ``"full"`` with fewer than
            :data:`SCREEN_ROWS` inequality rows, else ``"equality"`` (a 156-pair
            self-collision Hessian is 220,000 instructions of C, the rest 90,000).
        screen_radius: With at least :data:`SCREEN_ROWS` inequality rows, each QP starts
            from the rows within this step size [x units, ∞-norm] of a bound (plus the
            equalities and the last active set); rows the step violates join and the QP is
            solved again, so the QP's solution is the full QP's. 0 keeps every row.
        kkt_tolerance: Converged only when x with the QP's multipliers is stationary to this,
            ``|∇f + Jᵀλ_g + λ_x|∞`` with the objective scaled as IPOPT scales it
            (``min(1, 100 / |∇f(x₀)|∞)``; Wächter & Biegler 2006): a small step alone is
            not enough where the Hessian had to be shifted far (steps then shrink long before
            x is stationary).
        optimisation: Compiler flag of the generated functions; ``"auto"`` picks -O2, -O1
            or -O0 by their size, and :data:`SPLIT_LEVEL` for an evaluation split into
            functions (see :data:`SPLIT_INSTRUCTIONS`).
    """

    max_iterations: int = 30
    step_tolerance: float = 1e-9
    constraint_tolerance: float = 1e-9
    accept_step: float = 1e-6
    qp_primal_tolerance: float = 1e-9
    min_step_length: float = 1e-4
    hessian: Literal["full", "equality", "auto"] = "auto"
    optimisation: str = "auto"
    screen_radius: float = 0.03
    kkt_tolerance: float = 1e-6

    def __post_init__(self) -> None:
        if self.max_iterations < 1:
            raise ProblemError(f"SQPOptions.max_iterations is {self.max_iterations}; expected "
                               "a positive number of iterations, e.g. 30.")
        for field in ("step_tolerance", "constraint_tolerance", "accept_step",
                      "qp_primal_tolerance", "min_step_length", "kkt_tolerance"):
            value = getattr(self, field)
            if not value > 0:
                raise ProblemError(f"SQPOptions.{field} is {value}; expected a positive "
                                   "number.")
        if self.hessian not in ("full", "equality", "auto"):
            raise ProblemError(f"SQPOptions.hessian is {self.hessian!r}; expected 'full', "
                               "'equality' or 'auto'.")
        if not self.screen_radius >= 0:
            raise ProblemError(f"SQPOptions.screen_radius is {self.screen_radius}; expected "
                               "a step size ≥ 0 (0 keeps every QP row).")

    def vector(self) -> np.ndarray:
        """The settings in the driver's order (:data:`~vitruvian.solvers._driver.SETTINGS`)."""
        return np.array([float(getattr(self, name)) for name in SETTINGS])


@dataclass(frozen=True)
class SQPOutcome:
    """One solve of :class:`CompiledSQP`.

    Attributes:
        x: The last iterate, shape (n,).
        lam_g: Constraint multipliers (CasADi/IPOPT sign: ∇f + Jᵀλ_g + λ_x = 0), shape (m,).
        lam_x: Bound multipliers, shape (n,).
        f: Objective at ``x``.
        converged: True when the KKT conditions hold to the tolerances.
        iterations: SQP iterations (QPs solved).
        message: The driver's reason for stopping.
        violation: Largest constraint violation at ``x``.
        kkt: Largest component of ∇f + Jᵀλ_g + λ_x at the last linearisation point.
        qp_iterations: Active-set iterations over all QPs.
    """

    x: np.ndarray
    lam_g: np.ndarray
    lam_x: np.ndarray
    f: float
    converged: bool
    iterations: int
    message: str
    violation: float
    kkt: float
    qp_iterations: int


def _casadi_folder() -> Path:
    return Path(casadi.__file__).resolve().parent


def available() -> bool:
    """True if the compiled SQP can be built here (a C compiler and CasADi's DAQP)."""
    folder = _casadi_folder()
    return compiler() is not None and (folder / "libdaqpstat.a").is_file() and \
        (folder / "include" / "daqp" / "api.h").is_file()


#: Above this many instructions (evaluation and merit functions), the evaluation is generated
#: as separate C functions (objective and constraints, blocks of the constraint Jacobian, the
#: Hessian), each small enough for GCC to optimise quickly: the whole body's 173,000
#: instructions as one function took 124 s of CPU at -O1 (one huge basic block) and run 2-3x
#: slower at -O0.
SPLIT_INSTRUCTIONS = 80_000

#: Compiler flag of a split evaluation: -Og runs as fast as -O1 on this straight-line code
#: (the Hessian part: 48 against 47 µs, 125 µs at -O0) and compiles in 0.6 of the time.
SPLIT_LEVEL = "-Og"

#: Largest constraint-Jacobian block of a split evaluation [instructions].
JACOBIAN_BLOCK = 50_000


def _level(instructions: int) -> str:
    if instructions < 30_000:
        return "-O2"
    return "-O1" if instructions < 150_000 else "-O0"


def _split_evaluation(name: str, x: casadi.SX, p: casadi.SX, lam: casadi.SX, f: casadi.SX,
                      grad: casadi.SX, g: casadi.SX, hessian: casadi.SX) -> casadi.Function:
    """The evaluation (x, p, λ_g) → (f, ∇f, g, ∂g/∂xᵀ, ∇²L) as a CasADi MX function calling
    separate SX functions, which the code generator writes as separate C functions: f, ∇f and
    g; the transposed Jacobian in blocks of constraint rows; the Hessian. Same outputs as the
    single function (each part is the same expression, in its own graph)."""
    n, m = int(x.numel()), int(g.numel())
    parts = casadi.Function(f"{name}_part_fg", [x, p], [f, grad, casadi.densify(g)])
    blocks: list[casadi.Function] = []
    if m:
        whole = casadi.Function("probe", [x, p], [casadi.jacobian(g, x)])
        count = max(1, -(-int(whole.n_instructions()) // JACOBIAN_BLOCK))
        for k, rows in enumerate(np.array_split(np.arange(m), min(count, m))):
            block = casadi.densify(casadi.jacobian(g[[int(i) for i in rows]], x).T)
            blocks.append(casadi.Function(f"{name}_part_jac{k}", [x, p], [block]))
    curvature = casadi.Function(f"{name}_part_hess", [x, p, lam], [hessian])
    X = casadi.MX.sym("x", n)
    P = casadi.MX.sym("p", int(p.numel()))
    LAM = casadi.MX.sym("lam_g", m)
    f_value, grad_value, g_value = parts(X, P)
    jac_t = casadi.horzcat(*[block(X, P) for block in blocks]) if blocks else \
        casadi.MX(n, 0)
    return casadi.Function(f"{name}_eval", [X, P, LAM],
                           [f_value, grad_value, g_value, jac_t, curvature(X, P, LAM)])


class CompiledSQP:
    """An SQP for one NLP structure, compiled to C once and called once per solve.

    Args:
        nlp: ``{"x", "p", "f", "g"}`` CasADi SX expressions (``p`` and ``g`` may be empty).
        lbx: Lower bounds of x, shape (n,) (``-inf`` allowed).
        ubx: Upper bounds of x, shape (n,).
        lbg: Lower bounds of g, shape (m,); rows with ``lbg == ubg`` are equalities.
        ubg: Upper bounds of g, shape (m,).
        options: :class:`SQPOptions`.
        name: Base name of the generated library (the cache file name).

    Raises:
        ProblemError: Shapes that do not match the NLP, or crossed bounds.
        MissingDependency: No C compiler, or CasADi without its DAQP library.

    Attributes:
        hessian: The Hessian used, ``"full"`` or ``"equality"`` (``"auto"`` resolved).
        instructions: Size of the generated evaluation and merit functions [instructions].
        split: True when the evaluation is generated as several C functions.
        optimisation: The compiler flag of the generated functions.
        library: The shared object (in the cache).

    Calls on one object are serialised by a lock (the remembered active set and
    regularisation are per object); use one object per thread for parallel solves.

    The constructor has the signature of a ``warm_solver`` factory of
    :meth:`vitruvian.posture.PostureProblem.session`:
    ``problem.session(warm_solver=CompiledSQP)`` solves warm starts with it.
    """

    name = "compiled SQP"
    compiled = True

    @B.holds_symbolic_lock
    def __init__(self, nlp: dict, lbx: Any, ubx: Any, lbg: Any, ubg: Any,
                 options: SQPOptions | None = None, *, name: str = "vt_csqp") -> None:
        self.options = options or SQPOptions()
        x, f = nlp["x"], nlp["f"]
        p = nlp.get("p", casadi.SX(0, 1))
        g = nlp.get("g", casadi.SX(0, 1))
        if not isinstance(x, casadi.SX):
            raise ProblemError(f"nlp['x'] is a {type(x).__name__}; expected CasADi SX "
                               "expressions (an MX graph cannot be generated this way).")
        self.n, self.m, self.n_p = int(x.numel()), int(g.numel()), int(p.numel())
        self.lbx, self.ubx = self._bounds(lbx, ubx, self.n, "x")
        self.lbg, self.ubg = self._bounds(lbg, ubg, self.m, "g")
        if not available():
            raise MissingDependency("the compiled SQP (a C compiler and CasADi's DAQP)",
                                    "dev")
        lam = casadi.SX.sym("lam_g", self.m)
        equality = self.lbg == self.ubg
        hessian_kind = self.options.hessian
        if hessian_kind == "auto":
            many = int(np.count_nonzero(~equality)) >= SCREEN_ROWS
            hessian_kind = "equality" if many else "full"
        self.hessian = hessian_kind
        rows = range(self.m) if hessian_kind == "full" else np.flatnonzero(equality)
        lagrangian = f
        for i in rows:
            lagrangian = lagrangian + lam[int(i)] * g[int(i)]
        hessian = casadi.densify(casadi.hessian(lagrangian, x)[0])
        jac_t = casadi.densify(casadi.jacobian(g, x).T) if self.m else casadi.SX(self.n, 0)
        grad = casadi.densify(casadi.gradient(f, x))
        evaluate = casadi.Function(f"{name}_eval", [x, p, lam],
                                   [f, grad, casadi.densify(g), jac_t, hessian])
        merit = casadi.Function(f"{name}_fg", [x, p], [f, casadi.densify(g)])
        self.instructions = int(evaluate.n_instructions() + merit.n_instructions())
        self.split = self.instructions >= SPLIT_INSTRUCTIONS
        if self.split:
            evaluate = _split_evaluation(name, x, p, lam, f, grad, g, hessian)
        level = self.options.optimisation
        if level == "auto":
            level = SPLIT_LEVEL if self.split else _level(self.instructions)
        self.optimisation = level
        generator = casadi.CodeGenerator(f"{name}.c", {"with_header": False})
        generator.add(evaluate)
        generator.add(merit)
        generated = generator.dump()
        defines = "\n".join([
            f"#define VT_N {self.n}", f"#define VT_NG {self.m}",
            f"#define VT_EVAL {name}_eval", f"#define VT_EVAL_WORK {name}_eval_work",
            f"#define VT_FG {name}_fg", f"#define VT_FG_WORK {name}_fg_work",
            f"#define VT_SOLVE {name}_solve"])
        source = generated + "\n" + defines + "\n" + SOURCE
        folder = _casadi_folder()
        # One hash names the library; the NLP itself is in the source.
        self.digest = hashlib.sha256(source.encode()).hexdigest()[:16]
        library = compile_source(name, source, symbol=f"{name}_solve", optimisation=level,
                                 include_dirs=(str(folder / "include"),),
                                 link=(str(folder / "libdaqpstat.a"),
                                       "-Wl,--exclude-libs,ALL"))
        if library is None:
            raise MissingDependency("the compiled SQP (compiling the generated C failed)",
                                    "dev")
        self.library: Path = library
        self._lib = ctypes.CDLL(str(library))
        self._solve = getattr(self._lib, f"{name}_solve")
        self._solve.restype = ctypes.c_int
        self._solve.argtypes = [ctypes.c_void_p] * 15
        self._settings = self.options.vector()
        self._x0 = np.zeros(self.n)
        self._p = np.zeros(self.n_p)
        self._lam_g0 = np.zeros(self.m)
        self._lam_x0 = np.zeros(self.n)
        self._x = np.zeros(self.n)
        self._lam_g = np.zeros(self.m)
        self._lam_x = np.zeros(self.n)
        self._info = np.zeros(len(INFO))
        self._sense = np.zeros(self.n + self.m, dtype=np.intc)
        self._memory = np.zeros(1)
        self._lock = threading.Lock()

        def pointer(a: np.ndarray) -> int:
            return int(a.ctypes.data)

        self._pointers = {k: pointer(v) for k, v in (
            ("x0", self._x0), ("p", self._p), ("lbx", self.lbx), ("ubx", self.ubx),
            ("lbg", self.lbg), ("ubg", self.ubg), ("lam_g0", self._lam_g0),
            ("lam_x0", self._lam_x0), ("settings", self._settings), ("x", self._x),
            ("lam_g", self._lam_g), ("lam_x", self._lam_x), ("info", self._info),
            ("sense", self._sense), ("memory", self._memory))}

    @staticmethod
    def _bounds(lower: Any, upper: Any, size: int, what: str) -> tuple[np.ndarray, np.ndarray]:
        sides = []
        for side in (lower, upper):
            value = np.asarray(side, dtype=float).ravel()
            if value.size == 1:
                value = np.full(size, value[0])
            if value.shape != (size,):
                raise ProblemError(f"bounds of {what} have {value.size} elements; expected "
                                   f"{size}, one per {what} element (or one for all).")
            sides.append(np.ascontiguousarray(value))
        lo, up = sides
        bad = np.flatnonzero(~(lo <= up))
        if bad.size:
            k = int(bad[0])
            raise ProblemError(f"bounds of {what}[{k}]: lower {lo[k]} is not below upper "
                               f"{up[k]}.")
        return lo, up

    def reset(self) -> None:
        """Forget the remembered active set and regularisation (the next solve is cold)."""
        with self._lock:
            self._sense[:] = 0
            self._memory[:] = 0.0

    def __call__(self, x0: Any, p: Any = (), lam_g0: Any = None,
                 lam_x0: Any = None) -> SQPOutcome:
        """Solve from ``x0`` for parameters ``p``.

        Args:
            x0: Start, shape (n,) (clipped into the bounds).
            p: Parameters, shape (n_p,).
            lam_g0: Start of the constraint multipliers (CasADi sign), shape (m,); default 0.
            lam_x0: Start of the bound multipliers, shape (n,); default 0.

        Returns:
            The :class:`SQPOutcome` (check ``converged``).
        """
        with self._lock:
            self._x0[:] = np.ravel(x0)
            self._p[:] = np.ravel(p)
            ptr = self._pointers
            use_g = lam_g0 is not None and self.m > 0
            use_x = lam_x0 is not None
            if use_g:
                self._lam_g0[:] = np.ravel(lam_g0)
            if use_x:
                self._lam_x0[:] = np.ravel(lam_x0)
            status = self._solve(ptr["x0"], ptr["p"], ptr["lbx"], ptr["ubx"], ptr["lbg"],
                                 ptr["ubg"], ptr["lam_g0"] if use_g else None,
                                 ptr["lam_x0"] if use_x else None, ptr["settings"], ptr["x"],
                                 ptr["lam_g"], ptr["lam_x"], ptr["info"], ptr["sense"],
                                 ptr["memory"])
            info = self._info
            return SQPOutcome(x=self._x.copy(), lam_g=self._lam_g.copy(),
                              lam_x=self._lam_x.copy(), f=float(info[2]),
                              converged=status == 0, iterations=int(info[1]),
                              message=STATUS_TEXT.get(int(status), f"status {status}"),
                              violation=float(info[3]), kkt=float(info[4]),
                              qp_iterations=int(info[7]))


__all__ = ["CompiledSQP", "SQPOptions", "SQPOutcome", "available"]
