"""The command at run time (HexapodEnv.set_command): the walk replanned mid-episode from the next
tick, with no foot reference jump, the same for the same calls, refused as the constructor
refuses, through a vector env."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import hexapod_env  # noqa: F401  (registers the envs)

SEED = 20000


def _env(**kwargs):
    env = gym.make("Hexapod-v1", walk_time=8.0, **kwargs).unwrapped
    env.reset(seed=SEED)
    return env


def _steps(env, n: int):
    action = np.zeros(env.action_space.shape)
    refs, obs, infos = [], [], []
    for _ in range(n):
        o, _, terminated, truncated, info = env.step(action)
        assert not (terminated or truncated)
        refs.append(env.last_step_ticks()["reference"])
        obs.append(o)
        infos.append(info)
    return np.concatenate(refs), np.array(obs), infos


def test_a_new_command_is_walked_from_the_next_tick_without_a_jump():
    """0.1 m/s forward for 2 s of walking, then (0, 0.1, 0): the plan before the change is kept,
    the body ends up walking sideways at the new command, and no foot reference moves by more
    per tick than in the plain walk before the change."""
    env = _env()
    before_refs, _, _ = _steps(env, 150)
    old = env.sim.plan
    tick = env.sim.tick
    env.set_command(0.0, 0.1, 0.0)
    new = env.sim.plan
    np.testing.assert_array_equal(new.position[:tick], old.position[:tick])
    assert not np.array_equal(new.position[tick:], old.position[tick:])
    after_refs, _, infos = _steps(env, 250)
    np.testing.assert_allclose(infos[-1]["command"], [0.0, 0.1, 0.0], atol=1e-12)
    velocity = np.mean([i["body_velocity"] for i in infos[-50:]], axis=0)
    assert abs(velocity[1] - 0.1) < 0.01 and abs(velocity[0]) < 0.01
    steady = np.abs(np.diff(before_refs, axis=0)).max()
    across = np.abs(np.diff(np.concatenate([before_refs[-20:], after_refs[:200]]), axis=0)).max()
    assert across <= 1.5 * steady


def test_the_same_calls_give_the_same_episode():
    runs = []
    for _ in range(2):
        env = _env(variant="improved")
        _, first, _ = _steps(env, 100)
        env.set_command(-0.1, 0.0, 0.1)
        _, second, _ = _steps(env, 100)
        runs.append(np.concatenate([first, second]))
    np.testing.assert_array_equal(runs[0], runs[1])


def test_a_command_the_legs_cannot_walk_is_refused_and_the_walk_goes_on():
    env = _env()
    _steps(env, 60)
    plan = env.sim.plan
    with pytest.raises(ValueError, match="feasible"):
        env.set_command(0.5, 0.0, 0.0)
    with pytest.raises(ValueError, match="finite"):
        env.set_command(float("nan"), 0.0, 0.0)
    assert env.sim.plan is plan and env._plan is plan
    _steps(env, 10)


def test_set_command_needs_a_reset():
    env = gym.make("Hexapod-v1").unwrapped
    with pytest.raises(RuntimeError, match="reset"):
        env.set_command(0.1, 0.0, 0.0)


def test_it_replaces_the_changing_commands_later_draws_and_reset_draws_again():
    env = _env(command_resample_s=3.0)
    drawn = env._plan.command.copy()
    _steps(env, 100)
    env.set_command(0.0, 0.0, 0.1)
    tail = env._schedule[env.sim.tick :]
    assert np.all(tail == [0.0, 0.0, 0.1])
    env.reset(seed=SEED)
    np.testing.assert_array_equal(env._plan.command, drawn)


def test_a_vector_env_sets_each_copy_s_command():
    envs = gym.vector.SyncVectorEnv(
        [lambda: gym.make("Hexapod-v1", walk_time=4.0) for _ in range(2)]
    )
    envs.reset(seed=SEED)
    envs.call("set_command", 0.0, 0.1, 0.0)
    for _ in range(200):
        _, _, _, _, info = envs.step(np.zeros(envs.action_space.shape))
    np.testing.assert_allclose(info["command"], [[0.0, 0.1, 0.0]] * 2, atol=1e-12)
    envs.close()
