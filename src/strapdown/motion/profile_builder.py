"""Builder of a trajectory profile: segments (dataclasses of
:mod:`strapdown.motion.segments` or validated tables of
:mod:`strapdown.motion.profile_config`) to the ramps of the motion channels and the
vibration events of :mod:`strapdown.motion.profile_model`.

Every segment is checked against the vehicle limits (lateral and peak
acceleration, flight-path angle, ground altitude, vibration amplitudes) with an
error naming its key; the legs of ``waypoints`` are solved by integrating the
position of each trial leg.
"""
from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .. import earth
from ..config.units import G0
from .profile_config import _AXES, _MODIFIER_SCHEMAS, _fail, _num, _one_of, _SpecError
from .profile_model import _compile, _end_position, _integrate, _PositionError, _Ramp, _wrap
from .segments import SEGMENT_TYPES, Segment, Start

_MAX_FPA = math.radians(75.0)
_MAX_VIB_ANGLE = math.radians(10.0)
_WAYPOINT_TOL = 1e-6       # m


# ======================================================================================
# builder: segments -> ramps and vibration events
# ======================================================================================
def _modifier_dict(m: Any) -> dict | None:
    if m is None or isinstance(m, Mapping):
        return None if m is None else dict(m)
    if dataclasses.is_dataclass(m):
        return {f.name: getattr(m, f.name) for f in dataclasses.fields(m)}
    return m


def _segment_dict(seg: Any, i: int) -> dict[str, Any]:
    if isinstance(seg, Segment):
        d = {f.name: getattr(seg, f.name) for f in dataclasses.fields(seg)}
        d["type"] = seg.type
    elif isinstance(seg, Mapping):
        d = dict(seg)
    else:
        raise _SpecError(f"segments[{i}]", f"expected a Segment or a mapping, got "
                                           f"{type(seg).__name__}")
    for name in _MODIFIER_SCHEMAS:
        d[name] = _modifier_dict(d.get(name))
    return d


