"""The memory study's report page: per trail, success rate, computational effort and food eaten
of every controller structure with their intervals, the study's figures, and replays."""

from __future__ import annotations

import math
from pathlib import Path

from evorobo.report.blocks import LEVEL, best_replays, interval_text, mean_ci


def content(res: dict, label: str) -> dict:
    """One preset's result (`analysis.analyse`) as report tables and findings; `label` names
    the preset ("quick preset")."""
    tables = []
    for t in res["trails"]:
        rows = []
        for r in t["rows"]:
            lo, hi = r["success_rate_ci"]
            e_lo, e_hi = r["effort_ci"]
            rows.append([r["label"], f"{r['successes']}/{r['runs']}",
                         interval_text(r["success_rate"], lo, hi, 2),
                         _effort(r["effort"]) + f" [{_effort(e_lo)}, {_effort(e_hi)}]",
                         interval_text(*mean_ci(r["best"]), 3),
                         memory_source(t["trail"], r["states"])])
        tables.append({
            "title": f"{t['trail']} trail, {t['steps']} steps, {t['food']} food ({label}, "
                     f"budget {res['budget_per_run']:,} evaluations per run)",
            "headers": ["structure", "successes", f"success rate [{LEVEL:.0%} CI]",
                        "effort E [CI]", "food eaten, mean [CI]", "source"],
            "rows": rows,
            "note": "E: Koza's computational effort (z = 0.99) with its interval from the "
                    "success-probability interval; ∞ where no run succeeded. The source "
                    "excerpt gives the method but not Kim's measured values."})
    return {"tables": tables, "findings": list(res.get("answer", []))}


def captions(res: dict, label: str) -> dict:
    """The figures' captions, by file name."""
    out = {"success_vs_states.png": f"Success rate (top) and mean best fitness (bottom) against "
                                    f"the number of FSM states, {label}; GP as the dashed line "
                                    "with its band; 95 % intervals."}
    for t in res.get("trails", []):
        name = t.get("trail")
        out[f"curves_{name}.png"] = (f"{name} trail, {label}: Koza's cumulative success "
                                     "probability P(M, i) and the effort I(M, i, z) by "
                                     "generation; dots mark each structure's minimum effort E.")
        out[f"beta_{name}.png"] = (f"{name} trail, {label}: each structure's best fitness of "
                                   "every run (food eaten / food on the trail) with the beta "
                                   "density fitted to it.")
    return out


def replays(names: list[str], data: dict) -> list:
    """Replays of the best FSM and GP controllers, per trail."""
    return best_replays(names, data, ("fsm", "gp"), 4, lambda cfg: cfg["task"].get("trail"))


def memory_source(trail: str, states) -> str:
    """What the literature says for this structure, where we can stand behind a number."""
    # Reference values we can stand behind (docs/memory-study.md): none of Kim's own numbers are in
    # the source excerpt; for Koza GP on Santa Fe the literature's minimum effort is given.
    if states is None and trail == "santafe":
        return "E ≈ 189,000 at M = 500, size limit 100 (Langdon & Poli 1998)"
    return "—"


def _effort(x) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "∞"
    return f"{x:,.0f}"


def report_page(db: Path, names: list[str], data: dict, figdir: Path) -> dict:
    """The study's report page (`evorobo.studies.protocol.Study.report_page`)."""
    from evorobo.studies.driver import report_page as frame
    from evorobo_studies.memory.study import RECIPE

    return frame(RECIPE, content, db, names, data, figdir, captions=captions, replays=replays)
