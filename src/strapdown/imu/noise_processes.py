r"""Bias-instability noise processes: Gauss–Markov Allan variance and the flicker design.

The in-run bias instability of a sensor triad (:class:`strapdown.imu.triad.TriadErrors`)
is flicker (1/f) noise realized as a sum of first-order Gauss–Markov processes, or a
single Gauss–Markov process. This module holds their closed-form Allan variance
(:func:`gauss_markov_allan_variance`), the design of the flicker components
(:func:`flicker_components`) and the constants that relate a catalogue bias
instability ``B`` to an Allan deviation (:data:`FLICKER_FLOOR`, :data:`GM_ALLAN_PEAK`,
:data:`GM_ALLAN_PEAK_TAU`).

Catalogue "bias instability" and the Allan deviation
----------------------------------------------------
The configuration key ``bias_instability`` is the IEEE-952 bias instability
``B`` (IEEE Std 952-1997 Annex C): flicker (1/f) rate noise, whose Allan
deviation is the flat floor ``σ_A = 0.664 B`` (:data:`FLICKER_FLOOR`;
exactly ``sqrt(2 ln 2 / π) B``), the value an Allan analysis returns as
``min σ / 0.664`` or as the flat term of a fit
(:func:`strapdown.analysis.allan_fit.fit_noise_terms`). A datasheet that quotes
the minimum of its Allan curve itself (some do) corresponds to
``B = minimum / 0.664``. The default model (``bias_instability_model =
"flicker"``) realizes that floor over ``bias_instability_range`` with the GM
components above; their summed Allan variance, from the closed form of one
GM process (e.g. IEEE Std 952-1997 annex C)::

    σ_A²(T) = σ² (τ/T)² (2 T/τ - 3 + 4 e^{-T/τ} - e^{-2T/τ})

(:func:`gauss_markov_allan_variance`), is ``(0.664 B)²`` within 4e-5
relative in ADEV over the default range, and their one-sided PSD
``Σ 4 σ_q² τ_q / (1 + (2π f τ_q)²)`` is the flicker ``h₋₁/f`` with
``h₋₁ = (0.664 B)² / (2 ln 2)`` to 0.1 % for ``3/(2π t_max) <= f <=
0.3/(2π t_min)``. Below ``t_min`` the floor falls off as ``√T`` (hidden by
the white noise for every preset), above ``t_max`` as ``1/√T`` (the bias
stays bounded, σ ``2.37 B`` for the default range).

With ``bias_instability_model = "gauss_markov"`` and a
``bias_correlation_time`` τ, ``B`` is instead one GM process whose Allan
deviation peaks at the same level, ``0.664 B``, at ``T* = GM_ALLAN_PEAK_TAU
τ = 1.892618 τ``::

    σ_GM = 0.664 B / GM_ALLAN_PEAK        GM_ALLAN_PEAK = 0.617364...

A single GM has no floor — its curve rises as ``√T`` and falls as ``1/√T``
around ``T*`` — so an Allan analysis of it recovers ``B`` only at ``T*``.

The whole curve of a triad, ``N²/T + σ_A,F²(T) + σ_A,GM²(T) + K² T/3 +
Q²/(4 T²)`` (white, flicker, GM, random walk, quantization with carried
residual), is :meth:`~strapdown.imu.triad.TriadErrors.allan_deviation`; compare an
Allan analysis with it rather than with ``0.664 B`` alone wherever the white noise is
not negligible (the floor appears only for ``T > (N / 0.664 B)²``: 735 s for the
STIM300 gyro, 12.8 s for its accelerometers).

References
----------
IEEE Std 952-1997 (gyro noise terms, Allan variance, Annex C). Keshner, "1/f noise",
Proc. IEEE 70(3), 1982 (sums of Lorentzians).
"""
from __future__ import annotations

import math
from functools import lru_cache
from typing import Any

import numpy as np

__all__ = [
    "FLICKER_FLOOR",
    "FLICKER_RANGE",
    "FLICKER_PER_DECADE",
    "FLICKER_STEP_RATIO",
    "GM_ALLAN_PEAK",
    "GM_ALLAN_PEAK_TAU",
    "gauss_markov_allan_variance",
    "flicker_components",
]

#: Peak of the Allan deviation of a first-order Gauss–Markov process, in units of its σ.
GM_ALLAN_PEAK = 0.6173642831444414
#: Averaging time of that peak, in units of the correlation time τ.
GM_ALLAN_PEAK_TAU = 1.892617863485724
#: Allan-deviation floor of flicker (1/f) rate noise in units of the bias instability ``B``
#: (IEEE Std 952-1997 Annex C: ``σ = 0.664 B``; exactly ``sqrt(2 ln 2 / π) = 0.66428``, the
#: rounded value is the one :mod:`strapdown.analysis.allan` inverts).
FLICKER_FLOOR = 0.664
#: Default averaging-time range [s] over which the flicker model's Allan deviation is flat.
FLICKER_RANGE = (1.0, 1.0e5)
#: Correlation times of the flicker components per decade.
FLICKER_PER_DECADE = 2
#: A flicker component of correlation time τ is advanced every ``L`` samples, ``L`` the
#: largest power of two with ``L dt <= τ / FLICKER_STEP_RATIO`` (1 if none).
FLICKER_STEP_RATIO = 100.0


