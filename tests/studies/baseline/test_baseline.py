"""The baseline study (the memory study's GP validated): Koza's settings, and `study baseline`
with its alias `study memory --validate` (the DEAP twin: `analysis/test_deap_koza.py`)."""

import json

import pytest

from evorobo.cli import main
from evorobo.tasks.resolve import resolve_config
from evorobo_studies.baseline.plan import validation_specs
from evorobo_studies.baseline.presets import VALIDATION


def test_validation_configs_are_kozas_settings():
    specs = validation_specs(VALIDATION)
    koza = [s for s in specs if s["kind"] == "koza"]
    assert sorted(s["steps"] for s in koza) == [400, 600]
    for s in koza:
        c = resolve_config(s["config"])
        e, g = c["evolution"], c["genome"]
        assert (e["population"], e["generations"], e["selection"], e["crossover"],
                e["reproduction"], e["mutation"], e["elitism"]) == (500, 51, "koza", 0.9, 0.1,
                                                                     0.0, 0)
        assert (g["max_depth"], g["internal_prob"], g["init_min_depth"], g["init_max_depth"],
                g["max_size"]) == (17, 0.9, 2, 6, 32000)
        assert c["experiment"]["runs"] >= 100
    study = [resolve_config(s["config"]) for s in specs if s["kind"] == "study"]
    assert [c["task"]["steps"] for c in study] == [400, 600]
    assert all(c["evolution"]["selection"] == "tournament" for c in study)
    assert VALIDATION.deap_runs >= 100


@pytest.mark.parametrize("command", [["baseline"], ["memory", "--validate"]])
def test_the_study_and_its_alias_refuse_alike(tmp_path, capsys, command):
    from evorobo.runs.store import Store

    db = tmp_path / "v.db"
    Store(db, create=True).close()
    assert main(["study", *command, "--analyse-only", "--db", str(db)]) == 2
    assert "experiment memval-santafe-koza-400 is not there yet" in capsys.readouterr().err
    assert main(["study", *command, "--quick", "--deap-runs", "7", "--db", str(db)]) == 2
    assert capsys.readouterr().err == "evorobo: error: --deap-runs: must be in 0..6, got 7\n"
    assert main(["study", *command, "--runs", "1", "--db", str(db)]) == 2
    assert "--runs: must be at least 2" in capsys.readouterr().err


@pytest.mark.slow
@pytest.mark.parametrize("command", [["baseline"], ["memory", "--validate"]])
def test_validation_quick_end_to_end(tmp_path, command):
    db = tmp_path / "v.db"
    assert main(["study", *command, "--quick", "--quiet", "--workers", "1",
                 "--db", str(db)]) == 0
    out = tmp_path / "memory-validation-quick"
    res = json.loads((out / "validation.json").read_text())
    assert len(res["rows"]) == 5 and res["deap"] is None
    assert (out / "validation_curves.png").stat().st_size > 1000
