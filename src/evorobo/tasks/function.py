"""A task from a plain Python fitness function (like DEAP's `toolbox.register("evaluate", f)`).

    # mytask.py
    import numpy as np
    import evorobo

    def sphere(x):                      # one genome: a float64 vector
        return float(np.sum(x ** 2))

    task = evorobo.function_task(sphere, genome="vector", maximize=False,
                                 length=5, low=-5.12, high=5.12)

and a config with `[task] kind = "mytask"` (the module must be importable, see
`evorobo.tasks.protocol`). What the function receives, per genome kind:

- `"vector"`: a float64 vector (`batch=True`: the population's float64[n, d] array);
- `"gp"`: with a `FunctionSet` (`evorobo.function_set`), a callable `Program` (`f(x=X)`, `.text`);
  with a plain `PrimitiveSet`, a `Program` whose `.code` is the int16 prefix tree;
- `"fsm"`: a `Machine` (`action` int[S, inputs], `next` int[S, inputs], `start`).

With `batch=True` the function gets all genomes at once (a list of programs or machines, or
the vector array) and returns n scores. It returns a float per genome, or a table
`{"fitness": score, "name": number, ...}` whose other entries are measures a strategy asks for
by name (MAP-Elites descriptors, NSGA-II objectives; with `batch=True`, arrays); `success`
(optional) maps a fitness array to a bool array (e.g. `lambda f: f < 1e-6`). If the function has a
parameter named `rng`, it gets a `numpy.random.Generator` seeded from the run's stream for the
generation (and scores of copies are not reused; such a task scores each generation in one
process, whatever `--eval-workers` says). Without `rng`, a generation may be scored in chunks
on several processes (`--eval-workers N`): a batch function must then score each row on its
own. With `config=` (a frozen dataclass of
`param(...)` fields, the `[task]` keys) the function is called as `f(genome, task_config)`.
Extra keywords set the genome kind's defaults (`length=5, low=-5.12` for vectors).
`data_files=` (paths, relative ones from the module's folder) and `environment=` (names) are
the files and environment variables the function reads: recorded with each experiment
(`DATA_FILES`, `ENVIRONMENT` of `evorobo.tasks.protocol`), so a resume after one changed is
refused.
"""

from __future__ import annotations

import dataclasses
import inspect
import typing
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from pathlib import PurePath
from typing import TYPE_CHECKING, Any

import numpy as np

from evorobo.config import section
from evorobo.errors import UserError
from evorobo.evolve.problem import Evaluation, Problem

if TYPE_CHECKING:
    from evorobo.genomes.gp import PrimitiveSet
    from evorobo.genomes.space import GenomeSpace, Population

__all__ = ["FunctionTask", "Machine", "function_task"]

KINDS = ("vector", "gp", "fsm")


@dataclass(frozen=True)
class NoKeys:
    """A task without `[task]` keys."""


@dataclass(frozen=True)
class Machine:
    """One finite-state machine (Mealy): `action[s, i]`, `next[s, i]` for state s, input i."""

    action: np.ndarray
    next: np.ndarray
    start: int


