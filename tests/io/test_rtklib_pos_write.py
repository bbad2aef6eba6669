"""RTKLIB .pos writer: round trip through read_rtklib_pos to the printed precision."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from strapdown.errors import InputError
from strapdown.io.rtklib_pos import read_rtklib_pos
from strapdown.io.rtklib_pos_write import POS_HEADER, write_rtklib_pos

T0 = 1756402239.749          # 2025/08/28 17:30:39.749 GPST (unix origin, GPS scale)


def frame(n=40, seed=0):
    rng = np.random.default_rng(seed)
    t = T0 + 0.1 * np.arange(n) + rng.uniform(-2e-5, 2e-5, n)   # sub-ms jitter is rounded
    df = pd.DataFrame({"lat": 40.0966916 + rng.normal(0, 1e-4, n),
                       "lon": -105.1471665 + rng.normal(0, 1e-4, n),
                       "alt": 1601.4350 + rng.normal(0, 1, n),
                       "VN": rng.normal(0, 2, n), "VE": rng.normal(0, 2, n),
                       "VD": rng.normal(0, 0.5, n)}, index=pd.Index(t, name="t"))
    df.attrs["time_origin"] = "unix"
    return df


def test_round_trip_with_velocity_and_sigma(tmp_path):
    df = frame()
    sigma = pd.DataFrame({"pos_n": np.linspace(0.5, 1.5, len(df)), "pos_e": 0.7, "pos_d": 2.0,
                          "vel_n": 0.05, "vel_e": 0.06, "vel_d": 0.07}, index=df.index)
    p = tmp_path / "ins.pos"
    write_rtklib_pos(df, p, sigma=sigma)
    text = p.read_text()
    assert POS_HEADER in text and "2025/08/28 17:30:39.749" in text
    back = read_rtklib_pos(p)
    assert len(back) == len(df)
    assert np.allclose(back.index, np.round(df.index.to_numpy() * 1e3) / 1e3, atol=2e-7, rtol=0)
    assert np.abs(back.index - df.index).max() <= 5e-4 + 1e-6
    for c, tol in (("lat", 5e-10), ("lon", 5e-10), ("alt", 5e-5), ("VN", 5e-6), ("VE", 5e-6),
                   ("VD", 5e-6)):
        assert np.abs(back[c].to_numpy() - df[c].to_numpy()).max() <= tol * (1 + 1e-6), c
    assert np.allclose(back["sigma_n"], sigma["pos_n"], atol=5e-5, rtol=0)
    assert np.all(back["sigma_d"] == 2.0) and np.all(back["sigma_vd"] == 0.07)
    assert set(back["Q"]) == {5} and back.attrs["gps_week"] == 2381


def test_week_origin_quality_and_gnss_frame(tmp_path):
    df = frame(5).drop(columns=["VN", "VE", "VD"])
    df.index = df.index - (315964800.0 + 2381 * 604800.0)
    df.attrs.update(time_origin="week", gps_week=2381)
    df["sigma_n"], df["sigma_e"], df["sigma_d"] = 1.0, 2.0, 3.0
    df["ns"] = 12
    p = tmp_path / "w.pos"
    write_rtklib_pos(df, p, quality=[1, 2, 1, 2, 6])
    back = read_rtklib_pos(p, time_origin="week")
    assert np.allclose(back.index, df.index, atol=6e-4, rtol=0)
    assert list(back["Q"]) == [1, 2, 1, 2, 6] and list(back["ns"]) == [12] * 5
    assert "VN" not in back and np.all(back["sigma_e"] == 2.0)
    # the frame read back is written again identically (Q column kept)
    write_rtklib_pos(back, tmp_path / "w2.pos")
    body = [s for s in p.read_text().splitlines() if not s.startswith("%")]
    body2 = [s for s in (tmp_path / "w2.pos").read_text().splitlines() if not s.startswith("%")]
    assert body == body2


def test_no_60_seconds(tmp_path):
    df = pd.DataFrame({"lat": [1.0, 1.0], "lon": [2.0, 2.0], "alt": [0.0, 0.0]},
                      index=pd.Index([T0 + 0.2506 - 0.0001, T0 + 20.2509996], name="t"))
    write_rtklib_pos(df, tmp_path / "r.pos")
    assert ":60.000" not in (tmp_path / "r.pos").read_text()
    assert "17:31:00.000" in (tmp_path / "r.pos").read_text()


def test_errors_one_line(tmp_path):
    df = frame(3)
    for kwargs, match in (({"quality": 7}, "quality"), ({"time_origin": "week"}, "gps_week")):
        df2 = df.copy()
        df2.attrs = {}
        with pytest.raises(InputError, match=match) as e:
            write_rtklib_pos(df2, tmp_path / "x.pos", **kwargs)
        assert "x.pos" in str(e.value) and "\n" not in str(e.value)
    dup = frame(3)
    dup.index = [T0, T0 + 1e-4, T0 + 1]
    with pytest.raises(InputError, match="1 ms"):
        write_rtklib_pos(dup, tmp_path / "x.pos")
    assert not (tmp_path / "x.pos").exists()
