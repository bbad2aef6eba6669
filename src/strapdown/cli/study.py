"""``strapdown study``: the design studies of the navigation computer -- integration and
damping (thesis 2.3, 2.5), bandwidth, quantization, wordlength, methods and requirements
(thesis 3.4).

Each command checks its options, runs its study (:mod:`strapdown.workflows.study`,
:mod:`~strapdown.workflows.study_bandwidth`, :mod:`~strapdown.workflows.study_wordlength`,
:mod:`~strapdown.workflows.study_requirements`, imported when the command runs) and prints
or writes its tables and figure (:mod:`strapdown.workflows.study_output`).
"""
from __future__ import annotations

from pathlib import Path
from typing import Any, Optional

import typer

from ..cli_checks import check_choice, check_number, parse_option
from ..cli_checks import check_choice as _check_choice
from ..cli_checks import check_number as _check_number
from ..cli_checks import not_applicable as _not_applicable
from ..workflows.study_bandwidth import (BANDWIDTH_FREQS, DEFAULT_CYCLES_MS, MAX_POINT_SAMPLES,
                                         MAX_RUNS)
from ..workflows.study_wordlength import WORDLENGTH_DEFAULT_BITS, WORDLENGTH_DEFAULT_CYCLES
from .output import console, emit_json, fail, start_compute


def _numbers(text: str, name: str, positive: bool = False) -> list[float]:
    from ..workflows.study_output import parse_floats
    return parse_floats(text, name, positive=positive, example="1,10,100")


def _positive_numbers(text: str, option: str, example: str = "0.001,0.01") -> list[float]:
    from ..workflows.study_output import parse_floats
    return parse_floats(text, option, positive=True, example=example)


def _say(console, text: str) -> None:
    # markup off: "[arcsec/s]" would otherwise be taken for a rich style tag and dropped
    console.print(text, markup=False, highlight=False, soft_wrap=True)


def study_integration(
    steps: str = typer.Option("0.001,0.002,0.005,0.01,0.02", "--steps",
                              help="Comma-separated attitude update intervals [s]."),
    motion: str = typer.Option("oscillation", "--motion", help="oscillation | coning"),
    kind: str = typer.Option("increments", "--kind",
                             help="Gyro data for Fig. 2.10: increments | rates | analytic"),
    method: str = typer.Option("euler", "--method", help="Integration method for Fig. 2.10."),
    duration: float = typer.Option(10.0, "--duration", help="Integration time [s]."),
    as_json: bool = typer.Option(False, "--json", help="Print the tables as JSON."),
    plot: Optional[Path] = typer.Option(None, "--plot", help="Write the figure to this PNG."),
    out: Optional[Path] = typer.Option(None, "--out", help="Write both tables to this CSV."),
) -> None:
    """Attitude error versus step and method for the four kinematic equations
    (the data of thesis Fig. 2.10 and 2.11)."""
    start_compute()
    import pandas as pd
    from ..workflows.study import run_integration_study, tables_to_records
    from ..workflows.study_output import StudyOutputs, check_output, parse_floats
    try:
        step_list = parse_floats(steps, "--steps", positive=True, example="0.001,0.005,0.01")
        check_number(duration, "--duration", "a run length", low=0, low_open=True, unit="s")
        for h in step_list:
            check_number(h, "--steps", "attitude update intervals", low=duration / 1e7,
                          high=duration, unit="s (the --duration; at most 1e+07 updates)")
        check_choice(motion, "--motion", ("oscillation", "coning"))
        check_choice(kind, "--kind", ("increments", "rates", "analytic"))
        from ..mechanization.integrators import get_method
        parse_option("--method", get_method, method)
        out_path, plot_path = check_output(out, "--out"), check_output(plot, "--plot")
        result, fig = run_integration_study(step_list, motion, kind, method, duration)
        with StudyOutputs() as outputs:
            outputs.table(pd.concat([result["fig_2_10"].assign(figure="2.10"),
                                     result["fig_2_11"].assign(figure="2.11")]), out_path)
            outputs.figure(fig, plot_path)
    except ValueError as exc:
        fail(exc)
    if as_json:
        emit_json(tables_to_records(result))
        return
    console.print(f"Fig. 2.10 — {motion} motion, {kind}, method {method}:")
    console.print(result["fig_2_10"].to_string(index=False))
    console.print("Fig. 2.11 — heading error, quaternion, exact rate:")
    console.print(result["fig_2_11"].to_string(index=False))
    console.print("most to least accurate: " + " > ".join(result["ranking"]))


