"""Loosely coupled INS/GNSS integration on a simulated car drive (truth: strapdown.motion)."""
import math

import numpy as np
import pandas as pd
import pytest
from scipy.stats import chi2

from strapdown.errors import InputError
from strapdown.estimation.error_model import ErrorModel, nav_state_error
from strapdown.estimation.integration import IntegrationConfig, integrate
from strapdown.imu import ImuModel, TriadErrors
from strapdown.motion.aiding import simulate_gnss
from strapdown.motion.profile import Profile
from strapdown.motion.segments import Accelerate, Cruise, Hold, Start, Turn
from strapdown import rotation as rot

D = math.radians
RATE = 200.0
# tactical / STIM300-like: gyro 1 deg/h turn-on, ARW 0.15 deg/sqrt(h); accel 0.75 mg turn-on
GYRO = dict(bias_turn_on=D(1.0) / 3600, white_noise=D(0.15) / 60, random_walk=D(0.5) / 3600 / 30)
ACC = dict(bias_turn_on=7.5e-4 * 9.80665, white_noise=0.07 / 60, random_walk=5e-4 / 30)
CFG = IntegrationConfig(sigma_pos=3.0, sigma_vel=0.3, sigma_att=(D(0.5), D(0.5), D(2.0)),
                        sigma_gyro_bias=D(3.0) / 3600, sigma_accel_bias=2e-2,
                        arw=GYRO["white_noise"], vrw=ACC["white_noise"],
                        gyro_bias_instability=GYRO["random_walk"],
                        accel_bias_instability=ACC["random_walk"], lever_arm=(1.0, 0.3, -1.2),
                        keep_covariance=True)
GNSS = {"rate": 1.0, "sigma_horizontal": 1.5, "sigma_vertical": 3.0, "sigma_velocity": 0.05,
        "lever_arm": [1.0, 0.3, -1.2]}
INIT_ERR = dict(lat=2.0 / 111e3, heading=1.0, roll=0.2, pitch=-0.2, VN=0.1)


@pytest.fixture(scope="module")
def drive():
    segs = [Hold(duration=20.0), Accelerate(speed=15.0, duration=15.0), Cruise(duration=30.0),
            Turn(angle=D(90), radius=100.0), Cruise(duration=40.0),
            Turn(angle=D(-90), radius=80.0), Accelerate(speed=20.0, duration=10.0),
            Cruise(duration=60.0), Turn(angle=D(180), radius=60.0), Cruise(duration=60.0),
            Turn(angle=D(-90), radius=100.0), Cruise(duration=60.0),
            Turn(angle=D(90), radius=100.0), Cruise(duration=100.0),
            Turn(angle=D(-180), radius=80.0), Cruise(duration=60.0)]
    prof = Profile(Start.from_deg(45.0, 7.0, 300.0, 0.0, 30.0), segs, vehicle="car")
    t = prof.t_start + np.arange(int(prof.duration * RATE)) / RATE
    inc = prof.imu_increments(t)
    ideal = (inc[["dtheta_x", "dtheta_y", "dtheta_z"]].to_numpy(),
             inc[["dv_x", "dv_y", "dv_z"]].to_numpy())
    truth = prof.trajectory(t[::20])
    pva = dict(prof.pva(t[0]))
    for k, v in INIT_ERR.items():
        pva[k] += v
    return dict(prof=prof, t=t, ideal=ideal, truth=truth, pva=pva)


def simulate(drive, seed, gnss_extra=None):
    t = drive["t"]
    imu = ImuModel(TriadErrors(**GYRO), TriadErrors(**ACC), RATE)
    g, a = imu.apply(t, *drive["ideal"], rng=np.random.default_rng(seed))
    # the bias alone: same seed, same streams, no white noise
    bias = ImuModel(TriadErrors(bias_turn_on=GYRO["bias_turn_on"],
                                random_walk=GYRO["random_walk"]),
                    TriadErrors(bias_turn_on=ACC["bias_turn_on"], random_walk=ACC["random_walk"]),
                    RATE)
    bg, ba = bias.apply(t, 0 * drive["ideal"][0], 0 * drive["ideal"][1],
                        rng=np.random.default_rng(seed))
    p = dict(GNSS, **(gnss_extra or {}))
    gnss = simulate_gnss(drive["truth"], p, np.random.default_rng(1000 + seed))
    return (t, g, a), gnss, bg * RATE, ba * RATE


def errors(drive, frame):
    """[dr_n, dv_n, phi] (n, 9) of a trajectory-like frame against the analytic truth."""
    tr = drive["prof"].trajectory(frame.index.to_numpy())
    q = frame[["q_w", "q_x", "q_y", "q_z"]].to_numpy()
    qt = tr[["q_w", "q_x", "q_y", "q_z"]].to_numpy()
    return nav_state_error(np.radians(frame["lat"].to_numpy()), np.radians(frame["lon"].to_numpy()),
                           frame["alt"].to_numpy(), frame[["VN", "VE", "VD"]].to_numpy(), q,
                           np.radians(tr["lat"].to_numpy()), np.radians(tr["lon"].to_numpy()),
                           tr["alt"].to_numpy(), tr[["VN", "VE", "VD"]].to_numpy(), qt)


@pytest.fixture(scope="module")
def nominal(drive):
    imu, gnss, bg, ba = simulate(drive, 1)
    return imu, gnss, bg, ba, integrate(imu, gnss, drive["pva"], CFG)


