"""Filter noise mapped from the sensor: units, Allan coverage, consistency on simulated data."""
import json
import math
import warnings

import numpy as np
import pytest
from typer.testing import CliRunner

from strapdown.analysis.metrics import trajectory_errors
from strapdown.cli import app
from strapdown.config import ConfigError, parse_quantity
from strapdown.errors import InputError
from strapdown.estimation import sensor_noise as sn
from strapdown.estimation.sensor_noise import noise_from_preset
from strapdown.estimation.sensor_noise_cover import cover_allan, filter_allan_variance
from strapdown.estimation.sensor_noise_datasheet import noise_from_datasheet
from strapdown.imu.presets import preset_names
from strapdown.estimation.integration import IntegrationConfig, integrate
from strapdown.imu import ImuModel
from strapdown.imu.noise_processes import FLICKER_FLOOR, flicker_components
from strapdown.motion.aiding import simulate_aiding
from strapdown.workflows.simulate import Scenario

DEG_H = math.radians(1.0) / 3600.0
MG = 9.80665e-3
#: stationary σ of the flicker components per unit B (default range 1 s ... 1e5 s)
SIGMA_F = float(np.sqrt(np.sum(flicker_components()[1] ** 2)))
#: [integration] key -> SI unit of strapdown.workflows.navigate_config
UNITS = {"arw": "rad/s**0.5", "vrw": "m/s/sqrt(s)", "sigma_gyro_bias": "rad/s",
         "sigma_accel_bias": "m/s**2", "gyro_bias_random_walk": "rad/s/sqrt(s)",
         "accel_bias_random_walk": "m/s**2/sqrt(s)", "sigma_gyro_scale": "",
         "sigma_accel_scale": ""}
SI_KEY = {"gyro_bias_random_walk": "gyro_bias_instability",
          "accel_bias_random_walk": "accel_bias_instability"}


# ----------------------------------------------------------------------------- units
def test_initial_sigmas_of_stim300_by_hand():
    n = sn.noise_from_preset("stim300", 21)
    # gyro: flicker 2.37 B with B = 0.5 deg/h, g-sensitivity 1 deg/h/g at 1 g,
    # 1 mrad misalignment times the Earth rate
    earth = 7.292115e-5
    gyro = math.sqrt((SIGMA_F * 0.5 * DEG_H) ** 2 + DEG_H ** 2 + (1e-3 * earth) ** 2)
    assert n.sigma_gyro_bias == pytest.approx(gyro, rel=1e-6)
    # accelerometer: turn-on 0.75 mg, flicker 2.37 x 0.05 mg, 1 mrad x g, 10 ug/g^2 x g^2
    accel = MG * math.sqrt(0.75 ** 2 + (SIGMA_F * 0.05) ** 2 + 1.0 ** 2 + 0.01 ** 2)
    assert n.sigma_accel_bias == pytest.approx(accel, rel=1e-6)
    # scale factors: 500 / 300 ppm plus the second-order diagonal of the 1 mrad tilt
    assert n.sigma_gyro_scale == pytest.approx(500e-6 + 0.5e-6, rel=1e-4)
    assert n.sigma_accel_scale == pytest.approx(300e-6 + 0.5e-6, rel=1e-4)
    assert SIGMA_F == pytest.approx(2.365, abs=2e-3)


def test_hg1700_has_no_unmodelled_terms_and_keeps_its_white_noise():
    n = sn.noise_from_preset("hg1700")
    assert n.sigma_gyro_bias == pytest.approx(SIGMA_F * DEG_H, rel=1e-9)
    assert n.sigma_accel_bias == pytest.approx(SIGMA_F * MG, rel=1e-9)
    assert n.notes["unmodelled"] == {"gyro": {}, "accel": {}}
    # the filter's white noise is at least the sensor's (0.125 deg/sqrt(h), 0.0198 m/s/sqrt(h))
    assert n.arw >= math.radians(0.125) / 60 * (1 - 1e-12)
    assert n.vrw >= 0.065 * 0.3048 / 60 * (1 - 1e-12)


