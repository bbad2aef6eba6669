"""Calibration sessions: IMU data, a segments file, and the six-position + rotations run.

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

The imucal session CSV (:func:`read_session`), two forms, both read through
:mod:`strapdown.io._csv` (line-numbered errors), rates converted to rad/s:

continuous recording (``example_ferraris_session.csv``)
    ``n_samples`` (or ``samples``), ``gyr_x, gyr_y, gyr_z`` [deg/s], ``acc_x,
    acc_y, acc_z`` [m/s^2]; ``t = n_samples / rate``; the segments come from a
    separate JSON file.
annotated session (imucal's ``ferraris_regions_from_df`` input, its
``example_data/annotated_session.csv``)
    an extra ``part`` column naming the segment of each row (``x_p, x_a, y_p,
    y_a, z_p, z_a, x_rot, y_rot, z_rot``; also ``x_up``, ``-z`` ... for statics,
    ``x_rot`` / ``rot_x`` for turns), rows grouped by part (imucal writes the
    groups in alphabetical order, so the sample counter drops from one group to
    the next) and usually raw counts. The segments are taken from the labels:
    each label must form one block of consecutive rows. With a sample counter
    whose blocks do not overlap, the blocks are put back in recording order and
    ``t = counter / rate``; a counter that restarts in every part (overlapping
    blocks) keeps the file order and ``t = row / rate``. Within a block the
    counter must step by one (no dropped samples).

The sampling rate is not in the file: ``rate`` (``--rate``) is required where the
time stamps are written out (``calibrate apply``); for a calibration it defaults to
102.4 Hz (the imucal example) and is reported as assumed. Units are declared with
``accel_unit`` / ``gyro_unit`` (``--accel-unit``, ``--gyro-unit``:
:func:`parse_declared_unit`; default m/s^2 and deg/s). Generic IMU files are read
with :func:`strapdown.io.load.load_imu`.

:func:`calibrate_session` runs the accelerometer six-position calibration
(:func:`strapdown.calibration.accel.calibrate_accel`), then the gyro bias and
g-sensitivity from the statics and ``K`` from the rotations
(:mod:`strapdown.calibration.gyro`).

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
import re
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import InputError, OptionError
from ..io._csv import CsvTable, _check_min_rows, check_increasing
from ..io.imu_csv import ImuData
from .gyro import (calibrate_gyro_rate_table, calibrate_gyro_rotations,
                   gyro_bias_g_sensitivity)
from .model import ImuCalibration

__all__ = ["Segment", "read_segments", "validate_segments", "read_session_imu",
           "read_session", "read_calibration_input", "parse_declared_unit", "counts_to_unit",
           "is_imucal_file", "ACCEL_METHODS", "EARTH_RATE",
           "read_calibration_imu", "calibrate_session", "static_means", "IMUCAL_COLUMNS",
           "IMUCAL_RATE", "STATIC_GYRO_STD", "STATIC_ACCEL_STD", "STATIC_LIMIT_FACTOR", "static_limits", "OFF_AXIS_DEG", "MIN_SAMPLES"]

IMUCAL_COLUMNS = ("n_samples", "gyr_x", "gyr_y", "gyr_z", "acc_x", "acc_y", "acc_z")
#: Sampling rate of the imucal example session [Hz].
IMUCAL_RATE = 102.4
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
#: Accelerometer methods of the session (:func:`strapdown.calibration.accel.calibrate_accel`).
ACCEL_METHODS = ("pairs", "lsq", "norm")
#: Earth rotation rate [rad/s] (WGS-84).
EARTH_RATE = 7.292115e-5
#: Largest angle [deg] between a static pose's labelled up direction and the measured one
#: before the pose is rejected as mislabelled (hand-held poses are a few deg off the axes;
#: a wrong label is 90 or 180 deg off).
LABEL_TOL_DEG = 30.0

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
    from ..config import read_text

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


def parse_declared_unit(text: str, quantity: str, option: str | None = None) -> float:
    """Factor to SI of a declared unit of rates: :func:`strapdown.io.units.parse_unit`'s
    ``[factor] unit`` (``g``, ``m/s^2``, ``deg/s``, ``rad/s``, ``1/131 deg/s``) or raw
    counts ``counts:N/unit`` (``counts:16384/g``, ``counts:131/(deg/s)``): N counts per
    unit, i.e. ``1/N unit``."""
    from ..io.units import parse_unit
    return parse_unit(counts_to_unit(text, option or f"--{quantity}-unit"), quantity,
                      "rates", option=option)


_COUNTS = re.compile(r"^\s*counts?\s*:\s*([0-9.eE+-]+)\s*/\s*(.+?)\s*$", re.IGNORECASE)


def counts_to_unit(text: str, option: str) -> str:
    """``counts:N/unit`` -> ``1/N unit`` (the :func:`~strapdown.io.units.parse_unit` form);
    anything else unchanged."""
    if not text.strip().lower().startswith("count"):
        return text
    m = _COUNTS.match(text)
    if not m:
        raise OptionError(f"'{text}': expected counts:N/unit, e.g. counts:16384/g or "
                          "counts:131/(deg/s)", option)
    try:
        n = float(m.group(1))
    except ValueError:
        n = math.nan
    if not (math.isfinite(n) and n > 0):
        raise OptionError(f"'{text}': the number of counts per unit must be a positive "
                          f"number, got {m.group(1)!r}", option)
    unit = m.group(2)
    if unit.startswith("(") and unit.endswith(")"):
        unit = unit[1:-1]
    return f"1/{n!r} {unit.strip()}"


_COUNTERS = ("n_samples", "samples")
_SENSOR_COLUMNS = IMUCAL_COLUMNS[1:]


def _part_segment(table: CsvTable, row: int, label: str) -> Segment:
    """Kind, up vector / axis of a ``part`` label (imucal names, x_up / -z, x_rot)."""
    name = label.strip()
    low = name.lower()
    if low in _IMUCAL_STATIC:
        ax, sign = _IMUCAL_STATIC[low]
        up = np.zeros(3)
        up[ax] = sign
        return Segment(name, "static", 0, 0, up=up)
    if low in _IMUCAL_ROT:
        return Segment(name, "rotation", 0, 0, axis=_IMUCAL_ROT[low])
    if len(low) == 5 and low.startswith("rot_") and low[4] in _AXES:
        return Segment(name, "rotation", 0, 0, axis=_AXES.index(low[4]))
    try:
        up = _parse_orientation(None, name, name)
    except InputError:
        raise table.error(f"part label {label!r} not understood; expected x_p, x_a, y_p, y_a, "
                          "z_p, z_a, x_rot, y_rot, z_rot (or x_up, -z, rot_x ...)",
                          row=row, column="part") from None
    return Segment(name, "static", 0, 0, up=up)


def read_session(path: str | os.PathLike, rate: float | None = None, *,
                 accel_unit: str | None = None, gyro_unit: str | None = None,
                 require_rate: bool = False) -> tuple[ImuData, list[Segment] | None]:
    """Read an imucal session CSV, either form (module notes).

    Returns the data (rad/s, m/s^2) and, for the annotated form (``part`` column),
    the segments taken from the labels (None for the continuous form).
    ``rate`` [Hz]: None is an error naming ``--rate`` if ``require_rate``, else
    102.4 Hz (``imu.extra``-free: the caller reports the assumption).
    """
    src = os.fspath(path)
    if rate is None:
        if require_rate:
            raise InputError("no time column (the imucal session format has sample numbers "
                             "only): give the sampling rate with --rate HZ", file=src)
        rate = IMUCAL_RATE
    if not rate or rate <= 0 or not math.isfinite(rate):
        raise OptionError(f"sampling rate must be positive, got {rate!r} ({src})", "--rate")
    table = CsvTable.open(path, ",".join(IMUCAL_COLUMNS))
    has_part = "part" in table.names
    counter = next((c for c in _COUNTERS if c in table.names), None)
    if has_part:
        table.require(_SENSOR_COLUMNS, what="part, samples, " + ", ".join(_SENSOR_COLUMNS))
    else:
        table.require((counter or "n_samples",) + _SENSOR_COLUMNS,
                      what=", ".join(IMUCAL_COLUMNS))
    _check_min_rows(table, 2, "an IMU file needs at least 2 samples")
    numeric = ([counter] if counter else []) + list(_SENSOR_COLUMNS)
    d = table.read(numeric, ["part"] if has_part else [])
    gscale = math.pi / 180 if gyro_unit is None else parse_declared_unit(gyro_unit, "gyro")
    ascale = 1.0 if accel_unit is None else parse_declared_unit(accel_unit, "accel")
    gyro = np.column_stack([d[c] for c in _SENSOR_COLUMNS[:3]]) * gscale
    accel = np.column_stack([d[c] for c in _SENSOR_COLUMNS[3:]]) * ascale
    if not has_part:
        ns = d[counter]
        check_increasing(ns, table, counter)
        bad = np.flatnonzero(np.diff(ns) != 1)
        if bad.size:
            k = int(bad[0])
            raise table.error(f"{counter} jumps from {ns[k]:g} to {ns[k + 1]:g}: dropped "
                              "samples; expected consecutive sample numbers", row=k + 1,
                              column=counter)
        return ImuData(t=ns / float(rate), kind="rates", gyro=gyro, accel=accel,
                       source=src), None
    labels = np.array([str(x).strip() if x == x else "" for x in d["part"]], dtype=object)
    empty = np.flatnonzero(labels == "")
    if empty.size:
        raise table.error("empty part label; every row of an annotated session names its "
                          "part (x_p, ..., z_rot)", row=int(empty[0]), column="part")
    cut = np.flatnonzero(labels[1:] != labels[:-1]) + 1
    starts = np.r_[0, cut]
    stops = np.r_[cut, len(labels)]
    seen: dict[str, int] = {}
    blocks = []
    for a, b in zip(starts, stops):
        lab = labels[a]
        if lab in seen:
            p0 = seen[lab]
            raise table.error(f"part '{lab}' appears in two separate blocks (lines "
                              f"{table.line(starts[p0])}-{table.line(stops[p0] - 1)} and "
                              f"{table.line(a)}-...): the rows of a part must be consecutive",
                              row=int(a), column="part")
        seen[lab] = len(blocks)
        seg = _part_segment(table, int(a), lab)
        if counter:
            c = d[counter][a:b]
            step = np.flatnonzero(np.diff(c) != 1)
            if step.size:
                k = int(a + step[0])
                raise table.error(f"{counter} jumps from {d[counter][k]:g} to "
                                  f"{d[counter][k + 1]:g} within part '{lab}': dropped or "
                                  "unordered samples; expected consecutive sample numbers",
                                  row=k + 1, column=counter)
        blocks.append((int(a), int(b), seg))
    order = list(range(len(blocks)))
    chrono = False
    if counter:
        rng = sorted((d[counter][a], d[counter][b - 1], i) for i, (a, b, _) in enumerate(blocks))
        if all(r1[0] > r0[1] for r0, r1 in zip(rng, rng[1:])):
            order = [i for _, _, i in rng]
            chrono = True
    rows = np.concatenate([np.arange(blocks[i][0], blocks[i][1]) for i in order])
    segs, pos = [], 0
    for i in order:
        a, b, seg = blocks[i]
        seg.start, seg.stop = pos, pos + (b - a)
        seg.extra.update(source=src, lines=(table.line(a), table.line(b - 1)))
        pos += b - a
        segs.append(seg)
    t = (d[counter][rows] if chrono else np.arange(len(rows), dtype=float)) / float(rate)
    return ImuData(t=t, kind="rates", gyro=gyro[rows], accel=accel[rows], source=src), segs


def read_session_imu(path: str | os.PathLike, rate: float | None = IMUCAL_RATE) -> ImuData:
    """Read an imucal session CSV (``n_samples, gyr_* [deg/s], acc_* [m/s^2]``, or the
    annotated form with ``part``: :func:`read_session`).

    ``t = n_samples / rate`` (``rate`` [Hz], default 102.4); the sample numbers
    must increase by one (no dropped samples). Rates converted to rad/s.
    """
    return read_session(path, rate)[0]


def is_imucal_file(path: str | os.PathLike) -> bool:
    """The file's header has imucal's ``gyr_*`` and ``acc_*`` columns."""
    return all(c in _sniff_header(path) for c in _SENSOR_COLUMNS)


def read_calibration_input(path: str | os.PathLike, rate: float | None = None,
                           imu_axes: str = "FRD", *, accel_unit: str | None = None,
                           gyro_unit: str | None = None, require_rate: bool = False
                           ) -> tuple[ImuData, list[Segment] | None, dict[str, Any]]:
    """The IMU data of a calibration, the segments of an annotated imucal session (else
    None) and notes: ``format``, ``rate_hz`` and ``rate_source`` (given / assumed /
    the file's time column)."""
    if is_imucal_file(path):
        if imu_axes.upper() != "FRD":
            raise InputError("--imu-axes is not supported for the imucal session format "
                             "(calibration is done in the sensor axes)", file=os.fspath(path))
        imu, segs = read_session(path, rate, accel_unit=accel_unit, gyro_unit=gyro_unit,
                                 require_rate=require_rate)
        notes = {"format": "imucal annotated session (part column)" if segs is not None
                 else "imucal session CSV",
                 "rate_hz": IMUCAL_RATE if rate is None else float(rate),
                 "rate_source": "--rate" if rate is not None else
                 "assumed (imucal example rate; the file has no time column: set --rate)"}
        return imu, segs, notes
    from strapdown.io.load import ImuOptions, load_imu
    opts = ImuOptions(axes=imu_axes,
                      gyro_unit=None if gyro_unit is None else counts_to_unit(gyro_unit,
                                                                            "--gyro-unit"),
                      accel_unit=None if accel_unit is None else counts_to_unit(
                          accel_unit, "--accel-unit"))
    imu = load_imu(path, opts)
    dt = float(np.median(np.diff(imu.t))) if len(imu) > 1 else math.nan
    return imu, None, {"format": "IMU file", "rate_hz": 1.0 / dt if dt > 0 else math.nan,
                       "rate_source": "time column of the file"}


def read_calibration_imu(path: str | os.PathLike, rate: float | None = None,
                         imu_axes: str = "FRD", *, accel_unit: str | None = None,
                         gyro_unit: str | None = None, require_rate: bool = False) -> ImuData:
    """An IMU file for calibration: the imucal session CSV (detected by its columns;
    ``rate`` default 102.4 Hz unless ``require_rate``) or an IMU record of any format
    :func:`strapdown.io.load.load_imu` reads."""
    return read_calibration_input(path, rate, imu_axes, accel_unit=accel_unit,
                                  gyro_unit=gyro_unit, require_rate=require_rate)[0]


def _sniff_header(path: str | os.PathLike) -> list[str]:
    """Column names of the first non-comment, non-blank line (cheap: no full read; the
    real reader reports any problem with the file)."""
    try:
        with open(path, encoding="utf-8", errors="replace") as fh:
            for line in fh:
                text = line.strip().lstrip("\ufeff")
                if text and not text.startswith("#"):
                    return [c.strip().strip('"') for c in text.split(",")]
    except OSError:
        pass
    return []


def static_means(imu: ImuData, segments: list[Segment]) -> dict[str, NDArray]:
    """Per static segment: mean gyro and accel, their standard errors (white-noise
    assumption: scatter / sqrt(n)), the gyro scatter and the up vector (given or
    inferred from the mean specific force: the axis with the largest |f|, its sign)."""
    st = [s for s in segments if s.kind == "static"]
    g = np.array([imu.gyro[s.start:s.stop].mean(axis=0) for s in st])
    a = np.array([imu.accel[s.start:s.stop].mean(axis=0) for s in st])
    gsd = np.array([imu.gyro[s.start:s.stop].std(axis=0, ddof=1) for s in st])
    asd = np.array([imu.accel[s.start:s.stop].std(axis=0, ddof=1) for s in st])
    n = np.array([s.n for s in st], dtype=float)[:, None]
    up = []
    for s, am in zip(st, a):
        if s.up is not None:
            up.append(s.up)
        else:
            e = np.zeros(3)
            k = int(np.argmax(np.abs(am)))
            e[k] = np.sign(am[k])
            up.append(e)
    return {"names": [s.name for s in st], "gyro": g, "accel": a, "gyro_se": gsd / np.sqrt(n),
            "accel_se": asd / np.sqrt(n), "gyro_std": gsd, "up": np.array(up), "n": n[:, 0]}


def _inflate(cov: NDArray, factor) -> NDArray:
    """Scale the covariance of sensor ``i``'s parameters (row ``i`` of ``K`` and ``G``,
    ``b_i``) by ``max(1, factor_i)^2``."""
    if factor is None:
        return cov
    f = np.maximum(1.0, np.nan_to_num(np.broadcast_to(np.asarray(factor, float), (3,)),
                                      nan=1.0))
    scale = np.r_[np.repeat(f, 3), f, np.repeat(f, 3)][:cov.shape[0]]
    return cov * np.outer(scale, scale)


def calibrate_session(data: ImuData, segments: list[Segment], lat: float | None = None,
                      alt: float = 0.0, *, g_sensitivity: bool = True,
                      source: str | None = None, method: str = "lsq",
                      gyro: bool = True, static_gyro_std: float | None = None,
                      static_accel_std: float | None = None) -> ImuCalibration:
    r"""Calibrate accelerometers and gyros from a session (six statics + rotations, or
    statics + rate dwells).

    1. Accelerometers: the static means ``\bar f_k`` against ``g up_k`` (axis up
       reads ``+g``), ``g`` the normal gravity at ``lat``, ``alt``
       (:func:`strapdown.calibration.accel.local_gravity`) or, for an unknown
       site (``lat=None``), 9.81 m/s^2 -- the normal gravity is 9.780 (equator)
       ... 9.832 (poles), so the scale factors are then uncertain by ±0.3 %.
    2. Gyros, statics: ``b`` (and ``G``) with ``K = I``
       (:func:`~strapdown.calibration.gyro.gyro_bias_g_sensitivity`). With the
       site latitude ``lat`` the vertical Earth rate ``Omega sin(lat)`` along the
       measured up direction of each pose is removed first (the horizontal part
       ``Omega cos(lat)`` needs the heading and stays in: at most 15 deg/h).
       Without the removal the vertical part, proportional to ``f``, goes into
       the diagonal of ``G`` (``Omega sin(lat) / g``, ~5e-6 (rad/s)/(m/s^2) at
       45 deg). It matters for gyros whose bias is known to ~10 deg/h or better
       (tactical and navigation grade: FOG, RLG, high-end MEMS); for consumer
       MEMS (biases and noise of 0.01-1 deg/s = 36-3600 deg/h) it is below the
       noise. Without ``lat`` it is neglected.
    3. Gyros, ``K``: from the three rotations
       (:func:`~strapdown.calibration.gyro.calibrate_gyro_rotations`, noise density
       from the static scatter ``N_i = std_i sqrt(Δt)``), or from rate dwells by
       least squares (:func:`~strapdown.calibration.gyro.calibrate_gyro_rate_table`)
       followed by the static stage with that ``K``.

    ``method``: the accelerometer method (:data:`ACCEL_METHODS`; ``"norm"`` ignores
    the orientation labels and needs >= 9 poses). Before the fit, a static pose whose
    labelled up direction is more than :data:`LABEL_TOL_DEG` from the measured one is
    rejected (wrong label); the fit's own outliers are rejected too. Both are listed
    in ``info["rejected_poses"]`` (index among the statics, name, reason).
    ``gyro=False``: accelerometers only (no rotation or rate segments needed; the
    result's ``gyro`` is None). ``static_gyro_std`` [rad/s], ``static_accel_std``
    [m/s^2]: the scatter limits of a static segment (None: from the data,
    :func:`static_limits`).

    Returns
    -------
    ImuCalibration
        ``accel`` and ``gyro`` calibrations, ``info`` with the method, gravity,
        segments, ``rejected_poses`` and the Earth-rate treatment.
    """
    from .accel import calibrate_accel, local_gravity
    if method not in ACCEL_METHODS:
        raise OptionError(f"accelerometer method must be one of {', '.join(ACCEL_METHODS)}, "
                          f"got {method!r}", "--method")
    limits = {"static_gyro_std": static_gyro_std, "static_accel_std": static_accel_std}
    validate_segments(segments if gyro else [s for s in segments if s.kind == "static"],
                      data, source=source, **limits)
    stat = static_means(data, segments)
    if len(stat["names"]) < 6:
        raise InputError(f"need at least 6 static positions, got {len(stat['names'])} "
                         f"({', '.join(stat['names']) or 'none'})", file=source)
    if lat is None:
        g = 9.81
    else:
        g = float(local_gravity(lat, alt))
    statics = [s for s in segments if s.kind == "static"]
    rejected: list[dict[str, Any]] = []
    keep = np.ones(len(statics), dtype=bool)
    if method != "norm":
        for k, (s, am) in enumerate(zip(statics, stat["accel"])):
            if s.up is None:
                continue
            ang = math.degrees(math.acos(np.clip(s.up @ am / np.linalg.norm(am), -1, 1)))
            if ang > LABEL_TOL_DEG:
                e = np.zeros(3)
                j = int(np.argmax(np.abs(am)))
                e[j] = np.sign(am[j])
                rejected.append({"index": k, "name": s.name, "reason":
                                 f"orientation label says up = {_up_text(s.up)}, the data say "
                                 f"{_up_text(e)} ({ang:.0f} deg apart > {LABEL_TOL_DEG:g}): "
                                 "wrong label"})
                keep[k] = False
    idx = np.flatnonzero(keep)
    f_true = None if method == "norm" else g * stat["up"][idx]
    if method == "norm" and len(idx) < 9:
        raise InputError(f"method 'norm' (orientation-free, 9 parameters) needs at least 9 "
                         f"static poses, this session has {len(idx)}: use --method pairs or "
                         "lsq", file=source)
    # sigma: the white-noise standard error of each mean (scatter / sqrt(n)), then the
    # covariance inflated per sensor by the misfit (Birge ratio sigma_hat > 1). Neither alone
    # is right: six positions leave 2 degrees of freedom per sensor, so a residual-only sigma
    # is often several times too small; the white-noise sigma is far too optimistic for
    # hand-held positions (the example session fits 25-60x worse: positions a few mrad off
    # the axes, bias wander)
    try:
        acc = calibrate_accel(stat["accel"][idx], f_true, g, sigma=stat["accel_se"][idx],
                              method="lsq" if method == "norm" else method)
    except InputError as exc:
        if not rejected:
            raise
        raise InputError(f"{exc.message}; rejected poses: " + "; ".join(
            f"{r['name']}: {r['reason']}" for r in rejected), file=source) from None
    for k in acc.info.get("outliers", []):
        rejected.append({"index": int(idx[k]), "name": statics[idx[k]].name, "reason":
                         f"normalized residual {acc.info['normalized_residuals'][k]:.1f} > "
                         f"{acc.info['threshold']:.3g} (wrong orientation, or motion during "
                         "the static interval)"})
    rejected.sort(key=lambda r: r["index"])
    acc.covariance = _inflate(acc.covariance, acc.info.get("sigma_hat"))
    info: dict[str, Any] = {"gravity_m_s2": g,
                            "gravity_source": "normal gravity at lat" if lat is not None
                            else "9.81 m/s^2 (site latitude unknown)",
                            "accel_method": acc.info["method"],
                            "rejected_poses": rejected,
                            "segments": ", ".join(s.name for s in segments)}
    if data.source:
        info["imu"] = data.source
    if not gyro:
        info["method"] = f"{len(idx)}-position accelerometer calibration ({method})"
        return ImuCalibration(gyro=None, accel=acc, info=info)
    # the g-sensitive term acts on the true specific force: the calibrated accelerometers
    f_corr = acc.correct(stat["accel"])
    dt = _interval(data)
    w_static = stat["gyro"]
    if lat is not None:
        # vertical Earth rate along each pose's measured up direction (module notes)
        up_meas = f_corr / np.linalg.norm(f_corr, axis=1, keepdims=True)
        w_up = EARTH_RATE * math.sin(math.radians(lat))
        w_static = w_static - w_up * up_meas
        info["earth_rate"] = (f"vertical component {math.degrees(w_up) * 3600:.2f} deg/h "
                              "removed from the static "
                              f"poses (lat {lat:g} deg); horizontal part (heading unknown) "
                              "neglected")
    else:
        info["earth_rate"] = "neglected (no --lat)"
    stage2 = gyro_bias_g_sensitivity(w_static, f_corr, None, None, sigma=stat["gyro_se"],
                                     g_sensitivity=g_sensitivity)
    # the white-noise sigma ignores bias instability: inflate by the residual misfit
    # (Birge ratio sigma0 > 1) so that the covariance is not optimistic
    stage2.covariance = _inflate(stage2.covariance, stage2.info["sigma0"])
    # white rate noise density from the static scatter (pooled over the positions)
    N = np.sqrt(np.mean(stat["gyro_std"] ** 2, axis=0) * dt)
    stage2.info["noise_density"] = N
    rots = [s for s in segments if s.kind == "rotation"]
    rates = [s for s in segments if s.kind == "rate"]
    if rots:
        if len(rots) != 3:
            raise InputError(f"need three rotations (about x, y and z), got {len(rots)}",
                             file=source)
        # re-check the turns with the static bias, then find each axis
        validate_segments(segments, data, source=source, bias=stage2.bias, **limits)
        axes = [s.axis if s.axis is not None
                else int(np.argmax(np.abs(s.extra["integrated_deg"]))) for s in rots]
        if sorted(axes) != [0, 1, 2]:
            raise InputError("the three rotations must be about x, y and z; got "
                             + ", ".join(f"{s.name} about {_AXES[a]}" for s, a in zip(rots, axes)),
                             file=source)
        f_rot = np.array([acc.correct(data.accel[s.start:s.stop]).mean(axis=0) for s in rots])
        angles = None if all(s.angle is None for s in rots) else np.array(
            [s.angle if s.angle is not None
             else np.sign(s.extra["integrated_deg"][a]) * 2 * np.pi
             for s, a in zip(rots, axes)])
        gyro = calibrate_gyro_rotations([data.gyro[s.start:s.stop] for s in rots], dt, stage2,
                                        axes=axes, angles=angles, f_rotation=f_rot)
        gyro.info["rotations"] = [s.name for s in rots]
    elif rates:
        w_mean = np.array([data.gyro[s.start:s.stop].mean(axis=0) for s in rates])
        se = np.array([data.gyro[s.start:s.stop].std(axis=0, ddof=1) / math.sqrt(s.n)
                       for s in rates])
        stage1 = calibrate_gyro_rate_table(w_mean, np.array([s.rate for s in rates]),
                                           sigma=se)
        gyro = gyro_bias_g_sensitivity(w_static, f_corr, None, stage1.matrix,
                                       sigma=stat["gyro_se"], g_sensitivity=g_sensitivity,
                                       k_covariance=stage1.covariance[:9, :9])
        gyro.info["stage1"] = {k: stage1.info[k] for k in ("method", "outliers",
                                                            "residual_rms")}
    else:
        raise InputError("no rotation or rate segments: the gyro scale factors cannot be "
                         "determined", file=source)
    info["method"] = (f"{len(idx)}-position accelerometer ({method}) + "
                      + ("rotation" if rots else "rate-table") + " gyro calibration")
    return ImuCalibration(gyro=gyro, accel=acc, info=info)


def _up_text(e: NDArray) -> str:
    k = int(np.argmax(np.abs(e)))
    if abs(abs(e[k]) - 1) < 1e-9:
        return ("+" if e[k] > 0 else "-") + _AXES[k]
    return "[" + ", ".join(f"{x:.2f}" for x in e) + "]"
