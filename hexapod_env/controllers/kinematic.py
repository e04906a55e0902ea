"""The kinematic control law (paper Sec. 5.1, Fig. 6, Algorithm 1, Eq. 8 and 15).

Reference implementation in plain numpy, batched over legs (arrays (n_legs, 3)); the compiled
controller (:mod:`hexapod_env.compiled.controller_tick`) is tested against it. No dynamic model:
the law sees only the foot reference, the measured joint angles and speeds, and the Jacobian.

Per tick of length dt:

1. Jacobian-transpose inverse kinematics (Eq. 8): ``de = p_ref - M(q)``,
   ``dq = alpha J^T de`` with the adaptive ``alpha``: the joint-space position error, obtained
   without inverting anything.
2. Speed loop (PI): ``w_ref = clip(Kp_p dq + Ki_p int(dq) + w_ff, +-speed_limit)``, where the
   optional feed-forward ``w_ff`` is the reference's joint speed (``improved`` variant; the
   paper's law has none).
3. Torque loop (PI): ``tau = Kp_w (w_ref - q') + Ki_w int(w_ref - q')``.

Anti-windup: an integrator does not integrate in a direction that would push a saturated output
further (conditional integration). Bumpless transfer: ``step(..., track=, target=)`` first sets
the speed integrator so that the output equals a given torque (back-calculation).
"""

from __future__ import annotations

import numpy as np

from hexapod_env.controllers.gains import KinematicGains
from hexapod_env.kinematics import jacobian_transpose_step
from hexapod_env.readouts import default_torque_limit
from hexapod_env.robot import LegParams

__all__ = ["KinematicLaw"]


class KinematicLaw:
    """PI-PI cascade on the Jacobian-transpose IK error, for ``n_legs`` legs.

    State (explicit, arrays (n_legs, 3)): ``position_integral`` (rad s), ``speed_integral``
    (rad). :meth:`reset` zeroes it (for all legs, or the legs of a boolean mask).
    """

    def __init__(
        self,
        params: LegParams = LegParams(),
        gains: KinematicGains = KinematicGains(),
        torque_limit=None,
        n_legs: int = 1,
    ):
        self.params = params
        self.gains = gains
        if torque_limit is None:  # the leg's MJCF motors
            torque_limit = default_torque_limit()
        self.torque_limit = np.asarray(torque_limit, dtype=float)
        self.n_legs = n_legs
        self.reset()

    def reset(self, legs=None) -> None:
        if legs is None:
            self.position_integral = np.zeros((self.n_legs, 3))
            self.speed_integral = np.zeros((self.n_legs, 3))
        else:
            self.position_integral[legs] = 0.0
            self.speed_integral[legs] = 0.0

    def step(
        self, q, qd, p_ref, dt: float, w_ff=None, scale=None, update=None, track=None, target=None
    ) -> np.ndarray:
        """Torque (n_legs, 3) for joint angles ``q``, speeds ``qd`` and foot reference ``p_ref``.

        Args:
            q, qd: measured joint angles (rad) and speeds (rad/s), (n_legs, 3).
            p_ref: foot reference in the paper frame (m), (n_legs, 3).
            dt: tick length, s.
            w_ff: optional joint-speed feed-forward (rad/s), (n_legs, 3).
            scale: optional multiplicative gain factors (n_legs, 4) for (position_kp,
                position_ki, speed_kp, speed_ki); None is 1.
            update: optional boolean (n_legs,): legs whose integrators advance (default all).
            track, target: optional boolean (n_legs,) and torque (n_legs, 3): for the tracked
                legs the speed integrator is first set so that the output equals ``target``
                (bumpless transfer by back-calculation: the law takes over from another one
                without a torque jump).
        """
        g = self.gains
        kp_p, ki_p = np.asarray(g.position_kp), np.asarray(g.position_ki)
        kp_w, ki_w = np.asarray(g.speed_kp), np.asarray(g.speed_ki)
        if scale is not None:
            scale = np.asarray(scale, dtype=float)
            kp_p, ki_p = kp_p * scale[:, 0:1], ki_p * scale[:, 1:2]
            kp_w, ki_w = kp_w * scale[:, 2:3], ki_w * scale[:, 3:4]
        dq = jacobian_transpose_step(q, p_ref, self.params)
        w_ref_raw = kp_p * dq + ki_p * self.position_integral
        if w_ff is not None:
            w_ref_raw = w_ref_raw + w_ff
        w_ref = np.clip(w_ref_raw, -g.speed_limit, g.speed_limit)
        # conditional integration: stop integrating into a saturated speed reference
        pos_ok = (w_ref_raw == w_ref) | (np.sign(dq) != np.sign(w_ref_raw))
        e_w = w_ref - qd
        if track is not None:
            matched = (np.asarray(target, dtype=float) - kp_w * e_w) / ki_w
            self.speed_integral = np.where(np.asarray(track)[:, None], matched, self.speed_integral)
        tau_raw = kp_w * e_w + ki_w * self.speed_integral
        tau = np.clip(tau_raw, -self.torque_limit, self.torque_limit)
        speed_ok = (tau_raw == tau) | (np.sign(e_w) != np.sign(tau_raw))
        live = np.ones((len(q), 1), bool) if update is None else np.asarray(update)[:, None]
        self.position_integral = self.position_integral + np.where(pos_ok & live, dq * dt, 0.0)
        self.speed_integral = self.speed_integral + np.where(speed_ok & live, e_w * dt, 0.0)
        return tau
