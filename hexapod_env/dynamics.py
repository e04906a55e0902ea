"""Rigid-body dynamics of one leg, H(q) q'' + C(q, q') q' + G(q) = tau (the paper's Eq. 18).

Pure numpy, batched over legs like :mod:`hexapod_env.kinematics` (inputs ``(..., 3)``,
matrices ``(..., 3, 3)``), in the paper frame with gravity g along +z (z down).

Derived from the kinetic energy of three uniform bars with full inertia tensors (not copied from
the paper, whose Eq. 20-26 use a planar rotational energy, an asymmetric M and a gravity
potential along x + y + z: see ``docs/conventions.md``). With ``rho3 = l2 s2 + r3 s23`` and the
bar moments ``I_ax`` (long axis), ``I_hinge`` (about the joint 2/3 direction) and ``I_out``:

* ``H11 = I_ax1 + m2 r2^2 s2^2 + m3 rho3^2 + I_out2 s2^2 + I_ax2 c2^2 + I_out3 s23^2 + I_ax3 c23^2``
* ``H22 = m2 r2^2 + I_hinge2 + m3 (l2^2 + r3^2 + 2 l2 r3 c3) + I_hinge3``
* ``H23 = m3 (r3^2 + l2 r3 c3) + I_hinge3``, ``H33 = m3 r3^2 + I_hinge3``, ``H12 = H13 = 0``
* C is the Christoffel form (so H' - 2C is skew-symmetric), G = dU/dq with U = -g sum m_i z_i.
"""

from __future__ import annotations

import numpy as np

from hexapod_env.robot import GRAVITY, LegParams

__all__ = ["coriolis_matrix", "gravity_vector", "inertia_matrix", "inverse_dynamics"]

_DEFAULT_PARAMS = LegParams()


def _as_batch(x, name: str) -> np.ndarray:
    arr = np.asarray(x, dtype=float)
    if arr.ndim == 0 or arr.shape[-1] != 3:
        raise ValueError(f"{name} must have shape (..., 3), got {arr.shape}")
    return arr


def _moments(params: LegParams):
    """(I_ax, I_hinge, I_out) of each segment: axial, about the hinge direction, out of plane."""
    i1, i2, i3 = params.inertia(1), params.inertia(2), params.inertia(3)
    # segment_inertia returns (I_x, I_y, I_z) = (out-of-plane, hinge, axial)
    return (i1[2], i1[1], i1[0]), (i2[2], i2[1], i2[0]), (i3[2], i3[1], i3[0])


def inertia_matrix(q, params: LegParams = _DEFAULT_PARAMS) -> np.ndarray:
    """Joint-space inertia H(q), shape (..., 3, 3), kg m^2. Symmetric positive definite."""
    q = _as_batch(q, "q")
    (iax1, _, _), (iax2, ih2, io2), (iax3, ih3, io3) = _moments(params)
    m2, m3, l2, r2, r3 = params.m2, params.m3, params.l2, params.r2, params.r3
    s2, c2 = np.sin(q[..., 1]), np.cos(q[..., 1])
    s23, c23 = np.sin(q[..., 1] + q[..., 2]), np.cos(q[..., 1] + q[..., 2])
    c3 = np.cos(q[..., 2])
    rho3 = l2 * s2 + r3 * s23
    h11 = (
        iax1
        + m2 * r2**2 * s2**2
        + m3 * rho3**2
        + io2 * s2**2
        + iax2 * c2**2
        + io3 * s23**2
        + iax3 * c23**2
    )
    h22 = m2 * r2**2 + ih2 + m3 * (l2**2 + r3**2 + 2.0 * l2 * r3 * c3) + ih3
    h23 = m3 * (r3**2 + l2 * r3 * c3) + ih3
    h33 = np.full_like(h11, m3 * r3**2 + ih3)
    zero = np.zeros_like(h11)
    return np.stack(
        [
            np.stack([h11, zero, zero], axis=-1),
            np.stack([zero, h22, h23], axis=-1),
            np.stack([zero, h23, h33], axis=-1),
        ],
        axis=-2,
    )


def coriolis_matrix(q, qd, params: LegParams = _DEFAULT_PARAMS) -> np.ndarray:
    """Coriolis/centrifugal matrix C(q, q') in Christoffel form, shape (..., 3, 3), kg m^2/s.

    ``C = [[(a2 w2 + a3 w3)/2, a2 w1/2, a3 w1/2], [-a2 w1/2, -b w3, -b (w2 + w3)],
    [-a3 w1/2, b w2, 0]]`` with ``a2 = dH11/dq2``, ``a3 = dH11/dq3``, ``b = m3 l2 r3 s3``.
    """
    q = _as_batch(q, "q")
    qd = _as_batch(qd, "qd")
    (_, _, _), (iax2, _, io2), (iax3, _, io3) = _moments(params)
    m2, m3, l2, r2, r3 = params.m2, params.m3, params.l2, params.r2, params.r3
    s2, c2 = np.sin(q[..., 1]), np.cos(q[..., 1])
    s23, c23 = np.sin(q[..., 1] + q[..., 2]), np.cos(q[..., 1] + q[..., 2])
    s3 = np.sin(q[..., 2])
    rho3 = l2 * s2 + r3 * s23
    a2 = (
        2.0 * (m2 * r2**2 + io2 - iax2) * s2 * c2
        + 2.0 * m3 * rho3 * (l2 * c2 + r3 * c23)
        + 2.0 * (io3 - iax3) * s23 * c23
    )
    a3 = 2.0 * m3 * r3 * rho3 * c23 + 2.0 * (io3 - iax3) * s23 * c23
    b = m3 * l2 * r3 * s3
    w1, w2, w3 = qd[..., 0], qd[..., 1], qd[..., 2]
    zero = np.zeros_like(b)
    return np.stack(
        [
            np.stack([0.5 * (a2 * w2 + a3 * w3), 0.5 * a2 * w1, 0.5 * a3 * w1], axis=-1),
            np.stack([-0.5 * a2 * w1, -b * w3, -b * (w2 + w3)], axis=-1),
            np.stack([-0.5 * a3 * w1, b * w2, zero], axis=-1),
        ],
        axis=-2,
    )


def gravity_vector(q, params: LegParams = _DEFAULT_PARAMS, g: float = GRAVITY) -> np.ndarray:
    """Gravity torques G(q) = dU/dq = (0, g (m2 r2 s2 + m3 rho3), g m3 r3 s23), (..., 3), N m."""
    q = _as_batch(q, "q")
    m2, m3, l2, r2, r3 = params.m2, params.m3, params.l2, params.r2, params.r3
    s2 = np.sin(q[..., 1])
    s23 = np.sin(q[..., 1] + q[..., 2])
    rho3 = l2 * s2 + r3 * s23
    return np.stack([np.zeros_like(s2), g * (m2 * r2 * s2 + m3 * rho3), g * m3 * r3 * s23], axis=-1)


def inverse_dynamics(q, qd, qdd, params: LegParams = _DEFAULT_PARAMS, g: float = GRAVITY):
    """Joint torques ``H qdd + C qd + G`` that produce ``qdd`` at state (q, qd), shape (..., 3)."""
    q, qd, qdd = _as_batch(q, "q"), _as_batch(qd, "qd"), _as_batch(qdd, "qdd")
    h = inertia_matrix(q, params)
    c = coriolis_matrix(q, qd, params)
    return (
        np.einsum("...ij,...j->...i", h, qdd)
        + np.einsum("...ij,...j->...i", c, qd)
        + gravity_vector(q, params, g)
    )
