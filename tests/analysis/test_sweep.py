"""The sweep runner: order, seeds, errors, serial/parallel equivalence."""
from __future__ import annotations

import time

import numpy as np
import pandas as pd
import pytest

from strapdown.analysis.sweep import SweepCaseError, case_seeds, run_sweep


def _square(x, delay=0.0):
    # the later cases finish first when delay decreases with x: checks the ordering
    time.sleep(delay)
    return {"y": x * x}


def _draw(x, seed):
    return {"u": float(np.random.default_rng(seed).uniform())}


def _boom(x):
    if x == 2:
        raise ValueError("bad x")
    return {"y": x}


def _rows(x):
    return [{"k": k, "y": x + k} for k in range(3)]


def test_order_is_the_case_order_whatever_the_completion_order():
    cases = [{"x": i, "delay": 0.05 * (5 - i)} for i in range(6)]
    df = run_sweep(_square, cases, workers=2, progress=False)
    assert list(df["x"]) == list(range(6))
    assert list(df["y"]) == [i * i for i in range(6)]
    serial = run_sweep(_square, cases, workers=1, progress=False)
    pd.testing.assert_frame_equal(df, serial)


def test_seeds_are_per_case_independent_and_reproducible():
    cases = [{"x": i} for i in range(5)]
    a = run_sweep(_draw, cases, workers=2, progress=False, seed=123)
    b = run_sweep(_draw, cases, workers=1, progress=False, seed=123)
    pd.testing.assert_frame_equal(a, b)
    assert list(a["seed"]) == case_seeds(123, 5)
    # the seeds come from SeedSequence(123).spawn(5)
    ss = np.random.SeedSequence(123).spawn(5)
    assert a["seed"].iloc[3] == int(ss[3].generate_state(1, dtype=np.uint64)[0])
    assert a["seed"].nunique() == 5 and a["u"].nunique() == 5
    c = run_sweep(_draw, cases, workers=1, progress=False, seed=124)
    assert not np.allclose(a["u"], c["u"])
    # a case's own seed is kept
    d = run_sweep(_draw, [{"x": 0, "seed": 7}], workers=1, progress=False, seed=123)
    assert d["seed"].iloc[0] == 7


@pytest.mark.parametrize("workers", [1, 2])
def test_error_names_the_case(workers):
    cases = [{"x": i} for i in range(4)]
    with pytest.raises(SweepCaseError) as info:
        run_sweep(_boom, cases, workers=workers, progress=False)
    assert info.value.index == 2 and info.value.case == {"x": 2}
    assert "bad x" in str(info.value) and "'x': 2" in str(info.value)
    df = run_sweep(_boom, cases, workers=workers, progress=False, on_error="record")
    assert df["error"].isna().tolist() == [True, True, False, True]
    assert "bad x" in df["error"].iloc[2]


def test_several_rows_per_case_and_progress_bar():
    df = run_sweep(_rows, [{"x": 10}, {"x": 20}], workers=1, progress=True)
    assert list(df["x"]) == [10, 10, 10, 20, 20, 20]
    assert list(df["y"]) == [10, 11, 12, 20, 21, 22]
    with pytest.raises(ValueError, match="on_error"):
        run_sweep(_rows, [{"x": 1}], on_error="ignore")
    assert run_sweep(_rows, [], progress=False).empty
    df = run_sweep(_whole, [{"x": 1}, {"x": 2}], workers=2, progress=False, unpack=False)
    assert list(df["n"]) == [1, 1]


def _whole(case):
    return {"n": len(case)}
