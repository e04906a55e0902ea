"""The body layer's velocity feedback (hexapod_env.velocity_feedback): the least-squares twist
fit, the numpy loop on hand-built cases, the compiled twin against it, both backends over a walk,
and the speed it gives the walk it corrects."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import hexapod_env  # noqa: F401  (registers the envs)
from hexapod_env import layout, velocity_feedback
from hexapod_env.compiled.body_layer import velocity_feedback_tick
from hexapod_env.controllers.hybrid import HybridController
from hexapod_env.kinematics import jacobian
from hexapod_env.velocity_feedback import VelocityFeedback, VelocityFeedbackParams, twist_error

DT = 1e-3
SWING_FRACTION, SWING_TIME = 0.4, 0.4


def _ground_velocity(twist, xy):
    """The body-frame velocity of points fixed on the ground, ``-v - w x p``."""
    vx, vy, w = twist
    return np.stack([-vx + w * xy[:, 1], -vy - w * xy[:, 0]], axis=1)


def test_params_are_checked():
    with pytest.raises(ValueError, match="gain"):
        VelocityFeedbackParams(gain=-1.0)
    with pytest.raises(ValueError, match="limit_yaw"):
        VelocityFeedbackParams(limit_yaw=math.nan)
    with pytest.raises(ValueError, match="decay_time"):
        VelocityFeedbackParams(decay_time=0.0)


def test_the_fit_recovers_the_twist_of_feet_on_the_ground():
    rng = np.random.default_rng(0)
    for n in (2, 3, 6):
        xy = rng.uniform(-0.4, 0.4, (n, 2))
        twist = rng.normal(0.0, 0.1, 3)
        np.testing.assert_allclose(twist_error(_ground_velocity(twist, xy), xy), twist, atol=1e-12)
    # one foot (no spread): the yaw part is not fitted, the linear part takes it all
    xy = np.array([[0.3, 0.2]])
    e = twist_error(_ground_velocity((0.1, 0.0, 0.0), xy), xy)
    np.testing.assert_allclose(e, [0.1, 0.0, 0.0], atol=1e-15)
    assert twist_error(np.zeros((0, 2)), np.zeros((0, 2))) is None


def _loop(**kw) -> VelocityFeedback:
    return VelocityFeedback(VelocityFeedbackParams(**kw), DT, SWING_FRACTION, SWING_TIME)


def test_a_body_walking_too_fast_slows_its_support_feet():
    """The support feet move 10 % faster than planned backward (the body walks 0.022 m/s too
    fast): the correction integrates -gain * error, and the support feet's offsets move forward
    against the stroke."""
    loop = _loop(gain=2.0)
    stance = np.array([True, False, False, True, True, False])
    xy = np.array([[0.3, 0.2], [0.3, -0.2], [0.0, 0.25], [0.0, -0.25], [-0.3, 0.2], [-0.3, -0.2]])
    plan_vel = _ground_velocity((0.2, 0.0, 0.0), xy)
    measured = _ground_velocity((0.22, 0.0, 0.0), xy)
    force = np.where(stance, 60.0, 0.0)
    for _ in range(100):
        offset, rate = loop.update(stance, np.full(6, 0.5), force, xy, plan_vel, measured)
    assert loop.correction[0] == pytest.approx(-2.0 * 0.02 * 100 * DT, rel=1e-9)
    np.testing.assert_allclose(loop.correction[1:], 0.0, atol=1e-12)
    assert np.all(offset[stance, 0] > 0.0) and np.all(rate[stance, 0] > 0.0)
    np.testing.assert_allclose(offset[~stance], 0.0)  # no lift-off offset yet


def test_the_correction_is_clipped_and_decays_while_standing():
    loop = _loop(gain=50.0, limit_linear=0.01, limit_yaw=0.02, decay_time=0.1)
    stance = np.ones(6, bool)
    xy = np.random.default_rng(1).uniform(-0.4, 0.4, (6, 2))
    plan_vel = _ground_velocity((0.1, 0.1, 0.1), xy)
    measured = _ground_velocity((0.3, -0.3, 0.5), xy)
    for _ in range(200):
        loop.update(stance, np.zeros(6), np.full(6, 50.0), xy, plan_vel, measured)
    np.testing.assert_allclose(loop.correction, [-0.01, 0.01, -0.02])
    before = loop.correction.copy()
    loop.update(stance, np.zeros(6), np.full(6, 50.0), xy, np.zeros((6, 2)), measured)
    np.testing.assert_allclose(loop.correction, before * math.exp(-DT / 0.1))


def test_feet_without_contact_do_not_count_and_offsets_are_clipped():
    loop = _loop(gain=100.0, offset_limit=0.002)
    stance = np.ones(6, bool)
    xy = np.random.default_rng(2).uniform(-0.4, 0.4, (6, 2))
    plan_vel = _ground_velocity((0.1, 0.0, 0.0), xy)
    measured = _ground_velocity((0.2, 0.0, 0.0), xy)
    loop.update(stance, np.zeros(6), np.full(6, 5.0), xy, plan_vel, measured)  # 5 N < 10 N
    np.testing.assert_allclose(loop.correction, 0.0)
    for _ in range(2000):
        offset, _ = loop.update(stance, np.zeros(6), np.full(6, 50.0), xy, plan_vel, measured)
    assert np.max(np.abs(offset)) == pytest.approx(0.002)


def test_a_swing_takes_its_lift_off_offset_back_to_the_plan():
    loop = _loop()
    loop.offset[:] = 0.01
    loop.lift[:] = 0.01
    swing = np.zeros(6, bool)
    xy, vel = np.zeros((6, 2)), np.zeros((6, 2))
    for s, expected in ((0.0, 0.01), (0.5, 0.005), (1.0, 0.0)):
        cycle = np.full(6, s * SWING_FRACTION)
        offset, rate = loop.update(swing, cycle, np.zeros(6), xy, vel, vel)
        np.testing.assert_allclose(offset, expected, atol=1e-15)
        np.testing.assert_allclose(rate, -0.01 * 6 * s * (1 - s) / SWING_TIME, atol=1e-15)


def test_the_compiled_loop_equals_the_numpy_one():
    rng = np.random.default_rng(3)
    params = VelocityFeedbackParams(gain=20.0)  # a large gain: the clips are reached
    ctl = HybridController(n_legs=6)
    cfg = ctl.config
    body_cfg = np.zeros(layout.BODY_CONFIG_SIZE)
    velocity_feedback.pack_config(body_cfg, params, DT)
    body_cfg[layout.BC_SWING_FRACTION] = SWING_FRACTION
    body_cfg[layout.BC_SWING_TIME] = SWING_TIME
    state = np.zeros(layout.BODY_STATE_SIZE)
    loop = _loop(gain=20.0)
    out, p, jac = np.empty((6, layout.PLAN_SIZE)), np.empty(3), np.empty((3, 3))
    largest = 0.0
    for k in range(600):
        plan_row = rng.normal(0.0, 0.2, (6, layout.PLAN_SIZE))
        stance = rng.random(6) < 0.6
        plan_row[:, layout.PL_STANCE] = stance
        plan_row[:, layout.PL_CYCLE] = rng.uniform(0.0, 1.0, 6)
        if k % 50 < 5:  # standing: the support feet's planned velocity is zero
            plan_row[stance, layout.PL_VEL : layout.PL_VEL + 2] = 0.0
        q = rng.uniform([-0.5, 0.3, 0.3], [0.5, 1.2, 1.8], (6, 3))
        qd = rng.normal(0.0, 1.0, (6, 3))
        force = rng.uniform(0.0, 60.0, 6)
        velocity_feedback_tick(cfg, body_cfg, state, plan_row, q, qd, force, out, p, jac)
        foot_vel = np.einsum("lij,lj->li", jacobian(q, ctl.params), qd)[:, :2] * [1.0, -1.0]
        pos = plan_row[:, layout.PL_POS : layout.PL_POS + 2]
        vel = plan_row[:, layout.PL_VEL : layout.PL_VEL + 2]
        offset, rate = loop.update(stance, plan_row[:, layout.PL_CYCLE], force, pos, vel, foot_vel)
        np.testing.assert_allclose(state[layout.BODY_STATE.slice("vf_correction")], loop.correction)
        np.testing.assert_allclose(
            state[layout.BODY_STATE.slice("vf_offset")], offset.ravel(), atol=1e-15
        )
        expected = plan_row.copy()
        expected[:, layout.PL_POS : layout.PL_POS + 2] += offset
        expected[:, layout.PL_VEL : layout.PL_VEL + 2] += rate
        np.testing.assert_allclose(out, expected, atol=1e-12)
        largest = max(largest, np.abs(loop.correction[:2]).max())
    assert largest == pytest.approx(params.limit_linear)


def _walk(backend: str, seconds: float, **kwargs):
    env = gym.make("Hexapod-v1", backend=backend, walk_time=seconds, **kwargs).unwrapped
    env.reset(seed=20000)
    action = np.zeros(env.action_space.shape)
    refs, obs, vel = [], [], []
    while True:
        o, _, terminated, truncated, info = env.step(action)
        refs.append(env.last_step_ticks()["reference"])
        obs.append(o)
        vel.append(info["body_velocity"].copy())
        if terminated or truncated:
            break
    return env, np.concatenate(refs), np.array(obs), np.array(vel)


def test_the_python_backend_walks_the_velocity_feedback_as_the_compiled_loop():
    env, ref_n, obs_n, _ = _walk("numba", 1.5, forward_speed=-0.15, variant="paper")
    assert np.abs(env.unwrapped.sim._body_state[layout.BODY_STATE.slice("vf_correction")]).max() > 0
    _, ref_p, obs_p, _ = _walk("python", 1.5, forward_speed=-0.15, variant="paper")
    np.testing.assert_allclose(ref_p, ref_n, atol=1e-7)
    np.testing.assert_allclose(obs_p, obs_n, atol=1e-4)


def test_the_feedback_brings_the_backward_walk_to_its_command():
    """`paper` without its kinematic speed feed-forward and with a 10 % touchdown lead (its feet
    trail their swing and land late), -0.15 m/s, seed 20000, the last 6 s of 10: open loop the
    body walks more than 8 % too fast (the feet catch up their touchdown lag while they carry);
    with the feedback within 3 %."""
    speeds = {}
    for feedback in (False, True):
        env, _, _, vel = _walk(
            "numba",
            10.0,
            forward_speed=-0.15,
            variant="paper",
            kinematic_feed_forward=None,
            touchdown_lead=0.1,
            velocity_feedback=feedback,
        )
        speeds[feedback] = vel[-round(6.0 / env.dt) :, 0].mean()
    assert abs(speeds[False] / -0.15 - 1.0) > 0.08
    assert abs(speeds[True] / -0.15 - 1.0) < 0.03


def test_the_feedback_is_on_on_flat_ground_only_by_default():
    assert gym.make("Hexapod-v1").unwrapped.velocity_feedback is True
    assert gym.make("Hexapod-v1", terrain="stairs").unwrapped.velocity_feedback is False
    forced = gym.make("Hexapod-v1", terrain="rough", velocity_feedback=True).unwrapped
    assert forced.velocity_feedback is True


def test_the_feedback_is_on_in_v1_and_off_in_v0():
    on = gym.make("Hexapod-v1").unwrapped
    on.reset(seed=20000)
    assert on.sim._feedback is not None
    off = gym.make("Hexapod-v0").unwrapped
    off.reset(seed=20000)
    assert off.sim._feedback is None
