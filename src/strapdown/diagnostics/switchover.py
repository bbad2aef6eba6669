"""Navigation with a redundant sensor block: detect, isolate, exclude, switch over.

A redundant block of ``n >= 4`` single-axis sensors with unit input axes
``h_i`` (the rows of ``H``, shape (n, 3)) measures, per sample interval,

.. math::

    m_k = H \\, x_k + \\varepsilon_k + f_k ,

where ``x_k`` is the body-frame (FRD) increment of the interval -- the angle
increment ``dθ_k`` [rad] of a gyro block or the velocity increment ``dv_k``
[m/s] of an accelerometer block -- ``ε_k`` the sensor noise and ``f_k`` a
fault. Because the model is linear in the *increments* (an integral of a
linear function of the rate is the same linear function of the integral), the
least-squares triad of a healthy subset ``S`` (a boolean mask ``s``),

.. math::

    \\hat x_k = (H_S^T H_S)^{-1} H_S^T m_{k,S},

is exact for noise-free data and unbiased otherwise; it needs ``|S| >= 3``
non-coplanar axes. Switch-over (thesis 3.4, conclusions; SPEC section 8)
means: a detector (parity space, :class:`~strapdown.diagnostics.parity.ParityDetector`,
or a learned one) flags and isolates a failed sensor, the sensor is removed
from ``S`` from then on, and the navigation computer keeps running on the
reconfigured triad. Without switch-over the all-sensor estimate propagates a
fault ``f`` on sensor ``j`` into the triad as ``(H^T H)^{-1} h_j f``.

Everything here is vectorized: the detector runs over the whole record, the
triads of all samples come from one least-squares evaluation per distinct
healthy set, and one :class:`~strapdown.mechanization.navigator.Navigator`
pass (numba kernels) integrates them -- no Python loop per sample.

References
----------
Sturza, M. A., "Navigation system integrity monitoring using redundant
measurements", *Navigation* 35(4), 1988.
Gustafson, D., Dowdle, J., Flueckiger, K., "A high integrity, low cost
integrated GPS/INS", ION GPS 1993 (parity-space FDI).
Potter, J. E., Suman, M. C., "Thresholdless redundancy management with arrays
of skewed instruments", AGARDograph 224, 1977.
Titterton & Weston, *Strapdown Inertial Navigation Technology*, 2nd ed.,
sec. 8.6 (redundant sensor configurations).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike

from ..mechanization.navigator import (Navigator, NavigatorConfig, initial_row,
                                       trajectory_frame)

__all__ = ["RedundantNavResult", "navigate_redundant", "healthy_triads",
           "exclusion_events", "EXCLUSION_COLUMNS"]

#: Columns of :attr:`RedundantNavResult.exclusions`.
EXCLUSION_COLUMNS = ["t", "block", "sensor", "event"]


class _Detector(Protocol):  # the interface shared by the parity and learned detectors
    def run(self, t: np.ndarray, m: np.ndarray) -> Any: ...


@dataclass(frozen=True)
class RedundantNavResult:
    """Result of :func:`navigate_redundant`.

    Attributes
    ----------
    trajectory
        Trajectory frame (see :mod:`strapdown`), the initial state first.
    exclusions
        One row per event, columns :data:`EXCLUSION_COLUMNS`: ``t`` [s],
        ``block`` (``"gyro"``/``"accel"``), ``sensor`` (0-based index in the
        block), ``event`` (``"alarm"``: first alarm of the block's detector,
        sensor -1 if none isolated; ``"isolated"``: first isolation;
        ``"excluded"``/``"restored"``: the sensor left/re-entered the healthy set).
    healthy_gyro, healthy_accel
        Healthy masks (k, n) used at each sample (all True without switch-over).
    detection_gyro, detection_accel
        The detectors' results (``None`` where no detector was given).
    triad_gyro, triad_accel
        The reconstructed FRD increments (k, 3) fed to the navigator.
    switchover
        Whether exclusion was applied.
    """

    trajectory: pd.DataFrame
    exclusions: pd.DataFrame
    healthy_gyro: np.ndarray
    healthy_accel: np.ndarray
    detection_gyro: Any = None
    detection_accel: Any = None
    triad_gyro: np.ndarray = field(default_factory=lambda: np.empty((0, 3)))
    triad_accel: np.ndarray = field(default_factory=lambda: np.empty((0, 3)))
    switchover: bool = True


def healthy_triads(block: Any, m: np.ndarray, healthy: np.ndarray) -> np.ndarray:
    """Least-squares triads of every sample on its own healthy subset.

    Parameters
    ----------
    block
        :class:`~strapdown.diagnostics.block.RedundantBlock` (its ``H``, (n, 3)).
    m
        Measurements (k, n).
    healthy
        Healthy masks (k, n).

    Returns
    -------
    ndarray (k, 3)
        ``x_k = (H_S^T H_S)^{-1} H_S^T m_{k,S}`` with ``S`` the healthy set of
        sample ``k``; NaN rows where the set spans fewer than 3 dimensions.

    Notes
    -----
    A record has only a few distinct healthy sets (one per exclusion), so the
    pseudo-inverse is formed once per set and applied to all its samples at
    once: ``O(k n)`` work, no per-sample loop.
    """
    h = np.asarray(block.H, dtype=float)
    m = np.asarray(m, dtype=float)
    healthy = np.asarray(healthy, dtype=bool)
    out = np.full((len(m), 3), np.nan)
    sets, inverse = np.unique(healthy, axis=0, return_inverse=True)
    inverse = np.asarray(inverse).reshape(-1)
    for j, s in enumerate(sets):
        rows = inverse == j
        hs = h[s]
        if hs.shape[0] < 3 or np.linalg.matrix_rank(hs) < 3:
            continue  # unobservable triad: leave NaN so that the caller notices
        # pinv of the subset; rows of m restricted to the same columns
        out[rows] = m[np.ix_(rows, s)] @ np.linalg.pinv(hs).T
    return out


def exclusion_events(t: np.ndarray, healthy: np.ndarray, block_name: str,
                     detection: Any = None) -> list[dict[str, Any]]:
    """Events of one block: first alarm, first isolation and healthy-set changes.

    A sensor is *excluded* at the first sample where its mask turns False and
    *restored* where it turns True again (``healthy[k-1, j] != healthy[k, j]``).
    """
    events: list[dict[str, Any]] = []
    if detection is not None:
        t_alarm = getattr(detection, "first_alarm_time", None)
        if t_alarm is not None and np.isfinite(t_alarm):
            iso = getattr(detection, "first_isolated_sensor", None)
            events.append({"t": float(t_alarm), "block": block_name,
                           "sensor": -1 if iso is None or iso < 0 else int(iso),
                           "event": "alarm"})
            isolated = np.asarray(getattr(detection, "isolated", []))
            if isolated.shape == (len(t),) and np.any(isolated >= 0):
                k = int(np.argmax(isolated >= 0))
                events.append({"t": float(t[k]), "block": block_name,
                               "sensor": int(isolated[k]), "event": "isolated"})
    h = np.asarray(healthy, dtype=bool)
    if len(h) > 1:
        change = h[1:] != h[:-1]
        for k, j in zip(*np.nonzero(change)):
            events.append({"t": float(t[k + 1]), "block": block_name, "sensor": int(j),
                           "event": "restored" if h[k + 1, j] else "excluded"})
    if len(h) and not h[0].all():  # excluded from the very first sample
        for j in np.nonzero(~h[0])[0]:
            events.append({"t": float(t[0]), "block": block_name, "sensor": int(j),
                           "event": "excluded"})
    return events


def _block_triads(t: np.ndarray, m: np.ndarray, block: Any, detector: _Detector | None,
                  switchover: bool) -> tuple[np.ndarray, np.ndarray, Any]:
    """Detection, healthy masks and triads of one block."""
    k, n = m.shape
    detection = None if detector is None else detector.run(t, m)
    if switchover and detection is not None:
        if hasattr(detector, "exclude_and_reconfigure"):
            _, healthy = detector.exclude_and_reconfigure(t, m, detection)
        else:
            healthy = _latched_masks(detection.isolated, k, n)
        healthy = np.asarray(healthy, dtype=bool).reshape(k, n)
    else:
        # no switch-over: every sensor always enters the triad, so a fault propagates
        healthy = np.ones((k, n), dtype=bool)
    return healthy, healthy_triads(block, m, healthy), detection


def _latched_masks(isolated: ArrayLike, k: int, n: int) -> np.ndarray:
    """Healthy masks from per-sample isolations (-1: none), exclusion latched.

    Once isolated, a sensor stays excluded (a failed sensor is not trusted
    again within the run): ``healthy[k, j] = not any(isolated[:k+1] == j)``.
    """
    iso = np.asarray(isolated).reshape(-1)
    healthy = np.ones((k, n), dtype=bool)
    for j in range(n):  # loop over sensors, not samples
        hit = iso == j
        if hit.any():
            healthy[int(np.argmax(hit)):, j] = False
    return healthy


def navigate_redundant(t: ArrayLike, gyro_m: ArrayLike, accel_m: ArrayLike, gyro_block: Any,
                       accel_block: Any, pva0: ArrayLike | dict,
                       detector_gyro: _Detector | None = None,
                       detector_accel: _Detector | None = None,
                       config: NavigatorConfig | None = None,
                       switchover: bool = True) -> RedundantNavResult:
    """Navigate on a redundant gyro block and a redundant accelerometer block.

    Parameters
    ----------
    t
        Sample times (k,) [s], strictly increasing; the first row is the
        initial time (its increment is not used, as in :class:`Navigator`).
    gyro_m
        Angle increments of the gyro block's sensors (k, n_g) [rad] over
        ``(t_{k-1}, t_k]``: ``m = H dθ + noise + fault``.
    accel_m
        Velocity increments of the accelerometer block's sensors (k, n_a) [m/s].
    gyro_block, accel_block
        :class:`~strapdown.diagnostics.block.RedundantBlock` of each sensor set.
    pva0
        Initial ``lat, lon, alt, VN, VE, VD, roll, pitch, heading`` [deg, m,
        m/s, deg] (mapping or sequence).
    detector_gyro, detector_accel
        Objects with ``run(t, m)`` (``ParityDetector``, ``LearnedDetector``);
        ``None``: that block is not monitored (all sensors used).
    config
        Navigator options.
    switchover
        ``True``: exclude isolated sensors and reconfigure the triad
        (``detector.exclude_and_reconfigure``); ``False``: detect and report
        only, the triad always uses all sensors (the fault propagates).

    Returns
    -------
    RedundantNavResult

    Notes
    -----
    With ``S_k`` the healthy set at sample ``k``,
    ``dθ_k = H_{g,S}^+ m_{g,k,S}`` and ``dv_k = H_{a,S}^+ m_{a,k,S}``
    (Moore-Penrose pseudo-inverse = least squares), then one navigator pass
    over ``(t, dθ, dv)``. With a fault of size ``f`` on gyro ``j`` propagating
    without switch-over, the triad error is ``δω = (H^T H)^{-1} h_j f``; for a
    constant drift ``δω`` the horizontal position error of a free inertial
    solution grows like ``g |δω_h| t^3 / 6`` at first, bounded by the Schuler
    oscillation ``R |δω_h| (t - sin(ω_s t)/ω_s)`` (Titterton & Weston, sec. 12.3).
    """
    t = np.ascontiguousarray(t, dtype=float).reshape(-1)
    gm = np.asarray(gyro_m, dtype=float)
    am = np.asarray(accel_m, dtype=float)
    k = len(t)
    for name, m, block in (("gyro_m", gm, gyro_block), ("accel_m", am, accel_block)):
        if m.ndim != 2 or m.shape != (k, block.n):
            raise ValueError(f"{name} must have shape ({k}, {block.n}) for the "
                             f"{block.n}-sensor block; got {m.shape}")
    hg, dtheta, det_g = _block_triads(t, gm, gyro_block, detector_gyro, switchover)
    ha, dv, det_a = _block_triads(t, am, accel_block, detector_accel, switchover)
    # the first row's increment is never used; a NaN there must not stop the run
    bad = ~(np.isfinite(dtheta[1:]).all(axis=1) & np.isfinite(dv[1:]).all(axis=1))
    if bad.any():
        kb = int(np.argmax(bad)) + 1
        raise ValueError(f"fewer than three non-coplanar healthy sensors left at t = "
                         f"{t[kb]:.6f} s: the triad is unobservable")
    dtheta[0] = 0.0
    dv[0] = 0.0
    nav = Navigator(pva0, config, "increments")
    rows = nav.process_arrays(t, dtheta, dv)
    traj = pd.concat([initial_row(pva0, t[0]), trajectory_frame(rows)])
    events = (exclusion_events(t, hg, "gyro", det_g)
              + exclusion_events(t, ha, "accel", det_a))
    excl = pd.DataFrame(events, columns=EXCLUSION_COLUMNS)
    if len(excl):
        excl = excl.sort_values(["t", "block", "sensor"], kind="stable").reset_index(drop=True)
    return RedundantNavResult(trajectory=traj, exclusions=excl, healthy_gyro=hg,
                              healthy_accel=ha, detection_gyro=det_g, detection_accel=det_a,
                              triad_gyro=dtheta, triad_accel=dv, switchover=switchover)
