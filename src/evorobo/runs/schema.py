"""The results store's tables: the schema, its versions, and the optional strategy tables."""

from __future__ import annotations

import functools
import sqlite3

APP = "evorobo"
SCHEMA_VERSION = 3
# Version 2 adds the provenance table, version 3 the fitness direction of each experiment
# (experiments.maximize); an older file is migrated (the table and column added, the direction
# filled in from each experiment's task where it can be imported) when a command opens it for
# writing, and read as it is otherwise.
READABLE_VERSIONS = ("1", "2", "3")

SCHEMA = """
CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE experiments (
    id INTEGER PRIMARY KEY,
    name TEXT NOT NULL UNIQUE,
    config TEXT NOT NULL,          -- resolved config, canonical JSON
    config_hash TEXT NOT NULL,     -- sha256 of the config without experiment.runs
    version TEXT NOT NULL,         -- evorobo version that created the experiment
    created REAL NOT NULL,
    maximize INTEGER               -- 1: higher fitness is better, 0: lower, NULL: unknown
);
CREATE TABLE runs (
    id INTEGER PRIMARY KEY,
    experiment INTEGER NOT NULL REFERENCES experiments(id),
    idx INTEGER NOT NULL,
    seed INTEGER NOT NULL,         -- experiment seed; the stream is SeedSequence([seed, idx])
    status TEXT NOT NULL DEFAULT 'pending' CHECK (status IN ('pending', 'running', 'done')),
    claimed_by TEXT,               -- host:pid:start:token of the holder, NULL when free
    lease_until REAL,              -- the claim expires after this time unless renewed
    heartbeat REAL,
    claims INTEGER NOT NULL DEFAULT 0,
    started REAL,
    finished REAL,
    seconds REAL NOT NULL DEFAULT 0,  -- wall seconds computing, summed over segments
    cpu_seconds REAL NOT NULL DEFAULT 0,  -- CPU seconds of the computing process (all threads)
    generations_run INTEGER NOT NULL DEFAULT 0,
    evaluations INTEGER NOT NULL DEFAULT 0,
    best_fitness REAL,
    first_success_generation INTEGER,
    best_genome TEXT,
    best_text TEXT,
    UNIQUE (experiment, idx)
);
CREATE TABLE generations (
    run INTEGER NOT NULL REFERENCES runs(id),
    generation INTEGER NOT NULL,
    best REAL, mean REAL, median REAL, worst REAL, mean_size REAL,
    success INTEGER NOT NULL,
    evaluations INTEGER NOT NULL,
    PRIMARY KEY (run, generation)
);
CREATE TABLE elites (
    run INTEGER NOT NULL REFERENCES runs(id),
    kind TEXT NOT NULL CHECK (kind IN ('best', 'top')),
    generation INTEGER,            -- for 'best' the generation, for 'top' NULL
    rank INTEGER NOT NULL,         -- 0 for 'best', position in the final population for 'top'
    fitness REAL,
    genome TEXT NOT NULL,          -- JSON
    text TEXT,
    UNIQUE (run, kind, generation, rank)
);
CREATE TABLE checkpoints (
    run INTEGER PRIMARY KEY REFERENCES runs(id),
    generation INTEGER,            -- last generation covered by the checkpoint
    meta TEXT NOT NULL,            -- JSON
    arrays BLOB NOT NULL,          -- np.savez bytes
    saved REAL NOT NULL
);
CREATE TABLE segments (            -- audit log: one row per committed segment
    run INTEGER NOT NULL REFERENCES runs(id),
    first_generation INTEGER,
    last_generation INTEGER,
    holder TEXT NOT NULL,
    seconds REAL NOT NULL,
    cpu_seconds REAL NOT NULL,
    committed REAL NOT NULL
);
CREATE TABLE provenance (         -- who created or resumed an experiment, with what
    id INTEGER PRIMARY KEY,
    experiment INTEGER NOT NULL REFERENCES experiments(id),
    event TEXT NOT NULL CHECK (event IN ('created', 'resumed')),
    recorded REAL NOT NULL,
    data TEXT NOT NULL             -- JSON: versions, git commit, platform, command line, host
);
CREATE INDEX runs_experiment ON runs(experiment, status);
CREATE INDEX segments_run ON segments(run);
"""

# What strategies other than the GA keep beside the generations (evorobo.evolve.strategies): an
# additive extension that needs no new schema version (older evorobo ignores these tables), made
# by any command that opens the file for writing; a file without them reads as having none.
STRATEGY_SCHEMA = """
CREATE TABLE IF NOT EXISTS metrics (  -- per generation: sigma, coverage, QD score, hypervolume...
    run INTEGER NOT NULL REFERENCES runs(id),
    generation INTEGER NOT NULL,
    name TEXT NOT NULL,
    value REAL,
    PRIMARY KEY (run, generation, name)
);
CREATE TABLE IF NOT EXISTS archive (  -- MAP-Elites: each run's archive at its last commit
    run INTEGER NOT NULL REFERENCES runs(id),
    cell INTEGER NOT NULL,             -- pyribs' cell index
    position TEXT NOT NULL,            -- JSON: the cell's bin along each descriptor
    descriptors TEXT NOT NULL,         -- JSON: the elite's descriptor values
    fitness REAL,
    generation INTEGER,                -- when the elite entered
    genome TEXT NOT NULL,
    text TEXT,
    PRIMARY KEY (run, cell)
);
CREATE TABLE IF NOT EXISTS front (    -- NSGA-II: each run's first front at its last commit
    run INTEGER NOT NULL REFERENCES runs(id),
    rank INTEGER NOT NULL,             -- position, by the first objective
    objectives TEXT NOT NULL,          -- JSON: the objective values (null: not finite)
    fitness REAL,
    genome TEXT NOT NULL,
    text TEXT,
    PRIMARY KEY (run, rank)
);
CREATE TABLE IF NOT EXISTS layouts (  -- the archive's grid or the front's objectives, per run
    run INTEGER PRIMARY KEY REFERENCES runs(id),
    kind TEXT NOT NULL CHECK (kind IN ('archive', 'front')),
    data TEXT NOT NULL                 -- JSON: descriptors, bins, low, high / objectives, reference
);
"""
STRATEGY_TABLES = ("metrics", "archive", "front", "layouts")


def schema_statements(schema: str = SCHEMA) -> list[str]:
    """The statements of a schema, one by one (comments dropped)."""
    # executescript() would commit the open transaction, so the statements run one by one.
    text = "\n".join(line.split("--")[0] for line in schema.splitlines())
    return [s for s in text.split(";") if s.strip()]


@functools.cache
def schema_columns() -> dict[str, frozenset[str]]:
    """Each table of the schema with its columns (from an in-memory database made with it)."""
    con = sqlite3.connect(":memory:")
    try:
        con.executescript(SCHEMA)
        tables = [r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type='table'")]
        return {t: frozenset(r[1] for r in con.execute(f"PRAGMA table_info({t})")) for t in tables}
    finally:
        con.close()
