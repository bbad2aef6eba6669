r"""Damping of the Schuler oscillations of the horizontal channels (thesis 2.5).

Single-channel model
--------------------
For one horizontal channel (the thesis's north channel) with velocity error
``dv``, tilt (leveling) error ``beta``, accelerometer bias ``b`` and gyro
drift ``eps`` about the channel's horizontal axis, the damped loop of
:class:`strapdown.mechanization.navigator.NavigatorConfig` (option
``horizontal_damping``) is

.. math::

    \dot{\delta x} = \delta v, \qquad
    \dot{\delta v} = -g\beta - k_v\,\delta v + b, \qquad
    \dot\beta = \frac{\delta v + k_f\,\dot{\delta v}}{R} + \varepsilon ,

with ``k_v`` the gain of the feedback around the first integrator (thesis
Fig. 2.15; ``dv = v_INS - v_ref`` against an external velocity) and ``k_f``
the gain of the forward link around the first integrator (Fig. 2.16, the
platform-rate channel sees ``v + k_f dv'``). Eliminating ``dv``:

.. math::

    \ddot\beta + (k_v + k_f\omega_0^2)\dot\beta + \omega_0^2\beta
      = \frac{b + k_f\dot b}{R} + \dot\varepsilon + k_v\varepsilon,
    \qquad D(s) = s^2 + (k_v + k_f\omega_0^2)s + \omega_0^2 ,

``w_0 = sqrt(g/R)`` the Schuler frequency. The natural frequency is unchanged
and the damping ratio is ``zeta = (k_v + k_f w_0^2) / (2 w_0)``: every
transient decays as ``exp(-sigma t)``, ``sigma = zeta w_0``, and oscillates at
``w_d = w_0 sqrt(1 - zeta^2)``. Transfer functions (Laplace, zero initial state):

- ``beta/eps = (s + k_v) / D``,  ``dv/eps = -g / D``;
- ``beta/b = (1 + k_f s) / (R D)``,  ``dv/b = s / D``.

Steady state for constant ``b`` and ``eps`` (final-value theorem):
``dv_ss = -R eps`` (so the position error still grows as ``-R eps t``: the
reference is a velocity, not a position) and

.. math:: \beta_{ss} = \frac{b}{g} + \frac{k_v\,\varepsilon}{\omega_0^2}
          = \frac{b}{g} + \frac{2\zeta\varepsilon}{\omega_0}\ \text{(feedback)},

the steady error from a constant gyro drift that grows with the feedback
gain (thesis eq. 2.50). With the forward link it is absent (``k_v = 0``); a
steady tilt is left only by a drift ramp, ``beta_ss = eps' / w_0^2`` (thesis
eq. 2.54: "only an angular acceleration of the drift").

Navigator axes (NED, level body): the north channel has ``dv = dVN``,
``beta = phi_E``, ``eps = eps_E``, ``b = b_N``; the east channel
``dv = dVE``, ``beta = -phi_N``, ``eps = -eps_N``, ``b = b_E``, with ``phi``
the attitude error of :func:`strapdown.analysis.metrics.trajectory_errors`
(``att_n, att_e``) and ``eps_N, eps_E`` the gyro drift resolved in NED. The
model neglects the Earth-rate coupling of the channels through the heading
error (Foucault); at the equator the east channel is free of it.

References
----------
Titterton, D. H. and Weston, J. L., *Strapdown Inertial Navigation
Technology*, 2nd ed., IEE 2004, sec. 10.2 (Schuler loop, damping).
Britting, K. R., *Inertial Navigation Systems Analysis*, Wiley 1971, ch. 8.
Savage, P. G., *Strapdown Analytics*, 2nd ed., 2007, sec. 14 (damped
horizontal channels).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from numpy.typing import ArrayLike, NDArray

from .. import earth

__all__ = ["SchulerLoop", "loop_from_ratio", "channel_frequency", "steady_tilt",
           "steady_tilt_table", "extrema", "simulate_damping", "plot_damping"]


@dataclass(frozen=True)
class SchulerLoop:
    """Linear single-channel Schuler loop with optional damping (see the module text).

    Parameters
    ----------
    w0
        Schuler frequency ``sqrt(g / R)`` [rad/s].
    g
        Gravity [m/s^2]; ``R = g / w0^2``.
    k_v
        Feedback gain around the first integrator [1/s] (thesis Fig. 2.15).
    k_f
        Forward-link gain around the first integrator [s] (thesis Fig. 2.16).
    """

    w0: float
    g: float = 9.780
    k_v: float = 0.0
    k_f: float = 0.0

    def __post_init__(self) -> None:
        if not self.w0 > 0 or not self.g > 0:
            raise ValueError("w0 and g must be > 0")
        if self.k_v < 0 or self.k_f < 0:
            raise ValueError("damping gains k_v and k_f must be >= 0")

    @property
    def radius(self) -> float:
        """``R = g / w0^2`` [m]."""
        return self.g / self.w0 ** 2

    @property
    def sigma(self) -> float:
        """Decay rate ``sigma = (k_v + k_f w0^2) / 2`` [1/s] of every transient."""
        return 0.5 * (self.k_v + self.k_f * self.w0 ** 2)

    @property
    def zeta(self) -> float:
        """Damping ratio ``sigma / w0``."""
        return self.sigma / self.w0

    @property
    def damped_frequency(self) -> float:
        """``w_d = sqrt(w0^2 - sigma^2)`` [rad/s] (NaN if over-damped)."""
        d = self.w0 ** 2 - self.sigma ** 2
        return float(np.sqrt(d)) if d > 0 else float("nan")

    def peak_ratio(self) -> float:
        """Ratio of successive extrema of an (under-damped) transient, ``exp(-sigma pi / w_d)``."""
        return float(np.exp(-self.sigma * np.pi / self.damped_frequency))

    def characteristic(self) -> NDArray:
        """Coefficients of ``D(s) = s^2 + 2 sigma s + w0^2`` (highest power first)."""
        return np.array([1.0, 2 * self.sigma, self.w0 ** 2])

    def transfer_functions(self) -> dict[str, tuple[NDArray, NDArray]]:
        """Numerator/denominator polynomials (highest power first) of the loop's responses.

        Keys ``beta/eps``, ``dv/eps``, ``beta/b``, ``dv/b``.
        """
        d = self.characteristic()
        r = self.radius
        return {"beta/eps": (np.array([1.0, self.k_v]), d),
                "dv/eps": (np.array([-self.g]), d),
                "beta/b": (np.array([self.k_f, 1.0]) / r, d),
                "dv/b": (np.array([1.0, 0.0]), d)}

    def steady_state(self, accel_bias: float = 0.0, gyro_drift: float = 0.0
                     ) -> dict[str, float]:
        """Steady ``dv`` [m/s], ``beta`` [rad] and position-error rate for constant ``b, eps``.

        ``beta_ss = b/g + k_v eps / w0^2``; ``dv_ss = -R eps``; ``dx' = -R eps``.
        Only meaningful with damping (``sigma > 0``); undamped these are the
        mean values the oscillation runs about.
        """
        r = self.radius
        return {"dv": -r * gyro_drift, "beta": accel_bias / self.g + self.k_v * gyro_drift
                / self.w0 ** 2, "position_rate": -r * gyro_drift}

    def _matrices(self) -> tuple[NDArray, NDArray]:
        """``x' = A x + B u`` with ``x = (dx, dv, beta)``, ``u = (b, eps)``."""
        r, g = self.radius, self.g
        a = np.array([[0.0, 1.0, 0.0],
                      [0.0, -self.k_v, -g],
                      [0.0, (1.0 - self.k_f * self.k_v) / r, -self.k_f * g / r]])
        b = np.array([[0.0, 0.0], [1.0, 0.0], [self.k_f / r, 1.0]])
        return a, b

    def transient(self, t: ArrayLike, dv0: float = 0.0, beta0: float = 0.0,
                  accel_bias: float = 0.0, gyro_drift: float = 0.0) -> pd.DataFrame:
        """Exact response of the linear loop (closed form by the eigen-decomposition).

        The solution of ``x' = A x + B u`` for constant ``u``:
        ``x(t) = V exp(L t) V^-1 x0 + V diag((exp(l t) - 1)/l) V^-1 B u``
        (``(exp(l t) - 1)/l -> t`` for the zero eigenvalue of the position).

        Returns
        -------
        DataFrame indexed by ``t`` with ``dx`` [m], ``dv`` [m/s], ``beta`` [rad].
        """
        t = np.asarray(t, dtype=float).reshape(-1)
        a, b = self._matrices()
        lam, vec = np.linalg.eig(a)
        vinv = np.linalg.inv(vec)
        x0 = vinv @ np.array([0.0, dv0, beta0], dtype=complex)
        u = vinv @ (b @ np.array([accel_bias, gyro_drift], dtype=complex))
        lt = np.outer(t, lam)
        e = np.exp(lt)
        small = np.abs(lam) < 1e-12
        phi = np.where(small[None, :], t[:, None],
                       (e - 1.0) / np.where(small, 1.0, lam)[None, :])
        x = (e * x0[None, :] + phi * u[None, :]) @ vec.T
        x = x.real
        return pd.DataFrame({"dx": x[:, 0], "dv": x[:, 1], "beta": x[:, 2]},
                            index=pd.Index(t, name="t"))


