"""Physical quantities written with units: parsing to SI and describing a target unit.

:func:`parse_quantity` converts a value such as ``"0.15 deg/sqrt(h)"``, ``"0.05 mg"``
(milli-g0) or ``"50 µg/√Hz"`` once to its SI target unit (a float), with one shared
:class:`pint.UnitRegistry` (:func:`get_ureg`, created on first use; common declarations
are converted without pint, to the same float). :func:`describe_unit` names the kind of
quantity a target unit is and gives examples for messages. The accepted syntax (``√``,
``sqrt()``, ``°``, ``^``, ``g`` as standard gravity, angles as a dimension of their own)
is described in :mod:`strapdown.config`. A bad value is a
:class:`~strapdown.config.errors.ConfigError`.
"""
from __future__ import annotations

import math
import re
from collections.abc import Mapping
from typing import Any

from strapdown.config.errors import ConfigError

__all__ = ["G0", "get_ureg", "parse_quantity", "describe_unit"]

#: Standard gravity [m/s²]; ``g``, ``mg``, ``µg`` in acceleration-like units.
G0 = 9.80665


# ---------------------------------------------------------------------- units
_UREG = None


def get_ureg():
    """The shared :class:`pint.UnitRegistry` (created on first use).

    Also available as ``strapdown.config.ureg``. Its ``g0`` (alias of
    ``standard_gravity``) is 9.80665 m/s².
    """
    global _UREG
    if _UREG is None:
        import pint

        reg = pint.UnitRegistry()
        if abs(reg.Quantity(1.0, "g0").to("m/s**2").magnitude - G0) > 0.0:  # pragma: no cover
            raise RuntimeError("pint's standard gravity g0 is not 9.80665 m/s^2")
        _UREG = reg
    return _UREG




_LEADING_NUMBER = re.compile(r"^\s*[-+]?(?:\d[\d_]*\.?[\d_]*|\.\d+)(?:[eE][-+]?\d+)?(?![A-Za-z_])"
                             r"|^\s*[-+]?(?:nan|inf)\b", re.IGNORECASE)
_G_TOKEN = re.compile(r"(?<![A-Za-z_µμ])([mnuµμ]?)g(?![A-Za-z_0-9µμ])")
_IDENT = r"[A-Za-z_µμ°][A-Za-z_0-9µμ]*"


def _replace_sqrt(text: str) -> str:
    """``√x``, ``√(x)``, ``sqrt(x)`` -> ``(x)**0.5`` (balanced parentheses)."""
    text = re.sub(r"√\s*(" + _IDENT + r"|[0-9.]+)", r"sqrt(\1)", text)
    text = text.replace("√", "sqrt")
    out = []
    i = 0
    while True:
        m = re.compile(r"\bsqrt\s*\(").search(text, i)
        if not m:
            out.append(text[i:])
            break
        out.append(text[i:m.start()])
        depth, j = 1, m.end()
        while j < len(text) and depth:
            depth += {"(": 1, ")": -1}.get(text[j], 0)
            j += 1
        if depth:
            raise ValueError("unbalanced parentheses after sqrt")
        inner = _replace_sqrt(text[m.end():j - 1])
        out.append(f"(({inner})**0.5)")
        i = j
    return "".join(out)


def _prepare(text: str, gravity: bool) -> str:
    text = text.strip().replace("^", "**").replace("⋅", "*").replace("·", "*")
    text = _replace_sqrt(text)
    if gravity:
        text = _G_TOKEN.sub(lambda m: m.group(1) + "g0", text)
    return text


# (description, example units) by target unit; matched by dimension + angle power
_KINDS: tuple[tuple[str, str, str], ...] = (
    ("deg/h", "an angular rate", "'deg/h'"),
    ("deg", "an angle", "'deg' or 'arcsec'"),
    ("deg/sqrt(h)", "an angle random walk", "'deg/sqrt(h)' or 'deg/h/sqrt(Hz)'"),
    ("deg/h/sqrt(h)", "a rate random walk", "'deg/h/sqrt(h)'"),
    ("deg/s**2", "an angular acceleration", "'deg/s^2'"),
    ("m/s**2", "an acceleration", "'mg' or 'm/s^2'"),
    ("m/s/sqrt(h)", "a velocity random walk", "'m/s/sqrt(h)' or 'ug/sqrt(Hz)'"),
    ("m/s**2/sqrt(s)", "an acceleration random walk", "'m/s^2/sqrt(h)'"),
    ("s", "a time", "'s' or 'ms'"),
    ("Hz", "a frequency", "'Hz'"),
    ("m", "a length", "'m' or 'km'"),
    ("m/s", "a speed", "'m/s' or 'km/h'"),
    ("rad/s/(m/s**2)", "a g-sensitivity", "'deg/h/g'"),
    ("", "a dimensionless number", "'ppm' or '%'"),
)
_KIND_CACHE: dict[str, tuple[str, str]] = {}


def _signature(q) -> tuple:
    """(pint dimensionality, power of radian) of a quantity or unit."""
    root = q.to_root_units() if hasattr(q, "to_root_units") else q
    rad = dict(root.unit_items()).get("radian", 0.0)
    dims = tuple(sorted((k, round(float(v), 9)) for k, v in q.dimensionality.items()))
    return dims, round(float(rad), 9)


