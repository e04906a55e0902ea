"""Every env of the project, in every control mode: the checks users and RL libraries rely on."""

from __future__ import annotations

import itertools
import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

import hexapod_env
from hexapod_env.envs import CONTROL_MODES
from hexapod_env.registration import PREVIOUS_BEHAVIOUR

ENVS = [(env_id, mode) for env_id in hexapod_env.ENV_IDS for mode in CONTROL_MODES]
# per-env kwargs that keep these tests fast: a hexapod tick costs ~6x the leg's, so its
# episodes are short (1 s standing, 1.5 s walking: 125 agent steps)
FAST = {"Hexapod-v0": {"walk_time": 1.5}, "Hexapod-v1": {"walk_time": 1.5}}
# the random-action fuzz: agent steps per env
FUZZ_STEPS = {"Hexapod-v0": 5_000, "Hexapod-v1": 5_000}
# Gymnasium's one warning for a previous version (hexapod_env.registration.PREVIOUS_BEHAVIOUR)
OUT_OF_DATE = "is out of date. You should consider upgrading"


def _make(env_id, **kwargs):
    return gym.make(env_id, **{**FAST.get(env_id, {}), **kwargs})


def _rollout(env, seed, steps, action_seed=0):
    """(obs, rewards, infos) of a seeded rollout with seeded random actions."""
    rng = np.random.default_rng(action_seed)
    obs, info = env.reset(seed=seed)
    out = [(obs, 0.0, info)]
    for _ in range(steps):
        action = rng.uniform(-1, 1, env.action_space.shape).astype(np.float32)
        obs, reward, terminated, truncated, info = env.step(action)
        out.append((obs, reward, info))
        if terminated or truncated:
            obs, info = env.reset()
    return out


@pytest.mark.parametrize(("env_id", "mode"), ENVS)
def test_gymnasium_and_sb3_check_env_without_warnings(env_id, mode):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        env = _make(env_id, control_mode=mode)
        # "human" needs a display; rgb_array and depth_array are tested in test_rendering
        check_env(env.unwrapped, skip_render_check=True)
        sb3_check_env(_make(env_id, control_mode=mode), warn=True)
        env.close()
    messages = [str(w.message) for w in caught]
    if env_id in PREVIOUS_BEHAVIOUR:  # gym.make warns that a newer version exists, nothing else
        assert messages and all(OUT_OF_DATE in m for m in messages), messages
        messages = []
    assert messages == []


@pytest.mark.parametrize(("env_id", "mode"), ENVS)
def test_reward_is_the_sum_of_its_terms(env_id, mode):
    env = _make(env_id, control_mode=mode)
    for _, reward, info in _rollout(env, 3, 60)[1:]:
        terms = [info[k] for k in info if k.startswith("reward_")]
        assert len(terms) == len(env.unwrapped.REWARD_TERMS) >= 4
        assert reward == pytest.approx(sum(terms), abs=1e-9)
        assert all(t <= 0 for t in terms)


@pytest.mark.parametrize(("env_id", "mode"), ENVS)
def test_same_seed_gives_bitwise_identical_trajectories(env_id, mode):
    kwargs = dict(control_mode=mode, force_noise_std=0.5, proximity_noise_std=0.001)
    runs = [_rollout(_make(env_id, **kwargs), 11, 80) for _ in range(2)]
    for (o1, r1, i1), (o2, r2, i2) in zip(*runs, strict=True):
        np.testing.assert_array_equal(o1, o2)
        assert r1 == r2
        np.testing.assert_array_equal(i1["foot_position"], i2["foot_position"])
    other = _rollout(_make(env_id, **kwargs), 12, 80)
    assert not np.array_equal(runs[0][-1][0], other[-1][0])  # another seed, another run


