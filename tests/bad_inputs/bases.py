"""Valid base files of the bad-input suite, made once per session by the package itself.

Everything is simulated (``strapdown simulate`` on a tiny scenario, the calibration-session
and redundant-block simulators of the test suite) or written by the package's own writers;
nothing is copied from ``/work/shared/data``. The files are small (hundreds of rows) so that
every case runs in milliseconds.
"""
from __future__ import annotations

import io
import json
import sys
from functools import cached_property
from pathlib import Path

import numpy as np
import pandas as pd

TESTS = Path(__file__).resolve().parents[1]

#: the tiny scenario: 4 s static + 4 s acceleration of a car, 50 Hz STIM300, 1 Hz GNSS
SCENARIO = """\
name = "tiny"
seed = 1
[run]
rate = "50 Hz"
[trajectory]
vehicle = "car"
[trajectory.start]
lat = "50.45 deg"
lon = "30.52 deg"
alt = "180 m"
heading = "30 deg"
[[trajectory.segments]]
type = "hold"
duration = "4 s"
[[trajectory.segments]]
type = "accelerate"
speed = "5 m/s"
duration = "4 s"
[imu]
preset = "stim300"
rate = "50 Hz"
[imu.gyro]
bandwidth = false
[imu.accel]
bandwidth = false
[gnss]
rate = "1 Hz"
sigma_horizontal = "2 m"
sigma_vertical = "4 m"
"""
#: a static version (20 s hold) for allan and align
STATIC = SCENARIO.replace('duration = "4 s"\n[[trajectory.segments]]\ntype = "accelerate"\n'
                          'speed = "5 m/s"\nduration = "4 s"', 'duration = "20 s"')
#: Monte Carlo scenario: the tiny one with an [integration] table
MONTECARLO = SCENARIO + '[integration]\nfilter = "kf"\nstates = 15\n'
INIT = "50.45,30.52,180,0,0,0,0,0,30"
NAV_TOML = "[navigator]\nconing_samples = 2\nattitude = \"rotvec\"\n"
BLOCK_TOML = """\
[gyro_block]
preset = "cone6"
sigma = "3.6e-6 rad"

[accel_block]
preset = "two_triads"
sigma = 3.3e-5

[detector]
pfa = 1e-6
window = 10
"""


def _simulate(text: str, folder: Path) -> Path:
    from typer.testing import CliRunner

    from strapdown.cli import app
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "scenario_in.toml").write_text(text)
    res = CliRunner().invoke(app, ["simulate", str(folder / "scenario_in.toml"), "--out",
                                   str(folder / "sim")])
    assert res.exit_code == 0, res.output
    return folder / "sim"


