"""Trajectories and GNSS fixes to RTKLIB ``.pos`` solution text (for rtkplot and others).

The layout is RTKLIB 2.4's geodetic solution format (Takasu, *RTKLIB ver.
2.4.2 Manual*, 2013, appendix B.2; the text of ``outsol`` with "time format"
``yyyy/mm/dd hh:mm:ss.sss`` GPST, "lat/lon format" decimal degrees): ``%``
header lines, a column header, then one epoch per line with blank-separated
fields

====================================  ===========  =====================================
field (printf)                        unit         source
====================================  ===========  =====================================
``yyyy/mm/dd hh:mm:ss.sss``           GPST         index ``t`` (see *Time*), to 1 ms
``latitude(deg)`` ``%14.9f``          deg          ``lat``
``longitude(deg)`` ``%14.9f``         deg          ``lon`` (reduced to [-180, 180))
``height(m)`` ``%10.4f``              m            ``alt``
``Q`` ``%3d``                         --           ``quality`` (default 5, see below)
``ns`` ``%3d``                        --           column ``ns`` if present, else 0
``sdn sde sdu(m)`` ``%8.4f``          m            ``sigma`` / the frame's ``sigma_n,
                                                   sigma_e, sigma_d``, else 0
``sdne sdeu sdun(m)`` ``%8.4f``       m            columns ``sdne, sdeu, sdun``, else 0
``age(s)`` ``%6.2f``, ``ratio``       s, --        columns ``age``, ``ratio``, else 0
``vn ve vu(m/s)`` ``%10.5f``          m/s          ``VN, VE, -VD`` (if ``velocity``)
``sdvn sdve sdvu`` ``%9.5f``          m/s          velocity σ (``sigma`` / the frame's
                                                   ``sigma_vn, sigma_ve, sigma_vd``), else 0
``sdvne sdveu sdvun`` ``%9.5f``       m/s          columns ``sdvne, sdveu, sdvun``, else 0
====================================  ===========  =====================================

This is what :func:`strapdown.io.rtklib_pos.read_rtklib_pos` reads: a write
and read round trip keeps time to 1 ms, latitude and longitude to 1e-9 deg,
height to 1e-4 m, σ to 1e-4 m and velocity to 1e-5 m/s.

Quality flag
------------
RTKLIB has no flag for an inertial or integrated solution (1 fix, 2 float,
3 SBAS, 4 DGPS, 5 single, 6 PPP). ``quality`` defaults to the frame's ``Q``
column when it has one (a GNSS fix frame read from a ``.pos`` file) and
otherwise to 5 (single), so that rtkplot shows the track in the colour of
single solutions; give another integer, or one per epoch, to choose.

Time
----
``t`` is on the GPS time scale with the origin ``time_origin`` (as
:func:`read_rtklib_pos`): ``"unix"`` seconds since 1970-01-01, ``"gps"`` since
1980-01-06, ``"week"`` seconds of the GPS week ``gps_week``. By default the
frame's ``attrs["time_origin"]`` (and ``attrs["gps_week"]``) are used, else
``"unix"``. Times are rounded to the millisecond before formatting, so no
``60.000`` seconds appear.
"""
from __future__ import annotations

import os
from collections.abc import Sequence

import numpy as np
import pandas as pd

from strapdown import __version__
from strapdown.errors import InputError
from strapdown.io.geo_export import _SIGMA_NAMES, _SIGMA_V_NAMES, sigma_at, write_text_atomic
from strapdown.io.timescale import GPS_EPOCH_UNIX, TIME_ORIGINS, WEEK_SECONDS

__all__ = ["POS_HEADER", "POS_VELOCITY_HEADER", "DEFAULT_QUALITY", "write_rtklib_pos"]

#: Column header of the position fields (RTKLIB 2.4.2 layout).
POS_HEADER = ("%  GPST                  latitude(deg) longitude(deg)  height(m)   Q  ns   sdn(m)"
              "   sde(m)   sdu(m)  sdne(m)  sdeu(m)  sdun(m) age(s)  ratio")
#: Continuation of the column header with the velocity fields (RTKLIB 2.4.3 layout).
POS_VELOCITY_HEADER = ("    vn(m/s)    ve(m/s)    vu(m/s)      sdvn     sdve     sdvu    sdvne"
                       "    sdveu    sdvun")
