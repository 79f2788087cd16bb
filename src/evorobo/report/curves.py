"""Fitness over generations or evaluations, summarised over the runs of one experiment: the
median and the interquartile range (25th-75th percentile) of each generation's best (or mean)
fitness, or of the best so far (the best any generation of the run has reached up to there).

A finished run that stopped early (a success with `stop_at_success`) keeps its last value for the
later generations, so that the summary at generation g is over every finished run; a run still in
progress counts only for the generations it has reached (the `n` column says how many runs each
generation's summary is over). Against evaluations (`by_evaluations`), each run is a step
function of its cumulative evaluation count, read on one grid of counts shared by the runs.
"""

from __future__ import annotations

import warnings
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from collections.abc import Iterable

    import pandas as pd

GRID = 300  # evaluation counts a curve against evaluations is read at


def _pivot(gens, runs, column: str, so_far: bool, maximize: bool | None):
    """(generations, float64[generations, runs] with NaN where a run has no value, the run
    indices): a finished run's last value carried on, the best so far where `so_far`."""
    g = gens[["run", "generation", column]].copy()
    g[column] = g[column].astype(np.float64)
    piv = g.pivot_table(index="generation", columns="run", values=column, aggfunc="last",
                        dropna=False)
    lo, hi = int(piv.index.min()), int(piv.index.max())
    piv = piv.reindex(range(lo, hi + 1))
    vals = np.array(piv.to_numpy(dtype=np.float64), copy=True)
    vals[~np.isfinite(vals)] = np.nan
    done = set(runs.loc[runs["status"] == "done", "index"].astype(int)) if len(runs) else set()
    cols = [int(c) for c in piv.columns]
    x = np.arange(lo, hi + 1)
    reached = g.groupby("run")["generation"].max()
    if so_far:
        vals = best_so_far(vals, maximize)
    for j, col in enumerate(cols):
        if col in done:  # carried on after its last generation
            vals[:, j] = _ffill(vals[:, j])
        else:  # in progress: nothing beyond the generation it has reached
            vals[x > int(reached.get(col, hi)), j] = np.nan
    return [int(v) for v in x], vals, cols


def _ffill(col: np.ndarray) -> np.ndarray:
    ok = np.isfinite(col)
    if not ok.any():
        return col
    idx = np.where(ok, np.arange(len(col)), 0)
    np.maximum.accumulate(idx, out=idx)
    out = col[idx]
    out[: int(np.argmax(ok))] = np.nan  # nothing to carry before its first value
    return out


def best_so_far(vals: np.ndarray, maximize: bool | None) -> np.ndarray:
    """Each column's running best (NaN skipped; the direction unknown: the larger)."""
    fill = -np.inf if maximize is not False else np.inf
    acc = (np.fmax if maximize is not False else np.fmin).accumulate(
        np.where(np.isfinite(vals), vals, fill), axis=0)
    return np.where(np.isfinite(acc), acc, np.nan)


def _summary(x: list, vals: np.ndarray, cols: list[int]) -> dict | None:
    n = np.isfinite(vals).sum(axis=1)
    if not n.any():
        return None
    with warnings.catch_warnings():  # points no run has reached: NaN, said by n = 0
        warnings.simplefilter("ignore", RuntimeWarning)
        med = np.nanmedian(vals, axis=1)
        q25, q75 = np.nanpercentile(vals, [25, 75], axis=1)
    return {"x": list(x), "median": _list(med), "q25": _list(q25), "q75": _list(q75),
            "n": [int(k) for k in n],
            "runs": {c: _list(vals[:, j]) for j, c in enumerate(cols)}}


def summarise(gens: pd.DataFrame | None, runs: pd.DataFrame, column: str = "best",
              so_far: bool = False,
              maximize: bool | None = None) -> dict | None:
    """{"generation" (also "x"), "median", "q25", "q75", "n": lists, "runs": {run: list}} by
    generation, or None when there are no finite values. `so_far`: the runs' best so far
    (`maximize` gives the direction)."""
    if gens is None or not len(gens):
        return None
    x, vals, cols = _pivot(gens, runs, column, so_far, maximize)
    out = _summary(x, vals, cols)
    if out is not None:
        out["generation"] = out["x"]
    return out


def by_evaluations(gens: pd.DataFrame | None, runs: pd.DataFrame, column: str = "best",
                   so_far: bool = True,
                   maximize: bool | None = None, points: int = GRID) -> dict | None:
    """The same summary against the cumulative evaluation count (`generations.evaluations`):
    each run's value at a count is its last generation at or before it; a finished run keeps
    its last value beyond its end, a run in progress stops at the count it has reached. The
    grid: `points` counts evenly spread from the first to the last count stored."""
    if gens is None or not len(gens):
        return None
    done = set(runs.loc[runs["status"] == "done", "index"].astype(int)) if len(runs) else set()
    per_run = []
    for run, g in gens.sort_values(["run", "generation"]).groupby("run"):
        ev = g["evaluations"].to_numpy(dtype=np.float64)
        y = g[column].to_numpy(dtype=np.float64).copy()
        y[~np.isfinite(y)] = np.nan
        if so_far:
            y = best_so_far(y[:, None], maximize)[:, 0]
        per_run.append((int(run), ev, y))
    lo = min(float(ev[0]) for _, ev, _ in per_run)
    hi = max(float(ev[-1]) for _, ev, _ in per_run)
    grid = np.unique(np.round(np.linspace(lo, hi, points))) if hi > lo else np.array([lo])
    vals = np.full((len(grid), len(per_run)), np.nan)
    for j, (run, ev, y) in enumerate(per_run):
        k = np.searchsorted(ev, grid, side="right") - 1
        inside = k >= 0
        if run not in done:
            inside &= grid <= ev[-1]
        vals[inside, j] = y[k[inside]]
    return _summary([int(v) for v in grid], vals, [r for r, _, _ in per_run])


def _list(a) -> list:
    return [None if not np.isfinite(v) else float(v) for v in np.asarray(a, dtype=np.float64)]


def final_best(runs: pd.DataFrame) -> dict:
    """The best fitness of the finished runs: median, quartiles, and how many."""
    return quartiles(runs.loc[runs["status"] == "done", "best_fitness"])


def quartiles(values: Iterable[float]) -> dict:
    """{"n", "median", "q25", "q75"} of the finite `values` (None where there are none)."""
    v = np.asarray(list(values), dtype=np.float64)
    v = v[np.isfinite(v)]
    if not len(v):
        return {"n": 0, "median": None, "q25": None, "q75": None}
    q25, med, q75 = np.percentile(v, [25, 50, 75])
    return {"n": int(len(v)), "median": float(med), "q25": float(q25), "q75": float(q75)}
