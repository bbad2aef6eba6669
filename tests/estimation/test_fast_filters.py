"""The numba-kernel filters of strapdown.estimation.fast_filters against their reference classes.

Each wrapper is driven side by side with the class of :mod:`strapdown.estimation.filters`
(or :mod:`strapdown.estimation.adaptive_filters`)
configured as the INS/GNSS pipeline configures it, on reproducible random INS-like
sequences (15 or 21 states, ``Phi = I + F T + (F T)^2/2``, GNSS position/velocity
rows, a baro row, outliers, gate switched off for some updates, closed-loop feedback
with in-place propagation). State, covariance, decisions, NIS and counters must agree
to 1e-9 relative; deliberately different settings must not.
"""
import warnings

import numpy as np
import pytest

from strapdown.estimation.fast_filters import (FastAdaptive, FastJazwinski, FastKalman,
                                               FastSequential)
from strapdown.estimation.adaptive_filters import AdaptiveKalmanFilter, JazwinskiFilter
from strapdown.estimation.filters import (FilterDivergenceError, KalmanFilter,
                                          SequentialKalmanFilter)

GP = 0.999
RTOL = 1e-9
ATOL_REL = 1e-12     # absolute tolerance relative to sqrt(P_ii P_jj) (x: to sqrt(P_ii))


def psd_sqrt(A):
    """``L L^T = A``, eigen square root with negative eigenvalues clipped (as the pipeline)."""
    w, V = np.linalg.eigh(0.5 * (A + A.T))
    return V * np.sqrt(np.clip(w, 0.0, None))


def exact_sqrt(A):
    """``G G^T = A`` for ``A`` positive definite on its support (rows with a non-zero diagonal).

    The Cholesky factor of the support block: ``G G^T`` reproduces each entry of ``A`` to
    rounding relative to ``sqrt(A_ii A_jj)``, where the eigen square root (:func:`psd_sqrt`)
    is exact only to ``eps |A|`` (a relative 1e-8 on the small-variance states here). The
    Jazwinski filter's result depends on ``G`` only through ``G G^T``, so driving the class
    with this ``G`` tests the equations free of the eigen reconstruction's rounding.
    """
    As = 0.5 * (A + A.T)
    sup = np.flatnonzero(np.diagonal(As) != 0.0)
    G = np.zeros_like(As)
    G[np.ix_(sup, sup)] = np.linalg.cholesky(As[np.ix_(sup, sup)])
    return G


def _skew(v):
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def _rot_z(psi):
    c, s = np.cos(psi), np.sin(psi)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


