"""Numba forms of the Earth model (single points, SI units, radians).

The formulas and references are those of :mod:`strapdown.earth`; these are the
forms called from inside navigation kernels.
"""
import numpy as np
from numba import njit

A = 6378137.0
F = 1.0 / 298.257223563
B = A * (1.0 - F)
E2 = F * (2.0 - F)
RATE = 7.292115e-5
GM = 3.986004418e14
J2 = 1.082629821313e-3
GE = 9.7803253359
GP = 9.8321849378
# Somigliana constant k = b*gp/(a*ge) - 1 and m = w^2 a^2 b / GM (NIMA TR8350.2)
K_SOMIGLIANA = B * GP / (A * GE) - 1.0
M_RATIO = RATE ** 2 * A ** 2 * B / GM


@njit(cache=True)
def radii_of_curvature_nb(lat):
    s2 = np.sin(lat) ** 2
    w = np.sqrt(1.0 - E2 * s2)
    r_n = A / w
    r_m = A * (1.0 - E2) / (w * w * w)
    return r_m, r_n


@njit(cache=True)
def normal_gravity_nb(lat, alt):
    s2 = np.sin(lat) ** 2
    g0 = GE * (1.0 + K_SOMIGLIANA * s2) / np.sqrt(1.0 - E2 * s2)
    return g0 * (1.0 - 2.0 / A * (1.0 + F + M_RATIO - 2.0 * F * s2) * alt
                 + 3.0 * alt * alt / (A * A))


@njit(cache=True)
def gravitation_ecef_nb(r_e):
    x, y, z = r_e[0], r_e[1], r_e[2]
    r2 = x * x + y * y + z * z
    r = np.sqrt(r2)
    c = 1.5 * J2 * A * A / r2
    zz = 5.0 * z * z / r2
    k = -GM / (r2 * r)
    out = np.empty(3)
    out[0] = k * x * (1.0 + c * (1.0 - zz))
    out[1] = k * y * (1.0 + c * (1.0 - zz))
    out[2] = k * z * (1.0 + c * (3.0 - zz))
    return out


@njit(cache=True)
def normal_gravitation_ecef_nb(r_e):
    """Gravitation [m/s^2] in ECEF whose sum with the centrifugal term is normal gravity.

    ``gamma_e = mat_en [0, 0, g(lat, h)] - RATE^2 [x, y, 0]``, see
    :func:`strapdown.earth.normal_gravitation_ecef`.
    """
    lat, lon, alt = ecef_to_lla_nb(r_e)
    g = normal_gravity_nb(lat, alt)
    cl = np.cos(lat)
    out = np.empty(3)
    out[0] = -g * cl * np.cos(lon) - RATE * RATE * r_e[0]
    out[1] = -g * cl * np.sin(lon) - RATE * RATE * r_e[1]
    out[2] = -g * np.sin(lat)
    return out


@njit(cache=True)
def lla_to_ecef_nb(lat, lon, alt):
    r_m, r_n = radii_of_curvature_nb(lat)
    cl = np.cos(lat)
    out = np.empty(3)
    out[0] = (r_n + alt) * cl * np.cos(lon)
    out[1] = (r_n + alt) * cl * np.sin(lon)
    out[2] = (r_n * (1.0 - E2) + alt) * np.sin(lat)
    return out


@njit(cache=True)
def ecef_to_lla_nb(r_e):
    x, y, z = r_e[0], r_e[1], r_e[2]
    p = np.sqrt(x * x + y * y)
    lon = np.arctan2(y, x)
    # Fixed-point iteration on latitude (Groves eq. C.29 form); converges to
    # round-off in <= 5 steps for |h| < 1e5 km; start from the geocentric value.
    lat = np.arctan2(z, p * (1.0 - E2))
    alt = 0.0
    for _ in range(8):
        s = np.sin(lat)
        r_n = A / np.sqrt(1.0 - E2 * s * s)
        c = np.cos(lat)
        if abs(c) > 1e-3:
            alt = p / c - r_n
        else:
            alt = z / s - r_n * (1.0 - E2)
        lat = np.arctan2(z, p * (1.0 - E2 * r_n / (r_n + alt)))
    return lat, lon, alt


@njit(cache=True)
def mat_en_nb(lat, lon):
    sl, cl = np.sin(lat), np.cos(lat)
    so, co = np.sin(lon), np.cos(lon)
    m = np.empty((3, 3))
    m[0, 0] = -sl * co
    m[0, 1] = -so
    m[0, 2] = -cl * co
    m[1, 0] = -sl * so
    m[1, 1] = co
    m[1, 2] = -cl * so
    m[2, 0] = cl
    m[2, 1] = 0.0
    m[2, 2] = -sl
    return m
