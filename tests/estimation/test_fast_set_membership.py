"""FastSetMembership (numba) against the reference SetMembershipFilter and scipy's bounded minimiser.

Tolerances: the compiled filter evaluates the same equations with other
rounding than BLAS/LAPACK, so ``λ`` differs at ~1e-12 per update (the
parabolic steps of Brent's method amplify rounding of ``f``); the reference
filter differs from *itself* by the same amount when ``P0`` is perturbed by
1e-15 (checked below).  Elements of ``P`` that pass through zero are compared
relative to ``sqrt(P_ii P_jj)``, those of ``x`` relative to ``sqrt(P_ii)``.
The recorded ``S = H W Hᵀ + R/λ`` and ``δ`` inherit the noise of ``λ``
*relative to* ``λ`` (up to ~1e-8 for ``λ`` near 1e-3), so they are compared
to ``RTOL_S``; ``x`` and ``P`` are insensitive to it (the optimum is flat).
"""
from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from strapdown.estimation._smf_kernels import (
    _smf_fuse_nb,
    bounded_minimize,
    smf_workspace_views,
)
from strapdown.estimation.fast_set_membership import FastSetMembership
from strapdown.estimation.filters import FilterDivergenceError
from strapdown.estimation.set_membership import SetMembershipFilter

RTOL = 1e-9
RTOL_S = 1e-7


# --------------------------------------------------------------------------- helpers
def _in_ellipsoid(rng, P, boundary=False):
    """A point of ``E(0, P)`` (on its boundary if asked); ``P`` may be singular."""
    n = P.shape[0]
    u = rng.normal(size=n)
    u /= np.linalg.norm(u)
    r = 1.0 if boundary else rng.uniform() ** (1.0 / n)
    e, V = np.linalg.eigh(0.5 * (P + P.T))
    return r * (V @ (np.sqrt(np.clip(e, 0.0, None)) * u))


def _model(n, rng, dt=1.0):
    """INS-like error model: position, velocity, attitude, gyro/accel bias (+ scale factors)."""
    sig = np.r_[[10.0] * 3, [0.5] * 3, [2e-3] * 3, [1e-4] * 3, [2e-2] * 3, [3e-4] * (n - 15)]
    F = np.zeros((n, n))
    F[0:3, 3:6] = np.eye(3)
    F[3:6, 6:9] = np.array([[0.0, -9.8, 0.2], [9.8, 0.0, -0.3], [-0.2, 0.3, 0.0]])
    F[3:6, 12:15] = np.eye(3)
    F[6:9, 9:12] = -np.eye(3)
    if n > 15:
        F[6:9, 15:18] = np.diag(rng.normal(size=3) * 1e-2)
        F[3:6, 18:21] = np.diag(rng.normal(size=3) * 9.8)
    Phi = np.eye(n) + F * dt + (F @ F) * dt ** 2 / 2
    Q = np.diag(np.r_[[0.0] * 3, [1e-3] * 3, [1e-8] * 3, [1e-12] * 3, [1e-7] * 3,
                      [1e-12] * (n - 15)] * dt)
    return sig, Phi, Q


def _scenario(n, N, seed, c=14.0, bad_every=37):
    """Reproducible epochs ``(Phi_k, Q, z, H, R, x_true)``; true state inside all bounds.

    Position (3 rows) and velocity (3 rows) measurements alternate; every
    ``bad_every``-th epoch (from 20) the measurement is shifted by 1000 half-axes
    (inconsistent: must be rejected).  ``c`` scales the shape matrices (the
    pipeline's ``smf_scale``).
    """
    rng = np.random.default_rng(seed)
    sig, Phi, Q = _model(n, rng)
    P0 = np.diag(sig ** 2) * c
    x = _in_ellipsoid(rng, P0)
    epochs = []
    for k in range(N):
        Phik = Phi + rng.normal(size=(n, n)) * 1e-6
        x = Phik @ x + _in_ellipsoid(rng, Q * c, boundary=(k % 3 == 0))
        H = np.zeros((3, n))
        if k % 2 == 0:
            H[:, 0:3] = np.eye(3)
            R = np.diag([4.0, 4.0, 9.0]) * c
        else:
            H[:, 3:6] = np.eye(3)
            R = np.diag([0.01, 0.01, 0.04]) * c
        z = H @ x + _in_ellipsoid(rng, R, boundary=(k % 5 == 0))
        bad = bad_every > 0 and k % bad_every == 20
        if bad:
            z = z + 1000.0 * np.sqrt(np.diag(R))
        epochs.append((Phik, Q * c, z, H, R, x.copy(), bad))
    return sig, P0, epochs


