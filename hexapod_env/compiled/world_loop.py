"""The whole 1 kHz world loop, compiled: sensors, signal chain, body layer, controller, motors,
rail servo, ``mj_step``, log, divergence checks.

:func:`simulate` runs ``n_ticks`` physics steps with the controller in the loop, calling
MuJoCo's ``mj_step`` through its C symbol (:func:`mj_step_function`, passed in as a ctypes
function, so the compiled code caches), and stops early on divergence. It is what the envs call
once per agent step (through :class:`hexapod_env.simulation.LegSimulation`).
:func:`python_simulate` is the same loop run as Python (``simulate.py_func``): the simulation's
``"python"`` backend, with numpy oracles for the parts it swaps in, so the loop is written once.
"""

from __future__ import annotations

import ctypes
import math
import os
import types
from pathlib import Path

import numba
import numpy as np
from llvmlite import ir
from numba.core import types as nb_types
from numba.extending import intrinsic, overload

from hexapod_env.compiled.body_layer import (
    body_row,
    landing_row,
    landing_update,
    posture_tick,
    stance_force_tick,
    velocity_feedback_tick,
)
from hexapod_env.compiled.cache_guard import FINGERPRINT, drop_stale_cache, jit
from hexapod_env.compiled.controller_tick import controller_tick
from hexapod_env.compiled.leg_model import foot_position
from hexapod_env.compiled.observation import step_observation
from hexapod_env.layout import (
    A_ERROR,
    A_WORK,
    B_FORCE,
    B_GAP,
    B_Q,
    B_QD,
    BC_ENABLED,
    BC_FORCE_LOOP,
    BC_LANDING,
    BC_VELOCITY_FEEDBACK,
    C_DT,
    C_G,
    K_FOOT_RADIUS,
    K_FORCE_MAX,
    K_FORCE_NOISE,
    K_PROX_AMPLITUDE,
    K_PROX_FREQUENCY,
    K_PROX_MAX,
    K_PROX_NOISE,
    K_PROX_PHASE,
    L_BLEND,
    L_CONTACT,
    L_FOOT,
    L_FORCE,
    L_GAP,
    L_GROUND,
    L_LAW,
    L_MASSES,
    L_POWER,
    L_Q,
    L_TAU,
    N_FORCE,
    N_PROXIMITY,
    R_POS,
    RAIL_ACTUATOR,
    RAIL_CARRIAGE_ACTUATOR,
    RAIL_CARRIAGE_DOF,
    RAIL_CARRIAGE_KD,
    RAIL_CARRIAGE_KP,
    RAIL_CARRIAGE_QPOS,
    RAIL_DOF,
    RAIL_ENABLED,
    RAIL_KD,
    RAIL_KP,
    RAIL_MASS,
    RAIL_QPOS,
    S_BLEND,
    S_LAW,
    S_MASSES,
    SCHED_SHARE,
    SCHED_X,
    SCHED_XD,
    WORK_SIZE,
    X_DEAD_TICKS,
    X_LAG_ALPHA,
    X_PLANT,
    X_RESOLUTION,
    X_SENSOR_TICKS,
)

__all__ = [
    "STATUS_NONFINITE",
    "STATUS_OK",
    "STATUS_WARNING",
    "mj_step_address",
    "mj_step_call",
    "mj_step_function",
    "python_simulate",
    "simulate",
]


def mj_step_function():
    """MuJoCo's C ``mj_step(const mjModel*, mjData*)`` as a ctypes function, or None."""
    import mujoco

    folder = Path(mujoco.__file__).resolve().parent
    for pattern in ("libmujoco.so*", "libmujoco*.dylib", "mujoco.dll"):
        for path in sorted(folder.glob(pattern)):
            try:
                lib = ctypes.CDLL(os.fspath(path))
            except OSError:
                continue
            fn = lib.mj_step
            fn.argtypes = [ctypes.c_void_p, ctypes.c_void_p]
            fn.restype = None
            return fn
    return None


def mj_step_address(step_fn) -> int:
    """The address of a ctypes ``mj_step`` (:func:`mj_step_function`): what :func:`simulate`
    takes as ``step_fn`` to call it (unboxing a ctypes function costs the compiled call about a
    microsecond, an integer nothing)."""
    address = ctypes.cast(step_fn, ctypes.c_void_p).value
    if address is None:
        raise ValueError("mj_step_address needs a ctypes function, got a null pointer")
    return address


def mj_step_call(step_fn, model_ptr, data_ptr):
    """One ``mj_step``: ``step_fn(model_ptr, data_ptr)``. In compiled code ``step_fn`` may also
    be the C function's address (:func:`mj_step_address`), called directly."""
    step_fn(model_ptr, data_ptr)


