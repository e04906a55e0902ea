"""The hexapod's physics under MuJoCo Warp on Warp's CPU device against MuJoCo C (issue 23,
item 3): 200 steps from the ``home`` keyframe, qpos within 1e-4 world by world (float32 against
float64), in a batch whose worlds stay different. Needs the optional ``gpu`` extra; the first run
compiles Warp's kernels (about a minute on two cores), later runs load them from Warp's cache."""

from __future__ import annotations

import sys

import numpy as np
import pytest

from hexapod_env import warp_physics
from hexapod_env.assets import load_hexapod

TOLERANCE = 1e-4  # rad or m: float32 (Warp) against float64 (C) over 200 steps
N_STEPS = 200


def test_without_the_extra_the_error_names_it_and_its_install_line(monkeypatch):
    monkeypatch.setitem(sys.modules, "warp", None)  # `import warp` now raises ImportError
    monkeypatch.setitem(sys.modules, "mujoco_warp", None)
    model = load_hexapod()
    qpos0, qvel0 = warp_physics.initial_states(model, 2)
    with pytest.raises(ImportError, match=r"'gpu' extra.*pip install \"hexapod_env\[gpu\]\""):
        warp_physics.step_worlds(model, qpos0, qvel0, 1)


@pytest.fixture(scope="module")
def warp_installed():
    pytest.importorskip(
        "mujoco_warp", reason='MuJoCo Warp is in the optional extra: pip install "hexapod_env[gpu]"'
    )


@pytest.mark.slow
def test_zero_ctrl_from_home_matches_mujoco_c(warp_installed):
    result = warp_physics.compare_with_mujoco(load_hexapod(), n_worlds=8, n_steps=N_STEPS)
    assert result.qpos_warp.shape == (8, 25)
    assert result.max_abs_qpos_diff < TOLERANCE, result.abs_qpos_diff
    # it moved: with zero torque the legs give way and the body sinks by ~0.2 m
    assert np.all(result.qpos_mujoco[:, 2] < load_hexapod().key("home").qpos[2] - 0.1)


# the worlds of one batch: (weight carried by the standing torques, torso velocity dof, m/s or
# rad/s); dofs of the free joint: 0-2 linear, 3-5 angular
WORLDS = {
    "standing, a quarter of the weight": (0.25, None, 0.0),
    "standing, half the weight": (0.5, None, 0.0),
    "standing": (1.0, None, 0.0),
    "pushing up with 1.5 times the weight": (1.5, None, 0.0),
    "dropped onto its feet at 0.1 m/s": (1.0, 2, -0.1),
    "lifted off its feet at 0.1 m/s": (1.0, 2, 0.1),
    "turning at 0.3 rad/s": (1.0, 5, 0.3),
    "zero torque: the legs give way": (0.0, None, 0.0),
}


@pytest.mark.slow
def test_a_batch_of_different_worlds_matches_mujoco_c_world_by_world(warp_installed):
    model = load_hexapod()
    # home with the feet 1 um into the floor: at the keyframe's distance 0, float32 rounds
    # the six contacts in and float64 out (C against itself started 0.1 um lower: 1e-3 apart)
    qpos0, qvel0 = warp_physics.initial_states(model, len(WORLDS), lower_by=1e-6)
    stand = warp_physics.standing_ctrl(model, qpos0[0])
    ctrl = np.array([scale * stand for scale, _, _ in WORLDS.values()])
    for world, (_, dof, speed) in enumerate(WORLDS.values()):
        if dof is not None:
            qvel0[world, dof] = speed
    qpos_warp = warp_physics.step_worlds(model, qpos0, qvel0, N_STEPS, ctrl)
    qpos_c = warp_physics.step_worlds_mujoco(model, qpos0, qvel0, N_STEPS, ctrl)
    diff = dict(zip(WORLDS, np.abs(qpos_warp - qpos_c).max(axis=1), strict=True))
    assert max(diff.values()) < TOLERANCE, diff
    # the batch is real: every world went its own way, far beyond the tolerance, in both engines
    for qpos in (qpos_warp, qpos_c):
        apart = np.abs(qpos[:, None] - qpos[None]).max(axis=2)
        assert apart[~np.eye(len(qpos), dtype=bool)].min() > 100 * TOLERANCE
