"""File formats: model JSON, posture JSON, URDF (one module per format)."""

from vitruvian.io.model_file import (
    load_model,
    model_from_dict,
    model_to_dict,
    read_json,
    save_model,
    write_json,
)
from vitruvian.io.posture_file import posture_from_dict, posture_to_dict, read_posture, write_posture
from vitruvian.io.urdf import to_urdf, write_urdf

__all__ = ["load_model", "save_model", "model_to_dict", "model_from_dict", "read_json",
           "write_json", "read_posture", "write_posture", "posture_from_dict", "posture_to_dict",
           "to_urdf", "write_urdf"]
