"""Kinematics of one 3-DOF leg in the paper frame (pure numpy, no MuJoCo).

Paper frame: origin at joint 1 (where the leg meets the platform), z pointing **down**, x
forward, y = z x x. Joint 1 turns about z; joints 2 and 3 turn about y' = (-sin q1, cos q1, 0),
so q2 > 0 swings the foot towards +x when q1 = 0. At q = 0 the leg hangs straight down with the
foot at (0, 0, l1 + l2 + l3). Angles in rad, lengths in m.

Every function takes a batch of legs: ``q`` and ``p`` have shape ``(..., 3)`` and the result
has the same leading shape, so the six legs of the hexapod are one call.

Notation: ``s23 = sin(q2 + q3)``, ``rho = l2 s2 + l3 s23`` (signed horizontal reach: negative
when the foot is behind the hip), ``d2 = l2 c2 + l3 c23``.

The paper's printed inverse kinematics (Eq. 9-11) has errors (wrong way up arctan for q1, Mx in
place of the reach, lost quadrants); :func:`inverse_kinematics` is the corrected closed form. See
``docs/conventions.md``.
"""

from __future__ import annotations

import numpy as np

from hexapod_env.robot import LegParams

__all__ = [
    "UnreachableTargetError",
    "forward_kinematics",
    "inverse_kinematics",
    "jacobian",
    "jacobian_dot",
    "jacobian_transpose_step",
    "joint_space_reference",
]

_DEFAULT_PARAMS = LegParams()

# Below this horizontal distance from the joint-1 axis (m) the azimuth q1 of a target is taken
# as 0 and its rate is damped; the paper's rule "if My = 0 then q1 = 0" generalised.
AXIS_TOLERANCE = 1e-9
# Damping length (m) of the azimuth rate near the joint-1 axis, where J's first column vanishes.
AZIMUTH_DAMPING = 1e-3


class UnreachableTargetError(ValueError):
    """A foot target the leg cannot reach (out of the workspace or needing |q1| = pi/2)."""


def _as_batch(x: np.ndarray | list | tuple, name: str) -> np.ndarray:
    arr = np.asarray(x, dtype=float)
    if arr.ndim == 0 or arr.shape[-1] != 3:
        raise ValueError(f"{name} must have shape (..., 3), got {arr.shape}")
    return arr


def _trig(q: np.ndarray):
    q1, q2, q3 = q[..., 0], q[..., 1], q[..., 2]
    return np.cos(q1), np.sin(q1), np.cos(q2), np.sin(q2), np.cos(q2 + q3), np.sin(q2 + q3)


def forward_kinematics(q, params: LegParams = _DEFAULT_PARAMS) -> np.ndarray:
    """Foot position M(q) = (c1 rho, s1 rho, l1 + l2 c2 + l3 c23), shape (..., 3), in m."""
    q = _as_batch(q, "q")
    c1, s1, c2, s2, c23, s23 = _trig(q)
    rho = params.l2 * s2 + params.l3 * s23
    return np.stack([c1 * rho, s1 * rho, params.l1 + params.l2 * c2 + params.l3 * c23], axis=-1)


def jacobian(q, params: LegParams = _DEFAULT_PARAMS) -> np.ndarray:
    """Foot Jacobian J = dM/dq, shape (..., 3, 3) (the paper's Eq. 13 with its signs restored).

    ``J = [[-s1 rho, c1 d2, c1 l3 c23], [c1 rho, s1 d2, s1 l3 c23], [0, -rho, -l3 s23]]``.
    """
    q = _as_batch(q, "q")
    c1, s1, c2, s2, c23, s23 = _trig(q)
    l2, l3 = params.l2, params.l3
    rho = l2 * s2 + l3 * s23
    d2 = l2 * c2 + l3 * c23
    zero = np.zeros_like(rho)
    return np.stack(
        [
            np.stack([-s1 * rho, c1 * d2, c1 * l3 * c23], axis=-1),
            np.stack([c1 * rho, s1 * d2, s1 * l3 * c23], axis=-1),
            np.stack([zero, -rho, -l3 * s23], axis=-1),
        ],
        axis=-2,
    )


