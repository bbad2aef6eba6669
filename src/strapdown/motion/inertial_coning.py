"""Coning in inertial space: closed-form attitude, rate and increments (plain helpers).

:func:`coning_inertial` gives the attitude ``q_ib`` and rate ``w_ib_b`` of a body axis
describing a cone of half-angle ``th`` at frequency ``f`` in inertial space, and
:func:`coning_inertial_increments` its exact angle increments;
:class:`~strapdown.motion.analytic.Coning` is the same motion about a point on the Earth.
"""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InputError
from .analytic_motion import _param, _phase_diff_terms, _time

__all__ = ["coning_inertial", "coning_inertial_increments"]


def _coning_quat(half_angle: float, omega: float, t: NDArray) -> NDArray:
    """``q_c(t) = [cos(th/2), sin(th/2) cos Wt, sin(th/2) sin Wt, 0]``."""
    s, c = math.sin(0.5 * half_angle), math.cos(0.5 * half_angle)
    q = np.empty(t.shape + (4,))
    q[..., 0] = c
    q[..., 1] = s * np.cos(omega * t)
    q[..., 2] = s * np.sin(omega * t)
    q[..., 3] = 0.0
    return q


def _coning_rate(half_angle: float, omega: float, t: NDArray) -> NDArray:
    """``w_c(t) = [-W sin(th) sin Wt, W sin(th) cos Wt, -W (1 - cos th)]``."""
    w = np.empty(t.shape + (3,))
    w[..., 0] = -omega * math.sin(half_angle) * np.sin(omega * t)
    w[..., 1] = omega * math.sin(half_angle) * np.cos(omega * t)
    w[..., 2] = -omega * 2.0 * math.sin(0.5 * half_angle) ** 2     # -W (1 - cos th)
    return w


def _coning_dtheta(half_angle: float, omega: float, t: NDArray) -> NDArray:
    """Closed-form ``int w_c dt`` over consecutive samples, first row zero."""
    out = np.zeros(t.shape + (3,))
    dc, ds = _phase_diff_terms(omega, t)
    st = math.sin(half_angle)
    out[1:, 0] = st * dc
    out[1:, 1] = st * ds
    out[1:, 2] = -omega * 2.0 * math.sin(0.5 * half_angle) ** 2 * (t[1:] - t[:-1])
    return out


def _check_coning(half_angle: float, frequency: float) -> tuple[float, float]:
    th = _param(half_angle, "half_angle")
    if not 0.0 <= th < math.pi:
        raise InputError(f"half_angle must be in [0, pi) rad, got {half_angle!r}",
                         column="half_angle")
    f = _param(frequency, "frequency", positive=True)
    return th, 2.0 * math.pi * f


def coning_inertial(half_angle: float, frequency: float,
                    t: ArrayLike) -> tuple[NDArray, NDArray]:
    """Classical coning motion in inertial space: exact attitude and body rate.

    The body z axis sweeps a cone of half-angle ``th`` about the inertial z axis
    at angular frequency ``W = 2 pi frequency``:

    ``q_ib(t) = [cos(th/2), sin(th/2) cos Wt, sin(th/2) sin Wt, 0]``,

    ``w_ib_b(t) = [-W sin th sin Wt, W sin th cos Wt, -W (1 - cos th)]``,

    which satisfy ``dq_ib/dt = 1/2 q_ib ⊗ [0, w_ib_b]`` exactly (checked in the
    tests). The attitude is periodic, yet ``w_ib_b`` has the constant z
    component ``-W (1 - cos th)``: the classical coning drift that an attitude
    algorithm which only sums ``dtheta`` would make (Savage, *Strapdown
    Analytics* 2nd ed., sec. 7.1.1.1; Titterton & Weston 2nd ed., sec. 11.2.1).

    Parameters
    ----------
    half_angle
        Cone half-angle ``th`` [rad], in ``[0, pi)``.
    frequency
        Coning frequency [Hz] (cycles per second, not rad/s).
    t
        Times [s], 1-D.

    Returns
    -------
    q_ib : ndarray, shape (n, 4)
        Body -> inertial quaternion, scalar first.
    w_ib_b : ndarray, shape (n, 3)
        Body angular rate relative to inertial space, in body axes [rad/s].
    """
    th, omega = _check_coning(half_angle, frequency)
    t = _time(t)
    return _coning_quat(th, omega, t), _coning_rate(th, omega, t)


def coning_inertial_increments(half_angle: float, frequency: float, t: ArrayLike) -> NDArray:
    """Exact gyro angle increments of :func:`coning_inertial`, in closed form.

    ``dtheta_k = int_{t_{k-1}}^{t_k} w_ib_b dt =
    [sin th (cos Wt_k - cos Wt_{k-1}), sin th (sin Wt_k - sin Wt_{k-1}),
    -W (1 - cos th)(t_k - t_{k-1})]``, evaluated with product-to-sum forms (no
    cancellation for short intervals). First row zero.

    Parameters
    ----------
    half_angle, frequency
        As in :func:`coning_inertial` (rad, Hz).
    t
        Strictly increasing times [s], 1-D; need not be uniform.

    Returns
    -------
    dtheta : ndarray, shape (n, 3)
        Angle increments [rad]; row 0 is zero.
    """
    th, omega = _check_coning(half_angle, frequency)
    t = _time(t, increasing=True)
    return _coning_dtheta(th, omega, t)
