"""Whole fixed-controller episodes in one compiled call (hexapod_env.fixed_episode): bitwise what
stepping the env gives (every observation, reward, flag, info entry and tick), the fallbacks,
and the evaluation tools' numbers unchanged with and without the fast path."""

from __future__ import annotations

import json
import math
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import hexapod_env
from hexapod_env import fixed_episode
from hexapod_env.baselines.policies import ConstantActionPolicy, PaperHybridPolicy
from hexapod_env.baselines.tuned import load_tuned
from hexapod_env.controllers import GAIN_NAMES
from hexapod_env.eval.episodes import fixed_action
from hexapod_env.fixed_episode import (
    not_covered,
    run_fixed_episode,
    run_fixed_episodes,
    stepping,
)

TUNED = Path(hexapod_env.__file__).resolve().parent.parent / "baselines" / "tuned"
LEG_IDS = [i for i in hexapod_env.ENV_IDS if i.startswith("HexapodLeg")]
HEXAPOD_IDS = [i for i in hexapod_env.ENV_IDS if i.startswith("Hexapod-")]
SHORT_LEG = {"n_steps": 1, "frame_skip": 40}  # 9 s at 25 Hz: 225 steps
SHORT_HEXAPOD = {"walk_time": 0.6}


def _same(a, b, where: str) -> None:
    """Bitwise equal: the same type, and arrays of the same dtype and shape with equal
    entries (NaN equal to NaN), recursively through dicts."""
    assert type(a) is type(b), (where, type(a), type(b))
    if isinstance(a, dict):
        assert list(a) == list(b), (where, list(a), list(b))
        for key in a:
            _same(a[key], b[key], f"{where}[{key!r}]")
    elif isinstance(a, np.ndarray):
        assert a.dtype == b.dtype and a.shape == b.shape, (where, a.dtype, b.dtype)
        assert np.array_equal(a, b, equal_nan=a.dtype.kind == "f"), where
    elif isinstance(a, float) and math.isnan(a):
        assert math.isnan(b), where
    else:
        assert a == b, (where, a, b)


def _stepped(env, action, seed, max_steps=None) -> dict:
    """The reference: the episode stepped by hand, everything step() returns kept."""
    obs, reset_info = env.reset(seed=seed)
    out = {"obs": [obs], "reward": [], "terminated": [], "truncated": [], "info": [], "ticks": []}
    u = env.unwrapped
    while True:
        obs, reward, terminated, truncated, info = env.step(action)
        for key, value in zip(
            ("obs", "reward", "terminated", "truncated", "info"),
            (obs, reward, terminated, truncated, info),
            strict=True,
        ):
            out[key].append(value)
        out["ticks"].append(u.last_step_ticks())
        if terminated or truncated or (max_steps is not None and len(out["reward"]) >= max_steps):
            break
    out["reset_info"] = reset_info
    out["state"] = _env_state(env)
    return out


def _env_state(env) -> dict:
    """What the env holds after its episode (the next step starts from it)."""
    u = env.unwrapped
    sim = u.sim
    return {
        "qpos": u.data.qpos.copy(),
        "qvel": u.data.qvel.copy(),
        "act_state": u.controller.state.copy(),
        "tick": sim.tick,
        "next_reference": sim.reference_row().copy(),
        "rng": repr(u.np_random.bit_generator.state),
        "switches": u._switches.copy(),
        "elapsed": u._elapsed_steps,
    }


def _check(episode, reference, compiled: bool = True) -> None:
    assert episode.compiled is compiled
    steps = len(reference["reward"])
    assert episode.steps == steps
    assert episode.observations.dtype == np.float32
    assert np.array_equal(episode.observations, np.array(reference["obs"]))
    for k in range(steps):
        assert type(reference["reward"][k]) is float
        assert episode.rewards[k].item() == reference["reward"][k], k
        assert bool(episode.terminated[k]) is bool(reference["terminated"][k])
        assert bool(episode.truncated[k]) is bool(reference["truncated"][k])
        _same(episode.infos[k], reference["info"][k], f"info[{k}]")
    _same(episode.reset_info, reference["reset_info"], "reset_info")
    ticks = {k: np.concatenate([t[k] for t in reference["ticks"]]) for k in reference["ticks"][0]}
    _same(episode.ticks, ticks, "ticks")
    total = 0.0
    for r in reference["reward"]:
        total += r
    assert episode.episode_return == total


