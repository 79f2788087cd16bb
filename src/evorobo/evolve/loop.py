"""The generational loop with explicit, checkpointable state, split into ask and tell.

    asked = start(problem, params, rng)                 # generation 0: the initial population
    while True:
        fit, ok, extra = evaluate(problem, asked.pop, asked.generation, asked.seed)
        state, record = tell(problem, params, asked, fit, ok)
        if state.finished:
            break
        asked = ask(problem, params, state)             # the next generation's new genomes

`init` (start + evaluate + tell) and `step` (ask + evaluate + tell) do the same in one call. Ask
makes the offspring and returns only the genomes whose score is not known yet (with a
deterministic task, copies and unchanged children keep their parent's score); tell takes their
scores, applies the replacement scheme and returns the new state and the generation's record.

Generation 0 is the initial population; `generations = 51` evaluates generations 0..50 (Koza).
Each generation draws, in this order from the run's Generator: the selection, the variation
(operator choice, then one kernel seed; then a user's own operators), and one evaluation seed,
all in `ask`; `tell` draws nothing. The Generator's state is part of the checkpoint, so a
resumed run continues bit for bit, and a generation asked again after a resume is the same.

Replacement (`evolution.replacement`), with mu = `population` and lambda = `offspring`:
generational (lambda = mu children replace the parents, the `elitism` best parents kept),
plus ((mu + lambda): the best mu of parents and children, ties to the earlier, parents first),
comma ((mu, lambda), lambda >= mu: the best mu children) and steady-state (lambda children,
default 1, replace the lambda worst parents, ties to the earlier). Survivors keep their order
(parents, then children); a steady-state child takes the place of the parent it replaces.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from evorobo.errors import UserError
from evorobo.evolve import operators
from evorobo.evolve.evaluation import EvaluationError, evaluate
from evorobo.evolve.kernels import generation_stats
from evorobo.evolve.params import (  # noqa: F401  (the loop's public names)
    NON_FINITE,
    REPLACEMENTS,
    STRATEGIES,
    EvolutionParams,
)
from evorobo.evolve.problem import Problem
from evorobo.evolve.selection import SELECTIONS, elite_indices, select
from evorobo.genomes.rand import draw_seed
from evorobo.genomes.space import OP_COPY, OP_CROSS, OP_MUTATE, draw_ops

if TYPE_CHECKING:
    from evorobo.evolve.evaluation import ChunkMap, Scores
    from evorobo.genomes.space import GenomeSpace, Population

Record = dict[str, Any]
"""A generation's record: generation, best, mean, median, worst, mean_size, success,
successes, evaluations, non_finite, best_genome, best_text (and a strategy's `metrics`)."""

CHECKPOINT_VERSION = 1

@dataclass
class RunState:
    """Everything a run carries from one generation to the next (the checkpoint holds all of
    it)."""
    pop: object
    fitness: np.ndarray
    success: np.ndarray
    generation: int  # of `pop`, already evaluated
    evaluations: int
    best_fitness: float  # best ever seen in the run
    best_genome: object
    best_text: str
    first_success: int | None
    finished: bool
    rng: np.random.Generator
    non_finite: int = 0  # scores that were NaN or infinite, over the run
    stops: dict[str, Any] | None = None  # evolution's stops in progress (evorobo.evolve.stops)


@dataclass
class Asked:
    """A generation asked for: `pop`, the genomes that need a score (a population of the
    genome space), `generation` and `seed` (the evaluation seed: a noisy evaluator draws its
    noise from it). The rest is what `tell` needs to finish the generation."""

    generation: int
    pop: object
    seed: int
    offspring: object = None  # all children (pop is offspring[todo])
    todo: np.ndarray | None = None  # positions of pop's genomes in offspring; None: all
    known_fit: np.ndarray | None = None  # the others' scores (from their parents)
    known_ok: np.ndarray | None = None
    parent: Any = None  # the state asked from: a RunState (a strategy: its own state)
    rng: np.random.Generator | None = field(default=None, repr=False)
    inferred: int = 0  # children scored as their parent by inference (counted as evaluations)

    def __len__(self) -> int:
        return len(self.todo) if self.todo is not None else _size(self.offspring)


def _size(pop: Population) -> int:
    return len(pop)


def _better(a: float, b: float, maximize: bool) -> bool:
    if np.isnan(b):
        return not np.isnan(a)
    return a > b if maximize else a < b


def summarise(problem: Problem, params: EvolutionParams, pop: Population, fit: np.ndarray,
              ok: np.ndarray, generation: int, evaluations: int, prev: Any, maximize: bool,
              non_finite: int = 0, done: bool = False) -> tuple[Record, dict[str, Any]]:
    """A generation's record and the run's progress after it (`prev`: the state before, None
    at generation 0; any strategy's state with `best_fitness`, `best_genome`, `best_text`,
    `first_success`, `non_finite`). `done`: the strategy itself has finished. Returns
    (record, progress), progress holding best_fitness, best_genome, best_text (the best ever),
    first_success, finished and non_finite (the run's total)."""
    space = problem.space
    b, best, mean, median, worst, mean_size = generation_stats(fit, maximize, space.sizes(pop))
    b = int(b)
    best_genome = space.to_json(pop, b)
    best_text = problem.genome_text(pop, b)
    n_ok = int(np.count_nonzero(ok))
    first = prev.first_success if prev is not None else None
    if n_ok and first is None:
        first = generation
    if prev is None or _better(float(fit[b]), prev.best_fitness, maximize):
        bf, bg, bt = float(fit[b]), best_genome, best_text
    else:
        bf, bg, bt = prev.best_fitness, prev.best_genome, prev.best_text
    finished = (done or generation >= params.generations - 1
                or (params.stop_at_success and n_ok > 0))
    record = {
        "generation": generation,
        "best": float(best),
        "mean": float(mean),
        "median": float(median),
        "worst": float(worst),
        "mean_size": float(mean_size),
        "success": n_ok > 0,
        "successes": n_ok,
        "evaluations": evaluations,  # cumulative evaluator calls (reused scores not counted)
        "non_finite": non_finite,  # this generation's NaN or infinite scores
        "best_genome": best_genome,
        "best_text": best_text,
    }
    progress = {"best_fitness": bf, "best_genome": bg, "best_text": bt, "first_success": first,
                "finished": finished,
                "non_finite": (prev.non_finite if prev is not None else 0) + non_finite}
    return record, progress


def _after_eval(problem: Problem, params: EvolutionParams, pop: Population, fit: np.ndarray,
                ok: np.ndarray, generation: int, evaluations: int, prev: RunState | None,
                rng: np.random.Generator, maximize: bool, non_finite: int = 0
                ) -> tuple[RunState, Record]:
    record, g = summarise(problem, params, pop, fit, ok, generation, evaluations, prev,
                          maximize, non_finite)
    state = RunState(pop, fit, ok, generation, evaluations, g["best_fitness"], g["best_genome"],
                     g["best_text"], g["first_success"], g["finished"], rng, g["non_finite"])
    return state, record


def direction(problem: Problem, params: EvolutionParams) -> bool:
    """True when fitness is maximised: `evolution.maximize` where the config sets it, else the
    problem's own direction."""
    return problem.maximize if params.maximize is None else params.maximize


# -- ask -----------------------------------------------------------------------------------------
def start(problem: Problem, params: EvolutionParams, rng: np.random.Generator) -> Asked:
    """Generation 0: the initial population, all of it to be scored."""
    pop = problem.space.init_population(params.population, rng)
    return Asked(0, pop, draw_seed(rng), offspring=pop, rng=rng)


def ask(problem: Problem, params: EvolutionParams, state: RunState) -> Asked:
    """The next generation: select, vary, and return the children whose score is unknown."""
    if state.finished:
        raise ValueError("the run is finished")
    maximize = direction(problem, params)
    space, rng = problem.space, state.rng
    n = params.lam
    idx = _select(state.fitness, n, params, maximize, rng, problem)
    kids, unchanged, ops = vary(problem, params, state.pop, idx, rng)
    # Scores already known: copies of parents (and elites), when the task is deterministic. A
    # space may also flag children that came out identical to their parent (`unchanged`), or
    # that differ only where their parent's evaluation did not go (`inherits`, e.g. GP code an
    # ant never ran): they score as their parent too, and count as evaluations (new genomes).
    known = ops == OP_COPY
    if unchanged is not None:
        known = known | unchanged
    inherits = getattr(kids, "inherits", None)  # optional (genomes.space.VariedPopulation)
    if params.variation == "and":  # flags of the mutation step, relative to the crossed kids
        inherits = None
    inferred = np.zeros(n, bool) if inherits is None else inherits & ~known
    known = known | inferred
    known_fit, known_ok = state.fitness[idx], state.success[idx]
    if params.elitism:
        e = params.elitism
        elites = elite_indices(state.fitness, e, maximize)
        kids = space.concat([space.take(state.pop, elites), space.take(kids, np.arange(n - e))])
        known = np.concatenate([np.ones(e, bool), known[: n - e]])
        inferred = np.concatenate([np.zeros(e, bool), inferred[: n - e]])
        known_fit = np.concatenate([state.fitness[elites], known_fit[: n - e]])
        known_ok = np.concatenate([state.success[elites], known_ok[: n - e]])
    g = state.generation + 1
    seed = draw_seed(rng)
    if problem.deterministic and known.any():
        todo = np.flatnonzero(~known)
        return Asked(g, space.take(kids, todo), seed, kids, todo, known_fit, known_ok, state,
                     rng, int(np.count_nonzero(inferred)))
    return Asked(g, kids, seed, kids, None, None, None, state, rng)


def _select(fit: np.ndarray, n: int, params: EvolutionParams, maximize: bool,
            rng: np.random.Generator, problem: Problem) -> np.ndarray:
    if params.selection in SELECTIONS:
        return select(fit, n, params, maximize, rng, best=problem.best_fitness)
    fn = operators.check("selection", params.selection)
    clean = np.where(np.isfinite(fit), fit, np.nan)
    idx = np.asarray(fn(clean.copy(), int(n), bool(maximize), rng))
    if idx.shape != (n,) or not np.issubdtype(idx.dtype, np.integer) or (
            n and (idx.min() < 0 or idx.max() >= len(fit))):
        raise UserError(f"evolution.selection: {params.selection!r} must return {n} integer "
                        f"indices in 0..{len(fit) - 1}; found {_shape_of(idx)}")
    return idx.astype(np.int64)


def _shape_of(a: np.ndarray) -> str:
    if a.dtype.kind not in "iu":
        return f"dtype {a.dtype}"
    if a.ndim != 1:
        return f"shape {a.shape}"
    if len(a) and (a.min() < 0):
        return f"index {int(a.min())}"
    return f"{len(a)} values (largest {int(a.max()) if len(a) else '-'})"


def vary(problem: Problem, params: EvolutionParams, pop: Population, idx: np.ndarray,
         rng: np.random.Generator) -> tuple[Population, np.ndarray | None, np.ndarray]:
    """(children, unchanged or None, ops) of the parents pop[idx] by `evolution.variation`:
    "or", each child by one operator (`draw_ops`); "and" (DEAP's varAnd), pairs cross with
    probability `crossover`, then every child mutates with probability `mutation`. `ops`:
    OP_COPY for a child that no operator touched (its parent's score is known)."""
    n = len(idx)
    if params.variation != "and":
        ops = draw_ops(n, rng, params.crossover, min(params.mutation, 1.0 - params.crossover))
        kids, unchanged = _vary(problem, params, pop, idx, ops, rng)
        return kids, unchanged, ops
    cross = np.zeros(n, np.int8)
    pair = rng.random(n // 2) < params.crossover
    cross[: 2 * (n // 2)].reshape(-1, 2)[pair] = OP_CROSS
    mut = np.where(rng.random(n) < params.mutation, OP_MUTATE, OP_COPY).astype(np.int8)
    crossed, same1 = _vary(problem, params, pop, idx, cross, rng)
    kids, same2 = _vary(problem, params, crossed, np.arange(n), mut, rng)
    same = ((cross != OP_CROSS) | (same1 if same1 is not None else False)) & (
        (mut != OP_MUTATE) | (same2 if same2 is not None else False))
    return kids, same, np.where(mut == OP_MUTATE, OP_MUTATE, cross).astype(np.int8)


def _vary(problem: Problem, params: EvolutionParams, pop: Population, idx: np.ndarray,
          ops: np.ndarray, rng: np.random.Generator) -> tuple[Population, np.ndarray | None]:
    """Children of pop[idx] by ops, and which came out identical to their parent (or None)."""
    space = problem.space
    user = np.zeros(len(ops), bool)
    if params.crossover_op:
        user |= ops == OP_CROSS
    if params.mutation_op:
        user |= ops == OP_MUTATE
    builtin = np.where(user, OP_COPY, ops).astype(np.int8) if user.any() else ops
    vary_selected = getattr(space, "vary_selected", None)  # optional (space.OptionalSpace)
    if vary_selected is not None:  # same result as vary_ops(take(...)), without the copy
        kids = vary_selected(pop, idx, builtin, rng)
    else:
        kids = space.vary_ops(space.take(pop, idx), builtin, rng)
    unchanged = getattr(kids, "unchanged", None)  # optional (space.VariedPopulation)
    if not user.any():
        return kids, unchanged
    return _vary_user(problem, params, pop, idx, ops, user, kids, unchanged, rng)


def _vary_user(problem: Problem, params: EvolutionParams, pop: Population, idx: np.ndarray,
               ops: np.ndarray, user: np.ndarray, kids: Population,
               unchanged: np.ndarray | None, rng: np.random.Generator
               ) -> tuple[Population, np.ndarray | None]:
    """Replace the children that a user's own operator makes, in order of their position (a
    crossover pair, then a mutant, ...; an unpaired crossover stays the copy it is)."""
    space = problem.space
    made, rows = [], []
    i, n = 0, len(ops)
    while i < n:
        if not user[i]:
            i += 1
            continue
        a = _genome_in(space, pop, int(idx[i]))
        if ops[i] == OP_MUTATE:
            out = operators.check("mutation_op", params.mutation_op)(a, rng)
            made.append(_genome_out(space, out, "mutation_op", params.mutation_op))
            rows.append(i)
        elif i + 1 < n and ops[i + 1] == OP_CROSS:
            b = _genome_in(space, pop, int(idx[i + 1]))
            out = operators.check("crossover_op", params.crossover_op)(a, b, rng)
            try:
                c1, c2 = out
            except (TypeError, ValueError):
                raise UserError(f"evolution.crossover_op: {params.crossover_op!r} must return "
                                f"two genomes, found {type(out).__name__}") from None
            made += [_genome_out(space, c1, "crossover_op", params.crossover_op),
                     _genome_out(space, c2, "crossover_op", params.crossover_op)]
            rows += [i, i + 1]
            i += 1
        i += 1
    if not rows:
        return kids, unchanged
    order = np.arange(n)
    order[rows] = n + np.arange(len(rows))
    merged = space.take(space.concat([kids, *made]), order)
    unchanged = np.zeros(n, bool) if unchanged is None else unchanged.copy()
    unchanged[rows] = False
    return merged, unchanged


def _genome_in(space: GenomeSpace, pop: Population, i: int) -> Any:
    obj = space.to_json(pop, i)
    if isinstance(obj, list):  # a vector genome: a float64 array
        return np.asarray(obj, np.float64)
    return obj


def _genome_out(space: GenomeSpace, obj: Any, key: str, path: str) -> Population:
    if isinstance(obj, np.ndarray):
        obj = obj.tolist()
    try:
        return space.from_json(obj)
    except UserError as exc:
        raise UserError(f"evolution.{key}: {path!r} returned a bad genome ({exc})") from None
    except Exception as exc:
        raise UserError(f"evolution.{key}: {path!r} returned a bad genome "
                        f"({type(exc).__name__}: {exc})") from None


# -- tell ----------------------------------------------------------------------------------------
def clean_scores(problem: Problem, params: EvolutionParams, asked: Asked, fitness: ArrayLike,
                 success: ArrayLike | None) -> tuple[np.ndarray, np.ndarray, int]:
    """(fit, ok, n_bad): the task's outcome for `asked.pop`, shapes checked, NaN and +-inf
    handled by `evolution.non_finite` ("worst": stored as missing, ranked below every score;
    "error": an EvaluationError naming the genome). Every strategy's tell starts here."""
    fit, ok = problem.outcome(fitness, success)
    m = problem.space.size(asked.pop)
    if fit.shape != (m,) or ok.shape != (m,):
        raise UserError(f"tell: expected {m} scores (and success flags) for generation "
                        f"{asked.generation}, found shapes {fit.shape} and {ok.shape}")
    bad = ~np.isfinite(fit)
    n_bad = int(np.count_nonzero(bad))
    if n_bad:
        if params.non_finite == "error":
            i = int(np.argmax(bad))
            raise EvaluationError(f"the fitness is {fit[i]} (evolution.non_finite = \"error\")",
                                  asked.generation, problem.genome_text(asked.pop, i))
        fit = np.where(bad, np.nan, fit)
    return fit, ok, n_bad


def tell(problem: Problem, params: EvolutionParams, asked: Asked, fitness: ArrayLike,
         success: ArrayLike | None = None, extra: dict[str, np.ndarray] | None = None
         ) -> tuple[RunState, Record]:
    """The scores of `asked.pop` -> (the new state, the generation's record)."""
    maximize = direction(problem, params)
    space = problem.space
    fit, ok, n_bad = clean_scores(problem, params, asked, fitness, success)
    m = len(fit)  # the genomes scored this generation
    kids = asked.offspring
    absorb = getattr(space, "absorb", None)  # optional (genomes.space.OptionalSpace)
    if extra and absorb is not None:  # by-products of evaluation a space keeps (GP marks)
        absorb(kids, asked.todo, extra)
    if asked.todo is not None:
        assert asked.known_fit is not None and asked.known_ok is not None  # (ask: with todo)
        full_fit, full_ok = asked.known_fit.copy(), asked.known_ok.copy()
        full_fit[asked.todo], full_ok[asked.todo] = fit, ok
        fit, ok = full_fit, full_ok
    if problem.observe is not None:
        problem.observe(kids, fit)
    prev = asked.parent
    evaluations = (prev.evaluations if prev is not None else 0) + m + asked.inferred
    pop = kids
    if prev is not None and params.replacement != "generational":
        pop, fit, ok = _replace(space, params, prev, kids, fit, ok, maximize)
    assert asked.rng is not None  # (start and ask give it)
    return _after_eval(problem, params, pop, fit, ok, asked.generation, evaluations, prev,
                       asked.rng, maximize, n_bad)


def _replace(space: GenomeSpace, params: EvolutionParams, prev: RunState, kids: Population,
             fit: np.ndarray, ok: np.ndarray, maximize: bool
             ) -> tuple[Population, np.ndarray, np.ndarray]:
    """Survivors of (mu + lambda), (mu, lambda) or steady-state replacement."""
    from evorobo.evolve.selection import rank_key

    mu = params.population
    if params.replacement == "comma":
        keep = np.sort(np.argsort(-rank_key(fit, maximize), kind="stable")[:mu])
        return space.take(kids, keep), fit[keep], ok[keep]
    union = space.concat([prev.pop, kids])
    ufit = np.concatenate([prev.fitness, fit])
    uok = np.concatenate([prev.success, ok])
    if params.replacement == "plus":
        keep = np.sort(np.argsort(-rank_key(ufit, maximize), kind="stable")[:mu])
    else:  # steady-state: child j takes the place of the j-th worst parent
        lam = len(fit)
        worst = np.argsort(rank_key(prev.fitness, maximize), kind="stable")[:lam]
        keep = np.arange(mu)
        keep[worst] = mu + np.arange(lam)
    return space.take(union, keep), ufit[keep], uok[keep]


# -- ask + evaluate + tell ------------------------------------------------------------------------
def init(problem: Problem, params: EvolutionParams, rng: np.random.Generator,
         chunks: ChunkMap | None = None) -> tuple[RunState, Record]:
    """Generation 0 in one call: start, evaluate and tell. Returns (state, record)."""
    asked = start(problem, params, rng)
    return tell(problem, params, asked, *evaluate_asked(problem, asked, chunks))


def step(problem: Problem, params: EvolutionParams, state: RunState,
         chunks: ChunkMap | None = None) -> tuple[RunState, Record]:
    """One generation in one call: ask, evaluate and tell. Returns (state, record)."""
    asked = ask(problem, params, state)
    return tell(problem, params, asked, *evaluate_asked(problem, asked, chunks))


def evaluate_asked(problem: Problem, asked: Asked, chunks: ChunkMap | None = None) -> Scores:
    """(fitness, success, extra) of an asked generation (nothing to score: empty arrays)."""
    if len(asked) == 0:
        return np.zeros(0), np.zeros(0, bool), {}
    return evaluate(problem, asked.pop, asked.generation, asked.seed, chunks)


def final_summary(problem: Problem, params: EvolutionParams, state: RunState
                  ) -> dict[str, Any]:
    """A finished (or stopped) run's result: best ever, first success, generations, evaluations and
    the `top_k` best of the last population."""
    maximize = direction(problem, params)
    order = elite_indices(state.fitness, min(params.top_k, len(state.fitness)), maximize)
    top = [{"fitness": float(state.fitness[i]), "genome": problem.space.to_json(state.pop, i),
            "text": problem.genome_text(state.pop, i)} for i in order]
    return {
        "best_fitness": state.best_fitness,
        "first_success_generation": state.first_success,
        "generations_run": state.generation + 1,
        "evaluations": state.evaluations,
        "best_genome": state.best_genome,
        "best_text": state.best_text,
        "top": top,
        "non_finite": state.non_finite,
    }


# -- checkpoints ----------------------------------------------------------------------------------
def to_checkpoint(problem: Problem, state: RunState, version: int | None = None
                  ) -> dict[str, Any]:
    """A run's state as {"meta": JSON, "arrays": numpy arrays} (the population, scores and the
    Generator's state; no pickle). `version`: the checkpoint version it carries (default
    `CHECKPOINT_VERSION`; the GA strategy class passes its own `VERSION`)."""
    version = CHECKPOINT_VERSION if version is None else version
    arrays = {f"pop.{k}": v for k, v in problem.space.to_arrays(state.pop).items()}
    arrays["fitness"] = state.fitness.copy()
    arrays["success"] = state.success.copy()
    meta = {
        "version": version,
        "generation": state.generation,
        "evaluations": state.evaluations,
        "best_fitness": state.best_fitness,
        "best_genome": state.best_genome,
        "best_text": state.best_text,
        "first_success": state.first_success,
        "finished": state.finished,
        "rng": state.rng.bit_generator.state,
    }
    if state.non_finite:  # only then: checkpoints of runs without any stay as they were
        meta["non_finite"] = state.non_finite
    if state.stops:  # likewise: only with a stop of evolution's (evorobo.evolve.stops)
        meta["stops"] = state.stops
    return {"meta": meta, "arrays": arrays}


def from_checkpoint(problem: Problem, checkpoint: dict[str, Any], version: int | None = None
                    ) -> RunState:
    """The `RunState` of a checkpoint made by `to_checkpoint`; another version than `version`
    (default `CHECKPOINT_VERSION`) is a `UserError`."""
    version = CHECKPOINT_VERSION if version is None else version
    meta, arrays = checkpoint["meta"], checkpoint["arrays"]
    if meta.get("version") != version:
        raise UserError(f"checkpoint version {meta.get('version')!r} is not supported "
                        f"(expected {version})")
    rs = meta["rng"]
    bitgen = getattr(np.random, rs["bit_generator"])()
    bitgen.state = rs
    pop = problem.space.from_arrays({k[4:]: v for k, v in arrays.items() if k.startswith("pop.")})
    return RunState(
        pop=pop,
        fitness=np.asarray(arrays["fitness"], np.float64),
        success=np.asarray(arrays["success"], bool),
        generation=int(meta["generation"]),
        evaluations=int(meta["evaluations"]),
        best_fitness=float(meta["best_fitness"]),
        best_genome=meta["best_genome"],
        best_text=meta["best_text"],
        first_success=meta["first_success"],
        finished=bool(meta["finished"]),
        rng=np.random.Generator(bitgen),
        non_finite=int(meta.get("non_finite", 0)),
        stops=meta.get("stops"),
    )
