"""``strapdown demo``: the main job, a simulated INS/GNSS flight on an embedded scenario.

The flight (:data:`DEMO_SCENARIO`, a scenario document of
:mod:`strapdown.workflows.simulate`): take-off roll, climb to 1500 m, turns,
cruise at 110 m/s, descent; 931 s at 200 Hz. Sensors: the ``stim300`` IMU
preset (all its error terms, except the internal 262 Hz filter, which lies
above the 100 Hz Nyquist frequency of the 200 Hz output used here) and 1 Hz
GNSS position and velocity (σ 1.5 m horizontal, 3 m vertical, 0.05 m/s) with
a lever arm, 0.5 % outliers of 25 m and one 60 s outage in the 180° turn.

The navigator starts from the true state plus errors drawn from the seed
(σ 3 m per position axis, 0.1 m/s per velocity axis, 0.05°/0.05°/0.5° about
north/east/down) and the filter's initial σ are exactly these. The
integration is :func:`strapdown.estimation.integration.integrate` with the
adaptive filter (``filter="adaptive"``) and 21 states; the same data are
also run through the plain Kalman filter (``"kf"``) as a comparison.

Filter noise: from the sensor, not a guess. Every sensor term of the filter
(ARW, VRW, initial bias and scale-factor σ, bias random walk) is the STIM300
model mapped by :mod:`strapdown.estimation.sensor_noise`
(:func:`sensor_noise`): the flicker bias instability covered in Allan
variance by white noise plus a bias random walk, and the effects the 21
states lack — 1 mrad axis misalignment, 1 °/h/g g-sensitivity, the
non-linearity — as added noise for aircraft dynamics (rms rate 2 °/s, rms
specific-force change 1 m/s², 30 s manoeuvres; the flight plan's rms rate is
2.0 °/s). With the earlier hand-set noise (bias random walks B/30 per √s, the
catalogue ARW/VRW) the plain Kalman filter was overconfident (87 % of the
epochs inside ±3σ on the down velocity, 88 % on the north attitude); with the
mapped noise both filters are at ≥ 97 % on every axis, on this seed and others.

Truth of the sensor errors. The filter's bias states absorb every additive,
slowly varying error that its scale-factor states do not; so the "true
bias" shown is the error of the same IMU model, with the same random
streams, with white noise, quantization, bandwidth and the linear scale
factor switched off (:func:`true_sensor_errors`; the model's streams are
independent per term, so the realizations are those of the run): fixed,
turn-on and flicker in-run bias plus g-sensitivity, misalignment coupling
and the quadratic scale factor, averaged over a centred 60 s window (the
flicker components with correlation times of seconds and the misalignment
coupling during turns are faster than anything a random-walk bias model can
follow). The true scale factors are the model's linear scale factors.

Randomness: the scenario's :class:`numpy.random.SeedSequence` (``seed``)
gives the IMU and GNSS streams as in ``strapdown simulate``; one further
child (index ``len(STREAMS)``) draws the initial-state errors, so the sensor
data do not depend on it.

The closed-form section (:func:`run_closed_form`) is the previous demo:
three closed-form motions navigated by every attitude algorithm against the
analytic truth.
"""
from __future__ import annotations

import copy
import dataclasses
import json
import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from .. import __version__
from .. import rotation as rot
from ..analysis.metrics import error_summary, trajectory_errors
from ..earth import radii_of_curvature
from ..estimation.integration import IntegrationConfig, IntegrationResult, integrate
from ..estimation.sensor_noise import SensorNoise, noise_from_preset
from ..imu import ImuModel, TriadErrors
from ..io._csv_write import write_csv_atomic
from ..io.trajectory_csv import write_trajectory
from ..mechanization.navigator import NavigatorConfig, navigate
from ..motion.aiding import simulate_aiding
from ..motion.analytic import Coning, ConstantTurn, Stationary
from .simulate import STREAMS, Scenario

__all__ = ["DEMO_SEED", "DEMO_SCENARIO", "INITIAL_ERROR_SIGMA", "DEFAULT_SCENARIO", "DYNAMICS",
           "sensor_noise", "integration_config",
           "ALGORITHMS", "FlightRun", "demo_scenario", "initial_state", "true_sensor_errors",
           "run_flight", "flight_summary", "run_closed_form", "run_demo", "write_outputs",
           "summary_table"]

DEMO_SEED = 20240601
#: GNSS outage [s] (inside the 180 deg turn, segment 6)
OUTAGE = (470.0, 530.0)
#: GNSS antenna lever arm, body FRD [m]
LEVER_ARM = (1.5, 0.0, -1.2)
#: IMU output rate [Hz]
RATE = 200.0
#: Window [s] of the centred moving average applied to the true sensor errors
TRUTH_WINDOW = 60.0

