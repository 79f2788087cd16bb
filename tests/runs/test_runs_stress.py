"""Many commands on one database at once lose nothing.

A long writer runs while other processes, several at a time, run short batches on other
experiments and read the database (`status`, `export`, `effort`, `report`), and while the long
writer is paused (SIGSTOP) another command commits. The long writer scores the ant through a
gate the test holds (`gated_ant`): each round lets it score a few more generations, so it is at
work during every round and cannot finish before the last one, however fast or slow the machine
(it used to race the readers and sometimes ended before they got going). Afterwards the file
passes SQLite's integrity check, every command that exited 0 left all its rows, and the long
writer's results equal an undisturbed run's. (Before the store stopped opening the database
file outside SQLite, this corrupted the file every time.)
"""

import os
import signal
import sqlite3
import subprocess
import sys
from pathlib import Path

import pytest

from evorobo.runs.batch import run_experiment
from evorobo.runs.store import Store
from evorobo.tasks.resolve import load_config
from tests.runs.helpers import RUN_COLS
from tests.waiting import wait_for

ROOT = Path(__file__).resolve().parents[2]
CONFIG = Path(__file__).with_name("ant.toml")
# The long writer's runs: `make bench` (the slow test) has 6 rounds of 40 generations of its
# 10 x 40, the default suite 3 rounds of its 5 x 40 (the same share of it within the rounds).
LONG = ["experiment.name=long", "evolution.generations=40",
        "evolution.population=200", "evolution.stop_at_success=false",
        "task.kind=tests.runs.gated_ant"]
GATE_STEP = 40  # generations the long writer may score per round
SHORT = ["experiment.runs=2", "evolution.generations=4", "evolution.population=60"]


def _cmd(*args):
    return [sys.executable, "-m", "evorobo", *map(str, args)]


def _popen(cmd, **env):
    env = dict(os.environ, PYTHONPATH=f"{ROOT / 'src'}{os.pathsep}{ROOT}", **env)
    return subprocess.Popen(cmd, cwd=ROOT, env=env, start_new_session=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)


def _run_cmd(db, sets, segment=2):
    cmd = _cmd("run", CONFIG, "--db", db, "--quiet", "--segment", segment)
    for s in sets:
        cmd += ["--set", s]
    return cmd


def _set_gate(gate: Path, value) -> None:
    tmp = gate.with_name(gate.name + ".tmp")
    tmp.write_text(str(value))
    os.replace(tmp, gate)  # the writer never reads half a number


def _long_results(db):
    with Store(db) as s:
        return (s.runs("long")[RUN_COLS].reset_index(drop=True),
                s.generations("long").reset_index(drop=True),
                s.elites("long").reset_index(drop=True))


def _write_lock_free(db) -> bool:
    con = sqlite3.connect(db, timeout=0.2)
    try:
        con.execute("BEGIN IMMEDIATE")
        con.rollback()
        return True
    except sqlite3.OperationalError:
        return False
    finally:
        con.close()


def _long_unfinished(db) -> bool:
    con = sqlite3.connect(db, timeout=5)
    try:
        return con.execute("SELECT COUNT(*) FROM runs r JOIN experiments e ON e.id = "
                           "r.experiment WHERE e.name = 'long' AND r.status != 'done'"
                           ).fetchone()[0] > 0
    finally:
        con.close()


def _pause_outside_a_transaction(proc, db) -> bool:
    """SIGSTOP `proc` at a moment it holds no write lock (a writer stopped inside a transaction
    blocks every other writer until it resumes: SQLite has one writer at a time) and still has
    runs to do (so its connections are open)."""
    def stopped_outside() -> bool:
        proc.send_signal(signal.SIGSTOP)
        assert _long_unfinished(db), "the long writer finished through a closed gate"
        if _write_lock_free(db):
            return True
        proc.send_signal(signal.SIGCONT)
        return False

    return wait_for(stopped_outside, "the long writer stopped outside a transaction", proc=proc)


