"""NaveGo ``.mat`` files (Rodrigo Gonzalez's NaveGo MATLAB toolbox): ``imu``, ``gnss``, ``ref``.

NaveGo (https://github.com/rodralez/NaveGo; data structures documented in
``examples/synthetic-data/navego_example_synth.m`` and the ``*_structure.m``
scripts) keeps its data in MATLAB structs saved to MAT-files (``save imu1.mat
imu1``); the names vary (``imu1``, ``imu_planetary``, ``ref``, ``nav1_e``), so
the reader recognises a struct by its fields. Frames: navigation frame NED,
body frame x forward, y right, z down (``FRD``; "NaveGo supposes that IMU is
aligned with respect to body-frame as X-forward, Y-right, and Z-down"); SI
units, angles in radians.

IMU struct (fields ``t, fb, wb``)
    ``t`` I x 1 [s], ``fb`` I x 3 specific force [m/s²], ``wb`` I x 3 angular
    rate [rad/s] (rates, sampled at ``t``); error-profile fields (``arw``,
    ``gb_sta``, ...) are ignored. -> :class:`~strapdown.io.imu_csv.ImuData`
    ``kind="rates"``.
GNSS struct (fields ``t, lat, lon, h``; no attitude)
    ``lat, lon`` M x 1 [rad], ``h`` [m], ``vel`` M x 3 NED [m/s] (optional),
    ``stdm`` 1 x 3 (or M x 3) position σ [m] along [lat lon h] = N, E, D, or
    else ``std`` [rad, rad, m] (converted with the radii of curvature:
    ``σ_N = σ_lat (M + h)``, ``σ_E = σ_lon (N + h) cos(lat)`` with the radii of
    :func:`strapdown.earth.radii_of_curvature`), ``stdv`` 1 x 3 (or M x 3)
    velocity σ [m/s], ``larm`` 3 x 1
    antenna lever arm FRD [m] (kept in ``attrs["lever_arm"]``). -> GNSS fix
    frame of :mod:`strapdown.io.gnss_csv` (degrees, ``stale`` column).
Trajectory struct (``t, lat, lon, h`` and ``roll, pitch, yaw`` or ``DCMnb``)
    The reference ``ref`` or a navigation result (``nav1_e``): ``vel`` N x 3
    NED [m/s], ``roll, pitch, yaw`` [rad] with NaveGo's ``euler2dcm``
    ``C^b_n = R_x(roll)^T R_y(pitch)^T R_z(yaw)^T``, i.e. exactly our
    ``mat_nb = R_z(heading) R_y(pitch) R_x(roll)`` with heading = yaw
    (Titterton & Weston eq. 3.47); ``DCMnb`` N x 9 holds ``C^b_n`` by columns
    ``[a11 a21 a31 a12 ...]``, so each row reshaped row-major is ``C^n_b``,
    our ``mat_nb`` (used when the Euler angles are absent). -> trajectory frame.

Errors: every problem is an :class:`~strapdown.errors.InputError` on one line
naming the file and the struct field (``imu1.fb``) as the column: no NaveGo
struct (listing the variables found), missing or misshaped fields, NaN, time
not strictly increasing, latitude beyond π/2 (degrees?).
"""
from __future__ import annotations

import os
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from strapdown.earth import radii_of_curvature
from strapdown.errors import InputError
from strapdown.io.axes import mat_from_axes, normalize_axes
from strapdown.io.gnss_csv import StaleEpochWarning, find_stale
from strapdown.io.imu_csv import GAP_FACTOR, ImuData
from strapdown.io.psins_mat import (
    check_latitude,
    check_time,
    describe,
    list_variables,
    load_mat,
    numeric_matrix,
    trajectory_frame,
)
from strapdown.rotation import mat_from_rph

__all__ = ["NavegoMat", "read_navego_mat"]

_IMU_FIELDS = ("t", "fb", "wb")
_POS_FIELDS = ("t", "lat", "lon", "h")


