r"""INS error budget and its inverse (permissible sensor errors) by covariance analysis.

Free-inertial error covariance is linear in each independent source's
variance (:mod:`.covariance`): with ``P_i`` the response to source ``i``
alone, ``P = sum_i P_i`` and, for a horizontal-position criterion,

.. math::

    \sigma_h^2(T) = \sum_i v_i, \qquad v_i = c_i \sigma_i^2 .

The *budget* lists ``v_i`` and its share ``v_i / \sigma_h^2`` (Groves 2nd ed.
ch. 14.5, error budgets; Maybeck vol. 1 ch. 6, "error budget" by switching
sources off one at a time). The *inverse* — the accuracy synthesis of the
thesis's computer study (:mod:`strapdown.analysis.requirements`) — allocates
each of ``m`` sources an equal share ``X^2 / m`` of a requirement
``sigma_h(T) <= X`` and scales each σ analytically:
``sigma_i,max = sigma_i sqrt(X^2 / (m v_i))``.
"""
from __future__ import annotations

from typing import Any, Mapping

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike

from .covariance import SOURCES, ErrorSources, source_responses

__all__ = ["error_budget", "permissible_errors", "plot_budget", "REFERENCE_VALUES",
           "free_inertial_montecarlo", "montecarlo_budget"]

#: unit-ish reference σ used to probe a source that is zero in the given IMU (SI)
REFERENCE_VALUES = {"gyro_bias": 4.85e-6, "accel_bias": 1e-3, "gyro_rw": 1e-7, "accel_rw": 1e-5,
                    "arw": 2.9e-5, "vrw": 1e-3, "gyro_scale": 1e-4, "accel_scale": 1e-4}


def error_budget(profile_or_truth: Any, imu_errors: Any, dt: float = 1.0, *,
                 duration: float | None = None, P0: ArrayLike | None = None,
                 aiding: Mapping[str, Any] | None = None, return_responses: bool = False
                 ) -> pd.DataFrame | tuple[pd.DataFrame, dict[str, pd.DataFrame]]:
    """Contribution of each error source to the final position and attitude σ.

    Returns
    -------
    DataFrame indexed by ``source`` (the non-zero sources, ``initial`` for
    ``P0``, and ``total``) with ``sigma_pos_h`` [m], ``sigma_att`` [rad] of the
    source alone at the final time, and ``share_pos``, ``share_att`` — the
    fraction of the total variance (they sum to 1 in free inertial; with
    ``aiding`` the source-only filtered variances do not add and the shares
    are indicative only). ``return_responses`` adds the per-source σ histories.
    """
    resp = source_responses(profile_or_truth, imu_errors, dt, P0, aiding, duration=duration)
    tot = resp["total"].iloc[-1]
    rows = []
    for name, df in resp.items():
        last = df.iloc[-1]
        rows.append({"source": name, "sigma_pos_h": last["sigma_pos_h"],
                     "sigma_att": last["sigma_att"],
                     "share_pos": last["sigma_pos_h"] ** 2 / tot["sigma_pos_h"] ** 2,
                     "share_att": last["sigma_att"] ** 2 / tot["sigma_att"] ** 2})
    table = pd.DataFrame(rows).set_index("source")
    table = pd.concat([table.drop("total"), table.loc[["total"]]])
    return (table, resp) if return_responses else table


def permissible_errors(profile_or_truth: Any, imu_errors: Any, criterion_position: float,
                       dt: float = 1.0, *, duration: float | None = None,
                       sources: tuple[str, ...] | None = None) -> pd.DataFrame:
    r"""Largest σ of each source meeting ``sigma_h(T) <= criterion_position`` (equal shares).

    Each of the ``m`` sources (default: all of :data:`SOURCES`) is allowed the
    variance ``X^2 / m``; as ``v_i = c_i \sigma_i^2`` exactly (free inertial),
    ``\sigma_{i,max} = \sigma_i^{ref} X / \sqrt{m v_i^{ref}}`` with the
    given value (or :data:`REFERENCE_VALUES` if it is zero) as reference.

    Returns
    -------
    DataFrame indexed by ``source``: ``given``, ``permissible`` (SI), ``ratio``
    (given / permissible; > 1 violates the allocation) and ``sigma_pos_h`` of
    the source at its permissible value [m] (``X / sqrt(m)``).
    """
    given = ErrorSources.coerce(imu_errors)
    names = tuple(SOURCES if sources is None else sources)
    ref = ErrorSources(**{n: (getattr(given, n) or REFERENCE_VALUES[n]) for n in names})
    resp = source_responses(profile_or_truth, ref, dt, duration=duration)
    X = float(criterion_position)
    m = len(names)
    rows = []
    for n in names:
        v = resp[n]["sigma_pos_h"].iloc[-1] ** 2
        s_max = getattr(ref, n) * X / np.sqrt(m * v) if v > 0 else np.inf
        rows.append({"source": n, "given": getattr(given, n), "permissible": s_max,
                     "ratio": getattr(given, n) / s_max, "sigma_pos_h": X / np.sqrt(m)})
    return pd.DataFrame(rows).set_index("source")


