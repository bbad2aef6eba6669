"""Tests for the filters of strapdown.estimation (filters, adaptive_filters, set_membership)
against independent truth (χ² statistics, batch LS, geometry)."""

import warnings

import numpy as np
import pytest
from scipy.stats import chi2

from strapdown.estimation import (
    AdaptiveKalmanFilter,
    FilterDivergenceError,
    JazwinskiFilter,
    KalmanFilter,
    SequentialKalmanFilter,
    SetMembershipFilter,
    manoeuvre_detector,
    rts_smoother,
)

DT = 1.0
PHI_CV = np.array([[1.0, DT], [0.0, 1.0]])
G_CV = np.array([[0.5 * DT * DT], [DT]])


def _cv_Q(q):
    return q * (G_CV @ G_CV.T)


# --------------------------------------------------------------------------- KF consistency
def _run_cv_mc(q_filter, q_true=0.1, r=1.0, runs=200, T=30, seed=0):
    rng = np.random.default_rng(seed)
    H = np.array([[1.0, 0.0]])
    R = np.array([[r]])
    P0 = np.diag([4.0, 1.0])
    nees = np.zeros((runs, T))
    nis = np.zeros((runs, T))
    for i in range(runs):
        x = rng.multivariate_normal([0.0, 5.0], P0)
        kf = KalmanFilter([0.0, 5.0], P0)
        for k in range(T):
            x = PHI_CV @ x + G_CV[:, 0] * rng.normal(0.0, np.sqrt(q_true))
            z = H @ x + rng.normal(0.0, np.sqrt(r), 1)
            kf.predict(PHI_CV, _cv_Q(q_filter))
            rec = kf.update(z, H, R)
            e = x - kf.x
            nees[i, k] = e @ np.linalg.solve(kf.P, e)
            nis[i, k] = rec.nis
    return nees, nis


def test_kf_nees_nis_inside_chi2_bounds():
    runs, T = 200, 30
    nees, nis = _run_cv_mc(q_filter=0.1, runs=runs, T=T)
    lo_x, hi_x = chi2.ppf([0.005, 0.995], runs * 2) / runs
    lo_z, hi_z = chi2.ppf([0.005, 0.995], runs * 1) / runs
    anees = nees.mean(axis=0)
    anis = nis.mean(axis=0)
    frac_x = np.mean((anees > lo_x) & (anees < hi_x))
    frac_z = np.mean((anis > lo_z) & (anis < hi_z))
    # 99 % two-sided bounds per epoch: expect ~99 % inside, require >= 90 %
    assert frac_x >= 0.9, (frac_x, anees)
    assert frac_z >= 0.9, (frac_z, anis)
    assert 1.85 < nees.mean() < 2.15
    assert 0.92 < nis.mean() < 1.08


def test_kf_nees_detects_wrong_q():
    """The same statistic flags a filter whose Q is 100x too small (the test can fail)."""
    runs = 200
    nees, _ = _run_cv_mc(q_filter=0.001, runs=runs, T=30)
    hi_x = chi2.ppf(0.995, runs * 2) / runs
    assert np.mean(nees.mean(axis=0)[10:] > hi_x) > 0.9


# --------------------------------------------------------------------------- sequential == vector
@pytest.mark.parametrize("full_R", [False, True])
def test_sequential_equals_vector(full_R):
    rng = np.random.default_rng(42 + full_R)
    for trial in range(10):
        n, m = 5, 3
        A = rng.normal(size=(n, n))
        P0 = A @ A.T + n * np.eye(n)
        x0 = rng.normal(size=n)
        kf = KalmanFilter(x0, P0)
        sq = SequentialKalmanFilter(x0, P0)
        for _ in range(6):
            Phi = np.eye(n) + 0.1 * rng.normal(size=(n, n))
            B = rng.normal(size=(n, n))
            Q = 0.01 * B @ B.T
            H = rng.normal(size=(m, n))
            if full_R:
                C = rng.normal(size=(m, m))
                R = C @ C.T + 0.1 * np.eye(m)
            else:
                R = np.diag(rng.uniform(0.1, 2.0, m))
            z = rng.normal(size=m) * 3
            kf.predict(Phi, Q)
            sq.predict(Phi, Q)
            r1 = kf.update(z, H, R)
            r2 = sq.update(z, H, R)
            assert r1.accepted and r2.accepted
            assert np.isclose(r1.nis, r2.nis, rtol=1e-12)
            assert np.linalg.norm(sq.x - kf.x) <= 1e-9 * np.linalg.norm(kf.x)
            assert np.linalg.norm(sq.P - kf.P) <= 1e-9 * np.linalg.norm(kf.P)


