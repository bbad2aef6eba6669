"""Error metrics of a trajectory against a reference (truth) trajectory."""
from __future__ import annotations

import numpy as np
import pandas as pd

from .. import earth
from .. import rotation as rot

__all__ = ["trajectory_errors", "error_summary", "interpolate_trajectory",
           "trajectory_quaternions"]

ARCSEC = np.pi / 180 / 3600


def trajectory_errors(est: pd.DataFrame, truth: pd.DataFrame) -> pd.DataFrame:
    """Position [m, NED], velocity [m/s, NED] and attitude [arcsec] errors, est - truth.

    Both frames are trajectory frames (see :mod:`strapdown`) on the same time
    index (rows are matched by time; times missing from ``truth`` are an error).
    The position error is resolved in NED at the true point using the radii of
    curvature; the attitude error ``att_n, att_e, att_d`` is the rotation vector of
    ``dq = q_nb_est ⊗ q_nb_true*`` (so that ``q_nb_est = dq ⊗ q_nb_true``: the small
    rotation, resolved in NED, from the true to the estimated NED attitude, Groves'
    ``δψ``) and ``att_err`` its angle. It is the *negative* of the phi angle of
    :mod:`strapdown.estimation.error_model` (``C_est = (I - [phi x]) C_true``): compare
    with a filter's attitude states as ``phi = -(att_n, att_e, att_d)``.
    """
    truth = truth.reindex(est.index)
    if truth.isna().any().any():
        raise ValueError("truth trajectory lacks some of the estimate's time stamps")
    lat = np.radians(truth["lat"].to_numpy())
    alt = truth["alt"].to_numpy()
    r_m, r_n = earth.radii_of_curvature(lat)
    dlat = np.radians(est["lat"].to_numpy() - truth["lat"].to_numpy())
    dlon = np.radians(((est["lon"] - truth["lon"] + 180.0) % 360.0 - 180.0).to_numpy())
    q_t = truth[["q_w", "q_x", "q_y", "q_z"]].to_numpy()
    q_e = est[["q_w", "q_x", "q_y", "q_z"]].to_numpy()
    # attitude error in NED: q_e = dq ⊗ q_t, dq = q_e ⊗ q_t*
    dq = rot.quat_mult(q_e, rot.quat_conj(q_t))
    rv = rot.rotvec_from_quat(rot.quat_normalize(dq)) / ARCSEC
    return pd.DataFrame({
        "north": dlat * (r_m + alt), "east": dlon * (r_n + alt) * np.cos(lat),
        "down": -(est["alt"].to_numpy() - alt),
        "VN": est["VN"].to_numpy() - truth["VN"].to_numpy(),
        "VE": est["VE"].to_numpy() - truth["VE"].to_numpy(),
        "VD": est["VD"].to_numpy() - truth["VD"].to_numpy(),
        "att_n": rv[:, 0], "att_e": rv[:, 1], "att_d": rv[:, 2],
        "att_err": np.linalg.norm(rv, axis=1)}, index=est.index)


def error_summary(err: pd.DataFrame) -> dict[str, float]:
    """Maximum position, velocity and attitude error norms of :func:`trajectory_errors`."""
    pos = np.linalg.norm(err[["north", "east", "down"]].to_numpy(), axis=1)
    vel = np.linalg.norm(err[["VN", "VE", "VD"]].to_numpy(), axis=1)
    return {"pos_err_m": float(pos.max()), "vel_err_mps": float(vel.max()),
            "att_err_arcsec": float(err["att_err"].max())}


def trajectory_quaternions(frame: pd.DataFrame) -> np.ndarray:
    """``q_nb`` rows of a trajectory frame (from ``q_*`` or roll/pitch/heading [deg])."""
    if all(c in frame.columns for c in ("q_w", "q_x", "q_y", "q_z")):
        return frame[["q_w", "q_x", "q_y", "q_z"]].to_numpy(float)
    rph = np.radians(frame[["roll", "pitch", "heading"]].to_numpy(float))
    return np.atleast_2d(rot.quat_from_rph(rph[:, 0], rph[:, 1], rph[:, 2]))


def interpolate_trajectory(traj: pd.DataFrame, times) -> pd.DataFrame:
    """A trajectory (e.g. the truth) at ``times`` inside its span; rows outside are dropped.

    Linear in latitude, longitude (unwrapped), height and velocity; spherical
    linear (slerp) in attitude, from the ``q_*`` columns or else roll, pitch,
    heading (Shoemake, "Animating rotation with quaternion curves", SIGGRAPH 1985).

    Parameters
    ----------
    traj
        Trajectory frame indexed by ``t`` (increasing).
    times
        Times [s].

    Returns
    -------
    DataFrame
        Index ``t`` (the times inside ``[t_0, t_end]``), ``lat, alt, VN, VE, VD, lon,
        q_w, q_x, q_y, q_z``.
    """
    from scipy.spatial.transform import Slerp

    tt = traj.index.to_numpy(float)
    times = np.asarray(times, dtype=float)
    times = times[(times >= tt[0] - 1e-9) & (times <= tt[-1] + 1e-9)]
    ti = np.clip(times, tt[0], tt[-1])
    out = {c: np.interp(ti, tt, traj[c].to_numpy(float)) for c in ("lat", "alt", "VN", "VE",
                                                                   "VD")}
    out["lon"] = np.interp(ti, tt, np.degrees(np.unwrap(np.radians(traj["lon"].to_numpy(
        float)))))
    q = trajectory_quaternions(traj)
    qi = (np.repeat(q[:1], len(ti), axis=0) if len(tt) == 1
          else rot.from_scipy(Slerp(tt, rot.to_scipy(q))(ti)))
    for i, c in enumerate(("q_w", "q_x", "q_y", "q_z")):
        out[c] = qi[:, i]
    return pd.DataFrame(out, index=pd.Index(times, name="t"))

