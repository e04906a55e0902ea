"""Extenics: the offline stage of the two-stage decision (paper Sec. 3, pure Python/numpy).

The paper describes the hybrid controller as a matter element R0 (Eq. 3) and splits it into two
matter elements with the same characteristics: R1, kinematic control with a PID regulator
(Eq. 4), and R2, dynamic control with PID sliding-mode control (Eq. 5). The values are the
qualitative grades "Very Poor" ... "Very Good". From the requirements of the two phases of a
foot's trajectory it picks R2 for the support phase and R1 for the swing phase. The paper gives
no number for this choice. This module computes it with standard extension theory (Cai Wen),
so that it can be "reiterated for future datasets" (Sec. 3): the matter elements can be rebuilt
from measurements of our own controllers (:func:`matter_elements_from_measurements`) and the
decision recomputed (:func:`decide`).

Extension theory used here, for a point x, a classical domain X0 = <a, b> and a joint domain
X = <c, d> with X0 ⊂ X:

* extension distance: rho(x, X0) = |x - (a + b)/2| - (b - a)/2;
* dependent (correlation) function: K(x) = -rho(x, X0) / |X0| inside X0, and
  K(x) = rho(x, X0) / (rho(x, X) - rho(x, X0)) outside X0 (see :func:`dependent_function`);
* comprehensive dependent degree of a matter element: K(R) = sum_i w_i K_i(v_i).

Our formalisation choices (the paper gives only the words):

1. Grades: "Very Poor" = 1, "Poor" = 2, "Average" = 3, "Good" = 4, "Very Good" = 5. Every
   characteristic is "higher grade is better"; a "Very Good" tracking error is a small one.
2. The paper's Sec. 3 text about each phase becomes a :class:`PhaseRequirement`: a classical
   domain (the grades that meet the phase's need) and a weight per characteristic. The joint
   domain is the whole scale <1, 5>. See :data:`SUPPORT_REQUIREMENT` and
   :data:`SWING_REQUIREMENT` for the quotes behind each number.
3. Optimal point. With the textbook K the best value of X0 is its midpoint, so on <4, 5> the
   grades 4 and 5 both get K = 0: "Very Good" would score no better than "Good". Our grades are
   higher-is-better, so the best value of each classical domain is its upper end. Inside X0 we
   use a piecewise-linear K that is 0 at a and at b, 1/2 at the optimal point x0, and linear in
   between. With x0 at the midpoint this is exactly -rho(x, X0) / |X0|. Outside X0, K is the
   textbook formula. (Cai Wen's "side distance" gives the same K for a midpoint x0, but it is
   0 across the whole of X0 when x0 is an endpoint, so we do not use it.)
4. Ties go to the first candidate. A degenerate classical domain <a, a> gives K(a) = 1/2 (the
   value at the optimal point). For a point beyond a joint-domain endpoint that X0 shares, we
   use the Extenics convention K = -rho(x, X0) - 1.
5. To grade a measurement we interpolate linearly in log(value), from the "worst" value
   (grade 1) to the "best" value (grade 5), and clip to [1, 5]. The (best, worst) ranges are a
   fixed table (:data:`MEASUREMENT_RANGES`), so the grades are absolute and not relative to the
   candidates being compared.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from enum import IntEnum

__all__ = [
    "CHARACTERISTICS",
    "DEFAULT_OBJECTS",
    "JOINT_DOMAIN",
    "MEASUREMENT_KEYS",
    "MEASUREMENT_RANGES",
    "QUALITATIVE_SCALE",
    "R0",
    "R1",
    "R2",
    "SUPPORT_REQUIREMENT",
    "SWING_REQUIREMENT",
    "ExtenicsDecision",
    "Grade",
    "MatterElement",
    "PhaseRequirement",
    "characteristic_degrees",
    "correlation_degree",
    "correlation_table",
    "decide",
    "dependent_function",
    "extension_distance",
    "grade_from_measurement",
    "grade_from_word",
    "matter_elements_from_measurements",
]


class Grade(IntEnum):
    """The paper's qualitative values as numbers on the 1..5 scale (higher is better)."""

    VERY_POOR = 1
    POOR = 2
    AVERAGE = 3
    GOOD = 4
    VERY_GOOD = 5

    @property
    def word(self) -> str:
        """The paper's spelling, e.g. ``"Very Good"``."""
        return self.name.replace("_", " ").title()


