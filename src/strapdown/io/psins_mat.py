"""PSINS ``.mat`` files (Yan Gongmin's PSINS MATLAB toolbox): ``imu`` and ``avp`` arrays.

Format (PSINS ``trjsimu.m``, ``avpidx.m``, ``a2mat.m``; MATLAB v5/v7 files read
with :func:`scipy.io.loadmat`): top-level variables, or fields of a struct
such as the ``trj`` of ``trjsimu``:

``imu`` : n x 7, ``[wm(3), vm(3), t]``
    Gyro angle increments ``wm`` [rad] and accelerometer velocity increments
    ``vm`` [m/s] over the interval ending at ``t`` [s], in the PSINS body frame
    *b* = x right, y forward, z up (``RFU``).
``avp`` : n x 10, ``[att(3), vn(3), pos(3), t]``
    ``att = [pitch θ, roll γ, yaw ψ]`` [rad], ``vn = [VE, VN, VU]`` [m/s] in the
    PSINS navigation frame *n* = east-north-up (``ENU``), ``pos = [lat, lon, h]``
    [rad, rad, m], ``t`` [s].
``avp0`` : 9 or 10 values (optional)
    The initial ``[att, vn, pos]`` of the same layout.

Attitude convention
-------------------
PSINS ``a2mat``: ``C^{enu}_{rfu} = R_z(ψ) R_x(θ) R_y(γ)`` (the 3-1-2 sequence:
yaw about the up axis, counter-clockwise positive, i.e. north towards west;
then pitch about the right axis; then roll about the forward axis), with
``R_x, R_y, R_z`` the right-handed elementary rotations (Yan & Weng,
*Strapdown inertial navigation algorithms and integrated navigation
principles*, 2019, section 2.4).

Ours (:mod:`strapdown.rotation`): ``C^{ned}_{frd} = R_z(heading) R_y(pitch)
R_x(roll)``. The two frames are related by the same permutation matrix
``P = [[0, 1, 0], [1, 0, 0], [0, 0, -1]]`` (``P = C^{ned}_{enu} = C^{frd}_{rfu}``,
``P = P^T = P^{-1}``, a rotation by 180° about ``(1, 1, 0)/√2``), so

.. math::

    C^{ned}_{frd} = P\\, C^{enu}_{rfu}\\, P
                  = (P R_z(ψ) P)(P R_x(θ) P)(P R_y(γ) P)
                  = R_z(-ψ)\\, R_y(θ)\\, R_x(γ)

because ``P`` maps the up axis to -down, the right axis to east/right and the
forward axis to north/forward. Hence exactly ``roll = γ``, ``pitch = θ``,
``heading = -ψ`` (reported in [0°, 360°)). The reader computes ``C^{ned}_{frd}``
by the first equality and takes the angles with
:func:`strapdown.rotation.rph_from_mat`, so the three Euler ranges need no
special handling. Velocity: ``VN = vn[1], VE = vn[0], VD = -vn[2]``; IMU:
``x_frd = y_rfu, y_frd = x_rfu, z_frd = -z_rfu``
(:func:`strapdown.io.axes.mat_from_axes` ``("RFU")``).

MATLAB v7.3 files are HDF5 files: they need h5py, which is not a dependency;
the reader says so (re-save with ``save(file, '-v7')``).

Errors: every problem is an :class:`~strapdown.errors.InputError` on one line
naming the file and the variable (as the column): not a MAT file, v7.3,
missing variables (listing those found, with the closest name), a wrong shape
(``n x 7`` expected), NaN/infinite values, a non-increasing time, a latitude
that looks like degrees.
"""
from __future__ import annotations

import difflib
import os
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from strapdown.errors import InputError
from strapdown.io.axes import mat_from_axes, normalize_axes
from strapdown.io.imu_csv import GAP_FACTOR, ImuData
from strapdown.io.trajectory_csv import QUAT_COLUMNS, STATE_COLUMNS
from strapdown.rotation import quat_from_mat, rph_from_mat

