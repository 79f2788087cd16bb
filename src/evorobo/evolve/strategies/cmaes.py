"""CMA-ES (`evolution.strategy = "cmaes"`) for vector genomes, through pycma (`cma`).

Each generation asks pycma's `CMAEvolutionStrategy` for `popsize` vectors (within the genome's
bounds: pycma's `BoundTransform`), has them scored, and tells pycma their scores (negated when
the task maximises: pycma minimises). When pycma's own termination criteria end a run, the run
restarts as pycma's `fmin` does: IPOP (each restart with `incpopsize` times the population) or
BIPOP (`bipop = true`: restarts alternate large populations and small ones with smaller steps),
up to `restarts` times; the run ends there, or at `evolution.generations`, or at the task's
success. Everything follows `fmin`'s code: with the same seed, options and start point, a run
equals `cma.fmin` generation by generation (`fmin_arguments` gives them; a test checks it on
sphere and Rosenbrock). `diagonal = true` is sep-CMA-ES (Ros and Hansen 2008): pycma's
`CMA_diagonal`, a diagonal covariance for the whole run, cheaper per sample for many genes.

Random numbers. pycma draws its normal samples from the `randn` option and, in `fmin`, BIPOP's
draws from the global `numpy.random`, seeded with `seed + restart`. Here both come from one
`numpy.random.RandomState` owned by the run and seeded the same way (the same stream as
`np.random.seed(seed)`), so runs in one process never share state; the seed is drawn from the
run's own stream. The start point of each restart (`x0 = "random"`: uniform in the bounds) is
drawn from the run's stream, in `ask`.

Checkpoints without pickle. pycma keeps its state in an object graph (sampler, covariance and
its eigendecomposition, step-size paths, the histories its termination criteria read) whose
only serialisation is pickle. So a checkpoint stores what pycma was told: the seed, each
restart's start point and every generation's scores (float64 arrays). Resuming builds a fresh
`CMAEvolutionStrategy` with the same options and replays ask/tell with the stored scores (no
evaluation): the same computation, so the same state bit for bit (the tests compare resumed
and uninterrupted runs). A process that goes on with a run it checkpointed keeps the live object
instead of replaying (`_LIVE`: keyed by a digest of the told arrays, so it is only reused for
exactly that history). The pycma version is in the checkpoint: a resume under another version
is refused, since its replay could differ.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from types import ModuleType
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from evorobo.config import param
from evorobo.errors import UserError
from evorobo.evolve.loop import clean_scores, direction
from evorobo.evolve.strategies.base import (
    OPERATOR_KEYS,
    SELECTION_KEYS,
    Handle,
    Measure,
    Replayed,
    StrategyAsked,
    advance,
    library,
)
from evorobo.genomes.rand import draw_seed

if TYPE_CHECKING:
    from evorobo.evolve.params import EvolutionParams
    from evorobo.evolve.problem import Problem
    from evorobo.evolve.strategies.base import Record, StrategyState
    from evorobo.genomes.vector_space import VectorSpace

# Options evorobo sets itself (they carry the bounds, the population, the random stream and
# keep pycma quiet); a config may not override them.
RESERVED = ("bounds", "popsize", "seed", "randn", "CMA_stds", "verbose", "verb_disp",
            "verb_log", "verb_append", "verb_filenameprefix", "verb_plot", "verb_time",
            "eval_final_mean")
# Options that make a run depend on something besides its config and seed: refused.
NOT_REPRODUCIBLE = {
    "timeout": "stops the run on wall-clock time (limit it with maxiter or maxfevals)",
    "signals_filename": "reads options from a file while the run goes (evorobo turns it off)",
    "termination_callback": "calls a function that pycma evaluates from text (use "
                            "evolution.generations, maxiter or maxfevals)",
}


@dataclass(frozen=True)
class CMAESConfig:
    """`[strategy]` keys of `evolution.strategy = "cmaes"`. The population (pycma's popsize,
    lambda) is `evolution.population`; when a config does not give it, pycma's default
    4 + floor(3 ln n) for n genes."""

    sigma: float = param(0.25, min=0.0, min_open=True, max=10.0,
                         help="initial step size as a share of each gene's range (pycma's "
                              "sigma0, with CMA_stds = high - low)")
    x0: str = param("random", choices=("random", "center"),
                    help="each restart's start: uniform in the bounds (from the run's stream) "
                         "or the centre of the bounds")
    restarts: int = param(0, min=0, max=100_000,
                          help="restarts once pycma's termination criteria end a run (fmin's "
                               "restarts)")
    bipop: bool = param(False, help="BIPOP restarts (fmin's bipop): large and small "
                                    "populations in turn; false: IPOP")
    incpopsize: int = param(2, min=1, max=1000, help="population factor of each IPOP restart")
    options: Any = param(None, help="more pycma options, a table (tolfun, tolx, maxiter, "
                                    "CMA_diagonal for some iterations, ...); see "
                                    "cma.CMAOptions()")
    diagonal: bool = param(False, omit_default=True,
                           help="sep-CMA-ES: a diagonal covariance matrix (pycma's "
                                "CMA_diagonal = True), linear cost in the genes, for many genes")

    @staticmethod
    def adjust(evo: EvolutionParams, raw_evolution: dict[str, Any], genome_kind: str,
               genome: Any) -> EvolutionParams:
        """pycma's default population when the config gives none; a genome kind that is not
        real vectors refused."""
        if genome_kind in ("gp", "fsm"):
            raise UserError(f"evolution.strategy: \"cmaes\" evolves real vectors; genome.kind "
                            f"{genome_kind!r} is not one (use ga, map-elites or nsga2)")
        length = getattr(genome, "length", None)
        if "population" not in raw_evolution and isinstance(length, int):
            evo = dataclasses.replace(evo, population=default_population(length))
        return evo

    def validate(self) -> None:
        if self.options is None:
            return
        if not isinstance(self.options, dict):
            raise UserError("strategy.options: expected a table of pycma options")
        cma = library("cma", "cmaes", "CMA-ES")
        known = cma.CMAOptions()
        for key, value in self.options.items():
            if key == "CMA_diagonal" and self.diagonal:
                raise UserError("strategy.options.CMA_diagonal: set by strategy.diagonal = "
                                "true (sep-CMA-ES); give one of them")
            if key in RESERVED:
                raise UserError(f"strategy.options.{key}: set by evorobo (from the genome's "
                                f"bounds, evolution.population and the run's seed); not allowed")
            if key in NOT_REPRODUCIBLE:
                raise UserError(f"strategy.options.{key}: {NOT_REPRODUCIBLE[key]}, so the same "
                                f"config and seed would not give the same run; not allowed")
            if key not in known:
                raise UserError(f"strategy.options.{key}: not a pycma option (see "
                                f"cma.CMAOptions())")
            if isinstance(value, dict):
                raise UserError(f"strategy.options.{key}: expected a value, found a table")


def default_population(length: int) -> int:
    """pycma's default popsize for `length` genes."""
    return 4 + int(3 * math.log(length))


