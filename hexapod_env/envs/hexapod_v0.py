"""Hexapod-v0: the paper's six-legged robot walking under six hybrid-controlled legs, as a
Gymnasium env."""

from __future__ import annotations

import dataclasses
import functools
import itertools
import math
from typing import ClassVar

import mujoco
import numpy as np
from gymnasium import spaces

from hexapod_env.assets import HEXAPOD_LEG_PREFIXES, HEXAPOD_SCENE_XML, hexapod_spec
from hexapod_env.body_frames import (
    body_to_leg,
    hip_positions,
    neutral_footholds,
    nominal_body_height,
)
from hexapod_env.body_plan import command_workspace, plan_walk
from hexapod_env.controllers import GAIN_NAMES
from hexapod_env.controllers.gains import ControllerGains
from hexapod_env.decision.neutrosophic import FORCE_PROFILE
from hexapod_env.envs.arguments import SETTINGS
from hexapod_env.envs.base import LEG_OBSERVATION_SIZE, HybridControlEnv, check_law
from hexapod_env.envs.tasks import HEXAPOD_REWARD_TERMS, Task, WalkingTask
from hexapod_env.gait import (
    COMMAND_RAMPS,
    FOOTHOLD_SIGNS,
    GAIT_SHAPES,
    GAITS,
    LIFT_PROFILES,
    WalkParams,
)
from hexapod_env.kinematics import UnreachableTargetError, forward_kinematics, inverse_kinematics
from hexapod_env.landing import LANDINGS, LandingParams
from hexapod_env.layout import Field, Layout
from hexapod_env.load_sharing import model_com_xy
from hexapod_env.physics import HexapodPhysics
from hexapod_env.posture import PostureParams
from hexapod_env.robot import BodyParams, LegParams
from hexapod_env.scenario import check_number, upload_heightfield
from hexapod_env.settings import Choice, Flag, Number, Optional, Setting, Settings, Span
from hexapod_env.simulation import BodyLayer, check_plan_reach
from hexapod_env.stance_force import StanceForceParams
from hexapod_env.terrain import TerrainParams, add_terrain, at_level, terrain_height
from hexapod_env.velocity_feedback import VelocityFeedbackParams

__all__ = [
    "BODY_OBSERVATION",
    "HEXAPOD_REWARD_TERMS",
    "HEXAPOD_SETTINGS",
    "LOAD_FEED_FORWARDS",
    "VARIANT_DEFAULTS",
    "VARIANT_DEFAULTS_V0",
    "VARIANT_TABLES",
    "HexapodEnv",
    "HexapodPhysics",
]

N_LEGS = len(HEXAPOD_LEG_PREFIXES)
LOAD_FEED_FORWARDS = ("plan", "measured", "none")
COMMAND_CHECKS = ("workspace", "stroke")
SCHEDULE_DRAWS = 20  # draws of a changing command's schedule before its ranges are refused
LOAD_SHARE_COMS = ("model", "origin")
FOOTHOLD_OFFSET = (
    0.25  # m: clears the singular line up to 0.3 m/s forward (docs/hexapod_walking.md)
)
# what each built-in variant needs to walk (docs/hexapod_walking.md, section 3): the paper's
# hard switch restarts the dynamic law's integrators at every touchdown, so its support legs
# only carry their ~100 N share with every gain x2 and the planned load fed forward; the
# improved variant walks at the nominal gains. Both feed the planned load forward (section 7:
# with its measured-force feed-forward, the improved variant's stance loads missed their plan
# by up to 38 % and its middle feet were down 39 % of the cycle against 60 % planned); v0's
# table (`variant_defaults="v0"`) keeps the measured force for the improved variant
VARIANT_DEFAULTS = {
    "paper": {"gain_scale": 2.0, "load_feed_forward": "plan"},
    "improved": {"gain_scale": 2.0, "load_feed_forward": "plan"},
}
VARIANT_DEFAULTS_V0 = {
    "paper": {"gain_scale": 2.0, "load_feed_forward": "plan"},
    "improved": {"gain_scale": 1.0, "load_feed_forward": "measured"},
}
VARIANT_TABLES = {"v1": VARIANT_DEFAULTS, "v0": VARIANT_DEFAULTS_V0}

# the body entries appended to the six per-leg blocks: (name, size, doc, low, high)
BODY_OBSERVATION = Layout(
    "body_observation",
    (
        (
            "body_height",
            1,
            "m, torso height above the ground under the hips (free joint)",
            0.0,
            3.0,
        ),
        ("gravity", 3, "gravity direction in the body frame (IMU quaternion)", -1.0, 1.0),
        ("body_linear_velocity", 3, "m/s, body frame (free joint)", -10.0, 10.0),
        ("body_angular_velocity", 3, "rad/s, body frame (IMU gyro)", -50.0, 50.0),
        ("command", 3, "(vx, vy) m/s and yaw rate rad/s, body frame, ramped", -1.0, 1.0),
        ("foot_contact", 6, "1 while the foot's touch sensor reads a force", 0.0, 1.0),
    ),
)
BODY_OFFSET = N_LEGS * LEG_OBSERVATION_SIZE  # 126: the body entries start after the legs
OBSERVATION_SIZE = BODY_OFFSET + BODY_OBSERVATION.size  # 145
_GRAVITY = BODY_OBSERVATION.slice("gravity")
_LINEAR = BODY_OBSERVATION.slice("body_linear_velocity")
_ANGULAR = BODY_OBSERVATION.slice("body_angular_velocity")
_COMMAND = BODY_OBSERVATION.slice("command")
_CONTACT = BODY_OBSERVATION.slice("foot_contact")
_BODY_LOW = np.concatenate([np.full(f.size, f.low) for f in BODY_OBSERVATION])
_BODY_HIGH = np.concatenate([np.full(f.size, f.high) for f in BODY_OBSERVATION])
# the ufunc behind np.clip, called without np.clip's Python-level argument handling (a fifth of
# its cost on the body's 13 values); numpy < 2 keeps it in np.core
_clip = (np._core if hasattr(np, "_core") else np.core).umath.clip


MAX_COMMAND = 1.0  # m/s and rad/s: the command's observation range (fixed or drawn)
PERIOD_RANGE = (0.5, 20.0)  # s, gait cycle: a swing of 0.2 s or more (tripod, duty 0.6)
MAX_WALK_TIME = 60.0  # s: the plan and the reference table take ~1.3 kB per 1 ms tick
MAX_STRIDE = 0.4  # m, the longest support stroke of any foot (modules are 0.55 m apart)
MAX_PAYLOAD_KG = 30.0  # kg, 2.5 x the body's 12 kg (tested: 12 kg)
MAX_RESET_NOISE = 0.05  # rad (and rad/s, m/s)
HIP_RADIUS = 0.6  # m, hypot(0.55, 0.25) rounded: the farthest hip from the body's centre
# the step terrain's near edge, world x: ahead of the front feet (x = 0.55 m at home), moved
# forward with them by a positive foothold_offset (the feet must not start inside the box)
STEP_X_RANGE = (0.7, 0.9)
_HFIELD_CELLS = 400_000  # the rough terrain's resolution coarsens beyond this many cells
MAX_TERRAIN_HEIGHT = 0.05  # m, roughness and step height (the swing lifts 0.08 m)

