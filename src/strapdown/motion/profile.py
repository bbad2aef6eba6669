"""Trajectory profiles built from segments, with exact ideal IMU output.

A :class:`Profile` is a vehicle trajectory given by a start state and a list
of segments (hold, accelerate, cruise, turn, climb, descend, roll, pitch,
waypoints, with coning, sculling or vibration superposed). Everything is
analytic except the geodetic position, which is integrated to round-off; the
ideal IMU output (rates or increments over sample intervals) follows by
inverse strapdown from the analytic kinematics, not from finite differences.
It has the interface of :class:`~strapdown.motion.analytic.AnalyticMotion`
(it is a subclass): :meth:`~Profile.trajectory`, :meth:`~Profile.imu_rates`,
:meth:`~Profile.imu_increments`, :meth:`~Profile.pva`, ECEF/ECI truth, plus
:attr:`~Profile.duration`, :meth:`~Profile.sample_times`,
:meth:`~Profile.kinematics` and :attr:`~Profile.segment_times`.

Kinematic model
---------------
Five *channels* describe the motion: horizontal ground speed ``u >= 0``,
track heading ``psi`` (clockwise from north) with turn rate ``r = dpsi/dt``,
vertical speed ``w`` (up), and roll and pitch manoeuvre angles ``phi_m``,
``theta_m``. Then (NED)::

    v_n  = [u cos psi, u sin psi, -w]                       (+ vibration, below)
    roll = atan(u r / g0) + phi_m     (aircraft: coordinated bank; car: phi_m only)
    pitch = atan2(w, u) + theta_m     (body x along the flight path / road grade)
    heading = psi

(``g0 = 9.80665 m/s^2``; ``mat_nb = Rz(heading) Ry(pitch) Rx(roll)``). Speed is
the *horizontal* ground speed; in a climb the speed along the path is
``sqrt(u^2 + w^2)``.

Each channel changes only by *ramps* ``delta * s((t - t0)/T)`` with the quintic
smoothstep ``s(y) = 10 y^3 - 15 y^4 + 6 y^5`` (``s' = s'' = 0`` at both ends):
the speed, turn rate, vertical speed and manoeuvre angles are twice
continuously differentiable, so acceleration, jerk, angular rate and angular
acceleration are continuous everywhere, also at segment joins. Every segment
starts and ends steady (``r = w = 0``, manoeuvre angles 0, ``du/dt = 0``); only
speed, heading and altitude carry over. Inside a *piece* (between consecutive
ramp and segment boundaries) each channel is a single polynomial of degree
<= 6.

Superposed vibration (``coning``, ``sculling``, ``vibration``) adds, with an
envelope ``e(t)`` that rises by ``s`` over ``ramp`` seconds at the segment
start and falls likewise at its end, ``A_i e sin(W tau + p_i)`` to roll (i = x),
pitch (y) and heading (z), and a body-axis velocity ``nu_b`` with
``nu_i = -(B_i/W) e cos(W tau + p_i)``, i.e. a body acceleration
``B_i sin(W tau + p_i)`` at full envelope (``W = 2 pi frequency``,
``tau = t - segment start``)::

    v_n += mat_nb nu_b,    dv_n/dt += mat_nb (w_nb_b x nu_b + dnu_b/dt).

``coning`` (cone axis k): angular oscillations of amplitude ``A`` about the
two other axes in quadrature (phases 0 and -90 deg), so the body axis k sweeps
a cone of half-angle ~ A and ``w_nb_b`` has the rectified coning rate
``~ -A^2 W / 2`` about k. ``sculling`` (axis k): angular oscillation about k
and linear acceleration along the next axis (x -> y -> z -> x) with relative
``phase``. ``vibration``: general angular and linear amplitudes per axis.

Ideal IMU (inverse strapdown)
-----------------------------
With ``w_ie_n = RATE [cos lat, 0, -sin lat]`` and the transport rate
``w_en_n = [VE/(R_N + h), -VN/(R_M + h), -VE tan(lat)/(R_N + h)]`` at the true
position (Groves 2nd ed., eq. 2.123, 5.44; Savage 2nd ed., sec. 4.1-4.4)::

    w_nb_b = [droll - dyaw sin(pitch),
              dpitch cos(roll) + dyaw sin(roll) cos(pitch),
              -dpitch sin(roll) + dyaw cos(roll) cos(pitch)]
    w_ib_b = w_nb_b + mat_bn (w_ie_n + w_en_n)
    f_b    = mat_bn (dv_n/dt + (2 w_ie_n + w_en_n) x v_n - g_n)

with ``g_n`` chosen by ``gravity=`` as in :mod:`strapdown.motion.analytic`:
``"somigliana"`` (``[0, 0, normal_gravity(lat, h)]``, what a NED navigator
uses) or ``"j2"`` (J2 gravitation plus centrifugal, for ECI navigators).
Increments ``dtheta_k = int w_ib_b dt`` and ``dv_k = int f_b dt`` over
``(t_{k-1}, t_k]`` are computed by Gauss-Legendre quadrature of these analytic
integrands; sample intervals are split at piece boundaries (so every
quadrature sees a smooth integrand), and each piece gets the fewest nodes ``n``
(2-8, more sub-intervals beyond) with ``(n!)^4 / ((2n+1) ((2n)!)^3) (W h)^(2n)
<= 1e-19``, ``W`` the piece's bandwidth (rotation rates, polynomial
time-scale ``6 / piece length`` and vibration ``(2 + 2 sum A) W``) and ``h``
the longest sample interval. The same equations in ECEF form (the base
class's generic quadrature over the ECEF hooks) are available with
``method="quadrature"``.

Position: ``lat' = VN/(R_M + h)``, ``lon' = VE/((R_N + h) cos lat)``,
``h' = -VD`` are integrated on cells inside the pieces (at most 20 s, and
``10 / W``) by Chebyshev spectral integration (degree 24 at Chebyshev-Lobatto
points, Picard iteration on the radii, converged to 1e-17 rad); a cell whose
integrands' last Chebyshev coefficients exceed 5e-14 of the largest (plus the
noise ``4 eps W |t|`` of float64 times) is halved. The result agrees with an
independent DOP853 solution to ~1e-9 m, the resolution of a float64 latitude
(0.7 nm). Long pieces are split at 100 s and the heading is reduced to
(-pi, pi] at each piece so that trigonometric arguments stay small.

Trajectory table
----------------
``vehicle`` (``"aircraft"`` or ``"car"``), ``bank`` (``"coordinated"`` or
``"none"``; default by vehicle), ``max_lateral_acceleration`` (default car
1 g, aircraft 2 g), ``max_acceleration`` (peak longitudinal and vertical,
default 1 g), ``ground_altitude`` (default 0 m), ``transition`` (default 2 s),
``[trajectory.start]`` with ``lat``, ``lon``, ``alt`` (0 m), ``speed``
(horizontal, 0 m/s), ``heading`` (0 deg), ``time`` (0 s), and the array of
tables ``[[trajectory.segments]]``.

Segments
--------
Python: segment dataclasses (SI units, radians) passed to :class:`Profile`;
TOML: ``[[trajectory.segments]]`` tables with ``type`` and the same keys with
units (validated against :data:`SEGMENT_SCHEMAS`, see :data:`TRAJECTORY_SCHEMA`
and :meth:`Profile.from_config`). Transitions default to the trajectory's
``transition`` (2 s). Positive angles turn right (clockwise from above),
pitch up and roll right wing down. Every segment has a ``type`` and may have a
``label`` (a name shown in :attr:`Profile.segment_times`).

``hold``: ``duration`` (> 0). Stationary; the speed must be 0.

``accelerate``: ``speed`` (target, >= 0) or ``delta_speed``; ``duration`` or
``acceleration`` (mean; the peak is 1.875 x mean and must not exceed
``max_acceleration``).

``cruise``: ``duration`` or ``distance``. Constant speed and heading.

``turn``: ``angle`` (signed, != 0), ``rate`` or ``radius`` (> 0; the lateral
acceleration ``u^2 / radius = u rate`` must not exceed
``max_lateral_acceleration``: 1 g for a car, 2 g for an aircraft by default),
``transition`` (roll-in time of the turn rate). If ``|angle| / rate`` is less
than ``transition`` the peak rate is reduced to ``angle / transition``.

``climb``, ``descend``: ``altitude`` (target), ``delta_altitude`` (> 0, up for
climb, down for descend) or ``duration`` (at the climb rate, including the two
transitions); ``vertical_speed`` or ``flight_path_angle`` (> 0, at most
75 deg; vertical speed ``u tan(angle)``); ``transition``. Needs ``speed > 0``;
the altitude may not go below ``ground_altitude``.

``roll``, ``pitch``: attitude manoeuvre at constant velocity: ``angle``
(signed; roll up to 180 deg, pitch up to 75 deg), ``hold`` (time at the angle,
default 0), ``transition`` or ``rate`` (peak rate; transition = 1.875
angle / rate), ``doublet`` (``true``: to +angle, through to -angle, back to 0).

``waypoints``: ``points`` (a list of ``{lat, lon, alt}`` tables, in Python
``(lat, lon)`` or ``(lat, lon, alt)`` tuples; ``alt`` defaults to the previous
altitude), ``speed`` (> 0; optional if already moving; reached first with
``acceleration``, default 1 m/s^2), ``rate`` (default 3 deg/s) or ``radius``
for the turns, ``vertical_speed`` (default 5 m/s), ``transition``. Each leg is a
turn onto a constant-heading (rhumb-line) track with the climb or descent to
the point's altitude starting with the leg; the turn angle and the straight
length are solved (by integrating the leg) so that the vehicle passes through
the point to 1e-6 m. No vibration may be superposed on waypoints.

``coning``, ``sculling``, ``vibration`` as segment types: a cruise of
``duration`` with that vibration (its keys in the segment table).

Superposed on any other segment as a sub-table (``coning = {...}``):

- ``coning``: ``amplitude`` (half-angle), ``frequency``, ``axis``
  (``"z"``), ``ramp``;
- ``sculling``: ``angular_amplitude``, ``linear_amplitude`` [m/s^2],
  ``frequency``, ``axis`` (``"x"``), ``phase`` (0), ``ramp``;
- ``vibration``: ``frequency``, ``angular`` (3 angles), ``linear`` (3
  accelerations), ``angular_phase``, ``linear_phase`` (3 angles each), ``ramp``.

``ramp`` defaults to ``min(1 s, duration / 4)`` and is at most half the
segment. Angular amplitudes add up to at most 10 deg.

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

Errors (:class:`~strapdown.errors.InputError` with ``column`` like
``segments[3].radius``; :class:`~strapdown.config.ConfigError` from TOML) name
the segment and key, e.g. ``f.toml, line 22, key 'trajectory.segments[3].radius':
radius 50 m at speed 30 m/s needs a lateral acceleration of 18 m/s^2 (1.84 g)
above max_lateral_acceleration 9.807 m/s^2 (1 g); use a radius >= 91.7745 m``.

Public names: :class:`Profile`, :class:`Start`, the segments :class:`Hold`,
:class:`Accelerate`, :class:`Cruise`, :class:`Turn`, :class:`Climb`,
:class:`Descend`, :class:`Roll`, :class:`Pitch`, :class:`Waypoints`, the
superposed motions :class:`ConingVibration`, :class:`ScullingVibration`,
:class:`Vibration`, :data:`TRAJECTORY_SCHEMA`, :data:`SEGMENT_SCHEMAS`,
:func:`load_profile`, :func:`benchmark_synthesis` (on :data:`BENCHMARK_SCENARIO`).
"""
from __future__ import annotations

