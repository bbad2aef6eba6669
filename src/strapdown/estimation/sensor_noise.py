r"""Filter noise from the sensor: IMU error models mapped to the INS/GNSS filter's noise.

The error-state filter of :mod:`strapdown.estimation.integration` knows, per
sensor triad, a white noise (ARW ``N_f`` [rad/√s] / VRW [m/s/√s]), a bias
that is a random walk of density ``K_f`` (or a first-order Gauss–Markov), an
initial bias σ and, with 21 states, an initial scale-factor σ
(:class:`~strapdown.estimation.integration.IntegrationConfig`). A sensor
(:class:`~strapdown.imu.model.ImuModel`, a preset, a datasheet, an Allan
fit) has more: flicker bias instability, Gauss–Markov and random-walk
biases, turn-on and fixed biases, misalignment, g-sensitivity, scale-factor
asymmetry and non-linearity, quantization. This module maps the second onto
the first so that the filter is *consistent* — its σ covers the true errors —
rather than optimistic. All values are SI; catalogue units appear only in
:meth:`SensorNoise.to_table` / :meth:`SensorNoise.to_toml`.

This module holds the result (:class:`SensorNoise`), the assumed dynamics
(:class:`Dynamics`) and the mapping of a sensor model (:func:`noise_from_model`, from
a preset or a model file: :func:`noise_from_preset`, :func:`noise_from_file`); the
linear programme of the criterion below is :mod:`.sensor_noise_cover`, the other
sources are :mod:`.sensor_noise_datasheet` (a data sheet) and :mod:`.sensor_noise_allan`
(an Allan fit).

The criterion: Allan variance coverage
--------------------------------------
The Allan variance ``A(T) = σ_A²(T)`` of a rate error is additive over
independent terms, and over an averaging time ``T`` it measures how much
the error's mean changes from one interval ``T`` to the next — what an
aided filter must cover between the measurements that let it re-estimate
the bias. The filter's own triad model has (IEEE Std 952-1997 Annex C)::

    A_f(T) = N_f² / T + K_f² T / 3                                   (1)

(white noise plus bias random walk). The sensor's is ``A_s(T)``: the exact
curve of the model (:meth:`~strapdown.imu.triad.TriadErrors.allan_deviation`:
white ``N²/T``, flicker ``≈ (0.664 B)²`` over its range, Gauss–Markov
``σ² (τ/T)² (2u - 3 + 4e^{-u} - e^{-2u})``, ``u = T/τ``, random walk
``K² T/3``, quantization ``Q²/(4T²)``) plus the *unmodelled* terms below,
per axis; the largest axis is taken. We require

    A_f(T) >= A_s(T)   for every T in [dt, 1e5 s]                    (2)

(``dt`` the sample interval), and among the pairs ``(N_f², K_f²) >= 0``
that satisfy (2) we take the one that exceeds the sensor least on average
over the averaging times that matter for an aided INS,
``T ∈ [T_a, T_b] = [1 s, 1000 s]`` (the aiding interval to a long outage),
i.e. the linear programme

    minimize  Σ_{T_j ∈ [T_a, T_b]} A_f(T_j) / A_s(T_j)   subject to (2)   (3)

on log-spaced grids (20 points per decade; solved exactly by
:func:`~strapdown.estimation.sensor_noise_cover.cover_allan`).
Because (1) is linear in ``N_f²`` and ``K_f²``, (3) is a 2-variable LP;
its solution always contains the sensor's white noise (``N_f >= N`` by (2)
as ``T → dt``).

Flicker bias instability. IEEE-952 flicker noise of bias instability ``B``
has the flat Allan deviation ``F = 0.664 B`` over its range. No single pair
matches a flat floor, but the pair tangent to it at ``T_c``,

    N_c² = F² T_c / 2,   K_c² = 3 F² / (2 T_c)
    A_c(T) = (F² / 2) (T_c / T + T / T_c) >= F²   for all T          (4)

(arithmetic–geometric mean), covers it *everywhere*, equal to it only at
``T_c``; a random walk alone (``K√(T/3)``) would be below the floor at
every ``T < 3 F²/K²``, and a single Gauss–Markov (Allan peak ``0.617 σ`` at
``1.89 τ``) below it on both sides of its peak: both optimistic. The LP (3)
chooses ``T_c`` by itself: where the sensor's white noise already dominates
the floor (``T < (N/F)²``: 735 s for the STIM300 gyro, 12.8 s for its
accelerometers) extra white noise is nearly free and the crossover moves
up; with little white noise (HG1700 accelerometers, ``(N/F)² = 3 ms``) it
sits in the middle of ``[T_a, T_b]``, about 30 s. This is the spirit of Van
Dierendonck, McGraw & Brown (1984), who approximate a clock's flicker
``h_{-1}`` in a Kalman filter by shares of its white and random-walk
terms. A sensor Gauss–Markov bias enters (2) through its exact curve (it is
covered, e.g., by its own ``K_eq² = 2σ²/τ`` alone, since
``A_GM(T) <= 2 σ² T / (3τ)``); a sensor random walk ``K`` forces
``K_f >= K`` at large ``T``.

Initial bias σ. The filter starts with the bias unknown to

    σ_b0² = b_fixed² + σ_on² + σ_F² + σ_GM² + Σ c_k²                  (5)

per axis (largest axis): the fixed bias (unknown to the filter), the
turn-on σ, the stationary σ of the flicker components
(``σ_F = B (Σ_q σ_q²)^{1/2}``, 2.37 B for the default 1 s … 1e5 s range),
the Gauss–Markov σ (finite τ), and the constant parts ``c_k`` of the
unmodelled terms below (at 1 g, level).

Scale factor σ (21 states): the linear scale-factor error plus the diagonal
of the cross-coupling matrix, largest axis (a 1 ppm floor where the model
has none: the filter needs σ > 0).

Unmodelled effects as honest added noise
----------------------------------------
Effects of the sensor model that the 15/21 error states do not have are
turned into bias-like errors for assumed *typical dynamics*
(:class:`Dynamics`: rms angular rate ``Ω``, rms change ``a`` of the
non-gravitational specific force, manoeuvre duration ``τ_m``; default
:data:`TYPICAL_DYNAMICS` = 4 °/s, 1 m/s², 20 s; :data:`DYNAMICS` has
``"car"`` 4 °/s, 1 m/s², 5 s and ``"aircraft"`` 2 °/s, 1 m/s², 30 s, rounded
up from the rms of the example scenarios, whose peak rates reach 20-30 °/s;
a level attitude with ``|f| = g``), split into a constant part ``c`` (goes
into the initial bias σ, (5)) and a part of rms ``u`` that the manoeuvres
switch on, off and reverse. For axis ``i``, with
``m_i`` the norm of the off-diagonal row ``i`` of the sensitive-axis matrix
(misalignment angles and cross-coupling), ``k_i`` the scale factor (with the
coupling diagonal), ``a_i`` its asymmetry, ``q_i`` the quadratic
coefficient, ``G_i`` row ``i`` of the g-sensitivity, ``r_i`` the
accelerometer lever arm, ``ω_e`` the Earth rate:

=====================  ===========================  ==========================
effect                 gyro: c, u                   accelerometer: c, u
=====================  ===========================  ==========================
misalignment           ``m ω_e``, ``m Ω``           ``m g``, ``m a``
scale factor (15 st.)  ``k ω_e``, ``k Ω``           ``k g``, ``k a``
asymmetry              ``a ω_e``, ``a Ω``           ``a g``, ``a a``
quadratic              —, ``q Ω²``                  ``q g²``, ``q (2 g a + a²)``
g-sensitivity          ``|G_i| g``, ``|G_i| a``     —
size effect            —                            —, ``|r_i| Ω²``
quantization           in ``A_s`` (``Q²/(4T²)``)    in ``A_s``
=====================  ===========================  ==========================

The manoeuvre parts of one axis are added linearly, ``u_i = Σ u_k``
(they are driven by the same motion, so not independent), and the sum is
taken as a Gauss–Markov process of σ ``u_i`` and correlation time ``τ_m``
(a random telegraph signal — turns left, right, none — has exactly this
autocorrelation) whose Allan variance is added to ``A_s`` in (2); taking
``|m_i| Ω`` for the rate error of axis ``i`` assumes the whole rate
perpendicular to it, the pessimistic side. Not converted
(listed in :attr:`SensorNoise.notes`): temperature terms (no temperature
profile), the bandwidth filter's dynamic lag, saturation, the angular
acceleration part of the size effect. With the 21-state filter the linear
scale factor is a state and not converted.

Consequences, e.g. STIM300 (1 mrad misalignment): ``u = 1 mrad × 4 °/s =
14.4 °/h`` on the gyros — far above its 0.5 °/h bias instability — so the
filter's ARW (0.15 → 0.9 °/√h) and gyro bias random walk grow accordingly:
with its misalignment and manoeuvres, this IMU *is* a much noisier sensor for
a 15/21-state filter than its Allan curve at rest says. Pass the vehicle's
dynamics (:data:`DYNAMICS`) to tighten it, or estimate the misalignment
(``IntegrationConfig(misalignment=True)``) and map with ``misalignment=False``.

Default for an unknown sensor
-----------------------------
:data:`CONSUMER_MEMS` (15 states, :data:`TYPICAL_DYNAMICS`): consumer MEMS
class figures, on the pessimistic side of datasheets of the Bosch BMI088 /
BMI160 and TDK InvenSense ICM-20948 / MPU-6000 class (gyro noise density
0.007-0.015 °/s/√Hz = ARW 0.4-0.9 °/√h, zero-rate offset ±1-5 °/s,
sensitivity tolerance ±1-3 %, cross-axis 1-2 %; accelerometer noise
120-230 µg/√Hz = VRW 0.07-0.14 m/s/√h, zero-g offset ±20-80 mg; typical
gyro bias instability 5-20 °/h from published Allan analyses): ARW
0.6 °/√h, gyro bias instability 20 °/h, gyro turn-on σ 0.5 °/s, VRW
0.15 m/s/√h, accelerometer bias instability 0.2 mg, turn-on σ 30 mg,
scale factors 1 % / 0.5 %, misalignment 10 mrad, g-sensitivity 0.1 °/s/g.

References
----------
IEEE Std 952-1997, Annex C (Allan variance of the noise terms). A. J. Van
Dierendonck, J. B. McGraw, R. G. Brown, "Relationship between Allan
variances and Kalman filter parameters", 16th PTTI Meeting, 1984. N. El-Sheimy,
H. Hou, X. Niu, "Analysis and modeling of inertial sensors using Allan
variance", IEEE TIM 57(1), 2008. Groves, *Principles of GNSS, Inertial, and
Multisensor Integrated Navigation Systems*, 2nd ed. (2013), §4.4, §14.2.
"""
from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..config import G0, ConfigError, read_toml
from ..earth import RATE as EARTH_RATE
from ..imu.model import ImuModel
from ..imu.noise_processes import gauss_markov_allan_variance
from ..imu.triad import TriadErrors
from .sensor_noise_cover import BAND, cover_allan, filter_allan_variance

