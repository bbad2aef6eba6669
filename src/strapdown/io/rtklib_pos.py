"""RTKLIB ``.pos`` solution files -> the GNSS fix frame of :mod:`strapdown.io.gnss_csv`.

Format (RTKLIB 2.4 ``outsol``, the text written by RNX2RTKP / RTKPOST / RTKNAVI;
Takasu, *RTKLIB ver. 2.4.2 Manual*, appendix B.2 "solution file"): header lines
start with ``%``; the last header line that names the columns (``%  GPST
latitude(deg) longitude(deg) height(m) Q ns sdn(m) ...``) sets the layout of
the rows, one epoch per line, fields separated by blanks (or commas).

Geodetic layout (``latitude(deg)`` or ``latitude(d'")``):

=================================  ==========  ===================================
field                              unit        column of the returned frame
=================================  ==========  ===================================
time: ``yyyy/mm/dd hh:mm:ss.sss``  see *Time*  index ``t`` [s] (see *Time*)
or ``week tow`` (GPS week, s)
``latitude(deg)``, ``longitude``   deg         ``lat``, ``lon``
(or ``ddd mm ss.sss``: 3 fields
each, sign on the degrees)
``height(m)``                      m           ``alt`` (as in the file, see below)
``Q``                              --          ``Q`` (1 fix, 2 float, 3 SBAS,
                                               4 DGPS, 5 single, 6 PPP)
``ns``                             --          ``ns`` (number of satellites)
``sdn, sde, sdu``                  m           ``sigma_n, sigma_e, sigma_d``
``sdne, sdeu, sdun``               m           ``sdne, sdeu, sdun`` (RTKLIB's signed
                                               square roots of the covariances)
``age(s)``, ``ratio``              s, --       ``age``, ``ratio``
``vn, ve, vu`` (optional)          m/s         ``VN, VE`` and ``VD = -vu``
``sdvn, sdve, sdvu`` (optional)    m/s         ``sigma_vn, sigma_ve, sigma_vd``
``sdvne, sdveu, sdvun``            m/s         ``sdvne, sdveu, sdvun``
=================================  ==========  ===================================

ECEF layout (``x-ecef(m) y-ecef(m) z-ecef(m) Q ns sdx(m) sdy(m) sdz(m)
sdxy(m) sdyz(m) sdzx(m) age(s) ratio`` and optionally ``vx(m/s) vy vz sdvx
sdvy sdvz sdvxy sdvyz sdvzx``): the position is converted to geodetic
``lat, lon, alt`` (WGS-84 ellipsoidal height) by
:func:`strapdown.earth.ecef_to_lla`; the covariance is rebuilt from RTKLIB's
signed square roots (``C_xy = sign(sdxy) sdxy^2``) and rotated to NED,

.. math:: C^n = (C^e_n)^T\\, C^e\\, C^e_n

with :math:`C^e_n` = :func:`strapdown.earth.mat_en` (NED -> ECEF, Groves 2nd
ed., eq. 2.150; a covariance transforms as ``P' = R P R^T``), giving
``sigma_n, sigma_e, sigma_d`` and ``sdne, sdeu, sdun`` in RTKLIB's ENU
signed-square-root convention; the velocity likewise, ``v^n = (C^e_n)^T v^e``.
The ECEF columns are kept as ``x_ecef, y_ecef, z_ecef`` (and ``vx_ecef`` ...);
``attrs["layout"]`` is ``"ecef"``. Baseline layouts (``e-baseline`` ...) raise
an :class:`InputError` saying so.

Time
----
The time system is taken from the column header: ``GPST``, ``UTC`` or
``JST`` (= UTC + 9 h). UTC and JST dates are moved to the GPS time scale
with the leap-second table of :mod:`strapdown.io.timescale` (GPS - UTC = 18 s
since 2017), applied at each epoch's own UTC time (a file across a leap
second stays continuous). The ``week tow`` form exists only for GPST.
``time_origin`` chooses the origin of ``t`` (all on the GPS time scale, no
leap seconds):

``"unix"`` (default)
    seconds since 1970-01-01 00:00:00 counted on the GPS scale -- the
    convention of RTKLIB's time-tag files and of ``imu_1730_sf.csv`` of the
    walk data set, so that these fixes and an IMU log read with
    :func:`strapdown.io.rtklib_imu.read_rtklib_imu` share one time axis;
``"gps"``
    seconds since the GPS epoch 1980-01-06 00:00:00;
``"week"``
    seconds of the GPS week of the first epoch (the Kingston data use GPS
    seconds of week); an epoch in the next week continues past 604800 s.

Quality
-------
``quality`` selects epochs by ``Q`` and rescales the position σ:

``None`` (default)
    every epoch, σ as written;
a collection of flags, e.g. ``{1}``
    only those epochs, σ as written;
``"default"``
    :data:`DEFAULT_QUALITY`: every flag, ``σ' = max(scale σ, floor)``;
a mapping ``{Q: (scale, floor_horizontal, floor_vertical)}``
    only the flags listed, each scaled and floored as given [-, m, m].

RTKLIB's ``sdn/sde/sdu`` come from the least-squares / Kalman covariance and
are known to be optimistic for float and single solutions (in the walk data
the float epochs carry the same 1 cm as the fixed ones). :data:`DEFAULT_QUALITY`
is this package's engineering assumption, not an RTKLIB value: fix ×1 with
1 cm / 2 cm floors; float ×3, 10 cm / 20 cm; SBAS and DGPS ×2, 0.5 m / 1 m;
single ×3, 1.5 m / 3 m; PPP ×2, 10 cm / 20 cm. With a mapping and no σ
columns in the file, the floors become the σ. Velocity σ are not changed.

``df.attrs``: ``source``, ``time_origin``, ``time_system``, ``gps_week`` (of
the first epoch), ``t0_unix`` (the first epoch, unix origin), ``n_by_q``
(epochs per quality flag in the file), ``height`` (the header text of the
height column), ``layout`` (``"llh"`` or ``"ecef"``), ``angle_format``
(``"deg"`` or ``"dms"``), ``leap_seconds`` (GPS - UTC applied, s; 0 for GPST),
``quality`` (the mapping applied, or the kept flags, or ``None``),
``dropped_by_q`` (epochs dropped per flag) and ``sigma_source`` (``"file"``,
``"file, rescaled by quality"``, ``"quality floors"`` or ``None``).

Height
------
RTKLIB writes the ellipsoidal height unless its output option "height" is
set to geodetic; the file does not always say which. In the walk data set
(``rtklib-walk/gnss_1730_sf.pos``) the heights equal, to the millimetre, the
*mean-sea-level* height ``hMSL`` of the receiver's NAV-PVT at every epoch
(and are 21.39 m above its ellipsoidal ``height``); the positions too are the
receiver's own RTK solution (identical lat/lon at all 536 epochs, time tags
1 ms apart). ``alt`` is returned as written; convert with a geoid
undulation where it matters. (ECEF files are always ellipsoidal.)

Errors
------
Every problem is an :class:`~strapdown.errors.InputError` naming the file,
the line and the column: missing column header, a row with too few or too
many fields (``truncated line``), a non-numeric field, a malformed date or
time, a quality flag outside 1..6, latitude outside [-90, 90], time not
strictly increasing (naming the previous line), no epoch left after the
quality selection.
"""
from __future__ import annotations

