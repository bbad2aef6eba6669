"""Reader of the Kingston 2008 car drive (NavINST lab data, MATLAB files).

The data set (downtown Kingston, Canada, 2008-06-23; MIT licence) lives outside
the repository, by default in ``../shared/data/kingston-2008`` relative to the
working directory. :func:`read_kingston` loads it into the package's data
types:

``imu``
    :class:`~strapdown.io.imu_csv.ImuData` (rates) in body FRD axes. The file
    ``f_w_IMSseconds_dt.mat`` stores the axes x-right, y-forward, z-up
    (``RFU``); they are rotated with ``mat_from_axes("RFU")``:
    ``f_frd = (f_y, f_x, -f_z)``, ``w_frd = (w_y, w_x, -w_z)``. Units as
    stored (rad/s, m/s²); ``t`` in GPS seconds of week; 10 Hz.
``reference``
    Trajectory DataFrame (``lat, lon, alt, VN, VE, VD, roll, pitch, heading,
    q_w .. q_z``) from the SPAN ``INSPVA`` solution at 1 Hz.
``gnss``
    GNSS fix DataFrame from ``BESTGPSPOS`` + ``BESTGPSVEL`` at their common
    epochs, with ``stale`` and ``large_sigma`` flags (nothing dropped).
``static_interval``
    ``(t0, t1)`` of the initial static period, detected from the IMU.
``odometer``
    OBD-II vehicle speed at 1 Hz (``speed`` [m/s]).

SPAN attitude convention
------------------------
SPAN gives the attitude of its ``RFU`` body frame in the local ENU frame as
azimuth ``A`` (clockwise from north, about -z), then pitch ``p`` about x
(right), then roll ``r`` about y (forward):
``C^{enu}_{rfu} = R_z(-A) R_x(p) R_y(r)`` (NovAtel SPAN manual, INSPVA log).
Positive pitch raises the nose, positive roll lowers the right side, and the
sequence (azimuth about the vertical, pitch about the lateral axis, roll about
the longitudinal axis) is the same as ours, ``mat_nb = Rz(heading) Ry(pitch)
Rx(roll)`` on FRD. :func:`read_kingston` nevertheless builds

.. math:: C^{n}_{b} = T_{ned,enu}\\, R_z(-A) R_x(p) R_y(r)\\, C^{rfu}_{frd}

and takes ``roll, pitch, heading`` from it with
:func:`strapdown.rotation.rph_from_mat` (Groves 2nd ed., section 2.2.2):
they equal SPAN's ``(r, p, A mod 360)`` to rounding (1e-15 deg on this drive).

The signs were checked against the data (1 s means of the FRD IMU at the
reference epochs; see ``tests/io/test_kingston.py``): ``f_x - dV/dt``
against ``g sin(pitch)`` correlates 0.93 (slope 0.98); ``f_y - V dψ/dt``
against ``-g sin(roll) cos(pitch)`` correlates 0.98 (slope 1.01), where a
wrong sign would give -1; the pitch follows ``atan(v_u / V)`` on hills
(correlation 0.95, slope 0.97); the static accelerometer gives pitch -0.34°,
roll -0.25° against SPAN's -0.31°, -0.20°. (The roll itself is nearly
uncorrelated with the rightward centripetal acceleration, -0.12: the car body
rolls slightly outward in turns and road camber dominates, so that is not a
usable sign test.)

Geoid undulation
----------------
``BESTGPSPOS`` gives the altitude above mean sea level. The undulation ``N``
(ellipsoidal = MSL + N) is estimated from the data as the median of
``INS_Alt - BGP_Alt`` over the common epochs that are neither stale nor
large-σ (3,236 epochs): ``N = -33.99 m``, robust spread (1.4826 MAD) 1.8 m,
5-95 % range -39.5 .. -31.3 m; over the static period -33.90 m with a
standard deviation of 0.58 m. It absorbs any vertical lever arm
between the GNSS antenna and the SPAN output point.

GNSS defects
------------
``stale``: an epoch whose position, σ and velocity all repeat the previous
epoch exactly (:func:`strapdown.io.gnss_csv.find_stale`; 42 epochs).
``large_sigma``: ``max(sigma_n, sigma_e)`` above ``large_sigma`` [m]
(default 10 m; 260 epochs, whose median horizontal error against the
reference is about 5 m, against 0.9 m for the others). The velocity is taken
from ``BGV_vn, BGV_ve, -BGV_vu``; ``BGV_hor_spd``/``BGV_az`` disagree with
them at 10 epochs (by up to 14 m/s) and are not used. No velocity σ is
logged.
"""
from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from strapdown.errors import InputError
from strapdown.io.axes import mat_from_axes
from strapdown.io.gnss_csv import find_stale
from strapdown.io.imu_csv import GAP_FACTOR, ImuData
from strapdown.rotation import quat_from_mat, rph_from_mat

