"""One entry point per kind of data, whatever the file: IMU, GNSS fixes, trajectories.

:func:`load_imu`, :func:`load_gnss` and :func:`load_trajectory` find the
format of a file by its content (:func:`strapdown.io.detect.sniff`) and call
its reader; every command that reads such data goes through them, so a
format read by one command is read by all. What is chosen:

=================  ====================================  ==============================
format found       IMU                                   GNSS fixes / trajectory
=================  ====================================  ==============================
CSV with header    :func:`~strapdown.io.read_imu`        :func:`~strapdown.io.read_gnss`
                                                         / ``read_trajectory``
Parquet            the same readers (same checks)        the same readers
headerless text    RTKLIB log + ``.tag``                 KF-GINS GNSS text (7 or 13
                   (:mod:`~strapdown.io.rtklib_imu`),    fields) / KF-GINS ``.nav``
                   KF-GINS IMU text (7 fields), or the   (11 fields)
                   fields named by ``columns``
PSINS ``.imu``     :func:`~strapdown.io.lasergyro.       --
                   read_psins_imu`
RTKLIB ``.pos``    --                                    :func:`read_rtklib_pos`
NMEA 0183          --                                    :func:`read_nmea`
u-blox UBX         ESF-RAW/ESF-MEAS (:func:`read_ubx_    NAV-PVT (:func:`read_ubx_pvt`)
                   imu`)
MATLAB ``.mat``    PSINS ``imu``, NaveGo ``imu``,        NaveGo ``gnss`` / PSINS
                   Kingston ``f_w_IMSseconds_dt.mat``
                                                         ``avp``, NaveGo ``ref``
ROS 1/2 bag        ``sensor_msgs/Imu``                   ``NavSatFix`` (+ the velocity of
                                                         the bag's only ``TwistStamped``
                                                         topic)
Kingston ``.mat``  ``f_w_IMSseconds_dt.mat``             ``BESTGPSPOS.mat`` (+ ``BESTGPS
                                                         VEL.mat``)
=================  ====================================  ==============================

The options of :class:`ImuOptions` declare what a file cannot say itself:
field names (``columns``), units, sensor axes, mounting, time tags. An option
that the format fixes (units of a PSINS log, say) is an error, never ignored.
Every failure is an :class:`~strapdown.errors.InputError` (or
:class:`~strapdown.errors.OptionError`) of one line.
"""
from __future__ import annotations

import os
from dataclasses import dataclass, replace

import pandas as pd

from strapdown.errors import InputError, OptionError
from strapdown.io.detect import describe_binary, first_fields, sniff
from strapdown.io.imu_csv import INCREMENT_COLUMNS, RATE_COLUMNS, ImuData, read_imu

__all__ = ["GNSS_FORMATS", "ImuOptions", "load_imu", "load_gnss", "load_trajectory",
           "parse_columns", "data_kind"]

_GNSS_TEXT = {"rtklib-pos", "nmea"}


@dataclass(frozen=True)
class ImuOptions:
    """What the user declares about an IMU file (command-line ``--imu-*`` options).

    Attributes
    ----------
    axes : str or None
        Sensor axis code (``--imu-axes``; :mod:`strapdown.io.axes`); None: the
        format's own (FRD for CSV, RFU for PSINS, FLU for ROS).
    columns : str or None
        ``--columns``: ``t=time,gyro_x=wx,...`` renames header names, or
        ``accel_x,accel_y,accel_z,gyro_x,gyro_y,gyro_z,counter`` names the
        fields of a file without header (:func:`parse_columns`).
    gyro_unit, accel_unit, time_unit : str or None
        Declared units (:func:`strapdown.io.units.parse_unit`).
    mounting : str or None
        ``r,p,y`` [deg] of the IMU in the body (:mod:`strapdown.io.mounting`).
    tag : str or None
        RTKLIB time-tag file (default: ``<file>.tag`` when it exists).
    topic : str or None
        ROS topic.
    allow_gaps : bool
        Accept time gaps (CSV).
    """

    axes: str | None = None
    columns: str | None = None
    gyro_unit: str | None = None
    accel_unit: str | None = None
    time_unit: str | None = None
    mounting: str | None = None
    tag: str | None = None
    topic: str | None = None
    allow_gaps: bool = False

    def declared(self) -> list[str]:
        """Options given that only text formats can use."""
        return [f"--{n.replace('_', '-')}" for n in ("columns", "gyro_unit", "accel_unit",
                                                     "time_unit")
                if getattr(self, n) is not None]