def _assert_state_close(ref, fast, rtol=RTOL, what=""):
    """Diagonal of P to ``rtol``; every P_ij to ``rtol sqrt(P_ii P_jj)``; x_i to ``rtol sqrt(P_ii)``."""
    d = np.sqrt(np.diag(ref.P))
    np.testing.assert_allclose(np.diag(fast.P), np.diag(ref.P), rtol=rtol, atol=0, err_msg=what)
    scaled = np.abs(fast.P - ref.P) / np.outer(d, d)
    assert scaled.max() <= rtol, (what, scaled.max())
    dx = np.abs(fast.x - ref.x) / d
    assert dx.max() <= rtol, (what, dx.max())


def _trace(f):
    pts = []

    def g(t):
        pts.append(float(t))
        return f(float(t))
    return g, pts


# --------------------------------------------------------------------------- minimiser
_FUNCS = [
    lambda t: (t - 0.3) ** 2,
    lambda t: math.cos(3 * t) + t,
    lambda t: abs(t - 0.5),
    lambda t: -t,
    lambda t: t,
    lambda t: (t - 0.7) ** 4 + 0.1 * math.sin(40 * t),
    lambda t: 1.0 / (t + 0.01) + 5 * t * t,
    lambda t: 0.0,
    lambda t: -math.inf if t > 0.6 else t,          # an empty-intersection region
    lambda t: math.exp(t) - 2.5 * t,
]
_BOUNDS = [(0.0, 1.0), (0.02, 0.1), (1e-6, 0.06), (0.94, 1 - 1e-6), (-3.0, 5.0), (0.3, 0.30001)]


@pytest.mark.parametrize("k", range(len(_FUNCS)))
def test_bounded_minimize_equals_scipy(k):
    f = _FUNCS[k]
    for lo, hi in _BOUNDS:
        for maxiter in (500, 3, 8):
            g, p_ref = _trace(f)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)
                ref = minimize_scalar(g, bounds=(lo, hi), method="bounded",
                                      options={"xatol": 1e-6, "maxiter": maxiter})
            h, p_nb = _trace(f)
            x, fx, nfev, conv = bounded_minimize(h, lo, hi, xatol=1e-6, maxiter=maxiter)
            assert p_nb == p_ref, (k, lo, hi, maxiter)      # the same evaluation points
            assert x == pytest.approx(float(ref.x), rel=1e-12, abs=1e-300)
            assert fx == float(ref.fun) or (math.isinf(fx) and fx == ref.fun)
            assert nfev == ref.nfev and conv == (ref.status == 0)


def test_bounded_minimize_rejects_bad_bounds():
    with pytest.raises(ValueError):
        bounded_minimize(lambda t: t, 1.0, 0.0)


def _smf_objective(x, P, z, H, R, scale, crit=0):
    """The compiled SMF objective f(λ) for a prior ``(x, P)`` (a workspace filled by one kernel update)."""
    n, m = P.shape[0], z.size
    f = FastSetMembership(x, P, criterion=("trace", "det")[crit], scale=scale)
    w = f._w
    nu, _, _, _, _ = f.update(z, H, R)
    v = smf_workspace_views(f._workspace(m), n, m)
    z3 = [np.zeros((m, m)) for _ in range(4)]
    work = (np.zeros((m, n)), np.zeros(m), np.zeros((n, n)), np.zeros((n, n)))
    Pc = np.ascontiguousarray(0.5 * (P + P.T))

    def obj(lam):
        ok, _, val = _smf_fuse_nb(lam, Pc, v["HP"], v["HPHt"], R, nu, w, crit, False, v["pre"],
                                  v["G"], *z3, *work)
        assert ok
        return val
    return obj, f, nu


