"""Benchmark: advanced IK (posture prediction re-solved along a drag) beside IK peers.

vitruvian minimises discomfort under reach and joint-limit constraints; the peers only reach
(IKPy, pink, a Pinocchio damped-least-squares loop) except scipy SLSQP with Pinocchio
kinematics, which minimises the same discomfort. All run on the exported URDF, the 21-DOF
chain (spine + right arm, other DOFs locked at neutral) and the same targets.

The compiled rows run vitruvian.solvers.CompiledSQP (the whole SQP iteration in generated C,
Python once per solve) on the PostureProblem's own NLP; each solution is checked with the
problem's functions (target error, constraint violation, objective against IPOPT's on the same
targets). Cold solves go through the normal PostureProblem path with
``SolverOptions(solver="compiled", start_library=StartLibrary.for_problem(problem))``: the
compiled SQP from the library's nearest solved postures (random postures of the same chain,
solved, refined and cached once; the build time is printed, not timed), IPOPT from neutral only
when none converges; IPOPT from neutral runs on the same targets, alternating. Peers and
vitruvian run alternately (``--rounds``): with a loaded machine, compare the ratios measured in
the same run.

The whole-body rows (105 DOFs, both hands, 156 self-collision sphere pairs) run the Python SQP,
the compiled SQP called directly and a session with warm_solver=CompiledSQP alternately, each
against IPOPT on the same frames, with wall and CPU time (``--only-whole`` runs only them).

Run: make bench   (or .venv/bin/python benchmarks/bench_posture.py [--frames N])
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import machine_report, markdown_table

import vitruvian as vt
from vitruvian import kinematics, measures
from vitruvian import posture as P
from vitruvian.solvers import CompiledSQP
from vitruvian.solvers.library import StartLibrary

TIP = "right_index_tip"
SUCCESS = 1e-4   # [m]


def drag(n: int, centre=(0.45, -0.25, 1.15), radius=0.15) -> list[np.ndarray]:
    """A smooth closed drag of the fingertip target (a tilted figure-eight)."""
    a = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return [np.asarray(centre) + radius * np.array([np.cos(t), np.sin(t), 0.5 * np.sin(2 * t)])
            for t in a]


def stats(times, errors):
    t = np.asarray(times) * 1e3
    ok = np.asarray(errors) < SUCCESS
    return np.median(t), np.percentile(t, 90), 1e3 / np.median(t), 100 * ok.mean()


def bench_vitruvian(model, targets, free, *, solver="auto", tasks=None, self_collision=False,
                    hands=False, objectives=None, warm_solver=None):
    """Warm advanced IK along ``targets``; ``objectives`` default ``[Discomfort()]`` (the
    issue's "minimising discomfort", named explicitly: the problem's own default changes)."""
    tasks = tasks or [P.Reach(TIP)]
    objectives = [P.Discomfort()] if objectives is None else objectives
    kwargs = {} if objectives == "default" else {"objectives": objectives}
    problem = P.PostureProblem(model, tasks, free=free, self_collision=self_collision,
                               **kwargs)
    options = P.SolverOptions(solver=solver)
    # a session solves like problem.solve; warm_solver plugs in e.g. the compiled SQP
    session = problem.session(warm_solver=warm_solver)

    def targets_of(t):
        if hands:
            return {TIP: t, "left_index_tip": t * np.array([1, -1, 1])}
        return {TIP: t}

    for t in targets[:3]:            # cold start + compile outside the timing
        session.solve(targets=targets_of(t), options=options, allow_failure=True)
    times, errors, discomfort, objectives = [], [], [], []
    for t in targets:
        t0 = time.perf_counter()
        result = session.solve(targets=targets_of(t), options=options, allow_failure=True)
        times.append(time.perf_counter() - t0)
        errors.append(max(result.target_errors.values()) if result.status.ok else 1.0)
        discomfort.append(result.measures["discomfort"])
        objectives.append(result.objective)
    return times, errors, float(np.mean(discomfort)), problem, np.array(objectives)


def compiled_solver(problem, name, options=None):
    """The compiled SQP on ``problem``'s own NLP and bounds (compiled once, cached)."""
    return CompiledSQP(problem._nlp, problem._lbx, problem._ubx, problem._lbg, problem._ubg,
                       options, name=name)


