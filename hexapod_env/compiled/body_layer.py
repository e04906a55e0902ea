"""The hexapod's body layer inside the compiled 1 kHz loop: posture from the IMU and the feet,
and each tick's reference row from the plan.

Scalar forms of :class:`hexapod_env.posture.PostureController` (on
:func:`hexapod_env.body_frames.attitude_from_quaternion` and
:func:`~hexapod_env.body_frames.body_height_from_feet`) and of the planned foot taken into each
leg's paper frame and through the analytic IK
(:func:`hexapod_env.kinematics.joint_space_reference`); :class:`hexapod_env.simulation.BodyLayer`
describes the layer, the tests compare the two. Arrays: ``body_cfg`` (columns ``BC_*``),
``body_state`` (``BS_*``), plan rows (n_legs, PLAN_SIZE) (``PL_*``), reference rows (``R_*``).
"""

from __future__ import annotations

import math

from hexapod_env.compiled.cache_guard import FINGERPRINT, drop_stale_cache, jit
from hexapod_env.compiled.leg_model import fk_jacobian, foot_position, joint_space_reference
from hexapod_env.layout import (
    BC_APPROACH_GAP,
    BC_APPROACH_LEAD,
    BC_FOOT_DEPTH,
    BC_FOOT_RADIUS,
    BC_FORCE_DECAY,
    BC_FORCE_GAIN,
    BC_FORCE_LIMIT,
    BC_GYRO,
    BC_HAND_OVER,
    BC_HIPS,
    BC_KD_PITCH,
    BC_KD_ROLL,
    BC_KI_HEIGHT,
    BC_KI_PITCH,
    BC_KI_ROLL,
    BC_KP_HEIGHT,
    BC_KP_PITCH,
    BC_KP_ROLL,
    BC_LAND_FORCE,
    BC_LAND_FROM,
    BC_LANDING,
    BC_LOAD_RAMP,
    BC_MAX_SHIFT,
    BC_NOMINAL_HEIGHT,
    BC_PRESS_DEPTH,
    BC_PROXIMITY_ALPHA,
    BC_PROXIMITY_FROM,
    BC_PROXIMITY_RANGE,
    BC_QUAT,
    BC_SEARCH_DEPTH,
    BC_SEARCH_SPEED,
    BC_SWING_FRACTION,
    BC_SWING_FREEZE,
    BC_SWING_TIME,
    BC_VF_CONTACT_FORCE,
    BC_VF_DECAY,
    BC_VF_GAIN,
    BC_VF_LIMIT_LINEAR,
    BC_VF_LIMIT_YAW,
    BC_VF_OFFSET_LIMIT,
    BS_CAP,
    BS_FORCE_OFFSET,
    BS_GROUND,
    BS_HEIGHT,
    BS_INTEGRAL,
    BS_LANDED,
    BS_LIFT,
    BS_PITCH,
    BS_ROLL,
    BS_SEARCH,
    BS_SINCE,
    BS_TARGET,
    BS_VF_CORRECTION,
    BS_VF_LIFT,
    BS_VF_OFFSET,
    BS_WAS_STANCE,
    C_DT,
    C_L1,
    C_L2,
    C_L3,
    PL_ACC,
    PL_CYCLE,
    PL_LOAD,
    PL_POS,
    PL_STANCE,
    PL_VEL,
    R_CYCLE,
    R_LOAD,
    R_PHASE,
    R_POS,
    R_SHIFT,
)

__all__ = [
    "body_row",
    "landing_row",
    "landing_update",
    "posture_tick",
    "stance_force_tick",
    "velocity_feedback_tick",
]

_SUPPORT, _SWING = 2.0, 1.0  # hexapod_env.reference.Phase
NO_CAP = 1.0e9  # m, hexapod_env.landing.NO_CAP
MIN_SPREAD = 1e-4  # m^2, hexapod_env.velocity_feedback.MIN_SPREAD
REACH_SHARE = 0.995  # a landing reference stays within this share of l2 + l3 from joint 2