@pytest.mark.parametrize("crit", [0, 1])
def test_minimiser_on_smf_objective_equals_scipy_and_reference_objective(crit):
    n = 15
    sig, P0, ep = _scenario(n, 12, seed=3, bad_every=0)
    ref = SetMembershipFilter(np.zeros(n), P0, scale=sig, criterion=("trace", "det")[crit])
    for Phik, Q, z, H, R, _, _ in ep:
        ref.predict(Phik, Q)
        obj, _, nu = _smf_objective(ref.x, ref.P, z, H, R, sig, crit)
        # the compiled objective is the reference's f(λ) (to rounding)
        for lam in (0.02, 0.1, 0.37, 0.8, 0.98):
            Pf, _, _, delta = ref._fuse(nu, H, R, lam)
            fr = -np.inf if delta >= 1 else ref._objective(Pf)
            assert obj(lam) == pytest.approx(fr, rel=1e-11, abs=1e-11)
        for lo, hi in ((0.02, 0.1), (1e-6, 0.06), (0.3, 0.5)):
            g, p_ref = _trace(obj)
            r = minimize_scalar(g, bounds=(lo, hi), method="bounded", options={"xatol": 1e-6})
            h, p_nb = _trace(obj)
            x, fx, nfev, _ = bounded_minimize(h, lo, hi)
            assert p_nb == p_ref and x == float(r.x) and fx == float(r.fun) and nfev == r.nfev
        ref.update(z, H, R)


def test_kernel_lambda_is_the_scipy_search_of_the_reference_logic():
    """The in-kernel grid/bracket/Brent/accept logic reproduces the reference's ``_update_one`` exactly."""
    n = 21
    sig, P0, ep = _scenario(n, 40, seed=8)
    f = FastSetMembership(np.zeros(n), P0, scale=sig)
    grid = np.linspace(0.02, 0.98, 25)
    n_checked = 0
    for Phik, Q, z, H, R, _, bad in ep:
        f.predict(Phik, Q)
        Pprior = f.P.copy()
        obj, g, _nu = _smf_objective(f.x.copy(), Pprior, z, H, R, sig)
        vals = np.array([obj(lam) for lam in grid])
        _, _, acc, _, _ = f.update(z, H, R)
        if np.any(np.isneginf(vals)):
            assert not acc and bad
            continue
        i = int(np.argmin(vals))
        lo = grid[i - 1] if i > 0 else 1e-6
        hi = grid[i + 1] if i < grid.size - 1 else 1 - 1e-6
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            res = minimize_scalar(obj, bounds=(lo, hi), method="bounded", options={"xatol": 1e-6})
        lam = float(res.x) if np.isfinite(res.fun) and res.fun <= vals[i] else float(grid[i])
        assert acc
        assert f.last_lambda == lam and g.last_lambda == lam
        n_checked += 1
    assert n_checked >= 30


# --------------------------------------------------------------------------- filter vs reference
def _compare_run(n, N, seed, criterion="trace", rtol=RTOL, resync=False):
    sig, P0, ep = _scenario(n, N, seed)
    ref = SetMembershipFilter(np.zeros(n), P0, criterion=criterion, scale=sig)
    fast = FastSetMembership(np.zeros(n), P0, criterion=criterion, scale=sig)
    counts = {"updated": 0, "kept": 0, "rejected": 0}
    for k, (Phik, Q, z, H, R, x_true, bad) in enumerate(ep):
        ref.predict(Phik, Q)
        fast.predict(Phik, Q)
        _assert_state_close(ref, fast, rtol, f"predict {k}")
        if resync:
            fast.x[:] = ref.x
            fast.P[:] = ref.P
        rec = ref.update(z, H, R)
        nu, S, acc, nis, thr = fast.update(z, H, R, gate=True, aid="gnss_pos")
        assert thr is None
        assert acc == rec.accepted, k
        assert acc == (not bad), k
        d = np.sqrt(np.diag(rec.S))
        assert np.max(np.abs(nu - rec.innovation) / d) <= rtol, k
        # S = H W Hᵀ + R/λ and δ follow the rounding noise of λ relative to λ (small λ:
        # ~1e-8); x and P do not (flat optimum), hence the looser tolerance
        assert np.max(np.abs(S - rec.S) / np.outer(d, d)) <= RTOL_S, k
        if acc:
            assert nis == pytest.approx(rec.nis, rel=RTOL_S)
            counts["kept" if rec.info["lam"] == 0.0 else "updated"] += 1
        else:
            assert nis == np.inf and rec.nis == np.inf
            counts["rejected"] += 1
        _assert_state_close(ref, fast, rtol, f"update {k}")
        if resync:
            fast.x[:] = ref.x
            fast.P[:] = ref.P
    assert (fast.n_updates, fast.n_rejected) == (ref.n_updates, ref.n_rejected)
    return counts


@pytest.mark.parametrize("n,N,seed", [(15, 250, 0), (21, 300, 1)])
def test_matches_reference_over_long_sequence(n, N, seed):
    counts = _compare_run(n, N, seed)
    # every path was exercised: updates, "no improvement keeps the prior", rejections
    assert counts["updated"] > 50 and counts["kept"] > 20 and counts["rejected"] >= 5, counts