__all__ = ["DEFAULT_ROOT", "IMU_FILE", "INSPVA_FILE", "BESTGPSPOS_FILE", "BESTGPSVEL_FILE",
           "ODOMETER_FILE", "IMU_AXES", "KingstonDrive", "read_kingston", "read_kingston_imu",
           "read_kingston_gnss", "read_kingston_reference",
           "find_static_interval", "spa_to_mat_nb"]

#: Default location of the data set (relative to the working directory).
DEFAULT_ROOT = "../shared/data/kingston-2008"
IMU_FILE = "f_w_IMSseconds_dt.mat"
INSPVA_FILE = "rover/Mat/INSPVA.mat"
BESTGPSPOS_FILE = "rover/Mat/BESTGPSPOS.mat"
BESTGPSVEL_FILE = "rover/Mat/BESTGPSVEL.mat"
ODOMETER_FILE = "OBDII_Speed/CarChip_Speed_interpolated.mat"
#: Axes of the IMU as stored: x right, y forward, z up.
IMU_AXES = "RFU"

# ENU -> NED.
_T_NED_ENU = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])


@dataclass(frozen=True, eq=False)
class KingstonDrive:
    """The Kingston 2008 drive in the package's data types.

    Attributes
    ----------
    imu : ImuData
        Rates, FRD body axes, ``t`` in GPS seconds of week (10 Hz).
    reference : pandas.DataFrame
        SPAN INSPVA trajectory (1 Hz), trajectory format, ellipsoidal ``alt``.
    gnss : pandas.DataFrame
        BESTGPSPOS + BESTGPSVEL fixes, ellipsoidal ``alt``; columns
        ``lat, lon, alt, sigma_n, sigma_e, sigma_d, VN, VE, VD, stale,
        large_sigma, alt_msl``; ``attrs``: ``n_stale``, ``n_large_sigma``,
        ``geoid_undulation``.
    static_interval : tuple of float
        ``(t0, t1)`` [s] of the initial static period.
    odometer : pandas.DataFrame
        OBD-II speed, column ``speed`` [m/s], index ``t`` (1 Hz).
    geoid_undulation : float
        ``N`` [m] used for ``gnss.alt = alt_msl + N``.
    geoid_spread : dict
        Spread of ``INS_Alt - BGP_Alt``: ``robust_std`` (1.4826 MAD),
        ``p05``, ``p95``, ``static_median``, ``static_std`` [m].
    root : str
        Data folder.
    """

    imu: ImuData
    reference: pd.DataFrame
    gnss: pd.DataFrame
    static_interval: tuple[float, float]
    odometer: pd.DataFrame
    geoid_undulation: float
    geoid_spread: dict
    root: str

    def describe(self) -> dict[str, Any]:
        """Summary: durations, rates, time steps, gaps, defect counts, undulation."""
        t = self.imu.t
        dt = np.diff(t)
        ref = self.reference
        tr = ref.index.to_numpy()
        speed = np.hypot(ref["VN"].to_numpy(), ref["VE"].to_numpy())
        t0, t1 = self.static_interval
        return {
            "root": self.root,
            "imu": {"samples": len(self.imu), "t_start": float(t[0]), "t_end": float(t[-1]),
                    "duration_s": float(t[-1] - t[0]), "rate_hz": float(1.0 / np.median(dt)),
                    "dt_median_s": float(np.median(dt)), "dt_min_s": float(dt.min()),
                    "dt_max_s": float(dt.max()), "gaps": int(self.imu.gaps.shape[0]),
                    "axes_stored": IMU_AXES, "axes": "FRD"},
            "static": {"t0": float(t0), "t1": float(t1), "duration_s": float(t1 - t0)},
            "reference": {"epochs": len(ref), "duration_s": float(tr[-1] - tr[0]),
                          "rate_hz": float(1.0 / np.median(np.diff(tr))),
                          "distance_m": float(np.trapezoid(speed, tr)),
                          "max_speed_mps": float(speed.max())},
            "gnss": {"epochs": len(self.gnss), "stale": int(self.gnss["stale"].sum()),
                     "large_sigma": int(self.gnss["large_sigma"].sum()),
                     "large_sigma_threshold_m": float(self.gnss.attrs["large_sigma_threshold"]),
                     "geoid_undulation_m": float(self.geoid_undulation),
                     "geoid_spread_m": dict(self.geoid_spread)},
            "odometer": {"epochs": len(self.odometer),
                         "max_speed_mps": float(self.odometer["speed"].max())},
        }


