"""Tests of the reading -> belief map and the switching decision of Table 4
(hexapod_env.decision.neutrosophic)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hexapod_env.decision.dsmt import RULES, FusedBelief, combine
from hexapod_env.decision.neutrosophic import (
    FIXED_MOUNT_FORCE_PROFILE,
    FORCE_PROFILE,
    PROXIMITY_PROFILE,
    Law,
    SensorBeliefProfile,
    SwitchingLogic,
    decide,
    sensor_belief,
)

TABLE_2_FORCE = (0.75, 0.2, 0.05)
TABLE_2_PROXIMITY = (0.65, 0.3, 0.05)

# Readings well outside the uncertain bands of the default profiles.
FORCE_CONTACT = 40.0  # N (band is 5 +- 3 N)
FORCE_FREE = 0.0  # N
GAP_CONTACT = 0.0  # m (band is 0.01 +- 0.006 m)
GAP_FREE = 0.05  # m
FORCE_AT_THRESHOLD = 5.0
GAP_AT_THRESHOLD = 0.01

DT = 0.001  # s
DELAY = 0.02  # s


def fused(force: float, gap: float, rule: str = "dsm_classic") -> FusedBelief:
    m1 = sensor_belief(force, FORCE_PROFILE)
    m2 = sensor_belief(gap, PROXIMITY_PROFILE)
    return combine(m1, m2, rule=rule)


def decide_once(belief: FusedBelief, current: Law, stable_state: bool = False) -> Law:
    law, _ = decide(belief, current, 0.0, DT, stable_state, DELAY)
    return law


# --- sensor_belief -------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("profile", "contact", "free", "table_2"),
    [
        (
            FORCE_PROFILE,
            [8.0 + 1e-9, 12.0, 40.0, 1e6, math.inf],
            [2.0 - 1e-9, 0.0, -3.0],
            TABLE_2_FORCE,
        ),
        (PROXIMITY_PROFILE, [0.0, 0.003, -0.01], [0.017, 0.05, 1.0, math.inf], TABLE_2_PROXIMITY),
    ],
)
def test_table_2_outside_band(profile, contact, free, table_2):
    p_d, p_c, p_u = table_2
    for reading in contact:
        assert sensor_belief(reading, profile) == (p_d, p_c, p_u)
    for reading in free:
        assert sensor_belief(reading, profile) == (p_c, p_d, p_u)


@pytest.mark.parametrize("profile", [FORCE_PROFILE, PROXIMITY_PROFILE])
def test_fully_uncertain_at_threshold(profile):
    m_d, m_c, m_u = sensor_belief(profile.threshold, profile)
    assert (m_d, m_c) == (0.0, 0.0)
    assert m_u == pytest.approx(1.0, abs=1e-15)


@pytest.mark.parametrize("profile", [FORCE_PROFILE, PROXIMITY_PROFILE])
def test_nan_reading_gives_no_evidence(profile):
    assert sensor_belief(math.nan, profile) == (0.0, 0.0, 1.0)
    masses = sensor_belief(np.array([math.nan, profile.threshold + 10 * profile.band]), profile)
    np.testing.assert_array_equal(masses[0], [0.0, 0.0, 1.0])
    assert not np.isnan(masses).any()


def _grid(profile: SensorBeliefProfile, points: int = 20001) -> np.ndarray:
    x, a = profile.threshold, profile.band
    return np.linspace(x - 2 * a, x + 2 * a, points)


@pytest.mark.parametrize("profile", [FORCE_PROFILE, PROXIMITY_PROFILE])
def test_masses_sum_to_one_and_are_non_negative(profile):
    masses = sensor_belief(_grid(profile), profile)
    assert masses.shape == (20001, 3)
    np.testing.assert_allclose(masses.sum(axis=-1), 1.0, rtol=0, atol=1e-15)
    assert (masses >= 0.0).all()


@pytest.mark.parametrize("profile", [FORCE_PROFILE, PROXIMITY_PROFILE])
def test_continuous_across_the_band(profile):
    # Slopes are at most ~2.1 per unit of u and u moves 1/(2 alpha) per unit of reading, so on
    # this grid (step alpha / 5000) no step may exceed ~2.1e-4; a jump at X or X +- alpha would.
    masses = sensor_belief(_grid(profile), profile)
    assert np.abs(np.diff(masses, axis=0)).max() < 5e-4


@pytest.mark.parametrize("profile", [FORCE_PROFILE, PROXIMITY_PROFILE])
def test_monotone_towards_contact(profile):
    grid = _grid(profile)
    # Order the grid from the no-contact side to the contact side.
    towards_contact = grid if profile.contact_above else grid[::-1]
    masses = sensor_belief(towards_contact, profile)
    m_d, m_c = masses[:, 0], masses[:, 1]
    # Net evidence for D never decreases when moving towards contact.
    assert (np.diff(m_d - m_c) >= -1e-15).all()
    # m_D itself never decreases on the contact side of the threshold, m_C never increases on
    # the no-contact side when moving towards contact (the band takes their mass into D u C).
    half = len(grid) // 2
    assert (np.diff(m_d[half:]) >= -1e-15).all()
    assert (np.diff(m_c[: half + 1]) <= 1e-15).all()
    # m_D as a whole is not monotone: reversed Table 2 gives p_C on the far side, 0 at X.
    assert m_d[0] == pytest.approx(profile.masses[1])
    assert m_d[half] == pytest.approx(0.0, abs=1e-12)
    assert m_d[-1] == pytest.approx(profile.masses[0])


@pytest.mark.parametrize("profile", [FORCE_PROFILE, PROXIMITY_PROFILE])
def test_vector_input_equals_scalar_calls(profile):
    grid = np.append(_grid(profile, 401), [math.nan, math.inf, -math.inf])
    vector = sensor_belief(grid, profile)
    scalars = np.array([sensor_belief(float(x), profile) for x in grid])
    np.testing.assert_array_equal(vector, scalars)
    batch = sensor_belief(grid[:400].reshape(20, 20), profile)
    assert batch.shape == (20, 20, 3)
    np.testing.assert_array_equal(batch.reshape(400, 3), vector[:400])


def test_scalar_input_returns_tuple_of_floats():
    for reading in (3.0, 3, np.float64(3.0), np.array(3.0)):
        masses = sensor_belief(reading, FORCE_PROFILE)
        assert isinstance(masses, tuple)
        assert all(type(m) is float for m in masses)


def test_proximity_orientation_small_gap_is_contact():
    near = sensor_belief(0.002, PROXIMITY_PROFILE)
    far = sensor_belief(0.03, PROXIMITY_PROFILE)
    assert near[0] > near[1]
    assert far[1] > far[0]
    # Inside the band, on the contact side: partially uncertain, leaning to D.
    inside = sensor_belief(0.007, PROXIMITY_PROFILE)
    assert 0.0 < inside[0] < 0.65
    assert inside[0] > inside[1]
    assert inside[2] > 0.05


def test_force_orientation_large_force_is_contact():
    inside = sensor_belief(6.5, FORCE_PROFILE)  # u = 0.75
    # b_D = .75*.75 + .25*.2 = .6125, b_C = .75*.2 + .25*.75 = .3375, i = .5
    assert inside == pytest.approx((0.30625, 0.16875, 0.05 + 0.5 * 0.95), abs=1e-12)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"band": 0.0}, r"band must be finite and > 0"),
        ({"band": -1.0}, r"band must be finite and > 0"),
        ({"band": math.inf}, r"band must be finite and > 0"),
        ({"threshold": math.nan}, r"threshold must be finite"),
        ({"masses": (0.2, 0.75, 0.05)}, r"p_D > p_C"),
        ({"masses": (0.5, 0.5, 0.0)}, r"p_D > p_C"),
        ({"masses": (0.75, 0.2, 0.1)}, r"must sum to 1"),
        ({"masses": (0.75, 0.25)}, r"exactly 3 masses"),
        ({"masses": (1.2, -0.2, 0.0)}, r"non-negative"),
        ({"contact_above": "yes"}, r"contact_above must be a bool"),
        ({"name": ""}, r"name must be a non-empty str"),
    ],
)
def test_profile_validation(kwargs, match):
    args = {
        "name": "force",
        "threshold": 5.0,
        "band": 3.0,
        "masses": (0.75, 0.2, 0.05),
        "contact_above": True,
    }
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        SensorBeliefProfile(**args)


def test_default_profiles():
    assert FORCE_PROFILE.masses == TABLE_2_FORCE
    assert FORCE_PROFILE.contact_above is True
    assert PROXIMITY_PROFILE.masses == TABLE_2_PROXIMITY
    assert PROXIMITY_PROFILE.contact_above is False
    with pytest.raises(AttributeError):
        FORCE_PROFILE.band = 1.0  # type: ignore[misc]


# --- decide: the cases of Table 4 -------------------------------------------------------------


@pytest.mark.parametrize("current", list(Law))
def test_both_in_contact_is_dynamic(current):
    belief = fused(FORCE_CONTACT, GAP_CONTACT)
    assert belief.as_tuple() == pytest.approx((0.5575, 0.085, 0.0025, 0.355), abs=1e-12)
    assert decide_once(belief, current) is Law.DYNAMIC


@pytest.mark.parametrize("current", list(Law))
def test_both_free_is_kinematic(current):
    belief = fused(FORCE_FREE, GAP_FREE)
    assert belief.as_tuple() == pytest.approx((0.085, 0.5575, 0.0025, 0.355), abs=1e-12)
    assert decide_once(belief, current) is Law.KINEMATIC


@pytest.mark.parametrize("current", list(Law))
def test_both_uncertain_keeps_current(current):
    belief = fused(FORCE_AT_THRESHOLD, GAP_AT_THRESHOLD)
    assert belief.as_tuple() == pytest.approx((0.0, 0.0, 1.0, 0.0), abs=1e-12)
    law, timer = decide(belief, current, 0.005, DT, False, DELAY)
    assert law is current
    assert timer == 0.0


@pytest.mark.parametrize("current", list(Law))
@pytest.mark.parametrize(
    ("force", "gap", "expected"),
    [
        # Table 4 rows with one sensor in D u C: the other sensor decides.
        (FORCE_CONTACT, GAP_AT_THRESHOLD, Law.DYNAMIC),
        (FORCE_AT_THRESHOLD, GAP_CONTACT, Law.DYNAMIC),
        (FORCE_FREE, GAP_AT_THRESHOLD, Law.KINEMATIC),
        (FORCE_AT_THRESHOLD, GAP_FREE, Law.KINEMATIC),
        (math.nan, GAP_CONTACT, Law.DYNAMIC),  # failed force sensor
    ],
)
def test_one_sensor_uncertain_other_decides(current, force, gap, expected):
    assert decide_once(fused(force, gap), current) is expected


def test_contradiction_is_largest_under_dsm_classic():
    # Force says contact, proximity says no contact: m1 = (.75, .2, .05), m2 = (.3, .65, .05).
    # D = .75*.3 + .75*.05 + .05*.3, C = .2*.65 + .2*.05 + .05*.65, K = .75*.65 + .2*.3
    belief = fused(FORCE_CONTACT, GAP_FREE)
    assert belief.as_tuple() == pytest.approx((0.2775, 0.1725, 0.0025, 0.5475), abs=1e-12)
    # The reverse (force free, proximity contact) is the other contradiction row of Table 4.
    reverse = fused(FORCE_FREE, GAP_CONTACT)
    assert reverse.as_tuple() == pytest.approx((0.1725, 0.2775, 0.0025, 0.5475), abs=1e-12)


def run_contradiction(steps: int, current: Law = Law.KINEMATIC, timer: float = 0.0):
    belief = fused(FORCE_CONTACT, GAP_FREE)
    laws = []
    for _ in range(steps):
        current, timer = decide(belief, current, timer, DT, False, DELAY)
        laws.append(current)
    return laws, timer


@pytest.mark.parametrize(("force", "gap"), [(FORCE_CONTACT, GAP_FREE), (FORCE_FREE, GAP_CONTACT)])
def test_contradiction_switches_to_dynamic_after_delay(force, gap):
    belief = fused(force, gap)
    law, timer = Law.KINEMATIC, 0.0
    for step in range(1, 20):
        law, timer = decide(belief, law, timer, DT, False, DELAY)
        assert law is Law.KINEMATIC, f"switched early at step {step}"
    assert timer == pytest.approx(0.019, abs=1e-12)
    # Step 20: 20 * 0.001 s reaches the 0.02 s delay (within float accumulation).
    law, timer = decide(belief, law, timer, DT, False, DELAY)
    assert law is Law.DYNAMIC
    assert timer == pytest.approx(0.02, abs=1e-12)
    law, timer = decide(belief, law, timer, DT, False, DELAY)
    assert law is Law.DYNAMIC


def test_delay_reached_despite_float_accumulation_falling_short():
    # Ten float additions of 0.005 give 0.049999999999999996 < 0.05: without the 1e-12 margin
    # the switch would come one step late.
    belief = fused(FORCE_CONTACT, GAP_FREE)
    law, timer = Law.KINEMATIC, 0.0
    for _ in range(9):
        law, timer = decide(belief, law, timer, 0.005, False, 0.05)
        assert law is Law.KINEMATIC
    law, timer = decide(belief, law, timer, 0.005, False, 0.05)
    assert timer < 0.05
    assert law is Law.DYNAMIC


def test_contradiction_keeps_dynamic_while_waiting():
    laws, _ = run_contradiction(5, current=Law.DYNAMIC)
    assert laws == [Law.DYNAMIC] * 5


def test_zero_delay_switches_at_once():
    law, timer = decide(fused(FORCE_CONTACT, GAP_FREE), Law.KINEMATIC, 0.0, DT, False, 0.0)
    assert law is Law.DYNAMIC
    assert timer == pytest.approx(DT)


def test_timer_resets_when_contradiction_stops_being_largest():
    laws, timer = run_contradiction(15)
    assert laws == [Law.KINEMATIC] * 15
    # One uncertain step (both sensors at their thresholds): timer back to 0, law kept.
    law, timer = decide(
        fused(FORCE_AT_THRESHOLD, GAP_AT_THRESHOLD), Law.KINEMATIC, timer, DT, False, DELAY
    )
    assert (law, timer) == (Law.KINEMATIC, 0.0)
    # So a fresh contradiction again needs the full 20 steps.
    laws, timer = run_contradiction(19, current=law, timer=timer)
    assert laws == [Law.KINEMATIC] * 19
    laws, _ = run_contradiction(1, current=laws[-1], timer=timer)
    assert laws == [Law.DYNAMIC]
    # A kinematic step resets it too.
    law, timer = decide(fused(FORCE_FREE, GAP_FREE), Law.DYNAMIC, 0.015, DT, False, DELAY)
    assert (law, timer) == (Law.KINEMATIC, 0.0)


@pytest.mark.parametrize("current", list(Law))
def test_stable_state_forces_kinematic(current):
    for force, gap in [(FORCE_CONTACT, GAP_CONTACT), (FORCE_CONTACT, GAP_FREE)]:
        law, timer = decide(fused(force, gap), current, 0.05, DT, True, DELAY)
        assert (law, timer) == (Law.KINEMATIC, 0.0)


def test_pcr5_resolves_contradiction_without_timer():
    belief = fused(FORCE_CONTACT, GAP_FREE, rule="pcr5")
    assert belief.contradiction == 0.0
    # D = .2775 + .75^2*.65/1.4 + .3^2*.2/.5, C = .1725 + .65^2*.75/1.4 + .2^2*.3/.5
    expected_d = 0.2775 + 0.365625 / 1.4 + 0.036
    expected_c = 0.1725 + 0.316875 / 1.4 + 0.024
    assert belief.dynamic == pytest.approx(expected_d, abs=1e-12)
    assert belief.kinematic == pytest.approx(expected_c, abs=1e-12)
    law, timer = decide(belief, Law.KINEMATIC, 0.0, DT, False, DELAY)
    assert (law, timer) == (Law.DYNAMIC, 0.0)
    # The reverse contradiction leans the other way.
    reverse = fused(FORCE_FREE, GAP_CONTACT, rule="pcr5")
    assert decide(reverse, Law.DYNAMIC, 0.0, DT, False, DELAY) == (Law.KINEMATIC, 0.0)


@pytest.mark.parametrize("current", list(Law))
def test_ties_keep_current_and_reset_timer(current):
    ties = [
        FusedBelief(0.4, 0.4, 0.1, 0.1),  # D = C
        FusedBelief(0.4, 0.1, 0.1, 0.4),  # D = contradiction
        FusedBelief(0.1, 0.1, 0.4, 0.4),  # uncertain = contradiction
        FusedBelief(0.25, 0.25, 0.25, 0.25),
    ]
    for belief in ties:
        assert decide(belief, current, 0.05, DT, False, DELAY) == (current, 0.0)


@pytest.mark.parametrize(
    ("args", "match"),
    [
        ({"dt": -0.001}, r"dt must be finite and >= 0"),
        ({"dt": math.nan}, r"dt must be finite and >= 0"),
        ({"contradiction_time": -1.0}, r"contradiction_time must be finite and >= 0"),
        ({"contradiction_delay": math.inf}, r"contradiction_delay must be finite and >= 0"),
        ({"current": 2}, r"current must be one of Law\.KINEMATIC \(0\), Law\.DYNAMIC \(1\)"),
    ],
)
def test_decide_validates_arguments(args, match):
    call = {
        "fused": fused(FORCE_CONTACT, GAP_CONTACT),
        "current": Law.KINEMATIC,
        "contradiction_time": 0.0,
        "dt": DT,
        "stable_state": False,
        "contradiction_delay": DELAY,
    }
    call.update(args)
    with pytest.raises(ValueError, match=match):
        decide(**call)


# --- SwitchingLogic ----------------------------------------------------------------------------


def test_switching_logic_sequence():
    logic = SwitchingLogic(contradiction_delay=0.003)
    assert (logic.law, logic.contradiction_time, logic.last_belief) == (Law.KINEMATIC, 0.0, None)
    readings = [
        # (force N, gap m, stable_state, expected law)
        (FORCE_FREE, GAP_FREE, False, Law.KINEMATIC),  # swing
        (FORCE_AT_THRESHOLD, GAP_AT_THRESHOLD, False, Law.KINEMATIC),  # uncertain: keep
        (FORCE_CONTACT, GAP_CONTACT, False, Law.DYNAMIC),  # support
        (FORCE_AT_THRESHOLD, GAP_AT_THRESHOLD, False, Law.DYNAMIC),  # uncertain: keep
        (FORCE_FREE, GAP_FREE, False, Law.KINEMATIC),  # lift-off
        (FORCE_CONTACT, GAP_FREE, False, Law.KINEMATIC),  # contradiction, 1 ms
        (FORCE_CONTACT, GAP_FREE, False, Law.KINEMATIC),  # contradiction, 2 ms
        (FORCE_CONTACT, GAP_FREE, False, Law.DYNAMIC),  # contradiction, 3 ms: switch
        (FORCE_CONTACT, GAP_CONTACT, True, Law.KINEMATIC),  # stable state (homing)
        (math.nan, math.nan, False, Law.KINEMATIC),  # both sensors failed: keep
    ]
    for index, (force, gap, stable, expected) in enumerate(readings):
        law = logic.step(force, gap, DT, stable_state=stable)
        assert law is expected, f"step {index}: got {law!r}, expected {expected!r}"
        assert logic.law is law
        assert logic.last_belief == fused(force, gap)
    assert logic.contradiction_time == 0.0


def test_switching_logic_timer_and_reset():
    logic = SwitchingLogic(initial=Law.DYNAMIC)
    assert logic.law is Law.DYNAMIC
    logic.step(FORCE_FREE, GAP_FREE, DT)
    for _ in range(10):
        logic.step(FORCE_CONTACT, GAP_FREE, DT)
    assert logic.law is Law.KINEMATIC
    assert logic.contradiction_time == pytest.approx(0.010, abs=1e-12)
    logic.reset()
    assert (logic.law, logic.contradiction_time, logic.last_belief) == (Law.DYNAMIC, 0.0, None)


def test_switching_logic_pcr5_has_no_delay():
    logic = SwitchingLogic(rule="pcr5")
    assert logic.step(FORCE_CONTACT, GAP_FREE, DT) is Law.DYNAMIC
    assert logic.contradiction_time == 0.0


def test_switching_logic_dempster_runs():
    logic = SwitchingLogic(rule="dempster")
    assert logic.step(FORCE_CONTACT, GAP_CONTACT, DT) is Law.DYNAMIC
    assert logic.last_belief.as_tuple() == pytest.approx((223 / 258, 17 / 129, 1 / 258, 0.0))


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"rule": "yager"}, r"unknown combination rule 'yager'.*dsm_classic, pcr5, dempster"),
        ({"contradiction_delay": -0.01}, r"contradiction_delay must be finite and >= 0"),
        ({"contradiction_delay": math.nan}, r"contradiction_delay must be finite and >= 0"),
        ({"initial": 5}, r"initial must be one of Law\.KINEMATIC"),
    ],
)
def test_switching_logic_validates_arguments(kwargs, match):
    with pytest.raises(ValueError, match=match):
        SwitchingLogic(**kwargs)


def test_switching_logic_rejects_wrong_profile_and_array_readings():
    with pytest.raises(TypeError, match="force_profile must be a SensorBeliefProfile"):
        SwitchingLogic(force_profile=(5.0, 3.0))
    logic = SwitchingLogic()
    with pytest.raises(ValueError, match="force_reading must be a scalar"):
        logic.step(np.array([1.0, 2.0]), 0.0, DT)


# --- the fixed mount's force profile ----------------------------------------------------------
def test_fixed_mount_profile_reads_an_unloaded_foot_as_uncertain_and_a_load_as_contact():
    assert sensor_belief(0.0, FIXED_MOUNT_FORCE_PROFILE) == pytest.approx((0.0, 0.0, 1.0))
    assert sensor_belief(3.0, FIXED_MOUNT_FORCE_PROFILE) == pytest.approx(TABLE_2_FORCE)
    assert sensor_belief(40.0, FIXED_MOUNT_FORCE_PROFILE) == pytest.approx(TABLE_2_FORCE)
    assert FIXED_MOUNT_FORCE_PROFILE.masses == FORCE_PROFILE.masses  # Table 2 unchanged


@pytest.mark.parametrize("rule", RULES)
def test_on_the_fixed_mount_the_proximity_sensor_decides_an_unloaded_foot(rule):
    """An unloaded foot reads 0 N on the ground as in the air; the loaded profile turns that
    into a contradiction on the ground (DSm classic), the fixed-mount profile into support."""
    force = sensor_belief(0.0, FIXED_MOUNT_FORCE_PROFILE)
    down = combine(force, sensor_belief(GAP_CONTACT, PROXIMITY_PROFILE), rule)
    up = combine(force, sensor_belief(GAP_FREE, PROXIMITY_PROFILE), rule)
    assert max(down.as_tuple()) == down.dynamic
    assert max(up.as_tuple()) == up.kinematic
    if rule == "dsm_classic":
        loaded = fused(0.0, GAP_CONTACT)
        assert max(loaded.as_tuple()) == loaded.contradiction
