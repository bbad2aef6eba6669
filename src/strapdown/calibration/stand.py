"""Simulation of calibration stands: dividing-head positions and rate-table programmes.

Thesis 3.5: the accelerometers are calibrated in the +-1 g range by placing the
sensor block in known positions relative to gravity on an optical dividing head
(positioning error 5-10 arcsec); a single-axis head needs the block to be
re-mounted so that every axis changes its attitude relative to ``g``. The gyros
are calibrated on a rate table with its axis vertical, ``N >= 2`` rates per axis
(e.g. 7 rates -300..+300 deg/s), averaging each measurement (thesis 3.5;
Titterton & Weston, *Strapdown Inertial Navigation Technology*, 2nd ed., ch. 8.4-8.5;
Groves, *Principles of GNSS, Inertial, and Multisensor Integrated Navigation*,
2nd ed., 4.4).

Positions are attitudes ``mat_nb`` (body FRD -> NED, :mod:`strapdown`). At rest
the true inputs in body axes are

.. math::

    f^b = -C_{bn}\\, g^n = -g\\, C_{nb}^T e_D, \\qquad
    \\omega_{ie}^b = C_{nb}^T\\, \\omega_{ie}^n,

so an axis pointing *up* senses ``+g`` (``f = a - g``, :mod:`strapdown`).

Latitudes of the functions here are in **radians** (library convention for math
functions); :func:`strapdown.calibration.accel.local_gravity` takes degrees.
"""
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..earth import RATE, earth_rate_n, normal_gravity
from ..errors import InputError
from .model import TriadCalibration

__all__ = ["POSITION_KINDS", "positions", "position_labels", "up_directions",
           "static_specific_force", "static_earth_rate", "rate_table_programme",
           "simulate_outputs"]

#: Position sets of :func:`positions`.
POSITION_KINDS = ("6", "12", "18", "24", "single_axis")

_AX = "xyz"


def _faces() -> NDArray:
    """Body-frame up directions of the 6 canonical positions: +x, -x, +y, -y, +z, -z up."""
    e = np.eye(3)
    return np.stack([e[0], -e[0], e[1], -e[1], e[2], -e[2]])


def _edges(both: bool) -> NDArray:
    """Up directions tilted 45 deg between two body axes (cube edges), in opposite pairs.

    ``both=False``: the 3 pairs ``+-(e_i + e_j)/sqrt2`` (6 positions); ``True``: also
    ``+-(e_i - e_j)/sqrt2`` (all 12 edges).
    """
    out = []
    for i, j in ((0, 1), (0, 2), (1, 2)):
        signs = (1.0, -1.0) if both else (1.0,)
        for s in signs:
            d = np.zeros(3)
            d[i], d[j] = 1.0, s
            d /= np.sqrt(2.0)
            out += [d, -d]
    return np.stack(out)


def _mat_from_up(up: NDArray, north: NDArray | None = None) -> NDArray:
    """``mat_nb`` (m, 3, 3) whose body up direction is ``up`` (m, 3).

    Rows of ``mat_nb`` are the N, E, D axes in body coordinates: ``D = -up``; ``N``
    is ``north`` (or the body axis least aligned with ``up``) made orthogonal to
    ``D``; ``E = D x N`` makes the frame right-handed.
    """
    up = up / np.linalg.norm(up, axis=1, keepdims=True)
    if north is None:
        north = np.eye(3)[np.argmin(np.abs(up), axis=1)]
    down = -up
    n = north - np.sum(north * down, axis=1, keepdims=True) * down
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    e = np.cross(down, n)
    return np.stack([n, e, down], axis=1)


def _rz(psi: float) -> NDArray:
    c, s = np.cos(psi), np.sin(psi)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def up_directions(kind: str = "6") -> NDArray:
    """Body-frame unit vectors pointing up in each position of :func:`positions` (n, 3)."""
    return -positions(kind)[:, 2, :]


