"""The studies behind ``strapdown study bandwidth`` and ``study quantization`` (thesis sec.
3.4, Fig. 3.3, 3.4).

:func:`run_bandwidth_study` and :func:`run_quantization_study` return ``(result,
figure)``; :func:`check_sweep` judges the bandwidth options the sweep can run. The
commands are defined in :mod:`strapdown.cli.study`.
"""
from __future__ import annotations

import math
import time
from typing import TYPE_CHECKING, Any, Sequence

# pandas and the analysis modules (numba kernels, matplotlib) are imported inside the functions, so
# that the command line imports this module's defaults at start-up for free
if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["run_bandwidth_study", "run_quantization_study", "tables_to_records", "check_sweep",
           "BANDWIDTH_FREQS", "DEFAULT_CYCLES_MS", "MAX_POINT_SAMPLES", "MAX_RUNS"]

#: Default coning frequencies of the bandwidth study [Hz].
BANDWIDTH_FREQS = (1, 2, 3, 5, 7, 10, 15, 20, 25, 30, 35, 40, 45, 50, 60, 70, 80, 100, 120, 150,
                   200)
#: Default cycle lengths of the quantization study [ms]
#: (= :data:`strapdown.analysis.quantization.DEFAULT_CYCLES_MS`).
DEFAULT_CYCLES_MS = (0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 7.5, 10.0, 15.0, 20.0)


def tables_to_records(result: dict[str, Any]) -> dict[str, Any]:
    """JSON-ready copy of a study result (DataFrames become lists of records)."""
    import pandas as pd
    return {k: (v.to_dict(orient="records") if isinstance(v, pd.DataFrame) else v)
            for k, v in result.items()}


def _gyro_description(g: Any) -> dict[str, Any]:
    return g.describe() if hasattr(g, "describe") else {"label": repr(g)}


def run_bandwidth_study(amplitudes_arcmin: Sequence[float] = (60.0, 10.0),
                        freqs: Sequence[float] = BANDWIDTH_FREQS, gyro: Any = "thesis",
                        rate: float = 4000.0, periods: int = 10, min_duration: float = 1.0,
                        method: str = "rk4", samples_per_update: int = 2,
                        workers: int | None = None, progress: bool = True
                        ) -> tuple[dict[str, Any], "Figure"]:
    """Thesis Fig. 3.3: drift of the modelled inertial frame versus coning frequency.

    Parameters
    ----------
    amplitudes_arcmin
        Cone half-angles [arcmin] (the thesis: 1° = 60′ and 10′).
    freqs
        Coning frequencies [Hz].
    gyro
        Gyro link: ``'thesis'`` (RVG-like oscillatory × correcting link, 40 Hz at 0.707,
        peak 1.3), ``'ideal'``, ``'brickwall:F'``, ``'butter:F[:order]'``, a pair
        ``(num, den)`` or a :class:`~strapdown.imu.model.TransferFunction`
        (:func:`strapdown.analysis.bandwidth.make_gyro`).
    rate
        Nominal gyro sample rate [Hz] (adjusted per frequency to a whole number of
        updates per period).
    periods, min_duration
        Each point spans ``max(periods, min_duration · f)`` whole coning periods.
    method, samples_per_update
        Quaternion integration method and gyro samples per update.

    Returns
    -------
    result, figure
        ``result``: ``fig_3_3`` (tidy table: amplitude, frequency, |H|, phase, simulated
        drift, analytic law ``Ω(1-cosθ)(1-A²)``, exact linear-gyro law, undetected-cone
        bound ``Ω(1-cosθ)``, algorithm residual with an ideal gyro; arcsec/s),
        ``thesis`` (the thesis's quoted values beside ours, with the gain ``A`` that
        the thesis value would imply under the analytic law), ``gyro``, ``resolution``,
        ``runtime_s``.
    """
    from ..analysis.bandwidth import (ARCMIN, THESIS_FIG_3_3, bandwidth_drift,
                                      bandwidth_drift_case, gyro_gain, make_gyro,
                                      plot_bandwidth, undetected_cone_drift)
    import pandas as pd
    t0 = time.perf_counter()
    g = make_gyro(gyro)
    df = bandwidth_drift(amplitudes_arcmin, freqs, g, rate=rate, periods=periods,
                         min_duration=min_duration, method=method,
                         samples_per_update=samples_per_update, workers=workers,
                         progress=progress)
    rows = []
    for th, f, d_thesis in THESIS_FIG_3_3:
        ours = bandwidth_drift_case(th, f, g, rate=rate, periods=periods,
                                    min_duration=min_duration, method=method,
                                    samples_per_update=samples_per_update)
        und = float(undetected_cone_drift(th, f)) / (math.pi / 180 / 3600)
        # under the analytic law drift = U (1 - A²): the A the thesis's value implies
        a_implied = math.sqrt(max(0.0, 1.0 - d_thesis / und))
        rows.append({"amplitude_arcmin": th / ARCMIN, "freq": f, "thesis_drift": d_thesis,
                     "drift": ours["drift"], "law": ours["law"], "exact": ours["exact"],
                     "undetected": und, "gain": ours["gain"],
                     "gain_implied_by_thesis": a_implied})
    thesis = pd.DataFrame(rows)
    h40, _ = gyro_gain(g, 40.0)
    note = ("The thesis's RVG transfer function is known only by two numbers (0.707 at "
            "40 Hz, peak 1.3); ours is the oscillatory x lead link fitted to them "
            "(TransferFunction.thesis_gyro). For any linear link the drift at the coning "
            "frequency depends only on |H|: at 10'/40 Hz |H| = 0.707 gives "
            "Ω(1-cosθ)(1-A²) ≈ 110 arcsec/s, half the undetected-cone 219 arcsec/s; the "
            "thesis's 10.8 arcsec/s corresponds to |H(40 Hz)| ≈ "
            f"{thesis['gain_implied_by_thesis'].iloc[1]:.3f}, i.e. a gyro that passes 40 Hz "
            "almost unattenuated, inconsistent with 0.707 at 40 Hz under this law. At 1°/1 Hz "
            "our link's resonant rise (|H| = "
            f"{thesis['gain'].iloc[0]:.5f} > 1) gives a negative (leading) drift of "
            f"{abs(thesis['drift'].iloc[0]):.3g} arcsec/s; the thesis's 0.006 arcsec/s needs "
            f"||H(1 Hz)| - 1| ≈ {abs(1 - thesis['gain_implied_by_thesis'].iloc[0]):.1e}, a "
            "flatter low-frequency response than any second-order link with a 1.3 peak near "
            "20 Hz.")
    resolution = {"amplitudes_arcmin": [float(a) for a in amplitudes_arcmin],
                  "freqs_hz": [float(f) for f in freqs], "points": int(len(df)),
                  "gyro_rate_hz": float(rate), "periods": int(periods),
                  "min_duration_s": float(min_duration), "representation": "quaternion",
                  "method": method, "samples_per_update": int(samples_per_update),
                  "gyro_data": "exact steady-state filtered increments (closed form)"}
    fig = plot_bandwidth(df)
    result = {"gyro": _gyro_description(g), "gain_40hz": abs(h40), "resolution": resolution,
              "fig_3_3": df, "thesis": thesis, "note": note,
              "runtime_s": time.perf_counter() - t0}
    return result, fig


