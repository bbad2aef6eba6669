"""Filter noise from an Allan analysis of a static record.

:func:`noise_from_allan` maps the noise terms fitted by
:func:`strapdown.analysis.allan.allan_from_file` (quantization, white, flat, random
walk, ramp) onto the filter's white noise and bias random walk with the Allan cover of
:func:`strapdown.estimation.sensor_noise_cover.cover_allan`; a static record says
nothing about the turn-on bias, so that is given or assumed
(:data:`ALLAN_TURN_ON_FACTOR`). Backs ``strapdown allan FILE --emit-config``.
"""
from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from ..imu.noise_processes import FLICKER_FLOOR
from .sensor_noise import _FLOOR, SensorNoise
from .sensor_noise_cover import BAND, cover_allan

__all__ = ["ALLAN_TURN_ON_FACTOR", "noise_from_allan"]

#: Assumed turn-on bias in units of the bias instability when an Allan record gives none.
ALLAN_TURN_ON_FACTOR = 10.0


def _allan_fit_tables(result: Mapping[str, Any]) -> tuple[dict[str, dict], float]:
    if not isinstance(result, Mapping):
        raise TypeError("result must be the dict of strapdown.analysis.allan.allan_from_file")
    fit = result.get("fit")
    if not isinstance(fit, Mapping) or not fit:
        raise ValueError("the Allan result has no noise fit ('fit' is empty: run the "
                         "analysis with fit=True)")
    rate = result.get("rate")
    if rate is None or not (float(rate) > 0):
        raise ValueError("the Allan result has no sample rate ('rate')")
    missing = [s for s in ("gyro", "accel") if s not in fit]
    if missing:
        raise ValueError(f"the Allan result has no {missing[0]} fit (analyse all six "
                         "columns for the filter noise)")
    return {s: fit[s] for s in ("gyro", "accel")}, float(rate)


def _fit_value(terms: Mapping[str, Any], name: str) -> float:
    e = terms.get(name)
    return 0.0 if e is None or e.get("value") is None else float(e["value"])


def noise_from_allan(result: Mapping[str, Any], *, gyro_bias_turn_on: float | None = None,
                     accel_bias_turn_on: float | None = None, band: tuple[float, float] = BAND
                     ) -> SensorNoise:
    """Map an Allan analysis (:func:`strapdown.analysis.allan.allan_from_file`) onto the filter.

    The sensor's Allan variance per triad is the fitted curve ``Σ c_k T^p_k``
    (quantization, white, flat, random walk, ramp) of every axis, the flat term
    raised to ``(0.664 B)²`` with ``B`` the reading ``min σ / 0.664`` where
    that is larger; the largest axis is covered by (2)-(3) from the sample
    interval up to 1e5 s. A static record says nothing about the turn-on bias
    nor about misalignment or scale factors: the initial bias σ is
    ``gyro_bias_turn_on`` / ``accel_bias_turn_on`` [rad/s, m/s²] if given, else
    :data:`ALLAN_TURN_ON_FACTOR` × B (assumed, recorded in the notes), combined
    with the flicker's stationary σ (2.37 B); the scale-factor σ keep the
    :class:`SensorNoise` defaults (1000 ppm) and no unmodelled dynamic terms
    are added (15 states of a sensor whose misalignment is unknown: add it
    through :func:`noise_from_datasheet` if it matters).

    Raises
    ------
    ValueError
        No fit, no rate, or a sensor missing from the result.
    """
    fits, rate = _allan_fit_tables(result)
    dt = 1.0 / rate
    out: dict[str, dict[str, float]] = {}
    notes: dict[str, Any] = {"states": 15, "rate_hz": rate, "band_s": list(band),
                             "crossover_s": {}}
    from ..imu.noise_processes import flicker_components
    flick_sig = float(np.sqrt(np.sum(flicker_components()[1] ** 2)))
    for sensor, axes in fits.items():
        if not isinstance(axes, Mapping) or not axes:
            raise ValueError(f"the Allan result has no {sensor} axes")
        coefs: list[list[tuple[float, int]]] = []
        b_max = 0.0
        white_max = 0.0
        for axis, terms in axes.items():
            row = []
            for name, e in terms.items():
                c, p = float(e.get("coefficient", 0.0)), int(e.get("power", 0))
                if name == "bias_instability":
                    b = max(_fit_value(terms, name), float(e.get("fit_value") or 0.0))
                    b_max = max(b_max, b)
                    c = max(c, (FLICKER_FLOOR * b) ** 2)
                if name == "white":
                    white_max = max(white_max, _fit_value(terms, name))
                row.append((c, p))
            coefs.append(row)

        def avar(T: np.ndarray, coefs=coefs) -> np.ndarray:
            T = np.asarray(T, dtype=float)
            return np.max([sum(c * T ** p for c, p in row) for row in coefs], axis=0)

        white, rw = cover_allan(avar, dt, band)
        given = gyro_bias_turn_on if sensor == "gyro" else accel_bias_turn_on
        turn_on = ALLAN_TURN_ON_FACTOR * b_max if given is None else float(given)
        sigma = math.sqrt(turn_on ** 2 + (flick_sig * b_max) ** 2)
        extra = max(white ** 2 - white_max ** 2, 0.0)
        notes["crossover_s"][sensor] = (math.sqrt(3.0 * extra) / rw if rw > 0 and extra > 0
                                        else None)
        notes[f"{sensor}_bias_instability"] = b_max
        notes[f"{sensor}_turn_on"] = (f"given {turn_on!r}" if given is not None else
                                      f"assumed {ALLAN_TURN_ON_FACTOR:g} B = {turn_on!r} "
                                      "(a static record has no turn-on bias)")
        floor = _FLOOR["gyro_bias" if sensor == "gyro" else "accel_bias"]
        out[sensor] = {"white": white, "rw": rw, "sigma": max(sigma, floor)}
    notes["not_converted"] = ["misalignment, scale factors, g-sensitivity (not in a static "
                              "record)"]
    src = f"Allan analysis of '{result.get('file', '<data>')}'"
    return SensorNoise(arw=out["gyro"]["white"], vrw=out["accel"]["white"],
                       sigma_gyro_bias=out["gyro"]["sigma"],
                       sigma_accel_bias=out["accel"]["sigma"],
                       gyro_bias_driving=out["gyro"]["rw"], accel_bias_driving=out["accel"]["rw"],
                       source=src, notes=notes)
