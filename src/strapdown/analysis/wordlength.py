r"""Computational error of the attitude algorithm versus processor word length (thesis Fig. 3.5).

The on-board computer's arithmetic is emulated inside numba kernels of two attitude
algorithms: **every** arithmetic result (and every input and constant) is rounded to
the chosen number format before it is used again, so the kernel computes what a
processor with that word length would compute.

Number formats
--------------
``float`` with an N-bit mantissa (N = 2 … 53, hidden bit included; N = 53 is IEEE
binary64, N = 24 binary32). Round-to-nearest of a float64 ``x`` to N bits is done by
Veltkamp's splitting (Dekker 1971; Muller et al., *Handbook of Floating-Point
Arithmetic*, sec. 4.4.1):

.. math::

    c = (2^{53-N} + 1)\,x, \qquad \operatorname{rnd}_N(x) = c - (c - x),

three float64 operations, no branch, no allocation (the exponent range is that of
float64: only the mantissa is shortened). The unit round-off is ``u = 2^{-N}``.

``fixed`` with N-bit two's-complement words and F fraction bits (default
``F = N - 2``: sign bit, one integer bit, so the quaternion components ``|q_i| ≤ 1``
fit): ``rnd(x) = clip(⌊2^F x + ½⌋ / 2^F, ±(2^{N-1}-1)/2^F)``. Sums of representable
numbers are exact (unless they saturate); products are rounded. One binary point serves
all quantities (the gyro increments too), as in a simple fixed-point processor, so the
increments lose relative precision — that is the price of fixed point.

Algorithms
----------
``quaternion`` — third-order Picard quaternion algorithm (thesis sec. 3.4: Fig. 3.5 is
for "the algorithm of III order"; Picard successive approximations of
``q' = ½ q ⊗ ω`` with one gyro increment Δθ per cycle h):

.. math::

    q_{k+1} = q_k \otimes \Big[1 - \tfrac{|\Delta\theta|^2}{8},\;
              \Delta\theta\big(\tfrac12 - \tfrac{|\Delta\theta|^2}{48}\big)\Big],

followed by the first-order normalization ``q ← q (3 - |q|²)/2`` (no square root, as
on-board). Its methodical error under coning is the one-sample non-commutativity
error :func:`strapdown.mechanization.coning.coning_drift_theory` (N = 1), growing as
``h²``.

``rotvec`` — Savage's algorithm (Savage 1998, "Strapdown inertial navigation
integration algorithm design, part 1", J. Guidance 21(1), eq. 24–27; thesis eq. 3.41):
the rotation vector is integrated with ``i`` minor steps δt inside the quaternion step
``n = i δt``,

.. math::

    \alpha_m = \alpha_{m-1} + \Delta\theta_m, \qquad
    \beta_m = \beta_{m-1} + \tfrac12\big(\alpha_{m-1} + \tfrac16\Delta\theta_{m-1}\big)
              \times \Delta\theta_m, \qquad \phi = \alpha_i + \beta_i,

(``Δθ_{m-1}`` of the previous minor step, also across quaternion steps), then
``q ← q ⊗ q(φ)`` with the series ``q(φ) = [1 - φ²/8 + φ⁴/384,
φ(½ - φ²/48 + φ⁴/3840)]`` and the same normalization. The rotation vector and its
increments are small numbers, so in floating point their rounding errors are
relative to small magnitudes; only the quaternion product (once per ``n``) makes
round-off errors of size ``2^{-N}`` — the reason the rotation-vector intermediate cuts
the computational error (the thesis claims 2–3 orders of magnitude).

Drift
-----
For a motion class (cones of half-angle θ at several frequencies and initial phases,
closed-form attitude and exact gyro increments, :func:`cone_increments`), run each
member with the emulated arithmetic and with float64, and report the mean over the
class of

- ``total`` = angle(q_true* ⊗ q_N) / T,
- ``methodical`` = angle(q_true* ⊗ q_64) / T,
- ``computational`` = angle(q_64* ⊗ q_N) / T,

in arcsec/s, T the run duration (the final quaternion is normalized in float64 before
the angle is taken, so a norm error is not counted as attitude error).

Measured figures (default study, ``strapdown study wordlength``)
---------------------------------------------------------------
Motion class: cones θ = 1° at 2, 5, 10 Hz × 3 phases (each with its own constant
attitude offset), T = 4 s; cycles 0.1 … 20 ms (13, 4 per decade); N = 16 … 52 step 4
and 53; i = 10. Runtime about 2–3 s warm (about 15 s more on the very first call, when
numba compiles and caches the kernels). Results (asserted in
``tests/analysis/test_wordlength.py``):

- N = 53 reproduces the float64 run bit for bit (both algorithms).
- Computational drift ∝ 2^-N: least-squares slope of log2(drift) vs N, median over the
  cycles, -1.005 (quaternion) and -1.026 (rotvec) for float; -1.016 / -0.956 for fixed
  point.
- Float, quaternion (3rd order): minimum of the total drift over the cycle at
  5.3 ms (N = 16, 35 arcsec/s), 1.4 ms (N = 20, 6.7), 0.38 ms (N = 24, 1.4),
  0.24 ms (N = 32, 0.073); from N ≈ 36 on the minimum lies below the scanned 0.1 ms.
  Methodical floor at 0.1 ms: 0.0049 arcsec/s.
- Float, rotvec (Savage, i = 10): minimum at 12.9, 5.3, 2.2, 1.41, 0.59, 0.38, 0.24,
  0.16 ms for N = 16, 20, …, 44 (14.8, 1.2, 0.068, 0.0049, 4.3e-4, 4.0e-5, 5.3e-6,
  8.1e-7 arcsec/s) — the minimum moves to shorter cycles as N grows, as the thesis
  says.
- Optimal pair for 0.01 arcsec/s: quaternion N = 40 at 0.1 ms (grid edge); rotvec
  N = 28 at 1.41 ms. (The thesis's 0.01 arcsec/s at 48 bits is for its own motion
  class and algorithm; the numbers depend on the class.)
- Rotation-vector improvement of the computational drift, float: median 8× at the same
  cycle (5–12× over N) with i = 10 — about i, as expected since the O(2^-N) round-off of
  the O(1) quaternion components happens once per quaternion step — and 34× (12–80×)
  at the same methodical level; with i = 50: 29× (13–62×) and 88× (27–390×), i.e. the
  2–3 orders of the thesis are reached only at the same methodical level and large i.
  Fixed point gains much less (median 2× / 10×, i = 10): one binary point for all
  quantities rounds the small increments absolutely.

References
----------
Thesis sec. 3.4, Fig. 3.5. Savage, P. G., "Strapdown inertial navigation integration
algorithm design part 1: attitude algorithms", J. Guidance, Control, and Dynamics
21(1), 1998. Ignagni, M. B., "Optimal strapdown attitude integration algorithms",
J. Guidance 13(2), 1990. Dekker, T. J., "A floating-point technique for extending the
available precision", Numer. Math. 18, 1971.
"""
from __future__ import annotations

