"""`evorobo pursuit show|classify|landscape|census`: the symmetry study's analyses of the pursuit
arena, added to the arena's `pursuit` command (`evorobo.tasks.pursuit.cli`) through the hook it
opens (`evorobo.cli_hooks`: the study's `add_commands`). Options are declared in
`evorobo.tasks.pursuit.cli_options` and checked before any work starts (one line, exit 2)."""

from __future__ import annotations

import json

from evorobo import options
from evorobo.errors import UserError
from evorobo.options import add_params, checked, dumps
from evorobo.tasks.pursuit import cli_options as opt


def add_commands(hooks) -> None:
    """Add `pursuit show|classify|landscape|census` to the arena's `pursuit` command (`hooks`: an
    `evorobo.cli_hooks.CommandHooks`)."""
    sub = hooks.subcommands("pursuit")
    s = sub.add_parser("show", help="pictures of one individual: state-action space, "
                                    "trajectory, animation")
    add_params(s, opt.Show, opt.INDIVIDUAL_NAMES)
    options.add_seed(s, 0, "0; it draws the trial and the sensors' errors")
    s.add_argument("--out", default="pursuit", help="file name prefix")
    add_params(s, opt.Show, ("seconds",))
    s.set_defaults(func=_show)

    c = sub.add_parser("classify", help="Type I / Type II of one robot on the sensor states it "
                                        "meets in traced trials")
    add_params(c, opt.Classify, (*opt.INDIVIDUAL_NAMES, "trials"))
    options.add_seed(c, None, "the symmetry study's classification seed; it draws the trials")
    add_params(c, opt.Classify, ("min_share",))
    options.add_json(c, "type, sensors used, occupancy, regions, cross points, theta_cpa; the "
                        "default is a short summary")
    c.set_defaults(func=_classify)

    ls = sub.add_parser("landscape", help="every decision table's optimum: the morphology of "
                                          "each of the 625 (L, R) -> action tables optimised "
                                          "by CMA-ES (needs pycma)")
    add_params(ls, opt.Landscape, ("case", "dt", "budget", "popsize", "validate_trials"))
    ls.add_argument("--elites", default=None,
                    help="a symmetry study's summary.json whose final elites' fitness to draw "
                         "beside the landscape (default: the full study's stored summary)")
    ls.add_argument("--out", default=None, help="folder for landscape_A.json, landscape_B.json, "
                                                "landscape.png and landscape.md")
    options.add_seed(ls, 2020, "2020; it seeds the CMA-ES searches")
    options.add_quiet(ls)
    options.add_json(ls, "the landscape of each case; the default is a short table")
    add_params(ls, opt.Landscape, opt.MODEL_NAMES)
    ls.set_defaults(func=_landscape)

    ce = sub.add_parser("census", help="which structures hold the chapter's fitness: the share "
                                       "of each structure among random robots, the landscape's "
                                       "class optima and stored GP runs in a fitness band")
    add_params(ce, opt.Census, ("case", "band", "budget", "trials", "perturbations", "dt"))
    ce.add_argument("--landscape", default=None,
                    help="a landscape folder (landscape_A.json, landscape_B.json) or file under "
                         "the census's model (default: the repository's "
                         "docs/figures/symmetry/landscape/* whose model matches)")
    # not the shared --db (a results database every command reads or writes): this one is
    # optional, a source the census reads when given
    ce.add_argument("--gp-db", default=None, metavar="PATH",
                    help="a symmetry study database: its runs' best of every generation join "
                         "the census")
    ce.add_argument("--experiment", default=None,
                    help="the experiment of --gp-db (default: the full study's baseline of the "
                         "case, symmetry-CASE-noise000-p300g300n2c80e3)")
    ce.add_argument("--out", default=None, help="folder for census_A.json, census_B.json, "
                                                "census.md and census.png")
    options.add_seed(ce, 2030, "2030; it draws the random robots and the perturbations")
    options.add_quiet(ce)
    options.add_json(ce, "the census of each case; the default is its tables")
    add_params(ce, opt.Census, opt.MODEL_NAMES)
    ce.set_defaults(func=_census)



STUDY_DT = {"A": 0.05, "B": 0.02}  # the symmetry study's steps (presets: dt_a, dt_b)
# The full study's stored summary: the GP elites drawn beside the landscape (under the book's
# package folder).
STORED_SUMMARY = "symmetry/data/symmetry_full.json"
MAX_ELITES_BYTES = 64 << 20  # a study's summary.json is some 100 KB


