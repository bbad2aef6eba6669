"""Tests of the fast synthesis path (what users run: a scenario's flight through
:meth:`Profile.from_config`, :meth:`Profile.imu_increments`, :meth:`Profile.trajectory`,
:meth:`Profile.imu_rates`): the output equals that
of the code before the fast path (literal values below) and of the reference forms
(full Chebyshev sums, the ECEF-form quadrature, numpy formulas) to round-off; the
kernels do not depend on the order of the times. The benchmark is tested in
test_profile_benchmark.py."""
from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from strapdown.motion import _profile_kernels as pk
from strapdown.motion import profile_model as PM
from strapdown.motion.analytic import ConstantTurn, Stationary
from strapdown.motion.analytic_motion import AnalyticMotion
from strapdown.motion.columns import INCREMENT_COLUMNS, RATE_COLUMNS, TRAJECTORY_COLUMNS
from strapdown.motion.profile import Profile
from strapdown.motion.segments import ConingVibration, Cruise, Start, Turn

SCENARIOS = Path(__file__).resolve().parents[2] / "examples" / "scenarios"

#: Output of the code before the fast path (commit a42dec7: full Chebyshev sums, no
#: memo) for aircraft_short.toml at 100 Hz at these rows: one per segment, the three
#: sample intervals that contain a piece boundary, the coning envelope ramps, the end.
OLD_ROWS = [1500, 4750, 11788, 17075, 19175, 21330, 24275, 24300, 27838, 28397, 28963,
            31150, 34962, 37025, 44925, 47925]
