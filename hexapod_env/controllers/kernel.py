"""The compiled hot path: one control tick of the hybrid controller, and the physics loop.

Numba versions of exactly what :class:`hexapod_env.controllers.hybrid.HybridController`'s numpy
reference computes (tests compare them), written as scalar loops so one tick of one leg costs
well under a microsecond instead of the ~30 us per call of numpy on 3-vectors. Layout:

* ``config``: float64 vector of constants (leg parameters, limits, profiles, flags), built by
  :func:`make_config`; column indices ``C_*``.
* ``gains``: (n_legs, 9, 3) effective gains in ``GAIN_NAMES`` order.
* ``state``: (n_legs, STATE_SIZE) controller state; columns ``S_*``.
* ``ref``: (n_legs, REF_SIZE) reference of this tick; columns ``R_*``.

:func:`simulate` runs ``n_ticks`` physics steps with the controller in the loop, calling
MuJoCo's ``mj_step`` through its C symbol (passed in as a ctypes function, so the compiled code
caches), and stops early on divergence. It is what the envs call once per agent step.
"""

from __future__ import annotations

import ctypes
import math
import os
from pathlib import Path

import numba
import numpy as np

from hexapod_env.kinematics import AXIS_TOLERANCE, AZIMUTH_DAMPING
from hexapod_env.layout import (  # noqa: F401  (re-exported: kernel.S_* etc. stay importable)
    A_ERROR,
    A_WORK,
    ACC_SIZE,
    B_FORCE,
    B_GAP,
    B_Q,
    B_QD,
    BC_ENABLED,
    BC_FOOT_RADIUS,
    BC_GYRO,
    BC_HIPS,
    BC_KD_PITCH,
    BC_KD_ROLL,
    BC_KI_HEIGHT,
    BC_KI_PITCH,
    BC_KI_ROLL,
    BC_KP_HEIGHT,
    BC_KP_PITCH,
    BC_KP_ROLL,
    BC_MAX_SHIFT,
    BC_NOMINAL_HEIGHT,
    BC_QUAT,
    BODY_CONFIG_SIZE,
    BODY_STATE_SIZE,
    BS_HEIGHT,
    BS_INTEGRAL,
    BS_PITCH,
    BS_ROLL,
    C_BLEND_TIME,
    C_DECAY,
    C_DELAY,
    C_DT,
    C_FEED_FORWARD,
    C_FORCE,
    C_FORCED_LAW,
    C_G,
    C_H,
    C_IMPROVED,
    C_INERTIA,
    C_L1,
    C_L2,
    C_L3,
    C_LAW_SUPPORT,
    C_LAW_SWING,
    C_M1,
    C_M2,
    C_M3,
    C_MIN_DWELL,
    C_PROX,
    C_R1,
    C_R2,
    C_R3,
    C_RULE,
    C_SDOT_FILTER,
    C_SPEED_LIMIT,
    C_TAU_LIMIT,
    C_W,
    CONFIG_SIZE,
    G_KSW,
    G_KV,
    G_LAMBDA1,
    G_LAMBDA2,
    G_PHI,
    G_POS_KI,
    G_POS_KP,
    G_SPEED_KI,
    G_SPEED_KP,
    K_FOOT_RADIUS,
    K_FORCE_MAX,
    K_FORCE_NOISE,
    K_PROX_AMPLITUDE,
    K_PROX_FREQUENCY,
    K_PROX_MAX,
    K_PROX_NOISE,
    K_PROX_PHASE,
    L_BLEND,
    L_FOOT,
    L_FORCE,
    L_GAP,
    L_LAW,
    L_MASSES,
    L_POWER,
    L_Q,
    L_TAU,
    LOG_SIZE,
    N_FORCE,
    N_PROXIMITY,
    NOISE_SIZE,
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
    OBSERVATION_SIZE,
    P_ABOVE,
    P_BAND,
    P_MASSES,
    P_THRESHOLD,
    PL_ACC,
    PL_CYCLE,
    PL_LOAD,
    PL_POS,
    PL_STANCE,
    PL_VEL,
    PLAN_SIZE,
    R_CYCLE,
    R_LOAD,
    R_PHASE,
    R_POS,
    R_Q,
    R_QD,
    R_QDD,
    R_SHIFT,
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
    RAIL_SIZE,
    READING_SIZE,
    REALISM_SIZE,
    REF_SIZE,
    S_BLEND,
    S_EVIDENCE,
    S_KIN_COLUMNS,
    S_KIN_POS,
    S_KIN_SPEED,
    S_LAW,
    S_MASSES,
    S_OFFSET,
    S_PRIMED,
    S_S_DOT,
    S_S_PREV,
    S_SINCE,
    S_SMC_COLUMNS,
    S_SMC_INT,
    S_SWITCHES,
    S_TAU_PREV,
    S_TIMER,
    SCHED_SHARE,
    SCHED_X,
    SCHED_XD,
    SCHEDULE_SIZE,
    SENSOR_SIZE,
    STATE_SIZE,
    W_E,
    W_EDOT,
    W_FHAT,
    W_FUSED,
    W_JAC,
    W_JT,
    W_M1,
    W_M2,
    W_P,
    W_QR_DDOT,
    W_QR_DOT,
    W_S,
    W_TAU_DYN,
    W_TAU_KIN,
    WORK_SIZE,
    X_DEAD_TICKS,
    X_LAG_ALPHA,
    X_PLANT,
    X_RESOLUTION,
    X_SENSOR_TICKS,
)

