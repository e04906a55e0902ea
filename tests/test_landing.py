"""Landing on the sensed ground (hexapod_env.landing): the numpy oracle against the compiled twin,
hand-built cases of each rule, and the walking env with ``landing="sensed"``."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import hexapod_env  # noqa: F401  (registers the envs)
from hexapod_env import layout
from hexapod_env.compiled.body_layer import body_row, landing_row, landing_update
from hexapod_env.controllers.hybrid import HybridController
from hexapod_env.gait import SWING_FREEZE
from hexapod_env.kinematics import forward_kinematics, inverse_kinematics
from hexapod_env.landing import (
    LANDING_STATE,
    NO_CAP,
    LandingParams,
    SensedLanding,
    pack_config,
    store_state,
)
from hexapod_env.robot import LegParams
from hexapod_env.terrain import terrain_height

DT = 1e-3
DEPTH = 1.1
SWING_FRACTION = 0.4
SWING_TIME = 0.8


def _landing(**params) -> SensedLanding:
    land = SensedLanding(LandingParams(**params), DEPTH, SWING_FRACTION, SWING_TIME, DT)
    land.reset(np.ones(6, bool))
    return land


def _feet_at(z: np.ndarray) -> np.ndarray:
    """Joint angles (6, 3) that put each foot at paper (0.45, 0, z)."""
    params = LegParams()
    return np.array([inverse_kinematics(np.array([0.45, 0.0, zi]), params) for zi in z])


def test_params_refuse_out_of_range_values():
    with pytest.raises(ValueError, match="search_speed"):
        LandingParams(search_speed=-0.1)
    with pytest.raises(ValueError, match="land_from"):
        LandingParams(land_from=1.5)


def test_a_foot_that_touches_late_in_its_swing_holds_just_below_where_it_touched():
    land = _landing()
    stance = np.ones(6, bool)
    stance[0] = False
    zeros = np.zeros(6)
    land.update(stance, np.full(6, 0.5), np.full(6, DEPTH), zeros, np.full(6, 2.0), zeros)
    assert not land.landed[0] and land.landed[1:].all()  # lifted off
    # at 90 % of the swing the foot touches 2 cm above the plan's ground
    cycle = np.full(6, 0.9 * SWING_FRACTION)
    foot_z = np.full(6, DEPTH)
    foot_z[0] = DEPTH - 0.02
    force = np.zeros(6)
    force[0] = 50.0
    land.update(stance, cycle, foot_z, force, np.zeros(6), zeros)
    assert land.landed[0]
    assert land.ground[0] == pytest.approx(DEPTH - 0.02 + land.params.press_depth)
    z, vz, az = land.z_rows(stance, cycle, np.full(6, DEPTH - 0.01), np.ones(6), np.ones(6))
    assert z[0] == pytest.approx(DEPTH - 0.02 + land.params.press_depth)
    assert vz[0] == 0.0 and az[0] == 0.0
    # the others stand on the plan's ground
    assert np.allclose(z[1:], DEPTH)


def test_a_scuff_early_in_the_swing_does_not_land_the_foot():
    land = _landing()
    stance = np.zeros(6, bool)
    force = np.full(6, 50.0)
    zeros = np.zeros(6)
    land.update(stance, np.full(6, 0.2 * SWING_FRACTION), np.full(6, DEPTH), force, zeros, zeros)
    assert not land.landed.any()


def test_a_foot_not_landed_at_touchdown_extends_at_the_search_speed_to_the_search_depth():
    land = _landing()
    zeros = np.zeros(6)
    far = np.full(6, 2.0)
    swing = np.zeros(6, bool)
    land.update(swing, np.full(6, 0.1), np.full(6, DEPTH), zeros, far, zeros)
    stance = np.ones(6, bool)
    p = land.params
    n = 30
    for _ in range(n):
        land.update(stance, np.full(6, 0.5), np.full(6, DEPTH), zeros, far, zeros)
    z, vz, _ = land.z_rows(stance, np.full(6, 0.5), np.full(6, DEPTH), zeros, zeros)
    assert np.allclose(z, DEPTH + n * p.search_speed * DT)
    assert np.allclose(vz, p.search_speed)
    for _ in range(int(p.search_depth / (p.search_speed * DT)) + 10):
        land.update(stance, np.full(6, 0.5), np.full(6, DEPTH), zeros, far, zeros)
    z, vz, _ = land.z_rows(stance, np.full(6, 0.5), np.full(6, DEPTH), zeros, zeros)
    assert np.allclose(z, DEPTH + p.search_depth) and np.allclose(vz, 0.0)


def test_the_proximity_reading_sets_where_the_swing_comes_down():
    """Ground 3 cm below the plan's: the filtered estimate converges to +3 cm and the swing's
    z at its end is the plan's plus that offset."""
    land = _landing(proximity_alpha=0.2)
    zeros = np.zeros(6)
    swing = np.zeros(6, bool)
    foot_z = np.full(6, DEPTH - 0.05)
    gap = np.full(6, 0.08)  # the ground at DEPTH + 0.03
    for s in np.linspace(0.0, 1.0 - SWING_FREEZE - 1e-6, 200):
        land.update(swing, np.full(6, s * SWING_FRACTION), foot_z, zeros, gap, zeros)
    assert np.allclose(land.target, 0.03, atol=1e-6)
    z, _, _ = land.z_rows(swing, np.full(6, SWING_FRACTION), np.full(6, DEPTH), zeros, zeros)
    assert np.allclose(z, DEPTH + 0.03, atol=1e-6)
    # after the freeze a reading moves nothing
    land.update(swing, np.full(6, 0.95 * SWING_FRACTION), foot_z, zeros, gap * 0, zeros)
    assert np.allclose(land.target, 0.03, atol=1e-6)


