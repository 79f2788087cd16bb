"""The Gymnasium environment: Gymnasium's own checker passes, it is registered, seeded episodes
repeat exactly, the time limit is a truncation, rendering draws the arena, and a table policy
reproduces the kernel's fitness."""

import numpy as np
import pytest

from evorobo.tasks.pursuit import sim
from evorobo.tasks.pursuit.genome import parse_tree, table_of

gym = pytest.importorskip("gymnasium")

MORPH = [25, 47, 20, 18, 7, -6]


@pytest.mark.parametrize("model", [{}, {"target": "heading-walk", "sensor_axis": "heading"}])
def test_env_with_table_policy_matches_kernel_fitness(model):
    from evorobo.tasks.pursuit.gym_env import PursuitEnv

    table = table_of(parse_tree("(if L (if R TURN_L MOVE_F) (if (not R) TURN_R MOVE_B))"))
    env = PursuitEnv("B", morph=MORPH, seed=31, **model)
    assert env.observation_space.shape == (2,) and env.action_space.n == 5
    obs, info = env.reset()
    total, steps, term, trunc = 0.0, 0, False, False
    while not (term or trunc):
        obs, r, term, trunc, _ = env.step(table[2 * int(obs[0]) + int(obs[1])])
        total += r
        steps += 1
    # the trial's time is up: a truncation at exactly its number of samples, not a termination
    assert trunc and not term and steps == round(info["seconds"] / env.arena.sample)
    f, _, _ = sim.trace(table, MORPH, env.arena, 31, trial=0, key=0)
    # the env computes every cosine and recognition error afresh, the kernel rotates and draws
    # errors only near an edge: equal up to rounding
    assert -total == pytest.approx(f, rel=1e-9)
    with pytest.raises(Exception, match="episode is over"):
        env.step(0)
    env.reset()
    with pytest.raises(Exception, match="action"):
        env.step(7)
    assert np.isfinite(total)


@pytest.mark.parametrize("full_state", [False, True])
def test_check_env_passes(full_state):
    import warnings

    from gymnasium.utils.env_checker import check_env

    from evorobo.tasks.pursuit.gym_env import ENV_ID

    env = gym.make(ENV_ID, morph=MORPH, full_state=full_state, render_mode="rgb_array").unwrapped
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the checker's warnings fail the test too
        check_env(env)  # raises on a failed check
    space = env.observation_space
    if full_state:
        assert isinstance(space, gym.spaces.Box) and space.is_bounded("both")
    else:
        assert isinstance(space, gym.spaces.MultiBinary) and space.n == 2


def _episode_return(env, seed):
    env.action_space.seed(seed)
    obs, _ = env.reset(seed=seed)
    total, term, trunc, n = 0.0, False, False, 0
    while not (term or trunc):
        obs, r, term, trunc, _ = env.step(env.action_space.sample())
        assert obs in env.observation_space
        total += r
        n += 1
    return total, n


def test_registered_and_seeded_random_policy_repeats():
    import evorobo.tasks.pursuit.gym_env as mod

    env = gym.make(mod.ENV_ID, case="B", morph=",".join(map(str, MORPH)),
                   target="heading-walk")
    a = _episode_return(env, 7)
    b = _episode_return(env, 7)
    c = _episode_return(env, 8)
    assert a == b  # bit for bit
    assert c != a
    assert env.unwrapped.arena.target == "heading-walk" and env.unwrapped.arena.case == "B"
    assert env.spec.id == mod.ENV_ID
    mod.register()  # a second registration is a no-op
    env2 = gym.make(f"evorobo.tasks.pursuit.gym_env:{mod.ENV_ID}", case="B", morph=MORPH,
                    target="heading-walk")
    assert _episode_return(env2, 7) == a


def test_render_draws_the_arena():
    from evorobo.tasks.pursuit.gym_env import PursuitEnv

    env = PursuitEnv("A", morph=MORPH, render_mode="rgb_array")
    env.reset(seed=3)
    frame = env.render()
    assert frame.shape == (400, 400, 3) and frame.dtype == np.uint8
    colors = {tuple(c) for c in frame.reshape(-1, 3)[::7]}
    assert (31, 119, 180) in colors and (44, 160, 44) in colors  # the robot and the target
    for _ in range(20):
        env.step(0)
    assert not np.array_equal(env.render(), frame)  # it moved
    assert PursuitEnv("A", morph=MORPH).render() is None
    with pytest.raises(Exception, match="render_mode"):
        PursuitEnv("A", morph=MORPH, render_mode="human")


@pytest.mark.parametrize("action", [2.7, True, False, "1", 5, -1, np.float64(1.0), [1],
                                    np.array([1, 2])])
def test_actions_outside_the_action_space_are_refused(action):
    from evorobo.errors import UserError
    from evorobo.tasks.pursuit.gym_env import PursuitEnv

    env = PursuitEnv("A", morph=MORPH, seed=1)
    env.reset()
    with pytest.raises(UserError, match="action space"):
        env.step(action)
    env.step(np.int64(2))  # what the space holds is taken
    env.step(np.array(4))


@pytest.mark.parametrize("seed", [-5, 2**64, 1.5, "7", True])
def test_bad_seeds_are_one_line_errors(seed):
    from evorobo.errors import UserError
    from evorobo.tasks.pursuit.gym_env import PursuitEnv

    with pytest.raises(UserError, match="seed"):
        PursuitEnv("A", morph=MORPH, seed=seed)
    env = PursuitEnv("A", morph=MORPH, seed=1)
    with pytest.raises(UserError, match="seed"):
        env.reset(seed=seed)
