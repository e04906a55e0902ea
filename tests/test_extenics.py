"""Tests of the offline Extenics decision (hexapod_env.decision.extenics, paper Sec. 3)."""

from __future__ import annotations

import dataclasses
import itertools
import math

import numpy as np
import pytest

from hexapod_env.decision.extenics import (
    CHARACTERISTICS,
    JOINT_DOMAIN,
    MEASUREMENT_KEYS,
    MEASUREMENT_RANGES,
    QUALITATIVE_SCALE,
    R0,
    R1,
    R2,
    SUPPORT_REQUIREMENT,
    SWING_REQUIREMENT,
    Grade,
    MatterElement,
    PhaseRequirement,
    characteristic_degrees,
    correlation_degree,
    correlation_table,
    decide,
    dependent_function,
    extension_distance,
    grade_from_measurement,
    grade_from_word,
    matter_elements_from_measurements,
)

PAPER_CHOICE = {"support": "Dynamic control", "swing": "Kinematic control"}

# Measurements that look like the paper's description: the kinematic law is fast, but its error
# grows with a payload and under pushes; the dynamic law is slower but robust.
PAPER_LIKE_MEASUREMENTS = {
    "kinematic": {
        "computation_time_us": 5.0,
        "tracking_time_s": 0.06,
        "tracking_error_mm": 1.5,
        "payload_error_mm": 30.0,
        "push_error_mm": 15.0,
    },
    "dynamic": {
        "computation_time_us": 120.0,
        "tracking_time_s": 0.2,
        "tracking_error_mm": 0.3,
        "payload_error_mm": 0.4,
        "push_error_mm": 0.5,
    },
}

# The opposite: the "dynamic" law is measured both fast and accurate, the kinematic one slow
# and inaccurate. A hard-coded decision would still give the swing phase to kinematic control.
DYNAMIC_DOMINATES_MEASUREMENTS = {
    "kinematic": {
        "computation_time_us": 500.0,
        "tracking_time_s": 1.0,
        "tracking_error_mm": 20.0,
        "payload_error_mm": 40.0,
        "push_error_mm": 40.0,
    },
    "dynamic": {
        "computation_time_us": 3.0,
        "tracking_time_s": 0.06,
        "tracking_error_mm": 0.2,
        "payload_error_mm": 0.2,
        "push_error_mm": 0.2,
    },
}


def with_values(element: MatterElement, obj: str | None = None, **changes: float) -> MatterElement:
    """A copy of ``element`` with some grades changed (and optionally a new object name)."""
    return MatterElement(
        obj=element.obj if obj is None else obj,
        values={**element.values, **changes},
        control_type=element.control_type,
    )


# --- extension distance and dependent function -----------------------------------------------


@pytest.mark.parametrize(
    ("x", "expected"),
    [(3.0, -1.0), (2.5, -0.5), (2.0, 0.0), (4.0, 0.0), (5.0, 1.0), (1.0, 1.0), (0.5, 1.5)],
)
def test_extension_distance_hand_computed(x, expected):
    # rho(x, <2, 4>) = |x - 3| - 1
    assert extension_distance(x, (2.0, 4.0)) == pytest.approx(expected)


def test_extension_distance_sign_inside_boundary_outside():
    assert extension_distance(3.3, (3.0, 3.5)) < 0.0
    assert extension_distance(3.5, (3.0, 3.5)) == 0.0
    assert extension_distance(3.6, (3.0, 3.5)) > 0.0
    # degenerate interval: the ordinary distance to the point
    assert extension_distance(4.0, (2.5, 2.5)) == pytest.approx(1.5)


