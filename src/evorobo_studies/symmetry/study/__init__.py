"""The symmetry study for the study driver (`evorobo.studies.driver.Recipe`): what it is made of,
in one place (the command, `--illuminate` and `run_specs` use it): the preset with the study's
own options (`configure`), the files of a result (`files`)."""

from __future__ import annotations

import argparse
import dataclasses
import math
from pathlib import Path

from evorobo.studies import driver
from evorobo_studies.symmetry import analysis, plan
from evorobo_studies.symmetry.presets import FULL, QUICK, SymmetryParams


def _int_list(text, what, allowed=None):
    from evorobo.errors import UserError

    try:
        vals = [int(x) for x in str(text).split(",") if x.strip()]
    except ValueError:
        raise UserError(f"--{what}: expected comma-separated integers, got {text!r}") from None
    bad = [v for v in vals if allowed is not None and v not in allowed]
    if not vals or bad:
        raise UserError(f"--{what}: values must be among {allowed}, got {text!r}")
    return tuple(dict.fromkeys(vals))


def configure(params: SymmetryParams, args: argparse.Namespace) -> SymmetryParams:
    """The preset with `--cases`, `--noise`, `--generations`, `--population`, `--trials`,
    `--cull` and `--seed-share` (`Study.configure`); a bad value is a one-line `UserError`."""
    from evorobo.errors import UserError

    kw = {}
    if args.cases is not None:
        cases = tuple(dict.fromkeys(c.strip().upper() for c in args.cases.split(",") if c.strip()))
        if not cases or any(c not in ("A", "B") for c in cases):
            raise UserError(f"--cases: choose among A,B, got {args.cases!r}")
        kw["cases"] = cases
    if args.noise is not None:
        kw["noise"] = _int_list(args.noise, "noise", (0, 25, 50, 75, 100))
    for name in ("generations", "population", "trials"):
        v = getattr(args, name)
        if v is not None:
            lowest = 2 if name == "population" else 1  # selection needs two to choose from
            if v < lowest:
                raise UserError(f"--{name}: must be at least {lowest}, got {v}")
            kw[name] = v
    share = getattr(args, "seed_share", None)
    if share is not None:
        if not (math.isfinite(share) and 0.0 < share <= 1.0):
            raise UserError(f"--seed-share: must be in (0, 1], got {share:g}")
        kw["seed_share"] = share
    if args.cull is not None:
        if not 0.0 <= args.cull < 1.0:
            raise UserError(f"--cull: must be in [0, 1), got {args.cull}")
        kw["cull"] = args.cull
    return dataclasses.replace(params, **kw)


def files(result: dict) -> dict[str, str]:
    """What a result is written as: summary.json and tables.md."""
    from evorobo.options import dumps

    return {"summary.json": dumps(result, indent=1, default=float),
            "tables.md": result["tables_md"]}


RECIPE = driver.Recipe(name="symmetry", title="symmetry study",
                     presets=driver.Presets(full=FULL, quick=QUICK), plan=plan.make_specs,
                     analyse=analysis.analyse, files=files, label=plan.label,
                     configure=configure, min_runs=1, max_segment=50)
"""The study for the driver: experiments `symmetry[-quick]-*`, files in `symmetry[-quick]/`
next to the database; runs stored in segments of at most 50 generations."""


def run_specs(specs: list[dict], db: Path, workers: int, quiet: bool = False) -> None:
    """Run (resuming) the experiments of `specs` into `db` (`evorobo.studies.driver.run_plan`
    with the study's title, labels and segments)."""
    driver.run_plan(specs, db, workers, quiet=quiet, title=RECIPE.title, label=RECIPE.label,
                    max_segment=RECIPE.max_segment)
