"""Hexapod-v0 (issue 9 items 3 and 8): spaces, the built-in controller under zero action, the
walk, the reward and termination, the scenario under the whole robot, baselines, bad kwargs.

The shared env suite (test_envs, test_scenario, test_rendering, test_env_hardening) runs on
Hexapod-v0 too; this file holds what is the hexapod's own. Episodes are short (``walk_time``
1-1.5 s) except in the walk test: a hexapod tick costs ~6x the leg's.
"""

from __future__ import annotations

import math

import gymnasium as gym
import mujoco
import numpy as np
import pytest

import hexapod_env  # noqa: F401  (registers the envs)
from hexapod_env import layout
from hexapod_env.assets import HEXAPOD_LEG_PREFIXES, load_hexapod
from hexapod_env.baselines import make_policy
from hexapod_env.body_plan import plan_walk
from hexapod_env.controllers import HybridController
from hexapod_env.controllers.gains import ControllerGains
from hexapod_env.envs import HexapodEnv
from hexapod_env.envs.hexapod_v0 import (
    BODY_OBSERVATION,
    BODY_OFFSET,
    VARIANT_DEFAULTS,
    VARIANT_DEFAULTS_V0,
)
from hexapod_env.gait import WalkParams
from hexapod_env.load_sharing import robot_weight
from hexapod_env.simulation import BodyLayer, LegSimulation

FAST = {"walk_time": 1.5}


def _make(**kwargs):
    return gym.make("Hexapod-v0", **{**FAST, **kwargs})


# --- spaces ------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("kwargs", "n"),
    [
        ({"control_mode": "gains"}, 9),
        ({"control_mode": "gains", "per_leg_gains": True}, 54),
        ({"control_mode": "residual"}, 18),
        ({"control_mode": "switch"}, 6),
        ({"control_mode": "torque"}, 18),
    ],
)
def test_action_space_of_each_mode(kwargs, n):
    env = _make(**kwargs)
    assert env.action_space.shape == (n,)
    assert env.observation_space.shape == (6 * 21 + BODY_OBSERVATION.size,) == (145,)


def test_observation_entries_are_what_their_names_say():
    env = _make(reset_noise_scale=0.0).unwrapped
    obs, _ = env.reset(seed=0)
    s, p = env.observation_slices, env.physics
    assert BODY_OFFSET == 126 and s["body_height"].tolist() == [126]
    np.testing.assert_array_equal(obs[s["joint_angles"]], p.joint_angles().astype(np.float32))
    assert obs[s["body_height"]][0] == np.float32(p.torso_height()) == np.float32(1.15)
    np.testing.assert_allclose(obs[s["gravity"]], [0.0, 0.0, -1.0], atol=1e-6)
    np.testing.assert_array_equal(obs[s["command"]], 0.0)
    zero = np.zeros(9, np.float32)
    for _ in range(10):  # standing
        obs = env.step(zero)[0]
    np.testing.assert_array_equal(obs[s["foot_contact"]], 1.0)
    assert np.all(obs[s["foot_force"]] > 0)  # each foot carries its share
    np.testing.assert_allclose(obs[s["body_linear_velocity"]], p.body_velocity(), atol=1e-6)
    np.testing.assert_allclose(obs[s["body_angular_velocity"]], p.gyro(), atol=1e-6)
    for _ in range(75):  # into the walk: the command ramps up
        obs = env.step(zero)[0]
    assert 0.0 < obs[s["command"]][0] <= 0.1 and obs[s["command"]][1:].tolist() == [0.0, 0.0]
    assert set(env.observation_structure) >= {f.name for f in BODY_OBSERVATION}
    assert env.observation_structure["joint_angles"] == 18  # the number of entries (Gymnasium v5)
    assert env.observation_shapes["joint_angles"] == (6, 3)


def test_info_carries_the_documented_keys():
    env = _make()
    _, first = env.reset(seed=0)
    leg_keys = {"foot_error", "foot_position", "foot_reference", "active_law", "decided_law"}
    leg_keys |= {"dsmt_masses", "phase", "contact", "switches"}
    body_keys = {"body_position", "body_height", "tilt", "roll", "pitch", "yaw", "fell"}
    body_keys |= {"body_velocity", "command", "velocity_error", "height_estimate"}
    body_keys |= {"posture_shift", "planned_load"}
    for info in (first, env.step(np.zeros(9, np.float32))[-1]):
        assert leg_keys | body_keys | set(env.unwrapped.REWARD_TERMS) <= set(info)
        assert all(np.shape(info[k])[0] == 6 for k in leg_keys | {"posture_shift"})
        assert info["height_estimate"] == pytest.approx(info["body_height"], abs=0.01)


