"""`evorobo bench pursuit`: the exact and RK4 kernels timed and measured against 1 ms, and the
RK4 kernel against its NumPy twin (a benchmark, not a timed test: only that it runs and agrees)."""

import json

import pytest

from evorobo.cli import main


def test_bench_agrees_with_numpy_twin_and_reports_both_kernels(capsys):
    assert main(["bench", "pursuit", "--json", "--lanes", "40", "--seconds", "2",
                 "--repeats", "1", "--genomes", "8", "--trials", "1", "--accuracy-genomes", "3",
                 "--accuracy-trials", "1"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["agree_1e-9"] and out["max_abs_diff"] <= 1e-9
    assert out["numpy"]["lane_steps_per_s"] > 0 and out["speedup_vs_numpy"] > 0
    for case in "AB":
        c = out["cases"][case]
        assert c["robot_seconds_per_s"] > 0 and c["rk4_robot_seconds_per_s"] > 0
        assert c["speedup_vs_rk4"] == pytest.approx(c["rk4_s"] / c["exact_s"])
        assert c["rk4_dt"] == {"A": 0.05, "B": 0.02}[case] and c["dt"] == 0.05
        for k in ("exact", "rk4"):
            assert 0 <= c["accuracy"][k]["mean_rel"] < 1
