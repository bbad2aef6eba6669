"""KML / GPX / GeoJSON writers, read back with independent parsers (lxml, gpxpy, json)."""
from __future__ import annotations

import datetime as dt
import json
import math

import numpy as np
import pandas as pd
import pytest

from strapdown.errors import InputError
from strapdown.io.geo_export import write_geojson, write_gpx, write_kml

lxml_etree = pytest.importorskip("lxml.etree")
gpxpy = pytest.importorskip("gpxpy")

KML = "{http://www.opengis.net/kml/2.2}"
T0 = 1756402239.749          # 2025-08-28 17:30:39.749 GPST, unix origin (GPS scale)


def track(n=50, t0=T0, origin="unix"):
    t = t0 + 0.25 * np.arange(n)
    df = pd.DataFrame({"lat": 40.0966916 + 1e-5 * np.arange(n) + 1.23456789e-10,
                       "lon": -105.1471665 + 2e-5 * np.sin(np.arange(n)),
                       "alt": 1601.4351 + 0.01 * np.arange(n)},
                      index=pd.Index(t, name="t"))
    df.attrs["time_origin"] = origin
    return df


def test_kml_structure_and_coordinates(tmp_path):
    df = track()
    sigma = pd.DataFrame({"sigma_n": np.full(len(df), 2.0), "sigma_e": np.full(len(df), 1.0)},
                         index=df.index)
    p = tmp_path / "a.kml"
    write_kml(df, p, sigma=sigma, name="walk", max_ellipses=10)
    root = lxml_etree.parse(str(p)).getroot()
    assert root.tag == KML + "kml"
    lines = root.findall(f".//{KML}LineString")
    assert len(lines) == 1
    assert lines[0].findtext(f"{KML}altitudeMode") == "absolute"
    xyz = np.array([[float(v) for v in c.split(",")]
                    for c in lines[0].findtext(f"{KML}coordinates").split()])
    assert xyz.shape == (len(df), 3)
    assert np.allclose(xyz[:, 0], df["lon"], atol=5e-10, rtol=0)    # lon first
    assert np.allclose(xyz[:, 1], df["lat"], atol=5e-10, rtol=0)
    assert np.allclose(xyz[:, 2], df["alt"], atol=5e-4, rtol=0)
    polys = root.findall(f".//{KML}Polygon")
    assert len(polys) == 10
    ring = np.array([[float(v) for v in c.split(",")]
                     for c in polys[0].findtext(f".//{KML}coordinates").split()])
    assert np.array_equal(ring[0], ring[-1])
    # the ellipse's north semi-axis is sigma_n = 2 m: 2 / R_M in latitude
    dlat_m = (ring[:, 1].max() - df["lat"].iloc[0]) * math.pi / 180 * 6.3600e6
    assert dlat_m == pytest.approx(2.0, rel=3e-3)
    assert "sigma_n = 2.000 m" in root.findtext(f".//{KML}Folder/{KML}Placemark/{KML}description")


def test_gpx_read_by_gpxpy(tmp_path):
    df = track()
    p = tmp_path / "a.gpx"
    write_gpx(df, p)
    g = gpxpy.parse(p.read_text())
    pts = g.tracks[0].segments[0].points
    assert len(pts) == len(df)
    assert np.allclose([q.latitude for q in pts], df["lat"], atol=5e-10, rtol=0)
    assert np.allclose([q.longitude for q in pts], df["lon"], atol=5e-10, rtol=0)
    assert np.allclose([q.elevation for q in pts], df["alt"], atol=5e-4, rtol=0)
    # GPST 17:30:39.749 = UTC 17:30:21.749 (18 leap seconds)
    assert pts[0].time == dt.datetime(2025, 8, 28, 17, 30, 21, 749000, tzinfo=dt.timezone.utc)
    assert (pts[1].time - pts[0].time).total_seconds() == pytest.approx(0.25)
    assert g.version == "1.1"


def test_gpx_week_origin_and_relative(tmp_path):
    df = track(5, t0=408639.749, origin="week")
    df.attrs["gps_week"] = 2381
    write_gpx(df, tmp_path / "w.gpx")
    pts = gpxpy.parse((tmp_path / "w.gpx").read_text()).tracks[0].segments[0].points
    assert pts[0].time == dt.datetime(2025, 8, 28, 17, 30, 21, 749000, tzinfo=dt.timezone.utc)
    rel = track(3, t0=10.0, origin=None)
    write_gpx(rel, tmp_path / "r.gpx")
    g = gpxpy.parse((tmp_path / "r.gpx").read_text())
    assert g.tracks[0].segments[0].points[0].time == dt.datetime(1970, 1, 1, 0, 0, 10,
                                                                 tzinfo=dt.timezone.utc)
    assert "relative" in g.description
    write_gpx(rel, tmp_path / "s.gpx", t0_unix=1.0e9)
    g = gpxpy.parse((tmp_path / "s.gpx").read_text())
    assert g.tracks[0].segments[0].points[0].time.timestamp() == pytest.approx(1.0e9 + 10)


def test_geojson_rfc7946(tmp_path):
    df = track()
    df["lon"] += 360.0                                  # [0, 360) input is reduced
    sigma = pd.DataFrame({"dpn": [1.0, 3.0], "dpe": [2.0, 2.0]},
                         index=pd.Index([df.index[0], df.index[-1]], name="t"))
    p = tmp_path / "a.geojson"
    write_geojson(df, p, sigma=sigma)
    doc = json.loads(p.read_text())
    assert doc["type"] == "FeatureCollection" and len(doc["features"]) == 1
    feat = doc["features"][0]
    assert feat["type"] == "Feature" and feat["geometry"]["type"] == "LineString"
    xyz = np.array(feat["geometry"]["coordinates"])
    assert np.all(np.abs(xyz[:, 0]) <= 180) and np.all(np.abs(xyz[:, 1]) <= 90)
    assert np.allclose(xyz[:, 0], df["lon"] - 360.0, atol=5e-10, rtol=0)
    assert np.allclose(xyz[:, 1], df["lat"], atol=5e-10, rtol=0)
    assert np.allclose(xyz[:, 2], df["alt"], atol=5e-4, rtol=0)
    assert feat["properties"]["sigma_n"][0] == 1.0 and feat["properties"]["sigma_n"][-1] == 3.0
    assert feat["properties"]["t"] == df.index.tolist()


def test_missing_column_one_line(tmp_path):
    with pytest.raises(InputError) as e:
        write_kml(track().drop(columns="alt"), tmp_path / "x.kml")
    assert "x.kml" in str(e.value) and "'alt'" in str(e.value) and "\n" not in str(e.value)
    assert not (tmp_path / "x.kml").exists()
