"""The Python examples of the README and the docs run, so that they cannot rot."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGES = ["README.md", "docs/model/fullcar.md"]


def _blocks(page: str) -> list[str]:
    text = (ROOT / page).read_text()
    return re.findall(r"```python\n(.*?)```", text, flags=re.S)


@pytest.mark.parametrize("page", PAGES)
def test_python_examples_run(page, tmp_path, monkeypatch):
    blocks = _blocks(page)
    assert blocks, f"{page} has no Python example"
    monkeypatch.chdir(tmp_path)           # examples write into out/...
    for code in blocks:
        scope: dict = {}
        exec(compile(code, f"{page} example", "exec"), scope)   # noqa: S102 - our own docs
