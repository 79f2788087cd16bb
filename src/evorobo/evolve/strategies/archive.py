"""What MAP-Elites keeps beside pyribs' archive: its numbers (coverage, QD score), a scheduler
that counts the generations told, and the archive's elites in cell order."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from ribs.archives import GridArchive


def archive_metrics(archive: GridArchive, maximize: bool) -> dict:
    """Coverage, QD score (pyribs' definition), elites, best and mean elite score, summed over
    the scores in sorted order (pyribs' own running sums depend on the order things entered,
    not only on the archive, so a resumed run would differ in the last bits)."""
    obj = np.sort(np.asarray(archive.data("objective"), np.float64))  # one order: the content's
    n = len(obj)
    sign = 1.0 if maximize else -1.0
    return {"coverage": n / archive.cells, "elites": n,
            "qd_score": float(np.sum(obj - archive.qd_score_offset)) if n else 0.0,
            "archive_best": sign * float(obj[-1]) if n else np.nan,
            "archive_mean": sign * float(np.sum(obj)) / n if n else np.nan}


class _Scheduler:
    """pyribs' scheduler, counting the generations told."""

    def __init__(self, scheduler):
        self.scheduler = scheduler
        self.archive = scheduler.result_archive  # the elites (CMA-MAE's learns apart)
        self.told = 0

    def ask(self):
        return self.scheduler.ask()

    def tell(self, objective, measures, generation: int):
        n = len(objective)
        self.scheduler.tell(objective, measures, generation=np.full(n, generation, np.int64))
        self.told += 1


def _rows_of(wanted: np.ndarray, uids: np.ndarray) -> np.ndarray:
    pos = {int(u): i for i, u in enumerate(uids)}
    return np.array([pos[int(u)] for u in wanted], np.int64)


def _elites_in_cell_order(space, archive, pool, pool_uids):
    el = archive.data()
    order = np.argsort(el["index"], kind="stable")
    wanted = el["solution"][order, 0].astype(np.int64)
    rows = _rows_of(wanted, pool_uids)
    return space.take(pool, rows), wanted


def _short(text: str, limit: int = 120) -> str:
    text = " ".join(str(text).split())
    return text if len(text) <= limit else text[: limit - 3] + "..."
