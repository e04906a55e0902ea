"""The reward's contact term over one agent step: the scalar twin of the numpy in
:meth:`hexapod_env.envs.tasks.TrackingTask.contact_term` (its oracle, which the ``"python"``
backend runs), one pass over the step's ticks and legs without an allocation."""

from __future__ import annotations

from hexapod_env.compiled.cache_guard import FINGERPRINT, drop_stale_cache, jit
from hexapod_env.layout import L_CONTACT, R_LOAD, R_PHASE

__all__ = ["contact_step"]

_HOMING = 0.0  # hexapod_env.reference.Phase.HOMING: no load is planned while homing


@jit
def contact_step(log, table, start, in_contact, force_on, force_off, max_deviation, out_contact):
    """One step's contact quality, summed: returns (the sum over the step's ticks and legs of
    min(|F - L|, ``max_deviation``), homing ticks 0; the contact breaks), and writes each leg's
    contact after the step into ``out_contact``.

    ``log`` (ticks, n_legs, LOG_SIZE): the step's per-tick log (F: ``L_CONTACT``); ``table``
    the reference table, the step's first tick at row ``start`` (rows past its end read its last
    row; L: ``R_LOAD``, the phase ``R_PHASE``); ``in_contact`` (n_legs,) bool: each leg's contact
    before the step. Contact has hysteresis: on above ``force_on``, off at or below
    ``force_off``, else as before (a NaN force too); a break is a tick where a foot on the
    ground, meant to carry (L > ``force_on``), leaves it."""
    ticks = log.shape[0]
    last_row = table.shape[0] - 1
    total = 0.0
    breaks = 0
    for leg in range(log.shape[1]):
        on = in_contact[leg]
        for k in range(ticks):
            row = min(start + k, last_row)
            force = log[k, leg, L_CONTACT]
            load = table[row, leg, R_LOAD]
            if table[row, leg, R_PHASE] != _HOMING:
                deviation = abs(force - load)
                if deviation > max_deviation:  # NaN stays NaN: the caller's worst case
                    deviation = max_deviation
                total += deviation
            now = on
            if force > force_on:
                now = True
            elif force <= force_off:
                now = False
            if on and not now and load > force_on:
                breaks += 1
            on = now
        out_contact[leg] = on
    return total, breaks


@jit
def _cache_fingerprint():
    return FINGERPRINT


drop_stale_cache(globals())
