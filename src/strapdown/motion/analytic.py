"""Closed-form motions with exact ideal IMU output, for verifying navigators.

Truth is analytic, never produced by a navigator. Each motion is a set of analytic
functions of time; the ideal IMU output follows from them generically
(:class:`~strapdown.motion.analytic_motion.AnalyticMotion`, where the equations, the
gravity options and the quadrature of the increments are described).

Accuracy note: the phase ``Omega t`` of an oscillation carries an absolute
round-off of about ``eps * Omega * t``, so at ``t = 3600 s`` and 10 Hz any
evaluation (closed form or quadrature) is good to ~1e-11 relative, not 1e-16.

Public classes: :class:`Stationary`, :class:`Coning`, :class:`Sculling`,
:class:`ConstantTurn`. Their base class
:class:`~strapdown.motion.analytic_motion.AnalyticMotion` is in
:mod:`strapdown.motion.analytic_motion`, the plain inertial-space
coning helpers :func:`~strapdown.motion.inertial_coning.coning_inertial` and
:func:`~strapdown.motion.inertial_coning.coning_inertial_increments` in
:mod:`strapdown.motion.inertial_coning`, the column names in
:mod:`strapdown.motion.columns` (all exported by :mod:`strapdown.motion`).
"""
from __future__ import annotations

import dataclasses
import functools
import math
from typing import ClassVar

import numpy as np
from numpy.typing import NDArray
from scipy import special

from .. import earth, rotation
from ..errors import InputError
from .analytic_motion import (AnalyticMotion, _check_lat, _gravity_model, _m_v, _param,
                              _phase_diff_terms, _rot_x, _rot_z)
from .inertial_coning import _check_coning, _coning_dtheta, _coning_quat, _coning_rate

__all__ = ["Stationary", "Coning", "Sculling", "ConstantTurn"]


# --------------------------------------------------------------------------------------
# fixed-point base for motions about a point with a base attitude
# --------------------------------------------------------------------------------------
class _AtPoint(AnalyticMotion):
    """Helpers for motions defined about a fixed point with a base NED attitude."""

    @functools.cached_property
    def _mat_en0(self) -> NDArray:
        return earth.mat_en(self.lat, self.lon)

    @functools.cached_property
    def _r0(self) -> NDArray:
        return earth.lla_to_ecef(self.lat, self.lon, self.alt)

    @functools.cached_property
    def _mat_e0(self) -> NDArray:
        """Base attitude: ``mat_en(lat, lon) @ mat_from_rph(roll, pitch, heading)``."""
        return self._mat_en0 @ rotation.mat_from_rph(self.roll, self.pitch, self.heading)

    @functools.cached_property
    def _q_e0(self) -> NDArray:
        return rotation.quat_from_mat(self._mat_e0)

    def _check_point(self) -> None:
        for name in ("lat", "lon", "alt", "roll", "pitch", "heading"):
            _param(getattr(self, name), name)
        _check_lat(self.lat)

    # the point itself does not move (subclasses with a linear motion override these)
    def _pos_e(self, t):
        return np.broadcast_to(self._r0, t.shape + (3,)).copy()

    def _vel_e(self, t):
        return np.zeros(t.shape + (3,))

    def _acc_e(self, t):
        return np.zeros(t.shape + (3,))