class _Progress:
    """Progress of the landscape on stderr: a bar on a terminal, a line every 15 s otherwise."""

    def __init__(self, quiet: bool, what: str = "landscape"):
        import sys

        self.what = what
        self.quiet, self.tty = quiet, sys.stderr.isatty()
        self.bar = None
        self.last = 0.0
        if not quiet and self.tty:
            from rich.console import Console
            from rich.progress import Progress

            self.bar = Progress(console=Console(stderr=True), transient=True)
            self.bar.start()
            self.task = self.bar.add_task(what, total=1)

    def callback(self, case: str):
        import sys
        import time

        def tick(stage, done, total):
            if self.quiet:
                return
            if self.bar is not None:
                self.bar.update(self.task, description=f"case {case}: {stage}", completed=done,
                                total=max(total, 1))
            elif time.monotonic() - self.last > 15 or done == total:
                self.last = time.monotonic()
                print(f"{self.what} case {case}: {stage} {done}/{total}", file=sys.stderr,
                      flush=True)
        return tick

    def close(self) -> None:
        if self.bar is not None:
            self.bar.stop()


# -- commands -----------------------------------------------------------------------------------
def _show(args) -> int:
    import os
    import shutil
    import tempfile
    from pathlib import Path

    from evorobo.errors import UserError
    from evorobo.files import check_output
    from evorobo_studies.symmetry.analysis import pictures

    o = checked(opt.Show, args)
    seconds = o.seconds
    arena, table, morph = o.robot()
    check_output(args.out, "--out")
    prefix = Path(args.out)
    if not prefix.name:
        raise UserError(f"--out: {args.out!r} has no file name prefix")
    # draw into a fresh folder beside the outputs, then move the files in: nothing is left
    # behind when a picture fails or the folder cannot be written
    try:
        work = Path(tempfile.mkdtemp(prefix=f".{prefix.name}.", suffix=".part",
                                     dir=prefix.parent))
    except OSError as exc:
        raise UserError(f"--out: cannot write in {str(prefix.parent)!r} "
                        f"({exc.strerror or exc})") from None
    try:
        made = pictures.show_individual(table, morph, arena, o.seed, work / prefix.name,
                                        seconds, title=o.tree)
        files = []
        for f in made:
            dest = prefix.parent / Path(f).name
            os.replace(f, dest)
            files.append(str(dest))
    except OSError as exc:
        raise UserError(f"--out: cannot write {str(prefix)!r}* ({exc.strerror or exc})") from None
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print(json.dumps({"files": files}))
    return 0


def _classify(args) -> int:
    from evorobo_studies.symmetry.analysis import classify as cl

    o = checked(opt.Classify, args)
    arena, table, morph = o.robot()
    seed = cl.SEED if o.seed is None else o.seed
    share = cl.MIN_SHARE if o.min_share is None else o.min_share
    res = cl.classify(table, morph, arena, trials=o.trials, seed=seed, min_share=share)
    out = {"case": arena.case, **res.to_json(), "trials": o.trials, "seed": seed,
           "min_share": share, "sensor_axis": arena.sensor_axis, "target": arena.target,
           **arena.motor_reading()}
    if args.json:
        print(dumps(out))
    else:
        regions = "; ".join(f"{r['action']} on {','.join(r['states'])} ({100 * r['share']:.0f} %)"
                            for r in out["regions"])
        theta = "none" if res.theta_cpa is None else f"{res.theta_cpa:.1f} deg"
        print(f"case {arena.case}: Type {res.kind} (sensors used: "
              f"{','.join(res.sensors_used) or 'none'}; regions: {regions}; theta_cpa {theta}; "
              f"{res.samples} samples)")
    return 0


