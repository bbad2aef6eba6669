r"""Drift of the modelled inertial frame from level quantization of gyro output (thesis Fig. 3.4).

An integrating gyro (rate-integrating or pulse-rebalanced; thesis sec. 3.4) outputs the
integral of the rate in whole units of its least significant bit ``q`` (LSB), carrying
the remainder to the next reading, so the *cumulative* output is the quantized true
integral:

.. math::

    \Theta^q_k = q\,\operatorname{round}\big((\Theta(t_k) + r_0)/q\big),\qquad
    \Delta\theta^q_k = \Theta^q_k - \Theta^q_{k-1},

``Θ(t) = ∫_0^t ω_ib^b dt`` the exact angle (closed form for the cone,
``[sinθ (cos Ωt - 1), sinθ sin Ωt, -Ω(1-cosθ) t]``) and ``r_0`` the initial residual,
uniform in ``±q/2``. This is the quantizer with residual carry of
:class:`strapdown.imu.model.ImuModel` (each increment's error is the difference of two
errors bounded by ``q/2``, so the error of the summed angle never grows), written in
closed form so that it costs no per-sample loop.

The errors of the increments are bounded but correlated with the motion; under coning
the non-commutativity of the attitude update (the ``½ Δθ × δθ`` terms, Savage,
*Strapdown Analytics* 2nd ed., sec. 7.1.1.1; Titterton & Weston sec. 11.2.1) rectifies them
into a mean drift of the modelled inertial frame. It is largest when the LSB is
comparable to the increment per cycle, and falls as the cycle lengthens (fewer,
larger increments per second). With ``q = 0`` only the algorithm's own coning residual
is left.

The attitude is a quaternion integrated by the classical 3rd-order method (``kutta3``,
thesis sec. 3.4) from the increments read once per cycle (``samples_per_update = 1``;
the rate over a cycle is then constant, as in the thesis's processing); the drift is
measured as in :func:`strapdown.analysis.bandwidth.measure_drift` (slope of the
error rotation vector over whole coning periods).

Two quantizers are studied. Without carry (each reading rounded, the remainder lost)
the z reading ``Ω(1-cosθ) h`` of the cone — 0.197″ per ms at 1°/1 Hz — is rounded on
its own; below ``q/2`` it is never seen and the whole coning rate, 197 arcsec/s, becomes
drift (the thesis's "three orders above the required total drift" and its conclusion
that for 1–2 ms cycles the LSB must be fractions of an arcsecond); for longer cycles the
drift is the rounding error per second ``|Ω(1-cosθ)h - q round(Ω(1-cosθ)h/q)|/h``, a
sawtooth in ``h`` under the falling envelope ``q/(2h)``. With residual carry the error
of the summed angle stays below ``q`` and the drift is far smaller.

Measured (default resolution: LSB 0, 0.01, 0.1, 1, 5″; 10 cycle lengths 0.5–20 ms;
20 periods; 4 Monte Carlo runs with carry; 220 runs in ≈ 1.5 s on 2 cores)
----------------------------------------------------------------------------------
- LSB 0: the algorithm residual, equal to the single-sample coning drift
  ½Ω sin²θ (1 - sin Ωh/(Ωh)): 3.2e-4 (0.5 ms), 1.3e-3 (1 ms), 0.130 (10 ms), 0.519
  (20 ms) arcsec/s;
- no carry: 1″ — 196, 198, 197 (0.5–2 ms), 136 (3 ms), 53 (4 ms), 2.7 (5 ms), 3.1
  (20 ms) arcsec/s; 5″ — ≈ 186–198 up to 10 ms, 53 at 20 ms; 0.1″ — ≈ 2.6 at every
  cycle (2.39 at 20 ms); 0.01″ — 2.6 (0.5–2 ms), then a sawtooth 0.05–0.7 beyond 3 ms;
- with carry (mean of 4 runs, quantization part alone): 0.1″ — 3e-4 … 2e-3;
  1″ — 2e-3 … 1.4e-2; 5″ — 0.02 … 0.09 arcsec/s, roughly proportional to the LSB and
  not falling with the cycle (the run-to-run spread is as large as the mean: what is
  measured over 20 s is mostly the bounded angle error divided by the run length).
"""
from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from strapdown.mechanization.attitude import integrate_attitude

from .bandwidth import ARCSEC, coning_quat, measure_drift

__all__ = ["coning_angle", "quantized_increments", "quantization_drift_case",
           "quantization_drift", "plot_quantization"]


def coning_angle(half_angle: float, freq: float, t: np.ndarray) -> np.ndarray:
    """Exact integral ``Θ(t) = ∫_0^t ω_ib^b dt`` [rad] of the cone's body rate, (n, 3)."""
    om = 2.0 * math.pi * freq
    t = np.asarray(t, dtype=float)
    st = math.sin(half_angle)
    # cos Ωt - 1 = -2 sin²(Ωt/2): no cancellation near t = 0
    return np.stack([-2.0 * st * np.sin(0.5 * om * t) ** 2, st * np.sin(om * t),
                     -om * 2.0 * math.sin(0.5 * half_angle) ** 2 * t], axis=-1)