def parse_columns(text: str) -> tuple[list[str] | None, dict[str, str] | None]:
    """``--columns`` -> ``(names, None)`` for positional names or ``(None, rename)``.

    ``"t=time,gyro_x=wx"`` gives ``rename = {"time": "t", "wx": "gyro_x"}``
    (file name -> our name); ``"t,gyro_x,..."`` gives the names of a file without
    header, in field order (a field to ignore: any other name, or empty).
    """
    parts = [p.strip() for p in str(text).split(",")]
    pairs = [p for p in parts if "=" in p]
    if pairs and len(pairs) != len(parts):
        raise OptionError(f"'{text}': use either our=file pairs (t=time,gyro_x=wx) or a list "
                          "of field names in order (t,gyro_x,...), not both", "--columns")
    if not pairs:
        if not any(parts):
            raise OptionError("empty list of field names", "--columns")
        return [p or f"_unused{i}" for i, p in enumerate(parts)], None
    rename: dict[str, str] = {}
    for p in pairs:
        ours, _, theirs = (s.strip() for s in p.partition("="))
        if not ours or not theirs:
            raise OptionError(f"'{p}': expected our_name=file_name", "--columns")
        rename[theirs] = ours
    return None, rename


def _units(opts: ImuOptions) -> dict[str, str]:
    return {q: u for q, u in (("gyro", opts.gyro_unit), ("accel", opts.accel_unit),
                              ("time", opts.time_unit)) if u is not None}


def _refuse_declared(opts: ImuOptions, path: str, what: str) -> None:
    given = opts.declared()
    if given:
        raise OptionError(f"{what} ({path}) fixes its fields and units itself; remove "
                          f"{given[0]}", given[0])


def _tag_of(path: str, opts: ImuOptions) -> str | None:
    if opts.tag is not None:
        return opts.tag
    cand = path + ".tag"
    return cand if os.path.isfile(cand) else None


def _read_rtklib_log(path: str, tag: str, opts: ImuOptions) -> ImuData:
    from strapdown.io.rtklib_imu import read_rtklib_imu
    if opts.columns is None:
        raise OptionError(f"{path} is a raw IMU log without header (time tags {tag}): name its "
                          "fields with --columns, e.g. accel_x,accel_y,accel_z,gyro_x,gyro_y,"
                          "gyro_z,counter, and give --gyro-unit and --accel-unit", "--columns")
    names, rename = parse_columns(opts.columns)
    if names is None:
        raise OptionError("a log without header needs the field names in order, not "
                          "our=file pairs", "--columns")
    missing = [u for u, v in (("--gyro-unit", opts.gyro_unit), ("--accel-unit",
                                                                  opts.accel_unit)) if v is None]
    if missing:
        raise OptionError(f"the units of the raw log {path} are not in the file: declare "
                          f"{' and '.join(missing)} (e.g. --gyro-unit deg/s --accel-unit g)",
                          missing[0])
    return read_rtklib_imu(path, tag, columns=tuple(names), accel_unit=opts.accel_unit,
                           gyro_unit=opts.gyro_unit, imu_axes=opts.axes or "FRD")


def _read_headerless_imu(path: str, opts: ImuOptions) -> ImuData:
    tag = _tag_of(path, opts)
    if tag is not None:
        return _read_rtklib_log(path, tag, opts)
    if opts.columns is not None:
        names, rename = parse_columns(opts.columns)
        if names is None:
            raise OptionError(f"{path} has no header: give the field names in order, not "
                              "our=file pairs", "--columns")
        return read_imu(path, imu_axes=opts.axes or "FRD", allow_gaps=opts.allow_gaps,
                        names=names, units=_units(opts))
    n, increments = _headerless_layout(path)
    if n == 7 and not increments:
        raise InputError("7 fields per line with latitude/longitude-sized values: a KF-GINS "
                         "GNSS file, not an IMU record; give it with --gnss", file=path)
    if n == 7:
        from strapdown.io.kfgins import read_kfgins_imu
        _refuse_declared(opts, path, "a KF-GINS IMU file")
        imu = read_kfgins_imu(path)
        if opts.axes not in (None, "FRD", "frd"):
            from strapdown.io.axes import mat_from_axes
            m = mat_from_axes(opts.axes)
            imu = replace(imu, gyro=imu.gyro @ m.T, accel=imu.accel @ m.T, imu_axes=opts.axes)
        return imu
    raise InputError(f"no header row and {n} fields per line: a KF-GINS IMU file has 7 "
                     "(GPS seconds of week, 3 angle and 3 velocity increments); for another "
                     "layout name the fields with --columns (e.g. t,gyro_x,gyro_y,gyro_z,"
                     "accel_x,accel_y,accel_z) or add a header row", file=path, row=None)