import math
from typing import Any, Iterable, Sequence

import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from numba import njit
from numpy.typing import NDArray

__all__ = ["ARCSEC", "ALGORITHMS", "ARITHMETICS", "number_format", "round_to_format",
           "quat3_run_nb", "savage_run_nb", "cone_increments", "cone_quat", "run_algorithm",
           "wordlength_drift", "drift_minima", "optimal_pair", "bits_scaling",
           "rotvec_improvement", "plot_wordlength"]

ARCSEC = math.pi / 180.0 / 3600.0
ALGORITHMS = ("quaternion", "rotvec")
ARITHMETICS = ("float", "fixed")

#: Format modes of the kernels: 0 = float64 (no rounding), 1 = float N bits, 2 = fixed.
MODE_F64, MODE_FLOAT, MODE_FIXED = 0, 1, 2


def number_format(arithmetic: str, bits: int, frac_bits: int | None = None
                  ) -> tuple[int, float, float]:
    """Kernel format ``(mode, a, b)`` of an arithmetic and word length.

    Parameters
    ----------
    arithmetic
        ``'float'`` (N-bit mantissa), ``'fixed'`` (N-bit word) or ``'float64'``.
    bits
        N: mantissa bits (2 … 53) or word bits (4 … 63).
    frac_bits
        Fixed point only: fraction bits F (default N - 2).

    Returns
    -------
    mode, a, b
        ``float``: ``a`` = Veltkamp splitter ``2^(53-N) + 1``; ``fixed``: ``a = 2^F``,
        ``b`` = the largest representable value.
    """
    if isinstance(bits, bool) or not isinstance(bits, (int, np.integer)):
        raise ValueError(f"bits must be an integer, got {bits!r}")
    bits = int(bits)
    if arithmetic == "float64":
        return MODE_F64, 0.0, 0.0
    if arithmetic == "float":
        if not 2 <= bits <= 53:
            raise ValueError(f"float mantissa bits must be in 2..53, got {bits}")
        return MODE_FLOAT, float(2.0 ** (53 - bits) + 1.0), 0.0
    if arithmetic == "fixed":
        if not 4 <= bits <= 63:
            raise ValueError(f"fixed-point word bits must be in 4..63, got {bits}")
        f = bits - 2 if frac_bits is None else int(frac_bits)
        if not 1 <= f <= bits - 1:
            raise ValueError(f"frac_bits must be in 1..{bits - 1}, got {f}")
        scale = 2.0 ** f
        return MODE_FIXED, scale, (2.0 ** (bits - 1) - 1.0) / scale
    raise ValueError(f"unknown arithmetic {arithmetic!r}; valid choices: float, fixed, float64")