@pytest.mark.parametrize("name", ["stim300", "hg1700", "nav_grade"])
def test_table_round_trip_through_units(name):
    n = sn.noise_from_preset(name, 21)
    kw = n.config_kwargs(21)
    table = n.to_table()
    assert table["bias_model"] == "random_walk"
    for key, unit in UNITS.items():
        si = parse_quantity(table[key], unit, key)
        assert si == pytest.approx(kw[SI_KEY.get(key, key)], rel=1e-9), key
    assert set(kw) == {"arw", "vrw", "sigma_gyro_bias", "sigma_accel_bias",
                       "gyro_bias_instability", "accel_bias_instability", "bias_model",
                       "bias_tau", "sigma_gyro_scale", "sigma_accel_scale"}
    IntegrationConfig(states=21, **kw)          # accepted as is


def test_toml_is_accepted_by_navigate(tmp_path):
    from strapdown.workflows.navigate_config import integration_config, load_navigate_config
    n = sn.noise_from_preset("stim300", 21, dynamics="aircraft")
    path = tmp_path / "noise.toml"
    path.write_text(n.to_toml())
    _, table = load_navigate_config(path)
    cfg = integration_config({**table, "states": 21}, {})
    for key, value in n.config_kwargs(21).items():
        got = getattr(cfg, key)
        assert got == (pytest.approx(value, rel=1e-9) if isinstance(value, float) else value), key


def test_config_kwargs_refuses_21_state_noise_for_15_states():
    n = sn.noise_from_preset("stim300", 21)
    with pytest.raises(ValueError, match="21 states"):
        n.config_kwargs(15)
    sn.noise_from_preset("stim300", 15).config_kwargs(21)    # only pessimistic: allowed


def test_15_states_convert_the_scale_factor():
    n15, n21 = sn.noise_from_preset("stim300", 15), sn.noise_from_preset("stim300", 21)
    assert "scale_factor" in n15.notes["unmodelled"]["gyro"]
    assert "scale_factor" not in n21.notes["unmodelled"]["gyro"]
    assert n15.arw > n21.arw and n15.gyro_bias_driving > n21.gyro_bias_driving
    # the misalignment term scales with the assumed rate: 1 mrad x 4 deg/s
    level = n21.notes["unmodelled"]["gyro"]["misalignment"]["manoeuvre"]
    assert level == pytest.approx(1e-3 * math.radians(4.0), rel=1e-6)
    calm = sn.noise_from_preset("stim300", 21, dynamics=sn.Dynamics(rate=0.0, accel=0.0))
    assert calm.arw < n21.arw
    off = sn.noise_from_preset("stim300", 21, misalignment_states=True)
    assert "misalignment" not in off.notes["unmodelled"]["gyro"]


def test_consumer_mems_default_is_pessimistic():
    c = sn.CONSUMER_MEMS
    assert c.arw >= math.radians(0.6) / 60
    assert c.vrw >= 0.15 / 60
    assert c.sigma_gyro_bias >= math.radians(0.5)            # turn-on 0.5 deg/s
    assert c.sigma_accel_bias >= 30 * MG
    assert c.notes["states"] == 15
    IntegrationConfig(**c.config_kwargs())


# ----------------------------------------------------------------------------- Allan coverage
def _sensor_avar(model, noise, T):
    """Sensor Allan variance (max over axes) with the unmodelled manoeuvre terms."""
    dyn = sn.TYPICAL_DYNAMICS
    out = {}
    for kind, tr in (("gyro", model.gyro), ("accel", model.accel)):
        _, u, _ = sn._unmodelled(tr, kind, noise.notes["states"], dyn)
        from strapdown.imu.noise_processes import gauss_markov_allan_variance
        a = tr.allan_deviation(T) ** 2 + gauss_markov_allan_variance(T[:, None], u[None, :],
                                                                     dyn.tau)
        out[kind] = a.max(axis=1)
    return out


@pytest.mark.parametrize("name,states", [("hg1700", 15), ("stim300", 21), ("stim300", 15),
                                         ("adis16485", 15), ("nav_grade", 21)])
