"""Tests of strapdown.io.navego_mat on NaveGo structs written here from NaveGo's documentation.

The reference DCM is built with NaveGo's ``euler2dcm`` (C3 C2 C1, typed from its source
documentation, Titterton & Weston eq. 3.47) and stored by columns as ``DCMnb``; the
radii for the rad -> m σ conversion are typed here from the WGS-84 constants.
"""
import numpy as np
import pytest
from scipy.io import savemat

from strapdown.errors import InputError
from strapdown.io.navego_mat import read_navego_mat
from strapdown.rotation import mat_from_quat

D2R = np.pi / 180.0
N = 40


def _euler2dcm(roll, pitch, yaw):
    """NaveGo euler2dcm: nav-to-body DCM C^b_n."""
    c1 = np.array([[np.cos(yaw), np.sin(yaw), 0], [-np.sin(yaw), np.cos(yaw), 0], [0, 0, 1]])
    c2 = np.array([[np.cos(pitch), 0, -np.sin(pitch)], [0, 1, 0],
                   [np.sin(pitch), 0, np.cos(pitch)]])
    c3 = np.array([[1, 0, 0], [0, np.cos(roll), np.sin(roll)],
                   [0, -np.sin(roll), np.cos(roll)]])
    return c3 @ (c2 @ c1)


def _ref():
    t = 0.1 * np.arange(N)
    roll = (10.0 + 0.05 * np.arange(N)) * D2R
    pitch = np.full(N, -5.0) * D2R
    yaw = np.full(N, 120.0) * D2R
    yaw[-5:] = -170.0 * D2R                   # NaveGo yaw in (-pi, pi]
    dcm = np.array([_euler2dcm(r, p, y).flatten(order="F") for r, p, y in zip(roll, pitch, yaw)])
    return {"t": t[:, None], "lat": np.full((N, 1), -32.9 * D2R),
            "lon": np.full((N, 1), -60.7 * D2R), "h": np.full((N, 1), 30.0) + t[:, None],
            "vel": np.column_stack((np.full(N, 3.0), np.full(N, -4.0), np.full(N, 0.5))),
            "roll": roll[:, None], "pitch": pitch[:, None], "yaw": yaw[:, None], "DCMnb": dcm,
            "freq": 10.0}


def _imu(seed):
    rng = np.random.default_rng(seed)
    t = 0.01 * np.arange(200)
    return {"t": t[:, None], "fb": rng.standard_normal((200, 3)) + [0, 0, -9.8],
            "wb": 0.01 * rng.standard_normal((200, 3)), "arw": 2 * np.ones((1, 3)),
            "gb_corr": 100 * np.ones((1, 3)), "freq": 100.0}


def _gnss():
    t = np.arange(5.0)
    return {"t": t[:, None], "lat": np.full((5, 1), -32.9 * D2R),
            "lon": np.full((5, 1), -60.7 * D2R) + 1e-7 * t[:, None],
            "h": np.full((5, 1), 30.0), "vel": np.tile([1.0, 2.0, -0.1], (5, 1)),
            "stdm": np.array([[5.0, 6.0, 10.0]]), "stdv": 0.05 * np.ones((1, 3)),
            "larm": np.array([[0.1], [-0.2], [-0.9]]), "freq": 1.0, "eps": 1e-3}


def _expected_heading(yaw):
    return np.mod(np.degrees(yaw), 360.0)


