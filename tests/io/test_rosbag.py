"""ROS bags written with rosbags's own writers, read back exactly."""
from __future__ import annotations

import numpy as np
import pytest

from strapdown.errors import InputError

rosbags = pytest.importorskip("rosbags")
from rosbags.rosbag1 import Writer as Writer1  # noqa: E402
from rosbags.rosbag2 import StoragePlugin, Writer as Writer2  # noqa: E402
from rosbags.typesys import Stores, get_typestore  # noqa: E402

from strapdown.io.rosbag import (list_rosbag_topics, read_rosbag_gnss,  # noqa: E402
                                 read_rosbag_imu)

T0 = 1_700_000_000
N = 50


def motion(k):
    """A known motion in FLU: rotation about z (up, i.e. a left turn), gravity on +z."""
    w = (0.01 * np.sin(0.1 * k), -0.02, 0.3 + 1e-3 * k)
    a = (0.5 * np.cos(0.2 * k), 0.1, 9.80665 + 0.01 * k)
    return w, a


def stamp(ts, k, dt=0.01):
    ns = T0 * 1_000_000_000 + int(round(k * dt * 1e9)) + 123
    return ts.types["builtin_interfaces/msg/Time"](sec=ns // 1_000_000_000,
                                                  nanosec=ns % 1_000_000_000), ns


def header(ts, k, dt=0.01, ros1=False):
    st, ns = stamp(ts, k, dt)
    H = ts.types["std_msgs/msg/Header"]
    return (H(seq=k, stamp=st, frame_id="imu") if ros1 else H(stamp=st, frame_id="imu")), ns


def imu_msg(ts, k, ros1):
    V = ts.types["geometry_msgs/msg/Vector3"]
    Q = ts.types["geometry_msgs/msg/Quaternion"]
    w, a = motion(k)
    h, ns = header(ts, k, ros1=ros1)
    z9 = np.zeros(9)
    return ts.types["sensor_msgs/msg/Imu"](
        header=h, orientation=Q(x=0.0, y=0.0, z=0.0, w=1.0), orientation_covariance=z9,
        angular_velocity=V(x=w[0], y=w[1], z=w[2]), angular_velocity_covariance=z9,
        linear_acceleration=V(x=a[0], y=a[1], z=a[2]), linear_acceleration_covariance=z9), ns


def fix_msg(ts, k, ros1, status=0):
    h, ns = header(ts, k, dt=1.0, ros1=ros1)
    S = ts.types["sensor_msgs/msg/NavSatStatus"]
    # ENU covariance: var_e = 4, var_n = 9, var_u = 16, cov_en = 1, cov_nu = 0.5, cov_eu = -0.25
    cov = np.array([4.0, 1.0, -0.25, 1.0, 9.0, 0.5, -0.25, 0.5, 16.0])
    return ts.types["sensor_msgs/msg/NavSatFix"](
        header=h, status=S(status=status, service=1), latitude=44.0 + 1e-5 * k,
        longitude=-76.5 - 2e-5 * k, altitude=90.0 + 0.1 * k, position_covariance=cov,
        position_covariance_type=3), ns


def twist_msg(ts, k, ros1):
    h, ns = header(ts, k, dt=1.0, ros1=ros1)
    V = ts.types["geometry_msgs/msg/Vector3"]
    tw = ts.types["geometry_msgs/msg/Twist"](linear=V(x=1.0 + k, y=2.0, z=0.5),
                                             angular=V(x=0.0, y=0.0, z=0.0))
    return ts.types["geometry_msgs/msg/TwistStamped"](header=h, twist=tw), ns


def write_bag(path, kind, topics):
    """topics: {name: (msgtype, [(msg, ns), ...])}."""
    ros1 = kind == "ros1"
    ts = get_typestore(Stores.ROS1_NOETIC if ros1 else Stores.ROS2_HUMBLE)
    if ros1:
        writer = Writer1(path)
    else:
        writer = Writer2(path, version=9, storage_plugin=StoragePlugin.MCAP if kind == "mcap"
                         else StoragePlugin.SQLITE3)
    with writer:
        for topic, (msgtype, make, n, *rest) in topics.items():
            conn = writer.add_connection(topic, msgtype, typestore=ts)
            for k in range(n):
                msg, ns = make(ts, k, ros1, *rest)
                data = ts.serialize_ros1(msg, msgtype) if ros1 else ts.serialize_cdr(msg,
                                                                                     msgtype)
                writer.write(conn, ns, data)
    return path


KINDS = ["ros1", "sqlite3", "mcap"]


def bag_path(tmp_path, kind):
    return tmp_path / ("b.bag" if kind == "ros1" else f"b_{kind}")


