"""Hardening of HexapodLeg-v1 (issue 12): rewards that cannot be gamed, bounded divergence,
arguments checked at construction, and envs that refuse misuse (issue 13: episode length)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import hexapod_env  # registers the envs
from hexapod_env.baselines import PaperHybridPolicy
from hexapod_env.envs import CONTROL_MODES


def _episode(env, policy=None, action=None, seed=0):
    """(return, steps, terminated, last info) of one episode."""
    obs, _ = env.reset(seed=seed)
    total, steps = 0.0, 0
    while True:
        a = policy.predict(obs)[0] if policy is not None else action
        obs, reward, terminated, truncated, info = env.step(a)
        total += reward
        steps += 1
        if terminated or truncated:
            return total, steps, terminated, info


# --- issue 12 item 1: ending early pays ---------------------------------------------------------
# in gains / residual / switch the built-in controller tracks within a few cm, so a 5 cm
# threshold makes the constant actions fall off the reference; in torque mode the default one
# does (the case: +1 ended in 3 steps at -68 while the paper's controller scored ~-560)
_THRESHOLD = {"gains": 0.05, "residual": 0.05, "switch": 0.05, "torque": 0.5}


@pytest.mark.parametrize("mode", CONTROL_MODES)
def test_ending_early_scores_below_the_built_in_controller(mode):
    env = gym.make("HexapodLeg-v1", control_mode=mode, max_tracking_error=_THRESHOLD[mode])
    n = env.action_space.shape[0]
    baseline, _, _, _ = _episode(env, policy=PaperHybridPolicy(env))
    constants = [np.full(n, v) for v in (1.0, -1.0, 0.5, -0.5)]
    constants.append(np.where(np.arange(n) % 2 == 0, 1.0, -1.0))
    terminating = 0
    for action in constants:
        total, steps, terminated, info = _episode(env, action=action.astype(np.float32))
        if not terminated:
            continue
        terminating += 1
        assert total < baseline, (action, steps, total, baseline)
        # the terminal step carries the steps left at the threshold's per-step penalty
        left = env.unwrapped.episode_steps - steps
        penalty = env.unwrapped.step_tracking_penalty
        assert info["reward_termination"] == pytest.approx(-left * penalty)
    assert terminating >= 2  # the property was exercised


def test_termination_penalty_is_zero_on_ordinary_steps_and_the_sum_holds():
    env = gym.make("HexapodLeg-v1", control_mode="torque")
    _, info = env.reset(seed=0)
    assert info["reward_termination"] == 0.0
    while True:
        _, reward, terminated, truncated, info = env.step(np.ones(3, np.float32))
        terms = {k: v for k, v in info.items() if k.startswith("reward_")}
        assert set(terms) == {
            "reward_tracking",
            "reward_energy",
            "reward_switch",
            "reward_termination",
        }
        assert reward == pytest.approx(sum(terms.values()), abs=1e-9)
        if terminated or truncated:
            break
        assert info["reward_termination"] == 0.0
    assert terminated and info["reward_termination"] < -1000


# --- issue 12 item 3: divergence ----------------------------------------------------------------
def _assert_bounded_divergence(env, info, reward, terminated, truncated):
    unwrapped = env.unwrapped
    assert terminated and not truncated and info["diverged"]
    assert np.isfinite(reward)
    assert info["reward_tracking"] == pytest.approx(-unwrapped.step_tracking_penalty)
    assert -unwrapped.step_energy_bound() <= info["reward_energy"] <= 0.0
    assert info["reward_termination"] < 0.0
    step_reward = reward - info["reward_termination"]
    worst = unwrapped.step_tracking_penalty + unwrapped.step_energy_bound()
    assert step_reward >= -worst + info["reward_switch"] - 1e-9


@pytest.mark.parametrize(
    # (ground_stiffness is bounded to where the 1 ms step resolves it: a damping of 1e12 diverges)
    "kwargs",
    [{"ground_damping": 1e12}, {"push_force": 1e6}],
    ids=["damped", "push"],
)
def test_divergence_terminates_with_a_bounded_reward(kwargs):
    env = gym.make("HexapodLeg-v1", **kwargs)
    env.reset(seed=0)
    zero = np.zeros(env.action_space.shape, np.float32)
    worst = env.unwrapped.step_tracking_penalty + env.unwrapped.step_energy_bound()
    for _ in range(env.unwrapped.episode_steps):
        obs, reward, terminated, truncated, info = env.step(zero)
        assert np.all(np.isfinite(obs)) and np.isfinite(reward)
        # no step costs more than its worst case before the termination term (switches: 0.1)
        assert reward - info["reward_termination"] >= -worst - 0.1 * 20
        if terminated or truncated:
            break
    _assert_bounded_divergence(env, info, reward, terminated, truncated)


# --- issue 13 item 4: episode length --------------------------------------------------------
@pytest.mark.parametrize("env_id", hexapod_env.ENV_IDS)
def test_registration_is_idempotent_and_adds_no_time_limit(env_id):
    from hexapod_env.registration import register_envs

    spec = gym.spec(env_id)
    register_envs()
    assert gym.spec(env_id) is spec and spec.max_episode_steps is None
    env = gym.make(env_id, max_episode_steps=7)  # the user's limit still applies
    env.reset(seed=0)
    steps = [env.step(env.action_space.sample())[3] for _ in range(7)]
    assert steps == [False] * 6 + [True]


@pytest.mark.parametrize(
    "kwargs",
    [{"frame_skip": 5}, {"frame_skip": 7}, {"n_steps": 1, "frame_skip": 40}],
    ids=["skip5", "skip7", "one_step"],
)
def test_episode_runs_to_the_end_of_the_experiment(kwargs):
    env = gym.make("HexapodLeg-v1", **kwargs)
    env.reset(seed=0)
    duration = 2.0 + 7.0 * kwargs.get("n_steps", 3)
    zero = np.zeros(env.action_space.shape, np.float32)
    steps, truncated = 0, False
    while not truncated:
        _, _, terminated, truncated, info = env.step(zero)
        steps += 1
        assert not terminated
    assert steps == env.unwrapped.episode_steps == int(np.ceil(duration / env.unwrapped.dt))
    assert duration <= info["time"] < duration + env.unwrapped.dt


# --- issue 12 item 10: arguments checked at construction ------------------------------------
@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"step_length": 1.5}, r"step_length must be in \(0, 1\.3\d\d\] m"),
        ({"lift_height": 0.9}, r"lift_height must be in \(0, 0\.\d+\] m"),
        ({"reset_noise_scale": 2.0}, r"reset_noise_scale must be in \[0, 0\.\d+\] rad"),
        ({"terrain": "rough", "roughness": 10.0}, r"roughness must be in \(0, 0\.09\d\) m"),
        ({"terrain": "step", "step_height": 5.0}, r"step_height must be in \(0, 0\.09\d\) m"),
        ({"n_steps": 300}, r"n_steps must be an int in \[1, 50\]"),
        ({"frame_skip": 10**9}, r"frame_skip must be an int in \[1, 23000\]"),
        ({"frame_skip": True}, "frame_skip must be an int"),
        ({"push_force": True}, "push_force must be a number"),
        ({"step_length": "1.5"}, "step_length must be a number"),
        ({"width": 0}, r"width must be an int in \[1, 8192\]"),
        ({"height": 0}, r"height must be an int in \[1, 8192\]"),
        ({"camera_name": "top"}, r"cameras \['side', 'perspective'\]"),
    ],
    ids=lambda v: ",".join(f"{k}={v[k]}" for k in v) if isinstance(v, dict) else "error",
)
def test_bad_arguments_are_refused_with_the_allowed_range(kwargs, match):
    with pytest.raises(ValueError, match=match):
        gym.make("HexapodLeg-v1", **kwargs)


def test_the_bounds_the_errors_print_are_accepted():
    """Each limit an error message names builds, resets and steps (10 seeds)."""
    import re

    cases = [
        ({"step_length": 1.5}, "step_length", r"step_length must be in \(0, ([\d.]+)\]"),
        ({"lift_height": 0.9}, "lift_height", r"lift_height must be in \(0, ([\d.]+)\]"),
        ({"reset_noise_scale": 2.0}, "reset_noise_scale", r"\[0, ([\d.]+)\] rad"),
    ]
    for bad, name, pattern in cases:
        with pytest.raises(ValueError) as caught:
            gym.make("HexapodLeg-v1", **bad)
        limit = float(re.search(pattern, str(caught.value)).group(1))
        # a gait at its limit leaves no room for start noise
        kwargs = (
            {name: limit}
            if name == "reset_noise_scale"
            else {name: limit, "reset_noise_scale": 0.0}
        )
        env = gym.make("HexapodLeg-v1", **kwargs)
        for seed in range(10):
            env.reset(seed=seed)
            obs = env.step(np.zeros(9, np.float32))[0]
            assert np.all(np.isfinite(obs))


def test_largest_reset_noise_starts_every_seed_above_the_ground():
    """The crash of issue 12 (reset_noise_scale=2 failed on ~12 % of seeds) cannot happen at
    an accepted noise: every start lies above the ground with the homing in reach."""
    env = gym.make("HexapodLeg-v1", reset_noise_scale=0.28)
    for seed in range(60):
        _, info = env.reset(seed=seed)
        assert info["foot_position"][2] < env.unwrapped.gait.ground_z  # z down: above ground


def test_numbers_of_every_numeric_type_are_accepted():
    env = gym.make(
        "HexapodLeg-v1", push_force=50, frame_skip=np.int64(10), step_length=np.float32(0.25)
    )
    assert env.unwrapped.frame_skip == 10 and env.unwrapped.gait.step_length == 0.25


@pytest.mark.parametrize("env_id", hexapod_env.ENV_IDS)
def test_reset_refuses_options(env_id):
    env = gym.make(env_id)
    with pytest.raises(ValueError, match="options must be None"):
        env.reset(seed=0, options={"terrain": "rough"})
    env.reset(seed=0, options={})  # empty options carry nothing and are accepted
    env.reset(seed=0, options=None)


# --- issue 12 item 11: misuse of the raw class ---------------------------------------------
@pytest.mark.parametrize("env_id", hexapod_env.ENV_IDS)
def test_stepping_before_reset_is_a_clear_error(env_id):
    from gymnasium.error import ResetNeeded

    env = gym.make(env_id).unwrapped  # the raw class
    zero = np.zeros(env.action_space.shape, np.float32)
    with pytest.raises(ResetNeeded, match="reset"):
        env.step(zero)
    env.reset(seed=0)
    assert np.isfinite(env.step(zero)[1])


@pytest.mark.parametrize(
    ("env_id", "wrapped"),
    [("HexapodLeg-v1", False), ("HexapodLeg-v1", True), ("Hexapod-v0", True)],
    ids=["raw", "gym.make", "hexapod"],
)
def test_deepcopy_mid_episode_steps_exactly_like_the_original(env_id, wrapped):
    import copy

    # the hexapod: an episode long enough for the 270 steps, and small gain changes that
    # keep it walking
    extra, scale = {"Hexapod-v0": ({"walk_time": 5.0}, 0.2)}.get(env_id, ({}, 1.0))
    env = gym.make(env_id, terrain="rough", force_noise_std=0.5, push_force=20.0, **extra)
    env = env if wrapped else env.unwrapped
    (n,) = env.action_space.shape
    env.reset(seed=3)
    rng = np.random.default_rng(0)
    for _ in range(120):
        env.step(scale * rng.uniform(-1, 1, n).astype(np.float32))
    clone = copy.deepcopy(env)
    assert clone.unwrapped.data is not env.unwrapped.data
    actions = scale * rng.uniform(-1, 1, (150, n)).astype(np.float32)
    original = [env.step(a) for a in actions]
    copied = [clone.step(a) for a in actions]
    for (o1, r1, te1, tr1, i1), (o2, r2, te2, tr2, i2) in zip(original, copied, strict=True):
        np.testing.assert_array_equal(o1, o2)
        assert (r1, te1, tr1) == (r2, te2, tr2)
        np.testing.assert_array_equal(i1["foot_position"], i2["foot_position"])
    # independent: stepping the copy further leaves the original where it was
    state = env.unwrapped.data.qpos.copy()
    clone.step(actions[0])
    np.testing.assert_array_equal(env.unwrapped.data.qpos, state)
    clone.reset(seed=4)
    assert env.unwrapped.sim.tick == 270 * 20


@pytest.mark.parametrize("env_id", ["HexapodLeg-v1", "Hexapod-v0"])
def test_a_tiny_encoder_resolution_runs_on_both_backends_alike(env_id):
    """encoder_resolution=1e-20 (accepted: [0, 0.01]) used to overflow numba's int64 floor: the
    leg terminated at step 24, the hexapod fell at step 13, while the Python backend ran."""
    runs = []
    for backend in ("numba", "python"):
        env = gym.make(env_id, encoder_resolution=1e-20, backend=backend)
        env.reset(seed=3)
        steps = []
        for _ in range(30):
            obs, reward, terminated, _, _ = env.step(np.zeros(env.action_space.shape, np.float32))
            steps.append((obs, reward, terminated))
        runs.append(steps)
        env.close()
    assert not any(t for _, _, t in runs[0])
    for (o1, r1, _), (o2, r2, _) in zip(*runs, strict=True):
        np.testing.assert_allclose(o1, o2, atol=1e-9)
        assert abs(r1 - r2) < 1e-9


@pytest.mark.parametrize(
    ("env_id", "kwargs", "message"),
    [
        ("HexapodLeg-v1", {"max_tracking_error": 1e200}, "max_tracking_error must be finite and"),
        ("Hexapod-v0", {"max_tracking_error": 1e200}, "max_tracking_error must be finite and"),
        ("HexapodLeg-v1", {"tracking_weight": 1e307}, "tracking_weight must be finite and in"),
        ("HexapodLeg-v1", {"energy_weight": 1e307}, "energy_weight must be finite and in"),
        ("Hexapod-v0", {"velocity_weight": 1e307}, "velocity_weight must be finite and in"),
        ("HexapodLeg-v1", {"mount": "rail", "payload_kg": 200.0}, "payload_kg must be finite"),
        ("HexapodLeg-v1", {"render_mode": "bogus"}, "render_mode must be one of"),
        ("Hexapod-v0", {"default_camera_config": 5}, "default_camera_config must be a dict"),
    ],
)
def test_kwargs_that_failed_late_are_refused_at_construction(env_id, kwargs, message):
    """Issue 22 item 8: each of these was accepted, then overflowed at the first step (1e200),
    gave a reward of -inf (1e307), parked the platform on the rail's end stop (200 kg) or failed
    only at render()."""
    import warnings

    with warnings.catch_warnings(), pytest.raises(ValueError, match=message):
        warnings.simplefilter("ignore", UserWarning)  # gym.make's own note on render_mode
        gym.make(env_id, **kwargs)


def test_the_largest_accepted_values_run_finite():
    """At the bounds (weights 1e6, threshold 10 m, 50 kg on the rail) an episode stays finite,
    and -0.0 reset noise is 0 (it passed the >= 0 check, then failed at reset)."""
    env = gym.make(
        "HexapodLeg-v1",
        mount="rail",
        payload_kg=50.0,
        tracking_weight=1e6,
        energy_weight=1e6,
        switch_weight=1e6,
        max_tracking_error=10.0,
        reset_noise_scale=-0.0,
    )
    env.reset(seed=0)
    assert env.unwrapped._reset_noise_scale == 0.0
    for _ in range(60):
        _, reward, terminated, truncated, _ = env.step(np.ones(9, np.float32))
        assert np.isfinite(reward)
        if terminated or truncated:
            break
    env.close()
