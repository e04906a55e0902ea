"""One agent step's record for the physics-integrity rules: the scalar twin of the numpy in
:meth:`hexapod_env.physics_integrity.PhysicsIntegrity.update` (its oracle, which the
``"python"`` backend runs), one pass over the step's ticks and legs, bit for bit the same
numbers (the slide is summed in numpy's pairwise order, :func:`_pairwise_sum`)."""

from __future__ import annotations

import math

from hexapod_env.compiled.cache_guard import FINGERPRINT, drop_stale_cache, jit
from hexapod_env.layout import L_CONTACT, L_GROUND

__all__ = ["integrity_step", "joint_excess"]

_BLOCK = 128  # numpy's pairwise summation block (PW_BLOCKSIZE)


@jit
def _pairwise_sum(a, n):
    """``np.add.reduce(a[:n])`` of a float64 array, in numpy's order (its ``pairwise_sum``:
    below 8 values one by one, up to a block eight running sums, above it halves)."""
    if n < 8:
        total = 0.0
        for i in range(n):
            total += a[i]
        return total
    if n <= _BLOCK:
        r0, r1, r2, r3 = a[0], a[1], a[2], a[3]
        r4, r5, r6, r7 = a[4], a[5], a[6], a[7]
        i = 8
        while i < n - n % 8:
            r0 += a[i]
            r1 += a[i + 1]
            r2 += a[i + 2]
            r3 += a[i + 3]
            r4 += a[i + 4]
            r5 += a[i + 5]
            r6 += a[i + 6]
            r7 += a[i + 7]
            i += 8
        total = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
        while i < n:
            total += a[i]
            i += 1
        return total
    half = n // 2
    half -= half % 8
    return _pairwise_sum(a[:half], half) + _pairwise_sum(a[half:], n - half)


@jit
def joint_excess(qpos, qpos_adr, low, high):
    """``max(np.max(low - q), np.max(q - high))`` (Python's ``max`` of numpy's NaN-propagating
    maxima) with ``q = qpos[qpos_adr]``: the largest distance of a joint past its range, rad."""
    below = low[0] - qpos[qpos_adr[0]]
    above = qpos[qpos_adr[0]] - high[0]
    for j in range(1, qpos_adr.shape[0]):
        q = qpos[qpos_adr[j]]
        value = low[j] - q
        if value > below or math.isnan(value):
            below = value if not math.isnan(below) else below
        value = q - high[j]
        if value > above or math.isnan(value):
            above = value if not math.isnan(above) else above
    return above if above > below else below


@jit
def integrity_step(log, has_last, last_contact, last_ground, impact_force, strikes, scratch):
    """The step's (foot-ticks in contact, slide of the feet in contact m, its foot-ticks);
    writes each foot's strikes into ``strikes`` (n_legs,) int64 and the step's last contact
    force and ground x, y into ``last_contact`` (n_legs,) / ``last_ground`` (n_legs, 2).

    ``log`` (ticks, n_legs, LOG_SIZE): the step's ticks (the true contact force ``L_CONTACT``,
    the foot's world x, y at ``L_GROUND``); ``has_last``: whether ``last_contact`` /
    ``last_ground`` hold the tick before the step (else the step's first tick starts the
    sequence). A foot is in contact at a force > 0; a strike is a tick over ``impact_force``
    after a tick out of contact; the slide sums the feet's horizontal moves between two ticks
    in contact (in the order of numpy's boolean selection over (tick, leg), into ``scratch``,
    at least ticks x n_legs float64)."""
    ticks, legs = log.shape[0], log.shape[1]
    contact = 0
    held = 0
    for leg in range(legs):
        strikes[leg] = 0
        for k in range(ticks):
            if log[k, leg, L_CONTACT] > 0.0:
                contact += 1
    first = 0 if has_last else 1
    for k in range(first, ticks):
        for leg in range(legs):
            force = log[k, leg, L_CONTACT]
            if k == 0:
                before = last_contact[leg]
                x0, y0 = last_ground[leg, 0], last_ground[leg, 1]
            else:
                before = log[k - 1, leg, L_CONTACT]
                x0, y0 = log[k - 1, leg, L_GROUND], log[k - 1, leg, L_GROUND + 1]
            if force > impact_force and not before > 0.0:
                strikes[leg] += 1
            if force > 0.0 and before > 0.0:
                dx = log[k, leg, L_GROUND] - x0
                dy = log[k, leg, L_GROUND + 1] - y0
                scratch[held] = math.sqrt(dx * dx + dy * dy)
                held += 1
    slip = _pairwise_sum(scratch, held) if held else 0.0
    for leg in range(legs):
        last_contact[leg] = log[ticks - 1, leg, L_CONTACT]
        last_ground[leg, 0] = log[ticks - 1, leg, L_GROUND]
        last_ground[leg, 1] = log[ticks - 1, leg, L_GROUND + 1]
    return contact, slip, held


@jit
def _cache_fingerprint():
    return FINGERPRINT


drop_stale_cache(globals())
