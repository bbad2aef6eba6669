"""Reports of ``strapdown align``, ``allan``, ``calibrate`` and ``montecarlo`` (``--report DIR``).

Each function takes what its command already holds (the result dict it prints
or emits as JSON) and writes ``DIR/index.html`` (:class:`~.page.ReportPage`,
atomic) with the figures that result supports:

- :func:`align_report`: the angles with σ; fine / two-position: the heading σ
  of the Kalman filter over time; analytic: the heading σ predicted for a
  shorter interval, ``σ(T) = σ_heading sqrt(T_used / T)`` (white-noise
  averaging); transfer: mounting, lever arm, biases, rejections and events;
- :func:`allan_report`: per sensor the overlapping Allan deviation on log-log
  axes with its confidence interval and the fitted total
  ``sqrt(Σ c τ^p)`` of the noise terms, and the table of fitted terms;
- :func:`calibration_report`: the scale-factor/misalignment matrices and
  biases with σ, and the in-session checks raw versus calibrated
  (``| |f| - g |`` per static position [mg], turn-angle error per rotation);
- :func:`montecarlo_report`: ensemble error statistics over time (mean and
  5/95 % over runs), the mean NEES of the 9 navigation states over runs with its
  two-sided 95 % χ² bounds ``chi2.ppf(a, 9 N) / N`` (``N`` runs at the epoch),
  the distribution of per-run metrics and the ensemble table.
"""
from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import pandas as pd
from scipy.stats import chi2

from .figures import COLOURS, stacked
from .page import ReportPage, require_plotly

__all__ = ["align_report", "allan_report", "calibration_report", "montecarlo_report"]

_MG = 1e3 / 9.80665
_DEG_H = 180.0 / math.pi * 3600.0
_LAYOUT = dict(template="plotly_white", margin=dict(l=62, r=12, t=36, b=44),
               legend=dict(orientation="h", yanchor="bottom", y=1.0, x=0.0))


def _scalars(mapping: Mapping[str, Any], skip: tuple[str, ...] = ()) -> dict[str, Any]:
    """The entries of ``mapping`` worth a summary row (long arrays left out)."""
    out = {}
    for k, v in mapping.items():
        if k in skip:
            continue
        if isinstance(v, np.ndarray):
            v = v.tolist()
        if isinstance(v, (list, tuple)) and len(v) > 12:
            continue
        out[k] = v
    return out


# ----------------------------------------------------------------------------- align
def align_report(directory: str | os.PathLike, result: Mapping[str, Any], *,
                 title: str = "strapdown align") -> Path:
    """Write the report of an alignment (the dict of ``run_align`` / ``run_transfer_align``).

    Returns
    -------
    Path
        ``directory/index.html``.
    """
    require_plotly()
    page = ReportPage(title, subtitle=f"{result.get('method')} alignment of {result.get('imu')}")
    if result.get("method") == "transfer":
        page.add_status("degraded" if result.get("degraded") else "ok",
                        result.get("warnings") or [])
    angles = pd.DataFrame([{"angle": k, "value [deg]": result.get(f"{k}_deg"),
                            "σ [deg]": result.get(f"sigma_{k}_deg")}
                           for k in ("roll", "pitch", "heading")])
    if result.get("heading_known") is False:
        angles.loc[2, ["value [deg]", "σ [deg]"]] = math.nan
        page.add_text(f"Heading unknown: {result.get('heading_unknown_reason')}")
    page.add_table(angles, "Attitude")
    if result.get("init"):
        page.add_text(f"Initialisation line: `--init {result['init']}`")
    hist = result.get("sigma_history")
    if hist:
        t = np.asarray(hist["t"], dtype=float)
        page.add_figure(stacked([("σ heading [deg]", [dict(
            x=t, y=np.asarray(hist["heading_deg"], dtype=float), name="heading σ (filter)",
            colour=COLOURS[0])])], xlabel="time from start [s]", log_y=True, panel_height=320),
            "Convergence", caption="Heading σ of the fine-alignment Kalman filter.")
    elif result.get("method") == "analytic" and result.get("heading_known"):
        used = float(result["t1"]) - float(result["t0"])
        T = np.logspace(math.log10(max(used / 100.0, 1e-3)), math.log10(used), 60)
        sig = float(result["sigma_heading_deg"]) * np.sqrt(used / T)
        page.add_figure(stacked([("σ heading [deg]", [dict(
            x=T, y=sig, name="predicted heading σ", colour=COLOURS[0])])],
            xlabel="interval length T [s]", log_y=True, log_x=True, panel_height=320,
            shared_x=False), "Convergence",
            caption="Heading σ the analytic alignment would have with a shorter interval "
                    "(white noise: σ ∝ 1/√T).")
    if result.get("method") == "transfer":
        _transfer_tables(page, result)
    page.add_summary(_scalars(result, skip=("sigma_history",)), title="Result")
    return page.write(directory)