def _headerless_layout(path: str) -> tuple[int, bool]:
    """Number of fields of the first data line, and whether fields 2-4 look like
    increments (all below 1 in magnitude: rad and m/s over one sample) rather than a
    KF-GINS GNSS line's latitude, longitude and height."""
    with open(path, "rb") as fh:
        fields = first_fields(fh.read(65536))
    try:
        small = all(abs(float(f)) < 1.0 for f in fields[1:4])
    except ValueError:
        small = False
    return len(fields), small


def _read_mat_imu(path: str, opts: ImuOptions) -> ImuData:
    _refuse_declared(opts, path, "a MATLAB file")
    names = _mat_names(path)
    if {"IMU_second", "f", "w"} <= set(names):
        from strapdown.io.kingston import read_kingston_imu
        return read_kingston_imu(path)
    if "imu" in names and _mat_shape(path, "imu")[1:] in ((7,), (8,)):
        from strapdown.io.psins_mat import read_psins_mat
        got = read_psins_mat(path).imu
    else:
        from strapdown.io.navego_mat import read_navego_mat
        got = read_navego_mat(path).imu
    if isinstance(got, dict):
        if len(got) != 1:
            raise InputError(f"{len(got)} IMUs in the file ({', '.join(got)}); this command "
                             "reads one: save the one to use alone", file=path)
        got = next(iter(got.values()))
    if got is None:
        raise InputError(f"no IMU variable in the MATLAB file (found: {', '.join(names)}); "
                         "expected PSINS 'imu' (n x 7) or a NaveGo imu structure", file=path)
    return got


def _mat_names(path: str) -> list[str]:
    from scipy.io import whosmat
    try:
        return [n for n, _, _ in whosmat(path)]
    except Exception as exc:                    # scipy raises several types for bad files
        raise InputError(f"unreadable MATLAB file: {' '.join(str(exc).split())[:160]}",
                         file=path) from None


def _mat_shape(path: str, var: str) -> tuple[int, ...]:
    from scipy.io import whosmat
    for n, shape, _ in whosmat(path):
        if n == var:
            return tuple(shape)
    return ()


def load_imu(path: str | os.PathLike, opts: ImuOptions | None = None) -> ImuData:
    """Read an IMU record of any supported format (module table) into :class:`ImuData`.

    Parameters
    ----------
    path
        File (or ROS 2 bag folder).
    opts
        Declarations (:class:`ImuOptions`); default none.

    Returns
    -------
    ImuData
        FRD body axes (after ``opts.axes`` and ``opts.mounting``), SI units.

    Raises
    ------
    InputError
        Unreadable file, a file of another kind (a GNSS log given as IMU), any
        error of the format's reader; options the format does not accept.
    """
    opts = opts or ImuOptions()
    name = os.fspath(path)
    fmt = sniff(name)
    if fmt in ("csv", "parquet"):
        names, rename = parse_columns(opts.columns) if opts.columns else (None, None)
        if names is not None:
            raise OptionError(f"{name} has a header row: rename its columns with our=file "
                              "pairs (t=time,gyro_x=wx,...)", "--columns")
        imu = read_imu(name, imu_axes=opts.axes or "FRD", allow_gaps=opts.allow_gaps,
                       rename=rename, units=_units(opts))
    elif fmt == "headerless":
        imu = _read_headerless_imu(name, opts)
    elif fmt == "psins-imu":
        from strapdown.io.lasergyro import read_psins_imu
        _refuse_declared(opts, name, "a PSINS log")
        imu = read_psins_imu(name, imu_axes=opts.axes or "RFU")[0]
    elif fmt == "ubx":
        from strapdown.io.ubx_esf import read_ubx_imu
        _refuse_declared(opts, name, "a UBX log")
        imu = read_ubx_imu(name, imu_axes=opts.axes or "FRD")
    elif fmt == "mat":
        imu = _read_mat_imu(name, opts)
    elif fmt in ("rosbag1", "rosbag2"):
        from strapdown.io.rosbag import read_rosbag_imu
        _refuse_declared(opts, name, "a ROS bag")
        imu = read_rosbag_imu(name, opts.topic, imu_axes=opts.axes or "FLU")
    elif fmt in _GNSS_TEXT:
        raise InputError(f"this is a GNSS solution file ({fmt}), not an IMU record; give it "
                         "with --gnss", file=name)
    elif fmt == "motion-def":
        raise InputError("this is a gnss-ins-sim motion definition, not an IMU record; "
                         "simulate it with strapdown simulate", file=name)
    elif fmt == "mat73":
        raise InputError("a MATLAB 7.3 (HDF5) file; save it with save(..., '-v7') or read "
                         "it with h5py and write a CSV", file=name)
    elif fmt == "empty":
        raise InputError("empty file; expected an IMU record", file=name)
    else:
        raise InputError(f"{describe_binary(fmt)} of unknown layout; expected an IMU record "
                         "(CSV, Parquet, PSINS, KF-GINS, RTKLIB log + .tag, UBX ESF, .mat, "
                         "ROS bag)", file=name)
    if fmt not in ("csv", "parquet"):
        # the CSV reader checks its columns itself (naming the file line); every other
        # format's record gets the same unit and kind rules here
        from strapdown.io.plausibility import check_imu
        check_imu(imu, name)
    if opts.mounting is not None:
        from strapdown.io.mounting import apply_mounting
        imu = apply_mounting(imu, opts.mounting)
    return imu


