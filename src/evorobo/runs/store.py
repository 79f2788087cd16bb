"""The results store: one SQLite file (WAL mode) holding experiments, runs and their records.

The batch runner is the only writer. Stored data is JSON or numpy arrays (``np.savez`` bytes,
loaded with ``allow_pickle=False``); never pickle. A file that is not an evorobo database, or has
a schema version this code does not know, is refused with a one-line ``UserError``.
"""

from __future__ import annotations

import functools
import hashlib
import io
import json
import math
import numbers
import os
import socket
import sqlite3
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from evorobo import __version__
from evorobo.errors import UserError

APP = "evorobo"
SCHEMA_VERSION = 3
# Version 2 adds the provenance table, version 3 the fitness direction of each experiment
# (experiments.maximize); an older file is migrated (the table and column added, the direction
# filled in from each experiment's task where it can be imported) when a command opens it for
# writing, and read as it is otherwise.
READABLE_VERSIONS = ("1", "2", "3")
BUSY_TIMEOUT_MS = 30_000

_SCHEMA = """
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
_STRATEGY_SCHEMA = """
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


# ---------------------------------------------------------------------------------------------
# Helpers


def _schema_statements(schema: str = _SCHEMA) -> list[str]:
    # executescript() would commit the open transaction, so the statements run one by one.
    text = "\n".join(line.split("--")[0] for line in schema.splitlines())
    return [s for s in text.split(";") if s.strip()]


def canonical_json(obj) -> str:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=True)


def config_hash(config: dict) -> str:
    """Hash of the resolved config without ``experiment.runs``: adding runs never mixes results,
    because a run's stream depends only on (experiment seed, run index). Nor
    ``experiment.eval_workers``: results do not depend on how many processes score them."""
    c = json.loads(canonical_json(config))
    c.get("experiment", {}).pop("runs", None)
    c.get("experiment", {}).pop("eval_workers", None)  # how many processes score: not results
    return hashlib.sha256(canonical_json(c).encode()).hexdigest()


def _first_difference(old: dict, new: dict, prefix: str = "") -> str:
    """Where two configs differ, for the refusal message (experiment.runs is not compared)."""
    for key in sorted(set(old) | set(new)):
        where = f"{prefix}{key}"
        if where in ("experiment.runs", "experiment.eval_workers"):
            continue
        a, b = old.get(key, "(absent)"), new.get(key, "(absent)")
        if isinstance(a, dict) and isinstance(b, dict):
            found = _first_difference(a, b, where + ".")
            if found:
                return found
        elif a != b:
            show = [json.dumps(v)[:60] for v in (a, b)]
            return f"{where}: stored {show[0]}, now {show[1]}"
    return ""


def arrays_to_bytes(arrays: dict[str, np.ndarray], compress: bool = False) -> bytes:
    buf = io.BytesIO()
    clean = {}
    for name, a in arrays.items():
        a = np.asarray(a)
        if a.dtype.hasobject:
            raise ValueError(f"checkpoint array {name!r} has dtype object; refusing to pickle it")
        clean[name] = a
    (np.savez_compressed if compress else np.savez)(buf, **clean)
    return buf.getvalue()


def arrays_from_bytes(blob: bytes) -> dict[str, np.ndarray]:
    with np.load(io.BytesIO(blob), allow_pickle=False) as z:
        return {name: z[name] for name in z.files}


def _num(x):
    """A float for SQLite; NaN is stored as NULL."""
    if x is None:
        return None
    x = float(x)
    return None if math.isnan(x) else x


def _proc_start(pid: int) -> str:
    """Start time of a process (Linux /proc), so that a reused pid is not taken for the holder."""
    try:
        with open(f"/proc/{pid}/stat", "rb") as f:
            fields = f.read().rsplit(b")", 1)[1].split()
        return fields[19].decode()
    except (OSError, IndexError):
        return "?"


