r"""Linear covariance analysis of a strapdown INS along a truth trajectory.

Instead of averaging thousands of Monte Carlo runs, the second moments of the
navigation errors are propagated directly through the linearized error model
(:class:`strapdown.estimation.error_model.ErrorModel`, phi-angle NED, 21
states): with ``x = [dr_n, dv_n, phi, b_g, b_a, s_g, s_a]``,

.. math::

    \dot x = F(t) x + G(t) w, \quad E[w w^T] = Q_c \delta(t - \tau),

    P_{k+1} = \Phi_k P_k \Phi_k^T + Q_{d,k},

with ``F`` evaluated at the *true* state (the linearization point of a
linear covariance analysis; Maybeck, *Stochastic Models, Estimation and
Control* vol. 1, ch. 4 and 6; Groves, *Principles of GNSS,
Inertial, and Multisensor Integrated Navigation Systems* 2nd ed., ch. 14.2
and 14.5) and ``(Phi, Qd)`` from the Van Loan discretization. The sensor
error sources are modelled as

- random constants (turn-on biases, scale factors): initial variance in ``P0``;
- random walks (rate / acceleration random walk): white driving noise in ``Qc``;
- white noises (angle / velocity random walk): ``Qc`` of ``phi`` and ``dv``.

Optionally GNSS position fixes are processed as Kalman covariance updates
(Joseph form, Maybeck vol. 1 ch. 5; Groves ch. 3.2):
``P+ = (I - K H) P- (I - K H)^T + K R K^T``, ``K = P- H^T (H P- H^T + R)^-1``.

Since ``F`` does not depend on the error statistics, in free-inertial mode the
covariance is *linear in each source's variance*: ``P(t) = sum_i sigma_i^2 P_i(t)``
with ``P_i`` the response to a unit source ``i`` alone. :mod:`.budget` uses this
for the error budget and its inverse (the accuracy synthesis of the computer
study, :mod:`strapdown.analysis.requirements`).
"""
from __future__ import annotations

from dataclasses import asdict, dataclass, fields, replace
from typing import Any, Mapping

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike, NDArray

from ..estimation.error_model import ErrorModel, ErrorModelNoise

__all__ = ["ErrorSources", "SOURCES", "covariance_analysis", "source_responses", "STATE_NAMES"]

#: names of the 21 error states, in ErrorModel order
STATE_NAMES = ([f"pos_{a}" for a in "ned"] + [f"vel_{a}" for a in "ned"]
               + [f"att_{a}" for a in "ned"] + [f"gyro_bias_{a}" for a in "xyz"]
               + [f"accel_bias_{a}" for a in "xyz"] + [f"gyro_scale_{a}" for a in "xyz"]
               + [f"accel_scale_{a}" for a in "xyz"])

#: the error sources (fields of :class:`ErrorSources`)
SOURCES = ("gyro_bias", "accel_bias", "gyro_rw", "accel_rw", "arw", "vrw",
           "gyro_scale", "accel_scale")