__all__ = ["SensorNoise", "Dynamics", "TYPICAL_DYNAMICS", "DYNAMICS", "CONSUMER_MEMS",
           "noise_from_model", "noise_from_preset", "noise_from_file"]

_DEG = math.pi / 180.0
_DEG_H = _DEG / 3600.0
_MG = 1e-3 * G0
#: Floors of the initial σ where the model has no such error (the filter needs σ > 0).
_FLOOR = {"gyro_bias": 1e-3 * _DEG_H, "accel_bias": 1e-6 * G0, "scale": 1e-6}


@dataclass(frozen=True)
class Dynamics:
    """Assumed vehicle dynamics for the unmodelled effects (module docstring).

    Parameters
    ----------
    rate
        RMS angular rate Ω [rad/s] over a run (manoeuvres and straight parts).
    accel
        RMS non-gravitational change ``a`` [m/s²] of the specific force in body axes.
    tau
        Manoeuvre duration τ_m [s] (correlation time of the switched errors).
    """

    rate: float = 4.0 * _DEG
    accel: float = 1.0
    tau: float = 20.0

    def __post_init__(self) -> None:
        for key in ("rate", "accel", "tau"):
            v = float(getattr(self, key))
            if not (math.isfinite(v) and v >= 0) or (key == "tau" and v <= 0):
                raise ValueError(f"Dynamics.{key} must be finite and "
                                 f"{'> 0' if key == 'tau' else '>= 0'}, got {v!r}")


