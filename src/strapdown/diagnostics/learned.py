r"""Learned (neural-network) fault detection and isolation for a redundant sensor block.

The thesis (section 3.4, end, and the conclusions) proposes to detect an *information
failure* of one sensor of a redundant block with a small neural network trained on
simulated fault / no-fault data, and to switch to a healthy duplicate once the faulty
sensor is isolated.  This module is that approach; :mod:`strapdown.diagnostics.parity`
is the classic parity-space detector it is compared with
(:mod:`strapdown.diagnostics.evaluate`).

Features
--------
A decision is taken at every sample :math:`i \ge W-1` from the window of the last
:math:`W` measurements :math:`m_{i-W+1..i}\in\mathbb R^n`.  With the parity matrix
:math:`V` (:math:`VH = 0`, :math:`VV^T = I`) and the sensor noise covariance
:math:`\Sigma = \operatorname{diag}(\sigma^2)`, the parity residuals are whitened,

.. math::

    z_t = L^{-1} V m_t, \qquad L L^T = V \Sigma V^T,
    \qquad z_t \sim \mathcal N(0, I_{n-3}) \text{ without fault},

so that the columns :math:`v_j` of :math:`\tilde V = L^{-1} V` are the fault
signatures of the sensors: a fault :math:`f` on sensor :math:`j` adds
:math:`v_j f` to :math:`z_t` (Gustafsson, *Adaptive Filtering and Change Detection*,
2000, ch. 11; Gustafsson, "Statistical signal processing approaches to fault
detection", *Annual Reviews in Control* 31, 2007).  Per window the features are

* per parity component: mean, RMS and :math:`\max|z|` over the window;
* per sensor, the GLR isolation score of the window mean
  :math:`s = \sqrt W\,\bar z`, :math:`g_j = (v_j^T s)^2 / |v_j|^2` (the log-likelihood
  ratio of a constant fault on sensor :math:`j`, :math:`\chi^2_1` without fault), its
  per-sample energy :math:`\frac1W\sum_t (v_j^T z_t)^2/|v_j|^2` (noise faults) and
  maximum :math:`\max_t (v_j^T z_t)^2/|v_j|^2` (spikes), and the normalised slope of
  :math:`v_j^T z_t/|v_j|` over the window (ramps);
* raw-signal statistics per sensor: :math:`\log` of the standard deviation of the
  first differences in units of :math:`\sqrt2\sigma_j` (a stuck sensor has none), the
  fraction of exactly repeated samples (stuck or dead output) and the fraction of
  non-finite samples (a lost sample is replaced by 0).

Score-type features are compressed with :math:`\log(1+x)` so that large faults do not
saturate the network inputs after standardisation.

Classifier
----------
A multilayer perceptron (Bishop, *Neural Networks for Pattern Recognition*, 1995,
ch. 4 and 6; Bishop, *Pattern Recognition and Machine Learning*, 2006, sect. 5.1-5.2)
with a softmax output over :math:`n+1` classes — 0 = no fault, :math:`j+1` = fault on
sensor :math:`j` — does detection and isolation in one classifier; its outputs
approximate the posterior class probabilities (Bishop 1995, sect. 6.9).  The fault
probability :math:`P_f = 1 - P(0\mid x)` is compared with a threshold :math:`\gamma`
set from a false-alarm target :math:`P_{FA}` on fault-free validation windows,

.. math:: \gamma = \hat F^{-1}_{P_f\mid H_0}(1 - P_{FA}),

the empirical quantile (a Neyman-Pearson-type choice; its resolution is limited to
:math:`1/N_{val}`).  When the alarm is raised the isolated sensor is
:math:`\hat\jmath = \arg\max_{j} P(j+1\mid x)`, reported only if
:math:`P(\hat\jmath+1\mid x)/P_f` reaches ``isolation_confidence`` (else ``-1``).

scikit-learn's :class:`~sklearn.neural_network.MLPClassifier` inside a
:class:`~sklearn.pipeline.Pipeline` with a :class:`~sklearn.preprocessing.StandardScaler`
is used; scikit-learn is an optional dependency (``pip install 'strapdown[diagnostics]'``)
imported only when a model is built or loaded.
"""
from __future__ import annotations

