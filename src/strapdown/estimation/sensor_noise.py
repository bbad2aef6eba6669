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

The criterion: Allan variance coverage
--------------------------------------
The Allan variance ``A(T) = σ_A²(T)`` of a rate error is additive over
independent terms, and over an averaging time ``T`` it measures how much
the error's mean changes from one interval ``T`` to the next — what an
aided filter must cover between the measurements that let it re-estimate
the bias. The filter's own triad model has (IEEE Std 952-1997 Annex C)::

    A_f(T) = N_f² / T + K_f² T / 3                                   (1)

(white noise plus bias random walk). The sensor's is ``A_s(T)``: the exact
curve of the model (:meth:`~strapdown.imu.model.TriadErrors.allan_deviation`:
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

on log-spaced grids (20 points per decade; solved exactly by :func:`_solve_cover_lp`).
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

from ..config import G0, ConfigError, Spec, read_toml, validate
from ..earth import RATE as EARTH_RATE
from ..imu.model import (FLICKER_FLOOR, ImuModel, TriadErrors, gauss_markov_allan_variance)

__all__ = ["SensorNoise", "Dynamics", "TYPICAL_DYNAMICS", "DYNAMICS", "BAND", "CONSUMER_MEMS",
           "noise_from_model", "noise_from_preset", "noise_from_file", "noise_from_datasheet",
           "noise_from_allan", "cover_allan", "filter_allan_variance"]

_DEG = math.pi / 180.0
_DEG_H = _DEG / 3600.0
_MG = 1e-3 * G0
#: Averaging times [s] over which the mapped noise should exceed the sensor least (3).
BAND = (1.0, 1000.0)
#: Averaging times [s] over which the mapped noise covers the sensor, above ``dt`` (2).
COVER_MAX = 1.0e5
_PER_DECADE = 20
#: Relative margin on the covering Allan variance (tangency between grid points).
_MARGIN = 1e-4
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


# ----------------------------------------------------------------------------- the LP
def filter_allan_variance(T: Any, white: float, random_walk: float) -> np.ndarray:
    """Allan variance (1) of white noise ``white`` plus a random walk ``random_walk``.

    ``A_f(T) = white² / T + random_walk² T / 3`` [unit²] at averaging times ``T`` [s].
    """
    T = np.asarray(T, dtype=float)
    return white ** 2 / T + random_walk ** 2 * T / 3.0


def _grid(lo: float, hi: float) -> np.ndarray:
    n = max(2, int(math.ceil(_PER_DECADE * math.log10(hi / lo))) + 1)
    return np.logspace(math.log10(lo), math.log10(hi), n)


def cover_allan(avar, dt: float, band: tuple[float, float] = BAND,
                cover_max: float = COVER_MAX) -> tuple[float, float]:
    """White noise and random-walk density whose Allan variance covers ``avar``.

    Solves the linear programme (3) of the module docstring: the pair
    ``(N_f, K_f)`` with ``A_f(T) = N_f²/T + K_f² T/3 >= avar(T)`` for
    ``dt <= T <= cover_max`` that minimizes ``Σ A_f / avar`` over ``band``.

    Parameters
    ----------
    avar
        Callable: averaging times [s] (1-D array) -> sensor Allan variance (same shape).
    dt
        Sample interval [s] (shortest averaging time).
    band, cover_max
        Averaging times of the objective and upper end of the coverage [s].

    Returns
    -------
    (white, random_walk)
        ``N_f`` [unit·√s] and ``K_f`` [unit/√s].
    """
    lo = float(dt)
    if not (math.isfinite(lo) and lo > 0):
        raise ValueError(f"dt must be finite and > 0, got {dt!r}")
    T_c = _grid(lo, max(cover_max, 10 * lo))
    a_c = np.asarray(avar(T_c), dtype=float)
    b_lo, b_hi = max(band[0], lo), max(band[1], 10 * max(band[0], lo))
    T_o = _grid(b_lo, b_hi)
    a_o = np.asarray(avar(T_o), dtype=float)
    if not (np.all(np.isfinite(a_c)) and np.all(a_c >= 0) and np.all(np.isfinite(a_o))):
        raise ValueError("sensor Allan variance must be finite and >= 0")
    pos = a_c > 0
    if not pos.any():
        return 0.0, 0.0
    # scale the unknowns: x1 = s1 y1, x2 = s2 y2 with the constraints of order one
    s1 = float(np.max(a_c * T_c))
    s2 = float(np.max(3.0 * a_c / T_c))
    ref = np.maximum(a_o, np.max(a_o) * 1e-30)
    c = np.array([np.sum(s1 / T_o / ref), np.sum(s2 * T_o / 3.0 / ref)])
    c = c / np.max(c)
    # a point whose variance is negligible against both terms' scales cannot bind; dropping
    # it keeps the coefficients within the solver's range (HiGHS "model error" otherwise,
    # e.g. the grade_esg preset: flicker of 1e-5 deg/h next to its white noise)
    pos &= (a_c * T_c > 1e-12 * s1) | (3.0 * a_c / T_c > 1e-12 * s2)
    # (s1/T y1 + s2 T/3 y2) / a >= 1 where a > 0
    y = _solve_cover_lp(c, np.column_stack([s1 / T_c[pos] / a_c[pos],
                                            s2 * T_c[pos] / 3.0 / a_c[pos]]))
    if y is not None:
        x1, x2 = y[0] * s1, y[1] * s2
    else:
        # coefficients beyond the solver's range (quantization ~1e-6 next to a 1e-17
        # flicker floor, e.g. grade_ring_laser): the split cover -- white noise covering
        # every T <= T*, random walk every T >= T*, each with margin 2 -- at the best T*
        x1, x2 = _split_cover(T_c, a_c, T_o, ref)
    # guard the solver's tolerance and the grid: scale up to coverage on a 10x denser grid
    T_d = np.logspace(math.log10(T_c[0]), math.log10(T_c[-1]), 10 * T_c.size)
    a_d = np.asarray(avar(T_d), dtype=float)
    ok = a_d > 0
    ratio = float(np.min(filter_allan_variance(T_d[ok], math.sqrt(x1), math.sqrt(x2))
                         / a_d[ok]))
    scale = max(1.0, 1.0 / ratio) * (1.0 + _MARGIN)   # margin for between the grid points
    x1, x2 = x1 * scale, x2 * scale
    return math.sqrt(x1), math.sqrt(x2)


#: largest constraint coefficient of the LP of :func:`cover_allan` that is solved (the
#: limit of the HiGHS solver the cover was first computed with, ``large_matrix_value``)
_LP_MAX_COEF = 1e15


def _solve_cover_lp(c: np.ndarray, a: np.ndarray) -> tuple[float, float] | None:
    """Exact minimum of the two-variable linear programme of :func:`cover_allan`.

    ``minimize c1 y1 + c2 y2  subject to  a_i1 y1 + a_i2 y2 >= 1,  y >= 0``
    with ``c > 0`` and ``a_i1, a_i2 > 0``. The feasible region is convex and
    unbounded up and right; its lower boundary ``y2 = max(0, max_i (1 - a_i1 y1) / a_i2)``
    is a convex, piecewise-linear, decreasing function of ``y1`` and the optimum of
    a bounded LP is one of its vertices (Chvátal 1983, *Linear Programming*, ch. 3;
    Megiddo 1983 for the two-variable case). The walk starts at the vertex on the
    ``y2`` axis, ``(0, max_i 1/a_i2)``, and follows the boundary to the right while
    the objective decreases along the current edge, ``c1 - c2 a_j1/a_j2 < 0``; the
    next vertex is the first crossing of a flatter constraint line,
    ``y1 = (a_i2 - a_j2) / (a_j1 a_i2 - a_i1 a_j2)``, or the ``y1`` axis at
    ``1 / a_j1``. Each edge is flatter than the last: at most ``m + 1`` steps,
    ``O(m)`` each (``m`` constraints, ~150).

    Parameters
    ----------
    c
        Objective coefficients (2,), both > 0.
    a
        Constraint rows (m, 2), all > 0.

    Returns
    -------
    (y1, y2) or None
        The minimizer; None (not solved, the caller falls back) when a coefficient
        is beyond :data:`_LP_MAX_COEF` or not finite and > 0.
    """
    c = np.asarray(c, dtype=float)
    a = np.asarray(a, dtype=float)
    if a.size == 0:
        return 0.0, 0.0
    if not (np.all(np.isfinite(a)) and np.all(a > 0) and np.all(c > 0)
            and float(np.max(a)) <= _LP_MAX_COEF):
        return None
    a1, a2 = a[:, 0], a[:, 1]
    slope = a1 / a2                        # the boundary line i falls by slope_i per unit y1
    # start: the highest line at y1 = 0 (smallest a_i2), the flattest of those
    top = np.flatnonzero(a2 == np.min(a2))
    j = int(top[np.argmin(slope[top])])
    y1, y2 = 0.0, 1.0 / float(a2[j])
    while c[0] - c[1] * slope[j] < 0.0:    # the objective falls along edge j
        flat = np.flatnonzero(slope < slope[j])
        u_axis = 1.0 / float(a1[j])
        if flat.size:
            det = a1[j] * a2[flat] - a1[flat] * a2[j]
            u = (a2[flat] - a2[j]) / det
            u_min = float(np.min(u))
        if not flat.size or u_axis <= u_min:
            return u_axis, 0.0             # on the y1 axis: the objective rises beyond
        nxt = flat[u == u_min]
        i = int(nxt[np.argmin(slope[nxt])])
        det_i = float(a1[j] * a2[i] - a1[i] * a2[j])
        y1 = max(float(a2[i] - a2[j]) / det_i, 0.0)    # >= 0 but for rounding
        y2 = max(float(a1[j] - a1[i]) / det_i, 0.0)
        j = i
    return y1, y2


def _split_cover(T_c: np.ndarray, a_c: np.ndarray, T_o: np.ndarray, ref: np.ndarray
                 ) -> tuple[float, float]:
    """``(N², K²)`` with ``N²/T >= 2 a(T)`` for ``T <= T*`` and ``K² T/3 >= 2 a(T)`` for
    ``T >= T*`` (so ``A_f >= a`` everywhere), ``T*`` on the grid minimizing the objective
    ``Σ A_f / a`` over the band (the fallback of :func:`cover_allan`)."""
    best = (math.inf, 0.0, 0.0)
    for k in range(len(T_c) + 1):
        n2 = 2.0 * float(np.max(a_c[:k] * T_c[:k])) if k else 0.0
        k2 = 2.0 * float(np.max(3.0 * a_c[k:] / T_c[k:])) if k < len(T_c) else 0.0
        cost = float(np.sum((n2 / T_o + k2 * T_o / 3.0) / ref))
        if cost < best[0]:
            best = (cost, n2, k2)
    return best[1], best[2]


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
    or the error terms in catalogue units (:data:`strapdown.imu.model.IMU_SCHEMA`);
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
    from ..config import _line_of, key_lines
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


# ----------------------------------------------------------------------------- datasheet
def _q(unit: str, doc: str, *, positive: bool = False) -> Spec:
    """An optional datasheet figure >= 0 (0: the sensor has no such error), or > 0
    with ``positive`` (white noise: every real sensor has some, and the filter's
    process noise of attitude and velocity is made of it)."""
    return Spec(unit=unit, default=None, min=0.0, exclusive_min=positive, doc=doc)


#: Keys of :func:`noise_from_datasheet` (values with units).
DATASHEET_SCHEMA: dict[str, Spec] = {
    "rate": Spec(unit="Hz", default="100 Hz", min=1e-9, doc="output rate"),
    "arw": _q("rad/s**0.5", "angle random walk, e.g. '0.15 deg/sqrt(h)'", positive=True),
    "vrw": _q("m/s/sqrt(s)", "velocity random walk, e.g. '0.07 m/s/sqrt(h)' or '50 ug/sqrt(Hz)'",
              positive=True),
    "gyro_bias_instability": _q("rad/s", "IEEE-952 bias instability B, e.g. '0.5 deg/h'"),
    "accel_bias_instability": _q("m/s**2", "IEEE-952 bias instability B, e.g. '0.05 mg'"),
    "gyro_bias_turn_on": _q("rad/s", "turn-on (run-to-run) bias σ"),
    "accel_bias_turn_on": _q("m/s**2", "turn-on (run-to-run) bias σ"),
    "gyro_rate_random_walk": _q("rad/s/sqrt(s)", "rate random walk, e.g. '0.1 deg/h/sqrt(h)'"),
    "accel_random_walk": _q("m/s**2/sqrt(s)", "acceleration random walk"),
    "gyro_scale_factor": _q("", "scale-factor error, e.g. '500 ppm'"),
    "accel_scale_factor": _q("", "scale-factor error, e.g. '300 ppm'"),
    "gyro_misalignment": _q("rad", "misalignment of each axis, e.g. '1 mrad'"),
    "accel_misalignment": _q("rad", "misalignment of each axis, e.g. '1 mrad'"),
    "g_sensitivity": _q("rad/s/(m/s**2)", "gyro g-sensitivity, e.g. '1 deg/h/g'"),
    "gyro_nonlinearity": _q("", "gyro scale-factor non-linearity at gyro_range, e.g. '25 ppm'"),
    "gyro_range": Spec(unit="rad/s", default=None, min=1e-12, doc="range of gyro_nonlinearity"),
    "accel_nonlinearity": _q("", "accelerometer non-linearity at accel_range"),
    "accel_range": Spec(unit="m/s**2", default=None, min=1e-12,
                        doc="range of accel_nonlinearity"),
}


def noise_from_datasheet(table: Mapping[str, Any], states: int = 15, *,
                         dynamics: Dynamics | str | None = None, band: tuple[float, float] = BAND,
                         source: str | None = "<datasheet>") -> SensorNoise:
    """Map datasheet figures (values with units) onto the filter's noise.

    ``table`` keys (:data:`DATASHEET_SCHEMA`; unknown keys are errors naming the
    closest known one): ``arw, vrw, gyro_bias_instability,
    accel_bias_instability`` (IEEE-952 ``B``: flicker, Allan floor 0.664 B over
    1 s … 1e5 s), optional ``gyro_bias_turn_on, accel_bias_turn_on,
    gyro_rate_random_walk, accel_random_walk, gyro_scale_factor,
    accel_scale_factor, gyro_misalignment, accel_misalignment`` (tilt ``m``
    of each axis: ``α = β = m/√2``), ``g_sensitivity``, ``gyro_nonlinearity``
    with ``gyro_range`` (quadratic ``NL / range``), the same for the
    accelerometer, ``rate`` (default 100 Hz). Then :func:`noise_from_model`.

    Raises
    ------
    ConfigError
        Unknown key, missing unit, wrong dimension, naming ``source`` and the key.
    """
    t = validate(dict(table), DATASHEET_SCHEMA, source)
    for sensor in ("gyro", "accel"):
        if t[f"{sensor}_nonlinearity"] is not None and t[f"{sensor}_range"] is None:
            raise ConfigError(f"{sensor}_nonlinearity needs {sensor}_range (the input at "
                              "which it is specified)", file=source, key=f"{sensor}_range")

    def v(key: str) -> float:
        return 0.0 if t[key] is None else float(t[key])

    def triad(s: str, white: str) -> dict[str, Any]:
        mis = v(f"{s}_misalignment") / math.sqrt(2.0)
        nl = v(f"{s}_nonlinearity")
        kw = dict(white_noise=v(white), bias_instability=v(f"{s}_bias_instability"),
                  bias_turn_on=v(f"{s}_bias_turn_on"),
                  random_walk=v("gyro_rate_random_walk" if s == "gyro" else "accel_random_walk"),
                  scale_factor=v(f"{s}_scale_factor"), misalignment_alpha=mis,
                  misalignment_beta=mis,
                  scale_factor_quadratic=nl / t[f"{s}_range"] if nl > 0 else 0.0)
        return kw

    try:
        gyro = TriadErrors(g_sensitivity=v("g_sensitivity"), **triad("gyro", "arw"))
        accel = TriadErrors(**triad("accel", "vrw"))
        model = ImuModel(gyro, accel, float(t["rate"]), name="datasheet")
    except ValueError as exc:
        raise ConfigError(str(exc), file=source) from None
    return noise_from_model(model, states, dynamics=dynamics, band=band,
                            source=f"datasheet {source}" if source else "datasheet")


# ----------------------------------------------------------------------------- Allan fit
#: Assumed turn-on bias in units of the bias instability when an Allan record gives none.
ALLAN_TURN_ON_FACTOR = 10.0


def _allan_fit_tables(result: Mapping[str, Any]) -> tuple[dict[str, dict], float]:
    if not isinstance(result, Mapping):
        raise TypeError("result must be the dict of strapdown.analysis.allan.allan_from_file")
    fit = result.get("fit")
    if not isinstance(fit, Mapping) or not fit:
        raise ValueError("the Allan result has no noise fit ('fit' is empty: run the "
                         "analysis with fit=True)")
    rate = result.get("rate")
    if rate is None or not (float(rate) > 0):
        raise ValueError("the Allan result has no sample rate ('rate')")
    missing = [s for s in ("gyro", "accel") if s not in fit]
    if missing:
        raise ValueError(f"the Allan result has no {missing[0]} fit (analyse all six "
                         "columns for the filter noise)")
    return {s: fit[s] for s in ("gyro", "accel")}, float(rate)


def _fit_value(terms: Mapping[str, Any], name: str) -> float:
    e = terms.get(name)
    return 0.0 if e is None or e.get("value") is None else float(e["value"])


def noise_from_allan(result: Mapping[str, Any], *, gyro_bias_turn_on: float | None = None,
                     accel_bias_turn_on: float | None = None, band: tuple[float, float] = BAND
                     ) -> SensorNoise:
    """Map an Allan analysis (:func:`strapdown.analysis.allan.allan_from_file`) onto the filter.

    The sensor's Allan variance per triad is the fitted curve ``Σ c_k T^p_k``
    (quantization, white, flat, random walk, ramp) of every axis, the flat term
    raised to ``(0.664 B)²`` with ``B`` the reading ``min σ / 0.664`` where
    that is larger; the largest axis is covered by (2)-(3) from the sample
    interval up to 1e5 s. A static record says nothing about the turn-on bias
    nor about misalignment or scale factors: the initial bias σ is
    ``gyro_bias_turn_on`` / ``accel_bias_turn_on`` [rad/s, m/s²] if given, else
    :data:`ALLAN_TURN_ON_FACTOR` × B (assumed, recorded in the notes), combined
    with the flicker's stationary σ (2.37 B); the scale-factor σ keep the
    :class:`SensorNoise` defaults (1000 ppm) and no unmodelled dynamic terms
    are added (15 states of a sensor whose misalignment is unknown: add it
    through :func:`noise_from_datasheet` if it matters).

    Raises
    ------
    ValueError
        No fit, no rate, or a sensor missing from the result.
    """
    fits, rate = _allan_fit_tables(result)
    dt = 1.0 / rate
    out: dict[str, dict[str, float]] = {}
    notes: dict[str, Any] = {"states": 15, "rate_hz": rate, "band_s": list(band),
                             "crossover_s": {}}
    from ..imu.model import flicker_components
    flick_sig = float(np.sqrt(np.sum(flicker_components()[1] ** 2)))
    for sensor, axes in fits.items():
        if not isinstance(axes, Mapping) or not axes:
            raise ValueError(f"the Allan result has no {sensor} axes")
        coefs: list[list[tuple[float, int]]] = []
        b_max = 0.0
        white_max = 0.0
        for axis, terms in axes.items():
            row = []
            for name, e in terms.items():
                c, p = float(e.get("coefficient", 0.0)), int(e.get("power", 0))
                if name == "bias_instability":
                    b = max(_fit_value(terms, name), float(e.get("fit_value") or 0.0))
                    b_max = max(b_max, b)
                    c = max(c, (FLICKER_FLOOR * b) ** 2)
                if name == "white":
                    white_max = max(white_max, _fit_value(terms, name))
                row.append((c, p))
            coefs.append(row)

        def avar(T: np.ndarray, coefs=coefs) -> np.ndarray:
            T = np.asarray(T, dtype=float)
            return np.max([sum(c * T ** p for c, p in row) for row in coefs], axis=0)

        white, rw = cover_allan(avar, dt, band)
        given = gyro_bias_turn_on if sensor == "gyro" else accel_bias_turn_on
        turn_on = ALLAN_TURN_ON_FACTOR * b_max if given is None else float(given)
        sigma = math.sqrt(turn_on ** 2 + (flick_sig * b_max) ** 2)
        extra = max(white ** 2 - white_max ** 2, 0.0)
        notes["crossover_s"][sensor] = (math.sqrt(3.0 * extra) / rw if rw > 0 and extra > 0
                                        else None)
        notes[f"{sensor}_bias_instability"] = b_max
        notes[f"{sensor}_turn_on"] = (f"given {turn_on!r}" if given is not None else
                                      f"assumed {ALLAN_TURN_ON_FACTOR:g} B = {turn_on!r} "
                                      "(a static record has no turn-on bias)")
        floor = _FLOOR["gyro_bias" if sensor == "gyro" else "accel_bias"]
        out[sensor] = {"white": white, "rw": rw, "sigma": max(sigma, floor)}
    notes["not_converted"] = ["misalignment, scale factors, g-sensitivity (not in a static "
                              "record)"]
    src = f"Allan analysis of '{result.get('file', '<data>')}'"
    return SensorNoise(arw=out["gyro"]["white"], vrw=out["accel"]["white"],
                       sigma_gyro_bias=out["gyro"]["sigma"],
                       sigma_accel_bias=out["accel"]["sigma"],
                       gyro_bias_driving=out["gyro"]["rw"], accel_bias_driving=out["accel"]["rw"],
                       source=src, notes=notes)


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