class Scenario:
    """Reproducible INS-error-like sequence of epochs (predict, then 1-3 updates).

    States: position, velocity, attitude, gyro bias, accel bias (+ gyro and accel scale
    factors for n = 21: random constants, so their rows of ``Q`` are exactly zero).
    """

    def __init__(self, n, seed, epochs=300, full_R=False, q_true=1.0, outliers=0.05,
                 gate_off=0.1, feedback=0.7, manoeuvres=False, indefinite_Q=False):
        rng = np.random.default_rng(seed)
        self.n = n
        sig = np.r_[[5.0] * 3, [0.3] * 3, [1e-2] * 3, [1e-4] * 3, [1e-2] * 3]
        if n == 21:
            sig = np.r_[sig, [1e-3] * 6]
        self.P0 = np.diag(sig ** 2)
        qd = np.r_[[0.0] * 3, [1e-3] * 3, [1e-8] * 3, [1e-12] * 3, [1e-8] * 3]
        if n == 21:
            qd = np.r_[qd, [0.0] * 6]
        lever = np.array([1.0, 0.5, -0.3])
        R_pos = np.diag([1.0, 1.0, 4.0])
        if full_R:
            A = np.tril(rng.normal(size=(3, 3)))
            R_pos = A @ A.T + 0.5 * np.eye(3)
        R_vel = np.diag([0.01, 0.01, 0.02])
        x_true = rng.multivariate_normal(np.zeros(n), self.P0)
        self.epochs = []
        burst = 0
        T = 1.0
        for k in range(epochs):
            psi = 0.01 * k + 0.3 * np.sin(0.05 * k)
            C = _rot_z(psi)
            f_b = np.array([0.3 * rng.normal(), 0.3 * rng.normal(), -9.8])
            w_b = 1e-3 * rng.normal(size=3)
            F = np.zeros((n, n))
            F[0:3, 3:6] = np.eye(3)
            F[3:6, 6:9] = -_skew(C @ f_b)
            F[3:6, 12:15] = C
            F[6:9, 9:12] = -C
            F[3:6, 3:6] = 1e-5 * rng.normal(size=(3, 3))
            F[6:9, 6:9] = _skew(7.3e-5 * np.array([0.7, 0.0, -0.7]))
            F[9:15, 9:15] = -np.eye(6) / 3600.0
            if n == 21:
                F[6:9, 15:18] = -C * w_b
                F[3:6, 18:21] = C * f_b
            FT = F * T
            Phi = np.eye(n) + FT + 0.5 * FT @ FT
            D = np.diag(qd * T)
            Q = 0.5 * (Phi @ D @ Phi.T + D)
            if indefinite_Q:
                Q[3, 4] = Q[4, 3] = 2.0 * np.sqrt(Q[3, 3] * Q[4, 4])     # one negative eigenvalue
            x_true = Phi @ x_true + psd_sqrt(q_true * Q) @ rng.normal(size=n)
            meas = []
            H_pos = np.zeros((3, n))
            H_pos[:, 0:3] = np.eye(3)
            H_pos[:, 6:9] = _skew(C @ lever)
            meas.append(("gnss_pos", H_pos, R_pos))
            if rng.random() < 0.8:
                H_vel = np.zeros((3, n))
                H_vel[:, 3:6] = np.eye(3)
                H_vel[:, 6:9] = 0.05 * rng.normal(size=(3, 3))
                meas.append(("gnss_vel", H_vel, R_vel))
            if rng.random() < 0.2:
                H_b = np.zeros((1, n))
                H_b[0, 2] = 1.0
                meas.append(("baro", H_b, np.array([[2.0]])))
            if manoeuvres:
                if burst == 0 and rng.random() < 0.08:
                    burst = int(rng.integers(2, 8))
                man = burst > 0
                burst = max(burst - 1, 0)
            else:
                man = False
            ups = []
            for aid, H, R in meas:
                m = H.shape[0]
                v = np.linalg.cholesky(R) @ rng.normal(size=m)
                # the gate is off for some updates (as the pipeline's after a reset), never
                # for an outlier (that would lock the filter out for the rest of the run)
                gate = bool(rng.random() >= gate_off)
                if gate and rng.random() < outliers:
                    v[int(rng.integers(m))] += 30.0 * np.sqrt(R[0, 0] + 10.0)
                ups.append(dict(aid=aid, H=H, R=R, v=v, gate=gate, manoeuvre=man))
            self.epochs.append(dict(Phi=Phi, Q=Q, w=x_true.copy(), ups=ups,
                                    feedback=bool(rng.random() < feedback),
                                    inplace=bool(rng.random() < 0.5)))
        # the truth above is the open-loop error; the feedback shifts it by the estimates


def ref_predict(ref, Phi, Q, sqrt=psd_sqrt):
    """The class's prediction as the pipeline calls it (Jazwinski: ``G = sqrt(Q)``, ``Q0 = I``)."""
    if isinstance(ref, JazwinskiFilter):
        ref.predict(Phi, np.eye(Phi.shape[0]), sqrt(Q))
    else:
        ref.predict(Phi, Q)


def _ref_update(ref, kind, z, H, R, up):
    saved = ref.gate_probability
    if not up["gate"]:
        ref.gate_probability = None
    try:
        if kind == "adaptive":
            return ref.update(z, H, R, channel=up["aid"])
        if kind == "jazwinski":
            return ref.update(z, H, R, manoeuvre=up["manoeuvre"])
        return ref.update(z, H, R)
    finally:
        ref.gate_probability = saved