def gp_elites(path) -> dict:
    """case -> {"elites": (mean, sd, n), "best": (mean, sd, n)} from a symmetry summary.json
    (the study's, or the stored full study's, whose tables sit under "result")."""
    from evorobo.errors import UserError

    try:
        with open(path, "rb") as f:  # capped: /dev/zero or a huge file is not a summary
            raw = f.read(MAX_ELITES_BYTES + 1)
        if len(raw) > MAX_ELITES_BYTES:
            raise UserError(f"--elites: {str(path)!r} is not a symmetry study summary (larger "
                            f"than {MAX_ELITES_BYTES >> 20} MiB)")
        data = json.loads(raw.decode("utf-8"))
    except (OSError, ValueError) as exc:
        raise UserError(f"--elites: cannot read {str(path)!r} ({exc})") from None
    data = data.get("result", data) if isinstance(data, dict) else {}
    cases = data.get("cases") if isinstance(data, dict) else None
    if not isinstance(cases, dict):
        raise UserError(f"--elites: {str(path)!r} is not a symmetry study summary (no cases)")
    out = {}
    for case, c in cases.items():
        if isinstance(c, dict) and "fitness_elites" in c:
            out[case] = {"elites": tuple(c["fitness_elites"]),
                         "best": tuple(c.get("fitness_best_per_run") or ())}
    return out


def target_speed_md(results: dict) -> str:
    """The random target's mean speed in each case (`sim.target_speed`), beside the robot's."""
    from evorobo.tasks.pursuit.model import CASES

    parts = [f"{c} {s['mean_speed']:.3f} m/s ({100 * s['share']:.0f} % of its top speed "
             f"{s['top_speed']:g}; the robot's {CASES[c][0]:g})"
             for c, s in ((c, r.get("target_speed")) for c, r in results.items()) if s]
    return f"\nTarget's mean speed: {'; '.join(parts)}.\n" if parts else ""


def _landscape(args) -> int:
    import sys
    import time
    from pathlib import Path

    import evorobo_studies
    from evorobo.files import check_output_dir, ensure_dir, write_outputs
    from evorobo.tasks.pursuit.model import INTEGRATORS, Arena
    from evorobo.tasks.pursuit.sim import target_speed
    from evorobo_studies.symmetry.landscape import analysis as ls

    o = checked(opt.Landscape, args)
    cases = opt.cases_of(o.case, "--case")
    model, dt = o.arena_keys(), o.dt
    budget = ls.Budget(validate_trials=o.validate_trials, seed=o.seed,
                       popsize=o.popsize).scaled(o.budget)
    budget.check()
    out = check_output_dir(args.out) if args.out else None
    elites_path = args.elites or Path(evorobo_studies.__file__).parent / STORED_SUMMARY
    elites = gp_elites(elites_path) if (args.elites or Path(elites_path).exists()) else {}
    ls._cma()  # a missing pycma is one line before any work
    arenas = {c: Arena(c, dt=STUDY_DT[c] if dt is None else dt, integrator=INTEGRATORS[0],
                       **model) for c in cases}
    show = _Progress(args.quiet)
    results, seconds = {}, {}
    for case in cases:
        t0 = time.perf_counter()
        results[case] = ls.landscape(arenas[case], budget, show.callback(case))
        seconds[case] = round(time.perf_counter() - t0, 1)
        results[case]["seconds"] = seconds[case]
        results[case]["target_speed"] = target_speed(arenas[case])
    show.close()
    md = ls.summary_md(results, elites) + target_speed_md(results)
    if out is not None:  # every file or none
        ensure_dir(out)
        chapter = {"A": 0.218, "B": 0.278}  # Table 2's elite fitness
        files = [(out / f"landscape_{case}.json",
                  lambda f, r=res: f.write(json.dumps(r, indent=1, default=float) + "\n"), False)
                 for case, res in results.items()]
        files += [(out / "landscape.md", lambda f: f.write(md), False),
                  (out / "landscape.png", lambda f: ls.figure(results, f, elites, chapter), True)]
        write_outputs(files)
    if args.json:
        print(json.dumps(results[cases[0]] if len(cases) == 1 else results, default=float))
    else:
        print(md, end="")
        print(f"seconds: {', '.join(f'{c} {s:g}' for c, s in seconds.items())}"
              + (f"; files in {out}" if out is not None else ""))
    if not args.quiet:
        print(f"landscape: {', '.join(f'case {c} {s:g} s' for c, s in seconds.items())}",
              file=sys.stderr)
    return 0


REPO_LANDSCAPES = "docs/figures/symmetry/landscape"  # in a source checkout, beside src/