__all__ = [
    "MAT_NED_ENU",
    "PsinsMat",
    "mat_nb_to_psins_att",
    "psins_att_to_mat_nb",
    "read_psins_mat",
]

#: ``C^{ned}_{enu}`` (= ``C^{frd}_{rfu}``), symmetric and its own inverse.
MAT_NED_ENU = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
MAT_NED_ENU.flags.writeable = False

_HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"


@dataclass(frozen=True, eq=False)
class PsinsMat:
    """Contents of a PSINS ``.mat`` file in the package's types.

    Attributes
    ----------
    imu : ImuData or None
        Increments (``kind="increments"``), body FRD, ``t`` as in the file.
    avp : pandas.DataFrame or None
        Trajectory frame (index ``t``; ``lat, lon, alt, VN, VE, VD, roll,
        pitch, heading`` [deg, m, m/s, deg], ``q_w..q_z`` = ``q_nb`` NED).
    avp0 : dict or None
        The initial state ``avp0`` as ``lat, lon, alt, VN, VE, VD, roll, pitch,
        heading`` (the ``--init`` fields, degrees), if the file has it.
    variables : tuple of str
        Every variable found (struct fields as ``trj.imu``).
    source : str
        The file.
    """

    imu: ImuData | None
    avp: pd.DataFrame | None
    avp0: dict | None
    variables: tuple[str, ...]
    source: str


def _elementary(axis: int, angle: np.ndarray) -> np.ndarray:
    """Right-handed rotation matrices about x (0), y (1) or z (2), shape (..., 3, 3)."""
    c, s = np.cos(angle), np.sin(angle)
    out = np.zeros(np.shape(angle) + (3, 3))
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    out[..., axis, axis] = 1.0
    out[..., i, i] = c
    out[..., j, j] = c
    out[..., i, j] = -s
    out[..., j, i] = s
    return out


def psins_att_to_mat_nb(pitch: np.ndarray, roll: np.ndarray, yaw: np.ndarray) -> np.ndarray:
    """Our ``mat_nb`` (NED <- FRD) of PSINS attitudes.

    ``C^{ned}_{frd} = P R_z(yaw) R_x(pitch) R_y(roll) P`` (module notes).

    Parameters
    ----------
    pitch, roll, yaw
        PSINS angles [rad] (yaw counter-clockwise from north), broadcastable.

    Returns
    -------
    numpy.ndarray, shape (..., 3, 3)
    """
    pitch, roll, yaw = np.broadcast_arrays(*(np.asarray(a, dtype=float)
                                             for a in (pitch, roll, yaw)))
    c_enu_rfu = _elementary(2, yaw) @ _elementary(0, pitch) @ _elementary(1, roll)
    return MAT_NED_ENU @ c_enu_rfu @ MAT_NED_ENU