def holder_id() -> str:
    """Identify this process as a claim holder: host, pid, process start time, random token."""
    pid = os.getpid()
    return f"{socket.gethostname()}:{pid}:{_proc_start(pid)}:{os.urandom(4).hex()}"


def holder_dead(holder: str) -> bool:
    """True when the holder is a process on this host that no longer exists. Holders on other
    hosts are never judged dead here: their lease has to expire."""
    try:
        host, pid, start, _ = holder.rsplit(":", 3)
        pid = int(pid)
    except ValueError:
        return False
    if host != socket.gethostname():
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    except PermissionError:
        return False
    return start != "?" and _proc_start(pid) not in (start, "?")


def describe_db_error(exc: BaseException) -> str:
    """One line for an SQLite error: a full disk is a full disk, not a damaged database."""
    msg = str(exc)
    low = msg.lower()
    if "disk is full" in low or "database or disk is full" in low:
        return "the disk is full (no space left to write the database)"
    if "database is locked" in low or "database is busy" in low:
        return ("the database is busy: another command holds its write lock (waited "
                f"{BUSY_TIMEOUT_MS // 1000} s); try again when it has finished")
    if "not a database" in low:
        return "not an evorobo database (not an SQLite file)"
    if "readonly" in low or "read-only" in low:
        return f"cannot write the database: read-only file or file system ({msg})"
    if "unable to open" in low:
        return f"cannot open database ({msg})"
    if "malformed" in low or "corrupt" in low:
        return f"damaged database ({msg})"
    return f"not a readable evorobo database ({msg})"


def _make_parent(path: Path) -> None:
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        raise UserError(f"{path}: cannot create the database: {path.parent} is not a "
                        "directory") from None
    except NotADirectoryError:
        raise UserError(f"{path}: cannot create the database: a parent is not a "
                        "directory") from None
    except OSError as exc:
        raise UserError(f"{path}: cannot create the database folder ({exc.strerror})") from None


def damage_error(path, damage: list[str]) -> UserError | None:
    """One error naming the damaged items (`Store.damage`) of the database at `path`."""
    items = list(dict.fromkeys(damage))
    if not items:
        return None
    shown = "; ".join(items[:3]) + (f"; and {len(items) - 3} more" if len(items) > 3 else "")
    return UserError(f"{path}: damaged content (everything else was read): {shown}")


def config_direction(config: dict) -> bool | None:
    """Whether an experiment's fitness is maximised: `evolution.maximize` where the config
    sets it, else its task's own direction (`MAXIMIZE`, else the task's Problem); None when the
    task cannot be imported here."""
    if not isinstance(config, dict):
        return None
    m = (config.get("evolution") or {}).get("maximize")
    if m is not None:
        return bool(m)
    try:
        from evorobo.tasks.resolve import build_problem, task_module

        task = task_module(config["task"]["kind"])
        m = getattr(task, "MAXIMIZE", None)
        return bool(m) if m is not None else bool(build_problem(config).maximize)
    except Exception:  # a user's task not on this path, a stand-in config
        return None


# ---------------------------------------------------------------------------------------------
# The store


