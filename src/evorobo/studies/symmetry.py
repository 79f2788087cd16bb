"""The symmetry study (Yasuda et al.): co-evolved sensor morphology and GP decision trees.

Runs Case A (robot 0.2, target 0.1 m/s) and Case B (the reverse) at each genotype-phenotype noise
ratio, then analyses the final generation's elites (top `top_k` of each run, as the chapter's
"200 individuals" of 20 runs): Table 2 (elite fitness), the Type I share, Table 5 (structural
indices), Table 6 (incidence of functional symmetry), Table 7 (actual cross-point angle), Fig. 9
(its distribution), Fig. 10 (angle against fitness), Table 8 (incidence against G-P noise), each
beside the chapter's values. Elite fitness is re-measured on `reeval_trials` fresh trials without
G-P noise, so it is not the lucky value that got it selected.
"""

from __future__ import annotations

import argparse
import dataclasses
import time
from dataclasses import dataclass
from pathlib import Path

HELP = "sensor morphology and GP trees co-evolved: Cases A/B, G-P noise, symmetry analysis"

# The study protocol (evorobo.studies.protocol): its report page and its place in `reproduce`.
TITLE = 'Symmetry: pursuit robots with evolved sensors'
SUMMARY = ("Yasuda et al.: a two-wheeled robot keeps distance D from a moving target; sensor "
           "placement (morphology) and a decision tree (control) evolve together. Cases A "
           "(robot faster) and B (target faster).")
COMMAND = "evorobo study symmetry --quick"
PREFIXES = ('symmetry-', 'pursuit-')
REPRODUCE = True


def report_section(db: Path, names: list[str], data: dict, figdir: Path) -> dict:
    """Its report page (evorobo.studies.symmetry_section)."""
    import sys

    from evorobo.studies.symmetry_section import section

    return section(sys.modules[__name__], db, names, data, figdir)


def scaling_base() -> dict:
    """A small experiment for `evorobo bench scaling symmetry` (enough work to be measured: a
    point takes seconds on a shared 2-core machine)."""
    return {"config": raw_config(QUICK, "scaling-symmetry", "A", 0, 2),
            "set": {"experiment.runs": 2, "evolution.population": 200,
                    "evolution.generations": 20, "task.trials": 2, "task.t_min": 40.0,
                    "task.t_max": 40.0},
            "vary": "evolution.population=100,200,400"}

# One database for every command (evorobo.options: results/evorobo.db or $EVOROBO_DB); the
# experiment names keep the presets apart (symmetry-*, symmetry-quick-*, with the settings' tag).

# What the chapter reports (docs/symmetry-study.md, "Results beside the chapter"); None where the
# text gives no number.
CHAPTER = {
    "fitness": {"A": 0.218, "B": 0.278},
    "type_i": {"A": 0.525, "B": None},
    "incidence": {"A": 0.100, "B": 0.575},
    "within_10deg": {"A": 0.25, "B": 0.90},
    "corr_theta_fitness": {"A": 0.31, "B": 0.38},  # A: the related report; B: the chapter
}


@dataclass(frozen=True)
class SymmetryParams:
    runs: int = 20
    population: int = 300
    generations: int = 300
    # The chapter's "selection ratio 0.8" read as: 80 % of each generation is culled and the best
    # 20 % breed (truncation 0.2). The other reading (the best 80 % breed) was run first and gave
    # no progress over random robots (docs/symmetry-study.md); `--selection-ratio` restores it.
    cull: float = 0.8
    elitism: int = 3  # not given in the source: keeps good robots through unlucky trials
    crossover: float = 0.3
    mutation: float = 0.1
    trials: int = 2
    dt_a: float = 0.05  # integration steps chosen by the accuracy study (docs/symmetry-study.md)
    dt_b: float = 0.02
    top_k: int = 10
    seed: int = 2008
    reeval_trials: int = 20
    cases: tuple[str, ...] = ("A", "B")
    noise: tuple[int, ...] = (0, 25, 50, 75, 100)
    # Readings the source leaves open (docs/symmetry-study.md, "Readings, variants and verdicts");
    # each is a variant's knob (symmetry_variants).
    sensor_axis: str = "radial"  # "heading": the first model's reading
    target: str = "two-wheeled"  # "heading-walk": the first model's target
    gp_mode: str = "share"  # the G-P ratio as the share of disturbed developments; or "scale"
    gp_sd: float = 1.0 / 3.0  # deg, sd of the G-P disturbance (clipped to +-gp_clip)
    gp_clip: float = 1.0
    # Search readings (docs/symmetry-study.md, "Model or search"): the genome space's keys, at
    # today's values by default
    mutation_unit: str = "offspring"  # the mutation ratio per offspring; or "node" (per node/gene)
    morph_mutation: str = "gaussian"  # a morphology mutation: Gaussian steps; or "uniform"
    mutation_depth: int = 3  # depth of the subtrees grown by tree mutation
    classify: str = "met"  # Type I/II on the states met in traces (classify.py); or "table"
    classify_trials: int = 5  # traced trials per elite for the met-state classification
    variant: str = "baseline"  # the name of the set of readings (symmetry_variants.VARIANTS)

    def dt(self, case: str) -> float:
        return self.dt_a if case == "A" else self.dt_b

    @property
    def selection_ratio(self) -> float:
        return round(1.0 - self.cull, 12)

    def tag(self) -> str:
        return (f"p{self.population}g{self.generations}n{self.trials}"
                f"c{round(100 * self.cull)}e{self.elitism}")


