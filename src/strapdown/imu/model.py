r"""Error model of a strapdown IMU: gyro and accelerometer triads at a sensor rate.

Measurement equation
--------------------
For each triad (gyros: input ``w`` = ideal ``omega_ib_b`` [rad/s];
accelerometers: input ``f`` = ideal specific force [m/s²]) and each sensitive
axis ``i`` (thesis §3.5, eq. 3.42-3.43, extended with the error groups of
§3.4; Titterton & Weston 2004 §4.2, §6.2; Groves 2013 §4.4)::

    s_i = e_i . v_i                                 sensed input
          (gyro:  v_i = w,   plus (G f)_i           g-sensitivity)
          (accel: v_i = f + dw/dt x r_i + w x (w x r_i)     size effect)
    s_i <- H(s_i)                                   limited bandwidth (optional)
    y_i = s_i (1 + k_i + k_T,i dT + a_i sgn s_i) + q_i s_i^2      scale factor
          + b_i + b_on,i + b_T,i dT + b_F,i(t) + b_GM,i(t) + b_RW,i(t)   biases
          + white noise
    y_i <- clip(y_i, -range_i, +range_i)            saturation
    output = Q(y_i dt)  (increments) or  Q(y_i dt)/dt  (rates)     quantization

``e_i`` is the row ``i`` of :meth:`TriadErrors.sensitive_axes` (misalignment
plus a general cross-coupling matrix), ``dT = T - T_ref`` the temperature
offset. Everything inside is SI; catalogue units (°/h, °/√h, mg, µg/√Hz,
ppm, arcsec) appear only in configuration tables and presets and are
converted once (:func:`strapdown.config.units.parse_quantity`).

The parts of the model live in their own modules: the error parameters of one triad
(misalignment geometry, scale factor, the stochastic bias terms and their
parametrization) in :mod:`strapdown.imu.triad`; the bias-instability processes
(Gauss–Markov Allan variance, flicker design, catalogue ``B`` and the Allan deviation)
in :mod:`strapdown.imu.noise_processes`; the sensor dynamics in
:mod:`strapdown.imu.transfer_function`; the ``[imu]`` table in
:mod:`strapdown.imu.model_config`; the per-run states of a triad in
:mod:`strapdown.imu.triad_simulation`; the speed benchmark in
:mod:`strapdown.imu.benchmark`.

Increments, rates and the first row
-----------------------------------
``kind="increments"``: arrays of ``dtheta`` [rad] and ``dv`` [m/s] over
``(t_{k-1}, t_k]``; row 0 is the initial time, is not used and is returned
as zeros. ``kind="rates"``: samples ``w(t_k)``, ``f(t_k)``. The model works
on the rate form (``increment/dt``, the interval mean) and returns the
``output`` kind; if ``output`` differs from ``kind`` the ideal input is
converted first (increments→rates: ``dtheta_k/dt`` at ``t_k``, row 0 copies
row 1; rates→increments: trapezoid ``(w_{k-1} + w_k) dt/2``), which is
accurate to ``O(dt²)`` only.

Bandwidth: a continuous transfer function (:class:`TransferFunction`; the
thesis gyro by default) discretized at the sensor rate by the bilinear
transform, prewarped at its bandwidth frequency, applied per axis to the
sensed input ``s`` with :func:`scipy.signal.lfilter`, starting in steady state
for the first sample (no start-up transient). Noise and biases are added
after it (datasheet noise is specified at the output).

Quantization: ``quantization`` is the LSB of the *increment* (rad, m/s).
The quantizer integrates as a real integrating sensor does: the residual
(true minus output) is carried to the next sample, so each output increment
differs from the true one by less than one LSB and the running sums by at
most half an LSB plus the initial residual (drawn uniformly in ±LSB/2), i.e.
less than one LSB at all times. For ``output="rates"`` the increment
``y dt`` is quantized and divided by ``dt``.

Size effect: accelerometer ``i`` at ``r_i`` [m] (row ``i`` of ``lever_arms``)
senses ``f + dw/dt × r_i + w × (w × r_i)``; ``w`` is the ideal rate and
``dw/dt`` the central difference of the ideal (noise-free) rate sequence —
acceptable since the input is smooth; for increments it is the interval mean
of ``dw/dt`` to second order.

Random numbers and reproducibility
----------------------------------
All random numbers come from the ``rng`` given to :meth:`ImuModel.apply`:
it is called once, ``rng.integers(0, 2**32, size=4, dtype=np.uint64)``, and
the four words seed a :class:`numpy.random.SeedSequence` spawned into twelve
:class:`~numpy.random.PCG64` streams, in this order::

    0 gyro turn-on   1 gyro GM   2 gyro random walk   3 gyro white   4 gyro quantizer
    5 accel turn-on  6 accel GM  7 accel random walk  8 accel white  9 accel quantizer
    10 gyro flicker  11 accel flicker

Per stream (only if its term is non-zero on some axis): turn-on:
``standard_normal(3)``; GM: ``standard_normal(3)`` (initial state) then
``standard_normal((m, 3))`` for consecutive chunks of rows covering rows
``0..n-1`` (row 0 unused); flicker: ``standard_normal((M, 3))`` (initial
nodes) then, chunk by chunk, one normal per component node and axis in the
order (row, component, axis), the next node of component ``q`` being drawn
at the rows ``k = j L_q + 1``; random walk and white noise: the same chunks
as GM; quantizer: ``uniform(-0.5, 0.5, 3)``. Draws are sequential, so the result does
not depend on the chunk size, the same seed gives bit-identical output, a
shorter run is a prefix of a longer one (except the last row's size-effect
difference), and switching one term on or off leaves the others' realizations
unchanged.

References
----------
Thesis (Ukrainian), §3.4 (error groups, Table 3.1, RVG bandwidth 40 Hz at the
0.707 level with resonant peak 1.3, quantization, STIM300/ADIS16485) and §3.5
(measurement model, misalignment angles α_i, β_i, Fig. 3.7). IEEE Std 952-1997
(gyro noise terms, Allan variance). Titterton & Weston, *Strapdown Inertial
Navigation Technology*, 2nd ed. (2004), ch. 4, 6. Groves, *Principles of GNSS,
Inertial, and Multisensor Integrated Navigation Systems*, 2nd ed. (2013), §4.4.
"""
from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from strapdown.config import ConfigError, validate
from strapdown.imu import _kernels as _k
from strapdown.imu.model_config import (IMU_SCHEMA, _convert_triad, _drop_none, _merge_triad,
                                        _parse_rate)