class Bases:
    """Lazily built base files under ``root``; ``text(name)`` / ``data(name)`` give contents."""

    def __init__(self, root: Path) -> None:
        self.root = Path(root)
        self.init = INIT

    # ------------------------------------------------------------------ simulated runs
    @cached_property
    def sim(self) -> Path:
        return _simulate(SCENARIO, self.root / "moving")

    @cached_property
    def static_sim(self) -> Path:
        return _simulate(STATIC, self.root / "static")

    # ------------------------------------------------------------------ contents
    @cached_property
    def imu_inc(self) -> str:
        return (self.sim / "imu.csv").read_text()

    @cached_property
    def imu_rates(self) -> str:
        return self._rates(self.imu_inc)

    @staticmethod
    def _rates(inc_text: str) -> str:
        df = pd.read_csv(io.StringIO(inc_text))
        dt = np.diff(df["t"].to_numpy(), prepend=np.nan)
        out = pd.DataFrame({"t": df["t"]})
        for a in "xyz":
            out[f"gyro_{a}"] = df[f"dtheta_{a}"] / dt
        for a in "xyz":
            out[f"accel_{a}"] = df[f"dv_{a}"] / dt
        out = out.iloc[1:]
        return out.to_csv(index=False, float_format="%.17g", lineterminator="\n")

    @cached_property
    def static_inc(self) -> str:
        return (self.static_sim / "imu.csv").read_text()

    @cached_property
    def static_rates(self) -> str:
        return self._rates(self.static_inc)

    @cached_property
    def gnss(self) -> str:
        return (self.sim / "gnss.csv").read_text()

    @cached_property
    def truth(self) -> str:
        return (self.sim / "truth.csv").read_text()

    @cached_property
    def scenario(self) -> str:
        return SCENARIO

    @cached_property
    def montecarlo(self) -> str:
        return MONTECARLO

    @cached_property
    def nav_toml(self) -> str:
        return NAV_TOML

    @cached_property
    def imu_parquet(self) -> bytes:
        buf = io.BytesIO()
        pd.read_csv(io.StringIO(self.imu_inc)).to_parquet(buf, index=False)
        return buf.getvalue()

    def parquet_of(self, text: str) -> bytes:
        buf = io.BytesIO()
        pd.read_csv(io.StringIO(text)).to_parquet(buf, index=False)
        return buf.getvalue()

    @cached_property
    def imu_kfgins(self) -> str:
        from strapdown.io.imu_csv import read_imu
        from strapdown.io.kfgins import write_kfgins_imu
        path = self.root / "imu_kfgins.txt"
        write_kfgins_imu(read_imu(self.sim / "imu.csv"), path)
        return path.read_text()

    @cached_property
    def imu_headerless(self) -> str:
        """t,accel_x,accel_y,accel_z,gyro_x,gyro_y,gyro_z rows (rates) without header."""
        df = pd.read_csv(io.StringIO(self.imu_rates))
        cols = ["t", "accel_x", "accel_y", "accel_z", "gyro_x", "gyro_y", "gyro_z"]
        return df[cols].to_csv(index=False, header=False, float_format="%.17g",
                               lineterminator="\n")

    @cached_property
    def imu_psins(self) -> str:
        """A PSINS text log (three parameter lines, integer increment counts, RFU)."""
        df = pd.read_csv(io.StringIO(self.static_inc))
        gf, af = 0.01, 1.0            # arcsec/count, ug*s/count
        arcsec = np.pi / 180 / 3600
        g = 9.80665
        inc = df[["dtheta_x", "dtheta_y", "dtheta_z", "dv_x", "dv_y", "dv_z"]].to_numpy()[1:]
        # FRD -> RFU: x_rfu = y_frd, y_rfu = x_frd, z_rfu = -z_frd
        rfu = np.column_stack([inc[:, 1], inc[:, 0], -inc[:, 2], inc[:, 4], inc[:, 3], -inc[:, 5]])
        counts = np.column_stack([np.round(rfu[:, :3] / (gf * arcsec)),
                                  np.round(rfu[:, 3:] / (af * 1e-6 * g))]).astype(int)
        lines = ["% PSINS log written by the bad-input suite",
                 "% pitch0 roll0 yaw0 VE0 VN0 VU0", "% lat0 lon0 h0 t0 ts g",
                 "% gyro scale arcsec/count, accel scale ug*s/count",
                 "0 0 -30 0 0 0", f"50.45 30.52 180 0 20 {g}", f"{gf} {gf} {gf} {af} {af} {af}"]
        lines += [" ".join(str(v) for v in row) for row in counts]
        return "\n".join(lines) + "\n"

    @cached_property
    def gnss_pos(self) -> str:
        return self._convert("gnss.csv", "gnss.pos", self.gnss)

    @cached_property
    def gnss_nmea(self) -> str:
        """GGA + RMC sentences of the base fixes (one per second, 2024-03-01)."""
        df = pd.read_csv(io.StringIO(self.gnss))
        out = []
        for t, lat, lon, alt in df[["t", "lat", "lon", "alt"]].itertuples(index=False):
            hh, mm, ss = 12, 0, 0 + t
            hms = f"{hh:02d}{mm:02d}{ss:05.2f}"
            la = f"{int(lat):02d}{(lat - int(lat)) * 60:07.4f}"
            lo = f"{int(lon):03d}{(lon - int(lon)) * 60:07.4f}"
            out.append(nmea(f"GPGGA,{hms},{la},N,{lo},E,1,10,0.9,{alt:.3f},M,0.0,M,,"))
            out.append(nmea(f"GPRMC,{hms},A,{la},N,{lo},E,0.0,0.0,010324,,,A"))
        return "\r\n".join(out) + "\r\n"

    def _convert(self, src_name: str, dst_name: str, text: str) -> str:
        from typer.testing import CliRunner

        from strapdown.cli import app
        d = self.root / "convert"
        d.mkdir(exist_ok=True)
        (d / src_name).write_text(text)
        res = CliRunner().invoke(app, ["convert", str(d / src_name), str(d / dst_name)])
        assert res.exit_code == 0, res.output
        return (d / dst_name).read_text()

    @cached_property
    def cal_session(self) -> tuple[str, str]:
        sys.path.insert(0, str(TESTS / "calibration"))
        from test_session import simulate_session  # noqa: E402

        from strapdown.io.imu_csv import write_imu
        imu, doc = simulate_session(np.random.default_rng(3), fs=50.0, t_static=4.0)
        path = self.root / "cal_imu.csv"
        write_imu(imu, path)
        return path.read_text(), json.dumps(doc)

    @property
    def cal_imu(self) -> str:
        return self.cal_session[0]

    @property
    def cal_segments(self) -> str:
        return self.cal_session[1]

    @cached_property
    def calibration_toml(self) -> str:
        from typer.testing import CliRunner

        from strapdown.cli import app
        d = self.root / "calib"
        d.mkdir(exist_ok=True)
        (d / "imu.csv").write_text(self.cal_imu)
        (d / "seg.json").write_text(self.cal_segments)
        res = CliRunner().invoke(app, ["calibrate", "session", "--imu", str(d / "imu.csv"),
                                       "--segments", str(d / "seg.json"), "--out",
                                       str(d / "cal.toml")])
        assert res.exit_code == 0, res.output
        return (d / "cal.toml").read_text()

    @cached_property
    def block(self) -> tuple[str, str, str]:
        from strapdown.diagnostics.block import RedundantBlock
        from strapdown.motion.profile import Profile
        from strapdown.motion.segments import Accelerate, Hold, Start
        from strapdown.workflows.diagnose import write_block_imu
        prof = Profile(Start.from_deg(45.0, 7.0, 300.0, 0.0, 30.0),
                       [Hold(duration=3.0), Accelerate(speed=5.0, duration=3.0)], vehicle="car")
        t = prof.t_start + np.arange(int(prof.duration * 50) + 1) / 50.0
        inc = prof.imu_increments(t)
        rng = np.random.default_rng(7)
        gm = RedundantBlock.from_preset("cone6").simulate(
            inc[["dtheta_x", "dtheta_y", "dtheta_z"]].to_numpy(), 3.6e-6, rng)
        am = RedundantBlock.from_preset("two_triads").simulate(
            inc[["dv_x", "dv_y", "dv_z"]].to_numpy(), 3.3e-5, rng)
        path = self.root / "block.csv"
        write_block_imu(path, t, gm, am)
        return path.read_text(), BLOCK_TOML, prof.init_arg()

    @cached_property
    def mc_record(self) -> str:
        """``montecarlo.json`` of a valid one-run ensemble of the Monte Carlo scenario."""
        from typer.testing import CliRunner

        from strapdown.cli import app
        d = self.root / "mc"
        d.mkdir(exist_ok=True)
        (d / "mc.toml").write_text(MONTECARLO)
        res = CliRunner().invoke(app, ["montecarlo", str(d / "mc.toml"), "--out", str(d / "out"),
                                       "-n", "1", "--executor", "serial", "--json"])
        assert res.exit_code == 0, res.output
        return (d / "out" / "montecarlo.json").read_text()

    @property
    def block_imu(self) -> str:
        return self.block[0]

    @property
    def block_toml(self) -> str:
        return self.block[1]


def nmea(body: str) -> str:
    cs = 0
    for ch in body.encode("ascii"):
        cs ^= ch
    return f"${body}*{cs:02X}"
