"""What every strategy other than the GA shares: its state, its records, named measures, the
common part of its checkpoints; and, for those that drive a library object only pickle could
store (CMA-ES, pyribs' emitters), `Replayed`: the told history, its replay and the live objects.

A strategy is an object with the loop's functions and signatures (`start`, `ask`, `tell`,
`init`, `step`, `evaluate_asked`, `to_checkpoint`, `from_checkpoint`, `final_summary`) plus
`store_rows(problem, params, state)` (what the results store keeps beside the generations: the
MAP-Elites archive, the NSGA-II front). The run contract, `AskTell` and the parallel
generations call nothing else, so a strategy inherits them. A record is the GA's (generation,
best, mean, median, worst, mean_size, success, successes, evaluations, non_finite, best_genome,
best_text) over the genomes scored in that generation, plus `metrics` ({name: number}: sigma,
coverage, QD score, hypervolume...), stored per generation.

Every strategy, the GA included (`evorobo.evolve.strategies.ga`), is a subclass of `Strategy`:
the class carries what the rest of evorobo needs to know of it (its name and label, its
`[strategy]` dataclass, its checkpoint `VERSION`, the numbers the report and `evorobo status`
show, the `[evolution]` keys it does not read, the report's page part), so that no floor above
`evolve/` names a strategy. The one registry of them is `evorobo.evolve.strategies.registry`.
"""

from __future__ import annotations

import hashlib
import importlib
import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from types import ModuleType
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from evorobo.errors import UserError
from evorobo.evolve.evaluation import evaluate
from evorobo.evolve.loop import Asked, direction, summarise
from evorobo.evolve.strategies.registry import (  # noqa: F401  (peeking: public here too)
    _PEEKING,
    SHARED_KEYS,
    VARIATION_KEYS,
    peeking,
)

if TYPE_CHECKING:
    from evorobo.evolve.evaluation import ChunkMap, Scores
    from evorobo.evolve.params import EvolutionParams
    from evorobo.evolve.problem import Problem
    from evorobo.genomes.space import Population

State = Any
"""A run's state under a strategy: a `StrategyState`, or the GA's `evorobo.evolve.loop.RunState`
(each strategy reads its own)."""
Record = dict[str, Any]
"""A generation's record (see the module docstring)."""

__all__ = ["OPERATOR_KEYS", "SELECTION_KEYS", "SHARED_KEYS", "VARIATION_KEYS", "Measure",
           "Strategy", "StrategyAsked", "StrategyState", "direction", "library", "measure_values"]

# [evolution] keys that only some strategies read (what the report's comparison leaves out for
# the others): the GA's selection and replacement, and the genome operators' rates and paths.
SELECTION_KEYS = ("selection", "tournament_size", "selection_ratio", "reproduction", "elitism",
                  "replacement", "offspring")
OPERATOR_KEYS = ("crossover", "mutation", "crossover_op", "mutation_op")


@dataclass(frozen=True)
class Measure:
    """One headline number of a strategy: `source` is "best_fitness" (the runs table) or the name
    of a per-generation metric (`Store.metrics`), read at each finished run's last generation;
    `better`: "task" (the task's direction), "higher", or None (no run is the best at it)."""

    label: str
    source: str
    better: str | None = "task"


@dataclass
class StrategyAsked(Asked):
    """A generation asked for (the loop's `Asked`), with what the strategy needs to tell it."""

    data: dict[str, Any] = field(default_factory=dict)


@dataclass
class StrategyState:
    """A run's state under a strategy: the loop's fields (`generation` evaluated last, best ever,
    first success, `finished`, the run's Generator) and the strategy's own in `data`. `pop`,
    `fitness`, `success`: the genomes scored last (CMA-ES, MAP-Elites) or the survivors
    (NSGA-II)."""

    generation: int
    evaluations: int
    best_fitness: float
    best_genome: object
    best_text: str
    first_success: int | None
    finished: bool
    rng: np.random.Generator
    non_finite: int = 0
    pop: object = None
    fitness: np.ndarray | None = None
    success: np.ndarray | None = None
    data: dict[str, Any] = field(default_factory=dict)
    stops: dict[str, Any] | None = None  # evolution's stops in progress (evorobo.evolve.stops)