# Qualitative value of Eq. 3-5 -> grade number, from worst to best.
QUALITATIVE_SCALE: dict[str, int] = {grade.word: int(grade) for grade in Grade}

# The characteristics c_i shared by R0, R1 and R2 (Eq. 3-5), all "higher grade is better".
# Paper wording: Overall Computation Speed, Reference Tracking Speed, Reference Tracking Error,
# Inertia Compensation, Disturbance (Perturbance) Rejection.
CHARACTERISTICS = (
    "computation_speed",
    "tracking_speed",
    "tracking_error",
    "inertia_compensation",
    "disturbance_rejection",
)

GRADE_MIN = float(Grade.VERY_POOR)
GRADE_MAX = float(Grade.VERY_GOOD)

# Joint (section) domain X of every characteristic: the whole grade scale.
JOINT_DOMAIN = (GRADE_MIN, GRADE_MAX)

# The optimal point of X0 gets K = 1/2, the value the textbook K has at the midpoint of X0.
_K_AT_OPTIMUM = 0.5


def grade_from_word(word: str) -> int:
    """Grade number of a qualitative value. Case, spaces and underscores are ignored.

    ``"Very Good"``, ``"very good"``, ``"VERY_GOOD"`` and ``"verygood"`` all give 5.
    """
    if not isinstance(word, str):
        raise ValueError(f"qualitative value must be a string, got {word!r}")
    key = "".join(word.lower().replace("_", " ").split())
    for name, number in QUALITATIVE_SCALE.items():
        if "".join(name.lower().split()) == key:
            return number
    raise ValueError(f"unknown qualitative value {word!r}; allowed: {list(QUALITATIVE_SCALE)}")


def _word_from_grade(value: float) -> str:
    """Nearest scale word; an exact half (e.g. 3.5) goes to the lower word."""
    nearest = min(Grade, key=lambda grade: (abs(value - grade), grade))
    return nearest.word


def _checked_interval(interval: tuple[float, float], name: str) -> tuple[float, float]:
    try:
        low, high = (float(bound) for bound in interval)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a pair of numbers (a, b), got {interval!r}") from None
    if not (math.isfinite(low) and math.isfinite(high)):
        raise ValueError(f"{name} must be finite, got {interval!r}")
    if low > high:
        raise ValueError(f"{name} = <{low}, {high}> must have a <= b")
    return low, high


def extension_distance(x: float, interval: tuple[float, float]) -> float:
    """Extension distance rho(x, X0) of a point from an interval X0 = <a, b>.

        rho(x, X0) = |x - (a + b)/2| - (b - a)/2

    It is negative inside X0, zero on its boundary and positive outside. Outside X0 it is the
    ordinary distance to the nearer endpoint.
    """
    low, high = _checked_interval(interval, "interval")
    x = float(x)
    if not math.isfinite(x):
        raise ValueError(f"x must be finite, got {x!r}")
    return abs(x - 0.5 * (low + high)) - 0.5 * (high - low)