# every column layout is defined by name in hexapod_env.layout; the kernel's users may keep
# importing the names from here
from hexapod_env.layout import FINGERPRINT as _LAYOUT_FINGERPRINT
from hexapod_env.robot import GRAVITY

__all__ = [
    "LAWS",
    "body_row",
    "controller_tick",
    "make_config",
    "mj_step_function",
    "reset_state",
    "simulate",
]


# the ``law`` option; index - 1 is C_FORCED_LAW
LAWS = ("decide", "kinematic", "dynamic", "threshold")
FORCED_THRESHOLD = 2  # C_FORCED_LAW of "threshold": dynamic while the foot force exceeds X

MODE_DECIDE, MODE_BLEND, MODE_TORQUE = 0, 1, 2
# C_FEED_FORWARD: the load the dynamic law feeds forward as J^T (0, 0, F)
FEED_FORWARD_NONE, FEED_FORWARD_MEASURED, FEED_FORWARD_PLAN = 0, 1, 2

_TIME_TOLERANCE = 1e-12  # decision timer margin, as in hexapod_env.decision.neutrosophic
_FUZZY_MIN = 50.0
_S_UNIVERSE = 3.0
_S_DOT_UNIVERSE = 20.0
_SUM_TOL = 1e-12  # Dempster: total-conflict tolerance

_jit = numba.njit(cache=True, nogil=True)


def make_config(
    *,
    params,
    torque_limit,
    dt,
    speed_limit,
    sdot_filter,
    contradiction_delay,
    blend_time,
    improved,
    rule,
    law_map,
    force_profile,
    proximity_profile,
    min_dwell=0.0,
    forced_law=-1,
    feed_forward=None,
) -> np.ndarray:
    """Pack the controller's constants into the ``config`` vector of the kernel.

    ``forced_law``: -1 lets the decision pick the law, 0 / 1 runs the kinematic / dynamic law at
    every tick in ``MODE_DECIDE``, 2 the dynamic law while the measured foot force exceeds the
    force profile's threshold X and the kinematic law otherwise (see
    ``HybridController(law=...)``). ``feed_forward``: the load F the dynamic law feeds forward
    as ``J^T (0, 0, F)``: ``FEED_FORWARD_NONE`` (0), ``FEED_FORWARD_MEASURED`` (1, the measured
    foot force, inside the dynamic law) or ``FEED_FORWARD_PLAN`` (2, the reference row's planned
    load ``R_LOAD``, added to the output of whichever law runs); None: measured for the improved
    variant, none for the paper's.
    """
    c = np.zeros(CONFIG_SIZE)
    c[C_L1 : C_G + 1] = [
        params.l1,
        params.l2,
        params.l3,
        params.r1,
        params.r2,
        params.r3,
        params.m1,
        params.m2,
        params.m3,
        params.width,
        params.height,
        GRAVITY,
    ]
    c[C_TAU_LIMIT : C_TAU_LIMIT + 3] = torque_limit
    c[C_DT] = dt
    c[C_SPEED_LIMIT] = speed_limit
    c[C_SDOT_FILTER] = sdot_filter
    c[C_DELAY] = contradiction_delay
    c[C_BLEND_TIME] = blend_time
    c[C_IMPROVED] = float(improved)
    c[C_RULE] = rule
    c[C_LAW_SUPPORT], c[C_LAW_SWING] = int(law_map[0]), int(law_map[1])
    c[C_MIN_DWELL] = min_dwell
    c[C_DECAY] = math.exp(-dt / blend_time)
    (iax1, _, _), (iax2, ih2, io2), (iax3, ih3, io3) = (
        (m[2], m[1], m[0]) for m in (params.inertia(1), params.inertia(2), params.inertia(3))
    )
    c[C_INERTIA : C_INERTIA + 7] = [iax1, iax2, ih2, io2, iax3, ih3, io3]
    if forced_law not in (-1, 0, 1, FORCED_THRESHOLD):
        raise ValueError(f"forced_law must be -1, 0, 1 or 2, got {forced_law!r}")
    c[C_FORCED_LAW] = forced_law
    if feed_forward is None:
        feed_forward = FEED_FORWARD_MEASURED if improved else FEED_FORWARD_NONE
    if feed_forward not in (FEED_FORWARD_NONE, FEED_FORWARD_MEASURED, FEED_FORWARD_PLAN):
        raise ValueError(f"feed_forward must be 0, 1 or 2 (or None), got {feed_forward!r}")
    c[C_FEED_FORWARD] = feed_forward
    for col, prof in ((C_FORCE, force_profile), (C_PROX, proximity_profile)):
        c[col : col + 6] = [prof.threshold, prof.band, float(prof.contact_above), *prof.masses]
    return c