def objective_of(problem, x, p):
    """The problem's own objective (sum of its weighted terms) at free-DOF values ``x``."""
    return float(problem._terms_fn(x, p)[0].full().sum())


def check(problem, x, p):
    """(largest target error [m], largest constraint violation) by the problem's functions."""
    errors = problem._target_errors(x, p)
    return max(errors.values()), problem._violation(x, p)


def bench_compiled_warm(problem, solver, targets, targets_of=lambda t: {TIP: t}):
    """Warm advanced IK with the compiled SQP; IPOPT (the problem's own solve) where it fails.
    Timed: the parameter vector, the compiled solve, the fallback when taken."""
    first = problem.solve(targets=targets_of(targets[0]), options=P.SolverOptions(
        solver="ipopt"))
    x = first.q[problem.free_indices]
    lam_g = lam_x = None
    times, errors, discomfort, objectives, fallbacks, iterations = [], [], [], [], 0, []
    for t in targets:
        t0 = time.perf_counter()
        p = problem.parameters(targets_of(t))
        out = solver(x, p, lam_g, lam_x)
        if out.converged:
            x, lam_g, lam_x = out.x, out.lam_g, out.lam_x
        else:
            fallbacks += 1
            result = problem.solve(targets=targets_of(t), initial=problem.full_q(x, p),
                                   options=P.SolverOptions(solver="ipopt"), allow_failure=True)
            x, lam_g, lam_x = result.q[problem.free_indices], None, None
        times.append(time.perf_counter() - t0)
        iterations.append(out.iterations)
        error, violation = check(problem, x, p)
        errors.append(max(error, violation))
        objectives.append(objective_of(problem, x, p))
        discomfort.append(float(measures.discomfort(problem.model, problem.full_q(x, p),
                                                    dofs=problem.objective_indices)))
    return {"times": times, "errors": errors, "discomfort": float(np.mean(discomfort)),
            "objectives": np.array(objectives), "fallbacks": fallbacks,
            "iterations": float(np.median(iterations))}


def start_library(problem, samples, seed=1, refine=1, from_initial=True):
    """The problem's start library (StartLibrary.for_problem: random postures of the chain,
    reachable by construction, solved and refined once, then cached on disk). Returns the
    library and how it was obtained, with the build time (kept out of the solve timings)."""
    built = []
    t0 = time.perf_counter()
    cpu0 = time.process_time()

    def progress(done, total):
        built.append(done)
        if done == total or done % 500 == 0:
            print(f"<!-- start library: {done}/{total} -->", flush=True)

    library = StartLibrary.for_problem(problem, samples=samples, seed=seed, refine=refine,
                                       from_initial=from_initial, progress=progress)
    seconds, cpu = time.perf_counter() - t0, time.process_time() - cpu0
    how = (f"built in {seconds:.1f} s ({cpu:.1f} s CPU) from {samples} samples"
           f"{' (each also by IPOPT from neutral)' if from_initial else ''}, {refine} "
           f"refinement pass(es)" if built else f"loaded from the cache in {seconds:.2f} s")
    return library, how


def bench_cold_session(problem, library, targets):
    """Cold solves through the normal PostureProblem path, beside IPOPT from neutral on the
    same target (alternating, so the load hits both alike): ``session.reset()`` then
    ``session.solve(options=SolverOptions(solver="compiled", start_library=library))``.
    Timed: the whole solve (parameters, library look-up, SQP starts, fallback when taken,
    the PostureResult). Returns both rows' numbers."""
    options = P.SolverOptions(solver="compiled", start_library=library)
    ipopt = P.SolverOptions(solver="ipopt")
    session = problem.session()
    session.solve(targets={TIP: targets[0]}, options=options)     # compile outside the timing
    problem.solve(targets={TIP: targets[0]}, initial=problem.model.neutral, options=ipopt)
    ours = {"times": [], "cpu": [], "errors": [], "objectives": [], "fallbacks": 0,
            "ipopt_kept": 0}
    peer = {"times": [], "cpu": [], "errors": [], "objectives": []}
    for t in targets:
        session.reset()
        t0, c0 = time.perf_counter(), time.process_time()
        result = session.solve(targets={TIP: t}, options=options, allow_failure=True)
        ours["times"].append(time.perf_counter() - t0)
        ours["cpu"].append(time.process_time() - c0)
        # IPOPT ran: no library start converged, or fewer than asked (then the lower kept)
        ours["fallbacks"] += "IPOPT from the problem's initial posture" in result.message
        ours["ipopt_kept"] += result.solver == "ipopt"
        t0, c0 = time.perf_counter(), time.process_time()
        oracle = problem.solve(targets={TIP: t}, initial=problem.model.neutral, options=ipopt,
                               allow_failure=True)
        peer["times"].append(time.perf_counter() - t0)
        peer["cpu"].append(time.process_time() - c0)
        for row, res in ((ours, result), (peer, oracle)):
            row["errors"].append(max(res.target_errors[TIP], res.max_violation)
                                 if res.status.ok else 1.0)
            row["objectives"].append(res.objective if res.status.ok else np.inf)
    return ours, peer