def test_accuracy_and_heading(drive, nominal):
    _, gnss, _, _, res = nominal
    e = errors(drive, res.epochs)
    late = res.epochs.index.to_numpy() > 60.0
    rms_h = np.sqrt(np.mean(np.sum(e[late, :2] ** 2, axis=1)))
    assert rms_h < 1.0, rms_h                  # GNSS alone: 1.5 m per axis (2.1 m horizontal)
    assert np.sqrt(np.mean(e[late, 3:5] ** 2)) < 0.05
    # heading (phi_D) settles from the 1 deg initial error: observable in the turns
    assert abs(np.degrees(e[-1, 8])) < 0.1
    assert np.degrees(res.sigma["att_d"].iloc[-1]) < 0.1
    assert np.degrees(res.sigma["att_d"].iloc[0]) > 1.0
    # tilt: inside 3 sigma throughout, small at the end
    assert np.mean(np.abs(e[late, 6:8]) < 3 * res.sigma[["att_n", "att_e"]].to_numpy()[late]) > 0.95
    assert np.all(np.abs(np.degrees(e[-1, 6:8])) < 0.03)
    # outputs present
    assert len(res.innovations) == 2 * len(gnss)
    assert len(res.trajectory) == (len(drive["t"]) - 1) // CFG.coning_samples
    assert res.rejected.empty or len(res.rejected) < 0.01 * len(res.innovations)


def test_nees_monte_carlo(drive):
    nees = []
    for seed in range(10):
        imu, gnss, _, _, = simulate(drive, 10 + seed)[:3] + (None,)
        res = integrate(imu, gnss, drive["pva"], CFG)
        e = errors(drive, res.epochs)
        P = res.covariance[:, :9, :9]
        nees.append(np.einsum("ki,kij,kj->k", e, np.linalg.inv(P), e))
    nees = np.array(nees)[:, 30:]                    # (seeds, epochs)
    avg = nees.mean(axis=0)                          # averaged over 10 runs: chi2(90) / 10
    lo, hi = chi2.ppf([0.005, 0.995], 90) / 10
    inside = np.mean((avg > lo) & (avg < hi))
    assert inside > 0.9, (inside, avg.mean())
    assert 0.7 * 9 < avg.mean() < 1.3 * 9, avg.mean()


def test_nis_monte_carlo(drive):
    """GNSS position and velocity NIS averaged over 10 seeds inside chi2(30)/10 bounds."""
    nis = {"gnss_pos": [], "gnss_vel": []}
    for seed in range(10):
        imu, gnss = simulate(drive, 10 + seed)[:2]
        inn = integrate(imu, gnss, drive["pva"], CFG).innovations
        for k in nis:
            nis[k].append(inn.loc[inn["type"] == k, "nis"].to_numpy()[30:])
    lo, hi = chi2.ppf([0.005, 0.995], 30) / 10
    for k, v in nis.items():
        avg = np.array(v).mean(axis=0)
        assert np.mean((avg > lo) & (avg < hi)) > 0.95, k
        assert 0.85 * 3 < avg.mean() < 1.15 * 3, (k, avg.mean())


def test_21_states_scale_factors_converge_and_nees(drive):
    """21 states, IMU with random scale factors (drawn per seed with the filter's initial σ,
    1000 ppm): all scale-factor estimates lie within 3σ of the truth, and those the drive
    excites (gyro z, in the turns) are really estimated (σ shrinks);
    the navigation NEES averaged over 6 seeds is chi2(9)-consistent."""
    cfg = IntegrationConfig(**{**CFG.__dict__, "states": 21})
    t = drive["t"]
    nees, hits = [], []
    for seed in range(6):
        rng = np.random.default_rng(100 + seed)
        sg, sa = 1e-3 * rng.standard_normal(3), 1e-3 * rng.standard_normal(3)
        imu = ImuModel(TriadErrors(**GYRO, scale_factor=sg), TriadErrors(**ACC, scale_factor=sa),
                       RATE)
        g, a = imu.apply(t, *drive["ideal"], rng=np.random.default_rng(seed))
        gnss = simulate_gnss(drive["truth"], GNSS, np.random.default_rng(1000 + seed))
        res = integrate((t, g, a), gnss, drive["pva"], cfg)
        e = errors(drive, res.epochs)[30:]
        nees.append(np.einsum("ki,kij,kj->k", e, np.linalg.inv(res.covariance[30:, :9, :9]), e))
        est, sig = res.sensor_errors.iloc[-1], res.sigma.iloc[-1]
        for i, ax in enumerate("xyz"):
            hits += [abs(est[f"sg_{ax}"] - sg[i]) < 3 * sig[f"sg_{ax}"],
                     abs(est[f"sa_{ax}"] - sa[i]) < 3 * sig[f"sa_{ax}"]]
        for name in ("sg_z",):      # excited by the turns (level drive: sa_z ~ ba_z, inseparable)
            assert sig[name] < 0.5 * cfg.sigma_gyro_scale, (name, sig[name])
    assert np.mean(hits) >= 34 / 36
    avg = np.array(nees).mean(axis=0)
    lo, hi = chi2.ppf([0.005, 0.995], 54) / 6
    assert np.mean((avg > lo) & (avg < hi)) > 0.9
    assert 0.7 * 9 < avg.mean() < 1.3 * 9, avg.mean()


