"""Reading an FMU archive that may be hostile: bounded, checked, and never outside its folder.

An FMU is a zip archive with native code in it. Running that code is the user's choice
(the trust model of ``docs/reliability.md``); what this module protects is everything
*before* that point: the disk, the files outside the temporary folder, and the parser.

* The file must be a regular file (not a FIFO, a device or a folder) of at most
  ``MAX_FMU_BYTES``.
* Every member name must be a plain relative path: no absolute path, no backslash, no
  ``..`` and no drive letter (a zip-slip entry is refused, not skipped).
* Only what a run needs is extracted: ``modelDescription.xml``, the binary of this
  platform and ``resources/`` (which an FMU may read through its resource location).
  The extracted size is capped per member (``MAX_MEMBER_BYTES``), in total
  (``MAX_EXTRACT_BYTES``) and by the compression ratio (``MAX_RATIO`` for a
  member that expands beyond ``RATIO_FLOOR_BYTES``). The caps are counted on the
  bytes actually inflated, not on the sizes the archive claims.
* ``modelDescription.xml`` is read with a hardened lxml parser (no entity resolution,
  no network, no DTD loading, no huge trees) and refused if it declares a DTD, before
  FMPy ever parses it.
* Any failure (a corrupt member, a CRC error, zlib's errors) is one ``FMUError``
  line, and the partly extracted folder is removed.
"""

from __future__ import annotations

import os
import re
import shutil
import tempfile
import zipfile
import zlib
from pathlib import Path

from fmpy import read_model_description
from fmpy.model_description import ValidationError
from lxml import etree   # FMPy's own XML library

from .errors import FMUError
from .fmu_build import platform_dir
from .io import regular_file as _io_regular_file

#: largest FMU file accepted [bytes]; our FMU is about 60 kB, a Dymola FMU a few MB
MAX_FMU_BYTES = 256 * 2 ** 20
#: largest extracted member [bytes]
MAX_MEMBER_BYTES = 128 * 2 ** 20
#: largest total extracted [bytes]
MAX_EXTRACT_BYTES = 256 * 2 ** 20
#: largest modelDescription.xml [bytes]; a model description of 10^4 variables is ~5 MB
MAX_XML_BYTES = 16 * 2 ** 20
#: largest compression ratio of a member that inflates beyond RATIO_FLOOR_BYTES; shared
#: libraries deflate 2-5x, XML 10-30x, a zip bomb 1000x
MAX_RATIO = 200
#: below this size a member may have any ratio (a small text of zeros is no danger)
RATIO_FLOOR_BYTES = 2 ** 20
#: the shared-library suffix of each FMI platform folder
LIB_SUFFIX = {"linux64": ".so", "linux32": ".so", "darwin64": ".dylib", "win64": ".dll"}

_CHUNK = 2 ** 16
_DRIVE = re.compile(r"^[A-Za-z]:")


def regular_file(path: str | Path, what: str, max_bytes: int, error=FMUError) -> Path:
    """``ngt_fullcar.io.regular_file`` with the FMU's error class by default.

    Parameters
    ----------
    path : str or Path
        The file.
    what : str
        How the message names it.
    max_bytes : int
        The size cap [bytes].
    error : type
        The UserError class to raise (default ``FMUError``).
    """
    return _io_regular_file(path, what, max_bytes, error)


def _bad_name(name: str) -> str | None:
    """Why a member name is unsafe, or None."""
    if "\\" in name:
        return "a backslash"
    if name.startswith("/") or _DRIVE.match(name):
        return "an absolute path"
    if any(part == ".." for part in name.split("/")):
        return "'..'"
    if "\x00" in name:
        return "a NUL character"
    return None


