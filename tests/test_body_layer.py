"""The hexapod's body layer in the 1 kHz loop: the episode plan (body_plan.plan_walk), the per-tick
posture + IK + load rows (simulation.BodyLayer), both backends, and the walk they give."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hexapod_env import layout
from hexapod_env.assets import HEXAPOD_LEG_PREFIXES, load_hexapod, load_leg
from hexapod_env.body_frames import body_to_leg, hip_positions
from hexapod_env.body_plan import BodyPlan, plan_walk
from hexapod_env.controllers import HybridController
from hexapod_env.controllers.hybrid import JointReference
from hexapod_env.gait import WalkParams
from hexapod_env.gait_generator import GaitGenerator
from hexapod_env.kinematics import (
    UnreachableTargetError,
    forward_kinematics,
    joint_space_reference,
)
from hexapod_env.load_sharing import robot_weight, share_load
from hexapod_env.reference import FootReference, GaitParams, Phase
from hexapod_env.robot import LegParams
from hexapod_env.simulation import BodyLayer, LegSimulation

DT = 0.001


@pytest.fixture(scope="module")
def model():
    return load_hexapod()


def _walk(variant: str) -> WalkParams:
    return WalkParams(shape="smooth" if variant == "improved" else "paper")


def _sim(model, variant="improved", backend="numba", ff="measured", controller_backend="numba"):
    ctl = HybridController(n_legs=6, variant=variant, backend=controller_backend)
    return LegSimulation(
        model,
        list(HEXAPOD_LEG_PREFIXES),
        ctl,
        backend=backend,
        body=BodyLayer(load_feed_forward=ff),
    )


def _start(model, seed=0):
    rng = np.random.default_rng(seed)
    qpos = model.key_qpos[0].copy()
    qpos[7:] += rng.normal(0.0, 0.01, 18)
    return qpos, rng.normal(0.0, 0.01, model.nv)


def _tilt_deg(quat) -> float:
    _, x, y, _ = quat
    return math.degrees(math.acos(max(-1.0, min(1.0, 1.0 - 2.0 * (x * x + y * y)))))


# --- the plan ------------------------------------------------------------------------------------
def _assert_row_is_the_generators(plan, k, gen, weight, com=(0.0, 0.0)):
    """Row k of the compiled plan is the generator's state and its shared load."""
    np.testing.assert_allclose(plan.position[k], gen.foot, rtol=0, atol=1e-12)
    np.testing.assert_allclose(plan.velocity[k], gen.foot_vel, rtol=0, atol=1e-12)
    np.testing.assert_allclose(plan.acceleration[k], gen.foot_acc, rtol=0, atol=1e-10)
    np.testing.assert_array_equal(plan.stance[k], ~gen.swinging)
    np.testing.assert_allclose(plan.cycle_phase[k], gen.phase, rtol=0, atol=1e-12)
    np.testing.assert_allclose(plan.command[k], gen.speed, rtol=0, atol=1e-12)
    shared = share_load(weight, gen.load_weight(), gen.foot[:, :2], com)
    np.testing.assert_allclose(plan.load[k], shared, rtol=0, atol=1e-9)


@pytest.mark.parametrize(
    "walk",
    [
        WalkParams(),
        WalkParams(shape="paper", yaw_rate=0.1, stand_time=0.3),
        WalkParams("ripple"),
        WalkParams("wave", load_ramp=0.0, lateral_speed=0.05, stand_time=0.0),
    ],
)
def test_plan_walk_is_the_gait_generator_stepped_and_its_load_shared(walk):
    """The compiled plan equals GaitGenerator.step + share_load (the numpy reference)."""
    n = 1500
    plan = plan_walk(walk, n, DT, payload_kg=3.0)
    gen = GaitGenerator(walk)
    weight = robot_weight(payload_kg=3.0)
    for k in range(n):
        if k:
            gen.step(DT)
        _assert_row_is_the_generators(plan, k, gen, weight)
    assert np.any(~plan.stance) and np.any(plan.stance[-1])
    np.testing.assert_allclose(plan.load.sum(axis=1), weight, rtol=1e-12)
    assert plan.weight == weight and plan.n_ticks == n and plan.dt == DT
    assert plan.nominal_height == pytest.approx(1.15)
    with pytest.raises(ValueError):
        plan.load[0, 0] = 1.0  # read-only


