"""The memory study (Kim): how many FSM states does the artificial ant need, and do finite-state
machines beat Koza's GP at the same evaluation budget?

Evolves Mealy FSMs of 1..10 states and Koza GP programs on Santa Fe (600 steps) and John Muir
(200 steps), every structure with the same population and generation count (so the same budget
of evaluations per run), then reports per trail: success rate with interval, computational effort
E with intervals, Kim's Eq. 1 effort, Lee's cost, best fitness, this project's fitness-beta
model of success, the pairwise significance matrix (Holm), figures, and a stated answer.
Parameters the chapter does not give are the fields of `MemoryParams` (docs/memory-study.md).
`--validate` runs the GP baseline's validation instead (docs/memory-study.md, "Validating the GP
baseline"; `ValidationParams`).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import time
from dataclasses import dataclass, field
from pathlib import Path

from evorobo.options import dumps

HELP = "how many FSM states the ant needs; FSMs against Koza GP at equal budget"

# The study protocol (evorobo.studies.protocol): its report page and its place in `reproduce`.
TITLE = 'Memory: how many states does the ant need?'
SUMMARY = ("Kim: finite-state machines with 1..10 states against Koza's GP on the Santa Fe and "
           "John Muir trails at equal evaluation budget; success rates, computational effort "
           "and their intervals.")
COMMAND = "evorobo study memory --quick"
PREFIXES = ('memory-',)
REPRODUCE = True


def report_section(db: Path, names: list[str], data: dict, figdir: Path) -> dict:
    """Its report page (evorobo.studies.memory_section)."""
    import sys

    from evorobo.studies.memory_section import section

    return section(sys.modules[__name__], db, names, data, figdir)


def scaling_base() -> dict:
    """A small experiment for `evorobo bench scaling memory` (enough work to be measured: a
    point takes seconds on a shared 2-core machine)."""
    return {"config": raw_config(QUICK, "scaling-memory", "santafe", 600, 4),
            "set": {"experiment.runs": 4, "evolution.population": 1000,
                    "evolution.generations": 100},
            "vary": "evolution.population=500,1000,2000"}

# One database for every command (evorobo.options: results/evorobo.db or $EVOROBO_DB); the
# experiment names keep the presets apart: memory-*, memory-quick-*, memval-*, memval-quick-*.


@dataclass(frozen=True)
class MemoryParams:
    """Study parameters. The chapter gives none of these numbers; the defaults are ours."""

    runs: int = 50
    population: int = 500
    generations: int = 201  # evaluated, generation 0 included: <= 100,500 evaluations per run
    states: tuple[int, ...] = tuple(range(1, 11))
    gp: bool = True
    trails: tuple[tuple[str, int], ...] = (("santafe", 600), ("johnmuir", 200))
    seed: int = 2006
    # Evolution, the same for every structure: tournament selection, one elite.
    tournament_size: int = 5
    elitism: int = 1
    # FSM variation: crossover of whole state rows; mutation redraws table entries.
    fsm_crossover: float = 0.6
    fsm_mutation: float = 0.4
    # GP variation: Koza's shares (90 % crossover, the rest reproduction, no mutation); depth 17.
    gp_crossover: float = 0.9
    gp_mutation: float = 0.0
    gp_max_depth: int = 17
    z: float = 0.99
    level: float = 0.95
    bootstrap: int = 2000
    extra_genome: dict = field(default_factory=dict)  # genome keys passed to every FSM

    @property
    def budget(self) -> int:
        return self.population * self.generations


FULL = MemoryParams()
QUICK = MemoryParams(runs=8, population=60, generations=41, states=(1, 2, 3, 4, 6, 8, 10),
                     bootstrap=500)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--quick", action="store_true",
                   help="a small version (8 runs per structure, 7 FSM sizes, small budget)")
    from evorobo import options

    options.add_db(p)
    options.add_workers(p)
    p.add_argument("--runs", type=int, default=None, help="runs per structure and trail")
    p.add_argument("--out", type=Path, default=None,
                   help="folder for tables and figures (default: next to the database)")
    p.add_argument("--analyse-only", action="store_true",
                   help="do not run anything: analyse what the database holds")
    options.add_quiet(p)
    options.add_set(p)
    options.add_seed(p, None, f"the preset's, {FULL.seed}; another seed names the experiments "
                              "after it")
    p.add_argument("--validate", action="store_true",
                   help="instead: GP at Koza's 1992 settings (evorobo and DEAP) and the study's "
                        "GP at 400 and 600 steps")
    p.add_argument("--deap-runs", type=int, default=None,
                   help="with --validate: DEAP runs (default 100; 0 in quick mode)")
    p.add_argument("--pareto", action="store_true",
                   help="instead: NSGA-II over FSMs of up to 10 states, food eaten against "
                        "states used (the Pareto front; evorobo.studies.memory_pareto)")


def run(args: argparse.Namespace) -> int:
    from evorobo.errors import UserError

    if getattr(args, "validate", False):
        return run_validation(args)
    if getattr(args, "pareto", False):
        from evorobo.studies.memory_pareto import run as run_pareto

        return run_pareto(args)
    params = QUICK if args.quick else FULL
    if args.runs is not None:
        if args.runs < 2:
            raise UserError(f"--runs: must be at least 2, got {args.runs}")
        params = dataclasses.replace(params, runs=args.runs)
    # --quick with one worker runs in this process on one thread: its 60-ant populations fill
    # one kernel chunk, so a process pool and kernel threads only add start-up and
    # synchronisation (measured: 92 s with one worker against 128 s with two on the loaded
    # 2-core machine, and the kernel 8x faster on one thread than on two there).
    from evorobo import options

    workers = options.check_workers(args.workers)
    options.check_seed(getattr(args, "seed", None))
    threads = None
    if args.quick and workers == 1 and not args.analyse_only:
        import numba

        threads = numba.get_num_threads()
        numba.set_num_threads(1)
    try:
        return _run(args, params, workers)
    finally:
        if threads is not None:  # leave the caller's setting as it was (tests share a process)
            numba.set_num_threads(threads)


def _run(args: argparse.Namespace, params: MemoryParams, workers: int) -> int:
    from evorobo.errors import UserError

    db = Path(args.db)
    out = args.out or (db.parent / ("memory-quick" if args.quick else "memory"))
    prefix = "memory-quick" if args.quick else "memory"
    specs = _overridden(make_specs(params, prefix), args)
    t0 = time.perf_counter()
    if not args.analyse_only:
        run_specs(specs, db, workers, quiet=args.quiet)
    seconds = time.perf_counter() - t0
    import sqlite3

    from pandas.errors import DatabaseError as PandasDatabaseError

    try:
        result = analyse(db, specs, params, out)
    except (sqlite3.DatabaseError, PandasDatabaseError) as exc:
        raise UserError(f"{db}: damaged or unreadable database "
                        f"({exc.__cause__ or exc})") from None
    result["seconds_running"] = None if args.analyse_only else round(seconds, 1)
    result["workers"] = workers
    write_outputs(result, out, db)
    from evorobo.options import fit_table, results_console

    con = results_console()  # a log file: lines are not wrapped, tables fit 80 columns
    for trail in result["trails"]:
        con.print(fit_table(console_table(trail), con, note=f"{out}/summary.json has them all"))
    for line in result["answer"]:
        con.print(line, markup=False, highlight=False)
    con.print(f"tables, figures and summary.json in {out}"
              + ("" if args.analyse_only else f"; {seconds:.0f} s of runs"))
    return 0


# -- the experiments ------------------------------------------------------------------------------


def structure_label(states: int | None) -> str:
    return "GP" if states is None else f"FSM-{states}"


def make_specs(params: MemoryParams, prefix: str = "memory") -> list[dict]:
    """One spec per (trail, structure): experiment name, labels and the raw config."""
    from evorobo.tasks.ant.trails import load_trail

    specs = []
    structures: list[int | None] = list(params.states) + ([None] if params.gp else [])
    for trail, steps in params.trails:
        food = load_trail(trail).food
        for states in structures:
            label = structure_label(states)
            name = f"{prefix}-{trail}-{'gp' if states is None else f'fsm{states:02d}'}"
            specs.append({"name": name, "trail": trail, "steps": steps, "food": food,
                          "states": states, "label": label,
                          "config": raw_config(params, name, trail, steps, states)})
    return specs


def raw_config(params: MemoryParams, name: str, trail: str, steps: int,
               states: int | None) -> dict:
    if states is None:
        genome = {"kind": "gp", "max_depth": params.gp_max_depth}
        cross, mut = params.gp_crossover, params.gp_mutation
    else:
        genome = {"kind": "fsm", "states": states, **params.extra_genome}
        cross, mut = params.fsm_crossover, params.fsm_mutation
    return {
        "experiment": {"name": name, "seed": params.seed, "runs": params.runs,
                       "description": f"memory study: {structure_label(states)} on {trail}"},
        "task": {"kind": "ant", "trail": trail, "steps": steps},
        "genome": genome,
        "evolution": {"population": params.population, "generations": params.generations,
                      "selection": "tournament", "tournament_size": params.tournament_size,
                      "crossover": cross, "mutation": mut, "elitism": params.elitism,
                      "stop_at_success": True, "top_k": 1},
    }


def _overridden(specs: list[dict], args: argparse.Namespace) -> list[dict]:
    """`--set` (and `--seed`) applied to every experiment; they are named after the overrides."""
    from evorobo.options import study_overrides

    sets = list(getattr(args, "set", None) or [])
    seed = getattr(args, "seed", None)
    if seed is not None:
        sets.append(f"experiment.seed={seed}")
    return study_overrides(specs, sets)


def run_specs(specs: list[dict], db: Path, workers: int, quiet: bool = False) -> None:
    """Run (or resume) every experiment; each run is one segment (checkpoint at its end)."""
    from evorobo.runs.batch import run_experiments

    run_experiments([(f"{s['label']} on {s['trail']}", s["config"]) for s in specs], db,
                    workers=workers, quiet=quiet, title="memory study")


# -- analysis -------------------------------------------------------------------------------------


def analyse(db: Path, specs: list[dict], params: MemoryParams, out: Path) -> dict:
    """Tables, significance matrices, figures and the answer, from the stored runs."""
    import numpy as np

    from evorobo.errors import UserError
    from evorobo.runs.store import Store
    from evorobo.stats import beta_model, compare, effort, summary

    trails = []
    with Store(db, readonly=True) as store:
        configs = store.experiments().set_index("name")["config"]
        names = set(configs.index)
        missing = [s["name"] for s in specs if s["name"] not in names]
        if missing:
            raise UserError(f"{db}: the memory study's experiments are not there yet "
                            f"(missing {missing[0]}{' and others' if len(missing) > 1 else ''})")
        for trail, steps in params.trails:
            rows = []
            for s in (s for s in specs if s["trail"] == trail):
                runs = store.runs(s["name"])
                st = summary.summarise(s["name"], runs, configs[s["name"]], params.z, params.level,
                                       bootstrap=params.bootstrap)
                done = runs[runs["status"] == "done"]
                best = done["best_fitness"].to_numpy(np.float64)
                fs = done["first_success_generation"]
                x = beta_model.normalise(best, 0.0, float(s["food"]))
                rng = np.random.default_rng(summary.BOOTSTRAP_SEED)
                kim = beta_model.success_probability(x, (s["food"] - 0.5) / s["food"], rng,
                                                     params.level, resamples=params.bootstrap)
                fs_arr = np.where(fs.isna(), -1, fs.fillna(-1)).astype(np.int64)
                kim_e = effort.kim_effort(fs_arr, st["generation_indices"], st["population"],
                                          params.z)
                rows.append({**st, "label": s["label"], "states": s["states"],
                             "kim_effort": kim_e.minimum, "kim_effort_generation": kim_e.generation,
                             "kim_effort_final": kim_e.final,
                             "best": best.tolist(), "normalised": x.tolist(),
                             "first_success": np.where(fs.isna(), -1, fs.fillna(-1))
                             .astype(int).tolist(),
                             "kim": {"probability": kim.probability, "ci": [kim.low, kim.high],
                                     "a": kim.fit.a, "b": kim.fit.b, "method": kim.fit.method,
                                     "squeezed": kim.fit.squeezed, "note": kim.reason}})
            pw = compare.pairwise([r["label"] for r in rows], [r["successes"] for r in rows],
                                  [r["runs"] for r in rows], [r["best"] for r in rows])
            food = next(s["food"] for s in specs if s["trail"] == trail)
            trails.append({"trail": trail, "steps": steps, "food": food, "rows": rows,
                           "pairwise": _pairwise_json(pw)})
    for t in trails:
        t["table_md"] = table_markdown(t["rows"])
        t["matrix_md"] = matrix_markdown(t["pairwise"])
    result = {"params": _params_json(params), "budget_per_run": params.budget,
              "trails": trails}
    result["answer"] = answer(trails, params)
    result["figures"] = figures(trails, params, out)
    return result


def _pairwise_json(pw) -> dict:
    def m(a):
        return [[None if v != v else float(v) for v in row] for row in a]

    return {"names": pw.names, "fisher": m(pw.fisher), "fisher_holm": m(pw.fisher_holm),
            "mann_whitney": m(pw.mann_whitney), "mann_whitney_holm": m(pw.mann_whitney_holm),
            "prob_greater": m(pw.prob_greater), "level": pw.level}


def _params_json(params: MemoryParams) -> dict:
    d = dataclasses.asdict(params)
    d["trails"] = [list(t) for t in params.trails]
    d["states"] = list(params.states)
    return d


def _e(x) -> str:
    return "∞" if x is None else f"{x:,.0f}"


def table_markdown(rows: list[dict]) -> str:
    """Columns: the success rate with its beta-posterior interval over success counts (uniform
    prior, the reading consistent with Lee's formula: the primary interval), Koza's effort E
    with its intervals and i*, Kim's Eq. 1 effort (no ceiling on R), Lee's cost, best fitness,
    and this project's fitness-beta model (a beta density fitted to best fitness / food)."""
    head = ("| structure | runs | successes | success rate [95% beta posterior] | "
            "Koza E [CI from P] | E [bootstrap CI] | i* | Kim Eq. 1 E (i) | Lee | "
            "best fitness mean | max | fitness-beta model P [CI] (ours) |")
    lines = [head, "|" + "---|" * 12]
    for r in rows:
        lo, hi = r["success_rate_ci"]
        k = r["kim"]
        kim_e = r.get("kim_effort")
        kim_txt = "∞" if kim_e is None else f"{kim_e:,.0f} ({r['kim_effort_generation']})"
        lines.append(
            f"| {r['label']} | {r['runs']} | {r['successes']} | {r['success_rate']:.2f} "
            f"[{lo:.2f}, {hi:.2f}] | {_e(r['effort'])} [{_e(r['effort_ci'][0])}, "
            f"{_e(r['effort_ci'][1])}] | [{_e(r['effort_ci_bootstrap'][0])}, "
            f"{_e(r['effort_ci_bootstrap'][1])}] | "
            f"{'-' if r['effort_generation'] is None else r['effort_generation']} | "
            f"{kim_txt} | {r['lee']:,.0f} | {r['best_fitness_mean']:.1f} | "
            f"{r['best_fitness_max']:.0f} | "
            f"{k['probability']:.3f} [{k['ci'][0]:.3f}, {k['ci'][1]:.3f}] |")
    return "\n".join(lines)


def console_table(trail: dict):
    from rich.markup import escape
    from rich.table import Table

    t = Table(title=f"{trail['trail']} ({trail['steps']} steps)")
    for col in ("structure", "successes", "rate [posterior CI]", "Koza E [CI]", "i*",
                "Kim Eq.1 E", "Lee", "best mean/max", "fitness-beta P (ours)"):
        t.add_column(col, justify="left" if col == "structure" else "right")
    for r in trail["rows"]:
        lo, hi = r["success_rate_ci"]
        k = r["kim"]
        t.add_row(*map(escape, [r["label"], f"{r['successes']}/{r['runs']}",
                  f"{r['success_rate']:.2f} [{lo:.2f}, {hi:.2f}]",
                  f"{_e(r['effort'])} [{_e(r['effort_ci'][0])}, {_e(r['effort_ci'][1])}]",
                  "-" if r["effort_generation"] is None else str(r["effort_generation"]),
                  _e(r.get("kim_effort")), f"{r['lee']:,.0f}",
                  f"{r['best_fitness_mean']:.1f}/{r['best_fitness_max']:.0f}",
                  f"{k['probability']:.3f} [{k['ci'][0]:.3f}, {k['ci'][1]:.3f}]"]))
    return t


def matrix_markdown(pw: dict) -> str:
    """Holm-adjusted Fisher p-values (upper triangle) and Mann-Whitney (lower); * < level."""
    names = pw["names"]
    lines = ["| | " + " | ".join(names) + " |", "|---|" + "---|" * len(names)]
    for i, a in enumerate(names):
        cells = []
        for j in range(len(names)):
            if i == j:
                cells.append("—")
                continue
            p = pw["fisher_holm"][i][j] if j > i else pw["mann_whitney_holm"][i][j]
            cells.append("" if p is None else f"{p:.2g}{'*' if p < pw['level'] else ''}")
        lines.append(f"| {a} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def answer(trails: list[dict], params: MemoryParams) -> list[str]:
    """The study's answer, one sentence per finding, with the numbers behind it."""
    out = []
    for t in trails:
        rows = t["rows"]
        pw = t["pairwise"]
        names = pw["names"]
        fsm = [r for r in rows if r["states"] is not None]
        gp = next((r for r in rows if r["states"] is None), None)
        head = f"{t['trail']} ({t['steps']} steps):"
        solved = [r for r in fsm if r["successes"] > 0]
        if not solved:
            out.append(f"{head} no FSM of {fsm[0]['states']}..{fsm[-1]['states']} states solved "
                       f"the trail in {fsm[0]['runs']} runs each at this budget.")
        else:
            first = solved[0]
            best = max(fsm, key=lambda r: (r["success_rate"], -r["states"]))
            bi = names.index(best["label"])
            same = [r for r in fsm if r is best or (
                pw["fisher_holm"][names.index(r["label"])][bi] is not None
                and pw["fisher_holm"][names.index(r["label"])][bi] >= pw["level"])]
            fewest = min(same, key=lambda r: r["states"])
            out.append(
                f"{head} the fewest states that solve it at least once: {first['states']} "
                f"({first['successes']}/{first['runs']}). The best FSM is {best['label']} "
                f"(success {best['success_rate']:.2f} "
                f"[{best['success_rate_ci'][0]:.2f}, {best['success_rate_ci'][1]:.2f}], "
                f"E = {_e(best['effort'])}); the fewest states not significantly worse than it "
                f"(Fisher, Holm, {pw['level']}): {fewest['states']} "
                f"(success {fewest['success_rate']:.2f}).")
        if gp is not None:
            gi = names.index("GP")
            better = [r for r in fsm if _sig(pw, names.index(r["label"]), gi)
                      and r["success_rate"] > gp["success_rate"]]
            worse = [r for r in fsm if _sig(pw, names.index(r["label"]), gi)
                     and r["success_rate"] < gp["success_rate"]]
            txt = (f"{head} GP succeeds in {gp['successes']}/{gp['runs']} runs "
                   f"({gp['success_rate']:.2f} [{gp['success_rate_ci'][0]:.2f}, "
                   f"{gp['success_rate_ci'][1]:.2f}], E = {_e(gp['effort'])}). ")
            if better:
                txt += ("FSMs significantly beat GP at equal budget with "
                        + ", ".join(f"{r['states']}" for r in better) + " states")
                top = max(better, key=lambda r: r["success_rate"])
                pg = pw["prob_greater"][names.index(top["label"])][gi]
                txt += (f" (e.g. {top['label']}: P(rate FSM > rate GP) "
                        + ("> 0.999" if pg > 0.999 else f"= {pg:.3f}") + ")")
            else:
                txt += "No FSM size beats GP significantly"
            if worse:
                txt += "; GP is significantly better than " + ", ".join(
                    r["label"] for r in worse)
            out.append(txt + ".")
        if "best_fitness_mean" in rows[0]:
            out.append(_fitness_sentence(head, rows, pw))
    return out


def _fitness_sentence(head: str, rows: list[dict], pw: dict) -> str:
    """What best fitness says (Mann-Whitney, Holm): it separates structures that never succeed."""
    names = pw["names"]
    top = max(rows, key=lambda r: r["best_fitness_mean"])
    ti = names.index(top["label"])
    fsm = [r for r in rows if r["states"] is not None]
    same = [r for r in fsm if r is top or not _sig(pw, names.index(r["label"]), ti,
                                                   "mann_whitney_holm")]
    txt = (f"{head} by best fitness, the top structure is {top['label']} (mean "
           f"{top['best_fitness_mean']:.1f} food); ")
    if same:
        fewest = min(same, key=lambda r: r["states"])
        txt += (f"the fewest states not significantly below it (Mann-Whitney, Holm) are "
                f"{fewest['states']} (mean {fewest['best_fitness_mean']:.1f})")
    else:
        txt += "every FSM size is significantly below it (Mann-Whitney, Holm)"
    if "GP" in names:
        gi = names.index("GP")
        gp = rows[gi]
        hi = [r["label"] for r in fsm if _sig(pw, names.index(r["label"]), gi, "mann_whitney_holm")
              and r["best_fitness_mean"] > gp["best_fitness_mean"]]
        lo = [r["label"] for r in fsm if _sig(pw, names.index(r["label"]), gi, "mann_whitney_holm")
              and r["best_fitness_mean"] < gp["best_fitness_mean"]]
        txt += (f"; GP (mean {gp['best_fitness_mean']:.1f}) is significantly below "
                + (", ".join(hi) if hi else "no FSM size")
                + " and significantly above " + (", ".join(lo) if lo else "no FSM size"))
    return txt + "."


def _sig(pw: dict, i: int, j: int, test: str = "fisher_holm") -> bool:
    p = pw[test][i][j]
    return p is not None and p < pw["level"]


# -- figures --------------------------------------------------------------------------------------


def figures(trails: list[dict], params: MemoryParams, out: Path) -> list[str]:
    import numpy as np

    from evorobo.stats import beta_model, plots

    files = []
    fig, axes = plots.figure(2, len(trails), figsize=(5.5 * len(trails), 7), squeeze=False)
    for ax, t in zip(axes[1], trails):
        _best_fitness_panel(ax, t)
    for ax, t in zip(axes[0], trails):
        fsm = [r for r in t["rows"] if r["states"] is not None]
        x = [r["states"] for r in fsm]
        plots.success_rates(ax, x, [r["success_rate"] for r in fsm],
                            [r["success_rate_ci"][0] for r in fsm],
                            [r["success_rate_ci"][1] for r in fsm], label="FSM")
        gp = next((r for r in t["rows"] if r["states"] is None), None)
        if gp is not None:
            ax.axhline(gp["success_rate"], color="C3", ls="--", label="GP")
            ax.axhspan(*gp["success_rate_ci"], color="C3", alpha=0.12)
        ax.set_xlabel("FSM states")
        ax.set_xticks(x)
        ax.set_title(f"{t['trail']} ({t['steps']} steps), {params.runs} runs each, "
                     f"{params.level:.0%} intervals", fontsize=9)
        ax.legend(fontsize=8)
    files.append(str(plots.save(fig, out / "success_vs_states.png")))

    for t in trails:
        fig, (ax_p, ax_i) = plots.figure(1, 2, figsize=(11, 4))
        n = len([r for r in t["rows"] if r["states"] is not None])
        for k, r in enumerate(t["rows"]):
            plots.curves(ax_p, ax_i, np.asarray(r["first_success"]), r["generation_indices"],
                         r["population"], r["label"], params.z)
            line = ax_p.get_lines()[-1]
            color = "black" if r["states"] is None else _cmap(k / max(1, n - 1))
            line.set_color(color)
            if r["states"] is None:
                line.set_linestyle("--")
            if r["successes"]:
                for ln in ax_i.get_lines()[-2:]:
                    ln.set_color(color)
                if r["states"] is None:
                    ax_i.get_lines()[-2].set_linestyle("--")
        ax_p.set_title(f"{t['trail']}: cumulative success P(M, i)", fontsize=9)
        ax_i.set_title(f"{t['trail']}: effort I(M, i, z); dots = minimum E", fontsize=9)
        ax_p.legend(fontsize=7, ncol=2)
        files.append(str(plots.save(fig, out / f"curves_{t['trail']}.png")))

        rows = t["rows"]
        ncol = 4
        nrow = -(-len(rows) // ncol)
        fig, axes = plots.figure(nrow, ncol, figsize=(12, 2.6 * nrow), squeeze=False)
        for ax, r in zip(axes.ravel(), rows):
            x = np.asarray(r["normalised"])
            k = r["kim"]
            fit = beta_model.BetaFit(k["a"], k["b"], k["method"], len(x), k["squeezed"])
            plots.beta_histogram(ax, x, fit, f"{r['label']}: {r['successes']}/{r['runs']} solved, "
                                 f"fitness-beta P = {k['probability']:.2g}")
        for ax in axes.ravel()[len(rows):]:
            ax.axis("off")
        fig.suptitle(f"{t['trail']}: best fitness / {t['food']} food, with fitted beta density",
                     fontsize=10)
        files.append(str(plots.save(fig, out / f"beta_{t['trail']}.png")))
    return files


def _best_fitness_panel(ax, t: dict) -> None:
    """Mean best fitness against states, with normal 95 % bars (it still ranks structures
    when no run succeeds)."""
    from evorobo.stats.intervals import mean_normal as mean_ci

    fsm = [r for r in t["rows"] if r["states"] is not None]
    m, h = zip(*(mean_ci(r["best"]) for r in fsm))
    ax.errorbar([r["states"] for r in fsm], m, yerr=h, fmt="s", capsize=3, label="FSM")
    gp = next((r for r in t["rows"] if r["states"] is None), None)
    if gp is not None:
        gm, gh = mean_ci(gp["best"])
        ax.axhline(gm, color="C3", ls="--", label="GP")
        ax.axhspan(gm - gh, gm + gh, color="C3", alpha=0.12)
    ax.axhline(t["food"], color="grey", lw=0.8, ls=":")
    ax.set_xlabel("FSM states")
    ax.set_xticks([r["states"] for r in fsm])
    ax.set_ylabel(f"best fitness (food of {t['food']}), mean")
    ax.legend(fontsize=8)


def _cmap(v: float):
    import matplotlib

    return matplotlib.colormaps["viridis"](0.9 * v)


def write_outputs(result: dict, out: Path, db: Path | None = None) -> None:
    """summary.json and report.md, both or neither (`evorobo.files.write_texts`)."""
    from evorobo.files import ensure_dir, write_texts

    texts = {out / "summary.json": dumps(result, indent=1),
             out / "report.md": report_markdown(result)}
    ensure_dir(out)
    write_texts(texts, inputs=[db] if db is not None else [])


def report_markdown(result: dict) -> str:
    p = result["params"]
    lines = [f"# Memory study ({p['runs']} runs per structure and trail)", "",
             f"Budget per run: population {p['population']} x {p['generations']} generations = "
             f"{result['budget_per_run']:,} evaluations (same for every structure).", ""]
    if result.get("seconds_running") is not None:
        lines += [f"Running time: {result['seconds_running']:.0f} s with "
                  f"{result['workers']} workers.", ""]
    for t in result["trails"]:
        lines += [f"## {t['trail']} ({t['steps']} steps, {t['food']} food)", "", t["table_md"],
                  "", "Significance (Holm-adjusted p; upper triangle Fisher's exact test on "
                  "successes, lower triangle Mann-Whitney on best fitness; * below 0.05):", "",
                  t["matrix_md"], ""]
    lines += ["## Answer", ""] + [f"- {a}" for a in result["answer"]] + [""]
    lines += ["Figures: " + ", ".join(Path(f).name for f in result["figures"]), ""]
    return "\n".join(lines)


def report_results(db: Path, out: Path, quick: bool = False) -> dict:
    """For its report page: the study's result dict (tables as markdown, figure paths)."""
    params = QUICK if quick else FULL
    return analyse(Path(db), make_specs(params, "memory-quick" if quick else "memory"), params,
                   Path(out))


# -- validation of the GP baseline (docs/memory-study.md) ------------------------------------------

VALIDATION_SEED = 1992
DEAP_SEED = 1992


@dataclass(frozen=True)
class ValidationParams:
    """GP at Koza's (1992) own settings, in evorobo and in DEAP, and the memory study's GP at
    400 and 600 steps. `koza_runs` evorobo runs per step limit; the first `deap_runs` of the
    400-step ones are compared with as many DEAP runs."""

    koza_runs: int = 500
    deap_runs: int = 100
    study_gp_runs: int = 100
    steps: tuple[int, ...] = (400, 600)
    z: float = 0.99
    level: float = 0.95
    checkpoints: tuple[int, ...] = (0, 5, 10, 15, 20, 25, 30, 40, 50)
    # FSM sizes of the memory study run again at Koza's 400 steps (its budget, its runs)
    fsm_states: tuple[int, ...] = (7, 9)
    fsm_runs: int = 50


VALIDATION = ValidationParams()
VALIDATION_QUICK = ValidationParams(koza_runs=6, deap_runs=0, study_gp_runs=4, fsm_states=(9,),
                                    fsm_runs=4)


def koza_config(name: str, steps: int, runs: int, seed: int = VALIDATION_SEED) -> dict:
    """Koza (1992): population 500, 51 generations, fitness-proportionate selection on adjusted
    fitness, crossover 0.9 (90 % internal points), reproduction 0.1, no mutation, depth 17,
    ramped half-and-half 2..6, no size limit (32,000 nodes, the largest evorobo allows; depth
    17 keeps trees far below it in 51 generations), no elitism."""
    return {
        "experiment": {"name": name, "seed": seed, "runs": runs,
                       "description": f"GP at Koza's settings, Santa Fe, {steps} steps"},
        "task": {"kind": "ant", "trail": "santafe", "steps": steps},
        "genome": {"kind": "gp", "max_depth": 17, "max_size": 32000, "init_min_depth": 2,
                   "init_max_depth": 6, "internal_prob": 0.9, "crossover_tries": 1},
        "evolution": {"population": 500, "generations": 51, "selection": "koza",
                      "crossover": 0.9, "mutation": 0.0, "reproduction": 0.1, "elitism": 0,
                      "stop_at_success": True, "top_k": 1},
    }


def validation_specs(vp: ValidationParams, prefix: str = "memval") -> list[dict]:
    specs = []
    for steps in vp.steps:
        name = f"{prefix}-santafe-koza-{steps}"
        specs.append({"name": name, "label": f"Koza settings, {steps} steps", "steps": steps,
                      "kind": "koza", "config": koza_config(name, steps, vp.koza_runs)})
    study = dataclasses.replace(FULL, runs=vp.study_gp_runs)
    for steps in vp.steps:
        name = f"{prefix}-santafe-studygp-{steps}"
        specs.append({"name": name, "label": f"memory study's GP, {steps} steps", "steps": steps,
                      "kind": "study",
                      "config": raw_config(study, name, "santafe", steps, None)})
    fsm = dataclasses.replace(FULL, runs=vp.fsm_runs)
    for states in vp.fsm_states:
        name = f"{prefix}-santafe-fsm{states:02d}-400"
        specs.append({"name": name, "label": f"memory study's FSM-{states}, 400 steps",
                      "steps": 400, "kind": "fsm",
                      "config": raw_config(fsm, name, "santafe", 400, states)})
    return specs


def run_validation(args: argparse.Namespace) -> int:
    from evorobo.errors import UserError
    from evorobo.runs.batch import run_experiments

    vp = VALIDATION_QUICK if args.quick else VALIDATION
    if args.runs is not None:
        if args.runs < 2:
            raise UserError(f"--runs: must be at least 2, got {args.runs}")
        vp = dataclasses.replace(vp, koza_runs=args.runs, study_gp_runs=args.runs,
                                 fsm_runs=args.runs, deap_runs=min(vp.deap_runs, args.runs))
    if args.deap_runs is not None:
        if not 0 <= args.deap_runs <= vp.koza_runs:
            raise UserError(f"--deap-runs: must be in 0..{vp.koza_runs}, got {args.deap_runs}")
        vp = dataclasses.replace(vp, deap_runs=args.deap_runs)
    from evorobo.options import check_workers

    workers = check_workers(args.workers)
    db = Path(args.db)
    out = args.out or db.parent / ("memory-validation-quick" if args.quick
                                   else "memory-validation")
    prefix = "memval-quick" if args.quick else "memval"
    specs = _overridden(validation_specs(vp, prefix), args)
    timing = {}
    if not args.analyse_only:
        t0 = time.perf_counter()
        run_experiments([(s["label"], s["config"]) for s in specs], db, workers=workers,
                        quiet=args.quiet, title="memory validation")
        timing["evorobo_seconds"] = round(time.perf_counter() - t0, 1)
        if vp.deap_runs:
            t0 = time.perf_counter()
            run_deap(db, vp.deap_runs, workers)
            timing["deap_seconds"] = round(time.perf_counter() - t0, 1)
    result = analyse_validation(db, specs, vp, out)
    result["timing"] = timing
    from evorobo.files import ensure_dir, write_texts

    ensure_dir(out)
    write_texts({out / "validation.json": dumps(result, indent=1),
                 out / "validation.md": result["markdown"]}, inputs=[db])
    print(result["markdown"])
    print(f"tables, figures and validation.json in {out}")
    return 0


def deap_path(db: Path) -> Path:
    return db.with_name(db.stem + "-deap.jsonl")


def run_deap(db: Path, runs: int, workers: int) -> list[dict]:
    """DEAP at Koza's settings (`evorobo.tasks.ant.deap_koza`), 400 steps; one JSON line per run
    next to the database, so an interrupted batch resumes."""
    from evorobo.tasks.ant.deap_koza import run_batch

    path = deap_path(db)
    done = {}
    if path.exists():
        for line in path.read_text().splitlines():
            if line.strip():
                r = json.loads(line)
                done[r["index"]] = r
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("a") as f:
        def keep(r):
            f.write(json.dumps(r) + "\n")
            f.flush()

        return run_batch("santafe", 400, DEAP_SEED, runs, workers=workers, done=done,
                         on_result=keep)


def _curve_stats(label: str, fs, best, population: int, gens: int, vp: ValidationParams) -> dict:
    import numpy as np

    from evorobo.stats import effort, rates

    fs = np.asarray(fs, np.int64)
    n, k = len(fs), int((fs >= 0).sum())
    e = effort.minimum_effort(fs, gens, population, vp.z)
    e_ci = effort.effort_interval(fs, gens, population, vp.z, vp.level)
    kim = effort.kim_effort(fs, gens, population, vp.z)
    p = effort.success_curve(fs, gens)
    lo, hi = rates.beta_posterior(k, n, vp.level, prior="uniform")
    return {"label": label, "runs": n, "successes": k, "rate": k / n, "rate_ci": [lo, hi],
            "effort": e.effort, "effort_generation": e.generation, "runs_needed": e.runs_needed,
            "effort_ci": [None if x == float("inf") else x for x in e_ci],
            "kim_effort": kim.minimum, "kim_generation": kim.generation, "kim_final": kim.final,
            "curve": [None if x != x else float(x) for x in p.tolist()],
            "best_mean": float(np.mean(best)), "first_success": fs.tolist(),
            "best": [float(x) for x in best]}


def analyse_validation(db: Path, specs: list[dict], vp: ValidationParams, out: Path) -> dict:
    import numpy as np

    from evorobo.errors import UserError
    from evorobo.runs.store import Store
    from evorobo.stats import rates

    rows = {}
    with Store(db, readonly=True) as store:
        names = set(store.experiments()["name"])
        for s in specs:
            if s["name"] not in names:
                raise UserError(f"{db}: experiment {s['name']} is not there yet (run without "
                                "--analyse-only)")
            runs = store.runs(s["name"])
            done = runs[runs["status"] == "done"].sort_values("index")
            fsg = done["first_success_generation"]
            fs = np.where(fsg.isna(), -1, fsg.fillna(-1)).astype(np.int64)
            gens = int(s["config"]["evolution"]["generations"])
            rows[s["name"]] = _curve_stats(s["label"], fs, done["best_fitness"].to_numpy(float),
                                           500, gens, vp)
    koza400 = next(s["name"] for s in specs if s["kind"] == "koza" and s["steps"] == 400)
    deap = None
    path = deap_path(db)
    if vp.deap_runs and path.exists():
        recs = {}
        for line in path.read_text().splitlines():
            if line.strip():
                r = json.loads(line)
                recs[r["index"]] = r
        recs = [recs[i] for i in range(vp.deap_runs) if i in recs]
        if recs:
            deap = _curve_stats("DEAP, Koza settings, 400 steps",
                                [r["first_success"] for r in recs], [r["best"] for r in recs],
                                500, 51, vp)
            deap["cpu_seconds_per_run"] = float(np.median([r["cpu_seconds"] for r in recs]))
            ours = rows[koza400]
            m = deap["runs"]
            ours_m = _curve_stats(f"evorobo, first {m} runs", ours["first_success"][:m],
                                  ours["best"][:m], 500, 51, vp)
            deap["same_runs_evorobo"] = ours_m
            t = rates.two_proportions(ours_m["successes"], m, deap["successes"], m, vp.level)
            t_all = rates.two_proportions(ours["successes"], ours["runs"], deap["successes"], m,
                                          vp.level)
            deap["test"] = dataclasses.asdict(t)
            from evorobo.stats.compare import mann_whitney

            deap["best_fitness_mann_whitney_p"] = mann_whitney(ours_m["best"], deap["best"])
            deap["test_all"] = dataclasses.asdict(t_all)
    tests = {}
    st = [s["name"] for s in specs if s["kind"] == "study"]
    kz = [s["name"] for s in specs if s["kind"] == "koza"]
    if len(st) == 2:
        a, b = rows[st[0]], rows[st[1]]
        tests["study_gp_400_vs_600"] = dataclasses.asdict(rates.two_proportions(
            a["successes"], a["runs"], b["successes"], b["runs"], vp.level))
    if len(kz) == 2:
        a, b = rows[kz[0]], rows[kz[1]]
        tests["koza_400_vs_600"] = dataclasses.asdict(rates.two_proportions(
            a["successes"], a["runs"], b["successes"], b["runs"], vp.level))
    gp400 = next((s["name"] for s in specs if s["kind"] == "study" and s["steps"] == 400), None)
    for s in specs:
        if s["kind"] == "fsm" and gp400 is not None:
            a, b = rows[s["name"]], rows[gp400]
            tests[f"{s['label']} vs the study's GP, 400 steps"] = dataclasses.asdict(
                rates.two_proportions(a["successes"], a["runs"], b["successes"], b["runs"],
                                      vp.level))
    result = {"params": dataclasses.asdict(vp), "rows": rows, "deap": deap, "tests": tests}
    result["figures"] = validation_figures(result, out)
    result["markdown"] = validation_markdown(result)
    return result


def validation_markdown(res: dict) -> str:
    vp = res["params"]

    def row(r):
        lo, hi = r["rate_ci"]
        e_lo, e_hi = r["effort_ci"]
        kim = ("∞" if r["kim_effort"] is None
               else f"{r['kim_effort']:,.0f} (i = {r['kim_generation']})")
        return (f"| {r['label']} | {r['runs']} | {r['successes']} | {r['rate']:.3f} "
                f"[{lo:.3f}, {hi:.3f}] | {_e(r['effort'])} [{_e(e_lo)}, {_e(e_hi)}] | "
                f"{'-' if r['effort_generation'] is None else r['effort_generation']} | "
                f"{'-' if r['runs_needed'] is None else r['runs_needed']} | {kim} | "
                f"{r['best_mean']:.1f} |")

    head = ("| experiment | runs | successes | rate [95 % beta posterior, uniform prior] | "
            "Koza E [CI from P] | i* | R | Kim Eq. 1 E (i) | best food, mean |\n"
            "|---|---|---|---|---|---|---|---|---|")
    lines = ["Santa Fe, population 500.", "", head]
    rs = list(res["rows"].values())
    for r in rs:
        lines.append(row(r))
    d = res["deap"]
    if d is not None:
        lines.append(row(d["same_runs_evorobo"]))
        lines.append(row(d))
    lines += ["", "P(M, i), the share of runs with a solution by generation i:", "",
              "| experiment | " + " | ".join(f"i = {i}" for i in vp["checkpoints"]) + " |",
              "|---|" + "---|" * len(vp["checkpoints"])]
    for r in rs + ([d] if d is not None else []):
        c = r["curve"]
        lines.append(f"| {r['label']} | " + " | ".join(
            f"{c[i]:.3f}" if i < len(c) and c[i] is not None else "-"
            for i in vp["checkpoints"]) + " |")
    lines.append("")
    if d is not None:
        t, ta = d["test"], d["test_all"]
        same = d["same_runs_evorobo"]
        lines += [
            f"Equal proportions, evorobo ({same['successes']}/{same['runs']}, its first "
            f"{same['runs']} runs) against DEAP ({d['successes']}/{d['runs']}): difference "
            f"{t['difference']:+.3f} [{t['difference_ci'][0]:+.3f}, {t['difference_ci'][1]:+.3f}]"
            f" (Newcombe), z = {t['z']:.2f}, p = {t['p_value']:.3g} (two-proportion z test), "
            f"Fisher p = {t['fisher_p']:.3g}. All {next(iter(res['rows'].values()))['runs']} "
            f"evorobo runs against DEAP: z = {ta['z']:.2f}, p = {ta['p_value']:.3g}, Fisher p = "
            f"{ta['fisher_p']:.3g}. Best food eaten, evorobo against DEAP (same number of runs): "
            f"means {same['best_mean']:.1f} and {d['best_mean']:.1f}, Mann-Whitney p = "
            f"{d['best_fitness_mann_whitney_p']:.3g}. DEAP: {d['cpu_seconds_per_run']:.1f} "
            "core-s per run (median).", ""]
    for key, t in res["tests"].items():
        lines.append(f"- {key.replace('_', ' ')}: difference {t['difference']:+.3f} "
                     f"[{t['difference_ci'][0]:+.3f}, {t['difference_ci'][1]:+.3f}], "
                     f"z = {t['z']:.2f}, p = {t['p_value']:.3g}, Fisher p = {t['fisher_p']:.3g}.")
    return "\n".join(lines) + "\n"


def validation_figures(res: dict, out: Path) -> list[str]:
    import numpy as np

    from evorobo.stats import effort, plots

    fig, (ax_p, ax_i) = plots.figure(1, 2, figsize=(11, 4))
    rs = list(res["rows"].values()) + ([res["deap"]] if res["deap"] is not None else [])
    for k, r in enumerate(rs):
        p = np.asarray([np.nan if x is None else x for x in r["curve"]])
        ls = "--" if "DEAP" in r["label"] else "-"
        ax_p.plot(np.arange(len(p)), p, ls, color=f"C{k}",
                  label=f"{r['label']} ({r['successes']}/{r['runs']})")
        if r["successes"]:
            i_curve = effort.effort_curve(p, 500, res["params"]["z"])
            ax_i.plot(np.arange(len(p)), i_curve, ls, color=f"C{k}")
            if r["effort_generation"] is not None:
                ax_i.plot([r["effort_generation"]], [r["effort"]], "o", color=f"C{k}")
    ax_i.axhline(189_000, color="grey", ls=":", lw=1)
    ax_i.text(1, 189_000 * 1.05, "189,000 (Langdon & Poli, size limit 100)", fontsize=7,
              color="grey")
    ax_p.set(xlabel="generation i", ylabel="P(M, i)", title="cumulative success, Santa Fe")
    ax_i.set(xlabel="generation i", ylabel="I(M, i, 0.99)", yscale="log",
             title="Koza's effort curve; dots = minimum E")
    ax_p.legend(fontsize=7)
    return [str(plots.save(fig, out / "validation_curves.png"))]