def _load(root: Path, rel: str, names: list[str]) -> dict[str, np.ndarray]:
    from scipy.io import loadmat

    path = root / rel
    if not path.is_file():
        raise InputError(f"Kingston 2008 data file not found (data folder '{root}'); expected "
                         f"{rel} from the Kingston 2008 data set", file=str(path))
    try:
        mat = loadmat(path, squeeze_me=True, struct_as_record=False)
    except Exception as exc:  # noqa: BLE001 - any reader failure is bad input
        raise InputError(f"cannot read MATLAB file: {exc}", file=str(path)) from exc
    out = {}
    for name in names:
        obj: Any = mat
        try:
            for part in name.split("."):
                obj = obj[part] if isinstance(obj, dict) else getattr(obj, part)
        except (KeyError, AttributeError):
            raise InputError(f"variable '{name}' missing; expected {', '.join(names)}",
                             file=str(path), column=name) from None
        arr = np.atleast_1d(np.asarray(obj, dtype=np.float64))
        out[name] = arr
    n = {v.size for v in out.values()}
    if len(n) != 1:
        raise InputError("variables of different lengths: " + ", ".join(
            f"{k} {v.size}" for k, v in out.items()), file=str(path))
    return out


def spa_to_mat_nb(roll: np.ndarray, pitch: np.ndarray, azimuth: np.ndarray) -> np.ndarray:
    """``mat_nb`` (FRD body to NED) from SPAN roll, pitch, azimuth [rad].

    .. math:: C^{n}_{b} = T_{ned,enu}\\, R_z(-A) R_x(p) R_y(r)\\, C^{rfu}_{frd}

    (SPAN rotation order z, x, y on its RFU body frame in ENU; NovAtel SPAN
    manual, INSPVA; Groves 2nd ed., section 2.2.)
    """
    r, p, a = (np.asarray(x, dtype=np.float64) for x in (roll, pitch, azimuth))
    z = np.zeros_like(r)
    o = np.ones_like(r)

    def stack(rows):
        return np.stack([np.stack(row, axis=-1) for row in rows], axis=-2)

    ca, sa = np.cos(-a), np.sin(-a)
    cp, sp = np.cos(p), np.sin(p)
    cr, sr = np.cos(r), np.sin(r)
    rz = stack([[ca, -sa, z], [sa, ca, z], [z, z, o]])
    rx = stack([[o, z, z], [z, cp, -sp], [z, sp, cp]])
    ry = stack([[cr, z, sr], [z, o, z], [-sr, z, cr]])
    return _T_NED_ENU @ rz @ rx @ ry @ mat_from_axes(IMU_AXES).T


