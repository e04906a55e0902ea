"""The dynamic control law: PID sliding-mode control with a fuzzy gain (paper Sec. 5.2, Fig. 7).

Reference implementation in plain numpy, batched over legs (arrays (n_legs, 3)); the compiled
controller (:mod:`hexapod_env.compiled.controller_tick`) is tested against it. The joint reference
(q_d, q_d', q_d'') comes from the analytic IK of the foot reference
(:func:`hexapod_env.kinematics.joint_space_reference`). With e = q_d - q:

* sliding surface (Eq. 28): ``s = e' + lambda1 e + lambda2 int(e)``;
* model-based term (Eq. 32): ``f_hat = H(q) (q_d'' + lambda1 e' + lambda2 e)
  + C(q, q') (q_d' + lambda1 e + lambda2 int(e)) + G(q)``, with the *nominal* parameters (an
  unknown payload is a disturbance the law must reject);
* control (Eq. 31 with the boundary layer of Eq. 36 and the fuzzy gain of Eq. 17):
  ``tau = f_hat + Kv s + K (K_fuzzy(s, s') / 50) sat(s / phi)``.

With ``q_r' = q_d' + lambda1 e + lambda2 int(e)`` this is Slotine and Li's form: ``s = q_r' - q'``
and ``H s' + (C + Kv) s = f - f_hat - K(...) sat(s / phi) + tau_d``, stable for any bounded
model error smaller than the switching gain. s' for the fuzzy gain is a first-order filtered
difference of s (time constant ``sdot_filter``); the first tick after a reset has s' = 0.
The integral does not integrate into a saturated torque (conditional anti-windup). Optionally
(``improved`` variant) the measured foot force F adds ``J^T (0, 0, F)``: the torque that holds
the ground reaction, so a payload is carried by measurement rather than by a slowly winding
integral that becomes a disturbance the moment the foot unloads.

The model f_hat uses is :mod:`hexapod_env.dynamics` (equal to MuJoCo's H, C, G); ``model=``
``"printed"`` swaps in the paper's printed Eq. 21-26 (:mod:`hexapod_env.paper_printed_model`)
and ``"printed_gravity"`` only its G, to measure what the printed errors do (:data:`MODELS`;
the numpy law only: the compiled tick has the correct model).
"""

from __future__ import annotations

import numpy as np

from hexapod_env.controllers.fuzzy import FUZZY_GAIN_MIN, fuzzy_gain
from hexapod_env.controllers.gains import SlidingModeGains
from hexapod_env.dynamics import coriolis_matrix, gravity_vector, inertia_matrix
from hexapod_env.kinematics import jacobian
from hexapod_env.paper_printed_model import (
    printed_coriolis_matrix,
    printed_gravity_vector,
    printed_inertia_matrix,
)
from hexapod_env.readouts import default_torque_limit
from hexapod_env.robot import LegParams

__all__ = ["MODELS", "SlidingModeLaw"]

# name -> (H, C, G) functions of f_hat; "correct" is the default and the compiled tick's
MODELS = {
    "correct": (inertia_matrix, coriolis_matrix, gravity_vector),
    "printed": (printed_inertia_matrix, printed_coriolis_matrix, printed_gravity_vector),
    "printed_gravity": (inertia_matrix, coriolis_matrix, printed_gravity_vector),
}


def saturation(x):
    """sat(x) of Eq. 36: x inside [-1, 1], its sign outside."""
    return np.clip(x, -1.0, 1.0)


