r"""Stress measures at points of a deformed muscle: Cauchy, von Mises and fibre stress.

.. math::

    \sigma = J^{-1} F S F^T, \qquad
    \sigma_{vM} = \sqrt{\tfrac32\, \mathrm{dev}\,\sigma : \mathrm{dev}\,\sigma}, \qquad
    \sigma_f = a \cdot \sigma a, \quad a = F a_0 / |F a_0|
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from vitruvian.tissue.material import (
    MuscleMaterial,
    evaluate_stress,
    green_strain_voigt,
    voigt_to_tensor,
)

Array = NDArray[np.float64]


@dataclass(frozen=True)
class StressField:
    """Kinematics and stresses at a set of points.

    Attributes:
        reference: Reference positions X, shape (n, 3) [m].
        current: Deformed positions x = X + u, shape (n, 3) [m].
        displacement: u, shape (n, 3) [m].
        cauchy: Cauchy stress σ, shape (n, 3, 3) [Pa].
        von_mises: Von Mises equivalent stress, shape (n,) [Pa].
        fibre_stress: Cauchy stress along the current fibre direction, shape (n,) [Pa].
        fibre_stretch: Fibre stretch |F a0|, shape (n,) [-].
        jacobian: Volume ratio J = det F, shape (n,) [-].
        tendon: True at tendon points, shape (n,).
        parametric: (u, v, w) of each point, shape (n, 3).
    """

    reference: Array
    current: Array
    displacement: Array
    cauchy: Array
    von_mises: Array
    fibre_stress: Array
    fibre_stretch: Array
    jacobian: Array
    tendon: NDArray[np.bool_]
    parametric: Array


def von_mises(cauchy: Array) -> Array:
    """Von Mises stress of Cauchy tensors (n, 3, 3) [Pa], shape (n,)."""
    dev = cauchy - np.trace(cauchy, axis1=1, axis2=2)[:, None, None] * np.eye(3) / 3
    return np.sqrt(1.5 * np.einsum("nij,nij->n", dev, dev))


def stress_field(points, material: MuscleMaterial, displacement: Array, activation: float,
                 *, F: Array | None = None, pressure: Array | None = None) -> StressField:
    """Evaluate stresses at the points of a :class:`~vitruvian.tissue.assembly.PointSet`.

    Args:
        points: Basis and geometry at the evaluation points.
        material: Constitutive constants.
        displacement: Control-point displacements, shape (n_dofs,) or (n_cp, 3) [m].
        activation: Activation α in [0, 1].
        F: Deformation gradients if already known, shape (n, 3, 3).
        pressure: Mean-dilatation pressure at each point [Pa]; when given, it replaces the
            pointwise volumetric stress κ (J − 1).
    """
    d = np.asarray(displacement, dtype=float).reshape(-1, 3)
    u_local = d[points.index]  # (n, a, 3)
    if F is None:
        F = np.eye(3) + np.einsum("nai,naJ->niJ", u_local, points.G)
    u = np.einsum("na,nai->ni", points.R, u_local)
    J = np.linalg.det(F)
    E = green_strain_voigt(F)
    params = material.parameters(activation, points.tendon.astype(float))
    if pressure is not None:
        params[1] = 0.0
    _, S_v = evaluate_stress(E, points.fibre, params)
    S = voigt_to_tensor(S_v)
    sigma = np.einsum("niI,nIJ,nkJ->nik", F, S, F) / J[:, None, None]
    if pressure is not None:
        sigma = sigma + np.asarray(pressure, dtype=float)[:, None, None] * np.eye(3)
    fa = np.einsum("niI,nI->ni", F, points.fibre)
    stretch = np.linalg.norm(fa, axis=1)
    a = fa / stretch[:, None]
    return StressField(
        reference=points.X,
        current=points.X + u,
        displacement=u,
        cauchy=sigma,
        von_mises=von_mises(sigma),
        fibre_stress=np.einsum("ni,nij,nj->n", a, sigma, a),
        fibre_stretch=stretch,
        jacobian=J,
        tendon=points.tendon,
        parametric=points.parametric,
    )
