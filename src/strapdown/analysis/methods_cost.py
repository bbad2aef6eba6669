r"""Accuracy versus computing cost of every attitude representation and method (Fig. 2.10, 2.11).

The accuracy side is :func:`strapdown.analysis.integration_errors.integration_errors`
(attitude error at the end of a closed-form motion, for each step, kinematic equation
and integration method). The cost side is given two ways:

``flops`` — floating-point operations per attitude update counted from the stages of
the method (:func:`flop_count`). With ``s`` stages (derivative evaluations ``Z``),
state size ``n`` and ``nnz(A)``, ``nnz(b)`` the non-zero tableau entries,

.. math::

    \text{flops} = s\,F_Z + 2n\,(\operatorname{nnz}A + \operatorname{nnz}b) + F_{\text{norm}}
                   (+ F_{\phi\to q}),

where ``F_Z`` is the cost of one right-hand side (w_ref = 0, rate known):

=========== ==== ============================================================ =========
equation    n    Z                                                             F_Z
=========== ==== ============================================================ =========
quaternion  4    ``½ q ⊗ ω``: 12 mul, 8 add, 4 scale                           24
dcm         9    ``C [ω×]``: 9 × (2 mul + 1 add)                               27
euler       3    2 mul, 1 add (u), 5 mul/add, 2 div; + sin, cos of roll, pitch 11 + 4 T
rotvec      3    two cross products 18, ``|φ|²`` 5, series coefficient 5,      40
                 combination 12 (Bortz)
=========== ==== ============================================================ =========

``F_norm``: quaternion ``q/|q|`` 11 + sqrt + div; DCM two iterations of
``C ← 1.5C - 0.5 C CᵀC`` 2 × 117; Euler none. The rotation vector adds ``q(φ)``
(9 + sqrt, sin, cos, div), the quaternion product (28) and the normalization (11 + 2).
Predictor–corrector methods (PECE) cost two evaluations of ``Z`` and
``2n`` flops per history term of the predictor and of the corrector. The N-sample
``coning`` method costs ``9N`` flops for the sums and the cross product instead of the
Bortz integration. "special" counts the square roots, divisions and trigonometric
functions separately (each costs 10–40 flops on a typical FPU). The count is of the
algorithm, not of this implementation (which carries 9-element tuples).

``time`` — measured time per update of the numba kernel
:func:`strapdown.mechanization._attitude_kernels.integrate_loop_nb` (best of
``repeat`` runs of ``n_updates`` updates, :func:`time_per_update`), for one gyro
increment per update (constant rate over the step), so that the time is that of the
kinematic algorithm and not of the rate interpolation.

Measured figures (default ``strapdown study methods``: oscillation motion, 10 s, exact
rate, steps 2 … 50 ms; about 5 s)
-----------------------------------------------------------------------------------
Flops per update / measured ns per update (numba, this machine) / error at h = 10 ms
[arcsec]: quaternion euler 43 / 238 / 1.0e3; quaternion rk4 163 / 269 / 5.0e-4;
quaternion abm4 123 / 219 / 2.6e-2; quaternion kutta3 131 / 255 / 5.2e-3; dcm rk4
468 / 353 / 6.7e-4; euler-angle rk4 86 + 16 special / 418 / 8.0e-4; rotvec rk4
250 / 275 / 5.5e-4; rotvec coning (one sample) 48 / 177 / 6.3. The measured time is
dominated by the per-update overhead of the general kernel (≈ 200 ns), so it spreads
much less than the flop count: rk4 costs ~13 % more time than euler for ~6 orders of
magnitude less error, which makes 4th-order methods the clear choice; predictor–
correctors save derivative evaluations but not time here.

References
----------
Thesis sec. 2.3 (Tables 2.1, 2.2, Fig. 2.10, 2.11). Savage, P. G., "Strapdown inertial
navigation integration algorithm design part 1", J. Guidance 21(1), 1998 (operation
counts as a design criterion). Hairer, Nørsett, Wanner, *Solving ODE I*, sec. II.1, III.1.
"""
from __future__ import annotations

import time
from typing import Iterable, Sequence

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from strapdown.analysis.integration_errors import integration_errors
from strapdown.mechanization import _attitude_kernels as _k
from strapdown.mechanization.attitude import initial_state, representation_id
from strapdown.mechanization.coning import coning_coefficients
from strapdown.mechanization.integrators import METHOD_NAMES, get_method

