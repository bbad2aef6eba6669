r"""Error model of a strapdown IMU: gyro and accelerometer triads at a sensor rate.

Measurement equation
--------------------
For each triad (gyros: input ``w`` = ideal ``omega_ib_b`` [rad/s];
accelerometers: input ``f`` = ideal specific force [m/s²]) and each sensitive
axis ``i`` (thesis §3.5, eq. 3.42-3.43, extended with the error groups of
§3.4; Titterton & Weston 2004 §4.2, §6.2; Groves 2013 §4.4)::

    s_i = e_i . v_i                                 sensed input
          (gyro:  v_i = w,   plus (G f)_i           g-sensitivity)
          (accel: v_i = f + dw/dt x r_i + w x (w x r_i)     size effect)
    s_i <- H(s_i)                                   limited bandwidth (optional)
    y_i = s_i (1 + k_i + k_T,i dT + a_i sgn s_i) + q_i s_i^2      scale factor
          + b_i + b_on,i + b_T,i dT + b_F,i(t) + b_GM,i(t) + b_RW,i(t)   biases
          + white noise
    y_i <- clip(y_i, -range_i, +range_i)            saturation
    output = Q(y_i dt)  (increments) or  Q(y_i dt)/dt  (rates)     quantization

``e_i`` is the row ``i`` of :meth:`TriadErrors.sensitive_axes` (misalignment
plus a general cross-coupling matrix), ``dT = T - T_ref`` the temperature
offset. Everything inside is SI; catalogue units (°/h, °/√h, mg, µg/√Hz,
ppm, arcsec) appear only in configuration tables and presets and are
converted once (:func:`strapdown.config.parse_quantity`).

Misalignment geometry (thesis Fig. 3.7)
---------------------------------------
Each sensitive axis is tilted from its base axis ``u_i`` by a pair of angles
``(alpha_i, beta_i)``. With ``(i, j, k)`` cyclic (x→y→z→x)::

    e_i = cos(beta_i) (cos(alpha_i) u_i + sin(alpha_i) u_j) + sin(beta_i) u_k

i.e. ``alpha_i`` turns axis ``i`` toward the next axis ``j`` (in the i-j
plane), then ``beta_i`` tilts it out of that plane toward the remaining axis
``k``; ``e_i`` is a unit vector exactly. To first order
``s_x = w_x + alpha_x w_y + beta_x w_z``, ``s_y = w_y + alpha_y w_z + beta_y w_x``,
``s_z = w_z + alpha_z w_x + beta_z w_y``. The general 3×3 cross-coupling
matrix ``C`` is added: ``sensitive_axes() = E(alpha, beta) + C``.

Scale factor
------------
Linear ``k`` (dimensionless, e.g. ppm), asymmetry ``a`` (the error is
``k + a`` for positive and ``k - a`` for negative input), quadratic ``q``
[1/(rad/s) or 1/(m/s²)] giving ``q s²``, temperature coefficient ``k_T``
[1/K]. A datasheet non-linearity ``NL`` at input ``x_max`` corresponds to
``q = NL / x_max``.

Stochastic bias terms and their parametrization
-----------------------------------------------
* ``bias``: fixed. ``bias_turn_on``: σ of a random constant drawn once per
  run (per :meth:`ImuModel.apply` call).
* In-run bias instability ``b_F`` (``bias_instability = B``): flicker (1/f)
  noise, the sum of ``M`` independent first-order Gauss–Markov processes per
  axis, correlation times ``τ_q`` two per decade from ``t_min/10`` to
  ``t_max √10`` and σ ``σ_q B`` fitted so that their Allan deviation is flat at
  ``0.664 B`` for ``t_min <= T <= t_max`` (``bias_instability_range``,
  default 1 s … 1e5 s; :func:`flicker_components`; next section). Each
  component is an exact discrete GM sequence (below) on its own grid of nodes
  every ``L_q`` samples, ``L_q`` the largest power of two with
  ``L_q dt <= τ_q / 100`` (1 if none), linear between its nodes: the node
  values are exact, the interpolation drops the component's fluctuation
  within one node interval (variance ``<= σ_q² L_q dt / (2 τ_q) <= 0.5 %``
  of ``σ_q²``), which lowers its Allan variance by at most 25 % at
  ``T = L_q dt``, where that component is below 1 % of the floor, and by
  ``O((L_q dt)² / (τ_q T))`` beyond. For ``M = 14`` components (default
  range) this needs about 0.85 normal draws per axis and sample at 2000 Hz
  instead of 14.
* Gauss–Markov bias ``b_GM`` (``bias_gm_sigma`` or ``bias_gm_driving`` with
  ``bias_correlation_time``, or ``bias_instability`` with
  ``bias_instability_model = "gauss_markov"``): one first-order process per
  axis, advanced every sample, with stationary σ ``gm_sigma``, correlation
  time ``gm_tau`` and driving-noise intensity ``q = gm_driving² = 2 σ² / τ``::

      db/dt = -b/τ + gm_driving · n(t),   E[n(t) n(t')] = δ(t - t')

  exact discrete form ``b_{k+1} = φ b_k + c w_k`` with ``φ = exp(-dt/τ)``,
  ``c² = σ² (1 - φ²) = -(q τ / 2) expm1(-2 dt / τ)``, ``b_0 ~ N(0, σ²)``.
  For ``τ = inf`` the process is specified by ``gm_driving`` alone and is a
  random walk of that intensity (``φ = 1``, ``c = gm_driving √dt``,
  ``b_0 = 0``): variance ``gm_driving² t``. It is *not* white noise, and a
  non-zero ``gm_sigma`` with ``τ = inf`` is refused.
* ``random_walk``: rate random walk [rad/s/√s] or acceleration random walk
  [m/s²/√s], ``b_{k+1} = b_k + K √dt w_k``, ``b_0 = 0``.
* ``white_noise``: ARW [rad/√s] or VRW [m/s/√s], root-PSD ``N``: on increments
  ``σ = N √dt`` exactly; on rates ``σ = N / √dt`` (the rate sample is the
  mean rate over one interval, so that rates·dt have the same statistics as
  the increments).

For increments, the GM and RW biases are integrated over each interval by
the trapezoid ``(b_{k-1} + b_k)/2 · dt`` — the conditional mean of the exact
integral given both end points (exact for the random walk, ``O(dt/τ)`` for the
GM); the neglected bridge fluctuation has variance ``q dt³/12``, below
``10⁻⁹`` of the white-noise variance for every preset at its rate. A
flicker component with ``τ_q`` near ``dt`` (the 0.1 s one at 10 Hz) is
represented only roughly at ``T ~ dt`` (its own Allan variance 36 % low at
``T = dt = τ_q``) and slightly inflated beyond (its long-term intensity by
``(x/2) coth(x/2)``, ``x = dt/τ_q``: 8 % at ``x = 1``, 0.08 % at
``x = 0.1``); at rates of 100 Hz and more (``τ_q >= 10 dt``) this is below
0.1 % of the floor.

Catalogue "bias instability" and the Allan deviation
----------------------------------------------------
The configuration key ``bias_instability`` is the IEEE-952 bias instability
``B`` (IEEE Std 952-1997 Annex C): flicker (1/f) rate noise, whose Allan
deviation is the flat floor ``σ_A = 0.664 B`` (:data:`FLICKER_FLOOR`;
exactly ``sqrt(2 ln 2 / π) B``), the value an Allan analysis returns as
``min σ / 0.664`` or as the flat term of a fit
(:func:`strapdown.analysis.allan.fit_noise_terms`). A datasheet that quotes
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
residual), is :meth:`TriadErrors.allan_deviation`; compare an Allan analysis
with it rather than with ``0.664 B`` alone wherever the white noise is not
negligible (the floor appears only for ``T > (N / 0.664 B)²``: 735 s for the
STIM300 gyro, 12.8 s for its accelerometers).

Increments, rates and the first row
-----------------------------------
``kind="increments"``: arrays of ``dtheta`` [rad] and ``dv`` [m/s] over
``(t_{k-1}, t_k]``; row 0 is the initial time, is not used and is returned
as zeros. ``kind="rates"``: samples ``w(t_k)``, ``f(t_k)``. The model works
on the rate form (``increment/dt``, the interval mean) and returns the
``output`` kind; if ``output`` differs from ``kind`` the ideal input is
converted first (increments→rates: ``dtheta_k/dt`` at ``t_k``, row 0 copies
row 1; rates→increments: trapezoid ``(w_{k-1} + w_k) dt/2``), which is
accurate to ``O(dt²)`` only.

Bandwidth: a continuous transfer function (:class:`TransferFunction`; the
thesis gyro by default) discretized at the sensor rate by the bilinear
transform, prewarped at its bandwidth frequency, applied per axis to the
sensed input ``s`` with :func:`scipy.signal.lfilter`, starting in steady state
for the first sample (no start-up transient). Noise and biases are added
after it (datasheet noise is specified at the output).

Quantization: ``quantization`` is the LSB of the *increment* (rad, m/s).
The quantizer integrates as a real integrating sensor does: the residual
(true minus output) is carried to the next sample, so each output increment
differs from the true one by less than one LSB and the running sums by at
most half an LSB plus the initial residual (drawn uniformly in ±LSB/2), i.e.
less than one LSB at all times. For ``output="rates"`` the increment
``y dt`` is quantized and divided by ``dt``.

Size effect: accelerometer ``i`` at ``r_i`` [m] (row ``i`` of ``lever_arms``)
senses ``f + dw/dt × r_i + w × (w × r_i)``; ``w`` is the ideal rate and
``dw/dt`` the central difference of the ideal (noise-free) rate sequence —
acceptable since the input is smooth; for increments it is the interval mean
of ``dw/dt`` to second order.

Random numbers and reproducibility
----------------------------------
All random numbers come from the ``rng`` given to :meth:`ImuModel.apply`:
it is called once, ``rng.integers(0, 2**32, size=4, dtype=np.uint64)``, and
the four words seed a :class:`numpy.random.SeedSequence` spawned into twelve
:class:`~numpy.random.PCG64` streams, in this order::

    0 gyro turn-on   1 gyro GM   2 gyro random walk   3 gyro white   4 gyro quantizer
    5 accel turn-on  6 accel GM  7 accel random walk  8 accel white  9 accel quantizer
    10 gyro flicker  11 accel flicker

Per stream (only if its term is non-zero on some axis): turn-on:
``standard_normal(3)``; GM: ``standard_normal(3)`` (initial state) then
``standard_normal((m, 3))`` for consecutive chunks of rows covering rows
``0..n-1`` (row 0 unused); flicker: ``standard_normal((M, 3))`` (initial
nodes) then, chunk by chunk, one normal per component node and axis in the
order (row, component, axis), the next node of component ``q`` being drawn
at the rows ``k = j L_q + 1``; random walk and white noise: the same chunks
as GM; quantizer: ``uniform(-0.5, 0.5, 3)``. Draws are sequential, so the result does
not depend on the chunk size, the same seed gives bit-identical output, a
shorter run is a prefix of a longer one (except the last row's size-effect
difference), and switching one term on or off leaves the others' realizations
unchanged.

References
----------
Thesis (Ukrainian), §3.4 (error groups, Table 3.1, RVG bandwidth 40 Hz at the
0.707 level with resonant peak 1.3, quantization, STIM300/ADIS16485) and §3.5
(measurement model, misalignment angles α_i, β_i, Fig. 3.7). IEEE Std 952-1997
(gyro noise terms, Allan variance). Titterton & Weston, *Strapdown Inertial
Navigation Technology*, 2nd ed. (2004), ch. 4, 6. Groves, *Principles of GNSS,
Inertial, and Multisensor Integrated Navigation Systems*, 2nd ed. (2013), §4.4.
"""
from __future__ import annotations

