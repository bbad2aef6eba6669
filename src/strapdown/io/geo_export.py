"""Trajectories to map formats: KML (Google Earth), GPX 1.1 and GeoJSON (RFC 7946).

Input is a trajectory frame (:mod:`strapdown.io.trajectory_csv`) or a GNSS fix
frame (:mod:`strapdown.io.gnss_csv`): only the index ``t`` [s] and the columns
``lat, lon`` [deg] and ``alt`` [m] are used. Everything is written with the
standard library (:mod:`xml.etree.ElementTree`, :mod:`json`), atomically (a
temporary file in the target directory, then :func:`os.replace`), with
longitude and latitude to 9 decimals (0.1 mm) and heights to 3 decimals (mm);
longitudes are reduced to [-180, 180) as all three formats require.

KML (:func:`write_kml`; OGC 12-007r2, KML 2.2)
    A ``Document`` with a ``Placemark`` holding the path as a ``LineString``
    (``altitudeMode`` absolute: heights are taken as given, so write
    ellipsoidal heights only where a few tens of metres do not matter, or
    convert them to mean sea level first). With ``sigma``, a folder
    *1-sigma ellipses* with up to ``max_ellipses`` horizontal ellipses
    (semi-axes ``sigma_n`` north and ``sigma_e`` east, polygons at the
    point's height, 36 vertices) at epochs spread evenly over the track,
    each with the time and the σ in its description (click it in Google
    Earth), and a ``TimeStamp``-free style so that the whole track shows.
    Coordinates are ``lon,lat,alt`` tuples separated by blanks (KML 2.2,
    section 16.9).
GPX (:func:`write_gpx`; GPX 1.1 schema, topografix.com)
    One ``trk`` with one ``trkseg``; each ``trkpt`` has ``lat``/``lon``
    attributes, ``ele`` [m] and ``time`` in ISO 8601 UTC with milliseconds.
    Times: ``t`` is taken on the GPS time scale as the frame's
    ``attrs["time_origin"]`` says (``"unix"``: seconds since 1970 on the GPS
    scale; ``"gps"``: since 1980-01-06; ``"week"``: seconds of week
    ``attrs["gps_week"]``) and converted to UTC by subtracting the leap
    seconds (:func:`strapdown.io.timescale.gps_to_utc`). Without a time origin, ``t0_unix`` (UTC
    seconds since 1970 of ``t = 0``) places the track; if it is not given
    either, the times are ``t`` seconds after 1970-01-01T00:00:00Z and the
    metadata ``desc`` says that they are relative.
GeoJSON (:func:`write_geojson`; RFC 7946)
    A ``FeatureCollection`` with one ``Feature`` whose geometry is a
    ``LineString`` of ``[lon, lat, alt]`` positions (RFC 7946, section 3.1.1:
    longitude first), with ``properties`` ``name``, ``t`` (the time of every
    position [s], as in the frame) and, with ``sigma``, ``sigma_n`` and
    ``sigma_e`` [m] per position. A single-epoch frame gives a ``Point``.

``sigma`` is a DataFrame indexed by ``t`` [s] with ``sigma_n, sigma_e`` [m]
(a GNSS fix frame) or filter state σ columns ``dpn, dpe`` or ``pos_n, pos_e``
[m]; it is
interpolated linearly in time to the trajectory epochs (held constant outside
its span).
"""
from __future__ import annotations

import json
import math
import os
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pandas as pd

from strapdown import earth
from strapdown.errors import InputError
from strapdown.io._csv_write import atomic_text
from strapdown.io.timescale import GPS_EPOCH_UNIX, WEEK_SECONDS, gps_to_utc

__all__ = ["write_kml", "write_gpx", "write_geojson", "write_text_atomic", "sigma_at"]

KML_NS = "http://www.opengis.net/kml/2.2"
GPX_NS = "http://www.topografix.com/GPX/1/1"


# ---------------------------------------------------------------------- helpers
def write_text_atomic(text: str, path: str | os.PathLike) -> None:
    """Write ``text`` (UTF-8) to ``path`` through a temporary file and :func:`os.replace`.

    Raises
    ------
    InputError
        If the directory does not exist.
    """
    with atomic_text(path) as fh:
        fh.write(text)