def dependent_function(
    x: float,
    classical_domain: tuple[float, float],
    joint_domain: tuple[float, float] = JOINT_DOMAIN,
    optimal_point: float | None = None,
) -> float:
    """Elementary dependent function K(x) of x with X0 = <a, b> nested in X = <c, d>.

    Outside X0 (Cai Wen's formula)::

        K(x) = rho(x, X0) / (rho(x, X) - rho(x, X0))    if rho(x, X) != rho(x, X0)
        K(x) = -rho(x, X0) - 1                          if rho(x, X) == rho(x, X0)

    The second line covers a point beyond an endpoint that X shares with X0. Inside X0, with
    the optimal point x0 in X0 (the midpoint (a + b)/2 unless given)::

        K(x) = (1/2) (x - a) / (x0 - a)    for a <= x <= x0
        K(x) = (1/2) (b - x) / (b - x0)    for x0 < x <= b

    With x0 at the midpoint this equals the textbook K(x) = -rho(x, X0) / |X0|, |X0| = b - a.
    K(x0) = 1/2, including the degenerate X0 = <a, a>.

    Meaning: K > 0 means x meets the requirement, K = 0 means x is on the boundary of X0 (other
    than at x0), -1 < K < 0 means x is in X but outside X0 (it could be brought into X0), and
    K <= -1 means x is outside X. K = -1 on an endpoint of X that is not also an endpoint of X0
    (an endpoint that X0 shares belongs to X0).

    Args:
        x: the value (a grade on the 1..5 scale in this module).
        classical_domain: X0 = <a, b>, the values that meet the requirement.
        joint_domain: X = <c, d> with c <= a <= b <= d, the values that could be brought into
            X0.
        optimal_point: x0, the best value in X0; ``None`` means the midpoint (textbook K).

    Raises:
        ValueError: non-finite x, an interval with a > b, X0 not inside X, or x0 not in X0.
    """
    low, high = _checked_interval(classical_domain, "classical_domain")
    joint_low, joint_high = _checked_interval(joint_domain, "joint_domain")
    if not (joint_low <= low and high <= joint_high):
        raise ValueError(
            f"classical_domain <{low}, {high}> must lie inside joint_domain "
            f"<{joint_low}, {joint_high}>"
        )
    x = float(x)
    if not math.isfinite(x):
        raise ValueError(f"x must be finite, got {x!r}")
    optimum = 0.5 * (low + high) if optimal_point is None else float(optimal_point)
    if not (low <= optimum <= high):  # also rejects NaN
        raise ValueError(
            f"optimal_point {optimal_point!r} must lie in classical_domain <{low}, {high}>"
        )

    if low <= x <= high:
        if x <= optimum:
            return _K_AT_OPTIMUM if optimum == low else _K_AT_OPTIMUM * (x - low) / (optimum - low)
        return _K_AT_OPTIMUM * (high - x) / (high - optimum)

    rho_classical = extension_distance(x, (low, high))
    rho_joint = extension_distance(x, (joint_low, joint_high))
    if rho_joint == rho_classical:
        return -rho_classical - 1.0
    return rho_classical / (rho_joint - rho_classical)


def _checked_characteristics(keys: Iterable[str], what: str) -> None:
    keys = list(keys)
    unknown = [key for key in keys if key not in CHARACTERISTICS]
    if unknown:
        raise ValueError(
            f"{what}: unknown characteristic(s) {unknown}; allowed: {list(CHARACTERISTICS)}"
        )
    missing = [key for key in CHARACTERISTICS if key not in keys]
    if missing:
        raise ValueError(
            f"{what}: missing characteristic(s) {missing}; all of "
            f"{list(CHARACTERISTICS)} are needed"
        )


