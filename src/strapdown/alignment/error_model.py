r"""Error model of the analytic alignment (thesis eq. 2.38) and its standard deviations.

First-order attitude errors of the analytic (coarse) alignment of
:mod:`strapdown.alignment.analytic` from sensor errors (:func:`alignment_errors`), their
σ from white sensor noise over an interval (:func:`alignment_sigma`), the interval a
heading accuracy needs (:func:`required_duration`), and Euler-angle errors from a
phi-angle error (:func:`euler_errors_from_phi`).

Error model (thesis eq. 2.38, first order)
------------------------------------------
Sensor errors (measured minus true) ``df_b``, ``dw_b`` resolved in NED,
``df_n = C df_b``, ``dw_n = C dw_b``. The alignment makes the computed
specific force vertical and the computed Earth rate free of an east
component; with the phi-angle error ``C_est = (I - [phi x]) C``
(:mod:`strapdown.estimation.error_model`) this gives exactly, to first order,

.. math::

    \phi_N = df_E / g, \qquad \phi_E = -df_N / g, \qquad
    \phi_D = \frac{dw_E}{u\cos\varphi} - \tan\varphi\,\frac{df_E}{g}.

For a level body at heading ``psi`` (``df_E = sin psi df_x + cos psi df_y``,
``dw_E = sin psi dw_x + cos psi dw_y``):

.. math::

    \delta\gamma = -df_y/g, \qquad \delta\vartheta = df_x/g, \qquad
    \delta\psi = -\phi_D = -\frac{\sin\psi\,dw_x + \cos\psi\,dw_y}{u\cos\varphi}
                 + \tan\varphi\,\frac{\sin\psi\,df_x + \cos\psi\,df_y}{g}.

Check against the thesis: eq. 2.38 reads ``dpsi0 = -(cos psi0 dw_x + sin psi0
dw_y)/omega_eta`` in the thesis's axes; with equal errors on the two
horizontal gyros both forms are ``-sqrt(2) sin(psi0 + 45 deg) dw / (u cos
phi)``, zero at ``psi0 = -45 deg, 135 deg`` -- the minima of Fig. 2.14 (the
thesis's expression assigns ``cos`` to the other horizontal axis because of its
own axis and heading conventions; the thesis drops the accelerometer term
``tan(phi) df_E / g``, which is 10x smaller in the Fig. 2.14 example at 50 deg).
Levelling errors ``~ df / g`` (thesis: "Δϑ0, Δγ0 ≈ Δa/g").

Standard deviations
-------------------
For white sensor noise the error of the mean over ``T`` is ``N / sqrt(T)``
(``N`` = ARW [rad/sqrt(s)] or VRW [m/s/sqrt(s)]); the σ of the angles follow
from the formulas above with independent axes:
``sigma_roll = sigma_pitch = sigma_f / g``,
``sigma_heading^2 = (sigma_w / (u cos phi))^2 + (tan phi sigma_f / g)^2``
(general attitude: the same linear map, evaluated at the attitude found).
When the noise densities are not given they are estimated from the data
(scatter of the means of 20 blocks of ``T/20`` (at least 1 s) times
``sqrt(T/20)``: white noise gives the density, vibration and rocking faster
than the block average out as they do in the alignment itself).
"""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import earth
from .. import rotation as rot

__all__ = ["euler_errors_from_phi", "alignment_errors", "alignment_sigma",
           "required_duration"]

_U = earth.RATE


def euler_errors_from_phi(phi_n: ArrayLike, roll: float, pitch: float, heading: float
                          ) -> NDArray:
    """Roll, pitch, heading errors [rad] of ``C_est = (I - [phi x]) C`` (first order).

    With ``C = Rz(psi) Ry(theta) Rx(gamma)``, a small change of the Euler angles
    rotates the NED frame by ``d psi e_3 + d theta Rz e_2 + d gamma Rz Ry e_1``;
    equating that to ``-phi`` gives a 3x3 linear system (singular at ±90° pitch).
    Accepts ``phi_n`` of shape (3,) or (..., 3).
    """
    cz, sz = math.cos(heading), math.sin(heading)
    cy, sy = math.cos(pitch), math.sin(pitch)
    E = np.array([[cz * cy, -sz, 0.0], [sz * cy, cz, 0.0], [-sy, 0.0, 1.0]])
    phi = -np.asarray(phi_n, dtype=float)
    out = np.linalg.solve(E, phi.reshape(-1, 3).T).T
    return out.reshape(phi.shape)


