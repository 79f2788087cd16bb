"""What goes wrong around parallel generations, as one line: bad input (nothing written), a
fitness that raises or kills its worker (a log, the run resumable), a task that cannot be split,
the external task under `run`; and Numba compile time reported apart from compute time."""

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

from evorobo.errors import UserError
from evorobo.runs.batch import run_experiment
from evorobo.runs.store import Store
from evorobo.tasks.resolve import resolve_config


def evorobo(*args, cwd=None, env=None):
    exe = Path(sys.executable).with_name("evorobo")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "evorobo"]
    return subprocess.run([*cmd, *map(str, args)], capture_output=True, text=True, timeout=240,
                          cwd=cwd, env=env)


def run_task(tmp_path, module, source, config, *args):
    """`evorobo run` in tmp_path on the config `config` (TOML text), written to <module>.toml,
    whose task lives in <module>.py (`source`); returns the config's path and the process."""
    (tmp_path / f"{module}.py").write_text(source)
    toml = tmp_path / f"{module}.toml"
    toml.write_text(config)
    return toml, evorobo("run", toml, *args, cwd=tmp_path)


def test_bad_eval_workers_are_one_line_and_write_nothing(tmp_path):
    toml = tmp_path / "a.toml"
    toml.write_text('[task]\nkind = "ant"\n[evolution]\npopulation = 20\ngenerations = 2\n')
    db = tmp_path / "x.db"
    for extra, message in [
        (["--eval-workers", "0"], "--eval-workers: must be at least 1, got 0"),
        (["--set", "experiment.eval_workers=0"], "experiment.eval_workers: must be >= 1, "
                                                 "found 0"),
        (["--set", "evolution.replacement=comma", "--set", "evolution.offspring=10"],
         "evolution.offspring: replacement \"comma\" keeps the best evolution.population (20)"),
        (["--set", "evolution.selection=nosuchmod_xyz.f"],
         "evolution.selection: cannot import 'nosuchmod_xyz'"),
    ]:
        out = evorobo("run", toml, "--db", db, *extra)
        assert out.returncode == 2, (extra, out.stderr)
        assert out.stderr.startswith(f"evorobo: error: {message}"), out.stderr
        assert out.stderr.count("\n") == 1 and not db.exists()
    out = evorobo("study", "memory", "--quick", "--db", db, "--eval-workers", "0")
    assert out.returncode == 2 and out.stderr == ("evorobo: error: --eval-workers: must be at "
                                                  "least 1, got 0\n")
    assert not db.exists()


def test_a_task_that_cannot_be_split_is_refused_before_the_database(tmp_path):
    _, out = run_task(
        tmp_path, "noisy",
        "import evorobo\n\ndef f(x, rng):\n    return float(x[0] + rng.random())\n\n"
        "task = evorobo.function_task(f)\n",
        '[task]\nkind = "noisy"\n[evolution]\npopulation = 10\ngenerations = 2\n',
        "--db", tmp_path / "n.db", "--eval-workers", "2")
    assert out.returncode == 2 and re.fullmatch(
        r"evorobo: error: experiment\.eval_workers: task 'noisy' scores a generation in one "
        r"call .*; use 1\n", out.stderr)
    assert not (tmp_path / "n.db").exists()


BOOM = '''import os
import evorobo

def f(x):
    if x[0] > 0.85:
        raise ZeroDivisionError("gene 0 too large")
    return float(x.sum())

def g(x):
    if x[0] > 0.85:
        os._exit(3)
    return float(x.sum())

task = evorobo.function_task(f, maximize=False, length=3)
dies = evorobo.function_task(g, maximize=False, length=3)
'''


