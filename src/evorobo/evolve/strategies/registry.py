"""The registry of the search strategies behind `evolution.strategy`: `STRATEGIES`, one dict of
name -> `Strategy` subclass (or "module:Class", imported when first asked for). Everything else
reads it: the config's choices, `evorobo config show`, the runner, checkpoints, the report and
`evorobo status`.

Adding an algorithm is one file (a `Strategy` subclass, see `evorobo.evolve.strategies.base`
and docs/strategies.md) and one line: an entry here for one that comes with evorobo;
`register(MyStrategy)` in your own module for one of yours, run in this process; or an entry
point in the `evorobo.strategies` group (`[project.entry-points."evorobo.strategies"]
my-es = "mypkg.my_es:MyES"`) so that worker processes and the command line find it too.

A config's `[strategy]` table holds the chosen strategy's own keys (its `config_class`, like
`[task]` for a task kind); the resolved config has it only for a strategy with a config class,
so GA configs and their hashes stay as they were. `driver(config)` is the strategy object that
runs a resolved config's generations.

Each strategy reads only its own checkpoints: `checkpoint_version(name)` is the version its
`to_checkpoint` writes (the class's `VERSION`), and `check_checkpoint(config, problem,
checkpoint)` reads a stored checkpoint with the config's own strategy before any worker gets it
(a resume runs nothing when it would fail).
"""

from __future__ import annotations

import contextlib
import contextvars
import functools
import importlib
import json
from collections.abc import Iterable, Iterator
from typing import TYPE_CHECKING, Any, TypeVar

from evorobo.errors import UserError

if TYPE_CHECKING:
    import importlib.metadata

    from evorobo.evolve.params import EvolutionParams
    from evorobo.evolve.problem import Problem
    from evorobo.evolve.strategies.base import Strategy

    NAMES: tuple[str, ...]  # (module `__getattr__` below: the names at the time of asking)

_S = TypeVar("_S", bound="Strategy")

# name -> the Strategy subclass, or "module:Class" (imported on first use, then the class).
STRATEGIES: dict[str, type[Strategy] | str] = {
    "ga": "evorobo.evolve.strategies.ga:GA",
    "cmaes": "evorobo.evolve.strategies.cmaes:CMAES",
    "map-elites": "evorobo.evolve.strategies.map_elites:MapElites",
    "nsga2": "evorobo.evolve.strategies.nsga2:NSGA2",
}
BUILTIN = tuple(STRATEGIES)  # those that come with evorobo (docs/config-keys.md lists them)
DEFAULT = "ga"  # a config that names no strategy
ENTRY_POINT_GROUP = "evorobo.strategies"
# The `[evolution]` keys every strategy reads (the loop's records, final summary and score
# checks); those that vary genomes are read by NSGA-II and MAP-Elites' "genome" emitter
# (`Strategy.evolution_keys`). A config that gives a key its strategy does not read is refused
# (`unused_keys`) unless at its default (a resolved config lists every key).
SHARED_KEYS = ("strategy", "population", "generations", "maximize", "stop_at_success", "top_k",
               "non_finite", "max_evaluations", "stagnation", "max_seconds")  # evolve/stops.py
VARIATION_KEYS = ("crossover", "mutation", "reproduction", "crossover_op", "mutation_op",
                  "variation")
_DRIVERS: dict[str, Strategy] = {}
# True while a checkpoint is only read to check it (`check_checkpoint`): the live library object
# a strategy keeps for the resume that follows stays where it is (`base.live_take`).
_PEEKING: contextvars.ContextVar[bool] = contextvars.ContextVar("peeking", default=False)


@contextlib.contextmanager
def peeking() -> Iterator[None]:
    """Within the block, `from_checkpoint` takes no live object (a check, not a resume)."""
    token = _PEEKING.set(True)
    try:
        yield
    finally:
        _PEEKING.reset(token)


