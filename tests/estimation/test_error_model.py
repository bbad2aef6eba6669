"""Tests of the phi-angle NED error model against independent truth.

Truth for the propagation tests: the strapdown navigator run on the exact
ideal IMU of closed-form motions, once with an injected error; its actual
error (against the analytic trajectory) is compared with ``Phi dx0`` of the
linear model. Each error group is injected separately, and each 3x3 block of
F is sign-flipped in turn to show the comparison detects it.
"""
import numpy as np
import pytest
import scipy.linalg

from strapdown import earth
from strapdown import rotation as rot
from strapdown.estimation.error_model import ErrorModel, ErrorModelNoise, nav_state_error
from strapdown.mechanization.navigator import NavigatorConfig, navigate
from strapdown.motion.analytic import ConstantTurn, Stationary

ARCSEC = np.radians(1.0 / 3600.0)
DEG_H = np.radians(1.0) / 3600.0
RATE = 100.0   # IMU rate [Hz]
STEP = 1.0     # model propagation step [s]

STATIONARY = Stationary.from_deg(45.0, 30.0, 0.0, 2.0, -3.0, 60.0)
TURN = ConstantTurn.from_radius(np.radians(50.0), np.radians(30.0), 100.0, 50.0, 2000.0)
FAST_TURN = ConstantTurn.from_radius(np.radians(60.0), np.radians(10.0), 1000.0, 200.0, -20000.0)


# --------------------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------------------
def _perturbed_pva(pva, dr, dv, phi):
    """Initial PVA with error ``[dr, dv, phi]`` in the model's definitions."""
    lat, alt = np.radians(pva["lat"]), pva["alt"]
    r_m, r_n = earth.radii_of_curvature(lat)
    out = dict(pva)
    out["lat"] = pva["lat"] + np.degrees(dr[0] / (r_m + alt))
    out["lon"] = pva["lon"] + np.degrees(dr[1] / ((r_n + alt) * np.cos(lat)))
    out["alt"] = alt - dr[2]
    out["VN"], out["VE"], out["VD"] = pva["VN"] + dv[0], pva["VE"] + dv[1], pva["VD"] + dv[2]
    q = rot.quat_from_rph(*np.radians([pva["roll"], pva["pitch"], pva["heading"]]))
    q_est = rot.quat_mult(rot.quat_from_rotvec(-np.asarray(phi, float)), q)  # (I - [phi x]) C
    out["roll"], out["pitch"], out["heading"] = np.degrees(rot.rph_from_quat(q_est))
    return out


def _coupling(m):
    """Zero-diagonal 3x3 from (m_xy, m_xz, m_yx, m_yz, m_zx, m_zy): sensor a sees m_ab of axis b."""
    M = np.zeros((3, 3))
    M[0, 1], M[0, 2], M[1, 0], M[1, 2], M[2, 0], M[2, 1] = m
    return M


def _truth_error(motion, duration, dx0_nav, bg=(0, 0, 0), ba=(0, 0, 0), sg=(0, 0, 0),
                 sa=(0, 0, 0), mg=(0,) * 6, ma=(0,) * 6):
    """Navigator error [dr, dv, phi] at the end of the run (navigator vs analytic truth).

    The navigator's own algorithm error (run without injected errors, ~1e-9 rad and
    1e-4 m here) is removed by :func:`_injected_error`.
    """
    t = np.arange(int(round(duration * RATE)) + 1) / RATE
    imu = motion.imu_increments(t)
    dt = np.r_[0.0, np.diff(t)][:, None]
    g = imu[["dtheta_x", "dtheta_y", "dtheta_z"]].to_numpy()
    a = imu[["dv_x", "dv_y", "dv_z"]].to_numpy()
    imu[["dtheta_x", "dtheta_y", "dtheta_z"]] = (g * (1 + np.asarray(sg)) + g @ _coupling(mg).T
                                                 + np.asarray(bg) * dt)
    imu[["dv_x", "dv_y", "dv_z"]] = (a * (1 + np.asarray(sa)) + a @ _coupling(ma).T
                                     + np.asarray(ba) * dt)
    pva = _perturbed_pva(motion.pva(t[0]), dx0_nav[:3], dx0_nav[3:6], dx0_nav[6:9])
    est = navigate(imu, pva, NavigatorConfig()).iloc[[-1]]
    tr = motion.trajectory(est.index.to_numpy())
    e, r = est.iloc[0], tr.iloc[0]
    return nav_state_error(np.radians(e.lat), np.radians(e.lon), e.alt,
                           e[["VN", "VE", "VD"]].to_numpy(float), e[["q_w", "q_x", "q_y", "q_z"]]
                           .to_numpy(float), np.radians(r.lat), np.radians(r.lon), r.alt,
                           r[["VN", "VE", "VD"]].to_numpy(float),
                           r[["q_w", "q_x", "q_y", "q_z"]].to_numpy(float))