def pycma_options(cfg: CMAESConfig, low: np.ndarray, high: np.ndarray, popsize: int
                  ) -> dict[str, Any]:
    """The options evorobo gives `cma.CMAEvolutionStrategy` (and `cma.fmin`, for the same run),
    without `seed` and `randn`."""
    low, high = np.asarray(low, float), np.asarray(high, float)
    opts = {"bounds": [low.tolist(), high.tolist()], "CMA_stds": (high - low).tolist(),
            "popsize": int(popsize), "verbose": -9, "verb_disp": 0, "verb_log": 0,
            "eval_final_mean": False,
            "signals_filename": ""}  # pycma would read cma_signals.in from the folder
    opts.update(cfg.options or {})
    if getattr(cfg, "diagonal", False):  # sep-CMA-ES
        opts["CMA_diagonal"] = True
    return opts


def check_options(cma: ModuleType, cfg: CMAESConfig, low: np.ndarray, high: np.ndarray,
                  popsize: int) -> None:
    """Try `strategy.options` on pycma before anything runs: one generation of a stand-in
    objective, with the run's bounds and population. An option whose value pycma cannot use (it
    raises, or warns) is a one-line UserError naming it; nothing is stored before."""
    import dataclasses

    low, high = np.asarray(low, float), np.asarray(high, float)
    base = pycma_options(dataclasses.replace(cfg, options=None), low, high, popsize)
    x0 = (low + high) / 2
    span = np.where(high > low, high - low, 1.0)

    def trial(opts: dict) -> list[str]:
        import contextlib
        import io
        import warnings

        with warnings.catch_warnings(record=True) as caught, \
                contextlib.redirect_stdout(io.StringIO()):
            warnings.simplefilter("always")
            try:
                es = cma.CMAEvolutionStrategy(x0, cfg.sigma, dict(opts, seed=1))
                xs = es.ask()
                es.tell(xs, [float(np.sum(((np.asarray(x) - x0) / span) ** 2)) for x in xs])
                es.stop()
            except Exception as exc:  # pycma's own checks and its first use of each value
                from evorobo.evolve.evaluation import one_line

                return [one_line(exc)]
        return [" ".join(str(w.message).split()) for w in caught]

    known = set(trial(base))
    if not [m for m in trial({**base, **cfg.options}) if m not in known]:
        return
    for key, value in cfg.options.items():
        bad = [m for m in trial({**base, key: value}) if m not in known]
        if bad:
            why = bad[0] if len(bad[0]) <= 160 else bad[0][:157] + "..."
            raise UserError(f"strategy.options.{key}: pycma cannot use {value!r} ({why})")
    raise UserError(f"strategy.options: pycma cannot use these options together "
                    f"({', '.join(cfg.options)})")


