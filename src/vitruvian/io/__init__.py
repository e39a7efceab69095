"""File formats, one module per format: model JSON, posture JSON, motion JSON, BVH, URDF,
glTF (:mod:`~vitruvian.io.gltf`), marker trials (C3D, TRC, Vicon CSV), OpenSim storage files,
meshes and volumes (:mod:`~vitruvian.io.mesh_files`, :mod:`~vitruvian.io.volume`), and the
atomic file writes every writer uses (:mod:`~vitruvian.io.atomic`).

The package exports the readers and writers a user calls; the rest stays in its format's module:
``to_*``/``*_to_dict`` conversions, the single-format marker readers and writers
(:mod:`~vitruvian.io.markers`, which :func:`read_markers` dispatches to), JSON helpers
(:mod:`~vitruvian.io.model_file`), storage writing (:mod:`~vitruvian.io.storage`).
"""

from vitruvian.io.bvh import write_bvh
from vitruvian.io.markers import MarkerTrial, read_markers
from vitruvian.io.model_file import load_model, model_from_dict, model_to_dict, save_model
from vitruvian.io.motion_file import MotionData, read_motion, write_motion
from vitruvian.io.posture_file import read_posture, write_posture
from vitruvian.io.storage import StorageTable, read_storage
from vitruvian.io.urdf import write_urdf

__all__ = [
    "MarkerTrial",
    "MotionData",
    "StorageTable",
    "load_model",
    "model_from_dict",
    "model_to_dict",
    "read_markers",
    "read_motion",
    "read_posture",
    "read_storage",
    "save_model",
    "write_bvh",
    "write_motion",
    "write_posture",
    "write_urdf",
]