def study_damping(
    zeta: float = typer.Option(0.3, "--zeta", help="Damping ratio of the damped runs."),
    duration: float = typer.Option(14400.0, "--duration", help="Simulated time [s]."),
    rate: float = typer.Option(5.0, "--rate", help="IMU rate [Hz]."),
    channel: str = typer.Option("east", "--channel", help="east | north"),
    dv0: float = typer.Option(1.0, "--dv0", help="Initial velocity error [m/s]."),
    accel_bias: float = typer.Option(0.0, "--accel-bias", help="Accelerometer bias [m/s^2]."),
    drift: float = typer.Option(0.01, "--drift", help="Gyro drift for the steady-tilt table "
                                "[deg/h]."),
    as_json: bool = typer.Option(False, "--json", help="Print the tables as JSON."),
    plot: Optional[Path] = typer.Option(None, "--plot", help="Write the figure to this PNG."),
    out: Optional[Path] = typer.Option(None, "--out", help="Write the transient to this CSV."),
) -> None:
    """Schuler damping (thesis 2.5): error transient with and without damping
    (feedback and forward link around the first integrator) and the steady
    error from a constant gyro drift versus the gain."""
    start_compute()
    from ..workflows.study import check_damping_options, run_damping_study, tables_to_records
    from ..workflows.study_output import StudyOutputs, check_output
    try:
        check_damping_options(zeta, duration, rate, channel, dv0, accel_bias, drift)
        out_path, plot_path = check_output(out, "--out"), check_output(plot, "--plot")
        result, fig = run_damping_study(zeta, duration, rate, channel, dv0, accel_bias, drift)
        with StudyOutputs() as outputs:
            outputs.table(result["transient"], out_path)
            outputs.figure(fig, plot_path)
    except ValueError as exc:
        fail(exc)
    if as_json:
        rec = tables_to_records({k: v for k, v in result.items() if k != "transient"})
        emit_json(rec)
        return
    console.print(f"peak ratio of successive extrema ({channel} channel, zeta {zeta}):")
    console.print(result["peaks"].to_string(index=False))
    console.print(f"steady tilt from a {drift} deg/h drift versus the damping ratio:")
    console.print(result["steady_tilt"].to_string(index=False))


