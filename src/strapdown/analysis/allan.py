"""Allan variance analysis of an IMU file: the noise terms of every axis, the filter noise.

:func:`allan_from_file` reads an IMU record of any format, computes the overlapping
Allan deviation of each chosen column with its confidence intervals, fits the IEEE Std
952-1997 (Annex C) noise terms, optionally plots them and returns everything as plain
JSON-ready numbers (backs ``strapdown allan FILE``); :func:`write_noise_config` writes
the INS/GNSS filter noise mapped from that fit as an ``[integration]`` table (backs
``--emit-config``).

The pieces, one module per idea:

* :mod:`strapdown.analysis.allan_variance` -- the Allan deviation and its confidence
  intervals (:func:`~strapdown.analysis.allan_variance.allan_deviation`);
* :mod:`strapdown.analysis.allan_fit` -- the noise-term fit
  (:func:`~strapdown.analysis.allan_fit.fit_noise_terms`, record-length checks);
* :mod:`strapdown.analysis.allan_plot` -- the log-log plot
  (:func:`~strapdown.analysis.allan_plot.plot_allan`);
* :mod:`strapdown.estimation.sensor_noise_allan` -- the filter noise from the fit.
"""
from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike

from strapdown.analysis.allan_fit import _DATA_UNIT, _DEFAULT_TERMS, fit_noise_terms
from strapdown.analysis.allan_plot import plot_allan
from strapdown.analysis.allan_variance import ONE_SIGMA, _sfx, allan_deviation
from strapdown.errors import InputError

__all__ = ["allan_from_file", "write_noise_config", "MIN_SAMPLES_FIT", "MIN_SAMPLES"]


