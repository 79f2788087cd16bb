"""The symmetry study as a `Study` (`evorobo.studies.protocol`): what the CLI, `evorobo
reproduce` and the report know of it (`STUDY`, the entry point), its command (the options and
`run`, on the study driver, `evorobo.studies.driver`), and its recipe for the driver (`RECIPE`:
the preset with the study's own options, `configure`, and the files of a result, `files`; the
command, `--illuminate` and `run_specs` use it). The work is elsewhere in the package: the plan
(`plan`), the analysis of the stored runs (`analysis`, with its tables and figures); `--variant`
is `variants`, `--illuminate` is `illuminate`. `commands` holds the study's commands of the
pursuit arena (`evorobo pursuit show|classify|landscape|census`), added through `add_commands`.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import time
from pathlib import Path

from evorobo.studies import driver
from evorobo.studies.protocol import Study
from evorobo_studies import on_call
from evorobo_studies.symmetry import analysis, plan
from evorobo_studies.symmetry.presets import FULL, QUICK, QUICK_NOISE_RUNS, SymmetryParams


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


def _cases_noise(p: argparse.ArgumentParser) -> None:
    p.add_argument("--cases", default=None, help="comma-separated cases (default A,B)")
    p.add_argument("--noise", default=None,
                   help="comma-separated G-P noise ratios in %% (default 0,25,50,75,100)")


def _sizes_modes(p: argparse.ArgumentParser) -> None:
    p.add_argument("--generations", type=int, default=None)
    p.add_argument("--population", type=int, default=None)
    p.add_argument("--trials", type=int, default=None, help="trials per evaluation")
    p.add_argument("--cull", type=float, default=None,
                   help="share of each generation culled by truncation (default 0.8)")
    p.add_argument("--noise-runs", type=int, default=None,
                   help="runs for the noise ratios other than 0 (default: --runs)")
    from evorobo_studies.symmetry.variants.analysis import VARIANTS

    p.add_argument("--variant", default=None,
                   help=f"comma-separated readings to run and compare ({', '.join(VARIANTS)}, "
                        "or all; docs/symmetry-study.md); default baseline")
    p.add_argument("--seed-share", type=float, default=None,
                   help="the seeded-* variants' share of generation 0 seeded with the "
                        "chapter's robot, in (0, 1] (default 0.1)")
    p.add_argument("--illuminate", action="store_true",
                   help="instead: MAP-Elites over the two sensor axes, cases A and B, beside "
                        "the GP of the same budget (evorobo_studies.symmetry.illuminate)")


def params_from_args(args) -> tuple[SymmetryParams, int | None]:
    """The parameters of the options (the preset with `--runs`, `--cases`, `--noise`, ...:
    `driver.preset`), `--workers` and `--seed` checked, and `--noise-runs`; a bad value is a
    one-line `UserError`."""
    from evorobo import options
    from evorobo.errors import UserError

    params = driver.preset(RECIPE, args)
    options.check_workers(args.workers)
    options.check_seed(getattr(args, "seed", None))
    if args.noise_runs is not None and args.noise_runs < 1:
        raise UserError(f"--noise-runs: must be at least 1, got {args.noise_runs}")
    return params, args.noise_runs


def stored_landscape() -> str:
    """The stored landscape summary (evorobo_studies.symmetry.search.analysis), for a quick run
    to show: the optimum of each case, the best Type I and II, the chapter's robots; empty when
    none."""
    from evorobo_studies.symmetry.search import analysis as ss

    land = ss.load()
    if not land:
        return ""
    return (f"\nFor comparison, not this run: the landscape of the pursuit task, stored summary "
            f"of {land.get('date', '?')} (evorobo pursuit landscape):\n\n"
            + ss.landscape_md(land))


def stored_verdicts() -> str:
    """The verdict table of the full study's stored summary, for a quick run to show beside its
    own (evorobo_studies.symmetry.analysis.stored); empty when there is none."""
    from evorobo_studies.symmetry.analysis import stored as symmetry_stored

    stored = symmetry_stored.load()
    res = (stored or {}).get("result", {})
    md = res.get("verdicts_md") or ""
    table = [ln for ln in md.splitlines() if ln.startswith("|")]
    if not table:
        return ""
    out = (f"\nFor comparison, not this run: the {symmetry_stored.label(stored)} "
           f"({symmetry_stored.settings(stored)}):\n\n" + "\n".join(table) + "\n")
    for title, key in (("the seeded test", "seeded_md"),
                       ("the GP under the readings that reorder B", "reading_test_md"),
                       ("the structure census at the chapter's fitness", "census_md")):
        blocks, cur = [], []
        for ln in (res.get(key) or "").splitlines() + [""]:
            if ln.startswith("|"):
                cur.append(ln)
            elif cur:
                blocks.append("\n".join(cur))
                cur = []
        if blocks:
            out += f"\nFor comparison, not this run: {title} (stored):\n\n" + \
                "\n\n".join(blocks) + "\n"
    return out


class SymmetryStudy(Study):
    """`evorobo study symmetry` and the study's commands of the pursuit arena."""

    report_page = on_call("evorobo_studies.symmetry.page:report_page")
    add_commands = on_call("evorobo_studies.symmetry.study.commands:add_commands")

    def add_arguments(self, p: argparse.ArgumentParser) -> None:
        """The driver's options (`evorobo.studies.driver.add_options`) with the study's own: the
        cases and noise ratios, the sizes, `--noise-runs`, `--variant` and `--illuminate`."""
        driver.add_options(p, RECIPE, quick="a reduced preset (a few minutes)",
                           runs="runs per case and noise ratio",
                           before={"--db": _cases_noise, "--out": _sizes_modes},
                           helps={"--out": "folder for tables and figures",
                                  "--analyse-only": "analyse what the db holds"})

    def run(self, args: argparse.Namespace) -> int:
        """`evorobo study symmetry`: run (resuming) the experiments of each variant, analyse them,
        write summary.json and tables.md and print the tables; `--illuminate` runs MAP-Elites
        instead. The exit status."""
        if getattr(args, "illuminate", False):
            from evorobo_studies.symmetry.illuminate.analysis import run as illuminate

            return illuminate(args)
        from evorobo.options import results_console
        from evorobo_studies.symmetry.variants import analysis as sv

        params, noise_runs = params_from_args(args)
        if args.quick and noise_runs is None:
            noise_runs = QUICK_NOISE_RUNS
        names = sv.parse_variants(args.variant) if args.variant is not None else ["baseline"]
        db = Path(args.db)
        out = args.out or RECIPE.default_out(db, args.quick)
        prefix = RECIPE.experiment_prefix(args.quick)
        overrides = bool(getattr(args, "set", None)) or getattr(args, "seed", None) is not None
        base = params  # the readings the variants are read against (the options', no variant's)
        per_variant = {}
        for name in names:
            vp = sv.variant_params(params, name) if args.variant is not None else params
            per_variant[name] = (vp, driver.overridden(RECIPE.plan(vp, prefix, noise_runs), args))
        params, specs = per_variant[names[0]]
        t0 = time.perf_counter()
        if not args.analyse_only:
            todo = {s["name"]: s for _, sp in per_variant.values() for s in sp}
            driver.run_plan(list(todo.values()), db, args.workers, quiet=args.quiet,
                            title=RECIPE.title, label=RECIPE.label, max_segment=RECIPE.max_segment)
        seconds = time.perf_counter() - t0
        compare = None if overrides else (prefix, noise_runs, base)
        result = driver.analysed(
            lambda: RECIPE.analyse(db, specs, params, out, compare=compare), db)
        result["seconds_this_command"] = round(seconds, 1)
        driver.write_files(out, RECIPE.files(result), db)
        con = results_console()
        con.print(result["tables_md"], markup=False, highlight=False)
        if args.quick:
            con.print(stored_landscape(), markup=False, highlight=False)
            con.print(stored_verdicts(), markup=False, highlight=False)
        con.print(f"tables, figures and summary.json in {out}")
        return 0

    def scaling_base(self) -> dict:
        """A small experiment for `evorobo bench scaling symmetry` (enough work to be measured:
        a point takes seconds on a shared 2-core machine)."""
        from evorobo_studies.symmetry.plan import raw_config

        return {"config": raw_config(QUICK, "scaling-symmetry", "A", 0, 2),
                "set": {"experiment.runs": 2, "evolution.population": 200,
                        "evolution.generations": 20, "task.trials": 2, "task.t_min": 40.0,
                        "task.t_max": 40.0},
                "vary": "evolution.population=100,200,400"}


STUDY = SymmetryStudy(
    "symmetry",
    "sensor morphology and GP trees co-evolved: Cases A/B, G-P noise, symmetry analysis",
    title="Symmetry: pursuit robots with evolved sensors",
    summary=("Yasuda et al.: a two-wheeled robot keeps distance D from a moving target; sensor "
             "placement (morphology) and a decision tree (control) evolve together. Cases A "
             "(robot faster) and B (target faster)."),
    command="evorobo study symmetry --quick", prefixes=("symmetry-", "pursuit-"),
    reproduce=True, order=20)
"""The symmetry study (the `evorobo.studies` entry point `symmetry`)."""