def test_bias_estimates_converge(drive, nominal):
    _, _, bg, ba, res = nominal
    est = res.sensor_errors.iloc[-1]
    sig = res.sigma.iloc[-1]
    true_g, true_a = bg[-1], ba[-1]
    for i, ax in enumerate("xyz"):
        assert abs(est[f"bg_{ax}"] - true_g[i]) < 3 * sig[f"bg_{ax}"], ax
        assert abs(est[f"ba_{ax}"] - true_a[i]) < 3 * sig[f"ba_{ax}"], ax
    # and they are actually estimated (σ well below the initial σ)
    assert sig["ba_z"] < 0.05 * CFG.sigma_accel_bias
    assert sig["bg_z"] < 0.5 * CFG.sigma_gyro_bias


def test_jumps_rejected_and_reported(drive, nominal):
    imu, gnss0, _, _, res0 = nominal
    jumps = [100.0, 200.0, 300.0, 400.0, 500.0]
    _, gnss, _, _ = simulate(drive, 1, {"outliers": {"epochs": jumps, "magnitude": 50.0}})
    res = integrate(imu, gnss, drive["pva"], CFG)
    rej = res.rejected[res.rejected["type"] == "gnss_pos"]
    assert set(jumps) <= set(rej["t"])
    assert np.all(rej.set_index("t").loc[jumps, "nis"] > 100)
    assert len(res.rejected) == len(res0.rejected) + len(jumps)
    # unaffected: the same as the clean run up to the effect of the velocity update that
    # follows a rejected (instead of an accepted) position update at those epochs
    d = errors(drive, res.epochs)[:, :3] - errors(drive, res0.epochs)[:, :3]
    assert np.max(np.abs(d)) < 0.2


def test_outage_within_3_sigma(drive, nominal):
    imu, _, _, _, res0 = nominal
    _, gnss, _, _ = simulate(drive, 1, {"outages": [[300.5, 360.5]]})
    res = integrate(imu, gnss, drive["pva"], CFG)
    assert not np.any((gnss.index > 300.5) & (gnss.index < 360.5))
    e_free = errors(drive, res.trajectory.loc[359.0:361.0])[:, :2]
    e_ref = errors(drive, res0.epochs.loc[200.0:300.0])[:, :2]
    grown = np.max(np.hypot(e_free[:, 0], e_free[:, 1]))
    assert grown > 2 * np.max(np.hypot(e_ref[:, 0], e_ref[:, 1]))   # the error grows ...
    inn = res.innovations
    first = inn[(inn["t"] == 361.0) & (inn["type"] == "gnss_pos")].iloc[0]
    assert first["accepted"]
    # ... but stays inside the predicted 3 sigma (innovation sigma includes R)
    assert abs(first["nnu_1"]) < 3 and abs(first["nnu_2"]) < 3
    sig_prior = np.hypot(first["s_1"], first["s_2"])
    assert grown < 3 * sig_prior
    assert sig_prior > 1.5 * np.hypot(1.5, 1.5)


@pytest.mark.parametrize("case", ["span", "order", "sigma0", "nan", "column"])
def test_bad_gnss_input(drive, nominal, case):
    imu, gnss, _, _, _ = nominal
    g = gnss.iloc[:20].copy()
    if case == "span":
        g.index = g.index.to_numpy() + drive["t"][-1]
        match = "outside the IMU time span"
    elif case == "order":
        idx = g.index.to_numpy().copy()
        idx[5], idx[6] = idx[6], idx[5]
        g.index = pd.Index(idx, name="t")
        match = "out of order"
    elif case == "sigma0":
        g.iloc[7, g.columns.get_loc("sigma_e")] = 0.0
        match = "sigma"
    elif case == "nan":
        g.iloc[7, g.columns.get_loc("lat")] = np.nan
        match = "not finite"
    else:
        g = g.drop(columns="sigma_n")
        match = "misses"
    with pytest.raises(InputError, match=match) as exc:
        integrate(imu, g, drive["pva"], CFG)
    if case in ("order", "sigma0", "nan"):
        assert exc.value.row in (6, 7)


def test_covariance_repair_is_reported_not_silent(drive, nominal):
    """GNSS σ of 1 nm (a units mistake), no gate: the adaptive filter's covariance loses
    positive definiteness. Either each repair is counted in ``diagnostics``, one
    RuntimeWarning says so and the solution stays finite, or — where the adaptation has
    inflated Q past float range (it depends on the BLAS: seen on a fresh CI machine, and
    here with σ = 10 µm) — FilterDivergenceError says where; never a silent NaN solution."""
    from strapdown.estimation.filters import FilterDivergenceError
    imu, gnss, _, _, _ = nominal
    g = gnss.loc[:99.0].copy()
    g[["sigma_n", "sigma_e", "sigma_d", "sigma_vn", "sigma_ve", "sigma_vd"]] = 1e-9
    imu = tuple(x[:100 * int(RATE)] for x in imu)
    cfg = IntegrationConfig(**{**CFG.__dict__, "filter": "adaptive", "gate_probability": None})
    import warnings
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        try:
            res = integrate(imu, g, drive["pva"], cfg)
        except FilterDivergenceError as exc:
            res = None
            assert "non-finite" in str(exc) and "AdaptiveKalmanFilter" in str(exc)
    if res is not None:
        assert len([w for w in rec if "covariance repair" in str(w.message)]) == 1
        assert res.diagnostics["covariance_repairs"] > 10
        assert np.isfinite(res.epochs.to_numpy()).all()
    clean = integrate(imu, gnss.loc[:99.0], drive["pva"], CFG)
    assert clean.diagnostics["covariance_repairs"] == 0 and not clean.diagnostics["warnings"]


