"""TOML form of a trajectory profile: the schemas of the ``[trajectory]`` table and
of each segment type, and the checks of one segment's values (errors naming the key).

Trajectory table
----------------
``vehicle`` (``"aircraft"`` or ``"car"``), ``bank`` (``"coordinated"`` or
``"none"``; default by vehicle), ``max_lateral_acceleration`` (default car
1 g, aircraft 2 g), ``max_acceleration`` (peak longitudinal and vertical,
default 1 g), ``ground_altitude`` (default 0 m), ``transition`` (default 2 s),
``[trajectory.start]`` with ``lat``, ``lon``, ``alt`` (0 m), ``speed``
(horizontal, 0 m/s), ``heading`` (0 deg), ``time`` (0 s), and the array of
tables ``[[trajectory.segments]]``.

The segment tables and their keys are described in :mod:`strapdown.motion.segments`.

TOML example::

    [trajectory]
    vehicle = "aircraft"              # or "car" (no bank, 1 g lateral limit)
    [trajectory.start]
    lat = "45 deg"
    lon = "7 deg"
    alt = "300 m"
    heading = "90 deg"
    [[trajectory.segments]]
    type = "hold"
    duration = "60 s"
    [[trajectory.segments]]
    type = "accelerate"
    speed = "80 m/s"
    duration = "40 s"
    [[trajectory.segments]]
    type = "climb"
    altitude = "1500 m"
    vertical_speed = "10 m/s"
    [[trajectory.segments]]
    type = "turn"
    angle = "90 deg"
    radius = "3000 m"
    [[trajectory.segments]]
    type = "cruise"
    duration = "120 s"
    coning = { amplitude = "0.1 deg", frequency = "5 Hz" }

The schemas (:data:`TRAJECTORY_SCHEMA`, :data:`SEGMENT_SCHEMAS`,
:data:`CONING_SCHEMA`, :data:`SCULLING_SCHEMA`, :data:`VIBRATION_SCHEMA`) give the
keys, units and defaults checked by :func:`strapdown.config.validate`; ``_num`` and
``_one_of`` check the values of one segment (SI floats) and raise ``_SpecError`` with
the key's path relative to the trajectory (``segments[3].radius``), which
:class:`~strapdown.motion.profile.Profile` turns into an
:class:`~strapdown.errors.InputError` or a :class:`~strapdown.config.ConfigError`.
"""
from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from ..config import Spec
from .segments import SEGMENT_TYPES, ConingVibration, ScullingVibration, Vibration

__all__ = ["VEHICLES", "BANK_MODES", "CONING_SCHEMA", "SCULLING_SCHEMA", "VIBRATION_SCHEMA",
           "SEGMENT_SCHEMAS", "TRAJECTORY_SCHEMA"]

VEHICLES = ("aircraft", "car")
BANK_MODES = ("coordinated", "none")
_AXES = {"x": 0, "y": 1, "z": 2}


# ======================================================================================
# TOML schema
# ======================================================================================
def _q(unit: str, doc: str, default: Any = None) -> Spec:
    return Spec(unit=unit, default=default, doc=doc)


_RAMP = _q("s", "envelope ramp time (default min(1 s, duration/4))")
CONING_SCHEMA: dict[str, Spec] = {
    "amplitude": Spec(unit="rad", doc="cone half-angle"),
    "frequency": Spec(unit="Hz", doc="coning frequency"),
    "axis": Spec(str, default="z", choices=tuple(_AXES), doc="cone axis"),
    "ramp": _RAMP,
}
SCULLING_SCHEMA: dict[str, Spec] = {
    "angular_amplitude": Spec(unit="rad", doc="angular oscillation amplitude about axis"),
    "linear_amplitude": Spec(unit="m/s**2", doc="linear acceleration amplitude"),
    "frequency": Spec(unit="Hz", doc="sculling frequency"),
    "axis": Spec(str, default="x", choices=tuple(_AXES), doc="rotation axis"),
    "phase": Spec(unit="rad", default="0 deg", doc="phase of the linear oscillation"),
    "ramp": _RAMP,
}
VIBRATION_SCHEMA: dict[str, Spec] = {
    "frequency": Spec(unit="Hz", doc="vibration frequency"),
    "angular": Spec(list, unit="rad", length=3, default=None, doc="angular amplitudes x, y, z"),
    "linear": Spec(list, unit="m/s**2", length=3, default=None,
                   doc="linear acceleration amplitudes x, y, z"),
    "angular_phase": Spec(list, unit="rad", length=3, default=None, doc="phases"),
    "linear_phase": Spec(list, unit="rad", length=3, default=None, doc="phases"),
    "ramp": _RAMP,
}
_MODIFIER_SCHEMAS = {"coning": CONING_SCHEMA, "sculling": SCULLING_SCHEMA,
                     "vibration": VIBRATION_SCHEMA}
_MODIFIER_CLASSES = {"coning": ConingVibration, "sculling": ScullingVibration,
                     "vibration": Vibration}