def _is_strategy(obj: object) -> bool:
    """A `Strategy` subclass (told by what the runner calls: this module imports no strategy,
    so that `evorobo.evolve.params` can read the names)."""
    return isinstance(obj, type) and bool(getattr(obj, "name", "")) and all(
        callable(getattr(obj, m, None)) for m in ("start", "ask", "tell", "init", "step",
                                                 "to_checkpoint", "from_checkpoint",
                                                 "final_summary", "store_rows", "check"))


@functools.cache
def entry_point_strategies() -> dict[str, importlib.metadata.EntryPoint]:
    """`{name: EntryPoint}` of the `evorobo.strategies` group (read once a process)."""
    import importlib.metadata

    return {ep.name: ep for ep in importlib.metadata.entry_points(group=ENTRY_POINT_GROUP)}


def names() -> tuple[str, ...]:
    """Every strategy name a config may give: the registry's, then the entry points'."""
    return tuple(STRATEGIES) + tuple(n for n in entry_point_strategies() if n not in STRATEGIES)


def __getattr__(attr: str) -> tuple[str, ...]:
    if attr == "NAMES":  # the names at the time of asking (a registered strategy included)
        return names()
    raise AttributeError(f"module {__name__!r} has no attribute {attr!r}")


def register(cls: type[_S]) -> type[_S]:
    """Add the `Strategy` subclass `cls` under `cls.name` (the one line that makes a strategy of
    your own known in this process; returns `cls`, so it also serves as a decorator)."""
    if not _is_strategy(cls):
        raise TypeError(f"register: {cls!r} is not a Strategy subclass with a name")
    STRATEGIES[cls.name] = cls
    _DRIVERS.clear()
    return cls


def find(name: str) -> type[Strategy] | None:
    """The `Strategy` subclass named `name`, or None when none is known (a stored experiment
    of a strategy not installed here)."""
    entry = STRATEGIES.get(name)
    if entry is None:
        ep = entry_point_strategies().get(name)
        if ep is None:
            return None
        try:
            entry = ep.load()
        except Exception as exc:
            raise UserError(f"evolution.strategy: entry point {name!r} ({ep.value}) failed to "
                            f"load: {type(exc).__name__}: {exc}") from None
    if isinstance(entry, str):
        module, _, attr = entry.partition(":")
        entry = getattr(importlib.import_module(module), attr)
    if not _is_strategy(entry):
        raise UserError(f"evolution.strategy: {name!r} names {entry!r}, not a Strategy class")
    STRATEGIES[name] = entry  # imported once
    return entry


def get(name: str) -> type[Strategy]:
    """The `Strategy` subclass named `name` (UserError when none is)."""
    cls = find(name)
    if cls is None:
        raise UserError(f"evolution.strategy: unknown strategy {name!r} (one of "
                        f"{', '.join(names())})")
    return cls


def name_of(config: dict[str, Any]) -> str:
    """The strategy of a resolved config (`DEFAULT` when it names none)."""
    return str((config.get("evolution") or {}).get("strategy", DEFAULT))


def checkpoint_version(name: str) -> int:
    """The checkpoint version strategy `name` writes and reads."""
    return int(get(name).VERSION)


def check_checkpoint(config: dict[str, Any], problem: Problem,
                     checkpoint: dict[str, Any]) -> None:
    """Read `checkpoint` with the resolved config's strategy, as a resume will (UserError when
    it is another strategy's or another version's; KeyError, ValueError... when damaged). The
    live library object a process keeps for a resume is left where it is."""
    name = name_of(config)
    meta = checkpoint.get("meta") if isinstance(checkpoint, dict) else None
    if not isinstance(meta, dict):
        raise ValueError("the checkpoint has no meta")
    stored, version, want = meta.get("strategy", DEFAULT), meta.get("version"), \
        checkpoint_version(name)
    if stored != name or version != want:
        raise UserError(f"a checkpoint of strategy {stored!r} version {version!r}; strategy "
                        f"{name!r} reads version {want} (resume it with the evorobo version that "
                        f"wrote it)")
    with peeking():
        driver(config).from_checkpoint(problem, checkpoint)


