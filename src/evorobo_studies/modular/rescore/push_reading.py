"""The push reading of "the legs increase stability": the same robots re-scored twice on one
grid of start poses (`evorobo study modular --rescore`), once on a still floor and once with
pushes (`[task] push_every`, `push_impulse`; pose k draws push stream k), and paired robot by
robot.

What a robot keeps under pushes is its *retained share*, pushed grid mean / calm grid mean (the
distance fitness rewards not being knocked over: a robot that falls or is turned off its line
loses distance). Per group (a hand-built body, an evolved experiment) the calm and pushed
means, the drop and the retained share with Student-t intervals over robots; per hand-built
source, the bodies with legs against the leg-less control on the retained share and on the
pushed mean (Welch's interval of the difference, Mann-Whitney p, Holm over the bodies), runs
as the units.

Where a body has one robot (the package's stored bests keep only each body's best run), runs
cannot be the units; the *paired* reading then takes the start poses as the units: pose k is
the same start shift and turn and the same push draw (stream k: the same times, directions and
module share) for every robot, so each legged body's robot and the control's are compared pose
by pose (`paired_contrasts`: the mean of the per-pose differences of the retained share and of
the pushed fitness with a Student-t interval, Wilcoxon's signed-rank p, Holm over the bodies).
That reading is about those robots (one controller each) under random pushes, not about the
bodies over controllers.
"""

from __future__ import annotations

import math

import numpy as np


def pair(calm: dict, pushed: dict) -> list[dict]:
    """One row per robot found in both re-scores (`rescore.json` summaries), matched by group
    and label, in the calm summary's order."""
    from evorobo.errors import UserError

    if calm["grid"] != pushed["grid"]:
        raise UserError("push reading: the two re-scores ran on different grids")
    other = {(r["group"], r["label"]): r for r in pushed["robots"]}
    rows = []
    for r in calm["robots"]:
        p = other.get((r["group"], r["label"]))
        if p is None:
            continue
        c, q = float(r["mean"]), float(p["mean"])
        cp, qp = r.get("cell_fitness"), p.get("cell_fitness")
        poses = {}
        if cp is not None and qp is not None and len(cp) == len(qp):
            poses = {"calm_poses": [float(x) for x in cp],
                     "pushed_poses": [float(x) for x in qp],
                     "retained_poses": [b / a if a > 0 else math.nan for a, b in zip(cp, qp)]}
        rows.append({**poses, "group": r["group"], "label": r["label"], "arena": r["arena"],
                     "role": r.get("role"), "body_name": r.get("body_name"), "calm": c,
                     "pushed": q, "drop": c - q,
                     "retained": q / c if c > 0 else math.nan,
                     "calm_worst": float(r["worst"]), "pushed_worst": float(p["worst"])})
    if not rows:
        raise UserError("push reading: no robot is in both re-scores")
    return rows


def groups(rows: list[dict]) -> list[dict]:
    """Per group: calm, pushed, drop and retained share (means with t intervals)."""
    from evorobo_studies.modular.handbuilt.report import fitness_stats

    out: dict[str, list[dict]] = {}
    for r in rows:
        out.setdefault(r["group"], []).append(r)
    res = []
    for g, rs in out.items():
        res.append({"group": g, "arena": rs[0]["arena"], "role": rs[0]["role"],
                    "body_name": rs[0]["body_name"], "robots": len(rs),
                    **{k: fitness_stats([r[k] for r in rs if not math.isnan(r[k])])
                       for k in ("calm", "pushed", "drop", "retained")}})
    return res


def contrasts(rows: list[dict]) -> list[dict]:
    """Per hand-built source (the group name before ": ") and arena: the bodies with legs
    (role "finding") pooled, and each, against the control, on the retained share and on the
    pushed mean."""
    from evorobo.stats.compare import holm
    from evorobo_studies.modular.rescore.report import contrast

    out = []
    built = [r for r in rows if r.get("body_name")]
    for src, arena, ctrl, finds, names in _body_groups(built):
        entry = {"source": src, "arena": arena, "control": ctrl[0]["body_name"],
                 "bodies": names}
        for key in ("retained", "pushed"):
            base = [r[key] for r in ctrl if not math.isnan(r[key])]
            each = [contrast([r[key] for r in finds if r["body_name"] == n
                              and not math.isnan(r[key])], base) for n in names]
            for c, n, p in zip(each, names, holm([c["mann_whitney_p"] for c in each])):
                c.update(body=n, holm_p=float(p))
            entry[key] = {"pooled": contrast([r[key] for r in finds
                                              if not math.isnan(r[key])], base),
                          "each": each}
        out.append(entry)
    return out


def _pose_means(rows: list[dict], key: str) -> np.ndarray:
    """Per pose, the mean of `key`_poses over `rows` (one value a pose when one robot)."""
    return np.nanmean(np.array([r[f"{key}_poses"] for r in rows], float), axis=0)


