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
    are negative).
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

The imucal session CSV (:func:`read_session_imu`): ``n_samples, gyr_x, gyr_y,
gyr_z`` [deg/s], ``acc_x, acc_y, acc_z`` [m/s^2] at 102.4 Hz; read through
:mod:`strapdown.io._csv` (line-numbered errors) and converted to rad/s, with
``t = n_samples / rate``. Generic IMU CSV files (rates) are read with
:func:`strapdown.io.read_imu`.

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
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import InputError
from ..io._csv import CsvTable, _check_min_rows, check_increasing
from ..io.imu_csv import ImuData
from .gyro import (calibrate_gyro_rate_table, calibrate_gyro_rotations,
                   gyro_bias_g_sensitivity)
from .model import ImuCalibration

__all__ = ["Segment", "read_segments", "validate_segments", "read_session_imu",
           "read_calibration_imu", "calibrate_session", "static_means", "IMUCAL_COLUMNS",
           "IMUCAL_RATE", "STATIC_GYRO_STD", "STATIC_ACCEL_STD", "OFF_AXIS_DEG", "MIN_SAMPLES"]

IMUCAL_COLUMNS = ("n_samples", "gyr_x", "gyr_y", "gyr_z", "acc_x", "acc_y", "acc_z")
#: Sampling rate of the imucal example session [Hz].
IMUCAL_RATE = 102.4
#: Largest gyro scatter (1σ per axis) of a static segment [rad/s] (1 deg/s: MEMS noise at
#: 100 Hz is ~0.05 deg/s, a hand-held tilt or a turn is tens of deg/s).
STATIC_GYRO_STD = math.radians(1.0)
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