#: The embedded scenario (a ``strapdown simulate`` document; ``seed`` set by :func:`demo_scenario`).
DEMO_SCENARIO: dict[str, Any] = {
    "name": "demo flight",
    "description": "Take-off, climb to 1500 m, turns, cruise at 110 m/s, descent; STIM300 IMU, "
                   "1 Hz GNSS with a 60 s outage in a turn.",
    "run": {"rate": f"{RATE!r} Hz"},
    "trajectory": {
        "vehicle": "aircraft",
        "start": {"lat": "50.40 deg", "lon": "30.45 deg", "alt": "170 m", "heading": "80 deg"},
        "segments": [
            {"type": "hold", "duration": "60 s", "label": "on the runway"},
            {"type": "accelerate", "speed": "70 m/s", "duration": "35 s", "label": "take-off roll"},
            {"type": "climb", "altitude": "1500 m", "vertical_speed": "8 m/s", "label": "climb"},
            {"type": "turn", "angle": "90 deg", "rate": "3 deg/s"},
            {"type": "accelerate", "speed": "110 m/s", "duration": "40 s"},
            {"type": "cruise", "duration": "120 s"},
            {"type": "turn", "angle": "-180 deg", "rate": "2 deg/s", "label": "outage turn"},
            {"type": "cruise", "duration": "150 s"},
            {"type": "descend", "altitude": "800 m", "vertical_speed": "5 m/s"},
            {"type": "turn", "angle": "90 deg", "rate": "3 deg/s"},
            {"type": "cruise", "duration": "60 s"},
        ],
    },
    "imu": {"preset": "stim300", "rate": f"{RATE!r} Hz",
            "gyro": {"bandwidth": False}, "accel": {"bandwidth": False}},
    "gnss": {"rate": "1 Hz", "sigma_horizontal": "1.5 m", "sigma_vertical": "3 m",
             "sigma_velocity": "0.05 m/s", "lever_arm": [f"{v!r} m" for v in LEVER_ARM],
             "outages": [[f"{OUTAGE[0]!r} s", f"{OUTAGE[1]!r} s"]],
             "outliers": {"probability": 0.005, "magnitude": "25 m"}},
}

#: σ of the initial-state errors (and the filter's initial σ): position N, E, D [m],
#: velocity N, E, D [m/s], attitude about N, E, D [deg].
INITIAL_ERROR_SIGMA = {"position": (3.0, 3.0, 3.0), "velocity": (0.1, 0.1, 0.1),
                       "attitude_deg": (0.05, 0.05, 0.5)}

_DEG_H = math.radians(1.0) / 3600.0
_MG = 9.80665e-3
_ARCSEC = math.pi / 180.0 / 3600.0
_POS = ["north", "east", "down"]
_VEL = ["VN", "VE", "VD"]
_ATT = ["att_n", "att_e", "att_d"]


def demo_scenario(seed: int = DEMO_SEED) -> Scenario:
    """The embedded scenario as a validated :class:`~strapdown.workflows.simulate.Scenario`."""
    doc = copy.deepcopy(DEMO_SCENARIO)
    doc["seed"] = int(seed)
    return Scenario(doc, "<demo scenario>")


#: Dynamics assumed for the STIM300 effects the error states lack: those of an aircraft
#: (:data:`strapdown.estimation.sensor_noise.DYNAMICS`; the flight plan's rms rate is 2.0 °/s).
DYNAMICS = "aircraft"


def sensor_noise(states: int = 21) -> SensorNoise:
    """The filter noise of the demo's IMU: the ``stim300`` preset at :data:`RATE` mapped by
    :func:`strapdown.estimation.sensor_noise.noise_from_preset` (flicker bias instability,
    turn-on bias, misalignment, g-sensitivity and non-linearity for :data:`DYNAMICS`)."""
    return noise_from_preset("stim300", states, dynamics=DYNAMICS, rate=RATE)


def integration_config(filter: str = "adaptive", states: int = 21) -> IntegrationConfig:
    """Filter settings of the demo: initial navigation σ from :data:`INITIAL_ERROR_SIGMA`;
    every sensor noise term (ARW, VRW, initial bias and scale-factor σ, bias random walk)
    from the STIM300 model (:func:`sensor_noise`), none tuned on the run."""
    s = INITIAL_ERROR_SIGMA
    return IntegrationConfig(
        states=states, filter=filter, dt_cov=0.1,
        sigma_pos=s["position"], sigma_vel=s["velocity"],
        sigma_att=tuple(math.radians(v) for v in s["attitude_deg"]),
        **sensor_noise(states).config_kwargs(states),
        lever_arm=LEVER_ARM, output_every=10)     # trajectory at 10 Hz (2-sample updates)


