"""Autonomous compensation of platform-INS errors from the precession angles (thesis sec. 3.1)."""

import numpy as np
import pytest
from matplotlib.figure import Figure
from scipy.linalg import expm

from strapdown import earth
from strapdown.analysis import autonomous as au

LAT = np.radians(50.0)
DRIFTS = np.array([0.01, -0.008, 0.012]) * au.DEG_H
BIASES = (3e-4, -2e-4)
P0 = np.array(au.NoiseModel().p0_sigma)
IDX = {n: k for k, n in enumerate(au.STATE_NAMES)}


def _study(seed, q_scale=1.0, filters=("kf", "jazwinski")):
    return au.autonomous_compensation_study(LAT, 6 * 3600.0, 10.0, DRIFTS, BIASES, q_scale=q_scale,
                                            filters=filters, window=50,
                                            rng=np.random.default_rng(seed))


@pytest.fixture(scope="module")
def nominal():
    return _study(1)


@pytest.fixture(scope="module")
def misspecified():
    return [_study(s, q_scale=0.01, filters=("kf", "jazwinski", "adaptive"))[1]
            for s in (1, 2, 3)]


def test_schuler_and_foucault_frequencies():
    """Eigenvalues of F: ±i(√(ω_s² + (Ω sinL)²) ± Ω sinL) (Foucault-split Schuler), ±iΩ, 6 zeros."""
    F, _ = au.platform_error_model(LAT)
    g = float(earth.normal_gravity(LAT, 0.0))
    ws = np.sqrt(g / au.R_MEAN)
    wf = earth.RATE * np.sin(LAT)
    expected = np.sort([np.hypot(ws, wf) + wf, np.hypot(ws, wf) - wf, earth.RATE])
    ev = np.linalg.eigvals(F)
    assert np.max(np.abs(ev.real)) < 1e-12
    im = np.sort(ev.imag[ev.imag > 1e-7])
    np.testing.assert_allclose(im, expected, rtol=1e-6)
    assert np.sum(np.abs(ev) < 1e-9) == 6


def test_van_loan_matches_quadrature():
    F, G = au.platform_error_model(LAT)
    Qc = au.NoiseModel().psd()
    dt = 20.0
    Phi, Qd = au.discretize(F, G, Qc, dt)
    np.testing.assert_allclose(Phi, expm(F * dt), rtol=1e-10, atol=1e-12)
    tau = np.linspace(0.0, dt, 401)      # Simpson's rule
    w = np.ones_like(tau)
    w[1:-1:2], w[2:-1:2] = 4.0, 2.0
    w *= (tau[1] - tau[0]) / 3.0
    GQG = G @ Qc @ G.T
    Qq = sum(wi * expm(F * t) @ GQG @ expm(F * t).T for wi, t in zip(w, tau))
    np.testing.assert_allclose(Qd, Qq, rtol=1e-8, atol=1e-10 * np.max(np.abs(Qq)))


def test_observability_rank_and_null_space():
    """Rank 9; the null space is spanned by the three analytic unobservable modes (module doc)."""
    F, _ = au.platform_error_model(LAT)
    H = au.precession_measurement_matrix()
    obs = au.observability(F, H)
    assert obs["rank"] == 9
    W, s, c, R = earth.RATE, np.sin(LAT), np.cos(LAT), au.R_MEAN
    v, d = 0.01, 1.0
    modes = np.zeros((12, 3))
    modes[IDX["dxE"], 0] = 1.0
    modes[[IDX["dVE"], IDX["biasN"], IDX["epsN"], IDX["epsD"]], 1] = [v, 2 * W * s * v, -v / R,
                                                                      np.tan(LAT) * v / R]
    modes[[IDX["dxN"], IDX["epsN"], IDX["epsD"]], 2] = [d, W * s * d / R, W * c * d / R]
    for t in (10.0, 1000.0, 30000.0):        # the output of each mode is zero at all times
        y = H @ expm(F * t) @ modes
        assert np.max(np.abs(y)) < 1e-12 * 60 * au.ARCSEC / 1e-4
    # same subspace (in σ-scaled coordinates): projection residual of the analytic modes
    Ns = np.linalg.qr(obs["null_space"] / P0[:, None])[0]
    Ms = modes / P0[:, None]
    resid = Ms - Ns @ (Ns.T @ Ms)
    assert np.max(np.linalg.norm(resid, axis=0) / np.linalg.norm(Ms, axis=0)) < 1e-6
    # a "measured velocity" model would be different: adding δV_N, δV_E rows raises the rank
    H2 = np.vstack([H, np.eye(12)[[IDX["dVN"], IDX["dVE"]]]])
    assert au.observability(F, H2)["rank"] == 10


