"""Configuration files: TOML loading, schema validation and physical units.

A configuration is a TOML file (read with the standard :mod:`tomllib`)
checked against a *schema*: a mapping from key to :class:`Spec` (a leaf value)
or to a nested mapping (a table). Validation returns a new plain ``dict`` with
defaults filled in and every physical quantity converted once to its SI
target unit (a float), so that nothing downstream handles units again.

Quantities are written as strings with units, parsed with one shared
:class:`pint.UnitRegistry` (:data:`ureg`)::

    [imu.gyro]
    arw  = "0.15 deg/sqrt(h)"    # angle random walk   -> rad/sqrt(s)
    bias = "1 °/h"               # angular rate        -> rad/s
    [imu.accel]
    bias = "0.05 mg"             # milli-g0 (NOT milligram) -> m/s^2
    vrw  = "50 µg/√Hz"           # velocity random walk -> m/s/sqrt(s)
    scale_factor = "100 ppm"     # dimensionless
    [run]
    dt   = "10 ms"               # -> s
    rate = "100 Hz"              # -> 1/s

Besides pint's syntax the parser accepts ``√x`` / ``√(x)`` and ``sqrt(x)``
for square roots, ``°`` for degrees and ``^`` for powers. ``g`` with an SI
prefix (``g, mg, ug, µg, μg, ng``) means the standard gravity
``g0 = 9.80665 m/s²`` (pint's ``standard_gravity``) whenever the target unit
has no mass dimension; elsewhere it is the gram.

Angles are a dimension of their own here: pint treats the radian as
dimensionless, so ``"100 Hz"`` would otherwise convert to 100 rad/s and
``"5 ppm"`` to an angle; the parser compares the power of radian of the
quantity and of the target unit as well as pint's dimensionality.

Errors are :class:`ConfigError` (a :class:`~strapdown.errors.InputError`)
printed on one line as ``FILE, line N, key 'a.b.c': message``: unknown key
(with the closest known key), missing required key, wrong type, a number
without a unit where a unit is required, wrong dimension (``expected an
angular rate such as 'deg/h'``), invalid choice (listing the choices), value
out of range, and TOML syntax errors with their line.
"""
from __future__ import annotations

import difflib
import math
import os
import re
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from strapdown.errors import InputError

__all__ = [
    "REQUIRED",
    "Spec",
    "ConfigError",
    "G0",
    "ureg",
    "get_ureg",
    "parse_quantity",
    "validate",
    "load_config",
    "describe_unit",
    "key_lines",
    "decode_text",
    "read_text",
    "read_toml",
    "locate",
]

#: Standard gravity [m/s²]; ``g``, ``mg``, ``µg`` in acceleration-like units.
G0 = 9.80665


class _Required:
    def __repr__(self) -> str:
        return "REQUIRED"

    def __reduce__(self) -> str:
        return "REQUIRED"


#: Marker default of a :class:`Spec` whose key must be given.
REQUIRED: Any = _Required()


class ConfigError(InputError):
    """A bad configuration value; names the file, line (if found) and dotted key.

    ``str()`` is one line: ``FILE, line N, key 'imu.gyro.arw': message``.
    The key is also in :attr:`column` (and :attr:`key`).
    """

    def __init__(self, message: str, file: str | None = None, row: int | None = None,
                 key: str | None = None) -> None:
        self.key = key
        super().__init__(message, file=file, row=row, column=key)

    _column_label = "key"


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


def __getattr__(name: str):
    if name == "ureg":
        return get_ureg()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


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


