"""HexapodLeg-v1: one leg of the paper's hexapod under its hybrid controller, as a Gymnasium env."""

from __future__ import annotations

import dataclasses
import itertools
import math
from typing import ClassVar

import mujoco
import numpy as np

from hexapod_env.assets import LEG_SCENE_XML, MOUNTS, check_mount_payload, leg_spec
from hexapod_env.controllers.hybrid import FEED_FORWARDS
from hexapod_env.decision.neutrosophic import FIXED_MOUNT_FORCE_PROFILE, FORCE_PROFILE
from hexapod_env.envs.arguments import SETTINGS
from hexapod_env.envs.base import HybridControlEnv, check_law
from hexapod_env.kinematics import UnreachableTargetError, forward_kinematics, inverse_kinematics
from hexapod_env.rail import RailSupport
from hexapod_env.reference import REFERENCE_SHAPES, FootReference, GaitParams
from hexapod_env.robot import LegParams
from hexapod_env.scenario import check_choice
from hexapod_env.settings import Choice, Int, Number, Optional, Setting, Settings
from hexapod_env.terrain import add_terrain

__all__ = ["DEFAULT_CAMERA_CONFIG", "LEG_SETTINGS", "MAX_RAIL_PAYLOAD_KG", "HexapodLegEnv"]

# kg: the most the rail takes. Zero action, seed 0: at 50 kg the platform sags at most 6.0 cm
# (mean foot error 31.5 mm); at 75 kg it parks on the rail's end stop (-0.3 m)
MAX_RAIL_PAYLOAD_KG = 50.0

DEFAULT_CAMERA_CONFIG = {
    "distance": 2.6,
    "elevation": -10.0,
    "azimuth": 90.0,
    "lookat": np.array([0.0, 0.0, 0.6]),
}
# the per-tick reference table grows with the episode (14 floats per 1 ms tick): 50 steps are
# 352 s, a 39 MB table, where 300 steps needed 1.1 GB at reset
MAX_N_STEPS = 50
# where the reset's joint noise is checked: a 5 x 5 x 5 grid of its box (corners included) for
# the joint ranges and the foot's height, its 27 corners, edge and face centres for the homing
_NOISE_GRID = np.array(list(itertools.product(np.linspace(-1.0, 1.0, 5), repeat=3)))
_HOMING_GRID = np.array(list(itertools.product((-1.0, 0.0, 1.0), repeat=3)))
_REFERENCE_DT = 0.002  # s, sampling of the reference when its workspace is checked

# the leg's own settings (the rail mount, the experiment's steps, the reset noise)
LEG_SETTINGS = Settings(
    (
        Setting(
            "reference_shape",
            None,
            "the swing's shape; None: the variant's (paper -> paper, improved -> smooth)",
            Optional(Choice(REFERENCE_SHAPES)),
            group="walk",
        ),
        Setting(
            "mount",
            "fixed",
            '`"fixed"` (the paper\'s simulation) or `"rail"` (platform with a payload on a '
            "vertical rail, carried by the leg in support); the force belief is "
            '`FIXED_MOUNT_FORCE_PROFILE` (X = 0 N) on `"fixed"`, `FORCE_PROFILE` (X = 5 N) on '
            '`"rail"`',
            Choice(MOUNTS),
            group="robot",
        ),
        Setting(
            "payload_kg",
            None,
            'platform mass on the rail (None: 10 kg on `"rail"`, 0 on `"fixed"`), at most what '
            "the leg holds off the rail's end stop",
            Optional(Number(0, False, MAX_RAIL_PAYLOAD_KG)),
            "kg",
            "robot",
        ),
        Setting(
            "load_feed_forward",
            None,
            'what the dynamic law feeds forward as J^T (0, 0, F): `"plan"` (the load the foot is '
            "meant to carry: on the rail its planned share of the platform's weight, 0 on "
            '`"fixed"`; added to either law\'s output), `"measured"` (the measured foot force) '
            'or `"none"`; None: the variant\'s (`paper` `"none"`, `improved` `"measured"`), as '
            "Hexapod's `load_feed_forward`",
            Optional(Choice(FEED_FORWARDS)),
            group="controller",
        ),
        Setting(
            "reset_noise_scale",
            0.01,
            "initial joint noise U(-s, s); every start it can draw must have the joints in "
            "range, the foot above the ground and the homing in reach (<= 0.282 rad at the "
            "defaults)",
            Number(),
            "rad",
            "robot",
        ),
        Setting(
            "step_length",
            0.3,
            "stroke of the steps; the whole reference must lie in the leg's workspace (reach "
            "and joint ranges): <= 1.326 m at lift_height 0.1",
            Number(0, True),
            "m",
            "walk",
        ),
        Setting(
            "lift_height",
            0.1,
            "lift of the steps, in the workspace as `step_length`: <= 0.696 m at step_length 0.3",
            Number(0, True, GaitParams.ground_z, True),
            "m",
            "walk",
        ),
        Setting(
            "n_steps",
            3,
            "steps after homing (the paper's 3; the per-tick reference table grows with it)",
            Int(1, MAX_N_STEPS),
            group="walk",
        ),
    )
)


