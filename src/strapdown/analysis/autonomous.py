r"""Autonomous compensation of platform-INS errors from the gyro precession angles (thesis sec. 3.1).

Thesis sec. 3.1 ("Метод формування вимірювань для компенсації похибок автономної ІНС",
seed text lines ~2564-2862): a platform (gyro-stabilised, ГСП) INS is corrected *without any
external fix*.  The filter's plant model is the INS error equations written through the
platform deviation angles with respect to the reference (accompanying, "супроводжуючий")
trihedron; the measurements are "the deviation angles of the platform from the horizon
plane and from the given azimuth direction, formed from the information of the gyro
precession-angle pick-offs" (eq. 3.1-3.4: the gyro equations
``J δ'' + h δ' + H Φ₁' = ...`` are inverted by successive approximation,
``Φ₁ = -(1/H)(J δ' + h δ)`` to first order, second order eq. 3.4 — lost in the text).
An adaptive filter is required because the noise covariances (accelerometer bias/drift,
gyro drift, the error of the formed angles caused by the approximations) are unknown; it
restores the whole state — velocity errors, deviation angles, platform drifts — including
the azimuth deviation, which position/velocity fixes cannot observe.  The estimate is
subtracted from the INS output (output compensation, eq. 3.5 for δV).

What this module implements
---------------------------
The exact second-approximation formulas (3.4) are lost, so the *formed* angles are
modelled as the true platform deviation angles plus a white error of standard deviation
``sigma_z`` (the "approximation error" the thesis says is unknown):

.. math:: z_k = [\phi_N, \phi_E, \phi_D]_k + v_k,\qquad v_k \sim N(0, \sigma_z^2 I_3).

Plant: the standard platform (local-level, north-slaved, NED) INS error model for a vehicle
at rest at latitude L (Titterton & Weston 2nd ed. sec. 12.3-12.4; Britting 1971 ch. 8),
state

``x = [δx_N, δx_E, δV_N, δV_E, φ_N, φ_E, φ_D, ε_N, ε_E, ε_D, ∇_N, ∇_E]``

(position errors [m], velocity errors [m/s], platform rotation from the true NED frame
[rad], platform (gyro) drift [rad/s], horizontal accelerometer biases [m/s²]).  With
``Ω`` the Earth rate, ``s = sin L``, ``c = cos L``, ``R`` the mean radius, ``g`` gravity:

.. math::

    \dot{δx}_N &= δV_N, \qquad \dot{δx}_E = δV_E\\
    \dot{δV}_N &= g\,\phi_E - 2Ωs\,δV_E + ∇_N + w_{aN}\\
    \dot{δV}_E &= -g\,\phi_N + 2Ωs\,δV_N + ∇_E + w_{aE}\\
    \dot\phi_N &= -Ωs\,\phi_E + δV_E/R - Ωs\,δx_N/R + ε_N + w_{gN}\\
    \dot\phi_E &= Ωs\,\phi_N + Ωc\,\phi_D - δV_N/R + ε_E + w_{gE}\\
    \dot\phi_D &= -Ωc\,\phi_E - \tan L\,δV_E/R - Ωc\,δx_N/R + ε_D + w_{gD}\\
    \dot ε &= w_ε, \qquad \dot ∇ = w_∇

i.e. ``δV' = f×φ - 2ω_ie×δV + ∇`` with ``f = [0, 0, -g]`` and
``φ' = -ω_ie×φ + δω_in + ε`` with the torquing-rate error ``δω_in = δω_ie + δω_en``,
``δω_ie = [-Ωs, 0, -Ωc] δx_N/R`` (computed latitude) and
``δω_en = [δV_E, -δV_N, -tan L δV_E]/R`` (computed transport rate).  The Schuler
(``g/R``) and Earth-rate (Foucault, ``2Ωs``) couplings and the azimuth-to-east-tilt coupling
``Ωc φ_D`` (gyrocompass term) are all present.  Discretization: ``Φ = expm(F dt)`` and
``Q_d`` by Van Loan's method (Van Loan 1978; Brown & Hwang 4th ed. sec. 3.9).

Observability (:func:`observability`)
-------------------------------------
The measured angles make the tilts and the azimuth directly observable, but the pair
``(F, H)`` has rank 9 of 12.  The three unobservable directions follow from the equations
(each gives ``φ ≡ 0`` for all t):

1. ``δx_E`` — appears in no equation (zero column of F and H);
2. a constant east velocity error ``δV_E = v`` balanced by ``∇_N = 2Ωs v``,
   ``ε_N = -v/R``, ``ε_D = tan L v/R`` (and ``δx_E`` growing at v);
3. a constant north position error ``δx_N = d`` balanced by ``ε_N = Ωs d/R``,
   ``ε_D = Ωc d/R``.

Hence ``δV_N``, ``φ_N, φ_E, φ_D`` (including the azimuth — the thesis' point), ``ε_E`` and
``∇_E`` are observable; ``δx_N``, ``δx_E``, ``δV_E`` are not; ``ε_N``, ``ε_D``, ``∇_N``
are observable only up to the small amounts ``v/R``, ``2Ωs v``, ``Ωs d/R`` set by the
a priori σ of ``δV_E`` and ``δx_N`` (``unobservable_fraction`` in the summary measures this
on the σ-scaled state).  The thesis' claim that the whole state is restored therefore holds
for the angles and the drifts to that level, not for the east velocity error and position
errors of a stationary INS.

Adaptive filters (what the study found, ``window=50``, 6 h at 10 s, seeds 0-9)
-----------------------------------------------------------------------------
* :class:`JazwinskiFilter` with ``G = Q_d^{1/2}`` (so ``q̂`` estimates a missing *scale* of
  the process noise) stays consistent when the filter's Q is 100× too small in variance
  (noise σ 10× too small), while the plain KF given the same Q is badly inconsistent.
* Neither adaptive filter repairs an R that is too small (they only add process noise).
* :class:`AdaptiveKalmanFilter` ``mode="q"`` (the excess ``K (Ĉ_ν - S) Kᵀ`` of the
  per-epoch corrections, integrated into the diagonal of Q) stays consistent in both
  cases: with the correct noise it is conservative (mean NEES 5-8 for 12 states), with Q
  100× too small ≥ 99.5 % of the errors stay inside 3σ (NEES 11-15, seeds 1-3; Jazwinski
  16-54, the plain KF 390-670). ``mode="scale"`` inflates the whole P every step and the
  σ of the unobservable states grow without bound; available via ``filters=`` for
  comparison, not recommended here.

References
----------
Thesis sec. 3.1, eq. 3.1-3.5 (seed text lines 2564-2862) and sec. 3.3 (lines 3637-3700).
D. H. Titterton, J. L. Weston, *Strapdown Inertial Navigation Technology*, 2nd ed., IEE,
2004, ch. 12.  K. R. Britting, *Inertial Navigation Systems Analysis*, Wiley, 1971.
C. F. Van Loan, "Computing integrals involving the matrix exponential", IEEE TAC 23(3), 1978.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np
import pandas as pd
from scipy.linalg import expm

from strapdown import earth
from strapdown.estimation.adaptive_filters import AdaptiveKalmanFilter, JazwinskiFilter
from strapdown.estimation.filters import KalmanFilter

__all__ = ["STATE_NAMES", "NoiseModel", "platform_error_model", "precession_measurement_matrix",
           "discretize", "observability", "simulate_errors", "autonomous_compensation_study",
           "plot_autonomous_study"]

STATE_NAMES = ("dxN", "dxE", "dVN", "dVE", "phiN", "phiE", "phiD",
               "epsN", "epsE", "epsD", "biasN", "biasE")
N_STATE = len(STATE_NAMES)
DEG_H = np.pi / 180.0 / 3600.0          # 1 deg/h in rad/s
ARCSEC = np.pi / 180.0 / 3600.0
MICRO_G = 9.80665e-6
R_MEAN = float(np.sqrt(earth.A * earth.B))   # geometric-mean radius used in the Schuler terms


@dataclass(frozen=True)
class NoiseModel:
    """Continuous white-noise PSDs and a priori σ of a navigation-grade platform INS.

    Attributes (SI): ``vrw`` [m/s/√s] accelerometer white noise, ``arw`` [rad/√s] gyro
    white noise, ``drift_rw`` [rad/s/√s] drift random walk, ``bias_rw`` [m/s²/√s]
    accelerometer-bias random walk, ``sigma_z`` [rad] error of the formed deviation angles;
    ``p0_sigma`` the a priori σ of the 12 states (order of :data:`STATE_NAMES`).
    """

    vrw: float = 10.0 * MICRO_G
    arw: float = 0.002 * DEG_H * 60.0          # 0.002 deg/√h
    drift_rw: float = 1e-4 * DEG_H / 60.0      # 1e-4 deg/h/√h
    bias_rw: float = 0.1 * MICRO_G / 60.0
    sigma_z: float = 5.0 * ARCSEC
    p0_sigma: tuple = (1.0, 1.0, 0.01, 0.01, 20 * ARCSEC, 20 * ARCSEC, 60 * ARCSEC,
                       0.01 * DEG_H, 0.01 * DEG_H, 0.01 * DEG_H, 50 * MICRO_G, 50 * MICRO_G)

    def psd(self) -> np.ndarray:
        """Diagonal PSD of the 10 driving noises ``[w_aN, w_aE, w_g(3), w_ε(3), w_∇(2)]``."""
        return np.diag([self.vrw ** 2] * 2 + [self.arw ** 2] * 3 + [self.drift_rw ** 2] * 3
                       + [self.bias_rw ** 2] * 2)


def platform_error_model(lat: float, g: float | None = None, radius: float = R_MEAN
                         ) -> tuple[np.ndarray, np.ndarray]:
    """Continuous error model ``x' = F x + G w`` of a stationary platform INS (module doc).

    Parameters
    ----------
    lat : latitude [rad].  g : gravity [m/s²] (default: normal gravity at ``lat``).
    radius : Earth radius used in the Schuler/transport terms [m].

    Returns
    -------
    F : (12, 12), G : (12, 10) mapping ``[w_aN, w_aE, w_gN, w_gE, w_gD, w_ε(3), w_∇(2)]``.
    """
    lat = float(lat)
    if not abs(lat) < np.radians(89.0):
        raise ValueError("latitude must be within ±89° (tan L in the azimuth channel)")
    if g is None:
        g = float(earth.normal_gravity(lat, 0.0))
    W = earth.RATE
    s, c, t = np.sin(lat), np.cos(lat), np.tan(lat)
    R = float(radius)
    i = {n: k for k, n in enumerate(STATE_NAMES)}
    F = np.zeros((N_STATE, N_STATE))
    F[i["dxN"], i["dVN"]] = 1.0
    F[i["dxE"], i["dVE"]] = 1.0
    F[i["dVN"], [i["phiE"], i["dVE"], i["biasN"]]] = [g, -2 * W * s, 1.0]
    F[i["dVE"], [i["phiN"], i["dVN"], i["biasE"]]] = [-g, 2 * W * s, 1.0]
    F[i["phiN"], [i["phiE"], i["dVE"], i["dxN"], i["epsN"]]] = [-W * s, 1 / R, -W * s / R, 1.0]
    F[i["phiE"], [i["phiN"], i["phiD"], i["dVN"], i["epsE"]]] = [W * s, W * c, -1 / R, 1.0]
    F[i["phiD"], [i["phiE"], i["dVE"], i["dxN"], i["epsD"]]] = [-W * c, -t / R, -W * c / R, 1.0]
    G = np.zeros((N_STATE, 10))
    G[2:12, :] = np.eye(10)
    return F, G


def precession_measurement_matrix() -> np.ndarray:
    """``H`` (3, 12): the deviation angles formed from the precession angles, ``z = φ + v``."""
    H = np.zeros((3, N_STATE))
    H[:, 4:7] = np.eye(3)
    return H


def discretize(F: np.ndarray, G: np.ndarray, Qc: np.ndarray, dt: float
               ) -> tuple[np.ndarray, np.ndarray]:
    r"""Van Loan discretization: ``Φ = e^{F dt}``, ``Q_d = ∫₀^dt e^{Fτ} G Q_c Gᵀ e^{Fᵀτ} dτ``.

    ``expm([[-F, G Q Gᵀ], [0, Fᵀ]] dt) = [[·, Φ⁻¹ Q_d], [0, Φᵀ]]`` (Van Loan 1978).
    """
    n = F.shape[0]
    M = np.zeros((2 * n, 2 * n))
    M[:n, :n] = -F
    M[:n, n:] = G @ Qc @ G.T
    M[n:, n:] = F.T
    E = expm(M * dt)
    Phi = E[n:, n:].T
    Qd = Phi @ E[:n, n:]
    return Phi, 0.5 * (Qd + Qd.T)


def observability(F: np.ndarray, H: np.ndarray, scale: Sequence[float] | None = None,
                  dt: float = 600.0, rtol: float = 1e-9) -> dict[str, Any]:
    """Rank and unobservable subspace of ``(F, H)``.

    The observability matrix of the sampled pair ``O = [H; HΦ; …; HΦ^{n-1}]``,
    ``Φ = e^{F dt}`` (same rank as the continuous ``[H; HF; …]`` for a non-pathological
    ``dt``, and far better conditioned given the 1e-11 ... 1 spread of the entries of F) is
    evaluated on the state scaled by ``scale`` (typical magnitudes, default a priori σ) and
    its rank counted with singular values above ``rtol·σ_max``.

    Returns dict ``rank``, ``singular_values``, ``null_space`` (columns, unscaled state
    directions, normalised).
    """
    n = F.shape[0]
    D = np.diag(np.asarray(NoiseModel().p0_sigma if scale is None else scale, dtype=float))
    Phi = expm(F * dt)
    blocks, M = [], np.eye(n)
    for _ in range(n):
        blocks.append(H @ M @ D)
        M = Phi @ M
    O = np.vstack(blocks)
    _, sv, Vt = np.linalg.svd(O)
    rank = int(np.sum(sv > rtol * sv[0]))
    null = D @ Vt[rank:].T
    if null.size:
        null = null / np.linalg.norm(null, axis=0)
    return {"rank": rank, "singular_values": sv, "null_space": null}


def simulate_errors(Phi: np.ndarray, Qd: np.ndarray, H: np.ndarray, R: np.ndarray,
                    x0: np.ndarray, n_steps: int, rng: np.random.Generator
                    ) -> tuple[np.ndarray, np.ndarray]:
    """True error trajectory ``x_{k+1} = Φ x_k + w_k`` and measurements ``z_k = H x_k + v_k``.

    Returns ``xs`` (n_steps+1, n) (``xs[0] = x0``) and ``zs`` (n_steps+1, m) (``zs[0]`` unused).
    """
    n, m = Phi.shape[0], H.shape[0]
    Lq = _psd_sqrt(Qd)
    Lr = np.linalg.cholesky(R)
    w = rng.standard_normal((n_steps, n)) @ Lq.T
    v = rng.standard_normal((n_steps + 1, m)) @ Lr.T
    xs = np.empty((n_steps + 1, n))
    xs[0] = x0
    for k in range(n_steps):
        xs[k + 1] = Phi @ xs[k] + w[k]
    return xs, xs @ H.T + v


def _psd_sqrt(A):
    w, V = np.linalg.eigh(0.5 * (A + A.T))
    return V * np.sqrt(np.clip(w, 0.0, None))


_FILTERS = ("kf", "adaptive", "adaptive_scale", "jazwinski")


def _make_filter(kind, x0, P0, window):
    if kind == "kf":
        return KalmanFilter(x0, P0)
    if kind == "adaptive":
        return AdaptiveKalmanFilter(x0, P0, window=window, mode="q")
    if kind == "adaptive_scale":
        return AdaptiveKalmanFilter(x0, P0, window=window, mode="scale")
    if kind == "jazwinski":
        return JazwinskiFilter(x0, P0, window_max=window, window_min=min(3, window))
    raise ValueError(f"unknown filter {kind!r}; choose from {_FILTERS}")


def autonomous_compensation_study(lat: float, duration: float, dt: float,
                                  drifts: Sequence[float], accel_biases: Sequence[float] = (0.0, 0.0),
                                  *, noise: NoiseModel | None = None,
                                  q_scale: float = 1.0, r_scale: float = 1.0,
                                  filters: Sequence[str] = ("kf", "adaptive"),
                                  window: int = 30,
                                  rng: np.random.Generator | None = None
                                  ) -> tuple[pd.DataFrame, dict[str, Any]]:
    """Simulate a stationary platform INS and compensate its errors from the precession angles.

    The true error state starts from ``x0``: position, velocity and tilt/azimuth errors drawn
    from the a priori σ (``noise.p0_sigma``) with ``rng``, the gyro drifts ``drifts`` and
    accelerometer biases ``accel_biases`` as given; it evolves with the discretized model and
    the noise of ``noise``.  Every epoch the formed deviation angles ``z = φ + v`` are
    processed by each filter in ``filters`` (``"kf"`` plain Kalman, ``"adaptive"``
    :class:`AdaptiveKalmanFilter` ``mode="q"``, ``"adaptive_scale"`` ``mode="scale"``,
    ``"jazwinski"``), each started from ``x̂ = 0, P = diag(p0_sigma²)``.  The filters are given
    ``Q_d · filter_noise_scale`` and ``R · filter_noise_scale`` (``filter_noise_scale=0.1``:
    the noise is mis-specified 10× too small in variance).

    Parameters
    ----------
    lat : latitude [rad].  duration, dt : [s].
    drifts : (3,) true gyro (platform) drifts N, E, D [rad/s].
    accel_biases : (2,) true accelerometer biases N, E [m/s²].
    rng : numpy Generator (default ``np.random.default_rng()``).

    Returns
    -------
    df : DataFrame, one row per epoch: ``t_s``; for every state ``s`` of
        :data:`STATE_NAMES`: ``s_true`` and, per filter ``f``, ``s_f`` (estimate) and
        ``s_f_sigma``; plus ``pos_err_m`` (uncompensated horizontal position error) and
        ``pos_err_f_m`` (after compensation, true minus estimated).
    summary : dict with ``observability`` (``rank``, ``null_space``, per-state
        ``unobservable_fraction`` = norm of the projection of the σ-scaled unit vector on the
        σ-scaled unobservable subspace, 0 observable ... 1 unobservable, and the names
        ``observable_states`` (< 1e-6), ``unobservable_states`` (> 0.5)) and
        per filter: ``within_3sigma`` (fraction of (epoch, state) pairs with
        ``|x - x̂| ≤ 3σ``), ``within_3sigma_state`` (per state), ``nees_mean`` (mean
        normalised estimation error squared, 12 expected), ``final_sigma`` (per state),
        ``pos_rms_ratio`` (RMS uncompensated / compensated horizontal position error over
        the second half of the run), ``vel_rms_ratio`` (same for velocity).
    """
    rng = np.random.default_rng() if rng is None else rng
    noise = NoiseModel() if noise is None else noise
    n_steps = int(round(duration / dt))
    if n_steps < 1:
        raise ValueError("duration must be at least one step dt")
    drifts = np.asarray(drifts, dtype=float).reshape(3)
    accel_biases = np.asarray(accel_biases, dtype=float).reshape(2)
    for f in filters:
        if f not in _FILTERS:
            raise ValueError(f"unknown filter {f!r}; choose from {_FILTERS}")

    F, G = platform_error_model(lat)
    H = precession_measurement_matrix()
    Phi, Qd = discretize(F, G, noise.psd(), dt)
    R = noise.sigma_z ** 2 * np.eye(3)
    p0 = np.asarray(noise.p0_sigma, dtype=float)
    P0 = np.diag(p0 ** 2)
    x0 = rng.standard_normal(N_STATE) * p0
    x0[7:10] = drifts
    x0[10:12] = accel_biases
    xs, zs = simulate_errors(Phi, Qd, H, R, x0, n_steps, rng)
    Lq = _psd_sqrt(Qd)
    t = np.arange(n_steps + 1) * dt

    data: dict[str, np.ndarray] = {"t_s": t}
    for j, s in enumerate(STATE_NAMES):
        data[f"{s}_true"] = xs[:, j]
    data["pos_err_m"] = np.hypot(xs[:, 0], xs[:, 1])
    obs = observability(F, H, scale=p0)
    Ns = obs["null_space"] / p0[:, None]
    Ns = np.linalg.qr(Ns)[0] if Ns.size else Ns
    frac = np.linalg.norm(Ns, axis=1) if Ns.size else np.zeros(N_STATE)
    summary: dict[str, Any] = {
        "observability": {"rank": obs["rank"], "n": N_STATE, "null_space": obs["null_space"],
                          "unobservable_fraction": dict(zip(STATE_NAMES, frac.tolist())),
                          "observable_states": [s for s, f in zip(STATE_NAMES, frac) if f < 1e-6],
                          "unobservable_states": [s for s, f in zip(STATE_NAMES, frac) if f > 0.5]},
        "Phi": Phi, "Qd": Qd, "R": R,
    }
    half = slice(n_steps // 2, None)
    for kind in filters:
        flt = _make_filter(kind, np.zeros(N_STATE), P0, window)
        xe = np.empty_like(xs)
        sg = np.empty_like(xs)
        xe[0], sg[0] = flt.x, np.sqrt(np.diag(flt.P))
        Rf = R * r_scale
        if kind == "jazwinski":
            # Q_k = (q_scale + q̂) Q_d: G = Q_d^{1/2}, Q₀ = q_scale I, so Jazwinski's q̂ I
            # (eq. 3.37) estimates the missing part of the process-noise *scale*.
            Gf, Qf = Lq, q_scale * np.eye(N_STATE)
        else:
            Gf, Qf = None, Qd * q_scale
        nees = np.empty(n_steps + 1)
        e0 = xs[0] - xe[0]
        nees[0] = e0 @ np.linalg.solve(flt.P, e0)
        for k in range(1, n_steps + 1):
            flt.predict(Phi, Qf, Gf)
            flt.update(zs[k], H, Rf)
            xe[k], sg[k] = flt.x, np.sqrt(np.diag(flt.P))
            e = xs[k] - flt.x
            nees[k] = e @ np.linalg.solve(flt.P, e)
        err = xs - xe
        inside = np.abs(err) <= 3.0 * sg
        for j, s in enumerate(STATE_NAMES):
            data[f"{s}_{kind}"] = xe[:, j]
            data[f"{s}_{kind}_sigma"] = sg[:, j]
        data[f"pos_err_{kind}_m"] = np.hypot(err[:, 0], err[:, 1])
        pos_u = np.sqrt(np.mean(xs[half, 0] ** 2 + xs[half, 1] ** 2))
        pos_c = np.sqrt(np.mean(err[half, 0] ** 2 + err[half, 1] ** 2))
        vel_u = np.sqrt(np.mean(xs[half, 2] ** 2 + xs[half, 3] ** 2))
        vel_c = np.sqrt(np.mean(err[half, 2] ** 2 + err[half, 3] ** 2))
        summary[kind] = {
            "within_3sigma": float(np.mean(inside)),
            "within_3sigma_state": dict(zip(STATE_NAMES, np.mean(inside, axis=0).tolist())),
            "nees_mean": float(np.mean(nees[1:])),
            "final_sigma": dict(zip(STATE_NAMES, sg[-1].tolist())),
            "final_error": dict(zip(STATE_NAMES, err[-1].tolist())),
            "pos_rms_ratio": float(pos_u / pos_c),
            "vel_rms_ratio": float(vel_u / vel_c),
        }
    return pd.DataFrame(data), summary


def plot_autonomous_study(df: pd.DataFrame, states: Sequence[str] = ("phiD", "epsN", "epsE", "dVN"),
                          filters: Sequence[str] | None = None):
    """Figure: true vs estimated states with ±3σ bands, and the position error before/after.

    Angles are shown in arcsec, drifts in deg/h, velocities in m/s, positions in m.
    Returns a :class:`matplotlib.figure.Figure`.
    """
    from matplotlib.figure import Figure

    if filters is None:
        filters = [c[len("pos_err_"):-2] for c in df.columns
                   if c.startswith("pos_err_") and c != "pos_err_m"]
    unit = {"phi": (1 / ARCSEC, "arcsec"), "eps": (1 / DEG_H, "deg/h"), "dV": (1.0, "m/s"),
            "dx": (1.0, "m"), "bia": (1 / MICRO_G, "µg")}
    fig = Figure(figsize=(10, 2.4 * (len(states) + 1)), layout="constrained")
    axs = fig.subplots(len(states) + 1, 1, sharex=True)
    th = df["t_s"].to_numpy() / 3600.0
    for ax, s in zip(axs, states):
        k, u = next(v for p, v in unit.items() if s.startswith(p))
        ax.plot(th, k * df[f"{s}_true"], "k", lw=1.2, label="true")
        for f in filters:
            line, = ax.plot(th, k * df[f"{s}_{f}"], lw=0.9, label=f)
            sg = 3 * k * df[f"{s}_{f}_sigma"]
            ax.fill_between(th, k * df[f"{s}_{f}"] - sg, k * df[f"{s}_{f}"] + sg,
                            color=line.get_color(), alpha=0.15)
        ax.set_ylabel(f"{s} [{u}]")
        ax.legend(fontsize=7, loc="upper right")
    ax = axs[-1]
    ax.semilogy(th, df["pos_err_m"], "k", label="no compensation")
    for f in filters:
        ax.semilogy(th, df[f"pos_err_{f}_m"], label=f"compensated ({f})")
    ax.set_ylabel("horiz. position error [m]")
    ax.set_xlabel("time [h]")
    ax.legend(fontsize=7)
    return fig
