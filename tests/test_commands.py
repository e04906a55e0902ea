"""Hexapod-v1's commands and stance: the changing command (`command_resample_s`, the
`command_range_*`, standing segments), the legs' workspace (`command_workspace`, the
construction check), the footholds off the hips and the load shared on the model's centre of
mass. Episodes are short (a hexapod tick costs ~6x the leg's)."""

from __future__ import annotations

import dataclasses
import itertools
import math

import gymnasium as gym
import mujoco
import numpy as np
import pytest

import hexapod_env  # noqa: F401  (registers the envs)
from hexapod_env.assets import load_hexapod
from hexapod_env.body_frames import AXIS_FLIP, hip_positions
from hexapod_env.body_plan import (
    COXA_LIMIT,
    JOINT_RANGES,
    SINGULAR_CLEARANCE,
    command_workspace,
    plan_walk,
    stroke_paths,
)
from hexapod_env.gait import WalkParams
from hexapod_env.kinematics import inverse_kinematics
from hexapod_env.load_sharing import model_com_xy, robot_weight

# the box the changing command must cover, and the documented part of it that every gait
# setting of the default tripod walks: |vx| + |vy| + 0.6 m x |yaw rate| <= 0.36 m/s
REQUIRED_BOX = ((-0.2, 0.3), (-0.1, 0.1), (-0.2, 0.2))
TRIPOD = WalkParams(foothold_offset=0.25, ramp="line")


def _make(env_id="Hexapod-v1", **kwargs):
    return gym.make(env_id, **{"walk_time": 1.5, **kwargs}).unwrapped


# --- the workspace --------------------------------------------------------------------------------
def test_joint_ranges_are_the_models():
    model = load_hexapod()
    for leg in ("front_left", "rear_right"):
        for j, seg in enumerate(("coxa", "femur", "tibia")):
            np.testing.assert_allclose(model.joint(f"{leg}_{seg}").range, JOINT_RANGES[j])


@pytest.mark.parametrize("shape", ["smooth", "paper"])
def test_the_documented_command_set_is_inside_the_workspace(shape):
    """Every corner and a grid of the box, cut by |vx| + |vy| + 0.6 |w| <= 0.36, is walkable;
    each axis alone covers the required range."""
    walk = WalkParams(foothold_offset=0.25, shape=shape)
    grid = itertools.product(*(np.linspace(lo, hi, 5) for lo, hi in REQUIRED_BOX))
    inside = [c for c in grid if abs(c[0]) + abs(c[1]) + 0.6 * abs(c[2]) <= 0.36 + 1e-9]
    assert len(inside) > 60
    for command in inside:
        assert command_workspace(walk, command) is None, command
    for axis, (lo, hi) in enumerate(REQUIRED_BOX):
        for end in (lo, hi):
            command = np.zeros(3)
            command[axis] = end
            assert command_workspace(walk, command) is None


def test_stroke_paths_keep_clear_of_the_singular_line_as_the_check_says():
    """The check's verdict matches the IK of its paths: clear and within the coxa limit for a
    lateral-plus-turn command, and the far corner of the box too close to the line."""
    hips = hip_positions()
    for command, ok in (((0.0, 0.1, 0.2), True), ((0.3, 0.1, 0.2), False)):
        support, swing = stroke_paths(TRIPOD, command)
        path = (np.concatenate([support, swing]) - hips) * AXIS_FLIP
        side = np.array([1, 1, -1, -1, -1, -1])
        clearance = float(np.min(side * path[..., 0]))
        q = inverse_kinematics(path)
        assert (clearance >= SINGULAR_CLEARANCE and np.abs(q[..., 0]).max() <= COXA_LIMIT) == ok
        reason = command_workspace(TRIPOD, command)
        assert (reason is None) == ok
        if not ok:
            assert "singular line" in reason


def test_feet_under_the_hips_can_only_walk_straight():
    walk = WalkParams()  # foothold_offset 0 (Hexapod-v0)
    assert command_workspace(walk, (0.1, 0.0, 0.0)) is None
    assert "straight beside the hip" in command_workspace(walk, (0.0, 0.1, 0.0))


