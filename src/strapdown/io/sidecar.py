"""Readers of the sidecar files of ``strapdown navigate --gnss``.

``<stem>_innovations.csv`` holds one row per measurement (the ``innovations``
frame of :func:`strapdown.estimation.integration.integrate`): ``t`` [s],
``type`` (``gnss_pos``, ``gnss_vel``, ``baro``, ``zupt``, ``odometer``,
``nhc`` ...), ``row`` (index in its input), ``accepted`` (``True``/``False``),
``nis``, ``threshold``, and per innovation component ``k = 1..3`` ``nu_k``,
``s_k`` (sqrt of the diagonal of S) and ``nnu_k = nu_k / s_k``. A measurement of
dimension ``d < 3`` (barometric height, odometer speed) has no components
``k > d``: those cells are ``nan`` (or empty), meaning "not applicable", and are
read back as NaN. Every other numeric cell must be finite; NaN in IMU and GNSS
inputs stays an error (:func:`strapdown.io._csv.read_csv_columns`).
"""
from __future__ import annotations

import os

import numpy as np
import pandas as pd

from ._csv import read_csv_columns

__all__ = ["INNOVATION_COLUMNS", "read_innovations"]

_COMPONENTS = [f"{p}_{k}" for p in ("nu", "s", "nnu") for k in (1, 2, 3)]
#: Columns of an innovations sidecar, in the order written.
INNOVATION_COLUMNS = (["t", "type", "row", "accepted", "nis", "threshold"]
                      + _COMPONENTS)


def read_innovations(path: str | os.PathLike) -> pd.DataFrame:
    """Read ``<stem>_innovations.csv`` back (the frame the navigator wrote).

    Returns
    -------
    pandas.DataFrame
        Columns :data:`INNOVATION_COLUMNS` (those present): ``t``, ``nis``,
        ``threshold`` and the components as float64 (NaN where a component
        does not apply), ``row`` as int64, ``accepted`` as bool, ``type`` as
        str.

    Raises
    ------
    InputError
        A missing column, a non-numeric or infinite cell, NaN in ``t``,
        ``row``, ``nis`` or ``threshold``, an ``accepted`` cell that is not
        ``True``/``False``; each names the file, the line and the column.
    """
    comps_needed = ["nu_1", "s_1", "nnu_1"]
    data, table = read_csv_columns(path, ["t", "row", "nis", "threshold"] + comps_needed,
                                   [c for c in _COMPONENTS if c not in comps_needed],
                                   min_rows=0, not_applicable=_COMPONENTS)
    table.require(["type", "accepted"])
    text = table.read([], ["type", "accepted"])
    key = np.char.lower(np.char.strip(np.asarray(text["accepted"]).astype(str)))
    accepted = np.isin(key, ("true", "1"))
    bad = ~(accepted | np.isin(key, ("false", "0")))
    if bad.any():
        r = int(np.argmax(bad))
        raise table.error(f"not a truth value: '{table.cell(r, 'accepted')}'; expected True "
                          "or False", row=r, column="accepted")
    out = {"t": data["t"], "type": text["type"].astype(str),
           "row": data["row"].astype(np.int64), "accepted": accepted,
           "nis": data["nis"], "threshold": data["threshold"]}
    out.update({c: data[c] for c in INNOVATION_COLUMNS if c in data and c not in out})
    return pd.DataFrame(out)
