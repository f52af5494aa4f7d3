"""The result of a study: a dataclass that saves to and loads from JSON.

A study is a pure function ``compute(config, runner) -> Result``. The result holds
numbers only (no prose, no plots); ``ngt_fullcar.render`` turns it into
markdown, CSV, PNG and HTML. ``meta`` says how it was made: the command, the
settings, the software.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import UserError
from ..io import atomic_write_json, read_json


@dataclass
class Result:
    """A study result: ``kind`` (the study), ``data`` (its numbers), ``meta``.

    ``data`` and ``meta`` are JSON-able dicts (SI values; units in key names).
    """

    kind: str
    data: dict
    meta: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        # as it will read back from JSON: non-finite numbers are null already in memory
        self.data = finite(self.data)
        self.meta = finite(self.meta)

    def __getitem__(self, key):
        return self.data[key]

    def to_dict(self) -> dict:
        return {"kind": self.kind, "meta": self.meta, **self.data}

    def save(self, path: str | Path) -> Path:
        """Write the result as JSON (atomically); non-finite numbers become null."""
        path = Path(path)
        atomic_write_json(path, finite(self.to_dict()))
        return path

    @classmethod
    def load(cls, path: str | Path, kind: str | None = None) -> "Result":
        """Read a result written by ``save`` (``kind`` checked if given)."""
        path = Path(path)
        d = read_json(path, UserError, "does not exist (run the study first)")
        if not isinstance(d, dict):
            raise UserError(f"{path} is not a study result")
        k = d.pop("kind", None)
        if kind is not None and k != kind:
            raise UserError(f"{path} holds a {k!r} result, not {kind!r}")
        meta = d.pop("meta", {})
        return cls(k or "", d, meta)


def finite(obj):
    """``obj`` with every non-finite float as None: JSON has no NaN/Infinity."""
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, dict):
        return {k: finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [finite(v) for v in obj]
    return obj
