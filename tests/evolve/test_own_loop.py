"""The user's own loop: `variation = "and"` (DEAP's varAnd), evolution's stops (an evaluation
budget, stagnation, a wall-time limit) with their reason stored, resumed bit for bit."""

import json
import sys

import numpy as np
import pytest

import evorobo
from evorobo.errors import UserError
from evorobo.evolve import loop, run_contract
from evorobo.evolve.loop import EvolutionParams
from evorobo.evolve.problem import Evaluation, Problem
from evorobo.genomes.space import OP_COPY, OP_CROSS, OP_MUTATE
from evorobo.genomes.vector_space import VectorSpace
from evorobo.tasks.resolve import resolve_config, run_full, run_segment


def sphere(x):
    return float(np.sum((x - 0.3) ** 2))


def flat(x):
    return 1.0


task = evorobo.function_task(sphere, maximize=False, length=4, low=-1.0, high=1.0)


def raw(**evolution):
    return {"experiment": {"name": "own", "runs": 2, "seed": 5},
            "task": {"kind": task},
            "evolution": {"population": 20, "generations": 30, "tournament_size": 3,
                          "crossover": 0.6, "mutation": 0.3, **evolution}}


class Recording(VectorSpace):
    """A vector space that keeps the operators it was asked to apply."""

    def __init__(self):
        super().__init__(np.zeros(3), np.ones(3))
        self.calls = []

    def vary_ops(self, parents, ops, rng):
        self.calls.append(np.asarray(ops).copy())
        return super().vary_ops(parents, ops, rng)


def test_variation_and_crosses_then_mutates_with_independent_probabilities():
    space = Recording()
    prob = Problem(space, lambda pop, g, s: Evaluation(pop.x.sum(axis=1)), maximize=True,
                   deterministic=True)
    p = EvolutionParams(population=2000, generations=2, crossover=0.6, mutation=0.3,
                        variation="and")
    rng = np.random.default_rng(0)
    state, _ = loop.init(prob, p, rng)
    asked = loop.ask(prob, p, state)
    cross, mut = space.calls
    assert set(cross.tolist()) <= {OP_COPY, OP_CROSS} and set(mut.tolist()) <= {OP_COPY, OP_MUTATE}
    pairs = cross.reshape(-1, 2)
    assert (pairs[:, 0] == pairs[:, 1]).all()  # a pair crosses as one
    crossed, mutated = cross == OP_CROSS, mut == OP_MUTATE
    n = len(cross)
    for share, want in [(crossed.mean(), 0.6), (mutated.mean(), 0.3),
                        ((crossed & mutated).mean(), 0.18)]:  # independent: 0.6 * 0.3
        assert abs(share - want) < 4 * np.sqrt(want * (1 - want) / (n / 2))
    # the children no operator touched are the ones whose score is known (copies)
    assert len(asked) == int(np.count_nonzero(crossed | mutated))


def test_variation_and_both_one_changes_every_child():
    cfg = resolve_config(raw(variation="and", crossover=1.0, mutation=1.0, generations=3))
    out = run_full(cfg, 0)
    assert [g["evaluations"] for g in out["generations"]] == [20, 40, 60]


@pytest.mark.parametrize("evolution, message", [
    ({"variation": "and", "crossover": 1.2},
     r"^evolution\.crossover: must be <= 1\.0, found 1\.2$"),
    ({"variation": "and", "mutation": -0.1}, r"^evolution\.mutation: must be >= 0"),
    ({"variation": "and", "reproduction": 0.1}, r"^evolution\.reproduction: not with variation"),
    ({"variation": "both"}, r"^evolution\.variation: must be one of or, and"),
    ({"max_evaluations": 0}, r"^evolution\.max_evaluations: must be >= 1, found 0$"),
    ({"max_evaluations": -5}, r"^evolution\.max_evaluations: must be >= 1"),
    ({"stagnation": 0}, r"^evolution\.stagnation: must be >= 1"),
    ({"max_seconds": 0}, r"^evolution\.max_seconds: must be > 0"),
])
def test_bad_values_are_one_line(evolution, message):
    with pytest.raises(UserError, match=message):
        resolve_config(raw(**evolution))


def test_and_with_probabilities_over_one_is_allowed():
    cfg = resolve_config(raw(variation="and", crossover=0.9, mutation=0.9))
    assert cfg["evolution"]["variation"] == "and"


