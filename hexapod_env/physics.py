"""Physics readouts of a robot in a compiled model, in dm_control's ``Physics`` style.

One object per env binds the model, its ``MjData`` and the legs' named indices
(:class:`hexapod_env.readouts.LegReadout`), and answers one-line questions about the physical
state: joint angles, foot positions and forces, contact, the rail platform's height, the motors'
torque limits. The task (observation, reward, termination) is built on top of these readouts in
the envs, never from raw ``qpos`` / ``sensordata`` indices. Arrays are per leg, (n_legs, ...).
:class:`HexapodPhysics` adds the hexapod body's readouts (torso pose, height, uprightness, body
velocity, the IMU's gyro and gravity direction).
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from hexapod_env.body_frames import attitude_from_quaternion
from hexapod_env.readouts import LegReadout

__all__ = ["HexapodPhysics", "LegsPhysics"]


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


class HexapodPhysics(LegsPhysics):
    """:class:`LegsPhysics` plus the hexapod body's readouts: the torso's pose from its free
    joint ``root``, the IMU (``imu_quat``, ``imu_gyro`` at the torso origin, axes aligned).

    Args:
        model: the compiled hexapod model (joint ``root``, sensors ``imu_quat``, ``imu_gyro``).
        data: its ``MjData``.
        prefixes: leg name prefixes (:data:`hexapod_env.assets.HEXAPOD_LEG_PREFIXES`).
    """

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, prefixes):
        super().__init__(model, data, prefixes)
        root = model.joint("root")
        self.root_qpos = int(root.qposadr[0])  # x, y, z, then the quaternion
        self.root_dof = int(root.dofadr[0])
        self._quat = int(model.sensor("imu_quat").adr[0])
        self._gyro = int(model.sensor("imu_gyro").adr[0])
        # scratch for _rotation (read several times per agent step; never handed out)
        self._unit = np.empty(4)
        self._matrix = np.empty(9)

    def torso_position(self) -> np.ndarray:
        """(3,) world position of the torso origin, m."""
        return self.data.qpos[self.root_qpos : self.root_qpos + 3].copy()

    def torso_quaternion(self) -> np.ndarray:
        """(4,) body-to-world quaternion (w, x, y, z) of the torso (free joint)."""
        return self.data.qpos[self.root_qpos + 3 : self.root_qpos + 7].copy()

    def torso_height(self) -> float:
        """World z of the torso origin, m (1.15 m standing at home on flat ground)."""
        return float(self.data.qpos[self.root_qpos + 2])

    def torso_upright(self) -> float:
        """Cosine of the angle between the torso's z axis and the world's vertical."""
        # Python floats: the same IEEE operations as on numpy scalars, without their overhead
        w, x, y, z = self.data.qpos[self.root_qpos + 3 : self.root_qpos + 7].tolist()
        norm = w * w + x * x + y * y + z * z
        return 1.0 - 2.0 * (x * x + y * y) / norm if norm > 0 else math.nan

    def tilt(self) -> float:
        """Angle between the torso's z axis and the world's vertical, degrees."""
        return math.degrees(math.acos(min(max(self.torso_upright(), -1.0), 1.0)))

    def torso_attitude(self) -> tuple[float, float, float]:
        """(roll, pitch, yaw) of the torso, rad (Z-Y-X, as
        :func:`hexapod_env.body_frames.attitude_from_quaternion`)."""
        return attitude_from_quaternion(
            self.data.qpos[self.root_qpos + 3 : self.root_qpos + 7].tolist()
        )

    def yaw(self) -> float:
        """Heading of the torso, rad (Z-Y-X: rotation about the world's z)."""
        return self.torso_attitude()[2]

    def body_velocity(self) -> np.ndarray:
        """(3,) linear velocity of the torso origin in the body frame, m/s (the free joint's
        world velocity rotated into the body: what an ideal state estimator gives)."""
        world = self.data.qvel[self.root_dof : self.root_dof + 3]
        quat = self.data.qpos[self.root_qpos + 3 : self.root_qpos + 7]
        return _rotation(quat, self._unit, self._matrix).T @ world

    def gyro(self) -> np.ndarray:
        """(3,) IMU angular velocity in the body frame, rad/s (MuJoCo's sensor: one tick old)."""
        return self.data.sensordata[self._gyro : self._gyro + 3].copy()

    def gravity(self) -> np.ndarray:
        """(3,) unit gravity direction in the body frame, from the IMU quaternion ((0, 0, -1)
        upright)."""
        quat = self.data.sensordata[self._quat : self._quat + 4]
        return -_rotation(quat, self._unit, self._matrix)[2]


_IDENTITY = np.array([1.0, 0.0, 0.0, 0.0])


def _rotation(quat, unit: np.ndarray | None = None, out: np.ndarray | None = None) -> np.ndarray:
    """Rotation matrix (3, 3) of a (w, x, y, z) quaternion (normalised here), a view of
    ``out`` (9,) when given; ``unit`` (4,) is scratch for the normalised quaternion."""
    out = np.empty(9) if out is None else out
    q = np.asarray(quat, dtype=float)
    norm = float(q @ q)
    if norm > 0:
        unit = np.divide(q, math.sqrt(norm), out=unit)
    else:
        unit = _IDENTITY
    mujoco.mju_quat2Mat(out, unit)
    return out.reshape(3, 3)
