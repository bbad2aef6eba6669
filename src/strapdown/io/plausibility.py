"""Plausibility checks at the input boundary: finite, well-formed input that cannot be right.

The readers check the form of a file (columns, numbers, order, per-row ranges).
What they cannot see is a file whose every cell is fine but whose content is
wrong as a whole: angles in radians where degrees are expected, fixes 1000 km
from the ``--init`` position, declared σ far below the fixes' own scatter, an
IMU record in the wrong unit or of the wrong kind. Such input gives finite, wrong output (a run that ends 480 km up, every
fix gated away), so it is refused here with one line that names the file, the
column and what was expected -- or, where the data cannot settle it, returned as
a warning text.

==================================  ===============================================
function                            what it refuses (or warns about)
==================================  ===============================================
:func:`check_imu`                   the unit/kind rules of :func:`units_problem`
                                    for an IMU record of any format (the CSV reader
                                    :func:`strapdown.io.imu_csv.read_imu` applies
                                    the same rules, naming the line)
:func:`check_gnss_frame`            lat/lon in radians (settled by the velocity
                                    columns), |lat| > 90°, lon outside [-180, 360]°,
                                    alt outside [-1000, 1e5] m, fixes that move far
                                    faster or slower than their velocity columns or
                                    faster than :data:`MAX_SPEED`; warns: σ far below
                                    the scatter, radians suggested by σ only
:func:`check_init_against_gnss`     the first fix farther from ``--init`` than
                                    :data:`INIT_DISTANCE` + speed × time to the fix
==================================  ===============================================

The checks of output paths (an output that is an input, a missing folder, a wrong
extension) are in :mod:`strapdown.io.atomic`.
"""
from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from strapdown.errors import InputError
from strapdown.io._csv_header import _fmt


__all__ = ["MAX_SPEED", "ALT_RANGE", "INIT_DISTANCE", "INIT_SPEED_FLOOR", "SIGMA_SCATTER_RATIO",
           "check_imu", "check_gnss_frame", "check_init_against_gnss",
           "robust_scatter", "units_problem",
           "MAX_RATE", "MAX_ACCEL", "MIN_MEDIAN_ACCEL", "MAX_MEDIAN_ACCEL"]

#: Largest plausible speed [m/s] of a vehicle this toolkit navigates: Mach 6, above every
#: aircraft (SR-71 about 1000 m/s, X-15 2020 m/s) and far below orbital speed (7.9 km/s),
#: where a near-Earth NED local-level model stops being the right one; a rocket is the
#: exception (pass its speed knowingly through the Python API).
MAX_SPEED = 2000.0
#: Plausible ellipsoidal height [m] of ground and air data: the Dead Sea shore is at about
#: -430 m (geoid -20 m), airliners cruise at 12 km, balloons reach 50 km; 100 km is the
#: Karman line.
ALT_RANGE = (-1000.0, 1.0e5)
#: Distance [m] allowed between ``--init`` and the first fix at the same time: a position
#: typed from a map, or the site's coordinates, is within a few km.
INIT_DISTANCE = 5000.0
#: Speed [m/s] allowed at least for the motion between the ``--init`` time and the first
#: fix (a vehicle that starts at rest may move before the first fix).
INIT_SPEED_FLOOR = 50.0
#: A declared σ more than this factor below the fixes' scatter is warned about.
SIGMA_SCATTER_RATIO = 10.0
#: ... and only when the scatter is above this [m] (cm-level scatter is quantisation
#: and antenna motion as much as noise).
SIGMA_SCATTER_FLOOR = 0.3
#: Order of the differences of :func:`robust_scatter`.
DIFF_ORDER = 3
#: Velocity-integrated horizontal displacement [m] needed to compare positions and
#: velocities (below, noise decides the ratio).
MIN_DISPLACEMENT = 50.0
#: Fit scale of position changes to integrated velocities outside ``[1/F, F]``: an error.
SPEED_RATIO = 5.0
#: Baseline [s] of the position/velocity comparison (long against the fix noise).
BASELINE = 10.0
#: Mean Earth radius [m] (IUGG) for distances between positions.
R_EARTH = 6371008.8

