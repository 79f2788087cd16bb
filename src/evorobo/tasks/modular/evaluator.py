"""The batch evaluator: genomes -> bodies -> episodes, with a cache keyed by body and controller.

Identical bodies with identical controller parameters behave identically (episodes are
deterministic), so each distinct `Body.key()` is simulated once per evaluator: elites, copies
and genomes that differ only in unexpressed genes cost nothing after their first episode. The
cache is bounded (least recently used entries go first) and lives in the worker process; it only
saves time and never changes a result, so resumed runs and any number of workers agree.

`observe(pop, fitness)`, when given, is called after each scored batch: the Messy GA's space
updates its competitive template there (the best solution so far), in the population itself, so
the next generation is expressed with it. The modular task hands `observe` to the loop instead
(`Problem.observe`), which calls it once per generation on the whole population, so that a
generation scored in chunks on several processes learns the same template.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

from evorobo.tasks.modular.body import Body, ModuleSpec
from evorobo.tasks.modular.sim import Episode, Outcome, run_episode

if TYPE_CHECKING:
    from evorobo.evolve.problem import Evaluation

EXTRAS = ("distance", "progress", "height", "tread", "steps", "modules", "joints", "unstable")


class ModularEvaluator:
    """Scores a generation of modular genomes: each decoded to its body and run in MuJoCo, with a
    cache of bodies already run (a body's episode depends on nothing else)."""
    def __init__(self, decode: Callable[[object, int], Body], spec: ModuleSpec, episode: Episode,
                 cache_size: int = 100_000,
                 runner: Callable[[Body, ModuleSpec, Episode], Outcome] = run_episode,
                 observe: Callable[[Any, np.ndarray], object] | None = None,
                 robust: bool = False) -> None:
        self.decode = decode
        self.spec = spec
        self.episode = episode
        self.cache_size = int(cache_size)
        self.cache: OrderedDict[str, Outcome] = OrderedDict()
        self.runner = runner
        self.observe = observe
        self.simulated = 0  # robots actually run (each one episode, or a robust set)
        self.looked_up = 0  # cache hits
        # a robust runner (`robust.runner`) also records each robot's worst cell: extra "worst"
        self.robust = bool(robust)

    def outcome(self, body: Body) -> Outcome:
        key = body.key()
        hit = self.cache.get(key)
        if hit is not None:
            self.cache.move_to_end(key)
            self.looked_up += 1
            return hit
        out = self.runner(body, self.spec, self.episode)
        self.simulated += 1
        if self.cache_size > 0:
            self.cache[key] = out
            if len(self.cache) > self.cache_size:
                self.cache.popitem(last=False)
        return out

    def __call__(self, pop: Any, generation: int, rng_seed: int) -> Evaluation:
        from evorobo.evolve.problem import Evaluation

        fit, extra = self.evaluate_arrays(pop)
        if self.observe is not None:
            self.observe(pop, fit)
        return Evaluation(fitness=fit, success=None, extra=extra)

    def evaluate_arrays(self, pop: Any) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        n = len(pop)
        fit = np.empty(n)
        extra = {k: np.empty(n) for k in EXTRAS}
        robust = self.robust
        if robust:
            extra["worst"] = np.empty(n)
        for i in range(n):
            body = self.decode(pop, i)
            o = self.outcome(body)
            fit[i] = o.fitness
            if robust:
                extra["worst"][i] = o.worst
            extra["distance"][i] = o.distance
            extra["progress"][i] = o.progress
            extra["height"][i] = o.height
            extra["tread"][i] = o.tread
            extra["steps"][i] = o.steps
            extra["modules"][i] = body.n_modules
            extra["joints"][i] = len(body.joints)
            extra["unstable"][i] = float(o.unstable)
        return fit, extra
