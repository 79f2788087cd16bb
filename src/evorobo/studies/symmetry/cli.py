"""`evorobo study symmetry`: the command's options and its entry point. The work is elsewhere
in the package: the plan (`plan`), the analysis of the stored runs (`analysis`), the tables and
figures (`tables`, `figures`); `--illuminate` is `illuminate`."""

from __future__ import annotations

import argparse
import dataclasses
import time
from pathlib import Path

from evorobo.studies.symmetry.presets import FULL, QUICK, QUICK_NOISE_RUNS, SymmetryParams


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The options of `evorobo study symmetry`."""
    p.add_argument("--quick", action="store_true", help="a reduced preset (a few minutes)")
    p.add_argument("--cases", default=None, help="comma-separated cases (default A,B)")
    p.add_argument("--noise", default=None,
                   help="comma-separated G-P noise ratios in %% (default 0,25,50,75,100)")
    from evorobo import options

    options.add_db(p)
    options.add_workers(p)
    p.add_argument("--runs", type=int, default=None, help="runs per case and noise ratio")
    p.add_argument("--generations", type=int, default=None)
    p.add_argument("--population", type=int, default=None)
    p.add_argument("--trials", type=int, default=None, help="trials per evaluation")
    p.add_argument("--cull", type=float, default=None,
                   help="share of each generation culled by truncation (default 0.8)")
    p.add_argument("--noise-runs", type=int, default=None,
                   help="runs for the noise ratios other than 0 (default: --runs)")
    p.add_argument("--variant", default=None,
                   help="comma-separated readings to run and compare (baseline, table-class, n5, "
                        "n10, keep80, keep80-n5, gp-sd1, gp-scale, heading-axis, walk-target, "
                        "old-model, mut-node, mut60, morph-uniform, mutdepth1, or all; "
                        "docs/symmetry-study.md); default baseline")
    p.add_argument("--illuminate", action="store_true",
                   help="instead: MAP-Elites over the two sensor axes, cases A and B, beside "
                        "the GP of the same budget (evorobo.studies.symmetry.illuminate)")
    p.add_argument("--out", type=Path, default=None, help="folder for tables and figures")
    p.add_argument("--analyse-only", action="store_true", help="analyse what the db holds")
    options.add_quiet(p)
    options.add_set(p)
    options.add_seed(p, None, f"the preset's, {FULL.seed}; another seed names the experiments "
                              "after it")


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


def params_from_args(args) -> tuple[SymmetryParams, int | None]:
    """The parameters of the options (the preset with `--cases`, `--noise`, `--runs`, ...)
    and `--noise-runs`; a bad value is a one-line `UserError`."""
    from evorobo.errors import UserError

    params = QUICK if args.quick else FULL
    kw = {}
    if args.cases is not None:
        cases = tuple(dict.fromkeys(c.strip().upper() for c in args.cases.split(",") if c.strip()))
        if not cases or any(c not in ("A", "B") for c in cases):
            raise UserError(f"--cases: choose among A,B, got {args.cases!r}")
        kw["cases"] = cases
    if args.noise is not None:
        kw["noise"] = _int_list(args.noise, "noise", (0, 25, 50, 75, 100))
    for name in ("runs", "generations", "population", "trials"):
        v = getattr(args, name)
        if v is not None:
            lowest = 2 if name == "population" else 1  # selection needs two to choose from
            if v < lowest:
                raise UserError(f"--{name}: must be at least {lowest}, got {v}")
            kw[name] = v
    if args.cull is not None:
        if not 0.0 <= args.cull < 1.0:
            raise UserError(f"--cull: must be in [0, 1), got {args.cull}")
        kw["cull"] = args.cull
    from evorobo.options import check_seed, check_workers

    check_workers(args.workers)
    check_seed(getattr(args, "seed", None))
    if args.noise_runs is not None and args.noise_runs < 1:
        raise UserError(f"--noise-runs: must be at least 1, got {args.noise_runs}")
    return dataclasses.replace(params, **kw), args.noise_runs


def run(args: argparse.Namespace) -> int:
    """`evorobo study symmetry`: run (resuming) the experiments of each variant, analyse them,
    write summary.json and tables.md and print the tables; `--illuminate` runs MAP-Elites
    instead. The exit status."""
    if getattr(args, "illuminate", False):
        from evorobo.studies.symmetry.illuminate import run as illuminate

        return illuminate(args)
    from evorobo.options import results_console, study_overrides
    from evorobo.studies.symmetry import variants as sv
    from evorobo.studies.symmetry.analysis import analyse
    from evorobo.studies.symmetry.plan import make_specs, run_specs

    params, noise_runs = params_from_args(args)
    if args.quick and noise_runs is None:
        noise_runs = QUICK_NOISE_RUNS
    names = sv.parse_variants(args.variant) if args.variant is not None else ["baseline"]
    db = Path(args.db)
    out = args.out or (db.parent / ("symmetry-quick" if args.quick else "symmetry"))
    prefix = "symmetry-quick" if args.quick else "symmetry"
    sets = list(getattr(args, "set", None) or [])
    if getattr(args, "seed", None) is not None:
        sets.append(f"experiment.seed={args.seed}")
    base = params  # the readings the variants are read against (the options', no variant's)
    per_variant = {}
    for name in names:
        vp = sv.variant_params(params, name) if args.variant is not None else params
        per_variant[name] = (vp, study_overrides(make_specs(vp, prefix, noise_runs), sets))
    params, specs = per_variant[names[0]]
    t0 = time.perf_counter()
    if not args.analyse_only:
        todo = {s["name"]: s for _, sp in per_variant.values() for s in sp}
        run_specs(list(todo.values()), db, args.workers, args.quiet)
    seconds = time.perf_counter() - t0
    result = analyse(db, specs, params, out,
                     compare=None if sets else (prefix, noise_runs, base))
    result["seconds_this_command"] = round(seconds, 1)
    from evorobo.files import ensure_dir, write_texts
    from evorobo.options import dumps

    ensure_dir(out)
    write_texts({out / "summary.json": dumps(result, indent=1, default=float),
                 out / "tables.md": result["tables_md"]}, inputs=[db])
    con = results_console()
    con.print(result["tables_md"], markup=False, highlight=False)
    if args.quick:
        con.print(stored_landscape(), markup=False, highlight=False)
        con.print(stored_verdicts(), markup=False, highlight=False)
    con.print(f"tables, figures and summary.json in {out}")
    return 0


def stored_landscape() -> str:
    """The stored landscape summary (evorobo.studies.symmetry.search), for a quick run to show:
    the optimum of each case, the best Type I and II, the chapter's robots; empty when none."""
    from evorobo.studies.symmetry import search as ss

    land = ss.load()
    if not land:
        return ""
    return (f"\nFor comparison, not this run: the landscape of the pursuit task, stored summary "
            f"of {land.get('date', '?')} (evorobo pursuit landscape):\n\n"
            + ss.landscape_md(land))


def stored_verdicts() -> str:
    """The verdict table of the full study's stored summary, for a quick run to show beside its
    own (evorobo.studies.symmetry.stored); empty when there is none."""
    from evorobo.studies.symmetry import stored as symmetry_stored

    stored = symmetry_stored.load()
    md = (stored or {}).get("result", {}).get("verdicts_md") or ""
    table = [ln for ln in md.splitlines() if ln.startswith("|")]
    if not table:
        return ""
    return (f"\nFor comparison, not this run: the {symmetry_stored.label(stored)} "
            f"({symmetry_stored.settings(stored)}):\n\n" + "\n".join(table) + "\n")
