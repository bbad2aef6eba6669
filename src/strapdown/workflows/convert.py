"""``strapdown convert IN OUT``: between the formats of :mod:`strapdown.io`.

What ``IN`` holds is found from its content (:func:`strapdown.io.load.data_kind`)
or given (``what``): an IMU record, GNSS fixes or a trajectory; it is read with
the loader of that kind (any format it reads) and written in the format of
``OUT``'s extension:

==============  ===========================================================
kind            outputs
==============  ===========================================================
IMU             ``.csv`` (:func:`strapdown.io.write_imu`), ``.parquet``,
                ``.txt`` (KF-GINS IMU text, increments)
GNSS fixes      ``.csv`` (:func:`strapdown.io.write_gnss`), ``.parquet``,
                ``.kml``, ``.gpx``, ``.geojson``, ``.pos``, ``.txt``
                (KF-GINS GNSS text)
trajectory      ``.csv`` (:func:`strapdown.io.write_trajectory`),
                ``.parquet``, ``.kml``, ``.gpx``, ``.geojson``, ``.pos``,
                ``.nav`` (KF-GINS)
KF-GINS YAML    ``.toml``: our ``navigate`` settings, plus the ``--init`` line
                and the keys that have no equivalent (reported)
==============  ===========================================================

The output is written atomically; ``OUT`` equal to ``IN`` is refused.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

from ..errors import InputError, OptionError
from ..io._csv_write import atomic_text
from ..io.load import ImuOptions, data_kind, load_gnss, load_imu, load_trajectory
from ..io.atomic import check_output_not_input
from ..io.save import write_parquet_atomic, write_solution

__all__ = ["KINDS", "run_convert"]

#: Values of ``what``.
KINDS = ("imu", "gnss", "trajectory")


def _convert_yaml(src: Path, dst: Path) -> dict[str, Any]:
    if dst.suffix.lower() != ".toml":
        raise OptionError("a KF-GINS YAML configuration converts to our navigate settings: "
                          "give OUT a .toml name", "OUT")
    from ..io.kfgins_yaml import translate_kfgins_yaml
    got = translate_kfgins_yaml(src)
    with atomic_text(dst) as fh:
        fh.write(got["toml"])
    return {"kind": "kf-gins yaml", "out": str(dst), "init": got["init"],
            "imu": got.get("imu"), "gnss": got.get("gnss"),
            "unmapped": got.get("unmapped", {}), "notes": got.get("notes", [])}


def run_convert(src: str | Path, dst: str | Path, *, what: str | None = None,
                imu_options: ImuOptions | None = None) -> dict[str, Any]:
    """Convert ``src`` into ``dst`` (module notes); return a summary.

    Raises
    ------
    InputError, OptionError
        Unreadable input, an output format the kind cannot be written to, ``dst``
        the same file as ``src``.
    """
    src, dst = Path(src), Path(dst)
    check_output_not_input(dst, [src], "OUT")
    if src.suffix.lower() in (".yaml", ".yml"):
        return _convert_yaml(src, dst)
    if what is not None and what not in KINDS:
        raise OptionError(f"'{what}': expected one of {', '.join(KINDS)}", "--what")
    kind = what or data_kind(src)
    suffix = dst.suffix.lower()
    if kind == "imu":
        imu = load_imu(src, imu_options)
        if suffix == ".parquet":
            write_parquet_atomic(imu.to_frame(), dst)
        elif suffix == ".txt":
            from ..io.kfgins import write_kfgins_imu
            write_kfgins_imu(imu, dst)
        elif suffix in (".csv", ""):
            from ..io.imu_csv import write_imu
            write_imu(imu, dst)
        else:
            raise OptionError(f"an IMU record cannot be written as '{dst.suffix}': expected "
                              ".csv, .parquet or .txt (KF-GINS)", "OUT")
        rows, t = len(imu), imu.t
    else:
        if imu_options is not None and imu_options != ImuOptions():
            raise OptionError("the --imu-* options apply to IMU records only", "--columns")
        frame = load_gnss(src) if kind == "gnss" else load_trajectory(src)
        if "stale" in frame.columns:
            frame = frame.drop(columns="stale")
        if kind == "gnss" and suffix == ".txt":
            from ..io.kfgins import write_kfgins_gnss
            write_kfgins_gnss(frame, dst)
        else:
            write_solution(frame, dst, name=src.stem, option="OUT")
        rows, t = len(frame), frame.index.to_numpy(float)
    if rows == 0:
        raise InputError("no rows to convert", file=str(src))
    return {"kind": kind, "in": str(src), "out": str(dst), "rows": int(rows),
            "t0": float(t[0]), "t1": float(t[-1])}
