"""The `evorobo` command's entry point (`python -m evorobo` too).

Its first instruction makes Ctrl-C and SIGTERM end the command with "evorobo: interrupted"
(status 130) or "evorobo: terminated" (143), never a traceback, even while the command is still
importing its modules and parsing its arguments; `evorobo.cli.main` then takes the signals over
and cleans up on the way out (`evorobo.signals`). Only `os` and `signal` (loaded with the
interpreter) are imported before the handlers are in place.
"""

import os
import signal


def _early(signum, frame):  # nothing written yet: say so and go
    word = "terminated" if signum == signal.SIGTERM else "interrupted"
    os.write(2, f"evorobo: {word}\n".encode())
    os._exit(128 + signum)


def main() -> int:
    """The `evorobo` entry point: a signal during start-up ends quietly with its status; then the
    command line runs."""
    signal.signal(signal.SIGINT, _early)
    signal.signal(signal.SIGTERM, _early)
    from evorobo.cli import main as run

    try:
        return run()
    finally:
        from evorobo.signals import exiting

        exiting()
