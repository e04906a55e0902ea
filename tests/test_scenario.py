"""The shared scenario (hexapod_env.scenario): checks, kwargs round trip, per-episode draws."""

from __future__ import annotations

import inspect

import gymnasium as gym
import numpy as np
import pytest

import hexapod_env
from hexapod_env.envs import HexapodEnv, HexapodLegEnv
from hexapod_env.layout import OBSERVATION_SIZE
from hexapod_env.scenario import REALISM_KWARGS, SETTINGS, Scenario

ENTRY_CLASSES = {
    env_id: HexapodLegEnv if env_id.startswith("HexapodLeg") else HexapodEnv
    for env_id in hexapod_env.ENV_IDS
}
# per-env kwargs that keep these tests fast (a hexapod tick costs ~6x the leg's) and the
# leg-only ones (its rail mount)
FAST = {"Hexapod-v0": {"walk_time": 1.5}, "Hexapod-v1": {"walk_time": 1.5}}


@pytest.mark.parametrize("env_id", hexapod_env.ENV_IDS)
def test_every_scenario_setting_is_an_env_kwarg_with_the_declared_default(env_id):
    """The one declaration (hexapod_env.scenario.SETTINGS), or the env's declared override."""
    cls = ENTRY_CLASSES[env_id]
    parameters = inspect.signature(cls).parameters
    own = {
        name: change["default"]
        for name, change in cls.SCENARIO_OVERRIDES.items()
        if "default" in change
    }
    for setting in SETTINGS:
        assert parameters[setting.name].default == own.get(setting.name, setting.default)
    env = gym.make(env_id).unwrapped
    # a previous version registers the scenario kwargs that restore it (PREVIOUS_BEHAVIOUR)
    registered = {k: v for k, v in gym.spec(env_id).kwargs.items() if k in Scenario.names()}
    assert env.scenario == Scenario(**{**own, **registered})


def test_kwargs_round_trip_and_unknown_names_are_refused():
    scenario = Scenario(terrain="rough", push_force=5, payload_range=[0.0, 2.0])
    assert scenario.payload_range == (0.0, 2.0) and isinstance(scenario.push_force, float)
    assert Scenario.from_kwargs(scenario.to_kwargs()) == scenario
    with pytest.raises(TypeError, match="unknown scenario kwargs \\['colour'\\]"):
        Scenario.from_kwargs({"colour": "red"})


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        (
            {"terrain": "ice"},
            r"terrain must be one of \('flat', 'rough', 'step', 'slope', 'stairs', 'mixed'\)",
        ),
        ({"roughness": 0.0}, r"roughness must be finite and in \(0, inf\)"),
        ({"ground_friction": -1}, r"ground_friction must be finite and in \(0, inf\)"),
        ({"force_noise_std": "0.1"}, "force_noise_std must be a number"),
        ({"push_force": True}, "push_force must be a number"),
        ({"push_duration": 0.0}, r"push_duration must be finite and in \(0, inf\)"),
        ({"friction_randomization": 1.0}, r"friction_randomization must be .* \[0, 1\)"),
        ({"push_target": 3}, "push_target must be a str"),
        ({"mass_error": 0.9}, r"mass_error must be a number in \[0, 0.5\]"),
        ({"payload_range": (3.0, 1.0)}, r"payload_range must be a pair \(lo, hi\)"),
        ({"ground_stiffness_range": (0.0, 1.0)}, r"ground_stiffness_range must be a pair"),
        ({"actuator_delay_ticks": 1.5}, r"actuator_delay_ticks must be an int in \[0, 100\]"),
    ],
)
def test_bad_values_name_the_allowed_range(kwargs, match):
    with pytest.raises(ValueError, match=match):
        Scenario(**kwargs)


def test_realism_kwargs_map_onto_realism_params():
    scenario = Scenario(payload_range=(1.0, 2.0), ground_damping_range=(50.0, 60.0))
    realism = scenario.realism
    assert realism.payload_kg == (1.0, 2.0) and realism.ground_damping == (50.0, 60.0)
    assert set(REALISM_KWARGS) <= set(Scenario.names())
    assert Scenario().realism.is_ideal