@dataclass(frozen=True)
class ErrorSources:
    r"""Standard deviations of the IMU error sources (SI, same on every axis).

    Parameters
    ----------
    gyro_bias, accel_bias
        σ of the turn-on (run-to-run constant) bias [rad/s], [m/s²].
    gyro_rw, accel_rw
        Rate / acceleration random walk: root-PSD of the bias derivative
        [rad/s/√s], [m/s²/√s] (``σ_b(t) = q t^{1/2}``).
    arw, vrw
        Angle / velocity random walk: root-PSD of the white rate / specific-force
        noise [rad/√s], [m/s/√s].
    gyro_scale, accel_scale
        σ of the (constant) scale-factor errors [-].

    Notes
    -----
    A source enters linearly into ``P`` through its variance (``P0`` for the
    random constants, ``Qc`` for the noises), so "switching a source off" is
    setting its σ to zero.
    """

    gyro_bias: float = 0.0
    accel_bias: float = 0.0
    gyro_rw: float = 0.0
    accel_rw: float = 0.0
    arw: float = 0.0
    vrw: float = 0.0
    gyro_scale: float = 0.0
    accel_scale: float = 0.0

    @classmethod
    def coerce(cls, value: "ErrorSources | Mapping[str, float] | Any") -> "ErrorSources":
        """From an :class:`ErrorSources`, a mapping of its fields or an ``ImuModel``."""
        if isinstance(value, cls):
            return value
        if hasattr(value, "gyro") and hasattr(value, "accel"):
            return cls.from_imu_model(value)
        known = {f.name for f in fields(cls)}
        bad = set(value) - known
        if bad:
            raise ValueError(f"unknown error sources {sorted(bad)}; expected {sorted(known)}")
        return cls(**{k: float(v) for k, v in value.items()})

    @classmethod
    def from_imu_model(cls, model: Any) -> "ErrorSources":
        """The sources of an :class:`strapdown.imu.ImuModel` this analysis represents.

        Per-axis values are reduced to their RMS over the axes. The turn-on bias
        and the fixed bias give the random constant,
        ``σ_b² = rms(b_turn_on)² + rms(b_fixed)²``: a budget is the error of a
        navigator that does not know the sensor's bias, and a fixed bias unknown
        to it is an error of the same kind and size as a turn-on bias of that σ
        (the filter's initial bias σ counts it the same way,
        :mod:`strapdown.estimation.sensor_noise` eq. (5)); an infinite-τ
        Gauss-Markov driving noise adds to the random walk. Terms without a state here
        (flicker bias instability, misalignment, g-sensitivity, quantization,
        bandwidth) are ignored: the analysis covers the dominant, Gaussian part.
        """
        def rms(x: ArrayLike) -> float:
            return float(np.sqrt(np.mean(np.square(np.asarray(x, dtype=float)))))

        def rw(tr: Any) -> float:
            gm = np.where(np.isinf(np.asarray(tr.gm_tau, float)), tr.gm_driving, 0.0)
            return float(np.hypot(rms(tr.random_walk), rms(gm)))

        g, a = model.gyro, model.accel
        return cls(gyro_bias=float(np.hypot(rms(g.bias_turn_on), rms(g.bias))),
                   accel_bias=float(np.hypot(rms(a.bias_turn_on), rms(a.bias))),
                   gyro_rw=rw(g), accel_rw=rw(a), arw=rms(g.white_noise),
                   vrw=rms(a.white_noise), gyro_scale=rms(g.scale_factor),
                   accel_scale=rms(a.scale_factor))

    def only(self, name: str) -> "ErrorSources":
        """These sources with every source but ``name`` switched off."""
        if name not in SOURCES:
            raise ValueError(f"unknown source {name!r}; expected one of {SOURCES}")
        return ErrorSources(**{name: getattr(self, name)})

    def without(self, name: str) -> "ErrorSources":
        """These sources with ``name`` switched off."""
        if name not in SOURCES:
            raise ValueError(f"unknown source {name!r}; expected one of {SOURCES}")
        return replace(self, **{name: 0.0})

    def as_dict(self) -> dict[str, float]:
        return asdict(self)


def _truth_arrays(profile_or_truth: Any, dt: float, duration: float | None
                  ) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """Times, navigator-layout truth rows, and interval-mean ``f_b``, ``w_ib_b``.

    ``profile_or_truth`` is a :class:`~strapdown.motion.profile.Profile` or a
    pair ``(truth, increments)`` of a trajectory frame (degrees, as
    :meth:`Profile.trajectory`) and ideal IMU increments on the same times.
    """
    if not (np.isfinite(dt) and dt > 0):
        raise ValueError(f"covariance step dt must be > 0 s, got {float(dt)!r}")
    if isinstance(profile_or_truth, tuple):
        truth, inc = profile_or_truth
        t = truth.index.to_numpy(float)
    else:
        prof = profile_or_truth
        t_end = prof.t_end if duration is None else min(prof.t_end, prof.t_start + duration)
        n = int(np.floor((t_end - prof.t_start) / dt + 1e-9))
        if n < 1:
            raise ValueError("duration shorter than one covariance step")
        t = prof.t_start + dt * np.arange(n + 1)
        truth = prof.trajectory(t)
        inc = prof.imu_increments(t)
    if duration is not None and isinstance(profile_or_truth, tuple):
        keep = t <= t[0] + duration + 1e-9
        t, truth, inc = t[keep], truth.iloc[keep], inc.iloc[keep]
    rows = np.column_stack([t, np.radians(truth["lat"].to_numpy()),
                            np.radians(truth["lon"].to_numpy()), truth["alt"].to_numpy(),
                            truth[["VN", "VE", "VD"]].to_numpy(),
                            truth[["q_w", "q_x", "q_y", "q_z"]].to_numpy()])
    h = np.diff(t)[:, None]
    # increment k covers (t_{k-1}, t_k]: its mean is the sensed quantity of step k-1 -> k
    w_ib = inc[["dtheta_x", "dtheta_y", "dtheta_z"]].to_numpy()[1:] / h
    f_b = inc[["dv_x", "dv_y", "dv_z"]].to_numpy()[1:] / h
    return t, rows, f_b, w_ib


