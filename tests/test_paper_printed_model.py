"""The paper's printed H, C, G (hexapod_env.paper_printed_model): they differ from the correct
model (hexapod_env.dynamics, = MuJoCo) by exactly the errors the paper notes document, equal it
where the paper is right, and the dynamic law runs on them only when asked, on numpy."""

from __future__ import annotations

import numpy as np
import pytest

from hexapod_env import dynamics as D
from hexapod_env import paper_printed_model as P
from hexapod_env.controllers import HybridController
from hexapod_env.controllers.sliding_mode import MODELS, SlidingModeLaw
from hexapod_env.robot import GRAVITY, LegParams

PAR = LegParams()
Q = np.array([0.2, 0.4, 0.6])


@pytest.fixture
def postures():
    rng = np.random.default_rng(2025)
    q = rng.uniform([-1.2, -1.4, -2.5], [1.2, 1.4, 2.5], size=(200, 3))
    qd = rng.uniform(-3.0, 3.0, size=(200, 3))
    return q, qd


def _trig(q):
    s1, c1 = np.sin(q[..., 0]), np.cos(q[..., 0])
    s2, c2 = np.sin(q[..., 1]), np.cos(q[..., 1])
    s23, c23 = np.sin(q[..., 1] + q[..., 2]), np.cos(q[..., 1] + q[..., 2])
    return s1, c1, s2, c2, s23, c23


def test_reference_values_of_the_notes():
    """At q = (0.2, 0.4, 0.6): printed M11 0.8479 (correct 0.4883), the printed dU/dq
    (7.533, 6.909, -1.236) where the correct G is (0, 9.641, 5.085)."""
    assert P.printed_inertia_matrix(Q)[0, 0] == pytest.approx(0.8479, abs=1e-4)
    np.testing.assert_allclose(P.printed_gravity_vector(Q), [7.5331, 6.9089, -1.2364], atol=1e-4)
    # M11 with its missing sin q2 put back: 0.5314
    s2, s23 = np.sin(Q[1]), np.sin(Q[1] + Q[2])
    fixed = P.printed_inertia_matrix(Q)[0, 0] - 2 * PAR.l2 * PAR.r3 * PAR.m3 * s23 * (1 - s2)
    assert fixed == pytest.approx(0.5314, abs=1e-4)


def test_inertia_differs_by_exactly_the_documented_terms(postures):
    q, _ = postures
    m, h = P.printed_inertia_matrix(q), D.inertia_matrix(q)
    l1, l2, l3, r3, w = PAR.l1, PAR.l2, PAR.l3, PAR.r3, PAR.width
    m1, m2, m3 = PAR.m1, PAR.m2, PAR.m3
    # right: M22, M33 (the paper's only correct entries) and the (absent) M13 = H13 = 0
    np.testing.assert_allclose(m[:, 1, 1], h[:, 1, 1], atol=1e-14)
    np.testing.assert_allclose(m[:, 2, 2], h[:, 2, 2], atol=1e-14)
    assert np.all(m[:, 0, 2] == 0.0) and np.all(h[:, 0, 2] == 0.0)
    # wrong: the couplings, constant where H12 = H21 = H31 = 0
    np.testing.assert_allclose(m[:, 0, 1], m2 * (l2**2 + w**2) / 6, rtol=1e-15)
    np.testing.assert_allclose(m[:, 1, 0], m3 * (w**2 + l3**2) / 6, rtol=1e-15)
    np.testing.assert_allclose(m[:, 2, 0], m3 * l3**2 / 6, rtol=1e-15)
    assert np.all(h[:, 0, 1] == 0) and np.all(h[:, 1, 0] == 0) and np.all(h[:, 2, 0] == 0)
    # M23 = 2 l2 r3 m3 c3 and M32 = m3 (w^2 + l3^2)/6 + 2 r3^2 m3 where both are H23
    np.testing.assert_allclose(m[:, 1, 2], 2 * l2 * r3 * m3 * np.cos(q[:, 2]), rtol=1e-14)
    np.testing.assert_allclose(m[:, 2, 1], m3 * (w**2 + l3**2) / 6 + 2 * r3**2 * m3, rtol=1e-15)
    # M11 = H11 + the cross term without sin q2 + (constant planar rotation - the true one)
    _, _, s2, c2, s23, c23 = _trig(q)
    (iax1, _, _), (iax2, _, io2), (iax3, _, io3) = D._moments(PAR)
    rot_true = iax1 + io2 * s2**2 + iax2 * c2**2 + io3 * s23**2 + iax3 * c23**2
    rot_printed = (l1**2 * m1 + w**2 * (m1 + m2 + m3) + l2**2 * m2 + l3**2 * m3) / 12
    spurious = 2 * l2 * r3 * m3 * s23 * (1 - s2) + rot_printed - rot_true
    np.testing.assert_allclose(m[:, 0, 0] - h[:, 0, 0], spurious, atol=1e-13)


