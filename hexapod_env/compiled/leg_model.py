"""The leg's model in scalar compiled form: forward kinematics, Jacobian, the dynamic model's
torque and the analytic joint-space reference.

Scalar forms (3-vectors as loops over floats, into preallocated outputs) of
:func:`hexapod_env.kinematics.forward_kinematics`, :func:`~hexapod_env.kinematics.jacobian`,
:func:`~hexapod_env.kinematics.joint_space_reference` and the ``H qr'' + C qr' + G`` of
:mod:`hexapod_env.dynamics`, which are their oracle (the tests compare them). The leg constants
come from the controller's ``config`` vector (columns ``C_*``, built by
:func:`hexapod_env.compiled.controller_tick.make_config`) or as arguments.
"""

from __future__ import annotations

import math

from hexapod_env.compiled.cache_guard import FINGERPRINT, drop_stale_cache, jit
from hexapod_env.kinematics import AXIS_TOLERANCE, AZIMUTH_DAMPING
from hexapod_env.layout import (
    C_G,
    C_INERTIA,
    C_L1,
    C_L2,
    C_L3,
    C_M2,
    C_M3,
    C_R2,
    C_R3,
    R_Q,
    R_QD,
    R_QDD,
)

__all__ = ["fk_jacobian", "foot_position", "joint_space_reference", "model_terms"]


@jit
def foot_position(l1, l2, l3, q, p):
    """p = M(q), the foot point in the paper frame (FK without the Jacobian)."""
    rho = l2 * math.sin(q[1]) + l3 * math.sin(q[1] + q[2])
    p[0] = math.cos(q[0]) * rho
    p[1] = math.sin(q[0]) * rho
    p[2] = l1 + l2 * math.cos(q[1]) + l3 * math.cos(q[1] + q[2])


@jit
def fk_jacobian(cfg, q, p, jac):
    l1, l2, l3 = cfg[C_L1], cfg[C_L2], cfg[C_L3]
    c1, s1 = math.cos(q[0]), math.sin(q[0])
    c2, s2 = math.cos(q[1]), math.sin(q[1])
    c23, s23 = math.cos(q[1] + q[2]), math.sin(q[1] + q[2])
    rho = l2 * s2 + l3 * s23
    d2 = l2 * c2 + l3 * c23
    p[0] = c1 * rho
    p[1] = s1 * rho
    p[2] = l1 + l2 * c2 + l3 * c23
    jac[0, 0] = -s1 * rho
    jac[0, 1] = c1 * d2
    jac[0, 2] = c1 * l3 * c23
    jac[1, 0] = c1 * rho
    jac[1, 1] = s1 * d2
    jac[1, 2] = s1 * l3 * c23
    jac[2, 0] = 0.0
    jac[2, 1] = -rho
    jac[2, 2] = -l3 * s23


@jit
def model_terms(cfg, q, qd, qr_dot, qr_ddot, out):
    """out = H(q) qr_ddot + C(q, qd) qr_dot + G(q)  (the paper's f_hat, Eq. 32)."""
    l2, r2, r3 = cfg[C_L2], cfg[C_R2], cfg[C_R3]
    m2, m3, g = cfg[C_M2], cfg[C_M3], cfg[C_G]
    # bar moments (axial, hinge, out-of-plane), precomputed by make_config
    iax1, iax2, ih2, io2 = (
        cfg[C_INERTIA],
        cfg[C_INERTIA + 1],
        cfg[C_INERTIA + 2],
        cfg[C_INERTIA + 3],
    )
    iax3, ih3, io3 = cfg[C_INERTIA + 4], cfg[C_INERTIA + 5], cfg[C_INERTIA + 6]
    s2, c2 = math.sin(q[1]), math.cos(q[1])
    s23, c23 = math.sin(q[1] + q[2]), math.cos(q[1] + q[2])
    s3, c3 = math.sin(q[2]), math.cos(q[2])
    rho3 = l2 * s2 + r3 * s23
    h11 = (
        iax1
        + m2 * r2 * r2 * s2 * s2
        + m3 * rho3 * rho3
        + io2 * s2 * s2
        + iax2 * c2 * c2
        + io3 * s23 * s23
        + iax3 * c23 * c23
    )
    h22 = m2 * r2 * r2 + ih2 + m3 * (l2 * l2 + r3 * r3 + 2.0 * l2 * r3 * c3) + ih3
    h23 = m3 * (r3 * r3 + l2 * r3 * c3) + ih3
    h33 = m3 * r3 * r3 + ih3
    a2 = (
        2.0 * (m2 * r2 * r2 + io2 - iax2) * s2 * c2
        + 2.0 * m3 * rho3 * (l2 * c2 + r3 * c23)
        + 2.0 * (io3 - iax3) * s23 * c23
    )
    a3 = 2.0 * m3 * r3 * rho3 * c23 + 2.0 * (io3 - iax3) * s23 * c23
    b = m3 * l2 * r3 * s3
    w1, w2, w3 = qd[0], qd[1], qd[2]
    c11, c12, c13 = 0.5 * (a2 * w2 + a3 * w3), 0.5 * a2 * w1, 0.5 * a3 * w1
    c21, c22, c23m = -0.5 * a2 * w1, -b * w3, -b * (w2 + w3)
    c31, c32 = -0.5 * a3 * w1, b * w2
    out[0] = h11 * qr_ddot[0] + (c11 * qr_dot[0] + c12 * qr_dot[1] + c13 * qr_dot[2])
    out[1] = (
        h22 * qr_ddot[1]
        + h23 * qr_ddot[2]
        + (c21 * qr_dot[0] + c22 * qr_dot[1] + c23m * qr_dot[2])
        + g * (m2 * r2 * s2 + m3 * rho3)
    )
    out[2] = (
        h23 * qr_ddot[1]
        + h33 * qr_ddot[2]
        + (c31 * qr_dot[0] + c32 * qr_dot[1])
        + g * m3 * r3 * s23
    )


