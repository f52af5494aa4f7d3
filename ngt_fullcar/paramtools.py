"""The machinery of every parameter set: range checks, strict types, dict and TOML round trips.

A parameter set is a frozen dataclass that mixes in ``Params``. Its fields are
SI values with a type hint (``float``, ``int``, ``bool``, ``str``, a tuple of
floats, another parameter set, or an optional parameter set). Values that arrive
from TOML or the command line are checked against those hints before anything is
computed:

* a ``float`` takes an int or a float, never a bool or a string, and must be finite;
* an ``int`` takes an int (or a float with an integral value), never a bool;
* a ``bool`` takes only ``true``/``false``;
* a ``str`` takes only a string.

Unknown keys are rejected with the closest known key as a suggestion. Every error
is a ``ngt_fullcar.errors.ParameterError`` whose message names the parameter
and what it must be.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import tomllib
import types
import typing
from dataclasses import fields, is_dataclass
from pathlib import Path
from typing import Any

from .errors import ParameterError
from .io import regular_file

# --------------------------------------------------------------------------
# checks
# --------------------------------------------------------------------------


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def check(cond: bool, name: str, value: Any, allowed: str) -> None:
    """Raise ParameterError ``name = value is not allowed: must be allowed`` unless ``cond``.

    Parameters
    ----------
    cond : bool
        The condition the value must meet.
    name : str
        The parameter's name in the message.
    value : Any
        Its value (shown with ``repr``).
    allowed : str
        What the value must be, in words.
    """
    if not cond:
        raise ParameterError(f"{name} = {value!r} is not allowed: must be {allowed}")


def check_positive(name: str, value: float) -> None:
    """Raise ParameterError unless ``value`` is a finite number > 0."""
    check(_is_number(value) and math.isfinite(value) and value > 0, name, value,
          "a finite number > 0")


def check_nonnegative(name: str, value: float) -> None:
    """Raise ParameterError unless ``value`` is a finite number >= 0."""
    check(_is_number(value) and math.isfinite(value) and value >= 0, name, value,
          "a finite number >= 0")


def check_finite(name: str, value: float) -> None:
    """Raise ParameterError unless ``value`` is a finite number."""
    check(_is_number(value) and math.isfinite(value), name, value, "a finite number")


def check_choice(name: str, value: str, choices: typing.Iterable[str]) -> None:
    """Raise ParameterError unless ``value`` is one of ``choices`` (with a suggestion).

    Parameters
    ----------
    name : str
        The parameter's name in the message.
    value : str
        Its value.
    choices : iterable of str
        The allowed values (the closest one is suggested).
    """
    choices = list(choices)
    if value not in choices:
        hint = difflib.get_close_matches(str(value), choices, n=1)
        extra = f" (did you mean {hint[0]!r}?)" if hint else ""
        raise ParameterError(f"{name} = {value!r} is not allowed: must be one of "
                             f"{', '.join(choices)}{extra}")


# --------------------------------------------------------------------------
# strict coercion of values against type hints
# --------------------------------------------------------------------------

def _optional_inner(hint):
    """T for ``T | None`` / ``Optional[T]``, else None."""
    origin = typing.get_origin(hint)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(hint) if a is not type(None)]
        if len(args) == 1 and len(typing.get_args(hint)) == 2:
            return args[0]
    return None


def coerce(name: str, value: Any, hint) -> Any:
    """``value`` checked (and converted int -> float) against the type ``hint``.

    Parameters
    ----------
    name : str
        The parameter's name in the message (items of a tuple get ``name[i]``).
    value : Any
        The value, e.g. read from TOML.
    hint : type
        The type hint: float, int, bool, str, ``T | None`` or a tuple type; other hints
        pass the value unchecked.

    Raises
    ------
    ParameterError
        Naming ``name``, the value and the expected type.
    """
    inner = _optional_inner(hint)
    if inner is not None:
        return None if value is None else coerce(name, value, inner)
    if hint is float:
        if not _is_number(value):
            raise ParameterError(f"{name} = {value!r} is not allowed: must be a number")
        v = float(value)
        if not math.isfinite(v):
            raise ParameterError(f"{name} = {value!r} is not allowed: must be a finite number")
        return v
    if hint is int:
        if isinstance(value, float) and value.is_integer() and math.isfinite(value):
            return int(value)
        if not isinstance(value, int) or isinstance(value, bool):
            raise ParameterError(f"{name} = {value!r} is not allowed: must be an integer")
        return value
    if hint is bool:
        if not isinstance(value, bool):
            raise ParameterError(f"{name} = {value!r} is not allowed: must be true or false")
        return value
    if hint is str:
        if not isinstance(value, str):
            raise ParameterError(f"{name} = {value!r} is not allowed: must be a string")
        return value
    if typing.get_origin(hint) is tuple:
        args = typing.get_args(hint)
        if not isinstance(value, (list, tuple)):
            raise ParameterError(f"{name} = {value!r} is not allowed: must be a list")
        item = args[0] if args else float
        if len(args) == 2 and args[1] is Ellipsis or len(args) == 1:
            return tuple(coerce(f"{name}[{i}]", v, item) for i, v in enumerate(value))
        if len(value) != len(args):
            raise ParameterError(f"{name} = {value!r} is not allowed: must be a list of "
                                 f"{len(args)} values")
        return tuple(coerce(f"{name}[{i}]", v, a) for i, (v, a) in enumerate(zip(value, args)))
    return value


# --------------------------------------------------------------------------
# the mixin
# --------------------------------------------------------------------------

class Params:
    """Mixin for frozen parameter dataclasses: ``validate``, dict/TOML round trips, ``replace``.

    Subclasses override ``validate`` (called after construction) with their
    range checks.
    """

    def __post_init__(self) -> None:
        hints = _hints(type(self))
        for f in fields(self):
            v = getattr(self, f.name)
            h = hints.get(f.name)
            if is_dataclass(v) or h is None:
                continue
            object.__setattr__(self, f.name, coerce(f.name, v, h))
        self.validate()

    def validate(self) -> None:  # overridden
        """Check the ranges of the values; raise ParameterError."""

    def replace(self, **changes: Any):
        """A copy with ``changes`` applied (and validated)."""
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict:
        """Nested plain dict of the values (tuples as lists, None kept)."""
        out = {}
        for f in fields(self):
            v = getattr(self, f.name)
            out[f.name] = v.to_dict() if is_dataclass(v) else (list(v) if isinstance(v, tuple) else v)
        return out

    @classmethod
    def from_dict(cls, data: dict, base=None, where: str = ""):
        """Build from a (partial) dict; missing keys keep the ``base`` (or default) values.

        Parameters
        ----------
        data : dict
            Values by field name; nested parameter sets as dicts.
        base : instance, optional
            The values that ``data`` overrides (default: the class defaults).
        where : str
            Prefix for error messages (``"vehicle."``).

        Raises
        ------
        ParameterError
            For an unknown key (with the closest known key as suggestion), a value of
            the wrong type, or a value out of range.
        """
        if not isinstance(data, dict):
            raise ParameterError(f"{where.rstrip('.') or cls.__name__} must be a table of "
                                 f"parameters, not {data!r}")
        base = base if base is not None else cls()
        names = {f.name: f for f in fields(cls)}
        hints = _hints(cls)
        changes = {}
        for key, value in data.items():
            if key not in names:
                hint = difflib.get_close_matches(str(key), list(names), n=1)
                extra = f"; did you mean {where}{hint[0]!r}?" if hint else ""
                raise ParameterError(f"unknown parameter {where}{key!r}{extra} "
                                     f"(known: {', '.join(names)})")
            current = getattr(base, key)
            sub = _param_class(hints.get(key))
            if sub is not None:
                if value is None and _optional_inner(hints.get(key)) is not None:
                    changes[key] = None
                    continue
                if not isinstance(value, dict):
                    raise ParameterError(f"{where}{key} must be a table of parameters, "
                                         f"not {value!r}")
                changes[key] = sub.from_dict(value, current, f"{where}{key}.")
            else:
                changes[key] = coerce(f"{where}{key}", value, hints.get(key))
        try:
            return dataclasses.replace(base, **changes)
        except ParameterError as exc:
            msg = str(exc)
            raise ParameterError(msg if msg.startswith(where) else f"{where}{msg}") from None


def _hints(cls) -> dict:
    return typing.get_type_hints(cls)


def _param_class(hint):
    """The Params subclass of a field hint (``X`` or ``X | None``), else None."""
    if hint is None:
        return None
    inner = _optional_inner(hint) or hint
    if isinstance(inner, type) and issubclass(inner, Params):
        return inner
    return None


# --------------------------------------------------------------------------
# TOML files
# --------------------------------------------------------------------------

#: the largest parameter file [bytes]: 1 MB, a thousand times a full one
MAX_TOML_BYTES = 1 << 20
#: the deepest nesting of tables and arrays a parameter file may have (ours: 3)
MAX_TOML_DEPTH = 8


def read_toml(path: str | Path, what: str = "params file") -> dict:
    """The tables of a TOML file, or a one-line ParameterError naming the file.

    A missing file, a folder, a file that is not UTF-8 text and invalid TOML are
    each reported in one line.
    """
    path = regular_file(path, what, MAX_TOML_BYTES, ParameterError)
    try:
        with open(path, "rb") as fh:
            raw = fh.read(MAX_TOML_BYTES + 1)
    except OSError as exc:
        raise ParameterError(f"{what} {str(path)!r} cannot be read: {exc.strerror}") from None
    if len(raw) > MAX_TOML_BYTES:
        raise ParameterError(f"{what} {str(path)!r} grew beyond {MAX_TOML_BYTES} bytes while "
                             "it was read")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ParameterError(f"{what} {str(path)!r} is not UTF-8 text (byte {exc.start}): "
                             "is it a TOML file?") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"{what} {str(path)!r} is not valid TOML: {exc}") from None
    except RecursionError:
        raise ParameterError(f"{what} {str(path)!r} nests too deeply to be a parameter "
                             "file") from None
    if _depth(data) > MAX_TOML_DEPTH:
        raise ParameterError(f"{what} {str(path)!r} nests tables or arrays {_depth(data)} deep: "
                             f"a parameter file has at most {MAX_TOML_DEPTH} levels")
    return data


def _depth(obj, level: int = 0) -> int:
    """How deep tables and arrays nest (stops counting past MAX_TOML_DEPTH + 1)."""
    if level > MAX_TOML_DEPTH or not isinstance(obj, (dict, list)):
        return level
    items = obj.values() if isinstance(obj, dict) else obj
    return max((_depth(v, level + 1) for v in items), default=level + 1)
