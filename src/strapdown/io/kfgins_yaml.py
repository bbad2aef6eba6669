"""KF-GINS configuration files (``kf-gins.yaml``) -> our ``navigate`` settings.

:func:`translate_kfgins_yaml` reads the YAML configuration of KF-GINS
(https://github.com/i2Nav-WHU/KF-GINS, ``dataset/kf-gins.yaml``; the keys and
units as ``kf_gins.cpp`` ``loadConfig`` converts them) and returns our
navigate TOML ``[integration]`` table (catalogue units, each line naming its
source key), the ``--init`` line, the data paths and the processing interval;
keys with no equivalent are reported, never dropped silently. The data files
themselves are read by :mod:`strapdown.io.kfgins`. Needs PyYAML (the
``formats`` extra).
"""
from __future__ import annotations

import math
import os
from collections.abc import Mapping
from typing import Any

from strapdown.errors import InputError
from strapdown.io.files import read_bytes

__all__ = ["translate_kfgins_yaml"]

#: KF-GINS keys read by ``kf_gins.cpp``.
_KNOWN_KEYS = ("imupath", "gnsspath", "outputpath", "imudatalen", "imudatarate", "starttime",
               "endtime", "initpos", "initvel", "initatt", "initgyrbias", "initaccbias",
               "initgyrscale", "initaccscale", "initposstd", "initvelstd", "initattstd",
               "initbgstd", "initbastd", "initsgstd", "initsastd", "imunoise", "antlever")
_NOISE_KEYS = ("arw", "vrw", "gbstd", "abstd", "gsstd", "asstd", "corrtime")


def _num(x: float) -> str:
    """Shortest text of a float that reads back the same (``0.003``, ``1e-05``)."""
    x = float(x)
    return str(int(x)) if x.is_integer() and abs(x) < 1e15 else repr(x)


class _Yaml:
    """A loaded KF-GINS YAML with the line of every key (for messages)."""

    def __init__(self, path: str | os.PathLike) -> None:
        try:
            import yaml
        except ImportError:
            raise InputError("reading a KF-GINS YAML configuration needs PyYAML: pip install "
                             "'strapdown[formats]'", file=os.fspath(path)) from None
        self.name = os.fspath(path)
        text = read_bytes(path, "KF-GINS YAML file").decode("utf-8", errors="replace")
        try:
            node = yaml.compose(text, Loader=yaml.SafeLoader)
            self.doc = yaml.safe_load(text)
        except yaml.YAMLError as exc:
            mark = getattr(exc, "problem_mark", None)
            problem = getattr(exc, "problem", None) or str(exc)
            raise InputError(f"YAML syntax error: {' '.join(str(problem).split())}",
                             file=self.name,
                             row=None if mark is None else mark.line + 1) from None
        if not isinstance(self.doc, Mapping):
            raise InputError("expected a YAML mapping of KF-GINS keys (imupath, initpos, ...)",
                             file=self.name)
        self.lines: dict[str, int] = {}
        if isinstance(node, yaml.MappingNode):
            for k, v in node.value:
                self.lines[str(k.value)] = k.start_mark.line + 1
                if isinstance(v, yaml.MappingNode):
                    for k2, _ in v.value:
                        self.lines[f"{k.value}.{k2.value}"] = k2.start_mark.line + 1

    def error(self, key: str, message: str) -> InputError:
        return InputError(message, file=self.name, row=self.lines.get(key), column=key)

    def get(self, key: str) -> Any:
        node: Any = self.doc
        for part in key.split("."):
            if not isinstance(node, Mapping) or part not in node:
                return None
            node = node[part]
        return node

    def number(self, key: str) -> float | None:
        v = self.get(key)
        if v is None:
            return None
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise self.error(key, f"expected a number, got {v!r}")
        return float(v)

    def vector(self, key: str) -> list[float] | None:
        v = self.get(key)
        if v is None:
            return None
        if (not isinstance(v, (list, tuple)) or len(v) != 3 or any(
                isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x)
                for x in v)):
            raise self.error(key, f"expected a list of 3 numbers, got {v!r}")
        return [float(x) for x in v]