import json
import pickle
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from strapdown.diagnostics.block import RedundantBlock
from strapdown.diagnostics.faults import Fault, fault_mask, inject
from strapdown.diagnostics.parity import DetectionResult

__all__ = [
    "FEATURE_VERSION",
    "DEFAULT_FAULT_KINDS",
    "default_magnitudes",
    "window_features",
    "sliding_features",
    "generate_training_data",
    "LearnedDetector",
]

#: Version of the feature definition; stored in model files so that a model is never
#: applied to features it was not trained on.
FEATURE_VERSION = 1

#: Fault kinds used for training by default (all kinds of :class:`Fault`).
DEFAULT_FAULT_KINDS: tuple[str, ...] = ("bias", "ramp", "scale", "stuck", "noise",
                                        "spikes", "loss")

_SKLEARN_MISSING = "the learned detector needs scikit-learn: pip install 'strapdown[diagnostics]'"


def _require_sklearn() -> Any:
    """Import scikit-learn lazily (it is an optional extra) with a clear error."""
    try:
        import sklearn  # noqa: F401
        from sklearn.neural_network import MLPClassifier
        from sklearn.pipeline import Pipeline
        from sklearn.preprocessing import StandardScaler
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError(_SKLEARN_MISSING) from exc
    return sklearn, MLPClassifier, Pipeline, StandardScaler


def _sigma_vector(sigma: float | Sequence[float] | np.ndarray, n: int) -> np.ndarray:
    """Per-sensor noise standard deviations, shape ``(n,)``."""
    s = np.broadcast_to(np.asarray(sigma, dtype=float), (n,)).copy()
    if np.any(s <= 0):
        raise ValueError("sigma must be positive")
    return s


def _whitened_parity(block: RedundantBlock, sigma: np.ndarray) -> np.ndarray:
    r"""Whitened parity matrix :math:`\tilde V = L^{-1}V`, :math:`LL^T = V\Sigma V^T`."""
    V = np.asarray(block.V, dtype=float)
    cov = (V * sigma**2) @ V.T
    L = np.linalg.cholesky(cov)
    return np.linalg.solve(L, V)


def default_magnitudes(sigma: float | Sequence[float], window: int = 20,
                       rate_hz: float = 100.0) -> dict[str, tuple[float, float]]:
    """Training magnitude ranges ``kind -> (low, high)`` in the units of :class:`Fault`.

    Bias steps of 2-10 σ; ramps reaching 1-10 σ over one window; scale-factor errors of
    2-20 %; noise faults raising the standard deviation by 2-6 σ; spikes of 5-20 σ.
    ``stuck`` and ``loss`` have no magnitude.  The low ends sit near the detectability
    limit of a window of ``window`` samples (a bias of :math:`b` gives a GLR score of
    about :math:`W b^2 |v_j|^2`), so the network learns the boundary, not only the
    easy cases.
    """
    s = float(np.mean(np.asarray(sigma, dtype=float)))
    span = window / rate_hz
    return {
        "bias": (2.0 * s, 10.0 * s),
        "ramp": (1.0 * s / span, 10.0 * s / span),
        "scale": (0.02, 0.2),
        "noise": (2.0 * s, 6.0 * s),
        "spikes": (5.0 * s, 20.0 * s),
        "stuck": (0.0, 0.0),
        "loss": (0.0, 0.0),
    }