#: Values of ``load_gnss(fmt=...)`` (``--gnss-format``) and the formats they force.
GNSS_FORMATS = {"auto": None, "csv": "csv", "pos": "rtklib-pos", "nmea": "nmea", "ubx": "ubx",
                "kf-gins": "headerless", "rosbag": "rosbag", "navego": "mat"}


def load_gnss(path: str | os.PathLike, *, fmt: str | None = None, topic: str | None = None,
              date: str | None = None) -> pd.DataFrame:
    """Read GNSS fixes of any supported format (module table) into the fix frame of
    :mod:`strapdown.io.gnss_csv` (index ``t``; ``attrs["time_origin"]`` when known).

    ``fmt``: a key of :data:`GNSS_FORMATS` to override the detection -- ``"nmea"``
    reads the NMEA sentences of a UBX stream instead of its NAV-PVT messages.
    ``topic``: ROS topic of the NavSatFix messages; ``date``: ``YYYY-MM-DD`` of an NMEA
    log without RMC sentences.
    """
    name = os.fspath(path)
    if fmt not in (None, "auto") and fmt not in GNSS_FORMATS:
        raise OptionError(f"'{fmt}': expected one of {', '.join(GNSS_FORMATS)}",
                          "--gnss-format")
    fmt = GNSS_FORMATS.get(fmt or "auto") or sniff(name)
    if fmt == "rosbag":
        fmt = "rosbag1" if sniff(name) == "rosbag1" else "rosbag2"
    if fmt in ("csv", "parquet"):
        from strapdown.io.gnss_csv import read_gnss
        return read_gnss(name)
    if fmt == "rtklib-pos":
        from strapdown.io.rtklib_pos import read_rtklib_pos
        return read_rtklib_pos(name)
    if fmt == "nmea":
        from strapdown.io.nmea import read_nmea
        return read_nmea(name, date=date)
    if fmt == "ubx":
        from strapdown.io.ubx import read_ubx_pvt
        return read_ubx_pvt(name)
    if fmt == "headerless":
        from strapdown.io.kfgins import read_kfgins_gnss
        return read_kfgins_gnss(name)
    if fmt in ("rosbag1", "rosbag2"):
        from strapdown.io.rosbag import TWIST_TYPES, list_rosbag_topics, read_rosbag_gnss
        twists = [k for k, v in list_rosbag_topics(name).items() if v in TWIST_TYPES]
        # the velocity of the only twist topic, if there is one (several: none is guessed)
        return read_rosbag_gnss(name, topic, velocity_topic="auto" if len(twists) == 1
                                else None)
    if fmt == "mat":
        if "BGP_second" in _mat_names(name):
            from strapdown.io.kingston import read_kingston_gnss
            return read_kingston_gnss(name)
        from strapdown.io.navego_mat import read_navego_mat
        gnss = read_navego_mat(name).gnss
        if gnss is None:
            raise InputError("no GNSS structure in the MATLAB file; expected NaveGo 'gnss'",
                             file=name)
        return gnss
    if fmt == "psins-imu":
        raise InputError("this is a PSINS IMU log, not GNSS fixes; give it with --imu",
                         file=name)
    raise InputError(f"{describe_binary(fmt) if fmt != 'empty' else 'an empty file'}: "
                     "expected GNSS fixes (CSV, Parquet, RTKLIB .pos, NMEA, UBX NAV-PVT, "
                     "KF-GINS GNSS text, NaveGo .mat, ROS bag)", file=name)


