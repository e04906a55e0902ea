"""The episode's walk plan, compiled: the gait generator stepped tick by tick with its load
weights and the load shared among the feet.

Scalar forms of :class:`hexapod_env.gait_generator.GaitGenerator` (reset, then ``step`` per
row), its ``load_weight`` and :func:`hexapod_env.load_sharing.share_load`, which are their
oracle (the tests compare them); about 1000x faster than stepping the generator in Python.
:func:`hexapod_env.body_plan.plan_walk` packs the walk's parameters and calls
:func:`plan_into`.
"""

from __future__ import annotations

import math

import numpy as np

from hexapod_env.compiled.cache_guard import FINGERPRINT, drop_stale_cache, jit
from hexapod_env.gait import SWING_FREEZE

__all__ = ["plan_into"]


@jit
def _sinc(x):
    y = math.pi * (x if x != 0.0 else 1.0e-20)  # as np.sinc
    return math.sin(y) / y


@jit
def _flow_xy(px, py, vx, vy, w, s):
    """planar_flow of one point: (x, y) after s s."""
    th = w * s
    big_s = s * _sinc(th / math.pi)
    big_c = s * math.sin(th / 2.0) * _sinc(th / (2.0 * math.pi))
    dx = big_s * vx - big_c * vy
    dy = big_c * vx + big_s * vy
    qx, qy = px - dx, py - dy
    c, sn = math.cos(th), math.sin(th)
    return c * qx + sn * qy, -sn * qx + c * qy


@jit
def _set_ground_point(foot, vel, acc, leg, x, y, z, vx, vy, w):
    """A ground point at (x, y, z) with its velocity and acceleration (_ground_point_rates)."""
    foot[leg, 0], foot[leg, 1], foot[leg, 2] = x, y, z
    v0 = -vx + w * y
    v1 = -vy - w * x
    vel[leg, 0], vel[leg, 1], vel[leg, 2] = v0, v1, 0.0
    acc[leg, 0], acc[leg, 1], acc[leg, 2] = w * v1, -w * v0, 0.0


@jit
def _quintic_xy(p0, v0, a0, p1, v1, a1, duration, s):
    """_quintic then _quintic_eval of one coordinate: (pos, vel, acc) at s."""
    T = duration
    v0, v1, a0, a1 = v0 * T, v1 * T, a0 * T * T, a1 * T * T
    c0, c1, c2 = p0, v0, a0 / 2.0
    d = p1 - (c0 + c1 + c2)
    dv = v1 - (c1 + 2.0 * c2)
    da = a1 - 2.0 * c2
    c3 = 10.0 * d - 4.0 * dv + 0.5 * da
    c4 = -15.0 * d + 7.0 * dv - da
    c5 = 6.0 * d - 3.0 * dv + 0.5 * da
    pos = c0 + s * (c1 + s * (c2 + s * (c3 + s * (c4 + s * c5))))
    vel = c1 + s * (2 * c2 + s * (3 * c3 + s * (4 * c4 + s * 5 * c5)))
    acc = 2 * c2 + s * (6 * c3 + s * (12 * c4 + s * 20 * c5))
    return pos, vel / duration, acc / duration**2


@jit
def _blended_xy(p0, v0, p1, v1, remaining, elapsed, blend, t):
    """One axis of a ``"paper"`` swing with its blends (GaitGenerator's ``_blended``): over the
    first ``blend`` s a constant acceleration from the lift-off velocity to a constant speed,
    over the last ``blend`` s one onto the touchdown velocity ``v1``; inside the landing blend,
    the cubic from (p0, v0) to (p1, v1) over ``remaining`` s. (pos, vel, acc) ``t`` s on."""
    if remaining > blend * (1.0 + 1e-9):
        b_in = max(blend - elapsed, 0.0)  # what is left of the lift-off blend
        vc = (p1 - p0 - 0.5 * v0 * b_in - 0.5 * v1 * blend) / (remaining - 0.5 * b_in - 0.5 * blend)
        a_in = (vc - v0) / b_in if b_in > 0.0 else 0.0
        a_out = (v1 - vc) / blend
        t1 = min(t, b_in)
        t2 = min(max(t - b_in, 0.0), remaining - blend - b_in)
        u = max(t - (remaining - blend), 0.0)
        pos = p0 + v0 * t1 + 0.5 * a_in * t1 * t1 + vc * (t2 + u) + 0.5 * a_out * u * u
        if t < b_in:
            return pos, v0 + a_in * t, a_in
        if u > 0.0:
            return pos, vc + a_out * u, a_out
        return pos, vc, 0.0
    h = remaining
    c2 = (3.0 * (p1 - p0) - (2.0 * v0 + v1) * h) / (h * h)
    c3 = (-2.0 * (p1 - p0) + (v0 + v1) * h) / (h * h * h)
    return (
        p0 + v0 * t + c2 * t * t + c3 * t * t * t,
        v0 + 2.0 * c2 * t + 3.0 * c3 * t * t,
        2.0 * c2 + 6.0 * c3 * t,
    )