def test_an_off_scenario_draws_nothing_and_an_on_one_draws_from_the_seed():
    env = gym.make("HexapodLeg-v1").unwrapped
    env.reset(seed=0)
    rng = np.random.default_rng(3)
    state = rng.bit_generator.state
    env.scenario_runtime.randomize(rng)
    env.scenario_runtime.apply_realism(rng)
    assert rng.bit_generator.state == state  # nothing is on: no draw
    noisy = gym.make("HexapodLeg-v1", mass_randomization=0.3).unwrapped
    noisy.reset(seed=0)
    first = noisy.model.body_mass.copy()
    noisy.reset(seed=0)
    np.testing.assert_array_equal(noisy.model.body_mass, first)
    noisy.reset(seed=1)
    assert not np.array_equal(noisy.model.body_mass, first)


# --- model error and realism as env kwargs ------------------------------------------------------
ON = {
    "mass_error": 0.2,
    "inertia_error": 0.3,
    "length_error": 0.05,
    "payload_range": (1.0, 2.0),
    "joint_friction": (1.0, 2.0),
    "joint_damping": (1.0, 2.0),
    "actuator_lag": 0.01,
    "actuator_delay_ticks": 3,
    "sensor_latency_ticks": 3,
    "encoder_resolution": 0.002,
    "ground_stiffness_range": (2000.0, 3000.0),
    "ground_damping_range": (50.0, 80.0),
}


def _feet(env_id, steps=300, **kwargs):
    """Foot positions over homing, swing and touchdown (6 s; the hexapod: its short episode,
    standing and the first steps) with the built-in controller."""
    env = gym.make(env_id, frame_skip=20, **{**FAST.get(env_id, {}), **kwargs})
    env.reset(seed=0)
    zero = np.zeros(env.action_space.shape, np.float32)
    steps = min(steps, env.unwrapped.episode_steps)
    return np.array([env.step(zero)[-1]["foot_position"] for _ in range(steps)])


@pytest.fixture(scope="module")
def default_feet():
    return {env_id: _feet(env_id) for env_id in hexapod_env.ENV_IDS}


def test_on_values_cover_every_realism_kwarg():
    assert set(ON) == set(REALISM_KWARGS)


@pytest.mark.parametrize("env_id", hexapod_env.ENV_IDS)
@pytest.mark.parametrize("name", sorted(ON))
def test_each_realism_kwarg_changes_the_trajectory_and_reports_its_draw(env_id, name, default_feet):
    feet = _feet(env_id, **{name: ON[name]})
    assert np.abs(feet - default_feet[env_id]).max() > 1e-6, name
    _, info = gym.make(env_id, **FAST.get(env_id, {}), **{name: ON[name]}).reset(seed=0)
    assert "realism" in info
    off = {k: v for k, v in Scenario().to_kwargs().items() if k in REALISM_KWARGS}
    _, plain = gym.make(env_id, **FAST.get(env_id, {}), **off).reset(seed=0)
    assert "realism" not in plain  # the defaults, even spelled out: the ideal env


@pytest.mark.parametrize("env_id", hexapod_env.ENV_IDS)
def test_realism_zero_defaults_spelled_out_are_bitwise_the_plain_env(env_id, default_feet):
    off = {k: v for k, v in Scenario().to_kwargs().items() if k in REALISM_KWARGS}
    np.testing.assert_array_equal(_feet(env_id, **off), default_feet[env_id])