@dataclass(frozen=True)
class MatterElement:
    """Multi-dimensional matter element R = (O, C, V) of extension theory (paper Eq. 2).

    Attributes:
        obj: the object O, e.g. ``"Kinematic control"``.
        values: characteristic c_i -> value v_i as a grade in [1, 5] (5 = "Very Good"); every
            name of :data:`CHARACTERISTICS` is needed. Stored as a new dict of floats in
            :data:`CHARACTERISTICS` order.
        control_type: the control law behind the object, e.g. ``"PID control"``.
    """

    obj: str
    values: Mapping[str, float]
    control_type: str = ""

    def __post_init__(self) -> None:
        if not isinstance(self.obj, str) or not self.obj:
            raise ValueError(f"MatterElement.obj must be a non-empty string, got {self.obj!r}")
        if not isinstance(self.values, Mapping):
            raise ValueError(
                f"MatterElement {self.obj!r}: values must be a mapping characteristic -> grade, "
                f"got {type(self.values).__name__}"
            )
        _checked_characteristics(self.values, f"MatterElement {self.obj!r}")
        grades = {}
        for name in CHARACTERISTICS:
            raw = self.values[name]
            if isinstance(raw, str) or isinstance(raw, bool):
                raise ValueError(
                    f"MatterElement {self.obj!r}: {name} must be a grade number, got {raw!r} "
                    f"(use MatterElement.from_qualitative for words)"
                )
            try:
                grade = float(raw)
            except (TypeError, ValueError):
                raise ValueError(
                    f"MatterElement {self.obj!r}: {name} must be a number, got {raw!r}"
                ) from None
            if not (math.isfinite(grade) and GRADE_MIN <= grade <= GRADE_MAX):
                raise ValueError(
                    f"MatterElement {self.obj!r}: {name} = {raw!r} must be a finite grade in "
                    f"[{GRADE_MIN:g}, {GRADE_MAX:g}]"
                )
            grades[name] = grade
        object.__setattr__(self, "values", grades)

    @classmethod
    def from_qualitative(cls, obj: str, *, control_type: str = "", **values: str) -> MatterElement:
        """Build a matter element from the paper's words, e.g. ``tracking_error="Very Good"``."""
        return cls(
            obj=obj,
            values={name: grade_from_word(word) for name, word in values.items()},
            control_type=control_type,
        )

    def qualitative(self) -> dict[str, str]:
        """The nearest scale word for each characteristic (an exact half goes to the lower one)."""
        return {name: _word_from_grade(grade) for name, grade in self.values.items()}


# Eq. 3: the hybrid position/force control to be decomposed.
R0 = MatterElement.from_qualitative(
    "Hybrid control",
    control_type="Hybrid position/force control",
    computation_speed="Good",
    tracking_speed="Very Good",
    tracking_error="Very Good",
    inertia_compensation="Good",
    disturbance_rejection="Good",
)
# Eq. 4: kinematic control with a PID regulator.
R1 = MatterElement.from_qualitative(
    "Kinematic control",
    control_type="PID control",
    computation_speed="Very Good",
    tracking_speed="Very Good",
    tracking_error="Good",
    inertia_compensation="Very Poor",
    disturbance_rejection="Poor",
)
# Eq. 5: dynamic control with PID sliding-mode control.
R2 = MatterElement.from_qualitative(
    "Dynamic control",
    control_type="PID sliding control",
    computation_speed="Average",
    tracking_speed="Good",
    tracking_error="Very Good",
    inertia_compensation="Very Good",
    disturbance_rejection="Very Good",
)


