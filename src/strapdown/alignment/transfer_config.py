"""Options, result and MEMS grade of the transfer alignment
(:func:`strapdown.alignment.transfer.transfer_align`): :class:`TransferConfig`,
:class:`TransferResult`, :data:`MATCH_MODES`, :data:`UNKNOWN_MEMS_GRADE` and
:func:`mems_grade`.

MEMS grade (noise and initial bias σ)
-------------------------------------
The filter is only as good as its model of the MEMS. Defaults
(:data:`UNKNOWN_MEMS_GRADE`) are deliberately *pessimistic*, those of an
unknown consumer / industrial MEMS triad (gyro bias σ 1000 °/h, ARW 1 °/√h,
accelerometer bias σ 20 mg, VRW 0.3 m/s/√h; assumed values, cf. Groves 2nd
ed. table 4.1 for the grade ranges): an optimistic grade (a tactical 5 °/h
prior for a 500 °/h gyro) makes the predicted innovations far too small, the
χ² gate rejects the true ones and the filter locks itself out. A preset of
:mod:`strapdown.imu.presets` gives the grade through :func:`mems_grade`:
ARW/VRW from the preset's white noise, the bias random walk ``B / sqrt(900 s)``
from its bias instability ``B`` (``B`` reached in 15 min) unless it has a rate
random walk, and the initial bias σ ``sqrt(b^2 + b_to^2 + (10 B)^2)`` from the
fixed bias ``b``, the turn-on σ ``b_to`` and ``10 B`` (run-to-run bias of MEMS
datasheets is typically an order of magnitude above the in-run instability;
assumed).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import NDArray

__all__ = ["TransferConfig", "TransferResult", "mems_grade", "UNKNOWN_MEMS_GRADE",
           "MATCH_MODES"]

_MATCHES = ("position", "velocity", "attitude")
#: Short names of the matching modes (command line ``--match``).
MATCH_MODES = {"velocity": ("position", "velocity"), "position": ("position",),
               "attitude": ("attitude",), "both": ("position", "velocity", "attitude")}
_DEG_H = math.radians(1.0) / 3600.0
_MG = 9.80665e-3

#: Grade assumed for an unknown MEMS triad (pessimistic: consumer / industrial
#: MEMS; assumed values): initial bias σ, noise densities and bias random walks (SI).
UNKNOWN_MEMS_GRADE: dict[str, float] = {
    "sigma_gyro_bias": 1000.0 * _DEG_H,           # 0.28 deg/s
    "sigma_accel_bias": 20.0 * _MG,                # 20 mg
    "arw": math.radians(1.0) / 60.0,               # 1 deg/sqrt(h)
    "vrw": 0.3 / 60.0,                             # 0.3 m/s/sqrt(h)
    "gyro_bias_instability": 20.0 * _DEG_H / 30.0,  # 20 deg/h in 15 min
    "accel_bias_instability": 0.5 * _MG / 30.0,     # 0.5 mg in 15 min
}


def mems_grade(preset: str) -> dict[str, float]:
    """Transfer-filter MEMS grade from a preset of :mod:`strapdown.imu.presets`.

    Returns the :class:`TransferConfig` keys ``arw, vrw`` (the preset's white
    noise, mean over the axes), ``gyro_bias_instability,
    accel_bias_instability`` (its rate random walk if it has one, else
    ``B / sqrt(900 s)`` from the bias instability ``B``) and
    ``sigma_gyro_bias, sigma_accel_bias`` (``sqrt(b^2 + b_to^2 + (10 B)^2)``,
    see the module notes), SI units.

    Raises
    ------
    ConfigError
        Unknown preset (the message lists the presets).
    """
    from ..imu.model import ImuModel
    m = ImuModel.from_preset(preset)
    out: dict[str, float] = {}
    for triad, key, nkey in ((m.gyro, "gyro", "arw"), (m.accel, "accel", "vrw")):
        def mean(v):
            return float(np.sqrt(np.mean(np.square(np.asarray(v, float)))))
        B = mean(triad.bias_instability)
        rw = mean(triad.random_walk)
        out[nkey] = mean(triad.white_noise)
        out[f"{key}_bias_instability"] = rw if rw > 0 else B / 30.0
        s0 = math.sqrt(mean(triad.bias) ** 2 + mean(triad.bias_turn_on) ** 2 + (10 * B) ** 2)
        out[f"sigma_{key}_bias"] = s0 if s0 > 0 else UNKNOWN_MEMS_GRADE[f"sigma_{key}_bias"]
    for k in ("arw", "vrw"):
        if not out[k] > 0:
            out[k] = UNKNOWN_MEMS_GRADE[k]
    return out


@dataclass(frozen=True)
class TransferConfig:
    """Options of :func:`transfer_align` (SI units, radians).

    Parameters
    ----------
    lever_arm
        Guess of the MEMS position relative to the base reference point, in
        base body axes (FRD) [m].
    sigma_lever_arm
        Initial σ of the lever arm, per axis [m].
    mounting
        Guess of the MEMS mounting (roll, pitch, yaw of the MEMS axes relative
        to the base axes, ``C_bm = mat_from_rph(...)``) [rad].
    sigma_mounting
        Initial σ of the mounting, per axis (scalar or 3) [rad].
    match
        Measurements used: a non-empty subset of ``"position"``,
        ``"velocity"``, ``"attitude"`` (attitude alone leaves the velocity
        and the accelerometer biases unobserved).
    dt_match
        Matching interval [s] (base epochs are thinned to it).
    sigma_base_pos, sigma_base_vel, sigma_base_att
        Measurement σ of the base position [m], velocity [m/s] and attitude
        [rad] (base errors plus flexure / vibration of the lever arm and the
        time-tagging error times the rates).
    sigma_vel0
        Initial σ of the MEMS velocity error [m/s] (base velocity error plus
        the lever-arm velocity of the guess).
    sigma_gyro_bias, sigma_accel_bias
        Initial σ of the MEMS gyro [rad/s] and accelerometer [m/s^2] biases
        (default :data:`UNKNOWN_MEMS_GRADE`; a preset: :func:`mems_grade`).
    arw, vrw, gyro_bias_instability, accel_bias_instability
        MEMS noise: angle / velocity random walk [rad/sqrt(s), m/s/sqrt(s)]
        and bias random-walk densities [rad/s/sqrt(s), m/s^2/sqrt(s)].
    mounting_noise
        Random-walk density of the mounting [rad/sqrt(s)] (0: rigid).
    gate_probability
        χ² gate of each update (None: no gate, and no lock-out handling).
    coning_samples
        Samples per attitude update of the MEMS navigator.
    recovery
        Handle a lock-out by covariance inflation and re-initialisation
        (module notes); False: only report it.
    lockout_run, lockout_window, lockout_fraction
        Lock-out triggers: consecutive rejected updates of one type; the
        window [s] and the rejected fraction in it.
    inflation_factor
        Covariance inflation ``P <- k P`` on a lock-out.
    max_rejected_fraction, max_mean_nis, max_prior_ratio
        Degraded-result limits: the fraction of rejected updates (whole run,
        and last quarter), the mean ``NIS / m`` of the accepted updates of the
        last quarter, and the largest distance of a bias, mounting or lever-arm
        estimate from its prior in prior σ.
    """

    lever_arm: Any = (0.0, 0.0, 0.0)
    sigma_lever_arm: float = 0.1
    mounting: Any = (0.0, 0.0, 0.0)
    sigma_mounting: Any = math.radians(3.0)
    match: tuple[str, ...] = ("position", "velocity")
    dt_match: float = 0.1
    sigma_base_pos: float = 0.05
    sigma_base_vel: float = 0.02
    sigma_base_att: float = math.radians(0.05)
    sigma_vel0: float = 0.1
    sigma_gyro_bias: float = UNKNOWN_MEMS_GRADE["sigma_gyro_bias"]
    sigma_accel_bias: float = UNKNOWN_MEMS_GRADE["sigma_accel_bias"]
    arw: float = UNKNOWN_MEMS_GRADE["arw"]
    vrw: float = UNKNOWN_MEMS_GRADE["vrw"]
    gyro_bias_instability: float = UNKNOWN_MEMS_GRADE["gyro_bias_instability"]
    accel_bias_instability: float = UNKNOWN_MEMS_GRADE["accel_bias_instability"]
    mounting_noise: float = 0.0
    gate_probability: float | None = 0.9999
    coning_samples: int = 2
    recovery: bool = True
    lockout_run: int = 10
    lockout_window: float = 5.0
    lockout_fraction: float = 0.5
    inflation_factor: float = 10.0
    max_rejected_fraction: float = 0.5
    max_mean_nis: float = 3.0
    max_prior_ratio: float = 5.0

    def __post_init__(self) -> None:
        match = (self.match,) if isinstance(self.match, str) else tuple(self.match)
        object.__setattr__(self, "match", match)
        bad = set(match) - set(_MATCHES)
        if bad or not match:
            raise ValueError(f"match must be a non-empty subset of {_MATCHES}, got {self.match!r}")
        for key in ("sigma_lever_arm", "dt_match", "sigma_base_pos", "sigma_base_vel",
                    "sigma_base_att", "sigma_vel0", "sigma_gyro_bias", "sigma_accel_bias",
                    "lockout_window", "max_mean_nis", "max_prior_ratio"):
            v = float(getattr(self, key))
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"{key} must be finite and > 0, got {v!r}")
        for key in ("arw", "vrw", "gyro_bias_instability", "accel_bias_instability",
                    "mounting_noise"):
            v = float(getattr(self, key))
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f"{key} must be finite and >= 0, got {v!r}")
        if not (isinstance(self.lockout_run, int) and self.lockout_run >= 1):
            raise ValueError(f"lockout_run must be an integer >= 1, got {self.lockout_run!r}")
        for key in ("lockout_fraction", "max_rejected_fraction"):
            v = float(getattr(self, key))
            if not 0 < v <= 1:
                raise ValueError(f"{key} must be in (0, 1], got {v!r}")
        if not (math.isfinite(self.inflation_factor) and self.inflation_factor > 1):
            raise ValueError(f"inflation_factor must be > 1, got {self.inflation_factor!r}")
        s = np.broadcast_to(np.asarray(self.sigma_mounting, float), (3,))
        if not np.all(np.isfinite(s) & (s > 0)):
            raise ValueError("sigma_mounting must be finite and > 0")


@dataclass
class TransferResult:
    """Output of :func:`transfer_align`.

    Attributes
    ----------
    epochs : DataFrame
        Per matching epoch (index ``t``): the corrected MEMS solution
        (``lat, lon`` [deg], ``alt``, ``VN, VE, VD``, ``roll, pitch, heading``
        [deg], ``q_w..q_z`` = ``q_nm``), the σ of its attitude error
        ``sigma_att_n, sigma_att_e, sigma_att_d`` [rad], the mounting estimate
        ``mount_roll, mount_pitch, mount_yaw`` [rad] with σ ``sigma_mount_x,
        _y, _z`` [rad] (small-angle errors about the base axes; for mounting
        angles of a few degrees they equal the σ of roll, pitch, yaw to first
        order), the lever arm ``lever_x, _y, _z`` [m] (base axes) with
        ``sigma_lever_x..z``, the biases ``bg_x..z`` [rad/s], ``ba_x..z``
        [m/s^2] and their ``sigma_bg_*``, ``sigma_ba_*``.
    mounting, sigma_mounting : ndarray (3,)
        Final mounting (roll, pitch, yaw) [rad] and σ [rad].
    lever_arm, sigma_lever_arm : ndarray (3,)
        Final lever arm in base axes [m] and σ [m].
    gyro_bias, accel_bias, sigma_gyro_bias, sigma_accel_bias : ndarray (3,)
        Final MEMS bias estimates and σ.
    covariance : ndarray (21, 21)
        Final error covariance (state order in the module notes).
    innovations : DataFrame
        ``t, type, accepted, nis, dof`` per update.
    info : dict
        ``epochs``, ``rejected`` (count), ``report`` (rejection report:
        ``updates, rejected, rejected_fraction, max_nis`` overall and per
        type under ``by_type``, ``mean_nis_last`` = mean NIS/m of the accepted
        updates of the last quarter, ``rejected_fraction_last``),
        ``degraded`` (bool) and ``warnings`` (list of str).
    events : DataFrame
        Health-monitor actions: ``t, reason, action`` (``"inflate"`` or
        ``"reinit"``), ``reset`` (what was changed).
    """

    epochs: pd.DataFrame
    mounting: NDArray
    sigma_mounting: NDArray
    lever_arm: NDArray
    sigma_lever_arm: NDArray
    gyro_bias: NDArray
    accel_bias: NDArray
    sigma_gyro_bias: NDArray
    sigma_accel_bias: NDArray
    covariance: NDArray
    innovations: pd.DataFrame
    info: dict = field(default_factory=dict)
    events: pd.DataFrame = field(default_factory=lambda: pd.DataFrame(
        columns=["t", "reason", "action", "reset"]))