def reset_state(state: np.ndarray) -> None:
    """Initial controller state: zero integrators, kinematic decision, no previous torque."""
    state[:] = 0.0
    state[:, S_BLEND] = np.nan


# --- leg math (scalar forms of hexapod_env.kinematics / dynamics) -------------------------------
@_jit
def _foot_position(l1, l2, l3, q, p):
    """p = M(q), the foot point in the paper frame (FK without the Jacobian)."""
    rho = l2 * math.sin(q[1]) + l3 * math.sin(q[1] + q[2])
    p[0] = math.cos(q[0]) * rho
    p[1] = math.sin(q[0]) * rho
    p[2] = l1 + l2 * math.cos(q[1]) + l3 * math.cos(q[1] + q[2])


@_jit
def _fk_jacobian(cfg, q, p, jac):
    l1, l2, l3 = cfg[C_L1], cfg[C_L2], cfg[C_L3]
    c1, s1 = math.cos(q[0]), math.sin(q[0])
    c2, s2 = math.cos(q[1]), math.sin(q[1])
    c23, s23 = math.cos(q[1] + q[2]), math.sin(q[1] + q[2])
    rho = l2 * s2 + l3 * s23
    d2 = l2 * c2 + l3 * c23
    p[0] = c1 * rho
    p[1] = s1 * rho
    p[2] = l1 + l2 * c2 + l3 * c23
    jac[0, 0] = -s1 * rho
    jac[0, 1] = c1 * d2
    jac[0, 2] = c1 * l3 * c23
    jac[1, 0] = c1 * rho
    jac[1, 1] = s1 * d2
    jac[1, 2] = s1 * l3 * c23
    jac[2, 0] = 0.0
    jac[2, 1] = -rho
    jac[2, 2] = -l3 * s23


@_jit
def _model_terms(cfg, q, qd, qr_dot, qr_ddot, out):
    """out = H(q) qr_ddot + C(q, qd) qr_dot + G(q)  (the paper's f_hat, Eq. 32)."""
    l2, r2, r3 = cfg[C_L2], cfg[C_R2], cfg[C_R3]
    m2, m3, g = cfg[C_M2], cfg[C_M3], cfg[C_G]
    # bar moments (axial, hinge, out-of-plane), precomputed by make_config
    iax1, iax2, ih2, io2 = (
        cfg[C_INERTIA],
        cfg[C_INERTIA + 1],
        cfg[C_INERTIA + 2],
        cfg[C_INERTIA + 3],
    )
    iax3, ih3, io3 = cfg[C_INERTIA + 4], cfg[C_INERTIA + 5], cfg[C_INERTIA + 6]
    s2, c2 = math.sin(q[1]), math.cos(q[1])
    s23, c23 = math.sin(q[1] + q[2]), math.cos(q[1] + q[2])
    s3, c3 = math.sin(q[2]), math.cos(q[2])
    rho3 = l2 * s2 + r3 * s23
    h11 = (
        iax1
        + m2 * r2 * r2 * s2 * s2
        + m3 * rho3 * rho3
        + io2 * s2 * s2
        + iax2 * c2 * c2
        + io3 * s23 * s23
        + iax3 * c23 * c23
    )
    h22 = m2 * r2 * r2 + ih2 + m3 * (l2 * l2 + r3 * r3 + 2.0 * l2 * r3 * c3) + ih3
    h23 = m3 * (r3 * r3 + l2 * r3 * c3) + ih3
    h33 = m3 * r3 * r3 + ih3
    a2 = (
        2.0 * (m2 * r2 * r2 + io2 - iax2) * s2 * c2
        + 2.0 * m3 * rho3 * (l2 * c2 + r3 * c23)
        + 2.0 * (io3 - iax3) * s23 * c23
    )
    a3 = 2.0 * m3 * r3 * rho3 * c23 + 2.0 * (io3 - iax3) * s23 * c23
    b = m3 * l2 * r3 * s3
    w1, w2, w3 = qd[0], qd[1], qd[2]
    c11, c12, c13 = 0.5 * (a2 * w2 + a3 * w3), 0.5 * a2 * w1, 0.5 * a3 * w1
    c21, c22, c23m = -0.5 * a2 * w1, -b * w3, -b * (w2 + w3)
    c31, c32 = -0.5 * a3 * w1, b * w2
    out[0] = h11 * qr_ddot[0] + (c11 * qr_dot[0] + c12 * qr_dot[1] + c13 * qr_dot[2])
    out[1] = (
        h22 * qr_ddot[1]
        + h23 * qr_ddot[2]
        + (c21 * qr_dot[0] + c22 * qr_dot[1] + c23m * qr_dot[2])
        + g * (m2 * r2 * s2 + m3 * rho3)
    )
    out[2] = (
        h23 * qr_ddot[1]
        + h33 * qr_ddot[2]
        + (c31 * qr_dot[0] + c32 * qr_dot[1])
        + g * m3 * r3 * s23
    )


