"""`evorobo log`: stored runs replayed into a tracker, after the fact.

Each stored generation becomes the record a live logger was given for it (the store's
generations and metrics tables, `evorobo.evolve.callbacks.stored_record`), so a replayed run
reads back as the live one did. Everything is read and checked first (the database, the
experiments named, the tracker's library); a folder the command made is removed again if the
writing fails, so bad input writes nothing.
"""

from __future__ import annotations

import os
import shutil
import sys
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from evorobo.errors import UserError


def stored_runs(db: str | os.PathLike[str], experiments: Iterable[str] | None = None
                ) -> list[tuple[str, int, bool, list[dict[str, Any]]]]:
    """(experiment, run index, done, records) of every run with generations in the database
    (`experiments`: only these names, each of which must exist), by experiment then run."""
    from evorobo.evolve.callbacks import stored_record
    from evorobo.runs.store import Store

    with Store(db, readonly=True) as store:
        store.check_integrity()
        names = list(store.experiments()["name"])
        for name in experiments or ():
            if name not in names:
                raise UserError(f"{db}: no experiment named {name!r} (found: "
                                f"{', '.join(repr(n) for n in names[:10]) or 'none'})")
        wanted = list(dict.fromkeys(experiments)) if experiments else names
        out = []
        for name in wanted:
            gens = store.generations(name)
            metrics = store.metrics(name)
            runs = store.runs(name)
            by: dict[tuple[int, int], dict[str, Any]] = {}
            for m in metrics.itertuples(index=False):
                by.setdefault((int(m.run), int(m.generation)), {})[str(m.name)] = m.value
            done = {int(r): s == "done" for r, s in zip(runs["index"], runs["status"])}
            for run, part in gens.groupby("run", sort=True):
                recs = [stored_record({**g, "metrics": by.get((int(run), int(g["generation"])),
                                                              {})})
                        for g in part.to_dict("records")]
                out.append((str(name), int(run), done.get(int(run), False), recs))
        err = store.damage_error()
    if err is not None:
        raise err
    return out


def replay(db: str | os.PathLike[str], tracker: str, where: str | os.PathLike[str],
           experiments: Iterable[str] | None = None, quiet: bool = False,
           **options: Any) -> dict[str, int]:
    """Write the stored runs of `db` to `tracker` ("tensorboard", "mlflow", "wandb") at
    `where` (a folder, or for MLflow a tracking URI), as the live logger would have. Returns
    {"runs": n, "generations": m, "experiments": k}."""
    from evorobo.loggers.base import TRACKERS, make_logger

    if tracker not in TRACKERS:
        raise UserError(f"--to: unknown tracker {tracker!r} (one of {', '.join(TRACKERS)})")
    folder = None if "://" in str(where) else Path(where)  # a URI is the tracker's business
    if folder is not None and folder.exists() and not folder.is_dir():
        raise UserError(f"{folder}: exists and is not a folder")
    runs = stored_runs(db, experiments)
    logger = make_logger(tracker, where if folder is None else folder, **options)
    made = folder is not None and not folder.exists()  # removed again if the writing fails
    try:
        for k, (name, run, done, recs) in enumerate(runs, 1):
            for rec in recs:
                logger.write(name, run, rec["generation"], _scalars(rec))
            if done:
                logger.end(name, run)
            if not quiet:
                print(f"evorobo log: {k}/{len(runs)} runs ({name!r} run {run}, "
                      f"{len(recs)} generations)", file=sys.stderr)
        logger.close()
    except BaseException as exc:
        try:
            logger.close()
        except Exception:
            pass
        if made and folder is not None:  # (made: a folder)
            shutil.rmtree(folder, ignore_errors=True)
        if isinstance(exc, Exception) and not isinstance(exc, UserError | OSError):
            text = " ".join(str(exc).split())[:300]  # the tracker's own error, in one line
            raise UserError(f"--to {tracker} {where}: {tracker} failed: {type(exc).__name__}: "
                            f"{text}") from None
        raise
    return {"runs": len(runs), "generations": sum(len(r[3]) for r in runs),
            "experiments": len({r[0] for r in runs})}


def _scalars(rec: dict) -> dict:
    from evorobo.loggers.base import scalars

    return scalars(rec)
