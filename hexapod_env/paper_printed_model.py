"""The paper's *printed* leg dynamics (Eq. 19-26), errors included: never the default model.

Pure numpy, batched like :mod:`hexapod_env.dynamics` (inputs ``(..., 3)``, matrices
``(..., 3, 3)``), paper frame (z down, gravity g along +z). It exists so that the dynamic law can
run on the model the paper printed (``HybridController(model="printed")``) and its effect on the
figures can be measured (docs/paper_fidelity.md); the correct model is
:mod:`hexapod_env.dynamics`, which equals MuJoCo's H, C, G.

**Reading of the extracted text** (the extraction drops every minus sign, see the paper notes):

* M (Eq. 21): the minus signs in the gaps of M11 restored (``... + 2 l2 r3 m3 s23 - c2^2 (l2^2 m3
  + r2^2 m2) - r3^2 m3 c23^2``); M11's cross term kept *without* the factor sin q2 (as extracted);
  M12 = m2 (l2^2 + w^2)/6, M21 = m3 (w^2 + l3^2)/6, M31 = m3 l3^2/6, M23 = 2 l2 r3 m3 c3,
  M32 = m3 (w^2 + l3^2)/6 + 2 r3^2 m3 as printed; M13 is not printed and is 0. The printed M is
  not symmetric and is used as printed (row i of ``M qdd`` is joint i's torque).
* C (Eq. 22-23): ``C_ij = sum_k Gamma_ijk``, the printed "Gamma_ijk" already containing
  q'_k. Magnitudes as printed (the full dM11/dq2 where the Christoffel symbol is half of it,
  without the rotational-inertia terms; Gamma_113's first term without r3; 2 or 4 l2 m3 r3 s3
  where l2 m3 r3 s3 is right; Gamma_332 non-zero). A leading sign cannot be read from the
  extraction: each is taken as the correct Christoffel symbol's (Gamma_211, Gamma_311 < 0 for
  q' > 0, Gamma_322 > 0), and Gamma_332, printed identically to Gamma_322, as Gamma_322's.
* G (Eq. 24-26): the gradient of the printed potential ``U = sum m_i g (x_i + y_i + z_i)``
  (unambiguous: its plus signs are printed), with the minus signs of the printed dU/dq
  restored as that derivative has them (so dU/dq1 has ``cos q1 - sin q1`` where the extraction
  shows ``sin q1 + cos q1``).

So the printed model differs from the correct one by exactly the errors the notes mark
**[certain]**, plus M11's missing sin q2 and Gamma_113's missing r3 (**[as extracted]**, not
signs); with a sign-free reading every sign-dependent error is given the benefit of the doubt.
"""

from __future__ import annotations

import numpy as np

from hexapod_env.robot import GRAVITY, LegParams

__all__ = [
    "printed_coriolis_matrix",
    "printed_gravity_vector",
    "printed_inertia_matrix",
    "printed_potential",
]

_DEFAULT_PARAMS = LegParams()


def _as_batch(x, name: str) -> np.ndarray:
    arr = np.asarray(x, dtype=float)
    if arr.ndim == 0 or arr.shape[-1] != 3:
        raise ValueError(f"{name} must have shape (..., 3), got {arr.shape}")
    return arr


def _matrix(rows) -> np.ndarray:
    return np.stack([np.stack(row, axis=-1) for row in rows], axis=-2)


def printed_inertia_matrix(q, params: LegParams = _DEFAULT_PARAMS) -> np.ndarray:
    """The paper's Eq. 21 as printed, shape (..., 3, 3), kg m^2: not symmetric, M12, M21, M31
    non-zero where H12 = H13 = 0, M11 with a constant rotational part and ``2 l2 r3 m3 s23``
    where ``2 l2 r3 m3 s2 s23`` is right; M22 and M33 equal H22 and H33."""
    q = _as_batch(q, "q")
    p = params
    l1, l2, l3, r2, r3 = p.l1, p.l2, p.l3, p.r2, p.r3
    m1, m2, m3, w = p.m1, p.m2, p.m3, p.width
    c2 = np.cos(q[..., 1])
    s23, c23 = np.sin(q[..., 1] + q[..., 2]), np.cos(q[..., 1] + q[..., 2])
    c3 = np.cos(q[..., 2])
    rotational = (l1**2 * m1 + w**2 * m1 + l2**2 * m2 + w**2 * m2 + l3**2 * m3 + w**2 * m3) / 12.0
    m11 = (
        r2**2 * m2
        + r3**2 * m3
        + l2**2 * m3
        + rotational
        + 2.0 * l2 * r3 * m3 * s23
        - c2**2 * (l2**2 * m3 + r2**2 * m2)
        - r3**2 * m3 * c23**2
    )
    # s2 s23 + c2 c23 of the printed M22, M23 is cos q3
    m22 = (
        r2**2 * m2
        + l2**2 * m3
        + r3**2 * m3
        + (w**2 * m2 + l2**2 * m2 + l3**2 * m3 + w**2 * m3) / 12.0
        + 2.0 * l2 * r3 * m3 * c3
    )
    m23 = 2.0 * l2 * r3 * m3 * c3
    m33 = np.full_like(m11, r3**2 * m3 + (l3**2 * m3 + w**2 * m3) / 12.0)
    const = np.ones_like(m11)
    m12 = const * (l2**2 * m2 + w**2 * m2) / 6.0
    m21 = const * (w**2 * m3 + l3**2 * m3) / 6.0
    m31 = const * l3**2 * m3 / 6.0
    m32 = const * ((w**2 * m3 + l3**2 * m3) / 6.0 + 2.0 * r3**2 * m3)
    return _matrix([[m11, m12, 0.0 * m11], [m21, m22, m23], [m31, m32, m33]])