@jit
def joint_space_reference(l1, l2, l3, px, py, pz, vx, vy, vz, ax, ay, az, ref):
    """kinematics.joint_space_reference (knee +1) of one foot reference into ref's R_Q, R_QD,
    R_QDD (the same operations in the same order). The reach is checked at reset."""
    if math.hypot(px, py) <= AXIS_TOLERANCE:
        q1 = 0.0
    else:
        q1 = math.atan(py / px)
    c1, s1 = math.cos(q1), math.sin(q1)
    rho = c1 * px + s1 * py
    hz = pz - l1
    c3 = (rho * rho + hz * hz - l2 * l2 - l3 * l3) / (2.0 * l2 * l3)
    c3 = min(max(c3, -1.0), 1.0)
    s3 = math.sqrt(1.0 - c3 * c3)
    q3 = math.atan2(s3, c3)
    a = l2 + l3 * c3
    b = l3 * s3
    q2 = math.atan2(a * rho - b * hz, a * hz + b * rho)
    c2, s2 = math.cos(q2), math.sin(q2)
    c23, s23 = math.cos(q2 + q3), math.sin(q2 + q3)
    rho = l2 * s2 + l3 * s23
    d2 = l2 * c2 + l3 * c23
    damped_inv_rho = rho / (rho * rho + AZIMUTH_DAMPING * AZIMUTH_DAMPING)
    tangential = -s1 * vx + c1 * vy
    rho_rate = c1 * vx + s1 * vy
    w1 = tangential * damped_inv_rho
    det = d2 * (-l3 * s23) - (l3 * c23) * (-rho)
    w2 = ((-l3 * s23) * rho_rate - (l3 * c23) * vz) / det
    w3 = (rho * rho_rate + d2 * vz) / det
    tangential_acc = -s1 * ax + c1 * ay
    rho_acc_cart = c1 * ax + s1 * ay
    a1 = (tangential_acc - 2.0 * w1 * rho_rate) * damped_inv_rho
    rho_acc = rho_acc_cart + w1 * w1 * rho
    w23 = w2 + w3
    d2_dot = -l2 * s2 * w2 - l3 * s23 * w23
    rho_dot = l2 * c2 * w2 + l3 * c23 * w23
    bias_rho = d2_dot * w2 - l3 * s23 * w23 * w3
    bias_hz = -rho_dot * w2 - l3 * c23 * w23 * w3
    r0 = rho_acc - bias_rho
    r1 = az - bias_hz
    ref[R_Q], ref[R_Q + 1], ref[R_Q + 2] = q1, q2, q3
    ref[R_QD], ref[R_QD + 1], ref[R_QD + 2] = w1, w2, w3
    ref[R_QDD] = a1
    ref[R_QDD + 1] = ((-l3 * s23) * r0 - (l3 * c23) * r1) / det
    ref[R_QDD + 2] = (rho * r0 + d2 * r1) / det


# --- the cache guard (hexapod_env.compiled.cache_guard) -----------------------------------------
@jit
def _cache_fingerprint():
    return FINGERPRINT


drop_stale_cache(globals())