def paired(a, b) -> dict:
    """a against b pose by pose: mean of the differences with its Student-t 95 % interval and
    Wilcoxon's two-sided signed-rank p (1.0 when every difference is 0); poses where either
    is NaN are left out."""
    from evorobo.stats.compare import wilcoxon
    from evorobo.stats.intervals import mean_t

    d = np.asarray(a, float) - np.asarray(b, float)
    d = d[~np.isnan(d)]
    m, lo, hi = mean_t(d.tolist())
    p = wilcoxon(d)
    return {"n": int(len(d)), "difference": float(m), "ci": [float(lo), float(hi)],
            "method": "paired-t", "wilcoxon_p": p}


def paired_contrasts(rows: list[dict]) -> list[dict]:
    """Per hand-built source and arena: the legged bodies (role "finding") pooled (per pose,
    the mean over the bodies) and each against the control, pose by pose (each body's robots
    averaged per pose), on the retained share and on the pushed fitness; Holm over the bodies
    (the pooled test is the one test of the question, not corrected)."""
    from evorobo.stats.compare import holm

    out = []
    built = [r for r in rows if r.get("body_name") and "calm_poses" in r]
    for src, arena, ctrl, finds, names in _body_groups(built):
        entry = {"source": src, "arena": arena, "control": ctrl[0]["body_name"],
                 "bodies": names, "poses": len(ctrl[0]["calm_poses"])}
        for key in ("retained", "pushed"):
            base = _pose_means(ctrl, key)
            each = [paired(_pose_means([r for r in finds if r["body_name"] == n], key),
                           base) for n in names]
            for c, n, p in zip(each, names, holm([c["wilcoxon_p"] for c in each])):
                c.update(body=n, holm_p=float(p))
            means = np.nanmean([_pose_means([r for r in finds if r["body_name"] == n], key)
                                for n in names], axis=0)
            entry[key] = {"pooled": paired(means, base), "each": each}
        out.append(entry)
    return out


def reading(calm: dict, pushed: dict, push: dict) -> dict:
    """The whole reading: rows, groups, contrasts over runs and pose by pose, with the pushes'
    settings (`push`)."""
    rows = pair(calm, pushed)
    return {"push": push, "grid": calm["grid"], "robots": rows, "groups": groups(rows),
            "contrasts": contrasts(rows), "paired_contrasts": paired_contrasts(rows),
            "cpu_seconds": float(calm.get("cpu_seconds", 0) + pushed.get("cpu_seconds", 0))}


def push_size(p: dict) -> str:
    """"0.4 N s", or with `push_dv` "0.5 m/s (impulse = 0.5 m/s x each robot's mass)"."""
    if p.get("push_dv"):
        return f"{p['push_dv']:g} m/s (impulse = {p['push_dv']:g} m/s x each robot's mass)"
    return f"{p['push_impulse']:g} N s"


def _ci(st: dict) -> str:
    from evorobo_studies.modular.rescore.report import _ci as ci

    return ci(st)


def _body_groups(built: list[dict]):
    """(source, arena, control rows, finding rows, finding bodies) of every source and arena
    that has both a control and a body with the finding."""
    for src in sorted({r["group"].split(": ")[0] for r in built}):
        for arena in ("plane", "stairs"):
            mine = [r for r in built if r["group"].startswith(src + ": ") and r["arena"] == arena]
            ctrl = [r for r in mine if r["role"] == "control"]
            finds = [r for r in mine if r["role"] == "finding"]
            if ctrl and finds:
                yield src, arena, ctrl, finds, sorted({r["body_name"] for r in finds})


def markdown(summary: dict) -> str:
    """The group table and the contrasts as Markdown."""
    p = summary["push"]
    lines = [f"Pushes: one horizontal impulse of {push_size(p)} every "
             f"{p['push_every']:g} s (seed {p.get('push_seed', 0)}), on "
             f"{summary['grid']['poses']} start poses (pose k draws push stream k); "
             "means with Student-t 95 % intervals over robots.", "",
             "| task | group | robots | calm grid mean | pushed grid mean | drop | "
             "retained share |", "|" + "---|" * 7]
    for g in summary["groups"]:
        lines.append(f"| {g['arena']} | {g['group']} | {g['robots']} | {_ci(g['calm'])} | "
                     f"{_ci(g['pushed'])} | {_ci(g['drop'])} | {_ci(g['retained'])} |")
    if summary["contrasts"]:
        lines += ["", "| source | task | bodies against the control | retained share: "
                  "difference [Welch 95 % CI] | Mann-Whitney p (Holm) | pushed mean: "
                  "difference [95 % CI] | p (Holm) |", "|" + "---|" * 7]
        for c in summary["contrasts"]:
            rows = [("with legs, pooled", c["retained"]["pooled"], c["pushed"]["pooled"])]
            rows += list(zip(c["bodies"], c["retained"]["each"], c["pushed"]["each"]))
            for name, a, b in rows:
                lines.append(f"| {c['source']} | {c['arena']} | {name} ({a['n'][0]}) vs "
                             f"{c['control']} ({a['n'][1]}) | {_diff_cell(a)} | "
                             f"{_p_cell(a, 'mann_whitney_p')} | {_diff_cell(b)} | "
                             f"{_p_cell(b, 'mann_whitney_p')} |")
    lines += robot_lines(summary) + paired_lines(summary)
    return "\n".join(lines) + "\n"