@pytest.mark.parametrize("kw", [dict(filter="sequential"), dict(filter="adaptive"),
                                dict(filter="jazwinski"),
                                dict(states=21, dt_cov=0.05),
                                dict(feedback="open")])
def test_other_filters_run(drive, nominal, kw):
    imu, gnss, _, _, _ = nominal
    n = 200 * int(RATE)          # first 200 s
    imu = tuple(x[:n] for x in imu)
    cfg = IntegrationConfig(**{**CFG.__dict__, **kw})
    res = integrate(imu, gnss.loc[: drive["t"][n - 1]], drive["pva"], cfg)
    e = errors(drive, res.epochs)
    assert np.sqrt(np.mean(np.sum(e[60:, :2] ** 2, axis=1))) < 1.5


def test_set_membership_bounds_contain_the_error(drive, nominal):
    """Set-membership integration over the whole drive: the true navigation error lies
    inside the projected bound (semi-axis) of every state at every epoch, and the centre
    is a usable estimate (the weighted-trace criterion keeps the attitude bounds finite:
    with the plain trace the heading bound grew to hundreds of degrees)."""
    imu, gnss, _, _, _ = nominal
    res = integrate(imu, gnss, drive["pva"],
                    IntegrationConfig(**{**CFG.__dict__, "filter": "set-membership"}))
    e = errors(drive, res.epochs)
    bound = res.sigma.to_numpy()[:, :9]
    assert np.all(np.abs(e) <= bound)
    assert np.degrees(np.sqrt(np.mean(e[60:, 8] ** 2))) < 1.0
    assert np.degrees(bound[-1, 8]) < 15.0
    assert np.sqrt(np.mean(np.sum(e[60:, :2] ** 2, axis=1))) < 1.5


def test_smoother_beats_filter_and_bridges_outage(drive):
    """RTS smoothing (closed loop): smaller errors overall, much smaller inside a GNSS outage.

    Barometric heights continue through the outage (0.5 m σ on the true height), so the
    outage has epochs at which the filtered (free-inertial horizontal) and smoothed errors
    are compared; the analytic truth of the profile is the reference.
    """
    imu, gnss, _, _ = simulate(drive, 2, {"outages": [[300.5, 360.5]]})
    n = 420 * int(RATE)
    imu = tuple(x[:n] for x in imu)
    gnss = gnss.loc[: drive["t"][n - 1]]
    tb = np.arange(1.0, drive["t"][n - 1], 1.0) + 0.5
    tr = drive["prof"].trajectory(tb)
    rng = np.random.default_rng(7)
    baro = pd.DataFrame({"alt": tr["alt"].to_numpy() + 0.5 * rng.standard_normal(len(tb)),
                         "sigma_alt": 0.5}, index=pd.Index(tb, name="t"))
    cfg = IntegrationConfig(**{**CFG.__dict__, "smooth": True})
    res = integrate(imu, gnss, drive["pva"], cfg, baro=baro)
    assert integrate(imu, gnss, drive["pva"], CFG, baro=baro).smoothed is None
    sm = res.smoothed
    filt = res.epochs[~res.epochs.index.duplicated(keep="last")]
    assert len(sm) == len(filt) == len(np.unique(np.r_[gnss.index, tb]))
    e_f, e_s = errors(drive, filt), errors(drive, sm)
    t = sm.index.to_numpy()
    late, out = t > 60.0, (t > 300.5) & (t < 360.5)
    assert out.sum() == 59
    rms = lambda e: np.sqrt(np.mean(np.sum(e ** 2, axis=1)))
    for sl in (slice(0, 2), slice(3, 5), slice(6, 9)):          # horizontal pos, vel, attitude
        assert rms(e_s[late, sl]) <= rms(e_f[late, sl]), sl
    h_f, h_s = rms(e_f[out, :2]), rms(e_s[out, :2])
    assert h_f > 3.0                                 # free inertial drift in the outage
    assert h_s < 0.3 * h_f, (h_s, h_f)
    # smoothed σ below the filtered σ, and the smoothed errors consistent with it
    sig_f = res.sigma[~res.sigma.index.duplicated(keep="last")]
    assert np.all(sm["sigma_pos_n"].to_numpy()[out] < sig_f["pos_n"].to_numpy()[out])
    assert np.mean(np.abs(e_s[late, 0]) < 3 * sm["sigma_pos_n"].to_numpy()[late]) > 0.95
    assert np.mean(np.abs(e_s[late, 1]) < 3 * sm["sigma_pos_e"].to_numpy()[late]) > 0.95