class _Runner:
    """pycma's ES and `cma.fmin`'s restart loop, line for line, with its random numbers from
    one RandomState. `ask(x0_source)` starts a restart when one is due; `tell(X, f)` returns
    whether the run is over (no restart left)."""

    def __init__(self, cma: ModuleType, seed: int, sigma0: float, options: dict[str, Any],
                 restarts: int, bipop: bool, incpopsize: int) -> None:
        from cma import options_parameters

        self.cma, self.seed, self.sigma0 = cma, int(seed), float(sigma0)
        self.rs = np.random.RandomState(self.seed)
        opts = dict(options, seed=np.nan, randn=self.rs.randn)  # our stream, not numpy's global
        self.opts = cma.CMAOptions(opts).complement()
        self.restarts = options_parameters.amend_restarts_parameter(int(restarts))
        self.bipop, self.incpopsize = bool(bipop), int(incpopsize)
        self.irun = self.runs_with_small = 0
        self.small_i: list[int] = []
        self.large_i: list[int] = []
        self.popsize0: Any = None
        self.maxiter0: Any = None
        self.base_evals = 0
        self.poptype = "small"
        self.es: Any = None  # pycma's CMAEvolutionStrategy, once started
        self.due = True  # a (re)start is due at the next ask
        self.told = 0  # generations told, over all restarts
        self.last_x: Any = None

    def _restart(self, x0: ArrayLike) -> None:
        """The top of fmin's restart loop."""
        sigma_factor = 1
        opts = self.opts
        if not self.bipop:
            if self.irun > 0:
                opts["popsize"] = self.popsize0 * self.incpopsize ** (self.irun
                                                                       - self.runs_with_small)
        elif self.irun == 0:
            self.poptype = "small"
        elif sum(self.small_i) < self.bipop * max((1, sum(self.large_i))):
            self.poptype = "small"
            self.runs_with_small += 1
            sigma_factor = 0.01 ** self.rs.uniform()  # fmin: np.random.uniform()
            mult = self.incpopsize ** (self.irun - self.runs_with_small)
            opts["popsize"] = int(self.popsize0 * mult ** (self.rs.uniform() ** 2))
            opts["maxiter"] = min(self.maxiter0, 0.5 * sum(self.large_i) / opts["popsize"])
        else:
            self.poptype = "large"
            mult = self.incpopsize ** (self.irun - self.runs_with_small)
            opts["popsize"] = self.popsize0 * mult
            opts["maxiter"] = self.maxiter0
        self.rs.seed(self.seed + self.irun)  # fmin: opts['seed'] += 1 after each run
        self.es = self.cma.CMAEvolutionStrategy(np.asarray(x0, float), sigma_factor * self.sigma0,
                                                opts)
        self.opts = self.es.opts  # fmin: "processed options, unambiguous"
        self.due = False

    def ask(self, x0_source: Callable[[], np.ndarray]) -> list[np.ndarray]:
        if self.due:
            self._restart(x0_source())
        self.last_x = self.es.ask()
        return self.last_x

    def tell(self, f: Iterable[float]) -> bool:
        """Tell the last batch's scores (pycma minimises); True when the run is over."""
        es = self.es
        es.tell(self.last_x, [float(v) for v in f])
        self.told += 1
        if not es.stop():
            return False
        # the bottom of fmin's restart loop
        this_evals = es.countevals - self.base_evals
        self.base_evals = es.countevals
        if self.irun == 0:
            self.popsize0 = self.opts["popsize"]
            self.maxiter0 = self.opts["maxiter"]
        if self.bipop:
            (self.small_i if self.poptype == "small" else self.large_i).append(this_evals)
        self.irun += 1
        stop = es.stop(check=False)
        if (self.irun - self.runs_with_small > self.restarts["maxrestarts"]
                or es.countevals >= self.restarts["maxfevals"]
                or "ftarget" in stop or "maxfevals" in stop or "callback" in stop):
            return True
        self.opts["verb_append"] = es.countevals
        self.opts["popsize"] = self.incpopsize * es.sp.popsize
        self.due = True
        return False