@pytest.mark.timeout(900)  # a guard against hangs (the work takes a minute idle)
def test_concurrent_commands_lose_nothing(tmp_path):
    _concurrent_commands(tmp_path, rounds_total=3, long_runs=5)


@pytest.mark.slow  # `make bench`: twice the rounds (twice the readers and short writers)
@pytest.mark.timeout(900)  # a guard against hangs (the work takes a minute or two idle)
def test_concurrent_commands_lose_nothing_over_six_rounds(tmp_path):
    _concurrent_commands(tmp_path, rounds_total=6, long_runs=10)


def _concurrent_commands(tmp_path, rounds_total: int, long_runs: int):
    """`rounds_total` rounds of short writers and readers beside the long writer (of
    `long_runs` runs), which is paused in the first; a report is built in the second (and
    fifth)."""
    long_sets = [f"experiment.runs={long_runs}", *LONG]
    ref = tmp_path / "ref.db"
    run_experiment(load_config(CONFIG, long_sets), ref, quiet=True, segment_generations=1000)
    db = tmp_path / "shared.db"
    gate = tmp_path / "gate"
    _set_gate(gate, 0)
    long = _popen(_run_cmd(db, long_sets, segment=3), EVOROBO_TEST_GATE=str(gate))
    short_ok: list[str] = []
    k = 0
    procs = []
    paused = False
    try:
        wait_for(db.exists, "the long writer created the database", proc=long)
        for rounds in range(1, rounds_total + 1):
            _set_gate(gate, rounds * GATE_STEP)  # the long writer works on during the round
            batch = []
            for _ in range(2):
                k += 1
                name = f"short{k}"
                batch.append((name, _popen(_run_cmd(db, SHORT + [f"experiment.name={name}"]))))
            batch.append(("status", _popen(_cmd("status", "--db", db, "--json"))))
            batch.append(("export", _popen(_cmd("export", "--db", db, "--format", "json",
                                                "--out", tmp_path / f"e{rounds}.json"))))
            batch.append(("effort", _popen(_cmd("effort", "--db", db, "--json"))))
            if rounds in (2, 5):
                batch.append(("report", _popen(_cmd("report", "--db", db, "--out",
                                                    tmp_path / f"site{rounds}"))))
            procs += [p for _, p in batch]
            for name, p in batch:
                out, err = p.communicate(timeout=600)
                if name.startswith("short"):
                    assert p.returncode == 0, err.decode()
                    short_ok.append(name)
                else:  # readers may see "no experiments yet" but never a damaged database
                    assert b"damaged" not in err and b"malformed" not in err, err.decode()
            assert long.poll() is None, f"the long writer exited early: {long.returncode}"
            if rounds == 1:  # the paused writer
                paused = _pause_outside_a_transaction(long, db)
                try:
                    k += 1
                    name = f"short{k}"
                    p = _popen(_run_cmd(db, SHORT + [f"experiment.name={name}"]))
                    procs.append(p)
                    _, err = p.communicate(timeout=600)
                    assert p.returncode == 0, err.decode()
                    short_ok.append(name)
                    assert Path(f"{db}-wal").exists(), "the WAL was removed under a live writer"
                finally:
                    long.send_signal(signal.SIGCONT)
        _set_gate(gate, "open")
        _, err = long.communicate(timeout=600)
        assert long.returncode == 0, err.decode()
    finally:
        for p in [long, *procs]:
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGKILL)
    assert paused
    with Store(db) as s:
        assert s.con.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
        runs = s.runs()
        gens = s.generations()
    for name in short_ok:  # every command that said it finished left all its rows
        r = runs[runs["experiment"] == name]
        assert len(r) == 2 and (r["status"] == "done").all(), name
        assert len(gens[gens["experiment"] == name]) == 2 * 4, name  # generations 0..3
    for a, b in zip(_long_results(ref), _long_results(db)):
        assert a.equals(b), "the long writer's results differ from an undisturbed run's"