@pytest.mark.parametrize("env_id", hexapod_env.ENV_IDS)
def test_vector_envs_reproduce_single_envs(env_id):
    kwargs = dict(
        control_mode="residual", force_noise_std=0.5, reset_noise_scale=0.05, **FAST.get(env_id, {})
    )
    # "module:id" makes subprocess workers (forkserver) import hexapod_env, which registers it
    fns = [lambda: gym.make(f"hexapod_env:{env_id}", **kwargs) for _ in range(2)]
    shape = gym.make(env_id, **kwargs).action_space.shape
    actions = np.random.default_rng(0).uniform(-1, 1, (30, 2, *shape)).astype(np.float32)
    results = []
    for vec_cls in (DummyVecEnv, SubprocVecEnv):
        vec = vec_cls(fns)
        vec.seed(7)
        obs = [vec.reset()]
        for a in actions:
            obs.append(vec.step(a)[0])
        vec.close()
        results.append(np.array(obs))
    np.testing.assert_array_equal(results[0], results[1])
    single = gym.make(env_id, **kwargs)
    o, _ = single.reset(seed=8)  # DummyVecEnv seeds env i with seed + i
    seq = [o]
    for a in actions:
        seq.append(single.step(a[1])[0])
    np.testing.assert_array_equal(results[0][:, 1], np.array(seq))


@pytest.mark.parametrize("env_id", hexapod_env.ENV_IDS)
def test_env_pickles(env_id):
    env = _make(env_id, control_mode="gains", terrain="rough")
    clone = pickle.loads(pickle.dumps(env))
    a, b = _rollout(env, 5, 20), _rollout(clone, 5, 20)
    for (o1, r1, _), (o2, r2, _) in zip(a, b, strict=True):
        np.testing.assert_array_equal(o1, o2)
        assert r1 == r2


@pytest.mark.parametrize(("env_id", "mode"), ENVS)
def test_ten_thousand_random_steps_stay_finite(env_id, mode):
    env = _make(env_id, control_mode=mode, force_noise_std=1.0, push_force=50.0)
    rng = np.random.default_rng(1)
    env.reset(seed=0)
    episodes = 0
    for _ in range(FUZZ_STEPS.get(env_id, 10_000)):
        obs, reward, terminated, truncated, _ = env.step(
            rng.uniform(-1, 1, env.action_space.shape).astype(np.float32)
        )
        assert np.all(np.isfinite(obs)) and np.isfinite(reward)
        assert env.observation_space.contains(obs)
        if terminated or truncated:
            episodes += 1
            env.reset()
    assert episodes >= 1


@pytest.mark.parametrize("env_id", hexapod_env.ENV_IDS)
def test_observations_have_no_constant_entries_and_share_no_memory(env_id):
    # the hexapod: a command with every component, so no body entry is constant
    every = dict(lateral_speed=0.02, yaw_rate=0.05, walk_time=4.0)
    extra = {"Hexapod-v0": every, "Hexapod-v1": every}
    env = gym.make(env_id, control_mode="gains", reset_noise_scale=0.05, **extra.get(env_id, {}))
    out = _rollout(env, 0, 400 if env_id == "HexapodLeg-v1" else 200)  # homing, first step
    obs = np.array([o for o, _, _ in out])
    assert np.all(obs.std(axis=0) > 0), np.flatnonzero(obs.std(axis=0) == 0)
    for (a, _, _), (b, _, _) in itertools.pairwise(out):
        assert not np.shares_memory(a, b)


@pytest.mark.parametrize("env_id", ["HexapodLeg-v1"])  # the hexapod's: test_hexapod_env.py
@pytest.mark.parametrize("mode", ["gains", "residual"])
def test_zero_action_is_the_built_in_controller(env_id, mode):
    from hexapod_env.eval.studies.reproduce_paper import run_paper_experiment

    run = run_paper_experiment("paper")  # the built-in controller alone, same start
    env = gym.make(env_id, control_mode=mode, reset_noise_scale=0.0)
    env.reset(seed=0)
    zero = np.zeros(env.action_space.shape, np.float32)
    skip = env.unwrapped.frame_skip
    for k in range(1, 400):
        info = env.step(zero)[-1]
        np.testing.assert_array_equal(info["foot_position"], run.foot[k * skip - 1])


def test_info_carries_the_documented_keys():
    env = gym.make("HexapodLeg-v1")
    _, info = env.reset(seed=0)
    keys = {
        "reward_tracking",
        "reward_energy",
        "reward_switch",
        "reward_termination",
        "foot_error",
        "foot_error_x",
        "foot_error_y",
        "foot_error_z",
        "foot_position",
        "foot_reference",
        "active_law",
        "decided_law",
        "dsmt_masses",
        "phase",
        "contact",
        "switches",
        "diverged",
    }
    assert keys <= set(info)
    info = env.step(env.action_space.sample())[-1]
    assert keys <= set(info)