#: Default dynamics (rms rate 4 °/s, rms acceleration change 1 m/s², 20 s manoeuvres).
TYPICAL_DYNAMICS = Dynamics()
#: Dynamics of vehicle classes, rounded up from the rms of the example scenarios
#: (``examples/scenarios``: car drive 3.3 °/s and 0.9 m/s²; aircraft flight 1.2 °/s and
#: 0.6 m/s²; the demo flight 2.0 °/s and 0.9 m/s²).
DYNAMICS: dict[str, Dynamics] = {
    "generic": TYPICAL_DYNAMICS,
    "car": Dynamics(rate=4.0 * _DEG, accel=1.0, tau=5.0),
    "aircraft": Dynamics(rate=2.0 * _DEG, accel=1.0, tau=30.0),
}


@dataclass(frozen=True)
class SensorNoise:
    """Noise of an IMU for the INS/GNSS filter, SI units.

    Parameters
    ----------
    arw, vrw
        White rate noise: angle random walk [rad/√s], velocity random walk
        [m/s/√s] (the sensor's plus the added white share, module docstring).
    sigma_gyro_bias, sigma_accel_bias
        Initial bias σ [rad/s, m/s²] (eq. 5).
    gyro_bias_driving, accel_bias_driving
        Bias driving term: random-walk density [rad/s/√s, m/s²/√s] for
        ``bias_model = "random_walk"``, steady-state σ [rad/s, m/s²] for
        ``"gauss_markov"``.
    bias_model, bias_tau
        ``"random_walk"`` (``bias_tau`` None) or ``"gauss_markov"``
        (correlation time ``bias_tau`` [s]).
    sigma_gyro_scale, sigma_accel_scale
        Initial scale-factor σ [-].
    source
        Where the numbers came from (preset, file, datasheet, Allan fit).
    notes
        Details: states and dynamics assumed, the unmodelled terms converted
        and their levels, the crossover times, what was not converted.
    """

    arw: float
    vrw: float
    sigma_gyro_bias: float
    sigma_accel_bias: float
    gyro_bias_driving: float
    accel_bias_driving: float
    bias_model: str = "random_walk"
    bias_tau: float | None = None
    sigma_gyro_scale: float = 1e-3
    sigma_accel_scale: float = 1e-3
    source: str = ""
    notes: dict = field(default_factory=dict, compare=False)

    def __post_init__(self) -> None:
        if self.bias_model not in ("random_walk", "gauss_markov"):
            raise ValueError(f"bias_model must be 'random_walk' or 'gauss_markov', got "
                             f"{self.bias_model!r}")
        if self.bias_model == "gauss_markov":
            if self.bias_tau is None or not (math.isfinite(self.bias_tau) and self.bias_tau > 0):
                raise ValueError("bias_model 'gauss_markov' needs a finite bias_tau > 0")
        elif self.bias_tau is not None:
            raise ValueError("bias_tau applies to bias_model 'gauss_markov' only")
        for key in ("arw", "vrw", "gyro_bias_driving", "accel_bias_driving"):
            v = getattr(self, key)
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f"{key} must be finite and >= 0, got {v!r}")
        for key in ("sigma_gyro_bias", "sigma_accel_bias", "sigma_gyro_scale",
                    "sigma_accel_scale"):
            v = getattr(self, key)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"{key} must be finite and > 0, got {v!r}")

    def config_kwargs(self, states: int = 15) -> dict[str, Any]:
        """Keyword arguments of :class:`~strapdown.estimation.integration.IntegrationConfig`.

        ``IntegrationConfig(states=states, **noise.config_kwargs(states), ...)``.
        Raises ValueError for ``states=15`` when the noise was built for 21
        states (the linear scale factor would then be unmodelled and not
        covered); 15-state noise in a 21-state filter is only pessimistic.
        """
        if states not in (15, 21):
            raise ValueError(f"states must be 15 or 21, got {states!r}")
        built = self.notes.get("states")
        if states == 15 and built == 21:
            raise ValueError("this noise was mapped for 21 states (scale factors estimated); "
                             "for a 15-state filter map it with states=15")
        return {"arw": float(self.arw), "vrw": float(self.vrw),
                "sigma_gyro_bias": float(self.sigma_gyro_bias),
                "sigma_accel_bias": float(self.sigma_accel_bias),
                "gyro_bias_instability": float(self.gyro_bias_driving),
                "accel_bias_instability": float(self.accel_bias_driving),
                "bias_model": self.bias_model,
                "bias_tau": None if self.bias_tau is None else float(self.bias_tau),
                "sigma_gyro_scale": float(self.sigma_gyro_scale),
                "sigma_accel_scale": float(self.sigma_accel_scale)}

    def allan_variance(self, T: Any) -> dict[str, np.ndarray]:
        """The filter model's Allan variance (1) per triad: ``{"gyro": ..., "accel": ...}``."""
        if self.bias_model != "random_walk":
            raise NotImplementedError("allan_variance of the random-walk model only")
        return {"gyro": filter_allan_variance(T, self.arw, self.gyro_bias_driving),
                "accel": filter_allan_variance(T, self.vrw, self.accel_bias_driving)}

    def to_table(self) -> dict[str, str]:
        """The ``[integration]`` noise keys in catalogue units (strings with units).

        Keys of :func:`strapdown.workflows.navigate.load_navigate_config`:
        ``arw, vrw, sigma_gyro_bias, sigma_accel_bias``, the bias driving
        (``gyro_bias_random_walk, accel_bias_random_walk`` for the random
        walk; ``bias_model, bias_tau, gyro_bias_instability,
        accel_bias_instability`` for the Gauss–Markov),
        ``sigma_gyro_scale, sigma_accel_scale``.
        """
        fmt = "{:.10g} {}".format
        t: dict[str, str] = {
            "arw": fmt(self.arw / _DEG * 60.0, "deg/sqrt(h)"),
            "vrw": fmt(self.vrw * 60.0, "m/s/sqrt(h)"),
            "sigma_gyro_bias": fmt(self.sigma_gyro_bias / _DEG_H, "deg/h"),
            "sigma_accel_bias": fmt(self.sigma_accel_bias / _MG, "mg"),
        }
        if self.bias_model == "random_walk":
            t["bias_model"] = "random_walk"
            t["gyro_bias_random_walk"] = fmt(self.gyro_bias_driving / _DEG_H * 60.0,
                                             "deg/h/sqrt(h)")
            t["accel_bias_random_walk"] = fmt(self.accel_bias_driving / _MG * 60.0,
                                              "mg/sqrt(h)")
        else:
            t["bias_model"] = "gauss_markov"
            t["bias_tau"] = fmt(self.bias_tau, "s")
            t["gyro_bias_instability"] = fmt(self.gyro_bias_driving / _DEG_H, "deg/h")
            t["accel_bias_instability"] = fmt(self.accel_bias_driving / _MG, "mg")
        t["sigma_gyro_scale"] = fmt(self.sigma_gyro_scale * 1e6, "ppm")
        t["sigma_accel_scale"] = fmt(self.sigma_accel_scale * 1e6, "ppm")
        return t

    def to_toml(self) -> str:
        """An ``[integration]`` TOML table (:meth:`to_table`) with the source as comments."""
        lines = ["# Filter noise mapped from the sensor (strapdown.estimation.sensor_noise)",
                 f"# source: {_one_line(self.source)}"]
        for key in ("states", "dynamics", "crossover_s"):
            if key in self.notes:
                lines.append(f"# {key}: {_one_line(str(self.notes[key]))}")
        lines.append("[integration]")
        for key, value in self.to_table().items():
            lines.append(f'{key} = "{value}"')
        return "\n".join(lines) + "\n"


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