def read_segments(path: str | os.PathLike) -> list[Segment]:
    """Read a segments JSON file (imucal or generic form, module notes).

    Raises
    ------
    InputError
        Unreadable / invalid JSON, unknown names or kinds, missing or non-integer
        ranges -- naming the file and the segment. Ranges against the data are
        checked by :func:`validate_segments`.
    """
    src = os.fspath(path)
    try:
        doc = json.loads(Path(path).read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError("file not found", file=src) from None
    except OSError as exc:
        raise InputError(f"cannot read: {exc.strerror or exc}", file=src) from None
    except json.JSONDecodeError as exc:
        raise InputError(f"not valid JSON: {exc.msg} (line {exc.lineno}, column {exc.colno})",
                         file=src) from None
    segs: list[Segment] = []
    if isinstance(doc, dict):
        for name, entry in doc.items():
            if not isinstance(entry, dict):
                raise _seg_error(src, name, "expected an object {\"start\": .., \"end\": ..}")
            unknown = set(entry) - {"start", "end", "stop"}
            if unknown:
                raise _seg_error(src, name, f"unknown key '{sorted(unknown)[0]}'; expected "
                                 "'start' and 'end'")
            start = _int_field(src, name, entry, "start")
            stop = _int_field(src, name, entry, "end" if "end" in entry else "stop")
            if name in _IMUCAL_STATIC:
                ax, sign = _IMUCAL_STATIC[name]
                up = np.zeros(3)
                up[ax] = sign
                segs.append(Segment(name, "static", start, stop, up=up))
            elif name in _IMUCAL_ROT:
                segs.append(Segment(name, "rotation", start, stop, axis=_IMUCAL_ROT[name]))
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
                a = entry["angle_deg"]
                if isinstance(a, bool) or not isinstance(a, (int, float)) or a == 0:
                    raise _seg_error(src, name, f"'angle_deg' must be a non-zero number, got "
                                     f"{a!r}")
                seg.angle = math.radians(a)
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


def validate_segments(segments: list[Segment], imu: ImuData, *, source: str | None = None,
                      min_samples: int = MIN_SAMPLES, static_gyro_std: float = STATIC_GYRO_STD,
                      static_accel_std: float = STATIC_ACCEL_STD,
                      off_axis_deg: float = OFF_AXIS_DEG,
                      bias: NDArray | None = None) -> None:
    """Check the segments against the data; raise :class:`InputError` naming the segment.

    Checks, in order: each range inside ``0 .. len(imu)`` with ``start < stop``;
    at least ``min_samples`` samples; no two segments overlapping; statics at
    rest (per-axis scatter of the rates below ``static_gyro_std`` [rad/s] and of
    the specific force below ``static_accel_std`` [m/s^2] -- scatter, not mean,
    since the mean rate is the unknown bias); rotations about one axis (the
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
    for s in statics:
        g = imu.gyro[s.start:s.stop]
        a = imu.accel[s.start:s.stop]
        gs, as_ = g.std(axis=0), a.std(axis=0)
        if np.any(gs > static_gyro_std) or np.any(as_ > static_accel_std):
            raise _seg_error(source, s.name, "static segment with motion: rate scatter "
                             f"{np.degrees(gs).round(3).tolist()} deg/s (limit "
                             f"{math.degrees(static_gyro_std):.3g}), specific-force scatter "
                             f"{as_.round(3).tolist()} m/s^2 (limit {static_accel_std:.3g})")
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
            raise _seg_error(source, s.name, f"rotation about {_AXES[ax]} integrates to "
                             f"{ang[ax]:.1f} deg; expected a full turn of ±{expected:g} deg "
                             f"(accepted {lo:g}..{hi:g})")
        s.extra["integrated_deg"] = ang


def _interval(imu: ImuData) -> float:
    return float(np.median(np.diff(imu.t)))


def read_session_imu(path: str | os.PathLike, rate: float | None = IMUCAL_RATE) -> ImuData:
    """Read an imucal session CSV (``n_samples, gyr_* [deg/s], acc_* [m/s^2]``).

    ``t = n_samples / rate`` (``rate`` [Hz], default 102.4); the sample numbers
    must increase by one (no dropped samples). Rates converted to rad/s.
    """
    if not rate or rate <= 0:
        raise InputError(f"sampling rate must be positive, got {rate!r}", file=os.fspath(path))
    table = CsvTable.open(path, ",".join(IMUCAL_COLUMNS))
    table.require(IMUCAL_COLUMNS, what=", ".join(IMUCAL_COLUMNS))
    _check_min_rows(table, 2, "an IMU file needs at least 2 samples")
    d = table.read(list(IMUCAL_COLUMNS))
    ns = d["n_samples"]
    check_increasing(ns, table, "n_samples")
    step = np.diff(ns)
    bad = np.flatnonzero(step != 1)
    if bad.size:
        k = int(bad[0])
        raise table.error(f"n_samples jumps from {ns[k]:g} to {ns[k + 1]:g}: dropped samples; "
                          "expected consecutive sample numbers", row=k + 1, column="n_samples")
    gyro = np.radians(np.column_stack([d[c] for c in IMUCAL_COLUMNS[1:4]]))
    accel = np.column_stack([d[c] for c in IMUCAL_COLUMNS[4:7]])
    return ImuData(t=ns / float(rate), kind="rates", gyro=gyro, accel=accel,
                   source=os.fspath(path))


def read_calibration_imu(path: str | os.PathLike, rate: float | None = None,
                         imu_axes: str = "FRD") -> ImuData:
    """An IMU file for calibration: the imucal session CSV (detected by its columns;
    ``rate`` default 102.4 Hz) or an IMU record of any format
    :func:`strapdown.io.load.load_imu` reads."""
    if all(c in _sniff_header(path) for c in IMUCAL_COLUMNS[1:]):
        if imu_axes.upper() != "FRD":
            raise InputError("--imu-axes is not supported for the imucal session format "
                             "(calibration is done in the sensor axes)", file=os.fspath(path))
        return read_session_imu(path, IMUCAL_RATE if rate is None else rate)
    from strapdown.io.load import ImuOptions, load_imu
    return load_imu(path, ImuOptions(axes=imu_axes))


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
                      source: str | None = None) -> ImuCalibration:
    r"""Calibrate accelerometers and gyros from a session (six statics + rotations, or
    statics + rate dwells).

    1. Accelerometers: the static means ``\bar f_k`` against ``g up_k`` (axis up
       reads ``+g``), ``g`` the normal gravity at ``lat``, ``alt``
       (:func:`strapdown.calibration.accel.local_gravity`) or, for an unknown
       site (``lat=None``), 9.81 m/s^2 -- the normal gravity is 9.780 (equator)
       ... 9.832 (poles), so the scale factors are then uncertain by ±0.3 %.
    2. Gyros, statics: ``b`` (and ``G``) with ``K = I``
       (:func:`~strapdown.calibration.gyro.gyro_bias_g_sensitivity`); the Earth
       rate is neglected (it is unknown without the heading; 15 deg/h is
       ~4e-3 deg/s, below MEMS noise).
    3. Gyros, ``K``: from the three rotations
       (:func:`~strapdown.calibration.gyro.calibrate_gyro_rotations`, noise density
       from the static scatter ``N_i = std_i sqrt(Δt)``), or from rate dwells by
       least squares (:func:`~strapdown.calibration.gyro.calibrate_gyro_rate_table`)
       followed by the static stage with that ``K``.

    Returns
    -------
    ImuCalibration
        ``accel`` and ``gyro`` calibrations, ``info`` with the method, gravity and
        segments.
    """
    from .accel import calibrate_accel, local_gravity
    validate_segments(segments, data, source=source)
    stat = static_means(data, segments)
    if len(stat["names"]) < 6:
        raise InputError(f"need at least 6 static positions, got {len(stat['names'])} "
                         f"({', '.join(stat['names']) or 'none'})", file=source)
    if lat is None:
        g = 9.81
    else:
        g = float(local_gravity(lat, alt))
    f_true = g * stat["up"]
    # sigma: the white-noise standard error of each mean (scatter / sqrt(n)), then the
    # covariance inflated per sensor by the misfit (Birge ratio sigma_hat > 1). Neither alone
    # is right: six positions leave 2 degrees of freedom per sensor, so a residual-only sigma
    # is often several times too small; the white-noise sigma is far too optimistic for
    # hand-held positions (the example session fits 25-60x worse: positions a few mrad off
    # the axes, bias wander)
    acc = calibrate_accel(stat["accel"], f_true, g, sigma=stat["accel_se"])
    acc.covariance = _inflate(acc.covariance, acc.info.get("sigma_hat"))
    # the g-sensitive term acts on the true specific force: the calibrated accelerometers
    f_corr = acc.correct(stat["accel"])
    dt = _interval(data)
    stage2 = gyro_bias_g_sensitivity(stat["gyro"], f_corr, None, None, sigma=stat["gyro_se"],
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
        validate_segments(segments, data, source=source, bias=stage2.bias)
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
        gyro = gyro_bias_g_sensitivity(stat["gyro"], f_corr, None, stage1.matrix,
                                       sigma=stat["gyro_se"], g_sensitivity=g_sensitivity,
                                       k_covariance=stage1.covariance[:9, :9])
        gyro.info["stage1"] = {k: stage1.info[k] for k in ("method", "outliers",
                                                            "residual_rms")}
    else:
        raise InputError("no rotation or rate segments: the gyro scale factors cannot be "
                         "determined", file=source)
    info: dict[str, Any] = {"method": "six-position accelerometer + "
                            + ("rotation" if rots else "rate-table") + " gyro calibration",
                            "gravity_m_s2": g,
                            "gravity_source": "normal gravity at lat" if lat is not None
                            else "9.81 m/s^2 (site latitude unknown)",
                            "segments": ", ".join(s.name for s in segments)}
    if data.source:
        info["imu"] = data.source
    return ImuCalibration(gyro=gyro, accel=acc, info=info)
