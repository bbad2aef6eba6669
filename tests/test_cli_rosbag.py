"""A ROS 2 bag of a simulated car drive (sensor_msgs/Imu in FLU, NavSatFix with its ENU
covariance, TwistStamped ENU velocity) through `strapdown navigate`, against the truth."""
from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from strapdown.cli import app

pytest.importorskip("rosbags", reason="rosbags not installed (extra 'formats')")
from rosbags.rosbag2 import StoragePlugin, Writer  # noqa: E402
from rosbags.typesys import Stores, get_typestore  # noqa: E402

runner = CliRunner()
ROOT = Path(__file__).resolve().parents[1]
T0 = 1_700_000_000            # ROS stamps: seconds since 1970


def _scenario(tmp_path):
    text = (ROOT / "examples" / "scenarios" / "car_drive.toml").read_text()
    text = re.sub(r'duration = "(60|90|120) s"', 'duration = "15 s"', text)
    text = text.replace('rate = "100 Hz"\n\n[trajectory]', 'rate = "100 Hz"\nkind = "rates"\n\n'
                        '[trajectory]', 1)
    text = re.sub(r"\[odometer\][^\[]*", "", text)
    text = re.sub(r"\[baro\][^\[]*", "", text)
    text = text.replace('outages = [["200 s", "230 s"]]', "outages = []")
    text = text.replace('lever_arm = ["0.5 m", "0 m", "-1.2 m"]', 'lever_arm = ["0 m", "0 m", "0 m"]')
    (tmp_path / "car.toml").write_text(text)
    res = runner.invoke(app, ["simulate", str(tmp_path / "car.toml"), "--out",
                              str(tmp_path / "sim")])
    assert res.exit_code == 0, res.output
    return tmp_path / "sim"


def _write_bag(path, imu: pd.DataFrame, gnss: pd.DataFrame) -> None:
    ts = get_typestore(Stores.ROS2_HUMBLE)
    T = ts.types
    frd_to_flu = np.diag([1.0, -1.0, -1.0])

    def header(t):
        ns = T0 * 1_000_000_000 + int(round(t * 1e9))
        return T["std_msgs/msg/Header"](stamp=T["builtin_interfaces/msg/Time"](
            sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000), frame_id="base_link"), ns

    with Writer(path, version=9, storage_plugin=StoragePlugin.SQLITE3) as w:
        c_imu = w.add_connection("/imu/data", "sensor_msgs/msg/Imu", typestore=ts)
        c_fix = w.add_connection("/fix", "sensor_msgs/msg/NavSatFix", typestore=ts)
        c_vel = w.add_connection("/vel", "geometry_msgs/msg/TwistStamped", typestore=ts)
        V, Q, z9 = T["geometry_msgs/msg/Vector3"], T["geometry_msgs/msg/Quaternion"], np.zeros(9)
        gyro = imu[["gyro_x", "gyro_y", "gyro_z"]].to_numpy() @ frd_to_flu
        accel = imu[["accel_x", "accel_y", "accel_z"]].to_numpy() @ frd_to_flu
        for t, g, a in zip(imu.index.to_numpy(float), gyro, accel):
            h, ns = header(t)
            msg = T["sensor_msgs/msg/Imu"](
                header=h, orientation=Q(x=0.0, y=0.0, z=0.0, w=1.0), orientation_covariance=z9,
                angular_velocity=V(x=g[0], y=g[1], z=g[2]), angular_velocity_covariance=z9,
                linear_acceleration=V(x=a[0], y=a[1], z=a[2]),
                linear_acceleration_covariance=z9)
            w.write(c_imu, ns, ts.serialize_cdr(msg, "sensor_msgs/msg/Imu"))
        for t, r in gnss.iterrows():
            h, ns = header(float(t))
            cov = np.diag([r["sigma_e"] ** 2, r["sigma_n"] ** 2, r["sigma_d"] ** 2]).ravel()
            fix = T["sensor_msgs/msg/NavSatFix"](
                header=h, status=T["sensor_msgs/msg/NavSatStatus"](status=0, service=1),
                latitude=r["lat"], longitude=r["lon"], altitude=r["alt"],
                position_covariance=cov, position_covariance_type=2)
            w.write(c_fix, ns, ts.serialize_cdr(fix, "sensor_msgs/msg/NavSatFix"))
            tw = T["geometry_msgs/msg/Twist"](linear=V(x=r["VE"], y=r["VN"], z=-r["VD"]),
                                             angular=V(x=0.0, y=0.0, z=0.0))
            vel = T["geometry_msgs/msg/TwistStamped"](header=h, twist=tw)
            w.write(c_vel, ns, ts.serialize_cdr(vel, "geometry_msgs/msg/TwistStamped"))


def test_rosbag_drive_end_to_end(tmp_path):
    sim = _scenario(tmp_path)
    imu = pd.read_csv(sim / "imu.csv", comment="#").set_index("t")
    gnss = pd.read_csv(sim / "gnss.csv", comment="#").set_index("t")
    _write_bag(tmp_path / "drive", imu, gnss)
    truth = pd.read_csv(sim / "truth.csv", comment="#")
    truth["t"] += T0
    truth.to_csv(tmp_path / "truth.csv", index=False)
    args = ["navigate", "--imu", str(tmp_path / "drive"), "--gnss", str(tmp_path / "drive"),
            "--out", str(tmp_path / "nav.csv"), "--truth", str(tmp_path / "truth.csv"),
            "--json"]
    # TwistStamped carries no covariance: the error says how to give the velocity sigma
    res = runner.invoke(app, args)
    assert res.exit_code == 2 and "gnss_sigma_velocity" in res.output
    (tmp_path / "nav.toml").write_text('[integration]\ngnss_sigma_velocity = "0.05 m/s"\n')
    res = runner.invoke(app, args + ["--config", str(tmp_path / "nav.toml")])
    assert res.exit_code == 0, res.output
    s = json.loads(res.stdout)
    assert s["samples"] == len(imu) and s["gnss_epochs"] == len(gnss)
    assert s["gnss_velocity"] is True
    assert s["metrics"]["pos_horizontal_m"]["rms"] < 2.0, s["metrics"]
    assert s["health"]["status"] in ("ok", "degraded"), s["health"]["reasons"]
