"""Hostile files: a result file's run keys and an FMU archive cannot touch anything outside
the cache or the temporary folder, cannot fill the disk, and fail in one line.

Each security case takes a snapshot of the folders around it (every path with its bytes)
before the call and asserts it unchanged after: "nothing outside the temp or cache folder
changed" is checked, not assumed.
"""

import json
import os
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

import pytest

from ngt_fullcar import fmu_archive
from ngt_fullcar.errors import FMUError, ParameterError
from ngt_fullcar.fmu_archive import FmuArchive, check_xml
from ngt_fullcar.model.fda_fmu import FDAFmuBank, check_fmu
from ngt_fullcar.fda import PRESETS
from ngt_fullcar.results import rebuild
from ngt_fullcar.runner import Cache, check_key

CLI = [sys.executable, "-m", "ngt_fullcar"]


def snapshot(root: Path) -> dict:
    """Every path under ``root`` with its bytes (folders as None)."""
    out = {}
    for p in sorted(Path(root).rglob("*")):
        out[str(p.relative_to(root))] = None if p.is_dir() else p.read_bytes()
    return out


def one_line(r, needle: str) -> str:
    assert r.returncode == 2, (r.returncode, r.stderr[-2000:])
    assert "Traceback" not in r.stderr, r.stderr
    err = [ln for ln in r.stderr.splitlines() if ln.startswith("ngt-fullcar")]
    assert len(err) == 1, r.stderr
    assert needle in err[0], err[0]
    return err[0]


# --------------------------------------------------------------------------
# run keys in a result file
# --------------------------------------------------------------------------

@pytest.fixture
def victim_layout(tmp_path):
    """A cache, a results folder and, beside them, a victim folder that looks like a run."""
    victim = tmp_path / "victim"
    victim.mkdir()
    (victim / "summary.json").write_text(json.dumps({"key": "x"}))
    (victim / "precious.txt").write_text("the user's data")
    cache = tmp_path / "work" / "cache"
    cache.mkdir(parents=True)
    res = tmp_path / "work" / "results"
    res.mkdir()
    return tmp_path, victim, cache, res


@pytest.mark.parametrize("key", ["../../victim", "ABSOLUTE", "../victim", "0123456789abcdef/..",
                                 "0123456789ABCDEF", "", 17, None, "corrupt", "locks"])
def test_a_result_file_key_cannot_reach_outside_the_cache(victim_layout, key):
    root, victim, cache, res = victim_layout
    if key == "ABSOLUTE":
        key = str(victim)
    before = snapshot(root)
    path = res / "table_5_2.json"
    path.write_text(json.dumps({"kind": "table52", "meta": {}, "rows": [],
                                "report_runs": [{"label": "baseline", "seed": 1, "key": key}]}))
    before = snapshot(root)
    with pytest.raises(ParameterError, match=r"report_runs\[0\]\.key = .* is not a run key"):
        rebuild(path, res, cache)
    assert snapshot(root) == before, "a refused key changed files"
    assert not (cache / "corrupt").exists()


def test_the_cli_refuses_a_crafted_key_in_one_line(victim_layout):
    root, victim, cache, res = victim_layout
    path = res / "table_5_2.json"
    path.write_text(json.dumps({"kind": "table52", "meta": {}, "rows": [],
                                "report_runs": [{"key": "../../../victim"}]}))
    before = snapshot(root)
    r = subprocess.run(CLI + ["report", str(path), "--cache", str(cache)], capture_output=True,
                       text=True, timeout=120)
    one_line(r, "is not a run key: must be 16 hex digits")
    assert snapshot(root) == before


def test_cache_paths_take_only_run_keys(tmp_path):
    c = Cache(tmp_path / "c")
    assert c.path("0123456789abcdef") == tmp_path / "c" / "0123456789abcdef"
    assert check_key("fedcba9876543210") == "fedcba9876543210"
    for bad in ("0123456789abcde", "0123456789abcdef0", "0123456789abcdeg", "../x", "/etc"):
        with pytest.raises(ParameterError, match="is not a run key"):
            c.path(bad)
        with pytest.raises(ParameterError):
            c.quarantine(bad, "test")