@dataclass(frozen=True)
class PhaseRequirement:
    """What a phase of the foot trajectory needs from a controller, as Extenics domains.

    Attributes:
        phase: name of the phase, e.g. ``"support"``.
        domains: characteristic -> classical domain X0 = (a, b) on the grade scale: the grades
            that meet the phase's need.
        weights: characteristic -> importance w_i >= 0; divided by their sum before use (see
            :attr:`normalised_weights`), so only the ratios matter.
        joint_domain: joint domain X = (c, d) shared by every characteristic; it must contain
            every classical domain.
        optimal_points: characteristic -> optimal point x0 inside its classical domain;
            ``None`` (the default) means the upper end b of each domain, because every
            characteristic is higher-is-better. Give the midpoints for the textbook K.
    """

    phase: str
    domains: Mapping[str, tuple[float, float]]
    weights: Mapping[str, float]
    joint_domain: tuple[float, float] = JOINT_DOMAIN
    optimal_points: Mapping[str, float] | None = field(default=None)

    def __post_init__(self) -> None:
        if not isinstance(self.phase, str) or not self.phase:
            raise ValueError(
                f"PhaseRequirement.phase must be a non-empty string, got {self.phase!r}"
            )
        what = f"PhaseRequirement {self.phase!r}"
        joint = _checked_interval(self.joint_domain, f"{what}: joint_domain")
        _checked_characteristics(self.domains, f"{what}: domains")
        _checked_characteristics(self.weights, f"{what}: weights")
        domains = {}
        for name in CHARACTERISTICS:
            low, high = _checked_interval(self.domains[name], f"{what}: domain of {name}")
            if not (joint[0] <= low and high <= joint[1]):
                raise ValueError(
                    f"{what}: domain of {name} <{low:g}, {high:g}> must lie inside the joint "
                    f"domain <{joint[0]:g}, {joint[1]:g}>"
                )
            domains[name] = (low, high)
        weights = {}
        for name in CHARACTERISTICS:
            weight = self.weights[name]
            try:
                weight = float(weight)
            except (TypeError, ValueError):
                raise ValueError(
                    f"{what}: weight of {name} must be a number, got {weight!r}"
                ) from None
            if not (math.isfinite(weight) and weight >= 0.0):
                raise ValueError(
                    f"{what}: weight of {name} must be finite and >= 0, got {weight!r}"
                )
            weights[name] = weight
        if sum(weights.values()) <= 0.0:
            raise ValueError(f"{what}: at least one weight must be > 0, got {weights}")
        optimal = {name: high for name, (_, high) in domains.items()}
        if self.optimal_points is not None:
            unknown = [key for key in self.optimal_points if key not in CHARACTERISTICS]
            if unknown:
                raise ValueError(
                    f"{what}: optimal_points has unknown characteristic(s) {unknown}; allowed: "
                    f"{list(CHARACTERISTICS)}"
                )
            for name, point in self.optimal_points.items():
                low, high = domains[name]
                point = float(point)
                if not (math.isfinite(point) and low <= point <= high):
                    raise ValueError(
                        f"{what}: optimal point of {name} = {point!r} must lie in its domain "
                        f"<{low:g}, {high:g}>"
                    )
                optimal[name] = point
        object.__setattr__(self, "joint_domain", joint)
        object.__setattr__(self, "domains", domains)
        object.__setattr__(self, "weights", weights)
        object.__setattr__(self, "optimal_points", optimal)

    @property
    def normalised_weights(self) -> dict[str, float]:
        """w_i / sum_j w_j, so the weights sum to 1."""
        total = sum(self.weights.values())
        return {name: weight / total for name, weight in self.weights.items()}


# Support phase (paper Sec. 3): "When a robot foot has the role of support ..., precise control
# is needed that considers the weight and inertia of the robot, so the robot's position does not
# oscillate on the vertical axis during the support phase. Additionally, the joints of a robot
# leg must complete or partially support the overall robot weight". And R2 was chosen because
# "its properties provided better precision in tracking the position reference and considered
# the robot's inertia to compensate for the robot's weight and inertial motion forces".
# -> precision, inertia compensation and rejection of load disturbances must be at least "Good"
#    and carry most of the weight. Speed should not be "Very Poor", but it matters little.
SUPPORT_REQUIREMENT = PhaseRequirement(
    phase="support",
    domains={
        "computation_speed": (2.0, 5.0),
        "tracking_speed": (2.0, 5.0),
        "tracking_error": (4.0, 5.0),
        "inertia_compensation": (4.0, 5.0),
        "disturbance_rejection": (4.0, 5.0),
    },
    weights={
        "computation_speed": 0.05,
        "tracking_speed": 0.10,
        "tracking_error": 0.30,
        "inertia_compensation": 0.30,
        "disturbance_rejection": 0.25,
    },
)

# Swing phase (paper Sec. 3): a step "for which the positioning is not required to be precise
# but must be fast and smooth. During the second motion phase, the leg joints support only their
# leg weight"; "High positioning precision was not required for the advancing movement, only a
# faster speed to position the foot as quickly as possible on the next support point"; the
# kinematic controller is "much more efficient in computational requirements, performing fewer
# mathematical operations".
# -> computation speed at least "Good", tracking speed at least halfway between "Good" and
#    "Very Good". Tracking error only has to be better than "Very Poor". Inertia compensation and
#    disturbance rejection may be anything, since there is no load to carry. Speed carries most
#    of the weight. The weights on precision, inertia and disturbance (0.1 each) are too small
#    for a robust but slow controller to win the swing phase. Speed is weighted 0.35 + 0.35, so
#    a controller with "Very Poor" computation speed loses the swing phase even when it is
#    fastest at tracking.
SWING_REQUIREMENT = PhaseRequirement(
    phase="swing",
    domains={
        "computation_speed": (4.0, 5.0),
        "tracking_speed": (4.5, 5.0),
        "tracking_error": (2.0, 5.0),
        "inertia_compensation": (1.0, 5.0),
        "disturbance_rejection": (1.0, 5.0),
    },
    weights={
        "computation_speed": 0.35,
        "tracking_speed": 0.35,
        "tracking_error": 0.10,
        "inertia_compensation": 0.10,
        "disturbance_rejection": 0.10,
    },
)


