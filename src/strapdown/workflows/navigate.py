"""``strapdown navigate``: pure-inertial or INS/GNSS navigation of an IMU file.

Without ``--gnss``: :func:`run_navigate` (the :class:`Navigator` over the IMU
file, ``[navigator]`` table). With ``--gnss``: :func:`run_navigate_aided`
(loosely coupled integration, :func:`strapdown.estimation.integration.integrate`,
``[integration]`` table in catalogue units, see :func:`load_navigate_config`).
Either can report errors against a ``--truth`` trajectory (:func:`truth_metrics`).
"""
from __future__ import annotations

import json
import math
import tomllib
import warnings
from collections.abc import Mapping
from dataclasses import asdict, fields, is_dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pandas as pd

from ..config import ConfigError, Spec, load_config, validate
from ..errors import AlgorithmError, InputError, OptionError
from ..io._csv import write_csv_atomic
from ..io.detect import sniff
from ..io.gnss_csv import (SIGMA_COLUMNS, SIGMA_VELOCITY_COLUMNS, VELOCITY_COLUMNS,
                           StaleEpochWarning)
from ..io.load import ImuOptions, load_gnss, load_imu, load_trajectory
from ..io.mounting import apply_mounting
from ..io.save import write_solution
from ..io.trajectory_csv import parse_init, parse_init_partial
from ..mechanization.navigator import (PVA_COLUMNS, TRAJECTORY_COLUMNS, Navigator,
                                       NavigatorConfig, prepend_initial, trajectory_frame,
                                       trajectory_with_initial)

if TYPE_CHECKING:
    from ..estimation.integration import IntegrationConfig

# The estimation package (filters, scipy.stats), the metrics and the aiding readers are
# imported where they are used: a pure-inertial run needs none of them.

__all__ = ["run_navigate", "load_navigate_config", "data_integration_config",
           "integration_config", "run_navigate_aided", "truth_metrics", "sidecar_paths"]


def read_imu_calibrated(imu_path: str | Path, imu_axes: str = "FRD",
                        calibration: str | Path | None = None,
                        options: ImuOptions | None = None):
    """The IMU record in any format :func:`strapdown.io.load.load_imu` reads (or the
    imucal session CSV, detected by its columns), then the sensor calibration of the
    TOML file ``calibration`` applied to the raw data
    (:meth:`ImuCalibration.correct_rates` / ``correct_increments``, block axes after the
    axes conversion, before the mounting). ``options`` (the ``--imu-*`` declarations)
    take precedence over ``imu_axes``."""
    opts = options or ImuOptions(axes=imu_axes)
    # the header alone decides (the file is read once, by its reader); the calibration
    # package (scipy.optimize, scipy.stats) is imported only for a header with gyr_x
    imucal = False
    if opts.columns is None and sniff(imu_path) == "csv" and _has_imucal_gyro(imu_path):
        from ..calibration.session import is_imucal_file
        imucal = is_imucal_file(imu_path)
    if imucal:
        from ..calibration.session import read_calibration_imu
        imu = read_calibration_imu(imu_path, imu_axes=opts.axes or "FRD")
    else:
        imu = load_imu(imu_path, replace(opts, mounting=None))
    if calibration is not None:
        imu = _calibrated(imu, calibration)
    if opts.mounting is not None:
        imu = apply_mounting(imu, opts.mounting)
    return imu


def _has_imucal_gyro(path: str | Path) -> bool:
    """The first non-comment line names a ``gyr_x`` column: a necessary condition of
    :func:`strapdown.calibration.session.is_imucal_file` (same header rule)."""
    try:
        with open(path, encoding="utf-8", errors="replace") as fh:
            for line in fh:
                text = line.strip().lstrip("\ufeff")
                if text and not text.startswith("#"):
                    return "gyr_x" in [c.strip().strip('"') for c in text.split(",")]
    except OSError:
        pass
    return False


def _calibrated(imu, calibration: str | Path):
    """The sensor calibration of the TOML file applied to raw IMU data."""
    from ..calibration.model import load_calibration
    cal = load_calibration(calibration)
    if imu.kind == "rates":
        gyro, accel = cal.correct_rates(imu.gyro, imu.accel)
    else:
        gyro, accel = cal.correct_increments(imu.t, imu.gyro, imu.accel)
    return replace(imu, gyro=gyro, accel=accel)