def test_quarantine_moves_a_link_not_its_target(tmp_path, capsys):
    """An entry that is a symbolic link to a folder elsewhere: the link moves, the folder stays."""
    victim = tmp_path / "victim"
    victim.mkdir()
    (victim / "summary.json").write_text("{}")
    cache = tmp_path / "c"
    cache.mkdir()
    key = "0123456789abcdef"
    (cache / key).symlink_to(victim, target_is_directory=True)
    before = snapshot(victim)
    assert Cache(cache).load(key, need_series=False) is None
    assert snapshot(victim) == before and victim.is_dir()
    moved = list((cache / "corrupt").iterdir())
    assert len(moved) == 1 and moved[0].is_symlink()
    assert "moved to" in capsys.readouterr().err


def test_quarantine_says_so_when_nothing_could_be_moved(tmp_path, capsys):
    cache = tmp_path / "c"
    cache.mkdir()
    (cache / "corrupt").write_text("a file where the corrupt/ folder should be")
    Cache(cache).quarantine("0123456789abcdef", "test")
    err = capsys.readouterr().err
    assert "could not be moved aside" in err and "moved to" not in err


# --------------------------------------------------------------------------
# FMU archives
# --------------------------------------------------------------------------

def _copy_fmu(src: Path, dst: Path, extra: dict | None = None, drop=(), replace=None,
              compression=zipfile.ZIP_DEFLATED) -> Path:
    """Our FMU with members added (name -> bytes), dropped or replaced."""
    replace = replace or {}
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w", compression) as zout:
        for info in zin.infolist():
            if info.filename in drop:
                continue
            zout.writestr(info.filename, replace.get(info.filename, zin.read(info.filename)))
        for name, data in (extra or {}).items():
            zout.writestr(name, data)
    return dst


@pytest.fixture
def temp_dir(tmp_path, monkeypatch):
    """The process's temporary folder, redirected into tmp_path (to see what is left in it)."""
    t = tmp_path / "tmp"
    t.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(t))
    return t


def test_a_bomb_beside_the_binary_is_never_extracted(tmp_path, fmu_file, temp_dir):
    """64 MB of zeros in documentation/ (65 kB compressed): the bank extracts only what it needs."""
    bomb = _copy_fmu(fmu_file, tmp_path / "bomb.fmu",
                     {"documentation/huge.bin": bytes(64 * 2 ** 20)})
    assert bomb.stat().st_size < 2 ** 20
    bank = FDAFmuBank(bomb, [PRESETS["case1"]])
    try:
        unz = Path(bank._unzip)
        files = sorted(str(p.relative_to(unz)) for p in unz.rglob("*") if p.is_file())
        assert files == ["binaries/linux64/FDA.so", "modelDescription.xml"]
        size = sum((unz / f).stat().st_size for f in files)
        assert size < 2 ** 20, size
    finally:
        bank.close()
    assert list(temp_dir.iterdir()) == [], "the extracted FMU is removed on close"


def test_a_bomb_in_the_binary_is_refused_and_cleaned_up(tmp_path, fmu_file, temp_dir):
    """The binary member inflates 1000x (3 MB of zeros): refused by the ratio cap (200)."""
    bomb = _copy_fmu(fmu_file, tmp_path / "bomb.fmu",
                     replace={"binaries/linux64/FDA.so": bytes(3 * 2 ** 20)})
    with pytest.raises(FMUError, match=r"inflates more than 200x"):
        FDAFmuBank(bomb, [PRESETS["case1"]])
    assert list(temp_dir.iterdir()) == []


def test_the_size_cap_counts_inflated_bytes(tmp_path, fmu_file, temp_dir, monkeypatch):
    """A member larger than the cap is stopped when the cap is reached, whatever it claims."""
    monkeypatch.setattr(fmu_archive, "MAX_MEMBER_BYTES", 2 ** 14)
    with pytest.raises(FMUError, match=rf"inflates beyond {2 ** 14} bytes"):
        FmuArchive(fmu_file).extract("FDA")
    assert list(temp_dir.iterdir()) == []


def test_a_huge_model_description_is_refused(tmp_path, fmu_file):
    xml = b"<fmiModelDescription fmiVersion='2.0'>" + b" " * (17 * 2 ** 20) + b"</fmiModelDescription>"
    bad = _copy_fmu(fmu_file, tmp_path / "xml.fmu", replace={"modelDescription.xml": xml},
                    compression=zipfile.ZIP_STORED)    # ratio 1: only the XML cap can stop it
    with pytest.raises(FMUError, match=rf"modelDescription.xml inflates beyond {16 * 2 ** 20}"):
        check_fmu(bad)


