"""The batch runner's face: `run_experiment` runs an experiment's runs in segments and stores
them, resumably; `run_experiments` runs several (a study's).

Each run is cut into segments of ``segment_generations`` generations. A segment is computed by an
executor from the run's last checkpoint; the runner (the only writer) stores its records and the
new checkpoint in one transaction. Runs are claimed one at a time with a lease, so several
commands can share one database: a claim is renewed by a heartbeat thread and is free again when
its lease expires or its holder process on this host has died. The runner itself is
`evorobo.runs.runner.Runner`, one method a step; claims, progress and failures are a module each
(`claims`, `progress`, `failures`).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from pathlib import Path
from typing import TYPE_CHECKING, Any

from evorobo.options import status_console
from evorobo.runs.failures import errors_log, segment_failed  # noqa: F401  (their old home)
from evorobo.runs.runner import Runner, _with_eval_workers, eval_workers  # noqa: F401

if TYPE_CHECKING:
    from evorobo.evolve.callbacks import Callback

SEGMENT_GENERATIONS = 10  # generations per checkpoint: little lost work, few transactions
LEASE_SECONDS = 60.0  # a claim whose holder stops renewing it is free after this long
MAX_RETRIES = 10  # resubmissions of a segment whose worker died (crash, kill, OOM)
POLL_SECONDS = 0.5


def run_experiment(
    config: dict[str, Any],
    db: Path = Path("results/evorobo.db"),
    workers: int = 1,
    executor: str = "local",
    scheduler: str | None = None,
    quiet: bool = False,
    segment_generations: int = SEGMENT_GENERATIONS,
    lease_seconds: float = LEASE_SECONDS,
    segment: Callable[..., dict[str, Any]] | None = None,
    allow_changed_code: bool = False,
    callbacks: Iterable[Callback] | None = None,
) -> int:
    """Run (or resume) every run of the experiment described by the resolved ``config``.

    Returns the experiment id once all its runs are done (also those another command ran).
    ``segment`` replaces ``evorobo.tasks.resolve.run_segment`` (tests); it must be importable by
    the workers. The task's code is recorded with the experiment; resuming it with other code
    is refused unless ``allow_changed_code`` (`Store.ensure_experiment`).

    ``callbacks``: called after each generation with its record and the run
    (`evorobo.evolve.callbacks`): they may end a run (`evorobo.Stop`, stored as the reason
    "callback"); one that raises ends the call with one line and the run resumable. They are
    not part of the experiment. Their optional `close()` is called when this call returns or
    fails; a `segment` replacement must take ``stop_at=`` for a callback to stop a run.
    """
    return Runner(config, db, workers=workers, executor=executor, scheduler=scheduler,
                  quiet=quiet, segment_generations=segment_generations,
                  lease_seconds=lease_seconds, segment=segment,
                  allow_changed_code=allow_changed_code, callbacks=callbacks,
                  max_retries=MAX_RETRIES, poll_seconds=POLL_SECONDS).run()


def run_experiments(
    items: list[tuple[str, dict]],
    db: Path,
    workers: int = 1,
    quiet: bool = False,
    title: str | None = "experiment",
    max_segment: int | None = None,
) -> list[int]:
    """Run (or resume) several experiments, e.g. a study's: `items` are (label, raw config).

    Every config is resolved before anything runs, so a bad one changes nothing. Segments are
    `max_segment` generations at most (None: a whole run, one checkpoint at its end). Unless
    `quiet` or `title` is None, a line `TITLE k/n: LABEL` opens each experiment's progress.
    """
    from evorobo.display import markup
    from evorobo.tasks.resolve import resolve_config

    configs = [resolve_config(raw) for _, raw in items]
    con = status_console()
    ids = []
    for k, ((label, _), config) in enumerate(zip(items, configs), 1):
        if not quiet and title is not None:
            con.print(f"[bold]{markup(title)}[/bold] {k}/{len(items)}: {markup(label)}")
        gens = int(config["evolution"]["generations"])
        segment = gens if max_segment is None else max(1, min(max_segment, gens))
        ids.append(run_experiment(config, db, workers=workers, quiet=quiet,
                                  segment_generations=segment))
    return ids
