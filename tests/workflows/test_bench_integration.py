"""INS/GNSS benchmarks: the covariance cases and the filter matrix (small sizes)."""
import math

import numpy as np
import pytest

from strapdown.estimation.integration import FILTERS
from strapdown.workflows.bench_integration import (bench_data, benchmark_filters,
                                                   benchmark_integration, machine_load)


def test_benchmark_integration_small():
    r = benchmark_integration("15", duration=10.0, repeats=1)
    assert r["samples"] == 10001 and r["samples_per_s"] > 0 and r["peak_bytes_per_sample"] > 0
    assert "load" in r
    with pytest.raises(ValueError):
        benchmark_integration("9")


def test_bench_data_gnss_rate():
    imu, gnss = bench_data(100.0, 10.0, 10.0)
    assert len(imu[0]) == 1001
    np.testing.assert_allclose(np.diff(gnss.index.to_numpy()), 0.1, rtol=1e-9)
    assert gnss.index[0] > imu[0][0] and gnss.index[-1] <= imu[0][-1]


def test_benchmark_filters_every_filter():
    r = benchmark_filters(states=(15,), gnss_rates=(1.0,), duration=8.0, repeats=1,
                          with_pyins=False)
    assert [row["filter"] for row in r["rows"]] == list(FILTERS)
    assert all(row["samples_per_s"] > 0 and row["epochs"] == 7 for row in r["rows"])
    assert not r["pyins"] and "ratio_vs_pyins" not in r["rows"][0]
    assert math.isnan(machine_load()) or machine_load() >= 0
