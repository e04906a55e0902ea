"""Contact quality of one foot: what a position/force controller is judged on besides position.

Pure numpy over one leg's 1 kHz ticks: the planned phase, the *true* contact force (MuJoCo's
touch sensor before any sensor model: no noise, no latency), the foot's horizontal position on
the ground (world frame) and the load the foot is meant to carry. Every quantity is defined once
here, by name and unit (``docs/metrics.md`` repeats the definitions):

* ``touchdowns`` (count): ticks where the foot goes from no contact to contact;
* ``touchdown_peak_N`` (N): the largest contact force within ``TOUCHDOWN_WINDOW_S`` (50 ms)
  after a touchdown, the worst touchdown of the run (NaN: no touchdown);
* ``touchdown_impulse_Ns`` (N s): the contact force integrated over those 50 ms, the worst one;
* ``support_force_mean_N``, ``support_force_std_N``, ``support_force_max_N`` (N): the contact
  force over landed support (planned support from the stretch's first contact on): how much and
  how steadily the foot carries;
* ``support_load_error_N`` (N): the mean of |contact force - the load the foot is meant to
  carry| over landed support;
* ``contact_breaks`` (count): events in landed support where the foot leaves the ground again;
* ``airborne_fraction`` (1): the share of planned-support ticks without contact (1: it never
  lands);
* ``swing_contact_fraction`` (1): the share of planned-swing ticks with contact (scuffing; 1: it
  never lifts);
* ``slip_mm`` (mm): horizontal foot travel over consecutive ticks in contact;
* for a walking robot's leg (:func:`gait_contact_metrics`): ``touchdowns_per_cycle`` (count),
  ``landings_per_cycle`` (count: touchdowns after at least ``LANDING_AIR_S``, 20 ms, off the
  ground: the gait's landings without the millisecond breaks of a chattering contact) and the
  measured ``duty_factor`` (1) over the walk.

Contact has hysteresis: the foot lands when the force exceeds ``CONTACT_FORCE_N`` (1 N; a
grazing touch of a few mN is no landing) and leaves the ground only when the force is gone
(``RELEASE_FORCE_N``, 0 N: no contact at all), so a foot that carries almost nothing, its force
hovering about 1 N, does not count as bouncing. Phases are
:class:`hexapod_env.reference.Phase` values; homing ticks count for none of the support or swing
quantities.
"""

from __future__ import annotations

import numpy as np

from hexapod_env.envs.tasks import CONTACT_FORCE_N, RELEASE_FORCE_N
from hexapod_env.reference import Phase

__all__ = [
    "CONTACT_FORCE_N",
    "CONTACT_METRICS",
    "LANDING_AIR_S",
    "RELEASE_FORCE_N",
    "TOUCHDOWN_WINDOW_S",
    "contact_metrics",
    "gait_contact_metrics",
    "in_contact",
]

# N: a force above CONTACT_FORCE_N lands the foot, one at or below RELEASE_FORCE_N (none) lifts
# it; declared once, with the reward's contact term (hexapod_env.envs.tasks), which counts the same
TOUCHDOWN_WINDOW_S = 0.05  # s, the window after a touchdown that holds its impact
LANDING_AIR_S = 0.02  # s off the ground before a touchdown that counts as a landing
CONTACT_METRICS = (
    "touchdowns",
    "touchdown_peak_N",
    "touchdown_impulse_Ns",
    "support_force_mean_N",
    "support_force_std_N",
    "support_force_max_N",
    "support_load_error_N",
    "contact_breaks",
    "airborne_fraction",
    "swing_contact_fraction",
    "slip_mm",
)


def in_contact(force: np.ndarray) -> np.ndarray:
    """Per tick, whether the foot is on the ground: on above ``CONTACT_FORCE_N``, off at or
    below ``RELEASE_FORCE_N``, otherwise as the tick before (off before the first landing)."""
    force = np.asarray(force, dtype=float)
    event = np.where(force > CONTACT_FORCE_N, 1, np.where(force <= RELEASE_FORCE_N, 0, -1))
    last = np.maximum.accumulate(np.where(event >= 0, np.arange(len(force)), -1))
    return np.where(last >= 0, event[np.maximum(last, 0)], 0).astype(bool)


def _rising(flags: np.ndarray) -> np.ndarray:
    """Indices where ``flags`` turns True (not at index 0)."""
    return np.flatnonzero(flags[1:] & ~flags[:-1]) + 1


