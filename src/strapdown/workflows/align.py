"""``strapdown align``: initial alignment of a stationary IMU record.

Reads an IMU file (any format of :func:`strapdown.io.load.load_imu`, or a PSINS
``.imu`` text log, :func:`strapdown.io.lasergyro.read_psins_imu`), runs the
analytic alignment (thesis eq. 2.32-2.37, :mod:`strapdown.alignment.analytic`),
the Kalman-filter fine alignment or its two-position variant
(:mod:`strapdown.alignment.fine`) and returns a JSON-friendly summary with the
``--init`` line for ``strapdown navigate``; optionally a convergence plot.
:func:`run_transfer_align` runs the transfer alignment of a MEMS IMU from a base
INS trajectory (:mod:`strapdown.alignment.transfer`).

Sensor class: ``imu_grade`` (a preset of :mod:`strapdown.imu.presets`, through
:func:`strapdown.alignment.transfer_config.mems_grade`) and/or explicit values (ARW,
VRW, 1σ gyro and accelerometer bias) set the noise and bias σ of the filters,
the stationarity thresholds (:func:`strapdown.alignment.analytic.stationarity_limits`)
and whether the gyros can gyrocompass (otherwise the analytic alignment
levels only and reports the heading as unknown, with the reason).

Exit status of ``strapdown align`` (documented here for the command line): 0
success; 2 bad input or option (one line naming it); 3 a transfer alignment
that ended degraded (most updates rejected or inconsistent innovations; the
result is still printed, the reasons go to stderr) unless ``--allow-degraded``.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from ..alignment.analytic import AlignmentResult, analytic_alignment
from ..alignment.fine import fine_alignment
from ..errors import InputError, OptionError

__all__ = ["METHODS", "load_align_imu", "run_align", "run_transfer_align", "plot_alignment",
           "running_heading"]

METHODS = ("analytic", "fine", "two-position")
# alignment keyword -> command-line option, so that an error names what to change
_OPTIONS = {"lat": "--lat", "duration": "--duration", "t_start": "--start",
            "method": "--method", "heading_accuracy": "--heading-accuracy",
            "update_rate": "--update-rate", "level_only": "--level-only",
            "arw": "--arw", "vrw": "--vrw", "arw/vrw": "--arw/--vrw",
            "gyro_bias_sigma": "--gyro-bias-sigma", "accel_bias_sigma": "--accel-bias-sigma",
            "max_rate_scatter": "--max-rate-scatter", "max_force_scatter": "--max-force-scatter"}
#: Units of the quantity options: (SI target, unit of a bare number).
QUANTITY_OPTIONS = {"--arw": ("rad/s**0.5", "deg/sqrt(h)"), "--vrw": ("m/s**1.5", "m/s/sqrt(h)"),
                    "--gyro-bias-sigma": ("rad/s", "deg/h"), "--accel-bias-sigma": ("m/s**2", "mg"),
                    "--max-rate-scatter": ("rad/s", "deg/s"),
                    "--max-force-scatter": ("m/s**2", "m/s**2"),
                    "--reference-sigma-pos": ("m", "m"), "--reference-sigma-vel": ("m/s", "m/s"),
                    "--reference-sigma-att": ("rad", "deg")}


def parse_option_quantity(option: str, value: Any) -> float | None:
    """A quantity option (``"0.5 deg/sqrt(h)"`` or a bare number in the documented unit of
    :data:`QUANTITY_OPTIONS`) in SI; ``None`` stays ``None``. Errors name the option."""
    from ..config import ConfigError
    from ..config.units import parse_quantity
    if value is None:
        return None
    target, bare = QUANTITY_OPTIONS[option]
    try:
        v = parse_quantity(value, target, key=option, bare_unit=bare)
    except ConfigError as exc:
        raise ValueError(f"{option}: {exc.message}") from None
    if not (math.isfinite(v) and v > 0):
        raise ValueError(f"{option}: expected a positive value, got {value!r}")
    return v


def sensor_class(imu_grade: str | None = None, arw: float | None = None,
                 vrw: float | None = None, gyro_bias_sigma: float | None = None,
                 accel_bias_sigma: float | None = None) -> dict[str, float]:
    """Sensor class in SI (``arw, vrw, sigma_gyro_bias, sigma_accel_bias`` and, from a
    preset, the bias random walks): the preset's values overridden by the explicit ones;
    only the known keys are present."""
    from ..alignment.transfer_config import mems_grade
    from ..config import ConfigError
    out: dict[str, float] = {}
    if imu_grade is not None:
        try:
            out.update(mems_grade(imu_grade))
        except ConfigError as exc:
            raise ValueError(f"--imu-grade: {exc.message}") from None
    for k, v in (("arw", arw), ("vrw", vrw), ("sigma_gyro_bias", gyro_bias_sigma),
                 ("sigma_accel_bias", accel_bias_sigma)):
        if v is not None:
            out[k] = float(v)
    return out


def _is_psins(path: Path) -> bool:
    if path.suffix.lower() == ".imu":
        return True
    try:
        with open(path, encoding="utf-8", errors="replace") as fh:
            for line in fh:
                if line.strip():
                    return line.lstrip().startswith("%")
    except OSError:
        return False
    return False


def load_align_imu(path: str | Path, imu_axes: str | None = None):
    """IMU data (FRD) and site hints from a CSV or a PSINS log.

    Returns ``(ImuData, header or None)``; PSINS logs default to their
    documented ``RFU`` mounting, CSV files to ``FRD``.
    """
    from ..io.lasergyro import read_psins_imu
    from ..io.load import ImuOptions, load_imu

    p = Path(path)
    if not p.is_file():
        raise InputError("file not found", file=str(p))
    if _is_psins(p):
        from ..io.plausibility import check_imu
        imu, header = read_psins_imu(p, imu_axes or "RFU")
        check_imu(imu, str(p))           # the unit and kind rules of load_imu
        return imu, header
    return load_imu(p, ImuOptions(axes=imu_axes)), None


def running_heading(t: np.ndarray, dtheta: np.ndarray, dv: np.ndarray, lat: float,
                    t_start: float | None = None, step: float = 1.0
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Roll, pitch, heading [deg] of the analytic alignment over growing intervals.

    Vectorized over the interval ends (every ``step`` s) with cumulative sums
    of the increments; ``lat`` in degrees. Returns ``(T, roll, pitch, heading)``.
    """
    from .. import earth

    k0 = 0 if t_start is None else int(np.searchsorted(t, t_start - 1e-9))
    cg = np.cumsum(dtheta[k0 + 1:], axis=0)
    ca = np.cumsum(dv[k0 + 1:], axis=0)
    dt = float(np.median(np.diff(t)))
    m = max(1, int(round(step / dt)))
    idx = np.arange(m - 1, cg.shape[0], m)
    T = t[k0 + 1 + idx] - t[k0]
    w = cg[idx] / T[:, None]
    f = ca[idx] / T[:, None]
    la = math.radians(lat)
    wn, wd = earth.RATE * math.cos(la), -earth.RATE * math.sin(la)
    c3 = -f / np.linalg.norm(f, axis=1, keepdims=True)
    c1 = (w - wd * c3) / wn
    c1 -= np.sum(c1 * c3, axis=1, keepdims=True) * c3
    c1 /= np.linalg.norm(c1, axis=1, keepdims=True)
    c2 = np.cross(c3, c1)
    roll = np.degrees(np.arctan2(c3[:, 1], c3[:, 2]))
    pitch = np.degrees(-np.arcsin(np.clip(c3[:, 0], -1, 1)))
    heading = np.degrees(np.arctan2(c2[:, 0], c1[:, 0])) % 360.0
    return T, roll, pitch, heading


