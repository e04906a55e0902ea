"""Contact quality (hexapod_env.eval.contact_metrics) on hand-built feet: one that never lands, one
that bounces a known number of times, one that slides a known distance, one that lands cleanly."""

from __future__ import annotations

import numpy as np
import pytest

from hexapod_env.eval.contact_metrics import CONTACT_METRICS, contact_metrics, gait_contact_metrics
from hexapod_env.reference import Phase

DT = 0.001


def _run(swing: int = 200, support: int = 300, cycles: int = 2):
    """Planned phases: ``cycles`` x (swing, support); no contact, foot still."""
    phase = np.concatenate([[Phase.SWING] * swing + [Phase.SUPPORT] * support] * cycles)
    n = len(phase)
    return phase, np.zeros(n), np.zeros((n, 2))


def _land(force, phase, load=100.0, delay=10, peak=None):
    """Contact with ``load`` N through each support stretch from ``delay`` ticks in; a
    ``peak`` N for the first 5 ticks of each landing."""
    support = np.flatnonzero(phase == Phase.SUPPORT)
    starts = support[np.r_[True, np.diff(support) > 1]]
    ends = support[np.r_[np.diff(support) > 1, True]] + 1
    for a, b in zip(starts, ends, strict=True):
        force[a + delay : b] = load
        if peak is not None:
            force[a + delay : a + delay + 5] = peak
    return force


def test_a_clean_landing_carries_its_load_steadily():
    phase, force, xy = _run()
    _land(force, phase, load=100.0, delay=10, peak=250.0)
    m = contact_metrics(phase, force, xy, DT, intended_load=100.0)
    assert set(m) == set(CONTACT_METRICS)
    assert m["touchdowns"] == 2 and m["contact_breaks"] == 0
    assert m["touchdown_peak_N"] == 250.0
    # 5 ticks at 250 N and 45 at 100 N in the 50 ms window
    assert m["touchdown_impulse_Ns"] == pytest.approx((5 * 250 + 45 * 100) * DT)
    assert m["support_force_max_N"] == 250.0
    assert m["airborne_fraction"] == pytest.approx(10 / 300)
    assert m["swing_contact_fraction"] == 0.0 and m["slip_mm"] == 0.0
    # the peak's 5 of 290 landed ticks are 150 N off the load
    assert m["support_load_error_N"] == pytest.approx(5 * 150 / 290)


def test_a_foot_that_never_lands():
    phase, force, xy = _run()
    m = contact_metrics(phase, force, xy, DT, intended_load=100.0)
    assert m["touchdowns"] == 0 and m["contact_breaks"] == 0
    assert m["airborne_fraction"] == 1.0
    for key in ("touchdown_peak_N", "support_force_std_N", "support_load_error_N"):
        assert np.isnan(m[key]), key


@pytest.mark.parametrize("bounces", [1, 4, 9])
def test_a_foot_that_bounces_n_times(bounces):
    phase, force, xy = _run(cycles=1)
    _land(force, phase, load=80.0, delay=0)
    support = np.flatnonzero(phase == Phase.SUPPORT)
    for b in range(bounces):  # 3 airborne ticks every 25 ticks of support
        k = support[20 + 25 * b]
        force[k : k + 3] = 0.0
    m = contact_metrics(phase, force, xy, DT, intended_load=80.0)
    assert m["contact_breaks"] == bounces
    assert m["touchdowns"] == bounces + 1  # the landing and each return to the ground
    assert m["airborne_fraction"] == pytest.approx(3 * bounces / 300)
    assert m["support_force_std_N"] > 0


def test_a_foot_that_slides_a_known_distance():
    phase, force, xy = _run(cycles=1)
    _land(force, phase, delay=0)
    support = np.flatnonzero(phase == Phase.SUPPORT)
    # slides 12 mm along a 3-4-5 diagonal during support, and moves freely in swing
    xy[support] = np.outer(np.linspace(0, 0.012, len(support)), [0.6, 0.8])
    xy[: support[0]] = np.outer(np.linspace(-0.3, 0.0, support[0]), [1.0, 0.0])
    m = contact_metrics(phase, force, xy, DT)
    assert m["slip_mm"] == pytest.approx(12.0)


def test_scuffing_in_swing_and_bad_shapes():
    phase, force, xy = _run(cycles=1)
    force[:50] = 5.0  # the first 50 of 200 swing ticks drag on the ground
    m = contact_metrics(phase, force, xy, DT)
    assert m["swing_contact_fraction"] == pytest.approx(0.25)
    assert m["touchdowns"] == 0  # contact from the first tick is no touchdown
    with pytest.raises(ValueError, match="must be"):
        contact_metrics(phase, force, xy[:, :1], DT)


def test_a_walking_legs_touchdowns_per_cycle_and_duty_factor():
    period, dt = 1.0, DT
    ticks = np.arange(5000)
    walking = ticks >= 1000  # 1 s of standing, then 4 gait cycles
    force = np.where((ticks % 1000) < 600, 50.0, 0.0)  # planned duty 0.6, one landing a cycle
    m = gait_contact_metrics(force, walking, dt, period)
    assert m["duty_factor"] == pytest.approx(0.6)
    assert m["touchdowns_per_cycle"] == pytest.approx(3 / 4)  # the first walk tick is in contact
    assert m["landings_per_cycle"] == pytest.approx(3 / 4)
    force[walking & ((ticks % 1000) == 300)] = 0.0  # a bounce in the middle of every stance
    m = gait_contact_metrics(force, walking, dt, period)
    assert m["touchdowns_per_cycle"] == 7 / 4
    assert m["landings_per_cycle"] == 3 / 4  # 1 ms off the ground is no new landing
    # a foot that leaves the ground for 30 ms in mid-stance lands twice a cycle
    force[walking & ((ticks % 1000) >= 300) & ((ticks % 1000) < 330)] = 0.0
    assert gait_contact_metrics(force, walking, dt, period)["landings_per_cycle"] == 7 / 4
    assert np.isnan(gait_contact_metrics(force, ticks < 0, dt, period)["duty_factor"])
    # lands once and never lifts: one landing over the walk
    once = np.where(ticks >= 1500, 50.0, 0.0)
    assert gait_contact_metrics(once, walking, dt, period)["landings_per_cycle"] == 1 / 4


def test_a_foot_that_carries_almost_nothing_does_not_bounce():
    """A force hovering about the 1 N landing threshold (the fixed mount's support) is one
    landing and no break; only a force that is gone lifts the foot."""
    phase, force, xy = _run(cycles=1)
    support = np.flatnonzero(phase == Phase.SUPPORT)
    force[support] = 1.0 + 0.5 * np.sin(np.arange(len(support)))  # 0.5 ... 1.5 N
    m = contact_metrics(phase, force, xy, DT)
    assert m["touchdowns"] == 1 and m["contact_breaks"] == 0
    force[support[150]] = 0.0  # gone for one tick: a break
    assert contact_metrics(phase, force, xy, DT)["contact_breaks"] == 1
