"""`evorobo bench run` pieces: the DEAP side runs the same settings; the CLI checks arguments."""

import pytest

from evorobo.bench import ant_runs
from evorobo.cli import main
from evorobo.tasks.resolve import resolve_config


def small(**evo):
    raw = {**ant_runs.KOZA, "evolution": {**ant_runs.KOZA["evolution"], "population": 30,
                                          "generations": 4, **evo}}
    return resolve_config(raw)


def test_deap_side_runs_koza_settings_reduced():
    pytest.importorskip("deap")
    cfg = {**small(), "_food": 89}
    out = ant_runs._deap_run(cfg, 0)
    assert len(out["curve_best"]) == 4 and 0 < out["best"] <= 89
    assert 30 <= out["evaluations"] <= 120 and out["cpu"] > 0


def test_evorobo_side_reports_its_run():
    out = ant_runs._evorobo_run(small(), 3)
    assert len(out["curve_best"]) == 4 and out["evaluations"] <= 120
    assert out["best"] == max(out["curve_best"])


@pytest.mark.parametrize("args, msg", [(["--runs", "0"], "--runs"),
                                       (["--deap-runs", "-1"], "--deap-runs"),
                                       (["--workers", "0"], "--workers")])
def test_bad_arguments(capsys, args, msg):
    assert main(["bench", "run", *args]) == 2
    assert msg in capsys.readouterr().err


@pytest.mark.slow
def test_bench_run_small(tmp_path):
    out = ant_runs.bench_run(runs=2, deap_runs=1, workers=2, quiet=True,
                             plot_path=tmp_path / "b.png")
    assert out["runs"] == 2 and out["speedup_vs_deap"] > 1
    assert (tmp_path / "b.png").stat().st_size > 0
