"""Planner parameters: small self-checking dataclasses built from user-supplied mappings."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import TypeVar

from planner.errors import ParamError

__all__ = ["ParamError", "build_params", "check_range", "param_names"]

P = TypeVar("P")


def check_range(name: str, value, low: float, high: float, *, low_open: bool = False,
                high_open: bool = False) -> None:
    """Raise :class:`ParamError` unless ``value`` is a finite number in the interval from ``low`` to ``high``
    (closed unless ``low_open`` / ``high_open``); NaN and infinities are always refused."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ParamError(name, f"expected a finite number, got {_short(value)}")
    if value < low or value > high or (low_open and value == low) or (high_open and value == high):
        interval = f"{'(' if low_open else '['}{low:g}, {high:g}{')' if high_open else ']'}"
        raise ParamError(name, f"must lie in {interval}, got {value:g}")


def _short(value, limit: int = 60) -> str:
    text = repr(value[: limit + 1] if isinstance(value, str) else value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def build_params(cls: type[P], params: P | Mapping | None) -> P:
    """An instance of the parameter dataclass ``cls`` from None, an instance, or a mapping of overrides.

    An unknown key raises :class:`ParamError` listing the valid ones (an option that would do nothing is an
    error, as an unknown scenario key is); values are cast to the field's type so that
    strings from the command line (``--param ants=20``) work, and a value that is not of that type (``ants=1.5``,
    ``keep_allocation_order=maybe``) raises :class:`ParamError` naming the parameter.
    """
    if params is None:
        return cls()
    if isinstance(params, cls):
        return params
    if not isinstance(params, Mapping):
        raise TypeError(f"params must be a {cls.__name__} or a mapping, got {type(params).__name__}")
    fields = {f.name: f for f in dataclasses.fields(cls)}
    unknown = sorted(set(params) - set(fields))
    if unknown:
        raise ParamError(unknown[0], f"unknown parameter; {_valid(fields)}", cls.__name__)
    values = {}
    for key, value in params.items():
        if key not in fields:
            continue
        kind = type(getattr(cls(), key))
        try:
            values[key] = _cast(value, kind)
        except (TypeError, ValueError, OverflowError):
            raise ParamError(key, f"expected {kind.__name__}, got {_short(value)}", cls.__name__) from None
    try:
        return cls(**values)
    except ParamError as exc:
        raise ParamError(exc.name, exc.message, cls.__name__) from None


def param_names(cls: type | None) -> tuple[str, ...]:
    """The parameter names of the dataclass ``cls`` (none for None)."""
    return () if cls is None else tuple(f.name for f in dataclasses.fields(cls))


def _valid(names) -> str:
    return f"valid: {', '.join(names)}" if names else "this planner takes no parameters"


_TRUE, _FALSE = ("1", "true", "yes", "on"), ("0", "false", "no", "off")


def _cast(value, kind: type):
    """``value`` as ``kind``: bools from explicit words only, ints only from whole numbers."""
    if kind is bool:
        if isinstance(value, bool):
            return value
        word = str(value).strip().lower()
        if word in _TRUE or word in _FALSE:
            return word in _TRUE
        raise ValueError(word)
    if kind is int:
        if isinstance(value, bool):
            raise TypeError(value)
        number = float(value) if isinstance(value, str) else value
        if isinstance(number, float) and not number.is_integer():
            raise ValueError(value)
        return int(number)
    return kind(value)