# --- decision (scalar forms of hexapod_env.decision) --------------------------------------------
@_jit
def _belief(cfg, col, x, m):
    """sensor_belief: masses (D, C, D u C) of reading x for the profile at config[col:col+6]."""
    if math.isnan(x):
        m[0], m[1], m[2] = 0.0, 0.0, 1.0
        return
    threshold, band, above = cfg[col + P_THRESHOLD], cfg[col + P_BAND], cfg[col + P_ABOVE]
    p_d, p_c, p_u = cfg[col + P_MASSES], cfg[col + P_MASSES + 1], cfg[col + P_MASSES + 2]
    t = 0.5 + (x - threshold) / (2.0 * band)
    t = min(max(t, 0.0), 1.0)
    u = t if above > 0.5 else 1.0 - t
    base_d = u * p_d + (1.0 - u) * p_c
    base_c = u * p_c + (1.0 - u) * p_d
    ind = 1.0 - abs(2.0 * u - 1.0)
    m[0] = (1.0 - ind) * base_d
    m[1] = (1.0 - ind) * base_c
    m[2] = p_u + ind * (base_d + base_c)


@_jit
def _combine(rule, m1, m2, out):
    """combine(m1, m2, rule) -> out = (D, C, D u C, D n C)."""
    d1, c1, u1 = m1[0], m1[1], m1[2]
    d2, c2, u2 = m2[0], m2[1], m2[2]
    dyn = d1 * d2 + d1 * u2 + u1 * d2
    kin = c1 * c2 + c1 * u2 + u1 * c2
    unc = u1 * u2
    con = d1 * c2 + c1 * d2
    if rule == 0:
        out[0], out[1], out[2], out[3] = dyn, kin, unc, con
    elif rule == 1:
        if d1 + c2 > 0.0:
            dyn += d1 * d1 * c2 / (d1 + c2)
            kin += c2 * c2 * d1 / (d1 + c2)
        if c1 + d2 > 0.0:
            kin += c1 * c1 * d2 / (c1 + d2)
            dyn += d2 * d2 * c1 / (c1 + d2)
        out[0], out[1], out[2], out[3] = dyn, kin, unc, 0.0
    else:
        norm = 1.0 - con
        if abs(norm) <= _SUM_TOL:  # total conflict: no evidence either way
            out[0], out[1], out[2], out[3] = 0.0, 0.0, 1.0, 0.0
        else:
            out[0], out[1], out[2], out[3] = dyn / norm, kin / norm, unc / norm, 0.0


@_jit
def _decide(cfg, fused, current, timer, stable):
    """Table 4 decision: returns (law, timer)."""
    if stable:
        return 0, 0.0
    largest = max(max(fused[0], fused[1]), max(fused[2], fused[3]))
    winners = 0
    winner = -1
    for k in range(4):
        if fused[k] == largest:
            winners += 1
            winner = k
    if winners != 1:
        return current, 0.0
    if winner == 0:
        return 1, 0.0
    if winner == 1:
        return 0, 0.0
    if winner == 2:
        return current, 0.0
    timer += cfg[C_DT]
    if timer >= cfg[C_DELAY] - _TIME_TOLERANCE:
        return 1, timer
    return current, timer


