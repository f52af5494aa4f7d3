"""Build the FDA FMU (``fda_fmu/``) into a cached ``.fmu``, rebuilding when stale.

``fmu_path`` returns the FMU, building it first when it is missing or when its
sources changed. Staleness is decided by a SHA-256 over the source files and the
build flags, stored inside the FMU (``documentation/build_info.json``), not by
modification times. The build calls ``gcc`` directly; it writes into a temporary
directory next to the target and renames the finished FMU into place, under a file
lock, so two processes that build at once never see a half-written FMU.

The FMU contains ``modelDescription.xml``, ``binaries/linux64/FDA.so``, its C
sources (flat in ``sources/``, listed in the XML so ``fmpy compile`` can rebuild it)
and ``documentation/``.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

from .errors import UserError

#: fda_fmu/ next to the package (the package is installed editable)
DEFAULT_SOURCE_DIR = Path(__file__).resolve().parents[1] / "fda_fmu"

MODEL_IDENTIFIER = "FDA"

#: source files relative to the source dir -> name inside the FMU
SOURCE_FILES = {
    "FDA/model.c": "sources/model.c",
    "FDA/config.h": "sources/config.h",
    "src/fmi2_glue.c": "sources/fmi2_glue.c",
    "src/model.h": "sources/model.h",
    "include/fmi2Functions.h": "sources/fmi2Functions.h",
    "include/fmi2FunctionTypes.h": "sources/fmi2FunctionTypes.h",
    "include/fmi2TypesPlatform.h": "sources/fmi2TypesPlatform.h",
    "FDA/modelDescription.xml": "modelDescription.xml",
    "FDA/readme.md": "documentation/readme.md",
}
C_FILES = ("FDA/model.c", "src/fmi2_glue.c")
INCLUDE_DIRS = ("include", "FDA", "src")

CFLAGS = ("-std=c99", "-O2", "-fPIC", "-fvisibility=hidden", "-Wall", "-Wextra", "-Wpedantic",
          "-Werror", "-U_FORTIFY_SOURCE")
LDFLAGS = ("-shared", "-Wl,--no-undefined", "-lm")

#: bump to force a rebuild when this script's output changes
BUILD_SCRIPT_VERSION = "1"


class FMUBuildError(UserError):
    """The FMU cannot be built (sources missing, compiler missing or failing)."""


def platform_dir() -> str:
    """FMI 2 binaries folder of this platform (``linux64`` here)."""
    if sys.platform.startswith("linux"):
        return "linux64" if sys.maxsize > 2 ** 32 else "linux32"
    if sys.platform == "darwin":
        return "darwin64"
    if sys.platform.startswith("win"):
        return "win64"
    raise FMUBuildError(f"unsupported platform {sys.platform!r} for the FDA FMU build")


def _check_sources(src: Path) -> None:
    missing = [rel for rel in SOURCE_FILES if not (src / rel).is_file()]
    if missing:
        raise FMUBuildError(f"FDA FMU sources not found in {src} (missing {', '.join(missing)}); "
                            "the fda_fmu/ folder must sit next to the ngt_fullcar package "
                            "(install the repository with pip install -e .)")


def source_hash(src: Path = DEFAULT_SOURCE_DIR) -> str:
    """SHA-256 over the source files' names and contents and the build flags."""
    src = Path(src)
    _check_sources(src)
    h = hashlib.sha256()
    h.update(f"build-script {BUILD_SCRIPT_VERSION}\n{' '.join(CFLAGS)}\n{' '.join(LDFLAGS)}\n"
             f"{platform_dir()}\n".encode())
    for rel in sorted(SOURCE_FILES):
        data = (src / rel).read_bytes()
        h.update(f"{rel}\0{len(data)}\0".encode())
        h.update(data)
    return h.hexdigest()


def read_build_info(fmu: Path) -> dict | None:
    """The build_info.json stored in an FMU built here, or None."""
    try:
        with zipfile.ZipFile(fmu) as zf:
            return json.loads(zf.read("documentation/build_info.json").decode())
    except (OSError, KeyError, zipfile.BadZipFile, ValueError):
        return None


