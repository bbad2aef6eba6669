r"""Aided error budget: the covariance of the integration filter along the truth.

The Kalman covariance recursion does not depend on the measured values,

.. math::

    P^-_{k+1} = \Phi_k P^+_k \Phi_k^T + Q_k, \qquad
    P^+_k = (I - K_k H_k) P^-_k (I - K_k H_k)^T + K_k R_k K_k^T,

only on the linearization points of ``F``, ``H`` and on ``Q``, ``R``, ``P_0``
(Maybeck, *Stochastic Models, Estimation and Control* vol. 1, ch. 5-6;
Gelb, *Applied Optimal Estimation*, ch. 7 "covariance analysis"; Groves 2nd ed.
ch. 3.2 and 14.5). Running the integration filter on the *exact* data of a
scenario -- the ideal IMU increments of the trajectory, noise-free aiding
measurements with the σ the sensors report, the true initial state -- therefore
evaluates that recursion linearized at the truth, the linear covariance
analysis of the aided INS, with *the same* error model, discretization
(``dt_cov`` intervals, second-order ``Phi``, trapezoidal ``Q``), measurement
models, epoch order and feedback as :func:`strapdown.estimation.integration.integrate`
uses in a Monte Carlo run (all in its numba kernels; no Python per sample).
For a filter whose model matches the sensors, its ``P`` is the covariance of the
errors of a Monte Carlo ensemble of the scenario; :func:`chi2_sigma_bounds` gives
the interval a sample σ of ``N`` runs puts on it.

The filter used here is the plain Kalman filter (``"kf"``): with noise-free data
the adaptive and Jazwinski variants would see no excess and reduce to it, and
the set-membership bounds are not standard deviations. No χ² gate and no
health recovery act (there are no outliers to reject).
"""
from __future__ import annotations

import copy
import dataclasses
import math
import warnings
from typing import Any, Mapping

import numpy as np
import pandas as pd

__all__ = ["noise_free_tables", "noise_free_aiding", "aided_covariance", "chi2_sigma_bounds",
           "plot_aided_budget"]

#: error terms of each aiding table that a noise-free copy switches off
_NOISE_KEYS = {
    "gnss": ("sigma_horizontal", "sigma_vertical", "sigma_velocity", "sigma_velocity_vertical"),
    "baro": ("sigma", "bias"),
    "odometer": ("sigma", "scale_factor"),
    "radar": ("sigma_range", "sigma_bearing", "sigma_elevation"),
}


def noise_free_tables(tables: Mapping[str, Mapping[str, Any]]) -> dict[str, dict[str, Any]]:
    """Copies of validated aiding tables with every random and systematic error at zero
    (white noise, bias, scale factor, Gauss-Markov σ, outliers, jumps); epochs, lever
    arms, outages and latency unchanged."""
    out = {}
    for name, table in tables.items():
        t = copy.deepcopy(dict(table))
        for key in _NOISE_KEYS.get(name, ()):
            if t.get(key) is not None:
                t[key] = 0.0
        gm = t.get("gauss_markov")
        if gm is not None:
            for key in gm:
                if key.startswith("sigma"):
                    gm[key] = 0.0
        if t.get("outliers") is not None:
            t["outliers"] = dict(t["outliers"], probability=0.0, magnitude=0.0,
                                 velocity_magnitude=0.0, epochs=[])
        if "jumps" in t:
            t["jumps"] = []
        out[name] = t
    return out


def noise_free_aiding(truth: pd.DataFrame, tables: Mapping[str, Mapping[str, Any]],
                      seed: int = 0) -> dict[str, pd.DataFrame]:
    """Exact aiding measurements of ``truth`` carrying the σ the real sensors report.

    The values come from :func:`strapdown.motion.aiding.simulate_aiding` of
    :func:`noise_free_tables` (the true antenna position and velocity, height,
    wheel speed at the measurement epochs), the ``sigma_*`` columns from a
    simulation with the given tables (the same epochs: outages do not depend on
    the draws).
    """
    from ..motion.aiding import simulate_aiding
    rng = np.random.default_rng(seed)
    real = simulate_aiding(truth, tables, rng)
    clean = simulate_aiding(truth, noise_free_tables(tables), np.random.default_rng(seed))
    out = {}
    for name, frame in clean.items():
        f = frame.copy()
        for c in real[name].columns:
            if c.startswith("sigma"):
                f[c] = real[name][c].to_numpy()
        out[name] = f
    return out