# --- construction ---------------------------------------------------------------------------------
def test_v0_rejects_the_lateral_command_that_crashed_at_one_second():
    with pytest.raises(ValueError, match="straight beside its hip"):
        _make("Hexapod-v0", forward_speed=0.0, lateral_speed=0.1)


def test_v1_walks_the_lateral_command():
    env = _make(forward_speed=0.0, lateral_speed=0.1, walk_time=1.0)
    env.reset(seed=1)
    action = np.zeros(env.action_space.shape)
    for _ in range(env.episode_steps):  # through t = 1 s, where v0 crashed
        _, _, terminated, truncated, info = env.step(action)
        assert not info["diverged"]
        if terminated or truncated:
            break
    assert truncated and not terminated


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        (
            {"forward_speed": 0.5},
            r"cannot walk .*feasible .*forward_speed in \[-0\.3\d\d, 0\.3\d\d\]",
        ),
        ({"forward_speed": 0.3, "lateral_speed": 0.1, "yaw_rate": 0.2}, "cannot walk"),
        (
            {"variant": "improved", "forward_speed": 0.3, "lateral_speed": 0.1, "yaw_rate": 0.2},
            "singular line",
        ),
        ({"yaw_rate_range": (-0.2, 0.2), "forward_speed": 0.3, "lateral_speed": 0.1}, "cannot"),
        ({"command_resample_s": 2.0, "command_range_vx": (-0.2, 0.6)}, "command_range_vx"),
        ({"command_resample_s": 2.0, "forward_speed_range": (0.0, 0.1)}, "must be None"),
        ({"command_range_vy": (0.2, 0.1)}, "command_range_vy must be"),
        ({"command_standing_probability": 1.5}, "command_standing_probability"),
        ({"command_resample_s": -1.0}, "command_resample_s"),
        ({"foothold_offset": 0.5}, "foothold_offset"),
        ({"command_ramp": "jump"}, "command_ramp"),
    ],
)
def test_bad_commands_are_refused_at_construction(kwargs, match):
    with pytest.raises(ValueError, match=match):
        _make(**kwargs)


# --- the changing command ---------------------------------------------------------------------
def _schedule_env(**kwargs):
    return _make(command_resample_s=1.0, walk_time=6.0, stand_time=0.5, **kwargs)


def test_the_changing_command_is_drawn_from_the_seed_inside_the_box_and_workspace():
    env = _schedule_env(command_standing_probability=0.0)
    env.reset(seed=3)
    first = env._plan
    env.reset(seed=3)
    again = env._plan
    env.reset(seed=4)
    other = env._plan
    np.testing.assert_array_equal(first.command, again.command)
    np.testing.assert_array_equal(first.position, again.position)
    assert not np.array_equal(first.command, other.command)
    # the targets: one per second of the walk, each in the box and walkable
    dt = env.model.opt.timestep
    ticks = np.round((0.5 + np.arange(6) + 0.5) / dt).astype(int)  # mid-segment ticks
    schedule = env._draw_schedule  # the draws themselves, replayed from the same seed
    env.reset(seed=3)
    env.np_random = np.random.default_rng(12345)
    targets = schedule(first.n_ticks, dt)[ticks]
    assert len({tuple(t) for t in targets}) == 6
    box = np.array(REQUIRED_BOX)
    assert np.all((targets >= box[:, 0]) & (targets <= box[:, 1]))
    for target in targets:
        assert command_workspace(env.walk, target) is None
        assert np.any(target != 0.0)


def test_a_drawn_schedule_that_leaves_the_reach_is_drawn_again():
    """Seed 20005, `improved`, 6 s segments over 30 s: the first schedule's transition between
    two walkable commands takes a rear foot out of reach with the posture loop's largest shift
    (a swing replanned mid-change); the reset draws the schedule again from its own generator
    instead of raising, and the seed still gives one episode."""
    from hexapod_env.simulation import check_plan_reach

    kwargs = {"variant": "improved", "command_resample_s": 6.0, "walk_time": 30.0}
    env = gym.make("Hexapod-v1", **kwargs).unwrapped
    draws = []
    original = env._draw_schedule
    env._draw_schedule = lambda *a: draws.append(1) or original(*a)
    env.reset(seed=20005)
    assert len(draws) == 2
    hips = hip_positions(env.body_params)
    check_plan_reach(env._plan, hips, env._body_layer.posture.max_shift, env.controller.params)
    again = gym.make("Hexapod-v1", **kwargs).unwrapped
    again.reset(seed=20005)
    np.testing.assert_array_equal(again._plan.position, env._plan.position)