@jit
def _ramp(speed, target, limits, t, line, out):
    """The body twist ``t`` s from ``speed`` towards ``target`` under the acceleration
    ``limits`` (3,): per axis clipped (``line`` False, each component at its own limit) or
    along the straight line to the target (``line`` True: the components arrive together, so
    the ramp between two commands stays on the segment that joins them)."""
    if line:
        scale = 1.0
        for j in range(3):
            gap = abs(target[j] - speed[j])
            lim = limits[j] * t
            if gap > lim:
                scale = min(scale, lim / gap)
        for j in range(3):
            out[j] = speed[j] + (target[j] - speed[j]) * scale
    else:
        for j in range(3):
            lim = limits[j] * t
            out[j] = speed[j] + min(max(target[j] - speed[j], -lim), lim)


@jit
def _share_load_into(weight, w, foot, out, com_x=0.0, com_y=0.0):
    """share_load(weight, w, foot[:, :2], (com_x, com_y)) into ``out``."""
    n = w.shape[0]
    total = 0.0
    nonzero = 0
    for i in range(n):
        w[i] = max(w[i], 0.0)
        total += w[i]
        if w[i] != 0.0:
            nonzero += 1
    if total <= 0.0:
        out[:] = 0.0
        return
    for i in range(n):
        out[i] = weight * w[i] / total
    if nonzero >= 3:
        a = np.empty((3, n))
        for i in range(n):
            a[0, i], a[1, i], a[2, i] = 1.0, foot[i, 0], foot[i, 1]
        adat = (a * w) @ a.T
        if np.linalg.cond(adat) < 1e8:
            lam = np.linalg.solve(adat, np.array([weight, weight * com_x, weight * com_y]))
            for i in range(n):
                out[i] = w[i] * (a[0, i] * lam[0] + a[1, i] * lam[1] + a[2, i] * lam[2])
    negative = False
    for i in range(n):
        if out[i] < 0.0:
            negative = True
    if negative:
        total = 0.0
        for i in range(n):
            out[i] = max(out[i], 0.0)
            total += out[i]
        scale = weight / total
        for i in range(n):
            out[i] *= scale