def initial_state(truth0: dict[str, float], rng: np.random.Generator
                  ) -> tuple[dict[str, float], dict[str, np.ndarray]]:
    """The true initial state plus errors drawn with :data:`INITIAL_ERROR_SIGMA`.

    Position errors are NED metres at the true point, attitude errors a small
    rotation resolved in NED applied on the left of ``q_nb`` (the convention of
    :func:`strapdown.analysis.metrics.trajectory_errors`).

    Returns
    -------
    (pva0, drawn)
        ``pva0`` in navigator form (degrees); ``drawn``: the errors (``position`` [m],
        ``velocity`` [m/s], ``attitude`` [rad]).
    """
    s = INITIAL_ERROR_SIGMA
    d_pos = rng.standard_normal(3) * np.asarray(s["position"])
    d_vel = rng.standard_normal(3) * np.asarray(s["velocity"])
    d_att = rng.standard_normal(3) * np.radians(s["attitude_deg"])
    lat = math.radians(truth0["lat"])
    r_m, r_n = (float(v) for v in radii_of_curvature(lat))
    h = truth0["alt"]
    pva = dict(truth0)
    pva["lat"] += math.degrees(d_pos[0] / (r_m + h))
    pva["lon"] += math.degrees(d_pos[1] / ((r_n + h) * math.cos(lat)))
    pva["alt"] -= d_pos[2]
    for c, dv in zip(("VN", "VE", "VD"), d_vel):
        pva[c] += float(dv)
    q_t = rot.quat_from_rph(*np.radians([truth0["roll"], truth0["pitch"], truth0["heading"]]))
    q_e = rot.quat_mult(rot.quat_from_rotvec(d_att), q_t)
    for c, v in zip(("roll", "pitch", "heading"), rot.rph_from_quat(q_e)):
        pva[c] = float(np.degrees(v))
    return pva, {"position": d_pos, "velocity": d_vel, "attitude": d_att}


def _bias_only(tr: TriadErrors) -> TriadErrors:
    return dataclasses.replace(tr, white_noise=0.0, quantization=0.0, bandwidth=None,
                               scale_factor=0.0, scale_factor_asymmetry=0.0,
                               measurement_range=math.inf)


def _centred_mean(x: np.ndarray, half: int) -> np.ndarray:
    """Centred moving mean over ``2 half + 1`` rows (shrinking at the ends), via cumulative sums."""
    c = np.vstack([np.zeros((1, x.shape[1])), np.cumsum(x, axis=0)])
    i = np.arange(len(x))
    lo = np.maximum(i - half, 0)
    hi = np.minimum(i + half + 1, len(x))
    return (c[hi] - c[lo]) / (hi - lo)[:, None]


def true_sensor_errors(model: ImuModel, t: np.ndarray, dtheta: np.ndarray, dv: np.ndarray,
                       rng: np.random.Generator, at: np.ndarray,
                       window: float = TRUTH_WINDOW) -> pd.DataFrame:
    """The simulated sensor errors the filter estimates, at the times ``at``.

    Parameters
    ----------
    model
        The IMU model of the run.
    t, dtheta, dv
        Sample times and *ideal* increments of the run.
    rng
        A generator in the same state as the one given to ``model.apply`` for the run
        (so the bias realizations are the run's).
    at
        Output times [s].
    window
        Centred moving-average window [s] (module notes).

    Returns
    -------
    DataFrame
        ``bg_x..z`` [rad/s], ``ba_x..z`` [m/s²], ``sg_x..z``, ``sa_x..z`` [-], indexed by ``at``.
    """
    bias_model = ImuModel(_bias_only(model.gyro), _bias_only(model.accel), model.rate,
                          reference_temperature=model.reference_temperature)
    g, a = bias_model.apply(t, dtheta, dv, kind="increments", rng=rng, output="rates")
    dt = 1.0 / model.rate
    err = np.hstack([g - dtheta / dt, a - dv / dt])
    err[0] = err[1]          # row 0 carries no increment
    half = int(round(0.5 * window * model.rate))
    k = np.clip(np.searchsorted(t, at - 1e-9 * dt), 0, len(t) - 1)
    # moving mean only where it is read: cumulative sums over all rows, O(n)
    smooth = _centred_mean(err, half)[k]
    df = pd.DataFrame(smooth, columns=["bg_x", "bg_y", "bg_z", "ba_x", "ba_y", "ba_z"],
                      index=pd.Index(np.asarray(at, float), name="t"))
    for i, ax in enumerate("xyz"):
        df[f"sg_{ax}"] = float(model.gyro.scale_factor[i])
        df[f"sa_{ax}"] = float(model.accel.scale_factor[i])
    return df


@dataclass
class FlightRun:
    """Everything of one demo flight (inputs, truth, results).

    Attributes
    ----------
    scenario
        The :class:`Scenario`.
    imu
        ``(t, dtheta, dv)`` measured increments.
    gnss
        Simulated GNSS fixes (with the ``outlier`` truth column).
    pva0, initial_errors
        Initial state given to the filter and the drawn errors (:func:`initial_state`).
    truth_sensor
        :func:`true_sensor_errors` at the epochs.
    results
        Filter name -> :class:`IntegrationResult` (``"adaptive"`` first, then comparisons).
    seconds
        Wall time of the simulation (synthesis, sensor errors, GNSS).
    """

    scenario: Scenario
    imu: tuple[np.ndarray, np.ndarray, np.ndarray]
    gnss: pd.DataFrame
    pva0: dict[str, float]
    initial_errors: dict[str, np.ndarray]
    truth_sensor: pd.DataFrame
    results: dict[str, IntegrationResult]
    seconds: float

    @property
    def result(self) -> IntegrationResult:
        """The main (first) filter's result."""
        return next(iter(self.results.values()))

    def truth(self, t: np.ndarray) -> pd.DataFrame:
        """True trajectory at the times ``t``."""
        return self.scenario.profile.trajectory(np.asarray(t, float))