def mat_nb_to_psins_att(mat_nb: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """PSINS ``(pitch, roll, yaw)`` [rad] of our ``mat_nb`` (inverse of
    :func:`psins_att_to_mat_nb`; yaw in (-π, π], PSINS ``m2att``)."""
    roll, pitch, heading = rph_from_mat(np.asarray(mat_nb, dtype=float))
    yaw = -heading
    yaw = np.where(yaw <= -np.pi, yaw + 2.0 * np.pi, yaw)
    return pitch, roll, yaw


# ---------------------------------------------------------------------- .mat loading
def load_mat(path: str | os.PathLike, what: str) -> dict[str, Any]:
    """:func:`scipy.io.loadmat` (``simplify_cells``) with one-line errors; v7.3 refused."""
    name = os.fspath(path)
    try:
        with open(path, "rb") as fh:
            head = fh.read(520)
    except FileNotFoundError:
        raise InputError("file not found", file=name) from None
    except IsADirectoryError:
        raise InputError(f"is a directory; expected a {what} .mat file", file=name) from None
    except OSError as exc:
        raise InputError(f"cannot read file: {exc.strerror or exc}", file=name) from None
    if head[:10] == b"MATLAB 7.3" or head[512:520] == _HDF5_SIGNATURE or \
            head[:8] == _HDF5_SIGNATURE:
        raise InputError("MATLAB v7.3 (HDF5) MAT-file: reading it needs h5py, which is not "
                         "installed; re-save it in MATLAB with save(FILE, ..., '-v7')",
                         file=name)
    from scipy.io import loadmat
    from scipy.io.matlab import MatReadError
    try:
        doc = loadmat(name, simplify_cells=True)
    except NotImplementedError as exc:                    # pragma: no cover - caught above
        raise InputError(f"cannot read this MAT-file version ({exc})", file=name) from None
    except (MatReadError, ValueError, TypeError, OSError, KeyError, IndexError) as exc:
        raise InputError(f"not a readable MATLAB v5/v7 MAT-file ({type(exc).__name__}: "
                         f"{' '.join(str(exc).split())[:120]}); expected a {what} .mat file",
                         file=name) from None
    return {k: v for k, v in doc.items() if not k.startswith("__")}


def list_variables(doc: Mapping[str, Any], prefix: str = "", depth: int = 2) -> list[str]:
    """Names of the variables and (nested) struct fields, ``trj.imu`` style."""
    out: list[str] = []
    for k, v in doc.items():
        out.append(prefix + str(k))
        if isinstance(v, Mapping) and depth > 1:
            out.extend(list_variables(v, f"{prefix}{k}.", depth - 1))
    return out


def describe(value: Any) -> str:
    """``double 100x7``, ``struct``, ``char`` ... for messages."""
    if isinstance(value, Mapping):
        return "struct"
    if isinstance(value, str):
        return "char"
    a = np.asarray(value)
    shape = "x".join(map(str, a.shape)) if a.ndim else "1x1"
    return f"{a.dtype.name} {shape}"


def missing_variable(name: str, doc: Mapping[str, Any], found: list[str], wanted: str,
                     expected: str) -> InputError:
    leaves = [v.split(".")[-1] for v in found]
    contains = [v for v in found if wanted.lower() in v.split(".")[-1].lower()]
    close = contains[:1] or difflib.get_close_matches(wanted, found + leaves, n=1, cutoff=0.6)
    hint = f"; did you mean '{close[0]}'?" if close else ""
    listing = ", ".join(f"{v} ({describe(_get(doc, v))})" for v in found[:30]) or "none"
    return InputError(f"no variable '{wanted}' ({expected}); variables found: {listing}{hint}",
                      file=name, column=wanted)


def _get(doc: Mapping[str, Any], dotted: str) -> Any:
    node: Any = doc
    for part in dotted.split("."):
        node = node[part]
    return node


def find_variable(doc: Mapping[str, Any], wanted: str) -> str | None:
    """``wanted`` at the top level, else as a field of a top-level struct (first found)."""
    if "." in wanted:
        try:
            _get(doc, wanted)
        except (KeyError, TypeError):
            return None
        return wanted
    if wanted in doc:
        return wanted
    for k, v in doc.items():
        if isinstance(v, Mapping) and wanted in v:
            return f"{k}.{wanted}"
    return None


def numeric_matrix(value: Any, name: str, var: str, columns: int | tuple[int, ...],
                   layout: str) -> np.ndarray:
    """A finite float64 ``n x columns`` matrix, or an InputError naming the variable."""
    allowed = (columns,) if isinstance(columns, int) else columns
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"{var} is {describe(value)}; expected a numeric n x {allowed[0]} "
                         f"matrix {layout}", file=name, column=var) from None
    if a.ndim == 1 and a.size in allowed:
        a = a.reshape(1, -1)
    if a.ndim != 2 or a.shape[1] not in allowed:
        hint = ""
        if a.ndim == 2 and a.shape[0] in allowed:
            hint = " (transposed? PSINS/NaveGo store one sample per row)"
        shape = "x".join(map(str, a.shape))
        raise InputError(f"{var} has shape {shape}; expected n x {'/'.join(map(str, allowed))} "
                         f"{layout}{hint}", file=name, column=var)
    bad = ~np.isfinite(a)
    if bad.any():
        r, c = np.argwhere(bad)[0]
        raise InputError(f"{var}({r + 1},{c + 1}) is {float(a[r, c])!r} (row {r + 1} of "
                         f"{a.shape[0]}, MATLAB indices); expected finite numbers, {layout}",
                         file=name, column=var)
    return np.ascontiguousarray(a)