def test_physics_readouts_match_the_raw_state():
    env = _make(reset_noise_scale=0.05).unwrapped
    env.reset(seed=2)
    for _ in range(30):
        env.step(np.zeros(9, np.float32))
    p, d = env.physics, env.data
    np.testing.assert_array_equal(p.torso_position(), d.qpos[:3])
    quat = d.qpos[3:7]
    mat = np.zeros(9)
    mujoco.mju_quat2Mat(mat, quat / np.linalg.norm(quat))
    mat = mat.reshape(3, 3)
    assert p.torso_upright() == pytest.approx(mat[2, 2], abs=1e-12)
    assert p.tilt() == pytest.approx(math.degrees(math.acos(mat[2, 2])), abs=1e-6)
    np.testing.assert_allclose(p.body_velocity(), mat.T @ d.qvel[:3], atol=1e-12)
    np.testing.assert_allclose(p.gravity(), -mat[2], atol=1e-4)  # the IMU: one tick old


# --- the built-in controller -------------------------------------------------------------------
@pytest.mark.parametrize("variant", ["paper", "improved"])
@pytest.mark.parametrize(
    "kwargs",
    [
        {"control_mode": "gains"},
        {"control_mode": "gains", "per_leg_gains": True},
        {"control_mode": "residual"},
    ],
    ids=["gains", "gains_per_leg", "residual"],
)
def test_zero_action_is_the_built_in_controller(variant, kwargs):
    """Bitwise: the env under zero action = the body layer and the controller alone, built
    here from the documented defaults (VARIANT_DEFAULTS_V0) and stepped at the same start."""
    env = gym.make("Hexapod-v0", variant=variant, walk_time=1.0, **kwargs).unwrapped
    env.reset(seed=0)
    qpos, qvel = env.data.qpos.copy(), env.data.qvel.copy()
    defaults = VARIANT_DEFAULTS_V0[variant]
    model = load_hexapod()
    controller = HybridController(
        variant=variant,
        n_legs=6,
        gains=ControllerGains.from_array(ControllerGains().as_array() * defaults["gain_scale"]),
        torque_limit=(60.0, 150.0, 150.0),
        backend=env.backend,
    )
    sim = LegSimulation(
        model,
        list(HEXAPOD_LEG_PREFIXES),
        controller,
        body=BodyLayer(load_feed_forward=defaults["load_feed_forward"]),
        backend=env.backend,
    )
    shape = "paper" if variant == "paper" else "smooth"
    sim.reset(qpos, qvel, plan_walk(WalkParams(shape=shape), 2001, 0.001))
    zero = np.zeros(env.action_space.shape, np.float32)
    noise = np.zeros((20, 6, layout.NOISE_SIZE))
    for _ in range(env.episode_steps):
        info = env.step(zero)[-1]
        _, status, log = sim.advance(20, noise)
        np.testing.assert_array_equal(
            info["foot_position"], log[-1, :, layout.L_FOOT : layout.L_FOOT + 3]
        )
    np.testing.assert_array_equal(env.data.qpos, sim.data.qpos)
    assert status == "ok" and info["time"] == pytest.approx(2.0)


@pytest.mark.parametrize("variant", ["paper", "improved"])
@pytest.mark.parametrize(
    "env_id, table", [("Hexapod-v0", VARIANT_DEFAULTS_V0), ("Hexapod-v1", VARIANT_DEFAULTS)]
)
def test_variant_defaults_and_their_kwargs(variant, env_id, table):
    env = gym.make(env_id, variant=variant).unwrapped
    defaults = table[variant]
    nominal = ControllerGains().as_array()
    np.testing.assert_allclose(env.controller.gains.as_array(), nominal * defaults["gain_scale"])
    assert env.controller.feed_forward == defaults["load_feed_forward"] == env.load_feed_forward
    assert VARIANT_DEFAULTS_V0 == {
        "paper": {"gain_scale": 2.0, "load_feed_forward": "plan"},
        "improved": {"gain_scale": 1.0, "load_feed_forward": "measured"},
    }
    assert VARIANT_DEFAULTS == {
        "paper": {"gain_scale": 2.0, "load_feed_forward": "plan"},
        "improved": {"gain_scale": 2.0, "load_feed_forward": "plan"},
    }
    other = gym.make(env_id, variant=variant, gain_scale=1.5, load_feed_forward="none")
    np.testing.assert_allclose(other.unwrapped.controller.gains.as_array(), nominal * 1.5)
    assert other.unwrapped.controller.feed_forward == "none"


