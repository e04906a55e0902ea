"""Landing on the sensed ground: each swing foot comes down on the ground its own sensors find,
not on the flat plane the walk plan assumes.

The paper decides between its two laws from two observers of the ground, the foot force sensor
and the proximity sensor. The body layer uses the same two readings to place each foot:

* **during the swing** the proximity reading gives the ground under the foot (its paper-frame z
  plus the gap); from ``proximity_from`` of the swing until the last ``SWING_FREEZE`` (20 %,
  where the touchdown point is frozen too) a first-order filter (weight ``proximity_alpha`` per
  tick) tracks the ground's offset from the plan, and the swing's z is blended (smoothstep over the
  swing) from the offset the foot lifted off at to that expected one;
* **near the ground** (a proximity reading under ``approach_gap``, from ``land_from`` of the swing
  on or in planned support) a foot not landed yet is sent at most ``approach_lead`` below where
  it is, so it comes down slowly whatever its tracking lag (a lagging foot sent to the plan's
  ground, 1 cm below it, hits at about 0.3 m/s and bounces);
* **a foot lands** when its measured force exceeds ``contact_force`` (from ``land_from`` of the
  swing on, or any time in planned support): its reference then holds ``press_depth`` below the
  paper-frame z where it touched (less the posture shift, which still moves it): the sole sinks
  into the compliant contact as it takes its load, and a reference held at the first touch
  would pull a loaded foot back up until it lets go;
* **a foot not landed at its planned touchdown** keeps extending at ``search_speed``, down to
  ``search_depth`` below the plan's ground; every offset (expected, found, searched) stays within
  +-``search_depth`` of the plan's ground, and the simulation keeps the reference inside the
  leg's reach (99.5 % of l2 + l3 from joint 2);
* **the load** a foot is planned to carry comes in only once it has landed, over ``load_ramp``
  from its landing (a foot landing late onto a load fed forward at once hits the ground and
  bounces); with ``hand_over_load`` the shares of the feet planned in support but not landed
  yet go to the landed ones in proportion to their own (the total stays the robot's weight).

Pure numpy, six legs at a time (:class:`SensedLanding`); the compiled 1 kHz loop runs its scalar
twin (:func:`hexapod_env.compiled.body_layer.landing_update` and
:func:`~hexapod_env.compiled.body_layer.landing_row`), and the tests compare the two.
Coordinates are paper-frame z (down, m), relative to the plan's ground ``foot_depth``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hexapod_env import layout
from hexapod_env.gait import SWING_FREEZE
from hexapod_env.settings import check_number

__all__ = [
    "LANDINGS",
    "LANDING_STATE",
    "NO_CAP",
    "LandingParams",
    "SensedLanding",
    "load_state",
    "pack_config",
    "smoothstep",
    "store_state",
]

NO_CAP = 1.0e9  # m: the cap of a foot that is not approaching
LANDINGS = ("sensed", "plan")
"""The hexapod's ``landing`` kwarg: ``"sensed"`` (this module) or ``"plan"`` (the feet follow
the walk plan's flat ground)."""


@dataclass(frozen=True)
class LandingParams:
    """The sensed landing's constants (see the module's description).

    Attributes:
        contact_force: N, the measured foot force that lands a foot.
        land_from: swing fraction from which a contact lands the foot before its planned
            touchdown (earlier contacts are scuffs the swing carries on through).
        search_speed: m/s, how fast a foot not landed at its planned touchdown extends.
        search_depth: m, the largest offset of the sensed ground from the plan's, up or down
            (the deepest a searching foot extends).
        proximity_from: swing fraction from which the proximity reading updates the expected
            ground (the foot is then above the ground it will land on).
        proximity_alpha: per-tick weight of the expected ground's first-order filter (0.05:
            a 20 ms time constant at 1 kHz).
        proximity_range: m, the largest reading taken as ground (a farther one, or the
            sensor's no-hit reading, leaves the estimate as it was).
        press_depth: m, how far below the point of first touch a landed foot is held.
        approach_lead: m, the most an approaching foot's reference leads it downward.
        approach_gap: m, the proximity reading under which a foot approaches.
        load_ramp: s, the time a landed foot's planned load takes to come in (linearly).
        hand_over_load: the planned loads of the feet not landed yet go to the landed ones
            (False: they are dropped until the foot lands).
    """

    contact_force: float = 10.0
    land_from: float = 0.8
    search_speed: float = 0.1
    search_depth: float = 0.08
    proximity_from: float = 0.4
    proximity_alpha: float = 0.05
    proximity_range: float = 0.15
    press_depth: float = 0.003
    approach_lead: float = 0.002
    approach_gap: float = 0.0
    load_ramp: float = 0.05
    hand_over_load: bool = False

    def __post_init__(self) -> None:
        checks = (
            ("contact_force", self.contact_force, 0.0, 1e4),
            ("land_from", self.land_from, 0.0, 1.0),
            ("search_speed", self.search_speed, 0.0, 2.0),
            ("search_depth", self.search_depth, 0.0, 0.3),
            ("proximity_from", self.proximity_from, 0.0, 1.0),
            ("proximity_alpha", self.proximity_alpha, 0.0, 1.0),
            ("proximity_range", self.proximity_range, 0.0, 2.0),
            ("press_depth", self.press_depth, 0.0, 0.05),
            ("approach_lead", self.approach_lead, 0.0, 0.1),
            ("approach_gap", self.approach_gap, 0.0, 0.5),
            ("load_ramp", self.load_ramp, 0.0, 1.0),
        )
        for name, value, lo, hi in checks:
            check_number(f"LandingParams.{name}", value, lo, False, hi)