def robot_lines(summary: dict) -> list[str]:
    """The hand-built robots one by one, over the start poses (each with its push draw)."""
    from evorobo_studies.modular.handbuilt.report import fitness_stats

    rows = [r for r in summary["robots"] if r.get("body_name") and "calm_poses" in r]
    if not rows:
        return []
    out = ["", "Each hand-built robot over the start poses (pose k with push stream k): means "
           "with Student-t 95 % intervals over poses.", "",
           "| task | robot | poses | calm | pushed | retained share (per pose) | "
           "worst pose, pushed |", "|" + "---|" * 7]
    for r in rows:
        st = {k: fitness_stats([x for x in r[f"{k}_poses"] if not math.isnan(x)])
              for k in ("calm", "pushed", "retained")}
        out.append(f"| {r['arena']} | {r['group']} {r['label']} | {len(r['calm_poses'])} | "
                   f"{_ci(st['calm'])} | {_ci(st['pushed'])} | {_ci(st['retained'])} | "
                   f"{min(r['pushed_poses']):.2f} |")
    return out


def paired_lines(summary: dict) -> list[str]:
    """The pose-by-pose contrasts (`paired_contrasts`) as Markdown lines."""

    pcs = summary.get("paired_contrasts") or []
    if not pcs:
        return []
    out = ["", "Each legged body against the control pose by pose (the same start pose and "
           "push draw for both; the units are the poses, the robots fixed): mean difference "
           "[paired Student-t 95 % CI], Wilcoxon signed-rank p (Holm over the bodies).", "",
           "| source | task | body vs control | poses | retained share: difference | "
           "p (Holm) | pushed fitness: difference | p (Holm) |", "|" + "---|" * 8]
    for c in pcs:
        rows = [("with legs, pooled", c["retained"]["pooled"], c["pushed"]["pooled"])]
        rows += [(a["body"], a, b) for a, b in zip(c["retained"]["each"], c["pushed"]["each"])]
        for name, a, b in rows:
            out.append(f"| {c['source']} | {c['arena']} | {name} vs {c['control']} | "
                       f"{a['n']} | {_diff_cell(a)} | {_p_cell(a, 'wilcoxon_p')} | "
                       f"{_diff_cell(b)} | {_p_cell(b, 'wilcoxon_p')} |")
    return out


def _diff_cell(m: dict) -> str:
    from evorobo_studies.modular.rescore.report import _f

    lo, hi = m["ci"]
    return f"{_f(m['difference'])} [{_f(lo)}, {_f(hi)}]"


def _p_cell(m: dict, test: str) -> str:
    """The test's p, Holm's adjusted p beside it where there is one."""
    from evorobo_studies.modular.rescore.report import _p

    h = m.get("holm_p")
    return _p(m[test]) + ("" if h is None else f" ({_p(h)})")


def figure(summary: dict, path) -> None:
    """Each robot's calm and pushed grid means, by group (lines join a robot's two)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from evorobo.stats.plots import save_png

    gs = summary["groups"]
    fig, ax = plt.subplots(figsize=(max(6.0, 0.9 * len(gs) + 2), 4.4))
    for k, g in enumerate(gs):
        rs = [r for r in summary["robots"] if r["group"] == g["group"]]
        x = k + np.linspace(-0.2, 0.2, max(len(rs), 1))[:len(rs)]
        for xi, r in zip(x, rs):
            ax.plot([xi - 0.04, xi + 0.04], [r["calm"], r["pushed"]], color="#9a9a9a", lw=0.8)
        ax.scatter(x - 0.04, [r["calm"] for r in rs], s=14, color="#1f4e8c",
                   label="still floor" if k == 0 else None)
        ax.scatter(x + 0.04, [r["pushed"] for r in rs], s=14, marker="v", color="#c2571a",
                   label="pushed" if k == 0 else None)
    ax.set_xticks(range(len(gs)))
    ax.set_xticklabels([g["group"].replace(": ", ":\n") for g in gs], fontsize=6, rotation=30,
                       ha="right")
    p = summary["push"]
    ax.set_ylabel("grid mean fitness")
    ax.set_title(f"pushes of {push_size(p)} every {p['push_every']:g} s: each "
                 "robot on a still floor and pushed", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    save_png(fig, path)
