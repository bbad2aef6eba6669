r"""Monte Carlo comparison of fault detectors on one set of simulated data.

For every fault kind and magnitude of a grid, ``n_runs`` records of a redundant block
are simulated, one fault is injected on a random sensor at a fixed onset, and every
detector is run on the *same* records (common random numbers, so that differences
between detectors are not sampling noise).  Long fault-free records give the false
alarm rate.  The measures are the classic ones of change detection (Gustafsson,
*Adaptive Filtering and Change Detection*, 2000, sect. 3.6 and ch. 11; Basseville &
Nikiforov, *Detection of Abrupt Changes*, 1993, ch. 4):

* detection probability :math:`P_D`: fraction of runs with an alarm at or after the
  onset :math:`t_0`;
* detection delay: median over detected runs of :math:`t_a - t_0` (first alarm
  :math:`t_a \ge t_0`), in samples and seconds;
* correct isolation rate: fraction of detected runs whose isolated sensor at the first
  alarm is the faulty one — the sensor a switch-over would drop (thesis 3.4);
* false-alarm rate: alarm *events* (rising edges of the alarm) per hour and the
  fraction of alarmed decisions, on the fault-free records.

A detector is any object with ``run(t, m) -> DetectionResult``
(:class:`~strapdown.diagnostics.parity.ParityDetector`,
:class:`~strapdown.diagnostics.learned.LearnedDetector`).  The records are short and the
detectors vectorised over samples, so the runs are a plain loop; process parallelism
(:func:`strapdown.analysis.sweep.run_sweep`) would cost more in pickling the detectors
than it saves.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Mapping, Sequence

import numpy as np
import pandas as pd

from strapdown.diagnostics.block import RedundantBlock
from strapdown.diagnostics.faults import Fault, inject

__all__ = ["default_grid", "simulate_record", "evaluate", "roc", "plot_roc",
           "plot_evaluation"]


def default_grid(sigma: float, rate_hz: float = 100.0) -> dict[str, list[float]]:
    """A magnitude grid per fault kind in the units of :class:`Fault` (σ = ``sigma``)."""
    s = float(np.mean(np.asarray(sigma, dtype=float)))
    return {
        "bias": [1 * s, 2 * s, 3 * s, 5 * s, 8 * s],
        "ramp": [x * s * rate_hz / 100.0 for x in (1.0, 3.0, 10.0, 30.0)],
        "scale": [0.02, 0.05, 0.1, 0.2],
        "noise": [1 * s, 2 * s, 4 * s],
        "spikes": [5 * s, 10 * s, 20 * s],
        "stuck": [0.0],
        "loss": [0.0],
    }


def simulate_record(block: RedundantBlock, sigma: float | Sequence[float], rate_hz: float,
                    n_samples: int, rng: np.random.Generator, scale: float | None = None
                    ) -> tuple[np.ndarray, np.ndarray]:
    """Fault-free record ``(t, m)`` of a block on a random smooth true signal.

    The true vector is a random offset (up to 50 σ) plus a sinusoid (up to 10 σ,
    0.05-2 Hz) per axis: the parity residual does not see it (:math:`VH = 0`), but
    scale faults and raw-signal features do, so it is not left at zero.
    """
    s = float(np.mean(np.asarray(sigma, dtype=float))) if scale is None else float(scale)
    t = np.arange(n_samples) / rate_hz
    offset = rng.normal(0.0, 1.0, 3) * rng.uniform(0.0, 50.0 * s)
    amp = rng.uniform(0.0, 10.0 * s, 3)
    freq = rng.uniform(0.05, 2.0, 3)
    phase = rng.uniform(0.0, 2 * np.pi, 3)
    x = offset + amp * np.sin(2 * np.pi * freq * t[:, None] + phase)
    return t, block.simulate(x, sigma, rng)


@dataclass
class _Record:
    t: np.ndarray
    m: np.ndarray
    sensor: int
    i0: int


def _fault_records(block: RedundantBlock, sigma: Any, rate_hz: float, kind: str,
                   magnitude: float, n_runs: int, n_pre: int, n_post: int,
                   rng: np.random.Generator, spike_period: float) -> list[_Record]:
    """Records with one fault on a random sensor from sample ``n_pre`` on."""
    out = []
    for _ in range(n_runs):
        t, m = simulate_record(block, sigma, rate_hz, n_pre + n_post, rng)
        sensor = int(rng.integers(block.n))
        # Onset half a sample before sample n_pre so that it is exactly that sample.
        t0 = t[n_pre] - 0.5 / rate_hz
        f = Fault(kind, sensor, t0, magnitude=magnitude, period=spike_period)
        out.append(_Record(t, inject(t, m, [f], rng), sensor, n_pre))
    return out


def _false_alarms(detector: Any, records: Sequence[tuple[np.ndarray, np.ndarray]],
                  rate_hz: float) -> tuple[float, float]:
    """(alarm events per hour, fraction of alarmed decisions) on fault-free records."""
    events = 0
    alarmed = 0
    decisions = 0
    hours = 0.0
    for t, m in records:
        a = np.asarray(detector.run(t, m).alarm, bool)
        events += int(a[0]) + int(np.count_nonzero(a[1:] & ~a[:-1]))
        alarmed += int(a.sum())
        decisions += a.size
        hours += a.size / rate_hz / 3600.0
    return events / hours, alarmed / decisions


def _detection_stats(detector: Any, records: Sequence[_Record], rate_hz: float
                     ) -> dict[str, float]:
    """Pd, isolation rate and median delay of a detector on faulty records."""
    detected = 0
    correct = 0
    delays = []
    for r in records:
        res = detector.run(r.t, r.m)
        a = np.asarray(res.alarm, bool)
        idx = np.flatnonzero(a[r.i0:])
        if len(idx) == 0:
            continue
        detected += 1
        delays.append(int(idx[0]))
        correct += int(np.asarray(res.isolated)[r.i0 + idx[0]] == r.sensor)
    n = len(records)
    d = np.asarray(delays, float)
    return {
        "pd": detected / n,
        "isolation_rate": correct / detected if detected else np.nan,
        "isolation_rate_all": correct / n,
        "delay_samples": float(np.median(d)) if detected else np.nan,
        "delay_s": float(np.median(d)) / rate_hz if detected else np.nan,
    }


def evaluate(detectors: Mapping[str, Any], block: RedundantBlock,
             sigma: float | Sequence[float], rate_hz: float = 100.0,
             faults: Mapping[str, Sequence[float]] | None = None, n_runs: int = 50,
             rng: np.random.Generator | None = None, n_pre: int = 40, n_post: int = 60,
             fault_free_runs: int = 10, fault_free_samples: int = 6000,
             spike_period: float | None = None) -> pd.DataFrame:
    """Detection probability, delay, isolation and false-alarm rate of detectors.

    Parameters
    ----------
    detectors
        ``name -> detector`` with ``run(t, m) -> DetectionResult``.
    block, sigma, rate_hz
        Sensor block, noise σ (scalar or ``(n,)``) and sampling rate [Hz].
    faults
        ``kind -> magnitudes`` grid (:func:`default_grid` if None).
    n_runs
        Records per (kind, magnitude).
    rng
        Random generator (``default_rng()`` if None).
    n_pre, n_post
        Samples before the onset (detector warm-up; its false alarms there are not
        counted) and after it (the detection horizon, ``n_post / rate_hz`` s).
    fault_free_runs, fault_free_samples
        Fault-free records for the false-alarm rate
        (``fault_free_runs * fault_free_samples / rate_hz`` s in all).
    spike_period
        Period of ``spikes`` faults [s]; default ``n_post / 4`` samples.

    Returns
    -------
    pandas.DataFrame
        One row per detector, kind and magnitude: ``detector, kind, magnitude,
        n_runs, pd, isolation_rate`` (among detected runs), ``isolation_rate_all``
        (among all runs), ``delay_samples, delay_s`` (medians over detected runs),
        ``far_per_hour`` (alarm events per hour) and ``false_alarm_prob`` (per
        decision); the last two are the same for all rows of a detector.
    """
    rng = np.random.default_rng() if rng is None else rng
    grid = default_grid(sigma, rate_hz) if faults is None else faults
    period = spike_period if spike_period is not None else max(n_post // 4, 1) / rate_hz
    ff = [simulate_record(block, sigma, rate_hz, fault_free_samples, rng)
          for _ in range(fault_free_runs)]
    far = {name: _false_alarms(det, ff, rate_hz) for name, det in detectors.items()}
    rows = []
    for kind, mags in grid.items():
        for mag in mags:
            recs = _fault_records(block, sigma, rate_hz, kind, float(mag), n_runs, n_pre,
                                  n_post, rng, period)
            for name, det in detectors.items():
                row = {"detector": name, "kind": kind, "magnitude": float(mag),
                       "n_runs": n_runs}
                row.update(_detection_stats(det, recs, rate_hz))
                row["far_per_hour"], row["false_alarm_prob"] = far[name]
                rows.append(row)
    return pd.DataFrame(rows)


def roc(detector_factory: Callable[[float], Any] | Any, grid: Sequence[float],
        block: RedundantBlock, sigma: float | Sequence[float], rate_hz: float = 100.0,
        kind: str = "bias", magnitude: float | None = None, n_runs: int = 50,
        rng: np.random.Generator | None = None, n_pre: int = 40, n_post: int = 60,
        fault_free_runs: int = 5, fault_free_samples: int = 6000) -> pd.DataFrame:
    r"""Receiver operating characteristic: :math:`P_D` against false-alarm rate.

    Parameters
    ----------
    detector_factory
        Either a callable ``param -> detector`` (e.g. ``lambda pfa:
        ParityDetector(block, sigma, pfa=pfa)``) evaluated at every ``grid`` value, or
        a detector, in which case ``grid`` are thresholds on its ``statistic``
        (alarm :math:`= \text{statistic} > \gamma`) and it is run only once per record.
    grid
        Design false-alarm probabilities (or other parameter) or thresholds.
    kind, magnitude
        The fault of the faulty records (default magnitude 3 σ for ``bias``).
    n_runs, rng, n_pre, n_post, fault_free_runs, fault_free_samples
        As in :func:`evaluate`; all grid points use the same records, so that the
        curve is monotonic when the alarm sets are nested.

    Returns
    -------
    pandas.DataFrame
        ``param, pd, isolation_rate, delay_samples, far_per_hour,
        false_alarm_prob`` per grid value, in grid order.
    """
    rng = np.random.default_rng() if rng is None else rng
    if magnitude is None:
        magnitude = 3.0 * float(np.mean(np.asarray(sigma, dtype=float)))
    ff = [simulate_record(block, sigma, rate_hz, fault_free_samples, rng)
          for _ in range(fault_free_runs)]
    recs = _fault_records(block, sigma, rate_hz, kind, float(magnitude), n_runs, n_pre,
                          n_post, rng, max(n_post // 4, 1) / rate_hz)
    rows = []
    if callable(detector_factory) and not hasattr(detector_factory, "run"):
        for p in grid:
            det = detector_factory(p)
            row = {"param": float(p)}
            row.update(_detection_stats(det, recs, rate_hz))
            row["far_per_hour"], row["false_alarm_prob"] = _false_alarms(det, ff, rate_hz)
            rows.append(row)
    else:
        det = detector_factory
        # Run once per record and re-threshold the statistic: exact nesting of the
        # alarm sets and len(grid) times cheaper.
        ff_res = [(t, det.run(t, m)) for t, m in ff]
        fr_res = [(r, det.run(r.t, r.m)) for r in recs]
        for g in grid:
            rows.append({"param": float(g),
                         **_threshold_stats(fr_res, ff_res, float(g), rate_hz)})
    return pd.DataFrame(rows)


def _threshold_stats(fr_res: Sequence[tuple[_Record, Any]],
                     ff_res: Sequence[tuple[np.ndarray, Any]], g: float, rate_hz: float
                     ) -> dict[str, float]:
    """ROC point of a re-thresholded statistic (isolation taken from the detector)."""
    detected = correct = 0
    delays = []
    for r, res in fr_res:
        a = np.asarray(res.statistic, float)[r.i0:] > g
        idx = np.flatnonzero(a)
        if len(idx) == 0:
            continue
        detected += 1
        delays.append(idx[0])
        correct += int(np.asarray(res.isolated)[r.i0 + idx[0]] == r.sensor)
    events = alarmed = decisions = 0
    for _, res in ff_res:
        a = np.asarray(res.statistic, float) > g
        events += int(a[0]) + int(np.count_nonzero(a[1:] & ~a[:-1]))
        alarmed += int(a.sum())
        decisions += a.size
    hours = decisions / rate_hz / 3600.0
    n = len(fr_res)
    return {"pd": detected / n,
            "isolation_rate": correct / detected if detected else np.nan,
            "delay_samples": float(np.median(delays)) if detected else np.nan,
            "far_per_hour": events / hours, "false_alarm_prob": alarmed / decisions}


def plot_roc(df: pd.DataFrame | Mapping[str, pd.DataFrame], ax: Any = None,
             x: str = "false_alarm_prob") -> Any:
    """Plot ROC curve(s) from :func:`roc`: :math:`P_D` against ``x`` (log scale).

    ``df`` is one table or ``label -> table``.  Returns the matplotlib Figure.
    """
    import matplotlib.pyplot as plt

    tables = {"": df} if isinstance(df, pd.DataFrame) else dict(df)
    if ax is None:
        fig, ax = plt.subplots(figsize=(5.5, 4.0))
    else:
        fig = ax.figure
    for label, d in tables.items():
        d = d.sort_values(x)
        # A zero false-alarm estimate cannot be drawn on a log axis; show it at half
        # the resolution of the estimate instead of dropping it.
        xs = d[x].to_numpy(float)
        pos = xs[xs > 0]
        floor = pos.min() / 2 if len(pos) else 1e-6
        ax.plot(np.where(xs > 0, xs, floor), d["pd"], marker="o", label=label or None)
    ax.set_xscale("log")
    ax.set_xlabel({"false_alarm_prob": "false-alarm probability per decision",
                   "far_per_hour": "false alarms per hour"}.get(x, x))
    ax.set_ylabel("detection probability $P_D$")
    ax.set_ylim(-0.02, 1.02)
    ax.grid(True, which="both", alpha=0.3)
    if any(tables):
        ax.legend()
    fig.tight_layout()
    return fig


def plot_evaluation(df: pd.DataFrame, kind: str = "bias") -> Any:
    """Pd, median delay and isolation rate against magnitude, one line per detector."""
    import matplotlib.pyplot as plt

    d = df[df["kind"] == kind]
    fig, axs = plt.subplots(1, 3, figsize=(12, 3.6))
    for name, g in d.groupby("detector", sort=False):
        g = g.sort_values("magnitude")
        far = g["far_per_hour"].iloc[0]
        lab = f"{name} ({far:.3g} FA/h)"
        axs[0].plot(g["magnitude"], g["pd"], marker="o", label=lab)
        axs[1].plot(g["magnitude"], g["delay_s"], marker="o", label=lab)
        axs[2].plot(g["magnitude"], g["isolation_rate"], marker="o", label=lab)
    for ax, yl in zip(axs, ("$P_D$", "median delay [s]", "correct isolation")):
        ax.set_xlabel(f"{kind} magnitude")
        ax.set_ylabel(yl)
        ax.grid(True, alpha=0.3)
    axs[0].legend(fontsize=8)
    fig.tight_layout()
    return fig