def translate_kfgins_yaml(path: str | os.PathLike) -> dict[str, Any]:
    """Translate a KF-GINS ``kf-gins.yaml`` into our navigate inputs.

    Mapping (KF-GINS units as converted by ``kf_gins.cpp`` ``loadConfig``; the
    TOML keeps catalogue units that :func:`strapdown.config.parse_quantity`
    converts, e.g. ``15 mGal`` = 1.5e-4 m/s², ``0.003 deg/sqrt(h)`` =
    0.003 π/180/60 rad/√s):

    ================================  =============================================
    KF-GINS key [unit]                ours
    ================================  =============================================
    imupath, gnsspath                 ``imu``, ``gnss`` (paths as written)
    starttime, endtime [s of week]    ``start``, ``end`` (``endtime: -1`` -> None)
    initpos [deg, deg, m],            ``init`` = ``lat,lon,alt,VN,VE,VD,roll,pitch,
    initvel [m/s], initatt [deg]      heading`` (heading = yaw)
    initposstd [m] N, E, D            ``sigma_pos`` (N, E, D)
    initvelstd [m/s] N, E, D          ``sigma_vel``
    initattstd [deg] roll,pitch,yaw   ``sigma_att`` (KF-GINS puts them in its
                                      n-frame φ-angle covariance N, E, D, as ours)
    imunoise.arw [deg/√h]             ``arw``
    imunoise.vrw [m/s/√h]             ``vrw``
    imunoise.gbstd [deg/h],           ``gyro_bias_instability``,
    imunoise.abstd [mGal]             ``accel_bias_instability`` (steady-state σ of
                                      the first-order Gauss-Markov biases)
    imunoise.corrtime [h]             ``bias_tau``, ``bias_model = "gauss_markov"``
    initbgstd [deg/h], initbastd      ``sigma_gyro_bias``, ``sigma_accel_bias``
    [mGal] (default gbstd, abstd)
    initsgstd, initsastd [ppm]        ``sigma_gyro_scale``, ``sigma_accel_scale``,
    (default gsstd, asstd)            ``states = 21``
    antlever [m] FRD                  ``lever_arm``, ``estimate_lever_arm = false``
    ================================  =============================================

    KF-GINS gives every noise per axis; ours are scalars: equal axes map
    exactly, otherwise the largest is used (conservative) and a note says so.
    Reported in ``unmapped`` (no equivalent): ``outputpath``, ``imudatarate``
    (our readers take the interval from the time tags), ``imudatalen`` other
    than 7, non-zero ``initgyrbias``/``initaccbias``/``initgyrscale``/
    ``initaccscale`` (initial sensor-error values), the Gauss-Markov driving
    noise of the scale factors (``gsstd``, ``asstd``; ours are random
    constants) and any unknown key.

    Parameters
    ----------
    path
        The KF-GINS YAML file.

    Returns
    -------
    dict
        ``toml`` (str: a navigate TOML with the ``[integration]`` table, each key
        commented with its source YAML key and value), ``init`` (str or None),
        ``imu``, ``gnss`` (str or None), ``start``, ``end`` (float or None),
        ``unmapped`` (dict YAML key -> why it was not translated), ``notes``
        (list of str: approximations made).

    Raises
    ------
    InputError
        PyYAML missing, a YAML syntax error (with its line), a value of the
        wrong type (naming the key and its line).
    """
    y = _Yaml(path)
    unmapped: dict[str, str] = {}
    notes: list[str] = []
    rows: list[tuple[str, str, str]] = []        # (key, toml value, comment)

    def scalar_of(key: str, v: list[float]) -> float:
        if max(v) != min(v):
            notes.append(f"{key} = {v}: per-axis values differ; the largest, {_num(max(v))}, "
                         "is used (our noise parameters are the same for the three axes)")
        return max(v)

    for key in y.doc:
        if str(key) not in _KNOWN_KEYS:
            unmapped[str(key)] = "not a KF-GINS key read by kf_gins.cpp; not translated"
    noise = y.get("imunoise")
    if noise is not None and not isinstance(noise, Mapping):
        raise y.error("imunoise", f"expected a mapping of {', '.join(_NOISE_KEYS)}")
    for key in (noise or {}):
        if str(key) not in _NOISE_KEYS:
            unmapped[f"imunoise.{key}"] = "not a KF-GINS imunoise key; not translated"

    def path_of(key: str) -> str | None:
        v = y.get(key)
        if v is None:
            return None
        if not isinstance(v, str):
            raise y.error(key, f"expected a file path (string), got {v!r}")
        return v

    imu, gnss = path_of("imupath"), path_of("gnsspath")
    out = path_of("outputpath")
    if out is not None:
        unmapped["outputpath"] = (f"{out!r}: KF-GINS writes its results in this folder; give "
                                  "strapdown navigate --out FILE")
    rate = y.number("imudatarate")
    if rate is not None:
        unmapped["imudatarate"] = (f"{_num(rate)} Hz: not needed, our readers take the "
                                   "sampling interval from the time tags")
    length = y.number("imudatalen")
    if length is not None and length != 7:
        unmapped["imudatalen"] = (f"{_num(length)}: only the first 7 IMU fields are read "
                                  "(field 8, odometer speed, is not used)")
    start, end = y.number("starttime"), y.number("endtime")
    if end is not None and end < 0:
        end = None

    pos, vel, att = y.vector("initpos"), y.vector("initvel"), y.vector("initatt")
    init = None
    if pos is not None and vel is not None and att is not None:
        if abs(pos[0]) > 90.0 or abs(att[1]) > 90.0:
            key = "initpos" if abs(pos[0]) > 90.0 else "initatt"
            raise y.error(key, "latitude and pitch must be within [-90, 90] deg")
        init = ",".join(_num(x) for x in pos + vel + att)
    else:
        notes.append("initpos, initvel and initatt are not all given: no --init line")

    for key, unit in (("initgyrbias", "deg/h"), ("initaccbias", "mGal"),
                      ("initgyrscale", "ppm"), ("initaccscale", "ppm")):
        v = y.vector(key)
        if v is not None and any(x != 0.0 for x in v):
            unmapped[key] = (f"{v} {unit}: initial sensor-error values have no [integration] "
                             "key (correct the IMU data first, e.g. with a calibration file)")

    def vec3(key: str, unit: str, scale_key: str, comment_unit: str) -> None:
        v = y.vector(key)
        if v is not None:
            rows.append((scale_key, "[" + ", ".join(f'"{_num(x)} {unit}"' for x in v) + "]",
                         f"{key} = {v} [{comment_unit}]"))

    vec3("initposstd", "m", "sigma_pos", "m, N E D")
    vec3("initvelstd", "m/s", "sigma_vel", "m/s, N E D")
    vec3("initattstd", "deg", "sigma_att", "deg, roll pitch yaw -> N E D")

    def noise_scalar(key: str, unit: str, ours: str, comment_unit: str) -> float | None:
        v = y.vector(f"imunoise.{key}")
        if v is None:
            return None
        value = scalar_of(f"imunoise.{key}", v)
        rows.append((ours, f'"{_num(value)} {unit}"', f"imunoise.{key} = {v} [{comment_unit}]"))
        return value

    noise_scalar("arw", "deg/sqrt(h)", "arw", "deg/sqrt(hr)")
    noise_scalar("vrw", "m/s/sqrt(h)", "vrw", "m/s/sqrt(hr)")
    gb = noise_scalar("gbstd", "deg/h", "gyro_bias_instability", "deg/hr")
    ab = noise_scalar("abstd", "mGal", "accel_bias_instability", "mGal")
    tau = y.number("imunoise.corrtime")
    if tau is not None:
        if not tau > 0.0:
            raise y.error("imunoise.corrtime", f"correlation time must be > 0 h, got {tau!r}")
        rows.append(("bias_model", '"gauss_markov"',
                     "KF-GINS: first-order Gauss-Markov biases and scale factors"))
        rows.append(("bias_tau", f'"{_num(tau)} h"', f"imunoise.corrtime = {_num(tau)} [hr]"))
    for key, dflt, unit, ours, cu in (("initbgstd", "gbstd", "deg/h", "sigma_gyro_bias", "deg/hr"),
                                      ("initbastd", "abstd", "mGal", "sigma_accel_bias", "mGal"),
                                      ("initsgstd", "gsstd", "ppm", "sigma_gyro_scale", "ppm"),
                                      ("initsastd", "asstd", "ppm", "sigma_accel_scale", "ppm")):
        v = y.vector(key)
        src = key
        if v is None:
            v = y.vector(f"imunoise.{dflt}")
            src = f"imunoise.{dflt} (default of {key})"
        if v is None:
            continue
        value = scalar_of(key if src == key else f"imunoise.{dflt}", v) if src == key \
            else max(v)
        rows.append((ours, f'"{_num(value)} {unit}"', f"{src} = {v} [{cu}]"))
    if any(r[0] in ("sigma_gyro_scale", "sigma_accel_scale") for r in rows):
        rows.insert(0, ("states", "21", "KF-GINS: 21 error states (PVA, biases, scale factors)"))
    for key, init_key in (("gsstd", "initsgstd"), ("asstd", "initsastd")):
        v = y.vector(f"imunoise.{key}")
        if v is not None and tau is not None:
            unmapped[f"imunoise.{key}"] = (
                f"{v} ppm with corrtime {_num(tau)} h: the Gauss-Markov driving noise of the "
                "scale factors has no equivalent (ours are random constants)"
                + ("" if y.get(init_key) is not None else "; used only as their initial sigma"))
    lever = y.vector("antlever")
    if lever is not None:
        rows.append(("lever_arm", "[" + ", ".join(f'"{_num(x)} m"' for x in lever) + "]",
                     f"antlever = {lever} [m, FRD]"))
        rows.append(("estimate_lever_arm", "false", "KF-GINS does not estimate the lever arm"))
    if gb is None and ab is None and tau is None:
        notes.append("no imunoise: the sensor noise comes from our defaults")

    width = max([len(f"{k} = {v}") for k, v, _ in rows] + [0])
    header = [f"# strapdown navigate configuration translated from the KF-GINS file {y.name}",
              "# by strapdown.io.kfgins.translate_kfgins_yaml; comments give the KF-GINS key,",
              "# value and unit. Run e.g.: strapdown navigate --imu IMU.csv --gnss GNSS.csv",
              f"#   --init {init if init is not None else '...'} --config THIS.toml"]
    for key, why in unmapped.items():
        header.append(f"# not translated: {key}: {why}")
    for note in notes:
        header.append(f"# note: {note}")
    body = ["[integration]"] + [f"{f'{k} = {v}':<{width}}  # {c}" for k, v, c in rows]
    toml = "\n".join(header + [""] + body) + "\n"
    return {"toml": toml, "init": init, "imu": imu, "gnss": gnss, "start": start, "end": end,
            "unmapped": unmapped, "notes": notes}
