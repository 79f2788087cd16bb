"""Simulate the stored best robots of the modular study again and compare their fitness with
the stored value: the check to run after a MuJoCo upgrade (issue 29).

    python tools/modular_resim.py                      # every stored summary, this MuJoCo
    python tools/modular_resim.py docs/figures/modular/modular-stairs-summary.json --json

Reads the evolved experiments' summaries (`docs/figures/modular/modular-*-summary.json`: each
run's best body and fitness) and the hand-built robots' stored summary
(`src/evorobo_studies/modular/handbuilt/data/modular_handbuilt.json`: each body's best CMA-ES
run), rebuilds each
task's set-up (an evolved experiment's `--set task.*` overrides are read from its name), runs
one episode per robot and prints stored and new fitness side by side. A robot "equals" when
the two floats are the same bit for bit. Nothing is written. Exit 0 (a difference is a
finding, not an error); 2 for a file that is not such a summary.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DEFAULT = sorted((ROOT / "docs/figures/modular").glob("modular-*-summary.json")) + [
    ROOT / "src/evorobo_studies/modular/handbuilt/data/modular_handbuilt.json"]


def sets_of(experiment: str, arena: str) -> list[str]:
    """The `--set` overrides an evolved experiment's name carries:
    'modular-plane-task.servo_speed=0-task.freq_max=2.5' -> two `task.` overrides."""
    rest = experiment.removeprefix(f"modular-{arena}")
    return [f"task.{s}" for s in rest.split("-task.")[1:]] if rest else []


def robots(summary: dict) -> list[tuple[str, dict, dict, float]]:
    """(label, task section, body JSON, stored fitness) of every best robot of a summary."""
    from evorobo_studies.modular.handbuilt.analysis import task_section

    if "bodies" in summary:  # hand-built: the best of each body's CMA-ES runs
        return [(name, summary["arenas"][b["task"]]["task"], b["best_body"],
                 b["fitness"]["values"][b["best_run"]]) for name, b in summary["bodies"].items()]
    arena = summary["arena"]
    task = task_section(arena, sets_of(summary["experiment"], arena))
    return [(f"run {r['run']}", task, r["best_body"], r["best_fitness"]) for r in summary["runs"]]


def resimulate(task: dict, body: dict) -> float:
    from evorobo.tasks.modular.body import Body
    from evorobo.tasks.modular.sim import run_episode
    from evorobo.tasks.modular.task import TaskConfig

    cfg = TaskConfig(**{k: v for k, v in task.items() if k != "kind"})
    return run_episode(Body.from_json(body), cfg.spec, cfg.episode).fitness


def compare(path: Path) -> dict:
    summary = json.loads(path.read_text())
    rows = [{"robot": label, "stored": stored, "now": (now := resimulate(task, body)),
             "equal": now == stored, "change": now - stored}
            for label, task, body, stored in robots(summary)]
    return {"summary": str(path), "robots": len(rows),
            "equal": sum(r["equal"] for r in rows),
            "max_abs_change": max((abs(r["change"]) for r in rows), default=0.0), "rows": rows}


def main(argv: list[str] | None = None) -> int:
    import mujoco

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("summaries", nargs="*", type=Path, default=DEFAULT)
    ap.add_argument("--json", action="store_true", help="the comparison as JSON on stdout")
    args = ap.parse_args(argv)
    out = {"mujoco": mujoco.__version__, "summaries": []}
    for path in args.summaries:
        try:
            res = compare(path)
        except (OSError, ValueError, KeyError, TypeError) as e:
            print(f"modular_resim: error: {path}: not a modular summary ({e})", file=sys.stderr)
            return 2
        out["summaries"].append(res)
        if not args.json:
            print(f"{path.name} (MuJoCo {mujoco.__version__}): {res['equal']} of {res['robots']}"
                  f" equal bit for bit, largest change {res['max_abs_change']:.3g}")
            for r in res["rows"]:
                if not r["equal"]:
                    print(f"  {r['robot']}: stored {r['stored']:.6g}, now {r['now']:.6g}")
    if args.json:
        print(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