def printed_coriolis_matrix(q, qd, params: LegParams = _DEFAULT_PARAMS) -> np.ndarray:
    """The paper's Eq. 22-23 as printed, ``C_ij = sum_k Gamma_ijk`` (the printed symbols carry
    q'_k), shape (..., 3, 3), kg m^2/s; signs as in the module docstring."""
    q = _as_batch(q, "q")
    qd = _as_batch(qd, "qd")
    p = params
    l2, r2, r3, m2, m3 = p.l2, p.r2, p.r3, p.m2, p.m3
    s2, c2 = np.sin(q[..., 1]), np.cos(q[..., 1])
    s23, c23 = np.sin(q[..., 1] + q[..., 2]), np.cos(q[..., 1] + q[..., 2])
    s3 = np.sin(q[..., 2])
    w1, w2, w3 = qd[..., 0], qd[..., 1], qd[..., 2]
    # Gamma_112 / q2': the full d(M11)/dq2 of the translational part (twice the Christoffel)
    g112 = (
        2.0 * l2 * m3 * r3 * (s2 * c23 + c2 * s23)
        + 2.0 * l2**2 * m3 * c2 * s2
        + 2.0 * m2 * r2**2 * c2 * s2
        + 2.0 * m3 * r3**2 * c23 * s23
    )
    # Gamma_113 / q3': the same factor 2, and its first term has no r3
    g113 = 2.0 * l2 * m3 * s2 * c23 + 2.0 * m3 * r3**2 * c23 * s23
    # (s2 c23 - c2 s23) = -s3 in Gamma_223, 232, 233, 322, 332
    b2 = 2.0 * l2 * m3 * r3 * s3
    zero = np.zeros_like(w1)
    return _matrix(
        [
            [g112 * w2 + g113 * w3, g112 * w1, g113 * w1],
            [-g112 * w1, -b2 * w3, -b2 * w2 - 2.0 * b2 * w3],
            [-g113 * w1, b2 * w2, b2 * w2 + zero],
        ]
    )


def printed_potential(q, params: LegParams = _DEFAULT_PARAMS, g: float = GRAVITY) -> np.ndarray:
    """The paper's Eq. 25 as printed, ``U = sum_i m_i g (x_i + y_i + z_i)``, shape (...), J
    (gravity along x + y + z, with the opposite sign to the z-down convention)."""
    q = _as_batch(q, "q")
    p = params
    s1, c1 = np.sin(q[..., 0]), np.cos(q[..., 0])
    s2, c2 = np.sin(q[..., 1]), np.cos(q[..., 1])
    s23, c23 = np.sin(q[..., 1] + q[..., 2]), np.cos(q[..., 1] + q[..., 2])
    lean = s1 + c1
    return (
        p.m1 * p.r1 * g
        + p.m2 * g * (p.l1 + p.r2 * c2 + p.r2 * s2 * lean)
        + p.m3 * g * (p.l1 + p.l2 * c2 + p.r3 * c23 + lean * (p.l2 * s2 + p.r3 * s23))
    )


def printed_gravity_vector(
    q, params: LegParams = _DEFAULT_PARAMS, g: float = GRAVITY
) -> np.ndarray:
    """The paper's Eq. 26, dU/dq of :func:`printed_potential`, shape (..., 3), N m: G1 != 0 for a
    vertical joint 1, spurious (sin q1 + cos q1) terms in G2 and G3, and the z-part of the
    opposite sign to the correct G."""
    q = _as_batch(q, "q")
    p = params
    s1, c1 = np.sin(q[..., 0]), np.cos(q[..., 0])
    s2, c2 = np.sin(q[..., 1]), np.cos(q[..., 1])
    s23, c23 = np.sin(q[..., 1] + q[..., 2]), np.cos(q[..., 1] + q[..., 2])
    lean, dlean = s1 + c1, c1 - s1
    reach2, reach3 = p.l2 * s2 + p.r3 * s23, p.l2 * c2 + p.r3 * c23
    u1 = p.m2 * p.r2 * g * s2 * dlean + p.m3 * g * dlean * reach2
    u2 = p.m2 * g * (-p.r2 * s2 + p.r2 * c2 * lean) + p.m3 * g * (-reach2 + lean * reach3)
    u3 = p.m3 * g * (-p.r3 * s23 + p.r3 * c23 * lean)
    return np.stack([u1, u2, u3], axis=-1)
