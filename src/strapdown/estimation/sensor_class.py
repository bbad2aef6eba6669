"""The class of an unknown sensor from the static start of its own record.

A user who does not say which IMU they have gets, by default, the pessimistic
consumer-MEMS noise (:data:`~strapdown.estimation.sensor_noise.CONSUMER_MEMS`).
When the record starts at rest for at least :data:`MIN_STATIC` seconds, the
data say more, and :func:`select_sensor_class` uses it (the same evidence an
engineer reads off a static test, cf. IEEE Std 952 and Groves 2nd ed. sec. 4.4):

- white noise: the scatter of 1 s block means of the rate and the specific
  force, ``N ≈ std(block means) · sqrt(1 s)`` per axis (largest axis; any sway
  or vibration of the parked vehicle counts too, so this over-estimates);
- gyro bias: the inconsistency of the mean rate, levelled, with the Earth rate
  (``max(| |ω_h| - Ω cos φ |, |ω_z + Ω sin φ|)``): a lower bound of the bias;
- accelerometer bias: ``| |f̄| - g(φ, h) |`` (bias along the vertical).

The classes are the presets of :mod:`strapdown.imu.presets` mapped by
:func:`~strapdown.estimation.sensor_noise.noise_from_preset`, tried from the
quietest (smallest mapped ARW) up; the first one the evidence does not
contradict is chosen:

``N_ω <= k σ_ARW``, ``N_f <= k σ_VRW`` (``k = 1.5``: a class much quieter than
the record is not chosen; the mapped σ already hold the unmodelled in-motion
terms), ``e_ω <= 3 σ_bg + 3 N_ω / sqrt(T)``, ``e_f <= 3 σ_ba + 3 N_f / sqrt(T) +
2 mm/s²`` (normal-gravity model error). On the simulated records of the tests an
HG1700 is classed HG1700, an ADIS16485 ADIS16485, a navigation-grade IMU a class
no quieter; the parked Kingston car (engine on, 0.9 °/√h of sway in the 1 s
means) the STIM300 class.

None contradicts it: the consumer-MEMS class. A static test cannot show the
bias instability, the scale factor or the misalignment; the class supplies
them, and the lock-out recovery of :mod:`strapdown.estimation.health` (with
its Q increase on recurring events) is the safety net if the class is too
good on the move.
"""
from __future__ import annotations

import math
from functools import lru_cache
from typing import Any

import numpy as np

from .sensor_noise import CONSUMER_MEMS, SensorNoise, noise_from_preset

__all__ = ["MIN_STATIC", "static_evidence", "select_sensor_class"]

#: Shortest static start [s] from which the class is chosen (30 blocks of 1 s).
MIN_STATIC = 30.0


def static_evidence(t: np.ndarray, dtheta: np.ndarray, dv: np.ndarray, t_end: float,
                    lat_deg: float, alt: float = 0.0) -> dict[str, float] | None:
    """White noise and bias evidence of the static interval ``[t[0], t_end]``
    (module notes; SI: rad/√s, m/s/√s, rad/s, m/s²), or None if it is shorter
    than :data:`MIN_STATIC`. The white noise is the density that
    :func:`~strapdown.alignment.analytic.check_stationary` estimates from 1 s
    block means (largest axis)."""
    from ..alignment.imu_input import earth_rate_inconsistency, level_from_force, mean_rates
    from ..alignment.stationarity import check_stationary
    k = int(np.searchsorted(t, t_end, side="right"))
    if k < 3 or float(t[k - 1] - t[0]) < MIN_STATIC - 1e-9:
        return None
    rows = slice(0, k)
    rep = check_stationary(t, dtheta, dv, math.radians(lat_deg), alt, rows=rows, block=1.0)
    w_b, f_b, T = mean_rates(t, dtheta, dv, rows)
    roll, pitch = level_from_force(f_b)
    return {"duration": T, "arw": float(np.max(rep.arw)), "vrw": float(np.max(rep.vrw)),
            "gyro_bias_evidence": earth_rate_inconsistency(w_b, roll, pitch,
                                                           math.radians(lat_deg)),
            "accel_bias_evidence": abs(float(np.linalg.norm(f_b)) - rep.gravity)}


#: ``[imu]`` overrides of the class models: no bandwidth filter. The noise mapping
#: does not use the sensor dynamics (:func:`~strapdown.estimation.sensor_noise.noise_from_model`
#: lists them as not converted), so the classes are those of the presets as they are,
#: and the model is built without discretising the filter (which imports scipy.signal,
#: with scipy.stats, interpolate and integrate: ~27 MB of a streamed ``navigate`` run).
_NO_DYNAMICS = {"gyro": {"bandwidth": False}, "accel": {"bandwidth": False}}


@lru_cache(maxsize=8)
def _classes(states: int) -> tuple[tuple[str, SensorNoise], ...]:
    from ..imu.presets import preset_names
    out = [(name, noise_from_preset(name, states, **_NO_DYNAMICS)) for name in preset_names()]
    out.sort(key=lambda c: c[1].arw)
    return tuple(out)


def select_sensor_class(evidence: dict[str, float], states: int = 15, factor: float = 1.5
                        ) -> tuple[SensorNoise, dict[str, Any]]:
    """The quietest preset class the static ``evidence`` does not contradict (module
    notes), else :data:`CONSUMER_MEMS`; returns it with a JSON-friendly report (the
    evidence in catalogue units and the reason each quieter class was rejected)."""
    T = float(evidence["duration"])
    nw, nf = evidence["arw"], evidence["vrw"]
    ew, ef = evidence["gyro_bias_evidence"], evidence["accel_bias_evidence"]
    d_h = math.degrees(1.0) * 3600.0
    report: dict[str, Any] = {
        "static_s": T, "arw_deg_sqrt_h": math.degrees(nw) * 60.0, "vrw_m_s_sqrt_h": nf * 60.0,
        "gyro_bias_evidence_deg_h": ew * d_h, "accel_bias_evidence_mg": ef / 9.80665e-3,
        "rejected": {}}
    for name, c in _classes(int(states)):
        why = []
        if nw > factor * c.arw:
            why.append(f"rate noise {math.degrees(nw) * 60:.3g} deg/sqrt(h) > {factor:g} x "
                       f"{math.degrees(c.arw) * 60:.3g}")
        if nf > factor * c.vrw:
            why.append(f"force noise {nf * 60:.3g} m/s/sqrt(h) > {factor:g} x {c.vrw * 60:.3g}")
        if ew > 3.0 * c.sigma_gyro_bias + 3.0 * nw / math.sqrt(T):
            why.append(f"Earth-rate inconsistency {ew * d_h:.3g} deg/h > 3 sigma "
                       f"({c.sigma_gyro_bias * d_h:.3g} deg/h)")
        if ef > 3.0 * c.sigma_accel_bias + 3.0 * nf / math.sqrt(T) + 2e-3:
            why.append(f"|f| - g {ef / 9.80665e-3:.3g} mg > 3 sigma "
                       f"({c.sigma_accel_bias / 9.80665e-3:.3g} mg)")
        if not why:
            report["class"] = name
            return c, report
        report["rejected"][name] = "; ".join(why)
    report["class"] = "consumer_mems"
    return CONSUMER_MEMS, report