@pytest.mark.parametrize(
    "walk",
    [
        WalkParams(foothold_offset=0.25, ramp="line", stand_time=0.2, touchdown_lead=0.1),
        WalkParams(shape="paper", foothold_offset=0.2, stand_time=0.2, touchdown_lead=0.2),
        WalkParams("ripple", foothold_offset=0.25, ramp="line", stand_time=0.0),
    ],
)
def test_a_command_schedule_plans_as_the_generator_told_the_changes(walk):
    """A per-tick command schedule (with footholds off the hips, either ramp, a centre of mass
    off the origin) equals GaitGenerator.set_command at each change + step + share_load."""
    n = 3300
    changes = {0: (0.1, 0.0, 0.0), 700: (0.0, 0.08, 0.1), 1500: (-0.15, -0.05, -0.15)}
    schedule = np.empty((n, 3))
    for start, command in changes.items():
        schedule[start:] = command
    com = (-0.09, 0.01)
    plan = plan_walk(walk, n, DT, payload_kg=2.0, com_xy=com, commands=schedule)
    gen = GaitGenerator(walk)
    weight = robot_weight(payload_kg=2.0)
    for k in range(n):
        if k in changes:
            vx, vy, w = changes[k]
            gen.set_command(forward_speed=vx, yaw_rate=w, lateral_speed=vy)
        if k:
            gen.step(DT)
        _assert_row_is_the_generators(plan, k, gen, weight, com)
    # the planned twist reached the last command, and the load balances about the com
    np.testing.assert_allclose(plan.command[-1], changes[1500], atol=1e-12)
    moment = (plan.load[:, :, None] * plan.position[:, :, :2]).sum(axis=1)
    walking = np.count_nonzero(plan.load > 0, axis=1) >= 3
    np.testing.assert_allclose(
        moment[walking], np.broadcast_to(weight * np.array(com), moment[walking].shape), atol=1e-6
    )


@pytest.mark.parametrize(
    "walk",
    [
        WalkParams(foothold_offset=0.25, ramp="line", stand_time=0.2, stand_still=True),
        WalkParams(shape="paper", foothold_offset=0.2, stand_still=True, touchdown_lead=0.1),
        WalkParams("ripple", foothold_offset=0.25, stand_time=0.0, stand_still=True),
        WalkParams("wave", load_ramp=0.0, stand_time=0.0, stand_still=True),
    ],
)
def test_standing_still_plans_as_the_generator(walk):
    """A schedule that stops, stands, walks again and starts standing: the compiled plan with
    ``stand_still`` equals the generator's, every foot is down within two cycles of the stop,
    the load weights never jump, and the body only speeds up again once no leg is held."""
    n = 16000
    stop, go = 3000, 9000
    changes = {0: (0.1, 0.0, 0.0), stop: (0.0, 0.0, 0.0), go: (0.05, 0.03, 0.05)}
    schedule = np.empty((n, 3))
    for start, command in changes.items():
        schedule[start:] = command
    plan = plan_walk(walk, n, DT, commands=schedule)
    gen = GaitGenerator(walk)
    weight = robot_weight()
    weights = []
    for k in range(n):
        if k in changes:
            vx, vy, w = changes[k]
            gen.set_command(forward_speed=vx, yaw_rate=w, lateral_speed=vy)
        if k:
            gen.step(DT)
        weights.append(gen.load_weight())
        if k % 7 == 0 or stop - 5 < k < stop + 5 or go - 5 < k < go + 5:
            _assert_row_is_the_generators(plan, k, gen, weight)
    cycle = walk.cycle
    standing = slice(stop + round((2 * cycle + 2.0) / DT), go)  # the speed ramps down first
    assert plan.stance[standing].all()
    np.testing.assert_allclose(plan.load[standing].sum(axis=1), weight, rtol=1e-12)
    assert np.all(plan.command[standing] == 0.0)
    if walk.load_ramp > 0.0:
        assert np.max(np.abs(np.diff(np.array(weights), axis=0))) < 0.01  # ramps, no jump
    walked = plan.command[go:, 0] > 0.0
    assert walked.any() and not walked[0]  # the command waits for the held legs
    first = go + int(np.argmax(walked))
    assert first - go <= round(1.01 * cycle / DT)  # within a cycle
    assert (~plan.stance[go:]).any()  # stepping again