import math
import re
import time
import tracemalloc
from collections.abc import Mapping
from dataclasses import dataclass, fields
from functools import lru_cache
from typing import Any, NamedTuple

import numpy as np

from strapdown.config import ConfigError, Spec, parse_quantity, validate
from strapdown.imu import _kernels as _k

__all__ = [
    "FLICKER_FLOOR",
    "FLICKER_RANGE",
    "GM_ALLAN_PEAK",
    "GM_ALLAN_PEAK_TAU",
    "IMU_SCHEMA",
    "TransferFunction",
    "TriadErrors",
    "ImuModel",
    "BenchmarkResult",
    "gauss_markov_allan_variance",
    "flicker_components",
    "benchmark_apply",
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

#: Rows per chunk of the kernels (does not change the result).
CHUNK = 1 << 14

_STREAMS = ("turn_on", "gm", "random_walk", "white", "quantizer")
_INF = math.inf


# ---------------------------------------------------------------- helpers
def _vec3(value: Any, name: str) -> np.ndarray:
    arr = np.array(value, dtype=float)
    if arr.ndim == 0:
        arr = np.full(3, float(arr))
    if arr.shape != (3,):
        raise ValueError(f"{name}: expected a scalar or 3 values, got shape {arr.shape}")
    if np.isnan(arr).any():
        raise ValueError(f"{name}: NaN")
    arr.setflags(write=False)
    return arr


def _mat3(value: Any, name: str, diagonal_ok: bool = False, rows_ok: bool = False) -> np.ndarray:
    arr = np.array(value, dtype=float)
    if arr.ndim == 0 and diagonal_ok:
        arr = np.eye(3) * float(arr)
    elif arr.ndim == 0 and float(arr) == 0.0:
        arr = np.zeros((3, 3))
    elif arr.shape == (3,) and diagonal_ok:
        arr = np.diag(arr)
    elif arr.shape == (3,) and rows_ok:
        arr = np.tile(arr, (3, 1))
    if arr.shape != (3, 3):
        raise ValueError(f"{name}: expected a 3x3 matrix, got shape {arr.shape}")
    if not np.isfinite(arr).all():
        raise ValueError(f"{name}: not finite")
    arr.setflags(write=False)
    return arr


def _json(value: Any) -> Any:
    """numpy -> lists; non-finite floats -> the strings 'inf', '-inf', 'nan'."""
    if isinstance(value, np.ndarray):
        return [_json(v) for v in value.tolist()]
    if isinstance(value, (list, tuple)):
        return [_json(v) for v in value]
    if isinstance(value, dict):
        return {k: _json(v) for k, v in value.items()}
    if isinstance(value, (float, np.floating)):
        v = float(value)
        return v if math.isfinite(v) else str(v)
    if isinstance(value, np.integer):
        return int(value)
    return value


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


# ---------------------------------------------------------------- transfer function
def _poly_scale(p: np.ndarray, c: float) -> np.ndarray:
    """Coefficients (highest power first) of ``p(c s)``."""
    m = len(p) - 1
    return np.array([p[i] * c ** (m - i) for i in range(len(p))])


@lru_cache(maxsize=64)
def _oscillatory_lead_normalized(peak: float, lead_ratio: float) -> tuple[float, float]:
    """``(zeta, w_bw)`` of ``H(s) = (s+1) / ((s²+2ζs+1)(s/r+1))`` with max|H| = peak."""
    from scipy import optimize
    r = lead_ratio

    def mag(z: float, w: np.ndarray | float) -> np.ndarray:
        s = 1j * np.asarray(w, dtype=float)
        return np.abs((s + 1) / ((s * s + 2 * z * s + 1) * (s / r + 1)))

    def peak_of(z: float) -> tuple[float, float]:
        grid = np.concatenate([[0.0], np.logspace(-3, 2, 4001)])
        m = mag(z, grid)
        i = int(np.argmax(m))
        if i == 0:
            return 1.0, 0.0
        lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, len(grid) - 1)]
        res = optimize.minimize_scalar(lambda w: -mag(z, w), bounds=(lo, hi), method="bounded",
                                       options={"xatol": 1e-13})
        return float(-res.fun), float(res.x)

    f_lo, f_hi = peak_of(1e-3)[0] - peak, peak_of(20.0)[0] - peak
    if not (f_lo > 0 > f_hi):
        raise ValueError(f"resonant peak {peak} is not reachable with lead ratio {r}")
    zeta = optimize.brentq(lambda z: peak_of(z)[0] - peak, 1e-3, 20.0, xtol=1e-14, rtol=1e-14)
    w_pk = peak_of(zeta)[1]
    w_bw = optimize.brentq(lambda w: mag(zeta, w) - math.sqrt(0.5), max(w_pk, 1e-6), 1e4,
                           xtol=1e-14, rtol=1e-14)
    return float(zeta), float(w_bw)


def _butterworth_analog(order: int, w_c: float) -> tuple[np.ndarray, np.ndarray]:
    r"""Numerator and denominator of the analog Butterworth low-pass of ``order`` with
    -3 dB at ``w_c`` [rad/s], in closed form (Butterworth 1930; Oppenheim & Schafer,
    *Discrete-Time Signal Processing*, 3rd ed., sec. 7.3):

    .. math:: H(s) = \frac{\omega_c^N}{\prod_{k} (s - p_k)}, \quad
              p_k = -\omega_c\, e^{\,j \pi m_k / (2N)}, \quad m_k = -N+1, -N+3, \dots, N-1,

    the same arithmetic as ``scipy.signal.butter(N, w_c, analog=True)`` (the same
    coefficients, bit for bit) without importing :mod:`scipy.signal`."""
    if order < 1:
        raise ValueError("Butterworth order must be >= 1")
    m = np.arange(-order + 1, order, 2)
    poles = w_c * -np.exp(1j * math.pi * m / (2 * order))
    b = np.atleast_1d(np.array([1.0]) * w_c ** order * np.poly(np.zeros(0)))
    a = np.atleast_1d(np.poly(poles))
    if np.iscomplexobj(a):
        a = a.real.copy()
    return b, a