# ----------------------------------------------------------------------------- from a model
def _row_norms(mat: np.ndarray, off_diagonal: bool) -> np.ndarray:
    m = np.array(mat, dtype=float)
    if off_diagonal:
        m = m - np.diag(np.diag(m))
    return np.sqrt(np.sum(m * m, axis=1))


def _unmodelled(tr: TriadErrors, kind: str, states: int, dyn: Dynamics,
                misalignment_states: bool = False
                ) -> tuple[np.ndarray, np.ndarray, dict[str, Any]]:
    """Constant parts ``c`` (root-sum-square per axis) and manoeuvre parts ``u`` (sum per
    axis) of the effects the error states lack, and their levels (SI) for the notes."""
    gyro = kind == "gyro"
    sens = tr.sensitive_axes()
    mis = np.zeros(3) if misalignment_states else _row_norms(sens, off_diagonal=True)
    k = np.abs(np.asarray(tr.scale_factor, float)) + np.abs(np.diag(sens) - 1.0)
    asym = np.abs(np.asarray(tr.scale_factor_asymmetry, float))
    quad = np.abs(np.asarray(tr.scale_factor_quadratic, float))
    W, a, g = dyn.rate, dyn.accel, G0
    terms: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    if gyro:
        terms["misalignment"] = (mis * EARTH_RATE, mis * W)
        if states == 15:
            terms["scale_factor"] = (k * EARTH_RATE, k * W)
        terms["scale_factor_asymmetry"] = (asym * EARTH_RATE, asym * W)
        terms["scale_factor_quadratic"] = (np.zeros(3), quad * W ** 2)
        gs = _row_norms(tr.g_sensitivity, off_diagonal=False)
        terms["g_sensitivity"] = (gs * g, gs * a)
    else:
        terms["misalignment"] = (mis * g, mis * a)
        if states == 15:
            terms["scale_factor"] = (k * g, k * a)
        terms["scale_factor_asymmetry"] = (asym * g, asym * a)
        terms["scale_factor_quadratic"] = (quad * g ** 2, quad * (2 * g * a + a * a))
        r = _row_norms(tr.lever_arms, off_diagonal=False)
        terms["size_effect"] = (np.zeros(3), r * W ** 2)
    const = np.sqrt(sum(c ** 2 for c, _ in terms.values()))
    dyn_u = sum(u for _, u in terms.values())
    levels = {name: {"constant": float(np.max(c)), "manoeuvre": float(np.max(u))}
              for name, (c, u) in terms.items() if np.max(c) > 0 or np.max(u) > 0}
    return const, np.asarray(dyn_u, float), levels


