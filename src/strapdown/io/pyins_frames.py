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
  increments, not the sensor integrals ``Δθ_k = ∫ω dt``, ``Δv_k = ∫f dt``
  that :class:`~strapdown.io.imu_csv.ImuData` holds. For increment sensors
  (Savage 1998, parts 1-2, the two-sample forms)::

      theta_k = Δθ_k + Δθ_{k-1} × Δθ_k / 12                          (coning)
      dv_k    = Δv_k + (Δθ_{k-1} × Δv_k + Δv_{k-1} × Δθ_k) / 12       (sculling)
                     + Δθ_k × Δv_k / 2                               (rotation)

:func:`imu_from_pyins` inverts these equations for the whole sequence by
fixed-point (Jacobi) iteration -- each sweep contracts the error by about
``|Δθ| (1/12 + 1/12 + 1/2)``, so 4-6 sweeps reach round-off for any real
IMU -- taking the "before" sample equal to the first one (pyins's
convention, for which the first cross products vanish); the result fed back
to ``compute_increments_from_imu(..., "increment")`` reproduces ``theta`` and
``dv`` to round-off. Increments that pyins computed from *rate* sensors are
inverted with the same equations (the raw increments returned then reproduce
the compensated ones, which is what a navigator needs).
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from strapdown.errors import InputError
from strapdown.io.imu_csv import ImuData
from strapdown.rotation import quat_from_rph

__all__ = ["PYINS_TRAJECTORY_COLUMNS", "PYINS_IMU_COLUMNS", "PYINS_INCREMENT_COLUMNS",
           "imu_from_pyins", "imu_to_pyins", "trajectory_from_pyins", "trajectory_to_pyins"]

#: Columns of a pyins Trajectory.
PYINS_TRAJECTORY_COLUMNS = ("lat", "lon", "alt", "VN", "VE", "VD", "roll", "pitch", "heading")
#: Columns of a pyins Imu frame (rates or increments).
PYINS_IMU_COLUMNS = ("gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y", "accel_z")
#: Columns of a pyins Increments frame.
PYINS_INCREMENT_COLUMNS = ("dt", "theta_x", "theta_y", "theta_z", "dv_x", "dv_y", "dv_z")

_SENSOR = {"rate": "rates", "increment": "increments"}
_MAX_SWEEPS = 100


def _time(df: pd.DataFrame, what: str) -> np.ndarray:
    t = np.asarray(df["time"] if "time" in df.columns else df.index, dtype=np.float64)
    bad = np.flatnonzero(~np.isfinite(t))
    if bad.size:
        raise InputError(f"{what}, row {int(bad[0]) + 1}: time {float(t[bad[0]])!r} is not finite",
                         column="time")
    bad = np.flatnonzero(~(np.diff(t) > 0))
    if bad.size:
        k = int(bad[0]) + 1
        raise InputError(f"{what}, row {k + 1}: time {float(t[k])!r} s does not increase (previous "
                         f"{float(t[k - 1])!r} s)", column="time")
    return t


def _values(df: pd.DataFrame, cols: tuple[str, ...], what: str) -> np.ndarray:
    missing = [c for c in cols if c not in df.columns]
    if missing:
        raise InputError(f"{what}: missing column '{missing[0]}'; expected "
                         f"{', '.join(cols)}", column=missing[0])
    v = np.asarray(df[list(cols)].to_numpy(dtype=np.float64))
    bad = np.argwhere(~np.isfinite(v))
    if bad.size:
        r, c = bad[0]
        raise InputError(f"{what}, row {int(r) + 1}: {cols[c]} = {float(v[r, c])!r} is not finite",
                         column=cols[c])
    return v


def _previous(x: np.ndarray) -> np.ndarray:
    """``x_{k-1}`` with the "before" sample ``x_0`` taken equal to ``x_1``."""
    return np.concatenate((x[:1], x[:-1]))


def _fixed_point(x0: np.ndarray, step) -> np.ndarray | None:
    """Iterate ``x = step(x)`` from ``x0`` to round-off (None if it diverges)."""
    scale = 1e-300 + np.abs(x0).max()
    x, last = x0.copy(), np.inf
    for _ in range(_MAX_SWEEPS):
        new = step(x)
        change = float(np.abs(new - x).max())
        x = new
        if change <= 2e-16 * scale or (change >= last and change <= 1e-13 * scale):
            return x
        last = change
    return None


def _invert_compensation(theta: np.ndarray, dv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Raw increments ``(Δθ, Δv)`` from pyins's compensated ``(theta, dv)`` (module notes)."""
    x = _fixed_point(theta, lambda x: theta - np.cross(_previous(x), x) / 12.0)
    if x is None:
        raise InputError("pyins increments: the coning inversion does not converge (angle "
                         "increments of about 1 rad or more per sample?)", column="theta_x")
    px = _previous(x)
    v = _fixed_point(dv, lambda v: dv - (np.cross(px, v) + np.cross(_previous(v), x)) / 12.0
                     - 0.5 * np.cross(x, v))
    if v is None:
        raise InputError("pyins increments: the sculling inversion does not converge (angle "
                         "increments of about 1 rad or more per sample?)", column="dv_x")
    return x, v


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
        the ``dt`` column, else the first time step).

    Raises
    ------
    InputError
        Neither column set, missing, non-finite or non-increasing values (naming
        the row, 1-based, and the column), an unknown sensor type.
    """
    if all(c in df.columns for c in PYINS_INCREMENT_COLUMNS[1:]):
        what = "pyins Increments frame"
        t = _time(df, what)
        v = _values(df, PYINS_INCREMENT_COLUMNS[1:], what)
        if "dt" in df.columns:
            dt0 = float(_values(df, ("dt",), what)[0, 0])
        elif t.size >= 2:
            dt0 = float(t[1] - t[0])
        else:
            raise InputError(f"{what}: one row and no 'dt' column; cannot place the "
                             "increment in time", column="dt")
        if not dt0 > 0:
            raise InputError(f"{what}, row 1: dt = {dt0!r} s; expected > 0", column="dt")
        dth, dvel = _invert_compensation(v[:, :3], v[:, 3:])
        zero = np.zeros((1, 3))
        return ImuData(t=np.concatenate(([t[0] - dt0], t)), kind="increments",
                       gyro=np.vstack((zero, dth)), accel=np.vstack((zero, dvel)),
                       source="pyins")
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