# --------------------------------------------------------------------------- Joseph form / health
def test_joseph_keeps_P_symmetric_psd_under_large_gains():
    rng = np.random.default_rng(7)
    n = 4
    x_true = rng.normal(size=n)
    for cls in (KalmanFilter, SequentialKalmanFilter):
        f = cls(np.zeros(n), 1e6 * np.eye(n))
        Phi = np.eye(n) + 0.01 * np.triu(np.ones((n, n)), 1)
        for k in range(50):
            f.predict(Phi, 1e-12 * np.eye(n))
            x_true = Phi @ x_true
            H = rng.normal(size=(2, n))
            R = 1e-6 * np.eye(2)
            f.update(H @ x_true, H, R)
            assert np.array_equal(f.P, f.P.T)
            w = np.linalg.eigvalsh(f.P)
            assert w.min() >= -1e-12 * max(w.max(), 1e-300)
        assert f.n_repairs == 0
        assert np.allclose(f.x, x_true, atol=1e-3)


def test_covariance_repair_reported_and_nan_raises():
    kf = KalmanFilter(np.zeros(2), np.eye(2))
    with pytest.warns(RuntimeWarning, match="positive definiteness"):
        kf.predict(np.eye(2), np.array([[0.0, 0.0], [0.0, -2.0]]))
    assert kf.n_repairs == 1
    assert np.linalg.eigvalsh(kf.P).min() > 0
    with pytest.raises(FilterDivergenceError):
        kf.predict(np.eye(2), np.array([[np.nan, 0.0], [0.0, 1.0]]))


# --------------------------------------------------------------------------- gating
def test_gating_rejects_injected_outliers_and_reports():
    rng = np.random.default_rng(11)
    H = np.array([[1.0, 0.0]])
    R = np.array([[1.0]])
    q = 0.01
    kf = KalmanFilter([0.0, 1.0], np.diag([1.0, 0.1]), gate_probability=0.9999)
    x = np.array([0.0, 1.0])
    outliers = {40, 77, 78, 150}
    rejected = []
    for k in range(200):
        x = PHI_CV @ x + G_CV[:, 0] * rng.normal(0, np.sqrt(q))
        z = H @ x + rng.normal(0, 1.0, 1)
        if k in outliers:
            z = z + 30.0
        kf.predict(PHI_CV, _cv_Q(q))
        rec = kf.update(z, H, R)
        assert rec.threshold == pytest.approx(chi2.ppf(0.9999, 1))
        if not rec.accepted:
            assert rec.nis > rec.threshold and rec.gain is None
            rejected.append(k)
    assert outliers <= set(rejected)
    assert len(rejected) <= len(outliers) + 1
    assert kf.n_rejected == len(rejected)
    assert abs(kf.x[0] - x[0]) < 5.0


def test_sequential_component_gating():
    rng = np.random.default_rng(5)
    n = 3
    sq = SequentialKalmanFilter(np.zeros(n), np.eye(n), gate_probability=0.999)
    H = np.eye(n)
    R = 0.01 * np.eye(n)
    z = rng.normal(0, 0.1, n)
    z[1] += 50.0
    rec = sq.update(z, H, R)
    assert not rec.accepted
    assert list(rec.component_accepted) == [True, False, True]
    assert rec.component_nis[1] > chi2.ppf(0.999, 1)
    assert sq.n_rejected == 1
    assert abs(sq.x[1]) < 1e-12 and abs(sq.x[0]) > 0