# --------------------------------------------------------------------------------------
# concrete motions
# --------------------------------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class Stationary(_AtPoint):
    """Body at rest on the Earth: fixed position and attitude.

    ``mat_eb = mat_en(lat, lon) Rz(heading) Ry(pitch) Rx(roll)``, ``w_eb_b = 0``,
    so ``w_ib_b = mat_be w_ie_e`` and ``f_b = -mat_be g_e``.

    Parameters
    ----------
    lat, lon
        Geodetic latitude and longitude [rad].
    alt
        Ellipsoidal height [m].
    roll, pitch, heading
        Attitude [rad]. ``Stationary.from_deg`` takes lat, lon, roll, pitch, heading
        in degrees.
    """

    lat: float
    lon: float
    alt: float = 0.0
    roll: float = 0.0
    pitch: float = 0.0
    heading: float = 0.0

    _DEG_FIELDS: ClassVar[tuple[str, ...]] = ("lat", "lon", "roll", "pitch", "heading")
    _fixed_position: ClassVar[bool] = True

    def __post_init__(self) -> None:
        self._check_point()

    def _mat_eb(self, t):
        return np.broadcast_to(self._mat_e0, t.shape + (3, 3)).copy()

    def _q_eb(self, t):
        return np.broadcast_to(self._q_e0, t.shape + (4,)).copy()

    def _w_eb_b(self, t):
        return np.zeros(t.shape + (3,))

    def _dtheta_eb(self, t):
        return np.zeros((t.size - 1, 3))

    def _increments(self, t, gravity, method, nodes):
        if method != "auto" or t.size < 2:
            return super()._increments(t, gravity, method, nodes)
        # constant integrands: the increments are w_ib_b h and f_b h exactly
        w, f = self._rates(t[:1], gravity)
        h = np.diff(t)[:, None]
        dth = np.zeros((t.size, 3))
        dv = np.zeros((t.size, 3))
        np.multiply(h, w, out=dth[1:])
        np.multiply(h, f, out=dv[1:])
        return dth, dv


@dataclasses.dataclass(frozen=True)
class Coning(_AtPoint):
    """Classical coning at a fixed point on the Earth.

    The body cones about the z axis of a base attitude fixed in NED:
    ``q_nb(t) = q_nb0 ⊗ q_c(t)``, ``q_nb0 = quat_from_rph(roll, pitch, heading)``,
    ``q_c(t) = [cos(th/2), sin(th/2) cos Wt, sin(th/2) sin Wt, 0]``, ``W = 2 pi
    frequency``; the body rate relative to the (Earth-fixed) base is
    ``w_eb_b = w_c = [-W sin th sin Wt, W sin th cos Wt, -W (1 - cos th)]``
    (see :func:`coning_inertial`). Gyros also sense the Earth rate,
    ``w_ib_b = w_c + mat_be w_ie_e``; ``int w_c dt`` is in closed form.

    Parameters
    ----------
    half_angle
        Cone half-angle [rad], in [0, pi).
    frequency
        Coning frequency [Hz].
    lat, lon, alt
        Position [rad, rad, m].
    roll, pitch, heading
        Base attitude [rad]. ``from_deg`` takes half_angle, lat, lon, roll, pitch,
        heading in degrees (frequency stays in Hz).
    """

    half_angle: float
    frequency: float
    lat: float
    lon: float
    alt: float = 0.0
    roll: float = 0.0
    pitch: float = 0.0
    heading: float = 0.0

    _DEG_FIELDS: ClassVar[tuple[str, ...]] = ("half_angle", "lat", "lon", "roll", "pitch",
                                              "heading")
    _fixed_position: ClassVar[bool] = True

    def __post_init__(self) -> None:
        self._check_point()
        _check_coning(self.half_angle, self.frequency)

    @property
    def omega(self) -> float:
        """Coning angular frequency ``W = 2 pi frequency`` [rad/s]."""
        return 2.0 * math.pi * self.frequency

    @property
    def _bandwidth(self) -> float:
        return 2.0 * self.omega          # mat_from_quat(q_c) has harmonics up to 2 W

    def _mat_eb(self, t):
        return self._mat_e0 @ rotation.mat_from_quat(_coning_quat(self.half_angle, self.omega, t))

    def _q_eb(self, t):
        return rotation.quat_mult(self._q_e0, _coning_quat(self.half_angle, self.omega, t))

    def _w_eb_b(self, t):
        return _coning_rate(self.half_angle, self.omega, t)

    def _dtheta_eb(self, t):
        return _coning_dtheta(self.half_angle, self.omega, t)[1:]

    def coning_drift_rate(self) -> NDArray:
        """Mean of ``w_eb_b``, ``[0, 0, -W (1 - cos th)]`` [rad/s] in body axes: the
        attitude drift of an algorithm that ignores the coning correction over long
        intervals (the true attitude relative to the base is periodic)."""
        return np.array([0.0, 0.0, -self.omega * (1.0 - math.cos(self.half_angle))])