class FmuArchive:
    """An FMU opened for reading, its member names checked.

    Parameters
    ----------
    path : str or Path
        The ``.fmu`` file.
    """

    def __init__(self, path: str | Path):
        self.path = regular_file(path, "FMU", MAX_FMU_BYTES)
        self.label = f"FMU {str(self.path)!r}"
        try:
            with zipfile.ZipFile(self.path) as zf:
                infos = zf.infolist()
        except (zipfile.BadZipFile, OSError, ValueError, EOFError) as exc:
            raise FMUError(f"{self.label} is not an FMU (not a zip archive: {exc})") from None
        for info in infos:
            why = _bad_name(info.orig_filename)
            if why is not None:
                raise FMUError(f"{self.label} has a member {info.orig_filename!r} with {why}: "
                               "refused (an FMU's paths are relative, with forward slashes)")
        self.infos = {i.filename: i for i in infos}

    @property
    def names(self) -> set[str]:
        return set(self.infos)

    def binary_name(self, identifier: str) -> str:
        """The member of this platform's binary of model ``identifier``."""
        plat = platform_dir()
        return f"binaries/{plat}/{identifier}{LIB_SUFFIX.get(plat, '.so')}"

    def _read_member(self, zf: zipfile.ZipFile, info: zipfile.ZipInfo, limit: int, sink) -> int:
        """Inflate ``info`` into ``sink(bytes)`` with the caps; returns the bytes written."""
        n = 0
        ratio_cap = max(RATIO_FLOOR_BYTES, MAX_RATIO * max(1, info.compress_size))
        try:
            with zf.open(info) as src:
                while True:
                    chunk = src.read(_CHUNK)
                    if not chunk:
                        break
                    n += len(chunk)
                    if n > limit:
                        raise FMUError(f"{self.label}: {info.filename} inflates beyond {limit} "
                                       "bytes: refused (a zip bomb or a far too large FMU)")
                    if n > ratio_cap:
                        raise FMUError(f"{self.label}: {info.filename} inflates more than "
                                       f"{MAX_RATIO}x its compressed size: refused (a zip bomb)")
                    sink(chunk)
        except FMUError:
            raise
        except (zipfile.BadZipFile, zlib.error, OSError, EOFError, ValueError,
                NotImplementedError, RuntimeError) as exc:
            raise FMUError(f"{self.label}: member {info.filename} is corrupt "
                           f"({type(exc).__name__}: {exc})") from None
        return n

    def read_xml(self) -> bytes:
        """``modelDescription.xml``, checked by the hardened parser (no DTD, no entities)."""
        info = self.infos.get("modelDescription.xml")
        if info is None:
            raise FMUError(f"{self.label} has no modelDescription.xml")
        parts: list[bytes] = []
        with zipfile.ZipFile(self.path) as zf:
            self._read_member(zf, info, MAX_XML_BYTES, parts.append)
        data = b"".join(parts)
        check_xml(data, self.label)
        return data

    def extract(self, identifier: str, dest: str | Path | None = None) -> Path:
        """Extract what a run needs into ``dest`` (a new temporary folder by default).

        ``modelDescription.xml``, ``binaries/<platform>/<identifier><ext>`` and
        ``resources/``. On any failure the folder is removed and ``FMUError`` raised.
        """
        self.read_xml()     # the checks of the description come first
        want = ["modelDescription.xml", self.binary_name(identifier)]
        want += [n for n in sorted(self.infos) if n.startswith("resources/")]
        root = Path(dest) if dest is not None else Path(tempfile.mkdtemp(prefix="ngt_fmu_"))
        try:
            total = 0
            base = root.resolve()
            with zipfile.ZipFile(self.path) as zf:
                for name in want:
                    info = self.infos.get(name)
                    if info is None:
                        continue
                    target = (base / name).resolve()
                    if base not in target.parents:   # belt and braces after _bad_name
                        raise FMUError(f"{self.label}: member {name!r} leaves its folder: refused")
                    if info.is_dir():
                        target.mkdir(parents=True, exist_ok=True)
                        continue
                    target.parent.mkdir(parents=True, exist_ok=True)
                    with open(target, "wb") as fh:
                        total += self._read_member(zf, info, min(MAX_MEMBER_BYTES,
                                                                 MAX_EXTRACT_BYTES - total),
                                                   fh.write)
        except FMUError:
            shutil.rmtree(root, ignore_errors=True)
            raise
        except OSError as exc:
            shutil.rmtree(root, ignore_errors=True)
            raise FMUError(f"{self.label} cannot be extracted ({exc.strerror or exc})") from None
        return root


_PROLOG_ITEM = re.compile(rb"\s*(<\?.*?\?>|<!--.*?-->)", re.S)


def _declares_dtd(data: bytes) -> bool:
    """Whether the prolog (before the root element) holds a ``<!DOCTYPE``."""
    i = 3 if data.startswith(b"\xef\xbb\xbf") else 0
    while True:
        m = _PROLOG_ITEM.match(data, i)
        if m is None:
            break
        i = m.end()
    return data[i:].lstrip().startswith(b"<!DOCTYPE")


def check_xml(data: bytes, label: str) -> None:
    """Refuse a DTD; parse ``data`` with entity resolution and network access off.

    An FMI model description has no DOCTYPE; one that declares entities (XXE, billion
    laughs) is refused from its prolog, before any parser expands anything.
    """
    if _declares_dtd(data):
        raise FMUError(f"{label}: modelDescription.xml declares a DTD (<!DOCTYPE ...>): refused "
                       "(an FMI model description has none; entities could read files or "
                       "exhaust memory)")
    parser = etree.XMLParser(resolve_entities=False, no_network=True, load_dtd=False,
                             dtd_validation=False, huge_tree=False)
    try:
        root = etree.fromstring(data, parser)
    except etree.XMLSyntaxError as exc:
        raise FMUError(f"{label}: modelDescription.xml is not well-formed XML ({exc})") from None
    if root.getroottree().docinfo.internalDTD is not None:   # pragma: no cover - caught above
        raise FMUError(f"{label}: modelDescription.xml declares a DTD: refused")


def model_description(archive: FmuArchive, **kw):
    """FMPy's model description of ``archive``, read from the checked XML only.

    FMPy parses a file that ``check_xml`` has passed (no DTD), never the archive.
    A validation failure names its first problem. ``kw`` goes to FMPy's
    ``read_model_description`` (``validate_variable_names``, ...).
    """
    data = archive.read_xml()
    fd, tmp = tempfile.mkstemp(prefix="ngt_md_", suffix=".xml")
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        return read_model_description(tmp, **kw)
    except ValidationError as exc:
        first = exc.problems[0] if exc.problems else "no reason given"
        more = f" (and {len(exc.problems) - 1} more)" if len(exc.problems) > 1 else ""
        raise FMUError(f"{archive.label}: modelDescription.xml is not valid: {first}{more}") from None
    except Exception as exc:  # noqa: BLE001 - fmpy raises KeyError, ValueError, ... for bad XML
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise FMUError(f"{archive.label}: modelDescription.xml is not valid ({first})") from None
    finally:
        os.unlink(tmp)
