"""The push reading of the modular study (issue 31, item 4): the stored best robots re-scored
on a grid of start poses on a still floor and under pushes, paired robot by robot
(`evorobo_studies.modular.rescore.push_reading`).

    python tools/modular_push_reading.py \
        --summary results/modular-handbuilt-robust/handbuilt-summary.json --stored \
        --task plane --every 2 --impulse 0.4 --poses 10 --workers 2 \
        --out results/modular-push

Robots: each `--summary` (an evolved `*-summary.json` or a hand-built `handbuilt-summary.json`)
and with `--stored` the package's hand-built bests. Grid: the task's own step and friction, the
start poses 0..K-1 (pose k draws push stream k). Pushes of `--impulse` N s each, or with
`--dv` of the same velocity change for every robot (impulse = dv x its mass). Each robot's
result is a file under OUT/calm/rescore and OUT/pushed/rescore, so an interrupted command
resumes. Writes OUT/push-reading.json, push-reading.md and push-reading-ARENA.png. Bad input:
one line, exit 2.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path


def main(argv: list[str] | None = None) -> int:
    from evorobo.errors import UserError

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--summary", type=Path, action="append", default=[])
    ap.add_argument("--stored", action="store_true")
    ap.add_argument("--task", choices=("plane", "stairs", "both"), default="plane")
    ap.add_argument("--every", type=float, required=True, help="s between pushes")
    ap.add_argument("--impulse", type=float, help="N s of each push, the same for every robot")
    ap.add_argument("--dv", type=float,
                      help="m/s: each robot's pushes of this change of its centre of mass's "
                           "velocity (impulse = dv x the robot's mass: modules x module mass), "
                           "so a heavier body is not pushed less")
    ap.add_argument("--push-seed", type=int, default=0)
    ap.add_argument("--poses", type=int, default=10)
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--out", type=Path, required=True)
    a = ap.parse_args(argv)
    try:
        return run(a)
    except UserError as exc:
        print(f"modular_push_reading: error: {exc}", file=sys.stderr)
        return 2


def push_impulse(robot: dict, dv: float) -> float:
    """The impulse (N s) that changes `robot`'s centre-of-mass velocity by `dv` (m/s)."""
    from evorobo.errors import UserError
    from evorobo.tasks.modular.body import Body

    impulse = dv * Body.from_json(robot["body"]).n_modules * float(robot["task"]["module_mass"])
    if impulse > 100.0:
        raise UserError(f"--dv {dv:g}: an impulse of {impulse:g} N s is over the task's 100")
    return impulse


def run(a) -> int:
    from evorobo.errors import UserError
    from evorobo.files import check_output_dir, ensure_dir
    from evorobo.options import check_workers, dumps
    from evorobo_studies.modular.handbuilt.analysis import STORED, load_summary
    from evorobo_studies.modular.rescore import analysis as rs
    from evorobo_studies.modular.rescore import push_reading as pr
    from evorobo_studies.modular.rescore.report import rescore_stats

    check_workers(a.workers)
    if (a.impulse is None) == (a.dv is None):
        raise UserError("give one of --impulse, --dv")
    size = a.impulse if a.impulse is not None else a.dv
    if a.every <= 0 or size <= 0:
        raise UserError("--every, --impulse, --dv: must be > 0")
    push = [f"task.push_every={a.every}", f"task.push_impulse={a.impulse or 1.0}",
            f"task.push_seed={a.push_seed}"]
    tasks = ("plane", "stairs") if a.task == "both" else (a.task,)
    summaries = [(load_summary(p), "") for p in a.summary]
    if a.stored:
        summaries.append((load_summary(STORED), "stored"))
    if not summaries:
        raise UserError("no robots: give --summary or --stored")
    out = {}
    t0 = time.perf_counter()
    sides = {}
    for side, sets in (("calm", []), ("pushed", push)):
        robots = [r for s, more in summaries for r in rs.robots_from_summary(s, sets, more)
                  if r["arena"] in tasks]
        if not robots:
            raise UserError(f"no robots of --task {a.task}")
        if side == "pushed" and a.dv is not None:
            robots = [dict(r, task=dict(r["task"], push_impulse=push_impulse(r, a.dv)))
                      for r in robots]
        steps = sorted({r["task"]["timestep"] for r in robots})
        frictions = sorted({r["task"]["friction"] for r in robots})
        if len(steps) != 1 or len(frictions) != 1:
            raise UserError("the robots' tasks differ in step or friction: one grid cannot "
                            "hold them")
        grid = rs.grid_of([f"task.robust_steps=[{steps[0]}]",
                           f"task.robust_frictions=[{frictions[0]}]",
                           f"task.robust_poses={a.poses}"])
        for r in robots:
            grid.check(r["task"]["duration"], r["task"]["settle"])
        sides[side] = (robots, grid)
    check_output_dir(a.out)
    for side, (robots, grid) in sides.items():
        ensure_dir(a.out / side)
        out[side] = rescore_stats(rs.run_all(robots, grid, a.out / side, a.workers), grid)
    summary = pr.reading(out["calm"], out["pushed"],
                         {"push_every": a.every, "push_impulse": a.impulse, "push_dv": a.dv,
                          "push_seed": a.push_seed})
    summary["wall_seconds_this_command"] = time.perf_counter() - t0
    (a.out / "push-reading.json").write_text(dumps(summary, indent=1))
    text = pr.markdown(summary)
    (a.out / "push-reading.md").write_text(text)
    for arena in sorted({g["arena"] for g in summary["groups"]}):
        part = dict(summary, groups=[g for g in summary["groups"] if g["arena"] == arena])
        pr.figure(part, a.out / f"push-reading-{arena}.png")
    print(text, end="")
    print(f"CPU s of the robots: {summary['cpu_seconds']:.0f}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
