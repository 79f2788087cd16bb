"""Evolution's own stops: `evolution.max_evaluations`, `evolution.stagnation` and
`evolution.max_seconds`, checked after each generation by whatever drives the run (the run
contract's `advance`, `evorobo.AskTell`), for every strategy.

What a stop counts is kept in the run's state (`state.stops`, in its checkpoint), so a resumed run
stops where an uninterrupted one does: `stale`, generations in a row without progress (only with
`stagnation`; with it `best`, NSGA-II's largest hypervolume, or `qd`, MAP-Elites' last QD score),
`seconds`, the wall seconds computed (only with `max_seconds`), and `reason`, the stop that ended
the run. Without these keys `state.stops` stays None and checkpoints are as they were. The
evaluation budget and stagnation are deterministic; a wall-time stop is not (it depends on the
machine), which is why the reason is stored: a run stopped by time is marked so. A run ended by
a per-generation callback (`evorobo.Stop`, see `evorobo.evolve.callbacks`) has the reason
"callback" (`by_callback`), stored and shown the same way.

Progress, for stagnation, is what each strategy improves: the best fitness so far (GA, CMA-ES);
a hypervolume of the front larger than any before (NSGA-II, whose best single fitness means
little); a new cell in the archive, or a better elite in one (MAP-Elites, which goes on filling
cells while its best elite stays put; with the cells unchanged, the QD score rises when an
elite improves, whatever `strategy.qd_worst` is).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import sqlite3

    from evorobo.evolve.params import EvolutionParams
    from evorobo.evolve.strategies.base import State

REASONS = ("max_evaluations", "stagnation", "max_seconds")
CALLBACK = "callback"  # the reason of a run a callback ended (evorobo.evolve.callbacks)


def active(params: EvolutionParams) -> bool:
    """Whether the config sets any of the stops."""
    return any(getattr(params, k) is not None for k in REASONS)


def _same(a: float, b: float) -> bool:
    return a == b or (math.isnan(a) and math.isnan(b))


def _progressed(s: dict, prev, state, record: dict | None) -> bool:
    """Whether the generation made progress (see the module docstring); keeps in `s` what the
    next generation compares with."""
    metrics = (record or {}).get("metrics") or {}
    if "hypervolume" in metrics:  # NSGA-II: a larger hypervolume than ever before
        v, best = float(metrics["hypervolume"]), s.get("best")
        if math.isfinite(v) and (best is None or v > best):
            s["best"] = v
            return True
        return False
    if "qd_score" in metrics:  # MAP-Elites: a new cell, or (the same cells) a better elite
        v, last = float(metrics["qd_score"]), s.get("qd")
        s["qd"] = v
        return metrics.get("new_cells", 0) > 0 or (last is not None and v > last)
    return prev is None or not _same(float(state.best_fitness), float(prev.best_fitness))


def after(params: EvolutionParams, prev: State | None, state: State, seconds: float,
          record: dict | None = None) -> None:
    """Count the generation that made `state` from `prev` (None: generation 0), which took
    `seconds` of wall time and recorded `record`, and end the run (`state.finished`,
    `state.stops["reason"]`) when a stop is reached and the run has not finished by itself."""
    if not active(params):
        return
    base = prev.stops if prev is not None and prev.stops else {}
    s = {k: v for k, v in base.items() if k != "reason"}
    if params.stagnation is not None:
        improved = _progressed(s, prev, state, record) or prev is None
        s["stale"] = 0 if improved else int(s.get("stale", 0)) + 1
    if params.max_seconds is not None:
        s["seconds"] = float(s.get("seconds", 0.0)) + float(seconds)
    if not state.finished:
        reason = None
        if params.max_evaluations is not None and state.evaluations >= params.max_evaluations:
            reason = "max_evaluations"
        elif params.stagnation is not None and s["stale"] >= params.stagnation:
            reason = "stagnation"
        elif params.max_seconds is not None and s["seconds"] >= params.max_seconds:
            reason = "max_seconds"
        if reason is not None:
            state.finished = True
            s["reason"] = reason
    state.stops = s or None


def by_callback(state: State) -> None:
    """End the run after this generation because a callback said so (`evorobo.Stop`), unless it
    has finished by itself: `state.finished`, and the reason "callback" in `state.stops`."""
    if state.finished:
        return
    state.finished = True
    state.stops = {**(state.stops or {}), "reason": CALLBACK}


def reason(state: State) -> str | None:
    """The stop that ended the run (None: it ended by itself, or goes on)."""
    return (state.stops or {}).get("reason")


def reasons_by_run(con: sqlite3.Connection) -> dict[str, dict[int, str]]:
    """{experiment name: {run index: reason}} of the runs a stop ended (the per-run reading of
    `reasons_by_experiment`: the report's runs table shows it)."""
    out: dict = {}
    for name, idx, why in con.execute(
            "SELECT e.name, r.idx, json_extract(c.meta, '$.stops.reason') AS why "
            "FROM checkpoints c JOIN runs r ON r.id = c.run JOIN experiments e "
            "ON e.id = r.experiment WHERE json_valid(c.meta) AND why IS NOT NULL"):
        out.setdefault(str(name), {})[int(idx)] = str(why)
    return out


def reasons_by_experiment(con: sqlite3.Connection) -> dict[str, dict[str, int]]:
    """{experiment name: {reason: runs}} of the runs a stop ended, from the runs' checkpoints in
    a results store's connection (what `status` and the report show)."""
    out: dict = {}
    for name, why, n in con.execute(
            "SELECT e.name, json_extract(c.meta, '$.stops.reason') AS why, COUNT(*) "
            "FROM checkpoints c JOIN runs r ON r.id = c.run JOIN experiments e "
            "ON e.id = r.experiment WHERE json_valid(c.meta) AND why IS NOT NULL "
            "GROUP BY e.name, why ORDER BY why"):
        out.setdefault(str(name), {})[str(why)] = int(n)
    return out