def _features_from_windows(w: np.ndarray, Vw: np.ndarray, sigma: np.ndarray) -> np.ndarray:
    """Features of a stack of windows ``w`` of shape ``(N, W, n)`` -> ``(N, n_features)``."""
    N, W, n = w.shape
    finite = np.isfinite(w)
    lost_frac = 1.0 - finite.mean(axis=1)                       # (N, n)
    # A lost sample carries no information; zero it (in sensor units) so that the
    # residual features stay finite and the loss shows as a large parity jump and in
    # ``lost_frac``.
    w = np.where(finite, w, 0.0)

    z = w @ Vw.T                                                # (N, W, q)
    mean_z = z.mean(axis=1)
    rms_z = np.sqrt((z**2).mean(axis=1))
    max_z = np.abs(z).max(axis=1)

    vnorm = np.linalg.norm(Vw, axis=0)                          # (n,)
    # Projection of every whitened residual on every sensor's fault direction,
    # normalised so that it is N(0, 1) per sample without fault.
    proj = (z @ Vw) / vnorm                                     # (N, W, n)
    g_mean = (np.sqrt(W) * proj.mean(axis=1)) ** 2              # chi2_1 under H0
    g_energy = (proj**2).mean(axis=1)
    g_max = (proj**2).max(axis=1)
    tc = np.arange(W) - (W - 1) / 2.0
    # Least-squares slope times sqrt(sum tc^2): unit variance under H0.
    slope = np.einsum("t,Ntn->Nn", tc, proj) / np.sqrt(np.sum(tc**2))

    d = np.diff(w, axis=1)
    sd = d.std(axis=1) / (np.sqrt(2.0) * sigma)
    stuck = np.log(sd + 1e-3)
    # Fraction of exactly repeated samples: a stuck or dead (zero) output repeats its
    # value, a noisy healthy sensor essentially never does; this reacts to a stuck
    # sensor already when only part of the window is stuck.
    held = (d == 0.0).mean(axis=1)

    return np.concatenate([
        mean_z, np.log1p(rms_z), np.log1p(max_z),
        np.log1p(g_mean), np.log1p(g_energy), np.log1p(g_max), slope,
        stuck, held, lost_frac,
    ], axis=1)


def window_features(block: RedundantBlock, sigma: float | Sequence[float],
                    windows: np.ndarray) -> np.ndarray:
    """Feature vectors of measurement windows.

    Parameters
    ----------
    block
        The redundant sensor block.
    sigma
        Sensor noise standard deviation, scalar or ``(n,)``.
    windows
        ``(N, W, n)`` stack of windows of measurements (or one ``(W, n)`` window).

    Returns
    -------
    numpy.ndarray
        ``(N, 3(n-3) + 7n)`` features (see the module docstring), ``FEATURE_VERSION`` 1.
    """
    w = np.asarray(windows, dtype=float)
    if w.ndim == 2:
        w = w[None]
    s = _sigma_vector(sigma, block.n)
    return _features_from_windows(w, _whitened_parity(block, s), s)


def sliding_features(block: RedundantBlock, sigma: float | Sequence[float],
                     m: np.ndarray, window: int) -> np.ndarray:
    """Features of every window ``m[i-W+1 : i+1]``, ``i = W-1 .. k-1`` -> ``(k-W+1, F)``."""
    m = np.asarray(m, dtype=float)
    if m.shape[0] < window:
        return np.empty((0, _n_features(block.n)))
    # sliding_window_view gives (k-W+1, n, W) without copying; features want (N, W, n).
    w = np.lib.stride_tricks.sliding_window_view(m, window, axis=0).transpose(0, 2, 1)
    return window_features(block, sigma, w)


def _n_features(n: int) -> int:
    return 3 * (n - 3) + 7 * n