def _compare(env_id, kwargs, action=None, seed=0, max_steps=None, compiled=True):
    """Stepped episode against run_fixed_episode on the same env, and the env left alike."""
    env = gym.make(env_id, **kwargs)
    try:
        if action is None:
            action = np.zeros(env.action_space.shape, dtype=np.float32)
        reference = _stepped(env, action, seed, max_steps)
        episode = run_fixed_episode(env, action, seed, max_steps)
        _check(episode, reference, compiled)
        _same(_env_state(env), reference["state"], "state")
        # the env goes on from there as after stepping (here: a reset without a seed)
        after = run_fixed_episode(env, action, None, 3)
        env2 = gym.make(env_id, **kwargs)
        _stepped(env2, action, seed, max_steps)
        _check(after, _stepped(env2, action, None, 3), compiled)
        env2.close()
        return episode
    finally:
        env.close()


@pytest.mark.parametrize("env_id", LEG_IDS)
def test_leg_zero_gains_action_is_bitwise_the_stepped_episode(env_id):
    episode = _compare(env_id, SHORT_LEG)
    assert episode.truncated[-1] and not episode.terminated.any()


def test_a_tuned_files_constant_action_on_its_scenario():
    tuned = load_tuned(TUNED / "dynamic-readme.yaml")  # rail, rough terrain, sensor noise
    kwargs = {**tuned.make_env_kwargs(), **SHORT_LEG}
    env = gym.make(tuned.env_id, **kwargs)
    action = fixed_action(tuned.policy(env), env)
    env.close()
    assert action is not None and np.any(action != 0)
    _compare(tuned.env_id, kwargs, action, seed=3)


def test_constant_one_and_the_other_control_modes():
    _compare("HexapodLeg-v1", SHORT_LEG, np.ones(len(GAIN_NAMES), dtype=np.float32))
    _compare("HexapodLeg-v1", {**SHORT_LEG, "control_mode": "residual"})
    _compare("HexapodLeg-v1", {**SHORT_LEG, "control_mode": "switch"}, np.array([0.5], np.float32))


def test_a_terminating_episode_ends_where_stepping_ends_it():
    episode = _compare("HexapodLeg-v1", {**SHORT_LEG, "max_tracking_error": 0.02})
    assert episode.terminated[-1] and episode.steps < 225
    assert episode.infos[-1]["reward_termination"] < 0


@pytest.mark.parametrize(
    # ground_stiffness is bounded to [100, 1e6] (docs/physics_integrity.md): a 1e12 damping
    "kwargs",
    [{"ground_damping": 1e12}, {"push_force": 1e6}],
    ids=["damped", "push"],
)
def test_a_divergence_ends_the_episode_where_stepping_ends_it(kwargs):
    episode = _compare("HexapodLeg-v1", {**SHORT_LEG, "max_tracking_error": 10.0, **kwargs})
    assert episode.terminated[-1] and episode.infos[-1]["diverged"]


def test_pushes_sensor_noise_and_the_signal_chain_draw_as_stepping_does():
    kwargs = {
        **SHORT_LEG,
        "frame_skip": 10,
        "push_force": 40.0,
        "push_probability": 5.0,
        "force_noise_std": 0.5,
        "proximity_noise_std": 0.002,
        "sensor_latency_ticks": 2,
        "actuator_delay_ticks": 1,
        "actuator_lag": 0.003,
        "mass_error": 0.1,
    }
    episode = _compare("HexapodLeg-v1", kwargs, seed=5)
    assert any(info["push"] for info in episode.infos)  # the pushes did happen


def test_the_rail_mount_with_a_payload():
    episode = _compare("HexapodLeg-v1", {**SHORT_LEG, "mount": "rail", "payload_kg": 20.0})
    assert "platform_height" in episode.infos[-1]


@pytest.mark.parametrize("variant", ["paper", "improved"])
@pytest.mark.parametrize("env_id", HEXAPOD_IDS)
def test_hexapod_variants_are_bitwise_the_stepped_episode(env_id, variant):
    _compare(env_id, {**SHORT_HEXAPOD, "variant": variant}, seed=2)


