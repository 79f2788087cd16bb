"""The results store: one SQLite file (WAL mode) holding experiments, runs and their records.

The batch runner is the only writer. Stored data is JSON or numpy arrays (``np.savez`` bytes,
loaded with ``allow_pickle=False``); never pickle. A file that is not an evorobo database, or has
a schema version this code does not know, is refused with a one-line ``UserError``.
"""

from __future__ import annotations

import json
import os
import sqlite3
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from evorobo import __version__
from evorobo.errors import UserError
from evorobo.runs.encoding import _first_difference, canonical_json, config_hash
from evorobo.runs.reading import StoreReading
from evorobo.runs.schema import (
    APP,
    READABLE_VERSIONS,
    SCHEMA_VERSION,
    STRATEGY_SCHEMA,
    STRATEGY_TABLES,
    schema_columns,
    schema_statements,
)
from evorobo.runs.store_runs import StoreRuns

BUSY_TIMEOUT_MS = 30_000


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

class Store(StoreReading, StoreRuns):
    """An evorobo results database.

    ``Store(path)`` opens an existing database (an error when the file does not exist);
    ``Store(path, create=True)`` creates it when missing. Either way a file that is not an
    evorobo database, or has an unknown schema version, is refused with a ``UserError``.
    """

    def __init__(self, path: str | os.PathLike[str], create: bool = False,
                 timeout_ms: int = BUSY_TIMEOUT_MS, readonly: bool = False) -> None:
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
                for stmt in schema_statements():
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
        want = dict(schema_columns())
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
                for stmt in schema_statements():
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
            for stmt in schema_statements(STRATEGY_SCHEMA):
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

    def __enter__(self) -> Store:
        return self

    def __exit__(self, *exc: object) -> None:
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
                exp_id: int = cur.lastrowid  # type: ignore[assignment]  # an INSERT's: an int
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
                if todo and provenance.get("scored_by"):
                    self._check_scorer(con, exp_id, name, provenance["scored_by"])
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

    def _check_code(self, con: sqlite3.Connection, exp_id: int, name: str,
                    provenance: dict[str, Any], allow: bool) -> dict[str, Any]:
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
            # the last command that ran runs and recorded code (an AskTell of an older
            # version recorded none: the command before it is the one to compare with)
            if isinstance(data, dict) and data.get("ran", True) and data.get("code"):
                old = data["code"]
                break
        changes = code_changes(old, provenance["code"])
        if not changes:
            return provenance
        if not allow:
            raise UserError(
                f"experiment.name: {name!r} in {self.path} was run with other code "
                f"({'; '.join(changes)}); its runs would measure different functions. Choose "
                "a new experiment.name, or resume it anyway with --allow-changed-code "
                "(evorobo.AskTell: allow_changed_code=True; recorded)")
        return {**provenance, "changed_code": changes}

    def _check_scorer(self, con: sqlite3.Connection, exp_id: int, name: str,
                      scored_by: str) -> None:
        """Refuse to add runs scored otherwise than the experiment's runs so far: by the task's
        evaluator (`evorobo run`, "task") or by the user's own (`evorobo.AskTell`, "own")."""
        for (text,) in con.execute("SELECT data FROM provenance WHERE experiment = ? AND "
                                   "json_valid(data) AND json_extract(data, '$.scored_by') "
                                   "IS NOT NULL AND json_extract(data, '$.scored_by') != ?",
                                   (exp_id, scored_by)):
            data = json.loads(text)
            if not data.get("ran", True):
                continue
            if scored_by == "task":
                raise UserError(
                    f"experiment.name: {name!r} in {self.path}: its runs were scored by your "
                    "own evaluator (evorobo.AskTell); this command would score the rest with "
                    "the task's evaluator and mix the two: resume it with evorobo.AskTell, or "
                    "choose a new experiment.name")
            raise UserError(
                f"experiment.name: {name!r} in {self.path}: its runs were scored by the task's "
                "evaluator (evorobo run); evorobo.AskTell would score the rest with your own "
                "and mix the two: resume it with `evorobo run`, or choose a new "
                "experiment.name")

    def note_provenance(self, row_id: int, key: str, value: object) -> None:
        """Add `key: value` to the data of one provenance row (e.g. what a command learnt while
        it ran: `numba_seconds`, its Numba compile time)."""
        with self.transaction() as con:
            con.execute("UPDATE provenance SET data = json_set(data, ?, json(?)) WHERE id = ?",
                        (f"$.{key}", canonical_json(value), row_id))
