"""Export a store's tables to CSV, JSON or Parquet, and print its status."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import TYPE_CHECKING

from evorobo.errors import UserError
from evorobo.runs.store import Store

if TYPE_CHECKING:
    import pandas as pd

FORMATS = ("csv", "json", "parquet")
TABLES = ("runs", "generations", "elites", "experiments", "metrics", "archive", "front")
# The file name endings of each format: a name ending in another format's is refused unless
# forced (CSV inside a .json file is a mistake, not a choice); other endings are the user's.
SUFFIXES = {"csv": (".csv",), "json": (".json",), "parquet": (".parquet", ".pq")}


def check_suffix(out: Path | str, fmt: str, force: bool = False) -> None:
    """Refuse an --out whose suffix names another format (a .csv for --format json); streams and
    --force pass."""
    from evorobo.files import stream_fd

    if force or str(out) == "-" or stream_fd(out) is not None:
        return
    suffix = Path(out).suffix.lower()
    owner = next((f for f, ends in SUFFIXES.items() if suffix in ends), None)
    if owner is not None and owner != fmt:
        from evorobo.display import shown

        raise UserError(f"--out: {shown(out)} ends in {suffix}, a {owner} name, but --format "
                        f"is {fmt}; name it {SUFFIXES[fmt][0]} or add --force")


def _clean(value):
    """A JSON-able Python value: NaN and +-inf -> None, numpy scalars -> Python."""
    if hasattr(value, "item") and not isinstance(value, list | dict):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def frame(store: Store, table: str, experiment: str | None) -> pd.DataFrame:
    """One table of the store as a pandas frame (`experiment`: only its rows); an unknown table is
    a `UserError`."""
    if table not in TABLES:
        raise UserError(f"--table: unknown table {table!r} (choose {', '.join(TABLES)})")
    if table == "experiments":
        df = store.experiments()
        if experiment is not None:
            df = df[df["name"] == experiment]
        return df
    return getattr(store, table)(experiment)


def records(df: pd.DataFrame, store: Store | None = None) -> list[dict]:
    """JSON records; genome columns are parsed JSON objects, missing values are null (a genome
    that is not JSON too: `store.damage` then says where)."""
    out = []
    cols = list(df.columns)
    for row in df.itertuples(index=False, name=None):
        rec = {c: _clean(v) for c, v in zip(cols, row)}
        for key in ("position", "descriptors", "objectives"):  # JSON lists of the new tables
            if isinstance(rec.get(key), list):
                rec[key] = [_clean(v) for v in rec[key]]
        if isinstance(rec.get("best_genome"), str):
            where = (f"experiment {rec.get('experiment')!r}, run {rec.get('index')}, table "
                     "runs: best_genome")
            if store is not None:
                rec["best_genome"] = store._parse(rec["best_genome"], where)
            else:
                rec["best_genome"] = json.loads(rec["best_genome"])
        out.append(rec)
    return out


def export(db: Path, fmt: str, out: Path, table: str = "runs",
           experiment: str | None = None, force: bool = False) -> int:
    """Write one table (JSON: one record per row; runs by default) atomically to ``out``.
    Returns the number of rows written. `force`: write even when the name of ``out`` ends in
    another format's suffix."""
    if fmt not in FORMATS:
        raise UserError(f"--format: unknown format {fmt!r} (choose {', '.join(FORMATS)})")
    from evorobo.files import check_output, write_output

    if str(out) != "-":
        check_output(out, "--out", inputs=[db])  # before reading anything
    check_suffix(out, fmt, force)
    if fmt == "parquet":
        from evorobo.files import check_binary_target

        check_binary_target(out, "--out")
    if fmt == "parquet":
        try:
            import pyarrow  # noqa: F401
        except ImportError:
            raise UserError(
                "--format parquet needs pyarrow: pip install 'evorobo[parquet]'") from None
    with Store(db, readonly=True) as store:
        store.check_integrity()
        df = frame(store, table, experiment)
        recs = records(df, store) if fmt == "json" else None
    if fmt != "json":
        for col in ("genome", "config", "position", "descriptors", "objectives"):  # as JSON
            if col in df.columns:
                df[col] = df[col].map(lambda v: json.dumps(v, sort_keys=True))

    def write(f):
        if fmt == "json":  # +-inf and NaN are null: strict JSON (evorobo.options.dumps)
            from evorobo.options import dumps

            f.write(dumps(recs, indent=1) + "\n")
        elif fmt == "csv":
            df.to_csv(f, index=False)
        else:
            df.to_parquet(f, index=False)

    write_output(out, write, "--out", inputs=[db], binary=fmt == "parquet")
    damaged = store.damage_error()
    if damaged is not None:  # written without it (null); said after everything else is out
        raise UserError(f"{damaged} (exported as null; the rest was written)")
    return len(df)


