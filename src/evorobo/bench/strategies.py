"""`evorobo bench strategies`: each strategy's own cost per generation (ask + tell, the
evaluation left out) against the library called directly, side by side in one process.

- CMA-ES and sep-CMA-ES (`diagonal = true`): evorobo's ask/tell against pycma's `es.ask()` /
  `es.tell()` with the same options;
- MAP-Elites (pyribs' Gaussian emitter), CMA-ME and CMA-MAE (pyribs' `EvolutionStrategyEmitter`;
  CMA-MAE with a learning archive and a result archive): against pyribs' `scheduler.ask()` /
  `scheduler.tell()` on the same archives and emitters;
- NSGA-II: against DEAP's `selTournamentDCD` + `varAnd` + `selNSGA2` (DEAP has no ask/tell,
  so its loop is the peer) where DEAP is installed.

Both sides score the same function (sphere; the descriptors are the first two genes) outside
the timed part. Blocks of generations alternate between the two sides and the medians of the
blocks are compared, so a change of load hits both alike. The ratio is evorobo's time over the
library's; the target is at most 1.5 (docs/strategies.md).
"""

from __future__ import annotations

import os
import time
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from collections.abc import Callable

TARGET = 1.5


def _sphere(x):
    return np.sum((x - 0.3) ** 2, axis=1)


def _config(strategy: str, dim: int, pop: int, extra: dict) -> dict:
    from evorobo.tasks.resolve import resolve_config

    # the genome's variation, for the strategies that read it (CMA-ES and pyribs' emitters
    # do not: a config giving them is refused)
    variation = ({"crossover": 0.9, "mutation": 0.1}
                 if strategy == "nsga2" or extra.get("emitter") == "genome" else {})
    return resolve_config({
        "experiment": {"name": "bench", "seed": 1},
        "task": {"kind": "external", "maximize": False},
        "genome": {"kind": "vector", "length": dim, "low": -1.0, "high": 1.0},
        "evolution": {"strategy": strategy, "population": pop, "generations": 10_000_000,
                      "stop_at_success": False, **variation},
        "strategy": extra})


class _Ours:
    """evorobo's ask/tell for a config; `step()` returns the seconds spent in ask and tell."""

    def __init__(self, config: dict, measures: bool):
        from evorobo.evolve.run_contract import evolution_params, run_rng
        from evorobo.evolve.strategies.registry import driver
        from evorobo.tasks.resolve import build_problem

        self.problem, self.params = build_problem(config), evolution_params(config)
        self.drv = driver(config)
        self.measures = measures
        self.rng, self.starts = run_rng, 0
        self._start()

    def _start(self) -> None:
        # A run that converged (pycma's own stopping rules) starts again, outside the timing:
        # a long bench outlasts one CMA-ES run on the sphere.
        asked = self.drv.start(self.problem, self.params, self.rng(1, self.starts))
        self.starts += 1
        self.state, _ = self.drv.tell(self.problem, self.params, asked,
                                      *self._score(asked.pop.x))

    def _score(self, x):
        fit = _sphere(x)
        extra = {"d0": x[:, 0].copy(), "d1": x[:, 1].copy(), "f2": np.sum(x ** 2, axis=1)}
        return fit, None, extra if self.measures else None

    def step(self) -> float:
        if self.state.finished:
            self._start()
        t0 = time.perf_counter()
        asked = self.drv.ask(self.problem, self.params, self.state)
        t1 = time.perf_counter()
        scores = self._score(asked.pop.x)
        t2 = time.perf_counter()
        self.state, _ = self.drv.tell(self.problem, self.params, asked, *scores)
        return (t1 - t0) + (time.perf_counter() - t2)


class _PyCMA:
    def __init__(self, dim: int, pop: int, diagonal: bool = False):
        import cma

        from evorobo.evolve.strategies.cmaes import CMAESConfig, pycma_options

        self.cma, self.dim = cma, dim
        self.opts = pycma_options(CMAESConfig(diagonal=diagonal), -np.ones(dim), np.ones(dim),
                                  pop)
        self.rs = np.random.RandomState(1)
        self.opts.update(seed=np.nan, randn=self.rs.randn)
        self._start()

    def _start(self) -> None:
        self.es = self.cma.CMAEvolutionStrategy(np.zeros(self.dim), 0.25, dict(self.opts))

    def step(self) -> float:
        if self.es.stop():  # converged: a new run, outside the timing (as evorobo's side)
            self._start()
        t0 = time.perf_counter()
        x = self.es.ask()
        t1 = time.perf_counter()
        f = _sphere(np.asarray(x)).tolist()
        t2 = time.perf_counter()
        self.es.tell(x, f)
        return (t1 - t0) + (time.perf_counter() - t2)


