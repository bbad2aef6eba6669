r"""Sensor dynamics: the continuous transfer function of a limited-bandwidth sensor.

:class:`TransferFunction` ``H(s) = num(s)/den(s)`` with the thesis RVG gyro shape (an
oscillatory link times a lead correcting link, thesis §3.4: 40 Hz at the 0.707 level,
resonant peak 1.3; :meth:`TransferFunction.thesis_gyro`) and the analog Butterworth
low-pass (:meth:`TransferFunction.butterworth`), discretized at the sensor rate by the
prewarped bilinear transform (:meth:`TransferFunction.discretize`). A triad's
``bandwidth`` (:class:`strapdown.imu.triad.TriadErrors`) is one of these;
:class:`strapdown.imu.model.ImuModel` applies it to the sensed input.

References
----------
Thesis (Ukrainian), §3.4 (RVG bandwidth 40 Hz at the 0.707 level with resonant peak
1.3). Oppenheim & Schafer, *Discrete-Time Signal Processing*, 3rd ed., sec. 7.3.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np

__all__ = ["TransferFunction"]


def _poly_scale(p: np.ndarray, c: float) -> np.ndarray:
    """Coefficients (highest power first) of ``p(c s)``."""
    m = len(p) - 1
    return np.array([p[i] * c ** (m - i) for i in range(len(p))])


@lru_cache(maxsize=64)
def _oscillatory_lead_normalized(peak: float, lead_ratio: float) -> tuple[float, float]:
    """``(zeta, w_bw)`` of ``H(s) = (s+1) / ((s²+2ζs+1)(s/r+1))`` with max|H| = peak."""
    from scipy import optimize
    r = lead_ratio

    def mag(z: float, w: np.ndarray | float) -> np.ndarray:
        s = 1j * np.asarray(w, dtype=float)
        return np.abs((s + 1) / ((s * s + 2 * z * s + 1) * (s / r + 1)))

    def peak_of(z: float) -> tuple[float, float]:
        grid = np.concatenate([[0.0], np.logspace(-3, 2, 4001)])
        m = mag(z, grid)
        i = int(np.argmax(m))
        if i == 0:
            return 1.0, 0.0
        lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, len(grid) - 1)]
        res = optimize.minimize_scalar(lambda w: -mag(z, w), bounds=(lo, hi), method="bounded",
                                       options={"xatol": 1e-13})
        return float(-res.fun), float(res.x)

    f_lo, f_hi = peak_of(1e-3)[0] - peak, peak_of(20.0)[0] - peak
    if not (f_lo > 0 > f_hi):
        raise ValueError(f"resonant peak {peak} is not reachable with lead ratio {r}")
    zeta = optimize.brentq(lambda z: peak_of(z)[0] - peak, 1e-3, 20.0, xtol=1e-14, rtol=1e-14)
    w_pk = peak_of(zeta)[1]
    w_bw = optimize.brentq(lambda w: mag(zeta, w) - math.sqrt(0.5), max(w_pk, 1e-6), 1e4,
                           xtol=1e-14, rtol=1e-14)
    return float(zeta), float(w_bw)


def _butterworth_analog(order: int, w_c: float) -> tuple[np.ndarray, np.ndarray]:
    r"""Numerator and denominator of the analog Butterworth low-pass of ``order`` with
    -3 dB at ``w_c`` [rad/s], in closed form (Butterworth 1930; Oppenheim & Schafer,
    *Discrete-Time Signal Processing*, 3rd ed., sec. 7.3):

    .. math:: H(s) = \frac{\omega_c^N}{\prod_{k} (s - p_k)}, \quad
              p_k = -\omega_c\, e^{\,j \pi m_k / (2N)}, \quad m_k = -N+1, -N+3, \dots, N-1,

    the same arithmetic as ``scipy.signal.butter(N, w_c, analog=True)`` (the same
    coefficients, bit for bit) without importing :mod:`scipy.signal`."""
    if order < 1:
        raise ValueError("Butterworth order must be >= 1")
    m = np.arange(-order + 1, order, 2)
    poles = w_c * -np.exp(1j * math.pi * m / (2 * order))
    b = np.atleast_1d(np.array([1.0]) * w_c ** order * np.poly(np.zeros(0)))
    a = np.atleast_1d(np.poly(poles))
    if np.iscomplexobj(a):
        a = a.real.copy()
    return b, a


@dataclass(frozen=True, eq=False)
class TransferFunction:
    """Continuous transfer function ``H(s) = num(s)/den(s)`` of a sensor's dynamics.

    Parameters
    ----------
    num, den
        Polynomial coefficients in ``s`` [rad/s], highest power first (as
        :func:`scipy.signal.freqs`). ``num(0)/den(0)`` is the static gain.
    prewarp_hz
        Frequency [Hz] at which the bilinear discretization is made exact
        (frequency prewarping); ``None`` for the plain bilinear transform.
    label
        Human-readable description (for :meth:`describe`).
    """

    num: tuple[float, ...]
    den: tuple[float, ...]
    prewarp_hz: float | None = None
    label: str = ""

    def __post_init__(self) -> None:
        num = tuple(float(x) for x in np.atleast_1d(np.asarray(self.num, dtype=float)))
        den = tuple(float(x) for x in np.atleast_1d(np.asarray(self.den, dtype=float)))
        if not den or den[0] == 0.0:
            raise ValueError("den: leading coefficient must be non-zero")
        if len(num) > len(den):
            raise ValueError("transfer function must be proper (len(num) <= len(den))")
        if not all(map(math.isfinite, num + den)):
            raise ValueError("transfer function coefficients must be finite")
        poles = np.roots(den)
        if len(poles) and np.max(poles.real) >= 0:
            raise ValueError("transfer function must be stable (poles in the left half-plane)")
        object.__setattr__(self, "num", num)
        object.__setattr__(self, "den", den)

    @classmethod
    def oscillatory_lead(cls, bandwidth_hz: float, peak: float = 1.3,
                         lead_ratio: float = 4.0) -> TransferFunction:
        r"""Second-order oscillatory link times a lead correcting link (thesis §3.4).

        ``H(s) = w0² (s/w0 + 1) / ((s² + 2ζ w0 s + w0²)(s/(r w0) + 1))``: the
        correcting link has its zero at the natural frequency ``w0`` and its
        pole at ``r w0`` (``lead_ratio``; this placement is our modelling
        choice — the thesis gives only the two numbers below). ``ζ`` is solved
        so that ``max|H| = peak`` and then ``w0`` so that
        ``|H(j 2π bandwidth_hz)| = 1/√2`` (the 0.707 level). For the thesis
        RVG (40 Hz, peak 1.3, r = 4): ``ζ = 0.560279``, ``f0 = w0/2π =
        24.2734 Hz``, lead pole at 97.09 Hz, peak at 19.25 Hz.
        """
        if not bandwidth_hz > 0 or not math.isfinite(bandwidth_hz):
            raise ValueError("bandwidth must be positive and finite")
        if not peak > 1.0:
            raise ValueError("resonant peak must be > 1 for the oscillatory-lead shape")
        if not lead_ratio >= 1.0:
            raise ValueError("lead ratio must be >= 1")
        zeta, w_bw = _oscillatory_lead_normalized(float(peak), float(lead_ratio))
        w0 = 2 * math.pi * bandwidth_hz / w_bw
        r = lead_ratio
        num = np.array([r * w0**2, r * w0**3])
        den = np.polymul([1.0, 2 * zeta * w0, w0**2], [1.0, r * w0])
        return cls(tuple(num), tuple(den), prewarp_hz=float(bandwidth_hz),
                   label=f"oscillatory x lead: bandwidth {bandwidth_hz:g} Hz at 0.707, "
                         f"peak {peak:g}, zeta {zeta:.6f}, f0 {w0 / 2 / math.pi:.6g} Hz, "
                         f"lead ratio {r:g}")

    @classmethod
    def thesis_gyro(cls) -> TransferFunction:
        """The thesis RVG gyro (§3.4): 40 Hz at the 0.707 level, resonant peak 1.3."""
        return cls.oscillatory_lead(40.0, 1.3, 4.0)

    @classmethod
    def butterworth(cls, bandwidth_hz: float, order: int = 2) -> TransferFunction:
        """Analog Butterworth low-pass of ``order`` with -3 dB at ``bandwidth_hz``."""
        if not bandwidth_hz > 0 or not math.isfinite(bandwidth_hz):
            raise ValueError("bandwidth must be positive and finite")
        b, a = _butterworth_analog(int(order), 2 * math.pi * bandwidth_hz)
        return cls(tuple(b), tuple(a), prewarp_hz=float(bandwidth_hz),
                   label=f"Butterworth order {int(order)}, -3 dB at {bandwidth_hz:g} Hz")

    def response(self, f_hz: Any) -> np.ndarray:
        """Complex frequency response ``H(j 2π f)`` of the continuous system."""
        w = 2 * np.pi * np.atleast_1d(np.asarray(f_hz, dtype=float))
        from scipy import signal
        return signal.freqs(self.num, self.den, worN=w)[1]

    def discretize(self, rate: float) -> tuple[np.ndarray, np.ndarray]:
        """Discrete ``(b, a)`` at ``rate`` [Hz]: bilinear transform, prewarped.

        With prewarp frequency ``fw < 0.45 rate`` the analog system is first
        rescaled, ``H'(s) = H(c s)`` with ``c = ωw / (2 rate tan(ωw / (2 rate)))``,
        so that the discrete response equals ``H`` exactly at ``fw``; otherwise
        the plain bilinear transform is used (:func:`scipy.signal.cont2discrete`).
        """
        num = np.asarray(self.num, dtype=float)
        den = np.asarray(self.den, dtype=float)
        fw = self.prewarp_hz
        if fw is not None and 0 < fw < 0.45 * rate:
            ww = 2 * math.pi * fw
            c = ww / (2 * rate * math.tan(ww / (2 * rate)))
            num, den = _poly_scale(num, c), _poly_scale(den, c)
        from scipy import signal
        b, a, _ = signal.cont2discrete((num, den), 1.0 / rate, method="bilinear")
        b = np.atleast_1d(np.squeeze(np.asarray(b, dtype=float)))
        a = np.atleast_1d(np.asarray(a, dtype=float))
        b, a = b / a[0], a / a[0]
        return b, a

    def describe(self) -> dict[str, Any]:
        """Coefficients and label (JSON-serializable)."""
        return {"num": list(self.num), "den": list(self.den),
                "prewarp_hz": self.prewarp_hz, "label": self.label}
