"""Python entry points over the kernel: trial setups, population evaluation, one traced trial.

Eq. 1 (docs/pursuit-model.md): a trial scores (1/T) * integral of alpha * (|X - P| - D)^2 dt
(trapezoid on the integration grid), alpha = sqrt(2) H / D inside the circle and 1 outside; an
individual's fitness is the mean over its N trials (lower is better). Each trial draws its T
uniformly in [t_min, t_max] (rounded to the sensor period) and its start positions uniformly in the
centre region; these and the target's random heading steps are shared by all individuals evaluated
with the same seed (common random numbers), while sensor errors are keyed by individual.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from evorobo.tasks.pursuit import draws, lane_loops
from evorobo.tasks.pursuit.model import MORPH_HIGH, MORPH_LOW, Arena

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

GP_NOISE_SD = 1.0 / 3.0  # deg; G-P disturbance is normal, clipped to +-1 deg (source: +-1 deg)
GP_NOISE_CLIP = 1.0


def _integrator(arena: Arena) -> int:
    return lane_loops.INTEGRATORS[arena.integrator]


def setups(arena: Arena, seed: int, n_trials: int) -> np.ndarray:
    """The start positions, headings and durations of `n_trials` trials from `seed`."""
    return draws.trial_setups(np.uint64(seed), n_trials, arena.sample, arena.t_min, arena.t_max,
                               arena.init_half, arena.diameter + 0.01)


GP_MODES = ("share", "scale")


def develop(morphs_deg: ArrayLike, seed: int, ratio: float, keys: ArrayLike | None = None,
            sd: float = GP_NOISE_SD,
            clip: float = GP_NOISE_CLIP, mode: str = "share") -> np.ndarray:
    """Phenotype angles (degrees) after G-P noise; ratio 0 returns the genotype.

    mode "share" (the study's first reading): a development is disturbed with probability
    `ratio`, each angle then by a normal disturbance of sd `sd` clipped to +-`clip` degrees.
    mode "scale": every development is disturbed, with sd `ratio` * `sd` (clipped to +-`clip`),
    so the ratio scales the disturbance instead of counting the disturbed developments."""
    morphs_deg = np.ascontiguousarray(morphs_deg, dtype=np.float64)
    if ratio <= 0:
        return morphs_deg.copy()
    if mode not in GP_MODES:
        raise ValueError(f"G-P noise mode must be one of {GP_MODES}, got {mode!r}")
    keys = np.arange(len(morphs_deg), dtype=np.int64) if keys is None else keys
    share, sd = (float(ratio), float(sd)) if mode == "share" else (1.0, float(ratio) * sd)
    return draws.gp_noise(morphs_deg, np.asarray(keys, dtype=np.int64), np.uint64(seed),
                           share, sd, float(clip), MORPH_LOW, MORPH_HIGH)


def evaluate(tables: ArrayLike, morphs_deg: ArrayLike, arena: Arena, seed: int, n_trials: int,
             keys: ArrayLike | None = None, gp_ratio: float = 0.0, gp_sd: float = GP_NOISE_SD,
             gp_clip: float = GP_NOISE_CLIP,
             gp_mode: str = "share") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """-> (fitness float64[n], per-trial fitness [n, N], per-trial mean distance [n, N])."""
    tables = np.ascontiguousarray(tables, dtype=np.int8).reshape(-1, 4)
    morphs_deg = np.asarray(morphs_deg, dtype=np.float64).reshape(-1, 6)
    n = len(tables)
    keys = np.arange(n, dtype=np.int64) if keys is None else np.asarray(keys, dtype=np.int64)
    pheno = develop(morphs_deg, seed, gp_ratio, keys, gp_sd, gp_clip, gp_mode)
    fit, dist = lane_loops.evaluate_lanes(_integrator(arena), tables, np.radians(pheno),
                                       arena.pack(), setups(arena, seed, n_trials),
                                       np.uint64(seed), keys)
    return fit.mean(axis=1), fit, dist


def trace(table: ArrayLike, morph_deg: ArrayLike, arena: Arena, seed: int, trial: int = 0,
          key: int = 0) -> tuple[float, float, np.ndarray]:
    """One trial of one individual -> (fitness, mean distance, rows[n_samples, 10])."""
    st = setups(arena, seed, trial + 1)
    return lane_loops.trace_lane(_integrator(arena), np.asarray(table, dtype=np.int8), np.radians(
        np.asarray(morph_deg, dtype=np.float64)), arena.pack(), st[trial], np.uint64(seed), key,
        trial)


def contact_fitness(arena: Arena) -> float:
    """Eq. 1 for a robot held in contact with the target (centre distance = one diameter)."""
    return arena.weight_inside * (arena.diameter - arena.distance) ** 2 if arena.diameter < \
        arena.distance else (arena.diameter - arena.distance) ** 2


def mean_inside(f: float, arena: Arena) -> float:
    """Distance inside the circle that a fitness value corresponds to (inverse of Eq. 1)."""
    return math.sqrt(f / arena.weight_inside)


TARGET_SPEED_SEED = 10**9 + 31
TARGET_SPEED_TRIALS = 50


def target_speed(arena: Arena, seed: int = TARGET_SPEED_SEED,
                 trials: int = TARGET_SPEED_TRIALS) -> dict:
    """The random target's mean speed: the length of its path (its positions at every sensor
    sample joined by straight lines) over the time, in `trials` trials of the arena (their own
    starts and lengths), beside a robot that never moves (its table is STOP throughout). ->
    {"mean_speed": m/s, "top_speed": the case's target speed, "share": their ratio,
    "trials", "seed"}. The walls and a rare push by the standing robot slow it as they would
    in a run."""
    table = np.full(4, 4, dtype=np.int8)  # STOP whatever the sensors read
    morph = np.zeros(6)
    path = seconds = 0.0
    for t in range(trials):
        _, _, rows = trace(table, morph, arena, seed, trial=t, key=0)
        path += float(np.hypot(np.diff(rows[:, 5]), np.diff(rows[:, 6])).sum())
        seconds += (len(rows) - 1) * arena.sample
    mean = path / seconds
    return {"mean_speed": mean, "top_speed": arena.v_target, "share": mean / arena.v_target,
            "trials": trials, "seed": seed}