@jit
def _smoothstep(s):
    """hexapod_env.landing.smoothstep: (b, db/ds, d2b/ds2) of ``b = 3 s^2 - 2 s^3``."""
    return 3.0 * s * s - 2.0 * s * s * s, 6.0 * s * (1.0 - s), 6.0 - 12.0 * s


@jit
def _leg_row(cfg, pr, px, py, pz, vz, az, shift, r):
    """One leg's reference row ``r`` from its plan row ``pr``: the paper-frame foot (px, py,
    pz) with the plan's x, y rates (flipped into the paper frame) and the z rates given, its IK
    with the controller's leg model, the planned phase and cycle, and the posture ``shift``."""
    joint_space_reference(
        cfg[C_L1],
        cfg[C_L2],
        cfg[C_L3],
        px,
        py,
        pz,
        pr[PL_VEL],
        pr[PL_VEL + 1] * -1.0,
        vz,
        pr[PL_ACC],
        pr[PL_ACC + 1] * -1.0,
        az,
        r,
    )
    r[R_POS], r[R_POS + 1], r[R_POS + 2] = px, py, pz
    r[R_PHASE] = _SUPPORT if pr[PL_STANCE] > 0.5 else _SWING
    r[R_CYCLE] = pr[PL_CYCLE]
    r[R_SHIFT] = shift


@jit
def body_row(cfg, body_cfg, plan_row, shift, ref):
    """The reference row (n_legs, REF_SIZE) of a tick from its plan row (n_legs, PLAN_SIZE) and
    the posture shift (n_legs,): the planned foot in each leg's paper frame
    (``p_leg = diag(1, -1, -1) (p_body - hip)``) plus the shift on z, its IK with the
    controller's leg model (``cfg``), the planned phase, cycle and load."""
    for leg in range(ref.shape[0]):
        pr = plan_row[leg]
        hip = BC_HIPS + 3 * leg
        px = pr[PL_POS] - body_cfg[hip]
        py = (pr[PL_POS + 1] - body_cfg[hip + 1]) * -1.0
        pz = (pr[PL_POS + 2] - body_cfg[hip + 2]) * -1.0 + shift[leg]
        vz, az = pr[PL_VEL + 2] * -1.0, pr[PL_ACC + 2] * -1.0
        _leg_row(cfg, pr, px, py, pz, vz, az, shift[leg], ref[leg])
        ref[leg, R_LOAD] = pr[PL_LOAD]