def study_bandwidth(
    amplitudes: str = typer.Option("60,10", "--amplitudes",
                                   help="Comma-separated cone half-angles [arcmin]."),
    freqs: str = typer.Option(",".join(str(f) for f in BANDWIDTH_FREQS), "--freqs",
                              help="Comma-separated coning frequencies [Hz]."),
    gyro: str = typer.Option("thesis", "--gyro",
                             help="thesis | ideal | brickwall:F | butter:F[:order]"),
    num: Optional[str] = typer.Option(None, "--num", help="Transfer function numerator, "
                                      "highest power of s first (s in rad/s); with --den "
                                      "it replaces --gyro."),
    den: Optional[str] = typer.Option(None, "--den", help="Transfer function "
                                      "denominator, highest power first."),
    rate: float = typer.Option(4000.0, "--rate", help="Gyro sample rate [Hz]."),
    periods: int = typer.Option(10, "--periods", help="Minimum whole coning periods."),
    min_duration: float = typer.Option(1.0, "--min-duration",
                                       help="Minimum simulated time per point [s]."),
    method: str = typer.Option("rk4", "--method", help="Quaternion integration method."),
    samples: int = typer.Option(2, "--samples", help="Gyro samples per attitude update."),
    workers: Optional[int] = typer.Option(None, "--workers",
                                          help="Processes (default: all cores)."),
    as_json: bool = typer.Option(False, "--json", help="Print the tables as JSON."),
    plot: Optional[Path] = typer.Option(None, "--plot", help="Write the figure to this PNG."),
    out: Optional[Path] = typer.Option(None, "--out", help="Write the table to this CSV."),
) -> None:
    """Drift of the modelled inertial frame from the limited gyro bandwidth versus
    coning frequency (thesis Fig. 3.3), with the analytic law and the undetected-cone
    bound."""
    start_compute()
    from ..analysis.bandwidth import make_gyro
    from ..analysis.sweep import SweepCaseError
    from ..cli_checks import parse_option as _parse_option
    from ..errors import OptionError
    from ..mechanization.integrators import get_method
    from ..workflows.study_bandwidth import check_sweep, run_bandwidth_study, tables_to_records
    from ..workflows.study_output import StudyOutputs, check_number, check_output
    try:
        g: Any = gyro
        _parse_option("--gyro", make_gyro, gyro)
        _parse_option("--method", get_method, method)
        check_number(rate, "--rate", positive=True)
        check_number(min_duration, "--min-duration", positive=True)
        if periods < 1:
            raise OptionError(f"expected an integer >= 1; got {periods}", "--periods")
        if samples < 1:
            raise OptionError(f"expected an integer >= 1; got {samples}", "--samples")
        if workers is not None and workers < 1:
            raise OptionError(f"expected an integer >= 1; got {workers}", "--workers")
        out_path, plot_path = check_output(out, "--out"), check_output(plot, "--plot")
        if (num is None) != (den is None):
            raise OptionError("--num and --den must be given together", "--num")
        if num is not None:
            g = (tuple(_numbers(num, "--num")), tuple(_numbers(den, "--den")))
        amps, fr = _numbers(amplitudes, "--amplitudes", True), _numbers(freqs, "--freqs", True)
        check_sweep(amps, fr, rate, periods, min_duration)
        result, fig = run_bandwidth_study(amps, fr, g, rate, periods,
                                          min_duration, method, samples, workers,
                                          progress=not as_json)
        with StudyOutputs() as outputs:
            outputs.table(result["fig_3_3"], out_path)
            outputs.figure(fig, plot_path)
    except (ValueError, SweepCaseError) as exc:   # a failed case: one line, no traceback
        fail(exc)
    if as_json:
        emit_json(tables_to_records(result))
        return
    console.print(f"gyro: {result['gyro'].get('label', '')}", markup=False)
    console.print(f"resolution: {result['resolution']}", markup=False)
    cols = ["amplitude_arcmin", "freq", "gain", "phase_deg", "drift", "law", "exact",
            "undetected", "residual"]
    console.print("Fig. 3.3 — drift [arcsec/s] (+ = lag):", markup=False)
    console.print(result["fig_3_3"][cols].to_string(index=False), 
                  markup=False, soft_wrap=True)
    console.print("thesis values beside ours [arcsec/s]:", markup=False)
    console.print(result["thesis"].to_string(index=False), 
                  markup=False, soft_wrap=True)
    console.print(result["note"], markup=False)
    console.print(f"runtime {result['runtime_s']:.1f} s", markup=False)