@pytest.mark.parametrize(
    ("x", "expected"),
    [
        (3.0, 0.5),  # centre of X0: -rho/|X0| = 1/2
        (2.5, 0.25),  # -(-0.5)/2
        (2.0, 0.0),  # boundary of X0
        (4.0, 0.0),
        (1.5, -0.5),  # rho0 = 0.5, rhoX = -0.5: 0.5 / (-0.5 - 0.5)
        (4.8, -0.8 / 1.0),  # rho0 = 0.8, rhoX = -0.2: 0.8 / (-0.2 - 0.8)
        (1.0, -1.0),  # boundary of the joint domain
        (5.0, -1.0),
        (0.0, -2.0),  # beyond X: rho0 = 2, rhoX = 1: 2 / (1 - 2)
    ],
)
def test_dependent_function_textbook_hand_computed(x, expected):
    # X0 = <2, 4> in X = <1, 5>, optimal point = midpoint (textbook K).
    assert dependent_function(x, (2.0, 4.0), (1.0, 5.0)) == pytest.approx(expected)


def test_dependent_function_regions():
    classical, joint = (2.0, 4.0), (1.0, 5.0)
    for x in np.linspace(2.01, 3.99, 25):
        assert dependent_function(x, classical, joint) > 0.0
    for x in np.concatenate([np.linspace(1.01, 1.99, 10), np.linspace(4.01, 4.99, 10)]):
        assert -1.0 < dependent_function(x, classical, joint) < 0.0
    for x in (0.99, 0.0, -3.0, 5.01, 9.0):
        assert dependent_function(x, classical, joint) < -1.0


def test_dependent_function_midpoint_optimum_is_textbook_formula():
    classical, joint = (1.5, 4.25), (1.0, 5.0)
    width = classical[1] - classical[0]
    for x in np.linspace(*classical, 23):
        textbook = -extension_distance(x, classical) / width
        assert dependent_function(x, classical, joint) == pytest.approx(textbook, abs=1e-12)
        assert dependent_function(x, classical, joint, optimal_point=2.875) == pytest.approx(
            textbook, abs=1e-12
        )


def test_dependent_function_upper_optimal_point_rewards_the_best_grade():
    # The textbook K would give 0 to both 4 and 5 on <4, 5>.
    assert dependent_function(4.0, (4.0, 5.0)) == 0.0
    assert dependent_function(5.0, (4.0, 5.0)) == 0.0
    assert dependent_function(4.0, (4.0, 5.0), optimal_point=5.0) == 0.0
    assert dependent_function(4.5, (4.0, 5.0), optimal_point=5.0) == pytest.approx(0.25)
    assert dependent_function(5.0, (4.0, 5.0), optimal_point=5.0) == pytest.approx(0.5)
    # Outside X0 the optimal point plays no role: rho0 = 1, rhoX = -2.
    assert dependent_function(3.0, (4.0, 5.0), optimal_point=5.0) == pytest.approx(-1.0 / 3.0)
    assert dependent_function(1.0, (4.0, 5.0), optimal_point=5.0) == pytest.approx(-1.0)
    # Lower-end optimum, for completeness: linear from 1/2 at a down to 0 at b.
    assert dependent_function(2.0, (2.0, 4.0), optimal_point=2.0) == pytest.approx(0.5)
    assert dependent_function(3.0, (2.0, 4.0), optimal_point=2.0) == pytest.approx(0.25)


def test_dependent_function_shared_endpoint_and_degenerate_conventions():
    # x beyond the endpoint 5 that X0 = <4, 5> shares with X = <1, 5>: K = -rho0 - 1.
    assert dependent_function(6.0, (4.0, 5.0), (1.0, 5.0)) == pytest.approx(-2.0)
    assert dependent_function(5.5, (4.0, 5.0), (1.0, 5.0)) == pytest.approx(-1.5)
    # Degenerate X0 = <3, 3>: K = 1/2 at the point, textbook formula elsewhere.
    assert dependent_function(3.0, (3.0, 3.0), (1.0, 5.0)) == pytest.approx(0.5)
    assert dependent_function(2.0, (3.0, 3.0), (1.0, 5.0)) == pytest.approx(-0.5)
    # X0 = X: inside gets the usual values, outside K = -rho0 - 1 everywhere.
    assert dependent_function(1.0, (1.0, 5.0), (1.0, 5.0)) == 0.0
    assert dependent_function(0.0, (1.0, 5.0), (1.0, 5.0)) == pytest.approx(-2.0)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"x": 3.0, "classical_domain": (4.0, 2.0)}, "a <= b"),
        ({"x": 3.0, "classical_domain": (0.5, 4.0)}, "inside joint_domain"),
        ({"x": math.nan, "classical_domain": (2.0, 4.0)}, "finite"),
        ({"x": 3.0, "classical_domain": (2.0, math.inf)}, "finite"),
        ({"x": 3.0, "classical_domain": (2.0, 4.0), "optimal_point": 4.5}, "optimal_point"),
        ({"x": 3.0, "classical_domain": (2.0, 4.0), "optimal_point": math.nan}, "optimal_point"),
        ({"x": 3.0, "classical_domain": (2.0,)}, "pair of numbers"),
    ],
)
def test_dependent_function_rejects_bad_input(kwargs, message):
    with pytest.raises(ValueError, match=message):
        dependent_function(**kwargs)