def test_standing_still_from_the_start_never_lifts_a_held_leg():
    walk = WalkParams(forward_speed=0.0, foothold_offset=0.25, stand_still=True)
    plan = plan_walk(walk, 8000, DT)
    lifted = (~plan.stance).any(axis=0)
    # only the first lifters (phase 0 at the end of the stand) swing once
    assert lifted.sum() == 3 and plan.stance[-3000:].all()


def test_the_line_ramp_moves_every_component_together_and_axes_each_at_its_limit():
    """From standing to (0.2, 0.1, 0.2): "line" keeps the twist on the segment to the command
    (its components in the command's proportions), "axes" brings vy first."""
    n = 4000
    for ramp in ("line", "axes"):
        walk = WalkParams(forward_speed=0.2, lateral_speed=0.1, yaw_rate=0.2, ramp=ramp)
        c = plan_walk(walk, n, DT).command
        moving = np.abs(c[:, 0]) > 1e-6
        ratio_y, ratio_w = c[moving, 1] / c[moving, 0], c[moving, 2] / c[moving, 0]
        if ramp == "line":
            np.testing.assert_allclose(ratio_y, 0.5, rtol=1e-9)
            np.testing.assert_allclose(ratio_w, 1.0, rtol=1e-9)
            # vx at 0.1 m/s^2 takes 2 s after the 1 s stand
            assert abs(c[2999, 0] - 0.2) < 1e-3 and abs(c[2500, 0] - 0.15) < 1e-3
        else:
            assert ratio_y.max() > 0.99  # vy and vx both at 0.1 m/s^2 until vy arrives
            assert c[2200, 1] == pytest.approx(0.1) and c[2200, 0] < 0.2
        np.testing.assert_allclose(c[-1], (0.2, 0.1, 0.2), atol=1e-12)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"commands": np.zeros((9, 3))}, "commands must be a finite"),
        ({"commands": np.full((10, 3), np.nan)}, "commands must be a finite"),
        ({"com_xy": (0.0, math.inf)}, "com_xy"),
        ({"n_ticks": 0}, "n_ticks"),
        ({"n_ticks": 1.5}, "n_ticks"),
        ({"dt": 0.0}, "dt"),
        ({"dt": math.nan}, "dt"),
        ({"payload_kg": -1.0}, "payload_kg"),
    ],
)
def test_plan_walk_rejects_bad_arguments(kwargs, match):
    args = {"n_ticks": 10, "dt": DT} | kwargs
    with pytest.raises(ValueError, match=match):
        plan_walk(WalkParams(), **args)


# --- the simulation with a body layer ------------------------------------------------------------
def test_body_layer_arguments_are_checked(model):
    with pytest.raises(ValueError, match="load_feed_forward must be one of"):
        BodyLayer(load_feed_forward="planned")
    with pytest.raises(TypeError, match="PostureParams"):
        BodyLayer(posture=0.5)
    ctl = HybridController(n_legs=2)
    with pytest.raises(ValueError, match="six legs"):
        LegSimulation(model, list(HEXAPOD_LEG_PREFIXES[:2]), ctl, body=BodyLayer())
    leg = load_leg()
    with pytest.raises(ValueError, match="six legs"):
        LegSimulation(leg, [""], HybridController(), body=BodyLayer())


def test_reset_takes_a_plan_with_a_body_layer_and_references_without(model):
    qpos, qvel = _start(model)
    sim = _sim(model, backend="python")
    with pytest.raises(TypeError, match="BodyPlan"):
        sim.reset(qpos, qvel, [FootReference(GaitParams())] * 6)
    plain = LegSimulation(model, list(HEXAPOD_LEG_PREFIXES), HybridController(n_legs=6))
    plan = plan_walk(WalkParams(), 10, DT)
    with pytest.raises(TypeError, match="body=BodyLayer"):
        plain.reset(qpos, qvel, plan)
    with pytest.raises(ValueError, match="ticks every"):
        sim.reset(qpos, qvel, plan_walk(WalkParams(), 10, 0.002))
    with pytest.raises(RuntimeError, match="reset with a BodyPlan"):
        sim.body_readout()


