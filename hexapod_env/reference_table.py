"""The leg's per-tick reference table: the foot reference of :mod:`hexapod_env.reference`
sampled at every tick, with the joint reference from the analytic IK, in the row layout
:data:`hexapod_env.layout.REFERENCE` the controller reads."""

from __future__ import annotations

import functools
import math

import numpy as np

from hexapod_env import layout
from hexapod_env.kinematics import joint_space_reference
from hexapod_env.reference import FootReference
from hexapod_env.robot import LegParams

__all__ = ["reference_table"]


def _rows(reference: FootReference, t: np.ndarray, params: LegParams, knee: int) -> np.ndarray:
    sample = reference.sample(t)
    q, qd, qdd = joint_space_reference(
        sample.position, sample.velocity, sample.acceleration, params, knee
    )
    rows = np.zeros((len(t), layout.REF_SIZE))  # R_LOAD, R_SHIFT: 0 (no body layer)
    rows[:, layout.R_POS : layout.R_POS + 3] = sample.position
    rows[:, layout.R_Q : layout.R_Q + 3] = q
    rows[:, layout.R_QD : layout.R_QD + 3] = qd
    rows[:, layout.R_QDD : layout.R_QDD + 3] = qdd
    rows[:, layout.R_PHASE] = sample.phase
    rows[:, layout.R_CYCLE] = sample.cycle_phase
    return rows


@functools.lru_cache(maxsize=32)
def _stepping_rows(
    gait, phase_offset: float, params: LegParams, dt: float, n0: int, n: int, knee: int
):
    """Rows of ticks n0..n-1 (all after homing): they do not depend on where homing starts,
    so every reset of an env reuses them."""
    rows = _rows(
        FootReference(gait, phase_offset=phase_offset), np.arange(n0, n) * dt, params, knee
    )
    rows.flags.writeable = False
    return rows


def reference_table(
    references: list[FootReference], params: LegParams, dt: float, knee: int = 1
) -> np.ndarray:
    """Per-tick reference rows (n_ticks, n_legs, layout.REF_SIZE) over the gait's duration:
    foot position, joint reference q, q', q'' (analytic IK), phase and cycle position."""
    n_ticks = round(max(r.duration for r in references) / dt) + 1
    table = np.empty((n_ticks, len(references), layout.REF_SIZE))
    for leg, ref in enumerate(references):
        n_home = min(math.ceil(ref.gait.homing_time / dt - 1e-9), n_ticks)
        table[:n_home, leg] = _rows(ref, np.arange(n_home) * dt, params, knee)
        table[n_home:, leg] = _stepping_rows(
            ref.gait, ref.phase_offset, params, dt, n_home, n_ticks, knee
        )
    return table