@dataclass(frozen=True, eq=False)
class TransferFunction:
    """Continuous transfer function ``H(s) = num(s)/den(s)`` of a sensor's dynamics.

    Parameters
    ----------
    num, den
        Polynomial coefficients in ``s`` [rad/s], highest power first (as
        :func:`scipy.signal.freqs`). ``num(0)/den(0)`` is the static gain.
    prewarp_hz
        Frequency [Hz] at which the bilinear discretization is made exact
        (frequency prewarping); ``None`` for the plain bilinear transform.
    label
        Human-readable description (for :meth:`describe`).
    """

    num: tuple[float, ...]
    den: tuple[float, ...]
    prewarp_hz: float | None = None
    label: str = ""

    def __post_init__(self) -> None:
        num = tuple(float(x) for x in np.atleast_1d(np.asarray(self.num, dtype=float)))
        den = tuple(float(x) for x in np.atleast_1d(np.asarray(self.den, dtype=float)))
        if not den or den[0] == 0.0:
            raise ValueError("den: leading coefficient must be non-zero")
        if len(num) > len(den):
            raise ValueError("transfer function must be proper (len(num) <= len(den))")
        if not all(map(math.isfinite, num + den)):
            raise ValueError("transfer function coefficients must be finite")
        poles = np.roots(den)
        if len(poles) and np.max(poles.real) >= 0:
            raise ValueError("transfer function must be stable (poles in the left half-plane)")
        object.__setattr__(self, "num", num)
        object.__setattr__(self, "den", den)

    @classmethod
    def oscillatory_lead(cls, bandwidth_hz: float, peak: float = 1.3,
                         lead_ratio: float = 4.0) -> TransferFunction:
        r"""Second-order oscillatory link times a lead correcting link (thesis §3.4).

        ``H(s) = w0² (s/w0 + 1) / ((s² + 2ζ w0 s + w0²)(s/(r w0) + 1))``: the
        correcting link has its zero at the natural frequency ``w0`` and its
        pole at ``r w0`` (``lead_ratio``; this placement is our modelling
        choice — the thesis gives only the two numbers below). ``ζ`` is solved
        so that ``max|H| = peak`` and then ``w0`` so that
        ``|H(j 2π bandwidth_hz)| = 1/√2`` (the 0.707 level). For the thesis
        RVG (40 Hz, peak 1.3, r = 4): ``ζ = 0.560279``, ``f0 = w0/2π =
        24.2734 Hz``, lead pole at 97.09 Hz, peak at 19.25 Hz.
        """
        if not bandwidth_hz > 0 or not math.isfinite(bandwidth_hz):
            raise ValueError("bandwidth must be positive and finite")
        if not peak > 1.0:
            raise ValueError("resonant peak must be > 1 for the oscillatory-lead shape")
        if not lead_ratio >= 1.0:
            raise ValueError("lead ratio must be >= 1")
        zeta, w_bw = _oscillatory_lead_normalized(float(peak), float(lead_ratio))
        w0 = 2 * math.pi * bandwidth_hz / w_bw
        r = lead_ratio
        num = np.array([r * w0**2, r * w0**3])
        den = np.polymul([1.0, 2 * zeta * w0, w0**2], [1.0, r * w0])
        return cls(tuple(num), tuple(den), prewarp_hz=float(bandwidth_hz),
                   label=f"oscillatory x lead: bandwidth {bandwidth_hz:g} Hz at 0.707, "
                         f"peak {peak:g}, zeta {zeta:.6f}, f0 {w0 / 2 / math.pi:.6g} Hz, "
                         f"lead ratio {r:g}")

    @classmethod
    def thesis_gyro(cls) -> TransferFunction:
        """The thesis RVG gyro (§3.4): 40 Hz at the 0.707 level, resonant peak 1.3."""
        return cls.oscillatory_lead(40.0, 1.3, 4.0)

    @classmethod
    def butterworth(cls, bandwidth_hz: float, order: int = 2) -> TransferFunction:
        """Analog Butterworth low-pass of ``order`` with -3 dB at ``bandwidth_hz``."""
        if not bandwidth_hz > 0 or not math.isfinite(bandwidth_hz):
            raise ValueError("bandwidth must be positive and finite")
        b, a = _butterworth_analog(int(order), 2 * math.pi * bandwidth_hz)
        return cls(tuple(b), tuple(a), prewarp_hz=float(bandwidth_hz),
                   label=f"Butterworth order {int(order)}, -3 dB at {bandwidth_hz:g} Hz")

    def response(self, f_hz: Any) -> np.ndarray:
        """Complex frequency response ``H(j 2π f)`` of the continuous system."""
        w = 2 * np.pi * np.atleast_1d(np.asarray(f_hz, dtype=float))
        from scipy import signal
        return signal.freqs(self.num, self.den, worN=w)[1]

    def discretize(self, rate: float) -> tuple[np.ndarray, np.ndarray]:
        """Discrete ``(b, a)`` at ``rate`` [Hz]: bilinear transform, prewarped.

        With prewarp frequency ``fw < 0.45 rate`` the analog system is first
        rescaled, ``H'(s) = H(c s)`` with ``c = ωw / (2 rate tan(ωw / (2 rate)))``,
        so that the discrete response equals ``H`` exactly at ``fw``; otherwise
        the plain bilinear transform is used (:func:`scipy.signal.cont2discrete`).
        """
        num = np.asarray(self.num, dtype=float)
        den = np.asarray(self.den, dtype=float)
        fw = self.prewarp_hz
        if fw is not None and 0 < fw < 0.45 * rate:
            ww = 2 * math.pi * fw
            c = ww / (2 * rate * math.tan(ww / (2 * rate)))
            num, den = _poly_scale(num, c), _poly_scale(den, c)
        from scipy import signal
        b, a, _ = signal.cont2discrete((num, den), 1.0 / rate, method="bilinear")
        b = np.atleast_1d(np.squeeze(np.asarray(b, dtype=float)))
        a = np.atleast_1d(np.asarray(a, dtype=float))
        b, a = b / a[0], a / a[0]
        return b, a

    def describe(self) -> dict[str, Any]:
        """Coefficients and label (JSON-serializable)."""
        return {"num": list(self.num), "den": list(self.den),
                "prewarp_hz": self.prewarp_hz, "label": self.label}


# ---------------------------------------------------------------- triad parameters
_VEC_FIELDS = ("bias", "bias_turn_on", "gm_tau", "bias_instability", "random_walk", "white_noise",
               "scale_factor", "scale_factor_asymmetry", "scale_factor_quadratic",
               "misalignment_alpha", "misalignment_beta", "quantization", "measurement_range",
               "bias_temperature", "scale_factor_temperature")
_NONNEG = ("bias_turn_on", "bias_instability", "random_walk", "white_noise", "quantization")


