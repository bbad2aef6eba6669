"""An IMU record read whole, with its sensor calibration and mounting applied.

:func:`read_imu_calibrated` reads any format of :func:`strapdown.io.load.load_imu`, or
the imucal session CSV (detected by its header, :func:`strapdown.io.imucal.is_imucal_file`),
applies a loaded sensor calibration (:func:`_calibrated`) and then the mounting. The
streamed reading (:mod:`strapdown.io.imu_stream`) uses it for the formats it reads whole.
"""
from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from .detect import sniff
from .imucal import is_imucal_file, read_calibration_imu
from .load import ImuOptions, load_imu
from .mounting import apply_mounting

__all__ = ["read_imu_calibrated"]


def read_imu_calibrated(imu_path: str | Path, imu_axes: str = "FRD", calibration=None,
                        options: ImuOptions | None = None):
    """The IMU record in any format :func:`strapdown.io.load.load_imu` reads (or the
    imucal session CSV, detected by its columns), then the sensor calibration
    ``calibration`` applied to the raw data (block axes after the axes conversion,
    before the mounting). ``options`` (the ``--imu-*`` declarations) take precedence
    over ``imu_axes``.

    ``calibration`` is a loaded calibration, a
    :class:`strapdown.calibration.model.ImuCalibration` (duck-typed: anything with
    ``correct_rates(gyro, accel)`` and ``correct_increments(t, gyro, accel)`` returning
    the corrected ``(gyro, accel)``), or None; the caller reads the TOML file
    (:func:`strapdown.calibration.model.load_calibration`)."""
    opts = options or ImuOptions(axes=imu_axes)
    # the header alone decides (the file is read once, by its reader)
    imucal = opts.columns is None and sniff(imu_path) == "csv" and is_imucal_file(imu_path)
    if imucal:
        imu = read_calibration_imu(imu_path, imu_axes=opts.axes or "FRD")
    else:
        imu = load_imu(imu_path, replace(opts, mounting=None))
    if calibration is not None:
        imu = _calibrated(imu, calibration)
    if opts.mounting is not None:
        imu = apply_mounting(imu, opts.mounting)
    return imu


def _calibrated(imu, cal):
    """The loaded sensor calibration ``cal`` applied to raw IMU data."""
    if imu.kind == "rates":
        gyro, accel = cal.correct_rates(imu.gyro, imu.accel)
    else:
        gyro, accel = cal.correct_increments(imu.t, imu.gyro, imu.accel)
    return replace(imu, gyro=gyro, accel=accel)