def test_adaptive_filters_recover_from_too_small_process_noise(drive, nominal):
    """Process noise 100x too small (densities / 10) on the manoeuvring drive.

    The plain KF becomes overconfident (development run: velocity inside 3σ 71-78 %,
    attitude 34-55 %, mean NEES 153 for 9 dof); the adaptive filter (excess K (Ĉ_ν - S) Kᵀ) and
    Jazwinski (q̂ on G = Q_k^(1/2)) stay consistent (adaptive 98.9 % inside 3σ, NEES 5.7;
    Jazwinski 99.6 %, NEES 6.1) at the accuracy of the tuned KF (adaptive).
    Truth: the analytic trajectory of the profile.
    """
    imu, gnss, _, _, _ = nominal
    small = dict(arw=CFG.arw / 10, vrw=CFG.vrw / 10,
                 gyro_bias_instability=CFG.gyro_bias_instability / 10,
                 accel_bias_instability=CFG.accel_bias_instability / 10)
    stats = {}
    for f in ("kf", "adaptive", "jazwinski"):
        res = integrate(imu, gnss, drive["pva"], IntegrationConfig(**{**CFG.__dict__, **small,
                                                                      "filter": f}))
        e = errors(drive, res.epochs)
        late = res.epochs.index.to_numpy() > 60.0
        inside = np.mean(np.abs(e[late]) < 3 * res.sigma.to_numpy()[late, :9], axis=0)
        P = res.covariance[late, :9, :9]
        nees = np.einsum("ki,kij,kj->k", e[late], np.linalg.inv(P), e[late]).mean()
        rms_h = np.sqrt(np.mean(np.sum(e[late, :2] ** 2, axis=1)))
        stats[f] = (inside, nees, rms_h)
    inside, nees, _ = stats["kf"]
    assert inside[6:9].min() < 0.7 and inside[3:6].min() < 0.85, inside
    assert nees > 50, nees                                 # chi2(9) mean 9
    for f in ("adaptive", "jazwinski"):
        inside, nees, rms_h = stats[f]
        assert inside.min() > 0.97, (f, inside)
        assert 3.0 < nees < 15.0, (f, nees)
        assert rms_h < 1.0, (f, rms_h)


def _nav_row(k=0):
    q = rot.quat_from_rph(0.1 + 0.01 * k, -0.2, 2.0 + 0.05 * k)
    return np.r_[0, 0.7 + 1e-4 * k, 0.2, 500.0, 30.0, -20.0, 2.0, q]


@pytest.mark.parametrize("n, tau", [(15, 0.0), (21, 0.0), (15, 300.0), (21, 50.0)])
def test_propagation_kernel_matches_dense_numpy(n, tau):
    """Block kernel vs the dense recursion in numpy with ErrorModel.F (module notes)."""
    from strapdown.estimation._propagation_kernels import _propagate_nb
    rng = np.random.default_rng(n)
    K, T = 30, 0.05
    rows = np.array([_nav_row(k) for k in range(K)])
    f, w = rng.normal(0, 3, (K, 3)), rng.normal(0, 0.1, (K, 3))
    qd = rng.uniform(1e-8, 1e-6, n)
    L = rng.normal(size=(n, n))
    Q0 = L @ L.T * 1e-4
    Phi, Q = np.eye(n), Q0.copy()
    _propagate_nb(rows, f, w, np.full(K, T), qd, n, -1, tau, tau, Phi, Q, True)
    Q_only = Q0.copy()          # covariance-only mode: same Q, Phi left alone
    Phi_unused = np.eye(n)
    _propagate_nb(rows, f, w, np.full(K, T), qd, n, -1, tau, tau, Phi_unused, Q_only, False)
    np.testing.assert_array_equal(Q_only, Q)
    np.testing.assert_array_equal(Phi_unused, np.eye(n))
    mdl = "gauss_markov" if tau else "random_walk"
    em = ErrorModel(n, mdl, mdl, tau or None)
    Pr, Qr = np.eye(n), Q0.copy()
    for k in range(K):
        A = em.F(rows[k], f[k], w[k]) * T
        Ph = np.eye(n) + A + A @ A / 2
        Qr = Ph @ (Qr + np.diag(qd) * T / 2) @ Ph.T + np.diag(qd) * T / 2
        Pr = Ph @ Pr
    np.testing.assert_allclose(Phi, Pr, rtol=0, atol=1e-12 * np.abs(Pr).max())
    np.testing.assert_allclose(Q, Qr, rtol=0, atol=1e-12 * np.abs(Qr).max())


@pytest.mark.parametrize("n", [15, 21])
def test_measurement_kernel_matches_error_model(n):
    from strapdown.estimation._integration_kernels import _gnss_meas_nb
    from strapdown.earth import radii_of_curvature
    s = _nav_row(3)
    lever, w = np.array([1.0, 0.3, -1.2]), np.array([0.01, -0.02, 0.3])
    gn = np.array([0.7 + 2e-6, 0.2 - 1e-6, 497.0, 29.9, -20.2, 2.1])
    dt = 0.003
    zr, Hr, zv, Hv = _gnss_meas_nb(s, lever, w, gn, dt, n, n, True)
    em = ErrorModel(n)
    C = rot.mat_from_quat(s[7:11])
    np.testing.assert_allclose(Hr, em.H_position(lever, C), atol=1e-14)
    np.testing.assert_allclose(Hv, em.H_velocity(lever, C, w, s[1]), atol=1e-14)
    r_m, r_n = radii_of_curvature(s[1])
    exp_r = np.array([(s[1] - gn[0]) * (r_m + s[3]), (s[2] - gn[1]) * (r_n + s[3]) * np.cos(s[1]),
                      gn[2] - s[3]]) + C @ lever + s[4:7] * dt
    w_ie = 7.292115e-5 * np.array([np.cos(s[1]), 0, -np.sin(s[1])])
    exp_v = s[4:7] + C @ np.cross(w, lever) - np.cross(w_ie, C @ lever) - gn[3:]
    np.testing.assert_allclose(zr, exp_r, atol=1e-9)
    np.testing.assert_allclose(zv, exp_v, atol=1e-12)