import math
import os
import re
from collections.abc import Collection, Mapping

import numpy as np
import pandas as pd

from strapdown.errors import InputError
from strapdown.io.files import read_bytes
from strapdown.io.timescale import (
    GPS_EPOCH_UNIX,
    TIME_ORIGINS,
    WEEK_SECONDS,
    gps_minus_utc,
)

__all__ = [
    "DEFAULT_QUALITY",
    "GPS_EPOCH_UNIX",
    "TIME_ORIGINS",
    "WEEK_SECONDS",
    "gps_time_from_unix",
    "read_rtklib_pos",
]

#: Default σ rescaling by quality flag: ``Q -> (scale, floor_horizontal [m],
#: floor_vertical [m])``; ``σ' = max(scale σ, floor)`` (module notes, *Quality*).
DEFAULT_QUALITY: dict[int, tuple[float, float, float]] = {
    1: (1.0, 0.01, 0.02),    # fix
    2: (3.0, 0.10, 0.20),    # float
    3: (2.0, 0.50, 1.00),    # SBAS
    4: (2.0, 0.50, 1.00),    # DGPS
    5: (3.0, 1.50, 3.00),    # single
    6: (2.0, 0.10, 0.20),    # PPP
}

# header token (lower-case, without the unit) -> output column
_FIELDS = {
    "latitude": "lat", "longitude": "lon", "height": "alt", "q": "Q", "ns": "ns",
    "sdn": "sigma_n", "sde": "sigma_e", "sdu": "sigma_d", "sdne": "sdne", "sdeu": "sdeu",
    "sdun": "sdun", "age": "age", "ratio": "ratio", "vn": "VN", "ve": "VE", "vu": "vu",
    "sdvn": "sigma_vn", "sdve": "sigma_ve", "sdvu": "sigma_vd", "sdvne": "sdvne",
    "sdveu": "sdveu", "sdvun": "sdvun",
    # ECEF layout
    "x-ecef": "x_ecef", "y-ecef": "y_ecef", "z-ecef": "z_ecef", "sdx": "sdx", "sdy": "sdy",
    "sdz": "sdz", "sdxy": "sdxy", "sdyz": "sdyz", "sdzx": "sdzx",
    "vx": "vx_ecef", "vy": "vy_ecef", "vz": "vz_ecef", "vx-ecef": "vx_ecef",
    "vy-ecef": "vy_ecef", "vz-ecef": "vz_ecef", "sdvx": "sdvx", "sdvy": "sdvy",
    "sdvz": "sdvz", "sdvxy": "sdvxy", "sdvyz": "sdvyz", "sdvzx": "sdvzx",
}
_REQUIRED = ("lat", "lon", "alt")
_REQUIRED_ECEF = ("x_ecef", "y_ecef", "z_ecef")
_BASELINE = ("e-baseline", "n-baseline", "u-baseline")
_TIME_SYSTEMS = ("GPST", "UTC", "JST")
#: hours from UTC of each time system's date/time (GPST handled by leap seconds)
_ZONE_HOURS = {"UTC": 0.0, "JST": 9.0}
_DATE = re.compile(r"^(\d{4})/(\d{1,2})/(\d{1,2})$")
_CLOCK = re.compile(r"^(\d{1,2}):(\d{1,2}):(\d{1,2}(?:\.\d*)?)$")