@jit
def posture_tick(cfg, body_cfg, body_state, plan_row, q, sensordata, shift, p):
    """posture.PostureController.update on the IMU (attitude_from_quaternion, gyro) and the height
    from the stance feet (body_height_from_feet, FK of the joint readings ``q``): writes the
    per-leg shift (n_legs,) and the body state (integrators, estimates)."""
    qa = int(body_cfg[BC_QUAT])
    w, x, y, z = sensordata[qa], sensordata[qa + 1], sensordata[qa + 2], sensordata[qa + 3]
    roll = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2.0 * (w * y - z * x))))
    ga = int(body_cfg[BC_GYRO])
    roll_rate, pitch_rate = sensordata[ga], sensordata[ga + 1]
    # world z of body-frame vectors: row 2 of Ry(pitch) Rx(roll)
    cr, sr, cp, sp = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch)
    up0, up1, up2 = -sp, cp * sr, cp * cr
    l1, l2, l3 = cfg[C_L1], cfg[C_L2], cfg[C_L3]
    total = 0.0
    count = 0
    for leg in range(shift.shape[0]):
        if plan_row[leg, PL_STANCE] > 0.5:
            foot_position(l1, l2, l3, q[leg], p)
            hip = BC_HIPS + 3 * leg
            fx = p[0] + body_cfg[hip]
            fy = p[1] * -1.0 + body_cfg[hip + 1]
            fz = p[2] * -1.0 + body_cfg[hip + 2]
            total += fx * up0 + fy * up1 + fz * up2
            count += 1
    dt = cfg[C_DT]
    if count > 0:
        height = -(total / count) + body_cfg[BC_FOOT_RADIUS]
        e0 = body_cfg[BC_NOMINAL_HEIGHT] - height
    else:
        height = math.nan
        e0 = 0.0
    i0 = body_state[BS_INTEGRAL]
    i1 = body_state[BS_INTEGRAL + 1]
    i2 = body_state[BS_INTEGRAL + 2]
    t0, t1, t2 = i0 + e0 * dt, i1 + roll * dt, i2 + pitch * dt
    kp0, kp1, kp2 = body_cfg[BC_KP_HEIGHT], body_cfg[BC_KP_ROLL], body_cfg[BC_KP_PITCH]
    ki0, ki1, ki2 = body_cfg[BC_KI_HEIGHT], body_cfg[BC_KI_ROLL], body_cfg[BC_KI_PITCH]
    d1 = body_cfg[BC_KD_ROLL] * roll_rate
    d2 = body_cfg[BC_KD_PITCH] * pitch_rate
    u0 = kp0 * e0 + ki0 * t0 + 0.0
    u1 = kp1 * roll + ki1 * t1 + d1
    u2 = kp2 * pitch + ki2 * t2 + d2
    limit = body_cfg[BC_MAX_SHIFT]
    inside = True
    for leg in range(shift.shape[0]):
        hip = BC_HIPS + 3 * leg
        shift[leg] = u0 + body_cfg[hip] * u2 - body_cfg[hip + 1] * u1
        if abs(shift[leg]) > limit:
            inside = False
    if inside:
        body_state[BS_INTEGRAL], body_state[BS_INTEGRAL + 1] = t0, t1
        body_state[BS_INTEGRAL + 2] = t2
    else:  # anti-windup: the integrators stay where they were
        u0 = kp0 * e0 + ki0 * i0 + 0.0
        u1 = kp1 * roll + ki1 * i1 + d1
        u2 = kp2 * pitch + ki2 * i2 + d2
        for leg in range(shift.shape[0]):
            hip = BC_HIPS + 3 * leg
            shift[leg] = u0 + body_cfg[hip] * u2 - body_cfg[hip + 1] * u1
    for leg in range(shift.shape[0]):
        shift[leg] = min(max(shift[leg], -limit), limit)
    body_state[BS_HEIGHT] = height
    body_state[BS_ROLL] = roll
    body_state[BS_PITCH] = pitch


@jit
def _carried_load(body_cfg, body_state, plan_row, leg):
    """The planned load of a foot that carries (planned in support with a planned load;
    landed, its load ramped in as :func:`landing_row` does, with the sensed landing), or -1."""
    load = plan_row[leg, PL_LOAD]
    if not (plan_row[leg, PL_STANCE] > 0.5 and load > 0.0):
        return -1.0
    if body_cfg[BC_LANDING] > 0.5:
        if not body_state[BS_LANDED + leg] > 0.5:
            return -1.0
        ramp = body_cfg[BC_LOAD_RAMP]
        if ramp > 0.0:
            load *= min(body_state[BS_SINCE + leg] / ramp, 1.0)
    return load


@jit
def stance_force_tick(cfg, body_cfg, body_state, plan_row, force, shift):
    """hexapod_env.stance_force.StanceForceLoop.update on the feet that carry (planned in
    support with a planned load; landed, with the sensed landing, their load ramped in as
    :func:`landing_row` does), their measured ``force`` and planned loads; the offsets are
    added to the posture ``shift`` in place."""
    n = shift.shape[0]
    gain, limit = body_cfg[BC_FORCE_GAIN], body_cfg[BC_FORCE_LIMIT]
    dt = cfg[C_DT]
    total = 0.0
    count = 0
    for leg in range(n):
        load = _carried_load(body_cfg, body_state, plan_row, leg)
        dz = body_state[BS_FORCE_OFFSET + leg]
        if load >= 0.0:
            dz = dz - gain * (force[leg] - load) * dt
            total += dz
            count += 1
        else:
            dz = dz * body_cfg[BC_FORCE_DECAY]
        body_state[BS_FORCE_OFFSET + leg] = dz
    mean = total / count if count > 0 else 0.0
    for leg in range(n):
        dz = body_state[BS_FORCE_OFFSET + leg]
        if _carried_load(body_cfg, body_state, plan_row, leg) >= 0.0:
            dz -= mean
        dz = min(max(dz, -limit), limit)
        body_state[BS_FORCE_OFFSET + leg] = dz
        shift[leg] += dz


