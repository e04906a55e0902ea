"""H, C, G against MuJoCo (mj_fullM, qfrc_bias, qacc) and against their own definitions."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from conftest import random_postures

from hexapod_env import dynamics as D
from hexapod_env import kinematics as K
from hexapod_env.assets import load_leg
from hexapod_env.readouts import LegReadout
from hexapod_env.robot import GRAVITY, LegParams


@pytest.fixture(scope="module")
def leg():
    model = load_leg()
    model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    return model, mujoco.MjData(model), LegReadout(model)


def _set_state(model, data, readout, q, qd):
    data.qpos[readout.qpos_adr] = q
    data.qvel[readout.dof_adr] = qd
    mujoco.mj_forward(model, data)


def test_notes_reference_values(params):
    q, qd = np.array([0.2, 0.4, 0.6]), np.array([1.0, -2.0, 3.0])
    h = D.inertia_matrix(q, params)
    np.testing.assert_allclose(
        [h[0, 0], h[1, 1], h[1, 2], h[2, 2]],
        [0.4883033616, 1.3402658221, 0.5418020361, 0.2875986667],
        atol=1e-9,
    )
    np.testing.assert_allclose(
        D.coriolis_matrix(q, qd, params) @ qd,
        [-1.3445635305, -0.1075722183, 0.5001988732],
        atol=1e-9,
    )
    np.testing.assert_allclose(
        D.gravity_vector(q, params), [0.0, 9.6405567735, 5.0849755024], atol=1e-9
    )


def test_inertia_matrix_matches_mj_full_m(leg, rng):
    model, data, readout = leg
    worst = 0.0
    for q in random_postures(rng, 50):
        _set_state(model, data, readout, q, np.zeros(3))
        full = np.zeros((model.nv, model.nv))
        mujoco.mj_fullM(model, data, full)
        worst = max(worst, np.abs(full - D.inertia_matrix(q)).max())
    assert worst < 1e-13


def test_bias_forces_match_qfrc_bias(leg, rng):
    model, data, readout = leg
    worst = 0.0
    for q in random_postures(rng, 50):
        qd = rng.normal(scale=2.0, size=3)
        _set_state(model, data, readout, q, qd)
        ours = D.coriolis_matrix(q, qd) @ qd + D.gravity_vector(q)
        worst = max(worst, np.abs(data.qfrc_bias - ours).max())
    assert worst < 1e-12


def test_gravity_alone_and_coriolis_alone_match_mujoco(leg, rng):
    model, data, readout = leg
    for q in random_postures(rng, 20):
        _set_state(model, data, readout, q, np.zeros(3))
        np.testing.assert_allclose(data.qfrc_bias, D.gravity_vector(q), atol=1e-12)
    saved = model.opt.gravity.copy()
    model.opt.gravity[:] = 0.0
    try:
        for q in random_postures(rng, 20):
            qd = rng.normal(size=3)
            _set_state(model, data, readout, q, qd)
            np.testing.assert_allclose(data.qfrc_bias, D.coriolis_matrix(q, qd) @ qd, atol=1e-12)
    finally:
        model.opt.gravity[:] = saved


def test_forward_dynamics_matches_qacc(leg, rng):
    model, data, readout = leg
    for q in random_postures(rng, 20):
        qd = rng.normal(size=3)
        tau = rng.uniform(-20, 20, size=3)
        data.ctrl[:] = tau
        _set_state(model, data, readout, q, qd)
        ours = np.linalg.solve(
            D.inertia_matrix(q), tau - D.coriolis_matrix(q, qd) @ qd - D.gravity_vector(q)
        )
        # joint limits may be active at the edge of the range: compare free joints only
        if data.nefc == 0:
            np.testing.assert_allclose(data.qacc, ours, rtol=1e-10, atol=1e-10)
        np.testing.assert_allclose(D.inverse_dynamics(q, qd, ours), tau, atol=1e-10)
    data.ctrl[:] = 0.0


def test_coriolis_is_the_christoffel_form(rng, params):
    """C_ij = sum_k 1/2 (dH_ij/dq_k + dH_ik/dq_j - dH_jk/dq_i) qd_k, with dH by finite differences,
    and H' - 2C is skew-symmetric."""
    h = 1e-6
    for q in random_postures(rng, 20):
        qd = rng.normal(size=3)
        dH = np.empty((3, 3, 3))  # dH[:, :, k] = dH/dq_k
        for k in range(3):
            e = np.zeros(3)
            e[k] = h
            dH[:, :, k] = (D.inertia_matrix(q + e, params) - D.inertia_matrix(q - e, params)) / (
                2 * h
            )
        c_ref = np.zeros((3, 3))
        for i in range(3):
            for j in range(3):
                for k in range(3):
                    c_ref[i, j] += 0.5 * (dH[i, j, k] + dH[i, k, j] - dH[j, k, i]) * qd[k]
        c = D.coriolis_matrix(q, qd, params)
        np.testing.assert_allclose(c, c_ref, atol=1e-8)
        h_dot = np.einsum("ijk,k->ij", dH, qd)
        skew = h_dot - 2 * c
        np.testing.assert_allclose(skew, -skew.T, atol=1e-8)