def _initial_covariance(src: ErrorSources, model: ErrorModel, P0: ArrayLike | None) -> NDArray:
    P = np.zeros((model.n, model.n))
    ix = model.index
    for block, s in (("gyro_bias", src.gyro_bias), ("accel_bias", src.accel_bias),
                     ("gyro_scale", src.gyro_scale), ("accel_scale", src.accel_scale)):
        P[ix[block], ix[block]] = np.eye(3) * s ** 2
    if P0 is not None:
        p0 = np.asarray(P0, dtype=float)
        if p0.ndim == 1:  # σ of the 9 navigation states (or all 21)
            P[: p0.size, : p0.size] += np.diag(p0 ** 2)
        else:
            k = p0.shape[0]
            P[:k, :k] += p0
    return P


def covariance_analysis(profile_or_truth: Any, imu_errors: ErrorSources | Mapping[str, float] | Any,
                        dt: float = 1.0, P0: ArrayLike | None = None,
                        aiding: Mapping[str, Any] | None = None, *,
                        duration: float | None = None) -> pd.DataFrame:
    r"""σ of every INS error state over time, by linear covariance propagation.

    Parameters
    ----------
    profile_or_truth
        :class:`~strapdown.motion.profile.Profile` (truth sampled every ``dt``,
        exact IMU increments over each step) or ``(truth, increments)`` frames
        on a common time index.
    imu_errors
        :class:`ErrorSources`, a mapping of its fields, or an ``ImuModel``.
    dt
        Covariance step [s]. ``F`` is held at the true state at the start of
        the step with the step's mean ``f_b``, ``w_ib_b``; Van Loan is exact
        for constant ``F``, so ``dt`` only has to resolve the trajectory's
        dynamics (turns, accelerations), not the sensor rate.
    P0
        Initial navigation uncertainty: a vector of σ (first 9 or all 21
        states) or a covariance matrix (its upper-left block is added); the
        sensor random constants come from ``imu_errors``.
    aiding
        ``{"rate": Hz, "sigma": σ or (σ_N, σ_E, σ_D) [m]}`` — GNSS position
        fixes, processed as Kalman covariance updates (the estimation error of
        a filter with a perfect model; no state is estimated here).
    duration
        Analysis span [s] from the profile's start (default: all of it).

    Returns
    -------
    DataFrame indexed by ``t`` with ``sigma_<state>`` for the 21 states
    (:data:`STATE_NAMES`; m, m/s, rad, rad/s, m/s², -) and the derived
    ``sigma_pos_h = sqrt(P_NN + P_EE)`` [m] and
    ``sigma_att = sqrt(trace P_phi)`` [rad]. ``attrs["P"]`` holds the final
    covariance and ``attrs["sources"]`` the sources used.

    Notes
    -----
    Propagation ``P_{k+1} = Φ_k P_k Φ_kᵀ + Q_{d,k}`` (Maybeck vol. 1 ch. 4);
    with aiding the state after the update at a fix time is reported.
    """
    src = ErrorSources.coerce(imu_errors)
    if not dt > 0:
        raise ValueError("dt must be > 0")
    # 21 states, random-walk biases: a zero rw density degenerates to a random constant
    model = ErrorModel(21, "random_walk", "random_walk",
                       noise=ErrorModelNoise(arw=src.arw, vrw=src.vrw, gyro_bias=src.gyro_rw,
                                             accel_bias=src.accel_rw))
    t, rows, f_b, w_ib = _truth_arrays(profile_or_truth, float(dt), duration)
    P = _initial_covariance(src, model, P0)
    Qc = model.Qc()
    outs, finals = _propagate(model, t, rows, f_b, w_ib, [(P, Qc)], aiding)
    out = outs[0]
    sd = np.sqrt(np.clip(out, 0.0, None))
    df = pd.DataFrame(sd, index=pd.Index(t, name="t"), columns=[f"sigma_{s}" for s in STATE_NAMES])
    df["sigma_pos_h"] = np.sqrt(out[:, 0] + out[:, 1])
    df["sigma_att"] = np.sqrt(out[:, 6:9].sum(axis=1))
    df.attrs["P"] = finals[0]
    df.attrs["sources"] = src.as_dict()
    return df