def test_read_structs(tmp_path):
    ref, imu1, imu2, gnss = _ref(), _imu(1), _imu(2), _gnss()
    path = tmp_path / "navego.mat"
    savemat(path, {"ref": ref, "imu1": imu1, "imu2": imu2, "gnss": gnss, "note": "x"})
    out = read_navego_mat(path)
    assert set(out.imus) == {"imu1", "imu2"} and out.imu is out.imus["imu1"]
    assert out.imu.kind == "rates"
    np.testing.assert_array_equal(out.imus["imu2"].accel, imu2["fb"])
    np.testing.assert_array_equal(out.imus["imu2"].gyro, imu2["wb"])
    np.testing.assert_array_equal(out.imu.t, imu1["t"][:, 0])

    df = out.ref
    np.testing.assert_allclose(df["lat"], -32.9, atol=1e-12)
    np.testing.assert_allclose(df["lon"], -60.7, atol=1e-12)
    np.testing.assert_allclose(df[["VN", "VE", "VD"]].to_numpy(), ref["vel"], atol=0)
    np.testing.assert_allclose(df["roll"], np.degrees(ref["roll"][:, 0]), atol=1e-12)
    np.testing.assert_allclose(df["pitch"], -5.0, atol=1e-12)
    np.testing.assert_allclose(df["heading"], _expected_heading(ref["yaw"][:, 0]), atol=1e-12)
    assert df["heading"].iloc[-1] == pytest.approx(190.0, abs=1e-12)
    # the quaternion is the transpose of NaveGo's nav-to-body DCM
    c_nb = np.array([_euler2dcm(r, p, y) for r, p, y in
                     zip(ref["roll"][:, 0], ref["pitch"][:, 0], ref["yaw"][:, 0])])
    q = df[["q_w", "q_x", "q_y", "q_z"]].to_numpy()
    np.testing.assert_allclose(mat_from_quat(q), np.transpose(c_nb, (0, 2, 1)), atol=1e-12)

    g = out.gnss
    np.testing.assert_allclose(g[["sigma_n", "sigma_e", "sigma_d"]].to_numpy(),
                               np.tile([5.0, 6.0, 10.0], (5, 1)))
    np.testing.assert_allclose(g[["VN", "VE", "VD"]].to_numpy(), gnss["vel"])
    np.testing.assert_allclose(g["sigma_vd"], 0.05)
    assert g.attrs["lever_arm"] == (0.1, -0.2, -0.9)
    assert not g["stale"].any()


def test_dcm_only_reference_and_navigation_result(tmp_path):
    ref = _ref()
    only_dcm = {k: v for k, v in ref.items() if k not in ("roll", "pitch", "yaw")}
    savemat(tmp_path / "r.mat", {"nav1_e": only_dcm})
    out = read_navego_mat(tmp_path / "r.mat")
    assert out.imu is None and out.gnss is None and list(out.trajectories) == ["nav1_e"]
    np.testing.assert_allclose(out.ref["roll"], np.degrees(ref["roll"][:, 0]), atol=1e-12)
    np.testing.assert_allclose(out.ref["heading"], _expected_heading(ref["yaw"][:, 0]),
                               atol=1e-12)


def test_gnss_sigma_in_radians(tmp_path):
    gnss = _gnss()
    del gnss["stdm"]
    lat, h = -32.9 * D2R, 30.0
    a, e2 = 6378137.0, 6.69437999014e-3
    r_m = a * (1 - e2) / (1 - e2 * np.sin(lat) ** 2) ** 1.5
    r_n = a / np.sqrt(1 - e2 * np.sin(lat) ** 2)
    gnss["std"] = np.array([[5.0 / (r_m + h), 6.0 / ((r_n + h) * np.cos(lat)), 10.0]])
    savemat(tmp_path / "g.mat", {"gnss_planetary": gnss})
    g = read_navego_mat(tmp_path / "g.mat").gnss
    np.testing.assert_allclose(g[["sigma_n", "sigma_e", "sigma_d"]].to_numpy()[0],
                               [5.0, 6.0, 10.0], rtol=1e-9)


def _err(tmp_path, variables):
    path = tmp_path / "bad.mat"
    savemat(path, variables)
    with pytest.raises(InputError) as exc:
        read_navego_mat(path)
    text = str(exc.value)
    assert "\n" not in text and str(path) in text
    return text


def test_errors(tmp_path):
    text = _err(tmp_path, {"data": np.ones((3, 3)), "s": {"a": 1.0}})
    assert "no NaveGo struct" in text and "data (float64 3x3)" in text and "s (struct" in text
    imu = _imu(1)
    imu["fb"] = imu["fb"][:, :2]
    assert "column 'imu1.fb'" in _err(tmp_path, {"imu1": imu})
    imu = _imu(1)
    imu["wb"] = imu["wb"][:-1]
    assert "199 rows; expected 200" in _err(tmp_path, {"imu1": imu})
    imu = _imu(1)
    imu["wb"][3, 1] = np.nan
    assert "imu1.wb(4,2) is nan" in _err(tmp_path, {"imu1": imu})
    gnss = _gnss()
    gnss["lat"] = np.full((5, 1), -32.9)
    assert "degrees instead of radians" in _err(tmp_path, {"gnss": gnss})
    ref = _ref()
    ref["t"][5] = ref["t"][4]
    assert "column 'ref.t'" in _err(tmp_path, {"ref": ref})
    ref = _ref()
    del ref["vel"]
    assert "no field 'vel'" in _err(tmp_path, {"ref": ref})