import dataclasses
import math
import os
import time
import tomllib
import tracemalloc
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike, NDArray

from .. import config as _config
from .. import earth
from ..config import G0, ConfigError, Spec
from ..errors import InputError
from . import _profile_kernels as pk
from .analytic import (_GL_NODES, INCREMENT_COLUMNS, RATE_COLUMNS, TRAJECTORY_COLUMNS,
                       AnalyticMotion, _gravity_model, _m_v, _time)

__all__ = ["Profile", "Start", "Segment", "Hold", "Accelerate", "Cruise", "Turn", "Climb",
           "Descend", "Roll", "Pitch", "Waypoints", "ConingVibration", "ScullingVibration",
           "Vibration", "SEGMENT_TYPES", "TRAJECTORY_SCHEMA", "SEGMENT_SCHEMAS",
           "load_profile", "benchmark_synthesis", "BENCHMARK_SCENARIO"]

SEGMENT_TYPES = ("hold", "accelerate", "cruise", "turn", "climb", "descend", "roll", "pitch",
                 "waypoints", "coning", "sculling", "vibration")
VEHICLES = ("aircraft", "car")
BANK_MODES = ("coordinated", "none")
_DEFAULT_LIMITS = {"aircraft": (2.0 * G0, G0, "coordinated"), "car": (G0, G0, "none")}
_MAX_FPA = math.radians(75.0)
_MAX_VIB_ANGLE = math.radians(10.0)
_AXES = {"x": 0, "y": 1, "z": 2}
_WAYPOINT_TOL = 1e-6       # m
_CHEB_N = 24
_CELL_MAX = 20.0           # s
_CELL_TOL = 5e-14
_PIECE_MAX = 100.0         # s
_RULE_TOL = 1e-19
_MERGE = 1e-9              # s: breakpoints closer than this are one
_CHEB_TRIM = 1e-3 * 2.0 ** -52   # dropped Chebyshev tail, relative (see _cheb_lengths)


# ======================================================================================
# segment specifications (Python API; SI units, radians)
# ======================================================================================
@dataclasses.dataclass(frozen=True, kw_only=True)
class ConingVibration:
    """Coning superposed on a segment: ``amplitude`` [rad] (cone half-angle),
    ``frequency`` [Hz], cone ``axis`` (``"x"``, ``"y"`` or ``"z"``), envelope
    ``ramp`` [s] (default ``min(1 s, duration/4)``)."""

    amplitude: float
    frequency: float
    axis: str = "z"
    ramp: float | None = None


@dataclasses.dataclass(frozen=True, kw_only=True)
class ScullingVibration:
    """Sculling superposed on a segment: angular oscillation ``angular_amplitude``
    [rad] about ``axis`` and linear acceleration ``linear_amplitude`` [m/s^2] along
    the next axis (x -> y -> z -> x), ``phase`` [rad] of the linear relative to the
    angular oscillation, ``frequency`` [Hz], ``ramp`` [s]."""

    angular_amplitude: float
    linear_amplitude: float
    frequency: float
    axis: str = "x"
    phase: float = 0.0
    ramp: float | None = None


@dataclasses.dataclass(frozen=True, kw_only=True)
class Vibration:
    """Sinusoidal vibration superposed on a segment: ``angular`` amplitudes [rad]
    about x, y, z (added to roll, pitch, heading), ``linear`` body acceleration
    amplitudes [m/s^2], phases [rad], ``frequency`` [Hz], ``ramp`` [s]."""

    frequency: float
    angular: tuple[float, float, float] | None = None
    linear: tuple[float, float, float] | None = None
    angular_phase: tuple[float, float, float] | None = None
    linear_phase: tuple[float, float, float] | None = None
    ramp: float | None = None


@dataclasses.dataclass(frozen=True, kw_only=True)
class Segment:
    """Base of the segments: optional ``label`` and superposed ``coning``,
    ``sculling``, ``vibration`` (see the module docstring for every key)."""

    type: ClassVar[str] = ""
    label: str | None = None
    coning: ConingVibration | None = None
    sculling: ScullingVibration | None = None
    vibration: Vibration | None = None


@dataclasses.dataclass(frozen=True, kw_only=True)
class Hold(Segment):
    """Stationary for ``duration`` [s] (the speed must be 0)."""

    type: ClassVar[str] = "hold"
    duration: float


@dataclasses.dataclass(frozen=True, kw_only=True)
class Accelerate(Segment):
    """Change the speed to ``speed`` or by ``delta_speed`` [m/s] over ``duration`` [s]
    or at the mean ``acceleration`` [m/s^2]."""

    type: ClassVar[str] = "accelerate"
    speed: float | None = None
    delta_speed: float | None = None
    duration: float | None = None
    acceleration: float | None = None


@dataclasses.dataclass(frozen=True, kw_only=True)
class Cruise(Segment):
    """Constant speed and heading for ``duration`` [s] or ``distance`` [m]."""

    type: ClassVar[str] = "cruise"
    duration: float | None = None
    distance: float | None = None


@dataclasses.dataclass(frozen=True, kw_only=True)
class Turn(Segment):
    """Turn by ``angle`` [rad] (> 0 right) at ``rate`` [rad/s] or ``radius`` [m];
    ``transition`` [s] is the ramp time of the turn rate."""

    type: ClassVar[str] = "turn"
    angle: float
    rate: float | None = None
    radius: float | None = None
    transition: float | None = None


@dataclasses.dataclass(frozen=True, kw_only=True)
class Climb(Segment):
    """Climb to ``altitude`` [m], by ``delta_altitude`` [m] or for ``duration`` [s],
    at ``vertical_speed`` [m/s] or ``flight_path_angle`` [rad]."""

    type: ClassVar[str] = "climb"
    altitude: float | None = None
    delta_altitude: float | None = None
    duration: float | None = None
    vertical_speed: float | None = None
    flight_path_angle: float | None = None
    transition: float | None = None


@dataclasses.dataclass(frozen=True, kw_only=True)
class Descend(Climb):
    """Descend (keys as :class:`Climb`; ``delta_altitude`` is the height lost)."""

    type: ClassVar[str] = "descend"


@dataclasses.dataclass(frozen=True, kw_only=True)
class Roll(Segment):
    """Roll manoeuvre to ``angle`` [rad] and back, holding ``hold`` [s]; ramp time
    ``transition`` [s] or peak ``rate`` [rad/s]; ``doublet``: +angle, -angle, 0."""

    type: ClassVar[str] = "roll"
    angle: float
    hold: float = 0.0
    transition: float | None = None
    rate: float | None = None
    doublet: bool = False


@dataclasses.dataclass(frozen=True, kw_only=True)
class Pitch(Roll):
    """Pitch manoeuvre (keys as :class:`Roll`)."""

    type: ClassVar[str] = "pitch"


@dataclasses.dataclass(frozen=True, kw_only=True)
class Waypoints(Segment):
    """Fly through ``points`` (``(lat, lon, alt)`` [rad, rad, m], alt may be None)
    at ``speed`` [m/s], turning at ``rate`` [rad/s] or ``radius`` [m], climbing at
    ``vertical_speed`` [m/s]."""

    type: ClassVar[str] = "waypoints"
    points: Sequence[Sequence[float | None]]
    speed: float | None = None
    acceleration: float | None = None
    rate: float | None = None
    radius: float | None = None
    vertical_speed: float | None = None
    transition: float | None = None


_SEGMENT_CLASSES = {c.type: c for c in (Hold, Accelerate, Cruise, Turn, Climb, Descend, Roll,
                                        Pitch, Waypoints)}


@dataclasses.dataclass(frozen=True)
class Start:
    """Start state: ``lat, lon`` [rad], ``alt`` [m], horizontal ``speed`` [m/s],
    ``heading`` [rad], ``time`` [s]. :meth:`from_deg` takes lat, lon, heading in
    degrees."""

    lat: float
    lon: float
    alt: float = 0.0
    speed: float = 0.0
    heading: float = 0.0
    time: float = 0.0

    @classmethod
    def from_deg(cls, lat: float, lon: float, alt: float = 0.0, speed: float = 0.0,
                 heading: float = 0.0, time: float = 0.0) -> "Start":
        """Start with lat, lon, heading in degrees."""
        return cls(math.radians(lat), math.radians(lon), alt, speed, math.radians(heading),
                   time)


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


def _wrap(a: float) -> float:
    """Angle wrapped to (-pi, pi]."""
    a = math.remainder(a, 2.0 * math.pi)
    return math.pi if a == -math.pi else a


