"""The run reports on small synthetic inputs and through the command line (--report)."""
from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from conftest import shift_north
from strapdown.report.command_reports import _nees_figure, _statistics_frame
from strapdown.report.figures import MAX_POINTS, minmax_indices
from strapdown.report.navigation_report import (gnss_outages, local_north_east,
                                                navigation_page, navigation_report,
                                                truth_errors)


def _figure(page, title):
    return dict(page.figures)[title]


def _trace(fig, name):
    return next(t for t in fig.data if t.name == name)


def test_truth_5_m_north_gives_5_m_error(nav_inputs):
    traj = nav_inputs["trajectory"]
    truth = shift_north(traj, 5.0)
    err = truth_errors(traj, truth)
    assert len(err) == len(traj)
    np.testing.assert_allclose(err["north"], -5.0, atol=1e-4)    # solution minus truth
    np.testing.assert_allclose(err[["east", "down", "VN", "VE", "VD"]], 0.0, atol=1e-6)
    np.testing.assert_allclose(err["horizontal"], 5.0, atol=1e-4)
    # the heading alternates 359.9 / 0.1 deg in both: no 360 deg error
    np.testing.assert_allclose(err[["att_n", "att_e", "att_d"]], 0.0, atol=1e-9)
    page = navigation_page(**nav_inputs, truth=truth)
    y = np.asarray(_trace(_figure(page, "Position error"), "north").y)
    np.testing.assert_allclose(y, -5.0, atol=1e-4)
    s3 = np.asarray(_trace(_figure(page, "Position error"), "±3σ (filter)").y)
    assert np.allclose(np.abs(s3), 6.0)                          # 3 x sigma pos_n = 2 m


def test_heading_error_by_rotation_across_north(nav_inputs):
    traj = nav_inputs["trajectory"]
    truth = traj.drop(columns=["q_w", "q_x", "q_y", "q_z"]).assign(heading=0.1)
    err = truth_errors(traj, truth)
    assert np.all(np.abs(err["att_d"]) <= 0.2 + 1e-9)            # 359.9 vs 0.1: -0.2 deg
    assert err["att_d"].min() == pytest.approx(-0.2, abs=1e-9)
    np.testing.assert_allclose(err["attitude"], np.abs(err["att_d"]), atol=1e-9)


def test_truth_interpolated_to_solution_times(nav_inputs):
    traj = nav_inputs["trajectory"]
    coarse = shift_north(traj, 5.0).iloc[::7]                    # truth on other times
    err = truth_errors(traj, coarse)
    assert err.index[0] == traj.index[0] and err.index[-1] <= coarse.index[-1]
    np.testing.assert_allclose(err["north"], -5.0, atol=1e-3)


def test_navigation_report_files_and_sensor_errors_csv(nav_inputs, tmp_path):
    truth = shift_north(nav_inputs["trajectory"], 5.0)
    path = navigation_report(tmp_path / "nav", **nav_inputs, truth=truth,
                             summary={"filter": "kf", "final": {"lat": 44.123456789012}})
    assert path == tmp_path / "nav" / "index.html"
    assert sorted(p.name for p in path.parent.iterdir()) == ["index.html", "sensor_errors.csv"]
    text = path.read_text(encoding="utf-8")
    for title in ("Path", "Position", "Velocity", "Attitude", "Errors against truth",
                  "Position error", "Velocity error", "Attitude error", "Filter σ",
                  "Innovations: gnss_pos", "Estimated sensor errors", "Recovery events",
                  "Health per aid"):
        assert f"<h2>{title}</h2>" in text, title
    assert 'class="status status-degraded"' in text
    assert "44.1235" in text and "44.123456789012" not in text
    assert text.count('class="plotly-graph-div"') == 10    # 4 + 3 errors + σ + 1 aid + sensors
    csv = pd.read_csv(tmp_path / "nav" / "sensor_errors.csv")
    sens = nav_inputs["sensor_errors"]
    assert list(csv.columns) == ["t"] + list(sens.columns)
    np.testing.assert_allclose(csv["t"], sens.index.to_numpy())
    np.testing.assert_allclose(csv[list(sens.columns)], sens.to_numpy(), rtol=1e-9)
    assert csv["bg_x"].iloc[0] == pytest.approx(math.radians(1) / 3600)    # SI: rad/s


def test_display_units_of_sensor_errors_and_outages(nav_inputs):
    page = navigation_page(**nav_inputs)
    fig = _figure(page, "Estimated sensor errors")
    np.testing.assert_allclose(_trace(fig, "bg_x").y, 1.0)        # 1 deg/h
    np.testing.assert_allclose(_trace(fig, "ba_x").y, 1.0)        # 1 mg
    axes = [fig.layout[k].title.text for k in fig.layout if k.startswith("yaxis")]
    assert "gyro bias [deg/h]" in axes and "accelerometer bias [mg]" in axes
    assert gnss_outages(nav_inputs["gnss"]) == [(39.0, 51.0)]
    assert len(fig.layout.shapes) == 2                            # shaded in both panels


def test_innovation_figure_has_chi2_bounds(nav_inputs):
    page = navigation_page(**nav_inputs)
    fig = _figure(page, "Innovations: gnss_pos")
    names = {t.name for t in fig.data}
    assert {"component 1", "rejected", "±3", "NIS", "gate", "χ² 99% bounds"} <= names
    hi, lo = [np.asarray(t.y) for t in fig.data if t.name == "χ² 99% bounds"]
    from scipy.stats import chi2
    assert hi[0] == pytest.approx(chi2.ppf(0.995, 90) / 30)
    assert lo[0] == pytest.approx(chi2.ppf(0.005, 90) / 30)


