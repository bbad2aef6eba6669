"""IMU sensor error model and presets.

:class:`ImuModel` turns ideal IMU output (increments or rates, ``(n, 3)``
arrays at the sensor rate) into simulated measurements with the error groups
of thesis §3.4-3.5: biases (fixed, turn-on, in-run bias instability as flicker
noise — a sum of Gauss–Markov processes with a flat Allan floor ``0.664 B`` —
or a single Gauss–Markov process, random walk), white noise (ARW/VRW), scale
factor (linear, asymmetric, quadratic, temperature), misalignment by the angle
pairs ``(alpha_i, beta_i)`` and a cross-coupling matrix, gyro g-sensitivity,
accelerometer size effect, limited bandwidth (the thesis RVG gyro by default),
saturation and quantization with carried residual. Parameters are SI inside
(:class:`TriadErrors`) and catalogue units at the boundary
(:meth:`ImuModel.from_config`, :data:`IMU_SCHEMA`, :data:`PRESETS`).

Example::

    import numpy as np
    from strapdown.imu import ImuModel
    model = ImuModel.from_preset("stim300")
    gyro_meas, accel_meas = model.apply(t, dtheta, dv, "increments",
                                        rng=np.random.default_rng(1))
"""
from strapdown.imu.benchmark import BenchmarkResult, benchmark_apply
from strapdown.imu.model import ImuModel
from strapdown.imu.model_config import IMU_SCHEMA, QuantitySpec
from strapdown.imu.noise_processes import (
    FLICKER_FLOOR,
    FLICKER_RANGE,
    GM_ALLAN_PEAK,
    GM_ALLAN_PEAK_TAU,
    flicker_components,
    gauss_markov_allan_variance,
)
from strapdown.imu.presets import PRESETS, ImuPreset, get_preset, preset_names
from strapdown.imu.transfer_function import TransferFunction
from strapdown.imu.triad import TriadErrors

__all__ = [
    "FLICKER_FLOOR",
    "FLICKER_RANGE",
    "GM_ALLAN_PEAK",
    "GM_ALLAN_PEAK_TAU",
    "IMU_SCHEMA",
    "BenchmarkResult",
    "ImuModel",
    "ImuPreset",
    "PRESETS",
    "QuantitySpec",
    "TransferFunction",
    "TriadErrors",
    "benchmark_apply",
    "flicker_components",
    "gauss_markov_allan_variance",
    "get_preset",
    "preset_names",
]