def test_a_changing_command_and_the_contact_term():
    # the changing command is planned at reset (the plan covers it); the contact term is the
    # task's own code on the replayed log
    kwargs = {"walk_time": 0.9, "command_resample_s": 0.3, "command_range_vx": (-0.1, 0.15)}
    episode = _compare("Hexapod-v1", {**kwargs, "contact_weight": 1.0}, seed=4)
    assert len({tuple(info["command"]) for info in episode.infos}) > 3
    assert any(info["reward_contact"] < 0 for info in episode.infos)
    episode = _compare("HexapodLeg-v2", {**SHORT_LEG, "contact_weight": 1.0}, seed=1)
    assert episode.infos[-1]["reward_contact"] < 0


def test_hexapod_fall_terminates_where_stepping_does():
    # zero torques: the body sinks and falls out of the height range
    episode = _compare("Hexapod-v0", {"walk_time": 2.0, "control_mode": "torque"})
    assert episode.terminated[-1] and episode.infos[-1]["fell"]


def test_several_seeds_in_one_call_and_max_steps():
    env = gym.make("HexapodLeg-v1", **SHORT_LEG)
    action = np.zeros(env.action_space.shape, dtype=np.float32)
    episodes = run_fixed_episodes(env, action, [0, 1, 2], max_steps=60)
    for seed, episode in zip([0, 1, 2], episodes, strict=True):
        _check(episode, _stepped(env, action, seed, 60))
        assert episode.steps == 60 and not episode.truncated[-1]
    env.close()


def test_a_time_limit_wrapper_truncates_as_it_would():
    episode = _compare("HexapodLeg-v1", {**SHORT_LEG, "max_episode_steps": 17})
    assert episode.steps == 17 and episode.truncated[-1]


def test_what_it_does_not_cover_is_stepped():
    env = gym.wrappers.RecordEpisodeStatistics(gym.make("HexapodLeg-v1", **SHORT_LEG))
    assert "RecordEpisodeStatistics" in not_covered(env)
    action = np.zeros(env.action_space.shape, dtype=np.float32)
    reference = _stepped(env, action, 0, 50)
    _check(run_fixed_episode(env, action, 0, 50), reference, compiled=False)
    assert "backend" in not_covered(gym.make("HexapodLeg-v1", backend="python"))
    assert not_covered(gym.make("HexapodLeg-v1")) is None
    # the torso height above rough terrain reads the hips' xpos, which the loop does not record
    rough = gym.make("Hexapod-v1", terrain="rough", walk_time=0.5)
    assert "xpos" in not_covered(rough)
    zero = np.zeros(rough.action_space.shape, dtype=np.float32)
    _check(run_fixed_episode(rough, zero, 1, 20), _stepped(rough, zero, 1, 20), compiled=False)
    assert not_covered(gym.make("Hexapod-v1", terrain="rough", height_reference="world")) is None
    # only fixed controllers have a fixed action
    policy = PaperHybridPolicy(gym.make("HexapodLeg-v1", control_mode="switch"))
    assert fixed_action(policy, gym.make("HexapodLeg-v1", control_mode="switch")) is None


def test_a_termination_the_hints_miss_is_stepped_to_the_same_end(monkeypatch):
    env = gym.make("HexapodLeg-v1", **SHORT_LEG)
    task = env.unwrapped.task
    healthy = type(task).healthy

    def ends_at_tick_1000(self, obs):
        return healthy(self, obs) and self.env.sim.tick < 1000

    monkeypatch.setattr(type(task), "healthy", ends_at_tick_1000)
    action = np.zeros(env.action_space.shape, dtype=np.float32)
    reference = _stepped(env, action, 0)
    assert reference["terminated"][-1] and len(reference["reward"]) == 25
    _check(run_fixed_episode(env, action, 0), reference, compiled=False)


def test_a_hook_that_draws_between_the_pushes_and_the_noise_is_stepped(monkeypatch):
    env = gym.make("HexapodLeg-v1", **SHORT_LEG)
    u = env.unwrapped
    monkeypatch.setattr(type(u), "_before_step", lambda self: self.np_random.uniform())
    action = np.zeros(env.action_space.shape, dtype=np.float32)
    reference = _stepped(env, action, 0, 30)
    _check(run_fixed_episode(env, action, 0, 30), reference, compiled=False)


