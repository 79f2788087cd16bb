"""Callbacks in the batch runner (`evorobo.run_experiment(..., callbacks=[...])`).

Segments are computed by workers; callbacks stay in the runner's process (a logger's open files,
a closure over the user's state), called with each segment's records, in order, before the
segment is stored. A callback's `evorobo.Stop` at generation k is replayed: the segment is
computed again from its first checkpoint up to generation k with `stop_at=k` (the same records,
since a run is deterministic from its checkpoint), and that is what is stored, so the stored run
is the same whatever the workers and the checkpoint interval. A callback that raises ends the
command before its segment is stored: the run keeps its last checkpoint and is resumable.
"""

from __future__ import annotations

import time
from pathlib import Path

from evorobo.errors import UserError
from evorobo.evolve import callbacks as cbs


class RunnerCallbacks:
    """The runner's side of the callbacks of one `run_experiment` call."""

    def __init__(self, callbacks: tuple, config: dict, maximize: bool | None, log: Path):
        self.callbacks, self.maximize, self.log = callbacks, maximize, Path(log)
        self.name = str(config["experiment"]["name"])
        self.best: dict[int, float | None] = {}
        self.last: dict[int, cbs.RunInfo] = {}

    def start(self, idx: int, checkpoint: dict | None) -> None:
        """A run claimed (resumed from `checkpoint`, or new): its best so far."""
        meta = (checkpoint or {}).get("meta") or {}
        best = meta.get("best_fitness") if isinstance(meta, dict) else None
        self.best[idx] = cbs.better(None, None if best is None else float(best), self.maximize)

    def segment(self, idx: int, result: dict) -> int | None:
        """Call the callbacks with each record of a computed segment of run `idx`: the
        generation of the first `Stop` (the run is to end there), or None. A callback's error
        is a one-line UserError naming the experiment, the run and the generation."""
        gens = result["generations"]
        for rec in gens:
            g = int(rec["generation"])
            best = self.best[idx] = cbs.better(self.best.get(idx), rec.get("best"), self.maximize)
            info = cbs.RunInfo(self.name, idx, g, int(rec["evaluations"]), best, self.maximize)
            self.last[idx] = info
            try:
                stop = cbs.call(self.callbacks, cbs.stored_record(rec), info)
            except cbs.CallbackError as exc:
                raise self._failed(exc, idx, g, gens) from None
            if stop is not None:
                return g
        return None

    def ended(self, idx: int) -> None:
        """Run `idx` is stored as finished: each callback's `run_ended`."""
        info = self.last.get(idx)
        if info is not None:
            cbs.run_ended(self.callbacks, info)

    def _failed(self, exc: cbs.CallbackError, idx: int, g: int, gens: list) -> UserError:
        import traceback

        from evorobo.display import shown

        first, last = int(gens[0]["generation"]), int(gens[-1]["generation"])
        log = self.log
        head = (f"== {time.strftime('%Y-%m-%d %H:%M:%S')} experiment {self.name!r}, run {idx}, "
                f"generation {g}: {exc}\n")
        cause = exc.__cause__ if exc.__cause__ is not None else exc
        try:
            with open(log, "a") as f:
                f.write(head + "".join(traceback.format_exception(cause)).rstrip("\n") + "\n\n")
            where = f"traceback in {log}"
        except OSError as err:
            where = f"no log written ({log}: {err.strerror})"
        return cbs.CallbackError(
            f"experiment {shown(self.name)!r}, run {idx}, generation {g}: {exc}; generations "
            f"{first}-{last} of the run were not stored ({where}); the run is resumable (run the "
            f"same call again without the callback, or with it fixed)")
