"""One run of one sensor triad: the random states that :meth:`ImuModel.apply` advances.

``_TriadRun`` holds the per-run constants and states of one triad of
:class:`strapdown.imu.model.ImuModel` — turn-on bias, Gauss–Markov banks
(``_GmBank``: the single Gauss–Markov bias advanced every sample and the flicker
components with their nodes every ``L_q`` samples, :func:`_flicker_steps`), random
walk, white noise, saturation and quantizer residual — and calls the numba kernels
(:mod:`strapdown.imu._kernels`) chunk by chunk (:data:`CHUNK` rows). The parametrization
of each term is in :mod:`strapdown.imu.triad`, the order of the random draws in
:mod:`strapdown.imu.model`.
"""
from __future__ import annotations

import math

import numpy as np

from strapdown.imu import _kernels as _k
from strapdown.imu.noise_processes import FLICKER_STEP_RATIO
from strapdown.imu.triad import TriadErrors

#: Rows per chunk of the kernels (does not change the result).
CHUNK = 1 << 14


def _flicker_steps(tau: np.ndarray, dt: float) -> np.ndarray:
    """Node spacing ``L`` [samples] of each flicker component (a power of two)."""
    ratio = np.asarray(tau, dtype=float) / (FLICKER_STEP_RATIO * dt)
    e = np.floor(np.log2(np.maximum(ratio, 1.0))).astype(np.int64)
    return np.left_shift(np.int64(1), np.minimum(e, 52))