# --- qualitative scale and matter elements ----------------------------------------------------


def test_qualitative_scale_is_ordered_one_to_five():
    assert list(QUALITATIVE_SCALE.items()) == [
        ("Very Poor", 1),
        ("Poor", 2),
        ("Average", 3),
        ("Good", 4),
        ("Very Good", 5),
    ]
    assert [grade.word for grade in Grade] == list(QUALITATIVE_SCALE)


@pytest.mark.parametrize(
    "word", ["Very Good", "very good", "VERY_GOOD", "  very   GOOD ", "verygood"]
)
def test_grade_from_word_is_case_and_space_insensitive(word):
    assert grade_from_word(word) == 5


def test_grade_from_word_rejects_unknown_words():
    with pytest.raises(ValueError, match="allowed"):
        grade_from_word("Excellent")
    with pytest.raises(ValueError, match="string"):
        grade_from_word(5)


def test_paper_matter_elements_eq_3_to_5():
    assert R0.obj == "Hybrid control"
    assert R0.values == {
        "computation_speed": 4.0,
        "tracking_speed": 5.0,
        "tracking_error": 5.0,
        "inertia_compensation": 4.0,
        "disturbance_rejection": 4.0,
    }
    assert (R1.obj, R1.control_type) == ("Kinematic control", "PID control")
    assert R1.values == {
        "computation_speed": 5.0,
        "tracking_speed": 5.0,
        "tracking_error": 4.0,
        "inertia_compensation": 1.0,
        "disturbance_rejection": 2.0,
    }
    assert (R2.obj, R2.control_type) == ("Dynamic control", "PID sliding control")
    assert R2.values == {
        "computation_speed": 3.0,
        "tracking_speed": 4.0,
        "tracking_error": 5.0,
        "inertia_compensation": 5.0,
        "disturbance_rejection": 5.0,
    }


def test_qualitative_round_trip():
    words = {
        "computation_speed": "Average",
        "tracking_speed": "Very Poor",
        "tracking_error": "Poor",
        "inertia_compensation": "Very Good",
        "disturbance_rejection": "Good",
    }
    assert MatterElement.from_qualitative("x", **words).qualitative() == words
    assert R1.qualitative() == {
        "computation_speed": "Very Good",
        "tracking_speed": "Very Good",
        "tracking_error": "Good",
        "inertia_compensation": "Very Poor",
        "disturbance_rejection": "Poor",
    }


def test_qualitative_of_fractional_grades_is_nearest_word():
    element = MatterElement(
        "measured",
        {
            "computation_speed": 4.4,
            "tracking_speed": 4.6,
            "tracking_error": 3.5,  # a tie goes to the lower word
            "inertia_compensation": 1.0,
            "disturbance_rejection": 1.49,
        },
    )
    assert element.qualitative() == {
        "computation_speed": "Good",
        "tracking_speed": "Very Good",
        "tracking_error": "Average",
        "inertia_compensation": "Very Poor",
        "disturbance_rejection": "Very Poor",
    }


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"speed": 3.0}, "unknown characteristic.*allowed"),
        ({"tracking_error": 0.0}, r"\[1, 5\]"),
        ({"tracking_error": 5.5}, r"\[1, 5\]"),
        ({"tracking_error": math.nan}, "finite"),
        ({"tracking_error": math.inf}, "finite"),
        ({"tracking_error": "Good"}, "from_qualitative"),
        ({"tracking_error": True}, "grade number"),
        ({"tracking_error": None}, "number"),
    ],
)
def test_matter_element_rejects_bad_values(changes, message):
    with pytest.raises(ValueError, match=message):
        MatterElement("bad", {**R1.values, **changes})


