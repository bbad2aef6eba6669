"""The overlapping Allan deviation of inertial sensor data, with confidence intervals.

Overlapping Allan deviation (computed with :func:`allantools.oadev`) and confidence
intervals from the equivalent degrees of freedom (:func:`allan_deviation`). The
identification of the IEEE Std 952-1997 (Annex C) noise terms from the curve is in
:mod:`strapdown.analysis.allan_fit`, the plot in :mod:`strapdown.analysis.allan_plot`,
the analysis of a whole IMU file in :mod:`strapdown.analysis.allan`.

Allan deviation
---------------
For samples ``y_k`` of a rate (gyro [rad/s] or accelerometer [m/s²]) at the
interval ``dt = 1/rate``, or increments ``Δ_k = ∫ y dt`` over each interval,
the phase is ``x_k = Σ_{j<=k} Δ_j`` (``x_0 = 0``) and, with the averaging time
``τ = m dt``, the overlapping Allan variance is (NIST SP 1065 eq. 11)::

    σ²(τ) = 1 / (2 τ² (N - 2m)) Σ_{i=1}^{N-2m} (x_{i+2m} - 2 x_{i+m} + x_i)²

with ``N = n + 1`` phase points. Rates are passed to allantools as frequency
data, increments as phase data (their cumulative sum, the mean increment
removed first to keep the sum small; the ADEV is invariant to it); both give
the same ADEV in rate units.

Cluster times: ``taus="auto"`` gives ``points_per_decade`` log-spaced
averaging factors ``m`` from 1 to ``floor(n / 9)`` (so at least 9
non-overlapping clusters at the longest τ; ``max_cluster_fraction`` changes
the 1/9). Explicit ``taus`` are rounded to the nearest multiple of ``dt``.

Confidence intervals: the noise type ``α`` (power-law exponent of the
frequency PSD, ``S_y ∝ f^α``: 2 white phase = quantization, 0 white
frequency = ARW/VRW, -1 flicker = bias instability, -2 random walk) is
identified at each τ by the lag-1 autocorrelation method of Riley & Greenhall
(2004) on the phase decimated by ``m`` (vectorized here; where fewer than 30
decimated points remain, the last identified type is kept). A phase-noise
type (``α = 1, 2``) is not accepted at a longer τ than a frequency-noise type
(``α <= 0``) — its ADEV falls as ``1/τ``, faster than that of any frequency
noise (band-limited ones included), so it cannot dominate again — and is
replaced by ``α = 0``: with only ~30 decimated points the lag-1 estimate
occasionally returns ``α = 2`` in a flicker-dominated record, whose Greenhall
edf (~1e5) would make the interval and the fit weight absurd. The equivalent
degrees of freedom are Greenhall's (:func:`allantools.edf_greenhall`,
overlapping ADEV, ``d = 2``) and the interval is the chi-squared one
(:func:`allantools.confidence_interval`; NIST SP 1065 eq. 45):
``σ² edf / χ²_{edf}(1 - p/2) <= σ_true² <= σ² edf / χ²_{edf}(p/2)`` with
``1 - p = ci`` (default 68.3 %).

References: Riley, NIST SP 1065 (2008); Riley & Greenhall, "Power law noise
identification using the lag 1 autocorrelation", 18th EFTF (2004).
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Literal

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike

from strapdown.errors import InputError

__all__ = ["ONE_SIGMA", "allan_deviation"]

#: Probability content of ±1 σ of a normal distribution (default confidence level).
ONE_SIGMA = math.erf(1.0 / math.sqrt(2.0))


def _averaging_factors(n: int, rate: float, taus: str | ArrayLike, points_per_decade: float,
                       max_cluster_fraction: float) -> np.ndarray:
    m_limit = (n - 1) // 2                 # N - 2m >= 2 with N = n + 1 phase points
    if m_limit < 1:
        raise InputError(f"Allan deviation needs at least 3 samples, got {n}")
    if isinstance(taus, str):
        if taus != "auto":
            raise ValueError(f"taus must be 'auto' or an array of cluster times, got {taus!r}")
        if not 0.0 < max_cluster_fraction <= 0.5:
            raise ValueError("max_cluster_fraction must be in (0, 0.5]")
        m_max = max(1, min(m_limit, int(n * max_cluster_fraction)))
        decades = math.log10(m_max)
        num = max(2, int(math.ceil(points_per_decade * decades)) + 1)
        m = np.unique(np.round(np.logspace(0.0, decades, num)).astype(np.int64))
        return m
    tau = np.atleast_1d(np.asarray(taus, dtype=np.float64))
    if tau.ndim != 1 or tau.size == 0 or not np.all(np.isfinite(tau)):
        raise ValueError("taus must be a non-empty 1-D array of finite cluster times [s]")
    m = np.round(tau * rate).astype(np.int64)
    bad = np.flatnonzero((m < 1) | (m > m_limit))
    if bad.size:
        k = int(bad[0])
        raise ValueError(f"cluster time tau = {tau[k]!r} s is outside [{1 / rate!r}, "
                         f"{m_limit / rate!r}] s (1 to {m_limit} samples for {n} samples at "
                         f"{rate!r} Hz)")
    return np.unique(m)


def _noise_id(phase: np.ndarray, m: int, min_points: int = 30) -> int | None:
    """Power-law noise type ``α`` at averaging factor ``m`` by the lag-1 autocorrelation.

    Riley & Greenhall, "Power law noise identification using the lag 1
    autocorrelation", 18th EFTF 2004: the phase decimated by ``m`` (quadratic
    trend removed) is differenced ``d`` times until ``δ = r1 / (1 + r1) < 0.25``
    (``r1`` the lag-1 autocorrelation) or ``d = 2``; then
    ``α = 2 - round(2 δ) - 2 d``, clipped to [-2, 2]. ``None`` when fewer than
    ``min_points`` decimated points remain.
    """
    x = phase[::m]
    if x.size < min_points:
        return None
    k = np.linspace(-1.0, 1.0, x.size)
    x = x - np.polynomial.polynomial.polyval(k, np.polynomial.polynomial.polyfit(k, x, 2))
    d = 0
    while True:
        xc = x - x.mean()
        den = float(np.dot(xc, xc))
        r1 = float(np.dot(xc[:-1], xc[1:])) / den if den > 0.0 else 0.0
        delta = r1 / (1.0 + r1) if r1 > -1.0 else 0.0
        if delta < 0.25 or d >= 2:
            return int(min(2, max(-2, 2 - round(2.0 * delta) - 2 * d)))
        x = np.diff(x)
        d += 1


def _noise_types(phase: np.ndarray, m: np.ndarray) -> np.ndarray:
    """``α`` for every averaging factor; where too few points remain, the last identified.

    Once a frequency-noise type (``α <= 0``) has been identified, phase-noise
    types (``α > 0``) at longer τ are replaced by ``α = 0`` (module notes).
    """
    alpha = np.zeros(m.size, dtype=np.int64)
    last = 0
    fm_seen = False
    for i, mi in enumerate(m):
        a = _noise_id(phase, int(mi))
        last = last if a is None else a
        if fm_seen:
            last = min(last, 0)
        fm_seen = fm_seen or last <= 0
        alpha[i] = last
    return alpha


def _axis_names(k: int, axes: Sequence[str] | None, single: bool) -> list[str]:
    if axes is not None:
        names = [str(a) for a in axes]
        if len(names) != k or len(set(names)) != k:
            raise ValueError(f"axes must be {k} distinct names, got {axes!r}")
        return names
    if single:
        return [""]
    return ["x", "y", "z"] if k == 3 else [str(i) for i in range(k)]


def _sfx(axis: str) -> str:
    return f"_{axis}" if axis else ""


def allan_deviation(data: ArrayLike, rate: float,
                    kind: Literal["rates", "increments"] = "rates",
                    taus: str | ArrayLike = "auto", *, axes: Sequence[str] | None = None,
                    sensor: Literal["gyro", "accel"] | None = None, ci: float = ONE_SIGMA,
                    points_per_decade: float = 10.0,
                    max_cluster_fraction: float = 1.0 / 9.0) -> pd.DataFrame:
    """Overlapping Allan deviation with confidence intervals.

    Parameters
    ----------
    data
        ``(n,)`` or ``(n, k)`` samples at a constant rate: rates (e.g. rad/s,
        m/s²) for ``kind="rates"``, increments (rad, m/s) over each interval
        for ``kind="increments"``.
    rate
        Sampling rate [Hz].
    kind
        ``"rates"`` (passed to allantools as frequency data) or
        ``"increments"`` (their cumulative sum as phase data).
    taus
        ``"auto"`` (log-spaced up to ``n / 9`` samples, see the module notes)
        or cluster times [s] (rounded to multiples of ``1 / rate``; each must
        be within ``[1, (n - 1) // 2]`` samples).
    axes
        Column suffixes, default ``x, y, z`` for 3 columns, ``0, 1, ...``
        otherwise, none for 1-D data.
    sensor
        ``"gyro"`` or ``"accel"``, stored for :func:`fit_noise_terms`
        (catalogue units).
    ci
        Confidence level of the interval (default 0.683, ±1 σ).
    points_per_decade, max_cluster_fraction
        Spacing and upper end of the automatic cluster times.

    Returns
    -------
    pandas.DataFrame
        One row per cluster time: ``tau`` [s], ``m`` (samples per cluster),
        ``n_clusters`` (``n // m``, non-overlapping clusters), ``n_terms``
        (``N - 2m`` overlapping terms), and per axis ``adev`` (rate units),
        ``lower``, ``upper`` (confidence bounds), ``edf`` and ``alpha`` (noise
        type used for the edf), each with the axis suffix (``adev_x`` ...;
        no suffix for 1-D data). ``attrs``: ``rate, kind, n, axes, sensor,
        ci``.

    Raises
    ------
    InputError
        Non-finite data (naming the sample), fewer than 3 samples.
    ValueError
        Bad ``rate``, ``kind``, ``taus`` or ``axes``.
    """
    import allantools

    if kind not in ("rates", "increments"):
        raise ValueError(f"kind must be 'rates' or 'increments', got {kind!r}")
    rate = float(rate)
    if not (math.isfinite(rate) and rate > 0.0):
        raise ValueError(f"rate must be a positive finite number [Hz], got {rate!r}")
    if not 0.0 < ci < 1.0:
        raise ValueError(f"ci must be in (0, 1), got {ci!r}")
    arr = np.asarray(data, dtype=np.float64)
    single = arr.ndim == 1
    if single:
        arr = arr[:, None]
    if arr.ndim != 2:
        raise ValueError(f"data must be (n,) or (n, k), got shape {np.shape(data)}")
    n, k = arr.shape
    bad = np.argwhere(~np.isfinite(arr))
    if bad.size:
        raise InputError(f"sample {int(bad[0, 0])} of column {int(bad[0, 1])} is not finite "
                         f"({arr[bad[0, 0], bad[0, 1]]!r}); the Allan deviation needs "
                         "finite, evenly spaced data")
    names = _axis_names(k, axes, single)
    m = _averaging_factors(n, rate, taus, points_per_decade, max_cluster_fraction)
    tau = m / rate
    n_phase = n + 1
    out: dict[str, np.ndarray] = {"tau": tau, "m": m, "n_clusters": n // m,
                                  "n_terms": n_phase - 2 * m}
    for j, name in enumerate(names):
        col = arr[:, j]
        phase = np.concatenate(([0.0], np.cumsum(col - col.mean())))
        if kind == "rates":
            tau_out, adev, _, _ = allantools.oadev(col, rate=rate, data_type="freq", taus=tau)
        else:
            tau_out, adev, _, _ = allantools.oadev(phase, rate=rate, data_type="phase",
                                                   taus=tau)
        if tau_out.size != tau.size or not np.allclose(tau_out, tau, rtol=1e-9, atol=0.0):
            raise RuntimeError("allantools returned unexpected cluster times")  # pragma: no cover
        alpha = _noise_types(phase, m)
        edf = np.array([allantools.edf_greenhall(int(a), 2, int(mi), n_phase, overlapping=True,
                                                 modified=False)
                        for a, mi in zip(alpha, m)], dtype=np.float64)
        lo = np.empty(tau.size)
        hi = np.empty(tau.size)
        for i in range(tau.size):
            lo[i], hi[i] = allantools.confidence_interval(adev[i], edf[i], ci=ci)
        s = _sfx(name)
        out.update({f"adev{s}": adev, f"lower{s}": lo, f"upper{s}": hi, f"edf{s}": edf,
                    f"alpha{s}": alpha.astype(np.int64)})
    df = pd.DataFrame(out)
    df.attrs.update(rate=rate, kind=kind, n=int(n), axes=names, sensor=sensor, ci=float(ci))
    return df
