"""Barometric height CSV files: ``t`` [s], ``alt`` [m] (height of the baro port, on the
datum of the GNSS heights), optional ``sigma_alt`` [m] (> 0); the input of ``strapdown
navigate --baro`` and the ``baro.csv`` written by ``strapdown simulate``."""
from __future__ import annotations

import os

import numpy as np
import pandas as pd

from ._csv import check_increasing, read_csv_columns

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
    data, table = read_csv_columns(path, ["t", "alt"], ["sigma_alt"],
                                   example_header="t,alt,sigma_alt")
    check_increasing(data["t"], table)
    bad = np.flatnonzero((data["alt"] < -1000.0) | (data["alt"] > 100000.0))
    if bad.size:
        raise table.error(f"alt = {data['alt'][bad[0]]!r} m is not a plausible height; "
                          "expected metres in [-1000, 100000] (feet? pressure?)",
                          row=int(bad[0]), column="alt")
    if "sigma_alt" in data:
        bad = np.flatnonzero(~(data["sigma_alt"] > 0))
        if bad.size:
            raise table.error(f"sigma_alt = {data['sigma_alt'][bad[0]]!r} m; expected > 0",
                              row=int(bad[0]), column="sigma_alt")
    cols = {k: v for k, v in data.items() if k != "t"}
    df = pd.DataFrame(cols, index=pd.Index(data["t"], name="t"))
    df.attrs["source"] = str(path)
    return df