def gps_time_from_unix(t_unix: np.ndarray | float, time_origin: str,
                       fraction: np.ndarray | float = 0.0) -> tuple[np.ndarray, int]:
    """Convert unix-origin GPS-scale seconds to ``time_origin``.

    Parameters
    ----------
    t_unix
        Seconds since 1970-01-01 on the GPS scale (whole seconds if
        ``fraction`` is given: the origin is subtracted before the fraction is
        added, so that ``"week"`` times keep their sub-microsecond digits).
    time_origin
        ``"unix"``, ``"gps"`` or ``"week"`` (module notes).
    fraction
        Fractional seconds to add.

    Returns
    -------
    (t, week)
        Times in the chosen origin and the GPS week of the first value.
    """
    t_unix = np.asarray(t_unix, dtype=np.float64)
    first = float(t_unix.reshape(-1)[0] + np.asarray(fraction).reshape(-1)[0])
    week = int(math.floor((first - GPS_EPOCH_UNIX) / WEEK_SECONDS))
    if time_origin == "unix":
        origin = 0.0
    elif time_origin == "gps":
        origin = GPS_EPOCH_UNIX
    elif time_origin == "week":
        origin = GPS_EPOCH_UNIX + week * WEEK_SECONDS
    else:
        raise ValueError(f"time_origin must be one of {', '.join(TIME_ORIGINS)}; "
                         f"got {time_origin!r}")
    return (t_unix - origin) + fraction, week


