"""The 1 kHz loop: compiled and Python backends agree, the rail mount carries its payload."""

from __future__ import annotations

import numpy as np
import pytest

from hexapod_env import layout
from hexapod_env.assets import load_leg
from hexapod_env.compiled import world_loop
from hexapod_env.controllers import HybridController
from hexapod_env.kinematics import inverse_kinematics
from hexapod_env.rail import RailSupport, load_share
from hexapod_env.reference import FootReference, GaitParams, Phase
from hexapod_env.robot import GRAVITY, LegParams
from hexapod_env.sensors import ForceSensorModel, ProximitySensorModel
from hexapod_env.simulation import LegSimulation


def _sim(
    backend,
    variant="paper",
    mount="fixed",
    payload=0.0,
    noise=True,
    controller_backend=None,
    **controller_kwargs,
):
    model = load_leg(mount=mount, payload_kg=payload)
    if controller_backend is None:  # the loop's own
        controller_backend = "numba" if backend == "numba" else "numpy"
    controller = HybridController(variant=variant, backend=controller_backend, **controller_kwargs)
    sim = LegSimulation(
        model,
        [""],
        controller,
        proximity=ProximitySensorModel(noise_std=0.001 if noise else 0.0),
        force=ForceSensorModel(noise_std=0.5 if noise else 0.0),
        rail=RailSupport(payload + LegParams().total_mass) if mount == "rail" else None,
        backend=backend,
    )
    ref = FootReference(GaitParams(shape="smooth" if variant == "improved" else "paper"))
    q0 = inverse_kinematics(ref.start)
    sim.reset(q0 if mount == "fixed" else np.r_[0.0, 0.0, q0], np.zeros(model.nv), [ref])
    return sim


@pytest.mark.parametrize(("variant", "mount"), [("paper", "fixed"), ("improved", "rail")])
def test_compiled_and_python_loops_give_the_same_trajectory(variant, mount):
    noise = np.random.default_rng(5).standard_normal((2500, 1, 2))
    logs = []
    for backend in ("numba", "python"):
        sim = _sim(backend, variant, mount, payload=8.0 if mount == "rail" else 0.0)
        ticks, status, log = sim.advance(2500, noise)  # homing and the first lift-off
        assert (ticks, status) == (2500, "ok")
        logs.append((log, sim.data.qpos.copy()))
    np.testing.assert_allclose(logs[0][0], logs[1][0], atol=1e-9)
    np.testing.assert_allclose(logs[0][1], logs[1][1], atol=1e-12)


@pytest.mark.parametrize(("variant", "mount"), [("paper", "fixed"), ("improved", "rail")])
def test_the_python_loop_is_the_compiled_loops_own_code(variant, mount):
    """With the compiled controller tick in both, the Python loop (simulate's own Python, run by
    the interpreter) and the compiled loop give the same trajectory bit for bit."""
    noise = np.random.default_rng(6).standard_normal((1500, 1, 2))
    runs = []
    for backend in ("numba", "python"):
        payload = 8.0 if mount == "rail" else 0.0
        sim = _sim(backend, variant, mount, payload, controller_backend="numba")
        assert sim.backend == backend
        ticks, status, log = sim.advance(1500, noise)
        assert (ticks, status) == (1500, "ok")
        runs.append((log, sim.data.qpos.copy(), sim.accumulated.copy(), sim.controller.state))
    for compiled, python in zip(*runs, strict=True):
        np.testing.assert_array_equal(compiled, python)


def test_python_simulate_is_simulate_with_its_compiled_callees_swapped():
    loop = world_loop.python_simulate(posture_tick=print)
    assert loop.__code__ is world_loop.simulate.py_func.__code__
    assert loop.__globals__["posture_tick"] is print
    assert loop.__globals__["foot_position"] is world_loop.foot_position.py_func
    with pytest.raises(ValueError, match="calls no compiled function named"):
        world_loop.python_simulate(leg_observation=print)


