"""The smoothed solution at the forward rows: exact at the epochs, the interpolated
correction in between (closed-form: a forward solution with a known linear drift)."""
from __future__ import annotations

import numpy as np
import pandas as pd

from strapdown import rotation as rot
from strapdown.estimation.smoothed_output import smoothed_at_rows


def _frame(t, lat, heading_deg):
    q = rot.quat_from_rph(np.zeros_like(t), np.zeros_like(t), np.radians(heading_deg))
    return pd.DataFrame({"lat": lat, "lon": -76.0 + 0 * t, "alt": 90 + 0 * t, "VN": 1 + 0 * t,
                         "VE": 0 * t, "VD": 0 * t, "q_w": q[:, 0], "q_x": q[:, 1],
                         "q_y": q[:, 2], "q_z": q[:, 3]}, index=pd.Index(t, name="t"))


def test_linear_drift_is_removed_between_epochs():
    t = np.round(np.arange(0, 3.0001, 0.01), 10)
    te = np.array([0.0, 1.0, 2.0, 3.0])
    truth_lat = 44.0 + 1e-6 * t
    # forward: drifts 2e-7 deg and 0.3 deg of heading per second after each update
    since = t - np.floor(t - 1e-12).clip(0)
    since[0] = 0.0
    fwd = _frame(t, truth_lat + 2e-7 * since, 10.0 + 0.3 * since)
    post = _frame(te, 44.0 + 1e-6 * te, 10.0 + 0 * te)
    smooth = _frame(te, 44.0 + 1e-6 * te, 10.0 + 0 * te)
    out = smoothed_at_rows(fwd, post, smooth)
    assert len(out) == len(t)
    assert np.allclose(out["lat"], truth_lat, atol=1e-12)
    assert np.allclose(out["heading"], 10.0, atol=1e-9)
    at = out.loc[te]
    assert np.array_equal(at["lat"].to_numpy(), smooth["lat"].to_numpy())
    # the forward solution has the drift that was removed (the test can fail)
    assert np.abs(fwd["lat"] - truth_lat).max() > 1e-7