def _scores_both_ways(run):
    fast = run()
    with stepping():
        assert not fixed_episode.fast_path_enabled()
        stepped = run()
    assert fixed_episode.fast_path_enabled()
    return fast, stepped


def test_scoring_gives_the_same_numbers_with_and_without_the_fast_path():
    from hexapod_env.eval.scoring import score_gain_factors

    factors = dict.fromkeys(GAIN_NAMES, 1.0) | {"kv": 2.0, "lambda1": 0.5}
    fast, stepped = _scores_both_ways(
        lambda: score_gain_factors("HexapodLeg-v1", SHORT_LEG, factors, [0, 1])
    )
    assert fast == stepped and "return" in fast


def test_evaluate_gives_the_same_records_with_and_without_the_fast_path(tmp_path):
    from hexapod_env.eval.evaluate import evaluate

    def run(env_id, kwargs, policies, out):
        return evaluate(
            env_id,
            policies,
            episodes=2,
            env_kwargs=kwargs,
            out=tmp_path / out,
            progress=False,
            plots=False,
        )

    cases = [
        (
            "HexapodLeg-v1",
            SHORT_LEG,
            ("builtin", "constant:0.5", f"tuned:{TUNED / 'paper-readme.yaml'}"),
        ),
        ("Hexapod-v0", {**SHORT_HEXAPOD, "control_mode": "gains"}, ("builtin",)),
    ]
    for env_id, kwargs, policies in cases:
        fast = run(env_id, kwargs, policies, f"{env_id}-fast")
        with stepping():
            stepped = run(env_id, kwargs, policies, f"{env_id}-stepped")
        assert len(fast["policies"]) == len(policies)
        assert _as_json(fast) == _as_json(stepped)  # NaN (a phase never visited) as NaN
        steps_csv = [
            (tmp_path / f"{env_id}-{w}" / "steps.csv").read_text() for w in ("fast", "stepped")
        ]
        assert steps_csv[0] == steps_csv[1] and steps_csv[0].count("\n") > 100


def _as_json(result) -> str:
    return json.dumps(_strip_timing(result), sort_keys=True, default=repr)


def _strip_timing(value):
    """The result without its wall-clock entries (the only ones that differ)."""
    if isinstance(value, dict):
        return {
            k: _strip_timing(v)
            for k, v in value.items()
            if not any(w in k for w in ("seconds", "_us_", "us_per", "per_s"))
        }
    if isinstance(value, list):
        return [_strip_timing(v) for v in value]
    return value


def test_the_law_study_gives_the_same_scores_with_and_without_the_fast_path(tmp_path):
    from hexapod_env.baselines.tuned import TunedBaseline, save_tuned
    from hexapod_env.eval.protocol import controller_env_kwargs, tuned_path
    from hexapod_env.eval.studies.law_study import run_study

    tuned = TunedBaseline(
        name="dynamic-nominal",
        env_id="HexapodLeg-v1",
        env_kwargs=controller_env_kwargs("dynamic", "nominal"),
        gain_factors=dict.fromkeys(GAIN_NAMES, 1.0) | {"lambda1": 2.0, "kv": 0.5},
    )
    save_tuned(tuned, tuned_path("dynamic", "nominal", tmp_path))
    fast, stepped = _scores_both_ways(
        lambda: run_study(["nominal"], [], episodes=1, tuned_dir=tmp_path, reps=20)
    )
    entries = fast["entries"]["nominal"]
    assert {"builtin (untuned)", "dynamic (tuned)"} <= set(entries)
    assert set(entries) == set(stepped["entries"]["nominal"])
    for label, entry in entries.items():
        assert entry["scores"] == stepped["entries"]["nominal"][label]["scores"], label
    assert entries["dynamic (tuned)"]["scores"] != entries["builtin (untuned)"]["scores"]


def test_fixed_action_is_the_policys_own_action():
    env = gym.make("HexapodLeg-v1")
    constant = ConstantActionPolicy(env, 0.25)
    action = fixed_action(constant, env)
    assert action.dtype == np.float32 and np.all(action == np.float32(0.25))
    zero = fixed_action(PaperHybridPolicy(env), env)
    assert zero.shape == env.action_space.shape and not zero.any()