def bench_compiled_cold(problem, solver, library, targets, neighbours=3, best_of=1):
    """Cold posture: the nearest library postures as starts (the first ``best_of`` that
    converge, keeping the lowest objective), IPOPT from neutral as fallback."""
    times, errors, objectives, fallbacks, tried = [], [], [], 0, []
    for t in targets:
        t0 = time.perf_counter()
        p = problem.parameters({TIP: t})
        found, attempts = [], 0
        for i in library.nearest(t, max(neighbours, best_of)):
            attempts += 1
            out = solver(library.x[i], p, library.lam_g[i], library.lam_x[i])
            if out.converged:
                found.append((out.f, out.x))
                if len(found) == best_of:
                    break
        if found:
            x = min(found, key=lambda item: item[0])[1]
            tried.append(attempts)
        else:
            fallbacks += 1
            result = problem.solve(targets={TIP: t}, initial=problem.model.neutral,
                                   options=P.SolverOptions(solver="ipopt"), allow_failure=True)
            x = result.q[problem.free_indices]
        times.append(time.perf_counter() - t0)
        error, violation = check(problem, x, p)
        errors.append(max(error, violation))
        objectives.append(objective_of(problem, x, p))
    return {"times": times, "errors": errors, "objectives": np.array(objectives),
            "fallbacks": fallbacks, "starts": float(np.mean(tried)) if tried else float("nan")}


def reduced_pinocchio(model, urdf, free_names):
    import pinocchio as pin

    full = pin.buildModelFromUrdf(str(urdf))
    lock = [full.getJointId(d.name) for d in model.dofs if d.name not in free_names]
    q_ref = np.zeros(full.nq)
    for d, value in zip(model.dofs, model.neutral, strict=True):
        q_ref[full.idx_qs[full.getJointId(d.name)]] = value
    reduced = pin.buildReducedModel(full, lock, q_ref)
    order = [reduced.idx_qs[reduced.getJointId(n)] for n in free_names]
    return reduced, np.array(order)


def bench_pinocchio_dls(model, targets, reduced, order, free_idx):
    import pinocchio as pin

    data = reduced.createData()
    fid = reduced.getFrameId(TIP)
    q = np.zeros(reduced.nq)
    q[order] = model.neutral[free_idx]
    times, errors = [], []
    for t in targets:
        t0 = time.perf_counter()
        for _ in range(200):
            pin.forwardKinematics(reduced, data, q)
            x = pin.updateFramePlacement(reduced, data, fid).translation
            err = t - x
            if np.linalg.norm(err) < 1e-7:
                break
            J = pin.computeFrameJacobian(reduced, data, q, fid, pin.LOCAL_WORLD_ALIGNED)[:3]
            dq = J.T @ np.linalg.solve(J @ J.T + 1e-6 * np.eye(3), err)
            q = np.clip(q + dq, reduced.lowerPositionLimit, reduced.upperPositionLimit)
        times.append(time.perf_counter() - t0)
        pin.forwardKinematics(reduced, data, q)
        errors.append(np.linalg.norm(t - pin.updateFramePlacement(reduced, data, fid).translation))
    return times, errors