class _PyRibs:
    def __init__(self, dim: int, pop: int, emitter: str):
        from ribs.archives import GridArchive
        from ribs.emitters import EvolutionStrategyEmitter, GaussianEmitter
        from ribs.schedulers import Scheduler

        archive = GridArchive(solution_dim=dim, dims=[20, 20], ranges=[(-1, 1), (-1, 1)],
                              seed=1, extra_fields={"generation": ((), np.int64)})
        bounds = [(-1.0, 1.0)] * dim
        rng = np.random.default_rng(1)
        if emitter == "gaussian":
            e = GaussianEmitter(archive, sigma=0.2 * np.ones(dim), bounds=bounds,
                                initial_solutions=rng.uniform(-1, 1, (pop, dim)),
                                batch_size=pop, seed=2)
        elif emitter == "cma-mae":  # a learning archive; the elites in a result archive
            result = archive
            archive = GridArchive(solution_dim=dim, dims=[20, 20], ranges=[(-1, 1), (-1, 1)],
                                  seed=1, extra_fields={"generation": ((), np.int64)},
                                  learning_rate=0.01, threshold_min=-10.0)
            e = EvolutionStrategyEmitter(archive, x0=rng.uniform(-1, 1, dim), sigma0=0.2,
                                         ranker="imp", selection_rule="mu",
                                         restart_rule="basic", bounds=bounds, batch_size=pop,
                                         seed=2)
        else:
            e = EvolutionStrategyEmitter(archive, x0=rng.uniform(-1, 1, dim), sigma0=0.2,
                                         ranker="2imp", bounds=bounds, batch_size=pop, seed=2)
        self.s = Scheduler(archive, [e], result_archive=result if emitter == "cma-mae"
                           else None)
        self.g = 0

    def step(self) -> float:
        t0 = time.perf_counter()
        x = self.s.ask()
        t1 = time.perf_counter()
        f = -_sphere(x)
        t2 = time.perf_counter()
        self.s.tell(f, x[:, :2], generation=np.full(len(f), self.g, np.int64))
        self.g += 1
        return (t1 - t0) + (time.perf_counter() - t2)


class _DEAP:
    def __init__(self, dim: int, pop: int):
        from deap import base, creator, tools

        if not hasattr(creator, "EvoroboBenchFit"):
            creator.create("EvoroboBenchFit", base.Fitness, weights=(-1.0, -1.0))
            creator.create("EvoroboBenchInd", list, fitness=creator.EvoroboBenchFit)
        self.tools, self.creator = tools, creator
        tb = base.Toolbox()
        tb.register("mate", tools.cxBlend, alpha=0.5)
        tb.register("mutate", tools.mutGaussian, mu=0.0, sigma=0.2, indpb=1.0)
        self.tb = tb
        rng = np.random.default_rng(1)
        self.pop = [creator.EvoroboBenchInd(v) for v in rng.uniform(-1, 1, (pop, dim)).tolist()]
        self._score(self.pop)
        self.pop = tools.selNSGA2(self.pop, pop)

    def _score(self, inds):
        x = np.array(inds)
        f1, f2 = _sphere(x), np.sum(x ** 2, axis=1)
        for ind, a, b in zip(inds, f1, f2):
            ind.fitness.values = (float(a), float(b))

    def step(self) -> float:
        from deap import algorithms

        t0 = time.perf_counter()
        parents = self.tools.selTournamentDCD(self.pop, len(self.pop))
        kids = algorithms.varAnd([self.tb.clone(p) for p in parents], self.tb, 0.9, 0.1)
        for k in kids:  # clip to the bounds, as evorobo's vector genome does
            k[:] = np.clip(k, -1.0, 1.0).tolist()
        t1 = time.perf_counter()
        self._score(kids)
        t2 = time.perf_counter()
        self.pop = self.tools.selNSGA2(self.pop + kids, len(self.pop))
        return (t1 - t0) + (time.perf_counter() - t2)


