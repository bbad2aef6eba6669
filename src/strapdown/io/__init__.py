"""Readers and writers of the generic file formats, with validation.

All formats are CSV with a header row; ``#`` comment lines and blank lines
are allowed anywhere and skipped; columns not listed are ignored. Every error
about a file is a :class:`strapdown.errors.InputError` whose ``str()`` is one
line naming the file, the 1-based line number in the file (header, comment
and blank lines counted) and the column, e.g.::

    imu.csv, line 17, column 'gyro_y': not a number: 'abc'; expected a number

IMU (:func:`read_imu`, :func:`write_imu`)
    ``t`` [s] and either rates ``gyro_x, gyro_y, gyro_z`` [rad/s] +
    ``accel_x, accel_y, accel_z`` [m/s²], or increments
    ``dtheta_x, dtheta_y, dtheta_z`` [rad] + ``dv_x, dv_y, dv_z`` [m/s] over the
    interval ending at ``t``. Sensor axes FRD unless ``imu_axes`` says
    otherwise (:func:`mat_from_axes`: ``RFU``, ``FLU``, ``FUR`` ...); the reader
    returns FRD.
Trajectory (:func:`write_trajectory`, :func:`read_trajectory`)
    ``t, lat, lon, alt, VN, VE, VD, roll, pitch, heading`` [s, deg, deg, m,
    m/s, m/s, m/s, deg, deg, deg] and ``q_w, q_x, q_y, q_z`` (``q_nb``), plus
    extra columns; written with ``%.17g`` (float64 round trip is exact) and
    atomically (:func:`write_csv_atomic`).
Odometer (:func:`read_odometer`)
    ``t`` [s], ``speed`` [m/s] (forward, signed), optional ``sigma_speed`` [m/s].
Initial state (:func:`parse_init`, :func:`parse_init_partial`)
    ``lat,lon,alt,VN,VE,VD,roll,pitch,heading`` for ``--init`` (partial: empty
    fields or ``auto`` for unknown values).
RTKLIB solutions (:func:`read_rtklib_pos`), RTKLIB-tagged IMU logs
(:func:`read_rtklib_imu`) and u-blox NAV-PVT (:func:`read_ubx_pvt`, needs the
``ubx`` extra, pyubx2)
    Into the GNSS fix frame of :mod:`strapdown.io.gnss_csv` and :class:`ImuData`.

Any format, found by content (:mod:`strapdown.io.load`, :mod:`strapdown.io.detect`)
    :func:`load_imu` (CSV, Parquet, PSINS ``.imu``, KF-GINS text, RTKLIB log +
    ``.tag``, UBX ESF-RAW/ESF-MEAS, PSINS/NaveGo ``.mat``, ROS bags),
    :func:`load_gnss` (CSV, Parquet, RTKLIB ``.pos``, NMEA 0183, UBX NAV-PVT,
    KF-GINS GNSS text, NaveGo ``.mat``, ROS NavSatFix), :func:`load_trajectory`
    (CSV, Parquet, KF-GINS ``.nav``, PSINS ``avp``, NaveGo ``ref``);
    :class:`ImuOptions` declares field names (``--columns``), units
    (:mod:`strapdown.io.units`), axes and the mounting (:mod:`strapdown.io.mounting`).
Writers by extension (:func:`write_solution`)
    CSV, Parquet, KML/GPX/GeoJSON (:mod:`strapdown.io.geo_export`), RTKLIB ``.pos``
    (:mod:`strapdown.io.rtklib_pos_write`), KF-GINS ``.nav`` (:mod:`strapdown.io.kfgins`).
Time scales (:mod:`strapdown.io.timescale`)
    GPS week + seconds of week, GPST/UTC leap seconds, Unix time; ``attrs["time_origin"]``
    of a GNSS frame and :attr:`ImuData.time_origin` say which a file uses.
pyins DataFrames (:mod:`strapdown.io.pyins_frames`)
    increments and trajectories both ways.

Other formats can reuse :func:`read_csv_columns` / :class:`CsvTable` and
:func:`check_increasing` for the same checks and messages.
"""
from strapdown.io.axes import AXIS_LETTERS, mat_from_axes, normalize_axes
from strapdown.io.gnss_csv import read_gnss, write_gnss
from strapdown.io.kingston import KingstonDrive, read_kingston
from strapdown.io.odometer_csv import read_odometer
from strapdown.io.imu_csv import (INCREMENT_COLUMNS, RATE_COLUMNS, ImuData, read_imu,
                                  write_imu)
from strapdown.io._csv import CsvTable, check_increasing, read_csv_columns, write_csv_atomic
from strapdown.io.rtklib_imu import read_rtklib_imu
from strapdown.io.rtklib_pos import read_rtklib_pos
from strapdown.io.trajectory_csv import (QUAT_COLUMNS, STATE_COLUMNS, TRAJECTORY_COLUMNS,
                                         parse_init, parse_init_partial, read_trajectory,
                                         write_trajectory)
from strapdown.io.ubx import read_ubx_pvt
from strapdown.io.ubx_esf import read_ubx_imu
from strapdown.io.nmea import read_nmea
from strapdown.io.baro_csv import read_baro
from strapdown.io.load import ImuOptions, load_gnss, load_imu, load_trajectory
from strapdown.io.save import write_solution

__all__ = [
    "AXIS_LETTERS", "mat_from_axes", "normalize_axes",
    "RATE_COLUMNS", "INCREMENT_COLUMNS", "ImuData", "read_imu", "write_imu",
    "STATE_COLUMNS", "QUAT_COLUMNS", "TRAJECTORY_COLUMNS", "CsvTable", "check_increasing",
    "parse_init", "read_csv_columns", "read_trajectory", "write_csv_atomic",
    "write_trajectory", "read_gnss", "write_gnss", "KingstonDrive", "read_kingston",
    "read_odometer", "parse_init_partial", "read_rtklib_pos", "read_rtklib_imu",
    "read_ubx_pvt", "read_ubx_imu", "read_nmea", "read_baro", "ImuOptions", "load_imu",
    "load_gnss", "load_trajectory", "write_solution",
]
