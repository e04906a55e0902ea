"""Physics readouts of a robot in a compiled model, in dm_control's ``Physics`` style.

One object per env binds the model, its ``MjData`` and the legs' named indices
(:class:`hexapod_env.readouts.LegReadout`), and answers one-line questions about the physical
state: joint angles, foot positions and forces, contact, the rail platform's height, the motors'
torque limits. The task (observation, reward, termination) is built on top of these readouts in
the envs, never from raw ``qpos`` / ``sensordata`` indices. Arrays are per leg, (n_legs, ...).
The hexapod adds its body's readouts (torso height, uprightness, body velocity) here.
"""

from __future__ import annotations

import mujoco
import numpy as np

from hexapod_env.readouts import LegReadout

__all__ = ["LegsPhysics"]


class LegsPhysics:
    """Readouts of the legs ``prefixes`` of ``model`` in ``data``.

    Args:
        model: the compiled model.
        data: its ``MjData`` (the one the simulation steps).
        prefixes: leg name prefixes (``[""]`` for the single leg).
        platform_joint: name of the joint whose position is the platform's height (the rail
            mount's ``"rail"``), or None.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        prefixes,
        platform_joint: str | None = None,
    ):
        self.model = model
        self.data = data
        self.legs = [LegReadout(model, p) for p in prefixes]
        self.n_legs = len(self.legs)
        self._qpos_adr = np.array([leg.qpos_adr for leg in self.legs])
        self._dof_adr = np.array([leg.dof_adr for leg in self.legs])
        self._force_adr = np.array([leg.force_adr for leg in self.legs])
        self._platform = None if platform_joint is None else model.joint(platform_joint).qposadr[0]

    # --- joints ----------------------------------------------------------------------------------
    def joint_angles(self) -> np.ndarray:
        """(n_legs, 3) joint angles (coxa, femur, tibia), rad."""
        return self.data.qpos[self._qpos_adr]

    def joint_velocities(self) -> np.ndarray:
        """(n_legs, 3) joint speeds, rad/s."""
        return self.data.qvel[self._dof_adr]

    def torque_limit(self) -> np.ndarray:
        """(n_legs, 3) motor torque limits, N m: the actuators' ``ctrlrange`` in the MJCF."""
        return np.array([leg.torque_limit for leg in self.legs])

    # --- feet ------------------------------------------------------------------------------------
    def foot_position(self) -> np.ndarray:
        """(n_legs, 3) foot points in each leg's paper frame, m."""
        return np.array([leg.foot_position(self.data) for leg in self.legs])

    def foot_force(self) -> np.ndarray:
        """(n_legs,) raw touch-sensor readings (normal ground force), N."""
        return self.data.sensordata[self._force_adr]

    def foot_contact(self) -> np.ndarray:
        """(n_legs,) whether each foot's touch sensor reads a force."""
        return self.foot_force() > 0.0

    def proximity_range(self) -> np.ndarray:
        """(n_legs,) raw rangefinder readings along the shanks, m (-1: nothing in range)."""
        return np.array([leg.proximity_range(self.data) for leg in self.legs])

    def proximity_cos_down(self) -> np.ndarray:
        """(n_legs,) cosine between each rangefinder ray and the world's down direction."""
        return np.array([leg.proximity_cos_down(self.data) for leg in self.legs])

    # --- the platform ----------------------------------------------------------------------------
    def platform_height(self) -> float | None:
        """Height of the platform on its rail relative to home, m (None: no platform joint)."""
        return None if self._platform is None else float(self.data.qpos[self._platform])
