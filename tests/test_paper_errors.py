"""The errors in the paper's printed formulas, confirmed against MuJoCo (docs/conventions.md).

Each test evaluates the paper's formula as printed (with the minus signs the text extraction
dropped restored) and shows MuJoCo disagrees with it and agrees with ours.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from hexapod_env import dynamics as D
from hexapod_env import kinematics as K
from hexapod_env.assets import load_leg
from hexapod_env.readouts import LegReadout
from hexapod_env.robot import GRAVITY, LegParams

P = LegParams()
Q = np.array([0.2, 0.4, 0.6])


@pytest.fixture(scope="module")
def mujoco_at_q():
    model = load_leg()
    model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    data = mujoco.MjData(model)
    readout = LegReadout(model)
    data.qpos[readout.qpos_adr] = Q
    mujoco.mj_forward(model, data)
    full = np.zeros((3, 3))
    mujoco.mj_fullM(model, data, full)
    return data, readout, full


def test_paper_q1_is_upside_down(mujoco_at_q):
    """Eq. 9: q1 = arctan(Mx / My); MuJoCo's foot site gives tan q1 = My / Mx."""
    data, readout, _ = mujoco_at_q
    q = np.array([0.3, 0.4, 0.6])
    data.qpos[readout.qpos_adr] = q
    mujoco.mj_kinematics(readout.model, data)
    mx, my, mz = readout.foot_position(data)
    assert np.arctan(mx / my) == pytest.approx(1.2708, abs=1e-4)  # the paper's q1
    assert np.arctan(my / mx) == pytest.approx(0.3, abs=1e-12)
    assert K.inverse_kinematics([mx, my, mz])[0] == pytest.approx(0.3, abs=1e-12)
    data.qpos[readout.qpos_adr] = Q
    mujoco.mj_forward(readout.model, data)


def test_paper_cos_q2_uses_mx_instead_of_the_reach():
    """Eq. 10 writes Mx where the reach rho = c1 Mx + s1 My is needed (right only for q1 = 0)."""
    q = np.array([0.5, 0.4, 0.6])
    mx, my, mz = K.forward_kinematics(q)
    c3 = np.cos(q[2])
    s3 = np.sin(q[2])
    hz = mz - P.l1
    paper_c2 = (hz * (P.l2 + P.l3 * c3) + mx * P.l3 * s3) / (hz**2 + mx**2 + my**2)
    assert abs(paper_c2 - np.cos(q[1])) > 0.01
    rho = np.hypot(mx, my)
    ours_c2 = (hz * (P.l2 + P.l3 * c3) + rho * P.l3 * s3) / (hz**2 + rho**2)
    assert ours_c2 == pytest.approx(np.cos(q[1]), abs=1e-12)


def test_paper_m11_and_couplings_disagree_with_mj_full_m(mujoco_at_q):
    """Eq. 21: M11 printed is 0.8479 at q = (0.2, 0.4, 0.6); MuJoCo's H11 is 0.4883. The printed
    M12 = m2 (l2^2 + w^2) / 6 is non-zero where MuJoCo's H12 is 0."""
    _, _, full = mujoco_at_q
    l1, l2, l3, r2, r3 = P.l1, P.l2, P.l3, P.r2, P.r3
    m1, m2, m3, w = P.m1, P.m2, P.m3, P.width
    q2, q3 = Q[1], Q[2]
    paper_m11 = (
        r2**2 * m2
        + r3**2 * m3
        + l2**2 * m3
        + (l1**2 * m1 + w**2 * m1 + l2**2 * m2 + w**2 * m2 + l3**2 * m3 + w**2 * m3) / 12
        + 2 * l2 * r3 * m3 * np.sin(q2 + q3)
        - np.cos(q2) ** 2 * (l2**2 * m3 + r2**2 * m2)
        - r3**2 * m3 * np.cos(q2 + q3) ** 2
    )
    assert paper_m11 == pytest.approx(0.8479, abs=1e-4)
    assert full[0, 0] == pytest.approx(0.4883033616, abs=1e-9)
    assert D.inertia_matrix(Q)[0, 0] == pytest.approx(full[0, 0], abs=1e-14)
    paper_m12 = m2 * (l2**2 + w**2) / 6
    assert paper_m12 > 0.05 and abs(full[0, 1]) < 1e-15 and abs(full[0, 2]) < 1e-15
    # M22 and M33 are right
    assert full[2, 2] == pytest.approx(m3 * r3**2 + m3 * (l3**2 + w**2) / 12, abs=1e-12)


def test_paper_gravity_potential_disagrees_with_qfrc_bias(mujoco_at_q):
    """Eq. 25-26: U = sum m g (x + y + z) gives dU/dq = (7.533, 6.909, -1.236) at q; MuJoCo's
    gravity torque is (0, 9.641, 5.085): G1 = 0 because joint 1 is vertical."""
    data, _, _ = mujoco_at_q
    q1, q2, q3 = Q
    g, m2, m3, l2, r2, r3 = GRAVITY, P.m2, P.m3, P.l2, P.r2, P.r3
    lean = np.cos(q1) - np.sin(q1)  # d/dq1 (sin q1 + cos q1)
    both = np.sin(q1) + np.cos(q1)
    paper = np.array(
        [
            m2 * r2 * g * np.sin(q2) * lean
            + m3 * g * lean * (l2 * np.sin(q2) + r3 * np.sin(q2 + q3)),
            m2 * g * (-r2 * np.sin(q2) + r2 * np.cos(q2) * both)
            + m3
            * g
            * (
                -l2 * np.sin(q2)
                - r3 * np.sin(q2 + q3)
                + both * (l2 * np.cos(q2) + r3 * np.cos(q2 + q3))
            ),
            m3 * g * (-r3 * np.sin(q2 + q3) + r3 * np.cos(q2 + q3) * both),
        ]
    )
    np.testing.assert_allclose(paper, [7.5331, 6.9089, -1.2364], atol=1e-4)
    np.testing.assert_allclose(data.qfrc_bias, [0.0, 9.6405567735, 5.0849755024], atol=1e-9)
    np.testing.assert_allclose(D.gravity_vector(Q), data.qfrc_bias, atol=1e-12)


def test_paper_q3_arctan_loses_the_quadrant():
    """Eq. 9: q3 = arctan(sin q3 / cos q3) folds |q3| > pi/2 into the wrong quadrant."""
    q = np.array([0.0, -0.9, 2.0])
    c3, s3 = np.cos(q[2]), np.sin(q[2])
    assert np.arctan(s3 / c3) == pytest.approx(2.0 - np.pi)
    np.testing.assert_allclose(K.inverse_kinematics(K.forward_kinematics(q)), q, atol=1e-12)
