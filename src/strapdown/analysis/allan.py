"""Allan variance analysis of inertial sensor noise.

Overlapping Allan deviation (computed with :func:`allantools.oadev`), confidence
intervals from the equivalent degrees of freedom, and the identification of
the IEEE Std 952-1997 (Annex C) noise terms from the ADEV curve.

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

Noise terms (IEEE Std 952-1997, Annex C)
----------------------------------------
=======================  ==================  ========  =========================
term                     ADEV                 slope    read at
=======================  ==================  ========  =========================
quantization ``Q``       ``√3 Q / τ``         -1       ``τ = √3`` s on the line
white (ARW/VRW) ``N``    ``N / √τ``           -1/2     ``τ = 1`` s
bias instability ``B``   ``0.664 B``          0        the minimum: ``B = min σ / 0.664``
rate random walk ``K``   ``K √(τ/3)``         +1/2     ``τ = 3`` s
rate ramp ``R``          ``R τ / √2``         +1       ``τ = √2`` s
=======================  ==================  ========  =========================

:func:`fit_noise_terms` fits ``σ²(τ) = Σ_k c_k τ^{p_k}`` (``p = -2, -1, 0, 1,
2``) with non-negative ``c_k`` by weighted least squares
(:func:`scipy.optimize.nnls`): each point is weighted by the inverse of the
standard deviation of the estimated variance, ``sqrt(edf / 2) / σ²``, with
``σ²`` first the measured variance and then the fitted one, iteratively
reweighted until the coefficients settle (at most ``_REWEIGHT`` times, in
practice 2-4). Weighting by the measured variance alone favours the points
that happened to fall low and biases the terms low. In scratch runs of a
simulated static STIM300 (flicker floor plus white noise, 10 Hz, the
quantization, white and flat terms fitted; mean of fitted/true over seeds and
axes), the flat term came out -0.8 % at the accelerometer and -23 % at the
gyro from 2-hour records (40 seeds; the gyro floor emerges from the ARW only
near 735 s), and -2.4 % at the gyro from 24-hour records (16 seeds); with the
reweighting, +0.6 % ± 0.3 %, -9 % ± 3 % and +1.1 % ± 1.0 %. The
coefficients give ``Q = sqrt(c/3)``, ``N = sqrt(c)``, ``K = sqrt(3 c)``,
``R = sqrt(2 c)``; the bias instability is reported as ``min σ / 0.664`` at
the minimum of the measured curve (an upper bound, flagged, when the minimum
is at an end of the curve), with the fitted flat term alongside.
Record length: the long-τ terms (rate random walk, rate ramp) rest on the
few clusters at the end of the curve, where a 20-minute record leaves ~10
clusters and an ADEV uncertainty of ±20 % (1 σ); a scatter of the flat part
upwards is then readily fitted as a random walk. Such a term is kept only if
the record resolves it: the relative standard deviation of an ADEV estimate
of ``edf`` degrees of freedom is ``r = 1 / sqrt(2 edf)`` (``σ² edf / σ_true²``
is χ²_edf, variance ``2 edf``), the term raises the fitted ADEV by
``e = 1 / sqrt(1 - share) - 1`` where its share of the fitted variance is
``share``, and it is significant if ``max_τ e / r >= Z_MIN = 3`` (it lifts
the curve by three standard deviations somewhere: the last octave of τ holds
only a few independent estimates, and two standard deviations let one in ten
20-minute white-plus-flicker records through). Otherwise it is dropped
(refit without it; the entry keeps ``coefficient = 0``, ``dropped = True``,
``unsupported_value``), and the fit carries a warning naming the term, the τ
and the number of clusters there.
References: IEEE Std 952-1997 Annex C; El-Sheimy, Hou & Niu, "Analysis and
Modeling of Inertial Sensors Using Allan Variance", IEEE TIM 57(1), 2008;
Riley, NIST SP 1065 (2008).
"""
from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from typing import Any, Literal

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike

from strapdown.config import G0
from strapdown.errors import InputError

__all__ = ["ONE_SIGMA", "TERMS", "Z_MIN", "allan_deviation", "fit_noise_terms", "plot_allan",
           "adev_display_unit",
           "allan_from_file", "write_noise_config"]

