"""The covariance-propagation kernels against straightforward dense references.

``_propagate_nb`` (block form on the effective sensor errors, padded working rows)
against the dense recursion written out in numpy: ``Phi = I + F T + (F T)^2 / 2``,
``Q <- Phi (Q + D/2) Phi^T + D/2``, ``Phi_tot <- Phi Phi_tot`` with ``F`` from
``_fill_F_nb``; ``_fill_F_nb`` itself against the error-model equations written
with 3x3 matrices; ``_intervals_nb`` against a numpy reference.
"""
import numpy as np
import pytest

from strapdown import rotation as rot
from strapdown._earth_kernels import RATE, normal_gravity_nb, radii_of_curvature_nb
from strapdown.estimation import _propagation_kernels as ik
from strapdown.estimation import _propagation_kernels as pk
from strapdown.estimation.error_model import ErrorModel

RTOL = 1e-12


# ---------------------------------------------------------------------------- references
def _skew(v):
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def _F_reference(model, row, f_b, w_b):
    """The error-model matrix of the :mod:`.error_model` notes, with 3x3 matrices."""
    n, lat, h = model.n, row[1], row[3]
    v = row[4:7]
    vn, ve, vd = v
    q = row[7:11] / np.linalg.norm(row[7:11])
    C = rot.mat_from_quat(q)
    r_m, r_n = radii_of_curvature_nb(lat)
    rm, rn = r_m + h, r_n + h
    sl, cl, tl = np.sin(lat), np.cos(lat), np.tan(lat)
    w_ie = RATE * np.array([cl, 0.0, -sl])
    w_en = np.array([ve / rn, -vn / rm, -ve * tl / rn])
    d_wie = np.zeros((3, 3))
    d_wie[0, 0], d_wie[2, 0] = -RATE * sl / rm, -RATE * cl / rm
    d_wen_r = np.zeros((3, 3))
    d_wen_r[0, 2], d_wen_r[1, 2] = ve / rn ** 2, -vn / rm ** 2
    d_wen_r[2, 0], d_wen_r[2, 2] = -ve / (rn * cl ** 2) / rm, -ve * tl / rn ** 2
    d_wen_v = np.zeros((3, 3))
    d_wen_v[0, 1], d_wen_v[1, 0], d_wen_v[2, 1] = 1.0 / rn, -1.0 / rm, -tl / rn
    g_h = (normal_gravity_nb(lat, h + 1.0) - normal_gravity_nb(lat, h - 1.0)) / 2
    g_lat = (normal_gravity_nb(lat + 1e-6, h) - normal_gravity_nb(lat - 1e-6, h)) / 2e-6
    F = np.zeros((n, n))
    F[0, 0], F[0, 2] = -vd / rm, vn / rm
    F[1, 0], F[1, 1], F[1, 2] = ve * tl / rm, -(vd / rn + vn * tl / rm), ve / rn
    F[0:3, 3:6] = np.eye(3)
    F[3:6, 0:3] = _skew(v) @ (2 * d_wie + d_wen_r)
    F[5, 0] += g_lat / rm
    F[5, 2] -= g_h
    F[3:6, 3:6] = _skew(v) @ d_wen_v - _skew(2 * w_ie + w_en)
    F[3:6, 6:9] = _skew(C @ f_b)
    F[6:9, 0:3] = d_wie + d_wen_r
    F[6:9, 3:6] = d_wen_v
    F[6:9, 6:9] = -_skew(w_ie + w_en)
    F[6:9, 9:12] = -C
    F[3:6, 12:15] = C
    if model.ncore == 21:
        F[6:9, 15:18] = -C * w_b
        F[3:6, 18:21] = C * f_b
    if model.i_mis >= 0:
        pairs = [(a, b) for a in range(3) for b in range(3) if a != b]
        for k, (a, b) in enumerate(pairs):
            F[6:9, model.i_mis + k] = -C[:, a] * w_b[b]
            F[3:6, model.i_mis + 6 + k] = C[:, a] * f_b[b]
    if model.gyro_bias == "gauss_markov":
        F[9:12, 9:12] = -np.eye(3) / model.gyro_tau
    if model.accel_bias == "gauss_markov":
        F[12:15, 12:15] = -np.eye(3) / model.accel_tau
    return F


def _taus(model):
    return (model.gyro_tau if model.gyro_bias == "gauss_markov" else 0.0,
            model.accel_tau if model.accel_bias == "gauss_markov" else 0.0)


