"""Touchdown timing: the swing feet land once per cycle, on time.

Without the reference's joint speed fed forward, the kinematic law's position PI has to build
up the speed of a moving reference itself, and the ``paper`` legs' feet trail their swing:
on Hexapod-v1 they landed 60-150 ms late (measured duty 0.49-0.52 against the planned 0.6)
and bounced after the late, fast landing. ``kinematic_feed_forward`` (the controller's
``speed_feed_forward``) gives both variants the feed-forward. A smooth swing's symmetric lift
skims the ground over its last 30 ms, so a foot that tracks it grazes the ground, leaves it and
touches again; ``lift_profile="steep_landing"`` comes down steeper. The ``paper`` swing's
constant speed jumps from and onto the ground's velocity at lift-off and touchdown;
``swing_blend`` takes the jumps out with constant accelerations at both ends.
"""

from __future__ import annotations

import numpy as np
import pytest

from hexapod_env.body_plan import plan_walk, stroke_paths
from hexapod_env.compiled.controller_tick import make_config
from hexapod_env.controllers import HybridController, JointReference
from hexapod_env.eval.protocol import TEST_SEED
from hexapod_env.eval.studies.walk_matrix import GROUPS, episode_metrics, run_episode
from hexapod_env.gait import LIFT_PROFILES, WalkParams, lift_bump
from hexapod_env.gait_generator import GaitGenerator
from hexapod_env.layout import C_IMPROVED, C_SPEED_FEED_FORWARD
from hexapod_env.reference import Phase

HOME = np.array([0.0, -0.7074832118, 1.1902491351])
BACKWARD = (-0.15, 0.0, 0.0)  # the walk matrix's backward cell: the paper legs' worst landings


def _metrics(**env_kwargs) -> dict:
    ep = run_episode("paper", BACKWARD, TEST_SEED, 8.0, {"touchdown_lead": 0.0, **env_kwargs})
    assert not ep["fell"] and not ep["terminated"]
    return episode_metrics(ep, BACKWARD)


def test_paper_feet_land_once_per_cycle_and_on_time_with_the_speed_feed_forward():
    fed = _metrics(kinematic_feed_forward=True)
    for group in GROUPS:
        assert fed[f"landings_per_cycle_{group}"] <= 1.2, (group, fed)
        assert abs(fed[f"duty_{group}"] - fed["planned_duty"]) <= 0.05, (group, fed)
        assert fed[f"load_error_{group}"] <= 0.15, (group, fed)
    assert fed["linear_error"] <= 0.10
    # the paper's law alone (the variant's own setting): the feet land late
    alone = _metrics(kinematic_feed_forward=None)
    assert min(alone[f"duty_{g}"] for g in GROUPS) < fed["planned_duty"] - 0.05, alone


def _inputs(rng, n):
    q = HOME + rng.normal(scale=0.2, size=(n, 3))
    qd = rng.normal(size=(n, 3))
    force = rng.choice([0.0, 30.0], size=n)
    gap = rng.choice([0.0, 0.05], size=n)
    ref = JointReference(
        position=np.array([0.0, 0.0, 1.1]) + rng.normal(scale=0.01, size=(n, 3)),
        q=q + rng.normal(scale=0.02, size=(n, 3)),
        qd=rng.normal(size=(n, 3)),
        qdd=rng.normal(size=(n, 3)),
        phase=np.full(n, float(Phase.SWING)),
    )
    return q, qd, force, gap, ref


@pytest.mark.parametrize("variant", ["paper", "improved"])
@pytest.mark.parametrize("speed_ff", [True, False])
def test_speed_feed_forward_compiled_equals_the_reference(variant, speed_ff):
    rng = np.random.default_rng(7)
    n = 3
    kwargs = {"variant": variant, "n_legs": n, "speed_feed_forward": speed_ff}
    fast = HybridController(backend="numba", **kwargs)
    slow = HybridController(backend="numpy", **kwargs)
    for _ in range(200):
        q, qd, force, gap, ref = _inputs(rng, n)
        a = fast.tick(q, qd, force, gap, ref)
        b = slow.tick(q, qd, force, gap, ref)
        np.testing.assert_allclose(a, b, atol=1e-10)
        np.testing.assert_allclose(fast.state, slow.state, atol=1e-9, equal_nan=True)


