"""The study behind ``strapdown study requirements``: requirement synthesis of the improved
computer (thesis 3.4); the command is defined in :mod:`strapdown.cli.study`.

:func:`run_requirements_study` synthesizes the permissible sensor and computer
parameters (:func:`strapdown.analysis.requirements.synthesize_requirements`), verifies
them by simulation (:func:`~strapdown.analysis.requirements.verify_requirements`) and
draws the margins. Default resolution: 120 log-spaced frequencies over the motion
spectrum, verification simulations of ``averaging_time`` (60 s) at 3 frequencies;
about 2–5 s on 2 cores.
"""
from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:   # the numerical modules load only when a study runs (fast CLI start)
    from matplotlib.figure import Figure

    from ..analysis.requirements import Criterion, MotionClass

__all__ = ["run_requirements_study"]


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