class CMAES(Replayed):
    """CMA-ES (pycma's `CMAEvolutionStrategy`) on a vector genome, with pycma's bounds and
    IPOP/BIPOP restarts, behind ask/tell."""
    name = "cmaes"
    label = "CMA-ES"
    config_class = CMAESConfig
    VERSION = 1
    headlines = (Measure("final best fitness", "best_fitness"),
                 Measure("final step size (sigma)", "sigma", None),
                 Measure("restarts", "restart", None))
    status_metrics = ("sigma", "restart")
    ignored_keys = SELECTION_KEYS + OPERATOR_KEYS
    page = "evorobo.report.strategy_pages:cmaes_part"

    @classmethod
    def uses_library_variation(cls, config: dict) -> bool:
        return True

    @classmethod
    def population_varies(cls, config: dict) -> bool:
        """IPOP or BIPOP restarts with a population other than the first."""
        s = config.get("strategy") or {}
        return int(s.get("restarts") or 0) > 0 and (
            bool(s.get("bipop")) or int(s.get("incpopsize") or 1) != 1)

    # -- checks ---------------------------------------------------------------------------------
    def check(self, problem: Problem, params: EvolutionParams) -> None:
        space = problem.space
        if not (hasattr(space, "low") and hasattr(space, "high") and hasattr(space, "dim")):
            raise UserError(f"evolution.strategy: \"cmaes\" evolves real vectors; this task's "
                            f"genome is a {type(space).__name__} (use ga, map-elites or nsga2)")
        if params.population < 2:
            raise UserError("evolution.population: CMA-ES needs at least 2")
        cma = library("cma", "cmaes", "CMA-ES")
        if self.cfg.options:
            check_options(cma, self.cfg, space.low, space.high, params.population)

    # -- the runner ------------------------------------------------------------------------------
    def _new_runner(self, problem: Problem, params: EvolutionParams, seed: int) -> _Runner:
        cma = library("cma", "cmaes", "CMA-ES")
        space: Any = problem.space  # a VectorSpace (check_config: real vectors only)
        opts = pycma_options(self.cfg, space.low, space.high, params.population)
        return _Runner(cma, seed, self.cfg.sigma, opts, self.cfg.restarts, self.cfg.bipop,
                       self.cfg.incpopsize)

    def _x0(self, space: VectorSpace, rng: np.random.Generator) -> np.ndarray:
        if self.cfg.x0 == "center":
            return (space.low + space.high) / 2
        return space.low + rng.random(space.dim) * (space.high - space.low)

    def _runner(self, problem: Problem, params: EvolutionParams, state: StrategyState
                ) -> _Runner:
        d = state.data
        handle = d["handle"]
        if handle.obj is None or handle.obj.told != len(d["told"]):
            runner = self._new_runner(problem, params, d["seed"])  # replay (no evaluation)
            x0s = iter(d["x0s"])
            for f in d["told"]:
                runner.ask(lambda: next(x0s))
                runner.tell(f)
            handle = d["handle"] = Handle(runner)
        return handle.obj

    # -- ask and tell ----------------------------------------------------------------------------
    def start(self, problem: Problem, params: EvolutionParams,
              rng: np.random.Generator) -> StrategyAsked:
        seed = int(rng.integers(1, 2**31))
        runner = self._new_runner(problem, params, seed)
        data = {"seed": seed, "x0s": [], "told": [], "handle": Handle(runner)}
        return self._asked(problem, 0, runner, data, rng, None)

    def ask(self, problem: Problem, params: EvolutionParams,
            state: StrategyState) -> StrategyAsked:
        if state.finished:
            raise ValueError("the run is finished")
        d = state.data
        if d["handle"].obj is not None and d["handle"].obj.told != len(d["told"]):
            # an older state asked again: its own history, apart from the newer states'
            d = state.data = dict(d, handle=Handle(None))
        data = dict(d, x0s=list(d["x0s"]), told=list(d["told"]))
        runner = self._runner(problem, params, state)
        data["handle"] = state.data["handle"]
        return self._asked(problem, state.generation + 1, runner, data, state.rng, state)

    def _asked(self, problem: Problem, generation: int, runner: _Runner, data: dict[str, Any],
               rng: np.random.Generator, parent: StrategyState | None) -> StrategyAsked:
        from evorobo.genomes.vector_space import VecPop

        def x0() -> np.ndarray:
            x = self._x0(problem.space, rng)  # type: ignore[arg-type]  # (a VectorSpace)
            data["x0s"].append(x)
            return x

        x = np.array(runner.ask(x0), dtype=np.float64)
        pop = VecPop(x)
        return StrategyAsked(generation, pop, draw_seed(rng), offspring=pop, parent=parent,
                             rng=rng, data=data)

    def tell(self, problem: Problem, params: EvolutionParams, asked: StrategyAsked,
             fitness: ArrayLike, success: ArrayLike | None = None,
             extra: dict[str, np.ndarray] | None = None) -> tuple[StrategyState, Record]:
        fit, ok, n_bad = clean_scores(problem, params, asked, fitness, success)
        maximize = direction(problem, params)
        told = np.where(np.isnan(fit), np.inf, -fit if maximize else fit)
        data = asked.data
        runner = data["handle"].obj
        restart = runner.irun
        over = runner.tell(told)
        data["told"].append(told)
        prev = asked.parent
        evaluations = (prev.evaluations if prev is not None else 0) + len(fit)
        metrics = {"sigma": runner.es.sigma, "popsize": len(fit), "restart": restart}
        data["over"] = over
        assert asked.rng is not None  # (start and ask give it)
        return advance(problem, params, prev, asked.pop, fit, ok, asked.generation,
                       evaluations, asked.rng, n_bad, done=over, data=data, metrics=metrics)

    # -- checkpoints ----------------------------------------------------------------------------
    def _history(self, d: dict) -> list:
        counts = np.array([len(f) for f in d["told"]], np.int64)
        flat = np.concatenate(d["told"]) if d["told"] else np.zeros(0)
        return [np.array([d["seed"]]), np.array(d["x0s"]), counts, flat]

    def to_checkpoint(self, problem: Problem, state: StrategyState) -> dict[str, Any]:
        cma = library("cma", "cmaes", "CMA-ES")
        d = state.data
        meta, arrays = self._checkpoint(problem, state)
        meta["cma"] = {"seed": d["seed"], "version": cma.__version__,
                       "over": bool(d.get("over", False))}
        dim = problem.space.dim  # type: ignore[attr-defined]  # (a VectorSpace)
        arrays["x0s"] = np.array(d["x0s"], np.float64).reshape(-1, dim)
        self._put_told(d, arrays, np.zeros(0))
        return {"meta": meta, "arrays": arrays}

    def from_checkpoint(self, problem: Problem, checkpoint: dict[str, Any]) -> StrategyState:
        cma = library("cma", "cmaes", "CMA-ES")
        state = self._restored(problem, checkpoint)
        meta, arrays = checkpoint["meta"], checkpoint["arrays"]
        info = meta["cma"]
        self._same_version("CMA-ES", cma, info["version"], " (a resume replays pycma, which "
                           "another version may compute differently)")
        x0s = [np.array(x, np.float64) for x in np.asarray(arrays["x0s"], np.float64)]
        data = {"seed": int(info["seed"]), "x0s": x0s, "told": self._told(arrays),
                "over": bool(info.get("over", False))}
        data["handle"] = self._live_handle(data)
        state.data = data
        return state