#: Probability content of ±1 σ of a normal distribution (default confidence level).
ONE_SIGMA = math.erf(1.0 / math.sqrt(2.0))

#: Noise terms: name -> (power p of τ in σ², coefficient factor f with c = f·value²,
#: read-off τ [s]).
TERMS: dict[str, tuple[int, float, float | None]] = {
    "quantization": (-2, 3.0, math.sqrt(3.0)),
    "white": (-1, 1.0, 1.0),
    "bias_instability": (0, 0.664 ** 2, None),
    "random_walk": (1, 1.0 / 3.0, 3.0),
    "ramp": (2, 0.5, math.sqrt(2.0)),
}
_DEFAULT_TERMS = tuple(TERMS)
_B_FACTOR = 0.664
_REWEIGHT = 10  # at most this many refits with weights from the fitted variance
#: Long-τ terms checked against the record length (module notes, "Record length").
_LONG_TERMS = ("random_walk", "ramp")
#: Significance (in ADEV standard deviations) a long-τ term needs to be kept.
Z_MIN = 3.0
_TERM_TEXT = {"quantization": "quantization noise", "white": "white noise",
              "bias_instability": "bias instability", "random_walk": "rate random walk",
              "ramp": "rate ramp"}

_RAD2DEG = 180.0 / math.pi
# (SI unit, catalogue unit, factor SI -> catalogue) per sensor and term
_UNITS: dict[str, dict[str, tuple[str, str, float]]] = {
    "gyro": {
        "quantization": ("rad", "arcsec", _RAD2DEG * 3600.0),
        "white": ("rad/s/sqrt(Hz)", "deg/sqrt(h)", _RAD2DEG * 60.0),
        "bias_instability": ("rad/s", "deg/h", _RAD2DEG * 3600.0),
        "random_walk": ("rad/s/sqrt(s)", "deg/h/sqrt(h)", _RAD2DEG * 3600.0 * 60.0),
        "ramp": ("rad/s^2", "deg/h^2", _RAD2DEG * 3600.0 ** 2),
    },
    "accel": {
        "quantization": ("m/s", "m/s", 1.0),
        "white": ("m/s^2/sqrt(Hz)", "m/s/sqrt(h)", 60.0),
        "bias_instability": ("m/s^2", "ug", 1e6 / G0),
        "random_walk": ("m/s^2/sqrt(s)", "ug/sqrt(h)", 1e6 / G0 * 60.0),
        "ramp": ("m/s^3", "ug/h", 1e6 / G0 * 3600.0),
    },
}
_GENERIC = {
    "quantization": "u*s", "white": "u/sqrt(Hz)", "bias_instability": "u",
    "random_walk": "u/sqrt(s)", "ramp": "u/s",
}
_DATA_UNIT = {"gyro": "rad/s", "accel": "m/s^2", None: "u"}


# ----------------------------------------------------------------------------- ADEV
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


# ----------------------------------------------------------------------------- fit
def _df_axes(df: pd.DataFrame) -> list[str]:
    axes = df.attrs.get("axes")
    if axes:
        return list(axes)
    found = [c[len("adev"):].lstrip("_") for c in df.columns if str(c).startswith("adev")]
    if not found:
        raise ValueError("the DataFrame has no 'adev' column; expected the output of "
                         "allan_deviation")
    return found


def _term_significance(share: np.ndarray, edf: np.ndarray) -> tuple[float, int]:
    """``(max_τ e / r, index of that τ)``: how many ADEV standard deviations a term
    lifts the fitted curve (module notes, "Record length")."""
    with np.errstate(divide="ignore", invalid="ignore"):
        lift = 1.0 / np.sqrt(np.clip(1.0 - share, 0.0, None)) - 1.0
        z = lift * np.sqrt(2.0 * edf)
    z = np.where(np.isfinite(z) | (share >= 1.0), z, 0.0)
    i = int(np.argmax(z))
    return float(z[i]), i