#: Seconds of the flight integrated once before the timed run (compiles the kernels).
WARMUP_SECONDS = 5.0


def _stage(progress, name: str | None) -> None:
    """:meth:`JobProgress.stage` of ``progress`` if there is one."""
    if progress is not None:
        progress.stage(name)


def run_flight(seed: int = DEMO_SEED, filters: tuple[str, ...] = ("adaptive", "kf"),
               states: int = 21, progress=None) -> FlightRun:
    """Simulate the demo flight and run the INS/GNSS integration with each filter.

    Parameters
    ----------
    seed
        Seed of every random draw (scenario streams and initial errors).
    filters
        :class:`IntegrationConfig` filter names; the first is the main one.
    states
        15 or 21 error states.
    progress
        Optional :class:`strapdown.progress.JobProgress` (one step per stage).

    Returns
    -------
    FlightRun
    """
    tic = time.perf_counter()
    _stage(progress, "simulating the flight")
    sc = demo_scenario(seed)
    t = sc.profile.sample_times(sc.run["rate"])
    truth = sc.profile.trajectory(t)
    ideal = sc.profile.imu_increments(t)
    g0 = np.ascontiguousarray(ideal[["dtheta_x", "dtheta_y", "dtheta_z"]].to_numpy())
    a0 = np.ascontiguousarray(ideal[["dv_x", "dv_y", "dv_z"]].to_numpy())
    gens = sc.generators()
    g, a = sc.imu_model.apply(t, g0, a0, kind="increments", rng=gens["imu"])
    gnss = simulate_aiding(truth, sc.aiding, {"gnss": gens["gnss"]})["gnss"]
    # one more child of the same SeedSequence: spawn keys are positional, so the
    # scenario's own streams are unchanged by it
    init_ss = np.random.SeedSequence(sc.seed).spawn(len(STREAMS) + 1)[-1]
    pva0, drawn = initial_state(sc.profile.pva(), np.random.default_rng(init_ss))
    # a fresh generator in the state the IMU model got: the same realizations
    truth_sensor = true_sensor_errors(sc.imu_model, t, g0, a0, sc.generators()["imu"],
                                      gnss.index.to_numpy(float))
    del truth, ideal
    seconds = time.perf_counter() - tic
    results = {}
    warm = t <= t[0] + WARMUP_SECONDS
    for f in filters:
        _stage(progress, f"{f} filter")
        cfg = integration_config(f, states)
        # a short run first: the numba kernels compile on their first call, and the speed
        # reported below is that of the compiled filter (the compilation is not in it)
        integrate((t[warm], g[warm], a[warm]), gnss[gnss.index <= t[warm][-1]], pva0, cfg)
        results[f] = integrate((t, g, a), gnss, pva0, cfg)
    return FlightRun(sc, (t, g, a), gnss, pva0, drawn, truth_sensor, results, seconds)


def _outage_check(run: FlightRun, res: IntegrationResult) -> dict[str, float]:
    """Free-inertial horizontal drift at the end of the outage and the filter's a-priori σ.

    The drift is the navigator's error at its last output before the first fix
    after the outage; the σ is ``sqrt(S - R)`` of that fix's position innovation
    (the a-priori position σ, lever-arm term included).
    """
    t1 = OUTAGE[1]
    inn = res.innovations
    first = inn.loc[(inn["type"] == "gnss_pos") & (inn["t"] > t1)].iloc[0]
    fix = run.gnss.loc[float(first["t"])]
    s_n = math.sqrt(max(first["s_1"] ** 2 - fix["sigma_n"] ** 2, 0.0))
    s_e = math.sqrt(max(first["s_2"] ** 2 - fix["sigma_e"] ** 2, 0.0))
    traj = res.trajectory
    row = traj.loc[traj.index <= float(first["t"])].iloc[[-1]]
    err = trajectory_errors(row, run.truth(row.index.to_numpy()))
    drift = float(np.hypot(err["north"].iloc[0], err["east"].iloc[0]))
    return {"t": float(row.index[0]), "drift_m": drift, "sigma_n_m": s_n, "sigma_e_m": s_e,
            "sigma_h_m": math.hypot(s_n, s_e), "error_n_m": float(err["north"].iloc[0]),
            "error_e_m": float(err["east"].iloc[0]), "accepted": bool(first["accepted"])}


def _rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(x))))


