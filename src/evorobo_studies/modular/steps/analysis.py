"""`evorobo study modular --step-study`: what the integration step changes in the modular
study's fitness and findings.

The same robots are simulated again at each step (default 1, 2, 4 and 5 ms; 2 ms is the
model's default, 1 ms the finer reference): random genomes of each task (drawn like an initial
population: bodies and controllers evolution starts from, unselected), and the best robots of
the experiments and hand-built summaries given with `--evolved` (robots selected at the
default step, so they are expected to lose a little at any other step, 1 ms included). For
each group and step: the mean fitness, the mean and median absolute change against 2 ms and
against 1 ms, the rank correlation with 2 ms, how many robots keep their reading of the
chapter's finding (and of rolling or climbing), episodes that went unstable, and the CPU time
of an episode. Files: `step-study.json`, `step-study-tables.md`, `step-study.png`.
"""

from __future__ import annotations

import dataclasses
import sys
import time
from pathlib import Path

import numpy as np

STEPS = (0.001, 0.002, 0.004, 0.005)
DEFAULT = 0.002
GENOMES = 50


def _robots_random(arena: str, section: dict, n: int, seed: int = 0):
    from evorobo.tasks.resolve import build_problem, resolve_config
    from evorobo_studies.modular.presets import FULL, SEED

    cfg = resolve_config({"experiment": {"name": f"random-{arena}", "seed": SEED},
                          "task": {"kind": "modular", **section},
                          "genome": dict(FULL[arena]["genome"]),
                          "evolution": dict(FULL[arena]["evolution"])})
    problem = build_problem(cfg)
    pop = problem.space.init_population(n, np.random.default_rng(seed))
    return [problem.develop(pop, i) for i in range(n)]


def robots_of(summary: dict):
    """(arena, group, [(label, Body)]) of an evolved experiment's or a hand-built summary."""
    from evorobo.tasks.modular.body import Body

    if "bodies" in summary:  # the hand-built summary: every CMA-ES run's best robot
        out = {}
        for name, b in summary["bodies"].items():
            for k, d in enumerate(b.get("runs_bodies", [b["best_body"]])):
                out.setdefault(b["task"], []).append((f"{name} run {k}", Body.from_json(d)))
        return [(a, "hand-built", r) for a, r in out.items()]
    return [(summary["arena"], f"evolved: {summary['experiment']}",
             [(f"run {e['run']}", Body.from_json(e["best_body"])) for e in summary["runs"]])]


def measure(body, section: dict, dt: float) -> dict:
    """The descriptors of `body` simulated at integration step `dt` in the set-up `section`,
    with the CPU seconds it took."""
    from evorobo.tasks.modular.task import TaskConfig
    from evorobo_studies.modular.analysis.descriptors import describe

    task = TaskConfig(**section)
    ep = dataclasses.replace(task.episode, timestep=dt)
    t0 = time.process_time()
    d = describe(body, task.spec, ep).to_json()
    d["cpu_seconds"] = time.process_time() - t0
    return d


FLAGS = {"plane": {"finding": "plane_finding", "rolls": lambda d: d["roll_turns"] >= 1.0},
         "stairs": {"finding": "stairs_finding", "climbs": lambda d: d["steps"] >= 1.0}}


def _flag(d: dict, arena: str, what: str) -> bool:
    f = FLAGS[arena][what]
    return bool(f(d) if callable(f) else d[f])


def compare(rows: list[dict], arena: str, steps) -> dict:
    """Per step: fitness, changes against 2 ms and 1 ms, rank correlation, kept readings."""
    from evorobo.stats.compare import spearman

    f = {dt: np.array([r["by_step"][str(dt)]["fitness"] for r in rows]) for dt in steps}
    out = {}
    for dt in steps:
        e = {"mean_fitness": float(f[dt].mean()),
             "unstable": int(sum(r["by_step"][str(dt)]["unstable"] for r in rows)),
             "cpu_seconds_per_robot": float(np.median(
                 [r["by_step"][str(dt)]["cpu_seconds"] for r in rows]))}
        for ref in (DEFAULT, 0.001):
            if ref in f and ref != dt:
                diff = np.abs(f[dt] - f[ref])
                e[f"mean_abs_change_vs_{ref}"] = float(diff.mean())
                e[f"median_abs_change_vs_{ref}"] = float(np.median(diff))
        if DEFAULT in f and dt != DEFAULT:
            e["spearman_vs_default"] = spearman(f[dt], f[DEFAULT])
        for what in FLAGS[arena]:
            got = [_flag(r["by_step"][str(dt)], arena, what) for r in rows]
            e[f"{what}_count"] = int(sum(got))
            if DEFAULT in f:
                ref = [_flag(r["by_step"][str(DEFAULT)], arena, what) for r in rows]
                e[f"{what}_same_as_default"] = int(sum(a == b for a, b in zip(got, ref)))
        out[str(dt)] = e
    return out


