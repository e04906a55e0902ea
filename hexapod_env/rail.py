"""The rail mount: how the rest of the robot holds and moves the platform the leg carries, and
the share of its weight the leg takes in support."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hexapod_env.reference import Phase

__all__ = ["RailSupport", "load_share"]


def load_share(phase: np.ndarray, dt: float, ramp_in: float, ramp_out: float) -> np.ndarray:
    """Fraction of the platform's weight the leg carries, per tick, from the reference phase.

    0 in homing and swing; in support it ramps up linearly over ``ramp_in`` s after touchdown
    (the load transfer of the paper's touchdown dwell), stays 1, and ramps down over the last
    ``ramp_out`` s before lift-off.
    """
    support = np.asarray(phase) == Phase.SUPPORT
    n = len(support)
    k = np.arange(n)
    # index of the first tick of the support run each tick is in, and of its last tick
    first = np.maximum.accumulate(np.where(support & ~np.r_[False, support[:-1]], k, 0))
    last_flags = support & ~np.r_[support[1:], False]
    nxt = np.where(last_flags, k, n)
    last = np.minimum.accumulate(nxt[::-1])[::-1]
    since = (k - first) * dt
    # a support lasting to the end of the table has no lift-off to prepare for
    until = np.where(last == n - 1, math.inf, (last - k + 1) * dt)
    up = np.clip((since + dt) / ramp_in, 0.0, 1.0) if ramp_in > 0 else np.ones(n)
    down = np.clip(until / ramp_out, 0.0, 1.0) if ramp_out > 0 else np.ones(n)
    return np.where(support, up * down, 0.0)


@dataclass(frozen=True)
class RailSupport:
    """How the rest of the robot holds and moves the platform on a rail mount.

    Vertically, the rail actuator pushes ``(1 - share) (m g + kp (z0 - z) - kd z')``: when the
    leg is off the ground (share 0) the other legs hold the platform at its home height z0 = 0
    with a stiff spring-damper and its full weight; in support (share 1) they let go and the leg
    alone carries ``carried_mass`` (payload + its own mass). ``share`` ramps over ``ramp_in`` s
    after touchdown and ``ramp_out`` s before lift-off (:func:`load_share`). Horizontally, a stiff
    servo (``carriage_kp``, ``carriage_kd``) drives the carriage along the body motion a planted
    foot implies: the body moves forward at minus the foot reference's speed during support and
    stands still otherwise, so the body walks over its stance foot and the foot need not slip.
    """

    carried_mass: float
    kp: float = 20000.0  # N/m
    kd: float = 1500.0  # N s/m
    carriage_kp: float = 20000.0  # N/m
    carriage_kd: float = 2000.0  # N s/m
    ramp_in: float = 0.5  # s
    ramp_out: float = 0.2  # s
