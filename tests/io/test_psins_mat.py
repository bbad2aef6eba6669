"""Tests of strapdown.io.psins_mat: PSINS .mat files written here by hand-derived formulas.

The truth is a trajectory given in our conventions (roll 10°, pitch -5°, heading 120°,
NED velocity, FRD increments); the fixture is written in the PSINS layout with the
formulas of the PSINS documentation typed here (att = [pitch, roll, yaw] with yaw =
-heading counter-clockwise, vn = [VE, VN, VU], pos in rad, RFU axes), not with the reader.
"""
import numpy as np
import pytest
from scipy.io import savemat

from strapdown.errors import InputError
from strapdown.io.psins_mat import (
    mat_nb_to_psins_att,
    psins_att_to_mat_nb,
    read_psins_mat,
)
from strapdown.rotation import mat_from_quat, mat_from_rph

D2R = np.pi / 180.0
N = 50


def _truth():
    t = 0.01 * np.arange(1, N + 1)
    roll = np.full(N, 10.0) + 0.1 * np.arange(N) / N
    pitch = np.full(N, -5.0)
    heading = np.full(N, 120.0) - 0.2 * np.arange(N) / N
    lat, lon, alt = np.full(N, 34.2), np.full(N, 108.9), np.full(N, 400.0) + t
    vn, ve, vd = np.full(N, 3.0), np.full(N, -4.0), np.full(N, 0.5)
    rng = np.random.default_rng(1)
    dtheta = 1e-4 * rng.standard_normal((N, 3))
    dv = 1e-3 * rng.standard_normal((N, 3)) + [0.0, 0.0, -0.098]
    return {"t": t, "roll": roll, "pitch": pitch, "heading": heading, "lat": lat, "lon": lon,
            "alt": alt, "VN": vn, "VE": ve, "VD": vd, "dtheta": dtheta, "dv": dv}


def _psins_arrays(tr):
    """Hand conversion to the PSINS layout (documentation formulas)."""
    yaw = -tr["heading"] * D2R
    yaw = np.where(yaw <= -np.pi, yaw + 2 * np.pi, yaw)
    att = np.column_stack((tr["pitch"] * D2R, tr["roll"] * D2R, yaw))
    vel = np.column_stack((tr["VE"], tr["VN"], -tr["VD"]))
    pos = np.column_stack((tr["lat"] * D2R, tr["lon"] * D2R, tr["alt"]))
    avp = np.column_stack((att, vel, pos, tr["t"]))
    # RFU: x right = FRD y, y forward = FRD x, z up = -FRD z
    wm = np.column_stack((tr["dtheta"][:, 1], tr["dtheta"][:, 0], -tr["dtheta"][:, 2]))
    vm = np.column_stack((tr["dv"][:, 1], tr["dv"][:, 0], -tr["dv"][:, 2]))
    imu = np.column_stack((wm, vm, tr["t"]))
    return imu, avp


def _a2mat(pitch, roll, yaw):
    """PSINS a2mat (3-1-2, ENU <- RFU), typed from its documentation."""
    si, sj, sk = np.sin(pitch), np.sin(roll), np.sin(yaw)
    ci, cj, ck = np.cos(pitch), np.cos(roll), np.cos(yaw)
    return np.array([[cj * ck - si * sj * sk, -ci * sk, sj * ck + si * cj * sk],
                     [cj * sk + si * sj * ck, ci * ck, sj * sk - si * cj * ck],
                     [-ci * sj, si, ci * cj]])


def test_attitude_equations_match_psins_a2mat():
    pitch, roll, yaw = -5 * D2R, 10 * D2R, -120 * D2R
    c_enu_rfu = _a2mat(pitch, roll, yaw)
    p = np.array([[0, 1, 0], [1, 0, 0], [0, 0, -1.0]])
    ours = mat_from_rph(10 * D2R, -5 * D2R, 120 * D2R)
    np.testing.assert_allclose(p @ c_enu_rfu @ p, ours, atol=1e-15)
    np.testing.assert_allclose(psins_att_to_mat_nb(pitch, roll, yaw), ours, atol=1e-15)
    # the forward axis (PSINS body y) points to heading 120 deg: east-south-east
    fwd_enu = c_enu_rfu[:, 1]
    assert fwd_enu[0] > 0 and fwd_enu[1] < 0 and fwd_enu[2] < 0     # east, south, nose down
    back = mat_nb_to_psins_att(ours)
    np.testing.assert_allclose(back, (pitch, roll, yaw), atol=1e-14)