@jit
def plan_into(
    p,
    offsets,
    neutral,
    command,
    position,
    velocity,
    acceleration,
    stance,
    cycle_out,
    load,
    speed_out,
):
    """GaitGenerator reset + step per row, its load weights and share_load; see plan_walk.

    ``p``: stand_time, period, duty, acceleration, yaw_acceleration, lift_height, smooth (1/0),
    load_ramp, weight, dt, com_x, com_y, line ramp (1/0), touchdown_lead, stand_still (1/0),
    steep landing lift (1/0: ``WalkParams.lift_profile``), the paper shape's swing blend
    (``WalkParams.swing_blend``, 0 for the smooth shape).
    ``command`` (T, 3):
    the commanded (vx, vy, yaw rate) in force during the step to row k
    (``GaitGenerator.set_command`` before its step k)."""
    stand, period, duty = p[0], p[1], p[2]
    lim_xy, lim_w, lift, smooth, load_ramp, weight, dt = p[3], p[4], p[5], p[6], p[7], p[8], p[9]
    com_x, com_y, line, lead = p[10], p[11], p[12] > 0.5, p[13]
    still = p[14] > 0.5
    steep = p[15] > 0.5
    swing_time = (1.0 - duty) * period
    lift_time = swing_time * (1.0 - lead)  # the lift ends this long after lift-off
    blend_time = p[16] * swing_time  # the paper shape's blends at lift-off and touchdown, s
    support_time = duty * period
    swing_end = 1.0 - duty
    n_legs = offsets.shape[0]
    foot = neutral.copy()
    fvel = np.zeros((n_legs, 3))
    facc = np.zeros((n_legs, 3))
    before = np.empty((n_legs, 3))
    swinging = np.zeros(n_legs, dtype=np.bool_)
    has_swung = np.zeros(n_legs, dtype=np.bool_)
    holding = np.zeros(n_legs, dtype=np.bool_)
    phase = offsets.copy()
    new_phase = np.empty(n_legs)
    s_prog = np.zeros(n_legs)
    target = np.zeros((n_legs, 3))
    tvel = np.zeros((n_legs, 3))
    tacc = np.zeros((n_legs, 3))
    z_level = foot[:, 2].copy()
    speed = np.zeros(3)
    limits = np.array([lim_xy, lim_xy, lim_w])
    wts = np.empty(n_legs)
    time = 0.0
    walking = False
    ramp_time = load_ramp * support_time
    ramped = np.empty(3)
    at = np.empty(3)
    for k in range(position.shape[0]):
        target_k = command[k]
        if k > 0:  # GaitGenerator.step(dt)
            time += dt
            walk_now = time > stand + 1e-12
            held = False
            if still:
                for leg in range(n_legs):
                    held = held or holding[leg]
            if walk_now and not held:
                _ramp(speed, target_k, limits, dt, line, ramped)
                for j in range(3):
                    speed[j] = ramped[j]
            vx, vy, w = speed[0], speed[1], speed[2]
            before[:] = foot
            for leg in range(n_legs):
                if not swinging[leg]:
                    x, y = _flow_xy(foot[leg, 0], foot[leg, 1], vx, vy, w, dt)
                    _set_ground_point(foot, fvel, facc, leg, x, y, foot[leg, 2], vx, vy, w)
            if walk_now:
                start = not walking
                walking = True
                any_swing = False
                idle = still
                for j in range(3):
                    idle = idle and target_k[j] == 0.0 and speed[j] == 0.0
                hold_from = 1.0 - load_ramp  # the support progress where the load ramps out
                for leg in range(n_legs):
                    new_phase[leg] = ((time - stand) / period + offsets[leg]) % 1.0
                    if start:
                        wrapped = offsets[leg] == 0.0
                    else:
                        wrapped = new_phase[leg] < phase[leg] - 0.5
                    if still and not swinging[leg] and not start:
                        if load_ramp > 0.0:  # entering the end of its support
                            sigma0 = (phase[leg] - swing_end) / duty
                            sigma1 = (new_phase[leg] - swing_end) / duty
                            crossing = sigma0 < hold_from <= sigma1
                        else:
                            crossing = wrapped
                        if crossing:
                            holding[leg] = idle
                    if wrapped and not swinging[leg] and not holding[leg]:  # lift-off
                        since = min(new_phase[leg] * period, dt)
                        x, y = _flow_xy(before[leg, 0], before[leg, 1], vx, vy, w, dt - since)
                        _set_ground_point(foot, fvel, facc, leg, x, y, before[leg, 2], vx, vy, w)
                        z_level[leg] = before[leg, 2]
                        s_prog[leg] = 0.0
                        swinging[leg] = True
                        has_swung[leg] = True
                    phase[leg] = new_phase[leg]
                    any_swing = any_swing or swinging[leg]
                if any_swing:
                    for leg in range(n_legs):
                        if not swinging[leg]:
                            continue
                        s_new = min(new_phase[leg] / swing_end, 1.0)
                        # GaitGenerator._swing_to for this leg
                        s0 = s_prog[leg]
                        t_left = (1.0 - s0) * swing_time
                        if s0 <= 1.0 - SWING_FREEZE:
                            _ramp(speed, target_k, limits, t_left, line, at)
                            if held:  # the body waits for the held legs: no ramp yet
                                for j in range(3):
                                    at[j] = speed[j]
                            x, y = _flow_xy(
                                neutral[leg, 0],
                                neutral[leg, 1],
                                at[0],
                                at[1],
                                at[2],
                                -support_time / 2.0,
                            )
                            _set_ground_point(
                                target, tvel, tacc, leg, x, y, neutral[leg, 2], at[0], at[1], at[2]
                            )
                        remaining = max((1.0 - s0) * swing_time, 1e-9)
                        local = min(max((s_new - s0) / max(1.0 - s0, 1e-12), 0.0), 1.0)
                        for j in range(2):
                            if smooth > 0.5:
                                pos, vel, acc = _quintic_xy(
                                    foot[leg, j],
                                    fvel[leg, j],
                                    facc[leg, j],
                                    target[leg, j],
                                    tvel[leg, j],
                                    tacc[leg, j],
                                    remaining,
                                    local,
                                )
                            elif blend_time > 0.0:
                                pos, vel, acc = _blended_xy(
                                    foot[leg, j],
                                    fvel[leg, j],
                                    target[leg, j],
                                    tvel[leg, j],
                                    remaining,
                                    s0 * swing_time,
                                    blend_time,
                                    local * remaining,
                                )
                            else:
                                vel = (target[leg, j] - foot[leg, j]) / remaining
                                pos = foot[leg, j] + vel * local * remaining
                                acc = 0.0
                            foot[leg, j], fvel[leg, j], facc[leg, j] = pos, vel, acc
                        sz = min(s_new / (1.0 - lead), 1.0)
                        if smooth > 0.5 and steep:  # gait.lift_bump's "steep_landing"
                            norm = 1.0 / 0.03456  # 1 / max of s^3 (1 - s)^2, at s = 0.6
                            bump = norm * sz**3.0 * (1 - sz) ** 2.0
                            dbump = norm * sz**2.0 * (1 - sz) * (3 - 5 * sz)
                            ddbump = norm * sz * (6 - 24 * sz + 20 * sz**2.0)
                        elif smooth > 0.5:
                            bump = 64.0 * sz**3.0 * (1 - sz) ** 3.0
                            dbump = 192.0 * sz**2.0 * (1 - sz) ** 2.0 * (1 - 2 * sz)
                            ddbump = 384.0 * sz * (1 - sz) * (1 - 5 * sz + 5 * sz**2.0)
                        else:
                            bump = math.sin(math.pi * sz)
                            dbump = math.pi * math.cos(math.pi * sz)
                            ddbump = -(math.pi**2) * math.sin(math.pi * sz)
                        foot[leg, 2] = z_level[leg] + lift * bump
                        fvel[leg, 2] = lift * dbump / lift_time
                        facc[leg, 2] = lift * ddbump / lift_time**2
                        if s_new >= 1.0:  # touchdown exactly on the plan's end
                            for j in range(3):
                                foot[leg, j] = target[leg, j]
                                fvel[leg, j] = tvel[leg, j]
                                facc[leg, j] = tacc[leg, j]
                            foot[leg, 2] = z_level[leg]
                            fvel[leg, 2] = 0.0
                            facc[leg, 2] = 0.0
                        s_prog[leg] = s_new
                    for leg in range(n_legs):
                        if swinging[leg] and new_phase[leg] >= swing_end:
                            # the rest of the tick after touchdown is support
                            s = (new_phase[leg] - swing_end) * period
                            x, y = _flow_xy(foot[leg, 0], foot[leg, 1], vx, vy, w, s)
                            _set_ground_point(foot, fvel, facc, leg, x, y, foot[leg, 2], vx, vy, w)
                            swinging[leg] = False
        # GaitGenerator.load_weight
        for leg in range(n_legs):
            if not walking:
                if ramp_time == 0.0:
                    wts[leg] = 1.0
                elif offsets[leg] == 0.0:
                    wts[leg] = min(max((stand - time) / ramp_time, 0.0), 1.0)
                else:
                    wts[leg] = 1.0
            elif holding[leg]:
                wts[leg] = 1.0
            elif load_ramp == 0.0:
                wts[leg] = 0.0 if swinging[leg] else 1.0
            elif swinging[leg]:
                wts[leg] = 0.0
            else:
                sigma = (phase[leg] - (1.0 - duty)) / duty
                if sigma >= 0.0:
                    ramp_in = min(max(sigma / load_ramp, 0.0), 1.0)
                    ramp_out = min(max((1.0 - sigma) / load_ramp, 0.0), 1.0)
                    wts[leg] = (ramp_in if has_swung[leg] else 1.0) * ramp_out
                else:
                    wts[leg] = 1.0
        _share_load_into(weight, wts, foot, load[k], com_x, com_y)
        for leg in range(n_legs):
            for j in range(3):
                position[k, leg, j] = foot[leg, j]
                velocity[k, leg, j] = fvel[leg, j]
                acceleration[k, leg, j] = facc[leg, j]
            stance[k, leg] = not swinging[leg]
            cycle_out[k, leg] = phase[leg]
        for j in range(3):
            speed_out[k, j] = speed[j]


# --- the cache guard (hexapod_env.compiled.cache_guard) -----------------------------------------
@jit
def _cache_fingerprint():
    return FINGERPRINT


drop_stale_cache(globals())
