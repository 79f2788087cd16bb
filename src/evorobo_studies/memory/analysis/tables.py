"""The memory study's tables: markdown (its `report.md`) and rich tables for the console."""

from __future__ import annotations

from pathlib import Path


def amount(x) -> str:
    """An effort with thousands separators; None (no run succeeded) as ∞."""
    return "∞" if x is None else f"{x:,.0f}"


def table_markdown(rows: list[dict]) -> str:
    """Columns: the success rate with its beta-posterior interval over success counts (uniform
    prior, the reading consistent with Lee's formula: the primary interval), Koza's effort E
    with its intervals and i*, Kim's Eq. 1 effort (no ceiling on R), Lee's cost, best fitness,
    and this project's fitness-beta model (a beta density fitted to best fitness / food)."""
    head = ("| structure | runs | successes | success rate [95% beta posterior] | "
            "Koza E [CI from P] | E [bootstrap CI] | i* | Kim Eq. 1 E (i) | Lee | "
            "best fitness mean | max | fitness-beta model P [CI] (ours) |")
    lines = [head, "|" + "---|" * 12]
    for r in rows:
        lo, hi = r["success_rate_ci"]
        k = r["kim"]
        kim_e = r.get("kim_effort")
        kim_txt = "∞" if kim_e is None else f"{kim_e:,.0f} ({r['kim_effort_generation']})"
        lines.append(
            f"| {r['label']} | {r['runs']} | {r['successes']} | {r['success_rate']:.2f} "
            f"[{lo:.2f}, {hi:.2f}] | {amount(r['effort'])} [{amount(r['effort_ci'][0])}, "
            f"{amount(r['effort_ci'][1])}] | [{amount(r['effort_ci_bootstrap'][0])}, "
            f"{amount(r['effort_ci_bootstrap'][1])}] | "
            f"{'-' if r['effort_generation'] is None else r['effort_generation']} | "
            f"{kim_txt} | {r['lee']:,.0f} | {r['best_fitness_mean']:.1f} | "
            f"{r['best_fitness_max']:.0f} | "
            f"{k['probability']:.3f} [{k['ci'][0]:.3f}, {k['ci'][1]:.3f}] |")
    return "\n".join(lines)


def console_table(trail: dict):
    """One trail's rows as a rich table (the console's shorter columns)."""
    from rich.markup import escape
    from rich.table import Table

    t = Table(title=f"{trail['trail']} ({trail['steps']} steps)")
    for col in ("structure", "successes", "rate [posterior CI]", "Koza E [CI]", "i*",
                "Kim Eq.1 E", "Lee", "best mean/max", "fitness-beta P (ours)"):
        t.add_column(col, justify="left" if col == "structure" else "right")
    for r in trail["rows"]:
        lo, hi = r["success_rate_ci"]
        k = r["kim"]
        t.add_row(*map(escape, [r["label"], f"{r['successes']}/{r['runs']}",
                  f"{r['success_rate']:.2f} [{lo:.2f}, {hi:.2f}]",
                  f"{amount(r['effort'])} [{amount(r['effort_ci'][0])}, "
                  f"{amount(r['effort_ci'][1])}]",
                  "-" if r["effort_generation"] is None else str(r["effort_generation"]),
                  amount(r.get("kim_effort")), f"{r['lee']:,.0f}",
                  f"{r['best_fitness_mean']:.1f}/{r['best_fitness_max']:.0f}",
                  f"{k['probability']:.3f} [{k['ci'][0]:.3f}, {k['ci'][1]:.3f}]"]))
    return t


def matrix_markdown(pw: dict) -> str:
    """Holm-adjusted Fisher p-values (upper triangle) and Mann-Whitney (lower); * < level."""
    names = pw["names"]
    lines = ["| | " + " | ".join(names) + " |", "|---|" + "---|" * len(names)]
    for i, a in enumerate(names):
        cells = []
        for j in range(len(names)):
            if i == j:
                cells.append("—")
                continue
            p = pw["fisher_holm"][i][j] if j > i else pw["mann_whitney_holm"][i][j]
            cells.append("" if p is None else f"{p:.2g}{'*' if p < pw['level'] else ''}")
        lines.append(f"| {a} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def report_markdown(result: dict) -> str:
    """The study's `report.md`: the budget, each trail's table and matrix, the answer."""
    p = result["params"]
    lines = [f"# Memory study ({p['runs']} runs per structure and trail)", "",
             f"Budget per run: population {p['population']} x {p['generations']} generations = "
             f"{result['budget_per_run']:,} evaluations (same for every structure).", ""]
    if result.get("seconds_running") is not None:
        lines += [f"Running time: {result['seconds_running']:.0f} s with "
                  f"{result['workers']} workers.", ""]
    for t in result["trails"]:
        lines += [f"## {t['trail']} ({t['steps']} steps, {t['food']} food)", "", t["table_md"],
                  "", "Significance (Holm-adjusted p; upper triangle Fisher's exact test on "
                  "successes, lower triangle Mann-Whitney on best fitness; * below 0.05):", "",
                  t["matrix_md"], ""]
    lines += ["## Answer", ""] + [f"- {a}" for a in result["answer"]] + [""]
    lines += ["Figures: " + ", ".join(Path(f).name for f in result["figures"]), ""]
    return "\n".join(lines)


def lines(result: dict, out: Path, con) -> None:
    """The console: each trail's table (fitted to the console's width), then the answer."""
    from evorobo.options import fit_table

    for trail in result["trails"]:
        con.print(fit_table(console_table(trail), con, note=f"{out}/summary.json has them all"))
    for line in result["answer"]:
        con.print(line, markup=False, highlight=False)
