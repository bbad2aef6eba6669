"""Segments of a trajectory profile: the start state, the segment types and the
vibrations superposed on them (the Python form of ``[[trajectory.segments]]``).

A :class:`~strapdown.motion.profile.Profile` is built from a :class:`Start` and a
list of these segment dataclasses (or of mappings with the same keys); the TOML
form and its schemas are in :mod:`strapdown.motion.profile_config`.

Segments
--------
Python: segment dataclasses (SI units, radians) passed to
:class:`~strapdown.motion.profile.Profile`; TOML: ``[[trajectory.segments]]``
tables with ``type`` and the same keys with units (validated against
:data:`~strapdown.motion.profile_config.SEGMENT_SCHEMAS`, see
:data:`~strapdown.motion.profile_config.TRAJECTORY_SCHEMA` and
:meth:`Profile.from_config <strapdown.motion.profile.Profile.from_config>`).
Transitions default to the trajectory's ``transition`` (2 s). Positive angles
turn right (clockwise from above), pitch up and roll right wing down. Every
segment has a ``type`` and may have a ``label`` (a name shown in
:attr:`Profile.segment_times <strapdown.motion.profile.Profile.segment_times>`).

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

Public names: :class:`Start`, the segments :class:`Hold`, :class:`Accelerate`,
:class:`Cruise`, :class:`Turn`, :class:`Climb`, :class:`Descend`, :class:`Roll`,
:class:`Pitch`, :class:`Waypoints` (base :class:`Segment`), the superposed motions
:class:`ConingVibration`, :class:`ScullingVibration`, :class:`Vibration`, and
:data:`SEGMENT_TYPES`.
"""
from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from typing import ClassVar

__all__ = ["Start", "Segment", "Hold", "Accelerate", "Cruise", "Turn", "Climb", "Descend",
           "Roll", "Pitch", "Waypoints", "ConingVibration", "ScullingVibration", "Vibration",
           "SEGMENT_TYPES"]

SEGMENT_TYPES = ("hold", "accelerate", "cruise", "turn", "climb", "descend", "roll", "pitch",
                 "waypoints", "coning", "sculling", "vibration")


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