#: Largest plausible angular rate [rad/s] (50 rad/s ≈ 2900 deg/s).
MAX_RATE = 50.0
#: Largest plausible specific force implied by velocity increments [m/s²] (≈ 200 g).
MAX_ACCEL = 2000.0
#: A median |f| (rates) or |dv| / dt (increments) below this [m/s²] suggests wrong units
#: (g) or the wrong kind: every real record at rest or moving has a median near g.
MIN_MEDIAN_ACCEL = 2.0
#: A median |f| above this [m/s²] (about 3 g: no vehicle, walk or aircraft record keeps
#: more than 3 g for half its samples; 1000x too large forces give 1000 g) says wrong units
#: or, for increments, rates under increment headers (100 g at 100 Hz).
MAX_MEDIAN_ACCEL = 30.0
#: Standard gravity [m/s²], the scale of the median checks.
G = 9.80665

_RAD = math.pi / 180.0


def _num(x: float) -> str:
    """A plain number for messages (never ``np.float64(...)``)."""
    return f"{float(x):.6g}"


# ------------------------------------------------------------------------------ IMU
def check_imu(imu: Any, file: str | os.PathLike | None = None) -> None:
    """Refuse an IMU record whose units or kind are implausible (any format).

    The rules of :func:`units_problem` (median specific force
    near g; per-sample limits on rate and force), on :class:`~strapdown.io.ImuData`
    after the reader's conversion (SI, FRD axes): the same check for the CSV reader
    and for every other format that :func:`strapdown.io.load.load_imu` reads.

    Parameters
    ----------
    imu
        :class:`~strapdown.io.ImuData`.
    file
        File name for the message (default: ``imu.source``).

    Raises
    ------
    InputError
        Naming the file, the column (our FRD name) and the sample.
    """
    cols = imu.columns
    values = [imu.gyro[:, k] for k in range(3)] + [imu.accel[:, k] for k in range(3)]
    got = units_problem(imu.kind, imu.t, values, cols, f"samples 0-{len(imu) - 1}")
    if got is None:
        return
    k, row, message = got
    where = "" if row is None else f"sample {row} (t = {_num(imu.t[row])} s): "
    name = file if file is not None else imu.source
    raise InputError(where + message + " [columns named after the conversion to FRD]",
                     file=None if name is None else os.fspath(name), column=cols[k])


def _first_over(values: np.ndarray, limit: float) -> int | None:
    over = np.abs(values) > limit
    return int(np.argmax(over)) if over.any() else None


def units_problem(kind: str, t: np.ndarray, values: Sequence[np.ndarray],
                  cols: Sequence[str], span: str = "the record"
                  ) -> tuple[int, int | None, str] | None:
    """The first unit or kind implausibility of IMU samples, or None.

    One rule set for every IMU format (the CSV reader and
    :func:`strapdown.io.plausibility.check_imu`). With ``f`` the specific force
    (rates) or ``dv / dt`` (increments over the median interval ``dt``), a real
    record -- at rest, in a car, a walk, an aircraft -- has a median ``|f|`` close
    to ``g``; outside ``[MIN_MEDIAN_ACCEL, MAX_MEDIAN_ACCEL]`` the unit or the kind
    is wrong (increments: only above; a zero-g increments record is accepted):

    * increments with ``median |dv| ~ g`` (``g/3 .. 3 g``): specific forces
      [m/s²] under ``dv_*`` headers (a rates file; ``|dv| / dt`` would be
      ``g / dt``, 100 g at 100 Hz);
    * rates with ``median |f| / dt ~ g``: velocity increments under ``accel_*``
      headers;
    * otherwise the ratio to ``g`` names the likely unit (1000: mm/s², 100: mg
      or gal, 3.3: ft/s², 0.1: g).

    Then per sample: ``|ω| > MAX_RATE`` (deg/s?) and ``|f| > MAX_ACCEL`` (about
    200 g; rates: also for each accelerometer axis).

    Parameters
    ----------
    kind
        ``"rates"`` or ``"increments"``.
    t
        Sample times [s].
    values
        The six columns (gyro x, y, z, accel x, y, z) in SI units.
    cols
        Their names, for the messages.
    span
        Where the rows are (``"lines 2-1001"``), for whole-record messages.

    Returns
    -------
    (k, row, message) or None
        Index into ``cols`` of the column to name, the 0-based sample of the
        problem (None for a whole-record one) and the message.
    """
    dt = np.diff(t)
    if kind == "rates":
        got = _rate_problem(kind, dt, values, cols, range(3)) \
            or _median_problem(kind, dt, values, cols, span)
    else:
        got = _median_problem(kind, dt, values, cols, span) \
            or _rate_problem(kind, dt, values, cols, range(3))
    return got or _rate_problem(kind, dt, values, cols, range(3, 6))


