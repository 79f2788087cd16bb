"""One experiment's statistics from its stored runs: what `evorobo effort` and the studies print."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from evorobo.errors import UserError
from evorobo.stats import effort, rates

if TYPE_CHECKING:
    import pandas as pd

BOOTSTRAP_SEED = 20080101  # fixed, so the bootstrap interval is the same every time it is printed
BOOTSTRAP_RESAMPLES = 2000


def budget(config: dict) -> tuple[int, int]:
    """(population M, generation indices g) of an experiment's config.

    ``evolution.generations`` counts the generations evaluated, the initial population
    (generation 0) included (evorobo.evolve.loop), so a run costs at most M g evaluations.
    """
    try:
        evo = config["evolution"]
        return int(evo["population"]), int(evo["generations"])
    except (KeyError, TypeError, ValueError):
        raise UserError("experiment config has no evolution.population/generations") from None


def summarise(
    name: str,
    runs: pd.DataFrame,
    config: dict[str, Any],
    z: float = 0.99,
    level: float = 0.95,
    method: rates.Method = rates.DEFAULT_METHOD,
    bootstrap: int = BOOTSTRAP_RESAMPLES,
) -> dict[str, Any]:
    """Statistics of the finished runs of one experiment (``runs``: Store.runs() rows).

    Unbounded quantities are None in the result (JSON null), with the reason in ``note``.
    """
    done = runs[runs["status"] == "done"]
    if len(done) == 0:
        raise UserError(f"experiment {name!r} has no finished runs")
    m, g = budget(config)
    fsg = done["first_success_generation"]
    fs = np.where(fsg.isna(), -1, fsg.fillna(-1)).astype(np.int64)
    g = max(g, int(fs.max()) + 1)  # a run that went on past the budget still counts
    n, k = len(fs), int(np.sum(fs >= 0))
    lo, hi = rates.interval(k, n, level, method)
    e = effort.minimum_effort(fs, g, m, z)
    e_lo, e_hi = effort.effort_interval(fs, g, m, z, level)  # Clopper-Pearson, see there
    rng = np.random.default_rng(BOOTSTRAP_SEED)
    boot = effort.bootstrap_effort(fs, g, m, rng, z, level, bootstrap)
    best = done["best_fitness"].to_numpy(dtype=np.float64)
    return {
        "experiment": name,
        "runs": n,
        "successes": k,
        "success_rate": k / n,
        "success_rate_ci": [lo, hi],
        "effort": e.effort,
        "effort_ci": [_finite(e_lo), _finite(e_hi)],
        "effort_generation": e.generation,
        "lee": effort.lee_cost(k, n, m, g),
        "effort_runs_needed": e.runs_needed,
        "effort_ci_bootstrap": [_finite(boot.low), _finite(boot.high)],
        "interval": method,
        "effort_interval": "clopper-pearson",
        "level": level,
        "z": z,
        "population": m,
        "generation_indices": g,
        "best_fitness_mean": float(np.nanmean(best)) if best.size else None,
        "best_fitness_max": float(np.nanmax(best)) if best.size else None,
        "unfinished_runs": int(len(runs) - n),
        "note": e.reason,
    }


def _finite(x: float | None) -> float | None:
    return None if (x is None or math.isinf(x) or math.isnan(x)) else float(x)
