"""The foot reference: timeline and phases of the paper's experiment, continuity, derivatives."""

from __future__ import annotations

import numpy as np
import pytest

from hexapod_env.reference import FootReference, GaitParams, Phase, tripod_phase_offsets
from hexapod_env.robot import GROUND_Z

DT = 1e-3


def _corners(gait: GaitParams) -> np.ndarray:
    """Times at which the paper-shaped reference changes direction."""
    starts = gait.homing_time + gait.period * np.arange(gait.n_steps + 1)
    return np.concatenate(
        [
            [0.0, gait.homing_time / 2],
            starts,
            starts + gait.swing_time,
            starts + gait.swing_time + gait.touchdown_dwell,
        ]
    )


@pytest.mark.parametrize("shape", ["paper", "smooth"])
def test_paper_timeline_and_phases(shape):
    ref = FootReference(GaitParams(shape=shape))
    assert ref.duration == pytest.approx(23.0)
    expected = {
        0.5: Phase.HOMING,
        1.9: Phase.HOMING,
        2.0: Phase.SWING,
        4.9: Phase.SWING,
        5.0: Phase.SUPPORT,
        8.9: Phase.SUPPORT,
        9.0: Phase.SWING,
        16.5: Phase.SWING,
        22.9: Phase.SUPPORT,
        23.0: Phase.SUPPORT,
    }
    for t, phase in expected.items():
        assert ref.sample(t).phase == phase, t
    table = ref.table(DT)
    # 3 steps: exactly three lift-offs and three touchdowns
    changes = np.diff(table.phase.astype(int))
    assert np.sum((changes != 0) & (table.phase[1:] == Phase.SWING)) == 3
    assert np.sum(table.phase[1:][changes != 0] == Phase.SUPPORT) == 3


@pytest.mark.parametrize("shape", ["paper", "smooth"])
def test_geometry_of_swing_and_support(shape):
    gait = GaitParams(shape=shape)
    table = FootReference(gait).table(DT)
    p = table.position
    stepping = table.phase != Phase.HOMING
    np.testing.assert_array_equal(p[:, 1], 0.0)  # OY is zero
    support = table.phase == Phase.SUPPORT
    np.testing.assert_allclose(p[support, 2], GROUND_Z)  # on the ground
    swing = table.phase == Phase.SWING
    assert np.all(p[swing, 2] <= GROUND_Z + 1e-12)  # above the ground (z down)
    assert p[swing, 2].min() == pytest.approx(GROUND_Z - gait.lift_height, abs=1e-6)
    assert p[stepping, 0].min() == pytest.approx(-gait.step_length / 2)
    assert p[stepping, 0].max() == pytest.approx(gait.step_length / 2)
    # swing moves forward, the stroke backward
    assert np.all(table.velocity[swing, 0] >= 0)
    assert np.all(table.velocity[support, 0] <= 0)


@pytest.mark.parametrize("shape", ["paper", "smooth"])
def test_position_is_continuous(shape):
    gait = GaitParams(shape=shape)
    table = FootReference(gait).table(DT)
    v_max = np.abs(table.velocity).max()
    assert np.abs(np.diff(table.position, axis=0)).max() <= 1.01 * v_max * DT


@pytest.mark.parametrize("shape", ["paper", "smooth"])
def test_velocity_and_acceleration_are_the_derivatives(shape):
    gait = GaitParams(shape=shape)
    ref = FootReference(gait)
    t = np.linspace(0.0, 23.0, 5001)
    t = t[np.min(np.abs(t[:, None] - _corners(gait)[None, :]), axis=1) > 1e-3]
    h = 1e-5
    s, s_m, s_p = ref.sample(t), ref.sample(t - h), ref.sample(t + h)
    np.testing.assert_allclose(s.velocity, (s_p.position - s_m.position) / (2 * h), atol=1e-7)
    np.testing.assert_allclose(s.acceleration, (s_p.velocity - s_m.velocity) / (2 * h), atol=1e-5)


def test_paper_shape_has_velocity_corners_and_smooth_shape_has_none():
    jumps = {}
    for shape in ("paper", "smooth"):
        table = FootReference(GaitParams(shape=shape)).table(DT)
        jumps[shape] = (
            np.abs(np.diff(table.velocity, axis=0)).max(),
            np.abs(np.diff(table.acceleration, axis=0)).max(),
        )
    assert jumps["paper"][0] > 0.09  # the 0.1 m/s ramps start and stop abruptly
    # C1 and C2: per 1 ms, velocity and acceleration change by at most (max |a|, max |jerk|) dt
    assert jumps["smooth"][0] < 2e-3
    assert jumps["smooth"][1] < 2e-2


def test_homing_starts_at_the_given_start_and_ends_at_the_first_lift_off():
    start = np.array([0.05, 0.02, 0.95])
    for shape in ("paper", "smooth"):
        gait = GaitParams(shape=shape)
        ref = FootReference(gait, start=start)
        np.testing.assert_allclose(ref.sample(0.0).position, start)
        np.testing.assert_allclose(ref.sample(gait.homing_time - 1e-9).position, gait.rear_point)
        assert ref.sample(0.0).phase == Phase.HOMING


def test_tripod_offsets_keep_three_feet_down():
    gait = GaitParams(shape="smooth", n_steps=4)
    refs = [FootReference(gait, phase_offset=o) for o in tripod_phase_offsets()]
    t = np.arange(gait.homing_time, gait.duration, 0.01)
    down = np.sum([r.sample(t).phase == Phase.SUPPORT for r in refs], axis=0)
    assert down.min() >= 3
    # tripods alternate: both groups swing at some point, never together
    swing_a = refs[0].sample(t).phase == Phase.SWING
    swing_b = refs[1].sample(t).phase == Phase.SWING
    assert swing_a.any() and swing_b.any() and not np.any(swing_a & swing_b)


def test_offset_leg_homes_onto_its_cycle_without_a_jump():
    gait = GaitParams(shape="smooth")
    ref = FootReference(gait, phase_offset=0.5)
    table = ref.table(DT)
    assert np.abs(np.diff(table.position, axis=0)).max() < 1e-3
    assert np.abs(np.diff(table.velocity, axis=0)).max() < 1e-3


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"period": 0.0}, "period"),
        ({"duty_factor": 1.2}, "duty_factor"),
        ({"touchdown_dwell": 5.0}, "touchdown_dwell"),
        ({"shape": "zigzag"}, "shape"),
        ({"n_steps": -1}, "n_steps"),
        ({"lift_height": 2.0}, "lift_height"),
    ],
)
def test_bad_gait_parameters_are_rejected(kwargs, match):
    with pytest.raises(ValueError, match=match):
        GaitParams(**kwargs)


def test_vectorised_sample_equals_scalar_samples():
    ref = FootReference(GaitParams())
    t = np.array([0.3, 2.5, 5.5, 7.0, 20.0])
    batch = ref.sample(t)
    for i, ti in enumerate(t):
        one = ref.sample(ti)
        np.testing.assert_array_equal(batch.position[i], one.position)
        np.testing.assert_array_equal(batch.velocity[i], one.velocity)
        assert batch.phase[i] == one.phase