def run_quantization_study(lsbs_arcsec: Sequence[float] = (0.0, 0.01, 0.1, 1.0, 5.0),
                           cycles_ms: Sequence[float] = DEFAULT_CYCLES_MS,
                           amplitude_deg: float = 1.0, freq: float = 1.0, periods: int = 20,
                           runs: int = 4, seed: int = 0, carry: Sequence[bool] = (False, True),
                           method: str = "kutta3", samples_per_update: int = 1,
                           workers: int | None = None, progress: bool = True
                           ) -> tuple[dict[str, Any], "Figure"]:
    """Thesis Fig. 3.4: drift from level quantization versus cycle length.

    Quaternion attitude by the 3rd-order method (``kutta3``) from the gyro increments
    read once per cycle, coning 1°/1 Hz, for each LSB, with a quantizer that rounds
    each reading and loses the remainder (``carry=False``, the behaviour the thesis
    describes: the drift is largest when the LSB is comparable with the increment per
    cycle and falls as the cycle lengthens) and with residual carry (``carry=True``, a
    real integrating gyro; Monte Carlo over the initial residual, ``runs`` seeds).

    Returns
    -------
    result, figure
        ``result``: ``fig_3_4`` (summary per carry/LSB/cycle), ``runs`` (every run),
        ``resolution``, ``runtime_s``.
    """
    from ..analysis.quantization import plot_quantization, quantization_drift
    t0 = time.perf_counter()
    runs_df, summary = quantization_drift(lsbs_arcsec, cycles_ms, amplitude_deg, freq,
                                          periods, runs, seed, carry, method=method,
                                          samples_per_update=samples_per_update,
                                          workers=workers, progress=progress)
    resolution = {"lsbs_arcsec": [float(x) for x in lsbs_arcsec],
                  "cycles_ms": [float(c) for c in cycles_ms],
                  "coning": {"amplitude_deg": amplitude_deg, "freq_hz": freq},
                  "periods": int(periods), "runs_with_carry": int(runs), "seed": seed,
                  "points": int(len(runs_df)), "representation": "quaternion",
                  "method": method, "samples_per_update": int(samples_per_update)}
    fig = plot_quantization(summary)
    result = {"resolution": resolution, "fig_3_4": summary, "runs": runs_df,
              "runtime_s": time.perf_counter() - t0}
    return result, fig


#: Most gyro samples one point of a study may simulate (about 0.7 GB of float64 arrays).
MAX_POINT_SAMPLES = 10_000_000
#: Most Monte Carlo runs per point of the quantization study (each is one simulation).
MAX_RUNS = 10_000


def check_sweep(amplitudes: Sequence[float], freqs: Sequence[float], rate: float,
                 periods: int, min_duration: float) -> None:
    """Bandwidth options the sweep can run: cone half-angles below 90 deg, coning
    frequencies below the Nyquist frequency ``rate / 2``, and each point (``max(periods /
    f, min_duration)`` seconds at ``rate``) within :data:`MAX_POINT_SAMPLES` samples."""
    from ..cli_checks import check_number as _check_number
    from ..errors import OptionError
    for a in amplitudes:
        _check_number(a, "--amplitudes", "cone half-angles", low=0, high=5400, low_open=True,
                      high_open=True, unit="arcmin")
    for f in freqs:
        _check_number(f, "--freqs", "coning frequencies", low=0, high=rate / 2, low_open=True,
                      high_open=True, unit=f"Hz (below half the --rate {rate:g} Hz)")
    fewest = max(periods, math.floor(min_duration * min(freqs) + 1e-9))
    if fewest < 2:                       # the drift is a slope over whole coning periods
        raise OptionError(f"expected an integer >= 2, or a --min-duration of at least two "
                          f"periods of the lowest --freqs {min(freqs):g} Hz; got {periods}",
                          "--periods")
    longest = max(periods / min(freqs), min_duration)
    _check_number(rate, "--rate", "a gyro rate", low=0, low_open=True,
                  high=MAX_POINT_SAMPLES / longest,
                  unit=f"Hz (at most {MAX_POINT_SAMPLES:.0e} samples over the longest point, "
                       f"{longest:g} s)")
