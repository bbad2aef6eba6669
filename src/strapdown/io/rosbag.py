"""ROS 1 and ROS 2 bags: ``sensor_msgs/Imu`` -> :class:`ImuData`, ``NavSatFix`` -> GNSS fixes.

Reading goes through the `rosbags <https://gitlab.com/ternaris/rosbags>`_
library (pure Python, no ROS installation; an optional dependency, imported
when first needed: ``pip install 'strapdown[formats]'``). Accepted paths:
a ROS 1 ``.bag`` file, a ROS 2 bag directory (``metadata.yaml`` with sqlite3
``.db3`` or ``.mcap`` storage), or a ``.db3``/``.mcap`` file inside such a
directory.

IMU (:func:`read_rosbag_imu`)
    ``sensor_msgs/Imu``: ``angular_velocity`` [rad/s] and
    ``linear_acceleration`` [m/s², specific force] of the message frame, time
    ``header.stamp`` (``sec + nanosec 1e-9`` [s], float64: ~0.2 µs resolution
    at present unix times) or, with ``stamp="bag"``, the bag's receive time.
    ROS body frames are x forward, y left, z up (REP-103), so ``imu_axes``
    defaults to ``"FLU"`` and the data are rotated to FRD with
    :func:`strapdown.io.axes.mat_from_axes`: ``vec_frd = mat_bs vec_flu``,
    ``mat_bs = diag(1, -1, -1)``. ``orientation`` is ignored.
GNSS (:func:`read_rosbag_gnss`)
    ``sensor_msgs/NavSatFix``: ``latitude, longitude`` [deg], ``altitude`` [m,
    above the WGS-84 ellipsoid], ``status.status`` (-1 no fix, 0 fix, 1 SBAS,
    2 GBAS), ``position_covariance`` (3x3 row-major [m²] in **ENU**, REP-145)
    with ``position_covariance_type`` (0 unknown, 1 approximated, 2 diagonal
    known, 3 known). Epochs with status -1 are dropped and counted
    (``attrs["n_no_fix"]``). The covariance is rotated to NED,
    ``C_ned = T C_enu T^T`` with ``T = [[0, 1, 0], [1, 0, 0], [0, 0, -1]]``,
    giving ``sigma_n = sqrt(C_enu[1, 1])``, ``sigma_e = sqrt(C_enu[0, 0])``,
    ``sigma_d = sqrt(C_enu[2, 2])`` and the NED cross terms ``cov_ne, cov_nd,
    cov_ed`` [m²] (``cov_nd = -C_enu[1, 2]``, ``cov_ed = -C_enu[0, 2]``).
    Epochs without a usable covariance (type 0 or a variance <= 0) get NaN σ
    (``attrs["n_no_covariance"]``); if no epoch has one, the σ columns are
    left out. An optional velocity topic, ``geometry_msgs/TwistStamped`` or
    ``TwistWithCovarianceStamped`` with ``linear`` in ENU axes (as published
    by ``nmea_navsat_driver``'s ``vel`` topic), gives ``VN = y, VE = x,
    VD = -z`` [m/s] (and ``sigma_vn, sigma_ve, sigma_vd`` from the twist
    covariance) at the fix with the nearest time within
    ``velocity_tolerance``; fixes without one get NaN velocity.

Time: ROS stamps are the system clock (UTC unix seconds, not the GPS scale),
so ``attrs["time_origin"]`` is None and ``attrs["time_system"]`` is ``"ROS"``;
IMU and GNSS data read from one bag share that time axis.

Topics: with ``topic=None`` the only topic of the message type is used; no
topic or several of the type give an :class:`~strapdown.errors.InputError`
listing the topics and naming the option ``topic``. Every problem (missing
or unreadable bag, truncated data, a message that cannot be decoded,
non-increasing stamps) is a one-line InputError naming the bag and, where it
applies, the topic and the message number (1-based, in time order).
"""
from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from strapdown.errors import InputError
from strapdown.io.axes import mat_from_axes, normalize_axes
from strapdown.io.imu_csv import ImuData

__all__ = ["IMU_TYPE", "NAVSATFIX_TYPE", "TWIST_TYPES", "list_rosbag_topics",
           "read_rosbag_imu", "read_rosbag_gnss"]

IMU_TYPE = "sensor_msgs/msg/Imu"
NAVSATFIX_TYPE = "sensor_msgs/msg/NavSatFix"
TWIST_TYPES = ("geometry_msgs/msg/TwistStamped", "geometry_msgs/msg/TwistWithCovarianceStamped")
_INSTALL = "pip install 'strapdown[formats]'"


