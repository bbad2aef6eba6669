"""``strapdown study integration``: errors versus step and method (thesis Fig. 2.10, 2.11)."""
from __future__ import annotations

from typing import Any, Sequence

import pandas as pd
from matplotlib.figure import Figure

from ..analysis.integration_errors import integration_errors, plot_integration_errors

__all__ = ["FIG_2_11_METHODS", "run_integration_study", "run_damping_study",
           "check_damping_options"]

FIG_2_11_METHODS = ("euler", "modified-euler", "midpoint", "kutta3", "heun3", "rk4", "rk38",
                    "pc2", "abm3", "abm4")


def run_integration_study(steps: Sequence[float] = (0.001, 0.002, 0.005, 0.01, 0.02),
                          motion: str = "oscillation", kind: str = "increments",
                          method: str = "euler", duration: float = 10.0
                          ) -> tuple[dict[str, Any], Figure]:
    """The data of thesis Fig. 2.10 and 2.11 and their figure.

    Fig. 2.10: attitude error at the end of ``duration`` versus step for the four
    kinematic equations, integrated by ``method`` from gyro data of ``kind``.
    Fig. 2.11: heading error versus step for every integration method, quaternion
    equation, exact (analytic) rate, so that each method shows its own order.

    Returns
    -------
    result, figure
        ``result`` has the two tidy tables (``fig_2_10``, ``fig_2_11``) and
        ``ranking``: the equations ordered from the most to the least accurate
        (geometric-mean error over the steps of Fig. 2.10).
    """
    fig10 = integration_errors(steps, methods=(method,), motion=motion, duration=duration,
                               kind=kind)
    fig11 = integration_errors(steps, representations=("quaternion",),
                               methods=FIG_2_11_METHODS, motion=motion, duration=duration,
                               kind="analytic")
    import numpy as np
    score = fig10.groupby("representation")["error_arcsec"].apply(
        lambda e: float(np.exp(np.mean(np.log(np.maximum(np.abs(e), 1e-300))))))
    ranking = list(score.sort_values().index)
    fig = Figure(figsize=(12.0, 5.0))
    ax1, ax2 = fig.subplots(1, 2)
    plot_integration_errors(fig10, title=f"Fig. 2.10: four equations, {method}, {kind}", ax=ax1)
    plot_integration_errors(fig11, y="heading_error_arcsec",
                            title="Fig. 2.11: heading error, quaternion, exact rate", ax=ax2)
    fig.tight_layout()
    result = {"motion": motion, "kind": kind, "method": method, "duration": duration,
              "ranking": ranking, "fig_2_10": fig10, "fig_2_11": fig11}
    return result, fig


def tables_to_records(result: dict[str, Any]) -> dict[str, Any]:
    """JSON-ready copy of :func:`run_integration_study`'s result."""
    return {k: (v.to_dict(orient="records") if isinstance(v, pd.DataFrame) else v)
            for k, v in result.items()}


#: Largest damping ratio of ``study damping`` (well past critical damping, 1).
MAX_ZETA = 10.0
#: Most IMU samples of one ``study damping`` run.
MAX_DAMPING_SAMPLES = 10_000_000