@jit
def landing_update(cfg, body_cfg, body_state, plan_row, q, force, gap, shift, p):
    """hexapod_env.landing.SensedLanding.update, leg by leg: the landing state from the planned
    stance and cycle phase, the feet's paper z from the joint readings ``q`` (the controller's
    leg model), the measured foot ``force`` and proximity ``gap`` and the posture ``shift``."""
    l1, l2, l3 = cfg[C_L1], cfg[C_L2], cfg[C_L3]
    depth = body_cfg[BC_FOOT_DEPTH]
    limit = body_cfg[BC_SEARCH_DEPTH]
    for leg in range(shift.shape[0]):
        stance = plan_row[leg, PL_STANCE] > 0.5
        was = body_state[BS_WAS_STANCE + leg] > 0.5
        s = min(plan_row[leg, PL_CYCLE] / body_cfg[BC_SWING_FRACTION], 1.0)
        foot_position(l1, l2, l3, q[leg], p)
        fz = p[2]
        landed = body_state[BS_LANDED + leg] > 0.5
        if was and not stance:  # lift-off
            body_state[BS_LIFT + leg] = body_state[BS_GROUND + leg] - depth
            body_state[BS_TARGET + leg] = body_state[BS_LIFT + leg]
            landed = False
        if (
            not stance
            and s >= body_cfg[BC_PROXIMITY_FROM]
            and s < body_cfg[BC_SWING_FREEZE]
            and gap[leg] < body_cfg[BC_PROXIMITY_RANGE]
        ):
            estimate = fz + gap[leg] - (depth + shift[leg])
            target = body_state[BS_TARGET + leg]
            target = target + body_cfg[BC_PROXIMITY_ALPHA] * (estimate - target)
            body_state[BS_TARGET + leg] = min(max(target, -limit), limit)
        if stance and not was:  # the planned touchdown
            body_state[BS_SEARCH + leg] = body_state[BS_TARGET + leg]
        contact = force[leg] > body_cfg[BC_LAND_FORCE]
        if not landed and contact and (stance or s >= body_cfg[BC_LAND_FROM]):
            found = min(max(fz - shift[leg] + body_cfg[BC_PRESS_DEPTH] - depth, -limit), limit)
            body_state[BS_GROUND + leg] = depth + found
            body_state[BS_SINCE + leg] = 0.0
            landed = True
        else:
            if landed:
                body_state[BS_SINCE + leg] += cfg[C_DT]
            elif stance:
                body_state[BS_SEARCH + leg] = min(
                    body_state[BS_SEARCH + leg] + body_cfg[BC_SEARCH_SPEED] * cfg[C_DT], limit
                )
        body_state[BS_LANDED + leg] = 1.0 if landed else 0.0
        if (
            not landed
            and (stance or s >= body_cfg[BC_LAND_FROM])
            and gap[leg] < body_cfg[BC_APPROACH_GAP]
        ):
            body_state[BS_CAP + leg] = fz - shift[leg] + body_cfg[BC_APPROACH_LEAD]
        else:
            body_state[BS_CAP + leg] = NO_CAP
        body_state[BS_WAS_STANCE + leg] = 1.0 if stance else 0.0