def test_kf_update_kernel():
    from strapdown.estimation._integration_kernels import _kf_update_nb
    from strapdown.estimation.filters import KalmanFilter
    # scalar closed form: x = 0, P = p, z = H x + v: K = p/(p+r), P+ = p r/(p+r)
    x, P = np.zeros(1), np.array([[4.0]])
    nu, S = np.empty(1), np.empty((1, 1))
    st, nis = _kf_update_nb(x, P, np.array([2.0]), np.array([[1.0]]), np.array([[1.0]]), -1.0,
                            nu, S)
    assert st == 1 and nis == pytest.approx(4.0 / 5.0)
    assert x[0] == pytest.approx(1.6) and P[0, 0] == pytest.approx(0.8)
    # gate: NIS 4/5 > 0.5 -> rejected, nothing changes
    x, P = np.zeros(1), np.array([[4.0]])
    st, _ = _kf_update_nb(x, P, np.array([2.0]), np.array([[1.0]]), np.array([[1.0]]), 0.5, nu, S)
    assert st == 0 and x[0] == 0.0 and P[0, 0] == 4.0
    # random 15-state case vs the (independently tested) KalmanFilter
    rng = np.random.default_rng(3)
    L = rng.normal(size=(15, 15))
    P0 = L @ L.T + np.eye(15)
    H = rng.normal(size=(3, 15))
    R = np.diag([1.0, 2.0, 0.5])
    z, x0 = rng.normal(size=3), rng.normal(size=15)
    kf = KalmanFilter(x0, P0)
    rec = kf.update(z, H, R)
    x, P, nu, S = x0.copy(), P0.copy(), np.empty(3), np.empty((3, 3))
    st, nis = _kf_update_nb(x, P, z, H, R, -1.0, nu, S)
    assert st == 1 and nis == pytest.approx(rec.nis)
    np.testing.assert_allclose(x, kf.x, atol=1e-10)
    np.testing.assert_allclose(P, kf.P, atol=1e-10)
    np.testing.assert_allclose(S, rec.S, atol=1e-10)


def test_fast_correction_matches_error_model():
    from strapdown.estimation.pipeline import correct_navigator as _correct_navigator
    from strapdown.mechanization.navigator import Navigator, NavigatorConfig
    pva = dict(lat=45.0, lon=7.0, alt=300.0, VN=10.0, VE=-3.0, VD=0.1, roll=1.0, pitch=-2.0,
               heading=30.0)
    dx = np.r_[1.5, -2.0, 0.7, 0.1, -0.05, 0.02, 1e-3, -2e-3, 5e-3, np.zeros(6)]
    navs = []
    for _ in range(2):
        nav = Navigator(pva, NavigatorConfig(coning_samples=2))
        nav.process_arrays(np.array([0.0, 0.01, 0.02]), np.full((3, 3), 1e-5),
                           np.tile([0.0, 0.0, -0.098], (3, 1)))
        navs.append(nav)
    ErrorModel(15).correct_navigator(navs[0], dx)
    _correct_navigator(navs[1], dx)
    np.testing.assert_allclose(navs[1]._state, navs[0]._state, rtol=1e-13, atol=1e-15)


# ----------------------------------------------------------------------------- vehicle aids
@pytest.fixture(scope="module")
def long_outage(drive, nominal):
    """GNSS removed over 150-330 s (turns, cruise); odometer 10 Hz from the truth."""
    from strapdown.motion.aiding import simulate_odometer
    imu, gnss, _, _, _ = nominal
    odo = simulate_odometer(drive["truth"], {"rate": 10.0, "sigma": 0.05},
                            np.random.default_rng(5))
    return imu, gnss[(gnss.index <= 150.0) | (gnss.index >= 330.0)], odo


def _outage_end(drive, res):
    """Horizontal error and σ at the last solution before GNSS returns (t = 330 s)."""
    e = errors(drive, res.trajectory.loc[325.0:329.99])[-1]
    sig = res.sigma.loc[:329.99].iloc[-1]
    return math.hypot(e[0], e[1]), e, sig


def test_nhc_and_odometer_bound_outage_drift(drive, long_outage):
    """A 180 s outage with turns: a tactical INS alone drifts tens of metres; the
    non-holonomic constraint (truth: the simulated car has no lateral or vertical body
    velocity) removes most of it, the odometer the along-track part; the errors stay
    inside the filter's 3σ."""
    imu, gnss, odo = long_outage
    free, _, _ = _outage_end(drive, integrate(imu, gnss, drive["pva"], CFG))
    nhc_cfg = IntegrationConfig(**{**CFG.__dict__, "nhc": True})
    res_nhc = integrate(imu, gnss, drive["pva"], nhc_cfg)
    res_odo = integrate(imu, gnss, drive["pva"], nhc_cfg, odometer=odo)
    h_nhc, _, _ = _outage_end(drive, res_nhc)
    h_odo, e, sig = _outage_end(drive, res_odo)
    assert free > 10.0
    assert h_nhc < 0.3 * free
    assert h_odo < 1.5 and h_odo < 0.5 * h_nhc
    assert abs(e[0]) < 3 * sig["pos_n"] and abs(e[1]) < 3 * sig["pos_e"]
    inn = res_odo.innovations
    assert {"nhc", "odometer"} <= set(inn["type"])
    assert inn.loc[inn["type"] == "odometer", "accepted"].all()
    n_nhc = inn["type"].eq("nhc").sum()
    assert n_nhc == int(drive["t"][-1] / nhc_cfg.nhc_interval)
    # normalized innovations of the body-velocity updates are ~ unit (consistent H and R)
    nnu = inn.loc[inn["type"] == "odometer", "nnu_1"]
    assert 0.5 < nnu.std() < 2.0