def find_static_interval(t: np.ndarray, gyro: np.ndarray, accel: np.ndarray, *,
                         window: float = 1.0, gyro_threshold: float = np.radians(1.0),
                         accel_threshold: float = 0.3, margin: float = 2.0
                         ) -> tuple[float, float]:
    """Initial static period of an IMU record.

    The record is cut into windows of ``window`` seconds; a window is moving
    when its mean ``|ω|`` exceeds ``gyro_threshold`` [rad/s] or the standard
    deviation of a specific-force component exceeds ``accel_threshold``
    [m/s²]. ``t1`` is the start of the first moving window minus ``margin``
    (the pull-away starts before the rotation is visible). The defaults are 3x
    above the largest disturbance in the Kingston static period (mean |ω| in
    1 s up to 0.32 °/s, σ_f up to 0.10 m/s²: people in the car).

    Returns
    -------
    (t0, t1)
        ``t[0]`` and the end of the static period [s].
    """
    t = np.asarray(t, dtype=np.float64)
    dt = float(np.median(np.diff(t)))
    n = max(int(round(window / dt)), 2)
    k = t.size // n
    if k < 2:
        raise ValueError("record too short for static detection")
    w = np.linalg.norm(np.asarray(gyro)[:k * n], axis=1).reshape(k, n).mean(axis=1)
    f = np.asarray(accel)[:k * n].reshape(k, n, 3).std(axis=1).max(axis=1)
    moving = np.flatnonzero((w > gyro_threshold) | (f > accel_threshold))
    if moving.size == 0:
        return float(t[0]), float(t[-1])
    t1 = t[moving[0] * n] - margin
    return float(t[0]), float(max(t1, t[0]))


_IMU_VARIABLES = ["IMU_second", "f.x", "f.y", "f.z", "w.x", "w.y", "w.z"]


def _imu_from(imu_raw: dict[str, np.ndarray], path: str) -> ImuData:
    """The IMU variables of ``f_w_IMSseconds_dt.mat``: RFU -> FRD, GPS seconds of week."""
    t = imu_raw["IMU_second"]
    if not np.all(np.diff(t) > 0):
        k = int(np.argmax(np.diff(t) <= 0))
        raise InputError(f"IMU_second not strictly increasing at sample {k + 1}", file=path,
                         column="IMU_second")
    mat = mat_from_axes(IMU_AXES)
    gyro = np.column_stack([imu_raw[c] for c in ("w.x", "w.y", "w.z")]) @ mat.T
    accel = np.column_stack([imu_raw[c] for c in ("f.x", "f.y", "f.z")]) @ mat.T
    dt = np.diff(t)
    gi = np.flatnonzero(dt > GAP_FACTOR * np.median(dt))
    gaps = np.column_stack((t[gi], t[gi + 1])) if gi.size else np.empty((0, 2))
    return ImuData(t=t, kind="rates", gyro=gyro, accel=accel, source=path, gaps=gaps,
                   imu_axes=IMU_AXES, time_origin="week")


_INS_VARIABLES = ["INS_second", "INS_Lat", "INS_Long", "INS_Alt", "INS_vn", "INS_ve",
                  "INS_vu", "INS_Roll", "INS_Pitch", "INS_Azi"]


def _reference_from(ins: dict[str, np.ndarray], source: str) -> pd.DataFrame:
    """The SPAN ``INSPVA`` solution as a trajectory frame (module notes: attitude)."""
    mat_nb = spa_to_mat_nb(np.radians(ins["INS_Roll"]), np.radians(ins["INS_Pitch"]),
                           np.radians(ins["INS_Azi"]))
    roll, pitch, heading = rph_from_mat(mat_nb)
    q = quat_from_mat(mat_nb)
    q = q * np.where(q[:, :1] < 0.0, -1.0, 1.0)
    reference = pd.DataFrame({
        "lat": ins["INS_Lat"], "lon": ins["INS_Long"], "alt": ins["INS_Alt"],
        "VN": ins["INS_vn"], "VE": ins["INS_ve"], "VD": -ins["INS_vu"],
        "roll": np.degrees(roll), "pitch": np.degrees(pitch),
        "heading": np.mod(np.degrees(heading), 360.0),
        "q_w": q[:, 0], "q_x": q[:, 1], "q_y": q[:, 2], "q_z": q[:, 3],
    }, index=pd.Index(ins["INS_second"], name="t"))
    reference["heading"] = reference["heading"].where(reference["heading"] < 360.0, 0.0)
    reference.attrs.update(source=source, time_origin="week", gps_week=None)
    return reference