def _propagate(model: ErrorModel, t: NDArray, rows: NDArray, f_b: NDArray, w_ib: NDArray,
               cases: list[tuple[NDArray, NDArray]], aiding: Mapping[str, Any] | None
               ) -> tuple[list[NDArray], list[NDArray]]:
    """Diagonals (len(t), n) of ``P`` for several ``(P0, Qc)`` cases on one trajectory,
    and the final ``P`` of each case.

    ``Φ`` is shared by all cases (it depends on the trajectory only), so it is
    computed once per step; ``Q_d`` is computed (Van Loan) only for cases with
    noise.
    """
    from .. import rotation as rot
    import scipy.linalg
    Ps = [np.array(p, dtype=float) for p, _ in cases]
    noisy = [bool(np.any(q)) for _, q in cases]
    outs = [np.empty((t.size, model.n)) for _ in cases]
    for o, p in zip(outs, Ps):
        o[0] = np.diag(p)
    next_fix, period, R = np.inf, np.inf, None
    if aiding is not None:
        period = 1.0 / float(aiding["rate"])
        sig = np.broadcast_to(np.asarray(aiding.get("sigma", 1.0), dtype=float), (3,))
        R = np.diag(sig ** 2)
        next_fix = t[0] + period
    eye = np.eye(model.n)
    for k in range(t.size - 1):
        h = t[k + 1] - t[k]
        F = model.F(rows[k], f_b[k], w_ib[k])
        G = model.G(rows[k])
        phi = scipy.linalg.expm(F * h)
        fix = aiding is not None and t[k + 1] >= next_fix - 1e-9
        if fix:
            H = model.H_position(np.zeros(3), rot.mat_from_quat(rows[k + 1, 7:11]))
            while next_fix <= t[k + 1] + 1e-9:
                next_fix += period
        for i, (_, qc) in enumerate(cases):
            P = phi @ Ps[i] @ phi.T
            if noisy[i]:
                P += model.discretize(F, G, qc, h)[1]
            if fix:
                # Joseph form: stays symmetric positive semi-definite
                K = np.linalg.solve(H @ P @ H.T + R, H @ P).T
                A = eye - K @ H
                P = A @ P @ A.T + K @ R @ K.T
            P = 0.5 * (P + P.T)
            Ps[i] = P
            outs[i][k + 1] = np.diag(P)
    return outs, Ps


def source_responses(profile_or_truth: Any, imu_errors: Any, dt: float = 1.0,
                     P0: ArrayLike | None = None, aiding: Mapping[str, Any] | None = None, *,
                     duration: float | None = None) -> dict[str, pd.DataFrame]:
    """:func:`covariance_analysis` for all sources, each alone, and their total, in one pass.

    Returns ``{"total": df, <source>: df (that source only), "initial": df (P0 only)}``
    (free-inertial: the variances of the parts add up to the total). With
    ``aiding`` the parts are the source-only *filtered* covariances, which do
    not add (the gain depends on all sources).
    """
    src = ErrorSources.coerce(imu_errors)
    t, rows, f_b, w_ib = _truth_arrays(profile_or_truth, float(dt), duration)
    names = ["total"] + [s for s in SOURCES if getattr(src, s) != 0.0]
    cases = []
    for name in names:
        s = src if name == "total" else src.only(name)
        m = ErrorModel(21, "random_walk", "random_walk",
                       noise=ErrorModelNoise(arw=s.arw, vrw=s.vrw, gyro_bias=s.gyro_rw,
                                             accel_bias=s.accel_rw))
        cases.append((_initial_covariance(s, m, P0 if name == "total" else None), m.Qc()))
    if P0 is not None:
        names.append("initial")
        m = ErrorModel(21)
        cases.append((_initial_covariance(ErrorSources(), m, P0), np.zeros_like(cases[0][1])))
    outs, _ = _propagate(ErrorModel(21), t, rows, f_b, w_ib, cases, aiding)
    return {n: _frame(o, t) for n, o in zip(names, outs)}


def _frame(out: NDArray, t: NDArray) -> pd.DataFrame:
    sd = np.sqrt(np.clip(out, 0.0, None))
    df = pd.DataFrame(sd, index=pd.Index(t, name="t"), columns=[f"sigma_{s}" for s in STATE_NAMES])
    df["sigma_pos_h"] = np.sqrt(np.clip(out[:, 0] + out[:, 1], 0.0, None))
    df["sigma_att"] = np.sqrt(np.clip(out[:, 6:9].sum(axis=1), 0.0, None))
    return df