# ---------------------------------------------------------------------- access
def _rosbags():
    try:
        from rosbags.highlevel import AnyReader
        from rosbags.typesys import Stores, get_typestore
    except ImportError:
        raise InputError(f"reading ROS bags needs the rosbags package: {_INSTALL}") from None
    return AnyReader, Stores, get_typestore


def _bag_path(path: str | os.PathLike) -> tuple[Path, str]:
    name = os.fspath(path)
    p = Path(name)
    if not p.exists():
        raise InputError("file not found (expected a ROS 1 .bag file or a ROS 2 bag "
                         "directory)", file=name)
    if p.is_file() and p.suffix in (".db3", ".mcap") and (p.parent / "metadata.yaml").is_file():
        p = p.parent
    if p.is_dir() and not (p / "metadata.yaml").is_file():
        raise InputError("directory without metadata.yaml: not a ROS 2 bag", file=name)
    return p, name


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__


class _Bag:
    """An open bag (context manager) with errors turned into InputError."""

    def __init__(self, path: str | os.PathLike) -> None:
        any_reader, stores, get_typestore = _rosbags()
        self.path, self.name = _bag_path(path)
        store = getattr(stores, "LATEST", stores.ROS2_HUMBLE)
        self._reader = any_reader([self.path], default_typestore=get_typestore(store))

    def __enter__(self) -> _Bag:
        try:
            self._reader.open()
        except Exception as exc:  # rosbags raises several unrelated error classes
            raise InputError(f"cannot open the bag: {_one_line(exc)}", file=self.name) from None
        return self

    def __exit__(self, *exc: Any) -> None:
        try:
            self._reader.close()
        except Exception:        # pragma: no cover - closing a half-read bag
            pass

    def topics(self) -> dict[str, str]:
        return {c.topic: c.msgtype for c in self._reader.connections}

    def pick(self, topic: str | None, types: tuple[str, ...], option: str = "topic") -> str:
        found = self.topics()
        what = " or ".join(types)
        if topic is not None:
            if topic not in found:
                listing = ", ".join(f"{k} ({v})" for k, v in sorted(found.items())) or "none"
                raise InputError(f"topic '{topic}' not in the bag; topics: {listing}",
                                 file=self.name, column=option)
            if found[topic] not in types:
                raise InputError(f"topic '{topic}' has type {found[topic]}; expected {what}",
                                 file=self.name, column=option)
            return topic
        match = sorted(k for k, v in found.items() if v in types)
        if len(match) == 1:
            return match[0]
        if not match:
            listing = ", ".join(f"{k} ({v})" for k, v in sorted(found.items())) or "none"
            raise InputError(f"no {what} topic in the bag; topics: {listing}", file=self.name,
                             column=option)
        raise InputError(f"several {what} topics: {', '.join(match)}; choose one with the "
                         f"option {option}=...", file=self.name, column=option)

    def messages(self, topic: str):
        """``(k, bag_time_ns, msg)`` of a topic, k 1-based."""
        conns = [c for c in self._reader.connections if c.topic == topic]
        k = 1                                   # number of the message being read
        try:
            for conn, stamp_ns, raw in self._reader.messages(connections=conns):
                msg = self._reader.deserialize(raw, conn.msgtype)
                yield k, stamp_ns, msg
                k += 1
        except InputError:
            raise
        except Exception as exc:
            raise InputError(f"topic {topic}, message {k}: cannot read "
                             f"({_one_line(exc)}); truncated or corrupt bag?",
                             file=self.name) from None


def _stamp(msg: Any, bag_ns: int, stamp: str) -> float:
    if stamp == "bag":
        return bag_ns * 1e-9
    s = msg.header.stamp
    return s.sec + s.nanosec * 1e-9


def _check_time(t: np.ndarray, name: str, topic: str, stamp: str) -> None:
    if t.size == 0:
        raise InputError(f"topic {topic} has no messages", file=name)
    bad = np.flatnonzero(~(np.diff(t) > 0.0))
    if bad.size:
        k = int(bad[0]) + 2
        what = "duplicated" if t[k - 1] == t[k - 2] else "decreasing"
        hint = " (try stamp='bag')" if stamp == "header" else ""
        raise InputError(f"topic {topic}, message {k}: {what} time {t[k - 1]!r} s after "
                         f"{t[k - 2]!r} s; stamps must strictly increase{hint}", file=name)