# ---------------------------------------------------------------------- schema
@dataclass(frozen=True)
class Spec:
    """Specification of one configuration value.

    Parameters
    ----------
    type
        Expected Python type: ``float`` (ints accepted), ``int``, ``bool``,
        ``str``, ``list`` or ``dict``; ``None`` accepts anything. Defaults to
        ``float`` when ``unit`` is given. An ``int`` key takes TOML integers
        only: a float is a type error even when integral (``2.0``: "write it
        without '.0'"), and so are booleans and strings.
    default
        Value used when the key is absent; :data:`REQUIRED` (default) makes
        the key required; ``None`` makes it optional with result ``None``.
        A default is validated like a given value (it may carry a unit).
    choices
        Allowed values.
    unit
        SI target unit of a physical quantity (``"rad/s"``, ``"m/s**2"``,
        ``"rad/s**0.5"``, ``"s"``, ``""`` ...). The value must carry a unit
        (unless ``bare_unit`` is set or the target is dimensionless) and is
        returned as a float in this unit.
    bare_unit
        Unit of a bare number, for keys that name their unit.
    min, max
        Inclusive bounds, in the target unit for quantities.
    exclusive_min
        ``min`` itself is not allowed (``min=0.0, exclusive_min=True``: a
        strictly positive quantity, e.g. a noise sigma that divides).
    items
        For ``type=list``: the :class:`Spec` or table schema of each element;
        for ``type=dict``: of each value of a free-form table.
    length
        Required number of elements of a list.
    doc
        One-line description (for generated documentation and messages).
    """

    type: type | None = None
    default: Any = REQUIRED
    choices: Sequence[Any] | None = None
    unit: str | None = None
    bare_unit: str | None = None
    min: float | None = None
    max: float | None = None
    exclusive_min: bool = False
    items: Spec | Mapping[str, Any] | None = None
    length: int | None = None
    doc: str = ""

    @property
    def required(self) -> bool:
        """True if the key must be given."""
        return self.default is REQUIRED

    def expected(self) -> str:
        """Human description of what the value must be."""
        if self.unit is not None and self.type in (None, float):
            desc, examples = describe_unit(self.unit)
            return f"{desc} such as {examples}"
        if self.choices is not None:
            return "one of " + ", ".join(repr(c) for c in self.choices)
        return _TYPE_WORDS.get(self.type, "a value")


_TYPE_WORDS = {float: "a number", int: "an integer", bool: "true or false", str: "a string",
               list: "an array", dict: "a table", tuple: "an array"}


def _join(prefix: str, key: str) -> str:
    return f"{prefix}.{key}" if prefix else key


def validate(mapping: Mapping[str, Any], schema: Mapping[str, Any],
             source: str | None = "<config>", *, prefix: str = "") -> dict[str, Any]:
    """Check a mapping against a schema; fill defaults; convert quantities to SI.

    Parameters
    ----------
    mapping
        Parsed configuration (e.g. from :func:`tomllib.load`).
    schema
        Key to :class:`Spec` or to a nested schema mapping (a table). A nested
        table may be omitted if all its keys have defaults.
    source
        File name (or ``"--set"``, ``"<defaults>"`` ...) for messages.
    prefix
        Dotted path of ``mapping`` inside the whole configuration.

    Returns
    -------
    dict
        A new dict in schema order: every key present, quantities as floats in
        their target unit, nested tables as dicts.

    Raises
    ------
    ConfigError
        Naming the source and the dotted key.
    """
    if not isinstance(mapping, Mapping):
        raise ConfigError(f"expected a table, got {_type_name(mapping)}", file=source,
                          key=prefix or None)
    for key in mapping:
        if key not in schema:
            known = [str(k) for k in schema]
            close = difflib.get_close_matches(str(key), known, n=1, cutoff=0.6)
            hint = f"; did you mean '{close[0]}'?" if close else ""
            where = f" in table '{prefix}'" if prefix else ""
            raise ConfigError(f"unknown key '{key}'{where}{hint} (known keys: "
                              f"{', '.join(known) if known else 'none'})", file=source,
                              key=_join(prefix, str(key)))
    out: dict[str, Any] = {}
    for key, spec in schema.items():
        path = _join(prefix, key)
        if isinstance(spec, Mapping):
            sub = mapping.get(key, {})
            if not isinstance(sub, Mapping):
                raise ConfigError(f"expected a table, got {_type_name(sub)}", file=source,
                                  key=path)
            out[key] = validate(sub, spec, source, prefix=path)
            continue
        if not isinstance(spec, Spec):
            raise TypeError(f"schema entry {path!r} must be a Spec or a mapping, "
                            f"got {type(spec).__name__}")
        if key in mapping:
            out[key] = _check_value(mapping[key], spec, path, source)
        elif spec.required:
            raise ConfigError(f"missing required key '{path}' ({spec.expected()}"
                              f"{'; ' + spec.doc if spec.doc else ''})", file=source, key=path)
        elif spec.default is None:
            out[key] = None
        else:
            out[key] = _check_value(spec.default, spec, path, source)
    return out


