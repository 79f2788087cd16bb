"""The structure census shown: its tables (`census_md`), the basin widths (`basins_md`) and its
figure (`figure`: each source's shares with their intervals, one panel per case)."""

from __future__ import annotations

import math

from evorobo_studies.symmetry.analysis.classify import STRUCTURES
from evorobo_studies.symmetry.census.analysis import LABELS

SOURCES = {"random": "uniform random robots", "optima": "landscape class optima",
           "gp": "GP runs, best of every generation"}


def _share(s: dict) -> str:
    if not s["n"]:
        return "–"
    return (f"{s['k']}/{s['n']} = {100 * s['share']:.1f} % "
            f"[{100 * s['ci'][0]:.1f}, {100 * s['ci'][1]:.1f}]")


def census_md(results: dict) -> str:
    """Per case and source: the share of each structure among the robots in the band."""
    L = ["| case | band | source (units) | in the band | " +
         " | ".join(LABELS[s] for s in STRUCTURES) + " |", "|---|---|---|---|" +
         "---|" * len(STRUCTURES)]
    notes = []
    for case, r in results.items():
        band = f"{r['band'][0]:g}-{r['band'][1]:g}"
        for src, what in SOURCES.items():
            s = r["sources"].get(src)
            if s is None:
                L.append(f"| {case} | {band} | {what} | not given | " +
                         " | ".join("–" for _ in STRUCTURES) + " |")
                continue
            unit = r["units"][src]
            n = next(iter(s["shares"].values()))["n"]
            of = (f"{s['robots']:,} robots ({s['candidates']:,} candidates)" if src == "random"
                  else f"{s['classes']} classes" if src == "optima" else f"{s['runs']} runs")
            L.append(f"| {case} | {band} | {what} ({unit}) | {n} of {of} | " +
                     " | ".join(_share(s["shares"][x]) for x in STRUCTURES) + " |")
            if src == "random":
                c = s["control"]
                notes.append(f"{case}: {s['better_than_band']} random candidates better than "
                             f"the band; the screen's misses: {c['in_band']} of {c['sampled']} "
                             f"sampled rejects lie in the band (about "
                             f"{c['missed_estimate']:.0f} of {c['rejected']:,} rejects)")
            elif src == "optima":
                b = s["better_than_band"]
                notes.append(f"{case}: {b['n']} class optima better than the band (" +
                             ", ".join(f"{LABELS[k]} {v}" for k, v in sorted(b["counts"].items()))
                             + ")")
            else:
                anyof = ", ".join(f"{LABELS[k]} {v}" for k, v in s["runs_with_any"].items() if v)
                gen = ", ".join(f"{LABELS[k]} {100 * v:.0f} %"
                                for k, v in s["generation_share"].items() if v == v and v)
                notes.append(f"{case}: runs with any generation's best of a structure in the "
                             f"band: {anyof or 'none'}; of the {s['generations_in_band']:,} "
                             f"generations whose best lies in the band: {gen or 'none'}")
    L += ["", "Shares among the robots whose re-measured fitness lies in the band (lower is "
          "better), with Clopper-Pearson 95 % intervals over the units: robots (random), "
          "classes (each class's optimum), runs (each run once, for the structure that holds "
          "most of its generations in the band)."] + [f"- {n}." for n in notes]
    return "\n".join(L) + "\n"


def basins_md(results: dict, top: int = 8) -> str:
    """Basin widths: per case, the best class optimum of each structure, the first `top`
    classes and the chapter's robots; the median width per structure over the class optima
    at least as good as the band's upper end."""
    L = ["| case | robot | structure | fitness | basin width [CP 95 %] | median fitness of the "
         "perturbations that keep the structure |", "|---|---|---|---|---|---|"]
    med = []
    for case, r in results.items():
        b = r.get("basins") or []
        seen, rows = set(), []
        for e in b:
            first = "rank" in e and e["structure"] not in seen
            if "rank" in e:
                seen.add(e["structure"])
            if first or ("rank" in e and e["rank"] <= top) or "rank" not in e:
                rows.append(e)
        for e in rows:
            m = e["median_same_structure"]
            L.append(f"| {case} | {e['name']} | {LABELS[e['structure']]} | {e['fitness']:.3f} "
                     f"| {100 * e['width']:.0f} % [{100 * e['ci'][0]:.0f}, "
                     f"{100 * e['ci'][1]:.0f}] | {'–' if m is None else f'{m:.3f}'} |")
        per = {}
        for e in b:
            if "rank" in e:
                per.setdefault(e["structure"], []).append(e["width"])
        if per:
            med.append(f"{case}: median width over the {sum(len(v) for v in per.values())} "
                       "class optima at least as good as the band's upper end: " +
                       ", ".join(f"{LABELS[s]} {100 * _median(v):.0f} % ({len(v)})"
                                 for s, v in sorted(per.items())))
    L += ["", "Basin width: the share of sd-5-deg morphology perturbations that keep the "
          "structure and stay within 15 % of the robot's fitness (both on the census's common "
          "trials)."] + [f"- {m}." for m in med]
    return "\n".join(L) + "\n"


def _median(v):
    v = sorted(v)
    n = len(v)
    return (v[n // 2] + v[(n - 1) // 2]) / 2 if n else math.nan


COLOURS = {"I-forward": "#377eb8", "I-backward": "#9ecae1", "II": "#e41a1c",
           "cross4": "#ff7f00", "other": "#999999"}


def figure(results: dict, path) -> str:
    """Each source's share of each structure in the band, with its interval; one panel a case."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    cases = list(results)
    fig, axes = plt.subplots(1, len(cases), figsize=(6.0 * len(cases), 4.0), squeeze=False)
    w = 0.8 / len(STRUCTURES)
    for ax, case in zip(axes[0], cases):
        r = results[case]
        srcs = [s for s in SOURCES if s in r["sources"]]
        x = np.arange(len(srcs))
        for j, st in enumerate(STRUCTURES):
            vals = [r["sources"][s]["shares"][st] for s in srcs]
            y = [100 * (v["share"] if v["n"] else 0.0) for v in vals]
            lo = [max(0.0, yy - 100 * v["ci"][0]) if v["n"] else 0 for yy, v in zip(y, vals)]
            hi = [max(0.0, 100 * v["ci"][1] - yy) if v["n"] else 0 for yy, v in zip(y, vals)]
            ax.bar(x + (j - 2) * w, y, w, yerr=[lo, hi], capsize=2, color=COLOURS[st],
                   label=LABELS[st])
        n = [next(iter(r["sources"][s]["shares"].values()))["n"] for s in srcs]
        ax.set_xticks(x, [f"{SOURCES[s]}\n(n = {k})" for s, k in zip(srcs, n)], fontsize=7)
        ax.set_ylim(0, 100)
        ax.set_ylabel("share of the robots in the band, %")
        ax.set_title(f"case {case}: fitness {r['band'][0]:g}-{r['band'][1]:g}")
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return str(path)