def test_defaults_record_no_new_key():
    cfg = resolve_config(raw())
    for key in ("variation", "max_evaluations", "stagnation", "max_seconds"):
        assert key not in cfg["evolution"]
    ckpt = run_full(cfg, 0)["checkpoint"]["meta"]
    assert "stops" not in ckpt


def test_max_evaluations_stops_after_the_generation_that_reaches_it():
    cfg = resolve_config(raw(max_evaluations=150, crossover=0.6, mutation=0.4))
    out = run_full(cfg, 0)
    evals = [g["evaluations"] for g in out["generations"]]
    assert evals[-1] >= 150 and evals[-2] < 150
    assert out["finished"] and out["checkpoint"]["meta"]["stops"] == {"reason": "max_evaluations"}
    assert out["final"]["evaluations"] == evals[-1]


def flat_raw(**evolution):
    r = raw(**evolution)
    r["task"] = {"kind": f"{__name__}:flat"}  # a plain function: a vector task (maximised)
    return r


def test_stagnation_counts_generations_without_a_better_best():
    cfg = resolve_config(flat_raw(stagnation=4))
    out = run_full(cfg, 0)
    assert len(out["generations"]) == 5  # generation 0 sets the best; 1..4 do not better it
    assert out["checkpoint"]["meta"]["stops"] == {"stale": 4, "reason": "stagnation"}
    cfg = resolve_config(raw(stagnation=3, generations=200))
    out = run_full(cfg, 1)
    bests = [g["best"] for g in out["generations"]]
    so_far = np.minimum.accumulate(bests)
    assert len(bests) < 200 and (so_far[-4:] == so_far[-4]).all() and so_far[-5] > so_far[-4]


@pytest.mark.parametrize("evolution", [{"max_evaluations": 230}, {"stagnation": 3,
                                                                 "generations": 300}])
def test_a_stopped_run_resumed_in_pieces_equals_one_piece(evolution):
    cfg = resolve_config(raw(**evolution))
    whole = run_full(cfg, 1)
    gens, ckpt = [], None
    while True:
        # each piece from a checkpoint that went through JSON, as the store keeps it
        out = run_segment(cfg, 1, ckpt, 2)
        gens += out["generations"]
        if out["finished"]:
            break
        ckpt = {"meta": json.loads(json.dumps(out["checkpoint"]["meta"])),
                "arrays": out["checkpoint"]["arrays"]}
    assert json.dumps(gens) == json.dumps(whole["generations"])
    assert out["checkpoint"]["meta"] == whole["checkpoint"]["meta"]
    assert out["final"] == whole["final"] and "reason" in whole["checkpoint"]["meta"]["stops"]


class Clock:
    """Stands for time.perf_counter: one second passes at each reading."""

    def __init__(self):
        self.t = 0.0

    def __call__(self):
        self.t += 1.0
        return self.t


def test_max_seconds_stops_by_wall_time_and_says_so(monkeypatch):
    monkeypatch.setattr(run_contract.time, "perf_counter", Clock())  # each generation: 1 s
    cfg = resolve_config(raw(max_seconds=3.5))
    out = run_full(cfg, 0)
    assert len(out["generations"]) == 4
    assert out["checkpoint"]["meta"]["stops"] == {"seconds": 4.0, "reason": "max_seconds"}


def test_a_strategy_stops_too():
    pytest.importorskip("cma")
    r = raw(max_evaluations=40, strategy="cmaes")
    r["evolution"] = {k: v for k, v in r["evolution"].items()
                      if k in ("generations", "max_evaluations", "strategy")}
    out = run_full(resolve_config(r), 0)
    assert out["final"]["evaluations"] >= 40
    assert out["checkpoint"]["meta"]["stops"]["reason"] == "max_evaluations"


def test_the_reason_is_stored_and_shown_by_status(tmp_path, capsys):
    from evorobo.cli import main
    from evorobo.runs.export import status_rows

    db = tmp_path / "s.db"
    evorobo.run_experiment(raw(max_evaluations=100), db, quiet=True, segment_generations=2)
    rows, _ = status_rows(db)
    assert rows[0]["stopped"] == {"max_evaluations": 2} and rows[0]["done"] == 2
    assert main(["status", "--db", str(db)]) == 0
    assert "own: runs stopped 2 by max_evaluations" in capsys.readouterr().out