def check_time(t: np.ndarray, name: str, var: str) -> None:
    """Strictly increasing time, naming the MATLAB row."""
    bad = np.flatnonzero(~(np.diff(t) > 0.0))
    if bad.size:
        k = int(bad[0])
        kind = "duplicated" if t[k + 1] == t[k] else "decreasing"
        raise InputError(f"{kind} time at row {k + 2}: {float(t[k + 1])!r} s after "
                         f"{float(t[k])!r} s; the time must strictly increase",
                         file=name, column=var)


def heading_deg(heading_rad: np.ndarray) -> np.ndarray:
    """Heading [deg] in [0, 360)."""
    h = np.mod(np.degrees(heading_rad), 360.0)
    return np.where(h >= 360.0, 0.0, h)


def trajectory_frame(t: np.ndarray, lat_rad: np.ndarray, lon_rad: np.ndarray,
                     alt: np.ndarray, vel_ned: np.ndarray, mat_nb: np.ndarray) -> pd.DataFrame:
    """The trajectory frame of :mod:`strapdown.io.trajectory_csv` from SI arrays."""
    roll, pitch, heading = rph_from_mat(mat_nb)
    q_nb = quat_from_mat(mat_nb)
    values = (np.degrees(lat_rad), np.degrees(lon_rad), alt, vel_ned[:, 0], vel_ned[:, 1],
              vel_ned[:, 2], np.degrees(roll), np.degrees(pitch), heading_deg(heading))
    data = {c: np.ascontiguousarray(v, dtype=np.float64) for c, v in zip(STATE_COLUMNS, values)}
    data.update({c: np.ascontiguousarray(q_nb[:, j]) for j, c in enumerate(QUAT_COLUMNS)})
    return pd.DataFrame(data, index=pd.Index(np.ascontiguousarray(t, dtype=np.float64),
                                             name="t"))


def check_latitude(lat: np.ndarray, name: str, var: str) -> None:
    """Latitude in radians: |lat| <= π/2 (larger values look like degrees)."""
    bad = np.flatnonzero(np.abs(lat) > np.pi / 2 + 1e-12)
    if bad.size:
        r = int(bad[0])
        raise InputError(f"latitude {float(lat[r])!r} at row {r + 1} is outside [-pi/2, pi/2] rad "
                         "(degrees instead of radians?)", file=name, column=var)


# ---------------------------------------------------------------------- reader
def _avp_frame(avp: np.ndarray, t: np.ndarray, name: str, var: str) -> pd.DataFrame:
    check_latitude(avp[:, 6], name, var)
    mat_nb = psins_att_to_mat_nb(avp[:, 0], avp[:, 1], avp[:, 2])
    vel_ned = np.column_stack((avp[:, 4], avp[:, 3], -avp[:, 5]))
    return trajectory_frame(t, avp[:, 6], avp[:, 7], avp[:, 8], vel_ned, mat_nb)