FULL = SymmetryParams()
# About 1.5 min on the loaded 2-core machine with the exact kernel (docs/symmetry-study.md): large
# enough that most elites are classified (Type I in both cases), too small for Type II to be
# more than rare; the noise ratio 50 % gets QUICK_NOISE_RUNS runs per case.
QUICK = SymmetryParams(runs=6, population=100, generations=60, trials=2, top_k=5,
                       reeval_trials=8, noise=(0, 50))
QUICK_NOISE_RUNS = 3


def add_arguments(p: argparse.ArgumentParser) -> None:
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
                        "the GP of the same budget (evorobo.studies.symmetry_illuminate)")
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
    if getattr(args, "illuminate", False):
        import sys

        from evorobo.studies.symmetry_illuminate import run as illuminate

        return illuminate(args, sys.modules[__name__])  # it uses this module's runs and analysis
    from evorobo.options import results_console, study_overrides
    from evorobo.studies import symmetry_variants as sv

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
    """The stored landscape summary (evorobo.studies.symmetry_search), for a quick run to show:
    the optimum of each case, the best Type I and II, the chapter's robots; empty when none."""
    from evorobo.studies import symmetry_search as ss

    land = ss.load()
    if not land:
        return ""
    return (f"\nFor comparison, not this run: the landscape of the pursuit task, stored summary "
            f"of {land.get('date', '?')} (evorobo pursuit landscape):\n\n"
            + ss.landscape_md(land))


def stored_verdicts() -> str:
    """The verdict table of the full study's stored summary, for a quick run to show beside its
    own (evorobo.studies.symmetry_stored); empty when there is none."""
    from evorobo.studies import symmetry_stored

    stored = symmetry_stored.load()
    md = (stored or {}).get("result", {}).get("verdicts_md") or ""
    table = [ln for ln in md.splitlines() if ln.startswith("|")]
    if not table:
        return ""
    return (f"\nFor comparison, not this run: the {symmetry_stored.label(stored)} "
            f"({symmetry_stored.settings(stored)}):\n\n" + "\n".join(table) + "\n")


# -- experiments ----------------------------------------------------------------------------------


def make_specs(params: SymmetryParams, prefix: str, noise_runs: int | None = None) -> list[dict]:
    specs = []
    for case in params.cases:
        for ratio in params.noise:
            runs = params.runs if ratio == 0 or noise_runs is None else noise_runs
            name = (f"{prefix}-{case}-noise{ratio:03d}-{params.tag()}"
                    f"{name_suffix(params, ratio)}")
            specs.append({"name": name, "case": case, "noise": ratio,
                          "config": raw_config(params, name, case, ratio, runs)})
    return specs


def name_suffix(params: SymmetryParams, ratio: int) -> str:
    from evorobo.studies.symmetry_variants import name_suffix as suffix

    return suffix(params, ratio)


