"""The analytic alignment error model (thesis eq. 2.38) and Fig. 2.14, against the closed
form of a level body with equal sensor errors on all axes (:mod:`strapdown.alignment.error_model`).

The Monte Carlo check of the same model through the alignment itself is in
``test_alignment_analytic.py``.
"""
from __future__ import annotations

import math

import numpy as np

from strapdown.alignment.error_model import alignment_errors
from strapdown.alignment.fig_2_14 import fig_2_14_data

DEG_H = math.radians(1.0) / 3600
G0 = 9.80665


def test_level_formula_matches_thesis_238_shape():
    """Level body, equal errors on all axes: heading error
    -(sin psi + cos psi) dw/(u cos lat) + tan(lat)(sin psi + cos psi) dg/g, zero at
    psi0 = -45 and 135 deg (thesis Fig. 2.14 d)."""
    lat = math.radians(50.0)
    psi = np.radians(np.arange(-180, 181, 5.0))
    dw, dg = 0.01 * DEG_H, 1e-4 * G0
    e = alignment_errors(lat, psi, dg, dw, g=G0)
    wn = 7.292115e-5 * math.cos(lat)
    expect = (-(np.sin(psi) + np.cos(psi)) * dw / wn
              + math.tan(lat) * (np.sin(psi) + np.cos(psi)) * dg / G0)
    assert np.allclose(e["heading"], expect, rtol=1e-9, atol=1e-15)
    assert np.allclose(e["pitch"], dg / G0) and np.allclose(e["roll"], -dg / G0)
    d = fig_2_14_data()["d"]
    small = d.loc[d["heading"].abs() < 1e-9 + d["heading"].abs().min() * 1.0001, "heading_deg"]
    assert sorted(np.round(small.to_numpy())) == [-45.0, 135.0]
    # magnitude at psi0 = 0 deg: 0.01 deg/h / (u cos 50) ~ 3.6 arcmin minus the accel part
    d0 = fig_2_14_data()["d"].set_index("heading_deg").loc[0.0, "heading"]
    assert -3.6 < d0 < -3.0
