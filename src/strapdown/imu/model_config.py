"""The ``[imu]`` configuration table: its schema and its parsing into SI values.

:data:`IMU_SCHEMA` is the schema of the ``[imu]`` table (validated by
:func:`strapdown.config.validate`); the quantities of its :class:`QuantitySpec`
entries (catalogue units such as ``"0.15 deg/sqrt(h)"``, ``"0.05 mg"``, ``"300 ppm"``,
arrays of 3, 3×3 matrices, ``false`` for a term switched off) are parsed after
validation into SI values, one triad table at a time, and merged over the values of a
preset. :func:`strapdown.imu.triad._build_triad` turns the result into a
:class:`~strapdown.imu.triad.TriadErrors`; :meth:`strapdown.imu.model.ImuModel.from_config`
runs the whole chain.
"""
from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from strapdown.config import ConfigError, Spec, validate
from strapdown.config.units import parse_quantity
from strapdown.imu.transfer_function import TransferFunction

__all__ = ["IMU_SCHEMA", "TF_SCHEMA", "QuantitySpec"]

_INF = math.inf


@dataclass(frozen=True)
class QuantitySpec(Spec):
    """A quantity parsed by :mod:`strapdown.imu` after :func:`~strapdown.config.validate`.

    ``shape``: ``"scalar"``, ``"vector"`` (a single value for all axes or an
    array of 3), ``"matrix"`` (3 arrays of 3), ``"diag_matrix"`` (a value, 3
    values = diagonal, or 3×3), ``"rows"`` (3 values = every row, or 3×3),
    ``"pair"`` (an array of 2 values).
    ``allow_false``: ``false`` switches the term off. ``allow_inf``: ``"inf"``
    accepted (infinite correlation time).
    """

    quantity_unit: str = ""
    shape: str = "vector"
    allow_false: bool = False
    allow_inf: bool = False
    temperature_coefficient: bool = False


def _q(unit: str, doc: str, shape: str = "vector", **kw: Any) -> QuantitySpec:
    return QuantitySpec(type=None, default=None, quantity_unit=unit, shape=shape, doc=doc, **kw)


def _triad_schema(kind: str) -> dict[str, Any]:
    gyro = kind == "gyro"
    rate = "rad/s" if gyro else "m/s**2"
    ex = "'1 deg/h'" if gyro else "'0.05 mg'"
    s: dict[str, Any] = {
        "bias": _q(rate, f"fixed bias, e.g. {ex}"),
        "bias_turn_on": _q(rate, "sigma of the turn-on random bias (drawn once per run)"),
        "bias_instability": _q(rate, "catalogue in-run bias instability B (IEEE 952): flicker "
                                     "noise, Allan deviation flat at 0.664 B"),
        "bias_instability_model": Spec(type=str, default=None,
                                       choices=("flicker", "gauss_markov"),
                                       doc="model of bias_instability: 'flicker' (default; "
                                           "floor 0.664 B over bias_instability_range) or "
                                           "'gauss_markov' (one GM with bias_correlation_time, "
                                           "Allan peak 0.664 B)"),
        "bias_instability_range": _q("s", "averaging times [t_min, t_max] of the flat flicker "
                                          "floor (default ['1 s', '1e5 s'])", "pair"),
        "bias_gm_sigma": _q(rate, "stationary sigma of the Gauss-Markov bias"),
        "bias_gm_driving": _q(rate + "/s**0.5", "driving-noise root intensity of the "
                                                 "Gauss-Markov bias (required for inf tau)"),
        "bias_correlation_time": _q("s", "Gauss-Markov correlation time, or 'inf' (with "
                                         "bias_gm_sigma, bias_gm_driving or "
                                         "bias_instability_model = 'gauss_markov')",
                                    allow_inf=True),
    }
    if gyro:
        s["arw"] = _q("rad/s**0.5", "angle random walk, e.g. '0.15 deg/sqrt(h)'")
        s["rate_random_walk"] = _q("rad/s**1.5", "rate random walk, e.g. '0.1 deg/h/sqrt(h)'")
    else:
        s["vrw"] = _q("m/s**1.5", "velocity random walk, e.g. '0.07 m/s/sqrt(h)' or "
                                  "'50 ug/sqrt(Hz)'")
        s["acceleration_random_walk"] = _q("m/s**2.5", "acceleration random walk, "
                                                       "e.g. '10 ug/sqrt(h)'")
    s.update({
        "scale_factor": _q("", "linear scale-factor error, e.g. '300 ppm'"),
        "scale_factor_asymmetry": _q("", "asymmetry: k + a for positive, k - a for negative input"),
        "scale_factor_quadratic": _q("s/rad" if gyro else "s**2/m",
                                     "quadratic scale-factor coefficient, e.g. "
                                     + ("'0.1 ppm/(deg/s)'" if gyro else "'10 ug/g^2'")),
        "misalignment_alpha": _q("rad", "tilt of each axis toward the next axis "
                                        "(x->y, y->z, z->x)"),
        "misalignment_beta": _q("rad", "tilt of each axis toward the remaining axis"),
        "cross_coupling": _q("", "general 3x3 cross-coupling matrix (dimensionless)", "matrix"),
    })
    if gyro:
        s["g_sensitivity"] = _q("rad/s/(m/s**2)", "g-sensitivity, e.g. '1 deg/h/g' (a value or 3 "
                                                  "= diagonal, or 3x3)", "diag_matrix")
    s.update({
        "quantization": _q("rad" if gyro else "m/s", "LSB of the increment (false = none)",
                           allow_false=True),
        "range": _q(rate, "measurement range +-value (false = none)", allow_false=True),
        "bandwidth": _q("Hz", "bandwidth at the 0.707 level (false = none)", "scalar",
                        allow_false=True),
        "bandwidth_shape": Spec(type=str, default=None, choices=("oscillatory_lead", "butterworth"),
                                doc="shape of the bandwidth filter (default oscillatory_lead)"),
        "resonant_peak": Spec(type=float, default=None, min=1.0,
                              doc="resonant peak of oscillatory_lead (default 1.3)"),
        "lead_ratio": Spec(type=float, default=None, min=1.0,
                           doc="pole/zero ratio of the lead link (default 4)"),
        "bandwidth_order": Spec(type=int, default=None, min=1, max=8,
                                doc="order of the butterworth shape (default 2)"),
        "transfer_function": Spec(type=None, default=None,
                                  doc="{num = [...], den = [...], prewarp = '40 Hz'} in s [rad/s]"),
        "bias_temperature": _q(rate + "/K", "bias temperature coefficient, e.g. "
                               + ("'0.01 deg/h/K'" if gyro else "'0.01 mg/K'"),
                               temperature_coefficient=True),
        "scale_factor_temperature": _q("1/K", "scale-factor temperature coefficient, e.g. "
                                              "'10 ppm/K'", temperature_coefficient=True),
    })
    if not gyro:
        s["lever_arms"] = _q("m", "accelerometer positions: 3 rows r_x, r_y, r_z (or one "
                                  "position for all)", "rows")
    return s