def _check_stamp(stamp: str) -> None:
    if stamp not in ("header", "bag"):
        raise InputError(f"stamp must be 'header' or 'bag', got {stamp!r}", column="stamp")


# ---------------------------------------------------------------------- API
def list_rosbag_topics(path: str | os.PathLike) -> dict[str, str]:
    """Topics of a bag and their message types (``"sensor_msgs/msg/Imu"`` form).

    Raises
    ------
    InputError
        Missing rosbags, missing or unreadable bag.
    """
    with _Bag(path) as bag:
        return dict(sorted(bag.topics().items()))


def read_rosbag_imu(path: str | os.PathLike, topic: str | None = None, *,
                    imu_axes: str = "FLU", stamp: str = "header") -> ImuData:
    """Read ``sensor_msgs/Imu`` messages as FRD rates.

    Parameters
    ----------
    path
        ROS 1 ``.bag`` or ROS 2 bag directory.
    topic
        IMU topic; default the only ``sensor_msgs/Imu`` topic.
    imu_axes
        Axes of the message frame (module notes): ``"FLU"`` (REP-103, default),
        ``"FRD"``, ``"RFU"`` ...
    stamp
        ``"header"`` (``header.stamp``) or ``"bag"`` (receive time).

    Returns
    -------
    ImuData
        ``kind="rates"``, ``gyro`` [rad/s], ``accel`` [m/s²] in FRD,
        ``imu_axes`` as given, ``source`` the bag.

    Raises
    ------
    InputError
        Module notes (*Topics*, errors).
    """
    _check_stamp(stamp)
    mat_bs = mat_from_axes(imu_axes)
    with _Bag(path) as bag:
        topic = bag.pick(topic, (IMU_TYPE,))
        t, rows = [], []
        for _, ns, m in bag.messages(topic):
            w, a = m.angular_velocity, m.linear_acceleration
            t.append(_stamp(m, ns, stamp))
            rows.append((w.x, w.y, w.z, a.x, a.y, a.z))
    t = np.asarray(t, dtype=np.float64)
    _check_time(t, bag.name, topic, stamp)
    v = np.asarray(rows, dtype=np.float64).reshape(-1, 6)
    bad = np.flatnonzero(~np.all(np.isfinite(v), axis=1))
    if bad.size:
        raise InputError(f"topic {topic}, message {int(bad[0]) + 1}: non-finite angular "
                         "velocity or linear acceleration", file=bag.name)
    return ImuData(t=t, kind="rates", gyro=v[:, :3] @ mat_bs.T, accel=v[:, 3:] @ mat_bs.T,
                   source=bag.name, imu_axes=normalize_axes(imu_axes))


