"""Conversions to and from the DataFrames of pyins 1.0 (``pip install python-ins``).

pyins (Nikolay Mayorov, https://github.com/nmayorov/pyins) works on pandas
frames indexed by time [s] (index name ``time``); its conventions, checked in
its 1.0 source (``pyins/__init__.py``, ``pyins/transform.py``,
``pyins/strapdown.py``, ``pyins/sim.py``), are:

* navigation frame NED; the body frame b is the IMU frame, with
  ``mat_nb = Rotation.from_euler("xyz", [roll, pitch, heading])`` (scipy's
  lower case = extrinsic x, y, z rotations, i.e. ``Rz(heading) Ry(pitch)
  Rx(roll)``) -- the same matrix as ours, so the body axes are FRD, the angles
  need no change, only the heading range: pyins returns (-180, 180] deg,
  our trajectories [0, 360) deg;
* ``Trajectory``: ``lat, lon`` [deg], ``alt`` [m], ``VN, VE, VD`` [m/s],
  ``roll, pitch, heading`` [deg] (ours adds ``q_w, q_x, q_y, q_z``);
* ``Imu``: ``gyro_x, gyro_y, gyro_z, accel_x, accel_y, accel_z`` holding
  rates [rad/s, m/s²] (``sensor_type="rate"``) or increments over the
  interval ending at the row's time [rad, m/s] (``sensor_type="increment"``;
  the first row is a "before" sample: ``pyins.sim.generate_imu`` duplicates
  the first increment there) -- the sensor type is not stored in the frame;
* ``Increments`` (from ``pyins.strapdown.compute_increments_from_imu``):
  ``dt`` [s], ``theta_x, theta_y, theta_z`` [rad] and ``dv_x, dv_y, dv_z``
  [m/s], one row fewer than the Imu frame. These are *compensated*
  increments (coning, sculling and rotation terms added), not the sensor integrals
  ``Δθ_k = ∫ω dt``, ``Δv_k = ∫f dt`` that :class:`~strapdown.io.imu_csv.ImuData`
  holds.

:func:`imu_from_pyins` inverts that compensation with
:func:`strapdown.io.pyins_increments.increments_from_pyins` (the equations and the
iteration are there).
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from strapdown.errors import InputError
from strapdown.io.imu_csv import ImuData
from strapdown.io.pyins_increments import (PYINS_INCREMENT_COLUMNS, _time, _values,
                                           increments_from_pyins)
from strapdown.rotation import quat_from_rph

__all__ = ["PYINS_TRAJECTORY_COLUMNS", "PYINS_IMU_COLUMNS",
           "imu_from_pyins", "imu_to_pyins", "trajectory_from_pyins", "trajectory_to_pyins"]

#: Columns of a pyins Trajectory.
PYINS_TRAJECTORY_COLUMNS = ("lat", "lon", "alt", "VN", "VE", "VD", "roll", "pitch", "heading")
#: Columns of a pyins Imu frame (rates or increments).
PYINS_IMU_COLUMNS = ("gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y", "accel_z")

_SENSOR = {"rate": "rates", "increment": "increments"}


def imu_from_pyins(df: pd.DataFrame, sensor_type: str | None = None) -> ImuData:
    """A pyins Imu or Increments frame as :class:`ImuData` (FRD).

    Parameters
    ----------
    df
        pyins ``Imu`` (``gyro_x .. accel_z``, time index) or ``Increments``
        (``dt, theta_x .. dv_z``, time index = end of each increment).
    sensor_type
        For an Imu frame: ``"rate"`` or ``"increment"`` (pyins does not store
        it); default ``df.attrs["sensor_type"]``, else ``"rate"`` (pyins's
        default). Ignored for Increments frames.

    Returns
    -------
    ImuData
        ``kind="rates"`` or ``"increments"``. From an Imu frame the values are
        copied (the increments' first row is pyins's "before" sample, our unused
        row 0). From an Increments frame the compensation is inverted (module
        notes) and a row 0 of zeros is prepended at ``t_1 - dt_1`` (``dt_1``:
        the ``dt`` column, else the first time step):
        :func:`~strapdown.io.pyins_increments.increments_from_pyins`.

    Raises
    ------
    InputError
        Neither column set, missing, non-finite or non-increasing values (naming
        the row, 1-based, and the column), an unknown sensor type.
    """
    if all(c in df.columns for c in PYINS_INCREMENT_COLUMNS[1:]):
        t, dth, dvel = increments_from_pyins(df)
        return ImuData(t=t, kind="increments", gyro=dth, accel=dvel, source="pyins")
    if all(c in df.columns for c in PYINS_IMU_COLUMNS):
        what = "pyins Imu frame"
        st = sensor_type or df.attrs.get("sensor_type") or "rate"
        if st not in _SENSOR:
            raise InputError(f"sensor_type must be 'rate' or 'increment', got {st!r}",
                             column="sensor_type")
        t = _time(df, what)
        v = _values(df, PYINS_IMU_COLUMNS, what)
        return ImuData(t=t, kind=_SENSOR[st], gyro=v[:, :3], accel=v[:, 3:], source="pyins")
    raise InputError("not a pyins IMU frame: expected columns "
                     f"{', '.join(PYINS_IMU_COLUMNS)} (Imu) or "
                     f"{', '.join(PYINS_INCREMENT_COLUMNS)} (Increments); found "
                     f"{', '.join(map(str, df.columns))}", column="gyro_x")


def imu_to_pyins(imu: ImuData, kind: str | None = None) -> pd.DataFrame:
    """:class:`ImuData` as a pyins Imu frame or, with ``kind="increments"``, Increments.

    Parameters
    ----------
    imu
        FRD rates or increments.
    kind
        None or ``"imu"``: the pyins ``Imu`` frame (``gyro_x .. accel_z``, index
        ``time``) holding the data as they are, with ``attrs["sensor_type"]``
        ``"rate"`` or ``"increment"``; for increments row 0 (unused here) is
        replaced by a copy of row 1, pyins's "before" sample. ``"increments"``:
        pyins's ``Increments`` frame from
        ``pyins.strapdown.compute_increments_from_imu`` (needs pyins).

    Returns
    -------
    pandas.DataFrame
    """
    sensor = "rate" if imu.kind == "rates" else "increment"
    gyro, accel = imu.gyro.copy(), imu.accel.copy()
    if sensor == "increment" and len(imu) >= 2:
        gyro[0], accel[0] = gyro[1], accel[1]
    frame = pd.DataFrame(np.hstack((gyro, accel)), columns=list(PYINS_IMU_COLUMNS),
                         index=pd.Index(imu.t.copy(), name="time"))
    frame.attrs["sensor_type"] = sensor
    if kind in (None, "imu"):
        return frame
    if kind != "increments":
        raise InputError(f"kind must be None, 'imu' or 'increments', got {kind!r}",
                         column="kind")
    try:
        from pyins.strapdown import compute_increments_from_imu
    except ImportError:
        raise InputError("kind='increments' needs pyins: pip install python-ins") from None
    return compute_increments_from_imu(frame, sensor)


def trajectory_from_pyins(df: pd.DataFrame) -> pd.DataFrame:
    """A pyins Trajectory as our trajectory frame.

    Index ``t`` [s]; ``lat, lon, alt, VN, VE, VD, roll, pitch`` as they are,
    ``heading`` reduced to [0, 360) deg, ``q_w, q_x, q_y, q_z`` = ``q_nb`` of
    ``Rz(heading) Ry(pitch) Rx(roll)``; other columns follow unchanged.

    Raises
    ------
    InputError
        Missing or non-finite state columns, non-increasing time, latitude or
        pitch outside [-90, 90] deg (naming the row and column).
    """
    what = "pyins Trajectory"
    t = _time(df, what)
    v = _values(df, PYINS_TRAJECTORY_COLUMNS, what)
    for j, c in ((0, "lat"), (7, "pitch")):
        bad = np.flatnonzero(np.abs(v[:, j]) > 90.0)
        if bad.size:
            raise InputError(f"{what}, row {int(bad[0]) + 1}: {c} = {float(v[bad[0], j])!r} deg is "
                             "outside [-90, 90] deg", column=c)
    out = pd.DataFrame(v, columns=list(PYINS_TRAJECTORY_COLUMNS), index=pd.Index(t, name="t"))
    h = np.mod(v[:, 8], 360.0)
    out["heading"] = np.where(h >= 360.0, 0.0, h)
    q = quat_from_rph(*np.radians(v[:, 6:9]).T)
    for j, c in enumerate(("q_w", "q_x", "q_y", "q_z")):
        out[c] = q[:, j]
    for c in df.columns:
        if c not in out.columns and c != "time":
            out[c] = df[c].to_numpy()
    return out


def trajectory_to_pyins(df: pd.DataFrame) -> pd.DataFrame:
    """Our trajectory frame as a pyins Trajectory (index ``time``, heading in
    [-180, 180) deg, no quaternion columns).

    Raises
    ------
    InputError
        Missing or non-finite state columns, non-increasing time.
    """
    what = "trajectory frame"
    t = np.asarray(df["t"] if "t" in df.columns else df.index, dtype=np.float64)
    _time(pd.DataFrame(index=t), what)
    v = _values(df, PYINS_TRAJECTORY_COLUMNS, what)
    out = pd.DataFrame(v, columns=list(PYINS_TRAJECTORY_COLUMNS),
                       index=pd.Index(t, name="time"))
    out["heading"] = np.mod(v[:, 8] + 180.0, 360.0) - 180.0
    return out
