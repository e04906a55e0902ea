"""Gains of the two control laws, as data, in one place.

The paper names the gains (PI loops of the kinematic law, Sec. 5.1; lambda1, lambda2, Kv, K and
the boundary layer phi of the sliding-mode law, Sec. 5.2, Eq. 28-36) but gives no values: "The
values of lambda1, lambda2, K, and Kv were adjusted to better position the mobile walking robot
foot." Ours were tuned on the paper's experiment (``python -m hexapod_env.eval.reproduce_paper``)
for the Table 1 leg, per joint (coxa, femur, tibia), against these design targets:

* kinematic law: speed loop ~50 rad/s bandwidth on the femur (kp / H22 with H22 ~ 1.3 kg m^2),
  position loop 10x slower (10 rad/s) so the cascade is well separated at the 1 kHz tick;
* sliding-mode law: a critically damped sliding surface (lambda1^2 = 4 lambda2, poles at
  -10 rad/s), Kv for ~30 rad/s closed-loop stiffness on the femur, and a switching gain that
  covers a few N m of model error, smoothed over a 0.5 rad/s boundary layer.

``GAIN_NAMES`` is the layout the env's ``"gains"`` action mode scales, one factor per name,
shared by the three joints.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from hexapod_env.layout import GAINS

__all__ = ["GAIN_NAMES", "ControllerGains", "KinematicGains", "SlidingModeGains"]

Vec3 = tuple[float, float, float]


def _vec3(name: str, value, positive: bool = True) -> None:
    arr = np.asarray(value, dtype=float)
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be 3 finite numbers (coxa, femur, tibia), got {value!r}")
    if positive and np.any(arr <= 0):
        raise ValueError(f"{name} must be > 0 for every joint, got {value!r}")


@dataclass(frozen=True)
class KinematicGains:
    """The kinematic law's cascade (Sec. 5.1, Fig. 6): IK error -> PI -> speed reference ->
    PI -> torque."""

    position_kp: Vec3 = (10.0, 10.0, 10.0)  # 1/s: speed reference per rad of IK error
    position_ki: Vec3 = (10.0, 10.0, 10.0)  # 1/s^2
    speed_kp: Vec3 = (15.0, 60.0, 20.0)  # N m s/rad
    speed_ki: Vec3 = (150.0, 600.0, 200.0)  # N m/rad
    speed_limit: float = 4.0  # rad/s, clamp of the speed reference

    def __post_init__(self) -> None:
        for f in fields(self):
            if f.name != "speed_limit":
                _vec3(f"KinematicGains.{f.name}", getattr(self, f.name))
        if not (math.isfinite(self.speed_limit) and self.speed_limit > 0):
            raise ValueError(f"KinematicGains.speed_limit must be > 0, got {self.speed_limit!r}")


@dataclass(frozen=True)
class SlidingModeGains:
    """The dynamic law (Sec. 5.2): s = e' + lambda1 e + lambda2 int(e) (Eq. 28) and
    tau = f_hat + Kv s + K (K_fuzzy / 50) sat(s / phi) (Eq. 31, 36, 17)."""

    lambda1: Vec3 = (20.0, 20.0, 20.0)  # 1/s
    lambda2: Vec3 = (100.0, 100.0, 100.0)  # 1/s^2
    kv: Vec3 = (5.0, 60.0, 20.0)  # N m s/rad
    k_switch: Vec3 = (0.5, 4.0, 2.0)  # N m, at the fuzzy gain's minimum (K_fuzzy = 50)
    phi: Vec3 = (0.5, 0.5, 0.5)  # rad/s, boundary layer of sat(s / phi)
    sdot_filter: float = 0.01  # s, time constant of the low-pass on s' fed to the fuzzy gain

    def __post_init__(self) -> None:
        for f in fields(self):
            if f.name != "sdot_filter":
                _vec3(f"SlidingModeGains.{f.name}", getattr(self, f.name))
        if not (math.isfinite(self.sdot_filter) and self.sdot_filter >= 0):
            raise ValueError("SlidingModeGains.sdot_filter must be >= 0")


GAIN_NAMES = GAINS.names  # the rows of hexapod_env.layout.GAINS (the kernel's G_* offsets)
"""Scalable gains, in the row order of :meth:`ControllerGains.as_array`."""


@dataclass(frozen=True)
class ControllerGains:
    """Both laws' gains."""

    kinematic: KinematicGains = KinematicGains()
    sliding: SlidingModeGains = SlidingModeGains()

    def as_array(self) -> np.ndarray:
        """The scalable gains as a (len(GAIN_NAMES), 3) array, rows in GAIN_NAMES order."""
        rows = []
        for name in GAIN_NAMES:
            source = self.kinematic if hasattr(self.kinematic, name) else self.sliding
            rows.append(np.asarray(getattr(source, name), dtype=float))
        return np.stack(rows)

    @classmethod
    def from_array(cls, values: np.ndarray, like: ControllerGains | None = None) -> ControllerGains:
        """Inverse of :meth:`as_array` (non-scalable settings are taken from ``like``)."""
        like = like or cls()
        values = np.asarray(values, dtype=float)
        if values.shape != (len(GAIN_NAMES), 3):
            raise ValueError(
                f"gain array must have shape ({len(GAIN_NAMES)}, 3), got {values.shape}"
            )
        kin = {n: tuple(values[i]) for i, n in enumerate(GAIN_NAMES) if hasattr(like.kinematic, n)}
        smc = {n: tuple(values[i]) for i, n in enumerate(GAIN_NAMES) if hasattr(like.sliding, n)}
        return cls(
            KinematicGains(**kin, speed_limit=like.kinematic.speed_limit),
            SlidingModeGains(**smc, sdot_filter=like.sliding.sdot_filter),
        )