@dataclass(frozen=True, eq=False)
class TriadErrors:
    r"""Error parameters of one sensor triad (SI; per axis, a scalar means all axes).

    Units are given for gyros / accelerometers.

    Parameters
    ----------
    bias
        Fixed bias [rad/s | m/s²].
    bias_turn_on
        σ of the turn-on-to-turn-on random bias, drawn once per run.
    gm_sigma, gm_tau, gm_driving
        A first-order Gauss–Markov bias: stationary σ [rad/s | m/s²],
        correlation time τ [s] (``inf`` allowed) and driving-noise root
        intensity ``√q = σ √(2/τ)`` [rad/s/√s | m/s²/√s]. Give ``gm_sigma``
        (finite τ) or ``gm_driving`` (any τ; with ``τ = inf`` a random walk
        of that intensity); the other is derived.
    bias_instability
        IEEE-952 bias instability ``B`` [rad/s | m/s²] of a flicker (1/f)
        in-run bias: the Allan deviation of this term is flat at
        ``FLICKER_FLOOR B = 0.664 B`` over ``bias_instability_range``
        (:func:`flicker_components`). Independent of the GM term (both may
        be given). Use :meth:`from_bias_instability` for a catalogue value.
    bias_instability_range
        ``(t_min, t_max)`` [s], the averaging times of the flat floor
        (default :data:`FLICKER_RANGE` = 1 s … 1e5 s; ``t_max >= 10 t_min``).
    random_walk
        Rate random walk [rad/s/√s] / acceleration random walk [m/s²/√s].
    white_noise
        Angle random walk [rad/√s] / velocity random walk [m/s/√s] (root-PSD).
    scale_factor, scale_factor_asymmetry
        Linear scale-factor error and its asymmetry: ``k + a`` for positive,
        ``k - a`` for negative input (dimensionless).
    scale_factor_quadratic
        ``q`` in ``q s²`` [1/(rad/s) | 1/(m/s²)].
    misalignment_alpha, misalignment_beta
        Tilt angles of each sensitive axis [rad] (module docstring).
    cross_coupling
        General 3×3 matrix added to the sensitive-axis matrix.
    g_sensitivity
        3×3 gyro g-sensitivity [rad/s per m/s²] (gyros only): adds ``G f``.
    quantization
        LSB of the increment [rad | m/s]; 0 = none.
    measurement_range
        Saturation limit ±range [rad/s | m/s²]; ``inf`` = none.
    bandwidth
        Sensor dynamics (:class:`TransferFunction`) or ``None``.
    bias_temperature, scale_factor_temperature
        Linear temperature coefficients of bias [rad/s/K | m/s²/K] and
        scale factor [1/K] about the model's reference temperature.
    lever_arms
        3×3, row ``i`` = position ``r_i`` [m] of accelerometer ``i`` in the
        body frame (accelerometers only).
    """

    bias: Any = 0.0
    bias_turn_on: Any = 0.0
    gm_sigma: Any = None
    gm_tau: Any = _INF
    gm_driving: Any = None
    bias_instability: Any = 0.0
    bias_instability_range: Any = FLICKER_RANGE
    random_walk: Any = 0.0
    white_noise: Any = 0.0
    scale_factor: Any = 0.0
    scale_factor_asymmetry: Any = 0.0
    scale_factor_quadratic: Any = 0.0
    misalignment_alpha: Any = 0.0
    misalignment_beta: Any = 0.0
    cross_coupling: Any = 0.0
    g_sensitivity: Any = 0.0
    quantization: Any = 0.0
    measurement_range: Any = _INF
    bandwidth: TransferFunction | None = None
    bias_temperature: Any = 0.0
    scale_factor_temperature: Any = 0.0
    lever_arms: Any = 0.0

    def __post_init__(self) -> None:
        put = lambda name, value: object.__setattr__(self, name, value)  # noqa: E731
        for name in _VEC_FIELDS:
            put(name, _vec3(getattr(self, name), name))
        for name in _NONNEG:
            if (getattr(self, name) < 0).any():
                raise ValueError(f"{name} must be >= 0")
        for name in _VEC_FIELDS:
            if name not in ("gm_tau", "measurement_range") and \
                    not np.isfinite(getattr(self, name)).all():
                raise ValueError(f"{name} must be finite")
        if (self.gm_tau <= 0).any():
            raise ValueError("gm_tau must be > 0")
        put("bias_instability_range", _check_range(self.bias_instability_range))
        if (np.abs(self.misalignment_alpha) >= math.pi / 2).any() or \
                (np.abs(self.misalignment_beta) >= math.pi / 2).any():
            raise ValueError("misalignment angles must be below 90 deg")
        if (self.measurement_range <= 0).any():
            raise ValueError("measurement_range must be > 0")
        put("cross_coupling", _mat3(self.cross_coupling, "cross_coupling"))
        put("g_sensitivity", _mat3(self.g_sensitivity, "g_sensitivity", diagonal_ok=True))
        put("lever_arms", _mat3(self.lever_arms, "lever_arms", rows_ok=True))
        if self.bandwidth is not None and not isinstance(self.bandwidth, TransferFunction):
            raise TypeError("bandwidth must be a TransferFunction or None")
        # Gauss-Markov: resolve sigma <-> driving intensity
        tau = self.gm_tau
        finite = np.isfinite(tau)
        sig = None if self.gm_sigma is None else _vec3(self.gm_sigma, "gm_sigma")
        drv = None if self.gm_driving is None else _vec3(self.gm_driving, "gm_driving")
        for name, v in (("gm_sigma", sig), ("gm_driving", drv)):
            if v is not None and ((v < 0).any() or not np.isfinite(v).all()):
                raise ValueError(f"{name} must be finite and >= 0")
        if sig is not None and (sig[~finite] > 0).any():
            raise ValueError("a Gauss-Markov bias with gm_tau = inf is a random walk: give its "
                             "intensity gm_driving, not gm_sigma")
        safe_tau = np.where(finite, tau, 1.0)
        if sig is not None and drv is None:
            drv = np.where(finite, sig * np.sqrt(2.0 / safe_tau), 0.0)
        elif drv is not None and sig is None:
            sig = np.where(finite, drv * np.sqrt(safe_tau / 2.0), np.where(drv > 0, _INF, 0.0))
        elif sig is None and drv is None:
            sig = np.zeros(3)
            drv = np.zeros(3)
        else:
            expect = np.where(finite, sig * np.sqrt(2.0 / safe_tau), drv)
            if not np.allclose(expect, drv, rtol=1e-9, atol=0.0):
                raise ValueError("gm_sigma and gm_driving are inconsistent (q = 2 sigma^2 / tau)")
            sig = np.where(finite, sig, np.where(drv > 0, _INF, 0.0))
        put("gm_sigma", _vec3(sig, "gm_sigma") if np.isfinite(sig).all() else
            _frozen(np.asarray(sig, dtype=float)))
        put("gm_driving", _vec3(drv, "gm_driving"))

    # -- constructors
    @classmethod
    def from_bias_instability(cls, bias_instability: Any, correlation_time: Any = None,
                              **kwargs: Any) -> TriadErrors:
        """Triad with the catalogue (IEEE-952) bias instability ``B``.

        Without ``correlation_time``: the flicker model,
        ``TriadErrors(bias_instability=B, **kwargs)`` (Allan floor
        ``0.664 B``; ``bias_instability_range`` may be passed). With a finite
        ``correlation_time`` τ: a single Gauss–Markov process whose Allan
        deviation peaks at the same level, ``0.664 B``, at
        ``T = GM_ALLAN_PEAK_TAU τ``: ``gm_sigma = FLICKER_FLOOR B /
        GM_ALLAN_PEAK`` (= 1.0755 B). Other keyword arguments as the constructor.
        """
        b = _vec3(bias_instability, "bias_instability")
        if (b < 0).any():
            raise ValueError("bias_instability must be >= 0")
        if correlation_time is None:
            return cls(bias_instability=b, **kwargs)
        tau = _vec3(correlation_time, "correlation_time")
        if (~np.isfinite(tau) & (b > 0)).any():
            raise ValueError("bias_instability needs a finite correlation time")
        return cls(gm_sigma=FLICKER_FLOOR * b / GM_ALLAN_PEAK, gm_tau=tau, **kwargs)

    @classmethod
    def from_config(cls, table: Mapping[str, Any], kind: str, source: str | None = "<config>",
                    prefix: str | None = None) -> TriadErrors:
        """Build from an ``[imu.gyro]`` / ``[imu.accel]`` table in catalogue units.

        ``kind`` is ``"gyro"`` or ``"accel"``; see :data:`IMU_SCHEMA` for the keys.
        """
        if kind not in ("gyro", "accel"):
            raise ValueError("kind must be 'gyro' or 'accel'")
        prefix = f"imu.{kind}" if prefix is None else prefix
        raw = validate(table, _TRIAD_SCHEMAS[kind], source, prefix=prefix)
        si = _convert_triad(raw, kind, source, prefix)
        return _build_triad(si, kind, source, prefix)

    # -- properties
    def sensitive_axes(self) -> np.ndarray:
        """3×3 matrix whose row ``i`` is ``e_i(alpha_i, beta_i)`` plus the cross-coupling row."""
        e = np.zeros((3, 3))
        for i in range(3):
            j, k = (i + 1) % 3, (i + 2) % 3
            a, b = self.misalignment_alpha[i], self.misalignment_beta[i]
            e[i, i] = math.cos(b) * math.cos(a)
            e[i, j] = math.cos(b) * math.sin(a)
            e[i, k] = math.sin(b)
        return e + self.cross_coupling

    @property
    def flicker_tau(self) -> np.ndarray:
        """``(M,)`` correlation times [s] of the flicker components (empty without flicker)."""
        if not (self.bias_instability > 0).any():
            return _frozen(np.zeros(0))
        return _flicker_design(*self.bias_instability_range)[0]

    @property
    def flicker_sigma(self) -> np.ndarray:
        """``(M, 3)`` stationary σ of the flicker components per axis [rad/s | m/s²]."""
        if not (self.bias_instability > 0).any():
            return _frozen(np.zeros((0, 3)))
        unit = _flicker_design(*self.bias_instability_range)[1]
        return _frozen(unit[:, None] * self.bias_instability[None, :])

    def allan_deviation(self, T: Any) -> np.ndarray:
        """Theoretical Allan deviation of the stochastic terms at averaging times ``T`` [s].

        ``σ_A²(T) = N²/T + σ_A,GM²(T) + Σ_q σ_A,GM²(T; σ_q, τ_q) + K² T/3 +
        Q²/(4 T²)`` per axis (white noise, Gauss–Markov — a random walk
        ``q T/3`` for ``τ = inf`` —, the flicker components
        (:attr:`flicker_tau`, :attr:`flicker_sigma`; ``(0.664 B)²`` over
        ``bias_instability_range``), random walk, quantization with carried
        residual); valid for ``T`` a multiple of the sample interval. The
        simulated flicker components are linear between nodes every
        ``L dt <= τ/100`` (module docstring), which lowers a component's own
        Allan variance by at most 25 % at ``T = L dt`` where it is below 1 % of
        the floor: not included. Returns shape ``(len(T), 3)``.
        """
        T = np.atleast_1d(np.asarray(T, dtype=float))[:, None]
        var = self.white_noise**2 / T + self.random_walk**2 * T / 3.0
        var = var + self.quantization**2 / (4.0 * T**2)
        finite = np.isfinite(self.gm_tau)
        tau = np.where(finite, self.gm_tau, 1.0)
        sig = np.where(finite, self.gm_sigma, 0.0)
        gm = gauss_markov_allan_variance(T, sig, tau)
        gm = np.where(finite, gm, self.gm_driving**2 * T / 3.0)
        ftau = self.flicker_tau
        if ftau.size:
            unit = gauss_markov_allan_variance(T, 1.0, ftau[None, :])  # (len(T), M)
            gm = gm + unit @ self.flicker_sigma**2
        return np.sqrt(var + gm)

    def describe(self) -> dict[str, Any]:
        """All parameters in SI (JSON-serializable; ``inf`` as the string ``'inf'``)."""
        out: dict[str, Any] = {}
        for f in fields(self):
            v = getattr(self, f.name)
            out[f.name] = v.describe() if isinstance(v, TransferFunction) else _json(v)
        out["sensitive_axes"] = _json(self.sensitive_axes())
        out["flicker_tau"] = _json(self.flicker_tau)
        out["flicker_sigma"] = _json(self.flicker_sigma)
        return out


def _frozen(arr: np.ndarray) -> np.ndarray:
    arr = np.array(arr, dtype=float)
    arr.setflags(write=False)
    return arr


_UNITS = {
    "gyro": {"bias": "rad/s", "bias_turn_on": "rad/s", "gm_sigma": "rad/s", "gm_tau": "s",
             "gm_driving": "rad/s/sqrt(s)", "bias_instability": "rad/s",
             "bias_instability_range": "s", "flicker_tau": "s", "flicker_sigma": "rad/s",
             "random_walk": "rad/s/sqrt(s)",
             "white_noise": "rad/sqrt(s)", "scale_factor": "1",
             "scale_factor_asymmetry": "1", "scale_factor_quadratic": "1/(rad/s)",
             "misalignment_alpha": "rad", "misalignment_beta": "rad", "cross_coupling": "1",
             "g_sensitivity": "rad/s/(m/s^2)", "quantization": "rad",
             "measurement_range": "rad/s", "bias_temperature": "rad/s/K",
             "scale_factor_temperature": "1/K", "lever_arms": "m"},
    "accel": {"bias": "m/s^2", "bias_turn_on": "m/s^2", "gm_sigma": "m/s^2", "gm_tau": "s",
              "gm_driving": "m/s^2/sqrt(s)", "bias_instability": "m/s^2",
              "bias_instability_range": "s", "flicker_tau": "s", "flicker_sigma": "m/s^2",
              "random_walk": "m/s^2/sqrt(s)",
              "white_noise": "m/s/sqrt(s)", "scale_factor": "1",
              "scale_factor_asymmetry": "1", "scale_factor_quadratic": "1/(m/s^2)",
              "misalignment_alpha": "rad", "misalignment_beta": "rad", "cross_coupling": "1",
              "g_sensitivity": "rad/s/(m/s^2)", "quantization": "m/s",
              "measurement_range": "m/s^2", "bias_temperature": "m/s^2/K",
              "scale_factor_temperature": "1/K", "lever_arms": "m"},
}


# ---------------------------------------------------------------- the model
def _flicker_steps(tau: np.ndarray, dt: float) -> np.ndarray:
    """Node spacing ``L`` [samples] of each flicker component (a power of two)."""
    ratio = np.asarray(tau, dtype=float) / (FLICKER_STEP_RATIO * dt)
    e = np.floor(np.log2(np.maximum(ratio, 1.0))).astype(np.int64)
    return np.left_shift(np.int64(1), np.minimum(e, 52))