def _triad_noise(tr: TriadErrors, kind: str, states: int, dt: float, dyn: Dynamics,
                 band: tuple[float, float], misalignment_states: bool = False
                 ) -> dict[str, Any]:
    const, u, levels = _unmodelled(tr, kind, states, dyn, misalignment_states)

    def avar(T: np.ndarray) -> np.ndarray:
        a = tr.allan_deviation(T) ** 2                      # (len(T), 3)
        if np.any(u > 0):
            a = a + gauss_markov_allan_variance(np.asarray(T)[:, None], u[None, :], dyn.tau)
        return np.max(a, axis=1)

    white, rw = cover_allan(avar, dt, band)
    flick = np.asarray(tr.flicker_sigma, float)
    sig_f = np.sqrt(np.sum(flick ** 2, axis=0)) if flick.size else np.zeros(3)
    gm = np.where(np.isfinite(tr.gm_tau), np.asarray(tr.gm_sigma, float), 0.0)
    sigma_b = np.sqrt(np.asarray(tr.bias, float) ** 2 + np.asarray(tr.bias_turn_on) ** 2
                      + sig_f ** 2 + gm ** 2 + const ** 2)
    scale = (np.abs(np.asarray(tr.scale_factor, float))
             + np.abs(np.diag(tr.sensitive_axes()) - 1.0))
    # where the white share took over: the crossover of the added pair (4)
    extra = max(white ** 2 - float(np.max(tr.white_noise)) ** 2, 0.0)
    t_c = math.sqrt(3.0 * extra / rw ** 2) if rw > 0 and extra > 0 else None
    return {"white": white, "random_walk": rw, "sigma_bias": float(np.max(sigma_b)),
            "sigma_scale": float(np.max(scale)), "unmodelled": levels,
            "crossover_s": t_c, "sensor_white": float(np.max(tr.white_noise))}


