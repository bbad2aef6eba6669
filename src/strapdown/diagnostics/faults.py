"""Sensor fault models for a redundant block (SPEC section 8).

A :class:`Fault` acts on one sensor (0-based column of the ``(k, n)``
measurement array) while it is *active*, ``t0 <= t < t1`` (``t1 = None``: to
the end of the record). With ``a(t)`` the indicator of that interval and
``m`` the fault-free output of the sensor:

============  ==============================================================
kind          faulty output
============  ==============================================================
``bias``      ``m + magnitude · a(t)`` (step)
``ramp``      ``m + magnitude · (t - t0) · a(t)`` (``magnitude`` in unit/s)
``scale``     ``m · (1 + magnitude · a(t))`` (scale-factor error)
``stuck``     ``m(t_s)`` while active, ``t_s`` the first sample with ``t >= t0``
``noise``     ``m + magnitude · w · a(t)``, ``w ~ N(0, 1)`` white
``spikes``    ``m + magnitude`` on one sample every ``period`` s while active
              (the first sample at or after ``t0 + q · period``, q = 0, 1, ...)
``loss``      ``0`` while active (a dead sensor)
============  ==============================================================

These are the "information failures" of the thesis (a sensor whose output
is wrong but plausible), the classic fault catalogue of Gustafsson,
*Adaptive Filtering and Change Detection*, Wiley 2000, ch. 11 and of
Sturza, "Navigation system integrity monitoring using redundant
measurements", Navigation 35(4), 1988.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["Fault", "FAULT_KINDS", "inject", "fault_mask"]

#: Fault kinds understood by :func:`inject`.
FAULT_KINDS = ("bias", "ramp", "scale", "stuck", "noise", "spikes", "loss")


@dataclass
class Fault:
    """One fault of one sensor.

    Parameters
    ----------
    kind
        One of :data:`FAULT_KINDS`.
    sensor
        0-based sensor index (column of the measurement array).
    t0
        Onset time [s].
    magnitude
        Bias [unit], ramp slope [unit/s], scale error [-], noise σ [unit],
        spike height [unit]; unused by ``stuck`` and ``loss``.
    t1
        End time [s] (exclusive); ``None`` = to the end.
    period
        Spike period [s] (``spikes`` only), > 0.
    """

    kind: str
    sensor: int
    t0: float
    magnitude: float = 0.0
    t1: float | None = None
    period: float = 1.0

    def __post_init__(self) -> None:
        if self.kind not in FAULT_KINDS:
            raise ValueError(f"unknown fault kind {self.kind!r}; expected one of "
                             f"{', '.join(FAULT_KINDS)}")
        if isinstance(self.sensor, bool) or int(self.sensor) != self.sensor or self.sensor < 0:
            raise ValueError(f"fault sensor must be a non-negative integer, got {self.sensor!r}")
        self.sensor = int(self.sensor)
        if not np.isfinite(self.t0):
            raise ValueError(f"fault t0 must be finite, got {self.t0!r}")
        if not np.isfinite(self.magnitude):
            raise ValueError(f"fault magnitude must be finite, got {self.magnitude!r}")
        if self.t1 is not None and not self.t1 > self.t0:
            raise ValueError(f"fault end t1 = {self.t1!r} must be after t0 = {self.t0!r}")
        if not (np.isfinite(self.period) and self.period > 0.0):
            raise ValueError(f"spike period must be positive, got {self.period!r}")

    def active(self, t: ArrayLike) -> np.ndarray:
        """Bool ``(k,)``: ``t0 <= t < t1``."""
        tt = np.asarray(t, dtype=float)
        on = tt >= self.t0
        if self.t1 is not None:
            on &= tt < self.t1
        return on

    def spike_samples(self, t: ArrayLike) -> np.ndarray:
        """Bool ``(k,)``: the samples that carry a spike (``spikes`` kind)."""
        tt = np.asarray(t, dtype=float)
        on = self.active(tt)
        # Spike number q of each sample; a spike sits on the first sample of each new q.
        # The tiny offset keeps t = t0 + q*period (up to rounding) in spike q, not q - 1.
        q = np.floor((tt - self.t0) / self.period + 1e-9)
        q = np.where(on, q, -1.0)
        prev = np.concatenate([[-1.0], q[:-1]])
        return on & (q != prev)


def _check_t(t: ArrayLike, k: int | None = None) -> np.ndarray:
    tt = np.asarray(t, dtype=float)
    if tt.ndim != 1:
        raise ValueError(f"t must be a 1-D array, got shape {tt.shape}")
    if k is not None and tt.shape[0] != k:
        raise ValueError(f"t has {tt.shape[0]} samples but m has {k} rows")
    return tt


def inject(t: ArrayLike, m: ArrayLike, faults: Sequence[Fault],
           rng: np.random.Generator | None = None) -> np.ndarray:
    """Apply faults to measurements.

    Parameters
    ----------
    t
        ``(k,)`` sample times [s], increasing.
    m
        ``(k, n)`` fault-free measurements (not modified).
    faults
        Applied in order (a later fault acts on the output of the earlier ones,
        e.g. ``stuck`` holds an already biased value).
    rng
        Random generator for ``noise`` faults (``default_rng()`` if None).

    Returns
    -------
    ndarray, shape (k, n)
        A new array.
    """
    out = np.array(m, dtype=float, copy=True)
    if out.ndim != 2:
        raise ValueError(f"m must be a (k, n) array, got shape {out.shape}")
    tt = _check_t(t, out.shape[0])
    n = out.shape[1]
    for f in faults:
        if f.sensor >= n:
            raise ValueError(f"fault on sensor {f.sensor} but the block has only {n} sensors "
                             f"(0-based indices 0..{n - 1})")
        on = f.active(tt)
        if not on.any():
            continue
        col = out[:, f.sensor]  # a view: the updates below edit `out` in place
        if f.kind == "bias":
            col[on] += f.magnitude
        elif f.kind == "ramp":
            col[on] += f.magnitude * (tt[on] - f.t0)
        elif f.kind == "scale":
            col[on] *= 1.0 + f.magnitude
        elif f.kind == "stuck":
            col[on] = col[np.argmax(on)]
        elif f.kind == "noise":
            rng = np.random.default_rng() if rng is None else rng
            col[on] += f.magnitude * rng.standard_normal(int(on.sum()))
        elif f.kind == "spikes":
            col[f.spike_samples(tt)] += f.magnitude
        elif f.kind == "loss":
            col[on] = 0.0
    return out


def fault_mask(t: ArrayLike, faults: Sequence[Fault], n: int, *,
               corrupted_only: bool = False) -> np.ndarray:
    """Truth table of which sensor is faulty when.

    Parameters
    ----------
    t
        ``(k,)`` sample times [s].
    faults
        The faults given to :func:`inject`.
    n
        Number of sensors.
    corrupted_only
        If True, a ``spikes`` fault marks only its spike samples; by default a
        sensor is faulty over the whole active interval of any fault (the
        sensor is broken between spikes too).

    Returns
    -------
    ndarray of bool, shape (k, n)
    """
    tt = _check_t(t)
    mask = np.zeros((tt.shape[0], int(n)), dtype=bool)
    for f in faults:
        if f.sensor >= n:
            raise ValueError(f"fault on sensor {f.sensor} but the block has only {n} sensors")
        if corrupted_only and f.kind == "spikes":
            mask[:, f.sensor] |= f.spike_samples(tt)
        else:
            mask[:, f.sensor] |= f.active(tt)
    return mask
