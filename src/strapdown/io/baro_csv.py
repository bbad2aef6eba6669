"""Barometric height CSV files: ``t`` [s], ``alt`` [m] (height of the baro port, on the
datum of the GNSS heights), optional ``sigma_alt`` [m] (> 0); the input of ``strapdown
navigate --baro`` and the ``baro.csv`` written by ``strapdown simulate``."""
from __future__ import annotations

import os

import pandas as pd

from ._csv import read_scalar_series

__all__ = ["read_baro"]


def read_baro(path: str | os.PathLike) -> pd.DataFrame:
    """Read a barometric height CSV with validation.

    Returns
    -------
    pandas.DataFrame
        Index ``t`` [s]; ``alt`` [m] and ``sigma_alt`` [m] if present.

    Raises
    ------
    InputError
        Missing columns, malformed or non-finite cells, non-increasing ``t``, a
        ``sigma_alt <= 0``, a height outside [-1000, 100000] m; each names the
        file, the line and the column.
    """
    return read_scalar_series(path, "alt", "sigma_alt", "m",
                              bounds=(-1000.0, 100000.0, "feet? pressure?"))