def channel_frequency(lat: float = 0.0, alt: float = 0.0, channel: str = "north"
                      ) -> tuple[float, float]:
    """Schuler frequency ``sqrt(g / (R + h))`` [rad/s] and gravity of one channel.

    The north channel turns about East with radius ``R_M``, the east one about
    North with ``R_N`` (0.7 % apart at the equator). ``lat`` in radians.
    """
    if channel not in ("north", "east"):
        raise ValueError(f"channel must be 'north' or 'east', got {channel!r}")
    r_m, r_n = earth.radii_of_curvature(lat)
    g = float(earth.normal_gravity(lat, alt))
    r = float(r_m if channel == "north" else r_n) + alt
    return float(np.sqrt(g / r)), g


def loop_from_ratio(mode: str, zeta: float, w0: float, g: float = 9.780,
                    w_gain: float | None = None) -> SchulerLoop:
    """The loop with the navigator's gains for damping ratio ``zeta``.

    ``w_gain`` is the frequency the gain is computed with (the navigator
    uses the geometric-mean Schuler frequency); default ``w0``.
    """
    wg = w0 if w_gain is None else w_gain
    if zeta < 0:
        raise ValueError("zeta must be >= 0")
    if mode == "off":
        return SchulerLoop(w0, g)
    if mode == "feedback":
        return SchulerLoop(w0, g, k_v=2 * zeta * wg)
    if mode == "forward":
        return SchulerLoop(w0, g, k_f=2 * zeta / wg)
    raise ValueError(f"mode must be off, feedback or forward, got {mode!r}")


