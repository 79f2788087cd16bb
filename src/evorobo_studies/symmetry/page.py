"""The symmetry study's report page: the chapter's elite measures (fitness, Type I share,
functional symmetry, cross-point angles) beside the chapter's values, incidence against G-P
noise, the study's figures, and replays. Experiments are grouped by preset and settings (their
names, `symmetry[-quick]-CASE-noiseRRR-TAG`), and analysed with the parameters rebuilt from
their stored configs, so runs made with overrides are analysed as what they are."""

from __future__ import annotations

import dataclasses
import math
import re
import tempfile
from pathlib import Path

from evorobo.report.blocks import best_replays, copy_figures, generic_table
from evorobo_studies.symmetry.presets import CHAPTER, FULL, QUICK

CAPTIONS = {
    "fig9_theta_cpa.png": "Fig. 9: the actual cross-point angle of the functionally symmetric "
                          "elites.",
    "fig10_theta_vs_fitness.png": "Fig. 10: cross-point angle against re-measured fitness "
                                  "(lower is better) of the symmetric elites.",
    "table8_noise.png": "Table 8 as a figure: incidence of functional symmetry against the G-P "
                        "noise ratio, with 95 % intervals over runs.",
    "fitness_curves.png": "Fitness on each generation's own trials (lower is better): median "
                          "over runs of the best and of the median, smoothed over 10 "
                          "generations.",
}


def captions(files, label: str) -> dict:
    """The report's caption of each figure file of an analysis labelled `label`."""
    out = {k: f"{label}: {v}" for k, v in CAPTIONS.items()}
    what = {"space": "its state-action space (the action it takes for each position of the "
                     "target around it)",
            "trajectory": "a trajectory of robot and target", "chase": "a chase, animated"}
    for f in files:
        m = re.fullmatch(r"elite_([AB])_(\w+?)_(space|trajectory|chase)", Path(f).stem)
        if m:
            kind = m.group(2).replace("typeI", "Type I").replace("TypeI", "Type I")
            out[Path(f).name] = (f"{label}: a typical {kind} elite of case {m.group(1)}, "
                                 f"{what[m.group(3)]}.")
    return out


def groups(names: list[str], data: dict) -> list[tuple[str, object, list[dict]]]:
    """(label, SymmetryParams, specs) per preset found, rebuilt from the stored configs (so runs
    made with --runs/--population/... overrides are analysed as what they are)."""
    exps = data["experiments"].set_index("name")
    pat = re.compile(r"^(symmetry(?:-quick)?)-([AB])-noise(\d{3})-(\w+)$")
    groups: dict[tuple[str, str], list] = {}
    for n in names:
        m = pat.match(n)
        if m:
            groups.setdefault((m.group(1), m.group(4)), []).append((n, m.group(2),
                                                                    int(m.group(3))))
    out = []
    for (prefix, tag), members in sorted(groups.items()):
        base = QUICK if prefix.endswith("quick") else FULL
        zero = [x for x in members if x[2] == 0] or members
        cfg = exps.loc[zero[0][0], "config"]
        evo, task = cfg["evolution"], cfg["task"]
        kw = {"runs": int(cfg["experiment"]["runs"]), "population": int(evo["population"]),
              "generations": int(evo["generations"]), "trials": int(task["trials"]),
              "dt": float(task["dt"]), "top_k": int(evo["top_k"]),
              "seed": int(cfg["experiment"]["seed"]),
              "cases": tuple(sorted({c for _, c, _ in members})),
              "noise": tuple(sorted({r for _, _, r in members}))}
        for n, case, _ in members:  # per-case integration steps, where the study has them
            kw[f"dt_{case.lower()}"] = float(exps.loc[n, "config"]["task"]["dt"])
        if callable(getattr(base, "tag", None)) and base.tag() == tag:
            kw = {k: kw[k] for k in ("runs", "cases", "noise")}  # the preset itself
        known = {f.name for f in dataclasses.fields(base)}
        params = dataclasses.replace(base, **{k: v for k, v in kw.items() if k in known})
        specs = [{"name": n, "case": c, "noise": r, "config": exps.loc[n, "config"]}
                 for n, c, r in members]
        out.append((f"{prefix}, {tag}", params, specs))
    return out