def _check_value(value: Any, spec: Spec, path: str, source: str | None) -> Any:
    def fail(message: str) -> ConfigError:
        return ConfigError(message, file=source, key=path)

    kind = spec.type if spec.type is not None or spec.unit is None else float
    if spec.unit is not None and kind is float:
        result: Any = parse_quantity(value, spec.unit, path, source, bare_unit=spec.bare_unit)
    elif kind is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise fail(f"expected a number, got {_type_name(value)}")
        result = float(value)
        if not math.isfinite(result):
            raise fail(f"expected a finite number, got {value!r}")
    elif kind is int:
        if isinstance(value, bool) or not isinstance(value, int):
            if isinstance(value, float) and value.is_integer():
                raise fail(f"expected an integer, got {value!r} (write it without '.0')")
            raise fail(f"expected an integer, got {_type_name(value)}")
        result = value
    elif kind is bool:
        if not isinstance(value, bool):
            raise fail(f"expected true or false, got {_type_name(value)}")
        result = value
    elif kind is str:
        if not isinstance(value, str):
            raise fail(f"expected a string, got {_type_name(value)}")
        result = value
    elif kind in (list, tuple):
        if not isinstance(value, (list, tuple)):
            raise fail(f"expected an array, got {_type_name(value)}")
        if spec.length is not None and len(value) != spec.length:
            raise fail(f"expected an array of {spec.length} elements, got {len(value)}")
        items = spec.items
        if items is None and spec.unit is not None:
            items = Spec(unit=spec.unit, bare_unit=spec.bare_unit)
        result = [_check_item(v, items, f"{path}[{i}]", source) for i, v in enumerate(value)]
        if kind is tuple or spec.unit is not None:
            result = tuple(result)
    elif kind is dict:
        if not isinstance(value, Mapping):
            raise fail(f"expected a table, got {_type_name(value)}")
        result = {k: _check_item(v, spec.items, _join(path, str(k)), source)
                  for k, v in value.items()}
    elif kind is None:
        result = value
    else:
        if not isinstance(value, kind):
            raise fail(f"expected {kind.__name__}, got {_type_name(value)}")
        result = value
    if spec.choices is not None and result not in spec.choices:
        choices = [str(c) for c in spec.choices]
        close = difflib.get_close_matches(str(result), choices, n=1, cutoff=0.6)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise fail(f"invalid choice {result!r}; expected one of: "
                   f"{', '.join(repr(c) for c in spec.choices)}{hint}")
    if spec.min is not None or spec.max is not None:
        values = result if isinstance(result, (list, tuple)) else [result]
        unit = f" {spec.unit}" if spec.unit else ""
        for v in values:
            if isinstance(v, (int, float)) and not isinstance(v, bool):
                if spec.min is not None and spec.exclusive_min and not v > spec.min:
                    raise fail(f"value {_plain(v)}{unit} is not above {_plain(spec.min)}{unit}; "
                               f"expected a value > {_plain(spec.min)}{unit}")
                if spec.min is not None and v < spec.min:
                    raise fail(f"value {_plain(v)}{unit} is below the minimum "
                               f"{_plain(spec.min)}{unit}")
                if spec.max is not None and v > spec.max:
                    raise fail(f"value {_plain(v)}{unit} is above the maximum "
                               f"{_plain(spec.max)}{unit}")
    return result


