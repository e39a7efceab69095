r"""Measures of a motion.

Any :class:`vitruvian.measures.Measure` works in a motion problem: a posture measure
(:class:`~vitruvian.posture.Discomfort`, ...) is averaged over the time steps (the sum of
Abdel-Malek et al. 2006, §4, divided by ts, so weights mean the same as in a posture problem).

A :class:`MotionMeasure` is a time integral :math:`\int_0^T f\,dt` (trapezoidal over the time
steps) of an integrand that may read the joint rates and torques of the step
(:class:`~vitruvian.motion.steps.MotionContext`). Written as a residual :math:`f = \|r\|^2`, the
motion solver uses the Gauss–Newton curvature :math:`2 J_r^\top J_r` for it.
:class:`TorqueEffort`, the dynamic effort of predictive dynamics (Kim et al. 2006), is one.

A motion measure written in a few lines (the squared joint accelerations):

>>> import casadi
>>> from dataclasses import dataclass
>>> from typing import ClassVar
>>> @dataclass(frozen=True)
... class Acceleration(MotionMeasure):
...     name: ClassVar[str] = "acceleration"
...     def residual(self, context):
...         return casadi.vertcat(*[context.ddq[int(i)] for i in context.free])
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import casadi
import numpy as np

from vitruvian import _backend as B
from vitruvian.measures.core import Measure
from vitruvian.model import Model
from vitruvian.motion.steps import MotionContext

__all__ = ["MotionMeasure", "TorqueEffort"]


@dataclass(frozen=True)
class MotionMeasure(Measure):
    r"""Base of a measure of a whole motion, :math:`\int_0^T f(\text{step})\,dt`.

    Implement :meth:`residual` (then :math:`f = \|r\|^2` and the solver uses Gauss–Newton
    curvature) or :meth:`integrand` (exact curvature, convexified per step). In a posture
    problem (:meth:`value`) the integrand is taken at rest: q̇ = q̈ = 0.
    """

    def residual(self, context: MotionContext) -> Any:
        """The residual r whose squared norm is the integrand (a CasADi column, or numbers
        (..., k)); None: the measure has no least-squares form (give :meth:`integrand`)."""
        return None

    def integrand(self, context: MotionContext) -> Any:
        """The integrand f at one step (a CasADi scalar, or numbers (...,))."""
        r = self.residual(context)
        if r is None:
            raise NotImplementedError(f"{type(self).__name__} gives neither residual() nor "
                                      f"integrand().")
        return casadi.sumsqr(r) if B.is_symbolic(r) else np.sum(np.asarray(r) ** 2, axis=-1)

    def value(self, model: Model, q: Any, *, dofs: Any, q_initial: Any, look_at: Any) -> Any:
        """The integrand of a posture held still (static: q̇ = q̈ = 0, gravity, no loads)."""
        return self.integrand(MotionContext.at_rest(model, q, free=dofs))


@dataclass(frozen=True)
class TorqueEffort(MotionMeasure):
    r"""Time integral of the squared joint torques of the free DOFs,
    :math:`\int_0^T \sum_i \tau_i^2\,dt` [N²·m²·s], or with ``normalised`` the
    dimensionless-rate :math:`\int_0^T \sum_i (\tau_i/\tau_i^{max})^2\,dt` [s] (DEFAULT
    variant, docs/assumptions.md). Trapezoidal quadrature over the time steps.

    Args:
        weight: > 0.
        normalised: Divide each torque by the joint's strength limit (the problem's
            ``torque_limits``; DOFs without a limit use 100 N·m).
    """

    weight: float = 1.0
    normalised: bool = False
    name: ClassVar[str] = "torque"

    def residual(self, context: MotionContext) -> Any:
        return context.joint_torques(normalised=self.normalised)