@njit(cache=True, inline="always")
def _r(x, mode, a, b):
    """Round ``x`` to the emulated format (see the module docstring)."""
    if mode == MODE_FLOAT:
        c = a * x
        return c - (c - x)          # Veltkamp: x rounded to nearest with 53 - log2(a-1) bits
    if mode == MODE_FIXED:
        y = math.floor(x * a + 0.5) / a
        if y > b:                   # saturation, as a fixed-point ALU does
            return b
        if y < -b:
            return -b
        return y
    return x


@njit(cache=True)
def _round_array_nb(x, mode, a, b, out):
    for i in range(x.size):
        out[i] = _r(x[i], mode, a, b)


def round_to_format(x, arithmetic: str, bits: int, frac_bits: int | None = None) -> NDArray:
    """``x`` rounded to the format of :func:`number_format` (vectorized helper)."""
    mode, a, b = number_format(arithmetic, bits, frac_bits)
    x = np.ascontiguousarray(x, dtype=np.float64)
    out = np.empty_like(x)
    _round_array_nb(x.ravel(), mode, a, b, out.ravel())
    return out


@njit(cache=True, inline="always")
def _qmul_vec(q0, q1, q2, q3, s, vx, vy, vz, mode, a, b):
    """``q ⊗ [s, v]`` with every product and sum rounded (16 mul + 12 add)."""
    w = _r(_r(_r(q0 * s, mode, a, b) - _r(q1 * vx, mode, a, b), mode, a, b)
           - _r(_r(q2 * vy, mode, a, b) + _r(q3 * vz, mode, a, b), mode, a, b), mode, a, b)
    x = _r(_r(_r(q0 * vx, mode, a, b) + _r(q1 * s, mode, a, b), mode, a, b)
           + _r(_r(q2 * vz, mode, a, b) - _r(q3 * vy, mode, a, b), mode, a, b), mode, a, b)
    y = _r(_r(_r(q0 * vy, mode, a, b) - _r(q1 * vz, mode, a, b), mode, a, b)
           + _r(_r(q2 * s, mode, a, b) + _r(q3 * vx, mode, a, b), mode, a, b), mode, a, b)
    z = _r(_r(_r(q0 * vz, mode, a, b) + _r(q1 * vy, mode, a, b), mode, a, b)
           + _r(_r(q3 * s, mode, a, b) - _r(q2 * vx, mode, a, b), mode, a, b), mode, a, b)
    return w, x, y, z


@njit(cache=True, inline="always")
def _normalize1(q0, q1, q2, q3, mode, a, b):
    """First-order normalization ``q (3 - |q|²)/2`` in the emulated arithmetic."""
    n2 = _r(_r(_r(q0 * q0, mode, a, b) + _r(q1 * q1, mode, a, b), mode, a, b)
            + _r(_r(q2 * q2, mode, a, b) + _r(q3 * q3, mode, a, b), mode, a, b), mode, a, b)
    f = _r(1.5 - _r(0.5 * n2, mode, a, b), mode, a, b)
    return (_r(q0 * f, mode, a, b), _r(q1 * f, mode, a, b), _r(q2 * f, mode, a, b),
            _r(q3 * f, mode, a, b))


@njit(cache=True)
def quat3_run_nb(q_init, dth, mode, a, b, q_out):
    r"""Third-order quaternion algorithm over all increments ``dth`` (n, 3).

    ``q_{k+1} = q_k ⊗ [1 - |Δθ|²/8, Δθ(½ - |Δθ|²/48)]``, then ``q ← q(3 - |q|²)/2``;
    every operation rounded by ``(mode, a, b)`` (:func:`number_format`). Writes the
    final quaternion to ``q_out`` (4,). Allocation-free.
    """
    c8 = _r(0.125, mode, a, b)
    c48 = _r(1.0 / 48.0, mode, a, b)
    q0 = _r(q_init[0], mode, a, b)
    q1 = _r(q_init[1], mode, a, b)
    q2 = _r(q_init[2], mode, a, b)
    q3 = _r(q_init[3], mode, a, b)
    for k in range(dth.shape[0]):
        dx = _r(dth[k, 0], mode, a, b)   # the gyro data enter in the machine format
        dy = _r(dth[k, 1], mode, a, b)
        dz = _r(dth[k, 2], mode, a, b)
        d2 = _r(_r(_r(dx * dx, mode, a, b) + _r(dy * dy, mode, a, b), mode, a, b)
                + _r(dz * dz, mode, a, b), mode, a, b)
        s = _r(1.0 - _r(d2 * c8, mode, a, b), mode, a, b)
        c = _r(0.5 - _r(d2 * c48, mode, a, b), mode, a, b)
        vx = _r(dx * c, mode, a, b)
        vy = _r(dy * c, mode, a, b)
        vz = _r(dz * c, mode, a, b)
        q0, q1, q2, q3 = _qmul_vec(q0, q1, q2, q3, s, vx, vy, vz, mode, a, b)
        q0, q1, q2, q3 = _normalize1(q0, q1, q2, q3, mode, a, b)
    q_out[0] = q0
    q_out[1] = q1
    q_out[2] = q2
    q_out[3] = q3