def _dynamics(dynamics: Dynamics | str | None) -> Dynamics:
    if dynamics is None:
        return TYPICAL_DYNAMICS
    if isinstance(dynamics, Dynamics):
        return dynamics
    if isinstance(dynamics, str) and dynamics in DYNAMICS:
        return DYNAMICS[dynamics]
    raise ValueError(f"dynamics must be a Dynamics or one of {', '.join(DYNAMICS)}; "
                     f"got {dynamics!r}")


def _check_states(states: int) -> int:
    if states not in (15, 21):
        raise ValueError(f"states must be 15 or 21, got {states!r}")
    return int(states)


def noise_from_model(model: ImuModel, states: int = 15, *,
                     dynamics: Dynamics | str | None = None, band: tuple[float, float] = BAND,
                     misalignment_states: bool = False, source: str | None = None
                     ) -> SensorNoise:
    """Map an :class:`~strapdown.imu.model.ImuModel` onto the filter's noise.

    The mapping of the module docstring: white noise and bias random walk
    from the Allan coverage (2)-(3) of the model's curve plus the unmodelled
    terms, initial bias σ (5), scale-factor σ.

    Parameters
    ----------
    model
        The sensor model (its rate sets the shortest averaging time).
    states
        15 or 21: with 15 the linear scale factor is an unmodelled effect.
    dynamics
        Assumed dynamics of the unmodelled effects: a :class:`Dynamics` or a
        name of :data:`DYNAMICS` (default :data:`TYPICAL_DYNAMICS`).
    band
        Averaging times [s] where the excess over the sensor is minimized.
    misalignment_states
        The filter estimates the sensor-axis misalignment
        (``IntegrationConfig(misalignment=True)``): do not convert it.
    source
        Text for :attr:`SensorNoise.source` (default: the model's name and citation).

    Returns
    -------
    SensorNoise
        ``bias_model = "random_walk"``.
    """
    states = _check_states(states)
    dyn = _dynamics(dynamics)
    if not isinstance(model, ImuModel):
        raise TypeError("model must be an ImuModel")
    g = _triad_noise(model.gyro, "gyro", states, model.dt, dyn, band, misalignment_states)
    a = _triad_noise(model.accel, "accel", states, model.dt, dyn, band, misalignment_states)
    src = source or (f"IMU model '{model.name}'" if model.name else "IMU model") + \
        (f" ({model.source})" if model.source else "")
    notes = {
        "states": states,
        "dynamics": {"rate_deg_s": dyn.rate / _DEG, "accel_m_s2": dyn.accel,
                     "tau_s": dyn.tau},
        "band_s": list(band), "rate_hz": model.rate,
        "misalignment_states": bool(misalignment_states),
        "crossover_s": {"gyro": g["crossover_s"], "accel": a["crossover_s"]},
        "sensor_white": {"arw_rad_sqrt_s": g["sensor_white"], "vrw_m_s_sqrt_s": a["sensor_white"]},
        "unmodelled": {"gyro": g["unmodelled"], "accel": a["unmodelled"]},
        "not_converted": ["temperature terms (no temperature profile)",
                          "bandwidth (dynamic lag)", "saturation",
                          "angular-acceleration part of the size effect"],
    }
    return SensorNoise(
        arw=g["white"], vrw=a["white"],
        sigma_gyro_bias=max(g["sigma_bias"], _FLOOR["gyro_bias"]),
        sigma_accel_bias=max(a["sigma_bias"], _FLOOR["accel_bias"]),
        gyro_bias_driving=g["random_walk"], accel_bias_driving=a["random_walk"],
        bias_model="random_walk", bias_tau=None,
        sigma_gyro_scale=max(g["sigma_scale"], _FLOOR["scale"]),
        sigma_accel_scale=max(a["sigma_scale"], _FLOOR["scale"]),
        source=src, notes=notes)


