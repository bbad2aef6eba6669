"""Reader of PSINS-format text IMU logs (the ``psins-lasergyro`` data set).

Format (PSINS toolbox, Yan Gongmin; see ``../shared/data/README.md``)::

    % comment lines (header) explaining the three parameter lines
    pitch0 roll0 yaw0 VE0 VN0 VU0            [deg, deg, deg, m/s, m/s, m/s] ("maybe inaccurate")
    lat0 lon0 h0 t0 ts g                     [deg, deg, m, s, ms, m/s^2]
    gf_x gf_y gf_z af_x af_y af_z            gyro scale [arcsec/count], accel [ug*s/count]
    gx gy gz ax ay az                        integer increment counts, one row per sample
    ...

The IMU is mounted X-right, Y-forward, Z-up (``RFU``); :func:`read_psins_imu`
converts the increments to SI (``dtheta = count * gf`` arcsec -> rad,
``dv = count * af`` µg·s -> m/s with the file's ``g``) and rotates them to
body FRD with :func:`strapdown.io.axes.mat_from_axes` (``RFU``: ``x_frd =
y, y_frd = x, z_frd = -z``), as :mod:`strapdown.io.kingston` does.

PSINS attitude convention (for the "maybe inaccurate" first line): ENU frame,
``yaw`` positive counter-clockwise (towards west) from north, so the heading
(clockwise from north) is ``-yaw``; pitch and roll of the RFU body are, to
first order, our pitch and roll. The reader reports them as ``heading0 =
(-yaw0) mod 360`` with pitch0, roll0 as given.

Every error is an :class:`~strapdown.errors.InputError` naming the file and the
1-based line number.
"""
from __future__ import annotations

import io
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import InputError
from .axes import mat_from_axes
from .imu_csv import ImuData

__all__ = ["PsinsHeader", "read_psins_imu", "read_lasergyro", "DEFAULT_LASERGYRO_PATH"]

#: Default location of the data set, relative to the repository root's parent.
DEFAULT_LASERGYRO_PATH = Path("..") / "shared" / "data" / "psins-lasergyro" / "lasergyro.imu"

_ARCSEC = math.pi / 180 / 3600
_MICRO_G_S = 1e-6


@dataclass(frozen=True)
class PsinsHeader:
    """Parameter lines of a PSINS log.

    Attributes
    ----------
    pitch0, roll0, heading0 : float
        Initial attitude [deg] (heading clockwise from north = -PSINS yaw);
        marked "maybe inaccurate" by the data set.
    yaw0 : float
        PSINS yaw [deg] as stored (counter-clockwise positive).
    VE0, VN0, VU0 : float
        Initial velocity [m/s].
    lat, lon, alt : float
        Site [deg, deg, m].
    t0 : float
        Time of the first sample [s].
    dt : float
        Sampling interval [s] (the file gives ms).
    g : float
        Gravity [m/s²] used for the accelerometer scale.
    gyro_scale : ndarray (3,)
        [arcsec / count].
    accel_scale : ndarray (3,)
        [µg·s / count].
    comments : list of str
        The ``%`` header lines.
    """

    pitch0: float
    roll0: float
    heading0: float
    yaw0: float
    VE0: float
    VN0: float
    VU0: float
    lat: float
    lon: float
    alt: float
    t0: float
    dt: float
    g: float
    gyro_scale: np.ndarray
    accel_scale: np.ndarray
    comments: list


def _numbers(line: str, n: int, path: str, lineno: int, what: str) -> list[float]:
    parts = line.split()
    if len(parts) != n:
        raise InputError(f"{what}: expected {n} numbers, got {len(parts)}", file=path, row=lineno)
    try:
        vals = [float(p) for p in parts]
    except ValueError:
        raise InputError(f"{what}: not a number in {line.strip()!r}", file=path,
                         row=lineno) from None
    if not all(math.isfinite(v) for v in vals):
        raise InputError(f"{what}: non-finite value", file=path, row=lineno)
    return vals


