"""The MJCF models of the leg and the hexapod, and the code that loads them.

``leg/scene.xml`` and ``hexapod/scene.xml`` hold the paper's numbers (Table 1) and can be opened
directly in MuJoCo's viewer (use an absolute path: MuJoCo resolves the hexapod's ``<model>``
include against the working directory otherwise). The loaders here build the same models
through ``mujoco.MjSpec``, so the geometry, masses and contact can follow a
:class:`~hexapod_env.robot.LegParams`, :class:`~hexapod_env.robot.BodyParams` and
:class:`~hexapod_env.robot.ContactParams`, and the leg can ride a vertical rail with a payload.
With default arguments the loaders return exactly the XML files' models.

``shank_collision=True`` (the envs' default since HexapodLeg-v2 / Hexapod-v1) adds collision
geometry to the femur and the tibia against the terrain (:func:`add_shank_collision`): in the
XML files every segment is visual only and just the foot sphere touches the ground.
"""

from __future__ import annotations

import math
from pathlib import Path

import mujoco
import numpy as np

from hexapod_env.robot import GROUND_Z, BodyParams, ContactParams, LegParams

__all__ = [
    "HEXAPOD_LEG_PREFIXES",
    "HEXAPOD_SCENE_XML",
    "LEG_SCENE_XML",
    "MOUNTS",
    "SHANK_COLLISION_BIT",
    "SHANK_SEGMENTS",
    "add_shank_collision",
    "check_mount_payload",
    "hexapod_spec",
    "leg_spec",
    "load_hexapod",
    "load_leg",
]

ASSETS_DIR = Path(__file__).resolve().parent
LEG_SCENE_XML = ASSETS_DIR / "leg" / "scene.xml"
HEXAPOD_SCENE_XML = ASSETS_DIR / "hexapod" / "scene.xml"

MOUNTS = ("fixed", "rail")
"""``fixed``: the platform is welded to the world (the paper's simulation). ``rail``: the platform
carries ``payload_kg`` and slides on a frictionless vertical rail (joint ``rail``), held by the
leg in support and by the ``rail_support`` actuator (the rest of the robot) otherwise; the rail
stands on a carriage (joint ``carriage``, along x) that the rest of the robot drives forward
(force actuator ``carriage_drive``) while the foot is planted, as a walking body moves over its
stance foot."""

RAIL_TRAVEL = 0.3  # m, rail range either side of the home height
RAIL_SUPPORT_LIMIT = 2000.0  # N, force range of the rest-of-robot actuator on the rail
CARRIAGE_FORCE_LIMIT = 2000.0  # N, force range of the rest-of-robot drive on the carriage

HEXAPOD_LEG_PREFIXES = tuple(
    f"{module}_{side}_" for module in ("front", "middle", "rear") for side in ("left", "right")
)
"""Leg name prefixes in actuator order: front_left, front_right, middle_left, ..., rear_right."""


def _apply_leg_params(spec: mujoco.MjSpec, params: LegParams, prefix: str = "") -> None:
    """Write segment lengths, CoMs, masses, inertias and the foot size into ``spec``."""
    names = ("coxa", "femur", "tibia")
    for i, name in enumerate(names, start=1):
        length, com, mass = params.lengths[i - 1], params.com_distances[i - 1], params.masses[i - 1]
        body = spec.body(prefix + name)
        body.mass = mass
        body.ipos = [0.0, 0.0, com]
        body.inertia = params.inertia(i)
        geom = spec.geom(prefix + name)
        geom.size = [params.width / 2.0, params.height / 2.0, length / 2.0]
        geom.pos = [0.0, 0.0, length / 2.0]
    spec.body(prefix + "femur").pos = [0.0, 0.0, params.l1]
    spec.body(prefix + "tibia").pos = [0.0, 0.0, params.l2]
    foot = [0.0, 0.0, params.l3]
    spec.geom(prefix + "foot").pos = foot
    spec.geom(prefix + "foot").size = [params.foot_radius, 0.0, 0.0]
    spec.site(prefix + "foot").pos = foot
    spec.site(prefix + "foot").size = [params.foot_radius * 1.3, 0.0, 0.0]
    spec.site(prefix + "foot_proximity").pos = foot


def _apply_contact(spec: mujoco.MjSpec, contact: ContactParams, prefix: str = "") -> None:
    foot = spec.geom(prefix + "foot")
    foot.solref = list(contact.solref)
    foot.solimp = list(contact.solimp)
    foot.friction = [contact.friction, 0.005, 0.0001]


SHANK_SEGMENTS = ("femur", "tibia")
"""The segments that get collision geometry (``<prefix><segment>_collision``); the coxa hangs
0.1 m below the hip, 1 m above the ground, and never reaches it."""

SHANK_COLLISION_BIT = 2
"""The contact bit of the segments' collision geoms: their ``conaffinity`` is this bit alone and
their ``contype`` 0, so they collide only with geoms whose ``contype`` has it (the terrain:
the floor, the step, the heightfield), never with each other, a foot or the body."""