#: increments dtheta_x..z [rad], dv_x..z [m/s], gravity somigliana and j2
OLD_SOMIGLIANA = np.array([
    [8.071460827639719e-08, -4.577552904954963e-07, -5.618671175343855e-07,
     0.0, 0.0, -0.0981053406171983],
    [8.06866025939189e-08, -5.164016934467375e-07, -6.316827433564963e-07,
     0.0401785626822086, -4.473423972229636e-05, -0.09806883226199702],
    [1.546128346186391e-07, -5.750298953884193e-07, -6.891534066674378e-07,
     0.010404191156061773, -9.347915441891203e-05, -0.09746139979231838],
    [8.063515494129806e-08, -7.072977822873563e-07, -7.017368482422864e-07,
     3.2490889720502016e-09, -9.47790747259748e-05, -0.09799250079663706],
    [-3.557578539315616e-07, 0.00019401542887682847, 0.00048562360066976883,
     0.0, -6.962072249469416e-05, -0.10556565003113724],
    [6.839726049302288e-05, 0.00010881264631435066, -5.634139321181069e-07,
     -2.1196874544271594e-05, -0.00012576112620076417, -0.09809468652168694],
    [0.00021658533170068126, -2.7374877591124522e-05, -5.168117004436779e-07,
     -8.470530180124744e-05, -6.991686466706763e-05, -0.09809455111934845],
    [0.00021658533024195172, -2.7374877063207955e-05, -5.16810686047093e-07,
     -8.470530065269668e-05, -6.991669242688581e-05, -0.09809454978922945],
    [-4.3454689705020804e-07, -2.2059039047916607e-07, -4.650844197911367e-07,
     -3.7714497880729284e-22, -0.04911699063082957, -0.08491193729107693],
    [-0.0017456305241533854, 3.8382424370025134e-08, -5.132914127603426e-07,
     1.2046690805452018e-21, -0.0006797924472063991, -0.0980920254996238],
    [-4.3461255482068805e-07, 2.9247748002318393e-07, -4.235276957875377e-07,
     -3.6140072416150584e-22, 0.048977376155294045, -0.0849924746177379],
    [-4.1916992319953497e-07, 0.00019457945785006733, -0.0004867721941369617,
     -2.467162276942553e-19, -9.228844099634593e-05, -0.10564537315049444],
    [-1.591344909917532e-07, -5.548781922009793e-07, -6.941483027036842e-07,
     0.0, -9.415368207161111e-05, -0.09800461838851315],
    [-1.5915040551646704e-07, -5.549220137670592e-07, -6.940872319770648e-07,
     2.1684043449690367e-21, -9.414620270623548e-05, -0.09800456946705731],
    [-4.588795850642604e-07, -1.985735242615538e-07, -5.853971457208732e-07,
     -2.1684043449690367e-21, -8.597034565609604e-05, -0.09805769045911969],
    [-4.590715200887246e-07, -1.9860777291536907e-07, -5.852178083542992e-07,
     -2.1684043449690367e-21, -8.594474311127144e-05, -0.09805750795923523],
])
OLD_J2 = np.array([
    [8.071460827639719e-08, -4.577552904954963e-07, -5.618671175343855e-07,
     5.917329323972608e-08, -3.3558842215736585e-07, -0.09810570919251466],
    [8.06866025939189e-08, -5.164016934467375e-07, -6.316827433564963e-07,
     0.040178621857315674, -4.506983843120203e-05, -0.0980692008281997],
    [1.546128346186391e-07, -5.750298953884193e-07, -6.891534066674378e-07,
     0.010404294787487927, -9.384757034892199e-05, -0.09746175886647256],
    [8.063515494129806e-08, -7.072977822873563e-07, -7.017368482422864e-07,
     7.398647125916253e-08, -9.518024628703698e-05, -0.09799286836577352],
    [-3.557578539315616e-07, 0.00019401542887682847, 0.00048562360066976883,
     -3.1188190171125047e-07, -7.000048406094707e-05, -0.10556589403473444],
    [6.839726049302288e-05, 0.00010881264631435066, -5.634139321181069e-07,
     -2.1579204753486052e-05, -0.00012562216762314105, -0.09809505458319834],
    [0.00021658533170068126, -2.7374877591124522e-05, -5.168117004436779e-07,
     -8.508730607295815e-05, -6.97779021083574e-05, -0.09809491938484448],
    [0.00021658533024195172, -2.7374877063207955e-05, -5.16810686047093e-07,
     -8.508730013411626e-05, -6.977773161262192e-05, -0.09809491805922652],
    [-4.3454689705020804e-07, -2.2059039047916607e-07, -4.650844197911367e-07,
     -3.810025793445069e-07, -0.04911705516123563, -0.08491232640821542],
    [-0.0017456305241533854, 3.8382424370025134e-08, -5.132914127603426e-07,
     -3.808952894309165e-07, -0.0006796560714248074, -0.09809239569035953],
    [-4.3461255482068805e-07, 2.9247748002318393e-07, -4.235276957875377e-07,
     -3.8078664231058396e-07, 0.04897768090826321, -0.08499272527535787],
    [-4.1916992319953497e-07, 0.00019457945785006733, -0.0004867721941369617,
     -3.6461886021383547e-07, -9.231410830540582e-05, -0.10564578183419035],
    [-1.591344909917532e-07, -5.548781922009793e-07, -6.941483027036842e-07,
     -1.3830711445391795e-07, -9.453367774552317e-05, -0.09800498857844954],
    [-1.5915040551646704e-07, -5.549220137670592e-07, -6.940872319770648e-07,
     -1.382545979522086e-07, -9.452605409224496e-05, -0.09800493979125979],
    [-4.588795850642604e-07, -1.985735242615538e-07, -5.853971457208732e-07,
     -3.968307749581467e-07, -8.60403176284966e-05, -0.09805806189647054],
    [-4.590715200887246e-07, -1.9860777291536907e-07, -5.852178083542992e-07,
     -3.9619645968089705e-07, -8.601460323677436e-05, -0.09805787995581411],
])
#: trajectory (TRAJECTORY_COLUMNS)
OLD_TRAJECTORY = np.array([
    [50.4, 30.450000000000003, 170.0, 0.0,
     0.0, -0.0, 0.0, 0.0,
     80.0, 0.766044443118978, 0.0, 0.0,
     0.6427876096865393],
    [50.400320132396445, 30.45284051014283, 170.0, 6.5118066625098905,
     36.9302907379578, -0.0, 0.0, 0.0,
     80.0, 0.766044443118978, 0.0, 0.0,
     0.6427876096865393],
    [50.408239675200036, 30.523116151401346, 585.04, 13.023613325019781,
     73.8605814759156, -8.0, 0.0, 6.088528154195175,
     80.0, 0.7649634045725728, -0.03413680163448596, 0.04068265598757454,
     0.6418805106409623],
    [50.41442891543108, 30.57804584034238, 1000.0, 13.023613325019781,
     73.8605814759156, -0.0, 0.0, 0.0,
     80.0, 0.766044443118978, 0.0, 0.0,
     0.6427876096865393],
    [50.410140001948314, 30.598019400405494, 1000.0, -57.453333233923345,
     48.20907072649046, -0.0, 21.82321908369912, 0.0,
     140.0, 0.33583654811889535, 0.06474250063208797, 0.17787855856568824,
     0.9227033325842504],
    [50.396477907274914, 30.600962641672808, 1000.0, -70.47694655894313,
     -25.651510749425167, -0.0, 0.02820485897293016, -0.009164314209767526,
     200.0, 0.1736481912368481, -3.601805525649916e-05, -0.0002562817897028674,
     -0.9848077166140176],
    [50.37782197912149, 30.590342053929483, 1000.0, -70.47694655894313,
     -25.651510749425167, -0.0, -4.311747102017225e-15, -0.05,
     200.0, 0.17364816113684947, -0.0004297034310958481, -7.576830860516064e-05,
     -0.9848076592654605],
    [50.377663609355075, 30.59025191397187, 1000.0, -70.47694655894313,
     -25.651510749425167, -0.0, 2.945342124319531e-16, -0.05,
     200.0, 0.17364816113684947, -0.00042970343109584113, -7.576830860520023e-05,
     -0.9848076592654605],
    [50.355251076290855, 30.577498332456827, 1000.0, -70.47694655894313,
     -25.651510749425167, -0.0, 29.99999994736021, 0.0,
     200.0, 0.1677312595171663, 0.044943455450497286, -0.2548870018072036,
     -0.9512512426812848],
    [50.35170991346259, 30.575483830356394, 1000.0, -70.47694655894313,
     -25.651510749425167, -0.0, 0.2999943111593789, 0.0,
     200.0, 0.17364758260691585, 0.00045460072610139737, -0.0025781688331238638,
     -0.9848043782591658],
    [50.34812440470514, 30.573444254586164, 1000.0, -70.47694655894313,
     -25.651510749425167, -0.0, -29.999999789581242, 0.0,
     200.0, 0.16773125957904814, -0.04494345521955126, 0.2548870004974436,
     -0.9512512430322341],
    [50.33393283217415, 30.57184689433333, 1000.0, -67.55236794919408,
     32.5833943053313, -0.0, -21.82321908369912, 0.0,
     154.24999999999997, 0.21879618706767046, -0.04217948391522934, -0.18453526525341382,
     0.9572334383728693],
    [50.322036935210846, 30.60620781103846, 1000.0, -25.651510749425135,
     70.47694655894313, -0.0, 0.0, 0.0,
     109.99999999999999, 0.5735764363510462, 0.0, 0.0,
     0.8191520442889917],
    [50.317280279429866, 30.62661959335372, 1000.0, -25.651510749425135,
     70.47694655894313, -0.0, 0.0, 0.0,
     109.99999999999999, 0.5735764363510462, 0.0, 0.0,
     0.8191520442889917],
    [50.27775331084856, 30.669477891782922, 1000.0, -73.8605814759156,
     13.023613325019802, -0.0, 0.0, 0.0,
     169.99999999999997, 0.08715574274765836, 0.0, 0.0,
     0.9961946980917455],
    [50.25783615045544, 30.674957067938998, 1000.0, -73.8605814759156,
     13.023613325019802, -0.0, 0.0, 0.0,
     169.99999999999997, 0.08715574274765836, 0.0, 0.0,
     0.9961946980917455],
])