def gauss_markov_allan_variance(T: Any, sigma: Any, tau: Any) -> np.ndarray:
    """Allan variance of a first-order Gauss–Markov process.

    ``σ_A²(T) = σ² (τ/T)² (2u - 3 + 4 e^{-u} - e^{-2u})``, ``u = T/τ``;
    for ``τ = inf`` pass the random-walk limit through :meth:`TriadErrors.allan_deviation`.
    Maximum ``(GM_ALLAN_PEAK σ)²`` at ``T = GM_ALLAN_PEAK_TAU τ``.

    Parameters
    ----------
    T
        Averaging time(s) [s].
    sigma, tau
        Stationary standard deviation and correlation time [s] (finite).

    Returns
    -------
    numpy.ndarray
        Allan variance, broadcast over the inputs.
    """
    T = np.asarray(T, dtype=float)
    sigma = np.asarray(sigma, dtype=float)
    tau = np.asarray(tau, dtype=float)
    u = T / tau
    small = u < 1e-3
    us = np.where(small, 1.0, u)
    big = sigma**2 / us**2 * (2 * us - 3 + 4 * np.exp(-us) - np.exp(-2 * us))
    series = sigma**2 * (2.0 / 3.0 * u - 0.5 * u**2)  # small-u expansion
    return np.where(small, series, big)


def _check_range(value: Any, name: str = "bias_instability_range") -> tuple[float, float]:
    try:
        lo, hi = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected two averaging times (t_min, t_max) [s], "
                         f"got {value!r}") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and lo > 0):
        raise ValueError(f"{name}: times must be positive and finite, got ({lo!r}, {hi!r})")
    if not hi >= 10.0 * lo:
        raise ValueError(f"{name}: t_max must be at least 10 t_min, got ({lo!r}, {hi!r})")
    return lo, hi


@lru_cache(maxsize=32)
def _flicker_design(t_min: float, t_max: float) -> tuple[np.ndarray, np.ndarray, float]:
    lo = math.log10(t_min) - 1.0
    hi = math.log10(t_max) + 0.5
    m = int(math.ceil(FLICKER_PER_DECADE * (hi - lo) - 1e-9)) + 1
    tau = 10.0 ** (lo + np.arange(m) / FLICKER_PER_DECADE)
    decades = math.log10(t_max / t_min)
    T = np.logspace(math.log10(t_min), math.log10(t_max), int(math.ceil(40 * decades)) + 1)
    a = gauss_markov_allan_variance(T[:, None], 1.0, tau[None, :]) / FLICKER_FLOOR**2
    from scipy import optimize            # scipy.optimize/signal only where used (0.5 s import)
    x, _ = optimize.nnls(a, np.ones(T.size))
    keep = x > 0
    tau, sigma = tau[keep], np.sqrt(x[keep])
    T = np.logspace(math.log10(t_min), math.log10(t_max), int(math.ceil(400 * decades)) + 1)
    adev = np.sqrt(gauss_markov_allan_variance(T[:, None], 1.0, tau[None, :]) @ sigma**2)
    flatness = float(np.max(np.abs(adev / FLICKER_FLOOR - 1.0)))
    tau.setflags(write=False)
    sigma.setflags(write=False)
    return tau, sigma, flatness


def flicker_components(t_min: float = FLICKER_RANGE[0], t_max: float = FLICKER_RANGE[1]
                       ) -> tuple[np.ndarray, np.ndarray, float]:
    r"""Gauss–Markov components whose summed Allan deviation is the flicker floor ``0.664 B``.

    Flicker (1/f) rate noise has the flat Allan deviation ``0.664 B`` (IEEE
    Std 952-1997 Annex C). It is approximated over the averaging times
    ``t_min <= T <= t_max`` by ``M`` independent first-order Gauss–Markov
    processes with correlation times ``τ_q`` log-spaced at
    ``FLICKER_PER_DECADE`` (2) per decade from ``t_min / 10`` to at least
    ``t_max √10`` — a sum of Lorentzians with equal variance per decade has a
    ``1/f`` spectrum between its corner frequencies (Keshner, Proc. IEEE
    70(3), 1982) — and stationary σ ``σ_q B`` chosen by non-negative least
    squares (:func:`scipy.optimize.nnls`) on the closed-form GM Allan variance
    (:func:`gauss_markov_allan_variance`)::

        Σ_q σ_q² σ_A,GM²(T; 1, τ_q) = 0.664²   for T on a log grid of [t_min, t_max]

    (the residual is relative, in variance). Outside the range the Allan
    deviation falls off, as ``√T`` below ``t_min`` and as ``1/√T`` above
    ``t_max`` (the bias stays bounded: total σ ``B (Σ σ_q²)^{1/2}``).

    Parameters
    ----------
    t_min, t_max
        Averaging-time range [s] of the flat floor (``t_max >= 10 t_min``).

    Returns
    -------
    tau : numpy.ndarray
        ``(M,)`` correlation times [s] (components with zero weight dropped).
    sigma : numpy.ndarray
        ``(M,)`` stationary σ of each component per unit ``B``.
    flatness : float
        ``max |σ_A(T) / (0.664 B) - 1|`` over ``[t_min, t_max]`` (checked on a
        dense grid; about 5e-5 for the default range).
    """
    lo, hi = _check_range((t_min, t_max), "flicker range")
    return _flicker_design(lo, hi)
