"""gnss-ins-sim motion definitions (CSV) -> a scenario document of ``strapdown simulate``.

gnss-ins-sim (Aceinna, https://github.com/Aceinna/gnss-ins-sim) describes a
trajectory by a CSV file of three header/value blocks::

    ini lat (deg),ini lon (deg),ini alt (m),ini vx_body (m/s),ini vy_body (m/s),
        ini vz_body (m/s),ini yaw (deg),ini pitch (deg),ini roll (deg)
    32,120,0,0,0,0,0,0,0
    command type,yaw (deg),pitch (deg),roll (deg),vx_body (m/s),vy_body (m/s),
        vz_body (m/s),command duration (s),GPS visibility
    1,0,0,0,0,0,0,200,1
    ...

The navigation frame is NED, the body frame FRD, the attitude the z-y-x Euler
angles (yaw, pitch, roll), and the velocity is given *in the body frame*:
gnss-ins-sim integrates ``vel_b`` and the Euler angles, so that a vehicle
moving along its x axis that pitches up climbs at the pitch angle, and one
that yaws turns (``pathgen.py``). Command types (columns 2-7, then the
duration ``T`` [s] and GPS visibility 1/0):

1. Euler angle rates [deg/s] and body velocity rates [m/s²] held for ``T``;
2. absolute attitude [deg] and velocity [m/s] to reach, within at most ``T``;
3. attitude and velocity changes, within at most ``T``;
4. absolute attitude and a velocity change;
5. an attitude change and an absolute velocity.

For types 2-5 gnss-ins-sim steers to the targets with a PD controller under
its mobility limits (maximum acceleration, angular acceleration and rate,
plus a 0.9 first-order command filter per simulation step) and starts the
next command as soon as the target is reached. Only ``vx_body`` of the
commands is used by gnss-ins-sim (``vy_body``/``vz_body`` are read and
ignored), and angle differences are taken literally (no wrapping of yaw).

Representation in :mod:`strapdown.motion.profile`
-------------------------------------------------
Our profile moves along its body x axis with smooth (quintic) ramps, and
every segment starts and ends steady. Each command is first reduced to its
change over its full duration ``T`` -- for types 2-5 "the target reached at
the end of ``T``" (gnss-ins-sim may arrive earlier; then the later commands
start earlier there) -- i.e. to constant rates over ``T``, and then:

* level commands (pitch and roll 0 before and after): no change -> ``hold``
  (at rest) or ``cruise``; a speed change -> ``accelerate`` to the new speed
  over ``T`` (same end speed and distance as a constant acceleration); a yaw
  change -> ``turn`` by the same angle in the same ``T``, the rate ramping in
  and out over ``transition`` (at most ``T/4``) with the peak rate raised to
  ``angle / (T - transition)`` so the duration matches;
* a *pitch group* (commands from pitch 0 until pitch is 0 again, at constant
  speed ``V``, yaw and roll 0) -> one ``climb``/``descend`` of the group's
  duration ``D`` whose height change is gnss-ins-sim's
  ``dh = sum V T (cos θ_a - cos θ_b) / (θ_b - θ_a)`` (pitch linear in time over
  each command), with the vertical speed ``dh / (D - Tb)`` and transition
  ``Tb`` the mean of the first and last command durations (at most ``D/2``).
  End altitude, speed, heading and time agree; our horizontal speed stays
  ``V`` where gnss-ins-sim's is ``V cos θ``, so the distance flown differs by
  ``sum V ∫ (1 - cos θ) dt`` (0.4 % of the climb length at 5 deg);
* a *roll group* (roll from 0 back to 0, level, constant speed and yaw) ->
  one ``roll`` manoeuvre to the largest roll angle with the same transition
  rule and the rest of the group as ``hold``.

Not expressible (an :class:`~strapdown.errors.InputError` naming the file,
line and column): an initial pitch or roll, initial ``vy``/``vz``, a command
changing yaw and speed at once, a speed change or turn during a pitch or roll
group, pitch and roll together, a roll group changing sign, a negative speed,
a file ending inside a group. Split such commands or use :mod:`strapdown`'s
own segments.

GPS visibility 0 becomes ``[gnss] outages`` (merged intervals [s]) when a
``gnss`` table is given to :func:`read_motion_def`.
"""
from __future__ import annotations

