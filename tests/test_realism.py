"""Model error and realism: each effect does what it says when on, nothing when off."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from hexapod_env import layout
from hexapod_env.assets import load_leg
from hexapod_env.compiled.controller_tick import MODE_DECIDE, MODE_TORQUE
from hexapod_env.controllers import HybridController, JointReference
from hexapod_env.kinematics import forward_kinematics, inverse_kinematics, jacobian
from hexapod_env.rail import RailSupport
from hexapod_env.realism import ControllerModel, Realism, RealismParams, draw_episode
from hexapod_env.reference import FootReference, GaitParams, Phase
from hexapod_env.robot import GRAVITY, LegParams
from hexapod_env.sensors import ForceSensorModel, ProximitySensorModel
from hexapod_env.simulation import LegSimulation

HOME = np.array([0.0, -0.7074832118, 1.1902491351])
PAYLOAD = 6.0
EVERYTHING = RealismParams(
    mass_error=0.2,
    inertia_error=0.3,
    length_error=0.05,
    payload_kg=(1.0, 3.0),
    joint_friction=(0.5, 2.0),
    joint_damping=(0.1, 1.0),
    actuator_lag=0.005,
    actuator_delay_ticks=2,
    sensor_latency_ticks=3,
    encoder_resolution=2 * math.pi / 4096,
    ground_stiffness=(2000.0, 8000.0),
    ground_damping=(80.0, 200.0),
)


def _sim(backend="numba", mount="rail", variant="improved", **controller_kwargs):
    model = load_leg(mount=mount, payload_kg=PAYLOAD if mount == "rail" else 0.0)
    controller = HybridController(
        variant=variant, backend="numba" if backend == "numba" else "numpy", **controller_kwargs
    )
    return LegSimulation(
        model,
        [""],
        controller,
        proximity=ProximitySensorModel(noise_std=0.001),
        force=ForceSensorModel(noise_std=0.5),
        rail=RailSupport(PAYLOAD + LegParams().total_mass) if mount == "rail" else None,
        backend=backend,
    )


def _reset(sim):
    ref = FootReference(GaitParams(shape="smooth"))
    q0 = inverse_kinematics(ref.start)
    qpos = q0 if sim.rail is None else np.r_[0.0, 0.0, q0]
    sim.reset(qpos, np.zeros(sim.model.nv), [ref])


def _run(sim, ticks, mode=MODE_DECIDE, command=None, seed=4):
    noise = np.random.default_rng(seed).standard_normal((ticks, 1, 2))
    n, status, log = sim.advance(ticks, noise, mode=mode, command=command)
    assert (n, status) == (ticks, "ok")
    return log


# --- parameters -------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"mass_error": -0.1}, r"mass_error must be a number in \[0, 0.5\]"),
        ({"inertia_error": 0.9}, r"inertia_error must be a number in \[0, 0.5\]"),
        ({"length_error": 0.2}, r"length_error must be a number in \[0, 0.1\]"),
        ({"actuator_lag": float("nan")}, "actuator_lag"),
        ({"encoder_resolution": 0.1}, "encoder_resolution"),
        ({"actuator_delay_ticks": 1.5}, "actuator_delay_ticks must be an int in"),
        ({"sensor_latency_ticks": 101}, r"sensor_latency_ticks must be an int in \[0, 100\]"),
        ({"payload_kg": (3.0, 1.0)}, r"payload_kg must be a pair \(lo, hi\)"),
        ({"payload_kg": 2.0}, "payload_kg must be a pair"),
        ({"joint_friction": (-1.0, 1.0)}, "joint_friction"),
        ({"joint_damping": (0.0, 60.0)}, "joint_damping"),
        ({"ground_stiffness": (0.0, 10.0)}, r"ground_stiffness must be a pair \(lo, hi\) with 0 <"),
        ({"ground_damping": (1.0, 2e4)}, "ground_damping"),
    ],
)
def test_bad_realism_parameters_are_rejected(kwargs, match):
    with pytest.raises(ValueError, match=match):
        RealismParams(**kwargs)


def test_ranges_accept_lists_and_the_default_is_ideal():
    assert RealismParams().is_ideal and not RealismParams().model_error
    p = RealismParams(payload_kg=[1, 2], ground_stiffness=[100, 200])
    assert p.payload_kg == (1.0, 2.0) and p.ground_stiffness == (100.0, 200.0)
    assert not p.is_ideal


def test_draws_are_seeded_within_their_bounds_and_off_effects_draw_nothing():
    a = draw_episode(EVERYTHING, np.random.default_rng(7))
    b = draw_episode(EVERYTHING, np.random.default_rng(7))
    assert a.controller_params == b.controller_params
    np.testing.assert_array_equal(a.joint_friction, b.joint_friction)
    nominal = LegParams()
    c = a.controller_params
    assert isinstance(c, ControllerModel) and c != nominal
    for i in (1, 2, 3):
        assert abs(getattr(c, f"m{i}") / getattr(nominal, f"m{i}") - 1) <= 0.2
        assert abs(getattr(c, f"l{i}") / getattr(nominal, f"l{i}") - 1) <= 0.05
        assert getattr(c, f"r{i}") / getattr(c, f"l{i}") == pytest.approx(0.5)
        assert abs(getattr(c, f"inertia_scale{i}") - 1) <= 0.3
    assert np.all((a.payload_kg >= 1) & (a.payload_kg <= 3))
    assert np.all((a.joint_friction >= 0.5) & (a.joint_friction <= 2.0))
    assert np.all((-a.ground_solref[:, 0] >= 2000) & (-a.ground_solref[:, 0] <= 8000))
    rng = np.random.default_rng(7)
    state = rng.bit_generator.state
    ideal = draw_episode(RealismParams(), rng)
    assert rng.bit_generator.state == state  # nothing drawn: the env's stream is unchanged
    assert ideal.controller_params == nominal and ideal.payload_kg is None


def test_controller_model_scales_the_inertias_only():
    m = ControllerModel(inertia_scale2=2.0)
    np.testing.assert_allclose(m.inertia(2), 2 * LegParams().inertia(2))
    np.testing.assert_array_equal(m.inertia(3), LegParams().inertia(3))
    with pytest.raises(ValueError, match="inertia_scale1"):
        ControllerModel(inertia_scale1=0.0)


# --- zero default -----------------------------------------------------------------------------
@pytest.mark.parametrize("backend", ["numba", "python"])
def test_ideal_realism_leaves_the_trajectory_bit_for_bit(backend):
    ticks = 2500 if backend == "numba" else 600
    plain = _sim(backend)
    _reset(plain)
    expected = _run(plain, ticks)
    sim = _sim(backend)
    fields = ("body_mass", "body_inertia", "body_ipos", "dof_damping", "geom_solref")
    model_before = [getattr(sim.model, f).copy() for f in fields]
    rng = np.random.default_rng(0)
    state = rng.bit_generator.state
    Realism(RealismParams(), sim).reset(rng)
    _reset(sim)
    np.testing.assert_array_equal(_run(sim, ticks), expected)
    assert rng.bit_generator.state == state
    for f, before in zip(fields, model_before, strict=True):
        np.testing.assert_array_equal(getattr(sim.model, f), before)


# --- the signal chain -------------------------------------------------------------------------
STEP = np.array([[5.0, -20.0, 10.0]])  # N m, a torque-mode step


@pytest.mark.parametrize("backend", ["numba", "python"])
def test_actuator_lag_is_a_first_order_lag_with_the_set_time_constant(backend):
    lag = 0.02
    sim = _sim(backend, mount="fixed")
    sim.set_signal_chain(actuator_lag=lag)
    _reset(sim)
    log = _run(sim, 100, MODE_TORQUE, STEP)
    applied = log[:, 0, layout.L_TAU : layout.L_TAU + 3]
    k = np.arange(1, 101)[:, None]
    np.testing.assert_allclose(applied, STEP * (1 - np.exp(-k * sim.dt / lag)), rtol=1e-12)
    # after one time constant the torque has covered 1 - 1/e of the step
    np.testing.assert_allclose(applied[round(lag / sim.dt) - 1], STEP[0] * (1 - math.exp(-1)))


@pytest.mark.parametrize("backend", ["numba", "python"])
def test_actuator_dead_time_delays_the_torque_by_whole_ticks(backend):
    sim = _sim(backend, mount="fixed")
    sim.set_signal_chain(actuator_delay_ticks=7)
    _reset(sim)
    first = _run(sim, 30, MODE_TORQUE, STEP)
    second = _run(sim, 30, MODE_TORQUE, -STEP)  # the line carries across calls
    applied = np.concatenate([first, second])[:, 0, layout.L_TAU : layout.L_TAU + 3]
    np.testing.assert_array_equal(applied[:7], 0.0)
    np.testing.assert_array_equal(applied[7:37], np.repeat(STEP, 30, axis=0))
    np.testing.assert_array_equal(applied[37:], np.repeat(-STEP, 23, axis=0))


def test_sensor_latency_delays_every_reading_the_controller_sees():
    """Torque mode: the plant's motion does not depend on the sensors, so the delayed run's
    readings are the ideal run's, shifted."""
    latency = 5
    ideal, late = _sim(mount="fixed"), _sim(mount="fixed")
    late.set_signal_chain(sensor_latency_ticks=latency)
    logs = []
    for sim in (ideal, late):
        _reset(sim)
        logs.append(_run(sim, 400, MODE_TORQUE, np.array([[0.0, 30.0, 20.0]])))
    a, b = logs[0][:, 0], logs[1][:, 0]
    np.testing.assert_array_equal(a[:, layout.L_FOOT : layout.L_FOOT + 3], b[:, :3])  # same plant
    for col in (layout.L_FORCE, layout.L_GAP, layout.L_Q, layout.L_Q + 1, layout.L_Q + 2):
        np.testing.assert_array_equal(b[latency:, col], a[:-latency, col])
        np.testing.assert_array_equal(b[:latency, col], a[0, col])  # the first reading
    assert np.ptp(a[:, layout.L_FORCE]) > 1.0  # the foot did land: the force changed