@njit(cache=True)
def savage_run_nb(q_init, dth, n_inner, mode, a, b, q_out):
    r"""Savage's rotation-vector algorithm with ``n_inner`` minor steps per quaternion step.

    ``dth`` (1 + n_inner K, 3): ``dth[0]`` is the increment of the minor step before the
    start (it seeds the ``Δθ_{m-1}/6`` term), then K quaternion steps of ``n_inner``
    increments. Every operation is rounded by ``(mode, a, b)``. Writes the final
    quaternion to ``q_out`` (4,). Allocation-free.
    """
    c6 = _r(1.0 / 6.0, mode, a, b)
    c8 = _r(0.125, mode, a, b)
    c48 = _r(1.0 / 48.0, mode, a, b)
    c384 = _r(1.0 / 384.0, mode, a, b)
    c3840 = _r(1.0 / 3840.0, mode, a, b)
    q0 = _r(q_init[0], mode, a, b)
    q1 = _r(q_init[1], mode, a, b)
    q2 = _r(q_init[2], mode, a, b)
    q3 = _r(q_init[3], mode, a, b)
    px = _r(dth[0, 0], mode, a, b)
    py = _r(dth[0, 1], mode, a, b)
    pz = _r(dth[0, 2], mode, a, b)
    n_q = (dth.shape[0] - 1) // n_inner
    for k in range(n_q):
        ax = 0.0
        ay = 0.0
        az = 0.0
        bx = 0.0
        by = 0.0
        bz = 0.0
        for m in range(n_inner):
            j = 1 + k * n_inner + m
            dx = _r(dth[j, 0], mode, a, b)
            dy = _r(dth[j, 1], mode, a, b)
            dz = _r(dth[j, 2], mode, a, b)
            # u = α_{m-1} + Δθ_{m-1}/6
            ux = _r(ax + _r(px * c6, mode, a, b), mode, a, b)
            uy = _r(ay + _r(py * c6, mode, a, b), mode, a, b)
            uz = _r(az + _r(pz * c6, mode, a, b), mode, a, b)
            # β += ½ u × Δθ_m
            cx = _r(_r(uy * dz, mode, a, b) - _r(uz * dy, mode, a, b), mode, a, b)
            cy = _r(_r(uz * dx, mode, a, b) - _r(ux * dz, mode, a, b), mode, a, b)
            cz = _r(_r(ux * dy, mode, a, b) - _r(uy * dx, mode, a, b), mode, a, b)
            bx = _r(bx + _r(0.5 * cx, mode, a, b), mode, a, b)
            by = _r(by + _r(0.5 * cy, mode, a, b), mode, a, b)
            bz = _r(bz + _r(0.5 * cz, mode, a, b), mode, a, b)
            ax = _r(ax + dx, mode, a, b)
            ay = _r(ay + dy, mode, a, b)
            az = _r(az + dz, mode, a, b)
            px = dx
            py = dy
            pz = dz
        fx = _r(ax + bx, mode, a, b)
        fy = _r(ay + by, mode, a, b)
        fz = _r(az + bz, mode, a, b)
        f2 = _r(_r(_r(fx * fx, mode, a, b) + _r(fy * fy, mode, a, b), mode, a, b)
                + _r(fz * fz, mode, a, b), mode, a, b)
        f4 = _r(f2 * f2, mode, a, b)
        s = _r(_r(1.0 - _r(f2 * c8, mode, a, b), mode, a, b) + _r(f4 * c384, mode, a, b),
               mode, a, b)
        c = _r(_r(0.5 - _r(f2 * c48, mode, a, b), mode, a, b) + _r(f4 * c3840, mode, a, b),
               mode, a, b)
        q0, q1, q2, q3 = _qmul_vec(q0, q1, q2, q3, s, _r(fx * c, mode, a, b),
                                   _r(fy * c, mode, a, b), _r(fz * c, mode, a, b), mode, a, b)
        q0, q1, q2, q3 = _normalize1(q0, q1, q2, q3, mode, a, b)
    q_out[0] = q0
    q_out[1] = q1
    q_out[2] = q2
    q_out[3] = q3