def library(module: str, extra: str, what: str) -> ModuleType:
    """Import an optional library, or a one-line error saying how to install it."""
    try:
        return importlib.import_module(module)
    except ImportError:
        raise UserError(f"evolution.strategy: {what} needs the {module!r} package: "
                        f"pip install 'evorobo[{extra}]'") from None


def measure_values(problem: Problem, pop: Population, extra: dict[str, np.ndarray] | None,
                   names: Sequence[str], where: str, generation: int) -> np.ndarray:
    """float64[n, len(names)]: each name from the evaluator's extras, else the task's
    `Problem.measures`, else the score itself ("fitness" is the task's score)."""
    n = problem.space.size(pop)
    cols = []
    for name in names:
        if extra and name in extra:
            v = np.asarray(extra[name], np.float64)
        elif name in problem.measures:
            v = np.asarray(problem.measures[name].fn(pop), np.float64)
        else:
            known = sorted(set(extra or {}) | set(problem.measures))
            raise UserError(f"{where}: the task returns no measure {name!r} (it has: "
                            f"{', '.join(known) or 'none'})")
        if v.shape != (n,):
            raise UserError(f"{where}: measure {name!r} must be one number per genome "
                            f"({n}); found shape {v.shape} in generation {generation}")
        cols.append(v)
    return np.stack(cols, axis=1) if cols else np.zeros((n, 0))


def advance(problem: Problem, params: EvolutionParams, prev: StrategyState | None,
            pop: Population, fit: np.ndarray, ok: np.ndarray, generation: int,
            evaluations: int, rng: np.random.Generator, n_bad: int, done: bool = False,
            data: dict[str, Any] | None = None, metrics: dict[str, float] | None = None,
            record_pop: Population = None, record_fit: np.ndarray | None = None
            ) -> tuple[StrategyState, Record]:
    """The next state and the generation's record (the loop's `summarise`). Statistics are
    over `record_pop` / `record_fit` (default: `pop`, `fit`); the best ever is tracked over
    them too; successes are counted over `ok`. `done`: the strategy itself has finished
    (CMA-ES out of restarts)."""
    rp = pop if record_pop is None else record_pop
    rf = fit if record_fit is None else record_fit
    record, g = summarise(problem, params, rp, rf, ok, generation, evaluations, prev,
                          direction(problem, params), n_bad, done)
    state = StrategyState(generation, evaluations, g["best_fitness"], g["best_genome"],
                          g["best_text"], g["first_success"], g["finished"], rng,
                          g["non_finite"], pop, fit, ok, dict(data or {}))
    record["metrics"] = {k: float(v) for k, v in (metrics or {}).items()}
    return state, record


def base_meta(state: StrategyState, version: int, strategy: str) -> dict[str, Any]:
    """The checkpoint fields every strategy shares (generation, evaluations, best so far, the
    Generator's state)."""
    meta = {"version": version, "strategy": strategy, "generation": state.generation,
            "evaluations": state.evaluations, "best_fitness": state.best_fitness,
            "best_genome": state.best_genome, "best_text": state.best_text,
            "first_success": state.first_success, "finished": state.finished,
            "rng": state.rng.bit_generator.state}
    if state.non_finite:
        meta["non_finite"] = state.non_finite
    if state.stops:
        meta["stops"] = state.stops
    return meta


def base_state(meta: dict[str, Any], version: int, strategy: str) -> StrategyState:
    """A `StrategyState` from `base_meta`'s fields; a checkpoint of another strategy or version is
    a `UserError`."""
    if meta.get("strategy") != strategy or meta.get("version") != version:
        raise UserError(f"checkpoint of strategy {meta.get('strategy', 'ga')!r} version "
                        f"{meta.get('version')!r}: not one of {strategy!r} version {version}")
    rs = meta["rng"]
    bitgen = getattr(np.random, rs["bit_generator"])()
    bitgen.state = rs
    return StrategyState(int(meta["generation"]), int(meta["evaluations"]),
                         float(meta["best_fitness"]), meta["best_genome"], meta["best_text"],
                         meta["first_success"], bool(meta["finished"]),
                         np.random.Generator(bitgen), int(meta.get("non_finite", 0)),
                         stops=meta.get("stops"))