def test_mapped_allan_deviation_covers_the_sensor(name, states):
    model = ImuModel.from_preset(name)
    n = sn.noise_from_model(model, states)
    T = np.logspace(math.log10(model.dt), 5, 400)
    sensor = _sensor_avar(model, n, T)
    filt = n.allan_variance(T)
    for kind in ("gyro", "accel"):
        ratio = filt[kind] / sensor[kind]
        assert ratio.min() >= 1.0 - 1e-6, (kind, T[np.argmin(ratio)], ratio.min())
        # tight somewhere: the LP touches the sensor curve
        assert ratio.min() <= 1.0 + 1e-3, (kind, ratio.min())


def test_flat_floor_gets_the_tangent_pair():
    F = FLICKER_FLOOR * 1e-5
    white, rw = cover_allan(lambda T: np.full(np.shape(T), F * F), 1e-3)
    # (4): N^2/T + K^2 T/3 >= F^2 everywhere, equality at T_c = sqrt(3) N / K
    assert white * rw == pytest.approx(math.sqrt(3.0) / 2.0 * F * F, rel=1e-3)
    t_c = math.sqrt(3.0) * white / rw
    assert filter_allan_variance(t_c, white, rw) == pytest.approx(F * F, rel=1e-3)
    assert 1.0 <= t_c <= 1000.0      # inside the band


def test_old_default_random_walk_is_below_the_hg1700_floor():
    # the hand-set default (random walk reaching B in 900 s) undercovers the flicker
    model = ImuModel.from_preset("hg1700")
    T = np.logspace(0, 3, 31)
    sensor = model.accel.allan_deviation(T).max(axis=1)
    old = np.sqrt(filter_allan_variance(T, 0.07 / 60, 5e-4 / 30))
    assert np.all(old < sensor)


# ----------------------------------------------------------------------------- consistency
_AXES = [("north", "pos_n", 1.0), ("east", "pos_e", 1.0), ("down", "pos_d", 1.0),
         ("VN", "vel_n", 1.0), ("VE", "vel_e", 1.0), ("VD", "vel_d", 1.0),
         ("att_n", "att_n", math.pi / 648000), ("att_e", "att_e", math.pi / 648000),
         ("att_d", "att_d", math.pi / 648000)]


def _drive(preset, rate, seed=1):
    imu = {"preset": preset, "rate": f"{rate} Hz"}
    if preset == "stim300":      # its 262 Hz filter lies above the Nyquist frequency here
        imu.update(gyro={"bandwidth": False}, accel={"bandwidth": False})
    seg = [{"type": "hold", "duration": "20 s"},
           {"type": "accelerate", "speed": "14 m/s", "duration": "10 s"},
           {"type": "cruise", "duration": "30 s"},
           {"type": "turn", "angle": "90 deg", "radius": "30 m"},
           {"type": "cruise", "duration": "40 s"},
           {"type": "turn", "angle": "-90 deg", "radius": "25 m"},
           {"type": "cruise", "duration": "40 s"},
           {"type": "turn", "angle": "-90 deg", "radius": "40 m"},
           {"type": "cruise", "duration": "30 s"},
           {"type": "accelerate", "speed": "0 m/s", "duration": "8 s"},
           {"type": "hold", "duration": "10 s"}]
    doc = {"seed": seed, "run": {"rate": f"{rate} Hz"},
           "trajectory": {"vehicle": "car", "start": {"lat": "44.23 deg", "lon": "-76.49 deg",
                                                      "alt": "90 m", "heading": "0 deg"},
                          "segments": seg},
           "imu": imu,
           "gnss": {"rate": "1 Hz", "sigma_horizontal": "1.5 m", "sigma_vertical": "3 m",
                    "sigma_velocity": "0.05 m/s"}}
    sc = Scenario(doc, "<test drive>")
    t = sc.profile.sample_times(rate)
    truth = sc.profile.trajectory(t)
    ideal = sc.profile.imu_increments(t)
    gens = sc.generators()
    g, a = sc.imu_model.apply(t, ideal[["dtheta_x", "dtheta_y", "dtheta_z"]].to_numpy(),
                              ideal[["dv_x", "dv_y", "dv_z"]].to_numpy(), kind="increments",
                              rng=gens["imu"])
    gnss = simulate_aiding(truth, sc.aiding, {"gnss": gens["gnss"]})["gnss"]
    return sc, (t, g, a), gnss