_TRIAD_SCHEMAS = {"gyro": _triad_schema("gyro"), "accel": _triad_schema("accel")}

#: Schema of the ``[imu]`` table (see :func:`strapdown.config.validate`). Quantities of
#: :class:`QuantitySpec` entries are parsed after validation by :meth:`ImuModel.from_config`.
IMU_SCHEMA: dict[str, Any] = {
    "preset": Spec(type=str, default=None, doc="name of a preset (strapdown.imu.presets)"),
    "rate": QuantitySpec(type=None, default=None, quantity_unit="Hz", shape="scalar",
                         doc="sensor rate, e.g. '2000 Hz'"),
    "reference_temperature": Spec(type=float, default=None,
                                  doc="temperature [degC, bare number] of zero temperature error"),
    "gyro": _TRIAD_SCHEMAS["gyro"],
    "accel": _TRIAD_SCHEMAS["accel"],
}

#: Schema of a triad's ``transfer_function`` table (numerator and denominator of the
#: sensor dynamics).
TF_SCHEMA = {
    "num": Spec(type=list, items=Spec(type=float), doc="numerator coefficients (s in rad/s)"),
    "den": Spec(type=list, items=Spec(type=float), doc="denominator coefficients"),
    "prewarp": Spec(unit="Hz", default=None, min=0.0, doc="prewarp frequency"),
}

_OFF = "off"
_TEMP_RE = re.compile(r"°\s*C\b|\bdeg_?C\b|\bdegrees?_?Celsius\b|\bcelsius\b", re.IGNORECASE)
_GM_GROUP = ("bias_instability", "bias_gm_sigma", "bias_gm_driving")
#: keys that qualify the in-run bias; replaced with it when an override gives a _GM_GROUP key
_GM_QUALIFIERS = ("bias_correlation_time", "bias_instability_model", "bias_instability_range")
_BW_GROUP = ("bandwidth", "transfer_function")


def _drop_none(table: Any) -> Any:
    """Remove ``None`` values (absent keys of an already validated table), recursively."""
    if isinstance(table, Mapping):
        return {k: _drop_none(v) for k, v in table.items() if v is not None}
    return table


def _parse_rate(value: Any, source: str | None) -> float | None:
    if value is None:
        return None
    rate = _parse_one(value, IMU_SCHEMA["rate"], "imu.rate", source)
    if not rate > 0:
        raise ConfigError(f"rate must be positive, got {rate!r} Hz", file=source, key="imu.rate")
    return rate


def _parse_one(value: Any, spec: QuantitySpec, key: str, source: str | None) -> float:
    if spec.allow_inf:
        if isinstance(value, float) and value == _INF:
            return _INF
        if isinstance(value, str):
            parts = value.strip().split(None, 1)
            if parts and parts[0].lower() in ("inf", "+inf", "infinity"):
                if len(parts) == 2:  # check the unit of 'inf s'
                    parse_quantity("1 " + parts[1], spec.quantity_unit, key, source)
                return _INF
    if spec.temperature_coefficient and isinstance(value, str):
        value = _TEMP_RE.sub("K", value)
    return parse_quantity(value, spec.quantity_unit, key, source)


