"""Motion-capture marker files into one :class:`MarkerTrial` (metres, world frame z up).

>>> trial = read_markers("walk.c3d")                       # doctest: +SKIP
>>> trial.marker("RASI")[0]     # first frame [m], world frame  # doctest: +SKIP

Readers, chosen by suffix in :func:`read_markers`:

=================  ============================================  ==============================
suffix             format                                        lab vertical (default ``up``)
=================  ============================================  ==============================
``.c3d``           C3D via ``ezc3d`` (markers, analogs, plates)  POINT:Y_SCREEN, else z
``.trc``           TRC (OpenSim, Motion Analysis)                y
``.csv[.gz]``      Vicon Nexus trajectories export               z
``.mot`` ``.sto``  OpenSim storage with marker columns           y
=================  ============================================  ==============================

The world frame and the lab → world rotation are described in :mod:`vitruvian.io._trial`.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from vitruvian.errors import InputError
from vitruvian.io._trial import (
    UNIT_SCALE,
    AnalogData,
    ForcePlate,
    MarkerTrial,
    finish_trial,
    normalise_units,
    rotation_world_lab,
)
from vitruvian.io.c3d import read_c3d, write_c3d
from vitruvian.io.storage import read_storage
from vitruvian.io.trc import read_trc, write_trc
from vitruvian.io.vicon_csv import read_vicon_csv, write_marker_csv

#: Suffixes :func:`read_markers` reads.
MARKER_SUFFIXES = (".c3d", ".trc", ".csv", ".mot", ".sto")

_COMPONENT = re.compile(r"^(?P<name>.+?)(?:_t(?P<a>[xyz])|\.(?P<b>[xyz]))$", re.IGNORECASE)


def format_suffix(path: Path) -> str:
    """The suffix that names a file's format, lower case, looking through a final ``.gz``
    (``walk.trc.gz`` → ``.trc``); ``""`` for none."""
    suffixes = [s.lower() for s in path.suffixes]
    if suffixes and suffixes[-1] == ".gz" and len(suffixes) > 1:
        return suffixes[-2]
    return suffixes[-1] if suffixes else ""


def read_storage_markers(path: str | Path, *, units: str | None = None,
                         up: str | None = None) -> MarkerTrial:
    """Read marker positions from an OpenSim ``.mot``/``.sto`` (columns ``name_tx/_ty/_tz``,
    or ``name.x/.y/.z``).

    A model coordinate triple such as ``pelvis_tx/_ty/_tz`` is indistinguishable from a marker and
    is read as one; select the markers you need with :meth:`MarkerTrial.select`.

    Args:
        path: The file.
        units: Length unit (default: the header's ``Units``, else metres as OpenSim writes).
        up: The lab vertical, ``"y"`` (default) or ``"z"``.

    Raises:
        InputError: The file has no complete marker column triple.
    """
    source = str(path)
    table = read_storage(path)
    warnings: list[str] = []
    groups: dict[str, dict[str, int]] = {}
    order: list[str] = []
    for j, label in enumerate(table.columns):
        match = _COMPONENT.match(label)
        if not match:
            continue
        axis = (match["a"] or match["b"]).lower()
        name = match["name"]
        if name not in groups:
            groups[name] = {}
            order.append(name)
        groups[name][axis] = j
    names = [name for name in order if set(groups[name]) == {"x", "y", "z"}]
    dropped = [name for name in order if name not in names]
    if dropped:
        warnings.append(f"columns of {len(dropped)} name(s) without all of x, y, z ignored: "
                        + ", ".join(dropped[:5]))
    if not names:
        raise InputError(f"{source}: no marker columns (name_tx/_ty/_tz or name.x/.y/.z) among "
                         f"{len(table.columns)} columns; is it a coordinates file?")
    if table.in_degrees and 2 * 3 * len(names) < len(table.columns):
        raise InputError(f"{source}: a coordinates file (inDegrees=yes; only "
                         f"{', '.join(n + '_t*' for n in names[:3])} of its "
                         f"{len(table.columns)} columns form x/y/z triples); give a marker file.")
    stated = table.header.get("Units") or table.header.get("units")
    unit = normalise_units(stated or "m", source=source, override=units)
    lab = np.stack([table.data[:, [groups[n]["x"], groups[n]["y"], groups[n]["z"]]]
                    for n in names], axis=1)
    rate_text = table.header.get("DataRate")
    if rate_text:
        rate = float(rate_text)
    elif table.n_rows > 1:
        rate = 1.0 / float(np.median(np.diff(table.time)))
    else:
        rate = 1.0
        warnings.append("one row and no DataRate; rate set to 1 Hz")
    first_frame = int(np.rint(table.time[0] * rate)) + 1 if table.n_rows else 1
    return finish_trial(names=names, rate=rate, first_frame=first_frame, time=table.time,
                        lab_positions=lab, scale=UNIT_SCALE[unit], units=unit, up=up or "y",
                        source=source, warnings=warnings)


def read_markers(path: str | Path, *, units: str | None = None,
                 up: str | None = None) -> MarkerTrial:
    """Read any supported marker file (chosen by suffix; ``.gz`` allowed for text formats).

    Args:
        path: A ``.c3d``, ``.trc``, ``.csv`` (Vicon Nexus), ``.mot`` or ``.sto`` file.
        units: Length unit overriding the file's (``"mm"``, ``"cm"``, ``"m"``).
        up: The lab vertical, ``"y"`` or ``"z"``, overriding the format's convention.

    Returns:
        The trial in metres in the world frame (z up).

    Raises:
        InputError: Unknown suffix, a missing or malformed file, or unknown units.
    """
    path = Path(path)
    if not path.exists():
        raise InputError(f"marker file {str(path)!r} does not exist.")
    if path.is_dir():
        raise InputError(f"marker file {str(path)!r} is a folder.")
    suffix = format_suffix(path)
    if suffix == ".c3d":
        return read_c3d(path, units=units, up=up)
    if suffix == ".trc":
        return read_trc(path, units=units, up=up)
    if suffix == ".csv":
        return read_vicon_csv(path, units=units, up=up)
    if suffix in (".mot", ".sto"):
        return read_storage_markers(path, units=units, up=up)
    raise InputError(f"marker file {str(path)!r}: suffix {suffix or '(none)'!r} is not one of "
                     f"{', '.join(MARKER_SUFFIXES)}.")


__all__ = ["MARKER_SUFFIXES", "AnalogData", "ForcePlate", "MarkerTrial", "read_c3d",
           "read_markers", "read_storage_markers", "read_trc", "read_vicon_csv",
           "rotation_world_lab", "write_c3d", "write_marker_csv", "write_trc"]