@pytest.mark.parametrize("layout", ["top", "struct"])
def test_read_back_known_trajectory(tmp_path, layout):
    tr = _truth()
    imu, avp = _psins_arrays(tr)
    avp0 = avp[0, :9]
    path = tmp_path / "trj.mat"
    if layout == "top":
        savemat(path, {"imu": imu, "avp": avp, "avp0": avp0[:, None]})
    else:
        savemat(path, {"trj": {"imu": imu, "avp": avp, "avp0": avp0, "ts": 0.01}})
    out = read_psins_mat(path)
    assert out.imu.kind == "increments" and out.imu.imu_axes == "RFU"
    np.testing.assert_allclose(out.imu.t, tr["t"], rtol=0, atol=0)
    np.testing.assert_allclose(out.imu.gyro, tr["dtheta"], rtol=0, atol=1e-18)
    np.testing.assert_allclose(out.imu.accel, tr["dv"], rtol=0, atol=1e-18)
    df = out.avp
    assert list(df.index) == list(tr["t"])
    for c in ("lat", "lon", "alt", "VN", "VE", "VD", "roll", "pitch", "heading"):
        np.testing.assert_allclose(df[c].to_numpy(), tr[c], rtol=0, atol=1e-12, err_msg=c)
    q = df[["q_w", "q_x", "q_y", "q_z"]].to_numpy()
    np.testing.assert_allclose(mat_from_quat(q),
                               mat_from_rph(tr["roll"] * D2R, tr["pitch"] * D2R,
                                            tr["heading"] * D2R), atol=1e-12)
    assert out.avp0["heading"] == pytest.approx(120.0, abs=1e-12)
    assert out.avp0["VD"] == pytest.approx(0.5, abs=1e-12)
    prefix = "" if layout == "top" else "trj."
    assert prefix + "imu" in out.variables and prefix + "avp" in out.variables


def test_heading_range_wraps_to_0_360(tmp_path):
    tr = _truth()
    tr["heading"] = np.full(N, 359.5)          # PSINS yaw +0.5 deg (counter-clockwise)
    _, avp = _psins_arrays(tr)
    avp[:, 2] = 0.5 * D2R
    savemat(tmp_path / "a.mat", {"avp": avp})
    out = read_psins_mat(tmp_path / "a.mat")
    assert out.imu is None
    np.testing.assert_allclose(out.avp["heading"], 359.5, atol=1e-12)


def _err(tmp_path, variables, **kw):
    path = tmp_path / "bad.mat"
    savemat(path, variables)
    with pytest.raises(InputError) as exc:
        read_psins_mat(path, **kw)
    text = str(exc.value)
    assert "\n" not in text and str(path) in text
    return text


def test_missing_variable_lists_found_and_suggests(tmp_path):
    imu, _ = _psins_arrays(_truth())
    text = _err(tmp_path, {"imu_data": imu, "gps": np.ones((3, 7))})
    assert "imu_data" in text and "gps" in text and "did you mean 'imu_data'" in text


def test_wrong_shape_and_transposed(tmp_path):
    imu, avp = _psins_arrays(_truth())
    text = _err(tmp_path, {"imu": imu[:, :6]})
    assert "50x6" in text and "n x 7" in text and "column 'imu'" in text
    text = _err(tmp_path, {"imu": imu.T})
    assert "transposed" in text
    text = _err(tmp_path, {"avp": avp[:, :9]})
    assert "n x 10" in text


def test_nan_time_and_latitude(tmp_path):
    imu, avp = _psins_arrays(_truth())
    bad = imu.copy()
    bad[7, 4] = np.nan
    assert "imu(8,5)" in _err(tmp_path, {"imu": bad})
    bad = imu.copy()
    bad[10, 6] = bad[9, 6]
    assert "duplicated time at row 11" in _err(tmp_path, {"imu": bad})
    bad = avp.copy()
    bad[:, 6] = 34.2                            # degrees instead of radians
    assert "degrees instead of radians" in _err(tmp_path, {"avp": bad})


def test_v73_and_not_a_mat_file(tmp_path):
    v73 = tmp_path / "v73.mat"
    head = b"MATLAB 7.3 MAT-file, Platform: GLNXA64, Created on: x HDF5 schema 1.00 ."
    v73.write_bytes(head.ljust(512, b" ") + b"\x89HDF\r\n\x1a\n" + b"\0" * 64)
    with pytest.raises(InputError, match="v7.3.*h5py.*-v7"):
        read_psins_mat(v73)
    text = tmp_path / "x.mat"
    text.write_text("not a mat file\n")
    with pytest.raises(InputError) as exc:
        read_psins_mat(text)
    assert "MAT-file" in str(exc.value) and str(text) in str(exc.value)
    with pytest.raises(InputError, match="file not found"):
        read_psins_mat(tmp_path / "missing.mat")