def _phi_matrix(mat_nb: NDArray, lat: float, g: float) -> NDArray:
    """Linear map ``[df_b, dw_b] (6) -> phi_n (3)`` of the alignment (module notes)."""
    wn = _U * math.cos(lat)
    M = np.zeros((3, 6))
    # df_n = C df_b, dw_n = C dw_b
    M[0, :3] = mat_nb[1] / g                                  # phi_N = df_E / g
    M[1, :3] = -mat_nb[0] / g                                 # phi_E = -df_N / g
    M[2, :3] = -math.tan(lat) * mat_nb[1] / g                 # phi_D accel part
    M[2, 3:] = mat_nb[1] / wn                                 # phi_D = dw_E / (u cos lat)
    return M


def alignment_errors(lat: ArrayLike, heading: ArrayLike, accel_error: ArrayLike = 0.0,
                     gyro_error: ArrayLike = 0.0, roll: float = 0.0, pitch: float = 0.0,
                     g: float | None = None) -> dict[str, NDArray]:
    r"""First-order analytic-alignment errors (thesis eq. 2.38, module notes).

    Parameters
    ----------
    lat, heading
        Latitude and true heading [rad]; arrays broadcast against each other.
    accel_error, gyro_error
        Body-axis (FRD) sensor errors, measured minus true [m/s², rad/s]: a
        scalar (same on all axes) or 3 values.
    roll, pitch
        True roll and pitch [rad] (scalars).
    g
        Gravity [m/s²] (default normal gravity at the latitude, sea level).

    Returns
    -------
    dict
        ``roll, pitch, heading`` errors (estimated minus true) [rad] and
        ``phi`` (..., 3) in NED, with the shape of ``broadcast(lat, heading)``.
        For a level body ``heading = -(sin psi dw_x + cos psi dw_y)/(u cos
        lat) + tan(lat)(sin psi df_x + cos psi df_y)/g``, ``pitch = df_x/g``,
        ``roll = -df_y/g``.
    """
    lat_a, psi_a = np.broadcast_arrays(np.asarray(lat, float), np.asarray(heading, float))
    df = np.broadcast_to(np.asarray(accel_error, float), (3,))
    dw = np.broadcast_to(np.asarray(gyro_error, float), (3,))
    x = np.r_[df, dw]
    phi = np.empty(lat_a.shape + (3,))
    out = np.empty(lat_a.shape + (3,))
    for idx in np.ndindex(lat_a.shape):          # a few hundred grid points at most
        la, ps = float(lat_a[idx]), float(psi_a[idx])
        c = rot.mat_from_rph(roll, pitch, ps)
        gg = float(earth.normal_gravity(la, 0.0)) if g is None else float(g)
        phi[idx] = _phi_matrix(c, la, gg) @ x
        out[idx] = euler_errors_from_phi(phi[idx], roll, pitch, ps)
    return {"roll": out[..., 0], "pitch": out[..., 1], "heading": out[..., 2], "phi": phi}


def alignment_sigma(mat_nb: NDArray, lat: float, T: float, arw: ArrayLike, vrw: ArrayLike,
                    g: float | None = None) -> NDArray:
    """σ of roll, pitch, heading [rad] from white noise averaged over ``T`` seconds.

    ``cov(df_b) = diag(vrw²)/T``, ``cov(dw_b) = diag(arw²)/T`` mapped through
    the first-order error model (module notes).
    """
    r, p, h = rot.rph_from_mat(mat_nb)
    gg = float(earth.normal_gravity(lat, 0.0)) if g is None else float(g)
    M = _phi_matrix(np.asarray(mat_nb, float), lat, gg)
    cz, sz = math.cos(float(h)), math.sin(float(h))
    cy, sy = math.cos(float(p)), math.sin(float(p))
    E = np.array([[cz * cy, -sz, 0.0], [sz * cy, cz, 0.0], [-sy, 0.0, 1.0]])
    J = -np.linalg.solve(E, M)
    q = np.r_[np.broadcast_to(np.asarray(vrw, float), (3,)) ** 2,
              np.broadcast_to(np.asarray(arw, float), (3,)) ** 2] / float(T)
    return np.sqrt(np.einsum("ij,j,ij->i", J, q, J))


def required_duration(heading_accuracy: float, lat: float, arw: float,
                      gyro_bias: float = 0.0) -> float:
    """Averaging time [s] for a 1σ heading accuracy [rad] from gyro white noise.

    ``T = (arw / (u cos lat))^2 / (sigma^2 - (b / (u cos lat))^2)`` (the bias
    part ``b/(u cos lat)`` is independent of ``T``); ``inf`` if the bias alone
    exceeds the requirement.
    """
    wn = _U * math.cos(lat)
    rem = heading_accuracy ** 2 - (gyro_bias / wn) ** 2
    if rem <= 0:
        return math.inf
    return (arw / wn) ** 2 / rem