def _plain(value: Any) -> str:
    """A number as a user reads it: ``0.0``, ``3`` -- never ``np.float64(0.0)``."""
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, int) or (hasattr(value, "dtype") and value.dtype.kind in "iu"):
        return str(int(value))
    try:
        return repr(float(value))
    except (TypeError, ValueError):
        return str(value)


def _check_item(value: Any, items: Spec | Mapping[str, Any] | None, path: str,
                source: str | None) -> Any:
    if items is None:
        return value
    if isinstance(items, Mapping):
        if not isinstance(value, Mapping):
            raise ConfigError(f"expected a table, got {_type_name(value)}", file=source,
                              key=path)
        return validate(value, items, source, prefix=path)
    return _check_value(value, items, path, source)


# ---------------------------------------------------------------------- files
_TOML_POS = re.compile(r"\s*\(at line (\d+), column (\d+)\)\s*$")
_KEY_PART = r'(?:[A-Za-z0-9_-]+|"(?:[^"\\]|\\.)*"|\'[^\']*\')'
_KEY_RE = re.compile(rf"^\s*({_KEY_PART}(?:\s*\.\s*{_KEY_PART})*)\s*=")
_TABLE_RE = re.compile(rf"^\s*(\[\[?)\s*({_KEY_PART}(?:\s*\.\s*{_KEY_PART})*)\s*\]\]?")


def _split_key(text: str) -> list[str]:
    parts = re.findall(_KEY_PART, text)
    return [p[1:-1] if p[:1] in "\"'" else p for p in parts]


def key_lines(text: str) -> dict[str, int]:
    """Best-effort map from dotted key path (``a.b[1].c``) to its first line in a TOML text."""
    lines: dict[str, int] = {}
    aot: dict[str, int] = {}
    table = ""

    def resolve(parts: list[str], new_aot: bool = False) -> str:
        path, plain = "", ""
        for i, part in enumerate(parts):
            path, plain = _join(path, part), _join(plain, part)
            last = i == len(parts) - 1
            if new_aot and last:
                aot[plain] = aot.get(plain, -1) + 1
            if plain in aot:
                path += f"[{aot[plain]}]"
        return path

    in_multi = False
    for no, raw in enumerate(text.splitlines(), start=1):
        quotes = raw.count('"""') + raw.count("'''")
        if in_multi:
            in_multi = quotes % 2 == 0
            continue
        if quotes % 2 == 1:
            in_multi = True
        m = _TABLE_RE.match(raw)
        if m:
            table = resolve(_split_key(m.group(2)), new_aot=m.group(1) == "[[")
            lines.setdefault(table, no)
            continue
        m = _KEY_RE.match(raw)
        if m:
            path = table
            for part in _split_key(m.group(1)):
                path = _join(path, part)
                lines.setdefault(path, no)
    return lines


def _line_of(key: str | None, lines: Mapping[str, int]) -> int | None:
    """Line of ``key`` or of its closest enclosing table/key found in ``lines``."""
    while key:
        if key in lines:
            return lines[key]
        if key.endswith("]"):
            key = re.sub(r"\[\d+\]$", "", key)
        elif "." in key:
            key = key.rsplit(".", 1)[0]
        else:
            key = ""
    return None


def decode_text(raw: bytes, name: str, expected: str = "a TOML file") -> str:
    """``raw`` decoded as UTF-8 (a leading byte-order mark dropped).

    Raises
    ------
    ConfigError
        ``FILE: not a UTF-8 text file (byte 0x89 at offset 0); expected a TOML
        file`` for a binary or Latin-1 file.
    """
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        byte = raw[exc.start] if exc.start < len(raw) else 0
        raise ConfigError(f"not a UTF-8 text file (byte 0x{byte:02x} at offset {exc.start}); "
                          f"expected {expected}", file=name) from None