def jacobian_dot(q, qd, params: LegParams = _DEFAULT_PARAMS) -> np.ndarray:
    """Time derivative of the Jacobian along the joint velocity ``qd``, shape (..., 3, 3)."""
    q = _as_batch(q, "q")
    qd = _as_batch(qd, "qd")
    c1, s1, c2, s2, c23, s23 = _trig(q)
    l2, l3 = params.l2, params.l3
    w1, w2, w23 = qd[..., 0], qd[..., 1], qd[..., 1] + qd[..., 2]
    rho = l2 * s2 + l3 * s23
    d2 = l2 * c2 + l3 * c23
    rho_dot = l2 * c2 * w2 + l3 * c23 * w23  # d(rho)/dt
    d2_dot = -l2 * s2 * w2 - l3 * s23 * w23  # d(d2)/dt
    c23_dot = -s23 * w23
    s23_dot = c23 * w23
    zero = np.zeros_like(rho)
    return np.stack(
        [
            np.stack(
                [
                    -c1 * w1 * rho - s1 * rho_dot,
                    -s1 * w1 * d2 + c1 * d2_dot,
                    l3 * (-s1 * w1 * c23 + c1 * c23_dot),
                ],
                axis=-1,
            ),
            np.stack(
                [
                    -s1 * w1 * rho + c1 * rho_dot,
                    c1 * w1 * d2 + s1 * d2_dot,
                    l3 * (c1 * w1 * c23 + s1 * c23_dot),
                ],
                axis=-1,
            ),
            np.stack([zero, -rho_dot, -l3 * s23_dot], axis=-1),
        ],
        axis=-2,
    )


def _azimuth(p: np.ndarray) -> np.ndarray:
    """q1 = arctan(My / Mx) in (-pi/2, pi/2); 0 on the joint-1 axis (paper's condition 1)."""
    x, y = p[..., 0], p[..., 1]
    on_axis = np.hypot(x, y) <= AXIS_TOLERANCE
    side_on = (np.abs(x) <= AXIS_TOLERANCE) & ~on_axis
    if np.any(side_on):
        bad = p[side_on].reshape(-1, 3)[0]
        raise UnreachableTargetError(
            f"target {bad.tolist()} lies straight beside the hip (Mx = 0, My != 0): it needs "
            "|q1| = pi/2, outside the posture range q1 in (-pi/2, pi/2)"
        )
    with np.errstate(divide="ignore", invalid="ignore"):
        q1 = np.arctan(np.where(on_axis, 0.0, y / np.where(on_axis, 1.0, x)))
    return q1


def inverse_kinematics(p, params: LegParams = _DEFAULT_PARAMS, knee: int = +1) -> np.ndarray:
    """Joint angles that put the foot at ``p``, shape (..., 3): the corrected Eq. 9-11.

    ``q1 = arctan(My/Mx)`` in (-pi/2, pi/2) (0 on the joint-1 axis), ``rho = c1 Mx + s1 My`` is
    the signed reach, ``hz = Mz - l1``, ``c3 = (rho^2 + hz^2 - l2^2 - l3^2) / (2 l2 l3)``,
    ``s3 = knee sqrt(1 - c3^2)``, ``q3 = atan2(s3, c3)`` and, with ``A = l2 + l3 c3`` and
    ``B = l3 s3``, ``q2 = atan2(A rho - B hz, A hz + B rho)``.

    Args:
        p: foot targets in the paper frame, shape (..., 3), m.
        params: leg geometry.
        knee: +1 for q3 >= 0 (the paper's posture condition 3, default), -1 for q3 <= 0.

    Raises:
        UnreachableTargetError: a target is farther than l2 + l3 or nearer than |l2 - l3| from
            joint 2, or needs |q1| = pi/2. The message names the first offending target.
    """
    if knee not in (1, -1):
        raise ValueError(f"knee must be +1 or -1, got {knee!r}")
    p = _as_batch(p, "p")
    if not np.all(np.isfinite(p)):
        raise ValueError("inverse_kinematics: target contains NaN or inf")
    l1, l2, l3 = params.l1, params.l2, params.l3
    q1 = _azimuth(p)
    c1, s1 = np.cos(q1), np.sin(q1)
    rho = c1 * p[..., 0] + s1 * p[..., 1]
    hz = p[..., 2] - l1
    c3 = (rho**2 + hz**2 - l2**2 - l3**2) / (2.0 * l2 * l3)
    # Allow round-off at the workspace boundary, reject anything clearly outside it.
    out = np.abs(c3) > 1.0 + 1e-12
    if np.any(out):
        i = np.flatnonzero(out.ravel())[0]
        bad = p.reshape(-1, 3)[i]
        dist = float(np.hypot(rho.ravel()[i], hz.ravel()[i]))
        lo, hi = params.reach
        raise UnreachableTargetError(
            f"target {bad.tolist()} is {dist:.4f} m from joint 2; the leg reaches "
            f"[{lo:.4f}, {hi:.4f}] m"
        )
    c3 = np.clip(c3, -1.0, 1.0)
    s3 = knee * np.sqrt(1.0 - c3**2)
    q3 = np.arctan2(s3, c3)
    a = l2 + l3 * c3
    b = l3 * s3
    q2 = np.arctan2(a * rho - b * hz, a * hz + b * rho)
    return np.stack([q1, q2, q3], axis=-1)