def test_matter_element_requires_every_characteristic_and_a_name():
    values = dict(R1.values)
    del values["tracking_speed"]
    with pytest.raises(ValueError, match=r"missing.*tracking_speed"):
        MatterElement("bad", values)
    with pytest.raises(ValueError, match="non-empty"):
        MatterElement("", R1.values)
    with pytest.raises(ValueError, match="unknown qualitative value"):
        MatterElement.from_qualitative("bad", **{**R1.qualitative(), "tracking_speed": "Great"})


def test_matter_element_is_frozen_and_copies_its_values():
    values = dict(R1.values)
    element = MatterElement("copy", values)
    values["tracking_error"] = 1.0
    assert element.values["tracking_error"] == 4.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        element.obj = "other"


# --- phase requirements -----------------------------------------------------------------------


def test_default_requirements_cover_the_scale():
    for requirement in (SUPPORT_REQUIREMENT, SWING_REQUIREMENT):
        assert requirement.joint_domain == JOINT_DOMAIN == (1.0, 5.0)
        assert set(requirement.domains) == set(CHARACTERISTICS)
        assert sum(requirement.normalised_weights.values()) == pytest.approx(1.0)
        # higher is better: the optimal point is the top of every classical domain
        assert all(
            requirement.optimal_points[name] == requirement.domains[name][1]
            for name in CHARACTERISTICS
        )
    support_weights = SUPPORT_REQUIREMENT.normalised_weights
    precise = ("tracking_error", "inertia_compensation", "disturbance_rejection")
    assert sum(support_weights[name] for name in precise) > 0.75
    swing_weights = SWING_REQUIREMENT.normalised_weights
    assert swing_weights["computation_speed"] + swing_weights["tracking_speed"] > 0.65


def test_weights_are_normalised():
    scaled = dataclasses.replace(
        SUPPORT_REQUIREMENT,
        weights={name: 10.0 * w for name, w in SUPPORT_REQUIREMENT.weights.items()},
    )
    assert scaled.normalised_weights == pytest.approx(SUPPORT_REQUIREMENT.normalised_weights)
    assert correlation_degree(R2, scaled) == pytest.approx(
        correlation_degree(R2, SUPPORT_REQUIREMENT)
    )


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"weights": {**SWING_REQUIREMENT.weights, "tracking_speed": -0.1}}, ">= 0"),
        ({"weights": {**SWING_REQUIREMENT.weights, "tracking_speed": math.nan}}, ">= 0"),
        ({"weights": dict.fromkeys(CHARACTERISTICS, 0.0)}, "at least one weight"),
        ({"domains": {**SWING_REQUIREMENT.domains, "tracking_speed": (4.0, 6.0)}}, "joint"),
        ({"domains": {**SWING_REQUIREMENT.domains, "tracking_speed": (5.0, 4.0)}}, "a <= b"),
        ({"domains": {**SWING_REQUIREMENT.domains, "speed": (4.0, 5.0)}}, "unknown"),
        ({"optimal_points": {"tracking_speed": 3.0}}, "optimal point"),
        ({"optimal_points": {"speed": 4.5}}, "unknown"),
        ({"phase": ""}, "non-empty"),
    ],
)
def test_phase_requirement_rejects_bad_input(changes, message):
    arguments = {
        "phase": SWING_REQUIREMENT.phase,
        "domains": SWING_REQUIREMENT.domains,
        "weights": SWING_REQUIREMENT.weights,
        **changes,
    }
    with pytest.raises(ValueError, match=message):
        PhaseRequirement(**arguments)