def characteristic_degrees(
    element: MatterElement, requirement: PhaseRequirement
) -> dict[str, float]:
    """Dependent degree K_i(v_i) of each characteristic of ``element`` for ``requirement``.

    K_i is :func:`dependent_function` with the classical domain, joint domain and optimal point
    of characteristic i in ``requirement``.
    """
    optimal = requirement.optimal_points
    assert optimal is not None  # PhaseRequirement.__post_init__ fills it in
    return {
        name: dependent_function(
            element.values[name],
            requirement.domains[name],
            requirement.joint_domain,
            optimal[name],
        )
        for name in CHARACTERISTICS
    }


def correlation_degree(element: MatterElement, requirement: PhaseRequirement) -> float:
    """Comprehensive dependent (correlation) degree of a matter element with a requirement.

        K(R) = sum_i w_i K_i(v_i),    sum_i w_i = 1

    Here v_i is the grade of characteristic i, K_i is its dependent function (see
    :func:`characteristic_degrees`) and w_i are the normalised weights. K(R) > 0 means R meets
    the phase's requirement on the whole. A larger value is a better fit.
    """
    weights = requirement.normalised_weights
    degrees = characteristic_degrees(element, requirement)
    return math.fsum(weights[name] * degrees[name] for name in CHARACTERISTICS)


def correlation_table(
    elements: Iterable[MatterElement], requirement: PhaseRequirement
) -> dict[str, float]:
    """obj -> :func:`correlation_degree` for each element, in the order given."""
    table: dict[str, float] = {}
    for element in elements:
        if element.obj in table:
            raise ValueError(f"two matter elements share the object name {element.obj!r}")
        table[element.obj] = correlation_degree(element, requirement)
    return table


@dataclass(frozen=True)
class ExtenicsDecision:
    """Result of :func:`decide`: which matter element controls each phase, and why.

    Attributes:
        choice: phase -> object name of the chosen candidate, e.g.
            ``{"support": "Dynamic control", "swing": "Kinematic control"}``.
        degrees: phase -> (object name -> comprehensive dependent degree K(R)), candidates in
            the order they were given.
    """

    choice: dict[str, str]
    degrees: dict[str, dict[str, float]]

    def margin(self, phase: str) -> float:
        """K of the chosen candidate minus the best K among the others (inf if it is alone)."""
        if phase not in self.degrees:
            raise ValueError(f"unknown phase {phase!r}; decided phases: {list(self.degrees)}")
        row = self.degrees[phase]
        chosen = self.choice[phase]
        others = [degree for obj, degree in row.items() if obj != chosen]
        return row[chosen] - max(others) if others else math.inf

    def format_table(self) -> str:
        """Plain-text table: phases as rows, candidates as columns, the choice marked ``*``."""
        candidates = list(next(iter(self.degrees.values())))
        phase_width = max(len("phase"), *(len(phase) for phase in self.degrees))
        widths = [max(len(obj), 9) for obj in candidates]
        header = "  ".join(
            ["phase".ljust(phase_width)]
            + [obj.rjust(width) for obj, width in zip(candidates, widths, strict=True)]
        )
        lines = [header]
        for phase, row in self.degrees.items():
            cells = []
            for obj, width in zip(candidates, widths, strict=True):
                mark = "*" if self.choice[phase] == obj else " "
                cells.append(f"{row[obj]:+.3f}{mark}".rjust(width))
            lines.append("  ".join([phase.ljust(phase_width), *cells]).rstrip())
        lines.append("K(R) = sum_i w_i K_i(v_i); * = chosen (largest K)")
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.format_table()


