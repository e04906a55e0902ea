"""A whole episode of a fixed controller in one compiled call: :func:`simulate_episode`.

It runs the agent steps of an episode back to back, each one the same
:func:`hexapod_env.compiled.world_loop.simulate` call an env step makes (``frame_skip`` ticks,
the held command, the step's pre-drawn noise, the per-leg observation after its last tick), and
records after each step what the env's own Python reads to turn a step into its observation,
reward and ``info`` (:mod:`hexapod_env.fixed_episode` replays those records through the env's
code). Between steps it applies the step's pre-drawn external forces (the scenario's pushes).
It stops after the step that diverges, reaches the end of the reference, or may have ended the
episode (a foot near its error limit, the torso near its fall limits: conservative hints, the
env's task decides).
"""

from __future__ import annotations

import math

from hexapod_env.compiled.cache_guard import FINGERPRINT, drop_stale_cache, jit
from hexapod_env.compiled.world_loop import STATUS_OK, simulate
from hexapod_env.layout import O_ERROR, S_SWITCHES

__all__ = [
    "STOP_ERROR2",
    "STOP_ROOT",
    "STOP_SIZE",
    "STOP_UPRIGHT",
    "STOP_Z_HIGH",
    "STOP_Z_LOW",
    "simulate_episode",
]

# the stop hints (a float64 array): squared foot error (inf: none), the torso's root qpos
# address (-1: none), its height limits and the lowest cosine of its tilt
STOP_ERROR2, STOP_ROOT, STOP_Z_LOW, STOP_Z_HIGH, STOP_UPRIGHT = range(5)
STOP_SIZE = 5


@jit
def _may_end(obs, qpos, stops):
    """Whether the step just run may have ended the episode (the hints of ``stops``)."""
    limit = stops[STOP_ERROR2]
    if limit < math.inf:
        for leg in range(obs.shape[0]):
            e2 = 0.0
            for j in range(3):
                e = float(obs[leg, O_ERROR + j])
                e2 += e * e
            if not e2 <= limit:
                return True
    root = int(stops[STOP_ROOT])
    if root >= 0:
        z = qpos[root + 2]
        if not (stops[STOP_Z_LOW] < z < stops[STOP_Z_HIGH]):
            return True
        w, x, y, qz = qpos[root + 3], qpos[root + 4], qpos[root + 5], qpos[root + 6]
        norm = w * w + x * x + y * y + qz * qz
        if not (norm > 0.0 and 1.0 - 2.0 * (x * x + y * y) / norm > stops[STOP_UPRIGHT]):
            return True
    return False


@jit
def simulate_episode(
    step_fn,
    model_ptr,
    data_ptr,
    frame_skip,
    tick0,
    cfg,
    gains,
    state,
    qpos,
    qvel,
    sensordata,
    ctrl,
    site_xmat,
    site_xpos,
    warnings,
    qpos_adr,
    dof_adr,
    act_adr,
    force_adr,
    range_adr,
    prox_site,
    sensor_cfg,
    noises,
    ref_table,
    mode,
    blend,
    command,
    rail,
    rail_schedule,
    logs,
    accs,
    chain,
    sensor_buffer,
    torque_buffer,
    actuator,
    body_cfg,
    body_state,
    plan,
    obs_low,
    obs_high,
    observations,
    first_step,
    end_step,
    end_tick,
    xfrc,
    forces,
    stops,
    ticks_out,
    status_out,
    switches_out,
    qpos_out,
    qvel_out,
    sensordata_out,
    body_state_out,
):
    """Run agent steps ``first_step`` .. ``end_step - 1`` from the episode tick ``tick0``;
    returns the index after the last step run.

    The arguments from ``frame_skip`` to ``observations`` are :func:`simulate`'s (``n_ticks``
    = ``frame_skip``), with per-step arrays in place of four: ``noises[s]`` the step's noise,
    ``logs`` the episode's log (the ticks one after the other, ``frame_skip`` rows per step),
    ``accs[s]`` the step's accumulators (zero before), ``observations[s]`` the step's per-leg
    observation. Before step ``s`` the external forces ``xfrc`` (MjData's ``xfrc_applied``)
    become ``forces[s]``. After it, the record ``[s + 1]`` of ``ticks_out`` (the episode tick),
    ``status_out``, ``switches_out`` (the controller's switch counters), ``qpos_out``,
    ``qvel_out``, ``sensordata_out`` and ``body_state_out``. The loop stops after a step that
    diverges, reaches ``end_tick`` or may end the episode (:func:`_may_end`).
    """
    tick = tick0
    n_legs = state.shape[0]
    for s in range(first_step, end_step):
        for b in range(xfrc.shape[0]):
            for c in range(xfrc.shape[1]):
                xfrc[b, c] = forces[s, b, c]
        offset = s * frame_skip
        ticks, status = simulate(
            step_fn,
            model_ptr,
            data_ptr,
            frame_skip,
            tick,
            cfg,
            gains,
            state,
            qpos,
            qvel,
            sensordata,
            ctrl,
            site_xmat,
            site_xpos,
            warnings,
            qpos_adr,
            dof_adr,
            act_adr,
            force_adr,
            range_adr,
            prox_site,
            sensor_cfg,
            noises[s],
            ref_table,
            mode,
            blend,
            command,
            rail,
            rail_schedule,
            logs[offset : offset + frame_skip],
            accs[s],
            chain,
            sensor_buffer,
            torque_buffer,
            actuator,
            body_cfg,
            body_state,
            plan,
            obs_low,
            obs_high,
            observations[s],
        )
        tick += ticks
        ticks_out[s + 1] = tick
        status_out[s + 1] = status
        for leg in range(n_legs):
            switches_out[s + 1, leg] = state[leg, S_SWITCHES]
        qpos_out[s + 1] = qpos
        qvel_out[s + 1] = qvel
        sensordata_out[s + 1] = sensordata
        body_state_out[s + 1] = body_state
        if status != STATUS_OK or tick >= end_tick or _may_end(observations[s], qpos, stops):
            return s + 1
    return end_step


# --- the cache guard (hexapod_env.compiled.cache_guard) -----------------------------------------
@jit
def _cache_fingerprint():
    return FINGERPRINT


drop_stale_cache(globals())
