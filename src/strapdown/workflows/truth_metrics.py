"""Errors of a navigated trajectory against a truth trajectory (``--truth``).

:func:`truth_metrics`: RMS and maximum horizontal/vertical position and velocity errors,
heading and attitude errors of a whole trajectory; :class:`_TruthMetrics`: the same
accumulated over the chunks of a streamed run (the RMS from an exact sum of squares,
:class:`_ExactSum`, so the result does not depend on the chunking).
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ..errors import InputError
from ..io.load import load_trajectory

__all__ = ["truth_metrics"]


class _ExactSum:
    r"""The exact sum of non-negative doubles fed in pieces: each ``x = M 2^{e-53}``
    (``M`` an integer of 53 bits) goes into a bin of its exponent as two integers of 27
    and 26 bits (``np.bincount`` sums of at most 2^26 of them are exact in float64),
    the bins into one Python integer. The mean is then correctly rounded
    (``Fraction``), whatever the pieces (the rounding of ``np.mean`` depends on them)."""

    _K = 1200

    def __init__(self) -> None:
        self.total = 0
        self.n = 0

    def add(self, x: np.ndarray) -> None:
        x = np.asarray(x, dtype=float).ravel()
        self.n += x.size
        for lo in range(0, x.size, 1 << 25):
            m, e = np.frexp(x[lo:lo + (1 << 25)])
            big = (m * 9007199254740992.0).astype(np.int64)
            idx = (e + 1100).astype(np.int64)
            hi = np.bincount(idx, weights=(big >> 26).astype(float), minlength=2200)
            low = np.bincount(idx, weights=(big & ((1 << 26) - 1)).astype(float),
                              minlength=2200)
            for i in np.flatnonzero((hi != 0) | (low != 0)):
                mant = (int(hi[i]) << 26) + int(low[i])
                self.total += mant << (int(i) - 1100 - 53 + self._K)

    def mean(self) -> float:
        from fractions import Fraction
        return float(Fraction(self.total, self.n << self._K))


class _TruthMetrics:
    """:func:`truth_metrics` accumulated over trajectory chunks (same rows compared,
    the RMS from the exact sum of squares, the maximum)."""

    _KEYS = ("pos_horizontal_m", "pos_vertical_m", "vel_horizontal_mps", "vel_vertical_mps",
             "heading_deg", "attitude_deg")

    def __init__(self, truth: pd.DataFrame, truth_path) -> None:
        self.truth = truth
        self.path = truth.attrs.get("source", "truth") if truth_path is None or \
            isinstance(truth_path, pd.DataFrame) else truth_path
        self.sums = {k: _ExactSum() for k in self._KEYS}
        self.max = {k: 0.0 for k in self._KEYS}
        self.rows = 0
        self.span = [math.nan, math.nan]

    def add(self, traj: pd.DataFrame) -> None:
        from ..analysis.metrics import interpolate_trajectory, trajectory_errors
        if not len(traj):
            return
        tt = self.truth.index.to_numpy(float)
        times = traj.index.to_numpy(float)
        if self.rows == 0 and math.isnan(self.span[0]):
            self.span[0] = float(times[0])
        self.span[1] = float(times[-1])
        keep = (times >= tt[0] - 1e-9) & (times <= tt[-1] + 1e-9)
        if not keep.any():
            return
        est = traj[keep]
        ref = interpolate_trajectory(self.truth, np.clip(est.index.to_numpy(float), tt[0],
                                                         tt[-1]))
        ref.index = est.index
        err = trajectory_errors(est, ref)
        arcsec_deg = 1.0 / 3600.0
        values = {"pos_horizontal_m": np.hypot(err["north"], err["east"]).to_numpy(),
                  "pos_vertical_m": err["down"].to_numpy(),
                  "vel_horizontal_mps": np.hypot(err["VN"], err["VE"]).to_numpy(),
                  "vel_vertical_mps": err["VD"].to_numpy(),
                  "heading_deg": err["att_d"].to_numpy() * arcsec_deg,
                  "attitude_deg": err["att_err"].to_numpy() * arcsec_deg}
        for k, x in values.items():
            self.sums[k].add(x ** 2)
            self.max[k] = max(self.max[k], float(np.max(np.abs(x))))
        self.rows += int(keep.sum())

    def result(self) -> dict[str, Any]:
        if self.rows == 0:
            raise InputError("truth trajectory does not overlap the output times "
                             f"[{self.span[0]!r}, {self.span[1]!r}] s", file=str(self.path))
        out: dict[str, Any] = {
            "truth": str(self.path), "compared_rows": self.rows,
            "method": "truth interpolated to the output times (linear position/velocity, "
                      "slerp attitude)"}
        for k in self._KEYS:
            out[k] = {"rms": float(np.sqrt(self.sums[k].mean())), "max": self.max[k]}
        return out


def truth_metrics(traj: pd.DataFrame, truth_path: str | Path | pd.DataFrame
                  ) -> dict[str, Any]:
    """RMS and maximum errors of ``traj`` against a truth trajectory (a file of any format
    :func:`strapdown.io.load.load_trajectory` reads, or its frame).

    The truth is interpolated to the output times inside its span (linear in
    position and velocity, slerp in attitude; output rows outside the truth
    span are not compared), then :func:`strapdown.analysis.metrics.trajectory_errors`
    gives the NED position, velocity and attitude errors. Reported: horizontal
    ``sqrt(dN^2 + dE^2)`` and vertical ``|dD|`` position [m] and velocity
    [m/s], heading error (the down component of the NED attitude error) and
    total attitude error angle [deg].
    """
    if isinstance(truth_path, pd.DataFrame):
        truth = truth_path
        truth_path = truth.attrs.get("source", "truth")
    else:
        truth = load_trajectory(truth_path)
    acc = _TruthMetrics(truth, truth_path)
    acc.add(traj)
    return acc.result()