def test_advance_in_chunks_equals_one_advance():
    noise = np.random.default_rng(1).standard_normal((1000, 1, 2))
    one = _sim("numba")
    _, _, log_one = one.advance(1000, noise)
    chunks = _sim("numba")
    parts = [chunks.advance(20, noise[k : k + 20])[2] for k in range(0, 1000, 20)]
    np.testing.assert_array_equal(np.concatenate(parts), log_one)
    np.testing.assert_array_equal(chunks.data.qpos, one.data.qpos)


def test_divergence_stops_the_loop_with_a_status():
    sim = _sim("numba", noise=False)
    sim.data.qvel[:] = 1e300  # an exploding state
    ticks, status, _ = sim.advance(50, np.zeros((50, 1, 2)))
    assert ticks < 50 and status in ("non-finite state", "MuJoCo warning")


def test_the_leg_carries_the_payload_in_support_on_the_rail():
    payload = 10.0
    sim = _sim("numba", "improved", "rail", payload, noise=False)
    ticks, status, log = sim.advance(sim.n_ticks, np.zeros((sim.n_ticks, 1, 2)))
    assert status == "ok"
    phase = sim.table[:ticks, 0, layout.R_PHASE]
    share = sim.rail_schedule[:ticks, 0]
    carried = (payload + LegParams().total_mass) * GRAVITY
    full = (phase == Phase.SUPPORT) & (share == 1.0)
    assert np.median(log[full, 0, layout.L_FORCE]) == pytest.approx(carried, rel=0.05)
    lifted = sim.table[:ticks, 0, layout.R_POS + 2] < 1.1 - 0.02  # swing, 2 cm above the ground
    assert np.all(log[lifted, 0, layout.L_FORCE] == 0.0)
    # the body walked forward by three strokes
    assert sim.data.qpos[0] == pytest.approx(3 * GaitParams().step_length, abs=0.01)


def test_load_share_ramps_in_and_out():
    dt = 0.01
    phase = np.array([Phase.SWING] * 5 + [Phase.SUPPORT] * 100 + [Phase.SWING] * 5)
    share = load_share(phase, dt, ramp_in=0.5, ramp_out=0.2)
    assert np.all(share[:5] == 0) and np.all(share[-5:] == 0)
    assert share[5] == pytest.approx(0.02) and share[5 + 49] == pytest.approx(1.0)
    assert share[104] == pytest.approx(0.05) and np.all(np.diff(share[5:55]) > 0)
    assert np.all(np.diff(share[85:105]) < 0)


def test_controller_and_model_rates_must_match():
    with pytest.raises(ValueError, match="every step"):
        LegSimulation(load_leg(), [""], HybridController(dt=0.002))


def test_the_threshold_law_follows_the_measured_force_in_the_loop():
    noise = np.random.default_rng(2).standard_normal((6000, 1, 2))
    logs = []
    for backend in ("numba", "python"):
        sim = _sim(backend, "improved", "rail", payload=8.0, law="threshold")
        ticks, status, log = sim.advance(6000, noise)  # homing, swing, touchdown and support
        assert (ticks, status) == (6000, "ok")
        logs.append(log)
    np.testing.assert_allclose(logs[0], logs[1], atol=1e-9)
    log = logs[0][:, 0]
    threshold = sim.controller.force_profile.threshold
    # the law of each tick is the trigger on the force the controller measured at that tick
    np.testing.assert_array_equal(log[:, layout.L_BLEND], log[:, layout.L_FORCE] > threshold)
    assert set(np.unique(log[:, layout.L_BLEND])) == {0.0, 1.0}


@pytest.mark.parametrize("law", ["kinematic", "dynamic"])
def test_a_forced_law_is_applied_throughout_and_the_log_reports_the_decision(law):
    noise = np.random.default_rng(2).standard_normal((3000, 1, 2))
    logs = []
    for backend in ("numba", "python"):
        sim = _sim(backend, "improved", "rail", payload=8.0, law=law)
        ticks, status, log = sim.advance(3000, noise)
        assert (ticks, status) == (3000, "ok")
        logs.append(log)
    np.testing.assert_allclose(logs[0], logs[1], atol=1e-9)
    log = logs[0]
    assert np.all(log[:, 0, layout.L_BLEND] == float(law == "dynamic"))  # applied: the forced law
    decided = log[:, 0, layout.L_LAW]
    assert set(np.unique(decided)) == {0.0, 1.0}  # decided: support reads dynamic, swing not