def _target(unit: str):
    reg = get_ureg()
    if unit in ("", "1", "dimensionless"):
        return reg.Quantity(1.0, "dimensionless")
    return reg.Quantity(1.0, reg.parse_units(_prepare(unit, gravity=True)))


def describe_unit(unit: str) -> tuple[str, str]:
    """``(description, examples)`` of a target unit, e.g. ('an angular rate', "'deg/h'")."""
    if unit not in _KIND_CACHE:
        sig = _signature(_target(unit))
        for example, desc, shown in _KINDS:
            if _signature(_target(example)) == sig:
                _KIND_CACHE[unit] = (desc, shown)
                break
        else:
            _KIND_CACHE[unit] = (f"a quantity in units of '{unit}'", f"'{unit}'")
    return _KIND_CACHE[unit]


def _first_example(unit: str) -> str:
    return describe_unit(unit)[1].split("'")[1]


def _is_dimensionless(unit: str) -> bool:
    return _signature(_target(unit)) == ((), 0.0)


def _type_name(value: Any) -> str:
    if isinstance(value, bool):
        return f"a boolean ({str(value).lower()})"
    if isinstance(value, int):
        return f"an integer ({value})"
    if isinstance(value, float):
        return f"a number ({value!r})"
    if isinstance(value, str):
        return f"a string ({_short(repr(value))})"
    if isinstance(value, Mapping):
        return "a table"
    if isinstance(value, (list, tuple)):
        return "an array"
    return f"a {type(value).__name__}"


def _short(text: str, n: int = 50) -> str:
    return text if len(text) <= n else text[: n - 3] + "..."


def _number(text: str) -> float | None:
    try:
        return float(text)
    except ValueError:
        return None


#: ``{target unit: {unit as written: factor}}`` of the common declarations converted
#: without pint (:func:`_quick_quantity`). Each factor is the double pint's own
#: conversion gives (``Quantity(1.0, unit).to(target)``; checked by the test suite),
#: and pint converts ``"v unit"`` as ``v * factor``: the result is the same float.
_QUICK_UNITS: dict[str, dict[str, float]] = {
    "s": {"s": 1.0, "ms": 0.001, "us": 1e-06, "min": 60.0, "h": 3600.0},
    "m": {"m": 1.0, "km": 1000.0, "cm": 0.01, "mm": 0.001},
    "m/s": {"m/s": 1.0, "km/h": 0.2777777777777778},
    "Hz": {"Hz": 1.0, "kHz": 1000.0},
    "rad": {"rad": 1.0, "mrad": 0.001, "urad": 1e-06, "deg": 0.017453292519943295,
            "arcsec": 4.84813681109536e-06},
    "rad/s": {"rad/s": 1.0, "deg/s": 0.017453292519943295, "deg/h": 4.84813681109536e-06},
    "m/s**2": {"m/s**2": 1.0, "m/s^2": 1.0, "g": 9.80665, "mg": 0.00980665,
               "ug": 9.806649999999999e-06},
    "1/s": {"Hz": 1.0, "1/s": 1.0},
    "rad/s**0.5": {"deg/sqrt(h)": 0.0002908882086657216, "rad/sqrt(s)": 1.0,
                   "deg/h/sqrt(Hz)": 4.84813681109536e-06},
    "m/s**1.5": {"m/s/sqrt(h)": 0.016666666666666666, "ug/sqrt(Hz)": 9.806649999999999e-06,
                 "mg/sqrt(Hz)": 0.00980665, "ft/s/sqrt(h)": 0.0050799999999999994},
    "s/rad": {"ppm/(deg/s)": 5.729577951308232e-05},
    "rad/s/(m/s**2)": {"deg/h/g": 4.94372370900905e-07},
    "s**2/m": {"ug/g^2": 1.0197162129779283e-07},
    "": {"ppm": 1e-06, "%": 0.01},
}
_QUICK_UNITS["m/s"]["ft/s"] = 0.30479999999999996
_QUICK_RE = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*"
                       r"([A-Za-z%/*^()0-9.]+)\s*$")
_DIMENSIONLESS = ("", "1", "dimensionless")


def _quick_quantity(value: Any, target_unit: str, bare_unit: str | None = None
                    ) -> float | None:
    """``value`` in ``target_unit`` without pint for a plain ``"<number> <unit>"`` of
    :data:`_QUICK_UNITS` (or a finite bare number for a dimensionless target without
    ``bare_unit``); None for anything else (then pint parses it, with its messages)."""
    bare = bare_unit is None and target_unit in _DIMENSIONLESS
    if isinstance(value, str):
        if bare:
            number = _number(value)          # a bare number, as parse_quantity reads it
            if number is not None:
                return number if math.isfinite(number) else None
        table = _QUICK_UNITS.get(target_unit)
        if table is None:
            return None
        m = _QUICK_RE.match(value)
        if m is None or m.group(2) not in table:
            return None
        result = float(m.group(1)) * table[m.group(2)]
        return result if math.isfinite(result) else None
    if isinstance(value, (int, float)) and not isinstance(value, bool) and bare:
        try:
            number = float(value)
        except OverflowError:            # an integer beyond float: the slow path reports it
            return None
        return number if math.isfinite(number) else None
    return None


