"""Compare the results two evorobo databases hold, ignoring what may differ between two runs
of the same work (timestamps, durations, process ids, provenance): experiments' configs, runs,
every generation's record, elites and checkpoints (population arrays and rng state).

    python tools/compare_results.py before.db after.db     # exit 0 when equal, 1 otherwise

Used to check that a refactor changes no stored result (issue 12). Columns only one of the two
holds (a newer schema's, e.g. experiments.maximize of schema 3) are named, not compared.
"""

from __future__ import annotations

import sqlite3
import sys

# Columns that record when, how long or by whom, not what was computed.
VOLATILE = {"created", "started", "finished", "heartbeat", "lease_until", "seconds",
            "cpu_seconds", "saved", "holder", "committed", "data"}
TABLES = ("experiments", "runs", "generations", "elites", "checkpoints", "segments")


def columns(con: sqlite3.Connection, table: str) -> list[str]:
    return [r[1] for r in con.execute(f"pragma table_info({table})") if r[1] not in VOLATILE]


def rows(con: sqlite3.Connection, table: str, cols: list[str]) -> list[tuple]:
    order = ", ".join(cols[:3])
    return con.execute(f"select {', '.join(cols)} from {table} order by {order}").fetchall()


def main(a: str, b: str) -> int:
    ca = sqlite3.connect(f"file:{a}?mode=ro", uri=True)
    cb = sqlite3.connect(f"file:{b}?mode=ro", uri=True)
    same = True
    for table in TABLES:
        a_cols, b_cols = columns(ca, table), columns(cb, table)
        cols = [c for c in a_cols if c in b_cols]  # a newer schema's added columns: listed
        ra, rb = rows(ca, table, cols), rows(cb, table, cols)
        ok = ra == rb
        same &= ok
        only = sorted(set(a_cols) ^ set(b_cols))
        print(f"{table:12s} {len(ra):7d} rows  {'equal' if ok else 'DIFFERENT'}  "
              f"({len(cols)} columns compared"
              + (f"; in one database only: {', '.join(only)}" if only else "") + ")")
    return 0 if same else 1


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit("usage: python tools/compare_results.py A.db B.db")
    sys.exit(main(sys.argv[1], sys.argv[2]))
