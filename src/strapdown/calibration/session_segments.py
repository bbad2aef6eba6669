"""Segments of a calibration session: the segments file (JSON, imucal or generic
form), :class:`Segment`, and the validation of the segments against the IMU data
(:func:`validate_segments`, with the static scatter limits from the data).

Segments file (JSON), two forms:

imucal form (``example_ferraris_session_list.json``)
    ``{"x_p": {"start": s, "end": e}, "x_a": ..., "y_p", "y_a", "z_p", "z_a",
    "x_rot", "y_rot", "z_rot"}`` -- six static positions and three full
    rotations. ``start`` is the first sample, ``end`` one past the last (a
    Python/pandas ``iloc`` slice; sample numbers are the rows of the IMU file).
    ``x_p`` is the position with the x axis pointing **up**, ``x_a`` with x
    **down** (``p`` / ``a``: positive / negative). Established from the example
    data: over ``x_p`` the mean ``acc_x`` is +10.3 m/s^2, over ``x_a`` -9.2
    m/s^2 (likewise for y and z), and an accelerometer at rest measures the
    specific force ``f = -g_vec``, so the axis pointing up reads about ``+g``.
    The rotations are full turns about the vertical with that axis up (the mean
    ``acc_x`` over ``x_rot`` is +10.3 m/s^2), sign free (the example turns
    are negative) unless the entry gives the signed turn ``"angle_deg"``
    (e.g. ``{"start": s, "end": e, "angle_deg": -360}``), as in the generic form.
generic form
    ``[{"name": "...", "kind": "static" | "rotation" | "rate", "start": s,
    "stop": e, ...}, ...]`` with optional ``"orientation"`` for statics
    (``"x_up"``, ``"-y"`` = y axis down ..., or the unit vector of the up
    direction in block axes; default: inferred from the mean specific force),
    ``"axis"`` (``"x" | "y" | "z"``) and ``"angle_deg"`` (signed, default ±360
    with the sign from the data) for rotations, ``"rate_deg_s"`` (scalar about
    ``"axis"``, or a 3-vector) for rate-table dwells. ``stop`` is exclusive.

Validation (:func:`validate_segments`): every error is an
:class:`~strapdown.errors.InputError` naming the segments file and the
segment -- ranges outside the IMU file, overlapping or too-short segments, a
static segment with motion (gyro or accelerometer scatter above a threshold),
a rotation that is not about one axis (off-axis integrated angle above a
threshold) or not a full turn.

The segments of an annotated imucal session CSV come from its ``part`` labels
instead (:func:`strapdown.calibration.session_input.read_session`).

References
----------
Thesis section 3.5; Ferraris et al. (1995), "Procedure for effortless in-field
calibration of three-axis rate gyros and accelerometers"; Titterton & Weston
(2004) ch. 8.
"""
from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from ..errors import InputError
from ..io.imu_csv import ImuData

__all__ = ["Segment", "read_segments", "validate_segments", "static_limits", "STATIC_GYRO_STD",
           "STATIC_ACCEL_STD", "STATIC_LIMIT_FACTOR", "OFF_AXIS_DEG", "TURN_RANGE_DEG",
           "MIN_SAMPLES"]

#: Smallest limit of the gyro scatter (1σ per axis) of a static segment [rad/s] (1 deg/s:
#: MEMS noise at 100 Hz is ~0.05 deg/s, a hand-held tilt or a turn is tens of deg/s); the
#: limit used comes from the data (:func:`static_limits`).
STATIC_GYRO_STD = math.radians(1.0)
#: Data-derived static limits are this many times the median scatter of the statics.
STATIC_LIMIT_FACTOR = 4.0
#: Largest accelerometer scatter (1σ per axis) of a static segment [m/s^2].
STATIC_ACCEL_STD = 0.3
#: Largest off-axis integrated angle of a rotation [deg] (bias-corrected when the bias is
#: known); MEMS misalignments of a few mrad give well below 1 deg.
OFF_AXIS_DEG = 15.0
#: Accepted range of the on-axis angle of a full turn [deg] (scale errors up to ~15 %).
TURN_RANGE_DEG = (300.0, 420.0)
#: Fewest samples of a segment.
MIN_SAMPLES = 20