# ======================================================================================
# compiled model
# ======================================================================================
@dataclasses.dataclass
class _Ramp:
    ch: int          # 0 speed, 1 turn rate, 2 vertical speed, 3 roll, 4 pitch manoeuvre
    t0: float
    T: float
    delta: float


@dataclasses.dataclass
class _Model:
    pt: NDArray
    pc: NDArray
    pev: NDArray
    ev: NDArray
    opt: NDArray
    psi_off: NDArray = None
    bw: NDArray = None
    ct: NDArray = None
    cs: NDArray = None
    cc: NDArray = None
    cn: NDArray = None

    @property
    def arrays(self) -> tuple:
        return self.pt, self.pc, self.pev, self.ev, self.opt

    @property
    def cells(self) -> tuple:
        return self.ct, self.cs, self.cc, self.cn


_S5 = np.array([0.0, 0.0, 0.0, 10.0, -15.0, 6.0])


def _compose(coeffs: NDArray, a: float, c: float) -> NDArray:
    """Coefficients in ``x`` of ``P(a + c x)`` for the polynomial ``P`` (ascending)."""
    out = np.zeros(len(coeffs))
    out[0] = coeffs[-1]
    for coef in coeffs[-2::-1]:
        new = a * out
        new[1:] += c * out[:-1]
        new[0] += coef
        out = new
    return out


def _chebyshev_matrices(n: int) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """Chebyshev-Lobatto points (ascending) and the matrices values -> coefficients,
    coefficients -> integral coefficients (zero at x = -1), integral coefficients ->
    values at the points."""
    j = np.arange(n + 1)
    xs = -np.cos(np.pi * j / n)
    tk = np.cos(np.outer(np.arange(n + 1), np.arccos(np.clip(xs, -1, 1))))  # T_m(x_j)
    cj = np.ones(n + 1)
    cj[[0, n]] = 0.5
    v2c = (2.0 / n) * tk * cj[None, :]
    v2c[[0, n]] *= 0.5
    integ = np.zeros((n + 2, n + 1))
    integ[1, 0] = 1.0
    if n >= 2:
        integ[1, 2] = -0.5
    for k in range(2, n + 2):
        integ[k, k - 1] = 1.0 / (2 * k)
        if k + 1 <= n:
            integ[k, k + 1] = -1.0 / (2 * k)
    sign = (-1.0) ** np.arange(n + 2)
    integ[0] = -(sign[1:, None] * integ[1:]).sum(axis=0)
    emat = np.cos(np.outer(np.arccos(np.clip(xs, -1, 1)), np.arange(n + 2)))
    return (np.ascontiguousarray(xs), np.ascontiguousarray(v2c), np.ascontiguousarray(integ),
            np.ascontiguousarray(emat))


_CHEB = _chebyshev_matrices(_CHEB_N)


def _gl_tables() -> tuple[NDArray, NDArray]:
    glx = np.zeros((9, 8))
    glw = np.zeros((9, 8))
    for n in range(1, 9):
        x, w = np.polynomial.legendre.leggauss(n)
        glx[n, :n] = 0.5 * (x + 1.0)
        glw[n, :n] = 0.5 * w
    return glx, glw


_GLX, _GLW = _gl_tables()
_GL_CONST = np.array([0.0] + [math.factorial(n) ** 4 / ((2 * n + 1) * math.factorial(2 * n) ** 3)
                              for n in range(1, 9)])


def _rules(bw: NDArray, h: float, max_nodes: int = _GL_NODES) -> tuple[NDArray, NDArray]:
    """Gauss-Legendre nodes and sub-intervals per piece for a sample interval ``h``.

    The fewest nodes ``n`` (>= 2) with ``c_n (W h)^(2n) <= 1e-19``, ``c_n = (n!)^4 /
    ((2n+1) ((2n)!)^3)`` the Gauss-Legendre error constant (Davis & Rabinowitz,
    *Methods of Numerical Integration*, eq. 2.7.12) applied to a band-limited
    integrand of bandwidth ``W``; beyond ``max_nodes``, that many nodes on equal
    sub-intervals.
    """
    max_nodes = int(min(max(max_nodes, 2), 8))
    x = bw * h
    rn = np.full(bw.shape, max_nodes, dtype=np.int64)
    rm = np.ones(bw.shape, dtype=np.int64)
    done = np.zeros(bw.shape, dtype=bool)
    for n in range(2, max_nodes + 1):
        ok = ~done & (_GL_CONST[n] * x ** (2 * n) <= _RULE_TOL)
        rn[ok] = n
        done |= ok
    xm = (_RULE_TOL / _GL_CONST[max_nodes]) ** (1.0 / (2 * max_nodes))
    rm[~done] = np.ceil(x[~done] / xm).astype(np.int64)
    return rn, np.maximum(rm, 1)


def _compile(ta: float, tb: float, u0: float, psi0: float, ramps: Sequence[_Ramp],
             events: Sequence[NDArray], opt: NDArray) -> _Model:
    """Channel polynomials on the pieces of ``[ta, tb]`` from the ramps (all starting at
    or after ``ta``, where the channels are steady: speed ``u0``, heading ``psi0``)."""
    pts = [ta, tb]
    for r in ramps:
        pts += [r.t0, r.t0 + r.T]
    for e in events:
        pts += [e[0], e[0] + e[2], e[1] - e[2], e[1]]
    pts = np.unique(np.clip(np.asarray(pts, dtype=float), ta, tb))
    keep = [pts[0]]
    for p in pts[1:]:
        if p - keep[-1] > _MERGE:
            n = int(math.ceil((p - keep[-1]) / _PIECE_MAX))   # long pieces are split so
            if n > 1:                                          # that the heading stays small
                keep.extend(np.linspace(keep[-1], p, n + 1)[1:-1])
            keep.append(p)
    keep[-1] = tb
    if len(keep) < 2:
        keep = [ta, tb]
    bounds = np.asarray(keep)
    npc = len(bounds) - 1
    pc = np.zeros((npc, pk.NCH, pk.NCOEF))
    pev = np.full((npc, pk.MAX_EV), -1, dtype=np.int64)
    order = sorted(ramps, key=lambda r: r.t0)
    const = [float(u0), 0.0, 0.0, 0.0, 0.0]
    active: list[_Ramp] = []
    ptr = 0
    psi_k = _wrap(float(psi0))
    psi_off = np.zeros(npc)              # 2 pi multiples removed before each piece
    off = float(psi0) - psi_k
    ev = (np.asarray(events, dtype=float).reshape(-1, pk.EV_SIZE) if len(events)
          else np.zeros((1, pk.EV_SIZE)))
    inv = 1.0 / np.arange(1, pk.NCOEF)
    for k in range(npc):
        a, b = bounds[k], bounds[k + 1]
        L = b - a
        m = 0.5 * (a + b)
        while ptr < len(order) and order[ptr].t0 < m:
            active.append(order[ptr])
            ptr += 1
        still = []
        for r in active:
            if r.t0 + r.T <= m:
                const[r.ch] += r.delta
            else:
                still.append(r)
        active = still
        polys = np.zeros((5, 6))
        polys[:, 0] = const
        for r in active:
            polys[r.ch] += r.delta * _compose(_S5, (a - r.t0) / r.T, L / r.T)
        pc[k, pk.CH_U, :6] = polys[0]
        pc[k, pk.CH_W, :6] = polys[2]
        pc[k, pk.CH_PHI, :6] = polys[3]
        pc[k, pk.CH_THE, :6] = polys[4]
        pc[k, pk.CH_PSI, 0] = psi_k
        pc[k, pk.CH_PSI, 1:] = L * polys[1] * inv
        # next piece's start heading, reduced to (-pi, pi] so that the round-off of the
        # trigonometric arguments stays ~1e-16 rad however many turns are flown
        psi_off[k] = off
        end = float(pc[k, pk.CH_PSI].sum())
        psi_k = _wrap(end)
        off += end - psi_k
    mids = 0.5 * (bounds[:-1] + bounds[1:])
    fill = np.zeros(npc, dtype=np.int64)
    for j, e in enumerate(events):
        sel = np.arange(np.searchsorted(mids, e[0], "right"), np.searchsorted(mids, e[1], "left"))
        if sel.size:
            if fill[sel].max() >= pk.MAX_EV:  # pragma: no cover - at most 3 per segment
                raise ValueError("more than 3 vibrations overlap")
            pev[sel, fill[sel]] = j
            fill[sel] += 1
    return _Model(bounds, pc, pev, ev, opt, psi_off=psi_off)


def _dummy_cells(pt: NDArray) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    return (np.array([pt[0], pt[-1]]), np.zeros((1, 3)), np.zeros((1, 3, _CHEB_N + 2)),
            np.ones((1, 3), dtype=np.int64))


def _cheb_lengths(cs: NDArray, cc: NDArray) -> NDArray:
    """Number of Chebyshev coefficients to sum per cell and component, shape (C, 3).

    Trailing coefficients are dropped while their absolute sum stays at most
    ``_CHEB_TRIM`` (1e-3 ulp) of the component's scale ``max(|start value|, sum |c_m|,
    1)``: the sum changes by less than that anywhere in the cell (``|T_m| <= 1``),
    and not at all where the dropped coefficients are zero (most are: smooth cells
    need a few terms of the degree-25 series).
    """
    mag = np.abs(cc)
    tail = np.cumsum(mag[:, :, ::-1], axis=2)[:, :, ::-1]       # tail[m] = sum_{j >= m}
    scale = np.maximum(np.maximum(np.abs(cs), tail[:, :, 0]), 1.0)
    need = (tail > _CHEB_TRIM * scale[:, :, None]).sum(axis=2)   # tail is non-increasing
    return np.ascontiguousarray(np.maximum(need, 1), dtype=np.int64)


