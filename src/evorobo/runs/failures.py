"""What the batch runner does with a segment that failed: submit it again (its worker died),
end the command at once (Ctrl-C inside a kernel call, a lost Dask scheduler, a user's error),
or end it with one line naming the experiment, the task, the run and the generation, the
traceback appended to the errors log beside the database. The run stays resumable either way:
its last checkpoint is kept and its claim is released."""

from __future__ import annotations

import time
from pathlib import Path
from typing import TYPE_CHECKING

from evorobo.errors import UserError
from evorobo.evolve.evaluation import EvaluationError, TaskExit

if TYPE_CHECKING:
    from evorobo.runs.executors import Executor


def errors_log(db: Path) -> Path:
    """Where the runner writes the tracebacks of failed segments: beside the database."""
    db = Path(db)
    return db.with_name(f"{db.stem}-errors.log")


def settle(exc: Exception, executor: Executor, tries: int, max_retries: int, db: Path,
           config: dict, idx: int, checkpoint: dict | None) -> None:
    """A segment of run `idx` (from `checkpoint`, tried `tries` times before) failed with
    `exc` on `executor`: returns when it is to be submitted again, else raises what ends the
    command."""
    from evorobo import signals

    signal_exc = signals.interrupt_in(exc)  # Ctrl-C inside a kernel call
    if signal_exc is not None:
        raise signal_exc from None
    gone = executor.lost(exc)  # the executor itself lost (a Dask scheduler)
    if gone is not None:
        raise gone from None
    if executor.retryable(exc) and tries < max_retries:
        return
    if isinstance(exc, UserError) and not isinstance(exc, EvaluationError):
        raise exc
    raise segment_failed(exc, db, config, idx, checkpoint, executor.died(exc, tries)) from None


def segment_failed(exc: BaseException, db: Path, config: dict, idx: int,
                   checkpoint: dict | None, died: int = 0) -> UserError:
    """A segment that raised (a user's fitness, a task's code) or whose worker kept dying
    (`died` times): its traceback appended to the errors log, and one line that names the
    experiment, the task, the run and the generation (and the genome, when known). The run
    stays resumable: its last checkpoint is kept and its claim is released."""
    from evorobo.display import shown

    name, kind = config["experiment"]["name"], (config.get("task") or {}).get("kind", "?")
    meta = (checkpoint or {}).get("meta") or {}
    first = int(meta.get("generation", -1)) + 1 if isinstance(meta, dict) else 0
    what, tb = _what(exc, first, died)
    log = errors_log(db)
    head = (f"== {time.strftime('%Y-%m-%d %H:%M:%S')} experiment {name!r} (task {kind!r}), "
            f"run {idx}, {what}\n")
    try:
        with open(log, "a") as f:
            f.write(head + tb.rstrip("\n") + "\n\n")
        where = f"traceback in {log}"
    except OSError as err:
        where = f"no log written ({log}: {err.strerror})"
    return UserError(f"experiment {shown(name)!r} (task {shown(kind)!r}), run {idx}, {what}; "
                     f"{where}; the run is resumable (fix it and run the same command again, with "
                     f"--allow-changed-code if the fix changed the task's code)")


def _what(exc: BaseException, first: int, died: int) -> tuple[str, str]:
    """What went wrong, in words (from generation `first` on), and its traceback."""
    import traceback

    if isinstance(exc, EvaluationError):
        return str(exc), exc.traceback or "".join(traceback.format_exception(exc))
    if isinstance(exc, TaskExit):  # sys.exit or a bare BaseException outside the fitness
        return (f"generations from {first}: {exc}",
                exc.traceback or "".join(traceback.format_exception(exc)))
    tb = "".join(traceback.format_exception(exc))
    if died:
        return (f"generations from {first}: its worker process died {died} times (it ended "
                f"without a Python error: os._exit, a crash or out of memory)"), tb
    from evorobo.evolve.evaluation import one_line

    return f"generations from {first}: {one_line(exc)}", tb