def steady_tilt(gain: ArrayLike, gyro_drift: float, w0: float, mode: str = "feedback",
                accel_bias: float = 0.0, g: float = 9.780, drift_rate: float = 0.0
                ) -> NDArray:
    """Steady tilt error [rad] versus the damping gain (thesis eq. 2.50, 2.54).

    Feedback (gain ``k_v`` [1/s]): ``beta_ss = b/g + k_v eps / w0^2`` (a drift
    ramp ``eps'`` makes it grow, ``k_v eps' t / w0^2``). Forward link (gain
    ``k_f`` [s]): ``beta_ss = b/g + eps' / w0^2``, independent of the gain.
    """
    k = np.asarray(gain, dtype=float)
    if np.any(k < 0):
        raise ValueError("gain must be >= 0")
    if mode == "feedback":
        if drift_rate != 0.0:
            raise ValueError("with feedback damping a drift ramp has no steady tilt")
        return accel_bias / g + k * gyro_drift / w0 ** 2
    if mode == "forward":
        return accel_bias / g + drift_rate / w0 ** 2 + 0.0 * k
    raise ValueError(f"mode must be feedback or forward, got {mode!r}")


def steady_tilt_table(zetas: Sequence[float], gyro_drift: float, w0: float,
                      g: float = 9.780) -> pd.DataFrame:
    """Steady tilt from a constant drift versus damping ratio, both variants.

    Columns ``zeta``, ``k_v`` [1/s], ``k_f`` [s], ``feedback_arcsec``,
    ``forward_arcsec``, ``time_constant_s`` (``1 / (zeta w0)``).
    """
    z = np.asarray(zetas, dtype=float)
    k_v, k_f = 2 * z * w0, 2 * z / w0
    arcsec = np.degrees(1.0) * 3600
    with np.errstate(divide="ignore"):
        tau = 1.0 / (z * w0)
    return pd.DataFrame({"zeta": z, "k_v": k_v, "k_f": k_f,
                         "feedback_arcsec": steady_tilt(k_v, gyro_drift, w0, "feedback",
                                                        g=g) * arcsec,
                         "forward_arcsec": steady_tilt(k_f, gyro_drift, w0, "forward",
                                                       g=g) * arcsec,
                         "time_constant_s": tau})


