"""Filter noise from the figures of a data sheet (values with units).

:func:`noise_from_datasheet` validates a table of data-sheet figures against
:data:`DATASHEET_SCHEMA` (angle and velocity random walk, IEEE-952 bias instability,
turn-on bias, rate random walk, scale factor, misalignment, g-sensitivity,
non-linearity; a missing unit or a wrong dimension is an error naming the key), builds
the :class:`~strapdown.imu.model.ImuModel` they describe and maps it onto the filter's
noise with :func:`strapdown.estimation.sensor_noise.noise_from_model`.
"""
from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from ..config import ConfigError, Spec, validate
from ..imu.model import ImuModel
from ..imu.triad import TriadErrors
from .sensor_noise import Dynamics, SensorNoise, noise_from_model
from .sensor_noise_cover import BAND

__all__ = ["DATASHEET_SCHEMA", "noise_from_datasheet"]


def _q(unit: str, doc: str, *, positive: bool = False) -> Spec:
    """An optional datasheet figure >= 0 (0: the sensor has no such error), or > 0
    with ``positive`` (white noise: every real sensor has some, and the filter's
    process noise of attitude and velocity is made of it)."""
    return Spec(unit=unit, default=None, min=0.0, exclusive_min=positive, doc=doc)


#: Keys of :func:`noise_from_datasheet` (values with units).
DATASHEET_SCHEMA: dict[str, Spec] = {
    "rate": Spec(unit="Hz", default="100 Hz", min=1e-9, doc="output rate"),
    "arw": _q("rad/s**0.5", "angle random walk, e.g. '0.15 deg/sqrt(h)'", positive=True),
    "vrw": _q("m/s/sqrt(s)", "velocity random walk, e.g. '0.07 m/s/sqrt(h)' or '50 ug/sqrt(Hz)'",
              positive=True),
    "gyro_bias_instability": _q("rad/s", "IEEE-952 bias instability B, e.g. '0.5 deg/h'"),
    "accel_bias_instability": _q("m/s**2", "IEEE-952 bias instability B, e.g. '0.05 mg'"),
    "gyro_bias_turn_on": _q("rad/s", "turn-on (run-to-run) bias σ"),
    "accel_bias_turn_on": _q("m/s**2", "turn-on (run-to-run) bias σ"),
    "gyro_rate_random_walk": _q("rad/s/sqrt(s)", "rate random walk, e.g. '0.1 deg/h/sqrt(h)'"),
    "accel_random_walk": _q("m/s**2/sqrt(s)", "acceleration random walk"),
    "gyro_scale_factor": _q("", "scale-factor error, e.g. '500 ppm'"),
    "accel_scale_factor": _q("", "scale-factor error, e.g. '300 ppm'"),
    "gyro_misalignment": _q("rad", "misalignment of each axis, e.g. '1 mrad'"),
    "accel_misalignment": _q("rad", "misalignment of each axis, e.g. '1 mrad'"),
    "g_sensitivity": _q("rad/s/(m/s**2)", "gyro g-sensitivity, e.g. '1 deg/h/g'"),
    "gyro_nonlinearity": _q("", "gyro scale-factor non-linearity at gyro_range, e.g. '25 ppm'"),
    "gyro_range": Spec(unit="rad/s", default=None, min=1e-12, doc="range of gyro_nonlinearity"),
    "accel_nonlinearity": _q("", "accelerometer non-linearity at accel_range"),
    "accel_range": Spec(unit="m/s**2", default=None, min=1e-12,
                        doc="range of accel_nonlinearity"),
}


def noise_from_datasheet(table: Mapping[str, Any], states: int = 15, *,
                         dynamics: Dynamics | str | None = None, band: tuple[float, float] = BAND,
                         source: str | None = "<datasheet>") -> SensorNoise:
    """Map datasheet figures (values with units) onto the filter's noise.

    ``table`` keys (:data:`DATASHEET_SCHEMA`; unknown keys are errors naming the
    closest known one): ``arw, vrw, gyro_bias_instability,
    accel_bias_instability`` (IEEE-952 ``B``: flicker, Allan floor 0.664 B over
    1 s … 1e5 s), optional ``gyro_bias_turn_on, accel_bias_turn_on,
    gyro_rate_random_walk, accel_random_walk, gyro_scale_factor,
    accel_scale_factor, gyro_misalignment, accel_misalignment`` (tilt ``m``
    of each axis: ``α = β = m/√2``), ``g_sensitivity``, ``gyro_nonlinearity``
    with ``gyro_range`` (quadratic ``NL / range``), the same for the
    accelerometer, ``rate`` (default 100 Hz). Then :func:`noise_from_model`.

    Raises
    ------
    ConfigError
        Unknown key, missing unit, wrong dimension, naming ``source`` and the key.
    """
    t = validate(dict(table), DATASHEET_SCHEMA, source)
    for sensor in ("gyro", "accel"):
        if t[f"{sensor}_nonlinearity"] is not None and t[f"{sensor}_range"] is None:
            raise ConfigError(f"{sensor}_nonlinearity needs {sensor}_range (the input at "
                              "which it is specified)", file=source, key=f"{sensor}_range")

    def v(key: str) -> float:
        return 0.0 if t[key] is None else float(t[key])

    def triad(s: str, white: str) -> dict[str, Any]:
        mis = v(f"{s}_misalignment") / math.sqrt(2.0)
        nl = v(f"{s}_nonlinearity")
        kw = dict(white_noise=v(white), bias_instability=v(f"{s}_bias_instability"),
                  bias_turn_on=v(f"{s}_bias_turn_on"),
                  random_walk=v("gyro_rate_random_walk" if s == "gyro" else "accel_random_walk"),
                  scale_factor=v(f"{s}_scale_factor"), misalignment_alpha=mis,
                  misalignment_beta=mis,
                  scale_factor_quadratic=nl / t[f"{s}_range"] if nl > 0 else 0.0)
        return kw

    try:
        gyro = TriadErrors(g_sensitivity=v("g_sensitivity"), **triad("gyro", "arw"))
        accel = TriadErrors(**triad("accel", "vrw"))
        model = ImuModel(gyro, accel, float(t["rate"]), name="datasheet")
    except ValueError as exc:
        raise ConfigError(str(exc), file=source) from None
    return noise_from_model(model, states, dynamics=dynamics, band=band,
                            source=f"datasheet {source}" if source else "datasheet")