def aided_covariance(imu: Any, aiding: Mapping[str, pd.DataFrame], pva0: Any,
                     config: Any) -> pd.DataFrame:
    """σ of every filter state at every measurement epoch, by covariance analysis.

    Parameters
    ----------
    imu
        Exact (ideal) IMU increments ``(t, dtheta, dv)`` of the trajectory.
    aiding
        Noise-free measurement frames (:func:`noise_free_aiding`): ``gnss`` and
        optional ``baro``, ``odometer``.
    pva0
        The true initial state (navigator form, degrees).
    config
        The :class:`~strapdown.estimation.integration.IntegrationConfig` of the
        filter to analyse; its error model, process noise, initial σ, ``dt_cov``
        and lever arms are used as they are, with ``filter="kf"``, no gate and no
        health recovery.

    Returns
    -------
    DataFrame
        Index ``t`` (one row per measurement epoch, as ``IntegrationResult.sigma``),
        a column per state (:func:`strapdown.estimation.integration.state_names`;
        m, m/s, rad, rad/s, m/s², -), plus ``sigma_pos_h = sqrt(P_NN + P_EE)`` [m] and
        ``sigma_att = sqrt(trace P_phi)`` [rad].
    """
    from ..estimation.health import HealthConfig
    from ..estimation.integration import integrate
    cfg = dataclasses.replace(config, filter="kf", gate_probability=None, smooth=False,
                              keep_covariance=False, health=HealthConfig(enabled=False))
    gnss = aiding.get("gnss")
    with warnings.catch_warnings():
        # exact data: NIS far below its χ² law is expected, not a health problem
        warnings.simplefilter("ignore")
        res = integrate(imu, gnss, pva0, cfg, baro=aiding.get("baro"),
                        odometer=aiding.get("odometer"))
    sig = res.sigma.copy()
    sig["sigma_pos_h"] = np.hypot(sig["pos_n"], sig["pos_e"])
    sig["sigma_att"] = np.sqrt(np.square(sig[["att_n", "att_e", "att_d"]]).sum(axis=1))
    return sig


def chi2_sigma_bounds(sample_sigma: Any, n_runs: int, probability: float = 0.99,
                      ddof: int = 1) -> tuple[np.ndarray, np.ndarray]:
    r"""Interval of a true σ given the sample σ of ``n_runs`` Gaussian errors.

    ``(N - ddof) s^2 / \sigma^2 \sim \chi^2(N - ddof)``, so with probability
    ``probability`` the true σ lies in

    .. math::

        s \sqrt{\frac{N - d}{\chi^2_{(1+p)/2}(N - d)}} \le \sigma \le
        s \sqrt{\frac{N - d}{\chi^2_{(1-p)/2}(N - d)}}

    (e.g. Papoulis & Pillai, *Probability, Random Variables and Stochastic
    Processes* 4th ed., sec. 8.2).
    """
    from scipy.stats import chi2
    k = int(n_runs) - int(ddof)
    if k < 1:
        raise ValueError("need more runs than ddof")
    s = np.asarray(sample_sigma, dtype=float)
    lo = s * math.sqrt(k / chi2.ppf(0.5 * (1 + probability), k))
    hi = s * math.sqrt(k / chi2.ppf(0.5 * (1 - probability), k))
    return lo, hi


def plot_aided_budget(history: pd.DataFrame, path: str) -> None:
    """σ history of the aided budget: horizontal and down position [m], attitude [deg]."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    t = history.index.to_numpy(float)
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
    ax1.plot(t, history["sigma_pos_h"], label="horizontal")
    ax1.plot(t, history["pos_d"], label="down")
    ax1.set_ylabel("position σ [m]")
    ax1.legend(fontsize=8)
    for c in ("att_n", "att_e", "att_d"):
        ax2.plot(t, np.degrees(history[c].to_numpy()), label=c)
    ax2.set_ylabel("attitude σ [deg]")
    ax2.set_xlabel("t [s]")
    ax2.legend(fontsize=8)
    fig.tight_layout()
    from ..io.atomic import save_figure
    try:
        save_figure(fig, path, dpi=100)     # atomic; a bad path names --plot
    finally:
        plt.close(fig)
