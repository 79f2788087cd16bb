"""The hand-built bodies: they develop into the intended bodies, in every form they are kept in,
and the rest-pose detectors read the shapes they were built to have."""

import json

import numpy as np
import pytest

from evorobo.errors import UserError
from evorobo.tasks.modular import encode_gp, encode_messy
from evorobo.tasks.modular import handbuilt as hb
from evorobo.tasks.modular.body import check_body
from evorobo_studies.modular.analysis.shape import limbs, perpendicular_legs, rear_support, trunk

CAPS = {"plane": 8, "stairs": 12}  # the study's module caps
BODIES = hb.load()


def test_the_data_file_holds_three_finding_bodies_and_a_control_per_task():
    for task in ("plane", "stairs"):
        finding = [b for b in BODIES if b.task == task and b.role == "finding"]
        control = [b for b in BODIES if b.task == task and b.role == "control"]
        assert len(finding) >= 3 and len(control) >= 1
        for b in finding:  # each is its control plus the legs or the support
            base = next(c for c in control if c.name == b.base)
            assert b.modules[:len(base.modules)] == base.modules
            assert b.cells[:len(base.cells)] == base.cells
            assert len(b.cells) > len(base.cells)
    assert len({b.name for b in BODIES}) == len(BODIES)


@pytest.mark.parametrize("h", BODIES, ids=lambda h: h.name)
def test_each_body_develops_into_its_cells_within_the_cap(h):
    body = h.body()
    check_body(body)
    assert [tuple(c) for c in body.cells.tolist()] == list(h.cells)
    assert body.n_modules <= CAPS[h.task]
    assert len(body.joints) == sum(j != "rigid" for _, _, j in h.modules)


@pytest.mark.parametrize("h", BODIES, ids=lambda h: h.name)
def test_the_messy_ga_develops_the_same_body(h):
    body = h.body()
    v = hb.messy_values(body, CAPS[h.task], 0.5, (0.25, 1.0))
    got = encode_messy.decode(v, CAPS[h.task], 0.5, (0.25, 1.0))
    assert got.structure_hash() == body.structure_hash()


@pytest.mark.parametrize("h", [h for h in BODIES if h.task == "stairs"], ids=lambda h: h.name)
def test_the_stairs_bodies_gp_trees_develop_the_same_body(h):
    assert h.gp
    code = encode_gp.MODULAR_PSET.parse(h.gp)
    got = encode_gp.decode(code, CAPS["stairs"])
    assert got.structure_hash() == h.body().structure_hash()
    assert encode_gp.MODULAR_PSET.depth(code) <= 10  # within the study's depth limit


@pytest.mark.parametrize("h", BODIES, ids=lambda h: h.name)
def test_the_rest_pose_detectors_read_the_intended_shape(h):
    body = h.body()
    if h.task == "plane":  # legs perpendicular to the axle's axis (y); the axle is the trunk
        axle = [i for i, c in enumerate(h.cells) if c[0] == 0 and c[2] == 0]
        assert sorted(trunk(body)) == axle
        assert len(limbs(body)) == h.legs
        assert perpendicular_legs(body, np.array([0.0, 1.0, 0.0]))[0] == h.legs
        assert perpendicular_legs(body, np.array([1.0, 0.0, 0.0]))[0] < max(h.legs, 1)
        if h.reading == "yaw":  # made to turn on the spot: legs perpendicular to the vertical
            assert perpendicular_legs(body, np.array([0.0, 0.0, 1.0]))[0] == h.legs
    else:
        assert rear_support(body)[1] == h.shape


def test_a_controlled_robot_is_a_complete_messy_genome_the_task_scores_the_same():
    from evorobo.tasks.modular.sim import run_episode
    from evorobo.tasks.modular.task import TaskConfig
    from evorobo.tasks.resolve import build_problem, resolve_config

    task = {"kind": "modular", "arena": "stairs", "max_modules": 12, "duration": 1.0,
            "settle": 0.2}
    (h,) = hb.by_name(["stairs-hook"])
    ctl = hb.Controlled(h.body(), 12, 0.5, (0.25, 1.0))
    assert ctl.n == hb.n_params(h.body()) == 3 * 9 + 1
    x = np.random.default_rng(3).random(ctl.n)
    robot = ctl.body(x)
    assert robot.structure_hash() == h.body().structure_hash()
    j = robot.joints
    assert np.allclose(robot.amplitude[j], x[0:27:3])
    assert np.allclose(robot.phase[j], 2 * np.pi * x[1:27:3])
    assert np.allclose(robot.offset[j], 0.5 * (2 * x[2:27:3] - 1))
    assert np.isclose(robot.frequency, 0.25 + 0.75 * x[-1])
    cfg = resolve_config({"experiment": {"name": "t", "seed": 1}, "task": task,
                          "genome": {"kind": "messy"},
                          "evolution": {"population": 4, "generations": 1,
                                        "tournament_size": 2}})
    problem = build_problem(cfg)
    pop = problem.space.from_json(json.loads(json.dumps(ctl.genome(x))))
    fit, _ = problem.evaluate_batch(pop, 0, 0)
    tc = TaskConfig(**{k: v for k, v in cfg["task"].items() if k != "kind"})
    assert fit[0] == run_episode(robot, tc.spec, tc.episode).fitness
    with pytest.raises(ValueError, match="controller values"):
        ctl.body(x[:-1])


def test_bad_data_and_unknown_names_are_one_line_errors(tmp_path):
    with pytest.raises(UserError, match="no hand-built body 'nope'"):
        hb.by_name(["nope"])
    bad = tmp_path / "b.json"
    bad.write_text(json.dumps({"bodies": [{"name": "x", "task": "plane", "role": "finding",
                                           "base": "x", "description": "", "shape": "none",
                                           "modules": [[0, "+w", "y"]], "cells": []}]}))
    with pytest.raises(UserError, match="hand-built body 'x'"):
        hb.load(bad)
    bad.write_text("{")
    with pytest.raises(UserError, match="cannot read"):
        hb.load(bad)
    with pytest.raises(ValueError, match="do not fit"):
        hb.messy_values(hb.by_name(["plane-spokes"])[0].body(), 4, 0.5, (0.25, 1.0))
