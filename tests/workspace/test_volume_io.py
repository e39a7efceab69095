"""Volume writers: NRRD round trip, VTI structure, slice orientation, meshes."""

import xml.etree.ElementTree as ET

import numpy as np
import pytest

from vitruvian.errors import InputError
from vitruvian.io.volume import read_nrrd, slice_images, write_mesh, write_nrrd, write_vti


def test_nrrd_roundtrip(tmp_path):
    vol = np.random.default_rng(0).integers(0, 255, (4, 5, 6)).astype(np.uint8)
    arr, header = read_nrrd(write_nrrd(tmp_path / "v.nrrd", vol, spacing=0.05,
                                       origin=(0.1, -0.2, 0.9)))
    np.testing.assert_array_equal(arr, vol)
    assert header["sizes"] == "4 5 6" and "0.05" in header["space directions"]


def test_vti_is_valid_xml(tmp_path):
    vol = np.arange(24, dtype=np.float32).reshape(2, 3, 4)
    root = ET.parse(write_vti(tmp_path / "v.vti", {"a": vol, "b": vol.astype(np.uint8)},
                              spacing=0.1, origin=(0, 0, 0))).getroot()
    img = root.find("ImageData")
    assert img.get("WholeExtent") == "0 1 0 2 0 3"
    arrays = img.findall(".//DataArray")
    values = np.array(arrays[0].text.split(), float)
    np.testing.assert_array_equal(values, vol.transpose(2, 1, 0).ravel())   # x fastest


def test_slice_orientation():
    g = np.zeros((3, 4, 5), np.uint8)
    g[2, 3, 4] = 200                                   # x max, y max, z max
    a = np.full_like(g, 255)
    xy = slice_images(g, a, "xy")
    assert len(xy) == 5 and xy[4].shape == (4, 3, 2)
    assert xy[4][0, 2, 0] == 200                       # top-right: y up, x right
    assert len(slice_images(g, a, "xz")) == 4 and len(slice_images(g, a, "yz")) == 3
    with pytest.raises(InputError, match="plane"):
        slice_images(g, a, "xw")


def test_mesh_suffix(tmp_path):
    with pytest.raises(InputError, match="suffix"):
        write_mesh(tmp_path / "m.fbx", np.zeros((3, 3)), np.array([[0, 1, 2]]))