def noise_from_preset(name: str, states: int = 15, *, dynamics: Dynamics | str | None = None,
                      band: tuple[float, float] = BAND, misalignment_states: bool = False,
                      **overrides: Any) -> SensorNoise:
    """:func:`noise_from_model` of ``ImuModel.from_preset(name, **overrides)``.

    ``overrides`` are ``[imu]`` keys in catalogue units (e.g. ``rate=200``); the
    rate sets the shortest averaging time (quantization).

    Raises
    ------
    ConfigError
        Unknown preset (listing the names).
    """
    model = ImuModel.from_preset(name, **overrides)
    return noise_from_model(model, states, dynamics=dynamics, band=band,
                            misalignment_states=misalignment_states,
                            source=f"preset '{model.name}': {model.source}")


def noise_from_file(path: str | Path, states: int = 15, *, dynamics: Dynamics | str | None = None,
                    band: tuple[float, float] = BAND) -> SensorNoise:
    """:func:`noise_from_model` of the ``[imu]`` table of a TOML file.

    The file is a sensor model as ``strapdown simulate`` reads it (a scenario,
    or a file with only an ``[imu]`` table): ``preset = ...`` with overrides,
    or the error terms in catalogue units (:data:`strapdown.imu.model_config.IMU_SCHEMA`);
    without ``imu.rate`` the scenario's ``run.rate`` is used.

    Raises
    ------
    ConfigError
        Missing, unreadable or non-UTF-8 file, invalid TOML (naming the file and
        line); no ``[imu]`` table, or a bad key in it (naming the file and the dotted key).
    """
    name = str(path)
    # missing, a folder, unreadable, not UTF-8, invalid TOML (with its line): names the file
    doc, _ = read_toml(path)
    table = doc.get("imu")
    if not isinstance(table, Mapping):
        raise ConfigError("no [imu] table (the sensor model: preset = '...' and/or error "
                          "terms, as for strapdown simulate)", file=name, key="imu")
    table = dict(table)
    run = doc.get("run")
    if "rate" not in table and isinstance(run, Mapping) and "rate" in run:
        rate = run["rate"]
        table["rate"] = rate if isinstance(rate, str) else f"{float(rate)!r} Hz"
    model = _with_lines(name, lambda: ImuModel.from_config(table, name))
    return noise_from_model(model, states, dynamics=dynamics, band=band,
                            source=f"file '{name}'" + (f", preset '{model.name}'"
                                                       if model.name else ""))