def read_psins_imu(path: str | os.PathLike, imu_axes: str = "RFU"
                   ) -> tuple[ImuData, PsinsHeader]:
    """Read a PSINS text IMU log into FRD increments.

    Parameters
    ----------
    path
        The ``.imu`` file.
    imu_axes
        Sensor axes of the file (default ``RFU``: X-right, Y-forward, Z-up).

    Returns
    -------
    (ImuData, PsinsHeader)
        Increments (``kind="increments"``, row 0 zero, ``t = t0 + k dt``) in FRD.

    Raises
    ------
    InputError
        Missing file, missing/garbled parameter lines, a non-positive sampling
        interval, g or scale, latitude outside ±90°, a data row that is not six
        integers (naming the line), fewer than 2 rows.
    """
    p = str(path)
    if not os.path.isfile(p):
        raise InputError("file not found (PSINS .imu log expected)", file=p)
    with open(p, encoding="utf-8", errors="replace") as fh:
        lines = fh.readlines()
    comments = []
    params: list[tuple[int, str]] = []
    first_data = None
    for i, line in enumerate(lines):
        s = line.strip()
        if not s:
            continue
        if s.startswith("%"):
            comments.append(s)
            continue
        if len(params) < 3:
            params.append((i + 1, s))
            continue
        first_data = i
        break
    if not comments:
        raise InputError("no '%' header lines: not a PSINS-format log", file=p, row=1)
    if len(params) < 3:
        raise InputError("expected three parameter lines after the '%' header (attitude/"
                         "velocity; position/t0/interval/g; scale factors)", file=p,
                         row=len(lines))
    (l1, s1), (l2, s2), (l3, s3) = params
    pitch0, roll0, yaw0, ve, vn, vu = _numbers(s1, 6, p, l1, "line 1 of the data (pitch0, "
                                               "roll0, yaw0, VE0, VN0, VU0)")
    lat, lon, h, t0, ts_ms, g = _numbers(s2, 6, p, l2, "line 2 of the data (lat, lon, h, t0, "
                                         "sampling interval [ms], g)")
    sc = np.array(_numbers(s3, 6, p, l3, "line 3 of the data (gyro and accel scale factors)"))
    if not -90 <= lat <= 90:
        raise InputError(f"latitude {lat} deg outside [-90, 90]", file=p, row=l2)
    if not ts_ms > 0:
        raise InputError(f"sampling interval {ts_ms} ms must be > 0", file=p, row=l2)
    if not 9.7 < g < 9.9:
        raise InputError(f"g = {g} m/s^2 is not a plausible gravity (9.7-9.9)", file=p, row=l2)
    if not (sc > 0).all():
        raise InputError("scale factors must be > 0", file=p, row=l3)
    if first_data is None:
        raise InputError("no data rows after the parameter lines", file=p, row=len(lines))
    body = "".join(lines[first_data:])
    try:
        df = pd.read_csv(io.StringIO(body), sep=r"\s+", header=None, comment="%",
                         dtype=float, skip_blank_lines=True)
        arr = df.to_numpy()
    except (ValueError, pd.errors.ParserError):
        arr = None                       # find and name the bad line below
    if arr is None or arr.ndim != 2 or arr.shape[1] != 6 or np.isnan(arr).any():
        # locate the first bad row for the message (line numbers count every line)
        for j, line in enumerate(lines[first_data:], start=first_data + 1):
            s = line.strip()
            if not s or s.startswith("%"):
                continue
            parts = s.split()
            ok = len(parts) == 6
            if ok:
                try:
                    [float(x) for x in parts]
                except ValueError:
                    ok = False
            if not ok:
                raise InputError(f"expected six integer counts (gx gy gz ax ay az), got "
                                 f"{s[:60]!r}", file=p, row=j)
        raise InputError("data rows: expected six integer counts per row", file=p)
    if arr.shape[0] < 2:
        raise InputError("fewer than 2 data rows", file=p)
    frac = np.abs(arr - np.round(arr))
    if (frac > 1e-9).any():
        k = int(np.flatnonzero(frac.max(axis=1) > 1e-9)[0])
        # count lines to report the right one (data rows have no interleaved comments here)
        raise InputError("increment counts must be integers", file=p, row=first_data + 1 + k)
    dt = ts_ms * 1e-3
    n = arr.shape[0]
    dth = arr[:, :3] * (sc[:3] * _ARCSEC)
    dvv = arr[:, 3:] * (sc[3:] * _MICRO_G_S * g)
    m = mat_from_axes(imu_axes)
    dth = dth @ m.T
    dvv = dvv @ m.T
    # row k of the file is the increment over ((k) dt, (k+1) dt] after t0: prepend the
    # initial row (zero increment, the package's increments convention)
    t = float(t0) + dt * np.arange(n + 1)
    gyro = np.vstack([np.zeros((1, 3)), dth])
    accel = np.vstack([np.zeros((1, 3)), dvv])
    hdr = PsinsHeader(pitch0, roll0, (-yaw0) % 360.0, yaw0, ve, vn, vu, lat, lon, h, t0, dt, g,
                      sc[:3].copy(), sc[3:].copy(), comments)
    return ImuData(t=t, kind="increments", gyro=gyro, accel=accel, source=p,
                   imu_axes=str(imu_axes).upper()), hdr


def read_lasergyro(path: str | os.PathLike | None = None) -> tuple[ImuData, PsinsHeader]:
    """:func:`read_psins_imu` of the ``psins-lasergyro`` log (default path
    :data:`DEFAULT_LASERGYRO_PATH` relative to the working directory)."""
    return read_psins_imu(DEFAULT_LASERGYRO_PATH if path is None else path)