# the hexapod's own settings: its gains, the walk (the body layer's command and gait), the
# payload, the fall limits and the body's reward weights
HEXAPOD_SETTINGS = Settings(
    (
        Setting(
            "per_leg_gains",
            False,
            '`"gains"`: one factor per gain and leg (54) instead of per gain (9)',
            Flag(),
            group="action",
        ),
        Setting(
            "gain_scale",
            None,
            "every gain of every leg x this factor; None: the variant's (2 for both: "
            '`VARIANT_DEFAULTS`; `variant_defaults="v0"`: `improved` 1)',
            Optional(Number(0.25, False, 4.0)),
            group="controller",
        ),
        Setting(
            "load_feed_forward",
            None,
            'what the dynamic law feeds forward as J^T (0, 0, F): `"plan"` (the planned share '
            'of the weight), `"measured"` (the measured foot force) or `"none"`; None: the '
            'variant\'s (`"plan"` for both; `variant_defaults="v0"`: `improved` `"measured"`)',
            Optional(Choice(LOAD_FEED_FORWARDS)),
            group="controller",
        ),
        Setting(
            "kinematic_feed_forward",
            True,
            "the kinematic law adds the reference's joint speed to its speed reference, in both "
            "variants, so a swing foot follows its reference and lands on time; None: the "
            "variant's own (on for `improved`, off for `paper`, whose feet then lag their swing "
            "and land late)",
            Optional(Flag()),
            group="controller",
        ),
        Setting(
            "variant_defaults",
            "v1",
            "the table of per-variant values the None-valued `gain_scale` and "
            '`load_feed_forward` take: `"v1"` (`VARIANT_DEFAULTS`) or `"v0"` '
            "(`VARIANT_DEFAULTS_V0`: the improved variant feeds its measured foot force forward)",
            Choice(tuple(VARIANT_TABLES)),
            group="controller",
        ),
        Setting(
            "gait", "tripod", "the gait (`hexapod_env.gait.GAITS`)", Choice(GAITS), group="walk"
        ),
        *(
            Setting(
                name,
                default,
                f"commanded {what}, body frame (the command's observation range), within the "
                "legs' stroke (below)",
                Number(-MAX_COMMAND, False, MAX_COMMAND),
                unit,
                "walk",
            )
            for name, default, what, unit in (
                ("forward_speed", 0.1, "forward speed", "m/s"),
                ("lateral_speed", 0.0, "lateral speed (left)", "m/s"),
                ("yaw_rate", 0.0, "yaw rate", "rad/s"),
            )
        ),
        *(
            Setting(
                f"{name}_range",
                None,
                f"draw `{name}` U(lo, hi) at every reset instead (None: the fixed value)",
                Span(-MAX_COMMAND, MAX_COMMAND),
                unit,
                "walk",
            )
            for name, unit in (
                ("forward_speed", "m/s"),
                ("lateral_speed", "m/s"),
                ("yaw_rate", "rad/s"),
            )
        ),
        Setting(
            "command_resample_s",
            None,
            "a changing command: a new (vx, vy, yaw rate) every this many seconds of the walk, "
            "drawn from the `command_range_*` (a standing segment with probability "
            "`command_standing_probability`); None or 0: the fixed command (`forward_speed`, "
            "`lateral_speed`, `yaw_rate`, or their `*_range` draws)",
            Optional(Number(0.0, False, MAX_WALK_TIME)),
            "s",
            "walk",
        ),
        *(
            Setting(
                f"command_range_{axis}",
                default,
                f"the changing command's {what}: U(lo, hi), redrawn while the command is "
                "outside the legs' workspace (`hexapod_env.body_plan.command_workspace`)",
                Span(-MAX_COMMAND, MAX_COMMAND, required=True),
                unit,
                "walk",
            )
            for axis, default, what, unit in (
                ("vx", (-0.2, 0.3), "forward speed", "m/s"),
                ("vy", (-0.1, 0.1), "lateral speed (left)", "m/s"),
                ("yaw", (-0.2, 0.2), "yaw rate", "rad/s"),
            )
        ),
        Setting(
            "command_standing_probability",
            0.1,
            "the changing command's chance that a segment is (0, 0, 0): the robot steps in place",
            Number(0.0, False, 1.0),
            group="walk",
        ),
        Setting(
            "command_ramp",
            "line",
            'how the body\'s velocity approaches a new command: `"line"` along the straight line '
            '(the components arrive together, the ramp stays inside the workspace), `"axes"` each '
            "component at its own acceleration limit",
            Choice(COMMAND_RAMPS),
            group="walk",
        ),
        Setting(
            "command_check",
            "workspace",
            'what a command must pass at construction: `"workspace"` every foot\'s cycle inside '
            "the legs' workspace, clear of the coxa's singular line "
            '(`hexapod_env.body_plan.command_workspace`), `"stroke"` only (|vx| + |vy| + 0.6 m x '
            "|yaw rate|) x support time <= 0.4 m",
            Choice(COMMAND_CHECKS),
            group="walk",
        ),
        Setting(
            "foothold_offset",
            FOOTHOLD_OFFSET,
            "each foot's neutral point this far from below its hip along x: front feet forward, "
            "middle and rear feet backward, so sideways and turning strokes stay clear of the "
            "coxa's singular line (0: under the hips)",
            Number(0.0, False, 0.3),
            "m",
            "walk",
        ),
        Setting(
            "touchdown_lead",
            0.0,
            "fraction of each swing by which the lift ends before the foot's horizontal return, "
            "for a foot that lags its reference in z (0: the lift spans the swing; with the "
            "kinematic speed feed-forward the feet follow their z, and a lead plans them onto "
            "the ground early, still moving horizontally)",
            Number(0.0, False, 0.5),
            group="walk",
        ),
        Setting(
            "lift_profile",
            "steep_landing",
            'the lift of a `"smooth"` swing (`hexapod_env.gait.LIFT_PROFILES`): '
            '`"steep_landing"` peaks at 60 % of the swing and comes down steeper, arriving with no '
            'vertical speed, so the foot lands once, on time; `"symmetric"` peaks at mid-swing and '
            "skims the ground over its last 30 ms (within 0.3 mm), where a ground a millimetre "
            "off the plan is grazed, left and touched again",
            Choice(LIFT_PROFILES),
            group="walk",
        ),
        Setting(
            "swing_blend",
            0.25,
            'fraction of a `"paper"` swing at each end over which the foot\'s horizontal velocity '
            "goes from the ground's to the swing's constant speed and back onto the ground's, so "
            "the foot leaves and lands without the paper reference's velocity jumps (0: constant "
            'speed from lift-off to touchdown; the feet then bounce; `"smooth"` swings ignore it)',
            Number(0.0, False, 0.5),
            group="walk",
        ),
        Setting(
            "stance_force_loop",
            None,
            "each carrying foot's z moves against its load error (measured foot force - planned "
            "share), redistributing the weight among the feet on the ground as planned "
            '(`hexapod_env.stance_force`); None: by the terrain, on on `"flat"` and off on '
            "every other kind (there the touch sensor's normal force is not the vertical load "
            "the plan shares)",
            Optional(Flag()),
            group="walk",
        ),
        Setting(
            "velocity_feedback",
            None,
            "the walk tracks its commanded twist on leg odometry: the support feet's measured "
            "velocity (joint speed readings, on the feet whose force reading shows contact) "
            "against the plan gives the body's twist error, integrated into a correction of the "
            "support feet's x and y that each swing takes back (`hexapod_env.velocity_feedback`; "
            "False: the plan's strokes alone, open loop); None: by the terrain, on on "
            '`"flat"` and off on every other kind (on stairs and rough ground a foot held back '
            "by the ground reads as a slow body, and the correction lengthens the strokes)",
            Optional(Flag()),
            group="walk",
        ),
        Setting(
            "stand_still",
            True,
            "on a zero command the robot stops stepping: once the body has stopped, each leg "
            "entering the end of its support stays down (a swing in progress lands first) and "
            "it stands on six feet; a new command releases each leg within a cycle, and the body "
            "speeds up once none is held (False: it steps in place)",
            Flag(),
            group="walk",
        ),
        Setting(
            "landing",
            None,
            'where a swing foot comes down: `"plan"` on the walk plan\'s flat ground, '
            '`"sensed"` on the ground its proximity and force sensors find (it holds where it '
            "touched, extends if the ground is lower, and carries its planned load once landed; "
            '`hexapod_env.landing`); None: by the terrain, `"plan"` on `"flat"` and `"sensed"` '
            "on every other kind",
            Optional(Choice(LANDINGS)),
            group="walk",
        ),
        Setting(
            "load_share_com",
            "model",
            'the centre of mass the planned load shares balance: `"model"` the MuJoCo model\'s '
            '(robot and payload, at the standing pose), `"origin"` the torso origin',
            Choice(LOAD_SHARE_COMS),
            group="walk",
        ),
        Setting(
            "walk_time",
            20.0,
            "walking after `stand_time`",
            Number(0.0, True, MAX_WALK_TIME),
            "s",
            "walk",
        ),
        Setting(
            "stand_time",
            1.0,
            "standing on six feet before the first step",
            Number(0.0, False, 10.0),
            "s",
            "walk",
        ),
        Setting(
            "period",
            None,
            "gait cycle; None: the gait's (tripod 2.0 s, ripple 3.0, wave 4.0)",
            Optional(Number(PERIOD_RANGE[0], False, PERIOD_RANGE[1])),
            "s",
            "walk",
        ),
        Setting(
            "duty_factor",
            None,
            "support fraction of the cycle; None: the gait's (tripod 0.6, ripple 0.75, wave "
            "0.875); at least 1/2, 2/3, 5/6",
            Optional(Number(0.0, True, 1.0, True)),
            group="walk",
        ),
        Setting(
            "lift_height",
            0.08,
            "top of the swing above the ground",
            Number(0.0, True, 0.3),
            "m",
            "walk",
        ),
        Setting(
            "reference_shape",
            None,
            "swing shape; None: the variant's (paper -> paper, improved -> smooth)",
            Optional(Choice(GAIT_SHAPES)),
            group="walk",
        ),
        Setting(
            "payload_kg",
            0.0,
            "on the torso (a 1.0 x 0.5 x 0.1 m slab centred 5 cm above it); the load sharing "
            "knows it",
            Number(0.0, False, MAX_PAYLOAD_KG),
            "kg",
            "robot",
        ),
        Setting(
            "reset_noise_scale",
            0.01,
            "start noise on joint angles (rad) and velocities (rad/s, m/s)",
            Number(0.0, False, MAX_RESET_NOISE),
            "rad",
            "robot",
        ),
    )
)


@functools.lru_cache(maxsize=4)
def _plan(walk, n_ticks, dt, body, leg, payload_kg, com_xy=(0.0, 0.0)):
    """The episode's plan (read-only arrays), shared by the envs and resets that walk the same
    command: a fixed command plans once per process."""
    return plan_walk(walk, n_ticks, dt, body=body, leg=leg, payload_kg=payload_kg, com_xy=com_xy)


