"""The baseline study's markdown (`validation.md`, also its console output) and its figure."""

from __future__ import annotations

from pathlib import Path

from evorobo_studies.memory.analysis.tables import amount


def validation_markdown(res: dict) -> str:
    """`validation.md`: the table of every experiment, the success curves at the checkpoints,
    and the tests."""
    vp = res["params"]

    def row(r):
        lo, hi = r["rate_ci"]
        e_lo, e_hi = r["effort_ci"]
        kim = ("∞" if r["kim_effort"] is None
               else f"{r['kim_effort']:,.0f} (i = {r['kim_generation']})")
        return (f"| {r['label']} | {r['runs']} | {r['successes']} | {r['rate']:.3f} "
                f"[{lo:.3f}, {hi:.3f}] | {amount(r['effort'])} [{amount(e_lo)}, {amount(e_hi)}] | "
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
    """`validation_curves.png` into `out`: P(M, i) and Koza's effort curve per experiment."""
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

