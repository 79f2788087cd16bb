"""The store's run table as the batch runner uses it: claims on runs (leases, renewal,
release), checkpoints, and committing a segment's generations, elites and checkpoint in one
transaction."""

from __future__ import annotations

import json
import sqlite3
import time
from contextlib import AbstractContextManager
from typing import TYPE_CHECKING, Any

from evorobo.errors import UserError
from evorobo.runs.encoding import _num, arrays_from_bytes, arrays_to_bytes, canonical_json
from evorobo.runs.holders import holder_dead

if TYPE_CHECKING:
    from pathlib import Path


class StoreRuns:
    """The runs half of `evorobo.runs.store.Store` (which provides `con`, `path` and
    `transaction`)."""

    if TYPE_CHECKING:  # what Store provides
        con: sqlite3.Connection
        path: Path

        def transaction(self) -> AbstractContextManager[sqlite3.Connection]: ...

    def where(self, exp_id: int, idx: int | None, table: str) -> str:
        """Where a piece of an experiment is, for a message: the file, the experiment, the run
        and the table."""
        row = self.con.execute("SELECT name FROM experiments WHERE id = ?", (exp_id,)).fetchone()
        run = "" if idx is None else f", run {idx}"
        return f"{self.path}: experiment {row[0] if row else exp_id!r}{run}, table {table}"

    def run_counts(self, exp_id: int, below: int | None = None) -> dict[str, int]:
        q = "SELECT status, COUNT(*) FROM runs WHERE experiment = ?"
        args: tuple = (exp_id,)
        if below is not None:
            q += " AND idx < ?"
            args += (below,)
        counts = {"pending": 0, "running": 0, "done": 0}
        counts.update(dict(self.con.execute(q + " GROUP BY status", args)))
        return counts

    def progress_counts(self, exp_id: int, below: int) -> tuple[int, int, int]:
        """Of the runs with index < `below`: how many are done, the generations run, and how
        many succeeded (what a resumed command's progress starts from)."""
        done, gens, successes = self.con.execute(
            "SELECT COUNT(*) FILTER (WHERE status = 'done'), COALESCE(SUM(generations_run), 0),"
            " COUNT(first_success_generation) FROM runs WHERE experiment = ? AND idx < ?",
            (exp_id, below)).fetchone()
        return done, gens, successes

    def best_range(self, exp_id: int, below: int) -> tuple:
        """The lowest and the highest best fitness of any stored generation of the runs with
        index < `below` (None, None when there is none)."""
        lo, hi = self.con.execute(
            "SELECT MIN(g.best), MAX(g.best) FROM generations g JOIN runs r ON r.id = g.run "
            "WHERE r.experiment = ? AND r.idx < ?", (exp_id, below)).fetchone()
        return lo, hi

    def experiment_hash(self, name: str) -> tuple[int, str] | None:
        """The id and the config hash of the experiment called `name`, or None."""
        row = self.con.execute("SELECT id, config_hash FROM experiments WHERE name = ?",
                               (name,)).fetchone()
        return None if row is None else (row[0], row[1])

    def resumable_runs(self, exp_id: int, below: int) -> list[int]:
        """The indices (< `below`, in order) of the unfinished runs that have a checkpoint."""
        return [idx for (idx,) in self.con.execute(
            "SELECT r.idx FROM runs r JOIN checkpoints c ON c.run = r.id WHERE r.experiment = ? "
            "AND r.status != 'done' AND r.idx < ? ORDER BY r.idx", (exp_id, below)).fetchall()]

    # -- claims -----------------------------------------------------------------------------

    def claim(self, exp_id: int, holder: str, lease_s: float, below: int) -> int | None:
        """Atomically claim one unfinished run (index < ``below``) that nobody holds, or whose
        holder's lease expired or who died on this host. Returns the run index or None."""
        now = time.time()
        with self.transaction() as con:
            row = con.execute(
                "SELECT id, idx FROM runs WHERE experiment = ? AND status != 'done' AND idx < ? "
                "AND (claimed_by IS NULL OR lease_until < ?) ORDER BY idx LIMIT 1",
                (exp_id, below, now),
            ).fetchone()
            if row is None:  # a holder on this host that died frees its runs at once
                dead = [h for (h,) in con.execute(
                    "SELECT DISTINCT claimed_by FROM runs WHERE experiment = ? AND "
                    "status != 'done' AND idx < ? AND claimed_by IS NOT NULL",
                    (exp_id, below)) if holder_dead(h)]
                if dead:
                    marks = ",".join("?" * len(dead))
                    row = con.execute(
                        f"SELECT id, idx FROM runs WHERE experiment = ? AND status != 'done' "
                        f"AND idx < ? AND claimed_by IN ({marks}) ORDER BY idx LIMIT 1",
                        (exp_id, below, *dead),
                    ).fetchone()
            if row is None:
                return None
            con.execute(
                "UPDATE runs SET status = 'running', claimed_by = ?, lease_until = ?, "
                "heartbeat = ?, claims = claims + 1, started = COALESCE(started, ?) "
                "WHERE id = ?",
                (holder, now + lease_s, now, now, row[0]),
            )
            return row[1]

    def renew(self, exp_id: int, holder: str, lease_s: float) -> None:
        now = time.time()
        with self.transaction() as con:
            con.execute(
                "UPDATE runs SET lease_until = ?, heartbeat = ? WHERE experiment = ? "
                "AND claimed_by = ? AND status = 'running'",
                (now + lease_s, now, exp_id, holder),
            )

    def release(self, exp_id: int, holder: str) -> None:
        """Give back every unfinished claim of ``holder`` (they stay resumable)."""
        with self.transaction() as con:
            con.execute(
                "UPDATE runs SET status = 'pending', claimed_by = NULL, lease_until = NULL "
                "WHERE experiment = ? AND claimed_by = ? AND status = 'running'",
                (exp_id, holder),
            )

    def load_checkpoint(self, exp_id: int, idx: int) -> dict | None:
        row = self.con.execute(
            "SELECT c.meta, c.arrays FROM checkpoints c JOIN runs r ON r.id = c.run "
            "WHERE r.experiment = ? AND r.idx = ?",
            (exp_id, idx),
        ).fetchone()
        if row is None:
            return None
        try:
            meta = json.loads(row[0])
        except (TypeError, ValueError) as exc:
            raise UserError(f"{self.where(exp_id, idx, 'checkpoints')}: the checkpoint's meta "
                            f"is damaged (not JSON: {type(exc).__name__})") from None
        if not isinstance(meta, dict):
            raise UserError(f"{self.where(exp_id, idx, 'checkpoints')}: the checkpoint's meta "
                            "is damaged (not a JSON object)")
        try:
            arrays = arrays_from_bytes(row[1])
        except Exception as exc:  # BadZipFile, a CRC or a header error, a truncated blob
            raise UserError(f"{self.where(exp_id, idx, 'checkpoints')}: the checkpoint's "
                            f"arrays are damaged ({type(exc).__name__})") from None
        return {"meta": meta, "arrays": arrays}

    def commit_segment(self, exp_id: int, idx: int, holder: str, result: dict,
                       seconds: float, lease_s: float, cpu_seconds: float = 0.0) -> bool:
        """Store one segment's records, its checkpoint and (when finished) the final results,
        in one transaction. Returns False, writing nothing, when ``holder`` no longer holds the
        run (its lease expired and another command took it over)."""
        gens = result["generations"]
        ckpt = result["checkpoint"]
        final = result.get("final") if result.get("finished") else None
        # Before the transaction (it may raise). A finished run's last checkpoint is kept, as
        # the final population, compressed (about 20x smaller for GP code arrays).
        blob = arrays_to_bytes(ckpt["arrays"], compress=final is not None)
        meta = canonical_json(ckpt["meta"])
        now = time.time()
        with self.transaction() as con:
            row = con.execute(
                "SELECT id, claimed_by, status FROM runs WHERE experiment = ? AND idx = ?",
                (exp_id, idx),
            ).fetchone()
            if row is None or row[1] != holder or row[2] == "done":
                return False
            run_id = row[0]
            con.executemany(
                "INSERT INTO generations (run, generation, best, mean, median, worst, "
                "mean_size, success, evaluations) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)",
                [(run_id, int(g["generation"]), _num(g["best"]), _num(g["mean"]),
                  _num(g["median"]), _num(g["worst"]), _num(g["mean_size"]),
                  int(bool(g["success"])), int(g["evaluations"])) for g in gens],
            )
            con.executemany(
                "INSERT INTO elites (run, kind, generation, rank, fitness, genome, text) "
                "VALUES (?, 'best', ?, 0, ?, ?, ?)",
                [(run_id, int(g["generation"]), _num(g["best"]),
                  canonical_json(g["best_genome"]), g.get("best_text")) for g in gens],
            )
            _store_strategy_rows(con, run_id, gens, result)
            last_gen = int(gens[-1]["generation"]) if gens else None
            con.execute(
                "INSERT OR REPLACE INTO checkpoints (run, generation, meta, arrays, saved) "
                "VALUES (?, COALESCE(?, (SELECT generation FROM checkpoints WHERE run = ?)), "
                "?, ?, ?)",
                (run_id, last_gen, run_id, meta, blob, now),
            )
            con.execute(
                "INSERT INTO segments (run, first_generation, last_generation, holder, seconds, "
                "cpu_seconds, committed) VALUES (?, ?, ?, ?, ?, ?, ?)",
                (run_id, int(gens[0]["generation"]) if gens else None, last_gen, holder,
                 float(seconds), float(cpu_seconds), now),
            )
            evals = sum(int(g["evaluations"]) for g in gens)
            con.execute(
                "UPDATE runs SET seconds = seconds + ?, cpu_seconds = cpu_seconds + ?, "
                "generations_run = generations_run + ?, evaluations = evaluations + ?, "
                "lease_until = ?, heartbeat = ? WHERE id = ?",
                (float(seconds), float(cpu_seconds), len(gens), evals, now + lease_s, now,
                 run_id),
            )
            if final is not None:
                con.executemany(
                    "INSERT INTO elites (run, kind, generation, rank, fitness, genome, text) "
                    "VALUES (?, 'top', NULL, ?, ?, ?, ?)",
                    [(run_id, k, _num(t["fitness"]), canonical_json(t["genome"]), t.get("text"))
                     for k, t in enumerate(final.get("top") or [])],
                )
                fsg = final.get("first_success_generation")
                con.execute(
                    "UPDATE runs SET status = 'done', claimed_by = NULL, lease_until = NULL, "
                    "finished = ?, best_fitness = ?, first_success_generation = ?, "
                    "generations_run = ?, evaluations = ?, best_genome = ?, best_text = ? "
                    "WHERE id = ?",
                    (now, _num(final["best_fitness"]), None if fsg is None else int(fsg),
                     int(final["generations_run"]), int(final["evaluations"]),
                     canonical_json(final["best_genome"]), final.get("best_text"), run_id),
                )
        return True


