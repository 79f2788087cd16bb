"""NSGA-II (`evolution.strategy = "nsga2"`, Deb et al. 2002): several objectives per genome.

Each generation picks `population` parents by binary tournament on (front, crowding distance),
varies them with the genome's own operators (`evolution.crossover`, `.mutation`, or your own
`crossover_op` / `mutation_op`, as the GA does), scores the children, and keeps the best
`population` of parents and children: whole non-dominated fronts first, the last one cut by
crowding distance (largest first). Survivors keep their order (parents first). Any genome kind.

Objectives are names (`strategy.objectives`): "fitness" is the task's score; any other is a
number per genome that the task's evaluator returns beside it (`Evaluation.extra[name]`) or a
`Problem.measures[name]`, each maximised or minimised (`strategy.senses`). The hypervolume of the
population's first front is recorded every generation, against `strategy.reference` (each
run's generation-0 worst values when not given: then runs are not comparable; give it). A
reference so large that the hypervolume would overflow a float is refused; a hypervolume that
overflows all the same (objectives near 1e308) is stored as missing, as is the best of an
objective NaN for every genome of the front (NaN objectives rank last).

Sorting and crowding are our own (`evorobo.evolve.strategies.pareto`, 100 lines, checked
against DEAP's `selNSGA2` and its hypervolume in the tests), not pymoo's: pymoo would bring a
dozen dependencies, compiled ones among them, for these few lines.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from evorobo.config import param
from evorobo.errors import UserError
from evorobo.evolve.loop import clean_scores
from evorobo.evolve.strategies import pareto
from evorobo.evolve.strategies.base import (
    SELECTION_KEYS,
    Measure,
    Strategy,
    StrategyAsked,
    advance,
    measure_values,
)
from evorobo.genomes.rand import draw_seed

if TYPE_CHECKING:
    from evorobo.evolve.params import EvolutionParams
    from evorobo.evolve.problem import Problem
    from evorobo.evolve.strategies.base import Record, StrategyState

SENSES = ("max", "min")


@dataclass(frozen=True)
class NSGA2Config:
    """`[strategy]` keys of `evolution.strategy = "nsga2"`."""

    objectives: tuple[str, ...] = param((), help="two or more names: \"fitness\" (the task's "
                                                 "score) or measures the task returns")
    senses: tuple[str, ...] = param((), help="\"max\" or \"min\" for each objective")
    reference: tuple[float, ...] = param((), help="the hypervolume's reference point, one "
                                                  "value per objective (none: each run's "
                                                  "generation-0 worst)")

    def uses_variation(self, genome_kind: str | None) -> bool:
        """NSGA-II makes its children with the genome's variation (`[evolution]`'s crossover,
        mutation and operators)."""
        return True

    def validate(self) -> None:
        k = len(self.objectives)
        if k < 2:
            raise UserError(f"strategy.objectives: NSGA-II needs two or more objectives; "
                            f"found {k}")
        if len(set(self.objectives)) != k:
            raise UserError("strategy.objectives: each objective once")
        if len(self.senses) != k:
            raise UserError(f"strategy.senses: {len(self.senses)} senses (\"max\" or \"min\") "
                            f"for {k} objectives")
        for s in self.senses:
            if s not in SENSES:
                raise UserError(f"strategy.senses: each \"max\" or \"min\"; found {s!r}")
        if self.reference and len(self.reference) != k:
            raise UserError(f"strategy.reference: {len(self.reference)} values for {k} "
                            f"objectives")
        if self.reference:
            ref = np.asarray(self.reference, np.float64)
            with np.errstate(over="ignore"):
                box = float(np.prod(np.maximum(1.0, 2.0 * np.abs(ref))))
            if not np.isfinite(ref).all() or not np.isfinite(box):
                raise UserError(f"strategy.reference: {list(self.reference)}: too large (the "
                                f"hypervolume against it would overflow a float: each value "
                                f"finite, the product of 2 |value| below 1.8e308)")


class NSGA2(Strategy):
    """NSGA-II (non-dominated sorting and crowding distance, `pareto`) over the task's objectives,
    behind ask/tell."""
    name = "nsga2"
    label = "NSGA-II"
    config_class = NSGA2Config
    VERSION = 1
    headlines = (Measure("final hypervolume", "hypervolume", "higher"),
                 Measure("front size", "front_size", None))
    table_headlines = ("final hypervolume",)
    status_metrics = ("hypervolume", "front_size")
    ignored_keys = SELECTION_KEYS  # parents by binary tournament on (front, crowding)
    best_is_fitness = False  # its objectives trade against each other: the largest hypervolume
    page = "evorobo.report.strategy_pages:nsga2_part"

    def __init__(self, cfg: NSGA2Config, config: dict | None = None):
        self.cfg = cfg

    @property
    def signs(self) -> np.ndarray:
        """-1 for a maximised objective, +1 for a minimised one (pareto minimises)."""
        return np.array([-1.0 if s == "max" else 1.0 for s in self.cfg.senses])

    def check(self, problem: Problem, params: EvolutionParams) -> None:
        if params.population < 2:
            raise UserError("evolution.population: NSGA-II needs at least 2")

    # -- ask and tell ---------------------------------------------------------------------------
    def start(self, problem: Problem, params: EvolutionParams,
              rng: np.random.Generator) -> StrategyAsked:
        pop = problem.space.init_population(params.population, rng)
        return StrategyAsked(0, pop, draw_seed(rng), offspring=pop, rng=rng)

    def ask(self, problem: Problem, params: EvolutionParams,
            state: StrategyState) -> StrategyAsked:
        from evorobo.evolve.loop import vary

        if state.finished:
            raise ValueError("the run is finished")
        rng, n = state.rng, params.population
        rank, crowd = state.data["rank"], state.data["crowd"]
        pairs = rng.integers(0, len(rank), size=(n, 2))
        a, b = pairs[:, 0], pairs[:, 1]
        a_wins = (rank[a] < rank[b]) | ((rank[a] == rank[b]) & (crowd[a] >= crowd[b]))
        idx = np.where(a_wins, a, b)
        kids, _, _ = vary(problem, params, state.pop, idx, rng)
        return StrategyAsked(state.generation + 1, kids, draw_seed(rng), offspring=kids,
                             parent=state, rng=rng)

    def objectives(self, problem: Problem, params: EvolutionParams, pop: Any, fit: np.ndarray,
                   extra: dict[str, np.ndarray] | None, generation: int) -> np.ndarray:
        names = self.cfg.objectives
        other = [o for o in names if o != "fitness"]
        vals = measure_values(problem, pop, extra, other, "strategy.objectives", generation)
        cols, j = [], 0
        for o in names:
            if o == "fitness":
                cols.append(fit)
            else:
                cols.append(vals[:, j])
                j += 1
        return np.stack(cols, axis=1)

    def tell(self, problem: Problem, params: EvolutionParams, asked: StrategyAsked,
             fitness: ArrayLike, success: ArrayLike | None = None,
             extra: dict[str, np.ndarray] | None = None) -> tuple[StrategyState, Record]:
        fit, ok, n_bad = clean_scores(problem, params, asked, fitness, success)
        obj = self.objectives(problem, params, asked.pop, fit, extra, asked.generation)
        prev = asked.parent
        space = problem.space
        sign = self.signs
        if prev is None:
            pop, pfit, pok, pobj = asked.pop, fit, ok, obj
            ref = (np.asarray(self.cfg.reference, float) * sign if self.cfg.reference
                   else _worst(obj * sign))
        else:
            union = space.concat([prev.pop, asked.pop])
            ufit = np.concatenate([prev.fitness, fit])
            uok = np.concatenate([prev.success, ok])
            uobj = np.concatenate([prev.data["objectives"], obj])
            keep = pareto.survivors(uobj * sign, params.population)
            pop, pfit, pok, pobj = space.take(union, keep), ufit[keep], uok[keep], uobj[keep]
            ref = prev.data["reference"]
        data, metrics = self._front_data(pobj, sign, ref)
        evaluations = (prev.evaluations if prev is not None else 0) + len(fit)
        assert asked.rng is not None  # (start and ask give it)
        return advance(problem, params, prev, pop, pfit, pok, asked.generation, evaluations,
                       asked.rng, n_bad, data=data, metrics=metrics)

    def _front_data(self, obj: np.ndarray, sign: np.ndarray, ref: np.ndarray
                    ) -> tuple[dict[str, np.ndarray], dict[str, float]]:
        g = obj * sign
        rank = pareto.ranks(g)
        crowd = np.zeros(len(g))
        for r in np.unique(rank):
            members = np.flatnonzero(rank == r)
            crowd[members] = pareto.crowding_distance(g[members])
        first = np.flatnonzero(rank == 0)
        with np.errstate(over="ignore", invalid="ignore"):  # too large for a float: missing
            hv = pareto.hypervolume(g[first], ref)
        metrics = {"hypervolume": hv if np.isfinite(hv) else np.nan, "front_size": len(first)}
        for k, name in enumerate(self.cfg.objectives):
            v = g[first, k]
            v = v[~np.isnan(v)]  # an objective NaN for every genome: its best is missing
            metrics[f"best_{name}"] = (v.min() if len(v) else np.nan) * sign[k]
        data = {"objectives": obj, "rank": rank, "crowd": crowd, "reference": ref}
        return data, metrics

    # -- what the store keeps ------------------------------------------------------------------
    def store_rows(self, problem: Problem, params: EvolutionParams, state: StrategyState
                   ) -> dict[str, Any]:
        d, fit = state.data, state.fitness
        assert fit is not None  # (a told state)
        first = np.flatnonzero(d["rank"] == 0)
        first = first[np.lexsort((first, d["objectives"][first, 0]))]
        rows = [{"objectives": [_num(v) for v in d["objectives"][i]],
                 "fitness": _num(fit[i]),
                 "genome": problem.space.to_json(state.pop, int(i)),
                 "text": problem.genome_text(state.pop, int(i))} for i in first]
        return {"front": {"objectives": list(self.cfg.objectives), "rows": rows,
                          "reference": [_num(v) for v in d["reference"] * self.signs]}}

    # -- checkpoints ----------------------------------------------------------------------------
    def to_checkpoint(self, problem: Problem, state: StrategyState) -> dict[str, Any]:
        meta, arrays = self._checkpoint(problem, state)
        arrays["objectives"] = state.data["objectives"].copy()
        arrays["reference"] = np.asarray(state.data["reference"], np.float64)
        return {"meta": meta, "arrays": arrays}

    def from_checkpoint(self, problem: Problem, checkpoint: dict[str, Any]) -> StrategyState:
        state = self._restored(problem, checkpoint)
        arrays = checkpoint["arrays"]
        obj = np.asarray(arrays["objectives"], np.float64)
        ref = np.asarray(arrays["reference"], np.float64)
        state.data, _ = self._front_data(obj, self.signs, ref)
        return state


def _worst(g: np.ndarray) -> np.ndarray:
    """The worst finite value of each (minimised) objective: a reference point."""
    out = np.empty(g.shape[1])
    for k in range(g.shape[1]):
        v = g[:, k][np.isfinite(g[:, k])]
        out[k] = v.max() if len(v) else 0.0
    return out


def _num(v: float) -> float | None:
    v = float(v)
    return None if not np.isfinite(v) else v