def _with_lines(name: str, build):
    """Run ``build``; a ConfigError without a line gets the line of its key in ``name``."""
    from ..config.files import _line_of, key_lines
    try:
        return build()
    except ConfigError as exc:
        if exc.row is not None or not exc.key:
            raise
        try:
            row = _line_of(exc.key, key_lines(Path(name).read_text(encoding="utf-8")))
        except (OSError, UnicodeDecodeError):
            row = None
        raise ConfigError(exc.message, file=exc.file or name, row=row, key=exc.key) from None


# ----------------------------------------------------------------------------- default
def _consumer_mems_model() -> ImuModel:
    """Consumer MEMS IMU class (module docstring; pessimistic datasheet figures)."""
    mis = 10e-3 / math.sqrt(2.0)
    gyro = TriadErrors(white_noise=0.6 * _DEG / 60.0, bias_instability=20.0 * _DEG_H,
                       bias_turn_on=0.5 * _DEG, scale_factor=1e-2, misalignment_alpha=mis,
                       misalignment_beta=mis, g_sensitivity=0.1 * _DEG / G0)
    accel = TriadErrors(white_noise=0.15 / 60.0, bias_instability=0.2 * _MG,
                        bias_turn_on=30.0 * _MG, scale_factor=5e-3, misalignment_alpha=mis,
                        misalignment_beta=mis)
    return ImuModel(gyro, accel, 100.0, name="consumer_mems",
                    source="consumer MEMS class (Bosch BMI088/BMI160, InvenSense "
                           "ICM-20948/MPU-6000 datasheet ranges, pessimistic side)")


#: Robust default for an unknown sensor: consumer MEMS class, 15 states, typical dynamics.
CONSUMER_MEMS: SensorNoise = noise_from_model(_consumer_mems_model(), 15)