def _pct(x, ci=None) -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "–"
    t = f"{100 * x:.1f} %"
    if ci is not None and ci[0] == ci[0]:
        t += f" [{100 * ci[0]:.0f}, {100 * ci[1]:.0f}]"
    return t


def _msd(v) -> str:
    m, sd, n = v
    return "–" if n == 0 or m != m else f"{m:.3f} ± {sd:.3f} (n={n})"


def report_page(db: Path, names: list[str], data: dict, figdir: Path) -> dict:
    """The study's report page for the experiments `names` of `db` (the study protocol's
    `report_page`, on `evorobo.studies.driver.study_page`): each preset found analysed, the
    stored full study beside it, the experiments of no preset, replays."""
    from evorobo.studies.driver import Found, study_page
    from evorobo_studies.symmetry.analysis import analyse

    found = groups(names, data)
    rest = sorted(set(names) - {s["name"] for _, _, specs in found for s in specs})

    def more(names: list[str], data: dict, figdir: Path) -> dict:
        part = stored_block(figdir)
        if rest:
            part.setdefault("tables", []).append(generic_table(
                rest, data, "Other pursuit experiments", symmetry_source))
        return part

    def analysis(params, specs):
        return lambda folder, errors: analyse(db, specs, params, folder)

    return study_page([Found(label, [s["name"] for s in specs], analysis(params, specs),
                             "symmetry-" + label.replace(", ", "-"))
                       for label, params, specs in found],
                      content, names, data, figdir, figures=figures, replays=replays, more=more)


def content(res: dict, label: str) -> dict:
    """One analysis result (`symmetry.analyse`'s dict) as report tables, and a sentence for
    each figure left out (`figures_with_data`)."""
    _, instead = figures_with_data(res)
    return {"tables": result_tables(res, label, CHAPTER),
            "figures": [{"file": None, "caption": f"{label}: {why}"} for why in instead]}


def figures(res: dict, label: str, folder: Path) -> tuple[list, dict]:
    """The figures of one analysis result that have something to show, with their captions."""
    files, _ = figures_with_data(res)
    return files, captions(files, label)


def replays(names: list[str], data: dict) -> list:
    """Replays of the best pursuit controller of each case."""
    return best_replays(names, data, ("pursuit",), 2, lambda cfg: cfg["task"].get("case"))


def result_tables(res: dict, label: str, ch: dict) -> list[dict]:
    """The elite measures beside the chapter's, and incidence against noise, of one analysis
    result (`symmetry.analyse`'s dict, or the stored full-study summary)."""
    out = []
    c = res["cases"]
    cases = [k for k in ("A", "B") if k in c]
    measures = [
        ("elite fitness, best of each run (mean ± sd; lower is better)",
         lambda v: _msd(v["fitness_best_per_run"]), lambda k: f"{ch['fitness'][k]}"),
        ("elite fitness, all final elites", lambda v: _msd(v["fitness_elites"]),
         lambda k: f"{ch['fitness'][k]}"),
        ("Type I share [95 % CI, runs resampled]",
         lambda v: _pct(v["type_i"], v["type_i_ci"]),
         lambda k: _pct(ch["type_i"][k]) if ch["type_i"][k] is not None else "not given"),
        ("incidence of functional symmetry [95 % CI]",
         lambda v: _pct(v["incidence"], v["incidence_ci_runs"]),
         lambda k: _pct(ch["incidence"][k])),
        ("symmetric elites with θ_cpa within 10° [CP 95 %]",
         lambda v: _pct(v["within_10deg"], v["within_10deg_cp"]),
         lambda k: _pct(ch["within_10deg"][k])),
        ("correlation of θ_cpa and fitness",
         lambda v: "–" if v["corr_theta_fitness"] != v["corr_theta_fitness"]
         else f"{v['corr_theta_fitness']:.2f}",
         lambda k: f"{ch['corr_theta_fitness'][k]}"),
    ]
    rows = [[m] + [x for k in cases for x in (ours(c[k]), source(k))]
            for m, ours, source in measures]
    p = res["params"]
    headers = ["measure"] + [x for k in cases for x in (f"case {k}: ours",
                                                        f"case {k}: source")]
    out.append({
        "title": f"Elites of the final generation ({label}: {p['runs']} runs, population "
                 f"{p['population']}, {p['generations']} generations, N = {p['trials']})",
        "headers": headers, "rows": rows,
        "note": f"Fitness re-measured on {p['reeval_trials']} fresh trials. Source: the "
                "chapter (docs/symmetry-study.md); case A's correlation is from a related "
                "report of the same experiment."})
    noise = res.get("noise", {})
    ratios = sorted({int(r) for d in noise.values() for r in d})
    if len(ratios) > 1:
        nrows = []
        for k in cases:
            d = {int(r): v for r, v in (noise.get(k) or {}).items()}
            nrows.append([k] + [_pct(d[r]["incidence"], d[r]["incidence_ci_runs"])
                                if r in d else "not run" for r in ratios])
        out.append({
            "title": f"Incidence of functional symmetry against G-P noise ({label})",
            "headers": ["case"] + [f"{r} %" for r in ratios], "rows": nrows,
            "note": "Source: in case A incidence falls as noise grows; in case B it peaks "
                    "at a small noise ratio (no numbers given)."})
    return out