def _model_Fs(model, motion, duration):
    """F at the middle of each propagation step, from the analytic truth."""
    tm = (np.arange(int(round(duration / STEP))) + 0.5) * STEP
    tr = motion.trajectory(tm)
    f_b = motion.specific_force_b(tm)
    w_b = motion.w_ib_b(tm)
    out = []
    for k in range(len(tm)):
        r = tr.iloc[k]
        nav = {"lat": np.radians(r.lat), "lon": np.radians(r.lon), "alt": r.alt,
               "v_n": r[["VN", "VE", "VD"]].to_numpy(float),
               "q_nb": r[["q_w", "q_x", "q_y", "q_z"]].to_numpy(float)}
        out.append(model.F(nav, f_b[k], w_b[k]))
    return out


def _propagate(Fs, dx0):
    x = np.asarray(dx0, float)
    for F in Fs:
        x = scipy.linalg.expm(F * STEP) @ x
    return x


# absolute floors of the per-group misfit (pos [m], vel [m/s], att [rad] = 0.01 arcsec):
# far below the injected effects, above the navigator's own non-additive residuals
FLOOR = (1e-3, 1e-6, 5e-8)


def _block_misfit(actual, pred):
    """Per group (pos, vel, att): |actual - pred| / (|pred| + floor) (norms over the block)."""
    return [np.linalg.norm(actual[s] - pred[s]) / (np.linalg.norm(pred[s]) + fl)
            for s, fl in zip((slice(0, 3), slice(3, 6), slice(6, 9)), FLOOR)]


# (name, motion, duration, states, initial nav error, sensor errors)
CASES = {
    "pos": (STATIONARY, 600.0, 15, np.r_[1.0, -1.0, 0.5, 0, 0, 0, 0, 0, 0], {}),
    "vel": (STATIONARY, 600.0, 15, np.r_[0, 0, 0, 0.01, -0.02, 0.005, 0, 0, 0], {}),
    "att": (STATIONARY, 600.0, 15, np.r_[0, 0, 0, 0, 0, 0, 10.0, -10.0, 30.0] * np.r_[
        np.ones(6), np.full(3, ARCSEC)], {}),
    "gyro_bias": (STATIONARY, 600.0, 15, np.zeros(9), {"bg": np.r_[0.05, -0.05, 0.1] * DEG_H}),
    "accel_bias": (STATIONARY, 600.0, 15, np.zeros(9), {"ba": np.r_[1e-4, -1e-4, 2e-4]}),
    "turn_pos_vel": (TURN, 300.0, 15, np.r_[1.0, -1.0, 0.5, 0.01, -0.02, 0.005, 0, 0, 0], {}),
    "fast_turn_pos": (FAST_TURN, 300.0, 15, np.r_[10.0, -10.0, 2.0, 0, 0, 0, 0, 0, 0], {}),
    "turn_att": (TURN, 300.0, 15, np.r_[np.zeros(6), np.r_[10.0, -10.0, 30.0] * ARCSEC], {}),
    "turn_scale": (TURN, 300.0, 21, np.zeros(9),
                   {"sg": np.r_[100.0, -100.0, 100.0] * 1e-6, "sa": np.r_[100.0, -100.0, 200.0]
                    * 1e-6}),
    "turn_misalignment": (TURN, 300.0, 15, np.zeros(9),
                          {"mg": np.r_[100.0, -80.0, 60.0, 120.0, -100.0, 90.0] * 1e-6,
                           "ma": np.r_[-50.0, 100.0, 80.0, -120.0, 60.0, -90.0] * 1e-6}),
}


def _dx0(model, nav0, sensors):
    dx = np.zeros(model.n)
    dx[:9] = nav0
    for key, name in (("bg", "gyro_bias"), ("ba", "accel_bias"), ("sg", "gyro_scale"),
                      ("sa", "accel_scale"), ("mg", "gyro_misalignment"),
                      ("ma", "accel_misalignment")):
        if key in sensors:
            dx[model.index[name]] = sensors[key]
    return dx


