"""`study memory --pareto` (NSGA-II over FSMs of up to 10 states), tiny, from the CLI."""

import json

from evorobo.cli import main


def test_memory_pareto_tiny(tmp_path, capsys):
    db, out = tmp_path / "p.db", tmp_path / "out"
    args = ["study", "memory", "--pareto", "--quick", "--runs", "2", "--db", str(db), "--out",
            str(out), "--quiet", "--set", "evolution.generations=4",
            "--set", "evolution.population=24"]
    assert main(args) == 0
    res = json.loads((out / "pareto.json").read_text())
    assert [t["trail"] for t in res["trails"]] == ["santafe", "johnmuir"]
    for t in res["trails"]:
        rows = t["rows"]
        assert [r["states"] for r in rows] == list(range(1, 11))
        food = [r["mean_food"] for r in rows]
        assert food == sorted(food)  # more states allowed: never less food
        assert all(len(r["best_per_run"]) == 2 for r in rows)
        assert "fewest states" in t["answer"]
    assert (out / "pareto-fronts.png").stat().st_size > 10_000
    assert "states <= k" in capsys.readouterr().out
    assert main([*args, "--analyse-only"]) == 0  # what is stored is analysed again, the same
    assert json.loads((out / "pareto.json").read_text())["trails"] == res["trails"]