def _flight(name: str) -> tuple[Profile, dict]:
    path = SCENARIOS / f"{name}.toml"
    data = tomllib.loads(path.read_text(encoding="utf-8"))
    return Profile.from_config(data["trajectory"], str(path)), data


@pytest.fixture(scope="module")
def short():
    prof, data = _flight("aircraft_short")
    assert data["run"]["rate"] == "100 Hz"
    return prof, prof.sample_times(100.0)


def _vector_error(new: np.ndarray, ref: np.ndarray) -> float:
    """Largest ``|new - ref| / |ref|`` over the rows of the dtheta and the dv vectors."""
    err = 0.0
    for cols in (slice(0, 3), slice(3, 6)):
        d = np.linalg.norm(new[:, cols] - ref[:, cols], axis=1)
        err = max(err, float((d / np.linalg.norm(ref[:, cols], axis=1)).max()))
    return err


# --------------------------------------------------------------------------------------
# the user's path equals the code before it
# --------------------------------------------------------------------------------------
def test_increments_equal_the_code_before(short):
    prof, t = short
    for gravity, old in (("somigliana", OLD_SOMIGLIANA), ("j2", OLD_J2)):
        inc = prof.imu_increments(t, gravity)
        assert list(inc.columns) == INCREMENT_COLUMNS and inc.index.name == "t"
        assert _vector_error(inc.to_numpy()[OLD_ROWS], old) < 1e-12