@pytest.mark.timeout(300)
@pytest.mark.parametrize("extra", [[], ["--eval-workers", "2"]], ids=["in-process", "helpers"])
def test_a_fitness_that_raises_is_one_line_with_a_log(tmp_path, extra):
    db = tmp_path / "b.db"
    toml, out = run_task(tmp_path, "boom", BOOM,
                         '[experiment]\nname = "boom"\nruns = 2\n[task]\nkind = "boom"\n'
                         '[evolution]\npopulation = 30\ngenerations = 5\nmutation = 0.1\n',
                         "--db", db, "--quiet", *extra)
    assert out.returncode == 2, out.stderr
    m = re.fullmatch(r"evorobo: error: experiment 'boom' \(task 'boom'\), run (\d), generation "
                     r"(\d+), genome \[(0\.\d+), [^\]]+\]: the fitness raised ZeroDivisionError: "
                     r"gene 0 too large; traceback in (\S+); the run is resumable \(fix it and "
                     r"run the same command again, with --allow-changed-code if the fix "
                     r"changed the task's code\)\n", out.stderr)
    assert m, out.stderr
    assert float(m.group(3)) > 0.85
    log = Path(tmp_path / m.group(4)) if not Path(m.group(4)).is_absolute() else Path(m.group(4))
    assert log == tmp_path / "b-errors.log" or log.resolve() == (tmp_path / "b-errors.log")
    text = (tmp_path / "b-errors.log").read_text()
    assert "raise ZeroDivisionError" in text and "boom.py" in text
    with Store(db) as s:  # resumable: nothing claimed, nothing half-written
        assert s.con.execute("SELECT COUNT(*) FROM runs WHERE claimed_by IS NOT NULL"
                             ).fetchone()[0] == 0
    # fixed (here: the fitness no longer raises): the same command is refused (other code, the
    # runs would mix two fitness functions) and resumes and finishes once the change is allowed
    (tmp_path / "boom.py").write_text(BOOM.replace('raise ZeroDivisionError("gene 0 too large")',
                                                   "return 99.0"))
    out = evorobo("run", toml, "--db", db, "--quiet", *extra, cwd=tmp_path)
    assert out.returncode == 2 and "was run with other code" in out.stderr, out.stderr
    out = evorobo("run", toml, "--db", db, "--quiet", "--allow-changed-code", *extra,
                  cwd=tmp_path)
    assert out.returncode == 0, out.stderr


DIED = (r"generation 0: an evaluation worker died while scoring its chunk \(it ended without a "
        r"Python error: os\._exit, a crash or out of memory\)")


@pytest.mark.timeout(300)
@pytest.mark.parametrize("extra", [["--eval-workers", "2"],
                                   ["--workers", "2", "--eval-workers", "2"]],
                         ids=["helpers", "both"])
def test_a_worker_that_exits_is_one_line(tmp_path, extra):
    _, out = run_task(tmp_path, "boom", BOOM,
                      '[experiment]\nname = "boom"\nruns = 1\n[task]\nkind = "boom:dies"\n'
                      '[evolution]\npopulation = 30\ngenerations = 5\nmutation = 0.1\n',
                      "--db", tmp_path / "b.db", "--quiet", *extra)
    assert out.returncode == 2, out.stderr
    assert re.fullmatch(r"evorobo: error: experiment 'boom' \(task 'boom:dies'\), run 0, "
                        + DIED + r"; traceback in \S+b-errors\.log; the run is resumable .*\n",
                        out.stderr), out.stderr


@pytest.mark.timeout(300)
def test_a_run_worker_that_keeps_dying_is_one_line(tmp_path, monkeypatch):
    from evorobo.runs import batch

    monkeypatch.setattr(batch, "MAX_RETRIES", 2)  # 10 in use; a death that repeats, 3 tries
    (tmp_path / "boom2.py").write_text(BOOM)
    monkeypatch.syspath_prepend(str(tmp_path))
    config = resolve_config({"experiment": {"name": "boom", "runs": 1},
                             "task": {"kind": "boom2:dies"},
                             "evolution": {"population": 30, "generations": 5,
                                           "mutation": 0.1}})
    with pytest.raises(UserError, match=r"^experiment 'boom' \(task 'boom2:dies'\), run 0, "
                                        r"generations from 0: its worker process died 3 times "
                                        r"\(it ended without a Python error: os\._exit, a crash "
                                        r"or out of memory\); traceback in \S+b-errors\.log; "
                                        r"the run is resumable"):
        run_experiment(config, tmp_path / "b.db", workers=2, quiet=True)
    assert "BrokenProcessPool" in (tmp_path / "b-errors.log").read_text()


JIT = '''import numpy as np
from numba import njit
import evorobo

@njit  # not cached: compiled in each process that scores, on its first call
def kernel(x):
    s = 0.0
    for i in range(x.shape[0]):
        for j in range(i + 1):
            s += np.sin(x[i] * x[j]) ** 2 + np.cos(x[j]) * 1e-3
    return s

def f(x):
    return float(kernel(x))

task = evorobo.function_task(f, maximize=False, length=4)
'''


