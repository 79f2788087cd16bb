"""The symmetry study's analysis: the stored runs -> a JSON-ready result.

It analyses the final generation's elites (top `top_k` of each run, as the chapter's "200
individuals" of 20 runs): Table 2 (elite fitness), the Type I share, Table 5 (structural
indices), Table 6 (incidence of functional symmetry), Table 7 (actual cross-point angle), Fig. 9
(its distribution), Fig. 10 (angle against fitness), Table 8 (incidence against G-P noise), each
beside the chapter's values. Elite fitness is re-measured on `reeval_trials` fresh trials without
G-P noise, so it is not the lucky value that got it selected.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

from evorobo_studies.symmetry.analysis.figures import examples, figures
from evorobo_studies.symmetry.analysis.stored_config import OLD_TASK_DEFAULTS, stored_task  # noqa: F401
from evorobo_studies.symmetry.analysis.tables import tables_md
from evorobo_studies.symmetry.plan import make_specs
from evorobo_studies.symmetry.presets import CHAPTER, SymmetryParams


def elite_rows(store, spec, params: SymmetryParams, config: dict | None = None) -> list[dict]:
    """The analysed elites of one experiment. The re-measurement arena and the classification
    use the experiment's own stored config (`config`, else the spec's), never today's defaults,
    so a database made under the first model is analysed under the model it was run with."""
    import numpy as np

    from evorobo.tasks.pursuit import sim
    from evorobo.tasks.pursuit.genome import parse_tree, table_of
    from evorobo_studies.symmetry.analysis.classify import classify, structure
    from evorobo_studies.symmetry.analysis.robot import analyse as analyse_one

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
                     "forward": met.forward, "seen_bearing": met.seen_bearing_deg,
                     "structure": structure(met),
                     "occupancy": met.occupancy, "sensors_used": list(met.sensors_used),
                     "indices": list(res.indices),
                     "table": tables[k].tolist(), "morph": morphs[k].tolist(), "text": text})
    return rows


def by_reading(rows: list[dict], reading: str) -> list[dict]:
    """The rows with kind, symmetric and theta_cpa of one classification reading."""
    if reading not in ("met", "table"):
        raise ValueError(f"classify must be 'met' or 'table', got {reading!r}")
    out = [{**r, "kind": r[f"kind_{reading}"], "symmetric": r[f"symmetric_{reading}"],
            "theta_cpa": r[f"theta_cpa_{reading}"]} for r in rows]
    if reading == "table":  # Type I's behaviour is read on the states met only
        for r in out:
            r.pop("forward", None)
    return out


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
    per = {}
    timing = {}
    cache: dict[str, list] = {}
    arenas: dict = {}
    with Store(db, readonly=True) as store:
        out.mkdir(parents=True, exist_ok=True)  # only once the database reads: no empty folder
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
            per[(s["case"], s["noise"])] = by_reading(cache[s["name"]], params.classify)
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
                           ("motor_md", "Motor readings: evidence to move a default"),
                           ("census_md", "Structure census at the chapter's fitness (stored: "
                                         "`evorobo pursuit census`)")):
            if result.get(key):
                result["tables_md"] += f"\n{title}\n\n" + result[key]
    return result


def model_or_search(db: Path, params: SymmetryParams, compare: tuple, comparison: dict,
                    elites: dict) -> dict:
    """The runs of the search variants against the stored landscape, and the verdicts' causes
    (evorobo_studies.symmetry.verdicts.causes, by the stored landscape and its census, and the
    seeded runs); nothing when no landscape is stored."""
    from evorobo_studies.symmetry.search import analysis as ss
    from evorobo_studies.symmetry.variants import analysis as sv
    from evorobo_studies.symmetry.verdicts import causes

    land = ss.load()
    if not land or "default" not in land.get("readings", {}):
        return {}
    prefix, noise_runs = compare[:2]
    base = compare[2] if len(compare) > 2 else params
    variants = {}
    for name in sv.SEARCH_VARIANTS:
        specs = make_specs(dataclasses.replace(sv.variant_params(base, name), noise=(0,)),
                           prefix, noise_runs, configs=False)
        variants[name] = {s["case"]: s["name"] for s in specs}
    search = ss.search_results(db, variants, land, lambda cfg: stored_task(cfg).arena())
    ctx = causes.context(land, comparison.get("seeded"), CHAPTER)
    rows = causes.add_causes(comparison["verdicts"], ctx)
    title = comparison["verdicts_md"].splitlines()[0]
    slim = {n: {c: {k: v for k, v in s.items() if k != "rows"} for c, s in by.items()}
            for n, by in search.items()}
    motor = ss.motor_evidence(land, CHAPTER)
    census = (land["readings"]["default"].get("census") or {})
    return {"verdicts": rows, "verdicts_md": causes.verdicts_md(rows, title), "search": slim,
            "search_runs": {n: {c: s["rows"] for c, s in by.items()} for n, by in search.items()},
            "search_md": ss.search_md(search) if search else "",
            "landscape_md": ss.landscape_md(land), "motor": motor,
            "motor_md": ss.motor_md(motor), "census_md": ss.census_md(census)}


def compare_variants(store, stored: dict, params: SymmetryParams, compare: tuple,
                     cache: dict) -> dict:
    """Sensitivity and verdict tables over every variant with stored noise-0 runs."""
    from evorobo_studies.symmetry.variants import analysis as sv

    prefix, noise_runs = compare[:2]
    base = compare[2] if len(compare) > 2 else params
    measures, claims, seen, seen0, seeded = {}, {}, set(), set(), {}
    for name in sv.VARIANTS:
        vp = sv.variant_params(base, name)
        zero, noise = {}, {}
        specs = make_specs(vp, prefix, noise_runs, configs=False)
        have = tuple(s["name"] for s in specs if s["name"] in stored)
        if (have, vp.classify) in seen:  # the same runs read the same way as a variant above
            continue
        seen.add((have, vp.classify))
        for s in specs:
            if s["name"] not in stored:
                continue
            if s["name"] not in cache:
                cache[s["name"]] = elite_rows(store, s, vp, stored[s["name"]])
            rows = by_reading(cache[s["name"]], vp.classify)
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
        if name in sv.SEEDED_VARIANTS:  # a test of the model, not a reading: no verdict vote
            seeded[name] = {c: seeded_summary(rows, vp.seed_kind) for c, rows in zero.items()}
            continue
        claims[name] = sv.claim_values(zero, noise)
    size = (f"{params.population} x {params.generations} generations, top {params.top_k} of "
            f"each run")
    vrows = sv.verdicts(claims, "baseline" if "baseline" in claims else next(iter(claims), ""))
    return {"sensitivity": measures, "claims": claims, "verdicts": vrows, "seeded": seeded,
            "sensitivity_md": sv.sensitivity_md(measures, CHAPTER,
                                                f"Sensitivity: each reading at noise 0 ({size})"),
            "verdicts_md": sv.verdicts_md(vrows, f"Verdicts ({size}; rules in "
                                                 "docs/symmetry-study.md)")}


def seeded_summary(rows: list[dict], kind: str) -> dict:
    """What the seeded test reports of one case's final elites (`causes.seeded_outcome`): the
    runs that keep the seeded structure (at least half their final elites of it), its share
    among the final elites (the mean of the runs' shares, runs resampled), the mean re-measured
    fitness of its final elites and of all of them (means of the runs' means, runs resampled)."""
    from evorobo_studies.symmetry.verdicts import analysis as vd

    def of(r):
        return r.get("structure") == kind

    runs = vd.by_run(rows)
    kept = sum(sum(map(of, rs)) >= len(rs) / 2 for rs in runs.values())
    share = vd.run_share(of)
    fit_k = vd.run_mean("fitness", of)
    fit = vd.run_mean("fitness")
    fk = fit_k(rows)
    return {"kind": kind, "runs": len(runs), "kept_runs": int(kept),
            "share": share(rows), "share_ci": list(vd.boot(share, rows)),
            "fitness": None if fk != fk else fk,
            "fitness_ci": list(vd.boot(fit_k, rows)) if fk == fk else None,
            "fitness_elites": fit(rows), "fitness_elites_ci": list(vd.boot(fit, rows))}