def load_trajectory(path: str | os.PathLike) -> pd.DataFrame:
    """Read a reference or solution trajectory: our CSV/Parquet, a KF-GINS ``.nav``, PSINS
    ``avp`` or NaveGo ``ref`` in a ``.mat`` (the trajectory frame of
    :mod:`strapdown.io.trajectory_csv`, index ``t``)."""
    name = os.fspath(path)
    fmt = sniff(name)
    if fmt in ("csv", "parquet"):
        from strapdown.io.trajectory_csv import read_trajectory
        return read_trajectory(name, extra=False)
    if fmt == "headerless":
        from strapdown.io.kfgins import read_kfgins_nav
        return read_kfgins_nav(name)
    if fmt == "mat":
        names = _mat_names(name)
        if "INS_second" in names:
            from strapdown.io.kingston import read_kingston_reference
            return read_kingston_reference(name)
        if "avp" in names:
            from strapdown.io.psins_mat import read_psins_mat
            traj = read_psins_mat(name).avp
        else:
            from strapdown.io.navego_mat import read_navego_mat
            traj = read_navego_mat(name).ref
        if traj is None:
            raise InputError(f"no trajectory in the MATLAB file (found: {', '.join(names)}); "
                             "expected PSINS 'avp' or NaveGo 'ref'", file=name)
        return traj
    raise InputError(f"{describe_binary(fmt) if fmt in ('ubx', 'binary', 'mat73') else fmt}: "
                     "expected a trajectory (CSV, Parquet, KF-GINS .nav, PSINS avp or NaveGo "
                     "ref .mat)", file=name)


def _column_names(name: str, fmt: str) -> list[str]:
    """Column names from the header alone (CSV: the first non-comment line; Parquet: the
    schema), without reading the data."""
    if fmt == "parquet":
        import pyarrow.parquet as pq
        return list(pq.read_schema(name).names)
    with open(name, "rb") as fh:
        return first_fields(fh.read(65536))


def data_kind(path: str | os.PathLike) -> str:
    """``"imu"``, ``"gnss"`` or ``"trajectory"``: what a file holds (for ``convert``).

    CSV and Parquet by their columns, the other formats by what they carry.
    """
    name = os.fspath(path)
    fmt = sniff(name)
    if fmt in ("rtklib-pos", "nmea"):
        return "gnss"
    if fmt in ("psins-imu",):
        return "imu"
    if fmt == "motion-def":
        raise InputError("a gnss-ins-sim motion definition holds no data to convert; "
                         "simulate it with strapdown simulate", file=name)
    if fmt in ("csv", "parquet"):
        names = set(_column_names(name, fmt))
        if {"roll", "pitch", "heading"} <= names:
            return "trajectory"
        if {"lat", "lon"} <= names:
            return "gnss"
        if set(RATE_COLUMNS) <= names or set(INCREMENT_COLUMNS) <= names:
            return "imu"
        raise InputError("cannot tell what the file holds: no IMU (gyro_x.., dtheta_x..), "
                         "GNSS (lat, lon, alt) or trajectory (… roll, pitch, heading) columns",
                         file=name)
    if fmt == "headerless":
        n, increments = _headerless_layout(name)
        if _tag_of(name, ImuOptions()) is not None or (n == 7 and increments):
            return "imu"
        return {7: "gnss", 13: "gnss", 11: "trajectory"}.get(n, "imu")
    if fmt == "ubx":
        return "gnss"
    if fmt == "mat":
        names = set(_mat_names(name))
        return "trajectory" if names & {"avp", "ref"} and not names & {"imu", "gnss"} else (
            "imu" if names & {"imu", "imu1"} else "gnss")
    return "imu"