def test_a_plan_out_of_reach_is_refused_at_reset(model):
    qpos, qvel = _start(model)
    sim = _sim(model, backend="python")
    too_deep = plan_walk(WalkParams(foot_depth=1.22), 10, DT)  # 1.22 + 0.1 shift > 1.3 reach
    with pytest.raises(UnreachableTargetError, match="reach"):
        sim.reset(qpos, qvel, too_deep)
    sim.reset(qpos, qvel, plan_walk(WalkParams(foot_depth=1.19), 10, DT))  # 1.29: inside


def test_the_layer_sets_the_controllers_feed_forward(model):
    for ff in ("plan", "measured", "none"):
        sim = _sim(model, variant="paper", ff=ff)
        assert sim.controller.feed_forward == ff
        assert sim.controller.config[layout.C_FEED_FORWARD] == ("none", "measured", "plan").index(
            ff
        )


def test_each_tick_writes_its_row_from_the_plan_and_the_posture(model):
    """Row k: the planned foot in the leg frame plus the posture shift on z, its IK, the
    planned phase, cycle and load; the next tick's row previews the plan with the last shift."""
    qpos, qvel = _start(model)
    sim = _sim(model, backend="python")
    plan = plan_walk(WalkParams(stand_time=0.2), 400, DT)
    sim.reset(qpos, qvel, plan)
    start = sim.body_readout()
    assert start["height"] == pytest.approx(1.15, abs=2e-3)
    np.testing.assert_array_equal(start["shift"], 0.0)
    ticks, status, _ = sim.advance(300, np.zeros((300, 6, 2)))
    assert (ticks, status) == (300, "ok")
    hips = hip_positions()
    params = sim.controller.params
    for k in (0, 150, 299):
        row = sim.table[k]
        pos = body_to_leg(plan.position[k], hips)
        pos[:, 2] += row[:, layout.R_SHIFT]
        np.testing.assert_allclose(row[:, layout.R_POS : layout.R_POS + 3], pos, atol=1e-15)
        q, qd, qdd = joint_space_reference(
            pos, plan.velocity[k] * [1, -1, -1], plan.acceleration[k] * [1, -1, -1], params
        )
        np.testing.assert_allclose(row[:, layout.R_Q : layout.R_Q + 3], q, atol=1e-12)
        np.testing.assert_allclose(row[:, layout.R_QD : layout.R_QD + 3], qd, atol=1e-9)
        np.testing.assert_allclose(row[:, layout.R_QDD : layout.R_QDD + 3], qdd, atol=1e-6)
        phase = np.where(plan.stance[k], Phase.SUPPORT, Phase.SWING)
        np.testing.assert_array_equal(row[:, layout.R_PHASE], phase)
        np.testing.assert_array_equal(row[:, layout.R_CYCLE], plan.cycle_phase[k])
        np.testing.assert_array_equal(row[:, layout.R_LOAD], plan.load[k])
    assert np.any(~plan.stance[299])  # the walk has started: some feet swing
    readout = sim.body_readout()
    np.testing.assert_array_equal(readout["shift"], sim.table[299, :, layout.R_SHIFT])
    np.testing.assert_array_equal(readout["load"], plan.load[299])
    np.testing.assert_array_equal(readout["command"], plan.command[299])
    assert np.any(readout["shift"] != 0.0)
    assert abs(readout["roll"]) < 0.01 and abs(readout["pitch"]) < 0.01
    preview = sim.table[300]
    np.testing.assert_array_equal(preview[:, layout.R_SHIFT], readout["shift"])
    np.testing.assert_array_equal(preview[:, layout.R_LOAD], plan.load[300])
    assert np.all(sim.table[301:] == 0.0)  # not run yet