_AXES = "xyz"
_IMUCAL_STATIC = {"x_p": (0, +1), "x_a": (0, -1), "y_p": (1, +1), "y_a": (1, -1),
                  "z_p": (2, +1), "z_a": (2, -1)}
_IMUCAL_ROT = {"x_rot": 0, "y_rot": 1, "z_rot": 2}
_KINDS = ("static", "rotation", "rate")


@dataclass
class Segment:
    """One segment: samples ``start .. stop-1`` of the IMU data.

    ``up`` (statics): unit vector of the up direction in block axes (the specific
    force is ``+g up``), None to infer. ``axis`` (rotations, rates): body axis index.
    ``angle`` (rotations): signed turn [rad] or None (±2π from the data). ``rate``
    (rate dwells): true table rate vector in block axes [rad/s].
    """

    name: str
    kind: str
    start: int
    stop: int
    up: NDArray | None = None
    axis: int | None = None
    angle: float | None = None
    rate: NDArray | None = None
    extra: dict = field(default_factory=dict)

    @property
    def n(self) -> int:
        return self.stop - self.start


def _seg_error(source: str | None, name: str, message: str) -> InputError:
    return InputError(f"segment '{name}': {message}", file=source)


def _int_field(source, name, entry, key) -> int:
    v = entry.get(key)
    if isinstance(v, bool) or not isinstance(v, (int, float)) or v != int(v):
        raise _seg_error(source, name, f"'{key}' must be an integer sample number, got {v!r}")
    return int(v)


def _parse_axis(source, name, v) -> int:
    if isinstance(v, str) and v.lower() in _AXES and len(v) == 1:
        return _AXES.index(v.lower())
    raise _seg_error(source, name, f"'axis' must be 'x', 'y' or 'z', got {v!r}")


def _parse_orientation(source, name, v) -> NDArray:
    """'x_up', 'x_down', '+x', '-y', 'x_p', 'z_a' or a 3-vector -> unit up vector."""
    if isinstance(v, str):
        s = v.strip().lower()
        sign, ax = None, None
        if len(s) == 2 and s[0] in "+-" and s[1] in _AXES:
            sign, ax = (1 if s[0] == "+" else -1), s[1]
        elif len(s) >= 3 and s[0] in _AXES and s[1] == "_":
            ax, rest = s[0], s[2:]
            sign = {"up": 1, "p": 1, "down": -1, "a": -1}.get(rest)
        if sign is None or ax is None:
            raise _seg_error(source, name, f"orientation {v!r} not understood; expected e.g. "
                             "'x_up', 'z_down', '+y', '-x' or a 3-vector (up in block axes)")
        e = np.zeros(3)
        e[_AXES.index(ax)] = sign
        return e
    if isinstance(v, (list, tuple)) and len(v) == 3 and all(
            isinstance(x, (int, float)) and not isinstance(x, bool) for x in v):
        e = np.asarray(v, dtype=float)
        nrm = np.linalg.norm(e)
        if nrm > 0:
            return e / nrm
    raise _seg_error(source, name, f"orientation {v!r}: expected 'x_up'... or a non-zero "
                     "3-vector")


def _angle_field(src: str, name: str, a) -> float:
    """``angle_deg`` of a rotation (its signed turn, i.e. the direction) [rad]."""
    if isinstance(a, bool) or not isinstance(a, (int, float)) or a == 0 or not math.isfinite(a):
        raise _seg_error(src, name, f"'angle_deg' must be a non-zero number (the signed turn, "
                         f"e.g. -360 for a clockwise turn seen from above the axis), got {a!r}")
    return math.radians(a)