def test_bad_stop_from_the_cli_exits_2_writing_nothing(tmp_path, capsys):
    from evorobo.cli import main

    toml = tmp_path / "own.toml"
    toml.write_text(f'[task]\nkind = "{__name__}:sphere"\n[evolution]\nmax_evaluations = 0\n')
    sys.path.insert(0, str(tmp_path))
    db = tmp_path / "x.db"
    assert main(["run", str(toml), "--db", str(db), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["evorobo: error: evolution.max_evaluations: must be >= 1, found 0"]
    assert not db.exists()


def test_stagnation_of_nsga2_is_by_hypervolume_and_of_map_elites_by_its_archive():
    """NSGA-II's single best fitness stalls at once (0 is reached by an early front), MAP-Elites'
    best elite long before its archive stops filling: each stops on its own progress."""
    pytest.importorskip("ribs")
    common = {"experiment": {"name": "s", "seed": 2},
              "evolution": {"population": 12, "generations": 400, "crossover": 0.3,
                            "mutation": 0.7, "stagnation": 5}}
    nsga = resolve_config({**common, "task": {"kind": "tests.evolve.strategies.tasks:two"},
                           "evolution": {**common["evolution"], "strategy": "nsga2"},
                           "strategy": {"objectives": ["fitness", "f2"], "senses": ["min", "min"],
                                        "reference": [1.1, 11.0]}})
    out = run_full(nsga, 0)
    hv = np.maximum.accumulate([g["metrics"]["hypervolume"] for g in out["generations"]])
    best = np.minimum.accumulate([g["best"] for g in out["generations"]])
    meta = out["checkpoint"]["meta"]["stops"]
    assert meta == {"best": hv[-1], "stale": 5, "reason": "stagnation"}
    assert (hv[-6:] == hv[-6]).all() and hv[-6] > hv[-7]  # 5 generations without a larger one
    assert len(hv) > 20 and (best[6:] == best[6]).all()  # the best fitness stalled long before
    # MAP-Elites, with qd_worst left out (scores below 0: a new cell lowers the QD score)
    me = resolve_config({**common, "task": {"kind": "tests.evolve.strategies.tasks:described"},
                         "evolution": {"population": 12, "generations": 400,
                                       "stagnation": 5, "strategy": "map-elites"},
                         "strategy": {"descriptors": ["d0", "d1"], "bins": [8, 8],
                                      "low": [0, 0], "high": [1, 1]}})
    out = run_full(me, 0)
    gens = out["generations"]
    new = [g["metrics"]["new_cells"] for g in gens]
    qd = [g["metrics"]["qd_score"] for g in gens]
    progress = [True] + [n > 0 or b > a for n, a, b in zip(new[1:], qd, qd[1:])]
    assert out["checkpoint"]["meta"]["stops"] == {"qd": qd[-1], "stale": 5,
                                                  "reason": "stagnation"}
    assert progress[-6:] == [True] + [False] * 5 and len(gens) > 20
    assert any(b < a for a, b in zip(qd, qd[1:]))  # the QD score alone would have misled
    bests = np.maximum.accumulate([g["best"] for g in gens])
    assert any((bests[i:i + 6] == bests[i]).all() for i in range(len(gens) - 6))  # as would best


def test_ask_tell_stops_as_the_loop_does_and_stores_the_reason(tmp_path):
    from evorobo.runs.export import status_rows

    cfg = resolve_config(raw(max_evaluations=230, stagnation=6, generations=300))
    db = tmp_path / "at.db"
    told = {}
    with evorobo.AskTell(cfg, db) as experiment:
        for run in experiment.runs():
            n = 0
            while not run.finished:
                batch = run.ask()
                run.tell([sphere(g) for g in batch.genomes])
                n += 1
            told[run.index] = n
    for i in (0, 1):
        whole = run_full(cfg, i)
        assert told[i] == len(whole["generations"])
    with evorobo.Store(db, readonly=True) as s:
        metas = [json.loads(m) for (m,) in s.con.execute(
            "SELECT meta FROM checkpoints ORDER BY run")]
    assert [m["stops"] for m in metas] == [run_full(cfg, i)["checkpoint"]["meta"]["stops"]
                                          for i in (0, 1)]
    rows, _ = status_rows(db)
    assert sum(rows[0]["stopped"].values()) == 2


class Ticks:
    """Stands for time.perf_counter in evorobo.runs.asktell: `step` seconds a reading."""

    def __init__(self, step):
        self.t, self.step = 0.0, step

    def __call__(self):
        self.t += self.step
        return self.t


def commits(tmp_path, monkeypatch, step, **kwargs):
    """The generations stored after each tell of run 0 (as a kill there would leave them)."""
    from evorobo.runs import asktell

    monkeypatch.setattr(asktell.time, "perf_counter", Ticks(step))
    db = tmp_path / f"c{step}-{sorted(kwargs.items())}.db"
    cfg = resolve_config(raw(generations=25))
    seen = []
    with evorobo.AskTell(cfg, db, **kwargs) as experiment:
        run = next(iter(experiment.runs()))
        with evorobo.Store(db, readonly=True) as s:
            while not run.finished:
                run.tell([sphere(g) for g in run.ask().genomes])
                seen.append(int(s.con.execute("SELECT COALESCE(SUM(generations_run), 0) FROM "
                                              "runs").fetchone()[0]))
    return seen


def test_ask_tell_commits_each_costly_generation(tmp_path, monkeypatch):
    # an evaluation of seconds (each tell 2 s after the last): every generation is stored
    assert commits(tmp_path, monkeypatch, 2.0) == list(range(1, 26))
    # cheap ones (a millisecond): every `segment` generations (10), then the run's end
    assert commits(tmp_path, monkeypatch, 0.001) == [0] * 9 + [10] * 10 + [20] * 5 + [25]
    # commit_seconds = 0: after every generation, whatever it costs
    assert commits(tmp_path, monkeypatch, 0.001, commit_seconds=0) == list(range(1, 26))
    with pytest.raises(UserError, match=r"^commit_seconds: must be >= 0, got -1$"):
        evorobo.AskTell(resolve_config(raw()), tmp_path / "no.db", commit_seconds=-1)
    assert not (tmp_path / "no.db").exists()


def test_a_function_or_task_object_as_task_kind_in_python(tmp_path):
    # the task object (module-level `task`) and the plain function itself
    cfg = resolve_config(raw())
    assert cfg["task"]["kind"] == f"{__name__}:task"
    fn = resolve_config(flat_raw() | {"task": {"kind": sphere}})
    assert fn["task"]["kind"] == f"{__name__}:sphere"
    # the stored config names it by its path: `evorobo run` of the same config resumes it
    db = tmp_path / "f.db"
    evorobo.run_experiment(raw(generations=3), db, quiet=True)
    evorobo.run_experiment(resolve_config(raw(generations=3)), db, quiet=True)  # the same
    with evorobo.Store(db, readonly=True) as s:
        assert len(s.experiments()) == 1 and (s.runs()["status"] == "done").all()
    # a function that no module names cannot be imported by a worker: one line
    with pytest.raises(UserError, match=r"^task\.kind: .* has no name at the top of a module"):
        resolve_config(flat_raw() | {"task": {"kind": lambda x: 0.0}})


def test_function_task_with_per_gene_bounds():
    t = evorobo.function_task(sphere, maximize=False, length=3, low=[-1.0, 0.0, 5.0],
                              high=[1.0, 2.0, 6.0])
    globals()["per_gene"] = t
    try:
        cfg = resolve_config({"experiment": {"name": "pg"}, "task": {"kind": t},
                              "evolution": {"population": 10, "generations": 2}})
        assert cfg["genome"]["low"] == [-1.0, 0.0, 5.0] and cfg["genome"]["high"] == [1, 2, 6]
        out = run_full(cfg, 0)
        g = np.asarray(out["final"]["best_genome"])
        assert (g >= [-1, 0, 5]).all() and (g <= [1, 2, 6]).all()
    finally:
        del globals()["per_gene"]


@pytest.mark.parametrize("toml, message", [
    ("[genome]\nlength = 3\nlow = [0.0, 0.0]\n",
     "genome.low: 2 values for genome.length = 3 genes (give one number, or one per gene)"),
    ("[genome]\nlength = 2\nlow = [0.0, 1.0]\nhigh = [1.0, 0.5]\n",
     "genome.high: must be > genome.low at gene 1 (1), found 0.5"),
    ("[evolution]\nvariation = \"and\"\ncrossover = 1.5\n",
     "evolution.crossover: must be <= 1.0, found 1.5"),
    ("[evolution]\nvariation = \"and\"\nmutation = -0.2\n",
     "evolution.mutation: must be >= 0.0, found -0.2"),
    ("[evolution]\nmax_evaluations = -3\n", "evolution.max_evaluations: must be >= 1, found -3"),
])
def test_bad_input_from_the_cli_is_one_line_exit_2_nothing_written(tmp_path, capsys, toml,
                                                                     message):
    from evorobo.cli import main

    cfg = tmp_path / "bad.toml"
    cfg.write_text(f'[task]\nkind = "{__name__}:sphere"\n{toml}')
    db = tmp_path / "x.db"
    assert main(["run", str(cfg), "--db", str(db), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"evorobo: error: {message}"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.toml"]


def test_the_report_says_why_runs_ended(tmp_path):
    db = tmp_path / "r.db"
    evorobo.run_experiment(raw(max_evaluations=100), db, quiet=True)
    evorobo.build_report(db, tmp_path / "rep", quiet=True)
    page = (tmp_path / "rep" / "exp-own.html").read_text()
    assert "Runs ended before their last generation: 2 by <code>evolution.max_evaluations" in page
    # and each run's row says which stop ended it
    assert "<th>stopped by</th>" in page or ">stopped by<" in page
    assert page.count("evolution.max_evaluations") >= 3  # the note and both runs' rows


def test_ask_tell_wall_time_counts_the_users_evaluation(tmp_path, monkeypatch):
    from evorobo.runs import asktell

    clock = Ticks(0.0)  # time stands still but in the user's evaluation: 1 s a generation
    monkeypatch.setattr(asktell.time, "perf_counter", clock)
    cfg = resolve_config(raw(max_seconds=4.5))
    with evorobo.AskTell(cfg, tmp_path / "t.db") as experiment:
        run = next(iter(experiment.runs()))
        told = 0
        while not run.finished:
            batch = run.ask()
            clock.t += 1.0
            run.tell([sphere(g) for g in batch.genomes])
            told += 1
        assert run.state.stops == {"seconds": 5.0, "reason": "max_seconds"} and told == 5
    with evorobo.Store(tmp_path / "t.db", readonly=True) as s:
        assert s.runs()["generations_run"].tolist()[0] == 5


def test_a_task_object_only_in_the_scripts_main_block_is_refused(tmp_path):
    (tmp_path / "script.py").write_text(
        "import evorobo\n\n\ndef f(x):\n    return float(x.sum())\n\n\n"
        "if __name__ == '__main__':\n"
        "    task = evorobo.function_task(f, maximize=False)\n"
        "    try:\n"
        "        evorobo.resolve_config({'experiment': {'name': 'm'}, 'task': {'kind': task}})\n"
        "    except evorobo.UserError as e:\n"
        "        print(e)\n"
        "    print(evorobo.resolve_config({'experiment': {'name': 'm'}, 'task': {'kind': f}})"
        "['task'])\n")
    import subprocess

    out = subprocess.run([sys.executable, "script.py"], cwd=tmp_path, capture_output=True,
                         text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.splitlines() == [
        "task.kind: 'task' is not defined at the top of script.py (worker processes import the "
        "script without running its `if __name__ == \"__main__\":` block): define it there",
        "{'kind': '__main__:f'}"]


def test_task_kind_of_another_type_is_one_line():
    with pytest.raises(UserError, match=r"^task\.kind: expected a task's name or path, a task "
                                        r"object or a fitness function, found int$"):
        resolve_config(raw() | {"task": {"kind": 3}})


@pytest.mark.parametrize("strategy, extra", [
    ("cmaes", {}),
    ("nsga2", {"objectives": ["fitness", "f2"], "senses": ["min", "min"]}),
    ("map-elites", {"descriptors": ["d0", "d1"], "bins": [4, 4], "low": [0, 0], "high": [1, 1]}),
])
def test_every_strategy_reads_the_stops_and_the_variation_ones_variation(strategy, extra):
    pytest.importorskip("cma")
    pytest.importorskip("ribs")
    task = {"cmaes": "sphere", "nsga2": "two", "map-elites": "described"}[strategy]
    base = {"experiment": {"name": "k"},
            "task": {"kind": f"tests.evolve.strategies.tasks:{task}"}, "strategy": extra}
    stops = {"max_evaluations": 50, "stagnation": 3, "max_seconds": 60.0}
    cfg = resolve_config({**base, "evolution": {"strategy": strategy, **stops}})
    assert {k: cfg["evolution"][k] for k in stops} == stops
    varied = {"strategy": strategy, "variation": "and", "crossover": 0.9, "mutation": 1.0}
    if strategy == "nsga2":
        assert resolve_config({**base, "evolution": varied})["evolution"]["variation"] == "and"
    else:  # CMA-ES and MAP-Elites' gaussian emitter do not vary genomes: refused
        with pytest.raises(UserError, match=r"evolution\.variation.*not read by"):
            resolve_config({**base, "evolution": varied})
    if strategy == "map-elites":
        me = {**base, "strategy": {**extra, "emitter": "genome"}, "evolution": varied}
        assert resolve_config(me)["evolution"]["variation"] == "and"