def _header_layout(name: str, line_no: int, text: str) -> dict:
    """Layout of the rows from a column header line.

    Returns a dict with ``system`` (time system), ``cols`` (output names, one
    per value; ``lat``/``lon`` stand for 3 fields each when ``dms``),
    ``height`` (header text of the height column), ``layout`` (``"llh"`` or
    ``"ecef"``) and ``dms`` (bool).
    """
    tokens = text.lstrip("%").replace(",", " ").split()
    sysname = tokens[0] if tokens else ""
    if sysname not in _TIME_SYSTEMS:
        raise InputError(f"column header does not start with a time system "
                         f"({', '.join(_TIME_SYSTEMS)}): '{text.strip()}'", file=name,
                         row=line_no)
    rest = tokens[1:]
    cols: list[str] = []
    height = ""
    dms = False
    for tok in rest:
        key = tok.split("(")[0].lower()
        if key in _BASELINE:
            raise InputError(f"'{tok}': baseline (ENU) solutions are not read; set RTKLIB "
                             "'solution format' to lat/lon/height or x/y/z-ecef",
                             file=name, row=line_no, column=tok)
        if key not in _FIELDS:
            cols.append(tok)            # unknown field: kept under its own name
            continue
        if key == "height":
            height = tok
        if key == "latitude" and "(d'" in tok.lower():
            dms = True
        cols.append(_FIELDS[key])
    if all(c in cols for c in _REQUIRED_ECEF):
        layout = "ecef"
    else:
        layout = "llh"
        for c, label in zip(_REQUIRED, ("latitude(deg)", "longitude(deg)", "height(m)")):
            if c not in cols:
                raise InputError(f"column header lacks '{label}'; found {' '.join(rest)}",
                                 file=name, row=line_no)
    return {"system": sysname, "cols": cols, "height": height, "layout": layout, "dms": dms}


def _seconds_of_day(name, lines, rows, clocks) -> np.ndarray:
    out = np.empty(len(clocks))
    for i, c in enumerate(clocks):
        m = _CLOCK.match(c)
        if not m:
            raise InputError(f"bad time '{c}'; expected hh:mm:ss.sss", file=name,
                             row=lines[rows[i]], column="time")
        h, mi, s = int(m.group(1)), int(m.group(2)), float(m.group(3))
        if h > 23 or mi > 59 or s >= 61:
            raise InputError(f"bad time '{c}'; expected hh:mm:ss.sss", file=name,
                             row=lines[rows[i]], column="time")
        out[i] = h * 3600.0 + mi * 60.0 + s
    return out


def _days(name, lines, dates) -> np.ndarray:
    uniq, inv = np.unique(np.asarray(dates), return_inverse=True)
    days = np.empty(uniq.size)
    for j, d in enumerate(uniq):
        m = _DATE.match(d)
        try:
            if not m:
                raise ValueError
            days[j] = np.datetime64(f"{m.group(1)}-{int(m.group(2)):02d}-{int(m.group(3)):02d}",
                                    "D").astype(np.int64)
        except ValueError:
            r = int(np.flatnonzero(inv == j)[0])
            raise InputError(f"bad date '{d}'; expected yyyy/mm/dd", file=name, row=lines[r],
                             column="time") from None
    return days[inv]


def _read_lines(path, name) -> tuple[dict | None, list[int], list[list[str]]]:
    raw = read_bytes(path, "RTKLIB .pos file")
    if b"\x00" in raw[:4096]:
        raise InputError("binary file (NUL bytes); expected an RTKLIB .pos text file",
                         file=name)
    text = raw.decode("utf-8", errors="replace")
    layout = None
    data_lines: list[int] = []
    fields: list[list[str]] = []
    for i, line in enumerate(text.splitlines(), start=1):
        s = line.strip()
        if not s:
            continue
        if s.startswith("%"):
            low = s.lower()
            if "latitude" in low or "x-ecef" in low or "e-baseline" in low:
                layout = _header_layout(name, i, s)
            continue
        if layout is None:
            raise InputError("data before the column header; expected a '%  GPST  "
                             "latitude(deg) longitude(deg) height(m) Q ns ...' line",
                             file=name, row=i)
        data_lines.append(i)
        fields.append(s.replace(",", " ").split())
    if layout is None:
        raise InputError("no column header ('%  GPST  latitude(deg) ...'): not an RTKLIB "
                         "solution file", file=name)
    if not fields:
        raise InputError("no solution epochs after the header", file=name)
    return layout, data_lines, fields


