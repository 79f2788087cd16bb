"""How much memory a run will need, checked before anything is allocated.

A population of 10,000,000 genomes (the largest `evolution.population` allowed) or FSMs of
100,000 states in a big population would end in a NumPy out-of-memory traceback minutes into
a run. `check(problem, population, workers)` estimates the need first and refuses, naming both
sizes, when it is more than the machine has free. The estimate: the bytes of one genome as the
genome space stores it (measured on a population of two, made with a generator of its own,
so no run's random numbers are touched), times the population, times `COPIES` (during a
generation the loop holds the population, the selected parents and their children, and a
segment's end writes a checkpoint copy), times the runs computing at once on this machine.
A strategy that keeps more than the population (MAP-Elites' archive: every cell of its grid
is allocated when a run starts) says how much (`memory_bytes` of its driver),
and that is counted too. It is a lower bound of sorts: a task's own simulator memory is not
counted.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from evorobo.errors import UserError

if TYPE_CHECKING:
    from evorobo.evolve.params import EvolutionParams
    from evorobo.evolve.problem import Problem
    from evorobo.genomes.space import GenomeSpace

COPIES = 4
SHARE = 0.8  # refuse above this share of the free memory


def available() -> int | None:
    """Bytes the system can still hand out (MemAvailable), None when unknown."""
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemAvailable:"):
                return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


def size_text(b: float) -> str:
    """A byte count as KiB, MiB or GiB for a message."""
    if b >= 2**30:
        return f"{b / 2**30:.1f} GiB"
    if b >= 2**20:
        return f"{b / 2**20:.0f} MiB"
    return f"{b / 2**10:.1f} KiB"


def _arrays(obj) -> list[np.ndarray]:
    if isinstance(obj, np.ndarray):
        return [obj]
    if isinstance(obj, dict):
        items = obj.values()
    elif isinstance(obj, list | tuple):
        items = obj
    elif hasattr(obj, "__dict__"):  # a dataclass or plain object of arrays
        items = vars(obj).values()
    elif hasattr(obj, "__slots__"):
        items = [getattr(obj, n, None) for n in obj.__slots__]
    else:
        return []
    return [a for v in items for a in _arrays(v) if isinstance(a, np.ndarray)]


def genome_bytes(space: GenomeSpace) -> int:
    """Bytes one genome takes in `space`'s population as the space holds it in memory (padded
    to the widest genome allowed: FSM tables to `max_states`), or what the space says it
    takes at most (`bytes_per_genome()`: GP code rows are made `max_size` wide)."""
    pop = space.init_population(2, np.random.default_rng(0))
    held = sum(a.nbytes for a in _arrays(pop))
    stored = sum(np.asarray(a).nbytes for a in space.to_arrays(pop).values())
    said = getattr(space, "bytes_per_genome", None)
    return max(1, max(held, stored) // 2, int(said()) if callable(said) else 0)


def strategy_bytes(config: dict, problem: Problem,
                   params: EvolutionParams) -> tuple[int, str, str] | None:
    """(bytes, what, key) a run's strategy keeps beside its population (its driver's
    `memory_bytes`: the bytes, what holds them for a message, the key that sizes it), or
    None."""
    from evorobo.evolve.strategies.registry import driver

    fn = getattr(driver(config), "memory_bytes", None)
    return fn(problem, params, genome_bytes(problem.space)) if callable(fn) else None


def check_config(config: dict, problem: Problem, at_once: int = 1) -> int:
    """`check` for a resolved config: its population and what its strategy keeps."""
    from evorobo.evolve.run_contract import evolution_params

    params = evolution_params(config)
    return check(problem, params.population, at_once, strategy_bytes(config, problem, params))


def check(problem: Problem, population: int, at_once: int = 1,
          extra: tuple[int, str, str] | None = None) -> int:
    """The estimated bytes (see the module docstring); a one-line `UserError` when that is
    more than `SHARE` of the memory free now. `extra`: (bytes, what, key) a strategy keeps
    beside the population, per run (`strategy_bytes`); the message names it when it is most
    of the need."""
    per = genome_bytes(problem.space) + 3 * 8  # fitness, success and a sort key per genome
    pop_need = per * int(population) * COPIES
    more = int(extra[0]) if extra else 0
    need = (pop_need + more) * max(1, int(at_once))
    have = available()
    runs = f" x {at_once} runs at once" if at_once > 1 else ""
    if have is not None and need > SHARE * have and more > pop_need:
        raise UserError(f"{extra[2]}: {extra[1]} needs about {size_text(need)} with the "
                        f"population{runs}, more than this machine has free "
                        f"({size_text(have)} available); lower {extra[2]}"
                        f"{' or --workers' if at_once > 1 else ''}")
    if have is not None and need > SHARE * have:
        raise UserError(
            f"evolution.population: {population:,} genomes of {size_text(per)} each need about "
            f"{size_text(need)} ({COPIES} copies during a generation{runs}), more than this "
            f"machine has free ({size_text(have)} available); lower evolution.population or "
            "the genome's size (genome.max_size, genome.states, genome.length), or --workers")
    return need