def _true_signal(rng: np.random.Generator, n_seg: int, window: int, rate_hz: float,
                 scale: float) -> np.ndarray:
    """Random smooth true signal, ``(n_seg * window, 3)``: offset plus a sinusoid.

    Offset up to 50 σ, and in half of the segments a sinusoid of up to 10 σ per axis.

    The raw-signal features (difference statistics, scale faults) depend on the true
    signal, so the training set spans static to moderately dynamic conditions rather
    than one trajectory.
    """
    t = np.arange(window) / rate_hz
    offset = rng.normal(0.0, 1.0, (n_seg, 1, 3)) * rng.uniform(0.0, 50.0 * scale, (n_seg, 1, 1))
    amp = rng.uniform(0.0, 10.0 * scale, (n_seg, 1, 3)) * (rng.random((n_seg, 1, 1)) < 0.5)
    # 0.05-5 Hz (at most a fifth of Nyquist): vehicle motion, not sensor noise.
    freq = rng.uniform(0.05, min(5.0, rate_hz / 10.0), (n_seg, 1, 3))
    phase = rng.uniform(0.0, 2 * np.pi, (n_seg, 1, 3))
    x = offset + amp * np.sin(2 * np.pi * freq * t[None, :, None] + phase)
    return x.reshape(n_seg * window, 3)


def _draw_magnitude(rng: np.random.Generator, spec: Any) -> float:
    """A magnitude from ``(low, high)`` (uniform) or a sequence of values (choice)."""
    if np.isscalar(spec):
        return float(spec)
    spec = tuple(spec)
    if len(spec) == 2:
        lo, hi = float(spec[0]), float(spec[1])
        return float(rng.uniform(lo, hi)) if hi > lo else lo
    return float(rng.choice(np.asarray(spec, dtype=float)))


def generate_training_data(block: RedundantBlock, sigma: float | Sequence[float],
                           rng: np.random.Generator, n_windows: int = 4000,
                           fault_kinds: Sequence[str] = DEFAULT_FAULT_KINDS,
                           magnitudes: Mapping[str, Any] | None = None,
                           window: int = 20, rate_hz: float = 100.0,
                           p_fault: float = 0.5) -> tuple[np.ndarray, np.ndarray]:
    """Simulated fault / no-fault windows and their labels.

    Every window is an independent segment of ``window`` samples of
    :meth:`RedundantBlock.simulate` on a random true signal.  With probability
    ``p_fault`` one fault of a random kind, sensor and magnitude is injected with its
    onset uniformly between one window before the segment and its last sample, so that
    about half of the faulty windows are only partly faulty — the detector learns the
    onset transient that sets its detection delay.  The label is the state at the
    *last* sample of the window (the decision time): 0 = no fault, ``j + 1`` = fault on
    sensor ``j``.

    Parameters
    ----------
    block, sigma
        Sensor block and noise standard deviation (scalar or ``(n,)``).
    rng
        Random generator.
    n_windows
        Number of windows.
    fault_kinds
        Kinds drawn uniformly for the faulty windows.
    magnitudes
        ``kind -> (low, high)`` or ``kind -> [values]``; defaults from
        :func:`default_magnitudes`.
    window, rate_hz
        Window length in samples and sampling rate.
    p_fault
        Probability of a faulty window.

    Returns
    -------
    X : numpy.ndarray
        ``(n_windows, n_features)`` features (:func:`window_features`).
    y : numpy.ndarray
        ``(n_windows,)`` integer labels in ``0 .. n``.
    """
    n = block.n
    s = _sigma_vector(sigma, n)
    mags = dict(default_magnitudes(s, window, rate_hz))
    if magnitudes is not None:
        mags.update(magnitudes)
    dt = 1.0 / rate_hz
    k = n_windows * window
    # Segments are laid end to end on one time axis; every fault is confined to its
    # segment with [t0, t1) edges half a sample off the sample times, so one inject()
    # call serves all windows and no fault leaks into the next segment.
    t = np.arange(k) * dt
    x = _true_signal(rng, n_windows, window, rate_hz, float(np.mean(s)))
    m = block.simulate(x, s if np.ndim(sigma) else float(s[0]), rng)
    faults: list[Fault] = []
    for i in range(n_windows):
        if rng.random() >= p_fault:
            continue
        kind = str(rng.choice(list(fault_kinds)))
        onset = int(rng.integers(-window + 1, window))        # sample index in segment
        seg0 = i * window
        t0 = (seg0 + max(onset, 0)) * dt - 0.5 * dt
        t1 = (seg0 + window) * dt - 0.5 * dt
        sensor = int(rng.integers(n))
        mag = _draw_magnitude(rng, mags.get(kind, 0.0))
        if kind == "scale" and rng.random() < 0.5:
            mag = -mag
        if kind in ("bias", "ramp") and rng.random() < 0.5:
            mag = -mag
        faults.append(Fault(kind, sensor, t0, magnitude=mag, t1=t1,
                            period=max(2.0 * dt, 0.25 * window * dt)))
    mf = inject(t, m, faults, rng) if faults else m
    mask = fault_mask(t, faults, n) if faults else np.zeros((k, n), bool)
    w = mf.reshape(n_windows, window, n)
    X = window_features(block, s, w)
    last = mask.reshape(n_windows, window, n)[:, -1, :]
    y = np.where(last.any(axis=1), np.argmax(last, axis=1) + 1, 0).astype(int)
    return X, y