def config_class(name: str) -> type | None:
    """The dataclass of a strategy's `[strategy]` keys (None: it has none)."""
    return get(name).config_class


def resolve(evo: EvolutionParams, raw_evolution: dict[str, Any] | None, raw_strategy: Any,
            genome_kind: str, genome: Any) -> tuple[EvolutionParams, dict[str, Any] | None]:
    """(EvolutionParams, the resolved `[strategy]` table or None for a strategy without one).
    Checks what can be checked from the config alone (the genome kind a strategy needs)."""
    from evorobo.config import section, to_dict

    name = evo.strategy
    cls = config_class(name)
    if cls is None:
        if raw_strategy:
            having = [n for n in names() if config_class(n) is not None]
            raise UserError("strategy: a [strategy] table needs evolution.strategy = "
                            + _or_list(having) + f" (it is \"{name}\")")
        return evo, None
    cfg = section(cls, raw_strategy, "strategy")
    unused_keys(name, cfg, raw_evolution, genome_kind, evo)
    adjust = getattr(cls, "adjust", None)  # a strategy's own defaults and checks
    if callable(adjust):
        evo = adjust(evo, dict(raw_evolution or {}), genome_kind, genome)
    return evo, to_dict(cfg)


def _or_list(items: Iterable[str]) -> str:
    q = [f'"{n}"' for n in items]
    return q[0] if len(q) == 1 else ", ".join(q[:-1]) + " or " + q[-1]


def evolution_keys(name: str, cfg: Any = None, genome_kind: str | None = None
                   ) -> tuple[str, ...]:
    """The `[evolution]` keys strategy `name` reads (with its `[strategy]` dataclass `cfg`, for
    a strategy whose keys depend on it: MAP-Elites' emitter): its class's `evolution_keys`."""
    return tuple(get(name).evolution_keys(cfg, genome_kind))


def unused_keys(name: str, cfg: Any, raw_evolution: dict[str, Any] | None, genome_kind: str,
                evo: EvolutionParams | None = None) -> None:
    """Refuse `[evolution]` keys a config gives that strategy `name` does not read. With `evo`
    (the section as read), one given at its default is not refused: a resolved config lists
    every key, and resolving it again must give it back."""
    used = set(evolution_keys(name, cfg, genome_kind))
    default = None if evo is None else type(evo)()  # EvolutionParams()
    extra = [k for k in (raw_evolution or {}) if k not in used and (
        evo is None or not hasattr(default, k) or getattr(evo, k) != getattr(default, k))]
    if not extra:
        return
    how = getattr(config_class(name), "variation_note", None)
    note = f" {how(cfg, genome_kind)}" if callable(how) else ""
    them = "it" if len(extra) == 1 else "them"
    raise UserError(f"{', '.join(f'evolution.{k}' for k in extra)}: not read by "
                    f"evolution.strategy \"{name}\"{note}; remove {them} (it reads "
                    f"{', '.join(evolution_keys(name, cfg, genome_kind))})")


def strategy_config(config: dict[str, Any]) -> Any:
    """The `[strategy]` dataclass of a resolved config (None for a strategy without one)."""
    from evorobo.config import section

    cls = config_class(name_of(config))
    if cls is None:
        return None
    return section(cls, config.get("strategy"), "strategy")


def driver(config: dict[str, Any]) -> Strategy:
    """The strategy object that runs a resolved config's generations (made once per config and
    kept: a strategy may keep live library objects for the resumes of this process)."""
    key = json.dumps([config.get(k) for k in ("evolution", "genome", "strategy")],
                     sort_keys=True)
    found = _DRIVERS.get(key)
    if found is None:
        found = get(name_of(config))(strategy_config(config), config)
        if len(_DRIVERS) > 32:
            _DRIVERS.clear()
        _DRIVERS[key] = found
    return found


def check(config: dict[str, Any], problem: Problem, params: EvolutionParams) -> None:
    """A strategy's checks against the task's Problem, before anything runs."""
    driver(config).check(problem, params)
