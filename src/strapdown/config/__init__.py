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

The package is in four parts: :mod:`strapdown.config.errors` (:class:`ConfigError`),
:mod:`strapdown.config.units` (quantities with units: :func:`parse_quantity`,
:func:`describe_unit`, the shared unit registry, :data:`G0`),
:mod:`strapdown.config.schema` (:class:`Spec`, :data:`REQUIRED`, :func:`validate`) and
:mod:`strapdown.config.files` (reading TOML and text files, the line of a key:
:func:`read_toml`, :func:`read_text`, :func:`decode_text`, :func:`key_lines`,
:func:`locate`, :func:`load_config`). Import the core (:class:`ConfigError`,
:class:`Spec`, :func:`validate`) from here, the rest from its part.
"""
from __future__ import annotations

from strapdown.config.errors import ConfigError
from strapdown.config.files import (decode_text, key_lines, load_config, locate, read_text,
                                    read_toml)
from strapdown.config.schema import REQUIRED, Spec, validate
from strapdown.config.units import G0, describe_unit, get_ureg, parse_quantity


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


def __getattr__(name: str):
    if name == "ureg":
        return get_ureg()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