def read_kingston_reference(path: str | os.PathLike) -> pd.DataFrame:
    """The SPAN reference trajectory from ``INSPVA.mat`` alone (as ``read_kingston(...)
    .reference``; ``t`` in GPS seconds of week)."""
    p = Path(path)
    return _reference_from(_load(p.parent, p.name, _INS_VARIABLES), str(p))


def read_kingston_gnss(path: str | os.PathLike) -> pd.DataFrame:
    """The receiver's fixes from ``BESTGPSPOS.mat`` alone, with the velocity of the
    ``BESTGPSVEL.mat`` beside it at the common epochs (when that file is there).

    The GNSS fix frame of :mod:`strapdown.io.gnss_csv` (``t`` in GPS seconds of week,
    ``time_origin="week"``). ``alt`` is the height as logged, above mean sea level: the
    geoid undulation that :func:`read_kingston` takes from the SPAN reference is not in
    this file (a constant height offset, harmless to a loosely coupled filter whose IMU
    has no absolute height); ``stale`` repeats flagged.
    """
    p = Path(path)
    pos = _load(p.parent, p.name, ["BGP_second", "BGP_Lat", "BGP_Long", "BGP_Alt",
                                   "BGP_Lat_std", "BGP_Long_std", "BGP_Alt_std"])
    cols = {"lat": pos["BGP_Lat"], "lon": pos["BGP_Long"], "alt": pos["BGP_Alt"],
            "sigma_n": pos["BGP_Lat_std"], "sigma_e": pos["BGP_Long_std"],
            "sigma_d": pos["BGP_Alt_std"]}
    t = pos["BGP_second"]
    vel_file = p.with_name(Path(BESTGPSVEL_FILE).name)
    if vel_file.is_file():
        vel = _load(p.parent, vel_file.name, ["BGV_second", "BGV_vn", "BGV_ve", "BGV_vu"])
        t, ip, iv = np.intersect1d(t, vel["BGV_second"], return_indices=True)
        cols = {k: v[ip] for k, v in cols.items()}
        cols.update(VN=vel["BGV_vn"][iv], VE=vel["BGV_ve"][iv], VD=-vel["BGV_vu"][iv])
    gnss = pd.DataFrame(cols, index=pd.Index(t, name="t"))
    gnss["stale"] = find_stale(gnss.to_numpy())
    gnss.attrs.update(source=str(p), time_origin="week", gps_week=None,
                      height="above mean sea level (as logged)")
    return gnss


def read_kingston_imu(path: str | os.PathLike) -> ImuData:
    """The IMU of the Kingston data set from its file ``f_w_IMSseconds_dt.mat`` alone
    (rates, FRD, ``t`` in GPS seconds of week; as ``read_kingston(...).imu``)."""
    p = Path(path)
    return _imu_from(_load(p.parent, p.name, _IMU_VARIABLES), str(p))