def study_quantization(
    lsbs: str = typer.Option("0,0.01,0.1,1,5", "--lsbs",
                             help="Comma-separated gyro output quanta [arcsec]."),
    cycles: str = typer.Option(",".join(f"{c:g}" for c in DEFAULT_CYCLES_MS), "--cycles",
                               help="Comma-separated cycle lengths [ms]."),
    amplitude: float = typer.Option(1.0, "--amplitude", help="Cone half-angle [deg]."),
    freq: float = typer.Option(1.0, "--freq", help="Coning frequency [Hz]."),
    periods: int = typer.Option(20, "--periods", help="Whole coning periods per run."),
    runs: int = typer.Option(4, "--runs", help="Monte Carlo runs (random initial "
                             "residual) per point with residual carry."),
    seed: int = typer.Option(0, "--seed", help="Root seed of the Monte Carlo runs."),
    carry: str = typer.Option("both", "--carry", help="both | yes | no: quantizer with "
                              "residual carry, without, or both."),
    method: str = typer.Option("kutta3", "--method", help="Quaternion integration method."),
    samples: int = typer.Option(1, "--samples", help="Gyro readings per cycle."),
    workers: Optional[int] = typer.Option(None, "--workers",
                                          help="Processes (default: all cores)."),
    as_json: bool = typer.Option(False, "--json", help="Print the tables as JSON."),
    plot: Optional[Path] = typer.Option(None, "--plot", help="Write the figure to this PNG."),
    out: Optional[Path] = typer.Option(None, "--out", help="Write the summary to this CSV."),
) -> None:
    """Drift of the modelled inertial frame from level quantization of the gyro
    output versus cycle length for several LSBs (thesis Fig. 3.4)."""
    start_compute()
    from ..analysis.sweep import SweepCaseError
    from ..cli_checks import check_number as _check_number
    from ..cli_checks import parse_option as _parse_option
    from ..errors import OptionError
    from ..mechanization.integrators import get_method
    from ..workflows.study_bandwidth import run_quantization_study, tables_to_records
    from ..workflows.study_output import StudyOutputs, check_number, check_output, parse_floats
    try:
        _parse_option("--method", get_method, method)
        _check_number(seed, "--seed", "a seed", low=0)
        kinds = {"both": (False, True), "yes": (True,), "no": (False,)}.get(carry)
        if kinds is None:
            raise OptionError(f"expected both, yes or no; got {carry!r}", "--carry")
        check_number(amplitude, "--amplitude", positive=True, upper=90.0)
        check_number(freq, "--freq", positive=True)
        for name, value in (("--periods", periods), ("--runs", runs),
                            ("--samples", samples)):
            if value < 1:
                raise OptionError(f"expected an integer >= 1; got {value}", name)
        if runs > MAX_RUNS:              # each run is a whole simulation per point
            raise OptionError(f"expected an integer in 1..{MAX_RUNS}; got {runs}", "--runs")
        if workers is not None and workers < 1:
            raise OptionError(f"expected an integer >= 1; got {workers}", "--workers")
        out_path, plot_path = check_output(out, "--out"), check_output(plot, "--plot")
        cyc = _numbers(cycles, "--cycles", True)
        # below the Nyquist frequency of the longest cycle; a run of --periods periods
        # at the shortest cycle within MAX_POINT_SAMPLES readings
        _check_number(freq, "--freq", "a coning frequency",
                      low=periods * samples * 1e3 / (MAX_POINT_SAMPLES * min(cyc)),
                      high=500.0 / max(cyc), high_open=True,
                      unit=f"Hz (the Nyquist frequency of the longest --cycles "
                           f"{max(cyc):g} ms; at most {MAX_POINT_SAMPLES:.0e} readings "
                           "per run)")
        result, fig = run_quantization_study(parse_floats(lsbs, "--lsbs", nonneg=True,
                                                          example="0,0.1,1"),
                                             cyc, amplitude, freq,
                                             periods, runs, seed, kinds, method, samples,
                                             workers, progress=not as_json)
        with StudyOutputs() as outputs:
            outputs.table(result["fig_3_4"], out_path)
            outputs.figure(fig, plot_path)
    except (ValueError, SweepCaseError) as exc:   # a failed case: one line, no traceback
        fail(exc)
    if as_json:
        emit_json(tables_to_records({k: v for k, v in result.items() if k != "runs"}))
        return
    console.print(f"resolution: {result['resolution']}", markup=False)
    cols = ["carry", "lsb_arcsec", "cycle_ms", "drift_mean", "drift_min", "drift_max",
            "quantization_drift_mean", "residual", "increment_arcsec", "runs"]
    console.print("Fig. 3.4 — drift [arcsec/s]:", markup=False)
    console.print(result["fig_3_4"][cols].to_string(index=False), 
                  markup=False, soft_wrap=True)
    console.print(f"runtime {result['runtime_s']:.1f} s", markup=False)