class _Builder:
    def __init__(self, start: Start, opt: NDArray, max_lat: float, max_acc: float,
                 ground: float, transition: float) -> None:
        self.opt = opt
        self.max_lat, self.max_acc = max_lat, max_acc
        self.ground, self.transition = ground, transition
        self.t = start.time
        self.u = start.speed
        self.psi = start.heading
        self.h = start.alt
        self.ramps: list[_Ramp] = []
        self.events: list[NDArray] = []
        self.spans: list[tuple] = []
        self.legs: list[tuple] = []      # (segment, point, t, lat, lon, alt) of waypoints
        self.index = 0
        # last point with a known position: (t, u, psi, lat, lon, h, ramps, events)
        self.known = (start.time, start.speed, start.heading, start.lat, start.lon, start.alt,
                      0, 0)

    # ---- helpers --------------------------------------------------------------------
    def _ramp(self, ch: int, t0: float, T: float, delta: float) -> None:
        if delta != 0.0:
            self.ramps.append(_Ramp(ch, t0, T, delta))

    def _transition(self, s: Mapping[str, Any]) -> float:
        v = _num(s, "transition", positive=True)
        return self.transition if v is None else v

    def _check_lateral(self, key: str, value: float, r: float) -> None:
        acc = self.u * r
        if acc > self.max_lat * (1.0 + 1e-12):
            if key == "radius":
                what = f"radius {value:g} m"
                hint = f"use a radius >= {self.u ** 2 / self.max_lat:.6g} m"
            else:
                what = f"rate {math.degrees(value):g} deg/s"
                hint = f"use a rate <= {math.degrees(self.max_lat / self.u):.6g} deg/s"
            _fail(key, f"{what} at speed {self.u:g} m/s needs a lateral acceleration of "
                       f"{acc:.4g} m/s^2 ({acc / G0:.3g} g) above max_lateral_acceleration "
                       f"{self.max_lat:.4g} m/s^2 ({self.max_lat / G0:.3g} g); {hint}")

    def _turn_rate(self, s: Mapping[str, Any], default_rate: float | None = None) -> float:
        key, val = _one_of(s, ("rate", "radius"), "how tight the turn is",
                           required=default_rate is None, positive=True)
        if key is None:
            key, val = "rate", default_rate
        if key == "radius":
            if not self.u > 0:
                _fail("radius", "a turn of given radius needs speed > 0 (the vehicle is at "
                                "rest; give rate instead)")
            r = self.u / val
        else:
            r = val
        self._check_lateral(key, val, r)
        return r

    @staticmethod
    def _plateau(total: float, peak: float, Tb: float) -> tuple[float, float]:
        """Peak value and hold time of an up-ramp / hold / down-ramp pulse of duration
        ``Tb`` ramps whose integral is ``total`` at ``|peak|`` (lower peak if short)."""
        t_at = abs(total) / peak
        if t_at >= Tb:
            return math.copysign(peak, total), t_at - Tb
        return total / Tb, 0.0

    def _climb_ramps(self, dh: float, wc: float, Tb: float, key: str, t0: float
                     ) -> tuple[list[_Ramp], float]:
        peak, hold = self._plateau(dh, wc, Tb)
        if math.atan2(abs(peak), self.u) > _MAX_FPA:
            _fail(key, f"flight-path angle {math.degrees(math.atan2(abs(peak), self.u)):.3g} deg "
                       f"above {math.degrees(_MAX_FPA):g} deg")
        acc = 1.875 * abs(peak) / Tb
        if acc > self.max_acc * (1.0 + 1e-12):
            _fail("transition", f"peak vertical acceleration {acc:.4g} m/s^2 above "
                                f"max_acceleration {self.max_acc:.4g} m/s^2; use a transition "
                                f">= {1.875 * abs(peak) / self.max_acc:.4g} s")
        t1 = t0 + Tb + hold
        return [_Ramp(2, t0, Tb, peak), _Ramp(2, t1, Tb, -peak)], t1 + Tb

    # ---- segments -----------------------------------------------------------------
    def add(self, i: int, s: dict[str, Any]) -> None:
        typ = s.get("type")
        if typ not in SEGMENT_TYPES:
            _fail("type", f"unknown segment type {typ!r}; expected one of "
                          f"{', '.join(SEGMENT_TYPES)}")
        t_start = self.t
        self.index = i
        getattr(self, "_seg_" + typ)(s)
        if typ in ("coning", "sculling", "vibration"):
            self._event(typ, s, t_start, self.t, "")
        for name in ("coning", "sculling", "vibration"):
            if s.get(name) is not None:
                if not isinstance(s[name], Mapping):
                    _fail(name, f"expected a table, got {s[name]!r}")
                self._event(name, s[name], t_start, self.t, name + ".")
        self.spans.append((i, typ, s.get("label"), t_start, self.t))

    def _seg_hold(self, s):
        T = _num(s, "duration", required=True, positive=True)
        if self.u != 0.0:
            _fail("type", f"hold needs the vehicle at rest but its speed is {self.u:g} m/s; "
                          "decelerate first (accelerate to speed 0)")
        self.t += T

    def _seg_accelerate(self, s):
        key, val = _one_of(s, ("speed", "delta_speed"), "the new speed")
        target = val if key == "speed" else self.u + val
        if target < 0:
            _fail(key, f"the speed would be {target:g} m/s; it must be >= 0")
        dv = target - self.u
        dkey, dval = _one_of(s, ("duration", "acceleration"), "how long", positive=True)
        if dkey == "duration":
            T = dval
        else:
            if dv == 0.0:
                _fail(dkey, "the speed does not change; use cruise")
            T = abs(dv) / dval
        peak = 1.875 * abs(dv) / T
        if peak > self.max_acc * (1.0 + 1e-12):
            _fail(dkey, f"peak acceleration {peak:.4g} m/s^2 ({peak / G0:.3g} g) above "
                        f"max_acceleration {self.max_acc:.4g} m/s^2; take at least "
                        f"{1.875 * abs(dv) / self.max_acc:.4g} s")
        self._ramp(0, self.t, T, dv)
        self.t += T
        self.u = self.u + dv

    def _seg_cruise(self, s):
        key, val = _one_of(s, ("duration", "distance"), "how long", positive=True)
        if key == "distance":
            if not self.u > 0:
                _fail("distance", "a cruise over a distance needs speed > 0")
            val = val / self.u
        self.t += val

    def _seg_turn(self, s):
        angle = _num(s, "angle", required=True)
        if angle == 0.0:
            _fail("angle", "the turn angle must be non-zero")
        if abs(angle) > 1000.0 * math.pi:
            _fail("angle", f"turn angle {math.degrees(angle):g} deg is too large")
        Tb = self._transition(s)
        r = self._turn_rate(s)
        peak, hold = self._plateau(angle, r, Tb)
        t1 = self.t + Tb + hold
        self._ramp(1, self.t, Tb, peak)
        self._ramp(1, t1, Tb, -peak)
        self.t = t1 + Tb
        self.psi += angle

    def _seg_climb(self, s, sign: float = 1.0):
        typ = "climb" if sign > 0 else "descend"
        other = "descend" if sign > 0 else "climb"
        if not self.u > 0:
            _fail("type", f"{typ} needs a horizontal speed > 0 (accelerate first)")
        vkey, vval = _one_of(s, ("vertical_speed", "flight_path_angle"), "the climb rate",
                             positive=True)
        if vkey == "flight_path_angle":
            if vval > _MAX_FPA:
                _fail(vkey, f"flight-path angle {math.degrees(vval):g} deg above "
                            f"{math.degrees(_MAX_FPA):g} deg")
            wc = self.u * math.tan(vval)
        else:
            wc = vval
        Tb = self._transition(s)
        tkey, tval = _one_of(s, ("altitude", "delta_altitude", "duration"), "how far")
        if tkey == "altitude":
            dh = tval - self.h
            if not sign * dh > 0:
                rel = "above" if sign > 0 else "below"
                _fail(tkey, f"altitude {tval:g} m is not {rel} the current altitude "
                            f"{self.h:g} m; use {other}")
        elif tkey == "delta_altitude":
            if not tval > 0:
                _fail(tkey, f"must be > 0 (the height {'gained' if sign > 0 else 'lost'}), "
                            f"got {tval:g}")
            dh = sign * tval
        else:
            if not tval > 0:
                _fail(tkey, f"must be > 0, got {tval:g}")
            if tval < 2.0 * Tb:
                _fail(tkey, f"duration {tval:g} s is shorter than the two transitions "
                            f"(2 x {Tb:g} s)")
            dh = sign * wc * (tval - Tb)
        if self.h + dh < self.ground - 1e-9:
            _fail(tkey, f"the {typ} ends at altitude {self.h + dh:g} m, below ground_altitude "
                        f"{self.ground:g} m (descends through the ground)")
        ramps, t_end = self._climb_ramps(dh, wc, Tb, vkey, self.t)
        self.ramps += ramps
        self.t = t_end
        self.h = self.h + dh

    def _seg_descend(self, s):
        self._seg_climb(s, -1.0)

    def _seg_roll(self, s, ch: int = 3):
        angle = _num(s, "angle", required=True)
        limit = math.pi if ch == 3 else _MAX_FPA
        if angle == 0.0 or abs(angle) > limit * (1 + 1e-12):
            _fail("angle", f"the angle must be non-zero and at most {math.degrees(limit):g} deg "
                           f"in size, got {math.degrees(angle):g} deg")
        hold = _num(s, "hold", nonneg=True) or 0.0
        key, val = _one_of(s, ("transition", "rate"), "how fast", required=False, positive=True)
        Tb = self.transition if key is None else (val if key == "transition"
                                                  else 1.875 * abs(angle) / val)
        t = self.t
        if s.get("doublet"):
            self._ramp(ch, t, Tb, angle)
            t1 = t + Tb + hold
            self._ramp(ch, t1, 2.0 * Tb, -2.0 * angle)
            t2 = t1 + 2.0 * Tb + hold
            self._ramp(ch, t2, Tb, angle)
            self.t = t2 + Tb
        else:
            self._ramp(ch, t, Tb, angle)
            t1 = t + Tb + hold
            self._ramp(ch, t1, Tb, -angle)
            self.t = t1 + Tb

    def _seg_pitch(self, s):
        self._seg_roll(s, 4)

    def _seg_coning(self, s):
        self._seg_cruise({"duration": _num(s, "duration", required=True, positive=True)})

    _seg_sculling = _seg_coning
    _seg_vibration = _seg_coning

    def _event(self, name: str, m: Mapping[str, Any], t0: float, t1: float, prefix: str):
        T = t1 - t0
        om = 2.0 * math.pi * _num(m, "frequency", required=True, positive=True, prefix=prefix)
        ramp = _num(m, "ramp", positive=True, prefix=prefix)
        if ramp is None:
            ramp = min(1.0, 0.25 * T)
        elif ramp > 0.5 * T * (1 + 1e-12):
            _fail(prefix + "ramp", f"ramp {ramp:g} s is longer than half the segment "
                                   f"({0.5 * T:g} s)")
        amp_a, ph_a, amp_l, ph_l = (np.zeros(3) for _ in range(4))

        def axis(default):
            a = m.get("axis") or default
            if a not in _AXES:
                _fail(prefix + "axis", f"axis must be one of x, y, z, got {a!r}")
            return _AXES[a]

        if name == "coning":
            amp = _num(m, "amplitude", required=True, prefix=prefix)
            k = axis("z")
            amp_a[(k + 1) % 3] = amp
            amp_a[(k + 2) % 3] = amp
            ph_a[(k + 2) % 3] = -0.5 * math.pi
        elif name == "sculling":
            k = axis("x")
            amp_a[k] = _num(m, "angular_amplitude", required=True, prefix=prefix)
            amp_l[(k + 1) % 3] = _num(m, "linear_amplitude", required=True, prefix=prefix)
            ph_l[(k + 1) % 3] = _num(m, "phase", prefix=prefix) or 0.0
        else:
            for key, arr in (("angular", amp_a), ("linear", amp_l), ("angular_phase", ph_a),
                             ("linear_phase", ph_l)):
                v = m.get(key)
                if v is None:
                    continue
                try:
                    vals = np.asarray(v, dtype=float).reshape(-1)
                except (TypeError, ValueError):
                    vals = np.zeros(0)
                if vals.size != 3 or not np.all(np.isfinite(vals)):
                    _fail(prefix + key, f"expected 3 finite numbers (x, y, z), got {v!r}")
                arr[:] = vals
            if not (np.any(amp_a) or np.any(amp_l)):
                _fail(prefix + "angular", "the vibration has no angular or linear amplitude")
        if np.abs(amp_a).sum() > _MAX_VIB_ANGLE * (1 + 1e-12):
            _fail(prefix + ("amplitude" if name == "coning" else
                            "angular_amplitude" if name == "sculling" else "angular"),
                  f"angular amplitudes add up to {math.degrees(np.abs(amp_a).sum()):.3g} deg, "
                  f"above {math.degrees(_MAX_VIB_ANGLE):g} deg")
        self.events.append(np.concatenate([[t0, t1, ramp, om], amp_a, ph_a, amp_l, ph_l]))

    # ---- waypoints ------------------------------------------------------------------
    def _window(self, ta, tb, u, psi, ramps, events, lat, lon, h):
        model = _compile(ta, tb, u, psi, ramps, events, self.opt)
        try:
            _integrate(model, lat, lon, h)
        except _PositionError as exc:
            _fail("type", f"{exc.message} (at t = {exc.t:.6g} s)")
        return _end_position(model)

    def _position_now(self) -> tuple[float, float, float]:
        t, u, psi, lat, lon, h, nr, ne = self.known
        if self.t == t:
            return lat, lon, h
        return self._window(t, self.t, u, psi, self.ramps[nr:], self.events[ne:], lat, lon, h)

    def _seg_waypoints(self, s):
        for name in _MODIFIER_SCHEMAS:
            if s.get(name) is not None:
                _fail(name, f"{name} cannot be superposed on waypoints; put it on a separate "
                            "segment")
        points = s.get("points")
        if isinstance(points, (str, bytes, Mapping)) or not isinstance(points, Sequence) or \
                not points:
            _fail("points", "expected a non-empty list of waypoints (lat, lon, alt)")
        pts = []
        for j, p in enumerate(points):
            key = f"points[{j}]"
            if isinstance(p, Mapping):
                vals = [p.get("lat"), p.get("lon"), p.get("alt")]
                names = [f"{key}.lat", f"{key}.lon", f"{key}.alt"]
            elif isinstance(p, Sequence) and 2 <= len(p) <= 3:
                vals = list(p) + [None] * (3 - len(p))
                names = [key] * 3
            else:
                _fail(key, f"expected (lat, lon[, alt]) or a table, got {p!r}")
            out = []
            for v, name, req in zip(vals, names, (True, True, False)):
                if v is None:
                    if req:
                        _fail(name, "missing latitude or longitude")
                    out.append(None)
                    continue
                if isinstance(v, bool) or not isinstance(v, (int, float, np.integer,
                                                             np.floating)) or \
                        not math.isfinite(float(v)):
                    _fail(name, f"expected a finite number, got {v!r}")
                out.append(float(v))
            if abs(out[0]) > math.radians(89.0):
                _fail(names[0], f"latitude {math.degrees(out[0]):g} deg beyond +-89 deg")
            pts.append((out, names))
        if s.get("speed") is not None:
            v = _num(s, "speed", positive=True)
            acc = _num(s, "acceleration", positive=True) or 1.0
            if v != self.u:
                self._seg_accelerate({"speed": v, "acceleration": acc})
        if not self.u > 0:
            _fail("speed", "waypoints need a speed > 0 (give speed)")
        r = self._turn_rate(s, default_rate=math.radians(3.0))
        wc = _num(s, "vertical_speed", positive=True) or 5.0
        Tb = self._transition(s)
        lat, lon, h = self._position_now()
        for j, ((plat, plon, palt), names) in enumerate(pts):
            alt = self.h if palt is None else palt
            if alt < self.ground - 1e-9:
                _fail(names[2], f"altitude {alt:g} m is below ground_altitude {self.ground:g} m")
            lat, lon, h = self._leg(f"points[{j}]", names[2], plat, plon, alt, r, wc, Tb,
                                    lat, lon, h)
            self.legs.append((self.index, j, self.t, plat, plon, alt))
        self.known = (self.t, self.u, self.psi, lat, lon, h, len(self.ramps), len(self.events))

    def _leg(self, key, alt_key, plat, plon, alt, r, wc, Tb, lat, lon, h):
        u, psi0, t0 = self.u, self.psi, self.t
        dh = alt - self.h
        if dh != 0.0:
            climb, t_climb = self._climb_ramps(dh, wc, Tb, "vertical_speed", t0)
        else:
            climb, t_climb = [], t0

        def turn(delta):
            if delta == 0.0:
                return [], 0.0
            peak, hold = self._plateau(delta, r, Tb)
            return [_Ramp(1, t0, Tb, peak), _Ramp(1, t0 + Tb + hold, Tb, -peak)], 2 * Tb + hold

        r_m, r_n = earth.radii_of_curvature(plat)
        r_m, r_n = float(r_m), float(r_n)
        dn = (plat - lat) * (r_m + alt)
        de = _wrap(plon - lon) * (r_n + alt) * math.cos(plat)
        delta = _wrap(math.atan2(de, dn) - psi0)
        ts = max(math.hypot(dn, de) / u - turn(delta)[1], 0.0)
        for _ in range(60):
            tr, t_turn = turn(delta)
            t_leg = t_turn + ts
            end = self._window(t0, t0 + t_leg, u, psi0, tr + climb, [], lat, lon, h)
            mn = (end[0] - plat) * (r_m + alt)
            me = _wrap(end[1] - plon) * (r_n + alt) * math.cos(plat)
            if math.hypot(mn, me) <= _WAYPOINT_TOL:
                break
            psl = psi0 + delta
            along = mn * math.cos(psl) + me * math.sin(psl)
            cross = -mn * math.sin(psl) + me * math.cos(psl)
            ts -= along / u
            if ts < 0.0:
                _fail(key, "the waypoint cannot be reached: it is too close for the turn "
                           f"(about {u / r:.4g} m radius) from the current track")
            delta -= cross / max(u * ts, u / r)
        else:
            _fail(key, "cannot solve the leg to this waypoint (too close for the turn?)")
        if t_climb > t0 + t_leg + 1e-9:
            _fail(alt_key, f"the altitude change of {dh:g} m takes {t_climb - t0:.4g} s at "
                           f"vertical_speed {wc:g} m/s but the leg takes {t_leg:.4g} s; raise "
                           "vertical_speed or move the waypoint")
        self.ramps += tr + climb
        self.t = t0 + t_leg
        self.psi = psi0 + delta
        self.h = alt
        return end