def test_trajectory_equals_the_code_before(short):
    prof, t = short
    truth = prof.trajectory(t)
    assert list(truth.columns) == TRAJECTORY_COLUMNS
    np.testing.assert_allclose(truth.to_numpy()[OLD_ROWS], OLD_TRAJECTORY, rtol=1e-14,
                               atol=1e-13)
    # one block, one contiguous row of it per column: no copy made, none needed later
    assert truth["lat"].to_numpy().flags.c_contiguous


def test_trajectory_equals_numpy_formulas(short):
    """The navigation kernel against the former numpy form of the same formulas, on
    the whole flight (from the model state, :meth:`Profile.kinematics`)."""
    prof, t = short
    k = prof.kinematics(t)
    roll, pitch, yaw = (k[c].to_numpy() for c in ("roll", "pitch", "yaw"))
    yaw = yaw - prof._model.psi_off[PM.pk_find(prof._model.pt, t)]    # the state's yaw
    sr, cr = np.sin(0.5 * roll), np.cos(0.5 * roll)
    sp, cp = np.sin(0.5 * pitch), np.cos(0.5 * pitch)
    sy, cy = np.sin(0.5 * yaw), np.cos(0.5 * yaw)
    q = np.stack([cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
                  cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy], axis=-1)
    q = np.where(q[:, :1] < 0.0, -q, q)
    hdg = np.mod(np.degrees(yaw), 360.0)
    ref = np.column_stack([np.degrees(k["lat"]), np.degrees(k["lon"]), k["alt"], k["VN"],
                           k["VE"], k["VD"], np.degrees(np.arctan2(np.sin(roll), np.cos(roll))),
                           np.degrees(pitch), np.where(hdg >= 360.0, hdg - 360.0, hdg), q])
    np.testing.assert_allclose(prof.trajectory(t).to_numpy(), ref, rtol=1e-15, atol=1e-14)


def test_trimmed_chebyshev_sums_change_nothing(short):
    prof, t = short
    m = prof._model
    full = np.full_like(m.cn, m.cc.shape[2])
    assert m.cn.min() >= 1 and m.cn.max() <= m.cc.shape[2]
    assert np.median(m.cn) <= 6                      # smooth cells need a few terms
    # the dropped coefficients are (almost all exactly) zero or far below an ulp
    drop = np.abs(m.cc) * (np.arange(m.cc.shape[2]) >= m.cn[:, :, None])
    scale = np.maximum(np.abs(m.cs), 1.0)
    assert (drop.sum(axis=2) <= PM._CHEB_TRIM * scale).all()
    rn, rm = PM._rules(m.bw, 0.01)
    ref = np.empty((t.size, 6))
    pk.increments(t, ref, *m.arrays, m.ct, m.cs, m.cc, full, rn, rm, PM._GLX, PM._GLW,
                  pk.GRAV_SOMIGLIANA)
    assert _vector_error(prof.imu_increments(t).to_numpy()[1:], ref[1:]) < 1e-15


def test_increments_equal_the_ecef_form_on_the_scenario(short):
    """Against the generic ECEF-form quadrature of the base class (8 nodes, numpy), on
    the sample intervals (every 5th sample) that contain no piece boundary."""
    prof, t = short
    t = t[::5]
    fast = prof.imu_increments(t).to_numpy()
    slow = prof.imu_increments(t, method="quadrature").to_numpy()
    pt = prof._model.pt
    clean = np.searchsorted(pt, t[:-1], "right") == np.searchsorted(pt, t[1:], "left")
    assert clean.mean() > 0.99
    assert _vector_error(fast[1:][clean], slow[1:][clean]) < 1e-12