@jit
def landing_row(cfg, body_cfg, body_state, plan_row, shift, ref):
    """:func:`body_row` with the sensed landing (hexapod_env.landing.SensedLanding.z_rows and
    .loads): the same row, each leg's paper z (with its rates, so one IK) from the landing state,
    and the planned loads of the landed feet only."""
    l1, l2, l3 = cfg[C_L1], cfg[C_L2], cfg[C_L3]
    depth = body_cfg[BC_FOOT_DEPTH]
    swing_time = body_cfg[BC_SWING_TIME]
    speed = body_cfg[BC_SEARCH_SPEED]
    reach = REACH_SHARE * (l2 + l3)
    ramp = body_cfg[BC_LOAD_RAMP]
    total = 0.0
    carried = 0.0
    for leg in range(ref.shape[0]):
        pr = plan_row[leg]
        r = ref[leg]
        stance = pr[PL_STANCE] > 0.5
        landed = body_state[BS_LANDED + leg] > 0.5
        share = min(body_state[BS_SINCE + leg] / ramp, 1.0) if ramp > 0.0 else 1.0
        load = pr[PL_LOAD] * share
        total += load
        if stance and landed:
            carried += load
            r[R_LOAD] = load
        else:
            r[R_LOAD] = 0.0
        hip = BC_HIPS + 3 * leg
        px = pr[PL_POS] - body_cfg[hip]
        py = (pr[PL_POS + 1] - body_cfg[hip + 1]) * -1.0
        if landed:
            z, vz, az = body_state[BS_GROUND + leg], 0.0, 0.0
        elif stance:
            search = body_state[BS_SEARCH + leg]
            z = depth + search
            moving = search < body_cfg[BC_SEARCH_DEPTH]
            vz, az = (speed if moving else 0.0), 0.0
        else:
            s = min(pr[PL_CYCLE] / body_cfg[BC_SWING_FRACTION], 1.0)
            b, db, ddb = _smoothstep(s)
            lift = body_state[BS_LIFT + leg]
            span = body_state[BS_TARGET + leg] - lift
            z = (pr[PL_POS + 2] - body_cfg[hip + 2]) * -1.0 + lift + span * b
            vz = pr[PL_VEL + 2] * -1.0 + span * db / swing_time
            az = pr[PL_ACC + 2] * -1.0 + span * ddb / (swing_time * swing_time)
        if z > body_state[BS_CAP + leg]:
            z, vz, az = body_state[BS_CAP + leg], 0.0, 0.0
        pz = z + shift[leg]
        # inside the leg's reach: 99.5 % of l2 + l3 from joint 2
        deepest = l1 + math.sqrt(max(reach * reach - px * px - py * py, 0.0))
        if pz > deepest:
            pz, vz, az = deepest, 0.0, 0.0
        _leg_row(cfg, pr, px, py, pz, vz, az, shift[leg], r)
    if body_cfg[BC_HAND_OVER] > 0.5:  # the shares of the feet not down go to the landed ones
        for leg in range(ref.shape[0]):
            if carried > 0.0:
                ref[leg, R_LOAD] *= total / carried
            else:  # none landed: as planned
                ref[leg, R_LOAD] = plan_row[leg, PL_LOAD]


