"""Odometer speed CSV files: ``t`` [s], ``speed`` [m/s] (forward, signed), optional
``sigma_speed`` [m/s] (> 0); the input of ``strapdown navigate --odometer``."""
from __future__ import annotations

import os

import numpy as np
import pandas as pd

from ._csv import check_increasing, read_csv_columns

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
    data, table = read_csv_columns(path, ["t", "speed"], ["sigma_speed"],
                                   example_header="t,speed,sigma_speed")
    check_increasing(data["t"], table)
    if "sigma_speed" in data:
        bad = np.flatnonzero(~(data["sigma_speed"] > 0))
        if bad.size:
            raise table.error(f"sigma_speed = {data['sigma_speed'][bad[0]]!r} m/s; expected > 0",
                              row=int(bad[0]), column="sigma_speed")
    cols = {k: v for k, v in data.items() if k != "t"}
    df = pd.DataFrame(cols, index=pd.Index(data["t"], name="t"))
    df.attrs["source"] = str(path)
    return df
