"""Configs and comparisons for the strategies' runner tests (test_strategies_*.py); a test
module that imports them is skipped where the optional extras the strategies use are missing."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from evorobo.runs.batch import run_experiment
from evorobo.runs.store import Store
from evorobo.tasks.resolve import resolve_config
from tests.runs.helpers import assert_same_results

pytest.importorskip("cma")  # CMA-ES
pytest.importorskip("ribs")  # MAP-Elites

ROOT = Path(__file__).resolve().parents[2]
TASKS = "tests.evolve.strategies.tasks"
# Small enough for the suite, long enough that every segment size the tests use (2 to 7
# generations) cuts each run several times, and that the kill test's kills (3 to 12 segments of
# 2 generations apart) all land before the last segment.
CONFIGS = {
    "cmaes": {"experiment": {"name": "s-cmaes", "seed": 4, "runs": 2},
              "task": {"kind": f"{TASKS}:rosenbrock"},
              "evolution": {"strategy": "cmaes", "generations": 24, "stop_at_success": False},
              "strategy": {"restarts": 2, "options": {"tolfun": 1.0}}},
    "map-elites": {"experiment": {"name": "s-me", "seed": 4, "runs": 2},
                   "task": {"kind": f"{TASKS}:described"},
                   "evolution": {"strategy": "map-elites", "population": 16,
                                 "generations": 16},
                   "strategy": {"descriptors": ["d0", "d1"], "bins": [8, 8], "low": [0, 0],
                                "high": [1, 1], "emitter": "cma-me", "emitters": 2}},
    "nsga2": {"experiment": {"name": "s-nsga2", "seed": 4, "runs": 2},
              "task": {"kind": "ant", "steps": 200}, "genome": {"kind": "fsm", "states": 6},
              "evolution": {"strategy": "nsga2", "population": 40, "generations": 14,
                            "crossover": 0.5, "mutation": 0.5, "stop_at_success": False},
              "strategy": {"objectives": ["fitness", "states"], "senses": ["max", "min"],
                           "reference": [0, 7]}},
}


def cfg(name, eval_workers=None):
    raw = json.loads(json.dumps(CONFIGS[name]))
    if eval_workers:
        raw["experiment"]["eval_workers"] = eval_workers
    return resolve_config(raw)


def strategy_tables(db):
    with Store(db, readonly=True) as s:
        return [getattr(s, t)().reset_index(drop=True) for t in ("metrics", "archive", "front",
                                                                 "layouts")]


def assert_each_segment_once(db):
    """Each run's committed segments tile its generations (no run done twice)."""
    with Store(db, readonly=True) as s:
        seg = s.segments()
    for _, g in seg.groupby(["experiment", "run"]):
        g = g.sort_values("first_generation")
        firsts, lasts = g["first_generation"].tolist(), g["last_generation"].tolist()
        assert firsts[0] == 0 and all(f == p + 1 for f, p in zip(firsts[1:], lasts[:-1]))


def assert_same(db_a, db_b):
    assert_same_results(db_a, db_b)
    for a, b in zip(strategy_tables(db_a), strategy_tables(db_b)):
        assert a.equals(b)


def run_configs(db, eval_workers=None, **options):
    """Every strategy's experiment (CONFIGS) run into `db`, quietly, with run_experiment's
    `options` (executor, workers, segment_generations)."""
    for name in CONFIGS:
        run_experiment(cfg(name, eval_workers), db, quiet=True, **options)


def make_reference(tmp_path_factory):
    db = tmp_path_factory.mktemp("ref") / "ref.db"
    run_configs(db, segment_generations=1000)
    with Store(db, readonly=True) as s:
        assert len(s.archive("s-me")) and len(s.front("s-nsga2"))
        m = s.metrics()
        assert set(m["name"]) >= {"sigma", "coverage", "qd_score", "hypervolume"}
    return db


def write_configs(folder: Path) -> list[Path]:
    """The configs as TOML files (JSON values are TOML values for these tables)."""
    paths = []
    for name in CONFIGS:
        p = folder / f"{name}.toml"
        lines = []
        for section, table in CONFIGS[name].items():
            lines.append(f"[{section}]")
            for k, v in table.items():
                if isinstance(v, dict):
                    inner = ", ".join(f"{kk} = {json.dumps(vv)}" for kk, vv in v.items())
                    lines.append(f"{k} = {{{inner}}}")
                else:
                    lines.append(f"{k} = {json.dumps(v)}")
        p.write_text("\n".join(lines) + "\n")
        paths.append(p)
    return paths


def start(paths, db):
    script = "; ".join(
        f"main(['run', {str(p)!r}, '--db', {str(db)!r}, '--quiet', '--segment', '2'])"
        for p in paths)
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src") + os.pathsep + str(ROOT))
    return subprocess.Popen([sys.executable, "-c", f"from evorobo.cli import main; {script}"],
                            cwd=ROOT, env=env, start_new_session=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)


def committed(db) -> int:
    try:
        with Store(db, readonly=True) as s:
            return s.con.execute("SELECT COUNT(*) FROM segments").fetchone()[0]
    except Exception:
        return 0