@dataclass(frozen=True, eq=False)
class NavegoMat:
    """NaveGo structs of a ``.mat`` file in the package's types.

    Attributes
    ----------
    imu : ImuData or None
        The first IMU struct (file order), rates, FRD.
    gnss : pandas.DataFrame or None
        The first GNSS struct as a GNSS fix frame.
    ref : pandas.DataFrame or None
        The struct named ``ref`` if it is a trajectory, else the first
        trajectory struct.
    imus, gnss_all, trajectories : dict
        Every struct of each kind, by variable name.
    variables : tuple of str
        Every variable and struct field found.
    source : str
        The file.
    """

    imu: ImuData | None
    gnss: pd.DataFrame | None
    ref: pd.DataFrame | None
    imus: dict[str, ImuData] = field(default_factory=dict)
    gnss_all: dict[str, pd.DataFrame] = field(default_factory=dict)
    trajectories: dict[str, pd.DataFrame] = field(default_factory=dict)
    variables: tuple[str, ...] = ()
    source: str = ""


def _column(struct: Mapping[str, Any], key: str, var: str, name: str, n: int | None,
            width: int = 1, what: str = "") -> np.ndarray:
    """Field ``key`` as float64 (n,) for width 1 or (n, width), rows = samples."""
    full = f"{var}.{key}"
    if key not in struct:
        raise InputError(f"struct '{var}' has no field '{key}' ({what}); fields: "
                         f"{', '.join(map(str, struct))}", file=name, column=full)
    a = numeric_matrix(struct[key], name, full, width, what) if width > 1 else None
    if width == 1:
        raw = np.asarray(struct[key]) if not isinstance(struct[key], Mapping) else None
        if raw is None or raw.dtype.kind not in "fiub" or raw.ndim > 2 or \
                (raw.ndim == 2 and 1 not in raw.shape):
            raise InputError(f"{full} is {describe(struct[key])}; expected a numeric vector "
                             f"({what})", file=name, column=full)
        a = numeric_matrix(raw.reshape(-1, 1), name, full, 1, what)[:, 0]
    if n is not None and a.shape[0] != n:
        raise InputError(f"{full} has {a.shape[0]} rows; expected {n} as {var}.t ({what})",
                         file=name, column=full)
    return np.ascontiguousarray(a)


def _per_epoch(struct: Mapping[str, Any], key: str, var: str, name: str, n: int,
               what: str) -> np.ndarray | None:
    """A 1 x 3 (constant) or n x 3 field as (n, 3), or None if absent."""
    if key not in struct:
        return None
    full = f"{var}.{key}"
    raw = struct[key]
    if not isinstance(raw, (Mapping, str)) and np.size(raw) == 3:
        raw = np.reshape(raw, (1, 3))          # 1 x 3 or 3 x 1: one value per axis
    a = numeric_matrix(raw, name, full, 3, what)
    if a.shape[0] == 1:
        a = np.repeat(a, n, axis=0)
    if a.shape[0] != n:
        raise InputError(f"{full} has {a.shape[0]} rows; expected 1 or {n} ({what})",
                         file=name, column=full)
    if not np.all(a > 0.0):
        raise InputError(f"{full}: a standard deviation must be > 0 ({what})", file=name,
                         column=full)
    return a