def test_matches_reference_det_criterion():
    # min-det lets the unobservable bounds (heading, biases) grow without limit here,
    # and the recursion amplifies rounding: the reference against itself with
    # P0 (1 + 1e-15) drifts to ~1e-6 after 150 epochs, and after ~140 epochs even a
    # single step changes by 1e-6 for a 1e-15 perturbation.  So: a short free run
    # and a longer run re-synchronised every step, before that regime
    _compare_run(15, 60, 5, criterion="det", rtol=1e-8)
    _compare_run(15, 120, 6, criterion="det", rtol=1e-8, resync=True)


def test_reference_self_consistency_bounds_the_attainable_agreement():
    """The reference perturbed by 1e-15 drifts by the same order as FastSetMembership does."""
    n = 15
    sig, P0, ep = _scenario(n, 120, 0)
    E = np.random.default_rng(1).normal(size=(n, n)) * 1e-15
    a = SetMembershipFilter(np.zeros(n), P0, scale=sig)
    b = SetMembershipFilter(np.zeros(n), P0 * (1 + E + E.T), scale=sig)
    c = FastSetMembership(np.zeros(n), P0, scale=sig)
    for Phik, Q, z, H, R, _, _ in ep:
        for f in (a, b, c):
            f.predict(Phik, Q)
            f.update(z, H, R)
    d = np.sqrt(np.diag(a.P))
    self_gap = np.max(np.abs(a.P - b.P) / np.outer(d, d))
    fast_gap = np.max(np.abs(a.P - c.P) / np.outer(d, d))
    assert 0.0 < self_gap < 1e-9 and fast_gap < 1e-9
    assert fast_gap < 100 * self_gap


def test_comparison_is_discriminating():
    """A different weighting (scale=None) is detected by the same tolerance."""
    n = 15
    sig, P0, ep = _scenario(n, 6, 2, bad_every=0)
    ref = SetMembershipFilter(np.zeros(n), P0, scale=sig)
    fast = FastSetMembership(np.zeros(n), P0)
    for Phik, Q, z, H, R, _, _ in ep:
        ref.predict(Phik, Q)
        fast.predict(Phik, Q)
        ref.update(z, H, R)
        fast.update(z, H, R)
    with pytest.raises(AssertionError):
        _assert_state_close(ref, fast)


def test_box_measurements_match_reference():
    n = 15
    sig, P0, ep = _scenario(n, 80, 4, bad_every=0)
    ref = SetMembershipFilter(np.zeros(n), P0, scale=sig)
    fast = FastSetMembership(np.zeros(n), P0, scale=sig)
    rng = np.random.default_rng(0)
    for k, (Phik, Q, _, H, R, x, _) in enumerate(ep):
        ref.predict(Phik, Q)
        fast.predict(Phik, Q)
        half = np.sqrt(np.diag(R))
        v = rng.uniform(-half, half)
        if k % 29 == 10:
            v[1] = 30 * half[1]            # one inconsistent strip
        z = H @ x + v
        rec = ref.update(z, H, half, kind="box")
        nu, S, acc, nis, _ = fast.update(z, H, half, kind="box")
        assert acc == rec.accepted == (k % 29 != 10)
        np.testing.assert_allclose(S, rec.S, rtol=0)
        np.testing.assert_allclose(nu, rec.innovation, rtol=RTOL, atol=RTOL * half.min())
        assert nis == pytest.approx(rec.nis, rel=1e-8) if acc else nis == rec.nis == np.inf
        _assert_state_close(ref, fast, RTOL, f"box {k}")
        assert fast.contains(x)
    assert (fast.n_updates, fast.n_rejected) == (ref.n_updates, ref.n_rejected) and fast.n_rejected > 0