def _injected_error(motion, duration, nav0, sensors, _base={}):
    key = (id(motion), duration)
    if key not in _base:
        _base[key] = _truth_error(motion, duration, np.zeros(9))
    return _truth_error(motion, duration, nav0, **sensors) - _base[key]


@pytest.fixture(scope="module")
def runs():
    """Per case: navigator error, F matrices, dx0, model."""
    out = {}
    for name, (motion, duration, states, nav0, sensors) in CASES.items():
        model = ErrorModel(states=states, gyro_bias="constant", accel_bias="constant",
                           misalignment="mg" in sensors)
        actual = _injected_error(motion, duration, nav0, sensors)
        out[name] = (actual, _model_Fs(model, motion, duration), _dx0(model, nav0, sensors),
                     model)
    return out


TOL = 2e-3  # relative misfit per error group (achieved: < 6e-4)


@pytest.mark.parametrize("name", list(CASES))
def test_propagation_matches_navigator(runs, name):
    actual, Fs, dx0, _ = runs[name]
    pred = _propagate(Fs, dx0)[:9]
    misfit = _block_misfit(actual, pred)
    print(name, "actual", actual, "pred", pred, "misfit", misfit)
    assert max(misfit) < TOL


def _nonzero_blocks(runs):
    blocks = set()
    for _, Fs, _, model in runs.values():
        nb = model.n // 3
        for F in Fs[:1] + Fs[-1:]:
            for i in range(nb):
                for j in range(nb):
                    if np.any(F[3 * i:3 * i + 3, 3 * j:3 * j + 3] != 0):
                        blocks.add((i, j))
    return sorted(blocks)


def test_sign_flip_of_any_block_is_detected(runs):
    # mutation check: the comparison above must fail if any 3x3 block of F has
    # the wrong sign (bias/scale self-blocks are zero for random constants)
    worst = {}
    for i, j in _nonzero_blocks(runs):
        best = 0.0
        for actual, Fs, dx0, model in runs.values():
            if max(i, j) >= model.n // 3:
                continue
            mutated = []
            for F in Fs:
                G = F.copy()
                G[3 * i:3 * i + 3, 3 * j:3 * j + 3] *= -1.0
                mutated.append(G)
            best = max(best, max(_block_misfit(actual, _propagate(mutated, dx0)[:9])))
        worst[(i, j)] = best
    print({k: f"{v:.3g}" for k, v in worst.items()})
    assert all(v > 3 * TOL for v in worst.values()), worst


# --------------------------------------------------------------------------------------
# sign convention of phi
# --------------------------------------------------------------------------------------
def test_phi_sign_convention():
    # C_nb_est = (I - [phi x]) C_nb_true: a positive phi_D lowers the computed heading
    q = rot.quat_from_rph(*np.radians([2.0, -3.0, 60.0]))
    phi = np.r_[0.0, 0.0, 1e-4]
    c_est = (np.eye(3) - rot.skew(phi)) @ rot.mat_from_quat(q)
    u, _, vt = np.linalg.svd(c_est)
    q_est = rot.quat_from_mat(u @ vt)
    h_true = rot.rph_from_quat(q)[2]
    h_est = rot.rph_from_quat(q_est)[2]
    assert h_est - h_true == pytest.approx(-1e-4, rel=1e-6)
    x = nav_state_error(0.5, 0.1, 0.0, np.zeros(3), q_est, 0.5, 0.1, 0.0, np.zeros(3), q)
    np.testing.assert_allclose(x[6:9], phi, atol=1e-12)


# --------------------------------------------------------------------------------------
# discretization
# --------------------------------------------------------------------------------------
def _stationary_nav(lat=np.radians(45.0)):
    return {"lat": lat, "lon": 0.3, "alt": 0.0, "v_n": np.zeros(3),
            "q_nb": rot.quat_from_rph(0.02, -0.03, 1.0)}


def _stationary_imu(nav):
    c = rot.mat_from_quat(nav["q_nb"])
    f_b = c.T @ np.r_[0.0, 0.0, -earth.normal_gravity(nav["lat"], nav["alt"])]
    w_b = c.T @ earth.earth_rate_n(nav["lat"])
    return f_b, w_b