def test_zupt_holds_stationary_ins():
    """Stationary 300 s, no GNSS: zero-velocity updates at 10 Hz keep the position (free
    inertial: hundreds of metres from 1 mg); tilt becomes observable, heading does not."""
    from strapdown.motion.analytic import Stationary
    motion = Stationary.from_deg(45.0, 7.0, 300.0, 1.0, -2.0, 30.0)
    t = np.arange(300 * int(RATE) + 1) / RATE
    inc = motion.imu_increments(t)
    imu = ImuModel(TriadErrors(**GYRO), TriadErrors(**ACC), RATE)
    g, a = imu.apply(t, inc[["dtheta_x", "dtheta_y", "dtheta_z"]].to_numpy(),
                     inc[["dv_x", "dv_y", "dv_z"]].to_numpy(), rng=np.random.default_rng(3))
    pva = dict(motion.pva(t[0]))
    zupt = pd.DataFrame(index=pd.Index(np.arange(1, 3000) / 10.0, name="t"))
    res = integrate((t, g, a), None, pva, CFG, zupt=zupt)
    free = integrate((t, g, a), None, pva, CFG)
    tr = motion.trajectory(res.epochs.index.to_numpy())
    e_free = np.radians(free.trajectory["lat"].iloc[-1] - tr["lat"].iloc[-1]) * 6.37e6
    dn = np.radians(res.epochs["lat"].to_numpy() - tr["lat"].to_numpy()) * 6.37e6
    assert abs(e_free) > 20.0 and np.max(np.abs(dn)) < 0.5
    v = res.epochs[["VN", "VE", "VD"]].to_numpy()
    assert np.all(np.abs(v[-100:]) < 3 * res.sigma[["vel_n", "vel_e", "vel_d"]].to_numpy()[-100:])
    # tilt and horizontal accelerometer bias are inseparable at rest (only g phi + b_a is
    # seen): the tilt σ falls to 1 / sqrt(1/σ_phi0² + g²/σ_ba0²), not to zero; the heading
    # σ stays (no horizontal force: the heading error is unobservable)
    s_end = res.sigma.iloc[-1]
    floor = 1.0 / math.sqrt(1.0 / CFG.sigma_att[0] ** 2 + 9.806 ** 2 / CFG.sigma_accel_bias ** 2)
    assert s_end["att_n"] == pytest.approx(floor, rel=0.05)
    assert s_end["att_e"] == pytest.approx(floor, rel=0.05)
    assert s_end["att_d"] > 0.9 * CFG.sigma_att[2]
    assert res.innovations["accepted"].all() and set(res.innovations["type"]) == {"zupt"}


@pytest.mark.parametrize("which", ["odometer_nan", "zupt_span", "odometer_sigma"])
def test_bad_vehicle_aid_input(drive, long_outage, which):
    imu, gnss, odo = long_outage
    kw = {}
    if which == "odometer_nan":
        o = odo.copy()
        o.iloc[12, o.columns.get_loc("speed")] = np.nan
        kw, match, col = dict(odometer=o), "not finite", "speed"
    elif which == "odometer_sigma":
        o = odo.copy()
        o.iloc[12, o.columns.get_loc("sigma_speed")] = -1.0
        kw, match, col = dict(odometer=o), "sigma", "sigma_speed"
    else:
        kw = dict(zupt=pd.DataFrame(index=pd.Index([1.0, drive["t"][-1] + 5.0], name="t")))
        match, col = "outside the IMU time span", "t"
    with pytest.raises(InputError, match=match) as exc:
        integrate(imu, gnss, drive["pva"], CFG, **kw)
    assert exc.value.column == col
    with pytest.raises(ValueError, match="nhc_sigma"):
        IntegrationConfig(nhc=True, nhc_sigma=0.0)


# ----------------------------------------------------------------------------- optional states
def _final(res, names):
    return res.sensor_errors.iloc[-1][names].to_numpy(), res.sigma.iloc[-1][names].to_numpy()


def test_lever_arm_error_estimated(drive, nominal):
    """The filter is given a lever arm 0.4-0.5 m off per axis: with the lever-arm states the
    error is estimated (truth: the simulated antenna offset) within 3σ, σ well below the
    initial 0.5 m in the horizontal axes excited by the turns, and the solution is better."""
    imu, gnss, _, _, _ = nominal
    wrong = (0.6, 0.8, -0.8)                      # truth (1.0, 0.3, -1.2)
    base = dict(CFG.__dict__, lever_arm=wrong)
    off = integrate(imu, gnss, drive["pva"], IntegrationConfig(**base))
    on = integrate(imu, gnss, drive["pva"], IntegrationConfig(
        **{**base, "estimate_lever_arm": True, "sigma_lever_arm": 0.5}))
    est, sig = _final(on, ["dl_x", "dl_y", "dl_z"])
    true = np.asarray(wrong) - np.asarray(GNSS["lever_arm"])      # error: used minus true
    assert np.all(np.abs(est - true) < 3 * sig), (est, true, sig)
    assert sig[0] < 0.25 and sig[1] < 0.25
    rms = [np.sqrt(np.mean(np.sum(errors(drive, r.epochs)[60:, :2] ** 2, axis=1)))
           for r in (off, on)]
    assert rms[1] < 0.8 * rms[0], rms