def smoothstep(s):
    """(b, db/ds, d2b/ds2) of ``b = 3 s^2 - 2 s^3`` on [0, 1] (0 to 1, flat at both ends)."""
    return 3.0 * s * s - 2.0 * s * s * s, 6.0 * s * (1.0 - s), 6.0 - 12.0 * s


class SensedLanding:
    """Six feet landing on the sensed ground (numpy; the oracle of the compiled twin).

    Args:
        params: the constants.
        foot_depth: m, the plan's ground in paper-frame z (``WalkParams.foot_depth``).
        swing_fraction: 1 - duty, the swing's share of the cycle.
        swing_time: s, the swing's duration.
        dt: s, the tick.
        n_legs: legs.

    State (arrays (n_legs,)): ``landed`` (bool), ``ground`` (paper z of the sensed ground less
    the posture shift), ``lift``, ``target``, ``search`` (offsets from the plan's ground, m),
    ``was_stance`` (bool). After :meth:`reset` every foot stands landed on the plan's ground.
    """

    def __init__(
        self,
        params: LandingParams,
        foot_depth: float,
        swing_fraction: float,
        swing_time: float,
        dt: float,
        n_legs: int = 6,
    ):
        self.params = params
        self.foot_depth = float(foot_depth)
        self.swing_fraction = float(swing_fraction)
        self.swing_time = float(swing_time)
        self.dt = float(dt)
        self.n_legs = n_legs
        self.reset(np.ones(n_legs, bool))

    def reset(self, stance: np.ndarray) -> None:
        """Every foot on the plan's ground, landed; ``stance`` the first row's planned stance."""
        n = self.n_legs
        self.landed = np.ones(n, bool)
        self.ground = np.full(n, self.foot_depth)
        self.lift = np.zeros(n)
        self.target = np.zeros(n)
        self.search = np.zeros(n)
        self.was_stance = np.asarray(stance, bool).copy()
        self.cap = np.full(n, NO_CAP)
        self.since = np.full(n, np.inf)

    def swing_progress(self, cycle: np.ndarray) -> np.ndarray:
        """The swing's fraction done, from the cycle phase (0 at lift-off)."""
        return np.minimum(np.asarray(cycle) / self.swing_fraction, 1.0)

    def update(self, stance, cycle, foot_z, force, gap, shift) -> None:
        """One tick of the state from the planned ``stance`` (bool) and ``cycle`` phase, the
        feet's paper-frame z from the joint readings (``foot_z``), the measured foot ``force``
        (N) and proximity ``gap`` (m), and the posture ``shift`` (m), all (n_legs,)."""
        p = self.params
        stance = np.asarray(stance, bool)
        s = self.swing_progress(cycle)
        contact = np.asarray(force) > p.contact_force
        lifted = self.was_stance & ~stance
        self.lift = np.where(lifted, self.ground - self.foot_depth, self.lift)
        self.target = np.where(lifted, self.lift, self.target)
        self.landed = np.where(lifted, False, self.landed)
        swing = ~stance
        reads = (
            swing
            & (s >= p.proximity_from)
            & (s < 1.0 - SWING_FREEZE)
            & (np.asarray(gap) < p.proximity_range)
        )
        estimate = foot_z + gap - (self.foot_depth + shift)
        filtered = np.clip(
            self.target + p.proximity_alpha * (estimate - self.target),
            -p.search_depth,
            p.search_depth,
        )
        self.target = np.where(reads, filtered, self.target)
        touchdown = stance & ~self.was_stance
        self.search = np.where(touchdown, self.target, self.search)
        lands = ~self.landed & contact & (stance | (s >= p.land_from))
        found = np.clip(
            foot_z - shift + p.press_depth - self.foot_depth, -p.search_depth, p.search_depth
        )
        self.ground = np.where(lands, self.foot_depth + found, self.ground)
        searching = stance & ~self.landed & ~lands
        self.search = np.where(
            searching,
            np.minimum(self.search + p.search_speed * self.dt, p.search_depth),
            self.search,
        )
        self.since = np.where(lands, 0.0, np.where(self.landed, self.since + self.dt, self.since))
        self.landed = self.landed | lands
        approaching = (
            ~self.landed & (stance | (s >= p.land_from)) & (np.asarray(gap) < p.approach_gap)
        )
        self.cap = np.where(approaching, foot_z - shift + p.approach_lead, NO_CAP)
        self.was_stance = stance.copy()

    def z_rows(self, stance, cycle, plan_z, plan_vz, plan_az):
        """(z, vz, az), each (n_legs,): the paper-frame z reference less the posture shift, with
        its rates, from the plan's (``plan_z``, ``plan_vz``, ``plan_az``)."""
        p = self.params
        stance = np.asarray(stance, bool)
        b, db, ddb = smoothstep(self.swing_progress(cycle))
        span = self.target - self.lift
        st = self.swing_time
        swing_z = plan_z + self.lift + span * b
        swing_vz = plan_vz + span * db / st
        swing_az = plan_az + span * ddb / (st * st)
        moving = self.search < p.search_depth
        search_z = self.foot_depth + self.search
        search_vz = np.where(moving, p.search_speed, 0.0)
        z = np.where(self.landed, self.ground, np.where(stance, search_z, swing_z))
        vz = np.where(self.landed, 0.0, np.where(stance, search_vz, swing_vz))
        az = np.where(self.landed | stance, 0.0, swing_az)
        capped = z > self.cap
        return np.where(capped, self.cap, z), np.where(capped, 0.0, vz), np.where(capped, 0.0, az)

    def loads(self, stance, plan_load) -> np.ndarray:
        """The planned loads handed to the landed feet planned in support (the total kept);
        as planned while none of them has landed."""
        carrying = np.asarray(stance, bool) & self.landed
        ramp = self.params.load_ramp
        share = np.minimum(self.since / ramp, 1.0) if ramp > 0.0 else np.ones(self.n_legs)
        plan_load = np.asarray(plan_load, float) * share
        if not self.params.hand_over_load:
            return np.where(carrying, plan_load, 0.0)
        carried = float(plan_load[carrying].sum())
        if carried <= 0.0:
            return plan_load.copy()
        return np.where(carrying, plan_load * (plan_load.sum() / carried), 0.0)


