"""Validation of command-line option values, shared by every command.

One mechanism and one message style: ``option '--rate': expected a sampling rate > 0 Hz,
got 0.0`` (:class:`~strapdown.errors.OptionError`, exit status 2). Values are judged before
any file is read or written; an option given where it has no effect is an error
(:func:`not_applicable`), never silently ignored.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Optional

__all__ = ["plain", "check_number", "check_choice", "check_axes", "parse_option",
           "not_applicable", "check_site", "check_rate_applies", "check_navigate_options",
           "MAX_TIME_OFFSET"]


def plain(value: Any) -> str:
    """``0.0``, ``-1``, ``nan``, ``'bogus'``: a value as the user reads it back."""
    if isinstance(value, bool) or value is None:
        return str(value)
    if isinstance(value, int):
        return str(int(value))
    if isinstance(value, float):
        return repr(float(value))
    return repr(str(value))


def check_number(value: Any, option: str, what: str = "a number", *,
                  low: float | None = None, high: float | None = None,
                  low_open: bool = False, high_open: bool = False, unit: str = "") -> Any:
    """``value`` of ``option`` must be finite and inside the bounds, else :class:`OptionError`.

    ``None`` (option not given) passes. ``low``/``high`` are inclusive unless
    ``low_open``/``high_open``; the message states the range and the value given, e.g.
    ``expected a sampling rate > 0 Hz, got -1.0``.
    """
    from .errors import OptionError
    if value is None:
        return None
    unit_text = f" {unit}" if unit else ""
    if low is not None and high is not None and not (low_open or high_open):
        lo, hi = (f"{low:g}", f"{high:g}")
        cond = f"in {lo}..{hi}" if isinstance(value, int) else f"in [{lo}, {hi}]"
    elif low is not None:
        cond = f"{'>' if low_open else '>='} {low:g}"
        if high is not None:
            cond += f" and {'<' if high_open else '<='} {high:g}"
    elif high is not None:
        cond = f"{'<' if high_open else '<='} {high:g}"
    else:
        cond = "(finite)"
    text = f"expected {what} {cond}{unit_text}, got {plain(value)}"
    v = float(value)
    if not math.isfinite(v):
        raise OptionError(text, option)
    if low is not None and (v < low or (low_open and v == low)):
        raise OptionError(text, option)
    if high is not None and (v > high or (high_open and v == high)):
        raise OptionError(text, option)
    return value


def check_choice(value: Optional[str], option: str, choices) -> Optional[str]:
    """``value`` of ``option`` must be one of ``choices`` (the wording of click's choices)."""
    from .errors import OptionError
    if value is None or value in choices:
        return value
    listed = ", ".join(f"'{c}'" for c in choices)
    raise OptionError(f"expected one of {listed}, got {plain(value)}", option)


def check_axes(code: Optional[str], option: str = "--imu-axes") -> Optional[str]:
    """A body axes code (``FRD``, ``RFU``, ...) of ``option``: the parser's message, named."""
    if code is None:
        return None
    from .io.axes import mat_from_axes
    parse_option(option, mat_from_axes, code)
    return code


def parse_option(option: str, parse, value: Any) -> Any:
    """``parse(value)`` of a library parser that sees only ``option``'s value; its
    ``ValueError`` (what the value should be) re-raised as :class:`OptionError` naming it."""
    from .errors import OptionError
    if value is None:
        return None
    try:
        return parse(value)
    except OptionError:
        raise
    except ValueError as exc:
        raise OptionError(str(getattr(exc, "message", exc)), option) from None


def not_applicable(option: str, why: str) -> None:
    """An option given in a mode where it has no effect: an error, never silently ignored."""
    from .errors import OptionError
    raise OptionError(f"does not apply {why}", option)


def check_site(lat: Optional[float], alt: Optional[float], lat_option: str = "--lat",
                alt_option: str = "--alt") -> None:
    """Site latitude in [-90, 90] deg and height in the plausible range (as ``--init``)."""
    from .io.plausibility import ALT_RANGE
    check_number(lat, lat_option, "a latitude", low=-90.0, high=90.0, unit="deg")
    check_number(alt, alt_option, "an ellipsoidal height", low=ALT_RANGE[0],
                  high=ALT_RANGE[1], unit="m")


def check_rate_applies(rate: Optional[float], imu: Path, option: str = "--rate") -> None:
    """``--rate`` of a calibration input is the rate of a file without time column (the
    imucal session CSV); on a file with a time column it would be ignored: an error."""
    if rate is None or not Path(imu).is_file():
        return
    from .io.imucal import is_imucal_file
    if not is_imucal_file(imu):
        not_applicable(option, f"to '{imu}': it is for a file without time column (imucal "
                        "session CSV); this file's rate comes from its time column")


#: Largest ``--time-offset`` [s] taken as a GNSS time-tag latency: a larger difference is
#: a time-scale mismatch (GPS vs UTC, week seconds vs day seconds), which the readers
#: resolve from the files' own time scales, not a latency to subtract.
MAX_TIME_OFFSET = 600.0


def check_navigate_options(*, imu: Path, out: Path, gnss: Optional[Path],
                            gnss_format: Optional[str], gnss_date: Optional[str],
                            states: Optional[int], integrator: Optional[str],
                            coning_samples: Optional[int], imu_axes: Optional[str],
                            time_offset: Optional[str], inputs: list) -> None:
    """The options of ``navigate`` that can be judged before any file is read: ranges and
    choices (each error names its option), ``--gnss-date`` only where it applies (an NMEA
    log), and ``--out`` (and, with ``--gnss``, its sidecars) never one of the inputs."""
    from .io.atomic import check_output_not_input, check_output_path
    from .io.save import SOLUTION_SUFFIXES
    check_axes(imu_axes)
    check_number(coning_samples, "--coning-samples", "an integer", low=1, high=6)
    if states is not None and states not in (15, 21):
        check_choice(str(states), "--states", ("15", "21"))
    if integrator is not None:
        from .mechanization.integrators import METHOD_NAMES
        check_choice(integrator.strip().lower(), "--integrator", METHOD_NAMES)
    if gnss_date is not None:
        import datetime as _dt
        try:
            _dt.date.fromisoformat(gnss_date.strip())
        except ValueError:
            from .errors import OptionError
            raise OptionError(f"expected a UTC date YYYY-MM-DD, got {plain(gnss_date)}",
                              "--gnss-date") from None
        if gnss is not None and gnss_format is None and Path(gnss).is_file():
            from .io.detect import sniff
            if sniff(gnss) != "nmea":
                not_applicable("--gnss-date", f"to '{gnss}': it dates an NMEA log without "
                                "RMC/ZDA sentences; this file carries its own time tags")
        elif gnss_format is not None and gnss_format != "nmea":
            not_applicable("--gnss-date", f"with --gnss-format {gnss_format} (NMEA only)")
    if time_offset is not None and time_offset.strip().lower() != "auto":
        value = parse_option("--time-offset", float, time_offset)
        check_number(value, "--time-offset", "'auto' or a GNSS time-tag latency",
                      low=-MAX_TIME_OFFSET, high=MAX_TIME_OFFSET, unit="s")
    if Path(out).suffix.lower() not in SOLUTION_SUFFIXES:
        from .errors import OptionError
        raise OptionError(f"unknown output format '{Path(out).suffix}': expected one of "
                          f"{', '.join(x for x in SOLUTION_SUFFIXES if x)}", "--out")
    check_output_path(out, "--out", inputs=inputs, what="trajectory file")
    if gnss is not None:
        from .workflows.navigate_aided import sidecar_paths
        for side in sidecar_paths(out).values():
            check_output_not_input(side, inputs, option="--out")