def _bandwidths(model: _Model) -> NDArray:
    """Upper estimate of the angular frequency content [rad/s] of each piece."""
    pt, pc, pev, ev, _ = model.arrays
    L = np.diff(pt)
    x = (np.arange(9) + 0.5) / 9.0
    tt = np.ascontiguousarray((pt[:-1, None] + L[:, None] * x[None, :]).ravel())
    out = np.empty((tt.size, 18))
    pk.state(tt, out, *model.arrays, *_dummy_cells(pt))
    rot = (np.linalg.norm(out[:, 12:15], axis=1) + np.abs(out[:, 16])).reshape(-1, 9).max(axis=1)
    curved = (np.abs(pc[:, [pk.CH_U, pk.CH_W, pk.CH_PHI, pk.CH_THE], 2:]).max(axis=(1, 2)) > 0) | \
             (np.abs(pc[:, pk.CH_PSI, 2:]).max(axis=1) > 0)
    bw = rot + np.where(curved, 6.0 / L, 0.0)
    for j in range(pk.MAX_EV):
        e = pev[:, j]
        has = e >= 0
        if has.any():
            row = ev[e[has]]
            amp = np.abs(row[:, pk.EV_ANG:pk.EV_ANG + 3]).sum(axis=1)
            bw[has] += (2.0 + 2.0 * amp) * row[:, pk.EV_OMEGA]
    return np.maximum(bw, 1e-3)


def _integrate(model: _Model, lat: float, lon: float, h: float) -> None:
    """Position cells of a compiled model from the start position (sets ct, cs, cc)."""
    if model.bw is None:
        model.bw = _bandwidths(model)
    pt = model.pt
    bounds, piece = [pt[0]], []
    for k in range(len(pt) - 1):
        L = pt[k + 1] - pt[k]
        n = max(1, int(math.ceil(L / min(_CELL_MAX, 10.0 / model.bw[k]) - 1e-9)))
        edges = np.linspace(pt[k], pt[k + 1], n + 1)
        bounds.extend(edges[1:])
        piece.extend([k] * n)
    xs, v2c, integ, emat = _CHEB
    model.ct, model.cs, model.cc, status, t_bad = pk.build_cells(
        np.asarray(bounds), np.asarray(piece, dtype=np.int64), *model.arrays, model.bw, float(lat),
        float(lon), float(h), xs, v2c, integ, emat, _CELL_TOL, 1e-6)
    model.cn = _cheb_lengths(model.cs, model.cc)
    if status == pk.STATUS_POLE:
        raise _PositionError(t_bad, "the trajectory comes closer than 0.5 deg to a pole")
    if status == pk.STATUS_UNRESOLVED:  # pragma: no cover - guard; bandwidths are upper bounds
        raise _PositionError(t_bad, "the position integration did not converge")


class _PositionError(Exception):
    def __init__(self, t: float, message: str) -> None:
        super().__init__(message)
        self.t, self.message = t, message


def _end_position(model: _Model) -> tuple[float, float, float]:
    end = model.cs[-1] + model.cc[-1].sum(axis=1)
    return float(end[0]), float(end[1]), float(end[2])


# ======================================================================================
# builder: segments -> ramps and vibration events
# ======================================================================================
def _modifier_dict(m: Any) -> dict | None:
    if m is None or isinstance(m, Mapping):
        return None if m is None else dict(m)
    if dataclasses.is_dataclass(m):
        return {f.name: getattr(m, f.name) for f in dataclasses.fields(m)}
    return m


def _segment_dict(seg: Any, i: int) -> dict[str, Any]:
    if isinstance(seg, Segment):
        d = {f.name: getattr(seg, f.name) for f in dataclasses.fields(seg)}
        d["type"] = seg.type
    elif isinstance(seg, Mapping):
        d = dict(seg)
    else:
        raise _SpecError(f"segments[{i}]", f"expected a Segment or a mapping, got "
                                           f"{type(seg).__name__}")
    for name in _MODIFIER_SCHEMAS:
        d[name] = _modifier_dict(d.get(name))
    return d