@jit
def velocity_feedback_tick(cfg, body_cfg, body_state, plan_row, q, qd, force, out_row, p, jac):
    """hexapod_env.velocity_feedback.VelocityFeedback.update: the twist error on leg odometry
    (the support feet in contact, their body-frame velocity ``J(q) qd`` of the joint readings
    against the plan), the correction, the feet's offsets; ``out_row`` (n_legs, PLAN_SIZE) is
    ``plan_row`` with the offsets added to the x and y positions and their rates to the x and y
    velocities."""
    n = plan_row.shape[0]
    dt = cfg[C_DT]
    # the fit's sums over the support feet in contact (mismatch m, planned position p)
    count = 0
    sm0 = sm1 = sp0 = sp1 = 0.0
    walking = True
    any_stance = False
    moving = False
    for leg in range(n):
        pr = plan_row[leg]
        if pr[PL_STANCE] > 0.5:
            any_stance = True
            if abs(pr[PL_VEL]) > 1e-9 or abs(pr[PL_VEL + 1]) > 1e-9:
                moving = True
    if any_stance:
        walking = moving
    u0 = body_state[BS_VF_CORRECTION]
    u1 = body_state[BS_VF_CORRECTION + 1]
    u2 = body_state[BS_VF_CORRECTION + 2]
    if walking:
        for leg in range(n):  # the mismatch of each support foot in contact, into out_row
            pr = plan_row[leg]
            out_row[leg, PL_STANCE] = 0.0
            if pr[PL_STANCE] > 0.5 and force[leg] > body_cfg[BC_VF_CONTACT_FORCE]:
                fk_jacobian(cfg, q[leg], p, jac)
                v0 = jac[0, 0] * qd[leg, 0] + jac[0, 1] * qd[leg, 1] + jac[0, 2] * qd[leg, 2]
                v1 = jac[1, 0] * qd[leg, 0] + jac[1, 1] * qd[leg, 1] + jac[1, 2] * qd[leg, 2]
                out_row[leg, PL_STANCE] = 1.0
                out_row[leg, PL_VEL] = v0 - pr[PL_VEL]
                out_row[leg, PL_VEL + 1] = -v1 - pr[PL_VEL + 1]
                sm0 += out_row[leg, PL_VEL]
                sm1 += out_row[leg, PL_VEL + 1]
                sp0 += pr[PL_POS]
                sp1 += pr[PL_POS + 1]
                count += 1
        if count >= 2:
            mm0, mm1, mp0, mp1 = sm0 / count, sm1 / count, sp0 / count, sp1 / count
            num = 0.0
            spread = 0.0
            for leg in range(n):
                if out_row[leg, PL_STANCE] > 0.5:
                    pr = plan_row[leg]
                    dm0 = out_row[leg, PL_VEL] - mm0
                    dm1 = out_row[leg, PL_VEL + 1] - mm1
                    dp0 = pr[PL_POS] - mp0
                    dp1 = pr[PL_POS + 1] - mp1
                    num += dm0 * dp1 - dm1 * dp0
                    spread += dp0 * dp0 + dp1 * dp1
            dw = num / spread if spread > MIN_SPREAD else 0.0
            e0 = -mm0 + dw * mp1
            e1 = -mm1 - dw * mp0
            gain = body_cfg[BC_VF_GAIN]
            lin, yaw = body_cfg[BC_VF_LIMIT_LINEAR], body_cfg[BC_VF_LIMIT_YAW]
            u0 = min(max(u0 - gain * e0 * dt, -lin), lin)
            u1 = min(max(u1 - gain * e1 * dt, -lin), lin)
            u2 = min(max(u2 - gain * dw * dt, -yaw), yaw)
    else:
        decay = body_cfg[BC_VF_DECAY]
        u0, u1, u2 = u0 * decay, u1 * decay, u2 * decay
    body_state[BS_VF_CORRECTION] = u0
    body_state[BS_VF_CORRECTION + 1] = u1
    body_state[BS_VF_CORRECTION + 2] = u2
    limit = body_cfg[BC_VF_OFFSET_LIMIT]
    swing_time = body_cfg[BC_SWING_TIME]
    for leg in range(n):
        pr = plan_row[leg]
        out = out_row[leg]
        for c in range(out.shape[0]):
            out[c] = pr[c]
        o = BS_VF_OFFSET + 2 * leg
        lift = BS_VF_LIFT + 2 * leg
        if pr[PL_STANCE] > 0.5:
            x = pr[PL_POS] + body_state[o]
            y = pr[PL_POS + 1] + body_state[o + 1]
            r0 = -u0 + u2 * y
            r1 = -u1 - u2 * x
            o0 = min(max(body_state[o] + r0 * dt, -limit), limit)
            o1 = min(max(body_state[o + 1] + r1 * dt, -limit), limit)
            body_state[lift], body_state[lift + 1] = o0, o1
        else:
            s = min(pr[PL_CYCLE] / body_cfg[BC_SWING_FRACTION], 1.0)
            b, db, _ = _smoothstep(s)
            o0 = body_state[lift] * (1.0 - b)
            o1 = body_state[lift + 1] * (1.0 - b)
            r0 = -body_state[lift] * db / swing_time
            r1 = -body_state[lift + 1] * db / swing_time
        body_state[o], body_state[o + 1] = o0, o1
        out[PL_POS] += o0
        out[PL_POS + 1] += o1
        out[PL_VEL] += r0
        out[PL_VEL + 1] += r1


# --- the cache guard (hexapod_env.compiled.cache_guard) -----------------------------------------
@jit
def _cache_fingerprint():
    return FINGERPRINT


drop_stale_cache(globals())