def contact_metrics(
    phase: np.ndarray,
    force: np.ndarray,
    ground_xy: np.ndarray,
    dt: float,
    intended_load: np.ndarray | float = 0.0,
) -> dict[str, float]:
    """The contact quality of one foot over a run (see the module's table).

    Args:
        phase: (ticks,) planned phase of each tick (``Phase`` values).
        force: (ticks,) true contact normal force, N.
        ground_xy: (ticks, 2) the foot's horizontal position in the world frame, m.
        dt: the tick, s.
        intended_load: (ticks,) or a scalar: the vertical force the foot is meant to carry in
            support, N (the rail's weight on the leg; a hexapod leg's planned share).
    """
    phase = np.asarray(phase)
    force = np.asarray(force, dtype=float)
    ground_xy = np.asarray(ground_xy, dtype=float)
    n = len(force)
    if phase.shape != (n,) or ground_xy.shape != (n, 2):
        raise ValueError(
            f"phase {phase.shape} and ground_xy {ground_xy.shape} must be ({n},) and ({n}, 2)"
        )
    load = np.broadcast_to(np.asarray(intended_load, dtype=float), (n,))
    contact = in_contact(force)
    support = phase == Phase.SUPPORT
    swing = phase == Phase.SWING
    nan = float("nan")

    touchdowns = _rising(contact)
    window = max(1, round(TOUCHDOWN_WINDOW_S / dt))
    peaks = [force[k : k + window].max() for k in touchdowns]
    impulses = [force[k : k + window].sum() * dt for k in touchdowns]

    # landed support: each planned-support stretch from its first contact tick on
    landed = np.zeros(n, bool)
    starts = np.flatnonzero(support & ~np.concatenate(([False], support[:-1])))
    for start in starts:
        end = start + int(np.argmin(support[start:])) if not support[start:].all() else n
        hit = np.flatnonzero(contact[start:end])
        if hit.size:
            landed[start + hit[0] : end] = True
    carried = force[landed]
    # a break: contact -> no contact between two landed-support ticks of the same stretch
    breaks = int(np.count_nonzero(landed[1:] & landed[:-1] & contact[:-1] & ~contact[1:]))
    both = contact[1:] & contact[:-1]
    steps = np.linalg.norm(np.diff(ground_xy, axis=0), axis=1)

    return {
        "touchdowns": len(touchdowns),
        "touchdown_peak_N": float(max(peaks)) if peaks else nan,
        "touchdown_impulse_Ns": float(max(impulses)) if impulses else nan,
        "support_force_mean_N": float(carried.mean()) if carried.size else nan,
        "support_force_std_N": float(carried.std()) if carried.size else nan,
        "support_force_max_N": float(carried.max()) if carried.size else nan,
        "support_load_error_N": (
            float(np.abs(carried - load[landed]).mean()) if carried.size else nan
        ),
        "contact_breaks": breaks,
        "airborne_fraction": float((~contact[support]).mean()) if support.any() else nan,
        "swing_contact_fraction": float(contact[swing].mean()) if swing.any() else nan,
        "slip_mm": float(steps[both].sum() * 1e3),
    }


def gait_contact_metrics(
    force: np.ndarray, walking: np.ndarray, dt: float, period: float
) -> dict[str, float]:
    """A walking robot's leg over its walk (``walking``: (ticks,) True from the walk's start):
    ``touchdowns_per_cycle`` (touchdowns per gait ``period``; 1 is a clean gait),
    ``landings_per_cycle`` (the touchdowns after at least ``LANDING_AIR_S`` without contact,
    per period: 1 when the foot lands once a cycle, however its contact chatters in support) and
    ``duty_factor`` (the measured share of the walk's ticks with contact, against the gait's
    planned duty factor). NaN if the episode ended before the walk."""
    walking = np.asarray(walking, bool)
    contact = in_contact(force)[walking]
    if not contact.size:
        nan = float("nan")
        return {"touchdowns_per_cycle": nan, "landings_per_cycle": nan, "duty_factor": nan}
    cycles = contact.size * dt / period
    rises = _rising(contact)
    falls = np.flatnonzero(contact[:-1] & ~contact[1:]) + 1  # first tick off the ground
    air = max(1, round(LANDING_AIR_S / dt))
    last_off = np.searchsorted(falls, rises) - 1  # the fall before each rise, -1: none
    off_since = falls[np.maximum(last_off, 0)] if falls.size else np.zeros_like(rises)
    long_air = (last_off < 0) | (rises - off_since >= air)
    return {
        "touchdowns_per_cycle": float(len(rises) / cycles),
        "landings_per_cycle": float(np.count_nonzero(long_air) / cycles),
        "duty_factor": float(contact.mean()),
    }
