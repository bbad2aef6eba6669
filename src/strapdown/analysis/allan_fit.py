"""The IEEE Std 952-1997 (Annex C) noise terms of an Allan deviation curve.

:func:`fit_noise_terms` fits the quantization, white (ARW/VRW), bias instability, rate
random walk and rate ramp terms to the output of
:func:`strapdown.analysis.allan_variance.allan_deviation`, and reports them in SI and
catalogue units.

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
from collections.abc import Mapping, Sequence
from typing import Any, Literal

import numpy as np
import pandas as pd

from strapdown.analysis.allan_variance import _sfx
from strapdown.config import G0

__all__ = ["TERMS", "Z_MIN", "fit_noise_terms"]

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