# --------------------------------------------------------------------------- adaptive filters
def _manoeuvre_mc(make, runs=20, T=200, seed=3, q_true=1.0, use_flag=False):
    """CV model, GNSS-like position+velocity fixes; truth manoeuvres with random
    acceleration of intensity q_true plus two deterministic manoeuvres; the
    filters are given Q = q_true/100."""
    rng = np.random.default_rng(seed)
    H = np.eye(2)
    R = np.diag([0.25, 0.0625])
    q_f = q_true / 100.0
    inside = []
    nees = []
    for _ in range(runs):
        x = np.zeros(2)
        f = make()
        acc = rng.normal(0, np.sqrt(q_true), T)
        acc[60:80] += 3.0
        acc[130:140] -= 5.0
        flags = manoeuvre_detector(np.abs(acc) + rng.normal(0, 0.2, T), threshold=2.5, hold=2)
        for k in range(T):
            x = PHI_CV @ x + G_CV[:, 0] * acc[k]
            z = H @ x + rng.normal(0, np.sqrt(np.diag(R)))
            if isinstance(f, JazwinskiFilter):
                f.predict(PHI_CV, [[q_f]], G_CV)
                f.update(z, H, R, manoeuvre=bool(flags[k]) if use_flag else False)
            else:
                f.predict(PHI_CV, _cv_Q(q_f))
                f.update(z, H, R)
            if k >= 20:
                e = x - f.x
                inside.extend(np.abs(e) <= 3.0 * np.sqrt(np.diag(f.P)))
                nees.append(e @ np.linalg.solve(f.P, e))
    return float(np.mean(inside)), float(np.mean(nees))


def test_adaptive_and_jazwinski_stay_consistent_plain_kf_diverges():
    x0, P0 = np.zeros(2), np.diag([0.25, 1.0])
    kf_in, kf_nees = _manoeuvre_mc(lambda: KalmanFilter(x0, P0))
    aq_in, aq_nees = _manoeuvre_mc(lambda: AdaptiveKalmanFilter(x0, P0, window=10, mode="q"))
    as_in, as_nees = _manoeuvre_mc(lambda: AdaptiveKalmanFilter(x0, P0, window=10, mode="scale"))
    jz_in, jz_nees = _manoeuvre_mc(lambda: JazwinskiFilter(x0, P0, window_max=50, window_min=5),
                                   use_flag=True)
    print(f"3-sigma fraction / mean NEES: KF {kf_in:.3f}/{kf_nees:.1f}  AKF-q {aq_in:.3f}/{aq_nees:.2f}"
          f"  AKF-scale {as_in:.3f}/{as_nees:.2f}  Jazwinski {jz_in:.3f}/{jz_nees:.2f}")
    # plain KF with the same 100x too small Q: errors leave 3 sigma
    assert kf_in < 0.7 and kf_nees > 20.0
    for frac, mean_nees in ((aq_in, aq_nees), (as_in, as_nees), (jz_in, jz_nees)):
        assert frac >= 0.95
        assert mean_nees < 5.0


def test_manoeuvre_detector_and_jazwinski_window():
    a = np.array([0.1, 0.2, 3.0, 0.1, 0.1, 0.1, 0.1])
    assert list(manoeuvre_detector(a, 1.0)) == [False, False, True, False, False, False, False]
    assert list(manoeuvre_detector(a, 1.0, hold=2)) == [False, False, True, True, True, False, False]
    assert manoeuvre_detector(2.0, 1.0) is True
    jz = JazwinskiFilter(np.zeros(2), np.eye(2), window_max=10, window_min=3)
    H, R = np.eye(2), 0.1 * np.eye(2)
    for k in range(4):
        jz.predict(PHI_CV, [[0.01]], G_CV)
        rec = jz.update(np.zeros(2), H, R, manoeuvre=(k == 0))
        assert rec.info["window"] == [3, 4, 5, 6][k]
    # large innovations without manoeuvre flag -> q_hat > 0 via eq. 3.34-3.37
    jz2 = JazwinskiFilter(np.zeros(2), 0.01 * np.eye(2), window_max=5)
    for k in range(5):
        jz2.predict(PHI_CV, [[1e-6]], G_CV)
        jz2.update(np.array([3.0, 3.0]) * (-1) ** k, H, R)
    assert jz2.q_hat > 1.0


def test_jazwinski_gate_excludes_outlier_from_q_and_update():
    jz = JazwinskiFilter(np.zeros(2), 0.01 * np.eye(2), gate_probability=0.999, window_max=5)
    H, R = np.eye(2), 0.01 * np.eye(2)
    for _ in range(5):
        jz.predict(PHI_CV, [[1e-4]], G_CV)
        jz.update(np.zeros(2), H, R)
    q_before = jz.q_hat
    jz.predict(PHI_CV, [[1e-4]], G_CV)
    x_pred = jz.x.copy()
    rec = jz.update(np.array([100.0, 0.0]), H, R)
    assert not rec.accepted and jz.n_rejected == 1
    assert jz.q_hat == q_before
    assert np.array_equal(jz.x, x_pred)
    # under a manoeuvre flag the gate is suspended: same measurement is used
    rec2 = jz.update(np.array([100.0, 0.0]), H, R, manoeuvre=True)
    assert rec2.accepted and jz.q_hat > q_before


