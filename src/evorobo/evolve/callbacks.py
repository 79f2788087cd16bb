"""Per-generation callbacks: Python objects (never config) called after every generation of a run
by whatever drives it (`evorobo.run_experiment`, `evorobo.run_segment`, `evorobo.AskTell`).

    def watch(record, run):                 # record: the generation as stored; run: a RunInfo
        print(run.experiment, run.run, record["generation"], record["best"])
        if run.best_so_far is not None and run.best_so_far < 1e-6:
            return evorobo.Stop              # end the run here (its reason: "callback")

    evorobo.run_experiment(config, "results/x.db", callbacks=[watch])

A callback returns None to go on, or `evorobo.Stop` (the class or an instance) to end its run
after this generation: the run is stored as finished, with the reason "callback" (shown by
`evorobo status` and the report, as `evolution.max_evaluations` and the other stops are). Every
callback is called for the generation, in order, before the run stops. Any other return value
is refused (a one-line error: `True` might mean "stop" or "go on"). A callback that raises ends
the run with one line naming the callback and its exception; nothing half-written is stored and
the run is resumable (run it again without the callback, or with it fixed).

Callbacks do not change the experiment (its name, its config hash, its results): a run resumed
without them, or with others, goes on as before. A stop is deterministic where the callback's
decision is (it depends only on the records): a run stopped at generation k is the same stored
run whatever the workers or the checkpoint interval.

Optional methods: `run_ended(run)`, called once a run has finished (by itself, by a stop or by a
callback), and `close()`, called when the call that ran the experiment returns or fails (a
logger flushes its files there: see `evorobo.loggers`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from typing import Any

from evorobo.errors import UserError

RECORD_KEYS = ("generation", "evaluations", "best", "mean", "median", "worst", "mean_size",
               "success")


class Stop:
    """Returned by a callback (the class itself, or `Stop("why")`) to end its run after this
    generation; the run's stored reason is "callback"."""

    def __init__(self, why: str = ""):
        self.why = str(why)

    def __repr__(self) -> str:
        return f"Stop({self.why!r})"


class CallbackError(UserError):
    """A callback raised, or returned something other than None or `Stop`."""


@dataclass(frozen=True)
class RunInfo:
    """A read-only view of the run a callback is called for: the experiment's name, the run's
    index, the generation just recorded, the evaluations so far, the best fitness so far (over
    the generations computed in this call and, once resumed, from the checkpoint; None when
    unknown) and the fitness direction (None when unknown)."""

    experiment: str
    run: int
    generation: int
    evaluations: int
    best_so_far: float | None
    maximize: bool | None


Callback = Callable[[dict[str, Any], RunInfo], Any]
"""`callback(record, run)`, returning None (go on) or `Stop` (end the run); it may have the
optional methods `run_ended(run)` and `close()`."""


def check(callbacks: Iterable[Callback] | None) -> tuple[Callback, ...]:
    """The callbacks as a tuple (None: none); anything but an iterable of callables is a
    one-line UserError."""
    if callbacks is None:
        return ()
    if callable(callbacks) or isinstance(callbacks, str | bytes | Mapping) or \
            not isinstance(callbacks, Iterable):
        raise UserError(f"callbacks: a list of callables, found {type(callbacks).__name__} "
                        f"(write callbacks=[fn])")
    out = tuple(callbacks)
    for cb in out:
        if not callable(cb):
            raise UserError(f"callbacks: {cb!r} is not callable (a callback is called as "
                            f"callback(record, run))")
    return out


def name_of(cb: object) -> str:
    """A callback's name for messages: its function's qualified name, else its class's."""
    name = getattr(cb, "__qualname__", None) or getattr(cb, "__name__", None)
    return str(name).rpartition("<locals>.")[2] if name else type(cb).__name__


def _num(x: float | None) -> float | None:
    """As the store keeps a number: a float, NaN as None."""
    if x is None:
        return None
    x = float(x)
    return None if math.isnan(x) else x


def stored_record(rec: Mapping[str, Any]) -> dict[str, Any]:
    """A generation's record as the store keeps it (what callbacks get, and what `evorobo log`
    replays): generation, evaluations (the run's so far), best, mean, median, worst, mean_size
    (NaN: None), success, and the strategy's `metrics` ({name: value}, possibly empty)."""
    out: dict[str, Any] = {"generation": int(rec["generation"]),
                           "evaluations": int(rec["evaluations"])}
    for k in ("best", "mean", "median", "worst", "mean_size"):
        out[k] = _num(rec.get(k))
    out["success"] = bool(rec.get("success"))
    out["metrics"] = {str(k): _num(v) for k, v in (rec.get("metrics") or {}).items()}
    return out


def better(best: float | None, value: float | None, maximize: bool | None) -> float | None:
    """The best so far after `value` (None and NaN never win; an unknown direction keeps the
    last value)."""
    if value is None or value != value:
        return best
    if best is None or maximize is None:
        return value
    return max(best, value) if maximize else min(best, value)


def call(callbacks: tuple[Callback, ...], record: dict[str, Any], run: RunInfo) -> Stop | None:
    """Call each callback with (a copy of) the record and the run; the first `Stop` returned
    (every callback is called), or None. A callback that raises, or returns anything else, is a
    `CallbackError` naming it."""
    stop = None
    for cb in callbacks:
        rec = {**record, "metrics": dict(record.get("metrics") or {})}
        try:
            out = cb(rec, run)
        except Exception as exc:
            text = " ".join(str(exc).split())[:300]
            raise CallbackError(f"callback {name_of(cb)!r} raised {type(exc).__name__}"
                                f"{': ' + text if text else ''}") from exc
        if out is Stop or isinstance(out, Stop):
            stop = stop or (out if isinstance(out, Stop) else Stop())
        elif out is not None:
            raise CallbackError(f"callback {name_of(cb)!r} returned {out!r:.60}: return None to "
                                f"go on or evorobo.Stop to end the run")
    return stop


def run_ended(callbacks: tuple[Callback, ...], run: RunInfo) -> None:
    """Each callback's optional `run_ended(run)`."""
    for cb in callbacks:
        fn: Callable[[RunInfo], object] | None = getattr(cb, "run_ended", None)
        if fn is None:
            continue
        try:
            fn(run)
        except Exception as exc:
            raise CallbackError(f"callback {name_of(cb)!r}: run_ended raised "
                                f"{type(exc).__name__}: {exc}") from exc


def close(callbacks: tuple[Callback, ...]) -> None:
    """Each callback's optional `close()` (all are tried; the first error is raised after)."""
    first = None
    for cb in callbacks:
        fn = getattr(cb, "close", None)
        if fn is None:
            continue
        try:
            fn()
        except Exception as exc:
            first = first or CallbackError(f"callback {name_of(cb)!r}: close raised "
                                           f"{type(exc).__name__}: {exc}")
    if first is not None:
        raise first