def test_episode_is_the_papers_experiment():
    env = gym.make("HexapodLeg-v1")
    env.reset(seed=0)
    steps, truncated = 0, False
    while not truncated:
        _, _, terminated, truncated, info = env.step(np.zeros(9, np.float32))
        steps += 1
        assert not terminated
    assert steps == hexapod_env.PAPER_EPISODE_STEPS == 1150
    assert info["time"] == pytest.approx(23.0)
    assert env.unwrapped.metadata["render_fps"] == round(1 / env.unwrapped.dt) == 50


# --- bad input --------------------------------------------------------------------------------
@pytest.mark.parametrize("env_id", hexapod_env.ENV_IDS)
def test_bad_actions_raise_clear_errors(env_id):
    env = _make(env_id, control_mode="residual")
    env.reset(seed=0)
    (n,) = env.action_space.shape
    for bad in (np.nan, np.inf):
        action = np.zeros(n, np.float32)
        action[1] = bad
        with pytest.raises(ValueError, match="NaN or inf"):
            env.step(action)
    with pytest.raises(ValueError, match=rf"shape \({n},\)"):
        env.step(np.zeros(n + 6, np.float32))


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"colour": "red"}, TypeError, "colour"),
        ({"control_mode": "joystick"}, ValueError, "gains"),
        ({"variant": "best"}, ValueError, "improved"),
        ({"switching_rule": "yager"}, ValueError, "pcr5"),
        ({"terrain": "ice"}, ValueError, "rough"),
        ({"mount": "ceiling"}, ValueError, "rail"),
        ({"frame_skip": 0}, ValueError, "frame_skip"),
        ({"payload_kg": 5.0}, ValueError, "rail"),
        ({"ground_stiffness": -1.0}, ValueError, "ground_stiffness"),
        ({"push_target": "platform"}, ValueError, "rail"),
        ({"reference_shape": "zigzag"}, ValueError, "smooth"),
        ({"backend": "gpu"}, ValueError, "python"),
        (
            {"mass_randomization": 1.0},
            ValueError,
            r"mass_randomization must be finite and in \[0, 1\)",
        ),
        ({"push_target": "head"}, ValueError, r"push_target must be one of \('foot', 'platform'\)"),
    ],
)
def test_bad_constructor_arguments_raise_clear_errors(kwargs, error, match):
    with pytest.raises(error, match=match):
        gym.make("HexapodLeg-v1", **kwargs)


@pytest.mark.parametrize("env_id", hexapod_env.ENV_IDS)
def test_divergence_ends_the_episode_cleanly(env_id):
    env = _make(env_id, control_mode="torque")
    env.reset(seed=0)
    zero = np.zeros(env.action_space.shape, np.float32)
    env.unwrapped.data.qvel[:] = 1e200  # a state MuJoCo cannot integrate
    obs, reward, terminated, truncated, info = env.step(zero)
    assert terminated and not truncated and info["diverged"]
    assert np.all(np.isfinite(obs)) and np.isfinite(reward)
    assert env.observation_space.contains(obs)
    assert info["reward_tracking"] == -env.unwrapped.step_tracking_penalty
    obs, info = env.reset(seed=1)  # and the env is usable again
    assert not info["diverged"] and np.all(np.isfinite(env.step(zero)[0]))


# --- scenarios --------------------------------------------------------------------------------
def test_terrain_is_drawn_from_the_reset_seed():
    env = gym.make("HexapodLeg-v1", terrain="rough").unwrapped
    env.reset(seed=1)
    a = env.model.hfield_data.copy()
    env.reset(seed=1)
    np.testing.assert_array_equal(env.model.hfield_data, a)
    env.reset(seed=2)
    assert not np.array_equal(env.model.hfield_data, a)
    step = gym.make("HexapodLeg-v1", terrain="step").unwrapped
    step.reset(seed=1)
    pos = step.model.geom("step").pos.copy()
    step.reset(seed=2)
    assert not np.array_equal(step.model.geom("step").pos, pos)