def _track(traj: pd.DataFrame, path: str) -> tuple[np.ndarray, ...]:
    """``t, lat, lon, alt`` as float64 arrays, longitude reduced to [-180, 180)."""
    for c in ("lat", "lon", "alt"):
        if c not in traj.columns:
            raise InputError(f"cannot write a track: missing column '{c}'; expected a "
                             "trajectory or GNSS fix frame (t, lat, lon, alt)", file=path,
                             column=c)
    if len(traj) == 0:
        raise InputError("cannot write a track: the frame has no rows", file=path)
    t = np.asarray(traj["t"] if "t" in traj.columns else traj.index, dtype=np.float64)
    lat, lon, alt = (np.asarray(traj[c], dtype=np.float64) for c in ("lat", "lon", "alt"))
    lon = (lon + 180.0) % 360.0 - 180.0
    return t, lat, lon, alt


_SIGMA_NAMES = ("sigma_{}", "dp{}", "pos_{}")
_SIGMA_V_NAMES = ("sigma_v{}", "dv{}", "vel_{}")


def sigma_at(sigma: pd.DataFrame | None, t: np.ndarray, path: str, axes: str = "ne",
             names: tuple[str, ...] = _SIGMA_NAMES, *, required: bool = True):
    """σ columns of ``sigma`` interpolated linearly to ``t`` (held outside its span).

    Parameters
    ----------
    sigma
        Frame indexed by ``t`` [s] (or with a ``t`` column), or None.
    t
        Epochs [s].
    path
        Output file (for messages).
    axes
        Axis letters, e.g. ``"ne"`` or ``"ned"``.
    names
        Name patterns tried in turn: ``sigma_n``, ``dpn`` (state σ) or ``pos_n``
        (:data:`strapdown.estimation.integration.STATE_NAMES`); for velocity
        ``sigma_vn``, ``dvn``, ``vel_n``.
    required
        Raise if no pattern matches (else return None).

    Returns
    -------
    tuple of numpy.ndarray or None
    """
    if sigma is None:
        return None
    for pattern in names:
        cols = [pattern.format(a) for a in axes]
        if all(c in sigma.columns for c in cols):
            ts = np.asarray(sigma["t"] if "t" in sigma.columns else sigma.index, np.float64)
            return tuple(np.interp(t, ts, np.asarray(sigma[c], np.float64)) for c in cols)
    if not required:
        return None
    options = " or ".join(", ".join(p.format(a) for a in axes) for p in names)
    raise InputError(f"sigma needs columns {options} [m]; found "
                     f"{', '.join(map(str, sigma.columns))}", file=path,
                     column=names[0].format(axes[0]))


def _coord_text(lon, lat, alt) -> str:
    return " ".join(map("%.9f,%.9f,%.3f".__mod__, zip(lon.tolist(), lat.tolist(),
                                                       alt.tolist())))


def _xml_text(root: ET.Element) -> str:
    ET.indent(root, space=" ")
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, "unicode") + "\n"


