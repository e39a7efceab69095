"""Forward kinematics, Jacobians and centre of mass: one code path for numbers and symbols.

Every function takes ``(model, q)`` where ``q`` is either a numpy array of shape
``(..., n_dof)`` — any number of leading batch dimensions — or a CasADi ``SX``/``MX`` column of
length ``n_dof``; the result has the matching kind. Poses are ``T_world_<frame>`` (4×4
homogeneous, the pose of the frame in the world), positions are [m] in the world frame
(x anterior, y left, z up).

>>> import numpy as np, vitruvian as vt
>>> model = vt.Model.from_anthropometry()
>>> tip = vt.kinematics.position(model, model.neutral, "right_index_tip")
>>> tip.shape
(3,)
"""

from vitruvian.kinematics.forward import (
    Kinematics,
    center_of_mass,
    com_jacobian,
    landmark_positions,
    orientation,
    orientation_jacobian,
    position,
    position_jacobian,
    segment_pose,
    segment_poses,
)

__all__ = [
    "Kinematics",
    "center_of_mass",
    "com_jacobian",
    "landmark_positions",
    "orientation",
    "orientation_jacobian",
    "position",
    "position_jacobian",
    "segment_pose",
    "segment_poses",
]
