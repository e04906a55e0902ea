"""The hexapod's body layer (hexapod_env.gait and its pieces): gait patterns, frames vs MuJoCo,
continuity of the references, posture correction signs, load sharing."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from hexapod_env.assets import HEXAPOD_LEG_PREFIXES, load_hexapod
from hexapod_env.body_frames import (
    LEG_NAMES,
    attitude_from_quaternion,
    body_height_from_feet,
    body_to_leg,
    hip_positions,
    leg_to_body,
    nominal_body_height,
    planar_flow,
)
from hexapod_env.gait import GAITS, MIN_DUTY_FACTOR, WalkParams, gait_phase_offsets
from hexapod_env.gait_generator import GaitGenerator
from hexapod_env.kinematics import forward_kinematics
from hexapod_env.load_sharing import robot_weight, share_load
from hexapod_env.posture import PostureController, PostureParams
from hexapod_env.readouts import LegReadout
from hexapod_env.reference import tripod_phase_offsets
from hexapod_env.robot import GRAVITY

DT = 0.001
FL, FR, ML, MR, RL, RR = range(6)


def _run(params: WalkParams, seconds: float):
    """Step a generator for ``seconds``; arrays over ticks of its outputs."""
    gen = GaitGenerator(params)
    out = {k: [] for k in ("position", "velocity", "acceleration", "body", "stance", "load")}
    out["speed"] = []
    for _ in range(round(seconds / DT)):
        t = gen.step(DT)
        out["position"].append(t.position)
        out["velocity"].append(t.velocity)
        out["acceleration"].append(t.acceleration)
        out["body"].append(t.position_body)
        out["stance"].append(t.stance)
        out["load"].append(t.load_weight)
        out["speed"].append(t.speed)
    res = {k: np.array(v) for k, v in out.items()}
    res["time"] = (np.arange(len(res["stance"])) + 1) * DT
    res["gen"] = gen
    return res


def _lift_off_times(stance: np.ndarray, time: np.ndarray) -> list[np.ndarray]:
    lifts = stance[:-1] & ~stance[1:]
    return [time[1:][lifts[:, i]] for i in range(6)]


def test_leg_order_is_the_models_actuator_order():
    assert tuple(p.rstrip("_") for p in HEXAPOD_LEG_PREFIXES) == LEG_NAMES


def test_tripod_offsets_equal_the_single_leg_reference_ones():
    np.testing.assert_array_equal(gait_phase_offsets("tripod"), tripod_phase_offsets())


@pytest.mark.parametrize("gait", GAITS)
def test_phase_pattern_and_duty_factor(gait):
    params = WalkParams(gait=gait, period=1.2, stand_time=0.5)
    r = _run(params, 0.5 + 3 * params.cycle)
    stance, time = r["stance"], r["time"]
    walking = time > params.stand_time + params.cycle  # after every leg's first swing
    airborne = (~stance[walking]).sum(axis=1)
    max_air = {"tripod": 3, "ripple": 2, "wave": 1}[gait]
    assert airborne.max() == max_air
    # duty factor: each leg's fraction of time on the ground over whole periods
    span = walking & (time <= params.stand_time + 3 * params.cycle)
    np.testing.assert_allclose(stance[span].mean(axis=0), params.duty, atol=2 * DT)
    # lift-off order within a period follows the gait's offsets
    lifts = _lift_off_times(stance, time)
    first = np.array([lo[lo > params.stand_time + params.cycle][0] for lo in lifts])
    expected = np.mod(-gait_phase_offsets(gait), 1.0) * params.cycle
    phase_in_cycle = np.mod(first - params.stand_time, params.cycle)
    np.testing.assert_allclose(phase_in_cycle, expected, atol=2 * DT)
    if gait == "tripod":
        a, b = [FL, MR, RL], [FR, ML, RR]
        assert np.all(stance[:, a] == stance[:, [a[0]]])
        assert np.all(stance[:, b] == stance[:, [b[0]]])
        assert not np.any(~stance[:, a[0]] & ~stance[:, b[0]])
    if gait == "wave":  # back to front on the left, then on the right
        order = np.argsort(phase_in_cycle)
        assert list(order) == [RL, ML, FL, RR, MR, FR]


def test_no_leg_starts_in_mid_swing():
    # ripple at its default duty has two legs in their swing window at t = 0: only the one at
    # lift-off swings, the other waits for its next cycle
    r = _run(WalkParams(gait="ripple", stand_time=0.0), 0.05)
    np.testing.assert_array_equal(r["stance"][0], gait_phase_offsets("ripple") != 0.0)


@pytest.mark.parametrize("gait", GAITS)
def test_duty_factor_below_the_gaits_minimum_is_rejected(gait):
    with pytest.raises(ValueError, match="duty_factor"):
        WalkParams(gait=gait, duty_factor=MIN_DUTY_FACTOR[gait] - 0.01)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"gait": "gallop"},
        {"shape": "spline"},
        {"period": 0.0},
        {"forward_speed": math.nan},
        {"lift_height": 2.0},
        {"load_ramp": 0.7},
        {"stand_time": -1.0},
    ],
)
def test_bad_walk_params_raise(kwargs):
    with pytest.raises(ValueError, match="WalkParams"):
        WalkParams(**kwargs)


def test_gait_phase_offsets_rejects_unknown_gait():
    with pytest.raises(ValueError, match="tripod"):
        gait_phase_offsets("trot")


def test_body_to_leg_frames_match_mujoco_site_positions():
    model = load_hexapod()
    data = mujoco.MjData(model)
    rng = np.random.default_rng(0)
    readouts = [LegReadout(model, p) for p in HEXAPOD_LEG_PREFIXES]
    hips = hip_positions()
    for _ in range(5):
        mujoco.mj_resetDataKeyframe(model, data, 0)
        data.qpos[:3] = rng.uniform(-1, 1, 3)
        quat = rng.normal(size=4)
        data.qpos[3:7] = quat / np.linalg.norm(quat)  # any torso pose: the layer is body-frame
        q = rng.uniform([-0.5, -1.0, 0.3], [0.5, 0.5, 1.8], (6, 3))
        for r, qi in zip(readouts, q, strict=True):
            data.qpos[r.qpos_adr] = qi
        mujoco.mj_kinematics(model, data)
        torso = model.body("torso").id
        rot, origin = data.xmat[torso].reshape(3, 3), data.xpos[torso]
        feet_body = np.array([rot.T @ (data.site_xpos[r.foot_site] - origin) for r in readouts])
        hips_body = np.array([rot.T @ (data.xpos[r.coxa_body] - origin) for r in readouts])
        np.testing.assert_allclose(hips_body, hips, atol=1e-12)
        np.testing.assert_allclose(body_to_leg(feet_body, hips), forward_kinematics(q), atol=1e-9)
        np.testing.assert_allclose(leg_to_body(forward_kinematics(q), hips), feet_body, atol=1e-9)


def test_nominal_height_and_height_from_feet_match_the_home_keyframe():
    model = load_hexapod()
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    mujoco.mj_kinematics(model, data)
    assert nominal_body_height() == pytest.approx(data.qpos[2], abs=1e-12)
    q = np.array([data.qpos[LegReadout(model, p).qpos_adr] for p in HEXAPOD_LEG_PREFIXES])
    h = body_height_from_feet(forward_kinematics(q), np.ones(6, bool), 0.0, 0.0, hip_positions())
    assert h == pytest.approx(data.qpos[2], abs=1e-9)
    assert math.isnan(body_height_from_feet(forward_kinematics(q), np.zeros(6, bool), 0, 0, 0))


def test_height_from_feet_on_a_tilted_body_is_the_height_above_the_feet():
    model = load_hexapod()
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    roll, pitch = 0.05, -0.08
    quat = np.empty(4)
    mujoco.mju_euler2Quat(quat, np.array([roll, pitch, 0.3]), "xyz")  # intrinsic x, y, z
    data.qpos[3:7] = quat
    mujoco.mj_kinematics(model, data)
    readouts = [LegReadout(model, p) for p in HEXAPOD_LEG_PREFIXES]
    q = np.array([data.qpos[r.qpos_adr] for r in readouts])
    roll_m, pitch_m, _ = attitude_from_quaternion(data.qpos[3:7])
    h = body_height_from_feet(
        forward_kinematics(q), [1, 0, 1, 1, 0, 1], roll_m, pitch_m, hip_positions()
    )
    foot_z = np.array([data.site_xpos[r.foot_site][2] for r in readouts])[[0, 2, 3, 5]]
    assert h == pytest.approx(data.qpos[2] - foot_z.mean() + 0.02, abs=1e-9)


def test_attitude_from_quaternion_inverts_mujoco():
    rng = np.random.default_rng(1)
    for _ in range(10):
        roll, pitch, yaw = rng.uniform(-1.2, 1.2, 3)
        quat = np.empty(4)
        # R = Rz(yaw) Ry(pitch) Rx(roll): intrinsic z, then y, then x
        mujoco.mju_euler2Quat(quat, np.array([yaw, pitch, roll]), "zyx")
        assert attitude_from_quaternion(quat) == pytest.approx((roll, pitch, yaw), abs=1e-9)
    # signs: roll > 0 lifts the left side, pitch > 0 lowers the nose
    quat = np.empty(4)
    mujoco.mju_euler2Quat(quat, np.array([0.1, 0.0, 0.0]), "XYZ")
    mat = np.empty(9)
    mujoco.mju_quat2Mat(mat, quat)
    assert mat.reshape(3, 3)[2, 1] > 0  # body +y has a positive world z
    mujoco.mju_euler2Quat(quat, np.array([0.0, 0.1, 0.0]), "XYZ")
    mujoco.mju_quat2Mat(mat, quat)
    assert mat.reshape(3, 3)[2, 0] < 0  # body +x points down
    assert attitude_from_quaternion(quat)[1] == pytest.approx(0.1)


@pytest.mark.parametrize("shape", ["smooth", "paper"])
@pytest.mark.parametrize("gait", GAITS)
def test_references_are_continuous_at_phase_changes(gait, shape):
    params = WalkParams(gait=gait, shape=shape, stand_time=0.2, forward_speed=0.12)
    r = _run(params, 0.2 + 1.3 * params.cycle)
    pos, vel = r["position"], r["velocity"]
    # position: no jump beyond what the fastest foot moves in a tick
    speed_bound = np.abs(vel).max()
    assert np.abs(np.diff(pos, axis=0)).max() <= 1.05 * speed_bound * DT
    # the velocity is the derivative of the position
    acc_bound = np.abs(r["acceleration"]).max()
    dv = np.abs(np.diff(vel, axis=0)).max()
    if shape == "smooth":
        # the velocity is the derivative of the position, and changes by at most |a| dt per
        # tick (C1 at lift-off and touchdown; the acceleration is continuous too: C2)
        np.testing.assert_allclose(np.diff(pos, axis=0) / DT, vel[1:], atol=acc_bound * DT)
        assert dv <= 1.05 * acc_bound * DT
        da = np.abs(np.diff(r["acceleration"], axis=0)).max()
        assert da < 0.05 * acc_bound
    else:  # the paper's constant-speed swing jumps in velocity at lift-off and touchdown
        assert dv > 0.05


@pytest.mark.parametrize("yaw_rate", [0.0, 0.15])
def test_support_feet_stay_put_on_the_ground(yaw_rate):
    params = WalkParams(forward_speed=0.1, yaw_rate=yaw_rate, stand_time=0.3)
    r = _run(params, 0.3 + 3 * params.cycle)
    # integrate the body pose in the world from the commanded twist the generator used
    x = y = th = 0.0
    world = []
    for speed, body in zip(r["speed"], r["body"], strict=True):
        # the body's displacement over the tick, in the frame it had before: where the new
        # origin (a ground point now) was in that frame
        moved = planar_flow(np.zeros(3), speed[:2], speed[2], -DT)
        c, s = math.cos(th), math.sin(th)
        x, y = x + c * moved[0] - s * moved[1], y + s * moved[0] + c * moved[1]
        th += speed[2] * DT
        c, s = math.cos(th), math.sin(th)
        world.append(
            np.stack([x + c * body[:, 0] - s * body[:, 1], y + s * body[:, 0] + c * body[:, 1]], 1)
        )
    world = np.array(world)
    stance = r["stance"]
    both = stance[1:] & stance[:-1]
    drift = np.linalg.norm(np.diff(world, axis=0), axis=2)[both]
    assert drift.max() < 1e-9
    # in steady straight walking the body-frame stance velocity is minus the body speed
    if yaw_rate == 0.0:
        steady = (r["time"] > 0.3 + params.cycle) & stance.all(axis=1)
        stance_v = r["velocity"][steady][..., 0]
        np.testing.assert_allclose(stance_v, -0.1, atol=1e-9)
        # strokes are centred under the hips
        hips = hip_positions()
        walk = r["time"] > 0.3 + 1.5 * params.cycle  # strokes after the speed ramp
        for leg in range(6):
            xs = r["body"][walk & stance[:, leg], leg, 0]
            assert (xs.max() + xs.min()) / 2 == pytest.approx(hips[leg, 0], abs=2e-3)
            assert xs.max() - xs.min() == pytest.approx(params.stride, abs=2e-3)


def test_swing_lifts_the_foot_and_touches_down_at_ground_level():
    params = WalkParams(stand_time=0.0, lift_height=0.07)
    r = _run(params, 2 * params.cycle)
    z = r["position"][..., 2]
    swing = ~r["stance"]
    assert np.min(z[swing]) == pytest.approx(params.foot_depth - params.lift_height, abs=1e-4)
    np.testing.assert_allclose(z[~swing], params.foot_depth, atol=1e-12)


def test_planar_flow_integrates_the_ground_point_motion():
    p0 = np.array([[0.4, -0.3, -1.1], [-0.5, 0.2, -1.0]])
    for w in (0.0, 0.3, -0.8):
        v = (0.12, -0.03)
        p = p0.copy()
        n = 2000
        for _ in range(n):  # RK4 of p' = -v - w x p

            def f(q, v=v, w=w):
                return np.stack([-v[0] + w * q[:, 1], -v[1] - w * q[:, 0], 0 * q[:, 2]], 1)

            h = 1.0 / n
            k1 = f(p)
            k2 = f(p + h / 2 * k1)
            k3 = f(p + h / 2 * k2)
            k4 = f(p + h * k3)
            p = p + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        np.testing.assert_allclose(planar_flow(p0, v, w, 1.0), p, atol=1e-10)
        np.testing.assert_allclose(planar_flow(planar_flow(p0, v, w, 0.7), v, w, -0.7), p0)


def test_commanded_speed_ramps_at_the_acceleration_limit_and_can_change():
    params = WalkParams(forward_speed=0.2, acceleration=0.1, stand_time=0.5)
    gen = GaitGenerator(params)
    speeds = [gen.step(DT).speed[0] for _ in range(3000)]
    assert speeds[499] == 0.0  # standing
    assert speeds[1499] == pytest.approx(0.1, abs=1e-9)
    assert speeds[2999] == pytest.approx(0.2)
    gen.set_command(forward_speed=0.05, yaw_rate=0.1)
    for _ in range(3000):
        t = gen.step(DT)
    np.testing.assert_allclose(t.speed, [0.05, 0.0, 0.1], atol=1e-12)
    with pytest.raises(ValueError, match="forward_speed"):
        gen.set_command(forward_speed=math.inf)
    with pytest.raises(ValueError, match="dt"):
        gen.step(0.0)


# --- posture ------------------------------------------------------------------------------------
def _posture(**kwargs):
    hips = hip_positions()
    return PostureController(PostureParams(**kwargs), hips, nominal_body_height()), hips


def test_posture_signs():
    ctl, hips = _posture(ki_height=0.0, ki_pitch=0.0, kp_roll=0.5)
    front, rear = hips[:, 0] > 0.1, hips[:, 0] < -0.1
    left, right = hips[:, 1] > 0, hips[:, 1] < 0
    h0 = nominal_body_height()
    # body too low: every leg extends (paper z grows)
    assert np.all(ctl.update(DT, h0 - 0.02, 0.0, 0.0) > 0)
    # body too high: every leg shortens
    assert np.all(ctl.update(DT, h0 + 0.02, 0.0, 0.0) < 0)
    # nose down (pitch > 0): front legs extend, rear legs shorten, middle ones stay
    dz = ctl.update(DT, h0, 0.0, 0.05)
    assert np.all(dz[front] > 0) and np.all(dz[rear] < 0)
    np.testing.assert_allclose(dz[~front & ~rear], 0.0, atol=1e-15)
    # left side up (roll > 0): left legs shorten, right legs extend
    dz = ctl.update(DT, h0, 0.05, 0.0)
    assert np.all(dz[left] < 0) and np.all(dz[right] > 0)
    # rate damping: a nose going down (pitch rate > 0) extends the front legs
    ctl, _ = _posture(kp_height=0, ki_height=0, kp_pitch=0, ki_pitch=0, kd_pitch=0.1)
    dz = ctl.update(DT, h0, 0.0, 0.0, pitch_rate=0.2)
    assert np.all(dz[front] > 0) and np.all(dz[rear] < 0)
    # roll: no proportional term by default (the planar legs cannot roll the body, see
    # PostureParams), only damping of the roll rate: left side rising shortens the left legs
    ctl, _ = _posture()
    np.testing.assert_allclose(ctl.update(DT, h0, 0.05, 0.0), 0.0, atol=1e-15)
    dz = ctl.update(DT, h0, 0.0, 0.0, roll_rate=0.3)
    assert np.all(dz[left] < 0) and np.all(dz[right] > 0)


def test_posture_shift_levels_a_tilted_body_geometrically():
    # with kp = 1 the shift is the height error of each hip: a body pitched by a small angle
    # about its origin, feet on the ground, is levelled by moving each foot by -(R hip)_z
    ctl, hips = _posture(kp_height=1.0, ki_height=0.0, kp_pitch=1.0, ki_pitch=0.0, kp_roll=1.0)
    roll, pitch = 0.01, -0.02
    dz = ctl.update(DT, nominal_body_height(), roll, pitch)
    hip_up = hips[:, 0] * (-pitch) + hips[:, 1] * roll  # small-angle world z of each hip
    np.testing.assert_allclose(dz, -hip_up, atol=1e-12)


def test_posture_integrator_removes_a_steady_error_and_clamps():
    ctl, _ = _posture(kp_height=0.0, ki_height=2.0, kp_pitch=0.0, ki_pitch=0.0, max_shift=0.05)
    h0 = nominal_body_height()
    dz = [ctl.update(DT, h0 - 0.01, 0.0, 0.0)[0] for _ in range(500)]
    assert dz[-1] == pytest.approx(2.0 * 0.01 * 0.5, rel=1e-2)  # ki e t
    for _ in range(10000):
        dz = ctl.update(DT, h0 - 0.05, 0.0, 0.0)
    np.testing.assert_allclose(dz, 0.05, atol=2.0 * 0.05 * DT)  # clamped
    integral = ctl.integral.copy()
    ctl.update(DT, h0 - 0.05, 0.0, 0.0)
    np.testing.assert_array_equal(ctl.integral, integral)  # no wind-up while clamped
    ctl.reset()
    np.testing.assert_array_equal(ctl.shift, 0.0)
    with pytest.raises(ValueError, match="PostureParams"):
        PostureParams(kp_height=-1.0)


# --- load sharing -------------------------------------------------------------------------------
def test_robot_weight_is_the_models_weight():
    model = load_hexapod()
    mass = model.body("torso").subtreemass[0]
    assert robot_weight() == pytest.approx(mass * GRAVITY, rel=1e-12)
    assert robot_weight(payload_kg=12.0) == pytest.approx((mass + 12.0) * GRAVITY, rel=1e-12)
    with pytest.raises(ValueError, match="payload_kg"):
        robot_weight(payload_kg=-1.0)


def test_load_sharing_sums_to_the_weight_and_balances_moments():
    hips = hip_positions()
    feet = hips[:, :2]
    weight = robot_weight(payload_kg=12.0)
    rng = np.random.default_rng(2)
    for _ in range(20):
        w = rng.uniform(0, 1, 6) * (rng.uniform(size=6) > 0.3)
        if not w.any():
            continue
        f = share_load(weight, w, feet)
        assert f.sum() == pytest.approx(weight, rel=1e-12)
        assert np.all(f >= 0)
        np.testing.assert_array_equal(f[w == 0], 0.0)
    # a tripod with the centre of mass inside carries it without a net moment
    tripod = np.array([1, 0, 0, 1, 1, 0], float)
    f = share_load(weight, tripod, feet, com_xy=(0.02, -0.01))
    assert f.sum() == pytest.approx(weight)
    np.testing.assert_allclose(f @ feet, weight * np.array([0.02, -0.01]), atol=1e-9)
    # all six down, centred: symmetric shares
    f = share_load(weight, np.ones(6), feet)
    np.testing.assert_allclose(f[[0, 1, 4, 5]], f[0])
    np.testing.assert_allclose(f @ feet, 0.0, atol=1e-9)
    # nothing in support: nothing carried
    np.testing.assert_array_equal(share_load(weight, np.zeros(6), feet), 0.0)
    with pytest.raises(ValueError, match="load_weight"):
        share_load(weight, np.ones(5), feet)


def test_load_weight_ramps_and_the_shares_follow_the_gait():
    params = WalkParams(stand_time=0.2)
    r = _run(params, 0.2 + 2 * params.cycle)
    load, stance = r["load"], r["stance"]
    np.testing.assert_array_equal(load[~stance], 0.0)
    assert np.all((load >= 0) & (load <= 1))
    # the load ramps: no leg's weight jumps by more than one tick of its ramp
    ramp_ticks = params.load_ramp * params.support_time / DT
    assert np.abs(np.diff(load, axis=0)).max() <= 1.0 / ramp_ticks + 1e-9
    weight = robot_weight()
    feet = r["body"][..., :2]
    sums = [share_load(weight, w, xy).sum() for w, xy in zip(load, feet, strict=True)]
    np.testing.assert_allclose(sums, weight)


# --- the old path of the moved names -------------------------------------------------------------
def test_the_names_that_moved_out_of_gait_are_the_same_objects_from_the_old_path():
    """``from hexapod_env.gait import X`` keeps working for one release for every name that moved
    to the body layer's own modules, with a DeprecationWarning naming the new place."""
    import importlib
    import warnings

    from hexapod_env import gait

    moved = dict(gait._MOVED_TO)
    assert set(moved) >= {"plan_walk", "BodyPlan", "GaitGenerator", "share_load", "hip_positions"}
    assert set(gait.__all__) <= set(vars(gait)) | set(moved)
    for name, module in moved.items():
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            value = getattr(gait, name)
        assert value is getattr(importlib.import_module(module), name), name
        assert [w.category for w in caught] == [DeprecationWarning], name
        assert f"hexapod_env.gait.{name} moved to {module}.{name}" in str(caught[0].message)
    with pytest.raises(AttributeError, match="has no attribute 'nope'"):
        gait.nope  # noqa: B018
