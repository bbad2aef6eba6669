"""WGS-84 Earth model: constants, radii, rotation, gravity and coordinates.

All angles are in radians, lengths in metres, time in seconds. Functions
accept scalars or arrays and broadcast; vectors are on the last axis.

References
----------
- NIMA TR8350.2, *Department of Defense World Geodetic System 1984*, 3rd ed.
- P. D. Groves, *Principles of GNSS, Inertial, and Multisensor Integrated
  Navigation Systems*, 2nd ed., ch. 2 (eq. 2.105-2.106 radii, 2.134 gravity,
  2.112-2.113 coordinates).
- Thesis section 2.1 (Earth rate u, Schuler frequency sqrt(g/R)).
"""
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._earth_kernels import (A, B, E2, F, GE, GM, GP, J2, K_SOMIGLIANA,  # noqa: F401
                             M_RATIO, RATE)

__all__ = ["A", "B", "E2", "F", "GM", "J2", "RATE", "GE", "GP", "radii_of_curvature",
           "normal_gravity", "gravity_n", "gravitation_ecef", "gravity_ecef",
           "normal_gravitation_ecef",
           "lla_to_ecef", "ecef_to_lla", "mat_en", "mat_ie", "earth_rate_n",
           "transport_rate_n", "schuler_frequency"]

RATE_E = np.array([0.0, 0.0, RATE])  #: Earth rate vector in ECEF/ECI, rad/s


def radii_of_curvature(lat: ArrayLike) -> tuple[NDArray, NDArray]:
    """Meridian and transverse (prime-vertical) radii of curvature.

    ``r_m = a (1 - e^2) / (1 - e^2 sin^2 lat)^(3/2)``,
    ``r_n = a / (1 - e^2 sin^2 lat)^(1/2)`` (Groves eq. 2.105-2.106).

    Returns
    -------
    r_m, r_n : ndarray
        Radii in metres (without height).
    """
    s2 = np.sin(lat) ** 2
    w = np.sqrt(1.0 - E2 * s2)
    return A * (1.0 - E2) / w ** 3, A / w


def normal_gravity(lat: ArrayLike, alt: ArrayLike) -> NDArray:
    """Magnitude of WGS-84 normal gravity, positive down.

    Somigliana's closed formula on the ellipsoid,
    ``g0 = ge (1 + k sin^2 lat) / sqrt(1 - e^2 sin^2 lat)``, times the standard
    height correction ``1 - 2h/a (1 + f + m - 2 f sin^2 lat) + 3 h^2 / a^2``
    (TR8350.2 eq. 4-1 and 4-3).
    """
    lat = np.asarray(lat, dtype=float)
    alt = np.asarray(alt, dtype=float)
    s2 = np.sin(lat) ** 2
    g0 = GE * (1.0 + K_SOMIGLIANA * s2) / np.sqrt(1.0 - E2 * s2)
    return g0 * (1.0 - 2.0 / A * (1.0 + F + M_RATIO - 2.0 * F * s2) * alt
                 + 3.0 * alt ** 2 / A ** 2)


def gravity_n(lat: ArrayLike, alt: ArrayLike) -> NDArray:
    """Normal gravity vector in NED, ``[0, 0, normal_gravity(lat, alt)]``."""
    g = normal_gravity(lat, alt)
    out = np.zeros(g.shape + (3,))
    out[..., 2] = g
    return out


def gravitation_ecef(r_e: ArrayLike) -> NDArray:
    """Gravitational acceleration (no centrifugal term) with the J2 term, ECEF.

    ``gamma = -GM/r^3 [x (1 + c(1 - 5z^2/r^2)), y (1 + c(1 - 5z^2/r^2)),
    z (1 + c(3 - 5z^2/r^2))]``, ``c = 3/2 J2 a^2/r^2`` (Groves eq. 2.142).
    Valid in ECI as well, since it is symmetric about the polar axis.
    """
    r_e = np.asarray(r_e, dtype=float)
    x, y, z = r_e[..., 0], r_e[..., 1], r_e[..., 2]
    r2 = x * x + y * y + z * z
    c = 1.5 * J2 * A ** 2 / r2
    zz = 5.0 * z * z / r2
    k = -GM / (r2 * np.sqrt(r2))
    return np.stack([k * x * (1 + c * (1 - zz)), k * y * (1 + c * (1 - zz)),
                     k * z * (1 + c * (3 - zz))], axis=-1)


def gravity_ecef(r_e: ArrayLike) -> NDArray:
    """Gravity (J2 gravitation plus centrifugal) in ECEF: ``gamma - w x (w x r)``."""
    r_e = np.asarray(r_e, dtype=float)
    g = gravitation_ecef(r_e)
    g[..., 0] += RATE ** 2 * r_e[..., 0]
    g[..., 1] += RATE ** 2 * r_e[..., 1]
    return g