def _median_problem(kind: str, dt: np.ndarray, values: Sequence[np.ndarray],
                    cols: Sequence[str], span: str) -> tuple[int, int | None, str] | None:
    """The whole-record rule of :func:`units_problem` (median specific force)."""
    dt_med = float(np.median(dt)) if dt.size else math.nan
    if kind == "rates":
        f = np.sqrt(values[3] ** 2 + values[4] ** 2 + values[5] ** 2)
    else:
        f = np.sqrt(values[3][1:] ** 2 + values[4][1:] ** 2 + values[5][1:] ** 2)
    if f.size:
        med = float(np.median(f))
        f_med = med if kind == "rates" else med / dt_med
        if kind == "increments" and f_med > MAX_MEDIAN_ACCEL and G / 3 <= med <= 3 * G:
            return 3, None, (
                f"{', '.join(cols[3:])}: median |dv| = {med:.4g} m/s over the median "
                f"interval {dt_med:.4g} s is {f_med:.4g} m/s² = {f_med / G:.3g} g over {span}; "
                f"a median |dv| close to g ({G:g}) says these are specific forces [m/s²] "
                "and angular rates [rad/s], not increments: name the columns accel_x, "
                "accel_y, accel_z and gyro_x, gyro_y, gyro_z (a rates file)")
        if kind == "rates" and f_med < MIN_MEDIAN_ACCEL and math.isfinite(dt_med) \
                and G / 3 <= med / dt_med <= 3 * G:
            return 3, None, (
                f"{', '.join(cols[3:])}: median |f| = {med:.4g} m/s² is {med / dt_med:.4g} "
                f"m/s² = {med / dt_med / G:.3g} g when divided by the median interval "
                f"{dt_med:.4g} s over {span}: these look like velocity increments [m/s] "
                "(and angle increments [rad]), not rates: name the columns dv_x, dv_y, dv_z "
                "and dtheta_x, dtheta_y, dtheta_z (an increments file)")
        # increments: only the upper side (a zero-g or noise-only increments record is
        # legitimate, and has been accepted since the first release)
        low = f_med < MIN_MEDIAN_ACCEL and kind == "rates"
        if (low or f_med > MAX_MEDIAN_ACCEL) and math.isfinite(f_med):
            unit = "m/s²" if kind == "rates" else "m/s"
            what = "|f|" if kind == "rates" else "|dv| / dt"
            looks, declare = _unit_hint(f_med / G, kind)
            return 3, None, (
                f"accelerometer columns {', '.join(cols[3:])}: median {what} = {f_med:.4g} "
                f"m/s² = {f_med / G:.4g} g over {span}, "
                f"{'below' if low else 'above'} {MIN_MEDIAN_ACCEL if low else MAX_MEDIAN_ACCEL:g} "
                f"m/s²: {looks}; expected {unit} (about 9.8 m/s² at "
                f"rest; {declare})")
    return None