# --- the two laws -------------------------------------------------------------------------------
@_jit
def _kinematic_law(cfg, gains, st, q, qd, ref, update, improved, track, tau, work):
    """KinematicLaw.step for one leg (state columns S_KIN_*); ``track``: back-calculate the
    speed integrator so the output equals the last applied torque (bumpless takeover)."""
    p = work[W_P : W_P + 3]
    jac = work[W_JAC : W_JAC + 9].reshape((3, 3))
    _fk_jacobian(cfg, q, p, jac)
    de0 = ref[R_POS] - p[0]
    de1 = ref[R_POS + 1] - p[1]
    de2 = ref[R_POS + 2] - p[2]
    jt = work[W_JT : W_JT + 3]
    for i in range(3):
        jt[i] = jac[0, i] * de0 + jac[1, i] * de1 + jac[2, i] * de2
    jjt0 = jac[0, 0] * jt[0] + jac[0, 1] * jt[1] + jac[0, 2] * jt[2]
    jjt1 = jac[1, 0] * jt[0] + jac[1, 1] * jt[1] + jac[1, 2] * jt[2]
    jjt2 = jac[2, 0] * jt[0] + jac[2, 1] * jt[1] + jac[2, 2] * jt[2]
    num = de0 * jjt0 + de1 * jjt1 + de2 * jjt2
    den = jjt0 * jjt0 + jjt1 * jjt1 + jjt2 * jjt2
    alpha = num / den if den > 1e-300 else 0.0
    dt = cfg[C_DT]
    limit = cfg[C_SPEED_LIMIT]
    for i in range(3):
        dq = alpha * jt[i]
        w_raw = gains[G_POS_KP, i] * dq + gains[G_POS_KI, i] * st[S_KIN_POS + i]
        if improved:
            w_raw += ref[R_QD + i]
        w_ref = min(max(w_raw, -limit), limit)
        pos_ok = (w_raw == w_ref) or (np.sign(dq) != np.sign(w_raw))
        e_w = w_ref - qd[i]
        if track:
            st[S_KIN_SPEED + i] = (st[S_TAU_PREV + i] - gains[G_SPEED_KP, i] * e_w) / gains[
                G_SPEED_KI, i
            ]
        t_raw = gains[G_SPEED_KP, i] * e_w + gains[G_SPEED_KI, i] * st[S_KIN_SPEED + i]
        lim = cfg[C_TAU_LIMIT + i]
        t = min(max(t_raw, -lim), lim)
        speed_ok = (t_raw == t) or (np.sign(e_w) != np.sign(t_raw))
        if update:
            if pos_ok:
                st[S_KIN_POS + i] += dq * dt
            if speed_ok:
                st[S_KIN_SPEED + i] += e_w * dt
        tau[i] = t


@_jit
def _sliding_mode_law(cfg, gains, st, q, qd, ref, update, foot_force, tau, work):
    """SlidingModeLaw.step for one leg (state columns S_SMC_INT, S_S_PREV, S_S_DOT, S_PRIMED);
    ``foot_force`` (N, 0 for none) adds the feed-forward J^T (0, 0, F)."""
    dt = cfg[C_DT]
    e = work[W_E : W_E + 3]
    e_dot = work[W_EDOT : W_EDOT + 3]
    s = work[W_S : W_S + 3]
    qr_dot = work[W_QR_DOT : W_QR_DOT + 3]
    qr_ddot = work[W_QR_DDOT : W_QR_DDOT + 3]
    for i in range(3):
        lam1, lam2 = gains[G_LAMBDA1, i], gains[G_LAMBDA2, i]
        e[i] = ref[R_Q + i] - q[i]
        e_dot[i] = ref[R_QD + i] - qd[i]
        s[i] = e_dot[i] + lam1 * e[i] + lam2 * st[S_SMC_INT + i]
        qr_dot[i] = ref[R_QD + i] + lam1 * e[i] + lam2 * st[S_SMC_INT + i]
        qr_ddot[i] = ref[R_QDD + i] + lam1 * e_dot[i] + lam2 * e[i]
    f_hat = work[W_FHAT : W_FHAT + 3]
    _model_terms(cfg, q, qd, qr_dot, qr_ddot, f_hat)
    if foot_force != 0.0:
        l2, l3 = cfg[C_L2], cfg[C_L3]
        s23 = math.sin(q[1] + q[2])
        rho = l2 * math.sin(q[1]) + l3 * s23
        f_hat[1] += -rho * foot_force
        f_hat[2] += -l3 * s23 * foot_force
    primed = st[S_PRIMED] > 0.5
    alpha = dt / (cfg[C_SDOT_FILTER] + dt)
    for i in range(3):
        if primed:
            raw_rate = (s[i] - st[S_S_PREV + i]) / dt
            s_dot = st[S_S_DOT + i] + alpha * (raw_rate - st[S_S_DOT + i])
        else:
            s_dot = 0.0
        sc = min(max(s[i], -_S_UNIVERSE), _S_UNIVERSE)
        sdc = min(max(s_dot, -_S_DOT_UNIVERSE), _S_DOT_UNIVERSE)
        k_fuzzy = (2.0 * (sdc / 10.0 - sc) ** 2 + _FUZZY_MIN) / _FUZZY_MIN
        sat = min(max(s[i] / gains[G_PHI, i], -1.0), 1.0)
        t_raw = f_hat[i] + gains[G_KV, i] * s[i] + gains[G_KSW, i] * k_fuzzy * sat
        lim = cfg[C_TAU_LIMIT + i]
        t = min(max(t_raw, -lim), lim)
        integrate = (t_raw == t) or (np.sign(e[i]) != np.sign(t_raw))
        if update:
            if integrate:
                st[S_SMC_INT + i] += e[i] * dt
            st[S_S_PREV + i] = s[i]
            st[S_S_DOT + i] = s_dot
        tau[i] = t
    if update:
        st[S_PRIMED] = 1.0