@functools.cache
def _schema_columns() -> dict[str, frozenset[str]]:
    con = sqlite3.connect(":memory:")
    try:
        con.executescript(_SCHEMA)
        tables = [r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type='table'")]
        return {t: frozenset(r[1] for r in con.execute(f"PRAGMA table_info({t})")) for t in tables}
    finally:
        con.close()


class Store:
    """An evorobo results database.

    ``Store(path)`` opens an existing database (an error when the file does not exist);
    ``Store(path, create=True)`` creates it when missing. Either way a file that is not an
    evorobo database, or has an unknown schema version, is refused with a ``UserError``.
    """

    def __init__(self, path, create: bool = False, timeout_ms: int = BUSY_TIMEOUT_MS,
                 readonly: bool = False):
        from evorobo.files import check_path

        check_path(path, "--db")  # a name too long or a link loop: one line, not OSError
        self.path = Path(path)
        self.readonly = readonly and not create
        # Content past `quick_check` that does not parse (a config or genome that is not JSON):
        # the loaders leave it out (None) and say here what and where; commands report it after
        # showing everything else (`damage_error`).
        self.damage: list[str] = []
        self.last_provenance: int | None = None  # the provenance row ensure_experiment added
        # Only stat() here, never open(): closing any descriptor of the database file drops
        # every POSIX lock this process's SQLite connections hold on it (a documented SQLite
        # hazard), and another process then takes itself for the last user, checkpoints and
        # deletes the WAL still in use. The header is checked through SQLite below.
        exists = self.path.exists()
        if not exists and not create:
            raise UserError(f"{self.path}: no such database")
        if exists and self.path.is_dir():
            raise UserError(f"{self.path}: is a directory, not an evorobo database")
        if exists and not self.path.is_file():
            raise UserError(f"{self.path}: not a regular file, not an evorobo database")
        if create:
            _make_parent(self.path)
        self.con = self._connect("rwc" if create else ("ro" if self.readonly else "rw"),
                                 timeout_ms)
        try:
            self.con.execute(f"PRAGMA busy_timeout = {int(timeout_ms)}")
            if create:
                self._create()
            self._check()
            if create:
                self._wal()  # an evorobo file: keep it in WAL mode
            if not self.readonly:
                self.con.execute("PRAGMA synchronous = NORMAL")
            self.con.execute("PRAGMA foreign_keys = ON")
        except sqlite3.DatabaseError as exc:
            self.con.close()
            raise UserError(f"{self.path}: {describe_db_error(exc)}") from None
        except BaseException:
            self.con.close()
            raise

    def _connect(self, mode: str, timeout_ms: int) -> sqlite3.Connection:
        uri = self.path.resolve().as_uri()

        def connect(query: str) -> sqlite3.Connection:
            con = sqlite3.connect(f"{uri}?{query}", uri=True, timeout=timeout_ms / 1000,
                                  isolation_level=None)  # explicit BEGIN/COMMIT only
            try:
                con.execute("SELECT COUNT(*) FROM sqlite_master").fetchone()  # reads the header
            except BaseException:
                con.close()
                raise
            return con

        error = None
        try:
            return connect(f"mode={mode}")
        except sqlite3.DatabaseError as exc:
            error = exc
        # A WAL file on read-only media: a reader cannot make the -shm file. Nobody can write
        # there either, so reading it as immutable is safe.
        if mode == "ro" and not os.access(self.path.parent, os.W_OK):
            try:
                return connect("mode=ro&immutable=1")
            except sqlite3.DatabaseError as exc:
                error = exc
        if mode != "ro" and not (os.access(self.path.parent, os.W_OK)
                                 and (not self.path.exists() or os.access(self.path, os.W_OK))):
            raise UserError(f"{self.path}: cannot write the database: read-only file, folder or "
                            f"file system ({error})")
        raise UserError(f"{self.path}: {describe_db_error(error)}")

    # -- opening ----------------------------------------------------------------------------

    def _wal(self) -> None:
        # WAL is a property of the file: set once, at creation. Changing the journal mode needs
        # a lock the busy handler does not wait for, so wait here.
        deadline = time.monotonic() + BUSY_TIMEOUT_MS / 1000
        while True:
            try:
                mode = self.con.execute("PRAGMA journal_mode").fetchone()[0]
                if mode != "wal":
                    self.con.execute("PRAGMA journal_mode = WAL")
                return
            except sqlite3.OperationalError as exc:
                if "locked" not in str(exc) or time.monotonic() > deadline:
                    raise
                time.sleep(0.05)

    def _tables(self) -> set[str]:
        return {r[0] for r in self.con.execute(
            "SELECT name FROM sqlite_master WHERE type = 'table'")}

    def _create(self) -> None:
        """Make the schema in an empty file. A file with tables is left to `_check`."""
        if self._tables():
            return
        self._wal()
        # Under a write lock, so that two commands creating the same file do not race.
        self.con.execute("BEGIN IMMEDIATE")
        try:
            if not self._tables():
                for stmt in _schema_statements():
                    self.con.execute(stmt)
                self.con.executemany(
                    "INSERT INTO meta (key, value) VALUES (?, ?)",
                    [("app", APP), ("schema_version", str(SCHEMA_VERSION)),
                     ("created_by", __version__)],
                )
            self.con.execute("COMMIT")
        except BaseException:
            self._rollback()
            raise

    def _check(self) -> None:
        if "meta" not in self._tables():
            raise UserError(f"{self.path}: not an evorobo database (no evorobo meta table)")
        meta = dict(self.con.execute("SELECT key, value FROM meta"))
        if meta.get("app") != APP:
            raise UserError(f"{self.path}: not an evorobo database (app marker missing)")
        version = meta.get("schema_version")
        if version not in READABLE_VERSIONS:
            raise UserError(
                f"{self.path}: unknown schema version {version!r} "
                f"(this evorobo {__version__} reads versions {', '.join(READABLE_VERSIONS)})"
            )
        if version in ("1", "2") and not self.readonly:
            self._migrate(version)
            version = str(SCHEMA_VERSION)
        self.schema_version = int(version)
        if not self.readonly and not set(STRATEGY_TABLES) <= self._tables():
            self._add_strategy_tables()
        # Every table and column of the schema must be there (a file written by a pre-release
        # build of version 1 may lack some): a clear refusal, not an SQL error later.
        want = dict(_schema_columns())
        if version == "1":
            want.pop("provenance", None)
        if int(version) < 3:
            want["experiments"] = want["experiments"] - {"maximize"}
        for table, cols in want.items():
            have = {r[1] for r in self.con.execute(f"PRAGMA table_info({table})")}
            missing = sorted(cols - have)
            if missing:
                what = f"table {table!r}" if not have else f"column {table}.{missing[0]}"
                raise UserError(
                    f"{self.path}: schema version {version} but {what} is missing "
                    "(written by a pre-release evorobo); use a new database"
                )

    def _migrate(self, version: str) -> None:
        """Bring a version-1 or -2 file up to date: the provenance table (2), the direction
        column (3), filled in for the experiments whose task can be imported here."""
        self.con.execute("BEGIN IMMEDIATE")
        try:
            if "provenance" not in self._tables():
                for stmt in _schema_statements():
                    if stmt.strip().startswith("CREATE TABLE provenance"):
                        self.con.execute(stmt)
            cols = {r[1] for r in self.con.execute("PRAGMA table_info(experiments)")}
            if "maximize" not in cols:
                self.con.execute("ALTER TABLE experiments ADD COLUMN maximize INTEGER")
            self.con.execute("UPDATE meta SET value = ? WHERE key = 'schema_version'",
                             (str(SCHEMA_VERSION),))
            self.con.execute("COMMIT")
        except BaseException:
            self._rollback()
            raise
        self.fill_directions()

    def fill_directions(self) -> int:
        """Store the fitness direction of every experiment that has none yet, read from its
        task where that can be imported (a migration of older files); returns how many."""
        todo = []
        for exp_id, text in self.con.execute(
                "SELECT id, config FROM experiments WHERE maximize IS NULL").fetchall():
            try:
                m = config_direction(json.loads(text))
            except (ValueError, TypeError):
                m = None
            if m is not None:
                todo.append((int(m), exp_id))
        if todo:
            with self.transaction() as con:
                con.executemany("UPDATE experiments SET maximize = ? WHERE id = ? AND "
                                "maximize IS NULL", todo)
        return len(todo)

    def _add_strategy_tables(self) -> None:
        self.con.execute("BEGIN IMMEDIATE")
        try:
            for stmt in _schema_statements(_STRATEGY_SCHEMA):
                self.con.execute(stmt)
            self.con.execute("COMMIT")
        except BaseException:
            self._rollback()
            raise

    def check_integrity(self) -> None:
        """Full read check (``PRAGMA quick_check``): catches truncated or damaged files."""
        try:
            rows = [r[0] for r in self.con.execute("PRAGMA quick_check")]
        except sqlite3.DatabaseError as exc:
            raise UserError(f"{self.path}: {describe_db_error(exc)}") from None
        if rows != ["ok"]:
            first = " ".join(rows[0].split())  # quick_check's rows hold newlines
            raise UserError(f"{self.path}: damaged database ({first[:200]})")

    def _rollback(self) -> None:
        # Only when a transaction is open: Ctrl-C may land before BEGIN ran or after COMMIT,
        # and a failing ROLLBACK must not replace the interrupt with an SQL error.
        if self.con.in_transaction:
            self.con.execute("ROLLBACK")

    def close(self) -> None:
        self.con.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    @contextmanager
    def transaction(self) -> Iterator[sqlite3.Connection]:
        if self.con.in_transaction:  # left open by Ctrl-C between BEGIN and the try below
            self._rollback()
        self.con.execute("BEGIN IMMEDIATE")
        try:
            yield self.con
        except BaseException:
            self._rollback()
            raise
        else:
            self.con.execute("COMMIT")

    # -- experiments and runs ---------------------------------------------------------------

    def ensure_experiment(self, config: dict, provenance: dict | None = None,
                          maximize: bool | None = None, allow_changed_code: bool = False) -> int:
        """The id of the experiment named in ``config``, created with its runs when new.

        The same name with a different resolved config is refused: results are never mixed.
        Asking for more runs than stored adds the missing runs. ``provenance`` (see
        `evorobo.runs.provenance.collect`) is recorded as a 'created' or 'resumed' event; when
        it holds the user's code (``provenance["code"]``) and that differs from the code of the
        last command that ran the experiment, resuming it (runs still to do) is refused, naming
        what changed, unless ``allow_changed_code`` (then recorded as ``changed_code``).
        ``maximize``: the fitness direction, stored with a new experiment (and with an old one
        that has none).
        """
        exp = config["experiment"]
        name, seed, n_runs = str(exp["name"]), int(exp["seed"]), int(exp["runs"])
        digest = config_hash(config)
        direction = None if maximize is None else int(bool(maximize))
        with self.transaction() as con:
            row = con.execute(
                "SELECT id, config_hash, config FROM experiments WHERE name = ?",
                (name,)).fetchone()
            if row is None:
                cur = con.execute(
                    "INSERT INTO experiments (name, config, config_hash, version, created, "
                    "maximize) VALUES (?, ?, ?, ?, ?, ?)",
                    (name, canonical_json(config), digest, __version__, time.time(),
                     direction),
                )
                exp_id = cur.lastrowid
            else:
                exp_id, stored, stored_config = row
                if stored != digest:
                    where = _first_difference(json.loads(stored_config), config)
                    raise UserError(
                        f"experiment.name: {name!r} is already in {self.path} with a different "
                        f"config ({where}); choose a new experiment.name or another --db"
                    )
                if direction is not None:
                    con.execute("UPDATE experiments SET maximize = ? WHERE id = ? AND "
                                "maximize IS NULL", (direction, exp_id))
            have = con.execute(
                "SELECT COALESCE(MAX(idx) + 1, 0) FROM runs WHERE experiment = ?", (exp_id,)
            ).fetchone()[0]
            if row is not None and provenance is not None:
                todo = con.execute(
                    "SELECT COUNT(*) FROM runs WHERE experiment = ? AND idx < ? AND "
                    "status != 'done'", (exp_id, n_runs)).fetchone()[0] + max(0, n_runs - have)
                # a command with nothing left to run computes nothing with its code: it is not
                # the code the experiment's runs are compared with later
                provenance = {**provenance, "ran": todo > 0}
                if todo and provenance.get("code"):
                    provenance = self._check_code(con, exp_id, name, provenance,
                                                  allow_changed_code)
            con.executemany(
                "INSERT INTO runs (experiment, idx, seed) VALUES (?, ?, ?)",
                [(exp_id, i, seed) for i in range(have, n_runs)],
            )
            if n_runs > have and row is not None:
                con.execute("UPDATE experiments SET config = ? WHERE id = ?",
                            (canonical_json(config), exp_id))
            if provenance is not None:
                cur = con.execute(
                    "INSERT INTO provenance (experiment, event, recorded, data) "
                    "VALUES (?, ?, ?, ?)",
                    (exp_id, "created" if row is None else "resumed", time.time(),
                     canonical_json(provenance)))
                self.last_provenance = cur.lastrowid
        return exp_id

    def _check_code(self, con, exp_id: int, name: str, provenance: dict, allow: bool) -> dict:
        """Refuse (or, allowed, record) code that differs from the code of the last command
        that ran some of the experiment's runs."""
        from evorobo.runs.provenance import code_changes

        old = None
        for (text,) in con.execute("SELECT data FROM provenance WHERE experiment = ? ORDER BY "
                                   "id DESC", (exp_id,)):
            try:
                data = json.loads(text)
            except ValueError:
                continue
            if isinstance(data, dict) and data.get("ran", True):
                old = data.get("code")
                break
        changes = code_changes(old, provenance["code"])
        if not changes:
            return provenance
        if not allow:
            raise UserError(
                f"experiment.name: {name!r} in {self.path} was run with other code "
                f"({'; '.join(changes)}); its runs would measure different functions. Choose "
                "a new experiment.name, or resume it anyway with --allow-changed-code (recorded)")
        return {**provenance, "changed_code": changes}

    def note_provenance(self, row_id: int, key: str, value) -> None:
        """Add `key: value` to the data of one provenance row (e.g. what a command learnt while
        it ran: `numba_seconds`, its Numba compile time)."""
        with self.transaction() as con:
            con.execute("UPDATE provenance SET data = json_set(data, ?, json(?)) WHERE id = ?",
                        (f"$.{key}", canonical_json(value), row_id))

    def provenance(self, experiment=None):
        """One row per command that created or resumed an experiment (its `data` parsed)."""
        import pandas as pd

        cols = ["experiment", "event", "recorded", "data"]
        if self.schema_version < 2:
            return pd.DataFrame(columns=cols)
        sql = ("SELECT e.name AS experiment, p.event, p.recorded, p.data FROM provenance p "
               "JOIN experiments e ON e.id = p.experiment")
        df = self._query(sql, experiment, "e.id, p.id")
        df["data"] = [self._parse(t, f"experiment {n!r}, table provenance: data", dict)
                      for n, t in zip(df["experiment"], df["data"])]
        df = df[df["data"].notna()].reset_index(drop=True)
        return df

    def created_with(self, exp_id: int) -> dict | None:
        """The provenance of the command that created an experiment (None before version 2)."""
        if self.schema_version < 2:
            return None
        row = self.con.execute(
            "SELECT data FROM provenance WHERE experiment = ? AND event = 'created' "
            "ORDER BY id LIMIT 1", (exp_id,)).fetchone()
        return None if row is None else json.loads(row[0])

    def experiment_id(self, name: str) -> int:
        row = self.con.execute("SELECT id FROM experiments WHERE name = ?", (name,)).fetchone()
        if row is None:
            raise UserError(f"{self.path}: no experiment named {name!r}")
        return row[0]

    def experiment_config(self, exp_id: int) -> dict:
        row = self.con.execute("SELECT name, config FROM experiments WHERE id = ?",
                               (exp_id,)).fetchone()
        cfg = self._parse(row[1], f"experiment {row[0]!r}, table experiments: config", dict)
        if cfg is None:
            raise self.damage_error()
        return cfg

    def _where(self, exp_id: int, idx: int | None, table: str) -> str:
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
            raise UserError(f"{self._where(exp_id, idx, 'checkpoints')}: the checkpoint's meta "
                            f"is damaged (not JSON: {type(exc).__name__})") from None
        if not isinstance(meta, dict):
            raise UserError(f"{self._where(exp_id, idx, 'checkpoints')}: the checkpoint's meta "
                            "is damaged (not a JSON object)")
        try:
            arrays = arrays_from_bytes(row[1])
        except Exception as exc:  # BadZipFile, a CRC or a header error, a truncated blob
            raise UserError(f"{self._where(exp_id, idx, 'checkpoints')}: the checkpoint's "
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

    # -- pandas loaders ---------------------------------------------------------------------

    def experiments(self):
        """One row per experiment; ``maximize`` is True, False or None (not stored: a file
        older than schema version 3 whose task could not be read when it was migrated)."""
        import pandas as pd

        direction = "maximize" if self.schema_version >= 3 else "NULL AS maximize"
        df = pd.read_sql_query(
            f"SELECT id, name, version, created, config_hash, config, {direction} "
            "FROM experiments ORDER BY id", self.con)
        df["config"] = [self._parse(t, f"experiment {n!r}, table experiments: config", dict)
                        for n, t in zip(df["name"], df["config"])]
        df["maximize"] = [None if v is None or v != v else bool(v) for v in df["maximize"]]
        df["maximize"] = df["maximize"].astype(object)
        return df

    def runs(self, experiment=None):
        """One row per run (``experiment``: a name or an id; None: all). ``best_genome`` is JSON
        text; ``index`` is the run index."""
        sql = ("SELECT e.name AS experiment, r.idx AS \"index\", r.seed, "
               "'[' || r.seed || ', ' || r.idx || ']' AS seed_entropy, r.status, "
               "r.best_fitness, r.first_success_generation, r.generations_run, r.evaluations, "
               "r.seconds, r.cpu_seconds, r.started, r.finished, r.claims, r.best_text, "
               "r.best_genome "
               "FROM runs r JOIN experiments e ON e.id = r.experiment")
        return self._query(sql, experiment, "e.id, r.idx")

    def generations(self, experiment=None):
        sql = ("SELECT e.name AS experiment, r.idx AS run, g.generation, g.best, g.mean, "
               "g.median, g.worst, g.mean_size, g.success, g.evaluations "
               "FROM generations g JOIN runs r ON r.id = g.run "
               "JOIN experiments e ON e.id = r.experiment")
        df = self._query(sql, experiment, "e.id, r.idx, g.generation")
        df["success"] = df["success"].astype(bool)
        return df

    def elites(self, experiment=None):
        sql = ("SELECT e.name AS experiment, r.idx AS run, l.kind, l.generation, l.rank, "
               "l.fitness, l.text, l.genome FROM elites l JOIN runs r ON r.id = l.run "
               "JOIN experiments e ON e.id = r.experiment")
        df = self._query(sql, experiment, "e.id, r.idx, l.kind, l.generation, l.rank")
        df["genome"] = [self._parse(t, f"experiment {n!r}, run {r}, table elites: genome")
                        for n, r, t in zip(df["experiment"], df["run"], df["genome"])]
        return df

    def _parse(self, text, where: str, kind: type | None = None):
        """JSON text, or None (and a line in `damage`) when it does not parse."""
        try:
            value = json.loads(text)
        except (TypeError, ValueError) as exc:
            self.damage.append(f"{where} is not JSON ({type(exc).__name__})")
            return None
        if kind is not None and not isinstance(value, kind):
            self.damage.append(f"{where} is not a JSON {'object' if kind is dict else kind}")
            return None
        return value

    def damage_error(self) -> UserError | None:
        """One error naming every damaged item the loaders met (None: none met)."""
        return damage_error(self.path, self.damage)

    def has_strategy_tables(self) -> bool:
        return set(STRATEGY_TABLES) <= self._tables()

    def metrics(self, experiment=None):
        """Per-generation numbers of strategies (long form: one row per run, generation, name):
        CMA-ES's sigma, MAP-Elites' coverage and QD score, NSGA-II's hypervolume."""
        import pandas as pd

        if not self.has_strategy_tables():
            return pd.DataFrame(columns=["experiment", "run", "generation", "name", "value"])
        sql = ("SELECT e.name AS experiment, r.idx AS run, m.generation, m.name, m.value "
               "FROM metrics m JOIN runs r ON r.id = m.run "
               "JOIN experiments e ON e.id = r.experiment")
        return self._query(sql, experiment, "e.id, r.idx, m.generation, m.name")

    def archive(self, experiment=None):
        """MAP-Elites archives: one row per elite (position, descriptors, genome parsed)."""
        import pandas as pd

        cols = ["experiment", "run", "cell", "position", "descriptors", "fitness", "generation",
                "text", "genome"]
        if not self.has_strategy_tables():
            return pd.DataFrame(columns=cols)
        sql = ("SELECT e.name AS experiment, r.idx AS run, a.cell, a.position, a.descriptors, "
               "a.fitness, a.generation, a.text, a.genome FROM archive a "
               "JOIN runs r ON r.id = a.run JOIN experiments e ON e.id = r.experiment")
        df = self._query(sql, experiment, "e.id, r.idx, a.cell")
        for c in ("position", "descriptors", "genome"):
            df[c] = [self._parse(v, f"experiment {n!r}, run {r}, table archive: {c}")
                     for n, r, v in zip(df["experiment"], df["run"], df[c])]
        return df

    def front(self, experiment=None):
        """NSGA-II fronts: one row per member of each run's first front (objectives parsed)."""
        import pandas as pd

        cols = ["experiment", "run", "rank", "objectives", "fitness", "text", "genome"]
        if not self.has_strategy_tables():
            return pd.DataFrame(columns=cols)
        sql = ("SELECT e.name AS experiment, r.idx AS run, f.rank, f.objectives, f.fitness, "
               "f.text, f.genome FROM front f JOIN runs r ON r.id = f.run "
               "JOIN experiments e ON e.id = r.experiment")
        df = self._query(sql, experiment, "e.id, r.idx, f.rank")
        for c in ("objectives", "genome"):
            df[c] = [self._parse(v, f"experiment {n!r}, run {r}, table front: {c}")
                     for n, r, v in zip(df["experiment"], df["run"], df[c])]
        return df

    def layouts(self, experiment=None):
        """Each run's archive grid or front objectives (`data` parsed)."""
        import pandas as pd

        if not self.has_strategy_tables():
            return pd.DataFrame(columns=["experiment", "run", "kind", "data"])
        sql = ("SELECT e.name AS experiment, r.idx AS run, l.kind, l.data FROM layouts l "
               "JOIN runs r ON r.id = l.run JOIN experiments e ON e.id = r.experiment")
        df = self._query(sql, experiment, "e.id, r.idx")
        df["data"] = [self._parse(v, f"experiment {n!r}, run {r}, table layouts: data")
                      for n, r, v in zip(df["experiment"], df["run"], df["data"])]
        return df

    def segments(self, experiment=None):
        sql = ("SELECT e.name AS experiment, r.idx AS run, s.first_generation, "
               "s.last_generation, s.holder, s.seconds, s.cpu_seconds, s.committed "
               "FROM segments s "
               "JOIN runs r ON r.id = s.run JOIN experiments e ON e.id = r.experiment")
        return self._query(sql, experiment, "e.id, r.idx, s.first_generation")

    def _query(self, sql: str, experiment, order: str):
        import pandas as pd

        params: tuple = ()
        if experiment is not None:
            if isinstance(experiment, numbers.Integral):  # an experiment id
                exp_id = int(experiment)
            else:
                exp_id = self.experiment_id(str(experiment))
            sql += " WHERE e.id = ?"
            params = (exp_id,)
        return pd.read_sql_query(f"{sql} ORDER BY {order}", self.con, params=params)


def _store_strategy_rows(con, run_id: int, gens: list, result: dict) -> None:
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