# ---------------------------------------------------------------------- KML
def write_kml(traj: pd.DataFrame, path: str | os.PathLike, *, sigma: pd.DataFrame | None = None,
              name: str | None = None, max_ellipses: int = 200) -> None:
    """Write a track as KML 2.2 (a LineString, optional 1-σ ellipses).

    Parameters
    ----------
    traj
        Trajectory or GNSS fix frame (index ``t`` [s]; ``lat, lon`` [deg],
        ``alt`` [m]).
    path
        Output ``.kml`` file (replaced atomically).
    sigma
        Optional σ frame (module notes): adds horizontal 1-σ ellipses
        ``(dN/sigma_n)^2 + (dE/sigma_e)^2 = 1`` at up to ``max_ellipses`` epochs;
        vertex offsets ``dlat = dN / (R_M + h)``, ``dlon = dE / ((R_N + h) cos lat)``
        (Groves 2nd ed., eq. 2.105-2.106, 2.119).
    name
        Document name (default: the file stem).
    max_ellipses
        Most ellipses drawn.
    """
    fname = os.fspath(path)
    t, lat, lon, alt = _track(traj, fname)
    sig = sigma_at(sigma, t, fname)
    title = name or Path(fname).stem
    ET.register_namespace("", KML_NS)
    q = lambda tag: f"{{{KML_NS}}}{tag}"  # noqa: E731
    root = ET.Element(q("kml"))
    doc = ET.SubElement(root, q("Document"))
    ET.SubElement(doc, q("name")).text = title
    style = ET.SubElement(doc, q("Style"), id="track")
    line = ET.SubElement(style, q("LineStyle"))
    ET.SubElement(line, q("color")).text = "ff0000ff"
    ET.SubElement(line, q("width")).text = "3"
    est = ET.SubElement(doc, q("Style"), id="sigma")
    ls = ET.SubElement(est, q("LineStyle"))
    ET.SubElement(ls, q("color")).text = "ff00ffff"
    ps = ET.SubElement(est, q("PolyStyle"))
    ET.SubElement(ps, q("color")).text = "4000ffff"
    mark = ET.SubElement(doc, q("Placemark"))
    ET.SubElement(mark, q("name")).text = title
    ET.SubElement(mark, q("description")).text = (
        f"{t.size} epochs, t = {t[0]:.3f} .. {t[-1]:.3f} s; heights as given [m]")
    ET.SubElement(mark, q("styleUrl")).text = "#track"
    if t.size == 1:
        geom = ET.SubElement(mark, q("Point"))
    else:
        geom = ET.SubElement(mark, q("LineString"))
        ET.SubElement(geom, q("tessellate")).text = "0"
    ET.SubElement(geom, q("altitudeMode")).text = "absolute"
    ET.SubElement(geom, q("coordinates")).text = _coord_text(lon, lat, alt)
    if sig is not None:
        folder = ET.SubElement(doc, q("Folder"))
        ET.SubElement(folder, q("name")).text = "1-sigma ellipses"
        idx = np.unique(np.linspace(0, t.size - 1, min(max_ellipses, t.size)).round()
                        .astype(np.int64))
        ang = np.linspace(0.0, 2.0 * math.pi, 37)
        lat_r = np.radians(lat[idx])
        r_m, r_n = earth.radii_of_curvature(lat_r)
        dn = sig[0][idx, None] * np.cos(ang)[None, :]
        de = sig[1][idx, None] * np.sin(ang)[None, :]
        vlat = lat[idx, None] + np.degrees(dn / (r_m + alt[idx])[:, None])
        vlon = lon[idx, None] + np.degrees(de / ((r_n + alt[idx]) * np.cos(lat_r))[:, None])
        vlon[:, -1], vlat[:, -1] = vlon[:, 0], vlat[:, 0]          # closed ring
        for j, k in enumerate(idx.tolist()):
            pm = ET.SubElement(folder, q("Placemark"))
            ET.SubElement(pm, q("name")).text = f"t = {t[k]:.3f} s"
            ET.SubElement(pm, q("description")).text = (
                f"t = {t[k]:.3f} s, sigma_n = {sig[0][k]:.3f} m, sigma_e = {sig[1][k]:.3f} m")
            ET.SubElement(pm, q("styleUrl")).text = "#sigma"
            poly = ET.SubElement(pm, q("Polygon"))
            ET.SubElement(poly, q("altitudeMode")).text = "absolute"
            ring = ET.SubElement(ET.SubElement(poly, q("outerBoundaryIs")), q("LinearRing"))
            ET.SubElement(ring, q("coordinates")).text = _coord_text(
                vlon[j], vlat[j], np.full(ang.size, alt[k]))
    write_text_atomic(_xml_text(root), fname)


# ---------------------------------------------------------------------- GPX
def _utc_seconds(traj: pd.DataFrame, t: np.ndarray, t0_unix: float | None
                 ) -> tuple[np.ndarray, str]:
    """UTC seconds since 1970 of every epoch and a note on how they were found."""
    origin = traj.attrs.get("time_origin")
    if origin in ("unix", "gps", "week"):
        base = {"unix": 0.0, "gps": GPS_EPOCH_UNIX}.get(origin)
        if base is None:
            week = traj.attrs.get("gps_week")
            if week is None:
                raise InputError("time_origin 'week' needs attrs['gps_week'] to date the "
                                 "track", column="gps_week")
            base = GPS_EPOCH_UNIX + float(week) * WEEK_SECONDS
        try:
            utc = np.asarray(gps_to_utc(t + base), np.float64)
        except ValueError as exc:
            raise InputError(f"time_origin {origin!r}: {exc}", column="t") from None
        return utc, f"GPS time ({origin}) -> UTC"
    if t0_unix is not None:
        return t + float(t0_unix), f"t + {float(t0_unix)!r} s (t0_unix, UTC)"
    return t.copy(), "relative times: t seconds after 1970-01-01T00:00:00Z (no time origin)"