@dataclass
class _Header:
    """Metadata stored next to a model so that it is only applied where it is valid."""

    block_name: str
    axes: list[list[float]]
    window: int
    sigma: list[float]
    rate_hz: float
    pfa: float
    threshold: float
    feature_version: int
    sklearn_version: str
    hidden: list[int]


class LearnedDetector:
    r"""MLP fault detector/isolator of a redundant block (thesis 3.4; Bishop 1995).

    Parameters
    ----------
    block
        The redundant sensor block (needed for the features; may be given to
        :meth:`fit` or :meth:`train` instead).
    sigma
        Sensor noise standard deviation, scalar or ``(n,)``.
    hidden
        Hidden-layer sizes of the MLP.
    window
        Window length :math:`W` in samples.
    pfa
        Design false-alarm probability per decision (per sample).
    alpha
        L2 weight penalty of the MLP (weight decay, Bishop 1995 sect. 9.2).
    max_iter
        Maximum number of Adam epochs.
    random_state
        Seed of the weight initialisation (reproducible models).
    rate_hz
        Sampling rate the training data were simulated at (metadata and defaults).
    isolation_confidence
        Minimum conditional probability :math:`P(j+1\mid x) / P_f` of the most probable
        sensor for an isolation; below it an alarm reports ``-1`` (ambiguous).  The
        default 0 is the plain argmax.  With parallel parity columns (``triad_skew``)
        a bias cannot be isolated and the argmax then only reflects the training
        prior, so set e.g. 0.5 there; on well-conditioned blocks (``cone6``) the
        posterior at the *first* alarm is often shared by neighbouring sensors and a
        gate of 0.5 roughly halves the first-alarm isolation rate.

    Attributes
    ----------
    threshold : float
        Decision threshold :math:`\gamma` on :math:`P_f = 1 - P(0\mid x)`.
    pipeline
        The fitted scikit-learn pipeline (``StandardScaler`` -> ``MLPClassifier``).
    """

    def __init__(self, block: RedundantBlock | None = None,
                 sigma: float | Sequence[float] | None = None, hidden: Sequence[int] = (32,),
                 window: int = 20, pfa: float = 1e-3, alpha: float = 1e-4,
                 max_iter: int = 300, random_state: int | None = 0,
                 rate_hz: float = 100.0, isolation_confidence: float = 0.0) -> None:
        self.block = block
        self.isolation_confidence = float(isolation_confidence)
        self.sigma = sigma
        self.hidden = tuple(int(h) for h in hidden)
        self.window = int(window)
        self.pfa = float(pfa)
        self.alpha = float(alpha)
        self.max_iter = int(max_iter)
        self.random_state = random_state
        self.rate_hz = float(rate_hz)
        self.threshold: float = 0.5
        self.pipeline: Any = None
        self._val_scores: np.ndarray | None = None

    # ------------------------------------------------------------------ training
    def _build(self) -> Any:
        _, MLPClassifier, Pipeline, StandardScaler = _require_sklearn()
        mlp = MLPClassifier(hidden_layer_sizes=self.hidden, alpha=self.alpha,
                            max_iter=self.max_iter, random_state=self.random_state,
                            early_stopping=True, n_iter_no_change=15, tol=1e-5)
        return Pipeline([("scale", StandardScaler()), ("mlp", mlp)])

    def fit(self, X: np.ndarray, y: np.ndarray, X_val: np.ndarray | None = None
            ) -> "LearnedDetector":
        """Fit the classifier and set the threshold from fault-free windows.

        Parameters
        ----------
        X, y
            Features and labels (:func:`generate_training_data`).
        X_val
            Features of fault-free validation windows for the threshold.  Without
            them a quarter of the class-0 rows of ``X`` is held out of training for it
            (so the threshold is not set on data the network has seen).
        """
        X = np.asarray(X, dtype=float)
        y = np.asarray(y, dtype=int)
        if X_val is None:
            rs = np.random.default_rng(self.random_state)
            idx0 = np.flatnonzero(y == 0)
            hold = rs.choice(idx0, size=max(1, len(idx0) // 4), replace=False)
            keep = np.ones(len(y), bool)
            keep[hold] = False
            X_val, X, y = X[hold], X[keep], y[keep]
        self.pipeline = self._build()
        import warnings
        with warnings.catch_warnings():
            # A capped number of epochs is a deliberate speed/accuracy trade-off.
            warnings.filterwarnings("ignore", message=".*Stochastic Optimizer.*")
            self.pipeline.fit(X, y)
        self.calibrate(np.asarray(X_val, dtype=float))
        return self

    @classmethod
    def train(cls, block: RedundantBlock, sigma: float | Sequence[float],
              rng: np.random.Generator, n_windows: int = 4000, n_validation: int = 4000,
              fault_kinds: Sequence[str] = DEFAULT_FAULT_KINDS,
              magnitudes: Mapping[str, Any] | None = None, **kwargs: Any
              ) -> "LearnedDetector":
        """Simulate training data and fault-free validation windows, and fit.

        ``kwargs`` go to the constructor (``hidden``, ``window``, ``pfa``, ...).
        """
        det = cls(block, sigma, **kwargs)
        X, y = generate_training_data(block, sigma, rng, n_windows, fault_kinds, magnitudes,
                                      det.window, det.rate_hz)
        X0, _ = generate_training_data(block, sigma, rng, n_validation, fault_kinds,
                                       magnitudes, det.window, det.rate_hz, p_fault=0.0)
        return det.fit(X, y, X0)

    def _fault_probability(self, X: np.ndarray) -> np.ndarray:
        proba = self.pipeline.predict_proba(X)
        classes = list(self.pipeline.classes_)
        p0 = proba[:, classes.index(0)] if 0 in classes else np.zeros(len(X))
        return 1.0 - p0

    def calibrate(self, X_val: np.ndarray, pfa: float | None = None) -> float:
        r"""Set :attr:`threshold` to the :math:`1-P_{FA}` quantile of :math:`P_f`.

        ``X_val`` are features of fault-free windows; their fault probabilities are
        kept so that :meth:`set_pfa` can move the threshold without them.
        """
        self._val_scores = np.sort(self._fault_probability(X_val))
        return self.set_pfa(self.pfa if pfa is None else pfa)

    def set_pfa(self, pfa: float) -> float:
        """Re-set the threshold for a new design false-alarm probability (no refit).

        Below :math:`1/N_{val}` the empirical quantile is the largest validation score;
        the threshold is then placed just above it.
        """
        if self._val_scores is None:
            raise RuntimeError("the detector is not calibrated; call fit() first")
        self.pfa = float(pfa)
        s = self._val_scores
        q = np.quantile(s, 1.0 - self.pfa, method="higher")
        if self.pfa * len(s) < 1.0:
            q = min(1.0, s[-1] + 0.5 * (1.0 - s[-1]))
        self.threshold = float(q)
        return self.threshold

    def with_pfa(self, pfa: float) -> "LearnedDetector":
        """A shallow copy (same network) with the threshold for another ``pfa``; for ROCs."""
        import copy
        other = copy.copy(self)
        other.set_pfa(pfa)
        return other

    # ----------------------------------------------------------------- detection
    def _check_ready(self) -> None:
        if self.pipeline is None:
            raise RuntimeError("the detector is not fitted; call fit() or train() first")
        if self.block is None or self.sigma is None:
            raise RuntimeError("the detector needs block and sigma to compute features")

    def scores(self, m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Fault probability and most probable faulty sensor per sample, ``(k,)`` each.

        Samples before the first full window get probability NaN (no decision, as
        the parity detector's statistic) and sensor -1.
        """
        self._check_ready()
        m = np.asarray(m, dtype=float)
        k = m.shape[0]
        pf = np.full(k, np.nan)
        iso = np.full(k, -1, dtype=int)
        X = sliding_features(self.block, self.sigma, m, self.window)
        if len(X):
            proba = self.pipeline.predict_proba(X)
            classes = np.asarray(self.pipeline.classes_)
            p0 = proba[:, classes == 0].sum(axis=1)
            pf[self.window - 1:] = 1.0 - p0
            fault_cols = classes > 0
            if fault_cols.any():
                pj = proba[:, fault_cols]
                best = np.argmax(pj, axis=1)
                conf = pj[np.arange(len(pj)), best] / np.maximum(pj.sum(axis=1), 1e-300)
                iso[self.window - 1:] = np.where(conf >= self.isolation_confidence,
                                                 classes[fault_cols][best] - 1, -1)
        return pf, iso

    def run(self, t: np.ndarray, m: np.ndarray) -> DetectionResult:
        """Detect and isolate on a record ``m (k, n)`` sampled at times ``t (k,)``."""
        t = np.asarray(t, dtype=float)
        pf, iso = self.scores(m)
        with np.errstate(invalid="ignore"):
            alarm = pf > self.threshold          # NaN (window not full) compares False
        isolated = np.where(alarm, iso, -1)
        return _make_result(t, alarm, pf, self.threshold, isolated)

    # --------------------------------------------------------------- persistence
    def _header(self) -> _Header:
        sklearn = _require_sklearn()[0]
        s = _sigma_vector(self.sigma, self.block.n)
        return _Header(block_name=str(getattr(self.block, "name", "")),
                       axes=np.asarray(self.block.axes, float).tolist(), window=self.window,
                       sigma=s.tolist(), rate_hz=self.rate_hz, pfa=self.pfa,
                       threshold=self.threshold, feature_version=FEATURE_VERSION,
                       sklearn_version=sklearn.__version__, hidden=list(self.hidden))

    def save(self, path: str | Path) -> Path:
        """Save to ``path`` (pickled model) and ``path + '.json'`` (readable header).

        The JSON header records the block name and axes, window, sigma, feature
        version and scikit-learn version, so that :meth:`load` can refuse a model
        for another block or feature definition before unpickling anything.
        """
        self._check_ready()
        path = Path(path)
        header = self._header()
        payload = {"header": header.__dict__, "pipeline": self.pipeline,
                   "val_scores": self._val_scores, "alpha": self.alpha,
                   "max_iter": self.max_iter, "random_state": self.random_state,
                   "isolation_confidence": self.isolation_confidence}
        from strapdown.io.atomic import atomic_path
        # temporary files renamed when complete; an OSError names the target
        with atomic_path(path.with_name(path.name + ".json")) as tmp:
            tmp.write_text(json.dumps(header.__dict__, indent=2), encoding="utf-8")
        with atomic_path(path) as tmp, open(tmp, "wb") as fh:
            pickle.dump(payload, fh, protocol=pickle.HIGHEST_PROTOCOL)
        return path

    @classmethod
    def load(cls, path: str | Path, block: RedundantBlock) -> "LearnedDetector":
        """Load a model saved by :meth:`save` for ``block``.

        Raises
        ------
        ValueError
            If the model was trained for a block with other axes, or with another
            feature version.

        Notes
        -----
        Pickle executes code on load: load only model files you trust.
        """
        path = Path(path)
        hpath = path.with_name(path.name + ".json")
        header = _read_header(hpath) if hpath.exists() else None
        if header is None:
            with open(path, "rb") as fh:
                header = pickle.load(fh)["header"]
        _check_header(header, block)
        sklearn = _require_sklearn()[0]
        with open(path, "rb") as fh:
            payload = pickle.load(fh)
        h = payload["header"]
        if h.get("sklearn_version") != sklearn.__version__:
            import warnings
            warnings.warn(f"model file was saved with scikit-learn {h.get('sklearn_version')}, "
                          f"running {sklearn.__version__}", RuntimeWarning, stacklevel=2)
        sigma = h["sigma"]
        det = cls(block, sigma if len(set(sigma)) > 1 else sigma[0], hidden=h["hidden"],
                  window=h["window"], pfa=h["pfa"], alpha=payload["alpha"],
                  max_iter=payload["max_iter"], random_state=payload["random_state"],
                  rate_hz=h["rate_hz"],
                  isolation_confidence=payload.get("isolation_confidence", 0.0))
        det.pipeline = payload["pipeline"]
        det._val_scores = payload["val_scores"]
        det.threshold = float(h["threshold"])
        return det


def _read_header(path: Path) -> dict[str, Any]:
    """The JSON header written beside a model file by :meth:`LearnedDetector.save`.

    Raises
    ------
    strapdown.config.ConfigError
        Unreadable or non-UTF-8 file, invalid JSON, or not a JSON object (naming the
        file and, for a syntax error, the line).
    """
    from strapdown.config import ConfigError
    from strapdown.config.files import read_text
    text = read_text(path, "a JSON file")
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ConfigError(f"invalid JSON: {exc.msg} (column {exc.colno}); expected the "
                          "header written with the model", file=str(path),
                          row=exc.lineno) from None
    if not isinstance(doc, dict):
        raise ConfigError(f"expected a JSON object (the model header), found "
                          f"{type(doc).__name__}", file=str(path))
    return doc


def _check_header(header: Mapping[str, Any], block: RedundantBlock) -> None:
    """Refuse a model trained for another block or feature definition."""
    axes = np.asarray(header["axes"], float)
    mine = np.asarray(block.axes, float)
    if axes.shape != mine.shape or not np.allclose(axes, mine, atol=1e-9):
        raise ValueError(
            f"model file was trained for block '{header.get('block_name', '')}' "
            f"({axes.shape[0]} sensors), not block '{getattr(block, 'name', '')}' "
            f"({mine.shape[0]} sensors, different axes)")
    if int(header.get("feature_version", -1)) != FEATURE_VERSION:
        raise ValueError(f"model file has feature version {header.get('feature_version')}, "
                         f"this strapdown computes version {FEATURE_VERSION}")


def _make_result(t: np.ndarray, alarm: np.ndarray, statistic: np.ndarray, threshold: float,
                 isolated: np.ndarray) -> DetectionResult:
    """Build a :class:`DetectionResult` with the conventions of the parity detector.

    ``first_alarm_time`` is the time of the first alarm (None without one) and
    ``first_isolated_sensor`` the sensor of the first alarm that isolates one.
    """
    first_t = float(t[np.argmax(alarm)]) if alarm.any() else None
    has_iso = isolated >= 0
    first_s = int(isolated[np.argmax(has_iso)]) if has_iso.any() else None
    return DetectionResult(alarm=alarm, statistic=statistic, threshold=threshold,
                           isolated=isolated, first_alarm_time=first_t,
                           first_isolated_sensor=first_s)