@pytest.mark.parametrize("extra", [[], ["--eval-workers", "2"]], ids=["in-process", "helpers"])
def test_compile_time_is_reported_apart(tmp_path, extra):
    """A segment's seconds leave out the time under Numba's compiler lock; `run --json` and
    `status --json` report it as numba_seconds, and the summary line says it."""
    _, out = run_task(tmp_path, "jit", JIT,
                      '[experiment]\nname = "j"\nruns = 2\n[task]\nkind = "jit"\n'
                      '[evolution]\npopulation = 20\ngenerations = 3\n',
                      "--db", tmp_path / "j.db", "--json", *extra)
    assert out.returncode == 0, out.stderr
    summary = json.loads(out.stdout)
    assert summary["numba_seconds"] > 0.05  # compiling the kernel, once per process
    assert summary["seconds"] < summary["numba_seconds"]  # 3 generations of 20: far less
    assert re.search(r"Numba compilation \d+\.\d s, not counted", out.stderr), out.stderr
    status = evorobo("status", "--db", tmp_path / "j.db", "--json", cwd=tmp_path)
    assert json.loads(status.stdout)["experiments"][0]["numba_seconds"] == pytest.approx(
        summary["numba_seconds"], abs=0.01)


def test_timing_clock_counts_compilation():
    from numba import njit

    from evorobo.evolve.timing import timed

    @njit
    def f(x):  # not cached: compiled here
        return x + 1

    out, wall, cpu, nw, nc = timed(f, 2)
    assert out == 3 and nw > 0.01 and wall < nw


def test_study_option_is_a_default_not_a_new_experiment():
    from evorobo.options import study_overrides

    specs = [{"config": {"experiment": {"name": "s"}}, "name": "s"}]
    out = study_overrides(specs, ["experiment.eval_workers=2"])
    assert out[0]["name"] == "s" and out[0]["config"]["experiment"]["eval_workers"] == 2
    from evorobo.runs.batch import _with_eval_workers, eval_workers

    c = {"experiment": {"name": "s"}}
    with eval_workers(3):
        assert _with_eval_workers(c)["experiment"]["eval_workers"] == 3
        assert _with_eval_workers({"experiment": {"eval_workers": 1}}) == {
            "experiment": {"eval_workers": 1}}
    assert _with_eval_workers(c) is c


def test_external_task_is_refused_by_run(tmp_path):
    toml = tmp_path / "e.toml"
    toml.write_text('[task]\nkind = "external"\n[genome]\nkind = "vector"\n')
    out = evorobo("run", toml, "--db", tmp_path / "e.db")
    assert out.returncode == 2 and out.stderr == (
        "evorobo: error: task.kind: 'external' is scored outside evorobo: drive it with "
        "evorobo.AskTell (ask for genomes, tell their scores)\n")
    assert not (tmp_path / "e.db").exists()
    with pytest.raises(UserError):
        run_experiment(resolve_config({"task": {"kind": "external"}}), tmp_path / "e.db",
                       quiet=True)


def test_non_finite_scores_are_counted_in_status_and_report(tmp_path, monkeypatch, capsys):
    from evorobo.cli import main

    (tmp_path / "halfnan.py").write_text(
        "import evorobo\n\ndef f(x):\n    return float('nan') if x[0] > 0.8 else float(x[0])\n\n"
        "task = evorobo.function_task(f, maximize=False, length=2)\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    db = tmp_path / "h.db"
    config = resolve_config({"experiment": {"name": "half", "runs": 2},
                             "task": {"kind": "halfnan"},
                             "evolution": {"population": 20, "generations": 4}})
    run_experiment(config, db, quiet=True)
    assert main(["status", "--db", str(db), "--json"]) == 0
    n = json.loads(capsys.readouterr().out)["experiments"][0]["non_finite"]
    assert n > 0
    assert main(["status", "--db", str(db)]) == 0
    assert f"half: {n:,} NaN or infinite scores" in capsys.readouterr().out
    assert main(["report", "--db", str(db), "--out", str(tmp_path / "site"), "--quiet"]) == 0
    assert f"{n:,} NaN or infinite scores" in (tmp_path / "site" / "exp-half.html").read_text()
