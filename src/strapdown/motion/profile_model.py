"""The compiled motion model of a trajectory profile: the channel polynomials on
pieces, the Chebyshev cells of the position and the Gauss-Legendre rules of the
IMU increments (evaluated by :mod:`strapdown.motion._profile_kernels`).

Kinematic model
---------------
Five *channels* describe the motion: horizontal ground speed ``u >= 0``,
track heading ``psi`` (clockwise from north) with turn rate ``r = dpsi/dt``,
vertical speed ``w`` (up), and roll and pitch manoeuvre angles ``phi_m``,
``theta_m``. Then (NED)::

    v_n  = [u cos psi, u sin psi, -w]                       (+ vibration, below)
    roll = atan(u r / g0) + phi_m     (aircraft: coordinated bank; car: phi_m only)
    pitch = atan2(w, u) + theta_m     (body x along the flight path / road grade)
    heading = psi

(``g0 = 9.80665 m/s^2``; ``mat_nb = Rz(heading) Ry(pitch) Rx(roll)``). Speed is
the *horizontal* ground speed; in a climb the speed along the path is
``sqrt(u^2 + w^2)``.

Each channel changes only by *ramps* ``delta * s((t - t0)/T)`` with the quintic
smoothstep ``s(y) = 10 y^3 - 15 y^4 + 6 y^5`` (``s' = s'' = 0`` at both ends):
the speed, turn rate, vertical speed and manoeuvre angles are twice
continuously differentiable, so acceleration, jerk, angular rate and angular
acceleration are continuous everywhere, also at segment joins. Every segment
starts and ends steady (``r = w = 0``, manoeuvre angles 0, ``du/dt = 0``); only
speed, heading and altitude carry over. Inside a *piece* (between consecutive
ramp and segment boundaries) each channel is a single polynomial of degree
<= 6.

Superposed vibration (``coning``, ``sculling``, ``vibration``) adds, with an
envelope ``e(t)`` that rises by ``s`` over ``ramp`` seconds at the segment
start and falls likewise at its end, ``A_i e sin(W tau + p_i)`` to roll (i = x),
pitch (y) and heading (z), and a body-axis velocity ``nu_b`` with
``nu_i = -(B_i/W) e cos(W tau + p_i)``, i.e. a body acceleration
``B_i sin(W tau + p_i)`` at full envelope (``W = 2 pi frequency``,
``tau = t - segment start``)::

    v_n += mat_nb nu_b,    dv_n/dt += mat_nb (w_nb_b x nu_b + dnu_b/dt).

``coning`` (cone axis k): angular oscillations of amplitude ``A`` about the
two other axes in quadrature (phases 0 and -90 deg), so the body axis k sweeps
a cone of half-angle ~ A and ``w_nb_b`` has the rectified coning rate
``~ -A^2 W / 2`` about k. ``sculling`` (axis k): angular oscillation about k
and linear acceleration along the next axis (x -> y -> z -> x) with relative
``phase``. ``vibration``: general angular and linear amplitudes per axis.

Compilation
-----------
:func:`_compile` turns the ramps and vibration events of the segments (built by
:mod:`strapdown.motion.profile_builder`) into one polynomial per channel and piece;
:func:`_integrate` integrates the geodetic position on Chebyshev cells inside the
pieces; :func:`_rules` chooses the Gauss-Legendre nodes of each piece for a sample
interval. The equations of the ideal IMU and the accuracy are given in
:mod:`strapdown.motion.profile`.
"""
from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from . import _profile_kernels as pk
from .analytic_motion import _GL_NODES

_CHEB_N = 24
_CELL_MAX = 20.0           # s
_CELL_TOL = 5e-14
_PIECE_MAX = 100.0         # s
_RULE_TOL = 1e-19
_MERGE = 1e-9              # s: breakpoints closer than this are one
_CHEB_TRIM = 1e-3 * 2.0 ** -52   # dropped Chebyshev tail, relative (see _cheb_lengths)


def _wrap(a: float) -> float:
    """Angle wrapped to (-pi, pi]."""
    a = math.remainder(a, 2.0 * math.pi)
    return math.pi if a == -math.pi else a


# ======================================================================================
# compiled model
# ======================================================================================
@dataclasses.dataclass
class _Ramp:
    ch: int          # 0 speed, 1 turn rate, 2 vertical speed, 3 roll, 4 pitch manoeuvre
    t0: float
    T: float
    delta: float