class Strategy:
    """A search strategy (`evolution.strategy = name`): what the runner calls (`start`, `ask`,
    `tell`, `init`, `step`, `evaluate_asked`, `to_checkpoint`, `from_checkpoint`,
    `final_summary`, `store_rows`, `check`) and what the rest of evorobo reads from the class.

    Made as `cls(cfg, config)`: `cfg` the `[strategy]` dataclass (`config_class`; None when the
    strategy has none), `config` the resolved config it runs. `init` and `step` are here (start
    or ask, evaluate, tell); `final_summary` reports the `top_k` best of `state.pop`.

    Class attributes (the report and `evorobo status` read them; the defaults fit a strategy
    that only has a best fitness to show):

    - `name`: the `evolution.strategy` value; `label`: how pages name it ("CMA-ES");
    - `config_class`: the dataclass of its `[strategy]` keys (None: no `[strategy]` table, the
      resolved config then has none, as with the GA);
    - `VERSION`: the version its checkpoints carry; a checkpoint of another is refused;
    - `headlines`: the numbers that head its report page (`Measure`), `table_headlines`: the
      labels of those a table row shows (empty: the final best fitness, unnamed);
    - `status_metrics`: the per-generation metrics `evorobo status` gives (median over runs);
    - `ignored_keys`: the `[evolution]` keys it does not read (left out of the comparison);
    - `best_is_fitness`: whether the run with the best fitness is the best run;
    - `page`: "module:function" of its part of an experiment page (`function(e, w, notes)` ->
      {"top", "after", "elites"}), or None;
    - `config_note`: what `evorobo config show` adds to the list of `[evolution]` keys it reads
      (`{variation}` stands for the variation keys);

    `evolution_keys(cfg, genome_kind)` names the `[evolution]` keys it reads (a config that
    gives another a value other than its default is refused).
    """

    name: ClassVar[str] = ""
    label: ClassVar[str] = ""
    config_class: ClassVar[type | None] = None
    VERSION: ClassVar[int] = 1
    headlines: ClassVar[tuple[Measure, ...]] = (Measure("final best fitness", "best_fitness"),)
    table_headlines: ClassVar[tuple[str, ...]] = ()
    status_metrics: ClassVar[tuple[str, ...]] = ()
    ignored_keys: ClassVar[tuple[str, ...]] = ()
    best_is_fitness: ClassVar[bool] = True
    page: ClassVar[str | None] = None
    config_note: ClassVar[str] = ""

    def __init__(self, cfg: Any = None, config: dict[str, Any] | None = None) -> None:
        self.cfg = cfg

    @classmethod
    def evolution_keys(cls, cfg: Any = None, genome_kind: str | None = None
                       ) -> tuple[str, ...]:
        """The `[evolution]` keys it reads (`cfg`: its `[strategy]` dataclass): `SHARED_KEYS`,
        and `VARIATION_KEYS` where its config class's `uses_variation(cfg, genome_kind)` says
        so (NSGA-II; MAP-Elites' "genome" emitter)."""
        uses = getattr(cls.config_class, "uses_variation", None)
        variation = uses(cfg, genome_kind) if callable(uses) else False
        return SHARED_KEYS + (VARIATION_KEYS if variation else ())

    @classmethod
    def uses_library_variation(cls, config: dict[str, Any]) -> bool:
        """Whether a library, not the genome's own operators, makes the genomes of a run of the
        resolved `config` (then the genome operators' keys are not read)."""
        return False

    @classmethod
    def population_varies(cls, config: dict[str, Any]) -> bool:
        """Whether a run's population changes from generation to generation (its curves are then
        drawn against evaluations)."""
        return False

    # -- what the runner calls --------------------------------------------------------------------
    def start(self, problem: Problem, params: EvolutionParams,
              rng: np.random.Generator) -> Asked:
        raise NotImplementedError

    def ask(self, problem: Problem, params: EvolutionParams, state: State) -> Asked:
        raise NotImplementedError

    def tell(self, problem: Problem, params: EvolutionParams, asked: Any, fitness: Any,
             success: Any = None, extra: dict[str, np.ndarray] | None = None
             ) -> tuple[State, Record]:
        raise NotImplementedError

    def to_checkpoint(self, problem: Problem, state: State) -> dict[str, Any]:
        raise NotImplementedError

    def from_checkpoint(self, problem: Problem, checkpoint: dict[str, Any]) -> State:
        raise NotImplementedError

    def init(self, problem: Problem, params: EvolutionParams, rng: np.random.Generator,
             chunks: ChunkMap | None = None) -> tuple[State, Record]:
        asked = self.start(problem, params, rng)
        return self.tell(problem, params, asked, *self.evaluate_asked(problem, asked, chunks))

    def step(self, problem: Problem, params: EvolutionParams, state: State,
             chunks: ChunkMap | None = None) -> tuple[State, Record]:
        asked = self.ask(problem, params, state)
        return self.tell(problem, params, asked, *self.evaluate_asked(problem, asked, chunks))

    @staticmethod
    def evaluate_asked(problem: Problem, asked: Asked, chunks: ChunkMap | None = None
                       ) -> Scores:
        if len(asked) == 0:
            return np.zeros(0), np.zeros(0, bool), {}
        return evaluate(problem, asked.pop, asked.generation, asked.seed, chunks)

    def final_summary(self, problem: Problem, params: EvolutionParams, state: State
                      ) -> dict[str, Any]:
        from evorobo.evolve.selection import elite_indices

        maximize = direction(problem, params)
        fit = state.fitness
        order = elite_indices(fit, min(params.top_k, len(fit)), maximize)
        top = [{"fitness": float(fit[i]), "genome": problem.space.to_json(state.pop, i),
                "text": problem.genome_text(state.pop, i)} for i in order]
        return {"best_fitness": state.best_fitness,
                "first_success_generation": state.first_success,
                "generations_run": state.generation + 1, "evaluations": state.evaluations,
                "best_genome": state.best_genome, "best_text": state.best_text, "top": top,
                "non_finite": state.non_finite}

    def store_rows(self, problem: Problem, params: EvolutionParams, state: State
                   ) -> dict[str, Any]:
        return {}

    def check(self, problem: Problem, params: EvolutionParams) -> None:
        """Checks against the task's Problem before anything runs (UserError)."""

    def _checkpoint(self, problem: Problem, state: StrategyState, version: int | None = None
                    ) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
        """(meta, arrays) that every strategy's checkpoint holds: `base_meta`'s fields (at the
        class's `VERSION`), and the genomes of `state.pop` (`pop.*`) with their scores and
        successes."""
        version = self.VERSION if version is None else version
        arrays = {f"pop.{k}": v for k, v in problem.space.to_arrays(state.pop).items()}
        assert state.fitness is not None and state.success is not None  # (a scored state)
        arrays["fitness"] = state.fitness.copy()
        arrays["success"] = state.success.copy()
        return base_meta(state, version, self.name), arrays

    def _restored(self, problem: Problem, checkpoint: dict[str, Any], version: int | None = None
                  ) -> StrategyState:
        """The state `_checkpoint` wrote (`base_state`, with `pop`, `fitness`, `success`); the
        strategy fills its own `data`."""
        version = self.VERSION if version is None else version
        meta, arrays = checkpoint["meta"], checkpoint["arrays"]
        state = base_state(meta, version, self.name)
        state.pop = problem.space.from_arrays(
            {k[4:]: v for k, v in arrays.items() if k.startswith("pop.")})
        state.fitness = np.asarray(arrays["fitness"], np.float64)
        state.success = np.asarray(arrays["success"], bool)
        return state


