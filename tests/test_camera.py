"""Gymnasium's ``MujocoEnv`` camera conventions on both envs: ``camera_id`` alone selects that
camera, ``default_camera_config`` alone sets the free camera it configures, both ``camera_id``
and ``camera_name`` is Gymnasium's error, and the default frame is the ``"side"`` camera's as
before; ``xml_file`` is refused with the reason (MUJOCO_GL=egl, set in conftest)."""

from __future__ import annotations

import pickle

import gymnasium as gym
import numpy as np
import pytest

import hexapod_env  # noqa: F401

ENVS = ("HexapodLeg-v2", "Hexapod-v1")
SIZE = {"width": 64, "height": 48}
CONFIG = {"distance": 3.0, "azimuth": 45.0, "elevation": -20.0, "lookat": np.array([0, 0, 0.5])}


def _frame(env_id, **kwargs):
    env = gym.make(env_id, render_mode="rgb_array", **SIZE, **kwargs)
    env.reset(seed=0)
    frame = env.render()
    camera = env.unwrapped.mujoco_renderer.camera_id
    env.close()
    return frame, camera


@pytest.mark.parametrize("env_id", ENVS)
def test_camera_id_and_default_camera_config_as_in_mujoco_env(env_id):
    default, default_id = _frame(env_id)
    side, side_id = _frame(env_id, camera_name="side")
    assert default_id == side_id == 0 and np.array_equal(default, side)  # the default as before
    by_id, _ = _frame(env_id, camera_id=0)
    assert np.array_equal(by_id, default)
    perspective, perspective_id = _frame(env_id, camera_name="perspective")
    by_id, camera = _frame(env_id, camera_id=1)
    assert camera == perspective_id == 1 and np.array_equal(by_id, perspective)
    assert not np.array_equal(perspective, default)
    # default_camera_config alone: the free camera it configures (it was ignored)
    free, camera = _frame(env_id, default_camera_config=CONFIG)
    same, _ = _frame(env_id, camera_name=None, default_camera_config=CONFIG)
    assert camera == -1 and np.array_equal(free, same) and not np.array_equal(free, default)
    other, _ = _frame(env_id, default_camera_config={**CONFIG, "azimuth": 135.0})
    assert not np.array_equal(other, free)
    by_id, camera = _frame(env_id, camera_id=-1, default_camera_config=CONFIG)
    assert camera == -1 and np.array_equal(by_id, free)
    with pytest.raises(ValueError, match="Both `camera_id` and `camera_name` cannot be"):
        gym.make(env_id, camera_id=0, camera_name="side")
    with pytest.raises(ValueError, match="camera_id"):
        gym.make(env_id, camera_id=2)  # the models have two cameras


def test_a_camera_chosen_by_id_survives_pickling():
    env = gym.make("HexapodLeg-v2", render_mode="rgb_array", camera_id=1, **SIZE)
    copy = pickle.loads(pickle.dumps(env))
    for e in (env, copy):
        e.reset(seed=0)
    assert copy.unwrapped.mujoco_renderer.camera_id == 1
    assert np.array_equal(env.render(), copy.render())
    env.close()
    copy.close()


@pytest.mark.parametrize("env_id", ENVS)
def test_xml_file_is_refused_with_the_reason(env_id, tmp_path):
    with pytest.raises(TypeError, match="xml_file is not accepted: the MuJoCo model is built"):
        gym.make(env_id, xml_file=str(tmp_path / "robot.xml"))