def test_speed_feed_forward_changes_the_kinematic_torque_only_where_asked():
    rng = np.random.default_rng(3)
    q, qd, _, _, ref = _inputs(rng, 1)
    air = (np.zeros(1), np.full(1, 0.08))  # the kinematic law runs
    torques = {}
    for ff in (None, True, False):
        ctrl = HybridController(variant="paper", speed_feed_forward=ff)
        torques[ff] = ctrl.tick(q, qd, *air, ref)
    np.testing.assert_array_equal(torques[None], torques[False])  # the paper's own: off
    assert np.abs(torques[True] - torques[False]).max() > 1e-3


def test_the_speed_feed_forward_has_its_own_config_column():
    ctrl = {v: HybridController(variant=v) for v in ("paper", "improved")}
    assert ctrl["paper"].config[C_SPEED_FEED_FORWARD] == 0.0
    assert ctrl["improved"].config[C_SPEED_FEED_FORWARD] == 1.0
    forced = HybridController(variant="paper", speed_feed_forward=True).config
    assert forced[C_SPEED_FEED_FORWARD] == 1.0 and forced[C_IMPROVED] == 0.0
    kwargs = ctrl["paper"]._config_kwargs | {"improved": True, "speed_feed_forward": False}
    taken = make_config(params=ctrl["paper"].params, **kwargs)
    assert taken[C_SPEED_FEED_FORWARD] == 0.0 and taken[C_IMPROVED] == 1.0
    with pytest.raises(ValueError, match="speed_feed_forward"):
        HybridController(speed_feed_forward="yes")


# --- the smooth swing's lift -------------------------------------------------------------------
@pytest.mark.parametrize("profile", LIFT_PROFILES)
def test_lift_bump_is_a_unit_bump_with_its_derivatives(profile):
    s = np.linspace(0.0, 1.0, 20001)
    bump, dbump, ddbump = lift_bump(s, "smooth", profile)
    assert bump[0] == bump[-1] == 0.0 and bump.max() == pytest.approx(1.0, abs=1e-8)
    assert dbump[0] == dbump[-1] == 0.0  # no vertical speed at lift-off and touchdown
    h = s[1] - s[0]
    np.testing.assert_allclose(np.gradient(bump, h)[1:-1], dbump[1:-1], atol=1e-6)
    np.testing.assert_allclose(np.gradient(dbump, h)[1:-1], ddbump[1:-1], atol=1e-5)
    late = bump[s >= 1.0 - 0.03 / 0.8]  # the last 30 ms of a 0.8 s swing
    if profile == "steep_landing":
        assert bump[s >= 0.6].argmax() == 0  # the top at 60 %
        assert late[0] > 0.03  # 2.9 mm of an 8 cm lift: the foot still comes down
    else:
        assert late[0] < 0.004  # within 0.3 mm of the ground


def test_steep_landing_plan_is_the_generators_and_its_strokes():
    walk = WalkParams(
        foothold_offset=0.25, ramp="line", stand_time=0.2, lift_profile="steep_landing"
    )
    n = 2600
    plan = plan_walk(walk, n, 0.001)
    gen = GaitGenerator(walk)
    for k in range(n):
        if k:
            gen.step(0.001)
        np.testing.assert_allclose(plan.position[k], gen.foot, rtol=0, atol=1e-12)
        np.testing.assert_allclose(plan.velocity[k], gen.foot_vel, rtol=0, atol=1e-12)
        np.testing.assert_allclose(plan.acceleration[k], gen.foot_acc, rtol=0, atol=1e-10)
    symmetric = plan_walk(WalkParams(foothold_offset=0.25, ramp="line", stand_time=0.2), n, 0.001)
    assert np.abs(plan.position[:, :, 2] - symmetric.position[:, :, 2]).max() > 0.01
    np.testing.assert_array_equal(plan.position[:, :, :2], symmetric.position[:, :, :2])
    _, swing = stroke_paths(walk, (0.1, 0.0, 0.0))
    top = swing[:, 0, 2].argmax() / (len(swing) - 1)
    assert top == pytest.approx(0.6, abs=0.03)


