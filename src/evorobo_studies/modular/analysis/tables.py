"""The modular study's summaries as tables: on the console (`print_summary`) and as markdown
(`markdown`, the `*-tables.md` beside each experiment's summary)."""

from __future__ import annotations


def _fmt_rate(r: dict) -> str:
    if not r["n"]:
        return "-"
    return f"{r['k']}/{r['n']} [{r['ci'][0]:.2f}, {r['ci'][1]:.2f}]"


def print_summary(summaries: dict) -> None:
    """Each run's best of every task as a console table (stdout), then the findings' rates."""
    from rich.table import Table

    from evorobo.options import fit_table, results_console

    table = Table(title="modular study: each run's best")
    for col in ("task", "run", "best fitness", "modules", "reading / support", "finding",
                "elites with it", "wall s"):
        table.add_column(col)
    for task, s in summaries.items():
        key = "plane_finding" if task == "plane" else "stairs_finding"
        for e in s["runs"]:
            share = e["elite_finding_share"]
            b = e["best"]
            what = (b.get("rotation_reading", "-") if task == "plane"
                    else b.get("rear_support_shape", "-"))
            table.add_row(task, str(e["run"]), f"{e['best_fitness']:.3f}",
                          str(b["modules"]), what, str(b[key]),
                          "-" if share is None else f"{share:.0%}",
                          f"{e['compute_seconds']:.0f}")
    console = results_console()  # not a terminal: no wrapped lines, tables fit 80 columns
    console.print(fit_table(table, console, note="summary.json has them all"))
    rates = Table(title="rates, 95 % Clopper-Pearson intervals")
    for col in ("task", "measure", "best of each run", "random genomes"):
        rates.add_column(col)
    for task, s in summaries.items():
        base = s["random_baseline"]["rates"]
        for name, r in s["rates"]["best_of_run"].items():
            rates.add_row(task, name, _fmt_rate(r), _fmt_rate(base[name]))
        rates.add_row(task, "elites: majority show the finding",
                      _fmt_rate(s["rates"]["elite_majority"]), "")
    console.print(fit_table(rates, console, note="summary.json has them all"))


RATE_LABELS = {
    "finding": "the chapter's finding (at rest or in motion)",
    "finding_rest": "finding read on the rest pose",
    "finding_motion": "finding read on the motion",
    "perpendicular_leg_motion": "has a leg perpendicular to its main rotation axis in motion",
    "support_in_motion": "flat or hook rear support in at least half of the window's poses",
    "finding_roll": "finding, roll reading (rolls once + leg perpendicular to the roll axis)",
    "finding_yaw": "finding, yaw reading (turns once on the spot + perpendicular leg)",
    "rolls_once": "rolls at least one net turn",
    "yaws_once": "turns at least one net turn about the vertical",
    "perpendicular_leg": "has a leg perpendicular to its main rotation axis",
    "climbs_first_step": "climbs onto step 1 (climbing level >= 1)",
    "climbs_second_step": "climbs onto step 2",
    "flat_or_hook_support": "flat or hook rear support",
    "flat_support": "flat rear support",
    "hook_support": "hook rear support",
}


def _md_rate(r: dict) -> str:
    if not r["n"]:
        return "–"
    return f"{r['k']}/{r['n']} = {100 * r['rate']:.0f} % [{100 * r['ci'][0]:.0f}, " \
           f"{100 * r['ci'][1]:.0f}]"


def markdown(summary: dict) -> str:
    """The tables of one experiment's summary, as Markdown (what docs/modular-study.md shows)."""
    arena = summary["arena"]
    key = "plane_finding" if arena == "plane" else "stairs_finding"
    out = ["| run | best fitness | modules | joints | limbs | bbox (x,y,z) | roll turns (net / "
           "gross) | yaw turns (net / gross) | perp. legs (rest / motion) | rear support (rest; "
           "motion, share) | climbing level | finding (best) | elites with finding | wall s | "
           "CPU s |",
           "|" + "---|" * 15]
    for e in summary["runs"]:
        b = e["best"]
        cpu = e.get("cpu_seconds")
        share = e["elite_finding_share"]
        out.append(
            f"| {e['run']} | {e['best_fitness']:.3f} | {b['modules']} | {b['joints']} | "
            f"{b['limbs']} | ({', '.join(str(x) for x in b['bbox'])}) | "
            f"{b['roll_turns']:.2f} / {b['roll_gross']:.1f} | "
            f"{b['yaw_turns']:.2f} / {b['yaw_gross']:.1f} | {b['perpendicular_legs']} / "
            f"{b.get('perpendicular_legs_motion', '–')} | "
            f"{b['rear_support_shape']} ({b['rear_support_modules']}); "
            f"{b.get('rear_support_motion_shape', '–')}, "
            f"{100 * b.get('rear_support_motion_share', 0.0):.0f} % | {b['steps']:.2f} | "
            f"{b[key]} | {'–' if share is None else f'{100 * share:.0f} %'} | "
            f"{e['compute_seconds']:.0f} | {'–' if cpu is None else f'{cpu:.0f}'} |")
    out += ["", "| measure | best robot of each run | final top-20 elites, pooled | "
            "random genomes |", "|---|---|---|---|"]
    base = summary["random_baseline"]["rates"]
    for name, r in summary["rates"]["best_of_run"].items():
        out.append(f"| {RATE_LABELS.get(name, name)} | {_md_rate(r)} | "
                   f"{_md_rate(summary['rates']['elites_pooled'][name])} | "
                   f"{_md_rate(base[name])} |")
    out.append(f"| runs whose elites mostly show the finding | "
               f"{_md_rate(summary['rates']['elite_majority'])} | | |")
    rd = summary.get("elite_readings", {})
    if arena == "plane" and rd:
        out += ["", "Rotation readings of the pooled elites (at least one net turn): " +
                ", ".join(f"{k} {v}" for k, v in rd.items())]
    return "\n".join(out) + "\n"