def bench_pink(model, targets, reduced, order, free_idx):
    import pink
    import pinocchio as pin
    from pink.tasks import FrameTask

    q = np.zeros(reduced.nq)
    q[order] = model.neutral[free_idx]
    configuration = pink.Configuration(reduced, reduced.createData(), q)
    task = FrameTask(TIP, position_cost=1.0, orientation_cost=0.0)
    dt = 1.0
    times, errors = [], []
    for t in targets:
        task.set_target(pin.SE3(np.eye(3), np.asarray(t)))
        t0 = time.perf_counter()
        for _ in range(100):
            err = np.linalg.norm(configuration.get_transform_frame_to_world(TIP).translation - t)
            if err < 1e-7:
                break
            velocity = pink.solve_ik(configuration, [task], dt, solver="quadprog", damping=1e-8)
            configuration.integrate_inplace(velocity, dt)
        times.append(time.perf_counter() - t0)
        errors.append(np.linalg.norm(configuration.get_transform_frame_to_world(TIP).translation
                                     - t))
    return times, errors


def bench_slsqp(model, targets, reduced, order, free_idx):
    import pinocchio as pin
    from scipy.optimize import minimize

    data = reduced.createData()
    fid = reduced.getFrameId(TIP)
    lo, hi = model.lower[free_idx], model.upper[free_idx]
    full = np.array(model.neutral)

    def to_pin(x):
        q = np.zeros(reduced.nq)
        q[order] = x
        return q

    def objective(x):
        full[free_idx] = x
        return 1e6 * float(measures.discomfort(model, full, dofs=free_idx))

    def gradient(x, h=1e-7):   # discomfort is separable: a central difference per DOF
        g = np.empty_like(x)
        for k in range(len(x)):
            e = np.zeros_like(x)
            e[k] = h
            g[k] = (objective(x + e) - objective(x - e)) / (2 * h)
        return g

    x = model.neutral[free_idx].copy()
    times, errors = [], []
    for t in targets:
        def residual(v, t=t):
            pin.forwardKinematics(reduced, data, to_pin(v))
            return pin.updateFramePlacement(reduced, data, fid).translation - t

        def jacobian(v):
            q = to_pin(v)
            J = pin.computeFrameJacobian(reduced, data, q, fid, pin.LOCAL_WORLD_ALIGNED)[:3]
            return J[:, order]

        t0 = time.perf_counter()
        res = minimize(objective, x, jac=gradient, method="SLSQP",
                       bounds=list(zip(lo, hi, strict=True)),
                       constraints=[{"type": "eq", "fun": residual, "jac": jacobian}],
                       options={"maxiter": 200, "ftol": 1e-12})
        times.append(time.perf_counter() - t0)
        x = res.x
        errors.append(float(np.linalg.norm(residual(x))))
    return times, errors


def bench_ikpy(model, targets, urdf, free_names):
    import ikpy.chain

    # the path of URDF elements from the root link to the fingertip landmark link
    landmark = model.landmark(TIP)
    segment = model.segment(landmark.segment)
    elements = ["ground"]
    for i in model.ancestors(segment.parent_dof):
        elements += [model.dofs[i].name, f"{model.dofs[i].name}_link"]
    elements += [f"{segment.name}_fixed", segment.name, f"{TIP}_fixed", TIP]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        chain = ikpy.chain.Chain.from_urdf_file(str(urdf), base_elements=elements,
                                                base_element_type="link")
    # keep the chain from the root to the fingertip; only the 21 chain DOFs move
    names = [link.name for link in chain.links]
    mask = [name in free_names for name in names]
    chain = ikpy.chain.Chain(chain.links, active_links_mask=mask)
    dof_of = {d.name: (i, d) for i, d in enumerate(model.dofs)}
    initial = np.array([model.neutral[dof_of[n][0]] if n in dof_of else 0.0 for n in names])
    times, errors = [], []
    for t in targets:
        t0 = time.perf_counter()
        q = chain.inverse_kinematics(target_position=t, initial_position=initial)
        times.append(time.perf_counter() - t0)
        x = chain.forward_kinematics(q)[:3, 3]
        errors.append(float(np.linalg.norm(x - t)))
        initial = q
    return times, errors


