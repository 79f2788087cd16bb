"""What the report knows of each search strategy (`evolution.strategy` of the stored resolved
config), read from the strategy's class (`evorobo.evolve.strategies.base.Strategy`, found in
the registry): its label, the numbers that head its page and its row in the tables, which
config keys it reads (the comparison lists no other), and whether its curves are read against
evaluations rather than generations. A strategy not installed here is shown by its name with
the final best fitness.

The pages of each strategy's own figures are named by its class (`Strategy.page`:
`evorobo.report.strategy_pages`, `evorobo.report.archive_page`).
"""

from __future__ import annotations

import json
from typing import TYPE_CHECKING

from evorobo.evolve.strategies.base import OPERATOR_KEYS as VARIATION
from evorobo.evolve.strategies.base import SELECTION_KEYS as SELECTION  # noqa: F401
from evorobo.evolve.strategies.base import Measure, Strategy  # noqa: F401  (Measure: public)
from evorobo.report.curves import quartiles

if TYPE_CHECKING:
    from collections.abc import Callable, Iterable

    import pandas as pd

    from evorobo.report.page_parts import ExperimentView

# SELECTION, VARIATION: [evolution] keys that only some strategies read (the GA's selection and
# replacement; the genome operators' rates, unused where a library makes the genomes). Any
# other key (those every strategy reads, and keys a strategy's `ignored_keys` does not name) is
# listed for every strategy.

# a vector genome's own variation, unused where a library makes the vectors
VECTOR_VARIATION = ("sigma", "gene_rate", "crossover", "alpha")


def strategy_of(cfg: dict) -> str:
    """The strategy of a resolved config ("ga" when it names none)."""
    from evorobo.evolve.strategies.registry import name_of

    return name_of(cfg)


def strategy_class(cfg: dict) -> type[Strategy]:
    """The class of the config's strategy (the base class, for a strategy not known here)."""
    from evorobo.evolve.strategies.registry import find

    try:
        cls = find(strategy_of(cfg))
    except Exception:  # an entry point that fails to load: the report still shows the rest
        cls = None
    return Strategy if cls is None else cls


def label(cfg: dict) -> str:
    """The strategy's name as pages show it (e.g. "CMA-ES")."""
    return strategy_class(cfg).label or strategy_of(cfg)


def best_is_fitness(cfg: dict) -> bool:
    """Whether the run with the best fitness is the experiment's best run (not under NSGA-II,
    whose objectives trade against each other: its headline names the run with the largest
    hypervolume instead)."""
    return strategy_class(cfg).best_is_fitness


def uses_library_variation(cfg: dict) -> bool:
    """Whether a library, not the genome's own operators, makes the genomes (CMA-ES; pyribs'
    emitters)."""
    return strategy_class(cfg).uses_library_variation(cfg)


def ignored_keys(cfg: dict) -> tuple[str, ...]:
    """The [evolution] keys the experiment's strategy does not read (its `ignored_keys`, and the
    genome operators' where a library makes the genomes; a strategy not known here: none)."""
    cls = strategy_class(cfg)
    out = tuple(cls.ignored_keys)
    if cls.uses_library_variation(cfg):
        out = out + tuple(k for k in VARIATION if k not in out)
    return out


def evolution_keys(cfg: dict) -> tuple[str, ...]:
    """The [evolution] keys of the experiment's config that its strategy reads."""
    skip = ignored_keys(cfg)
    return tuple(k for k in (cfg.get("evolution") or {}) if k not in skip)


def settings(cfg: dict) -> dict[str, str]:
    """The settings that make the experiment (the comparison's "settings that differ"): the task,
    the genome (less the vector's variation where a library makes the vectors), the
    [evolution] keys its strategy reads and its [strategy] table; values as JSON."""
    out = {}
    skip_genome = VECTOR_VARIATION if (uses_library_variation(cfg) and (
        cfg.get("genome") or {}).get("kind") == "vector") else ()
    evo = evolution_keys(cfg)
    for sec in ("task", "genome", "evolution", "strategy"):
        for k, v in (cfg.get(sec) or {}).items():
            if (sec == "genome" and k in skip_genome) or (sec == "evolution" and k not in evo):
                continue
            out[f"{sec}.{k}"] = json.dumps(v, sort_keys=True)
    if "evolution.strategy" not in out:  # a GA config does not name it
        out["evolution.strategy"] = json.dumps(strategy_of(cfg))
    return out