def is_stale(fmu: Path, src: Path = DEFAULT_SOURCE_DIR) -> bool:
    """True if ``fmu`` is missing, unreadable or built from other sources."""
    fmu = Path(fmu)
    if not fmu.is_file():
        return True
    info = read_build_info(fmu)
    return info is None or info.get("source_sha256") != source_hash(src)


def _guid(text: str, pattern: str, what: str) -> str:
    m = re.search(pattern, text)
    if not m:
        raise FMUBuildError(f"no GUID found in {what}")
    return m.group(1)


def _glibc_needed(lib: Path) -> str | None:
    """Highest GLIBC_x.y symbol version the library needs (objdump -T), or None."""
    exe = shutil.which("objdump")
    if not exe:
        return None
    try:
        out = subprocess.run([exe, "-T", str(lib)], capture_output=True, text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return None
    versions = {tuple(int(p) for p in v.split(".")) for v in re.findall(r"GLIBC_(\d+(?:\.\d+)+)", out)}
    return "GLIBC_" + ".".join(map(str, max(versions))) if versions else None


def _compile(src: Path, out_lib: Path) -> list[str]:
    cc = os.environ.get("CC", "gcc")
    if not shutil.which(cc):
        raise FMUBuildError(f"C compiler {cc!r} not found (install gcc, or set CC)")
    cmd = [cc, *CFLAGS, *(f"-I{src / d}" for d in INCLUDE_DIRS),
           *(str(src / f) for f in C_FILES), "-o", str(out_lib), *LDFLAGS]
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0:
        first = (res.stderr.strip().splitlines() or ["(no output)"])[0]
        raise FMUBuildError(f"compiling the FDA FMU failed: {first}\n{res.stderr}")
    return cmd


@contextlib.contextmanager
def _lock(path: Path):
    """Exclusive advisory lock on ``path`` (a no-op where fcntl is unavailable)."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover - Windows
        yield
        return
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "a+") as fh:
        fcntl.flock(fh.fileno(), fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(fh.fileno(), fcntl.LOCK_UN)


def default_fmu_path(src: Path = DEFAULT_SOURCE_DIR) -> Path:
    """``<src>/build/FDA.fmu``, the cache location (gitignored)."""
    return Path(src).resolve() / "build" / f"{MODEL_IDENTIFIER}.fmu"


def build_fmu(out: Path | None = None, src: Path = DEFAULT_SOURCE_DIR) -> Path:
    """Build the FMU from ``src`` into ``out`` (default ``src/build/FDA.fmu``), always.

    Returns the path of the FMU. Raises ``FMUBuildError`` with a one-line first
    message if the sources or the compiler are missing or the compilation fails.
    """
    src = Path(src).resolve()
    out = (Path(out) if out is not None else default_fmu_path(src)).resolve()
    digest = source_hash(src)
    xml = (src / "FDA/modelDescription.xml").read_text(encoding="utf-8")
    cfg = (src / "FDA/config.h").read_text(encoding="utf-8")
    g_xml = _guid(xml, r'guid="(\{[^"]+\})"', "modelDescription.xml")
    g_c = _guid(cfg, r'#define\s+MODEL_GUID\s+"(\{[^"]+\})"', "config.h")
    if g_xml != g_c:
        raise FMUBuildError(f"GUID mismatch: modelDescription.xml has {g_xml}, config.h has {g_c}")
    out.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix=".fda_build_", dir=out.parent) as tmp:
        tmp = Path(tmp)
        lib = tmp / f"{MODEL_IDENTIFIER}.so"
        cmd = _compile(src, lib)
        info = {"source_sha256": digest, "model_identifier": MODEL_IDENTIFIER, "guid": g_xml,
                "platform": platform_dir(), "glibc_needed": _glibc_needed(lib),
                "compile_command": [Path(c).name if i == 0 else c for i, c in enumerate(cmd)],
                "build_script_version": BUILD_SCRIPT_VERSION}
        fmu_tmp = tmp / "FDA.fmu"
        with zipfile.ZipFile(fmu_tmp, "w", zipfile.ZIP_DEFLATED) as zf:
            for rel, arc in SOURCE_FILES.items():
                zf.write(src / rel, arc)
            zf.write(lib, f"binaries/{platform_dir()}/{MODEL_IDENTIFIER}.so")
            zf.writestr("documentation/build_info.json", json.dumps(info, indent=2) + "\n")
        # the rename is atomic on one file system: readers see the old or the new FMU
        os.replace(fmu_tmp, out)
    return out


def fmu_path(out: Path | None = None, src: Path = DEFAULT_SOURCE_DIR, rebuild: bool = False) -> Path:
    """The FDA FMU, built first if it is missing or stale (or if ``rebuild``).

    Safe when several processes call it at once: the check and the build run under a
    file lock.

    Parameters
    ----------
    out : Path, optional
        Where the FMU is; default ``<src>/build/FDA.fmu``, i.e. ``fda_fmu/build/FDA.fmu``
        (gitignored).
    src : Path
        The FMU's source folder (default ``fda_fmu``).
    rebuild : bool
        Build even if the FMU is up to date.
    """
    src = Path(src).resolve()
    out = (Path(out) if out is not None else default_fmu_path(src)).resolve()
    if not rebuild and not is_stale(out, src):
        return out
    with _lock(out.with_name(out.name + ".lock")):
        if rebuild or is_stale(out, src):  # another process may have built it meanwhile
            build_fmu(out, src)
    return out


# --------------------------------------------------------------------------
# the importer side: the C helper that steps N instances in one call
# --------------------------------------------------------------------------

#: the C source of the bank step (ngt_fullcar/model/fmu_bank.c)
BANK_SOURCE = Path(__file__).resolve().parent / "model" / "fmu_bank.c"
BANK_CFLAGS = ("-std=c99", "-O2", "-fPIC", "-Wall", "-Wextra", "-Wpedantic", "-Werror")


def bank_library(out_dir: Path | None = None) -> Path | None:
    """The compiled bank helper (``libngtbank-<hash>.so``), built when missing; None without gcc.

    The FMU coupling works without it (a Python loop over the instances), only slower.
    """
    return helper_library(BANK_SOURCE, "libngtbank", out_dir)


#: the compiled wheel-rail law of real profiles (ngt_fullcar/model/contact_bank.c)
CONTACT_SOURCE = Path(__file__).resolve().parent / "model" / "contact_bank.c"


def helper_library(src: Path, stem: str, out_dir: Path | None = None) -> Path | None:
    """A small C helper compiled to ``<stem>-<hash>.so`` (with -Werror), built when missing
    (under a lock, atomically); None without a C compiler.

    Parameters
    ----------
    src : Path
        The C source.
    stem : str
        The library's name stem.
    out_dir : Path, optional
        Where to keep it (default: the FMU build folder).
    """
    data = Path(src).read_bytes()
    digest = hashlib.sha256(data + " ".join(BANK_CFLAGS).encode()).hexdigest()[:16]
    out_dir = Path(out_dir) if out_dir is not None else default_fmu_path().parent
    lib = out_dir / f"{stem}-{digest}.so"
    if lib.is_file():
        return lib
    cc = os.environ.get("CC", "gcc")
    if not shutil.which(cc):
        return None
    out_dir.mkdir(parents=True, exist_ok=True)
    with _lock(out_dir / f"{stem}.lock"):
        if lib.is_file():
            return lib
        with tempfile.TemporaryDirectory(prefix=".helper_build_", dir=out_dir) as tmp:
            tmp_lib = Path(tmp) / lib.name
            res = subprocess.run([cc, *BANK_CFLAGS, "-shared", str(src), "-o", str(tmp_lib), "-lm"],
                                 capture_output=True, text=True)
            if res.returncode != 0:
                first = (res.stderr.strip().splitlines() or ["(no output)"])[0]
                raise FMUBuildError(f"compiling the helper {Path(src).name} failed: {first}")
            os.replace(tmp_lib, lib)
    return lib
