"""One control tick of the hybrid controller, compiled: beliefs, fusion, decision, the two laws.

Numba version of exactly what :class:`hexapod_env.controllers.hybrid.HybridController`'s numpy
reference computes from the paper's equations (its oracle: the tests compare them), written as
scalar loops so one tick of one leg costs well under a microsecond instead of the ~30 us per
call of numpy on 3-vectors. Arrays (columns named in :mod:`hexapod_env.layout`):

* ``config``: float64 vector of constants (leg parameters, limits, profiles, flags), built by
  :func:`make_config`; columns ``C_*``.
* ``gains``: (n_legs, 9, 3) effective gains in ``GAIN_NAMES`` order.
* ``state``: (n_legs, STATE_SIZE) controller state; columns ``S_*``.
* ``ref``: (n_legs, REF_SIZE) reference of this tick; columns ``R_*``.
"""

from __future__ import annotations

import math

import numpy as np

from hexapod_env.compiled.cache_guard import FINGERPRINT, drop_stale_cache, jit
from hexapod_env.compiled.leg_model import fk_jacobian, model_terms
from hexapod_env.layout import (
    C_BLEND_TIME,
    C_DECAY,
    C_DELAY,
    C_DT,
    C_FEED_FORWARD,
    C_FORCE,
    C_FORCED_LAW,
    C_G,
    C_IMPROVED,
    C_INERTIA,
    C_L1,
    C_L2,
    C_L3,
    C_LAW_SUPPORT,
    C_LAW_SWING,
    C_MIN_DWELL,
    C_PROX,
    C_RULE,
    C_SDOT_FILTER,
    C_SPEED_FEED_FORWARD,
    C_SPEED_LIMIT,
    C_TAU_LIMIT,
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
    P_ABOVE,
    P_BAND,
    P_MASSES,
    P_THRESHOLD,
    R_LOAD,
    R_PHASE,
    R_POS,
    R_Q,
    R_QD,
    R_QDD,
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
)
from hexapod_env.robot import GRAVITY

__all__ = [
    "FEED_FORWARD_MEASURED",
    "FEED_FORWARD_NONE",
    "FEED_FORWARD_PLAN",
    "FORCED_THRESHOLD",
    "LAWS",
    "MODE_BLEND",
    "MODE_DECIDE",
    "MODE_TORQUE",
    "controller_tick",
    "make_config",
    "reset_state",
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
    speed_feed_forward=None,
) -> np.ndarray:
    """Pack the controller's constants into the ``config`` vector of :func:`controller_tick`.

    ``forced_law``: -1 lets the decision pick the law, 0 / 1 runs the kinematic / dynamic law at
    every tick in ``MODE_DECIDE``, 2 the dynamic law while the measured foot force exceeds the
    force profile's threshold X and the kinematic law otherwise (see
    ``HybridController(law=...)``). ``feed_forward``: the load F the dynamic law feeds forward
    as ``J^T (0, 0, F)``: ``FEED_FORWARD_NONE`` (0), ``FEED_FORWARD_MEASURED`` (1, the measured
    foot force, inside the dynamic law) or ``FEED_FORWARD_PLAN`` (2, the reference row's planned
    load ``R_LOAD``, added to the output of whichever law runs); None: measured for the improved
    variant, none for the paper's. ``speed_feed_forward``: whether the kinematic law adds the
    reference's joint speed to its speed reference; None: the variant's (on for the improved
    variant, off for the paper's) (``C_SPEED_FEED_FORWARD``).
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
    if speed_feed_forward is None:
        speed_feed_forward = bool(improved)
    c[C_IMPROVED] = float(bool(improved))
    c[C_SPEED_FEED_FORWARD] = float(bool(speed_feed_forward))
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


# --- decision (scalar forms of hexapod_env.decision) --------------------------------------------
@jit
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


@jit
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


@jit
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
@jit
def _kinematic_law(cfg, gains, st, q, qd, ref, update, speed_ff, track, tau, work):
    """KinematicLaw.step for one leg (state columns S_KIN_*); ``speed_ff``: add the reference's
    joint speed to the speed reference; ``track``: back-calculate the speed integrator so the
    output equals the last applied torque (bumpless takeover)."""
    p = work[W_P : W_P + 3]
    jac = work[W_JAC : W_JAC + 9].reshape((3, 3))
    fk_jacobian(cfg, q, p, jac)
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
        if speed_ff:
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


@jit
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
    model_terms(cfg, q, qd, qr_dot, qr_ddot, f_hat)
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
@jit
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
    speed_ff = cfg[C_SPEED_FEED_FORWARD] > 0.5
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
        _kinematic_law(cfg, gains, st, q, qd, ref, True, speed_ff, track, tau_kin, work)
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


@jit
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


# --- the cache guard (hexapod_env.compiled.cache_guard) -----------------------------------------
@jit
def _cache_fingerprint():
    return FINGERPRINT


drop_stale_cache(globals())