def _normalized(sc, imu, gnss, cfg):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")          # health warnings of the overconfident run
        res = integrate(imu, gnss, sc.profile.pva(), cfg)
    err = trajectory_errors(res.epochs, sc.profile.trajectory(res.epochs.index.to_numpy()))
    return np.column_stack([err[c].to_numpy() * k / res.sigma[s].to_numpy()
                            for c, s, k in _AXES])


@pytest.fixture(scope="module")
def hg1700_drive():
    return _drive("hg1700", 100.0)


def test_hg1700_drive_consistent_with_mapped_noise(hg1700_drive):
    sc, imu, gnss = hg1700_drive
    n = sn.noise_from_preset("hg1700")
    z = _normalized(sc, imu, gnss, IntegrationConfig(gate_probability=None,
                                                     **n.config_kwargs()))
    inside = (np.abs(z) <= 3.0).mean(axis=0)
    assert inside.min() >= 0.95, inside
    assert np.mean(z ** 2) <= 1.5            # per-axis normalized error, about 1 if exact


def test_hg1700_drive_overconfident_with_the_old_defaults(hg1700_drive):
    sc, imu, gnss = hg1700_drive
    z = _normalized(sc, imu, gnss, IntegrationConfig(gate_probability=None))
    inside = (np.abs(z) <= 3.0).mean(axis=0)
    assert inside.min() < 0.9, inside        # measured: vel_d 29 % inside, mean z^2 17
    assert np.mean(z ** 2) > 5.0


def test_stim300_drive_consistent_with_mapped_noise():
    sc, imu, gnss = _drive("stim300", 200.0)
    n = sn.noise_from_model(sc.imu_model, 21, dynamics="car")
    z = _normalized(sc, imu, gnss, IntegrationConfig(states=21, gate_probability=None,
                                                     **n.config_kwargs(21)))
    inside = (np.abs(z) <= 3.0).mean(axis=0)
    assert inside.min() >= 0.95, inside
    assert np.mean(z ** 2) <= 1.5


# ----------------------------------------------------------------------------- other sources
def test_noise_from_file_reads_the_imu_table(tmp_path):
    path = tmp_path / "sensor.toml"
    path.write_text('[run]\nrate = "100 Hz"\n[imu]\npreset = "hg1700"\n'
                    '[imu.accel]\nbias_turn_on = "3 mg"\n')
    n = sn.noise_from_file(path)
    assert n.sigma_accel_bias == pytest.approx(MG * math.sqrt(9 + SIGMA_F ** 2), rel=1e-9)
    assert n.arw == pytest.approx(sn.noise_from_preset("hg1700").arw, rel=1e-12)
    assert "sensor.toml" in n.source