@pytest.mark.parametrize("name,why", [("/tmp/evil.so", "an absolute path"),
                                      ("binaries\\linux64\\FDA.so", "a backslash"),
                                      ("resources/../../evil", "'..'"),
                                      ("C:/evil.dll", "an absolute path")])
def test_unsafe_member_names_are_refused_in_one_line(tmp_path, fmu_file, temp_dir, name, why):
    bad = _copy_fmu(fmu_file, tmp_path / "bad.fmu", {name: b"x"})
    with pytest.raises(FMUError, match=f"with {why}: refused") as ei:
        FDAFmuBank(bad, [PRESETS["case1"]])
    assert "\n" not in str(ei.value)
    assert list(temp_dir.iterdir()) == []
    assert not Path("/tmp/evil.so").exists()


def test_a_corrupt_member_is_one_line_and_leaves_no_folder(tmp_path, fmu_file, temp_dir):
    """Garble the deflated bytes of the binary: zlib's or the CRC's error becomes one line."""
    good = _copy_fmu(fmu_file, tmp_path / "good.fmu")
    data = bytearray(good.read_bytes())
    with zipfile.ZipFile(good) as z:
        info = z.getinfo("binaries/linux64/FDA.so")
    start = info.header_offset + 30 + len(info.filename.encode()) + len(info.extra)
    for i in range(start + 100, start + 400):
        data[i] ^= 0x5A
    bad = tmp_path / "corrupt.fmu"
    bad.write_bytes(bytes(data))
    with pytest.raises(FMUError, match=r"member binaries/linux64/FDA.so is corrupt") as ei:
        FDAFmuBank(bad, [PRESETS["case1"]])
    assert "\n" not in str(ei.value)
    assert list(temp_dir.iterdir()) == []


def test_only_resources_and_the_platform_binary_are_extracted(tmp_path, fmu_file, temp_dir):
    fmu = _copy_fmu(fmu_file, tmp_path / "res.fmu", {"resources/table.txt": b"1 2 3",
                                                    "binaries/win64/FDA.dll": b"MZ",
                                                    "sources/extra.c": b"int x;"})
    unz = FmuArchive(fmu).extract("FDA")
    files = sorted(str(p.relative_to(unz)) for p in unz.rglob("*") if p.is_file())
    assert files == ["binaries/linux64/FDA.so", "modelDescription.xml", "resources/table.txt"]


def test_the_cli_reports_a_bomb_in_one_line_and_cleans_up(tmp_path, fmu_file):
    bomb = _copy_fmu(fmu_file, tmp_path / "bomb.fmu",
                     replace={"binaries/linux64/FDA.so": bytes(3 * 2 ** 20)})
    t = tmp_path / "tmp"
    t.mkdir()
    r = subprocess.run(CLI + ["run", "--case", "1", "--fda", "fmu", "--fmu", str(bomb),
                              "--duration-s", "6", "--out", str(tmp_path / "o")],
                       capture_output=True, text=True, timeout=300, env=dict(os.environ, TMPDIR=str(t)))
    one_line(r, "inflates more than 200x")
    assert list(t.iterdir()) == []


# --------------------------------------------------------------------------
# the XML parser
# --------------------------------------------------------------------------

def test_an_external_entity_is_never_resolved(tmp_path, fmu_file):
    secret = tmp_path / "secret.txt"
    secret.write_text("SECRET-MARKER-42")
    md = zipfile.ZipFile(fmu_file).read("modelDescription.xml").decode()
    body = md.split("?>", 1)[1] if md.startswith("<?xml") else md
    xxe = (f'<?xml version="1.0"?>\n<!DOCTYPE fmiModelDescription [<!ENTITY x SYSTEM '
           f'"file://{secret}">]>' + body.replace('description="', 'description="&x;', 1))
    bad = _copy_fmu(fmu_file, tmp_path / "xxe.fmu", replace={"modelDescription.xml": xxe.encode()})
    with pytest.raises(FMUError, match="declares a DTD") as ei:
        check_fmu(bad)
    assert "SECRET-MARKER-42" not in str(ei.value)
    # and the hardened parser itself leaves the entity unresolved
    from lxml import etree
    parser = etree.XMLParser(resolve_entities=False, no_network=True, load_dtd=False,
                             dtd_validation=False, huge_tree=False)   # fmu_archive's settings
    doc = f'<!DOCTYPE a [<!ENTITY x SYSTEM "file://{secret}">]><a>&x;</a>'.encode()
    assert "SECRET-MARKER-42" not in etree.tostring(etree.fromstring(doc, parser)).decode()
    assert "SECRET-MARKER-42" in secret.read_text()   # the marker is there to be found