class HexapodLegEnv(HybridControlEnv):
    r"""
    ## Description
    One 3-DOF leg of the hexapod of Gal, Ciocîrlan and Vlădăreanu, *The Hybrid Position/Force
    Walking Robot Control Using Extenics Theory and Neutrosophic Logic Decision* (Sensors 2022),
    with the paper's dimensions (Table 1), walking the paper's experiment: homing, then three
    steps of swing (a lift forward) and support (a stroke backward on the ground). The paper's
    hybrid controller is built in and runs at the 1 kHz physics rate: every tick it fuses the
    foot force and proximity sensors with DSmT, decides between the kinematic law
    (Jacobian-transpose IK with PI loops) and the dynamic law (PID sliding-mode control with a
    fuzzy gain), and applies that law's joint torques. The agent acts at 50 Hz on top of it, in
    one of four ``control_mode`` s, so learned control is compared with the paper's on the same
    seeds: zero action in ``gains`` and ``residual`` *is* the paper's controller.

    ## Action Space
    ``Box(-1, 1, (n,), float32)``; actions are clipped to [-1, 1].

    | control_mode | n | action a | effect |
    |---|---|---|---|
    | `"gains"` | 9 | one factor per gain, shared by the 3 joints | gain = nominal x `gain_range` ** a, for (position_kp, position_ki, speed_kp, speed_ki, lambda1, lambda2, kv, k_switch, phi) in this order |
    | `"residual"` | 3 | torque added to the controller's (coxa, femur, tibia) | a x `residual_fraction` x torque limit (the MJCF motors' ctrlrange, 60, 150, 150 N m) |
    | `"switch"` | 1 | which law runs | tau = (1 - w) tau_kinematic + w tau_dynamic, w = (a + 1) / 2 (-1: kinematic, +1: dynamic); the DSmT decision is observed |
    | `"torque"` | 3 | raw joint torques, no controller | a x torque limit |

    ## Observation Space
    ``Box(low, high, (n,), float32)``, physical units (wrap with ``VecNormalize`` for
    learning), each entry clipped to its range: n = 21 + the action's size with
    `observe_last_action` (30 at the defaults, `gains`; 21 in HexapodLeg-v1). Layout:
    ``env.observation_structure`` (name -> number of entries, Gymnasium v5's convention),
    ``env.observation_shapes``, ``env.observation_slices`` (name -> indices) and
    ``env.observation_groups`` (every entry is *proprioceptive*, what the robot's own sensors
    and controller give: `policy_observation` changes nothing here; docs/observation.md):

    | Num | Observation | Min | Max | Unit |
    |---|---|---|---|---|
    | 0-2 | joint angles q1 (coxa), q2 (femur), q3 (tibia) | -pi | pi | rad |
    | 3-5 | joint speeds | -100 | 100 | rad/s |
    | 6-7 | foot reference x, z (paper frame: origin at joint 1, z down; the reference's y is 0) | -2 | 2 | m |
    | 8-10 | foot error x, y, z = reference - foot | -3 | 3 | m |
    | 11-12 | sin, cos of the step-cycle phase (0 at lift-off; 0 during homing) | -1 | 1 | - |
    | 13 | foot force sensor (touch, with its noise) | -2000 | 2000 | N |
    | 14 | foot proximity sensor: foot-ground gap with the paper's sinusoidal error and noise | -0.5 | 2.5 | m |
    | 15-18 | fused DSmT masses m(D), m(C), m(D u C), m(D n C) | 0 | 1 | - |
    | 19 | law the built-in decision selects (0 kinematic, 1 dynamic) | 0 | 1 | - |
    | 20 | applied dynamic-law weight (the decision, the forced `law`, or the `switch` action; the decision in `torque` mode) | 0 | 1 | - |
    | 21-29 | `last_action` (`observe_last_action`): the last step's action as the env applied it, clipped to [-1, 1] (zeros after a reset); 9 entries in `gains` mode, 3 in `residual` and `torque`, 1 in `switch` | -1 | 1 | - |

    The privileged vector, for an asymmetric critic: ``info["privileged_observation"]`` at
    every reset and step (`privileged_info`), ``Box(low, high, (6,), float32)``
    (``env.privileged_observation_space``, ``env.privileged_observation_structure``):
    0 `contact_force`, the true contact force on the foot (MuJoCo's touch sensor before the
    sensor model), N, in [0, 1e4]; 1-5 `terrain_heights`, the ground's world z
    (`hexapod_env.terrain.terrain_height`) under the foot's centre and 10 cm along world +x,
    -x, +y, -y of it (``hexapod_env.envs.base.TERRAIN_SCAN``), minus the foot centre's world
    z, m, in [-3, 3].

    Sensor values are those the controller saw at the last tick; they lag the joints by one
    1 ms tick, as MuJoCo computes sensors inside the step. Joint angles and speeds are what the
    controller will read at the next tick: the true state unless `encoder_resolution` (angles
    quantised) or `sensor_latency_ticks` (the reading of that many ticks before) is on, so an
    agent never sees more than the controller's encoders do (the log's ``L_Q``, one tick on).

    ## Rewards
    ``reward = reward_tracking + reward_contact + reward_energy + reward_switch +
    reward_termination``, each in ``info`` and each <= 0 (a term of weight 0 is left out of
    both: `contact_weight=0` is HexapodLeg-v1's reward):

    - *reward_tracking* = -`tracking_weight` x mean over the step's ticks of |reference - foot| / 1 cm;
    - *reward_contact* = -`contact_weight` x (mean over the step's ticks of |F - L| / 100 N +
      0.1 x contact breaks in the step): F the true contact force on the foot (MuJoCo's touch
      sensor before the sensor model), L the load the foot is meant to carry (on the rail its
      share of the platform's weight, 130 N in support at the default 10 kg, ramped at
      touchdown and lift-off; 0 in swing; 0 on the fixed mount), homing ticks 0, each tick's
      |F - L| clipped at 1000 N. Impact peaks count as their force above L, a foot in the air in
      support as L, a foot on the ground in swing as F; a break is a tick where the foot, meant
      to carry (L > 1 N), leaves the ground after landing (lands above 1 N, leaves at 0 N, as
      ``hexapod_env.eval.contact_metrics``). Scale beside the tracking term: at the default
      0.25, a foot that never lands on the rail costs 0.33 per support step, what 3.3 mm of
      mean error costs; the shipped tuned kinematic law loses ~18 per episode to it (~1/5 of
      its return), the chattering stiff dynamic law ~145 (docs/metrics.md);
    - *reward_energy* = -`energy_weight` x sum over ticks of |tau . q'| dt (J of motor work),
      clipped at its worst case: every joint at its torque limit and at 100 rad/s (the
      observation's speed range), i.e. -`energy_weight` x 360 N m x 100 rad/s x 1 ms per tick
      (-7.2 per step at the defaults; ``env.unwrapped.step_energy_bound()``);
    - *reward_switch* = -`switch_weight` x number of law switches in the step (chattering);
    - *reward_termination*: 0, except on the step that terminates (see Episode End), where it
      is -(agent steps left until the end of the reference) x `tracking_weight` x
      `max_tracking_error` / 1 cm (``env.unwrapped.step_tracking_penalty`` per step, 50 at the
      defaults): the cost of staying at the termination threshold for the rest of the episode,
      so ending the episode early never scores better than tracking badly until the end (the
      other terms aside: a foot at the threshold that also carries nothing pays the contact
      term's 0.33 per support step on top, under 1 % of the 50).

    On a step where the simulation diverges the foot position is meaningless: reward_tracking
    is that of the foot at `max_tracking_error`, reward_contact that of a 1000 N deviation and
    reward_energy its worst case, so every step reward is bounded (by -(50 + 7.2 + 0.1 x
    switches) before the termination term, at the defaults; the contact term adds at most
    `contact_weight` x (10 + 0.1 x breaks)).

    ## Starting State
    Joint angles that put the foot 10 cm above the ground below the hip, plus
    U(-`reset_noise_scale`, `reset_noise_scale`) per joint, at rest. The reference homes from the
    actual foot position. With randomisation on, masses, friction, the terrain and pushes are
    drawn from the reset seed (:class:`hexapod_env.scenario.ScenarioRuntime`), then the start,
    then model error and realism (:mod:`hexapod_env.realism`): effects that are off draw
    nothing, so turning realism on leaves a seed's terrain, masses and start unchanged. With
    any realism kwarg on, the reset's ``info["realism"]`` holds the episode's drawn values
    (the controller's model, payload, friction, damping, ground solref, signal chain).

    ## Episode End
    - Truncation: at the end of the reference, i.e. where the experiment ends: homing 2 s +
      `n_steps` x 7 s (23 s by default), after ``ceil(23 s / dt)`` agent steps
      (``env.unwrapped.episode_steps``; 1150 at the default 50 Hz, dt = 1 ms x `frame_skip`).
      The env truncates itself for any `frame_skip`, `n_steps` or gait kwargs: the registration
      has no ``max_episode_steps`` (no TimeLimit wrapper), and a ``max_episode_steps`` passed to
      ``gym.make`` still applies (Gymnasium's TimeLimit then cuts the episode there).
    - Termination (with the terminal penalty of Rewards):
      - the foot is farther than `max_tracking_error` from its reference;
      - the simulation diverges (a non-finite state or a MuJoCo warning):
        ``info["diverged"] = True``, the observation stays finite (NaN -> 0, clipped), and the
        env must be reset. A divergence is a termination and not a truncation: the state after
        it has no value worth bootstrapping.

    ## Arguments
    {arguments}
    | `render_mode` | str or None | `None` | - | `"human"`, `"rgb_array"`, `"depth_array"` | `"human"` needs a display; headless: `"rgb_array"` or `"depth_array"` with `MUJOCO_GL=egl` |
    | `width`, `height`, `camera_id`, ... | int | | pixels | [1, 8192] | passed to Gymnasium's `MujocoEnv` (`camera_id` one of the model's cameras) |

    Arguments are checked at construction and a bad one raises ``ValueError`` naming the
    allowed range (for the workspace bounds, computed for the other arguments given). Numeric
    arguments take ints and floats (numpy's too), never bools or strings (``True`` or ``"1.5"``
    are refused, not converted). ``reset(options=...)`` takes no options (the scenario is set
    here): ``None`` or ``{}``, anything else raises.

    ## Usage notes
    - Stepping before the first ``reset()`` raises ``gymnasium.error.ResetNeeded``.
    - ``copy.deepcopy(env)`` mid-episode gives an independent env in the same state whose next
      steps equal the original's bitwise (it opens its own render contexts). Pickling, as
      Gymnasium's ``EzPickle`` does, rebuilds the env from its constructor arguments instead:
      the unpickled env must be reset.
    - Gymnasium's ``check_env`` builds the env once per declared render mode, and ``"human"``
      (declared, as in Gymnasium's own envs) needs a display: on a headless machine run
      ``check_env(env.unwrapped, skip_render_check=True)`` (without it the check stops at the
      clear "needs a display" error).

    ## Version History
    * v2 (`"HexapodLeg-v2"`, this class's defaults): the behaviour changes below, each a kwarg
      whose default is the new behaviour; `"HexapodLeg-v1"` is this class with the previous
      values (``hexapod_env.registration.PREVIOUS_BEHAVIOUR``), bit for bit the v1 env, kept
      while the tuned files and kept models that name it are redone.
      * `contact_weight` (v1: 0, no term): the reward scores the force as well as the position
        (``reward_contact``, Rewards): every v1 term was a position error, so tuning selected
        the stiff dynamic law with the measured-force feed-forward, whose foot chatters on the
        ground (hundreds of contact breaks per episode, the support force swinging 100 N about
        the rail's 130 N) while tracking best.
      * New kwarg `load_feed_forward` (Hexapod's, same values; default the variant's, as
        before: no behaviour change), so a law can be run apart from its feed-forward.
      * `shank_collision` (v1: False): the femur and tibia collide with the terrain
        (capsules, `hexapod_env.assets.add_shank_collision`), so no segment passes into the
        step; on flat ground only the foot touches, as before.
      * `ground_stiffness` outside [100, 1e6] 1/s^2 is refused (both versions; trajectories
        at every accepted value unchanged): below, the ground gives way, above, the 1 ms step
        cannot resolve it; inside it is the documented spring (docs/physics_integrity.md).
      * `observe_last_action` (v1: False): the observation ends with the last action as
        applied (clipped; zeros after a reset), as the hexapod's (Observation Space).
      * `privileged_info` (v1: False, no such key): ``info["privileged_observation"]``, the
        true contact force and the terrain heights around the foot, for an asymmetric critic
        (docs/observation.md). ``observation_structure`` maps each name to its number of
        entries in both versions (Gymnasium v5's convention; the shapes in
        ``observation_shapes``).
    * v1: ending an episode early is penalised (``reward_termination``: the steps left at the
      tracking penalty of `max_tracking_error`); a divergence terminates (was: truncates) with
      that penalty and a bounded step reward (tracking at `max_tracking_error`, energy clipped
      at its worst case); no ``max_episode_steps`` in the registration: the env truncates
      itself at the end of the experiment for any `frame_skip` / `n_steps` (v0: TimeLimit 1150
      steps whatever the kwargs); arguments checked against the leg's workspace and sane bounds
      at construction (bools and strings refused as numbers, a bogus `camera_name` refused, no
      reset options); stepping before reset raises; ``deepcopy`` copies the episode's state
      (v0: a fresh, un-reset env); the fixed mount reads unloaded support through
      ``FIXED_MOUNT_FORCE_PROFILE`` (force threshold X = 0 N: an unloaded foot is uncertain and
      the proximity sensor decides; the rail keeps X = 5 N), so fixed-mount trajectories follow
      ``hexapod_env.eval.reproduce_paper``'s; ``backend="python"`` runs the numpy reference controller
      too (v0: the compiled controller inside the Python loop); new kwarg `law` (a forced
      kinematic, dynamic or force-threshold law, in ``gains`` / ``residual``); model error and
      realism kwargs (`mass_error` ... `ground_damping_range`, all off by default: bitwise the
      v1 env without them); every kwarg is pickled by name. Apart from that,
      zero-action trajectories and the returns of episodes that do not terminate are unchanged.
    * v0: first version.
    """

    PUSH_TARGETS: ClassVar[dict[str, str]] = {"foot": "tibia", "platform": "mount"}
    PLATFORM_JOINT: ClassVar[str | None] = None  # the rail's, set per instance

    SCENARIO_OVERRIDES: ClassVar[dict[str, dict]] = {
        "roughness": {
            "note": "below the foot's lowest start (< 0.096 m at the defaults)",
        },
        "step_height": {"note": "below the foot's lowest start, as `roughness`"},
        "push_target": {"note": '`"foot"` (the tibia) or `"platform"` (rail mount)'},
        "terrain_level": {"note": "the walking robot's (`Hexapod-v1`); the leg refuses it"},
        "slope_deg": {"note": "the walking robot's `slope` terrain; unused by the leg"},
        "stair_height": {"note": "the walking robot's `stairs` terrain; unused by the leg"},
        "stair_depth": {"note": "the walking robot's `stairs` terrain; unused by the leg"},
    }
    ARGUMENT_LAYOUT: ClassVar[tuple] = (
        SETTINGS["control_mode"],
        SETTINGS["variant"],
        LEG_SETTINGS["load_feed_forward"],
        LEG_SETTINGS["reference_shape"],
        SETTINGS["switching_rule"],
        SETTINGS["frame_skip"].but(note="23000 at the defaults"),
        LEG_SETTINGS["mount"],
        LEG_SETTINGS["payload_kg"],
        "terrain",
        "contact",
        "sensors",
        "push",
        "randomization",
        LEG_SETTINGS["reset_noise_scale"],
        LEG_SETTINGS["step_length"],
        LEG_SETTINGS["lift_height"],
        LEG_SETTINGS["n_steps"],
        SETTINGS["tracking_weight"],
        SETTINGS["contact_weight"],
        SETTINGS["energy_weight"],
        SETTINGS["switch_weight"],
        SETTINGS["gain_range"],
        SETTINGS["residual_fraction"],
        SETTINGS["observe_last_action"],
        SETTINGS["policy_observation"].but(
            note="the leg's observation has no privileged entry: both give the same"
        ),
        SETTINGS["privileged_info"],
        SETTINGS["max_tracking_error"].but(
            note="a foot farther from its reference ends the episode"
        ),
        SETTINGS["contradiction_delay"],
        SETTINGS["law"],
        "realism",
        SETTINGS["backend"],
        SETTINGS["camera_name"],
        SETTINGS["default_camera_config"],
    )

    def __init__(self, *args, **kwargs):
        a, kwargs = self._bind_arguments(args, kwargs)
        check_law(a.law, a.control_mode)
        # the leg's own arguments
        mount, push_target = a.mount, self.scenario.push_target
        check_choice("push_target", push_target, tuple(self.PUSH_TARGETS))
        if push_target == "platform" and mount != "rail":
            raise ValueError(
                "push_target='platform' needs mount='rail' (a fixed platform cannot move)"
            )
        payload_kg = a.payload_kg
        if payload_kg is None:
            payload_kg = 10.0 if mount == "rail" else 0.0
        self.mount = mount
        self.payload_kg = float(payload_kg)
        check_mount_payload(mount, self.payload_kg)
        self.leg_params = LegParams()
        self._reset_noise_scale = a.reset_noise_scale
        self.gait = GaitParams(
            step_length=a.step_length,
            lift_height=a.lift_height,
            n_steps=a.n_steps,
            shape=a.reference_shape or ("paper" if a.variant == "paper" else "smooth"),
        )
        self._prefixes = ("",)
        self.task = self.TASK(self, a)
        self.PLATFORM_JOINT = "rail" if mount == "rail" else None
        camera_name, default_camera_config = a.camera_name, a.default_camera_config
        self._build(
            scene_xml=str(LEG_SCENE_XML),
            controller_kwargs={
                "contradiction_delay": a.contradiction_delay,
                # the welded platform leaves the foot unloaded in support (docs/controller.md)
                "force_profile": FIXED_MOUNT_FORCE_PROFILE if mount == "fixed" else FORCE_PROFILE,
                "law": a.law,
                "feed_forward": a.load_feed_forward,  # None: the variant's
            },
            default_camera_config=default_camera_config
            if default_camera_config is not None or camera_name is not None
            else DEFAULT_CAMERA_CONFIG,
            camera_name=camera_name,
            **kwargs,
        )
        self.load_feed_forward = self.controller.feed_forward  # resolved
        self._check_workspace()

    # --- the scenario's view of the leg ----------------------------------------------------------
    @property
    def terrain(self) -> str:
        return self.scenario.terrain

    @property
    def terrain_params(self):
        return self.scenario.terrain_params

    @property
    def contact(self):
        return self.scenario.contact

    def _segment_bodies(self) -> list[int]:
        return [self.model.body(n).id for n in ("coxa", "femur", "tibia")]

    def _foot_geoms(self) -> list[int]:
        return [self.model.geom("foot").id]

    # --- argument checks against the leg's workspace ---------------------------------------------
    def _joint_ranges(self) -> np.ndarray:
        return np.array([self.model.joint(n).range for n in ("coxa", "femur", "tibia")])

    def _in_workspace(self, positions: np.ndarray) -> bool:
        """Whether every foot position (..., 3) has an IK solution inside the joint ranges."""
        try:
            q = inverse_kinematics(positions, self.leg_params)
        except UnreachableTargetError:
            return False
        ranges = self._joint_ranges()
        return bool(np.all((q >= ranges[:, 0]) & (q <= ranges[:, 1])))

    def _gait_reachable(self, **changes) -> bool:
        """Whether the stepping reference (one period: every step is the same) and the homing
        from the nominal start lie inside the workspace, for the gait with ``changes``."""
        try:
            gait = dataclasses.replace(self.gait, **changes)
        except ValueError:
            return False
        t = np.arange(0.0, gait.homing_time + gait.period + _REFERENCE_DT, _REFERENCE_DT)
        positions = FootReference(gait).sample(t).position
        return self._in_workspace(np.vstack([positions, gait.rear_point, gait.front_point]))

    def _start_postures(self, noise: float, grid: np.ndarray = _NOISE_GRID) -> np.ndarray:
        """Joint angles on a grid of the box the reset draws from (nominal start +- noise)."""
        start = np.array([0.0, 0.0, self.gait.ground_z - self.gait.lift_height])
        return inverse_kinematics(start, self.leg_params) + noise * grid

    def _start_clearance(self, noise: float) -> float:
        """Lowest height of the foot above the nominal ground over the reset's starts, m."""
        feet = forward_kinematics(self._start_postures(noise), self.leg_params)
        return float(self.gait.ground_z - feet[:, 2].max())

    def _starts_valid(self, noise: float) -> bool:
        """Every start of the reset's box: joints in range, foot above the nominal ground, and
        a homing reference (from that foot position) inside the workspace."""
        q = self._start_postures(noise)
        ranges = self._joint_ranges()
        if not np.all((q >= ranges[:, 0]) & (q <= ranges[:, 1])):
            return False
        if self._start_clearance(noise) <= 0.0:
            return False
        t = np.arange(0.0, self.gait.homing_time, 0.05)
        feet = forward_kinematics(self._start_postures(noise, _HOMING_GRID), self.leg_params)
        homing = [FootReference(self.gait, start=foot).sample(t).position for foot in feet]
        return self._in_workspace(np.concatenate(homing))

    def _check_workspace(self) -> None:
        """Reject gait, noise and terrain arguments the leg cannot start or follow."""
        gait = self.gait
        if not self._gait_reachable():
            longest = _largest(lambda v: self._gait_reachable(step_length=v), 2.5)
            highest = _largest(lambda v: self._gait_reachable(lift_height=v), gait.ground_z)
            raise ValueError(
                f"step_length={gait.step_length:g} and lift_height={gait.lift_height:g} put the "
                "foot reference outside the leg's workspace (its reach and joint ranges): "
                + _allowed("step_length", longest, f"lift_height={gait.lift_height:g}")
                + "; "
                + _allowed("lift_height", highest, f"step_length={gait.step_length:g}")
            )
        noise = self._reset_noise_scale
        if not self._starts_valid(noise):
            largest = _largest(self._starts_valid, 2.0)
            raise ValueError(
                f"reset_noise_scale must be in [0, {largest:.3f}] rad (with "
                f"lift_height={gait.lift_height:g}), got {noise:g}: a larger joint noise can start "
                "the leg outside its joint ranges, with the foot in the ground, or where the "
                "homing reference leaves the workspace"
            )
        if self.terrain != "flat":
            name = "roughness" if self.terrain == "rough" else "step_height"
            top = getattr(self.terrain_params, name)
            clearance = math.floor(self._start_clearance(noise) * 1000) / 1000
            if top >= clearance:
                raise ValueError(
                    f"{name} must be in (0, {clearance:.3f}) m with lift_height="
                    f"{gait.lift_height:g} and reset_noise_scale={noise:g}, got {top:g}: the "
                    "terrain would reach the foot where the episode starts"
                )

    # --- model and episode ---------------------------------------------------------------------
    def _build_model(self) -> mujoco.MjModel:
        scenario = self.scenario
        spec = leg_spec(
            self.leg_params, scenario.contact, self.mount, self.payload_kg, scenario.shank_collision
        )
        add_terrain(spec, scenario.terrain, scenario.terrain_params)
        return spec.compile()

    def _episode_duration(self) -> float:
        return self.gait.duration

    def _rail_support(self):
        if self.mount != "rail":
            return None
        return RailSupport(carried_mass=self.payload_kg + self.leg_params.total_mass)

    def _episode_setup(self):
        """The start (the scenario's randomisation has run): joint noise drawn from the reset
        generator, and the foot reference homing from where the foot is."""
        start = np.array([0.0, 0.0, self.gait.ground_z - self.gait.lift_height])
        noise = self._reset_noise_scale
        q0 = inverse_kinematics(start, self.leg_params) + self.np_random.uniform(
            -noise, noise, size=3
        )
        reference = FootReference(self.gait, start=forward_kinematics(q0, self.leg_params))
        qpos = q0 if self.mount == "fixed" else np.r_[0.0, 0.0, q0]
        return qpos, np.zeros(self.model.nv), [reference]


def _allowed(name: str, largest: float, given: str) -> str:
    if largest <= 0.0:
        return f"no {name} works with {given}"
    return f"with {given}, {name} must be in (0, {largest:.3f}] m"


def _largest(ok, upper: float, iterations: int = 30) -> float:
    """The largest v in [0, upper] with ok(v), by bisection (ok: true below a threshold)."""
    lo, hi = 0.0, upper
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if ok(mid) else (lo, mid)
    return math.floor(lo * 1000) / 1000  # the bound an error message prints is allowed
