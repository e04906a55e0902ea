"""Headless rendering (MUJOCO_GL=egl, set in conftest), video recording, and close()."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.wrappers import RecordVideo

import hexapod_env


@pytest.mark.parametrize("env_id", hexapod_env.ENV_IDS)
def test_rgb_and_depth_arrays(env_id):
    fast = {"walk_time": 1.5} if env_id.startswith("Hexapod-") else {}
    env = gym.make(env_id, render_mode="rgb_array", width=320, height=240, **fast)
    env.reset(seed=0)
    first = env.render()
    for _ in range(25):
        env.step(env.action_space.sample())
    frame = env.render()
    assert frame.shape == (240, 320, 3) and frame.dtype == np.uint8
    assert frame.std() > 5 and not np.array_equal(first, frame)  # a scene, and it moved
    env.close()
    depth = gym.make(env_id, render_mode="depth_array", width=160, height=120, **fast)
    depth.reset(seed=0)
    assert depth.render().shape == (120, 160)
    depth.close()


def test_close_releases_the_renderer():
    env = gym.make("HexapodLeg-v1", render_mode="rgb_array", width=64, height=48)
    env.reset(seed=0)
    env.render()
    renderer = env.unwrapped.mujoco_renderer
    viewer = renderer.viewer
    assert viewer is not None and viewer.opengl_context._context is not None
    env.close()
    assert viewer.opengl_context._context is None  # the GL context is freed
    assert not renderer._viewers and renderer.viewer is None


def test_record_video(tmp_path):
    env = gym.make("HexapodLeg-v1", render_mode="rgb_array", width=160, height=120)
    folder = tmp_path / "videos"
    env = RecordVideo(env, str(folder), episode_trigger=lambda e: True, video_length=40)
    env.reset(seed=0)
    for _ in range(45):
        env.step(env.action_space.sample())
    env.close()
    videos = list(folder.glob("*.mp4"))
    assert videos and videos[0].stat().st_size > 1000


def test_rough_terrain_renders():
    env = gym.make("HexapodLeg-v1", terrain="rough", render_mode="rgb_array", width=64, height=48)
    env.reset(seed=0)
    env.render()
    env.reset(seed=1)  # new heightfield, uploaded to the live context
    assert env.render().shape == (48, 64, 3)
    env.close()


def test_human_rendering_without_a_display_is_a_clear_error(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    with pytest.raises(ValueError, match="display"):
        gym.make("HexapodLeg-v1", render_mode="human")


def test_check_env_headless_says_to_skip_the_render_check(monkeypatch):
    from gymnasium.utils.env_checker import check_env

    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    with pytest.raises(ValueError, match="skip_render_check=True"):
        check_env(gym.make("HexapodLeg-v1").unwrapped)