def find_landscape(case: str, arena, path=None) -> tuple[dict | None, str]:
    """(the case's landscape under the arena's model, where it came from): `path` (a folder or
    a landscape JSON file), else the repository's landscape folders ("default" first); None
    when none matches the model."""
    from pathlib import Path

    import evorobo
    from evorobo_studies.symmetry.census.analysis import same_model

    if path is not None:
        p = Path(path)
        f = p / f"landscape_{case}.json" if p.is_dir() else p
        try:
            land = json.loads(f.read_text())
        except (OSError, ValueError) as exc:
            raise UserError(f"--landscape: cannot read {str(f)!r} ({exc})") from None
        if not isinstance(land, dict) or land.get("case") != case or "tables" not in land:
            raise UserError(f"--landscape: {str(f)!r} is not a landscape of case {case}")
        if not same_model(land.get("model") or {}, arena):
            raise UserError(f"--landscape: {str(f)!r} was run under another model "
                            f"({land.get('model')})")
        return land, str(f)
    repo = Path(evorobo.__file__).resolve().parents[2]
    root = repo / REPO_LANDSCAPES
    folders = sorted(root.glob("*"), key=lambda d: (d.name != "default", d.name))
    for d in folders:
        f = d / f"landscape_{case}.json"
        if not f.is_file():
            continue
        try:
            land = json.loads(f.read_text())
        except (OSError, ValueError):
            continue
        if same_model(land.get("model") or {}, arena):
            return land, str(f.relative_to(repo))  # recorded: no path of this machine
    return None, "no landscape under this model (run evorobo pursuit landscape with the same " \
                 "model options and pass --landscape)"


def _census(args) -> int:
    import os
    import sys
    import time
    from pathlib import Path

    from evorobo.files import check_output_dir, ensure_dir, write_outputs
    from evorobo.tasks.pursuit.model import INTEGRATORS, Arena
    from evorobo_studies.symmetry.census import analysis as cs
    from evorobo_studies.symmetry.census import summary as summ

    o = checked(opt.Census, args)
    cases = opt.cases_of(o.case, "--case")
    bands = {c: cs.parse_band(o.band, c) for c in cases}
    budget = cs.CensusBudget(robots=o.budget, trials=o.trials, perturbations=o.perturbations,
                             seed=o.seed)
    budget.check()
    out = check_output_dir(args.out) if args.out else None
    if args.gp_db is not None and not Path(args.gp_db).is_file():
        raise UserError(f"--gp-db: {args.gp_db}: no such database")
    arenas = {c: Arena(c, dt=STUDY_DT[c] if o.dt is None else o.dt, integrator=INTEGRATORS[0],
                       **o.arena_keys()) for c in cases}
    lands = {c: find_landscape(c, arenas[c], args.landscape) for c in cases}
    bests = {}
    for c in cases:
        if args.gp_db is not None:
            exp = args.experiment or f"symmetry-{c}-noise000-p300g300n2c80e3"
            bests[c] = (cs.stored_bests(args.gp_db, exp, arenas[c]), exp)
    show = _Progress(args.quiet, "census")
    results = {}
    for c in cases:
        t0, c0 = time.perf_counter(), _cpu()
        best, exp = bests.get(c, (None, None))
        res = cs.census(arenas[c], bands[c], budget, lands[c][0], best, show.callback(c))
        res["landscape"] = lands[c][1]
        res["experiment"] = exp
        res["db"] = None if args.gp_db is None else os.path.basename(args.gp_db)
        res["seconds"] = round(time.perf_counter() - t0, 1)
        res["cpu_seconds"] = round(_cpu() - c0, 1)
        results[c] = res
    show.close()
    md = summ.census_md(results) + "\n" + summ.basins_md(results)
    if out is not None:  # every file or none
        ensure_dir(out)
        files = [(out / f"census_{c}.json",
                  lambda f, r=r: f.write(json.dumps(r, indent=1, default=float) + "\n"), False)
                 for c, r in results.items()]
        files += [(out / "census.md", lambda f: f.write(md), False),
                  (out / "census.png", lambda f: summ.figure(results, f), True)]
        write_outputs(files)
    if args.json:
        print(json.dumps(results[cases[0]] if len(cases) == 1 else results, default=float))
    else:
        print(md, end="")
        print("seconds: " + ", ".join(f"{c} {r['seconds']:g} (CPU {r['cpu_seconds']:g})"
                                      for c, r in results.items())
              + (f"; files in {out}" if out is not None else ""))
    if not args.quiet:
        print("census: " + ", ".join(f"case {c} {r['seconds']:g} s" for c, r in results.items()),
              file=sys.stderr)
    return 0


def _cpu() -> float:
    """CPU seconds of this process, all threads (the kernels run on every core)."""
    import os

    t = os.times()
    return t.user + t.system
