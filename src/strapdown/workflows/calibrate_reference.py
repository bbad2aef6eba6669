"""``strapdown calibrate reference``: the used IMU calibrated against a reference SINS.

Both records are read with :func:`strapdown.io.load.load_imu` (any format;
declared units, axes, mounting). The used unit's increments are brought onto the
reference's time tags when they differ: the cumulative sums of its angle and
velocity increments are interpolated linearly at the reference times and
differenced (exact for increments that are constant over a sample, second order
otherwise; the records must overlap by at least :data:`MIN_WINDOWS` windows).
:func:`strapdown.calibration.reference.calibrate_against_reference` then solves
for ``K_g, b_g, (G), K_a, b_a``, the mounting and the lever arm (thesis 3.5;
Titterton & Weston ch. 15), each with its σ, and the calibration TOML is written. The
residual report gives the RMS per triad and axis and lists the windows more than
:data:`OUTLIER_SIGMA` RMS off (:func:`window_residuals`; nothing is dropped).
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from ..calibration.model import save_calibration
from ..calibration.reference import ObservabilityError, calibrate_against_reference
from ..errors import AlgorithmError, InputError
from ..io.load import ImuOptions, load_imu

__all__ = ["MIN_WINDOWS", "OUTLIER_SIGMA", "resample_increments", "run_reference",
           "window_residuals"]

#: Fewest averaging windows the overlap of the two records must hold.
MIN_WINDOWS = 20


def resample_increments(t_src: np.ndarray, dth: np.ndarray, dv: np.ndarray,
                        t_dst: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Increments over ``(t_dst[k-1], t_dst[k]]`` from increments over the source's
    intervals (cumulative sums interpolated linearly; row 0 zero)."""
    out = []
    for inc in (dth, dv):
        cum = np.cumsum(inc, axis=0)                     # integral up to t_src[k]
        at = np.column_stack([np.interp(t_dst, t_src, cum[:, i]) for i in range(3)])
        d = np.zeros_like(at)
        d[1:] = np.diff(at, axis=0)
        out.append(d)
    return out[0], out[1]


def _vector(text: str | None, option: str, scale: float = 1.0) -> np.ndarray | None:
    if text is None:
        return None
    try:
        v = np.array([float(x) for x in str(text).split(",")])
    except ValueError:
        v = np.array([])
    if v.size != 3 or not np.all(np.isfinite(v)):
        from ..errors import OptionError
        raise OptionError(f"'{text}': expected three comma-separated numbers", option)
    return v * scale


#: Normalised window residual above which a window is listed as an outlier (not dropped).
OUTLIER_SIGMA = 4.0


def window_residuals(res) -> tuple[dict[str, np.ndarray], list[dict[str, Any]]]:
    """Residuals of every averaging window under the estimated model, and the windows whose
    residual exceeds :data:`OUTLIER_SIGMA` times its axis's RMS (listed, never dropped).

    ``r_g = ubar_g - K_g C_ur wbar - b_g - G C_ur y``, ``r_a = ubar_a - K_a C_ur (fbar + L l)
    - b_a`` (module notes of :mod:`strapdown.calibration.reference`).
    """
    wd, cal, c_ur = res.windows, res.calibration, res.mat_ur
    y = wd.f + np.einsum("nij,j->ni", wd.lever, res.lever_arm)
    pred_g = wd.w @ (cal.gyro.matrix @ c_ur).T + cal.gyro.bias
    if cal.gyro.g_sensitivity is not None:
        pred_g = pred_g + y @ (cal.gyro.g_sensitivity @ c_ur).T
    pred_a = y @ (cal.accel.matrix @ c_ur).T + cal.accel.bias
    residuals = {"gyro": wd.u_gyro - pred_g, "accel": wd.u_accel - pred_a}
    outliers = []
    for name, r in residuals.items():
        rms = np.sqrt(np.mean(r ** 2, axis=0))
        z = np.abs(r) / np.where(rms > 0, rms, np.inf)
        for k in np.flatnonzero(z.max(axis=1) > OUTLIER_SIGMA):
            outliers.append({"triad": name, "window": int(k), "t0": float(wd.t0[k]),
                             "t1": float(wd.t1[k]), "normalized": float(z[k].max())})
    return residuals, outliers


