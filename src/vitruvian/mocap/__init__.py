"""Motion capture: marker sets, subject scaling and marker-based inverse kinematics.

Marker trials are read by :mod:`vitruvian.io` (C3D, TRC, Vicon CSV, OpenSim storage). Here:

* :class:`MarkerIK`: the per-frame weighted least-squares solver (exact derivatives, joint
  limits, warm starts, compiled), shared by vitruvian's model and OpenSim models;
* :func:`run_ik_setup`: OpenSim's IK setup files on ``.osim`` models, written as OpenSim does;
* :func:`read_marker_set`, :func:`scale_to_static`, :func:`marker_ik`: marker sets, subject
  scaling from a static trial and marker IK on vitruvian's model.
"""

from vitruvian.mocap.ik import MarkerIKResult, marker_ik
from vitruvian.mocap.markerset import MarkerSet, read_marker_set, shipped_marker_sets
from vitruvian.mocap.osim_ik import OsimIKResult, read_ik_setup, run_ik_setup
from vitruvian.mocap.scaling import ScaledSubject, load_subject, save_subject, scale_to_static
from vitruvian.mocap.solver import FrameSolution, MarkerIK, TrialSolution

__all__ = [
           "FrameSolution",
           "MarkerIK",
           "MarkerIKResult",
           "MarkerSet",
           "OsimIKResult",
           "ScaledSubject",
           "TrialSolution",
           "load_subject",
           "marker_ik",
           "read_ik_setup",
           "read_marker_set",
           "run_ik_setup",
           "save_subject",
           "scale_to_static",
           "shipped_marker_sets",
]