def test_improved_feet_land_once_per_cycle_with_the_steep_landing():
    cell = (0.0, 0.0, -0.2)  # yaw in place: the middle feet grazed the symmetric lift's end
    kwargs = {"touchdown_lead": 0.0, "gain_scale": 2.0, "kinematic_feed_forward": True}

    def landings(profile):
        ep = run_episode("improved", cell, TEST_SEED, 8.0, {**kwargs, "lift_profile": profile})
        assert not ep["fell"] and not ep["terminated"]
        m = episode_metrics(ep, cell)
        return [m[f"landings_per_cycle_{g}"] for g in GROUPS], m

    steep, m = landings("steep_landing")
    assert max(steep) <= 1.2, steep
    assert all(abs(m[f"duty_{g}"] - m["planned_duty"]) <= 0.05 for g in GROUPS), m
    assert max(landings("symmetric")[0]) > 1.2


# --- the paper swing's blends ---------------------------------------------------------------
def _blend_walk(blend: float) -> WalkParams:
    return WalkParams(
        shape="paper", swing_blend=blend, forward_speed=0.2, stand_time=0.2, ramp="line"
    )


def test_swing_blend_plan_is_the_generators_through_a_command_change():
    walk = _blend_walk(0.25)
    n = 5200
    commands = np.tile([0.2, 0.0, 0.0], (n, 1))
    commands[3150:] = (-0.1, 0.05, 0.1)  # in mid-swing of a tripod (the receding replan)
    plan = plan_walk(walk, n, 0.001, commands=commands)
    gen = GaitGenerator(walk)
    for k in range(n):
        if k:
            gen.set_command(commands[k, 0], commands[k, 2], commands[k, 1])
            gen.step(0.001)
        np.testing.assert_allclose(plan.position[k], gen.foot, rtol=0, atol=1e-12)
        np.testing.assert_allclose(plan.velocity[k], gen.foot_vel, rtol=0, atol=1e-11)
        np.testing.assert_allclose(plan.acceleration[k], gen.foot_acc, rtol=0, atol=1e-8)
    # the same strokes as stroke_paths draws them, for the steady command
    _, swing = stroke_paths(walk, (0.2, 0.0, 0.0))
    assert swing[:, 1, 0].max() > swing[-1, 1, 0] + 0.005  # past the touchdown point and back


@pytest.mark.parametrize("blend", [0.0, 0.25])
def test_swing_blend_takes_the_velocity_jumps_out_of_the_paper_swing(blend):
    plan = plan_walk(_blend_walk(blend), 6000, 0.001)
    stance = plan.stance
    for ends in (~stance[:-1] & stance[1:], stance[:-1] & ~stance[1:]):  # touchdown, lift-off
        at = np.argwhere(ends)  # (tick before it, leg)
        at = at[at[:, 0] > 2400]  # at the commanded speed (0.2 m/s after 2.2 s)
        assert len(at) >= 6
        vel = plan.velocity[:, :, :2]
        jump = [np.abs(vel[k + 1, leg] - vel[k, leg]).max() for k, leg in at]
        if blend == 0.0:  # the ground's velocity backward, the swing's constant speed forward
            assert min(jump) > 0.4, jump
        else:  # a tick's worth of the blend's acceleration
            assert max(jump) < 0.02, jump
    # the lift is the paper's half sine either way, the support the same
    base = plan_walk(_blend_walk(0.0), 6000, 0.001)
    np.testing.assert_array_equal(plan.position[:, :, 2], base.position[:, :, 2])
    np.testing.assert_allclose(plan.position[stance], base.position[stance], atol=1e-12)


@pytest.mark.parametrize(
    ("cell", "group"),
    [
        ((0.2, 0.0, 0.0), "middle"),  # the speed reversed by 0.75 m/s at touchdown: a bounce
        ((-0.2, -0.1, -0.2), "rear"),  # the leaving tripod's jump slid this rear foot
    ],
)
def test_paper_feet_land_once_per_cycle_with_the_swing_blend(cell, group):
    def metrics(blend):
        ep = run_episode("paper", cell, TEST_SEED, 8.0, {"swing_blend": blend})
        assert not ep["fell"] and not ep["terminated"]
        return episode_metrics(ep, cell)

    blended = metrics(0.25)
    for g in GROUPS:
        assert blended[f"landings_per_cycle_{g}"] <= 1.2, (g, blended)
        assert abs(blended[f"duty_{g}"] - blended["planned_duty"]) <= 0.05, blended
        assert blended[f"load_error_{g}"] <= 0.15, (g, blended)
    assert metrics(0.0)[f"landings_per_cycle_{group}"] > 1.2
