"""The modular study's report page: each experiment's best robots (fitness with its interval,
whether they show the chapter's finding, against random genomes), their bodies and motion."""

from __future__ import annotations

import tempfile
from pathlib import Path

from evorobo.report.sections import (
    LEVEL,
    best_replays,
    copy_figures,
    generic_table,
    interval_text,
    mean_ci,
)


def section(db: Path, names: list[str], data: dict, figdir: Path) -> dict:
    from evorobo.report.html import fmt
    from evorobo.studies import modular_report as rep

    sec = {"tables": [], "errors": [], "findings": [], "figures": [], "replays": []}
    exps = data["experiments"].set_index("name")
    rows = []
    for n in names:
        cfg = exps.loc[n, "config"]
        with tempfile.TemporaryDirectory() as tmp:
            try:
                try:
                    res = rep.analyse_experiment(db, cfg, Path(tmp), media=True,
                                                 progress=False)
                except Exception as exc:  # pictures need a renderer: numbers without them
                    sec["errors"].append(f"{n}: no pictures ({type(exc).__name__}: {exc})")
                    res = rep.analyse_experiment(db, cfg, Path(tmp), media=False,
                                                 progress=False)
            except Exception as exc:
                sec["errors"].append(f"{n}: analysis failed ({type(exc).__name__}: {exc})")
                g = generic_table([n], data, "")["rows"][0]
                rows.append(g[:2] + ["–", g[3], "–", "–", "–", modular_source(n)])
                continue
            # the fitness curves are on the experiment's own page (median and quartiles over
            # runs); here: the bodies, and each run's best robot moving (the GIF, not also its
            # still frame)
            files = [Path(tmp) / f"{n}-bodies.png"]
            captions = {f"{n}-bodies.png": f"{n}: rest pose of each run's best robot (blue: "
                                           "root module, orange: hinged, grey: rigid)"}
            for e in res.get("runs", [])[:3]:
                if e.get("gif"):
                    files.append(Path(tmp) / e["gif"])
                    captions[e["gif"]] = (f"{n}, run {e['run']}: its best robot moving "
                                          f"(fitness {fmt(e['best_fitness'])})")
            sec["figures"] += copy_figures(files, figdir, f"modular-{len(sec['figures'])}",
                                            captions)
        key = "plane_finding" if res.get("arena") == "plane" else "stairs_finding"
        runs = res.get("runs", [])
        m, lo, hi = mean_ci([e["best_fitness"] for e in runs])
        share = res.get("mean_elite_finding_share")
        base = (res.get("random_baseline") or {}).get("finding_share")
        rows.append([n, f"{len(runs)}", f"{res.get('genome')} on {res.get('arena')}",
                     interval_text(m, lo, hi),
                     f"{sum(bool(e['best'][key]) for e in runs)}/{len(runs)}",
                     "–" if share is None else f"{100 * share:.0f} %",
                     "–" if base is None else f"{100 * base:.0f} %", modular_source(n)])
    sec["tables"].append({
        "title": "Best robots and the chapter's findings",
        "headers": ["experiment", "runs", "set-up", f"best fitness mean [{LEVEL:.0%} CI]",
                    "best robots showing the finding", "final elites showing it (mean)",
                    "random genomes showing it", "source"],
        "rows": rows,
        "note": "Fitness: plane, metres travelled by the centre of mass after settling; stairs, "
                "height reached (weighted) plus forward progress. The finding is measured from "
                "each body by evorobo.tasks.modular.analysis; the source gives no numbers."})
    sec["replays"] = best_replays(names, data, ("messy", "gp"), 2,
                                    lambda cfg: cfg["task"].get("arena"))
    return sec


def modular_source(name: str) -> str:
    if "plane" in name:
        return "Messy GA: rotates its body with legs perpendicular to the axis (no numbers)"
    if "stairs" in name:
        return "GP: climbs with a flat or hook-shaped rear support (no numbers)"
    return "–"