def read_segments(path: str | os.PathLike) -> list[Segment]:
    """Read a segments JSON file (imucal or generic form, module notes).

    Raises
    ------
    InputError
        Unreadable / invalid JSON, unknown names or kinds, missing or non-integer
        ranges -- naming the file and the segment. Ranges against the data are
        checked by :func:`validate_segments`.
    """
    from ..config.files import read_text

    src = os.fspath(path)
    try:
        doc = json.loads(read_text(path, "a JSON segments file"))
    except json.JSONDecodeError as exc:
        raise InputError(f"not valid JSON: {exc.msg} (line {exc.lineno}, column {exc.colno})",
                         file=src) from None
    except RecursionError:
        raise InputError("not valid JSON: arrays or objects nested too deeply; expected "
                         "segments {\"x_p\": {\"start\": .., \"end\": ..}, ...}",
                         file=src) from None
    segs: list[Segment] = []
    if isinstance(doc, dict):
        for name, entry in doc.items():
            if not isinstance(entry, dict):
                raise _seg_error(src, name, "expected an object {\"start\": .., \"end\": ..}")
            unknown = set(entry) - {"start", "end", "stop", "angle_deg"}
            if unknown:
                raise _seg_error(src, name, f"unknown key '{sorted(unknown)[0]}'; expected "
                                 "'start' and 'end' (and 'angle_deg' for a rotation)")
            start = _int_field(src, name, entry, "start")
            stop = _int_field(src, name, entry, "end" if "end" in entry else "stop")
            if name in _IMUCAL_STATIC:
                ax, sign = _IMUCAL_STATIC[name]
                up = np.zeros(3)
                up[ax] = sign
                segs.append(Segment(name, "static", start, stop, up=up))
            elif name in _IMUCAL_ROT:
                seg = Segment(name, "rotation", start, stop, axis=_IMUCAL_ROT[name])
                if "angle_deg" in entry:
                    seg.angle = _angle_field(src, name, entry["angle_deg"])
                segs.append(seg)
            else:
                raise _seg_error(src, name, "unknown imucal segment name; expected x_p, x_a, "
                                 "y_p, y_a, z_p, z_a, x_rot, y_rot, z_rot (or use the generic "
                                 "list form with 'kind')")
    elif isinstance(doc, list):
        allowed = {"name", "kind", "start", "stop", "end", "orientation", "axis", "angle_deg",
                   "rate_deg_s"}
        for k, entry in enumerate(doc):
            if not isinstance(entry, dict):
                raise InputError(f"segment #{k + 1}: expected an object with name, kind, start,"
                                 " stop", file=src)
            name = str(entry.get("name", f"#{k + 1}"))
            unknown = set(entry) - allowed
            if unknown:
                raise _seg_error(src, name, f"unknown key '{sorted(unknown)[0]}'; expected "
                                 f"{', '.join(sorted(allowed - {'end'}))}")
            kind = entry.get("kind")
            if kind not in _KINDS:
                raise _seg_error(src, name, f"'kind' must be one of {', '.join(_KINDS)}, got "
                                 f"{kind!r}")
            start = _int_field(src, name, entry, "start")
            stop = _int_field(src, name, entry, "stop" if "stop" in entry else "end")
            seg = Segment(name, kind, start, stop)
            if "axis" in entry:
                seg.axis = _parse_axis(src, name, entry["axis"])
            if kind == "static" and "orientation" in entry:
                seg.up = _parse_orientation(src, name, entry["orientation"])
            if kind == "rotation" and "angle_deg" in entry:
                seg.angle = _angle_field(src, name, entry["angle_deg"])
            if kind == "rate":
                r = entry.get("rate_deg_s")
                if isinstance(r, (int, float)) and not isinstance(r, bool):
                    if seg.axis is None:
                        raise _seg_error(src, name, "a scalar 'rate_deg_s' needs 'axis'")
                    seg.rate = np.zeros(3)
                    seg.rate[seg.axis] = math.radians(r)
                elif isinstance(r, list) and len(r) == 3 and all(
                        isinstance(x, (int, float)) for x in r):
                    seg.rate = np.radians(np.asarray(r, dtype=float))
                else:
                    raise _seg_error(src, name, "a rate segment needs 'rate_deg_s' (a number "
                                     f"with 'axis', or a 3-vector), got {r!r}")
            segs.append(seg)
    else:
        raise InputError("expected a JSON object (imucal form) or a list of segments",
                         file=src)
    if not segs:
        raise InputError("no segments", file=src)
    names = [s.name for s in segs]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise _seg_error(src, dup[0], "name used twice")
    for s in segs:
        s.extra["source"] = src
    return segs


