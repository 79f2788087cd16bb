"""The re-scored robots (`rescore`) as statistics, tables and a figure.

`rescore_stats` groups the robots (an experiment, or a hand-built body under one CMA-ES set-up)
and adds, per arena:
- *contrasts* between hand-built groups of one source: the bodies with the chapter's feature
  (role "finding") pooled against the control body, and each body against the control: the
  difference of the robust means with Welch's 95 % interval and the two-sided Mann-Whitney
  p-value (Holm-corrected over the bodies), runs as the units;
- *existence* of each finding over the evolved experiments, by budget (evaluations a run):
  whether any run's best shows it at all (and the first budget where one does), and its rate
  over runs with a Clopper-Pearson interval, read in the nominal cell and as surviving the grid.

Files: `rescore.json` (every cell of every robot), `rescore-tables.md` (group, per-robot and
grid tables), `rescore-stored.json` (the compact copy the report shows, kept in the package as
`evorobo_studies/modular/rescore/data/modular_robust.json`) and `rescore-ARENA.png` (each
robot's nominal
fitness against its grid mean and worst, by group).
"""

from __future__ import annotations

import dataclasses
import math
import re

import numpy as np

READINGS = {"plane": ("finding", "finding_rest", "finding_motion", "rolls_once", "yaws_once"),
            "stairs": ("finding", "finding_rest", "finding_motion", "climbs_first_step")}


def _stats(values) -> dict:
    from evorobo_studies.modular.handbuilt.report import fitness_stats

    return fitness_stats([v for v in values if v is not None])


def _rate(k: int, n: int) -> dict:
    from evorobo_studies.modular.analysis import rate

    return rate(k, n)


def group_stats(rows: list[dict], grid) -> dict:
    """One group's numbers: fitness (stored, nominal, grid mean and worst) over its robots, the
    readings' rates in the nominal cell and surviving the grid, and the grid's cell means."""
    arena = rows[0]["arena"]
    cells = grid.cells()
    fit = np.array([[c["fitness"] for c in r["cells"]] for r in rows])
    by_cell = [{"step": c.step, "friction": c.friction, "pose": c.pose,
                "mean": float(fit[:, j].mean()), "min": float(fit[:, j].min())}
               for j, c in enumerate(cells)]
    n = len(rows)
    out = {"group": rows[0]["group"], "arena": arena, "role": rows[0].get("role"),
           "body_name": rows[0].get("body_name"), "robots": n,
           "evaluations": rows[0].get("evaluations"),
           "stored": _stats(r["stored_fitness"] for r in rows),
           "nominal": _stats(r["nominal_fitness"] for r in rows),
           "mean": _stats(r["mean"] for r in rows), "worst": _stats(r["worst"] for r in rows),
           "unstable_cells": int(sum(r["unstable_cells"] for r in rows)), "by_cell": by_cell,
           "readings": {}}
    stored = [r.get("stored_finding") for r in rows]
    if all(f is not None for f in stored):  # the finding as the experiment's summary had it
        out["stored_finding"] = _rate(sum(map(bool, stored)), n)
        out["stored_reading"] = rows[0].get("stored_reading")
    for k in READINGS[arena]:
        out["readings"][k] = {"nominal": _rate(sum(bool(r["nominal"][k]) for r in rows), n),
                              "survives": _rate(sum(r["survives"][k] for r in rows), n),
                              "any_cell": _rate(sum(r["cells_with"][k] > 0 for r in rows), n)}
    return out


def contrast(a: list[float], b: list[float]) -> dict:
    """a against b: difference of means with Welch's 95 % interval, Mann-Whitney p."""
    from evorobo.stats.compare import mann_whitney
    from evorobo.stats.intervals import welch_difference

    a, b = np.asarray(a, float), np.asarray(b, float)
    d = float(a.mean() - b.mean())
    if len(a) > 1 and len(b) > 1 and (a.std() > 0 or b.std() > 0):
        _, lo, hi = welch_difference(a, b)
    else:
        lo = hi = math.nan
    return {"n": [len(a), len(b)], "difference": d, "ci": [lo, hi], "method": "welch",
            "mann_whitney_p": mann_whitney(a, b)}