import csv
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from strapdown.config.units import G0
from strapdown.errors import InputError

__all__ = ["COMMAND_TYPES", "read_motion_def"]

#: Meaning of the command types 1-5.
COMMAND_TYPES = {1: "rates for the duration", 2: "absolute attitude and velocity",
                 3: "relative attitude and velocity", 4: "absolute attitude, relative velocity",
                 5: "relative attitude, absolute velocity"}
_INI = ("ini lat (deg)", "ini lon (deg)", "ini alt (m)", "ini vx_body (m/s)",
        "ini vy_body (m/s)", "ini vz_body (m/s)", "ini yaw (deg)", "ini pitch (deg)",
        "ini roll (deg)")
_CMD = ("command type", "yaw (deg)", "pitch (deg)", "roll (deg)", "vx_body (m/s)",
        "vy_body (m/s)", "vz_body (m/s)", "command duration (s)", "GPS visibility")
_EPS = 1e-9


@dataclass
class _Cmd:
    line: int
    yaw: float        # change [deg] over T
    pitch: float
    roll: float
    vx: float         # change [m/s]
    T: float
    gps: bool
    start: tuple      # (yaw, pitch, roll, vx) before


def _q(value: float, unit: str) -> str:
    return f"{float(value)!r} {unit}"


def _rows(path: str) -> list[tuple[int, list[str]]]:
    try:
        text = Path(path).read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise InputError("file not found", file=path) from None
    except OSError as exc:
        raise InputError(f"cannot read file: {exc.strerror or exc}", file=path) from None
    out = []
    for i, fields in enumerate(csv.reader(text.splitlines()), start=1):
        fields = [f.strip() for f in fields]
        if any(fields) and not fields[0].startswith("#"):
            while fields and fields[-1] == "":
                fields.pop()
            out.append((i, fields))
    return out


def _numbers(path: str, line: int, fields: list[str], names: tuple[str, ...],
             n_min: int) -> list[float]:
    if not n_min <= len(fields) <= len(names):
        missing = names[len(fields)] if len(fields) < len(names) else None
        what = f"the line ends before '{missing}'" if missing else "extra fields"
        raise InputError(f"{len(fields)} fields, expected {len(names)} ({what})", file=path,
                         row=line, column=missing)
    out = []
    for f, name in zip(fields, names):
        try:
            v = float(f)
        except ValueError:
            v = math.nan
        if not math.isfinite(v):
            raise InputError(f"not a number: '{f}'; expected a number", file=path, row=line,
                             column=name)
        out.append(v)
    return out


def _commands(path: str) -> tuple[list[float], list[_Cmd], int]:
    rows = _rows(path)
    if len(rows) < 4:
        raise InputError(f"{len(rows)} non-empty lines; a motion definition has an initial "
                         "state header and values, a command header and commands", file=path,
                         row=rows[-1][0] if rows else None)
    (l1, h1), (l2, v1), (l3, h3) = rows[:3]
    if not h1[0].lower().startswith("ini lat"):
        raise InputError(f"first line '{','.join(h1)[:60]}' is not the initial-state header "
                         f"'{','.join(_INI[:3])},...'", file=path, row=l1)
    if not h3[0].lower().startswith("command type"):
        raise InputError(f"line '{','.join(h3)[:60]}' is not the command header "
                         f"'{','.join(_CMD[:3])},...'", file=path, row=l3)
    ini = _numbers(path, l2, v1, _INI, len(_INI))
    if abs(ini[0]) > 90.0:
        raise InputError(f"latitude {ini[0]!r} deg outside [-90, 90]", file=path, row=l2,
                         column=_INI[0])
    state = [ini[6], ini[7], ini[8], ini[3]]        # yaw, pitch, roll, vx
    cmds = []
    for line, fields in rows[3:]:
        v = _numbers(path, line, fields, _CMD, len(_CMD) - 1)
        kind = v[0]
        if kind not in COMMAND_TYPES:
            raise InputError(f"command type {fields[0]}; expected 1..5 "
                             f"({'; '.join(f'{k} {d}' for k, d in COMMAND_TYPES.items())})",
                             file=path, row=line, column=_CMD[0])
        T = v[7]
        if not T > 0:
            raise InputError(f"command duration {T!r} s; expected > 0", file=path, row=line,
                             column=_CMD[7])
        att, vx = v[1:4], v[4]
        if kind == 1:
            d_att, d_v = [a * T for a in att], vx * T
        else:
            d_att = att if kind in (3, 5) else [a - s for a, s in zip(att, state[:3])]
            d_v = vx if kind in (3, 4) else vx - state[3]
        cmds.append(_Cmd(line, *d_att, d_v, T, len(v) < 9 or v[8] != 0.0, tuple(state)))
        state = [s + d for s, d in zip(state, [*d_att, d_v])]
        if state[3] < -_EPS:
            raise InputError(f"the speed becomes {state[3]:g} m/s; a negative (backward) "
                             "speed is not supported", file=path, row=line, column=_CMD[4])
    return ini, cmds, l2