@intrinsic
def _call_address(typingctx, address, model_ptr, data_ptr):
    """Call the C function ``void f(void *, void *)`` at ``address``."""

    def codegen(context, builder, signature, args):
        address, model, data = args
        pointer = ir.IntType(8).as_pointer()
        function = ir.FunctionType(ir.VoidType(), [pointer, pointer])
        builder.call(
            builder.inttoptr(address, function.as_pointer()),
            [builder.inttoptr(model, pointer), builder.inttoptr(data, pointer)],
        )
        return context.get_dummy_value()

    return nb_types.void(address, model_ptr, data_ptr), codegen


@overload(mj_step_call)
def _mj_step_call(step_fn, model_ptr, data_ptr):
    if isinstance(step_fn, nb_types.Integer):
        return lambda step_fn, model_ptr, data_ptr: _call_address(step_fn, model_ptr, data_ptr)
    return lambda step_fn, model_ptr, data_ptr: step_fn(model_ptr, data_ptr)


STATUS_OK, STATUS_NONFINITE, STATUS_WARNING = 0, 1, 2


@jit
def simulate(
    step_fn,
    model_ptr,
    data_ptr,
    n_ticks,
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
    noise,
    ref_table,
    mode,
    blend,
    command,
    rail,
    rail_schedule,
    log,
    acc,
    chain,
    sensor_buffer,
    torque_buffer,
    actuator,
    body_cfg,
    body_state,
    plan,
    obs_low,
    obs_high,
    obs,
):
    """Run ``n_ticks`` physics steps with the controller in the loop; returns (ticks, status).

    ``step_fn``: MuJoCo's ``mj_step`` as a ctypes function or its address (:func:`mj_step_call`).
    ``obs`` (n_legs, OBSERVATION_SIZE) float32, or (0, OBSERVATION_SIZE) for none: after the
    last tick, the envs' per-leg observation (:func:`step_observation`, clipped to
    [``obs_low``, ``obs_high``]).

    Per tick: read the joints and the foot sensors (MuJoCo computes sensordata inside mj_step,
    from the state at the start of that step, so sensors lag the joints by one tick), apply the
    sensor models with the pre-drawn standard-normal ``noise[k]``, run :func:`controller_tick`
    on the reference row ``ref_table[tick0 + k]`` (the last row after its end), write the motor
    commands (and, on a rail mount, the rest-of-robot support and carriage forces), call
    ``mj_step``, log, and stop with a status if the state becomes non-finite or MuJoCo raises a
    warning.

    Signal chain (``chain``, columns ``X_*``; all zero is the ideal chain and skips every step
    below): the joint angles are quantised to the encoder resolution; the readings the
    controller sees are those of ``X_SENSOR_TICKS`` ticks ago (ring ``sensor_buffer``
    (latency + 1, n_legs, 8), indexed by the episode tick; before the first reading is that old,
    the first one); the commanded torque goes through a dead time (ring ``torque_buffer``
    (dead + 1, n_legs, 3); zero torque before the first command arrives) and a first-order lag
    (state ``actuator`` (n_legs, 3)). The log holds the applied torque, the power from the true
    joint speeds and the true foot position (true joints, the plant's lengths ``X_PLANT``).

    Body layer (``body_cfg[BC_ENABLED]`` 1; 0 leaves the leg's path as it was): before the
    controller, each tick computes its own reference row ``ref_table[tick0 + k]`` in place:
    :func:`posture_tick` (IMU ``sensordata`` at ``BC_QUAT``, ``BC_GYRO``; height from the
    controller's joint readings of the planned stance legs; state ``body_state``) and
    :func:`body_row` from the plan row ``plan[tick0 + k]`` (the last one after its end); with
    ``body_cfg[BC_LANDING]`` 1 also :func:`landing_update` (the controller's force and proximity
    readings) before the row and :func:`landing_row` in place of :func:`body_row`
    (hexapod_env.landing); with
    ``body_cfg[BC_FORCE_LOOP]`` 1, :func:`stance_force_tick` adds the stance force loop's
    offsets to the posture shift first (hexapod_env.stance_force); with
    ``body_cfg[BC_VELOCITY_FEEDBACK]`` 1, :func:`velocity_feedback_tick` first corrects the plan
    row (the support feet's x and y, on leg odometry: hexapod_env.velocity_feedback), and the
    corrected row is what the rest reads.
    """
    n_legs = state.shape[0]
    q = np.empty((n_legs, 3))
    qd = np.empty((n_legs, 3))
    force = np.empty(n_legs)
    gap = np.empty(n_legs)
    tau = np.empty((n_legs, 3))
    work = np.empty(WORK_SIZE)
    p = np.empty(3)
    q_true = np.empty(3)
    dt = cfg[C_DT]
    last_row = ref_table.shape[0] - 1
    lag_alpha = chain[X_LAG_ALPHA]
    dead = int(chain[X_DEAD_TICKS])
    latency = int(chain[X_SENSOR_TICKS])
    resolution = chain[X_RESOLUTION]
    pl1, pl2, pl3 = chain[X_PLANT], chain[X_PLANT + 1], chain[X_PLANT + 2]
    body_on = body_cfg[BC_ENABLED] > 0.5
    landing_on = body_on and body_cfg[BC_LANDING] > 0.5
    force_loop_on = body_on and body_cfg[BC_FORCE_LOOP] > 0.5
    feedback_on = body_on and body_cfg[BC_VELOCITY_FEEDBACK] > 0.5
    feedback_row = np.empty((n_legs, plan.shape[2]))
    jac = np.empty((3, 3))
    last_plan = plan.shape[0] - 1
    shift = np.zeros(n_legs)
    ticks, status = n_ticks, STATUS_OK
    for k in range(n_ticks):
        tick = tick0 + k  # the episode tick: reference row and the signal chain's rings
        row = min(tick, last_row)
        t = tick * dt
        for leg in range(n_legs):
            for j in range(3):
                q[leg, j] = qpos[qpos_adr[leg, j]]
                qd[leg, j] = qvel[dof_adr[leg, j]]
                if resolution > 0.0:  # a float floor: math.floor's int64 overflows
                    q[leg, j] = resolution * np.floor(q[leg, j] / resolution + 0.5)
            f = sensordata[force_adr[leg]] + sensor_cfg[K_FORCE_NOISE] * noise[k, leg, N_FORCE]
            force[leg] = min(max(f, -sensor_cfg[K_FORCE_MAX]), sensor_cfg[K_FORCE_MAX])
            raw = sensordata[range_adr[leg]]
            cos_down = -site_xmat[prox_site[leg], 8]
            if raw >= 0.0 and cos_down > 0.0:
                g = min(raw * cos_down - sensor_cfg[K_FOOT_RADIUS], sensor_cfg[K_PROX_MAX])
            else:
                g = sensor_cfg[K_PROX_MAX]
            g += sensor_cfg[K_PROX_AMPLITUDE] * math.sin(
                2.0 * math.pi * sensor_cfg[K_PROX_FREQUENCY] * t + sensor_cfg[K_PROX_PHASE]
            )
            gap[leg] = g + sensor_cfg[K_PROX_NOISE] * noise[k, leg, N_PROXIMITY]
        if latency > 0:
            slot = tick % sensor_buffer.shape[0]
            old = max(tick - latency, 0) % sensor_buffer.shape[0]
            for leg in range(n_legs):
                b = sensor_buffer[slot, leg]
                for j in range(3):
                    b[B_Q + j] = q[leg, j]
                    b[B_QD + j] = qd[leg, j]
                b[B_FORCE] = force[leg]
                b[B_GAP] = gap[leg]
                b = sensor_buffer[old, leg]
                for j in range(3):
                    q[leg, j] = b[B_Q + j]
                    qd[leg, j] = b[B_QD + j]
                force[leg] = b[B_FORCE]
                gap[leg] = b[B_GAP]
        if body_on:
            plan_row = plan[min(tick, last_plan)]
            if feedback_on:
                velocity_feedback_tick(
                    cfg, body_cfg, body_state, plan_row, q, qd, force, feedback_row, p, jac
                )
                plan_row = feedback_row
            posture_tick(cfg, body_cfg, body_state, plan_row, q, sensordata, shift, p)
            if force_loop_on:
                stance_force_tick(cfg, body_cfg, body_state, plan_row, force, shift)
            if landing_on:
                landing_update(cfg, body_cfg, body_state, plan_row, q, force, gap, shift, p)
                landing_row(cfg, body_cfg, body_state, plan_row, shift, ref_table[row])
            else:
                body_row(cfg, body_cfg, plan_row, shift, ref_table[row])
        controller_tick(
            cfg, gains, state, q, qd, force, gap, ref_table[row], mode, blend, command, tau, work
        )
        for leg in range(n_legs):
            power = 0.0
            for j in range(3):
                u = tau[leg, j]
                if dead > 0:
                    torque_buffer[tick % torque_buffer.shape[0], leg, j] = u
                    if tick >= dead:
                        u = torque_buffer[(tick - dead) % torque_buffer.shape[0], leg, j]
                    else:
                        u = 0.0
                if lag_alpha > 0.0:
                    actuator[leg, j] += lag_alpha * (u - actuator[leg, j])
                    u = actuator[leg, j]
                tau[leg, j] = u
                ctrl[act_adr[leg, j]] = u
                power += u * qvel[dof_adr[leg, j]]
                q_true[j] = qpos[qpos_adr[leg, j]]
            foot_position(pl1, pl2, pl3, q_true, p)
            err2 = 0.0
            for j in range(3):
                log[k, leg, L_FOOT + j] = p[j]
                log[k, leg, L_TAU + j] = tau[leg, j]
                diff = ref_table[row, leg, R_POS + j] - p[j]
                err2 += diff * diff
            acc[leg, A_ERROR] += math.sqrt(err2)
            acc[leg, A_WORK] += abs(power) * dt
            log[k, leg, L_FORCE] = force[leg]
            log[k, leg, L_GAP] = gap[leg]
            log[k, leg, L_LAW] = state[leg, S_LAW]
            log[k, leg, L_BLEND] = state[leg, S_BLEND]
            for m in range(4):
                log[k, leg, L_MASSES + m] = state[leg, S_MASSES + m]
            log[k, leg, L_POWER] = power
            for j in range(3):
                log[k, leg, L_Q + j] = q[leg, j]
                log[k, leg, L_GROUND + j] = site_xpos[prox_site[leg], j]
            log[k, leg, L_CONTACT] = sensordata[force_adr[leg]]
        if rail[RAIL_ENABLED] > 0.5:
            z = qpos[int(rail[RAIL_QPOS])]
            zd = qvel[int(rail[RAIL_DOF])]
            share = 1.0 - rail_schedule[row, SCHED_SHARE]
            ctrl[int(rail[RAIL_ACTUATOR])] = share * (
                rail[RAIL_MASS] * cfg[C_G] - rail[RAIL_KP] * z - rail[RAIL_KD] * zd
            )
            x = qpos[int(rail[RAIL_CARRIAGE_QPOS])]
            xd = qvel[int(rail[RAIL_CARRIAGE_DOF])]
            ctrl[int(rail[RAIL_CARRIAGE_ACTUATOR])] = rail[RAIL_CARRIAGE_KP] * (
                rail_schedule[row, SCHED_X] - x
            ) + rail[RAIL_CARRIAGE_KD] * (rail_schedule[row, SCHED_XD] - xd)
        mj_step_call(step_fn, model_ptr, data_ptr)
        status = _state_status(qpos, qvel, warnings)
        if status != STATUS_OK:
            ticks = k + 1
            break
    if ticks > 0 and obs.shape[0] > 0:
        step_observation(
            tick0 + ticks,
            qpos,
            qvel,
            qpos_adr,
            dof_adr,
            chain,
            sensor_buffer,
            log[ticks - 1],
            ref_table[min(tick0 + ticks - 1, last_row)],
            obs_low,
            obs_high,
            obs,
        )
    return ticks, status