class _GmBank:
    """``M`` Gauss–Markov components per axis, each with nodes every ``L_q`` samples."""

    def __init__(self, tau: np.ndarray, sigma: np.ndarray, driving: np.ndarray,
                 steps: np.ndarray, dt: float, gen: np.random.Generator) -> None:
        tau = np.broadcast_to(np.asarray(tau, dtype=float), sigma.shape)
        self.steps = np.ascontiguousarray(steps, dtype=np.int64)
        self.masks = self.steps - 1
        self.inv_steps = 1.0 / self.steps.astype(float)
        h = (self.steps * dt)[:, None]
        finite = np.isfinite(tau)
        safe_tau = np.where(finite, tau, 1.0)
        sig = np.where(finite, sigma, 0.0)
        self.phi = np.ascontiguousarray(np.where(finite, np.exp(-h / safe_tau), 1.0))
        c_gm = sig * np.sqrt(-np.expm1(-2.0 * h / safe_tau))
        self.c = np.ascontiguousarray(np.where(finite, c_gm, driving * np.sqrt(h)))
        self.z = np.ascontiguousarray(sig * gen.standard_normal(sig.shape))
        self.a = self.z.copy()
        self.gen = gen
        self.buf = np.empty(3 * int(np.sum(CHUNK // self.steps + 1)))

    def run(self, start: int, stop: int, inc: bool, out: np.ndarray, add: bool) -> None:
        lo, hi = max(start, 1) - 1, stop - 1   # rows k = m + 1 with m % L == 0 draw
        need = 0
        if hi > lo:
            need = 3 * int(np.sum((hi + self.masks) // self.steps
                                  - (lo + self.masks) // self.steps))
        if need > self.buf.size:
            self.buf = np.empty(need)
        w = self.buf[:need]
        self.gen.standard_normal(out=w)
        used = _k.gm_bank(start, stop, inc, self.masks, self.inv_steps, self.phi, self.c,
                          self.a, self.z, w, out, add)
        if used != need:  # pragma: no cover - internal consistency
            raise RuntimeError(f"Gauss-Markov bank used {used} normals, drew {need}")


class _TriadRun:
    """Per-run constants and states of one triad (internal)."""

    def __init__(self, p: TriadErrors, dt: float, filt: tuple | None,
                 gens: dict[str, np.random.Generator], temp_const: float | None,
                 temp_used: bool) -> None:
        self.p = p
        self.sens = np.ascontiguousarray(p.sensitive_axes())
        self.filt = filt
        self.zi = None
        bias0 = np.array(p.bias, dtype=float)
        if (p.bias_turn_on > 0).any():
            bias0 = bias0 + p.bias_turn_on * gens["turn_on"].standard_normal(3)
        sf1 = 1.0 + np.array(p.scale_factor, dtype=float)
        if temp_const is not None:
            bias0 = bias0 + p.bias_temperature * temp_const
            sf1 = sf1 + p.scale_factor_temperature * temp_const
        self.bias0, self.sf1 = bias0, sf1
        self.asym = np.array(p.scale_factor_asymmetry)
        self.quad = np.array(p.scale_factor_quadratic)
        self.use_temp = temp_used and bool((p.bias_temperature != 0).any()
                                           or (p.scale_factor_temperature != 0).any())
        self.bias_t = np.array(p.bias_temperature)
        self.sf_t = np.array(p.scale_factor_temperature)
        # Gauss-Markov banks: the single GM (every sample) and the flicker components
        self.banks = []
        if (p.gm_driving > 0).any():
            self.banks.append(_GmBank(p.gm_tau[None, :], np.asarray(p.gm_sigma)[None, :],
                                      p.gm_driving[None, :], np.ones(1, np.int64), dt,
                                      gens["gm"]))
        ftau = p.flicker_tau
        if ftau.size:
            self.banks.append(_GmBank(ftau[:, None], p.flicker_sigma, np.zeros((ftau.size, 3)),
                                      _flicker_steps(ftau, dt), dt, gens["flicker"]))
        self.use_gm = bool(self.banks)
        self.use_rw = bool((p.random_walk > 0).any())
        self.rw_c = p.random_walk * math.sqrt(dt)
        self.rw_state = np.zeros(3)
        self.gen_rw = gens["random_walk"]
        self.use_wh = bool((p.white_noise > 0).any())
        self.wh_c = p.white_noise / math.sqrt(dt)
        self.gen_wh = gens["white"]
        self.use_sat = bool(np.isfinite(p.measurement_range).any())
        self.hi = np.array(p.measurement_range)
        self.lo = -self.hi
        self.use_q = bool((p.quantization > 0).any())
        self.lsb = np.array(p.quantization)
        self.resid = np.zeros(3)
        if self.use_q:
            self.resid = self.lsb * gens["quantizer"].uniform(-0.5, 0.5, 3)
        self.buf_gm = np.empty((CHUNK, 3)) if self.use_gm else np.zeros((1, 3))
        self.buf_rw = np.empty((CHUNK, 3)) if self.use_rw else np.zeros((1, 3))
        self.buf_wh = np.empty((CHUNK, 3)) if self.use_wh else np.zeros((1, 3))

    def filter(self, s: np.ndarray) -> np.ndarray:
        if self.filt is None:
            return s
        from scipy import signal
        b, a = self.filt
        if self.zi is None:
            self.zi = signal.lfilter_zi(b, a)[None, :] * s[:, :1]
        y, self.zi = signal.lfilter(b, a, s, axis=1, zi=self.zi)
        return y

    def errors(self, s, start, stop, k0, inc, dt, temp, t_ref, out) -> None:
        c = stop - start
        for i, bank in enumerate(self.banks):
            bank.run(start, stop, inc, self.buf_gm, i > 0)
        if self.use_rw:
            self.gen_rw.standard_normal(out=self.buf_rw[:c])
        if self.use_wh:
            self.gen_wh.standard_normal(out=self.buf_wh[:c])
        _k.apply_errors(s, start, stop, k0, inc, dt,
                        self.bias0, self.sf1, self.asym, self.quad,
                        temp, self.use_temp, t_ref, self.bias_t, self.sf_t,
                        self.buf_gm, self.use_gm,
                        self.rw_c, self.rw_state, self.buf_rw, self.use_rw,
                        self.wh_c, self.buf_wh, self.use_wh,
                        self.lo, self.hi, self.use_sat,
                        self.lsb, self.resid, self.use_q, out)