def jacobian_transpose_step(q, p_target, params: LegParams = _DEFAULT_PARAMS) -> np.ndarray:
    """One Jacobian-transpose inverse-kinematics step (Eq. 8 with its adaptive alpha).

    ``de = p* - M(q)``, ``alpha = de.(J J^T de) / |J J^T de|^2``, ``dq = alpha J^T de``:
    the step along the gradient of ``|de|^2 / 2`` that minimises the linearised error. Returns
    ``dq``, shape (..., 3), in rad; ``dq = 0`` where the error (or J^T de) is zero.
    """
    q = _as_batch(q, "q")
    p_target = _as_batch(p_target, "p_target")
    jac = jacobian(q, params)
    de = p_target - forward_kinematics(q, params)
    jt_de = np.einsum("...ji,...j->...i", jac, de)  # J^T de
    jjt_de = np.einsum("...ij,...j->...i", jac, jt_de)  # J J^T de
    num = np.einsum("...i,...i->...", de, jjt_de)
    den = np.einsum("...i,...i->...", jjt_de, jjt_de)
    safe = den > 1e-300
    alpha = np.where(safe, num / np.where(safe, den, 1.0), 0.0)
    return alpha[..., None] * jt_de


def joint_space_reference(
    p, p_dot, p_ddot, params: LegParams = _DEFAULT_PARAMS, knee: int = +1
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Joint reference (q_d, qd_d, qdd_d) for a foot reference (p, p', p''), each (..., 3).

    ``q_d`` is :func:`inverse_kinematics`; the rates solve ``J qd = p'`` and
    ``J qdd = p'' - J' qd`` in cylindrical form: the azimuth rate
    ``q1' = (c1 My' - s1 Mx') / rho`` is damped by ``rho^2 / (rho^2 + eps^2)`` near the joint-1
    axis (where J is singular, with eps = AZIMUTH_DAMPING), and (q2', q3') solve the planar
    2-link problem on (rho, Mz), singular only at a straight knee. This is what the dynamic law
    needs (the paper's Eq. 32 uses q_d, q_d' and q_d'').
    """
    p = _as_batch(p, "p")
    v = _as_batch(p_dot, "p_dot")
    a = _as_batch(p_ddot, "p_ddot")
    q = inverse_kinematics(p, params, knee)
    c1, s1, c2, s2, c23, s23 = _trig(q)
    l2, l3 = params.l2, params.l3
    rho = l2 * s2 + l3 * s23
    d2 = l2 * c2 + l3 * c23
    damped_inv_rho = rho / (rho**2 + AZIMUTH_DAMPING**2)

    tangential = -s1 * v[..., 0] + c1 * v[..., 1]
    rho_rate = c1 * v[..., 0] + s1 * v[..., 1]
    w1 = tangential * damped_inv_rho
    # planar Jacobian P = d(rho, hz)/d(q2, q3) and its inverse (det P = -l2 l3 s3)
    det = d2 * (-l3 * s23) - (l3 * c23) * (-rho)
    w2 = ((-l3 * s23) * rho_rate - (l3 * c23) * v[..., 2]) / det
    w3 = (rho * rho_rate + d2 * v[..., 2]) / det

    tangential_acc = -s1 * a[..., 0] + c1 * a[..., 1]
    rho_acc_cart = c1 * a[..., 0] + s1 * a[..., 1]
    a1 = (tangential_acc - 2.0 * w1 * rho_rate) * damped_inv_rho
    rho_acc = rho_acc_cart + w1 * w1 * rho
    w23 = w2 + w3
    # P' qd_23 (time derivative of the planar map applied to the current rates)
    d2_dot = -l2 * s2 * w2 - l3 * s23 * w23
    rho_dot = l2 * c2 * w2 + l3 * c23 * w23
    bias_rho = d2_dot * w2 - l3 * s23 * w23 * w3
    bias_hz = -rho_dot * w2 - l3 * c23 * w23 * w3
    r0 = rho_acc - bias_rho
    r1 = a[..., 2] - bias_hz
    a2 = ((-l3 * s23) * r0 - (l3 * c23) * r1) / det
    a3 = (rho * r0 + d2 * r1) / det
    return q, np.stack([w1, w2, w3], axis=-1), np.stack([a1, a2, a3], axis=-1)