def read_kingston(root: str | os.PathLike = DEFAULT_ROOT, *, large_sigma: float = 10.0,
                  geoid_undulation: float | None = None) -> KingstonDrive:
    """Read the Kingston 2008 car drive.

    Parameters
    ----------
    root
        Data folder (``kingston-2008``), relative to the working directory or
        absolute.
    large_sigma
        Threshold [m] on ``max(sigma_n, sigma_e)`` for the ``large_sigma`` flag.
    geoid_undulation
        ``N`` [m] to use instead of the value estimated from the data.

    Returns
    -------
    KingstonDrive

    Raises
    ------
    InputError
        A missing or unreadable file (naming its path), a missing variable or
        inconsistent lengths.
    """
    root = Path(root)
    imu_raw = _load(root, IMU_FILE, _IMU_VARIABLES)
    ins = _load(root, INSPVA_FILE, _INS_VARIABLES)
    pos = _load(root, BESTGPSPOS_FILE, ["BGP_second", "BGP_Lat", "BGP_Long", "BGP_Alt",
                                        "BGP_Lat_std", "BGP_Long_std", "BGP_Alt_std"])
    vel = _load(root, BESTGPSVEL_FILE, ["BGV_second", "BGV_vn", "BGV_ve", "BGV_vu"])
    odo = _load(root, ODOMETER_FILE, ["CarChip_second_1HZ", "CarChip_Speed_1HZ"])

    imu = _imu_from(imu_raw, str(root / IMU_FILE))

    reference = _reference_from(ins, str(root / INSPVA_FILE))
    tr = ins["INS_second"]

    # GNSS at the common epochs of BESTGPSPOS and BESTGPSVEL.
    tg, ip, iv = np.intersect1d(pos["BGP_second"], vel["BGV_second"], return_indices=True)
    gnss = pd.DataFrame({
        "lat": pos["BGP_Lat"][ip], "lon": pos["BGP_Long"][ip], "alt_msl": pos["BGP_Alt"][ip],
        "sigma_n": pos["BGP_Lat_std"][ip], "sigma_e": pos["BGP_Long_std"][ip],
        "sigma_d": pos["BGP_Alt_std"][ip],
        "VN": vel["BGV_vn"][iv], "VE": vel["BGV_ve"][iv], "VD": -vel["BGV_vu"][iv],
    }, index=pd.Index(tg, name="t"))
    compare = ["lat", "lon", "alt_msl", "sigma_n", "sigma_e", "sigma_d", "VN", "VE", "VD"]
    stale = find_stale(gnss[compare].to_numpy())
    big = np.maximum(gnss["sigma_n"].to_numpy(), gnss["sigma_e"].to_numpy()) > large_sigma

    _, jg, jr = np.intersect1d(tg, tr, return_indices=True)
    good = ~(stale[jg] | big[jg])
    diff = ins["INS_Alt"][jr] - gnss["alt_msl"].to_numpy()[jg]
    t0, t1 = find_static_interval(imu.t, imu.gyro, imu.accel)
    in_static = (tg[jg] >= t0) & (tg[jg] <= t1) & good
    med = float(np.median(diff[good]))
    spread = {"robust_std": float(1.4826 * np.median(np.abs(diff[good] - med))),
              "p05": float(np.percentile(diff[good], 5)),
              "p95": float(np.percentile(diff[good], 95)),
              "static_median": float(np.median(diff[in_static])) if in_static.any() else np.nan,
              "static_std": float(np.std(diff[in_static])) if in_static.any() else np.nan,
              "epochs": int(good.sum())}
    n_und = med if geoid_undulation is None else float(geoid_undulation)
    gnss.insert(2, "alt", gnss["alt_msl"] + n_und)
    gnss = gnss[["lat", "lon", "alt", "sigma_n", "sigma_e", "sigma_d", "VN", "VE", "VD",
                 "alt_msl"]].copy()
    gnss.insert(9, "stale", stale)
    gnss.insert(10, "large_sigma", big)
    gnss.attrs.update(source=f"{root / BESTGPSPOS_FILE} + {root / BESTGPSVEL_FILE}",
                      n_stale=int(stale.sum()), n_large_sigma=int(big.sum()),
                      large_sigma_threshold=float(large_sigma), geoid_undulation=n_und)

    odometer = pd.DataFrame({"speed": odo["CarChip_Speed_1HZ"]},
                            index=pd.Index(odo["CarChip_second_1HZ"], name="t"))
    odometer.attrs.update(source=str(root / ODOMETER_FILE))

    return KingstonDrive(imu=imu, reference=reference, gnss=gnss, static_interval=(t0, t1),
                         odometer=odometer, geoid_undulation=n_und, geoid_spread=spread,
                         root=str(root))