def status_rows(db: Path, damage: list | None = None) -> tuple[list[dict], int]:
    """One summary per experiment (run counts, successes, best fitness, compute time), and the
    number of claims held by dead processes on this host (resumable at once). Content that is
    damaged is left out and described in `damage` (when given)."""
    from evorobo.evolve.stops import reasons_by_experiment
    from evorobo.runs.holders import holder_dead

    with Store(db, readonly=True) as store:
        if damage is not None:
            store.damage = damage
        store.check_integrity()
        exps = store.experiments()
        runs = store.runs()
        prov = store.provenance()
        holders = store.claim_holders()
        last = _last_metrics(store)
        bad = store.non_finite_counts()  # NaN or infinite scores, in the last checkpoints
        stopped = reasons_by_experiment(store.con)  # runs ended by evolution's stops
    dead: dict[int, int] = {}
    for exp_id, h in holders:
        if holder_dead(h):
            dead[exp_id] = dead.get(exp_id, 0) + 1
    stale = sum(dead.values())
    rows = []
    for _, e in exps.iterrows():
        r = runs[runs["experiment"] == e["name"]]
        done = r[r["status"] == "done"]
        rows.append({
            "experiment": e["name"], "version": e["version"], "runs": len(r),
            "done": len(done), "running": int((r["status"] == "running").sum()),
            "pending": int((r["status"] == "pending").sum()),
            "successes": int(done["first_success_generation"].notna().sum()),
            "best_median": _clean(done["best_fitness"].median()) if len(done) else None,
            "generations": int(r["generations_run"].sum()),
            "seconds": float(r["seconds"].sum()),
            "cpu_seconds": float(r["cpu_seconds"].sum()),
            "non_finite": int(bad.get(int(e["id"]), 0) or 0),
            "stopped": stopped.get(e["name"], {}),
            **_strategy_status(e["config"], last, e["name"]),
            "config_hash": e["config_hash"],
            **_provenance(prov[prov["experiment"] == e["name"]]),
            "stale_claims": dead.get(int(e["id"]), 0),
        })
        if rows[-1]["scored_by"] is None and isinstance(e["config"], dict) and \
                (e["config"].get("task") or {}).get("kind") == "external":
            rows[-1]["scored_by"] = "own"  # a task without an evaluator: AskTell only
    return rows, stale


def _provenance(rows) -> dict:
    """The software that created an experiment, and whether it was resumed with another."""
    from evorobo.runs.provenance import same_software

    if len(rows) == 0:
        return {"created_with": None, "resumed_with_other_software": False,
                "resumed_with_other_code": False, "commands": 0, "numba_seconds": 0.0,
                "scored_by": None}
    data = rows["data"].tolist()
    created = next((d for d, ev in zip(data, rows["event"]) if ev == "created"), data[0])
    # "task" (`evorobo run`), "own" (AskTell), None: not recorded (an older store)
    scorers = {d.get("scored_by") for d in data if isinstance(d, dict)} - {None}
    return {"created_with": created,
            "scored_by": scorers.pop() if len(scorers) == 1 else
            ("mixed" if scorers else None),
            "resumed_with_other_software": any(not same_software(created, d) for d in data),
            "resumed_with_other_code": any(bool(d.get("changed_code")) for d in data),
            "commands": len(data),
            # Numba compile time of the commands' workers: not in seconds or cpu_seconds
            "numba_seconds": round(sum(float(d.get("numba_seconds", 0) or 0) for d in data
                                       if isinstance(d, dict)), 3)}


def _last_metrics(store: Store):
    """Each run's strategy numbers at its last stored generation."""
    import pandas as pd

    if not store.has_strategy_tables():
        return pd.DataFrame(columns=["experiment", "run", "generation", "name", "value"])
    df = store.metrics()
    if len(df) == 0:
        return df
    top = df.groupby(["experiment", "run"])["generation"].transform("max")
    return df[df["generation"] == top]


def _strategy_status(config: dict, last, name: str) -> dict:
    """`strategy` (the GA's "ga" too) and, for another, the medians over runs of its numbers
    (the last generation's value of each of its class's `status_metrics`)."""
    if not isinstance(config, dict):  # a damaged config (reported apart): nothing to read here
        return {"strategy": None}
    from evorobo.evolve.strategies.registry import DEFAULT, find, name_of

    strategy = name_of(config)
    if strategy == DEFAULT:
        return {"strategy": strategy}
    try:
        cls = find(strategy)
    except Exception:  # an entry point that fails to load: its name, no numbers
        cls = None
    mine = last[last["experiment"] == name] if len(last) else last
    out = {}
    for key in (cls.status_metrics if cls is not None else ()):
        v = mine[mine["name"] == key]["value"] if len(mine) else []
        out[key] = _clean(float(v.median())) if len(v) else None
    return {"strategy": strategy, "strategy_status": out}
