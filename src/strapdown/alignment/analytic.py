r"""Analytic (coarse) alignment of a strapdown INS on a stationary base.

Thesis section 2.4, eq. 2.32-2.37 (Fig. 2.12-2.13); Groves 2nd ed. sec. 5.6
("Initialization and alignment": levelling and gyrocompassing); Titterton &
Weston 2nd ed. sec. 10.3 ("alignment on a stationary base").

Equations (NED navigation frame, FRD body, ``C = mat_nb``, rows ``c_1, c_2, c_3``)
----------------------------------------------------------------------------------
At rest the accelerometers measure the reaction to gravity and the gyros the
Earth rate (thesis eq. 2.32-2.34):

.. math::

    f_b = C^T [0, 0, -g]^T = -g\,c_3^T, \qquad
    \omega_b = C^T [\Omega_N, 0, \Omega_D]^T = \Omega_N c_1^T + \Omega_D c_3^T,

with ``Omega_N = u cos(lat)``, ``Omega_D = -u sin(lat)`` (thesis 2.33; its
``omega_eta, omega_zeta``). Hence (thesis 2.35-2.36)

.. math::

    c_3 = -\bar f_b / |\bar f_b|, \qquad
    c_1 = (\bar\omega_b - \Omega_D c_3) / \Omega_N, \qquad c_2 = c_3 \times c_1,

and roll ``= atan2(c_32, c_33)``, pitch ``= -asin(c_31)``, heading
``= atan2(c_21, c_11)`` (thesis 2.37, ``psi = arctg(c_12/c_22)`` in its axes).
The averages ``f_b``, ``omega_b`` are the sums of the increments over the
interval divided by its length (exact for integrating sensors; vectorized).

Because ``|c_1|`` from the gyros is far less accurate than ``c_3`` from the
accelerometers (for a MEMS gyro the error of ``c_1`` is of order one),
``c_1`` is first made orthogonal to ``c_3`` and normalized (Gram-Schmidt,
the TRIAD construction with gravity as the primary vector; Shuster & Oh
1981): otherwise a nearest-orthogonal-matrix fit would leak the gyro error
into roll and pitch. The ``"wahba"`` method solves Wahba's problem by SVD
(Markley 1988) for the two vector pairs ``(g, Omega)`` weighted by the inverse
variances of their measured directions; it gives the same result to first
order when gravity is much better known, and degrades gracefully when it is
not (noisy or strongly tilted installations).

The parts of an alignment live in their own modules: the IMU input and its means in
:mod:`strapdown.alignment.imu_input`, the stationarity checks in
:mod:`strapdown.alignment.stationarity`, the error model (thesis eq. 2.38) and the
standard deviations in :mod:`strapdown.alignment.error_model`, the data of thesis
Fig. 2.14 in :mod:`strapdown.alignment.fig_2_14`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import earth
from .. import rotation as rot
from ..errors import InputError
from .error_model import _phi_matrix, alignment_sigma, euler_errors_from_phi, required_duration
from .imu_input import _select, imu_increments, level_from_force, mean_rates
from .stationarity import StationarityReport, check_stationary

__all__ = ["AlignmentResult", "analytic_alignment", "attitude_from_vectors",
           "can_gyrocompass", "MAX_GYROCOMPASS_LATITUDE"]

#: Default latitude limit [deg] of gyrocompassing: beyond it the horizontal
#: Earth rate ``u cos(lat)`` (1.3 deg/h at 85 deg) is too small to find north.
MAX_GYROCOMPASS_LATITUDE = 85.0
_U = earth.RATE


# ----------------------------------------------------------------------------- attitude
def attitude_from_vectors(f_b: ArrayLike, w_b: ArrayLike, lat: float, method: str = "analytic",
                          sigma_f: float | None = None, sigma_w: float | None = None) -> NDArray:
    """``mat_nb`` from mean specific force and angular rate (thesis eq. 2.32-2.37).

    Parameters
    ----------
    f_b, w_b
        Mean specific force [m/s²] and angular rate [rad/s], FRD body axes.
    lat
        Geodetic latitude [rad].
    method
        ``"analytic"``: thesis eq. 2.35-2.36 with Gram-Schmidt (TRIAD, gravity
        primary). ``"wahba"``: SVD solution of Wahba's problem for the pairs
        ``(-f_b/|f| <-> down, w_b <-> Omega_n/u)`` weighted by
        ``1/sigma_f^2`` and ``1/sigma_w^2`` of the measured unit directions.
    sigma_f, sigma_w
        σ of the mean force [m/s²] and rate [rad/s] (``"wahba"``; default
        1e-3 m/s² and 1e-6 rad/s).
    """
    f_b = np.asarray(f_b, dtype=float)
    w_b = np.asarray(w_b, dtype=float)
    wn = _U * math.cos(lat)
    wd = -_U * math.sin(lat)
    if method == "analytic":
        c3 = -f_b / np.linalg.norm(f_b)
        c1 = (w_b - wd * c3) / wn                     # thesis 2.35
        c1 = c1 - (c1 @ c3) * c3                      # Gram-Schmidt: keep gravity exact
        n1 = np.linalg.norm(c1)
        if not n1 > 0:
            raise InputError("the horizontal Earth rate measured is zero: heading undefined",
                             column="gyro")
        c1 = c1 / n1
        c2 = np.cross(c3, c1)                         # thesis 2.36
        return np.vstack([c1, c2, c3])
    if method == "wahba":
        sf = 1e-3 if sigma_f is None else float(sigma_f)
        sw = 1e-6 if sigma_w is None else float(sigma_w)
        g = np.linalg.norm(f_b)
        b = np.vstack([-f_b / g, w_b / _U])           # measured directions (body)
        r = np.vstack([[0.0, 0.0, 1.0], [math.cos(lat), 0.0, -math.sin(lat)]])
        wts = np.array([1.0 / (sf / g) ** 2, 1.0 / max(sw / _U, 1e-300) ** 2])
        wts = wts / wts.max()
        B = (wts[:, None, None] * r[:, :, None] * b[:, None, :]).sum(axis=0)
        U, _, Vt = np.linalg.svd(B)
        d = np.linalg.det(U) * np.linalg.det(Vt)
        return U @ np.diag([1.0, 1.0, d]) @ Vt        # mat_nb: maximizes sum w r.(C b)
    raise InputError(f"method must be 'analytic' or 'wahba', got {method!r}", column="method")



# ----------------------------------------------------------------------------- result
@dataclass(frozen=True)
class AlignmentResult:
    """Attitude found by an alignment, with its predicted accuracy.

    Attributes
    ----------
    roll, pitch, heading : float
        [rad]; heading in [0, 2 pi), NaN when not computed (level-only
        alignment: ``sigma[2] = inf``, the reason in ``extra["heading_unknown"]``).
    mat_nb : ndarray (3, 3)
    q_nb : ndarray (4,)
        Scalar first.
    sigma : ndarray (3,)
        Predicted 1σ of roll, pitch, heading [rad] from the sensor noise.
    bias_error : ndarray (3,)
        Predicted roll, pitch, heading error [rad] from the sensor biases given
        (zeros when none were given).
    lat, alt : float
        Site [rad, m].
    t0, t1 : float
        Averaging interval [s].
    method : str
    f_b, w_b : ndarray (3,)
        Mean specific force [m/s²] and angular rate [rad/s].
    arw, vrw : ndarray (3,)
        Noise densities used for ``sigma`` (given or estimated from the data).
    stationarity : StationarityReport or None
    extra : dict
        Method-specific outputs (e.g. the fine filter's σ history).
    """

    roll: float
    pitch: float
    heading: float
    mat_nb: NDArray
    q_nb: NDArray
    sigma: NDArray
    bias_error: NDArray
    lat: float
    alt: float
    t0: float
    t1: float
    method: str
    f_b: NDArray
    w_b: NDArray
    arw: NDArray
    vrw: NDArray
    stationarity: StationarityReport | None = None
    extra: dict = field(default_factory=dict)

    @property
    def duration(self) -> float:
        return self.t1 - self.t0

    @property
    def rph_deg(self) -> NDArray:
        """Roll, pitch, heading [deg]."""
        return np.degrees([self.roll, self.pitch, self.heading])

    @property
    def heading_known(self) -> bool:
        """False for a level-only result (heading NaN, reason in ``extra["heading_unknown"]``)."""
        return math.isfinite(self.heading)

    def init_line(self, lon_deg: float = 0.0) -> str:
        """``lat,lon,alt,VN,VE,VD,roll,pitch,heading`` for ``strapdown navigate --init``
        (level only: the heading is written ``nan``; replace it by a known heading)."""
        r, p, h = self.rph_deg
        return (f"{math.degrees(self.lat):.10g},{lon_deg:.10g},{self.alt:.6g},0,0,0,"
                f"{r:.8g},{p:.8g},{h:.8g}")

    def to_dict(self) -> dict[str, Any]:
        """JSON-friendly summary (degrees for angles)."""
        sd = np.degrees(self.sigma)
        return {"method": self.method, "t0": self.t0, "t1": self.t1,
                "roll_deg": float(self.rph_deg[0]), "pitch_deg": float(self.rph_deg[1]),
                "heading_deg": float(self.rph_deg[2]),
                "sigma_roll_deg": float(sd[0]), "sigma_pitch_deg": float(sd[1]),
                "sigma_heading_deg": float(sd[2]),
                "bias_error_deg": np.degrees(self.bias_error).tolist(),
                "q_nb": self.q_nb.tolist(), "lat_deg": math.degrees(self.lat),
                "alt": self.alt, "f_b": self.f_b.tolist(), "w_b": self.w_b.tolist(),
                "arw": self.arw.tolist(), "vrw": self.vrw.tolist(),
                "heading_known": self.heading_known,
                "heading_unknown_reason": self.extra.get("heading_unknown")}


def _check_lat(lat_deg: float, max_latitude: float) -> float:
    lat_deg = float(lat_deg)
    if not math.isfinite(lat_deg) or abs(lat_deg) > 90.0:
        raise InputError(f"latitude {lat_deg!r} deg is outside [-90, 90] deg", column="lat")
    if abs(lat_deg) > max_latitude:
        wh = math.degrees(_U * math.cos(math.radians(lat_deg))) * 3600
        raise InputError(f"latitude {lat_deg:g} deg is too close to the pole for gyrocompassing "
                         f"(horizontal Earth rate u cos(lat) = {wh:.3g} deg/h; limit "
                         f"|lat| <= {max_latitude:g} deg)", column="lat")
    return math.radians(lat_deg)


#: Gyrocompassing is attempted only when the gyro bias class is below this fraction of
#: the horizontal Earth rate (heading error ``b / (u cos lat)`` below 0.5 rad, ~30 deg).
GYROCOMPASS_MAX_BIAS_RATIO = 0.5


def can_gyrocompass(lat: float, gyro_bias: float | None = None,
                    rate_report: StationarityReport | None = None,
                    ratio: float = GYROCOMPASS_MAX_BIAS_RATIO) -> tuple[bool, str]:
    """Can the gyros find north? ``(ok, reason)``; ``lat`` in radians.

    No, when (1) the gyro bias class ``gyro_bias`` [rad/s] exceeds ``ratio``
    times the horizontal Earth rate ``u cos(lat)`` (the heading error
    ``b / (u cos lat)``, thesis eq. 2.38, would exceed ``ratio`` rad), (2)
    the measured mean rate differs from the Earth rate by more than that
    (the bias is evidently of that size), or (3) the base vibrates angularly
    (coning rectification biases the mean rate).
    """
    wh = _U * math.cos(lat)
    lim = ratio * wh
    dh = math.degrees(1.0) * 3600
    if gyro_bias is not None and float(gyro_bias) > lim:
        return False, (f"gyro bias class {float(gyro_bias) * dh:.3g} deg/h exceeds "
                       f"{ratio:g} x the horizontal Earth rate {wh * dh:.3g} deg/h: the gyros "
                       "cannot gyrocompass")
    if rate_report is not None:
        if abs(rate_report.rate_norm - _U) > lim:
            return False, (f"the mean measured rate {rate_report.rate_norm * dh:.4g} deg/h "
                           f"differs from the Earth rate {_U * dh:.4g} deg/h by more than "
                           f"{lim * dh:.3g} deg/h: the gyro bias is of the order of the "
                           "horizontal Earth rate, the gyros cannot gyrocompass")
        if rate_report.rate_vibration:
            return False, ("angular vibration (" + "; ".join(
                v for v in rate_report.vibration if "angular" in v) + ") rectifies into the "
                "mean rate: heading not computed")
    return True, ""


def analytic_alignment(imu: Any = None, *, lat: float, alt: float = 0.0,
                       t: ArrayLike | None = None, dtheta: ArrayLike | None = None,
                       dv: ArrayLike | None = None, t_start: float | None = None,
                       duration: float | None = None, method: str = "analytic",
                       arw: ArrayLike | None = None, vrw: ArrayLike | None = None,
                       gyro_bias: ArrayLike | None = None, accel_bias: ArrayLike | None = None,
                       heading_accuracy: float | None = None, check: bool = True,
                       max_latitude: float = MAX_GYROCOMPASS_LATITUDE,
                       stationarity: dict | None = None,
                       level_only: bool | str = "auto") -> AlignmentResult:
    """Analytic alignment (levelling + gyrocompassing) on a stationary base.

    Thesis eq. 2.32-2.37; Groves 2nd ed. sec. 5.6.2-5.6.3; Titterton & Weston
    2nd ed. sec. 10.3 (see the module notes for the equations).

    Parameters
    ----------
    imu
        :class:`~strapdown.io.ImuData` (rates or increments), an IMU DataFrame
        or ``(t, dtheta, dv)``; or give ``t, dtheta, dv`` (FRD, increments over
        ``(t_{k-1}, t_k]``).
    lat, alt
        Latitude [deg] and height [m] of the site.
    t_start, duration
        Averaging interval [s] (default: the whole record).
    method
        ``"analytic"`` (thesis DCM with Gram-Schmidt; TRIAD) or ``"wahba"``
        (SVD, noise-weighted).
    arw, vrw
        Noise densities [rad/√s], [m/s/√s] (scalar or per axis) for the σ and
        the vibration checks; estimated from the data when omitted.
    gyro_bias, accel_bias
        Known (or assumed) sensor biases [rad/s], [m/s²] (scalar or per axis,
        measured minus true): their alignment error is ``bias_error``; also
        the allowances of the stationarity check (largest absolute value) and
        the gyro class of the gyrocompassing decision.
    heading_accuracy
        Required 1σ heading accuracy [rad]: if the predicted σ (noise and
        biases) is larger, raise with the duration that would be needed.
    check
        Run :func:`check_stationary` and raise on motion (vibration is
        reported in ``stationarity.vibration``, not refused).
    max_latitude
        Latitude limit [deg] of gyrocompassing (levelling works at any latitude).
    stationarity
        Extra keyword arguments of :func:`check_stationary` (e.g. the
        ``max_rate_scatter`` of :func:`stationarity_limits`).
    level_only
        ``True``: roll and pitch from the accelerometers only (levelling,
        Groves sec. 5.6.2), heading not computed. ``"auto"`` (default):
        gyrocompass when :func:`can_gyrocompass` says the gyros can, level
        only otherwise. ``False``: gyrocompassing required (raise if it is
        impossible).

    Returns
    -------
    AlignmentResult
        Level only: ``heading`` NaN, ``sigma[2]`` and ``bias_error[2]``
        ``inf`` / NaN, ``extra["heading_unknown"]`` the reason; ``mat_nb``
        and ``q_nb`` are built with heading 0 (only their roll and pitch are
        meaningful); ``method`` gets the suffix ``"-level"``.

    Raises
    ------
    InputError
        Latitude beyond ±90° (or beyond ``max_latitude`` when gyrocompassing);
        a moving base (the message lists what was measured against what was
        expected); an interval too short for ``heading_accuracy``; bad arrays;
        ``level_only=False`` and the gyros cannot gyrocompass.
    """
    if level_only not in (True, False, "auto"):
        raise InputError(f"level_only must be True, False or 'auto', got {level_only!r}",
                         column="level_only")
    if level_only is True:
        # levelling works at any latitude; only gyrocompassing has a polar limit
        lat_f = float(lat)
        if not math.isfinite(lat_f) or abs(lat_f) > 90.0:
            raise InputError(f"latitude {lat_f!r} deg is outside [-90, 90] deg", column="lat")
        lat_r = math.radians(lat_f)
    else:
        lat_r = _check_lat(lat, max_latitude)
    t, dtheta, dv = imu_increments(imu, t, dtheta, dv)
    rows = _select(t, t_start, duration)
    w_b, f_b, T = mean_rates(t, dtheta, dv, rows)
    gb = None if gyro_bias is None else np.broadcast_to(np.asarray(gyro_bias, float), (3,))
    ab = None if accel_bias is None else np.broadcast_to(np.asarray(accel_bias, float), (3,))
    kw = dict(stationarity or {})
    kw.setdefault("level_only", level_only is True)
    rep = check_stationary(t, dtheta, dv, lat_r, alt, rows, arw=arw, vrw=vrw,
                           gyro_bias=None if gb is None else max(2 * _U, 2 * np.abs(gb).max()),
                           accel_bias=None if ab is None else max(0.05, 2 * np.abs(ab).max()),
                           **kw)
    if check and not rep.stationary:
        raise InputError("base is not stationary over [%.6g, %.6g] s: %s; use a quiet interval "
                         "or a moving-base alignment"
                         % (t[rows][0], t[rows][-1], "; ".join(rep.problems)), column="imu")
    g = rep.gravity
    heading_unknown = None
    if level_only is True:
        heading_unknown = "level-only alignment requested"
    else:
        ok, why = can_gyrocompass(lat_r, None if gb is None else float(np.abs(gb[:2]).max()),
                                  rep)
        if not ok:
            if level_only is False:
                raise InputError(f"heading cannot be computed: {why}", column="level_only")
            heading_unknown = why
    if heading_unknown is not None:
        r, p = level_from_force(f_b)
        mat = rot.mat_from_rph(r, p, 0.0)
        sig = alignment_sigma(mat, lat_r, T, np.zeros(3), rep.vrw, g)
        sigma = np.array([sig[0], sig[1], math.inf])
        bias_err = np.array([0.0, 0.0, math.nan])
        if ab is not None:
            e = euler_errors_from_phi(_phi_matrix(mat, lat_r, g) @ np.r_[ab, np.zeros(3)],
                                      r, p, 0.0)
            bias_err[:2] = e[:2]
        if heading_accuracy is not None:
            raise InputError(f"a heading accuracy was requested but the heading is not "
                             f"computed: {heading_unknown}", column="heading_accuracy")
        return AlignmentResult(r, p, math.nan, mat, rot.quat_from_mat(mat), sigma, bias_err,
                               lat_r, float(alt), float(t[rows][0]), float(t[rows][-1]),
                               method + "-level", f_b, w_b, rep.arw, rep.vrw, rep,
                               {"heading_unknown": heading_unknown})
    sig_f = float(np.linalg.norm(rep.vrw)) / math.sqrt(3 * T)
    sig_w = float(np.linalg.norm(rep.arw)) / math.sqrt(3 * T)
    mat = attitude_from_vectors(f_b, w_b, lat_r, method, sig_f, sig_w)
    r, p, h = (float(v) for v in rot.rph_from_mat(mat))
    h = h % (2 * math.pi)
    sigma = alignment_sigma(mat, lat_r, T, rep.arw, rep.vrw, g)
    bias_err = np.zeros(3)
    if gb is not None or ab is not None:
        x = np.r_[np.zeros(3) if ab is None else ab, np.zeros(3) if gb is None else gb]
        bias_err = euler_errors_from_phi(_phi_matrix(mat, lat_r, g) @ x, r, p, h)
    if heading_accuracy is not None:
        acc = float(heading_accuracy)
        if not acc > 0:
            raise InputError("heading accuracy must be > 0", column="heading_accuracy")
        total = math.hypot(float(sigma[2]), float(bias_err[2]))
        if total > acc:
            arw_h = float(np.linalg.norm(rep.arw[:2])) / math.sqrt(2)
            b_h = 0.0 if gb is None else float(np.linalg.norm(gb[:2])) / math.sqrt(2)
            need = required_duration(acc, lat_r, arw_h, b_h)
            hint = ("the gyro bias alone exceeds it" if not math.isfinite(need)
                    else f"about {need:.4g} s of averaging would be needed")
            raise InputError(f"averaging interval {T:.4g} s is too short for the requested "
                             f"heading accuracy {math.degrees(acc):.4g} deg (1 sigma): predicted "
                             f"{math.degrees(total):.4g} deg at latitude {lat:g} deg with ARW "
                             f"{math.degrees(arw_h) * 60:.3g} deg/sqrt(h); {hint}",
                             column="duration")
    return AlignmentResult(r, p, h, mat, rot.quat_from_mat(mat), sigma, bias_err, lat_r,
                           float(alt), float(t[rows][0]), float(t[rows][-1]), method, f_b, w_b,
                           rep.arw, rep.vrw, rep)