def fmin_arguments(config: dict[str, Any], run_index: int, problem: Problem) -> dict[str, Any]:
    """The arguments of `cma.fmin` that give the same run as evorobo's run `run_index` of a
    resolved `config` (with `x0 = "center"`; with "random" the first start point is given and
    fmin restarts from it): `{"x0", "sigma0", "options", "restarts", "bipop", "incpopsize"}`.
    The objective must return what evorobo told pycma: the score, negated when maximised.
    `problem`: the config's Problem (`evorobo.tasks.resolve.build_problem(config)`)."""
    from evorobo.evolve.run_contract import evolution_params, run_rng
    from evorobo.evolve.strategies.registry import strategy_config

    cfg = strategy_config(config)
    params = evolution_params(config)
    rng = run_rng(config["experiment"]["seed"], run_index)
    seed = int(rng.integers(1, 2**31))
    space: Any = problem.space  # a VectorSpace (CMA-ES runs real vectors only)
    if cfg.x0 == "center":
        x0 = (space.low + space.high) / 2
    else:
        x0 = space.low + rng.random(space.dim) * (space.high - space.low)
    opts = pycma_options(cfg, space.low, space.high, params.population)
    opts["seed"] = seed
    return {"x0": x0, "sigma0": cfg.sigma, "options": opts, "restarts": cfg.restarts,
            "bipop": cfg.bipop, "incpopsize": cfg.incpopsize}