__all__ = ["REPRESENTATION_NAMES", "flop_count", "time_per_update", "methods_cost",
           "plot_methods_cost"]

REPRESENTATION_NAMES = ("euler", "dcm", "quaternion", "rotvec")
_N_STATE = {"euler": 3, "dcm": 9, "quaternion": 4, "rotvec": 3}
_F_Z = {"euler": (11, 4), "dcm": (27, 0), "quaternion": (24, 0), "rotvec": (40, 0)}
_F_NORM = {"euler": (0, 0), "dcm": (234, 0), "quaternion": (11, 2),
           "rotvec": (9 + 28 + 11, 4 + 2)}  # q(φ), q ⊗ q(φ), normalization
_PC_TERMS = {"pc2": (1, 2), "abm3": (3, 3), "abm4": (4, 4)}  # (predictor, corrector) terms


def flop_count(representation: str, method: str, samples_per_update: int = 1) -> dict:
    """Operations per attitude update, counted from the stages (module docstring).

    Returns
    -------
    dict
        ``evaluations`` (derivative evaluations per update), ``flops`` (adds and
        multiplies) and ``special`` (sqrt, division, trigonometric calls).
    """
    rep = {0: "euler", 1: "dcm", 2: "quaternion", 3: "rotvec"}[representation_id(representation)]
    m = get_method(method)
    n = _N_STATE[rep]
    fz, sz = _F_Z[rep]
    fn, sn = _F_NORM[rep]
    if m.kind == "coning":
        if rep != "rotvec":
            raise ValueError("method 'coning' needs representation 'rotvec'")
        big_n = int(samples_per_update)
        # ΣΔθ: 3(N-1) adds; Σ k_i Δθ_i: 3(N-1) mul + 3(N-2) adds; cross 9; + 3 adds
        flops = 3 * (big_n - 1) + 3 * (big_n - 1) + 3 * max(big_n - 2, 0) + (12 if big_n > 1 else 0)
        return {"evaluations": 0, "flops": flops + fn, "special": sn}
    if m.kind == "pc":
        p_terms, c_terms = _PC_TERMS[m.name]
        evals = 2
        flops = evals * fz + 2 * n * (p_terms + c_terms) + fn
        return {"evaluations": evals, "flops": flops, "special": evals * sz + sn}
    evals = len(m.b)
    nnz = int(np.count_nonzero(m.a)) + int(np.count_nonzero(m.b))
    flops = evals * fz + 2 * n * nnz + fn
    return {"evaluations": evals, "flops": flops, "special": evals * sz + sn}


def time_per_update(representation: str, method: str, n_updates: int = 20000,
                    repeat: int = 3, h: float = 0.01) -> float:
    """Measured time per update [s] of the numba attitude kernel (best of ``repeat``).

    The rate over each update is a constant (one gyro increment per update) taken from
    a slow three-axis rotation; the kernel is compiled before timing.
    """
    rep = representation_id(representation)
    m = get_method(method)
    if m.kind == "coning" and rep != _k.REP_ROTVEC:
        raise ValueError("method 'coning' needs representation 'rotvec'")
    t = h * np.arange(n_updates)
    w = np.stack([0.3 * np.sin(0.7 * t), 0.2 * np.cos(1.1 * t), 0.1 + 0.05 * np.sin(0.4 * t)],
                 axis=-1)
    polys = np.ascontiguousarray(w[:, None, :])          # degree-0 rate polynomial
    dthetas = np.ascontiguousarray(h * w[:, None, :])
    coeffs = coning_coefficients(1) if m.kind == "coning" else np.zeros(0)
    w_ref = np.zeros(3)
    q_out = np.empty((n_updates, 4))
    q0 = np.array([0.9, 0.1, 0.3, 0.3])
    q0 /= np.linalg.norm(q0)

    def run(k):
        y = initial_state(rep, q0)
        hist = np.zeros((4, 9))
        _k.integrate_loop_nb(rep, m.id, y, hist, 0, polys[:k], dthetas[:k], coeffs, w_ref, h, 1,
                             m.c, m.a, m.b, q_out[:k])

    run(2)                                               # compile / warm up
    best = np.inf
    for _ in range(int(repeat)):
        t0 = time.perf_counter()
        run(n_updates)
        best = min(best, time.perf_counter() - t0)
    return best / n_updates


