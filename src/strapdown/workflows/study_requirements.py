"""``study requirements``: requirement synthesis of the improved computer (thesis 3.4).

:func:`run_requirements_study` synthesizes the permissible sensor and computer
parameters (:func:`strapdown.analysis.requirements.synthesize_requirements`), verifies
them by simulation (:func:`~strapdown.analysis.requirements.verify_requirements`) and
draws the margins. Default resolution: 120 log-spaced frequencies over the motion
spectrum, verification simulations of ``averaging_time`` (60 s) at 3 frequencies;
about 2–5 s on 2 cores.
"""
from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any, Optional

if TYPE_CHECKING:   # the numerical modules load only when a study runs (fast CLI start)
    from matplotlib.figure import Figure

    from ..analysis.requirements import Criterion, MotionClass

__all__ = ["run_requirements_study", "register"]


def run_requirements_study(criterion: Criterion | None = None,
                           motion: MotionClass | None = None,
                           verify: bool = True) -> tuple[dict[str, Any], Figure]:
    """Synthesize, verify and plot. Returns ``(result, figure)``; ``result`` holds the
    tables ``requirements``, ``cycle_by_order``, ``verification`` (DataFrames) and
    scalars (totals, margins, ``verified``). Defaults: the thesis criterion and motion class
    (:class:`~strapdown.analysis.requirements.Criterion`, ``MotionClass``)."""
    import numpy as np
    from matplotlib.figure import Figure

    from ..analysis.requirements import (Criterion, MotionClass, synthesize_requirements,
                                         verify_requirements)
    criterion = Criterion() if criterion is None else criterion
    motion = MotionClass() if motion is None else motion
    res = synthesize_requirements(criterion, motion)
    out: dict[str, Any] = {"requirements": res["table"], "cycle_by_order": res["cycle_by_order"],
                           "design": res["design"],
                           "total_drift_arcsec_s": res["total_drift_arcsec_s"],
                           "total_accel_g": res["total_accel_g"],
                           "drift_margin": res["drift_margin"],
                           "accel_margin": res["accel_margin"], "feasible": res["feasible"],
                           "criterion": res["criterion"], "motion": res["motion"],
                           "resolution": res["resolution"]}
    if verify:
        ver = verify_requirements(res)
        out["verification"] = ver
        out["verified"] = bool(ver.ok.all())
    fig = Figure(figsize=(8, 4))
    ax = fig.add_subplot(1, 1, 1)
    tab = res["table"].dropna(subset=["margin"])
    ax.barh(tab.term, np.log10(tab.margin.astype(float)))
    ax.axvline(0.0, color="k", lw=0.8)
    ax.set_xlabel("log10 margin (allocation / contribution at design)")
    ax.set_title(f"requirements for {criterion.drift_arcsec_s:g} arcsec/s, "
                 f"{criterion.accel_g:g} g (3σ)")
    fig.tight_layout()
    return out, fig


def _records(result: dict[str, Any]) -> dict[str, Any]:
    import pandas as pd
    return {k: (v.to_dict(orient="records") if isinstance(v, pd.DataFrame) else v)
            for k, v in result.items()}


def register(study_app) -> None:
    """Add the ``requirements`` command to the ``study`` typer app."""
    import typer

    @study_app.command("requirements")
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
        import pandas as pd
        from rich.console import Console

        from ..analysis.requirements import Criterion, MotionClass
        from ..cli import _fail
        from ..errors import OptionError
        from .study_output import StudyOutputs, check_number, check_output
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
            _fail(exc)
        if as_json:
            from ..cli import _emit_json      # the CLI's strict JSON (numpy types, NaN -> null)
            _emit_json(_records(result))
            return
        con = Console()
        con.print(result["requirements"].to_string(index=False), markup=False)
        con.print(result["cycle_by_order"].to_string(index=False), markup=False)
        if "verification" in result:
            con.print(result["verification"].to_string(index=False), markup=False)
        con.print(f"total drift {result['total_drift_arcsec_s']:.4g} arcsec/s, accel "
                  f"{result['total_accel_g']:.3g} g, feasible {result['feasible']}, "
                  f"verified {result.get('verified')}", markup=False)