def _parse_quantity_value(value: Any, spec: QuantitySpec, key: str, source: str | None) -> Any:
    if value is False and spec.allow_false:
        return _OFF
    if value is False or value is True:
        raise ConfigError(f"expected a quantity such as '{_example(spec)}'"
                          + (" or false" if spec.allow_false else "") + f", got {value!r}",
                          file=source, key=key)
    shape = spec.shape
    is_list = isinstance(value, (list, tuple))
    if shape == "pair":
        if not is_list or len(value) != 2 or any(isinstance(v, (list, tuple)) for v in value):
            raise ConfigError(f"expected an array of 2 values such as ['{_example(spec)}', "
                              f"'{_example(spec)}'], got {value!r}", file=source, key=key)
        return tuple(_parse_one(v, spec, f"{key}[{i}]", source) for i, v in enumerate(value))
    if shape == "scalar":
        if is_list:
            raise ConfigError("expected a single value, got an array", file=source, key=key)
        return _parse_one(value, spec, key, source)
    if not is_list:
        v = _parse_one(value, spec, key, source)
        if shape in ("vector", "diag_matrix"):
            return v if shape == "diag_matrix" else (v, v, v)
        if shape == "matrix" and v == 0.0:
            return ((0.0,) * 3,) * 3
        raise ConfigError("expected an array of 3 arrays of 3 values (a 3x3 matrix)"
                          + (" or an array of 3 values" if shape == "rows" else ""),
                          file=source, key=key)
    if len(value) != 3:
        raise ConfigError(f"expected {'a single value or ' if shape == 'vector' else ''}"
                          f"an array of 3, got {len(value)} elements", file=source, key=key)
    nested = [isinstance(v, (list, tuple)) for v in value]
    if not any(nested):
        vec = tuple(_parse_one(v, spec, f"{key}[{i}]", source) for i, v in enumerate(value))
        if shape == "matrix":
            raise ConfigError("expected a 3x3 matrix (3 arrays of 3 values)", file=source, key=key)
        return vec
    if shape == "vector" or not all(nested):
        raise ConfigError("expected an array of 3 values, not nested arrays", file=source, key=key)
    rows = []
    for i, row in enumerate(value):
        if len(row) != 3:
            raise ConfigError(f"row {i} has {len(row)} elements; expected 3", file=source,
                              key=f"{key}[{i}]")
        rows.append(tuple(_parse_one(v, spec, f"{key}[{i}][{j}]", source)
                          for j, v in enumerate(row)))
    return tuple(rows)


def _example(spec: QuantitySpec) -> str:
    from strapdown.config.units import describe_unit

    return "1 " + describe_unit(spec.quantity_unit)[1].split("'")[1] if spec.quantity_unit else "0"


def _convert_triad(raw: Mapping[str, Any], kind: str, source: str | None,
                   prefix: str) -> dict[str, Any]:
    """Validated raw triad table -> SI values (None = not given, 'off' = switched off)."""
    schema = _TRIAD_SCHEMAS[kind]
    out: dict[str, Any] = {}
    for key, spec in schema.items():
        value = raw.get(key)
        path = f"{prefix}.{key}"
        if value is None:
            out[key] = None
        elif isinstance(spec, QuantitySpec):
            out[key] = _parse_quantity_value(value, spec, path, source)
        elif key == "transfer_function":
            if value is False:
                out[key] = _OFF
            else:
                tf = validate(value, TF_SCHEMA, source, prefix=path)
                try:
                    out[key] = TransferFunction(tuple(tf["num"]), tuple(tf["den"]),
                                                prewarp_hz=tf["prewarp"], label="configured")
                except ValueError as exc:
                    raise ConfigError(str(exc), file=source, key=path) from None
        else:
            out[key] = value
    given = [k for k in _GM_GROUP if out[k] is not None]
    if len(given) > 1:
        raise ConfigError(f"give only one of {', '.join(_GM_GROUP)} (got {', '.join(given)})",
                          file=source, key=f"{prefix}.{given[1]}")
    if out["bandwidth"] is not None and out["transfer_function"] is not None:
        raise ConfigError("give either bandwidth or transfer_function, not both", file=source,
                          key=f"{prefix}.transfer_function")
    return out


def _merge_triad(base: dict[str, Any], over: dict[str, Any]) -> dict[str, Any]:
    merged = dict(base)
    if any(over[k] is not None for k in _GM_GROUP):
        for k in _GM_GROUP + _GM_QUALIFIERS:
            merged[k] = None
    if over["transfer_function"] is not None:
        merged["bandwidth"] = None
    if over["bandwidth"] is not None:
        merged["transfer_function"] = None
    for k, v in over.items():
        if v is not None:
            merged[k] = v
    return merged
