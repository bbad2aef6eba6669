"""Write a solution or a track in the format its file name asks for.

:func:`write_solution` chooses the writer by the extension of ``path``:

============================  ==============================================
extension                     writer
============================  ==============================================
``.csv`` (or none, ``.txt``)  :func:`strapdown.io.write_trajectory` (``%.17g``)
``.parquet``                  Apache Parquet (pyarrow), the same columns
``.kml``                      :func:`strapdown.io.geo_export.write_kml`
``.gpx``                      :func:`strapdown.io.geo_export.write_gpx`
``.geojson``, ``.json``       :func:`strapdown.io.geo_export.write_geojson`
``.pos``                      RTKLIB solution (:mod:`strapdown.io.rtklib_pos_write`;
                              opens in rtkplot)
``.nav``                      KF-GINS navigation result (:mod:`strapdown.io.kfgins`)
============================  ==============================================

A GNSS fix frame (no attitude) can be written to every format except
``.nav``. All writers are atomic (temporary file, then :func:`os.replace`).
"""
from __future__ import annotations

import os
from pathlib import Path

import pandas as pd

from strapdown.errors import OptionError

__all__ = ["SOLUTION_SUFFIXES", "write_solution", "write_parquet_atomic"]

#: Extensions :func:`write_solution` knows.
SOLUTION_SUFFIXES = (".csv", ".txt", "", ".parquet", ".kml", ".gpx", ".geojson", ".json",
                     ".pos", ".nav")


def write_parquet_atomic(df: pd.DataFrame, path: str | os.PathLike) -> None:
    """``df`` (index ``t`` as a column) to Parquet through a temporary file."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp")
    frame = df.reset_index() if df.index.name is not None else df
    try:
        frame.to_parquet(tmp, index=False)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_solution(traj: pd.DataFrame, path: str | os.PathLike, *,
                   sigma: pd.DataFrame | None = None, name: str | None = None,
                   option: str = "--out") -> Path:
    """Write ``traj`` (trajectory or GNSS fix frame, index ``t``) as ``path`` asks.

    ``sigma``: state σ per epoch (columns ``pos_n, pos_e, pos_d`` [m], or
    ``sigma_n, sigma_e, sigma_d``) for the formats that carry it (KML, GeoJSON,
    ``.pos``). ``traj.attrs["time_origin"]``/``["gps_week"]`` give absolute times
    where the format has them. Returns the path written.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in SOLUTION_SUFFIXES:
        raise OptionError(f"unknown output format '{path.suffix}': expected one of "
                          f"{', '.join(s for s in SOLUTION_SUFFIXES if s)}", option)
    is_traj = {"roll", "pitch", "heading"} <= set(traj.columns)
    if suffix in (".csv", ".txt", ""):
        if is_traj:
            from strapdown.io.trajectory_csv import write_trajectory
            write_trajectory(traj, path)
        else:
            from strapdown.io.gnss_csv import write_gnss
            write_gnss(traj, path)
    elif suffix == ".parquet":
        write_parquet_atomic(traj, path)
    elif suffix == ".kml":
        from strapdown.io.geo_export import write_kml
        write_kml(traj, path, sigma=_horizontal_sigma(traj, sigma), name=name)
    elif suffix == ".gpx":
        from strapdown.io.geo_export import write_gpx
        write_gpx(traj, path, name=name)
    elif suffix in (".geojson", ".json"):
        from strapdown.io.geo_export import write_geojson
        write_geojson(traj, path, sigma=_horizontal_sigma(traj, sigma), name=name)
    elif suffix == ".pos":
        from strapdown.io.rtklib_pos_write import write_rtklib_pos
        write_rtklib_pos(traj, path, sigma=_ned_sigma(traj, sigma),
                         time_origin=traj.attrs.get("time_origin") or "unix",
                         gps_week=traj.attrs.get("gps_week"))
    else:
        if not is_traj:
            raise OptionError("a KF-GINS .nav file holds attitude: the input has none "
                              "(GNSS fixes); choose .csv, .pos, .kml, .gpx or .geojson", option)
        from strapdown.io.kfgins import write_kfgins_nav
        write_kfgins_nav(traj, path, gps_week=int(traj.attrs.get("gps_week") or 0))
    return path


def _ned_sigma(traj: pd.DataFrame, sigma: pd.DataFrame | None) -> pd.DataFrame | None:
    """σ north/east/down [m] as ``sigma_n, sigma_e, sigma_d``, at the solution's epochs
    where known (from the filter's ``pos_n..`` or the fixes' own columns)."""
    if sigma is not None:
        if {"pos_n", "pos_e", "pos_d"} <= set(sigma.columns):
            s = sigma[["pos_n", "pos_e", "pos_d"]]
            s.columns = ["sigma_n", "sigma_e", "sigma_d"]
            return s
        if {"sigma_n", "sigma_e", "sigma_d"} <= set(sigma.columns):
            return sigma[["sigma_n", "sigma_e", "sigma_d"]]
    if {"sigma_n", "sigma_e", "sigma_d"} <= set(traj.columns):
        return traj[["sigma_n", "sigma_e", "sigma_d"]]
    return None


def _horizontal_sigma(traj: pd.DataFrame, sigma: pd.DataFrame | None) -> pd.DataFrame | None:
    s = _ned_sigma(traj, sigma)
    return None if s is None else s[["sigma_n", "sigma_e"]]
