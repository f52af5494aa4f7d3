"""Atomic file output: nothing half-written is ever left under its final name."""

from __future__ import annotations

import contextlib
import csv
import json
import os
import stat
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from .errors import OutputError, UserError, shorten


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


#: the longest file name most file systems take (NAME_MAX) [bytes]
NAME_MAX = 255
#: how much of the final name the temporary name keeps: ``.<name[:KEEP]>.<random>.tmp``
#: stays within NAME_MAX for any valid final name
_TMP_KEEP = 200


def _atomic(path: Path, write) -> None:
    path = Path(path)
    tmp = None
    try:
        if path.is_dir():
            raise IsADirectoryError(21, "is a folder, not a file")
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name[:_TMP_KEEP]}.", suffix=".tmp",
                                   dir=path.parent)
        with os.fdopen(fd, "wb") as fh:
            write(fh)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; give the usual mode
        os.replace(tmp, path)
    except BaseException as exc:
        if tmp is not None:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
        if isinstance(exc, OSError) and not isinstance(exc, UserError):
            # a full disk (ENOSPC), a read-only folder, a name too long: one line
            raise OutputError(f"cannot write {shorten(path)}: {exc.strerror or exc}") from None
        raise


def check_output_file(path: str | Path, what: str) -> Path:
    """``path`` if a file can be written there, else OutputError in one line naming ``what``.

    Checked before any computing: the path is not a folder, its name is within NAME_MAX,
    and its folder exists or can be made and takes a file (a probe is written and removed).

    Parameters
    ----------
    path : str or Path
        The output file.
    what : str
        The option that gave it (``"--out"``, ``"--json"``).
    """
    p = Path(path)
    if str(path) == "":
        raise OutputError(f"{what} is empty: give a file name")
    long = next((part for part in p.parts if len(part.encode()) > NAME_MAX), None)
    if long is not None:
        raise OutputError(f"{what}: the name {shorten(long, 40)!r} has {len(long.encode())} "
                          f"bytes: must be <= {NAME_MAX}")
    try:
        if p.is_dir():
            raise OutputError(f"{what} {shorten(p)!r} is a folder, not a file")
        p.parent.mkdir(parents=True, exist_ok=True)
        probe = p.parent / f".write_probe_{os.getpid()}"
        probe.write_bytes(b"")
        probe.unlink()
    except OutputError:
        raise
    except OSError as exc:
        raise OutputError(f"{what} {shorten(p)!r} cannot be written in its folder "
                          f"({exc.strerror or type(exc).__name__})") from None
    return p


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file and a rename."""
    _atomic(path, lambda fh: fh.write(data))


def atomic_write_text(path: Path, text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    atomic_write_bytes(path, text.encode("utf-8"))


def _json_default(o: Any):
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, Path):
        return str(o)
    raise TypeError(f"not JSON serializable: {type(o)}")


def json_bytes(obj: Any) -> bytes:
    """``obj`` as the indented UTF-8 JSON that ``atomic_write_json`` writes."""
    # allow_nan=False: JSON has no NaN/Infinity; a non-finite number here is a bug to report
    return (json.dumps(obj, indent=2, sort_keys=False, default=_json_default, allow_nan=False)
            + "\n").encode("utf-8")


def atomic_write_json(path: Path, obj: Any) -> None:
    """Write ``obj`` as indented JSON atomically."""
    atomic_write_bytes(path, json_bytes(obj))


#: the largest CSV record read [bytes]; 512 MB (an hour of 8 channels at 1 kHz is 0.3 GB)
MAX_CSV_BYTES = 512 << 20
#: the largest JSON result file read [bytes]; 256 MB (a study's result is a few MB)
MAX_JSON_BYTES = 256 << 20


def read_json(path: str | Path, error=UserError, missing: str = "does not exist"):
    """The JSON content of ``path``, or ``error`` (a UserError class) in one line naming it.

    Parameters
    ----------
    path : str or Path
        The JSON file (a regular file of at most ``MAX_JSON_BYTES``).
    error : type
        The UserError class to raise.
    missing : str
        The message's ending when the file does not exist (after the path).
    """
    path = Path(path)
    if not path.exists() and not path.is_symlink():
        raise error(f"{path} {missing}")
    if path.is_dir():
        raise error(f"{path} is a folder, not a JSON file")
    regular_file(path, "file", MAX_JSON_BYTES, error)
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise error(f"{path} {missing}") from None
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise error(f"{path} is not valid JSON ({exc})") from None
    except RecursionError:
        raise error(f"{path} nests too deeply to be a result file") from None


def atomic_save_npz(path: Path, **arrays: np.ndarray) -> None:
    """Save arrays as a compressed .npz atomically."""
    _atomic(path, lambda fh: np.savez_compressed(fh, **arrays))


# --------------------------------------------------------------------------
# CSV input
# --------------------------------------------------------------------------

def read_csv_columns(path: Path, time_column: str, columns: list[str] | None):
    """Read the time column and the acceleration columns of a CSV; raise UserError naming
    the column for a missing column, a non-number or NaN.

    Parameters
    ----------
    path : Path
        The CSV file (UTF-8, a header row; at most ``MAX_CSV_BYTES``).
    time_column : str
        The header of the time column.
    columns : list of str or None
        The acceleration columns; None: every column but the time column.
    """
    path = regular_file(path, "file", MAX_CSV_BYTES)
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            rows = list(csv.reader(fh))
    except UnicodeDecodeError as exc:
        raise UserError(f"{path} is not UTF-8 text (byte {exc.start}): is it a CSV file?") from None
    except csv.Error as exc:
        raise UserError(f"{path} is not a valid CSV file ({exc})") from None
    if len(rows) < 2:
        raise UserError(f"{path}: needs a header row and at least one data row")
    header = [h.strip() for h in rows[0]]
    wanted = columns if columns is not None else [h for h in header if h != time_column]
    for name in [time_column] + wanted:
        if name not in header:
            raise UserError(f"column {name!r} not found in {path} (columns: {', '.join(header)})")
    if not wanted:
        raise UserError(f"{path}: no acceleration columns besides {time_column!r}")
    out = {}
    for name in [time_column] + wanted:
        j = header.index(name)
        try:
            v = np.array([float(r[j]) if j < len(r) and r[j].strip() else np.nan
                          for r in rows[1:]], dtype=float)
        except ValueError as exc:
            raise UserError(f"column {name!r} of {path} holds a non-number ({exc})") from None
        bad = ~np.isfinite(v)
        if bad.any():
            raise UserError(f"column {name!r} of {path} holds NaN or an empty value "
                            f"(first at data row {int(np.argmax(bad)) + 1})")
        out[name] = v
    t = out.pop(time_column)
    return t, out


def uniform_rate(t: np.ndarray, name: str) -> float:
    """Sampling rate [Hz] of a uniform time column; UserError if it is not uniform."""
    if t.size < 2:
        raise UserError(f"time column {name!r} needs at least 2 samples")
    dt = np.diff(t)
    step = float(np.median(dt))
    if not step > 0 or np.max(np.abs(dt - step)) > 1e-3 * step:
        raise UserError(f"time column {name!r} is not increasing with a uniform step")
    return 1.0 / step


def user_cache_dir(name: str) -> Path:
    """A folder of the per-user cache: ``$NGT_CACHE_DIR/<name>`` or
    ``~/.cache/ngt_fullcar/<name>`` (contact tables, passed FMU checks)."""
    base = os.environ.get("NGT_CACHE_DIR")
    return (Path(base) if base else Path.home() / ".cache" / "ngt_fullcar") / name


def regular_file(path: str | Path, what: str, max_bytes: int, error=UserError) -> Path:
    """``path`` if it is a regular file of at most ``max_bytes``, else ``error`` in one line.

    Parameters
    ----------
    path : str or Path
        The file.
    what : str
        How the message names it (``"FMU"``, ``"--params"``).
    max_bytes : int
        The size cap.
    error : type
        The UserError class to raise.
    """
    p = Path(path)
    try:
        st = os.stat(p)
    except FileNotFoundError:
        raise error(f"{what} {str(p)!r} does not exist") from None
    except OSError as exc:
        raise error(f"{what} {str(p)!r} cannot be read ({exc.strerror or type(exc).__name__})") from None
    if stat.S_ISDIR(st.st_mode):
        raise error(f"{what} {str(p)!r} is a folder, not a file")
    if not stat.S_ISREG(st.st_mode):
        kind = ("a FIFO" if stat.S_ISFIFO(st.st_mode) else
                "a device" if stat.S_ISCHR(st.st_mode) or stat.S_ISBLK(st.st_mode) else
                "a socket" if stat.S_ISSOCK(st.st_mode) else "not a regular file")
        raise error(f"{what} {str(p)!r} is {kind}: give a regular file")
    if st.st_size > max_bytes:
        raise error(f"{what} {str(p)!r} has {st.st_size} bytes: must be <= {max_bytes} bytes")
    return p