@dataclasses.dataclass(frozen=True)
class Sculling(_AtPoint):
    """Classical sculling at a fixed point: angular vibration about body x, linear
    vibration along base y.

    With the base frame ``a`` fixed in ECEF at the point (``mat_na = Rz(heading)
    Ry(pitch) Rx(roll)``), ``W = 2 pi frequency``, ``theta(t) = A sin Wt``:

    - attitude ``mat_ab(t) = Rx(theta(t))``, ``w_eb_b = [A W cos Wt, 0, 0]``
      (``int w_eb_b dt`` in closed form);
    - position ``r_e = r_0 + mat_ea [0, -(B/W^2) sin(Wt + phase), 0]``, so the
      acceleration is ``a_a = [0, B sin(Wt + phase), 0]`` and velocity, position and
      attitude are all periodic (zero-mean velocity).

    In body axes the linear vibration appears as ``mat_ba a_a = [0, a cos theta,
    -a sin theta]``: the in-phase product of the rotation and the acceleration
    rectifies, so the body-axis specific force has a non-zero mean although the
    true velocity has none. This rectification is what sculling compensation
    removes (Savage, *Strapdown Analytics* 2nd ed., sec. 7.2.2.2; Titterton &
    Weston 2nd ed., sec. 11.2.2 and eq. 11.27); see :meth:`rectified_acceleration`
    and :meth:`sculling_rate`.

    Parameters
    ----------
    angular_amplitude
        ``A`` [rad].
    linear_amplitude
        ``B`` [m/s^2], amplitude of the linear acceleration.
    frequency
        Vibration frequency [Hz].
    lat, lon, alt
        Centre point [rad, rad, m].
    phase
        ``phase`` [rad] of the linear vibration relative to the angular one (0 = in phase).
    roll, pitch, heading
        Base attitude [rad]. ``from_deg`` takes angular_amplitude, lat, lon, phase,
        roll, pitch, heading in degrees.
    """

    angular_amplitude: float
    linear_amplitude: float
    frequency: float
    lat: float
    lon: float
    alt: float = 0.0
    phase: float = 0.0
    roll: float = 0.0
    pitch: float = 0.0
    heading: float = 0.0

    _DEG_FIELDS: ClassVar[tuple[str, ...]] = ("angular_amplitude", "lat", "lon", "phase",
                                              "roll", "pitch", "heading")

    def __post_init__(self) -> None:
        self._check_point()
        _param(self.angular_amplitude, "angular_amplitude")
        _param(self.linear_amplitude, "linear_amplitude")
        _param(self.phase, "phase")
        _param(self.frequency, "frequency", positive=True)

    @property
    def omega(self) -> float:
        """Vibration angular frequency ``W = 2 pi frequency`` [rad/s]."""
        return 2.0 * math.pi * self.frequency

    @property
    def _bandwidth(self) -> float:
        # harmonics of sin(A sin Wt) decay like J_k(A); allow ~ (2 + 2|A|) W
        return (2.0 + 2.0 * abs(self.angular_amplitude)) * self.omega

    def _axis_e(self) -> NDArray:
        return self._mat_e0[:, 1]              # base y axis in ECEF

    def _pos_e(self, t):
        w = self.omega
        y = -(self.linear_amplitude / w ** 2) * np.sin(w * t + self.phase)
        return self._r0 + y[:, None] * self._axis_e()

    def _vel_e(self, t):
        w = self.omega
        v = -(self.linear_amplitude / w) * np.cos(w * t + self.phase)
        return v[:, None] * self._axis_e()

    def _acc_e(self, t):
        a = self.linear_amplitude * np.sin(self.omega * t + self.phase)
        return a[:, None] * self._axis_e()

    def _theta(self, t):
        return self.angular_amplitude * np.sin(self.omega * t)

    def _mat_eb(self, t):
        return self._mat_e0 @ _rot_x(self._theta(t))

    def _q_eb(self, t):
        half = 0.5 * self._theta(t)
        q = np.zeros(t.shape + (4,))
        q[:, 0], q[:, 1] = np.cos(half), np.sin(half)
        return rotation.quat_mult(self._q_e0, q)

    def _w_eb_b(self, t):
        w = np.zeros(t.shape + (3,))
        w[:, 0] = self.angular_amplitude * self.omega * np.cos(self.omega * t)
        return w

    def _dtheta_eb(self, t):
        out = np.zeros((t.size - 1, 3))
        out[:, 0] = self.angular_amplitude * _phase_diff_terms(self.omega, t)[1]
        return out

    def _gravity_a(self, gravity: str) -> NDArray:
        """Gravity at the centre point in base axes, ``mat_ae g_e(r_0)``."""
        g_e = self._gravity_e(self._r0[None, :], _gravity_model(gravity))[0]
        return self._mat_e0.T @ g_e

    def _resolve(self, vec_a: NDArray, frame: str) -> NDArray:
        if frame == "body":
            return vec_a
        if frame == "ned":
            return rotation.mat_from_rph(self.roll, self.pitch, self.heading) @ vec_a
        raise InputError(f"frame must be 'body' or 'ned', got {frame!r}", column="frame")

    def rectified_acceleration(self, gravity: str | None = None,
                               frame: str = "body") -> NDArray:
        """Mean rotation-induced velocity rate [m/s^2], in base (= mean body) axes.

        The long-term mean of ``(mat_ab(t) - I) f_b(t)``: the true velocity rate
        (specific force resolved with the exact attitude) minus the specific
        force resolved in frozen body axes, i.e. the rate at which a velocity
        obtained by summing body ``dv`` without rotating them drifts from truth.
        Exactly (Bessel functions of the first kind ``J_k(A)``):

        ``[0, -(1 - J0(A)) g_ay, B J1(A) cos(phase) - (1 - J0(A)) g_az]``

        ``~ [0, -A^2/4 g_ay, 1/2 A B cos(phase) - A^2/4 g_az]`` for small A. The
        classical sculling term is ``1/2 A B cos(phase)`` along z.

        Parameters
        ----------
        gravity
            ``None``: only the linear-vibration term (the classical sculling
            rectification, ``[0, 0, B J1(A) cos(phase)]``); ``"somigliana"`` or
            ``"j2"``: also the term from gravity ``g_a`` at the centre point (the
            gravity gradient over the ``B/W^2`` excursion is neglected).
        frame
            ``"body"``: base axes (the body axes at ``theta = 0``); ``"ned"``:
            resolved in NED with the base attitude.
        """
        a = self.angular_amplitude
        out = np.array([0.0, 0.0, self.linear_amplitude * special.j1(a) * math.cos(self.phase)])
        if gravity is not None:
            g_a = self._gravity_a(gravity)
            out[1:] -= (1.0 - special.j0(a)) * g_a[1:]
        return self._resolve(out, frame)

    def sculling_rate(self, dt: float, gravity: str = "somigliana",
                      frame: str = "body") -> NDArray:
        """Mean per unit time of Savage's sculling term for update interval ``dt``.

        The sculling term of one interval is
        ``dv_scul = 1/2 int (alpha x f_b + upsilon x w_ib_b) dt``, ``alpha`` and
        ``upsilon`` the gyro and accelerometer integrals from the interval start
        (Savage, *Strapdown Analytics* 2nd ed., eq. 7.2.2.2-7). Averaged over many
        intervals at incommensurate (or >= 3 distinct) phases it is, in body axes,

        ``1/2 A (1 - sin(W dt)/(W dt)) [0, -2 J1(A) g_ay,
        (J0(A) - J2(A)) B cos(phase) - 2 J1(A) g_az]``  [m/s^2]

        (exact for this motion: ``alpha`` is a pure first harmonic, so only the
        first harmonic of ``f_b`` contributes; the Earth rate is neglected). The
        linear-vibration part is ``~ A B W^2 dt^2 / 12`` for small ``W dt``. For
        ``phase != 0`` the rotation compensation ``1/2 dtheta x dv`` has the
        non-zero mean ``A (J0+J2) B sin(phase) (1 - cos W dt)/(2 W dt)`` along z.

        Only the linear-vibration (``B``) part of this is the velocity error of a
        navigator without sculling compensation: the gravity parts are of the same
        order as the neglected second-order rotation of ``dv`` and cancel
        partly; use :meth:`uncompensated_velocity_error_rate` for that error.

        Parameters
        ----------
        dt
            Update interval [s].
        gravity
            Gravity model for ``g_a`` (``"somigliana"`` or ``"j2"``).
        frame
            ``"body"`` (base axes) or ``"ned"``.
        """
        dt = _param(dt, "dt", positive=True)
        a, wt = self.angular_amplitude, self.omega * dt
        g_a = self._gravity_a(gravity)
        j0, j1, j2 = special.jv([0, 1, 2], a)
        k = 0.5 * a * (1.0 - math.sin(wt) / wt)
        out = k * np.array([0.0, -2.0 * j1 * g_a[1],
                            (j0 - j2) * self.linear_amplitude * math.cos(self.phase)
                            - 2.0 * j1 * g_a[2]])
        return self._resolve(out, frame)

    def uncompensated_velocity_error_rate(self, dt: float, gravity: str = "somigliana",
                                          frame: str = "body") -> NDArray:
        """Mean velocity error rate of a velocity update without sculling term [m/s^2].

        For the first-order update with exact attitude,
        ``v_k = v_{k-1} + mat_ab(t_{k-1}) (dv_k + 1/2 dtheta_k x dv_k)`` (rotation
        compensation, no sculling compensation), the mean of (computed - true)
        velocity per unit time, with ``x = W dt``, is

        ``-(1/2) A (1 - sin x / x)(J0(A) - J2(A)) B cos(phase) e_z
        - A^2 c(x) [0, g_ay, g_az]``,  ``c(x) = 1/2 [(1 - cos x)/2 - (1 - sin x / x)]``

        (base axes). The first term is minus the linear-vibration part of
        :meth:`sculling_rate`, good to ``O(A^2)`` relative; the second is the
        gravity part to ``O(A^2)``, exact in ``x`` (``c ~ x^2/24``): the gravity
        terms of the sculling integral, of the second-order rotation of ``dv``
        and of the attitude oscillation at ``t_{k-1}`` combine to it (derived by
        writing the y-z plane as complex numbers and averaging over the phase of
        ``t_{k-1}``). The error is linear in the specific force, so the two parts
        add without cross terms. Earth rate and Coriolis terms are neglected.

        For a clean navigator test keep gravity off base z: with ``roll = pi/2``
        (base z = west, base y = down) the classical term is along NED
        ``[0, -1, 0]`` (west) and the gravity term vertical.

        Parameters
        ----------
        dt
            Update interval [s]; the average assumes many intervals at >= 3
            distinct phases of the vibration.
        gravity
            Gravity model for ``g_a``.
        frame
            ``"body"`` (base axes) or ``"ned"``.
        """
        dt = _param(dt, "dt", positive=True)
        a, x = self.angular_amplitude, self.omega * dt
        g_a = self._gravity_a(gravity)
        j0, j2 = special.jv([0, 2], a)
        one_minus_sinc = 1.0 - math.sin(x) / x
        c = 0.5 * (0.5 * (1.0 - math.cos(x)) - one_minus_sinc)
        out = -a * a * c * np.array([0.0, g_a[1], g_a[2]])
        out[2] -= 0.5 * a * one_minus_sinc * (j0 - j2) * self.linear_amplitude * math.cos(
            self.phase)
        return self._resolve(out, frame)


