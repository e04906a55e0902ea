"""The envs' per-leg observation, packed by compiled code from the loop's last readings."""

from __future__ import annotations

import math

import numpy as np

from hexapod_env.compiled.cache_guard import FINGERPRINT, drop_stale_cache, jit
from hexapod_env.layout import (
    B_Q,
    B_QD,
    L_BLEND,
    L_FOOT,
    L_FORCE,
    L_GAP,
    L_LAW,
    L_MASSES,
    O_APPLIED,
    O_DECIDED,
    O_ERROR,
    O_FORCE,
    O_GAP,
    O_MASSES,
    O_PHASE,
    O_Q,
    O_QD,
    O_REFERENCE,
    R_CYCLE,
    R_POS,
    X_RESOLUTION,
    X_SENSOR_TICKS,
)

__all__ = ["leg_observation", "step_observation"]


@jit
def leg_observation(q, qd, last_log, ref_row, low, high, obs):
    """The envs' per-leg observation (layout ``hexapod_env.layout.OBSERVATION``) into ``obs``
    (n_legs, OBSERVATION_SIZE), from the joint readings ``q``, ``qd`` (n_legs, 3) and the last
    tick's log and reference rows; NaN -> 0, clipped to [low, high]."""
    for leg in range(obs.shape[0]):
        o = obs[leg]
        log = last_log[leg]
        ref = ref_row[leg]
        for j in range(3):
            o[O_Q + j] = q[leg, j]
            o[O_QD + j] = qd[leg, j]
            o[O_ERROR + j] = ref[R_POS + j] - log[L_FOOT + j]
        o[O_REFERENCE] = ref[R_POS]  # x and z: the reference's y is 0
        o[O_REFERENCE + 1] = ref[R_POS + 2]
        angle = 2.0 * math.pi * ref[R_CYCLE]
        o[O_PHASE] = math.sin(angle)
        o[O_PHASE + 1] = math.cos(angle)
        o[O_FORCE] = log[L_FORCE]
        o[O_GAP] = log[L_GAP]
        for m in range(4):
            o[O_MASSES + m] = log[L_MASSES + m]
        o[O_DECIDED] = log[L_LAW]
        o[O_APPLIED] = log[L_LAW] if math.isnan(log[L_BLEND]) else log[L_BLEND]
        for i in range(o.shape[0]):
            v = o[i]
            if math.isnan(v):
                v = 0.0
            o[i] = min(max(v, low[i]), high[i])


@jit
def step_observation(
    tick, qpos, qvel, qpos_adr, dof_adr, chain, sensor_buffer, last_log, ref_row, low, high, obs
):
    """:func:`leg_observation` at the end of an agent step, in the world loop after its last
    tick: the joint readings as the controller will read them at ``tick`` (the next one;
    ``LegSimulation.joint_readings``: the state now, quantised to the encoder resolution, or
    with a sensor latency the reading ``sensor_buffer`` holds for that tick)."""
    n_legs = obs.shape[0]
    q = np.empty((n_legs, 3))
    qd = np.empty((n_legs, 3))
    source = max(tick - int(chain[X_SENSOR_TICKS]), 0)
    if source < tick:  # a reading the latency line already holds
        old = sensor_buffer[source % sensor_buffer.shape[0]]
        for leg in range(n_legs):
            for j in range(3):
                q[leg, j] = old[leg, B_Q + j]
                qd[leg, j] = old[leg, B_QD + j]
    else:
        resolution = chain[X_RESOLUTION]
        for leg in range(n_legs):
            for j in range(3):
                angle = qpos[qpos_adr[leg, j]]
                if resolution > 0.0:
                    angle = resolution * np.floor(angle / resolution + 0.5)  # float floor
                q[leg, j] = angle
                qd[leg, j] = qvel[dof_adr[leg, j]]
    leg_observation(q, qd, last_log, ref_row, low, high, obs)


# --- the cache guard (hexapod_env.compiled.cache_guard) -----------------------------------------
@jit
def _cache_fingerprint():
    return FINGERPRINT


drop_stale_cache(globals())