def _json(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {str(k): _json(v) for k, v in value.items()}
    if isinstance(value, (list, tuple, np.ndarray)):
        return [_json(v) for v in value]
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        v = float(value)
        return v if math.isfinite(v) else None
    return value


def _select_columns(columns: Sequence[str] | str | None, kind: str) -> list[tuple[str, int]]:
    """(output name, column index 0..5) of the requested IMU columns."""
    from strapdown.io.imu_csv import INCREMENT_COLUMNS, RATE_COLUMNS

    own = RATE_COLUMNS if kind == "rates" else INCREMENT_COLUMNS
    if columns is None:
        return [(c, i) for i, c in enumerate(own)]
    if isinstance(columns, str):
        columns = [c.strip() for c in columns.split(",") if c.strip()]
    chosen: list[tuple[str, int]] = []
    for c in columns:
        if c in ("gyro", "dtheta"):
            idx = [0, 1, 2]
        elif c in ("accel", "dv"):
            idx = [3, 4, 5]
        elif c in RATE_COLUMNS:
            idx = [RATE_COLUMNS.index(c)]
        elif c in INCREMENT_COLUMNS:
            idx = [INCREMENT_COLUMNS.index(c)]
        else:
            raise InputError(f"unknown IMU column '{c}'; expected gyro, accel or one of "
                             f"{', '.join(own)}", column=c)
        chosen += [(own[i], i) for i in idx if (own[i], i) not in chosen]
    return chosen


def _save_figure(fig, path: str | os.PathLike) -> str:
    """Write a figure atomically (:func:`strapdown.io.atomic.save_figure`: temporary
    file in the same folder, then rename; a folder, a missing folder or an extension
    other than .png/.pdf/.svg is an error naming ``--plot``)."""
    from strapdown.io.atomic import save_figure
    return save_figure(fig, path, dpi=120)


#: Fewest samples of an Allan analysis with a fit: one decade of τ (1 to 10 samples
#: per cluster) with 9 non-overlapping clusters at its long end.
MIN_SAMPLES_FIT = 90
#: Fewest samples of an Allan deviation without a fit (one cluster time).
MIN_SAMPLES = 3


def _check_length(name: str, imu, fit: bool) -> None:
    """One-line error naming the file, its number of rows and the minimum needed."""
    rows = len(imu.t)
    used = rows - 1 if imu.kind == "increments" else rows
    need = MIN_SAMPLES_FIT if fit else MIN_SAMPLES
    if used < need:
        extra = (f" ({used} increments: the first row's is not used)"
                 if imu.kind == "increments" else "")
        why = ("one decade of cluster times with 9 clusters at the longest" if fit
               else "two clusters")
        need_rows = need + (1 if imu.kind == "increments" else 0)
        raise InputError(f"{rows} data rows{extra}; the Allan analysis needs at least "
                         f"{need_rows} ({why})", file=name)


def allan_from_file(path: str | os.PathLike, rate: float | None = None,
                    columns: Sequence[str] | str | None = None, *, imu_axes: str | None = None,
                    taus: str | ArrayLike = "auto",
                    terms: Sequence[str] = _DEFAULT_TERMS, fit: bool = True,
                    plot: str | os.PathLike | None = None,
                    allow_gaps: bool = False) -> dict[str, Any]:
    """Allan deviation and noise terms of every axis of an IMU CSV file (JSON-ready).

    Backs ``strapdown allan FILE --rate HZ [--plot PNG] --json``.

    Parameters
    ----------
    path
        IMU record in any format of :func:`strapdown.io.load.load_imu` (CSV, Parquet,
        PSINS, KF-GINS, UBX ESF, .mat, ROS bag).
        For increments the first row (whose increment is not used) is
        dropped.
    rate
        Sampling rate [Hz]; default ``1 / median(diff(t))`` from the file.
    columns
        Columns to analyse: names of either set (``gyro_x`` or ``dtheta_x``
        ...), ``gyro`` / ``accel`` for three axes, a comma-separated string;
        default all six.
    imu_axes, allow_gaps
        Passed to :func:`~strapdown.io.load.load_imu`.
    taus, terms, fit
        Cluster times (:func:`allan_deviation`), noise terms and whether to fit
        them (:func:`fit_noise_terms`).
    plot
        Write the log-log figure (one panel per sensor, with the fits) to this
        image file (PNG by extension), atomically.

    Returns
    -------
    dict
        Plain Python numbers, lists and dicts (NaN as None)::

            {"file", "kind", "imu_axes", "n_samples", "duration" [s], "rate" [Hz],
             "rate_source": "given" | "file", "dt_spread": max |dt - median| / median,
             "ci": confidence level, "plot": image path or None,
             "axes": {column: {"sensor", "axis", "unit", "tau", "adev", "lower",
                               "upper", "edf", "alpha", "n_clusters",
                               "rms_log_residual", "fit_tau_range"}},
             "fit": {sensor: {axis: {term: {"value", "unit", "catalogue",
                                            "catalogue_unit", "tau_read", ...}}}},
             "warnings": [text, ...]}

        ``warnings`` names every long-τ term dropped because the record is
        too short to resolve it (:func:`fit_noise_terms`; the notes of
        :mod:`strapdown.analysis.allan_fit`).

        ``column`` is the file's column name (``gyro_x`` or ``dtheta_x`` ...),
        ``sensor`` is ``gyro`` or ``accel``, ``axis`` ``x``, ``y`` or ``z``;
        the term entries are those of :func:`fit_noise_terms`. ``fit`` is
        empty when ``fit=False``.

    Raises
    ------
    InputError
        From the reader (naming file, line, column), an unknown column, a
        rate that is not positive, an unwritable plot path, fewer than
        :data:`MIN_SAMPLES_FIT` samples (:data:`MIN_SAMPLES` with ``fit=False``).
    """
    from strapdown.io.load import ImuOptions, load_imu

    name = os.fspath(path)
    imu = load_imu(path, ImuOptions(axes=imu_axes, allow_gaps=allow_gaps))
    _check_length(name, imu, fit)
    t = imu.t
    values = np.hstack((imu.gyro, imu.accel))
    if imu.kind == "increments":
        t, values = t[1:], values[1:]
    dt = np.diff(imu.t)
    med = float(np.median(dt))
    spread = float(np.max(np.abs(dt - med)) / med)
    if rate is None:
        rate_used, source = 1.0 / med, "file"
    else:
        rate_used, source = float(rate), "given"
        if not (math.isfinite(rate_used) and rate_used > 0.0):
            raise InputError(f"rate must be a positive number of Hz, got {rate!r}",
                             column="--rate")
    chosen = _select_columns(columns, imu.kind)
    result: dict[str, Any] = {
        "file": name, "kind": imu.kind, "imu_axes": imu.imu_axes, "n_samples": int(len(t)),
        "duration": float(len(t) / rate_used), "rate": rate_used, "rate_source": source,
        "dt_spread": spread, "ci": ONE_SIGMA, "plot": None, "axes": {}, "fit": {},
        "warnings": []}
    groups: dict[str, list[tuple[str, int]]] = {}
    for col, i in chosen:
        groups.setdefault("gyro" if i < 3 else "accel", []).append((col, i))
    frames: list[tuple[str, pd.DataFrame, Any]] = []
    for sensor, cols in groups.items():
        adev = allan_deviation(values[:, [i for _, i in cols]], rate_used, imu.kind, taus,
                               axes=[c for c, _ in cols], sensor=sensor)
        fits: dict[str, Any] = {}
        for col, i in cols:
            s = _sfx(col)
            axis = "xyz"[i % 3]
            entry: dict[str, Any] = {
                "sensor": sensor, "axis": axis, "unit": _DATA_UNIT[sensor],
                "tau": adev["tau"].to_numpy(), "adev": adev[f"adev{s}"].to_numpy(),
                "lower": adev[f"lower{s}"].to_numpy(), "upper": adev[f"upper{s}"].to_numpy(),
                "edf": adev[f"edf{s}"].to_numpy(), "alpha": adev[f"alpha{s}"].to_numpy(),
                "n_clusters": adev["n_clusters"].to_numpy()}
            if fit:
                f = fit_noise_terms(adev, terms, axis=col, sensor=sensor)
                fits[col] = f
                entry.update(rms_log_residual=f["rms_log_residual"],
                             fit_tau_range=f["tau_range"])
                result["fit"].setdefault(sensor, {})[axis] = f["terms"]
                result["warnings"] += [f"{os.path.basename(name)}: {col}: {w}"
                                       for w in f["warnings"]]
            result["axes"][col] = entry
        frames.append((sensor, adev, fits or None))
    if plot is not None:
        from matplotlib.figure import Figure

        fig = Figure(figsize=(7.0, 4.0 * len(frames)), layout="constrained")
        for k, (sensor, adev, fits) in enumerate(frames):
            plot_allan(adev, fits, ax=fig.add_subplot(len(frames), 1, k + 1),
                       title=f"{os.path.basename(name)}: {sensor}")
        result["plot"] = _save_figure(fig, plot)
    return _json(result)


def write_noise_config(result: Mapping[str, Any], path: str | os.PathLike) -> dict[str, Any]:
    """Write the INS/GNSS filter noise mapped from an Allan fit as an ``[integration]`` table.

    Backs ``strapdown allan FILE --emit-config OUT.toml``: the result of
    :func:`allan_from_file` (all six columns, fitted) is mapped by
    :func:`strapdown.estimation.sensor_noise_allan.noise_from_allan` (white noise and
    bias random walk whose Allan variance covers the fitted curve; turn-on bias
    assumed, see there) and written atomically as TOML
    (:meth:`~strapdown.estimation.sensor_noise.SensorNoise.to_toml`), readable by
    ``strapdown navigate --config``.

    Returns
    -------
    dict
        ``{"file": path, "table": {key: "value unit"}, "si": {IntegrationConfig key:
        value}, "source", "notes"}`` (JSON-ready).

    Raises
    ------
    ValueError
        No fit or a sensor missing from ``result``.
    InputError
        ``path`` cannot be written (missing or read-only folder, a folder by that
        name): the message names ``path``.
    """
    from strapdown.estimation.sensor_noise_allan import noise_from_allan

    from strapdown.io.atomic import atomic_path

    noise = noise_from_allan(result)
    target = os.fspath(path)
    with atomic_path(target) as tmp:     # an OSError names ``path``, not the temporary file
        tmp.write_text(noise.to_toml(), encoding="utf-8")
    return _json({"file": target, "table": noise.to_table(), "si": noise.config_kwargs(),
                  "source": noise.source, "notes": noise.notes})