# --- one tick -----------------------------------------------------------------------------------
@_jit
def _leg_tick(cfg, gains, st, q, qd, force, gap, ref, mode, blend, command, tau, work):
    m1 = work[W_M1 : W_M1 + 3]
    m2 = work[W_M2 : W_M2 + 3]
    fused = work[W_FUSED : W_FUSED + 4]
    _belief(cfg, C_FORCE, force, m1)
    _belief(cfg, C_PROX, gap, m2)
    _combine(int(cfg[C_RULE]), m1, m2, fused)
    homing = ref[R_PHASE] == 0.0
    evidence, timer = _decide(cfg, fused, int(st[S_EVIDENCE]), st[S_TIMER], homing)
    st[S_EVIDENCE] = evidence
    st[S_TIMER] = timer
    for k in range(4):
        st[S_MASSES + k] = fused[k]
    if homing:
        law = 0.0
    elif evidence == 1:
        law = cfg[C_LAW_SUPPORT]
    else:
        law = cfg[C_LAW_SWING]
    st[S_SINCE] += cfg[C_DT]
    if law != st[S_LAW] and (homing or st[S_SINCE] >= cfg[C_MIN_DWELL] - _TIME_TOLERANCE):
        st[S_LAW] = law
        st[S_SINCE] = 0.0
    if mode == MODE_TORQUE:
        for i in range(3):
            lim = cfg[C_TAU_LIMIT + i]
            tau[i] = min(max(command[i], -lim), lim)
            st[S_TAU_PREV + i] = tau[i]
        st[S_BLEND] = np.nan
        return
    forced = cfg[C_FORCED_LAW]
    if mode == MODE_BLEND:
        w = blend
    elif forced == FORCED_THRESHOLD:  # the simple trigger the paper argues against (Sec. 4)
        w = 1.0 if force > cfg[C_FORCE + P_THRESHOLD] else 0.0
    elif forced >= 0.0:
        w = forced  # the decision above still runs: S_LAW reports what it would pick
    else:
        w = 1.0 if st[S_LAW] == 1.0 else 0.0
    w_prev = st[S_BLEND]
    had_prev = not math.isnan(w_prev)
    kin_on = w < 1.0
    dyn_on = w > 0.0
    kin_new = kin_on and not (had_prev and w_prev < 1.0)
    dyn_new = dyn_on and not (had_prev and w_prev > 0.0)
    improved = cfg[C_IMPROVED] > 0.5
    # integrator handling of the improved variant (no reset at switch-in, back-calculation,
    # decaying offset); a forced law gets it whatever the variant, so a law run alone is never
    # restarted from zero integrators
    bumpless = improved or forced >= 0.0
    if not bumpless:
        if kin_new:
            for i in range(S_KIN_COLUMNS):
                st[S_KIN_POS + i] = 0.0
        if dyn_new:
            for i in range(S_SMC_COLUMNS):  # S_SMC_INT .. S_PRIMED
                st[S_SMC_INT + i] = 0.0
    tau_kin = work[W_TAU_KIN : W_TAU_KIN + 3]
    tau_dyn = work[W_TAU_DYN : W_TAU_DYN + 3]
    tau_kin[:] = 0.0
    tau_dyn[:] = 0.0
    if kin_on:
        track = bumpless and kin_new and had_prev and w == 0.0
        _kinematic_law(cfg, gains, st, q, qd, ref, True, improved, track, tau_kin, work)
    planned = cfg[C_FEED_FORWARD] == FEED_FORWARD_PLAN
    if dyn_on:
        foot_force = force if cfg[C_FEED_FORWARD] == FEED_FORWARD_MEASURED else 0.0
        _sliding_mode_law(cfg, gains, st, q, qd, ref, True, foot_force, tau_dyn, work)
    # the planned load's torque J^T (0, 0, F) carries the leg's share of the body whichever law
    # runs (J's row z is (0, -rho, -l3 s23)); part of the laws' torque for the bumpless offset
    ff1, ff2 = 0.0, 0.0
    if planned and ref[R_LOAD] != 0.0:
        s23 = math.sin(q[1] + q[2])
        ff1 = -(cfg[C_L2] * math.sin(q[1]) + cfg[C_L3] * s23) * ref[R_LOAD]
        ff2 = -cfg[C_L3] * s23 * ref[R_LOAD]
    takeover = bumpless and had_prev and (kin_new or dyn_new)
    decay = cfg[C_DECAY]
    for i in range(3):
        t_law = (1.0 - w) * tau_kin[i] + w * tau_dyn[i]
        if planned:
            t_law += ff1 if i == 1 else (ff2 if i == 2 else 0.0)
        if takeover:
            st[S_OFFSET + i] = st[S_TAU_PREV + i] - t_law
        lim = cfg[C_TAU_LIMIT + i]
        t = min(max(t_law + st[S_OFFSET + i] + command[i], -lim), lim)
        st[S_OFFSET + i] *= decay
        st[S_TAU_PREV + i] = t
        tau[i] = t
    if had_prev and ((w > 0.5) != (w_prev > 0.5)):
        st[S_SWITCHES] += 1.0
    st[S_BLEND] = w