@jit
def _state_status(qpos, qvel, warnings):
    """STATUS_NONFINITE when the state is not finite, STATUS_WARNING on a MuJoCo warning."""
    for i in range(qpos.shape[0]):
        if not math.isfinite(qpos[i]):
            return STATUS_NONFINITE
    for i in range(qvel.shape[0]):
        if not math.isfinite(qvel[i]):
            return STATUS_NONFINITE
    for i in range(warnings.shape[0]):
        if warnings[i] > 0:
            return STATUS_WARNING
    return STATUS_OK


def python_simulate(**callees):
    """:func:`simulate`'s own Python (``simulate.py_func``, run by the interpreter): the loop
    of the ``"python"`` backend, the same operations in the same order.

    Each compiled function the loop calls (``controller_tick``, ``posture_tick``,
    ``body_row``, ``foot_position``) runs as its own Python too, or as the callable given under
    its name in ``callees`` (same signature), e.g. a numpy oracle. ``step_fn`` may then be any
    Python callable ``step_fn(model_ptr, data_ptr)``.
    """
    compiled = {
        name: value
        for name, value in globals().items()
        if isinstance(value, numba.core.registry.CPUDispatcher)
        and name in simulate.py_func.__code__.co_names
    }
    unknown = set(callees) - set(compiled)
    if unknown:
        raise ValueError(
            f"simulate calls no compiled function named {sorted(unknown)} (it calls "
            f"{sorted(compiled)})"
        )
    namespace = dict(globals())
    namespace.update({name: function.py_func for name, function in compiled.items()})
    namespace.update(callees)
    code = simulate.py_func
    return types.FunctionType(code.__code__, namespace, code.__name__, code.__defaults__)


# --- the cache guard (hexapod_env.compiled.cache_guard) -----------------------------------------
@jit
def _cache_fingerprint():
    return FINGERPRINT


drop_stale_cache(globals())
