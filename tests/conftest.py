"""Shared fixtures: seeded generators and random leg postures within the joint ranges."""

from __future__ import annotations

import os

# headless rendering (software EGL); must be set before MuJoCo creates a GL context
os.environ.setdefault("MUJOCO_GL", "egl")

# Every Ray runtime a test starts, in-process or in a subprocess, stays on loopback and sends no
# usage stats (whose report probes the cloud metadata address 169.254.169.254). Ray reads the
# loopback switch when it is first imported, so it is set here, before any test module is
# collected; the session fixture below keeps both in force for the whole run.
os.environ["RAY_USAGE_STATS_ENABLED"] = "0"
os.environ["RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"] = "0"

import numpy as np
import pytest

from hexapod_env.robot import LegParams

RAY_TEST_ENV = {"RAY_USAGE_STATS_ENABLED": "0", "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER": "0"}

# joint ranges of assets/leg/leg.xml (coxa, femur, tibia), rad
JOINT_RANGE = np.array([[-1.5708, 1.5708], [-2.0944, 2.0944], [-0.35, 2.8]])


@pytest.fixture(scope="session", autouse=True)
def ray_stays_local():
    """RAY_TEST_ENV in ``os.environ`` for the whole session (inherited by every subprocess)."""
    with pytest.MonkeyPatch.context() as mp:
        for name, value in RAY_TEST_ENV.items():
            mp.setenv(name, value)
        yield


@pytest.fixture(scope="session", autouse=True)
def sb3_logs_stay_in_the_session(tmp_path_factory):
    """Stable-Baselines3 makes an ``SB3-<date>`` folder in the system's temp directory for
    every ``learn`` without a TensorBoard log (its ``configure``): ``SB3_LOGDIR`` puts it in
    the session's own temporary tree instead, which pytest cleans up."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("SB3_LOGDIR", str(tmp_path_factory.mktemp("sb3_logs")))
        yield


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20221003)


def random_postures(rng: np.random.Generator, n: int, margin: float = 0.05) -> np.ndarray:
    """n joint configurations uniformly inside the joint ranges (shrunk by ``margin`` rad)."""
    lo, hi = JOINT_RANGE[:, 0] + margin, JOINT_RANGE[:, 1] - margin
    return rng.uniform(lo, hi, size=(n, 3))


@pytest.fixture
def params() -> LegParams:
    return LegParams()
