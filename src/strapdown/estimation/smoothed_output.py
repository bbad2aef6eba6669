"""The RTS-smoothed solution at the rate of the forward solution (every IMU output row).

The fixed-interval smoother (:func:`strapdown.estimation.integration.integrate`
with ``smooth=True``) gives the smoothed state at the measurement epochs
``t_k``. Between epochs the forward solution is the navigator's free run from
the posterior of ``t_k``; its error relative to the smoothed solution is
continuous there and jumps at each update. With the corrections

.. math::
    \\delta^{+}_k = \\hat x^{s}_k \\ominus \\hat x^{+}_k, \\qquad
    \\delta^{-}_{k+1} = \\hat x^{s}_{k+1} \\ominus \\hat x^{-}_{k+1}

(smoothed minus forward posterior at ``t_k``, smoothed minus forward prior at
``t_{k+1}``), the smoothed solution at a forward row ``t`` in
``(t_k, t_{k+1}]`` is

.. math:: \\hat x^{s}(t) = \\hat x(t) \\oplus \\Big(\\delta^{+}_k + \\frac{t - t_k}
          {t_{k+1} - t_k} (\\delta^{-}_{k+1} - \\delta^{+}_k)\\Big)

-- the correction interpolated linearly over the interval (the error of a
free-running INS over one GNSS interval is close to linear in time;
Gelb, *Applied Optimal Estimation*, 1974, sec. 5.2 on smoothing between
measurements; Groves 2nd ed., sec. 14.3.2). ``⊖``/``⊕`` are differences of
latitude, longitude, height and NED velocity, and for the attitude the NED
rotation vector ``φ`` with ``C_s = exp([φ×]) C``. At the epochs the result
equals the smoothed epochs exactly. Rows before the first epoch take
``δ⁻`` of the first epoch; rows after the last epoch ``δ⁺`` of the last.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from strapdown import rotation as rot

__all__ = ["smoothed_at_rows"]

_LINEAR = ("lat", "lon", "alt", "VN", "VE", "VD")
_QUAT = ("q_w", "q_x", "q_y", "q_z")


def _delta(target: pd.DataFrame, base: pd.DataFrame) -> np.ndarray:
    """``target ⊖ base`` row by row: 6 linear differences, then the rotation vector."""
    lin = target[list(_LINEAR)].to_numpy(float) - base[list(_LINEAR)].to_numpy(float)
    q_t = target[list(_QUAT)].to_numpy(float)
    q_b = base[list(_QUAT)].to_numpy(float)
    phi = rot.rotvec_from_quat(rot.quat_mult(q_t, rot.quat_conj(q_b)))
    return np.hstack((lin, np.reshape(phi, (-1, 3))))


def smoothed_at_rows(forward: pd.DataFrame, posterior: pd.DataFrame,
                     smoothed: pd.DataFrame) -> pd.DataFrame:
    """The smoothed solution at every row of ``forward`` (module notes).

    Parameters
    ----------
    forward
        Forward (prior) solution rows, indexed by ``t``, trajectory columns
        (``lat, lon`` [deg], ``alt``, ``VN, VE, VD``, ``q_w..q_z``).
    posterior
        Forward posterior at the measurement epochs (same columns).
    smoothed
        Smoothed solution at the same epochs (same columns).

    Returns
    -------
    pandas.DataFrame
        Index ``t`` = the forward rows' times plus the epoch times, columns
        ``lat, lon, alt, VN, VE, VD, roll, pitch, heading`` [deg, m, m/s, deg]
        and ``q_w..q_z``; rows at epoch times are the smoothed epochs.
    """
    te = smoothed.index.to_numpy(float)
    post = posterior.loc[~posterior.index.duplicated(keep="last")].reindex(smoothed.index)
    fwd = forward.loc[~forward.index.duplicated(keep="last")]
    tf = fwd.index.to_numpy(float)
    d_plus = _delta(smoothed, post)
    # prior at t_k: the last forward row at or before the epoch
    j = np.clip(np.searchsorted(tf, te, side="right") - 1, 0, len(tf) - 1)
    d_minus = _delta(smoothed, fwd.iloc[j])
    k = np.searchsorted(te, tf, side="left")           # row in (t_{k-1}, t_k]
    inside = (k > 0) & (k < len(te))
    corr = np.empty((len(tf), 9))
    corr[k == 0] = d_minus[0]
    corr[k >= len(te)] = d_plus[-1]
    ki = k[inside]
    w = ((tf[inside] - te[ki - 1]) / (te[ki] - te[ki - 1]))[:, None]
    corr[inside] = d_plus[ki - 1] + w * (d_minus[ki] - d_plus[ki - 1])
    lin = fwd[list(_LINEAR)].to_numpy(float) + corr[:, :6]
    q = rot.quat_mult(rot.quat_from_rotvec(corr[:, 6:]), fwd[list(_QUAT)].to_numpy(float))
    q = q * np.sign(q[:, :1] + (q[:, :1] == 0))
    rows = pd.DataFrame(np.hstack((lin, q)), columns=list(_LINEAR + _QUAT),
                        index=pd.Index(tf, name="t"))
    at_epochs = smoothed[list(_LINEAR + _QUAT)]
    rows = rows[~np.isin(tf, te)]
    out = pd.concat([rows, at_epochs]).sort_index(kind="stable")
    roll, pitch, heading = rot.rph_from_quat(out[list(_QUAT)].to_numpy(float))
    out["roll"] = np.degrees(roll)
    out["pitch"] = np.degrees(pitch)
    out["heading"] = np.mod(np.degrees(heading), 360.0)
    out.index.name = "t"
    return out[list(_LINEAR) + ["roll", "pitch", "heading"] + list(_QUAT)]
