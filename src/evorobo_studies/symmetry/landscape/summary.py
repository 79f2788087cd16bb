"""The pursuit landscape's results labelled and shown: an optimum's class on the states it meets
(`classify_label`), its 95 % interval (`interval`), the model's readings (`model_json`), the
figure (`figure`: each table's optimum by rank, beside the GP elites and the chapter's robots)
and the summary table (`summary_md`)."""

from __future__ import annotations

import math

import numpy as np

from evorobo.tasks.pursuit.model import Arena
from evorobo_studies.symmetry.landscape.tables import CLASS_NAMES, STATES


# -- an optimum: its class, its interval, the model ----------------------------------------------
def classify_label(table, morph, arena: Arena, trials: int) -> dict:
    """The class of one optimum on the states it meets (classify.classify)."""
    from evorobo_studies.symmetry.analysis.classify import classify

    res = classify(np.asarray(table, np.int8), morph, arena, trials=trials)
    kind = res.kind
    if kind == "other" and res.actual is not None and res.actual.distinct == 4:
        kind = "cross4"
    return {"type": kind, "bias_deg": res.bias_deg, "theta_cpa": res.theta_cpa,
            "sensors_used": list(res.sensors_used),
            "occupancy": {s: round(v, 4) for s, v in zip(STATES, res.occupancy)}}


def interval(f) -> tuple[float, list[float], float]:
    """(mean, [low, high], sd) with a normal 95 % interval: 1.96 standard errors (validation
    uses at least 100 trials, where the t quantile differs from 1.96 by under 1 %)."""
    f = np.asarray(f, dtype=float)
    m, sd = float(f.mean()), float(f.std(ddof=1)) if f.size > 1 else 0.0
    h = 1.96 * sd / math.sqrt(f.size)
    return m, [m - h, m + h], sd


def model_json(arena: Arena) -> dict:
    """The arena's readings that the landscape depends on."""
    return {"case": arena.case, "sensor_axis": arena.sensor_axis, "target": arena.target,
            "integrator": arena.integrator, "dt": arena.dt, **arena.motor_reading(),
            **arena.readings()}  # the readings never tried, only where off their defaults

# -- the figure -----------------------------------------------------------------------------------
COLOURS = {"I": "#377eb8", "II": "#e41a1c", "cross4": "#ff7f00", "other": "#999999"}


def figure(results: dict, path, elites: dict | None = None, chapter: dict | None = None) -> str:
    """Each table's optimum by rank (95 % intervals), coloured by class, one panel per case,
    with the GP elites' fitness (mean +- sd of the final elites, and the best of each run) and
    the chapter's robots beside it. `elites`: case -> {"elites": (mean, sd, n), "best": ...}."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cases = [c for c in ("A", "B") if c in results]
    fig, axes = plt.subplots(1, len(cases), figsize=(6.2 * len(cases), 4.2), squeeze=False)
    for ax, case in zip(axes[0], cases):
        res = results[case]
        tabs = res["tables"]
        ranks = np.array([e["rank"] for e in tabs]) + 1  # log axis: the best ranks spread
        fit = np.array([e["fitness"] for e in tabs])
        lo = fit - np.array([e["ci"][0] for e in tabs])
        hi = np.array([e["ci"][1] for e in tabs]) - fit
        for kind, colour in COLOURS.items():
            sel = np.array([e["type"] == kind for e in tabs])
            if sel.any():
                ax.errorbar(ranks[sel], fit[sel], yerr=[lo[sel], hi[sel]], fmt="o", ms=3,
                            lw=0.6, color=colour, label=f"{CLASS_NAMES[kind]} ({sel.sum()})")
        el = (elites or {}).get(case)
        if el and el.get("elites"):
            m, sd, n = el["elites"]
            ax.axhspan(m - sd, m + sd, color="#4daf4a", alpha=0.15)
            ax.axhline(m, color="#4daf4a", lw=1.2, label=f"GP elites: {m:.3f} +- {sd:.3f} "
                                                          f"(n={n})")
        if el and el.get("best"):
            ax.axhline(el["best"][0], color="#4daf4a", lw=1, ls="--",
                       label=f"GP best of each run: {el['best'][0]:.3f}")
        robot = res.get("chapter_robot")
        if robot:
            for key, marker in (("free", "*"), ("constrained", "P")):
                e = robot[key]
                ax.plot([0.6], [e["fitness"]], marker, ms=10, color="black",
                        label=f"chapter's tree, {key}: {e['fitness']:.3f}")
        if chapter and case in chapter:
            ax.axhline(chapter[case], color="black", lw=0.8, ls=":",
                       label=f"chapter's Table 2: {chapter[case]}")
        ax.set_yscale("log")
        ax.set_xscale("log")
        ax.set_xlim(0.4, len(tabs) * 1.3)
        ax.set_xlabel("rank of the table's optimum (1 = best, log scale); the chapter's trees "
                      "at the left", fontsize=8)
        ax.set_ylabel("fitness, re-measured (lower is better)")
        m = res["model"]
        ax.set_title(f"case {case}: {res['classes']} classes of {res['tables_total']} tables; "
                     f"turn {m['turn']}, backward speed {m['backward_speed']:g}, stop "
                     f"{m['stop']}", fontsize=8)
        ax.legend(fontsize=6.5, loc="upper left")
    fig.tight_layout()
    fig.savefig(path, dpi=110, format="png")  # a path or a file opened for writing bytes
    plt.close(fig)
    return str(path.name if hasattr(path, "write") else path)


def summary_md(results: dict, elites: dict | None = None) -> str:
    """The landscape in a few lines per case: the optimum, the best of each class, the
    chapter's robots and the GP elites."""
    L = ["| case | what | fitness [95 %] | type | table (00, 01, 10, 11) | morphology (deg) |",
         "|---|---|---|---|---|---|"]

    def row(case, what, e):
        ty = CLASS_NAMES[e["type"]]
        if e["type"] == "I" and e.get("bias_deg") is not None:
            ty += f", bias {e['bias_deg']:.0f} deg"
        elif e.get("theta_cpa") is not None:
            ty += f", theta_cpa {e['theta_cpa']:.1f} deg"
        tab = ", ".join(e["table"][s] for s in STATES)
        return (f"| {case} | {what} | {e['fitness']:.3f} [{e['ci'][0]:.3f}, {e['ci'][1]:.3f}] "
                f"| {ty} | {tab} | {', '.join(f'{v:.0f}' for v in e['morph'])} |")

    for case in ("A", "B"):
        res = results.get(case)
        if not res:
            continue
        L.append(row(case, "optimum", res["optimum"]))
        for kind, e in res["class_optima"].items():
            if e is not res["optimum"] and e["rank"] != res["optimum"]["rank"]:
                L.append(row(case, f"best {CLASS_NAMES[kind]} (rank {e['rank']})", e))
        robot = res.get("chapter_robot")
        if robot:
            for key in ("free", "constrained"):
                L.append(row(case, f"chapter's tree {robot['tree']}, {key}", robot[key]))
        el = (elites or {}).get(case)
        if el and el.get("elites"):
            m, sd, n = el["elites"]
            L.append(f"| {case} | GP elites (final generation) | {m:.3f} +- {sd:.3f} (n={n}) "
                     "| | | |")
    return "\n".join(L) + "\n"