# --------------------------------------------------------------------------- set membership
def _in_ellipsoid(rng, shape, boundary=False):
    n = shape.shape[0]
    u = rng.normal(size=n)
    u /= np.linalg.norm(u)
    rad = 1.0 if boundary else rng.uniform() ** (1.0 / n)
    return np.linalg.cholesky(shape) @ (u * rad)


@pytest.mark.parametrize("kind", ["ellipsoid", "box"])
@pytest.mark.parametrize("criterion", ["trace", "det"])
def test_set_membership_contains_truth(kind, criterion):
    rng = np.random.default_rng(21)
    n = 3
    Phi = np.array([[1.0, 0.1, 0.0], [0.0, 1.0, 0.1], [0.0, -0.05, 0.98]])
    Qs = np.diag([1e-3, 1e-3, 4e-3])
    H = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    Rs = np.array([[0.04, 0.01], [0.01, 0.09]])
    half = np.array([0.2, 0.3])
    worst = 0.0
    for run in range(25):
        P0 = np.diag([1.0, 1.0, 1.0])
        x = _in_ellipsoid(rng, P0)
        f = SetMembershipFilter(np.zeros(n), P0, criterion=criterion)
        for k in range(40):
            x = Phi @ x + _in_ellipsoid(rng, Qs, boundary=(k % 2 == 0))
            f.predict(Phi, Qs)
            assert f.contains(x)
            if kind == "ellipsoid":
                v = _in_ellipsoid(rng, Rs, boundary=(k % 3 == 0))
                rec = f.update(H @ x + v, H, Rs, kind="ellipsoid")
            else:
                v = rng.uniform(-half, half)
                if k % 3 == 0:
                    v = half * np.sign(rng.normal(size=2))
                rec = f.update(H @ x + v, H, half, kind="box")
            assert rec.accepted
            worst = max(worst, f.mahalanobis2(x))
            assert f.contains(x), (run, k, f.mahalanobis2(x))
        # the bound is informative: the measured states are far tighter than the prior
        assert np.trace(f.P[:2, :2]) < 0.5 * np.trace(P0[:2, :2])
        if criterion == "trace":  # min-det may elongate the unmeasured axis
            assert np.trace(f.P) < np.trace(P0)
    assert worst <= 1.0 + 1e-9


def test_set_membership_inconsistent_measurement_reported():
    f = SetMembershipFilter(np.zeros(2), np.eye(2))
    rec = f.update(np.array([10.0]), np.array([[1.0, 0.0]]), np.array([[0.01]]))
    assert not rec.accepted and f.n_rejected == 1
    assert np.array_equal(f.x, np.zeros(2))


# --------------------------------------------------------------------------- RTS smoother
def test_rts_equals_batch_map_and_reduces_covariance():
    rng = np.random.default_rng(99)
    n, N = 2, 8
    Phi = np.array([[1.0, 0.5], [-0.1, 0.9]])
    Q = np.array([[0.05, 0.01], [0.01, 0.02]])
    H = np.array([[1.0, 0.3]])
    R = np.array([[0.2]])
    m0 = np.array([1.0, -1.0])
    P0 = np.diag([2.0, 1.0])
    x = rng.multivariate_normal(m0, P0)
    zs = []
    for k in range(N):
        if k > 0:
            x = Phi @ x + rng.multivariate_normal(np.zeros(n), Q)
        zs.append(H @ x + rng.normal(0, np.sqrt(R[0, 0]), 1))
    kf = KalmanFilter(m0, P0, keep_history=True)
    Ps_f = []
    for k in range(N):
        if k > 0:
            kf.predict(Phi, Q)
        kf.update(zs[k], H, R)
        Ps_f.append(kf.P.copy())
    xs_s, Ps_s = kf.smooth()

    # batch MAP: minimise |x0-m0|²_{P0^-1} + Σ|x_{k+1}-Φx_k|²_{Q^-1} + Σ|z_k-Hx_k|²_{R^-1}
    Qi, Ri, P0i = np.linalg.inv(Q), np.linalg.inv(R), np.linalg.inv(P0)
    A = np.zeros((N * n, N * n))
    b = np.zeros(N * n)
    sl = lambda k: slice(k * n, (k + 1) * n)  # noqa: E731
    A[sl(0), sl(0)] += P0i
    b[sl(0)] += P0i @ m0
    for k in range(N):
        A[sl(k), sl(k)] += H.T @ Ri @ H
        b[sl(k)] += H.T @ Ri @ zs[k]
    for k in range(N - 1):
        A[sl(k), sl(k)] += Phi.T @ Qi @ Phi
        A[sl(k + 1), sl(k + 1)] += Qi
        A[sl(k), sl(k + 1)] -= Phi.T @ Qi
        A[sl(k + 1), sl(k)] -= Qi @ Phi
    X = np.linalg.solve(A, b).reshape(N, n)
    Cov = np.linalg.inv(A)
    assert np.allclose(xs_s, X, rtol=1e-9, atol=1e-10)
    for k in range(N):
        assert np.allclose(Ps_s[k], Cov[sl(k), sl(k)], rtol=1e-8, atol=1e-11)
        assert np.trace(Ps_s[k]) <= np.trace(Ps_f[k]) + 1e-12
    assert np.trace(Ps_s[0]) < 0.9 * np.trace(Ps_f[0])
    assert np.allclose(xs_s[-1], kf.x) and np.allclose(Ps_s[-1], kf.P)


