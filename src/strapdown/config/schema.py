"""Schemas of configuration tables: :class:`Spec` and :func:`validate`.

A schema maps each key to a :class:`Spec` (a leaf value: type, default or
:data:`REQUIRED`, unit, bounds, choices, items) or to a nested schema (a table).
:func:`validate` checks a parsed mapping against it, fills the defaults and converts
every quantity once to its SI unit (:func:`strapdown.config.units.parse_quantity`);
every failure is a :class:`~strapdown.config.errors.ConfigError` naming the dotted key
(an unknown key with the closest known key).
"""
from __future__ import annotations

import difflib
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from strapdown.config.errors import ConfigError
from strapdown.config.units import _type_name, describe_unit, parse_quantity

__all__ = ["REQUIRED", "Spec", "validate"]


class _Required:
    def __repr__(self) -> str:
        return "REQUIRED"

    def __reduce__(self) -> str:
        return "REQUIRED"


#: Marker default of a :class:`Spec` whose key must be given.
REQUIRED: Any = _Required()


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