@pytest.mark.parametrize("kind", KINDS)
def test_imu_exact_and_flu_to_frd(tmp_path, kind):
    p = write_bag(bag_path(tmp_path, kind), kind,
                  {"/imu/data": ("sensor_msgs/msg/Imu", imu_msg, N)})
    assert list_rosbag_topics(p) == {"/imu/data": "sensor_msgs/msg/Imu"}
    imu = read_rosbag_imu(p)
    assert imu.kind == "rates" and len(imu) == N and imu.imu_axes == "FLU"
    ns = T0 * 1_000_000_000 + np.round(np.arange(N) * 0.01 * 1e9).astype(np.int64) + 123
    assert np.array_equal(imu.t, (ns // 10**9) + (ns % 10**9) * 1e-9)
    w = np.array([motion(k)[0] for k in range(N)])
    a = np.array([motion(k)[1] for k in range(N)])
    flip = np.array([1.0, -1.0, -1.0])                       # FLU -> FRD
    assert np.array_equal(imu.gyro, w * flip) and np.array_equal(imu.accel, a * flip)
    assert np.all(imu.accel[:, 2] < -9.8)                    # FRD: gravity reaction is up = -z
    raw = read_rosbag_imu(p, imu_axes="FRD")
    assert np.array_equal(raw.gyro, w)


@pytest.mark.parametrize("kind", ["ros1", "sqlite3"])
def test_gnss_enu_covariance_velocity_and_no_fix(tmp_path, kind):
    def fix(ts, k, ros1):
        return fix_msg(ts, k, ros1, status=-1 if k in (2, 5) else 0)
    p = write_bag(bag_path(tmp_path, kind), kind,
                  {"/fix": ("sensor_msgs/msg/NavSatFix", fix, 8),
                   "/vel": ("geometry_msgs/msg/TwistStamped", twist_msg, 6),
                   "/imu": ("sensor_msgs/msg/Imu", imu_msg, 3)})
    df = read_rosbag_gnss(p, velocity_topic="auto")
    keep = [k for k in range(8) if k not in (2, 5)]
    assert df.attrs["n_no_fix"] == 2 and len(df) == 6
    assert np.array_equal(df["lat"], [44.0 + 1e-5 * k for k in keep])
    assert np.array_equal(df["alt"], [90.0 + 0.1 * k for k in keep])
    assert np.all(df["sigma_n"] == 3.0) and np.all(df["sigma_e"] == 2.0)
    assert np.all(df["sigma_d"] == 4.0)
    assert np.all(df["cov_ne"] == 1.0) and np.all(df["cov_nd"] == -0.5)
    assert np.all(df["cov_ed"] == 0.25)
    # velocity ENU (1 + k, 2, 0.5) -> NED (2, 1 + k, -0.5); epochs 6, 7 have no twist
    assert np.array_equal(df["VN"].to_numpy()[:4], [2.0] * 4)
    assert np.array_equal(df["VE"].to_numpy()[:4], [1.0 + k for k in keep[:4]])
    assert np.all(df["VD"].to_numpy()[:4] == -0.5) and df["VN"].isna().sum() == 2
    assert df.attrs["n_no_velocity"] == 2 and df.attrs["time_origin"] is None
    assert list(df.columns[:9]) == ["lat", "lon", "alt", "sigma_n", "sigma_e", "sigma_d",
                                    "VN", "VE", "VD"]


def test_several_topics_need_the_option(tmp_path):
    p = write_bag(tmp_path / "two.bag", "ros1",
                  {"/imu/a": ("sensor_msgs/msg/Imu", imu_msg, 2),
                   "/imu/b": ("sensor_msgs/msg/Imu", imu_msg, 2)})
    with pytest.raises(InputError) as e:
        read_rosbag_imu(p)
    msg = str(e.value)
    assert "/imu/a" in msg and "/imu/b" in msg and "topic" in msg and "\n" not in msg
    assert len(read_rosbag_imu(p, topic="/imu/b")) == 2
    with pytest.raises(InputError, match="no sensor_msgs/msg/NavSatFix topic"):
        read_rosbag_gnss(p)


@pytest.mark.parametrize("kind", ["ros1", "sqlite3"])
def test_truncated_bag_one_line(tmp_path, kind):
    p = write_bag(bag_path(tmp_path, kind), kind,
                  {"/imu/data": ("sensor_msgs/msg/Imu", imu_msg, 400)})
    data = p if kind == "ros1" else next(p.glob("*.db3"))
    raw = data.read_bytes()
    data.write_bytes(raw[: len(raw) // 2])
    with pytest.raises(InputError) as e:
        read_rosbag_imu(p)
    msg = str(e.value)
    assert str(p) in msg and "\n" not in msg
    assert "message" in msg or "cannot open" in msg


def test_missing_bag(tmp_path):
    with pytest.raises(InputError, match="file not found"):
        read_rosbag_imu(tmp_path / "none.bag")


@pytest.mark.parametrize("kind", ["ros1", "sqlite3"])
def test_truncated_message_names_it(tmp_path, kind):
    ros1 = kind == "ros1"
    ts = get_typestore(Stores.ROS1_NOETIC if ros1 else Stores.ROS2_HUMBLE)
    p = bag_path(tmp_path, kind)
    writer = Writer1(p) if ros1 else Writer2(p, version=9)
    with writer:
        conn = writer.add_connection("/imu", "sensor_msgs/msg/Imu", typestore=ts)
        for k in range(5):
            msg, ns = imu_msg(ts, k, ros1)
            data = ts.serialize_ros1(msg, msg.__msgtype__) if ros1 else ts.serialize_cdr(
                msg, msg.__msgtype__)
            writer.write(conn, ns, data[:40] if k == 2 else data)    # message 3 cut short
    with pytest.raises(InputError) as e:
        read_rosbag_imu(p)
    msg = str(e.value)
    assert msg.startswith(str(p)) and "topic /imu, message 3" in msg and "\n" not in msg
