"""Kingston 2008 real drive: GNSS-aided INS against the SPAN reference, with outages.

Run from the repository root (the data set is looked for in
``../shared/data/kingston-2008``, override with ``--root``)::

    python benchmarks/kingston_drive.py [--root DIR] [--duration S] [--no-pyins]

Prints one JSON object; writes nothing.

What is done (and the choices made)
-----------------------------------
Data: :func:`strapdown.io.kingston.read_kingston` (IMU rates, FRD, 10 Hz; SPAN
INSPVA reference, 1 Hz; BESTGPSPOS/VEL fixes, ellipsoidal altitude).

Initialization (at the end ``t1`` of the detected static interval, the
navigation starts there): position = mean of the good (neither stale nor
large-σ) GNSS fixes of the static interval; velocity = 0; attitude = the SPAN
reference (roll, pitch, heading) at the last reference epoch ``<= t1``
(*not* a coarse alignment: a gyrocompass with a 1 deg/h gyro at 44 deg
latitude gives only ~ 1/(15 cos 44°) rad ≈ 5° of heading; the accelerometer
levelling is reported for comparison in ``init.levelling_deg``).

IMU increments: the stored rates are turned into increments over each
interval ``(t_{k-1}, t_k]`` by the trapezoid rule,
``dθ_k = (ω_{k-1} + ω_k) Δt / 2``, ``dv_k = (f_{k-1} + f_k) Δt / 2``
(:func:`strapdown.estimation.integration.integrate` takes increments; its
navigator applies the coning/sculling corrections over ``coning_samples``).
pyins is given the same rates through its own rate-to-increment conversion
(``pyins.strapdown.compute_increments_from_imu(..., 'rate')``, linear model).

Time alignment: the GNSS epochs are at whole seconds, the IMU samples at
``.09, .19, ...``; with 2-sample attitude updates (at ``.09, .29, ...``) the
navigator is at ``t_n = t_g - 0.11 s`` at each fix, and ``integrate`` carries
the INS antenna position and velocity to ``t_g`` with the INS acceleration.
Before it carried the velocity (position only), the velocity innovation held
``-a (t_g - t_n)``: 0.1-0.3 m/s in the braking and turns of a car (σ_v = 0.1
m/s), absorbed mainly by the forward accelerometer bias (0.31 mg at the end
against pyins's -0.13 mg), and the 60 s outage drift (median) was 11.4 m
against pyins's 6.2 m. ``ours.time_alignment`` reports the navigator-to-fix
time gap and the effective lag of the velocity innovations regressed on the
SPAN acceleration (0.122 s before, ~0.04 s after: the residual is in the data,
the same with one attitude update per sample). The χ² gate (0.9999) rejects
28 GNSS velocities 0.2-8.5 m/s off SPAN (median over all epochs 0.13 m/s);
with the gate off the outage drifts equal pyins's to 0.2 m outage by outage.

GNSS: stale epochs (position, σ and velocity repeated exactly; 42 epochs) are
*dropped* for both filters (they are not new measurements and pyins has no
gate); large-σ epochs are kept with their own σ (per-epoch R in both filters;
for pyins by a small :class:`pyins.measurements.Measurement` subclass).
Velocity σ (none logged): 0.1 m/s north/east, 0.2 m/s down — a typical
Doppler-velocity accuracy of a single-frequency receiver in open sky, also the
floor used by pyins examples; for large-σ epochs the velocity σ is scaled by
``max(1, σ_h / 3 m)`` (the median σ_h of the good epochs is ~ 2.5 m): the
velocity of a degraded fix is degraded too. Our filter: χ² gate 0.9999 on each
of the position and velocity updates (rejected counts reported). No lever arm
(unknown; the SPAN solution point and the GNSS antenna are taken as one point).

IMU noise (tactical grade; the SPAN note says HG1700-class; the stored data are
downsampled to 10 Hz and denoised, so the white-noise terms are larger than
the brochure to cover the 10 Hz integration error of a manoeuvring car):
ARW 0.25 deg/√h (HG1700 AG58 brochure 0.125), VRW 0.1 m/s/√h (0.02);
initial bias σ 3 deg/h, 3 mg (brochure 1 deg/h, 1 mg); bias random walk
0.1 deg/h/√s and 1e-5 m/s²/√s (≈ the brochure bias reached in ~100 s).
The same numbers are given to pyins (``EstimationModel(bias_sd, noise,
bias_walk)``).

Metrics (against SPAN at its 1 Hz epochs; our and pyins's trajectories
interpolated linearly in position/velocity and by slerp in attitude):
horizontal and vertical RMS, heading RMS (wrapped heading difference), over
the window from ``t1 + converge_s`` (default 120 s after the start of motion)
to the end. Outages: GNSS epochs removed in ``[t1 + 300 j, t1 + 300 j + L)``,
``j = 1, 2, ...`` (every 5 minutes), ``L = 30 s`` and ``60 s``; the drift is
the horizontal error at the last reference epoch before the outage ends
(the real-time solution, before the first GNSS update after the outage).

A third run, ``ours_nhc``, adds the land-vehicle aid pyins's loosely coupled
filter does not use here: the non-holonomic constraint (:data:`VEHICLE`), same
GNSS, same outages; ``settings.vehicle_mounting_deg`` reports the mounting used.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.spatial.transform import Rotation, Slerp

from strapdown.analysis.metrics import trajectory_errors
from strapdown.estimation.integration import IntegrationConfig, integrate
from strapdown.estimation.vehicle import estimate_mounting
from strapdown.io.kingston import DEFAULT_ROOT, read_kingston

DEG_H = math.radians(1.0) / 3600.0          # 1 deg/h in rad/s
MG = 9.80665e-3                             # 1 mg in m/s^2
#: Land-vehicle aid of the third run (``ours_nhc``): the non-holonomic constraint,
#: σ 0.2 m/s every 0.5 s, on the vehicle axes given by the IMU mounting estimated
#: from our own GNSS-aided solution (:func:`strapdown.estimation.vehicle.estimate_mounting`:
#: pitch 0.89 deg, heading 0.20 deg; without it the NHC forced a vertical velocity
#: of 0.9 deg x speed and the vertical RMS grew from 0.9 m to 4.3 m). The OBD-II
#: odometer (1 Hz, whole km/h, lagging the SPAN speed) is not used: with σ 0.3 m/s
#: its innovations had a 0.26 m/s scatter and it made the 60 s outage drift larger
#: (6.9 m against 2.1 m with the NHC alone, first 20 minutes).
VEHICLE = {"odometer": False, "odometer_sigma": 0.3, "nhc_sigma": 0.2, "nhc_interval": 0.5}

#: IMU noise (see the module notes).
NOISE = dict(arw=math.radians(0.25) / 60.0,           # rad/sqrt(s)
             vrw=0.1 / 60.0,                          # m/s/sqrt(s)
             gyro_bias_sd=3.0 * DEG_H,                # rad/s
             accel_bias_sd=3.0 * MG,                  # m/s^2
             gyro_bias_walk=0.1 * DEG_H,              # rad/s/sqrt(s)
             accel_bias_walk=1e-5)                    # m/s^2/sqrt(s)
VEL_SIGMA = (0.1, 0.1, 0.2)                           # m/s, N E D
VEL_SIGMA_REF_H = 3.0                                 # m, scale reference
OUTAGE_PERIOD = 300.0
OUTAGE_LENGTHS = (30.0, 60.0)


# ----------------------------------------------------------------------------- inputs
def prepare(drive, duration: float | None = None) -> dict:
    """Increments, GNSS frame and initial PVA of the run starting at the static end."""
    t0s, t1s = drive.static_interval
    imu = drive.imu
    t_end = imu.t[-1] if duration is None else min(imu.t[-1], t1s + duration)
    k0 = int(np.searchsorted(imu.t, t1s, side="left"))
    k1 = int(np.searchsorted(imu.t, t_end, side="right"))
    t = imu.t[k0:k1]
    w = imu.gyro[k0:k1]
    f = imu.accel[k0:k1]
    dt = np.diff(t)[:, None]
    dth = np.vstack([np.zeros((1, 3)), 0.5 * (w[1:] + w[:-1]) * dt])
    dv = np.vstack([np.zeros((1, 3)), 0.5 * (f[1:] + f[:-1]) * dt])

    g = drive.gnss
    good = ~(g["stale"] | g["large_sigma"])
    st = g[(g.index >= t0s) & (g.index <= t1s) & good]
    ref = drive.reference
    r0 = ref[ref.index <= t1s].iloc[-1]
    pva0 = {"lat": float(st["lat"].mean()), "lon": float(st["lon"].mean()),
            "alt": float(st["alt"].mean()), "VN": 0.0, "VE": 0.0, "VD": 0.0,
            "roll": float(r0["roll"]), "pitch": float(r0["pitch"]),
            "heading": float(r0["heading"])}

    # levelling from the static accelerometer (for the report only)
    fs = imu.accel[(imu.t >= t0s) & (imu.t <= t1s)].mean(axis=0)
    lev = {"roll": math.degrees(math.atan2(-fs[1], -fs[2])),
           "pitch": math.degrees(math.atan2(fs[0], math.hypot(fs[1], fs[2])))}

    gn = g[(g.index >= t[0]) & (g.index <= t[-1]) & ~g["stale"]].copy()
    sh = np.hypot(gn["sigma_n"], gn["sigma_e"]) / math.sqrt(2.0)
    scale = np.maximum(1.0, sh / VEL_SIGMA_REF_H)
    for c, s in zip(("sigma_vn", "sigma_ve", "sigma_vd"), VEL_SIGMA):
        gn[c] = s * scale
    gn = gn[["lat", "lon", "alt", "sigma_n", "sigma_e", "sigma_d", "VN", "VE", "VD",
             "sigma_vn", "sigma_ve", "sigma_vd", "large_sigma"]]
    odo = drive.odometer
    odo = odo[(odo.index > t[0]) & (odo.index <= t[-1])]
    return dict(t=t, dtheta=dth, dv=dv, rates=(w, f), gnss=gn, pva0=pva0, t1=float(t[0]), odo=odo,
                t_end=float(t[-1]), levelling_deg=lev, n_stale_dropped=int(
                    (g["stale"] & (g.index >= t[0]) & (g.index <= t[-1])).sum()),
                ref_init_epoch=float(r0.name))


def outage_windows(t1: float, t_end: float, length: float) -> list[tuple[float, float]]:
    """``[t1 + 300 j, t1 + 300 j + length)``, j >= 1, ending before ``t_end``."""
    out = []
    j = 1
    while t1 + OUTAGE_PERIOD * j + length < t_end - 5.0:
        s = t1 + OUTAGE_PERIOD * j
        out.append((s, s + length))
        j += 1
    return out


def remove_outages(gnss: pd.DataFrame, windows) -> pd.DataFrame:
    keep = np.ones(len(gnss), dtype=bool)
    ti = gnss.index.to_numpy()
    for s, e in windows:
        keep &= ~((ti >= s) & (ti < e))
    return gnss[keep]


# ----------------------------------------------------------------------------- metrics
def resample(traj: pd.DataFrame, times: np.ndarray) -> pd.DataFrame:
    """Trajectory frame (lat .. heading, q_*) at ``times``: linear / slerp."""
    ti = traj.index.to_numpy(float)
    _, u = np.unique(ti, return_index=True)
    traj = traj.iloc[u]
    ti = ti[u]
    times = times[(times >= ti[0]) & (times <= ti[-1])]
    out = {c: np.interp(times, ti, traj[c].to_numpy(float))
           for c in ("lat", "lon", "alt", "VN", "VE", "VD")}
    q = traj[["q_w", "q_x", "q_y", "q_z"]].to_numpy(float)
    rot = Slerp(ti, Rotation.from_quat(q[:, [1, 2, 3, 0]]))(times)
    qq = rot.as_quat()[:, [3, 0, 1, 2]]
    qq *= np.where(qq[:, :1] < 0, -1.0, 1.0)
    # FRD body -> NED; ZYX Euler = heading, pitch, roll
    hpr = rot.as_euler("ZYX", degrees=True)
    out.update(roll=hpr[:, 2], pitch=hpr[:, 1], heading=np.mod(hpr[:, 0], 360.0),
               q_w=qq[:, 0], q_x=qq[:, 1], q_y=qq[:, 2], q_z=qq[:, 3])
    return pd.DataFrame(out, index=pd.Index(times, name="t"))


def errors(traj: pd.DataFrame, ref: pd.DataFrame) -> pd.DataFrame:
    est = resample(traj, ref.index.to_numpy(float))
    err = trajectory_errors(est, ref)
    err["horizontal"] = np.hypot(err["north"], err["east"])
    err["heading"] = (est["heading"] - ref.loc[est.index, "heading"] + 180.0) % 360.0 - 180.0
    return err


def rms(x) -> float:
    x = np.asarray(x, dtype=float)
    return float(np.sqrt(np.mean(x ** 2)))


def summary(err: pd.DataFrame, t_from: float) -> dict:
    e = err[err.index >= t_from]
    return {"horizontal_rms_m": rms(e["horizontal"]), "vertical_rms_m": rms(e["down"]),
            "heading_rms_deg": rms(e["heading"]),
            "horizontal_max_m": float(e["horizontal"].max()),
            "heading_max_abs_deg": float(e["heading"].abs().max()), "epochs": len(e)}


def drift(err: pd.DataFrame, windows) -> dict:
    ti = err.index.to_numpy()
    vals, grow = [], []
    h = err["horizontal"].to_numpy()
    for s, e in windows:
        k = np.flatnonzero(ti < e)
        k0 = np.flatnonzero(ti <= s)
        if k.size and k0.size:
            vals.append(float(h[k[-1]]))
            grow.append(float(h[k[-1]] - h[k0[-1]]))
    v = np.array(vals)
    return {"n": int(v.size), "median_m": float(np.median(v)) if v.size else math.nan,
            "max_m": float(v.max()) if v.size else math.nan,
            "growth_median_m": float(np.median(grow)) if grow else math.nan,
            "values_m": [round(x, 2) for x in vals]}


# ----------------------------------------------------------------------------- ours
def config() -> IntegrationConfig:
    return IntegrationConfig(
        states=15, filter="kf", dt_cov=0.1, sigma_pos=3.0, sigma_vel=0.1,
        sigma_att=(math.radians(0.1), math.radians(0.1), math.radians(0.5)),
        sigma_gyro_bias=NOISE["gyro_bias_sd"], sigma_accel_bias=NOISE["accel_bias_sd"],
        arw=NOISE["arw"], vrw=NOISE["vrw"], gyro_bias_instability=NOISE["gyro_bias_walk"],
        accel_bias_instability=NOISE["accel_bias_walk"], bias_model="random_walk",
        gate_probability=0.9999, feedback="closed", coning_samples=2, output_every=1)


def run_ours(inp: dict, gnss: pd.DataFrame, vehicle: bool = False):
    g = gnss.drop(columns=["large_sigma"])
    cfg, odo = config(), None
    if vehicle:
        cfg = dataclasses.replace(cfg, nhc=True, nhc_sigma=VEHICLE["nhc_sigma"],
                                  nhc_interval=VEHICLE["nhc_interval"],
                                  odometer_sigma=VEHICLE["odometer_sigma"],
                                  vehicle_mounting=inp["mounting"])
        odo = inp["odo"] if VEHICLE["odometer"] else None
    res = integrate((inp["t"], inp["dtheta"], inp["dv"]), g, inp["pva0"], cfg, odometer=odo)
    rej = res.rejected
    n_rej = {str(k): int(v) for k, v in rej["type"].value_counts().items()} if len(rej) else {}
    # navigator time of each GNSS update: the last trajectory row (attitude update) <= t_g
    tn = res.trajectory.index.to_numpy(float)
    tg = g.index.to_numpy(float)
    k = np.searchsorted(tn, tg + 1e-9, side="right") - 1
    lag = tg[k >= 0] - tn[k[k >= 0]]
    return res.trajectory, {"rejected": n_rej, "filter_seconds": res.timing["seconds"],
                            "gnss_minus_nav_time_s": float(np.median(lag)) if lag.size else
                            math.nan, "_innovations": res.innovations}


def velocity_lag(innov: pd.DataFrame, ref: pd.DataFrame) -> dict:
    """Effective lag of the INS velocity at the GNSS updates, from the innovations.

    A velocity compared ``τ`` too early gives ``ν = v_ins - v_gnss ≈ -a τ``; ``τ``
    is the least-squares fit of the accepted north/east velocity innovations on
    the SPAN horizontal acceleration (central differences of the 1 Hz velocity).
    """
    v = innov[(innov["type"] == "gnss_vel") & innov["accepted"]].set_index("t")
    rv = ref[["VN", "VE"]]
    acc = ((rv.shift(-1) - rv.shift(1)) / 2.0).reindex(v.index)
    x = np.r_[acc["VN"].to_numpy(float), acc["VE"].to_numpy(float)]
    y = np.r_[v["nu_1"].to_numpy(float), v["nu_2"].to_numpy(float)]
    m = np.isfinite(x) & np.isfinite(y)
    tau = float(-(x[m] @ y[m]) / (x[m] @ x[m])) if m.sum() > 10 else math.nan
    return {"velocity_innovation_lag_s": tau, "epochs": int(m.sum() // 2)}


# ----------------------------------------------------------------------------- pyins
def run_pyins(inp: dict, gnss: pd.DataFrame):
    from pyins import filters, inertial_sensor, measurements, strapdown, transform

    class EpochSigma:
        """Mixin: a pyins measurement with each epoch's own sigma (diagonal R)."""

        sigma_columns: tuple[str, str, str]

        def __init__(self, data):
            super().__init__(data, 1.0)
            self.sig = data[list(self.sigma_columns)].to_numpy(float)
            self.tix = {t: i for i, t in enumerate(data.index)}

        def compute_matrices(self, time, pva, error_model):
            if time not in self.tix:
                return None
            self.R = np.diag(self.sig[self.tix[time]] ** 2)
            return super().compute_matrices(time, pva, error_model)

    class EpochPosition(EpochSigma, measurements.Position):
        sigma_columns = ("sigma_n", "sigma_e", "sigma_d")

    class EpochVelocity(EpochSigma, measurements.NedVelocity):
        sigma_columns = ("sigma_vn", "sigma_ve", "sigma_vd")

    w, f = inp["rates"]
    imu = pd.DataFrame(np.hstack([w, f]), index=pd.Index(inp["t"], name="time"),
                       columns=["gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y", "accel_z"])
    inc = strapdown.compute_increments_from_imu(imu, "rate")
    p0 = inp["pva0"]
    pva = pd.Series({k: p0[k] for k in ("lat", "lon", "alt", "VN", "VE", "VD", "roll",
                                        "pitch", "heading")}, name=float(inp["t"][0]))
    gm = inertial_sensor.EstimationModel(bias_sd=NOISE["gyro_bias_sd"], noise=NOISE["arw"],
                                         bias_walk=NOISE["gyro_bias_walk"])
    am = inertial_sensor.EstimationModel(bias_sd=NOISE["accel_bias_sd"], noise=NOISE["vrw"],
                                         bias_walk=NOISE["accel_bias_walk"])
    g = gnss[gnss.index > inp["t"][0]]
    meas = [EpochPosition(g), EpochVelocity(g)]
    r = filters.run_feedback_filter(pva, 3.0, 0.1, 0.1, 0.5, inc, gm, am, meas,
                                    time_step=0.1, with_altitude=True)
    tr = r.trajectory.copy()
    q = Rotation.from_matrix(transform.mat_from_rph(tr[["roll", "pitch", "heading"]])
                             ).as_quat()[:, [3, 0, 1, 2]]
    tr["q_w"], tr["q_x"], tr["q_y"], tr["q_z"] = q.T
    return tr, {}