def test_an_approaching_foot_is_led_at_most_the_approach_lead_below_itself():
    land = _landing(approach_gap=0.01)
    zeros = np.zeros(6)
    far = np.full(6, 2.0)
    land.update(np.zeros(6, bool), np.full(6, 0.1), np.full(6, DEPTH), zeros, far, zeros)
    stance = np.ones(6, bool)
    foot_z = np.full(6, DEPTH - 0.008)  # 8 mm above the plan's ground, 5 mm reading
    land.update(stance, np.full(6, 0.5), foot_z, zeros, np.full(6, 0.005), zeros)
    assert np.allclose(land.cap, foot_z + land.params.approach_lead)
    z, vz, _ = land.z_rows(stance, np.full(6, 0.5), np.full(6, DEPTH), zeros, zeros)
    assert np.allclose(z, foot_z + land.params.approach_lead) and np.allclose(vz, 0.0)
    assert _landing().cap.tolist() == [NO_CAP] * 6


@pytest.mark.parametrize("hand_over", [False, True])
def test_loads_go_to_the_landed_feet_only(hand_over):
    land = _landing(hand_over_load=hand_over)
    land.landed = np.array([True, True, False, True, False, False])
    stance = np.array([True, True, True, False, False, False])
    plan = np.array([100.0, 80.0, 60.0, 0.0, 0.0, 0.0])
    loads = land.loads(stance, plan)
    assert loads[2] == 0.0 and loads[3:].tolist() == [0.0, 0.0, 0.0]
    if hand_over:
        assert loads.sum() == pytest.approx(plan.sum())
        assert loads[0] / loads[1] == pytest.approx(100.0 / 80.0)
    else:
        assert loads[:2].tolist() == [100.0, 80.0]