# ---------------------------------------------------------------------------- motion class
def cone_quat(t, half_angle: float, freq: float) -> NDArray:
    """Closed-form ``q_ib(t)`` of pure coning (as
    :func:`strapdown.analysis.integration_errors.coning_motion`)."""
    t = np.asarray(t, dtype=float)
    om = 2.0 * np.pi * freq
    h = 0.5 * half_angle
    return np.stack([np.full_like(t, np.cos(h)), np.sin(h) * np.cos(om * t),
                     np.sin(h) * np.sin(om * t), np.zeros_like(t)], axis=-1)


def cone_increments(t0: float, dt: float, n: int, half_angle: float, freq: float) -> NDArray:
    r"""Exact gyro angle increments (n, 3) of pure coning over ``[t0 + j dt, t0 + (j+1) dt]``.

    Integrating ``ω = [-Ω sinθ sinΩt, Ω sinθ cosΩt, -Ω(1 - cosθ)]``:
    ``Δθ_x = -2 sinθ sin(Ω t_mid) sin(Ω dt/2)``,
    ``Δθ_y = 2 sinθ cos(Ω t_mid) sin(Ω dt/2)``,
    ``Δθ_z = -2Ω sin²(θ/2) dt`` — written as products so that no digits cancel.
    """
    om = 2.0 * np.pi * freq
    tm = t0 + dt * (np.arange(n) + 0.5)
    amp = 2.0 * np.sin(half_angle) * np.sin(0.5 * om * dt)
    out = np.empty((n, 3))
    out[:, 0] = -amp * np.sin(om * tm)
    out[:, 1] = amp * np.cos(om * tm)
    out[:, 2] = -2.0 * om * np.sin(0.5 * half_angle) ** 2 * dt
    return out


def _qmul(p: NDArray, q: NDArray) -> NDArray:
    """Quaternion product ``p ⊗ q`` (scalar first), float64."""
    return np.array([p[0] * q[0] - p[1] * q[1] - p[2] * q[2] - p[3] * q[3],
                     p[0] * q[1] + p[1] * q[0] + p[2] * q[3] - p[3] * q[2],
                     p[0] * q[2] - p[1] * q[3] + p[2] * q[0] + p[3] * q[1],
                     p[0] * q[3] + p[1] * q[2] - p[2] * q[1] + p[3] * q[0]])


def _offset(phase: float) -> NDArray:
    """Constant attitude ``q_off`` of the cone axis relative to the modelled inertial frame.

    ``q_true(t) = q_off ⊗ q_cone(t)`` has the same body rate as ``q_cone`` (a constant
    left factor drops out of ``2 q* ⊗ q'``), so the gyro increments are unchanged; the
    offset makes all four quaternion components O(1), as for a general attitude. Near
    the identity three components would be small and their floating-point rounding
    errors relatively tiny, which would hide the computational error.
    """
    r, p, y = 0.7 + phase, 0.4 + 0.5 * np.sin(phase), 2.3 + 1.7 * phase
    cr, sr, cp, sp, cy, sy = (np.cos(r / 2), np.sin(r / 2), np.cos(p / 2), np.sin(p / 2),
                              np.cos(y / 2), np.sin(y / 2))
    return np.array([cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
                     cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy])


def _angle(qa: NDArray, qb: NDArray) -> float:
    """Rotation angle [rad] between two quaternions (normalized in float64 first)."""
    qa = qa / np.linalg.norm(qa)
    qb = qb / np.linalg.norm(qb)
    d = abs(float(np.dot(qa, qb)))
    # 2 atan2(|vector part of qa* ⊗ qb|, |scalar|) is accurate at small angles
    w0, w1, w2, w3 = qa
    x0, x1, x2, x3 = qb
    v1 = w0 * x1 - w1 * x0 - w2 * x3 + w3 * x2
    v2 = w0 * x2 + w1 * x3 - w2 * x0 - w3 * x1
    v3 = w0 * x3 - w1 * x2 + w2 * x1 - w3 * x0
    return 2.0 * math.atan2(math.sqrt(v1 * v1 + v2 * v2 + v3 * v3), d)


def run_algorithm(algorithm: str, cycle: float, duration: float, half_angle: float, freq: float,
                  phase: float = 0.0, arithmetic: str = "float", bits: int = 53,
                  frac_bits: int | None = None, n_inner: int = 10) -> tuple[NDArray, NDArray]:
    """Run one algorithm over one cone; returns ``(q_computed, q_true)`` at the end.

    ``cycle`` is the gyro sample interval δt (for ``quaternion`` also the quaternion
    step; for ``rotvec`` the minor step, the quaternion step being ``n_inner δt``).
    ``phase`` [rad] shifts the start along the cone (``t0 = phase / Ω``).
    """
    mode, a, b = number_format(arithmetic, bits, frac_bits)
    per = 1 if algorithm == "quaternion" else int(n_inner)
    n_q = max(1, int(round(duration / (per * cycle))))
    n = n_q * per
    t0 = phase / (2.0 * np.pi * freq)
    q_off = _offset(phase)
    q_init = _qmul(q_off, cone_quat(np.array([t0]), half_angle, freq)[0])
    q_out = np.empty(4)
    if algorithm == "quaternion":
        quat3_run_nb(q_init, cone_increments(t0, cycle, n, half_angle, freq), mode, a, b, q_out)
    elif algorithm == "rotvec":
        if per < 1:
            raise ValueError(f"n_inner must be >= 1, got {n_inner}")
        dth = cone_increments(t0 - cycle, cycle, n + 1, half_angle, freq)
        savage_run_nb(q_init, dth, per, mode, a, b, q_out)
    else:
        raise ValueError(f"unknown algorithm {algorithm!r}; valid choices: "
                         + ", ".join(ALGORITHMS))
    q_true = _qmul(q_off, cone_quat(np.array([t0 + n * cycle]), half_angle, freq)[0])
    return q_out, q_true


