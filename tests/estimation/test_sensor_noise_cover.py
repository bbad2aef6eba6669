"""The Allan-coverage linear programme of
:func:`strapdown.estimation.sensor_noise_cover.cover_allan` solved without scipy
(:func:`_solve_cover_lp`): against a closed form, a brute-force vertex enumeration, and
HiGHS (``scipy.optimize.linprog``, imported only here) on every preset."""
import itertools
import math
import subprocess
import sys

import numpy as np
import pytest

import strapdown.estimation.sensor_noise as sn
import strapdown.estimation.sensor_noise_cover as cover
from strapdown.imu.presets import preset_names


def _vertices_min(c, a):
    """Independent optimum: every vertex of ``a y >= 1, y >= 0`` (axis points and
    feasible pairwise intersections), the one of least ``c y``."""
    cand = [(np.max(1.0 / a[:, 0]), 0.0),
            (0.0, np.max(1.0 / a[:, 1]))]
    for i, j in itertools.combinations(range(len(a)), 2):
        m = np.array([a[i], a[j]])
        if abs(np.linalg.det(m)) > 1e-14 * np.abs(m).max() ** 2:
            y = np.linalg.solve(m, np.ones(2))
            if np.all(y >= 0):
                cand.append(tuple(y))
    cand = [y for y in cand if np.min(a @ np.array(y)) >= 1.0 - 1e-12]
    return min(cand, key=lambda y: c @ np.array(y))


def _highs_scaled(c, a):
    """HiGHS on the same LP with the variables scaled to coefficients <= 1 (its
    tolerances are absolute: on the raw LP, coefficients up to 1e14 and an optimum of
    1e-10, it stops up to 85 % above the optimum)."""
    from scipy.optimize import linprog
    if not (np.all(a > 0) and a.max() <= cover._LP_MAX_COEF):
        return None
    w = 1.0 / a.max(axis=0)
    cw = c * w
    res = linprog(cw / cw.max(), A_ub=-a * w, b_ub=-np.ones(len(a)),
                  bounds=[(0, None), (0, None)], method="highs")
    assert res.status == 0
    return tuple(res.x * w)


def test_closed_form_white_plus_random_walk_is_recovered():
    """A sensor that is exactly ``N²/T + K² T/3`` is covered by itself: the LP optimum
    is ``(N², K²)`` (any other feasible pair exceeds it on the whole grid), returned with
    the margin ``(1 + _MARGIN)`` in variance."""
    n, k = 2.9e-5, 4.1e-7           # rad/√s, rad/s/√s
    white, rw = cover.cover_allan(lambda T: n ** 2 / T + k ** 2 * T / 3.0, 0.005)
    f = math.sqrt(1.0 + cover._MARGIN)
    assert white == pytest.approx(n * f, rel=1e-9)
    assert rw == pytest.approx(k * f, rel=1e-9)


def test_random_lps_match_vertex_enumeration():
    rng = np.random.default_rng(11)
    for _ in range(200):
        m = int(rng.integers(1, 30))
        a = 10.0 ** rng.uniform(-3, 6, (m, 2))
        c = 10.0 ** rng.uniform(-4, 0, 2)
        y = np.array(cover._solve_cover_lp(c, a))
        y_ref = np.array(_vertices_min(c, a))
        assert np.min(a @ y) >= 1.0 - 1e-12 and np.all(y >= 0)
        assert c @ y == pytest.approx(c @ y_ref, rel=1e-12)


def test_out_of_range_lp_is_flagged_for_the_split_cover():
    a = np.array([[1.0, 2e15], [3.0, 1.0]])
    assert cover._solve_cover_lp(np.ones(2), a) is None
    assert cover._solve_cover_lp(np.ones(2), a * 1e-2) is not None


