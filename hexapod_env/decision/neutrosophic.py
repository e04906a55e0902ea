"""Online switching between the kinematic and dynamic control laws (paper Sec. 4, Tables 2-4).

Two observers watch each foot: the foot force sensor (source m1) and the foot proximity sensor
(source m2). This module turns each reading into a basic belief assignment over
(D, C, D u C), fuses the two with a rule of :mod:`hexapod_env.decision.dsmt`, and decides which
control law runs (Table 4): D (dynamic, foot in support) or C (kinematic, foot in swing).

Reading -> belief (our reading of Fig. 3 and Table 2). The figures are not in the text we have;
the text says each sensor "divided the measurement interval" with a threshold X and a band alpha,
that Table 2 gives each sensor's masses, and that "the rate was reversed for the kinematic
control and was the same for the uncertain interval". We implement:

* ``u = clip((x - (X - alpha)) / (2 alpha), 0, 1)`` when a reading above X means contact (force),
  ``u = 1 - clip(...)`` when a reading below X means contact (proximity: the foot-ground gap);
  so u = 1 deep on the contact side, u = 0 deep on the no-contact side, u = 1/2 at x = X.
* Base masses, Table 2 ``(p_D, p_C, p_U)`` on the contact side and its reversal on the other:
  ``b_D = u p_D + (1 - u) p_C``, ``b_C = u p_C + (1 - u) p_D``, ``b_U = p_U``.
* Indeterminacy ``i = 1 - |2u - 1|`` (1 at the threshold, 0 outside the band), which moves the
  committed mass to D u C: ``m_D = (1 - i) b_D``, ``m_C = (1 - i) b_C``,
  ``m_U = b_U + i (b_D + b_C)``.

So outside the band [X - alpha, X + alpha] the masses are exactly Table 2 (or its reversal),
at x = X the sensor is fully uncertain (0, 0, 1), and the masses are continuous in x. A NaN
reading (a failed or missing sensor) gives no evidence: (0, 0, 1).

Note that m_D alone is not monotone in x: on the no-contact side it falls from p_C to 0 at the
threshold (the reversed Table 2 rate gives D some mass even far from contact, and the band takes
it into D u C) and then rises to p_D. The net evidence ``m_D - m_C = |2u - 1| (2u - 1)(p_D - p_C)``
is monotone, and so is m_D on the contact side of the threshold.

Decision (Table 4 and the text of Sec. 4): see :func:`decide`.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import numpy as np

from hexapod_env.decision.dsmt import (
    FORCE_SENSOR_MASSES,
    PROXIMITY_SENSOR_MASSES,
    RULES,
    FusedBelief,
    combine,
    validated_masses,
)

__all__ = [
    "FIXED_MOUNT_FORCE_PROFILE",
    "FORCE_PROFILE",
    "PROXIMITY_PROFILE",
    "Law",
    "SensorBeliefProfile",
    "SwitchingLogic",
    "decide",
    "sensor_belief",
]

# The contradiction timer is a float sum of dt's: 20 steps of 0.001 s add up to 0.02 only within
# a few ulps, so the delay counts as reached within this margin (s), far below any control step.
TIME_TOLERANCE = 1e-12


@dataclass(frozen=True)
class SensorBeliefProfile:
    """How one foot sensor's reading maps to masses (D, C, D u C); see the module docstring.

    Attributes:
        name: what the sensor is (used in error messages), e.g. ``"force"``.
        threshold: X, the reading at which the sensor cannot tell contact from no contact (the
            sensor's unit: N for force, m for proximity).
        band: alpha > 0, half-width of the uncertain band [X - alpha, X + alpha] (same unit).
        masses: (p_D, p_C, p_U), the Table 2 masses for a reading clearly on the contact side;
            they sum to 1 and p_D > p_C (contact is evidence for the dynamic law).
        contact_above: True if a reading above X means contact (force sensor), False if a
            reading below X means contact (proximity sensor: the foot-ground gap).
    """

    name: str
    threshold: float
    band: float
    masses: tuple[float, float, float]
    contact_above: bool

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f"SensorBeliefProfile.name must be a non-empty str, got {self.name!r}")
        label = f"SensorBeliefProfile {self.name!r}"
        if not math.isfinite(self.threshold):
            raise ValueError(f"{label}: threshold must be finite, got {self.threshold!r}")
        if not (math.isfinite(self.band) and self.band > 0.0):
            raise ValueError(f"{label}: band must be finite and > 0, got {self.band!r}")
        masses = validated_masses(self.masses, f"{label} masses")
        if not masses[0] > masses[1]:
            raise ValueError(
                f"{label}: masses (p_D, p_C, p_U) must have p_D > p_C (a reading on the contact "
                f"side is evidence for the dynamic law), got {masses}"
            )
        if not isinstance(self.contact_above, (bool, np.bool_)):
            raise ValueError(
                f"{label}: contact_above must be a bool (True: contact above the threshold, "
                f"False: contact below it), got {self.contact_above!r}"
            )
        object.__setattr__(self, "threshold", float(self.threshold))
        object.__setattr__(self, "band", float(self.band))
        object.__setattr__(self, "masses", masses)
        object.__setattr__(self, "contact_above", bool(self.contact_above))


# Foot force sensor, in N. The stance load of a foot is tens of newtons (a leg alone weighs
# 3.26 kg * 9.81 = 32 N and the 31.6 kg robot puts about 100 N on each foot of a tripod), while a
# swinging foot reads ~0 N plus noise. X = 5 N with alpha = 3 N: below 2 N is clearly no contact,
# above 8 N clearly contact, and the touch-down / lift-off transient falls in the band.
FORCE_PROFILE = SensorBeliefProfile(
    name="force", threshold=5.0, band=3.0, masses=FORCE_SENSOR_MASSES, contact_above=True
)
# Foot force sensor on the paper's fixed mount (Sec. 6), in N. The platform is welded, so the
# leg carries none of its weight: in support the position loop holds the foot on the ground with
# no load, and the touch sensor reads 0 N on two thirds of the support ticks (impacts of about
# 5 N on most others), which is what it reads in swing. No threshold separates two identical
# readings; with X = 5 N the 0 N ticks are Table 2's reversed "no contact" masses, which DSm
# classic fuses with the proximity sensor's "contact" into a contradiction, and the 5 N impacts
# are fully uncertain, so the fused masses flip between D n C and D every few ticks. X = 0 N
# with the same 3 N band reads an unloaded foot as uncertain (0 N: all mass on D u C), so the
# proximity sensor decides whether the foot is down, and any load above 3 N is clear contact.
# Table 2's masses and the fusion are unchanged; only the reading -> belief map (Fig. 3, our
# interpretation) moves.
FIXED_MOUNT_FORCE_PROFILE = SensorBeliefProfile(
    name="force", threshold=0.0, band=3.0, masses=FORCE_SENSOR_MASSES, contact_above=True
)
# Foot proximity sensor, in m: the gap between the foot and the ground. A swinging foot clears
# the ground by several cm; X = 1 cm with alpha = 6 mm: a gap below 4 mm is clearly contact
# (the reading of a foot on the ground, allowing for sensor offset and ground roughness), above
# 16 mm clearly swing.
PROXIMITY_PROFILE = SensorBeliefProfile(
    name="proximity",
    threshold=0.01,
    band=0.006,
    masses=PROXIMITY_SENSOR_MASSES,
    contact_above=False,
)


def sensor_belief(reading, profile: SensorBeliefProfile):
    """Masses (m_D, m_C, m_U) of one sensor reading x; a tuple for a scalar, shape (..., 3) else.

    With X = ``profile.threshold``, alpha = ``profile.band``, (p_D, p_C, p_U) = ``profile.masses``::

        u   = clip((x - (X - alpha)) / (2 alpha), 0, 1)   (1 - that if not contact_above)
        b_D = u p_D + (1 - u) p_C,   b_C = u p_C + (1 - u) p_D,   b_U = p_U
        i   = 1 - |2u - 1|
        m_D = (1 - i) b_D,   m_C = (1 - i) b_C,   m_U = b_U + i (b_D + b_C)

    ``u`` is computed as ``1/2 + (x - X) / (2 alpha)`` (the same value) so that x = X gives
    exactly (0, 0, 1). A NaN reading gives (0, 0, 1): a failed sensor gives no evidence.
    """
    x = np.asarray(reading, dtype=float)
    p_d, p_c, p_u = profile.masses
    towards_contact = np.clip(0.5 + (x - profile.threshold) / (2.0 * profile.band), 0.0, 1.0)
    u = towards_contact if profile.contact_above else 1.0 - towards_contact
    base_d = u * p_d + (1.0 - u) * p_c
    base_c = u * p_c + (1.0 - u) * p_d
    indeterminacy = 1.0 - np.abs(2.0 * u - 1.0)
    m_d = (1.0 - indeterminacy) * base_d
    m_c = (1.0 - indeterminacy) * base_c
    m_u = p_u + indeterminacy * (base_d + base_c)
    failed = np.isnan(x)
    masses = np.stack(
        [np.where(failed, 0.0, m_d), np.where(failed, 0.0, m_c), np.where(failed, 1.0, m_u)],
        axis=-1,
    )
    if x.ndim == 0:
        return (float(masses[0]), float(masses[1]), float(masses[2]))
    return masses


class Law(enum.IntEnum):
    """The control law that runs a leg: C (kinematic, swing) or D (dynamic, support)."""

    KINEMATIC = 0
    DYNAMIC = 1


def _as_law(value: Law | int, name: str) -> Law:
    try:
        return Law(value)
    except ValueError:
        allowed = ", ".join(f"Law.{law.name} ({law.value})" for law in Law)
        raise ValueError(f"{name} must be one of {allowed}, got {value!r}") from None


def _check_time(value: float, name: str) -> float:
    value = float(value)
    if not (math.isfinite(value) and value >= 0.0):
        raise ValueError(f"{name} must be finite and >= 0 (seconds), got {value!r}")
    return value


def decide(
    fused: FusedBelief,
    current: Law,
    contradiction_time: float,
    dt: float,
    stable_state: bool,
    contradiction_delay: float,
) -> tuple[Law, float]:
    """The switching decision of Table 4: returns (new law, updated contradiction timer in s).

    * ``stable_state`` (homing, or the foot reached one of its specific points): KINEMATIC,
      timer 0 (Sec. 4: the dynamic law's stationary points are not needed there).
    * Otherwise the largest of m(D), m(C), m(D u C), m(D n C) decides:

      - m(D) largest -> DYNAMIC; m(C) largest -> KINEMATIC;
      - m(D u C) largest (uncertainty) -> keep ``current``;
      - m(D n C) largest (contradiction) -> ``t = contradiction_time + dt``; DYNAMIC once
        ``t >= contradiction_delay - 1e-12`` (the contradiction held for the delay Δt; the margin
        absorbs float accumulation of dt), else keep ``current``.

      The timer is reset to 0 whenever m(D n C) is not the largest.

    Ties (exact equality of the largest masses) are deterministic: when the largest value is
    shared by two or more masses, no hypothesis stands out, so the law is kept (``current``)
    and the timer is reset to 0, as in the uncertain case.
    """
    current = _as_law(current, "current")
    contradiction_time = _check_time(contradiction_time, "contradiction_time")
    dt = _check_time(dt, "dt")
    contradiction_delay = _check_time(contradiction_delay, "contradiction_delay")
    if stable_state:
        return Law.KINEMATIC, 0.0
    masses = {
        "dynamic": fused.dynamic,
        "kinematic": fused.kinematic,
        "uncertain": fused.uncertain,
        "contradiction": fused.contradiction,
    }
    largest = max(masses.values())
    winners = [name for name, mass in masses.items() if mass == largest]
    if len(winners) != 1:
        return current, 0.0
    winner = winners[0]
    if winner == "dynamic":
        return Law.DYNAMIC, 0.0
    if winner == "kinematic":
        return Law.KINEMATIC, 0.0
    if winner == "uncertain":
        return current, 0.0
    contradiction_time += dt
    if contradiction_time >= contradiction_delay - TIME_TOLERANCE:
        return Law.DYNAMIC, contradiction_time
    return current, contradiction_time


class SwitchingLogic:
    """Stateful per-foot switch: readings -> beliefs -> fused belief -> :func:`decide`.

    Each :meth:`step` computes m1 = ``sensor_belief(force_reading, force_profile)`` and
    m2 = ``sensor_belief(proximity_reading, proximity_profile)``, fuses them with
    ``combine(m1, m2, rule)`` and updates :attr:`law` and :attr:`contradiction_time` with
    :func:`decide`. Note that ``rule="dempster"`` raises under total conflict (only possible
    with profiles whose p_U is 0).

    Args:
        rule: combination rule, one of :data:`hexapod_env.decision.dsmt.RULES`.
        force_profile: mapping of the foot force reading (N) to masses.
        proximity_profile: mapping of the foot-ground gap (m) to masses.
        contradiction_delay: Δt in s that a contradiction must last before switching to DYNAMIC.
        initial: law at construction and after :meth:`reset`.

    Attributes:
        law: the law currently selected.
        contradiction_time: how long (s) the contradiction has been the largest mass.
        last_belief: the :class:`FusedBelief` of the last step (None before the first).
    """

    def __init__(
        self,
        rule: str = "dsm_classic",
        force_profile: SensorBeliefProfile = FORCE_PROFILE,
        proximity_profile: SensorBeliefProfile = PROXIMITY_PROFILE,
        contradiction_delay: float = 0.02,
        initial: Law = Law.KINEMATIC,
    ) -> None:
        if rule not in RULES:
            raise ValueError(
                f"unknown combination rule {rule!r}; allowed rules: {', '.join(RULES)}"
            )
        for name, profile in (
            ("force_profile", force_profile),
            ("proximity_profile", proximity_profile),
        ):
            if not isinstance(profile, SensorBeliefProfile):
                raise TypeError(
                    f"{name} must be a SensorBeliefProfile, got {type(profile).__name__}"
                )
        delay = _check_time(contradiction_delay, "contradiction_delay")
        initial = _as_law(initial, "initial")
        self.rule = rule
        self.force_profile = force_profile
        self.proximity_profile = proximity_profile
        self.contradiction_delay = delay
        self.initial = initial
        self.reset()

    def reset(self) -> None:
        """Back to the state after construction: law = initial, timer 0, no last belief."""
        self.law: Law = self.initial
        self.contradiction_time: float = 0.0
        self.last_belief: FusedBelief | None = None

    def step(
        self, force_reading: float, proximity_reading: float, dt: float, stable_state: bool = False
    ) -> Law:
        """Advance by dt (s) with one scalar reading per sensor; returns the law to run now."""
        for name, reading in (
            ("force_reading", force_reading),
            ("proximity_reading", proximity_reading),
        ):
            if np.ndim(reading) != 0:
                raise ValueError(f"{name} must be a scalar, got shape {np.shape(reading)}")
        m1 = sensor_belief(force_reading, self.force_profile)
        m2 = sensor_belief(proximity_reading, self.proximity_profile)
        fused = combine(m1, m2, self.rule)
        self.law, self.contradiction_time = decide(
            fused,
            self.law,
            self.contradiction_time,
            dt,
            stable_state,
            self.contradiction_delay,
        )
        self.last_belief = fused
        return self.law