def positions(kind: str = "6") -> NDArray:
    """Attitudes ``mat_nb`` (n, 3, 3) of a dividing-head position sequence.

    Parameters
    ----------
    kind
        ``"6"``
            each body axis up and down: ``+x, -x, +y, -y, +z, -z`` up (the pairs of
            opposite positions of thesis 3.5; Titterton & Weston 8.5.1 "six-position
            test").
        ``"12"``
            the 6 plus 6 positions tilted 45 deg about a horizontal axis, up along
            ``+-(e_x+e_y)/sqrt2, +-(e_x+e_z)/sqrt2, +-(e_y+e_z)/sqrt2`` (opposite
            pairs): the smallest set here for which the orientation-free (norm)
            calibration is determined (9 parameters, the 12 directions lie on no
            other quadric than the sphere).
        ``"18"``
            the 6 plus all 12 cube-edge (45 deg tilted) positions.
        ``"24"``
            the 18 plus the 6 canonical positions rotated by 90 deg about the
            vertical (same specific force, Earth rate on the other horizontal body
            axis: separates gyro biases from the Earth rate).
        ``"single_axis"``
            re-mounting on a single-axis head with a horizontal shaft pointing north:
            three mountings (x, then y, then z along the shaft), four positions at
            0, 90, 180, 270 deg about the shaft each (12 positions, each canonical
            position twice).

    Returns
    -------
    (n, 3, 3) array of proper rotation matrices ``mat_nb``.
    """
    if kind == "6":
        return _mat_from_up(_faces())
    if kind == "12":
        return _mat_from_up(np.r_[_faces(), _edges(False)])
    if kind == "18":
        return _mat_from_up(np.r_[_faces(), _edges(True)])
    if kind == "24":
        six = _mat_from_up(_faces())
        return np.r_[_mat_from_up(np.r_[_faces(), _edges(True)]), _rz(np.pi / 2) @ six]
    if kind == "single_axis":
        mats = []
        e = np.eye(3)
        for a in range(3):
            b, c = (a + 1) % 3, (a + 2) % 3
            # rotating about the shaft (body axis a, north) by 90 deg steps brings
            # b, c, -b, -c up in turn
            ups = np.stack([e[b], e[c], -e[b], -e[c]])
            mats.append(_mat_from_up(ups, north=np.tile(e[a], (4, 1))))
        return np.concatenate(mats)
    raise InputError(f"unknown position set {kind!r}; expected one of "
                     f"{', '.join(POSITION_KINDS)}")


def position_labels(kind: str = "6") -> list[str]:
    """Human-readable labels of :func:`positions` (e.g. ``"+x up"``, ``"up (0.71, 0.71, 0)"``)."""
    out = []
    for d in up_directions(kind):
        i = int(np.argmax(np.abs(d)))
        if abs(abs(d[i]) - 1.0) < 1e-12:
            out.append(f"{'+' if d[i] > 0 else '-'}{_AX[i]} up")
        else:
            out.append("up (" + ", ".join(f"{v:.2g}" for v in d + 0.0) + ")")
    return out


def _check_mats(mat_nb: ArrayLike) -> NDArray:
    m = np.asarray(mat_nb, dtype=float)
    if m.ndim == 2:
        m = m[None]
    if m.ndim != 3 or m.shape[1:] != (3, 3):
        raise InputError(f"mat_nb must be (n, 3, 3), got shape {m.shape}")
    if not np.all(np.isfinite(m)):
        raise InputError("mat_nb must be finite")
    return m


def static_specific_force(mat_nb: ArrayLike, lat: float, alt: float = 0.0) -> NDArray:
    """True specific force ``f^b = -C_bn g^n`` (n, 3) [m/s^2] at rest in each position.

    ``g^n = [0, 0, g(lat, alt)]`` with WGS-84 normal gravity
    (:func:`strapdown.earth.normal_gravity`); ``lat`` [rad], ``alt`` [m].
    """
    m = _check_mats(mat_nb)
    g = float(normal_gravity(lat, alt))
    # -C_bn [0, 0, g] = -g * (third row of C_nb)
    return -g * m[:, 2, :]


def static_earth_rate(mat_nb: ArrayLike, lat: float) -> NDArray:
    """Earth rate in body axes ``w_ie^b = C_bn w_ie^n`` (n, 3) [rad/s]; ``lat`` [rad]."""
    m = _check_mats(mat_nb)
    w_n = earth_rate_n(lat)
    return np.einsum("kji,j->ki", m, w_n)


