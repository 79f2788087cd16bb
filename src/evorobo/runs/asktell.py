"""Ask/tell: drive an experiment's runs with your own evaluator, and keep everything else.

    import evorobo

    config = evorobo.load_config("cartpole.toml")          # [task] kind = "external", say
    with evorobo.AskTell(config, "results/cartpole.db") as experiment:
        for run in experiment.runs():                       # each unfinished run, in turn
            while not run.finished:
                batch = run.ask()                           # the genomes that need a score
                run.tell([my_score(g) for g in batch.genomes])
    evorobo.build_report("results/cartpole.db", "report")

`ask` returns a `Batch`: its `genomes` (a float64 vector each for vector genomes, else the
genome's JSON form), `texts`, `generation`, `seed` (draw any noise from it, keyed by a genome's
place in `index`, and the scores do not depend on how you split the batch) and `pop` (the genome
space's population, for a vectorised evaluator: `batch.pop.x` is the float64[n, d] array of a
vector batch). `tell(scores, success=None)` takes one score per genome (success flags
optional: else the task's success test) and moves the run on by one generation.

Everything `evorobo run` gives comes with it, from the same code: the generation records,
elites and checkpoints go to the results store every `segment` generations (10), or after
the first generation told once `commit_seconds` (1 s) have passed since the last commit (so with
an evaluation that takes seconds, every generation), and when the run ends or the experiment is
closed, each run is claimed with a lease renewed by a heartbeat (so
an `evorobo run` of the same experiment, or another AskTell, never does it twice), `status`,
`export`, `report` read it as any other experiment. Opening the experiment again resumes: a run
goes on from its last checkpoint, and the first generation asked again is the same one, bit for
bit (the random stream is in the checkpoint). Any task works (its own evaluator is just not
called); `task.kind = "external"` is a task without one.
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any, Self

import numpy as np
from numpy.typing import ArrayLike

from evorobo.errors import UserError
from evorobo.options import STANDARD_DB

if TYPE_CHECKING:
    from evorobo.evolve.callbacks import Callback, RunInfo
    from evorobo.evolve.loop import Asked
    from evorobo.evolve.problem import Problem
    from evorobo.runs.store import Store

SEGMENT_GENERATIONS = 10  # at most this many told generations between commits
COMMIT_SECONDS = 1.0  # and at most this long: a generation that takes longer is stored at once


class Batch:
    """One generation's genomes that need a score (see the module docstring)."""

    def __init__(self, problem: Problem, asked: Asked) -> None:
        self._problem, self._asked = problem, asked
        self.generation: int = asked.generation
        self.seed: int = int(asked.seed)
        self.pop = asked.pop
        n = problem.space.size(asked.pop)
        self.index = np.arange(n)  # positions in the batch (key noise by them)
        self.genomes = [_view(problem.space.to_json(asked.pop, i)) for i in range(n)]

    @property
    def texts(self) -> list[str]:
        return [self._problem.genome_text(self.pop, i) for i in range(len(self))]

    def __len__(self) -> int:
        return len(self.genomes)

    def __iter__(self) -> Iterator[Any]:
        return iter(self.genomes)


def _view(obj: Any) -> Any:
    if isinstance(obj, list) and all(isinstance(v, float | int) for v in obj):
        a = np.asarray(obj, np.float64)
        a.flags.writeable = False
        return a
    return obj