def _walk(variant, seconds, seed=0, **kwargs):
    """The paper baseline (zero gains action = the built-in controller) over a whole episode:
    the torso's positions, heights, tilts per step, and whether it terminated."""
    env = gym.make("Hexapod-v0", variant=variant, walk_time=seconds, **kwargs)
    policy = make_policy("paper", env)
    obs, info = env.reset(seed=seed)
    track = []
    while True:
        obs, reward, terminated, truncated, info = env.step(policy.predict(obs)[0])
        track.append((info["time"], *info["body_position"], info["tilt"], reward))
        if terminated or truncated:
            return np.array(track), terminated, env.unwrapped


@pytest.mark.slow
@pytest.mark.parametrize("variant", ["paper", "improved"])
def test_the_baseline_walks_forward_and_stays_up_on_flat_ground(variant):
    """The default episode (1 s standing, 20 s walking at 0.1 m/s), seed 0, against the
    issue's flat-ground criteria: no fall, height within 2 cm, speed within 10 %, tilt < 5 deg."""
    track, terminated, env = _walk(variant, 20.0)
    assert not terminated and track[-1, 0] == pytest.approx(21.0)
    walking = track[track[:, 0] > env.walk.stand_time]
    # the plan's distance: a 1 s ramp at 0.1 m/s^2 to 0.1 m/s, then 19 s at 0.1 m/s = 1.95 m
    planned = env._plan.command[:, 0].sum() * env.sim.dt
    assert planned == pytest.approx(1.95, abs=0.005)
    assert track[-1, 1] == pytest.approx(planned, rel=0.10)  # forward, at the command's speed
    assert np.abs(walking[:, 2]).max() < 0.05  # little sideways drift, m
    assert np.abs(walking[:, 3] - 1.15).max() < 0.02  # height within 2 cm
    assert walking[:, 4].max() < 5.0  # tilt, degrees
    assert np.all(walking[:, 5] <= 0) and walking[:, 5].mean() > -2.0


# --- reward and termination --------------------------------------------------------------------
def test_reward_terms_by_name_and_the_fall_penalty():
    env = _make(control_mode="torque").unwrapped
    assert env.REWARD_TERMS == (
        "reward_velocity",
        "reward_height",
        "reward_attitude",
        "reward_tracking",
        "reward_energy",
        "reward_switch",
        "reward_termination",
    )
    _, info = env.reset(seed=0)
    assert {k: info[k] for k in env.REWARD_TERMS} == dict.fromkeys(env.REWARD_TERMS, 0.0)
    zero = np.zeros(18, np.float32)  # no torque: the robot sags onto its body
    steps = 0
    while True:
        _, reward, terminated, truncated, info = env.step(zero)
        steps += 1
        terms = [info[k] for k in env.REWARD_TERMS]
        assert reward == pytest.approx(sum(terms), abs=1e-9) and all(t <= 0 for t in terms)
        if terminated or truncated:
            break
        assert info["reward_termination"] == 0.0 and not info["fell"]
    assert terminated and info["fell"] and not info["diverged"]
    lo, _ = env.task.healthy_height
    assert info["body_height"] < lo or info["tilt"] > env.max_tilt
    left = env.episode_steps - steps
    assert left > 0
    assert info["reward_termination"] == pytest.approx(-left * env.step_termination_penalty)
    # the cost of staying at the fall limits: velocity 5 + height 3.5 + tilt 3 + tracking 6
    assert env.step_termination_penalty == pytest.approx(17.5)


def test_fall_limits_and_foot_error_termination_are_kwargs():
    zero = np.zeros(9, np.float32)
    strict = _make(max_tilt=1e-6)  # any tilt is a fall
    strict.reset(seed=0)
    _, _, terminated, _, info = strict.step(zero)
    assert terminated and info["fell"]
    tight = _make(max_tracking_error=1e-4)
    tight.reset(seed=0)
    _, _, terminated, _, info = tight.step(zero)
    assert not terminated  # the foot-error termination is off by default
    assert info["reward_tracking"] == pytest.approx(-tight.unwrapped.step_tracking_penalty)
    on = _make(max_tracking_error=1e-4, terminate_on_foot_error=True)
    on.reset(seed=0)
    _, _, terminated, _, info = on.step(zero)
    assert terminated and not info["fell"]


