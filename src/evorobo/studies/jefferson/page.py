"""The Jefferson study's report page: per experiment, each run's first perfect ant and its
states, the seconds a generation took, the fitness curves and a replay of the best ant."""

from __future__ import annotations

import re
from pathlib import Path

from evorobo.report.sections import best_replays, generic_table


def section(db: Path, names: list[str], data: dict, figdir: Path) -> dict:
    """The page's contents for the experiments `names` (see `evorobo.studies.protocol`)."""
    from evorobo.studies.jefferson import analysis

    sec = {"tables": [], "errors": [], "findings": [], "figures": [], "replays": []}
    exps = data["experiments"].set_index("name")
    rows = []
    for name in names:
        cfg = exps.loc[name, "config"]
        if not isinstance(cfg, dict):
            continue
        try:
            res = analysis.analyse(db, cfg)
        except Exception as exc:
            sec["errors"].append(f"{name}: {exc}")
            sec["tables"].append(generic_table([name], data, f"Per run ({name})"))
            continue
        for r in res["runs"]:
            fp = r["first_perfect"]
            sec_gen = r["generation_seconds_median"]
            rows.append([name, str(r["index"]), f"{res['population']:,}", str(res["states"]),
                         "none" if fp is None else str(fp["generation"]),
                         f"{r['best']:.0f} / {res['food']}",
                         "—" if fp is None else f"{fp['reachable_states']} / "
                                                f"{fp['minimal_states']} / "
                                                f"{fp['visited_states']} / {fp['trail_states']}",
                         "—" if sec_gen is None else f"{sec_gen:.3f}"])
            if fp is not None:
                sec["findings"].append(
                    f"{name}, run {r['index']}: a perfect ant in generation {fp['generation']} "
                    f"({fp['steps_used']} steps); it needs no more than {fp['trail_states']} of "
                    f"its {fp['states']} states on the trail.")
        fname = re.sub(r"[^A-Za-z0-9_.-]", "_", f"jefferson-{name}")[:80] + ".png"
        analysis.figure(res, str(figdir / fname))
        sec["figures"].append({"file": fname, "caption": f"{name}: best and mean food eaten "
                                                         "per generation."})
    if rows:
        sec["tables"].insert(0, {
            "title": "Runs to the first perfect ant",
            "headers": ["experiment", "run", "ants", "states", "first perfect generation",
                        "best food", "states: reachable / minimal / visited / shrunk",
                        "s per generation"],
            "rows": rows,
            "note": "minimal: equivalent states merged; visited: states entered on the trail; "
                    "shrunk: merged greedily while still perfect on the trail (an upper bound "
                    "on the states a perfect ant needs). Seconds: median wall time a "
                    "generation, per stored segment."})
    sec["replays"] += best_replays(names, data, ("bits",), 2)
    return sec