def test_path_map_local_metres_and_equal_axes(nav_inputs):
    traj = nav_inputs["trajectory"]
    n, e = local_north_east(traj["lat"], traj["lon"])
    np.testing.assert_allclose(n, 10.0 * traj.index.to_numpy(), rtol=1e-4)
    np.testing.assert_allclose(e, 0.0, atol=1e-6)
    fig = _figure(navigation_page(**nav_inputs), "Path")
    assert fig.layout.yaxis.scaleanchor == "x" and fig.layout.yaxis.scaleratio == 1
    assert {t.name for t in fig.data} >= {"solution", "GNSS fixes", "start"}


def test_report_failure_leaves_no_file(nav_inputs, tmp_path, monkeypatch):
    def boom(self):
        raise RuntimeError("render failed")
    monkeypatch.setattr("strapdown.report.page.ReportPage.render", boom)
    with pytest.raises(RuntimeError):
        navigation_report(tmp_path / "r", **nav_inputs)
    assert list((tmp_path / "r").iterdir()) == []


def test_decimation_keeps_spikes_and_bounds_points():
    y = np.sin(np.linspace(0, 50, 200_001))
    y[123_457] = 40.0
    y[54_321] = -30.0
    y[1000:1010] = np.nan
    idx = minmax_indices(y)
    assert len(idx) <= MAX_POINTS and idx[0] == 0 and idx[-1] == len(y) - 1
    assert 123_457 in idx and 54_321 in idx and np.all(np.diff(idx) > 0)
    assert len(minmax_indices(y[:MAX_POINTS])) == MAX_POINTS     # short series: untouched
    page = navigation_page(trajectory=pd.concat([_long_trajectory(20_000)]))
    for fig in (f for _, f in page.figures):
        assert all(len(t.x) <= MAX_POINTS for t in fig.data)


def _long_trajectory(n):
    t = np.arange(n) * 0.01
    return pd.DataFrame({"lat": 44.0 + 1e-6 * t, "lon": -76.0 + 1e-6 * np.sin(t),
                         "alt": 90.0, "VN": 1.0, "VE": 0.0, "VD": 0.0, "roll": 0.0,
                         "pitch": 0.0, "heading": 0.0}, index=pd.Index(t, name="t"))


def test_montecarlo_nees_bounds():
    t = np.arange(5.0)
    stats = pd.DataFrame({"t": t, "nees.mean": 9.0, "nees.count": 3.0, "horizontal.mean": 1.0,
                          "horizontal.p5": 0.5, "horizontal.p95": 2.0})
    st = _statistics_frame(stats)
    fig = _nees_figure(st)
    hi, lo = [np.asarray(tr.y) for tr in fig.data if tr.name == "χ² 95% bounds"]
    assert np.all(lo < 9.0) and np.all(hi > 9.0)
    from scipy.stats import chi2
    assert hi[0] == pytest.approx(chi2.ppf(0.975, 27) / 3)


@pytest.mark.parametrize("name, figures, heading", [
    ("align_analytic", 1, "Convergence"), ("align_fine", 1, "Convergence"),
    ("allan", 2, "Allan deviation: gyro"), ("calibrate", 2, "Static residuals"),
    ("multi_position", 2, "Rotation residuals between poses"),
    ("montecarlo", 3, "NEES")])
def test_command_reports(command_reports, name, figures, heading):
    path, out = command_reports[name]
    assert out["report"] == str(path) and path.exists()
    text = path.read_text(encoding="utf-8")
    assert f'data-figures="{figures}"' in text
    assert text.count('class="plotly-graph-div"') == figures
    assert f"<h2>{heading}</h2>" in text
    assert [p.name for p in path.parent.iterdir()] == ["index.html"]


def test_calibration_report_tables(command_reports):
    text = command_reports["calibrate"][0].read_text(encoding="utf-8")
    assert "<h2>accel calibration" in text and "<h2>gyro calibration" in text
    assert "bias [mg]" in text and "bias [deg/h]" in text and "Rotation residuals" in text


def test_allan_report_has_fitted_lines(command_reports):
    text = command_reports["allan"][0].read_text(encoding="utf-8")
    assert "Fitted noise terms" in text and "fit gyro_x" in text and '"type":"log"' in text


def test_absolute_time_tags_counted_from_the_first_row(nav_inputs):
    """Unix time tags (GPS scale) are plotted from t0, and the page says the UTC start."""
    t0 = 1756402240.0                     # 2025-08-28 17:30:40 GPST = 17:30:22 UTC
    shifted = {}
    for key, frame in nav_inputs.items():
        if isinstance(frame, pd.DataFrame):
            frame = frame.copy()
            if "t" in frame.columns:
                frame["t"] = frame["t"] + t0
            else:
                frame.index = pd.Index(frame.index.to_numpy(float) + t0, name="t")
        shifted[key] = frame
    shifted["trajectory"].attrs["time_origin"] = "unix"
    page = navigation_page(**shifted, truth=shift_north(shifted["trajectory"], 5.0))
    assert "2025-08-28 17:30:22 UTC" in page.render()
    x = np.asarray(_trace(_figure(page, "Position error"), "north").x)
    assert x[0] == pytest.approx(0.0) and x[-1] == pytest.approx(100.0)
    y = np.asarray(_trace(_figure(page, "Position error"), "north").y)
    np.testing.assert_allclose(y, -5.0, atol=1e-3)
