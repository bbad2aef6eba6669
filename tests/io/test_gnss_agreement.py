"""The walk's three GNSS records of one receiver solution agree to their printed precision.

``gnss_1730_sf.pos`` (RTKLIB text: lat/lon to 1e-7 deg, MSL height to 1 mm, tags 1 ms before
NAV-PVT), NAV-PVT (1e-7 deg, mm, tags on iTOW) and the NMEA GGA inside the same UBX stream
(lat/lon to 1e-7 arc-minute, MSL height and geoid separation to 1 mm, UTC tags on the 0.25 s
epochs). Truth here is each format's own printed quantum, computed in metres.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pyubx2", reason="pyubx2 not installed (extra 'ubx')")

from strapdown.io.nmea import read_nmea
from strapdown.io.rtklib_pos import read_rtklib_pos
from strapdown.io.ubx import read_ubx_pvt

ROOT = Path(__file__).resolve().parents[2]
WALK = ROOT.parent / "shared" / "data" / "rtklib-walk"
pytestmark = pytest.mark.skipif(not (WALK / "gnss_1730.ubx").is_file()
                                or not (WALK / "gnss_1730_sf.pos").is_file(),
                                reason=f"rtklib-walk data set not found at {WALK}")

R_EARTH = 6378137.0                       # metres per radian, rounded up: a safe bound
LAT = math.radians(40.0967)


@pytest.fixture(scope="module")
def walk():
    return (read_rtklib_pos(WALK / "gnss_1730_sf.pos"), read_ubx_pvt(WALK / "gnss_1730.ubx"),
            read_nmea(WALK / "gnss_1730.ubx"))


def half_quantum_m(step_deg):
    """Half a printed step of latitude / longitude, in metres (north, east)."""
    q = math.radians(step_deg) * R_EARTH / 2.0
    return q, q * math.cos(LAT)


def test_same_epochs(walk):
    pos, pvt, nmea = walk
    assert len(pos) == len(pvt) == len(nmea) == 536
    # NMEA UTC tags + 18 s leap seconds land exactly on the NAV-PVT iTOW epochs
    assert np.allclose(nmea.index - pvt.index, 0.0, rtol=0, atol=1e-6)
    # the .pos tags are 1 ms earlier, as the data show
    assert np.allclose(pvt.index - pos.index, 0.001, rtol=0, atol=1e-6)
    # same solution type at every epoch: GGA 4/5 = carrSoln 2/1 = Q 1/2
    assert np.array_equal(nmea["quality"] == 4, pvt["carrSoln"] == 2)
    assert np.array_equal(nmea["quality"] == 4, pos["Q"] == 1)


def test_positions_agree_to_printed_precision(walk):
    pos, pvt, nmea = walk
    qn, qe = half_quantum_m(1e-7)                 # .pos and NAV-PVT: 1e-7 deg
    nq_n, nq_e = half_quantum_m(1e-7 / 60.0)      # NMEA: 1e-7 arc-minute
    m_per_deg_n = math.radians(1.0) * R_EARTH
    m_per_deg_e = m_per_deg_n * math.cos(LAT)
    dn = np.abs(nmea["lat"].to_numpy() - pvt["lat"].to_numpy()) * m_per_deg_n
    de = np.abs(nmea["lon"].to_numpy() - pvt["lon"].to_numpy()) * m_per_deg_e
    assert dn.max() <= qn + nq_n and de.max() <= qe + nq_e
    # the coarser quantum (5.6 mm north, 4.3 mm east) is actually reached: not a trivial test
    assert dn.max() > 0.5 * qn
    assert np.array_equal(pos["lat"].to_numpy(), pvt["lat"].to_numpy())
    assert np.array_equal(pos["lon"].to_numpy(), pvt["lon"].to_numpy())


def test_heights_like_with_like(walk):
    pos, pvt, nmea = walk
    # MSL: .pos height = NAV-PVT hMSL = GGA altitude (all printed to 1 mm)
    assert np.allclose(nmea["alt_msl"], pvt["alt_msl"], rtol=0, atol=0.5e-3 + 1e-9)
    assert np.allclose(pos["alt"], pvt["alt_msl"], rtol=0, atol=0.5e-3 + 1e-9)
    # ellipsoidal: GGA altitude + geoid separation (two 1 mm roundings) = NAV-PVT height (1 mm)
    assert np.allclose(nmea["alt"], pvt["alt"], rtol=0, atol=1.5e-3 + 1e-9)
    assert np.allclose(nmea["geoid_sep"], -21.387)


def test_speed(walk):
    _, pvt, nmea = walk
    # RMC speed in knots to 1e-3 (0.26 mm/s half step) against |(velN, velE)| of mm/s components
    assert np.allclose(nmea["ground_speed"], np.hypot(pvt["VN"], pvt["VE"]), rtol=0,
                       atol=0.5e-3 * 1852 / 3600 + 1e-3)
