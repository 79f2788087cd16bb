"""The batch runner: runs an experiment's runs in segments and stores them, resumably.

Each run is cut into segments of ``segment_generations`` generations. A segment is computed by an
executor from the run's last checkpoint; the runner (the only writer) stores its records and the
new checkpoint in one transaction. Runs are claimed one at a time with a lease, so several
commands can share one database: a claim is renewed by a heartbeat thread and is free again when
its lease expires or its holder process on this host has died.
"""

from __future__ import annotations

import contextlib
import contextvars
import threading
import time
from pathlib import Path

from evorobo.errors import UserError
from evorobo.evolve.evaluation import EvaluationError, TaskExit
from evorobo.options import status_console
from evorobo.runs.executors import make_executor
from evorobo.runs.holders import holder_id
from evorobo.runs.store import Store

SEGMENT_GENERATIONS = 10  # generations per checkpoint: little lost work, few transactions
LEASE_SECONDS = 60.0  # a claim whose holder stops renewing it is free after this long
MAX_RETRIES = 10  # resubmissions of a segment whose worker died (crash, kill, OOM)
POLL_SECONDS = 0.5
# `--eval-workers` of a command that runs a study: the default for every experiment it runs
# whose config does not say (`experiment.eval_workers`).
_EVAL_WORKERS: contextvars.ContextVar[int | None] = contextvars.ContextVar("eval_workers",
                                                                           default=None)


@contextlib.contextmanager
def eval_workers(n: int | None):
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


class _Heartbeat(threading.Thread):
    """Renews this command's leases from its own connection, even while segments compute."""

    def __init__(self, db: Path, exp_id: int, holder: str, lease_s: float):
        super().__init__(daemon=True, name="evorobo-heartbeat")
        self.db, self.exp_id, self.holder, self.lease_s = db, exp_id, holder, lease_s
        self.stop = threading.Event()

    def run(self):
        store = Store(self.db)
        try:
            while not self.stop.wait(self.lease_s / 4):
                try:
                    store.renew(self.exp_id, self.holder, self.lease_s)
                except Exception:  # a busy database: try again next beat
                    pass
        finally:
            store.close()


class _Progress:
    """Rich progress bars (runs done, generations with time left); nothing when quiet."""

    def __init__(self, quiet: bool, name: str, n_runs: int, generations: int | None,
                 maximize: bool | None = None):
        self.quiet = quiet
        self.gens_per_run = generations
        self.maximize = maximize  # None: unknown, show the last best instead of the best
        self.successes = 0
        self.best = None
        if quiet:
            return
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )

        self.bar = Progress(  # descriptions as written: no markup, no :emoji: codes
            TextColumn("{task.description}", style="bold", markup=False), BarColumn(),
            MofNCompleteColumn(),
            TextColumn("{task.fields[info]}"), TimeElapsedColumn(), TimeRemainingColumn(),
            transient=False, console=status_console(),
        )
        from evorobo.display import shown

        self.runs = self.bar.add_task(f"{shown(name)} runs", total=n_runs, info="")
        self.gens = self.bar.add_task("generations", total=(n_runs * generations)
                                      if generations else None, info="")
        self.bar.start()

    def initial(self, done: int, gens_done: int, successes: int, lo, hi):
        self.successes = successes
        if self.maximize is not None:
            self.best = hi if self.maximize else lo
        if not self.quiet:
            self.bar.update(self.runs, completed=done)
            self.bar.update(self.gens, completed=gens_done)
            self._info()

    def generations(self, n: int, bests: list):
        if self.quiet:
            return
        self.bar.advance(self.gens, n)
        bests = [b for b in bests if b is not None and b == b]
        if not bests:
            return
        if self.maximize is None:
            self.bar.update(self.gens, info=f"last best {bests[-1]:.6g}")
            return
        cand = max(bests) if self.maximize else min(bests)
        if self.best is None or (cand > self.best if self.maximize else cand < self.best):
            self.best = cand
        self.bar.update(self.gens, info=f"best {self.best:.6g}")

    def run_done(self, gens_run: int, final: dict):
        if self.quiet:
            return
        if self.gens_per_run and gens_run < self.gens_per_run:  # stopped early at success
            self.bar.advance(self.gens, self.gens_per_run - gens_run)
        self.bar.advance(self.runs, 1)
        if final.get("first_success_generation") is not None:
            self.successes += 1
        self._info()

    def others(self, done: int):
        if not self.quiet:
            self.bar.update(self.runs, completed=done)

    def _info(self):
        self.bar.update(self.runs, info=f"successes {self.successes}")

    def close(self):
        if not self.quiet:
            self.bar.stop()


def _planned_generations(config: dict) -> int | None:
    try:
        return int(config["evolution"]["generations"])
    except (KeyError, TypeError, ValueError):
        return None