def _violation(a, b, scale):
    """max over elements of |a - b| / (RTOL |b| + ATOL_REL scale) (<= 1: equal)."""
    return float(np.max(np.abs(a - b) / (RTOL * np.abs(b) + ATOL_REL * scale + 1e-300)))


def run_pair(fast, ref, kind, scen, use_inplace=True, sqrt=exact_sqrt):
    """Drive both filters through ``scen``; returns the worst violations and mismatches.

    ``sqrt``: the square root ``G`` of ``Q`` given to ``JazwinskiFilter.predict``.
    """
    res = dict(x=0.0, P=0.0, nis=0.0, nu=0.0, S=0.0, decisions=0, thr=0, n_acc=0, n_rej=0,
               inplace=0, max_q=0.0)
    offset = np.zeros(scen.n)          # closed-loop shift of the truth by the fed-back estimates
    for ep in scen.epochs:
        Phi, Q = ep["Phi"], ep["Q"]
        offset = Phi @ offset
        if use_inplace and fast.inplace and ep["inplace"] and not fast.x.any() and not ref.x.any():
            fast.P[...] = Phi @ fast.P @ Phi.T + Q          # the pipeline's own propagation
            fast.after_inplace()
            res["inplace"] += 1
        else:
            fast.predict(Phi, Q)
        ref_predict(ref, Phi, Q, sqrt)
        truth = ep["w"] - offset
        for up in ep["ups"]:
            H, R = up["H"], up["R"]
            z = H @ truth + up["v"]
            if kind == "jazwinski":
                nu, S, acc, nis, thr = fast.update(z, H, R, gate=up["gate"], aid=up["aid"],
                                                   manoeuvre=up["manoeuvre"])
            else:
                nu, S, acc, nis, thr = fast.update(z, H, R, gate=up["gate"], aid=up["aid"])
            rec = _ref_update(ref, kind, z, H, R, up)
            res["decisions"] += int(acc != rec.accepted)
            res["thr"] += int(thr != rec.threshold)
            res["nis"] = max(res["nis"], abs(nis - rec.nis) / (RTOL * rec.nis + 1e-30))
            sS = np.sqrt(np.diagonal(rec.S))
            res["nu"] = max(res["nu"], _violation(nu, rec.innovation, sS))
            res["S"] = max(res["S"], _violation(S, rec.S, np.outer(sS, sS)))
            res["n_acc"] += int(acc)
        if kind == "adaptive":
            res["max_q"] = max(res["max_q"], float(np.max(fast.q_add)))
        if kind == "jazwinski":
            res["max_q"] = max(res["max_q"], fast.q_hat)
        sd = np.sqrt(np.abs(np.diagonal(ref.P)))
        res["x"] = max(res["x"], _violation(fast.x, ref.x, sd))
        res["P"] = max(res["P"], _violation(fast.P, ref.P, np.outer(sd, sd)))
        if ep["feedback"]:
            offset = offset + ref.x
            ref.x = np.zeros(scen.n)
            fast.x[:] = 0.0
    res["counts"] = ((fast.n_updates, fast.n_rejected, fast.n_repairs)
                     == (ref.n_updates, ref.n_rejected, ref.n_repairs))
    res["n_rej"] = fast.n_rejected
    return res


def assert_same(res):
    assert res["decisions"] == 0 and res["thr"] == 0, res
    assert res["counts"], res
    for key in ("x", "P", "nis", "nu", "S"):
        assert res[key] <= 1.0, (key, res)


def make_pair(kind, scen, gp=GP, **kw):
    x0 = np.zeros(scen.n)
    if kind == "kf":
        return (FastKalman(x0, scen.P0, gate_probability=gp),
                KalmanFilter(x0, scen.P0, gate_probability=gp))
    if kind == "sequential":
        mode = kw.get("gate_mode", "vector")
        return (FastSequential(x0, scen.P0, gate_probability=gp, gate_mode=mode),
                SequentialKalmanFilter(x0, scen.P0, gate_probability=gp,
                                       gate_mode=kw.get("ref_gate_mode", mode)))
    if kind == "adaptive":
        w = kw.get("window", 20)
        return (FastAdaptive(x0, scen.P0, gate_probability=gp, window=w),
                AdaptiveKalmanFilter(x0, scen.P0, gate_probability=gp, mode="q",
                                     window=kw.get("ref_window", w)))
    if kind == "jazwinski":
        s = kw.get("significance", 1.0)
        return (FastJazwinski(x0, scen.P0, gate_probability=gp, significance=s),
                JazwinskiFilter(x0, scen.P0, gate_probability=gp,
                                significance=kw.get("ref_significance", s)))
    raise ValueError(kind)


