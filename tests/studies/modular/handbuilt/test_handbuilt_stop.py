"""`evorobo study modular --hand-built` stopped: Ctrl-C or SIGTERM with `--workers 2` ends the
command at once, its queued jobs cancelled and its running ones stopped; killed with SIGKILL,
its workers die with it instead of writing results for a command that is gone. `--quiet` prints
nothing but the result, from the workers too, and `--eval-workers`, which it cannot use, is
refused. (Probes 3 and 17: it went on starting queued jobs for minutes after the
signal, its workers wrote results 20 s after a SIGKILL, and `--quiet` printed the CMA-ES
progress while `--eval-workers 100000` was accepted and ignored.)"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from evorobo.cli import main
from tests.runs.test_signals import ENV, _family_gone, finish
from tests.waiting import wait_for

pytest.importorskip("cma")

# Jobs that never end on their own within any timeout of these tests (a million evaluations
# each). Short episodes (as in QUIET below), so a worker reaches its first progress line (50
# CMA-ES generations) in a few seconds: the signal then lands on jobs that are computing, with
# queued jobs behind them, as before with the former 1.2 s episodes.
LONG = ["study", "modular", "--hand-built", "--bodies", "plane-leg1", "--budget", "1000000",
        "--runs", "4", "--workers", "2", "--set", "task.duration=0.3", "--set",
        "task.settle=0.1", "--no-media"]


def _start(tmp_path: Path):
    err = open(tmp_path / "err.txt", "w+")
    proc = subprocess.Popen([sys.executable, "-m", "evorobo", *LONG, "--out", str(tmp_path / "o")],
                            cwd=tmp_path, env=ENV, stdout=subprocess.PIPE, stderr=err, text=True,
                            start_new_session=True)
    # a worker has been computing for a while: it printed its progress
    wait_for(lambda: "evaluations, best" in (tmp_path / "err.txt").read_text(),
             "a worker's CMA-ES progress", proc=proc)
    return proc, err


@pytest.mark.timeout(900)  # a guard against hangs
@pytest.mark.parametrize("how", ["sigint-group", "sigterm"])
def test_a_signal_stops_the_hand_built_jobs_at_once(tmp_path, how):
    proc, err = _start(tmp_path)
    if how == "sigint-group":  # Ctrl-C as a terminal sends it: to every process of the group
        os.killpg(proc.pid, signal.SIGINT)
    else:
        os.kill(proc.pid, signal.SIGTERM)
    finish(proc)
    err.close()
    text = (tmp_path / "err.txt").read_text()
    code, line = ((130, "evorobo: interrupted") if how == "sigint-group" else
                  (143, "evorobo: terminated"))
    assert proc.returncode == code, text
    assert text.splitlines()[-1] == line and "Traceback" not in text, text
    assert _family_gone(proc.pid), "a worker outlived the stopped command"
    assert list((tmp_path / "o" / "runs").iterdir()) == []  # no job finished, none went on


@pytest.mark.timeout(900)  # a guard against hangs
def test_workers_die_with_a_killed_hand_built_command(tmp_path):
    proc, err = _start(tmp_path)
    os.kill(proc.pid, signal.SIGKILL)
    proc.communicate()
    err.close()
    assert _family_gone(proc.pid), "a worker outlived its killed command"
    assert list((tmp_path / "o" / "runs").iterdir()) == []


# 50 CMA-ES generations at least: the point where a job prints its progress
QUIET = ["study", "modular", "--hand-built", "--bodies", "plane-leg1", "--budget", "700",
         "--runs", "1", "--set", "task.duration=0.3", "--set", "task.settle=0.1", "--no-media"]


@pytest.mark.timeout(900)  # a guard against hangs
def test_quiet_hand_built_prints_no_progress(tmp_path, capfd):
    assert main(QUIET + ["--out", str(tmp_path / "loud")]) == 0
    assert "evaluations, best" in capfd.readouterr().err  # what --quiet must silence
    assert main(QUIET + ["--out", str(tmp_path / "quiet"), "--quiet"]) == 0
    assert capfd.readouterr().err == ""


@pytest.mark.parametrize("which", ["--hand-built", "--step-study", "--rescore"])
def test_eval_workers_is_refused_where_it_is_not_used(tmp_path, capsys, which):
    out = tmp_path / "out"
    assert main(["study", "modular", which, "--eval-workers", "100000", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"evorobo: error: --eval-workers: not used by {which}")
    assert err.count("\n") == 1 and not out.exists()
