r"""Human-like posture measure: Santos discomfort with a moving shoulder girdle.

The discomfort of Yang et al. (2004) and Abdel-Malek & Arora (2013, Eqs. 3.13–3.16, Table 3.3)
weights the clavicle 10⁸ against 1 for the arm, which locks the shoulder girdle: to reach far
the model straightens the elbow, where people keep it bent and carry the shoulder forward and
up with the girdle (measured on the UE-ADL reaches, docs/validation.md). This measure keeps
everything of the discomfort except the girdle:

.. math::

    f(q) = \frac{1}{\lambda}\left\{\frac{1}{G}\sum_{i} \gamma_i\left[(1-\alpha)\,
           (\Delta q_i^{N})^2 + \alpha\,(\Delta q_i^{0})^2\right]
           + \sum_i \lambda_i (QU_i + QL_i)\right\}

* :math:`\Delta q_i^{N} = (q_i - r_i(q))/(q_i^U - q_i^L)`: the normalised displacement from
  the reference :math:`r_i`, which is the neutral posture for every DOF except the clavicle
  elevation, whose reference follows the scapulohumeral rhythm: the clavicle elevates with
  the humerothoracic elevation :math:`\theta_{HT}` (the angle between the humerus and the
  thorax's downward axis), :math:`r = k_e\,\theta_{HT}`. Inman, Saunders & Abbott (1944,
  J Bone Joint Surg 26:1–30) first described the girdle's share of arm elevation; the slope
  k_e = 0.17 is the mean of the least-squares slopes of clavicle elevation against humeral
  elevation in the four thoracoscapular-model arm raises (flexion and abduction, with and
  without 2 kg: 0.142–0.208) of Belli et al. (2023, PLOS ONE 18:e0295003; model of Seth et
  al. 2019, Front Neurorobot 13:90), measured in docs/validation.md. The clavicle protraction
  may follow it too, :math:`r = k_p\,\theta_{HT}` (``protraction_rhythm``; default 0, the
  neutral reference): the same data give k_p = −0.168, a retraction
  (:data:`THORACOSCAPULAR_PROTRACTION_RHYTHM`), which docs/validation.md measured as a
  candidate and did not adopt (it generalises worse across the two reach tasks).
* :math:`\Delta q_i^{0} = (q_i - q_i^0)/(q_i^U - q_i^L)`: the displacement from the initial
  posture (the Santos effort measure), with share α: people change a posture they hold no
  more than they need to (posture-based motion planning, Rosenbaum et al. 2001, Psychol Rev
  108:709–734).
* γ_i: the Table 3.3 region weights (spine 10⁴, arm 1 ...) except the clavicle DOFs, which
  get ``girdle_weight`` instead of 10⁸.
* QU, QL: the Marler joint-limit penalties of the discomfort, weighted λ_i = λ
  (``limit_weight``) except the clavicle DOFs (``girdle_limit_weight``, calibrated default
  0: the model's clavicle range is the sternoclavicular joint's, narrower than the girdle's
  whole motion, so its end is not a joint end people avoid); G = 10⁶. The overall 1/λ
  changes no posture; it keeps the values on the discomfort's scale.

``girdle_weight``, α and λ are the three calibrated parameters (docs/validation.md: on the
forward and across reaches of one subject, with leave-one-trial-out and leave-one-task-out
errors). With ``girdle_weight=1e8``, ``elevation_rhythm=0``, α = 0, λ = 1 and
``girdle_limit_weight=None`` this *is* the discomfort.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import casadi
import numpy as np

from vitruvian import _backend as B
from vitruvian.errors import ProblemError
from vitruvian.kinematics import Kinematics
from vitruvian.measures.core import (
    DISCOMFORT_G,
    _select,
    _sum,
    discomfort_region_weight,
    joint_limit_penalty,
)
from vitruvian.model import Model

#: Calibrated girdle weight γ_g (the clavicle DOFs' region weight; Santos: 1e8, arm: 1).
HUMAN_LIKE_GIRDLE_WEIGHT = 3.0
#: Calibrated share α of the displacement from the initial posture.
HUMAN_LIKE_INITIAL_SHARE = 0.0
#: Weight λ of the Marler joint-limit penalties (discomfort: 1).
HUMAN_LIKE_LIMIT_WEIGHT = 1.0e3
#: Weight of the clavicle DOFs' joint-limit penalties (None: as ``limit_weight``).
HUMAN_LIKE_GIRDLE_LIMIT_WEIGHT: float | None = 0.0
#: Clavicle elevation per humerothoracic elevation [rad/rad] (thoracoscapular data, above).
HUMAN_LIKE_ELEVATION_RHYTHM = 0.17
#: Clavicle protraction per humerothoracic elevation in the default [rad/rad]: none (the
#: reference is neutral); docs/validation.md measures the candidate below.
HUMAN_LIKE_PROTRACTION_RHYTHM = 0.0
#: Clavicle protraction per humeral elevation in the thoracoscapular arm raises [rad/rad]:
#: the mean of the least-squares slopes of ``clav_prot`` against ``shoulder_elv`` below 120°
#: (flexion −0.129 and −0.192 with 2 kg, abduction −0.173 and −0.178; Belli et al. 2023,
#: PLOS ONE 18:e0295003): the clavicle *retracts* as the arm rises, as Ludewig et al. (2009,
#: J Bone Joint Surg Am 91:378–389) measured in every plane of elevation.
THORACOSCAPULAR_PROTRACTION_RHYTHM = -0.168


def humerothoracic_elevation(model: Model, q: Any, side: str = "right") -> Any:
    """Humerothoracic elevation θ_HT [rad]: the angle between the humerus (shoulder → elbow
    centre) and the upper thorax's downward axis (0 with the arm hanging, π/2 horizontal).

    Args:
        q: Joint values (..., n_dof) [rad] or a CasADi column.
        side: ``"right"`` or ``"left"``.
    """
    kin = Kinematics(model, q)
    humerus = kin.position(f"{side}_elbow") - kin.position(f"{side}_shoulder")
    R = kin.orientation("upper_thorax")
    down = -B.column(R, 2)
    if B.is_symbolic(humerus):
        across = casadi.cross(humerus, down)
        return casadi.atan2(casadi.sqrt(casadi.sumsqr(across) + 1e-12), casadi.dot(humerus, down))
    across = np.cross(humerus, down)
    return np.arctan2(np.linalg.norm(across, axis=-1), np.sum(humerus * down, axis=-1))


def _reference(model: Model, q: Any, idx: np.ndarray, elevation_rhythm: float,
               protraction_rhythm: float = 0.0) -> Any:
    """Per selected DOF the displacement reference: neutral, or the rhythm for the clavicle
    elevation and protraction (numeric (..., k) or a CasADi column)."""
    neutral = model.neutral[idx]
    rhythm = {}
    selected = set(idx.tolist())
    for side in ("right", "left"):
        slopes = {f"{side}_clavicle_elevation": elevation_rhythm,
                  f"{side}_clavicle_protraction": protraction_rhythm}
        wanted = {name: k for name, k in slopes.items()
                  if k != 0.0 and name in model.dof_names and model.dof_index(name) in selected}
        if wanted:
            elevation = humerothoracic_elevation(model, q, side)
            for name, k in wanted.items():
                rhythm[model.dof_index(name)] = k * elevation
    if B.is_symbolic(q):
        return casadi.vertcat(*[rhythm[int(i)] if int(i) in rhythm else float(neutral[k])
                                for k, i in enumerate(idx)])
    q = np.asarray(q, dtype=float)
    reference = np.broadcast_to(neutral, q.shape[:-1] + (len(idx),)).copy()
    for k, i in enumerate(idx):
        if int(i) in rhythm:
            reference[..., k] = rhythm[int(i)]
    return reference


def human_like(model: Model, q: Any, q_initial: Any = None, *,
               girdle_weight: float = HUMAN_LIKE_GIRDLE_WEIGHT,
               initial_share: float = HUMAN_LIKE_INITIAL_SHARE,
               elevation_rhythm: float = HUMAN_LIKE_ELEVATION_RHYTHM,
               protraction_rhythm: float = HUMAN_LIKE_PROTRACTION_RHYTHM,
               limit_weight: float = HUMAN_LIKE_LIMIT_WEIGHT,
               girdle_limit_weight: float | None = HUMAN_LIKE_GIRDLE_LIMIT_WEIGHT,
               dofs: Sequence[int] | None = None) -> Any:
    r"""The human-like posture measure (module docstring): discomfort with the shoulder
    girdle weighted ``girdle_weight``, the clavicle elevation referred to the scapulohumeral
    rhythm, and a share ``initial_share`` of the displacement from ``q_initial``.

    Args:
        q: Joint values (..., n_dof) [rad] or CasADi.
        q_initial: The initial posture (n_dof,) [rad]; default neutral (then α has no effect
            on the value).
        girdle_weight: γ of the clavicle DOFs (> 0; Santos 1e8).
        initial_share: α in [0, 1].
        elevation_rhythm: k_e, clavicle elevation per humerothoracic elevation [rad/rad].
        protraction_rhythm: k_p, clavicle protraction per humerothoracic elevation
            [rad/rad] (default 0: the reference is neutral; the thoracoscapular raises give
            −0.17, a retraction, see :data:`THORACOSCAPULAR_PROTRACTION_RHYTHM`).
        limit_weight: λ, the weight of the joint-limit penalties (discomfort: 1).
        girdle_limit_weight: λ of the clavicle DOFs' limit penalties (default ``None``: the
            same as ``limit_weight``).
        dofs: DOF indices to sum over (default all; posture problems use the free DOFs).

    Returns:
        The dimensionless measure (...,) or a CasADi scalar.
    """
    if not girdle_weight > 0:
        raise ProblemError(f"girdle_weight must be positive; got {girdle_weight!r}.")
    if not 0.0 <= initial_share <= 1.0:
        raise ProblemError(f"initial_share must be within [0, 1]; got {initial_share!r}.")
    x, idx = _select(model, q, dofs)
    x0, _ = _select(model, model.neutral if q_initial is None else q_initial, idx)
    span = model.upper[idx] - model.lower[idx]
    gamma = np.array([girdle_weight if "clavicle" in model.dofs[int(i)].joint
                      else discomfort_region_weight(model, int(i)) for i in idx])
    reference = _reference(model, q, idx, float(elevation_rhythm),
                           float(protraction_rhythm))
    from_reference = ((x - reference) / span) ** 2
    from_initial = ((x - x0) / span) ** 2
    displacement = gamma * ((1.0 - initial_share) * from_reference
                            + initial_share * from_initial) / DISCOMFORT_G
    girdle = np.array(["clavicle" in model.dofs[int(i)].joint for i in idx])
    lam = np.where(girdle, limit_weight if girdle_limit_weight is None else girdle_limit_weight,
                   limit_weight)
    # divided by λ: the same minimiser, and values on the discomfort's scale (each limit
    # penalty between 0 and 1), so G stays the solver's scale and the closest-posture
    # problem of an unreachable target is weighted as for the discomfort
    if not limit_weight > 0:
        raise ProblemError(f"limit_weight must be positive; got {limit_weight!r}.")
    return _sum((displacement + lam * joint_limit_penalty(model, q, dofs=idx)) / limit_weight)


__all__ = ["HUMAN_LIKE_ELEVATION_RHYTHM", "HUMAN_LIKE_GIRDLE_LIMIT_WEIGHT",
           "HUMAN_LIKE_GIRDLE_WEIGHT", "HUMAN_LIKE_INITIAL_SHARE", "HUMAN_LIKE_LIMIT_WEIGHT",
           "HUMAN_LIKE_PROTRACTION_RHYTHM", "THORACOSCAPULAR_PROTRACTION_RHYTHM", "human_like",
           "humerothoracic_elevation"]
