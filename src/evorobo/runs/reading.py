"""The store's readers: experiments, runs, generations, elites, provenance and the strategy
tables as pandas frames. Damaged JSON is not an exception: the item is left out and named in
`damage` (see `damage_error`)."""

from __future__ import annotations

import json
import numbers
import os
import sqlite3
from collections.abc import Iterable
from typing import TYPE_CHECKING, Any

from evorobo.errors import UserError
from evorobo.runs.schema import STRATEGY_TABLES

if TYPE_CHECKING:
    from pathlib import Path

    import pandas as pd

Experiment = str | int | None
"""An experiment by name or id (None: every experiment)."""


def damage_error(path: str | os.PathLike[str], damage: list[str]) -> UserError | None:
    """One error naming the damaged items (`Store.damage`) of the database at `path`."""
    items = list(dict.fromkeys(damage))
    if not items:
        return None
    shown = "; ".join(items[:3]) + (f"; and {len(items) - 3} more" if len(items) > 3 else "")
    return UserError(f"{path}: damaged content (everything else was read): {shown}")


class StoreReading:
    """The reading half of `evorobo.runs.store.Store` (which provides `con`, `path`, `damage`,
    `schema_version` and `_tables`)."""

    if TYPE_CHECKING:  # what Store provides
        con: sqlite3.Connection
        path: Path
        damage: list[str]
        schema_version: int

        def _tables(self) -> set[str]: ...

    def provenance(self, experiment: Experiment = None) -> pd.DataFrame:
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

    def experiment_name(self, exp_id: int) -> str:
        """The name of the experiment with id `exp_id`."""
        return self.con.execute("SELECT name FROM experiments WHERE id = ?",
                                (exp_id,)).fetchone()[0]

    def claim_holders(self) -> list[tuple[int, str]]:
        """(experiment id, holder) of every run that is claimed now."""
        return self.con.execute(
            "SELECT r.experiment, r.claimed_by FROM runs r WHERE r.claimed_by IS NOT NULL"
        ).fetchall()

    def non_finite_counts(self) -> dict[int, int]:
        """{experiment id: NaN or infinite scores}, counted in each run's last checkpoint (the
        loop's meta)."""
        return dict(self.con.execute(
            "SELECT r.experiment, SUM(COALESCE(json_extract(c.meta, '$.non_finite'), 0)) "
            "FROM checkpoints c JOIN runs r ON r.id = c.run "
            "WHERE json_valid(c.meta) GROUP BY r.experiment"))

    def experiment_config(self, exp_id: int) -> dict[str, Any]:
        row = self.con.execute("SELECT name, config FROM experiments WHERE id = ?",
                               (exp_id,)).fetchone()
        cfg = self._parse(row[1], f"experiment {row[0]!r}, table experiments: config", dict)
        if cfg is None:
            err = self.damage_error()
            assert err is not None  # (_parse named the damage)
            raise err
        return cfg


    def experiments(self) -> pd.DataFrame:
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

    def runs(self, experiment: Experiment = None) -> pd.DataFrame:
        """One row per run (``experiment``: a name or an id; None: all). ``best_genome`` is JSON
        text; ``index`` is the run index."""
        sql = ("SELECT e.name AS experiment, r.idx AS \"index\", r.seed, "
               "'[' || r.seed || ', ' || r.idx || ']' AS seed_entropy, r.status, "
               "r.best_fitness, r.first_success_generation, r.generations_run, r.evaluations, "
               "r.seconds, r.cpu_seconds, r.started, r.finished, r.claims, r.best_text, "
               "r.best_genome "
               "FROM runs r JOIN experiments e ON e.id = r.experiment")
        return self._query(sql, experiment, "e.id, r.idx")

    def generations(self, experiment: Experiment = None) -> pd.DataFrame:
        sql = ("SELECT e.name AS experiment, r.idx AS run, g.generation, g.best, g.mean, "
               "g.median, g.worst, g.mean_size, g.success, g.evaluations "
               "FROM generations g JOIN runs r ON r.id = g.run "
               "JOIN experiments e ON e.id = r.experiment")
        df = self._query(sql, experiment, "e.id, r.idx, g.generation")
        df["success"] = df["success"].astype(bool)
        return df

    def elites(self, experiment: Experiment = None) -> pd.DataFrame:
        sql = ("SELECT e.name AS experiment, r.idx AS run, l.kind, l.generation, l.rank, "
               "l.fitness, l.text, l.genome FROM elites l JOIN runs r ON r.id = l.run "
               "JOIN experiments e ON e.id = r.experiment")
        df = self._query(sql, experiment, "e.id, r.idx, l.kind, l.generation, l.rank")
        df["genome"] = [self._parse(t, f"experiment {n!r}, run {r}, table elites: genome")
                        for n, r, t in zip(df["experiment"], df["run"], df["genome"])]
        return df

    def _parse(self, text: Any, where: str, kind: type | None = None) -> Any:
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

    def metrics(self, experiment: Experiment = None) -> pd.DataFrame:
        """Per-generation numbers of strategies (long form: one row per run, generation, name):
        CMA-ES's sigma, MAP-Elites' coverage and QD score, NSGA-II's hypervolume."""
        return self._strategy_table("metrics", ("generation", "name", "value"),
                                    ("generation", "name"), (), experiment)

    def archive(self, experiment: Experiment = None) -> pd.DataFrame:
        """MAP-Elites archives: one row per elite (position, descriptors, genome parsed)."""
        return self._strategy_table(
            "archive", ("cell", "position", "descriptors", "fitness", "generation", "text",
                        "genome"), ("cell",), ("position", "descriptors", "genome"), experiment)

    def front(self, experiment: Experiment = None) -> pd.DataFrame:
        """NSGA-II fronts: one row per member of each run's first front (objectives parsed)."""
        return self._strategy_table(
            "front", ("rank", "objectives", "fitness", "text", "genome"), ("rank",),
            ("objectives", "genome"), experiment)

    def layouts(self, experiment: Experiment = None) -> pd.DataFrame:
        """Each run's archive grid or front objectives (`data` parsed)."""
        return self._strategy_table("layouts", ("kind", "data"), (), ("data",), experiment)

    def segments(self, experiment: Experiment = None) -> pd.DataFrame:
        sql = ("SELECT e.name AS experiment, r.idx AS run, s.first_generation, "
               "s.last_generation, s.holder, s.seconds, s.cpu_seconds, s.committed "
               "FROM segments s "
               "JOIN runs r ON r.id = s.run JOIN experiments e ON e.id = r.experiment")
        return self._query(sql, experiment, "e.id, r.idx, s.first_generation")

    def _strategy_table(self, table: str, cols: Iterable[str], order: Iterable[str],
                        parsed: Iterable[str], experiment: Experiment) -> pd.DataFrame:
        """The rows of a strategy table (`cols`) by experiment and run (then `order`), with the
        experiment's name and the run's index first and the JSON columns `parsed`; empty (with
        those columns) in a store made before strategies had tables."""
        import pandas as pd

        if not self.has_strategy_tables():
            return pd.DataFrame(columns=["experiment", "run", *cols])
        sql = (f"SELECT e.name AS experiment, r.idx AS run, "
               f"{', '.join(f't.{c}' for c in cols)} FROM {table} t "
               f"JOIN runs r ON r.id = t.run JOIN experiments e ON e.id = r.experiment")
        df = self._query(sql, experiment, ", ".join(["e.id", "r.idx", *(f"t.{c}" for c in order)]))
        for c in parsed:
            df[c] = [self._parse(v, f"experiment {n!r}, run {r}, table {table}: {c}")
                     for n, r, v in zip(df["experiment"], df["run"], df[c])]
        return df

    def _query(self, sql: str, experiment: Experiment, order: str) -> pd.DataFrame:
        import pandas as pd

        params: tuple[int, ...] = ()
        if experiment is not None:
            if isinstance(experiment, numbers.Integral):  # an experiment id
                exp_id = int(experiment)
            else:
                exp_id = self.experiment_id(str(experiment))
            sql += " WHERE e.id = ?"
            params = (exp_id,)
        return pd.read_sql_query(f"{sql} ORDER BY {order}", self.con, params=params)
