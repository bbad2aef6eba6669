"""Input of a calibration: the segments of an annotated imucal session CSV (its ``part``
labels read as :class:`~strapdown.calibration.session_segments.Segment`) and the IMU
data of a calibration with them.

The file format -- detection, both forms (continuous or annotated with ``part``
labels), the sampling rate, the declared units of raw data -- is
:mod:`strapdown.io.imucal`; this module gives its reader the meaning of a label
(:func:`_part_segment`): ``x_p, x_a, y_p, y_a, z_p, z_a, x_rot, y_rot, z_rot`` (imucal's
names), also ``x_up``, ``-z`` ... for statics and ``x_rot`` / ``rot_x`` for turns.
Generic IMU files are read with :func:`strapdown.io.load.load_imu`.
"""
from __future__ import annotations

import os
from typing import Any

import numpy as np

from ..errors import InputError
from ..io.imu_csv import ImuData
from ..io.imucal import ImucalPart, read_calibration_data, read_imucal
from .session_segments import _AXES, _IMUCAL_ROT, _IMUCAL_STATIC, Segment, _parse_orientation

__all__ = ["read_session", "read_calibration_input"]


def _part_segment(label: str) -> Segment:
    """Kind, up vector / axis of a ``part`` label (imucal names, x_up / -z, x_rot);
    :class:`ValueError` for a label not understood (the reader names the line)."""
    name = label.strip()
    low = name.lower()
    if low in _IMUCAL_STATIC:
        ax, sign = _IMUCAL_STATIC[low]
        up = np.zeros(3)
        up[ax] = sign
        return Segment(name, "static", 0, 0, up=up)
    if low in _IMUCAL_ROT:
        return Segment(name, "rotation", 0, 0, axis=_IMUCAL_ROT[low])
    if len(low) == 5 and low.startswith("rot_") and low[4] in _AXES:
        return Segment(name, "rotation", 0, 0, axis=_AXES.index(low[4]))
    try:
        up = _parse_orientation(None, name, name)
    except InputError:
        raise ValueError(f"part label {label!r} not understood; expected x_p, x_a, y_p, y_a, "
                         "z_p, z_a, x_rot, y_rot, z_rot (or x_up, -z, rot_x ...)") from None
    return Segment(name, "static", 0, 0, up=up)


def _segments(parts: list[ImucalPart] | None, source: str) -> list[Segment] | None:
    """The segments of the blocks of an annotated session (their ``value`` made by
    :func:`_part_segment`), placed on the rows of the data read."""
    if parts is None:
        return None
    segs = []
    for part in parts:
        seg = part.value
        seg.start, seg.stop = part.start, part.stop
        seg.extra.update(source=source, lines=part.lines)
        segs.append(seg)
    return segs


def read_session(path: str | os.PathLike, rate: float | None = None, *,
                 accel_unit: str | None = None, gyro_unit: str | None = None,
                 require_rate: bool = False) -> tuple[ImuData, list[Segment] | None]:
    """Read an imucal session CSV, either form (:func:`strapdown.io.imucal.read_imucal`).

    Returns the data (rad/s, m/s^2) and, for the annotated form (``part`` column),
    the segments taken from the labels (None for the continuous form).
    ``rate`` [Hz]: None is an error naming ``--rate`` if ``require_rate``, else
    102.4 Hz (``imu.extra``-free: the caller reports the assumption).
    """
    imu, parts = read_imucal(path, rate, accel_unit=accel_unit, gyro_unit=gyro_unit,
                             require_rate=require_rate, part_label=_part_segment)
    return imu, _segments(parts, os.fspath(path))


def read_calibration_input(path: str | os.PathLike, rate: float | None = None,
                           imu_axes: str = "FRD", *, accel_unit: str | None = None,
                           gyro_unit: str | None = None, require_rate: bool = False
                           ) -> tuple[ImuData, list[Segment] | None, dict[str, Any]]:
    """The IMU data of a calibration, the segments of an annotated imucal session (else
    None) and notes: ``format``, ``rate_hz`` and ``rate_source`` (given / assumed /
    the file's time column): :func:`strapdown.io.imucal.read_calibration_data`."""
    imu, parts, notes = read_calibration_data(
        path, rate, imu_axes, accel_unit=accel_unit, gyro_unit=gyro_unit,
        require_rate=require_rate, part_label=_part_segment)
    return imu, _segments(parts, os.fspath(path)), notes