def raw_config(params: SymmetryParams, name: str, case: str, ratio: int, runs: int) -> dict:
    task = {"kind": "pursuit", "case": case, "trials": params.trials, "dt": params.dt(case),
            "gp_noise": ratio / 100.0, "sensor_axis": params.sensor_axis,
            "target": params.target}
    if ratio > 0:  # at noise 0 the G-P readings change nothing: the baseline's experiment
        task.update(gp_noise_mode=params.gp_mode, gp_noise_sd=params.gp_sd,
                    gp_noise_clip=params.gp_clip)
    genome = {"kind": "pursuit"}
    if params.mutation_unit != "offspring":  # the search readings only when they are read
        genome["mutation_unit"] = params.mutation_unit
    if params.morph_mutation != "gaussian":
        genome["morph_mutation"] = params.morph_mutation
    if params.mutation_depth != 3:
        genome["mutation_depth"] = params.mutation_depth
    return {
        "experiment": {"name": name, "seed": params.seed, "runs": runs,
                       "description": f"symmetry study: case {case}, G-P noise {ratio} %"},
        "task": task,
        "genome": genome,
        "evolution": {"population": params.population, "generations": params.generations,
                      "selection": "truncation", "selection_ratio": params.selection_ratio,
                      "crossover": params.crossover, "mutation": params.mutation,
                      "elitism": params.elitism, "stop_at_success": False,
                      "top_k": params.top_k},
    }


def run_specs(specs: list[dict], db: Path, workers: int, quiet: bool = False) -> None:
    from evorobo.runs.batch import run_experiments

    items = [(f"case {s['case']}, G-P noise {s['noise']} %", s["config"]) for s in specs]
    run_experiments(items, db, workers=workers, quiet=quiet, title="symmetry study",
                    max_segment=50)


# -- analysis -------------------------------------------------------------------------------------


# Task keys that configs stored under the first model lack, with the model they were run under (the
# only one there was then: `git log -p src/evorobo/tasks/pursuit/task.py`).
OLD_TASK_DEFAULTS = {"sensor_axis": "heading", "target": "heading-walk", "integrator": "rk4"}


def stored_task(config: dict):
    """The TaskConfig an experiment was run with, from its stored config: a key that the config
    lacks is one added after it was made, read as the model it was run under
    (OLD_TASK_DEFAULTS); keys added with their default omitted keep their default."""
    from evorobo.config import section
    from evorobo.tasks.pursuit.task import TaskConfig

    task = dict(config.get("task") or {})
    for key, old in OLD_TASK_DEFAULTS.items():
        task.setdefault(key, old)
    return section(TaskConfig, task, "task", skip=("kind",))


def elite_rows(store, spec, params: SymmetryParams, config: dict | None = None) -> list[dict]:
    """The analysed elites of one experiment. The re-measurement arena and the classification
    use the experiment's own stored config (`config`, else the spec's), never today's defaults,
    so a database made under the first model is analysed under the model it was run with."""
    import numpy as np

    from evorobo.tasks.pursuit import sim
    from evorobo.tasks.pursuit.analysis import analyse as analyse_one
    from evorobo.tasks.pursuit.classify import classify
    from evorobo.tasks.pursuit.genome import parse_tree, table_of

    el = store.elites(spec["name"])
    el = el[el["kind"] == "top"]
    if el.empty:
        return []
    task = stored_task(config if config is not None else spec["config"])
    arena = task.arena()
    tables = np.array([table_of(parse_tree(g["tree"])) for g in el["genome"]], dtype=np.int8)
    morphs = np.array([g["morph"] for g in el["genome"]], dtype=float)
    refit, _, dist = sim.evaluate(tables, morphs, arena, 10**9 + 7, params.reeval_trials)
    rows = []
    for k, (run, rank, fit, text) in enumerate(zip(el["run"], el["rank"], el["fitness"],
                                                   el["text"])):
        res = analyse_one(tables[k], morphs[k], sensor_axis=arena.sensor_axis)
        met = classify(tables[k], morphs[k], arena, trials=params.classify_trials)
        rows.append({"run": int(run), "rank": int(rank), "fitness_selected": float(fit),
                     "fitness": float(refit[k]), "mean_distance": float(dist[k].mean()),
                     "kind_table": res.kind, "symmetric_table": res.symmetric,
                     "theta_cpa_table": res.theta_cpa,
                     "kind_met": met.kind, "symmetric_met": met.symmetric,
                     "theta_cpa_met": met.theta_cpa, "bias": met.bias_deg,
                     "occupancy": met.occupancy, "sensors_used": list(met.sensors_used),
                     "indices": list(res.indices),
                     "table": tables[k].tolist(), "morph": morphs[k].tolist(), "text": text})
    return rows


def pick(rows: list[dict], reading: str) -> list[dict]:
    """The rows with kind, symmetric and theta_cpa of one classification reading."""
    if reading not in ("met", "table"):
        raise ValueError(f"classify must be 'met' or 'table', got {reading!r}")
    return [{**r, "kind": r[f"kind_{reading}"], "symmetric": r[f"symmetric_{reading}"],
             "theta_cpa": r[f"theta_cpa_{reading}"]} for r in rows]


