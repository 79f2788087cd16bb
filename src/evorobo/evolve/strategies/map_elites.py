"""MAP-Elites and CMA-ME (`evolution.strategy = "map-elites"`, Mouret & Clune 2015; Fontaine et
al. 2020) through pyribs (`ribs`): an archive of the best genome found in each cell of a grid
over user-chosen descriptors.

The descriptor protocol: `strategy.descriptors` names one number per genome for each axis of
the grid, found like an NSGA-II objective: in what the task's evaluator returns beside the
score (`Evaluation.extra[name]`, float64[n]; a `function_task` returns a table
`{"fitness": f, "name": v}`), else in the task's `Problem.measures[name]` (computed from the
genome alone, with its range), else "fitness" (the score). The grid has `bins` cells per axis
over [`low`, `high`] (a measure's own range where the config gives none). A genome whose
descriptor falls outside it is an error (`outside = "error"`, the default: the grid is wrong),
or is put in the edge cell (`"clip"`) or left out (`"drop"`). A NaN or infinite descriptor
places a genome nowhere: an error under `outside = "error"` or `evolution.non_finite = "error"`,
else the genome is left out and counted with the NaN or infinite scores (`evorobo status`).

Emitters (`strategy.emitter`):
- "genome" (any genome kind; the default for non-vector genomes): parents drawn uniformly from
  the archive's elites (from the run's stream), varied by the genome's own operators with
  `evolution.crossover` / `.mutation` as the GA does; pyribs' `GridArchive` decides who enters;
- "gaussian" (MAP-Elites, the default for vectors), "iso-line" (Vassiliades & Mouret's
  line mutation) and "cma-me" (pyribs' `EvolutionStrategyEmitter`, two-stage improvement
  ranking: CMA-ME) and "cma-mae" (CMA-MAE, Fontaine & Nikolaidis 2023: the same emitter with
  improvement ranking on an archive whose thresholds rise by `learning_rate`, from
  `threshold_min`; the elites are kept in a second, ordinary archive, pyribs' result archive,
  which is what is stored, reported and counted): pyribs' emitters and `Scheduler` ask and
  tell; `strategy.emitters` of them
  share `evolution.population` solutions a generation. Their state (CMA-ME's covariance, the
  emitters' random streams) is rebuilt by replaying the told scores and descriptors, as for
  CMA-ES (`evorobo.evolve.strategies.cmaes`), since pyribs too serialises only by pickle.

The QD score is pyribs': the sum over elites of (objective - offset), objective = the score
(maximised tasks) or minus the score (minimised), offset = -`qd_worst` or `qd_worst`: the score
that counts as nothing. Each generation records coverage, the QD score, the elites, the best and
mean elite, and how many entered.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from evorobo.config import param
from evorobo.errors import UserError
from evorobo.evolve.loop import clean_scores, direction
from evorobo.evolve.strategies.archive import (
    _elites_in_cell_order,
    _rows_of,
    _Scheduler,
    _short,
    archive_metrics,
)
from evorobo.evolve.strategies.base import (
    SELECTION_KEYS,
    Handle,
    Measure,
    Replayed,
    StrategyAsked,
    advance,
    library,
    measure_values,
)
from evorobo.genomes.rand import draw_seed

if TYPE_CHECKING:
    from evorobo.evolve.params import EvolutionParams
    from evorobo.evolve.problem import Problem
    from evorobo.evolve.strategies.base import Record, StrategyState
    from evorobo.genomes.space import Population

EMITTERS = ("auto", "genome", "gaussian", "iso-line", "cma-me", "cma-mae")
LIBRARY = ("gaussian", "iso-line", "cma-me", "cma-mae")


_PYRIBS_CACHED: list[bool] = []


def _cache_pyribs_kernels() -> None:
    """Numba's disk cache for pyribs' CMA-ES helpers, which pyribs jits without it: each new
    process (a run worker, a Dask worker, a resumed command) compiled them again, seconds of
    CPU each. Where Numba finds no folder to cache in, they compile as before."""
    if _PYRIBS_CACHED:
        return
    _PYRIBS_CACHED.append(True)
    import importlib

    from numba.core.dispatcher import Dispatcher

    for name in ("_cma_es", "_sep_cma_es", "_lm_ma_es"):
        try:
            mod = importlib.import_module(f"ribs.emitters.opt.{name}")
        except ImportError:  # another pyribs: its own helpers, compiled as before
            continue
        classes = [c for c in vars(mod).values()
                   if isinstance(c, type) and c.__module__ == mod.__name__]
        for cls in classes:
            for attr in vars(cls).values():
                fn = getattr(attr, "__func__", attr)
                cache = getattr(fn, "_cache", None)  # Numba's NullCache: not cached
                if isinstance(fn, Dispatcher) and type(cache).__name__ == "NullCache":
                    try:
                        fn.enable_caching()
                    except RuntimeError:  # no folder to cache in: compiled in memory
                        pass


@dataclass(frozen=True)
class MapElitesConfig:
    """`[strategy]` keys of `evolution.strategy = "map-elites"`."""

    descriptors: tuple[str, ...] = param((), help="the measures (one per grid axis) that place "
                                                  "a genome in the archive")
    bins: tuple[int, ...] = param((), min=1, max=100_000, help="cells along each descriptor")
    low: tuple[float, ...] = param((), help="each descriptor's lower bound (none: the task's "
                                            "range for it)")
    high: tuple[float, ...] = param((), help="each descriptor's upper bound")
    outside: str = param("error", choices=("error", "clip", "drop"),
                         help="a descriptor outside [low, high]: an error, the edge cell, or "
                              "left out")
    emitter: str = param("auto", choices=EMITTERS,
                         help="genome: the genome's own variation; gaussian, iso-line, "
                              "cma-me, cma-mae: pyribs' emitters (vector genomes); auto: "
                              "gaussian for vectors, else genome")
    emitters: int = param(1, min=1, max=10_000, help="pyribs emitters sharing a generation")
    sigma: float = param(0.1, min=0.0, min_open=True,
                         help="gaussian and iso-line: mutation sd; cma-me, cma-mae: sigma0; "
                              "a share of each gene's range")
    line_sigma: float = param(0.2, min=0.0, help="iso-line: sd along the line between elites")
    qd_worst: float | None = param(None, help="the score counted as nothing in the QD score "
                                              "(none: 0 for a maximised task; required when "
                                              "minimised)")
    learning_rate: float = param(0.01, min=0.0, min_open=True, max=1.0, omit_default=True,
                                 help="cma-mae: the archive's learning rate (alpha; 1 is "
                                      "CMA-ME's archive)")
    threshold_min: float | None = param(None, omit_default=True,
                                        help="cma-mae: each cell's threshold at the start, a "
                                             "score (none: qd_worst, or 0 for a maximised task)")

    def uses_variation(self, genome_kind: str | None) -> bool:
        """Whether the emitter varies genomes with `[evolution]`'s crossover and mutation: the
        "genome" emitter ("auto": for genomes other than vectors)."""
        return self.emitter == "genome" or (self.emitter == "auto" and genome_kind != "vector")

    def variation_note(self, genome_kind: str | None) -> str:
        e = self.emitter if self.emitter != "auto" else (
            "gaussian" if genome_kind == "vector" else "genome")
        return f"with strategy.emitter \"{e}\""

    def validate(self) -> None:
        k = len(self.descriptors)
        if k < 1:
            raise UserError("strategy.descriptors: MAP-Elites needs one or more descriptor "
                            "names")
        if len(set(self.descriptors)) != k:
            raise UserError("strategy.descriptors: each descriptor once")
        if len(self.bins) != k:
            raise UserError(f"strategy.bins: {len(self.bins)} values for {k} descriptors")
        for key in ("low", "high"):
            v = getattr(self, key)
            if v and len(v) != k:
                raise UserError(f"strategy.{key}: {len(v)} values for {k} descriptors")
        if self.low and self.high:
            for name, lo, hi in zip(self.descriptors, self.low, self.high):
                if not lo < hi:
                    raise UserError(f"strategy.high: must be > strategy.low for {name!r}; "
                                    f"found [{lo}, {hi}]")


class MapElites(Replayed):
    """MAP-Elites or CMA-ME over the task's descriptors (pyribs' grid archive, emitters and
    scheduler), behind ask/tell."""
    name = "map-elites"
    label = "MAP-Elites"
    config_class = MapElitesConfig
    VERSION = 1
    headlines = (Measure("coverage", "coverage", "higher"),
                 Measure("QD score", "qd_score", "higher"),
                 Measure("best elite", "archive_best"))
    table_headlines = ("QD score", "coverage")
    status_metrics = ("coverage", "qd_score", "elites")
    ignored_keys = SELECTION_KEYS  # and OPERATOR_KEYS with pyribs' emitters
    page = "evorobo.report.archive_page:archive_part"
    config_note = (', and with `emitter = "genome"` (or `"auto"` for genomes other than vectors) '
                   "{variation}")

    @classmethod
    def uses_library_variation(cls, config: dict) -> bool:
        """pyribs' emitters make the genomes (not the "genome" emitter; "auto": on vectors)."""
        emitter = (config.get("strategy") or {}).get("emitter", "auto")
        if emitter == "auto":
            return (config.get("genome") or {}).get("kind") == "vector"
        return emitter != "genome"

    def __init__(self, cfg: MapElitesConfig, config: dict | None = None):
        from evorobo.config import section
        from evorobo.evolve.loop import EvolutionParams

        super().__init__(cfg, config)
        self._params = (section(EvolutionParams, config["evolution"], "evolution") if config
                        else EvolutionParams())

    # -- checks and set-up ----------------------------------------------------------------------
    def _vector(self, problem: Problem) -> bool:
        s = problem.space
        return hasattr(s, "low") and hasattr(s, "high") and hasattr(s, "dim")

    def emitter(self, problem: Problem) -> str:
        e = self.cfg.emitter
        if e == "auto":
            return "gaussian" if self._vector(problem) else "genome"
        return e

    def bounds(self, problem: Problem) -> tuple[np.ndarray, np.ndarray]:
        cached = getattr(self, "_bounds", None)
        if cached is not None and cached[0] is problem:
            return cached[1]
        out = self._find_bounds(problem)
        self._bounds = (problem, out)
        return out

    def _find_bounds(self, problem: Problem) -> tuple[np.ndarray, np.ndarray]:
        cfg = self.cfg
        lo, hi = [], []
        for k, name in enumerate(cfg.descriptors):
            m = problem.measures.get(name)
            a = cfg.low[k] if cfg.low else (m.low if m is not None else None)
            b = cfg.high[k] if cfg.high else (m.high if m is not None else None)
            if a is None or b is None:
                raise UserError(f"strategy.low: descriptor {name!r} has no range of its own: "
                                f"give strategy.low and strategy.high")
            lo.append(float(a))
            hi.append(float(b))
            width = (hi[-1] - lo[-1]) / int(cfg.bins[k])
            if not (np.isfinite(lo[-1]) and np.isfinite(hi[-1]) and np.isfinite(hi[-1] - lo[-1])
                    and width > 0):  # pyribs would place genomes by NaN casts
                raise UserError(f"strategy.low/high: descriptor {name!r}: [{lo[-1]:g}, "
                                f"{hi[-1]:g}] in {int(cfg.bins[k])} cells is not a grid of "
                                f"finite numbers (each bound finite, high - low finite and "
                                f"wider than the cells)")
        return np.array(lo), np.array(hi)

    def offset(self, problem: Problem, params: EvolutionParams) -> float:
        """pyribs' qd_score_offset (in objective units: the score, negated when minimised)."""
        maximize = direction(problem, params)
        if self.cfg.qd_worst is None:
            if not maximize:
                raise UserError("strategy.qd_worst: required for a minimised task (the score "
                                "that counts as nothing in the QD score, e.g. the worst "
                                "possible)")
            return 0.0
        return float(self.cfg.qd_worst) if maximize else -float(self.cfg.qd_worst)

    def check(self, problem: Problem, params: EvolutionParams) -> None:
        library("ribs", "qd", "MAP-Elites")
        e = self.emitter(problem)
        if e in LIBRARY and not self._vector(problem):
            raise UserError(f"strategy.emitter: {e!r} is pyribs' and varies real vectors; "
                            f"this task's genome is a {type(problem.space).__name__} (use "
                            f"\"genome\")")
        if e in LIBRARY and self.cfg.outside == "drop":
            raise UserError(f"strategy.outside: pyribs' emitters ({e!r}) learn from every "
                            f"solution they asked for, so none can be left out; use \"clip\" "
                            f"or \"error\" (or emitter = \"genome\")")
        if e in LIBRARY and params.population % self.cfg.emitters:
            raise UserError(f"evolution.population: {params.population} solutions a "
                            f"generation do not split over strategy.emitters = "
                            f"{self.cfg.emitters}")
        self.bounds(problem)
        self.offset(problem, params)

    def memory_bytes(self, problem: Problem, params: EvolutionParams, genome_bytes: int
                     ) -> tuple[int, str, str]:
        """(bytes, what, key) of a run's archive: pyribs allocates every cell of the grid when the
        run starts (solution, objective, descriptors, threshold and generation: 8 bytes each;
        occupancy: 5; tested against pyribs' own arrays), the genome emitter keeps a genome
        (`genome_bytes`) for each filled cell (at most one a genome scored) beside it, and a
        checkpoint copies them."""
        cells = math.prod(int(b) for b in self.cfg.bins)
        genome = self.emitter(problem) == "genome"
        space: Any = problem.space  # (a VectorSpace, but for the genome emitter)
        dim = 1 if genome else int(space.dim)  # the genome emitter stores an id
        grid = cells * (8 * (dim + len(self.cfg.descriptors) + 3) + 5)
        filled = min(cells, params.population * params.generations) if genome else 0
        what = f"an archive of {cells:,} cells ({' x '.join(map(str, self.cfg.bins))})"
        return 2 * (grid + filled * int(genome_bytes)), what, "strategy.bins"

    def _archive(self, problem: Problem, params: EvolutionParams, solution_dim: int, seed: int,
                 learning: bool = False) -> Any:
        """pyribs' grid; `learning`: CMA-MAE's, with its learning rate and threshold."""
        from ribs.archives import GridArchive

        lo, hi = self.bounds(problem)
        mae = {}
        if learning:
            t = self.cfg.threshold_min
            t = self.offset(problem, params) if t is None else (
                float(t) if direction(problem, params) else -float(t))
            mae = {"learning_rate": self.cfg.learning_rate, "threshold_min": t}
        return GridArchive(solution_dim=solution_dim, dims=list(self.cfg.bins),
                           ranges=list(zip(lo.tolist(), hi.tolist())), seed=seed,
                           qd_score_offset=self.offset(problem, params),
                           extra_fields={"generation": ((), np.int64)}, **mae)

    # -- descriptors and objectives ------------------------------------------------------------
    def place(self, problem: Problem, params: EvolutionParams, pop: Population, fit: np.ndarray,
              extra: dict[str, np.ndarray] | None, generation: int
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
        """(objective, descriptors, keep, lost): pyribs' objective (maximised), the descriptors,
        which genomes may enter (finite score, inside the grid or clipped) and how many with a
        finite score are left out for a NaN or infinite descriptor (an error under
        `outside = "error"` or `evolution.non_finite = "error"`)."""
        cfg = self.cfg
        d = measure_values(problem, pop, extra, cfg.descriptors, "strategy.descriptors",
                           generation)
        lo, hi = self.bounds(problem)
        obj = fit if direction(problem, params) else -fit
        if np.isfinite(fit).all() and (d >= lo).all() and (d <= hi).all():  # the usual case
            return obj, d, np.ones(len(fit), bool), 0
        keep = np.isfinite(fit) & np.all(np.isfinite(d), axis=1)
        lost = np.isfinite(fit) & ~keep  # a finite score, a NaN or infinite descriptor
        if lost.any() and (cfg.outside == "error" or params.non_finite == "error"):
            from evorobo.evolve.evaluation import EvaluationError

            i = int(np.argmax(lost))
            k = int(np.argmax(~np.isfinite(d[i])))
            why = ('strategy.outside = "error"' if cfg.outside == "error"
                   else 'evolution.non_finite = "error"')
            raise EvaluationError(f"the descriptor {cfg.descriptors[k]} is {d[i, k]} ({why}: it "
                                  f"places the genome in no cell; strategy.outside = \"drop\" "
                                  f"or \"clip\" with evolution.non_finite = \"worst\" leaves "
                                  f"such genomes out, counted)", generation,
                                  problem.genome_text(pop, i))
        out = keep & np.any((d < lo) | (d > hi), axis=1)
        if out.any():
            if cfg.outside == "error":
                i = int(np.argmax(out))
                k = int(np.argmax((d[i] < lo) | (d[i] > hi)))
                raise UserError(f"strategy.descriptors: generation {generation}, genome "
                                f"{_short(problem.genome_text(pop, i))}: {cfg.descriptors[k]} = "
                                f"{d[i, k]:g} is outside [{lo[k]:g}, {hi[k]:g}] (set "
                                f"strategy.low/high, or strategy.outside = \"clip\" or "
                                f"\"drop\")")
            if cfg.outside == "drop":
                keep &= ~out
            else:
                d = np.clip(d, lo, hi)
        if self.emitter(problem) in LIBRARY and not keep.all():
            from evorobo.evolve.evaluation import EvaluationError

            i = int(np.argmin(keep))
            raise EvaluationError("a NaN or infinite score or descriptor: pyribs' emitters take "
                                  "only finite ones (use emitter = \"genome\" to leave such "
                                  "genomes out)", generation, problem.genome_text(pop, i))
        return np.where(keep, obj, 0.0), np.where(np.isfinite(d), d, lo), keep, int(lost.sum())

    # -- ask and tell ---------------------------------------------------------------------------
    def start(self, problem: Problem, params: EvolutionParams,
              rng: np.random.Generator) -> StrategyAsked:
        e = self.emitter(problem)
        seed = int(rng.integers(1, 2**31))
        if e == "genome":
            pop = problem.space.init_population(params.population, rng)
            data = {"kind": e, "seed": seed, "archive": self._archive(problem, params, 1, seed),
                    "elites": None, "uids": np.zeros(0, np.int64), "next_uid": 0}
            return StrategyAsked(0, pop, draw_seed(rng), offspring=pop, rng=rng, data=data)
        k = self.cfg.emitters
        space: Any = problem.space  # a VectorSpace (the vector emitters)
        n = params.population // k
        init = space.low + rng.random((k, n, space.dim)) * (space.high - space.low)
        data = {"kind": e, "seed": seed, "init": init, "told": [], "handle": Handle(None)}
        data["handle"] = Handle(self._scheduler(problem, params, data))
        return self._ask_library(problem, 0, data, rng, None)

    def ask(self, problem: Problem, params: EvolutionParams,
            state: StrategyState) -> StrategyAsked:
        if state.finished:
            raise ValueError("the run is finished")
        if state.data["kind"] == "genome":
            return self._ask_genome(problem, params, state)
        d = state.data
        sched = self._live(problem, params, d)
        data = dict(d, told=list(d["told"]), handle=d["handle"])
        if sched.told != len(d["told"]):
            raise AssertionError("scheduler out of step")
        return self._ask_library(problem, state.generation + 1, data, state.rng, state)

    def _ask_genome(self, problem: Problem, params: EvolutionParams, state: StrategyState
                    ) -> StrategyAsked:
        from evorobo.evolve.loop import vary

        d, rng, n = state.data, state.rng, params.population
        if len(d["uids"]) == 0:  # nothing entered yet (every score NaN, or all left out)
            pop = problem.space.init_population(n, rng)
            return StrategyAsked(state.generation + 1, pop, draw_seed(rng), offspring=pop,
                                 parent=state, rng=rng, data=d)
        idx = rng.integers(0, len(d["uids"]), size=n)  # elites in cell order
        kids, _, _ = vary(problem, params, d["elites"], idx, rng)
        return StrategyAsked(state.generation + 1, kids, draw_seed(rng), offspring=kids,
                             parent=state, rng=rng, data=d)

    def _ask_library(self, problem: Problem, generation: int, data: dict[str, Any],
                     rng: np.random.Generator, parent: StrategyState | None) -> StrategyAsked:
        from evorobo.genomes.vector_space import VecPop

        x = np.asarray(data["handle"].obj.ask(), np.float64)
        pop = VecPop(x)
        return StrategyAsked(generation, pop, draw_seed(rng), offspring=pop, parent=parent,
                             rng=rng, data=data)

    def tell(self, problem: Problem, params: EvolutionParams, asked: StrategyAsked,
             fitness: ArrayLike, success: ArrayLike | None = None,
             extra: dict[str, np.ndarray] | None = None) -> tuple[StrategyState, Record]:
        fit, ok, n_bad = clean_scores(problem, params, asked, fitness, success)
        obj, desc, keep, lost = self.place(problem, params, asked.pop, fit, extra,
                                           asked.generation)
        n_bad += lost  # left out for a NaN or infinite descriptor: counted with NaN scores
        prev = asked.parent
        g = asked.generation
        if asked.data["kind"] == "genome":
            data, added = self._tell_genome(problem, asked, obj, desc, keep)
        else:
            data = asked.data
            archive = data["handle"].obj.archive
            before = len(archive)
            data["handle"].obj.tell(obj, desc, g)
            data["told"].append(np.column_stack([obj, desc]))
            added = len(archive) - before
        metrics = archive_metrics(self._archive_of(data), direction(problem, params))
        metrics["new_cells"] = added
        evaluations = (prev.evaluations if prev is not None else 0) + len(fit)
        assert asked.rng is not None  # (start and ask give it)
        return advance(problem, params, prev, asked.pop, fit, ok, g, evaluations, asked.rng,
                       n_bad, data=data, metrics=metrics)

    def _tell_genome(self, problem: Problem, asked: StrategyAsked, obj: np.ndarray,
                     desc: np.ndarray, keep: np.ndarray) -> tuple[dict[str, Any], int]:
        space: Any = problem.space  # a VectorSpace (the vector emitters)
        d = asked.data
        archive = d["archive"]
        n = len(obj)
        uids = d["next_uid"] + np.arange(n)
        before = len(archive)
        sel = np.flatnonzero(keep)
        if len(sel):
            archive.add(uids[sel, None].astype(np.float64), obj[sel], desc[sel],
                        generation=np.full(len(sel), asked.generation, np.int64))
        added = len(archive) - before
        pool = asked.pop if d["elites"] is None else space.concat([d["elites"], asked.pop])
        pool_uids = uids if d["elites"] is None else np.concatenate([d["uids"], uids])
        elites, eu = _elites_in_cell_order(space, archive, pool, pool_uids)
        data = dict(d, elites=elites, uids=eu, next_uid=int(d["next_uid"] + n))
        return data, added

    # -- pyribs' scheduler (vector emitters) ---------------------------------------------------
    def _scheduler(self, problem: Problem, params: EvolutionParams, data: dict[str, Any]
                   ) -> _Scheduler:
        from ribs.emitters import EvolutionStrategyEmitter, GaussianEmitter, IsoLineEmitter
        from ribs.schedulers import Scheduler

        if data["kind"] in ("cma-me", "cma-mae"):
            _cache_pyribs_kernels()

        space: Any = problem.space  # a VectorSpace (the vector emitters)
        cfg = self.cfg
        seeds = np.random.SeedSequence(data["seed"]).generate_state(cfg.emitters + 1)
        archive = self._archive(problem, params, space.dim, int(seeds[0]))
        result = None
        if data["kind"] == "cma-mae":  # the archive that learns; the elites in `result`
            result = archive
            archive = self._archive(problem, params, space.dim, int(seeds[0]), learning=True)
        span = space.high - space.low
        bounds = list(zip(space.low.tolist(), space.high.tolist()))
        n = params.population // cfg.emitters
        emitters = []
        for k in range(cfg.emitters):
            s = int(seeds[k + 1])
            e: Any  # pyribs' emitter
            if data["kind"] == "gaussian":
                e = GaussianEmitter(archive, sigma=cfg.sigma * span,
                                    initial_solutions=data["init"][k], bounds=bounds,
                                    batch_size=n, seed=s)
            elif data["kind"] == "iso-line":
                e = IsoLineEmitter(archive, iso_sigma=cfg.sigma * float(span.mean()),
                                   line_sigma=cfg.line_sigma, initial_solutions=data["init"][k],
                                   bounds=bounds, batch_size=n, seed=s)
            elif data["kind"] == "cma-mae":  # pyribs' CMA-MAE: improvement ranking, mu
                e = EvolutionStrategyEmitter(archive, x0=data["init"][k][0],
                                             sigma0=cfg.sigma * float(span.mean()),
                                             ranker="imp", selection_rule="mu",
                                             restart_rule="basic", bounds=bounds,
                                             batch_size=n, seed=s)
            else:
                e = EvolutionStrategyEmitter(archive, x0=data["init"][k][0],
                                             sigma0=cfg.sigma * float(span.mean()),
                                             ranker="2imp", selection_rule="filter",
                                             restart_rule="no_improvement", bounds=bounds,
                                             batch_size=n, seed=s)
            emitters.append(e)
        return _Scheduler(Scheduler(archive, emitters, result_archive=result))

    def _live(self, problem: Problem, params: EvolutionParams, d: dict[str, Any]) -> _Scheduler:
        h = d["handle"]
        if h.obj is None or h.obj.told != len(d["told"]):
            sched = self._scheduler(problem, params, d)  # replay (no evaluation)
            for g, t in enumerate(d["told"]):
                sched.ask()
                sched.tell(t[:, 0], t[:, 1:], g)
            h = d["handle"] = Handle(sched)
        return h.obj

    @staticmethod
    def _archive_of(data: dict[str, Any]) -> Any:
        return data["archive"] if data["kind"] == "genome" else data["handle"].obj.archive

    # -- results ---------------------------------------------------------------------------------
    def elites(self, problem: Problem, params: EvolutionParams, state: StrategyState
               ) -> tuple[Population, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(population of the elites, fitness, descriptors, cell index, generation), cells in
        ascending order."""
        from evorobo.genomes.vector_space import VecPop

        data = state.data
        if data["kind"] == "genome":
            a = self._archive_of(data)
            el = a.data()
            order = np.argsort(el["index"], kind="stable")
            pop = data["elites"]
            rows = _rows_of(el["solution"][order, 0].astype(np.int64), data["uids"])
            pop = problem.space.take(pop, rows)
        else:
            self._live(problem, params, data)
            el = data["handle"].obj.archive.data()
            order = np.argsort(el["index"], kind="stable")
            pop = VecPop(np.asarray(el["solution"][order], np.float64))
        sign = 1.0 if direction(problem, params) else -1.0
        return (pop, sign * np.asarray(el["objective"][order], np.float64),
                np.asarray(el["measures"][order], np.float64),
                np.asarray(el["index"][order], np.int64),
                np.asarray(el["generation"][order], np.int64))

    def store_rows(self, problem: Problem, params: EvolutionParams, state: StrategyState
                   ) -> dict[str, Any]:
        pop, fit, desc, cells, gens = self.elites(problem, params, state)
        archive = self._archive_of(state.data)
        grid = archive.int_to_grid_index(cells) if len(cells) else np.zeros((0, 0), int)
        lo, hi = self.bounds(problem)
        rows = [{"cell": int(cells[i]), "position": [int(v) for v in grid[i]],
                 "descriptors": [float(v) for v in desc[i]], "fitness": float(fit[i]),
                 "generation": int(gens[i]), "genome": problem.space.to_json(pop, i),
                 "text": problem.genome_text(pop, i)} for i in range(len(cells))]
        return {"archive": {"descriptors": list(self.cfg.descriptors),
                            "bins": list(self.cfg.bins), "low": lo.tolist(), "high": hi.tolist(),
                            "rows": rows}}

    def final_summary(self, problem: Problem, params: EvolutionParams, state: StrategyState
                      ) -> dict[str, Any]:
        out = super().final_summary(problem, params, state)
        pop, fit, *_ = self.elites(problem, params, state)
        from evorobo.evolve.selection import elite_indices

        order = elite_indices(fit, min(params.top_k, len(fit)), direction(problem, params))
        out["top"] = [{"fitness": float(fit[i]), "genome": problem.space.to_json(pop, i),
                       "text": problem.genome_text(pop, i)} for i in order]
        return out

    # -- checkpoints ----------------------------------------------------------------------------
    def _history(self, d: dict) -> list:
        return [np.array([d["seed"]]), d["init"], *d["told"]]

    def to_checkpoint(self, problem: Problem, state: StrategyState) -> dict[str, Any]:
        ribs = library("ribs", "qd", "MAP-Elites")
        d = state.data
        meta, arrays = self._checkpoint(problem, state)
        meta["qd"] = {"kind": d["kind"], "seed": d["seed"], "version": ribs.__version__}
        if d["kind"] == "genome":
            el = d["archive"].data()
            order = np.argsort(el["index"], kind="stable")
            for k in ("solution", "objective", "measures", "generation"):
                arrays[f"archive.{k}"] = np.asarray(el[k][order])
            arrays.update({f"elites.{k}": v
                           for k, v in problem.space.to_arrays(d["elites"]).items()})
            arrays["uids"] = d["uids"].copy()
            meta["qd"]["next_uid"] = d["next_uid"]
        else:
            arrays["init"] = d["init"].copy()
            self._put_told(d, arrays, np.zeros((0, 1 + len(self.cfg.descriptors))))
        return {"meta": meta, "arrays": arrays}

    def from_checkpoint(self, problem: Problem, checkpoint: dict[str, Any]) -> StrategyState:
        ribs = library("ribs", "qd", "MAP-Elites")
        state = self._restored(problem, checkpoint)
        meta, arrays = checkpoint["meta"], checkpoint["arrays"]
        info = meta["qd"]
        self._same_version("MAP-Elites", ribs, info["version"])
        d = {"kind": info["kind"], "seed": int(info["seed"])}
        if d["kind"] == "genome":
            archive = self._archive(problem, self._params, 1, d["seed"])
            if len(arrays["archive.objective"]):
                archive.add(arrays["archive.solution"], arrays["archive.objective"],
                            arrays["archive.measures"], generation=arrays["archive.generation"])
            d.update(archive=archive, uids=np.asarray(arrays["uids"], np.int64),
                     next_uid=int(info["next_uid"]),
                     elites=problem.space.from_arrays(
                         {k[7:]: v for k, v in arrays.items() if k.startswith("elites.")}))
        else:
            d["init"] = np.asarray(arrays["init"], np.float64)
            d["told"] = self._told(arrays)
            d["handle"] = self._live_handle(d)
        state.data = d
        return state