def test_joint_domain_override():
    wide = PhaseRequirement(
        "wide",
        domains=SUPPORT_REQUIREMENT.domains,
        weights=SUPPORT_REQUIREMENT.weights,
        joint_domain=(0.0, 6.0),
    )
    # grade 1 on <4, 5> is no longer on the joint boundary: rho0 = 3, rhoX = -1 -> 3 / (-4)
    assert characteristic_degrees(R1, wide)["inertia_compensation"] == pytest.approx(-0.75)
    assert characteristic_degrees(R1, SUPPORT_REQUIREMENT)["inertia_compensation"] == -1.0


# --- the paper's decision ---------------------------------------------------------------------


def test_decide_reproduces_the_paper_choice_with_margin():
    decision = decide()
    assert decision.choice == PAPER_CHOICE
    assert decision.margin("support") > 0.1
    assert decision.margin("swing") > 0.1


def test_paper_degrees_hand_computed():
    # Support, R2: 0.3*1/2 + 0.3*1/2 + 0.25*1/2 + 0.05*(1/2 * 1/3) + 0.1*(1/2 * 2/3) = 7/15
    # Support, R1: 0.3*0 + 0.3*(-1) + 0.25*(-2/3) + 0.05*1/2 + 0.1*1/2 = -47/120
    # Swing, R1: 0.35*1/2 + 0.35*1/2 + 0.1*(1/2 * 2/3) + 0.1*0 + 0.1*(1/2 * 1/4) = 19/48
    # Swing, R2: 0.35*(-1/3) + 0.35*(-1/3) + 0.1*1/2 * 3 = -1/12
    degrees = decide().degrees
    assert degrees["support"]["Dynamic control"] == pytest.approx(7.0 / 15.0)
    assert degrees["support"]["Kinematic control"] == pytest.approx(-47.0 / 120.0)
    assert degrees["swing"]["Kinematic control"] == pytest.approx(19.0 / 48.0)
    assert degrees["swing"]["Dynamic control"] == pytest.approx(-1.0 / 12.0)


def test_r0_is_evaluated_against_both_phases():
    decision = decide(candidates=(R0, R1, R2))
    text = str(decision)
    print(text)
    assert decision.choice == PAPER_CHOICE
    assert set(decision.degrees["support"]) == {"Hybrid control", R1.obj, R2.obj}
    for phase in ("support", "swing"):
        assert math.isfinite(decision.degrees[phase]["Hybrid control"])
    # the hybrid ideal R0 meets both requirements, each of R1 and R2 only one
    assert decision.degrees["support"]["Hybrid control"] == pytest.approx(13.0 / 60.0)
    assert decision.degrees["swing"]["Hybrid control"] == pytest.approx(0.3)
    assert "Hybrid control" in text


def test_decision_is_computed_not_hard_coded():
    # Swapping the values of R1 and R2 swaps the choice.
    swapped_r1 = with_values(R1, **R2.values)
    swapped_r2 = with_values(R2, **R1.values)
    assert decide(candidates=(swapped_r1, swapped_r2)).choice == {
        "support": "Kinematic control",
        "swing": "Dynamic control",
    }
    # A kinematic law with "Very Poor" computation speed loses the swing phase.
    slow_r1 = with_values(R1, computation_speed=1.0)
    assert decide(candidates=(slow_r1, R2)).choice["swing"] == "Dynamic control"
    # The order of the candidates does not matter.
    assert decide(candidates=(R2, R1)).choice == PAPER_CHOICE


def test_ties_go_to_the_first_candidate():
    twin = with_values(R1, obj="Twin control")
    assert decide(candidates=(R1, twin)).choice == {
        "support": "Kinematic control",
        "swing": "Kinematic control",
    }
    assert decide(candidates=(twin, R1)).choice == {
        "support": "Twin control",
        "swing": "Twin control",
    }