@pytest.mark.parametrize("blend", [1.0, 0.0])
def test_planned_feed_forward_is_the_same_in_both_controller_backends(blend):
    """feed_forward="plan" adds J^T (0, 0, load) to the output of whichever law runs, in the
    numpy reference and the compiled tick alike."""
    rng = np.random.default_rng(3)
    q = np.array([[0.1, 0.3, 0.5], [-0.1, 0.2, 0.7]])
    qd = rng.normal(0, 0.1, (2, 3))
    rows = np.zeros((2, layout.REF_SIZE))
    rows[:, layout.R_Q : layout.R_Q + 3] = q + 0.001  # small errors: no torque at its limit
    rows[:, layout.R_POS : layout.R_POS + 3] = forward_kinematics(q + 0.001)
    rows[:, layout.R_PHASE] = Phase.SUPPORT
    load = np.array([100.0, 40.0])
    taus = {}
    for ff in ("plan", "none"):
        for backend in ("numba", "numpy"):
            ctl = HybridController(n_legs=2, backend=backend, feed_forward=ff)
            ref = JointReference.from_rows(rows)  # the load comes as a kwarg (R_LOAD)
            taus[ff, backend] = ctl.tick(
                q, qd, [300.0, 300.0], [0.0, 0.0], ref, blend=[blend, blend], load=load
            )
    np.testing.assert_allclose(taus["plan", "numba"], taus["plan", "numpy"], atol=1e-9)
    np.testing.assert_allclose(taus["none", "numba"], taus["none", "numpy"], atol=1e-9)
    diff = taus["plan", "numpy"] - taus["none", "numpy"]
    leg = LegParams()
    s23 = np.sin(q[:, 1] + q[:, 2])
    rho = leg.l2 * np.sin(q[:, 1]) + leg.l3 * s23
    np.testing.assert_allclose(diff[:, 0], 0.0, atol=1e-12)
    np.testing.assert_allclose(diff[:, 1], -rho * load, rtol=1e-9)
    np.testing.assert_allclose(diff[:, 2], -leg.l3 * s23 * load, rtol=1e-9)
    with pytest.raises(ValueError, match="feed_forward must be one of"):
        HybridController(feed_forward="planned")


@pytest.mark.slow
def test_python_backend_walks_like_the_prototype(model):
    """improved, nominal gains, measured feed-forward, seed 0 (docs/hexapod_walking.md §3):
    walks forward at the ramped 0.1 m/s, torso within 2 cm of 1.15 m, tilt small."""
    sim = _sim(model, backend="python")
    walk = _walk("improved")
    n = round((walk.stand_time + 2.0) / DT) + 1
    sim.reset(*_start(model), plan_walk(walk, n, DT))
    x0 = sim.data.qpos[0]
    ticks, status, _ = sim.advance(n - 1, np.zeros((n - 1, 6, 2)))
    assert (ticks, status) == (n - 1, "ok")
    # 2 s of walking with the 1 s ramp at 0.1 m/s^2 from standing: 0.15 m ideal
    assert 0.12 < sim.data.qpos[0] - x0 < 0.18
    assert abs(sim.data.qpos[2] - 1.15) < 0.02
    assert _tilt_deg(sim.data.qpos[3:7]) < 2.0
    assert isinstance(sim.plan, BodyPlan)


# --- the compiled body layer ---------------------------------------------------------------------
@pytest.mark.parametrize(
    ("variant", "ff"),
    [("improved", "measured"), ("paper", "plan"), ("improved", "plan"), ("paper", "none")],
)
def test_compiled_and_python_body_layers_agree(model, variant, ff):
    """400 ticks of walking (after a 0.1 s stand): posture, IK, rows, log and state agree."""
    plan = plan_walk(
        WalkParams(shape="paper" if variant == "paper" else "smooth", stand_time=0.1), 500, DT
    )
    noise = np.random.default_rng(1).standard_normal((400, 6, 2))
    gains = np.full((6, 9), 2.0) if variant == "paper" else None
    runs = []
    for backend in ("numba", "python"):
        sim = _sim(
            model,
            variant,
            backend,
            ff,
            controller_backend="numba" if backend == "numba" else "numpy",
        )
        sim.reset(*_start(model), plan)
        ticks, status, log = sim.advance(400, noise, gain_scale=gains)
        assert (ticks, status) == (400, "ok")
        runs.append((log, sim.table[:401].copy(), sim.data.qpos.copy(), sim.body_readout()))
    (log_c, table_c, qpos_c, body_c), (log_p, table_p, qpos_p, body_p) = runs
    assert np.any(table_c[399, :, layout.R_PHASE] == Phase.SWING)  # walking
    np.testing.assert_allclose(log_c, log_p, atol=1e-9)
    np.testing.assert_allclose(table_c, table_p, atol=1e-12)
    np.testing.assert_allclose(qpos_c, qpos_p, atol=1e-12)
    for key in body_c:
        np.testing.assert_allclose(body_c[key], body_p[key], atol=1e-12)