def _transfer_tables(page: ReportPage, result: Mapping[str, Any]) -> None:
    rows = []
    for name, key, sk, unit in (("mounting", "mounting_deg", "sigma_mounting_deg", "deg"),
                                ("lever arm", "lever_arm_m", "sigma_lever_arm_m", "m")):
        for i, axis in enumerate("xyz"):
            rows.append({"quantity": f"{name} {axis}", "unit": unit,
                         "value": (result.get(key) or [math.nan] * 3)[i],
                         "σ": (result.get(sk) or [math.nan] * 3)[i]})
    for name, key, unit in (("gyro bias", "gyro_bias_deg_h", "deg/h"),
                            ("accel bias", "accel_bias_mg", "mg")):
        for i, axis in enumerate("xyz"):
            rows.append({"quantity": f"{name} {axis}", "unit": unit,
                         "value": (result.get(key) or [math.nan] * 3)[i], "σ": math.nan})
    page.add_table(pd.DataFrame(rows), "Estimated installation and sensor errors")
    rj = (result.get("rejections") or {}).get("by_type") or {}
    if rj:
        page.add_table(pd.DataFrame([{"measurement": k, **v} for k, v in rj.items()]),
                       "Updates and rejections")
    if result.get("events"):
        page.add_table(pd.DataFrame(result["events"]), "Events")


# ----------------------------------------------------------------------------- allan
def _allan_figure(axes: Mapping[str, Any], fit: Mapping[str, Any], sensor: str):
    """ADEV in the catalogue unit of the fitted-term table (deg/h, ug)."""
    from ..analysis.allan_plot import adev_display_unit

    go = require_plotly()
    fig = go.Figure()
    unit, k = adev_display_unit(sensor if sensor in ("gyro", "accel") else None)
    for i, (col, entry) in enumerate(axes.items()):
        tau = np.asarray(entry["tau"], dtype=float)
        adev = k * np.asarray(entry["adev"], dtype=float)
        lo = k * np.asarray(entry.get("lower", entry["adev"]), dtype=float)
        hi = k * np.asarray(entry.get("upper", entry["adev"]), dtype=float)
        if sensor not in ("gyro", "accel"):
            unit = entry.get("unit", "")
        colour = COLOURS[i % len(COLOURS)]
        fig.add_trace(go.Scatter(x=tau, y=adev, mode="markers", name=col, legendgroup=col,
                                 marker=dict(color=colour, size=5),
                                 error_y=dict(type="data", symmetric=False, array=hi - adev,
                                              arrayminus=adev - lo, color=colour,
                                              thickness=1)))
        terms = (fit.get(sensor) or {}).get(entry.get("axis")) or {}
        if terms and tau.size:
            dense = np.logspace(np.log10(tau[0]), np.log10(tau[-1]), 200)
            var = sum(float(e["coefficient"]) * dense ** float(e["power"])
                      for e in terms.values())
            fig.add_trace(go.Scatter(x=dense, y=k * np.sqrt(var), mode="lines",
                                     name=f"fit {col}", legendgroup=col,
                                     line=dict(color=colour, dash="dash", width=1.4)))
    fig.update_layout(**_LAYOUT, height=460)
    fig.update_xaxes(type="log", title_text="cluster time τ [s]")
    fig.update_yaxes(type="log", title_text=f"Allan deviation [{unit}]")
    return fig