def study_wordlength(
    cycles: str = typer.Option(",".join(f"{c:g}" for c in WORDLENGTH_DEFAULT_CYCLES),
                               "--cycles", help="Comma-separated cycle lengths [s]."),
    bits: str = typer.Option(",".join(str(b) for b in WORDLENGTH_DEFAULT_BITS), "--bits",
                             help="Comma-separated word lengths N (mantissa or word bits)."),
    arithmetic: str = typer.Option("float", "--arithmetic", help="float | fixed"),
    half_angle: float = typer.Option(1.0, "--half-angle", help="Cone half-angle [deg]."),
    freqs: str = typer.Option("2,5,10", "--freqs", help="Coning frequencies [Hz]."),
    duration: float = typer.Option(4.0, "--duration", help="Run length [s]."),
    n_inner: int = typer.Option(10, "--n-inner",
                                help="Rotation-vector steps per quaternion step."),
    frac_bits: Optional[int] = typer.Option(None, "--frac-bits",
                                            help="Fixed point: fraction bits (N-2)."),
    required: float = typer.Option(0.01, "--required",
                                   help="Required drift for the optimum [arcsec/s]."),
    as_json: bool = typer.Option(False, "--json", help="Print the tables as JSON."),
    plot: Optional[Path] = typer.Option(None, "--plot", help="Write the figure to PNG."),
    out: Optional[Path] = typer.Option(None, "--out", help="Write the drift table (CSV)."),
) -> None:
    """Drift of the modelled inertial frame vs cycle length and processor word length,
    quaternion (3rd order) and rotation-vector (Savage) algorithms (thesis Fig. 3.5)."""
    start_compute()
    from ..analysis.sweep import SweepCaseError
    from ..errors import OptionError
    from ..workflows.study_bandwidth import tables_to_records
    from ..workflows.study_output import StudyOutputs, check_number, check_output, parse_ints
    from ..workflows.study_wordlength import MAX_RUN_CYCLES, run_wordlength_study
    try:
        cyc = _positive_numbers(cycles, "--cycles")
        word = parse_ints(bits, "--bits", example="16,24,32")
        fr = _positive_numbers(freqs, "--freqs", "2,5,10")
        check_number(half_angle, "--half-angle", positive=True, upper=90.0)
        check_number(duration, "--duration", positive=True)
        check_number(required, "--required", positive=True)
        for c in cyc:
            _check_number(c, "--cycles", "cycle lengths", low=0, high=duration,
                              low_open=True, unit="s (the --duration)")
        for f in fr:
            _check_number(f, "--freqs", "coning frequencies", low=0,
                              high=0.5 / max(cyc), low_open=True, high_open=True,
                              unit=f"Hz (the Nyquist frequency of the longest --cycles "
                                   f"{max(cyc):g} s)")
        _check_number(duration, "--duration", "a run length", low=0, low_open=True,
                          high=MAX_RUN_CYCLES * min(cyc),
                          unit=f"s (at most {MAX_RUN_CYCLES:.0e} cycles of the shortest "
                               "--cycles)")
        if n_inner < 1:
            raise OptionError(f"expected an integer >= 1; got {n_inner}", "--n-inner")
        if arithmetic not in ("float", "fixed"):
            raise OptionError(f"expected float or fixed; got {arithmetic!r}",
                              "--arithmetic")
        lo_bits, hi_bits = (2, 53) if arithmetic == "float" else (4, 63)
        for b in word:
            _check_number(b, "--bits", f"{arithmetic} word lengths", low=lo_bits,
                              high=hi_bits, unit="bits")
        if frac_bits is not None:
            if arithmetic != "fixed":
                _not_applicable("--frac-bits", f"to --arithmetic {arithmetic} (it is "
                                    "the fraction of a fixed-point word)")
            _check_number(frac_bits, "--frac-bits", "fraction bits", low=1,
                              high=min(word) - 1, unit="(below the shortest --bits)")
        out_path, plot_path = check_output(out, "--out"), check_output(plot, "--plot")
        result, fig = run_wordlength_study(
            cyc, word, arithmetic, half_angle, fr, duration=duration, n_inner=n_inner,
            frac_bits=frac_bits, required=required, workers=None,
            progress=not as_json)
        with StudyOutputs() as outputs:
            outputs.table(result["drift"], out_path)
            outputs.figure(fig, plot_path)
    except (ValueError, SweepCaseError) as exc:   # a failed case: one line, no traceback
        fail(exc)
    if as_json:
        emit_json(tables_to_records(result))
        return
    con = console
    _say(con, "minimum total drift over the cycle length [arcsec/s]:")
    _say(con, result["minima"].to_string(index=False))
    _say(con, f"optimal (cycle, word length) for drift <= {required} arcsec/s:")
    _say(con, result["optimum"].to_string(index=False))
    _say(con, f"summary: {result['summary']}")
    _say(con, f"resolution: {result['resolution']}")