def plot_budget(responses: Mapping[str, pd.DataFrame], path: str, quantity: str = "sigma_pos_h"
                ) -> None:
    """Stacked plot of the variance contributions of the sources over time (free inertial)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    parts = {k: v for k, v in responses.items() if k != "total"}
    t = responses["total"].index.to_numpy()
    fig, ax = plt.subplots(figsize=(8, 4.5))
    ax.stackplot(t, *[df[quantity].to_numpy() ** 2 for df in parts.values()],
                 labels=list(parts))
    ax.plot(t, responses["total"][quantity].to_numpy() ** 2, "k--", lw=1, label="total")
    ax.set_xlabel("t [s]")
    ax.set_ylabel(f"variance of {quantity}")
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    from ..io.atomic import save_figure
    try:
        save_figure(fig, path, dpi=100)     # atomic; a bad path names --plot
    finally:
        plt.close(fig)


def free_inertial_montecarlo(profile: Any, imu_errors: Any, n: int, rng: np.random.Generator,
                             times: ArrayLike, rate: float = 100.0) -> np.ndarray:
    """Navigation errors ``(n, len(times), 9)`` of ``n`` free-inertial navigator runs.

    Per run, every non-zero source of :class:`ErrorSources` is drawn from ``rng``: turn-on
    biases and scale factors as random constants per axis, bias random walks as
    cumulative white noise, ARW/VRW as white increment noise; the increments are the
    exact ideal ones of ``profile`` (:meth:`Profile.imu_increments`) and the errors
    ``[dr_n, dv_n, phi]`` are taken against its truth at ``times``
    (:func:`strapdown.estimation.error_model.nav_state_error`).
    """
    from ..estimation.error_model import nav_state_error
    from ..mechanization.navigator import navigate
    src = ErrorSources.coerce(imu_errors)
    t = profile.sample_times(rate)
    ideal = profile.imu_increments(t)
    dt = np.r_[0.0, np.diff(t)][:, None]
    g0 = ideal[["dtheta_x", "dtheta_y", "dtheta_z"]].to_numpy()
    a0 = ideal[["dv_x", "dv_y", "dv_z"]].to_numpy()
    times = np.asarray(times, dtype=float)
    truth = profile.trajectory(times)
    out = np.empty((int(n), len(times), 9))
    for r in range(int(n)):
        g = g0 * (1.0 + rng.normal(0.0, src.gyro_scale, 3)) + rng.normal(0.0, src.gyro_bias, 3) * dt
        a = a0 * (1.0 + rng.normal(0.0, src.accel_scale, 3)) + rng.normal(0.0, src.accel_bias, 3) * dt
        if src.gyro_rw:
            g += np.cumsum(rng.normal(0.0, src.gyro_rw, g0.shape) * np.sqrt(dt), axis=0) * dt
        if src.accel_rw:
            a += np.cumsum(rng.normal(0.0, src.accel_rw, a0.shape) * np.sqrt(dt), axis=0) * dt
        g += rng.normal(0.0, 1.0, g0.shape) * src.arw * np.sqrt(dt)
        a += rng.normal(0.0, 1.0, a0.shape) * src.vrw * np.sqrt(dt)
        g[0] = a[0] = 0.0
        imu = ideal.copy()
        imu[["dtheta_x", "dtheta_y", "dtheta_z"]] = g
        imu[["dv_x", "dv_y", "dv_z"]] = a
        nav = navigate(imu, profile.pva())
        nav = nav.iloc[np.searchsorted(nav.index.to_numpy(), times - 1e-9)]
        out[r] = nav_state_error(np.radians(nav.lat), np.radians(nav.lon), nav.alt,
                                 nav[["VN", "VE", "VD"]].to_numpy(),
                                 nav[["q_w", "q_x", "q_y", "q_z"]].to_numpy(),
                                 np.radians(truth.lat), np.radians(truth.lon), truth.alt,
                                 truth[["VN", "VE", "VD"]].to_numpy(),
                                 truth[["q_w", "q_x", "q_y", "q_z"]].to_numpy())
    return out


def montecarlo_budget(profile: Any, imu_errors: Any, n: int, rng: np.random.Generator,
                      rate: float = 100.0) -> pd.DataFrame:
    """The error budget in Monte Carlo form: per non-zero source (alone) and all together,
    the final horizontal-position and attitude σ over ``n`` free-inertial runs, with the
    relative sampling error ``1 / sqrt(2 (n - 1))`` of a standard deviation; compare with
    :func:`error_budget` (the covariance form).

    Returns
    -------
    DataFrame
        ``source, sigma_pos_h, sigma_att, rel_sampling_error``.
    """
    src = ErrorSources.coerce(imu_errors)
    t_end = float(profile.duration) + float(profile.t_start)
    rows = []
    names = [k for k, v in src.as_dict().items() if v] + ["total"]
    for name in names:
        s = src if name == "total" else src.only(name)
        e = free_inertial_montecarlo(profile, s, n, rng, [t_end], rate)[:, 0]
        rows.append({"source": name,
                     "sigma_pos_h": float(np.sqrt(np.mean(e[:, 0] ** 2 + e[:, 1] ** 2))),
                     "sigma_att": float(np.sqrt(np.mean(np.sum(e[:, 6:9] ** 2, axis=1)))),
                     "rel_sampling_error": 1.0 / np.sqrt(2.0 * (n - 1))})
    return pd.DataFrame(rows)
