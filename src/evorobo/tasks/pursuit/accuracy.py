"""Choosing the integration step: fitness at step dt against RK4 at 1 ms, over random genomes.

The accuracy of a step is the mean over genomes of |F_dt - F_1ms| / F_1ms (relative), where
F_1ms is the fitness under the RK4 integrator at dt = 1 ms (the reference of `rk4.py`) and F_dt
the fitness under the integrator studied (`exact` by default) at dt. The chosen step is the
largest candidate whose accuracy is below `tolerance` (1 %). Genomes are random tables with random
morphologies (uniform over the gene ranges), each over `trials` trials with the usual trial draws
(T in [20, 90] s). Both runs share every random number (same seed, same keys).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from evorobo.tasks.pursuit import sim
from evorobo.tasks.pursuit.model import MORPH_HIGH, MORPH_LOW, Arena

if TYPE_CHECKING:
    from collections.abc import Sequence

CANDIDATES = (0.002, 0.005, 0.01, 0.02, 0.025, 0.05, 0.1)
REFERENCE_DT = 0.001


def random_genomes(genomes: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """`genomes` random (table, morphology) pairs from `seed`."""
    rng = np.random.default_rng(seed)
    tables = rng.integers(0, 5, (genomes, 4)).astype(np.int8)
    morphs = rng.uniform(MORPH_LOW, MORPH_HIGH, (genomes, 6))
    return tables, morphs


def reference_fitness(case: str, tables: np.ndarray, morphs: np.ndarray, seed: int,
                      trials: int, **model: Any) -> np.ndarray:
    """The fitness of each genome under RK4 at the reference step (1 ms)."""
    arena = Arena(case, dt=REFERENCE_DT, integrator="rk4", **model)
    return sim.evaluate(tables, morphs, arena, seed, trials)[0]


def accuracy_row(f: np.ndarray, ref: np.ndarray) -> dict:
    """Relative errors of fitness `f` against the reference `ref`: mean, median, largest, and of
    the mean."""
    rel = np.abs(f - ref) / ref
    return {"mean_rel": float(rel.mean()), "median_rel": float(np.median(rel)),
            "max_rel": float(rel.max()),
            "mean_fitness_rel": float(abs(f.mean() - ref.mean()) / ref.mean())}


def step_study(case: str = "A", genomes: int = 100, trials: int = 4, seed: int = 2024,
               candidates: Sequence[float] = CANDIDATES, tolerance: float = 0.01,
               integrator: str = "exact", **model: Any) -> dict:
    """`evorobo pursuit dt-study`: the error of each candidate step against RK4 at 1 ms, and the
    largest step within `tolerance`."""
    tables, morphs = random_genomes(genomes, seed)
    ref = reference_fitness(case, tables, morphs, seed, trials, **model)
    rows = []
    for dt in candidates:
        arena = Arena(case, dt=dt, integrator=integrator, **model)
        f = sim.evaluate(tables, morphs, arena, seed, trials)[0]
        rows.append({"dt": dt, **accuracy_row(f, ref)})
    ok = [r["dt"] for r in rows if r["mean_rel"] < tolerance]
    return {"case": case, "integrator": integrator, "reference": f"rk4 at {REFERENCE_DT} s",
            **model, "genomes": genomes, "trials": trials, "tolerance": tolerance,
            "rows": rows, "chosen_dt": max(ok) if ok else REFERENCE_DT}