def _propagate_dense(model, rows, f_b, w_b, dts, qdiag, Phi, Q, with_phi):
    """The recursion of the module notes with dense matrices."""
    n = model.n
    F = np.empty((n, n))
    for k in range(len(dts)):
        T = dts[k]
        if not T > 0:
            continue
        ik._fill_F_nb(F, rows[k], f_b[k], w_b[k], model.ncore, model.i_mis, *_taus(model))
        A = F * T
        Ph = np.eye(n) + A + A @ A / 2
        Dh = np.diag(qdiag * T / 2)
        Q = Ph @ (Q + Dh) @ Ph.T + Dh
        if with_phi:
            Phi = Ph @ Phi
    return Phi, Q


# ---------------------------------------------------------------------------- inputs
MODELS = {
    "15": {"states": 15},
    "21": {"states": 21},
    "15_gm": {"states": 15, "gyro_bias": "gauss_markov", "accel_bias": "gauss_markov",
              "tau": 300.0},
    "21_gm": {"states": 21, "gyro_bias": "gauss_markov", "gyro_tau": 50.0},
    "21_mis": {"states": 21, "misalignment": True},
    "15_mis_lever": {"states": 15, "misalignment": True, "lever_arm": True},
    "21_all_gm": {"states": 21, "accel_bias": "gauss_markov", "accel_tau": 80.0,
                  "misalignment": True, "lever_arm": True, "latency": True},
    "21_latency": {"states": 21, "latency": True},
}


def _chunk(n, K, T, seed=0):
    """Navigator rows of a manoeuvring vehicle, f_b, w_b, intervals, qdiag and a
    covariance with the scale spread of a real filter (sigmas 1e2 ... 1e-8)."""
    rng = np.random.default_rng(seed)
    rows = np.empty((K, 11))
    for k in range(K):
        q = rot.quat_from_rph(0.1 + 0.01 * k, -0.2, 2.0 + 0.05 * k)
        rows[k] = np.r_[0.0, 0.7 + 1e-4 * k, 0.2, 500.0 + k, rng.normal(0, 20, 3), q]
    f_b = np.tile([0.3, -0.2, -9.8], (K, 1)) + rng.normal(0, 2, (K, 3))
    w_b = rng.normal(0, 0.2, (K, 3))
    dts = np.full(K, float(T))
    qdiag = 10.0 ** rng.uniform(-16, -4, n)
    sig = 10.0 ** rng.uniform(-8, 2, n)
    L = rng.normal(size=(n, n))
    P = sig[:, None] * (L @ L.T / n + np.eye(n)) * sig[None, :]
    P = 0.5 * (P + P.T)
    return rows, f_b, w_b, dts, qdiag, P


def _assert_cov_close(Q, Qr):
    """``|Q - Qr| <= rtol (|Qr| + 0.1 sqrt(Qr_ii Qr_jj))`` element-wise (the second term
    covers off-diagonal entries that cancel to far below their variances)."""
    d = np.sqrt(np.abs(np.diag(Qr)))
    bound = RTOL * (np.abs(Qr) + 0.1 * np.outer(d, d))
    assert np.all(np.abs(Q - Qr) <= bound), np.max(np.abs(Q - Qr) / bound)


def _assert_phi_close(Phi, Pr):
    """Element-wise rtol, with a floor of rtol/10 of each row's largest entry."""
    bound = RTOL * (np.abs(Pr) + 0.1 * np.abs(Pr).max(axis=1, keepdims=True))
    assert np.all(np.abs(Phi - Pr) <= bound), np.max(np.abs(Phi - Pr) / bound)


# ---------------------------------------------------------------------------- F
@pytest.mark.parametrize("name", list(MODELS))
def test_fill_F_matches_the_error_model_equations(name):
    model = ErrorModel(**MODELS[name])
    rows, f_b, w_b, *_ = _chunk(model.n, 20, 0.01, seed=3)
    F = np.full((model.n, model.n), np.nan)
    for k in range(len(rows)):
        ik._fill_F_nb(F, rows[k], f_b[k], w_b[k], model.ncore, model.i_mis, *_taus(model))
        Fr = _F_reference(model, rows[k], f_b[k], w_b[k])
        # the gravity gradients F[5, 0], F[5, 2] are central differences of g (~9.8) over
        # 1 m / 1e-6 rad: their rounding is ~1e-15 absolute, 1e-10 relative, and depends on
        # how the compiler contracts normal_gravity_nb in each context
        grad = np.zeros_like(F, dtype=bool)
        grad[5, [0, 2]] = True
        np.testing.assert_allclose(F[~grad], Fr[~grad], rtol=RTOL, atol=1e-300)
        np.testing.assert_allclose(F[grad], Fr[grad], rtol=1e-8, atol=1e-14)
        # ErrorModel.F is the same function (from the quaternion of its DCM)
        Fm = model.F(rows[k], f_b[k], w_b[k])
        np.testing.assert_allclose(Fm, Fr, rtol=1e-9, atol=1e-14)