def study_methods(
    steps: str = typer.Option("0.002,0.005,0.01,0.02,0.05", "--steps",
                              help="Comma-separated update intervals [s]."),
    motion: str = typer.Option("oscillation", "--motion", help="oscillation | coning"),
    duration: float = typer.Option(10.0, "--duration", help="Integration time [s]."),
    kind: str = typer.Option("analytic", "--kind", help="analytic | rates | increments"),
    ref_step: float = typer.Option(0.01, "--ref-step",
                                   help="Step of the trade-off panels [s]."),
    time_updates: int = typer.Option(20000, "--time-updates",
                                     help="Updates per timing run (0: no timing)."),
    as_json: bool = typer.Option(False, "--json", help="Print the tables as JSON."),
    plot: Optional[Path] = typer.Option(None, "--plot", help="Write the figure to PNG."),
    out: Optional[Path] = typer.Option(None, "--out", help="Write the trade-off (CSV)."),
) -> None:
    """Error vs step for every kinematic equation and method, beside the computing cost
    per update (flops and measured time): the method trade-off (Fig. 2.10, 2.11)."""
    start_compute()
    from ..errors import OptionError
    from ..workflows.study_bandwidth import tables_to_records
    from ..workflows.study_output import StudyOutputs, check_number, check_output
    from ..workflows.study_wordlength import run_methods_study
    try:
        st = _positive_numbers(steps, "--steps", "0.002,0.01,0.05")
        check_number(duration, "--duration", positive=True)
        check_number(ref_step, "--ref-step", positive=True)
        for option, h in [("--steps", h) for h in st] + [("--ref-step", ref_step)]:
            _check_number(h, option, "update intervals", low=duration / 1e7, high=duration,
                          unit="s (the --duration; at most 1e+07 updates)")
        _check_choice(motion, "--motion", ("oscillation", "coning"))
        _check_choice(kind, "--kind", ("analytic", "rates", "increments"))
        if not 0 <= time_updates <= 10_000_000:
            raise OptionError(f"expected an integer in 0..10000000; got {time_updates}",
                              "--time-updates")
        out_path, plot_path = check_output(out, "--out"), check_output(plot, "--plot")
        result, fig = run_methods_study(st, motion, duration, kind, ref_step,
                                        time_updates)
        with StudyOutputs() as outputs:
            outputs.table(result["tradeoff"], out_path)
            outputs.figure(fig, plot_path)
    except ValueError as exc:
        fail(exc)
    if as_json:
        emit_json(tables_to_records(result))
        return
    _say(console, f"error at h = {result['ref_step']} s and cost per update:")
    _say(console, result["tradeoff"].to_string(index=False))
    _say(console, f"resolution: {result['resolution']}")