def _side_by_side(ours, peer, generations: int, blocks: int) -> tuple[float, float]:
    """Median seconds per generation of each, over alternating blocks."""
    a, b = [], []
    for _ in range(blocks):
        a.append(sum(ours.step() for _ in range(generations)) / generations)
        b.append(sum(peer.step() for _ in range(generations)) / generations)
    return float(np.median(a)), float(np.median(b))


def cases(quick: bool = False) -> list[tuple[str, str, Callable[[], Any], Callable[[], Any], str]]:
    """(strategy, setting, make ours, make the peer, peer's name); `quick`: the small ones."""
    out = [
        ("cmaes", "10-D, lambda 10", lambda: _Ours(_config("cmaes", 10, 10, {}), False),
         lambda: _PyCMA(10, 10), "pycma es.ask/es.tell"),
        ("cmaes", "50-D, lambda 100", lambda: _Ours(_config("cmaes", 50, 100, {}), False),
         lambda: _PyCMA(50, 100), "pycma es.ask/es.tell"),
        ("cmaes", "sep-CMA-ES (diagonal = true), 200-D, lambda 20",
         lambda: _Ours(_config("cmaes", 200, 20, {"diagonal": True}), False),
         lambda: _PyCMA(200, 20, diagonal=True), "pycma es.ask/es.tell, CMA_diagonal"),
    ]
    me = {"descriptors": ["d0", "d1"], "bins": [20, 20], "low": [-1, -1], "high": [1, 1],
          "sigma": 0.1, "qd_worst": 10.0}
    out += [
        ("map-elites", "10-D, batch 100, 20x20 grid, gaussian",
         lambda: _Ours(_config("map-elites", 10, 100, {**me, "emitter": "gaussian"}), True),
         lambda: _PyRibs(10, 100, "gaussian"), "pyribs scheduler.ask/tell"),
        ("map-elites", "10-D, batch 36, 20x20 grid, cma-me",
         lambda: _Ours(_config("map-elites", 10, 36, {**me, "emitter": "cma-me"}), True),
         lambda: _PyRibs(10, 36, "cma-me"), "pyribs scheduler.ask/tell"),
        ("map-elites", "10-D, batch 36, 20x20 grid, cma-mae (learning rate 0.01)",
         lambda: _Ours(_config("map-elites", 10, 36, {**me, "emitter": "cma-mae"}), True),
         lambda: _PyRibs(10, 36, "cma-mae"), "pyribs scheduler.ask/tell, result archive"),
    ]
    if quick:
        out = [out[0], out[2], out[3], out[5]]
    try:
        import deap  # noqa: F401

        ns = {"objectives": ["fitness", "f2"], "senses": ["min", "min"],
              "reference": [10.0, 10.0]}
        n = 20 if quick else 100
        out.append(("nsga2", f"10-D, population {n}",
                    lambda: _Ours(_config("nsga2", 10, n, ns), True),
                    lambda: _DEAP(10, n), "DEAP selTournamentDCD + varAnd + selNSGA2"))
    except ImportError:
        pass
    return out


def run(generations: int = 50, blocks: int = 7, quick: bool = False,
        progress: Callable[[str], object] | None = None) -> dict:
    """`evorobo bench strategies`: each strategy's ask + tell per generation against its library
    called directly (alternating blocks, medians); rows of seconds and ratios."""
    rows = []
    for strategy, setting, mk_ours, mk_peer, peer in cases(quick):
        if progress:
            progress(f"{strategy}: {setting}")
        ours, lib = mk_ours(), mk_peer()
        _side_by_side(ours, lib, max(2, generations // 5), 1)  # warm-up (imports, JIT)
        t_ours, t_lib = _side_by_side(ours, lib, generations, blocks)
        rows.append({"strategy": strategy, "setting": setting, "peer": peer,
                     "ours_ms_per_generation": round(1e3 * t_ours, 4),
                     "peer_ms_per_generation": round(1e3 * t_lib, 4),
                     "ratio": round(t_ours / t_lib, 3), "within_target": t_ours / t_lib <= TARGET})
    try:
        load = os.getloadavg()
    except OSError:
        load = None
    return {"what": "per-generation cost of ask + tell without evaluation, evorobo vs the "
                    "library called directly; medians of alternating blocks",
            "generations_per_block": generations, "blocks": blocks, "target_ratio": TARGET,
            "load_average": load, "cases": rows}
