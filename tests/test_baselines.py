"""Baseline policies: the paper's controller through every action interface, state resets."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv

import hexapod_env  # noqa: F401
from hexapod_env.baselines import (
    POLICIES,
    DynamicOnlyPolicy,
    KinematicOnlyPolicy,
    PaperHybridPolicy,
    make_policy,
)


def _episode_errors(mode, policy_name="paper", frame_skip=20, **kwargs):
    steps = 23000 // frame_skip
    env = gym.make(
        "HexapodLeg-v1",
        control_mode=mode,
        frame_skip=frame_skip,
        max_episode_steps=steps,
        reset_noise_scale=0.0,
        **kwargs,
    )
    policy = make_policy(policy_name, env)
    obs, _ = env.reset(seed=0)
    errors, start = [], True
    while True:
        action, _ = policy.predict(obs, episode_start=[start])
        start = False
        obs, _, terminated, truncated, info = env.step(action)
        errors.append(np.abs(info["foot_error"]))
        if terminated or truncated:
            break
    return np.array(errors), terminated


@pytest.fixture(scope="module")
def builtin_errors():
    return _episode_errors("gains")[0].mean(axis=0)


def test_switch_mode_paper_policy_tracks_like_the_built_in_controller(builtin_errors):
    errors, terminated = _episode_errors("switch")
    assert not terminated
    # stated tolerance: mean error per axis within 10 % (+0.05 mm) of the built-in controller;
    # the policy switches at 50 Hz on the decision the built-in logic makes at 1 kHz
    np.testing.assert_allclose(errors.mean(axis=0), builtin_errors, rtol=0.10, atol=5e-5)


@pytest.mark.parametrize("frame_skip", [1, 5])
def test_torque_mode_paper_policy_tracks_like_the_built_in_controller(builtin_errors, frame_skip):
    errors, terminated = _episode_errors("torque", frame_skip=frame_skip)
    assert not terminated
    # stated tolerance: mean error per axis within 5 % (+0.05 mm) at 1 kHz and 200 Hz agents
    np.testing.assert_allclose(errors.mean(axis=0), builtin_errors, rtol=0.05, atol=5e-5)


def test_torque_mode_at_50_hz_is_what_the_built_in_loop_is_for():
    """Held for 20 ms, the 1 kHz gains are unstable: the reason the env runs the controller
    inside its physics loop. The episode ends on the tracking-error limit."""
    _, terminated = _episode_errors("torque")
    assert terminated


def test_one_law_policies_act_as_named():
    env = gym.make("HexapodLeg-v1", control_mode="switch")
    obs, _ = env.reset(seed=0)
    assert KinematicOnlyPolicy(env).predict(obs)[0] == pytest.approx([-1.0])
    assert DynamicOnlyPolicy(env).predict(obs)[0] == pytest.approx([1.0])
    force = obs.copy()
    force[13] = 50.0
    threshold = make_policy("threshold", env)
    assert threshold.predict(force)[0] == pytest.approx([1.0])
    force[13] = 0.0
    assert threshold.predict(force)[0] == pytest.approx([-1.0])


def test_policies_that_need_a_law_choice_reject_gains_mode():
    env = gym.make("HexapodLeg-v1", control_mode="gains")
    with pytest.raises(ValueError, match="switch"):
        KinematicOnlyPolicy(env)
    with pytest.raises(ValueError, match="unknown baseline"):
        make_policy("oracle", env)


@pytest.mark.parametrize("name", ["paper", "kinematic", "dynamic", "threshold"])
def test_policies_reset_their_state_on_episode_start(name):
    env = gym.make("HexapodLeg-v1", control_mode="torque", frame_skip=5)
    policy = POLICIES[name](env)
    obs, _ = env.reset(seed=0)
    first, _ = policy.predict(obs, episode_start=[True])
    for _ in range(100):
        action, _ = policy.predict(obs, episode_start=[False])
        obs = env.step(action)[0]
    obs0, _ = env.reset(seed=0)
    # without the reset flag the controller's integrators carry over; with it, a fresh start
    carried, _ = policy.predict(obs0, episode_start=[False])
    restarted, _ = policy.predict(obs0, episode_start=[True])
    np.testing.assert_array_equal(restarted, first)
    assert not np.array_equal(carried, first)


def test_policies_work_with_sb3_evaluate_policy_on_vector_envs():
    venv = DummyVecEnv([lambda: Monitor(gym.make("HexapodLeg-v1", control_mode="switch"))] * 2)
    policy = PaperHybridPolicy(venv)
    mean, _ = evaluate_policy(policy, venv, n_eval_episodes=2)
    single = gym.make("HexapodLeg-v1", control_mode="switch")
    assert mean < 0 and np.isfinite(mean)
    assert PaperHybridPolicy(single).n_envs == 1


def test_constant_action_policy():
    env = gym.make("HexapodLeg-v1", control_mode="gains")
    obs, _ = env.reset(seed=0)
    policy = make_policy("constant:0.5", env)
    np.testing.assert_array_equal(policy.predict(obs)[0], np.full(9, 0.5, np.float32))
    full = make_policy("constant:" + ",".join(["0.1"] * 9), env)
    assert full.predict(np.stack([obs, obs]))[0].shape == (2, 9)
    with pytest.raises(ValueError, match="shape"):
        make_policy("constant:0.1,0.2", env)
    with pytest.raises(ValueError, match="numbers"):
        make_policy("constant:fast", env)
    with pytest.raises(ValueError, match=r"\[-1, 1\]"):
        make_policy("constant:1.5", env)


class _AppendBodyEntries(gym.ObservationWrapper):
    """Appends entries after the per-leg blocks, as the hexapod's body observation does."""

    def __init__(self, env, extra=21):
        super().__init__(env)
        low, high = env.observation_space.low, env.observation_space.high
        self.extra = extra
        self.observation_space = gym.spaces.Box(
            np.r_[low, np.full(extra, -1.0, np.float32)], np.r_[high, np.ones(extra, np.float32)]
        )

    def observation(self, observation):
        return np.r_[observation, np.zeros(self.extra, np.float32)]


@pytest.mark.parametrize("vec", [False, True], ids=["env", "DummyVecEnv"])
def test_baselines_take_the_number_of_legs_from_the_env(vec):
    def make():
        return _AppendBodyEntries(gym.make("HexapodLeg-v1", control_mode="switch"))

    env = DummyVecEnv([make]) if vec else make()
    obs = env.reset() if vec else env.reset(seed=0)[0]
    for name in ("paper", "threshold", "kinematic"):
        policy = make_policy(name, env)
        assert policy.n_legs == 1  # not (21 + 21) // 21
        action, _ = policy.predict(obs)
        assert np.shape(action)[-1] == 1