def methods_cost(steps: Iterable[float] = (0.002, 0.005, 0.01, 0.02, 0.05),
                 representations: Sequence[str] = REPRESENTATION_NAMES,
                 methods: Sequence[str] = METHOD_NAMES, motion: str = "oscillation",
                 duration: float = 10.0, kind: str = "analytic", time_updates: int = 20000,
                 repeat: int = 3) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Error versus step for every equation and method, and the cost per update.

    Parameters
    ----------
    steps
        Update intervals h [s].
    representations, methods
        Equations and methods (``coning`` with ``rotvec`` only).
    motion, duration, kind
        As in :func:`~strapdown.analysis.integration_errors.integration_errors`
        (``kind='analytic'``: exact rate, so the error is the method's own).
    time_updates, repeat
        Updates per timing run and runs (best taken); 0 skips the timing.

    Returns
    -------
    errors, cost
        ``errors``: the table of :func:`integration_errors`. ``cost``: one row per
        ``representation, method`` with ``evaluations, flops, special,
        time_per_update_ns``.
    """
    errors = integration_errors(steps, representations, methods, motion=motion,
                                duration=duration, kind=kind)
    rows = []
    for rep, meth in errors[["representation", "method"]].drop_duplicates().itertuples(
            index=False):
        c = flop_count(rep, meth)
        c["time_per_update_ns"] = (time_per_update(rep, meth, time_updates, repeat) * 1e9
                                   if time_updates > 0 else np.nan)
        rows.append({"representation": rep, "method": meth, "order": get_method(meth).order,
                     **c})
    return errors, pd.DataFrame(rows)


def plot_methods_cost(errors: pd.DataFrame, cost: pd.DataFrame,
                      ref_step: float | None = None) -> Figure:
    """Trade-off figure: error vs step (left); error at ``ref_step`` vs measured time and
    vs flop count per update (middle, right) — the lower-left points are the best buys."""
    fig = Figure(figsize=(16.0, 5.2))
    ax1, ax2, ax3 = fig.subplots(1, 3)
    styles = {"euler": ":", "dcm": "-.", "quaternion": "-", "rotvec": "--"}
    meths = list(dict.fromkeys(errors["method"]))
    from matplotlib import colormaps
    from matplotlib.ticker import NullFormatter
    tab = colormaps["tab20"]
    cmap = {m: tab(i % 20) for i, m in enumerate(meths)}       # 11 methods: 10 colours is too few
    floor = 1e-12
    for (rep, meth), g in errors.groupby(["representation", "method"], sort=False):
        g = g.sort_values("step")
        ax1.loglog(g["step"], np.maximum(g["error_arcsec"].abs(), floor), styles.get(rep, "-"),
                   color=cmap[meth], marker=".", lw=1, label=f"{rep}/{meth}")
    ax1.set_xlabel("step h [s]")
    ax1.set_ylabel("attitude error [arcsec]")
    ax1.set_title("error vs step (line style: equation, colour: method)")
    ax1.grid(True, which="both", alpha=0.3)
    ax1.legend(fontsize=5, ncol=2)
    st = np.array(sorted(errors["step"].unique()))
    if ref_step is None:
        ref_step = float(st[len(st) // 2])
    ref_step = float(st[np.argmin(np.abs(np.log(st / ref_step)))])
    sel = errors[errors["step"] == ref_step].merge(cost, on=["representation", "method"])
    markers = {"euler": "v", "dcm": "s", "quaternion": "o", "rotvec": "D"}
    for ax, col, lab in ((ax2, "time_per_update_ns", "measured time per update [ns]"),
                         (ax3, "flops", "flops per update (counted)")):
        for r in sel.itertuples(index=False):
            x = getattr(r, col)
            if not np.isfinite(x):
                continue
            ax.loglog(x, max(abs(r.error_arcsec), floor), markers.get(r.representation, "o"),
                      color=cmap[r.method])
            ax.annotate(f"{r.representation[:4]}/{r.method}", (x, max(abs(r.error_arcsec), floor)),
                        fontsize=5)
        ax.set_xlabel(lab)
        ax.set_ylabel(f"attitude error at h = {ref_step:g} s [arcsec]")
        ax.grid(True, which="both", alpha=0.3)
    for ax in (ax1, ax2, ax3):
        ax.xaxis.set_minor_formatter(NullFormatter())   # the minor log labels overlap
    ax2.set_title("accuracy vs measured cost")
    ax3.set_title("accuracy vs operation count")
    fig.tight_layout()
    return fig
