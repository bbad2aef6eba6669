"""What a file is, from its content: the dispatcher's first step.

:func:`sniff` reads at most the first 64 KiB of a file (or looks into a
folder) and names its format. Extensions are only a tie-breaker: a ``.csv``
that holds UBX bytes is named ``"ubx"``, and a log without an extension is
still recognised.

==================  ==========================================================
format              recognised by
==================  ==========================================================
``parquet``         magic ``PAR1`` at the start (Apache Parquet file format)
``ubx``             a u-blox frame ``B5 62 class id len`` with a valid
                    Fletcher checksum in the first 64 KiB
``mat``             the 116-byte MATLAB 5 header text ``MATLAB 5.0 MAT-file``
``mat73``           MATLAB 7.3 (an HDF5 file with a MATLAB header)
``hdf5``            HDF5 signature ``89 48 44 46 0D 0A 1A 0A``
``rosbag1``         ``#ROSBAG V2.0``
``rosbag2``         a folder with ``metadata.yaml``, or an SQLite 3 (``.db3``)
                    or MCAP (``89 4D 43 41 50``) file
``rtklib-pos``      ``%`` header lines naming ``latitude``/``x-ecef`` columns,
                    or RTKLIB's ``% program :`` line
``psins-imu``       the ``% PSINS-format`` header of a PSINS SIMU log
``nmea``            text whose lines are ``$..*hh`` sentences
``motion-def``      gnss-ins-sim's ``ini lat (deg)`` first line
``csv``             text whose first non-comment line is a header of names
``headerless``      text whose first non-comment line holds only numbers
                    (KF-GINS files, raw logs: the caller decides with the
                    number of fields and the options given)
``binary``          anything else with NUL or control bytes
``empty``           a file with no content
==================  ==========================================================

:func:`describe_binary` turns a binary format into the phrase used in the
error of a text reader ("a u-blox UBX binary log"), so that a binary file is
named, never printed.
"""
from __future__ import annotations

import os
import re
from pathlib import Path

from strapdown.errors import InputError
from strapdown.io.ubx_frame import SYNC, checksum_ok

__all__ = ["BINARY_FORMATS", "TEXT_FORMATS", "sniff", "sniff_bytes", "describe_binary",
           "first_fields"]

#: Formats that are not text.
BINARY_FORMATS = ("parquet", "ubx", "mat", "mat73", "hdf5", "rosbag1", "rosbag2", "binary")
#: Text formats.
TEXT_FORMATS = ("rtklib-pos", "psins-imu", "nmea", "motion-def", "csv", "headerless")

_HEAD = 65536
_HDF5 = b"\x89HDF\r\n\x1a\n"
_MCAP = b"\x89MCAP"
_NMEA = re.compile(rb"^\$[A-Z]{2}[A-Z0-9]{3,4},[^\r\n]*\*[0-9A-Fa-f]{2}\s*$")
_NUMBER = re.compile(r"^[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?$")
_DESCRIPTIONS = {
    "parquet": "an Apache Parquet file", "ubx": "a u-blox UBX binary log",
    "mat": "a MATLAB .mat file", "mat73": "a MATLAB 7.3 (HDF5) .mat file",
    "hdf5": "an HDF5 file", "rosbag1": "a ROS 1 bag", "rosbag2": "a ROS 2 bag",
    "binary": "a binary (non-text) file",
}


def describe_binary(fmt: str) -> str:
    """The phrase naming a binary format in messages."""
    return _DESCRIPTIONS.get(fmt, "a binary file")


def _ubx_frame_at(buf: bytes, i: int) -> bool:
    """A complete UBX frame with a valid checksum starts at ``buf[i]``."""
    if i + 8 > len(buf):
        return False
    n = buf[i + 4] | (buf[i + 5] << 8)
    return i + 8 + n <= len(buf) and checksum_ok(buf, i, n)


def _has_ubx(buf: bytes) -> bool:
    i = buf.find(SYNC)
    tries = 0
    while i >= 0 and tries < 64:
        if _ubx_frame_at(buf, i):
            return True
        i = buf.find(SYNC, i + 1)
        tries += 1
    return False


def _text_lines(buf: bytes, n: int = 40) -> list[str]:
    text = buf.decode("utf-8", errors="replace")
    if text.startswith("\ufeff"):
        text = text[1:]
    return [ln.strip() for ln in text.splitlines()[:n]]


def first_fields(buf: bytes) -> list[str]:
    """Fields of the first line that is neither blank nor a ``#``/``%`` comment (split on
    commas, else on blanks)."""
    for ln in _text_lines(buf, 400):
        if ln and not ln.startswith(("#", "%")):
            parts = ln.split(",") if "," in ln else ln.split()
            return [p.strip().strip('"') for p in parts]
    return []


def sniff_bytes(buf: bytes, name: str = "") -> str:
    """Format of a file from its first bytes (see the module table)."""
    if not buf:
        return "empty"
    if buf.startswith(b"PAR1"):
        return "parquet"
    if buf.startswith(b"MATLAB 5.0 MAT-file") or buf.startswith(b"MATLAB 7.0 MAT-file"):
        return "mat"
    if buf.startswith(b"MATLAB 7.3 MAT-file"):
        return "mat73"
    if buf.startswith(_HDF5):
        return "hdf5"
    if buf.startswith(b"#ROSBAG V2.0"):
        return "rosbag1"
    if buf.startswith(b"SQLite format 3\x00") or buf.startswith(_MCAP):
        return "rosbag2"
    if _has_ubx(buf):
        return "ubx"
    head = buf[:4096]
    control = sum(1 for c in head if c < 9 or 13 < c < 32)
    if b"\x00" in head or control > len(head) // 100 + 2:
        return "binary"
    lines = _text_lines(buf)
    nonblank = [ln for ln in lines if ln]
    if not nonblank:
        return "empty"
    if nonblank[0].startswith("% PSINS"):
        return "psins-imu"
    if nonblank[0].lower().startswith("ini lat"):
        return "motion-def"
    percent = [ln for ln in nonblank if ln.startswith("%")]
    if percent and (any(k in ln.lower() for ln in percent for k in ("latitude(", "x-ecef(",
                                                                      "program   :",
                                                                      "e-baseline("))
                    or name.lower().endswith(".pos")):
        return "rtklib-pos"
    enc = [ln.encode() for ln in nonblank[:20]]
    if sum(bool(_NMEA.match(e)) for e in enc) >= max(1, len(enc) // 2):
        return "nmea"
    fields = first_fields(buf)
    if fields and all(_NUMBER.match(f) for f in fields if f):
        return "headerless"
    return "csv"


def sniff(path: str | os.PathLike) -> str:
    """Format of the file or folder ``path`` (see the module table).

    Raises
    ------
    InputError
        The path does not exist or cannot be read.
    """
    p = Path(path)
    name = os.fspath(path)
    if p.is_dir():
        if (p / "metadata.yaml").is_file():
            return "rosbag2"
        raise InputError("is a directory; expected a file (or a ROS 2 bag folder with "
                         "metadata.yaml)", file=name)
    try:
        with open(p, "rb") as fh:
            buf = fh.read(_HEAD)
    except FileNotFoundError:
        raise InputError("file not found", file=name) from None
    except OSError as exc:
        raise InputError(f"cannot read file: {exc.strerror or exc}", file=name) from None
    return sniff_bytes(buf, p.name)