class AskTellRun:
    """One run of an AskTell experiment: `ask`, `tell`, until `finished`."""

    def __init__(self, owner: AskTell, index: int, checkpoint: dict | None):
        from evorobo.evolve import strategy_lookup
        from evorobo.evolve.run_contract import run_rng

        self._owner, self.index = owner, index
        self._loop = loop = strategy_lookup.get(owner.params.strategy, owner.config)
        problem, params = owner.problem, owner.params
        self.state: Any  # the strategy's run state (None before the first tell)
        self._asked: Asked | None
        if checkpoint is None:
            self.state = None
            self._asked = loop.start(problem, params, run_rng(owner.config["experiment"]["seed"],
                                                              index))
        else:
            self.state = loop.from_checkpoint(problem, checkpoint)
            self._asked = None
        self._given = False  # the pending batch was handed out by ask()
        self._records: list[dict] = []
        self._clock = (time.perf_counter(), time.process_time())
        self._tick = self._clock[0]  # the last tell (a wall-time stop counts from it)
        self._closed = False

    @property
    def finished(self) -> bool:
        return self.state is not None and self.state.finished

    @property
    def generation(self) -> int:
        """The last generation told (-1 before the first)."""
        return -1 if self.state is None else self.state.generation

    @property
    def best_fitness(self) -> float | None:
        return None if self.state is None else self.state.best_fitness

    def ask(self) -> Batch:
        """The next generation's genomes that need a score (asking again before telling gives
        the same batch)."""
        self._check_open()
        if self.finished:
            raise UserError(f"run {self.index} is finished (generation {self.generation})")
        if self._asked is None:
            self._asked = self._loop.ask(self._owner.problem, self._owner.params, self.state)
        self._given = True
        return Batch(self._owner.problem, self._asked)

    def tell(self, fitness: ArrayLike, success: ArrayLike | None = None,
             **measures: ArrayLike) -> dict[str, Any]:
        """The scores of the last batch asked -> the generation's record (best, mean, ...).
        `measures`: other numbers per genome a strategy asks for by name (MAP-Elites
        descriptors, NSGA-II objectives), e.g. `tell(scores, states=counts)`."""
        self._check_open()
        if self._asked is None or not self._given:
            raise UserError(f"run {self.index}: tell() before ask()")
        fit = np.asarray(fitness, dtype=np.float64).reshape(-1)
        ok = None if success is None else success_flags(success, len(fit))
        extra = {k: np.asarray(v, dtype=np.float64).reshape(-1) for k, v in measures.items()}
        state, record = self._loop.tell(self._owner.problem, self._owner.params, self._asked,
                                        fit, ok, *([extra] if extra else []))
        from evorobo.evolve import stops

        now = time.perf_counter()
        stops.after(self._owner.params, self.state, state, now - self._tick, record)
        failed = self._callbacks(state, record)
        self._tick = now
        self.state, self._asked, self._given = state, None, False
        self._records.append(record)
        if (state.finished or failed is not None or len(self._records) >= self._owner.segment
                or now - self._clock[0] >= self._owner.commit_seconds):
            self.commit()
        if failed is not None:
            from evorobo.display import shown

            raise type(failed)(
                f"experiment {shown(self._owner.config['experiment']['name'])!r}, run "
                f"{self.index}, generation {state.generation}: {failed}; the generation told "
                f"is stored and the run is resumable (open the experiment again without the "
                f"callback, or with it fixed)") from failed.__cause__
        if state.finished and self._owner.callbacks:
            from evorobo.evolve import callbacks as cbs

            cbs.run_ended(self._owner.callbacks, self._info(state))
        return record

    def _info(self, state: Any) -> RunInfo:
        from evorobo.evolve import callbacks as cbs

        o = self._owner
        return cbs.RunInfo(str(o.config["experiment"]["name"]), self.index, int(state.generation),
                           int(state.evaluations), cbs.better(None, state.best_fitness,
                                                              o.maximize), o.maximize)

    def _callbacks(self, state: Any, record: dict[str, Any]) -> Exception | None:
        """Call the experiment's callbacks for the generation just told (a `Stop` ends the
        run there); their error, or None."""
        if not self._owner.callbacks:
            return None
        from evorobo.evolve import callbacks as cbs
        from evorobo.evolve import stops

        try:
            stop = cbs.call(self._owner.callbacks, cbs.stored_record(record), self._info(state))
        except cbs.CallbackError as exc:
            return exc
        if stop is not None:
            stops.by_callback(state)
        return None

    def commit(self) -> None:
        """Store what was told since the last commit (records, elites, the checkpoint)."""
        if not self._records or self.state is None:
            return
        from evorobo.evolve.run_contract import segment_result

        o = self._owner
        assert o.store is not None  # (open: the runs commit before the store closes)
        result = segment_result(o.problem, o.params, self.state, self._records, self._loop)
        t, c = self._clock
        wall, cpu = time.perf_counter() - t, time.process_time() - c
        if not o.store.commit_segment(o.exp_id, self.index, o.holder, result, wall,
                                      o.lease_seconds, cpu):
            raise UserError(f"run {self.index}: its claim was lost (its lease expired and "
                            f"another command took it over); nothing more is stored for it")
        self._records = []
        self._clock = (time.perf_counter(), time.process_time())

    def _check_open(self) -> None:
        if self._closed or self._owner.store is None:
            raise UserError(f"run {self.index}: the experiment is closed")


def success_flags(success: ArrayLike, n: int) -> np.ndarray:
    """`tell(success=...)` as bool[n]: True/False (Python's or NumPy's) or the integers 0 and 1,
    one a genome; anything else (the text "False", 0.5, None) is a one-line error, since
    `bool()` would count it a success."""
    a = np.asarray(success, dtype=object).reshape(-1)
    bad = [v for v in a if not (isinstance(v, bool | np.bool_) or (
        isinstance(v, int | np.integer) and v in (0, 1)))]
    if bad:
        raise UserError(f"tell(success=...): each flag True or False (or 1 or 0); found "
                        f"{bad[0]!r} ({type(bad[0]).__name__})")
    if len(a) != n:
        raise UserError(f"tell(success=...): {len(a)} flags for {n} scores")
    return a.astype(bool)


