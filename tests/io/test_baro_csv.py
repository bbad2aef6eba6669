"""Barometric height CSV: values read as written, implausible heights and sigma named."""
from __future__ import annotations

import numpy as np
import pytest

from strapdown.errors import InputError
from strapdown.io.baro_csv import read_baro


def test_read_and_errors(tmp_path):
    p = tmp_path / "baro.csv"
    p.write_text("t,alt,sigma_alt\n0.0,90.5,0.5\n0.1,90.25,0.5\n")
    df = read_baro(p)
    assert np.array_equal(df.index, [0.0, 0.1]) and np.array_equal(df["alt"], [90.5, 90.25])
    p.write_text("t,alt,sigma_alt\n0.0,90.5,0.5\n0.1,101325,0.5\n")
    with pytest.raises(InputError, match=r"baro.csv, line 3, column 'alt': .*pressure\?"):
        read_baro(p)
    p.write_text("t,alt,sigma_alt\n0.0,90.5,0\n")
    with pytest.raises(InputError, match=r"line 2, column 'sigma_alt': .*expected > 0"):
        read_baro(p)
    p.write_text("t,alt\n0.1,90.5\n0.1,90.6\n")
    with pytest.raises(InputError, match=r"line 3, column 't'"):
        read_baro(p)