@dataclasses.dataclass
class _Model:
    pt: NDArray
    pc: NDArray
    pev: NDArray
    ev: NDArray
    opt: NDArray
    psi_off: NDArray = None
    bw: NDArray = None
    ct: NDArray = None
    cs: NDArray = None
    cc: NDArray = None
    cn: NDArray = None

    @property
    def arrays(self) -> tuple:
        return self.pt, self.pc, self.pev, self.ev, self.opt

    @property
    def cells(self) -> tuple:
        return self.ct, self.cs, self.cc, self.cn


_S5 = np.array([0.0, 0.0, 0.0, 10.0, -15.0, 6.0])


def _compose(coeffs: NDArray, a: float, c: float) -> NDArray:
    """Coefficients in ``x`` of ``P(a + c x)`` for the polynomial ``P`` (ascending)."""
    out = np.zeros(len(coeffs))
    out[0] = coeffs[-1]
    for coef in coeffs[-2::-1]:
        new = a * out
        new[1:] += c * out[:-1]
        new[0] += coef
        out = new
    return out


def _chebyshev_matrices(n: int) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """Chebyshev-Lobatto points (ascending) and the matrices values -> coefficients,
    coefficients -> integral coefficients (zero at x = -1), integral coefficients ->
    values at the points."""
    j = np.arange(n + 1)
    xs = -np.cos(np.pi * j / n)
    tk = np.cos(np.outer(np.arange(n + 1), np.arccos(np.clip(xs, -1, 1))))  # T_m(x_j)
    cj = np.ones(n + 1)
    cj[[0, n]] = 0.5
    v2c = (2.0 / n) * tk * cj[None, :]
    v2c[[0, n]] *= 0.5
    integ = np.zeros((n + 2, n + 1))
    integ[1, 0] = 1.0
    if n >= 2:
        integ[1, 2] = -0.5
    for k in range(2, n + 2):
        integ[k, k - 1] = 1.0 / (2 * k)
        if k + 1 <= n:
            integ[k, k + 1] = -1.0 / (2 * k)
    sign = (-1.0) ** np.arange(n + 2)
    integ[0] = -(sign[1:, None] * integ[1:]).sum(axis=0)
    emat = np.cos(np.outer(np.arccos(np.clip(xs, -1, 1)), np.arange(n + 2)))
    return (np.ascontiguousarray(xs), np.ascontiguousarray(v2c), np.ascontiguousarray(integ),
            np.ascontiguousarray(emat))


_CHEB = _chebyshev_matrices(_CHEB_N)


def _gl_tables() -> tuple[NDArray, NDArray]:
    glx = np.zeros((9, 8))
    glw = np.zeros((9, 8))
    for n in range(1, 9):
        x, w = np.polynomial.legendre.leggauss(n)
        glx[n, :n] = 0.5 * (x + 1.0)
        glw[n, :n] = 0.5 * w
    return glx, glw


_GLX, _GLW = _gl_tables()
_GL_CONST = np.array([0.0] + [math.factorial(n) ** 4 / ((2 * n + 1) * math.factorial(2 * n) ** 3)
                              for n in range(1, 9)])


def _rules(bw: NDArray, h: float, max_nodes: int = _GL_NODES) -> tuple[NDArray, NDArray]:
    """Gauss-Legendre nodes and sub-intervals per piece for a sample interval ``h``.

    The fewest nodes ``n`` (>= 2) with ``c_n (W h)^(2n) <= 1e-19``, ``c_n = (n!)^4 /
    ((2n+1) ((2n)!)^3)`` the Gauss-Legendre error constant (Davis & Rabinowitz,
    *Methods of Numerical Integration*, eq. 2.7.12) applied to a band-limited
    integrand of bandwidth ``W``; beyond ``max_nodes``, that many nodes on equal
    sub-intervals.
    """
    max_nodes = int(min(max(max_nodes, 2), 8))
    x = bw * h
    rn = np.full(bw.shape, max_nodes, dtype=np.int64)
    rm = np.ones(bw.shape, dtype=np.int64)
    done = np.zeros(bw.shape, dtype=bool)
    for n in range(2, max_nodes + 1):
        ok = ~done & (_GL_CONST[n] * x ** (2 * n) <= _RULE_TOL)
        rn[ok] = n
        done |= ok
    xm = (_RULE_TOL / _GL_CONST[max_nodes]) ** (1.0 / (2 * max_nodes))
    rm[~done] = np.ceil(x[~done] / xm).astype(np.int64)
    return rn, np.maximum(rm, 1)