class _Builder:
    def __init__(self, start: Start, opt: NDArray, max_lat: float, max_acc: float,
                 ground: float, transition: float) -> None:
        self.opt = opt
        self.max_lat, self.max_acc = max_lat, max_acc
        self.ground, self.transition = ground, transition
        self.t = start.time
        self.u = start.speed
        self.psi = start.heading
        self.h = start.alt
        self.ramps: list[_Ramp] = []
        self.events: list[NDArray] = []
        self.spans: list[tuple] = []
        self.legs: list[tuple] = []      # (segment, point, t, lat, lon, alt) of waypoints
        self.index = 0
        # last point with a known position: (t, u, psi, lat, lon, h, ramps, events)
        self.known = (start.time, start.speed, start.heading, start.lat, start.lon, start.alt,
                      0, 0)

    # ---- helpers --------------------------------------------------------------------
    def _ramp(self, ch: int, t0: float, T: float, delta: float) -> None:
        if delta != 0.0:
            self.ramps.append(_Ramp(ch, t0, T, delta))

    def _transition(self, s: Mapping[str, Any]) -> float:
        v = _num(s, "transition", positive=True)
        return self.transition if v is None else v

    def _check_lateral(self, key: str, value: float, r: float) -> None:
        acc = self.u * r
        if acc > self.max_lat * (1.0 + 1e-12):
            if key == "radius":
                what = f"radius {value:g} m"
                hint = f"use a radius >= {self.u ** 2 / self.max_lat:.6g} m"
            else:
                what = f"rate {math.degrees(value):g} deg/s"
                hint = f"use a rate <= {math.degrees(self.max_lat / self.u):.6g} deg/s"
            _fail(key, f"{what} at speed {self.u:g} m/s needs a lateral acceleration of "
                       f"{acc:.4g} m/s^2 ({acc / G0:.3g} g) above max_lateral_acceleration "
                       f"{self.max_lat:.4g} m/s^2 ({self.max_lat / G0:.3g} g); {hint}")

    def _turn_rate(self, s: Mapping[str, Any], default_rate: float | None = None) -> float:
        key, val = _one_of(s, ("rate", "radius"), "how tight the turn is",
                           required=default_rate is None, positive=True)
        if key is None:
            key, val = "rate", default_rate
        if key == "radius":
            if not self.u > 0:
                _fail("radius", "a turn of given radius needs speed > 0 (the vehicle is at "
                                "rest; give rate instead)")
            r = self.u / val
        else:
            r = val
        self._check_lateral(key, val, r)
        return r

    @staticmethod
    def _plateau(total: float, peak: float, Tb: float) -> tuple[float, float]:
        """Peak value and hold time of an up-ramp / hold / down-ramp pulse of duration
        ``Tb`` ramps whose integral is ``total`` at ``|peak|`` (lower peak if short)."""
        t_at = abs(total) / peak
        if t_at >= Tb:
            return math.copysign(peak, total), t_at - Tb
        return total / Tb, 0.0

    def _climb_ramps(self, dh: float, wc: float, Tb: float, key: str, t0: float
                     ) -> tuple[list[_Ramp], float]:
        peak, hold = self._plateau(dh, wc, Tb)
        if math.atan2(abs(peak), self.u) > _MAX_FPA:
            _fail(key, f"flight-path angle {math.degrees(math.atan2(abs(peak), self.u)):.3g} deg "
                       f"above {math.degrees(_MAX_FPA):g} deg")
        acc = 1.875 * abs(peak) / Tb
        if acc > self.max_acc * (1.0 + 1e-12):
            _fail("transition", f"peak vertical acceleration {acc:.4g} m/s^2 above "
                                f"max_acceleration {self.max_acc:.4g} m/s^2; use a transition "
                                f">= {1.875 * abs(peak) / self.max_acc:.4g} s")
        t1 = t0 + Tb + hold
        return [_Ramp(2, t0, Tb, peak), _Ramp(2, t1, Tb, -peak)], t1 + Tb

    # ---- segments -----------------------------------------------------------------
    def add(self, i: int, s: dict[str, Any]) -> None:
        typ = s.get("type")
        if typ not in SEGMENT_TYPES:
            _fail("type", f"unknown segment type {typ!r}; expected one of "
                          f"{', '.join(SEGMENT_TYPES)}")
        t_start = self.t
        self.index = i
        getattr(self, "_seg_" + typ)(s)
        if typ in ("coning", "sculling", "vibration"):
            self._event(typ, s, t_start, self.t, "")
        for name in ("coning", "sculling", "vibration"):
            if s.get(name) is not None:
                if not isinstance(s[name], Mapping):
                    _fail(name, f"expected a table, got {s[name]!r}")
                self._event(name, s[name], t_start, self.t, name + ".")
        self.spans.append((i, typ, s.get("label"), t_start, self.t))

    def _seg_hold(self, s):
        T = _num(s, "duration", required=True, positive=True)
        if self.u != 0.0:
            _fail("type", f"hold needs the vehicle at rest but its speed is {self.u:g} m/s; "
                          "decelerate first (accelerate to speed 0)")
        self.t += T

    def _seg_accelerate(self, s):
        key, val = _one_of(s, ("speed", "delta_speed"), "the new speed")
        target = val if key == "speed" else self.u + val
        if target < 0:
            _fail(key, f"the speed would be {target:g} m/s; it must be >= 0")
        dv = target - self.u
        dkey, dval = _one_of(s, ("duration", "acceleration"), "how long", positive=True)
        if dkey == "duration":
            T = dval
        else:
            if dv == 0.0:
                _fail(dkey, "the speed does not change; use cruise")
            T = abs(dv) / dval
        peak = 1.875 * abs(dv) / T
        if peak > self.max_acc * (1.0 + 1e-12):
            _fail(dkey, f"peak acceleration {peak:.4g} m/s^2 ({peak / G0:.3g} g) above "
                        f"max_acceleration {self.max_acc:.4g} m/s^2; take at least "
                        f"{1.875 * abs(dv) / self.max_acc:.4g} s")
        self._ramp(0, self.t, T, dv)
        self.t += T
        self.u = self.u + dv

    def _seg_cruise(self, s):
        key, val = _one_of(s, ("duration", "distance"), "how long", positive=True)
        if key == "distance":
            if not self.u > 0:
                _fail("distance", "a cruise over a distance needs speed > 0")
            val = val / self.u
        self.t += val

    def _seg_turn(self, s):
        angle = _num(s, "angle", required=True)
        if angle == 0.0:
            _fail("angle", "the turn angle must be non-zero")
        if abs(angle) > 1000.0 * math.pi:
            _fail("angle", f"turn angle {math.degrees(angle):g} deg is too large")
        Tb = self._transition(s)
        r = self._turn_rate(s)
        peak, hold = self._plateau(angle, r, Tb)
        t1 = self.t + Tb + hold
        self._ramp(1, self.t, Tb, peak)
        self._ramp(1, t1, Tb, -peak)
        self.t = t1 + Tb
        self.psi += angle

    def _seg_climb(self, s, sign: float = 1.0):
        typ = "climb" if sign > 0 else "descend"
        other = "descend" if sign > 0 else "climb"
        if not self.u > 0:
            _fail("type", f"{typ} needs a horizontal speed > 0 (accelerate first)")
        vkey, vval = _one_of(s, ("vertical_speed", "flight_path_angle"), "the climb rate",
                             positive=True)
        if vkey == "flight_path_angle":
            if vval > _MAX_FPA:
                _fail(vkey, f"flight-path angle {math.degrees(vval):g} deg above "
                            f"{math.degrees(_MAX_FPA):g} deg")
            wc = self.u * math.tan(vval)
        else:
            wc = vval
        Tb = self._transition(s)
        tkey, tval = _one_of(s, ("altitude", "delta_altitude", "duration"), "how far")
        if tkey == "altitude":
            dh = tval - self.h
            if not sign * dh > 0:
                rel = "above" if sign > 0 else "below"
                _fail(tkey, f"altitude {tval:g} m is not {rel} the current altitude "
                            f"{self.h:g} m; use {other}")
        elif tkey == "delta_altitude":
            if not tval > 0:
                _fail(tkey, f"must be > 0 (the height {'gained' if sign > 0 else 'lost'}), "
                            f"got {tval:g}")
            dh = sign * tval
        else:
            if not tval > 0:
                _fail(tkey, f"must be > 0, got {tval:g}")
            if tval < 2.0 * Tb:
                _fail(tkey, f"duration {tval:g} s is shorter than the two transitions "
                            f"(2 x {Tb:g} s)")
            dh = sign * wc * (tval - Tb)
        if self.h + dh < self.ground - 1e-9:
            _fail(tkey, f"the {typ} ends at altitude {self.h + dh:g} m, below ground_altitude "
                        f"{self.ground:g} m (descends through the ground)")
        ramps, t_end = self._climb_ramps(dh, wc, Tb, vkey, self.t)
        self.ramps += ramps
        self.t = t_end
        self.h = self.h + dh

    def _seg_descend(self, s):
        self._seg_climb(s, -1.0)

    def _seg_roll(self, s, ch: int = 3):
        angle = _num(s, "angle", required=True)
        limit = math.pi if ch == 3 else _MAX_FPA
        if angle == 0.0 or abs(angle) > limit * (1 + 1e-12):
            _fail("angle", f"the angle must be non-zero and at most {math.degrees(limit):g} deg "
                           f"in size, got {math.degrees(angle):g} deg")
        hold = _num(s, "hold", nonneg=True) or 0.0
        key, val = _one_of(s, ("transition", "rate"), "how fast", required=False, positive=True)
        Tb = self.transition if key is None else (val if key == "transition"
                                                  else 1.875 * abs(angle) / val)
        t = self.t
        if s.get("doublet"):
            self._ramp(ch, t, Tb, angle)
            t1 = t + Tb + hold
            self._ramp(ch, t1, 2.0 * Tb, -2.0 * angle)
            t2 = t1 + 2.0 * Tb + hold
            self._ramp(ch, t2, Tb, angle)
            self.t = t2 + Tb
        else:
            self._ramp(ch, t, Tb, angle)
            t1 = t + Tb + hold
            self._ramp(ch, t1, Tb, -angle)
            self.t = t1 + Tb

    def _seg_pitch(self, s):
        self._seg_roll(s, 4)

    def _seg_coning(self, s):
        self._seg_cruise({"duration": _num(s, "duration", required=True, positive=True)})

    _seg_sculling = _seg_coning
    _seg_vibration = _seg_coning

    def _event(self, name: str, m: Mapping[str, Any], t0: float, t1: float, prefix: str):
        T = t1 - t0
        om = 2.0 * math.pi * _num(m, "frequency", required=True, positive=True, prefix=prefix)
        ramp = _num(m, "ramp", positive=True, prefix=prefix)
        if ramp is None:
            ramp = min(1.0, 0.25 * T)
        elif ramp > 0.5 * T * (1 + 1e-12):
            _fail(prefix + "ramp", f"ramp {ramp:g} s is longer than half the segment "
                                   f"({0.5 * T:g} s)")
        amp_a, ph_a, amp_l, ph_l = (np.zeros(3) for _ in range(4))

        def axis(default):
            a = m.get("axis") or default
            if a not in _AXES:
                _fail(prefix + "axis", f"axis must be one of x, y, z, got {a!r}")
            return _AXES[a]

        if name == "coning":
            amp = _num(m, "amplitude", required=True, prefix=prefix)
            k = axis("z")
            amp_a[(k + 1) % 3] = amp
            amp_a[(k + 2) % 3] = amp
            ph_a[(k + 2) % 3] = -0.5 * math.pi
        elif name == "sculling":
            k = axis("x")
            amp_a[k] = _num(m, "angular_amplitude", required=True, prefix=prefix)
            amp_l[(k + 1) % 3] = _num(m, "linear_amplitude", required=True, prefix=prefix)
            ph_l[(k + 1) % 3] = _num(m, "phase", prefix=prefix) or 0.0
        else:
            for key, arr in (("angular", amp_a), ("linear", amp_l), ("angular_phase", ph_a),
                             ("linear_phase", ph_l)):
                v = m.get(key)
                if v is None:
                    continue
                try:
                    vals = np.asarray(v, dtype=float).reshape(-1)
                except (TypeError, ValueError):
                    vals = np.zeros(0)
                if vals.size != 3 or not np.all(np.isfinite(vals)):
                    _fail(prefix + key, f"expected 3 finite numbers (x, y, z), got {v!r}")
                arr[:] = vals
            if not (np.any(amp_a) or np.any(amp_l)):
                _fail(prefix + "angular", "the vibration has no angular or linear amplitude")
        if np.abs(amp_a).sum() > _MAX_VIB_ANGLE * (1 + 1e-12):
            _fail(prefix + ("amplitude" if name == "coning" else
                            "angular_amplitude" if name == "sculling" else "angular"),
                  f"angular amplitudes add up to {math.degrees(np.abs(amp_a).sum()):.3g} deg, "
                  f"above {math.degrees(_MAX_VIB_ANGLE):g} deg")
        self.events.append(np.concatenate([[t0, t1, ramp, om], amp_a, ph_a, amp_l, ph_l]))

    # ---- waypoints ------------------------------------------------------------------
    def _window(self, ta, tb, u, psi, ramps, events, lat, lon, h):
        model = _compile(ta, tb, u, psi, ramps, events, self.opt)
        try:
            _integrate(model, lat, lon, h)
        except _PositionError as exc:
            _fail("type", f"{exc.message} (at t = {exc.t:.6g} s)")
        return _end_position(model)

    def _position_now(self) -> tuple[float, float, float]:
        t, u, psi, lat, lon, h, nr, ne = self.known
        if self.t == t:
            return lat, lon, h
        return self._window(t, self.t, u, psi, self.ramps[nr:], self.events[ne:], lat, lon, h)

    def _seg_waypoints(self, s):
        for name in _MODIFIER_SCHEMAS:
            if s.get(name) is not None:
                _fail(name, f"{name} cannot be superposed on waypoints; put it on a separate "
                            "segment")
        points = s.get("points")
        if isinstance(points, (str, bytes, Mapping)) or not isinstance(points, Sequence) or \
                not points:
            _fail("points", "expected a non-empty list of waypoints (lat, lon, alt)")
        pts = []
        for j, p in enumerate(points):
            key = f"points[{j}]"
            if isinstance(p, Mapping):
                vals = [p.get("lat"), p.get("lon"), p.get("alt")]
                names = [f"{key}.lat", f"{key}.lon", f"{key}.alt"]
            elif isinstance(p, Sequence) and 2 <= len(p) <= 3:
                vals = list(p) + [None] * (3 - len(p))
                names = [key] * 3
            else:
                _fail(key, f"expected (lat, lon[, alt]) or a table, got {p!r}")
            out = []
            for v, name, req in zip(vals, names, (True, True, False)):
                if v is None:
                    if req:
                        _fail(name, "missing latitude or longitude")
                    out.append(None)
                    continue
                if isinstance(v, bool) or not isinstance(v, (int, float, np.integer,
                                                             np.floating)) or \
                        not math.isfinite(float(v)):
                    _fail(name, f"expected a finite number, got {v!r}")
                out.append(float(v))
            if abs(out[0]) > math.radians(89.0):
                _fail(names[0], f"latitude {math.degrees(out[0]):g} deg beyond +-89 deg")
            pts.append((out, names))
        if s.get("speed") is not None:
            v = _num(s, "speed", positive=True)
            acc = _num(s, "acceleration", positive=True) or 1.0
            if v != self.u:
                self._seg_accelerate({"speed": v, "acceleration": acc})
        if not self.u > 0:
            _fail("speed", "waypoints need a speed > 0 (give speed)")
        r = self._turn_rate(s, default_rate=math.radians(3.0))
        wc = _num(s, "vertical_speed", positive=True) or 5.0
        Tb = self._transition(s)
        lat, lon, h = self._position_now()
        for j, ((plat, plon, palt), names) in enumerate(pts):
            alt = self.h if palt is None else palt
            if alt < self.ground - 1e-9:
                _fail(names[2], f"altitude {alt:g} m is below ground_altitude {self.ground:g} m")
            lat, lon, h = self._leg(f"points[{j}]", names[2], plat, plon, alt, r, wc, Tb,
                                    lat, lon, h)
            self.legs.append((self.index, j, self.t, plat, plon, alt))
        self.known = (self.t, self.u, self.psi, lat, lon, h, len(self.ramps), len(self.events))

    def _leg(self, key, alt_key, plat, plon, alt, r, wc, Tb, lat, lon, h):
        u, psi0, t0 = self.u, self.psi, self.t
        dh = alt - self.h
        if dh != 0.0:
            climb, t_climb = self._climb_ramps(dh, wc, Tb, "vertical_speed", t0)
        else:
            climb, t_climb = [], t0

        def turn(delta):
            if delta == 0.0:
                return [], 0.0
            peak, hold = self._plateau(delta, r, Tb)
            return [_Ramp(1, t0, Tb, peak), _Ramp(1, t0 + Tb + hold, Tb, -peak)], 2 * Tb + hold

        r_m, r_n = earth.radii_of_curvature(plat)
        r_m, r_n = float(r_m), float(r_n)
        dn = (plat - lat) * (r_m + alt)
        de = _wrap(plon - lon) * (r_n + alt) * math.cos(plat)
        delta = _wrap(math.atan2(de, dn) - psi0)
        ts = max(math.hypot(dn, de) / u - turn(delta)[1], 0.0)
        for _ in range(60):
            tr, t_turn = turn(delta)
            t_leg = t_turn + ts
            end = self._window(t0, t0 + t_leg, u, psi0, tr + climb, [], lat, lon, h)
            mn = (end[0] - plat) * (r_m + alt)
            me = _wrap(end[1] - plon) * (r_n + alt) * math.cos(plat)
            if math.hypot(mn, me) <= _WAYPOINT_TOL:
                break
            psl = psi0 + delta
            along = mn * math.cos(psl) + me * math.sin(psl)
            cross = -mn * math.sin(psl) + me * math.cos(psl)
            ts -= along / u
            if ts < 0.0:
                _fail(key, "the waypoint cannot be reached: it is too close for the turn "
                           f"(about {u / r:.4g} m radius) from the current track")
            delta -= cross / max(u * ts, u / r)
        else:
            _fail(key, "cannot solve the leg to this waypoint (too close for the turn?)")
        if t_climb > t0 + t_leg + 1e-9:
            _fail(alt_key, f"the altitude change of {dh:g} m takes {t_climb - t0:.4g} s at "
                           f"vertical_speed {wc:g} m/s but the leg takes {t_leg:.4g} s; raise "
                           "vertical_speed or move the waypoint")
        self.ramps += tr + climb
        self.t = t0 + t_leg
        self.psi = psi0 + delta
        self.h = alt
        return end