def add_shank_collision(
    spec: mujoco.MjSpec, params: LegParams, contact: ContactParams, prefix: str = ""
) -> None:
    """Give the femur and the tibia of the leg ``prefix`` a collision capsule against the
    terrain (in place), and let the scene's ``floor`` collide with them.

    Each capsule runs along its segment's axis with the bar's half width as radius (a capsule
    of 1.5 cm around the 3 x 3 cm bar: it covers the bar's faces, the corners lie 6 mm
    outside it). The femur's runs from joint 2 to joint 3; the tibia's from joint 3 to where
    the foot sphere is as wide as the bar (``l3 - sqrt(r_foot^2 - (w/2)^2)``), so the capsule
    meets the sphere there and, below any knee, never reaches deeper than the foot: standing,
    only the foot touches the ground, as before. The contact is the foot's (``solref``,
    ``solimp``, ``friction`` of ``contact``, priority 1). The capsules are massless (the
    segments' inertials are explicit) and in geom group 3 with the foot.
    """
    radius = params.width / 2.0
    if params.foot_radius <= radius:
        raise ValueError("the foot sphere must be wider than the bar to hold the shank's end")
    tibia_end = params.l3 - math.sqrt(params.foot_radius**2 - radius**2)
    for segment, end in (("femur", params.l2), ("tibia", tibia_end)):
        body = spec.body(prefix + segment)
        geom = body.add_geom()
        geom.name = f"{prefix}{segment}_collision"
        geom.type = mujoco.mjtGeom.mjGEOM_CAPSULE
        geom.fromto = [0.0, 0.0, 0.0, 0.0, 0.0, end]
        geom.size = [radius, 0.0, 0.0]
        geom.contype = 0
        geom.conaffinity = SHANK_COLLISION_BIT
        geom.condim = 3
        geom.priority = 1
        geom.group = 3
        geom.density = 0.0
        geom.mass = 0.0
        geom.solref = list(contact.solref)
        geom.solimp = list(contact.solimp)
        geom.friction = [contact.friction, 0.005, 0.0001]
        geom.rgba = [0.9, 0.5, 0.2, 0.25]
    floor = spec.geom("floor")
    floor.contype = int(floor.contype) | SHANK_COLLISION_BIT
    # a tibia now has two collision geoms, so MuJoCo's mid-phase would test it against the
    # world's geoms through the world body's bounding-volume tree, built at compile time: the
    # step that randomize_terrain moves at every reset would be culled where it was compiled
    # (measured: no foot or shank contact with a moved step); without the mid-phase every
    # pair of the two bodies is tested (a handful of geoms)
    spec.option.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_MIDPHASE)


def _add_force_motor(spec: mujoco.MjSpec, name: str, joint: str, limit: float) -> None:
    """A motor (force in N, ctrl limited to +-limit) on a slide joint."""
    motor = spec.add_actuator()
    motor.name = name
    motor.target = joint
    motor.trntype = mujoco.mjtTrn.mjTRN_JOINT
    motor.ctrlrange = [-limit, limit]
    motor.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE


def _home_qpos(params: LegParams) -> np.ndarray:
    from hexapod_env.kinematics import inverse_kinematics

    return inverse_kinematics(np.array([0.0, 0.0, GROUND_Z]), params)


def check_mount_payload(mount: str, payload_kg: float) -> None:
    """A rail carries a platform (payload_kg > 0); a fixed mount carries nothing (0): the one
    check of the pair, for the scene and the env."""
    if mount == "fixed" and payload_kg != 0.0:
        raise ValueError("payload_kg needs mount='rail': a fixed mount carries no load")
    if mount == "rail" and payload_kg <= 0.0:
        raise ValueError("mount='rail' needs payload_kg > 0 (the platform's own mass)")


def leg_spec(
    params: LegParams = LegParams(),
    contact: ContactParams = ContactParams(),
    mount: str = "fixed",
    payload_kg: float = 0.0,
    shank_collision: bool = False,
) -> mujoco.MjSpec:
    """The single-leg scene as an editable ``MjSpec``; see :func:`load_leg`."""
    if mount not in MOUNTS:
        raise ValueError(f"mount must be one of {MOUNTS}, got {mount!r}")
    if not (math.isfinite(payload_kg) and payload_kg >= 0.0):
        raise ValueError(f"payload_kg must be finite and >= 0, got {payload_kg!r}")
    check_mount_payload(mount, payload_kg)
    spec = mujoco.MjSpec.from_file(str(LEG_SCENE_XML))
    _apply_leg_params(spec, params)
    _apply_contact(spec, contact)
    if shank_collision:
        add_shank_collision(spec, params, contact)
    mount_body = spec.body("mount")
    mount_body.pos = [0.0, 0.0, GROUND_Z + params.foot_radius]
    home = _home_qpos(params)
    if mount == "rail":
        mount_body.mass = payload_kg
        mount_body.ipos = [0.0, 0.0, 0.0]
        mount_body.inertia = [payload_kg * 0.01] * 3
        mount_body.explicitinertial = True
        carriage = mount_body.add_joint()
        carriage.name = "carriage"
        carriage.type = mujoco.mjtJoint.mjJNT_SLIDE
        carriage.axis = [1.0, 0.0, 0.0]  # paper x: world forward
        rail = mount_body.add_joint()
        rail.name = "rail"
        rail.type = mujoco.mjtJoint.mjJNT_SLIDE
        rail.axis = [0.0, 0.0, -1.0]  # paper -z: world up
        rail.range = [-RAIL_TRAVEL, RAIL_TRAVEL]
        rail.limited = mujoco.mjtLimited.mjLIMITED_TRUE
        # the joint list of `mount` is new, so the leg joints keep their order after it
        _add_force_motor(spec, "rail_support", "rail", RAIL_SUPPORT_LIMIT)
        _add_force_motor(spec, "carriage_drive", "carriage", CARRIAGE_FORCE_LIMIT)
        sensor = spec.add_sensor()
        sensor.name = "rail_pos"
        sensor.type = mujoco.mjtSensor.mjSENS_JOINTPOS
        sensor.objtype = mujoco.mjtObj.mjOBJ_JOINT
        sensor.objname = "rail"
        spec.key("home").qpos = [0.0, 0.0, *home]
    else:
        spec.key("home").qpos = list(home)
    return spec