def rate_table_programme(rates_deg_s: ArrayLike = (-300, -200, -100, 0, 100, 200, 300),
                         axes: str = "xyz", lat: float | None = None) -> NDArray:
    """True body rates (n, 3) [rad/s] of a rate-table programme.

    For each body axis in ``axes`` (mounted along the vertical table axis, pointing
    up) and each table rate ``Omega`` in ``rates_deg_s``: ``w^b = Omega e_axis``
    (thesis 3.5: N >= 2 rates per axis, e.g. 7 rates -300..+300 deg/s). Order: axis
    major, rate minor (``n = len(axes) * len(rates)``).

    With ``lat`` [rad] the Earth rate is added. On a turning table its horizontal
    part rotates in body axes and averages out over whole revolutions of the dwell,
    leaving the vertical component ``Omega_E sin(lat)`` along the table axis; at a
    zero table rate the table is at rest in the ``+axis up`` position of
    :func:`positions` ``("6")`` and the full ``C_bn w_ie^n`` is added.
    """
    rates = np.deg2rad(np.atleast_1d(np.asarray(rates_deg_s, dtype=float)))
    if rates.ndim != 1 or rates.size == 0 or not np.all(np.isfinite(rates)):
        raise InputError("rates_deg_s must be a non-empty 1-D list of finite rates")
    if not axes or any(a not in _AX for a in axes):
        raise InputError(f"axes must be letters of 'xyz', got {axes!r}")
    idx = np.array([_AX.index(a) for a in axes])
    e = np.eye(3)[idx]                                   # (na, 3)
    w = (e[:, None, :] * rates[None, :, None]).reshape(-1, 3)
    if lat is not None:
        ax_rep = np.repeat(idx, rates.size)
        still = np.tile(rates == 0.0, idx.size)
        w = w + np.eye(3)[ax_rep] * RATE * np.sin(lat)
        if still.any():
            rest = positions("6")[2 * ax_rep[still]]       # "+axis up" positions
            w[still] = static_earth_rate(rest, lat)
    return w


def simulate_outputs(cal: TriadCalibration, x_true: ArrayLike, noise_density: ArrayLike,
                     dwell: ArrayLike, rng: np.random.Generator,
                     f_true: ArrayLike | None = None) -> NDArray:
    """Mean sensor outputs over each dwell: ``u = K x + b (+ G f) + n`` (n, 3).

    Parameters
    ----------
    cal
        The true calibration (its :meth:`~TriadCalibration.apply` is the forward model).
    x_true
        True inputs (n, 3) [m/s^2 | rad/s] in body axes.
    noise_density
        White-noise density, scalar or (3,) [m/s^2/sqrt(Hz) = m/s/sqrt(s) | rad/s/sqrt(Hz)]
        (velocity / angle random walk).
    dwell
        Averaging time(s) [s], scalar or (n,).
    rng
        :class:`numpy.random.Generator` (reproducible).
    f_true
        Specific force (n, 3) for the gyro g-sensitive term, if any.

    Notes
    -----
    The mean of white noise of density ``N`` over ``T`` has ``sigma = N / sqrt(T)``
    (Groves 4.4.3; IEEE Std 952 random walk), so each output gets
    ``n ~ Normal(0, (N / sqrt(T))^2)`` independently per axis and position. Bias
    instability and random walk are not simulated here.
    """
    x = np.asarray(x_true, dtype=float).reshape(-1, 3)
    dens = np.broadcast_to(np.asarray(noise_density, dtype=float), (3,))
    T = np.broadcast_to(np.asarray(dwell, dtype=float).reshape(-1), (x.shape[0],))
    if np.any(T <= 0) or np.any(dens < 0):
        raise InputError("dwell must be > 0 and noise_density >= 0")
    u = cal.apply(x, None if f_true is None else np.asarray(f_true, float).reshape(-1, 3))
    sd = dens[None, :] / np.sqrt(T)[:, None]
    return u + sd * rng.standard_normal(u.shape)
