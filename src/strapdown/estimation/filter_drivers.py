"""The filters of :func:`~strapdown.estimation.integration.integrate` behind one interface.

The integration pipeline (:mod:`.pipeline`) drives every filter the same way::

    f.x, f.P                      # state and covariance, modified in place
    f.inplace                     # may the pipeline propagate P itself when x = 0?
    f.after_inplace()             # the rest of a prediction after that
    f.predict(Phi, Q)             # x = Phi x, P = Phi P Phi^T + Q (and the filter's own terms)
    f.update(z, H, R, gate, aid)  # -> (nu, S, accepted, nis, threshold)
    f.n_updates, f.n_rejected, f.n_repairs, f._gate(dof), f._check_cov(where)

Two engines provide it:

- ``"kernels"`` (default): the numba wrappers of :mod:`.fast_filters` and
  :mod:`.fast_set_membership` — one kernel call per step, no scipy, a few
  microseconds per update (the set-membership bound by a compiled bounded Brent
  search), so every filter runs at the speed of the Kalman filter's kernels;
- ``"python"``: the readable reference classes of :mod:`.filters`
  (:class:`ReferenceFilter` adapts them), which the kernels are tested against
  (results equal to 1e-9).

How the pipeline configures each filter (``IntegrationConfig.filter``):

- ``"kf"``: :class:`~.filters.KalmanFilter`;
- ``"sequential"``: :class:`~.filters.SequentialKalmanFilter`, vector gate;
- ``"adaptive"``: :class:`~.adaptive_filters.AdaptiveKalmanFilter` ``mode="q"`` with the
  sliding window ``adaptive_window`` (epochs) or, with ``adaptive_window=0``,
  the growing mean of thesis eq. 3.28;
- ``"jazwinski"``: :class:`~.adaptive_filters.JazwinskiFilter` ``significance=1`` with the
  noise-input matrix ``G = Q_k^{1/2}`` and ``Q_0 = I``;
- ``"set-membership"``: :class:`~.set_membership.SetMembershipFilter`, trace criterion
  weighted by the initial σ, bounds ``chi2(p, n)`` times the covariances.
"""
from __future__ import annotations

import numpy as np

from .adaptive_filters import AdaptiveKalmanFilter, JazwinskiFilter
from .filters import KalmanFilter, SequentialKalmanFilter
from .set_membership import SetMembershipFilter

__all__ = ["ENGINES", "make_filter", "ReferenceFilter", "psd_sqrt"]

ENGINES = ("kernels", "python")


def psd_sqrt(A: np.ndarray) -> np.ndarray:
    """``L`` with ``L Lᵀ = A`` for a symmetric PSD ``A`` (eigen-decomposition, negatives clipped)."""
    w, V = np.linalg.eigh(0.5 * (A + A.T))
    return V * np.sqrt(np.clip(w, 0.0, None))


class ReferenceFilter:
    """A :mod:`.filters` class behind the pipeline's filter interface (engine ``"python"``).

    ``kind``: the ``IntegrationConfig.filter`` name, which decides how ``predict``
    and ``update`` are called (Jazwinski: ``predict(Phi, I, psd_sqrt(Q))``;
    adaptive: ``update(..., channel=aid)``; set-membership: no gate).
    """

    inplace = False

    def __init__(self, filt, kind: str) -> None:
        self.filt = filt
        self.kind = kind
        self.n = filt.n

    # state shared with the wrapped filter (the pipeline modifies it in place)
    @property
    def x(self) -> np.ndarray:
        return self.filt.x

    @x.setter
    def x(self, value: np.ndarray) -> None:
        self.filt.x = value

    @property
    def P(self) -> np.ndarray:
        return self.filt.P

    @P.setter
    def P(self, value: np.ndarray) -> None:
        self.filt.P = value

    @property
    def n_updates(self) -> int:
        return self.filt.n_updates

    @property
    def n_rejected(self) -> int:
        return self.filt.n_rejected

    @property
    def n_repairs(self) -> int:
        return getattr(self.filt, "n_repairs", 0)

    @property
    def gate_probability(self):
        return getattr(self.filt, "gate_probability", None)

    def _gate(self, dof: int):
        return self.filt._gate(dof) if hasattr(self.filt, "_gate") else None

    def _check_cov(self, where: str) -> None:
        if isinstance(self.filt, SetMembershipFilter):
            self.filt._check(where)
        else:
            self.filt._check_cov(where)

    def after_inplace(self) -> None:     # never called: inplace is False
        raise NotImplementedError

    def predict(self, Phi: np.ndarray, Q: np.ndarray) -> None:
        if self.kind == "jazwinski":
            self.filt.predict(Phi, np.eye(self.n), psd_sqrt(Q))
        else:
            self.filt.predict(Phi, Q)

    def update(self, z, H, R, gate: bool = True, aid: str = ""):
        filt = self.filt
        if self.kind == "set-membership":
            rec = filt.update(z, H, R)
        else:
            saved = filt.gate_probability
            if not gate:
                filt.gate_probability = None
            try:
                rec = (filt.update(z, H, R, channel=aid) if self.kind == "adaptive"
                       else filt.update(z, H, R))
            finally:
                filt.gate_probability = saved
        return rec.innovation, rec.S, bool(rec.accepted), rec.nis, rec.threshold


def make_filter(kind: str, P0: np.ndarray, *, gate_probability: float | None,
                smf_scale: float = 1.0, adaptive_window: int = 20, engine: str = "kernels"):
    """The filter ``kind`` with initial covariance ``P0`` (zero state) for ``engine``.

    ``smf_scale``: the set-membership bound scale (its shape matrix is
    ``smf_scale P0``, its trace criterion weighted by ``sqrt(diag P0)``);
    ``adaptive_window``: epochs of the adaptive filter's window, 0 for the growing
    mean (thesis eq. 3.28).
    """
    if engine not in ENGINES:
        raise ValueError(f"engine must be one of {', '.join(ENGINES)}; got {engine!r}")
    n = P0.shape[0]
    x0 = np.zeros(n)
    gp = gate_probability
    window = int(adaptive_window) or None
    scale = np.sqrt(np.diag(P0))
    if engine == "python":
        if kind == "kf":
            f = KalmanFilter(x0, P0, gate_probability=gp)
        elif kind == "sequential":
            f = SequentialKalmanFilter(x0, P0, gate_probability=gp, gate_mode="vector")
        elif kind == "adaptive":
            f = AdaptiveKalmanFilter(x0, P0, gate_probability=gp, mode="q", window=window)
        elif kind == "jazwinski":
            f = JazwinskiFilter(x0, P0, gate_probability=gp, significance=1.0)
        else:
            f = SetMembershipFilter(x0, P0 * smf_scale, scale=scale)
        return ReferenceFilter(f, kind)
    from . import fast_filters as ff
    if kind == "kf":
        return ff.FastKalman(x0, P0, gate_probability=gp)
    if kind == "sequential":
        return ff.FastSequential(x0, P0, gate_probability=gp, gate_mode="vector")
    if kind == "adaptive":
        return ff.FastAdaptive(x0, P0, gate_probability=gp, window=window)
    if kind == "jazwinski":
        return ff.FastJazwinski(x0, P0, gate_probability=gp, significance=1.0)
    from .fast_set_membership import FastSetMembership
    return FastSetMembership(x0, P0 * smf_scale, scale=scale)