def load_leg(
    params: LegParams = LegParams(),
    contact: ContactParams = ContactParams(),
    mount: str = "fixed",
    payload_kg: float = 0.0,
    shank_collision: bool = False,
) -> mujoco.MjModel:
    """Compile the single-leg scene.

    Args:
        params: leg geometry and masses (default: the paper's Table 1).
        contact: foot-ground spring-damper (Eq. 12).
        mount: ``"fixed"`` or ``"rail"``, see :data:`MOUNTS`.
        payload_kg: mass of the platform on the rail (``mount="rail"`` only), kg.
        shank_collision: give the femur and tibia collision capsules against the terrain
            (:func:`add_shank_collision`).

    The platform is placed so that the foot point is on the ground at z_paper = 1.1 m
    (:data:`~hexapod_env.robot.GROUND_Z`) when the foot sphere touches it. Joint order:
    ``[carriage, rail], coxa, femur, tibia``; actuator order
    ``coxa, femur, tibia, [rail_support, carriage_drive]``.
    """
    return leg_spec(params, contact, mount, payload_kg, shank_collision).compile()


def hexapod_spec(
    leg: LegParams = LegParams(),
    body: BodyParams = BodyParams(),
    contact: ContactParams = ContactParams(),
    shank_collision: bool = False,
) -> mujoco.MjSpec:
    """The hexapod scene as an editable ``MjSpec``; see :func:`load_hexapod`."""
    if body.modules != ("front", "middle", "rear"):
        raise ValueError("the hexapod model has exactly the modules ('front', 'middle', 'rear')")
    spec = mujoco.MjSpec.from_file(str(HEXAPOD_SCENE_XML))
    half = [body.module_length / 2, body.module_width / 2, body.module_thickness / 2]
    inertia = [
        body.module_mass * (half[1] ** 2 + half[2] ** 2) / 3.0,
        body.module_mass * (half[0] ** 2 + half[2] ** 2) / 3.0,
        body.module_mass * (half[0] ** 2 + half[1] ** 2) / 3.0,
    ]
    for module, x in zip(body.modules, body.module_x(), strict=True):
        mod = spec.body(f"{module}_module")
        mod.pos = [float(x), 0.0, 0.0]
        mod.mass = body.module_mass
        mod.inertia = inertia
        spec.geom(f"{module}_module").size = half
        for side, sign in (("left", 1.0), ("right", -1.0)):
            prefix = f"{module}_{side}_"
            _apply_leg_params(spec, leg, prefix)
            _apply_contact(spec, contact, prefix)
            if shank_collision:
                add_shank_collision(spec, leg, contact, prefix)
            frame = spec.body(prefix + "coxa").frame
            frame.pos = [0.0, sign * body.hip_lateral, -half[2]]
    torso_z = GROUND_Z + leg.foot_radius + half[2]
    spec.body("torso").pos = [0.0, 0.0, torso_z]
    home = _home_qpos(leg)
    spec.key("home").qpos = [0.0, 0.0, torso_z, 1.0, 0.0, 0.0, 0.0, *np.tile(home, 6)]
    return spec


def load_hexapod(
    leg: LegParams = LegParams(),
    body: BodyParams = BodyParams(),
    contact: ContactParams = ContactParams(),
    shank_collision: bool = False,
) -> mujoco.MjModel:
    """Compile the hexapod scene: free-floating torso (joint ``root``), three modules, six legs
    (prefixes :data:`HEXAPOD_LEG_PREFIXES`), 18 torque motors, body IMU (``imu_acc``,
    ``imu_gyro``, ``imu_quat``) and per-foot ``foot_force`` / ``foot_proximity`` sensors;
    ``shank_collision``: femur and tibia collision capsules (:func:`add_shank_collision`)."""
    return hexapod_spec(leg, body, contact, shank_collision).compile()