NOISE = ErrorModelNoise(arw=0.1 * np.radians(1) / 60, vrw=0.05 / 60, gyro_bias=1e-5,
                        accel_bias=1e-4, gyro_scale=1e-7, accel_scale=1e-7)


@pytest.mark.parametrize("states", [15, 21])
def test_van_loan_matches_series_for_small_step(states):
    model = ErrorModel(states=states, noise=NOISE)
    nav = {"lat": 0.8, "lon": 0.2, "alt": 500.0, "v_n": np.r_[120.0, -80.0, 3.0],
           "q_nb": rot.quat_from_rph(0.3, 0.1, 2.0)}
    f_b, w_b = np.r_[0.5, 2.0, -9.5], np.r_[0.01, -0.02, 0.05]
    F, G, Qc = model.F(nav, f_b, w_b), model.G(nav), model.Qc()
    dt = 0.01
    phi_v, qd_v = model.discretize(F, G, Qc, dt, "van_loan")
    phi_s, qd_s = model.discretize(F, G, Qc, dt, "series")
    np.testing.assert_allclose(phi_v, scipy.linalg.expm(F * dt), rtol=0, atol=1e-14)
    # the series misses the third-order terms (e.g. position from gyro bias,
    # f x C dt^3 / 6 ~ 1.6e-6 here): error within 1e-5 and shrinking as dt^3
    err = np.abs(phi_s - phi_v).max()
    assert err < 1e-5
    half = np.abs(model.discretize(F, G, Qc, dt / 2, "series")[0]
                  - model.discretize(F, G, Qc, dt / 2, "van_loan")[0]).max()
    assert 7.0 < err / half < 9.0
    # trapezoidal Qd: the directly driven states (vel, att, sensors) agree to O(F dt);
    # the integrated ones (position, q dt^3/3 vs q dt^3/2) only to O(dt^3) absolute
    driven = np.arange(3, model.n)
    np.testing.assert_allclose(np.diag(qd_s)[driven], np.diag(qd_v)[driven], rtol=1e-3)
    np.testing.assert_allclose(qd_s, qd_v, rtol=0, atol=1e-4 * np.abs(qd_v).max())
    for qd in (qd_v, qd_s):
        np.testing.assert_array_equal(qd, qd.T)
        assert np.linalg.eigvalsh(qd).min() > -1e-12 * np.abs(qd).max()
    # transition() uses dt_cov by default
    p2, q2 = ErrorModel(states=states, noise=NOISE, dt_cov=dt).transition(nav, f_b, w_b)
    np.testing.assert_allclose(p2, phi_v, atol=1e-15)


def test_van_loan_gauss_markov_closed_form():
    # decoupled first-order Gauss-Markov bias: Phi = exp(-dt/tau),
    # Qd = sigma^2 (1 - exp(-2 dt/tau)) (PSD 2 sigma^2/tau); ARW alone: Qd_att = arw^2 dt
    tau, sg, sa, dt = 300.0, 1e-5, 2e-4, 10.0
    model = ErrorModel(gyro_bias="gauss_markov", accel_bias="gauss_markov", tau=tau,
                       noise={"arw": 1e-4, "gyro_bias": sg, "accel_bias": sa})
    nav = _stationary_nav()
    phi, qd = model.transition(nav, *_stationary_imu(nav), dt=dt)
    ib, ia = model.index["gyro_bias"], model.index["accel_bias"]
    np.testing.assert_allclose(np.diag(phi[ib, ib]), np.exp(-dt / tau), rtol=1e-13)
    np.testing.assert_allclose(np.diag(qd[ib, ib]), sg ** 2 * (1 - np.exp(-2 * dt / tau)),
                               rtol=1e-10)
    np.testing.assert_allclose(np.diag(qd[ia, ia]), sa ** 2 * (1 - np.exp(-2 * dt / tau)),
                               rtol=1e-10)
    # attitude variance: ARW plus the integrated bias, to first order in dt/tau
    att = np.trace(qd[model.index["att"], model.index["att"]]) / 3
    expect = 1e-4 ** 2 * dt + sg ** 2 * (2 / tau) * dt ** 3 / 3
    assert att == pytest.approx(expect, rel=0.05)


