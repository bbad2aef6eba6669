"""``navigate --help`` states the effective default of every option that is ``None`` on the
command line, and each stated default is the value the resolution code produces."""
from __future__ import annotations

import re

import pytest
from typer.testing import CliRunner

from strapdown.cli import app

runner = CliRunner()


@pytest.fixture(scope="module")
def navigate_help() -> dict[str, str]:
    """Option name -> its help text, unwrapped (a terminal wide enough)."""
    res = runner.invoke(app, ["navigate", "--help"], terminal_width=4000,
                        max_content_width=4000)
    assert res.exit_code == 0, res.output
    entries: dict[str, str] = {}
    option = None
    for line in res.output.splitlines():
        m = re.match(r"^  (--[a-z-]+)(?: <[^>]*>)?(?:\s+(.*))?$", line)
        if m:
            option = m.group(1)
            entries[option] = m.group(2) or ""
        elif option and line.startswith("      "):    # help below a long option column
            entries[option] = (entries[option] + " " + line.strip()).strip()
    assert "--filter" in entries and "--imu" in entries
    return entries


def _default(entries: dict[str, str], option: str) -> str:
    """The text of ``[default: (...)]`` in the help of ``option``."""
    m = re.search(r"\[default: \(?(.*?)\)?\]$", entries[option])
    assert m, f"{option} shows no default: {entries[option]!r}"
    return m.group(1)


def _value(entries: dict[str, str], option: str) -> str:
    """The stated default value: the text before the first ';' or ' with'."""
    return re.split(r";| with ", _default(entries, option))[0].strip()


def test_integration_defaults_are_the_resolved_ones(navigate_help):
    from strapdown.workflows.navigate import load_navigate_config
    _, integration = load_navigate_config(None)
    assert _value(navigate_help, "--filter") == integration["filter"]
    assert int(_value(navigate_help, "--states")) == integration["states"]
    assert "[integration] filter" in _default(navigate_help, "--filter")
    assert "[integration] states" in _default(navigate_help, "--states")


def test_navigator_defaults_are_the_resolved_ones(navigate_help):
    from strapdown.estimation.integration import IntegrationConfig
    from strapdown.mechanization.navigator import NavigatorConfig
    from strapdown.workflows.navigate import load_navigate_config
    navigator, _ = load_navigate_config(None, integration=False)
    cfg = NavigatorConfig.from_mapping(navigator)      # what navigate builds without options
    for option, field in (("--attitude", "attitude"), ("--nav-frame", "nav_frame"),
                          ("--altitude", "altitude")):
        assert _value(navigate_help, option) == getattr(cfg, field), option
        assert f"[navigator] {field}" in _default(navigate_help, option)
    samples = int(_value(navigate_help, "--coning-samples"))
    assert samples == cfg.coning_samples == IntegrationConfig().coning_samples   # both modes
    # "coning with --attitude rotvec, rk4 otherwise"
    m = re.match(r"(\S+) with --attitude (\S+), (\S+) otherwise",
                 _default(navigate_help, "--integrator"))
    assert m, _default(navigate_help, "--integrator")
    assert cfg.integrator == m.group(1) and cfg.attitude == m.group(2)
    assert NavigatorConfig.from_mapping({"attitude": "quaternion"}).integrator == m.group(3)


def test_init_default_auto_with_gnss_required_without(navigate_help, tmp_path):
    text = _default(navigate_help, "--init")
    assert text.startswith("auto with --gnss") and text.endswith("required without")
    imu = tmp_path / "imu.csv"
    imu.write_text("t,gyro_x,gyro_y,gyro_z,accel_x,accel_y,accel_z\n")
    res = runner.invoke(app, ["navigate", "--imu", str(imu), "--out", str(tmp_path / "o.csv")])
    assert res.exit_code == 2 and "needed without --gnss" in res.output


def test_imu_help_names_the_formats_and_where_they_are_described(navigate_help):
    text = navigate_help["--imu"]
    assert "package docs" not in text
    for fmt in ("CSV", "Parquet", "PSINS", "KF-GINS", "RTKLIB", "UBX", "ROS bag"):
        assert fmt in text
    assert "docs/formats.md" in text and "strapdown convert --help" in text


def test_multi_position_shortest_pose_default_is_the_detector_window():
    from strapdown.workflows.calibrate_multi import DETECTION_WINDOW
    res = runner.invoke(app, ["calibrate", "multi-position", "--help"], terminal_width=4000,
                        max_content_width=4000)
    line = next(x for x in res.output.splitlines() if x.lstrip().startswith("--min-duration"))
    m = re.search(r"\[default: \((\S+) s, the window of the static detector\)\]", line)
    assert m, line
    assert float(m.group(1)) == DETECTION_WINDOW
