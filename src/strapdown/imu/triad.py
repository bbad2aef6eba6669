r"""Error parameters of one sensor triad (gyros or accelerometers), in SI.

:class:`TriadErrors` holds the error terms of one triad — biases, in-run bias
instability, white noise, random walk, scale factor, misalignment, cross-coupling,
g-sensitivity, quantization, range, bandwidth, temperature coefficients, lever arms —
and their theoretical Allan deviation; :func:`_build_triad` makes one from a parsed
``[imu.gyro]`` / ``[imu.accel]`` table (:mod:`strapdown.imu.model_config`). The
measurement equation that uses them is in :mod:`strapdown.imu.model`.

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
  default 1 s … 1e5 s; :func:`~strapdown.imu.noise_processes.flicker_components`;
  :mod:`strapdown.imu.noise_processes`). Each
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

References
----------
Thesis (Ukrainian), §3.4 (error groups, Table 3.1) and §3.5 (misalignment angles α_i,
β_i, Fig. 3.7). IEEE Std 952-1997. Titterton & Weston, *Strapdown Inertial Navigation
Technology*, 2nd ed. (2004), ch. 4, 6.
"""
from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from strapdown.config import ConfigError, validate
from strapdown.imu.model_config import _GM_GROUP, _OFF, _TRIAD_SCHEMAS, _convert_triad
from strapdown.imu.noise_processes import (FLICKER_FLOOR, FLICKER_RANGE, GM_ALLAN_PEAK,
                                           _check_range, _flicker_design,
                                           gauss_markov_allan_variance)
from strapdown.imu.transfer_function import TransferFunction

__all__ = ["TriadErrors"]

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



# ---------------------------------------------------------------- from a parsed table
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