def differing(all_settings: list[dict[str, str]]) -> list[list[str]]:
    """For each experiment, the keys of its settings that set it apart from the others: those
    whose value differs among the experiments that have the key, and those some other
    experiment does not have (another strategy's keys). In that order, after the strategy: the
    values that differ come before the keys only some strategies read, so that a shortened
    list still shows them."""
    keys = {k for s in all_settings for k in s}
    differs = {k for k in keys if len({o[k] for o in all_settings if k in o}) > 1}
    keys = sorted(keys, key=lambda k: (k != "evolution.strategy", k not in differs,
                                       not k.startswith("strategy."), k))
    out = []
    for s in all_settings:
        out.append([k for k in keys if k in s and (
            k in differs or any(k not in o for o in all_settings))])
    return out


def population_varies(cfg: dict) -> bool:
    """Whether a run's population changes from generation to generation (CMA-ES restarts with a
    larger or smaller population)."""
    return strategy_class(cfg).population_varies(cfg)


def by_evaluations(cfgs: list[dict]) -> bool:
    """Whether curves of these experiments are drawn against evaluations: their strategies or
    populations differ (then a generation is not the same amount of work), or a run's
    population changes."""
    if any(population_varies(c) for c in cfgs):
        return True
    keys = {(strategy_of(c), (c.get("evolution") or {}).get("population")) for c in cfgs}
    return len(keys) > 1


def headline(e: ExperimentView) -> list[dict]:
    """The experiment's headline numbers over its finished runs: [{"label", "n", "median",
    "q25", "q75", "best_run", "best"}] (the run best at it and its value, where a measure has a
    better direction)."""
    done = e.runs[e.runs["status"] == "done"]
    runs = [int(r) for r in done["index"]]
    out = []
    for m in strategy_class(e.cfg).headlines:
        if m.source == "best_fitness":
            values = dict(zip(runs, done["best_fitness"].astype(float)))
        else:
            last = last_metric(e.metrics, m.source)
            values = {r: last[r] for r in runs if r in last}
        row = {"label": m.label, **quartiles(values.values()), "best_run": None, "best": None}
        higher = True if m.better == "higher" else (e.maximize if m.better == "task" else None)
        finite = {r: v for r, v in values.items() if v == v}
        if finite and higher is not None:
            sign = 1.0 if higher else -1.0
            r = max(finite, key=lambda k: (sign * finite[k], -k))  # ties: the first run
            row["best_run"], row["best"] = r, finite[r]
        out.append(row)
    return out


def last_metric(metrics: pd.DataFrame | None, name: str) -> dict:
    """{run: the metric's value at the run's last generation that has it}."""
    if metrics is None or not len(metrics):
        return {}
    m = metrics[metrics["name"] == name]
    if not len(m):
        return {}
    top = m.groupby("run")["generation"].transform("max")
    last = m[m["generation"] == top]
    return {int(r): float(v) for r, v in zip(last["run"], last["value"])}


def names_best(exps: Iterable[ExperimentView]) -> bool:
    """Whether the tables' result column of these experiments is their final best fitness
    (every one a GA or CMA-ES: no `table_headlines`), rather than each strategy's own
    headline."""
    return all(not strategy_class(e.cfg).table_headlines for e in exps)


def result_text(e: ExperimentView, iqr: Callable[[dict], str]) -> str:
    """The experiment's result in a table row: the final best fitness (`iqr(e.final)`), or the
    strategy's headline numbers, each named."""
    wanted = strategy_class(e.cfg).table_headlines
    if not wanted:
        return iqr(e.final)
    rows = {r["label"]: r for r in (e.headline or []) if r["n"]}
    return "; ".join(f"{name} {iqr(rows[name])}" for name in wanted if name in rows) or "–"
