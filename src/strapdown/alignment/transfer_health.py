r"""Health monitor of the transfer-alignment filter: the lock-out detector
(``_Health``) and the rejection report with the degraded-result warnings
(``_report``) of :func:`strapdown.alignment.transfer.transfer_align`.

Health monitor (no lock-out)
----------------------------
Every update is χ²-gated (``gate_probability``). A lock-out, the filter
rejecting every measurement while the free MEMS solution drifts away, is
detected by either of

- a run of ``lockout_run`` consecutive rejected updates of one type;
- more than ``lockout_fraction`` of the updates of the last
  ``lockout_window`` seconds rejected (at least ``lockout_run`` updates);

and answered (``recovery=True``) first by *covariance inflation* of the
navigation and bias states, ``P <- K P K`` with ``K = sqrt(k)`` on position,
velocity, attitude and biases (``k = inflation_factor``; correlations kept; the
mounting and lever arm keep theirs, so that a glitch of the reference is not
absorbed into them), which widens the gate so that the true innovations are
accepted again; if the next trigger comes before the filter has recovered
(``lockout_run`` consecutive accepted updates), by a *re-initialisation* of
the MEMS position, velocity and attitude from the reference (``C_nm = C_nb
C_bm_est``, the lever-arm velocity added) with the covariance of those states
re-built as at the start (``P_phi = C_nb P_mu C_nb^T + sigma_att^2 I``,
``cov(phi, y) = C_nb cov(mu, y)``), the mounting, lever-arm and bias estimates
being kept; if that does not help either, by inflating all states
(``inflate_all``, P <- k P), then re-initialising again, alternately. Each
action is an event (``TransferResult.events``: time, reason, action, what was
reset).

A run ends *degraded* (``info["degraded"]``, with the reasons in
``info["warnings"]``) when more than ``max_rejected_fraction`` of all updates
were rejected, when the last quarter of the updates is mostly rejected, when
a lock-out event happened in the last quarter of the run (not settled), or
when the mean normalized innovation ``NIS / m`` of the accepted updates of the
last quarter exceeds ``max_mean_nis`` (innovations systematically larger than
the filter predicts: its σ are not to be trusted), or when a bias, mounting
or lever-arm estimate ends more than ``max_prior_ratio`` (5) prior σ from its
prior value (the prior, typically the MEMS grade, was too optimistic: with a
5 °/h prior for a 500 °/h gyro the health monitor keeps the filter running,
but the bias error is absorbed into the mounting, which ends degrees off with a
σ of hundredths of a degree).
"""
from __future__ import annotations

import math
from collections import deque
from typing import Any

import pandas as pd

from .transfer_config import TransferConfig

class _Health:
    """Lock-out detector of the transfer filter (module notes, "Health monitor")."""

    def __init__(self, cfg: TransferConfig):
        self.cfg = cfg
        self.run: dict[str, int] = {}
        self.recent: deque = deque()
        self.ok_run = 0
        self.recovered = True
        self.last_action: str | None = None

    def add(self, t: float, kind: str, accepted: bool) -> None:
        if accepted:
            self.run[kind] = 0
            self.ok_run += 1
            if self.ok_run >= self.cfg.lockout_run:
                self.recovered = True
        else:
            self.run[kind] = self.run.get(kind, 0) + 1
            self.ok_run = 0
        self.recent.append((t, accepted))

    def trigger(self, t: float) -> tuple[str, str] | None:
        """``(reason, action)`` if a lock-out is detected at ``t`` (then the counters restart)."""
        c = self.cfg
        while self.recent and self.recent[0][0] < t - c.lockout_window:
            self.recent.popleft()
        kind, worst = max(self.run.items(), key=lambda kv: kv[1], default=("", 0))
        n = len(self.recent)
        frac = (sum(not a for _, a in self.recent) / n) if n else 0.0
        if worst >= c.lockout_run:
            reason = f"{worst} consecutive {kind} updates rejected"
        elif n >= c.lockout_run and frac > c.lockout_fraction:
            reason = (f"{frac:.0%} of the {n} updates of the last {c.lockout_window:g} s "
                      "rejected")
        else:
            return None
        if self.recovered or self.last_action is None:
            action = "inflate"
        elif self.last_action == "reinit":
            action = "inflate_all"
        else:
            action = "reinit"
        self.last_action = action
        self.recovered = False
        self.run = {}
        self.recent.clear()
        self.ok_run = 0
        return reason, action


def _report(inn: pd.DataFrame, ev: pd.DataFrame, cfg: TransferConfig
            ) -> tuple[dict[str, Any], list[str]]:
    """Rejection report and the degraded-result warnings (module notes)."""
    def stats(d: pd.DataFrame) -> dict[str, Any]:
        nu = int(len(d))
        nr = int((~d["accepted"]).sum()) if nu else 0
        return {"updates": nu, "rejected": nr, "rejected_fraction": nr / nu if nu else 0.0,
                "max_nis": float(d["nis"].max()) if nu else 0.0}

    rep = stats(inn)
    rep["by_type"] = {k: stats(d) for k, d in inn.groupby("type", sort=False)}
    tail = inn.iloc[int(0.75 * len(inn)):]
    acc = tail[tail["accepted"]]
    rep["mean_nis_last"] = float((acc["nis"] / acc["dof"]).mean()) if len(acc) else math.nan
    rep["rejected_fraction_last"] = (float((~tail["accepted"]).mean()) if len(tail)
                                     else 0.0)
    rep["events"] = int(len(ev))
    rep["inflations"] = int((ev["action"] == "inflate").sum()) if len(ev) else 0
    rep["reinits"] = int((ev["action"] == "reinit").sum()) if len(ev) else 0
    warn = []
    if len(ev) and len(inn):
        t_q = float(inn["t"].iloc[0] + 0.75 * (inn["t"].iloc[-1] - inn["t"].iloc[0]))
        late = ev[ev["t"] >= t_q]
        if len(late):
            warn.append(f"{len(late)} lock-out event(s) in the last quarter of the run (from "
                        f"t = {t_q:.6g} s): the filter has not settled")
    if rep["rejected_fraction"] > cfg.max_rejected_fraction:
        warn.append(f"{rep['rejected_fraction']:.0%} of the {rep['updates']} updates were "
                    f"rejected (limit {cfg.max_rejected_fraction:.0%})")
    if rep["rejected_fraction_last"] > cfg.max_rejected_fraction:
        warn.append(f"{rep['rejected_fraction_last']:.0%} of the updates of the last quarter "
                    "were rejected: the filter ends locked out")
    if math.isfinite(rep["mean_nis_last"]) and rep["mean_nis_last"] > cfg.max_mean_nis:
        warn.append(f"mean NIS/m of the last quarter {rep['mean_nis_last']:.3g} exceeds "
                    f"{cfg.max_mean_nis:g}: the innovations are larger than the filter "
                    "predicts (MEMS grade or reference sigma too optimistic?)")
    return rep, warn