def contrasts(groups: list[dict], rows_by_group: dict) -> list[dict]:
    """Per hand-built source and arena: the finding bodies pooled, and each, against the
    control (robust grid means of the runs' best robots)."""
    from evorobo.stats.compare import holm

    out = []
    sources = sorted({g["group"].split(": ")[0] for g in groups if g.get("body_name")})
    for src in sources:
        for arena in ("plane", "stairs"):
            mine = [g for g in groups if g["group"].startswith(src + ": ")
                    and g["arena"] == arena]
            controls = [g for g in mine if g["role"] == "control"]
            finds = [g for g in mine if g["role"] == "finding"]
            if not controls or not finds:
                continue
            ctrl = controls[0]
            base = [r["mean"] for r in rows_by_group[ctrl["group"]]]
            pooled = [r["mean"] for g in finds for r in rows_by_group[g["group"]]]
            each = [contrast([r["mean"] for r in rows_by_group[g["group"]]], base)
                    for g in finds]
            ps = holm([c["mann_whitney_p"] for c in each]) if each else []
            for c, g, p in zip(each, finds, ps):
                c.update(body=g["body_name"], holm_p=float(p))
            worst_each = [contrast([r["worst"] for r in rows_by_group[g["group"]]],
                                   [r["worst"] for r in rows_by_group[ctrl["group"]]])
                          for g in finds]
            out.append({"source": src, "arena": arena, "control": ctrl["body_name"],
                        "finding_bodies": [g["body_name"] for g in finds],
                        "pooled": contrast(pooled, base),
                        "pooled_worst": contrast(
                            [r["worst"] for g in finds for r in rows_by_group[g["group"]]],
                            [r["worst"] for r in rows_by_group[ctrl["group"]]]),
                        "each": each,
                        "each_worst": [dict(c, body=g["body_name"]) for c, g in
                                       zip(worst_each, finds)]})
    return out


def _first(rows: list[dict], what: str) -> int | None:
    """The smallest budget among `rows` at which some robot shows the reading (`what`)."""
    hits = [r["evaluations"] for r in rows if r[what]["k"] > 0]
    return min(hits) if hits else None


def existence(groups: list[dict]) -> list[dict]:
    """Per arena and reading, over the evolved groups by budget: found at all (and the first
    budget where it is), and the rates."""
    out = []
    for arena in ("plane", "stairs"):
        ev = sorted([g for g in groups if g["role"] == "evolved" and g["arena"] == arena],
                    key=lambda g: (g["evaluations"] or 0, g["group"]))
        if not ev:
            continue
        for k in READINGS[arena]:
            rows = [{"group": g["group"], "evaluations": g["evaluations"],
                     "nominal": g["readings"][k]["nominal"],
                     "survives": g["readings"][k]["survives"]} for g in ev]

            found, surviving = _first(rows, "nominal"), _first(rows, "survives")
            out.append({"arena": arena, "reading": k, "by_budget": rows,
                        "found_at_all": found is not None, "first_budget": found,
                        "survives_at_all": surviving is not None,
                        "first_budget_surviving": surviving})
    return out


def rescore_stats(results: list[dict], grid) -> dict:
    """The re-scored robots' summary (see the module docstring)."""
    by_group: dict[str, list[dict]] = {}
    for r in results:
        by_group.setdefault(r["group"], []).append(r)
    groups = [group_stats(rows, grid) for rows in by_group.values()]
    return {"grid": dataclasses.asdict(grid), "cells": [c.label() for c in grid.cells()],
            "poses": grid.pose_list(), "groups": groups,
            "contrasts": contrasts(groups, by_group), "existence": existence(groups),
            "robots": [{k: v for k, v in r.items() if k != "cells"} |
                       {"cell_fitness": [c["fitness"] for c in r["cells"]]} for r in results],
            "cells_of_robots": [r["cells"] for r in results],
            "cpu_seconds": float(sum(r["cpu_seconds"] for r in results)),
            "wall_seconds_of_robots": float(sum(r["wall_seconds"] for r in results))}


def stored(summary: dict) -> dict:
    """What the report keeps: the groups, contrasts and existence, per robot its numbers."""
    import datetime

    import mujoco

    keep = {k: summary[k] for k in ("grid", "cells", "poses", "groups", "contrasts",
                                    "existence", "robots", "cpu_seconds")}
    return {"date": datetime.date.today().isoformat(), "mujoco": mujoco.__version__, **keep}


# -- text ------------------------------------------------------------------------------------------
def _f(x, digits: int = 2) -> str:
    return "–" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{digits}f}"


def _ci(st: dict) -> str:
    if not st or st.get("n", 0) == 0:
        return "–"
    lo, hi = st["ci"]
    if lo is None or math.isnan(lo):
        return _f(st["mean"])
    return f"{_f(st['mean'])} [{_f(lo)}, {_f(hi)}]"


def _r(r: dict) -> str:
    if not r["n"]:
        return "–"
    lo, hi = r["ci"]
    return f"{r['k']}/{r['n']} [{100 * lo:.0f}, {100 * hi:.0f} %]"


def _p(p: float) -> str:
    return f"{p:.3f}" if p >= 0.001 else f"{p:.1e}"