def read_rosbag_gnss(path: str | os.PathLike, topic: str | None = None, *,
                     velocity_topic: str | None = None, velocity_tolerance: float = 0.005,
                     stamp: str = "header") -> pd.DataFrame:
    """Read ``sensor_msgs/NavSatFix`` messages into a GNSS fix frame.

    Parameters
    ----------
    path
        ROS 1 ``.bag`` or ROS 2 bag directory.
    topic
        Fix topic; default the only ``NavSatFix`` topic.
    velocity_topic
        Optional ``TwistStamped``/``TwistWithCovarianceStamped`` topic with the
        ENU velocity; ``"auto"`` takes the only such topic; None (default)
        reads no velocity.
    velocity_tolerance
        Largest time difference [s] between a fix and its velocity message.
    stamp
        ``"header"`` or ``"bag"`` (as :func:`read_rosbag_imu`).

    Returns
    -------
    pandas.DataFrame
        Index ``t`` [s]; ``lat, lon`` [deg], ``alt`` [m]; ``sigma_n, sigma_e,
        sigma_d`` [m] and ``cov_ne, cov_nd, cov_ed`` [m²] (module notes);
        ``VN, VE, VD`` [m/s] (and ``sigma_vn, sigma_ve, sigma_vd``) with a
        velocity topic; ``status`` and ``service`` (int). ``attrs``:
        ``source``, ``topic``, ``velocity_topic``, ``time_origin`` (None),
        ``time_system`` (``"ROS"``), ``n_no_fix``, ``n_no_covariance``,
        ``n_no_velocity``.

    Raises
    ------
    InputError
        Module notes; also when no epoch has a fix.
    """
    _check_stamp(stamp)
    with _Bag(path) as bag:
        topic = bag.pick(topic, (NAVSATFIX_TYPE,))
        vtopic = None
        if velocity_topic is not None:
            vtopic = bag.pick(None if velocity_topic == "auto" else velocity_topic, TWIST_TYPES,
                              "velocity_topic")
        t, rows, cov = [], [], []
        for _, ns, m in bag.messages(topic):
            t.append(_stamp(m, ns, stamp))
            rows.append((m.latitude, m.longitude, m.altitude, m.status.status, m.status.service,
                         m.position_covariance_type))
            cov.append(np.asarray(m.position_covariance, dtype=np.float64))
        vt, vel = [], []
        if vtopic is not None:
            for _, ns, m in bag.messages(vtopic):
                if hasattr(m, "twist") and hasattr(m.twist, "twist"):   # with covariance
                    lin, c = m.twist.twist.linear, np.asarray(m.twist.covariance, np.float64)
                    var = (c[7], c[0], c[14])
                else:
                    lin, var = m.twist.linear, (np.nan, np.nan, np.nan)
                vt.append(_stamp(m, ns, stamp))
                vel.append((lin.y, lin.x, -lin.z, *var))
    name = bag.name
    t = np.asarray(t, dtype=np.float64)
    _check_time(t, name, topic, stamp)
    v = np.asarray(rows, dtype=np.float64)
    c_enu = np.asarray(cov, dtype=np.float64).reshape(-1, 3, 3)
    fix = v[:, 3] >= 0
    n_no_fix = int((~fix).sum())
    if not fix.any():
        raise InputError(f"topic {topic}: no epoch with a fix (all {t.size} have status -1)",
                         file=name)
    t, v, c_enu = t[fix], v[fix], c_enu[fix]
    out = {"lat": v[:, 0], "lon": v[:, 1], "alt": v[:, 2]}
    diag = c_enu[:, [1, 0, 2], [1, 0, 2]]                        # N, E, D variances
    usable = (v[:, 5] > 0) & np.all(diag > 0, axis=1) & np.all(np.isfinite(c_enu), axis=(1, 2))
    if usable.any():
        sig = np.where(usable[:, None], np.sqrt(np.where(diag > 0, diag, 1.0)), np.nan)
        out.update(sigma_n=sig[:, 0], sigma_e=sig[:, 1], sigma_d=sig[:, 2])
        cross = np.stack([c_enu[:, 1, 0], -c_enu[:, 1, 2], -c_enu[:, 0, 2]], axis=1)
        cross = np.where(usable[:, None], cross, np.nan)
        out.update(cov_ne=cross[:, 0], cov_nd=cross[:, 1], cov_ed=cross[:, 2])
    n_no_vel = 0
    if vtopic is not None:
        vt = np.asarray(vt, dtype=np.float64)
        _check_time(vt, name, vtopic, stamp)
        w = np.asarray(vel, dtype=np.float64).reshape(-1, 6)
        j = np.clip(np.searchsorted(vt, t), 1, vt.size - 1) if vt.size > 1 else np.zeros(
            t.size, dtype=np.int64)
        if vt.size > 1:
            j = np.where(np.abs(vt[j - 1] - t) <= np.abs(vt[j] - t), j - 1, j)
        ok = np.abs(vt[j] - t) <= velocity_tolerance
        n_no_vel = int((~ok).sum())
        pick = np.where(ok[:, None], w[j], np.nan)
        out.update(VN=pick[:, 0], VE=pick[:, 1], VD=pick[:, 2])
        var = pick[:, 3:]
        if np.any(var > 0):
            out.update(zip(("sigma_vn", "sigma_ve", "sigma_vd"),
                           np.where(var > 0, np.sqrt(np.where(var > 0, var, 1.0)), np.nan).T))
    order = ("lat", "lon", "alt", "sigma_n", "sigma_e", "sigma_d", "VN", "VE", "VD", "sigma_vn",
             "sigma_ve", "sigma_vd", "cov_ne", "cov_nd", "cov_ed")
    frame = pd.DataFrame({c: out[c] for c in order if c in out}, index=pd.Index(t, name="t"))
    frame["status"] = v[:, 3].astype(np.int64)
    frame["service"] = v[:, 4].astype(np.int64)
    frame.attrs.update(source=name, topic=topic, velocity_topic=vtopic, time_origin=None,
                       time_system="ROS", n_no_fix=n_no_fix,
                       n_no_covariance=int((~usable).sum()), n_no_velocity=n_no_vel)
    return frame