def _field_names(cols: list[str], dms: bool) -> list[str]:
    """Names of the value fields of a row (``lat`` -> ``lat_d, lat_m, lat_s`` in dms)."""
    if not dms:
        return list(cols)
    out: list[str] = []
    for c in cols:
        out.extend([f"{c}_d", f"{c}_m", f"{c}_s"] if c in ("lat", "lon") else [c])
    return out


def _check_counts(name, lines, fields, names) -> None:
    n_expected = 2 + len(names)
    counts = np.fromiter((len(f) for f in fields), dtype=np.int64, count=len(fields))
    bad = np.flatnonzero(counts != n_expected)
    if bad.size:
        r = int(bad[0])
        n = int(counts[r])
        if n < n_expected:
            missing = (["date", "time"] + names)[n]
            raise InputError(f"truncated line: {n} fields, expected {n_expected} as in the "
                             f"column header; the line ends before '{missing}'", file=name,
                             row=int(lines[r]), column=missing)
        raise InputError(f"{n} fields, expected {n_expected} as in the column header",
                         file=name, row=int(lines[r]))


def _epoch_times(name, lines, fields, system) -> tuple[np.ndarray, np.ndarray, float]:
    """(whole, fraction) unix GPS-scale seconds of each row, and the leap seconds used."""
    week_form = "/" not in fields[0][0]
    if week_form:
        if system != "GPST":
            raise InputError(f"'week tow' times with time system {system}; RTKLIB writes "
                             "week/tow only for GPST", file=name, row=int(lines[0]),
                             column="time")
        tt = np.empty(len(fields))
        for r, f in enumerate(fields):
            try:
                w, tow = int(f[0]), float(f[1])
                if w < 0 or not 0.0 <= tow < WEEK_SECONDS + 1.0:
                    raise ValueError
            except ValueError:
                raise InputError(f"bad GPS week/seconds '{f[0]} {f[1]}'; expected 'week tow' "
                                 "like the first epoch", file=name, row=int(lines[r]),
                                 column="time") from None
            tt[r] = GPS_EPOCH_UNIX + w * WEEK_SECONDS + tow
        whole = np.floor(tt)
        return whole, tt - whole, 0.0
    days = _days(name, lines, [f[0] for f in fields])
    sod = _seconds_of_day(name, lines, np.arange(len(fields)), [f[1] for f in fields])
    whole, frac = days * 86400.0 + np.floor(sod), sod - np.floor(sod)
    leap = 0.0
    if system in _ZONE_HOURS:
        whole = whole - _ZONE_HOURS[system] * 3600.0          # local -> UTC
        try:
            steps = np.asarray(gps_minus_utc(whole + frac))
        except ValueError as exc:
            raise InputError(f"{exc}", file=name, row=int(lines[0]), column="time") from None
        whole = whole + steps
        leap = float(steps[0])
    return whole, frac, leap


def _numeric(name, lines, fields, names) -> dict[str, np.ndarray]:
    values = {}
    for j, c in enumerate(names):
        raw = [f[2 + j] for f in fields]
        col = pd.to_numeric(pd.Series(raw), errors="coerce").to_numpy(np.float64)
        nonfinite = ~np.isfinite(col)
        if nonfinite.any():
            r = int(np.argmax(nonfinite))
            raise InputError(f"not a number: '{raw[r]}'; expected a number",
                             file=name, row=int(lines[r]), column=c)
        values[c] = col
    return values


def _join_dms(name, lines, fields, names, values) -> None:
    """``lat_d, lat_m, lat_s`` -> ``lat`` [deg] (sign on the degrees, also ``-0``)."""
    for c in ("lat", "lon"):
        j = 2 + names.index(f"{c}_d")
        negative = np.array([f[j].startswith("-") for f in fields])
        d, m, s = values.pop(f"{c}_d"), values.pop(f"{c}_m"), values.pop(f"{c}_s")
        bad = (m < 0) | (m >= 60) | (s < 0) | (s >= 60)
        if bad.any():
            r = int(np.argmax(bad))
            raise InputError(f"minutes {m[r]:g} / seconds {s[r]:g} outside [0, 60); expected "
                             "'ddd mm ss.sss'", file=name, row=int(lines[r]), column=c)
        sign = np.where(negative, -1.0, 1.0)
        values[c] = sign * (np.abs(d) + m / 60.0 + s / 3600.0)