def parse_quantity(value: Any, target_unit: str, key: str | None = None,
                   source: str | None = None, *, bare_unit: str | None = None) -> float:
    """Convert a quantity with units to a float in ``target_unit``.

    Parameters
    ----------
    value
        A string with units (``"0.15 deg/sqrt(h)"``, ``"0.05 mg"``,
        ``"50 µg/√Hz"``, ``"100 ppm"``, ``"10 ms"``), a :class:`pint.Quantity`,
        or a bare number (accepted only with ``bare_unit`` or for a
        dimensionless target).
    target_unit
        SI unit of the result, e.g. ``"rad/s"``, ``"rad/s**0.5"``,
        ``"m/s**2"``, ``"s"``, ``""`` (dimensionless).
    key, source
        Dotted key and file name for error messages.
    bare_unit
        Unit of a bare number (for keys that name their unit, e.g.
        ``bias_deg_h``); without it a bare number is an error unless the
        target is dimensionless.

    Returns
    -------
    float
        The magnitude in ``target_unit``.

    Raises
    ------
    ConfigError
        ``number 0.15 has no unit; expected an angular rate such as
        '0.15 deg/h'``, ``'5 m/s' has the wrong dimension; expected an angular
        rate such as 'deg/h'``, unknown unit, unparsable text, wrong type.

    Examples
    --------
    >>> round(parse_quantity("1 deg/h", "rad/s") * 180 / 3.141592653589793 * 3600, 12)
    1.0
    """
    quick = _quick_quantity(value, target_unit, bare_unit)
    if quick is not None:
        return quick
    reg = get_ureg()
    desc, examples = describe_unit(target_unit)
    gravity = "[mass]" not in str(_target(target_unit).dimensionality)

    def fail(message: str) -> ConfigError:
        return ConfigError(message, file=source, key=key)

    if isinstance(value, bool) or not isinstance(value, (int, float, str)) and \
            not hasattr(value, "dimensionality"):
        raise fail(f"expected {desc} such as {examples}, got {_type_name(value)}")
    if isinstance(value, str) and _number(value) is not None:
        value = _number(value)
    if isinstance(value, (int, float)):
        try:
            number = float(value)
        except OverflowError:            # a TOML integer of hundreds of digits
            number = math.inf
        if not math.isfinite(number):
            raise fail(f"value {value!r} is not finite")
        if bare_unit is not None:
            return float(reg.Quantity(number, reg.parse_units(_prepare(bare_unit, gravity)))
                         .to(_target(target_unit).units).magnitude)
        if _is_dimensionless(target_unit):
            return number
        raise fail(f"number {value!r} has no unit; expected {desc} such as "
                   f"'{value!r} {_first_example(target_unit)}' (write it as a string with the "
                   "unit)")
    if isinstance(value, str):
        text = value
        if not text.strip():
            raise fail(f"empty value; expected {desc} such as {examples}")
        if not _LEADING_NUMBER.match(text):
            raise fail(f"{_short(repr(text))} does not start with a number; expected {desc} "
                       f"such as '1 {_first_example(target_unit)}'")
        try:
            q = reg.parse_expression(_prepare(text, gravity))
        except Exception as exc:  # pint raises many types (UndefinedUnitError, TokenError ...)
            if type(exc).__name__ == "UndefinedUnitError":
                names = getattr(exc, "unit_names", None) or exc.args or ("?",)
                name = names if isinstance(names, str) else names[0]
                raise fail(f"unknown unit '{name}' in {text!r}; expected {desc} such as "
                           f"{examples}") from None
            raise fail(f"cannot parse {text!r} as a quantity; expected {desc} such as "
                       f"{examples}") from None
        if not hasattr(q, "dimensionality"):
            q = reg.Quantity(q, "dimensionless")
    else:
        text = str(value)
        q = value
    if not dict(q.unit_items()) and not _is_dimensionless(target_unit):
        if bare_unit is not None:
            return parse_quantity(float(q.magnitude), target_unit, key, source,
                                  bare_unit=bare_unit)
        raise fail(f"{text!r} has no unit; expected {desc} such as "
                   f"'{_short(text.strip())} {_first_example(target_unit)}'")
    if _signature(q) != _signature(_target(target_unit)):
        raise fail(f"{_short(repr(text))} has the wrong dimension "
                   f"({_describe_dims(q)}); expected {desc} such as {examples}")
    magnitude = q.to(_target(target_unit).units).magnitude
    try:
        result = float(magnitude)
    except TypeError:
        raise fail(f"expected a single value, got {_short(repr(text))}") from None
    if not math.isfinite(result):
        raise fail(f"value {_short(repr(text))} is not finite")
    return result


def _describe_dims(q) -> str:
    for example, desc, _ in _KINDS:
        if _signature(_target(example)) == _signature(q):
            return desc
    dims = str(q.dimensionality)
    return "dimensionless" if dims == "dimensionless" else dims