def _direction(config: dict) -> bool | None:
    """Whether fitness is maximised (for the progress display only); None when unknown."""
    m = (config.get("evolution") or {}).get("maximize")
    if m is not None:
        return bool(m)
    try:
        from evorobo.tasks.resolve import build_problem

        return bool(build_problem(config).maximize)
    except Exception:  # a stand-in config in tests: show the last best instead
        return None


def run_experiment(
    config: dict,
    db: Path = Path("results/evorobo.db"),
    workers: int = 1,
    executor: str = "local",
    scheduler: str | None = None,
    quiet: bool = False,
    segment_generations: int = SEGMENT_GENERATIONS,
    lease_seconds: float = LEASE_SECONDS,
    segment=None,
    allow_changed_code: bool = False,
    callbacks=None,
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
    from evorobo.evolve import callbacks as cbs

    callbacks = cbs.check(callbacks)
    if segment_generations < 1:
        raise UserError(f"--segment: must be at least 1, got {segment_generations}")
    kind = (config.get("task") or {}).get("kind")
    if kind is not None and not isinstance(kind, str):  # a task object or function, from Python
        from evorobo.tasks.resolve import resolve_config

        config = resolve_config(config)
    config = _with_eval_workers(config)
    db = Path(db)
    problem = None
    if segment is None:  # a config the task cannot build is refused before the database
        from evorobo.runs import evalpool
        from evorobo.tasks.resolve import check_run

        n = int(config["experiment"].get("eval_workers", 1))
        if n > 1 and executor == "local" and workers == 1:
            evalpool.prestart(config, n)  # this process's helpers start meanwhile
        try:
            problem = check_run(config)
        except BaseException:
            evalpool.close_pools(abort=True)
            raise
    fn = segment or _default_segment()
    n_runs = int(config["experiment"]["runs"])
    if problem is not None:  # before any population is allocated (it only reads the config)
        from evorobo.runs.memory import check_config

        local = executor == "local" or scheduler is None  # a remote cluster's memory is its own
        check_config(config, problem, min(workers, n_runs) if local else 1)
    eval_workers = int(config["experiment"].get("eval_workers", 1))
    # checks its arguments first
    ex = make_executor(executor, workers, scheduler, quiet, eval_workers=eval_workers)
    try:
        existed = db.exists()
        store = Store(db, create=True)
        if existed:  # never add runs to a file that `status` would call damaged
            try:
                store.check_integrity()
            except BaseException:
                store.close()
                raise
    except BaseException:
        ex.close()
        raise
    holder = holder_id()
    heartbeat = progress = exp_id = None
    aborted = False
    inflight: dict = {}  # future -> (run index, checkpoint, tries, stop_at)
    hooks = None  # the callbacks' side (callback_runs.RunnerCallbacks)
    closing = None  # an error of a callback's close()
    numba = [0.0]  # seconds the workers spent compiling (or loading) Numba kernels
    try:
        from evorobo.runs import provenance

        prov = provenance.collect()
        prov["scored_by"] = "task"  # the task's evaluator (AskTell: "own"); never mixed
        if problem is not None:  # the user's own task code, hashed (built-in: by version)
            prov["code"] = provenance.task_code(config)
        maximize = _direction(config) if problem is not None else None
        # How many processes score a generation is not part of the experiment (its results do
        # not depend on it): the stored config is the same for any --eval-workers.
        stored = {**config, "experiment": {k: v for k, v in config["experiment"].items()
                                           if k != "eval_workers"}}
        checked = _check_checkpoints(store, stored, config, problem)  # before anything is written
        exp_id = store.ensure_experiment(stored, provenance=prov, maximize=maximize,
                                         allow_changed_code=allow_changed_code)
        before = store.created_with(exp_id)
        if not quiet and not provenance.same_software(before, prov):
            import sys

            from evorobo.display import shown

            print(f"evorobo: note: experiment {shown(config['experiment']['name'])!r} was created "
                  f"with {provenance.describe(before)}; resuming it with "
                  f"{provenance.describe(prov)}", file=sys.stderr)
        heartbeat = _Heartbeat(db, exp_id, holder, lease_seconds)
        heartbeat.start()
        progress = _Progress(quiet, str(config["experiment"]["name"]), n_runs,
                             _planned_generations(config), None if quiet else
                             (maximize if problem is not None else _direction(config)))
        done, gens_done, successes = store.con.execute(
            "SELECT COUNT(*) FILTER (WHERE status = 'done'), COALESCE(SUM(generations_run), 0),"
            " COUNT(first_success_generation) FROM runs WHERE experiment = ? AND idx < ?",
            (exp_id, n_runs)).fetchone()
        lo, hi = store.con.execute(
            "SELECT MIN(g.best), MAX(g.best) FROM generations g JOIN runs r ON r.id = g.run "
            "WHERE r.experiment = ? AND r.idx < ?", (exp_id, n_runs)).fetchone()
        planned = _planned_generations(config) or 0
        gens_done = max(gens_done, done * planned)
        progress.initial(done, gens_done, successes, lo, hi)
        if callbacks:
            from evorobo.runs.callback_runs import RunnerCallbacks

            hooks = RunnerCallbacks(callbacks, config, maximize if problem is not None
                                    else _direction(config), errors_log(db))

        def submit(idx, checkpoint, tries=0, stop_at=None):
            if stop_at is None:
                fut = ex.submit(fn, config, idx, checkpoint, segment_generations)
            else:  # a callback's stop, replayed: up to that generation, then finished
                import functools

                first = int(checkpoint["meta"]["generation"]) + 1 if checkpoint else 0
                fut = ex.submit(functools.partial(fn, stop_at=stop_at), config, idx, checkpoint,
                                stop_at - first + 1)
            inflight[fut] = (idx, checkpoint, tries, stop_at)

        while True:
            while len(inflight) < ex.slots:
                idx = store.claim(exp_id, holder, lease_seconds, n_runs)
                if idx is None:
                    break
                ckpt = _resumable(store, exp_id, idx, problem, config, checked)
                if hooks is not None:
                    hooks.start(idx, ckpt)
                submit(idx, ckpt)
            if not inflight:
                counts = store.run_counts(exp_id, below=n_runs)
                progress.others(counts["done"])
                if counts["done"] >= n_runs:
                    break
                time.sleep(POLL_SECONDS)  # other commands hold the rest: wait, take over
                continue
            for fut in ex.wait(list(inflight), POLL_SECONDS):
                idx, checkpoint, tries, stop_at = inflight.pop(fut)
                try:
                    result, wall, cpu = fut.result()
                except Exception as exc:
                    from evorobo import signals

                    signal_exc = signals.interrupt_in(exc)  # Ctrl-C inside a kernel call
                    if signal_exc is not None:
                        raise signal_exc from None
                    gone = ex.lost(exc)  # the executor itself lost (a Dask scheduler)
                    if gone is not None:
                        raise gone from None
                    if ex.retryable(exc) and tries < MAX_RETRIES:
                        submit(idx, checkpoint, tries + 1, stop_at)
                        continue
                    if isinstance(exc, UserError) and not isinstance(exc, EvaluationError):
                        raise
                    raise segment_failed(exc, db, config, idx, checkpoint,
                                         ex.died(exc, tries)) from None
                numba[0] += float(result.get("numba_seconds", 0.0) or 0.0)
                if hooks is not None and stop_at is None:  # before anything is stored
                    k = hooks.segment(idx, result)
                    gens = result["generations"]
                    if k is not None and not (result["finished"]
                                              and k == int(gens[-1]["generation"])):
                        submit(idx, checkpoint, 0, k)
                        continue
                if not store.commit_segment(exp_id, idx, holder, result, wall, lease_seconds,
                                            cpu):
                    continue  # lost the claim (lease expired): the new holder redoes it
                gens = result["generations"]
                progress.generations(len(gens), [g["best"] for g in gens])
                if result["finished"]:
                    final = result["final"]
                    progress.run_done(int(final["generations_run"]), final)
                    if hooks is not None:
                        hooks.ended(idx)
                else:
                    submit(idx, store.load_checkpoint(exp_id, idx))
    except BaseException:
        aborted = True  # Ctrl-C, SIGTERM or an error: stop the workers, keep nothing half done
        raise
    finally:
        for fut in inflight:
            fut.cancel()
        if numba[0] and exp_id is not None and store.last_provenance is not None:
            try:
                store.note_provenance(store.last_provenance, "numba_seconds",
                                      round(numba[0], 3))
            except Exception:  # only a note: never lose the run over it
                pass
        if heartbeat is not None:
            heartbeat.stop.set()
            try:
                heartbeat.join()  # its connection closes before we return
            except RuntimeError:  # Ctrl-C inside start(): it stops at once when it runs
                pass
        if progress is not None:
            progress.close()
        if callbacks:
            try:
                cbs.close(callbacks)
            except UserError as exc:  # raised once everything is released (not over an error)
                closing = exc
        try:
            if exp_id is not None:
                store.release(exp_id, holder)
        finally:
            store.close()
            try:
                ex.close(abort=aborted)
            finally:
                from evorobo.runs.evalpool import close_pools

                close_pools(abort=aborted)  # this process's evaluation helpers (--workers 1)
    if closing is not None:
        raise closing
    if not quiet:
        _summary(db, exp_id, numba[0])
    return exp_id


def _check_checkpoints(store: Store, stored: dict, config: dict, problem) -> dict:
    """The stored checkpoint of each unfinished run of the experiment, checked as `_resumable`
    checks it, before the command writes anything (a resume that would fail changes nothing in
    the file). {run index: the generation checked}."""
    if problem is None:
        return {}
    from evorobo.runs.encoding import config_hash

    exp = config["experiment"]
    row = store.con.execute("SELECT id, config_hash FROM experiments WHERE name = ?",
                            (str(exp["name"]),)).fetchone()
    if row is None or row[1] != config_hash(stored):
        return {}  # a new experiment, or one ensure_experiment refuses
    checked = {}
    for (idx,) in store.con.execute(
            "SELECT r.idx FROM runs r JOIN checkpoints c ON c.run = r.id WHERE r.experiment = ? "
            "AND r.status != 'done' AND r.idx < ? ORDER BY r.idx",
            (row[0], int(exp["runs"]))).fetchall():
        ckpt = _resumable(store, row[0], idx, problem, config)
        checked[idx] = (ckpt or {}).get("meta", {}).get("generation")
    return checked


def _resumable(store: Store, exp_id: int, idx: int, problem, config: dict,
               checked: dict | None = None) -> dict | None:
    """A claimed run's checkpoint, checked before any worker gets it by the config's strategy
    (`registry.check_checkpoint`): one that cannot be resumed (damaged past SQLite's checks,
    or another strategy's or version's) is a one-line error naming the experiment, the run
    and the table, not a traceback from a worker. `checked`: runs `_check_checkpoints` read,
    not read again while their checkpoint is the one it read."""
    ckpt = store.load_checkpoint(exp_id, idx)  # names the table when it does not decode
    if ckpt is None or problem is None:
        return ckpt
    meta = ckpt.get("meta")
    if checked and idx in checked and isinstance(meta, dict) and \
            meta.get("generation") == checked[idx]:
        return ckpt
    from evorobo.evolve.strategies.registry import check_checkpoint

    try:
        check_checkpoint(config, problem, ckpt)  # with the run's own strategy
    except (KeyError, TypeError, ValueError, AttributeError, IndexError, UserError) as exc:
        why = str(exc) if isinstance(exc, UserError) else f"{type(exc).__name__}: {exc}"
        raise UserError(f"{store._where(exp_id, idx, 'checkpoints')}: the checkpoint cannot be "
                        f"resumed ({why[:200]}); the other runs are intact") from None
    return ckpt


def _summary(db: Path, exp_id: int, numba: float = 0.0) -> None:
    from evorobo.display import markup

    with Store(db, readonly=True) as store:
        runs = store.runs(exp_id)
    ok = runs["first_success_generation"].notna().sum()
    apart = f"; Numba compilation {numba:.1f} s, not counted" if numba >= 0.05 else ""
    status_console().print(
        f"{len(runs)} runs done in {markup(db)}: {ok} successful, best fitness "
        f"median {runs['best_fitness'].median():.6g}, {runs['seconds'].sum():.1f} s computing "
        f"({runs['cpu_seconds'].sum():.1f} CPU s{apart})"
    )


def errors_log(db: Path) -> Path:
    """Where the runner writes the tracebacks of failed segments: beside the database."""
    db = Path(db)
    return db.with_name(f"{db.stem}-errors.log")


def segment_failed(exc: BaseException, db: Path, config: dict, idx: int, checkpoint,
                   died: int = 0) -> UserError:
    """A segment that raised (a user's fitness, a task's code) or whose worker kept dying
    (`died` times): its traceback appended to the errors log, and one line that names the
    experiment, the task, the run and the generation (and the genome, when known). The run
    stays resumable: its last checkpoint is kept and its claim is released."""
    import traceback

    from evorobo.display import shown

    name, kind = config["experiment"]["name"], (config.get("task") or {}).get("kind", "?")
    meta = (checkpoint or {}).get("meta") or {}
    first = int(meta.get("generation", -1)) + 1 if isinstance(meta, dict) else 0
    if isinstance(exc, EvaluationError):
        what = str(exc)
        tb = exc.traceback or "".join(traceback.format_exception(exc))
    elif isinstance(exc, TaskExit):  # sys.exit or a bare BaseException outside the fitness
        what = f"generations from {first}: {exc}"
        tb = exc.traceback or "".join(traceback.format_exception(exc))
    elif died:
        what = (f"generations from {first}: its worker process died {died} times (it ended "
                f"without a Python error: os._exit, a crash or out of memory)")
        tb = "".join(traceback.format_exception(exc))
    else:
        from evorobo.evolve.evaluation import one_line

        what = f"generations from {first}: {one_line(exc)}"
        tb = "".join(traceback.format_exception(exc))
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
