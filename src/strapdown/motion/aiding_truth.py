"""Truth trajectory of the simulated aiding sensors, interpolated to the
measurement epochs, at the sensor's lever arm (:class:`TruthInterpolator`), and
the epochs themselves (:func:`measurement_epochs`).

Truth at the measurement times (:class:`TruthInterpolator`)
------------------------------------------------------------
The truth may be sampled at any times; it is interpolated to the
measurement epochs, which are the integer multiples ``k / rate`` inside the
truth span:

- position: cubic Hermite interpolation of the ECEF position ``r_e`` with the
  ECEF velocity ``v_e = mat_en v_n`` as its derivative
  (:class:`scipy.interpolate.CubicHermiteSpline`; error ``O(h^4)`` in the
  truth step ``h``, exact for motions of constant acceleration);
- velocity: not-a-knot cubic spline of ``v_e`` (``O(h^4)``);
- attitude: :class:`scipy.spatial.transform.RotationSpline` of ``q_nb``
  (rotation vector cubic between samples, continuous angular rate);
- body rate ``w_eb_b`` (for the lever arm): either the derivative of that
  attitude spline, which is ``w_nb_b``, plus the transport rate,
  ``w_eb_b = w_nb_b + mat_bn w_en_n`` (Groves 2nd ed. eq. 2.56 / 5.37), or,
  given ``body_rate`` (gyro-like ``w_ib_b`` [rad/s] as a DataFrame with
  ``gyro_x, gyro_y, gyro_z`` or an array at the truth times),
  ``w_eb_b = w_ib_b - mat_bn w_ie_n`` interpolated by a cubic spline.

A measurement epoch that coincides exactly with a truth sample takes the truth
values of that sample unchanged (position, velocity, attitude), so giving
the truth at the measurement epochs avoids interpolation altogether.

Lever arm
---------
A sensor at the body-frame lever arm ``l_b`` from the IMU (antenna phase
centre, radar reflector, baro port, wheel contact point) is at
``r_a = r_e + mat_eb l_b`` and moves with
``v_a = v_e + mat_eb (w_eb_b x l_b)`` (Groves 2nd ed. eq. 14.121-14.122);
its NED velocity is resolved at its own position.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import CubicHermiteSpline, CubicSpline
from scipy.spatial.transform import RotationSpline

from .. import earth, rotation
from ..errors import InputError

__all__ = ["TruthInterpolator", "measurement_epochs"]

# ----------------------------------------------------------------------------- truth
def _truth_times(df: pd.DataFrame) -> NDArray:
    t = df["t"].to_numpy() if "t" in df.columns else df.index.to_numpy()
    return np.ascontiguousarray(t, dtype=np.float64)


def _column(df: pd.DataFrame, name: str) -> NDArray:
    if name not in df.columns:
        raise InputError(f"truth trajectory has no column '{name}'; expected lat, lon, alt, "
                         "VN, VE, VD and q_w, q_x, q_y, q_z or roll, pitch, heading",
                         column=name)
    v = np.ascontiguousarray(df[name].to_numpy(), dtype=np.float64)
    bad = np.flatnonzero(~np.isfinite(v))
    if bad.size:
        raise InputError(f"truth trajectory: non-finite {name} at row {int(bad[0])}",
                         column=name)
    return v


def _mv(m: NDArray, v: NDArray) -> NDArray:
    return np.einsum("...ij,...j->...i", m, v)


def _mtv(m: NDArray, v: NDArray) -> NDArray:
    return np.einsum("...ji,...j->...i", m, v)


class TruthInterpolator:
    """Truth trajectory as smooth functions of time (see the module notes).

    Parameters
    ----------
    truth
        DataFrame indexed by ``t`` [s] (or with a ``t`` column), strictly
        increasing, at least 2 rows, with ``lat, lon`` [deg], ``alt`` [m],
        ``VN, VE, VD`` [m/s] and optionally the attitude ``q_w, q_x, q_y, q_z``
        (``q_nb``) or ``roll, pitch, heading`` [deg] (needed for a lever arm
        and the odometer).
    body_rate
        Optional gyro-like body rate ``w_ib_b`` [rad/s]: a DataFrame indexed
        by time with ``gyro_x, gyro_y, gyro_z`` (e.g.
        ``motion.imu_rates(t)``), or an ``(n, 3)`` array at the truth times.
        Without it ``w_eb_b`` is obtained by differentiating the attitude
        spline.
    """

    def __init__(self, truth: pd.DataFrame, body_rate: pd.DataFrame | ArrayLike | None = None
                 ) -> None:
        if not isinstance(truth, pd.DataFrame):
            raise InputError(f"truth must be a DataFrame, got {type(truth).__name__}")
        t = _truth_times(truth)
        if t.size < 2:
            raise InputError(f"truth trajectory needs at least 2 samples, got {t.size}",
                             column="t")
        if not np.all(np.isfinite(t)) or not np.all(np.diff(t) > 0):
            raise InputError("truth times must be finite and strictly increasing", column="t")
        self.t = t
        lat = np.radians(_column(truth, "lat"))
        lon = np.radians(_column(truth, "lon"))
        alt = _column(truth, "alt")
        v_n = np.column_stack([_column(truth, c) for c in ("VN", "VE", "VD")])
        self._r_e = earth.lla_to_ecef(lat, lon, alt)
        self._v_e = _mv(earth.mat_en(lat, lon), v_n)
        self._pos = CubicHermiteSpline(t, self._r_e, self._v_e, axis=0)
        self._vel = CubicSpline(t, self._v_e, axis=0)
        if all(c in truth.columns for c in ("q_w", "q_x", "q_y", "q_z")):
            q = np.column_stack([_column(truth, c) for c in ("q_w", "q_x", "q_y", "q_z")])
            q = rotation.quat_normalize(q)
        elif all(c in truth.columns for c in ("roll", "pitch", "heading")):
            q = rotation.quat_from_rph(*(np.radians(_column(truth, c))
                                         for c in ("roll", "pitch", "heading")))
        else:
            q = None
        self._q = q
        self._att = RotationSpline(t, rotation.to_scipy(q)) if q is not None else None
        self._rate = None
        if body_rate is not None:
            self._rate = self._body_rate_spline(body_rate)

    @property
    def t0(self) -> float:
        """First truth time [s]."""
        return float(self.t[0])

    @property
    def t1(self) -> float:
        """Last truth time [s]."""
        return float(self.t[-1])

    @property
    def has_attitude(self) -> bool:
        """True if the truth carries an attitude."""
        return self._q is not None

    def _body_rate_spline(self, body_rate) -> CubicSpline:
        if isinstance(body_rate, pd.DataFrame):
            cols = ("gyro_x", "gyro_y", "gyro_z")
            missing = [c for c in cols if c not in body_rate.columns]
            if missing:
                raise InputError(f"body_rate has no column '{missing[0]}'; expected gyro_x, "
                                 "gyro_y, gyro_z [rad/s] (w_ib_b)", column=missing[0])
            tb = _truth_times(body_rate)
            w = body_rate[list(cols)].to_numpy(dtype=np.float64)
        else:
            w = np.asarray(body_rate, dtype=np.float64)
            if w.shape != (self.t.size, 3):
                raise InputError(f"body_rate array must have shape ({self.t.size}, 3) (one "
                                 f"row per truth sample), got {w.shape}", column="body_rate")
            tb = self.t
        if tb.size < 2 or not np.all(np.diff(tb) > 0) or not np.all(np.isfinite(w)):
            raise InputError("body_rate needs >= 2 finite samples at increasing times",
                             column="body_rate")
        if tb[0] > self.t[0] or tb[-1] < self.t[-1]:
            raise InputError(f"body_rate covers [{tb[0]!r}, {tb[-1]!r}] s, not the truth span "
                             f"[{self.t[0]!r}, {self.t[-1]!r}] s", column="body_rate")
        return CubicSpline(tb, w, axis=0)

    def state(self, t: ArrayLike, lever_arm: ArrayLike | None = None, *,
              attitude: bool = False) -> dict[str, NDArray]:
        """Truth at times ``t`` of the point at ``lever_arm`` [m, body axes].

        Returns
        -------
        dict
            ``r_e`` (n, 3) [m], ``v_e`` (n, 3) [m/s] (ECEF), ``lat, lon`` [rad],
            ``alt`` [m], ``v_n`` (n, 3) [m/s] at that point; and, if the
            attitude was needed (``attitude=True`` or a non-zero lever arm),
            ``mat_nb`` (n, 3, 3) (NED at the IMU), ``mat_eb`` (n, 3, 3) and
            ``w_eb_b`` (n, 3) [rad/s].

        Raises
        ------
        InputError
            Times outside the truth span, or an attitude needed but absent.
        """
        t = np.ascontiguousarray(np.atleast_1d(np.asarray(t, dtype=np.float64)))
        if t.size and (t.min() < self.t[0] or t.max() > self.t[-1]):
            raise InputError(f"measurement times [{t.min()!r}, {t.max()!r}] s are outside the "
                             f"truth span [{self.t[0]!r}, {self.t[-1]!r}] s", column="t")
        lever = np.zeros(3) if lever_arm is None else np.asarray(lever_arm, dtype=np.float64)
        need_att = attitude or bool(np.any(lever != 0.0))
        r_e = self._pos(t)
        v_e = self._vel(t)
        idx = np.searchsorted(self.t, t)
        idx_c = np.minimum(idx, self.t.size - 1)
        exact = self.t[idx_c] == t
        r_e[exact] = self._r_e[idx_c[exact]]
        v_e[exact] = self._v_e[idx_c[exact]]
        out: dict[str, NDArray] = {}
        if need_att:
            if self._att is None:
                raise InputError("the truth trajectory has no attitude (q_w..q_z or roll, "
                                 "pitch, heading), needed for a lever arm or an odometer",
                                 column="q_w")
            mat_nb = self._att(t).as_matrix().reshape(-1, 3, 3)
            if exact.any():
                mat_nb[exact] = rotation.mat_from_quat(self._q[idx_c[exact]])
            lat, lon, alt = earth.ecef_to_lla(r_e)
            m_en = earth.mat_en(lat, lon)
            v_n = _mtv(m_en, v_e)
            if self._rate is not None:
                w_eb_b = self._rate(t) - _mtv(mat_nb, earth.earth_rate_n(lat))
            else:
                w_en_n = earth.transport_rate_n(lat, alt, v_n[:, 0], v_n[:, 1])
                w_eb_b = self._att(t, 1).reshape(-1, 3) + _mtv(mat_nb, w_en_n)
            mat_eb = m_en @ mat_nb
            r_e = r_e + _mv(mat_eb, np.broadcast_to(lever, r_e.shape))
            v_e = v_e + _mv(mat_eb, np.cross(w_eb_b, lever))
            out["mat_nb"] = mat_nb
            out["mat_eb"] = mat_eb
            out["w_eb_b"] = w_eb_b
        lat, lon, alt = earth.ecef_to_lla(r_e)
        out.update(r_e=r_e, v_e=v_e, lat=lat, lon=lon, alt=alt,
                   v_n=_mtv(earth.mat_en(lat, lon), v_e))
        return out


def measurement_epochs(t0: float, t1: float, rate: float) -> NDArray:
    """Epochs ``k / rate`` (integer ``k``) inside ``[t0, t1]``."""
    if not rate > 0.0 or not math.isfinite(rate):
        raise ValueError(f"rate must be a positive finite number, got {rate!r}")
    k0 = math.ceil(t0 * rate - 1e-9)
    k1 = math.floor(t1 * rate + 1e-9)
    t = np.arange(k0, k1 + 1, dtype=np.float64) / rate
    return t[(t >= t0) & (t <= t1)]

