"""Combination of the two foot sensors' beliefs over the frame {D, C} (DSmT, paper Sec. 4).

The frame of the switching decision is Theta = {D, C}: D is "use the dynamic control law" (the
foot supports the robot), C is "use the kinematic control law" (the foot swings). Each source
(the foot force sensor m1 and the foot proximity sensor m2) gives a basic belief assignment over
(D, C, D u C), where D u C is the source's indeterminacy. This module fuses two such assignments
into a :class:`FusedBelief` over (D, C, D u C, D n C), where D n C is the contradiction between
the sources:

* ``"dsm_classic"``: the DSm classic rule on the free DSm model (the paper's Eq. 6-7); D n C is a
  focal element of its own and takes the whole conflict. With the paper's Table 2 it gives
  Table 3 exactly.
* ``"pcr5"``: the Proportional Conflict Redistribution rule no. 5 (Smarandache-Dezert) on the
  Shafer model: each partial conflict goes back to the two sets that caused it.
* ``"dempster"``: Dempster's rule on the Shafer model: the conflict is dropped and the rest
  renormalised; undefined under total conflict.

Scalar Python floats and plain formulas on purpose: this is the reference the compiled (numba)
version is checked against. Reference values: Table 2 (the sensors' masses) and Table 3 (their
DSm classic fusion, m(D) = 0.5575, m(C) = 0.085, m(D u C) = 0.0025, m(D n C) = 0.355) of Gal,
Ciocirlan, Vladareanu, "The Hybrid Position/Force Walking Robot Control Using Extenics Theory and
Neutrosophic Logic Decision", Sensors 22(10):3663, 2022 (tests/test_dsmt.py checks them).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

__all__ = [
    "FORCE_SENSOR_MASSES",
    "PROXIMITY_SENSOR_MASSES",
    "RULES",
    "FusedBelief",
    "combine",
    "dempster_rule",
    "dsm_classic_rule",
    "pcr5_rule",
    "validated_masses",
]

# Table 2 of the paper ("Observer experimental data"): masses (D, C, D u C) of each source when
# the foot is clearly in contact with the ground.
FORCE_SENSOR_MASSES = (0.75, 0.2, 0.05)  # m1, foot force sensor (Table 2)
PROXIMITY_SENSOR_MASSES = (0.65, 0.3, 0.05)  # m2, foot proximity sensor (Table 2)

RULES = ("dsm_classic", "pcr5", "dempster")

# Allowed deviation of a source's total mass from 1: loose enough for masses computed in floats
# (sensor_belief), tight enough to catch a mass that was typed or normalised wrongly.
MASS_SUM_TOLERANCE = 1e-9
# Below this distance of the conflict K from 1, Dempster's normalisation 1 / (1 - K) is undefined.
TOTAL_CONFLICT_TOLERANCE = 1e-12


@dataclass(frozen=True)
class FusedBelief:
    """Combined belief over the DSm hyper-power set of {D, C}; the four masses sum to 1.

    Attributes:
        dynamic: m(D), belief in the dynamic control law.
        kinematic: m(C), belief in the kinematic control law.
        uncertain: m(D u C), mass neither source could commit (indeterminacy).
        contradiction: m(D n C), the conflict between the sources; 0 for rules on the Shafer
            model (PCR5, Dempster), which do not keep D n C as a focal element.
    """

    dynamic: float
    kinematic: float
    uncertain: float
    contradiction: float

    def as_tuple(self) -> tuple[float, float, float, float]:
        """(m(D), m(C), m(D u C), m(D n C))."""
        return (self.dynamic, self.kinematic, self.uncertain, self.contradiction)


def validated_masses(masses: Sequence[float], source: str = "masses") -> tuple[float, float, float]:
    """Check one source's basic belief assignment (m(D), m(C), m(D u C)) and return it as floats.

    Allowed: exactly three finite, non-negative numbers with |sum - 1| <= 1e-9. ``source`` names
    the assignment in the error message (e.g. ``"m1"``).
    """
    try:
        count = len(masses)
    except TypeError:
        raise ValueError(
            f"{source} must be a sequence (m(D), m(C), m(D u C)) of 3 floats, got {masses!r}"
        ) from None
    if count != 3:
        raise ValueError(
            f"{source} must have exactly 3 masses (m(D), m(C), m(D u C)), got {count}: {masses!r}"
        )
    try:
        values = tuple(float(v) for v in masses)
    except (TypeError, ValueError):
        raise ValueError(f"{source} must contain numbers, got {masses!r}") from None
    if not all(math.isfinite(v) for v in values):
        raise ValueError(f"{source} must be finite (no NaN or inf), got {values}")
    if any(v < 0.0 for v in values):
        raise ValueError(f"{source} must be non-negative, got {values}")
    total = math.fsum(values)
    if abs(total - 1.0) > MASS_SUM_TOLERANCE:
        raise ValueError(
            f"{source} must sum to 1 (within {MASS_SUM_TOLERANCE:g}), got sum {total!r} "
            f"for {values}"
        )
    dynamic, kinematic, uncertain = values
    return dynamic, kinematic, uncertain


def _conjunctive_masses(
    m1: tuple[float, float, float], m2: tuple[float, float, float]
) -> tuple[float, float, float, float]:
    """Conjunctive consensus (D, C, D u C, D n C) of two validated sources (Eq. 6-7)."""
    d1, c1, u1 = m1
    d2, c2, u2 = m2
    dynamic = d1 * d2 + d1 * u2 + u1 * d2
    kinematic = c1 * c2 + c1 * u2 + u1 * c2
    uncertain = u1 * u2
    contradiction = d1 * c2 + c1 * d2
    return dynamic, kinematic, uncertain, contradiction


def dsm_classic_rule(m1: Sequence[float], m2: Sequence[float]) -> FusedBelief:
    """DSm classic rule of combination on the free DSm model (paper Eq. 6-7).

    ``m(X) = sum over A n B = X of m1(A) m2(B)`` over the hyper-power set, which for {D, C} is::

        m(D)     = m1(D) m2(D) + m1(D) m2(D u C) + m1(D u C) m2(D)
        m(C)     = m1(C) m2(C) + m1(C) m2(D u C) + m1(D u C) m2(C)
        m(D u C) = m1(D u C) m2(D u C)
        m(D n C) = m1(D) m2(C) + m1(C) m2(D)

    Table 2 -> Table 3: (0.5575, 0.085, 0.0025, 0.355).
    """
    m1 = validated_masses(m1, "m1")
    m2 = validated_masses(m2, "m2")
    return FusedBelief(*_conjunctive_masses(m1, m2))


def pcr5_rule(m1: Sequence[float], m2: Sequence[float]) -> FusedBelief:
    """PCR5 rule (Smarandache-Dezert) for two sources on the Shafer model (D n C = empty).

    Start from the conjunctive masses of :func:`dsm_classic_rule` for D, C and D u C, then give
    each partial conflict m1(X) m2(Y) (X n Y = empty; here (X, Y) = (D, C) and (C, D)) back to X
    and Y in proportion to m1(X) and m2(Y)::

        X gets m1(X)^2 m2(Y) / (m1(X) + m2(Y))
        Y gets m2(Y)^2 m1(X) / (m1(X) + m2(Y))

    (a term with m1(X) + m2(Y) = 0 has no conflict to give and is skipped). So::

        m(D) = m1(D) m2(D) + m1(D) m2(D u C) + m1(D u C) m2(D)
               + m1(D)^2 m2(C) / (m1(D) + m2(C)) + m2(D)^2 m1(C) / (m1(C) + m2(D))
        m(C) = m1(C) m2(C) + m1(C) m2(D u C) + m1(D u C) m2(C)
               + m2(C)^2 m1(D) / (m1(D) + m2(C)) + m1(C)^2 m2(D) / (m1(C) + m2(D))
        m(D u C) = m1(D u C) m2(D u C),   m(D n C) = 0

    Table 2 -> (38919/47600, 4281/23800, 1/400, 0). For two sources PCR5 equals PCR6.
    """
    d1, c1, u1 = validated_masses(m1, "m1")
    d2, c2, u2 = validated_masses(m2, "m2")
    dynamic, kinematic, uncertain, _ = _conjunctive_masses((d1, c1, u1), (d2, c2, u2))
    # Partial conflict m1(D) m2(C): the force-side D and the proximity-side C.
    if d1 + c2 > 0.0:
        dynamic += d1 * d1 * c2 / (d1 + c2)
        kinematic += c2 * c2 * d1 / (d1 + c2)
    # Partial conflict m1(C) m2(D).
    if c1 + d2 > 0.0:
        kinematic += c1 * c1 * d2 / (c1 + d2)
        dynamic += d2 * d2 * c1 / (c1 + d2)
    return FusedBelief(dynamic, kinematic, uncertain, 0.0)


def dempster_rule(m1: Sequence[float], m2: Sequence[float]) -> FusedBelief:
    """Dempster's rule on the Shafer model (D n C = empty): drop the conflict, renormalise.

    With the conflict ``K = m1(D) m2(C) + m1(C) m2(D)``::

        m(D)     = [m1(D) m2(D) + m1(D) m2(D u C) + m1(D u C) m2(D)] / (1 - K)
        m(C)     = [m1(C) m2(C) + m1(C) m2(D u C) + m1(D u C) m2(C)] / (1 - K)
        m(D u C) = m1(D u C) m2(D u C) / (1 - K),   m(D n C) = 0

    Table 2 (K = 0.355) -> (223/258, 17/129, 1/258, 0). Raises ValueError under total conflict
    (|1 - K| <= 1e-12), where the rule is undefined.
    """
    m1 = validated_masses(m1, "m1")
    m2 = validated_masses(m2, "m2")
    dynamic, kinematic, uncertain, conflict = _conjunctive_masses(m1, m2)
    if abs(1.0 - conflict) <= TOTAL_CONFLICT_TOLERANCE:
        raise ValueError(
            f"Dempster's rule is undefined under total conflict (K = {conflict!r} for m1 = {m1}, "
            f"m2 = {m2}); use rule='dsm_classic' or rule='pcr5', which are defined there"
        )
    normaliser = 1.0 - conflict
    return FusedBelief(dynamic / normaliser, kinematic / normaliser, uncertain / normaliser, 0.0)


_RULE_FUNCTIONS: dict[str, Callable[[Sequence[float], Sequence[float]], FusedBelief]] = {
    "dsm_classic": dsm_classic_rule,
    "pcr5": pcr5_rule,
    "dempster": dempster_rule,
}


def combine(m1: Sequence[float], m2: Sequence[float], rule: str = "dsm_classic") -> FusedBelief:
    """Fuse two sources' masses (m(D), m(C), m(D u C)) with ``rule``, one of :data:`RULES`.

    ``"dsm_classic"`` -> :func:`dsm_classic_rule` (paper Eq. 6-7), ``"pcr5"`` ->
    :func:`pcr5_rule`, ``"dempster"`` -> :func:`dempster_rule`; see those for the equations.
    """
    try:
        rule_function = _RULE_FUNCTIONS[rule]
    except (KeyError, TypeError):
        raise ValueError(
            f"unknown combination rule {rule!r}; allowed rules: {', '.join(RULES)}"
        ) from None
    return rule_function(m1, m2)