def _compile(ta: float, tb: float, u0: float, psi0: float, ramps: Sequence[_Ramp],
             events: Sequence[NDArray], opt: NDArray) -> _Model:
    """Channel polynomials on the pieces of ``[ta, tb]`` from the ramps (all starting at
    or after ``ta``, where the channels are steady: speed ``u0``, heading ``psi0``)."""
    pts = [ta, tb]
    for r in ramps:
        pts += [r.t0, r.t0 + r.T]
    for e in events:
        pts += [e[0], e[0] + e[2], e[1] - e[2], e[1]]
    pts = np.unique(np.clip(np.asarray(pts, dtype=float), ta, tb))
    keep = [pts[0]]
    for p in pts[1:]:
        if p - keep[-1] > _MERGE:
            n = int(math.ceil((p - keep[-1]) / _PIECE_MAX))   # long pieces are split so
            if n > 1:                                          # that the heading stays small
                keep.extend(np.linspace(keep[-1], p, n + 1)[1:-1])
            keep.append(p)
    keep[-1] = tb
    if len(keep) < 2:
        keep = [ta, tb]
    bounds = np.asarray(keep)
    npc = len(bounds) - 1
    pc = np.zeros((npc, pk.NCH, pk.NCOEF))
    pev = np.full((npc, pk.MAX_EV), -1, dtype=np.int64)
    order = sorted(ramps, key=lambda r: r.t0)
    const = [float(u0), 0.0, 0.0, 0.0, 0.0]
    active: list[_Ramp] = []
    ptr = 0
    psi_k = _wrap(float(psi0))
    psi_off = np.zeros(npc)              # 2 pi multiples removed before each piece
    off = float(psi0) - psi_k
    ev = (np.asarray(events, dtype=float).reshape(-1, pk.EV_SIZE) if len(events)
          else np.zeros((1, pk.EV_SIZE)))
    inv = 1.0 / np.arange(1, pk.NCOEF)
    for k in range(npc):
        a, b = bounds[k], bounds[k + 1]
        L = b - a
        m = 0.5 * (a + b)
        while ptr < len(order) and order[ptr].t0 < m:
            active.append(order[ptr])
            ptr += 1
        still = []
        for r in active:
            if r.t0 + r.T <= m:
                const[r.ch] += r.delta
            else:
                still.append(r)
        active = still
        polys = np.zeros((5, 6))
        polys[:, 0] = const
        for r in active:
            polys[r.ch] += r.delta * _compose(_S5, (a - r.t0) / r.T, L / r.T)
        pc[k, pk.CH_U, :6] = polys[0]
        pc[k, pk.CH_W, :6] = polys[2]
        pc[k, pk.CH_PHI, :6] = polys[3]
        pc[k, pk.CH_THE, :6] = polys[4]
        pc[k, pk.CH_PSI, 0] = psi_k
        pc[k, pk.CH_PSI, 1:] = L * polys[1] * inv
        # next piece's start heading, reduced to (-pi, pi] so that the round-off of the
        # trigonometric arguments stays ~1e-16 rad however many turns are flown
        psi_off[k] = off
        end = float(pc[k, pk.CH_PSI].sum())
        psi_k = _wrap(end)
        off += end - psi_k
    mids = 0.5 * (bounds[:-1] + bounds[1:])
    fill = np.zeros(npc, dtype=np.int64)
    for j, e in enumerate(events):
        sel = np.arange(np.searchsorted(mids, e[0], "right"), np.searchsorted(mids, e[1], "left"))
        if sel.size:
            if fill[sel].max() >= pk.MAX_EV:  # pragma: no cover - at most 3 per segment
                raise ValueError("more than 3 vibrations overlap")
            pev[sel, fill[sel]] = j
            fill[sel] += 1
    return _Model(bounds, pc, pev, ev, opt, psi_off=psi_off)


def _dummy_cells(pt: NDArray) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    return (np.array([pt[0], pt[-1]]), np.zeros((1, 3)), np.zeros((1, 3, _CHEB_N + 2)),
            np.ones((1, 3), dtype=np.int64))


