"""The strategies' examples (examples/*-*.toml, docs/strategies.md) run through the CLI in a
reduced form, as CI runs them."""

import json
from pathlib import Path

import pytest

pytest.importorskip("cma")
pytest.importorskip("ribs")

from evorobo.cli import main  # noqa: E402

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@pytest.mark.parametrize("name,table,metric", [
    ("cmaes-rosenbrock.toml", "metrics", "sigma"),
    ("map-elites-arm.toml", "archive", "coverage"),
    ("nsga2-zdt1.toml", "front", "hypervolume"),
])
def test_strategy_example(tmp_path, name, table, metric, capsys):
    db = tmp_path / "r.db"
    assert main(["run", str(EXAMPLES / name), "--runs", "2", "--db", str(db), "--quiet",
                 "--set", "evolution.generations=8"]) == 0
    out = tmp_path / "t.json"
    assert main(["export", "--db", str(db), "--table", table, "--format", "json", "--out",
                 str(out), "--quiet"]) == 0
    rows = json.loads(out.read_text())
    assert rows and {r["run"] for r in rows} == {0, 1}
    capsys.readouterr()
    assert main(["status", "--db", str(db), "--json"]) == 0
    (exp,) = json.loads(capsys.readouterr().out)["experiments"]
    assert exp["done"] == 2 and exp["strategy_status"][metric] is not None