def test_billion_laughs_is_refused_before_expansion():
    lol = (b'<?xml version="1.0"?><!DOCTYPE lolz [<!ENTITY lol "lol">'
           + b"".join(b'<!ENTITY lol%d "%s">' % (i, (b"&lol%d;" % (i - 1) if i > 1 else b"&lol;") * 10)
                      for i in range(1, 10))
           + b']><fmiModelDescription fmiVersion="2.0">&lol9;</fmiModelDescription>')
    with pytest.raises(FMUError, match="declares a DTD"):
        check_xml(lol, "FMU 'lol.fmu'")


def test_validation_names_its_first_problem(tmp_path, fmu_file):
    md = zipfile.ZipFile(fmu_file).read("modelDescription.xml").decode()
    bad = _copy_fmu(fmu_file, tmp_path / "inval.fmu",
                    replace={"modelDescription.xml": md.replace("fmiVersion=\"2.0\"",
                                                                "fmiVersion=\"2.0\" bogusAttr=\"1\"", 1)})
    with pytest.raises(FMUError, match=r"is not valid: .*bogusAttr") as ei:
        check_fmu(bad)
    assert "\n" not in str(ei.value)


def test_a_fifo_is_named_as_a_fifo(tmp_path):
    fifo = tmp_path / "pipe.fmu"
    os.mkfifo(fifo)
    with pytest.raises(FMUError, match="is a FIFO: give a regular file"):
        check_fmu(fifo)
    with pytest.raises(FMUError, match="is a device"):
        check_fmu("/dev/zero")


# --------------------------------------------------------------------------
# a wrong FMU does not run silently (first-use harmonic check)
# --------------------------------------------------------------------------

def _swapped(fmu_file: Path, dst: Path) -> Path:
    """Our FMU with the value references of the car and frame force outputs swapped."""
    with zipfile.ZipFile(fmu_file) as z:
        md = z.read("modelDescription.xml").decode()
    md = (md.replace('name="carforce_out" valueReference="20"', 'name="carforce_out" valueReference="X"')
            .replace('name="frameforce_out" valueReference="21"',
                     'name="frameforce_out" valueReference="20"')
            .replace('name="carforce_out" valueReference="X"', 'name="carforce_out" valueReference="21"'))
    assert 'name="frameforce_out" valueReference="20"' in md
    return _copy_fmu(fmu_file, dst, replace={"modelDescription.xml": md.encode()})


def test_a_wrong_fmu_is_refused_on_first_use(tmp_path, fmu_file, monkeypatch):
    """Swapped output references: the harmonic check finds the forces wrong by order 1
    (against 1 % allowed) and refuses in one line naming the check and the way around it;
    our own FMU passes (error 1e-6), and its pass is remembered by the file's digest."""
    from ngt_fullcar.commands import common
    monkeypatch.setenv("NGT_CACHE_DIR", str(tmp_path / "cache"))
    bad = _swapped(fmu_file, tmp_path / "swapped.fmu")
    with pytest.raises(FMUError, match="failed its first-use check.*--skip-fmu-check") as exc:
        common.checked_fmu(bad)
    assert float(str(exc.value).split("differ from the FDA equations by ")[1].split(" ")[0]) > 0.3
    assert not list((tmp_path / "cache" / "fmu_checks").glob("*.json"))   # a failure is not kept
    assert common.checked_fmu(bad, skip_check=True) == str(bad)           # the user's choice
    good = common.first_use_check(fmu_file)
    assert good["max_relative_error"] < 1e-4 and not good["cached"]
    assert common.first_use_check(fmu_file)["cached"]


def test_the_cli_refuses_a_wrong_fmu_in_one_line(tmp_path, fmu_file):
    bad = _swapped(fmu_file, tmp_path / "swapped.fmu")
    env = {**os.environ, "NGT_CACHE_DIR": str(tmp_path / "cache")}
    r = subprocess.run(CLI + ["run", "--case", "2", "--fda", "fmu", "--fmu", str(bad),
                              "--duration-s", "2", "--out", str(tmp_path / "o")],
                       capture_output=True, text=True, timeout=300, env=env)
    line = one_line(r, "first-use check")
    assert "swapped.fmu" in line and not (tmp_path / "o" / "summary.json").exists()