def allan_report(directory: str | os.PathLike, result: Mapping[str, Any], *,
                 title: str = "strapdown allan") -> Path:
    """Write the report of ``strapdown allan`` (the dict of
    :func:`strapdown.analysis.allan.allan_from_file`, optionally with
    ``integration`` from ``--emit-config``); returns ``directory/index.html``."""
    require_plotly()
    page = ReportPage(title, subtitle=str(result.get("file", "")))
    fit = result.get("fit") or {}
    by_sensor: dict[str, dict[str, Any]] = {}
    for col, entry in (result.get("axes") or {}).items():
        by_sensor.setdefault(entry.get("sensor", "data"), {})[col] = entry
    for sensor, axes in by_sensor.items():
        page.add_figure(_allan_figure(axes, fit, sensor), f"Allan deviation: {sensor}",
                        caption="Overlapping ADEV with its confidence interval; dashed: the "
                                "fitted noise model.")
    rows = [{"sensor": s, "axis": a, "term": term.replace("_", " "),
             "value": e.get("catalogue", e.get("value")),
             "unit": e.get("catalogue_unit", e.get("unit")), "τ read [s]": e.get("tau_read")}
            for s, axes in fit.items() for a, terms in axes.items()
            for term, e in terms.items()]
    if rows:
        page.add_table(pd.DataFrame(rows), "Fitted noise terms")
    if result.get("warnings"):
        page.add_text("\n".join(f"- {w}" for w in result["warnings"]),
                      title="Warnings: terms the record does not resolve")
    integ = result.get("integration")
    if integ:
        page.add_summary(integ.get("table", integ), title="Filter noise ([integration])")
    page.add_summary(_scalars(result, skip=("axes", "fit", "integration", "warnings")),
                     title="Input")
    return page.write(directory)


# ----------------------------------------------------------------------------- calibrate
def _triad_table(tr: Mapping[str, Any], name: str) -> pd.DataFrame:
    scale, unit = (_MG, "mg") if name == "accel" else (_DEG_H, "deg/h")
    K = np.asarray(tr["matrix"], dtype=float)
    b = np.asarray(tr["bias"], dtype=float)
    sig = tr.get("sigma") or {}
    rows = []
    for i, a in enumerate("xyz"):
        row: dict[str, Any] = {"axis": a}
        for j, c in enumerate("xyz"):
            row[f"K_{a}{c}"] = K[i, j]
        row[f"bias [{unit}]"] = b[i] * scale
        row[f"σ bias [{unit}]"] = float(sig.get(f"b_{a}", math.nan)) * scale
        row["σ K (max)"] = max((float(sig[f"K_{a}{c}"]) for c in "xyz" if f"K_{a}{c}" in sig),
                               default=math.nan)
        rows.append(row)
    return pd.DataFrame(rows)


def _check_figure(names, raw, cal, label: str, scale: float, raw_name: str = "raw"):
    go = require_plotly()
    fig = go.Figure()
    fig.add_trace(go.Bar(x=list(names), y=np.asarray(raw, dtype=float) * scale, name=raw_name,
                         marker_color=COLOURS[4]))
    if cal is not None:
        fig.add_trace(go.Bar(x=list(names), y=np.asarray(cal, dtype=float) * scale,
                             name="calibrated", marker_color=COLOURS[0]))
    fig.update_layout(**_LAYOUT, height=380, barmode="group")
    fig.update_yaxes(type="log", title_text=label)
    return fig


