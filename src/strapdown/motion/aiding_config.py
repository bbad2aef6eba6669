"""Configuration of the simulated aiding sensors: the schemas of the ``[gnss]``,
``[radar]``, ``[baro]`` and ``[odometer]`` tables, their validation and defaults
(the sensors themselves are simulated by :mod:`strapdown.motion.aiding`).

Configuration (:data:`AIDING_SCHEMA`)
-------------------------------------
TOML tables ``[gnss]``, ``[radar]``, ``[baro]``, ``[odometer]``, quantities
with units (see :mod:`strapdown.config`), e.g.::

    [gnss]
    rate = "1 Hz"
    sigma_horizontal = "2 m"
    sigma_vertical = "4 m"
    sigma_velocity = "0.05 m/s"
    lever_arm = ["0.5 m", "0 m", "-1 m"]
    latency = "50 ms"
    outages = [["100 s", "160 s"]]
    outliers = {probability = 0.01, magnitude = "30 m"}
    gauss_markov = {sigma_horizontal = "1 m", sigma_vertical = "2 m", tau = "300 s"}
    jumps = [{t = "400 s", offset = ["5 m", "0 m", "0 m"]}]

    [radar]
    rate = "0.2 Hz"
    station = {lat = "45.01 deg", lon = "10 deg", alt = "120 m"}
    sigma_range = "5 m"
    sigma_bearing = "0.1 deg"
    sigma_elevation = "0.2 deg"

    [baro]
    rate = "10 Hz"
    sigma = "0.5 m"
    bias = "3 m"
    gauss_markov = {sigma = "1 m", tau = "600 s"}

    [odometer]
    rate = "10 Hz"
    sigma = "0.02 m/s"
    scale_factor = "0.5 %"
    lever_arm = ["-1.2 m", "0.8 m", "1.5 m"]

A sensor is simulated only when its table gives ``rate``; a table that sets
other keys but no ``rate`` (or, in :func:`validate_aiding`, any table present
without ``rate``) is an error naming ``<table>.rate``. Unknown keys,
numbers without units and wrong dimensions are :class:`ConfigError` naming
the dotted key (:func:`validate_aiding`).
"""
from __future__ import annotations

import copy
import math
from collections.abc import Mapping
from typing import Any

from ..config import ConfigError, Spec, validate

__all__ = ["GNSS_SCHEMA", "RADAR_SCHEMA", "BARO_SCHEMA", "ODOMETER_SCHEMA", "AIDING_SCHEMA",
           "SENSORS", "validate_aiding", "check_aiding", "aiding_defaults"]

# ----------------------------------------------------------------------------- schema
_RATE = Spec(unit="1/s", default=None,
             doc="measurement rate; the sensor is simulated only when given")
_LEVER_ARM = Spec(list, unit="m", length=3, default=["0 m", "0 m", "0 m"],
                  doc="sensor position relative to the IMU, body axes (forward, right, down)")
_OUTAGES = Spec(list, items=Spec(list, unit="s", length=2), default=[],
                doc="[[t0, t1], ...]: no measurements with time in [t0, t1]")
_REPORT_SIGMA = Spec(bool, default=True, doc="add the σ columns to the output")

#: ``[gnss]`` table.
GNSS_SCHEMA: dict[str, Any] = {
    "rate": _RATE,
    "sigma_horizontal": Spec(unit="m", default="2 m", min=0.0,
                             doc="white position noise, north and east each"),
    "sigma_vertical": Spec(unit="m", default="4 m", min=0.0, doc="white position noise, down"),
    "velocity": Spec(None, default=True, choices=(True, False, "differenced"),
                     doc="output VN, VE, VD: true (measured, white noise sigma_velocity), "
                         "false (none) or \"differenced\" (central differences of the noisy "
                         "positions)"),
    "sigma_velocity": Spec(unit="m/s", default="0.05 m/s", min=0.0,
                           doc="white velocity noise, north and east each"),
    "sigma_velocity_vertical": Spec(unit="m/s", default=None, min=0.0,
                                    doc="white velocity noise, down (default sigma_velocity)"),
    "gauss_markov": {
        "sigma_horizontal": Spec(unit="m", default="0 m", min=0.0,
                                 doc="steady-state sigma of the correlated (first-order "
                                     "Gauss-Markov) position error, north and east each"),
        "sigma_vertical": Spec(unit="m", default="0 m", min=0.0,
                               doc="the same, down"),
        "tau": Spec(unit="s", default="300 s", min=0.0, doc="correlation time"),
    },
    "lever_arm": _LEVER_ARM,
    "latency": Spec(unit="s", default="0 s", min=0.0,
                    doc="delivery delay after the measurement time"),
    "time_tag": Spec(str, choices=("measurement", "reception"), default="measurement",
                     doc="tag fixes with the measurement time or the reception time"),
    "outages": _OUTAGES,
    "outliers": {
        "probability": Spec(float, default=0.0, min=0.0, max=1.0,
                            doc="probability of an outlier at each epoch"),
        "magnitude": Spec(unit="m", default="0 m", min=0.0,
                          doc="position outlier size (random 3-D direction)"),
        "velocity_magnitude": Spec(unit="m/s", default="0 m/s", min=0.0,
                                   doc="velocity outlier size (random 3-D direction)"),
        "epochs": Spec(list, unit="s", default=[], doc="explicit outlier times"),
    },
    "jumps": Spec(list, items={"t": Spec(unit="s"), "offset": Spec(list, unit="m", length=3)},
                  default=[], doc="[{t, offset = [N, E, D]}]: position steps from t on"),
    "report_sigma": _REPORT_SIGMA,
}

