"""Two versions of each env: the current one is the class's defaults, the previous one the same
class with the registered kwargs of ``PREVIOUS_BEHAVIOUR`` (hexapod_env.registration)."""

from __future__ import annotations

import gymnasium as gym
import pytest

import hexapod_env
from hexapod_env.registration import CURRENT_VERSION, PREVIOUS_BEHAVIOUR, VERSIONS


def _env_class(env_id: str):
    return gym.envs.registration.load_env_creator(gym.spec(env_id).entry_point)


def test_every_version_is_registered_with_its_kwargs():
    assert set(hexapod_env.ENV_IDS) == set(VERSIONS)
    assert set(CURRENT_VERSION.values()) | set(PREVIOUS_BEHAVIOUR) == set(VERSIONS)
    for env_id, (entry_point, kwargs) in VERSIONS.items():
        spec = gym.spec(env_id)
        assert spec.entry_point == entry_point
        assert spec.kwargs == kwargs
        assert spec.max_episode_steps is None


@pytest.mark.parametrize("previous", sorted(PREVIOUS_BEHAVIOUR))
def test_previous_behaviour_is_kwargs_of_the_class_that_differ_from_its_defaults(previous):
    cls = _env_class(previous)
    current = next(i for i in CURRENT_VERSION.values() if VERSIONS[i][0] == VERSIONS[previous][0])
    assert VERSIONS[current][1] == {}, "the current version is the class's defaults"
    history = cls.__doc__.split("## Version History", 1)[1]
    assert f'"{current}"' in history and f'"{previous}"' in history
    for name, value in PREVIOUS_BEHAVIOUR[previous].items():
        setting = cls.ARGUMENTS[name]  # a real kwarg
        assert setting.check(value) == value
        assert setting.default != value, f"{name}: the previous value is the default"
        assert f"`{name}`" in history, f"the Version History does not name {name}"


@pytest.mark.parametrize("previous", sorted(PREVIOUS_BEHAVIOUR))
def test_a_kwarg_passed_to_make_overrides_the_registered_one(previous):
    env = gym.make(previous, frame_skip=10, **PREVIOUS_BEHAVIOUR[previous])
    try:
        assert env.unwrapped.arguments.frame_skip == 10
        for name, value in PREVIOUS_BEHAVIOUR[previous].items():
            assert getattr(env.unwrapped.arguments, name, value) == value
    finally:
        env.close()