# --------------------------------------------------------------------------- equality
@pytest.mark.parametrize("n", [15, 21])
def test_kalman_equals_class(n):
    scen = Scenario(n, seed=1 + n)
    res = run_pair(*make_pair("kf", scen), "kf", scen)
    assert_same(res)
    assert res["n_rej"] > 3 and res["inplace"] > 50


@pytest.mark.parametrize("n,full_R", [(15, False), (21, False), (15, True), (21, True)])
def test_sequential_equals_class(n, full_R):
    scen = Scenario(n, seed=10 + n + full_R, full_R=full_R, epochs=150 if full_R else 300)
    res = run_pair(*make_pair("sequential", scen), "sequential", scen)
    assert_same(res)
    assert res["n_rej"] > 3 and res["inplace"] > 30


@pytest.mark.parametrize("full_R", [False, True])
def test_sequential_component_gate_equals_class(full_R):
    scen = Scenario(15, seed=30 + full_R, full_R=full_R, epochs=150)
    fast, ref = make_pair("sequential", scen, gate_mode="component")
    res = run_pair(fast, ref, "sequential", scen)
    assert_same(res)
    assert res["n_rej"] > 3


@pytest.mark.parametrize("n,window", [(15, 20), (21, 20), (15, None), (21, None)])
def test_adaptive_equals_class(n, window):
    # the truth's process noise 30x the filter's: q_add becomes active
    scen = Scenario(n, seed=40 + n + (window is None), q_true=30.0)
    fast, ref = make_pair("adaptive", scen, window=window)
    res = run_pair(fast, ref, "adaptive", scen)
    assert_same(res)
    assert fast.adapting and ref._q_add is not None
    assert res["max_q"] > 0.0 and res["inplace"] > 50
    np.testing.assert_allclose(fast.q_add, ref._q_add, rtol=1e-8,
                               atol=1e-12 * float(np.max(ref._q_add)))


@pytest.mark.parametrize("n,manoeuvres", [(15, False), (21, False), (15, True), (21, True)])
def test_jazwinski_equals_class(n, manoeuvres):
    scen = Scenario(n, seed=50 + n + manoeuvres, q_true=30.0, manoeuvres=manoeuvres)
    fast, ref = make_pair("jazwinski", scen)
    res = run_pair(fast, ref, "jazwinski", scen)
    assert_same(res)
    assert res["max_q"] > 0.0 and res["inplace"] == 0
    assert fast.q_hat == pytest.approx(ref.q_hat, rel=1e-8, abs=1e-12 * res["max_q"])
    assert fast.window == ref.window
    assert fast.n_manoeuvre_epochs == ref._n_manoeuvre_epochs
    if manoeuvres:
        assert fast.n_manoeuvre_epochs > 10


def test_jazwinski_indefinite_Q_clipped_like_class():
    """An indefinite Q takes the eigen path (negative eigenvalue clipped, as the pipeline's
    ``_psd_sqrt``) and agrees with the class driven exactly as the pipeline drives it."""
    scen = Scenario(15, seed=61, epochs=150, q_true=30.0, indefinite_Q=True)
    assert np.linalg.eigvalsh(scen.epochs[0]["Q"]).min() < 0.0
    fast, ref = make_pair("jazwinski", scen)
    res = run_pair(fast, ref, "jazwinski", scen, sqrt=psd_sqrt)
    assert_same(res)
    assert res["max_q"] > 0.0