def _imu(struct: Mapping[str, Any], var: str, name: str, code: str,
         allow_gaps: bool) -> ImuData:
    t = _column(struct, "t", var, name, None, what="time [s]")
    if t.size < 2:
        raise InputError(f"{var}.t has {t.size} sample; an IMU needs at least 2", file=name,
                         column=f"{var}.t")
    check_time(t, name, f"{var}.t")
    fb = _column(struct, "fb", var, name, t.size, 3, "specific force [m/s^2], FRD")
    wb = _column(struct, "wb", var, name, t.size, 3, "angular rate [rad/s], FRD")
    dt = np.diff(t)
    gap_idx = np.flatnonzero(dt > GAP_FACTOR * np.median(dt))
    if gap_idx.size and not allow_gaps:
        k = int(gap_idx[0])
        raise InputError(f"time gap at row {k + 2}: {dt[k]:.6g} s after t = "
                         f"{float(t[k])!r} s; allow with allow_gaps=True",
                         file=name, column=f"{var}.t")
    mat_bs = mat_from_axes(code)
    return ImuData(t=t, kind="rates", gyro=wb @ mat_bs.T, accel=fb @ mat_bs.T, source=name,
                   imu_axes=code, gaps=np.column_stack((t[gap_idx], t[gap_idx + 1]))
                   if gap_idx.size else np.empty((0, 2)))


def _position(struct: Mapping[str, Any], var: str, name: str):
    t = _column(struct, "t", var, name, None, what="time [s]")
    check_time(t, name, f"{var}.t")
    lat = _column(struct, "lat", var, name, t.size, what="latitude [rad]")
    check_latitude(lat, name, f"{var}.lat")
    lon = _column(struct, "lon", var, name, t.size, what="longitude [rad]")
    h = _column(struct, "h", var, name, t.size, what="height [m]")
    vel = _column(struct, "vel", var, name, t.size, 3, "velocity NED [m/s]") \
        if "vel" in struct else None
    return t, lat, lon, h, vel


def _gnss(struct: Mapping[str, Any], var: str, name: str) -> pd.DataFrame:
    t, lat, lon, h, vel = _position(struct, var, name)
    cols: dict[str, np.ndarray] = {"lat": np.degrees(lat), "lon": np.degrees(lon), "alt": h}
    sig = _per_epoch(struct, "stdm", var, name, t.size, "position sigma [m], lat lon h")
    if sig is None:
        sig_rad = _per_epoch(struct, "std", var, name, t.size,
                             "position sigma [rad, rad, m], lat lon h")
        if sig_rad is not None:
            r_m, r_n = radii_of_curvature(lat)
            sig = np.column_stack((sig_rad[:, 0] * (r_m + h),
                                   sig_rad[:, 1] * (r_n + h) * np.cos(lat), sig_rad[:, 2]))
    if sig is not None:
        cols.update(sigma_n=sig[:, 0], sigma_e=sig[:, 1], sigma_d=sig[:, 2])
    if vel is not None:
        cols.update(VN=vel[:, 0], VE=vel[:, 1], VD=vel[:, 2])
        sv = _per_epoch(struct, "stdv", var, name, t.size, "velocity sigma [m/s], N E D")
        if sv is not None:
            cols.update(sigma_vn=sv[:, 0], sigma_ve=sv[:, 1], sigma_vd=sv[:, 2])
    frame = pd.DataFrame({k: np.ascontiguousarray(v) for k, v in cols.items()},
                         index=pd.Index(t, name="t"))
    stale = find_stale(frame.to_numpy())
    frame["stale"] = stale
    lever = None
    if "larm" in struct:
        larm = np.asarray(struct["larm"], dtype=float).reshape(-1)
        if larm.size != 3 or not np.all(np.isfinite(larm)):
            raise InputError(f"{var}.larm is {describe(struct['larm'])}; expected 3 finite "
                             "values (lever arm FRD [m])", file=name, column=f"{var}.larm")
        lever = tuple(float(x) for x in larm)
    frame.attrs.update(source=name, variable=var, time_origin=None, gps_week=None,
                       n_stale=int(stale.sum()), stale_rows=[int(i) + 1
                                                             for i in np.flatnonzero(stale)],
                       lever_arm=lever)
    if stale.any():
        warnings.warn(StaleEpochWarning(f"{name}: {int(stale.sum())} stale GNSS epochs in "
                                        f"'{var}' (repeating the previous epoch); flagged in "
                                        "column 'stale'"), stacklevel=3)
    return frame