def analyse(db: Path, specs: list[dict], params: SymmetryParams, out: Path,
            compare: tuple | None = None) -> dict:
    """The study's tables and figures from the stored runs of `specs`; with `compare` =
    (prefix, noise_runs[, base]), also the sensitivity table over every variant whose noise-0
    runs are stored at these sizes, and the verdict table. `base` is the parameters each
    variant is read against (default `params`): give it when `params` is itself a variant's,
    or that variant's runs would be read as the baseline's."""
    import numpy as np

    from evorobo.errors import UserError
    from evorobo.runs.store import Store
    from evorobo.stats.intervals import clopper_pearson_binomtest, mean_sd, run_bootstrap_share

    if not Path(db).exists():
        raise UserError(f"{db}: no such database (run the study first)")
    out.mkdir(parents=True, exist_ok=True)
    per = {}
    timing = {}
    cache: dict[str, list] = {}
    arenas: dict = {}
    with Store(db, readonly=True) as store:
        stored = store.experiments().set_index("name")["config"].to_dict()
        names = set(stored)
        for s in specs:
            if s["name"] not in names:
                continue
            runs = store.runs(s["name"])
            done = runs[runs["status"] == "done"]
            timing[s["name"]] = {"runs_done": int(len(done)), "runs": int(len(runs)),
                                 "run_seconds_total": float(runs["seconds"].sum())}
            cache[s["name"]] = elite_rows(store, s, params, stored[s["name"]])
            if s["noise"] == 0:
                arenas[s["case"]] = stored_task(stored[s["name"]]).arena()
            per[(s["case"], s["noise"])] = pick(cache[s["name"]], params.classify)
        gens = {s["name"]: store.generations(s["name"]) for s in specs if s["name"] in names}
        if compare is not None:
            comparison = compare_variants(store, stored, params, compare, cache)
    if not any(per.values()):
        raise UserError(f"{db}: no finished runs of the symmetry study yet")
    result = {"params": dataclasses.asdict(params), "timing": timing, "cases": {},
              "noise": {}, "chapter": CHAPTER}
    for case in params.cases:
        rows = per.get((case, 0)) or []
        if not rows:
            continue
        best = [r for r in rows if r["rank"] == 0]
        sym = [r for r in rows if r["symmetric"]]
        k_i = sum(r["kind"] == "I" for r in rows)
        k_s = len(sym)
        n = len(rows)
        theta = [abs(r["theta_cpa"]) for r in sym]
        within = sum(t <= 10 for t in theta)
        fit_sym = [r["fitness"] for r in sym]
        corr = float(np.corrcoef(theta, fit_sym)[0, 1]) if len(sym) > 2 else float("nan")
        result["cases"][case] = {
            "elites": n, "runs": len(best),
            "fitness_best_per_run": mean_sd([r["fitness"] for r in best]),
            "fitness_elites": mean_sd([r["fitness"] for r in rows]),
            "fitness_elites_as_selected": mean_sd([r["fitness_selected"] for r in rows]),
            "mean_distance_elites": mean_sd([r["mean_distance"] for r in rows]),
            "type_i_bias": mean_sd([abs(r["bias"]) for r in rows
                                    if r["kind"] == "I" and r.get("bias") is not None]),
            "type_i": k_i / n,
            "type_i_ci": run_bootstrap_share([r["kind"] == "I" for r in rows],
                                             [r["run"] for r in rows]),
            "type_ii": k_s / n, "other": 1 - (k_i + k_s) / n,
            "incidence": k_s / n, "incidence_ci_runs": run_bootstrap_share(
                [r["symmetric"] for r in rows], [r["run"] for r in rows]),
            "incidence_cp_independent": clopper_pearson_binomtest(k_s, n),
            "incidence_best": sum(r["symmetric"] for r in best) / max(1, len(best)),
            "incidence_best_cp": clopper_pearson_binomtest(sum(r["symmetric"] for r in best),
                                                           len(best)),
            "indices": [mean_sd([r["indices"][j] for r in rows]) for j in range(3)],
            "theta_cpa": mean_sd(theta),
            "within_10deg": within / k_s if k_s else float("nan"),
            "within_10deg_cp": clopper_pearson_binomtest(within, k_s),
            "corr_theta_fitness": corr,
            "theta": theta, "fitness_sym": fit_sym,
            # elites with an actual cross point that are not functionally symmetric (Figs. 9, 10)
            "theta_other": [abs(r["theta_cpa"]) for r in rows
                            if not r["symmetric"] and r["theta_cpa"] is not None],
            "fitness_other": [r["fitness"] for r in rows
                              if not r["symmetric"] and r["theta_cpa"] is not None],
        }
    for case in params.cases:
        result["noise"][case] = {}
        for ratio in params.noise:
            rows = per.get((case, ratio)) or []
            if not rows:
                continue
            k = sum(r["symmetric"] for r in rows)
            result["noise"][case][ratio] = {
                "elites": len(rows), "runs": len({r["run"] for r in rows}),
                "incidence": k / len(rows),
                "incidence_ci_runs": run_bootstrap_share([r["symmetric"] for r in rows],
                                                         [r["run"] for r in rows]),
                "type_i": sum(r["kind"] == "I" for r in rows) / len(rows),
                "fitness_elites": mean_sd([r["fitness"] for r in rows])}
    result["arenas"] = arenas
    result["figures"] = figures(per, gens, specs, params, out, result)
    result["arenas"] = {k: a.to_json() for k, a in arenas.items()}
    result["examples"] = examples(per, params)
    result["tables_md"] = tables_md(result, params)
    if compare is not None:
        result.update(comparison)
        result.update(model_or_search(db, params, compare, comparison, result["cases"]))
        result["tables_md"] += "\n" + result["sensitivity_md"] + "\n" + result["verdicts_md"]
        for key, title in (("landscape_md", "Landscape (stored: `evorobo pursuit landscape`)"),
                           ("search_md", "Search readings against the landscape"),
                           ("motor_md", "Motor readings: evidence to move a default")):
            if result.get(key):
                result["tables_md"] += f"\n{title}\n\n" + result[key]
    return result