def ratios(ours, peer):
    """Objective ratio to IPOPT's on the same targets: median, worst, share ≤ IPOPT·(1+1e-6)."""
    mine, theirs = np.asarray(ours["objectives"]), np.asarray(peer["objectives"])
    ok = np.isfinite(theirs) & np.isfinite(mine)
    ratio = mine[ok] / theirs[ok]
    return (f"/ IPOPT's median {np.median(ratio):.6f}, worst {np.max(ratio):.6f}, "
            f"≤ IPOPT·(1+1e-6) on {100 * np.mean(ratio <= 1 + 1e-6):.0f} %")


def compare(ours, reference):
    """How our objectives compare with a reference solver's on the same targets."""
    ours, reference = np.asarray(ours), np.asarray(reference)
    ok = np.isfinite(reference)
    ratio = ours[ok] / reference[ok]
    return (f"objective vs IPOPT: median ratio {np.median(ratio):.6f}, "
            f"≤ IPOPT(+1e-6) on {100 * np.mean(ratio <= 1 + 1e-6):.0f} %, within 1 % on "
            f"{100 * np.mean(ratio <= 1.01):.0f} %, worst ratio {np.max(ratio):.3f}")


def bench_whole_body(model, frames: int, rounds: int, add, notes) -> None:
    """Whole body (105 DOFs), both hands, self-collision (156 sphere pairs), warm along a drag:
    the Python SQP (PostureProblem.solve's default), the compiled SQP on the problem's own NLP
    and a session with warm_solver=CompiledSQP, alternated in the same run, each against
    IPOPT on the same frames. Wall and CPU (thread) time per solve."""
    both = [P.Reach(TIP), P.Reach("left_index_tip")]
    whole = drag(max(200, frames // 5), centre=(0.42, -0.18, 1.1), radius=0.08)

    def both_hands(t):
        return {TIP: t, "left_index_tip": t * np.array([1, -1, 1])}

    problem = P.PostureProblem(model, both, [P.Discomfort()], self_collision=True)
    started = time.perf_counter()
    solver = compiled_solver(problem, "vt_csqp")     # the session's name: one library
    first = time.perf_counter() - started
    started = time.perf_counter()
    compiled_solver(problem, "vt_csqp")
    again = time.perf_counter() - started
    notes.append(f"whole body compiled SQP: {solver.instructions:,} instructions of generated "
                 f"C, {'split into functions' if solver.split else 'one function'}, "
                 f"{solver.optimisation}, Hessian '{solver.hessian}'; built in {first:.1f} s "
                 f"(generate + compile, or load if cached before this run), again "
                 f"{again:.1f} s (generate + load from the cache)")
    print(f"<!-- {notes[-1]} -->", flush=True)

    def compiled_run():
        start = problem.solve(targets=both_hands(whole[0]),
                              options=P.SolverOptions(solver="ipopt"))
        x, lam_g, lam_x = start.q[problem.free_indices], None, None
        out_: dict = {"times": [], "cpu": [], "errors": [], "objectives": [],
                      "violation": [], "fallbacks": 0, "iterations": []}
        for t in whole:
            t0, c0 = time.perf_counter(), time.thread_time()
            p = problem.parameters(both_hands(t))
            out = solver(x, p, lam_g, lam_x)
            if out.converged:
                x, lam_g, lam_x = out.x, out.lam_g, out.lam_x
            else:
                out_["fallbacks"] += 1
                result = problem.solve(targets=both_hands(t), initial=problem.full_q(x, p),
                                       options=P.SolverOptions(solver="ipopt"),
                                       allow_failure=True)
                x, lam_g, lam_x = result.q[problem.free_indices], None, None
            out_["cpu"].append(time.thread_time() - c0)
            out_["times"].append(time.perf_counter() - t0)
            out_["iterations"].append(out.iterations)
            error, violation = check(problem, x, p)
            out_["errors"].append(max(error, violation))
            out_["violation"].append(violation)
            out_["objectives"].append(objective_of(problem, x, p))
        return out_

    def session_run(solver_name="auto", warm_solver=None):
        session = problem.session(warm_solver=warm_solver)
        options = P.SolverOptions(solver=solver_name)
        session.solve(targets=both_hands(whole[0]), options=options, allow_failure=True)
        out_: dict = {"times": [], "cpu": [], "errors": [], "objectives": [],
                      "violation": [], "solvers": []}
        for t in whole:
            t0, c0 = time.perf_counter(), time.thread_time()
            result = session.solve(targets=both_hands(t), options=options,
                                   allow_failure=True)
            out_["cpu"].append(time.thread_time() - c0)
            out_["times"].append(time.perf_counter() - t0)
            out_["errors"].append(max(result.target_errors.values()) if result.status.ok
                                  else 1.0)
            out_["objectives"].append(result.objective if result.status.ok else np.inf)
            out_["violation"].append(result.max_violation)
            out_["solvers"].append(result.solver)
        return out_

    pooled: dict[str, dict] = {}
    for _ in range(max(1, rounds)):              # alternate: the load hits all alike
        for key, run in (("compiled", compiled_run),
                         ("python", lambda: session_run()),
                         ("session", lambda: session_run(warm_solver=CompiledSQP))):
            res = run()
            into = pooled.setdefault(key, {"fallbacks": []})
            for k, value in res.items():
                if isinstance(value, list):
                    into.setdefault(k, []).extend(value)
            into["fallbacks"].append(res.get("fallbacks", 0))
    ipopt = session_run("ipopt")

    def cpu(res):
        return f"CPU median {1e3 * np.median(res['cpu']):.3f} ms"

    c, py, se = pooled["compiled"], pooled["python"], pooled["session"]
    med_c = add("vitruvian whole body, compiled SQP, called directly", (c["times"], c["errors"]),
                f"105 DOFs, both hands, self-collision, warm; {cpu(c)}; "
                f"{sum(c['fallbacks'])} IPOPT fallbacks; {np.median(c['iterations']):.0f} "
                "iterations (median)")
    med_s = add("vitruvian whole body, session warm_solver=CompiledSQP",
                (se["times"], se["errors"]),
                f"full PostureResult per frame; {cpu(se)}; "
                f"{sum(s != 'compiled SQP' for s in se['solvers'])} solves not by the compiled "
                "SQP")
    med_p = add("vitruvian whole body, PostureProblem session (auto: Python SQP)",
                (py["times"], py["errors"]), f"today's path; {cpu(py)}")
    add("vitruvian whole body, IPOPT only", (ipopt["times"], ipopt["errors"]),
        f"same frames, warm; {cpu(ipopt)}")
    n = len(whole)
    reference = {"objectives": ipopt["objectives"]}
    for label, res in (("compiled SQP", c), ("session + compiled SQP", se),
                       ("Python SQP", py)):
        pooled_ratio = np.asarray(res["objectives"]).reshape(-1, n) / ipopt["objectives"]
        notes.append(f"whole body, {label}: objective "
                     + ratios({"objectives": res["objectives"][:n]}, reference)
                     + "; largest |ratio − 1| over all rounds "
                     + f"{np.max(np.abs(pooled_ratio - 1)):.1e}"
                     + f"; largest constraint violation {np.max(res['violation']):.2g}")
    notes.append(f"whole body, IPOPT: largest constraint violation "
                 f"{np.max(ipopt['violation']):.2g}")
    notes.append(f"whole body, same run: compiled SQP / Python SQP median = {med_c / med_p:.3f}"
                 f" (CPU {np.median(c['cpu']) / np.median(py['cpu']):.3f}); session + "
                 f"compiled / Python SQP = {med_s / med_p:.3f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=1000)
    parser.add_argument("--rounds", type=int, default=2,
                        help="alternate vitruvian compiled and the DLS/pink peers this often")
    parser.add_argument("--library", type=int, default=1000,
                        help="random postures in the cold-start library (fewer build faster "
                             "under load, e.g. 300; the build is cached per problem)")
    parser.add_argument("--refine", type=int, default=1,
                        help="refinement passes over the cold-start library")
    parser.add_argument("--no-initial", action="store_true",
                        help="build the cold-start library without the IPOPT-from-neutral "
                             "solve per sample (about half the build time)")
    parser.add_argument("--skip-whole", action="store_true", help="skip the whole-body rows")
    parser.add_argument("--only-whole", action="store_true", help="run the whole-body rows only")
    args = parser.parse_args()
    model = vt.Model.from_anthropometry()
    free = ["spine", "right_arm"]
    free_idx = model.group_indices(free)
    free_names = [model.dofs[i].name for i in free_idx]
    targets = drag(args.frames)
    rows = []
    notes = []

    header = ["solver", "median [ms]", "p90 [ms]", "solves/s", "success (<0.1 mm)",
              "mean discomfort", "notes"]
    print(f"## Advanced IK: {args.frames}-frame fingertip drag, 21-DOF chain (spine + right arm)\n")
    print(markdown_table(header, []), flush=True)

    def add(name, result, note, discomfort=None):
        med, p90, rate, success = stats(*result[:2])
        rows.append([name, f"{med:.3f}", f"{p90:.3f}", f"{rate:,.0f}", f"{success:.0f} %",
                     "-" if discomfort is None else f"{discomfort:.3g}", note])
        print("| " + " | ".join(rows[-1]) + " |", flush=True)   # as measured: runs are long
        return med

    if args.only_whole:
        bench_whole_body(model, args.frames, args.rounds, add, notes)
        print()
        for note in notes:
            print(f"- {note}")
        print()
        print(machine_report(("daqp",)))
        return

    started = time.perf_counter()
    problem_d = P.PostureProblem(model, [P.Reach(TIP)], [P.Discomfort()], free=free)
    problem_h = P.PostureProblem(model, [P.Reach(TIP)], free=free)
    solver_d = compiled_solver(problem_d, "vt_csqp")
    solver_h = compiled_solver(problem_h, "vt_csqp")
    notes.append(f"compiled SQP build (generate + compile or load from cache): "
                 f"{time.perf_counter() - started:.1f} s")
    print(f"<!-- {notes[-1]} -->", flush=True)

    with tempfile.TemporaryDirectory() as tmp:
        urdf = vt.io.write_urdf(model, Path(tmp) / "vitruvian.urdf")
        reduced, order = reduced_pinocchio(model, urdf, free_names)
        pooled: dict[str, list] = {"d": [[], []], "h": [[], []], "dls": [[], []],
                                   "pink": [[], []]}
        warm_d = warm_h = None
        for _ in range(max(1, args.rounds)):        # alternate: the load hits all alike
            warm_d = bench_compiled_warm(problem_d, solver_d, targets)
            pin = bench_pinocchio_dls(model, targets, reduced, order, free_idx)
            warm_h = bench_compiled_warm(problem_h, solver_h, targets)
            pk = bench_pink(model, targets, reduced, order, free_idx)
            for key, res in (("d", (warm_d["times"], warm_d["errors"])), ("dls", pin),
                             ("h", (warm_h["times"], warm_h["errors"])), ("pink", pk)):
                pooled[key][0] += list(res[0])
                pooled[key][1] += list(res[1])
        assert warm_d is not None and warm_h is not None
        med_d = add("vitruvian compiled SQP, Discomfort()", pooled["d"],
                    f"discomfort + limits, warm; {warm_d['fallbacks']} IPOPT fallbacks, "
                    f"{warm_d['iterations']:.0f} iterations (median)", warm_d["discomfort"])
        med_h = add("vitruvian compiled SQP, the problem's default objectives", pooled["h"],
                    ", ".join(o.name for o in problem_h.objectives)
                    + f" + limits, warm; {warm_h['fallbacks']} IPOPT fallbacks, "
                    f"{warm_h['iterations']:.0f} iterations (median)", warm_h["discomfort"])
        med_dls = add("Pinocchio damped least squares", pooled["dls"], "reach only, warm")
        med_pink = add("pink (pin-pink, quadprog)", pooled["pink"], "reach only, warm")
        notes.append(f"same run: compiled SQP (Discomfort) / Pinocchio DLS = "
                     f"{med_d / med_dls:.2f}, / pink = {med_d / med_pink:.2f}; "
                     f"default objectives / DLS = {med_h / med_dls:.2f}")

        times, errors, disc, _, _ = bench_vitruvian(model, targets, free,
                                                    warm_solver=CompiledSQP)
        add("vitruvian PostureProblem session, warm_solver=CompiledSQP, Discomfort()",
            (times, errors), "full PostureResult per frame (measures, landmarks), warm", disc)
        times, errors, disc, _, _ = bench_vitruvian(model, targets, free)
        add("vitruvian PostureProblem.solve (auto: Python SQP), Discomfort()",
            (times, errors), "discomfort + limits, warm (today's path)", disc)
        n_ipopt = max(100, args.frames // 5)
        times_i, errors_i, disc_i, _, obj_i = bench_vitruvian(model, targets[:n_ipopt], free,
                                                              solver="ipopt")
        add("vitruvian, IPOPT only", (times_i, errors_i), "same problem, warm", disc_i)
        notes.append("warm drag, Discomfort(), compiled SQP "
                     + compare(warm_d["objectives"][:n_ipopt], obj_i)
                     + f" over the first {n_ipopt} frames")
        add("scipy SLSQP + Pinocchio kinematics",
            bench_slsqp(model, targets[:100], reduced, order, free_idx),
            "same discomfort, warm, 100 frames")
        try:
            add("IKPy", bench_ikpy(model, targets[:20], urdf, set(free_names)),
                "reach only, warm, 20 frames")
        except Exception as err:  # noqa: BLE001 - a peer that cannot load is reported, not fatal
            rows.append(["IKPy", "-", "-", "-", "-", "-", f"failed: {err}"[:60]])
            print("| " + " | ".join(rows[-1]) + " |", flush=True)

    cold_targets = [kinematics.position(model, q, TIP) for q in np.random.default_rng(0).uniform(
        np.where(np.isin(np.arange(model.n_dof), free_idx), model.lower, model.neutral),
        np.where(np.isin(np.arange(model.n_dof), free_idx), model.upper, model.neutral),
        size=(50, model.n_dof))]
    for label, problem, solver in (("Discomfort()", problem_d, solver_d),
                                   ("default objectives", problem_h, solver_h)):
        library, built = start_library(problem, args.library, refine=args.refine,
                                       from_initial=not args.no_initial)
        notes.append(f"cold, {label}: start library of {len(library)} postures, {built}")
        print(f"<!-- {notes[-1]} -->", flush=True)
        ours, peer = bench_cold_session(problem, library, cold_targets)
        k = library.neighbours
        add(f"vitruvian cold, {label}: PostureProblem cold solve, start library + compiled "
            "SQP", (ours["times"], ours["errors"]),
            f"50 random reachable targets; best of the first {k} nearest starts that converge "
            f"(≤ {3 * k} tried); "
            f"IPOPT ran on {ours['fallbacks']} (its answer kept on {ours['ipopt_kept']}); "
            f"objective {ratios(ours, peer)}; "
            f"CPU median {1e3 * np.median(ours['cpu']):.2f} ms")
        add(f"vitruvian cold, {label}: IPOPT from neutral", (peer["times"], peer["errors"]),
            f"the same 50 targets, alternating with the row above (today's path); CPU median "
            f"{1e3 * np.median(peer['cpu']):.2f} ms")
        notes.append(f"cold, {label}: PostureProblem cold solve / IPOPT from neutral, "
                     f"median time {np.median(ours['times']) / np.median(peer['times']):.3f} "
                     f"(CPU {np.median(ours['cpu']) / np.median(peer['cpu']):.3f}); "
                     + compare(ours["objectives"], peer["objectives"]))
        # the library start + compiled SQP called directly (no PostureResult), same library
        direct = bench_compiled_cold(problem, solver, library, cold_targets,
                                     neighbours=3 * k, best_of=k)
        add(f"vitruvian cold, {label}: library start + compiled SQP, called directly",
            (direct["times"], direct["errors"]),
            f"same library and targets; {direct['fallbacks']} IPOPT fallbacks; "
            f"{direct['starts']:.2f} starts tried (mean)")
        notes.append(f"cold, {label}: direct compiled " + compare(direct["objectives"],
                                                                   peer["objectives"])
                     + " from neutral")

    if not args.skip_whole:
        bench_whole_body(model, args.frames, args.rounds, add, notes)

    print()
    for note in notes:
        print(f"- {note}")
    print()
    print(machine_report(("pinocchio", "ikpy", "pink", "quadprog", "daqp")))


if __name__ == "__main__":
    main()