@_jit
def controller_tick(cfg, gains, state, q, qd, force, gap, ref, mode, blend, command, tau, work):
    """One tick for every leg: arrays (n_legs, ...) as in HybridController.tick; ``work`` is
    scratch space (WORK_SIZE,) so the tick allocates nothing."""
    for leg in range(state.shape[0]):
        _leg_tick(
            cfg,
            gains[leg],
            state[leg],
            q[leg],
            qd[leg],
            force[leg],
            gap[leg],
            ref[leg],
            mode,
            blend[leg],
            command[leg],
            tau[leg],
            work,
        )


# --- the hexapod's body layer (scalar forms of hexapod_env.gait and kinematics) -----------------
_SUPPORT, _SWING = 2.0, 1.0  # hexapod_env.reference.Phase


@_jit
def _joint_space_reference(l1, l2, l3, px, py, pz, vx, vy, vz, ax, ay, az, ref):
    """kinematics.joint_space_reference (knee +1) of one foot reference into ref's R_Q, R_QD,
    R_QDD (the same operations in the same order). The reach is checked at reset."""
    if math.hypot(px, py) <= AXIS_TOLERANCE:
        q1 = 0.0
    else:
        q1 = math.atan(py / px)
    c1, s1 = math.cos(q1), math.sin(q1)
    rho = c1 * px + s1 * py
    hz = pz - l1
    c3 = (rho * rho + hz * hz - l2 * l2 - l3 * l3) / (2.0 * l2 * l3)
    c3 = min(max(c3, -1.0), 1.0)
    s3 = math.sqrt(1.0 - c3 * c3)
    q3 = math.atan2(s3, c3)
    a = l2 + l3 * c3
    b = l3 * s3
    q2 = math.atan2(a * rho - b * hz, a * hz + b * rho)
    c2, s2 = math.cos(q2), math.sin(q2)
    c23, s23 = math.cos(q2 + q3), math.sin(q2 + q3)
    rho = l2 * s2 + l3 * s23
    d2 = l2 * c2 + l3 * c23
    damped_inv_rho = rho / (rho * rho + AZIMUTH_DAMPING * AZIMUTH_DAMPING)
    tangential = -s1 * vx + c1 * vy
    rho_rate = c1 * vx + s1 * vy
    w1 = tangential * damped_inv_rho
    det = d2 * (-l3 * s23) - (l3 * c23) * (-rho)
    w2 = ((-l3 * s23) * rho_rate - (l3 * c23) * vz) / det
    w3 = (rho * rho_rate + d2 * vz) / det
    tangential_acc = -s1 * ax + c1 * ay
    rho_acc_cart = c1 * ax + s1 * ay
    a1 = (tangential_acc - 2.0 * w1 * rho_rate) * damped_inv_rho
    rho_acc = rho_acc_cart + w1 * w1 * rho
    w23 = w2 + w3
    d2_dot = -l2 * s2 * w2 - l3 * s23 * w23
    rho_dot = l2 * c2 * w2 + l3 * c23 * w23
    bias_rho = d2_dot * w2 - l3 * s23 * w23 * w3
    bias_hz = -rho_dot * w2 - l3 * c23 * w23 * w3
    r0 = rho_acc - bias_rho
    r1 = az - bias_hz
    ref[R_Q], ref[R_Q + 1], ref[R_Q + 2] = q1, q2, q3
    ref[R_QD], ref[R_QD + 1], ref[R_QD + 2] = w1, w2, w3
    ref[R_QDD] = a1
    ref[R_QDD + 1] = ((-l3 * s23) * r0 - (l3 * c23) * r1) / det
    ref[R_QDD + 2] = (rho * r0 + d2 * r1) / det