def _rate_problem(kind: str, dt: np.ndarray, values: Sequence[np.ndarray],
                  cols: Sequence[str], axes: range) -> tuple[int, int | None, str] | None:
    """The per-sample limits of :func:`units_problem` for the columns ``axes``."""
    for k in (k for k in axes if k < 3):
        x = values[k] if kind == "rates" else values[k][1:] / dt
        r = _first_over(x, MAX_RATE)
        if r is not None:
            if kind == "rates":
                return k, r, (f"{cols[k]} = {_fmt(x[r])} rad/s: |ω| > {MAX_RATE:g} rad/s "
                              "looks like deg/s; expected rad/s (declare the unit with "
                              "--gyro-unit deg/s)")
            return k, r + 1, (
                f"{cols[k]} = {_fmt(values[k][r + 1])} rad over dt = {dt[r]:.6g} s is "
                f"{abs(x[r]):.4g} rad/s > {MAX_RATE:g} rad/s: increment too large for its "
                "interval (deg instead of rad, or rates instead of increments?); expected "
                "rad")
    for k in (k for k in axes if k >= 3):
        x = values[k] if kind == "rates" else values[k][1:] / dt
        r = _first_over(x, MAX_ACCEL)
        if r is not None:
            if kind == "rates":
                return k, r, (f"{cols[k]} = {_fmt(x[r])} m/s²: |f| > {MAX_ACCEL:g} m/s² "
                              f"({MAX_ACCEL / G:.0f} g) is no real specific force; wrong "
                              "units? expected m/s² (declare the unit with --accel-unit)")
            return k, r + 1, (
                f"{cols[k]} = {_fmt(values[k][r + 1])} m/s over dt = {dt[r]:.6g} s is "
                f"{abs(x[r]):.4g} m/s² > {MAX_ACCEL:g} m/s²: increment too large for its "
                "interval (wrong units, or rates instead of increments?); expected m/s")
    return None


def _unit_hint(ratio: float, kind: str) -> tuple[str, str]:
    """What a median specific force of ``ratio`` g suggests, and how to declare it."""
    inc = kind == "increments"
    table = ((700.0, 1400.0, "mm/s" if inc else "mm/s²", "mm/s" if inc else "'0.001 m/s^2'"),
             (70.0, 140.0, "mg or gal (cm/s²)", "mg" if not inc else "'0.00980665 m/s'"),
             (2.5, 4.5, "ft/s" if inc else "ft/s²", "ft/s" if inc else "ft/s^2"),
             (0.05, 0.2, "g", "g"))
    for lo, hi, unit, option in table:
        if lo <= ratio <= hi:
            return f"looks like {unit}", f"declare it with --accel-unit {option}"
    return "wrong units or scale factor", "declare the unit with --accel-unit"


# ------------------------------------------------------------------------------ GNSS
def robust_scatter(x: np.ndarray, t: np.ndarray, order: int = DIFF_ORDER) -> float:
    """Noise σ of a smooth signal from its high-order differences (robust).

    For white noise of σ, the ``k``-th difference has variance ``C(2k, k) σ²``
    (``Σ C(k, j)²``), while a motion that is a polynomial of degree ``< k`` drops out
    (a smooth one nearly). The σ of the differences is estimated by the median
    absolute deviation, ``1.4826 MAD``, which ignores manoeuvres and outliers.
    Only differences over ``k`` equal intervals (within 1 %) are used (von
    Neumann 1941, generalised; Rousseeuw & Croux 1993 for the MAD).

    Parameters
    ----------
    x, t
        Values and their times, shape (n,).
    order
        ``k``.

    Returns
    -------
    float
        σ̂, NaN with fewer than 10 usable differences.
    """
    x = np.asarray(x, float)
    t = np.asarray(t, float)
    if x.size < order + 10:
        return math.nan
    d = np.diff(x, order)
    dt = np.diff(t)
    win = np.lib.stride_tricks.sliding_window_view(dt, order)
    ok = np.all(np.abs(win - win[:, :1]) <= 0.01 * win[:, :1], axis=1) & (win[:, 0] > 0)
    d = d[ok]
    if d.size < 10:
        return math.nan
    mad = float(np.median(np.abs(d - np.median(d))))
    return 1.4826 * mad / math.sqrt(math.comb(2 * order, order))