class SlidingModeLaw:
    """PID sliding-mode law for ``n_legs`` legs with explicit state.

    State (arrays (n_legs, 3) unless noted): ``error_integral`` int(e) (rad s), ``s_prev`` the
    last s, ``s_dot`` its filtered derivative, ``primed`` (n_legs,) whether s_prev is valid.
    ``model``: the name in :data:`MODELS` of the H, C, G that f_hat uses (default
    ``"correct"``).
    """

    def __init__(
        self,
        params: LegParams = LegParams(),
        gains: SlidingModeGains = SlidingModeGains(),
        torque_limit=None,
        n_legs: int = 1,
        model: str = "correct",
    ):
        if model not in MODELS:
            raise ValueError(f"model must be one of {tuple(MODELS)}, got {model!r}")
        self.model = model
        self._h, self._c, self._g = MODELS[model]
        self.params = params
        self.gains = gains
        if torque_limit is None:  # the leg's MJCF motors
            torque_limit = default_torque_limit()
        self.torque_limit = np.asarray(torque_limit, dtype=float)
        self.n_legs = n_legs
        self.reset()

    def reset(self, legs=None) -> None:
        if legs is None:
            self.error_integral = np.zeros((self.n_legs, 3))
            self.s_prev = np.zeros((self.n_legs, 3))
            self.s_dot = np.zeros((self.n_legs, 3))
            self.primed = np.zeros(self.n_legs, bool)
        else:
            self.error_integral[legs] = 0.0
            self.s_prev[legs] = 0.0
            self.s_dot[legs] = 0.0
            self.primed[legs] = False

    def step(
        self, q, qd, q_ref, qd_ref, qdd_ref, dt: float, scale=None, update=None, foot_force=None
    ):
        """Torque (n_legs, 3) tracking the joint reference (q_ref, qd_ref, qdd_ref).

        Args:
            q, qd: measured joint angles and speeds, (n_legs, 3).
            q_ref, qd_ref, qdd_ref: joint reference and its derivatives, (n_legs, 3).
            dt: tick length, s.
            scale: optional gain factors (n_legs, 5) for (lambda1, lambda2, kv, k_switch, phi).
            update: optional boolean (n_legs,): legs whose state advances (default all).
            foot_force: optional measured normal foot force (n_legs,), N: adds the feed-forward
                ``J^T (0, 0, F)``, the torque that carries the measured ground reaction (a
                payload) so the integral need not (``improved`` variant).
        """
        g = self.gains
        lam1, lam2 = np.asarray(g.lambda1), np.asarray(g.lambda2)
        kv, k_sw, phi = np.asarray(g.kv), np.asarray(g.k_switch), np.asarray(g.phi)
        if scale is not None:
            scale = np.asarray(scale, dtype=float)
            lam1, lam2, kv = lam1 * scale[:, 0:1], lam2 * scale[:, 1:2], kv * scale[:, 2:3]
            k_sw, phi = k_sw * scale[:, 3:4], phi * scale[:, 4:5]
        e = q_ref - q
        e_dot = qd_ref - qd
        s = e_dot + lam1 * e + lam2 * self.error_integral
        qr_dot = qd_ref + lam1 * e + lam2 * self.error_integral
        qr_ddot = qdd_ref + lam1 * e_dot + lam2 * e
        h = self._h(q, self.params)
        c = self._c(q, qd, self.params)
        f_hat = (
            np.einsum("nij,nj->ni", h, qr_ddot)
            + np.einsum("nij,nj->ni", c, qr_dot)
            + self._g(q, self.params)
        )
        raw_rate = np.where(self.primed[:, None], (s - self.s_prev) / dt, 0.0)
        alpha = dt / (g.sdot_filter + dt)
        s_dot = np.where(self.primed[:, None], self.s_dot + alpha * (raw_rate - self.s_dot), 0.0)
        k_fuzzy = fuzzy_gain(s, s_dot) / FUZZY_GAIN_MIN
        tau_raw = f_hat + kv * s + k_sw * k_fuzzy * saturation(s / phi)
        if foot_force is not None:
            tau_raw = tau_raw + jacobian(q, self.params)[:, 2, :] * np.asarray(foot_force)[:, None]
        tau = np.clip(tau_raw, -self.torque_limit, self.torque_limit)
        # conditional integration (anti-windup): not into a saturated torque
        integrate = (tau_raw == tau) | (np.sign(e) != np.sign(tau_raw))
        live = np.ones(len(q), bool) if update is None else np.asarray(update, bool)
        self.error_integral = np.where(
            live[:, None] & integrate, self.error_integral + e * dt, self.error_integral
        )
        self.s_prev = np.where(live[:, None], s, self.s_prev)
        self.s_dot = np.where(live[:, None], s_dot, self.s_dot)
        self.primed = self.primed | live
        return tau