def stored_block(figdir: Path) -> dict:
    """The full study's stored summary (evorobo_studies.symmetry.analysis.stored), beside the runs
    of this database, as a part of the page: its tables, sensitivity and verdicts, and Figs. 9, 10
    and Table 8 drawn again from it (empty without a stored summary). Clearly labelled: these
    are not this database's runs."""
    from evorobo_studies.symmetry.analysis import stored as symmetry_stored
    from evorobo_studies.symmetry.analysis.figures import result_figures

    stored = symmetry_stored.load()
    if stored is None:
        return {}
    res, label = stored["result"], symmetry_stored.label(stored)
    sec: dict = {"tables": [], "findings": [], "figures": []}
    sec["findings"].append(
        f"Beside this database's runs: the {label} ({symmetry_stored.settings(stored)}). "
        "Its numbers come from the summary kept in evorobo "
        "(evorobo_studies/symmetry/data/symmetry_full.json), not from this database; "
        "docs/symmetry-study.md explains them.")
    sec["tables"] += result_tables(res, label, CHAPTER)
    for key in ("sensitivity_md", "verdicts_md", "seeded_md", "reading_test_md"):
        md = res.get(key) or ""
        if key == "seeded_md" and md:
            md = "The seeded test: generation 0 holds the chapter's robot\n\n" + md
        if key == "reading_test_md" and md:
            md = ("The GP under the readings that reorder B: evidence to move a default\n\n"
                  + md)
        table = md_table(md)
        if table is not None:
            table["title"] += f" ({label})"
            sec["tables"].append(table)
    landscape_block(sec, figdir, res)
    with tempfile.TemporaryDirectory() as tmp:
        files, instead = figures_with_data(
            {**res, "figures": result_figures(res, Path(tmp))})
        sec["figures"] += copy_figures(files, figdir, "symmetry-full-stored",
                                       captions(files, label))
        sec["figures"] += [{"file": None, "caption": f"{label}: {why}"} for why in instead]
    return sec


