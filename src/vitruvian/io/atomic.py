"""Safe file access. Atomic writes: a failing writer leaves the previous file (or none), never
half of one; checked outputs (up front); checked text reads (binary or non-UTF-8 content is an
:class:`~vitruvian.errors.InputError` naming the file).

The content goes to a temporary file in the destination's own folder (so the final rename stays
on one file system), is flushed to disk, and then replaces the destination with
:func:`os.replace`, which is atomic on POSIX and Windows.

>>> import tempfile, pathlib
>>> folder = pathlib.Path(tempfile.mkdtemp())
>>> with atomic_write(folder / "a.txt") as handle:
...     _ = handle.write("hello")
>>> (folder / "a.txt").read_text()
'hello'
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import IO, Any, Literal, overload

from vitruvian.errors import InputError


def _probe(folder: Path, what: str, path: Path) -> None:
    """Create and remove a file in ``folder``: the only check that holds for every user (root
    passes :func:`os.access` even on read-only or virtual file systems such as /proc)."""
    try:
        descriptor, probe = tempfile.mkstemp(prefix=".vitruvian-probe-", dir=folder)
    except OSError as err:
        raise InputError(f"cannot write {what} {str(path)!r}: {err.strerror or err} "
                         f"in {str(folder)!r}.") from err
    os.close(descriptor)
    with contextlib.suppress(OSError):
        os.unlink(probe)


def _same_file(a: Path, b: Path) -> bool:
    try:
        if a.exists() and b.exists():
            return a.samefile(b)
    except OSError:
        return False
    return a.resolve() == b.resolve()


def check_writable(path: str | Path, *, inputs: tuple[str | Path | None, ...] = (),
                   what: str = "output") -> Path:
    """Check before any work that ``path`` can be written and is not one of ``inputs``.

    Args:
        path: The output file.
        inputs: Files the command reads (``None`` entries are skipped); writing over one of
            them is refused.
        what: How the output is named in messages (e.g. ``"-o"``).

    Returns:
        The output path.

    Raises:
        InputError: The path names a folder, equals an input, or its folder cannot be created
            or written.
    """
    path = Path(path)
    if path.is_dir():
        raise InputError(f"{what} {str(path)!r} is a folder; give a file name.")
    if path.exists() and not path.is_file():
        raise InputError(f"{what} {str(path)!r} is not a regular file; give a file name.")
    for source in inputs:
        if source is not None and _same_file(path, Path(source)):
            raise InputError(f"{what} {str(path)!r} is also an input; choose another name "
                             "so the input is not overwritten.")
    parent = path.parent if str(path.parent) else Path(".")
    try:
        parent.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise InputError(f"cannot create the folder of {what} {str(path)!r}: "
                         f"{err.strerror or err}.") from err
    if not parent.is_dir():
        raise InputError(f"cannot write {what} {str(path)!r}: {str(parent)!r} is not a folder.")
    if not os.access(parent, os.W_OK):
        raise InputError(f"cannot write {what} {str(path)!r}: its folder is not writable.")
    _probe(parent, what, path)
    return path


def check_folder_writable(folder: str | Path, *, inputs: tuple[str | Path | None, ...] = (),
                          what: str = "output folder") -> Path:
    """Check before any work that ``folder`` is (or can be made) a writable folder.

    Raises:
        InputError: ``folder`` is a file, is one of ``inputs``, or cannot be created or written.
    """
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise InputError(f"{what} {str(folder)!r} is a file, not a folder; give a folder name.")
    for source in inputs:
        if source is not None and _same_file(folder, Path(source)):
            raise InputError(f"{what} {str(folder)!r} is also an input.")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise InputError(f"cannot create {what} {str(folder)!r}: {err.strerror or err}.") from err
    _probe(folder, what, folder)
    return folder


def check_outputs(outputs: dict[str, str | Path | None],
                  inputs: tuple[str | Path | None, ...] = ()) -> None:
    """Check every output of a command up front: writable, no input overwritten, and no two
    outputs naming the same file. ``outputs`` maps an option name (``"-o"``) to its path
    (``None``: not requested)."""
    seen: dict[Path, str] = {}
    for what, path in outputs.items():
        if path is None:
            continue
        check_writable(path, inputs=inputs, what=what)
        key = Path(path).resolve()
        if key in seen:
            raise InputError(f"{what} and {seen[key]} both name {str(path)!r}; give two files.")
        seen[key] = what


def inside_folder(folder: str | Path, name: str, *, what: str = "name") -> Path:
    """``folder / name``, refusing a name that would leave ``folder`` (``../x``, ``/etc/x``)."""
    text = str(name)
    if (not text or "/" in text or "\\" in text or text in (".", "..") or "\0" in text
            or Path(text).is_absolute()):
        raise InputError(f"{what} {text!r} must be a plain file name (letters, digits, '-', "
                         "'_', '.'), without folders or '..'.")
    return Path(folder) / text


@contextlib.contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """A temporary path beside ``path`` (same suffix, so writers that pick the format from it
    still work) for writers that want a file name; it replaces ``path`` when the block ends
    without an exception and is removed otherwise.

    >>> import tempfile, pathlib
    >>> target = pathlib.Path(tempfile.mkdtemp()) / "b.txt"
    >>> with atomic_path(target) as tmp:
    ...     _ = tmp.write_text("whole")
    >>> target.read_text()
    'whole'
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    descriptor, temporary = tempfile.mkstemp(prefix=f".{path.stem}.",
                                             suffix=f".partial{path.suffix}", dir=path.parent)
    os.close(descriptor)
    try:
        yield Path(temporary)
        if not Path(temporary).exists() or Path(temporary).stat().st_size == 0:
            raise OSError(f"the writer left no content for {str(path)!r}")
        os.chmod(temporary, 0o644)
        os.replace(temporary, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(temporary)
        raise


@overload
def atomic_write(path: str | Path, mode: Literal["w"] = "w", *,
                 encoding: str = "utf-8",
                 newline: str | None = None) -> contextlib.AbstractContextManager[IO[str]]: ...
@overload
def atomic_write(path: str | Path, mode: Literal["wb"], *,
                 encoding: str = "utf-8",
                 newline: str | None = None) -> contextlib.AbstractContextManager[IO[bytes]]: ...
def atomic_write(path: str | Path, mode: str = "w", *, encoding: str = "utf-8",
                 newline: str | None = None) -> contextlib.AbstractContextManager[IO[Any]]:
    """Open ``path`` for writing so that it appears whole or not at all.

    Args:
        path: The destination; its folder is created.
        mode: ``"w"`` (text) or ``"wb"`` (bytes).
        encoding: Text encoding (text mode).
        newline: As for :func:`open` (text mode).

    Returns:
        A context manager giving the open temporary file; the destination is replaced when the
        block ends without an exception, and the temporary file is removed otherwise.
    """
    if mode not in ("w", "wb"):
        raise ValueError(f"atomic_write mode must be 'w' or 'wb', not {mode!r}")
    return _atomic(Path(path), mode, encoding, newline)


@contextlib.contextmanager
def _atomic(path: Path, mode: str, encoding: str, newline: str | None) -> Iterator[IO[Any]]:
    path.parent.mkdir(parents=True, exist_ok=True)
    descriptor, temporary = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".partial",
                                             dir=path.parent)
    try:
        if mode == "wb":
            handle: IO[Any] = os.fdopen(descriptor, "wb")
        else:
            handle = os.fdopen(descriptor, "w", encoding=encoding, newline=newline)
        with handle:
            yield handle
            handle.flush()
            os.fsync(handle.fileno())
        os.chmod(temporary, 0o644)
        os.replace(temporary, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(temporary)
        raise


def write_text_atomic(path: str | Path, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically; returns the path."""
    with atomic_write(path) as handle:
        handle.write(text)
    return Path(path)


def write_bytes_atomic(path: str | Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically; returns the path."""
    with atomic_write(path, "wb") as handle:
        handle.write(data)
    return Path(path)


#: Largest text file a command reads [bytes]: task files, postures, motions, profiles, cases.
MAX_TEXT_BYTES = 256 * 1024 * 1024


def read_text_file(path: str | Path, *, what: str = "file",
                   max_bytes: int = MAX_TEXT_BYTES) -> str:
    """Read a UTF-8 text file that a command was given, refusing binary or foreign content.

    Raises:
        InputError: The file is missing, a folder, unreadable, larger than ``max_bytes``,
            binary (NUL bytes) or not UTF-8; the message names the file.
    """
    path = Path(path)
    if path.is_dir():
        raise InputError(f"{what} {str(path)!r} is a folder, not a file.")
    try:
        with path.open("rb") as handle:
            raw = handle.read(max_bytes + 1)
    except FileNotFoundError as err:
        raise InputError(f"cannot read {what} {str(path)!r}: it does not exist.") from err
    except OSError as err:
        raise InputError(f"cannot read {what} {str(path)!r}: {err.strerror or err}.") from err
    if len(raw) > max_bytes:
        raise InputError(f"{what} {str(path)!r} is larger than {max_bytes // 2**20} MB; "
                         "is it the right file?")
    if b"\x00" in raw:
        raise InputError(f"{what} {str(path)!r} is binary (it holds NUL bytes), not a text "
                         "file.")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as err:
        raise InputError(f"{what} {str(path)!r} is not UTF-8 text (byte 0x{raw[err.start]:02x} "
                         f"at offset {err.start}).") from err
    return text.removeprefix("\ufeff")


def read_data_file(path: str | Path, *, what: str = "file") -> Any:
    """Parse a YAML or JSON file (JSON by the ``.json`` suffix), errors naming file and line.

    YAML is read with the safe loader (no Python tags).
    """
    from vitruvian.io.taskfile import parse_text

    path = Path(path)
    return parse_text(read_text_file(path, what=what), source=f"{what} {str(path)!r}",
                      json_format=path.suffix.lower() == ".json")