def quantized_increments(theta: np.ndarray, lsb: float, r0: np.ndarray | None = None,
                         carry: bool = True) -> np.ndarray:
    r"""Increments of the level-quantized cumulative angle, residual carried.

    Parameters
    ----------
    theta
        Exact cumulative angle at the readings ``t_0 = 0, t_1, …, t_n``, (n+1, 3) [rad];
        ``theta[0]`` must be zero.
    lsb
        Quantum ``q`` [rad]; ``0`` returns the exact increments.
    r0
        Initial residual (3,) [rad] in ``±q/2``; zero by default (only with ``carry``).
    carry
        ``True``: the remainder is carried (cumulative output = quantized cumulative
        angle; a real integrating gyro). ``False``: each reading is rounded on its own
        and its remainder lost, ``Δθ^q_k = q round(Δθ_k / q)`` — the error of the summed
        angle then grows without bound (a constant rate below ``q/2`` per reading is
        not seen at all).

    Returns
    -------
    ndarray (n, 3)
        ``Δθ^q_k``, integer multiples of ``q``.
    """
    theta = np.asarray(theta, dtype=float)
    if lsb < 0 or not math.isfinite(lsb):
        raise ValueError(f"lsb must be non-negative and finite, got {lsb!r}")
    if lsb == 0:
        return np.diff(theta, axis=0)
    if not carry:
        return np.rint(np.diff(theta, axis=0) / lsb) * lsb
    r0 = np.zeros(3) if r0 is None else np.asarray(r0, dtype=float)
    counts = np.rint((theta + r0) / lsb)
    # differences of integer counts are exact; scale afterwards
    return np.diff(counts, axis=0) * lsb


def quantization_drift_case(lsb_arcsec: float, cycle: float, half_angle: float = math.radians(1.0),
                            freq: float = 1.0, periods: int = 10,
                            representation: str = "quaternion", method: str = "kutta3",
                            samples_per_update: int = 1, seed: int | None = None,
                            carry: bool = True) -> dict[str, Any]:
    r"""One point of Fig. 3.4: drift for one LSB and one cycle length.

    Parameters
    ----------
    lsb_arcsec
        Quantum of the gyro output [arcsec].
    cycle
        Attitude update interval (cycle length) [s]; the gyro is read
        ``samples_per_update`` times per cycle.
    half_angle, freq
        Coning half-angle [rad] and frequency [Hz] (1°, 1 Hz in the thesis).
    periods
        Whole coning periods simulated (the run is rounded up to a whole number of
        cycles).
    representation, method, samples_per_update
        The attitude algorithm (:func:`integrate_attitude`).
    seed
        Seed of the initial quantizer residual (uniform in ``±q/2`` per axis); ``None``
        starts with zero residual.
    carry
        Quantizer with residual carry (default) or without (:func:`quantized_increments`).

    Returns
    -------
    dict
        ``drift`` (|mean drift| [arcsec/s]), ``drift_signed`` (+ = lag about the cone
        axis), ``residual`` (same algorithm, unquantized), ``quantization_drift`` (drift
        of the quantized run against the unquantized one: the part due to
        quantization), ``increment_arcsec`` (amplitude
        of the true transverse increment per reading, ``2 sinθ sin(Ωδt/2)``), ``n_cycles``.
    """
    if not cycle > 0 or not math.isfinite(cycle):
        raise ValueError(f"cycle must be positive, got {cycle!r}")
    n_per = int(samples_per_update)
    dt = cycle / n_per
    n_upd = int(math.ceil(periods / freq / cycle - 1e-9))
    n = n_upd * n_per
    t = dt * np.arange(n + 1)
    theta = coning_angle(half_angle, freq, t)
    lsb = lsb_arcsec * ARCSEC
    r0 = None
    if seed is not None and lsb > 0:
        r0 = lsb * np.random.default_rng(seed).uniform(-0.5, 0.5, 3)
    om = 2.0 * math.pi * freq
    q0 = coning_quat(half_angle, om, np.array([0.0]))[0]
    out: dict[str, Any] = {"n_cycles": n_upd,
                           "increment_arcsec": 2 * math.sin(half_angle) *
                           math.sin(0.5 * om * dt) / ARCSEC}
    tt, q_ref = integrate_attitude(np.diff(theta, axis=0), dt, representation, method, n_per,
                                   q0=q0)
    q_true = coning_quat(half_angle, om, tt)
    out["residual"] = measure_drift(tt, q_true, q_ref, 1.0 / freq)[0] / ARCSEC
    if lsb > 0:
        _, q = integrate_attitude(quantized_increments(theta, lsb, r0, carry), dt, representation,
                                  method, n_per, q0=q0)
    else:
        q = q_ref
    mag, signed = measure_drift(tt, q_true, q, 1.0 / freq)
    out["drift"] = mag / ARCSEC
    out["drift_signed"] = signed / ARCSEC
    # the part due to quantization alone: the quantized run against the unquantized one
    # (same algorithm), so that the algorithm's own coning residual cancels
    out["quantization_drift"] = measure_drift(tt, q_ref, q, 1.0 / freq)[0] / ARCSEC
    return out