@_jit
def body_row(cfg, body_cfg, plan_row, shift, ref):
    """The reference row (n_legs, REF_SIZE) of a tick from its plan row (n_legs, PLAN_SIZE) and
    the posture shift (n_legs,): the planned foot in each leg's paper frame
    (``p_leg = diag(1, -1, -1) (p_body - hip)``) plus the shift on z, its IK with the
    controller's leg model (``cfg``), the planned phase, cycle and load."""
    l1, l2, l3 = cfg[C_L1], cfg[C_L2], cfg[C_L3]
    for leg in range(ref.shape[0]):
        pr = plan_row[leg]
        r = ref[leg]
        hip = BC_HIPS + 3 * leg
        px = pr[PL_POS] - body_cfg[hip]
        py = (pr[PL_POS + 1] - body_cfg[hip + 1]) * -1.0
        pz = (pr[PL_POS + 2] - body_cfg[hip + 2]) * -1.0 + shift[leg]
        _joint_space_reference(
            l1,
            l2,
            l3,
            px,
            py,
            pz,
            pr[PL_VEL],
            pr[PL_VEL + 1] * -1.0,
            pr[PL_VEL + 2] * -1.0,
            pr[PL_ACC],
            pr[PL_ACC + 1] * -1.0,
            pr[PL_ACC + 2] * -1.0,
            r,
        )
        r[R_POS], r[R_POS + 1], r[R_POS + 2] = px, py, pz
        r[R_PHASE] = _SUPPORT if pr[PL_STANCE] > 0.5 else _SWING
        r[R_CYCLE] = pr[PL_CYCLE]
        r[R_LOAD] = pr[PL_LOAD]
        r[R_SHIFT] = shift[leg]


@_jit
def _posture_tick(cfg, body_cfg, body_state, plan_row, q, sensordata, shift, p):
    """gait.PostureController.update on the IMU (attitude_from_quaternion, gyro) and the height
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
            _foot_position(l1, l2, l3, q[leg], p)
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


# --- the physics loop ---------------------------------------------------------------------------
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


STATUS_OK, STATUS_NONFINITE, STATUS_WARNING = 0, 1, 2


@_jit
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
):
    """Run ``n_ticks`` physics steps with the controller in the loop; returns (ticks, status).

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
    :func:`_posture_tick` (IMU ``sensordata`` at ``BC_QUAT``, ``BC_GYRO``; height from the
    controller's joint readings of the planned stance legs; state ``body_state``) and
    :func:`body_row` from the plan row ``plan[tick0 + k]`` (the last one after its end).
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
    last_plan = plan.shape[0] - 1
    shift = np.zeros(n_legs)
    for k in range(n_ticks):
        tick = tick0 + k  # the episode tick: reference row and the signal chain's rings
        row = min(tick, last_row)
        t = tick * dt
        for leg in range(n_legs):
            for j in range(3):
                q[leg, j] = qpos[qpos_adr[leg, j]]
                qd[leg, j] = qvel[dof_adr[leg, j]]
                if resolution > 0.0:
                    q[leg, j] = resolution * math.floor(q[leg, j] / resolution + 0.5)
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
            _posture_tick(cfg, body_cfg, body_state, plan_row, q, sensordata, shift, p)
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
            _foot_position(pl1, pl2, pl3, q_true, p)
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
        step_fn(model_ptr, data_ptr)
        for i in range(qpos.shape[0]):
            if not math.isfinite(qpos[i]):
                return k + 1, STATUS_NONFINITE
        for i in range(qvel.shape[0]):
            if not math.isfinite(qvel[i]):
                return k + 1, STATUS_NONFINITE
        for i in range(warnings.shape[0]):
            if warnings[i] > 0:
                return k + 1, STATUS_WARNING
    return n_ticks, STATUS_OK


@_jit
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


# --- the cache guard ----------------------------------------------------------------------------
@_jit
def _compiled_layout_fingerprint():
    return _LAYOUT_FINGERPRINT


def _drop_stale_cache() -> bool:
    """Drop numba's cached machine code when it was built for other layouts.

    numba keys its cache on this file's timestamp only, and freezes the layout offsets imported
    from :mod:`hexapod_env.layout` into the code as constants: after a change to the layouts
    alone, the cache would run with the old offsets. The fingerprint, compiled into a cached
    function like every offset, tells. Returns True when the cache was dropped.
    """
    if _compiled_layout_fingerprint() == _LAYOUT_FINGERPRINT:
        return False
    for value in list(globals().values()):
        if isinstance(value, numba.core.registry.CPUDispatcher):
            try:
                value._cache.flush()
            except OSError:  # a read-only cache: nothing was loaded from it but the guard
                pass
    _compiled_layout_fingerprint.recompile()
    return True


_drop_stale_cache()