def test_mass_and_friction_randomisation_follow_the_seed():
    env = gym.make("HexapodLeg-v1", mass_randomization=0.2, friction_randomization=0.3).unwrapped
    segments = env._segment_bodies()
    nominal = env.scenario_runtime.nominal_mass.copy()
    env.reset(seed=3)
    m3 = env.model.body_mass.copy()
    assert not np.array_equal(m3[segments], nominal[segments])
    assert np.all(np.abs(m3[segments] / nominal[segments] - 1) <= 0.2 + 1e-12)
    env.reset(seed=3)
    np.testing.assert_array_equal(env.model.body_mass, m3)
    # the controller keeps the nominal model
    assert env.controller.params.m3 == 1.76


def test_rail_mount_carries_the_payload_and_pushes_act():
    env = gym.make(
        "HexapodLeg-v1",
        mount="rail",
        payload_kg=8.0,
        push_force=80.0,
        push_probability=5.0,
        push_target="platform",
    )
    env.reset(seed=0)
    forces, pushes = [], 0
    for _ in range(450):
        obs, _, terminated, truncated, info = env.step(np.zeros(9, np.float32))
        assert not (terminated or truncated)
        if info["phase"] == 2:
            forces.append(obs[13])
        pushes += info["push"]
    assert np.max(forces) > (8.0 + 3.26) * 9.81 * 0.9  # the leg carries the platform
    assert pushes > 0 and "platform_height" in info


@pytest.mark.parametrize("rule", ["dsm_classic", "pcr5", "dempster"])
@pytest.mark.parametrize("variant", ["paper", "improved"])
def test_every_rule_and_variant_walks_the_loaded_leg(rule, variant):
    """On the rail the foot force shows the load, so every rule sees support and switches."""
    env = gym.make(
        "HexapodLeg-v1", switching_rule=rule, variant=variant, mount="rail", payload_kg=5.0
    )
    env.reset(seed=0)
    errors, laws = [], []
    for _ in range(600):
        info = env.step(np.zeros(9, np.float32))[-1]
        errors.append(np.abs(info["foot_error"]).max())
        laws.append((info["phase"], info["active_law"]))
    assert max(errors) < 0.1
    assert info["switches"] >= 2
    support_dynamic = [law for phase, law in laws if phase == 2]
    assert np.mean(support_dynamic) > 0.8  # the dynamic law carries the load


@pytest.mark.parametrize("env_id", hexapod_env.ENV_IDS)
@pytest.mark.parametrize("backend", ["python", "numpy"])
def test_python_backend_runs_the_reference_loop_and_matches_numba(env_id, backend):
    kwargs = dict(control_mode="residual", force_noise_std=0.5, frame_skip=10)
    reference = _make(env_id, backend=backend, **kwargs).unwrapped
    # "python" and "numpy" are one backend: the Python loop with the numpy controller
    assert reference.sim.backend == reference.controller.backend == reference.backend == "python"
    compiled = _make(env_id, **kwargs).unwrapped
    assert compiled.controller.backend == compiled.sim.backend == "numba"
    runs = [_rollout(env, 4, 25) for env in (reference, compiled)]
    for (o1, r1, i1), (o2, r2, i2) in zip(*runs, strict=True):
        np.testing.assert_allclose(o1, o2, rtol=1e-5, atol=1e-6)  # float32 observations
        assert r1 == pytest.approx(r2, rel=1e-9, abs=1e-9)
        np.testing.assert_allclose(i1["foot_position"], i2["foot_position"], atol=1e-12)


@pytest.mark.parametrize("env_id", hexapod_env.ENV_IDS)
def test_reward_terms_come_by_name_and_sum_to_the_reward(env_id):
    env = _make(env_id, control_mode="torque").unwrapped
    REWARD_TERMS = env.REWARD_TERMS
    env.reset(seed=0)
    for _ in range(200):
        _, reward, terminated, truncated, info = env.step(
            np.ones(env.action_space.shape, np.float32)
        )
        # the step's (reward, reward_info), recomputed from the same accumulators
        switches = np.atleast_1d(info["switches"]) * 0
        total, terms = env.task.reward(env._last_step_ticks, switches, terminated)
        # the task's terms, without those of weight 0 (HexapodLeg-v1, Hexapod-v0: no contact)
        assert env.REWARD_TERMS == env.task.TERMS
        assert env.task.TERMS == tuple(t for t in env.TASK.TERMS if t in env.task.TERMS)
        assert ("reward_contact" in env.REWARD_TERMS) == (env.task.contact_weight > 0)
        assert tuple(terms) == REWARD_TERMS
        assert {k: info[k] for k in REWARD_TERMS} == terms
        assert reward == total == sum(terms.values())
        if terminated or truncated:
            break
    assert terminated and terms["reward_termination"] < 0  # every term was exercised


