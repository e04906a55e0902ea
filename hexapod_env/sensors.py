"""Foot sensor models on top of MuJoCo's raw readings (paper Sec. 5, Fig. 14-15).

The MJCF gives each foot a ``touch`` sensor (``foot_force``: the normal ground-reaction force,
N) and a ``rangefinder`` (``foot_proximity``: distance along the shank to the nearest surface,
m, -1 when nothing is within its cutoff). The paper simulates its proximity sensor as "the
calculated distance from the foot to the support surface ... to which a sinusoidal signal was
added to generate the measurement error"; its force sensor is the spring-damper contact of
Eq. 12. These models turn the raw readings into what the controller sees:

* proximity: the gap between the bottom of the foot and the ground, measured vertically
  (the slant range times the cosine between the ray and the world's down direction, minus the
  foot radius), plus the paper's sinusoidal error and optional white noise;
* force: the touch reading plus optional white noise, clipped to the sensor's range.

Noise is never drawn here from a hidden generator: callers pass standard-normal samples drawn
from their own seeded ``numpy.random.Generator`` (the env uses ``self.np_random``), so runs
reproduce exactly. Every function is vectorised over legs and time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["ForceSensorModel", "ProximitySensorModel"]


def _check(name: str, value: float, minimum: float = 0.0, strict: bool = False) -> None:
    ok = math.isfinite(value) and (value > minimum if strict else value >= minimum)
    if not ok:
        sign = ">" if strict else ">="
        raise ValueError(f"{name} must be finite and {sign} {minimum}, got {value!r}")


@dataclass(frozen=True)
class ProximitySensorModel:
    """Foot-to-ground gap with the paper's sinusoidal measurement error.

    ``gap = range * cos_down - foot_radius + amplitude sin(2 pi frequency t + phase)
    + noise_std * n``, with ``n ~ N(0, 1)``; a missing return (``range < 0``) reads
    ``max_range``. The paper does not give the error's amplitude or frequency; 2 mm at 7 Hz is
    the order of a cheap infrared/ultrasonic foot sensor and stays well inside the 6 mm
    decision band of :data:`hexapod_env.decision.neutrosophic.PROXIMITY_PROFILE`.
    """

    amplitude: float = 0.002  # m, sinusoidal error amplitude
    frequency: float = 7.0  # Hz
    phase: float = 0.0  # rad
    noise_std: float = 0.0  # m, white noise
    max_range: float = 2.0  # m, reading when the ray hits nothing (the rangefinder cutoff)
    foot_radius: float = 0.02  # m, from the ray origin (foot point) to the sole

    def __post_init__(self) -> None:
        _check("amplitude", self.amplitude)
        _check("frequency", self.frequency)
        _check("noise_std", self.noise_std)
        _check("max_range", self.max_range, strict=True)
        _check("foot_radius", self.foot_radius)
        if not math.isfinite(self.phase):
            raise ValueError("phase must be finite")

    def true_gap(self, raw_range, cos_down):
        """Noise-free vertical gap (m) from the rangefinder reading and the ray's tilt.

        Args:
            raw_range: MuJoCo rangefinder reading, m (-1: no surface within the cutoff).
            cos_down: cosine between the ray and the world's down direction (1: vertical).
        """
        raw_range = np.asarray(raw_range, dtype=float)
        cos_down = np.asarray(cos_down, dtype=float)
        hit = (raw_range >= 0.0) & (cos_down > 0.0)
        gap = np.where(hit, raw_range * cos_down - self.foot_radius, self.max_range)
        return np.minimum(gap, self.max_range)

    def measure(self, raw_range, cos_down, t, standard_normal=0.0):
        """What the sensor reports at time ``t`` (s): the gap plus the sinusoid and noise, m."""
        error = self.amplitude * np.sin(2.0 * math.pi * self.frequency * np.asarray(t) + self.phase)
        return (
            self.true_gap(raw_range, cos_down)
            + error
            + self.noise_std * np.asarray(standard_normal, dtype=float)
        )


@dataclass(frozen=True)
class ForceSensorModel:
    """Normal foot force: ``clip(touch + noise_std * n, -max_force, max_force)``, N."""

    noise_std: float = 0.0  # N, white noise
    max_force: float = 2000.0  # N, sensor range

    def __post_init__(self) -> None:
        _check("noise_std", self.noise_std)
        _check("max_force", self.max_force, strict=True)

    def measure(self, raw_force, standard_normal=0.0):
        """What the sensor reports for the MuJoCo touch reading ``raw_force`` (N)."""
        value = np.asarray(raw_force, dtype=float) + self.noise_std * np.asarray(
            standard_normal, dtype=float
        )
        return np.clip(value, -self.max_force, self.max_force)