# -- live objects of libraries whose state is rebuilt by replay (pycma, pyribs' emitters) -------
class Handle:
    """The live library object of a run's states (`obj`, with `told`: generations told), or
    None once another state resumed it (the old state then replays if used again)."""

    def __init__(self, obj: Any = None) -> None:
        self.obj = obj


_LIVE: dict[str, Handle] = {}
LIVE_MAX = 64


def told_key(digest: str, parts: Sequence[np.ndarray]) -> str:
    """A digest of a run's history (arrays): the key of its live object."""
    import hashlib

    h = hashlib.sha256(digest.encode())
    for p in parts:
        a = np.ascontiguousarray(p)
        h.update(str(a.shape).encode())
        h.update(a.tobytes())
    return h.hexdigest()


def live_put(key: str, handle: Handle, told: int) -> None:
    """Keep a run's live object for a resume in this process (at its checkpoint)."""
    if handle.obj is not None and handle.obj.told == told:
        _LIVE.pop(key, None)
        _LIVE[key] = handle
        while len(_LIVE) > LIVE_MAX:
            _LIVE.pop(next(iter(_LIVE)))


def live_take(key: str, told: int) -> Any:
    """The live object of exactly this history (taken from the state that had it), or None
    (always None, and nothing taken, while `peeking`)."""
    if _PEEKING.get():
        return None
    handle = _LIVE.pop(key, None)
    if handle is None or handle.obj is None or handle.obj.told != told:
        return None
    obj, handle.obj = handle.obj, None
    return obj