def test_velocity_reward_measures_the_step_against_the_command():
    env = _make(reset_noise_scale=0.0).unwrapped
    env.reset(seed=0)
    zero = np.zeros(9, np.float32)
    for _ in range(120):
        info = env.step(zero)[-1]
    # the torso's mean (vx, vy, yaw rate) over the step, its error against the command
    error = np.linalg.norm(info["body_velocity"] - info["command"])
    assert info["velocity_error"] == pytest.approx(error)
    assert info["reward_velocity"] == pytest.approx(-0.1 * min(error, 0.5) / 0.01)
    assert info["command"][0] == pytest.approx(0.1)
    assert info["reward_height"] == pytest.approx(-0.1 * abs(info["body_height"] - 1.15) / 0.01)
    assert info["reward_attitude"] == pytest.approx(-0.1 * info["tilt"])


# --- the scenario under the whole robot --------------------------------------------------------
def test_commands_drawn_at_reset_follow_the_seed():
    env = _make(
        forward_speed_range=(0.05, 0.15), yaw_rate_range=(-0.1, 0.1), lateral_speed_range=(0, 0.02)
    ).unwrapped
    commands = {}
    for seed in (1, 1, 2):
        env.reset(seed=seed)
        commands.setdefault(seed, []).append(env._plan.walk)
    assert commands[1][0] == commands[1][1] != commands[2][0]
    walk = commands[2][0]
    assert 0.05 <= walk.forward_speed <= 0.15 and -0.1 <= walk.yaw_rate <= 0.1
    assert 0.0 <= walk.lateral_speed <= 0.02
    fixed = _make(forward_speed=0.07, yaw_rate=0.02).unwrapped
    fixed.reset(seed=3)
    assert (fixed._plan.walk.forward_speed, fixed._plan.walk.yaw_rate) == (0.07, 0.02)


@pytest.mark.parametrize("gait", ["tripod", "wave", "ripple"])
def test_every_gait_builds_and_steps(gait):
    env = _make(gait=gait, walk_time=1.0).unwrapped
    env.reset(seed=0)
    assert env._plan.walk.gait == gait
    for _ in range(60):
        obs, _, terminated, _, _ = env.step(np.zeros(9, np.float32))
        assert np.all(np.isfinite(obs)) and not terminated


def test_payload_sits_on_the_torso_and_the_load_sharing_knows_it():
    env = _make(payload_kg=12.0).unwrapped
    torso = env.model.body("torso").id
    assert env.model.body_mass[torso] == 12.0
    env.reset(seed=0)
    info = env.step(np.zeros(9, np.float32))[-1]
    assert info["planned_load"].sum() == pytest.approx(robot_weight(payload_kg=12.0))
    assert robot_weight(payload_kg=12.0) == pytest.approx(9.81 * (12.0 + 19.56 + 12.0), rel=1e-2)


def test_rough_terrain_lies_under_the_whole_walk_and_follows_the_seed():
    m = gym.make("Hexapod-v0", terrain="rough").unwrapped.model  # the default 21 s episode
    hid, gid = m.hfield("terrain").id, m.geom("terrain").id
    half_x, half_y = m.hfield_size[hid][:2]
    x0 = m.geom_pos[gid][0]
    # the feet (x = +-0.55 m, y = +-0.25 m at home) over 21 s at 0.1 m/s
    assert x0 - half_x < -0.8 and x0 + half_x > 0.8 + 2.1 and half_y > 0.5
    env = _make(terrain="rough").unwrapped
    m = env.model
    env.reset(seed=1)
    first = m.hfield_data.copy()
    feet = np.array([env.data.site_xpos[m.site(p + "foot").id] for p in HEXAPOD_LEG_PREFIXES])
    # every foot starts above the terrain's highest point (the torso is raised by roughness)
    assert feet[:, 2].min() - env.leg_params.foot_radius >= 0.015 - 1e-9
    env.reset(seed=1)
    np.testing.assert_array_equal(m.hfield_data, first)
    env.reset(seed=2)
    assert not np.array_equal(m.hfield_data, first)


