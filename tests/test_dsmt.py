"""Tests of the DSmT combination rules (hexapod_env.decision.dsmt) against the paper's Table 3,
exact fractions (NOTES.md section 1) and hand-computed cases."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hexapod_env.decision.dsmt import (
    FORCE_SENSOR_MASSES,
    PROXIMITY_SENSOR_MASSES,
    RULES,
    FusedBelief,
    combine,
    dempster_rule,
    dsm_classic_rule,
    pcr5_rule,
)

TABLE_2_M1 = (0.75, 0.2, 0.05)  # force sensor, paper Table 2
TABLE_2_M2 = (0.65, 0.3, 0.05)  # proximity sensor, paper Table 2

# Hand case (not from the paper): m1 = (0.5, 0.3, 0.2), m2 = (0.1, 0.6, 0.3).
HAND_M1 = (0.5, 0.3, 0.2)
HAND_M2 = (0.1, 0.6, 0.3)


def test_table_2_constants():
    assert FORCE_SENSOR_MASSES == TABLE_2_M1
    assert PROXIMITY_SENSOR_MASSES == TABLE_2_M2
    assert RULES == ("dsm_classic", "pcr5", "dempster")


def test_dsm_classic_reproduces_table_3():
    fused = combine(TABLE_2_M1, TABLE_2_M2, rule="dsm_classic")
    assert isinstance(fused, FusedBelief)
    assert fused.dynamic == pytest.approx(0.5575, abs=1e-12)
    assert fused.kinematic == pytest.approx(0.085, abs=1e-12)
    assert fused.uncertain == pytest.approx(0.0025, abs=1e-12)
    assert fused.contradiction == pytest.approx(0.355, abs=1e-12)
    assert fused.as_tuple() == (
        fused.dynamic,
        fused.kinematic,
        fused.uncertain,
        fused.contradiction,
    )


def test_default_rule_is_dsm_classic():
    assert combine(TABLE_2_M1, TABLE_2_M2) == dsm_classic_rule(TABLE_2_M1, TABLE_2_M2)


def test_pcr5_table_2_fractions():
    fused = combine(TABLE_2_M1, TABLE_2_M2, rule="pcr5")
    assert fused.dynamic == pytest.approx(38919 / 47600, abs=1e-12)
    assert fused.kinematic == pytest.approx(4281 / 23800, abs=1e-12)
    assert fused.uncertain == pytest.approx(1 / 400, abs=1e-12)
    assert fused.contradiction == 0.0


def test_dempster_table_2_fractions():
    fused = combine(TABLE_2_M1, TABLE_2_M2, rule="dempster")
    assert fused.dynamic == pytest.approx(223 / 258, abs=1e-12)
    assert fused.kinematic == pytest.approx(17 / 129, abs=1e-12)
    assert fused.uncertain == pytest.approx(1 / 258, abs=1e-12)
    assert fused.contradiction == 0.0


def test_rule_functions_equal_combine():
    functions = {"dsm_classic": dsm_classic_rule, "pcr5": pcr5_rule, "dempster": dempster_rule}
    for rule, function in functions.items():
        assert function(HAND_M1, HAND_M2) == combine(HAND_M1, HAND_M2, rule=rule)


def test_dsm_classic_hand_case():
    expected = (
        0.05 + 0.15 + 0.02,  # m(D) = .5*.1 + .5*.3 + .2*.1
        0.18 + 0.09 + 0.12,  # m(C) = .3*.6 + .3*.3 + .2*.6
        0.06,  # m(D u C) = .2*.3
        0.30 + 0.03,  # m(D n C) = .5*.6 + .3*.1
    )
    fused = dsm_classic_rule(HAND_M1, HAND_M2)
    assert fused.as_tuple() == pytest.approx(expected, abs=1e-12)


def test_pcr5_hand_case():
    # Conjunctive part as in the DSm classic case: D .22, C .39, D u C .06.
    # Conflict m1(D) m2(C) = .5*.6 = .30 -> D gets .5^2*.6/1.1 = .15/1.1,
    #                                       C gets .6^2*.5/1.1 = .18/1.1
    # Conflict m1(C) m2(D) = .3*.1 = .03 -> C gets .3^2*.1/.4 = .0225, D gets .1^2*.3/.4 = .0075
    expected_d = 0.22 + 0.15 / 1.1 + 0.0075
    expected_c = 0.39 + 0.18 / 1.1 + 0.0225
    fused = pcr5_rule(HAND_M1, HAND_M2)
    assert fused.dynamic == pytest.approx(expected_d, abs=1e-12)
    assert fused.kinematic == pytest.approx(expected_c, abs=1e-12)
    assert fused.uncertain == pytest.approx(0.06, abs=1e-12)
    assert fused.contradiction == 0.0
    assert expected_d + expected_c + 0.06 == pytest.approx(1.0, abs=1e-12)


def test_dempster_hand_case():
    # K = .5*.6 + .3*.1 = .33, 1 - K = .67
    fused = dempster_rule(HAND_M1, HAND_M2)
    assert fused.as_tuple() == pytest.approx(
        (0.22 / 0.67, 0.39 / 0.67, 0.06 / 0.67, 0.0), abs=1e-12
    )


def test_pcr5_skips_zero_denominator():
    # m1(D) = m2(C) = 0: the partial conflict m1(D) m2(C) is 0 and its 0/0 term is skipped.
    fused = pcr5_rule((0.0, 0.5, 0.5), (0.4, 0.0, 0.6))
    # Conjunctive: D = 0*.4 + 0*.6 + .5*.4 = .2, C = .5*0 + .5*.6 + .5*0 = .3, D u C = .5*.6 = .3
    # Conflict m1(C) m2(D) = .5*.4 = .2 -> C gets .25*.4/.9 = .1/.9, D gets .16*.5/.9 = .08/.9
    assert fused.dynamic == pytest.approx(0.2 + 0.08 / 0.9, abs=1e-12)
    assert fused.kinematic == pytest.approx(0.3 + 0.1 / 0.9, abs=1e-12)
    assert fused.uncertain == pytest.approx(0.3, abs=1e-12)
    assert all(math.isfinite(v) for v in fused.as_tuple())


@pytest.mark.parametrize("rule", RULES)
def test_masses_sum_to_one_on_random_inputs(rule):
    rng = np.random.default_rng(20220522)
    sources = rng.dirichlet(np.ones(3), size=(1000, 2))
    for m1, m2 in sources:
        fused = combine(m1, m2, rule=rule)
        values = fused.as_tuple()
        assert math.fsum(values) == pytest.approx(1.0, abs=1e-12)
        assert all(v >= 0.0 for v in values)
        if rule != "dsm_classic":
            assert fused.contradiction == 0.0


@pytest.mark.parametrize("rule", RULES)
def test_commutative(rule):
    rng = np.random.default_rng(7)
    cases = [(TABLE_2_M1, TABLE_2_M2), (HAND_M1, HAND_M2)]
    cases += [tuple(pair) for pair in rng.dirichlet(np.ones(3), size=(200, 2))]
    for m1, m2 in cases:
        forward = combine(m1, m2, rule=rule).as_tuple()
        backward = combine(m2, m1, rule=rule).as_tuple()
        assert forward == pytest.approx(backward, abs=1e-15)


def test_accepts_numpy_arrays_and_lists():
    expected = dsm_classic_rule(TABLE_2_M1, TABLE_2_M2)
    assert dsm_classic_rule(np.array(TABLE_2_M1), list(TABLE_2_M2)) == expected
    assert all(type(v) is float for v in combine(np.array(TABLE_2_M1), TABLE_2_M2).as_tuple())


@pytest.mark.parametrize("rule", RULES)
@pytest.mark.parametrize(
    ("m1", "m2", "match"),
    [
        ((1.1, -0.1, 0.0), TABLE_2_M2, r"m1 must be non-negative"),
        (TABLE_2_M1, (0.5, 0.6, -0.1), r"m2 must be non-negative"),
        ((math.nan, 0.5, 0.5), TABLE_2_M2, r"m1 must be finite \(no NaN or inf\)"),
        (TABLE_2_M1, (math.inf, 0.0, 0.0), r"m2 must be finite \(no NaN or inf\)"),
        ((0.5, 0.3, 0.19), TABLE_2_M2, r"m1 must sum to 1 .*0\.99"),
        ((0.5, 0.5), TABLE_2_M2, r"m1 must have exactly 3 masses .* got 2"),
        (TABLE_2_M1, (0.25, 0.25, 0.25, 0.25), r"m2 must have exactly 3 masses .* got 4"),
        (TABLE_2_M1, 1.0, r"m2 must be a sequence"),
        (TABLE_2_M1, ("a", "b", "c"), r"m2 must contain numbers"),
    ],
)
def test_invalid_masses_raise(rule, m1, m2, match):
    with pytest.raises(ValueError, match=match):
        combine(m1, m2, rule=rule)


def test_sum_within_tolerance_is_accepted():
    combine((0.75 + 5e-10, 0.2, 0.05), TABLE_2_M2)
    with pytest.raises(ValueError, match="must sum to 1"):
        combine((0.75 + 5e-9, 0.2, 0.05), TABLE_2_M2)


def test_unknown_rule_lists_allowed_rules():
    with pytest.raises(
        ValueError, match=r"unknown combination rule 'pcr6'.*dsm_classic, pcr5, dempster"
    ):
        combine(TABLE_2_M1, TABLE_2_M2, rule="pcr6")
    with pytest.raises(ValueError, match="allowed rules"):
        combine(TABLE_2_M1, TABLE_2_M2, rule=None)


def test_dempster_total_conflict_raises():
    with pytest.raises(ValueError, match=r"undefined under total conflict.*dsm_classic.*pcr5"):
        combine((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), rule="dempster")
    # The other rules are defined there.
    assert combine((1.0, 0.0, 0.0), (0.0, 1.0, 0.0)).as_tuple() == (0.0, 0.0, 0.0, 1.0)
    assert combine((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), rule="pcr5").as_tuple() == pytest.approx(
        (0.5, 0.5, 0.0, 0.0), abs=1e-15
    )


def test_fused_belief_is_frozen():
    fused = combine(TABLE_2_M1, TABLE_2_M2)
    with pytest.raises(AttributeError):
        fused.dynamic = 1.0  # type: ignore[misc]
