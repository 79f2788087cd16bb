"""Ctrl-C to the whole process group of `run --workers 2` (as a terminal sends it: the runner,
its workers, the resource tracker), at random moments: every time the command ends (a hang
fails the test after a generous while) with "evorobo: interrupted" and status 130, no claim
left held, no process left, no traceback from a worker that was still starting. (Once in 350
such trials the runner used to hang for over a minute: tests/runs/lockprobe.py shows why.)"""

from __future__ import annotations

import os
import random
import signal
import time

import pytest

from tests.runs.test_signals import CONFIG, WORK, _family_gone, claims_held, finish, popen

TRIALS = 4  # the default suite; `make bench` runs 12 (the slow test below)


@pytest.mark.timeout(900)  # a guard against hangs
def test_ctrl_c_to_the_process_group_of_a_pool(tmp_path):
    _ctrl_c_trials(tmp_path, TRIALS)


@pytest.mark.slow  # `make bench`: more random moments
@pytest.mark.timeout(1800)  # a guard against hangs
def test_ctrl_c_to_the_process_group_of_a_pool_at_more_moments(tmp_path):
    _ctrl_c_trials(tmp_path, 12)


def _ctrl_c_trials(tmp_path, trials: int):
    """`trials` random moments, the first ones the same in every suite (seeded)."""
    import sys

    rnd = random.Random(350)
    for k in range(trials):
        db = tmp_path / f"g{k}.db"
        proc = popen([sys.executable, "-m", "evorobo", "run", CONFIG, "--db", db, "--quiet",
                      "--workers", "2", "--segment", "2", *WORK])
        delay = rnd.uniform(0.3, 3.5)  # start-up, workers starting, segments under way
        time.sleep(delay)  # a random moment, not a wait for something
        os.killpg(proc.pid, signal.SIGINT)
        _, err = finish(proc)
        assert proc.returncode == 130 and err.strip() == "evorobo: interrupted", (delay, err)
        assert claims_held(db) == 0
        assert _family_gone(proc.pid), "a worker outlived the interrupted command"