def read_psins_mat(path: str | os.PathLike, *, imu_var: str = "imu", avp_var: str = "avp",
                   imu_axes: str = "RFU", allow_gaps: bool = True) -> PsinsMat:
    """Read the ``imu`` and ``avp`` arrays of a PSINS ``.mat`` file.

    Parameters
    ----------
    path
        MATLAB v5/v7 MAT-file (see the module notes for the layout).
    imu_var, avp_var
        Variable names; a name is looked up at the top level, then as a field
        of a top-level struct (``trj.imu``); dotted names are taken as paths.
    imu_axes
        Axes of ``wm``/``vm``: PSINS uses ``RFU``; another code if the data were
        stored otherwise.
    allow_gaps
        Report time gaps (> 1.5 x the median interval) in ``imu.gaps`` (True)
        or raise (False).

    Returns
    -------
    PsinsMat
        ``imu`` (increments, FRD; row 0's increment is not used, as everywhere
        in the package), ``avp`` (trajectory frame, NED/FRD, degrees),
        ``avp0`` (``--init`` fields) and the variables found. At least one of
        ``imu`` and ``avp`` is present.

    Raises
    ------
    InputError
        Unreadable or v7.3 file; neither variable found (listing the variables
        found, with the closest name); a wrong shape (``imu`` n x 7, ``avp``
        n x 10, ``avp0`` 9 or 10 values); NaN or infinite values; time not
        strictly increasing; |lat| > π/2 (degrees?).
    """
    name = os.fspath(path)
    code = normalize_axes(imu_axes)
    doc = load_mat(path, "PSINS")
    found = list_variables(doc)
    imu_path, avp_path = find_variable(doc, imu_var), find_variable(doc, avp_var)
    if imu_path is None and avp_path is None:
        raise missing_variable(name, doc, found, imu_var,
                               f"n x 7 [wm(3) vm(3) t], or '{avp_var}' n x 10 [att vn pos t]")
    imu = None
    if imu_path is not None:
        a = numeric_matrix(_get(doc, imu_path), name, imu_path, 7,
                           "[wm(3) rad, vm(3) m/s, t s]")
        if a.shape[0] < 2:
            raise InputError(f"{imu_path} has {a.shape[0]} row; an IMU needs at least 2",
                             file=name, column=imu_path)
        t = a[:, 6].copy()
        check_time(t, name, imu_path)
        dt = np.diff(t)
        gap_idx = np.flatnonzero(dt > GAP_FACTOR * np.median(dt))
        if gap_idx.size and not allow_gaps:
            k = int(gap_idx[0])
            raise InputError(f"time gap at row {k + 2}: {dt[k]:.6g} s after t = {float(t[k])!r} s "
                             f"({gap_idx.size} gaps); allow with allow_gaps=True", file=name,
                             column=imu_path)
        mat_bs = mat_from_axes(code)
        imu = ImuData(t=t, kind="increments", gyro=a[:, 0:3] @ mat_bs.T,
                      accel=a[:, 3:6] @ mat_bs.T, source=name, imu_axes=code,
                      gaps=np.column_stack((t[gap_idx], t[gap_idx + 1])) if gap_idx.size
                      else np.empty((0, 2)))
    avp = None
    if avp_path is not None:
        a = numeric_matrix(_get(doc, avp_path), name, avp_path, 10,
                           "[pitch roll yaw rad, VE VN VU m/s, lat lon rad, h m, t s]")
        check_time(a[:, 9], name, avp_path)
        avp = _avp_frame(a, a[:, 9], name, avp_path)
        avp.attrs.update(source=name, time_origin=None)
    avp0 = None
    avp0_path = find_variable(doc, "avp0")
    if avp0_path is not None:
        a = np.asarray(_get(doc, avp0_path), dtype=np.float64).reshape(-1) \
            if not isinstance(_get(doc, avp0_path), (Mapping, str)) else None
        if a is None or a.size not in (9, 10):
            raise InputError(f"{avp0_path} is {describe(_get(doc, avp0_path))}; expected 9 or "
                             "10 values [att(3) rad, vn(3) m/s, pos(3) rad rad m (, t)]",
                             file=name, column=avp0_path)
        row = numeric_matrix(a[:9], name, avp0_path, 9, "[att, vn, pos]")
        frame = _avp_frame(np.hstack((row, [[0.0]])), np.zeros(1), name, avp0_path)
        avp0 = {c: float(frame[c].iloc[0]) for c in STATE_COLUMNS}
    return PsinsMat(imu=imu, avp=avp, avp0=avp0, variables=tuple(found), source=name)
