r"""Drift of the modelled inertial frame from a band-limited gyro under coning (thesis Fig. 3.3).

Motion and gyro
---------------
Pure coning in inertial space, half-angle θ, angular frequency Ω = 2π f
(:func:`strapdown.motion.analytic.coning_inertial`):

.. math::

    \omega_{ib}^b(t) = [-\Omega\sin\theta\,\sin\Omega t,\;
                        \Omega\sin\theta\,\cos\Omega t,\; -\Omega(1-\cos\theta)] .

The gyro is a linear link ``H(s)`` on each axis. In steady state its response to a
sinusoid is the sinusoid scaled by ``A = |H(jΩ)|`` and shifted by ``φ = arg H(jΩ)``, and
the constant z rate is scaled by the static gain ``H(0)``; so the measured rate, and
its increments over any interval, are in closed form (:func:`filtered_coning_increments`)
and the study needs no time-domain filtering: the only error besides the gyro's is the
attitude algorithm's (its *residual*).

Analytic law
------------
The measured rate is a vector ``w0 = [0, AΩ sinθ, -H(0) Ω(1-cosθ)]`` rotating about body z
at -Ω (``ω_m(t) = R_z(-Ωt - φ) w0``, up to the constant phase). The kinematics
``C' = C [ω_m×]`` then have the exact solution ``C(t) = C0 exp(t[u×]) exp(-Ωt[ẑ×])``
with ``u = w0 + Ω ẑ`` (Savage, *Strapdown Analytics* 2nd ed., sec. 7.1.1.1.1 derives the
A = 1 case), so at every whole coning period the computed frame has turned by
``(Ω - |u|) T`` about the fixed axis ``C0 u``: a steady drift of the modelled inertial
frame

.. math::

    \dot\varepsilon = \Omega\Big(1 - \sqrt{A^2\sin^2\theta + (1 - H(0)(1-\cos\theta))^2}\Big)
    \;\approx\; \Omega(1-\cos\theta)\,(1 - A^2)\quad(H(0) = 1,\ \theta \ll 1),

(:func:`linear_gyro_drift`, :func:`analytic_drift`). For A = 1 it vanishes (the cone is
fully sensed); for A = 0 (a gyro that passes nothing above its bandwidth — the thesis's
"undetected cone", eq. 3.39) it is exactly ``Ω(1 - cosθ)`` (:func:`undetected_cone_drift`),
≈ 219 arcsec/s for 10′ at 40 Hz (the thesis rounds it to 200 arcsec/s with ``Ωθ²/2``
and f in Hz). A resonant gyro with A > 1 below its bandwidth gives a drift of the
opposite sign. The drift is signed here: positive when the computed frame lags the
cone (the sense of the undetected cone).

Measurement
-----------
:func:`measure_drift`: the error quaternion of the modelled inertial frame
``E = q_comp ⊗ q_true*`` at the update nearest each whole coning period, its rotation
vector fitted by a straight line; the drift is the slope (arcsec/s). Over whole periods
the periodic part of the error cancels (it is exactly periodic for the linear gyro, see
above), so the slope is the mean drift rate.

Measured (default resolution: 4 kHz gyro, quaternion ``rk4`` with 2 increments per
update, ≥ 10 periods and ≥ 1 s per point; 42 points in ≈ 1 s on 2 cores)
---------------------------------------------------------------------------------------
- ideal gyro: drift = algorithm residual, e.g. 1.1e-4 arcsec/s at 10′/40 Hz,
  4.1e-3 at 1°/40 Hz, 1.1e-2 at 10′/100 Hz (falls ×16 from 2 to 4 kHz: 4th order);
- brick wall below the coning frequency: Ω(1 - cos θ) to 1e-9 (219.32 arcsec/s at
  10′/40 Hz, 7895.5 at 1°/40 Hz);
- thesis link: 109.66 arcsec/s at 10′/40 Hz (law Ω(1-cosθ)(1-A²) 109.66, A = 0.7071),
  -0.5635 arcsec/s at 1°/1 Hz (A = 1.00143, law -0.5635), -0.0157 at 10′/1 Hz; the
  simulation meets the exact law to 3.4e-6 and the small-angle law to 1.3e-4 relative
  at all 42 default points (the residual is below 1 % of the law at every one).
  The drift changes sign near 30 Hz
  (A = 1 there after the 1.3 peak at 19 Hz).
- The thesis quotes 0.006 arcsec/s (1°/1 Hz) and 10.8 arcsec/s (10′/40 Hz). Under the
  law these need |H(1 Hz)| ≈ 1 ± 1.5e-5 and |H(40 Hz)| ≈ 0.975: the thesis's measured RVG
  link is not recoverable from "0.707 at 40 Hz, peak 1.3" alone, and no linear link with
  |H(40 Hz)| = 0.707 gives 10.8 arcsec/s at 10′/40 Hz in this model (it gives 110).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from strapdown import rotation as rot
from strapdown.imu.transfer_function import TransferFunction
from strapdown.mechanization.attitude import integrate_attitude

__all__ = ["ARCSEC", "ARCMIN", "IdealGyro", "BrickWallGyro", "make_gyro", "gyro_gain",
           "filtered_coning_increments", "coning_quat", "measure_drift", "linear_gyro_drift",
           "analytic_drift", "undetected_cone_drift", "bandwidth_drift_case",
           "bandwidth_drift", "plot_bandwidth", "THESIS_FIG_3_3"]

ARCSEC = math.pi / 180.0 / 3600.0
ARCMIN = math.pi / 180.0 / 60.0

#: The simulated values the thesis quotes beside Fig. 3.3 (sec. 3.4):
#: ``(half-angle [rad], frequency [Hz], drift [arcsec/s])``.
THESIS_FIG_3_3 = ((math.radians(1.0), 1.0, 0.006), (10 * ARCMIN, 40.0, 10.8))


@dataclass(frozen=True)
class IdealGyro:
    """Infinite-bandwidth gyro: ``H(jω) = 1`` at every frequency."""

    label: str = "ideal (infinite bandwidth)"

    def response(self, f_hz: Any) -> np.ndarray:
        """Complex frequency response ``H(j2πf) = 1``."""
        return np.ones(np.shape(np.atleast_1d(f_hz)), dtype=complex)

    def describe(self) -> dict[str, Any]:
        """JSON-ready description."""
        return {"type": "ideal", "label": self.label}


@dataclass(frozen=True)
class BrickWallGyro:
    """Gyro passing sinusoids below ``cutoff_hz`` unchanged and nothing above (thesis eq. 3.39).

    Not a realizable link; it gives the bound of the "undetected cone". The static gain
    is 1 (the constant z rate of the cone is sensed).
    """

    cutoff_hz: float
    label: str = ""

    def __post_init__(self) -> None:
        if not self.cutoff_hz > 0 or not math.isfinite(self.cutoff_hz):
            raise ValueError(f"cutoff_hz must be positive and finite, got {self.cutoff_hz!r}")

    def response(self, f_hz: Any) -> np.ndarray:
        """``1`` for ``|f| <= cutoff_hz``, ``0`` above."""
        f = np.abs(np.atleast_1d(np.asarray(f_hz, dtype=float)))
        return np.where(f <= self.cutoff_hz, 1.0, 0.0).astype(complex)

    def describe(self) -> dict[str, Any]:
        """JSON-ready description."""
        return {"type": "brickwall", "cutoff_hz": self.cutoff_hz,
                "label": self.label or f"brick wall at {self.cutoff_hz:g} Hz"}


Gyro = Any   # TransferFunction | IdealGyro | BrickWallGyro (anything with .response(f_hz))


def make_gyro(spec: Any = "thesis") -> Gyro:
    """A gyro link from a short specification.

    ``'thesis'`` (default): :meth:`TransferFunction.thesis_gyro` (RVG-like oscillatory ×
    correcting link, 40 Hz at the 0.707 level, resonant peak 1.3); ``'ideal'``;
    ``'brickwall:F'`` (cut-off F Hz); ``'butter:F[:order]'``; ``'tf:n0,n1,..;d0,d1,..'``
    (numerator; denominator, highest power of s first, s in rad/s); an object with
    ``response`` is returned as is; a pair ``(num, den)`` becomes a TransferFunction.
    """
    if hasattr(spec, "response"):
        return spec
    if isinstance(spec, (tuple, list)) and len(spec) == 2:
        return TransferFunction(tuple(spec[0]), tuple(spec[1]), label="user transfer function")
    if not isinstance(spec, str):
        raise ValueError(f"unknown gyro specification {spec!r}")
    s = spec.strip().lower()
    try:
        if s == "thesis":
            return TransferFunction.thesis_gyro()
        if s == "ideal":
            return IdealGyro()
        if s.startswith("brickwall:"):
            return BrickWallGyro(float(s.split(":", 1)[1]))
        if s.startswith("butter:"):
            parts = s.split(":")
            return TransferFunction.butterworth(float(parts[1]),
                                                int(parts[2]) if len(parts) > 2 else 2)
        if s.startswith("tf:"):
            num, den = s[3:].split(";")
            return TransferFunction(tuple(float(x) for x in num.split(",")),
                                    tuple(float(x) for x in den.split(",")),
                                    label=f"transfer function {spec[3:]}")
    except (ValueError, IndexError) as exc:
        raise ValueError(f"bad gyro specification {spec!r}: {exc}") from None
    raise ValueError(f"unknown gyro specification {spec!r}; valid: 'thesis', 'ideal', "
                     "'brickwall:F', 'butter:F[:order]', 'tf:num;den'")


def gyro_gain(gyro: Gyro, freq: float) -> tuple[complex, float]:
    """``(H(j2π freq), H(0))``: the complex gain at the coning frequency and the static gain."""
    h = complex(np.asarray(gyro.response([freq]))[0])
    h0 = complex(np.asarray(gyro.response([0.0]))[0])
    if abs(h0.imag) > 1e-12 * max(1.0, abs(h0)):
        raise ValueError(f"static gain of the gyro must be real, got {h0!r}")
    return h, float(h0.real)


def coning_quat(half_angle: float, omega: float, t: np.ndarray) -> np.ndarray:
    """True ``q_ib(t) = [cos(θ/2), sin(θ/2) cos Ωt, sin(θ/2) sin Ωt, 0]`` of the cone."""
    t = np.asarray(t, dtype=float)
    s, c = math.sin(0.5 * half_angle), math.cos(0.5 * half_angle)
    return np.stack([np.full_like(t, c), s * np.cos(omega * t), s * np.sin(omega * t),
                     np.zeros_like(t)], axis=-1)


def filtered_coning_increments(half_angle: float, freq: float, dt: float, n: int,
                               h: complex = 1.0, h0: float = 1.0) -> np.ndarray:
    r"""Exact increments of the coning rate passed through a linear link, steady state.

    With ``A = |h|``, ``φ = arg h``:

    .. math::

        \Delta\theta_k = \int_{t_{k-1}}^{t_k}\!\omega_m\,dt =
        [A\sin\theta\,(\cos(\Omega t_k+\varphi) - \cos(\Omega t_{k-1}+\varphi)),\;
         A\sin\theta\,(\sin(\Omega t_k+\varphi) - \sin(\Omega t_{k-1}+\varphi)),\;
         -H(0)\,\Omega(1-\cos\theta)\,\delta t],

    ``t_k = k δt``; the differences are taken in product-to-sum form, without
    cancellation at short intervals. ``h = h0 = 1`` gives the true increments.

    Returns
    -------
    ndarray (n, 3)
        Increments [rad] over ``[(k-1)δt, kδt]``, ``k = 1 … n``.
    """
    om = 2.0 * math.pi * freq
    amp, phi = abs(h), float(np.angle(h))
    k = np.arange(1, n + 1, dtype=float)
    mid = om * dt * (k - 0.5) + phi
    half = math.sin(0.5 * om * dt)
    out = np.empty((n, 3))
    st = amp * math.sin(half_angle)
    out[:, 0] = -2.0 * st * np.sin(mid) * half
    out[:, 1] = 2.0 * st * np.cos(mid) * half
    out[:, 2] = -h0 * om * 2.0 * math.sin(0.5 * half_angle) ** 2 * dt
    return out


def measure_drift(t: np.ndarray, q_true: np.ndarray, q_comp: np.ndarray, period: float,
                  axis: Sequence[float] = (0.0, 0.0, 1.0)) -> tuple[float, float]:
    r"""Mean drift rate of the modelled inertial frame [rad/s] over whole periods.

    ``E_k = q_comp ⊗ q_true*`` at the updates nearest to ``t = j · period``; the
    rotation vectors of ``E_k`` are fitted by a straight line in time (least squares).

    Returns
    -------
    magnitude, signed
        ``|slope|`` and ``-sign(slope · axis) |slope|`` (positive when the computed frame
        turns backwards about ``axis`` — the inertial cone axis — as with an undetected
        cone).
    """
    t = np.asarray(t, dtype=float)
    n_per = int(math.floor((t[-1] - t[0]) / period + 1e-9))
    if n_per < 2:
        raise ValueError("the run must span at least two whole periods")
    targets = t[0] + period * np.arange(n_per + 1)
    idx = np.unique(np.clip(np.searchsorted(t, targets - 0.5 * (t[1] - t[0])), 0, t.size - 1))
    err = rot.quat_mult(q_comp[idx], rot.quat_conj(q_true[idx]))
    rv = rot.rotvec_from_quat(err)
    tt = t[idx] - t[idx].mean()
    slope = (tt @ (rv - rv.mean(axis=0))) / (tt @ tt)
    mag = float(np.linalg.norm(slope))
    sgn = -1.0 if float(slope @ np.asarray(axis, dtype=float)) > 0 else 1.0
    return mag, sgn * mag


def linear_gyro_drift(half_angle: Any, freq: Any, gain: Any, static_gain: Any = 1.0) -> Any:
    r"""Exact drift [rad/s] of continuous integration of a linearly filtered cone.

    ``Ω (1 - sqrt(A² sin²θ + (1 - H(0)(1 - cos θ))²))`` with ``A = |gain|`` (module
    docstring); signed (positive = lag).
    """
    th = np.asarray(half_angle, dtype=float)
    om = 2.0 * np.pi * np.asarray(freq, dtype=float)
    a = np.abs(np.asarray(gain))
    omc = 2.0 * np.sin(0.5 * th) ** 2
    return om * (1.0 - np.sqrt((a * np.sin(th)) ** 2 + (1.0 - static_gain * omc) ** 2))


def analytic_drift(half_angle: Any, freq: Any, gain: Any) -> Any:
    r"""The analytic law ``Ω(1 - cos θ)(1 - A²)`` [rad/s] (small θ, static gain 1)."""
    th = np.asarray(half_angle, dtype=float)
    om = 2.0 * np.pi * np.asarray(freq, dtype=float)
    return om * 2.0 * np.sin(0.5 * th) ** 2 * (1.0 - np.abs(np.asarray(gain)) ** 2)


def undetected_cone_drift(half_angle: Any, freq: Any) -> Any:
    r"""Thesis eq. 3.39: drift of a gyro passing nothing at Ω, ``Ω(1 - cos θ)`` [rad/s]."""
    th = np.asarray(half_angle, dtype=float)
    return 2.0 * np.pi * np.asarray(freq, dtype=float) * 2.0 * np.sin(0.5 * th) ** 2


def bandwidth_drift_case(half_angle: float, freq: float, gyro: Any = "thesis",
                         rate: float = 4000.0, periods: int = 10,
                         representation: str = "quaternion", method: str = "rk4",
                         samples_per_update: int = 2, min_duration: float = 0.0
                         ) -> dict[str, Any]:
    r"""One point of Fig. 3.3: simulated and analytic drift for one amplitude and frequency.

    The gyro increments at (about) ``rate`` Hz are exact for the filtered cone
    (:func:`filtered_coning_increments`); the sample interval is adjusted so that a
    coning period holds a whole number of updates of ``samples_per_update`` samples.
    The attitude is integrated by :func:`integrate_attitude` over
    ``max(periods, min_duration·f)`` periods.

    Returns
    -------
    dict
        ``gain`` (|H(jΩ)|), ``phase_deg``, ``dt``, ``drift`` (signed simulated
        drift), ``drift_abs``, ``law`` (Ω(1-cosθ)(1-A²)), ``exact`` (continuous
        linear-gyro drift), ``undetected`` (Ω(1-cosθ)), ``residual`` (same algorithm
        with an ideal gyro), all drifts in arcsec/s.
    """
    g = make_gyro(gyro)
    h, h0 = gyro_gain(g, freq)
    n_per = int(samples_per_update)
    upd_per_period = max(2, int(round(rate / freq / n_per)))
    dt = 1.0 / (freq * upd_per_period * n_per)
    n_periods = max(int(periods), int(math.ceil(min_duration * freq)))
    n = n_periods * upd_per_period * n_per
    om = 2.0 * math.pi * freq
    q0 = coning_quat(half_angle, om, np.array([0.0]))[0]
    out: dict[str, Any] = {"gain": abs(h), "phase_deg": math.degrees(float(np.angle(h))),
                           "dt": dt, "duration": n * dt}
    for key, (hh, hh0) in (("drift", (h, h0)), ("residual", (1.0, 1.0))):
        inc = filtered_coning_increments(half_angle, freq, dt, n, hh, hh0)
        t, q = integrate_attitude(inc, dt, representation, method, n_per, q0=q0)
        mag, signed = measure_drift(t, coning_quat(half_angle, om, t), q, 1.0 / freq)
        out[key] = signed / ARCSEC
        if key == "drift":
            out["drift_abs"] = mag / ARCSEC
    out["law"] = float(analytic_drift(half_angle, freq, h)) / ARCSEC
    out["exact"] = float(linear_gyro_drift(half_angle, freq, h, h0)) / ARCSEC
    out["undetected"] = float(undetected_cone_drift(half_angle, freq)) / ARCSEC
    return out


def _bandwidth_point(amplitude_arcmin: float, freq: float, **kw: Any) -> dict[str, Any]:
    """Sweep worker: :func:`bandwidth_drift_case` with the amplitude in arcmin."""
    return bandwidth_drift_case(amplitude_arcmin * ARCMIN, freq, **kw)


def bandwidth_drift(amplitudes_arcmin: Sequence[float] = (60.0, 10.0),
                    freqs: Sequence[float] = (1, 2, 5, 10, 15, 20, 25, 30, 35, 40, 50, 60, 80,
                                              100),
                    gyro: Any = "thesis", rate: float = 4000.0, periods: int = 10,
                    min_duration: float = 1.0, representation: str = "quaternion",
                    method: str = "rk4", samples_per_update: int = 2,
                    workers: int | None = None, progress: bool = True) -> pd.DataFrame:
    """Fig. 3.3 table: drift versus coning frequency for each amplitude (one sweep).

    Returns
    -------
    pandas.DataFrame
        ``amplitude_arcmin, freq`` and the columns of :func:`bandwidth_drift_case`.
    """
    from .sweep import run_sweep
    freqs = [float(f) for f in freqs]
    amps = [float(a) for a in amplitudes_arcmin]
    if not freqs or any(not (f > 0 and math.isfinite(f)) for f in freqs):
        raise ValueError(f"frequencies must be positive, got {freqs!r}")
    if not amps or any(not (0 < a < 5400) for a in amps):
        raise ValueError(f"amplitudes must be in (0, 5400) arcmin, got {amps!r}")
    g = make_gyro(gyro)
    common = dict(gyro=g, rate=float(rate), periods=int(periods),
                  min_duration=float(min_duration), representation=representation,
                  method=method, samples_per_update=int(samples_per_update))
    cases = [{"amplitude_arcmin": a, "freq": f} for a in amps for f in freqs]
    df = run_sweep(_BandwidthWorker(common), cases, workers=workers, progress=progress,
                   description="bandwidth study")
    return df


class _BandwidthWorker:
    """Picklable closure of the common parameters of a bandwidth sweep."""

    def __init__(self, common: dict[str, Any]) -> None:
        self.common = common

    def __call__(self, amplitude_arcmin: float, freq: float) -> dict[str, Any]:
        return _bandwidth_point(amplitude_arcmin, freq, **self.common)


def plot_bandwidth(df: pd.DataFrame, gyro: Any = None, ax=None, title: str | None = None
                   ) -> Figure:
    """Fig. 3.3: |drift| versus frequency per amplitude, with the analytic law and bound."""
    if ax is None:
        fig = Figure(figsize=(8.0, 5.5))
        ax = fig.add_subplot()
    else:
        fig = ax.figure
    floor = 1e-9
    for i, (amp, g) in enumerate(df.groupby("amplitude_arcmin", sort=False)):
        g = g.sort_values("freq")
        col = f"C{i}"
        lbl = f"{amp:g}′" if amp < 60 else f"{amp / 60:g}°"
        ax.loglog(g["freq"], np.maximum(np.abs(g["drift"]), floor), "o-", color=col,
                  label=f"{lbl}: simulated")
        ax.loglog(g["freq"], np.maximum(np.abs(g["law"]), floor), "--", color=col,
                  label=f"{lbl}: Ω(1-cosθ)(1-A²)")
        ax.loglog(g["freq"], g["undetected"], ":", color=col, label=f"{lbl}: Ω(1-cosθ)")
    for th, f, d in THESIS_FIG_3_3:
        ax.loglog([f], [d], "k*", ms=11)
    ax.plot([], [], "k*", label="thesis (simulated)")
    ax.set_xlabel("coning frequency [Hz]")
    ax.set_ylabel("|drift of the modelled inertial frame| [arcsec/s]")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    ax.set_title(title or "Fig. 3.3: drift from the limited gyro bandwidth")
    fig.tight_layout()
    return fig