def wordlength_drift(cycles: Iterable[float], bits: Iterable[int],
                     algorithms: Sequence[str] = ALGORITHMS, arithmetic: str = "float",
                     half_angle: float = math.radians(1.0),
                     freqs: Sequence[float] = (2.0, 5.0, 10.0),
                     phases: Sequence[float] = (0.0, 2.1, 4.2), duration: float = 2.0,
                     n_inner: int = 10, frac_bits: int | None = None,
                     workers: int | None = 1, progress: bool = False) -> pd.DataFrame:
    r"""Mean drift over a coning class versus cycle length and word length.

    Parameters
    ----------
    cycles
        Cycle lengths δt [s] (gyro sample interval; see :func:`run_algorithm`).
    bits
        Word lengths N (mantissa bits for ``float``, word bits for ``fixed``).
    algorithms
        ``'quaternion'`` (3rd-order Picard) and/or ``'rotvec'`` (Savage, ``n_inner``
        minor steps per quaternion step).
    arithmetic
        ``'float'`` or ``'fixed'``.
    half_angle, freqs, phases
        The motion class: cones of half-angle θ [rad] at each frequency [Hz] and
        initial phase [rad]; the drift is the mean over the class.
    duration
        Run length T [s].
    n_inner
        Rotation-vector minor steps i per quaternion step.
    frac_bits
        Fixed point: fraction bits (default N - 2).
    workers, progress
        The (algorithm, cycle) cases run through :func:`strapdown.analysis.sweep.run_sweep`
        (``workers=None``: all local cores).

    Returns
    -------
    pandas.DataFrame
        ``algorithm, arithmetic, bits, cycle, quat_step, total, methodical,
        computational`` (drifts in arcsec/s, means over the class; see the module
        docstring).
    """
    cycles = [float(c) for c in cycles]
    bits = [int(n) for n in bits]
    if not cycles or any(not np.isfinite(c) or c <= 0 for c in cycles):
        raise ValueError(f"cycles must be positive, got {cycles!r}")
    if not bits:
        raise ValueError("bits must not be empty")
    if not np.isfinite(duration) or duration <= 0:
        raise ValueError(f"duration must be positive, got {duration!r}")
    for n in bits:
        number_format(arithmetic, n, frac_bits)     # validate early
    members = [(f, p) for f in freqs for p in phases]
    if not members:
        raise ValueError("the motion class is empty (freqs and phases)")
    from functools import partial

    from .sweep import run_sweep
    case = partial(_drift_case, bits=bits, arithmetic=arithmetic, half_angle=half_angle,
                   members=members, duration=duration, n_inner=n_inner, frac_bits=frac_bits)
    cases = [{"alg": alg, "h": h} for alg in algorithms for h in cycles]
    df = run_sweep(case, cases, workers=workers, progress=progress,
                   description="word length")
    return df[["algorithm", "arithmetic", "bits", "cycle", "quat_step", "total", "methodical",
               "computational"]].reset_index(drop=True)


def _drift_case(alg: str, h: float, bits: list[int], arithmetic: str, half_angle: float,
                members: list[tuple[float, float]], duration: float, n_inner: int,
                frac_bits: int | None) -> list[dict[str, Any]]:
    """The rows of :func:`wordlength_drift` for one algorithm and cycle (one sweep case)."""
    per = 1 if alg == "quaternion" else int(n_inner)
    n_q = max(1, int(round(duration / (per * h))))
    t_run = n_q * per * h
    ref = [run_algorithm(alg, h, duration, half_angle, f, p, "float64", 53, n_inner=n_inner)
           for f, p in members]
    meth = np.mean([_angle(q, qt) for q, qt in ref]) / t_run / ARCSEC
    rows = []
    for n in bits:
        tot, comp = [], []
        for (f, p), (q64, qt) in zip(members, ref):
            q, _ = run_algorithm(alg, h, duration, half_angle, f, p, arithmetic, n, frac_bits,
                                 n_inner)
            tot.append(_angle(q, qt))
            comp.append(_angle(q, q64))
        rows.append({"algorithm": alg, "arithmetic": arithmetic, "bits": n, "cycle": h,
                     "quat_step": per * h, "total": float(np.mean(tot)) / t_run / ARCSEC,
                     "methodical": float(meth),
                     "computational": float(np.mean(comp)) / t_run / ARCSEC})
    return rows


