"""Post-run analysis of a modular experiment (part of the modular study: it reads the results
store): curves, best bodies, descriptors, findings.

For every run: the fitness curve (best and mean per generation), the best body's descriptors, a
picture and a GIF of it, and the descriptors of the final elites (`top`), from which the share
that shows the chapter's finding is counted (plane: turns while extending legs perpendicular
to the rotation axis; stairs: a flat or hook support at the back and at least the first step).
"""

from __future__ import annotations

import json
from pathlib import Path

from evorobo.options import dumps
from evorobo_studies.modular.analysis.tables import markdown


def _body_of(problem, genome):
    """The body a stored genome (its JSON form) develops into (`Problem.develop`)."""
    return problem.develop(problem.space.from_json(genome), 0)


def curves_figure(gens, name: str, path: Path) -> None:
    """The fitness curves of an experiment's runs (best and mean per generation) into `path`."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from evorobo.stats.plots import save_png

    fig, ax = plt.subplots(figsize=(6, 3.6))
    groups = list(gens.groupby("run"))
    if len(groups) <= 6:
        for run, g in groups:
            line, = ax.plot(g["generation"], g["best"], label=f"run {run} best")
            ax.plot(g["generation"], g["mean"], ls="--", color=line.get_color(), alpha=0.7,
                    label=f"run {run} mean")
    else:  # many runs: each run's best thin, the medians over runs bold
        for _, g in groups:
            ax.plot(g["generation"], g["best"], color="#7a9cc6", lw=0.7, alpha=0.6)
        med = gens.groupby("generation")[["best", "mean"]].median()
        ax.plot(med.index, med["best"], color="#1f4e8c", lw=2.2,
                label=f"median best of {len(groups)} runs (thin: each run)")
        ax.plot(med.index, med["mean"], color="#c2571a", lw=1.8, ls="--",
                label="median population mean")
    ax.set_xlabel("generation")
    ax.set_ylabel("fitness")
    ax.set_title(name)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    save_png(fig, path)


def rate(k: int, n: int) -> dict:
    """k of n with the exact (Clopper-Pearson) 95 % interval."""
    from evorobo.stats.rates import clopper_pearson

    if n == 0:
        return {"k": 0, "n": 0, "rate": None, "ci": [None, None], "method": "clopper-pearson"}
    lo, hi = clopper_pearson(int(k), int(n))
    return {"k": int(k), "n": int(n), "rate": k / n, "ci": [float(lo), float(hi)],
            "method": "clopper-pearson"}


# What is counted, per task: name -> test on one body's descriptors.
TESTS = {
    "plane": {
        "finding": lambda d: d["plane_finding"],
        "finding_rest": lambda d: d.get("plane_finding_rest", d["plane_finding"]),
        "finding_motion": lambda d: d.get("plane_finding_motion", False),
        "finding_roll": lambda d: d["plane_finding_roll"],
        "finding_yaw": lambda d: d["plane_finding_yaw"],
        "rolls_once": lambda d: d["roll_turns"] >= 1.0,
        "yaws_once": lambda d: d["yaw_turns"] >= 1.0,
        "perpendicular_leg": lambda d: d["perpendicular_legs"] >= 1,
        "perpendicular_leg_motion": lambda d: d.get("perpendicular_legs_motion", 0) >= 1,
    },
    "stairs": {
        "finding": lambda d: d["stairs_finding"],
        "finding_rest": lambda d: d.get("stairs_finding_rest", d["stairs_finding"]),
        "finding_motion": lambda d: d.get("stairs_finding_motion", False),
        "climbs_first_step": lambda d: d["steps"] >= 1.0,
        "climbs_second_step": lambda d: d["steps"] >= 2.0,
        "flat_or_hook_support": lambda d: d["rear_support_shape"] in ("flat", "hook"),
        "flat_support": lambda d: d["rear_support_shape"] == "flat",
        "hook_support": lambda d: d["rear_support_shape"] == "hook",
        "support_in_motion": lambda d: d.get("rear_support_motion_share", 0.0) >= 0.5,
    },
}


def rates_of(descs: list[dict], arena: str) -> dict:
    """The rate of each finding test of `arena` (`TESTS`) among the descriptors `descs`."""
    return {name: rate(sum(bool(t(d)) for d in descs), len(descs))
            for name, t in TESTS[arena].items()}


def baseline(problem, spec, episode, arena: str, n: int = 50, seed: int = 0) -> dict:
    """How often the findings show in random genomes (the initial population's distribution):
    what evolution must beat for a finding to mean anything."""
    import numpy as np

    from evorobo_studies.modular.analysis.descriptors import describe

    pop = problem.space.init_population(n, np.random.default_rng(seed))
    descs = [describe(problem.develop(pop, i), spec, episode).to_json()
             for i in range(n)]
    rates = rates_of(descs, arena)
    return {"genomes": n, "seed": seed, "rates": rates,
            "finding_share": rates["finding"]["rate"],
            "median_fitness": float(np.median([d["fitness"] for d in descs])),
            "median_modules": float(np.median([d["modules"] for d in descs]))}


def analyse(db: Path, specs: list[dict], params, out: Path, media: bool = True,
            progress: bool = True, gifs: int = 3) -> dict:
    """task -> the summary of its experiment (`analyse_experiment`), for each of `specs`
    (`plan.specs`); `params` (`ModularParams`) is not needed beyond the specs."""
    return {s["task"]: analyse_experiment(db, s["config"], out, media=media, progress=progress,
                                          gifs=gifs) for s in specs}


def files(summaries: dict) -> dict[str, str]:
    """What the command writes beside the per-experiment files: summary.json."""
    return {"summary.json": dumps(summaries, indent=1)}


def analyse_experiment(db: Path, config: dict, out: Path, media: bool = True,
                       progress: bool = True, gifs: int = 3) -> dict:
    """Analyse the finished runs of one experiment; pictures of every run's best body, GIFs of
    the `gifs` best runs (by best fitness), the rest poses of the 8 best runs' bodies."""
    from evorobo.runs.store import Store
    from evorobo.tasks.resolve import build_problem, task_config
    from evorobo_studies.modular.analysis.descriptors import describe

    name = config["experiment"]["name"]
    out.mkdir(parents=True, exist_ok=True)
    with Store(db, readonly=True) as store:
        runs = store.runs(name)
        gens = store.generations(name)
        elites = store.elites(name)
    _, task = task_config(config)
    problem = build_problem(config)
    spec, episode = task.spec, task.episode
    done_idx = set(runs.loc[runs["status"] == "done", "index"].astype(int))
    if not done_idx:
        raise ValueError(f"{name}: no finished run to analyse")
    curves_figure(gens[gens["run"].isin(done_idx)], name, out / f"{name}-fitness.png")
    finding = "plane_finding" if task.arena == "plane" else "stairs_finding"
    summary = {"experiment": name, "arena": task.arena, "genome": config["genome"]["kind"],
               "runs": []}
    done = runs[runs["status"] == "done"]
    gif_runs = set(done.sort_values("best_fitness", ascending=False)["index"].astype(int)
                   .tolist()[:gifs])
    for _, r in done.iterrows():
        idx = int(r["index"])
        best = _body_of(problem, json.loads(r["best_genome"]))
        d_best = describe(best, spec, episode)
        cpu = r.get("cpu_seconds")
        entry = {"run": idx, "best_fitness": float(r["best_fitness"]),
                 "compute_seconds": float(r["seconds"]),
                 "cpu_seconds": None if cpu is None else float(cpu),
                 "generations": int(r["generations_run"]), "evaluations": int(r["evaluations"]),
                 "best_text": r["best_text"], "best_body": best.to_json(),
                 "best": d_best.to_json()}
        top = elites[(elites["run"] == idx) & (elites["kind"] == "top")]
        descs = [describe(_body_of(problem, g), spec, episode).to_json() for g in top["genome"]]
        entry["elites"] = len(descs)
        entry["elite_finding_share"] = (
            sum(d[finding] for d in descs) / len(descs) if descs else None)
        entry["elite_majority"] = bool(descs) and 2 * sum(d[finding] for d in descs) > len(descs)
        entry["elite_readings"] = {r: sum(d.get("rotation_reading") == r for d in descs)
                                   for r in ("roll", "yaw", "both", "none")}
        entry["elite_descriptors"] = descs
        if media:
            from evorobo.tasks.modular.render import render

            png = out / f"{name}-run{idx}-best.png"
            gif = out / f"{name}-run{idx}-best.gif" if idx in gif_runs else None
            entry["renderer"] = render(best, task, png, gif)
            entry["picture"] = png.name
            if gif is not None:
                entry["gif"] = gif.name
        summary["runs"].append(entry)
        if progress:  # status: on stderr, stdout carries the tables
            import sys

            print(f"{name} run {idx}: best {entry['best_fitness']:.3f}, modules "
                  f"{d_best.modules}, {finding} {d_best.to_json()[finding]}, elites with it "
                  f"{entry['elite_finding_share']}", file=sys.stderr)
    if media and summary["runs"]:
        from evorobo.tasks.modular.body import Body
        from evorobo.tasks.modular.render import bodies_figure

        shown = sorted(summary["runs"], key=lambda e: -e["best_fitness"])[:8]
        bodies_figure([Body.from_json(e["best_body"]) for e in shown],
                      [f"run {e['run']}: fitness {e['best_fitness']:.2f}" for e in shown],
                      spec, out / f"{name}-bodies.png")
        summary["bodies_figure_runs"] = [e["run"] for e in shown]
    summary["random_baseline"] = baseline(problem, spec, episode, task.arena)
    summary["best_with_finding"] = sum(e["best"][finding] for e in summary["runs"])
    summary["rates"] = {
        "best_of_run": rates_of([e["best"] for e in summary["runs"]], task.arena),
        "elite_majority": rate(sum(e["elite_majority"] for e in summary["runs"]),
                               len(summary["runs"])),
        "elites_pooled": rates_of([d for e in summary["runs"] for d in e["elite_descriptors"]],
                                  task.arena),
    }
    summary["elite_readings"] = {r: sum(e["elite_readings"][r] for e in summary["runs"])
                                 for r in ("roll", "yaw", "both", "none")}
    shares = [e["elite_finding_share"] for e in summary["runs"] if e["elite_finding_share"]
              is not None]
    summary["mean_elite_finding_share"] = sum(shares) / len(shares) if shares else None
    from evorobo.studies import driver

    driver.write_files(out, {f"{name}-summary.json": dumps(summary, indent=1),
                             f"{name}-tables.md": markdown(summary)}, db)
    return summary