class FunctionTask:
    """A task (see `evorobo.tasks.protocol`) made by `function_task`."""

    def __init__(self, fitness: Callable[..., Any], genome: str, maximize: bool, batch: bool,
                 success: Callable[[np.ndarray], np.ndarray] | None,
                 pset: PrimitiveSet | None, inputs: int | None,
                 actions: int | None, config: type | None, name: str | None, label: str | None,
                 deterministic: bool | None, genome_defaults: Mapping[str, Any],
                 data_files: Iterable[str | PurePath] | Callable[..., Any] | None = None,
                 environment: Iterable[str] | Callable[..., Any] | None = None) -> None:
        if not callable(fitness):
            raise TypeError("function_task: fitness must be callable")
        if genome not in KINDS:
            raise UserError(f"genome.kind: function_task takes {', '.join(KINDS)}; found "
                            f"{genome!r}")
        if genome == "gp" and pset is None:
            raise TypeError("function_task(genome='gp') needs pset= (evorobo.function_set(...) "
                            "or a PrimitiveSet)")
        if genome == "fsm" and (inputs is None or actions is None):
            raise TypeError("function_task(genome='fsm') needs inputs= and actions= (counts)")
        if config is not None and not (isinstance(config, type)
                                       and dataclasses.is_dataclass(config)):
            raise TypeError("function_task: config must be a dataclass")
        self.fitness, self.genome, self.batch = fitness, genome, bool(batch)
        self.success, self.pset, self.inputs, self.actions = success, pset, inputs, actions
        self.name = name or getattr(fitness, "__name__", "function")
        self.TaskConfig = config or NoKeys
        self.MAXIMIZE = bool(maximize)
        self.FITNESS_LABEL = label or self.name
        params: Mapping[str, inspect.Parameter]
        try:
            params = inspect.signature(fitness).parameters
        except (TypeError, ValueError):
            params = {}
        self._uses_rng = "rng" in params
        self.deterministic = (not self._uses_rng) if deterministic is None else deterministic
        self.GENOME_KINDS = {genome: _with_defaults(_genome_class(genome), genome_defaults)}
        for attr, value in (("DATA_FILES", data_files), ("ENVIRONMENT", environment)):
            if value is not None:
                if isinstance(value, str | bytes) or not callable(value) and not all(
                        isinstance(v, str | PurePath) for v in value):
                    raise TypeError(f"function_task: {attr.lower()} must be a list of "
                                    f"{'paths' if attr == 'DATA_FILES' else 'names'}")
                setattr(self, attr, value if callable(value) else tuple(value))

    def __repr__(self) -> str:
        return f"<function task {self.name!r}: {self.genome}>"

    def build(self, task: Any, genome: dict[str, Any]) -> Problem:
        cls = self.GENOME_KINDS[self.genome]
        cfg = section(cls, {k: v for k, v in genome.items() if k != "kind"}, "genome")
        space, view = self._space(cfg)
        keys = () if self.TaskConfig is NoKeys else (task,)
        f, batch, rng_kw = self.fitness, self.batch, self._uses_rng

        def evaluate(pop: Population, generation: int, rng_seed: int) -> Evaluation:
            n = space.size(pop)
            kw = {"rng": np.random.default_rng(int(rng_seed))} if rng_kw else {}
            extra: dict[str, np.ndarray] = {}
            if batch:
                out = f(view(pop, None), *keys, **kw)
                if isinstance(out, dict):  # {"fitness": scores, name: numbers, ...}
                    out, extra = _split(out, self.name), {
                        k: np.asarray(v, np.float64).reshape(-1) for k, v in out.items()
                        if k != "fitness"}
                fit = np.asarray(out, dtype=np.float64).reshape(-1)
            else:
                fit = np.empty(n, dtype=np.float64)
                for i in range(n):
                    try:
                        out = f(view(pop, i), *keys, **kw)
                        if isinstance(out, dict):
                            fit[i] = float(_split(out, self.name))
                            for k, v in out.items():
                                if k != "fitness":
                                    extra.setdefault(k, np.full(n, np.nan))[i] = float(v)
                        else:
                            fit[i] = float(out)
                    except Exception as exc:  # the loop names the genome that raised
                        exc.genome_index = i  # type: ignore[attr-defined]
                        raise
            if fit.shape != (n,):
                raise ValueError(f"{self.name}: returned {fit.size} scores for {n} genomes")
            return Evaluation(fit, extra=extra)

        # Without `rng` each genome's score is its own, so a generation may be scored in chunks
        # (`--eval-workers`; a batch function must then score each row on its own). One
        # Generator drawn over the whole batch cannot be split without changing the draws.
        return Problem(space=space, evaluate=evaluate, maximize=self.MAXIMIZE,
                       success=self.success, name=self.name,
                       deterministic=self.deterministic,
                       split=None if rng_kw else "genome")

    def _space(self, cfg: Any
               ) -> tuple[GenomeSpace, Callable[[Population, int | None], Any]]:
        space: Any
        view: Callable[[Population, int | None], Any]
        if self.genome == "vector":
            from evorobo.genomes.vector_space import VectorSpace

            space = VectorSpace.from_config(cfg)

            def view(pop: Population, i: int | None) -> np.ndarray:
                x = pop.x.copy() if i is None else pop.x[i].copy()
                x.flags.writeable = False
                return x
        elif self.genome == "gp":
            from evorobo.genomes.gp_functions import FunctionSet, Program
            from evorobo.genomes.gp_space import GPSpace

            pset = self.pset
            assert pset is not None  # __init__ refused genome "gp" without one
            space = GPSpace(pset, cfg)

            def one(pop: Population, i: int) -> Program:
                code = space.tree(pop, i).copy()
                if isinstance(pset, FunctionSet):
                    return pset.compile(code)
                return Program(code, pset.to_text(code), _no_call)

            def view(pop: Population, i: int | None) -> Program | list[Program]:
                return [one(pop, k) for k in range(space.size(pop))] if i is None else one(pop, i)
        else:
            from evorobo.genomes.fsm_space import FSMSpace

            assert self.inputs is not None and self.actions is not None  # as __init__ checked
            space = FSMSpace(int(self.inputs), int(self.actions), cfg)

            def one_machine(pop: Population, i: int) -> Machine:
                s = int(pop.n_states[i])
                return Machine(pop.action[i, :s].astype(np.int64),
                               pop.next[i, :s].astype(np.int64), int(pop.start[i]))

            def view(pop: Population, i: int | None) -> Machine | list[Machine]:
                return ([one_machine(pop, k) for k in range(space.size(pop))] if i is None
                        else one_machine(pop, i))
        return space, view