# ======================================================================================
# the profile
# ======================================================================================
_STATE_COLS = 18
_MEMO_MAX = 1 << 18


class Profile(AnalyticMotion):
    """A trajectory from a start state and segments, with exact ideal IMU output.

    See the module docstring for the kinematic model, the segment types and
    their keys, the IMU equations and the accuracy.

    Parameters
    ----------
    start
        :class:`Start` (radians, SI).
    segments
        Segment objects (:class:`Hold`, :class:`Turn`, ...) or mappings with a
        ``type`` and the keys in SI units and radians.
    vehicle
        ``"aircraft"`` (coordinated bank, 2 g lateral limit) or ``"car"`` (no
        bank, 1 g lateral limit).
    bank
        ``"coordinated"`` (roll ``atan(u r / g0)`` in turns) or ``"none"``;
        default by ``vehicle``.
    max_lateral_acceleration, max_acceleration
        Limits [m/s^2] of ``u^2 / radius`` in turns and of the peak longitudinal
        and vertical acceleration; defaults by vehicle (car 1 g and 1 g,
        aircraft 2 g and 1 g).
    ground_altitude
        Lowest allowed altitude [m].
    transition
        Default ramp time [s] of turns, climbs and manoeuvres.

    Raises
    ------
    InputError
        With ``column`` naming the segment and key, e.g. ``segments[3].radius``.
    """

    def __init__(self, start: Start, segments: Sequence[Any], *, vehicle: str = "aircraft",
                 bank: str | None = None, max_lateral_acceleration: float | None = None,
                 max_acceleration: float | None = None, ground_altitude: float = 0.0,
                 transition: float = 2.0) -> None:
        try:
            self._setup(start, segments, vehicle, bank, max_lateral_acceleration,
                        max_acceleration, ground_altitude, transition)
        except _SpecError as exc:
            raise InputError(exc.message, column=exc.path) from None

    # ---- construction ---------------------------------------------------------------
    def _setup(self, start, segments, vehicle, bank, max_lat, max_acc, ground, transition):
        if vehicle not in VEHICLES:
            _fail("vehicle", f"vehicle must be one of {', '.join(VEHICLES)}, got {vehicle!r}")
        d_lat, d_acc, d_bank = _DEFAULT_LIMITS[vehicle]
        bank = d_bank if bank is None else bank
        if bank not in BANK_MODES:
            _fail("bank", f"bank must be one of {', '.join(BANK_MODES)}, got {bank!r}")
        opts = {"max_lateral_acceleration": max_lat, "max_acceleration": max_acc,
                "ground_altitude": ground, "transition": transition}
        max_lat = d_lat if max_lat is None else _num(opts, "max_lateral_acceleration",
                                                     positive=True)
        max_acc = d_acc if max_acc is None else _num(opts, "max_acceleration", positive=True)
        ground = _num(opts, "ground_altitude", required=True)
        transition = _num(opts, "transition", required=True, positive=True)
        if not isinstance(start, Start):
            _fail("start", f"expected a Start, got {type(start).__name__}")
        sd = dataclasses.asdict(start)
        for key in ("lat", "lon", "alt", "speed", "heading", "time"):
            _num(sd, key, required=True, prefix="start.")
        if abs(start.lat) > math.radians(89.0):
            _fail("start.lat", f"latitude {math.degrees(start.lat):g} deg beyond +-89 deg "
                               "(radians expected; use Start.from_deg for degrees)")
        if start.speed < 0:
            _fail("start.speed", f"speed must be >= 0, got {start.speed:g} m/s")
        if start.alt < ground - 1e-9:
            _fail("start.alt", f"altitude {start.alt:g} m is below ground_altitude {ground:g} m")
        from ..io.plausibility import ALT_RANGE
        if start.alt > ALT_RANGE[1]:     # the normal gravity and the Earth model end there
            _fail("start.alt", f"altitude {start.alt:g} m above {ALT_RANGE[1]:g} m; expected a "
                               "height near the Earth's surface")
        if isinstance(segments, (str, bytes, Mapping)) or not isinstance(segments, Sequence):
            _fail("segments", "expected a list of segments")
        if not segments:
            _fail("segments", "at least one segment is needed")
        self.start = start
        self.segments = tuple(segments)
        self.vehicle, self.bank = vehicle, bank
        self.max_lateral_acceleration, self.max_acceleration = max_lat, max_acc
        self.ground_altitude, self.transition = ground, transition
        opt = np.array([1.0 if bank == "coordinated" else 0.0, G0])
        b = _Builder(start, opt, max_lat, max_acc, ground, transition)
        for i, seg in enumerate(segments):
            try:
                b.add(i, _segment_dict(seg, i))
            except _SpecError as exc:
                if exc.path.startswith("segments["):
                    raise
                raise _SpecError(f"segments[{i}].{exc.path}", exc.message) from None
        model = _compile(start.time, b.t, start.speed, start.heading, b.ramps, b.events, opt)
        try:
            _integrate(model, start.lat, start.lon, start.alt)
        except _PositionError as exc:
            seg = next((sp for sp in b.spans if sp[3] <= exc.t <= sp[4]), b.spans[-1])
            _fail(f"segments[{seg[0]}]", f"{exc.message} (at t = {exc.t:.6g} s)")
        self._model = model
        self._spans = b.spans
        self._legs = b.legs
        self.t_start = float(start.time)
        self.t_end = float(b.t)
        self._memo: tuple | None = None

    @classmethod
    def from_config(cls, table: Mapping[str, Any], source: str | None = None, *,
                    prefix: str = "trajectory") -> "Profile":
        """Build from a ``[trajectory]`` table (parsed TOML, quantities with units).

        Parameters
        ----------
        table
            The contents of the ``[trajectory]`` table: see
            :data:`TRAJECTORY_SCHEMA`, :data:`SEGMENT_SCHEMAS` and the module docstring.
        source
            File name for messages.
        prefix
            Dotted key of ``table`` in the configuration (for messages).

        Raises
        ------
        ConfigError
            Naming the key, e.g. ``trajectory.segments[3].radius``.
        """
        cfg = _config.validate(table, TRAJECTORY_SCHEMA, source, prefix=prefix)
        segs = []
        for i, raw in enumerate(cfg["segments"]):
            p = f"{prefix}.segments[{i}]"
            if not isinstance(raw, Mapping):
                raise ConfigError(f"expected a table, got {raw!r}", file=source, key=p)
            if "type" not in raw:
                raise ConfigError(f"missing required key 'type' (one of "
                                  f"{', '.join(SEGMENT_TYPES)})", file=source, key=f"{p}.type")
            _config.validate({"type": raw["type"]}, {"type": _COMMON["type"]}, source, prefix=p)
            seg = _config.validate(raw, SEGMENT_SCHEMAS[raw["type"]], source, prefix=p)
            for name, schema in _MODIFIER_SCHEMAS.items():
                if seg.get(name) is not None:
                    seg[name] = _config.validate(seg[name], schema, source, prefix=f"{p}.{name}")
            segs.append(seg)
        obj = cls.__new__(cls)
        try:
            obj._setup(Start(**cfg["start"]), segs, cfg["vehicle"], cfg["bank"],
                       cfg["max_lateral_acceleration"], cfg["max_acceleration"],
                       cfg["ground_altitude"], cfg["transition"])
        except _SpecError as exc:
            raise ConfigError(exc.message, file=source, key=f"{prefix}.{exc.path}") from None
        return obj

    # ---- time span ------------------------------------------------------------------
    @property
    def duration(self) -> float:
        """Length of the profile [s]."""
        return self.t_end - self.t_start

    def sample_times(self, rate: float) -> NDArray:
        """Uniform times ``t_start + k / rate`` [s] from the start up to the end (inclusive
        when the duration is a whole number of samples)."""
        rate = float(rate)
        if not (math.isfinite(rate) and rate > 0):
            raise InputError(f"rate must be > 0, got {rate!r}", column="rate")
        n = int(math.floor(self.duration * rate * (1.0 + 1e-13) + 1e-9))
        return self.t_start + np.arange(n + 1) / rate

    @property
    def segment_times(self) -> pd.DataFrame:
        """Start and end time [s] of every segment (index: segment number)."""
        return pd.DataFrame([{"type": s[1], "label": s[2], "t_start": s[3], "t_end": s[4]}
                             for s in self._spans],
                            index=pd.Index([s[0] for s in self._spans], name="segment"))

    @property
    def waypoint_times(self) -> pd.DataFrame:
        """Time [s] at which each waypoint is passed, with the waypoint (``lat, lon``
        [deg], ``alt`` [m]); columns ``segment, point, t, lat, lon, alt``."""
        return pd.DataFrame([{"segment": g[0], "point": g[1], "t": g[2],
                              "lat": math.degrees(g[3]), "lon": math.degrees(g[4]),
                              "alt": g[5]} for g in self._legs],
                            columns=["segment", "point", "t", "lat", "lon", "alt"])

    @property
    def n_pieces(self) -> int:
        """Number of polynomial pieces."""
        return len(self._model.pt) - 1

    @property
    def n_cells(self) -> int:
        """Number of position-integration cells."""
        return len(self._model.ct) - 1

    @classmethod
    def from_deg(cls, *args, **kwargs):
        """Not available: give the start with :meth:`Start.from_deg` and segment angles
        in radians (or use :meth:`from_config` with units)."""
        raise TypeError("Profile has no from_deg; use Start.from_deg and math.radians for "
                        "segment angles, or Profile.from_config with units")

    def initial_state(self, t0: float | None = None) -> dict[str, float]:
        """Position, velocity and attitude at ``t0`` (default: the profile's start), as
        :meth:`AnalyticMotion.initial_state`."""
        return super().initial_state(self.t_start if t0 is None else t0)

    def pva(self, t0: float | None = None) -> dict[str, float]:
        """Alias of :meth:`initial_state`."""
        return self.initial_state(t0)

    def init_arg(self, t0: float | None = None) -> str:
        """:meth:`initial_state` as the ``--init`` argument of ``strapdown navigate``."""
        return super().init_arg(self.t_start if t0 is None else t0)

    def _check_span(self, t: NDArray) -> None:
        if t.size and (t.min() < self.t_start - 1e-9 or t.max() > self.t_end + 1e-9):
            raise InputError(f"times must lie in the profile's span [{self.t_start:g}, "
                             f"{self.t_end:g}] s, got [{t.min():g}, {t.max():g}]", column="t")

    # ---- state ----------------------------------------------------------------------
    def _state(self, t: NDArray) -> NDArray:
        memo = self._memo
        if memo is not None and memo[0].shape == t.shape and np.array_equal(memo[0], t):
            return memo[1]
        self._check_span(t)
        out = np.empty((t.size, _STATE_COLS))
        pk.state(np.ascontiguousarray(t, dtype=float), out, *self._model.arrays,
                 *self._model.cells)
        # the ECEF hooks are called in turn on the same nodes: keep the last (small) one
        self._memo = (t.copy(), out) if t.size <= _MEMO_MAX else None
        return out

    def kinematics(self, t: ArrayLike) -> pd.DataFrame:
        """Analytic truth at ``t`` in SI units and radians (for checks and plots).

        Columns: ``lat, lon`` [rad], ``alt`` [m], ``VN, VE, VD`` [m/s], ``AN, AE, AD``
        (``dv_n/dt``, m/s^2), ``roll, pitch, yaw`` [rad; yaw continuous, not wrapped],
        ``w_nb_x, w_nb_y, w_nb_z`` (body rate relative to NED, rad/s), ``speed``
        (horizontal, m/s), ``turn_rate`` (``dpsi/dt`` of the track, rad/s),
        ``climb_rate`` (m/s, up; without vibration).
        """
        t = _time(t)
        st = self._state(t).copy()
        st[:, 11] += self._model.psi_off[pk_find(self._model.pt, t)]
        cols = ["lat", "lon", "alt", "VN", "VE", "VD", "AN", "AE", "AD", "roll", "pitch", "yaw",
                "w_nb_x", "w_nb_y", "w_nb_z", "speed", "turn_rate", "climb_rate"]
        return pd.DataFrame(st, index=pd.Index(t, name="t"), columns=cols)

    # ---- AnalyticMotion hooks (ECEF form) ----------------------------------------------
    @property
    def _bandwidth(self) -> float:
        return float(self._model.bw.max())

    def _mat_nb(self, st: NDArray) -> NDArray:
        return _euler_mat(st[:, 9], st[:, 10], st[:, 11])

    def _pos_e(self, t):
        st = self._state(t)
        return earth.lla_to_ecef(st[:, 0], st[:, 1], st[:, 2])

    def _vel_e(self, t):
        st = self._state(t)
        return _m_v(earth.mat_en(st[:, 0], st[:, 1]), st[:, 3:6])

    def _acc_e(self, t):
        # a_e = mat_en (dv_n/dt + w_en_n x v_n)
        st = self._state(t)
        w_en = earth.transport_rate_n(st[:, 0], st[:, 2], st[:, 3], st[:, 4])
        return _m_v(earth.mat_en(st[:, 0], st[:, 1]), st[:, 6:9] + np.cross(w_en, st[:, 3:6]))

    def _mat_eb(self, t):
        st = self._state(t)
        return earth.mat_en(st[:, 0], st[:, 1]) @ self._mat_nb(st)

    def _w_eb_b(self, t):
        # w_eb_b = w_nb_b + mat_bn w_en_n
        st = self._state(t)
        w_en = earth.transport_rate_n(st[:, 0], st[:, 2], st[:, 3], st[:, 4])
        return st[:, 12:15] + np.einsum("nji,nj->ni", self._mat_nb(st), w_en)

    def _nav_array(self, t: NDArray) -> NDArray:
        """Navigation truth, shape (13, n): one row per :data:`TRAJECTORY_COLUMNS`."""
        self._check_span(t)
        out = np.empty((pk.NAV_COLS, t.size))
        pk.navigation(np.ascontiguousarray(t, dtype=float), out, *self._model.arrays,
                      *self._model.cells)
        return out

    def _nav(self, t):
        return dict(zip(TRAJECTORY_COLUMNS, self._nav_array(t)))

    def trajectory(self, t: ArrayLike) -> pd.DataFrame:
        """True navigation state at ``t`` (see :meth:`AnalyticMotion.trajectory`): the
        integrated geodetic position, ``v_n`` and the attitude of the model, from one
        numba kernel writing straight into the frame's columns."""
        t = _time(t)
        return pd.DataFrame(self._nav_array(t).T, index=pd.Index(t, name="t"),
                            columns=TRAJECTORY_COLUMNS, copy=False)

    # ---- sensors (NED form, numba) ------------------------------------------------------
    def _rates_array(self, t: NDArray, gravity: str) -> NDArray:
        """``w_ib_b`` and ``f_b`` at ``t``, shape (n, 6)."""
        self._check_span(t)
        out = np.empty((t.size, 6))
        pk.rates(np.ascontiguousarray(t, dtype=float), out, *self._model.arrays,
                 *self._model.cells, _GRAV[gravity])
        return out

    def _rates(self, t: NDArray, gravity: str) -> tuple[NDArray, NDArray]:
        out = self._rates_array(t, gravity)
        return out[:, :3], out[:, 3:]

    def imu_rates(self, t: ArrayLike, gravity: str = "somigliana") -> pd.DataFrame:
        """Ideal IMU rate samples at ``t`` (see :meth:`AnalyticMotion.imu_rates`), from one
        numba kernel writing straight into the frame."""
        t = _time(t)
        out = self._rates_array(t, _gravity_model(gravity))
        return pd.DataFrame(out, index=pd.Index(t, name="t"), columns=RATE_COLUMNS, copy=False)

    def imu_increments(self, t: ArrayLike, gravity: str = "somigliana", *,
                       method: str = "auto", nodes: int = _GL_NODES) -> pd.DataFrame:
        """Exact ideal IMU increments over ``(t_{k-1}, t_k]``.

        ``dtheta_k = int w_ib_b dt``, ``dv_k = int f_b dt`` of the NED-form
        integrands (module docstring) by Gauss-Legendre quadrature, the sample
        intervals split at the pieces' boundaries and the nodes per piece chosen
        from its bandwidth (at most ``nodes`` per sub-interval). Parallel numba
        kernel writing straight into the output frame.

        Parameters
        ----------
        t
            Strictly increasing times [s] inside the profile's span.
        gravity
            ``"somigliana"`` (NED navigators) or ``"j2"`` (ECI navigators).
        method
            ``"auto"`` (this fast path) or ``"quadrature"`` (the base class's generic
            ECEF-form quadrature with ``nodes`` per sub-interval; slow, for checks).
        nodes
            Maximum (``"auto"``) or fixed (``"quadrature"``) nodes per sub-interval.

        Returns
        -------
        DataFrame indexed by ``t`` with ``dtheta_x, dtheta_y, dtheta_z`` [rad] and
        ``dv_x, dv_y, dv_z`` [m/s]; the first row is zero.
        """
        if method == "quadrature":
            t = _time(t, increasing=True)
            self._check_span(t)
            return super().imu_increments(t, gravity, method=method, nodes=nodes)
        if method != "auto":
            raise InputError(f"method must be 'auto' or 'quadrature', got {method!r}",
                             column="method")
        gravity = _gravity_model(gravity)
        t = _time(t)
        h_min, h_max = pk.step_range(t)        # one pass, no temporary
        if not h_min > 0.0:
            raise InputError("time must be strictly increasing", column="t")
        self._check_span(t)
        out = self._increments_array(t, gravity, int(nodes), h_max)
        return pd.DataFrame(out, index=pd.Index(t, name="t", copy=False),
                            columns=INCREMENT_COLUMNS, copy=False)

    def _increments_array(self, t: NDArray, gravity: str, nodes: int, h: float) -> NDArray:
        """Increments at the strictly increasing ``t`` of longest step ``h``, (n, 6)."""
        out = np.empty((t.size, 6))
        if t.size < 2:
            out[:] = 0.0
            return out
        rn, rm = _rules(self._model.bw, h, nodes)
        pk.increments(t, out, *self._model.arrays, *self._model.cells, rn, rm, _GLX, _GLW,
                      _GRAV[gravity])
        return out


