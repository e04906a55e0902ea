"""The stance force loop (hexapod_env.stance_force): the numpy oracle against the compiled
twin, hand-built cases, and the loads of the walking env with it."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import hexapod_env  # noqa: F401  (registers the envs)
from hexapod_env import layout
from hexapod_env.compiled.body_layer import stance_force_tick
from hexapod_env.controllers.hybrid import HybridController
from hexapod_env.stance_force import StanceForceLoop, StanceForceParams

DT = 1e-3


def test_params_are_checked():
    with pytest.raises(ValueError, match="gain"):
        StanceForceParams(gain=-1.0)
    with pytest.raises(ValueError, match="decay_time"):
        StanceForceParams(decay_time=0.0)


def test_a_foot_carrying_too_much_is_drawn_up_and_the_offsets_only_redistribute():
    loop = StanceForceLoop(StanceForceParams(gain=1e-3, limit=0.05), DT)
    carrying = np.array([True, True, True, False, False, False])
    load = np.array([100.0, 100.0, 100.0, 0.0, 0.0, 0.0])
    force = np.array([160.0, 70.0, 70.0, 0.0, 0.0, 0.0])
    for _ in range(10):
        dz = loop.update(carrying, force, load)
    assert dz[0] < 0.0 < dz[1] and dz[1] == pytest.approx(dz[2])  # paper z is down
    assert dz[carrying].sum() == pytest.approx(0.0, abs=1e-15)
    assert dz[0] == pytest.approx(-10 * 1e-3 * 60.0 * DT, rel=1e-9)  # 60 N over; errors sum to 0
    # a foot that stops carrying lets its offset decay
    before = dz.copy()
    carrying[0] = False
    dz = loop.update(carrying, force, load)
    assert dz[0] == pytest.approx(before[0] * math.exp(-DT / loop.params.decay_time))


def test_offsets_are_clipped_to_the_limit():
    loop = StanceForceLoop(StanceForceParams(gain=0.1, limit=0.004), DT)
    carrying = np.ones(6, bool)
    force = np.array([500.0, 0, 0, 0, 0, 0])
    for _ in range(200):
        dz = loop.update(carrying, force, np.full(6, 50.0))
    assert np.all(np.abs(dz) <= 0.004) and dz[0] == -0.004


@pytest.mark.parametrize("landing", [False, True])
def test_the_compiled_loop_equals_the_numpy_one(landing):
    rng = np.random.default_rng(3)
    params = StanceForceParams()
    cfg = HybridController(n_legs=6).config
    body_cfg = np.zeros(layout.BODY_CONFIG_SIZE)
    body_cfg[layout.BC_FORCE_LOOP] = 1.0
    body_cfg[layout.BC_FORCE_GAIN] = params.gain
    body_cfg[layout.BC_FORCE_LIMIT] = params.limit
    body_cfg[layout.BC_FORCE_DECAY] = math.exp(-DT / params.decay_time)
    body_cfg[layout.BC_LANDING] = float(landing)
    body_cfg[layout.BC_LOAD_RAMP] = 0.05
    state = np.zeros(layout.BODY_STATE_SIZE)
    loop = StanceForceLoop(params, DT)
    for _ in range(500):
        plan_row = np.zeros((6, layout.PLAN_SIZE))
        plan_row[:, layout.PL_STANCE] = rng.random(6) < 0.7
        plan_row[:, layout.PL_LOAD] = np.where(plan_row[:, layout.PL_STANCE], 60.0, 0.0)
        state[layout.BODY_STATE.slice("landed")] = rng.random(6) < 0.8
        state[layout.BODY_STATE.slice("since")] = rng.uniform(0.0, 0.1, 6)
        force = rng.uniform(0.0, 150.0, 6)
        base = rng.normal(0.0, 0.01, 6)
        shift = base.copy()
        stance_force_tick(cfg, body_cfg, state, plan_row, force, shift)
        load = plan_row[:, layout.PL_LOAD].copy()
        carrying = (plan_row[:, layout.PL_STANCE] > 0.5) & (load > 0.0)
        if landing:
            carrying &= state[layout.BODY_STATE.slice("landed")] > 0.5
            load *= np.minimum(state[layout.BODY_STATE.slice("since")] / 0.05, 1.0)
        expected = loop.update(carrying, force, load)
        np.testing.assert_allclose(
            state[layout.BODY_STATE.slice("force_offset")], expected, atol=1e-15
        )
        np.testing.assert_allclose(shift, base + expected, atol=1e-15)


def _loads(loop: bool, seed: int = 20001):
    env = gym.make(
        "Hexapod-v1", variant="improved", forward_speed=0.0, stance_force_loop=loop
    ).unwrapped
    env.reset(seed=seed)
    action = np.zeros(env.action_space.shape)
    force, load = [], []
    for _ in range(round(9.0 / env.dt)):
        env.step(action)
        t = env.last_step_ticks()
        force.append(t["contact_force"])
        load.append(t["intended_load"])
    force, load = np.concatenate(force)[-3000:], np.concatenate(load)[-3000:]
    return np.abs(force.mean(axis=0) - load.mean(axis=0)) / load.mean(axis=0)


def test_standing_on_six_feet_the_loop_shares_the_weight_as_planned():
    """Seed 20002, `improved`, standing on six feet (the zero command), the last 3 s: without
    the loop a foot is 26 % off its planned share; with it every foot is within 5 %."""
    assert np.max(_loads(False, 20002)) > 0.2
    assert np.max(_loads(True, 20002)) < 0.05


def test_the_loop_is_on_on_flat_ground_only_by_default():
    assert gym.make("Hexapod-v1").unwrapped.stance_force_loop is True
    assert gym.make("Hexapod-v1", terrain="rough").unwrapped.stance_force_loop is False
    assert gym.make("Hexapod-v0").unwrapped.stance_force_loop is False
