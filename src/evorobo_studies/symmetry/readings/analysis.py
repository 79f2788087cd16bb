"""The readings never tried (docs/symmetry-study.md, "The readings never tried"): the
landscape of each reading beside the default's, with the random target's mean speed and the rank
of B's best Type II among the 335 classes.

`python -m evorobo_studies.symmetry.readings.analysis DIR [DIR ...]` prints the table from landscape
folders named after readings (`search.READINGS`: the motor readings, `variants.LANDSCAPE_READINGS`),
each written by `evorobo pursuit landscape --case A,B <its options> --out DIR`.
"""

from __future__ import annotations

import sys

from evorobo_studies.symmetry.search.analysis import store


def _cell(e) -> str:
    if not e:
        return "–"
    ty = {"I": "I", "II": "II", "cross4": "4-action", "other": "other"}[e["type"]]
    if e["type"] == "I" and e.get("bias_deg") is not None:
        ty += f", {e['bias_deg']:.0f} deg"
    elif e.get("theta_cpa") is not None:
        ty += f", {e['theta_cpa']:.0f} deg"
    return f"{e['fitness']:.3f} [{e['ci'][0]:.3f}, {e['ci'][1]:.3f}] ({ty})"


def _vs(e, opt) -> str:
    """A robot's fitness relative to the optimum's, in %."""
    if not e or not opt:
        return "–"
    return f"{100 * (e['fitness'] / opt['fitness'] - 1):+.0f} %"


def _target_speed(model: dict | None) -> dict:
    """The target's mean speed under a landscape's model, for a landscape run before the
    landscape measured it (it does not depend on the robot)."""
    from evorobo.tasks.pursuit.model import Arena
    from evorobo.tasks.pursuit.sim import target_speed

    return target_speed(Arena(**model)) if model else {}


def rows(stored: dict) -> list[dict]:
    """Per reading and case: the optimum, the best Type I and Type II (with its rank, 1 = the
    best of the 335 classes), the chapter's tree free and constrained, the target's speed."""
    out = []
    for name, r in stored["readings"].items():
        for case, c in r["cases"].items():
            opt, best = c["optimum"], c["class_optima"]
            robot = c.get("chapter_robot") or {}
            ts = c.get("target_speed") or _target_speed(c.get("model"))
            out.append({
                "reading": name, "case": case, "optimum": opt, "type_i": best.get("I"),
                "type_ii": best.get("II"),
                "type_ii_rank": None if "II" not in best else best["II"]["rank"] + 1,
                "free": robot.get("free"), "constrained": robot.get("constrained"),
                "target_speed": ts.get("mean_speed"), "target_top": ts.get("top_speed"),
                "seconds": c.get("seconds")})
    return out


def readings_md(stored: dict) -> str:
    """The table of `rows` as markdown."""
    L = ["| reading | case | target's mean speed (m/s) | optimum | best Type I | best Type II "
         "(rank of 335) | chapter's tree, free | chapter's tree, constrained (vs optimum) | "
         "seconds |", "|---|---|---|---|---|---|---|---|---|"]
    for r in rows(stored):
        speed = ("–" if r["target_speed"] is None else
                 f"{r['target_speed']:.3f} ({100 * r['target_speed'] / r['target_top']:.0f} %)")
        rank = "" if r["type_ii_rank"] is None else f" rank {r['type_ii_rank']}"
        L.append(f"| {r['reading']} | {r['case']} | {speed} | {_cell(r['optimum'])} | "
                 f"{_cell(r['type_i'])} | {_cell(r['type_ii'])}{rank} | {_cell(r['free'])} | "
                 f"{_cell(r['constrained'])} ({_vs(r['constrained'], r['optimum'])}) | "
                 f"{r['seconds'] or '–'} |")
    L += ["", "Fitness re-measured on the landscape's 200 validation trials (normal 95 % "
          "intervals; lower is better); the type on the states the robot meets. Target's mean "
          "speed: the length of its path over the time, beside a robot that stands still "
          "(`sim.target_speed`, 50 trials), with its share of the case's top speed (A 0.1, B "
          "0.2 m/s; the robot's: A 0.2, B 0.1). Chapter's tree: Table 3's in A (constrained: "
          "sensor axis 25-35 deg right), Table 4's in B (constrained: an actual cross point "
          "within 10 deg of the heading)."]
    return "\n".join(L) + "\n"


def main(argv: list[str]) -> int:
    """The readings table of the landscape folders named, as markdown on stdout."""
    from evorobo.errors import UserError

    if not argv:
        print("usage: python -m evorobo_studies.symmetry.readings.analysis DIR [DIR ...]",
              file=sys.stderr)
        return 2
    try:
        print(readings_md(store(argv)), end="")
    except (UserError, OSError, ValueError, KeyError) as exc:
        print(f"symmetry_readings: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