def test_rts_function_direct_and_history_only_when_requested():
    kf = KalmanFilter(np.zeros(2), np.eye(2))
    assert kf.history is None
    for _ in range(100):
        kf.predict(PHI_CV, _cv_Q(0.1))
        kf.update([0.0], np.array([[1.0, 0.0]]), [[1.0]])
    assert kf.history is None
    with pytest.raises(RuntimeError):
        kf.smooth()
    # single-epoch smoother = filter; shape validation
    xs, Ps, Cs = rts_smoother(np.zeros((1, 2)), np.eye(2)[None], np.zeros((1, 2)), np.eye(2)[None],
                              np.zeros((0, 2, 2)))
    assert xs.shape == (1, 2) and Cs.shape == (0, 2, 2)
    with pytest.raises(ValueError):
        rts_smoother(np.zeros((3, 2)), np.zeros((3, 2, 2)), np.zeros((3, 2)), np.zeros((3, 2, 2)),
                     np.zeros((1, 2, 2)))


def test_no_warnings_in_normal_operation():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        _run_cv_mc(q_filter=0.1, runs=5, T=20)


def test_jazwinski_significance_ignores_scatter_keeps_real_excess():
    """Random walk x' = w (q = 1e-2 per step) seen with R = 1, window 50. With the correct
    Q the plain ML q̂ (thesis) is positive on ~44 % of the epochs from innovation scatter
    alone (mean 8 q: it would inflate a correct filter), with significance 2 on ~4 % (mean
    0.4 q); with Q 100x too small, significance 2 finds the missing q (mean 2.5 q)."""
    rng = np.random.default_rng(5)
    N, q, r = 4000, 1e-2, 1.0
    x = np.cumsum(np.sqrt(q) * rng.standard_normal(N))
    z = x + np.sqrt(r) * rng.standard_normal(N)

    def run(q_model, k):
        f = JazwinskiFilter([0.0], [[1.0]], window_max=50, significance=k)
        qs = []
        for zk in z:
            f.predict([[1.0]], [[q_model]])
            f.update([zk], [[1.0]], [[r]])
            qs.append(f.q_hat)
        return np.array(qs[200:])

    plain, sig = run(q, 0.0), run(q, 2.0)
    assert np.mean(plain > 0) > 0.3 and plain.mean() > 3 * q
    assert np.mean(sig > 0) < 0.1 and sig.mean() < 0.5 * q
    missing = run(q / 100, 2.0)
    assert q < missing.mean() < 4.0 * q, missing.mean()
    with pytest.raises(ValueError):
        JazwinskiFilter([0.0], [[1.0]], significance=-1.0)


def test_chi2_ppf_equals_scipy_stats():
    """The χ² quantile without scipy.stats gives scipy.stats' values (scalars and arrays)."""
    from scipy.stats import chi2

    from strapdown.estimation.filters import chi2_ppf
    p = np.array([1e-6, 0.005, 0.5, 0.9973, 0.9999, 1 - 1e-12])
    for dof in (1, 2, 3, 6, 21, 300):
        np.testing.assert_array_equal(chi2_ppf(p, dof), chi2.ppf(p, dof))
    dofs = np.array([3, 6, 9])
    np.testing.assert_array_equal(chi2_ppf(0.995, dofs), chi2.ppf(0.995, dofs))
