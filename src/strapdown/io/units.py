"""Unit declarations of IMU columns: ``--gyro-unit``, ``--accel-unit``, ``--time-unit``.

A declaration is an optional scale factor followed by a unit,
``[factor] unit``: ``deg/s``, ``g``, ``1/131 deg/s`` (an MPU-6050 at ±250 °/s
gives counts of 1/131 °/s), ``0.061 mg`` (an LSM6DS3 at ±2 g), ``2.5e-7 rad``.
The factor may be a number or a fraction ``a/b``. :func:`parse_unit` returns
the factor that converts the file's numbers to SI:

===========  ====================================  ===============================
quantity     units accepted                        SI unit returned
===========  ====================================  ===============================
``gyro``     rates ``rad/s, deg/s, deg/h, mrad/s,  rad/s (rates) or rad
             rpm``; increments ``rad, deg, mrad,   (increments)
             urad, arcsec``
``accel``    rates ``m/s^2, g, mg, ug, ft/s^2,     m/s² (rates) or m/s
             gal, mgal``; increments ``m/s,        (increments)
             ft/s``
``time``     ``s, ms, us, ns, min, h``             s
===========  ====================================  ===============================

``g`` is standard gravity 9.80665 m/s² (BIPM SI brochure, 9th ed., 2019,
table 8 note; CGPM 1901), never the gram; ``gal`` = 0.01 m/s².
A unit of the wrong kind (``deg/s`` for increments, ``m/s`` for rates) is an
error naming the option and the file's data kind.
"""
from __future__ import annotations

import math
import re

from strapdown.errors import OptionError

__all__ = ["G0", "GYRO_RATE_UNITS", "GYRO_ANGLE_UNITS", "ACCEL_UNITS", "VELOCITY_UNITS",
           "TIME_UNITS", "parse_unit"]

#: Standard gravity [m/s²].
G0 = 9.80665
_DEG = math.pi / 180.0

#: Angular-rate units -> rad/s.
GYRO_RATE_UNITS = {"rad/s": 1.0, "deg/s": _DEG, "deg/h": _DEG / 3600.0, "mrad/s": 1e-3,
                   "rpm": 2.0 * math.pi / 60.0, "dps": _DEG}
#: Angle-increment units -> rad.
GYRO_ANGLE_UNITS = {"rad": 1.0, "deg": _DEG, "mrad": 1e-3, "urad": 1e-6,
                    "arcsec": _DEG / 3600.0}
#: Specific-force units -> m/s².
ACCEL_UNITS = {"m/s^2": 1.0, "m/s2": 1.0, "m/s/s": 1.0, "g": G0, "mg": 1e-3 * G0,
               "ug": 1e-6 * G0, "ft/s^2": 0.3048, "ft/s2": 0.3048, "gal": 0.01, "mgal": 1e-5}
#: Velocity-increment units -> m/s.
VELOCITY_UNITS = {"m/s": 1.0, "ft/s": 0.3048, "mm/s": 1e-3}
#: Time units -> s.
TIME_UNITS = {"s": 1.0, "ms": 1e-3, "us": 1e-6, "ns": 1e-9, "min": 60.0, "h": 3600.0}

_TABLES = {
    ("gyro", "rates"): GYRO_RATE_UNITS, ("gyro", "increments"): GYRO_ANGLE_UNITS,
    ("accel", "rates"): ACCEL_UNITS, ("accel", "increments"): VELOCITY_UNITS,
    ("time", None): TIME_UNITS,
}
_SPELLINGS = {"°": "deg", "µ": "u", "μ": "u", "²": "^2", " ": "", "/sec": "/s",
              "degrees": "deg", "degree": "deg", "radians": "rad", "radian": "rad"}
_FACTOR = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)"
                     r"(?:\s*/\s*((?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?))?\s*(?:\*\s*)?")


def _canonical(unit: str) -> str:
    text = unit.strip().lower()
    for a, b in _SPELLINGS.items():
        text = text.replace(a, b)
    return text


def parse_unit(text: str, quantity: str, kind: str | None = None, *,
               option: str | None = None) -> float:
    """Factor from a unit declaration to SI.

    Parameters
    ----------
    text
        ``"[factor] unit"``, e.g. ``"deg/s"``, ``"1/131 deg/s"``, ``"0.061 mg"``.
    quantity
        ``"gyro"``, ``"accel"`` or ``"time"``.
    kind
        ``"rates"`` or ``"increments"`` for gyro/accel (the data kind of the
        file); None for time.
    option
        Name used in error messages (default ``--<quantity>-unit``).

    Returns
    -------
    float
        ``value_SI = factor * value_in_file``.

    Raises
    ------
    InputError
        Unknown unit (the accepted ones listed), a unit of the other data
        kind, a zero, negative or non-finite factor.
    """
    name = option or f"--{quantity}-unit"
    table = _TABLES[(quantity, kind if quantity != "time" else None)]
    m = _FACTOR.match(text)
    factor, rest = 1.0, text
    if m and m.group(0).strip():
        num = float(m.group(1))
        den = float(m.group(2)) if m.group(2) else 1.0
        factor = num / den if den else math.inf
        rest = text[m.end():]
    if not math.isfinite(factor) or factor <= 0.0:
        raise OptionError(f"scale factor of '{text}' must be a positive finite number", name)
    unit = _canonical(rest) or ("s" if quantity == "time" else "")
    if unit in table:
        return factor * table[unit]
    other = {q_k: t for q_k, t in _TABLES.items() if q_k[0] == quantity and t is not table}
    for (_, other_kind), t in other.items():
        if unit in t:
            raise OptionError(f"'{rest.strip()}' is a unit of {other_kind}, but the file holds "
                             f"{kind}; expected one of {', '.join(table)}", name)
    raise OptionError(f"unknown unit '{rest.strip() or text}'; expected [factor] unit with unit "
                     f"one of {', '.join(table)} (e.g. '1/131 deg/s' for counts)", name)