def group_table(summary: dict) -> list[str]:
    """One row per group: fitness before and under the grid, and the finding's survival."""
    lines = ["| task | group | robots | stored fitness | nominal now | grid mean [95 % CI] | "
             "worst cell [95 % CI] | finding, nominal | finding survives | climbs / rolls, "
             "nominal | survives |", "|" + "---|" * 11]
    for g in summary["groups"]:
        move = "climbs_first_step" if g["arena"] == "stairs" else "rolls_once"
        rd = g["readings"]
        lines.append(
            f"| {g['arena']} | {g['group']} | {g['robots']} | {_ci(g['stored'])} | "
            f"{_ci(g['nominal'])} | {_ci(g['mean'])} | {_ci(g['worst'])} | "
            f"{_r(rd['finding']['nominal'])} | {_r(rd['finding']['survives'])} | "
            f"{_r(rd[move]['nominal'])} | {_r(rd[move]['survives'])} |")
    return lines


def grid_table(summary: dict, g: dict) -> list[str]:
    """A group's grid: rows step x friction, one column per pose (mean over its robots)."""
    poses = sorted({c["pose"] for c in g["by_cell"]})
    head = "| step (ms) | friction | " + " | ".join(f"pose {p}" for p in poses) + " |"
    lines = [f"**{g['group']}** ({g['robots']} robots; mean fitness in each cell)", "",
             head, "|" + "---|" * (2 + len(poses))]
    keys = []
    for c in g["by_cell"]:
        if (c["step"], c["friction"]) not in keys:
            keys.append((c["step"], c["friction"]))
    for s, f in keys:
        vals = {c["pose"]: c["mean"] for c in g["by_cell"] if (c["step"], c["friction"]) == (s, f)}
        lines.append(f"| {s * 1e3:g} | {f:g} | " + " | ".join(_f(vals.get(p)) for p in poses)
                     + " |")
    return lines + [""]


def robot_table(summary: dict) -> list[str]:
    """One row per robot: stored, nominal, mean, worst, the finding nominal and its cells."""
    n = len(summary["cells"])
    lines = ["| group | robot | stored | nominal | grid mean | worst | finding nominal | "
             f"cells with it (of {n}) | survives | climbs / rolls (cells) |", "|" + "---|" * 10]
    for r in summary["robots"]:
        move = "climbs_first_step" if r["arena"] == "stairs" else "rolls_once"
        lines.append(f"| {r['group']} | {r['label']} | {_f(r['stored_fitness'])} | "
                     f"{_f(r['nominal_fitness'])} | {_f(r['mean'])} | {_f(r['worst'])} | "
                     f"{r['nominal']['finding']} | {r['cells_with']['finding']} | "
                     f"{r['survives']['finding']} | {r['cells_with'][move]} |")
    return lines


def contrast_table(summary: dict) -> list[str]:
    """The hand-built bodies against their control (`contrasts`) as Markdown lines."""
    lines = ["| source | task | bodies against the control | difference of grid means "
             "[Welch 95 % CI] | Mann-Whitney p (Holm) | difference of worst cells [95 % CI] "
             "| p |", "|" + "---|" * 7]
    for c in summary["contrasts"]:
        rows = [("with the feature, pooled", c["pooled"], c["pooled_worst"], None)]
        rows += [(e["body"], e, w, e["holm_p"]) for e, w in zip(c["each"], c["each_worst"])]
        for name, m, w, holm_p in rows:
            lo, hi = m["ci"]
            wlo, whi = w["ci"]
            p = _p(m["mann_whitney_p"]) + ("" if holm_p is None else f" ({_p(holm_p)})")
            lines.append(f"| {c['source']} | {c['arena']} | {name} ({m['n'][0]}) vs "
                         f"{c['control']} ({m['n'][1]}) | {_f(m['difference'])} "
                         f"[{_f(lo)}, {_f(hi)}] | {p} | {_f(w['difference'])} "
                         f"[{_f(wlo)}, {_f(whi)}] | {_p(w['mann_whitney_p'])} |")
    return lines


def reconcile_table(summary: dict) -> list[str]:
    """The finding's rate as each evolved experiment's summary recorded it, beside today's
    nominal cell (each reading) and the grid."""
    lines = ["| task | group | as stored (reading) | nominal now: rest | motion | either | "
             "surviving the grid: rest | motion | either |", "|" + "---|" * 9]
    for g in summary["groups"]:
        if "stored_finding" not in g:
            continue
        rd = g["readings"]
        lines.append(f"| {g['arena']} | {g['group']} | {_r(g['stored_finding'])} "
                     f"({g['stored_reading']}) | " + " | ".join(
                         _r(rd[k][w]) for w in ("nominal", "survives")
                         for k in ("finding_rest", "finding_motion", "finding")) + " |")
    return lines