def static_limits(segments: list[Segment], imu: ImuData) -> tuple[float, float]:
    """Scatter limits of a static segment from the data: :data:`STATIC_LIMIT_FACTOR` times
    the median over the static segments of their largest per-axis scatter, never below
    :data:`STATIC_GYRO_STD` / :data:`STATIC_ACCEL_STD` (a hand-held pose shows 0.9-1.4
    deg/s of tremor where a bench pose shows 0.05; a pose that is really a turn or a
    tilt still stands out by an order of magnitude)."""
    statics = [s for s in segments if s.kind == "static" and 0 <= s.start < s.stop <= len(imu)]
    if not statics:
        return STATIC_GYRO_STD, STATIC_ACCEL_STD
    gs = np.median([imu.gyro[s.start:s.stop].std(axis=0).max() for s in statics])
    as_ = np.median([imu.accel[s.start:s.stop].std(axis=0).max() for s in statics])
    return (max(STATIC_GYRO_STD, STATIC_LIMIT_FACTOR * float(gs)),
            max(STATIC_ACCEL_STD, STATIC_LIMIT_FACTOR * float(as_)))


def validate_segments(segments: list[Segment], imu: ImuData, *, source: str | None = None,
                      min_samples: int = MIN_SAMPLES, static_gyro_std: float | None = None,
                      static_accel_std: float | None = None,
                      off_axis_deg: float = OFF_AXIS_DEG,
                      bias: NDArray | None = None) -> None:
    """Check the segments against the data; raise :class:`InputError` naming the segment.

    Checks, in order: each range inside ``0 .. len(imu)`` with ``start < stop``;
    at least ``min_samples`` samples; no two segments overlapping; statics at
    rest (per-axis scatter of the rates below ``static_gyro_std`` [rad/s] and of
    the specific force below ``static_accel_std`` [m/s^2] -- scatter, not mean,
    since the mean rate is the unknown bias; None: :func:`static_limits` from the
    data); rotations about one axis (the
    integrated angle about the other two axes, after removing ``bias`` -- by
    default the mean of the static segments -- below ``off_axis_deg``, and the
    on-axis angle a full turn, within :data:`TURN_RANGE_DEG`).
    """
    if source is None and segments:
        source = segments[0].extra.get("source")
    n = len(imu)
    for s in segments:
        if not (0 <= s.start < s.stop <= n):
            raise _seg_error(source, s.name, f"sample range {s.start}..{s.stop} (stop "
                             f"exclusive) is outside the IMU data (samples 0..{n}, file "
                             f"{imu.source}) or empty")
        if s.n < min_samples:
            raise _seg_error(source, s.name, f"too short: {s.n} samples ({s.start}..{s.stop}); "
                             f"expected at least {min_samples}")
    order = sorted(segments, key=lambda s: s.start)
    for a, b in zip(order, order[1:]):
        if b.start < a.stop:
            raise _seg_error(source, b.name, f"overlaps segment '{a.name}' (samples "
                             f"{b.start}..{b.stop} and {a.start}..{a.stop})")
    if imu.kind != "rates":
        raise InputError("calibration needs rate data (gyro_x.. accel_x..), got increments",
                         file=imu.source)
    statics = [s for s in segments if s.kind == "static"]
    if statics:
        fmag = float(np.median([np.linalg.norm(imu.accel[s.start:s.stop].mean(axis=0))
                                for s in statics]))
        if not 0.5 * 9.81 < fmag < 2 * 9.81:
            raise InputError(f"the static positions read |f| = {fmag:.4g} (median), not ~9.81 "
                             "m/s^2: wrong accelerometer unit? declare it with --accel-unit "
                             "(g, m/s^2, or raw counts as counts:N/g, e.g. counts:16384/g)",
                             file=imu.source)
    lim_g, lim_a = static_limits(segments, imu)
    lim_g = lim_g if static_gyro_std is None else static_gyro_std
    lim_a = lim_a if static_accel_std is None else static_accel_std
    for s in statics:
        g = imu.gyro[s.start:s.stop]
        a = imu.accel[s.start:s.stop]
        gs, as_ = g.std(axis=0), a.std(axis=0)
        if np.any(gs > lim_g) or np.any(as_ > lim_a):
            turn = np.degrees(np.abs(g.sum(axis=0) * _interval(imu))).max()
            raise _seg_error(source, s.name, "static segment with motion: rate scatter "
                             f"{np.degrees(gs).round(3).tolist()} deg/s (limit "
                             f"{math.degrees(lim_g):.3g}), specific-force scatter "
                             f"{as_.round(3).tolist()} m/s^2 (limit {lim_a:.3g}); it turns "
                             f"by {turn:.3g} deg -- wrong segment bounds, or a hand-held "
                             "pose (set --static-gyro-limit / --static-accel-limit)")
    _check_static_rates(statics, imu, lim_g, source)
    if bias is None:
        bias = (np.mean([imu.gyro[s.start:s.stop].mean(axis=0) for s in statics], axis=0)
                if statics else np.zeros(3))
    dt = _interval(imu)
    for s in segments:
        if s.kind != "rotation":
            continue
        ang = np.degrees((imu.gyro[s.start:s.stop] - bias).sum(axis=0) * dt)
        ax = int(np.argmax(np.abs(ang))) if s.axis is None else s.axis
        off = np.delete(np.abs(ang), ax)
        if off.max() > off_axis_deg:
            raise _seg_error(source, s.name, f"rotation not about one axis: integrated angles "
                             f"{ang.round(1).tolist()} deg; off-axis {off.max():.1f} deg > "
                             f"{off_axis_deg:g} deg about the {_AXES[ax]} axis")
        expected = 360.0 if s.angle is None else abs(math.degrees(s.angle))
        lo, hi = (TURN_RANGE_DEG[0] * expected / 360, TURN_RANGE_DEG[1] * expected / 360)
        if not lo <= abs(ang[ax]) <= hi:
            hint = ""
            if abs(ang[ax]) > 0 and dt > 0:
                hint = (f"; if the sampling rate {1 / dt:.6g} Hz is wrong (--rate), "
                        f"{abs(ang[ax]) / expected / dt:.4g} Hz would make it {expected:g} deg")
            raise _seg_error(source, s.name, f"rotation about {_AXES[ax]} integrates to "
                             f"{ang[ax]:.1f} deg; expected a full turn of ±{expected:g} deg "
                             f"(accepted {lo:g}..{hi:g}){hint}")
        if s.angle is not None and np.sign(ang[ax]) != np.sign(s.angle):
            raise _seg_error(source, s.name, f"rotation about {_AXES[ax]} integrates to "
                             f"{ang[ax]:.1f} deg, but the segment says angle_deg = "
                             f"{math.degrees(s.angle):g}: the turn direction (or the sign of "
                             "the gyro axis) is the other way")
        s.extra["integrated_deg"] = ang