# ---------------------------------------------------------------------------- propagation
@pytest.mark.parametrize("with_phi", [True, False])
@pytest.mark.parametrize("K, T", [(1, 0.005), (1, 0.1), (60, 0.005), (12, 0.1), (5, 1.0)])
@pytest.mark.parametrize("name", list(MODELS))
def test_propagation_matches_dense_recursion(name, K, T, with_phi):
    model = ErrorModel(**MODELS[name])
    n = model.n
    rows, f_b, w_b, dts, qdiag, P0 = _chunk(n, K, T, seed=K)
    if K > 4:
        dts[2] = 0.0           # zero-length and negative intervals are skipped
        dts[3] = -T
        dts[4] = 0.5 * T
    Phi0 = np.eye(n)
    Phi, Q = Phi0.copy(), P0.copy()
    ik._propagate_nb(rows, f_b, w_b, dts, qdiag, model.ncore, model.i_mis, *_taus(model),
                     Phi, Q, with_phi)
    Pr, Qr = _propagate_dense(model, rows, f_b, w_b, dts, qdiag, Phi0, P0, with_phi)
    _assert_cov_close(Q, Qr)
    np.testing.assert_array_equal(Q, Q.T)
    if with_phi:
        _assert_phi_close(Phi, Pr)
    else:
        np.testing.assert_array_equal(Phi, Phi0)


@pytest.mark.parametrize("name", ["21", "15_gm", "21_all_gm"])
def test_propagation_from_zero_and_product_of_transitions(name):
    """Entered with ``Q = 0`` and ``Phi = I`` the kernel returns the discrete process
    noise and the transition of the whole chunk; chaining two chunks (``Phi_tot`` of the
    first carried into the second, the structure the kernel requires) equals one call."""
    model = ErrorModel(**MODELS[name])
    n = model.n
    rows, f_b, w_b, dts, qdiag, _ = _chunk(n, 30, 0.02, seed=7)
    Phi, Q = np.eye(n), np.zeros((n, n))
    ik._propagate_nb(rows, f_b, w_b, dts, qdiag, model.ncore, model.i_mis, *_taus(model),
                     Phi, Q, True)
    Pr, Qr = _propagate_dense(model, rows, f_b, w_b, dts, qdiag, np.eye(n), np.zeros((n, n)),
                              True)
    _assert_cov_close(Q, Qr)
    _assert_phi_close(Phi, Pr)
    Phi2, Q2 = np.eye(n), np.zeros((n, n))
    for sl in (slice(0, 11), slice(11, 30)):
        ik._propagate_nb(rows[sl], f_b[sl], w_b[sl], dts[sl], qdiag, model.ncore, model.i_mis,
                         *_taus(model), Phi2, Q2, True)
    np.testing.assert_allclose(Phi2, Phi, rtol=0, atol=1e-15 * np.abs(Phi).max())
    np.testing.assert_allclose(Q2, Q, rtol=0, atol=1e-15 * np.abs(Q).max())


def test_covariance_only_mode_is_the_same_covariance():
    model = ErrorModel(**MODELS["21_all_gm"])
    n = model.n
    rows, f_b, w_b, dts, qdiag, P0 = _chunk(n, 40, 0.005, seed=11)
    args = (rows, f_b, w_b, dts, qdiag, model.ncore, model.i_mis, *_taus(model))
    Q1, Q2, Phi2 = P0.copy(), P0.copy(), np.eye(n)
    ik._propagate_nb(*args, np.eye(n), Q1, True)
    ik._propagate_nb(*args, Phi2, Q2, False)
    np.testing.assert_array_equal(Q1, Q2)
    np.testing.assert_array_equal(Phi2, np.eye(n))