def existence_table(summary: dict) -> list[str]:
    """Each finding found at all (first budget) and its rates by budget, as Markdown lines."""
    lines = ["| task | reading | found at all (first budget) | survives the grid at all "
             "(first budget) | rate by budget: nominal / surviving |", "|" + "---|" * 5]
    for e in summary["existence"]:
        by = "; ".join(f"{r['evaluations']}: {_r(r['nominal'])} / {_r(r['survives'])}"
                       for r in e["by_budget"])
        lines.append(f"| {e['arena']} | {e['reading']} | "
                     f"{'yes (' + str(e['first_budget']) + ')' if e['found_at_all'] else 'no'}"
                     f" | {'yes (' + str(e['first_budget_surviving']) + ')' if e['survives_at_all'] else 'no'}"  # noqa: E501
                     f" | {by} |")
    return lines


def markdown(summary: dict, per_robot: bool = True) -> str:
    """The re-score's tables as Markdown: groups, contrasts, existence, the reconciliation and,
    with `per_robot`, every robot and every group's grid."""
    g = summary["grid"]
    head = [f"Grid: steps {', '.join(f'{s * 1e3:g}' for s in g['steps'])} ms x frictions "
            f"{', '.join(f'{f:g}' for f in g['frictions'])} x {g['poses']} start poses "
            f"({g['design']}, {len(summary['cells'])} cells; pose 0 the task's own, the others "
            f"shifted up to {g['offset']:g} m and turned up to {g['yaw']:g} deg, seed "
            f"{g['seed']}). A finding survives when it reads in at least half the cells.", ""]
    out = head + group_table(summary) + [""]
    if summary["contrasts"]:
        out += contrast_table(summary) + [""]
    if summary["existence"]:
        out += existence_table(summary) + [""]
    if any("stored_finding" in g for g in summary["groups"]):
        out += reconcile_table(summary) + [""]
    if per_robot:
        out += robot_table(summary) + [""]
        for grp in summary["groups"]:
            out += grid_table(summary, grp)
    return "\n".join(out) + "\n"


def figure(summary: dict, arena: str, path) -> None:
    """Each robot's nominal fitness, grid mean and worst cell, by group."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from evorobo.stats.plots import save_png

    groups = [g for g in summary["groups"] if g["arena"] == arena]
    fig, ax = plt.subplots(figsize=(max(6.0, 0.9 * len(groups) + 2), 4.4))
    for k, g in enumerate(groups):
        rows = [r for r in summary["robots"] if r["group"] == g["group"]]
        x = k + np.linspace(-0.25, 0.25, max(len(rows), 1))[:len(rows)]
        ax.scatter(x, [r["nominal_fitness"] for r in rows], s=14, color="#7a7a7a",
                   label="nominal cell" if k == 0 else None)
        ax.scatter(x, [r["mean"] for r in rows], s=18, color="#1f4e8c",
                   label="grid mean" if k == 0 else None)
        ax.scatter(x, [r["worst"] for r in rows], s=14, marker="v", color="#c2571a",
                   label="worst cell" if k == 0 else None)
    ax.set_xticks(range(len(groups)))
    ax.set_xticklabels([tick_label(g["group"]) for g in groups], fontsize=6,
                       rotation=30, ha="right")
    ax.set_ylabel("fitness")
    ax.set_title(f"{arena}: stored bests re-scored over {len(summary['cells'])} perturbed "
                 "episodes", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    save_png(fig, path)


def tick_label(group: str, width: int = 28) -> str:
    """A group's name on a figure's axis: the override sections' prefixes dropped (an
    override's key alone says which), wrapped at hyphens so a long name stays readable."""
    text = re.sub(r"\b(evolution|task|genome|experiment)\.", "", group)
    lines = []
    for part in text.split(": "):
        line = ""
        for word in part.split("-"):
            if line and len(line) + 1 + len(word) > width:
                lines.append(line + "-")
                line = word
            else:
                line = f"{line}-{word}" if line else word
        lines.append(line)
    return "\n".join(lines)


def files(summary: dict, out) -> dict[str, str]:
    """The texts the command writes (the figures are written here, into `out`)."""
    from pathlib import Path

    from evorobo.files import ensure_dir
    from evorobo.options import dumps

    ensure_dir(out)
    for arena in sorted({g["arena"] for g in summary["groups"]}):
        figure(summary, arena, Path(out) / f"rescore-{arena}.png")
    return {"rescore.json": dumps(summary, indent=1), "rescore-tables.md": markdown(summary),
            "rescore-stored.json": dumps(stored(summary), indent=1)}