class AskTell:
    """An experiment whose genomes you score yourself (see the module docstring).

    `config`: a config (raw or resolved: it is resolved and checked here); `db`: the results
    database (created when missing). A run's told generations are committed to the store after
    `segment` generations, or sooner, once `commit_seconds` have passed since its last commit
    (0: after every generation), so that a kill loses at most one generation of a costly
    evaluation and at most `commit_seconds` of cheap ones.
    The user's code is recorded with the experiment as `evorobo run` records it (the task's
    module and every module of your own it imports, the declared data files and environment
    variables) together with the script that drives it (`__main__`, when it is a file):
    resuming with other code is refused unless `allow_changed_code` (recorded). The runs are
    recorded as scored by your own evaluator: `evorobo run` refuses to add runs to the
    experiment, and an AskTell refuses to add runs to one `evorobo run` scored.
    `callbacks`: called after each generation told, with its record and the run
    (`evorobo.evolve.callbacks`; `evorobo.Stop` ends the run, stored as the reason "callback");
    one that raises makes `tell` raise one line, the generation told being stored; their
    `close()` is called by `close`.
    """

    def __init__(self, config: dict[str, Any], db: str | os.PathLike[str] = STANDARD_DB,
                 segment: int = SEGMENT_GENERATIONS, lease_seconds: float | None = None,
                 allow_changed_code: bool = False, commit_seconds: float = COMMIT_SECONDS,
                 callbacks: Iterable[Callback] | None = None) -> None:
        from evorobo.evolve import callbacks as cbs
        from evorobo.evolve.run_contract import evolution_params
        from evorobo.runs import batch, provenance
        from evorobo.runs.claims import Heartbeat
        from evorobo.runs.holders import holder_id
        from evorobo.runs.store import Store
        from evorobo.tasks.resolve import check_run, resolve_config

        self.callbacks = cbs.check(callbacks)
        if segment < 1:
            raise UserError(f"segment: must be at least 1, got {segment}")
        if not commit_seconds >= 0:
            raise UserError(f"commit_seconds: must be >= 0, got {commit_seconds}")
        self.commit_seconds = float(commit_seconds)
        self.config = resolve_config(config)
        self.problem = check_run(self.config, own_evaluator=True)
        self.params = evolution_params(self.config)
        from evorobo.evolve.loop import direction

        self.maximize = direction(self.problem, self.params)
        from evorobo.runs import (
            memory_check,  # before the store: a run that cannot fit changes nothing
        )

        memory_check.check_config(self.config, self.problem)
        self.segment = int(segment)
        self.lease_seconds = batch.LEASE_SECONDS if lease_seconds is None else lease_seconds
        self.db = Path(db)
        existed = self.db.exists()
        self.store: Store | None = Store(self.db, create=True)
        try:
            if existed:
                self.store.check_integrity()
            exp = self.config["experiment"]
            stored = {**self.config, "experiment": {k: v for k, v in exp.items()
                                                    if k != "eval_workers"}}
            prov = provenance.collect()
            prov["scored_by"] = "own"
            prov["code"] = provenance.task_code(self.config, scorer=sys.modules.get("__main__"))
            self.exp_id = self.store.ensure_experiment(stored, provenance=prov,
                                                       allow_changed_code=allow_changed_code)
        except BaseException:
            self.store.close()
            self.store = None
            raise
        self.holder = holder_id()
        self.n_runs = int(exp["runs"])
        self._heartbeat = Heartbeat(self.db, self.exp_id, self.holder, self.lease_seconds)
        self._heartbeat.start()
        self._open: list[AskTellRun] = []

    def next_run(self) -> AskTellRun | None:
        """Claim the next unfinished run (resumed from its checkpoint), or None when every run
        is done or held by another command."""
        if self.store is None:
            raise UserError("the experiment is closed")
        idx = self.store.claim(self.exp_id, self.holder, self.lease_seconds, self.n_runs)
        if idx is None:
            return None
        run = AskTellRun(self, idx, self.store.load_checkpoint(self.exp_id, idx))
        self._open.append(run)
        return run

    def runs(self) -> Iterator[AskTellRun]:
        """Each unfinished run in turn; a run left unfinished is committed before the next."""
        while True:
            run = self.next_run()
            if run is None:
                return
            yield run
            run.commit()

    def close(self) -> None:
        """Commit what every run was told, release the claims (unfinished runs stay
        resumable) and close the store."""
        if self.store is None:
            return
        try:
            for run in self._open:
                if not run._closed:
                    try:
                        run.commit()
                    finally:
                        run._closed = True
        finally:
            self._heartbeat.stop.set()
            self._heartbeat.join()
            try:
                self.store.release(self.exp_id, self.holder)
            finally:
                self.store.close()
                self.store = None
                if self.callbacks:
                    from evorobo.evolve import callbacks as cbs

                    cbs.close(self.callbacks)

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