class _QuantWorker:
    """Picklable closure of the common parameters of a quantization sweep."""

    def __init__(self, common: dict[str, Any]) -> None:
        self.common = common

    def __call__(self, carry: bool, lsb_arcsec: float, cycle_ms: float,
                 seed: int | None = None, run: int = 0) -> dict[str, Any]:
        return quantization_drift_case(lsb_arcsec, cycle_ms * 1e-3, seed=seed, carry=carry,
                                       **self.common)


DEFAULT_CYCLES_MS = (0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 7.5, 10.0, 15.0, 20.0)


def quantization_drift(lsbs_arcsec: Sequence[float] = (0.0, 0.01, 0.1, 1.0, 5.0),
                       cycles_ms: Sequence[float] = DEFAULT_CYCLES_MS,
                       amplitude_deg: float = 1.0, freq: float = 1.0, periods: int = 20,
                       runs: int = 4, seed: int | None = 0, carry: Sequence[bool] = (False, True),
                       representation: str = "quaternion", method: str = "kutta3",
                       samples_per_update: int = 1, workers: int | None = None,
                       progress: bool = True) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Fig. 3.4: drift versus cycle length for several LSBs and both quantizer kinds.

    With residual carry each (LSB, cycle) point is run ``runs`` times with independent
    initial quantizer residuals (seeds from :func:`strapdown.analysis.sweep.run_sweep`);
    the quantizer without carry and the LSB 0 point are deterministic and run once.

    Returns
    -------
    runs_table, summary
        Every run, and per (carry, LSB, cycle): mean, min, max of ``drift`` and of
        ``quantization_drift``, the algorithm residual, the increment per reading.
    """
    from .sweep import run_sweep
    lsbs = [float(x) for x in lsbs_arcsec]
    cycles = [float(c) for c in cycles_ms]
    if not lsbs or any(x < 0 or not math.isfinite(x) for x in lsbs):
        raise ValueError(f"LSBs must be non-negative, got {lsbs!r}")
    if not cycles or any(not (c > 0 and math.isfinite(c)) for c in cycles):
        raise ValueError(f"cycle lengths must be positive, got {cycles!r}")
    if int(runs) < 1:
        raise ValueError(f"runs must be >= 1, got {runs!r}")
    common = dict(half_angle=math.radians(amplitude_deg), freq=float(freq),
                  periods=int(periods), representation=representation, method=method,
                  samples_per_update=int(samples_per_update))
    cases = [{"carry": bool(k), "lsb_arcsec": q, "cycle_ms": c, "run": r}
             for k in carry for q in lsbs for c in cycles
             for r in range(int(runs) if (k and q > 0) else 1)]
    df = run_sweep(_QuantWorker(common), cases, workers=workers, progress=progress,
                   seed=seed, description="quantization study")
    summary = (df.groupby(["carry", "lsb_arcsec", "cycle_ms"], sort=False)
               .agg(drift_mean=("drift", "mean"), drift_min=("drift", "min"),
                    drift_max=("drift", "max"),
                    quantization_drift_mean=("quantization_drift", "mean"),
                    quantization_drift_max=("quantization_drift", "max"),
                    residual=("residual", "first"),
                    increment_arcsec=("increment_arcsec", "first"), runs=("drift", "size"))
               .reset_index())
    return df, summary


def plot_quantization(summary: pd.DataFrame, axes=None, title: str | None = None) -> Figure:
    """Fig. 3.4: mean drift versus cycle length, one line per LSB, a panel per quantizer."""
    kinds = list(dict.fromkeys(summary["carry"]))
    if axes is None:
        fig = Figure(figsize=(6.5 * len(kinds), 5.5))
        axes = np.atleast_1d(fig.subplots(1, len(kinds)))
    else:
        axes = np.atleast_1d(axes)
        fig = axes[0].figure
    floor = 1e-6
    for ax, kind in zip(axes, kinds):
        part = summary[summary["carry"] == kind]
        for i, (q, g) in enumerate(part.groupby("lsb_arcsec", sort=False)):
            g = g.sort_values("cycle_ms")
            col = f"C{i}"
            lbl = f"LSB {q:g}″" if q > 0 else "LSB 0 (algorithm residual)"
            ax.loglog(g["cycle_ms"], np.maximum(g["drift_mean"], floor), "o-", color=col,
                      label=lbl)
            if q > 0 and (g["runs"] > 1).any():
                ax.fill_between(g["cycle_ms"], np.maximum(g["drift_min"], floor),
                                np.maximum(g["drift_max"], floor), color=col, alpha=0.15)
        ax.set_xlabel("cycle length [ms]")
        ax.set_ylabel("drift of the modelled inertial frame [arcsec/s]")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
        ax.set_title(("with residual carry" if kind else "reading rounded, residual lost")
                     + ", kutta3 quaternion")
    fig.suptitle(title or "Fig. 3.4: drift from level quantization (coning 1°, 1 Hz)")
    fig.tight_layout()
    return fig
