"""Kingston 2008 real drive with the library's defaults, against SPAN and pyins.

Run from the repository root (data in ``../shared/data/kingston-2008``)::

    python benchmarks/kingston_defaults.py [--root DIR] [--duration S] [--no-pyins]

Prints one JSON object; writes nothing.

What a newcomer does, and nothing more
--------------------------------------
``benchmarks/kingston_drive.py`` runs this drive with noise tuned for it and the
attitude copied from the SPAN reference. Here:

* data straight from the raw files through :func:`strapdown.io.kingston.read_kingston`
  (stale and large-σ GNSS epochs are *kept*: finding them is the filter's job);
* the filter configuration is the one ``strapdown navigate`` makes with no
  ``--config`` (:func:`strapdown.workflows.navigate_config.data_integration_config`):
  the sensor class chosen from the record's static start
  (:mod:`strapdown.estimation.sensor_class`), an unknown lever arm estimated;
  ``--preset NAME`` gives it ``[integration] imu = NAME`` instead;
* initialisation: :func:`strapdown.alignment.auto.auto_initialize` with that
  sensor class, as ``navigate`` calls it (levelling over the static start, the
  heading from the GNSS track at the first straight motion checked against
  velocity matching); if it fails, the run fails;
* GNSS velocity: the reader gives none of its σ and ``integrate`` refuses a
  velocity without σ, so the run ``ours`` uses the positions only (what a
  newcomer gets to run); ``ours_vel`` adds the velocity with the data-sheet
  σ 0.1 m/s horizontal, 0.2 m/s vertical (the figure a newcomer would look
  up), the same for every epoch;
* ``ours_inmotion``: the library's own in-motion alignment
  (:func:`strapdown.alignment.inmotion.inmotion_align` with ``InMotionConfig()``),
  same GNSS frame as ``ours_vel``, run from the static end;
* ``pyins``: pyins 1.0 has no default noise; it gets the tuned noise of
  ``kingston_drive.NOISE`` (so the comparison flatters pyins), our initial state
  and the ``ours_vel`` GNSS frame (stale epochs kept; no gate in pyins).

Windows and outages are those of ``kingston_drive.py`` (reused from it): metrics
from the static end + 120 s to the end; outages of 30 s and 60 s every 300 s
from the static end; drift = horizontal error at the last reference epoch before
the outage ends. Targets (issue 13 item 7): horizontal RMS and 60 s drift no
worse than the tuned run (1.15 m; 5.9 / 10.8 m median / max) and no worse than
pyins.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pandas as pd

sys.path.insert(0, str(Path(__file__).resolve().parent))
import kingston_drive as kd

from strapdown.alignment.auto import auto_initialize
from strapdown.estimation.integration import IntegrationConfig, integrate
from strapdown.io.kingston import DEFAULT_ROOT, read_kingston

#: Data-sheet GNSS velocity σ [m/s] (N, E, D) for ``ours_vel`` and pyins.
VEL_SIGMA = (0.1, 0.1, 0.2)
#: The tuned figures of ``kingston_drive.py`` (whole drive) that the defaults must meet.
TUNED = {"horizontal_rms_m": 1.15, "drift_60s_median_m": 5.9, "drift_60s_max_m": 10.8}


def auto_init(t: np.ndarray, dtheta: np.ndarray, dv: np.ndarray, gnss: pd.DataFrame,
              cfg: IntegrationConfig) -> dict:
    """:func:`strapdown.alignment.auto.auto_initialize` with the sensor class of ``cfg``, as
    ``strapdown navigate`` calls it, as a dict (``pva0``, ``k0``, ``sigma`` for
    :class:`IntegrationConfig`, ``method``, ``report``). A failure is the result: it
    propagates (a newcomer's ``navigate`` would stop there too)."""
    a = auto_initialize(t, dtheta, dv, gnss, arw=cfg.arw, vrw=cfg.vrw,
                        gyro_bias=cfg.sigma_gyro_bias, accel_bias=cfg.sigma_accel_bias,
                        lever_arm=cfg.lever_arm)
    return {"pva0": dict(a.pva0), "k0": int(np.searchsorted(t, a.t_start - 1e-9)),
            "sigma": {"sigma_pos": tuple(map(float, a.sigma_pos)),
                      "sigma_vel": tuple(map(float, a.sigma_vel)),
                      "sigma_att": tuple(map(float, a.sigma_att))},
            "method": f"strapdown.alignment.auto.auto_initialize ({a.method})",
            "report": a.report}


def default_config(preset: str | None = None, data: tuple | None = None,
                   with_info: bool = False):
    """The configuration ``strapdown navigate`` uses with no ``--config``, or with
    ``[integration] imu = preset``: an unknown sensor gets the class its static start
    shows when ``data = (t, dtheta, dv, gnss)`` is given (else the consumer-MEMS
    noise), an unknown lever arm is estimated, ...
    (:func:`strapdown.workflows.navigate_config.data_integration_config`); ``with_info``: also
    how the sensor was chosen."""
    from strapdown.workflows.navigate_config import (data_integration_config,
                                                     integration_config, load_navigate_config)
    table = dict(load_navigate_config(None)[1])
    if preset:
        table["imu"] = preset
    cfg, info = (data_integration_config(*data, table) if data is not None
                 else (integration_config(table, {}), {"class": "consumer_mems"}))
    return (cfg, info) if with_info else cfg


def _from(t: np.ndarray, dtheta: np.ndarray, dv: np.ndarray, k0: int, k1: int):
    """Increments of samples ``k0 .. k1-1`` as a record of their own (its first row only
    marks the start)."""
    d_th, d_v = dtheta[k0:k1].copy(), dv[k0:k1].copy()
    d_th[0] = 0.0
    d_v[0] = 0.0
    return t[k0:k1], d_th, d_v


def prepare(drive, duration: float | None = None) -> dict:
    """Inputs of every run (see the module notes)."""
    t0s, t1s = drive.static_interval
    imu = drive.imu
    t_end = imu.t[-1] if duration is None else min(imu.t[-1], t1s + duration)
    ta, dtha, dva = imu.increments()
    ga = drive.gnss[["lat", "lon", "alt", "sigma_n", "sigma_e", "sigma_d", "VN", "VE",
                     "VD"]].copy()
    for c, s in zip(("sigma_vn", "sigma_ve", "sigma_vd"), VEL_SIGMA):
        ga[c] = s
    g_in = ga[(ga.index >= ta[0]) & (ga.index <= ta[-1])]
    # the configuration navigate makes for this record (sensor class from its static start)
    cfg0, cfg_info = default_config(None, (ta, dtha, dva, g_in), with_info=True)
    init = auto_init(ta, dtha, dva, g_in, cfg0)
    k0 = init["k0"]
    k1 = int(np.searchsorted(imu.t, t_end, side="right"))
    t, dth, dv = _from(ta, dtha, dva, k0, k1)
    w, f = imu.gyro[k0:k1], imu.accel[k0:k1]
    g = drive.gnss
    g = g[(g.index >= t[0]) & (g.index <= t[-1])]
    pos = g[["lat", "lon", "alt", "sigma_n", "sigma_e", "sigma_d"]]
    vel = g[["lat", "lon", "alt", "sigma_n", "sigma_e", "sigma_d", "VN", "VE", "VD"]].copy()
    for c, s in zip(("sigma_vn", "sigma_ve", "sigma_vd"), VEL_SIGMA):
        vel[c] = s
    # the static-end start for ours_inmotion
    ts, dths, dvs = _from(ta, dtha, dva, int(np.searchsorted(imu.t, t1s, side="left")), k1)
    gs = drive.gnss[(drive.gnss.index >= ts[0]) & (drive.gnss.index <= ts[-1])]
    gs = gs[["lat", "lon", "alt", "sigma_n", "sigma_e", "sigma_d", "VN", "VE", "VD"]].copy()
    for c, s in zip(("sigma_vn", "sigma_ve", "sigma_vd"), VEL_SIGMA):
        gs[c] = s
    return dict(t=t, dtheta=dth, dv=dv, rates=(w, f), gnss_pos=pos, gnss_vel=vel,
                pva0=init["pva0"], init=init, cfg=cfg0, cfg_info=cfg_info, t1=float(t1s), t_start=float(t[0]),
                t_end=float(t[-1]), static_run=(ts, dths, dvs), gnss_static=gs,
                n_stale_kept=int(g["stale"].sum()), n_large_sigma_kept=int(
                    g["large_sigma"].sum()))


def _rejected(res, n_meas: int) -> dict:
    rej = res.rejected
    by = {str(k): int(v) for k, v in rej["type"].value_counts().items()} if len(rej) else {}
    out = {"by_type": by, "fraction": len(rej) / max(n_meas, 1)}
    inn = res.innovations
    if len(inn):
        last = inn[inn["t"] >= inn["t"].max() - 300.0]
        out["fraction_last_300s"] = float(1.0 - last["accepted"].mean())
    return out


def run_ours(inp: dict, gnss: pd.DataFrame, preset: str | None = None):
    # defaults, with the initial σ of the auto-initialisation when it was used
    cfg = dataclasses.replace(default_config(preset) if preset else inp["cfg"],
                              **inp["init"]["sigma"])
    with warnings.catch_warnings(record=True) as wlist:
        warnings.simplefilter("always")
        res = integrate((inp["t"], inp["dtheta"], inp["dv"]), gnss, inp["pva0"], cfg)
    info = {"rejected": _rejected(res, len(res.innovations)),
            "warnings": sorted({str(w.message)[:200] for w in wlist})[:3],
            "filter_seconds": res.timing["seconds"]}
    return res.trajectory, info


def run_inmotion(inp: dict, gnss: pd.DataFrame, preset: str | None = None):
    from strapdown.alignment.inmotion import InMotionConfig, inmotion_align

    ts, dth, dv = inp["static_run"]
    g = gnss[(gnss.index >= ts[0]) & (gnss.index <= ts[-1])]
    with warnings.catch_warnings(record=True) as wlist:
        warnings.simplefilter("always")
        r = inmotion_align((ts, dth, dv), g, InMotionConfig(
            integration=default_config(preset) if preset else inp["cfg"]))
    res = r.integration if hasattr(r, "integration") else r.result
    return res.trajectory, {"rejected": _rejected(res, len(res.innovations)),
                            "warnings": sorted({str(w.message)[:200] for w in wlist})[:3]}


def run_pyins(inp: dict, gnss: pd.DataFrame):
    return kd.run_pyins(inp, gnss)


def run(root: str = DEFAULT_ROOT, duration: float | None = None, converge_s: float = 120.0,
        with_pyins: bool = True, preset: str | None = None,
        outage_lengths=kd.OUTAGE_LENGTHS, runs=("ours", "ours_vel", "ours_inmotion",
                                                  "pyins")) -> dict:
    tic = time.perf_counter()
    drive = read_kingston(root)
    inp = prepare(drive, duration)
    ref = drive.reference
    ref = ref[(ref.index >= inp["t1"]) & (ref.index <= inp["t_end"])]
    t_from = inp["t1"] + converge_s
    out = {"data": {"root": root, "static_end_t": inp["t1"], "run_start_t": inp["t_start"],
                    "run_end_t": inp["t_end"], "gnss_stale_kept": inp["n_stale_kept"],
                    "gnss_large_sigma_kept": inp["n_large_sigma_kept"]},
           "init": {k: v for k, v in inp["init"].items() if k not in ("k0", "auto_report")},
           "config": (f"navigate defaults, sensor class from the static start: "
                      f"{inp['cfg_info']['class']}" if not preset
                      else f"navigate defaults with [integration] imu = {preset!r}"),
           "targets": TUNED,
           "metric_window": f"t >= static end + {converge_s} s"}
    r0 = drive.reference[drive.reference.index <= inp["t_start"]].iloc[-1]
    out["init"]["span_at_start_deg"] = [float(r0["roll"]), float(r0["pitch"]),
                                        float(r0["heading"])]
    runners = {"ours": lambda g: run_ours(inp, g["pos"], preset),
               "ours_vel": lambda g: run_ours(inp, g["vel"], preset),
               "ours_inmotion": lambda g: run_inmotion(inp, g["static"], preset),
               "pyins": lambda g: run_pyins(inp, g["vel"])}
    for name in runs:
        if name == "pyins" and not with_pyins:
            continue
        t_a = time.perf_counter()
        frames = {"pos": inp["gnss_pos"], "vel": inp["gnss_vel"], "static": inp["gnss_static"]}
        try:
            traj, info = runners[name](frames)
        except Exception as exc:  # noqa: BLE001 - a failing run is a result
            out[name] = {"error": f"{type(exc).__name__}: {exc}"}
            continue
        err = kd.errors(traj, ref)
        block = {"aided": kd.summary(err, t_from), **info}
        for L in outage_lengths:
            win = kd.outage_windows(inp["t1"], inp["t_end"], L)
            fr = {k: kd.remove_outages(v, win) for k, v in frames.items()}
            try:
                traj_o, info_o = runners[name](fr)
            except Exception as exc:  # noqa: BLE001
                block[f"outage_{int(L)}s"] = {"error": f"{type(exc).__name__}: {exc}"}
                continue
            err_o = kd.errors(traj_o, ref)
            block[f"outage_{int(L)}s"] = {"drift": kd.drift(err_o, win),
                                          "aided_outside": kd.summary(err_o, t_from),
                                          "rejected": info_o.get("rejected")}
        block["runtime_s"] = time.perf_counter() - t_a
        out[name] = block
    verdict = {}
    for name in ("ours", "ours_vel", "ours_inmotion"):
        b = out.get(name, {})
        if "aided" not in b or "outage_60s" not in b or "drift" not in b["outage_60s"]:
            continue
        d60 = b["outage_60s"]["drift"]
        v = {"h_rms_le_tuned": b["aided"]["horizontal_rms_m"] <= TUNED["horizontal_rms_m"],
             "drift60_median_le_tuned": d60["median_m"] <= TUNED["drift_60s_median_m"],
             "drift60_max_le_tuned": d60["max_m"] <= TUNED["drift_60s_max_m"]}
        p = out.get("pyins", {})
        if "aided" in p and "drift" in p.get("outage_60s", {}):
            v["h_rms_le_pyins"] = b["aided"]["horizontal_rms_m"] <= p["aided"][
                "horizontal_rms_m"]
            v["drift60_median_le_pyins"] = d60["median_m"] <= p["outage_60s"]["drift"][
                "median_m"]
        verdict[name] = v
    out["verdict"] = verdict
    out["runtime_s"] = time.perf_counter() - tic
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--root", default=DEFAULT_ROOT)
    ap.add_argument("--duration", type=float, default=None, help="seconds after the static end")
    ap.add_argument("--no-pyins", action="store_true")
    ap.add_argument("--preset", default=None, help="[integration] imu = PRESET")
    a = ap.parse_args(argv)
    if not Path(a.root).is_dir():
        print(json.dumps({"error": f"data folder not found: {a.root}"}))
        return 2
    print(json.dumps(run(a.root, a.duration, with_pyins=not a.no_pyins, preset=a.preset),
                     indent=1, default=float))
    return 0


if __name__ == "__main__":
    sys.exit(main())
