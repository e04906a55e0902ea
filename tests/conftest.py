"""Shared fixtures: seeded generators and random leg postures within the joint ranges."""

from __future__ import annotations

import os

# headless rendering (software EGL); must be set before MuJoCo creates a GL context
os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np
import pytest

from hexapod_env.robot import LegParams

# joint ranges of assets/leg/leg.xml (coxa, femur, tibia), rad
JOINT_RANGE = np.array([[-1.5708, 1.5708], [-2.0944, 2.0944], [-0.35, 2.8]])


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