def _split(out: dict[str, Any], name: str) -> Any:
    if "fitness" not in out:
        raise ValueError(f"{name}: a returned table needs a 'fitness' entry (found "
                         f"{', '.join(map(str, out)) or 'none'})")
    return out["fitness"]


def _no_call(**_: Any) -> Any:
    raise TypeError("this tree's primitive set has no Python functions: use "
                    "evorobo.function_set(...) to call trees")


def _genome_class(kind: str) -> type[Any]:
    from evorobo.genomes.configs import GENOME_KINDS

    return GENOME_KINDS[kind]


def _with_defaults(cls: type[Any], defaults: Mapping[str, Any]) -> type[Any]:
    """A subclass of the genome dataclass `cls` with other defaults (validated like a config)."""
    if not defaults:
        return cls
    section(cls, dict(defaults), "genome")  # unknown key, wrong type, out of range: UserError
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls)}
    new = [(k, hints[k], dataclasses.field(default=tuple(v) if isinstance(v, list) else v,
                                           metadata=fields[k].metadata))
           for k, v in defaults.items()]
    out = dataclasses.make_dataclass(cls.__name__, new, bases=(cls,), frozen=True)
    out.__doc__ = cls.__doc__
    return out


def function_task(fitness: Callable[..., Any], genome: str = "vector", *,
                  maximize: bool = True, batch: bool = False,
                  success: Callable[[np.ndarray], np.ndarray] | None = None,
                  pset: PrimitiveSet | None = None,
                  inputs: int | None = None, actions: int | None = None,
                  config: type | None = None, name: str | None = None,
                  label: str | None = None, deterministic: bool | None = None,
                  data_files: Iterable[str | PurePath] | Callable[..., Any] | None = None,
                  environment: Iterable[str] | Callable[..., Any] | None = None,
                  **genome_defaults: Any) -> FunctionTask:
    """A task from a fitness function over one genome (or a batch: `batch=True`); see the
    module docstring. Assign it to a module attribute named `task` and set `[task] kind` to the
    module's name."""
    return FunctionTask(fitness, genome, maximize, batch, success, pset, inputs, actions, config,
                        name, label, deterministic, genome_defaults, data_files, environment)
