"""The batch runner: runs an experiment's runs in segments and stores them, resumably.

Each run is cut into segments of ``segment_generations`` generations. A segment is computed by an
executor (`evorobo.runs.executors.Executor`) from the run's last checkpoint; the runner (the only
writer) stores its records and the new checkpoint in one transaction (`Store.commit_segment`).
Runs are claimed one at a time with a lease (`evorobo.runs.claims`), so several commands can
share one database. A failed segment is retried or ends the command with one line
(`evorobo.runs.failures`); the progress bars and the summary line are `evorobo.runs.progress`'s.

`Runner` is one `evorobo.runs.batch.run_experiment` call, its steps one method each:
`preflight` (the config resolved and checked before the database is opened), `open` (the
executor and the store), `register` (the experiment and its checkpoints checked, then created
or resumed), `start` (heartbeat, progress, callbacks), `loop` (`fill_slots`, `collect`) and
`finish` (everything released, whatever happened).
"""

from __future__ import annotations

import contextlib
import contextvars
import functools
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

from evorobo.errors import UserError
from evorobo.evolve import callbacks as cbs
from evorobo.runs import failures
from evorobo.runs.claims import Claims
from evorobo.runs.executors import make_executor
from evorobo.runs.progress import Progress, planned_generations, print_summary
from evorobo.runs.store import Store

if TYPE_CHECKING:
    from collections.abc import Callable, Iterable, Iterator

    from evorobo.evolve.callbacks import Callback

# `--eval-workers` of a command that runs a study: the default for every experiment it runs
# whose config does not say (`experiment.eval_workers`).
_EVAL_WORKERS: contextvars.ContextVar[int | None] = contextvars.ContextVar("eval_workers",
                                                                           default=None)


@contextlib.contextmanager
def eval_workers(n: int | None) -> Iterator[None]:
    """Within the block, experiments whose config does not set `experiment.eval_workers` score
    their generations on `n` processes (None: leave them as they are)."""
    token = _EVAL_WORKERS.set(n)
    try:
        yield
    finally:
        _EVAL_WORKERS.reset(token)


def _with_eval_workers(config: dict) -> dict:
    n = _EVAL_WORKERS.get()
    if n is None or "eval_workers" in config.get("experiment", {}):
        return config
    return {**config, "experiment": {**config["experiment"], "eval_workers": int(n)}}


def _default_segment():
    from evorobo.runs.evalpool import segment

    return segment  # run_segment, each generation scored on experiment.eval_workers processes


def direction(config: dict) -> bool | None:
    """Whether fitness is maximised (stored with the experiment, shown by the progress and told
    to callbacks); None when unknown."""
    m = (config.get("evolution") or {}).get("maximize")
    if m is not None:
        return bool(m)
    try:
        from evorobo.tasks.resolve import build_problem

        return bool(build_problem(config).maximize)
    except Exception:  # a stand-in config in tests: show the last best instead
        return None