def _cheb_lengths(cs: NDArray, cc: NDArray) -> NDArray:
    """Number of Chebyshev coefficients to sum per cell and component, shape (C, 3).

    Trailing coefficients are dropped while their absolute sum stays at most
    ``_CHEB_TRIM`` (1e-3 ulp) of the component's scale ``max(|start value|, sum |c_m|,
    1)``: the sum changes by less than that anywhere in the cell (``|T_m| <= 1``),
    and not at all where the dropped coefficients are zero (most are: smooth cells
    need a few terms of the degree-25 series).
    """
    mag = np.abs(cc)
    tail = np.cumsum(mag[:, :, ::-1], axis=2)[:, :, ::-1]       # tail[m] = sum_{j >= m}
    scale = np.maximum(np.maximum(np.abs(cs), tail[:, :, 0]), 1.0)
    need = (tail > _CHEB_TRIM * scale[:, :, None]).sum(axis=2)   # tail is non-increasing
    return np.ascontiguousarray(np.maximum(need, 1), dtype=np.int64)


def _bandwidths(model: _Model) -> NDArray:
    """Upper estimate of the angular frequency content [rad/s] of each piece."""
    pt, pc, pev, ev, _ = model.arrays
    L = np.diff(pt)
    x = (np.arange(9) + 0.5) / 9.0
    tt = np.ascontiguousarray((pt[:-1, None] + L[:, None] * x[None, :]).ravel())
    out = np.empty((tt.size, 18))
    pk.state(tt, out, *model.arrays, *_dummy_cells(pt))
    rot = (np.linalg.norm(out[:, 12:15], axis=1) + np.abs(out[:, 16])).reshape(-1, 9).max(axis=1)
    curved = (np.abs(pc[:, [pk.CH_U, pk.CH_W, pk.CH_PHI, pk.CH_THE], 2:]).max(axis=(1, 2)) > 0) | \
             (np.abs(pc[:, pk.CH_PSI, 2:]).max(axis=1) > 0)
    bw = rot + np.where(curved, 6.0 / L, 0.0)
    for j in range(pk.MAX_EV):
        e = pev[:, j]
        has = e >= 0
        if has.any():
            row = ev[e[has]]
            amp = np.abs(row[:, pk.EV_ANG:pk.EV_ANG + 3]).sum(axis=1)
            bw[has] += (2.0 + 2.0 * amp) * row[:, pk.EV_OMEGA]
    return np.maximum(bw, 1e-3)


def _integrate(model: _Model, lat: float, lon: float, h: float) -> None:
    """Position cells of a compiled model from the start position (sets ct, cs, cc)."""
    if model.bw is None:
        model.bw = _bandwidths(model)
    pt = model.pt
    bounds, piece = [pt[0]], []
    for k in range(len(pt) - 1):
        L = pt[k + 1] - pt[k]
        n = max(1, int(math.ceil(L / min(_CELL_MAX, 10.0 / model.bw[k]) - 1e-9)))
        edges = np.linspace(pt[k], pt[k + 1], n + 1)
        bounds.extend(edges[1:])
        piece.extend([k] * n)
    xs, v2c, integ, emat = _CHEB
    model.ct, model.cs, model.cc, status, t_bad = pk.build_cells(
        np.asarray(bounds), np.asarray(piece, dtype=np.int64), *model.arrays, model.bw, float(lat),
        float(lon), float(h), xs, v2c, integ, emat, _CELL_TOL, 1e-6)
    model.cn = _cheb_lengths(model.cs, model.cc)
    if status == pk.STATUS_POLE:
        raise _PositionError(t_bad, "the trajectory comes closer than 0.5 deg to a pole")
    if status == pk.STATUS_UNRESOLVED:  # pragma: no cover - guard; bandwidths are upper bounds
        raise _PositionError(t_bad, "the position integration did not converge")


class _PositionError(Exception):
    def __init__(self, t: float, message: str) -> None:
        super().__init__(message)
        self.t, self.message = t, message


def _end_position(model: _Model) -> tuple[float, float, float]:
    end = model.cs[-1] + model.cc[-1].sum(axis=1)
    return float(end[0]), float(end[1]), float(end[2])


def pk_find(edges: NDArray, t: NDArray) -> NDArray:
    """Piece (or cell) index of each time, as the kernels find it."""
    return np.clip(np.searchsorted(edges, t, side="right") - 1, 0, len(edges) - 2)