def decide(
    requirements: Iterable[PhaseRequirement] = (SUPPORT_REQUIREMENT, SWING_REQUIREMENT),
    candidates: Iterable[MatterElement] = (R1, R2),
) -> ExtenicsDecision:
    """Offline Extenics decision: for each phase, the candidate with the largest K(R).

    For each requirement, K(R) (see :func:`correlation_degree`) is computed for every
    candidate, and the phase goes to argmax_R K(R). On a tie (equal floats) the candidate
    listed first wins. With the defaults this gives the paper's choice: R2 (dynamic control)
    for the support phase and R1 (kinematic control) for the swing phase.

    Raises:
        ValueError: no requirement or no candidate, two requirements with the same phase, or two
            candidates with the same object name.
    """
    requirements = tuple(requirements)
    candidates = tuple(candidates)
    if not requirements:
        raise ValueError("decide needs at least one PhaseRequirement")
    if not candidates:
        raise ValueError("decide needs at least one candidate MatterElement")
    choice: dict[str, str] = {}
    degrees: dict[str, dict[str, float]] = {}
    for requirement in requirements:
        if requirement.phase in degrees:
            raise ValueError(f"two requirements share the phase name {requirement.phase!r}")
        row = correlation_table(candidates, requirement)
        best_obj = candidates[0].obj
        for obj, degree in row.items():
            if degree > row[best_obj]:  # strict: ties keep the earlier candidate
                best_obj = obj
        degrees[requirement.phase] = row
        choice[requirement.phase] = best_obj
    return ExtenicsDecision(choice=choice, degrees=degrees)


def grade_from_measurement(value: float, best: float, worst: float) -> float:
    """Grade in [1, 5] of a measured quantity, interpolated linearly in log(value).

        g = 1 + 4 (ln value - ln worst) / (ln best - ln worst),  clipped to [1, 5]

    so ``best`` gives 5, ``worst`` gives 1 and their geometric mean sqrt(best * worst) gives 3.
    This works for lower-is-better quantities (best < worst, e.g. an error in mm) and for
    higher-is-better ones (best > worst). A log scale is used because the errors and times
    being graded span orders of magnitude.

    Raises:
        ValueError: a value, best or worst that is not finite and > 0, or best == worst.
    """
    numbers = {}
    for name, raw in (("value", value), ("best", best), ("worst", worst)):
        try:
            number = float(raw)
        except (TypeError, ValueError):
            raise ValueError(
                f"grade_from_measurement: {name} must be a number, got {raw!r}"
            ) from None
        if not (math.isfinite(number) and number > 0.0):
            raise ValueError(
                f"grade_from_measurement: {name} must be finite and > 0 (log scale), got {raw!r}"
            )
        numbers[name] = number
    value, best, worst = numbers["value"], numbers["best"], numbers["worst"]
    if best == worst:
        raise ValueError(f"grade_from_measurement: best and worst must differ, both are {best!r}")
    fraction = (math.log(value) - math.log(worst)) / (math.log(best) - math.log(worst))
    grade = GRADE_MIN + (GRADE_MAX - GRADE_MIN) * fraction
    return min(max(grade, GRADE_MIN), GRADE_MAX)


# Measured quantity -> characteristic it grades. All are lower-is-better.
MEASUREMENT_KEYS: dict[str, str] = {
    "computation_time_us": "computation_speed",  # µs of compute per control tick
    "tracking_time_s": "tracking_speed",  # s to converge to a target
    "tracking_error_mm": "tracking_error",  # mean foot position error, mm
    "payload_error_mm": "inertia_compensation",  # mean foot error with a payload, mm
    "push_error_mm": "disturbance_rejection",  # mean foot error under pushes, mm
}

