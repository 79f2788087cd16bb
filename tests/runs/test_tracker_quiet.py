"""The resource tracker started by evorobo prints nothing when a command's processes end without
releasing their semaphores (a failed or stopped command terminates its workers): the command's
one-line error stays the last line on stderr. It still unlinks them."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[2] / "src"
CODE = """
import multiprocessing as mp, os, sys
if sys.argv[1] == "evorobo":
    from evorobo import signals
    with signals.blocked_in_children():  # where evorobo's commands start the tracker
        pass
else:
    from multiprocessing import resource_tracker
    resource_tracker.ensure_running()
lock = mp.get_context("spawn").Lock()  # registered with the tracker
print(lock._semlock.name, flush=True)
os._exit(0)  # never released: the tracker finds it leaked
"""


@pytest.mark.parametrize("how", ["plain", "evorobo"])
def test_a_leaked_semaphore_is_unlinked_and_only_a_plain_tracker_says_so(how):
    env = {**os.environ, "PYTHONPATH": str(SRC)}
    r = subprocess.run([sys.executable, "-c", CODE, how], capture_output=True, text=True,
                       env=env, timeout=120)  # returns once the tracker has closed stderr
    name = r.stdout.strip()
    assert name
    assert not Path("/dev/shm", "sem." + name.lstrip("/")).exists()  # unlinked either way
    if how == "plain":  # the control: the warning this suppresses does appear without it
        assert "leaked semaphore" in r.stderr, r.stderr
    else:
        assert r.stderr == ""