# --------------------------------------------------------------------------------------
# Schuler and vertical channel
# --------------------------------------------------------------------------------------
@pytest.mark.parametrize("lat_deg", [0.0, 45.0, -60.0])
def test_schuler_and_vertical_roots(lat_deg):
    lat = np.radians(lat_deg)
    nav = _stationary_nav(lat)
    model = ErrorModel()
    dt = 1.0
    phi, _ = model.transition(nav, *_stationary_imu(nav), dt=dt)
    lam = np.log(np.linalg.eigvals(phi[:9, :9]).astype(complex)) / dt
    w_s = earth.schuler_frequency(lat)
    g = earth.normal_gravity(lat, 0.0)
    r_m, r_n = earth.radii_of_curvature(lat)
    r = np.sqrt(r_m * r_n)
    osc = np.sort(lam.imag[np.abs(lam.real) < 1e-9])
    # Schuler pair split by the Foucault rate Omega sin(lat), plus Earth rate
    omega_f = earth.RATE * abs(np.sin(lat))
    expect = np.sort(np.r_[w_s + omega_f, w_s - omega_f, earth.RATE])
    got = np.sort(osc[osc > 1e-6])
    np.testing.assert_allclose(got, expect, rtol=5e-3)
    if lat_deg != 0:
        assert (got[2] - got[1]) / 2 == pytest.approx(omega_f, rel=0.01)
    # unstable vertical channel: real pair +-sqrt(2 g / R)
    real = np.sort(lam.real[np.abs(lam.real) > 1e-6])
    np.testing.assert_allclose(real, [-np.sqrt(2 * g / r), np.sqrt(2 * g / r)], rtol=5e-3)


# --------------------------------------------------------------------------------------
# closed-loop correction and sensor compensation
# --------------------------------------------------------------------------------------
def _run_rows(motion, t, pva, imu=None):
    from strapdown.mechanization.navigator import Navigator
    imu = motion.imu_increments(t) if imu is None else imu
    nav = Navigator(pva)
    rows = nav.process_arrays(t, imu.iloc[:, :3].to_numpy(), imu.iloc[:, 3:].to_numpy())
    return nav, rows


def _truth_row(motion, t):
    r = motion.trajectory([t]).iloc[0]
    return np.r_[t, np.radians([r.lat, r.lon]), r.alt, r[["VN", "VE", "VD"]].to_numpy(float),
                 r[["q_w", "q_x", "q_y", "q_z"]].to_numpy(float)]


def _row_error(row, truth):
    return nav_state_error(row[1], row[2], row[3], row[4:7], row[7:11],
                           truth[1], truth[2], truth[3], truth[4:7], truth[7:11])


def test_correct_recovers_true_state():
    # a large error (100 m, 1 m/s, 1 deg) after 60 s of navigation in a turn
    model = ErrorModel()
    t = np.arange(6001) / RATE
    dx0 = np.r_[100.0, -50.0, 20.0, 1.0, -0.5, 0.2, np.radians([1.0, -0.5, 2.0])]
    _, rows = _run_rows(TURN, t, _perturbed_pva(TURN.pva(0.0), dx0[:3], dx0[3:6], dx0[6:9]))
    row = rows[-1]
    truth = _truth_row(TURN, row[0])
    dx = np.zeros(model.n)
    dx[:9] = _row_error(row, truth)
    assert np.linalg.norm(dx[:3]) > 50 and np.linalg.norm(dx[6:9]) > 0.01
    fixed = model.correct(row, dx)
    r_m, r_n = earth.radii_of_curvature(truth[1])
    # position to second order ((100 m)^2 / R ~ 1e-3 m), velocity exactly, attitude exactly
    assert abs(fixed[1] - truth[1]) * r_m < 2e-3
    assert abs(fixed[2] - truth[2]) * r_n * np.cos(truth[1]) < 2e-3
    assert abs(fixed[3] - truth[3]) < 2e-3
    np.testing.assert_allclose(fixed[4:7], truth[4:7], atol=1e-12)
    res = _row_error(fixed, truth)
    assert np.linalg.norm(res[6:9]) < 1e-12
    np.testing.assert_allclose(fixed[11:14], rot.rph_from_quat(truth[7:11]), atol=1e-12)
    # mapping form gives the same
    m = model.correct({"lat": row[1], "lon": row[2], "alt": row[3], "v_n": row[4:7],
                       "q_nb": row[7:11]}, dx)
    np.testing.assert_allclose([m["lat"], m["lon"], m["alt"]], fixed[1:4], rtol=0, atol=1e-12)
    # wrong sign would double the error
    worse = model.correct(row, -dx)
    assert np.linalg.norm(_row_error(worse, truth)[:3]) > 1.9 * np.linalg.norm(dx[:3])