#: ``[radar]`` table.
RADAR_SCHEMA: dict[str, Any] = {
    "rate": _RATE,
    "station": {
        "lat": Spec(unit="rad", default=None, min=-math.pi / 2, max=math.pi / 2,
                    doc="latitude of the radar station"),
        "lon": Spec(unit="rad", default=None, doc="longitude of the radar station"),
        "alt": Spec(unit="m", default="0 m", doc="ellipsoidal height of the radar station"),
    },
    "mode": Spec(str, choices=("polar", "position"), default="polar",
                 doc="polar: range, bearing and elevation from the station; position: the "
                     "position itself with independent noise"),
    "sigma_range": Spec(unit="m", default="5 m", min=0.0, doc="white noise of the range"),
    "sigma_bearing": Spec(unit="rad", default="0.1 deg", min=0.0,
                          doc="white noise of the bearing"),
    "sigma_elevation": Spec(unit="rad", default="0.1 deg", min=0.0,
                            doc="white noise of the elevation"),
    "max_range": Spec(unit="m", default=None, min=0.0, doc="no fixes beyond this range"),
    "lever_arm": _LEVER_ARM,
    "outages": _OUTAGES,
    "report_sigma": _REPORT_SIGMA,
}

#: ``[baro]`` table.
BARO_SCHEMA: dict[str, Any] = {
    "rate": _RATE,
    "sigma": Spec(unit="m", default="0.5 m", min=0.0, doc="white noise"),
    "bias": Spec(unit="m", default="0 m", doc="constant bias"),
    "gauss_markov": {
        "sigma": Spec(unit="m", default="0 m", min=0.0,
                      doc="steady-state sigma of the correlated (first-order Gauss-Markov) "
                          "height error"),
        "tau": Spec(unit="s", default="300 s", min=0.0, doc="correlation time"),
    },
    "lever_arm": _LEVER_ARM,
    "outages": _OUTAGES,
    "report_sigma": _REPORT_SIGMA,
}

#: ``[odometer]`` table.
ODOMETER_SCHEMA: dict[str, Any] = {
    "rate": _RATE,
    "sigma": Spec(unit="m/s", default="0.02 m/s", min=0.0, doc="white noise"),
    "scale_factor": Spec(unit="", default="0 ppm", doc="speed scale-factor error"),
    "rest_speed": Spec(unit="m/s", default="0.01 m/s", min=0.0,
                       doc="output exactly 0 below this true speed"),
    "lever_arm": _LEVER_ARM,
    "outages": _OUTAGES,
    "report_sigma": _REPORT_SIGMA,
}

#: Schema of the aiding tables ``[gnss]``, ``[radar]``, ``[baro]``, ``[odometer]``.
AIDING_SCHEMA: dict[str, Any] = {
    "gnss": GNSS_SCHEMA,
    "radar": RADAR_SCHEMA,
    "baro": BARO_SCHEMA,
    "odometer": ODOMETER_SCHEMA,
}

#: Sensor names in simulation order (each gets its own child generator).
SENSORS: tuple[str, ...] = tuple(AIDING_SCHEMA)

_DEFAULTS: dict[str, dict[str, Any]] = {}


def aiding_defaults(sensor: str) -> dict[str, Any]:
    """The validated defaults (SI) of one sensor table (a fresh deep copy)."""
    if sensor not in AIDING_SCHEMA:
        raise ValueError(f"unknown sensor {sensor!r}; expected one of {', '.join(SENSORS)}")
    if sensor not in _DEFAULTS:
        _DEFAULTS[sensor] = validate({}, AIDING_SCHEMA[sensor], "<defaults>", prefix=sensor)
    return copy.deepcopy(_DEFAULTS[sensor])


def _join(prefix: str, key: str) -> str:
    return f"{prefix}.{key}" if prefix else key


