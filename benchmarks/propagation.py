"""Microbenchmark of the covariance-propagation kernel of the INS/GNSS integration.

Times :func:`strapdown.estimation._propagation_kernels._propagate_nb` (and
:func:`_intervals_nb`) on the chunks of the ``strapdown bench`` cases: 21 states,
200 intervals of one 200 Hz sample per GNSS epoch; 15 states, 10 intervals of 0.1 s
(100 samples of 1 kHz). Reported per interval: the median over ``--repeats`` of
``process_time`` (the machine is shared: medians, CPU time, and the load average
are printed).

Run: ``python benchmarks/propagation.py [--repeats 15] [--baseline FILE.py|MODULE]``;
with ``--baseline`` a module (a file with absolute imports, or a dotted name) defining
the same kernels is timed beside the installed one, on the same inputs.
"""
from __future__ import annotations

import argparse
import importlib.util
import json
import os
import time

import numpy as np

from strapdown import rotation as rot
from strapdown.estimation import _propagation_kernels as current

CASES = {   # name: (n, ncore, i_mis, K intervals per call, T, with_phi, tau)
    "21": (21, 21, -1, 200, 0.005, False, 0.0),
    "21_phi": (21, 21, -1, 200, 0.005, True, 0.0),
    "15": (15, 15, -1, 10, 0.1, False, 0.0),
    "15_phi": (15, 15, -1, 10, 0.1, True, 0.0),
    "37_mis": (37, 21, 21, 200, 0.005, False, 300.0),
}


def inputs(n, K, T, seed=0):
    """Navigator rows, f_b, w_b, T, qdiag and an SPD covariance of one chunk."""
    rng = np.random.default_rng(seed)
    rows = np.empty((K, 11))
    for k in range(K):
        q = rot.quat_from_rph(0.01, -0.02, 1.0 + 1e-3 * k)
        rows[k] = np.r_[0.0, 0.785 + 1e-7 * k, 0.2, 100.0, 10.0, 5.0, 0.1, q]
    f = np.tile([0.1, -0.05, -9.80], (K, 1)) + rng.normal(0, 0.1, (K, 3))
    w = rng.normal(0, 0.01, (K, 3))
    qd = rng.uniform(1e-10, 1e-6, n)
    L = rng.normal(size=(n, n))
    P = L @ L.T * 1e-4 + np.eye(n)
    return rows, f, w, np.full(K, T), qd, P


def time_propagate(mods, case, repeats, inner):
    """Seconds per interval of each module's ``_propagate_nb``: (median, best) over
    ``repeats`` rounds, the modules interleaved within each round."""
    n, ncore, i_mis, K, T, with_phi, tau = CASES[case]
    rows, f, w, dts, qd, P0 = inputs(n, K, T)
    for mod in mods.values():   # compile / load from the cache
        mod._propagate_nb(rows, f, w, dts, qd, ncore, i_mis, tau, tau, np.eye(n), P0.copy(),
                          with_phi)
    res = {name: [] for name in mods}
    for _ in range(repeats):
        for name, mod in mods.items():
            Phi, P = np.eye(n), P0.copy()
            t0 = time.process_time()
            for _ in range(inner):
                mod._propagate_nb(rows, f, w, dts, qd, ncore, i_mis, tau, tau, Phi, P,
                                  with_phi)
                if not with_phi:   # keep the covariance bounded (same work per call)
                    P[:, :] = P0
            res[name].append((time.process_time() - t0) / (inner * K))
    return {name: (float(np.median(r)), float(np.min(r))) for name, r in res.items()}


def time_intervals(mods, m, m_cov, repeats, inner):
    """Seconds per sample of each module's ``_intervals_nb`` (median over ``repeats``
    rounds, the modules interleaved) on a chunk of ``m`` samples."""
    rng = np.random.default_rng(1)
    dt = 0.005 if m_cov == 1 else 0.001
    tt = np.arange(m + 1) * dt
    gi, ai = rng.normal(0, 1e-4, (m, 3)), rng.normal(0, 0.05, (m, 3))
    out = np.zeros((m, 14))
    out[:, 0] = tt[1:]
    out_t = np.ascontiguousarray(out[:, 0])
    last = np.zeros(11)
    for mod in mods.values():
        mod._intervals_nb(tt, gi, ai, out_t, out, last, m_cov)
    res = {name: [] for name in mods}
    for _ in range(repeats):
        for name, mod in mods.items():
            t0 = time.process_time()
            for _ in range(inner):
                mod._intervals_nb(tt, gi, ai, out_t, out, last, m_cov)
            res[name].append((time.process_time() - t0) / (inner * m))
    return {name: float(np.median(r)) for name, r in res.items()}


def load(path):
    if not path.endswith(".py"):
        return importlib.import_module(path)
    spec = importlib.util.spec_from_file_location("baseline_kernels", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=15)
    ap.add_argument("--inner", type=int, default=200)
    ap.add_argument("--baseline", default=None)
    ap.add_argument("--cases", default=",".join(CASES))
    a = ap.parse_args()
    mods = {"current": current}
    if a.baseline:
        mods["baseline"] = load(a.baseline)
    out = {"loadavg_before": os.getloadavg()}
    for case in a.cases.split(","):
        inner = a.inner if CASES[case][3] > 50 else a.inner * 20
        for name, (med, best) in time_propagate(mods, case, a.repeats, inner).items():
            out[f"propagate_{case}_{name}_us"] = round(med * 1e6, 3)
            out[f"propagate_{case}_{name}_best_us"] = round(best * 1e6, 3)
    for (m, m_cov), inner in (((200, 1), a.inner), ((1000, 100), a.inner // 4)):
        for name, v in time_intervals(mods, m, m_cov, a.repeats, inner).items():
            out[f"intervals_m{m}_cov{m_cov}_{name}_ns_per_sample"] = round(v * 1e9, 1)
    out["loadavg_after"] = os.getloadavg()
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