_GRAV = {"somigliana": pk.GRAV_SOMIGLIANA, "j2": pk.GRAV_J2}


def pk_find(edges: NDArray, t: NDArray) -> NDArray:
    """Piece (or cell) index of each time, as the kernels find it."""
    return np.clip(np.searchsorted(edges, t, side="right") - 1, 0, len(edges) - 2)


def _euler_mat(roll: NDArray, pitch: NDArray, yaw: NDArray) -> NDArray:
    """``Rz(yaw) Ry(pitch) Rx(roll)``, shape (n, 3, 3)."""
    sf, cf = np.sin(roll), np.cos(roll)
    st, ct = np.sin(pitch), np.cos(pitch)
    sy, cy = np.sin(yaw), np.cos(yaw)
    m = np.empty(roll.shape + (3, 3))
    m[:, 0, 0], m[:, 0, 1], m[:, 0, 2] = ct * cy, -cf * sy + sf * st * cy, sf * sy + cf * st * cy
    m[:, 1, 0], m[:, 1, 1], m[:, 1, 2] = ct * sy, cf * cy + sf * st * sy, -sf * cy + cf * st * sy
    m[:, 2, 0], m[:, 2, 1], m[:, 2, 2] = -st, sf * ct, cf * ct
    return m


def load_profile(path: str | Path, table: str = "trajectory") -> Profile:
    """Read a TOML file and build the :class:`Profile` of its ``[trajectory]`` table.

    Errors are :class:`~strapdown.config.ConfigError` naming the file, the line of
    the key where it can be found, and the dotted key.
    """
    name = str(path)
    # missing, unreadable, not UTF-8, invalid TOML (with its line): names the file
    data, text = _config.read_toml(path)
    if not isinstance(data.get(table), Mapping):
        raise ConfigError(f"no [{table}] table", file=name, key=table)
    try:
        return Profile.from_config(data[table], name, prefix=table)
    except ConfigError as exc:
        if exc.row is None and exc.key:
            raise ConfigError(exc.message, file=exc.file, key=exc.key,
                              row=_config._line_of(exc.key, _config.key_lines(text))) from None
        raise