def _signed_square(sd: np.ndarray) -> np.ndarray:
    """RTKLIB's signed square root back to a (co)variance: ``sign(x) x^2``."""
    return np.sign(sd) * sd * sd


def _signed_root(cov: np.ndarray) -> np.ndarray:
    """A (co)variance to RTKLIB's signed square root ``sign(c) sqrt(|c|)``."""
    return np.sign(cov) * np.sqrt(np.abs(cov))


def _cov_from_roots(values, d: tuple[str, str, str], x: tuple[str, str, str]) -> np.ndarray:
    """(n, 3, 3) covariance from diagonal roots ``d`` and cross roots ``x`` (xy, yz, zx)."""
    n = values[d[0]].size
    cov = np.zeros((n, 3, 3))
    for k, c in enumerate(d):
        cov[:, k, k] = values[c] ** 2
    for (i, j), c in zip(((0, 1), (1, 2), (2, 0)), x):
        if c in values:
            cov[:, i, j] = cov[:, j, i] = _signed_square(values[c])
    return cov


def _ecef_to_geodetic(values: dict[str, np.ndarray]) -> None:
    """Add ``lat, lon, alt``, NED σ and NED velocity (+σ) to an ECEF layout's values."""
    from strapdown.earth import ecef_to_lla, mat_en

    r = np.column_stack([values["x_ecef"], values["y_ecef"], values["z_ecef"]])
    lat, lon, alt = ecef_to_lla(r)
    values["lat"], values["lon"], values["alt"] = np.degrees(lat), np.degrees(lon), alt
    c_en = mat_en(lat, lon)                                 # NED -> ECEF, (n, 3, 3)
    c_ne = np.swapaxes(c_en, -1, -2)
    if all(c in values for c in ("sdx", "sdy", "sdz")):
        cov = c_ne @ _cov_from_roots(values, ("sdx", "sdy", "sdz"), ("sdxy", "sdyz", "sdzx")) \
            @ c_en
        values["sigma_n"], values["sigma_e"], values["sigma_d"] = (
            np.sqrt(cov[:, k, k]) for k in range(3))
        # RTKLIB's ENU cross terms: ne, eu = -(e d), un = -(d n)
        values["sdne"] = _signed_root(cov[:, 0, 1])
        values["sdeu"] = _signed_root(-cov[:, 1, 2])
        values["sdun"] = _signed_root(-cov[:, 2, 0])
    if all(c in values for c in ("vx_ecef", "vy_ecef", "vz_ecef")):
        v = np.column_stack([values["vx_ecef"], values["vy_ecef"], values["vz_ecef"]])
        v_n = np.einsum("nij,nj->ni", c_ne, v)
        values["VN"], values["VE"], values["VD"] = v_n[:, 0], v_n[:, 1], v_n[:, 2]
        if all(c in values for c in ("sdvx", "sdvy", "sdvz")):
            cov = c_ne @ _cov_from_roots(values, ("sdvx", "sdvy", "sdvz"),
                                         ("sdvxy", "sdvyz", "sdvzx")) @ c_en
            values["sigma_vn"], values["sigma_ve"], values["sigma_vd"] = (
                np.sqrt(cov[:, k, k]) for k in range(3))
            values["sdvne"] = _signed_root(cov[:, 0, 1])
            values["sdveu"] = _signed_root(-cov[:, 1, 2])
            values["sdvun"] = _signed_root(-cov[:, 2, 0])


def _quality_spec(quality):
    """Normalise ``quality`` to (kept flags or None, mapping or None, what for attrs)."""
    if quality is None:
        return None, None, None
    if isinstance(quality, str):
        if quality != "default":
            raise ValueError(f"quality must be None, 'default', a collection of Q flags or a "
                             f"mapping Q -> (scale, floor_h, floor_v); got {quality!r}")
        quality = DEFAULT_QUALITY
    if isinstance(quality, Mapping):
        spec = {}
        for q, v in quality.items():
            try:
                scale, fh, fv = (float(x) for x in v)
            except (TypeError, ValueError):
                raise ValueError(f"quality[{q!r}] must be (scale, floor_horizontal, "
                                 f"floor_vertical); got {v!r}") from None
            if not (scale > 0 and fh >= 0 and fv >= 0):
                raise ValueError(f"quality[{q!r}] = {v!r}: scale must be > 0, floors >= 0")
            spec[int(q)] = (scale, fh, fv)
        return set(spec), spec, {k: list(v) for k, v in spec.items()}
    if isinstance(quality, Collection):
        keep = {int(q) for q in quality}
        return keep, None, sorted(keep)
    raise ValueError(f"quality must be None, 'default', a collection or a mapping; "
                     f"got {quality!r}")


