"""The robust fitness (`[task] robust`): a robot's robust score is the mean of its perturbed
episodes run one by one; off by default, today's configs, hashes and results are unchanged;
bad sets are one-line errors with nothing written."""

import dataclasses
import hashlib
import json

import mujoco
import numpy as np
import pytest
from mujoco import rollout

from evorobo.cli import main
from evorobo.errors import UserError
from evorobo.runs.encoding import config_hash
from evorobo.tasks import resolve
from evorobo.tasks.modular.mjcf import compile_model, model_xml
from evorobo.tasks.modular.robust import RobustSet, run_cells, run_robust
from evorobo.tasks.modular.sim import STATE_SPEC, prepare, run_episode, score
from evorobo.tasks.modular.task import TaskConfig
from evorobo_studies.modular import raw_config
from tests.tasks.modular.modular_helpers import random_body

SHORT = {"duration": 1.0, "settle": 0.2}


def short_task(arena="plane", **kw):
    return TaskConfig(arena=arena, max_modules=8, **SHORT, **kw)


@pytest.mark.parametrize("arena,design,poses", [("plane", "full", 2), ("stairs", "full", 2),
                                                ("plane", "latin", 3)])
def test_robust_score_is_the_mean_of_single_episodes(arena, design, poses):
    task = short_task(arena, robust=True, robust_poses=poses, robust_design=design)
    rset = task.robust_set
    for seed in range(2):
        body = random_body(np.random.default_rng(seed))
        out = run_robust(body, task.spec, task.episode, rset)
        singles = []
        for cell, spec, ep in rset.episodes(task.spec, task.episode):
            # one by one, from the cell's own values: a fresh spec and episode
            assert spec == dataclasses.replace(task.spec, friction=cell.friction)
            assert ep.timestep == cell.step
            singles.append(run_episode(body, spec, ep).fitness)
        assert out.cells == tuple(singles)
        assert out.fitness == float(np.mean(singles))
        assert out.worst == min(singles)
    n = {"full": 3 * 3 * poses, "latin": 3}[design]
    assert len(rset.cells()) == n


def test_cells_and_poses():
    rset = RobustSet(poses=3)
    poses = rset.pose_list()
    assert poses[0] == (0.0, 0.0, 0.0)  # the task's own start pose
    for dx, dy, yaw in poses[1:]:
        assert abs(dx) <= 0.01 and abs(dy) <= 0.01 and abs(yaw) <= np.deg2rad(10.0)
        assert (dx, dy, yaw) != (0.0, 0.0, 0.0)
    assert RobustSet(poses=3, seed=1).pose_list() != poses  # drawn from the seed
    assert RobustSet(poses=3).pose_list() == poses
    latin = RobustSet(design="latin", poses=3).cells()
    assert [(c.step, c.friction, c.pose) for c in latin] == [
        (0.001, 0.8, 0), (0.002, 1.0, 1), (0.004, 1.2, 2)]
    full = RobustSet(poses=1).cells()
    assert len({(c.step, c.friction) for c in full}) == 9


def test_a_turned_start_pose_turns_the_body_about_its_centre():
    body = random_body(np.random.default_rng(4))
    task = short_task()
    ep = dataclasses.replace(task.episode, yaw=0.3)
    model, data, _, _ = prepare(body, task.spec, ep)
    straight, sdata, _, _ = prepare(body, task.spec, task.episode)
    ids = [model.body(f"m{i}").id for i in range(body.n_modules)]
    a, b = sdata.xpos[ids], data.xpos[ids]
    ca = (a.min(0) + a.max(0)) / 2
    c, s = np.cos(0.3), np.sin(0.3)
    turned = (a[:, :2] - ca[:2]) @ np.array([[c, s], [-s, c]]) + ca[:2]
    np.testing.assert_allclose(b[:, :2], turned, atol=1e-12)
    np.testing.assert_allclose(b[:, 2], a[:, 2], atol=1e-12)


def test_defaults_unchanged_bit_for_bit():
    # configs and hashes of the study as on main before the robust fitness
    golden = {("plane", False): "fbcf7c16bd59882fdb3e43fc7178c0690a943c9a91f047d4f8e6e44aefac4a37",
              ("stairs", False): "abdb2503152b126f1d17bc7a6c8d24cebb7e0ff0220ee90213da6ebdbbcb9265",
              ("plane", True): "0d311c47f21969e3d326e1daaa37be1f905593dc49d44e3079eda605bfa6e772",
              ("stairs", True): "1bc7fcc317525b185d2ecc88b00b9281849d4a08478dae74a7a8311c3547be32"}
    for (arena, quick), h in golden.items():
        cfg = resolve.resolve_config(raw_config(arena, quick, 20, 2026))
        assert config_hash(cfg) == h
        assert not any(k.startswith(("robust", "push")) for k in cfg["task"])
    # the model text and the episode as the code before them made it: no turn, no forces
    body = random_body(np.random.default_rng(2))
    xml_sha = {"plane": "33d904733b27fdce35774113865d9a6a70cacea407b25974140432e3e77c9574",
               "stairs": "c59c27c9cb321666bec6caa963d72a4d03b3aef4c784e2c7444a7227b11848e7"}
    for arena in ("plane", "stairs"):
        task = short_task(arena)
        xml = model_xml(body, task.spec, task.episode.stairs if arena == "stairs" else None,
                        task.timestep)
        assert hashlib.sha256(xml.encode()).hexdigest() == xml_sha[arena]  # as on main
        model = compile_model(body, task.spec, task.episode.stairs if arena == "stairs" else None,
                              task.timestep)
        data = mujoco.MjData(model)
        mujoco.mj_forward(model, data)
        state = np.empty(mujoco.mj_stateSize(model, STATE_SPEC))
        mujoco.mj_getState(model, data, state, STATE_SPEC)
        _, _, _, ctrl = prepare(body, task.spec, task.episode)
        _, sens = rollout.rollout(model, data, state, ctrl[None], nstep=task.episode.nstep)
        old = score(sens[0], task.episode)
        new = run_episode(body, task.spec, task.episode)
        assert dataclasses.astuple(old) == dataclasses.astuple(new)
        assert new.worst is None and new.cells is None