class HexapodEnv(HybridControlEnv):
    r"""
    ## Description
    The walking robot of Gal, Ciocîrlan and Vlădăreanu, *The Hybrid Position/Force Walking
    Robot Control Using Extenics Theory and Neutrosophic Logic Decision* (Sensors 2022): three
    linked modules carrying six 3-DOF legs with the paper's dimensions (Table 1), a free body of
    31.6 kg (12 kg of modules, 19.6 kg of legs), each leg under the paper's hybrid controller.
    The built-in controller runs at the 1 kHz physics rate: every tick the body layer
    (:mod:`hexapod_env.gait`, docs/hexapod_walking.md) turns the commanded body velocity into
    six foot references, planned in the body frame (a tripod, wave or ripple gait) and
    corrected by the posture loop from the IMU (body height and pitch PI, roll-rate damping),
    expressed in each leg's paper frame by the analytic IK; each leg fuses its force and
    proximity sensors with DSmT (one batched call for the six legs), decides between the
    kinematic and the dynamic (sliding-mode) law and applies that law's torques, the dynamic law
    feeding forward the leg's share of the weight. The agent acts at 50 Hz on top, in one of
    the four ``control_mode`` s of HexapodLeg-v1, per leg: zero action in ``gains`` and
    ``residual`` *is* the built-in controller.

    ## Action Space
    ``Box(-1, 1, (n,), float32)``; actions are clipped to [-1, 1]. Legs in the actuator order
    front_left, front_right, middle_left, middle_right, rear_left, rear_right.

    | control_mode | n | action a | effect |
    |---|---|---|---|
    | `"gains"` | 9, or 54 with `per_leg_gains=True` | one factor per gain, shared by the 3 joints (and by the 6 legs, unless `per_leg_gains`: then 9 per leg, leg after leg) | gain = the variant's gain x `gain_range` ** a, for (position_kp, position_ki, speed_kp, speed_ki, lambda1, lambda2, kv, k_switch, phi) in this order |
    | `"residual"` | 18 | torque added to each leg's (coxa, femur, tibia) | a x `residual_fraction` x torque limit (60, 150, 150 N m) |
    | `"switch"` | 6 | which law runs in each leg | tau = (1 - w) tau_kinematic + w tau_dynamic, w = (a + 1) / 2 |
    | `"torque"` | 18 | raw joint torques, no controller (the body layer still plans the references the observation shows) | a x torque limit |

    ## Observation Space
    ``Box(low, high, (n,), float32)``, physical units, each entry clipped to its range: the six
    per-leg blocks (126 entries), the body's 19 (15 with `policy_observation="proprioceptive"`)
    and, with `observe_last_action`, the last action (as many entries as the action): n = 154
    at the defaults (`gains`), 145 in Hexapod-v0. ``env.observation_structure`` maps each name
    to its number of entries (Gymnasium v5's convention: the sizes sum to n),
    ``env.observation_shapes`` to its shape ((6, size) for a per-leg entry),
    ``env.observation_slices`` to its indices (of that shape: the per-leg entries interleave,
    one block per leg) and ``env.observation_groups`` to its group: *proprioceptive* (what the
    robot's own sensors and controller give) or *privileged* (what only a simulator knows;
    docs/observation.md). Entries 0-125 are six blocks of 21, one per leg (leg i at ``21 i``),
    each HexapodLeg-v1's observation for that leg in its own paper frame (origin at its hip, z
    down):

    | Offset in the block | Observation | Min | Max | Unit | Group |
    |---|---|---|---|---|---|
    | 0-2 | joint angles q1 (coxa), q2 (femur), q3 (tibia) | -pi | pi | rad | proprioceptive |
    | 3-5 | joint speeds | -100 | 100 | rad/s | proprioceptive |
    | 6-7 | foot reference x, z (with yaw or lateral speed the reference also has a y, seen in the error) | -2 | 2 | m | proprioceptive |
    | 8-10 | foot error x, y, z = reference - foot (the foot from the joint angles and the link lengths: forward kinematics) | -3 | 3 | m | proprioceptive |
    | 11-12 | sin, cos of the leg's gait-cycle phase (0 at lift-off) | -1 | 1 | - | proprioceptive |
    | 13 | foot force sensor | -2000 | 2000 | N | proprioceptive |
    | 14 | foot proximity sensor (gap, with the paper's sinusoidal error and noise) | -0.5 | 2.5 | m | proprioceptive |
    | 15-18 | fused DSmT masses m(D), m(C), m(D u C), m(D n C) | 0 | 1 | - | proprioceptive |
    | 19 | law the built-in decision selects (0 kinematic, 1 dynamic) | 0 | 1 | - | proprioceptive |
    | 20 | applied dynamic-law weight | 0 | 1 | - | proprioceptive |

    then the body (``hexapod_env.envs.hexapod_v0.BODY_OBSERVATION``) and the last action:

    | Num | Observation | Min | Max | Unit | Group |
    |---|---|---|---|---|---|
    | 126 | `body_height`: torso height, its origin's world z above the ground under its six hips (mean terrain height there, `height_reference="terrain"`; z = 0 with `"world"`); 1.15 at home | 0 | 3 | m | privileged |
    | 127-129 | `gravity`: unit gravity direction in the body frame, from the IMU quaternion ((0, 0, -1) upright) | -1 | 1 | - | proprioceptive |
    | 130-132 | `body_linear_velocity`: torso velocity in the body frame (x forward, y left, z up), from the free joint (an ideal state estimate: no IMU measures it) | -10 | 10 | m/s | privileged |
    | 133-135 | `body_angular_velocity`: the IMU gyro, body frame | -50 | 50 | rad/s | proprioceptive |
    | 136-138 | `command`: the body layer's commanded (vx, vy, yaw rate) at the last tick (0 while standing, then ramped to the episode's command, or to each new draw of the changing command; the time to the next change is not observed) | -1 | 1 | m/s, rad/s | proprioceptive |
    | 139-144 | `foot_contact` per leg: 1 while the foot's touch sensor reads a force (a contact switch) | 0 | 1 | - | proprioceptive |
    | 145-153 | `last_action` (`observe_last_action`): the last step's action as the env applied it, clipped to [-1, 1] (zeros after a reset); 9 entries in `gains` mode, 54 with `per_leg_gains`, 18 in `residual` and `torque`, 6 in `switch` | -1 | 1 | - | proprioceptive |

    With `policy_observation="proprioceptive"` the two privileged entries are left out and the
    others move up (`gravity` at 126-128, `body_angular_velocity` 129-131, `command` 132-134,
    `foot_contact` 135-140, `last_action` from 141). Sensor readings are those of the last tick
    (MuJoCo computes sensors inside the step: one 1 ms tick old); joint angles and speeds what
    the controller reads next, as in HexapodLeg-v1.

    The privileged vector, for an asymmetric critic: ``info["privileged_observation"]`` at
    every reset and step (`privileged_info`), ``Box(low, high, (40,), float32)``
    (``env.privileged_observation_space``; names and sizes in
    ``env.privileged_observation_structure``, shapes in ``env.privileged_observation_shapes``),
    whatever `policy_observation` is:

    | Num | Entry | Min | Max | Unit |
    |---|---|---|---|---|
    | 0 | `body_height`, as the observation's | 0 | 3 | m |
    | 1-3 | `body_linear_velocity`, as the observation's | -10 | 10 | m/s |
    | 4-9 | `contact_force` per leg: the true contact force (MuJoCo's touch sensor before the sensor model: no noise, bias or latency) | 0 | 1e4 | N |
    | 10-39 | `terrain_heights` (6, 5), leg after leg: the ground's world z (`hexapod_env.terrain.terrain_height`) under the foot's centre and 10 cm forward, back, left and right of it in the heading frame (the torso's yaw; ``hexapod_env.envs.base.TERRAIN_SCAN``), minus the foot centre's world z (-0.02, the foot's radius, for a foot on flat ground) | -3 | 3 | m |

    ## Rewards
    ``reward = reward_velocity + reward_height + reward_attitude + reward_tracking +
    reward_contact + reward_energy + reward_switch + reward_termination``, each in ``info``
    (``env.unwrapped.REWARD_TERMS``) and each <= 0 (a term of weight 0 is left out of both:
    `contact_weight=0` is Hexapod-v0's reward):

    - *reward_velocity* = -`velocity_weight` x min(|v - v_cmd|, 0.5) / 0.01: v = the torso's
      mean (vx, vy, yaw rate) over the step (its displacement in the heading frame and its yaw
      change, divided by the step's time), v_cmd the mean command over the step's ticks, the
      norm over the three (m/s and rad/s), per 0.01 m/s, saturating at 0.5 (-5 at the defaults;
      standing still under the default 0.1 m/s command costs -1 per step);
    - *reward_height* = -`height_weight` x |torso height - 1.15 m| / 1 cm, at the step's end
      (the height of the observation: above the ground under the hips, `height_reference`);
    - *reward_attitude* = -`attitude_weight` x tilt / 1 degree (angle between the torso's z and
      the vertical), at the step's end;
    - *reward_tracking* = -`tracking_weight` x mean over the step's ticks and the six legs of
      |reference - foot| / 1 cm, saturating at `max_tracking_error` (-6 per step at the
      defaults);
    - *reward_contact* = -`contact_weight` x (mean over the step's ticks and the six legs of
      |F - L| / 100 N + 0.1 x contact breaks in the step, summed over the legs), HexapodLeg-v2's
      term: F a foot's true contact force, L its planned share of the weight (the body layer's
      load sharing, ``R_LOAD``; 0 in swing); each tick's |F - L| clipped at 1000 N. At the
      default 0.25 it is ~6 % of the built-in `paper` walk's return and ~13 % of `improved`'s
      (docs/metrics.md);
    - *reward_energy* = -`energy_weight` x the 18 motors' work |tau . q'| dt over the step (J),
      clipped at its worst case (every joint at its torque limit and 100 rad/s;
      ``env.unwrapped.step_energy_bound()``);
    - *reward_switch* = -`switch_weight` x law switches in the step, summed over the legs;
    - *reward_termination*: 0, except on the step that terminates (Episode End), where it is
      -(agent steps left) x ``env.unwrapped.step_termination_penalty``: the velocity term at its
      saturation, the height and attitude terms at the fall limits and the tracking term at
      `max_tracking_error` (17.5 per step at the defaults), the cost of staying at the fall
      limits until the end, so falling never scores better than staying up (the energy and
      switch terms aside: a few hundredths per step in the built-in walk).

    The height and attitude terms saturate at the fall limits (-3.5 and -3 at the defaults),
    so every term is bounded.

    On a step where the simulation diverges, the body and tracking terms are at their bounds
    and the energy at its worst case.

    ## Info
    HexapodLeg-v1's keys, per leg as (6, ...) arrays (``foot_error``, ``foot_position``,
    ``foot_reference``, ``active_law``, ``decided_law``, ``dsmt_masses``, ``phase``,
    ``contact``, ``switches``; ``foot_error_x/y/z`` the mean over the legs), ``diverged``,
    ``time``, ``push``, the reward terms, and the body's: ``body_position`` (3,) world m,
    ``body_height`` m, ``tilt`` degrees, ``roll``, ``pitch``, ``yaw`` rad (Z-Y-X),
    ``body_velocity`` and ``command`` (3,) the step's mean (vx, vy, yaw rate) of the torso and
    of the command (Rewards), ``velocity_error``, ``fell`` (the body is outside the fall
    limits), ``joint_out_of_range``, ``contact_chatter`` and ``glide`` (bool: the rules of
    Episode End that are on, True on the step a rule ends the episode), and the body layer's
    ``height_estimate`` (m, from the stance feet), ``posture_shift`` (6,) m and
    ``planned_load`` (6,) N. ``body_height`` is measured as in the observation. With
    `privileged_info`: ``privileged_observation`` (Observation Space).

    ## Starting State
    The ``home`` keyframe (torso level at 1.15 m; every foot on the ground under its hip, or,
    with `foothold_offset`, the legs' IK of their offset footholds) plus
    U(-`reset_noise_scale`, `reset_noise_scale`) on every joint angle and on every velocity
    (joints in rad/s, the torso in m/s and rad/s), the torso raised so that no foot starts
    below the ground (on rough terrain: above its highest point). The body layer stands on all
    six feet for `stand_time`, then walks at the commanded velocity (reached at 0.1 m/s^2 and
    0.2 rad/s^2). With ranges (`forward_speed_range`, ...), the episode's command is drawn at
    reset; with `command_resample_s`, a new command every that many seconds of the walk
    (drawn at reset, inside the legs' workspace, docs/hexapod_walking.md section 6.2); at run
    time, ``env.unwrapped.set_command(vx, vy, yaw_rate)`` (a vector env: ``call`` /
    ``env_method("set_command", ...)``) commands a new velocity from the next step to the end
    of the episode, replanned from there (checked as the constructor checks one). Draw order: the scenario (masses, friction, terrain), the command, the start, then
    model error and realism (:mod:`hexapod_env.realism`); effects that are off draw nothing.

    ## Episode End
    - Truncation: at the end of the plan, `stand_time` + `walk_time` (21 s by default), after
      ``env.unwrapped.episode_steps`` agent steps (1050 at the defaults); no TimeLimit wrapper.
    - Termination (with the terminal penalty of Rewards):
      - the body falls: torso height outside `healthy_height_range` or tilt above `max_tilt`
        (``info["fell"]``);
      - with `terminate_on_foot_error`: a foot farther than `max_tracking_error` from its
        reference (off by default: a walking robot's swing feet may lag);
      - the simulation diverges (``info["diverged"]``; the observation stays finite);
      - a state no real robot reaches (:mod:`hexapod_env.physics_integrity`,
        docs/physics_integrity.md), each rule over the last second (none fires in an
        episode's first second), each with its flag: a joint more than
        `joint_range_tolerance` (0.02 rad) past its range (``info["joint_out_of_range"]``);
        a foot striking the ground (a touchdown over 200 N on its first 1 ms tick) more than
        `max_impact_rate` (40) times a second (``info["contact_chatter"]``); the torso
        travelling more than `max_glide` (5 cm) in a second while its feet touch the ground
        less than 18 % of the time or the feet in contact slide at more than 0.1 m/s
        (``info["glide"]``), not judged for `glide_push_grace` (2 s) after a step with an
        external force on the robot (a push). A rule set to None is off (Hexapod-v0) and has no
        info key.

    ## Arguments
    {arguments}
    | `render_mode`, `width`, `height`, `camera_id`, ... | | | | | as HexapodLeg-v1, passed to Gymnasium's `MujocoEnv`; the cameras follow the body |

    Bad arguments raise ``ValueError`` (unknown ones ``TypeError``) naming what is allowed;
    numbers are ints or floats, never bools or strings. Every command a setting can give must
    be inside the legs' workspace (`command_check="workspace"`:
    ``hexapod_env.body_plan.command_workspace``, the message names the reason and the feasible
    range; the default tripod walks e.g. vx in [-0.2, 0.3] m/s, vy in [-0.1, 0.1] m/s, yaw
    rate in [-0.2, 0.2] rad/s with |vx| + |vy| + 0.6 m x |yaw rate| <= 0.36 m/s,
    docs/hexapod_walking.md section 6); with `command_check="stroke"` (v0) it must fit the
    legs' stroke: (|vx| + |vy| + 0.6 m x |yaw rate|) x support time <= 0.4 m. ``reset(options=...)`` takes the curriculum's `terrain_level`,
    `command_range_vx`, `command_range_vy` and `command_range_yaw` for the episodes from that
    reset on (:meth:`set_curriculum`, checked as the kwargs; docs/terrain.md); any other key
    raises, naming these.

    ## Usage notes
    As HexapodLeg-v1: stepping before ``reset()`` raises ``ResetNeeded``; ``copy.deepcopy``
    copies the episode's state; pickling rebuilds from the constructor arguments; headless,
    ``check_env(env.unwrapped, skip_render_check=True)``. A tick costs about six times the
    leg's: for tests and quick looks use a short `walk_time`.

    ## Version History
    * v1 (`"Hexapod-v1"`, this class's defaults): the behaviour changes below, each a kwarg
      whose default is the new behaviour; `"Hexapod-v0"` is this class with the previous values
      (``hexapod_env.registration.PREVIOUS_BEHAVIOUR``), bit for bit the v0 env, kept while the
      tuned files and kept models that name it are redone.
      * `contact_weight` (v0: 0, no term): the reward scores each leg's support force against
        its planned share, and its contact breaks (``reward_contact``, Rewards), as well as
        the position: under the built-in `paper` controller the front feet touch down four
        times per gait cycle, which no v0 term saw.
      * `foothold_offset` (v0: 0, every foot under its hip): the front feet stand 0.25 m ahead
        of their hips, the middle and rear feet 0.25 m behind (the start pose is their IK), so
        sideways and turning strokes stay clear of the coxa's singular line straight beside
        the hip (v0: `lateral_speed` 0.1 alone crashed at 1 s; with some yaw the feet skated
        at coxa angles of +-1.5 rad), up to 0.33 m/s forward.
      * `command_check` (v0: `"stroke"`): a command is refused at construction unless every
        foot's cycle is inside the legs' workspace (`hexapod_env.body_plan.command_workspace`:
        clear of the singular line, coxa within 1.2 rad, femur and tibia inside their ranges,
        within reach with the posture's shift), the message giving the feasible range.
      * `load_share_com` (v0: `"origin"`): the planned load shares balance about the MuJoCo
        model's centre of mass (robot and payload, at the standing pose: 10.7 cm behind the
        torso origin), not the origin (measured, `paper`, v0: front 46, rear 88 N against 68
        and 67 planned; v1: within 2 %).
      * `command_ramp` (v0: `"axes"`): the body's velocity approaches a new command along the
        straight line, its components arriving together, so the ramp between two walkable
        commands stays inside the (convex part of the) workspace.
      * new, off by default: `touchdown_lead`, a lift that ends before the swing's horizontal
        return (for feet that lag their z; the kinematic feed-forward below made it
        unnecessary: with it a 10 % lead plans the feet onto the ground 80 ms early and they
        scuff).
      * `kinematic_feed_forward` (v0: None, the variant's own: off for `paper`): the kinematic
        law of both variants adds the reference's joint speed to its speed reference, so a
        `paper` swing foot follows its reference instead of trailing it (v0: 26-39 mm behind in
        mid-swing, landing 60-150 ms late: measured duty 0.41-0.52 against the planned 0.6).
      * `variant_defaults` (v0: `"v0"`), the gains: the `improved` variant's gains are doubled
        (`gain_scale` 2, as `paper`'s): at the nominal gains its feet still landed 1.0-1.9
        times per cycle with 3-28 raw touchdowns; at 2, at most 1.25 and 1.2-11 (3 seeds, the
        walk matrix).
      * `lift_profile` (v0: `"symmetric"`): a `"smooth"` swing (the `improved` variant's) peaks
        at 60 % of the swing and comes down steeper; the symmetric lift skimmed the ground over
        its last 30 ms, so a foot grazed it, left and touched again (v0: 1.3-1.9 landings per
        cycle in most cells of the walk matrix).
      * `swing_blend` (v0: 0): a `"paper"` swing's horizontal velocity goes from the
        ground's to its constant speed over the first 25 % of the swing and back onto the
        ground's over the last 25 %, instead of jumping at lift-off and touchdown. At touchdown
        the middle legs' speed reversed by about 0.75 m/s walking forward, which kicked the
        femur (-150 N m through the kinematic feed-forward, then the sliding-mode law) and
        bounced the foot off for 30-40 ms; at lift-off the jump of the leaving tripod slid
        the other tripod's rear foot turning backward (-vx -vy -yaw), which left the ground
        and landed again (paper, walk matrix, 10 seeds: up to 1.83 landings per cycle, with
        it at most 1.17 in every cell).
      * `stance_force_loop` (v0: False): on flat ground each carrying foot's z moves against
        its load error (`hexapod_env.stance_force`), so the feet share the weight as planned:
        every walk-matrix cell's loads are within 10 % of plan, standing on six feet within
        3.3 % (without it 16-45 %: the split is statically indeterminate); off on other
        terrain.
      * `velocity_feedback` (v0: False): the walk tracks its commanded twist on leg
        odometry (`hexapod_env.velocity_feedback`): the support feet's measured velocity
        against the plan gives the body's twist error, integrated into a correction of the
        support feet's x and y that each swing takes back. Open loop, a foot that touches down
        behind its reference catches up while it carries and the body walks faster (`paper`
        backward 12 % fast; the changing command 13-18 % off); with it and the feet landing on
        time every cell of the walk matrix is within 2.4 % of its command (yaw 1.8 %) and drifts
        at most 1.0 cm per metre (docs/hexapod_walking.md section 7). On flat ground only by
        default: on 5 cm stairs it took `improved` from -29 % to -89 % speed.
      * `stand_still` (v0: False): on a zero command the robot stops stepping and stands on
        six feet (v0 stepped in place: the `improved` torso drifted 5.4 cm in 12 s, `paper`
        0.8 cm); a new command releases each leg within a cycle.
      * `variant_defaults` (v0: `"v0"`): the improved variant feeds the planned load forward
        (`load_feed_forward="plan"`) instead of its measured foot force: on flat ground its
        stance loads are within 10 % of plan and its feet down 0.55-0.63 of the cycle in every
        cell of the walk matrix (v0: up to 38 % off, middle feet down 0.37-0.44 against 0.6);
        docs/hexapod_walking.md section 7.
      * `landing` (v0: `"plan"`): on any terrain but flat ground each swing foot comes down on
        the ground its proximity and force sensors find (`hexapod_env.landing`), holds where it
        touched, extends where the ground is lower, and takes its planned load once landed:
        the 5 cm stairs are climbed (v0: stalled at the first riser, -74 % speed) and a 10 deg
        slope walked at -3 % / -4 % (`paper` / `improved`, worst of 10 seeds, with the feet
        landing on time; the plan's ground -68 % / -71 %); docs/hexapod_walking.md section 7.
      * new: ``set_command``, a command set at run time (a joystick in the loop).
      * new, off by default: the changing command (`command_resample_s`, `command_range_vx`,
        `command_range_vy`, `command_range_yaw`, `command_standing_probability`).
      * new, off by default: the terrain menu's slope and stairs (`terrain` `"slope"`,
        `"stairs"`; `slope_deg`, `stair_height`, `stair_depth`) and `"mixed"` (one of rough,
        step, slope and stairs drawn per episode, ``env.episode_terrain``), the curriculum level
        `terrain_level` (0 flat ... 1 each kind's hardest documented setting) and its change
        between episodes of a live env, vector envs included (``reset(options=...)``,
        ``set_curriculum``; docs/terrain.md); the defaults' trajectories are unchanged.
      * `shank_collision` (v0: False): the femur and tibia collide with the terrain
        (capsules, `hexapod_env.assets.add_shank_collision`); in v0 only the feet did, and
        the tibia passed up to 7 mm into the step box (measured with ``mj_geomDistance``);
        now the capsules stop at its surface (under 1 mm of contact, the bars' corners under
        2 mm), and standing or walking on flat ground only the feet touch.
        The step's near edge moves forward with the front feet's `foothold_offset` (x =
        0.95-1.15 m at the default 0.25 m): at 0.7-0.9 m the front feet started inside it.
      * `height_reference` (v0: `"world"`): the torso height of the reward,
        `healthy_height_range`, the observation and ``info`` is measured above the mean
        terrain height under the six hips (`hexapod_env.terrain.terrain_height`), so standing
        correctly on the step or rough ground is not penalised (v0: world z, -0.4 per step
        standing on a 4 cm step); on flat ground bit for bit the same.
      * `joint_range_tolerance`, `max_impact_rate`, `max_glide` (v0: None, never): the
        episode ends, with the termination penalty and a flag, on states no real robot
        reaches (Episode End): v0 let gains +1 glide 2.9 m in 6 s while commanded to stand
        (feet in contact 12 % of the time), 8.1 m in 21 s at the default command, undamped
        ground (`ground_damping_range=(1e-9, 1e-9)`) 6.8 m in 4 s, and the lateral command
        skate; each now ends flagged within 1-2.5 s, and the built-in walks (both variants,
        the three gaits, flat, rough and step ground, 12 kg, pushes) trip none.
      * `ground_stiffness` outside [100, 1e6] 1/s^2 is refused (both versions; trajectories
        at every accepted value unchanged): below, the ground gives way (a pure damper at
        1e-9: the feet sink for the whole episode), above, the 1 ms step cannot resolve it;
        inside, a load sinks the foot (1 - d) F / (m_eff k) as documented.
      * `observe_last_action` (v0: False): the observation ends with the last action as
        applied (clipped; zeros after a reset), what legged-robot policies are usually given
        to smooth their actions and to know what the legs were told (Observation Space).
      * `privileged_info` (v0: False, no such key): ``info["privileged_observation"]``, the
        true body velocity and height, contact forces and terrain heights around the feet,
        for an asymmetric critic; new, off by default: `policy_observation="proprioceptive"`
        leaves the privileged entries out of the policy's observation (docs/observation.md).
        ``observation_structure`` maps each name to its number of entries in both versions
        (Gymnasium v5's convention; the shapes in ``observation_shapes``).
    * v0: first version.
    """

    PUSH_TARGETS: ClassVar[dict[str, str]] = {"torso": "torso"}
    PUSH_AXES: ClassVar[tuple[int, int]] = (0, 1)  # horizontal pushes
    # the changing command's ranges: rows of command_box
    _BOX_ROWS: ClassVar[dict[str, int]] = {
        "command_range_vx": 0,
        "command_range_vy": 1,
        "command_range_yaw": 2,
    }
    RESET_OPTIONS: ClassVar[tuple[str, ...]] = ("terrain_level", *_BOX_ROWS)
    TASK: ClassVar[type[Task]] = WalkingTask
    task: WalkingTask
    physics: HexapodPhysics

    SCENARIO_OVERRIDES: ClassVar[dict[str, dict]] = {
        "terrain": {
            "note": "the heightfield covers the whole walk; the step is a 0.5 m box "
            "across the walkway, its near edge drawn in x = 0.7-0.9 m (plus a positive "
            "`foothold_offset`: 0.15-0.35 m ahead of the front feet); the slope and the "
            "stairs start at the step's near edge and climb to the end of the walk (the "
            "stairs' landing at least 0.5 m long)"
        },
        "roughness": {"note": f"at most {MAX_TERRAIN_HEIGHT:g} m (the swing lifts 0.08 m)"},
        "step_height": {"note": f"at most {MAX_TERRAIN_HEIGHT:g} m"},
        "push_force": {"note": "horizontal pushes on the torso"},
        "push_target": {"default": "torso", "note": 'the hexapod has only `"torso"`'},
        "mass_randomization": {
            "note": "module and leg-segment masses; the load sharing keeps the nominal ones"
        },
    }
    ARGUMENT_LAYOUT: ClassVar[tuple] = (
        SETTINGS["control_mode"],
        HEXAPOD_SETTINGS["per_leg_gains"],
        SETTINGS["variant"],
        HEXAPOD_SETTINGS["gain_scale"],
        HEXAPOD_SETTINGS["load_feed_forward"],
        HEXAPOD_SETTINGS["kinematic_feed_forward"],
        HEXAPOD_SETTINGS["variant_defaults"],
        SETTINGS["switching_rule"],
        SETTINGS["law"],
        SETTINGS["contradiction_delay"],
        SETTINGS["frame_skip"],
        *HEXAPOD_SETTINGS.group("walk"),
        HEXAPOD_SETTINGS["payload_kg"],
        *WalkingTask.SETTINGS.group("episode end"),
        SETTINGS["max_tracking_error"].but(
            default=0.3,
            note="it saturates the tracking term (and ends the episode only with "
            "`terminate_on_foot_error`)",
        ),
        *(WalkingTask.SETTINGS[f"{term}_weight"] for term in ("velocity", "height", "attitude")),
        SETTINGS["tracking_weight"].but(default=0.2),
        SETTINGS["contact_weight"],
        SETTINGS["energy_weight"],
        SETTINGS["switch_weight"],
        SETTINGS["gain_range"],
        SETTINGS["residual_fraction"],
        HEXAPOD_SETTINGS["reset_noise_scale"],
        SETTINGS["observe_last_action"],
        SETTINGS["policy_observation"],
        SETTINGS["privileged_info"],
        "terrain",
        "contact",
        "sensors",
        "push",
        "randomization",
        "realism",
        SETTINGS["backend"],
        SETTINGS["camera_name"],
        SETTINGS["default_camera_config"],
    )

    def __init__(self, *args, **kwargs):
        a, kwargs = self._bind_arguments(args, kwargs)
        variant = a.variant
        check_law(a.law, a.control_mode)
        self.per_leg_gains = a.per_leg_gains
        defaults = VARIANT_TABLES[a.variant_defaults][variant]
        self.gain_scale = defaults["gain_scale"] if a.gain_scale is None else a.gain_scale
        load_feed_forward = a.load_feed_forward
        if load_feed_forward is None:
            load_feed_forward = defaults["load_feed_forward"]
        self.load_feed_forward = load_feed_forward
        self.payload_kg = a.payload_kg
        self.walk_time = a.walk_time
        self._reset_noise_scale = a.reset_noise_scale
        self.walk = self._walk_params(
            gait=a.gait,
            # the command's observation range, as the ranges' (a fast command with a short
            # period passes the stroke check, and the observation would clip it silently)
            forward_speed=a.forward_speed,
            lateral_speed=a.lateral_speed,
            yaw_rate=a.yaw_rate,
            period=a.period,
            duty_factor=a.duty_factor,
            lift_height=a.lift_height,
            stand_time=a.stand_time,
            shape=a.reference_shape or ("paper" if variant == "paper" else "smooth"),
            foothold_offset=a.foothold_offset,
            ramp=a.command_ramp,
            touchdown_lead=a.touchdown_lead,
            stand_still=a.stand_still,
            lift_profile=a.lift_profile,
            swing_blend=a.swing_blend,
        )
        self._command_ranges = {
            name: getattr(a, f"{name}_range")
            for name in ("forward_speed", "lateral_speed", "yaw_rate")
        }
        self.command_check = a.command_check
        self.load_share_com = a.load_share_com
        # the changing command (None: fixed); its box (3, 2) and standing probability
        self.command_resample_s = a.command_resample_s or None
        self.command_box = np.array([a.command_range_vx, a.command_range_vy, a.command_range_yaw])
        self.command_standing_probability = a.command_standing_probability
        self._check_command()
        self._check_schedule()
        # the curriculum's terrain level (None: the kind's kwargs), changed by set_curriculum
        self._terrain_level = self.scenario.terrain_level
        self._terrain_base = None  # the terrain's shape at construction (_terrain_params)
        if self.terrain_level is not None and self.scenario.terrain == "flat":
            raise ValueError(
                "terrain_level scales the difficulty of the terrain kind (docs/terrain.md): "
                "with terrain='flat' there is none; choose terrain 'rough', 'step', 'slope' "
                "or 'stairs' (level 0 is flat ground for each)"
            )
        if self.terrain_level is None:  # the kwargs' heights (a level keeps them in range)
            kinds = {"rough": ("roughness",), "step": ("step_height",)}
            kinds["mixed"] = kinds["rough"] + kinds["step"]
            for name in kinds.get(self.scenario.terrain, ()):
                check_number(name, getattr(self.scenario, name), 0.0, True, MAX_TERRAIN_HEIGHT)
        self.body_params = BodyParams()
        self.leg_params = LegParams()
        self.nominal_height = nominal_body_height(self.walk.foot_depth, self.body_params)
        self.task = self.TASK(self, a, nominal_height=self.nominal_height)
        self._prefixes = HEXAPOD_LEG_PREFIXES
        self.landing = a.landing
        if self.landing is None:
            self.landing = "plan" if self.scenario.terrain == "flat" else "sensed"
        self.stance_force_loop = a.stance_force_loop
        if self.stance_force_loop is None:
            self.stance_force_loop = self.scenario.terrain == "flat"
        self.velocity_feedback = a.velocity_feedback
        if self.velocity_feedback is None:
            self.velocity_feedback = self.scenario.terrain == "flat"
        self._body_layer = BodyLayer(
            posture=PostureParams(),
            body=self.body_params,
            load_feed_forward=load_feed_forward,
            landing=LandingParams() if self.landing == "sensed" else None,
            stance_force=StanceForceParams() if self.stance_force_loop else None,
            velocity_feedback=VelocityFeedbackParams() if self.velocity_feedback else None,
        )
        self._plan = None
        self._schedule = None  # set_command's base: the commanded targets per tick, or None
        self._episode_walk = self.walk  # the episode's walk (its command drawn from ranges)
        self._com_xy = None  # (x, y) m of the model's centre of mass, body frame, at first use
        self._step_start = None
        # (height m, tilt deg, (roll, pitch, yaw) rad) of the torso, read once per step
        self._torso = None
        self._torso_quaternion = None  # bytes of the quaternion _torso was read from
        self._body_obs = np.empty(BODY_OBSERVATION.size)  # float64 scratch of _get_obs
        nominal = ControllerGains().as_array()
        gains = ControllerGains.from_array(nominal * self.gain_scale)
        self._build(
            scene_xml=str(HEXAPOD_SCENE_XML),
            controller_kwargs={
                "gains": gains,
                "contradiction_delay": a.contradiction_delay,
                # the feet carry the body: the force belief of a loaded foot (X = 5 N)
                "force_profile": FORCE_PROFILE,
                "law": a.law,
                "speed_feed_forward": a.kinematic_feed_forward,
            },
            default_camera_config=a.default_camera_config,
            camera_name=a.camera_name,
            **kwargs,
        )
        self.physics = HexapodPhysics(self.model, self.data, self._prefixes)
        # the torso height above the ground under the hips (height_reference="terrain")
        self._hip_bodies = [self.model.body(p + "coxa").id for p in self._prefixes]
        self._terrain_reference = (
            self.task.height_reference == "terrain" and self.scenario.terrain != "flat"
        )
        if self.command_check == "workspace" and self.command_resample_s is None:
            self._check_plan_reach()

    def _check_plan_reach(self) -> None:
        """The fixed command's whole plan (the start-up and the speed ramp included, which the
        steady strokes of the workspace check do not cover) within every leg's reach, with the
        posture loop's largest shift: refused here, at construction, rather than at reset."""
        dt = self.model.opt.timestep
        n_ticks = round(self._episode_duration() / dt) + 1
        plan = _plan(self.walk, n_ticks, dt, self.body_params, self.leg_params, self.payload_kg)
        try:
            self._check_reach(plan)
        except UnreachableTargetError as error:
            raise ValueError(self._refusal(self.walk.command, error)) from None

    def _check_reach(self, plan) -> None:
        """``plan`` within every leg's reach with the posture loop's largest shift
        (:func:`hexapod_env.simulation.check_plan_reach`; before the simulation exists too)."""
        check_plan_reach(
            plan,
            hip_positions(self.body_params),
            self._body_layer.posture.max_shift,
            self.controller.params,
        )

    def _refusal(self, command, reason) -> str:
        """The message that refuses ``command`` (vx, vy, yaw rate) for ``reason``."""
        return (
            f"the legs cannot walk the command (vx, vy, yaw rate) = "
            f"{tuple(round(float(c), 4) for c in command)}: {reason}; feasible "
            f"{self._feasible_ranges()} (docs/hexapod_walking.md, the workspace)"
        )

    def __deepcopy__(self, memo):
        # the episode's plan is read-only: the copy shares it
        if self._plan is not None:
            memo[id(self._plan)] = self._plan
        return super().__deepcopy__(memo)

    # --- arguments -------------------------------------------------------------------------------
    @staticmethod
    def _walk_params(**fields) -> WalkParams:
        try:
            return WalkParams(**fields)
        except ValueError as exc:  # name the env kwarg, not the dataclass field
            raise ValueError(str(exc).removeprefix("WalkParams.")) from None

    def _command_bounds(self) -> dict[str, float]:
        """The largest |value| each command can take (its fixed value or its range, or the
        changing command's range)."""
        out = {}
        for name, span in self._command_ranges.items():
            out[name] = abs(getattr(self.walk, name)) if span is None else max(map(abs, span))
        if getattr(self, "command_resample_s", None) is not None:
            for name, span in zip(out, self.command_box, strict=True):
                out[name] = float(np.max(np.abs(span)))
        return out

    def _workspace_error(self, command) -> str | None:
        """Why the legs cannot walk ``command`` (and the line ramp to it from standing)."""
        walk = self.walk
        for scale in (0.5, 1.0):  # the ramp from standing passes the half-way command
            reason = command_workspace(walk, np.asarray(command, dtype=float) * scale)
            if reason is not None:
                return reason
        return None

    def _feasible_extent(self, axis: int, sign: float) -> float:
        """The largest |value| along one command axis (others 0) the workspace admits, to 1 mm/s
        (or 1 mrad/s), for the error messages."""
        lo, hi = 0.0, MAX_COMMAND
        unit = np.zeros(3)
        unit[axis] = sign
        if self._workspace_error(unit * lo) is not None:
            return 0.0
        while hi - lo > 1e-3:
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if self._workspace_error(unit * mid) is None else (lo, mid)
        return lo

    def _feasible_ranges(self) -> str:
        names = ("forward_speed", "lateral_speed", "yaw_rate")
        parts = []
        for axis, name in enumerate(names):
            lo, hi = (self._feasible_extent(axis, sign) for sign in (-1.0, 1.0))
            parts.append(f"{name} in [{-lo:.3f}, {hi:.3f}]")
        return (
            f"with this {self.walk.gait} gait (support {self.walk.support_time:g} s) and "
            f"foothold_offset {self.walk.foothold_offset:g} m, each alone: " + ", ".join(parts)
        )

    def _check_command(self) -> None:
        if self.command_check == "workspace":
            commands = [self.walk.command]
            spans = [
                span if span is not None else (getattr(self.walk, name),) * 2
                for name, span in self._command_ranges.items()
            ]
            if any(span[0] != span[1] for span in spans):  # every corner a range can draw
                commands = [tuple(c) for c in itertools.product(*spans)]
            for command in commands:
                reason = self._workspace_error(command)
                if reason is not None:
                    raise ValueError(self._refusal(command, reason))
            return
        if (
            self.walk.foothold_offset == 0.0
            and self.walk.forward_speed == 0.0
            and self.walk.yaw_rate == 0.0
            and self.walk.lateral_speed != 0.0
            and all(span is None for span in self._command_ranges.values())
        ):
            raise ValueError(
                "a lateral_speed without forward_speed or yaw_rate moves every foot straight "
                "beside its hip, where the coxa is singular (it needs |q1| = pi/2): use "
                "foothold_offset > 0 with command_check='workspace'"
            )
        bounds = self._command_bounds()
        hip_radius = HIP_RADIUS
        support = self.walk.support_time
        stroke = (
            bounds["forward_speed"] + bounds["lateral_speed"] + hip_radius * bounds["yaw_rate"]
        ) * support
        if stroke > MAX_STRIDE:
            raise ValueError(
                f"the commanded velocity is too fast for the legs' stroke: (|vx| + |vy| + "
                f"{hip_radius:g} m x |yaw_rate|) x support time ({support:g} s for this "
                f"{self.walk.gait} gait) must be <= {MAX_STRIDE:g} m, got {stroke:.3g} m "
                f"(e.g. forward_speed up to {MAX_STRIDE / support:.3f} m/s alone)"
            )

    def _check_schedule(self) -> None:
        """The changing command's ranges: each axis's ends walkable alone."""
        if self.command_resample_s is None:
            return
        given = [name for name, span in self._command_ranges.items() if span is not None]
        if given:
            raise ValueError(
                f"command_resample_s draws the command from command_range_vx/vy/yaw: "
                f"{', '.join(n + '_range' for n in given)} must be None with it"
            )
        names = ("command_range_vx", "command_range_vy", "command_range_yaw")
        for axis, name in enumerate(names):
            lo, hi = (float(v) for v in self.command_box[axis])
            for end in (lo, hi):
                command = np.zeros(3)
                command[axis] = end
                reason = self._workspace_error(command)
                if reason is not None:
                    raise ValueError(
                        f"{name} = ({lo:g}, {hi:g}): the legs cannot walk "
                        f"{end:g} alone: {reason}; feasible {self._feasible_ranges()}"
                    )

    def _draw_command(self, previous: np.ndarray) -> np.ndarray:
        """One segment's command: standing with ``command_standing_probability``, else
        U(box), redrawn (at most 100 times, then halved towards 0 until it fits) until the
        command and the ramp to it from ``previous`` are inside the workspace."""
        rng = self.np_random
        if rng.uniform() < self.command_standing_probability:
            return np.zeros(3)
        box = self.command_box
        command = np.zeros(3)
        for _ in range(100):
            command = rng.uniform(box[:, 0], box[:, 1])
            if self._walkable_change(previous, command):
                return command
        while not self._walkable_change(previous, command):
            command = 0.5 * command
        return command

    def _walkable_change(self, previous: np.ndarray, command: np.ndarray) -> bool:
        walk = self.walk
        return all(
            command_workspace(walk, c) is None for c in (command, 0.5 * (previous + command))
        )

    def _draw_schedule(self, n_ticks: int, dt: float) -> np.ndarray | None:
        """The episode's command per tick (n_ticks, 3), or None for the fixed command: a new
        draw every ``command_resample_s`` from the walk's start (standing before it)."""
        if self.command_resample_s is None:
            return None
        walk = self.walk
        schedule = np.zeros((n_ticks, 3))
        start = walk.stand_time
        n_segments = math.ceil(self.walk_time / self.command_resample_s - 1e-9)
        previous = np.zeros(3)
        times = np.arange(n_ticks) * dt
        for i in range(n_segments):
            command = self._draw_command(previous)
            t0 = start + i * self.command_resample_s
            schedule[times > t0 - 1e-12] = command
            previous = command
        return schedule

    # --- model -----------------------------------------------------------------------------------
    def _walk_extent(self) -> tuple[float, float, float]:
        """(x_min, x_max, y_half) of the ground the walk can cover, world, m."""
        bounds = self._command_bounds()
        duration = self.walk.stand_time + self.walk_time
        turning = bounds["yaw_rate"] > 0 or bounds["lateral_speed"] > 0
        reach = (bounds["forward_speed"] + bounds["lateral_speed"]) * duration
        body_x = self.body_params.module_spacing + self.body_params.module_length / 2
        body_y = self.body_params.module_width / 2 + 0.5  # feet at +-0.25 m, and drift
        x_min = -body_x - 0.4 - (reach if turning or self.walk.forward_speed < 0 else 0.0)
        if self._command_ranges["forward_speed"] is not None:
            x_min -= reach if self._command_ranges["forward_speed"][0] < 0 else 0.0
        if self.command_resample_s is not None and self.command_box[0, 0] < 0:
            x_min -= reach
        x_max = body_x + 0.4 + reach
        y_half = body_y + (reach if turning else 0.0)
        return x_min, x_max, y_half

    def _terrain_params(self) -> TerrainParams:
        """The terrain's shape at the current `terrain_level` (the kwargs' without one),
        covering the walk's extent at construction (kept when :meth:`set_curriculum` changes
        the command's ranges). The slope and the stairs start where the step does."""
        if self._terrain_base is None:
            s = self.scenario
            self._terrain_extent = x_min, x_max, y_half = self._walk_extent()
            extent = (x_max - x_min, 2.0 * y_half)
            cell = max(0.025, math.sqrt(extent[0] * extent[1] / _HFIELD_CELLS))
            near = tuple(x + max(self.walk.foothold_offset, 0.0) for x in STEP_X_RANGE)
            self._terrain_base = TerrainParams(
                roughness=s.roughness,
                step_height=s.step_height,
                cell=cell,
                extent=extent,
                x_offset=0.5 * (x_min + x_max),
                step_x_range=near,
                slope_deg=s.slope_deg,
                stair_height=s.stair_height,
                stair_depth=s.stair_depth,
                climb_x_range=near,
            )
        if self.terrain_level is None:
            return self._terrain_base
        return at_level(self._terrain_base, self.scenario.terrain, self.terrain_level)

    # --- the command at run time ----------------------------------------------------------------
    def set_command(
        self, forward_speed: float, lateral_speed: float = 0.0, yaw_rate: float = 0.0
    ) -> None:
        """Command the body's velocity (vx m/s, vy m/s, yaw rate rad/s, body frame) from the
        next agent step to the end of the episode, mid-episode (a joystick in the loop, or a
        high-level policy): the walk is planned again from the next tick with the new command,
        so the speed ramps to it from where it is and the swings replan to it (no foot
        reference jumps); the body layer's state carries on. A ``command_resample_s`` schedule's
        later draws are replaced; the next :meth:`reset` plans its own command again.

        The command is checked as the constructor checks one (the legs' workspace, and the
        change from the current target through their midpoint), and the new plan against every
        leg's reach; a command that fails raises ValueError with the reason and the feasible
        ranges, and the walk goes on unchanged. Costs a plan of the whole episode with its
        checks (0.07 s for 21 s of walking, 1.3x ``plan_walk`` alone: ``python -m
        hexapod_env.eval.studies.bench --only hexapod``), so it is meant for changes every few
        seconds, not every step. Raises RuntimeError before the first reset.
        """
        if self._plan is None:
            raise RuntimeError("set_command needs a reset first (the walk is planned at reset)")
        command = np.array([forward_speed, lateral_speed, yaw_rate], dtype=float)
        if command.shape != (3,) or not np.all(np.isfinite(command)):
            raise ValueError(
                f"set_command takes three finite numbers (vx, vy, yaw rate), got {command!r}"
            )
        plan = self._plan
        n_ticks, dt = plan.n_ticks, plan.dt
        tick = min(self.sim.tick, n_ticks - 1)
        if self._schedule is not None:
            schedule = self._schedule.copy()
        else:
            schedule = np.empty((n_ticks, 3))
            schedule[:] = self._episode_walk.command
        current = schedule[tick]
        reason = self._workspace_error(command)
        if reason is None and command_workspace(self.walk, 0.5 * (current + command)) is not None:
            reason = f"the change from {current.round(4).tolist()} leaves the workspace midway"
        if reason is not None:
            raise ValueError(self._refusal(command, reason))
        schedule[tick:] = command
        new = self._schedule_plan(self._episode_walk, n_ticks, dt, schedule)
        try:
            self.sim.replace_plan(new)
        except UnreachableTargetError as error:
            reason = f"from here a foot leaves its reach: {error}"
            raise ValueError(self._refusal(command, reason)) from None
        self._plan = new
        self._schedule = schedule

    # --- curriculum ------------------------------------------------------------------------------
    def set_curriculum(self, **changes) -> None:
        """Change the curriculum from the next reset on (``reset(options=...)`` calls this
        with its options; through a vector env: Gymnasium's
        ``envs.call("set_curriculum", terrain_level=0.5)``, SB3's
        ``venv.env_method("set_curriculum", terrain_level=0.5)``, or ``set_attr`` of
        ``terrain_level``, a property that calls this):

        - ``terrain_level``, a number in [0, 1], of an env built with a `terrain_level` (its
          model holds the hardest level's geometry; each reset shapes the level in place, no
          rebuild: same seed and level, same episode);
        - ``command_range_vx``, ``command_range_vy``, ``command_range_yaw``, pairs (lo, hi),
          of an env built with `command_resample_s`, inside the workspace as at construction
          and within the ground the terrain was built to cover (build with the widest ranges).

        Checked as the kwargs are (the same errors); a refused change changes nothing. The
        current values: ``env.terrain_level`` and ``env.command_box`` (3, 2).
        """
        unknown = sorted(set(changes) - set(self.RESET_OPTIONS))
        if unknown:
            raise ValueError(f"set_curriculum takes {self.RESET_OPTIONS}, got unknown {unknown}")
        level = self.terrain_level
        if "terrain_level" in changes:
            if self.terrain_level is None:
                raise ValueError(
                    "terrain_level changes between episodes of an env built with one (its model "
                    "holds the hardest level's geometry): build it with e.g. terrain_level=0.0"
                )
            level = self.ARGUMENTS["terrain_level"].check(changes["terrain_level"])
            if level is None:
                raise ValueError("terrain_level must be a number in [0, 1], got None")
        box = self.command_box.copy()
        for name, axis in self._BOX_ROWS.items():
            if name in changes:
                if self.command_resample_s is None:
                    raise ValueError(
                        f"{name} is the changing command's range: this env was built with a "
                        "fixed command (command_resample_s=None)"
                    )
                box[axis] = self.ARGUMENTS[name].check(changes[name])
        previous = self.command_box
        self.command_box = box
        try:
            self._check_schedule()
            self._check_terrain_extent()
        except ValueError:
            self.command_box = previous
            raise
        self._terrain_level = level
        self.scenario_runtime.terrain_params = self._terrain_params()
        # a pickle (which rebuilds from the constructor's kwargs) keeps the curriculum
        for name in changes:
            row = box[self._BOX_ROWS.get(name, 0)]
            value = level if name == "terrain_level" else (float(row[0]), float(row[1]))
            self._ezpickle_kwargs[name] = value

    @property
    def episode_terrain(self) -> str:
        """The terrain kind of the current episode: `terrain`, or the one ``"mixed"`` drew at
        the last reset (uniformly from ``hexapod_env.terrain.MIXED_KINDS``)."""
        return self.scenario_runtime.episode_terrain

    @property
    def terrain_level(self) -> float | None:
        """The curriculum's terrain level of the next episodes (None: the kind's kwargs);
        setting it is :meth:`set_curriculum` with ``terrain_level``."""
        return self._terrain_level

    @terrain_level.setter
    def terrain_level(self, value) -> None:
        self.set_curriculum(terrain_level=value)

    def _check_terrain_extent(self) -> None:
        """The walk must stay on the terrain built at construction."""
        if self.scenario.terrain == "flat":
            return
        (x_min, x_max, y_half), built = self._walk_extent(), self._terrain_extent
        if x_min < built[0] - 1e-9 or x_max > built[1] + 1e-9 or y_half > built[2] + 1e-9:
            raise ValueError(
                f"these command ranges walk x in [{x_min:.2f}, {x_max:.2f}] m, |y| <= "
                f"{y_half:.2f} m, beyond the {self.scenario.terrain} terrain built for the "
                f"constructor's (x in [{built[0]:.2f}, {built[1]:.2f}], |y| <= {built[2]:.2f}): "
                "build the env with the widest ranges the curriculum reaches"
            )

    def _build_model(self) -> mujoco.MjModel:
        s = self.scenario
        spec = hexapod_spec(self.leg_params, self.body_params, s.contact, s.shank_collision)
        if self.payload_kg > 0:
            # a 1.0 x 0.5 x 0.1 m slab on the torso (docs/hexapod_walking.md, section 5)
            m = self.payload_kg
            torso = spec.body("torso")
            torso.mass = m
            torso.ipos = [0.0, 0.0, 0.05]
            torso.inertia = [m * (0.25 + 0.01) / 12, m * (1.0 + 0.01) / 12, m * 1.25 / 12]
            torso.explicitinertial = True
            slab = torso.add_geom()
            slab.name = "payload"
            slab.type = mujoco.mjtGeom.mjGEOM_BOX
            slab.size = [0.5, 0.25, 0.05]
            slab.pos = [0.0, 0.0, 0.08]
            slab.contype = slab.conaffinity = 0
            slab.density = 0.0
            slab.rgba = [0.8, 0.6, 0.2, 1.0]
        params = self._terrain_params()
        if self.terrain_level is not None:  # built at the hardest level, shaped at each reset
            params = at_level(params, s.terrain, 1.0)
        add_terrain(spec, s.terrain, params)
        return spec.compile()

    def _segment_bodies(self) -> list[int]:
        names = [f"{m}_module" for m in self.body_params.modules]
        names += [p + seg for p in self._prefixes for seg in ("coxa", "femur", "tibia")]
        return [self.model.body(n).id for n in names]

    def _foot_geoms(self) -> list[int]:
        return [self.model.geom(p + "foot").id for p in self._prefixes]

    def _simulation_kwargs(self) -> dict:
        return {"body": self._body_layer}

    def _episode_duration(self) -> float:
        return self.walk.stand_time + self.walk_time

    # --- spaces and actions ----------------------------------------------------------------------
    def _agent_action_space(self) -> spaces.Box:
        if self.control_mode == "gains" and not self.per_leg_gains:
            return spaces.Box(-1.0, 1.0, (len(GAIN_NAMES),), np.float32)
        return super()._agent_action_space()

    def _body_entries(self) -> tuple[Field, ...]:
        return tuple(BODY_OBSERVATION)

    def _per_leg_action(self, action: np.ndarray) -> np.ndarray:
        if self.control_mode == "gains" and not self.per_leg_gains:
            rows = np.empty((self.n_legs, action.shape[0]))
            rows[:] = action  # every leg's row (cheaper than np.broadcast_to)
            return rows
        return action.reshape(self.n_legs, -1)

    # --- episode ---------------------------------------------------------------------------------
    def _draw_walk(self) -> WalkParams:
        """The episode's walk: the fixed command, or the ranges' draws from the reset seed."""
        changes = {}
        for name, span in self._command_ranges.items():
            if span is not None:
                changes[name] = float(self.np_random.uniform(*span))
        return dataclasses.replace(self.walk, **changes) if changes else self.walk

    def _episode_plan(self, walk: WalkParams):
        n_ticks = round(self._episode_duration() / self.model.opt.timestep) + 1
        dt = self.model.opt.timestep
        args = (walk, n_ticks, dt, self.body_params, self.leg_params, self.payload_kg)
        com = self._load_com_xy()
        schedule = self._draw_schedule(n_ticks, dt)
        self._episode_walk = walk
        self._schedule = None
        if schedule is not None:  # a plan of its own: the draws differ every episode
            self._plan = self._reachable_schedule_plan(walk, n_ticks, dt, schedule)
        elif com == (0.0, 0.0):
            self._plan = _plan(*args)
        else:
            self._plan = _plan(*args, com)
        return self._plan

    def _schedule_plan(self, walk: WalkParams, n_ticks: int, dt: float, schedule: np.ndarray):
        """The plan of ``walk`` under the command ``schedule`` (n_ticks, 3), its loads on the
        centre of mass :meth:`_load_com_xy` gives."""
        return plan_walk(
            walk,
            n_ticks,
            dt,
            self.body_params,
            self.leg_params,
            self.payload_kg,
            com_xy=self._load_com_xy(),
            commands=schedule,
        )

    def _reachable_schedule_plan(
        self, walk: WalkParams, n_ticks: int, dt: float, schedule: np.ndarray
    ):
        """The changing command's plan, its whole schedule drawn again (from the reset
        generator, so a seed still gives one episode) while a transition between two walkable
        commands takes a foot out of reach with the posture loop's largest shift: the steady
        strokes :meth:`_walkable_change` checks do not cover a swing replanned mid-change. Raises
        ValueError after ``SCHEDULE_DRAWS`` draws (never seen: 1 redraw in 10 test seeds)."""
        last = None
        for _ in range(SCHEDULE_DRAWS):
            plan = self._schedule_plan(walk, n_ticks, dt, schedule)
            try:
                self._check_reach(plan)
                self._schedule = schedule
                return plan
            except UnreachableTargetError as error:
                last = error
            redrawn = self._draw_schedule(n_ticks, dt)
            assert redrawn is not None  # a changing command draws a schedule
            schedule = redrawn
        raise ValueError(
            f"no changing command drawn from the ranges {self.command_box.tolist()} in "
            f"{SCHEDULE_DRAWS} draws keeps the feet within reach ({last}): narrow the ranges"
        )

    def _load_com_xy(self) -> tuple[float, float]:
        """The centre of mass the planned load shares balance (body frame x, y, m)."""
        if self.load_share_com == "origin":
            return (0.0, 0.0)
        if self._com_xy is None:
            self._com_xy = model_com_xy(self.model, self._stance_qpos())
        return self._com_xy

    def _stance_qpos(self) -> np.ndarray:
        """The ``home`` keyframe with the legs at the walk's neutral footholds (the keyframe
        itself when they are under the hips)."""
        model = self.model
        qpos = model.key_qpos[model.key("home").id].copy()
        if self.walk.foothold_offset != 0.0:
            neutral = neutral_footholds(
                self.walk.foot_depth, self.walk.foothold_offset, self.body_params, FOOTHOLD_SIGNS
            )
            q = inverse_kinematics(
                body_to_leg(neutral, hip_positions(self.body_params)), self.leg_params
            )
            qpos[self.sim.qpos_adr.reshape(-1)] = q.reshape(-1)
        return qpos

    def _episode_setup(self):
        """The start (after the scenario's draws): the command, then the joint and velocity
        noise, from the reset generator; the torso raised until no foot is below the ground."""
        walk = self._draw_walk()
        plan = self._episode_plan(walk)
        model = self.model
        qpos = self._stance_qpos()
        qvel = np.zeros(model.nv)
        noise = self._reset_noise_scale
        joints = self.sim.qpos_adr.reshape(-1)
        if noise > 0:
            qpos[joints] += self.np_random.uniform(-noise, noise, size=joints.size)
            qvel[:] = self.np_random.uniform(-noise, noise, size=model.nv)
        # paper z (down) of each foot with the drawn angles, against the nominal foot depth
        feet = forward_kinematics(qpos[joints].reshape(N_LEGS, 3), self.leg_params)
        drop = max(0.0, float(feet[:, 2].max() - self.walk.foot_depth))
        if self.episode_terrain == "rough":
            drop += self.scenario_runtime.terrain_params.roughness  # the episode's level
        if self.scenario.terrain == "mixed":  # its field may have changed (rendering)
            upload_heightfield(self.model, self.mujoco_renderer)
        qpos[self.physics.root_qpos + 2] += drop
        return qpos, qvel, plan

    def _before_step(self) -> None:
        p = self.physics
        qpos, root = self.data.qpos, p.root_qpos
        x, y = qpos[root : root + 2].tolist()
        if qpos[root + 3 : root + 7].tobytes() == self._torso_quaternion:
            yaw = self._torso[2][2]  # the torso has not moved since the last step's reading
        else:
            yaw = p.yaw()
        self._step_start = (self.sim.tick, x, y, yaw)

    # --- observation -----------------------------------------------------------------------------
    def _command_at(self, tick: int) -> np.ndarray:
        plan = self._plan
        return plan.command[min(max(tick, 0), plan.n_ticks - 1)]

    def _read_torso(self) -> None:
        """Read the torso's height, tilt and attitude once for the step (or the reset): the
        observation, reward, termination and info all use these values."""
        p = self.physics
        root = p.root_qpos
        # the quaternion's bytes: its attitude is reused while it stays the same (_before_step)
        self._torso_quaternion = self.data.qpos[root + 3 : root + 7].tobytes()
        height = p.torso_height()
        if self._terrain_reference:
            height -= self.ground_height()
        self._torso = (height, p.tilt(), p.torso_attitude())

    def ground_height(self) -> float:
        """World z of the ground under the torso, m: the mean terrain height
        (:func:`~hexapod_env.terrain.terrain_height`) under the six hips, where the feet stand
        (0 on flat ground). The torso height is measured above it with
        ``height_reference="terrain"``."""
        hips = self.data.xpos[self._hip_bodies]
        return float(terrain_height(self.model, hips[:, 0], hips[:, 1]).mean())

    def _heading(self) -> float:
        return self._torso[2][2]  # the torso's yaw, read by _finish_observation

    def _finish_observation(self, obs: np.ndarray) -> None:
        """The torso's readings of the step (:meth:`_read_torso`), the body's entries (those
        of ``policy_observation``) and the last action."""
        self._read_torso()
        p = self.physics
        body = self._body_obs  # float64, NaN -> 0 and clipped, then cast, as the legs' entries
        body[0] = self._torso[0]
        body[_GRAVITY] = p.gravity()
        body[_LINEAR] = p.body_velocity()
        body[_ANGULAR] = p.gyro()
        body[_COMMAND] = self._command_at(self.sim.tick - 1)
        body[_CONTACT] = p.foot_contact()
        np.copyto(body, 0.0, where=np.isnan(body))
        _clip(body, _BODY_LOW, _BODY_HIGH, out=body)
        obs[self._body_slot] = body if self._body_keep is None else body[self._body_keep]
        super()._finish_observation(obs)

    # --- reward and termination ------------------------------------------------------------------
    @property
    def max_tilt(self) -> float:
        """Degrees: the tilt above which the robot has fallen (the task's)."""
        return self.task.max_tilt

    # --- info ------------------------------------------------------------------------------------
    def _extra_info(self) -> dict:
        height_estimate, shift, load = self.sim.posture_readout()
        height, tilt, (roll, pitch, yaw) = self._torso
        motion = self.task.motion
        return {
            "body_position": self.physics.torso_position(),
            "body_height": height,
            "tilt": tilt,
            "roll": roll,
            "pitch": pitch,
            "yaw": yaw,
            "body_velocity": motion["body_velocity"].copy(),
            "command": motion["command"].copy(),
            "velocity_error": motion["velocity_error"],
            "fell": not self._diverged and self.task.fallen(),
            **self.task.integrity.flags,  # joint_out_of_range, contact_chatter, glide
            "height_estimate": height_estimate,
            "posture_shift": shift,  # float64 copies of the table
            "planned_load": load,
        }