def normal_gravitation_ecef(r_e: ArrayLike) -> NDArray:
    """Gravitation in ECEF consistent with WGS-84 normal gravity [m/s^2].

    The vector whose sum with the centrifugal acceleration is the normal
    gravity vector along the ellipsoid normal:

    ``gamma_e = mat_en(lat, lon) @ [0, 0, g(lat, h)] - RATE^2 [x, y, 0]``,

    with ``g`` = :func:`normal_gravity` (Somigliana, TR8350.2 eq. 4-1, 4-3) at
    the geodetic coordinates of ``r_e`` and ``-w x (w x r) = RATE^2 [x, y, 0]``
    the centrifugal acceleration (Groves eq. 2.133). It is what an inertial
    (ECI) navigator must add to the specific force to reproduce the gravity
    ``earth.gravity_n`` of a NED navigator; valid in ECI after rotating
    ``r_e`` to ECEF and the result back. Differs from the J2 gravitation
    :func:`gravitation_ecef` by about 1e-5 m/s^2.
    """
    r_e = np.asarray(r_e, dtype=float)
    lat, lon, alt = ecef_to_lla(r_e)
    g = normal_gravity(lat, alt)
    down = mat_en(lat, lon)[..., :, 2]  # NED down axis resolved in ECEF
    out = down * g[..., None]
    out[..., 0] -= RATE ** 2 * r_e[..., 0]
    out[..., 1] -= RATE ** 2 * r_e[..., 1]
    return out


def lla_to_ecef(lat: ArrayLike, lon: ArrayLike, alt: ArrayLike) -> NDArray:
    """Geodetic latitude, longitude [rad] and ellipsoidal height [m] to ECEF [m]."""
    lat, lon, alt = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (lat, lon, alt)))
    _, r_n = radii_of_curvature(lat)
    cl = np.cos(lat)
    return np.stack([(r_n + alt) * cl * np.cos(lon), (r_n + alt) * cl * np.sin(lon),
                     (r_n * (1 - E2) + alt) * np.sin(lat)], axis=-1)


def ecef_to_lla(r_e: ArrayLike) -> tuple[NDArray, NDArray, NDArray]:
    """ECEF [m] to geodetic latitude, longitude [rad] and height [m].

    Fixed-point iteration on latitude (Groves eq. C.29), 8 steps: round-off
    accurate for heights up to the orbit of the Moon.
    """
    r_e = np.asarray(r_e, dtype=float)
    x, y, z = r_e[..., 0], r_e[..., 1], r_e[..., 2]
    p = np.hypot(x, y)
    lon = np.arctan2(y, x)
    lat = np.arctan2(z, p * (1 - E2))
    alt = np.zeros_like(p)
    for _ in range(8):
        s, c = np.sin(lat), np.cos(lat)
        r_n = A / np.sqrt(1 - E2 * s * s)
        with np.errstate(divide="ignore", invalid="ignore"):
            alt = np.where(np.abs(c) > 1e-3, p / c - r_n, z / s - r_n * (1 - E2))
        lat = np.arctan2(z, p * (1 - E2 * r_n / (r_n + alt)))
    return lat, lon, alt


def mat_en(lat: ArrayLike, lon: ArrayLike) -> NDArray:
    """Rotation matrix NED -> ECEF, ``vec_e = mat_en @ vec_n`` (Groves eq. 2.150)."""
    lat, lon = np.broadcast_arrays(np.asarray(lat, dtype=float), np.asarray(lon, dtype=float))
    sl, cl, so, co = np.sin(lat), np.cos(lat), np.sin(lon), np.cos(lon)
    m = np.empty(lat.shape + (3, 3))
    m[..., 0, 0] = -sl * co
    m[..., 0, 1] = -so
    m[..., 0, 2] = -cl * co
    m[..., 1, 0] = -sl * so
    m[..., 1, 1] = co
    m[..., 1, 2] = -cl * so
    m[..., 2, 0] = cl
    m[..., 2, 1] = 0.0
    m[..., 2, 2] = -sl
    return m


def mat_ie(t: ArrayLike) -> NDArray:
    """Rotation matrix ECEF -> ECI at time ``t`` [s] after the epoch where they coincide.

    ``vec_i = mat_ie @ vec_e``, a rotation by ``RATE * t`` about z.
    """
    t = np.asarray(t, dtype=float)
    a = RATE * t
    m = np.zeros(t.shape + (3, 3))
    m[..., 0, 0] = np.cos(a)
    m[..., 0, 1] = -np.sin(a)
    m[..., 1, 0] = np.sin(a)
    m[..., 1, 1] = np.cos(a)
    m[..., 2, 2] = 1.0
    return m


def earth_rate_n(lat: ArrayLike) -> NDArray:
    """Earth rate resolved in NED, ``[u cos lat, 0, -u sin lat]`` [rad/s]."""
    lat = np.asarray(lat, dtype=float)
    return np.stack([RATE * np.cos(lat), np.zeros_like(lat), -RATE * np.sin(lat)], axis=-1)


def transport_rate_n(lat: ArrayLike, alt: ArrayLike, VN: ArrayLike, VE: ArrayLike) -> NDArray:
    """Transport rate of NED relative to ECEF, resolved in NED [rad/s].

    ``[VE/(r_n + h), -VN/(r_m + h), -VE tan(lat)/(r_n + h)]`` (Groves eq. 5.44).
    """
    lat, alt, VN, VE = np.broadcast_arrays(*(np.asarray(v, dtype=float)
                                             for v in (lat, alt, VN, VE)))
    r_m, r_n = radii_of_curvature(lat)
    return np.stack([VE / (r_n + alt), -VN / (r_m + alt), -VE * np.tan(lat) / (r_n + alt)],
                    axis=-1)


def schuler_frequency(lat: float = 0.0, alt: float = 0.0) -> float:
    """Schuler angular frequency ``sqrt(g / R)`` [rad/s], R the geometric mean radius.

    About 1.24e-3 rad/s, a period of 84.4 min (thesis 2.1).
    """
    r_m, r_n = radii_of_curvature(lat)
    return float(np.sqrt(normal_gravity(lat, alt) / (np.sqrt(r_m * r_n) + alt)))