class Runner:
    """One call of `evorobo.runs.batch.run_experiment` (which documents the arguments);
    `max_retries`: resubmissions of a segment whose worker died; `poll_seconds`: how long to
    wait for a segment, or for runs that other commands hold, before looking again."""

    def __init__(self, config: dict, db: Path, *, workers: int, executor: str,
                 scheduler: str | None, quiet: bool, segment_generations: int,
                 lease_seconds: float, segment: Callable[..., dict[str, Any]] | None,
                 allow_changed_code: bool, callbacks: Iterable[Callback] | None,
                 max_retries: int, poll_seconds: float) -> None:
        self.callbacks = cbs.check(callbacks)
        if segment_generations < 1:
            raise UserError(f"--segment: must be at least 1, got {segment_generations}")
        self.config, self.db, self.workers, self.kind = config, db, workers, executor
        self.scheduler, self.quiet, self.segment = scheduler, quiet, segment
        self.segment_generations, self.lease_seconds = segment_generations, lease_seconds
        self.allow_changed_code = allow_changed_code
        self.max_retries, self.poll_seconds = max_retries, poll_seconds
        self.problem = self.exp_id = self.progress = self.hooks = None  # hooks: RunnerCallbacks
        self.maximize: bool | None = None  # the fitness direction stored with the experiment
        self.fn = self.n_runs = self.ex = self.store = self.claims = None  # set by the steps
        self.inflight: dict = {}  # future -> (run index, checkpoint, tries, stop_at)
        self.numba = 0.0  # seconds the workers spent compiling (or loading) Numba kernels
        self.aborted = False
        self.closing: UserError | None = None  # an error of a callback's close()
        self.checked: dict = {}

    def run(self) -> int:
        """Run (or resume) every run of the experiment: its id once all are done."""
        self.preflight()
        self.open()
        try:
            self.register()
            self.start()
            self.loop()
        except BaseException:
            self.aborted = True  # Ctrl-C, SIGTERM or an error: stop the workers, keep nothing
            raise  # half done
        finally:
            self.finish()
        if self.closing is not None:
            raise self.closing
        if not self.quiet:
            print_summary(self.db, self.exp_id, self.numba)
        return self.exp_id

    # -- before the database ------------------------------------------------------------------

    def preflight(self) -> None:
        """The config resolved; one the task cannot build, or whose populations would not fit
        in memory, refused before the database is opened."""
        config = self.config
        kind = (config.get("task") or {}).get("kind")
        if kind is not None and not isinstance(kind, str):  # a task object or function
            from evorobo.tasks.resolve import resolve_config

            config = resolve_config(config)
        self.config = config = _with_eval_workers(config)
        self.db = Path(self.db)
        if self.segment is None:
            self.problem = self._check_task()
        self.fn = self.segment or _default_segment()
        self.n_runs = int(config["experiment"]["runs"])
        if self.problem is not None:  # before any population is allocated (reads the config)
            from evorobo.runs.memory_check import check_config

            local = self.kind == "local" or self.scheduler is None  # a cluster's memory: its own
            check_config(config, self.problem, min(self.workers, self.n_runs) if local else 1)

    def _check_task(self):
        """The task's Problem (`check_run`), this process's evaluation helpers started
        meanwhile when it scores generations on them (`--workers 1 --eval-workers N`)."""
        from evorobo.runs import evalpool
        from evorobo.tasks.resolve import check_run

        n = int(self.config["experiment"].get("eval_workers", 1))
        if n > 1 and self.kind == "local" and self.workers == 1:
            evalpool.prestart(self.config, n)
        try:
            return check_run(self.config)
        except BaseException:
            evalpool.close_pools(abort=True)
            raise

    def open(self) -> None:
        """The executor (it checks its arguments first), then the store: a file that `status`
        would call damaged gets no runs added."""
        eval_workers = int(self.config["experiment"].get("eval_workers", 1))
        self.ex = make_executor(self.kind, self.workers, self.scheduler, self.quiet,
                                eval_workers=eval_workers)
        try:
            existed = self.db.exists()
            store = Store(self.db, create=True)
            if existed:
                try:
                    store.check_integrity()
                except BaseException:
                    store.close()
                    raise
        except BaseException:
            self.ex.close()
            raise
        self.store = store
        self.claims = Claims(store, self.db, self.lease_seconds)

    # -- the experiment -----------------------------------------------------------------------

    def register(self) -> None:
        """The experiment created or resumed (`Store.ensure_experiment`), with this command's
        provenance, once every stored checkpoint it would resume has been checked."""
        from evorobo.runs import provenance

        config = self.config
        prov = provenance.collect()
        prov["scored_by"] = "task"  # the task's evaluator (AskTell: "own"); never mixed
        if self.problem is not None:  # the user's own task code, hashed (built-in: by version)
            prov["code"] = provenance.task_code(config)
        self.maximize = direction(config) if self.problem is not None else None
        # How many processes score a generation is not part of the experiment (its results do
        # not depend on it): the stored config is the same for any --eval-workers.
        stored = {**config, "experiment": {k: v for k, v in config["experiment"].items()
                                           if k != "eval_workers"}}
        self.checked = self.check_checkpoints(stored)  # before anything is written
        self.exp_id = self.store.ensure_experiment(stored, provenance=prov,
                                                   maximize=self.maximize,
                                                   allow_changed_code=self.allow_changed_code)
        before = self.store.created_with(self.exp_id)
        if not self.quiet and not provenance.same_software(before, prov):
            from evorobo.display import shown

            print(f"evorobo: note: experiment {shown(config['experiment']['name'])!r} was created "
                  f"with {provenance.describe(before)}; resuming it with "
                  f"{provenance.describe(prov)}", file=sys.stderr)

    def check_checkpoints(self, stored: dict) -> dict:
        """The stored checkpoint of each unfinished run of the experiment, checked as
        `resumable` checks it, before the command writes anything (a resume that would fail
        changes nothing in the file). {run index: the generation checked}."""
        if self.problem is None:
            return {}
        from evorobo.runs.encoding import config_hash

        exp = self.config["experiment"]
        row = self.store.experiment_hash(str(exp["name"]))
        if row is None or row[1] != config_hash(stored):
            return {}  # a new experiment, or one ensure_experiment refuses
        checked = {}
        for idx in self.store.resumable_runs(row[0], int(exp["runs"])):
            ckpt = self.resumable(row[0], idx)
            checked[idx] = (ckpt or {}).get("meta", {}).get("generation")
        return checked

    def resumable(self, exp_id: int, idx: int, checked: dict | None = None) -> dict | None:
        """A claimed run's checkpoint, checked before any worker gets it by the config's
        strategy (`registry.check_checkpoint`): one that cannot be resumed (damaged past
        SQLite's checks, or another strategy's or version's) is a one-line error naming the
        experiment, the run and the table, not a traceback from a worker. `checked`: runs
        `check_checkpoints` read, not read again while their checkpoint is the one it read."""
        ckpt = self.store.load_checkpoint(exp_id, idx)  # names the table when it does not decode
        if ckpt is None or self.problem is None:
            return ckpt
        meta = ckpt.get("meta")
        if checked and idx in checked and isinstance(meta, dict) and \
                meta.get("generation") == checked[idx]:
            return ckpt
        from evorobo.evolve.strategies.registry import check_checkpoint

        try:
            check_checkpoint(self.config, self.problem, ckpt)  # with the run's own strategy
        except (KeyError, TypeError, ValueError, AttributeError, IndexError, UserError) as exc:
            why = str(exc) if isinstance(exc, UserError) else f"{type(exc).__name__}: {exc}"
            raise UserError(f"{self.store.where(exp_id, idx, 'checkpoints')}: the checkpoint "
                            f"cannot be resumed ({why[:200]}); the other runs are "
                            "intact") from None
        return ckpt

    def start(self) -> None:
        """The heartbeat started, the progress bars at what is done already, the callbacks'
        side set up."""
        self.claims.start(self.exp_id)
        config = self.config
        self.progress = Progress(self.quiet, str(config["experiment"]["name"]), self.n_runs,
                                 planned_generations(config),
                                 None if self.quiet else self._known_direction())
        done, gens_done, successes = self.store.progress_counts(self.exp_id, self.n_runs)
        lo, hi = self.store.best_range(self.exp_id, self.n_runs)
        planned = planned_generations(config) or 0
        self.progress.initial(done, max(gens_done, done * planned), successes, lo, hi)
        if self.callbacks:
            from evorobo.runs.callback_runs import RunnerCallbacks

            self.hooks = RunnerCallbacks(self.callbacks, config, self._known_direction(),
                                         failures.errors_log(self.db))

    def _known_direction(self) -> bool | None:
        """The fitness direction as stored, or (a stand-in `segment`) as far as it is known."""
        return self.maximize if self.problem is not None else direction(self.config)

    # -- the runs -----------------------------------------------------------------------------

    def loop(self) -> None:
        """Until every run is done (also those other commands run): segments submitted while
        the executor has slots free, collected as they finish."""
        while True:
            self.fill_slots()
            if not self.inflight:
                if self.all_done():
                    return
                time.sleep(self.poll_seconds)  # other commands hold the rest: wait, take over
                continue
            self.collect()

    def fill_slots(self) -> None:
        """Claim runs and submit their next segment while the executor has slots free."""
        while len(self.inflight) < self.ex.slots:
            idx = self.claims.take(self.exp_id, self.n_runs)
            if idx is None:
                return
            ckpt = self.resumable(self.exp_id, idx, self.checked)
            if self.hooks is not None:
                self.hooks.start(idx, ckpt)
            self.submit(idx, ckpt)

    def all_done(self) -> bool:
        """Nothing in flight here: whether every run is done (the progress told how many)."""
        counts = self.store.run_counts(self.exp_id, below=self.n_runs)
        self.progress.others(counts["done"])
        return counts["done"] >= self.n_runs

    def submit(self, idx: int, checkpoint: dict[str, Any] | None, tries: int = 0,
               stop_at: int | None = None) -> None:
        """The next segment of run `idx` from `checkpoint`; `stop_at`: a callback's stop,
        replayed (up to that generation, then the run is finished)."""
        if stop_at is None:
            fut = self.ex.submit(self.fn, self.config, idx, checkpoint, self.segment_generations)
        else:
            first = int(checkpoint["meta"]["generation"]) + 1 if checkpoint else 0
            fut = self.ex.submit(functools.partial(self.fn, stop_at=stop_at), self.config, idx,
                                 checkpoint, stop_at - first + 1)
        self.inflight[fut] = (idx, checkpoint, tries, stop_at)

    def collect(self) -> None:
        """The segments that finished within a poll: stored, or submitted again."""
        for fut in self.ex.wait(list(self.inflight), self.poll_seconds):
            idx, checkpoint, tries, stop_at = self.inflight.pop(fut)
            try:
                result, wall, cpu = fut.result()
            except Exception as exc:
                failures.settle(exc, self.ex, tries, self.max_retries, self.db, self.config,
                                idx, checkpoint)  # returns when it is to be tried again
                self.submit(idx, checkpoint, tries + 1, stop_at)
                continue
            self.store_segment(idx, checkpoint, stop_at, result, wall, cpu)

    def store_segment(self, idx: int, checkpoint: dict[str, Any] | None, stop_at: int | None,
                      result: dict,
                      wall: float, cpu: float) -> None:
        """A computed segment of run `idx`: shown to the callbacks (a stop replays it), stored
        unless the claim was lost, and the run's next segment submitted."""
        self.numba += float(result.get("numba_seconds", 0.0) or 0.0)
        if self.hooks is not None and stop_at is None:  # before anything is stored
            k = self.hooks.segment(idx, result)
            gens = result["generations"]
            if k is not None and not (result["finished"] and k == int(gens[-1]["generation"])):
                self.submit(idx, checkpoint, 0, k)
                return
        if not self.store.commit_segment(self.exp_id, idx, self.claims.holder, result, wall,
                                         self.lease_seconds, cpu):
            return  # lost the claim (lease expired): the new holder redoes it
        gens = result["generations"]
        self.progress.generations(len(gens), [g["best"] for g in gens])
        if result["finished"]:
            final = result["final"]
            self.progress.run_done(int(final["generations_run"]), final)
            if self.hooks is not None:
                self.hooks.ended(idx)
        else:
            self.submit(idx, self.store.load_checkpoint(self.exp_id, idx))

    # -- the end ------------------------------------------------------------------------------

    def finish(self) -> None:
        """Everything released, whether the runs are done or the command was stopped: what is
        in flight cancelled, the heartbeat stopped, the claims given back, the executor and
        this process's evaluation helpers closed (at once, on an abort)."""
        for fut in self.inflight:
            fut.cancel()
        self._note_numba()
        self.claims.stop()  # its connection closes before we return
        if self.progress is not None:
            self.progress.close()
        if self.callbacks:
            try:
                cbs.close(self.callbacks)
            except UserError as exc:  # raised once everything is released (not over an error)
                self.closing = exc
        try:
            if self.exp_id is not None:
                self.claims.release(self.exp_id)
        finally:
            self.store.close()
            try:
                self.ex.close(abort=self.aborted)
            finally:
                from evorobo.runs.evalpool import close_pools

                close_pools(abort=self.aborted)  # this process's evaluation helpers

    def _note_numba(self) -> None:
        """The workers' Numba compile time, in this command's provenance row (only a note:
        never lose the run over it)."""
        if self.numba and self.exp_id is not None and self.store.last_provenance is not None:
            try:
                self.store.note_provenance(self.store.last_provenance, "numba_seconds",
                                           round(self.numba, 3))
            except Exception:
                pass