@dataclasses.dataclass(frozen=True)
class ConstantTurn(AnalyticMotion):
    """Constant-speed horizontal circle in the tangent plane of a centre point.

    The tangent frame ``t`` is NED at the centre ``(lat, lon, alt)``, fixed in ECEF
    (``mat_et = mat_en(lat, lon)``, origin ``r_c = lla_to_ecef(lat, lon, alt)``).
    With ``psi(t) = heading0 + r t`` (``r = turn_rate``), ``V = speed`` and the
    signed radius ``rho = V / r`` (``> 0``: right turn, clockwise seen from above):

    - ``r_e = r_c + mat_et rho [sin psi, -cos psi, 0]``,
    - ``v_e = mat_et V [cos psi, sin psi, 0]`` (along body x),
    - ``a_e = mat_et V r [-sin psi, cos psi, 0]``,
    - ``mat_eb = mat_et Rz(psi)``, ``w_eb_b = [0, 0, r]`` exactly.

    The body is level in the tangent plane, not in the local NED frame: away from
    the centre the true roll/pitch are of order ``rho / R_earth`` and the altitude
    rises by about ``rho^2 / (2 R)``; :meth:`trajectory` reports the true NED
    attitude ``mat_nb = mat_ne(lat, lon) mat_eb``. ``turn_rate = 0`` gives the
    straight line ``r_e = r_c + mat_et V t [cos psi0, sin psi0, 0]`` through the
    centre point at t = 0.

    Parameters
    ----------
    lat, lon, alt
        Centre of the circle [rad, rad, m].
    speed
        ``V`` [m/s], >= 0.
    turn_rate
        ``r`` [rad/s] (use :meth:`from_radius` to give the radius instead).
    heading0
        Tangent-plane heading of the body x axis (and of the velocity) at t = 0 [rad].
        ``from_deg`` takes lat, lon, turn_rate [deg/s] and heading0 in degrees.
    """

    lat: float
    lon: float
    alt: float
    speed: float
    turn_rate: float
    heading0: float = 0.0

    _DEG_FIELDS: ClassVar[tuple[str, ...]] = ("lat", "lon", "turn_rate", "heading0")

    def __post_init__(self) -> None:
        for name in ("lat", "lon", "alt", "turn_rate", "heading0"):
            _param(getattr(self, name), name)
        _param(self.speed, "speed", nonneg=True)
        _check_lat(self.lat)

    @classmethod
    def from_radius(cls, lat: float, lon: float, alt: float, speed: float, radius: float,
                    heading0: float = 0.0) -> "ConstantTurn":
        """Circle of signed ``radius`` [m] (> 0: right turn, < 0: left turn); angles in rad."""
        radius = _param(radius, "radius")
        if radius == 0.0:
            raise InputError("radius must be non-zero", column="radius")
        return cls(lat, lon, alt, speed, float(speed) / radius, heading0)

    @property
    def radius(self) -> float:
        """Signed radius ``V / r`` [m] (inf for a straight line)."""
        return math.inf if self.turn_rate == 0.0 else self.speed / self.turn_rate

    @property
    def _bandwidth(self) -> float:
        return 2.0 * abs(self.turn_rate)

    @property
    def _fixed_position(self) -> bool:
        return self.speed == 0.0          # a rotation in place

    @functools.cached_property
    def _mat_et(self) -> NDArray:
        return earth.mat_en(self.lat, self.lon)

    @functools.cached_property
    def _r_c(self) -> NDArray:
        return earth.lla_to_ecef(self.lat, self.lon, self.alt)

    def _psi(self, t):
        return self.heading0 + self.turn_rate * t

    def _pos_e(self, t):
        p = np.zeros(t.shape + (3,))
        if self.turn_rate == 0.0:
            p[:, 0] = self.speed * t * math.cos(self.heading0)
            p[:, 1] = self.speed * t * math.sin(self.heading0)
        else:
            psi, rho = self._psi(t), self.speed / self.turn_rate
            p[:, 0], p[:, 1] = rho * np.sin(psi), -rho * np.cos(psi)
        return self._r_c + _m_v(self._mat_et, p)

    def _vel_e(self, t):
        psi = self._psi(t)
        v = np.zeros(t.shape + (3,))
        v[:, 0], v[:, 1] = self.speed * np.cos(psi), self.speed * np.sin(psi)
        return _m_v(self._mat_et, v)

    def _acc_e(self, t):
        psi, k = self._psi(t), self.speed * self.turn_rate
        a = np.zeros(t.shape + (3,))
        a[:, 0], a[:, 1] = -k * np.sin(psi), k * np.cos(psi)
        return _m_v(self._mat_et, a)

    def _mat_eb(self, t):
        return self._mat_et @ _rot_z(self._psi(t))

    def _q_eb(self, t):
        half = 0.5 * self._psi(t)
        q = np.zeros(t.shape + (4,))
        q[:, 0], q[:, 3] = np.cos(half), np.sin(half)
        return rotation.quat_mult(rotation.quat_from_mat(self._mat_et), q)

    def _w_eb_b(self, t):
        w = np.zeros(t.shape + (3,))
        w[:, 2] = self.turn_rate
        return w

    def _dtheta_eb(self, t):
        out = np.zeros((t.size - 1, 3))
        out[:, 2] = self.turn_rate * np.diff(t)
        return out