def model_or_search(db: Path, params: SymmetryParams, compare: tuple, comparison: dict,
                    elites: dict) -> dict:
    """The runs of the search variants against the stored landscape, and the verdicts' causes
    (evorobo.studies.symmetry_search); nothing when no landscape is stored."""
    from evorobo.studies import symmetry_search as ss
    from evorobo.studies import symmetry_variants as sv

    land = ss.load()
    if not land or "default" not in land.get("readings", {}):
        return {}
    prefix, noise_runs = compare[:2]
    base = compare[2] if len(compare) > 2 else params
    variants = {}
    for name in sv.SEARCH_VARIANTS:
        specs = make_specs(dataclasses.replace(sv.variant_params(base, name), noise=(0,)),
                           prefix, noise_runs)
        variants[name] = {s["case"]: s["name"] for s in specs}
    search = ss.search_results(db, variants, land, lambda cfg: stored_task(cfg).arena())
    cases = land["readings"]["default"]["cases"]
    rows = ss.add_causes(comparison["verdicts"], cases, search, ss.elite_means(elites))
    title = comparison["verdicts_md"].splitlines()[0]
    slim = {n: {c: {k: v for k, v in s.items() if k != "rows"} for c, s in by.items()}
            for n, by in search.items()}
    motor = ss.motor_evidence(land, CHAPTER)
    return {"verdicts": rows, "verdicts_md": ss.verdicts_md(rows, title), "search": slim,
            "search_runs": {n: {c: s["rows"] for c, s in by.items()} for n, by in search.items()},
            "search_md": ss.search_md(search) if search else "",
            "landscape_md": ss.landscape_md(land), "motor": motor,
            "motor_md": ss.motor_md(motor)}