def plot_alignment(result: AlignmentResult, path: str | Path, data=None) -> None:
    """Convergence plot: filter σ over time (fine), or the running analytic heading."""
    import matplotlib
    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    if "sigma" in result.extra:
        sig = result.extra["sigma"]
        est = result.extra["estimates"]
        x = sig.index.to_numpy() - result.t0
        axes[0].plot(x, est["heading"].to_numpy(), label="heading estimate")
        axes[0].set_ylabel("heading [deg]")
        for c in ("roll", "pitch", "heading"):
            axes[1].semilogy(x, np.degrees(sig[c].to_numpy()), label=f"σ {c}")
        axes[1].set_ylabel("σ [deg]")
        title = f"{result.method} alignment: Kalman-filter convergence"
    else:
        t, dth, dv, lat = data
        T, r, p, h = running_heading(t, dth, dv, lat, result.t0)
        keep = T <= result.duration + 1e-9
        axes[0].plot(T[keep], h[keep], label="heading (interval 0..T)")
        axes[0].set_ylabel("heading [deg]")
        scale = math.sqrt(result.duration)
        axes[1].loglog(T[keep], math.degrees(result.sigma[2]) * scale / np.sqrt(T[keep]),
                       label="predicted σ heading")
        axes[1].set_ylabel("σ [deg]")
        title = "analytic alignment over a growing interval"
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    axes[1].set_xlabel("time from start [s]")
    fig.suptitle(title)
    fig.tight_layout()
    from ..io.atomic import save_figure
    try:
        save_figure(fig, path, dpi=110)     # atomic; a bad path names --plot
    finally:
        plt.close(fig)