def _compiled_setup(land: SensedLanding, hips: np.ndarray):
    cfg = HybridController(n_legs=6).config
    body_cfg = np.zeros(layout.BODY_CONFIG_SIZE)
    pack_config(body_cfg, land.params)
    body_cfg[layout.BC_FOOT_DEPTH] = DEPTH
    body_cfg[layout.BC_SWING_FRACTION] = SWING_FRACTION
    body_cfg[layout.BC_SWING_TIME] = SWING_TIME
    body_cfg[layout.BODY_CONFIG.slice("hips")] = hips.ravel()
    state = np.zeros(layout.BODY_STATE_SIZE)
    store_state(land, state)
    return cfg, body_cfg, state


@pytest.mark.parametrize("approach_gap", [0.0, 0.01])
def test_the_compiled_landing_equals_the_numpy_oracle_on_a_random_walk(approach_gap):
    """Random plans, joint readings, forces and gaps over 400 ticks, the swing and support
    phases cycling: the compiled update and row equal the numpy ones."""
    rng = np.random.default_rng(7)
    land = _landing(approach_gap=approach_gap, hand_over_load=bool(approach_gap))
    hips = np.array([[0.55 * (1 - i // 2), 0.2 * (-1) ** i, -0.05] for i in range(6)])
    cfg, body_cfg, state = _compiled_setup(land, hips)
    params = LegParams()
    p = np.empty(3)
    for k in range(400):
        cycle = (k * 0.0125 + np.arange(6) * 0.5) % 1.0
        stance = cycle >= SWING_FRACTION
        plan_row = np.zeros((6, layout.PLAN_SIZE))
        plan_row[:, layout.PL_POS] = hips[:, 0] + rng.uniform(-0.1, 0.1, 6)
        plan_row[:, layout.PL_POS + 1] = hips[:, 1] + rng.uniform(0.3, 0.5, 6) * np.sign(hips[:, 1])
        plan_row[:, layout.PL_POS + 2] = hips[:, 2] - DEPTH + np.where(stance, 0.0, 0.04)
        plan_row[:, layout.PL_VEL : layout.PL_VEL + 3] = rng.normal(0, 0.1, (6, 3))
        plan_row[:, layout.PL_ACC : layout.PL_ACC + 3] = rng.normal(0, 0.5, (6, 3))
        plan_row[:, layout.PL_STANCE] = stance
        plan_row[:, layout.PL_CYCLE] = cycle
        plan_row[:, layout.PL_LOAD] = np.where(stance, rng.uniform(20, 100, 6), 0.0)
        q = _feet_at(DEPTH + rng.uniform(-0.03, 0.01, 6))
        force = np.where(rng.random(6) < 0.4, rng.uniform(0, 80, 6), 0.0)
        gap = rng.uniform(-0.002, 0.05, 6)
        shift = rng.uniform(-0.01, 0.01, 6)
        landing_update(cfg, body_cfg, state, plan_row, q, force, gap, shift, p)
        land.update(stance, cycle, forward_kinematics(q, params)[:, 2], force, gap, shift)
        for name in LANDING_STATE:
            np.testing.assert_allclose(
                state[layout.BODY_STATE.slice(name)], getattr(land, name), atol=1e-12, err_msg=name
            )
        ref = np.zeros((6, layout.REF_SIZE))
        landing_row(cfg, body_cfg, state, plan_row, shift, ref)
        plain = np.zeros((6, layout.REF_SIZE))
        body_row(cfg, body_cfg, plan_row, shift, plain)  # the same row but z, its IK, the loads
        for col in (layout.R_POS, layout.R_POS + 1, layout.R_PHASE, layout.R_CYCLE, layout.R_SHIFT):
            np.testing.assert_array_equal(ref[:, col], plain[:, col])
        z, _, _ = land.z_rows(
            stance,
            cycle,
            hips[:, 2] - plan_row[:, layout.PL_POS + 2],
            -plan_row[:, layout.PL_VEL + 2],
            -plan_row[:, layout.PL_ACC + 2],
        )
        np.testing.assert_allclose(ref[:, layout.R_POS + 2], z + shift, atol=1e-12)
        np.testing.assert_allclose(
            ref[:, layout.R_LOAD], land.loads(stance, plan_row[:, layout.PL_LOAD]), atol=1e-9
        )


def _walk(backend: str, seconds: float, **kwargs):
    env = gym.make(
        "Hexapod-v1", landing="sensed", backend=backend, walk_time=seconds, **kwargs
    ).unwrapped
    env.reset(seed=20000)
    action = np.zeros(env.action_space.shape)
    refs, obs = [], []
    for _ in range(round((seconds + env.walk.stand_time) / env.dt)):
        o, _, terminated, truncated, info = env.step(action)
        refs.append(env.last_step_ticks()["reference"])
        obs.append(o)
        if terminated or truncated:
            break
    return env, np.concatenate(refs), np.array(obs), info


def test_the_python_backend_walks_the_sensed_landing_as_the_compiled_loop():
    _, ref_n, obs_n, _ = _walk("numba", 1.5, forward_speed=0.2)
    _, ref_p, obs_p, _ = _walk("python", 1.5, forward_speed=0.2)
    np.testing.assert_allclose(ref_p, ref_n, atol=1e-7)
    np.testing.assert_allclose(obs_p, obs_n, atol=1e-4)


def _step_walk(landing: str):
    env = gym.make(
        "Hexapod-v1",
        landing=landing,
        variant="paper",
        terrain="step",
        step_height=0.05,
        walk_time=8.0,
    ).unwrapped
    env.reset(seed=20000)
    action = np.zeros(env.action_space.shape)
    tilt = 0.0
    while True:
        _, _, terminated, truncated, info = env.step(action)
        tilt = max(tilt, info["tilt"])
        if terminated or truncated:
            return env, info, tilt


def test_the_front_feet_find_the_top_of_a_step():
    """A 5 cm step ahead, 8 s of walking: the front feet stand on it, the middle and rear ones
    before it. With the sensed landing the front legs hold about 5 cm shorter than the others
    and the body stays level; landing on the plan's flat ground tilts it more."""
    env, info, tilt = _step_walk("sensed")
    assert not info["fell"]
    row = env.sim.table[env.sim.tick - 1]
    legs_z = env.sim._body_state[layout.BODY_STATE.slice("ground")] + row[:, layout.R_SHIFT]
    difference = legs_z[:2].mean() - legs_z[2:].mean()
    assert -0.06 < difference < -0.035, legs_z
    assert tilt < 1.0
    _, plan_info, plan_tilt = _step_walk("plan")
    assert not plan_info["fell"]
    assert plan_tilt > 2.0 * tilt


def test_landing_defaults_to_the_sensors_on_every_terrain_but_flat_ground():
    assert gym.make("Hexapod-v1").unwrapped.landing == "plan"
    for terrain in ("rough", "step", "slope", "stairs", "mixed"):
        assert gym.make("Hexapod-v1", terrain=terrain).unwrapped.landing == "sensed"
    assert gym.make("Hexapod-v0", terrain="stairs").unwrapped.landing == "plan"
    assert gym.make("Hexapod-v1", terrain="stairs", landing="plan").unwrapped.landing == "plan"
    with pytest.raises(ValueError, match="landing"):
        gym.make("Hexapod-v1", landing="guess")


def _climbed(landing: str) -> float:
    """Metres of stairs (5 cm steps) the paper variant's torso has climbed after 20 s."""
    env = gym.make("Hexapod-v1", variant="paper", terrain="stairs", landing=landing).unwrapped
    env.reset(seed=20000)
    action = np.zeros(env.action_space.shape)
    while True:
        _, _, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            break
    assert not info["fell"]
    x, y = info["body_position"][:2]
    return float(terrain_height(env.model, np.array([x]), np.array([y]))[0])


def test_the_sensed_landing_climbs_stairs_the_plans_flat_ground_stalls_at():
    assert _climbed("sensed") >= 0.1  # two steps
    assert _climbed("plan") < 0.05  # not past the first riser