def flight_summary(run: FlightRun, name: str | None = None) -> dict[str, Any]:
    """Summary metrics of one filter's result against the simulated truth.

    Errors of the navigator output (every attitude update, including the outage);
    consistency (share of epochs with ``|error| <= 3σ``) of the corrected epoch
    solutions; sensor-error estimates at the last epoch against the truth.
    """
    name = name or next(iter(run.results))
    res = run.results[name]
    traj = res.trajectory
    err = trajectory_errors(traj, run.truth(traj.index.to_numpy()))
    h = np.hypot(err["north"].to_numpy(), err["east"].to_numpy())
    v = err["down"].to_numpy()
    vel = np.linalg.norm(err[_VEL].to_numpy(), axis=1)
    tilt = np.hypot(err["att_n"].to_numpy(), err["att_e"].to_numpy()) / 3600.0
    ep_err = trajectory_errors(res.epochs, run.truth(res.epochs.index.to_numpy()))
    sig = res.sigma
    inside = {}
    for c, s, k in ([(c, s, 1.0) for c, s in zip(_POS, ["pos_n", "pos_e", "pos_d"])]
                    + [(c, s, 1.0) for c, s in zip(_VEL, ["vel_n", "vel_e", "vel_d"])]
                    + [(c, c, _ARCSEC) for c in _ATT]):
        inside[c] = float(np.mean(np.abs(ep_err[c].to_numpy() * k) <= 3.0 * sig[s].to_numpy()))
    out = _outage_check(run, res)
    sens = res.sensor_errors.iloc[-1]
    truth_s = run.truth_sensor.reindex(res.sensor_errors.index).iloc[-1]
    sens_norm = {c: float((sens[c] - truth_s[c]) / sig[c].iloc[-1]) for c in sens.index}
    rej = res.rejected
    return {
        "filter": name, "states": int(res.sigma.shape[1]), "seed": run.scenario.seed,
        "duration_s": float(run.scenario.profile.duration),
        "imu_samples": int(res.timing["imu_samples"]),
        "horizontal_rms_m": _rms(h), "horizontal_max_m": float(h.max()),
        "vertical_rms_m": _rms(v), "vertical_max_m": float(np.abs(v).max()),
        "velocity_rms_mps": _rms(vel), "tilt_rms_deg": _rms(tilt),
        "heading_rms_deg": _rms(err["att_d"].to_numpy() / 3600.0),
        "outage_s": float(OUTAGE[1] - OUTAGE[0]),
        "outage_drift_m": out["drift_m"], "outage_sigma_h_m": out["sigma_h_m"],
        "gnss_epochs": int(len(run.gnss)), "gnss_outliers_injected": int(run.gnss["outlier"].sum()),
        "rejected": int(len(rej)),
        "rejected_outliers": int(run.gnss["outlier"].to_numpy()[
            rej.loc[rej["type"] == "gnss_pos", "row"].to_numpy(int)].sum()) if len(rej) else 0,
        "inside_3sigma": inside,
        "sensor_error_end_over_sigma": sens_norm,
        "samples_per_s": float(res.timing["samples_per_second"]),
        "integration_s": float(res.timing["seconds"]),
    }


# ----------------------------------------------------------------------------- closed form
#: scenario name -> (motion, duration [s], IMU rate [Hz])
DEFAULT_SCENARIO = {
    "stationary": (Stationary.from_deg(50.0, 30.0, 150.0, 1.0, -2.0, 45.0), 600.0, 100.0),
    "coning 1deg 1Hz": (Coning.from_deg(1.0, 1.0, 50.0, 30.0, 150.0), 60.0, 100.0),
    "turn 10 m/s r=200 m": (ConstantTurn.from_radius(np.radians(50.0), np.radians(30.0), 150.0,
                                                     10.0, 200.0), 120.0, 100.0),
}

#: label -> navigator options (all with NED frame unless stated)
ALGORITHMS = {
    "rotvec 1-sample": dict(attitude="rotvec", coning_samples=1),
    "rotvec 2-sample": dict(attitude="rotvec", coning_samples=2),
    "rotvec 4-sample": dict(attitude="rotvec", coning_samples=4),
    "rotvec 2-sample ECI": dict(attitude="rotvec", coning_samples=2, nav_frame="eci"),
    "quaternion rk4": dict(attitude="quaternion", integrator="rk4", coning_samples=2),
    "dcm rk4": dict(attitude="dcm", integrator="rk4", coning_samples=2),
    "euler rk4": dict(attitude="euler", integrator="rk4", coning_samples=2),
}


