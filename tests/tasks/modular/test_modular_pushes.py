"""Pushes during an episode (`[task] push_every`, `push_impulse`): drawn from the seed, and each
impulse lands on the drawn module at the drawn step with the drawn size and direction."""

import dataclasses

import mujoco
import numpy as np
import pytest
from mujoco import rollout

from evorobo.errors import UserError
from evorobo.tasks import resolve
from evorobo.tasks.modular.body import RIGID, BodyBuilder, ModuleSpec
from evorobo.tasks.modular.pushes import draw
from evorobo.tasks.modular.sim import (
    Episode,
    applied,
    prepare,
    rollout_inputs,
    run_episode,
    run_episode_loop,
    step_loop,
)
from evorobo_studies.modular import raw_config
from tests.tasks.modular.modular_helpers import random_body


def test_the_draw_is_seeded_and_one_push_an_interval():
    a = draw(2.0, 0.1, seed=3, stream=0, start=1.0, end=10.0)
    assert a == draw(2.0, 0.1, seed=3, stream=0, start=1.0, end=10.0)
    assert a != draw(2.0, 0.1, seed=4, stream=0, start=1.0, end=10.0)
    assert a != draw(2.0, 0.1, seed=3, stream=1, start=1.0, end=10.0)
    assert 4 <= len(a) <= 5  # intervals [1, 3), [3, 5), [5, 7), [7, 9), [9, 11) cut at 10
    for j, p in enumerate(a):
        assert 1.0 + 2.0 * j <= p.time < min(3.0 + 2.0 * j, 10.0)
        assert 0 <= p.angle < 2 * np.pi and 0 <= p.share < 1 and p.impulse == 0.1
    assert draw(0.0, 0.1, 3, 0, 1.0, 10.0) == () and draw(2.0, 0.0, 3, 0, 1.0, 10.0) == ()


def _rigid_l():
    b = BodyBuilder(4)
    b.attach(0, 0, RIGID)  # +x
    b.attach(1, 0, RIGID)
    b.attach(0, 2, RIGID)  # +y
    return b.build(1.0)


def test_each_impulse_lands_where_and_when_it_is_drawn():
    """A rigid body floating without gravity or contact: nothing moves until the drawn step;
    then its linear momentum is the impulse, in the drawn direction, and its angular momentum
    about the centre of mass is r x J with r the drawn module's offset from the centre (to
    0.1 % of the impulse: the free joint's discrete step integrates the root, not the centre of
    mass, so a turning body's momentum drifts by its turn in one step)."""
    body = _rigid_l()
    spec = ModuleSpec()
    ep = Episode(duration=1.0, settle=0.1, shift=(0.0, 0.0, 1.0), push_every=0.4,
                 push_impulse=0.002, push_seed=5)
    pushes = ep.pushes
    assert len(pushes) >= 2
    model, data, _, ctrl = prepare(body, spec, ep)
    model.opt.gravity[:] = 0.0
    xfrc = applied(model, body, ep)
    mass = float(model.body_subtreemass[1])
    drawn = {p.step(ep.timestep): p for p in pushes}
    lin = np.zeros(3)
    ang = np.zeros(3)
    for k in range(ep.nstep):
        p = drawn.get(k)
        if p is not None:
            m = model.body(f"m{p.module(body.n_modules)}").id
            rows = np.flatnonzero(np.abs(xfrc[k]) > 0)
            assert set(rows) <= {6 * m, 6 * m + 1}  # on that module, horizontal
            mujoco.mj_forward(model, data)  # positions of this step (mj_step's own start)
            centre = data.subtree_com[1].copy()
            J = p.impulse * np.array([np.cos(p.angle), np.sin(p.angle), 0.0])
            lin = lin + J
            ang = ang + np.cross(data.xipos[m] - centre, J)
        else:
            assert not np.any(xfrc[k])
        step_loop(model, data, ctrl, xfrc, k)
        mujoco.mj_forward(model, data)  # velocities after the step
        mujoco.mj_subtreeVel(model, data)
        if not lin.any():  # before the first push: nothing moves at all
            assert not data.qvel.any()
            continue
        tol = 1e-3 * ep.push_impulse
        np.testing.assert_allclose(data.subtree_linvel[1] * mass, lin, rtol=0, atol=tol)
        np.testing.assert_allclose(data.subtree_angmom[1], ang, rtol=0, atol=tol * 0.05)


def test_pushed_rollout_matches_the_loop_bit_for_bit_and_pushes_change_the_episode():
    body = random_body(np.random.default_rng(1))
    spec = ModuleSpec()
    ep = Episode(duration=1.5, settle=0.2, push_every=0.5, push_impulse=0.05, push_seed=2)
    a = run_episode(body, spec, ep, keep_com=True)
    b = run_episode_loop(body, spec, ep, keep_com=True)
    np.testing.assert_array_equal(a.com, b.com)
    calm = run_episode(body, spec, dataclasses.replace(ep, push_every=0.0), keep_com=True)
    k = min(p.step(ep.timestep) for p in ep.pushes)
    np.testing.assert_array_equal(a.com[:k], calm.com[:k])  # the same until the first push
    assert not np.array_equal(a.com[k + 1:], calm.com[k + 1:])
    model, data, state, ctrl = prepare(body, spec, ep)
    inputs, cspec = rollout_inputs(ctrl, applied(model, body, ep))
    assert inputs.shape == (ep.nstep, model.nu + 6 * model.nbody)
    _, sens = rollout.rollout(model, data, state, inputs[None], control_spec=cspec)
    np.testing.assert_array_equal(sens[0][:, :3], a.com)


def test_push_keys():
    raw = raw_config("plane", True, 1, 1)
    raw["task"].update(push_every=2.0, push_impulse=0.1, push_seed=4)
    cfg = resolve.resolve_config(raw)
    _, task = resolve.task_config(cfg)
    assert task.episode.pushes == draw(2.0, 0.1, 4, 0, task.settle, task.duration)
    raw["task"].pop("push_impulse")
    with pytest.raises(UserError, match="push_impulse"):
        resolve.resolve_config(raw)