def _apply_quality(name, values, keep, spec) -> tuple[np.ndarray, dict[int, int], str | None]:
    """Row mask of the kept flags; rescale/floor σ in ``values`` (kept rows and others)."""
    has_sigma = all(c in values for c in ("sigma_n", "sigma_e", "sigma_d"))
    source = "file" if has_sigma else None
    n = values["lat"].size
    if keep is None:
        return np.ones(n, dtype=bool), {}, source
    if "Q" not in values:
        raise InputError("quality selection needs the 'Q' column, which the column header "
                         "lacks", file=name, column="Q")
    q = values["Q"].astype(np.int64)
    mask = np.isin(q, sorted(keep))
    dropped = {int(k): int(v) for k, v in zip(*np.unique(q[~mask], return_counts=True))}
    if spec is not None:
        scale = np.ones(n)
        fh = np.zeros(n)
        fv = np.zeros(n)
        for flag, (s, h, v) in spec.items():
            rows = q == flag
            scale[rows], fh[rows], fv[rows] = s, h, v
        if has_sigma:
            for c, floor in (("sigma_n", fh), ("sigma_e", fh), ("sigma_d", fv)):
                values[c] = np.maximum(values[c] * scale, floor)
            source = "file, rescaled by quality"
        else:
            values["sigma_n"], values["sigma_e"], values["sigma_d"] = fh.copy(), fh.copy(), fv
            source = "quality floors"
    return mask, dropped, source