def test_encoders_quantise_the_measured_angles():
    resolution = 2 * math.pi / 1024
    sim = _sim(mount="fixed")
    sim.set_signal_chain(encoder_resolution=resolution)
    _reset(sim)
    log = _run(sim, 1500)
    measured = log[:, 0, layout.L_Q : layout.L_Q + 3]
    steps = measured / resolution
    np.testing.assert_allclose(steps, np.round(steps), atol=1e-9)
    true_q = inverse_kinematics(log[:, 0, layout.L_FOOT : layout.L_FOOT + 3])
    assert np.abs(measured - true_q).max() <= resolution / 2 + 1e-9
    assert len(np.unique(measured[:, 1])) > 5  # the femur did move through several steps


def test_bad_signal_chain_is_rejected():
    sim = _sim(mount="fixed")
    with pytest.raises(ValueError, match="actuator_lag must be in"):
        sim.set_signal_chain(actuator_lag=-1.0)
    with pytest.raises(ValueError, match="sensor_latency_ticks must be an int"):
        sim.set_signal_chain(sensor_latency_ticks=2.0)


@pytest.mark.slow
def test_compiled_and_python_loops_agree_with_everything_on():
    logs = []
    for backend in ("numba", "python"):
        sim = _sim(backend)
        Realism(EVERYTHING, sim).reset(np.random.default_rng(11))
        _reset(sim)
        logs.append(_run(sim, 2500))
    np.testing.assert_allclose(logs[0], logs[1], atol=1e-8)


