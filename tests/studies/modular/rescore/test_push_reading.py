"""The push reading (`evorobo_studies.modular.rescore.push_reading`,
`tools/modular_push_reading.py`): the same robots on a still floor and pushed, paired robot by
robot; the legs against the leg-less control on what they keep."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

from evorobo.errors import UserError
from evorobo.stats.compare import mann_whitney
from evorobo_studies.modular.handbuilt.analysis import STORED
from evorobo_studies.modular.rescore import push_reading as pr

ROOT = Path(__file__).resolve().parents[4]
spec = importlib.util.spec_from_file_location("modular_push_reading",
                                              ROOT / "tools" / "modular_push_reading.py")
tool = importlib.util.module_from_spec(spec)
spec.loader.exec_module(tool)

GRID = {"steps": [0.002], "frictions": [1.0], "poses": 2}


def _robot(group, label, role, body, mean, worst=0.0):
    return {"group": group, "label": label, "arena": "plane", "role": role,
            "body_name": body, "mean": mean, "worst": worst}


def _summaries():
    calm, pushed = [], []
    values = {"axle": ([1.0, 1.2, 1.4], [0.5, 0.66, 0.63]),
              "leg": ([1.0, 1.0, 2.0], [0.9, 0.8, 1.8])}
    for body, (c, p) in values.items():
        role = "control" if body == "axle" else "finding"
        for k, (a, b) in enumerate(zip(c, p)):
            calm.append(_robot(f"hb: {body}", f"run {k}", role, body, a))
            pushed.append(_robot(f"hb: {body}", f"run {k}", role, body, b))
    calm.append(_robot("evolved", "run 0", "evolved", None, 0.0))  # no share of nothing
    pushed.append(_robot("evolved", "run 0", "evolved", None, 0.0))
    pushed.append(_robot("evolved", "run 9", "evolved", None, 1.0))  # not in calm: left out
    return {"grid": GRID, "robots": calm}, {"grid": GRID, "robots": pushed}


def test_robots_are_paired_and_the_legs_compared_with_the_control_on_what_they_keep():
    calm, pushed = _summaries()
    s = pr.reading(calm, pushed, {"push_every": 2.0, "push_impulse": 0.4})
    assert len(s["robots"]) == 7
    leg = [r for r in s["robots"] if r["body_name"] == "leg"]
    assert [r["retained"] for r in leg] == pytest.approx([0.9, 0.8, 0.9])
    assert [r["drop"] for r in leg] == pytest.approx([0.1, 0.2, 0.2])
    evolved = [r for r in s["robots"] if r["group"] == "evolved"]
    assert np.isnan(evolved[0]["retained"])
    g = {x["group"]: x for x in s["groups"]}
    assert g["hb: axle"]["retained"]["mean"] == pytest.approx(0.5)
    assert g["evolved"]["retained"]["n"] == 0
    (c,) = s["contrasts"]
    assert c["control"] == "axle" and c["bodies"] == ["leg"]
    m = c["retained"]["pooled"]
    assert m["difference"] == pytest.approx(np.mean([0.9, 0.8, 0.9]) - 0.5)
    assert m["mann_whitney_p"] == pytest.approx(mann_whitney([0.9, 0.8, 0.9], [0.5, 0.55, 0.45]))
    d = np.mean([0.9, 0.8, 1.8]) - np.mean([0.5, 0.66, 0.63])
    assert c["pushed"]["each"][0]["difference"] == pytest.approx(d)
    text = pr.markdown(s)
    assert "with legs, pooled (3) vs axle (3)" in text and "0.4 N s every 2 s" in text


def test_different_grids_or_no_common_robot_are_refused():
    calm, pushed = _summaries()
    with pytest.raises(UserError, match="different grids"):
        pr.pair(calm, dict(pushed, grid=dict(GRID, poses=3)))
    with pytest.raises(UserError, match="no robot is in both"):
        pr.pair(calm, dict(pushed, robots=[]))


@pytest.fixture
def two_bodies(tmp_path):
    s = json.loads(STORED.read_text())
    s["bodies"] = {k: v for k, v in s["bodies"].items() if k in ("plane-axle", "plane-leg1")}
    path = tmp_path / "two.json"
    path.write_text(json.dumps(s))
    return path


def test_the_tool_scores_each_robot_with_the_drawn_pushes_and_resumes(two_bodies, tmp_path,
                                                                     monkeypatch, capsys):
    import dataclasses

    from evorobo.tasks.modular.body import Body
    from evorobo.tasks.modular.sim import run_episode
    from evorobo.tasks.modular.task import TaskConfig
    from evorobo_studies.modular.rescore import analysis as rescore

    out = tmp_path / "out"
    args = ["--summary", str(two_bodies), "--every", "2", "--impulse", "0.4", "--poses", "1",
            "--out", str(out)]
    assert tool.main(args) == 0
    s = json.loads((out / "push-reading.json").read_text())
    assert (out / "push-reading-plane.png").stat().st_size > 0
    stored = json.loads(two_bodies.read_text())
    for r in s["robots"]:  # pose 0: the task's own start, with the pushes of stream 0
        b = stored["bodies"][r["body_name"]]
        task = TaskConfig(**stored["arenas"]["plane"]["task"])
        body = Body.from_json(b["best_body"])
        calm = run_episode(body, task.spec, task.episode).fitness
        ep = dataclasses.replace(task.episode, push_every=2.0, push_impulse=0.4)
        assert ep.pushes
        assert r["calm"] == calm
        assert r["pushed"] == run_episode(body, task.spec, ep).fitness != calm
    # a second command reads every robot back: nothing is simulated again
    monkeypatch.setattr(rescore, "rescore_robot", lambda *a: pytest.fail("simulated again"))
    assert tool.main(args) == 0
    assert json.loads((out / "push-reading.json").read_text())["robots"] == s["robots"]


def test_with_dv_each_robot_is_pushed_by_dv_times_its_mass(two_bodies, tmp_path):
    """--dv: the same change of velocity for every robot, so the heavier legged body is not
    pushed less than the axle."""
    import dataclasses

    from evorobo.tasks.modular.body import Body
    from evorobo.tasks.modular.sim import prepare, run_episode
    from evorobo.tasks.modular.task import TaskConfig

    out = tmp_path / "out"
    args = ["--summary", str(two_bodies), "--every", "2", "--dv", "0.5", "--poses", "1",
            "--out", str(out)]
    assert tool.main(args) == 0
    s = json.loads((out / "push-reading.json").read_text())
    assert s["push"]["push_dv"] == 0.5 and s["push"]["push_impulse"] is None
    stored = json.loads(two_bodies.read_text())
    impulses = []
    for r in s["robots"]:
        b = stored["bodies"][r["body_name"]]
        task = TaskConfig(**stored["arenas"]["plane"]["task"])
        body = Body.from_json(b["best_body"])
        model = prepare(body, task.spec, task.episode)[0]
        impulse = 0.5 * float(model.body_subtreemass[1])  # dv x the simulated mass
        ep = dataclasses.replace(task.episode, push_every=2.0, push_impulse=impulse)
        assert r["pushed"] == pytest.approx(run_episode(body, task.spec, ep).fitness, abs=1e-12)
        impulses.append(impulse)
    assert impulses[0] != impulses[1]  # 5 and 6 modules
    assert "0.5 m/s (impulse = 0.5 m/s x each robot's mass)" in (out / "push-reading.md"
                                                                  ).read_text()


@pytest.mark.parametrize("extra,words", [
    (["--impulse", "0"], "must be > 0"),
    (["--impulse", "0.4", "--poses", "0"], "robust_poses: must be >= 1"),
    (["--impulse", "0.4", "--dv", "0.5"], "give one of --impulse, --dv"),
    ([], "give one of --impulse, --dv"),
    (["--dv", "200"], "over the task's 100"),
])
def test_bad_input_is_one_line_and_writes_nothing(two_bodies, tmp_path, capsys, extra, words):
    out = tmp_path / "out"
    args = ["--summary", str(two_bodies), "--every", "2", "--out", str(out)]
    assert tool.main(args + extra) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and words in err[0]
    assert not out.exists()


def test_one_robot_a_body_is_compared_with_the_control_pose_by_pose():
    """With one robot a body the units are the poses: pose k is the same start and the same
    pushes for every robot, so the differences are taken pose by pose."""
    from scipy import stats

    grid = {"steps": [0.002], "frictions": [1.0], "poses": 4}
    calm_c, push_c = [1.0, 2.0, 1.0, 2.0], [0.5, 1.0, 0.6, 1.2]  # control keeps 0.5, 0.5, 0.6, 0.6
    calm_l, push_l = [1.0, 1.0, 2.0, 2.0], [0.9, 0.7, 1.6, 1.8]  # legs keep 0.9, 0.7, 0.8, 0.9
    calm_s, push_s = [1.0, 1.0, 1.0, 1.0], [0.5, 0.5, 0.6, 0.6]  # the control's share exactly

    def robot(body, role, cells):
        return dict(_robot(f"hb: {body}", "run 0 (best)", role, body, float(np.mean(cells))),
                    cell_fitness=cells)

    calm = {"grid": grid, "robots": [robot("axle", "control", calm_c),
                                     robot("leg", "finding", calm_l),
                                     robot("same", "finding", calm_s),
                                     _robot("evolved", "run 0", "evolved", None, 1.0)]}
    pushed = {"grid": grid, "robots": [robot("axle", "control", push_c),
                                       robot("leg", "finding", push_l),
                                       robot("same", "finding", push_s),
                                       _robot("evolved", "run 0", "evolved", None, 0.5)]}
    s = pr.reading(calm, pushed, {"push_every": 2.0, "push_impulse": 0.4})
    (c,) = s["paired_contrasts"]
    assert c["control"] == "axle" and c["bodies"] == ["leg", "same"] and c["poses"] == 4
    leg, same = c["retained"]["each"]
    d = np.array([0.9, 0.7, 0.8, 0.9]) - np.array([0.5, 0.5, 0.6, 0.6])
    assert leg["body"] == "leg" and leg["n"] == 4
    assert leg["difference"] == pytest.approx(d.mean())
    half = stats.t.ppf(0.975, 3) * d.std(ddof=1) / 2
    assert leg["ci"] == pytest.approx([d.mean() - half, d.mean() + half])
    assert leg["wilcoxon_p"] == pytest.approx(stats.wilcoxon(d).pvalue)
    assert same["difference"] == pytest.approx(0.0, abs=1e-12) and same["wilcoxon_p"] == 1.0
    ps = sorted([leg["wilcoxon_p"], same["wilcoxon_p"]])
    assert leg["holm_p"] == pytest.approx(min(1.0, 2 * ps[0]))
    pooled = c["retained"]["pooled"]  # per pose the mean of the two legged bodies' shares
    dp = (np.array([0.9, 0.7, 0.8, 0.9]) + np.array([0.5, 0.5, 0.6, 0.6])) / 2 - np.array(
        [0.5, 0.5, 0.6, 0.6])
    assert pooled["difference"] == pytest.approx(dp.mean()) and "holm_p" not in pooled
    assert pooled["wilcoxon_p"] == pytest.approx(stats.wilcoxon(dp).pvalue)
    pushed_leg = c["pushed"]["each"][0]
    assert pushed_leg["difference"] == pytest.approx(np.mean(np.subtract(push_l, push_c)))
    # the runs-as-units contrast has one robot a side: no interval
    assert np.isnan(s["contrasts"][0]["retained"]["pooled"]["ci"][0])
    text = pr.markdown(s)
    assert "| hb | plane | leg vs axle | 4 |" in text
    assert "| hb | plane | with legs, pooled vs axle | 4 |" in text
    assert "hb: leg run 0 (best) | 4 |" in text


def test_without_the_cells_there_is_no_pose_by_pose_reading():
    calm, pushed = _summaries()
    s = pr.reading(calm, pushed, {"push_every": 2.0, "push_impulse": 0.4})
    assert s["paired_contrasts"] == [] and "pose by pose" not in pr.markdown(s)
