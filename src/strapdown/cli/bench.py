"""``strapdown bench``: throughput and peak memory of the navigator, the IMU synthesis, the
IMU error model and the INS/GNSS filters (:mod:`strapdown.workflows.bench`)."""
from __future__ import annotations

import typer

from ..cli_checks import check_choice, check_number, plain
from .output import console, emit_json, fail, start_compute


def _print_filter_table(res: dict) -> None:
    """The ``bench --what filters`` table: M samples/s per filter, states and GNSS rate."""
    from rich.table import Table
    table = Table(title=f"INS/GNSS filters, IMU {res['imu_rate']:g} Hz, covariance every "
                        f"{res['dt_cov']:g} s, {res['duration']:g} s of data: M samples/s "
                        f"(CPU, median of {res['repeats']}) by states and GNSS rate")
    keys = sorted({(r["states"], r["gnss_hz"]) for r in res["rows"]})
    table.add_column("filter")
    for ns, fg in keys:
        table.add_column(f"{ns} st {fg:g} Hz", justify="right")
    for name in dict.fromkeys(r["filter"] for r in res["rows"]):
        cells = [next(x for x in res["rows"] if x["filter"] == name
                      and (x["states"], x["gnss_hz"]) == key)["samples_per_s"] / 1e6
                 for key in keys]
        table.add_row(name, *[f"{c:.3f}" for c in cells])
    ratios = [r["ratio_vs_pyins"] for r in res["rows"] if "ratio_vs_pyins" in r]
    if ratios:
        pyins = {(r["states"], r["gnss_hz"]): r["pyins_samples_per_s"] for r in res["rows"]
                 if "pyins_samples_per_s" in r}
        table.add_row("pyins", *[f"{pyins[k] / 1e6:.5f}" if k in pyins else "-"
                                          for k in keys])
    console.print(table)
    if ratios:
        console.print(f"ours / pyins run_feedback_filter on the same data: "
                      f"{min(ratios):,.0f}x to {max(ratios):,.0f}x")


def bench(
    samples: int = typer.Option(2_000_000, "--samples", help="Number of IMU samples."),
    coning_samples: int = typer.Option(2, "--coning-samples", help="Samples per attitude update."),
    repeats: int = typer.Option(3, "--repeats", help="Runs of each; the median is reported."),
    what: str = typer.Option("navigator,synthesis,errors,integration15,integration21", "--what",
                             help="Comma-separated: navigator, synthesis, errors, "
                                  "integration15, integration21, filters (every filter x "
                                  "15/21 states x 1/10 Hz GNSS)."),
    no_pyins: bool = typer.Option(False, "--no-pyins", help="Skip the pyins comparison."),
    as_json: bool = typer.Option(False, "--json", help="Print the results as JSON."),
) -> None:
    """Throughput (samples/s, warm kernels, median of the repeats) and peak memory of the
    navigator (and pyins on the same data), of the exact IMU synthesis, of the IMU error
    model and of the INS/GNSS filters; the machine load is printed beside the figures."""
    start_compute()
    from ..workflows.bench import BENCHMARKS, run_bench
    try:
        check_number(samples, "--samples", "a number of IMU samples", low=100)
        check_number(coning_samples, "--coning-samples", "samples per attitude update",
                      low=1, high=6)
        check_number(repeats, "--repeats", "a number of repeats", low=1)
        kinds = tuple(w.strip() for w in what.split(",") if w.strip())
        if not kinds:
            from ..errors import OptionError
            raise OptionError(f"expected a comma-separated list of {', '.join(BENCHMARKS)}, "
                              f"got {plain(what)}", "--what")
        for w in kinds:
            check_choice(w, "--what", BENCHMARKS)
        result = run_bench(samples, coning_samples, with_pyins=not no_pyins, repeats=repeats,
                           what=kinds)
    except ValueError as exc:
        fail(exc)
    if as_json:
        emit_json(result)
        return
    from os import cpu_count
    console.print(f"machine load (1 min): {result['load']:.2f} on {cpu_count()} cores")
    labels = {"synthesis": "IMU synthesis", "errors": "IMU errors (STIM300)",
              "integration15": "INS/GNSS 15 states, cov 10 Hz, IMU 1 kHz",
              "integration21": "INS/GNSS 21 states, cov every sample, IMU 200 Hz"}
    for name, label in labels.items():
        if name in result:
            r = result[name]
            console.print(f"{label}: {r['samples_per_s'] / 1e6:.2f} M samples/s, "
                          f"peak {r['peak_bytes_per_sample']:.0f} bytes/sample")
    if "filters" in result:
        _print_filter_table(result["filters"])
    if "navigator" not in result:
        return
    ours = result["navigator"]
    console.print(f"navigator ({ours['config']}): {ours['samples_per_s'] / 1e6:.2f} M samples/s, "
                  f"peak {ours['peak_bytes_per_sample']:.0f} bytes/sample")
    if result["pyins"]:
        p = result["pyins"]
        console.print(f"pyins {p['version']}: {p['api']['samples_per_s'] / 1e6:.2f} M samples/s "
                      f"(API), {p['kernel']['samples_per_s'] / 1e6:.2f} M samples/s (kernel); "
                      f"ratio {result['ratio_vs_pyins_api']:.1f}x / "
                      f"{result['ratio_vs_pyins_kernel']:.1f}x (medians of {repeats})")
    elif no_pyins:
        console.print("pyins comparison skipped (--no-pyins)")
    else:
        console.print("pyins not installed (pip install python-ins): no comparison")


def register(app: typer.Typer) -> None:
    """Add ``bench`` to the root app."""
    app.command()(bench)