def test_correlation_degree_is_weighted_sum_of_characteristic_degrees():
    for requirement in (SUPPORT_REQUIREMENT, SWING_REQUIREMENT):
        for element in (R0, R1, R2):
            k = characteristic_degrees(element, requirement)
            w = requirement.normalised_weights
            expected = sum(w[name] * k[name] for name in CHARACTERISTICS)
            assert correlation_degree(element, requirement) == pytest.approx(expected)
    assert correlation_table((R1, R2), SWING_REQUIREMENT) == {
        R1.obj: correlation_degree(R1, SWING_REQUIREMENT),
        R2.obj: correlation_degree(R2, SWING_REQUIREMENT),
    }


def test_format_table_marks_the_choice():
    decision = decide()
    lines = decision.format_table().splitlines()
    assert str(decision) == decision.format_table()
    header, support, swing = lines[0], lines[1], lines[2]
    assert header.split()[0] == "phase"
    assert header.index("Kinematic control") < header.index("Dynamic control")
    assert support.startswith("support") and swing.startswith("swing")
    assert support.count("*") == 1 and swing.count("*") == 1
    # the mark follows the chosen candidate's number: last column for support, first for swing
    assert support.rstrip().endswith("+0.467*")
    assert "+0.396*" in swing and not swing.rstrip().endswith("*")


def test_decide_rejects_bad_input():
    with pytest.raises(ValueError, match="at least one PhaseRequirement"):
        decide(requirements=())
    with pytest.raises(ValueError, match="at least one candidate"):
        decide(candidates=())
    with pytest.raises(ValueError, match="share the phase"):
        decide(requirements=(SWING_REQUIREMENT, SWING_REQUIREMENT))
    with pytest.raises(ValueError, match="share the object name"):
        decide(candidates=(R1, R1))
    decision = decide()
    with pytest.raises(ValueError, match="unknown phase"):
        decision.margin("flight")
    assert decide(candidates=(R1,)).margin("swing") == math.inf


# --- grading measurements ---------------------------------------------------------------------


@pytest.mark.parametrize(("best", "worst"), [(0.1, 50.0), (50.0, 0.1), (1.0, 1000.0)])
def test_grade_from_measurement_anchors_both_orientations(best, worst):
    assert grade_from_measurement(best, best, worst) == pytest.approx(5.0)
    assert grade_from_measurement(worst, best, worst) == pytest.approx(1.0)
    assert grade_from_measurement(math.sqrt(best * worst), best, worst) == pytest.approx(3.0)
    # a quarter of the way in log space -> grade 2
    quarter = best**0.25 * worst**0.75
    assert grade_from_measurement(quarter, best, worst) == pytest.approx(2.0)


def test_grade_from_measurement_clips_and_is_monotone():
    # lower is better: beyond best -> 5, beyond worst -> 1
    assert grade_from_measurement(0.01, 0.1, 50.0) == 5.0
    assert grade_from_measurement(500.0, 0.1, 50.0) == 1.0
    # higher is better
    assert grade_from_measurement(100.0, 50.0, 0.1) == 5.0
    assert grade_from_measurement(0.05, 50.0, 0.1) == 1.0
    errors = np.geomspace(0.05, 100.0, 30)
    grades = [grade_from_measurement(e, 0.1, 50.0) for e in errors]
    assert all(a >= b for a, b in itertools.pairwise(grades))


@pytest.mark.parametrize(
    ("value", "best", "worst", "message"),
    [
        (0.0, 0.1, 50.0, "value must be finite and > 0"),
        (-1.0, 0.1, 50.0, "value must be finite and > 0"),
        (math.nan, 0.1, 50.0, "value must be finite and > 0"),
        (math.inf, 0.1, 50.0, "value must be finite and > 0"),
        (1.0, 0.0, 50.0, "best must be finite and > 0"),
        (1.0, 0.1, math.nan, "worst must be finite and > 0"),
        (1.0, 2.0, 2.0, "must differ"),
        ("fast", 0.1, 50.0, "must be a number"),
    ],
)
def test_grade_from_measurement_rejects_bad_input(value, best, worst, message):
    with pytest.raises(ValueError, match=message):
        grade_from_measurement(value, best, worst)