def test_the_step_lies_ahead_of_the_front_feet():
    env = _make(terrain="step").unwrapped
    edges = []
    for seed in range(4):
        env.reset(seed=seed)
        gid = env.model.geom("step").id
        edges.append(env.model.geom_pos[gid][0] - env.model.geom_size[gid][0])
        assert 0.5 * 0.03 <= 2 * env.model.geom_size[gid][2] <= 0.03
    assert all(0.7 <= e <= 0.9 for e in edges) and len(set(edges)) == 4


def test_pushes_act_horizontally_on_the_torso():
    env = _make(push_force=80.0, push_probability=50.0).unwrapped
    env.reset(seed=0)
    torso = env.model.body("torso").id
    pushed = 0
    for _ in range(40):
        info = env.step(np.zeros(9, np.float32))[-1]
        if info["push"]:
            pushed += 1
            force = env.data.xfrc_applied[torso]
            assert np.linalg.norm(force[:2]) == pytest.approx(80.0) and force[2] == 0.0
    assert pushed > 0


def test_mass_and_friction_randomisation_follow_the_seed():
    env = _make(mass_randomization=0.2, friction_randomization=0.3).unwrapped
    segments = env._segment_bodies()
    assert len(segments) == 3 + 18  # the modules and every leg segment
    nominal = env.scenario_runtime.nominal_mass.copy()
    env.reset(seed=3)
    m3, f3 = env.model.body_mass.copy(), env.model.geom_friction.copy()
    assert np.all(np.abs(m3[segments] / nominal[segments] - 1) <= 0.2 + 1e-12)
    assert not np.array_equal(m3[segments], nominal[segments])
    env.reset(seed=3)
    np.testing.assert_array_equal(env.model.body_mass, m3)
    np.testing.assert_array_equal(env.model.geom_friction, f3)


# --- baselines ---------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("name", "mode"),
    [
        ("paper", "gains"),
        ("paper", "residual"),
        ("paper", "switch"),
        ("paper", "torque"),
        ("kinematic", "switch"),
        ("dynamic", "switch"),
        ("threshold", "switch"),
        ("kinematic", "torque"),
        ("constant:0.1", "gains"),
    ],
)
def test_baselines_act_on_the_hexapod(name, mode):
    env = _make(control_mode=mode)
    policy = make_policy(name, env)
    assert policy.n_legs == 6
    obs, _ = env.reset(seed=0)
    for _ in range(10):
        action, _ = policy.predict(obs)
        assert action.shape == env.action_space.shape and np.all(np.abs(action) <= 1)
        obs, reward, *_ = env.step(action)
        assert np.isfinite(reward)
    if name == "kinematic" and mode == "switch":
        np.testing.assert_array_equal(action, -1.0)
    if name == "paper" and mode == "switch":
        decided = obs[env.unwrapped.observation_slices["decided_law"]].reshape(6)
        np.testing.assert_array_equal(policy.predict(obs)[0], 2.0 * decided - 1.0)