def test_law_decide_leaves_the_trajectory_bit_for_bit():
    noise = np.random.default_rng(3).standard_normal((2500, 1, 2))
    _, _, default = _sim("numba", "improved", "rail", payload=8.0).advance(2500, noise)
    _, _, decide = _sim("numba", "improved", "rail", payload=8.0, law="decide").advance(2500, noise)
    np.testing.assert_array_equal(default, decide)


@pytest.mark.parametrize("backend", ["numba", "python"])
@pytest.mark.parametrize(
    "chain", [{}, {"sensor_latency_ticks": 3}, {"encoder_resolution": 0.002}], ids=str
)
def test_the_loop_packs_the_observation_leg_observation_gives(backend, chain):
    """advance(observation=...) writes after its last tick what leg_observation gives from
    joint_readings, the last log row and the last tick's reference row, also after a
    divergence (the envs' step observation)."""
    from hexapod_env.compiled.observation import leg_observation
    from hexapod_env.envs.base import _LEG_HIGH, _LEG_LOW

    sim = _sim(backend)
    sim.set_signal_chain(**chain)
    ref = FootReference(GaitParams(shape="paper"))
    sim.reset(inverse_kinematics(ref.start), np.zeros(sim.model.nv), [ref])
    noise = np.random.default_rng(2).standard_normal((20, 1, 2))
    for k in range(4):
        if k == 3:
            sim.data.qvel[:] = 1e300  # an exploding state: NaN -> 0 and clipped
        packed = np.full((1, layout.OBSERVATION_SIZE), np.nan, dtype=np.float32)
        ticks, _, log = sim.advance(20, noise, observation=(_LEG_LOW, _LEG_HIGH, packed))
        q, qd = sim.joint_readings()
        expected = np.empty_like(packed)
        row = sim.table[min(sim.tick - 1, sim.n_ticks - 1)]
        leg_observation(q, qd, log[ticks - 1], row, _LEG_LOW, _LEG_HIGH, expected)
        assert packed.tobytes() == expected.tobytes()


def test_advance_takes_gains_or_a_gain_scale_not_both():
    sim = _sim("numba")
    gain_scale = np.full((1, 9), 1.5)
    gains = sim.controller.effective_gains(gain_scale)
    noise = np.zeros((30, 1, 2))
    twin = _sim("numba")
    _, _, log = sim.advance(30, noise, gain_scale=gain_scale)
    _, _, log_gains = twin.advance(30, noise, gains=gains)
    np.testing.assert_array_equal(log_gains, log)
    with pytest.raises(ValueError, match="not both"):
        sim.advance(1, noise, gain_scale=gain_scale, gains=gains)


def test_a_deep_copy_steps_its_own_data():
    """The loop's views of the MjData's arrays are the simulation's own: a copy made after an
    advance (as the envs' __deepcopy__ makes it: the stateless ctypes mj_step shared) steps its
    own MjData, the same trajectory as the original."""
    import copy

    sim = _sim("numba")
    noise = np.random.default_rng(3).standard_normal((40, 1, 2))
    sim.advance(20, noise[:20])
    twin = copy.deepcopy(sim, {id(sim._step_fn): sim._step_fn})
    qpos = sim.data.qpos.copy()
    _, _, log_twin = twin.advance(20, noise[20:])
    np.testing.assert_array_equal(sim.data.qpos, qpos)  # the original did not move
    _, _, log = sim.advance(20, noise[20:])
    np.testing.assert_array_equal(log_twin, log)
    np.testing.assert_array_equal(twin.data.qpos, sim.data.qpos)