def _trajectory(struct: Mapping[str, Any], var: str, name: str) -> pd.DataFrame:
    t, lat, lon, h, vel = _position(struct, var, name)
    if vel is None:
        raise InputError(f"struct '{var}' has no field 'vel' (velocity NED [m/s], N x 3)",
                         file=name, column=f"{var}.vel")
    if all(k in struct for k in ("roll", "pitch", "yaw")):
        roll = _column(struct, "roll", var, name, t.size, what="roll [rad]")
        pitch = _column(struct, "pitch", var, name, t.size, what="pitch [rad]")
        yaw = _column(struct, "yaw", var, name, t.size, what="yaw [rad]")
        mat_nb = mat_from_rph(roll, pitch, yaw)
    else:
        dcm = _column(struct, "DCMnb", var, name, t.size, 9,
                      "nav-to-body DCM by columns [a11 a21 a31 a12 ...]")
        mat_nb = dcm.reshape(-1, 3, 3)
    frame = trajectory_frame(t, lat, lon, h, vel, mat_nb)
    frame.attrs.update(source=name, variable=var, time_origin=None)
    return frame


def _kind(struct: Mapping[str, Any]) -> str | None:
    keys = set(map(str, struct))
    if set(_IMU_FIELDS) <= keys:
        return "imu"
    if set(_POS_FIELDS) <= keys:
        if {"roll", "pitch", "yaw"} <= keys or "DCMnb" in keys:
            return "trajectory"
        return "gnss"
    return None


def read_navego_mat(path: str | os.PathLike, *, imu_axes: str = "FRD",
                    allow_gaps: bool = True) -> NavegoMat:
    """Read the NaveGo structs of a ``.mat`` file.

    Parameters
    ----------
    path
        MATLAB v5/v7 MAT-file with one or more NaveGo structs (module notes).
    imu_axes
        Axes of ``fb``/``wb``; NaveGo assumes ``FRD``.
    allow_gaps
        Report IMU time gaps in ``ImuData.gaps`` (True) or raise (False).

    Returns
    -------
    NavegoMat
        The first IMU, GNSS and trajectory (``ref`` preferred), and all of
        them by variable name.

    Raises
    ------
    InputError
        Unreadable or v7.3 file; no struct with the NaveGo fields (listing the
        variables found); a missing field, a wrong shape or length, NaN or
        infinite values, time not strictly increasing, |lat| > π/2; naming the
        struct field.
    """
    name = os.fspath(path)
    code = normalize_axes(imu_axes)
    doc = load_mat(path, "NaveGo")
    found = list_variables(doc, depth=1)
    imus: dict[str, ImuData] = {}
    gnss_all: dict[str, pd.DataFrame] = {}
    trajs: dict[str, pd.DataFrame] = {}
    for var, value in doc.items():
        if not isinstance(value, Mapping):
            continue
        kind = _kind(value)
        if kind == "imu":
            imus[var] = _imu(value, var, name, code, allow_gaps)
        elif kind == "gnss":
            gnss_all[var] = _gnss(value, var, name)
        elif kind == "trajectory":
            trajs[var] = _trajectory(value, var, name)
    if not (imus or gnss_all or trajs):
        listing = ", ".join(f"{v} ({describe(doc[v])}"
                            + (": " + ", ".join(map(str, doc[v]))[:80] if isinstance(
                                doc[v], Mapping) else "") + ")" for v in found[:20]) or "none"
        raise InputError("no NaveGo struct: expected a struct with fields t, fb, wb (IMU), "
                         "t, lat, lon, h (GNSS) or t, lat, lon, h, vel, roll, pitch, yaw "
                         f"(reference); variables found: {listing}", file=name)
    ref = trajs.get("ref", next(iter(trajs.values()), None))
    return NavegoMat(imu=next(iter(imus.values()), None),
                     gnss=next(iter(gnss_all.values()), None), ref=ref, imus=imus,
                     gnss_all=gnss_all, trajectories=trajs,
                     variables=tuple(list_variables(doc)), source=name)