# --- bad kwargs ----------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"control_mode": "joystick"}, ValueError, r"control_mode must be one of \('gains'"),
        ({"variant": "best"}, ValueError, r"variant must be one of \('paper', 'improved'\)"),
        ({"gait": "gallop"}, ValueError, r"gait must be one of \('tripod', 'wave', 'ripple'\)"),
        ({"walk_time": 0.0}, ValueError, r"walk_time must be finite and in \(0, 60\]"),
        ({"walk_time": 1e4}, ValueError, r"walk_time must be finite and in \(0, 60\]"),
        ({"stand_time": -1.0}, ValueError, r"stand_time must be finite and in \[0, 10\]"),
        ({"forward_speed": 1.0}, ValueError, r"too fast .* forward_speed up to 0\.333 m/s"),
        ({"gait": "wave", "forward_speed": 0.2}, ValueError, r"forward_speed up to 0\.114"),
        ({"forward_speed": "fast"}, ValueError, "forward_speed must be a number"),
        (
            {"forward_speed_range": (0.0, 2.0)},
            ValueError,
            r"forward_speed_range must be None or a pair \(lo, hi\) with -1 <= lo <= hi <= 1",
        ),
        ({"yaw_rate_range": (0.5, 0.1)}, ValueError, "yaw_rate_range must be None or a pair"),
        ({"yaw_rate_range": (0.0, 1.0)}, ValueError, "too fast"),
        ({"payload_kg": -1.0}, ValueError, r"payload_kg must be finite and in \[0, 30\]"),
        ({"payload_kg": 100.0}, ValueError, r"payload_kg must be finite and in \[0, 30\]"),
        ({"healthy_height_range": (1.2, 1.5)}, ValueError, r"lo < 1\.15 m < hi"),
        ({"healthy_height_range": 1.0}, ValueError, "healthy_height_range must be .* a pair"),
        ({"max_tilt": 0.0}, ValueError, r"max_tilt must be finite and in \(0, 90\]"),
        ({"gain_scale": 10.0}, ValueError, r"gain_scale must be finite and in \[0.25, 4\]"),
        ({"load_feed_forward": "magic"}, ValueError, r"\('plan', 'measured', 'none'\)"),
        ({"per_leg_gains": "yes"}, ValueError, "per_leg_gains must be a bool"),
        ({"terminate_on_foot_error": 1}, ValueError, "terminate_on_foot_error must be a bool"),
        ({"duty_factor": 0.3}, ValueError, r"duty_factor for a tripod gait must be in \[0\.5, 1\)"),
        ({"period": 0.0}, ValueError, r"period must be finite and in \[0\.5, 20\]"),
        ({"period": 0.01}, ValueError, r"period must be finite and in \[0\.5, 20\]"),
        # a short cycle lets a fast command pass the stroke check: the observation's range holds
        (
            {"period": 0.5, "duty_factor": 0.5, "forward_speed": 1.5},
            ValueError,
            r"forward_speed must be finite and in \[-1, 1\]",
        ),
        ({"yaw_rate": -2.0}, ValueError, r"yaw_rate must be finite and in \[-1, 1\]"),
        ({"lift_height": 0.5}, ValueError, r"lift_height must be finite and in \(0, 0\.3\]"),
        ({"reference_shape": "zigzag"}, ValueError, r"\('paper', 'smooth'\)"),
        ({"push_target": "foot"}, ValueError, r"push_target must be one of \('torso',\)"),
        (
            {"terrain": "ice"},
            ValueError,
            r"terrain must be one of \('flat', 'rough', 'step', 'slope', 'stairs', 'mixed'\)",
        ),
        ({"terrain": "rough", "roughness": 0.1}, ValueError, r"roughness must be .* \(0, 0\.05\]"),
        (
            {"terrain": "step", "step_height": 0.2},
            ValueError,
            r"step_height must be .* \(0, 0\.05\]",
        ),
        ({"reset_noise_scale": 0.5}, ValueError, r"reset_noise_scale must be .* \[0, 0\.05\]"),
        ({"law": "sliding"}, ValueError, r"law must be one of \('decide'"),
        ({"law": "dynamic", "control_mode": "switch"}, ValueError, "law='decide'"),
        ({"frame_skip": 10**9}, ValueError, r"frame_skip must be an int in \[1, 21000\]"),
        ({"camera_name": "top"}, ValueError, r"cameras \['side', 'perspective'\]"),
        ({"backend": "gpu"}, ValueError, "python"),
        ({"mount": "rail"}, TypeError, "mount"),
        ({"mass_randomization": 1.0}, ValueError, r"mass_randomization must be .* \[0, 1\)"),
    ],
    ids=lambda v: ",".join(f"{k}={v[k]}" for k in v) if isinstance(v, dict) else None,
)
def test_bad_kwargs_raise_errors_that_say_what_is_allowed(kwargs, error, match):
    with pytest.raises(error, match=match):
        gym.make("Hexapod-v0", **kwargs)


def test_the_bounds_the_errors_name_are_accepted():
    env = HexapodEnv(forward_speed=0.333, walk_time=0.5, payload_kg=30, max_tilt=90)
    env.reset(seed=0)
    assert np.all(np.isfinite(env.step(np.zeros(9, np.float32))[0]))
    HexapodEnv(gain_scale=0.25, walk_time=60.0, reset_noise_scale=0.05)
    # the fastest command the observation holds, on the shortest cycle: observed unclipped
    env = HexapodEnv(period=0.5, duty_factor=0.5, forward_speed=1.0, stand_time=0.0, walk_time=1)
    env.reset(seed=0)
    obs = env.step(np.zeros(9, np.float32))[0]
    command = env.observation_slices["command"]
    assert obs[command][0] == np.float32(env._plan.command[env.sim.tick - 1, 0]) > 0
    HexapodEnv(period=20.0, gait="wave", forward_speed=0.02, walk_time=0.5)