def clear_live() -> None:
    """Forget every live object (tests: resume by replay)."""
    _LIVE.clear()


class Replayed(Strategy):
    """A strategy that drives a library object only pickle could store (pycma's ES, pyribs'
    scheduler). `data["told"]` lists the float64 arrays told to it, one a generation, and
    `data["handle"]` holds it live; a checkpoint stores the told arrays (`told`, `told_counts`)
    and a resume replays them, unless this process kept the live object of exactly that history
    (keyed by a digest of the config's `strategy`, `genome` and `evolution` tables and the
    arrays of `_history`)."""

    def __init__(self, cfg: Any, config: dict[str, Any] | None = None) -> None:
        self.cfg = cfg
        self.digest = hashlib.sha256(json.dumps(
            [config.get(k) for k in ("strategy", "genome", "evolution")] if config else repr(cfg),
            sort_keys=True, default=str).encode()).hexdigest()[:16]

    def _history(self, d: dict[str, Any]) -> list[np.ndarray]:
        """The arrays that fix the live object's state (with what it was told)."""
        raise NotImplementedError

    def _put_told(self, d: dict[str, Any], arrays: dict[str, np.ndarray],
                  empty: np.ndarray) -> None:
        """Store what was told in `arrays` (`empty`: `told` when nothing was) and keep the live
        object for a resume in this process."""
        told = d["told"]
        arrays["told"] = np.concatenate(told) if told else empty
        arrays["told_counts"] = np.array([len(t) for t in told], np.int64)
        live_put(told_key(self.digest, self._history(d)), d["handle"], len(told))

    @staticmethod
    def _told(arrays: dict[str, np.ndarray]) -> list[np.ndarray]:
        """The told arrays `_put_told` stored, one a generation."""
        counts = np.asarray(arrays["told_counts"], np.int64)
        flat = np.asarray(arrays["told"], np.float64)
        return np.split(flat, np.cumsum(counts)[:-1]) if len(counts) else []

    @staticmethod
    def _same_version(what: str, lib: ModuleType, stored: str, why: str = "") -> None:
        """Refuse (UserError) to resume a checkpoint that version `stored` of the library `lib`
        (a module) wrote under another installed version (`why`: what the difference risks)."""
        name, installed = lib.__name__, lib.__version__
        if stored != installed:
            raise UserError(f"this {what} run was checkpointed with {name} {stored}; {name} "
                            f"{installed} is installed{why}: install {name}=={stored}")

    def _live_handle(self, d: dict[str, Any]) -> Handle:
        """The live object kept for exactly `d`'s history (`_put_told`), or an empty handle."""
        return Handle(live_take(told_key(self.digest, self._history(d)), len(d["told"])))
