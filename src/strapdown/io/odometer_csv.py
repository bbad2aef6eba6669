"""Odometer speed CSV files: ``t`` [s], ``speed`` [m/s] (forward, signed), optional
``sigma_speed`` [m/s] (> 0); the input of ``strapdown navigate --odometer``."""
from __future__ import annotations

import os

import pandas as pd

from ._csv import read_scalar_series

__all__ = ["read_odometer"]


def read_odometer(path: str | os.PathLike) -> pd.DataFrame:
    """Read an odometer CSV with validation.

    Returns
    -------
    pandas.DataFrame
        Index ``t`` [s]; ``speed`` [m/s] and ``sigma_speed`` if present.

    Raises
    ------
    InputError
        Missing columns, malformed or non-finite cells, non-increasing ``t``, a
        ``sigma_speed <= 0``; each names the file, the line and the column.
    """
    return read_scalar_series(path, "speed", "sigma_speed", "m/s")
