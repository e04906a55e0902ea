"""Named physics readouts of one leg in a compiled MuJoCo model (dm_control's "physics" layer).

Everything is looked up by name once (joints, actuators, sensors, sites) and read through index
arrays, so the env, the controllers' tests and the benchmarks never use a magic index. Positions
come out in the leg's paper frame (origin at joint 1, z down, x forward).
"""

from __future__ import annotations

import functools

import mujoco
import numpy as np

__all__ = ["LegReadout", "default_torque_limit"]


@functools.cache
def _leg_model_torque_limit() -> tuple[float, float, float]:
    from hexapod_env.assets import load_leg

    return tuple(LegReadout(load_leg()).torque_limit.tolist())


def default_torque_limit() -> np.ndarray:
    """Motor limits (coxa, femur, tibia) of the leg's MJCF (``assets/leg/leg.xml``), N m: the
    one place they are set; the controllers' default (read once)."""
    return np.array(_leg_model_torque_limit())


class LegReadout:
    """Indices and readouts of the leg whose element names start with ``prefix``.

    Args:
        model: compiled model holding joints ``{prefix}coxa``, ``{prefix}femur``,
            ``{prefix}tibia``, their motors of the same names, sensors ``{prefix}foot_force``
            and ``{prefix}foot_proximity`` and sites ``{prefix}foot`` / ``{prefix}foot_proximity``.
        prefix: ``""`` for the single leg, e.g. ``"front_left_"`` for a hexapod leg.
    """

    JOINTS = ("coxa", "femur", "tibia")

    def __init__(self, model: mujoco.MjModel, prefix: str = ""):
        self.model = model
        self.prefix = prefix
        try:
            joints = [model.joint(prefix + n) for n in self.JOINTS]
            self.actuator_ids = np.array([model.actuator(prefix + n).id for n in self.JOINTS])
            force = model.sensor(prefix + "foot_force")
            proximity = model.sensor(prefix + "foot_proximity")
            self.foot_site = model.site(prefix + "foot").id
            self.proximity_site = model.site(prefix + "foot_proximity").id
            self.coxa_body = model.body(prefix + "coxa").id
        except KeyError as exc:
            raise ValueError(f"model has no complete leg with prefix {prefix!r}: {exc}") from exc
        self.qpos_adr = np.array([j.qposadr[0] for j in joints])
        self.dof_adr = np.array([j.dofadr[0] for j in joints])
        self.force_adr = int(force.adr[0])
        self.proximity_adr = int(proximity.adr[0])
        self.torque_limit = model.actuator_ctrlrange[self.actuator_ids, 1].copy()

    # --- joint state -------------------------------------------------------------------------
    def joint_angles(self, data: mujoco.MjData) -> np.ndarray:
        """(q1, q2, q3), rad."""
        return data.qpos[self.qpos_adr].copy()

    def joint_velocities(self, data: mujoco.MjData) -> np.ndarray:
        """(q1', q2', q3'), rad/s."""
        return data.qvel[self.dof_adr].copy()

    # --- sensors (raw MuJoCo readings; see hexapod_env.sensors for the models) ---------------
    def foot_force(self, data: mujoco.MjData) -> float:
        """Touch sensor: normal ground-reaction force on the foot, N."""
        return float(data.sensordata[self.force_adr])

    def proximity_range(self, data: mujoco.MjData) -> float:
        """Rangefinder along the shank, m (-1: nothing within the cutoff)."""
        return float(data.sensordata[self.proximity_adr])

    def proximity_cos_down(self, data: mujoco.MjData) -> float:
        """Cosine between the rangefinder ray (site z axis) and the world's down direction."""
        return float(-data.site_xmat[self.proximity_site][8])

    # --- frames --------------------------------------------------------------------------------
    def paper_frame(self, data: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
        """(origin (3,), rotation (3, 3)) of the paper frame in world coordinates.

        The paper frame is the coxa body's frame with joint 1 turned back to zero.
        """
        q1 = data.qpos[self.qpos_adr[0]]
        c, s = np.cos(q1), np.sin(q1)
        rz_t = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])
        rot = data.xmat[self.coxa_body].reshape(3, 3) @ rz_t
        return data.xpos[self.coxa_body].copy(), rot

    def to_paper(self, data: mujoco.MjData, p_world: np.ndarray) -> np.ndarray:
        """A world point in the paper frame, m."""
        origin, rot = self.paper_frame(data)
        return rot.T @ (np.asarray(p_world) - origin)

    def foot_position(self, data: mujoco.MjData) -> np.ndarray:
        """Foot point M in the paper frame, m (needs ``mj_kinematics`` or a step)."""
        return self.to_paper(data, data.site_xpos[self.foot_site])

    def foot_jacobian(self, data: mujoco.MjData) -> np.ndarray:
        """d(foot point, paper frame)/d(q1, q2, q3), (3, 3), from ``mj_jacSite``."""
        jacp = np.zeros((3, self.model.nv))
        mujoco.mj_jacSite(self.model, data, jacp, None, self.foot_site)
        _, rot = self.paper_frame(data)
        return rot.T @ jacp[:, self.dof_adr]