def read_text(path: str | os.PathLike, expected: str = "a TOML file") -> str:
    """The UTF-8 text of a file; missing, unreadable or non-UTF-8 files are a
    :class:`ConfigError` naming the file and what was expected (e.g. ``"a JSON
    file"``)."""
    name = os.fspath(path)
    try:
        raw = Path(path).read_bytes()
    except FileNotFoundError:
        raise ConfigError(f"file not found; expected {expected}", file=name) from None
    except IsADirectoryError:
        raise ConfigError(f"is a folder; expected {expected}", file=name) from None
    except OSError as exc:
        raise ConfigError(f"cannot read the file ({exc.strerror or exc}); expected {expected}",
                          file=name) from None
    return decode_text(raw, name, expected)


def _parse_toml(text: str, name: str) -> dict[str, Any]:
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        msg = str(exc)
        m = _TOML_POS.search(msg)
        row = None
        if m:
            row = int(m.group(1))
            msg = f"{msg[: m.start()]} (at character {m.group(2)})"
        raise ConfigError(f"invalid TOML: {msg}", file=name, row=row) from None
    except RecursionError:
        raise ConfigError("invalid TOML: arrays or inline tables nested too deeply",
                          file=name) from None


def read_toml(path: str | os.PathLike) -> tuple[dict[str, Any], str]:
    """``(document, text)`` of a TOML file, without a schema.

    Every failure is a :class:`ConfigError` naming the file: not found, not
    readable, not UTF-8 (``not a UTF-8 text file (byte 0x89 at offset 0);
    expected a TOML file``), TOML syntax (with its line). The text serves
    :func:`locate` to find the line of a key rejected later.
    """
    text = read_text(path, "a TOML file")
    return _parse_toml(text, os.fspath(path)), text


def locate(exc: ConfigError, text: str | None = None) -> ConfigError:
    """``exc`` with the line of its key in the TOML ``text`` (read from ``exc.file`` when
    not given; best effort) -- ``exc`` itself when the line is known or cannot be found."""
    if exc.row is not None or not exc.key:
        return exc
    if text is None:
        try:
            text = Path(exc.file).read_bytes().decode("utf-8-sig") if exc.file else None
        except (OSError, UnicodeDecodeError, ValueError):
            text = None
    row = _line_of(exc.key, key_lines(text)) if text else None
    if row is None:
        return exc
    return ConfigError(exc.message, file=exc.file, row=row, key=exc.key)


def load_config(path: str | os.PathLike, schema: Mapping[str, Any]) -> dict[str, Any]:
    """Load a TOML file and validate it against ``schema``.

    Parameters
    ----------
    path
        TOML file.
    schema
        See :func:`validate`.

    Returns
    -------
    dict
        The validated configuration (defaults filled, quantities in SI).

    Raises
    ------
    ConfigError
        File missing or unreadable, TOML syntax error (with its line), or any
        validation error; messages name the file, the line of the key where
        it can be found, and the dotted key.
    """
    name = os.fspath(path)
    try:
        raw = Path(path).read_bytes()
    except FileNotFoundError:
        raise ConfigError("configuration file not found", file=name) from None
    except IsADirectoryError:
        raise ConfigError("is a folder; expected a TOML configuration file",
                          file=name) from None
    except OSError as exc:
        raise ConfigError(f"cannot read configuration file: {exc.strerror or exc}",
                          file=name) from None
    text = decode_text(raw, name, "a TOML file")
    data = _parse_toml(text, name)
    try:
        return validate(data, schema, name)
    except ConfigError as exc:
        located = locate(exc, text)
        if located is exc:
            raise
        raise located from None
