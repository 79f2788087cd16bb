"""Worker processes: they die with their runner, and a runner whose workers are killed at any
moment never hangs, redoes the lost segments and ends with an undisturbed batch's results."""

import os
import random
import signal
import time
from pathlib import Path

import pytest

from evorobo.runs.batch import run_experiment
from evorobo.tasks.resolve import load_config
from tests.runs.helpers import assert_same_results
from tests.runs.test_runs_kill import CONFIG, _progress, kill_group, start
from tests.waiting import GENEROUS, wait_for

# Long enough for a dozen kills; checkpoints of a population of 300 programs are large, so a
# kill often lands while one is in a pipe. `make bench` runs the dozen (the slow test below);
# the default suite 6 of them on half the runs (each kill costs a worker's start-up).
LONG = ["experiment.runs=8", "evolution.generations=80", "evolution.population=300",
        "evolution.stop_at_success=false"]
HALF = ["experiment.runs=4", *LONG[1:]]


def _children(pid: int) -> list[int]:
    out = []
    for d in Path("/proc").iterdir():
        if not d.name.isdigit():
            continue
        try:
            stat = (d / "stat").read_bytes()
        except OSError:
            continue
        fields = stat.rsplit(b")", 1)[1].split()
        if int(fields[1]) == pid and fields[0] != b"Z":
            out.append(int(d.name))
    return out


def _descendants(pid: int) -> list[int]:
    found, todo = [], [pid]
    while todo:
        kids = _children(todo.pop())
        found += kids
        todo += kids
    return found


def _cmdline(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode()
    except OSError:
        return ""


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_bytes().rsplit(b")", 1)[1].split()[0]
    except OSError:
        return False
    return state != b"Z"


def _workers(pid: int) -> list[int]:
    return [p for p in _children(pid) if "spawn_main" in _cmdline(p)]


pytestmark = pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc")


@pytest.mark.timeout(600)  # a guard against hangs
def test_workers_die_with_a_killed_runner(tmp_path):
    proc = start(tmp_path / "orphans.db", workers=2)
    try:
        wait_for(lambda: len(_workers(proc.pid)) >= 2
                 and (_progress(tmp_path / "orphans.db") or (0,))[0],
                 "the batch got going on two workers", proc=proc, every=0.05)
        family = _descendants(proc.pid)
        assert any("resource_tracker" in _cmdline(p) for p in family), family
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
        try:
            wait_for(lambda: not any(_alive(p) for p in family), "", every=0.1)
        except AssertionError:
            pass
        left = [(p, _cmdline(p)[:80]) for p in family if _alive(p)]
        assert not left, f"processes outlived their runner by {GENEROUS:g} s: {left}"
    finally:
        kill_group(proc)


def _survives_random_kills(tmp_path, sets, most: int):
    """Kill one or both pool workers at up to `most` random moments (at least 6 before the
    batch ends); the runner recovers every time and ends with an undisturbed batch's
    results."""
    reference = tmp_path / "ref.db"
    run_experiment(load_config(CONFIG, sets), reference, quiet=True, segment_generations=1000)
    db = tmp_path / "w.db"
    rnd = random.Random(5)
    proc = start(db, workers=2, sets=sets)
    kills = 0
    try:
        while proc.poll() is None and kills < most:
            before = (_progress(db) or (0, 0))[0]
            # wait for progress since the last kill: the runner must recover every time
            wait_for(lambda n=before: proc.poll() is not None or (_progress(db) or (0,))[0] > n,
                     f"progress after kill {kills}")
            time.sleep(rnd.uniform(0, 0.4))  # any moment: computing, sending, receiving
            victims = _workers(proc.pid)
            if not victims:
                continue
            for v in rnd.sample(victims, rnd.choice([1, len(victims)])):
                try:
                    os.kill(v, signal.SIGKILL)
                except ProcessLookupError:
                    pass
            kills += 1
        assert proc.wait(timeout=3 * GENEROUS) == 0, proc.stderr.read().decode()
    finally:
        kill_group(proc)
    assert kills >= 6, f"the batch ended after only {kills} kills"
    assert_same_results(reference, db)


@pytest.mark.timeout(1200)  # a guard against hangs
def test_runner_survives_workers_killed_at_random_moments(tmp_path):
    _survives_random_kills(tmp_path, HALF, most=6)


@pytest.mark.slow  # `make bench`: the dozen kills on the whole batch
@pytest.mark.timeout(1200)  # a guard against hangs
def test_runner_survives_a_dozen_workers_kills(tmp_path):
    _survives_random_kills(tmp_path, LONG, most=12)