def _pitch_dh(V: float, th_a: float, th_b: float, T: float) -> float:
    """Height gained at speed ``V`` with pitch linear from ``th_a`` to ``th_b`` [rad]."""
    if abs(th_b - th_a) < 1e-12:
        return V * T * math.sin(th_a)
    return V * T * (math.cos(th_a) - math.cos(th_b)) / (th_b - th_a)


def read_motion_def(path: str | os.PathLike, *, rate: float = 100.0, transition: float = 1.0,
                    gnss: dict[str, Any] | None = None, name: str | None = None,
                    seed: int = 0) -> dict[str, Any]:
    """Read a gnss-ins-sim motion definition as a scenario document.

    Parameters
    ----------
    path
        The motion-definition CSV (module notes).
    rate
        IMU sample rate [Hz] of ``[run]``.
    transition
        Ramp time [s] of turns (at most a quarter of the command).
    gnss
        Optional ``[gnss]`` table (e.g. ``{"rate": "1 Hz", "sigma_horizontal":
        "2 m"}``); the GPS-visibility-0 intervals are added as ``outages``.
    name, seed
        ``name`` (default: the file stem) and ``seed`` of the scenario.

    Returns
    -------
    dict
        ``{"name", "description", "seed", "run": {"rate"}, "trajectory":
        {"vehicle": "aircraft", "bank": "none", "max_acceleration",
        "max_lateral_acceleration", "start", "segments"}[, "gnss"]}``, quantities
        as strings with units, accepted by
        :class:`strapdown.workflows.simulate.Scenario`.

    Raises
    ------
    InputError
        One line naming the file, the line and the column (module notes).
    """
    fname = os.fspath(path)
    ini, cmds, ini_line = _commands(fname)
    lat, lon, alt, vx, vy, vz, yaw, pitch, roll = ini
    for value, col, what in ((vy, 4, "vy_body"), (vz, 5, "vz_body"), (pitch, 7, "pitch"),
                             (roll, 8, "roll")):
        if value != 0.0:
            raise InputError(f"initial {what} {value!r} must be 0: the profile starts level "
                             "and moving along its body x axis", file=fname, row=ini_line,
                             column=_INI[col])
    if vx < 0:
        raise InputError(f"initial vx_body {vx!r} m/s is negative", file=fname, row=ini_line,
                         column=_INI[3])
    segments: list[dict[str, Any]] = []
    need_acc, need_lat = G0, 2.0 * G0
    k = 0
    while k < len(cmds):
        c = cmds[k]
        yaw0, th0, ph0, V = c.start

        def fail(cmd: _Cmd, message: str, col: int) -> None:
            raise InputError(message, file=fname, row=cmd.line, column=_CMD[col])

        if abs(c.pitch) <= _EPS and abs(c.roll) <= _EPS:                  # level
            speed = max(0.0, V + c.vx)
            if abs(c.vx) > _EPS and abs(c.yaw) > _EPS:
                fail(c, "a yaw and a speed change in one command cannot be represented; "
                        "split it into two commands", 1)
            if abs(c.vx) > _EPS:
                segments.append({"type": "accelerate", "speed": _q(speed, "m/s"),
                                 "duration": _q(c.T, "s")})
                need_acc = max(need_acc, 1.875 * abs(c.vx) / c.T)
            elif abs(c.yaw) > _EPS:
                tb = min(transition, c.T / 4.0)
                r = math.radians(abs(c.yaw)) / (c.T - tb)
                segments.append({"type": "turn", "angle": _q(c.yaw, "deg"),
                                 "rate": _q(math.degrees(r), "deg/s"),
                                 "transition": _q(tb, "s")})
                need_lat = max(need_lat, V * r)
            elif V <= _EPS:
                segments.append({"type": "hold", "duration": _q(c.T, "s")})
            else:
                segments.append({"type": "cruise", "duration": _q(c.T, "s")})
            k += 1
            continue
        # a pitch or roll group: until the angle is back to 0
        axis = "pitch" if abs(c.pitch) > _EPS else "roll"
        col = 2 if axis == "pitch" else 3
        other, ocol = ("roll", 3) if axis == "pitch" else ("pitch", 2)
        if axis == "pitch" and V <= _EPS:
            fail(c, "pitching at rest: the profile pitches only with its flight path "
                    "(speed > 0)", col)
        group, angle = [], 0.0
        while True:
            if k >= len(cmds):
                fail(group[-1], f"the file ends with {axis} {angle:g} deg: a {axis} manoeuvre "
                                f"must return to 0", col)
            g = cmds[k]
            if abs(g.yaw) > _EPS or abs(g.vx) > _EPS or abs(getattr(g, other)) > _EPS:
                bad, bcol = (("yaw", 1) if abs(g.yaw) > _EPS else ("speed", 4)
                             if abs(g.vx) > _EPS else (other, ocol))
                fail(g, f"a {bad} change during a {axis} manoeuvre (from line "
                        f"{group[0].line if group else g.line}) cannot be represented; only "
                        f"level turns, speed changes and separate pitch or roll manoeuvres",
                     bcol)
            group.append(g)
            angle += getattr(g, axis)
            k += 1
            if abs(angle) <= _EPS:
                break
        D = sum(g.T for g in group)
        tb = min(0.5 * (group[0].T + group[-1].T), 0.5 * D)
        if axis == "pitch":
            dh, th = 0.0, 0.0
            for g in group:
                dh += _pitch_dh(V, math.radians(th), math.radians(th + g.pitch), g.T)
                th += g.pitch
            if abs(dh) <= 1e-9:
                segments.append({"type": "cruise", "duration": _q(D, "s")})
                continue
            w = abs(dh) / (D - tb)
            segments.append({"type": "climb" if dh > 0 else "descend", "duration": _q(D, "s"),
                             "vertical_speed": _q(w, "m/s"), "transition": _q(tb, "s")})
            need_acc = max(need_acc, 1.875 * w / tb)
        else:
            angles, th = [], 0.0
            for g in group[:-1]:
                th += g.roll
                angles.append(th)
            if min(angles) < -_EPS < _EPS < max(angles):
                fail(group[0], "a roll manoeuvre through both signs cannot be represented; "
                               "end it at 0 deg first", col)
            peak = max(angles, key=abs)
            segments.append({"type": "roll", "angle": _q(peak, "deg"),
                             "transition": _q(tb, "s"), "hold": _q(D - 2.0 * tb, "s")})
    doc: dict[str, Any] = {
        "name": name or Path(fname).stem,
        "description": f"gnss-ins-sim motion definition {Path(fname).name} "
                       f"({len(cmds)} commands)",
        "seed": int(seed),
        "run": {"rate": _q(rate, "Hz")},
        "trajectory": {
            "vehicle": "aircraft", "bank": "none",
            "max_acceleration": _q(need_acc * 1.001, "m/s**2"),
            "max_lateral_acceleration": _q(need_lat * 1.001, "m/s**2"),
            "start": {"lat": _q(lat, "deg"), "lon": _q(lon, "deg"), "alt": _q(alt, "m"),
                      "speed": _q(vx, "m/s"), "heading": _q(yaw, "deg"), "time": "0 s"},
            "segments": segments,
        },
    }
    if gnss is not None:
        outages, t = [], 0.0
        for c in cmds:
            if not c.gps:
                if outages and abs(outages[-1][1] - t) < 1e-9:
                    outages[-1][1] = t + c.T
                else:
                    outages.append([t, t + c.T])
            t += c.T
        table = dict(gnss)
        if outages:
            table["outages"] = [[_q(a, "s"), _q(b, "s")] for a, b in outages]
        doc["gnss"] = table
    return doc
