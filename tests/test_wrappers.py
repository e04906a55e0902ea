"""Observation wrappers for the planar gait's constant entries (hexapod_env.wrappers)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import VecNormalize

import hexapod_env  # noqa: F401  (registers the bare id)
from hexapod_env.baselines import ThresholdSwitchPolicy
from hexapod_env.envs.base import LEG_OBSERVATION
from hexapod_env.wrappers import (
    PLANAR_GAIT_ENTRIES,
    PLANAR_GAIT_FLOORS,
    DropConstantObservations,
    FloorConstantObservations,
    main,
    observation_indices,
    observation_names,
    observation_statistics,
)

ENV_ID = "HexapodLeg-v1"
# the README's training scenario
TRAINING = dict(
    mount="rail", payload_kg=10, terrain="rough", force_noise_std=0.5, proximity_noise_std=0.001
)
Q1, Q1_SPEED, FOOT_Y_ERROR = 0, 3, 9  # flat indices in the leg's observation (leg_v1 docstring)


def _episode(env, seed=0, steps=None, policy=None):
    """Observations of an episode (or ``steps`` steps) with zero action or ``policy``."""
    obs, _ = env.reset(seed=seed)
    out = [obs]
    zero = np.zeros(env.action_space.shape, np.float32)
    for _ in range(steps or 10**6):
        action = zero if policy is None else policy.predict(obs)[0]
        obs, _, terminated, truncated, _ = env.step(action)
        out.append(obs)
        if terminated or truncated:
            break
    return np.array(out)


def test_names_and_indices_follow_the_observation_structure():
    env = gym.make(ENV_ID)
    names = observation_names(env)
    assert len(names) == env.observation_space.shape[0] == 21
    assert names[:4] == ("joint_angles[0]", "joint_angles[1]", "joint_angles[2]", "joint_speeds[0]")
    assert names[-1] == "applied_law[0]"
    np.testing.assert_array_equal(
        observation_indices(env, PLANAR_GAIT_ENTRIES), [Q1, Q1_SPEED, FOOT_Y_ERROR]
    )
    np.testing.assert_array_equal(observation_indices(env, ["foot_error"]), [8, 9, 10])
    np.testing.assert_array_equal(
        observation_indices(env, ["dsmt_masses[3]", "foot_force"]), [13, 18]
    )


def test_the_defaults_are_the_entries_only_reset_noise_moves():
    # without reset noise nothing leaves the x-z plane: exactly the default entries stay ~0 ...
    still = observation_statistics(ENV_ID, seed=0, reset_noise_scale=0.0)
    flat = {name for name, s in still.items() if s["max_abs"] < 1e-12}
    assert flat == set(PLANAR_GAIT_ENTRIES)
    assert all(s["variance"] > 1e-6 for name, s in still.items() if name not in flat)
    # ... and with the default reset noise they are the entries of variance < 1e-6 (issue 13)
    noisy = observation_statistics(ENV_ID, seed=0)
    assert {n for n, s in noisy.items() if s["variance"] < 1e-6} == set(PLANAR_GAIT_ENTRIES)


def test_drop_gives_a_smaller_box_and_the_kept_values():
    raw = gym.make(ENV_ID, control_mode="residual")
    env = DropConstantObservations(gym.make(ENV_ID, control_mode="residual"))
    keep = np.setdiff1d(np.arange(21), [Q1, Q1_SPEED, FOOT_Y_ERROR])
    assert env.observation_space.shape == (18,)
    assert env.observation_space.dtype == raw.observation_space.dtype
    np.testing.assert_array_equal(env.observation_space.low, raw.observation_space.low[keep])
    np.testing.assert_array_equal(env.observation_space.high, raw.observation_space.high[keep])
    assert env.dropped_names == PLANAR_GAIT_ENTRIES
    assert env.kept_names == tuple(observation_names(raw)[i] for i in keep)
    wrapped, plain = _episode(env, seed=2, steps=60), _episode(raw, seed=2, steps=60)
    np.testing.assert_array_equal(wrapped, plain[:, keep])
    assert all(env.observation_space.contains(o) for o in wrapped)
    # a wrapper: the env's own layout is untouched
    assert env.unwrapped.observation_space.shape == (21,)
    assert env.unwrapped.observation_structure == raw.unwrapped.observation_structure


def test_drop_works_through_gym_make_vec_and_sb3_vec_normalize():
    envs = gym.make_vec(ENV_ID, num_envs=2, wrappers=[DropConstantObservations])
    obs, _ = envs.reset(seed=0)
    assert obs.shape == (2, 18) and envs.single_observation_space.shape == (18,)
    envs.close()

    def running_variance(wrapper_class):
        venv = VecNormalize(
            make_vec_env(ENV_ID, n_envs=1, seed=0, wrapper_class=wrapper_class), norm_reward=False
        )
        venv.reset()
        for _ in range(300):  # homing and the first step
            normalized = venv.step(np.zeros((1, *venv.action_space.shape)))[0]
        assert np.all(np.isfinite(normalized))
        return venv.obs_rms.var

    plain, dropped = running_variance(None), running_variance(DropConstantObservations)
    assert plain.shape == (21,) and dropped.shape == (18,)
    # what VecNormalize divides by: the dropped entries were the three tiny ones (< 2e-6 here,
    # the reset noise decaying), every kept one is several times above them (9x here)
    np.testing.assert_array_equal(np.sort(np.argsort(plain)[:3]), [Q1, Q1_SPEED, FOOT_Y_ERROR])
    assert dropped.min() > 5 * plain[[Q1, Q1_SPEED, FOOT_Y_ERROR]].max()


@pytest.mark.slow
def test_floor_zeroes_the_planar_entries_in_the_default_and_training_scenarios():
    for kwargs in ({}, TRAINING):
        for seed in (0, 1):
            raw = _episode(gym.make(ENV_ID, **kwargs), seed=seed)
            floored = _episode(FloorConstantObservations(gym.make(ENV_ID, **kwargs)), seed=seed)
            assert np.any(raw[:, [Q1, Q1_SPEED, FOOT_Y_ERROR]] != 0)
            assert np.all(floored[:, [Q1, Q1_SPEED, FOOT_Y_ERROR]] == 0), kwargs
            others = np.setdiff1d(np.arange(21), [Q1, Q1_SPEED, FOOT_Y_ERROR])
            np.testing.assert_array_equal(floored[:, others], raw[:, others])


def test_floor_passes_values_outside_the_band_and_keeps_the_layout():
    env = FloorConstantObservations(gym.make(ENV_ID))
    assert env.observation_space == env.unwrapped.observation_space
    obs = np.zeros(21, np.float32)
    obs[[Q1, Q1_SPEED, FOOT_Y_ERROR]] = [0.5, -0.01, 0.004]  # q1 out of band, q1' in, y out
    obs[13] = 0.001  # not listed: never touched
    out = env.observation(obs)
    np.testing.assert_array_equal(
        out, np.float32([0.5, 0, 0, 0, 0, 0, 0, 0, 0, 0.004] + [0] * 3 + [0.001] + [0] * 7)
    )
    assert obs[Q1_SPEED] == -0.01 and not np.shares_memory(out, obs)
    custom = FloorConstantObservations(gym.make(ENV_ID), floors={"foot_force": 5.0})
    np.testing.assert_array_equal(custom.observation(np.full(21, 4.0, np.float32))[13], 0.0)
    assert set(PLANAR_GAIT_FLOORS) == set(PLANAR_GAIT_ENTRIES)


def test_baselines_act_through_the_floor_wrapper():
    # the layout the baselines index stays: the force-threshold policy acts the same
    def run(wrap):
        env = gym.make(ENV_ID, control_mode="switch")
        env = FloorConstantObservations(env) if wrap else env
        return _episode(env, seed=3, steps=200, policy=ThresholdSwitchPolicy(env))

    raw, floored = run(False), run(True)
    others = np.setdiff1d(np.arange(21), [Q1, Q1_SPEED, FOOT_Y_ERROR])
    np.testing.assert_array_equal(floored[:, others], raw[:, others])


@pytest.mark.parametrize(
    ("entries", "match"),
    [
        (["joint_angle[0]"], "unknown observation entry 'joint_angle\\[0\\]'.*joint_angles"),
        (["joint_angles[3]"], "joint_angles has 3 entries, index 0 ... 2"),
        (["joint_angles[-1]"], "unknown observation entry"),
        ([], "entries is empty"),
        ([name for name, *_ in LEG_OBSERVATION], "nothing would remain"),
    ],
)
def test_drop_rejects_bad_entries(entries, match):
    with pytest.raises(ValueError, match=match):
        DropConstantObservations(gym.make(ENV_ID), entries=entries)


def test_bad_floors_and_envs_raise_clear_errors():
    with pytest.raises(TypeError, match="sequence of names"):
        DropConstantObservations(gym.make(ENV_ID), entries="foot_error")
    for floors, match in (
        ({}, "non-empty mapping"),
        ({"foot_force": -1.0}, ">= 0"),
        ({"foot_force": "a"}, "must be a number"),
        ({"force": 1.0}, "unknown"),
    ):
        with pytest.raises(ValueError, match=match):
            FloorConstantObservations(gym.make(ENV_ID), floors=floors)
    with pytest.raises(TypeError, match="no observation_structure"):
        DropConstantObservations(gym.make("Pendulum-v1"))
    with pytest.raises(ValueError, match="wrap the env before"):
        DropConstantObservations(DropConstantObservations(gym.make(ENV_ID)))
    with pytest.raises(ValueError, match="'gains' or 'residual'"):
        observation_statistics(ENV_ID, control_mode="switch")


def test_the_measurement_command_prints_every_entry(capsys):
    stats = main(["--env-kwarg", "reset_noise_scale=0", "--env-kwarg", "n_steps=1"])
    out = capsys.readouterr().out
    assert len(stats) == 21
    assert out.count("<- below threshold") == 3
    assert "joint_angles[0]" in out.splitlines()[1]
    with pytest.raises(SystemExit):
        main(["--env-kwarg", "n_steps"])


class _TwoLegEnv(gym.Env):
    """Two legs, one block of (a: 2, b: 1) entries per leg, like the project's multi-leg envs
    (the sizes in observation_structure, where each entry is in observation_slices)."""

    def __init__(self):
        self.observation_space = gym.spaces.Box(-1.0, 1.0, (6,), np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
        self.observation_structure = {"a": 4, "b": 2}
        self.observation_slices = {"a": np.array([[0, 1], [3, 4]]), "b": np.array([[2], [5]])}

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        return np.arange(6, dtype=np.float32) / 10, {}

    def step(self, action):
        return np.arange(6, dtype=np.float32) / 10, 0.0, False, False, {}


def test_a_name_selects_its_entry_in_every_leg():
    env = _TwoLegEnv()
    assert observation_names(env) == ("a[0,0]", "a[0,1]", "b[0,0]", "a[1,0]", "a[1,1]", "b[1,0]")
    np.testing.assert_array_equal(observation_indices(env, ["a[1]"]), [1, 4])
    dropped = DropConstantObservations(env, entries=["b"])
    np.testing.assert_allclose(dropped.reset()[0], [0.0, 0.1, 0.3, 0.4])
    assert dropped.kept_names == ("a[0,0]", "a[0,1]", "a[1,0]", "a[1,1]")
    floored = FloorConstantObservations(_TwoLegEnv(), floors={"a[0]": 0.35})
    np.testing.assert_allclose(floored.reset()[0], [0.0, 0.1, 0.2, 0.0, 0.4, 0.5])