def landscape_block(sec: dict, figdir: Path, res: dict) -> None:
    """The stored landscape (evorobo_studies.symmetry.search.analysis): its table under each motor
    reading, the search readings against it, the motor evidence, and the figure of every
    table's optimum beside the GP elites."""
    from evorobo_studies.symmetry.search import analysis as ss

    land = ss.load()
    if not land or "default" not in land.get("readings", {}):
        return
    from evorobo_studies.symmetry.analysis import stored as symmetry_stored

    what = f"landscape, stored summary of {land.get('date', '?')}"
    full = symmetry_stored.label(symmetry_stored.load() or {})
    from evorobo_studies.symmetry.census import summary as cs

    census = land["readings"]["default"].get("census") or {}
    for title, md in ((f"Landscape of the pursuit task under each motor reading ({what})",
                       ss.landscape_md(land)),
                      (f"Structure census at the chapter's fitness ({what})",
                       cs.census_md(census) if census else ""),
                      (f"Basin widths of the class optima ({what})",
                       cs.basins_md(census) if census else ""),
                      (f"Search readings against the landscape ({full})",
                       res.get("search_md") or ""),
                      (f"Motor readings: evidence to move a default ({what})",
                       ss.motor_md(ss.motor_evidence(land, CHAPTER)))):
        table = md_table(f"{title}\n\n{md}") if md else None
        if table is not None:
            sec["tables"].append(table)
    from evorobo_studies.symmetry.landscape import summary as ls

    elites = {c: {"elites": v["fitness_elites"], "best": v["fitness_best_per_run"]}
              for c, v in (res.get("cases") or {}).items()}
    with tempfile.TemporaryDirectory() as tmp:
        f = ls.figure(land["readings"]["default"]["cases"], Path(tmp) / "landscape.png",
                      elites, CHAPTER["fitness"])
        sec["figures"] += copy_figures([f], figdir, "symmetry-landscape-stored", {
            "landscape.png": f"{what}: every decision table's optimum (its morphology "
                             "optimised by CMA-ES), by rank and coloured by class, with 95 % "
                             "intervals; the full study's GP elites (band: mean +- sd) and the "
                             "chapter's own trees (free and constrained) beside it."})


def md_table(md: str) -> dict | None:
    """A markdown table (a title line, the table, then notes) as a report table."""
    lines = md.strip().splitlines()
    rows = [ln for ln in lines if ln.startswith("|")]
    if len(rows) < 3 or not lines:
        return None

    def cells(line: str) -> list[str]:
        return [c.strip().replace("**", "") for c in line.strip().strip("|").split(" | ")]

    notes = [ln for ln in lines[1:] if ln.strip() and not ln.startswith("|")]
    return {"title": lines[0].strip(), "headers": cells(rows[0]),
            "rows": [cells(r) for r in rows[2:]], "note": " ".join(notes)[:2000]}


def figures_with_data(res: dict) -> tuple[list, list[str]]:
    """The study's figures that have something to show, and a sentence for each left out: the
    angle figures need functionally symmetric elites, and incidence against noise that is 0 %
    everywhere is a flat line on a meaningless axis (the table above already says 0 %)."""
    cases = res.get("cases", {})
    # Figs. 9 and 10 also draw the elites with an actual cross point that are not symmetric
    symmetric = any(c.get("theta") or c.get("theta_other") for c in cases.values())
    incid = [v.get("incidence") for d in (res.get("noise") or {}).values()
             for v in (d or {}).values()]
    all_zero = bool(incid) and all(v == 0 for v in incid)
    keep, instead = [], []
    for f in res.get("figures", []):
        stem = Path(f).stem
        if stem in ("fig9_theta_cpa", "fig10_theta_vs_fitness") and not symmetric:
            continue
        if stem == "table8_noise" and all_zero:
            continue
        keep.append(f)
    names = {Path(f).stem for f in res.get("figures", [])}
    if not symmetric and names & {"fig9_theta_cpa", "fig10_theta_vs_fitness"}:
        instead.append("no final elite is functionally symmetric in any case, so Fig. 9 "
                       "(cross-point angles) and Fig. 10 (angle against fitness) have nothing "
                       "to show.")
    if all_zero and "table8_noise" in names:
        instead.append("the incidence of functional symmetry is 0 % at every noise ratio in "
                       "every case (table above), so its chart against noise is left out.")
    return keep, instead


def symmetry_source(name: str) -> str:
    """What the chapter reports for the experiment `name` (its case's elite fitness)."""
    low = name.lower()
    for case, value in (("a", 0.218), ("b", 0.278)):
        if f"-{case}-" in low or low.endswith(f"-{case}"):
            return f"elite fitness {value} (case {case.upper()})"
    return "–"