def _check_static_rates(statics: list[Segment], imu: ImuData, limit: float,
                        source: str | None) -> None:
    """Raise on a static segment that is really a turn at a constant rate.

    A constant rate has no scatter, so the scatter test passes such a segment; its
    mean rate, however, is the bias plus the turn rate, where every true static reads
    the bias ``b`` (plus the Earth rate, < 15 deg/h, and the g-sensitivity, ~0.1 deg/s/g
    for a MEMS): the mean rates ``m_i`` of the statics agree within ``limit``. With
    three statics or more, the one farthest from the component-wise median ``m_med``
    fails when ``max_axis |m_i - m_med| > limit`` -- named here instead of spoiling the
    bias removed from the rotations that follow (where it showed as an off-axis turn
    of the next rotation segment).
    """
    if len(statics) < 3:
        return
    means = np.array([imu.gyro[s.start:s.stop].mean(axis=0) for s in statics])
    ref = np.median(means, axis=0)
    dev = np.abs(means - ref).max(axis=1)
    worst = int(np.argmax(dev))
    if dev[worst] <= limit:
        return
    s = statics[worst]
    dt = _interval(imu)
    turn = np.degrees((means[worst] - ref) * s.n * dt)
    ax = int(np.argmax(np.abs(turn)))
    raise _seg_error(source, s.name, "static segment turns at a constant rate: mean rate "
                     f"{np.degrees(means[worst]).round(3).tolist()} deg/s, "
                     f"{math.degrees(float(dev[worst])):.3g} deg/s from the median of the "
                     f"statics {np.degrees(ref).round(3).tolist()} deg/s (the gyro bias; "
                     f"limit {math.degrees(limit):.3g} deg/s); it turns by {float(turn[ax]):.3g} deg "
                     f"about {_AXES[ax]} in {s.n * dt:.3g} s -- wrong segment bounds, or a "
                     "rate-table dwell (kind 'rate')")


def _interval(imu: ImuData) -> float:
    return float(np.median(np.diff(imu.t)))