# --- the controller's model -------------------------------------------------------------------
@pytest.mark.parametrize("law", ["dynamic", "kinematic"])
def test_model_error_changes_the_law_and_both_backends_agree(law, rng):
    wrong = ControllerModel(l2=0.52, r2=0.26, m2=1.5, m3=2.2, inertia_scale3=1.4)
    fast = HybridController(variant="improved", law=law, backend="numba")
    slow = HybridController(variant="improved", law=law, backend="numpy")
    ref = JointReference(
        position=np.array([[0.05, 0.0, 1.05]]),
        q=HOME[None] + 0.05,
        qd=np.full((1, 3), 0.3),
        qdd=np.full((1, 3), 2.0),
        phase=np.array([float(Phase.SUPPORT)]),
    )
    args = (HOME[None], np.full((1, 3), 0.1), [30.0], [0.0], ref)
    nominal = fast.tick(*args)
    for c in (fast, slow):
        c.reset()
        c.set_params(wrong)
    a, b = fast.tick(*args), slow.tick(*args)
    np.testing.assert_allclose(a, b, atol=1e-10)
    assert np.abs(a - nominal).max() > 0.1  # N m: the model error shows in the torque
    fast.reset()
    fast.set_params(LegParams())
    np.testing.assert_array_equal(fast.tick(*args), nominal)  # and goes away with it
    with pytest.raises(TypeError, match="LegParams"):
        fast.set_params({"m3": 2.0})