# ======================================================================================
# benchmark
# ======================================================================================
#: The ``[run]`` and ``[trajectory]`` tables of ``examples/scenarios/aircraft_flight.toml``
#: (the shipped 54-minute flight: take-off, climb, turns, 15 min of coning, roll doublet,
#: descent; the tests check that the two agree): what :func:`benchmark_synthesis` times.
BENCHMARK_SCENARIO = """\
[run]
rate = "100 Hz"

[trajectory]
vehicle = "aircraft"
[trajectory.start]
lat = "50.40 deg"
lon = "30.45 deg"
alt = "170 m"
heading = "80 deg"
[[trajectory.segments]]
type = "hold"
duration = "120 s"
[[trajectory.segments]]
type = "accelerate"
speed = "75 m/s"
duration = "40 s"
[[trajectory.segments]]
type = "climb"
altitude = "3000 m"
vertical_speed = "8 m/s"
[[trajectory.segments]]
type = "turn"
angle = "120 deg"
rate = "3 deg/s"
[[trajectory.segments]]
type = "accelerate"
speed = "120 m/s"
duration = "60 s"
[[trajectory.segments]]
type = "cruise"
duration = "900 s"
coning = { amplitude = "0.05 deg", frequency = "4 Hz" }
[[trajectory.segments]]
type = "roll"
angle = "30 deg"
rate = "10 deg/s"
doublet = true
[[trajectory.segments]]
type = "turn"
angle = "-180 deg"
radius = "4000 m"
[[trajectory.segments]]
type = "cruise"
duration = "900 s"
[[trajectory.segments]]
type = "descend"
altitude = "1000 m"
vertical_speed = "6 m/s"
[[trajectory.segments]]
type = "turn"
angle = "90 deg"
rate = "2 deg/s"
[[trajectory.segments]]
type = "cruise"
duration = "300 s"
"""


def _benchmark_tables(scenario: str | Path | None) -> tuple[Mapping[str, Any], float, str]:
    """``[trajectory]`` table, ``[run]`` rate [Hz] and name of the benchmark scenario."""
    if scenario is None:
        data, name = tomllib.loads(BENCHMARK_SCENARIO), "aircraft_flight.toml (built in)"
    else:
        name = str(scenario)
        data, _ = _config.read_toml(scenario)     # every read failure names the file
        if not isinstance(data.get("trajectory"), Mapping):
            raise ConfigError("no [trajectory] table", file=name, key="trajectory")
    run = data.get("run") if isinstance(data.get("run"), Mapping) else {}
    rate = _config.parse_quantity(run.get("rate", "100 Hz"), "Hz", key="run.rate",
                                  source=name)
    return data["trajectory"], float(rate), name


def benchmark_synthesis(n: int | None = None, rate: float | None = None,
                        gravity: str = "somigliana", repeats: int = 3, *,
                        scenario: str | Path | None = None) -> dict[str, Any]:
    """Speed and memory of the exact IMU synthesis the way a user runs it.

    The path timed is the user's: :meth:`Profile.from_config` on the scenario's
    ``[trajectory]`` table (the shipped aircraft flight :data:`BENCHMARK_SCENARIO`
    unless ``scenario`` names a TOML file), :meth:`Profile.sample_times` at the
    scenario's ``[run]`` rate, then :meth:`Profile.imu_increments` of the whole flight
    (what ``strapdown simulate`` calls, with :meth:`Profile.trajectory`, timed too).

    Parameters
    ----------
    n
        Minimum number of samples per timed run: each run synthesizes the whole flight
        ``ceil(n / samples of the flight)`` times (default once).
    rate
        Sample rate [Hz] (default: the scenario's ``[run]`` rate).
    gravity
        ``"somigliana"`` or ``"j2"``.
    repeats
        Timed runs, after a warm-up that compiles the kernels (or loads them from the
        cache).
    scenario
        Scenario TOML file with a ``[trajectory]`` table (and ``[run]`` rate).

    Returns
    -------
    dict with ``samples`` (per run), ``flight_samples``, ``flights`` (per run),
    ``rate_hz``, ``samples_per_s`` (median over the runs, wall clock),
    ``best_samples_per_s``, ``cpu_samples_per_s`` (samples per second of process
    CPU time, all threads: what one core does, whatever the load),
    ``trajectory_samples_per_s`` (median, :meth:`Profile.trajectory` of the flight),
    ``peak_bytes_per_sample`` (peak traced by :mod:`tracemalloc` over creating the time
    array and synthesizing the flight, output frame included, per sample),
    ``profile_build_s`` (warm :meth:`Profile.from_config`), ``profile_duration_s``,
    ``pieces``, ``cells``, ``model_bytes``, ``threads`` (numba threads of the
    parallel increments kernel), ``load_average`` (1, 5, 15 min, before and after, from
    :func:`os.getloadavg`: on a shared machine the wall-clock rates fall with the
    load) and ``scenario``.
    """
    from numba import get_num_threads

    if repeats < 1 or (n is not None and n < 1):
        raise ValueError("n must be >= 1 and repeats >= 1")
    load_before = os.getloadavg()
    table, scenario_rate, name = _benchmark_tables(scenario)
    rate = scenario_rate if rate is None else float(rate)
    source = name if scenario is not None else None
    prof = Profile.from_config(table, source)           # compiles / loads the kernels
    start = time.perf_counter()
    prof = Profile.from_config(table, source)
    build_s = time.perf_counter() - start
    t = prof.sample_times(rate)
    flight = t.size - 1
    if flight < 1:
        raise ValueError(f"the flight has no sample interval at {rate:g} Hz")
    flights = 1 if n is None else max(1, math.ceil(n / flight))
    prof.imu_increments(t[:2000], gravity)                 # warm-up
    prof.trajectory(t[:2000])
    del t
    tracemalloc.start()
    t = prof.sample_times(rate)
    imu = prof.imu_increments(t, gravity)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    del imu
    wall, cpu, traj = [], [], []
    for _ in range(repeats):
        c0, w0 = time.process_time(), time.perf_counter()
        for _ in range(flights):
            imu = prof.imu_increments(t, gravity)
            del imu
        wall.append(time.perf_counter() - w0)
        cpu.append(time.process_time() - c0)
        w0 = time.perf_counter()
        truth = prof.trajectory(t)
        traj.append(time.perf_counter() - w0)
        del truth
    samples = flights * flight
    model = prof._model
    model_bytes = sum(a.nbytes for a in (*model.arrays, *model.cells))
    return {"scenario": name, "samples": samples, "flight_samples": flight,
            "flights": flights, "rate_hz": rate, "repeats": repeats,
            "samples_per_s": samples / float(np.median(wall)),
            "best_samples_per_s": samples / min(wall),
            "cpu_samples_per_s": samples / float(np.median(cpu)),
            "trajectory_samples_per_s": flight / float(np.median(traj)),
            "peak_bytes_per_sample": peak / flight, "profile_build_s": build_s,
            "profile_duration_s": prof.duration, "pieces": prof.n_pieces,
            "cells": prof.n_cells, "model_bytes": model_bytes, "threads": get_num_threads(),
            "load_average": {"before": load_before, "after": os.getloadavg()}}