@pytest.mark.parametrize("env_id", ["HexapodLeg-v1"])  # the hexapod's: test_hexapod_env.py
def test_physics_readouts_match_the_raw_state(env_id):
    env = gym.make(env_id, mount="rail").unwrapped
    obs, info = env.reset(seed=2)
    physics = env.physics
    per_leg = obs.reshape(env.n_legs, -1)
    np.testing.assert_array_equal(per_leg[:, :3], physics.joint_angles().astype(np.float32))
    np.testing.assert_array_equal(physics.foot_position()[0], info["foot_position"])
    np.testing.assert_array_equal(physics.torque_limit(), env.controller.torque_limit[None])
    assert info["platform_height"] == physics.platform_height() == env.data.qpos[0]
    assert gym.make(env_id).unwrapped.physics.platform_height() is None  # fixed mount


@pytest.mark.parametrize("env_id", hexapod_env.ENV_IDS)
@pytest.mark.parametrize("law", ["kinematic", "dynamic", "threshold"])
def test_a_forced_law_runs_throughout_and_decided_law_reports_the_decision(env_id, law):
    # the leg on the rail, where the foot force shows the load; the hexapod carries its body
    extra = {"HexapodLeg-v1": {"mount": "rail"}, "HexapodLeg-v2": {"mount": "rail"}, **FAST}[env_id]
    env = gym.make(env_id, control_mode="residual", law=law, **extra)
    assert env.unwrapped.controller.forced_law == law
    env.reset(seed=0)
    zero = np.zeros(env.action_space.shape, np.float32)
    applied, decided = [], []
    for _ in range(450):  # homing, swing and the first support
        _, _, terminated, truncated, info = env.step(zero)
        ticks = env.unwrapped.last_step_ticks()
        applied.append(ticks["dynamic"][:, 0])
        decided.append(ticks["law"][:, 0])
        if law == "threshold":
            threshold = env.unwrapped.controller.force_profile.threshold
            np.testing.assert_array_equal(ticks["dynamic"][:, 0], ticks["force"][:, 0] > threshold)
        if terminated or truncated:
            break
    applied, decided = np.concatenate(applied), np.concatenate(decided)
    if law != "threshold":
        assert np.all(applied == float(law == "dynamic"))
    else:
        assert set(np.unique(applied)) == {0.0, 1.0} and np.sum(info["switches"]) > 0
    assert set(np.unique(decided)) == {0.0, 1.0}  # the decision kept running


@pytest.mark.parametrize("env_id", hexapod_env.ENV_IDS)
def test_forced_law_is_refused_where_the_action_replaces_the_controller(env_id):
    for mode in ("switch", "torque"):
        with pytest.raises(ValueError, match="law='decide'"):
            gym.make(env_id, control_mode=mode, law="dynamic")
        gym.make(env_id, control_mode=mode, law="decide")
    with pytest.raises(ValueError, match=r"law must be one of \('decide', 'kinematic', 'dyn"):
        gym.make(env_id, law="sliding")


@pytest.mark.parametrize(("env_id", "mode"), ENVS)
def test_an_action_changed_in_place_is_decoded_anew(env_id, mode):
    """The step reuses a decoded action only while its values stay the same: an action array
    the caller changes in place between steps, or a list, acts as a new array of its values."""
    sequence = [
        np.full(_make(env_id, control_mode=mode).action_space.shape, v)
        for v in (0.5, 0.5, -0.25, 0.5)
    ]
    runs = []
    for in_place in (False, True):
        env = _make(env_id, control_mode=mode)
        env.reset(seed=3)
        action = sequence[0].astype(np.float32)
        out = []
        for values in sequence:
            if in_place:
                action[:] = values  # the same array object, new values
            else:
                action = values.tolist()
            obs, reward, *_ = env.step(action)
            out.append((obs.tobytes(), reward))
        runs.append(out)
    assert runs[0] == runs[1]
