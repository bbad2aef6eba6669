r"""Requirement synthesis for the improved navigation computer (thesis sec. 3.4, conclusions).

Given an accuracy criterion (default the thesis's: total drift of the modelled inertial
frame <= 0.1 arcsec/s at 3σ, accelerometer-equivalent error <= 3e-5 g, ±400 °/s, ±100 g,
motion spectrum 0–200 Hz) and a motion class, :func:`synthesize_requirements` finds the
permissible sensor parameters (minimum gyro bandwidth, maximum LSB, bias and noise limits)
and computer parameters (minimum order N of the N-sample coning algorithm, maximum cycle,
minimum word length), each with its margin, and :func:`verify_requirements` checks the
result by simulating the critical coning motion (:func:`simulate_coning_drift`).

Motion class
------------
Coning of half-angle θ at frequency f ∈ [f_lo, f_hi] with the largest cone the class
allows, ``θ(f) = min(θ_max, asin(ω_max / Ω))``, Ω = 2πf: every drift term below grows
with θ, so this envelope is the worst case. Sculling (for the accelerometer budget) uses
the same θ(f) with the acceleration amplitude ``a_max`` (±100 g).

Error budget (closed forms, all as mean drift rate [rad/s] of the modelled inertial frame
over an averaging time ``T``)
----------------------------------------------------------------------------------------
(a) gyro bandwidth: a linear gyro of gain ``A = |H(jΩ)|`` (``H(0) = 1``) measures a cone
    of half-angle θ' with ``sin θ' = A sin θ`` but the full axial rate ``Ω(1 - cos θ)``;
    the computed frame therefore drifts at ``Ω |cos θ' - cos θ| ≈ Ω(1-cos θ)|1 - A²|``
    (the phase lag only shifts the cone in time). ``A = 0`` gives the "undetected cone"
    ``Ω(1 - cos θ)`` (thesis eq. 3.39).
(b) algorithm residual: :func:`strapdown.mechanization.coning.coning_drift_theory`
    with sample interval ``δt = h/N`` (h the computer cycle).
(c) LSB q of an integrating gyro whose residual is carried (Θ_q = q·floor(Θ/q)): the sum
    of increments telescopes (bounded error < q), but the body rotation over a cycle
    turns the residuals ``r_j`` (uniform, variance q²/12, independent when the increment
    per sample ≫ q) into a per-cycle error ``u δt × Σ_j c_j r_j`` (u the transverse rate),
    with ``c_0 + c_N = N - k_1 - K``, ``c_j = k_j - k_{j+1}``, ``c_{N-1} = k_{N-1} + K``
    (``K = Σk_i``; first-order expansion of the update ``exp(φ + δφ)``). The errors of
    successive cycles are independent: a random walk of step
    ``σ = ω δt q sqrt(S_N/6)``, ``S_N = (c_0+c_N)² + Σ c_j²``, so after ``T/h`` cycles

    .. math:: D_q = \omega_{max}\, q \,\frac{\sqrt{S_N}}{N} \sqrt{\frac{h}{6T}}

    (RMS of |error(T)|/T). ``S_1 = 1``; ``√S_N/N`` is largest for N = 1, so the LSB limit
    is stated for N = 1 (valid for every order). This ``"random"`` model holds only when
    the motion is incommensurate with the sampling. For a periodic motion whose period
    holds a whole number of samples the residuals repeat every period and the error
    rectifies into a systematic drift (what the simulation shows, and what thesis
    Fig. 3.4 shows: up to 3 orders above the budget). Its bound, with ``|r - q/2| <= q/2``,
    is ``D_q <= ½ ω_max q C_N``, ``C_N = (|c_0+c_N| + Σ|c_j|)/N`` (``C_1 = 1``): the
    default ``"commensurate"`` model, a deterministic term, stated for the least
    favourable order.
(d) word length W (mantissa bits): each of ``n_ops`` operations per cycle leaves a
    relative error up to ``2^{-W}``; taken as systematic (truncation, the conservative
    case of thesis Fig. 3.5), ``D_w = 2 n_ops 2^{-W} / h`` (factor 2: quaternion
    component to angle). ``n_ops = 30 + 6(N-1)``.
(e) gyro bias b (1σ): ``D_b = 3b``; angle random walk N_g [rad/√s]: ``D_n = 3 N_g/√T``.
(f) accelerometer equivalent: sculling residual ``½ θ a_max R_N(λ)`` with
    ``R_N = coning drift / (½ Ω sin²θ)`` (coning/sculling equivalence, Ignagni 1998),
    velocity LSB as (c), bias ``3 b_a``, velocity random walk ``3 N_a/√T``.

Allocation rule (documented choice)
-----------------------------------
``"hybrid"`` (default): deterministic terms (bandwidth, algorithm, bias at 3σ, word
length; sculling, accel bias) add linearly, random terms (quantization, noise) add
root-sum-square, ``D = Σ det + sqrt(Σ rand²)``; equal shares ``a = D/(K_d + √K_r)``.
This is what a single simulated realization can verify. ``"rss"``: all terms RSS with
equal shares ``a = D/√K``. Each term is inverted for its permissible parameter; the
design value is the requirement rounded to 2 significant digits on the safe side and
the margin is ``allocation / contribution(design)`` (>= 1).

References
----------
Thesis sec. 3.4 and conclusions; Savage, *Strapdown Analytics* 2nd ed., sec. 7.1.1.1;
Ignagni, J. Guidance 13(2) 1990 and 21(3) 1998.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any, Callable

import numpy as np
import pandas as pd

from ..imu.transfer_function import TransferFunction
from ..mechanization.attitude import integrate_attitude
from ..mechanization.coning import N_MAX, coning_coefficients, coning_drift_theory
from ..motion.inertial_coning import coning_inertial
from .. import rotation

__all__ = ["Criterion", "MotionClass", "synthesize_requirements", "verify_requirements",
           "simulate_coning_drift", "bandwidth_drift", "quantization_drift",
           "quantization_factor", "wordlength_drift", "ARCSEC", "G0"]

ARCSEC = math.pi / 180.0 / 3600.0   # rad
G0 = 9.80665                        # m/s² per g


@dataclass(frozen=True)
class Criterion:
    """Accuracy criterion (3σ values). Defaults: thesis sec. 3.4."""
    drift_arcsec_s: float = 0.1
    accel_g: float = 3e-5
    averaging_time: float = 60.0   # T [s] over which the mean drift rate is taken
    allocation: str = "hybrid"      # "hybrid" | "rss"
    quantization_model: str = "commensurate"  # "commensurate" (worst, bound) | "random"


@dataclass(frozen=True)
class MotionClass:
    """Coning/sculling motion class (worst-case envelope θ(f) over [f_lo, f_hi])."""
    rate_max_deg_s: float = 400.0
    accel_max_g: float = 100.0
    f_lo: float = 0.1
    f_hi: float = 200.0
    theta_max_deg: float = 1.0
    gyro_shape: str = "thesis"      # "thesis" (oscillatory x lead, peak 1.3) | "butterworth"
    min_cycle: float = 1e-3          # shortest cycle the computer sustains [s]
    n_freq: int = 120                # frequency grid resolution

    def grid(self) -> tuple[np.ndarray, np.ndarray]:
        """Frequencies [Hz] and worst-case half-angles θ(f) [rad]."""
        f = np.logspace(math.log10(self.f_lo), math.log10(self.f_hi), self.n_freq)
        w = math.radians(self.rate_max_deg_s)
        theta = np.minimum(math.radians(self.theta_max_deg),
                           np.arcsin(np.minimum(1.0, w / (2 * np.pi * f))))
        return f, theta


# ----------------------------------------------------------------------- closed forms
def _gyro_tf(shape: str, bandwidth_hz: float) -> TransferFunction:
    if shape == "thesis":
        return TransferFunction.oscillatory_lead(bandwidth_hz, 1.3, 4.0)
    if shape == "butterworth":
        return TransferFunction.butterworth(bandwidth_hz, 2)
    raise ValueError(f"gyro_shape must be 'thesis' or 'butterworth', got {shape!r}")


def bandwidth_drift(theta, freq, gain) -> np.ndarray:
    r"""Drift ``Ω |cos θ' - cos θ|``, ``sin θ' = min(1, A sin θ)`` [rad/s] (term (a))."""
    theta, freq, gain = np.broadcast_arrays(*(np.asarray(x, float) for x in (theta, freq, gain)))
    s = np.minimum(1.0, gain * np.sin(theta))
    return 2 * np.pi * freq * np.abs(np.sqrt(1.0 - s * s) - np.cos(theta))


def quantization_factor(n: int) -> float:
    r"""``sqrt(S_N)/N`` of term (c) for the N-sample coning algorithm."""
    k = list(coning_coefficients(n))
    if n == 1:
        return 1.0
    big_k = sum(k)
    ends = n - k[0] - big_k
    inner = [k[j - 1] - k[j] for j in range(1, n - 1)] + [k[n - 2] + big_k]
    return math.sqrt(ends ** 2 + sum(c * c for c in inner)) / n


def quantization_bound_factor(n: int) -> float:
    r"""``C_N = (|c_0+c_N| + Σ|c_j|)/N``: the commensurate (periodic) worst case of (c)."""
    if n == 1:
        return 1.0
    k = list(coning_coefficients(n))
    big_k = sum(k)
    inner = [k[j - 1] - k[j] for j in range(1, n - 1)] + [k[n - 2] + big_k]
    return (abs(n - k[0] - big_k) + sum(abs(c) for c in inner)) / n


def quantization_drift(lsb: float, rate: float, cycle: float, T: float, n: int = 1) -> float:
    r"""RMS mean drift ``ω q (√S_N/N) sqrt(h/(6T))`` [rad/s] from LSB ``q`` (term (c))."""
    return rate * lsb * quantization_factor(n) * math.sqrt(cycle / (6.0 * T))


def n_ops(n: int) -> int:
    """Operations per cycle whose rounding enters the attitude (term (d))."""
    return 30 + 6 * (n - 1)


def wordlength_drift(bits: float, cycle: float, n: int) -> float:
    r"""``2 n_ops 2^{-W} / h`` [rad/s] (term (d), systematic rounding)."""
    return 2.0 * n_ops(n) * 2.0 ** (-bits) / cycle


def _sculling_ratio(freq, dt, n):
    """R_N(λ): algorithm residual per unit of the uncompensated rectified term."""
    return 2.0 * coning_drift_theory(np.pi / 2, freq, dt, n) / (2 * np.pi * np.asarray(freq))


def _bisect_log(ok: Callable[[float], bool], lo: float, hi: float, want_small: bool,
                iters: int = 60) -> float:
    """Boundary of the set where ``ok`` holds, searched on a log scale.

    ``want_small``: the smallest x in [lo, hi] with ok(x) (ok assumed to hold above it);
    otherwise the largest x with ok(x). A coarse scan first guards against a non-monotone
    start (the scan keeps the most conservative bracket)."""
    xs = np.logspace(math.log10(lo), math.log10(hi), 61)
    flags = [ok(x) for x in xs]
    if want_small:
        if not flags[-1]:
            return math.inf
        i = len(xs) - 1
        while i > 0 and flags[i - 1]:
            i -= 1
        if i == 0:
            return float(xs[0])
        a, b = math.log(xs[i - 1]), math.log(xs[i])
    else:
        if not flags[0]:
            return 0.0
        i = 0
        while i < len(xs) - 1 and flags[i + 1]:
            i += 1
        if i == len(xs) - 1:
            return float(xs[-1])
        a, b = math.log(xs[i]), math.log(xs[i + 1])
    for _ in range(iters):
        m = 0.5 * (a + b)
        good = ok(math.exp(m))
        if want_small:
            a, b = (a, m) if good else (m, b)
        else:
            a, b = (m, b) if good else (a, m)
    return math.exp(b if want_small else a)


def _round_sig(x: float, up: bool, sig: int = 2) -> float:
    if not math.isfinite(x) or x <= 0:
        return x
    e = math.floor(math.log10(x)) - sig + 1
    m = x / 10 ** e
    m = math.ceil(m - 1e-9) if up else math.floor(m + 1e-9)
    return m * 10 ** e


# ----------------------------------------------------------------------- synthesis
_GYRO_DET = ("bandwidth", "algorithm", "bias", "word_length")
_GYRO_RAND = ("quantization", "noise")
_ACC_DET = ("sculling", "accel_bias")
_ACC_RAND = ("accel_quantization", "accel_noise")


def _shares(budget: float, det: tuple, rand: tuple, rule: str) -> dict[str, float]:
    if rule == "hybrid":
        a = budget / (len(det) + math.sqrt(len(rand)))
    elif rule == "rss":
        a = budget / math.sqrt(len(det) + len(rand))
    else:
        raise ValueError(f"allocation must be 'hybrid' or 'rss', got {rule!r}")
    return {k: a for k in det + rand}


def _combine(contrib: dict[str, float], det: tuple, rand: tuple, rule: str) -> float:
    if rule == "hybrid":
        return sum(contrib[k] for k in det) + math.sqrt(sum(contrib[k] ** 2 for k in rand))
    return math.sqrt(sum(contrib[k] ** 2 for k in det + rand))


def _worst_bandwidth(shape: str, bw: float, f: np.ndarray, th: np.ndarray) -> float:
    gain = np.abs(_gyro_tf(shape, bw).response(f))
    return float(np.max(bandwidth_drift(th, f, gain)))


def _worst_algorithm(n: int, cycle: float, f, th) -> float:
    return float(np.max(np.abs(coning_drift_theory(th, f, cycle / n, n))))


def _worst_sculling(n: int, cycle: float, f, th, a_max: float) -> float:
    return float(np.max(0.5 * np.sin(th) * a_max * np.abs(_sculling_ratio(f, cycle / n, n))))


def synthesize_requirements(criterion: Criterion = Criterion(),
                            motion: MotionClass = MotionClass()) -> dict[str, Any]:
    """Permissible sensor and computer parameters for ``criterion`` over ``motion``.

    Returns
    -------
    dict
        ``table`` (DataFrame: term, parameter, unit, requirement, design, contribution,
        allocation, margin), ``cycle_by_order`` (DataFrame: N, max cycle [s]),
        ``design`` (dict of design values in SI), ``total_drift_arcsec_s``,
        ``total_accel_g``, ``feasible``, plus the inputs.
    """
    T = float(criterion.averaging_time)
    rule = criterion.allocation
    D = criterion.drift_arcsec_s * ARCSEC
    Da = criterion.accel_g * G0
    if not (D > 0 and Da > 0 and T > 0):
        raise ValueError("criterion values must be positive")
    w = math.radians(motion.rate_max_deg_s)
    a_max = motion.accel_max_g * G0
    f, th = motion.grid()
    qmodel = criterion.quantization_model
    if qmodel == "commensurate":
        g_det, g_rand = _GYRO_DET + ("quantization",), ("noise",)
        a_det, a_rand = _ACC_DET + ("accel_quantization",), ("accel_noise",)
    elif qmodel == "random":
        g_det, g_rand, a_det, a_rand = _GYRO_DET, _GYRO_RAND, _ACC_DET, _ACC_RAND
    else:
        raise ValueError(f"quantization_model must be 'commensurate' or 'random', got {qmodel!r}")
    alloc = _shares(D, g_det, g_rand, rule)
    alloc.update(_shares(Da, a_det, a_rand, rule))

    # computer: max cycle per order from coning (b) and sculling (f) residuals
    rows = []
    for n in range(1, N_MAX + 1):
        h_con = _bisect_log(lambda h: _worst_algorithm(n, h, f, th) <= alloc["algorithm"],
                            1e-7, 1.0, want_small=False)
        h_scu = _bisect_log(lambda h: _worst_sculling(n, h, f, th, a_max) <= alloc["sculling"],
                            1e-7, 1.0, want_small=False)
        rows.append({"N": n, "max_cycle_coning_s": h_con, "max_cycle_sculling_s": h_scu,
                     "max_cycle_s": min(h_con, h_scu)})
    by_order = pd.DataFrame(rows)
    ok = by_order[by_order.max_cycle_s >= motion.min_cycle]
    feasible = not ok.empty
    n_req = int(ok.N.iloc[0]) if feasible else N_MAX
    h_max = float(by_order.max_cycle_s[by_order.N == n_req].iloc[0])
    cycle = motion.min_cycle if feasible else _round_sig(h_max, up=False)

    # sensors
    bw_req = _bisect_log(lambda b: _worst_bandwidth(motion.gyro_shape, b, f, th)
                         <= alloc["bandwidth"], 1.0, 1e7, want_small=True)
    # LSB for the least favourable order (N = 1 factor) at the throughput cycle (largest h)
    h_ref = motion.min_cycle
    if qmodel == "random":
        q_fac = max(quantization_factor(n) for n in range(1, N_MAX + 1))
        q_gain = w * q_fac * math.sqrt(h_ref / (6 * T))     # drift per unit LSB
    else:
        q_gain = 0.5 * w * max(quantization_bound_factor(n) for n in range(1, N_MAX + 1))
    q_req = alloc["quantization"] / q_gain
    qa_req = alloc["accel_quantization"] / q_gain
    b_req = alloc["bias"] / 3.0
    arw_req = alloc["noise"] * math.sqrt(T) / 3.0
    ba_req = alloc["accel_bias"] / 3.0
    vrw_req = alloc["accel_noise"] * math.sqrt(T) / 3.0
    w_req = math.log2(2.0 * n_ops(n_req) / (cycle * alloc["word_length"]))

    design = {"bandwidth_hz": _round_sig(bw_req, up=True), "N": n_req, "cycle_s": cycle,
              "lsb_rad": _round_sig(q_req, up=False), "word_bits": int(math.ceil(w_req)),
              "gyro_bias_rad_s": _round_sig(b_req, up=False),
              "arw_rad_rt_s": _round_sig(arw_req, up=False),
              "accel_lsb_m_s": _round_sig(qa_req, up=False),
              "accel_bias_m_s2": _round_sig(ba_req, up=False),
              "vrw_m_s_rt_s": _round_sig(vrw_req, up=False)}
    contrib = {
        "bandwidth": _worst_bandwidth(motion.gyro_shape, design["bandwidth_hz"], f, th),
        "algorithm": _worst_algorithm(n_req, cycle, f, th),
        "quantization": q_gain * design["lsb_rad"],
        "word_length": wordlength_drift(design["word_bits"], cycle, n_req),
        "bias": 3 * design["gyro_bias_rad_s"],
        "noise": 3 * design["arw_rad_rt_s"] / math.sqrt(T),
        "sculling": _worst_sculling(n_req, cycle, f, th, a_max),
        "accel_quantization": q_gain * design["accel_lsb_m_s"],
        "accel_bias": 3 * design["accel_bias_m_s2"],
        "accel_noise": 3 * design["vrw_m_s_rt_s"] / math.sqrt(T)}
    spec = [  # term, parameter, unit, scale (SI -> unit), requirement (SI), design, kind
        ("bandwidth", "min gyro bandwidth (0.707)", "Hz", 1.0, bw_req, design["bandwidth_hz"]),
        ("algorithm", "max cycle h (order N=%d)" % n_req, "ms", 1e3, h_max, cycle),
        ("quantization", "max gyro LSB", "arcsec", 1 / ARCSEC, q_req, design["lsb_rad"]),
        ("word_length", "min word length", "bits", 1.0, w_req, design["word_bits"]),
        ("bias", "max gyro bias (1σ)", "deg/h", 3600 / ARCSEC / 3600 * 1.0,
         b_req, design["gyro_bias_rad_s"]),
        ("noise", "max gyro ARW", "deg/rt-h", 1 / math.radians(1) * 60, arw_req,
         design["arw_rad_rt_s"]),
        ("sculling", "max cycle h (sculling, N=%d)" % n_req, "ms", 1e3,
         float(by_order.max_cycle_sculling_s[by_order.N == n_req].iloc[0]), cycle),
        ("accel_quantization", "max accel LSB", "mm/s", 1e3, qa_req, design["accel_lsb_m_s"]),
        ("accel_bias", "max accel bias (1σ)", "ug", 1e6 / G0, ba_req, design["accel_bias_m_s2"]),
        ("accel_noise", "max VRW", "m/s/rt-h", 60.0, vrw_req, design["vrw_m_s_rt_s"])]
    table = []
    for term, par, unit, sc, req, des in spec:
        gyro = not term.startswith(("accel", "sculling"))
        to_u = 1 / ARCSEC if gyro else 1 / G0
        table.append({"term": term, "parameter": par, "unit": unit,
                      "requirement": req * sc, "design": des * sc,
                      "contribution": contrib[term] * to_u, "allocation": alloc[term] * to_u,
                      "budget_unit": "arcsec/s" if gyro else "g",
                      "margin": alloc[term] / contrib[term] if contrib[term] > 0 else math.inf})
    table.append({"term": "order", "parameter": "min method order N", "unit": "-",
                  "requirement": n_req, "design": n_req, "contribution": math.nan,
                  "allocation": math.nan, "budget_unit": "",
                  "margin": h_max / cycle})
    total = _combine(contrib, g_det, g_rand, rule)
    total_a = _combine(contrib, a_det, a_rand, rule)
    return {"table": pd.DataFrame(table), "cycle_by_order": by_order, "design": design,
            "contributions_si": contrib, "total_drift_arcsec_s": total / ARCSEC,
            "total_accel_g": total_a / G0, "drift_margin": D / total, "accel_margin": Da / total_a,
            "feasible": feasible, "criterion": asdict(criterion), "motion": asdict(motion),
            "resolution": {"n_freq": motion.n_freq, "f_lo": motion.f_lo, "f_hi": motion.f_hi}}


# ----------------------------------------------------------------------- simulation
def simulate_coning_drift(theta: float, freq: float, cycle: float, n: int, *,
                          tf: TransferFunction | None = None, lsb: float = 0.0,
                          bias: float = 0.0, arw: float = 0.0, duration: float = 10.0,
                          seed: int = 0) -> dict[str, float]:
    r"""Mean drift rate of the computed frame for coning θ, f through a gyro chain.

    The exact increments of :func:`strapdown.motion.analytic.coning_inertial` pass the
    gyro link in steady state (a single-frequency input: the transverse components are
    scaled by ``|H(jΩ)|`` and delayed by ``arg H``, the axial rate by ``H(0)``), get a
    bias along the cone axis (worst alignment) and white angle noise, are quantized with
    the residual carried, and are integrated by the N-sample coning algorithm
    (rotation vector, :func:`integrate_attitude`). The frequency is adjusted so that a
    period holds an integer number of cycles; the drift is the difference of the
    reference-frame error averaged over the first and the last period, divided by the
    time between them (the periodic, bounded error cancels).

    Returns
    -------
    dict
        ``drift`` [rad/s] (norm), ``drift_axial`` [rad/s], ``freq`` used [Hz].
    """
    m = max(2, int(round(1.0 / (freq * cycle))))
    freq = 1.0 / (m * cycle)
    om = 2 * np.pi * freq
    n_per = int(round(duration * freq))
    n_upd = max(n_per, 3) * m
    dt = cycle / n
    t = dt * np.arange(n_upd * n + 1)
    h = tf.response([freq])[0] if tf is not None else 1.0 + 0j
    h0 = float(np.real(tf.response([0.0])[0])) if tf is not None else 1.0
    amp, ph = abs(h) * math.sin(theta), float(np.angle(h))
    mid = 0.5 * om * (t[1:] + t[:-1]) + ph
    half = np.sin(0.5 * om * dt)
    inc = np.empty((t.size - 1, 3))
    inc[:, 0] = -2 * amp * np.sin(mid) * half
    inc[:, 1] = 2 * amp * np.cos(mid) * half
    inc[:, 2] = -om * (1 - math.cos(theta)) * h0 * dt
    rng = np.random.default_rng(seed)
    inc[:, 2] -= bias * dt          # along -z, the sign of the coning drift: adds
    if arw > 0:
        inc += arw * math.sqrt(dt) * rng.standard_normal(inc.shape)
    if lsb > 0:
        cum = np.cumsum(inc, axis=0) + rng.uniform(0, lsb, 3)
        qc = lsb * np.floor(cum / lsb)
        inc = np.diff(np.vstack([lsb * np.floor((cum[0] - inc[0]) / lsb), qc]), axis=0)
    q0 = np.array([math.cos(theta / 2), math.sin(theta / 2) * math.cos(0.0), 0.0, 0.0])
    # the true initial attitude is that of the true cone (q_c(0))
    tt, q = integrate_attitude(inc, dt, "rotvec", "coning", n, q0=q0)
    q_true = coning_inertial(theta, freq, tt)[0]
    qe = rotation.quat_mult(q, rotation.quat_conj(q_true))
    err = rotation.rotvec_from_quat(qe)
    first, last = err[:m].mean(axis=0), err[-m - 1:-1].mean(axis=0)
    span = tt[-m - 1] - tt[0]
    rate = (last - first) / span
    return {"drift": float(np.linalg.norm(rate)), "drift_axial": float(rate[2]),
            "drift_max_axis": float(np.max(np.abs(rate))),
            "freq": freq, "duration": float(tt[-1])}


def verify_requirements(result: dict[str, Any], freqs: tuple[float, ...] | None = None,
                        duration: float | None = None, seed: int = 1) -> pd.DataFrame:
    """Simulate the critical coning motions with the synthesized design values.

    Frequencies: the worst of the closed-form gyro budget plus 1 Hz and 40 Hz (the
    thesis's critical cases), each with θ(f) of the motion class. Bias at its 3σ limit
    along the cone axis, noise scaled to 3σ, quantization as is; the word-length term
    (float64 here) is added from its closed form. ``ok``: total <= criterion.
    """
    crit, mot, des = result["criterion"], MotionClass(**result["motion"]), result["design"]
    T = duration if duration is not None else crit["averaging_time"]
    f, th = mot.grid()
    tf = _gyro_tf(mot.gyro_shape, des["bandwidth_hz"])
    if freqs is None:
        gain = np.abs(tf.response(f))
        tot = bandwidth_drift(th, f, gain) + np.abs(
            coning_drift_theory(th, f, des["cycle_s"] / des["N"], des["N"]))
        freqs = (float(f[int(np.argmax(tot))]), 1.0, 40.0)
    wl = wordlength_drift(des["word_bits"], des["cycle_s"], des["N"])
    rows = []
    for fr in freqs:
        theta = float(np.interp(math.log(fr), np.log(f), th))
        sim = simulate_coning_drift(theta, fr, des["cycle_s"], des["N"], tf=tf,
                                    lsb=des["lsb_rad"], bias=3 * des["gyro_bias_rad_s"],
                                    arw=3 * des["arw_rad_rt_s"], duration=T, seed=seed)
        total = (sim["drift_max_axis"] + wl) / ARCSEC
        rows.append({"freq_hz": sim["freq"], "theta_deg": math.degrees(theta),
                     "sim_drift_arcsec_s": sim["drift_max_axis"] / ARCSEC,
                     "sim_drift_norm_arcsec_s": sim["drift"] / ARCSEC,
                     "word_length_arcsec_s": wl / ARCSEC, "total_arcsec_s": total,
                     "criterion_arcsec_s": crit["drift_arcsec_s"],
                     "ok": bool(total <= crit["drift_arcsec_s"]), "duration_s": sim["duration"]})
    return pd.DataFrame(rows)
