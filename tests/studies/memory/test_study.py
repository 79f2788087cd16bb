"""The memory study: its plan, analysis, answer and command line."""

import dataclasses
import json

import pytest

from evorobo.cli import main
from evorobo.stats import compare
from evorobo.studies.driver import run_plan
from evorobo.tasks.resolve import resolve_config
from evorobo_studies.memory import analysis, plan
from evorobo_studies.memory.presets import FULL, QUICK

TINY = dataclasses.replace(FULL, runs=3, population=20, generations=4, states=(1, 4),
                           trails=(("santafe", 600),), bootstrap=100)


def test_every_config_resolves_with_equal_budget():
    for params in (FULL, QUICK):
        specs = plan.make_specs(params)
        assert len(specs) == len(params.trails) * (len(params.states) + 1)
        budgets = set()
        for s in specs:
            c = resolve_config(s["config"])
            budgets.add(c["evolution"]["population"] * c["evolution"]["generations"])
            assert c["task"]["steps"] == dict(params.trails)[s["trail"]]
        assert budgets == {params.budget}
    assert FULL.runs >= 50 and FULL.states == tuple(range(1, 11))
    assert [s["steps"] for s in plan.make_specs(FULL)][::11] == [600, 200]


def test_tiny_study_end_to_end(tmp_path):
    db, out = tmp_path / "m.db", tmp_path / "out"
    specs = plan.make_specs(TINY, "t")
    run_plan(specs, db, workers=1, quiet=True)
    result = analysis.analyse(db, specs, TINY, out)
    analysis.write_outputs(result, out)
    (trail,) = result["trails"]
    assert [r["label"] for r in trail["rows"]] == ["FSM-1", "FSM-4", "GP"]
    assert all(r["runs"] == 3 for r in trail["rows"])
    assert "| FSM-4 |" in trail["table_md"] and "| GP |" in trail["matrix_md"]
    for f in result["figures"]:
        assert (out / f.split("/")[-1]).stat().st_size > 1000
    summary = json.loads((out / "summary.json").read_text())
    assert summary["budget_per_run"] == 80 and summary["answer"]
    assert "## santafe" in (out / "report.md").read_text()
    # Analysing again (no new runs) gives the same tables: the study resumes, never reruns.
    run_plan(specs, db, workers=1, quiet=True)
    again = analysis.analyse(db, specs, TINY, tmp_path / "out2")
    assert again["trails"][0]["table_md"] == trail["table_md"]


def _trail(successes, runs=50):
    rows = []
    for label, k in successes.items():
        states = None if label == "GP" else int(label.split("-")[1])
        rows.append({"label": label, "states": states, "successes": k, "runs": runs,
                     "success_rate": k / runs, "success_rate_ci": [0.0, 1.0], "effort": None})
    pw = compare.pairwise(list(successes), list(successes.values()), [runs] * len(successes))
    return {"trail": "x", "steps": 1, "rows": rows, "pairwise": analysis._pairwise_json(pw)}


def test_answer_names_fewest_states_and_gp_comparison():
    t = _trail({"FSM-1": 0, "FSM-2": 3, "FSM-3": 40, "FSM-4": 42, "GP": 5})
    text = " ".join(analysis.answer([t], FULL))
    assert "solve it at least once: 2 (3/50)" in text
    assert "The best FSM is FSM-4" in text
    assert "not significantly worse than it (Fisher, Holm, 0.05): 3" in text
    assert "FSMs significantly beat GP at equal budget with 3, 4 states" in text
    t = _trail({"FSM-1": 0, "FSM-2": 0, "GP": 0})
    text = " ".join(analysis.answer([t], FULL))
    assert "no FSM of 1..2 states solved" in text and "No FSM size beats GP" in text


def test_missing_experiments_is_a_clean_error(tmp_path, capsys):
    from evorobo.runs.store import Store

    db = tmp_path / "m.db"
    Store(db, create=True).close()
    assert main(["study", "memory", "--analyse-only", "--db", str(db)]) == 2
    assert "not there yet" in capsys.readouterr().err


@pytest.mark.parametrize("args", [["--runs", "1"], ["--workers", "0"]])
def test_bad_arguments(tmp_path, capsys, args):
    assert main(["study", "memory", "--db", str(tmp_path / "m.db"), *args]) == 2
    assert capsys.readouterr().err.startswith("evorobo: error:")
    assert not (tmp_path / "m.db").exists()


def test_quick_cli(tmp_path):
    import time

    import numba

    before = numba.get_num_threads()
    t0 = time.perf_counter()
    assert main(["study", "memory", "--quick", "--quiet", "--db", str(tmp_path / "q.db")]) == 0
    took = time.perf_counter() - t0
    assert numba.get_num_threads() == before
    summary = json.loads((tmp_path / "memory-quick" / "summary.json").read_text())
    assert len(summary["trails"]) == 2 and all(len(t["rows"]) == 8 for t in summary["trails"])
    # the seconds of runs it reports are part of the command's own wall time (not a bound on
    # how long it may take: no test asserts a duration)
    assert 0 < summary["seconds_running"] <= took + 0.05


def test_answer_by_best_fitness_when_nothing_succeeds():
    import numpy as np

    best = {"FSM-1": np.full(20, 42.0), "FSM-2": np.linspace(60, 80, 20),
            "FSM-3": np.linspace(61, 81, 20), "GP": np.linspace(50, 70, 20)}
    names = list(best)
    pw = compare.pairwise(names, [0] * 4, [20] * 4, list(best.values()))
    rows = [{"label": n, "states": None if n == "GP" else int(n[-1]), "successes": 0,
             "runs": 20, "success_rate": 0.0, "success_rate_ci": [0.0, 0.17], "effort": None,
             "best_fitness_mean": float(np.mean(b))} for n, b in best.items()]
    t = {"trail": "x", "steps": 1, "rows": rows, "pairwise": analysis._pairwise_json(pw)}
    text = " ".join(analysis.answer([t], FULL))
    assert "the top structure is FSM-3 (mean 71.0 food)" in text
    assert "fewest states not significantly below it (Mann-Whitney, Holm) are 2" in text
    assert "GP (mean 60.0) is significantly below FSM-2, FSM-3" in text
    assert "significantly above FSM-1" in text


def test_kim_effort_column_and_relabelled_beta_model(tmp_path):
    db, out = tmp_path / "m.db", tmp_path / "out"
    specs = plan.make_specs(TINY, "k")
    run_plan(specs, db, workers=1, quiet=True)
    (trail,) = analysis.analyse(db, specs, TINY, out)["trails"]
    assert "Kim Eq. 1 E" in trail["table_md"] and "fitness-beta model" in trail["table_md"]
    assert "beta posterior" in trail["table_md"]
    for r in trail["rows"]:
        assert (r["kim_effort"] is None) == (r["effort"] is None)
        if r["effort"] is not None:
            assert r["kim_effort"] <= r["effort"]