def calibration_report(directory: str | os.PathLike, summary: Mapping[str, Any], *,
                       title: str | None = None) -> Path:
    """Write the report of ``strapdown calibrate accel|gyro|session|multi-position`` (the
    summary of :func:`strapdown.workflows.calibrate.run_calibrate` or
    :func:`strapdown.workflows.calibrate_multi.run_multi_position`); returns
    ``directory/index.html``."""
    require_plotly()
    page = ReportPage(title or f"strapdown {summary.get('command', 'calibrate')}",
                      subtitle=f"{summary.get('imu')} · segments {summary.get('segments')}")
    for name in ("accel", "gyro"):
        if name in summary:
            page.add_table(_triad_table(summary[name], name),
                           f"{name} calibration ({summary[name].get('method')})",
                           caption="Row a: K_ab is the coefficient of axis b in the output "
                                   "of axis a (u = K x + b + G f).")
    c = summary.get("checks") or {}
    if "static_abs_f_error_raw_m_s2" in c:
        page.add_figure(_check_figure(c["static_names"], c["static_abs_f_error_raw_m_s2"],
                                      c.get("static_abs_f_error_calibrated_m_s2"),
                                      "| |f| − g | [mg]", _MG), "Static residuals",
                        caption="Magnitude of the mean specific force minus gravity per "
                                "static position (in-sample).")
    if "rotation_angle_error_raw_deg" in c:
        page.add_figure(_check_figure(c["rotation_names"], c["rotation_angle_error_raw_deg"],
                                      c.get("rotation_angle_error_calibrated_deg"),
                                      "turn angle error [deg]", 1.0), "Rotation residuals",
                        caption="Integrated turn angle minus 360° per rotation (in-sample: "
                                "K is fitted to these turns).")
    if "transition_direction_residual_deg" in c:
        res = np.asarray(c["transition_direction_residual_deg"], dtype=float)
        page.add_figure(_check_figure([f"{k}->{k + 1}" for k in range(res.size)], res, None,
                                      "gravity-direction residual [deg]", 1.0,
                                      raw_name="calibrated"),
                        "Rotation residuals between poses",
                        caption="Angle between the gravity direction of pose k rotated by the "
                                "calibrated gyro and the one measured at pose k+1.")
    for key, title in (("intervals", "Static intervals found"),
                       ("rejected_poses", "Rejected poses"),
                       ("rejected_transitions", "Rejected transitions")):
        if summary.get(key):
            page.add_table(pd.DataFrame(summary[key]), title)
    page.add_summary(_scalars(summary, skip=("accel", "gyro", "checks", "intervals",
                                             "detection", "rejected_poses",
                                             "rejected_transitions")), title="Input")
    return page.write(directory)


# ----------------------------------------------------------------------------- montecarlo
def _statistics_frame(stats: pd.DataFrame) -> pd.DataFrame:
    """Ensemble statistics with ``(component, stat)`` columns, indexed by ``t``."""
    if isinstance(stats.columns, pd.MultiIndex):
        return stats
    stats = stats.set_index("t") if "t" in stats.columns else stats
    cols = pd.MultiIndex.from_tuples([tuple(str(c).rsplit(".", 1)) for c in stats.columns])
    return pd.DataFrame(stats.to_numpy(), index=stats.index, columns=cols)


def _mc_error_figure(st: pd.DataFrame):
    t = st.index.to_numpy(float)
    panels = []
    for comp, label in (("horizontal", "horizontal [m]"), ("down", "down [m]"),
                        ("velocity", "velocity [m/s]"), ("attitude", "attitude [deg]")):
        if (comp, "mean") not in st.columns:
            continue
        tr = [dict(x=t, y=st[(comp, "mean")].to_numpy(float), name="mean", colour=COLOURS[0])]
        for p, dash in (("p5", "dot"), ("p95", "dash")):
            if (comp, p) in st.columns:
                tr.append(dict(x=t, y=st[(comp, p)].to_numpy(float), name=f"{p[1:]} %",
                               colour=COLOURS[2], dash=dash))
        panels.append((label, tr))
    return stacked(panels) if panels else None


