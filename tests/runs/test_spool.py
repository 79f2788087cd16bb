"""Spool folders left by runners killed with SIGKILL are removed at the next start,
and only those: a live runner's folder, a recent folder of an older version and another user's
folder stay."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest

from evorobo.cli import main
from evorobo.runs import spool
from tests.runs.test_signals import CONFIG, ENV, ROOT, WORK

SMALL = ["--set", "experiment.runs=1", "--set", "evolution.generations=2",
         "--set", "evolution.population=20"]


@pytest.fixture
def tmpdir_env(tmp_path, monkeypatch):
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    monkeypatch.setenv("TMPDIR", str(tmp))
    monkeypatch.setattr(tempfile, "tempdir", str(tmp))
    return tmp


def _spools(tmp: Path) -> list[Path]:
    return sorted(p for p in tmp.iterdir() if p.name.startswith(spool.PREFIX))


@pytest.mark.timeout(90)
def test_a_killed_runners_spool_is_removed_at_the_next_start(tmpdir_env, tmp_path, capsys):
    db = tmp_path / "s.db"
    env = dict(ENV, TMPDIR=str(tmpdir_env))
    proc = subprocess.Popen([sys.executable, "-m", "evorobo", "run", str(CONFIG), "--db",
                             str(db), "--quiet", "--workers", "2", "--segment", "2", *WORK],
                            cwd=ROOT, env=env, start_new_session=True,
                            stderr=subprocess.DEVNULL)
    try:
        t0 = time.time()
        while not _spools(tmpdir_env) and time.time() - t0 < 60:
            time.sleep(0.05)
        (left,) = _spools(tmpdir_env)
        assert spool.owner(left.name).split(":")[1] == str(proc.pid)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    assert left.exists()  # what kill -9 leaves
    mine = Path(spool.make())  # this (live) process's own folder
    legacy_old = tmpdir_env / f"{spool.PREFIX}abc123"
    legacy_new = tmpdir_env / f"{spool.PREFIX}def456"
    others = tmpdir_env / f"{spool.PREFIX}otherhost-1-1-xyz"
    for p in (legacy_old, legacy_new, others):
        p.mkdir()
    os.utime(legacy_old, (time.time() - 2 * 86400,) * 2)
    foreign = tmpdir_env / f"{spool.PREFIX}{spool._host()}-999999-1-foreign"
    foreign.mkdir()
    if os.geteuid() == 0:
        os.chown(foreign, 12345, 12345)  # another user's: never touched
    assert main(["run", str(CONFIG), "--db", str(db), "--quiet", *SMALL,
                 "--set", "experiment.name=next"]) == 0
    left_now = _spools(tmpdir_env)
    assert left not in left_now and legacy_old not in left_now
    assert {mine, legacy_new, others} <= set(left_now)
    assert (foreign in left_now) == (os.geteuid() == 0)
    os.rmdir(mine)