def check_window(t: np.ndarray, t_start: float | None, duration: float | None,
                 imu_path: str | Path | None = None, min_samples: int = 3, *,
                 past_end: bool = False) -> slice:
    """Rows of the IMU interval ``[t_start, t_start + duration]`` [s]; each error names the
    option at fault.

    The interval covers the increments ``(t[k-1], t[k]]`` with ``t_start <= t[k] <=
    t_start + duration`` (the rows the alignment averages); a missing ``t_start`` is the
    first sample, a missing ``duration`` runs to the last one. ``--start`` is at fault
    when it lies outside the data, or when without ``--duration`` it leaves fewer than
    ``min_samples`` samples before the end; ``--duration`` when it is not a positive
    number, runs past the end of the data (unless ``past_end``: then the interval ends
    with the data), or holds fewer than ``min_samples`` samples.

    Raises
    ------
    OptionError
        ``option '--start': 100 s is outside the data [0, 10] s of imu.csv (after its
        end); expected a start in [0, 10) s``.
    """
    of = "" if imu_path is None else f" of {imu_path}"
    a, b = float(t[0]), float(t[-1])
    span = f"[{a:.6g}, {b:.6g}] s"
    if duration is not None and not (math.isfinite(duration) and duration > 0):
        raise OptionError(f"expected a positive number of seconds, got {float(duration)!r}",
                          "--duration")
    if t_start is not None:
        if not math.isfinite(t_start):
            raise OptionError(f"expected a finite time [s], got {float(t_start)!r}", "--start")
        if t_start < a - 1e-9 or t_start >= b:
            where = "before its start" if t_start < a else "after its end"
            raise OptionError(f"{float(t_start):.6g} s is outside the data {span}{of} ({where}); "
                              f"expected a start in [{a:.6g}, {b:.6g}) s", "--start")
    t0 = a if t_start is None else float(t_start)
    t1 = b if duration is None else t0 + float(duration)
    if t1 > b + 1e-6 * (b - a) + 1e-9 and not past_end:
        raise OptionError(f"the interval [{t0:.6g}, {t1:.6g}] s is outside the data {span}{of} "
                          f"(it ends after the data); expected at most {b - t0:.6g} s from "
                          f"{t0:.6g} s", "--duration")
    k0 = int(np.searchsorted(t, t0 - 1e-9, side="left"))
    k1 = int(np.searchsorted(t, t1 + 1e-9, side="right"))
    if k1 - k0 < min_samples:
        option, fix = (("--duration", "a longer --duration") if duration is not None
                       else ("--start", "an earlier --start"))
        raise OptionError(f"the interval [{t0:.6g}, {t1:.6g}] s holds {k1 - k0} IMU "
                          f"sample{'s' if k1 - k0 != 1 else ''}{of}; expected at least "
                          f"{min_samples} ({fix})", option)
    return slice(k0, k1)