def test_correct_navigator_in_flight():
    # correct a running navigator with its actual error; it must then follow the
    # error-free navigator (the remaining difference: second-order residuals)
    model = ErrorModel()
    t = np.arange(12001) / RATE
    imu = TURN.imu_increments(t)
    dx0 = np.r_[5.0, -5.0, 2.0, 0.05, -0.05, 0.02, np.r_[20.0, -20.0, 60.0] * ARCSEC]
    from strapdown.mechanization.navigator import Navigator
    nav = Navigator(_perturbed_pva(TURN.pva(0.0), dx0[:3], dx0[3:6], dx0[6:9]))
    g, a = imu.iloc[:, :3].to_numpy(), imu.iloc[:, 3:].to_numpy()
    rows = nav.process_arrays(t[:6001], g[:6001], a[:6001])
    dx = np.zeros(model.n)
    dx[:9] = _row_error(rows[-1], _truth_row(TURN, rows[-1][0]))
    model.correct_navigator(nav, dx)
    rows = nav.process_arrays(t[6001:], g[6001:], a[6001:])
    err = _row_error(rows[-1], _truth_row(TURN, rows[-1][0]))
    assert np.linalg.norm(err[:3]) < 1e-3 * np.linalg.norm(dx[:3])
    assert np.linalg.norm(err[3:6]) < 1e-3 * np.linalg.norm(dx[3:6])
    assert np.linalg.norm(err[6:9]) < 1e-3 * np.linalg.norm(dx[6:9])


def test_compensate_removes_bias_and_scale():
    model = ErrorModel(states=21)
    t = np.arange(201) / RATE
    ideal = TURN.imu_increments(t)
    bg, ba = np.r_[1e-5, -2e-5, 3e-5], np.r_[1e-3, -2e-3, 5e-3]
    sg, sa = np.r_[1e-4, -2e-4, 3e-4], np.r_[-1e-4, 2e-4, 5e-4]
    dt = np.r_[0.0, np.diff(t)][:, None]
    meas = ideal.copy()
    meas.iloc[:, :3] = ideal.iloc[:, :3].to_numpy() * (1 + sg) + bg * dt
    meas.iloc[:, 3:] = ideal.iloc[:, 3:].to_numpy() * (1 + sa) + ba * dt
    dx = np.zeros(model.n)
    for name, v in (("gyro_bias", bg), ("accel_bias", ba), ("gyro_scale", sg),
                    ("accel_scale", sa)):
        dx[model.index[name]] = v
    out = model.compensate(meas, dx)
    np.testing.assert_allclose(out.to_numpy(), ideal.to_numpy(), rtol=0, atol=1e-15)
    assert np.abs(model.compensate(meas, -dx).to_numpy() - ideal.to_numpy()).max() > 1e-6


# --------------------------------------------------------------------------------------
# GNSS measurement matrices
# --------------------------------------------------------------------------------------
LEVER = np.r_[1.5, -0.5, -2.0]


def _antenna_ecef(lat, lon, alt, c_nb):
    """IMU position and lever-arm offset in ECEF (kept apart to limit round-off)."""
    return earth.lla_to_ecef(lat, lon, alt), earth.mat_en(lat, lon) @ c_nb @ LEVER


def _perturb(model, lat, lon, alt, c_nb, dx):
    """Estimated position/attitude carrying error dx (model definitions)."""
    r_m, r_n = earth.radii_of_curvature(lat)
    dr, phi = dx[model.index["pos"]], dx[model.index["att"]]
    return (lat + dr[0] / (r_m + alt), lon + dr[1] / ((r_n + alt) * np.cos(lat)), alt - dr[2],
            rot.mat_from_rotvec(-phi) @ c_nb)