def _nees_figure(st: pd.DataFrame, dim: int = 9, probability: float = 0.95):
    t = st.index.to_numpy(float)
    mean = st[("nees", "mean")].to_numpy(float)
    n = st[("nees", "count")].to_numpy(float) if ("nees", "count") in st.columns \
        else np.ones_like(mean)
    a = 0.5 * (1.0 - probability)
    lo, hi = chi2.ppf(a, dim * n) / n, chi2.ppf(1.0 - a, dim * n) / n
    return stacked([("mean NEES", [
        dict(x=t, y=mean, name="mean NEES over runs", colour=COLOURS[0]),
        dict(x=t, y=np.full_like(mean, dim), name=f"expected ({dim})", colour="#000000",
             dash="dot", width=1),
        dict(x=t, y=hi, name=f"χ² {probability:.0%} bounds", colour="#d62728", dash="dash",
             width=1, group="chi2"),
        dict(x=t, y=lo, name=f"χ² {probability:.0%} bounds", colour="#d62728", dash="dash",
             width=1, group="chi2")])], log_y=True, panel_height=320)


def _histograms(runs: pd.DataFrame):
    go = require_plotly()
    from plotly.subplots import make_subplots

    cols = [c for c in ("horizontal_rms_m", "vertical_rms_m", "velocity_rms_mps",
                        "attitude_rms_deg", "nees_mean") if c in runs.columns]
    if not cols:
        return None
    fig = make_subplots(rows=len(cols), cols=1, vertical_spacing=0.25 / len(cols))
    for i, c in enumerate(cols, start=1):
        fig.add_trace(go.Histogram(x=runs[c].to_numpy(float), name=c, showlegend=False,
                                   marker_color=COLOURS[(i - 1) % 6]), row=i, col=1)
        fig.update_xaxes(title_text=c, row=i, col=1)
        fig.update_yaxes(title_text="runs", row=i, col=1)
    fig.update_layout(**_LAYOUT, height=200 * len(cols) + 80)
    return fig


def montecarlo_report(directory: str | os.PathLike, summary: Mapping[str, Any], *,
                      statistics: pd.DataFrame | None = None, runs: pd.DataFrame | None = None,
                      title: str = "strapdown montecarlo") -> Path:
    """Write the report of a Monte Carlo ensemble.

    Parameters
    ----------
    directory
        Report folder.
    summary
        The dict of :func:`strapdown.workflows.montecarlo.run_scenario_montecarlo`.
    statistics, runs
        Ensemble statistics by epoch (:func:`strapdown.analysis.montecarlo.ensemble_statistics`,
        or its flattened ``ensemble.parquet``) and the per-run summary table;
        default: read from ``summary["files"]`` (needs pyarrow).

    Returns
    -------
    Path
        ``directory/index.html``.
    """
    require_plotly()
    files = summary.get("files") or {}
    if statistics is None and files.get("ensemble") and Path(files["ensemble"]).exists():
        statistics = pd.read_parquet(files["ensemble"])
    if runs is None and files.get("summary") and Path(files["summary"]).exists():
        runs = pd.read_parquet(files["summary"])
    page = ReportPage(title, subtitle=f"{summary.get('n')} runs, seed {summary.get('seed')}")
    if statistics is not None and len(statistics):
        st = _statistics_frame(statistics)
        fig = _mc_error_figure(st)
        if fig is not None:
            page.add_figure(fig, "Ensemble errors", caption="Mean and 5/95 % over the runs "
                                                            "at each GNSS epoch.")
        if ("nees", "mean") in st.columns:
            page.add_figure(_nees_figure(st), "NEES",
                            caption="Mean NEES of the 9 navigation states over the runs; "
                                    "bounds chi2.ppf(a, 9N)/N for N runs.")
    ens = summary.get("ensemble") or {}
    if ens:
        page.add_table(pd.DataFrame([{"metric": k, **v} for k, v in ens.items()]),
                       "Ensemble statistics of the run metrics")
    if runs is not None and len(runs):
        fig = _histograms(runs)
        if fig is not None:
            page.add_figure(fig, "Per-run metrics")
    page.add_summary(_scalars(summary, skip=("ensemble",)), title="Run")
    return page.write(directory)
