"""The stance force loop: each carrying foot's z moves against its load error, so the feet on the
ground share the weight as planned rather than as their position errors happen to split it.

With three or more feet down the split of the body's weight is statically indeterminate: the
planned shares (:func:`hexapod_env.load_sharing.share_load`, balanced about the centre of mass)
are one balanced set among many, and the legs' position loops settle on another, set by how far
each foot came down. Per tick, for each foot that carries (planned in support with a planned
load, and landed when the swing lands on the sensed ground), the loop integrates

    dz_i <- dz_i - gain * (F_i - L_i) * dt

(``F_i`` the measured foot force, ``L_i`` its planned load; paper z points down, so a foot
carrying too much is drawn up and one carrying too little pushed down), then removes the
offsets' mean over the carrying feet (the loop only redistributes: the body's height stays the
posture loop's) and clips each to +-``limit``. A foot that does not carry lets its offset decay
to 0 with the time constant ``decay_time`` (its swing returns to the plan). The offset is added
to the posture shift along the leg's paper z.

Pure numpy (:class:`StanceForceLoop`, the oracle); the compiled loop runs
:func:`hexapod_env.compiled.body_layer.stance_force_tick`, and the tests compare the two.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hexapod_env.settings import check_number

__all__ = ["StanceForceLoop", "StanceForceParams"]


@dataclass(frozen=True)
class StanceForceParams:
    """The loop's constants.

    Attributes:
        gain: m/(N s), the foot's z rate per newton of load error.
        limit: m, the largest offset.
        decay_time: s, the time constant with which a foot's offset returns to 0 while it does
            not carry.
    """

    gain: float = 1e-4
    limit: float = 0.01
    decay_time: float = 0.1

    def __post_init__(self) -> None:
        check_number("StanceForceParams.gain", self.gain, 0.0, False, 0.1)
        check_number("StanceForceParams.limit", self.limit, 0.0, False, 0.1)
        check_number("StanceForceParams.decay_time", self.decay_time, 0.0, True, 10.0)


class StanceForceLoop:
    """The loop over ``n_legs`` feet (state: ``offset`` (n_legs,), m, paper z)."""

    def __init__(self, params: StanceForceParams, dt: float, n_legs: int = 6):
        self.params = params
        self.dt = float(dt)
        self.offset = np.zeros(n_legs)

    def update(self, carrying: np.ndarray, force: np.ndarray, load: np.ndarray) -> np.ndarray:
        """One tick: the offsets (n_legs,) from which feet carry, their measured forces and
        planned loads (N)."""
        p = self.params
        carrying = np.asarray(carrying, bool)
        error = np.asarray(force, float) - np.asarray(load, float)
        decay = math.exp(-self.dt / p.decay_time)
        dz = np.where(carrying, self.offset - p.gain * error * self.dt, self.offset * decay)
        if carrying.any():
            dz = np.where(carrying, dz - dz[carrying].mean(), dz)
        self.offset = np.clip(dz, -p.limit, p.limit)
        return self.offset