LANDING_STATE = ("landed", "ground", "lift", "target", "search", "was_stance", "cap", "since")
"""The :class:`SensedLanding` arrays the compiled loop keeps in the body state (``BS_*``)."""


def pack_config(body_cfg: np.ndarray, params: LandingParams) -> None:
    """Write ``params`` into the compiled loop's body config (``BC_*``) and switch it on; the
    walk's own columns (``BC_FOOT_DEPTH``, ``BC_SWING_FRACTION``, ``BC_SWING_TIME``) are set
    per plan."""
    body_cfg[layout.BC_LANDING] = 1.0
    for col, value in (
        (layout.BC_LAND_FORCE, params.contact_force),
        (layout.BC_LAND_FROM, params.land_from),
        (layout.BC_SEARCH_SPEED, params.search_speed),
        (layout.BC_SEARCH_DEPTH, params.search_depth),
        (layout.BC_PROXIMITY_FROM, params.proximity_from),
        (layout.BC_PROXIMITY_ALPHA, params.proximity_alpha),
        (layout.BC_PROXIMITY_RANGE, params.proximity_range),
        (layout.BC_SWING_FREEZE, 1.0 - SWING_FREEZE),
        (layout.BC_APPROACH_LEAD, params.approach_lead),
        (layout.BC_APPROACH_GAP, params.approach_gap),
        (layout.BC_HAND_OVER, float(params.hand_over_load)),
        (layout.BC_PRESS_DEPTH, params.press_depth),
        (layout.BC_LOAD_RAMP, params.load_ramp),
    ):
        body_cfg[col] = value


def store_state(land: SensedLanding, body_state: np.ndarray) -> None:
    """``land``'s arrays into the body state's columns."""
    for name in LANDING_STATE:
        body_state[layout.BODY_STATE.slice(name)] = getattr(land, name)


def load_state(land: SensedLanding, body_state: np.ndarray) -> None:
    """The body state's columns into ``land`` (after compiled ticks)."""
    for name in LANDING_STATE:
        value = body_state[layout.BODY_STATE.slice(name)].copy()
        setattr(land, name, value > 0.5 if name in ("landed", "was_stance") else value)