def test_H_position_matches_finite_difference():
    model = ErrorModel()
    lat, lon, alt = np.radians(50.0), np.radians(10.0), 300.0
    c_nb = rot.mat_from_rph(0.2, -0.1, 2.5)
    p_true = _antenna_ecef(lat, lon, alt, c_nb)
    m_ne = earth.mat_en(lat, lon).T
    H = model.H_position(LEVER, c_nb)
    fd = np.zeros((3, model.n))
    for j, eps in [(j, 1e-2) for j in range(3)] + [(j, 1e-4) for j in range(6, 9)]:
        z = []
        for s in (1, -1):
            dx = np.zeros(model.n)
            dx[j] = s * eps
            p_est = _antenna_ecef(*_perturb(model, lat, lon, alt, c_nb, dx))
            z.append(m_ne @ ((p_est[0] - p_true[0]) + (p_est[1] - p_true[1])))
        fd[:, j] = (z[0] - z[1]) / (2 * eps)
    np.testing.assert_allclose(H, fd, rtol=0, atol=1e-6)
    assert np.abs(H[:, 6:9]).max() > 1.0  # the lever-arm term is exercised


def test_H_velocity_matches_truth_and_finite_difference():
    model = ErrorModel(states=21)
    tt = np.array([37.0])
    r = TURN.trajectory(tt).iloc[0]
    lat, lon = np.radians(r.lat), np.radians(r.lon)
    c_nb = rot.mat_from_quat(r[["q_w", "q_x", "q_y", "q_z"]].to_numpy(float))
    v_n = r[["VN", "VE", "VD"]].to_numpy(float)
    w_b = TURN.w_ib_b(tt)[0]
    w_ie = earth.earth_rate_n(lat)

    def v_ant(c, v, w):
        return v + c @ np.cross(w, LEVER) - np.cross(w_ie, c @ LEVER)

    # truth: d/dt (r_e + mat_eb l) = v_e + mat_eb (w_eb_b x l), resolved in NED
    m_eb = TURN.mat_eb(tt)[0]
    v_true = earth.mat_en(lat, lon).T @ (TURN.velocity_ecef(tt)[0]
                                         + m_eb @ np.cross(TURN.w_eb_b(tt)[0], LEVER))
    np.testing.assert_allclose(v_ant(c_nb, v_n, w_b), v_true, atol=1e-9)
    assert np.linalg.norm(v_true - v_n) > 0.01
    H = model.H_velocity(LEVER, c_nb, w_b, lat)
    fd = _fd_velocity_jacobian(model, v_ant, c_nb, v_n, w_b)
    np.testing.assert_allclose(H, fd, rtol=0, atol=1e-7)


def _fd_velocity_jacobian(model, fun, c_nb, v_n, w_b, eps=1e-6):
    """Central differences of ``fun(C_nb_est, v_est, w_est)`` in every state of ``model``
    (the INS uses the erroneous attitude, velocity and rate)."""
    iv, ia = model.index["vel"], model.index["att"]
    ibg, isg = model.index["gyro_bias"], model.index["gyro_scale"]
    fd = np.zeros((3, model.n))
    for j in range(model.n):
        z = []
        for s in (1, -1):
            dx = np.zeros(model.n)
            dx[j] = s * eps
            c = rot.mat_from_rotvec(-dx[ia]) @ c_nb
            z.append(fun(c, v_n + dx[iv], w_b * (1 + dx[isg]) + dx[ibg]))
        fd[:, j] = (z[0] - z[1]) / (2 * eps)
    return fd


def test_H_body_velocity_matches_truth_and_finite_difference():
    """Odometer/NHC matrix: the wheel-point body velocity of a closed-form turn, and its
    finite-difference Jacobian in velocity, attitude, gyro bias and scale factor."""
    model = ErrorModel(states=21)
    tt = np.array([37.0])
    r = TURN.trajectory(tt).iloc[0]
    lat = np.radians(r.lat)
    c_nb = rot.mat_from_quat(r[["q_w", "q_x", "q_y", "q_z"]].to_numpy(float))
    v_n = r[["VN", "VE", "VD"]].to_numpy(float)
    w_b = TURN.w_ib_b(tt)[0]
    w_ie = earth.earth_rate_n(lat)
    wheel = np.array([-1.2, 0.8, 0.9])

    def v_point(c, v, w):
        return c.T @ v + np.cross(w - c.T @ w_ie, wheel)

    # truth: body velocity of the wheel point from the closed-form ECEF motion
    m_eb = TURN.mat_eb(tt)[0]
    v_true = m_eb.T @ TURN.velocity_ecef(tt)[0] + np.cross(TURN.w_eb_b(tt)[0], wheel)
    np.testing.assert_allclose(v_point(c_nb, v_n, w_b), v_true, atol=1e-4)
    H = model.H_body_velocity(c_nb, v_n, wheel, w_b)
    ia = model.index["att"]
    fd = _fd_velocity_jacobian(model, v_point, c_nb, v_n, w_b)
    other = np.r_[0:6, 9:model.n]
    np.testing.assert_allclose(H[:, other], fd[:, other], rtol=0, atol=1e-7)
    # attitude: up to the neglected earth-rate lever-arm term |w_ie| |l| per radian
    np.testing.assert_allclose(H[:, ia], fd[:, ia], rtol=0,
                               atol=earth.RATE * np.linalg.norm(wheel))
    assert np.abs(H[:, ia]).max() > 10.0       # the attitude term (speed 50 m/s) is exercised


