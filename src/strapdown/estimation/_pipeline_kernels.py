"""Numba kernels of the integration pipeline's per-epoch steps (:mod:`.pipeline`).

- :func:`_compensate_nb`: the sensor compensation of one chunk of increments
  (:meth:`ErrorModel.compensate_arrays` without the numpy temporaries);
- :func:`_extrapolate_nb`: a solution row carried from the navigator time to the
  epoch time (:func:`.pipeline.extrapolate`).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from .._earth_kernels import radii_of_curvature_nb

# the six couplings m_ab of the misalignment states, in state order (xy xz yx yz zx zy)
_PAIR_A = (0, 0, 1, 1, 2, 2)
_PAIR_B = (1, 2, 0, 2, 0, 1)


@njit(cache=True)
def _inverse3(A, out):
    """``out = A^-1`` of a 3x3 matrix (adjugate over the determinant)."""
    c00 = A[1, 1] * A[2, 2] - A[1, 2] * A[2, 1]
    c01 = A[1, 2] * A[2, 0] - A[1, 0] * A[2, 2]
    c02 = A[1, 0] * A[2, 1] - A[1, 1] * A[2, 0]
    det = A[0, 0] * c00 + A[0, 1] * c01 + A[0, 2] * c02
    out[0, 0] = c00 / det
    out[1, 0] = c01 / det
    out[2, 0] = c02 / det
    out[0, 1] = (A[0, 2] * A[2, 1] - A[0, 1] * A[2, 2]) / det
    out[1, 1] = (A[0, 0] * A[2, 2] - A[0, 2] * A[2, 0]) / det
    out[2, 1] = (A[0, 1] * A[2, 0] - A[0, 0] * A[2, 1]) / det
    out[0, 2] = (A[0, 1] * A[1, 2] - A[0, 2] * A[1, 1]) / det
    out[1, 2] = (A[0, 2] * A[1, 0] - A[0, 0] * A[1, 2]) / det
    out[2, 2] = (A[0, 0] * A[1, 1] - A[0, 1] * A[1, 0]) / det


@njit(cache=True)
def _compensate_nb(g_in, a_in, dts, sens, ncore, i_mis, g_out, a_out):
    """Remove the estimated sensor errors ``sens`` from increments, into ``g_out, a_out``.

    ``dtheta = A_g^-1 (dtheta_meas - b_g dt)``, ``dv = A_a^-1 (dv_meas - b_a dt)``
    with ``A = I + diag(s) + M`` (scale factors ``s`` with 21 core states,
    couplings ``M`` when ``i_mis >= 0``), the inverse of the sensor model of
    :mod:`.error_model` (biases at ``sens[9:12]``, ``sens[12:15]``, scale factors at
    ``sens[15:18]``, ``sens[18:21]``, couplings gyro then accelerometer from ``i_mis``).
    """
    m = g_in.shape[0]
    Ag = np.eye(3)
    Aa = np.eye(3)
    if ncore == 21:
        for c in range(3):
            Ag[c, c] += sens[15 + c]
            Aa[c, c] += sens[18 + c]
    if i_mis >= 0:
        for k in range(6):
            Ag[_PAIR_A[k], _PAIR_B[k]] = sens[i_mis + k]
            Aa[_PAIR_A[k], _PAIR_B[k]] = sens[i_mis + 6 + k]
    Ig = np.empty((3, 3))
    Ia = np.empty((3, 3))
    _inverse3(Ag, Ig)
    _inverse3(Aa, Ia)
    diag = i_mis < 0
    eg = np.empty(3)
    ea = np.empty(3)
    for k in range(m):
        dt = dts[k]
        for c in range(3):
            eg[c] = g_in[k, c] - sens[9 + c] * dt
            ea[c] = a_in[k, c] - sens[12 + c] * dt
        for c in range(3):
            if diag:
                g_out[k, c] = eg[c] / Ag[c, c]
                a_out[k, c] = ea[c] / Aa[c, c]
            else:
                g_out[k, c] = Ig[c, 0] * eg[0] + Ig[c, 1] * eg[1] + Ig[c, 2] * eg[2]
                a_out[k, c] = Ia[c, 0] * ea[0] + Ia[c, 1] * ea[1] + Ia[c, 2] * ea[2]


@njit(cache=True)
def _extrapolate_nb(est, dt_al, a_n, out):
    """``out`` = the row ``est`` moved from ``t_n`` to ``t_e = t_n + dt_al``: position with
    ``v dt + a dt^2 / 2``, velocity with ``a dt`` (``a_n`` NED acceleration)."""
    for c in range(est.shape[0]):
        out[c] = est[c]
    r_m, r_n = radii_of_curvature_nb(est[1])
    h = 0.5 * dt_al * dt_al
    d0 = est[4] * dt_al + a_n[0] * h
    d1 = est[5] * dt_al + a_n[1] * h
    d2 = est[6] * dt_al + a_n[2] * h
    out[1] = est[1] + d0 / (r_m + est[3])
    out[2] = est[2] + d1 / ((r_n + est[3]) * math.cos(est[1]))
    out[3] = est[3] - d2
    for c in range(3):
        out[4 + c] = est[4 + c] + a_n[c] * dt_al