@pytest.mark.parametrize("n", [15, 21])
def test_jazwinski_pipeline_square_root_step(n):
    """With the pipeline's eigen square root the class differs from the fast filter only by
    the rounding of its eigen reconstruction ``E = G G^T - Q`` (entering as ``(1 + q) E``):
    one prediction from equal states, for several q."""
    scen = Scenario(n, seed=63 + n, epochs=40)
    fast, ref = make_pair("jazwinski", scen)
    worst = 0.0
    for k, ep in enumerate(scen.epochs):
        Phi, Q = ep["Phi"], ep["Q"]
        G = psd_sqrt(Q)
        E = np.abs(G @ G.T - 0.5 * (Q + Q.T))
        assert E.max() < 1e-14 * np.abs(Q).max()
        q = (0.0, 3.0, 300.0)[k % 3]
        ref.P = fast.P = scen.P0 * (1.0 + 0.1 * k)
        ref.x = fast.x = 0.01 * np.arange(n)
        ref.q_hat = fast.q_hat = q
        fast.predict(Phi, Q)
        ref.predict(Phi, np.eye(n), G)
        sd = np.sqrt(np.diagonal(ref.P))
        tol = RTOL * np.abs(ref.P) + ATOL_REL * np.outer(sd, sd) + 4.0 * (1.0 + q) * E
        worst = max(worst, float(np.max(np.abs(fast.P - ref.P) / tol)))
        np.testing.assert_allclose(fast.x, ref.x, rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(fast._GGt, G @ G.T, rtol=0, atol=4.0 * E.max() + 1e-30)
    assert worst <= 1.0


def test_jazwinski_gate_during_manoeuvre():
    scen = Scenario(15, seed=62, epochs=150, manoeuvres=True, outliers=0.15)
    x0 = np.zeros(15)
    for gdm in (False, True):
        fast = FastJazwinski(x0, scen.P0, gate_probability=GP, gate_during_manoeuvre=gdm)
        ref = JazwinskiFilter(x0, scen.P0, gate_probability=GP, significance=1.0,
                              gate_during_manoeuvre=gdm)
        assert_same(run_pair(fast, ref, "jazwinski", scen))


def test_predict_path_equals_inplace_path():
    """The in-place propagation + after_inplace gives what predict gives (x = 0)."""
    for kind in ("kf", "sequential", "adaptive"):
        scen = Scenario(21, seed=70, epochs=200, q_true=30.0)
        a, ref = make_pair(kind, scen)
        b, _ = make_pair(kind, scen)
        ra = run_pair(a, ref, kind, scen, use_inplace=True)
        rb = run_pair(b, make_pair(kind, scen)[1], kind, scen, use_inplace=False)
        assert ra["inplace"] > 50 and rb["inplace"] == 0
        assert_same(ra)
        assert_same(rb)


# --------------------------------------------------------------------------- the tests can fail
def test_different_window_differs():
    scen = Scenario(15, seed=80, q_true=30.0)
    fast, ref = make_pair("adaptive", scen, window=20, ref_window=10)
    res = run_pair(fast, ref, "adaptive", scen)
    assert res["P"] > 1e3
    fast, ref = make_pair("adaptive", scen, window=None, ref_window=20)
    assert run_pair(fast, ref, "adaptive", scen)["P"] > 1e3


def test_different_significance_differs():
    scen = Scenario(15, seed=81, q_true=30.0)
    fast, ref = make_pair("jazwinski", scen, significance=1.0, ref_significance=0.0)
    assert run_pair(fast, ref, "jazwinski", scen)["P"] > 1e3


def test_different_gate_mode_differs():
    scen = Scenario(15, seed=82, outliers=0.2)
    fast, ref = make_pair("sequential", scen, gate_mode="vector", ref_gate_mode="component")
    res = run_pair(fast, ref, "sequential", scen)
    assert res["thr"] > 0 and res["P"] > 1e3


def test_different_gate_probability_differs():
    scen = Scenario(15, seed=83)
    x0 = np.zeros(15)
    res = run_pair(FastKalman(x0, scen.P0, gate_probability=0.9),
                   KalmanFilter(x0, scen.P0, gate_probability=GP), "kf", scen)
    assert res["decisions"] > 0 and not res["counts"]


# --------------------------------------------------------------------------- interface
@pytest.mark.parametrize("cls", [FastKalman, FastSequential, FastAdaptive, FastJazwinski])
def test_arrays_stay_the_same_objects(cls):
    scen = Scenario(15, seed=90, epochs=20)
    f = cls(np.zeros(15), scen.P0, gate_probability=GP)
    x_id, P_id = id(f.x), id(f.P)
    for ep in scen.epochs:
        f.predict(ep["Phi"], ep["Q"])
        for up in ep["ups"]:
            f.update(up["H"] @ ep["w"] + up["v"], up["H"], up["R"])
        f.x[:] = 0.0
    f.P = scen.P0              # assignment copies into the same array
    assert id(f.x) == x_id and id(f.P) == P_id
    assert f.x.flags.c_contiguous and f.P.flags.c_contiguous and f.P.dtype == np.float64
    np.testing.assert_array_equal(f.P, scen.P0)
    assert f._gate(3) == pytest.approx(16.266, abs=1e-3)
    f.gate_probability = None
    assert f._gate(3) is None
    nu, S, acc, _, thr = f.update(np.ones(1), np.eye(1, 15, 2), 2.0)    # class coercions
    assert nu.shape == (1,) and S.shape == (1, 1) and thr is None and acc


def test_jazwinski_has_no_inplace_path():
    f = FastJazwinski(np.zeros(3), np.eye(3))
    assert not f.inplace
    with pytest.raises(RuntimeError):
        f.after_inplace()


# --------------------------------------------------------------------------- covariance health
PAIRS = [
    (FastKalman, KalmanFilter, {}, "predict"),
    (FastSequential, SequentialKalmanFilter, dict(gate_mode="vector"), "predict"),
    (FastAdaptive, AdaptiveKalmanFilter, dict(window=20), "adaptive predict"),
    (FastJazwinski, JazwinskiFilter, dict(significance=1.0), "Jazwinski predict"),
]


def _messages(w):
    return [str(x.message) for x in w if issubclass(x.category, RuntimeWarning)]


@pytest.mark.parametrize("fcls,rcls,kw,where", PAIRS)
def test_non_pd_repair_warns_like_class(fcls, rcls, kw, where):
    n = 6
    P0 = np.diag([4.0, 3.0, 2.0, 1.0, 0.5, 0.25])
    bad = P0.copy()
    bad[0, 1] = bad[1, 0] = 5.0               # indefinite
    with warnings.catch_warnings(record=True) as wf:
        warnings.simplefilter("always")
        fast = fcls(np.zeros(n), bad, **kw)
    with warnings.catch_warnings(record=True) as wr:
        warnings.simplefilter("always")
        ref = rcls(np.zeros(n), bad, **kw)
    assert _messages(wf) == _messages(wr) and len(_messages(wf)) == 1
    assert "initial P" in _messages(wf)[0]
    np.testing.assert_allclose(fast.P, ref.P, rtol=1e-12, atol=1e-15)
    # a non-PD covariance before a prediction is repaired after it, with the class's warning
    Phi = np.eye(n) + 0.01 * np.triu(np.ones((n, n)), 1)
    Q = 1e-3 * np.eye(n)
    fast.P = bad
    ref.P = bad.copy()
    with pytest.warns(RuntimeWarning, match="lost positive definiteness") as wf:
        fast.predict(Phi, Q)
    with pytest.warns(RuntimeWarning) as wr:
        ref_predict(ref, Phi, Q)
    assert _messages(wf) == _messages(wr)
    assert f"{rcls.__name__}: covariance lost positive definiteness after {where}" \
        in _messages(wf)[0]
    assert fast.n_repairs == ref.n_repairs == 2
    np.testing.assert_allclose(fast.P, ref.P, rtol=1e-9, atol=1e-15)
    assert np.all(np.linalg.eigvalsh(fast.P) > 0.0)


UPDATE_WHERE = {KalmanFilter: "update", SequentialKalmanFilter: "sequential update",
                AdaptiveKalmanFilter: "update", JazwinskiFilter: "Jazwinski update"}


@pytest.mark.parametrize("fcls,rcls,kw,where", PAIRS)
def test_non_pd_after_update_repaired_like_class(fcls, rcls, kw, where):
    """A negative R with a positive S (S = 10 - 5) gives a Joseph P of -10: repaired after
    the update as the class repairs it (the adaptive filter accumulates the repaired P)."""
    n = 3
    fast, ref = fcls(np.zeros(n), np.diag([10.0, 1.0, 1.0]), **kw), \
        rcls(np.zeros(n), np.diag([10.0, 1.0, 1.0]), **kw)
    Phi = np.eye(n) + 0.01 * np.eye(n, k=1)
    Q = 1e-2 * np.eye(n)
    fast.predict(Phi, Q)
    ref_predict(ref, Phi, Q)
    H = np.array([[1.0, 0.2, 0.0]])
    z = np.array([0.7])
    with pytest.warns(RuntimeWarning, match="lost positive definiteness") as wf:
        nu, S, acc, nis, thr = fast.update(z, H, np.array([[-5.0]]))
    with pytest.warns(RuntimeWarning) as wr:
        rec = ref.update(z, H, np.array([[-5.0]]))
    assert _messages(wf) == _messages(wr)
    assert f"after {UPDATE_WHERE[rcls]} " in _messages(wf)[0]
    assert acc and rec.accepted and fast.n_repairs == ref.n_repairs == 1
    assert nis == pytest.approx(rec.nis, rel=1e-12)
    np.testing.assert_allclose(fast.x, ref.x, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(fast.P, ref.P, rtol=1e-9, atol=1e-12)
    if rcls is AdaptiveKalmanFilter:
        np.testing.assert_allclose(fast._dx, ref._dx, rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(fast._dPd, np.diagonal(ref._dP), rtol=1e-9, atol=1e-12)
    if rcls is JazwinskiFilter:
        assert fast.q_hat == pytest.approx(ref.q_hat, rel=1e-9, abs=1e-12)
    fast.predict(Phi, Q)
    ref_predict(ref, Phi, Q)
    np.testing.assert_allclose(fast.P, ref.P, rtol=1e-9, atol=1e-12)


@pytest.mark.filterwarnings("ignore:invalid value:RuntimeWarning")
@pytest.mark.parametrize("fcls,rcls,kw,where", PAIRS)
def test_divergence_raises_like_class(fcls, rcls, kw, where):
    n = 4
    fast, ref = fcls(np.zeros(n), np.eye(n), **kw), rcls(np.zeros(n), np.eye(n), **kw)
    H = np.eye(2, n)
    # S not positive definite
    for f in (fast, ref):
        with pytest.raises(FilterDivergenceError, match="innovation covariance S"):
            f.update(np.zeros(2), H, -10.0 * np.eye(2))
    assert fast.n_updates == ref.n_updates == 0
    # non-finite covariance
    fast.P[0, 0] = np.nan
    ref.P[0, 0] = np.nan
    with pytest.raises(FilterDivergenceError, match="non-finite") as ef:
        fast.predict(np.eye(n), np.eye(n))
    with pytest.raises(FilterDivergenceError) as er:
        ref_predict(ref, np.eye(n), np.eye(n))
    assert str(ef.value) == str(er.value)
    # a non-finite measurement is refused (scipy's ValueError in the class), nothing changed
    fast, ref = fcls(np.zeros(n), np.eye(n), **kw), rcls(np.zeros(n), np.eye(n), **kw)
    for bad in ((np.array([np.nan, 0.0]), H, np.eye(2)), (np.zeros(2), H + np.inf, np.eye(2)),
                (np.zeros(2), H, np.full((2, 2), np.nan))):
        for f in (fast, ref):
            with pytest.raises(ValueError):
                f.update(*bad)
            assert f.n_updates == 0
            np.testing.assert_array_equal(f.P, np.eye(n))
    for f in (fast, ref):
        f.x[0] = np.inf
        with pytest.raises(ValueError):
            f.update(np.zeros(2), H, np.eye(2))
        assert f.n_updates == 0