def check_damping_options(zeta: float, duration: float, rate: float, channel: str,
                          dv0: float, accel_bias: float, drift: float) -> None:
    """Validate the options of ``strapdown study damping`` (one-line OptionError each).

    The duration must hold at least two IMU samples. A run shorter than about
    half a Schuler period (42 min) has fewer than two extrema: its measured peak
    ratio is undefined (NaN in the table, null in JSON).
    """
    from ..errors import OptionError
    from .study_output import check_number

    check_number(zeta, "--zeta", nonneg=True)
    check_number(rate, "--rate", positive=True)
    check_number(dv0, "--dv0")
    check_number(accel_bias, "--accel-bias")
    check_number(drift, "--drift")
    check_number(duration, "--duration", positive=True)
    if float(duration) * float(rate) < 2.0:
        raise OptionError(f"expected a time of at least two IMU samples (>= {2.0 / rate!r} s "
                          f"at {float(rate)!r} Hz); got {float(duration)!r}", "--duration")
    if channel not in ("east", "north"):
        raise OptionError(f"expected east or north; got {channel!r}", "--channel")
    check_number(zeta, "--zeta", upper=MAX_ZETA)
    if float(duration) * float(rate) > MAX_DAMPING_SAMPLES:
        raise OptionError(f"expected at most {MAX_DAMPING_SAMPLES:.0e} IMU samples over the "
                          f"--duration {float(duration)!r} s, i.e. a rate <= "
                          f"{MAX_DAMPING_SAMPLES / float(duration):.6g} Hz; got {float(rate)!r}",
                          "--rate")


def run_damping_study(zeta: float = 0.3, duration: float = 4 * 3600.0, rate: float = 5.0,
                      channel: str = "east", dv0: float = 1.0, accel_bias: float = 0.0,
                      gyro_drift_deg_h: float = 0.01,
                      zetas: Sequence[float] = (0.1, 0.2, 0.3, 0.5, 0.7, 1.0)
                      ) -> tuple[dict[str, Any], Figure]:
    """Schuler damping (thesis 2.5, Fig. 2.15, 2.16): transients and steady error vs gain.

    Runs the navigator (stationary, equator) undamped, with feedback and with
    the forward link around the first integrator on an initial velocity error
    ``dv0`` [m/s] and accelerometer bias, and tabulates the steady tilt from
    a constant gyro drift ``gyro_drift_deg_h`` versus the damping ratio
    (closed form, :func:`strapdown.analysis.damping.steady_tilt_table`).

    Returns
    -------
    result, figure
        ``result``: ``transient`` (tidy table of navigator and closed-form
        errors), ``peaks`` (measured vs predicted peak ratio per mode),
        ``steady_tilt`` (table vs ``zeta``).
    """
    import numpy as np

    from ..analysis.damping import extrema, plot_damping, simulate_damping, steady_tilt_table
    sim = simulate_damping(zeta=zeta, duration=duration, rate=rate, channel=channel, dv0=dv0,
                           accel_bias=accel_bias)
    peaks = []
    for mode, loop in sim["loops"].items():
        tt, xx = extrema(sim["errors"].index.to_numpy(), sim["errors"][f"dv_{mode}"].to_numpy())
        measured = float(np.mean(np.abs(xx[1:] / xx[:-1]))) if len(xx) > 1 else float("nan")
        predicted = loop.peak_ratio() if loop.sigma > 0 else 1.0
        peaks.append({"mode": mode, "zeta": loop.zeta, "measured_peak_ratio": measured,
                      "predicted_peak_ratio": predicted})
    eps = np.radians(gyro_drift_deg_h) / 3600
    table = steady_tilt_table(zetas, eps, sim["w0"], sim["g"])
    transient = sim["errors"].add_prefix("nav_").join(sim["theory"].add_prefix("theory_"))
    fig = Figure(figsize=(12.0, 8.0))
    axes = fig.subplots(3, 1)
    plot_damping(sim, ax_pair=axes[:2])
    axes[2].plot(table["zeta"], table["feedback_arcsec"], "o-", label="feedback (Fig. 2.15)")
    axes[2].plot(table["zeta"], table["forward_arcsec"], "s-", label="forward link (Fig. 2.16)")
    axes[2].set_xlabel("damping ratio ζ")
    axes[2].set_ylabel(f"steady tilt [arcsec], drift {gyro_drift_deg_h} °/h")
    axes[2].grid(True, alpha=0.3)
    axes[2].legend(fontsize=8)
    fig.tight_layout()
    result = {"channel": channel, "zeta": zeta, "transient": transient.reset_index(),
              "peaks": pd.DataFrame(peaks), "steady_tilt": table}
    return result, fig
