r"""Localized muscle fatigue: the three-compartment controller model and endurance curves.

Three-compartment model (Xia & Frey-Law 2008, J Biomech 41:3046–3052): the motor-unit pool is
split into resting :math:`M_R`, active :math:`M_A` and fatigued :math:`M_F` fractions (sum 1),

.. math::
   \dot M_A = C(t) - F M_A,\qquad \dot M_R = -C(t) + R\,M_F,\qquad \dot M_F = F M_A - R\,M_F,

driven towards a target load TL (fraction of MVC) by the controller

* :math:`M_A < TL` and :math:`M_R > TL - M_A`: :math:`C = L_D (TL - M_A)`;
* :math:`M_A < TL` and :math:`M_R \le TL - M_A`: :math:`C = L_D M_R`;
* :math:`M_A \ge TL`: :math:`C = L_R (TL - M_A)`,

with :math:`L_D = L_R = 10\,s^{-1}` (DEFAULT, a fast controller; keyword options). The task
fails when the residual capacity :math:`M_A + M_R` drops below TL. Joint-specific F and R
[1/s] are those fitted by Frey-Law, Looft & Heitsman (2012, J Biomech 45:1803–1808) to the
intensity–endurance curves of Frey-Law & Avin (2010, Ergonomics 53:109–129). The 3CC-r variant
(Looft, Herkert & Frey-Law 2018, J Biomech 77:16–25) multiplies R by ``r`` while the target
load is zero (rest); ``r = 1`` (the original model) by default, ``r = 15`` is the value Looft et
al. found for the ankle, knee and elbow.

For a sustained load the model has a closed form (with :math:`M_A = TL` held):
:math:`M_F(t) = (F\,TL/R)(1 - e^{-Rt})`, failure at :math:`M_F = 1 - TL`, so

.. math:: ET = -\ln\bigl(1 - R(1 - TL)/(F\,TL)\bigr)/R,

and loads below :math:`TL^* = R/(F + R)` can be held indefinitely.

How well the published rates reproduce the endurance curves (checked in the tests). The
endurance time depends on F and R only: the controller gains set how fast :math:`M_A` reaches
TL (time constant ~1/L_D = 0.1 s) and the criterion :math:`M_A + M_R < TL` is the same as
:math:`M_F > 1 - TL` (":math:`M_A` falls below TL" is met at the same time, once
:math:`M_R` is spent). Gains of 3–100 /s move the simulated ET at 90 % MVC (shoulder) by under
0.4 s; only a controller as slow as 0.1 /s (a 10-s rise) brings it near the curve (14 s vs
18 s), and then it overshoots at 50 % MVC (77 s vs 53 s), so no gain fits both. With f as a
fraction of MVC in the power models (the 10 % points, 1,000–4,200 s, match the rates'
sustainable loads TL* = 6–9 %, which they would not with f in percent) the published F and R of
every joint are within 25 % of the least-squares optimum of the closed form against the power
curve of the same joint at 10–90 % MVC, so rates and curves are correctly paired. That optimum
still leaves RMS errors of 7.7 s (shoulder), 11.4 s (knee), 15.0 s (grip), 30.7 s (elbow),
36.8 s (ankle), 46.2 s (trunk) and 17.8 s (pooled) against the 2.7–11.2 s that Frey-Law et al.
(2012, abstract) report: the model's shape cannot follow the power curves at both ends (at
90 % MVC ET ≈ (1 − TL)/(F·TL), 6.1 s for the shoulder against 18.0 s). The published rates
themselves give 19.1 s (shoulder), 19.4 s (grip), 24.6 s (knee), 51.5 s (elbow), 88.5 s
(ankle) and 417 s (trunk: 10 % MVC lies just above its TL* = 9.0 %, where ET is very
sensitive to R/F; 3.0 ks vs 4.2 ks). The 2012 paper's full method (its "modified Monte Carlo"
simulations, how the RMS error was averaged, the number of digits of the rates) could not be
read from public material, so the difference to the reported errors remains unexplained; the
rates and power-model coefficients here are as restated publicly (MyoSuite documentation),
not read from the papers' tables.

Integration: backward Euler on the piecewise-linear system, with the controller mode chosen at
the start of each step and each step solved in closed form (:func:`_step`). The step is
unconditionally stable for the stiff controller and keeps :math:`M_A + M_R + M_F = 1` (each
step's matrix has zero column sums); the tests check it against
:func:`scipy.integrate.solve_ivp` and the closed form.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from vitruvian.errors import InputError

# Frey-Law, Looft & Heitsman 2012, Table 1: fatigue F and recovery R rates [1/s].
JOINT_FATIGUE_PARAMETERS: dict[str, tuple[float, float]] = {
    "ankle": (0.00589, 0.00058),
    "knee": (0.01500, 0.00149),
    "trunk": (0.00755, 0.00075),
    "shoulder": (0.01820, 0.00168),
    "elbow": (0.00912, 0.00094),
    "grip": (0.00980, 0.00064),
    "general": (0.00970, 0.00091),
}
# Mean RMS errors [s] with which those parameters reproduce the power-model endurance curves
# at 10-90 % MVC (Frey-Law et al. 2012, abstract).
REPORTED_RMS_ERROR_S: dict[str, float] = {
    "shoulder": 2.7, "grip": 5.6, "knee": 6.7, "trunk": 9.3, "elbow": 9.9, "ankle": 11.2,
}
# Frey-Law & Avin 2010, power models ET [s] = b0 · f^b1 (f = fraction of MVC).
ENDURANCE_POWER_MODELS: dict[str, tuple[float, float]] = {
    "general": (21.92, -1.98),
    "ankle": (34.71, -2.06),
    "trunk": (22.69, -2.27),
    "elbow": (17.98, -2.21),
    "grip": (33.55, -1.61),
    "knee": (19.38, -1.88),
    "shoulder": (14.86, -1.83),
}
# vitruvian joint (ergonomics.strength.JOINT_DIRECTIONS) → Frey-Law joint region
STRENGTH_JOINT_REGION = {"elbow": "elbow", "shoulder": "shoulder",
                         "shoulder_abduction": "shoulder", "trunk": "trunk", "hip": "general",
                         "knee": "knee", "ankle": "ankle"}


@dataclass(frozen=True)
class FatigueParameters:
    """Rates of the three-compartment model.

    Args:
        F: Fatigue rate [1/s], > 0.
        R: Recovery rate [1/s], > 0.
        r: Rest recovery multiplier of 3CC-r (1 = the original 3CC model).
        LD: Development gain of the controller [1/s].
        LR: Relaxation gain of the controller [1/s].
        joint: The joint region the rates belong to (label).
    """

    F: float
    R: float
    r: float = 1.0
    LD: float = 10.0
    LR: float = 10.0
    joint: str = ""

    def __post_init__(self) -> None:
        for name in ("F", "R", "r", "LD", "LR"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise InputError(f"fatigue parameter {name} = {value!r} is out of range; "
                                 "allowed > 0.")

    @classmethod
    def for_joint(cls, joint: str, *, r: float = 1.0, LD: float = 10.0,
                  LR: float = 10.0) -> FatigueParameters:
        """Frey-Law et al. (2012) F and R of ``joint`` (ankle, knee, trunk, shoulder, elbow,
        grip, general)."""
        if joint not in JOINT_FATIGUE_PARAMETERS:
            raise InputError(f"joint {joint!r} has no published fatigue parameters; expected "
                             f"one of {', '.join(JOINT_FATIGUE_PARAMETERS)}.")
        F, R = JOINT_FATIGUE_PARAMETERS[joint]
        return cls(F=F, R=R, r=r, LD=LD, LR=LR, joint=joint)

    @property
    def sustainable_load(self) -> float:
        """TL* = R/(F + R): the largest fraction of MVC that can be held indefinitely."""
        return self.R / (self.F + self.R)


def _parameters(joint: str | FatigueParameters) -> FatigueParameters:
    return joint if isinstance(joint, FatigueParameters) else FatigueParameters.for_joint(joint)


def _fraction(value: Any, name: str = "target_load_fraction") -> np.ndarray:
    x = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(x)) or np.any(x < 0) or np.any(x > 1):
        raise InputError(f"{name} must lie in [0, 1] (fraction of MVC); got values from "
                         f"{np.nanmin(x):g} to {np.nanmax(x):g}.")
    return x


def endurance_time(target_load_fraction: Any, joint: str | FatigueParameters = "general"
                   ) -> Any:
    """Maximum endurance time [s] of a sustained isometric load by the 3CC model's closed form.

    Args:
        target_load_fraction: Load as a fraction of MVC, 0–1 (scalar or array).
        joint: A joint region (see :data:`JOINT_FATIGUE_PARAMETERS`) or parameters.

    Returns:
        ET [s]; ``inf`` at or below the sustainable load R/(F + R) (and at TL = 0).
    """
    p = _parameters(joint)
    tl = _fraction(target_load_fraction)
    with np.errstate(divide="ignore", invalid="ignore"):
        arg = 1.0 - p.R * (1.0 - tl) / (p.F * tl)
        et = np.where(arg > 0, -np.log(np.where(arg > 0, arg, 1.0)) / p.R, np.inf)
    return et.item() if et.ndim == 0 else et


def power_endurance_time(target_load_fraction: Any, joint: str = "general") -> Any:
    """Endurance time [s] from the Frey-Law & Avin (2010) power model ET = b0 · f^b1."""
    if joint not in ENDURANCE_POWER_MODELS:
        raise InputError(f"joint {joint!r} has no power endurance model; expected one of "
                         f"{', '.join(ENDURANCE_POWER_MODELS)}.")
    b0, b1 = ENDURANCE_POWER_MODELS[joint]
    f = _fraction(target_load_fraction)
    with np.errstate(divide="ignore"):
        et = b0 * np.power(f, b1)
    return et.item() if np.ndim(et) == 0 else et


def rohmert_endurance_time(target_load_fraction: Any, *, form: str = "polynomial") -> Any:
    """Rohmert's (1960, 1973) endurance curve [s]; unlimited (``inf``) at or below 15 % MVC.

    ``polynomial``: MET [min] = −1.5 + 2.1/f − 0.6/f² + 0.1/f³ (the form usually quoted from
    Rohmert 1973); ``power``: E [s] = 1236.5/(%MVC − 15)^0.618 − 72.5 (the fit used by
    Hincapié-Ramos et al. 2014). Both are secondary restatements of Rohmert's curve.
    """
    f = _fraction(target_load_fraction)
    if form not in ("polynomial", "power"):
        raise InputError(f"form = {form!r} is not allowed; expected polynomial or power.")
    with np.errstate(divide="ignore", invalid="ignore"):
        if form == "polynomial":
            et = 60.0 * (-1.5 + 2.1 / f - 0.6 / f ** 2 + 0.1 / f ** 3)
        else:
            et = 1236.5 / np.power(100.0 * f - 15.0, 0.618) - 72.5
    et = np.where(f > 0.15, et, np.inf)
    return et.item() if et.ndim == 0 else et


# ---------------------------------------------------------------------- simulation
def _step(tl: np.ndarray, x: np.ndarray, rates: dict[str, np.ndarray],
          dt: float) -> np.ndarray:
    """One backward-Euler step of every joint (vectorised), in closed form.

    Modes 1 and 3 (C = g (TL − M_A), g = L_D or L_R): M_A decouples,
    M_A⁺ = (M_A + dt g TL)/(1 + dt (g + F)), then M_F⁺ = (M_F + dt F M_A⁺)/(1 + dt R).
    Mode 2 (C = L_D M_R, with M_R = 1 − M_A − M_F): a 2×2 system solved by Cramer's rule.
    M_R⁺ = 1 − M_A⁺ − M_F⁺ (the backward-Euler matrix has zero column sums, so this is the
    same solution and keeps the sum at 1).
    """
    F, LD, LR = rates["F"], rates["LD"], rates["LR"]
    R = np.where(tl <= 0.0, rates["R_rest"], rates["R"])
    ma, mr, mf = x[:, 0], x[:, 1], x[:, 2]
    recruit = ma < tl
    limited = recruit & (mr <= tl - ma)
    g = np.where(recruit, LD, LR)
    ma1 = (ma + dt * g * tl) / (1.0 + dt * (g + F))
    mf1 = (mf + dt * F * ma1) / (1.0 + dt * R)
    if np.any(limited):
        a11, a12 = 1.0 + dt * (F + LD), dt * LD
        a21, a22 = -dt * F, 1.0 + dt * R
        b1, b2 = ma + dt * LD, mf
        det = a11 * a22 - a12 * a21
        ma2 = (b1 * a22 - a12 * b2) / det
        mf2 = (a11 * b2 - a21 * b1) / det
        ma1 = np.where(limited, ma2, ma1)
        mf1 = np.where(limited, mf2, mf1)
    out = np.empty_like(x)
    out[:, 0] = np.maximum(ma1, 0.0)
    out[:, 2] = np.maximum(mf1, 0.0)
    out[:, 1] = np.maximum(1.0 - out[:, 0] - out[:, 2], 0.0)
    return out / out.sum(axis=1, keepdims=True)


@dataclass(frozen=True)
class FatigueHistory:
    """Time history of the three compartments for one or more joints.

    Attributes:
        times: (nt,) [s].
        names: Joint (or DOF) names, one per column.
        target_load: (nt, nj) fraction of MVC (clipped to [0, 1]).
        active, resting, fatigued: M_A, M_R, M_F (nt, nj), fractions of the pool.
        residual_capacity: M_A + M_R (nt, nj), the fraction of MVC still available.
        time_to_failure: Per joint, the first time [s] the residual capacity fell below the
            target load, or ``None``.
        overload: Per joint, whether the demand exceeded MVC (TL clipped at 1).
        parameters: The rates used per joint.
    """

    times: np.ndarray
    names: tuple[str, ...]
    target_load: np.ndarray
    active: np.ndarray
    resting: np.ndarray
    fatigued: np.ndarray
    residual_capacity: np.ndarray
    time_to_failure: tuple[float | None, ...]
    overload: tuple[bool, ...]
    parameters: tuple[FatigueParameters, ...]

    def to_dict(self) -> dict[str, Any]:
        return {"times": self.times.tolist(), "names": list(self.names),
                "target_load": self.target_load.tolist(), "active": self.active.tolist(),
                "resting": self.resting.tolist(), "fatigued": self.fatigued.tolist(),
                "residual_capacity": self.residual_capacity.tolist(),
                "time_to_failure": list(self.time_to_failure), "overload": list(self.overload),
                "parameters": [{"F": p.F, "R": p.R, "r": p.r, "LD": p.LD, "LR": p.LR,
                                "joint": p.joint} for p in self.parameters]}


def simulate_fatigue(times: Any, target_load: Any,
                     joints: str | FatigueParameters | Sequence[str | FatigueParameters]
                     = "general", *, names: Sequence[str] | None = None,
                     max_step: float = 0.1, initial: Sequence[float] = (0.0, 1.0, 0.0)
                     ) -> FatigueHistory:
    """Integrate the three-compartment model for target-load histories.

    Args:
        times: Sample times (nt,) [s], increasing.
        target_load: Target loads (nt,) or (nt, nj), fraction of MVC; linear between samples.
            Values above 1 are clipped to 1 and reported in ``overload``.
        joints: One joint region / :class:`FatigueParameters`, or one per column.
        names: Column labels (default the joint names).
        max_step: Largest integration step [s] (the samples are subdivided).
        initial: Initial (M_A, M_R, M_F), summing to 1.

    Returns:
        A :class:`FatigueHistory` at the sample times.

    Raises:
        InputError: non-increasing times, bad shapes, negative loads.
    """
    t = np.asarray(times, dtype=float)
    tl = np.asarray(target_load, dtype=float)
    if t.ndim != 1 or t.size < 2 or np.any(np.diff(t) <= 0):
        raise InputError("times must be an increasing 1-D array of at least two samples [s].")
    if tl.ndim == 1:
        tl = tl[:, None]
    if tl.shape[0] != t.size:
        raise InputError(f"target_load has {tl.shape[0]} samples; times has {t.size}.")
    if not np.all(np.isfinite(tl)) or np.any(tl < 0):
        raise InputError("target_load must be finite and ≥ 0 (fraction of MVC).")
    nj = tl.shape[1]
    if isinstance(joints, (str, FatigueParameters)):
        params = [_parameters(joints)] * nj
    else:
        params = [_parameters(j) for j in joints]
        if len(params) != nj:
            raise InputError(f"{len(params)} joints given for {nj} target-load columns.")
    labels = tuple(names) if names is not None else tuple(p.joint or f"joint{k}"
                                                          for k, p in enumerate(params))
    x0 = np.asarray(initial, dtype=float)
    if x0.shape != (3,) or np.any(x0 < 0) or abs(x0.sum() - 1.0) > 1e-9:
        raise InputError(f"initial = {tuple(initial)} must be three fractions (M_A, M_R, M_F) "
                         "summing to 1.")
    overload = tuple(bool(v) for v in np.any(tl > 1.0, axis=0))
    tl = np.minimum(tl, 1.0)
    rates = {"F": np.array([q.F for q in params]), "R": np.array([q.R for q in params]),
             "R_rest": np.array([q.r * q.R for q in params]),
             "LD": np.array([q.LD for q in params]), "LR": np.array([q.LR for q in params])}
    x = np.tile(x0, (nj, 1))
    out = np.empty((t.size, nj, 3))
    out[0] = x
    failure: list[float | None] = [None] * nj
    if np.any(x[:, 0] + x[:, 1] < tl[0] - 1e-12):
        for j in np.nonzero(x[:, 0] + x[:, 1] < tl[0] - 1e-12)[0]:
            failure[j] = float(t[0])
    failed_yet = np.array([f is not None for f in failure])
    for k in range(t.size - 1):
        dt_total = t[k + 1] - t[k]
        n_sub = max(1, math.ceil(dt_total / max_step - 1e-9))
        dt = dt_total / n_sub
        for s in range(n_sub):
            alpha = (s + 1) / n_sub
            tl_now = (1 - alpha) * tl[k] + alpha * tl[k + 1]
            x = _step(tl_now, x, rates, dt)
            failed = (x[:, 0] + x[:, 1] < tl_now - 1e-9) & ~failed_yet
            if np.any(failed):
                for j in np.nonzero(failed)[0]:
                    failure[j] = float(t[k] + (s + 1) * dt)
                failed_yet = failed_yet | failed
        out[k + 1] = x
    return FatigueHistory(times=t, names=labels, target_load=tl, active=out[..., 0],
                          resting=out[..., 1], fatigued=out[..., 2],
                          residual_capacity=out[..., 0] + out[..., 1],
                          time_to_failure=tuple(failure), overload=overload,
                          parameters=tuple(params))


def held_posture_fatigue(target_load_fraction: float, duration: float,
                         joint: str | FatigueParameters = "general", *, step: float = 0.1
                         ) -> FatigueHistory:
    """Fatigue while holding a constant load for ``duration`` [s] (a held posture)."""
    if not duration > 0:
        raise InputError(f"duration = {duration!r} s is out of range; allowed > 0 s.")
    tl = float(_fraction(target_load_fraction))
    n = max(2, math.ceil(duration / step) + 1)
    times = np.linspace(0.0, duration, n)
    return simulate_fatigue(times, np.full(n, tl), joint, max_step=step)


def fatigue_from_torques(times: Any, tau: Any, dof_names: Sequence[str], *,
                         mvc: Mapping[str, float] | None = None, sex: str = "male",
                         norms: Sequence[Any] | None = None, max_step: float = 0.1,
                         rest_recovery: float = 1.0, source: str = "the motion"
                         ) -> FatigueHistory:
    """Fatigue of each joint over a motion, with target load |τ|/MVC.

    Args:
        times: Frame times (nt,) [s].
        tau: Joint torques (nt, n_dof) [N·m] in ``dof_names`` order.
        dof_names: DOF names of the columns.
        mvc: ``{dof_name: MVC [N·m]}``; by default the strength norms' means
            (:data:`vitruvian.ergonomics.strength.DEFAULT_STRENGTH_NORMS`) for the direction
            the torque acts in, for the DOFs that have one.
        sex: Population of the default norms.
        norms: Strength norms (default the package's).
        max_step: Integration step [s].
        rest_recovery: 3CC-r multiplier r (1 = 3CC).
        source: Name of the input for messages.

    Raises:
        InputError: no torques (all zero), no DOF with an MVC, bad shapes.
    """
    from vitruvian.ergonomics.strength import DEFAULT_STRENGTH_NORMS, JOINT_DIRECTIONS

    t = np.asarray(times, dtype=float)
    torques = np.asarray(tau, dtype=float)
    if torques.ndim != 2 or torques.shape != (t.size, len(dof_names)):
        raise InputError(f"tau has shape {torques.shape}; expected ({t.size}, {len(dof_names)}) "
                         "joint torques [N·m] (frames × DOFs).")
    if not np.any(np.abs(torques) > 0):
        raise InputError(f"{source} has no joint torques; re-run 'vitruvian motion' (which "
                         "writes them) or give the torques (frames × DOFs, N·m).")
    names = list(dof_names)
    columns, labels, params = [], [], []
    if mvc is not None:
        for dof, value in mvc.items():
            if dof not in names:
                raise InputError(f"mvc names DOF {dof!r}, which the motion does not have.")
            if not value > 0:
                raise InputError(f"mvc[{dof!r}] = {value!r} N·m; allowed > 0.")
            region = next((STRENGTH_JOINT_REGION[j] for j, (pat, _, _) in
                           JOINT_DIRECTIONS.items() if dof in
                           (pat.format(side="right"), pat.format(side="left"))), "general")
            columns.append(np.abs(torques[:, names.index(dof)]) / value)
            labels.append(dof)
            params.append(FatigueParameters.for_joint(region, r=rest_recovery))
    else:
        table = {(n.joint, n.direction): n for n in (norms or DEFAULT_STRENGTH_NORMS)
                 if n.sex == sex}
        for joint, (pattern, positive, negative) in JOINT_DIRECTIONS.items():
            sides = ("",) if "{side}" not in pattern else ("right", "left")
            for side in sides:
                dof = pattern.format(side=side)
                pos, neg = table.get((joint, positive)), table.get((joint, negative))
                if dof not in names or (pos is None and neg is None):
                    continue
                col = torques[:, names.index(dof)]
                mean = np.where(col >= 0, pos.mean_Nm if pos else np.nan,
                                neg.mean_Nm if neg else np.nan)
                load = np.where(np.isfinite(mean), np.abs(col) / np.where(
                    np.isfinite(mean), mean, 1.0), 0.0)
                columns.append(load)
                labels.append(dof)
                params.append(FatigueParameters.for_joint(STRENGTH_JOINT_REGION[joint],
                                                          r=rest_recovery))
    if not columns:
        raise InputError(f"no DOF of {source} has a maximal voluntary moment; give mvc="
                         "{dof: N·m}.")
    return simulate_fatigue(t, np.stack(columns, axis=1), params, names=labels,
                            max_step=max_step)


def fatigue_from_motion(motion: Any, **kwargs: Any) -> FatigueHistory:
    """:func:`fatigue_from_torques` of a motion (:class:`vitruvian.motion.MotionResult` or the
    :class:`~vitruvian.io.motion_file.MotionData` of a motion file: ``times``, ``tau`` and
    ``dof_names``)."""
    tau = getattr(motion, "tau", None)
    names = getattr(motion, "dof_names", None)
    times = getattr(motion, "times", None)
    if tau is None or names is None or times is None:
        raise InputError("this motion has no joint torques; re-run 'vitruvian motion' (which "
                         "writes them) or give the torques to fatigue_from_torques.")
    kwargs.setdefault("source", "this motion file")
    return fatigue_from_torques(times, tau, names, **kwargs)


__all__ = [
    "ENDURANCE_POWER_MODELS",
    "JOINT_FATIGUE_PARAMETERS",
    "REPORTED_RMS_ERROR_S",
    "FatigueHistory",
    "FatigueParameters",
    "endurance_time",
    "fatigue_from_motion",
    "fatigue_from_torques",
    "held_posture_fatigue",
    "power_endurance_time",
    "rohmert_endurance_time",
    "simulate_fatigue",
]