def test_noise_from_file_errors_name_file_and_key(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('[imu]\npreset = "hg1700"\n[imu.gyro]\narww = "0.1 deg/sqrt(h)"\n')
    with pytest.raises(ConfigError) as exc:
        sn.noise_from_file(bad)
    text = str(exc.value)
    assert "bad.toml" in text and "imu.gyro.arww" in text and "line 4" in text
    none = tmp_path / "none.toml"
    none.write_text('[run]\nrate = "100 Hz"\n')
    with pytest.raises(ConfigError, match="no \\[imu\\] table"):
        sn.noise_from_file(none)
    with pytest.raises(InputError, match="not found"):
        sn.noise_from_file(tmp_path / "missing.toml")


def test_noise_from_datasheet_equals_the_preset():
    table = {"rate": "2000 Hz", "arw": "0.15 deg/sqrt(h)", "vrw": "0.07 m/s/sqrt(h)",
             "gyro_bias_instability": "0.5 deg/h", "accel_bias_instability": "0.05 mg",
             "accel_bias_turn_on": "0.75 mg", "gyro_scale_factor": "500 ppm",
             "accel_scale_factor": "300 ppm", "gyro_misalignment": "1 mrad",
             "accel_misalignment": "1 mrad", "g_sensitivity": "1 deg/h/g",
             "gyro_nonlinearity": "25 ppm", "gyro_range": "200 deg/s",
             "accel_nonlinearity": "100 ppm", "accel_range": "10 g"}
    d = noise_from_datasheet(table, 21)
    p = sn.noise_from_preset("stim300", 21)
    for key in ("arw", "vrw", "sigma_gyro_bias", "sigma_accel_bias", "gyro_bias_driving",
                "accel_bias_driving", "sigma_gyro_scale", "sigma_accel_scale"):
        assert getattr(d, key) == pytest.approx(getattr(p, key), rel=1e-3), key
    with pytest.raises(ConfigError, match="gyro_bias_instabilty"):
        noise_from_datasheet({"gyro_bias_instabilty": "1 deg/h"})
    with pytest.raises(ConfigError, match="arw"):
        noise_from_datasheet({"arw": "0.15 m/s"})


# ----------------------------------------------------------------------------- Allan
def _static_record(path, hours=0.5, rate=10.0, seed=3):
    from strapdown.io.imu_csv import ImuData, write_imu
    model = ImuModel.from_preset("hg1700", rate=rate)
    n = int(hours * 3600 * rate)
    t = np.arange(n + 1) / rate
    gyro = np.zeros((n + 1, 3))
    accel = np.tile([0.0, 0.0, -9.80665], (n + 1, 1))
    g, a = model.apply(t, gyro, accel, kind="rates", rng=np.random.default_rng(seed))
    write_imu(ImuData(t=t, kind="rates", gyro=g, accel=a), path)
    return path


def test_allan_emit_config_through_the_cli(tmp_path):
    from strapdown.workflows.navigate_config import integration_config, load_navigate_config
    src = _static_record(tmp_path / "static.csv")
    out = tmp_path / "noise.toml"
    res = CliRunner().invoke(app, ["allan", str(src), "--emit-config", str(out), "--json"])
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    assert data["integration"]["file"] == str(out)
    assert set(data["integration"]["table"]) >= {"arw", "vrw", "gyro_bias_random_walk"}
    _, table = load_navigate_config(out)
    cfg = integration_config(table, {})
    # the fitted white noise is the floor of the mapped one (HG1700: 0.125 deg/sqrt(h))
    assert cfg.arw >= 0.8 * math.radians(0.125) / 60
    # the 1 deg/h, 1 mg flicker floor is covered: ADEV of the mapped model >= 0.664 B
    for white, rw, b in ((cfg.arw, cfg.gyro_bias_instability, DEG_H),
                         (cfg.vrw, cfg.accel_bias_instability, MG)):
        T = np.logspace(0, 2.5, 20)
        assert np.all(np.sqrt(filter_allan_variance(T, white, rw)) >= 0.5 * FLICKER_FLOOR * b)
    text = CliRunner().invoke(app, ["allan", str(src), "--emit-config", str(tmp_path / "n2.toml")])
    assert text.exit_code == 0 and "filter noise" in text.output
    bad = CliRunner().invoke(app, ["allan", str(src), "--emit-config",
                                   str(tmp_path / "nodir" / "x.toml")])
    assert bad.exit_code == 2 and "does not exist" in bad.output
    assert not (tmp_path / "nodir").exists()


@pytest.mark.parametrize("name", preset_names())
def test_every_preset_maps_for_both_state_sets(name):
    """`[integration] imu = "<preset>"` must work for every preset (grade_ring_laser and
    grade_esg made the coverage LP fail on coefficient range before the split fallback)."""
    for states in (15, 21):
        kw = noise_from_preset(name, states).config_kwargs(states)
        assert all(math.isfinite(v) and v > 0 for k, v in kw.items()
                   if k in ("arw", "vrw", "sigma_gyro_bias", "sigma_accel_bias"))