def test_rates_frame_and_ecef_form(short):
    prof, t = short
    rates = prof.imu_rates(t[::7])
    assert list(rates.columns) == RATE_COLUMNS
    w, f = AnalyticMotion._rates(prof, t[::7], "somigliana")
    assert _vector_error(rates.to_numpy(), np.hstack([w, f])) < 1e-14


def test_kernels_do_not_depend_on_the_order_of_the_times(short):
    prof, t = short
    rng = np.random.default_rng(5)
    tt = np.sort(rng.uniform(t[0], t[-1], 20_000))
    perm = rng.permutation(tt.size)
    for method in (prof.trajectory, prof.imu_rates, prof.kinematics):
        a = method(tt).to_numpy()
        b = method(tt[perm]).to_numpy()
        np.testing.assert_array_equal(b, a[perm])


def test_sincos_near():
    rng = np.random.default_rng(1)
    s = pk.scratch()
    for a in rng.uniform(-1.55, 1.55, 40):
        for d in np.r_[rng.uniform(-pk.NEAR, pk.NEAR, 20), 0.0, pk.NEAR, 3e-3, -0.2]:
            sn, cn = pk._sincos_near(a, d, s, pk.MEMO_LAT)
            x = np.longdouble(a) + np.longdouble(d)
            assert abs(sn - float(np.sin(x))) <= 2.3e-16
            assert abs(cn - float(np.cos(x))) <= 2.3e-16


def test_scratch_memo_and_piece_record():
    prof = Profile(Start.from_deg(45.0, 7.0, 300.0, 50.0, 0.0),
                   [Turn(angle=math.radians(90.0), rate=math.radians(3.0)),
                    Cruise(duration=5.0, coning=ConingVibration(amplitude=1e-3,
                                                                frequency=3.0))])
    t = np.linspace(prof.t_start, prof.t_end, 3001)
    # one scratch for all the times (memo and record reused) versus a fresh one each
    m = prof._model
    out = np.empty((t.size, 18))
    pk.state(t, out, *m.arrays, *m.cells)
    one = np.empty((1, 18))
    for i in range(0, t.size, 37):
        pk.state(t[i:i + 1], one, *m.arrays, *m.cells)
        np.testing.assert_array_equal(one[0], out[i])
    assert 0 < pk.spread_stride(79) < 79 and math.gcd(pk.spread_stride(79), 79) == 1


# --------------------------------------------------------------------------------------
# analytic motions
# --------------------------------------------------------------------------------------
def test_stationary_increments_in_closed_form():
    m = Stationary.from_deg(45.0, 10.0, 100.0, 5.0, -3.0, 200.0)
    t = np.r_[0.0, np.cumsum(np.random.default_rng(2).uniform(0.001, 0.02, 999))]
    for gravity in ("somigliana", "j2"):
        auto = m.imu_increments(t, gravity).to_numpy()
        quad = m.imu_increments(t, gravity, method="quadrature").to_numpy()
        assert _vector_error(auto[1:], quad[1:]) < 1e-15
        _, f = m._rates(t[:1], gravity)
        np.testing.assert_array_equal(auto[1:, 3:], np.diff(t)[:, None] * f)


def test_rotation_in_place_has_a_fixed_position():
    turn = ConstantTurn.from_deg(45.0, 10.0, 100.0, 0.0, 20.0, 30.0)
    moving = ConstantTurn.from_deg(45.0, 10.0, 100.0, 1.0, 2.0)
    assert turn._fixed_position and not moving._fixed_position
    t = np.linspace(0.0, 20.0, 2001)
    np.testing.assert_array_equal(turn.position_ecef(t),
                                  np.broadcast_to(turn._r_c, (t.size, 3)))
    inc = turn.imu_increments(t).to_numpy()
    quad = turn.imu_increments(t, method="quadrature").to_numpy()
    assert _vector_error(inc[1:], quad[1:]) < 1e-14