def test_gravity_is_the_gradient_of_the_potential(rng, params):
    def potential(q):
        # U = -g sum m_i z_i with z down (CoM depths from the kinematics)
        z2 = params.l1 + params.r2 * np.cos(q[1])
        z3 = params.l1 + params.l2 * np.cos(q[1]) + params.r3 * np.cos(q[1] + q[2])
        return -GRAVITY * (params.m1 * params.r1 + params.m2 * z2 + params.m3 * z3)

    h = 1e-6
    for q in random_postures(rng, 20):
        grad = [(potential(q + h * e) - potential(q - h * e)) / (2 * h) for e in np.eye(3)]
        np.testing.assert_allclose(D.gravity_vector(q, params), grad, atol=1e-7)


def test_inertia_matrix_is_symmetric_positive_definite(rng, params):
    h = D.inertia_matrix(random_postures(rng, 500), params)
    np.testing.assert_array_equal(h, np.swapaxes(h, -1, -2))
    assert np.all(np.linalg.eigvalsh(h) > 0)


def test_batched_calls_equal_per_leg_calls(rng, params):
    q = random_postures(rng, 6)
    qd = rng.normal(size=(6, 3))
    for batch, single in [
        (D.inertia_matrix(q, params), lambda i: D.inertia_matrix(q[i], params)),
        (D.coriolis_matrix(q, qd, params), lambda i: D.coriolis_matrix(q[i], qd[i], params)),
        (D.gravity_vector(q, params), lambda i: D.gravity_vector(q[i], params)),
    ]:
        for i in range(6):
            np.testing.assert_array_equal(batch[i], single(i))


def test_dynamics_follow_non_default_parameters(rng):
    params = LegParams(m1=0.4, m2=2.0, m3=1.0, l2=0.45, r2=0.2, l3=0.65, r3=0.3)
    model = load_leg(params)
    model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    data = mujoco.MjData(model)
    readout = LegReadout(model)
    for q in random_postures(rng, 10):
        qd = rng.normal(size=3)
        _set_state(model, data, readout, q, qd)
        full = np.zeros((3, 3))
        mujoco.mj_fullM(model, data, full)
        np.testing.assert_allclose(full, D.inertia_matrix(q, params), atol=1e-13)
        np.testing.assert_allclose(
            data.qfrc_bias,
            D.coriolis_matrix(q, qd, params) @ qd + D.gravity_vector(q, params),
            atol=1e-12,
        )
        np.testing.assert_allclose(
            readout.foot_position(data), K.forward_kinematics(q, params), atol=1e-12
        )