def run_closed_form() -> tuple[list[dict[str, Any]], dict[str, pd.Series]]:
    """Every attitude algorithm on every closed-form motion of :data:`DEFAULT_SCENARIO`.

    Returns
    -------
    (rows, coning_attitude_error)
        Rows ``scenario, algorithm, pos_err_m, vel_err_mps, att_err_arcsec`` (maxima
        against the analytic truth) and the attitude error [arcsec] of each
        algorithm on the coning motion.
    """
    rows = []
    coning_err = {}
    for scen, (motion, duration, rate) in DEFAULT_SCENARIO.items():
        t = np.arange(int(round(duration * rate)) + 1) / rate
        for label, opts in ALGORITHMS.items():
            # one gravity model (the navigator's default, normal gravity) in both frames
            imu = motion.imu_increments(t, gravity="somigliana")
            cfg = NavigatorConfig(altitude="fixed" if scen.startswith("stat") else "free",
                                  **opts)
            est = navigate(imu, motion.pva(t[0]), cfg)
            err = trajectory_errors(est, motion.trajectory(est.index.to_numpy()))
            rows.append({"scenario": scen, "algorithm": label, **error_summary(err)})
            if scen.startswith("coning"):
                coning_err[label] = err["att_err"]
    return rows, coning_err


# ----------------------------------------------------------------------------- report
_SUMMARY_LABELS = [
    ("horizontal_rms_m", "horizontal error RMS [m]"),
    ("horizontal_max_m", "horizontal error max [m]"),
    ("vertical_rms_m", "vertical error RMS [m]"),
    ("vertical_max_m", "vertical error max [m]"),
    ("velocity_rms_mps", "velocity error RMS [m/s]"),
    ("tilt_rms_deg", "tilt (roll/pitch) error RMS [deg]"),
    ("heading_rms_deg", "heading error RMS [deg]"),
    ("outage_drift_m", "horizontal drift at the end of the outage [m]"),
    ("outage_sigma_h_m", "filter horizontal σ (a priori) there [m]"),
    ("rejected", "rejected measurements (χ² gate)"),
    ("gnss_outliers_injected", "GNSS outliers injected"),
    ("samples_per_s", "integration speed [IMU samples/s]"),
]


def summary_table(summaries: list[dict[str, Any]]) -> pd.DataFrame:
    """The metrics of :func:`flight_summary` as a table (one column per filter)."""
    data = {s["filter"]: [s[k] for k, _ in _SUMMARY_LABELS]
            + [s["inside_3sigma"][c] for c in _POS + _VEL + _ATT] for s in summaries}
    index = ([lab for _, lab in _SUMMARY_LABELS]
             + [f"share of epochs inside ±3σ: {c}" for c in _POS + _VEL + _ATT])
    return pd.DataFrame(data, index=pd.Index(index, name="metric"))


def _flat(summary: dict[str, Any]) -> dict[str, Any]:
    out = {k: v for k, v in summary.items() if not isinstance(v, dict)}
    for k in ("inside_3sigma", "sensor_error_end_over_sigma"):
        out.update({f"{k}.{c}": v for c, v in summary[k].items()})
    return out