def test_skipped_intervals_change_nothing():
    model = ErrorModel(**MODELS["21"])
    n = model.n
    rows, f_b, w_b, dts, qdiag, P0 = _chunk(n, 20, 0.005, seed=5)
    dts[::3] = 0.0
    keep = dts > 0
    Phi1, Q1 = np.eye(n), P0.copy()
    Phi2, Q2 = np.eye(n), P0.copy()
    ik._propagate_nb(rows, f_b, w_b, dts, qdiag, 21, -1, 0.0, 0.0, Phi1, Q1, True)
    ik._propagate_nb(rows[keep], f_b[keep], w_b[keep], dts[keep], qdiag, 21, -1, 0.0, 0.0,
                     Phi2, Q2, True)
    np.testing.assert_array_equal(Q1, Q2)
    np.testing.assert_array_equal(Phi1, Phi2)
    Phi3, Q3 = np.eye(n), P0.copy()      # nothing to do: inputs unchanged
    ik._propagate_nb(rows, f_b, w_b, np.zeros(20), qdiag, 21, -1, 0.0, 0.0, Phi3, Q3, True)
    np.testing.assert_array_equal(Q3, P0)
    np.testing.assert_array_equal(Phi3, np.eye(n))


@pytest.mark.parametrize("where", ["Q", "row"])
def test_non_finite_values_propagate(where):
    """No ``nnan``/``ninf`` fast-math: a NaN or inf in the inputs reaches the output (the
    caller checks the covariance for finiteness)."""
    n = 21
    rows, f_b, w_b, dts, qdiag, P0 = _chunk(n, 5, 0.005)
    if where == "Q":
        P0[4, 4] = np.inf
    else:
        rows[2, 5] = np.nan
    ik._propagate_nb(rows, f_b, w_b, dts, qdiag, 21, -1, 0.0, 0.0, np.eye(n), P0, False)
    assert not np.isfinite(P0).all()


def test_sensor_state_layout_matches_error_model_index():
    """The effective error and weight of each sensor state follow ErrorModel.index."""
    model = ErrorModel(21, misalignment=True, lever_arm=True, latency=True)
    kinds = {}
    for c in range(model.n - 9):
        kinds[9 + c] = pk._sensor_state(c, model.ncore, model.i_mis)
    ix = model.index
    for j, s in enumerate(range(ix["gyro_bias"].start, ix["gyro_bias"].stop)):
        assert kinds[s] == (j, -1)
    for j, s in enumerate(range(ix["accel_scale"].start, ix["accel_scale"].stop)):
        assert kinds[s] == (3 + j, j)
    pairs = [(a, b) for a in range(3) for b in range(3) if a != b]
    for k, s in enumerate(range(ix["accel_misalignment"].start, ix["accel_misalignment"].stop)):
        assert kinds[s] == (3 + pairs[k][0], pairs[k][1])
    for s in list(range(ix["lever_arm"].start, ix["lever_arm"].stop)) + [ix["latency"].start]:
        assert kinds[s] == (-1, -1)


# ---------------------------------------------------------------------------- intervals
def _intervals_reference(tt, gi, ai, out_t, out_rows, last_row, m_cov):
    m = len(gi)
    rows, f_b, w_b, T = [], [], [], []
    for a in range(0, m, m_cov):
        b = min(a + m_cov, m) - 1
        Tq = tt[b + 1] - tt[a]
        T.append(Tq)
        w_b.append(gi[a:b + 1].sum(axis=0) / Tq)
        f_b.append(ai[a:b + 1].sum(axis=0) / Tq)
        r = np.flatnonzero(out_t <= tt[b + 1] + 1e-12)
        rows.append(out_rows[r[-1], :11] if len(r) else last_row)
    return np.array(rows), np.array(f_b), np.array(w_b), np.array(T)


@pytest.mark.parametrize("m, m_cov, every", [(1, 1, 1), (200, 1, 1), (1000, 100, 1),
                                             (999, 100, 7), (37, 5, 3), (10, 100, 4),
                                             (3, 1, 5)])
def test_intervals_match_numpy(m, m_cov, every):
    rng = np.random.default_rng(m)
    dt = 0.005
    tt = 10.0 + np.arange(m + 1) * dt + rng.uniform(-1e-5, 1e-5, m + 1)
    gi = rng.normal(0, 1e-3, (m, 3))
    ai = rng.normal(0, 0.05, (m, 3))
    rows_all = rng.normal(size=(m, 14))
    rows_all[:, 0] = tt[1:]
    sel = np.arange(every - 1, m, every)            # navigator output every few samples
    out_rows = np.ascontiguousarray(rows_all[sel])
    out_t = np.ascontiguousarray(out_rows[:, 0])
    last_row = rng.normal(size=11)
    got = ik._intervals_nb(tt, gi, ai, out_t, out_rows, last_row, m_cov)
    ref = _intervals_reference(tt, gi, ai, out_t, out_rows, last_row, m_cov)
    for g, r in zip(got, ref):
        np.testing.assert_allclose(g, r, rtol=1e-13, atol=0)
