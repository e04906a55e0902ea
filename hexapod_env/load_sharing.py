"""The robot's weight and its share on each foot in support.

:func:`robot_weight` is what the feet carry together; :func:`share_load` splits it among the
legs in support so that forces and moments about the centre of mass balance: the per-leg force
the dynamic law's feed-forward ``J^T (0, 0, F)`` can use (``load_feed_forward="plan"``).
Pure numpy; :mod:`hexapod_env.compiled.walk_plan` has its compiled twin.
"""

from __future__ import annotations

import math

import numpy as np

from hexapod_env.body_frames import N_LEGS
from hexapod_env.robot import GRAVITY, BodyParams, LegParams

__all__ = ["model_com_xy", "robot_weight", "share_load"]


def robot_weight(
    body: BodyParams = BodyParams(),
    leg: LegParams = LegParams(),
    payload_kg: float = 0.0,
    gravity: float = GRAVITY,
) -> float:
    """Weight the feet carry together, N: body modules, six legs and the payload.

    The legs count too: a leg's own segments are in its dynamic model G(q) as if it hung from
    the hip, so the ground force under a support foot is its share of the whole robot's weight.
    """
    if not (math.isfinite(payload_kg) and payload_kg >= 0.0):
        raise ValueError(f"payload_kg must be finite and >= 0, got {payload_kg!r}")
    return gravity * (body.total_mass + N_LEGS * leg.total_mass + payload_kg)


def model_com_xy(model, qpos, body: str = "torso") -> tuple[float, float]:
    """(x, y) of the robot's centre of mass in ``body``'s frame, m, from the MuJoCo ``model``
    (every segment's mass and the payload's) at the pose ``qpos``: the subtree centre of mass
    of ``body`` (the free torso carries the whole robot). The knees-back standing posture puts
    it about 9.3 cm behind the torso origin (tested)."""
    import mujoco  # only here: the rest of the module is numpy

    data = mujoco.MjData(model)
    data.qpos[:] = qpos
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    i = model.body(body).id
    local = data.xmat[i].reshape(3, 3).T @ (data.subtree_com[i] - data.xpos[i])
    return (float(local[0]), float(local[1]))


def share_load(weight: float, load_weight, feet_xy, com_xy=(0.0, 0.0)) -> np.ndarray:
    """Vertical force (6,) N each foot carries so that, together, they hold ``weight``.

    Minimises ``sum F_i^2 / w_i`` over the legs with load weight ``w_i > 0`` subject to
    ``sum F_i = weight`` and ``sum F_i (x_i, y_i) = weight * com_xy`` (no net moment about the
    centre of mass, feet ``feet_xy`` (6, 2) and ``com_xy`` in the body frame, m). A leg
    whose weight ramps to 0 hands its load over smoothly. If the balance needs a pulling foot
    (centre of mass outside the support) the negative forces are set to 0 and the rest scaled
    back to ``weight``; with one or two supporting legs only the sum is kept. No leg in support:
    zeros (nothing carries the body).
    """
    w = np.clip(np.asarray(load_weight, dtype=float), 0.0, None)
    feet_xy = np.asarray(feet_xy, dtype=float)
    if w.shape != (N_LEGS,) or feet_xy.shape != (N_LEGS, 2):
        raise ValueError(
            f"load_weight must be (6,) and feet_xy (6, 2), got {w.shape} and {feet_xy.shape}"
        )
    if not (math.isfinite(weight) and weight >= 0):
        raise ValueError(f"weight must be finite and >= 0, got {weight!r}")
    total = w.sum()
    if total <= 0.0:
        return np.zeros(N_LEGS)
    forces = weight * w / total
    if np.count_nonzero(w) >= 3:
        a = np.vstack([np.ones(N_LEGS), feet_xy.T])  # (3, 6)
        b = weight * np.array([1.0, com_xy[0], com_xy[1]])
        adat = (a * w) @ a.T
        if np.linalg.cond(adat) < 1e8:
            forces = w * (a.T @ np.linalg.solve(adat, b))
    if np.any(forces < 0.0):
        forces = np.clip(forces, 0.0, None)
        forces *= weight / forces.sum()
    return forces