def test_compiled_body_layer_in_chunks_equals_one_advance(model):
    """The preview of the next row (written after each advance) does not change the walk."""
    plan = plan_walk(WalkParams(stand_time=0.1), 700, DT)
    noise = np.random.default_rng(2).standard_normal((600, 6, 2))
    one = _sim(model)
    one.reset(*_start(model), plan)
    _, _, log_one = one.advance(600, noise)
    chunks = _sim(model)
    chunks.reset(*_start(model), plan)
    parts = [chunks.advance(20, noise[k : k + 20])[2] for k in range(0, 600, 20)]
    np.testing.assert_array_equal(np.concatenate(parts), log_one)
    np.testing.assert_array_equal(chunks.table[:600], one.table[:600])
    np.testing.assert_array_equal(chunks.data.qpos, one.data.qpos)
    # the preview of tick 600 is the plan with the shift of tick 599
    np.testing.assert_array_equal(
        one.table[600, :, layout.R_SHIFT], one.table[599, :, layout.R_SHIFT]
    )
    np.testing.assert_array_equal(one.table[600, :, layout.R_LOAD], plan.load[600])


@pytest.mark.parametrize("variant", ["improved", "paper"])
def test_compiled_walk_stays_up_at_the_commanded_speed(model, variant):
    """Seed 0, flat ground, 5 s of walking at 0.1 m/s (docs/hexapod_walking.md §3): improved at
    nominal gains with the measured feed-forward, paper with gains x2 and the planned load."""
    ff, gains = ("measured", None) if variant == "improved" else ("plan", np.full((6, 9), 2.0))
    sim = _sim(model, variant, ff=ff)
    walk = _walk(variant)
    n = round((walk.stand_time + 5.0) / DT) + 1
    sim.reset(*_start(model), plan_walk(walk, n, DT))
    x, height, tilt = [], [], []
    for _ in range((n - 1) // 100):
        ticks, status, _ = sim.advance(100, np.zeros((100, 6, 2)), gain_scale=gains)
        assert (ticks, status) == (100, "ok")
        x.append(sim.data.qpos[0])
        height.append(sim.data.qpos[2])
        tilt.append(_tilt_deg(sim.data.qpos[3:7]))
    x = np.array(x)
    walking = slice(20, None)  # the speed ramp ends 2 s in (1 s stand + 1 s ramp)
    speed = (x[-1] - x[19]) / (0.1 * (len(x) - 20))
    assert 0.09 < speed < 0.11, speed
    assert np.max(np.abs(np.array(height)[walking] - 1.15)) < 0.02
    assert max(tilt) < 5.0


@pytest.mark.parametrize("shape", ["smooth", "paper"])
def test_the_touchdown_lead_puts_the_foot_down_before_the_swing_ends(shape):
    """With ``touchdown_lead`` 0.1 the planned foot is back at ground level from 90 % of each
    swing on (while x, y still return), and lifted before; 0 keeps the lift over the whole
    swing."""
    for lead in (0.0, 0.1):
        walk = WalkParams(shape=shape, touchdown_lead=lead, stand_time=0.1)
        plan = plan_walk(walk, 2600, DT)
        leg = 0
        swing = ~plan.stance[:, leg]
        start = np.flatnonzero(swing[1:] & ~swing[:-1])[0] + 1
        n = round(walk.swing_time / DT)
        z = plan.position[start : start + n, leg, 2] - plan.position[start - 1, leg, 2]
        tail = z[int(0.9 * n) + 1 :]
        if lead:
            np.testing.assert_allclose(tail, 0.0, atol=1e-12)
        else:
            assert tail[:-1].min() > 0.0  # down only at the swing's last tick
        assert z[: int(0.9 * n) - 1][1:].min() > 0.0
        assert z.max() == pytest.approx(walk.lift_height, rel=1e-3)