def run_navigate(imu_path: str | Path, init: str, out: str | Path,
                 config: NavigatorConfig, imu_axes: str = "FRD",
                 chunk: int = 1 << 14, progress=None,
                 truth: str | Path | None = None,
                 calibration: str | Path | None = None,
                 imu_options: ImuOptions | None = None,
                 report: str | Path | None = None) -> dict[str, Any]:
    """Read an IMU record, navigate from ``init`` and write the trajectory.

    Streamed (:mod:`strapdown.io.imu_stream`, :mod:`strapdown.io.save_stream`): the
    record is read in chunks of ``chunk`` samples, each navigated, checked for a
    non-finite state and appended to the output, so the peak memory does not grow
    with the record (CSV and Parquet in and out; the other formats as those modules
    say). The output (format by extension) is the file
    :func:`strapdown.io.save.write_solution` writes for the whole trajectory, and it
    is written atomically: on any error no file is left under ``out``. Returns a
    summary (rows, duration, final state; with ``truth`` also the errors of
    :func:`truth_metrics`, accumulated per chunk). ``report``: folder of the HTML
    report, drawn from the trajectory decimated to at most :data:`REPORT_ROWS` rows.
    """
    from ..io.imu_stream import open_imu_stream
    from ..io.save_stream import SolutionStream
    pva = parse_init(init)
    stream = open_imu_stream(imu_path, imu_options or ImuOptions(axes=imu_axes), calibration)
    first = stream.prefix()
    t0 = float(first.t[0])
    n_est = _samples_estimate(first.t, stream.t_last())
    del first                    # served by stream.chunks, not kept for the run
    if progress is not None and hasattr(progress, "total"):
        progress.total = n_est       # a JobProgress shows a bar over the samples
    truth_frame = load_trajectory(truth) if truth is not None else None
    metrics = _TruthMetrics(truth_frame, truth) if truth is not None else None
    keep_every = max(1, -(-n_est // REPORT_ROWS)) if report is not None else 0
    kept: list[pd.DataFrame] = []
    nav = Navigator(pva, config, stream.kind)
    n = 0
    attrs = dict(time_origin=stream.time_origin, gps_week=stream.gps_week)
    writer = SolutionStream(out, attrs, name=Path(out).stem)
    last = left = None
    with writer:
        frames = [trajectory_with_initial(pva, t0, np.empty((0, 14)))]
        for piece in stream.chunks(chunk):
            rows = nav.process_arrays(piece.t, piece.gyro, piece.accel)
            finite = np.isfinite(rows).all(axis=1)
            if not finite.all():
                bad = rows[int(np.argmin(finite)), 0]
                raise InputError(f"navigation diverged (non-finite state) at t = {bad:.6f} s",
                                 file=str(imu_path))
            frames.append(trajectory_frame(rows))
            if left is None:
                left = outside_envelope(frames[-1])
            for frame in frames:
                if not len(frame):
                    continue
                writer.write(frame)
                if metrics is not None:
                    metrics.add(frame)
                if keep_every:
                    kept.append(frame.iloc[(-writer.rows + len(frame)) % keep_every::keep_every])
                last = frame
            frames = []
            n += len(piece.t)
            if progress is not None:
                progress(len(piece.t))
        summary_metrics = metrics.result() if metrics is not None else None
        if report is not None:
            from ..report.navigation_report import navigation_report
            traj_r = pd.concat(kept)
            traj_r.attrs.update(attrs)
            navigation_report(report, trajectory=traj_r, truth=truth_frame,
                              title=f"strapdown navigate: {Path(imu_path).name}")
    row = last.iloc[-1]
    summary = {"imu": str(imu_path), "kind": stream.kind, "samples": n, "mode": "inertial",
               "rows": writer.rows, "out": str(out), "t0": t0, "t1": float(last.index[-1]),
               "config": {k: getattr(config, k) for k in config.__dataclass_fields__},
               "final": {c: float(row[c]) for c in PVA_COLUMNS},
               "calibration": None if calibration is None else str(calibration),
               "report": None if report is None else str(Path(report) / "index.html")}
    if summary_metrics is not None:
        summary["metrics"] = summary_metrics
    if left is not None:
        summary["health"] = {"status": "failed", "reasons": [
            f"the inertial solution left the plausible envelope at t = {left[0]:.3f} s "
            f"({left[1]}): unaided, its errors grow without bound (a free vertical channel, "
            "initial attitude or sensor errors); use --altitude fixed or damped, a better "
            "--init, or aid it with --gnss"]}
    return summary


def outside_envelope(traj: pd.DataFrame) -> tuple[float, str] | None:
    """The first row of ``traj`` outside the envelope of real vehicles, ``(t, what)``, or
    None: a height outside :data:`strapdown.io.plausibility.ALT_RANGE` or a speed above
    :data:`~strapdown.io.plausibility.MAX_SPEED` (the bounds ``--init`` is held to)."""
    from ..io.plausibility import ALT_RANGE, MAX_SPEED
    if not len(traj):
        return None
    alt = traj["alt"].to_numpy()
    speed = np.sqrt(traj["VN"].to_numpy() ** 2 + traj["VE"].to_numpy() ** 2
                    + traj["VD"].to_numpy() ** 2)
    bad = (alt < ALT_RANGE[0]) | (alt > ALT_RANGE[1]) | (speed > MAX_SPEED)
    if not bad.any():
        return None
    k = int(np.argmax(bad))
    what = (f"height {alt[k]:.1f} m outside [{ALT_RANGE[0]:g}, {ALT_RANGE[1]:g}] m"
            if not ALT_RANGE[0] <= alt[k] <= ALT_RANGE[1]
            else f"speed {speed[k]:.1f} m/s above {MAX_SPEED:g} m/s")
    return float(traj.index[k]), what


#: Most rows of the trajectory the HTML report of a streamed run is drawn from.
REPORT_ROWS = 200_000


def _samples_estimate(t_first: np.ndarray, t_last: float) -> int:
    """Samples of a record from its first piece and the time of its last sample."""
    if len(t_first) < 2 or not math.isfinite(t_last):
        return len(t_first)
    dt = float(np.median(np.diff(t_first)))
    return max(len(t_first), int(round((t_last - float(t_first[0])) / dt)) + 1)


class _ExactSum:
    r"""The exact sum of non-negative doubles fed in pieces: each ``x = M 2^{e-53}``
    (``M`` an integer of 53 bits) goes into a bin of its exponent as two integers of 27
    and 26 bits (``np.bincount`` sums of at most 2^26 of them are exact in float64),
    the bins into one Python integer. The mean is then correctly rounded
    (``Fraction``), whatever the pieces (the rounding of ``np.mean`` depends on them)."""

    _K = 1200

    def __init__(self) -> None:
        self.total = 0
        self.n = 0

    def add(self, x: np.ndarray) -> None:
        x = np.asarray(x, dtype=float).ravel()
        self.n += x.size
        for lo in range(0, x.size, 1 << 25):
            m, e = np.frexp(x[lo:lo + (1 << 25)])
            big = (m * 9007199254740992.0).astype(np.int64)
            idx = (e + 1100).astype(np.int64)
            hi = np.bincount(idx, weights=(big >> 26).astype(float), minlength=2200)
            low = np.bincount(idx, weights=(big & ((1 << 26) - 1)).astype(float),
                              minlength=2200)
            for i in np.flatnonzero((hi != 0) | (low != 0)):
                mant = (int(hi[i]) << 26) + int(low[i])
                self.total += mant << (int(i) - 1100 - 53 + self._K)

    def mean(self) -> float:
        from fractions import Fraction
        return float(Fraction(self.total, self.n << self._K))


class _TruthMetrics:
    """:func:`truth_metrics` accumulated over trajectory chunks (same rows compared,
    the RMS from the exact sum of squares, the maximum)."""

    _KEYS = ("pos_horizontal_m", "pos_vertical_m", "vel_horizontal_mps", "vel_vertical_mps",
             "heading_deg", "attitude_deg")

    def __init__(self, truth: pd.DataFrame, truth_path) -> None:
        self.truth = truth
        self.path = truth.attrs.get("source", "truth") if truth_path is None or \
            isinstance(truth_path, pd.DataFrame) else truth_path
        self.sums = {k: _ExactSum() for k in self._KEYS}
        self.max = {k: 0.0 for k in self._KEYS}
        self.rows = 0
        self.span = [math.nan, math.nan]

    def add(self, traj: pd.DataFrame) -> None:
        from ..analysis.metrics import interpolate_trajectory, trajectory_errors
        if not len(traj):
            return
        tt = self.truth.index.to_numpy(float)
        times = traj.index.to_numpy(float)
        if self.rows == 0 and math.isnan(self.span[0]):
            self.span[0] = float(times[0])
        self.span[1] = float(times[-1])
        keep = (times >= tt[0] - 1e-9) & (times <= tt[-1] + 1e-9)
        if not keep.any():
            return
        est = traj[keep]
        ref = interpolate_trajectory(self.truth, np.clip(est.index.to_numpy(float), tt[0],
                                                         tt[-1]))
        ref.index = est.index
        err = trajectory_errors(est, ref)
        arcsec_deg = 1.0 / 3600.0
        values = {"pos_horizontal_m": np.hypot(err["north"], err["east"]).to_numpy(),
                  "pos_vertical_m": err["down"].to_numpy(),
                  "vel_horizontal_mps": np.hypot(err["VN"], err["VE"]).to_numpy(),
                  "vel_vertical_mps": err["VD"].to_numpy(),
                  "heading_deg": err["att_d"].to_numpy() * arcsec_deg,
                  "attitude_deg": err["att_err"].to_numpy() * arcsec_deg}
        for k, x in values.items():
            self.sums[k].add(x ** 2)
            self.max[k] = max(self.max[k], float(np.max(np.abs(x))))
        self.rows += int(keep.sum())

    def result(self) -> dict[str, Any]:
        if self.rows == 0:
            raise InputError("truth trajectory does not overlap the output times "
                             f"[{self.span[0]!r}, {self.span[1]!r}] s", file=str(self.path))
        out: dict[str, Any] = {
            "truth": str(self.path), "compared_rows": self.rows,
            "method": "truth interpolated to the output times (linear position/velocity, "
                      "slerp attitude)"}
        for k in self._KEYS:
            out[k] = {"rms": float(np.sqrt(self.sums[k].mean())), "max": self.max[k]}
        return out


# ============================================================================ aided (INS/GNSS)
D2R = math.pi / 180.0

#: ``[integration]`` keys whose value is a scalar or an array of 3 (N, E, D).
_VECTOR_OR_SCALAR = {"sigma_pos": "m", "sigma_vel": "m/s", "sigma_att": "rad"}
_SCALARS = {
    "sigma_gyro_bias": ("rad/s", "initial gyro bias sigma, e.g. '3 deg/h'"),
    "sigma_accel_bias": ("m/s**2", "initial accelerometer bias sigma, e.g. '2 mg'"),
    "sigma_gyro_scale": ("", "initial gyro scale-factor sigma, e.g. '1000 ppm'"),
    "sigma_accel_scale": ("", "initial accelerometer scale-factor sigma, e.g. '1000 ppm'"),
    "arw": ("rad/s**0.5", "angle random walk, e.g. '0.15 deg/sqrt(h)'"),
    "vrw": ("m/s/sqrt(s)", "velocity random walk, e.g. '0.07 m/s/sqrt(h)'"),
    "gyro_bias_instability": ("rad/s", "gyro bias instability, e.g. '0.5 deg/h'"),
    "accel_bias_instability": ("m/s**2", "accelerometer bias instability, e.g. '0.05 mg'"),
    "gyro_bias_random_walk": ("rad/s/sqrt(s)", "gyro bias random-walk density, e.g. "
                              "'0.01 deg/h/sqrt(h)' (overrides gyro_bias_instability)"),
    "accel_bias_random_walk": ("m/s**2/sqrt(s)", "accelerometer bias random-walk density "
                               "(overrides accel_bias_instability)"),
}
#: Initial σ [rad] of roll, pitch and heading given in ``--init`` (when the
#: ``[integration]`` table sets no ``sigma_att``): 1°, 1°, 10° — a heading typed
#: in from a map or a compass is rarely better, and a σ that is too small makes the
#: filter ignore its own error (a 20° heading error stays 20° on a straight run).
GIVEN_ATTITUDE_SIGMA = (math.radians(1.0), math.radians(1.0), math.radians(10.0))
#: Initial σ [m] per axis of an antenna lever arm that was not given (the antenna of a
#: car or a hand-held receiver is within about a metre of the IMU, rarely more).
UNKNOWN_LEVER_ARM_SIGMA = 1.0
#: Default time over which a random-walk bias grows to its bias instability [s]
#: (the convention of the :class:`IntegrationConfig` defaults: density = BI / 30).
BIAS_RW_TIME = 900.0
#: σ [m] of a barometric height whose file has no ``sigma_alt`` column.
BARO_SIGMA = 2.0


def _integration_schema(raw: Mapping[str, Any]) -> dict[str, Spec]:
    """Schema of the ``[integration]`` table (``raw`` decides scalar vs 3-vector keys)."""
    from ..estimation.integration import FILTERS
    schema: dict[str, Spec] = {
        "imu": Spec(type=str, default=None,
                    doc="sensor preset (strapdown.imu.presets): noise, bias models and "
                        "initial sigmas from its catalogue values"),
        "imu_model": Spec(type=str, default=None,
                          doc="sensor model TOML (the [imu] table strapdown simulate uses)"),
        "recovery": Spec(type=bool, default=True,
                         doc="lock-out recovery: covariance inflation / reset to the aid"),
        "filter": Spec(type=str, default="kf", choices=FILTERS, doc="filter variant"),
        "adaptive_window": Spec(type=int, default=20, min=0,
                                doc="filter = \"adaptive\": epochs of the sliding window of "
                                    "the innovation statistics; 0: the growing mean over all "
                                    "past epochs (thesis eq. 3.28)"),
        "states": Spec(type=int, default=15, choices=(15, 21), doc="error states"),
        "smooth": Spec(type=bool, default=False, doc="RTS smoothing (if available)"),
        "feedback": Spec(type=str, default="closed", choices=("closed", "open")),
        "dt_cov": Spec(unit="s", default="0.1 s", min=1e-9, doc="covariance interval"),
        "bias_model": Spec(type=str, default=None,
                           choices=("random_walk", "constant", "gauss_markov"),
                           doc="bias model (default: the sensor's, see imu)"),
        "bias_tau": Spec(unit="s", default=None, min=1e-9,
                         doc="Gauss-Markov correlation time; random walk: time to reach the "
                             "bias instability (default 900 s)"),
        "lever_arm": Spec(type=list, unit="m", length=3, default=None,
                          doc="GNSS antenna in body axes FRD (default: unknown, estimated "
                              "from 0 with sigma_lever_arm 1 m)"),
        "gate": Spec(type=bool, default=True, doc="chi-square gate on (false: no gate)"),
        "gate_probability": Spec(type=float, default=0.9999, min=0.0, exclusive_min=True, max=1 - 1e-15),
        "output_every": Spec(type=int, default=1, min=1),
        "gnss_sigma_horizontal": Spec(unit="m", default=None, min=0.0, exclusive_min=True,
                                      doc="GNSS σ N/E when the file has no sigma columns"),
        "gnss_sigma_vertical": Spec(unit="m", default=None, min=0.0, exclusive_min=True,
                                    doc="GNSS σ D when the file has no sigma columns"),
        "gnss_sigma_velocity": Spec(unit="m/s", default=None, min=0.0, exclusive_min=True,
                                    doc="GNSS velocity σ when the file has velocity but no "
                                        "velocity sigma columns"),
        "use_velocity": Spec(type=bool, default=True, doc="use GNSS velocity when present"),
        "stale": Spec(type=str, default="drop", choices=("drop", "use"),
                      doc="stale (repeated) GNSS epochs"),
        "nhc": Spec(type=bool, default=False, doc="land-vehicle non-holonomic constraint"),
        "nhc_interval": Spec(unit="s", default="0.2 s", min=1e-6, doc="NHC update interval"),
        "nhc_sigma": Spec(unit="m/s", default="0.1 m/s", min=0.0, exclusive_min=True,
                          doc="NHC σ of the lateral and vertical velocity"),
        "wheel_lever_arm": Spec(type=list, unit="m", length=3, default=["0 m", "0 m", "0 m"],
                                doc="odometer/NHC wheel point in body axes FRD"),
        "vehicle_mounting": Spec(type=list, unit="rad", length=3,
                                 default=["0 deg", "0 deg", "0 deg"],
                                 doc="roll, pitch, heading of the IMU in the vehicle (NHC, "
                                     "odometer)"),
        "odometer_sigma": Spec(unit="m/s", default="0.1 m/s", min=0.0, exclusive_min=True,
                               doc="odometer σ when the file has no sigma_speed column"),
        "misalignment": Spec(type=bool, default=False,
                             doc="estimate the 12 sensor-axis couplings"),
        "sigma_misalignment": Spec(unit="rad", default="1 mrad", min=0.0, exclusive_min=True),
        "estimate_lever_arm": Spec(type=bool, default=None,
                                   doc="estimate the error of lever_arm (3 states; default: "
                                       "when lever_arm is not given)"),
        "sigma_lever_arm": Spec(unit="m", default=None, min=0.0, exclusive_min=True,
                                doc="initial sigma of the lever-arm error (default 0.1 m for a "
                                    "given lever_arm, 1 m for an unknown one)"),
        "latency": Spec(unit="s", default="0 s", doc="GNSS latency used (fix at t is the "
                                                     "antenna at t - latency)"),
        "estimate_latency": Spec(type=bool, default=False, doc="estimate the latency error"),
        "sigma_latency": Spec(unit="s", default="50 ms", min=0.0, exclusive_min=True),
        "zupt": Spec(type=str, default="off", choices=("off", "detect"),
                     doc="zero-velocity updates at standstills detected from the IMU"),
        "zupt_sigma": Spec(unit="m/s", default="0.02 m/s", min=0.0, exclusive_min=True, doc="ZUPT σ per axis"),
        "zupt_rate": Spec(unit="Hz", default="10 Hz", min=1e-6, doc="ZUPT epochs per second"),
        "zupt_window": Spec(unit="s", default="0.5 s", min=1e-6, doc="detector window"),
        "zupt_noise_scale": Spec(type=float, default=3.0, min=1e-6,
                                 doc="detector noise σ = scale * (ARW, VRW) * sqrt(f_imu) "
                                     "(margin for vibration at rest)"),
    }
    for key, unit in _VECTOR_OR_SCALAR.items():
        if isinstance(raw.get(key), (list, tuple)):
            schema[key] = Spec(type=list, unit=unit, length=3, default=None)
        else:
            schema[key] = Spec(unit=unit, default=None, min=0.0, exclusive_min=True)
    for key, (unit, doc) in _SCALARS.items():
        # a noise density of zero is no model of a real sensor (and a singular Q); a zero
        # initial bias or scale-factor σ is a sensor calibrated to that error: allowed
        schema[key] = Spec(unit=unit, default=None, min=0.0,
                           exclusive_min=key in ("arw", "vrw"), doc=doc)
    return schema


def load_navigate_config(path: str | Path | None, *, integration: bool = True
                         ) -> tuple[dict[str, Any], dict[str, Any]]:
    """``([navigator] mapping, validated [integration] table in SI)`` of a TOML file.

    The ``[integration]`` table takes quantities with units (catalogue units
    allowed, converted once to SI); an unknown table or key, a missing unit or
    a wrong dimension is a :class:`~strapdown.config.ConfigError` naming the
    file, line and key. ``integration=False`` (a pure-inertial run): a file without
    an ``[integration]`` table gives ``{}`` for it instead of the resolved defaults
    (nothing of the estimation package is imported); a table that is there is
    validated all the same.
    """
    raw: dict[str, Any] = {}
    if path is not None:
        try:
            with open(path, "rb") as fh:
                raw = tomllib.load(fh)
        except (OSError, ValueError, RecursionError):
            # unreadable, not UTF-8 or not TOML (TOMLDecodeError and UnicodeDecodeError
            # are ValueErrors): load_config below reports it with file and line
            raw = {}
    integ_raw = raw.get("integration", {})
    if integration or "integration" in raw:
        integ_schema: Any = _integration_schema(integ_raw if isinstance(integ_raw, Mapping)
                                                else {})
    else:                    # not needed and not given: no defaults to resolve
        integ_schema = Spec(type=dict, default=None)
    schema = {"navigator": Spec(type=dict, default=None), "integration": integ_schema}
    if path is None:
        doc = validate({}, schema, "<defaults>")
    else:
        doc = load_config(path, schema)
    return dict(doc["navigator"] or {}), doc["integration"] or {}


def integration_config(table: Mapping[str, Any], overrides: Mapping[str, Any],
                       coning_samples: int | None = None, source: str | None = None,
                       noise=None) -> IntegrationConfig:
    """:class:`IntegrationConfig` from a validated ``[integration]`` table and CLI overrides.

    Noise, bias model and initial sensor σ come from the sensor
    (:func:`sensor_noise`: ``imu = "<preset>"``, ``imu_model = "file.toml"``, else
    ``noise`` — e.g. the class chosen from the record's static start — else the
    consumer-MEMS default); a noise key given in the table overrides its
    sensor-derived value (a bias key, ``bias_model`` or ``bias_tau`` replaces the
    sensor's whole bias model). An antenna lever arm that is not given is unknown:
    it is estimated from zero with σ :data:`UNKNOWN_LEVER_ARM_SIGMA` (an unknown
    1.2 m vertical offset otherwise biases the height outside its 3σ). Bias
    driving noise of the table keys: with ``bias_model = "random_walk"`` the density is
    ``*_bias_random_walk`` if given, else ``*_bias_instability / sqrt(bias_tau)``
    (``bias_tau`` default :data:`BIAS_RW_TIME`, i.e. the random walk reaches the
    bias instability after 900 s, the convention of the library defaults); with
    ``"gauss_markov"`` the bias instability is the steady-state σ and
    ``bias_tau`` the correlation time (required).
    """
    t = dict(table)
    t.update({k: v for k, v in overrides.items() if v is not None})
    kw: dict[str, Any] = sensor_noise_kwargs(t, source, noise)
    for key in ("states", "filter", "adaptive_window", "dt_cov", "feedback", "output_every"):
        kw[key] = t[key]
    if t["bias_model"] is not None:
        kw["bias_model"] = t["bias_model"]
    kw.setdefault("bias_model", "random_walk")
    for key in ("sigma_pos", "sigma_vel", "sigma_att", "sigma_gyro_bias", "sigma_accel_bias",
                "sigma_gyro_scale", "sigma_accel_scale", "arw", "vrw"):
        if t.get(key) is not None:
            kw[key] = tuple(t[key]) if isinstance(t[key], (list, tuple)) else t[key]
    unknown_lever = t["lever_arm"] is None
    kw["lever_arm"] = (0.0, 0.0, 0.0) if unknown_lever else tuple(t["lever_arm"])
    est = t["estimate_lever_arm"]
    kw["estimate_lever_arm"] = unknown_lever if est is None else bool(est)
    kw["sigma_lever_arm"] = (t["sigma_lever_arm"] if t["sigma_lever_arm"] is not None
                             else UNKNOWN_LEVER_ARM_SIGMA if unknown_lever else 0.1)
    kw["wheel_lever_arm"] = tuple(t["wheel_lever_arm"])
    kw["vehicle_mounting"] = tuple(t["vehicle_mounting"])
    for key in ("nhc", "nhc_interval", "nhc_sigma", "odometer_sigma", "zupt_sigma",
                "misalignment", "sigma_misalignment",
                "latency", "estimate_latency", "sigma_latency"):
        kw[key] = t[key]
    kw["gate_probability"] = t["gate_probability"] if t["gate"] else None
    from ..estimation.health import HealthConfig
    from ..estimation.integration import IntegrationConfig
    kw["health"] = HealthConfig(enabled=bool(t.get("recovery", True)))
    if coning_samples is not None:
        kw["coning_samples"] = int(coning_samples)
    model = kw["bias_model"]
    for sensor in ("gyro", "accel"):
        bi, rw = t.get(f"{sensor}_bias_instability"), t.get(f"{sensor}_bias_random_walk")
        if model == "random_walk":
            if rw is not None and bi is not None:
                raise ConfigError(f"give {sensor}_bias_instability or {sensor}_bias_random_walk, "
                                  "not both", file=source,
                                  key=f"integration.{sensor}_bias_random_walk")
            if rw is not None:
                kw[f"{sensor}_bias_instability"] = rw
            elif bi is not None:
                tau = t["bias_tau"] if t["bias_tau"] is not None else BIAS_RW_TIME
                kw[f"{sensor}_bias_instability"] = bi / math.sqrt(tau)
        elif model == "gauss_markov":
            if rw is not None:
                raise ConfigError(f"{sensor}_bias_random_walk needs bias_model = "
                                  "'random_walk'", file=source,
                                  key=f"integration.{sensor}_bias_random_walk")
            if bi is not None:
                kw[f"{sensor}_bias_instability"] = bi
    if model == "gauss_markov" and "bias_tau" not in kw:
        if t["bias_tau"] is None:
            raise ConfigError("bias_model = 'gauss_markov' needs bias_tau (e.g. '300 s')",
                              file=source, key="integration.bias_tau")
        kw["bias_tau"] = t["bias_tau"]
    kw["smooth"] = bool(t["smooth"])
    try:
        return IntegrationConfig(**kw)
    except (TypeError, ValueError, NotImplementedError) as exc:
        raise InputError(f"[integration]: {exc}", file=source) from None


#: Noise keys of the ``[integration]`` table that override a sensor-derived value.
_NOISE_KEYS = ("arw", "vrw", "sigma_gyro_bias", "sigma_accel_bias", "sigma_gyro_scale",
               "sigma_accel_scale", "gyro_bias_instability", "accel_bias_instability",
               "gyro_bias_random_walk", "accel_bias_random_walk")


def sensor_known(table: Mapping[str, Any]) -> bool:
    """The ``[integration]`` table names the sensor (``imu`` or ``imu_model``)."""
    return table.get("imu") is not None or table.get("imu_model") is not None


def sensor_noise(table: Mapping[str, Any], source: str | None = None, default=None):
    """The :class:`~strapdown.estimation.sensor_noise.SensorNoise` of an ``[integration]``
    table: ``imu = "<preset>"``, ``imu_model = "file.toml"`` (relative to the config
    file), or — neither given — ``default``, else the robust consumer-MEMS default
    :data:`~strapdown.estimation.sensor_noise.CONSUMER_MEMS` (an unknown sensor is
    assumed poor, never optimistic)."""
    from ..estimation import sensor_noise as sn
    states = int(table.get("states") or 15)
    if table.get("imu") is not None and table.get("imu_model") is not None:
        raise ConfigError("give imu (a preset) or imu_model (a file), not both", file=source,
                          key="integration.imu_model")
    if table.get("imu") is not None:
        try:
            return sn.noise_from_preset(str(table["imu"]), states)
        except ConfigError as exc:
            raise ConfigError(str(exc.args[0]) if exc.args else str(exc), file=source,
                              key="integration.imu") from None
    if table.get("imu_model") is not None:
        path = Path(str(table["imu_model"]))
        if not path.is_absolute() and source is not None:
            path = Path(source).parent / path
        return sn.noise_from_file(path, states)
    return sn.CONSUMER_MEMS if default is None else default


def sensor_noise_kwargs(table: Mapping[str, Any], source: str | None = None,
                        default=None) -> dict[str, Any]:
    """:class:`IntegrationConfig` noise keywords from the sensor (:func:`sensor_noise`),
    without those the table sets explicitly (these override it)."""
    noise = sensor_noise(table, source, default)
    kw = noise.config_kwargs(int(table.get("states") or 15))
    explicit = [k for k in _NOISE_KEYS if table.get(k) is not None]
    if (table.get("bias_model") is not None or table.get("bias_tau") is not None
            or any(k.endswith(("_instability", "_random_walk")) for k in explicit)):
        for k in ("gyro_bias_instability", "accel_bias_instability", "bias_model", "bias_tau"):
            kw.pop(k, None)
    for k in explicit:
        kw.pop(k, None)
    return kw


def _on_imu_time_scale(gnss: pd.DataFrame, imu_origin: str | None, imu_week: int | None
                       ) -> tuple[pd.DataFrame, str | None]:
    """GNSS time tags on the IMU's time scale when both scales are known and differ
    (:func:`strapdown.io.timescale.convert_origin`); the conversion made, or None."""
    g_origin = gnss.attrs.get("time_origin")
    if imu_origin is None or g_origin is None or g_origin == imu_origin:
        return gnss, None
    from ..io.timescale import convert_origin
    t = convert_origin(gnss.index.to_numpy(float), g_origin, imu_origin,
                       gps_week=gnss.attrs.get("gps_week") if g_origin == "week" else imu_week)
    out = gnss.copy()
    out.index = pd.Index(t, name="t")
    return out, f"{g_origin} -> {imu_origin}"


#: GNSS columns the integration uses (the readers' extra columns are dropped).
_GNSS_VALUES = ("lat", "lon", "alt") + SIGMA_COLUMNS + VELOCITY_COLUMNS + SIGMA_VELOCITY_COLUMNS
_GNSS_USED = _GNSS_VALUES + ("stale", "t_received")


def check_gnss_against_init(given: Mapping[str, Any], gnss: pd.DataFrame, ginfo: dict,
                            gnss_path: str | Path, t0: float) -> None:
    """The GNSS file against the rest of the run, before the filter starts: the first fix
    near the ``--init`` position when one was given
    (:func:`strapdown.io.plausibility.check_init_against_gnss`, an :class:`InputError`
    naming both), and each warning of the file's own checks (``ginfo["checks"]``:
    σ far below the fixes' scatter, angles that may be radians) issued once."""
    from ..io.plausibility import check_init_against_gnss
    if given.get("lat") is not None and given.get("lon") is not None and len(gnss):
        pva = {k: (0.0 if v is None else float(v)) for k, v in given.items()}
        check_init_against_gnss(pva, gnss, gnss_path, t0=t0)
    for text in ginfo.get("checks") or []:
        warnings.warn(f"{gnss_path}: {text}", UserWarning, stacklevel=3)


def prepare_gnss(path: str | Path, t0: float, t1: float, table: Mapping[str, Any], *,
                 time_origin: str | None = None, gps_week: int | None = None,
                 fmt: str | None = None, date: str | None = None
                 ) -> tuple[pd.DataFrame, dict[str, Any]]:
    """Read and check GNSS fixes for :func:`integrate`.

    Any format of :func:`strapdown.io.load.load_gnss`; its readers check order,
    σ > 0 and finite values. The time tags are put on the IMU's time scale
    (``time_origin``/``gps_week`` of the IMU data, when both are known). Epochs
    outside the IMU span ``[t0, t1]`` are dropped and counted
    (``info["outside_imu_span"]``; none left is an error that shows both
    spans); missing σ columns are filled from ``gnss_sigma_*`` (else an error),
    and stale epochs are dropped unless ``stale = "use"``. The fixes used then pass
    :func:`strapdown.io.plausibility.check_gnss_frame` (radians, ranges, speeds
    against the velocity columns: errors); its warnings (σ below the scatter)
    are ``info["checks"]``, a list of strings.
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", StaleEpochWarning)
        gnss = load_gnss(path, fmt=fmt, date=date)
    gnss, converted = _on_imu_time_scale(gnss, time_origin, gps_week)
    for c in [c for c in gnss.columns if c not in _GNSS_USED]:
        del gnss[c]
    if "stale" not in gnss.columns:
        from ..io.gnss_csv import find_stale
        gnss["stale"] = find_stale(gnss[[c for c in _GNSS_VALUES if c in gnss.columns]]
                                   .to_numpy(float))
    t = gnss.index.to_numpy(float)
    outside = (t < t0) | (t > t1)
    if outside.all():
        raise InputError(f"no GNSS epoch inside the IMU time span [{t0!r}, {t1!r}] s: the "
                         f"fixes span [{float(t[0])!r}, {float(t[-1])!r}] s"
                         + ("" if converted else " (different time scales? the IMU time "
                            "tags must be on the GNSS time scale, or use --time-offset)"),
                         file=str(path))
    info: dict[str, Any] = {"epochs": len(gnss), "outside_imu_span": int(outside.sum()),
                            "time_scale": converted}
    gnss = gnss[~outside]
    info["stale"] = int(gnss["stale"].sum())
    for group in (SIGMA_COLUMNS, VELOCITY_COLUMNS + SIGMA_VELOCITY_COLUMNS):
        present = [c for c in group if c in gnss.columns]
        if present and gnss[present].isna().all(axis=None):
            gnss = gnss.drop(columns=present)       # e.g. NavSatFix without covariance
    if all(c in gnss.columns for c in VELOCITY_COLUMNS) and \
            gnss[list(VELOCITY_COLUMNS)].isna().any(axis=None):
        gnss = gnss.drop(columns=[c for c in VELOCITY_COLUMNS + SIGMA_VELOCITY_COLUMNS
                                  if c in gnss.columns])    # velocity not at every fix
        info["velocity_incomplete"] = True
    if all(c in gnss.columns for c in SIGMA_COLUMNS) and \
            gnss[list(SIGMA_COLUMNS)].isna().any(axis=None):
        sh, sv = table.get("gnss_sigma_horizontal"), table.get("gnss_sigma_vertical")
        if sh is None or sv is None:
            raise InputError("some GNSS fixes have no sigma (NaN); set gnss_sigma_horizontal "
                             "and gnss_sigma_vertical in the [integration] table for them",
                             file=str(path), column="sigma_n")
        gnss = gnss.fillna({"sigma_n": sh, "sigma_e": sh, "sigma_d": sv})
    if not all(c in gnss.columns for c in SIGMA_COLUMNS):
        sh, sv = table.get("gnss_sigma_horizontal"), table.get("gnss_sigma_vertical")
        if sh is None or sv is None:
            raise InputError("GNSS file has no sigma_n, sigma_e, sigma_d columns; add them or "
                             "set gnss_sigma_horizontal and gnss_sigma_vertical in the "
                             "[integration] table", file=str(path), column="sigma_n")
        gnss["sigma_n"] = sh
        gnss["sigma_e"] = sh
        gnss["sigma_d"] = sv
    has_vel = all(c in gnss.columns for c in VELOCITY_COLUMNS)
    if has_vel and not table.get("use_velocity", True):
        gnss = gnss.drop(columns=[c for c in VELOCITY_COLUMNS + SIGMA_VELOCITY_COLUMNS
                                  if c in gnss.columns])
        has_vel = False
    if has_vel and not all(c in gnss.columns for c in SIGMA_VELOCITY_COLUMNS):
        sv = table.get("gnss_sigma_velocity")
        if sv is None:
            raise InputError("GNSS file has velocity VN, VE, VD but no sigma_vn, sigma_ve, "
                             "sigma_vd; add them, set gnss_sigma_velocity, or set "
                             "use_velocity = false in the [integration] table",
                             file=str(path), column="sigma_vn")
        for c in SIGMA_VELOCITY_COLUMNS:
            gnss[c] = sv
    info["velocity"] = bool(has_vel)
    if table.get("stale", "drop") == "drop" and info["stale"]:
        gnss = gnss[~gnss["stale"].to_numpy()]
    from ..io.plausibility import check_gnss_frame
    info["checks"] = check_gnss_frame(gnss, str(path))
    info["used_epochs"] = len(gnss)
    if len(gnss) == 0:
        raise InputError("no usable GNSS epochs", file=str(path))
    return gnss, info


def data_integration_config(t, dth, dv, gnss: pd.DataFrame,
                            table: Mapping[str, Any] | None = None,
                            overrides: Mapping[str, Any] | None = None,
                            source: str | None = None, coning_samples: int | None = None
                            ) -> tuple[IntegrationConfig, dict[str, Any]]:
    """:func:`integration_config` as ``strapdown navigate`` makes it for a record: with
    the sensor class chosen from its static start when the table does not name the
    sensor (:func:`_sensor_class`); ``table`` None: the defaults. Returns the config
    and how the sensor was chosen."""
    table = dict(load_navigate_config(None)[1] if table is None else table)
    overrides = dict(overrides or {})
    noise, info = None, {"class": "given"}
    if not sensor_known(table):
        noise, info = _sensor_class(t, dth, dv, gnss,
                                    int(overrides.get("states") or table["states"]))
    return integration_config(table, overrides, coning_samples=coning_samples, source=source,
                              noise=noise), info


def _sensor_class(t, dth, dv, gnss: pd.DataFrame, states: int):
    """Noise of an unknown sensor: the class its static start shows
    (:func:`strapdown.estimation.sensor_class.select_sensor_class`), or None (the
    consumer-MEMS default) without a static start of
    :data:`~strapdown.estimation.sensor_class.MIN_STATIC` seconds."""
    from ..alignment.auto import static_start
    from ..estimation.sensor_class import MIN_STATIC, select_sensor_class, static_evidence
    t1, _ = static_start(t, dth, dv, gnss)
    ev = static_evidence(t, dth, dv, t1, float(gnss["lat"].iloc[0]), float(gnss["alt"].iloc[0]))
    if ev is None:
        return None, {"class": "consumer_mems",
                      "why": f"no static start of {MIN_STATIC:g} s to choose the class from "
                             f"(found {t1 - float(t[0]):.3g} s)"}
    return select_sensor_class(ev, states)


def _apply_time_offset(t, dth, dv, gnss: pd.DataFrame, value: str | float,
                       t_end: float | None = None) -> tuple[pd.DataFrame, dict[str, Any]]:
    """GNSS time tags minus the offset (``"auto"``: estimated, applied when usable);
    the epochs kept are those in ``[t[0], t_end]`` (default ``t[-1]``)."""
    if str(value).strip().lower() == "auto":
        from ..estimation.time_offset import estimate_time_offset
        est = estimate_time_offset(t, dth, dv, gnss)
        info = dict(est.to_dict(), applied=bool(est.usable))
        if not est.usable:
            warnings.warn(f"--time-offset auto: not applied ({est.reason})", UserWarning,
                          stacklevel=3)
            return gnss, info
        offset = float(est.offset)
    else:
        try:
            offset = float(value)
        except ValueError:
            raise InputError(f"--time-offset: expected 'auto' or seconds, got {value!r}"
                             ) from None
        if not math.isfinite(offset):
            raise InputError(f"--time-offset: expected a finite number, got {value!r}")
        info = {"offset": offset, "method": "given", "applied": True}
    g = gnss.copy()
    g.index = pd.Index(g.index.to_numpy(float) - offset, name=gnss.index.name)
    g = g[(g.index >= t[0]) & (g.index <= (t[-1] if t_end is None else t_end))]
    if len(g) == 0:
        raise OptionError(f"{offset:g} s leaves no GNSS epoch inside the IMU record; "
                          "expected the GNSS time-tag latency (typically well under 1 s)",
                          "--time-offset")
    return g, info


def imu_increments(imu) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(t, dtheta, dv)`` of an :class:`~strapdown.io.imu_csv.ImuData`
    (:meth:`ImuData.increments`: rates by the trapezoid rule)."""
    return imu.increments()


def truth_metrics(traj: pd.DataFrame, truth_path: str | Path | pd.DataFrame
                  ) -> dict[str, Any]:
    """RMS and maximum errors of ``traj`` against a truth trajectory (a file of any format
    :func:`strapdown.io.load.load_trajectory` reads, or its frame).

    The truth is interpolated to the output times inside its span (linear in
    position and velocity, slerp in attitude; output rows outside the truth
    span are not compared), then :func:`strapdown.analysis.metrics.trajectory_errors`
    gives the NED position, velocity and attitude errors. Reported: horizontal
    ``sqrt(dN^2 + dE^2)`` and vertical ``|dD|`` position [m] and velocity
    [m/s], heading error (the down component of the NED attitude error) and
    total attitude error angle [deg].
    """
    if isinstance(truth_path, pd.DataFrame):
        truth = truth_path
        truth_path = truth.attrs.get("source", "truth")
    else:
        truth = load_trajectory(truth_path)
    acc = _TruthMetrics(truth, truth_path)
    acc.add(traj)
    return acc.result()


def sidecar_paths(out: str | Path) -> dict[str, Path]:
    """``<stem>_sigma.csv``, ``<stem>_innovations.csv``, ``<stem>_rejected.csv``,
    ``<stem>_events.csv`` (recovery events) and ``<stem>_sensor_errors.csv`` next to
    ``out``."""
    out = Path(out)
    return {k: out.with_name(f"{out.stem}_{k}.csv")
            for k in ("sigma", "innovations", "rejected", "events", "sensor_errors")}


def _merge_epochs(traj: pd.DataFrame, epochs: pd.DataFrame, tol: float = 1e-9) -> pd.DataFrame:
    """Trajectory rows with the corrected epoch rows in place of (or between) them.

    The rows of ``traj`` within ``tol`` of an epoch are dropped, the epoch rows added,
    all sorted by time (stable: a trajectory row before an epoch row at the same
    time) and of equal times the last kept -- as ``pd.concat`` + ``sort_index`` +
    ``duplicated(keep="last")`` would, in one pass over the column arrays."""
    if epochs.empty:
        return traj
    te = epochs.index.to_numpy(float)
    tr = traj.index.to_numpy(float)
    j = np.clip(np.searchsorted(te, tr), 1, len(te)) if len(te) > 1 else np.zeros(len(tr), int)
    near = np.abs(tr - te[np.clip(j, 0, len(te) - 1)]) <= tol
    if len(te) > 1:
        near |= np.abs(tr - te[j - 1]) <= tol
    cols = list(traj.columns)
    if any(traj[c].dtype != np.float64 or epochs[c].dtype != np.float64 for c in cols):
        merged = pd.concat([traj[~near], epochs[cols]]).sort_index(kind="stable")
        return merged[~merged.index.duplicated(keep="last")]
    keep = ~near
    t = np.concatenate([tr[keep], te])
    order = np.argsort(t, kind="stable")
    ts = t[order]
    last = np.ones(len(ts), dtype=bool)
    last[:-1] = ts[1:] != ts[:-1]
    take = order[last]
    block = np.empty((len(cols), len(take)))
    for i, c in enumerate(cols):
        block[i] = np.concatenate([traj[c].to_numpy()[keep], epochs[c].to_numpy()])[take]
    name = traj.index.name if epochs.index.name == traj.index.name else None
    return pd.DataFrame(block.T, columns=cols, index=pd.Index(ts[last], name=name),
                        copy=False)


def _aided_start(t, dth, dv, gnss: pd.DataFrame, ginfo: dict, given: Mapping[str, Any],
                 integration: Mapping[str, Any], overrides: Mapping[str, Any],
                 navigator: Mapping[str, Any], source: str | None, time_offset,
                 gnss_path: str | Path, t_end: float):
    """The start of an aided run from the first IMU samples ``t, dth, dv`` (the whole
    record in memory, the first piece when streamed) and the prepared fixes: the filter
    configuration from the data (:func:`data_integration_config`), the ``--time-offset``,
    the checks of the fixes against ``--init`` (:func:`check_gnss_against_init`), and the
    initial state -- given, or by :func:`strapdown.alignment.auto.auto_initialize`, which
    starts the navigation at sample ``k0`` (the fixes before it dropped).

    Returns ``(gnss, cfg, pva, k0, (sensor_info, offset_info, init_info))``.
    """
    cfg, sensor_info = data_integration_config(
        t, dth, dv, gnss, integration, overrides, source=source,
        coning_samples=overrides.get("coning_samples") or navigator.get("coning_samples"))
    offset_info = None
    if time_offset is not None:
        gnss, offset_info = _apply_time_offset(t, dth, dv, gnss, time_offset, t_end=t_end)
    check_gnss_against_init(given, gnss, ginfo, gnss_path, float(t[0]))
    init_info: dict[str, Any] = {"given": given}
    k0 = 0
    if all(v is not None for v in given.values()):
        pva = {k: float(v) for k, v in given.items()}
        init_info["method"] = "given"
        if integration.get("sigma_att") is None:
            # a typed-in attitude: a level within a degree, a heading within ten
            cfg = replace(cfg, sigma_att=GIVEN_ATTITUDE_SIGMA)
    else:
        from ..alignment.auto import auto_initialize
        auto = auto_initialize(t, dth, dv, gnss, given=given, arw=cfg.arw, vrw=cfg.vrw,
                               gyro_bias=cfg.sigma_gyro_bias,
                               accel_bias=cfg.sigma_accel_bias, lever_arm=cfg.lever_arm)
        pva = auto.pva0
        cfg = replace(cfg, sigma_pos=tuple(auto.sigma_pos), sigma_vel=tuple(auto.sigma_vel),
                      sigma_att=tuple(auto.sigma_att))
        k0 = int(np.searchsorted(t, auto.t_start - 1e-9))
        gnss = gnss[gnss.index.to_numpy(float) > t[k0]]
        if len(gnss) == 0:
            raise InputError("no GNSS epoch after the initialisation time "
                             f"{float(t[k0]):.3f} s", file=str(gnss_path))
        init_info.update(method=auto.method, t_start=float(t[k0]), line=auto.init_line(),
                         report=auto.report)
    return gnss, cfg, pva, k0, (sensor_info, offset_info, init_info)


def _read_aids(odometer_path, baro_path, t_start: float, t_end: float):
    """``(odometer, n_odometer, baro, n_baro)``: the odometer and barometer files read
    (or None), each cut to the navigated span ``[t_start, t_end]`` (the counts are of the
    whole files, for the summary); a baro file without ``sigma_alt`` gets
    :data:`BARO_SIGMA`."""
    odometer, n_odo = None, 0
    if odometer_path is not None:
        from ..io.odometer_csv import read_odometer
        odometer = read_odometer(odometer_path)
        n_odo = len(odometer)
        odometer = odometer[(odometer.index >= t_start) & (odometer.index <= t_end)]
    baro, n_baro = None, 0
    if baro_path is not None:
        from ..io.baro_csv import read_baro
        baro = read_baro(baro_path)
        n_baro = len(baro)
        baro = baro[(baro.index > t_start) & (baro.index <= t_end)]
        if "sigma_alt" not in baro.columns:
            baro = baro.assign(sigma_alt=BARO_SIGMA)
    return odometer, n_odo, baro, n_baro


def _aided_summary(imu_path, kind: str, gnss_path, ginfo: dict, calibration, report,
                   odometer: tuple, baro: tuple, out, side: dict, cfg, res,
                   info: tuple) -> dict[str, Any]:
    """The parts of an aided run's summary that the streamed and the in-memory run share:
    inputs and their epoch counts (``odometer``/``baro``: ``(path, frame used, epochs in
    the file)``), outputs, the filter configuration, timing and health; ``info``:
    ``(init, time_offset, sensor)``."""
    odometer_path, odometer_used, n_odo = odometer
    baro_path, baro_used, n_baro = baro
    init_info, offset_info, sensor_info = info
    return {
        "imu": str(imu_path), "kind": kind, "gnss": str(gnss_path),
        "gnss_epochs": ginfo["epochs"], "gnss_epochs_used": ginfo["used_epochs"],
        "gnss_stale": ginfo["stale"], "gnss_velocity": ginfo["velocity"],
        "odometer": None if odometer_path is None else str(odometer_path),
        "calibration": None if calibration is None else str(calibration),
        "odometer_epochs": n_odo, "baro": None if baro_path is None else str(baro_path),
        "baro_epochs": n_baro, "baro_epochs_used": 0 if baro_used is None else len(baro_used),
        "gnss_outside_imu_span": ginfo["outside_imu_span"],
        "gnss_time_scale": ginfo["time_scale"], "gnss_checks": list(ginfo.get("checks") or []),
        "report": None if report is None else str(Path(report) / "index.html"),
        "odometer_epochs_used": 0 if odometer_used is None else len(odometer_used),
        "mode": "aided", "out": str(out), "sidecars": {k: str(v) for k, v in side.items()},
        "filter": cfg.filter, "states": cfg.states, "feedback": cfg.feedback,
        "config": {f.name: (asdict(getattr(cfg, f.name)) if is_dataclass(getattr(cfg, f.name))
                            else getattr(cfg, f.name)) for f in fields(cfg)},
        "timing": res.timing,
        "covariance_repairs": res.diagnostics.get("covariance_repairs", 0),
        "init": init_info, "time_offset": offset_info, "sensor": sensor_info,
        "health": res.health,
    }


def run_navigate_aided(imu_path: str | Path, init: str | None, gnss_path: str | Path,
                       out: str | Path, navigator: Mapping[str, Any],
                       integration: Mapping[str, Any], overrides: Mapping[str, Any],
                       imu_axes: str = "FRD", truth: str | Path | None = None,
                       source: str | None = None, odometer_path: str | Path | None = None,
                       calibration: str | Path | None = None,
                       time_offset: str | float | None = None,
                       imu_options: ImuOptions | None = None,
                       baro_path: str | Path | None = None,
                       report: str | Path | None = None,
                       gnss_format: str | None = None, gnss_date: str | None = None,
                       progress=None, chunk: int = 1 << 13) -> dict[str, Any]:
    """INS/GNSS navigation: read the inputs, run the integration, write the outputs.

    Streamed (closed loop without smoothing, no ZUPT detection): the IMU record is
    read in chunks of ``chunk`` samples (:func:`strapdown.io.imu_stream.open_imu_stream`),
    fed to :func:`strapdown.estimation.integration.integrate_stream`, and the
    trajectory rows, with the corrected GNSS-epoch rows merged in as
    :func:`_merge_epochs` does, go to the output as they come
    (:class:`strapdown.io.save_stream.SolutionStream`), and so do the per-epoch
    sidecars (σ, sensor errors, innovations, rejected: :class:`_SidecarSpool`, taken
    from the run after each chunk by
    :func:`strapdown.estimation.integration.take_epochs`; the same bytes as the
    in-memory workflow writes). What the end of the run needs is kept compact: the
    health summary's digest of the innovations
    (:class:`strapdown.estimation.health.InnovationDigest`, 10 bytes an update), the
    last σ, the counts; the recovery events (few) are written at the end. Memory then
    does not grow with the record except by the aids' own arrays (GNSS: the frame
    and :class:`~strapdown.estimation.aids.GnssAid`, about 200 bytes a fix) and
    13 bytes an aid epoch. With ``report`` (the plots need the series) or an output
    format written in memory (KML, GPX, GeoJSON, ``.pos``, ``.nav``) the per-epoch
    frames are kept too and memory grows with the record (about 0.6 kB an epoch);
    ``smooth`` runs in memory (below). The settings taken
    from the data -- the sensor class from the static start, the automatic
    initialisation, ``--time-offset auto`` and the IMU interval of the covariance
    steps -- are computed on the record's first piece
    (:data:`strapdown.io.imu_stream.PREFIX_SAMPLES` samples, 10.9 min at 200 Hz): the
    whole record when it is shorter, so such a record gives what the in-memory run
    gave; a documented prefix rather than a first pass over the file, because each of
    them looks at the start of the record (a static start, the first fixes) and a
    second pass would double the reading time (the tests on the recorded data --
    the Kingston drive, the rtklib walk -- give the same results with this piece as
    with 2^19 samples). ``[integration] smooth`` (RTS needs
    every epoch's covariances), ``feedback = "open"`` (the output is the epochs) and
    ``zupt = "detect"`` (the standstill detector looks at the whole record) run in
    memory (:func:`_run_navigate_aided_memory`).

    ``init``: the ``--init`` text; None, ``auto`` or a partial line start by
    :func:`strapdown.alignment.auto.auto_initialize`. ``time_offset``: ``"auto"`` or
    seconds. Outputs, sidecars and the other arguments: as described in
    :func:`_run_navigate_aided_memory`.
    """
    table = dict(integration)
    table.update({k: v for k, v in overrides.items() if v is not None})
    args = dict(imu_path=imu_path, init=init, gnss_path=gnss_path, out=out,
                navigator=navigator, integration=integration, overrides=overrides,
                imu_axes=imu_axes, truth=truth, source=source, odometer_path=odometer_path,
                calibration=calibration, time_offset=time_offset, imu_options=imu_options,
                baro_path=baro_path, report=report, gnss_format=gnss_format,
                gnss_date=gnss_date, progress=progress)
    if table.get("smooth") or table.get("feedback", "closed") != "closed" or \
            integration.get("zupt", "off") == "detect":
        return _run_navigate_aided_memory(**args)
    return _run_navigate_aided_stream(chunk=chunk, **args)


def _increments_of(chunks, kind: str):
    """``(t, dtheta, dv)`` pieces of :class:`ImuChunk` pieces (rates: the trapezoid rule
    of :meth:`ImuData.increments` with the sample before each piece)."""
    prev = None
    for piece in chunks:
        t, g, a = piece.t, piece.gyro, piece.accel
        if kind == "increments":
            yield t, g, a
            continue
        if prev is None:
            tt, gg, aa = t, g, a
        else:
            tt = np.concatenate(([prev[0]], t))
            gg, aa = np.vstack((prev[1], g)), np.vstack((prev[2], a))
        dt = np.diff(tt)[:, None]
        out = []
        for x in (gg, aa):
            inc = np.zeros_like(x)
            inc[1:] = 0.5 * (x[1:] + x[:-1]) * dt
            out.append(inc if prev is None else inc[1:])
        prev = (t[-1], g[-1:], a[-1:])
        yield t, out[0], out[1]


def _skip(pieces, k0: int):
    """The pieces without the first ``k0`` samples."""
    for t, g, a in pieces:
        if k0 >= len(t):
            k0 -= len(t)
            continue
        yield t[k0:], g[k0:], a[k0:]
        k0 = 0


class _EpochMerge:
    """The closed-loop output in time order, as :func:`_merge_epochs` makes it from the
    whole trajectory: navigator rows within ``tol`` of an epoch replaced by the epoch
    rows, of equal times the last. Rows earlier than a cut that no later row can
    reach (the last navigator row so far, minus 1 µs: later rows and events are at or
    after it) are final and written."""

    def __init__(self, first: pd.DataFrame, write, tol: float = 1e-9) -> None:
        self.traj = [first]
        self.eps: list[pd.DataFrame] = []
        self.n_ep = 0
        self.done_te = np.empty(0)
        self.write = write
        self.tol = tol
        self.last = None

    def rows(self, out: np.ndarray) -> None:
        self.traj.append(trajectory_frame(out))

    def step(self, ep: np.ndarray, final: bool) -> None:
        """Take the epoch rows made since the last step (``(k, 11)``, the navigator
        form, :func:`strapdown.estimation.integration.take_epochs`) and write the rows
        that are final (all of them with ``final``)."""
        from .. import rotation as rot
        self.n_ep += len(ep)
        if len(ep):
            rph = np.column_stack(rot.rph_from_quat(ep[:, 7:11]))
            self.eps.append(trajectory_frame(np.hstack([ep, rph])))
        tr = pd.concat(self.traj) if len(self.traj) > 1 else self.traj[0]
        ep_f = (pd.concat(self.eps) if len(self.eps) > 1 else self.eps[0]) if self.eps \
            else None
        t_tr = tr.index.to_numpy(float)
        cut = math.inf if final else (float(t_tr[-1]) - 1e-6 if len(t_tr) else -math.inf)
        t_ep = ep_f.index.to_numpy(float) if ep_f is not None else np.empty(0)
        n_tr, n_ep = int(np.searchsorted(t_tr, cut)), int(np.searchsorted(t_ep, cut))
        if n_tr == 0 and n_ep == 0:
            return
        e_all = np.concatenate((self.done_te, t_ep))
        tr_f = t_tr[:n_tr]
        near = np.zeros(n_tr, dtype=bool)
        if e_all.size:
            j = np.searchsorted(e_all, tr_f)
            near |= np.abs(tr_f - e_all[np.clip(j, 0, e_all.size - 1)]) <= self.tol
            near |= np.abs(tr_f - e_all[np.clip(j - 1, 0, e_all.size - 1)]) <= self.tol
        keep = ~near
        vals_tr = tr.to_numpy()[:n_tr][keep]
        vals_ep = ep_f.to_numpy()[:n_ep] if ep_f is not None else np.empty((0, 13))
        t = np.concatenate((tr_f[keep], t_ep[:n_ep]))
        order = np.argsort(t, kind="stable")
        ts = t[order]
        lastm = np.ones(len(ts), dtype=bool)
        lastm[:-1] = ts[1:] != ts[:-1]
        take = order[lastm]
        vals = np.concatenate((vals_tr, vals_ep))[take]
        frame = pd.DataFrame(vals, columns=TRAJECTORY_COLUMNS,
                             index=pd.Index(ts[lastm], name="t"))
        self.done_te = np.concatenate((self.done_te, t_ep[:n_ep]))[-64:]
        self.traj = [tr.iloc[n_tr:]]
        self.eps = [ep_f.iloc[n_ep:]] if ep_f is not None and n_ep < len(ep_f) else []
        if len(frame):
            self.write(frame)
            self.last = frame


def _write_sidecar(frame: pd.DataFrame, path: Path, block_rows: int = 4096) -> None:
    """:func:`write_csv_atomic` (``%.17g``) of a per-epoch frame, the same bytes, with
    the memory of a block of rows: a frame of numbers and one text column (the
    ``type`` of the innovations) is rendered by the compiled renderer with the text
    replaced by its code, then each line's code by the quoted text. Python's row-wise
    formatting of a mixed frame holds every cell as a Python object and the text of
    65 536 rows (about 50 MB for the innovations of a day at 1 Hz); any other frame
    goes to :func:`write_csv_atomic`."""
    from ..io._csv import _csv_quote, atomic_binary
    from ..io._csv_fast import render_columns
    names = [str(c) for c in frame.columns]
    kinds = [frame.iloc[:, j].dtype.kind for j in range(frame.shape[1])]
    text = [j for j, k in enumerate(kinds) if k not in "fiub"]
    if len(frame) == 0 or len(text) != 1:
        write_csv_atomic(frame, path, "%.17g")
        return
    j = text[0]
    values = frame.iloc[:, j]
    if values.isna().any() or not all(isinstance(v, str) for v in set(values)):
        write_csv_atomic(frame, path, "%.17g")
        return
    cat = pd.Categorical(values.to_numpy(dtype=object))
    labels = [_csv_quote(str(v)).encode("utf-8") for v in cat.categories]
    columns = [np.asarray(frame.iloc[:, c].to_numpy()) if c != j
               else cat.codes.astype(np.int64) for c in range(frame.shape[1])]
    del cat
    with atomic_binary(path) as fh:
        fh.write((",".join(_csv_quote(n) for n in names) + "\n").encode("utf-8"))
        for piece in render_columns(columns, chunk_rows=block_rows):
            out = []
            for line in bytes(piece).split(b"\n")[:-1]:
                fields = line.split(b",", j + 1)
                fields[j] = labels[int(fields[j])]
                out.append(b",".join(fields))
            out.append(b"")
            fh.write(b"\n".join(out))


def _run_navigate_aided_stream(imu_path, init, gnss_path, out, navigator, integration,
                               overrides, imu_axes, truth, source, odometer_path,
                               calibration, time_offset, imu_options, baro_path, report,
                               gnss_format, gnss_date, progress, chunk) -> dict[str, Any]:
    """The streamed :func:`run_navigate_aided` (see there)."""
    from ..estimation.integration import (IntegrationHealthWarning, integrate_stream,
                                          state_names, take_epochs)
    from ..io.imu_stream import open_imu_stream
    from ..io.save_stream import SolutionStream
    for key in navigator:
        if key != "coning_samples":
            raise ConfigError("with --gnss only [navigator] coning_samples is used; remove "
                              f"'{key}'", file=source, key=f"navigator.{key}")
    given = parse_init_partial(init if init is not None else "auto")
    stream = open_imu_stream(imu_path, imu_options or ImuOptions(axes=imu_axes), calibration)
    first = stream.prefix()
    t_end = stream.t_last()
    t, dth, dv = next(_increments_of([first], stream.kind))
    gnss, ginfo = prepare_gnss(gnss_path, float(t[0]), t_end, integration,
                               time_origin=stream.time_origin, gps_week=stream.gps_week,
                               fmt=gnss_format, date=gnss_date)
    gnss, cfg, pva, k0, start_info = _aided_start(
        t, dth, dv, gnss, ginfo, given, integration, overrides, navigator, source,
        time_offset, gnss_path, t_end)
    sensor_info, offset_info, init_info = start_info
    t_start = float(t[k0])
    dt_imu = float(np.median(np.diff(t[k0:])))
    odometer, n_odo, baro, n_baro = _read_aids(odometer_path, baro_path, t_start, t_end)
    n_est = _samples_estimate(first.t, t_end)
    del t, dth, dv, first        # served by stream.chunks, not kept for the run
    # the run keeps the fixes as its own arrays (GnssAid): the frame (~60 bytes a fix)
    # is dropped once the run is built, unless the report plots it
    gnss_for_run = [gnss]
    if report is None:
        del gnss
    truth_frame = load_trajectory(truth) if truth is not None else None
    metrics = _TruthMetrics(truth_frame, truth) if truth is not None else None
    attrs = dict(time_origin=stream.time_origin, gps_week=stream.gps_week)
    writer = SolutionStream(out, attrs, name=Path(out).stem)
    keep_every = max(1, -(-n_est // REPORT_ROWS)) if report is not None else 0
    kept: list[pd.DataFrame] = []

    def emit(frame: pd.DataFrame) -> None:
        values = frame.to_numpy()
        ok = np.isfinite(values).all(axis=1)
        if not ok.all():
            bad = frame.index[int(np.argmin(ok))]
            raise AlgorithmError(f"integration diverged (non-finite state) at t = {bad:.6f} s")
        before = writer.rows
        writer.write(frame)
        if metrics is not None:
            metrics.add(frame)
        if keep_every:
            kept.append(frame.iloc[(-before) % keep_every::keep_every])

    merge = _EpochMerge(trajectory_with_initial(pva, t_start, np.empty((0, 14))), emit)
    pieces = _skip(_increments_of(stream.chunks(chunk), stream.kind), k0)
    side = sidecar_paths(out)
    written: list[Path] = []
    spool = None
    try:
        # the σ, sensor errors, innovations and rejected rows go to their files as they
        # come; kept whole only for what needs the series (the report, an output format
        # written in memory, which also takes the σ)
        spool = _SidecarSpool(side, state_names(cfg.error_model()),
                              keep=report is not None or writer.mode == "memory")

        trim = _heap_trimmer()

        def on_chunk(run, final: bool) -> None:
            frames = take_epochs(run)
            merge.step(frames.pop("epochs"), final)
            spool.take(frames)
            del frames
            if trim is not None:
                trim(0)

        with warnings.catch_warnings():
            warnings.simplefilter("ignore", IntegrationHealthWarning)
            res = integrate_stream(pieces, gnss_for_run.pop(), pva, cfg, dt_imu=dt_imu,
                                   t_end=t_end,
                                   sink=merge.rows, baro=baro, odometer=odometer,
                                   progress=progress, n_total=n_est - k0,
                                   on_chunk=on_chunk)
        metrics_out = metrics.result() if metrics is not None else None
        events = res.events.assign(states=[";".join(map(str, v)) for v in res.events["states"]],
                                   info=[json.dumps(v) for v in res.events["info"]])
        written.extend(spool.close())
        _write_sidecar(events, side["events"])
        written.append(side["events"])
        kept_sigma = spool.frame("sigma", res.sigma)
        if report is not None:
            from ..report.navigation_report import navigation_report
            traj_r = pd.concat(kept)
            traj_r.attrs.update(attrs)
            written.append(navigation_report(
                report, trajectory=traj_r, sigma=kept_sigma,
                innovations=spool.frame("innovations", res.innovations),
                sensor_errors=spool.frame("sensor_errors", res.sensor_errors),
                events=res.events, health=res.health, gnss=gnss,
                truth=truth_frame, title=f"strapdown navigate: {Path(imu_path).name}"))
        writer.close(sigma=kept_sigma)
    except BaseException:
        writer.abort()
        if spool is not None:
            spool.abort()
        for p in written:
            p.unlink(missing_ok=True)
        raise
    counts = {typ: dict(zip(("accepted", "rejected"), spool.counts[typ]))
              for typ in sorted(spool.counts)}
    last = merge.last.iloc[-1]
    summary = _aided_summary(imu_path, stream.kind, gnss_path, ginfo, calibration, report,
                             (odometer_path, odometer, n_odo), (baro_path, baro, n_baro),
                             out, side, cfg, res, (init_info, offset_info, sensor_info))
    summary.update({
        "samples": int(res.timing["imu_samples"]),
        "zupt_standstills": 0, "zupt_epochs": 0,
        "output": "closed-loop", "rows": writer.rows,
        "t0": t_start, "t1": float(merge.last.index[-1]), "smooth": False,
        "measurements": {"accepted": int(sum(c[0] for c in spool.counts.values())),
                         "rejected": int(spool.streams["rejected"].rows), "by_type": counts},
        "final": {c: float(last[c]) for c in PVA_COLUMNS},
        "final_sigma": {str(c): float(v) for c, v in spool.last_sigma.items()}
        if spool.last_sigma is not None else {}})
    if metrics_out is not None:
        summary["metrics"] = metrics_out
    return summary


def _heap_trimmer():
    """glibc's ``malloc_trim`` (None where there is none): called after each chunk of a
    streamed run, it returns to the system the freed pages that the chunks' arrays of
    varying size leave inside the heap (glibc's dynamic mmap threshold keeps arrays of
    up to 32 MB there once such an array was freed); about 10 MB of the peak of an
    aided run, for less than 1 % of its time."""
    import ctypes
    try:
        fn = ctypes.CDLL(None).malloc_trim
    except (OSError, AttributeError):
        return None
    fn.argtypes, fn.restype = [ctypes.c_size_t], ctypes.c_int
    return fn


class _SidecarSpool:
    """The per-epoch sidecars of a streamed aided run, written as the run goes.

    ``<stem>_sigma.csv``, ``_sensor_errors.csv`` (``t`` and the columns of
    :attr:`IntegrationResult.sigma` / ``sensor_errors``), ``_innovations.csv`` and
    ``_rejected.csv``: one :class:`strapdown.io.save_stream.TableStream` each (temporary
    files until :meth:`close`; :meth:`abort` removes them), the bytes that
    :func:`_write_sidecar` writes for the whole frames. :meth:`take` writes the frames
    of :func:`strapdown.estimation.integration.take_epochs` and keeps only the last σ
    row and the accepted/rejected counts per measurement type -- unless ``keep``
    (the report, or an output format written in memory), which keeps the frames too
    (memory then grows with the record: about 0.6 kB an epoch).
    """

    def __init__(self, side: Mapping[str, Path], names: list[str], keep: bool) -> None:
        from ..estimation.integration import INNOVATION_COLUMNS, REJECTED_COLUMNS
        from ..io.save_stream import TableStream
        cols = {"sigma": ["t", *names], "sensor_errors": ["t", *names[9:]],
                "innovations": list(INNOVATION_COLUMNS), "rejected": list(REJECTED_COLUMNS)}
        self.streams: dict[str, Any] = {}
        try:
            for key, names_ in cols.items():
                self.streams[key] = TableStream(side[key], names_)
        except BaseException:
            self.abort()
            raise
        self.kept: dict[str, list[pd.DataFrame]] | None = {k: [] for k in cols} if keep \
            else None
        self.last_sigma: pd.Series | None = None
        self.counts: dict[str, list[int]] = {}

    def take(self, frames: Mapping[str, pd.DataFrame]) -> None:
        """Write the rows of ``frames`` (``sigma``, ``sensor_errors`` indexed by ``t``;
        ``innovations``, ``rejected``)."""
        sig = frames["sigma"]
        if len(sig):
            self.last_sigma = sig.iloc[-1].copy()
        for key in ("sigma", "sensor_errors"):
            self.streams[key].write(frames[key].reset_index())
        for key in ("innovations", "rejected"):
            self.streams[key].write(frames[key])
        inn = frames["innovations"]
        if len(inn):
            types = inn["type"].to_numpy(dtype=object)
            acc = inn["accepted"].to_numpy(bool)
            for typ in set(types.tolist()):
                sel = types == typ
                c = self.counts.setdefault(typ, [0, 0])
                c[0] += int(acc[sel].sum())
                c[1] += int((~acc[sel]).sum())
        if self.kept is not None:
            for key, parts in self.kept.items():
                if len(frames[key]):
                    parts.append(frames[key])

    def frame(self, key: str, rest: pd.DataFrame) -> pd.DataFrame:
        """The whole frame ``key`` of a ``keep`` spool (``rest``: the rows not taken,
        the result's frame); ``rest`` otherwise."""
        parts = ([] if self.kept is None else self.kept[key]) + ([rest] if len(rest) else [])
        return pd.concat(parts) if len(parts) > 1 else (parts[0] if parts else rest)

    def close(self) -> list[Path]:
        """Rename the files over their names; returns them."""
        done = []
        try:
            for s in self.streams.values():
                done.append(s.close())
        except BaseException:
            for p in done:
                p.unlink(missing_ok=True)
            raise
        return done

    def abort(self) -> None:
        """Remove the temporary files (those already closed are the caller's)."""
        for s in self.streams.values():
            s.abort()


def _run_navigate_aided_memory(imu_path: str | Path, init: str | None, gnss_path: str | Path,
                               out: str | Path, navigator: Mapping[str, Any],
                               integration: Mapping[str, Any], overrides: Mapping[str, Any],
                               imu_axes: str = "FRD", truth: str | Path | None = None,
                               source: str | None = None, odometer_path: str | Path | None = None,
                               calibration: str | Path | None = None,
                               time_offset: str | float | None = None,
                               imu_options: ImuOptions | None = None,
                               baro_path: str | Path | None = None,
                               report: str | Path | None = None,
                               gnss_format: str | None = None, gnss_date: str | None = None,
                               progress=None) -> dict[str, Any]:
    """:func:`run_navigate_aided` with the whole IMU record in memory (smoothing, open
    loop, ZUPT detection).

    ``init``: the ``--init`` text; None, ``auto`` or a partial line (empty
    fields: :func:`~strapdown.io.trajectory_csv.parse_init_partial`) start by
    :func:`strapdown.alignment.auto.auto_initialize` (position/velocity from the
    first fixes, static or in-motion alignment; the navigation starts at its
    ``t_start``). ``time_offset``: ``"auto"`` (estimated by
    :func:`strapdown.estimation.time_offset.estimate_time_offset` and applied
    when usable) or seconds; the GNSS time tags minus the offset are used.

    Output ``out`` (trajectory CSV, ``%.17g``): closed loop, the initial row and
    the navigator solution at every ``output_every``-th attitude update, with
    the rows at the GNSS epochs replaced by the corrected (post-update)
    solution; open loop, the corrected solution at the GNSS epochs only (the
    free-running INS is not an estimate); with smoothing, the RTS-smoothed
    solution at every row of the forward solution
    (:func:`strapdown.estimation.smoothed_output.smoothed_at_rows`: the RTS
    epochs, with the smoothed correction interpolated between them). The format
    of ``out`` follows its extension (:func:`strapdown.io.save.write_solution`:
    CSV, Parquet, KML, GPX, GeoJSON, RTKLIB ``.pos``, KF-GINS ``.nav``). Next
    to it ``<stem>_sigma.csv`` (posterior σ per state at each epoch, SI;
    smoothed σ with smoothing), ``<stem>_innovations.csv``,
    ``<stem>_rejected.csv`` (gated measurements), ``<stem>_events.csv`` and
    ``<stem>_sensor_errors.csv`` (estimated biases and scale factors per epoch,
    SI). All files are written atomically, sidecars first; on an error none is
    left. ``report``: a folder for the HTML report
    (:func:`strapdown.report.navigation_report.navigation_report`).

    ``gnss_date``: the UTC date of an NMEA log without dates. ``progress``:
    ``progress(done, total)`` over the IMU samples of the filter run
    (:meth:`strapdown.progress.JobProgress.update`). ``gnss_format``: overrides the detection of the GNSS file's format
    (:data:`strapdown.io.load.GNSS_FORMATS`). ``imu_options``: declarations for the
    IMU file (:class:`ImuOptions`: format options, units, mounting). ``baro_path``:
    barometric heights (:func:`strapdown.io.baro_csv.read_baro`; ``sigma_alt`` default
    :data:`BARO_SIGMA`).

    ``odometer_path``: odometer CSV (:func:`strapdown.io.read_odometer`).
    ``[integration] zupt = "detect"``: zero-velocity updates at the standstills
    found by :func:`strapdown.estimation.zupt.detect_standstill` (noise σ from
    the table's ARW/VRW times ``zupt_noise_scale``), ``zupt_rate`` epochs per
    second, half a window trimmed from each end.
    """
    from ..estimation.integration import IntegrationHealthWarning, integrate
    for key in navigator:
        if key != "coning_samples":
            raise ConfigError("with --gnss only [navigator] coning_samples is used; remove "
                              f"'{key}'", file=source, key=f"navigator.{key}")
    given = parse_init_partial(init if init is not None else "auto")
    imu = read_imu_calibrated(imu_path, imu_axes, calibration, imu_options)
    t, dth, dv = imu_increments(imu)
    gnss, ginfo = prepare_gnss(gnss_path, float(t[0]), float(t[-1]), integration,
                               time_origin=imu.time_origin, gps_week=imu.gps_week,
                               fmt=gnss_format, date=gnss_date)
    gnss, cfg, pva, k0, start_info = _aided_start(
        t, dth, dv, gnss, ginfo, given, integration, overrides, navigator, source,
        time_offset, gnss_path, float(t[-1]))
    sensor_info, offset_info, init_info = start_info
    t, dth, dv = t[k0:], dth[k0:], dv[k0:]
    odometer, n_odo, baro, n_baro = _read_aids(odometer_path, baro_path, float(t[0]),
                                               float(t[-1]))
    zupt, n_still = None, 0
    if integration["zupt"] == "detect":
        from ..estimation.zupt import detect_standstill, standstill_epochs
        root_f = math.sqrt(1.0 / float(np.median(np.diff(t))))
        k = integration["zupt_noise_scale"] * root_f
        # never a standstill while the GNSS says the vehicle moves
        still = detect_standstill(t, dth, dv, window=integration["zupt_window"],
                                  sigma_gyro=k * cfg.arw, sigma_accel=k * cfg.vrw, gnss=gnss)
        n_still = len(still)
        zupt = standstill_epochs(still, integration["zupt_rate"],
                                 margin=0.5 * integration["zupt_window"])
        zupt = zupt[(zupt.index > t[0]) & (zupt.index <= t[-1])]
    with warnings.catch_warnings():
        # the verdict is in the summary ("health"); the command line reports it once
        warnings.simplefilter("ignore", IntegrationHealthWarning)
        res = integrate((t, dth, dv), gnss, pva, cfg, baro=baro, odometer=odometer,
                        zupt=zupt, progress=progress)
    if getattr(cfg, "smooth", False):
        smoothed = getattr(res, "smoothed", None)
        if not isinstance(smoothed, pd.DataFrame) or smoothed.empty:
            raise AlgorithmError("smoothing was requested but the integration returned no "
                                 "smoothed trajectory (IntegrationResult.smoothed)")
        if cfg.feedback == "closed":
            from ..estimation.smoothed_output import smoothed_at_rows
            forward = prepend_initial(pva, t[0], res.trajectory)
            traj = smoothed_at_rows(forward, res.epochs, smoothed)[TRAJECTORY_COLUMNS]
            kind = "smoothed"
        else:
            traj = smoothed[TRAJECTORY_COLUMNS]
            kind = "smoothed epochs"
        sig_cols = [c for c in smoothed.columns if str(c).startswith("sigma_")]
        sigma_frame = smoothed[sig_cols].rename(columns=lambda c: str(c)[len("sigma_"):])
    elif cfg.feedback == "closed":
        traj = _merge_epochs(prepend_initial(pva, t[0], res.trajectory), res.epochs)
        kind = "closed-loop"
    else:
        traj = res.epochs
        kind = "open-loop epochs"
    values = traj[TRAJECTORY_COLUMNS].to_numpy()
    if not np.all(np.isfinite(values)):
        bad = traj.index[~np.isfinite(values).all(axis=1)][0]
        raise AlgorithmError(f"integration diverged (non-finite state) at t = {bad:.6f} s")
    truth_frame = load_trajectory(truth) if truth is not None else None
    metrics = truth_metrics(traj, truth_frame) if truth is not None else None

    side = sidecar_paths(out)
    sigma_t = sigma_frame if kind.startswith("smoothed") else res.sigma
    sigma = sigma_t.reset_index()
    events = res.events.assign(states=[";".join(map(str, v)) for v in res.events["states"]],
                               info=[json.dumps(v) for v in res.events["info"]])
    sensor = (smoothed if kind.startswith("smoothed") else res.sensor_errors)
    sensor = sensor[[c for c in res.sensor_errors.columns if c in sensor.columns]]
    traj.attrs.update(time_origin=imu.time_origin, gps_week=imu.gps_week)
    written: list[Path] = []
    try:
        for key, frame in (("sigma", sigma), ("innovations", res.innovations),
                           ("rejected", res.rejected), ("events", events),
                           ("sensor_errors", sensor.reset_index())):
            write_csv_atomic(frame, side[key], "%.17g")
            written.append(side[key])
        write_solution(traj, out, sigma=sigma_t, name=Path(out).stem)
        written.append(Path(out))
        if report is not None:
            from ..report.navigation_report import navigation_report
            written.append(navigation_report(
                report, trajectory=traj, sigma=sigma_t, innovations=res.innovations,
                sensor_errors=sensor, events=res.events, health=res.health, gnss=gnss,
                truth=truth_frame, title=f"strapdown navigate: {Path(imu_path).name}"))
    except BaseException:
        for p in written:
            p.unlink(missing_ok=True)
        raise
    inn = res.innovations
    counts = {}
    for typ in sorted(set(inn["type"])) if len(inn) else []:
        sel = inn["type"] == typ
        counts[typ] = {"accepted": int(inn["accepted"][sel].sum()),
                       "rejected": int((~inn["accepted"][sel].astype(bool)).sum())}
    last = traj.iloc[-1]
    summary = _aided_summary(imu_path, imu.kind, gnss_path, ginfo, calibration, report,
                             (odometer_path, odometer, n_odo), (baro_path, baro, n_baro),
                             out, side, cfg, res, (init_info, offset_info, sensor_info))
    summary.update({
        "samples": len(t),
        "zupt_standstills": n_still, "zupt_epochs": 0 if zupt is None else len(zupt),
        "output": kind, "rows": len(traj),
        "t0": float(traj.index[0]), "t1": float(traj.index[-1]),
        "smooth": bool(getattr(cfg, "smooth", False)),
        "measurements": {"accepted": int(inn["accepted"].sum()) if len(inn) else 0,
                         "rejected": int(len(res.rejected)), "by_type": counts},
        "final": {c: float(last[c]) for c in PVA_COLUMNS},
        "final_sigma": {str(c): float(sigma[c].iloc[-1]) for c in sigma.columns if c != "t"}
        if len(sigma) else {}})
    if metrics is not None:
        summary["metrics"] = metrics
    return summary