def drift_minima(df: pd.DataFrame) -> pd.DataFrame:
    """Minimum of the total drift over the cycle length, per algorithm/arithmetic/N.

    Returns ``algorithm, arithmetic, bits, best_cycle, min_total, interior`` where
    ``interior`` is True when the minimum is not at an end of the cycle grid (a real
    minimum rather than the edge of the scanned range).
    """
    rows = []
    for (alg, ar, n), g in df.groupby(["algorithm", "arithmetic", "bits"], sort=True):
        g = g.sort_values("cycle")
        i = int(np.argmin(g["total"].to_numpy()))
        rows.append({"algorithm": alg, "arithmetic": ar, "bits": int(n),
                     "best_cycle": float(g["cycle"].iloc[i]),
                     "min_total": float(g["total"].iloc[i]),
                     "interior": bool(0 < i < len(g) - 1)})
    return pd.DataFrame(rows, columns=["algorithm", "arithmetic", "bits", "best_cycle",
                                       "min_total", "interior"])


def optimal_pair(minima: pd.DataFrame, required: float) -> pd.DataFrame:
    """The optimal (cycle length, word length) pair per algorithm for a required drift.

    The shortest word length whose minimum total drift does not exceed ``required``
    [arcsec/s], with the cycle at which it is reached (thesis Fig. 3.5, right: the
    minimal total error and the corresponding number of bits). ``bits`` is NaN when no
    scanned word length meets the requirement.
    """
    rows = []
    for (alg, ar), g in minima.groupby(["algorithm", "arithmetic"], sort=True):
        ok = g[g["min_total"] <= required].sort_values("bits")
        if len(ok):
            r = ok.iloc[0]
            rows.append({"algorithm": alg, "arithmetic": ar, "required": required,
                         "bits": int(r["bits"]), "cycle": float(r["best_cycle"]),
                         "min_total": float(r["min_total"])})
        else:
            rows.append({"algorithm": alg, "arithmetic": ar, "required": required,
                         "bits": np.nan, "cycle": np.nan, "min_total": np.nan})
    return pd.DataFrame(rows)


def bits_scaling(df: pd.DataFrame, max_bits: int = 52) -> pd.DataFrame:
    r"""Least-squares slope of ``log2(computational drift)`` versus N, per algorithm and cycle.

    Round-to-nearest with an N-bit mantissa has the unit round-off ``2^{-N}``, and the
    computational error is a sum of such round-offs, so the slope should be ``-1``
    (the error halves with every extra bit). Rows with ``bits > max_bits`` (float64,
    where the "computational" drift is zero by construction) are left out.
    """
    rows = []
    for (alg, ar, h), g in df[df["bits"] <= max_bits].groupby(
            ["algorithm", "arithmetic", "cycle"], sort=True):
        g = g[g["computational"] > 0]
        if len(g) < 2:
            continue
        slope = float(np.polyfit(g["bits"], np.log2(g["computational"]), 1)[0])
        rows.append({"algorithm": alg, "arithmetic": ar, "cycle": float(h), "slope": slope})
    return pd.DataFrame(rows, columns=["algorithm", "arithmetic", "cycle", "slope"])


def rotvec_improvement(df: pd.DataFrame, max_bits: int = 52) -> pd.DataFrame:
    """How much the rotation-vector intermediate lowers the computational drift.

    Per word length N and quaternion-algorithm cycle h: ``same_cycle`` = computational
    drift of ``quaternion`` / that of ``rotvec`` at the same cycle δt = h;
    ``same_methodical`` = the same ratio with ``rotvec`` at the (longer) cycle h' at which
    its methodical drift equals that of ``quaternion`` at h (log-log interpolation; NaN
    outside the scanned range) — the comparison "at the same methodical level" of the
    thesis (sec. 3.4: 2–3 orders of magnitude).
    """
    rows = []
    d = df[df["bits"] <= max_bits]
    for (ar, n), g in d.groupby(["arithmetic", "bits"], sort=True):
        gq = g[g["algorithm"] == "quaternion"].sort_values("cycle")
        gr = g[g["algorithm"] == "rotvec"].sort_values("cycle")
        if gq.empty or gr.empty:
            continue
        lm = np.log(gr["methodical"].to_numpy())
        # interpolate on the rising branch only: at long quaternion steps (i δt near a
        # multiple of the coning period) the methodical drift stops being monotonic
        k = int(np.argmax(np.diff(lm) <= 0)) + 1 if np.any(np.diff(lm) <= 0) else lm.size
        lm = lm[:k]
        lh = np.log(gr["cycle"].to_numpy())[:k]
        lc = np.log(np.maximum(gr["computational"].to_numpy(), 1e-300))[:k]
        for r in gq.itertuples(index=False):
            same = gr[np.isclose(gr["cycle"], r.cycle)]
            same_cycle = (r.computational / same["computational"].iloc[0]
                          if len(same) and same["computational"].iloc[0] > 0 else np.nan)
            target = np.log(r.methodical)
            if lm.size >= 2 and lm[0] <= target <= lm[-1]:
                h2 = float(np.exp(np.interp(target, lm, lh)))
                c2 = float(np.exp(np.interp(np.log(h2), lh, lc)))
                same_meth = r.computational / c2
            else:
                h2, same_meth = np.nan, np.nan
            rows.append({"arithmetic": ar, "bits": int(n), "cycle": float(r.cycle),
                         "rotvec_cycle_same_methodical": h2, "same_cycle": float(same_cycle),
                         "same_methodical": float(same_meth)})
    return pd.DataFrame(rows, columns=["arithmetic", "bits", "cycle",
                                       "rotvec_cycle_same_methodical", "same_cycle",
                                       "same_methodical"])