def study_requirements(
    drift: float = typer.Option(0.1, "--drift", help="Total drift criterion, 3σ [arcsec/s]."),
    accel: float = typer.Option(3e-5, "--accel", help="Accel-equivalent criterion, 3σ [g]."),
    averaging_time: float = typer.Option(60.0, "--averaging-time",
                                         help="Time of the mean drift rate [s]."),
    allocation: str = typer.Option("hybrid", "--allocation", help="hybrid | rss"),
    quantization_model: str = typer.Option("commensurate", "--quantization-model",
                                           help="commensurate | random"),
    rate_max: float = typer.Option(400.0, "--rate-max", help="Angular rate range [deg/s]."),
    accel_max: float = typer.Option(100.0, "--accel-max", help="Acceleration range [g]."),
    f_hi: float = typer.Option(200.0, "--f-max", help="Top of the motion spectrum [Hz]."),
    theta_max: float = typer.Option(1.0, "--theta-max", help="Largest coning angle [deg]."),
    gyro_shape: str = typer.Option("thesis", "--gyro-shape", help="thesis | butterworth"),
    min_cycle: float = typer.Option(1e-3, "--min-cycle",
                                    help="Shortest computer cycle [s]."),
    no_verify: bool = typer.Option(False, "--no-verify", help="Skip the simulation."),
    as_json: bool = typer.Option(False, "--json", help="Print the tables as JSON."),
    plot: Optional[Path] = typer.Option(None, "--plot", help="Write the figure to this PNG."),
    out: Optional[Path] = typer.Option(None, "--out", help="Write the tables to this CSV."),
) -> None:
    """Permissible sensor and computer parameters for an accuracy criterion, with
    margins, verified by simulation (thesis sec. 3.4)."""
    start_compute()
    import pandas as pd
    from rich.console import Console

    from ..analysis.requirements import Criterion, MotionClass
    from ..errors import OptionError
    from ..workflows.study_bandwidth import tables_to_records
    from ..workflows.study_output import StudyOutputs, check_number, check_output
    from ..workflows.study_requirements import run_requirements_study
    try:
        for name, value in (("--drift", drift), ("--accel", accel),
                            ("--averaging-time", averaging_time),
                            ("--rate-max", rate_max), ("--accel-max", accel_max),
                            ("--f-max", f_hi), ("--theta-max", theta_max),
                            ("--min-cycle", min_cycle)):
            check_number(value, name, positive=True)
        check_number(theta_max, "--theta-max", upper=90.0)
        check_number(min_cycle, "--min-cycle", upper=averaging_time)
        for name, value, choices in (("--allocation", allocation, ("hybrid", "rss")),
                                     ("--quantization-model", quantization_model,
                                      ("commensurate", "random")),
                                     ("--gyro-shape", gyro_shape,
                                      ("thesis", "butterworth"))):
            if value not in choices:
                raise OptionError(f"expected {' or '.join(choices)}; got {value!r}", name)
        out_path, plot_path = check_output(out, "--out"), check_output(plot, "--plot")
        crit = Criterion(drift, accel, averaging_time, allocation, quantization_model)
        mot = MotionClass(rate_max_deg_s=rate_max, accel_max_g=accel_max, f_hi=f_hi,
                          theta_max_deg=theta_max, gyro_shape=gyro_shape,
                          min_cycle=min_cycle)
        result, fig = run_requirements_study(crit, mot, verify=not no_verify)
        frames = [result["requirements"].assign(table="requirements"),
                  result["cycle_by_order"].assign(table="cycle_by_order")]
        if "verification" in result:
            frames.append(result["verification"].assign(table="verification"))
        with StudyOutputs() as outputs:
            outputs.table(pd.concat(frames), out_path)
            outputs.figure(fig, plot_path)
    except ValueError as exc:
        fail(exc)
    if as_json:
        emit_json(tables_to_records(result))
        return
    con = Console()
    con.print(result["requirements"].to_string(index=False), markup=False)
    con.print(result["cycle_by_order"].to_string(index=False), markup=False)
    if "verification" in result:
        con.print(result["verification"].to_string(index=False), markup=False)
    con.print(f"total drift {result['total_drift_arcsec_s']:.4g} arcsec/s, accel "
              f"{result['total_accel_g']:.3g} g, feasible {result['feasible']}, "
              f"verified {result.get('verified')}", markup=False)


def register(study_app: typer.Typer) -> None:
    """Add the study commands to the ``study`` typer app ``study_app``."""
    for name, command in (("integration", study_integration), ("damping", study_damping),
                          ("bandwidth", study_bandwidth), ("quantization", study_quantization),
                          ("wordlength", study_wordlength), ("methods", study_methods),
                          ("requirements", study_requirements)):
        study_app.command(name)(command)