@pytest.mark.parametrize("env_id", hexapod_env.ENV_IDS)
def test_realism_leaves_the_seed_world_and_start_as_they_were(env_id):
    fast = FAST.get(env_id, {})
    plain = gym.make(env_id, terrain="rough", mass_randomization=0.2, **fast).unwrapped
    real = gym.make(env_id, terrain="rough", mass_randomization=0.2, **fast, **ON).unwrapped
    _, a = plain.reset(seed=5)
    _, b = real.reset(seed=5)
    np.testing.assert_array_equal(plain.model.hfield_data, real.model.hfield_data)
    np.testing.assert_array_equal(plain.data.qpos, real.data.qpos)
    segments = plain._segment_bodies()
    np.testing.assert_array_equal(
        plain.model.body_mass[segments[:2]], real.model.body_mass[segments[:2]]
    )  # the shank also carries the payload
    assert b["realism"]["payload_kg"][0] >= 1.0 and a["foot_position"] == pytest.approx(
        b["foot_position"], abs=0.1
    )


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"payload_range": (5.0, 1.0)}, r"payload_range must be a pair \(lo, hi\) with 0.0 <= lo"),
        ({"payload_range": 3.0}, "payload_range must be a pair"),
        ({"ground_stiffness_range": (0.0, 10.0)}, "ground_stiffness_range must be a pair"),
        ({"ground_damping_range": (1.0, 1e9)}, "ground_damping_range must be a pair"),
        ({"mass_error": -0.1}, r"mass_error must be a number in \[0, 0.5\]"),
        ({"length_error": 0.5}, r"length_error must be a number in \[0, 0.1\]"),
        ({"actuator_lag": 1.0}, r"actuator_lag must be a number in \[0, 0.1\]"),
        ({"encoder_resolution": True}, "encoder_resolution must be a number"),
        ({"sensor_latency_ticks": 2.0}, r"sensor_latency_ticks must be an int in \[0, 100\]"),
        ({"actuator_delay_ticks": 101}, r"actuator_delay_ticks must be an int in \[0, 100\]"),
        ({"joint_friction": (0.0, 60.0)}, "joint_friction must be a pair"),
    ],
)
def test_bad_realism_kwargs_name_the_allowed_range(kwargs, match):
    with pytest.raises(ValueError, match=match):
        gym.make("HexapodLeg-v1", **kwargs)


@pytest.mark.parametrize("env_id", hexapod_env.ENV_IDS)
def test_every_kwarg_round_trips_through_pickle(env_id):
    import pickle

    parameters = [
        p
        for p in inspect.signature(ENTRY_CLASSES[env_id]).parameters.values()
        if p.kind != p.VAR_KEYWORD
    ]
    own = {"HexapodLeg-v1": {"mount": "rail"}, "HexapodLeg-v2": {"mount": "rail"}, **FAST}[env_id]
    kwargs = dict(ON, **own, law="threshold", terrain="step", push_force=5.0)
    env = gym.make(env_id, **kwargs).unwrapped
    assert set(env._ezpickle_kwargs) >= {p.name for p in parameters}
    clone = pickle.loads(pickle.dumps(env))
    for p in parameters:
        assert clone._ezpickle_kwargs[p.name] == env._ezpickle_kwargs[p.name], p.name
    assert clone.scenario == env.scenario and clone.controller.forced_law == "threshold"
    zero = np.zeros(env.action_space.shape, np.float32)
    for e in (env, clone):
        e.reset(seed=1)
    for _ in range(30):
        np.testing.assert_array_equal(env.step(zero)[0], clone.step(zero)[0])


@pytest.mark.parametrize("env_id", hexapod_env.ENV_IDS)
@pytest.mark.parametrize(
    "chain",
    [{"encoder_resolution": 0.004}, {"sensor_latency_ticks": 7}, {"sensor_latency_ticks": 25}],
    ids=["encoder", "latency7", "latency25"],
)
def test_observed_joints_are_what_the_controller_reads_next(env_id, chain):
    fast = FAST.get(env_id, {})
    env = gym.make(env_id, frame_skip=20, reset_noise_scale=0.05, **fast, **chain).unwrapped
    obs, _ = env.reset(seed=3)
    zero = np.zeros(env.action_space.shape, np.float32)
    differs = False
    for _ in range(60):
        q_obs = obs[: env.n_legs * OBSERVATION_SIZE].reshape(env.n_legs, -1)[:, :3]
        true_q = env.physics.joint_angles().astype(np.float32)
        obs = env.step(zero)[0]
        seen = env.last_step_ticks()["joint_angles"][0]  # first tick of this step
        np.testing.assert_array_equal(q_obs, seen.astype(np.float32))
        differs = differs or not np.array_equal(q_obs, true_q)
    assert differs  # and that is not the true state
    if "encoder_resolution" in chain:
        steps = env.physics.joint_angles() / 0.004
        q_obs = obs[: env.n_legs * OBSERVATION_SIZE].reshape(env.n_legs, -1)[:, :3]
        np.testing.assert_allclose(q_obs, (np.floor(steps + 0.5) * 0.004).astype(np.float32))
