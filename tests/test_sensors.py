"""Sensor models: the paper's sinusoidal proximity error, noise scaling, ranges, validation."""

from __future__ import annotations

import numpy as np
import pytest

from hexapod_env.sensors import ForceSensorModel, ProximitySensorModel


def test_proximity_adds_the_sinusoid_and_scaled_noise():
    model = ProximitySensorModel(amplitude=0.002, frequency=7.0, noise_std=0.001, foot_radius=0.02)
    t = np.linspace(0.0, 1.0, 1001)
    clean = model.measure(np.full_like(t, 0.12), 1.0, t)
    np.testing.assert_allclose(clean, 0.1 + 0.002 * np.sin(2 * np.pi * 7.0 * t), atol=1e-15)
    noisy = model.measure(0.12, 1.0, 0.0, standard_normal=2.0)
    assert noisy == pytest.approx(0.1 + 0.002)


def test_proximity_projects_a_slanted_ray_onto_the_vertical():
    model = ProximitySensorModel(amplitude=0.0, foot_radius=0.02)
    assert model.true_gap(0.2, 0.5) == pytest.approx(0.08)


def test_proximity_without_return_reads_max_range():
    model = ProximitySensorModel(amplitude=0.0, max_range=1.5)
    np.testing.assert_array_equal(model.true_gap([-1.0, 0.5], [1.0, -0.2]), [1.5, 1.5])


def test_force_noise_and_clipping():
    model = ForceSensorModel(noise_std=0.5, max_force=100.0)
    assert model.measure(10.0, standard_normal=-2.0) == pytest.approx(9.0)
    assert model.measure(500.0) == 100.0
    assert ForceSensorModel().measure(3.25) == 3.25


def test_seeded_noise_reproduces():
    model = ForceSensorModel(noise_std=1.0)
    a = model.measure(np.zeros(5), np.random.default_rng(3).standard_normal(5))
    b = model.measure(np.zeros(5), np.random.default_rng(3).standard_normal(5))
    np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize(
    ("cls", "kwargs", "match"),
    [
        (ProximitySensorModel, {"noise_std": -1.0}, "noise_std"),
        (ProximitySensorModel, {"max_range": 0.0}, "max_range"),
        (ProximitySensorModel, {"phase": float("inf")}, "phase"),
        (ForceSensorModel, {"noise_std": float("nan")}, "noise_std"),
    ],
)
def test_bad_sensor_parameters_are_rejected(cls, kwargs, match):
    with pytest.raises(ValueError, match=match):
        cls(**kwargs)