def _store_strategy_rows(con: sqlite3.Connection, run_id: int, gens: list[dict[str, Any]],
                         result: dict[str, Any]) -> None:
    """A segment's strategy numbers per generation, and the run's archive or front as they are
    now (replacing the last commit's)."""
    rows = [(run_id, int(g["generation"]), str(k), _num(v))
            for g in gens for k, v in (g.get("metrics") or {}).items()]
    if rows:
        con.executemany("INSERT INTO metrics (run, generation, name, value) VALUES (?, ?, ?, ?)",
                        rows)
    for kind in ("archive", "front"):
        part = result.get(kind)
        if part is None:
            continue
        con.execute(f"DELETE FROM {kind} WHERE run = ?", (run_id,))
        layout = {k: v for k, v in part.items() if k != "rows"}
        con.execute("INSERT OR REPLACE INTO layouts (run, kind, data) VALUES (?, ?, ?)",
                    (run_id, kind, canonical_json(layout)))
        if kind == "archive":
            con.executemany(
                "INSERT INTO archive (run, cell, position, descriptors, fitness, generation, "
                "genome, text) VALUES (?, ?, ?, ?, ?, ?, ?, ?)",
                [(run_id, int(r["cell"]), canonical_json(r["position"]),
                  canonical_json(r["descriptors"]), _num(r["fitness"]), int(r["generation"]),
                  canonical_json(r["genome"]), r.get("text")) for r in part["rows"]])
        else:
            con.executemany(
                "INSERT INTO front (run, rank, objectives, fitness, genome, text) "
                "VALUES (?, ?, ?, ?, ?, ?)",
                [(run_id, k, canonical_json(r["objectives"]), _num(r["fitness"]),
                  canonical_json(r["genome"]), r.get("text")) for k, r in enumerate(part["rows"])])