_COMMON: dict[str, Spec] = {
    "type": Spec(str, choices=SEGMENT_TYPES, doc="segment type"),
    "label": Spec(str, default=None, doc="name of the segment"),
    "coning": Spec(dict, default=None, doc="superposed coning (table)"),
    "sculling": Spec(dict, default=None, doc="superposed sculling (table)"),
    "vibration": Spec(dict, default=None, doc="superposed vibration (table)"),
}
_TRANSITION = _q("s", "ramp time (default: the trajectory's transition)")
_CLIMB: dict[str, Spec] = {
    **_COMMON,
    "altitude": _q("m", "target altitude"),
    "delta_altitude": _q("m", "altitude change (> 0)"),
    "duration": _q("s", "duration at the climb rate, transitions included"),
    "vertical_speed": _q("m/s", "vertical speed (> 0)"),
    "flight_path_angle": _q("rad", "flight-path angle (> 0)"),
    "transition": _TRANSITION,
}
_ATTITUDE: dict[str, Spec] = {
    **_COMMON,
    "angle": Spec(unit="rad", doc="manoeuvre angle (signed)"),
    "hold": _q("s", "time at the angle", "0 s"),
    "transition": _TRANSITION,
    "rate": _q("rad/s", "peak angular rate (instead of transition)"),
    "doublet": Spec(bool, default=False, doc="to +angle, through to -angle, back to 0"),
}
_POINT_SCHEMA: dict[str, Spec] = {
    "lat": Spec(unit="rad", doc="latitude"),
    "lon": Spec(unit="rad", doc="longitude"),
    "alt": _q("m", "altitude (default: the previous one)"),
}


def _sugar(name: str) -> dict[str, Spec]:
    common = {k: v for k, v in _COMMON.items() if k != name}
    return {**common, "duration": Spec(unit="s", doc="duration"), **_MODIFIER_SCHEMAS[name]}


#: Schema of each segment type (a ``[[trajectory.segments]]`` table).
SEGMENT_SCHEMAS: dict[str, dict[str, Spec]] = {
    "hold": {**_COMMON, "duration": Spec(unit="s", doc="duration (> 0)")},
    "accelerate": {**_COMMON, "speed": _q("m/s", "target speed (>= 0)"),
                   "delta_speed": _q("m/s", "speed change"),
                   "duration": _q("s", "duration (> 0)"),
                   "acceleration": _q("m/s**2", "mean acceleration (> 0)")},
    "cruise": {**_COMMON, "duration": _q("s", "duration (> 0)"),
               "distance": _q("m", "distance (> 0)")},
    "turn": {**_COMMON, "angle": Spec(unit="rad", doc="heading change (> 0 right)"),
             "rate": _q("rad/s", "turn rate (> 0)"), "radius": _q("m", "turn radius (> 0)"),
             "transition": _TRANSITION},
    "climb": _CLIMB,
    "descend": _CLIMB,
    "roll": _ATTITUDE,
    "pitch": _ATTITUDE,
    "waypoints": {**_COMMON, "points": Spec(list, items=_POINT_SCHEMA, doc="waypoints"),
                  "speed": _q("m/s", "speed (reached first)"),
                  "acceleration": _q("m/s**2", "mean acceleration to speed", "1 m/s**2"),
                  "rate": _q("rad/s", "turn rate (default 3 deg/s)"),
                  "radius": _q("m", "turn radius"),
                  "vertical_speed": _q("m/s", "vertical speed", "5 m/s"),
                  "transition": _TRANSITION},
    "coning": _sugar("coning"),
    "sculling": _sugar("sculling"),
    "vibration": _sugar("vibration"),
}

#: Schema of the ``[trajectory]`` table (``segments`` are checked against
#: :data:`SEGMENT_SCHEMAS` by their ``type``).
TRAJECTORY_SCHEMA: dict[str, Any] = {
    "vehicle": Spec(str, default="aircraft", choices=VEHICLES,
                    doc="aircraft (coordinated bank) or car (no bank)"),
    "bank": Spec(str, default=None, choices=BANK_MODES, doc="bank in turns (default by vehicle)"),
    "max_lateral_acceleration": _q("m/s**2", "limit of u^2/radius (car 1 g, aircraft 2 g)"),
    "max_acceleration": _q("m/s**2", "limit of the peak longitudinal/vertical acceleration (1 g)"),
    "ground_altitude": _q("m", "lowest allowed altitude", "0 m"),
    "transition": _q("s", "default ramp time of turns, climbs and manoeuvres", "2 s"),
    "start": {
        "lat": Spec(unit="rad", doc="latitude"),
        "lon": Spec(unit="rad", doc="longitude"),
        "alt": _q("m", "altitude (ellipsoidal)", "0 m"),
        "speed": _q("m/s", "horizontal speed", "0 m/s"),
        "heading": _q("rad", "heading", "0 deg"),
        "time": _q("s", "start time", "0 s"),
    },
    "segments": Spec(list, doc="array of segment tables"),
}


# ======================================================================================
# errors
# ======================================================================================
class _SpecError(Exception):
    """A bad segment value: ``path`` relative to the trajectory (``segments[3].radius``)."""

    def __init__(self, path: str, message: str) -> None:
        super().__init__(message)
        self.path = path
        self.message = message


def _fail(key: str, message: str):
    raise _SpecError(key, message)


def _num(s: Mapping[str, Any], key: str, *, required: bool = False, positive: bool = False,
         nonneg: bool = False, prefix: str = "") -> float | None:
    v = s.get(key)
    path = prefix + key
    if v is None:
        if required:
            _fail(path, f"missing required key '{key}'")
        return None
    if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
        _fail(path, f"expected a number, got {v!r}")
    v = float(v)
    if not math.isfinite(v):
        _fail(path, f"must be finite, got {v!r}")
    if positive and not v > 0:
        _fail(path, f"must be > 0, got {v:g}")
    if nonneg and not v >= 0:
        _fail(path, f"must be >= 0, got {v:g}")
    return v


def _one_of(s: Mapping[str, Any], keys: tuple[str, ...], what: str, *, required: bool = True,
            positive: bool = False) -> tuple[str | None, float | None]:
    given = [k for k in keys if s.get(k) is not None]
    if len(given) > 1:
        _fail(given[1], f"give only one of {', '.join(keys)} ({what}), not {given[0]} and "
                        f"{given[1]}")
    if not given:
        if required:
            _fail(keys[0], f"needs one of {', '.join(keys)} ({what})")
        return None, None
    return given[0], _num(s, given[0], positive=positive)