class _GmBank:
    """``M`` Gauss–Markov components per axis, each with nodes every ``L_q`` samples."""

    def __init__(self, tau: np.ndarray, sigma: np.ndarray, driving: np.ndarray,
                 steps: np.ndarray, dt: float, gen: np.random.Generator) -> None:
        tau = np.broadcast_to(np.asarray(tau, dtype=float), sigma.shape)
        self.steps = np.ascontiguousarray(steps, dtype=np.int64)
        self.masks = self.steps - 1
        self.inv_steps = 1.0 / self.steps.astype(float)
        h = (self.steps * dt)[:, None]
        finite = np.isfinite(tau)
        safe_tau = np.where(finite, tau, 1.0)
        sig = np.where(finite, sigma, 0.0)
        self.phi = np.ascontiguousarray(np.where(finite, np.exp(-h / safe_tau), 1.0))
        c_gm = sig * np.sqrt(-np.expm1(-2.0 * h / safe_tau))
        self.c = np.ascontiguousarray(np.where(finite, c_gm, driving * np.sqrt(h)))
        self.z = np.ascontiguousarray(sig * gen.standard_normal(sig.shape))
        self.a = self.z.copy()
        self.gen = gen
        self.buf = np.empty(3 * int(np.sum(CHUNK // self.steps + 1)))

    def run(self, start: int, stop: int, inc: bool, out: np.ndarray, add: bool) -> None:
        lo, hi = max(start, 1) - 1, stop - 1   # rows k = m + 1 with m % L == 0 draw
        need = 0
        if hi > lo:
            need = 3 * int(np.sum((hi + self.masks) // self.steps
                                  - (lo + self.masks) // self.steps))
        if need > self.buf.size:
            self.buf = np.empty(need)
        w = self.buf[:need]
        self.gen.standard_normal(out=w)
        used = _k.gm_bank(start, stop, inc, self.masks, self.inv_steps, self.phi, self.c,
                          self.a, self.z, w, out, add)
        if used != need:  # pragma: no cover - internal consistency
            raise RuntimeError(f"Gauss-Markov bank used {used} normals, drew {need}")


class _TriadRun:
    """Per-run constants and states of one triad (internal)."""

    def __init__(self, p: TriadErrors, dt: float, filt: tuple | None,
                 gens: dict[str, np.random.Generator], temp_const: float | None,
                 temp_used: bool) -> None:
        self.p = p
        self.sens = np.ascontiguousarray(p.sensitive_axes())
        self.filt = filt
        self.zi = None
        bias0 = np.array(p.bias, dtype=float)
        if (p.bias_turn_on > 0).any():
            bias0 = bias0 + p.bias_turn_on * gens["turn_on"].standard_normal(3)
        sf1 = 1.0 + np.array(p.scale_factor, dtype=float)
        if temp_const is not None:
            bias0 = bias0 + p.bias_temperature * temp_const
            sf1 = sf1 + p.scale_factor_temperature * temp_const
        self.bias0, self.sf1 = bias0, sf1
        self.asym = np.array(p.scale_factor_asymmetry)
        self.quad = np.array(p.scale_factor_quadratic)
        self.use_temp = temp_used and bool((p.bias_temperature != 0).any()
                                           or (p.scale_factor_temperature != 0).any())
        self.bias_t = np.array(p.bias_temperature)
        self.sf_t = np.array(p.scale_factor_temperature)
        # Gauss-Markov banks: the single GM (every sample) and the flicker components
        self.banks = []
        if (p.gm_driving > 0).any():
            self.banks.append(_GmBank(p.gm_tau[None, :], np.asarray(p.gm_sigma)[None, :],
                                      p.gm_driving[None, :], np.ones(1, np.int64), dt,
                                      gens["gm"]))
        ftau = p.flicker_tau
        if ftau.size:
            self.banks.append(_GmBank(ftau[:, None], p.flicker_sigma, np.zeros((ftau.size, 3)),
                                      _flicker_steps(ftau, dt), dt, gens["flicker"]))
        self.use_gm = bool(self.banks)
        self.use_rw = bool((p.random_walk > 0).any())
        self.rw_c = p.random_walk * math.sqrt(dt)
        self.rw_state = np.zeros(3)
        self.gen_rw = gens["random_walk"]
        self.use_wh = bool((p.white_noise > 0).any())
        self.wh_c = p.white_noise / math.sqrt(dt)
        self.gen_wh = gens["white"]
        self.use_sat = bool(np.isfinite(p.measurement_range).any())
        self.hi = np.array(p.measurement_range)
        self.lo = -self.hi
        self.use_q = bool((p.quantization > 0).any())
        self.lsb = np.array(p.quantization)
        self.resid = np.zeros(3)
        if self.use_q:
            self.resid = self.lsb * gens["quantizer"].uniform(-0.5, 0.5, 3)
        self.buf_gm = np.empty((CHUNK, 3)) if self.use_gm else np.zeros((1, 3))
        self.buf_rw = np.empty((CHUNK, 3)) if self.use_rw else np.zeros((1, 3))
        self.buf_wh = np.empty((CHUNK, 3)) if self.use_wh else np.zeros((1, 3))

    def filter(self, s: np.ndarray) -> np.ndarray:
        if self.filt is None:
            return s
        from scipy import signal
        b, a = self.filt
        if self.zi is None:
            self.zi = signal.lfilter_zi(b, a)[None, :] * s[:, :1]
        y, self.zi = signal.lfilter(b, a, s, axis=1, zi=self.zi)
        return y

    def errors(self, s, start, stop, k0, inc, dt, temp, t_ref, out) -> None:
        c = stop - start
        for i, bank in enumerate(self.banks):
            bank.run(start, stop, inc, self.buf_gm, i > 0)
        if self.use_rw:
            self.gen_rw.standard_normal(out=self.buf_rw[:c])
        if self.use_wh:
            self.gen_wh.standard_normal(out=self.buf_wh[:c])
        _k.apply_errors(s, start, stop, k0, inc, dt,
                        self.bias0, self.sf1, self.asym, self.quad,
                        temp, self.use_temp, t_ref, self.bias_t, self.sf_t,
                        self.buf_gm, self.use_gm,
                        self.rw_c, self.rw_state, self.buf_rw, self.use_rw,
                        self.wh_c, self.buf_wh, self.use_wh,
                        self.lo, self.hi, self.use_sat,
                        self.lsb, self.resid, self.use_q, out)


def _as_n3(x: Any, name: str) -> np.ndarray:
    arr = np.ascontiguousarray(x, dtype=np.float64)
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ValueError(f"{name}: expected an array of shape (n, 3), got {arr.shape}")
    if not np.isfinite(arr).all():
        raise ValueError(f"{name}: contains non-finite values")
    return arr


def _convert_kind(x: np.ndarray, kind: str, output: str, dt: float) -> np.ndarray:
    if kind == output:
        return x
    y = np.empty_like(x)
    if kind == "increments":  # -> rates: interval mean at t_k; row 0 copies row 1
        np.multiply(x, 1.0 / dt, out=y)
        if len(x) > 1:
            y[0] = y[1]
        else:
            y[0] = 0.0
    else:  # rates -> increments: trapezoid
        y[0] = 0.0
        y[1:] = 0.5 * (x[1:] + x[:-1]) * dt
    return y


class ImuModel:
    """IMU error model: a gyro triad and an accelerometer triad sampled at ``rate``.

    Parameters
    ----------
    gyro, accel
        :class:`TriadErrors` in SI (use ``TriadErrors()`` for an ideal triad).
    rate
        Sensor sampling rate [Hz].
    reference_temperature
        Temperature [°C] at which the temperature terms vanish.
    name, source
        Preset name and citation (recorded by :meth:`describe`).

    See the module docstring for the measurement equation and the order of
    random draws; :meth:`from_preset` and :meth:`from_config` build a model
    from catalogue values.
    """

    def __init__(self, gyro: TriadErrors, accel: TriadErrors, rate: float, *,
                 reference_temperature: float = 25.0, name: str | None = None,
                 source: str | None = None) -> None:
        if not isinstance(gyro, TriadErrors) or not isinstance(accel, TriadErrors):
            raise TypeError("gyro and accel must be TriadErrors")
        rate = float(rate)
        if not (rate > 0 and math.isfinite(rate)):
            raise ValueError("rate must be positive and finite")
        if (accel.g_sensitivity != 0).any():
            raise ValueError("g_sensitivity applies to gyros only")
        if (gyro.lever_arms != 0).any():
            raise ValueError("lever_arms apply to accelerometers only")
        self.gyro = gyro
        self.accel = accel
        self.rate = rate
        self.dt = 1.0 / rate
        self.reference_temperature = float(reference_temperature)
        self.name = name
        self.source = source
        self._filters = {k: (None if t.bandwidth is None else t.bandwidth.discretize(rate))
                         for k, t in (("gyro", gyro), ("accel", accel))}

    def __repr__(self) -> str:
        return f"ImuModel(name={self.name!r}, rate={self.rate:g})"

    # -- construction from catalogue values
    @classmethod
    def from_preset(cls, name: str, **overrides: Any) -> ImuModel:
        """Model of a preset of :data:`strapdown.imu.presets.PRESETS`.

        ``overrides`` are ``[imu]`` keys in catalogue units, e.g.
        ``from_preset("stim300", rate="1000 Hz", gyro={"arw": "0.2 deg/sqrt(h)"})``
        (a number for ``rate`` is taken in Hz). Unknown preset -> ConfigError.
        """
        table: dict[str, Any] = {"preset": name}
        for key, value in overrides.items():
            if key == "rate" and isinstance(value, (int, float)) and not isinstance(value, bool):
                value = f"{float(value)!r} Hz"
            table[key] = value
        return cls.from_config(table, source="from_preset")

    @classmethod
    def from_config(cls, table: Mapping[str, Any], source: str | None = "<config>") -> ImuModel:
        """Validate an ``[imu]`` table (:data:`IMU_SCHEMA`) and build the model.

        With ``preset``, the preset's values are the defaults and the table's
        keys override them (giving one of ``bias_instability``,
        ``bias_gm_sigma``, ``bias_gm_driving`` replaces the preset's in-run
        bias together with its ``bias_correlation_time``,
        ``bias_instability_model`` and ``bias_instability_range``; giving only
        these qualifiers changes how the preset's value is modelled, e.g.
        ``{bias_instability_model = "gauss_markov", bias_correlation_time =
        "100 s"}``; giving ``bandwidth`` or ``transfer_function`` replaces the
        preset's dynamics; ``false`` switches bandwidth, quantization or range
        off).

        ``bias_instability`` is the IEEE-952 ``B``: by default the flicker
        model (Allan floor ``0.664 B`` over ``bias_instability_range``, no
        correlation time); with ``bias_instability_model = "gauss_markov"``
        one GM process of ``bias_correlation_time`` τ whose Allan deviation
        peaks at ``0.664 B`` (``gm_sigma = 0.664 B / GM_ALLAN_PEAK``).

        Raises
        ------
        ConfigError
            Unknown key (with the closest known key), missing unit, wrong
            dimension, unknown preset (listing the names), inconsistent
            combination — naming the dotted key.
        """
        from strapdown.imu.presets import get_preset

        user = validate(_drop_none(table), IMU_SCHEMA, source, prefix="imu")
        si = {kind: _convert_triad(user[kind], kind, source, f"imu.{kind}")
              for kind in ("gyro", "accel")}
        name = user["preset"]
        rate = _parse_rate(user["rate"], source)
        t_ref = user["reference_temperature"]
        cite = None
        if name is not None:
            preset = get_preset(name, source=source, key="imu.preset")
            psrc = f"preset '{preset.name}'"
            ptab = validate(preset.table(), IMU_SCHEMA, psrc, prefix="imu")
            for kind in ("gyro", "accel"):
                base = _convert_triad(ptab[kind], kind, psrc, f"imu.{kind}")
                si[kind] = _merge_triad(base, si[kind])
            rate = _parse_rate(ptab["rate"], psrc) if rate is None else rate
            t_ref = ptab["reference_temperature"] if t_ref is None else t_ref
            name, cite = preset.name, preset.source
        if rate is None:
            raise ConfigError("missing required key 'imu.rate' (a frequency such as "
                              "'2000 Hz'; or give a preset)", file=source, key="imu.rate")
        gyro = _build_triad(si["gyro"], "gyro", source, "imu.gyro")
        accel = _build_triad(si["accel"], "accel", source, "imu.accel")
        try:
            return cls(gyro, accel, rate, reference_temperature=25.0 if t_ref is None else t_ref,
                       name=name, source=cite)
        except ValueError as exc:
            raise ConfigError(str(exc), file=source, key="imu") from None

    # -- applying errors
    def apply(self, t: Any, gyro: Any, accel: Any, kind: str = "increments",
              rng: np.random.Generator | None = None, output: str | None = None,
              temperature: Any = None) -> tuple[np.ndarray, np.ndarray]:
        """Corrupt ideal IMU output with the modelled errors.

        Parameters
        ----------
        t
            Sample times [s], shape ``(n,)``, spaced ``1/rate`` (checked to
            1e-6 relative); ``None`` to skip the check.
        gyro, accel
            Ideal ``(n, 3)`` arrays: increments ``dtheta`` [rad], ``dv`` [m/s]
            over ``(t_{k-1}, t_k]`` (row 0 unused) or rates [rad/s], [m/s²].
        kind
            ``"increments"`` or ``"rates"``: what ``gyro`` and ``accel`` are.
        rng
            :class:`numpy.random.Generator`, the only source of randomness
            (called once; see the module docstring for the streams).
        output
            Kind of the result; default the same as ``kind``.
        temperature
            Sensor temperature [°C]: a constant or an array ``(n,)``; ``None``
            means the reference temperature.

        Returns
        -------
        (gyro_meas, accel_meas)
            New ``(n, 3)`` float64 arrays of the ``output`` kind (row 0 of
            increments is zero).
        """
        if kind not in ("increments", "rates"):
            raise ValueError(f"kind must be 'increments' or 'rates', got {kind!r}")
        output = kind if output is None else output
        if output not in ("increments", "rates"):
            raise ValueError(f"output must be 'increments' or 'rates', got {output!r}")
        if not isinstance(rng, np.random.Generator):
            raise TypeError("rng must be a numpy.random.Generator "
                            "(e.g. np.random.default_rng(seed))")
        g = _as_n3(gyro, "gyro")
        a = _as_n3(accel, "accel")
        n = len(g)
        if len(a) != n:
            raise ValueError(f"gyro and accel lengths differ ({n} and {len(a)})")
        if t is not None:
            t = np.asarray(t, dtype=float)
            if t.shape != (n,):
                raise ValueError(f"t: expected shape ({n},), got {t.shape}")
            if n > 1:
                dev = np.max(np.abs(np.diff(t) - self.dt))
                if not dev <= 1e-6 * self.dt:
                    raise ValueError(f"t is not sampled at the sensor rate {self.rate:g} Hz "
                                     f"(max deviation {dev:.3g} s)")
        temp_arr = np.zeros(1)
        temp_const = None
        if temperature is not None:
            tv = np.asarray(temperature, dtype=float)
            if tv.ndim == 0:
                temp_const = float(tv) - self.reference_temperature
            elif tv.shape == (n,):
                temp_arr = np.ascontiguousarray(tv)
            else:
                raise ValueError(f"temperature: expected a scalar or shape ({n},), got {tv.shape}")
            if not np.isfinite(tv).all():
                raise ValueError("temperature: not finite")
        g = _convert_kind(g, kind, output, self.dt)
        a = _convert_kind(a, kind, output, self.dt)

        ss = np.random.SeedSequence(rng.integers(0, 2**32, size=4, dtype=np.uint64).tolist())
        ns = len(_STREAMS)
        gens = [np.random.Generator(np.random.PCG64(c)) for c in ss.spawn(2 * ns + 2)]
        temp_used = temperature is not None and temp_const is None
        runs = []
        for i, (key, p) in enumerate((("gyro", self.gyro), ("accel", self.accel))):
            streams = dict(zip(_STREAMS, gens[i * ns:(i + 1) * ns]))
            streams["flicker"] = gens[2 * ns + i]
            runs.append(_TriadRun(p, self.dt, self._filters[key], streams, temp_const, temp_used))
        out_g = np.empty((n, 3))
        out_a = np.empty((n, 3))
        inc = output == "increments"
        k0 = 1 if inc else 0
        if n <= k0:
            out_g[:] = 0.0
            out_a[:] = 0.0
            return out_g, out_a
        scale = 1.0 / self.dt if inc else 1.0
        use_lever = bool((self.accel.lever_arms != 0).any())
        use_gs = bool((self.gyro.g_sensitivity != 0).any())
        gsens = np.ascontiguousarray(self.gyro.g_sensitivity)
        lever = np.ascontiguousarray(self.accel.lever_arms)
        rg, ra = runs
        s_g = np.empty((3, CHUNK))
        s_a = np.empty((3, CHUNK))
        for start in range(0, n, CHUNK):
            stop = min(n, start + CHUNK)
            c = stop - start
            _k.sense_gyro(g, a, scale, k0, start, stop, rg.sens, gsens, use_gs, s_g)
            _k.sense_accel(g, a, scale, k0, n, self.dt, start, stop, ra.sens, lever, use_lever,
                           s_a)
            yg = np.ascontiguousarray(rg.filter(s_g[:, :c]))
            ya = np.ascontiguousarray(ra.filter(s_a[:, :c]))
            rg.errors(yg, start, stop, k0, inc, self.dt, temp_arr,
                      self.reference_temperature, out_g)
            ra.errors(ya, start, stop, k0, inc, self.dt, temp_arr,
                      self.reference_temperature, out_a)
        return out_g, out_a

    # -- records
    def discrete_filters(self) -> dict[str, tuple[np.ndarray, np.ndarray] | None]:
        """Discrete ``(b, a)`` of each triad's bandwidth filter at the sensor rate (or None)."""
        return {k: (None if v is None else (v[0].copy(), v[1].copy()))
                for k, v in self._filters.items()}

    def describe(self) -> dict[str, Any]:
        """Fully resolved parameters in SI, JSON-serializable (for scenario.json)."""
        out: dict[str, Any] = {
            "model": "strapdown.imu.ImuModel",
            "preset": self.name,
            "source": self.source,
            "rate_hz": self.rate,
            "dt_s": self.dt,
            "reference_temperature_degC": self.reference_temperature,
        }
        for key, triad in (("gyro", self.gyro), ("accel", self.accel)):
            d = triad.describe()
            filt = self._filters[key]
            if filt is not None:
                d["bandwidth"]["discrete_b"] = _json(filt[0])
                d["bandwidth"]["discrete_a"] = _json(filt[1])
            d["units"] = dict(_UNITS[key])
            out[key] = d
        out["random_streams"] = ([f"{t}.{s}" for t in ("gyro", "accel") for s in _STREAMS]
                                 + ["gyro.flicker", "accel.flicker"])
        out["conventions"] = {
            "misalignment": "e_i = cos(beta_i)(cos(alpha_i) u_i + sin(alpha_i) u_j) + "
                            "sin(beta_i) u_k, (i,j,k) cyclic",
            "gauss_markov": "db/dt = -b/tau + gm_driving n(t); gm_driving^2 = 2 gm_sigma^2 / tau",
            "bias_instability": f"IEEE-952 B: flicker, Allan deviation flat at "
                                f"{FLICKER_FLOOR!r} B over bias_instability_range "
                                "(sum of Gauss-Markov components flicker_tau, flicker_sigma)",
            "flicker_nodes": f"component tau advanced every L samples, L = largest power "
                             f"of 2 with L dt <= tau / {FLICKER_STEP_RATIO!r}, linear between",
            "scale_factor": "y = s (1 + k + a sgn s) + q s^2",
            "quantization": "LSB of the increment, residual carried",
            "white_noise": "increments sigma = N sqrt(dt); rates sigma = N / sqrt(dt)",
        }
        return out


# ---------------------------------------------------------------- configuration
@dataclass(frozen=True)
class QuantitySpec(Spec):
    """A quantity parsed by :mod:`strapdown.imu` after :func:`~strapdown.config.validate`.

    ``shape``: ``"scalar"``, ``"vector"`` (a single value for all axes or an
    array of 3), ``"matrix"`` (3 arrays of 3), ``"diag_matrix"`` (a value, 3
    values = diagonal, or 3×3), ``"rows"`` (3 values = every row, or 3×3),
    ``"pair"`` (an array of 2 values).
    ``allow_false``: ``false`` switches the term off. ``allow_inf``: ``"inf"``
    accepted (infinite correlation time).
    """

    quantity_unit: str = ""
    shape: str = "vector"
    allow_false: bool = False
    allow_inf: bool = False
    temperature_coefficient: bool = False


def _q(unit: str, doc: str, shape: str = "vector", **kw: Any) -> QuantitySpec:
    return QuantitySpec(type=None, default=None, quantity_unit=unit, shape=shape, doc=doc, **kw)


def _triad_schema(kind: str) -> dict[str, Any]:
    gyro = kind == "gyro"
    rate = "rad/s" if gyro else "m/s**2"
    ex = "'1 deg/h'" if gyro else "'0.05 mg'"
    s: dict[str, Any] = {
        "bias": _q(rate, f"fixed bias, e.g. {ex}"),
        "bias_turn_on": _q(rate, "sigma of the turn-on random bias (drawn once per run)"),
        "bias_instability": _q(rate, "catalogue in-run bias instability B (IEEE 952): flicker "
                                     "noise, Allan deviation flat at 0.664 B"),
        "bias_instability_model": Spec(type=str, default=None,
                                       choices=("flicker", "gauss_markov"),
                                       doc="model of bias_instability: 'flicker' (default; "
                                           "floor 0.664 B over bias_instability_range) or "
                                           "'gauss_markov' (one GM with bias_correlation_time, "
                                           "Allan peak 0.664 B)"),
        "bias_instability_range": _q("s", "averaging times [t_min, t_max] of the flat flicker "
                                          "floor (default ['1 s', '1e5 s'])", "pair"),
        "bias_gm_sigma": _q(rate, "stationary sigma of the Gauss-Markov bias"),
        "bias_gm_driving": _q(rate + "/s**0.5", "driving-noise root intensity of the "
                                                 "Gauss-Markov bias (required for inf tau)"),
        "bias_correlation_time": _q("s", "Gauss-Markov correlation time, or 'inf' (with "
                                         "bias_gm_sigma, bias_gm_driving or "
                                         "bias_instability_model = 'gauss_markov')",
                                    allow_inf=True),
    }
    if gyro:
        s["arw"] = _q("rad/s**0.5", "angle random walk, e.g. '0.15 deg/sqrt(h)'")
        s["rate_random_walk"] = _q("rad/s**1.5", "rate random walk, e.g. '0.1 deg/h/sqrt(h)'")
    else:
        s["vrw"] = _q("m/s**1.5", "velocity random walk, e.g. '0.07 m/s/sqrt(h)' or "
                                  "'50 ug/sqrt(Hz)'")
        s["acceleration_random_walk"] = _q("m/s**2.5", "acceleration random walk, "
                                                       "e.g. '10 ug/sqrt(h)'")
    s.update({
        "scale_factor": _q("", "linear scale-factor error, e.g. '300 ppm'"),
        "scale_factor_asymmetry": _q("", "asymmetry: k + a for positive, k - a for negative input"),
        "scale_factor_quadratic": _q("s/rad" if gyro else "s**2/m",
                                     "quadratic scale-factor coefficient, e.g. "
                                     + ("'0.1 ppm/(deg/s)'" if gyro else "'10 ug/g^2'")),
        "misalignment_alpha": _q("rad", "tilt of each axis toward the next axis "
                                        "(x->y, y->z, z->x)"),
        "misalignment_beta": _q("rad", "tilt of each axis toward the remaining axis"),
        "cross_coupling": _q("", "general 3x3 cross-coupling matrix (dimensionless)", "matrix"),
    })
    if gyro:
        s["g_sensitivity"] = _q("rad/s/(m/s**2)", "g-sensitivity, e.g. '1 deg/h/g' (a value or 3 "
                                                  "= diagonal, or 3x3)", "diag_matrix")
    s.update({
        "quantization": _q("rad" if gyro else "m/s", "LSB of the increment (false = none)",
                           allow_false=True),
        "range": _q(rate, "measurement range +-value (false = none)", allow_false=True),
        "bandwidth": _q("Hz", "bandwidth at the 0.707 level (false = none)", "scalar",
                        allow_false=True),
        "bandwidth_shape": Spec(type=str, default=None, choices=("oscillatory_lead", "butterworth"),
                                doc="shape of the bandwidth filter (default oscillatory_lead)"),
        "resonant_peak": Spec(type=float, default=None, min=1.0,
                              doc="resonant peak of oscillatory_lead (default 1.3)"),
        "lead_ratio": Spec(type=float, default=None, min=1.0,
                           doc="pole/zero ratio of the lead link (default 4)"),
        "bandwidth_order": Spec(type=int, default=None, min=1, max=8,
                                doc="order of the butterworth shape (default 2)"),
        "transfer_function": Spec(type=None, default=None,
                                  doc="{num = [...], den = [...], prewarp = '40 Hz'} in s [rad/s]"),
        "bias_temperature": _q(rate + "/K", "bias temperature coefficient, e.g. "
                               + ("'0.01 deg/h/K'" if gyro else "'0.01 mg/K'"),
                               temperature_coefficient=True),
        "scale_factor_temperature": _q("1/K", "scale-factor temperature coefficient, e.g. "
                                              "'10 ppm/K'", temperature_coefficient=True),
    })
    if not gyro:
        s["lever_arms"] = _q("m", "accelerometer positions: 3 rows r_x, r_y, r_z (or one "
                                  "position for all)", "rows")
    return s


_TRIAD_SCHEMAS = {"gyro": _triad_schema("gyro"), "accel": _triad_schema("accel")}

#: Schema of the ``[imu]`` table (see :func:`strapdown.config.validate`). Quantities of
#: :class:`QuantitySpec` entries are parsed after validation by :meth:`ImuModel.from_config`.
IMU_SCHEMA: dict[str, Any] = {
    "preset": Spec(type=str, default=None, doc="name of a preset (strapdown.imu.presets)"),
    "rate": QuantitySpec(type=None, default=None, quantity_unit="Hz", shape="scalar",
                         doc="sensor rate, e.g. '2000 Hz'"),
    "reference_temperature": Spec(type=float, default=None,
                                  doc="temperature [degC, bare number] of zero temperature error"),
    "gyro": _TRIAD_SCHEMAS["gyro"],
    "accel": _TRIAD_SCHEMAS["accel"],
}

_TF_SCHEMA = {
    "num": Spec(type=list, items=Spec(type=float), doc="numerator coefficients (s in rad/s)"),
    "den": Spec(type=list, items=Spec(type=float), doc="denominator coefficients"),
    "prewarp": Spec(unit="Hz", default=None, min=0.0, doc="prewarp frequency"),
}

_OFF = "off"
_TEMP_RE = re.compile(r"°\s*C\b|\bdeg_?C\b|\bdegrees?_?Celsius\b|\bcelsius\b", re.IGNORECASE)
_GM_GROUP = ("bias_instability", "bias_gm_sigma", "bias_gm_driving")
#: keys that qualify the in-run bias; replaced with it when an override gives a _GM_GROUP key
_GM_QUALIFIERS = ("bias_correlation_time", "bias_instability_model", "bias_instability_range")
_BW_GROUP = ("bandwidth", "transfer_function")


def _drop_none(table: Any) -> Any:
    """Remove ``None`` values (absent keys of an already validated table), recursively."""
    if isinstance(table, Mapping):
        return {k: _drop_none(v) for k, v in table.items() if v is not None}
    return table


def _parse_rate(value: Any, source: str | None) -> float | None:
    if value is None:
        return None
    rate = _parse_one(value, IMU_SCHEMA["rate"], "imu.rate", source)
    if not rate > 0:
        raise ConfigError(f"rate must be positive, got {rate!r} Hz", file=source, key="imu.rate")
    return rate


def _parse_one(value: Any, spec: QuantitySpec, key: str, source: str | None) -> float:
    if spec.allow_inf:
        if isinstance(value, float) and value == _INF:
            return _INF
        if isinstance(value, str):
            parts = value.strip().split(None, 1)
            if parts and parts[0].lower() in ("inf", "+inf", "infinity"):
                if len(parts) == 2:  # check the unit of 'inf s'
                    parse_quantity("1 " + parts[1], spec.quantity_unit, key, source)
                return _INF
    if spec.temperature_coefficient and isinstance(value, str):
        value = _TEMP_RE.sub("K", value)
    return parse_quantity(value, spec.quantity_unit, key, source)


def _parse_quantity_value(value: Any, spec: QuantitySpec, key: str, source: str | None) -> Any:
    if value is False and spec.allow_false:
        return _OFF
    if value is False or value is True:
        raise ConfigError(f"expected a quantity such as '{_example(spec)}'"
                          + (" or false" if spec.allow_false else "") + f", got {value!r}",
                          file=source, key=key)
    shape = spec.shape
    is_list = isinstance(value, (list, tuple))
    if shape == "pair":
        if not is_list or len(value) != 2 or any(isinstance(v, (list, tuple)) for v in value):
            raise ConfigError(f"expected an array of 2 values such as ['{_example(spec)}', "
                              f"'{_example(spec)}'], got {value!r}", file=source, key=key)
        return tuple(_parse_one(v, spec, f"{key}[{i}]", source) for i, v in enumerate(value))
    if shape == "scalar":
        if is_list:
            raise ConfigError("expected a single value, got an array", file=source, key=key)
        return _parse_one(value, spec, key, source)
    if not is_list:
        v = _parse_one(value, spec, key, source)
        if shape in ("vector", "diag_matrix"):
            return v if shape == "diag_matrix" else (v, v, v)
        if shape == "matrix" and v == 0.0:
            return ((0.0,) * 3,) * 3
        raise ConfigError("expected an array of 3 arrays of 3 values (a 3x3 matrix)"
                          + (" or an array of 3 values" if shape == "rows" else ""),
                          file=source, key=key)
    if len(value) != 3:
        raise ConfigError(f"expected {'a single value or ' if shape == 'vector' else ''}"
                          f"an array of 3, got {len(value)} elements", file=source, key=key)
    nested = [isinstance(v, (list, tuple)) for v in value]
    if not any(nested):
        vec = tuple(_parse_one(v, spec, f"{key}[{i}]", source) for i, v in enumerate(value))
        if shape == "matrix":
            raise ConfigError("expected a 3x3 matrix (3 arrays of 3 values)", file=source, key=key)
        return vec
    if shape == "vector" or not all(nested):
        raise ConfigError("expected an array of 3 values, not nested arrays", file=source, key=key)
    rows = []
    for i, row in enumerate(value):
        if len(row) != 3:
            raise ConfigError(f"row {i} has {len(row)} elements; expected 3", file=source,
                              key=f"{key}[{i}]")
        rows.append(tuple(_parse_one(v, spec, f"{key}[{i}][{j}]", source)
                          for j, v in enumerate(row)))
    return tuple(rows)


def _example(spec: QuantitySpec) -> str:
    from strapdown.config import describe_unit

    return "1 " + describe_unit(spec.quantity_unit)[1].split("'")[1] if spec.quantity_unit else "0"


def _convert_triad(raw: Mapping[str, Any], kind: str, source: str | None,
                   prefix: str) -> dict[str, Any]:
    """Validated raw triad table -> SI values (None = not given, 'off' = switched off)."""
    schema = _TRIAD_SCHEMAS[kind]
    out: dict[str, Any] = {}
    for key, spec in schema.items():
        value = raw.get(key)
        path = f"{prefix}.{key}"
        if value is None:
            out[key] = None
        elif isinstance(spec, QuantitySpec):
            out[key] = _parse_quantity_value(value, spec, path, source)
        elif key == "transfer_function":
            if value is False:
                out[key] = _OFF
            else:
                tf = validate(value, _TF_SCHEMA, source, prefix=path)
                try:
                    out[key] = TransferFunction(tuple(tf["num"]), tuple(tf["den"]),
                                                prewarp_hz=tf["prewarp"], label="configured")
                except ValueError as exc:
                    raise ConfigError(str(exc), file=source, key=path) from None
        else:
            out[key] = value
    given = [k for k in _GM_GROUP if out[k] is not None]
    if len(given) > 1:
        raise ConfigError(f"give only one of {', '.join(_GM_GROUP)} (got {', '.join(given)})",
                          file=source, key=f"{prefix}.{given[1]}")
    if out["bandwidth"] is not None and out["transfer_function"] is not None:
        raise ConfigError("give either bandwidth or transfer_function, not both", file=source,
                          key=f"{prefix}.transfer_function")
    return out


def _merge_triad(base: dict[str, Any], over: dict[str, Any]) -> dict[str, Any]:
    merged = dict(base)
    if any(over[k] is not None for k in _GM_GROUP):
        for k in _GM_GROUP + _GM_QUALIFIERS:
            merged[k] = None
    if over["transfer_function"] is not None:
        merged["bandwidth"] = None
    if over["bandwidth"] is not None:
        merged["transfer_function"] = None
    for k, v in over.items():
        if v is not None:
            merged[k] = v
    return merged


def _build_triad(si: dict[str, Any], kind: str, source: str | None, prefix: str) -> TriadErrors:
    def fail(key: str, message: str) -> ConfigError:
        return ConfigError(message, file=source, key=f"{prefix}.{key}")

    def get(key: str, default: Any = 0.0) -> Any:
        v = si.get(key)
        return default if v is None else v

    kw: dict[str, Any] = {}
    tau = si["bias_correlation_time"]
    gm_key = next((k for k in _GM_GROUP if si[k] is not None), None)
    flicker = gm_key == "bias_instability" and si["bias_instability_model"] != "gauss_markov"
    if si["bias_instability_range"] is not None and not flicker:
        raise fail("bias_instability_range", "applies to bias_instability with "
                                             "bias_instability_model = 'flicker' only")
    if flicker:
        value = np.asarray(si[gm_key], dtype=float)
        if (value < 0).any():
            raise fail(gm_key, "must be >= 0")
        if tau is not None:
            raise fail("bias_correlation_time",
                       "the flicker model of bias_instability has no single correlation "
                       "time; set bias_instability_model = 'gauss_markov' for one "
                       "Gauss-Markov process, or give bias_gm_sigma")
        kw["bias_instability"] = value
        if si["bias_instability_range"] is not None:
            kw["bias_instability_range"] = si["bias_instability_range"]
    elif gm_key is not None:
        value = np.asarray(si[gm_key], dtype=float)
        if (value < 0).any():
            raise fail(gm_key, "must be >= 0")
        if tau is None:
            if (value > 0).any():
                raise fail("bias_correlation_time", f"missing; required with {gm_key}"
                           + (" and bias_instability_model = 'gauss_markov'"
                              if gm_key == "bias_instability" else "")
                           + " (a time such as '100 s', or 'inf' with bias_gm_driving)")
            tau = _INF
        tau_a = np.asarray(tau, dtype=float)
        if (tau_a <= 0).any():
            raise fail("bias_correlation_time", "must be > 0")
        if gm_key != "bias_gm_driving" and (~np.isfinite(tau_a) & (value > 0)).any():
            raise fail("bias_correlation_time",
                       f"{gm_key} needs a finite correlation time; for a random-walk bias "
                       "(tau = inf) give its intensity as bias_gm_driving")
        kw["gm_tau"] = tau_a
        if gm_key == "bias_instability":
            kw["gm_sigma"] = FLICKER_FLOOR * value / GM_ALLAN_PEAK
        elif gm_key == "bias_gm_sigma":
            kw["gm_sigma"] = value
        else:
            kw["gm_driving"] = value
    kw["bias"] = get("bias")
    kw["bias_turn_on"] = get("bias_turn_on")
    kw["white_noise"] = get("arw" if kind == "gyro" else "vrw")
    kw["random_walk"] = get("rate_random_walk" if kind == "gyro" else "acceleration_random_walk")
    for key in ("scale_factor", "scale_factor_asymmetry", "scale_factor_quadratic",
                "misalignment_alpha", "misalignment_beta", "cross_coupling", "bias_temperature",
                "scale_factor_temperature"):
        kw[key] = get(key)
    if kind == "gyro":
        kw["g_sensitivity"] = get("g_sensitivity")
    else:
        kw["lever_arms"] = get("lever_arms")
    q = si["quantization"]
    kw["quantization"] = 0.0 if q in (None, _OFF) else q
    r = si["range"]
    kw["measurement_range"] = _INF if r in (None, _OFF) else r
    bw, tf = si["bandwidth"], si["transfer_function"]
    try:
        if tf not in (None, _OFF):
            kw["bandwidth"] = tf
        elif bw not in (None, _OFF):
            shape = si["bandwidth_shape"] or "oscillatory_lead"
            if shape == "oscillatory_lead":
                kw["bandwidth"] = TransferFunction.oscillatory_lead(
                    bw, 1.3 if si["resonant_peak"] is None else si["resonant_peak"],
                    4.0 if si["lead_ratio"] is None else si["lead_ratio"])
            else:
                kw["bandwidth"] = TransferFunction.butterworth(
                    bw, 2 if si["bandwidth_order"] is None else si["bandwidth_order"])
    except ValueError as exc:
        raise fail("bandwidth", str(exc)) from None
    try:
        return TriadErrors(**kw)
    except ValueError as exc:
        msg = str(exc)
        name = re.split(r"[\s:]", msg, maxsplit=1)[0]
        key = {"white_noise": "arw" if kind == "gyro" else "vrw",
               "random_walk": "rate_random_walk" if kind == "gyro" else "acceleration_random_walk",
               "measurement_range": "range", "gm_tau": "bias_correlation_time",
               "gm_sigma": gm_key, "gm_driving": gm_key}.get(name, name)
        path = f"{prefix}.{key}" if key in _TRIAD_SCHEMAS[kind] else prefix
        raise ConfigError(msg, file=source, key=path) from None


# ---------------------------------------------------------------- benchmark
class BenchmarkResult(NamedTuple):
    """Result of :func:`benchmark_apply`."""

    samples_per_second: float
    peak_bytes_per_sample: float
    n: int
    seconds: float
    preset: str


def benchmark_apply(n: int = 2_000_000, preset: str = "stim300", repeats: int = 3,
                    seed: int = 0) -> BenchmarkResult:
    """Speed and memory of :meth:`ImuModel.apply` on increments in and out.

    Builds ``n`` samples of a moving body (increments), applies the preset's
    full model ``repeats`` times (after a small warm-up that compiles the
    kernels) and reports the best rate; then measures the peak traced memory
    (:mod:`tracemalloc`) of creating the input and running ``apply`` once,
    divided by ``n`` (input and output included).
    """
    model = ImuModel.from_preset(preset)
    dt = model.dt

    def make_input(m: int) -> tuple[np.ndarray, np.ndarray]:
        g = np.empty((m, 3))
        a = np.empty((m, 3))
        g[:, 0] = 0.1 * dt
        g[:, 1] = -0.05 * dt
        g[:, 2] = 0.02 * dt
        a[:, 0] = 0.5 * dt
        a[:, 1] = 0.1 * dt
        a[:, 2] = -9.8 * dt
        g[0] = a[0] = 0.0
        return g, a

    wg, wa = make_input(1000)
    model.apply(None, wg, wa, "increments", np.random.default_rng(seed))
    g, a = make_input(n)
    best = _INF
    for r in range(max(1, repeats)):
        t0 = time.perf_counter()
        model.apply(None, g, a, "increments", np.random.default_rng(seed + r))
        best = min(best, time.perf_counter() - t0)
    del g, a
    tracemalloc.start()
    try:
        tracemalloc.reset_peak()
        g, a = make_input(n)
        out = model.apply(None, g, a, "increments", np.random.default_rng(seed))
        peak = tracemalloc.get_traced_memory()[1]
        del out, g, a
    finally:
        tracemalloc.stop()
    return BenchmarkResult(n / best, peak / n, n, best, model.name or preset)