def test_matter_elements_from_measurements_names_and_grades():
    elements = matter_elements_from_measurements(PAPER_LIKE_MEASUREMENTS)
    assert list(elements) == ["kinematic", "dynamic"]
    kinematic, dynamic = elements["kinematic"], elements["dynamic"]
    assert (kinematic.obj, kinematic.control_type) == (R1.obj, R1.control_type)
    assert (dynamic.obj, dynamic.control_type) == (R2.obj, R2.control_type)
    for raw_key, characteristic in MEASUREMENT_KEYS.items():
        best, worst = MEASUREMENT_RANGES[raw_key]
        expected = grade_from_measurement(PAPER_LIKE_MEASUREMENTS["dynamic"][raw_key], best, worst)
        assert dynamic.values[characteristic] == pytest.approx(expected)
    # 5 us on <1, 1000> us: 1 + 4 * ln(200) / ln(1000)
    assert kinematic.values["computation_speed"] == pytest.approx(
        1.0 + 4.0 * math.log(200.0) / math.log(1000.0)
    )
    assert kinematic.values["computation_speed"] > dynamic.values["computation_speed"]
    assert kinematic.values["inertia_compensation"] < dynamic.values["inertia_compensation"]


def test_rebuilt_paper_like_measurements_recover_the_paper_choice():
    elements = matter_elements_from_measurements(PAPER_LIKE_MEASUREMENTS)
    decision = decide(candidates=elements.values())
    assert decision.choice == PAPER_CHOICE
    assert decision.margin("support") > 0.1
    assert decision.margin("swing") > 0.1


def test_rebuilt_dominant_dynamic_law_takes_the_swing_phase_too():
    elements = matter_elements_from_measurements(DYNAMIC_DOMINATES_MEASUREMENTS)
    decision = decide(candidates=elements.values())
    assert decision.choice == {"support": "Dynamic control", "swing": "Dynamic control"}


def test_measurement_ranges_and_objects_override():
    # The kinematic law at 5 us and the dynamic one at 120 us have the same computation-speed
    # grade under ranges that make everything under 1000 us "Very Good".
    elements = matter_elements_from_measurements(
        PAPER_LIKE_MEASUREMENTS,
        ranges={"computation_time_us": (1000.0, 1e6)},
        objects={"dynamic": "SMC"},
    )
    assert elements["kinematic"].values["computation_speed"] == 5.0
    assert elements["dynamic"].values["computation_speed"] == 5.0
    assert elements["dynamic"].obj == "SMC"
    # other keys keep the default table
    assert elements["dynamic"].values["tracking_error"] == pytest.approx(
        matter_elements_from_measurements(PAPER_LIKE_MEASUREMENTS)["dynamic"].values[
            "tracking_error"
        ]
    )
    # a candidate that is neither "kinematic" nor "dynamic" keeps its own name
    other = matter_elements_from_measurements({"mpc": PAPER_LIKE_MEASUREMENTS["dynamic"]})
    assert other["mpc"].obj == "mpc"


def test_matter_elements_from_measurements_rejects_bad_input():
    incomplete = dict(PAPER_LIKE_MEASUREMENTS["kinematic"])
    del incomplete["push_error_mm"]
    del incomplete["tracking_time_s"]
    with pytest.raises(ValueError, match=r"'kinematic'.*\['tracking_time_s', 'push_error_mm'\]"):
        matter_elements_from_measurements({"kinematic": incomplete})
    with pytest.raises(ValueError, match=r"unknown key.*tracking_error_m'"):
        matter_elements_from_measurements(
            {"kinematic": {**PAPER_LIKE_MEASUREMENTS["kinematic"], "tracking_error_m": 0.001}}
        )
    with pytest.raises(ValueError, match="ranges has unknown key"):
        matter_elements_from_measurements(PAPER_LIKE_MEASUREMENTS, ranges={"speed": (1.0, 2.0)})
    with pytest.raises(ValueError, match=r"'dynamic', push_error_mm.*> 0"):
        matter_elements_from_measurements(
            {"dynamic": {**PAPER_LIKE_MEASUREMENTS["dynamic"], "push_error_mm": 0.0}}
        )
    with pytest.raises(ValueError, match="at least one candidate"):
        matter_elements_from_measurements({})