def test_latency_estimated(drive):
    """GNSS fixes tagged 80 ms late (stale-tag model): the latency state finds it."""
    imu, _, _, _ = simulate(drive, 4)
    _, gnss, _, _ = simulate(drive, 4, {"latency": 0.08, "time_tag": "reception"})
    gnss = gnss[gnss.index <= drive["t"][-1]]
    res = integrate(imu, gnss, drive["pva"], IntegrationConfig(
        **{**CFG.__dict__, "estimate_latency": True, "sigma_latency": 0.1}))
    est, sig = _final(res, ["dtau"])
    assert abs(est[0] - (0.0 - 0.08)) < 3 * sig[0] and sig[0] < 0.02, (est, sig)  # used - true


def test_misalignment_states(drive):
    """IMU with 0.5-1 mrad axis couplings, 12 misalignment states: all estimates within 3σ
    of the simulated couplings (>= 22 of 24 over two seeds), and the navigation error stays
    consistent (NEES)."""
    t = drive["t"]
    cfg = IntegrationConfig(**{**CFG.__dict__, "misalignment": True, "sigma_misalignment": 1e-3})
    hits, nees = [], []
    for seed in (0, 1):
        rng = np.random.default_rng(200 + seed)
        mg, ma = 7e-4 * rng.standard_normal(6), 7e-4 * rng.standard_normal(6)

        def cc(m):
            M = np.zeros((3, 3))
            M[0, 1], M[0, 2], M[1, 0], M[1, 2], M[2, 0], M[2, 1] = m
            return M

        imu = ImuModel(TriadErrors(**GYRO, cross_coupling=cc(mg)),
                       TriadErrors(**ACC, cross_coupling=cc(ma)), RATE)
        g, a = imu.apply(t, *drive["ideal"], rng=np.random.default_rng(seed))
        gnss = simulate_gnss(drive["truth"], GNSS, np.random.default_rng(1000 + seed))
        res = integrate((t, g, a), gnss, drive["pva"], cfg)
        names = [f"m{s}_{p}" for s in "ga" for p in ("xy", "xz", "yx", "yz", "zx", "zy")]
        est, sig = _final(res, names)
        hits += list(np.abs(est - np.r_[mg, ma]) < 3 * sig)
        e = errors(drive, res.epochs)[30:]
        nees.append(np.einsum("ki,kij,kj->k", e, np.linalg.inv(res.covariance[30:, :9, :9]),
                              e).mean())
    assert np.sum(hits) >= 22, hits
    assert all(4.0 < v < 15.0 for v in nees), nees


def test_covariance_history_only_when_asked(drive, nominal):
    imu, gnss, _, _, res = nominal
    n = 60 * int(RATE)
    short = tuple(x[:n] for x in imu)
    lean = integrate(short, gnss.loc[:59.0], drive["pva"],
                     IntegrationConfig(**{**CFG.__dict__, "keep_covariance": False}))
    full = integrate(short, gnss.loc[:59.0], drive["pva"], CFG)
    assert lean.covariance is None and full.covariance.shape == (len(full.sigma), 15, 15)
    pd.testing.assert_frame_equal(lean.sigma, full.sigma)
    np.testing.assert_array_equal(np.sqrt(np.diagonal(full.covariance, axis1=1, axis2=2)),
                                  full.sigma.to_numpy())


def test_nhc_needs_the_mounting_and_it_is_estimated(drive, nominal):
    """IMU mounted pitched 1.0 deg and yawed 0.5 deg in the car (increments and attitude
    rotated by the known mat_bv): estimate_mounting recovers it from a GNSS-only solution;
    with it the NHC bridges a 180 s outage, with the mounting left at zero it corrupts the
    vertical channel (it claims a vertical velocity of 1 deg x speed that is not there)."""
    from strapdown.estimation.vehicle import estimate_mounting
    mount = (0.0, D(1.0), D(0.5))
    mat_bv = rot.mat_from_rph(*mount)
    imu, gnss, _, _, _ = nominal
    t, g, a = imu
    imu_m = (t, g @ mat_bv.T, a @ mat_bv.T)
    pva = dict(drive["pva"])
    q = rot.quat_mult(rot.quat_from_rph(*np.radians([pva["roll"], pva["pitch"], pva["heading"]])),
                      rot.quat_from_mat(mat_bv.T))
    pva["roll"], pva["pitch"], pva["heading"] = np.degrees(rot.rph_from_quat(q))
    est = estimate_mounting(integrate(imu_m, gnss, pva, CFG).epochs)
    np.testing.assert_allclose(est[1:], mount[1:], atol=D(0.05))
    g_out = gnss[(gnss.index <= 150.0) | (gnss.index >= 330.0)]
    res = {}
    for label, m in (("right", est), ("zero", (0.0, 0.0, 0.0))):
        cfg = IntegrationConfig(**{**CFG.__dict__, "nhc": True, "vehicle_mounting": m})
        res[label] = integrate(imu_m, g_out, pva, cfg)
    h_right, e_right, sig = _outage_end(drive, _body_to_vehicle(res["right"], mat_bv))
    h_zero, e_zero, _ = _outage_end(drive, _body_to_vehicle(res["zero"], mat_bv))
    assert h_right < 5.0 and abs(e_right[2]) < 3 * sig["pos_d"]
    assert abs(e_zero[2]) > 3 * abs(e_right[2]) and h_zero > h_right


def _body_to_vehicle(res, mat_bv):
    """The result with its attitude turned back to the vehicle axes (truth: the car's)."""
    tr = res.trajectory.copy()
    q = rot.quat_mult(tr[["q_w", "q_x", "q_y", "q_z"]].to_numpy(), rot.quat_from_mat(mat_bv))
    tr[["q_w", "q_x", "q_y", "q_z"]] = q
    return type(res)(**{**res.__dict__, "trajectory": tr})