def test_standing_segments_come_with_their_probability():
    env = _schedule_env(command_standing_probability=1.0)
    env.reset(seed=0)
    np.testing.assert_array_equal(env._plan.command, 0.0)
    env = _make(command_resample_s=0.5, walk_time=30.0, command_standing_probability=0.3)
    env.reset(seed=5)
    dt = env.model.opt.timestep
    env.np_random = np.random.default_rng(7)
    schedule = env._draw_schedule(env._plan.n_ticks, dt)
    starts = np.round((1.0 + 0.5 * np.arange(60) + 0.25) / dt).astype(int)
    standing = np.mean(np.all(schedule[starts] == 0.0, axis=1))
    assert 0.15 < standing < 0.45  # 60 draws at p = 0.3


@pytest.mark.parametrize("variant", ["improved", "paper"])
def test_a_command_change_moves_no_foot_reference_by_a_jump(variant):
    """Across each change the largest per-tick step of every foot's planned position and
    velocity is no larger than within a segment (a fixed command at the fastest of them, the
    same swing shape: the paper's has velocity steps of its own), and the observation's command
    is the plan's ramped twist."""
    env = _schedule_env(command_standing_probability=0.0, variant=variant)
    env.reset(seed=11)
    plan = env._plan
    step_p = np.abs(np.diff(plan.position, axis=0)).max(axis=(1, 2))
    step_v = np.abs(np.diff(plan.velocity, axis=0)).max(axis=(1, 2))
    # the changes: where the ramped command starts to move
    speed = np.abs(np.diff(plan.command, axis=0)).max(axis=1)
    changes = np.flatnonzero((speed[1:] > 0) & (speed[:-1] == 0)) + 1
    assert len(changes) >= 3
    window = np.zeros(len(step_p), bool)
    for c in changes:
        window[max(c - 50, 0) : c + 900] = True  # the change and the swings that replan to it
    fastest = np.abs(plan.command).max(axis=0)
    fixed = plan_walk(
        dataclasses.replace(
            env.walk,
            forward_speed=float(fastest[0]),
            lateral_speed=float(fastest[1]),
            yaw_rate=float(fastest[2]),
        ),
        plan.n_ticks,
        plan.dt,
    )
    bound_p = np.abs(np.diff(fixed.position, axis=0)).max()
    bound_v = np.abs(np.diff(fixed.velocity, axis=0)).max()
    assert step_p[window].max() <= 1.05 * bound_p
    assert step_v[window].max() <= 1.05 * bound_v
    # the observation's command entry is the planned twist of the last tick
    action = np.zeros(env.action_space.shape)
    for _ in range(80):
        obs, *_ = env.step(action)
    command = obs[env.observation_slices["command"]]
    np.testing.assert_allclose(command, plan.command[env.sim.tick - 1], atol=1e-6)


# --- the centre of mass and the loads -------------------------------------------------------------
def test_the_model_com_is_the_mass_weighted_mean_of_the_bodies():
    model = load_hexapod()
    qpos = model.key_qpos[model.key("home").id]
    com = model_com_xy(model, qpos)
    data = mujoco.MjData(model)
    data.qpos[:] = qpos
    mujoco.mj_forward(model, data)
    mass = model.body_mass[1:]
    by_hand = (mass[:, None] * data.xipos[1:]).sum(axis=0) / mass.sum() - data.xpos[1]
    np.testing.assert_allclose(com, by_hand[:2], atol=1e-12)
    assert com[0] == pytest.approx(-0.093, abs=0.001) and abs(com[1]) < 1e-12