def extrema(t: ArrayLike, x: ArrayLike) -> tuple[NDArray, NDArray]:
    """Times and values of the interior local extrema of a sampled signal.

    Each extremum is refined by the parabola through the three samples around
    it, so that peak ratios are not biased by the sampling grid.
    """
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    d = np.diff(x)
    k = np.nonzero(np.sign(d[:-1]) * np.sign(d[1:]) < 0)[0] + 1
    ts, xs = [], []
    for i in k:
        y0, y1, y2 = x[i - 1], x[i], x[i + 1]
        den = y0 - 2 * y1 + y2
        p = 0.0 if den == 0 else 0.5 * (y0 - y2) / den
        h = t[i + 1] - t[i]
        ts.append(t[i] + p * h)
        xs.append(y1 - 0.25 * (y0 - y2) * p)
    return np.array(ts), np.array(xs)


_ARCSEC = np.radians(1.0 / 3600)


def simulate_damping(modes: Sequence[str] = ("off", "feedback", "forward"), zeta: float = 0.3,
                     duration: float = 4 * 3600.0, rate: float = 5.0, lat_deg: float = 0.0,
                     channel: str = "east", dv0: float = 0.0, accel_bias: float = 0.0,
                     gyro_drift: float = 0.0, reference_rate: float | None = None) -> dict[str, Any]:
    """Run the navigator with and without horizontal damping on an injected error.

    Parameters
    ----------
    modes
        ``horizontal_damping`` values to run.
    zeta
        Damping ratio of the damped runs.
    duration, rate
        Length [s] and IMU rate [Hz] (the Schuler loop needs no more than a few Hz).
    lat_deg
        Latitude [deg]; at the equator the east channel has no Earth-rate coupling.
    channel
        ``"north"`` or ``"east"``: where the error is injected and which one is returned.
    dv0
        Initial velocity error of the channel [m/s].
    accel_bias
        Accelerometer bias along the channel [m/s^2].
    gyro_drift
        Model drift ``eps`` of the channel [rad/s] (a gyro bias on the
        channel's horizontal axis; sign as in the module text).
    reference_rate
        Rate [Hz] of the velocity reference (the true velocity, held between
        its samples); default every IMU sample.

    Notes
    -----
    The scenario is the stationary base
    (:class:`strapdown.motion.analytic.Stationary`, level, heading 0).

    Returns
    -------
    dict
        ``errors`` (DataFrame: time, then per mode ``dv_<mode>`` [m/s],
        ``beta_<mode>`` [rad] and ``dx_<mode>`` [m]), ``theory`` (the same
        from :meth:`SchulerLoop.transient`), ``loops`` (mode -> SchulerLoop),
        ``w0``, ``g``.
    """
    from ..mechanization.navigator import NavigatorConfig, navigate, resample_reference
    from ..motion.analytic import Stationary
    from .metrics import trajectory_errors

    if channel not in ("north", "east"):
        raise ValueError(f"channel must be 'north' or 'east', got {channel!r}")
    lat = np.radians(lat_deg)
    w0, g = channel_frequency(lat, 0.0, channel)
    w_nav = earth.schuler_frequency(lat, 0.0)
    t = np.arange(int(round(duration * rate)) + 1) / rate
    motion = Stationary(lat, 0.0, 0.0, 0.0, 0.0, 0.0)
    imu = motion.imu_increments(t)
    dt = np.r_[0.0, np.diff(t)]
    # inject the errors in the body axes (level body, heading 0: body x = N, y = E):
    # north channel b_N on x, eps = eps_E on y; east channel b_E on y, eps = -eps_N on x
    acc_ax, gyro_ax, gyro_sign = ("x", "y", 1.0) if channel == "north" else ("y", "x", -1.0)
    imu[f"dv_{acc_ax}"] += dt * accel_bias
    imu[f"dtheta_{gyro_ax}"] += dt * gyro_sign * gyro_drift
    pva = dict(motion.pva(0.0))
    pva["VN" if channel == "north" else "VE"] += dv0
    truth_full = motion.trajectory(t)
    v_true = truth_full[["VN", "VE"]].to_numpy()
    if reference_rate is None:
        v_ref = v_true
    else:
        step = max(1, int(round(rate / reference_rate)))
        v_ref = resample_reference(t, t[::step], v_true[::step], method="hold")
    cols: dict[str, NDArray] = {}
    loops: dict[str, SchulerLoop] = {}
    theory: dict[str, NDArray] = {}
    vcol = "VN" if channel == "north" else "VE"
    for mode in modes:
        cfg = NavigatorConfig(altitude="fixed", horizontal_damping=mode,
                              horizontal_damping_ratio=zeta)
        est = navigate(imu, pva, cfg, v_ext=None if mode == "off" else v_ref)
        err = trajectory_errors(est, motion.trajectory(est.index.to_numpy()))
        beta = (err["att_e"] if channel == "north" else -err["att_n"]).to_numpy() * _ARCSEC
        cols[f"dv_{mode}"] = err[vcol].to_numpy()
        cols[f"beta_{mode}"] = beta
        cols[f"dx_{mode}"] = err["north" if channel == "north" else "east"].to_numpy()
        loop = loop_from_ratio(mode, zeta, w0, g, w_gain=w_nav)
        loops[mode] = loop
        th = loop.transient(est.index.to_numpy(), dv0=dv0, accel_bias=accel_bias,
                            gyro_drift=gyro_drift)
        theory[f"dv_{mode}"] = th["dv"].to_numpy()
        theory[f"beta_{mode}"] = th["beta"].to_numpy()
        theory[f"dx_{mode}"] = th["dx"].to_numpy()
        index = est.index
    errors = pd.DataFrame(cols, index=index)
    return {"errors": errors, "theory": pd.DataFrame(theory, index=index), "loops": loops,
            "w0": w0, "g": g, "channel": channel, "zeta": zeta}