# --------------------------------------------------------------------------- guarantees
@pytest.mark.parametrize("criterion,N", [("trace", 400), ("det", 150)])
def test_true_state_stays_inside(criterion, N):
    """Guaranteed containment: a true state generated inside all bounds is never lost."""
    n = 21
    worst = 0.0
    for seed in range(3):
        sig, P0, ep = _scenario(n, N, 100 + seed)
        f = FastSetMembership(np.zeros(n), P0, criterion=criterion, scale=sig)
        g = FastSetMembership(np.zeros(n), P0, criterion=criterion, scale=sig)  # predict only
        for k, (Phik, Q, z, H, R, x, bad) in enumerate(ep):
            f.predict(Phik, Q)
            g.predict(Phik, Q)
            assert f.contains(x) and g.contains(x), (seed, k, f.mahalanobis2(x))
            x_before, P_before = f.x.copy(), f.P.copy()
            _nu, S, acc, nis, _ = f.update(z, H, R)
            if acc:
                assert 0.0 <= nis < 1.0
            else:
                # inconsistent: reported, nothing changes, S = H P Hᵀ + R
                assert bad and nis == np.inf
                assert np.array_equal(f.x, x_before) and np.array_equal(f.P, P_before)
                np.testing.assert_allclose(S, H @ P_before @ H.T + R, rtol=1e-12)
            if bad and criterion == "trace":
                assert not acc, (seed, k)     # (min-det bounds grow too large to tell)
            worst = max(worst, f.mahalanobis2(x))
            assert f.contains(x), (seed, k, f.mahalanobis2(x))
        if criterion == "trace":
            assert f.n_rejected == sum(e[-1] for e in ep) > 0
        # informative: the position bound is far below the predicted-only one
        assert np.trace(f.P[:3, :3]) < 0.01 * np.trace(g.P[:3, :3])
    assert worst <= 1.0 + 1e-9


# --------------------------------------------------------------------------- interface
def test_interface_and_edge_cases():
    n = 4
    P0 = np.diag([4.0, 1.0, 0.25, 9.0])
    f = FastSetMembership(np.zeros(n), P0, scale=np.sqrt(np.diag(P0)))
    ref = SetMembershipFilter(np.zeros(n), P0, scale=np.sqrt(np.diag(P0)))
    assert f.n == n and f.n_updates == f.n_rejected == f.n_repairs == 0
    assert f.gate_probability is None and f._gate(3) is None and f.inplace is False
    f.after_inplace()
    assert f.x.flags.c_contiguous and f.P.flags.c_contiguous and f.P.dtype == np.float64
    x_id, P_id = id(f.x), id(f.P)
    Phi = np.eye(n) + 0.1 * np.eye(n, k=1)
    # Q = 0: P = Φ P Φᵀ
    f.predict(Phi, np.zeros((n, n)))
    ref.predict(Phi, np.zeros((n, n)))
    np.testing.assert_allclose(f.P, Phi @ P0 @ Phi.T, rtol=1e-15)
    f.predict(Phi, 0.1 * np.eye(n))
    ref.predict(Phi, 0.1 * np.eye(n))
    np.testing.assert_allclose(f.P, ref.P, rtol=1e-14)
    # scalar measurement, R given as a vector of one
    H = np.array([[1.0, 0.0, 0.0, 0.0]])
    nu, S, acc, nis, thr = f.update(np.array([0.5]), H, np.array([0.04]))
    rec = ref.update(np.array([0.5]), H, np.array([[0.04]]))
    assert acc and rec.accepted and nu.shape == (1,) and S.shape == (1, 1) and thr is None
    np.testing.assert_allclose(f.P, ref.P, rtol=1e-9)
    assert id(f.x) == x_id and id(f.P) == P_id            # modified in place
    xi = f.x + 0.3 * np.sqrt(np.diag(f.P))
    assert f.mahalanobis2(xi) == pytest.approx(ref.mahalanobis2(xi), rel=1e-9)
    assert f.contains(f.x) and not f.contains(f.x + 10 * np.sqrt(np.diag(f.P)))
    # inconsistent measurement
    nu, S, acc, nis, _ = f.update(np.array([100.0]), H, np.array([[0.01]]))
    assert not acc and nis == np.inf and f.n_rejected == 1 and f.n_updates == 2
    # divergence checks
    with pytest.raises(FilterDivergenceError):
        f.predict(np.full((n, n), np.nan), np.eye(n))
    g = FastSetMembership(np.zeros(n), P0)
    g.P[0, 1] = np.inf
    with pytest.raises(FilterDivergenceError):
        g._check_cov("test")
    h = FastSetMembership(np.zeros(n), P0)
    h.P[0, 1] = 1.0
    h._check_cov("sym")
    assert h.P[0, 1] == h.P[1, 0] == 0.5
    with pytest.raises(ValueError):
        FastSetMembership(np.zeros(n), P0, criterion="volume")
    with pytest.raises(ValueError):
        FastSetMembership(np.zeros(n), P0, scale=np.ones(n - 1))
    with pytest.raises(ValueError):
        f.update(np.zeros(2), np.zeros((2, n)), np.eye(3))