def test_observable_states_converge_unobservable_keep_sigma(nominal):
    df, summ = nominal
    o = summ["observability"]
    assert set(o["observable_states"]) == {"dVN", "phiN", "phiE", "phiD", "epsE", "biasE"}
    assert set(o["unobservable_states"]) == {"dxN", "dxE", "dVE"}
    last = df.iloc[-1]
    for f in ("kf", "jazwinski"):
        # observable: σ shrinks well below the a priori σ and the estimate is within 3σ
        for s, limit in (("phiN", 0.15), ("phiE", 0.15), ("phiD", 0.05), ("epsE", 0.3),
                         ("biasE", 0.05)):
            sig = last[f"{s}_{f}_sigma"]
            assert sig < limit * P0[IDX[s]], (f, s, sig / P0[IDX[s]])
            assert abs(last[f"{s}_true"] - last[f"{s}_{f}"]) < 3 * sig, (f, s)
        # the other horizontal drift: observable to the level set by the δV_E, δx_N priors
        assert last[f"epsN_{f}_sigma"] < 0.3 * P0[IDX["epsN"]]
        # unobservable: σ never drops below its a priori value
        for s in ("dxN", "dxE", "dVE"):
            assert df[f"{s}_{f}_sigma"].min() >= 0.999 * P0[IDX[s]], (f, s)


def test_consistency_nominal_noise(nominal):
    _, summ = nominal
    for f in ("kf", "jazwinski"):
        assert summ[f]["within_3sigma"] >= 0.95, f
        assert 4.0 < summ[f]["nees_mean"] < 20.0, f     # 12 states; random constants x0


def test_compensation_reduces_error_growth():
    """RMS over hours 3-6 of the horizontal position/velocity error: uncompensated / compensated."""
    pos, vel = [], []
    for seed in (1, 2, 3):
        summ = _study(seed, filters=("kf",))[1]
        pos.append(summ["kf"]["pos_rms_ratio"])
        vel.append(summ["kf"]["vel_rms_ratio"])
    assert min(pos) > 3.0 and np.mean(pos) > 5.0, pos
    assert min(vel) > 5.0 and np.mean(vel) > 8.0, vel


def test_adaptive_stays_consistent_when_noise_misspecified(misspecified):
    """Filter Q 100× too small in variance (σ 10× too small): Jazwinski adapts, the KF does not.

    The adaptive filter does not quite reach the 95 % of the correctly tuned KF (≥ 85 %).
    """
    kf = [s["kf"] for s in misspecified]
    jz = [s["jazwinski"] for s in misspecified]
    assert max(k["within_3sigma"] for k in kf) < 0.7
    assert min(k["nees_mean"] for k in kf) > 200.0
    assert min(j["within_3sigma"] for j in jz) > 0.85
    assert max(j["nees_mean"] for j in jz) < 80.0
    assert np.mean([j["within_3sigma"] for j in jz]) > 0.93


def test_innovation_adaptive_consistent_nominal_and_misspecified(misspecified):
    """AdaptiveKalmanFilter(mode='q'): consistent with the correct noise (conservative:
    NEES below the 12 of a tuned filter) and with Q 100x too small (development run, seeds
    1-3: >= 99.5 % inside 3σ, NEES 11-15; the plain KF 36-50 %, NEES 390-670)."""
    summ = _study(1, filters=("adaptive",))[1]["adaptive"]
    assert summ["within_3sigma"] >= 0.95 and 2.0 < summ["nees_mean"] < 20.0
    ad = [s["adaptive"] for s in misspecified]
    assert min(a["within_3sigma"] for a in ad) > 0.95
    assert max(a["nees_mean"] for a in ad) < 30.0


def test_dataframe_plot_and_validation(nominal):
    df, _ = nominal
    assert len(df) == 6 * 360 + 1
    for c in ("t_s", "phiD_true", "phiD_kf", "phiD_kf_sigma", "pos_err_m", "pos_err_jazwinski_m"):
        assert c in df.columns
    fig = au.plot_autonomous_study(df)
    assert isinstance(fig, Figure) and len(fig.axes) == 5
    with pytest.raises(ValueError):
        au.autonomous_compensation_study(LAT, 100.0, 10.0, DRIFTS, filters=("bogus",))
    with pytest.raises(ValueError):
        au.platform_error_model(np.radians(89.5))