def plot_damping(result: dict[str, Any], ax_pair: Sequence[Any] | None = None) -> Figure:
    """Error transients with and without damping (navigator and closed form)."""
    err, th = result["errors"], result["theory"]
    fig = None
    if ax_pair is None:
        fig = Figure(figsize=(11.0, 7.0))
        ax_pair = fig.subplots(2, 1, sharex=True)
    else:
        fig = ax_pair[0].figure
    x = err.index.to_numpy() / 60.0
    modes = [c[3:] for c in err.columns if c.startswith("dv_")]
    for mode in modes:
        lab = mode if mode == "off" else (
            f"{mode}, ζ={result['loops'][mode].zeta:.2f}")
        line, = ax_pair[0].plot(x, err[f"dv_{mode}"], label=f"navigator: {lab}")
        ax_pair[0].plot(x, th[f"dv_{mode}"], ls=":", color=line.get_color())
        ax_pair[1].plot(x, err[f"beta_{mode}"] / _ARCSEC, color=line.get_color(),
                        label=f"navigator: {lab}")
        ax_pair[1].plot(x, th[f"beta_{mode}"] / _ARCSEC, ls=":", color=line.get_color())
    ax_pair[0].set_ylabel(f"{result['channel']} velocity error [m/s]")
    ax_pair[1].set_ylabel("tilt error β [arcsec]")
    ax_pair[1].set_xlabel("time [min]")
    ax_pair[0].set_title("Schuler loop with and without damping (dotted: closed form), "
                         "thesis 2.5")
    for a in ax_pair:
        a.grid(True, alpha=0.3)
        a.legend(fontsize=8)
    fig.tight_layout()
    return fig