def test_coriolis_differs_by_exactly_the_documented_factors(postures):
    q, qd = postures
    cp, cc = P.printed_coriolis_matrix(q, qd), D.coriolis_matrix(q, qd)
    l2, r2, r3, m2, m3 = PAR.l2, PAR.r2, PAR.r3, PAR.m2, PAR.m3
    _, _, s2, c2, s23, c23 = _trig(q)
    w1, w2, w3 = qd[:, 0], qd[:, 1], qd[:, 2]
    rho3 = l2 * s2 + r3 * s23
    # the translational parts of dH11/dq2, dH11/dq3 (the printed Gamma leave out the rotation)
    a2 = 2 * m2 * r2**2 * s2 * c2 + 2 * m3 * rho3 * (l2 * c2 + r3 * c23)
    a3 = 2 * m3 * r3 * rho3 * c23
    a3_printed = a3 - 2 * l2 * m3 * s2 * c23 * (r3 - 1.0)  # Gamma_113's first term has no r3
    b = m3 * l2 * r3 * np.sin(q[:, 2])
    # factor 2 on the q1 row and column: full derivatives where Christoffel has half
    np.testing.assert_allclose(cp[:, 0, 0], a2 * w2 + a3_printed * w3, atol=1e-12)
    np.testing.assert_allclose(cp[:, 0, 1], a2 * w1, atol=1e-12)
    np.testing.assert_allclose(cp[:, 1, 0], -a2 * w1, atol=1e-12)
    np.testing.assert_allclose(cp[:, 0, 2], a3_printed * w1, atol=1e-12)
    np.testing.assert_allclose(cp[:, 2, 0], -a3_printed * w1, atol=1e-12)
    # 2 or 4 l2 m3 r3 s3 where the correct magnitude is l2 m3 r3 s3 = b; Gamma_332 non-zero
    np.testing.assert_allclose(cp[:, 1, 1], 2 * cc[:, 1, 1], atol=1e-12)
    np.testing.assert_allclose(cp[:, 1, 2], -2 * b * w2 - 4 * b * w3, atol=1e-12)
    np.testing.assert_allclose(cp[:, 2, 1], 2 * cc[:, 2, 1], atol=1e-12)
    np.testing.assert_allclose(cp[:, 2, 2], 2 * b * w2, atol=1e-12)
    assert np.all(cc[:, 2, 2] == 0)
    # at rest both are zero (every printed Gamma_ijk carries its q'_k)
    assert np.all(P.printed_coriolis_matrix(q, np.zeros_like(qd)) == 0)


def test_gravity_is_the_gradient_of_the_printed_potential(postures):
    q, _ = postures
    eps = 1e-6
    fd = np.stack(
        [
            (P.printed_potential(q + eps * e) - P.printed_potential(q - eps * e)) / (2 * eps)
            for e in np.eye(3)
        ],
        axis=-1,
    )
    np.testing.assert_allclose(P.printed_gravity_vector(q), fd, atol=1e-7)


def test_gravity_differs_by_exactly_the_documented_terms(postures):
    q, _ = postures
    gp, gc = P.printed_gravity_vector(q), D.gravity_vector(q)
    g, l2, r2, r3, m2, m3 = GRAVITY, PAR.l2, PAR.r2, PAR.r3, PAR.m2, PAR.m3
    s1, c1, s2, c2, s23, c23 = _trig(q)
    lean = s1 + c1
    # G1 != 0 for the vertical joint 1, where the correct G1 is 0
    np.testing.assert_allclose(gp[:, 0], g * (c1 - s1) * (m2 * r2 * s2 + m3 * (l2 * s2 + r3 * s23)))
    assert np.all(gc[:, 0] == 0)
    # the z-part of the opposite sign, plus the spurious (sin q1 + cos q1) x + y terms
    np.testing.assert_allclose(
        gp[:, 1] + gc[:, 1], g * lean * (m2 * r2 * c2 + m3 * (l2 * c2 + r3 * c23)), atol=1e-12
    )
    np.testing.assert_allclose(gp[:, 2] + gc[:, 2], g * lean * m3 * r3 * c23, atol=1e-12)


def test_the_law_uses_the_printed_model_only_when_asked(postures):
    """f_hat differs by exactly H~ qr'' + C~ qr' + G~ (a first tick, unsaturated)."""
    q, qd = postures[0][:4] * 0.3, postures[1][:4] * 0.1
    q_ref, qd_ref, qdd_ref = q + 0.001, qd + 0.002, np.full_like(q, 0.05)
    big = np.full(3, 1e6)
    laws = {name: SlidingModeLaw(PAR, torque_limit=big, n_legs=4, model=name) for name in MODELS}
    tau = {name: law.step(q, qd, q_ref, qd_ref, qdd_ref, 0.001) for name, law in laws.items()}
    g = laws["correct"].gains
    e, e_dot = q_ref - q, qd_ref - qd
    qr_dot = qd_ref + np.asarray(g.lambda1) * e
    qr_ddot = qdd_ref + np.asarray(g.lambda1) * e_dot + np.asarray(g.lambda2) * e
    dm = P.printed_inertia_matrix(q) - D.inertia_matrix(q)
    dc = P.printed_coriolis_matrix(q, qd) - D.coriolis_matrix(q, qd)
    dg = P.printed_gravity_vector(q) - D.gravity_vector(q)
    expected = np.einsum("nij,nj->ni", dm, qr_ddot) + np.einsum("nij,nj->ni", dc, qr_dot) + dg
    np.testing.assert_allclose(tau["printed"] - tau["correct"], expected, atol=1e-9)
    np.testing.assert_allclose(tau["printed_gravity"] - tau["correct"], dg, atol=1e-9)


def test_printed_model_needs_the_numpy_backend():
    with pytest.raises(ValueError, match="backend='python' only"):
        HybridController(model="printed")
    with pytest.raises(ValueError, match="model must be one of"):
        HybridController(model="paper", backend="python")
    with pytest.raises(ValueError, match="model must be one of"):
        SlidingModeLaw(model="nope")
    assert HybridController(model="printed", backend="numpy").model == "printed"