def plot_wordlength(df: pd.DataFrame, minima: pd.DataFrame, show_bits: Sequence[int] | None = None,
                    ref_cycle: float | None = None) -> Figure:
    """Three panels: total drift vs cycle for several N (both algorithms); minimum drift
    and best cycle vs N; computational drift vs N at ``ref_cycle`` with a ``2^-N`` line."""
    fig = Figure(figsize=(15.0, 4.8))
    ax1, ax2, ax3 = fig.subplots(1, 3)
    all_bits = sorted(df["bits"].unique())
    if show_bits is None:
        show_bits = all_bits[::max(1, len(all_bits) // 4)]
    styles = {"quaternion": "-", "rotvec": "--"}
    colors = {}
    for (alg, n), g in df.groupby(["algorithm", "bits"]):
        if n not in show_bits:
            continue
        g = g.sort_values("cycle")
        line = ax1.loglog(g["cycle"], np.maximum(g["total"], 1e-14), styles.get(alg, ":"),
                          marker=".", color=colors.get(n), label=f"{alg}, N={n}")[0]
        colors.setdefault(n, line.get_color())
    from matplotlib.ticker import NullFormatter
    ax1.xaxis.set_minor_formatter(NullFormatter())
    ax1.set_xlabel("cycle length δt [s]")
    ax1.set_ylabel("total drift [arcsec/s]")
    ax1.set_title("Fig. 3.5 (left): total drift vs cycle")
    ax1.grid(True, which="both", alpha=0.3)
    ax1.legend(fontsize=7)
    ax2b = ax2.twinx()
    for alg, g in minima.groupby("algorithm"):
        ax2.semilogy(g["bits"], g["min_total"], styles.get(alg, ":"), marker="o",
                     label=f"{alg}: min drift")
        ax2b.semilogy(g["bits"], g["best_cycle"], styles.get(alg, ":"), marker="x", color="gray",
                      label=f"{alg}: best cycle")
    ax2.set_xlabel("word length N [bits]")
    ax2.set_ylabel("minimum total drift [arcsec/s]")
    ax2b.set_ylabel("best cycle [s] (gray)")
    ax2.set_title("Fig. 3.5 (right): minimum vs word length")
    ax2.grid(True, which="both", alpha=0.3)
    ax2.legend(fontsize=7, loc="upper right")
    cyc = np.array(sorted(df["cycle"].unique()))
    if ref_cycle is None:
        ref_cycle = float(cyc[len(cyc) // 2])
    ref_cycle = float(cyc[np.argmin(np.abs(np.log(cyc / ref_cycle)))])
    sel = df[(df["cycle"] == ref_cycle) & (df["bits"] <= 52)]   # N = 53: zero by construction
    for alg, g in sel.groupby("algorithm"):
        g = g.sort_values("bits")
        ax3.semilogy(g["bits"], np.maximum(g["computational"], 1e-16), styles.get(alg, ":"),
                     marker="o", label=f"{alg}")
        g0 = g
        if len(g0):
            n0, c0 = g0["bits"].iloc[0], g0["computational"].iloc[0]
            nn = np.array(g0["bits"])
            ax3.semilogy(nn, c0 * 2.0 ** (n0 - nn), ":", color="k", lw=0.8)
    ax3.set_xlabel("word length N [bits]")
    ax3.set_ylabel("computational drift [arcsec/s]")
    ax3.set_title(f"computational, δt = {ref_cycle:.3g} s (dotted: 2^-N)")
    ax3.grid(True, which="both", alpha=0.3)
    ax3.legend(fontsize=7)
    fig.tight_layout()
    return fig