def _check_table(sensor: str, table: Mapping[str, Any], source: str | None,
                 prefix: str = "") -> bool:
    """Consistency checks of a validated table; True if the sensor is enabled."""
    path = _join(prefix, sensor)

    def fail(key: str, message: str) -> ConfigError:
        return ConfigError(message, file=source, key=_join(path, key))

    if table.get("rate") is None:
        defaults = aiding_defaults(sensor)
        given = [k for k in table if k != "rate" and k in defaults and table[k] != defaults[k]]
        if given:
            raise fail("rate", f"the [{path}] table sets '{given[0]}' but no rate; give e.g. "
                       f"rate = \"1 Hz\" to simulate the {sensor} (or remove the table)")
        return False
    if not table["rate"] > 0.0:
        raise fail("rate", f"rate must be > 0, got {table['rate']!r} 1/s")
    for i, interval in enumerate(table.get("outages", ())):
        t0, t1 = interval
        if t1 < t0:
            raise fail(f"outages[{i}]", f"outage ends before it starts: [{t0!r} s, {t1!r} s]")
    if sensor == "gnss" and not (isinstance(table.get("velocity", True), bool)
                                 or table.get("velocity") == "differenced"):
        raise fail("velocity", f"velocity must be true, false or \"differenced\", got "
                   f"{table['velocity']!r}")
    gm = table.get("gauss_markov")
    if gm is not None and not gm["tau"] > 0.0:
        raise fail("gauss_markov.tau", f"tau must be > 0, got {gm['tau']!r} s")
    if sensor == "radar":
        for key in ("lat", "lon"):
            if table["station"][key] is None:
                raise fail(f"station.{key}", "missing the radar station position; expected "
                           "station = {lat = \"45 deg\", lon = \"10 deg\", alt = \"100 m\"}")
    return True


def check_aiding(config: Mapping[str, Any], source: str | None = None, *,
                 prefix: str = "") -> list[str]:
    """Check validated aiding tables; return the names of the enabled sensors.

    Keys other than ``gnss, radar, baro, odometer`` are ignored, so that the
    whole validated configuration of a run can be passed.

    Raises
    ------
    ConfigError
        A table without ``rate`` that sets other keys, ``rate <= 0``, an
        outage ``[t0, t1]`` with ``t1 < t0``, a Gauss-Markov ``tau <= 0``, a
        radar table without station position.
    """
    return [s for s in SENSORS if config.get(s) is not None
            and _check_table(s, config[s], source, prefix)]


def validate_aiding(mapping: Mapping[str, Any], source: str | None = "<config>", *,
                    prefix: str = "") -> dict[str, Any]:
    """Validate the aiding tables of a parsed TOML document (units to SI).

    Parameters
    ----------
    mapping
        ``{"gnss": {...}, "radar": {...}, ...}`` as read by :func:`tomllib.load`;
        values with unit strings (``"2 m"``, ``"50 ms"``, ``"0.1 deg"``).
    source, prefix
        File name and dotted position of ``mapping`` for messages.

    Returns
    -------
    dict
        Every table with defaults filled and quantities as SI floats; the
        tables absent from ``mapping`` have ``rate = None`` (disabled), a table
        present without ``rate`` is an error.

    Raises
    ------
    ConfigError
        Unknown key (with the closest known key), number without unit, wrong
        dimension, out-of-range value, and the checks of :func:`check_aiding`,
        naming the dotted key.
    """
    out = validate(mapping, AIDING_SCHEMA, source, prefix=prefix)
    check_aiding(out, source, prefix=prefix)
    for sensor in SENSORS:
        if sensor in mapping and out[sensor]["rate"] is None:
            path = _join(prefix, sensor)
            raise ConfigError(f"the [{path}] table has no rate; give e.g. rate = \"1 Hz\" to "
                              f"simulate the {sensor} (or remove the table)", file=source,
                              key=_join(path, "rate"))
    return out


def _merge(sensor: str, params: Mapping[str, Any] | None) -> dict[str, Any]:
    """Parameters over the SI defaults of ``sensor`` (unknown keys are errors)."""
    base = aiding_defaults(sensor)
    if params is None:
        return base

    def merge(into: dict, new: Mapping, schema: Mapping, path: str) -> None:
        for key, value in new.items():
            if key not in schema:
                raise ConfigError(f"unknown key '{key}' (known keys: {', '.join(schema)})",
                                  key=_join(path, str(key)))
            if isinstance(schema[key], Mapping):
                if not isinstance(value, Mapping):
                    raise ConfigError("expected a table", key=_join(path, key))
                merge(into[key], value, schema[key], _join(path, key))
            else:
                into[key] = value
    merge(base, params, AIDING_SCHEMA[sensor], sensor)
    return base