def run_reference(imu_path: str | Path, reference_path: str | Path,
                  out: str | Path | None = None, *, imu_options: ImuOptions | None = None,
                  reference_options: ImuOptions | None = None, lever_arm: str | None = None,
                  mounting: str | None = None, window: float = 1.0,
                  g_sensitivity: bool = False) -> dict[str, Any]:
    """Calibrate the IMU of ``imu_path`` against the reference SINS of ``reference_path``.

    Parameters
    ----------
    imu_path, reference_path
        The used unit's and the reference's records (same vehicle, same time scale).
    out
        Calibration TOML to write.
    imu_options, reference_options
        Declarations of each file (:class:`~strapdown.io.load.ImuOptions`).
    lever_arm
        ``"x,y,z"`` [m] of the used unit in reference axes; None: estimated.
    mounting
        ``"roll,pitch,yaw"`` [deg] of the used axes relative to the reference; None:
        defined by the gyro triad (``K_g`` symmetric).
    window
        Averaging window [s].
    g_sensitivity
        Also estimate the gyro g-sensitivity.

    Raises
    ------
    InputError
        Unreadable records, no overlap of at least :data:`MIN_WINDOWS` windows.
    AlgorithmError
        The manoeuvre does not determine the parameters (named).
    """
    from ..io.atomic import check_output_not_input
    check_output_not_input(out, [imu_path, reference_path])
    # the options first: a bad vector is named before the records are read
    lever_arm_m = _vector(lever_arm, "--lever-arm")
    mounting_rad = _vector(mounting, "--mounting-used", math.pi / 180.0)
    used = load_imu(imu_path, imu_options)
    ref = load_imu(reference_path, reference_options)
    t, dth_r, dv_r = ref.increments()
    tu, dth_u, dv_u = used.increments()
    lo, hi = max(t[0], tu[0]), min(t[-1], tu[-1])
    if hi - lo < MIN_WINDOWS * window:
        raise InputError(f"the records overlap for {max(hi - lo, 0.0):.3g} s "
                         f"([{lo:.6g}, {hi:.6g}]); at least {MIN_WINDOWS} windows of "
                         f"--window {window:g} s are needed (same time scale? a shorter "
                         "--window?)", file=str(imu_path))
    keep = (t >= lo) & (t <= hi)
    t, dth_r, dv_r = t[keep], dth_r[keep], dv_r[keep]
    dth_r[0] = dv_r[0] = 0.0
    same = tu.size == t.size and np.allclose(tu, t, rtol=0, atol=1e-9)
    if not same:
        dth_u, dv_u = resample_increments(tu, dth_u, dv_u, t)
    try:
        res = calibrate_against_reference(
            t, dth_r, dv_r, dth_u, dv_u, window=window,
            lever_arm=lever_arm_m, mounting=mounting_rad,
            g_sensitivity=g_sensitivity)
    except ObservabilityError as exc:
        raise AlgorithmError(str(exc)) from None
    res.calibration.info.update(source="strapdown calibrate reference", imu=str(imu_path),
                                reference=str(reference_path))
    if out is not None:
        save_calibration(res.calibration, out)
    sigma = res.sigma
    residuals, outliers = window_residuals(res)
    summary: dict[str, Any] = {
        "command": "calibrate reference", "imu": str(imu_path),
        "reference": str(reference_path), "samples": int(t.size),
        "resampled": not same, "window_s": window, "info": res.info,
        "mounting_deg": np.degrees(res.mounting), "lever_arm_m": res.lever_arm,
        "coefficients": [{"parameter": n, "value": float(v), "sigma": float(sigma[n])}
                         for n, v in zip(res.names, res.estimate)],
        "residual_rms": {k: np.sqrt(np.mean(v ** 2, axis=0)) for k, v in residuals.items()},
        "outlier_windows": outliers,
        "out": None if out is None else str(out)}
    for name in ("accel", "gyro"):
        tr = getattr(res.calibration, name)
        summary[name] = {"matrix": tr.matrix, "bias": tr.bias, "sigma": tr.sigma,
                         "g_sensitivity": tr.g_sensitivity, "method": "reference SINS"}
    return summary