def test_the_reference_ik_uses_the_controllers_lengths():
    sim = _sim(mount="fixed")
    Realism(RealismParams(length_error=0.05), sim).reset(np.random.default_rng(3))
    _reset(sim)
    rows = sim.table[:, 0]
    model = sim.controller.params
    np.testing.assert_allclose(
        forward_kinematics(rows[:, layout.R_Q : layout.R_Q + 3], model),
        rows[:, layout.R_POS : layout.R_POS + 3],
        atol=1e-9,
    )
    plant_fk = forward_kinematics(rows[:, layout.R_Q : layout.R_Q + 3], LegParams())
    assert np.abs(plant_fk - rows[:, layout.R_POS : layout.R_POS + 3]).max() > 1e-3


# --- the plant --------------------------------------------------------------------------------
def test_the_payload_hangs_at_the_foot_and_is_not_added_twice():
    payload = 2.5
    sim = _sim(mount="fixed")
    realism = Realism(RealismParams(payload_kg=(payload, payload)), sim)
    model = sim.model
    tibia = model.body("tibia").id
    nominal_mass = model.body_mass[tibia]
    data = mujoco.MjData(model)
    data.qpos[:] = HOME
    mujoco.mj_forward(model, data)
    bias_before = data.qfrc_bias.copy()
    for _ in range(2):
        realism.reset(np.random.default_rng(0))
    assert model.body_mass[tibia] == pytest.approx(nominal_mass + payload)
    mujoco.mj_forward(model, data)
    # holding a point mass at the foot: -J^T (0, 0, m g) more (paper frame, z down)
    expected = -jacobian(HOME[None])[0, 2, :] * payload * GRAVITY
    np.testing.assert_allclose(data.qfrc_bias - bias_before, expected, rtol=1e-9, atol=1e-9)
    # another randomisation that rewrites the mass is respected, not overwritten
    model.body_mass[tibia] = 1.1 * nominal_mass
    realism.reset(np.random.default_rng(0))
    assert model.body_mass[tibia] == pytest.approx(1.1 * nominal_mass + payload)


def test_friction_damping_and_ground_go_into_the_model_and_change_the_motion():
    sim = _sim(mount="fixed")
    realism = Realism(
        RealismParams(
            joint_friction=(1.0, 3.0),
            joint_damping=(0.5, 0.5),
            ground_stiffness=(1000.0, 1000.0),
        ),
        sim,
    )
    episode = realism.reset(np.random.default_rng(2))
    m = sim.model
    np.testing.assert_array_equal(m.dof_frictionloss[:3], episode.joint_friction[0])
    assert np.all((episode.joint_friction >= 1.0) & (episode.joint_friction <= 3.0))
    np.testing.assert_array_equal(m.dof_damping[:3], 0.5)
    np.testing.assert_array_equal(m.geom_solref[m.geom("foot").id], [-1000.0, -141.0])
    _reset(sim)
    real = _run(sim, 2000)
    ideal = _sim(mount="fixed")
    _reset(ideal)
    reference = _run(ideal, 2000)
    assert np.abs(real[:, 0, layout.L_TAU : layout.L_TAU + 3] - reference[:, 0, 3:6]).max() > 0.5
    # softer ground: the loaded foot sinks deeper
    assert real[:, 0, layout.L_FOOT + 2].max() > reference[:, 0, layout.L_FOOT + 2].max()