def _fit_axis(tau: np.ndarray, adev: np.ndarray, edf: np.ndarray, terms: Sequence[str],
              sensor: str | None, clusters: np.ndarray | None = None) -> dict[str, Any]:
    """Fit, then drop the long-τ terms the record does not resolve and refit."""
    ok = np.isfinite(adev) & (adev > 0) & np.isfinite(edf) & (edf > 0)
    if clusters is not None:
        clusters = clusters[ok]
    terms = tuple(terms)
    fit = _fit_axis_once(tau, adev, edf, terms, sensor)
    dropped: dict[str, dict[str, Any]] = {}
    warnings: list[str] = []
    while True:
        weak = []
        tau_ok, edf_ok = tau[ok], edf[ok]
        for name in terms:
            entry = fit["terms"][name]
            if name not in _LONG_TERMS or entry["coefficient"] <= 0:
                continue
            z, i = _term_significance(np.asarray(entry.pop("_share")), edf_ok)
            entry["significance"] = z
            if z < Z_MIN:
                weak.append((z, name, i))
        for entry in fit["terms"].values():
            entry.pop("_share", None)
        if not weak:
            break
        z, name, i = min(weak)
        entry = fit["terms"][name]
        n_cl = None if clusters is None else int(clusters[i])
        where = f"tau = {float(tau_ok[i]):.4g} s" + (
            f" with {n_cl} non-overlapping clusters" if n_cl is not None else "")
        val = entry.get("catalogue")
        unit = entry.get("catalogue_unit") if val is not None else entry["unit"]
        val = entry["value"] if val is None else val
        warnings.append(
            f"{_TERM_TEXT[name]} {val:.4g} {unit} not resolved by the record: it lifts the "
            f"ADEV by {z:.2f} standard deviations at most (at {where}, "
            f"±{100.0 / math.sqrt(2.0 * float(edf_ok[i])):.0f} % 1-sigma), fewer than "
            f"{Z_MIN:g}; dropped (record too short to identify it)")
        dropped[name] = {"coefficient": 0.0, "power": entry["power"], "value": 0.0,
                         "tau_read": entry["tau_read"], "tau_dominant": None, "share": 0.0,
                         "unit": entry["unit"],
                         "catalogue": None if entry.get("catalogue") is None else 0.0,
                         "catalogue_unit": entry.get("catalogue_unit"), "dropped": True,
                         "significance": z, "unsupported_value": entry["value"],
                         "unsupported_catalogue": entry.get("catalogue"),
                         "tau_checked": float(tau_ok[i]), "n_clusters": n_cl}
        kept = tuple(t for t in terms if t not in dropped)
        fit = _fit_axis_once(tau, adev, edf, kept, sensor)
        terms = kept
    fit["terms"] = {name: (dropped[name] if name in dropped else fit["terms"][name])
                    for name in _ordered(fit["terms"], dropped)}
    fit["warnings"] = warnings
    return fit


def _ordered(kept: Mapping[str, Any], dropped: Mapping[str, Any]) -> list[str]:
    return [t for t in TERMS if t in kept or t in dropped]