def compare_variants(store, stored: dict, params: SymmetryParams, compare: tuple,
                     cache: dict) -> dict:
    """Sensitivity and verdict tables over every variant with stored noise-0 runs."""
    from evorobo.studies import symmetry_variants as sv

    prefix, noise_runs = compare[:2]
    base = compare[2] if len(compare) > 2 else params
    measures, claims, seen, seen0 = {}, {}, set(), set()
    for name in sv.VARIANTS:
        vp = sv.variant_params(base, name)
        zero, noise = {}, {}
        have = tuple(s["name"] for s in make_specs(vp, prefix, noise_runs) if s["name"] in stored)
        if (have, vp.classify) in seen:  # the same runs read the same way as a variant above
            continue
        seen.add((have, vp.classify))
        for s in make_specs(vp, prefix, noise_runs):
            if s["name"] not in stored:
                continue
            if s["name"] not in cache:
                cache[s["name"]] = elite_rows(store, s, vp, stored[s["name"]])
            rows = pick(cache[s["name"]], vp.classify)
            if not rows:
                continue
            noise.setdefault(s["case"], {})[s["noise"]] = rows
            if s["noise"] == 0:
                zero[s["case"]] = rows
        if not zero:
            continue
        key0 = (tuple(sorted(n for n in have if "-noise000-" in n)), vp.classify)
        if key0 not in seen0:  # the noise-0 table shows the same runs read the same way once
            seen0.add(key0)
            measures[name] = sv.measure(zero.get("A") or [], zero.get("B") or [])
        claims[name] = sv.claim_values(zero, noise)
    size = (f"{params.population} x {params.generations} generations, top {params.top_k} of "
            f"each run")
    vrows = sv.verdicts(claims, "baseline" if "baseline" in claims else next(iter(claims), ""))
    return {"sensitivity": measures, "claims": claims, "verdicts": vrows,
            "sensitivity_md": sv.sensitivity_md(measures, CHAPTER,
                                                f"Sensitivity: each reading at noise 0 ({size})"),
            "verdicts_md": sv.verdicts_md(vrows, f"Verdicts ({size}; rules in "
                                                 "docs/symmetry-study.md)")}


def examples(per, params) -> dict:
    """A typical Type I elite of Case A and the best Type II elite of Case B (for the docs)."""
    out = {}
    for case, kind in (("A", "I"), ("B", "II"), ("A", "II"), ("B", "I")):
        rows = [r for r in per.get((case, 0)) or [] if r["kind"] == kind]
        if rows:
            r = min(rows, key=lambda r: r["fitness"])
            out[f"{case}-{kind}"] = {k: r[k] for k in ("text", "fitness", "theta_cpa", "morph",
                                                       "table")}
    return out


