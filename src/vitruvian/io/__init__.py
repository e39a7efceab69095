"""File formats, one module per format: model JSON, posture JSON, motion JSON, BVH, URDF,
glTF (:mod:`~vitruvian.io.gltf`), marker trials (C3D, TRC, Vicon CSV), OpenSim storage files,
meshes and volumes (:mod:`~vitruvian.io.mesh_files`, :mod:`~vitruvian.io.volume`), and the
atomic file writes every writer uses (:mod:`~vitruvian.io.atomic`)."""

from vitruvian.io.bvh import to_bvh, write_bvh
from vitruvian.io.markers import (
    AnalogData,
    ForcePlate,
    MarkerTrial,
    read_c3d,
    read_markers,
    read_trc,
    read_vicon_csv,
    write_marker_csv,
    write_trc,
)
from vitruvian.io.model_file import (
    load_model,
    model_from_dict,
    model_to_dict,
    read_json,
    save_model,
    write_json,
)
from vitruvian.io.motion_file import MotionData, motion_to_dict, read_motion, write_motion
from vitruvian.io.posture_file import (
    posture_from_dict,
    posture_to_dict,
    read_posture,
    write_posture,
)
from vitruvian.io.storage import StorageTable, read_storage, write_storage
from vitruvian.io.urdf import to_urdf, write_urdf

__all__ = [
    "AnalogData",
    "ForcePlate",
    "MarkerTrial",
    "MotionData",
    "StorageTable",
    "load_model",
    "model_from_dict",
    "model_to_dict",
    "motion_to_dict",
    "posture_from_dict",
    "posture_to_dict",
    "read_c3d",
    "read_json",
    "read_markers",
    "read_motion",
    "read_posture",
    "read_storage",
    "read_trc",
    "read_vicon_csv",
    "save_model",
    "to_bvh",
    "to_urdf",
    "write_bvh",
    "write_json",
    "write_marker_csv",
    "write_motion",
    "write_posture",
    "write_storage",
    "write_trc",
    "write_urdf",
]
