"""Is the IMU at rest? Stationarity checks of an alignment interval and their limits.

:func:`check_stationary` compares the scatter of block means of the increments, the
mean rate against the Earth rate and the mean force against gravity with limits
(:class:`StationarityLimits`, :func:`stationarity_limits` from the sensor noise) and
returns a :class:`StationarityReport` (also the noise densities estimated from the data,
used for the predicted accuracy of :func:`strapdown.alignment.analytic.analytic_alignment`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import earth
from ..errors import InputError
from .imu_input import mean_rates

__all__ = ["StationarityReport", "StationarityLimits", "stationarity_limits",
           "check_stationary"]

_U = earth.RATE


@dataclass(frozen=True)
class StationarityReport:
    """What :func:`check_stationary` measured (SI units).

    Attributes
    ----------
    stationary : bool
        All checks passed.
    problems : list of str
        One sentence per failed check: what was found and what was expected.
    rate_norm, earth_rate
        ``|mean omega|`` and ``u`` [rad/s].
    force_norm, gravity
        ``|mean f|`` and the normal gravity at the site [m/s²].
    rate_scatter, force_scatter
        Per-axis standard deviation of the per-sample rate [rad/s] and
        specific force [m/s²] about their mean.
    rate_block_scatter, force_block_scatter
        Per-axis standard deviation of the block means (slow motion).
    arw, vrw
        Noise densities used [rad/√s], [m/s/√s] (given or estimated).
    vibration : list of str
        One sentence per per-sample scatter above its limit (vibration: not a
        refusal, see :func:`check_stationary`).
    rate_vibration, force_vibration : bool
        Angular / linear vibration detected (per-sample scatter above the limit).
    """

    stationary: bool
    problems: list
    rate_norm: float
    earth_rate: float
    force_norm: float
    gravity: float
    rate_scatter: NDArray
    force_scatter: NDArray
    rate_block_scatter: NDArray
    force_block_scatter: NDArray
    arw: NDArray
    vrw: NDArray
    vibration: list = field(default_factory=list)
    rate_vibration: bool = False
    force_vibration: bool = False

    def to_dict(self) -> dict[str, Any]:
        return {k: (v.tolist() if isinstance(v, np.ndarray) else v)
                for k, v in self.__dict__.items()}


def _block_stats(t: NDArray, dtheta: NDArray, dv: NDArray, rows: slice, block: float
                 ) -> tuple[NDArray, NDArray, float]:
    """Std of the block-mean rate and force over blocks of ``block`` seconds (vectorized)."""
    tt = t[rows]
    dt = float(np.median(np.diff(tt)))
    m = max(1, int(round(block / dt)))
    n = (tt.size - 1) // m
    if n < 2:
        return np.full(3, np.nan), np.full(3, np.nan), m * dt
    s = rows.start + 1
    g = dtheta[s:s + n * m].reshape(n, m, 3).sum(axis=1)
    a = dv[s:s + n * m].reshape(n, m, 3).sum(axis=1)
    tb = (tt[1:1 + n * m].reshape(n, m)[:, -1] - tt[0:n * m].reshape(n, m)[:, 0])[:, None]
    return (g / tb).std(axis=0, ddof=1), (a / tb).std(axis=0, ddof=1), m * dt


@dataclass(frozen=True)
class StationarityLimits:
    """Stationarity thresholds of a sensor class (SI), from :func:`stationarity_limits`.

    Attributes
    ----------
    gyro_bias, accel_bias
        Allowances of ``| |mean omega| - u |`` [rad/s] and ``| |mean f| - g |``
        [m/s²] (``None``: the defaults of :func:`check_stationary`).
    max_rate_scatter, max_force_scatter
        Per-sample scatter limits [rad/s], [m/s²] above which the base is
        reported as vibrating.
    arw, vrw
        Noise densities [rad/√s], [m/s/√s] or ``None``.
    """

    gyro_bias: float | None = None
    accel_bias: float | None = None
    max_rate_scatter: float = 0.02
    max_force_scatter: float = 1.0
    arw: float | None = None
    vrw: float | None = None

    def kwargs(self) -> dict[str, Any]:
        """Keyword arguments of :func:`check_stationary`."""
        return {"gyro_bias": self.gyro_bias, "accel_bias": self.accel_bias,
                "max_rate_scatter": self.max_rate_scatter,
                "max_force_scatter": self.max_force_scatter, "arw": self.arw,
                "vrw": self.vrw}


def stationarity_limits(arw: float | None = None, vrw: float | None = None,
                        gyro_bias: float | None = None, accel_bias: float | None = None,
                        rate: float | None = None, *, factor: float = 5.0,
                        max_rate_scatter: float | None = None,
                        max_force_scatter: float | None = None) -> StationarityLimits:
    r"""Stationarity thresholds from the sensor class.

    Parameters
    ----------
    arw, vrw
        Noise densities [rad/√s], [m/s/√s] (``None``: unknown).
    gyro_bias, accel_bias
        Bias class (1σ run-to-run bias) [rad/s], [m/s²] (``None``: unknown).
    rate
        Sample rate [Hz] (for the per-sample white-noise scatter).
    factor
        Multiple of the white-noise scatter (and of the bias) allowed.
    max_rate_scatter, max_force_scatter
        Explicit per-sample limits [rad/s], [m/s²] (override the class).

    Returns
    -------
    StationarityLimits
        ``gyro_bias = max(2 u, 2 b_g)``, ``accel_bias = max(0.05 m/s², 2 b_a)``
        (the mean rate and force of a gyro / accelerometer of that class at
        rest), per-sample scatter ``factor N sqrt(rate)`` (white noise ``N``
        sampled at ``rate``: ``sigma = N / sqrt(dt)``) with the absolute
        defaults 0.02 rad/s and 1 m/s² when the class or the rate is unknown.

    Notes
    -----
    A scatter above these limits is vibration, not motion: it averages out
    in the means (Groves 2nd ed. sec. 5.6.1: levelling needs the mean
    specific force only) and only disables gyrocompassing when it is angular
    (coning rectification biases the mean rate, Savage 1998 sec. 7.1.1).
    """
    def pos(v, name):
        if v is None:
            return None
        v = float(v)
        if not (math.isfinite(v) and v >= 0):
            raise InputError(f"{name} must be finite and >= 0, got {v!r}", column=name)
        return v

    arw, vrw = pos(arw, "arw"), pos(vrw, "vrw")
    gb, ab = pos(gyro_bias, "gyro_bias"), pos(accel_bias, "accel_bias")
    rate = pos(rate, "rate")
    mrs = pos(max_rate_scatter, "max_rate_scatter")
    mfs = pos(max_force_scatter, "max_force_scatter")
    if mrs is None:
        mrs = factor * arw * math.sqrt(rate) if arw and rate else 0.02
    if mfs is None:
        mfs = factor * vrw * math.sqrt(rate) if vrw and rate else 1.0
    return StationarityLimits(None if gb is None else max(2 * _U, 2 * gb),
                              None if ab is None else max(0.05, 2 * ab), mrs, mfs, arw, vrw)


def check_stationary(t: NDArray, dtheta: NDArray, dv: NDArray, lat: float, alt: float = 0.0,
                     rows: slice | None = None, *, arw: ArrayLike | None = None,
                     vrw: ArrayLike | None = None, gyro_bias: float | None = None,
                     accel_bias: float | None = None, scatter_factor: float = 5.0,
                     max_rate_scatter: float = 0.02, max_force_scatter: float = 1.0,
                     block: float | None = None, level_only: bool = False,
                     scatter_from_noise: bool = True) -> StationarityReport:
    """Detect motion (refused) and vibration (reported) of a nominally static base.

    Motion checks (each failure is one sentence in ``problems`` and makes
    ``stationary`` False):

    1. ``| |mean omega| - u |`` below ``gyro_bias`` (default ``2 u``: a gyro
       worse than that cannot gyrocompass) plus 5 σ of the mean: a steady turn
       or a drifting platform shows as a mean rate well above the Earth rate.
       Skipped when ``level_only`` and no ``gyro_bias`` is given (a gyro bias
       of unknown size cannot be told from a steady rotation, and levelling
       does not use the gyros).
    2. ``| |mean f| - g(lat, alt) |`` below ``accel_bias`` (default 0.05 m/s²,
       5 mg: biases and scale factors of MEMS accelerometers) plus 5 σ: a
       sustained acceleration or a wrong unit.
    3. Drift of the block means (blocks of ``block`` s, default
       ``max(1 s, T/20)``): their scatter must stay below ``scatter_factor``
       times what the short-term scatter gives if it averages out like white
       noise, ``N_s / sqrt(block)`` with the density ``N_s`` of 0.25 s block
       means (successive differences, Allan-type), plus a floor of half the
       bias allowances (``gyro_bias / 2``, ``accel_bias / 2``). Engine
       vibration and sensor noise average out and pass; a car that moves off,
       brakes, turns back and forth or is rocked does not.
    4. With the densities ``arw``/``vrw`` given: the block-mean scatter below
       ``scatter_factor`` times ``N / sqrt(block)`` (slow sway and rocking).

    Vibration (``vibration`` sentences, ``rate_vibration``,
    ``force_vibration``; not a refusal): per-sample scatter of rate / force
    above ``scatter_factor`` times the white-noise value ``N / sqrt(dt)``
    (densities given, unless ``scatter_from_noise=False``: then the limits
    given, e.g. from :func:`stationarity_limits`, are used as they are) or
    above the absolute limits ``max_rate_scatter`` [rad/s],
    ``max_force_scatter`` [m/s²]. Its zero-mean part averages out of
    the means used for levelling; angular vibration rectifies into the mean
    rate (coning) and so disables gyrocompassing in :func:`analytic_alignment`.
    :func:`stationarity_limits` derives all thresholds from the sensor class.

    Without given densities they are estimated as ``std(block means) *
    sqrt(block)``: exact for white noise, and conservative for a base that
    rocks (an oscillating angle averages out like ``1/T``, faster than the
    ``1/sqrt(T)`` assumed); 20 blocks give the estimate to about ±16 %.

    Returns
    -------
    StationarityReport
        Raise from it with :func:`analytic_alignment` (``check=True``).
    """
    lat = float(lat)
    rows = slice(0, t.size) if rows is None else rows
    w, f, T = mean_rates(t, dtheta, dv, rows)
    block = max(1.0, T / 20.0) if block is None else float(block)
    s = slice(rows.start + 1, rows.stop)
    dts = np.diff(t[rows])[:, None]
    rate = dtheta[s] / dts
    force = dv[s] / dts
    rate_sc = rate.std(axis=0)
    force_sc = force.std(axis=0)
    gb, ab, tb = _block_stats(t, dtheta, dv, rows, block)
    arw_v = _noise(arw, gb, tb, T, rate_sc, dts)
    vrw_v = _noise(vrw, ab, tb, T, force_sc, dts)
    g = float(earth.normal_gravity(lat, alt))
    problems: list[str] = []
    sig_w = float(np.linalg.norm(arw_v)) / math.sqrt(T)
    sig_f = float(np.linalg.norm(vrw_v)) / math.sqrt(T)
    gb_allow = 2 * _U if gyro_bias is None else float(gyro_bias)
    ab_allow = 0.05 if accel_bias is None else float(accel_bias)
    wn, fn = float(np.linalg.norm(w)), float(np.linalg.norm(f))
    lim_w = gb_allow + 5 * sig_w
    if abs(wn - _U) > lim_w and not (level_only and gyro_bias is None):
        problems.append(f"mean angular rate {math.degrees(wn) * 3600:.4g} deg/h differs from the "
                        f"Earth rate {math.degrees(_U) * 3600:.4g} deg/h by more than "
                        f"{math.degrees(lim_w) * 3600:.3g} deg/h (gyro bias allowance + 5 sigma)"
                        ": the base turns (or the gyro bias is larger: give the sensor class)")
    lim_f = ab_allow + 5 * sig_f
    if abs(fn - g) > lim_f:
        problems.append(f"mean specific force {fn:.6g} m/s^2 differs from the local gravity "
                        f"{g:.6g} m/s^2 by more than {lim_f:.3g} m/s^2: the base accelerates "
                        "(or wrong units)")
    dt = float(np.median(dts))
    # 3. block-mean drift against the short-term scatter averaged as white noise: the
    # density seen by 0.25 s blocks (Allan-type successive differences, insensitive to a
    # trend; vibration faster than 4 Hz is already averaged out there)
    m_s = max(2, int(round(0.25 / dt)))
    n_s = (t[rows].size - 1) // m_s
    dens_s = []
    for inc in (dtheta, dv):
        if n_s >= 3:
            blk = inc[s][:n_s * m_s].reshape(n_s, m_s, 3).sum(axis=1) / (m_s * dt)
            dens_s.append(np.diff(blk, axis=0).std(axis=0) / math.sqrt(2) * math.sqrt(m_s * dt))
        else:
            dens_s.append(None)
    for name, sc_blk, dens, floor, unit, skip in (
            ("angular rate", gb, dens_s[0], gb_allow / 2, "rad/s",
             level_only and gyro_bias is None),
            ("specific force", ab, dens_s[1], ab_allow / 2, "m/s^2", False)):
        if skip or dens is None or not np.isfinite(sc_blk).all():
            continue
        lim = scatter_factor * dens / math.sqrt(tb) + floor
        bad = np.flatnonzero(sc_blk > lim)
        if bad.size:
            i = int(bad[0])
            problems.append(f"{tb:.3g} s block-mean {name} drifts by {sc_blk[i]:.3g} {unit} "
                            f"(std) on axis {'xyz'[i]}, above {lim[i]:.3g} {unit} (what noise "
                            "and vibration leave after averaging): the base moves")
    # vibration: per-sample scatter (reported, not refused)
    vib: list[str] = []
    flags = []
    for name, sc, lim_abs, given, unit in (("angular rate", rate_sc, max_rate_scatter, arw,
                                            "rad/s"),
                                           ("specific force", force_sc, max_force_scatter, vrw,
                                            "m/s^2")):
        lim = np.full(3, float(lim_abs))
        if given is not None and scatter_from_noise:
            dens = np.broadcast_to(np.asarray(given, float), (3,))
            lim = np.minimum(lim, np.maximum(scatter_factor * dens / math.sqrt(dt),
                                             1e-12))
        bad = np.flatnonzero(sc > lim)
        flags.append(bool(bad.size))
        if bad.size:
            i = int(bad[0])
            vib.append(f"per-sample {name} scatter {sc[i]:.3g} {unit} on axis "
                       f"{'xyz'[i]} exceeds {lim[i]:.3g} {unit} (sensor noise): the base "
                       "vibrates")
    # 4. given densities: block means against the white-noise σ of a block
    for name, sc, given, unit in (("angular rate", gb, arw, "rad/s"),
                                  ("specific force", ab, vrw, "m/s^2")):
        if given is None or not np.isfinite(sc).all():
            continue
        if name == "angular rate" and level_only and gyro_bias is None:
            continue
        dens = np.broadcast_to(np.asarray(given, float), (3,))
        lim = scatter_factor * dens / math.sqrt(tb)
        bad = np.flatnonzero(sc > lim)
        if bad.size:
            i = int(bad[0])
            problems.append(f"{tb:.3g} s block-mean {name} scatter {sc[i]:.3g} {unit} on axis "
                            f"{'xyz'[i]} exceeds {lim[i]:.3g} {unit} (sensor noise): the base "
                            "sways")
    return StationarityReport(not problems, problems, wn, _U, fn, g, rate_sc, force_sc, gb, ab,
                              arw_v, vrw_v, vib, flags[0], flags[1])


def _noise(given: ArrayLike | None, block_sc: NDArray, tb: float, T: float, sample_sc: NDArray,
           dts: NDArray) -> NDArray:
    """Noise density per axis: given, else from the 1 s block means (else the samples)."""
    if given is not None:
        v = np.broadcast_to(np.asarray(given, dtype=float), (3,)).copy()
        if not (np.isfinite(v).all() and (v >= 0).all()):
            raise InputError("noise densities must be finite and >= 0", column="arw/vrw")
        return v
    if np.isfinite(block_sc).all():
        return block_sc * math.sqrt(tb)
    return sample_sc * math.sqrt(float(np.median(dts)))
