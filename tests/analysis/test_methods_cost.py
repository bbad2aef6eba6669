"""Tests of the accuracy-versus-cost study of the attitude methods and of the two CLI commands."""
import json

import numpy as np
import pytest
import typer
from typer.testing import CliRunner

from strapdown.analysis.methods_cost import flop_count, methods_cost, time_per_update
from strapdown.mechanization.integrators import get_method


def test_flop_count_from_stages():
    # rk4 quaternion: 4 Z (24 each) + 2·4·(3 + 4) combination + 11 normalization
    assert flop_count("quaternion", "rk4") == {"evaluations": 4, "flops": 163, "special": 2}
    assert flop_count("quaternion", "euler")["flops"] == 24 + 2 * 4 * 1 + 11
    for rep in ("euler", "dcm", "quaternion", "rotvec"):
        f = [flop_count(rep, m)["flops"] for m in ("euler", "midpoint", "kutta3", "rk4")]
        assert f == sorted(f)
        for m in ("euler", "kutta3", "rk38", "abm4"):
            meth = get_method(m)
            assert flop_count(rep, m)["evaluations"] == (2 if meth.kind == "pc" else len(meth.b))
    assert flop_count("rotvec", "coning")["flops"] < flop_count("rotvec", "euler")["flops"]
    with pytest.raises(ValueError):
        flop_count("quaternion", "coning")


def test_time_per_update_is_measured():
    t1 = time_per_update("quaternion", "euler", n_updates=2000, repeat=2)
    t4 = time_per_update("quaternion", "rk4", n_updates=2000, repeat=2)
    assert 0 < t1 < 1e-4 and 0 < t4 < 1e-4


def test_methods_cost_orders_and_table():
    err, cost = methods_cost((0.01, 0.02), ("quaternion", "rotvec"), ("euler", "rk4", "coning"),
                             duration=2.0, time_updates=500, repeat=1)
    assert len(cost) == 5                               # coning only with rotvec
    assert set(cost.columns) >= {"flops", "special", "time_per_update_ns", "order"}
    for (rep, meth), g in err.groupby(["representation", "method"]):
        if meth == "coning":
            continue
        e = g.sort_values("step")["error_arcsec"].abs().to_numpy()
        order = np.log2(e[1] / e[0])
        assert order == pytest.approx(get_method(meth).order, abs=0.4), (rep, meth, order)


@pytest.fixture(scope="module")
def cli_app():
    from strapdown.cli.study import register
    app = typer.Typer()
    study = typer.Typer()
    app.add_typer(study, name="study")
    register(study)
    return app


def test_cli_methods_json(cli_app, tmp_path):
    png = tmp_path / "m.png"
    res = CliRunner().invoke(cli_app, ["study", "methods", "--steps", "0.01,0.02", "--duration",
                                       "1", "--time-updates", "200", "--json", "--plot",
                                       str(png)])
    assert res.exit_code == 0, res.output
    out = json.loads(res.output)
    assert {"errors", "cost", "tradeoff", "resolution"} <= set(out)
    assert len(out["cost"]) == 41 and png.stat().st_size > 0


def test_cli_wordlength(cli_app, tmp_path):
    csv = tmp_path / "w.csv"
    res = CliRunner().invoke(cli_app, ["study", "wordlength", "--cycles", "0.001,0.004",
                                       "--bits", "24,53", "--freqs", "5", "--duration", "0.5",
                                       "--out", str(csv)])
    assert res.exit_code == 0, res.output
    assert "arcsec/s" in res.output and csv.stat().st_size > 0
    res = CliRunner().invoke(cli_app, ["study", "wordlength", "--arithmetic", "decimal"])
    assert res.exit_code == 2 and "option '--arithmetic'" in res.output and "'decimal'" in res.output