def read_rtklib_pos(path: str | os.PathLike, *, time_origin: str = "unix",
                    quality=None) -> pd.DataFrame:
    """Read an RTKLIB ``.pos`` solution file into a GNSS fix frame.

    Parameters
    ----------
    path
        The ``.pos`` file (see the module notes for the layouts).
    time_origin
        ``"unix"`` (default), ``"gps"`` or ``"week"``: origin of ``t`` on the
        GPS time scale (module notes, *Time*).
    quality
        ``None`` (default: every epoch, σ as written), a collection of ``Q``
        flags to keep, ``"default"`` (:data:`DEFAULT_QUALITY`) or a mapping
        ``{Q: (scale, floor_horizontal [m], floor_vertical [m])}`` (only those
        flags kept; ``σ' = max(scale σ, floor)``); module notes, *Quality*.

    Returns
    -------
    pandas.DataFrame
        Index ``t`` [s]; ``lat, lon`` [deg], ``alt`` [m]; ``sigma_n, sigma_e,
        sigma_d`` [m] when the file has ``sdn/sde/sdu`` (or ``sdx/sdy/sdz``, or
        a ``quality`` mapping); ``VN, VE, VD`` and ``sigma_vn, sigma_ve,
        sigma_vd`` [m/s] when it has velocities (``VD = -vu``); then ``Q`` and
        ``ns`` (int) and the remaining fields (``sdne, sdeu, sdun, age, ratio,
        sdvne, sdveu, sdvun``; the ECEF values for an ECEF file). ``attrs`` as
        in the module notes.

    Raises
    ------
    InputError
        One line naming the file, the line and the column (module notes).
    ValueError
        Bad ``time_origin`` or ``quality`` argument.

    References
    ----------
    T. Takasu, *RTKLIB ver. 2.4.2 Manual*, 2013, appendix B.2.
    """
    if time_origin not in TIME_ORIGINS:
        raise ValueError(f"time_origin must be one of {', '.join(TIME_ORIGINS)}; "
                         f"got {time_origin!r}")
    keep, spec, quality_attr = _quality_spec(quality)
    name = os.fspath(path)
    layout, data_lines, fields = _read_lines(path, name)
    sysname, cols, height = layout["system"], layout["cols"], layout["height"]
    names = _field_names(cols, layout["dms"])
    lines = np.asarray(data_lines)
    _check_counts(name, lines, fields, names)
    whole, frac, leap = _epoch_times(name, lines, fields, sysname)
    tt = whole + frac
    values = _numeric(name, lines, fields, names)
    if layout["dms"]:
        _join_dms(name, lines, fields, names, values)
    dt = np.diff(tt)
    if np.any(dt <= 0):
        r = int(np.argmax(dt <= 0)) + 1
        what = "duplicated" if dt[r - 1] == 0 else "decreasing"
        raise InputError(f"{what} time ({' '.join(fields[r][:2])} after "
                         f"{' '.join(fields[r - 1][:2])} on line {int(lines[r - 1])}); "
                         "epochs must strictly increase", file=name, row=int(lines[r]),
                         column="time")
    if layout["layout"] == "ecef":
        _ecef_to_geodetic(values)
        height = height or "ellipsoidal (from x/y/z-ecef)"
    lat = values["lat"]
    if np.any(np.abs(lat) > 90.0):
        r = int(np.argmax(np.abs(lat) > 90.0))
        raise InputError(f"latitude {float(lat[r])!r} deg outside [-90, 90]", file=name,
                         row=int(lines[r]), column="lat")
    if "Q" in values:
        q = values["Q"]
        badq = (q != np.round(q)) | (q < 1) | (q > 6)
        if badq.any():
            r = int(np.argmax(badq))
            raise InputError(f"quality flag Q = {float(q[r]):g}; expected an integer 1..6", file=name,
                             row=int(lines[r]), column="Q")
    if "vu" in values:
        values["VD"] = -values.pop("vu")
    n_by_q = ({int(k): int(v) for k, v in zip(*np.unique(values["Q"].astype(np.int64),
                                                         return_counts=True))}
              if "Q" in values else {})
    mask, dropped, sigma_source = _apply_quality(name, values, keep, spec)
    if not mask.any():
        raise InputError(f"no epoch left after the quality selection {quality_attr} (file has "
                         f"Q: {n_by_q})", file=name, column="Q")
    # σ of 0 in every kept epoch is "not given" (how a solution without σ is written, by
    # RTKLIB's tools and by strapdown's own .pos writer): those columns are dropped, and
    # the fixes read like a file without σ; a σ <= 0 among positive ones is an error (the
    # filter weights a fix by 1/σ²)
    for group, what, unit in ((("sigma_n", "sigma_e", "sigma_d"), "position", "m"),
                              (("sigma_vn", "sigma_ve", "sigma_vd"), "velocity", "m/s")):
        cols = [c for c in group if c in values]
        if cols and all(np.all(values[c][mask] == 0.0) for c in cols):
            for c in cols:
                del values[c]
            continue
        for c in cols:
            if np.any(mask & ~(values[c] > 0)):
                r = int(np.argmax(mask & ~(values[c] > 0)))
                raise InputError(f"{what} sigma {float(values[c][r])!r} {unit}; expected a "
                                 "number > 0 (or 0 in every epoch: no sigma)", file=name,
                                 row=int(lines[r]), column=c)
    t, week = gps_time_from_unix(whole[mask], time_origin, frac[mask])
    order = ["lat", "lon", "alt", "sigma_n", "sigma_e", "sigma_d", "VN", "VE", "VD",
             "sigma_vn", "sigma_ve", "sigma_vd", "Q", "ns"]
    out = {c: values[c][mask] for c in order if c in values}
    for c in values:
        if c not in out:
            out[c] = values[c][mask]
    df = pd.DataFrame(out, index=pd.Index(t, name="t"))
    for c in ("Q", "ns"):
        if c in df:
            df[c] = df[c].round().astype(np.int64)
    df.attrs.update(source=name, time_origin=time_origin, time_system=sysname,
                    gps_week=week, t0_unix=float(whole[mask][0] + frac[mask][0]),
                    height=height, n_by_q=n_by_q, layout=layout["layout"],
                    angle_format="dms" if layout["dms"] else "deg", leap_seconds=leap,
                    quality=quality_attr, dropped_by_q=dropped, sigma_source=sigma_source)
    return df
