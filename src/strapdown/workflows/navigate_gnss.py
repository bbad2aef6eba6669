"""The GNSS fixes of ``strapdown navigate --gnss`` prepared for the filter.

:func:`prepare_gnss` reads the fixes (any format of :func:`strapdown.io.load.load_gnss`),
puts them on the IMU's time scale (:func:`_on_imu_time_scale`), keeps those inside the
IMU span, fills missing σ from the ``[integration]`` table and drops stale epochs;
:func:`check_gnss_against_init` checks the fixes against ``--init``;
:func:`_apply_time_offset` applies ``--time-offset`` (given or estimated).
"""
from __future__ import annotations

import math
import warnings
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import pandas as pd

from ..errors import InputError, OptionError
from ..io.gnss_csv import (SIGMA_COLUMNS, SIGMA_VELOCITY_COLUMNS, VELOCITY_COLUMNS,
                           StaleEpochWarning)
from ..io.load import load_gnss

__all__ = ["prepare_gnss", "check_gnss_against_init"]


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