# ----------------------------------------------------------------------------- main
def run(root: str = DEFAULT_ROOT, duration: float | None = None, converge_s: float = 120.0,
        with_pyins: bool = True, outage_lengths=OUTAGE_LENGTHS) -> dict:
    tic = time.perf_counter()
    drive = read_kingston(root)
    inp = prepare(drive, duration)
    ref = drive.reference
    ref = ref[(ref.index >= inp["t1"]) & (ref.index <= inp["t_end"])]
    t_from = inp["t1"] + converge_s
    out = {
        "data": {"root": root, "imu_rate_hz": 10.0, "run_start_t": inp["t1"],
                 "run_end_t": inp["t_end"], "run_duration_s": inp["t_end"] - inp["t1"],
                 "gnss_epochs_used": len(inp["gnss"]),
                 "gnss_stale_dropped": inp["n_stale_dropped"],
                 "gnss_large_sigma_kept": int(inp["gnss"]["large_sigma"].sum())},
        "init": {"time": inp["t1"], "position": "mean of good GNSS fixes of the static interval",
                 "attitude": f"SPAN reference at t = {inp['ref_init_epoch']}",
                 "pva0": inp["pva0"], "levelling_deg": inp["levelling_deg"]},
        "settings": {"noise": {"arw_deg_sqrt_h": 0.25, "vrw_mps_sqrt_h": 0.1,
                               "gyro_bias_sd_deg_h": 3.0, "accel_bias_sd_mg": 3.0,
                               "gyro_bias_walk_deg_h_sqrt_s": 0.1,
                               "accel_bias_walk_mps2_sqrt_s": 1e-5},
                     "velocity_sigma_mps": list(VEL_SIGMA),
                     "velocity_sigma_scale": f"max(1, sigma_h / {VEL_SIGMA_REF_H} m)",
                     "stale": "dropped (both filters)", "large_sigma": "kept with own sigma",
                     "gate_probability_ours": 0.9999, "gate_pyins": "none",
                     "coning_samples_ours": config().coning_samples,
                     "metric_window": f"t >= t_start + {converge_s} s to the end",
                     "outages": {"period_s": OUTAGE_PERIOD, "lengths_s": list(outage_lengths),
                                 "first_at_s_after_start": OUTAGE_PERIOD}},
    }
    runners = ([("ours", run_ours)] + ([("pyins", run_pyins)] if with_pyins else [])
               + [("ours_nhc", lambda i, g: run_ours(i, g, vehicle=True))])
    for name, fn in runners:
        t_a = time.perf_counter()
        traj, info = fn(inp, inp["gnss"])
        if name == "ours":
            inp["mounting"] = estimate_mounting(traj)
        err = errors(traj, ref)
        innov = info.pop("_innovations", None)
        block = {"aided": summary(err, t_from), **info}
        if innov is not None:
            block["time_alignment"] = {"gnss_minus_nav_time_s": info.pop(
                "gnss_minus_nav_time_s"), **velocity_lag(innov, ref)}
            block.pop("gnss_minus_nav_time_s", None)
        for L in outage_lengths:
            win = outage_windows(inp["t1"], inp["t_end"], L)
            traj_o, info_o = fn(inp, remove_outages(inp["gnss"], win))
            info_o.pop("_innovations", None)
            info_o.pop("gnss_minus_nav_time_s", None)
            err_o = errors(traj_o, ref)
            block[f"outage_{int(L)}s"] = {"drift": drift(err_o, win),
                                          "aided_outside": summary(err_o, t_from), **info_o}
        block["runtime_s"] = time.perf_counter() - t_a
        out[name] = block
    out["settings"]["vehicle_mounting_deg"] = [math.degrees(a) for a in inp["mounting"]]
    out["runtime_s"] = time.perf_counter() - tic
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--root", default=DEFAULT_ROOT)
    ap.add_argument("--duration", type=float, default=None, help="seconds after the static end")
    ap.add_argument("--no-pyins", action="store_true")
    a = ap.parse_args(argv)
    if not Path(a.root).is_dir():
        print(json.dumps({"error": f"data folder not found: {a.root}"}))
        return 2
    print(json.dumps(run(a.root, a.duration, with_pyins=not a.no_pyins), indent=1,
                     default=float))
    return 0


if __name__ == "__main__":
    sys.exit(main())