def _preset_calls():
    """Every ``cover_allan`` call of the presets (both sensors; 15/21 states, every
    dynamics, with and without misalignment states)."""
    calls = []
    real = sn.cover_allan

    def record(avar, dt, band=cover.BAND, *args):
        calls.append((avar, dt, band))
        return real(avar, dt, band, *args)
    sn.cover_allan = record
    try:
        for name, states, dyn, mis in itertools.product(preset_names(), (15, 21),
                                                         list(sn.DYNAMICS), (False, True)):
            sn.noise_from_preset(name, states, dynamics=dyn, misalignment_states=mis)
    finally:
        sn.cover_allan = real
    return calls


def _cover_ref(avar, dt, band):
    """``cover_allan`` recomputed with HiGHS on the scaled LP (the module docstring's (3):
    constraints on the grid ``[dt, 1e5 s]`` where the variance is not negligible,
    objective ``Σ A_f / A_s`` over the band; the split cover where HiGHS cannot take the
    coefficients; then the coverage scaling on a 10x denser grid)."""
    T_c = cover._grid(dt, max(cover.COVER_MAX, 10 * dt))
    a_c = avar(T_c)
    T_o = cover._grid(max(band[0], dt), max(band[1], 10 * max(band[0], dt)))
    a_o = avar(T_o)
    s1, s2 = np.max(a_c * T_c), np.max(3.0 * a_c / T_c)
    ref = np.maximum(a_o, np.max(a_o) * 1e-30)
    c = np.array([np.sum(s1 / T_o / ref), np.sum(s2 * T_o / 3.0 / ref)])
    c = c / c.max()
    keep = (a_c > 0) & ((a_c * T_c > 1e-12 * s1) | (3.0 * a_c / T_c > 1e-12 * s2))
    a = np.column_stack([s1 / T_c[keep] / a_c[keep], s2 * T_c[keep] / 3.0 / a_c[keep]])
    y = _highs_scaled(c, a)
    x1, x2 = (y[0] * s1, y[1] * s2) if y is not None else cover._split_cover(T_c, a_c, T_o, ref)
    T_d = np.logspace(math.log10(T_c[0]), math.log10(T_c[-1]), 10 * T_c.size)
    a_d = avar(T_d)
    ok = a_d > 0
    ratio = np.min((x1 / T_d[ok] + x2 * T_d[ok] / 3.0) / a_d[ok])
    scale = max(1.0, 1.0 / ratio) * (1.0 + cover._MARGIN)
    return math.sqrt(x1 * scale), math.sqrt(x2 * scale), y is None


def test_every_preset_matches_highs(monkeypatch):
    """The exact optimum equals HiGHS's (scaled LP) on every LP the presets make: the
    objective to 1e-9 and the returned ``(N_f, K_f)`` to 1e-6."""
    calls = _preset_calls()
    lps = []
    real_lp = cover._solve_cover_lp

    def record_lp(c, a):
        lps.append((c.copy(), a.copy()))
        return real_lp(c, a)
    monkeypatch.setattr(cover, "_solve_cover_lp", record_lp)
    n_split = 0
    for call in calls:
        white, rw = cover.cover_allan(*call)
        w_ref, rw_ref, split = _cover_ref(*call)
        n_split += split
        assert white == pytest.approx(w_ref, rel=1e-6)
        assert rw == pytest.approx(rw_ref, rel=1e-6)
    assert 0 < n_split < len(calls)          # e.g. grade_ring_laser: the split cover
    for c, a in {(c.tobytes(), a.tobytes()): (c, a) for c, a in lps}.values():
        y, y_ref = real_lp(c, a), _highs_scaled(c, a)
        assert (y is None) == (y_ref is None)
        if y is not None:
            assert c @ np.array(y) == pytest.approx(c @ np.array(y_ref), rel=1e-9)


def test_cover_allan_needs_no_scipy_optimize():
    # imported first: the module's CONSUMER_MEMS default uses scipy.optimize.nnls (imu.model)
    code = ("import sys\n"
            "from strapdown.estimation.sensor_noise_cover import cover_allan\n"
            "for m in [m for m in sys.modules if m.startswith('scipy.optimize')]:\n"
            "    del sys.modules[m]\n"
            "sys.modules['scipy.optimize'] = None\n"
            "print(cover_allan(lambda T: 1e-8 / T + 1e-12 * T, 0.01))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr[-500:]