# Default (best -> grade 5, worst -> grade 1) of each measured quantity. A fixed table, so grades
# are absolute. computation_time_us: 1 µs is a compiled PID; 1000 µs is the whole budget of a
# 1 kHz control tick. tracking_time_s: 0.05 s is a few control periods; 2 s is longer than a
# step. Errors: 0.1 mm is at the limit of what the simulation resolves; 50 mm is about a step
# height, so the foot misses its target.
MEASUREMENT_RANGES: dict[str, tuple[float, float]] = {
    "computation_time_us": (1.0, 1000.0),
    "tracking_time_s": (0.05, 2.0),
    "tracking_error_mm": (0.1, 50.0),
    "payload_error_mm": (0.1, 50.0),
    "push_error_mm": (0.1, 50.0),
}

# Candidate name -> (object, control type) of the paper's matter element for that law.
DEFAULT_OBJECTS: dict[str, tuple[str, str]] = {
    "kinematic": (R1.obj, R1.control_type),
    "dynamic": (R2.obj, R2.control_type),
}


def matter_elements_from_measurements(
    measurements: Mapping[str, Mapping[str, float]],
    ranges: Mapping[str, tuple[float, float]] | None = None,
    objects: Mapping[str, str] | None = None,
) -> dict[str, MatterElement]:
    """Rebuild matter elements from measured controller performance (paper: "reiterated").

    Each measured quantity q of :data:`MEASUREMENT_KEYS` becomes the grade of its characteristic
    through :func:`grade_from_measurement` with the (best, worst) range of q.

    Args:
        measurements: candidate name (e.g. ``"kinematic"``, ``"dynamic"``) -> raw measurements,
            with exactly the keys ``computation_time_us``, ``tracking_time_s``,
            ``tracking_error_mm``, ``payload_error_mm`` and ``push_error_mm``.
        ranges: (best, worst) per raw key. These override :data:`MEASUREMENT_RANGES` key by key;
            ``None`` keeps the default table.
        objects: candidate name -> object name of its matter element. Without an entry,
            ``"kinematic"`` and ``"dynamic"`` get the names and control types of R1 and R2
            ("Kinematic control", "Dynamic control"), and any other candidate keeps its own name.

    Returns:
        candidate name -> :class:`MatterElement`, in the order of ``measurements``.

    Raises:
        ValueError: no candidates, missing or unknown measurement keys (they are named), an
            unknown key in ``ranges``, or a value that cannot be graded.
    """
    if not measurements:
        raise ValueError("matter_elements_from_measurements needs at least one candidate")
    ranges = dict(ranges or {})
    unknown_ranges = [key for key in ranges if key not in MEASUREMENT_KEYS]
    if unknown_ranges:
        raise ValueError(
            f"ranges has unknown key(s) {unknown_ranges}; allowed: {list(MEASUREMENT_KEYS)}"
        )
    table = {**MEASUREMENT_RANGES, **ranges}
    objects = dict(objects or {})
    elements: dict[str, MatterElement] = {}
    for candidate, measured in measurements.items():
        missing = [key for key in MEASUREMENT_KEYS if key not in measured]
        if missing:
            raise ValueError(
                f"measurements of {candidate!r} miss key(s) {missing}; needed: "
                f"{list(MEASUREMENT_KEYS)}"
            )
        unknown = [key for key in measured if key not in MEASUREMENT_KEYS]
        if unknown:
            raise ValueError(
                f"measurements of {candidate!r} have unknown key(s) {unknown}; allowed: "
                f"{list(MEASUREMENT_KEYS)}"
            )
        values = {}
        for key, characteristic in MEASUREMENT_KEYS.items():
            best, worst = table[key]
            try:
                values[characteristic] = grade_from_measurement(measured[key], best, worst)
            except ValueError as error:
                raise ValueError(f"{candidate!r}, {key}: {error}") from None
        default_obj, control_type = DEFAULT_OBJECTS.get(candidate, (candidate, ""))
        elements[candidate] = MatterElement(
            obj=objects.get(candidate, default_obj), values=values, control_type=control_type
        )
    return elements