def _fit_axis_once(tau: np.ndarray, adev: np.ndarray, edf: np.ndarray, terms: Sequence[str],
                   sensor: str | None) -> dict[str, Any]:
    from scipy.optimize import nnls

    ok = np.isfinite(adev) & (adev > 0) & np.isfinite(edf) & (edf > 0)
    tau, adev, edf = tau[ok], adev[ok], edf[ok]
    if tau.size == 0:
        raise ValueError("no positive finite ADEV values to fit")
    powers = np.array([TERMS[t][0] for t in terms], dtype=np.float64)
    var = adev ** 2
    basis = tau[:, None] ** powers[None, :]

    def solve(ref: np.ndarray) -> np.ndarray:
        w = np.sqrt(edf / 2.0) / ref
        a = basis * w[:, None]
        scale = np.linalg.norm(a, axis=0)
        scale[scale == 0] = 1.0
        x, _ = nnls(a / scale, var * w)
        return x / scale

    coef = solve(var)             # weights from the measured variance, then
    for _ in range(_REWEIGHT):    # from the fitted one (removes the low bias)
        fitted = basis @ coef
        if not np.all(fitted > 0):
            break
        new = solve(fitted)
        done = np.allclose(new, coef, rtol=1e-10, atol=0.0)
        coef = new
        if done:
            break
    model = basis * coef[None, :]
    total = model.sum(axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        resid = 0.5 * np.log10(total / var)
        share = model / total[:, None]
    rms = float(np.sqrt(np.nanmean(resid ** 2))) if np.all(total > 0) else math.inf

    units = _UNITS.get(sensor or "", None)
    out_terms: dict[str, Any] = {}
    for j, name in enumerate(terms):
        power, factor, tau_read = TERMS[name]
        value = math.sqrt(coef[j] / factor)
        entry: dict[str, Any] = {"coefficient": float(coef[j]), "power": int(power)}
        dominant = np.flatnonzero(share[:, j] > 0.5) if coef[j] > 0 else np.array([], int)
        entry["tau_dominant"] = ([float(tau[dominant[0]]), float(tau[dominant[-1]])]
                                 if dominant.size else None)
        entry["share"] = float(np.nanmax(share[:, j])) if coef[j] > 0 else 0.0
        entry["_share"] = np.nan_to_num(share[:, j])
        if name == "bias_instability":
            i_min = int(np.argmin(adev))
            entry["fit_value"] = value
            value = float(adev[i_min] / _B_FACTOR)
            tau_read = float(tau[i_min])
            entry["bound"] = "upper" if i_min in (0, tau.size - 1) else None
        entry["value"] = float(value)
        entry["tau_read"] = float(tau_read)
        if units is not None:
            si, cat, f = units[name]
            entry.update(unit=si, catalogue=float(value * f), catalogue_unit=cat)
            if "fit_value" in entry:
                entry["fit_catalogue"] = float(entry["fit_value"] * f)
        else:
            entry.update(unit=_GENERIC[name], catalogue=None, catalogue_unit=None)
        out_terms[name] = entry
    return {"sensor": sensor, "unit": _DATA_UNIT.get(sensor, "u"), "terms": out_terms,
            "rms_log_residual": rms, "tau_range": [float(tau[0]), float(tau[-1])]}


def fit_noise_terms(adev_df: pd.DataFrame,
                    terms: Sequence[str] = _DEFAULT_TERMS, *, axis: str | None = None,
                    sensor: Literal["gyro", "accel"] | None = None,
                    tau_range: tuple[float, float] | None = None) -> dict[str, Any]:
    """Fit the IEEE-952 noise terms to an Allan deviation curve.

    Parameters
    ----------
    adev_df
        Output of :func:`allan_deviation` (``tau``, ``adev*``, and ``edf*``
        or ``n_clusters`` for the weights).
    terms
        Subset of ``"quantization", "white", "bias_instability",
        "random_walk", "ramp"``.
    axis
        Axis suffix to fit (``"x"`` ...); default: the only axis, or all.
    sensor
        ``"gyro"`` or ``"accel"`` for catalogue units (default
        ``adev_df.attrs["sensor"]``); ``None``: SI only, with the data unit
        written ``u``.
    tau_range
        Use only ``lo <= tau <= hi`` [s].

    Returns
    -------
    dict
        For one axis: ``{"sensor", "unit" (data unit), "terms": {name:
        {"value" (SI), "unit", "catalogue", "catalogue_unit", "tau_read" (τ
        where the value is read: √3, 1, 3, √2 s on the fitted lines, the ADEV
        minimum for B), "tau_dominant" ([lo, hi] of the measured τ where the
        term is over half of the fitted variance, or None), "share" (its
        largest fraction), "coefficient", "power" (σ² = c τ^p)}},
        "rms_log_residual" (rms of log10 fitted/measured ADEV), "tau_range"}``;
        the bias instability also has ``fit_value`` (from the flat fitted
        term) and ``bound`` (``"upper"`` if the minimum is at an end of the
        curve). The long-τ terms (random walk, ramp) that were fitted carry
        ``significance`` (ADEV standard deviations by which they lift the
        curve); one below :data:`Z_MIN` is dropped (refit without it) and its
        entry has ``coefficient = 0``, ``dropped = True``,
        ``unsupported_value``/``unsupported_catalogue`` (the value it had),
        ``tau_checked`` and ``n_clusters`` there; ``"warnings"`` lists them
        as text (module notes, "Record length"). For several axes:
        ``{axis: <that dict>}``.
    """
    terms = tuple(terms)
    unknown = [t for t in terms if t not in TERMS]
    if unknown or not terms:
        raise ValueError(f"unknown noise term {unknown[0] if unknown else None!r}; expected "
                         f"some of {', '.join(TERMS)}")
    sensor = sensor if sensor is not None else adev_df.attrs.get("sensor")
    if sensor not in (None, "gyro", "accel"):
        raise ValueError(f"sensor must be 'gyro', 'accel' or None, got {sensor!r}")
    axes = _df_axes(adev_df)
    if axis is not None and axis not in axes:
        raise ValueError(f"axis {axis!r} not in {axes}")
    tau = adev_df["tau"].to_numpy(dtype=np.float64)
    sel = np.ones(tau.size, dtype=bool)
    if tau_range is not None:
        sel = (tau >= tau_range[0]) & (tau <= tau_range[1])
    result = {}
    for name in ([axis] if axis is not None else axes):
        s = _sfx(name)
        adev = adev_df[f"adev{s}"].to_numpy(dtype=np.float64)
        if f"edf{s}" in adev_df.columns:
            edf = adev_df[f"edf{s}"].to_numpy(dtype=np.float64)
        elif "n_clusters" in adev_df.columns:
            edf = adev_df["n_clusters"].to_numpy(dtype=np.float64)
        else:
            edf = np.ones(tau.size)
        clusters = (adev_df["n_clusters"].to_numpy(dtype=np.float64)[sel]
                    if "n_clusters" in adev_df.columns else None)
        result[name] = _fit_axis(tau[sel], adev[sel], edf[sel], terms, sensor, clusters)
    if axis is not None or len(axes) == 1:
        return result[axis if axis is not None else axes[0]]
    return result


def _model(fit_axis: Mapping[str, Any], tau: np.ndarray, only: str | None = None) -> np.ndarray:
    var = np.zeros_like(tau)
    for name, entry in fit_axis["terms"].items():
        if only is None or name == only:
            var += entry["coefficient"] * tau ** entry["power"]
    return np.sqrt(var)


# ----------------------------------------------------------------------------- plot
def adev_display_unit(sensor: str | None) -> tuple[str, float]:
    """``(unit, factor SI -> unit)`` of the ADEV axis: the catalogue unit of a rate.

    ``deg/h`` for gyros, ``ug`` for accelerometers (the units of the bias
    instability in the text output), the data unit otherwise.
    """
    units = _UNITS.get(sensor or "")
    if units is None:
        return _DATA_UNIT.get(sensor, "u"), 1.0
    _, cat, factor = units["bias_instability"]
    return cat, factor


def plot_allan(adev_df: pd.DataFrame, fit: Mapping[str, Any] | None = None, *,
               ax=None, title: str | None = None, unit: str | None = None,
               catalogue: bool = True):
    """Log-log Allan deviation plot with confidence error bars and fitted lines.

    Parameters
    ----------
    adev_df
        Output of :func:`allan_deviation`.
    fit
        Output of :func:`fit_noise_terms` (one axis or a dict by axis): the
        fitted total is drawn dashed, each term that reaches 5 % of the fitted
        variance somewhere in the data range dotted.
    ax
        Matplotlib axes to draw into (default: a new figure).
    title, unit
        Title and ADEV unit label (default from ``attrs["sensor"]``).
    catalogue
        Plot the ADEV in the catalogue unit of the text output
        (:func:`adev_display_unit`: ``deg/h`` for gyros, ``ug`` for
        accelerometers; default) instead of the SI data unit.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure

    if ax is None:
        fig = Figure(figsize=(7.0, 5.0), layout="constrained")
        ax = fig.add_subplot()
    else:
        fig = ax.figure
    axes = _df_axes(adev_df)
    tau = adev_df["tau"].to_numpy(dtype=np.float64)
    fits: dict[str, Any] = {}
    if fit is not None:
        fits = {axes[0]: fit} if "terms" in fit else dict(fit)
    dense = np.logspace(np.log10(tau[0]), np.log10(tau[-1]), 200) if tau.size else tau
    sensor = adev_df.attrs.get("sensor")
    if sensor is None and fits:
        sensor = next(iter(fits.values())).get("sensor")
    shown, k = adev_display_unit(sensor) if catalogue else (_DATA_UNIT.get(sensor, "u"), 1.0)
    for i, name in enumerate(axes):
        s = _sfx(name)
        adev = adev_df[f"adev{s}"].to_numpy(dtype=np.float64)
        color = f"C{i}"
        yerr = None
        if f"lower{s}" in adev_df.columns:
            yerr = k * np.vstack([adev - adev_df[f"lower{s}"].to_numpy(),
                                  adev_df[f"upper{s}"].to_numpy() - adev])
        ax.errorbar(tau, k * adev, yerr=yerr, fmt="o", ms=3, color=color, capsize=2, lw=1,
                    label=name or "ADEV")
        if name in fits:
            ax.plot(dense, k * _model(fits[name], dense), "--", color=color, lw=1.2,
                    label=f"fit {name}".strip())
            for term, entry in fits[name]["terms"].items():
                if entry["coefficient"] > 0 and entry["share"] >= 0.05:   # terms that matter
                    ax.plot(dense, k * _model(fits[name], dense, term), ":", color=color,
                            lw=0.9, alpha=0.8)
                    if len(axes) == 1:
                        j = len(dense) // 2
                        ax.annotate(term.replace("_", " "), (dense[j], k * _model(
                                    fits[name], dense[j:j + 1], term)[0]), fontsize=7,
                                    color=color)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("cluster time τ [s]")
    ax.set_ylabel(f"Allan deviation [{unit or shown}]")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    if title:
        ax.set_title(title)
    return fig


# ----------------------------------------------------------------------------- files
def _json(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {str(k): _json(v) for k, v in value.items()}
    if isinstance(value, (list, tuple, np.ndarray)):
        return [_json(v) for v in value]
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        v = float(value)
        return v if math.isfinite(v) else None
    return value


def _select_columns(columns: Sequence[str] | str | None, kind: str) -> list[tuple[str, int]]:
    """(output name, column index 0..5) of the requested IMU columns."""
    from strapdown.io.imu_csv import INCREMENT_COLUMNS, RATE_COLUMNS

    own = RATE_COLUMNS if kind == "rates" else INCREMENT_COLUMNS
    if columns is None:
        return [(c, i) for i, c in enumerate(own)]
    if isinstance(columns, str):
        columns = [c.strip() for c in columns.split(",") if c.strip()]
    chosen: list[tuple[str, int]] = []
    for c in columns:
        if c in ("gyro", "dtheta"):
            idx = [0, 1, 2]
        elif c in ("accel", "dv"):
            idx = [3, 4, 5]
        elif c in RATE_COLUMNS:
            idx = [RATE_COLUMNS.index(c)]
        elif c in INCREMENT_COLUMNS:
            idx = [INCREMENT_COLUMNS.index(c)]
        else:
            raise InputError(f"unknown IMU column '{c}'; expected gyro, accel or one of "
                             f"{', '.join(own)}", column=c)
        chosen += [(own[i], i) for i in idx if (own[i], i) not in chosen]
    return chosen


def _save_figure(fig, path: str | os.PathLike) -> str:
    """Write a figure atomically (:func:`strapdown.io.atomic.save_figure`: temporary
    file in the same folder, then rename; a folder, a missing folder or an extension
    other than .png/.pdf/.svg is an error naming ``--plot``)."""
    from strapdown.io.atomic import save_figure
    return save_figure(fig, path, dpi=120)


#: Fewest samples of an Allan analysis with a fit: one decade of τ (1 to 10 samples
#: per cluster) with 9 non-overlapping clusters at its long end.
MIN_SAMPLES_FIT = 90
#: Fewest samples of an Allan deviation without a fit (one cluster time).
MIN_SAMPLES = 3


def _check_length(name: str, imu, fit: bool) -> None:
    """One-line error naming the file, its number of rows and the minimum needed."""
    rows = len(imu.t)
    used = rows - 1 if imu.kind == "increments" else rows
    need = MIN_SAMPLES_FIT if fit else MIN_SAMPLES
    if used < need:
        extra = (f" ({used} increments: the first row's is not used)"
                 if imu.kind == "increments" else "")
        why = ("one decade of cluster times with 9 clusters at the longest" if fit
               else "two clusters")
        need_rows = need + (1 if imu.kind == "increments" else 0)
        raise InputError(f"{rows} data rows{extra}; the Allan analysis needs at least "
                         f"{need_rows} ({why})", file=name)


def allan_from_file(path: str | os.PathLike, rate: float | None = None,
                    columns: Sequence[str] | str | None = None, *, imu_axes: str | None = None,
                    taus: str | ArrayLike = "auto",
                    terms: Sequence[str] = _DEFAULT_TERMS, fit: bool = True,
                    plot: str | os.PathLike | None = None,
                    allow_gaps: bool = False) -> dict[str, Any]:
    """Allan deviation and noise terms of every axis of an IMU CSV file (JSON-ready).

    Backs ``strapdown allan FILE --rate HZ [--plot PNG] --json``.

    Parameters
    ----------
    path
        IMU record in any format of :func:`strapdown.io.load.load_imu` (CSV, Parquet,
        PSINS, KF-GINS, UBX ESF, .mat, ROS bag).
        For increments the first row (whose increment is not used) is
        dropped.
    rate
        Sampling rate [Hz]; default ``1 / median(diff(t))`` from the file.
    columns
        Columns to analyse: names of either set (``gyro_x`` or ``dtheta_x``
        ...), ``gyro`` / ``accel`` for three axes, a comma-separated string;
        default all six.
    imu_axes, allow_gaps
        Passed to :func:`~strapdown.io.load.load_imu`.
    taus, terms, fit
        Cluster times (:func:`allan_deviation`), noise terms and whether to fit
        them (:func:`fit_noise_terms`).
    plot
        Write the log-log figure (one panel per sensor, with the fits) to this
        image file (PNG by extension), atomically.

    Returns
    -------
    dict
        Plain Python numbers, lists and dicts (NaN as None)::

            {"file", "kind", "imu_axes", "n_samples", "duration" [s], "rate" [Hz],
             "rate_source": "given" | "file", "dt_spread": max |dt - median| / median,
             "ci": confidence level, "plot": image path or None,
             "axes": {column: {"sensor", "axis", "unit", "tau", "adev", "lower",
                               "upper", "edf", "alpha", "n_clusters",
                               "rms_log_residual", "fit_tau_range"}},
             "fit": {sensor: {axis: {term: {"value", "unit", "catalogue",
                                            "catalogue_unit", "tau_read", ...}}}},
             "warnings": [text, ...]}

        ``warnings`` names every long-τ term dropped because the record is
        too short to resolve it (:func:`fit_noise_terms`, module notes).

        ``column`` is the file's column name (``gyro_x`` or ``dtheta_x`` ...),
        ``sensor`` is ``gyro`` or ``accel``, ``axis`` ``x``, ``y`` or ``z``;
        the term entries are those of :func:`fit_noise_terms`. ``fit`` is
        empty when ``fit=False``.

    Raises
    ------
    InputError
        From the reader (naming file, line, column), an unknown column, a
        rate that is not positive, an unwritable plot path, fewer than
        :data:`MIN_SAMPLES_FIT` samples (:data:`MIN_SAMPLES` with ``fit=False``).
    """
    from strapdown.io.load import ImuOptions, load_imu

    name = os.fspath(path)
    imu = load_imu(path, ImuOptions(axes=imu_axes, allow_gaps=allow_gaps))
    _check_length(name, imu, fit)
    t = imu.t
    values = np.hstack((imu.gyro, imu.accel))
    if imu.kind == "increments":
        t, values = t[1:], values[1:]
    dt = np.diff(imu.t)
    med = float(np.median(dt))
    spread = float(np.max(np.abs(dt - med)) / med)
    if rate is None:
        rate_used, source = 1.0 / med, "file"
    else:
        rate_used, source = float(rate), "given"
        if not (math.isfinite(rate_used) and rate_used > 0.0):
            raise InputError(f"rate must be a positive number of Hz, got {rate!r}",
                             column="--rate")
    chosen = _select_columns(columns, imu.kind)
    result: dict[str, Any] = {
        "file": name, "kind": imu.kind, "imu_axes": imu.imu_axes, "n_samples": int(len(t)),
        "duration": float(len(t) / rate_used), "rate": rate_used, "rate_source": source,
        "dt_spread": spread, "ci": ONE_SIGMA, "plot": None, "axes": {}, "fit": {},
        "warnings": []}
    groups: dict[str, list[tuple[str, int]]] = {}
    for col, i in chosen:
        groups.setdefault("gyro" if i < 3 else "accel", []).append((col, i))
    frames: list[tuple[str, pd.DataFrame, Any]] = []
    for sensor, cols in groups.items():
        adev = allan_deviation(values[:, [i for _, i in cols]], rate_used, imu.kind, taus,
                               axes=[c for c, _ in cols], sensor=sensor)
        fits: dict[str, Any] = {}
        for col, i in cols:
            s = _sfx(col)
            axis = "xyz"[i % 3]
            entry: dict[str, Any] = {
                "sensor": sensor, "axis": axis, "unit": _DATA_UNIT[sensor],
                "tau": adev["tau"].to_numpy(), "adev": adev[f"adev{s}"].to_numpy(),
                "lower": adev[f"lower{s}"].to_numpy(), "upper": adev[f"upper{s}"].to_numpy(),
                "edf": adev[f"edf{s}"].to_numpy(), "alpha": adev[f"alpha{s}"].to_numpy(),
                "n_clusters": adev["n_clusters"].to_numpy()}
            if fit:
                f = fit_noise_terms(adev, terms, axis=col, sensor=sensor)
                fits[col] = f
                entry.update(rms_log_residual=f["rms_log_residual"],
                             fit_tau_range=f["tau_range"])
                result["fit"].setdefault(sensor, {})[axis] = f["terms"]
                result["warnings"] += [f"{os.path.basename(name)}: {col}: {w}"
                                       for w in f["warnings"]]
            result["axes"][col] = entry
        frames.append((sensor, adev, fits or None))
    if plot is not None:
        from matplotlib.figure import Figure

        fig = Figure(figsize=(7.0, 4.0 * len(frames)), layout="constrained")
        for k, (sensor, adev, fits) in enumerate(frames):
            plot_allan(adev, fits, ax=fig.add_subplot(len(frames), 1, k + 1),
                       title=f"{os.path.basename(name)}: {sensor}")
        result["plot"] = _save_figure(fig, plot)
    return _json(result)


def write_noise_config(result: Mapping[str, Any], path: str | os.PathLike) -> dict[str, Any]:
    """Write the INS/GNSS filter noise mapped from an Allan fit as an ``[integration]`` table.

    Backs ``strapdown allan FILE --emit-config OUT.toml``: the result of
    :func:`allan_from_file` (all six columns, fitted) is mapped by
    :func:`strapdown.estimation.sensor_noise.noise_from_allan` (white noise and
    bias random walk whose Allan variance covers the fitted curve; turn-on bias
    assumed, see there) and written atomically as TOML
    (:meth:`~strapdown.estimation.sensor_noise.SensorNoise.to_toml`), readable by
    ``strapdown navigate --config``.

    Returns
    -------
    dict
        ``{"file": path, "table": {key: "value unit"}, "si": {IntegrationConfig key:
        value}, "source", "notes"}`` (JSON-ready).

    Raises
    ------
    ValueError
        No fit or a sensor missing from ``result``.
    InputError
        ``path`` cannot be written (missing or read-only folder, a folder by that
        name): the message names ``path``.
    """
    from strapdown.estimation.sensor_noise import noise_from_allan

    from strapdown.io.atomic import atomic_path

    noise = noise_from_allan(result)
    target = os.fspath(path)
    with atomic_path(target) as tmp:     # an OSError names ``path``, not the temporary file
        tmp.write_text(noise.to_toml(), encoding="utf-8")
    return _json({"file": target, "table": noise.to_table(), "si": noise.config_kwargs(),
                  "source": noise.source, "notes": noise.notes})