from strapdown.imu.noise_processes import FLICKER_FLOOR, FLICKER_STEP_RATIO
from strapdown.imu.triad import _UNITS, TriadErrors, _build_triad, _json
from strapdown.imu.triad_simulation import CHUNK, _TriadRun


__all__ = ["ImuModel"]

_STREAMS = ("turn_on", "gm", "random_walk", "white", "quantizer")


def _as_n3(x: Any, name: str) -> np.ndarray:
    arr = np.ascontiguousarray(x, dtype=np.float64)
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ValueError(f"{name}: expected an array of shape (n, 3), got {arr.shape}")
    if not np.isfinite(arr).all():
        raise ValueError(f"{name}: contains non-finite values")
    return arr


def _convert_kind(x: np.ndarray, kind: str, output: str, dt: float) -> np.ndarray:
    if kind == output:
        return x
    y = np.empty_like(x)
    if kind == "increments":  # -> rates: interval mean at t_k; row 0 copies row 1
        np.multiply(x, 1.0 / dt, out=y)
        if len(x) > 1:
            y[0] = y[1]
        else:
            y[0] = 0.0
    else:  # rates -> increments: trapezoid
        y[0] = 0.0
        y[1:] = 0.5 * (x[1:] + x[:-1]) * dt
    return y


class ImuModel:
    """IMU error model: a gyro triad and an accelerometer triad sampled at ``rate``.

    Parameters
    ----------
    gyro, accel
        :class:`TriadErrors` in SI (use ``TriadErrors()`` for an ideal triad).
    rate
        Sensor sampling rate [Hz].
    reference_temperature
        Temperature [°C] at which the temperature terms vanish.
    name, source
        Preset name and citation (recorded by :meth:`describe`).

    Notes
    -----
    See the module docstring for the measurement equation and the order of
    random draws; :meth:`from_preset` and :meth:`from_config` build a model
    from catalogue values.
    """

    def __init__(self, gyro: TriadErrors, accel: TriadErrors, rate: float, *,
                 reference_temperature: float = 25.0, name: str | None = None,
                 source: str | None = None) -> None:
        if not isinstance(gyro, TriadErrors) or not isinstance(accel, TriadErrors):
            raise TypeError("gyro and accel must be TriadErrors")
        rate = float(rate)
        if not (rate > 0 and math.isfinite(rate)):
            raise ValueError("rate must be positive and finite")
        if (accel.g_sensitivity != 0).any():
            raise ValueError("g_sensitivity applies to gyros only")
        if (gyro.lever_arms != 0).any():
            raise ValueError("lever_arms apply to accelerometers only")
        self.gyro = gyro
        self.accel = accel
        self.rate = rate
        self.dt = 1.0 / rate
        self.reference_temperature = float(reference_temperature)
        self.name = name
        self.source = source
        self._filters = {k: (None if t.bandwidth is None else t.bandwidth.discretize(rate))
                         for k, t in (("gyro", gyro), ("accel", accel))}

    def __repr__(self) -> str:
        return f"ImuModel(name={self.name!r}, rate={self.rate:g})"

    # -- construction from catalogue values
    @classmethod
    def from_preset(cls, name: str, **overrides: Any) -> ImuModel:
        """Model of a preset of :data:`strapdown.imu.presets.PRESETS`.

        ``overrides`` are ``[imu]`` keys in catalogue units, e.g.
        ``from_preset("stim300", rate="1000 Hz", gyro={"arw": "0.2 deg/sqrt(h)"})``
        (a number for ``rate`` is taken in Hz). Unknown preset -> ConfigError.
        """
        table: dict[str, Any] = {"preset": name}
        for key, value in overrides.items():
            if key == "rate" and isinstance(value, (int, float)) and not isinstance(value, bool):
                value = f"{float(value)!r} Hz"
            table[key] = value
        return cls.from_config(table, source="from_preset")

    @classmethod
    def from_config(cls, table: Mapping[str, Any], source: str | None = "<config>") -> ImuModel:
        """Validate an ``[imu]`` table (:data:`IMU_SCHEMA`) and build the model.

        With ``preset``, the preset's values are the defaults and the table's
        keys override them (giving one of ``bias_instability``,
        ``bias_gm_sigma``, ``bias_gm_driving`` replaces the preset's in-run
        bias together with its ``bias_correlation_time``,
        ``bias_instability_model`` and ``bias_instability_range``; giving only
        these qualifiers changes how the preset's value is modelled, e.g.
        ``{bias_instability_model = "gauss_markov", bias_correlation_time =
        "100 s"}``; giving ``bandwidth`` or ``transfer_function`` replaces the
        preset's dynamics; ``false`` switches bandwidth, quantization or range
        off).

        ``bias_instability`` is the IEEE-952 ``B``: by default the flicker
        model (Allan floor ``0.664 B`` over ``bias_instability_range``, no
        correlation time); with ``bias_instability_model = "gauss_markov"``
        one GM process of ``bias_correlation_time`` τ whose Allan deviation
        peaks at ``0.664 B`` (``gm_sigma = 0.664 B / GM_ALLAN_PEAK``).

        Raises
        ------
        ConfigError
            Unknown key (with the closest known key), missing unit, wrong
            dimension, unknown preset (listing the names), inconsistent
            combination — naming the dotted key.
        """
        from strapdown.imu.presets import get_preset

        user = validate(_drop_none(table), IMU_SCHEMA, source, prefix="imu")
        si = {kind: _convert_triad(user[kind], kind, source, f"imu.{kind}")
              for kind in ("gyro", "accel")}
        name = user["preset"]
        rate = _parse_rate(user["rate"], source)
        t_ref = user["reference_temperature"]
        cite = None
        if name is not None:
            preset = get_preset(name, source=source, key="imu.preset")
            psrc = f"preset '{preset.name}'"
            ptab = validate(preset.table(), IMU_SCHEMA, psrc, prefix="imu")
            for kind in ("gyro", "accel"):
                base = _convert_triad(ptab[kind], kind, psrc, f"imu.{kind}")
                si[kind] = _merge_triad(base, si[kind])
            rate = _parse_rate(ptab["rate"], psrc) if rate is None else rate
            t_ref = ptab["reference_temperature"] if t_ref is None else t_ref
            name, cite = preset.name, preset.source
        if rate is None:
            raise ConfigError("missing required key 'imu.rate' (a frequency such as "
                              "'2000 Hz'; or give a preset)", file=source, key="imu.rate")
        gyro = _build_triad(si["gyro"], "gyro", source, "imu.gyro")
        accel = _build_triad(si["accel"], "accel", source, "imu.accel")
        try:
            return cls(gyro, accel, rate, reference_temperature=25.0 if t_ref is None else t_ref,
                       name=name, source=cite)
        except ValueError as exc:
            raise ConfigError(str(exc), file=source, key="imu") from None

    # -- applying errors
    def apply(self, t: Any, gyro: Any, accel: Any, kind: str = "increments",
              rng: np.random.Generator | None = None, output: str | None = None,
              temperature: Any = None) -> tuple[np.ndarray, np.ndarray]:
        """Corrupt ideal IMU output with the modelled errors.

        Parameters
        ----------
        t
            Sample times [s], shape ``(n,)``, spaced ``1/rate`` (checked to
            1e-6 relative); ``None`` to skip the check.
        gyro, accel
            Ideal ``(n, 3)`` arrays: increments ``dtheta`` [rad], ``dv`` [m/s]
            over ``(t_{k-1}, t_k]`` (row 0 unused) or rates [rad/s], [m/s²].
        kind
            ``"increments"`` or ``"rates"``: what ``gyro`` and ``accel`` are.
        rng
            :class:`numpy.random.Generator`, the only source of randomness
            (called once; see the module docstring for the streams).
        output
            Kind of the result; default the same as ``kind``.
        temperature
            Sensor temperature [°C]: a constant or an array ``(n,)``; ``None``
            means the reference temperature.

        Returns
        -------
        (gyro_meas, accel_meas)
            New ``(n, 3)`` float64 arrays of the ``output`` kind (row 0 of
            increments is zero).
        """
        if kind not in ("increments", "rates"):
            raise ValueError(f"kind must be 'increments' or 'rates', got {kind!r}")
        output = kind if output is None else output
        if output not in ("increments", "rates"):
            raise ValueError(f"output must be 'increments' or 'rates', got {output!r}")
        if not isinstance(rng, np.random.Generator):
            raise TypeError("rng must be a numpy.random.Generator "
                            "(e.g. np.random.default_rng(seed))")
        g = _as_n3(gyro, "gyro")
        a = _as_n3(accel, "accel")
        n = len(g)
        if len(a) != n:
            raise ValueError(f"gyro and accel lengths differ ({n} and {len(a)})")
        if t is not None:
            t = np.asarray(t, dtype=float)
            if t.shape != (n,):
                raise ValueError(f"t: expected shape ({n},), got {t.shape}")
            if n > 1:
                dev = np.max(np.abs(np.diff(t) - self.dt))
                if not dev <= 1e-6 * self.dt:
                    raise ValueError(f"t is not sampled at the sensor rate {self.rate:g} Hz "
                                     f"(max deviation {dev:.3g} s)")
        temp_arr = np.zeros(1)
        temp_const = None
        if temperature is not None:
            tv = np.asarray(temperature, dtype=float)
            if tv.ndim == 0:
                temp_const = float(tv) - self.reference_temperature
            elif tv.shape == (n,):
                temp_arr = np.ascontiguousarray(tv)
            else:
                raise ValueError(f"temperature: expected a scalar or shape ({n},), got {tv.shape}")
            if not np.isfinite(tv).all():
                raise ValueError("temperature: not finite")
        g = _convert_kind(g, kind, output, self.dt)
        a = _convert_kind(a, kind, output, self.dt)

        ss = np.random.SeedSequence(rng.integers(0, 2**32, size=4, dtype=np.uint64).tolist())
        ns = len(_STREAMS)
        gens = [np.random.Generator(np.random.PCG64(c)) for c in ss.spawn(2 * ns + 2)]
        temp_used = temperature is not None and temp_const is None
        runs = []
        for i, (key, p) in enumerate((("gyro", self.gyro), ("accel", self.accel))):
            streams = dict(zip(_STREAMS, gens[i * ns:(i + 1) * ns]))
            streams["flicker"] = gens[2 * ns + i]
            runs.append(_TriadRun(p, self.dt, self._filters[key], streams, temp_const, temp_used))
        out_g = np.empty((n, 3))
        out_a = np.empty((n, 3))
        inc = output == "increments"
        k0 = 1 if inc else 0
        if n <= k0:
            out_g[:] = 0.0
            out_a[:] = 0.0
            return out_g, out_a
        scale = 1.0 / self.dt if inc else 1.0
        use_lever = bool((self.accel.lever_arms != 0).any())
        use_gs = bool((self.gyro.g_sensitivity != 0).any())
        gsens = np.ascontiguousarray(self.gyro.g_sensitivity)
        lever = np.ascontiguousarray(self.accel.lever_arms)
        rg, ra = runs
        s_g = np.empty((3, CHUNK))
        s_a = np.empty((3, CHUNK))
        for start in range(0, n, CHUNK):
            stop = min(n, start + CHUNK)
            c = stop - start
            _k.sense_gyro(g, a, scale, k0, start, stop, rg.sens, gsens, use_gs, s_g)
            _k.sense_accel(g, a, scale, k0, n, self.dt, start, stop, ra.sens, lever, use_lever,
                           s_a)
            yg = np.ascontiguousarray(rg.filter(s_g[:, :c]))
            ya = np.ascontiguousarray(ra.filter(s_a[:, :c]))
            rg.errors(yg, start, stop, k0, inc, self.dt, temp_arr,
                      self.reference_temperature, out_g)
            ra.errors(ya, start, stop, k0, inc, self.dt, temp_arr,
                      self.reference_temperature, out_a)
        return out_g, out_a

    # -- records
    def discrete_filters(self) -> dict[str, tuple[np.ndarray, np.ndarray] | None]:
        """Discrete ``(b, a)`` of each triad's bandwidth filter at the sensor rate (or None)."""
        return {k: (None if v is None else (v[0].copy(), v[1].copy()))
                for k, v in self._filters.items()}

    def describe(self) -> dict[str, Any]:
        """Fully resolved parameters in SI, JSON-serializable (for scenario.json)."""
        out: dict[str, Any] = {
            "model": "strapdown.imu.ImuModel",
            "preset": self.name,
            "source": self.source,
            "rate_hz": self.rate,
            "dt_s": self.dt,
            "reference_temperature_degC": self.reference_temperature,
        }
        for key, triad in (("gyro", self.gyro), ("accel", self.accel)):
            d = triad.describe()
            filt = self._filters[key]
            if filt is not None:
                d["bandwidth"]["discrete_b"] = _json(filt[0])
                d["bandwidth"]["discrete_a"] = _json(filt[1])
            d["units"] = dict(_UNITS[key])
            out[key] = d
        out["random_streams"] = ([f"{t}.{s}" for t in ("gyro", "accel") for s in _STREAMS]
                                 + ["gyro.flicker", "accel.flicker"])
        out["conventions"] = {
            "misalignment": "e_i = cos(beta_i)(cos(alpha_i) u_i + sin(alpha_i) u_j) + "
                            "sin(beta_i) u_k, (i,j,k) cyclic",
            "gauss_markov": "db/dt = -b/tau + gm_driving n(t); gm_driving^2 = 2 gm_sigma^2 / tau",
            "bias_instability": f"IEEE-952 B: flicker, Allan deviation flat at "
                                f"{FLICKER_FLOOR!r} B over bias_instability_range "
                                "(sum of Gauss-Markov components flicker_tau, flicker_sigma)",
            "flicker_nodes": f"component tau advanced every L samples, L = largest power "
                             f"of 2 with L dt <= tau / {FLICKER_STEP_RATIO!r}, linear between",
            "scale_factor": "y = s (1 + k + a sgn s) + q s^2",
            "quantization": "LSB of the increment, residual carried",
            "white_noise": "increments sigma = N sqrt(dt); rates sigma = N / sqrt(dt)",
        }
        return out
