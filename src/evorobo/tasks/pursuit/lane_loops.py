"""The lane loops of the pursuit arena: a population x trials of lanes in one parallel (`prange`)
call, and one lane with its trace, for either integrator (`EXACT`: `kernel._lane`, `RK4`:
`rk4._lane`; `Arena.integrator` names it, `INTEGRATORS` maps the name).

One loop serves both lanes: Numba cannot cache a loop that is handed its lane function, and
the branch on the integrator is taken once per lane (a lane is a whole trial).

Numba's cache of a function is keyed by its own source file only, and the loops' compiled code
holds the lanes': a change to `kernel.py`, `rk4.py`, `lane.py` or `draws.py` must change this file
too (this paragraph was last edited for the sensor and target readings never tried
before), or the loops keep running the old lanes from `__pycache__`."""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from evorobo.tasks.pursuit.kernel import _lane as _exact_lane
from evorobo.tasks.pursuit.rk4 import _lane as _rk4_lane

EXACT, RK4 = 0, 1
INTEGRATORS = {"exact": EXACT, "rk4": RK4}


@njit(cache=True)
def _one(integrator, table, morph, P, setup, seed, key, trial, trace, rec):
    if integrator == RK4:
        return _rk4_lane(table, morph, P, setup, seed, key, trial, trace, rec)
    return _exact_lane(table, morph, P, setup, seed, key, trial, trace, rec)


@njit(cache=True, parallel=True)
def evaluate_lanes(integrator: int, tables: np.ndarray, morphs: np.ndarray, P: np.ndarray,
                   setups: np.ndarray, seed: int | np.uint64,
                   keys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """tables int8[n, 4] (index 2L+R), morphs float64[n, 6] radians, setups float64[m, 7];
    returns (fitness, mean distance), each float64[n, m]. The RK4 lanes step by P[P_DT]."""
    n = tables.shape[0]
    m = setups.shape[0]
    fit = np.empty((n, m))
    dist = np.empty((n, m))
    dummy = np.zeros((1, 10))
    for lane in prange(n * m):
        i = lane // m
        j = lane - i * m
        f, d = _one(integrator, tables[i], morphs[i], P, setups[j], seed, keys[i], j, dummy,
                    False)
        fit[i, j] = f
        dist[i, j] = d
    return fit, dist


@njit(cache=True)
def trace_lane(integrator: int, table: np.ndarray, morph: np.ndarray, P: np.ndarray,
               setup: np.ndarray, seed: int | np.uint64, key: int,
               trial: int) -> tuple[float, float, np.ndarray]:
    """One lane with a row per sensor sample (columns `kernel.TRACE_COLS`)."""
    trace = np.zeros((int(setup[6]), 10))
    f, d = _one(integrator, table, morph, P, setup, seed, key, trial, trace, True)
    return f, d, trace