def _translate(exc: InputError, imu_path) -> Exception:
    """An alignment InputError as a one-line error naming the command-line option."""
    opt = _OPTIONS.get(exc.column or "")
    msg = exc.message
    if exc.file is None and exc.column == "imu" and "not stationary" in msg:
        msg = msg.replace("use a quiet interval or a moving-base alignment",
                          "choose a quiet interval with --start/--duration")
        if "mean angular rate" in msg:
            msg += ("; for a MEMS give its class (--imu-grade or --gyro-bias-sigma) or level "
                    "only (--level-only)")
        return InputError(msg, file=str(imu_path))
    if exc.file is None and opt is not None:
        return ValueError(f"{opt}: {msg}")
    if exc.file is None:
        return InputError(msg, file=str(imu_path))
    return exc


def run_align(imu_path: str | Path, lat: float | None, lon: float | None = 0.0,
              alt: float | None = 0.0,
              method: str = "analytic", duration: float | None = None,
              t_start: float | None = None, imu_axes: str | None = None,
              heading_accuracy_deg: float | None = None, update_rate: float = 1.0,
              plot: str | Path | None = None, gyro_bias_sigma_deg_h: float | None = None,
              accel_bias_sigma_mg: float | None = None, *, level_only: bool = False,
              imu_grade: str | None = None, arw: float | None = None, vrw: float | None = None,
              gyro_bias_sigma: float | None = None, accel_bias_sigma: float | None = None,
              max_rate_scatter: float | None = None, max_force_scatter: float | None = None
              ) -> dict[str, Any]:
    """Align a stationary IMU record; summary dict (degrees), see the module notes.

    ``arw`` [rad/√s], ``vrw`` [m/s/√s], ``gyro_bias_sigma`` [rad/s],
    ``accel_bias_sigma`` [m/s²] (or the older ``gyro_bias_sigma_deg_h``,
    ``accel_bias_sigma_mg``) and ``imu_grade`` give the sensor class;
    ``max_rate_scatter`` [rad/s] and ``max_force_scatter`` [m/s²] the per-sample
    vibration limits (default from the class). ``level_only`` (analytic only):
    roll and pitch only. The analytic method also falls back to levelling by
    itself when the gyros cannot gyrocompass (``heading_known`` False, reason in
    ``heading_unknown_reason``, ``init`` None and ``init_level`` without heading).
    ``lat``/``lon``/``alt`` None: the site of the file header (PSINS logs give it),
    else an error naming ``--lat``.

    Raises
    ------
    InputError / ValueError
        One line naming the file (file contents) or the option (bad values).
    """
    from ..alignment.stationarity import stationarity_limits
    from ..io.atomic import check_output_not_input
    check_output_not_input(plot, [imu_path], "--plot")
    if method not in METHODS:
        raise ValueError(f"--method: expected one of {', '.join(METHODS)}, got {method!r}")
    for name, v in (("--lat", lat), ("--lon", lon), ("--alt", alt)):
        if v is not None and not math.isfinite(v):
            raise ValueError(f"{name}: not a finite number: {v!r}")
    for name, v in (("--gyro-bias-sigma", gyro_bias_sigma_deg_h),
                    ("--accel-bias-sigma", accel_bias_sigma_mg)):
        if v is not None and not (math.isfinite(v) and v > 0):
            raise ValueError(f"{name}: expected a positive number, got {v!r}")
    if level_only and method != "analytic":
        raise ValueError(f"--level-only applies to --method analytic, not {method}")
    if gyro_bias_sigma is None and gyro_bias_sigma_deg_h is not None:
        gyro_bias_sigma = math.radians(gyro_bias_sigma_deg_h) / 3600
    if accel_bias_sigma is None and accel_bias_sigma_mg is not None:
        accel_bias_sigma = accel_bias_sigma_mg * 1e-3 * 9.80665
    cls = sensor_class(imu_grade, arw, vrw, gyro_bias_sigma, accel_bias_sigma)
    imu, header = load_align_imu(imu_path, imu_axes)
    site = "given"
    if lat is None:
        if header is None or header.lat is None:
            raise ValueError("--lat is required for stationary alignment (the file gives no "
                             "site)")
        lat, site = float(header.lat), "file header"
        lon = float(header.lon or 0.0) if lon is None else lon
        alt = float(header.alt or 0.0) if alt is None else alt
    lon = 0.0 if lon is None else lon
    alt = 0.0 if alt is None else alt
    t, dth, dv = _increments(imu)
    check_window(t, t_start, duration, imu_path)
    acc = None if heading_accuracy_deg is None else math.radians(heading_accuracy_deg)
    rate = 1.0 / float(np.median(np.diff(t)))
    lim = stationarity_limits(cls.get("arw"), cls.get("vrw"), cls.get("sigma_gyro_bias"),
                              cls.get("sigma_accel_bias"), rate,
                              max_rate_scatter=max_rate_scatter,
                              max_force_scatter=max_force_scatter)
    try:
        if method == "analytic":
            res = analytic_alignment(t=t, dtheta=dth, dv=dv, lat=lat, alt=alt, t_start=t_start,
                                     duration=duration, heading_accuracy=acc,
                                     arw=cls.get("arw"), vrw=cls.get("vrw"),
                                     gyro_bias=cls.get("sigma_gyro_bias"),
                                     accel_bias=cls.get("sigma_accel_bias"),
                                     stationarity={"max_rate_scatter": lim.max_rate_scatter,
                                                   "max_force_scatter": lim.max_force_scatter,
                                                   "scatter_from_noise": False},
                                     level_only=True if level_only else "auto")
        else:
            res = fine_alignment(t=t, dtheta=dth, dv=dv, lat=lat, lon=lon, alt=alt,
                                 t_start=t_start, duration=duration, heading_accuracy=acc,
                                 update_rate=update_rate, method=method,
                                 arw=cls.get("arw"), vrw=cls.get("vrw"),
                                 gyro_bias_sigma=cls.get("sigma_gyro_bias"),
                                 accel_bias_sigma=cls.get("sigma_accel_bias"))
    except InputError as exc:
        raise _translate(exc, imu_path) from None
    out = res.to_dict()
    out.update({"imu": str(imu_path), "samples": int(len(t)), "lon_deg": float(lon),
                "init": res.init_line(lon) if res.heading_known else None,
                "stationary": res.stationarity.to_dict()
                if res.stationarity is not None else None,
                "sensor_class": {k: float(v) for k, v in cls.items()},
                "imu_grade": imu_grade, "site": site})
    if not res.heading_known:
        r, p, _ = res.rph_deg
        out["init_level"] = (f"{math.degrees(res.lat):.10g},{lon:.10g},{res.alt:.6g},0,0,0,"
                             f"{r:.8g},{p:.8g}")
    if header is not None:
        out["file_header"] = {"pitch0_deg": header.pitch0, "roll0_deg": header.roll0,
                              "heading0_deg": header.heading0, "lat_deg": header.lat,
                              "lon_deg": header.lon, "alt": header.alt}
    if "sigma" in res.extra:
        sig = res.extra["sigma"]
        out["time_to_accuracy_s"] = res.extra.get("time_to_accuracy")
        out["gyrocompass_sigma_deg"] = math.degrees(res.extra["gyrocompass_sigma"])
        out["sigma_history"] = {"t": (sig.index.to_numpy() - res.t0)[::max(1, len(sig) // 50)],
                                "heading_deg": np.degrees(sig["heading"].to_numpy())[
                                    ::max(1, len(sig) // 50)]}
        out["coarse"] = res.extra["coarse"].to_dict()
    if plot is not None:
        if not res.heading_known:
            raise ValueError("--plot: the heading is not computed (level only), nothing to plot")
        plot_alignment(res, plot, (t, dth, dv, lat))
        out["plot"] = str(plot)
    return out


def _vector3(text: str | None, option: str, scale: float = 1.0) -> tuple[float, float, float]:
    """``"x,y,z"`` -> three finite floats times ``scale``; errors name the option."""
    if text is None:
        return (0.0, 0.0, 0.0)
    parts = [p.strip() for p in str(text).split(",")]
    try:
        vals = [float(p) for p in parts]
    except ValueError:
        raise ValueError(f"{option}: expected three comma-separated numbers, got {text!r}") from None
    if len(vals) != 3 or not all(math.isfinite(v) for v in vals):
        raise ValueError(f"{option}: expected three finite comma-separated numbers, got {text!r}")
    return tuple(v * scale for v in vals)


def run_transfer_align(imu_path: str | Path, reference_path: str | Path,
                       lever_arm: str | None = None, mounting: str | None = None,
                       sigma_lever_arm: float = 0.3, sigma_mounting_deg: float = 3.0,
                       match_attitude: bool = False, imu_axes: str | None = None, *,
                       match: str | None = None, imu_grade: str | None = None,
                       arw: float | None = None, vrw: float | None = None,
                       gyro_bias_sigma: float | None = None,
                       accel_bias_sigma: float | None = None,
                       reference_sigma_pos: float | None = None,
                       reference_sigma_vel: float | None = None,
                       reference_sigma_att: float | None = None,
                       t_start: float | None = None, duration: float | None = None
                       ) -> dict[str, Any]:
    """Transfer alignment of the IMU of ``imu_path`` from the base INS trajectory CSV
    ``reference_path`` (:func:`strapdown.alignment.transfer.transfer_align`).

    ``lever_arm``: ``"x,y,z"`` [m], the IMU's position in the base body axes (guess);
    ``mounting``: ``"roll,pitch,yaw"`` [deg] of the IMU axes relative to the base axes
    (guess). ``match``: ``velocity`` (position and velocity, the default), ``position``,
    ``attitude``, ``both`` (position, velocity and attitude) or a comma list of
    ``position, velocity, attitude``. The MEMS grade: ``imu_grade`` (preset) and/or
    ``arw`` [rad/√s], ``vrw`` [m/s/√s], ``gyro_bias_sigma`` [rad/s],
    ``accel_bias_sigma`` [m/s²]; default
    :data:`~strapdown.alignment.transfer_config.UNKNOWN_MEMS_GRADE` (pessimistic). The
    reference σ: ``reference_sigma_pos`` [m], ``_vel`` [m/s], ``_att`` [rad].
    ``t_start``/``duration`` select the IMU interval [s].

    Returns the final MEMS attitude with σ, the mounting and lever arm with σ, the
    biases, the ``--init`` line at the end of the record, the rejection report
    (``rejections``), the health ``events`` and ``degraded`` with its ``warnings``.
    """
    from ..alignment.transfer import transfer_align
    from ..alignment.transfer_config import MATCH_MODES, TransferConfig
    from ..io.trajectory_csv import read_trajectory
    for name, v in (("--lever-arm-sigma", sigma_lever_arm),
                    ("--mounting-sigma", sigma_mounting_deg)):
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"{name}: expected a positive number, got {v!r}")
    if match is not None and match_attitude:
        raise ValueError("--match-attitude: give either --match or --match-attitude "
                         "(= --match both)")
    if match is None:
        modes = MATCH_MODES["both"] if match_attitude else MATCH_MODES["velocity"]
    elif match.strip().lower() in MATCH_MODES:
        modes = MATCH_MODES[match.strip().lower()]
    else:
        parts = tuple(p.strip().lower() for p in match.split(",") if p.strip())
        bad = [p for p in parts if p not in ("position", "velocity", "attitude")]
        if bad or not parts:
            raise ValueError(f"--match: expected {', '.join(MATCH_MODES)} or a comma list of "
                             f"position, velocity, attitude; got {match!r}")
        modes = parts
    lever = _vector3(lever_arm, "--lever-arm")
    mount = _vector3(mounting, "--mounting", math.pi / 180.0)
    cls = sensor_class(imu_grade, arw, vrw, gyro_bias_sigma, accel_bias_sigma)
    imu, _ = load_align_imu(imu_path, imu_axes)
    t, dth, dv = _increments(imu)
    if t_start is not None or duration is not None:
        rows = check_window(t, t_start, duration, imu_path, past_end=True)
        t, dth, dv = t[rows], dth[rows], dv[rows]
    base = read_trajectory(reference_path)
    if base.index[0] > t[0] or base.index[-1] < t[0]:
        raise InputError(f"the reference [{base.index[0]:.6g}, {base.index[-1]:.6g}] s does not "
                         f"cover the IMU start t = {t[0]:.6g} s", file=str(reference_path))
    kw: dict[str, Any] = {k: v for k, v in cls.items()}
    for key, v in (("sigma_base_pos", reference_sigma_pos), ("sigma_base_vel",
                                                             reference_sigma_vel),
                   ("sigma_base_att", reference_sigma_att)):
        if v is not None:
            kw[key] = float(v)
    try:
        cfg = TransferConfig(lever_arm=lever, sigma_lever_arm=sigma_lever_arm, mounting=mount,
                             sigma_mounting=math.radians(sigma_mounting_deg), match=modes,
                             **kw)
    except ValueError as exc:
        raise ValueError(f"transfer options: {exc}") from None
    try:
        res = transfer_align((t, dth, dv), base, cfg)
    except InputError as exc:
        if exc.file == "base":
            raise InputError(exc.message, file=str(reference_path), column=exc.column) from None
        raise _translate(exc, imu_path) from None
    last = res.epochs.iloc[-1]
    deg = math.degrees
    out = {"method": "transfer", "imu": str(imu_path), "reference": str(reference_path),
           "samples": int(len(t)), "t0": float(t[0]), "t1": float(res.epochs.index[-1]),
           "match": list(cfg.match), "imu_grade": imu_grade,
           "mems_grade": {"arw_deg_sqrt_h": deg(cfg.arw) * 60,
                          "vrw_m_s_sqrt_h": cfg.vrw * 60,
                          "gyro_bias_sigma_deg_h": deg(cfg.sigma_gyro_bias) * 3600,
                          "accel_bias_sigma_mg": cfg.sigma_accel_bias / 9.80665e-3},
           "reference_sigma": {"pos_m": cfg.sigma_base_pos, "vel_m_s": cfg.sigma_base_vel,
                               "att_deg": deg(cfg.sigma_base_att)}}
    for k, c in (("roll", "sigma_att_n"), ("pitch", "sigma_att_e"), ("heading", "sigma_att_d")):
        out[f"{k}_deg"] = float(last[k])
        out[f"sigma_{k}_deg"] = deg(float(last[c]))
    out["mounting_deg"] = [deg(v) for v in res.mounting]
    out["sigma_mounting_deg"] = [deg(v) for v in res.sigma_mounting]
    out["lever_arm_m"] = [float(v) for v in res.lever_arm]
    out["sigma_lever_arm_m"] = [float(v) for v in res.sigma_lever_arm]
    out["gyro_bias_deg_h"] = [deg(v) * 3600 for v in res.gyro_bias]
    out["accel_bias_mg"] = [float(v) / 9.80665e-3 for v in res.accel_bias]
    out["init"] = ",".join(repr(float(last[c])) for c in ("lat", "lon", "alt", "VN", "VE", "VD",
                                                         "roll", "pitch", "heading"))
    out["init_time"] = float(res.epochs.index[-1])
    out["rejections"] = res.info["report"]
    out["events"] = [{"t": float(r.t), "reason": r.reason, "action": r.action,
                      "reset": r.reset} for r in res.events.itertuples()]
    out["degraded"] = bool(res.info["degraded"])
    out["warnings"] = list(res.info["warnings"])
    return out


def _increments(imu) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    from ..alignment.imu_input import imu_increments
    return imu_increments(imu)
