"""The human model: immutable :class:`Model` (DH skeleton, segments, landmarks) and :class:`State`."""

from vitruvian.model.dh import AxisLine, DHParameters, chain_to_dh, dh_matrix
from vitruvian.model.model import Dof, Landmark, Model, Segment, State

__all__ = ["Model", "State", "Dof", "Segment", "Landmark", "AxisLine", "DHParameters",
           "chain_to_dh", "dh_matrix"]