def test_v1_plans_the_loads_about_the_models_com_and_v0_about_the_origin():
    for env_id, expect_origin in (("Hexapod-v1", False), ("Hexapod-v0", True)):
        env = _make(env_id)
        env.reset(seed=0)
        plan = env._plan
        com = (0.0, 0.0) if expect_origin else model_com_xy(env.model, env._stance_qpos())
        moment = (plan.load[:, :, None] * plan.position[:, :, :2]).sum(axis=1)
        np.testing.assert_allclose(moment[0], plan.weight * np.array(com), atol=1e-6)
        assert plan.weight == pytest.approx(robot_weight())
        if not expect_origin:
            assert com[0] < -0.09  # v1's splayed stance keeps it behind the origin


def test_paper_stance_loads_match_the_plan_within_15_percent():
    """Flat ground, 0.1 m/s, 4 s: the true contact force per leg over the planned support
    (where the plan loads the foot) against the planned share."""
    env = _make(variant="paper", walk_time=4.0)
    env.reset(seed=20000)
    action = np.zeros(env.action_space.shape)
    force, load, time = [], [], []
    while True:
        _, _, terminated, truncated, _ = env.step(action)
        ticks = env.last_step_ticks()
        force.append(ticks["contact_force"])
        load.append(ticks["intended_load"])
        time.append(ticks["time"])
        if terminated or truncated:
            break
    assert not terminated
    force, load, time = map(np.concatenate, (force, load, time))
    loaded = (load > 1.0) & (time[:, None] > 2.0)
    for leg in range(6):
        measured = force[loaded[:, leg], leg].mean()
        planned = load[loaded[:, leg], leg].mean()
        assert math.isclose(measured, planned, rel_tol=0.15), (leg, measured, planned)


# --- the walk matrix's measures -------------------------------------------------------------------
def test_walk_matrix_drift_and_speed_errors_on_a_hand_built_walk():
    """A body walking at 0.1 m/s along its heading (30 degrees) while drifting 1 cm per metre
    to its left: 1 cm/m cross-track, speed error the drift's share, yaw NaN (not commanded)."""
    from hexapod_env.eval.studies import walk_matrix as wm

    n, dt, heading = 500, 0.02, math.radians(30.0)
    forward = np.array([math.cos(heading), math.sin(heading)])
    left = np.array([-math.sin(heading), math.cos(heading)])
    s = 0.1 * dt * np.arange(n + 1)
    ep = {
        "pos": s[:, None] * forward + 0.01 * s[:, None] * left,
        "yaw": np.full(n + 1, heading),
        "cmd": np.tile([0.1, 0.0, 0.0], (n, 1)),
        "dt_step": dt,
    }
    cross, length = wm._drift(ep, np.ones(n, bool))
    assert cross / length == pytest.approx(0.01, rel=1e-3)
    lin, yaw = wm._relative(np.array([0.1, 0.001, 0.0]), np.array([0.1, 0.0, 0.0]))
    assert lin == pytest.approx(0.01) and math.isnan(yaw)
    # a small drawn component is judged against the floor
    _, yaw = wm._relative(np.array([0.1, 0.0, 0.012]), np.array([0.1, 0.0, 0.01]))
    assert yaw == pytest.approx(0.002 / wm.YAW_FLOOR)


@pytest.mark.parametrize("argv", [["--seeds", "0"], ["--walk-time", "1"], ["--cells", "moon"]])
def test_walk_matrix_refuses_bad_arguments(argv, tmp_path):
    from hexapod_env.eval.studies import walk_matrix as wm

    with pytest.raises(SystemExit):
        wm.main(["--out", str(tmp_path), *argv])


def test_a_command_whose_start_up_leaves_the_reach_is_refused_at_construction():
    """The wave gait's steady diagonal strokes pass the workspace check, but its start-up takes
    a rear foot out of reach: refused when the env is built, with the plan's tick and foot,
    not at the first reset."""
    with pytest.raises(ValueError, match=r"cannot walk the command .*plan tick \d+, leg \d"):
        gym.make("Hexapod-v1", gait="wave", forward_speed=0.1, lateral_speed=0.05)
    gym.make("Hexapod-v1", gait="wave", forward_speed=0.0, lateral_speed=0.1).reset(seed=0)
