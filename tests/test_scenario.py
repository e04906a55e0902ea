"""The shared scenario (hexapod_env.scenario): checks, kwargs round trip, per-episode draws."""

from __future__ import annotations

import inspect

import gymnasium as gym
import numpy as np
import pytest

import hexapod_env
from hexapod_env.envs import HexapodLegEnv
from hexapod_env.scenario import REALISM_KWARGS, Scenario

ENTRY_CLASSES = {"HexapodLeg-v1": HexapodLegEnv}


@pytest.mark.parametrize("env_id", hexapod_env.ENV_IDS)
def test_every_scenario_kwarg_is_an_env_kwarg_with_the_same_default(env_id):
    parameters = inspect.signature(ENTRY_CLASSES[env_id]).parameters
    defaults = Scenario().to_kwargs()
    for name, default in defaults.items():
        if name in REALISM_KWARGS:  # not env kwargs yet
            continue
        assert name in parameters, name
        assert parameters[name].default == default, name
    env = gym.make(env_id).unwrapped
    assert env.scenario == Scenario()


def test_kwargs_round_trip_and_unknown_names_are_refused():
    scenario = Scenario(terrain="rough", push_force=5, payload_range=[0.0, 2.0])
    assert scenario.payload_range == (0.0, 2.0) and isinstance(scenario.push_force, float)
    assert Scenario.from_kwargs(scenario.to_kwargs()) == scenario
    with pytest.raises(TypeError, match="unknown scenario kwargs \\['colour'\\]"):
        Scenario.from_kwargs({"colour": "red"})


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"terrain": "ice"}, r"terrain must be one of \('flat', 'rough', 'step'\)"),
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