def test_optional_state_columns_of_H():
    """Lever-arm and latency columns of H_position / H_velocity against finite differences of
    the measurement functions (closed-form turn), misalignment column of H_velocity."""
    model = ErrorModel(states=15, misalignment=True, lever_arm=True, latency=True)
    assert model.n == 15 + 12 + 3 + 1
    t0 = 37.0
    lat = np.radians(TURN.trajectory(np.array([t0])).iloc[0].lat)
    w_ie = earth.earth_rate_n(lat)

    def state(t):
        r = TURN.trajectory(np.array([t])).iloc[0]
        c = rot.mat_from_quat(r[["q_w", "q_x", "q_y", "q_z"]].to_numpy(float))
        return r, c, r[["VN", "VE", "VD"]].to_numpy(float), TURN.w_ib_b(np.array([t]))[0]

    r0, c0, v0, w0 = state(t0)
    m_ne = earth.mat_en(np.radians(r0.lat), np.radians(r0.lon)).T

    def pos_ned(t, lever):          # antenna position at t, NED metres relative to t0's point
        r, c, _, _ = state(t)
        p = earth.lla_to_ecef(np.radians(r.lat), np.radians(r.lon), r.alt)
        p0 = earth.lla_to_ecef(np.radians(r0.lat), np.radians(r0.lon), r0.alt)
        return m_ne @ (np.asarray(p) - np.asarray(p0)) + c @ lever

    def v_ant(t, lever, w_err=np.zeros(3)):
        _, c, v, w = state(t)
        return v + c @ np.cross(w + w_err, lever) - np.cross(w_ie, c @ lever)

    tau = 0.05
    a_n = (state(t0 + 1e-3)[2] - state(t0 - 1e-3)[2]) / 2e-3
    Hr = model.H_position(LEVER, c0, v0)
    Hv = model.H_velocity(LEVER, c0, w0, lat, a_n)
    il, it = model.index["lever_arm"], model.index["latency"]
    eps = 1e-3
    for j in range(3):
        d = np.zeros(3)
        d[j] = eps
        fd_r = (pos_ned(t0, LEVER + d) - pos_ned(t0, LEVER - d)) / (2 * eps)
        fd_v = (v_ant(t0, LEVER + d) - v_ant(t0, LEVER - d)) / (2 * eps)
        np.testing.assert_allclose(Hr[:, il][:, j], fd_r, atol=1e-9)
        np.testing.assert_allclose(Hv[:, il][:, j], fd_v, atol=1e-9)
    # latency: the INS is taken at t - tau_used, the fix is the truth at t - tau_true
    fd_r = (pos_ned(t0 - (tau + eps), LEVER) - pos_ned(t0 - (tau - eps), LEVER)) / (2 * eps)
    # (H uses the IMU velocity: the antenna's differs by C (w x l), dropped at first order)
    np.testing.assert_allclose(Hr[:, it][:, 0], fd_r,
                               atol=np.linalg.norm(np.cross(w0, LEVER)) + 1e-4)
    np.testing.assert_allclose(Hv[:, it][:, 0], -a_n, atol=1e-12)
    assert np.linalg.norm(a_n) > 1.0            # the turn's centripetal acceleration
    # gyro misalignment: the INS uses the erroneous rate in the lever-arm term
    im = model.index["gyro_misalignment"]
    for k, (a, b) in enumerate(((0, 1), (0, 2), (1, 0), (1, 2), (2, 0), (2, 1))):
        e = np.zeros(3)
        e[a] = w0[b] * eps
        fd = (v_ant(t0, LEVER, e) - v_ant(t0, LEVER, -e)) / (2 * eps)
        np.testing.assert_allclose(Hv[:, im][:, k], fd, atol=1e-9)