def run_study(sections: dict, summaries: list[dict], out: Path, genomes: int = GENOMES,
              steps=STEPS, progress: bool = True) -> dict:
    """The step study: random genomes and the robots of `summaries` measured at each of
    `steps`, compared with the 2 ms step; written into `out` and returned."""
    say = (lambda m: print(m, file=sys.stderr, flush=True)) if progress else (lambda m: None)
    t0 = time.perf_counter()
    groups = []
    for arena, section in sections.items():
        groups.append((arena, "random genomes",
                       [(f"genome {i}", b) for i, b in
                        enumerate(_robots_random(arena, section, genomes))]))
    for s in summaries:
        groups += [g for g in robots_of(s) if g[0] in sections]
    result = {"steps": list(steps), "default": DEFAULT, "genomes": genomes, "groups": []}
    for arena, group, robots in groups:
        say(f"step study: {arena}, {group}: {len(robots)} robots at "
            f"{', '.join(f'{dt * 1e3:g}' for dt in steps)} ms")
        rows = [{"label": label, "by_step": {str(dt): measure(b, sections[arena], dt)
                                             for dt in steps}} for label, b in robots]
        result["groups"].append({"arena": arena, "group": group, "robots": len(rows),
                                 "by_step": compare(rows, arena, steps), "rows": rows})
    result["wall_seconds"] = time.perf_counter() - t0
    from evorobo.options import dumps
    from evorobo.studies import driver

    driver.write_files(out, {"step-study.json": dumps(result, indent=1),  # written together
                             "step-study-tables.md": markdown(result)})
    figure(result, out / "step-study.png")
    return result


def markdown(result: dict) -> str:
    """The step study's result as a markdown table."""
    lines = ["| task | robots | step (ms) | mean fitness | mean / median abs. change vs 2 ms | "
             "vs 1 ms | rank corr. with 2 ms | finding (same as at 2 ms) | rolls or climbs "
             "(same) | unstable | CPU s a robot |", "|" + "---|" * 11]
    for g in result["groups"]:
        what = "rolls" if g["arena"] == "plane" else "climbs"
        for dt, e in g["by_step"].items():
            vs2 = (f"{e['mean_abs_change_vs_0.002']:.3f} / {e['median_abs_change_vs_0.002']:.3f}"
                   if "mean_abs_change_vs_0.002" in e else "–")
            vs1 = (f"{e['mean_abs_change_vs_0.001']:.3f} / {e['median_abs_change_vs_0.001']:.3f}"
                   if "mean_abs_change_vs_0.001" in e else "–")
            rho = e.get("spearman_vs_default")
            lines.append(
                f"| {g['arena']} | {g['group']} ({g['robots']}) | {float(dt) * 1e3:g} | "
                f"{e['mean_fitness']:.3f} | {vs2} | {vs1} | "
                f"{'–' if rho is None else f'{rho:.2f}'} | "
                f"{e['finding_count']} ({e.get('finding_same_as_default', '–')}) | "
                f"{e[f'{what}_count']} ({e.get(f'{what}_same_as_default', '–')}) | "
                f"{e['unstable']} | {e['cpu_seconds_per_robot']:.3f} |")
    return "\n".join(lines) + "\n"


def figure(result: dict, path: Path) -> None:
    """The step study's figure (fitness at each step against 2 ms) into `path`."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from evorobo.stats.plots import save_png

    arenas = sorted({g["arena"] for g in result["groups"]})
    fig, axes = plt.subplots(1, len(arenas), figsize=(5.2 * len(arenas), 4.6), squeeze=False)
    colours = {0.001: "#1f4e8c", 0.004: "#c2571a", 0.005: "#7a7a30"}
    markers = ["o", "s", "^", "D", "v", "P"]
    for ax, arena in zip(axes[0], arenas):
        gs = [g for g in result["groups"] if g["arena"] == arena]
        hi = 0.05
        for k, g in enumerate(gs):
            ref = np.array([r["by_step"][str(DEFAULT)]["fitness"] for r in g["rows"]])
            for dt in result["steps"]:
                if dt == DEFAULT:
                    continue
                v = np.array([r["by_step"][str(dt)]["fitness"] for r in g["rows"]])
                hi = max(hi, v.max(initial=0), ref.max(initial=0))
                ax.scatter(ref, v, s=14, marker=markers[k % len(markers)],
                           color=colours.get(dt, "k"), alpha=0.6,
                           label=f"{dt * 1e3:g} ms, {g['group']}")
        ax.plot([0, hi], [0, hi], color="k", lw=0.8)
        ax.set_xlabel("fitness at 2 ms (the default)")
        ax.set_ylabel("fitness at the other step")
        ax.set_title(f"{arena}: the same robots at other steps", fontsize=10)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6)
    save_png(fig, path)


def run_command(args) -> int:
    """`evorobo study modular --step-study`: check the options, run the study, print its
    table; the exit status."""
    from evorobo.errors import UserError
    from evorobo.files import check_output_dir
    from evorobo_studies.modular.handbuilt.analysis import load_summary, task_section

    tasks = ("plane", "stairs") if args.task == "both" else (args.task,)
    for o in args.set:
        if not o.strip().startswith("task."):
            raise UserError(f"--set {o}: with --step-study only task.KEY=VALUE overrides apply")
        if o.strip().startswith("task.timestep"):
            raise UserError("--set task.timestep: the step study sets the step itself")
    genomes = GENOMES if args.runs is None else args.runs
    if genomes < 2:
        raise UserError("--runs: the step study needs at least 2 random genomes per task")
    out = args.out or Path("results") / "modular-steps"
    check_output_dir(out)
    summaries = [load_summary(p) for p in args.evolved]
    sets = list(args.set) + (["task.duration=4.0"] if args.quick else [])
    sections = {a: task_section(a, sets) for a in tasks}
    res = run_study(sections, summaries, out, genomes,
                    progress=not getattr(args, "quiet", False))
    print(markdown(res), end="")
    return 0