def result_figures(result: dict, out: Path) -> list[str]:
    """Figs. 9 and 10 and Table 8 as a figure, from an analysis result alone (`analyse`'s dict,
    or the stored full-study summary, evorobo.studies.symmetry_stored)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    files = []
    # Fig. 9: distribution of the actual cross-point angle of the symmetric elites
    fig, ax = plt.subplots(figsize=(5, 3.4))
    bins = np.arange(0, 95, 5.0)
    for case, colour in (("A", "#377eb8"), ("B", "#e41a1c")):
        c = result["cases"].get(case)
        if c and c["theta"]:
            w = np.full(len(c["theta"]), 100.0 / len(c["theta"]))
            ax.hist(np.minimum(c["theta"], 90), bins=bins, weights=w, alpha=0.6, color=colour,
                    label=f"case {case} (n={len(c['theta'])}; chapter <=10 deg: "
                          f"{CHAPTER['within_10deg'][case]:.0%})")
        if c and c.get("theta_other"):
            w = np.full(len(c["theta_other"]), 100.0 / len(c["theta_other"]))
            ax.hist(np.minimum(c["theta_other"], 90), bins=bins, weights=w, histtype="step",
                    linestyle="--", color=colour,
                    label=f"case {case}: not symmetric, with a C_pa (n={len(c['theta_other'])})")
    ax.set_xlabel("|actual cross-point angle| [deg]")
    ax.set_ylabel("share of the elites drawn [%]")
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7)
    ax.set_title("Fig. 9: actual cross-point angle", fontsize=9)
    fig.tight_layout()
    files.append(_save(fig, out / "fig9_theta_cpa.png"))
    # Fig. 10: angle against fitness
    fig, axes = plt.subplots(1, 2, figsize=(8, 3.4), sharey=True)
    for ax, case in zip(axes, ("A", "B")):
        c = result["cases"].get(case)
        if c and c.get("theta_other"):
            ax.plot(c["theta_other"], c["fitness_other"], "o", ms=4, mfc="none", color="grey",
                    label="not symmetric, with a C_pa")
        if c and c["theta"]:
            ax.plot(c["theta"], c["fitness_sym"], "o", ms=3, label="functionally symmetric")
            ax.set_title(f"case {case}: r = {c['corr_theta_fitness']:.2f} "
                         f"(chapter {CHAPTER['corr_theta_fitness'][case]})", fontsize=9)
        else:
            ax.set_title(f"case {case}: no functionally symmetric elite", fontsize=9)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
        else:  # say why the panel is empty rather than leave blank axes
            ax.text(0.5, 0.5, "no elite with an\nactual cross point", ha="center",
                    va="center", transform=ax.transAxes, fontsize=9, color="grey")
        ax.set_xlabel("|theta_cpa| [deg]")
    axes[0].set_ylabel("fitness (re-measured)")
    fig.tight_layout()
    files.append(_save(fig, out / "fig10_theta_vs_fitness.png"))
    # Table 8 as a figure: incidence against noise
    fig, ax = plt.subplots(figsize=(5, 3.4))
    for case, colour in (("A", "#377eb8"), ("B", "#e41a1c")):
        d = result["noise"].get(case) or {}
        if d:
            xs = sorted(d)
            ys = [100 * d[x]["incidence"] for x in xs]
            lo = [100 * (d[x]["incidence"] - d[x]["incidence_ci_runs"][0]) for x in xs]
            hi = [100 * (d[x]["incidence_ci_runs"][1] - d[x]["incidence"]) for x in xs]
            ax.errorbar(xs, ys, yerr=[np.nan_to_num(lo), np.nan_to_num(hi)], marker="o",
                        capsize=3, color=colour, label=f"case {case}")
    ax.set_xlabel("G-P noise ratio [%]")
    ax.set_ylabel("incidence of functional symmetry [%]")
    ax.legend(fontsize=8)
    ax.set_title("Table 8: functional symmetry against G-P noise", fontsize=9)
    fig.tight_layout()
    files.append(_save(fig, out / "table8_noise.png"))
    return files


def figures(per, gens, specs, params, out: Path, result) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    files = result_figures(result, out)
    # fitness curves
    fig, ax = plt.subplots(figsize=(5, 3.4))
    for s in specs:
        g = gens.get(s["name"])
        if g is None or g.empty or s["noise"] != 0:
            continue
        for col, ls in (("best", "-"), ("median", "--")):
            m = g.groupby("generation")[col].median().rolling(10, min_periods=1).mean()
            ax.plot(m.index, m.values, ls, label=f"case {s['case']}: {col} of generation")
    ax.set_xlabel("generation")
    ax.set_ylabel("fitness on that generation's trials\n(median of runs, 10-gen. mean)")
    ax.set_yscale("log")
    ax.legend(fontsize=8)
    fig.tight_layout()
    files.append(_save(fig, out / "fitness_curves.png"))
    # state-action spaces and a chase of typical elites
    from evorobo.tasks.pursuit import pictures, sim
    from evorobo.tasks.pursuit.model import Arena

    for key, ex in examples(per, params).items():
        case, kind = key.split("-")
        stem = out / f"elite_{case}_type{kind}"
        model = (result.get("arenas") or {}).get(case)  # the stored config's model
        model = model if model is not None else Arena(case, dt=params.dt(case))
        pictures.state_action_space(ex["table"], ex["morph"], f"{stem}_space.png",
                                    f"case {case}: {ex['text'][:70]}",
                                    sensor_axis=model.sensor_axis)
        files.append(f"{stem}_space.png")
        arena = model.with_(t_min=40.0, t_max=40.0)
        f, d, rows = sim.trace(ex["table"], ex["morph"], arena, 5)
        files.append(pictures.trajectory(rows, arena, f"{stem}_trajectory.png",
                                         f"case {case}, Type {kind}: F = {f:.3f}"))
        if (case, kind) in (("B", "II"), ("A", "I")):
            files.append(pictures.animation(rows, arena, f"{stem}_chase.gif"))
    return [str(f) for f in files]


def _save(fig, path) -> str:
    import matplotlib.pyplot as plt

    fig.savefig(path, dpi=110)
    plt.close(fig)
    return str(path)


def _pct(x) -> str:
    return "n/a" if x is None or x != x else f"{100 * x:.1f} %"


def _ci(ci) -> str:
    return "" if ci[0] != ci[0] else f" [{100 * ci[0]:.0f}, {100 * ci[1]:.0f}]"


def _selection(params) -> str:
    keep = round(100 * (1 - params.cull))
    return (f"the best {keep} % breed ({round(100 * params.cull)} % culled), elitism "
            f"{params.elitism}")


def tables_md(result, params) -> str:
    c = result["cases"]
    cases = [k for k in ("A", "B") if k in c]
    L = [f"Symmetry study: {params.runs} runs per case, population {params.population}, "
         f"{params.generations} generations, N = {params.trials} trials, dt = {params.dt_a} s (A), "
         f"{params.dt_b} s (B); "
         f"top {params.top_k} elites of each run's final generation; fitness re-measured on "
         f"{params.reeval_trials} fresh trials.",
         f"Readings ({params.variant}): {_selection(params)}, sensor axis {params.sensor_axis}, "
         f"target {params.target}, G-P noise {params.gp_mode} (sd {params.gp_sd:.3g} deg, "
         f"clipped to +-{params.gp_clip:g} deg), Type I/II "
         + ("on the states met in " f"{params.classify_trials} traced trials"
            if params.classify == "met" else "from the whole table") + ".", ""]
    L += ["Table 2: elite fitness (mean +- sd; lower is better)", "",
          "| case | best of each run | all elites | all elites as selected (own N trials) | "
          "chapter |", "|---|---|---|---|---|"]
    for k in cases:
        b, e = c[k]["fitness_best_per_run"], c[k]["fitness_elites"]
        sel = c[k]["fitness_elites_as_selected"]
        L.append(f"| {k} | {b[0]:.3f} +- {b[1]:.3f} (n={b[2]}) | {e[0]:.3f} +- {e[1]:.3f} "
                 f"(n={e[2]}) | {sel[0]:.3f} +- {sel[1]:.3f} | {CHAPTER['fitness'][k]} |")
    L += ["", "Types of the elites (95 % interval resampling runs)", "",
          "| case | Type I | Type II | other | chapter Type I | Type I bias abs(axis) [deg] "
          "(chapter: about 30) |", "|---|---|---|---|---|---|"]
    for k in cases:
        ch = CHAPTER["type_i"][k]
        bias = c[k]["type_i_bias"]
        btxt = "n/a" if bias[2] == 0 else f"{bias[0]:.0f} +- {bias[1]:.0f} (n={bias[2]})"
        L.append(f"| {k} | {_pct(c[k]['type_i'])}{_ci(c[k]['type_i_ci'])} | "
                 f"{_pct(c[k]['type_ii'])} | {_pct(c[k]['other'])} | "
                 f"{_pct(ch) if ch else 'not given'} | {btxt} |")
    L += ["", "Table 5: structural indices (mean +- sd, degrees; chapter: large sd, no clear "
          "structural symmetry)", "", "| case | abs(aL-aR) | abs(bL-bR) | abs(gL-gR) |",
          "|---|---|---|---|"]
    for k in cases:
        ind = c[k]["indices"]
        L.append(f"| {k} | " + " | ".join(f"{m:.1f} +- {s:.1f}" for m, s, _ in ind) + " |")
    L += ["", "Table 6: incidence of functional symmetry", "",
          "| case | all elites [run-resampled 95 %] | best of each run [Clopper-Pearson] | "
          "chapter |", "|---|---|---|---|"]
    for k in cases:
        L.append(f"| {k} | {_pct(c[k]['incidence'])}{_ci(c[k]['incidence_ci_runs'])} | "
                 f"{_pct(c[k]['incidence_best'])}{_ci(c[k]['incidence_best_cp'])} | "
                 f"{_pct(CHAPTER['incidence'][k])} |")
    L += ["", "Table 7 and Fig. 9: actual cross-point angle of the symmetric elites", "",
          "| case | mean abs(theta_cpa) +- sd | within 10 deg [CP 95 %] | chapter within 10 deg | "
          "corr(angle, fitness) | chapter corr |", "|---|---|---|---|---|---|"]
    for k in cases:
        t = c[k]["theta_cpa"]
        L.append(f"| {k} | {t[0]:.1f} +- {t[1]:.1f} (n={t[2]}) | "
                 f"{_pct(c[k]['within_10deg'])}{_ci(c[k]['within_10deg_cp'])} | "
                 f"{_pct(CHAPTER['within_10deg'][k])} | {c[k]['corr_theta_fitness']:.2f} | "
                 f"{CHAPTER['corr_theta_fitness'][k]} |")
    L += ["", "Table 8: incidence of functional symmetry against G-P noise "
          "(chapter: A falls with noise, B peaks at a small ratio)", "",
          "| case | " + " | ".join(f"{r} %" for r in params.noise) + " |",
          "|---|" + "---|" * len(params.noise)]
    for k in params.cases:
        d = result["noise"].get(k) or {}
        cells = []
        for r in params.noise:
            if r in d:
                cells.append(f"{_pct(d[r]['incidence'])}{_ci(d[r]['incidence_ci_runs'])} "
                             f"({d[r]['runs']} runs)")
            else:
                cells.append("not run")
        L.append(f"| {k} | " + " | ".join(cells) + " |")
    return "\n".join(L) + "\n"