def _figures(run: FlightRun, closed_coning: dict[str, pd.Series] | None) -> dict[str, Any]:
    from ..report import plots
    import matplotlib.pyplot as plt
    res = run.result
    traj = res.trajectory
    thin = traj.iloc[::10]                # 10 Hz is plenty for the plots
    err = trajectory_errors(thin, run.truth(thin.index.to_numpy()))
    span = [OUTAGE]
    out = _outage_check(run, res)
    figs = {}
    figs["position_errors"] = plots.errors_with_bounds(
        err, res.sigma, _POS, ["pos_n", "pos_e", "pos_d"], ["north", "east", "down"], "m",
        "Position error (navigator output) and filter ±3σ",
        span, extra={"north": (out["t"], out["sigma_n_m"]), "east": (out["t"], out["sigma_e_m"])})
    figs["velocity_errors"] = plots.errors_with_bounds(
        err, res.sigma, _VEL, ["vel_n", "vel_e", "vel_d"], ["VN", "VE", "VD"], "m/s",
        "Velocity error and filter ±3σ", span)
    figs["attitude_errors"] = plots.errors_with_bounds(
        err, res.sigma, _ATT, _ATT, ["about north", "about east", "about down"], "deg",
        "Attitude error (NED rotation) and filter ±3σ", span, scale=1.0 / 3600.0,
        sigma_scale=180.0 / math.pi)
    est, sig, tru = res.sensor_errors, res.sigma, run.truth_sensor
    figs["gyro_bias"] = plots.estimates_vs_truth(
        est, sig, tru, ["bg_x", "bg_y", "bg_z"], ["x", "y", "z"], "deg/h", 1.0 / _DEG_H,
        "Gyro bias: estimate ±3σ and simulated truth", span)
    figs["accel_bias"] = plots.estimates_vs_truth(
        est, sig, tru, ["ba_x", "ba_y", "ba_z"], ["x", "y", "z"], "mg", 1.0 / _MG,
        "Accelerometer bias: estimate ±3σ and simulated truth", span)
    if "sg_x" in est.columns:
        figs["scale_factors"] = plots.estimates_vs_truth(
            est, sig, tru, ["sg_x", "sg_y", "sg_z", "sa_x", "sa_y", "sa_z"],
            ["gyro x", "gyro y", "gyro z", "accel x", "accel y", "accel z"], "ppm", 1e6,
            "Scale factors: estimate ±3σ and simulated truth", span)
    figs["map"] = plots.path_map(run.truth(thin.index.to_numpy()), thin, run.gnss, span,
                                 "Path (the GNSS outage in orange)")
    figs["nis"] = plots.nis_plot(res.innovations.set_index("t"), span)
    if closed_coning:
        fig, ax = plt.subplots(figsize=(8, 5))
        for label, s in closed_coning.items():
            ax.semilogy(s.index, np.maximum(s.to_numpy(), 1e-12), label=label)
        ax.set_xlabel("t [s]")
        ax.set_ylabel("attitude error [arcsec]")
        ax.set_title("Coning 1 deg, 1 Hz, 100 Hz increments (closed-form truth)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        figs["closed_form_coning"] = fig
    return figs


def _parameters_table(run: FlightRun) -> pd.DataFrame:
    sc = run.scenario
    cfg = integration_config(next(iter(run.results)), run.result.sigma.shape[1])
    d = run.initial_errors
    rows = [
        ("seed", sc.seed),
        ("duration [s]", f"{sc.profile.duration:g}"),
        ("IMU", f"{sc.imu_model.name} preset at {sc.imu_model.rate:g} Hz (bandwidth filter off)"),
        ("GNSS", "1 Hz position + velocity, σ 1.5 m / 3 m / 0.05 m/s, "
                 f"lever arm {LEVER_ARM} m, 0.5 % outliers of 25 m"),
        ("GNSS outage [s]", f"{OUTAGE[0]:g} – {OUTAGE[1]:g}"),
        ("initial errors drawn, position N/E/D [m]", np.array2string(d["position"], precision=3)),
        ("initial errors drawn, velocity N/E/D [m/s]", np.array2string(d["velocity"], precision=3)),
        ("initial errors drawn, attitude N/E/D [deg]",
         np.array2string(np.degrees(d["attitude"]), precision=3)),
        ("initial σ (filter)", "3 m, 0.1 m/s, 0.05°/0.05°/0.5°, sensor terms below"),
        ("sensor noise (filter)", "; ".join(f"{k} {v}" for k, v in
                                            sensor_noise(cfg.states).to_table().items())),
        ("sensor noise source", f"stim300 preset mapped for {DYNAMICS} dynamics "
                                "(strapdown.estimation.sensor_noise)"),
        ("filters", ", ".join(run.results)),
        ("error states", cfg.states),
        ("χ² gate probability", cfg.gate_probability),
        ("covariance interval [s]", cfg.dt_cov),
        ("sensor-error truth", f"bias terms of the IMU model, {TRUTH_WINDOW:g} s centred mean"),
    ]
    return pd.DataFrame({"value": [str(v) for _, v in rows]},
                        index=pd.Index([k for k, _ in rows], name="parameter"))


def _segments_table(run: FlightRun) -> pd.DataFrame:
    seg = run.scenario.profile.segment_times.copy()
    seg["label"] = seg["label"].fillna("")
    return seg


def run_demo(out: str | Path | None = None, seed: int = DEMO_SEED, closed_form: bool = True,
             progress=None) -> dict[str, Any]:
    """Run the demo flight (and the closed-form table); optionally write the files and report.

    Parameters
    ----------
    out
        Output directory (created). ``None``: compute and return only.
    seed
        Seed of the scenario (:data:`DEMO_SEED` by default).
    closed_form
        Also run :func:`run_closed_form` (about a second after compilation).
    progress
        Optional :class:`strapdown.progress.JobProgress`: a bar over the stages
        (flight, each filter, closed-form table, outputs; the first run also
        compiles the numba kernels, a minute or more).

    Returns
    -------
    dict
        ``summary`` (main filter, :func:`flight_summary`), ``comparison`` (the
        other filters' summaries), ``closed_form`` (rows), ``files`` (paths
        written), ``seconds`` (wall time), ``version``.
    """
    tic = time.perf_counter()
    if progress is not None:
        progress.total = 3 + bool(closed_form) + (out is not None)
    run = run_flight(seed, progress=progress)
    summaries = [flight_summary(run, f) for f in run.results]
    if closed_form:
        _stage(progress, "closed-form table")
    rows, coning = run_closed_form() if closed_form else ([], {})
    result: dict[str, Any] = {"summary": summaries[0], "comparison": summaries[1:],
                              "closed_form": rows, "files": [], "version": __version__}
    if out is not None:
        _stage(progress, "writing the outputs")
        result["files"] = write_outputs(Path(out), run, summaries, rows, coning)
    _stage(progress, None)
    result["seconds"] = time.perf_counter() - tic
    return result


def write_outputs(out: str | Path, run: FlightRun, summaries: list[dict[str, Any]],
                  rows: list[dict[str, Any]] = (), coning: dict[str, pd.Series] | None = None
                  ) -> list[str]:
    """Write the demo's files into ``out`` (created) and return their paths.

    Files: ``trajectory.csv`` (navigator output), ``epochs.csv`` (corrected solution
    at the GNSS epochs), ``sigma.csv``, ``sensor_errors.csv``, ``sensor_errors_truth.csv``,
    ``innovations.csv``, ``gnss.csv``, ``metrics.csv``, ``metrics.json``, the PNG
    plots, ``closed_form_errors.csv`` (with ``rows``) and ``report.html`` (one
    self-contained page, images embedded).
    """
    out = Path(out)
    rows = list(rows)
    from ..report import Section, figure_png, write_html
    import matplotlib.pyplot as plt
    out.mkdir(parents=True, exist_ok=True)
    res = run.result
    files: list[Path] = []
    write_trajectory(res.trajectory, out / "trajectory.csv")
    write_trajectory(res.epochs, out / "epochs.csv")
    files += [out / "trajectory.csv", out / "epochs.csv"]
    for name, df in (("sigma", res.sigma), ("sensor_errors", res.sensor_errors),
                     ("sensor_errors_truth", run.truth_sensor)):
        write_csv_atomic(df.reset_index(), out / f"{name}.csv")
        files.append(out / f"{name}.csv")
    write_csv_atomic(res.innovations, out / "innovations.csv")
    write_csv_atomic(run.gnss.reset_index(), out / "gnss.csv")
    files += [out / "innovations.csv", out / "gnss.csv"]
    table = summary_table(summaries)
    write_csv_atomic(table.reset_index(), out / "metrics.csv", float_format="%.10g")
    (out / "metrics.json").write_text(json.dumps(
        {"summary": summaries[0], "comparison": summaries[1:], "closed_form": rows,
         "strapdown_version": __version__}, indent=1, default=_json_default))
    files += [out / "metrics.csv", out / "metrics.json"]
    if rows:
        write_csv_atomic(pd.DataFrame(rows), out / "closed_form_errors.csv", float_format="%.6g")
        files.append(out / "closed_form_errors.csv")

    figs = _figures(run, coning)
    png = {}
    for name, fig in figs.items():
        png[name] = figure_png(fig, dpi=90)
        plt.close(fig)
        (out / f"{name}.png").write_bytes(png[name])
        files.append(out / f"{name}.png")
    s = summaries[0]
    intro = (f"Simulated aircraft flight of {s['duration_s']:g} s with a STIM300-class IMU at "
             f"{RATE:g} Hz and 1 Hz GNSS (a {s['outage_s']:g} s outage in a turn), integrated "
             f"by the {s['filter']} filter with {s['states']} error states from an initial "
             "state equal to the truth plus random errors. All errors are against the "
             "simulated truth.\n\nThe filter noise is the STIM300 model mapped onto the "
             "filter (strapdown.estimation.sensor_noise), not tuned: the flicker bias "
             "instability as white noise plus a bias random walk that cover its Allan "
             "deviation, and the effects the 21 states lack (1 mrad misalignment, "
             "g-sensitivity, non-linearity) as added noise for aircraft dynamics.")
    sections = [
        Section("Summary", intro, tables=[("Metrics (navigator output against truth; "
                                           "consistency of the epoch solutions)", table)]),
        Section("Scenario", tables=[("Parameters", _parameters_table(run)),
                                    ("Flight segments", _segments_table(run))],
                figures=[("Path", png["map"])]),
        Section("Navigation errors with ±3σ bounds",
                "The error of the navigator output (10 Hz) and the filter's posterior ±3σ "
                "at the GNSS epochs; the bar at the end of the outage is the a-priori ±3σ "
                "of the first fix after it.",
                figures=[(k.replace("_", " "), png[k]) for k in
                         ("position_errors", "velocity_errors", "attitude_errors")]),
        Section("Sensor errors: estimates versus truth",
                f"Truth: the simulated additive sensor error (all bias terms, g-sensitivity, "
                f"misalignment coupling) as a {TRUTH_WINDOW:g} s centred mean, and the model's "
                "linear scale factors.",
                figures=[(k.replace("_", " "), png[k]) for k in
                         ("gyro_bias", "accel_bias", "scale_factors") if k in png]),
        Section("Innovations", figures=[("NIS", png["nis"])]),
    ]
    if rows:
        sections.append(Section(
            "Closed-form check of the navigation computer",
            "Three closed-form motions navigated by every attitude algorithm; maxima of the "
            "errors against the analytic truth.",
            tables=[("Errors against closed-form truth", pd.DataFrame(rows))],
            figures=[("coning attitude error", png["closed_form_coning"])]
            if "closed_form_coning" in png else []))
    write_html(out / "report.html", "strapdown demo: INS/GNSS flight", sections,
               meta={"strapdown": __version__, "seed": run.scenario.seed})
    files.append(out / "report.html")
    return [str(p) for p in files]


def _json_default(o: Any):
    if isinstance(o, (np.floating, np.integer, np.bool_)):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(type(o).__name__)
