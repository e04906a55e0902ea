"""Kinematics against MuJoCo (site positions, mj_jacSite), finite differences and itself."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from conftest import random_postures

from hexapod_env import kinematics as K
from hexapod_env.assets import load_leg
from hexapod_env.readouts import LegReadout
from hexapod_env.reference import FootReference, GaitParams
from hexapod_env.robot import LegParams


@pytest.fixture(scope="module")
def leg():
    model = load_leg()
    return model, mujoco.MjData(model), LegReadout(model)


def test_notes_reference_values(params):
    q = np.array([0.2, 0.4, 0.6])
    np.testing.assert_allclose(
        K.forward_kinematics(q, params), [0.7681162630, 0.1557048749, 0.9387421111], atol=1e-10
    )
    np.testing.assert_allclose(
        K.inverse_kinematics([0.0, 0.0, 1.1], params), [0.0, -0.7074832118, 1.1902491351], atol=1e-9
    )


def test_forward_kinematics_matches_mujoco_site(leg, rng):
    model, data, readout = leg
    worst = 0.0
    for q in random_postures(rng, 200):
        data.qpos[readout.qpos_adr] = q
        mujoco.mj_kinematics(model, data)
        worst = max(worst, np.abs(readout.foot_position(data) - K.forward_kinematics(q)).max())
    assert worst < 1e-12


def test_paper_frame_is_the_mount_rotated_by_pi_about_x(leg):
    model, data, readout = leg
    data.qpos[:] = 0.0
    mujoco.mj_kinematics(model, data)
    origin, rot = readout.paper_frame(data)
    np.testing.assert_allclose(rot, np.diag([1.0, -1.0, -1.0]), atol=1e-12)
    # at q = 0 the leg hangs straight down: foot 1.3 m below joint 1
    np.testing.assert_allclose(data.site_xpos[readout.foot_site], origin - [0, 0, 1.3], atol=1e-12)


def test_jacobian_matches_finite_differences(rng, params):
    q = random_postures(rng, 200)
    h = 1e-6
    fd = np.empty((200, 3, 3))
    for j in range(3):
        dq = np.zeros(3)
        dq[j] = h
        fd[:, :, j] = (
            K.forward_kinematics(q + dq, params) - K.forward_kinematics(q - dq, params)
        ) / (2 * h)
    assert np.abs(K.jacobian(q, params) - fd).max() < 1e-8


def test_jacobian_matches_mj_jac_site(leg, rng):
    model, data, readout = leg
    worst = 0.0
    for q in random_postures(rng, 100):
        data.qpos[readout.qpos_adr] = q
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        worst = max(worst, np.abs(readout.foot_jacobian(data) - K.jacobian(q)).max())
    assert worst < 1e-12


def test_jacobian_dot_matches_finite_differences(rng, params):
    q = random_postures(rng, 100)
    qd = rng.normal(size=(100, 3))
    h = 1e-6
    fd = (K.jacobian(q + h * qd, params) - K.jacobian(q - h * qd, params)) / (2 * h)
    assert np.abs(K.jacobian_dot(q, qd, params) - fd).max() < 1e-7


@pytest.mark.parametrize("knee", [1, -1])
def test_inverse_kinematics_round_trip(rng, params, knee):
    q = random_postures(rng, 4000)
    q[:, 2] = knee * np.abs(q[:, 2]) + knee * 1e-3  # the requested knee branch
    q[:, 1] = np.clip(q[:, 1], -2.0, 2.0)
    rho = params.l2 * np.sin(q[:, 1]) + params.l3 * np.sin(q[:, 1] + q[:, 2])
    q = q[np.abs(rho) > 1e-3]  # on the joint-1 axis q1 is undetermined
    q_back = K.inverse_kinematics(K.forward_kinematics(q, params), params, knee=knee)
    assert np.abs(q_back - q).max() < 1e-9


def test_inverse_kinematics_keeps_q1_zero_on_the_axis_and_behind_the_hip(params):
    q = K.inverse_kinematics([[0.0, 0.0, 1.1], [-0.2, 0.0, 1.1]], params)
    assert q[0, 0] == 0.0 and q[1, 0] == 0.0
    assert q[1, 1] < q[0, 1]  # foot behind the hip: femur turned further back
    np.testing.assert_allclose(K.forward_kinematics(q, params)[1], [-0.2, 0.0, 1.1], atol=1e-12)


@pytest.mark.parametrize(
    ("target", "match"),
    [
        ([0.0, 0.0, 1.4], "reaches"),  # below full extension
        ([1.5, 0.3, 0.2], "reaches"),  # far away
        ([0.0, 0.0, 0.15], "reaches"),  # inside the inner workspace limit |l2 - l3|
        ([0.0, 0.5, 1.0], "q1"),  # straight beside the hip: |q1| = pi/2
    ],
)
def test_inverse_kinematics_rejects_unreachable_targets(params, target, match):
    with pytest.raises(K.UnreachableTargetError, match=match):
        K.inverse_kinematics(target, params)


def test_inverse_kinematics_rejects_bad_input(params):
    with pytest.raises(ValueError, match="NaN"):
        K.inverse_kinematics([np.nan, 0.0, 1.0], params)
    with pytest.raises(ValueError, match="shape"):
        K.inverse_kinematics([0.0, 1.0], params)
    with pytest.raises(ValueError, match="knee"):
        K.inverse_kinematics([0.0, 0.0, 1.1], params, knee=0)


def test_unreachable_error_names_the_offending_target_of_a_batch(params):
    targets = np.array([[0.0, 0.0, 1.1], [0.1, 0.0, 1.0], [2.0, 0.0, 1.0]])
    with pytest.raises(K.UnreachableTargetError, match=r"\[2\.0, 0\.0, 1\.0\]"):
        K.inverse_kinematics(targets, params)


def test_jacobian_transpose_step_reduces_error_and_converges(rng, params):
    q_goal = random_postures(rng, 50, margin=0.3)
    q_goal[:, 2] = np.abs(q_goal[:, 2]) + 0.3
    # J^T converges slowly in q1 when the foot is near the joint-1 axis (J's first column -> 0)
    rho = params.l2 * np.sin(q_goal[:, 1]) + params.l3 * np.sin(q_goal[:, 1] + q_goal[:, 2])
    q_goal = q_goal[np.abs(rho) > 0.1]
    target = K.forward_kinematics(q_goal, params)
    q = q_goal + rng.normal(scale=0.05, size=q_goal.shape)
    err0 = np.linalg.norm(target - K.forward_kinematics(q, params), axis=-1)
    for _ in range(3000):
        q = q + K.jacobian_transpose_step(q, target, params)
    err = np.linalg.norm(target - K.forward_kinematics(q, params), axis=-1)
    assert np.all(err < 1e-8) and np.all(err < err0)


def test_jacobian_transpose_step_alpha_is_the_line_search_optimum(rng, params):
    """alpha of Eq. 8 minimises |de - alpha J J^T de| (the linearised error after the step)."""
    q = random_postures(rng, 20, margin=0.3)
    target = K.forward_kinematics(q + 0.01, params)
    dq = K.jacobian_transpose_step(q, target, params)
    jac = K.jacobian(q, params)
    de = target - K.forward_kinematics(q, params)
    jjt_de = np.einsum("nij,nkj,nk->ni", jac, jac, de)
    for scale in (0.9, 1.1):
        worse = np.linalg.norm(de - scale * np.einsum("nij,nj->ni", jac, dq), axis=-1)
        best = np.linalg.norm(de - np.einsum("nij,nj->ni", jac, dq), axis=-1)
        assert np.all(best <= worse + 1e-15)
    assert np.all(np.isfinite(jjt_de))


def test_jacobian_transpose_step_is_zero_at_the_target(params):
    q = np.array([0.1, 0.3, 0.7])
    np.testing.assert_array_equal(
        K.jacobian_transpose_step(q, K.forward_kinematics(q, params), params), np.zeros(3)
    )


@pytest.mark.parametrize("shape", ["paper", "smooth"])
def test_joint_space_reference_matches_finite_differences_of_ik(params, shape):
    ref = FootReference(GaitParams(shape=shape))
    dt = 1e-4
    t = np.linspace(2.3, 22.7, 400)  # stepping, away from homing
    # skip instants next to the reference's velocity corners (paper shape)
    g = ref.gait
    c = (t - g.homing_time) % g.period
    corners = np.array([0.0, g.swing_time, g.swing_time + g.touchdown_dwell, g.period])
    t = t[np.min(np.abs(c[:, None] - corners[None, :]), axis=1) > 3 * dt]
    s, s_m, s_p = ref.sample(t), ref.sample(t - dt), ref.sample(t + dt)
    q, qd, qdd = K.joint_space_reference(s.position, s.velocity, s.acceleration, params)
    q_m = K.inverse_kinematics(s_m.position, params)
    q_p = K.inverse_kinematics(s_p.position, params)
    np.testing.assert_allclose(qd, (q_p - q_m) / (2 * dt), atol=1e-6)
    np.testing.assert_allclose(qdd, (q_p - 2 * q + q_m) / dt**2, atol=2e-3)
    # and J qd = p'
    np.testing.assert_allclose(
        np.einsum("nij,nj->ni", K.jacobian(q, params), qd), s.velocity, atol=1e-12
    )


def test_joint_space_reference_off_the_sagittal_plane(rng, params):
    """General 3-D targets (y != 0): rates satisfy J qd = p' and J qdd + J' qd = p''."""
    q = random_postures(rng, 200, margin=0.3)
    q[:, 2] = np.abs(q[:, 2]) + 0.3
    q[:, 0] = np.clip(q[:, 0], -1.2, 1.2)
    rho = params.l2 * np.sin(q[:, 1]) + params.l3 * np.sin(q[:, 1] + q[:, 2])
    q = q[np.abs(rho) > 0.1]
    qd_true = rng.normal(size=q.shape)
    qdd_true = rng.normal(size=q.shape)
    jac = K.jacobian(q, params)
    p = K.forward_kinematics(q, params)
    v = np.einsum("nij,nj->ni", jac, qd_true)
    a = np.einsum("nij,nj->ni", jac, qdd_true) + np.einsum(
        "nij,nj->ni", K.jacobian_dot(q, qd_true, params), qd_true
    )
    q_ref, qd, qdd = K.joint_space_reference(p, v, a, params)
    np.testing.assert_allclose(q_ref, q, atol=1e-9)
    # the azimuth damping perturbs q1 rates by at most eps^2 / rho^2 = 1e-4 relative
    np.testing.assert_allclose(qd, qd_true, rtol=2e-4, atol=2e-4)
    np.testing.assert_allclose(qdd, qdd_true, rtol=2e-3, atol=2e-3)


def test_batched_calls_equal_per_leg_calls(rng, params):
    q = random_postures(rng, 6)
    qd = rng.normal(size=(6, 3))
    p = K.forward_kinematics(q, params) * 0.98
    p[:, 1] = 0.05
    fns = [
        lambda x, y: K.forward_kinematics(x, params),
        lambda x, y: K.jacobian(x, params),
        lambda x, y: K.jacobian_dot(x, y, params),
        lambda x, y: K.jacobian_transpose_step(x, p[0], params),
    ]
    for fn in fns:
        batch = fn(q, qd)
        for i in range(6):
            np.testing.assert_array_equal(batch[i], fn(q[i], qd[i]))
    batch = K.inverse_kinematics(p, params)
    for i in range(6):
        np.testing.assert_array_equal(batch[i], K.inverse_kinematics(p[i], params))
    grid = K.inverse_kinematics(p.reshape(2, 3, 3), params)
    np.testing.assert_array_equal(grid.reshape(6, 3), batch)


def test_other_leg_geometry_round_trips():
    params = LegParams(l1=0.12, l2=0.4, l3=0.6, r1=0.06, r2=0.2, r3=0.3)
    q = np.array([0.3, -0.5, 1.2])
    np.testing.assert_allclose(
        K.inverse_kinematics(K.forward_kinematics(q, params), params), q, atol=1e-12
    )
