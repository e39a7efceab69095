"""StartLibrary without solving: files (bit-identical round trips, refusing what is not a
library), nearest neighbours against a brute-force sort, layout checks, the cache folder."""

from __future__ import annotations

import numpy as np
import pytest

from vitruvian.errors import InputError, ProblemError
from vitruvian.solvers.library import CACHE_ENV, StartLibrary, cache_folder

LAYOUT = {"n_dof": 5, "free": ["a", "b", "c", "d"], "constraints": 2,
          "parameters": [3, 0, 3, 1, 5, 0], "targets": ["tip"], "key_size": 3,
          "digest": "0123456789abcdef"}


def _library(rng, rows=40, **kwargs):
    return StartLibrary(keys=rng.uniform(-1, 1, size=(rows, 3)), x=rng.normal(size=(rows, 4)),
                        lam_g=rng.normal(size=(rows, 2)), lam_x=rng.normal(size=(rows, 4)),
                        **kwargs)


def test_save_and_load_round_trip_is_bit_identical(tmp_path, rng):
    library = _library(rng, layout=LAYOUT, neighbours=5)
    path = library.save(tmp_path / "starts.npz")
    loaded = StartLibrary.load(path)
    for name in ("keys", "x", "lam_g", "lam_x"):
        mine, theirs = getattr(library, name), getattr(loaded, name)
        assert mine.dtype == theirs.dtype and mine.tobytes() == theirs.tobytes()
    assert dict(loaded.layout or {}) == LAYOUT and loaded.neighbours == 5
    # the same library always gives the same bytes (no time stamps in the archive)
    assert loaded.to_bytes() == library.to_bytes() == path.read_bytes()
    again = loaded.save(tmp_path / "again.npz")
    assert again.read_bytes() == path.read_bytes()
    # a library made by hand (no layout) round-trips too
    plain = _library(rng)
    assert StartLibrary.load(plain.save(tmp_path / "plain.npz")).layout is None


def test_arrays_are_read_only_copies(rng):
    keys = rng.uniform(size=(3, 3))
    library = StartLibrary(keys=keys, x=np.zeros((3, 2)), lam_g=np.zeros((3, 0)),
                           lam_x=np.zeros((3, 2)))
    keys[0, 0] = 99.0
    assert library.keys[0, 0] != 99.0
    with pytest.raises(ValueError, match="read-only"):
        library.x[0, 0] = 1.0


def test_files_that_are_not_libraries_are_refused(tmp_path, rng):
    garbage = tmp_path / "garbage.npz"
    garbage.write_bytes(b"not a zip archive")
    with pytest.raises(InputError, match="garbage.npz: not a start library \\(not an .npz"):
        StartLibrary.load(garbage)
    truncated = tmp_path / "truncated.npz"
    np.savez(truncated, keys=np.zeros((2, 3)))
    truncated.write_bytes(truncated.read_bytes()[:60] + b"PK\x05\x06" + bytes(18))
    with pytest.raises(InputError, match="truncated.npz"):
        StartLibrary.load(truncated)
    other = tmp_path / "other.npz"
    np.savez(other, keys=np.zeros((2, 3)), x=np.zeros((2, 4)))
    with pytest.raises(InputError, match="not a start library \\(no 'lam_g' array\\)"):
        StartLibrary.load(other)


def test_nearest_matches_a_brute_force_sort(rng):
    library = _library(rng, rows=200)
    for query in rng.uniform(-1, 1, size=(10, 3)):
        order = np.argsort(np.linalg.norm(library.keys - query, axis=1))
        np.testing.assert_array_equal(library.nearest(query, 7), order[:7])
        assert library.nearest(query)[0] == order[0]
    assert len(library.nearest(np.zeros(3), 500)) == 200


def test_check_names_what_differs(rng):
    library = _library(rng, layout=LAYOUT)
    library.check(LAYOUT)
    library.check({**LAYOUT, "digest": "another problem's weights"})     # starts still valid
    with pytest.raises(ProblemError, match=r"free DOFs differ \(library \['a', 'b', 'c', "
                                           r"'d'\], problem \['a', 'b', 'c', 'e'\]\)"):
        library.check({**LAYOUT, "free": ["a", "b", "c", "e"]})
    with pytest.raises(ProblemError, match=r"free DOF count differs \(library 4, problem 5\)"):
        library.check({**LAYOUT, "free": ["a", "b", "c", "d", "e"]})
    with pytest.raises(ProblemError,
                       match=r"constraint row count differs \(library 2, problem 3\)"):
        library.check({**LAYOUT, "constraints": 3})
    with pytest.raises(ProblemError, match=r"parameter blocks differ"):
        library.check({**LAYOUT, "parameters": [3, 0, 3, 1, 6, 0]})
    with pytest.raises(ProblemError, match=r"target keys differ"):
        library.check({**LAYOUT, "targets": ["other_tip"]})
    with pytest.raises(ProblemError, match=r"model DOF counts differ \(library 5, problem 6\)"):
        library.check({**LAYOUT, "n_dof": 6})
    # without a recorded layout only the array shapes are checked
    _library(rng).check({**LAYOUT, "free": ["w", "x", "y", "z"]})


def test_bad_libraries_are_refused(rng):
    with pytest.raises(ProblemError, match="one row per entry"):
        StartLibrary(keys=np.zeros((3, 3)), x=np.zeros((2, 4)), lam_g=np.zeros((3, 2)),
                     lam_x=np.zeros((3, 4)))
    with pytest.raises(ProblemError, match="neighbours is 0"):
        _library(rng, neighbours=0)
    with pytest.raises(ProblemError, match="lam_x has shape"):
        StartLibrary(keys=np.zeros((3, 3)), x=np.zeros((3, 4)), lam_g=np.zeros((3, 2)),
                     lam_x=np.zeros((3, 5)))
    assert _library(rng).with_neighbours(7).neighbours == 7


def test_cache_folder_follows_the_environment(tmp_path, monkeypatch):
    monkeypatch.setenv(CACHE_ENV, str(tmp_path / "mine"))
    assert cache_folder() == tmp_path / "mine"
    monkeypatch.delenv(CACHE_ENV)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert cache_folder() == tmp_path / "xdg" / "vitruvian" / "starts"