#: Placeholder of the GPX track points in the serialised tree.
_POINTS = "@@trkpt@@"


def _iso(utc: np.ndarray) -> list[str]:
    ns = np.round(utc * 1e3).astype(np.int64).astype("datetime64[ms]")
    return [s + "Z" for s in np.datetime_as_string(ns, unit="ms").tolist()]


def write_gpx(traj: pd.DataFrame, path: str | os.PathLike, *, name: str | None = None,
              t0_unix: float | None = None) -> None:
    """Write a track as GPX 1.1 (one ``trk``/``trkseg``, ``ele`` and UTC ``time``).

    Parameters
    ----------
    traj
        Trajectory or GNSS fix frame; ``attrs["time_origin"]`` (and
        ``gps_week``) date the epochs (module notes).
    path
        Output ``.gpx`` file (replaced atomically).
    name
        Track name (default: the file stem).
    t0_unix
        UTC seconds since 1970 of ``t = 0`` when the frame has no time origin.
    """
    fname = os.fspath(path)
    t, lat, lon, alt = _track(traj, fname)
    try:
        utc, note = _utc_seconds(traj, t, t0_unix)
    except InputError as exc:
        raise InputError(exc.message, file=fname, column=exc.column) from None
    title = name or Path(fname).stem
    ET.register_namespace("", GPX_NS)
    q = lambda tag: f"{{{GPX_NS}}}{tag}"  # noqa: E731
    root = ET.Element(q("gpx"), version="1.1", creator="strapdown")
    meta = ET.SubElement(root, q("metadata"))
    ET.SubElement(meta, q("name")).text = title
    ET.SubElement(meta, q("desc")).text = f"time: {note}; ele: height as given [m]"
    trk = ET.SubElement(root, q("trk"))
    ET.SubElement(trk, q("name")).text = title
    seg = ET.SubElement(trk, q("trkseg"))
    seg.text = _POINTS
    # the points are numbers and ISO times (nothing to escape): one printf template per
    # point instead of an element tree of 3 n nodes (10x faster for long tracks)
    template = ('\n   <trkpt lat="%.9f" lon="%.9f">\n    <ele>%.3f</ele>\n    '
                '<time>%s</time>\n   </trkpt>')
    points = "".join(template % r for r in zip(lat.tolist(), lon.tolist(), alt.tolist(),
                                               _iso(utc))) + "\n  "
    write_text_atomic(_xml_text(root).replace(_POINTS, points, 1), fname)


# ---------------------------------------------------------------------- GeoJSON
def write_geojson(traj: pd.DataFrame, path: str | os.PathLike, *,
                  sigma: pd.DataFrame | None = None, name: str | None = None) -> None:
    """Write a track as an RFC 7946 GeoJSON ``FeatureCollection`` (one LineString).

    Parameters
    ----------
    traj
        Trajectory or GNSS fix frame.
    path
        Output ``.geojson`` file (replaced atomically).
    sigma
        Optional σ frame: ``properties.sigma_n`` / ``sigma_e`` [m] per position.
    name
        ``properties.name`` (default: the file stem).
    """
    fname = os.fspath(path)
    t, lat, lon, alt = _track(traj, fname)
    sig = sigma_at(sigma, t, fname)
    coords = np.column_stack([np.round(lon, 9), np.round(lat, 9), np.round(alt, 3)]).tolist()
    geometry = ({"type": "Point", "coordinates": coords[0]} if t.size == 1
                else {"type": "LineString", "coordinates": coords})
    props: dict = {"name": name or Path(fname).stem, "t": t.tolist()}
    if traj.attrs.get("time_origin") is not None:
        props["time_origin"] = traj.attrs["time_origin"]
    if sig is not None:
        props["sigma_n"] = np.round(sig[0], 4).tolist()
        props["sigma_e"] = np.round(sig[1], 4).tolist()
    doc = {"type": "FeatureCollection",
           "features": [{"type": "Feature", "geometry": geometry, "properties": props}]}
    write_text_atomic(json.dumps(doc, separators=(",", ":"), allow_nan=False) + "\n", fname)