#: Quality flag of epochs without a ``Q`` column: 5 (single).
DEFAULT_QUALITY = 5

_POS_FMT = " %14.9f %14.9f %10.4f %3d %3d %8.4f %8.4f %8.4f %8.4f %8.4f %8.4f %6.2f %6.1f"
_VEL_FMT = " %10.5f %10.5f %10.5f %9.5f %9.5f %9.5f %9.5f %9.5f %9.5f"


def _gpst_text(t_unix: np.ndarray) -> list[str]:
    """``yyyy/mm/dd hh:mm:ss.sss`` of GPS-scale unix seconds (rounded to 1 ms)."""
    ms = np.round(t_unix * 1e3).astype(np.int64).astype("datetime64[ms]")
    iso = np.datetime_as_string(ms, unit="ms")
    return [s.replace("-", "/").replace("T", " ") for s in iso.tolist()]


def _column(df: pd.DataFrame, name: str, n: int, default: float = 0.0) -> np.ndarray:
    if name in df.columns:
        return np.asarray(df[name], dtype=np.float64)
    return np.full(n, default)


def write_rtklib_pos(traj: pd.DataFrame, path: str | os.PathLike, *,
                     sigma: pd.DataFrame | None = None, time_origin: str | None = None,
                     gps_week: int | None = None,
                     quality: int | Sequence[int] | np.ndarray | None = None,
                     velocity: bool | None = None, comments: Sequence[str] = ()) -> None:
    """Write a trajectory or GNSS fix frame as an RTKLIB ``.pos`` file (atomic).

    Parameters
    ----------
    traj
        Index ``t`` [s] (GPS time scale), ``lat, lon`` [deg], ``alt`` [m];
        optionally ``VN, VE, VD`` [m/s], ``sigma_n, sigma_e, sigma_d`` [m],
        ``sigma_vn, sigma_ve, sigma_vd`` [m/s], ``Q``, ``ns``, ``sdne, sdeu,
        sdun``, ``age``, ``ratio``, ``sdvne, sdveu, sdvun``.
    path
        Output file.
    sigma
        Optional σ frame indexed by ``t`` (interpolated to the epochs):
        position ``sigma_n, sigma_e, sigma_d``, ``dpn, dpe, dpd`` or ``pos_n,
        pos_e, pos_d`` [m] and, optionally, velocity ``sigma_vn..``, ``dvn..``
        or ``vel_n..`` [m/s]; overrides the frame's own σ columns.
    time_origin
        ``"unix"``, ``"gps"`` or ``"week"`` (module notes); default
        ``traj.attrs["time_origin"]``, else ``"unix"``.
    gps_week
        GPS week of ``t = 0`` for ``"week"`` (default ``traj.attrs["gps_week"]``).
    quality
        ``Q`` of every epoch (an int or one per epoch); default the frame's
        ``Q`` column, else :data:`DEFAULT_QUALITY` (5).
    velocity
        Write the velocity fields; default: when ``VN, VE, VD`` are present.
    comments
        Extra ``%`` header lines.

    Raises
    ------
    InputError
        Missing ``lat, lon, alt`` (or velocity columns when ``velocity=True``),
        no epochs, ``"week"`` without a week, a quality outside 1..6, times
        that do not increase after rounding to 1 ms.

    References
    ----------
    T. Takasu, *RTKLIB ver. 2.4.2 Manual*, 2013, appendix B.2 (solution file).
    """
    name = os.fspath(path)
    for c in ("lat", "lon", "alt"):
        if c not in traj.columns:
            raise InputError(f"cannot write RTKLIB solutions: missing column '{c}'",
                             file=name, column=c)
    n = len(traj)
    if n == 0:
        raise InputError("cannot write RTKLIB solutions: no epochs", file=name)
    origin = time_origin or traj.attrs.get("time_origin") or "unix"
    if origin not in TIME_ORIGINS:
        raise InputError(f"time_origin must be one of {', '.join(TIME_ORIGINS)}; got "
                         f"{origin!r}", file=name, column="time_origin")
    t = np.asarray(traj["t"] if "t" in traj.columns else traj.index, dtype=np.float64)
    if origin == "unix":
        t_unix = t
    elif origin == "gps":
        t_unix = t + GPS_EPOCH_UNIX
    else:
        week = gps_week if gps_week is not None else traj.attrs.get("gps_week")
        if week is None:
            raise InputError("time_origin 'week' needs gps_week (or attrs['gps_week'])",
                             file=name, column="gps_week")
        t_unix = t + (GPS_EPOCH_UNIX + int(week) * WEEK_SECONDS)
    ms = np.round(t_unix * 1e3)
    if np.any(np.diff(ms) <= 0):
        k = int(np.argmax(np.diff(ms) <= 0)) + 1
        raise InputError(f"epoch {k} (t = {t[k]!r} s) does not follow the previous one by at "
                         "least 1 ms: RTKLIB times have a 1 ms resolution", file=name,
                         column="t")
    if quality is None:
        q = _column(traj, "Q", n, DEFAULT_QUALITY)
    else:
        q = np.broadcast_to(np.asarray(quality, dtype=np.float64), (n,))
    if np.any((q != np.round(q)) | (q < 1) | (q > 6)):
        raise InputError("quality must be an integer 1..6 (1 fix, 2 float, 3 SBAS, 4 DGPS, "
                         "5 single, 6 PPP)", file=name, column="Q")
    pos_sig = sigma_at(sigma, t, name, "ned", _SIGMA_NAMES, required=False)
    vel_sig = sigma_at(sigma, t, name, "ned", _SIGMA_V_NAMES, required=False)
    if sigma is not None and pos_sig is None and vel_sig is None:
        sigma_at(sigma, t, name, "ned", _SIGMA_NAMES)          # raises, naming the columns
    if pos_sig is None:
        pos_sig = tuple(_column(traj, f"sigma_{a}", n) for a in "ned")
    lon = (np.asarray(traj["lon"], dtype=np.float64) + 180.0) % 360.0 - 180.0
    cols = [np.asarray(traj["lat"], dtype=np.float64), lon,
            np.asarray(traj["alt"], dtype=np.float64), q, _column(traj, "ns", n), *pos_sig,
            *(_column(traj, c, n) for c in ("sdne", "sdeu", "sdun", "age", "ratio"))]
    fmt = _POS_FMT
    header = POS_HEADER
    if velocity is None:
        velocity = all(c in traj.columns for c in ("VN", "VE", "VD"))
    if velocity:
        for c in ("VN", "VE", "VD"):
            if c not in traj.columns:
                raise InputError(f"velocity=True but column '{c}' is missing", file=name,
                                 column=c)
        if vel_sig is None:
            vel_sig = tuple(_column(traj, f"sigma_v{a}", n) for a in "ned")
        cols += [np.asarray(traj["VN"], np.float64), np.asarray(traj["VE"], np.float64),
                 -np.asarray(traj["VD"], np.float64), *vel_sig,
                 *(_column(traj, c, n) for c in ("sdvne", "sdveu", "sdvun"))]
        fmt += _VEL_FMT
        header += POS_VELOCITY_HEADER
    values = np.column_stack(cols)
    bad = ~np.isfinite(values)
    if bad.any():
        r, c = np.argwhere(bad)[0]
        raise InputError(f"epoch {int(r)} (t = {t[r]!r} s): field {int(c) + 3} is not finite",
                         file=name)
    week0, tow0 = divmod(float(ms[0]) / 1e3 - GPS_EPOCH_UNIX, WEEK_SECONDS)
    stamps = _gpst_text(t_unix)
    head = [f"% program   : strapdown {__version__} (strapdown.io.write_rtklib_pos)",
            f"% obs start : {stamps[0]} GPST (week{int(week0):04d} {tow0:.3f}s)",
            f"% obs end   : {stamps[-1]} GPST",
            "% pos mode  : inertial/integrated solution (no RTKLIB mode; Q as written)",
            *(f"% {line}" for c in comments for line in str(c).splitlines()),
            "%",
            "% (lat/lon/height=WGS84/ellipsoidal,Q=1:fix,2:float,3:sbas,4:dgps,5:single,"
            "6:ppp,ns=# of satellites)",
            header]
    rows = map(fmt.__mod__, map(tuple, values.tolist()))
    text = "\n".join(head) + "\n" + "".join(f"{s}{r}\n" for s, r in zip(stamps, rows))
    write_text_atomic(text, name)
