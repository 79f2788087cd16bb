"""Many commands on one database at once lose nothing.

A long writer runs while other processes, several at a time, run short batches on other
experiments and read the database (`status`, `export`, `effort`, `report`), and while the long
writer is paused (SIGSTOP) another command commits. Afterwards the file passes SQLite's integrity
check, every command that exited 0 left all its rows, and the long writer's results equal an
undisturbed run's. (Before the store stopped opening the database file outside SQLite, this
corrupted the file every time.)
"""

import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from evorobo.runs.batch import run_experiment
from evorobo.runs.store import Store
from evorobo.tasks.resolve import load_config
from tests.runs.helpers import RUN_COLS

ROOT = Path(__file__).resolve().parents[2]
CONFIG = Path(__file__).with_name("ant.toml")
LONG = ["experiment.name=long", "experiment.runs=10", "evolution.generations=40",
        "evolution.population=200", "evolution.stop_at_success=false"]
SHORT = ["experiment.runs=2", "evolution.generations=4", "evolution.population=60"]


def _cmd(*args):
    return [sys.executable, "-m", "evorobo", *map(str, args)]


def _popen(cmd):
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    return subprocess.Popen(cmd, cwd=ROOT, env=env, start_new_session=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)


def _run_cmd(db, sets, segment=2):
    cmd = _cmd("run", CONFIG, "--db", db, "--quiet", "--segment", segment)
    for s in sets:
        cmd += ["--set", s]
    return cmd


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
    runs to do (so its connections are open). False when it finished first."""
    for _ in range(200):
        proc.send_signal(signal.SIGSTOP)
        if not _long_unfinished(db):
            proc.send_signal(signal.SIGCONT)
            return False
        if _write_lock_free(db):
            return True
        proc.send_signal(signal.SIGCONT)
        time.sleep(0.02)
    raise AssertionError("never found the writer outside a transaction")


@pytest.mark.timeout(240)
def test_concurrent_commands_lose_nothing(tmp_path):
    ref = tmp_path / "ref.db"
    run_experiment(load_config(CONFIG, LONG), ref, quiet=True, segment_generations=1000)
    db = tmp_path / "shared.db"
    long = _popen(_run_cmd(db, LONG, segment=3))
    t0 = time.time()
    while not db.exists() and time.time() - t0 < 30:
        time.sleep(0.02)
    short_ok: list[str] = []
    k = 0
    procs = []
    try:
        rounds = 0
        paused = False
        while long.poll() is None and rounds < 6:
            rounds += 1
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
                out, err = p.communicate(timeout=120)
                if name.startswith("short"):
                    assert p.returncode == 0, err.decode()
                    short_ok.append(name)
                else:  # readers may see "no experiments yet" but never a damaged database
                    assert b"damaged" not in err and b"malformed" not in err, err.decode()
            if not paused and long.poll() is None:  # the paused writer
                paused = _pause_outside_a_transaction(long, db)
                if not paused:
                    continue
                try:
                    k += 1
                    name = f"short{k}"
                    p = _popen(_run_cmd(db, SHORT + [f"experiment.name={name}"]))
                    procs.append(p)
                    _, err = p.communicate(timeout=120)
                    assert p.returncode == 0, err.decode()
                    short_ok.append(name)
                    assert Path(f"{db}-wal").exists(), "the WAL was removed under a live writer"
                finally:
                    long.send_signal(signal.SIGCONT)
        _, err = long.communicate(timeout=180)
        assert long.returncode == 0, err.decode()
    finally:
        for p in [long, *procs]:
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGKILL)
    assert rounds >= 3, "the long writer ended before the readers got going"
    assert paused, "the long writer ended before it could be paused"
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