def _ned_metres(lat_deg: np.ndarray, lon_deg: np.ndarray, alt: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """North, east, down [m] of the fixes from the first one (local flat Earth with the
    WGS-84 radii of curvature at the mean latitude, Groves eq. 2.119)."""
    from strapdown.earth import radii_of_curvature
    lat0 = float(np.mean(lat_deg)) * _RAD
    r_m, r_n = (float(r) for r in radii_of_curvature(lat0))
    h = float(np.median(alt))
    dlon = (np.asarray(lon_deg, float) - lon_deg[0] + 180.0) % 360.0 - 180.0
    north = (np.asarray(lat_deg, float) - lat_deg[0]) * _RAD * (r_m + h)
    east = dlon * _RAD * (r_n + h) * math.cos(lat0)
    return north, east, -(np.asarray(alt, float) - alt[0])


def _velocity_scale(t: np.ndarray, north: np.ndarray, east: np.ndarray, vn: np.ndarray,
                    ve: np.ndarray) -> tuple[float, float]:
    """Least-squares scale ``s`` of the position changes to the integrated velocities
    over :data:`BASELINE` baselines, ``Δp ≈ s ∫v dt`` (trapezoid), and the
    velocity-integrated displacement ``Σ |∫v dt|`` [m] it rests on."""
    dt = np.diff(t)
    step = max(1, int(round(BASELINE / float(np.median(dt))))) if dt.size else 1
    inc_n = np.concatenate(([0.0], np.cumsum(0.5 * (vn[1:] + vn[:-1]) * dt)))
    inc_e = np.concatenate(([0.0], np.cumsum(0.5 * (ve[1:] + ve[:-1]) * dt)))
    idx = np.arange(0, t.size, step)
    if idx.size < 2:
        return math.nan, 0.0
    vi = np.column_stack((np.diff(inc_n[idx]), np.diff(inc_e[idx])))
    dp = np.column_stack((np.diff(north[idx]), np.diff(east[idx])))
    ok = np.all(np.isfinite(vi), axis=1) & np.all(np.isfinite(dp), axis=1)
    vi, dp = vi[ok], dp[ok]
    den = float(np.sum(vi * vi))
    if den == 0.0:
        return math.nan, 0.0
    return float(np.sum(dp * vi)) / den, float(np.sum(np.hypot(vi[:, 0], vi[:, 1])))


def _check_ranges(gnss: pd.DataFrame, file: str | None) -> None:
    t = gnss.index.to_numpy(float)
    checks = (("lat", lambda v: np.abs(v) > 90.0, "is outside [-90, 90] deg"),
              ("lon", lambda v: (v < -180.0) | (v > 360.0), "is outside [-180, 360] deg"),
              ("alt", lambda v: (v < ALT_RANGE[0]) | (v > ALT_RANGE[1]),
               f"m is outside [{ALT_RANGE[0]:g}, {ALT_RANGE[1]:g}] m, the heights of ground "
               "and air data (feet? a wrong column?)"))
    for col, bad_of, what in checks:
        if col not in gnss.columns:
            continue
        v = gnss[col].to_numpy(float)
        bad = np.flatnonzero(bad_of(v))
        if bad.size:
            k = int(bad[0])
            raise InputError(f"{col} = {_num(v[k])} {what} at the fix "
                             f"t = {_num(t[k])} s ({bad.size} fixes)", file=file, column=col)


def check_gnss_frame(gnss: pd.DataFrame, file: str | os.PathLike | None = None) -> list[str]:
    """Plausibility of GNSS fixes as a whole; errors raise, doubts are returned.

    Rules (``Δp``: position changes read as degrees, over :data:`BASELINE` s;
    ``∫v``: the velocity columns integrated over the same intervals):

    * ranges: ``|lat| <= 90``, lon in [-180, 360], alt in :data:`ALT_RANGE` (error);
    * radians: when every ``|lat| <= π/2`` and ``|lon| <= π`` (true of radians, and
      of degrees only in the Gulf of Guinea), the least-squares scale
      ``s = Σ Δp·∫v / Σ |∫v|²`` settles it: ``s ≈ π/180`` (within a factor 3)
      means radians (error), ``s ≈ 1`` degrees; it needs ``Σ |∫v| >=``
      :data:`MIN_DISPLACEMENT`. Without velocity columns, fixes whose scatter read
      as degrees is ~57× below their σ while read as radians it matches are
      reported as a warning (a pessimistic σ would look the same);
    * speeds: ``s`` outside ``[1/5, 5]`` (positions moving far faster or slower than
      their own velocity columns: units of lat/lon, velocity or time) is an error;
      without velocity columns a median speed between fixes above
      :data:`MAX_SPEED` is;
    * σ: a declared ``sigma_n/e/d`` (median) more than :data:`SIGMA_SCATTER_RATIO`
      below the fixes' own scatter (:func:`robust_scatter`, above
      :data:`SIGMA_SCATTER_FLOOR`) is a warning: the filter would trust them
      too much.

    Parameters
    ----------
    gnss
        Fix frame (index ``t`` [s]; ``lat, lon`` [deg], ``alt`` [m]; optional
        ``sigma_n, sigma_e, sigma_d`` [m], ``VN, VE, VD`` [m/s]).
    file
        File name for the messages.

    Returns
    -------
    list of str
        Warnings (empty when nothing is doubtful).

    Raises
    ------
    InputError
        Naming the file and the column.
    """
    name = None if file is None else os.fspath(file)
    warn: list[str] = []
    if len(gnss) == 0:
        return warn
    _check_ranges(gnss, name)
    t = gnss.index.to_numpy(float)
    lat, lon = gnss["lat"].to_numpy(float), gnss["lon"].to_numpy(float)
    alt = gnss["alt"].to_numpy(float) if "alt" in gnss.columns else np.zeros(t.size)
    if t.size < 3:
        return warn
    north, east, down = _ned_metres(lat, lon, alt)
    candidate = bool(np.all(np.abs(lat) <= math.pi / 2) and np.all(np.abs(lon) <= math.pi)
                     and (np.any(lat != 0.0) or np.any(lon != 0.0)))
    scale, moved = math.nan, 0.0
    if {"VN", "VE"} <= set(gnss.columns):
        vn, ve = gnss["VN"].to_numpy(float), gnss["VE"].to_numpy(float)
        scale, moved = _velocity_scale(t, north, east, vn, ve)
    judged = moved >= MIN_DISPLACEMENT and math.isfinite(scale)
    if judged and candidate and _RAD / 3 <= scale <= 3 * _RAD:
        raise InputError(
            f"lat/lon look like radians: every |lat| <= {_num(math.pi / 2)} and |lon| <= "
            f"{_num(math.pi)}, and read as degrees the fixes move {_num(scale)} x the "
            f"displacement of their own VN, VE ({_num(moved)} m in all), the ratio "
            f"pi/180 = {_num(_RAD)} of radians; expected degrees (multiply by 180/pi)",
            file=name, column="lat")
    if judged and not 1 / SPEED_RATIO <= scale <= SPEED_RATIO:
        raise InputError(
            f"the fixes move {_num(scale)} x the displacement of their own velocity columns "
            f"VN, VE ({_num(moved)} m integrated over {BASELINE:g} s baselines); expected "
            "about 1 (lat/lon in deg, VN/VE in m/s, t in s: wrong units of one of them?)",
            file=name, column="VN")
    dt = np.diff(t)
    if not judged and dt.size:
        speed = float(np.median(np.hypot(np.diff(north), np.diff(east)) / dt))
        if speed > MAX_SPEED:
            raise InputError(
                f"the median speed between consecutive fixes is {_num(speed)} m/s, above "
                f"{MAX_SPEED:g} m/s (any vehicle but a rocket); expected lat/lon in deg and "
                "t in s", file=name, column="lat")
    scatter = {"sigma_n": robust_scatter(north, t), "sigma_e": robust_scatter(east, t),
               "sigma_d": robust_scatter(down, t)}
    for col, sc in scatter.items():
        if col not in gnss.columns or not math.isfinite(sc):
            continue
        sigma = float(np.nanmedian(gnss[col].to_numpy(float)))
        if sc > SIGMA_SCATTER_FLOOR and sc > SIGMA_SCATTER_RATIO * sigma:
            warn.append(f"{name or 'GNSS'}, column '{col}': declared sigma (median "
                        f"{_num(sigma)} m) is {_num(sc / sigma)} x below the fixes' own scatter "
                        f"{_num(sc)} m (robust {DIFF_ORDER}rd-difference estimate): the filter "
                        "will trust them too much (set larger sigma or "
                        "gnss_sigma_horizontal/vertical)")
    if candidate and not judged:
        sig = [float(np.nanmedian(gnss[c].to_numpy(float))) for c in ("sigma_n", "sigma_e")
               if c in gnss.columns]
        sc_h = [scatter["sigma_n"], scatter["sigma_e"]]
        if len(sig) == 2 and all(math.isfinite(v) and v > 0 for v in sc_h + sig):
            r = math.sqrt((sc_h[0] ** 2 + sc_h[1] ** 2) / (sig[0] ** 2 + sig[1] ** 2))
            if _RAD / 3 <= r <= 3 * _RAD:
                warn.append(f"{name or 'GNSS'}, column 'lat': lat/lon may be radians: every "
                            f"|lat| <= {_num(math.pi / 2)} and |lon| <= {_num(math.pi)}, and "
                            f"read as degrees the fixes scatter {_num(r)} x their sigma (as "
                            f"radians {_num(r / _RAD)} x); if so, convert them to degrees")
    return warn


def _distance(lat1: float, lon1: float, lat2: float, lon2: float) -> float:
    """Great-circle distance [m] on the sphere of :data:`R_EARTH` (haversine)."""
    p1, p2 = lat1 * _RAD, lat2 * _RAD
    a = (math.sin(0.5 * (p2 - p1)) ** 2
         + math.cos(p1) * math.cos(p2) * math.sin(0.5 * (lon2 - lon1) * _RAD) ** 2)
    return 2.0 * R_EARTH * math.asin(min(1.0, math.sqrt(a)))


def check_init_against_gnss(pva0: Mapping[str, float] | Sequence[float], gnss: pd.DataFrame,
                            gnss_file: str | os.PathLike | None,
                            init_source: str = "--init", t0: float | None = None) -> float:
    """Refuse an initial position far from the first GNSS fix.

    The bound is ``d_max = INIT_DISTANCE + max(|v0|, INIT_SPEED_FLOOR) |t_fix - t0|``:
    a few km of a hand-typed position, plus the way the vehicle can have gone
    between the initial time and the first fix. Distance: haversine on the mean
    Earth sphere (0.5 % of the ellipsoidal distance, ample for a bound).

    Parameters
    ----------
    pva0
        Initial state: a mapping with ``lat, lon`` [deg] (and ``VN, VE, VD`` [m/s]),
        e.g. :func:`strapdown.io.trajectory_csv.parse_init`, or the nine values in
        the order of ``INIT_FIELDS``.
    gnss
        Fix frame (index ``t``; ``lat, lon`` [deg]); its first row is used.
    gnss_file
        File name for the message.
    init_source
        Name of the initial state's origin (``--init``).
    t0
        Time [s] of the initial state (default: that of the first fix).

    Returns
    -------
    float
        The distance [m].

    Raises
    ------
    InputError
        ``FILE: --init position (lat, lon) is 1100.0 km from the first fix ...``.
    """
    if len(gnss) == 0:
        return math.nan
    if not isinstance(pva0, Mapping):
        pva0 = dict(zip(("lat", "lon", "alt", "VN", "VE", "VD"), (float(v) for v in pva0)))
    lat0, lon0 = float(pva0["lat"]), float(pva0["lon"])
    v0 = math.sqrt(sum(float(pva0.get(k) or 0.0) ** 2 for k in ("VN", "VE", "VD")))
    t_fix = float(gnss.index[0])
    lat1, lon1 = float(gnss["lat"].iloc[0]), float(gnss["lon"].iloc[0])
    elapsed = 0.0 if t0 is None else abs(t_fix - float(t0))
    bound = INIT_DISTANCE + max(v0, INIT_SPEED_FLOOR) * elapsed
    d = _distance(lat0, lon0, lat1, lon1)
    if d <= bound:
        return d
    hint = ""
    if abs(lat1) <= math.pi / 2 and abs(lon1) <= math.pi:
        d_rad = _distance(lat0, lon0, lat1 / _RAD, lon1 / _RAD)
        if d_rad <= bound:
            hint = (f"; read as radians the fix is {d_rad / 1000:.1f} km away: convert the "
                    "fixes to degrees")
    raise InputError(
        f"{init_source} position ({lat0:.6f}, {lon0:.6f}) deg is {d / 1000:.1f} km from the "
        f"first GNSS fix ({lat1:.6f}, {lon1:.6f}) deg at t = {_num(t_fix)} s; expected within "
        f"{bound / 1000:.1f} km ({INIT_DISTANCE / 1000:g} km + max(|v0|, "
        f"{INIT_SPEED_FLOOR:g} m/s) x {_num(elapsed)} s to that fix): a wrong {init_source} "
        f"or fixes of another place{hint}",
        file=None if gnss_file is None else os.fspath(gnss_file), column="lat")
