"""The modular study's post-run analysis (`evorobo_studies.modular.analysis`) on a tiny run."""

import pytest

from evorobo.errors import UserError
from evorobo.tasks import resolve


def tiny_stairs():
    return resolve.resolve_config({
        "experiment": {"name": "tiny-stairs", "seed": 7, "runs": 2},
        "task": {"kind": "modular", "arena": "stairs", "duration": 0.6, "settle": 0.2,
                 "max_modules": 5},
        "genome": {"kind": "gp"},
        "evolution": {"population": 6, "generations": 3, "crossover": 0.5, "mutation": 0.4,
                      "elitism": 1, "tournament_size": 2},
    })


def test_analysis_gives_rates_with_intervals(tmp_path):
    from evorobo.runs.batch import run_experiment
    from evorobo_studies.modular import stored_config
    from evorobo_studies.modular.analysis import analyse_experiment

    cfg = tiny_stairs()
    db = tmp_path / "m.db"
    run_experiment(cfg, db, workers=1, quiet=True)
    s = analyse_experiment(db, stored_config(db, cfg["experiment"]["name"]), tmp_path,
                           media=False, progress=False)
    r = s["rates"]["best_of_run"]["climbs_first_step"]
    assert r["n"] == 2 and 0 <= r["ci"][0] <= r["ci"][1] <= 1 and r["method"] == "clopper-pearson"
    assert s["random_baseline"]["rates"]["finding"]["n"] == 50
    assert (tmp_path / f"{cfg['experiment']['name']}-fitness.png").stat().st_size > 1000
    md = (tmp_path / f"{cfg['experiment']['name']}-tables.md").read_text()
    assert md.count("\n| 0 |") == 1 and "climbs onto step 1" in md
    with pytest.raises(UserError, match="no experiment"):
        stored_config(db, "nope")
