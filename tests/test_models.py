"""The MJCF models: Table 1 numbers, names, keyframes, clean stepping, and the foot sensors."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from hexapod_env import dynamics as D
from hexapod_env import kinematics as K
from hexapod_env.assets import (
    HEXAPOD_LEG_PREFIXES,
    HEXAPOD_SCENE_XML,
    LEG_SCENE_XML,
    load_hexapod,
    load_leg,
)
from hexapod_env.readouts import LegReadout
from hexapod_env.robot import GRAVITY, GROUND_Z, BodyParams, ContactParams, LegParams
from hexapod_env.sensors import ProximitySensorModel


def _warnings(data: mujoco.MjData) -> dict[str, int]:
    return {
        mujoco.mjtWarning(i).name: int(data.warning[i].number)
        for i in range(len(data.warning))
        if data.warning[i].number
    }


def _hold(model, data, readouts, q_target, seconds, kp=800.0, kd=40.0):
    """PD + gravity-compensation hold of every leg at q_target for ``seconds``."""
    for _ in range(int(seconds / model.opt.timestep)):
        for r in readouts:
            q, qd = r.joint_angles(data), r.joint_velocities(data)
            tau = kp * (q_target - q) - kd * qd + D.gravity_vector(q)
            data.ctrl[r.actuator_ids] = np.clip(tau, -r.torque_limit, r.torque_limit)
        mujoco.mj_step(model, data)


def test_xml_files_load_as_is_and_equal_the_default_loaders():
    for path, loader in ((LEG_SCENE_XML, load_leg), (HEXAPOD_SCENE_XML, load_hexapod)):
        from_xml = mujoco.MjModel.from_xml_path(str(path))
        built = loader()
        for field in (
            "body_mass",
            "body_ipos",
            "body_inertia",
            "body_pos",
            "geom_size",
            "key_qpos",
        ):
            np.testing.assert_allclose(getattr(from_xml, field), getattr(built, field), atol=1e-9)


def test_leg_masses_coms_and_inertias_are_table_1(params):
    model = load_leg()
    for i, name in enumerate(("coxa", "femur", "tibia"), start=1):
        body = model.body(name)
        assert body.mass[0] == pytest.approx(params.masses[i - 1], abs=1e-12)
        np.testing.assert_allclose(body.ipos, [0, 0, params.com_distances[i - 1]], atol=1e-12)
        np.testing.assert_allclose(body.inertia, params.inertia(i), atol=1e-10)
    # segment lengths: joint-to-joint offsets and the foot site
    assert model.body("femur").pos[2] == pytest.approx(params.l1)
    assert model.body("tibia").pos[2] == pytest.approx(params.l2)
    assert model.site("foot").pos[2] == pytest.approx(params.l3)
    assert model.geom("foot").size[0] == pytest.approx(params.foot_radius)
    # Table 1 values themselves
    assert (params.l1, params.l2, params.l3) == (0.1, 0.5, 0.7)
    assert (params.r1, params.r2, params.r3) == (0.05, 0.25, 0.35)
    assert (params.m1, params.m2, params.m3) == (0.25, 1.25, 1.76)


def test_hexapod_masses_and_layout():
    body = BodyParams()
    leg = LegParams()
    model = load_hexapod()
    assert model.nu == 18
    assert model.body("torso").subtreemass[0] == pytest.approx(body.total_mass + 6 * leg.total_mass)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    mujoco.mj_forward(model, data)
    for prefix in HEXAPOD_LEG_PREFIXES:
        readout = LegReadout(model, prefix)
        np.testing.assert_allclose(readout.foot_position(data), [0.0, 0.0, GROUND_Z], atol=1e-9)
        # every leg's paper frame is its module frame turned by pi about x
        _, rot = readout.paper_frame(data)
        np.testing.assert_allclose(rot, np.diag([1.0, -1.0, -1.0]), atol=1e-12)
        for i, name in enumerate(("coxa", "femur", "tibia"), start=1):
            assert model.body(prefix + name).mass[0] == pytest.approx(leg.masses[i - 1])
    for sensor in ("imu_acc", "imu_gyro", "imu_quat"):
        assert model.sensor(sensor).dim[0] in (3, 4)
    assert model.joint("root").type[0] == mujoco.mjtJoint.mjJNT_FREE


@pytest.mark.parametrize("loader", [load_leg, load_hexapod])
def test_every_element_is_named_and_home_exists(loader):
    model = loader()
    kinds = [
        (model.nbody, model.body, 1),  # body 0 is the world
        (model.njnt, model.joint, 0),
        (model.nsite, model.site, 0),
        (model.nu, model.actuator, 0),
        (model.nsensor, model.sensor, 0),
    ]
    for count, get, start in kinds:
        names = [get(i).name for i in range(start, count)]
        assert all(names), f"unnamed element among {names}"
        assert len(set(names)) == len(names)
    assert model.key("home").id == 0
    assert model.opt.timestep == 0.001


def test_leg_mount_puts_the_foot_on_the_ground_at_home():
    model = load_leg()
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    mujoco.mj_forward(model, data)
    readout = LegReadout(model)
    np.testing.assert_allclose(readout.foot_position(data), [0, 0, GROUND_Z], atol=1e-9)
    assert data.site_xpos[readout.foot_site][2] == pytest.approx(LegParams().foot_radius)


@pytest.mark.parametrize(
    "loader", [load_leg, load_hexapod, lambda: load_leg(mount="rail", payload_kg=10.0)]
)
def test_one_second_of_random_torques_gives_no_warnings(loader, rng):
    model = loader()
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    lo, hi = model.actuator_ctrlrange.T
    for step in range(1000):
        if step % 20 == 0:
            data.ctrl[:] = rng.uniform(lo, hi)
        mujoco.mj_step(model, data)
    assert _warnings(data) == {}
    assert np.all(np.isfinite(data.qpos)) and np.all(np.isfinite(data.qvel))


def test_foot_force_is_zero_in_the_air():
    model = load_leg()
    data = mujoco.MjData(model)
    readout = LegReadout(model)
    q_air = K.inverse_kinematics([0.1, 0.0, 0.95])
    data.qpos[readout.qpos_adr] = q_air
    mujoco.mj_forward(model, data)
    _hold(model, data, [readout], q_air, 0.5)
    assert readout.foot_force(data) == 0.0


def test_foot_force_reads_the_supported_weight_on_the_rail():
    payload = 12.0
    model = load_leg(mount="rail", payload_kg=payload)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    mujoco.mj_forward(model, data)
    readout = LegReadout(model)
    _hold(model, data, [readout], model.key_qpos[0][readout.qpos_adr], 1.5, kp=3000.0, kd=150.0)
    weight = (payload + LegParams().total_mass) * GRAVITY
    assert readout.foot_force(data) == pytest.approx(weight, rel=0.01)


def test_hexapod_feet_carry_the_robot_weight():
    model = load_hexapod()
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    mujoco.mj_forward(model, data)
    readouts = [LegReadout(model, p) for p in HEXAPOD_LEG_PREFIXES]
    home = model.key_qpos[0][readouts[0].qpos_adr]
    _hold(model, data, readouts, home, 1.5, kp=3000.0, kd=150.0)
    total = sum(r.foot_force(data) for r in readouts)
    weight = model.body("torso").subtreemass[0] * GRAVITY
    assert total == pytest.approx(weight, rel=0.01)
    assert _warnings(data) == {}


def test_ground_contact_uses_the_contact_parameters():
    contact = ContactParams(stiffness=8000.0, damping=120.0, impedance=0.9, friction=0.7)
    model = load_leg(contact=contact)
    foot = model.geom("foot")
    np.testing.assert_allclose(foot.solref, [-8000.0, -120.0])
    np.testing.assert_allclose(foot.solimp[:2], [0.9, 0.9])
    assert foot.friction[0] == pytest.approx(0.7)
    assert foot.priority[0] > model.geom("floor").priority[0]  # the foot's parameters win


def test_stiffer_ground_compresses_less():
    depths = []
    for k in (2000.0, 8000.0):
        model = load_leg(
            mount="rail", payload_kg=10.0, contact=ContactParams(stiffness=k, damping=2 * k**0.5)
        )
        data = mujoco.MjData(model)
        mujoco.mj_resetDataKeyframe(model, data, 0)
        readout = LegReadout(model)
        _hold(model, data, [readout], model.key_qpos[0][readout.qpos_adr], 1.0, 3000.0, 150.0)
        depths.append(LegParams().foot_radius - data.site_xpos[readout.foot_site][2])
    assert depths[0] > 0 and depths[1] > 0
    assert depths[0] == pytest.approx(4 * depths[1], rel=0.1)  # x ~ F / k


def test_proximity_reads_the_foot_height(rng):
    """Across the gait's workspace the sensor gives the sole's height above the ground."""
    model = load_leg()
    data = mujoco.MjData(model)
    readout = LegReadout(model)
    sensor = ProximitySensorModel(amplitude=0.0)
    targets = np.column_stack(
        [rng.uniform(-0.3, 0.3, 200), rng.uniform(-0.15, 0.15, 200), rng.uniform(0.8, 1.09, 200)]
    )
    for q in K.inverse_kinematics(targets):
        data.qpos[readout.qpos_adr] = q
        mujoco.mj_forward(model, data)
        foot_z = data.site_xpos[readout.foot_site][2]
        gap = sensor.true_gap(readout.proximity_range(data), readout.proximity_cos_down(data))
        assert gap == pytest.approx(foot_z - LegParams().foot_radius, abs=1e-9)


def test_proximity_with_the_ray_pointing_up_reads_max_range():
    model = load_leg()
    data = mujoco.MjData(model)
    readout = LegReadout(model)
    data.qpos[readout.qpos_adr] = [0.0, 0.0, 2.8]  # shank folded up past horizontal
    mujoco.mj_forward(model, data)
    assert readout.proximity_cos_down(data) < 0
    sensor = ProximitySensorModel()
    assert sensor.true_gap(readout.proximity_range(data), readout.proximity_cos_down(data)) == 2.0


def test_rail_mount_layout():
    model = load_leg(mount="rail", payload_kg=5.0)
    joints = [model.joint(i).name for i in range(model.njnt)]
    assert joints == ["carriage", "rail", "coxa", "femur", "tibia"]
    actuators = [model.actuator(i).name for i in range(model.nu)]
    assert actuators == ["coxa", "femur", "tibia", "rail_support", "carriage_drive"]
    # the rail is vertical (world up), the carriage horizontal along the paper's x (forward)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    np.testing.assert_allclose(data.xaxis[model.joint("rail").id], [0, 0, 1], atol=1e-12)
    np.testing.assert_allclose(data.xaxis[model.joint("carriage").id], [1, 0, 0], atol=1e-12)
    assert model.body("mount").mass[0] == pytest.approx(5.0)
    with pytest.raises(ValueError, match="rail"):
        load_leg(payload_kg=3.0)
    with pytest.raises(ValueError, match="payload_kg > 0"):
        load_leg(mount="rail")
    with pytest.raises(ValueError, match="mount must be one of"):
        load_leg(mount="wall")


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"l2": -0.5}, "l2"),
        ({"m3": float("nan")}, "m3"),
        ({"r2": 0.6}, "beyond the segment"),
    ],
)
def test_impossible_leg_geometry_is_rejected(kwargs, match):
    with pytest.raises(ValueError, match=match):
        LegParams(**kwargs)