def test_robust_evaluator_and_workers_agree():
    """The robust fitness through the task's Problem: the mean of the cells, `worst` among the
    extras, and the same scores whether a generation is scored whole or in chunks."""
    from evorobo.evolve.evaluation import _chunked

    raw = {"experiment": {"name": "tiny-robust", "seed": 7},
           "task": {"kind": "modular", "arena": "plane", "duration": 0.6, "settle": 0.2,
                    "max_modules": 5, "robust": True, "robust_poses": 2},
           "genome": {"kind": "messy"},
           "evolution": {"population": 6, "generations": 2, "tournament_size": 2}}
    cfg = resolve.resolve_config(raw)
    assert cfg["task"]["robust"] is True and cfg["task"]["robust_poses"] == 2
    problem = resolve.build_problem(cfg)
    _, task = resolve.task_config(cfg)
    pop = problem.space.init_population(5, np.random.default_rng(1))
    fit, _, extra = problem.evaluate_full(pop, 0, 0)
    for i in range(5):
        body = problem.develop(pop, i)
        _, outs = run_cells(body, task.spec, task.episode, task.robust_set)
        assert fit[i] == float(np.mean([o.fitness for o in outs]))
        assert extra["worst"][i] == min(o.fitness for o in outs)

    class Inline:  # chunks scored here, one Problem each, as helper processes score them
        pieces = 3

        def map(self, pops, generation, seed, indices):
            return [resolve.build_problem(cfg).evaluate_full(p, generation, seed)
                    for p in pops]

    resolve._PROBLEMS.clear()
    f2, _, e2 = _chunked(problem, pop, 0, 0, Inline())
    np.testing.assert_array_equal(f2, fit)
    np.testing.assert_array_equal(e2["worst"], extra["worst"])


@pytest.mark.parametrize("key,value,words", [
    ("robust_steps", "[]", "robust_steps: the list is empty"),
    ("robust_frictions", "[]", "robust_frictions: the list is empty"),
    ("robust_steps", "[0.003]", "does not divide"),
    ("robust_frictions", "[0.8, 0.0]", "friction must be > 0"),
    ("robust_frictions", "[-1.0]", "friction must be > 0"),
    ("robust_poses", "0", "robust_poses: must be >= 1"),
])
def test_bad_robust_sets_are_one_line_errors(key, value, words, tmp_path, capsys):
    raw = raw_config("plane", True, 1, 1)
    raw["task"]["robust"] = True
    raw["task"][key] = json.loads(value)
    with pytest.raises(UserError, match=words):
        resolve.resolve_config(raw)
    db = tmp_path / "x.db"
    code = main(["study", "modular", "--quick", "--task", "plane", "--db", str(db),
                 "--set", "task.robust=true", "--set", f"task.{key}={value}"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and err[0].startswith("evorobo: error:")
    assert words in err[0]
    assert list(tmp_path.iterdir()) == []  # nothing written


def test_latin_needs_matching_lists():
    with pytest.raises(UserError, match="latin needs as many"):
        short_task(robust=True, robust_design="latin", robust_frictions=(1.0,)).validate()


@pytest.mark.timeout(300)
def test_robust_runs_same_on_two_evaluation_workers(tmp_path):
    """A robust experiment scored on 2 evaluation workers (the local pool of helper processes)
    stores what it stores on 1."""
    from evorobo.runs.batch import run_experiment
    from tests.runs.helpers import assert_same_results

    raw = {"experiment": {"name": "robust-pool", "seed": 3, "runs": 1},
           "task": {"kind": "modular", "arena": "stairs", "duration": 0.6, "settle": 0.2,
                    "max_modules": 5, "robust": True, "robust_design": "latin"},
           "genome": {"kind": "gp"},
           "evolution": {"population": 8, "generations": 2, "tournament_size": 2}}
    run_experiment(resolve.resolve_config(raw), tmp_path / "one.db", quiet=True)
    raw["experiment"]["eval_workers"] = 2
    run_experiment(resolve.resolve_config(raw), tmp_path / "two.db", quiet=True)
    assert_same_results(tmp_path / "one.db", tmp_path / "two.db")
