"""``strapdown allan``: Allan deviation of a static IMU log with fitted noise terms and the
filter noise mapped from them (:mod:`strapdown.analysis.allan`)."""
from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from ..cli_checks import check_axes, check_number
from ..errors import InputError
from ..progress import JobProgress
from .options import IMU_AXES_OPTION
from .output import console, emit_json, fail, start_compute


def allan(
    file: Path = typer.Argument(..., help="IMU CSV (rates or increments)."),
    rate: Optional[float] = typer.Option(None, "--rate", help="Sample rate [Hz] (default: from t)."),
    plot: Optional[Path] = typer.Option(None, "--plot", help="Write the log-log plot to this PNG."),
    imu_axes: Optional[str] = IMU_AXES_OPTION,
    emit_config: Optional[Path] = typer.Option(
        None, "--emit-config", help="Write the filter noise mapped from the fit (an "
        "[integration] table in catalogue units, for navigate --config) to this TOML file."),
    report: Optional[Path] = typer.Option(
        None, "--report", help="Write an interactive HTML report to DIR/index.html (needs "
        "plotly: strapdown[report])."),
    as_json: bool = typer.Option(False, "--json", help="Print the results as JSON."),
) -> None:
    """Overlapping Allan deviation of a static IMU log with fitted noise terms
    (ARW/VRW, bias instability, rate random walk, rate ramp, quantization);
    optionally the INS/GNSS filter noise mapped from them (--emit-config)."""
    start_compute()
    from ..analysis.allan import allan_from_file, write_noise_config
    from ..io.atomic import PLOT_SUFFIXES, check_output_path
    try:
        check_output_path(plot, "--plot", suffixes=PLOT_SUFFIXES, inputs=[file],
                          what="plot file")
        check_output_path(emit_config, "--emit-config", suffixes=(".toml",),
                          inputs=[file, plot], what="TOML file")
        check_axes(imu_axes)
        check_number(rate, "--rate", "a sample rate", low=1e-3, high=1e6, unit="Hz")
        with JobProgress("Allan variance"):
            result = allan_from_file(file, rate=rate, plot=plot, imu_axes=imu_axes)
        if emit_config is not None:
            result["integration"] = write_noise_config(result, emit_config)
        if report is not None:
            from ..report.command_reports import allan_report
            result["report"] = str(allan_report(report, result))
    except (InputError, ValueError, OSError) as exc:
        fail(exc)
    if as_json:
        emit_json(result)
        return
    for sensor, axes in result["fit"].items():
        for axis, terms in axes.items():
            text = ", ".join(
                f"{k} dropped (not resolved by the record)" if v.get("dropped") else
                f"{k} {v.get('catalogue', v['value']):.4g} "
                f"{v.get('catalogue_unit', v['unit'])}" for k, v in terms.items())
            console.print(f"{sensor} {axis}: {text}", markup=False, highlight=False)
    for warning in result.get("warnings", []):
        console.print(f"warning: {warning}", markup=False, highlight=False, soft_wrap=True)
    if emit_config is not None:
        table = result["integration"]["table"]
        console.print(f"filter noise ([integration]) written to {emit_config}: "
                      + ", ".join(f"{k} = {v}" for k, v in table.items()))


def register(app: typer.Typer) -> None:
    """Add ``allan`` to the root app."""
    app.command()(allan)
