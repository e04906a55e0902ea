"""Legs in MuJoCo with the hybrid controller in the 1 kHz loop: what the envs and scripts step.

:class:`LegSimulation` owns an ``MjData``, the controller, the per-tick reference table and the
sensor models, and advances the physics by n ticks at a time with the controller deciding the
torque every tick. Two backends give the same trajectories (tested): ``"numba"`` runs the whole
loop compiled (:func:`hexapod_env.compiled.world_loop.simulate`, calling MuJoCo's C ``mj_step``);
``"python"`` runs the same loop's own Python (``simulate.py_func``, one source for both), with
the numpy oracles in place of its compiled parts: the controller's tick in the controller's own
backend (the numpy reference of the paper's equations for ``"python"``) and the body layer from
:mod:`hexapod_env.posture` and :mod:`hexapod_env.kinematics`.

Sensors lag the joints by one tick: MuJoCo computes ``sensordata`` inside ``mj_step`` from the
state at the start of that step, as a real sampled sensor would.
:meth:`LegSimulation.set_signal_chain` adds what an ideal loop lacks (encoder quantisation,
sensor latency, actuator dead time and lag; :mod:`hexapod_env.realism` draws and applies
them), all off by default.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np

from hexapod_env import landing, layout, velocity_feedback
from hexapod_env.body_frames import (
    N_LEGS,
    attitude_from_quaternion,
    body_height_from_feet,
    hip_positions,
)
from hexapod_env.body_plan import BodyPlan
from hexapod_env.compiled import world_loop
from hexapod_env.compiled.body_layer import REACH_SHARE, body_row, landing_row
from hexapod_env.compiled.controller_tick import MODE_DECIDE
from hexapod_env.controllers.hybrid import (
    BACKENDS,
    FEED_FORWARDS,
    HybridController,
    canonical_backend,
)
from hexapod_env.kinematics import (
    UnreachableTargetError,
    forward_kinematics,
    jacobian,
    joint_space_reference,
)
from hexapod_env.landing import LandingParams, SensedLanding
from hexapod_env.posture import PostureController, PostureParams
from hexapod_env.rail import RailSupport, load_share
from hexapod_env.readouts import LegReadout
from hexapod_env.reference import FootReference, Phase
from hexapod_env.reference_table import reference_table
from hexapod_env.robot import BodyParams, LegParams
from hexapod_env.sensors import ForceSensorModel, ProximitySensorModel
from hexapod_env.stance_force import StanceForceLoop, StanceForceParams
from hexapod_env.velocity_feedback import VelocityFeedback, VelocityFeedbackParams

__all__ = [
    "SIM_BACKENDS",
    "BodyLayer",
    "LegSimulation",
    "RailSupport",
    "check_plan_reach",
    "load_share",
    "reference_table",
]

SIM_BACKENDS = BACKENDS  # "numba", "python" ("numpy" is its synonym)
_STATUS_TEXT = {
    world_loop.STATUS_OK: "ok",
    world_loop.STATUS_NONFINITE: "non-finite state",
    world_loop.STATUS_WARNING: "MuJoCo warning",
}


# simulate's (obs_low, obs_high, obs) when no observation is asked for
_NO_OBSERVATION = (
    np.zeros(layout.OBSERVATION_SIZE, dtype=np.float32),
    np.zeros(layout.OBSERVATION_SIZE, dtype=np.float32),
    np.zeros((0, layout.OBSERVATION_SIZE), dtype=np.float32),
)


def _data_arrays(model: mujoco.MjModel, data: mujoco.MjData) -> tuple:
    """What the loop reads of ``data`` (the MjData first, to know whose they are): the model's
    and the data's C pointers and the arrays of ``data`` (views of its buffers, the same for
    its life)."""
    return (
        data,
        model._address,
        data._address,
        data.qpos,
        data.qvel,
        data.sensordata,
        data.ctrl,
        data.site_xmat,
        data.site_xpos,
        data.warning.number,
    )


def _pack_plan(plan: BodyPlan) -> np.ndarray:
    """The plan's rows (T, 6, PLAN_SIZE) as the compiled loop reads them (``PL_*``)."""
    packed = np.empty((plan.n_ticks, N_LEGS, layout.PLAN_SIZE))
    packed[..., layout.PL_POS : layout.PL_POS + 3] = plan.position
    packed[..., layout.PL_VEL : layout.PL_VEL + 3] = plan.velocity
    packed[..., layout.PL_ACC : layout.PL_ACC + 3] = plan.acceleration
    packed[..., layout.PL_STANCE] = plan.stance
    packed[..., layout.PL_CYCLE] = plan.cycle_phase
    packed[..., layout.PL_LOAD] = plan.load
    return packed


def check_plan_reach(plan: BodyPlan, hips: np.ndarray, max_shift: float, params: LegParams) -> None:
    """Every planned foot, shifted along its leg's z by up to ``max_shift``, is reachable."""
    pos = (np.asarray(plan.position) - hips) * np.array([1.0, -1.0, -1.0])  # paper frames
    rho = np.hypot(pos[..., 0], pos[..., 1])
    hz_lo = pos[..., 2] - max_shift - params.l1
    hz_hi = pos[..., 2] + max_shift - params.l1
    far = np.hypot(rho, np.maximum(np.abs(hz_lo), np.abs(hz_hi)))
    near_hz = np.where((hz_lo <= 0.0) & (hz_hi >= 0.0), 0.0, np.minimum(abs(hz_lo), abs(hz_hi)))
    near = np.hypot(rho, near_hz)
    lo, hi = params.reach
    bad = (far > hi) | (near < lo)
    if np.any(bad):
        k, leg = np.argwhere(bad)[0]
        raise UnreachableTargetError(
            f"plan tick {k}, leg {leg}: the foot at {pos[k, leg].tolist()} (paper frame) with a "
            f"posture shift of up to +-{max_shift} m leaves the leg's reach [{lo:.4f}, "
            f"{hi:.4f}] m from joint 2 (lower the speed, lift or max_shift)"
        )


@dataclass(frozen=True)
class BodyLayer:
    """The hexapod's body layer in the 1 kHz loop: what turns a
    :class:`hexapod_env.body_plan.BodyPlan` into each tick's reference row
    (``LegSimulation(..., body=BodyLayer())``).

    Per tick, before the controller: roll and pitch from the IMU quaternion (sensordata
    ``imu_quat``) and their rates from the gyro (``imu_gyro``), the torso height from the
    forward kinematics of the planned stance legs (the controller's joint readings and leg
    model, :func:`hexapod_env.body_frames.body_height_from_feet`), the posture PI/D
    (:class:`hexapod_env.posture.PostureController`) -> a shift along each leg's z; the planned
    foot (body frame) into the leg's paper frame plus the shift, analytic IK
    (:func:`hexapod_env.kinematics.joint_space_reference`, the controller's leg model) -> the
    row ``sim.table[tick]`` (``R_POS``, ``R_Q``, ``R_QD``, ``R_QDD``, ``R_PHASE`` SUPPORT when
    planned in stance else SWING, ``R_CYCLE``, ``R_LOAD`` the planned vertical force, ``R_SHIFT``
    the shift), written in place.

    Args:
        posture: posture gains and limits.
        body: body geometry (the hips); the plan must come from the same (``plan_walk(...,
            body=...)``).
        load_feed_forward: the load the dynamic law feeds forward as ``J^T (0, 0, F)``:
            ``"plan"`` (the planned share ``R_LOAD``), ``"measured"`` (the foot force sensor, the
            ``improved`` variant's own choice) or ``"none"`` (the ``paper`` variant's own). The
            simulation sets it on its controller (:meth:`HybridController.set_feed_forward`).
        landing: the swing feet land on the sensed ground (:mod:`hexapod_env.landing`: the
            foot force and proximity readings place each foot's z and hand the planned loads
            to the landed feet), or None: the feet follow the plan's flat ground.
        stance_force: the stance force loop (:mod:`hexapod_env.stance_force`: each carrying
            foot's z moves against its load error), or None.
        velocity_feedback: the walk tracks its twist on leg odometry
            (:mod:`hexapod_env.velocity_feedback`: the support feet's x and y correct what the
            legs' tracking errors add to the stroke), or None.
    """

    posture: PostureParams = field(default_factory=PostureParams)
    body: BodyParams = field(default_factory=BodyParams)
    load_feed_forward: str = "plan"
    landing: LandingParams | None = None
    stance_force: StanceForceParams | None = None
    velocity_feedback: VelocityFeedbackParams | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.posture, PostureParams):
            raise TypeError(f"posture must be a PostureParams, got {type(self.posture).__name__}")
        if not isinstance(self.body, BodyParams):
            raise TypeError(f"body must be a BodyParams, got {type(self.body).__name__}")
        if self.load_feed_forward not in FEED_FORWARDS:
            raise ValueError(
                f"load_feed_forward must be one of {FEED_FORWARDS}, got {self.load_feed_forward!r}"
            )
        if self.stance_force is not None and not isinstance(self.stance_force, StanceForceParams):
            raise TypeError(
                "stance_force must be a StanceForceParams or None, got "
                f"{type(self.stance_force).__name__}"
            )
        if self.velocity_feedback is not None and not isinstance(
            self.velocity_feedback, VelocityFeedbackParams
        ):
            raise TypeError(
                "velocity_feedback must be a VelocityFeedbackParams or None, got "
                f"{type(self.velocity_feedback).__name__}"
            )
        if self.landing is not None and not isinstance(self.landing, LandingParams):
            raise TypeError(
                f"landing must be a LandingParams or None, got {type(self.landing).__name__}"
            )


class LegSimulation:
    """Legs of a compiled model driven by a :class:`HybridController` at every physics tick.

    Args:
        model: compiled model (``hexapod_env.assets.load_leg`` / ``load_hexapod``).
        prefixes: leg name prefixes, one per controller leg (``[""]`` for the single leg).
        controller: the controller, ``n_legs == len(prefixes)``.
        params: the plant's leg parameters (what ``model`` was built from): the logged foot
            position uses them. The references' IK uses the controller's model
            (``controller.params``), as a real controller would; the two are the same unless
            the controller's model is given an error (:mod:`hexapod_env.realism`).
        proximity, force: sensor models.
        rail: rest-of-robot support for a rail mount, or None.
        backend: ``"numba"`` (the compiled loop) or ``"python"`` (the same loop's Python, with
            the numpy body layer; ``"numpy"`` is a synonym); the controller keeps its own
            backend (the envs give it the same).
        check_inputs: validate ``gain_scale`` in :meth:`advance` (the envs pass checked ones).
        body: the hexapod's body layer (six legs in ``hexapod_env.body_frames.LEG_NAMES`` order, a
            model with the ``imu_quat`` and ``imu_gyro`` sensors, no rail), or None (the legs
            track a precomputed reference table). With a body layer :meth:`reset` takes a
            :class:`hexapod_env.body_plan.BodyPlan` and each tick computes its own reference row
            (:class:`BodyLayer`); the controller's feed-forward is set to the layer's.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        prefixes: list[str],
        controller: HybridController,
        params: LegParams = LegParams(),
        proximity: ProximitySensorModel = ProximitySensorModel(),
        force: ForceSensorModel = ForceSensorModel(),
        rail: RailSupport | None = None,
        backend: str = "numba",
        check_inputs: bool = True,
        body: BodyLayer | None = None,
    ):
        self._check_inputs = check_inputs
        backend = canonical_backend(backend)
        if controller.n_legs != len(prefixes):
            raise ValueError("controller.n_legs must equal the number of leg prefixes")
        if abs(model.opt.timestep - controller.dt) > 1e-12:
            raise ValueError(
                f"the controller ticks every {controller.dt} s but the model steps "
                f"{model.opt.timestep} s: they must be equal (the controller runs every step)"
            )
        self.model = model
        self.data = mujoco.MjData(model)
        self.legs = [LegReadout(model, p) for p in prefixes]
        self.controller = controller
        self.params = params
        self.proximity = proximity
        self.force = force
        self.rail = rail
        self.n_legs = len(prefixes)
        self.dt = model.opt.timestep
        self._step_fn = world_loop.mj_step_function() if backend == "numba" else None
        if backend == "numba" and (self._step_fn is None or not hasattr(model, "_address")):
            warnings.warn(
                "MuJoCo's C library (or the bindings' _address) was not found: the compiled loop "
                "cannot call mj_step; falling back to the Python loop (about 100x slower)",
                RuntimeWarning,
                stacklevel=2,
            )
            backend = "python"
        self.backend = backend
        # what the compiled loop calls (an address: cheaper to hand over than the ctypes object)
        self._step_address = world_loop.mj_step_address(self._step_fn) if backend == "numba" else 0
        self.qpos_adr = np.array([leg.qpos_adr for leg in self.legs], dtype=np.int64)
        self.dof_adr = np.array([leg.dof_adr for leg in self.legs], dtype=np.int64)
        self.act_adr = np.array([leg.actuator_ids for leg in self.legs], dtype=np.int64)
        self.force_adr = np.array([leg.force_adr for leg in self.legs], dtype=np.int64)
        self.range_adr = np.array([leg.proximity_adr for leg in self.legs], dtype=np.int64)
        self.prox_site = np.array([leg.proximity_site for leg in self.legs], dtype=np.int64)
        self._sensor_cfg = np.zeros(layout.SENSOR_SIZE)
        for name, value in (
            ("prox_amplitude", proximity.amplitude),
            ("prox_frequency", proximity.frequency),
            ("prox_phase", proximity.phase),
            ("prox_noise", proximity.noise_std),
            ("prox_max", proximity.max_range),
            ("foot_radius", proximity.foot_radius),
            ("force_noise", force.noise_std),
            ("force_max", force.max_force),
        ):
            self._sensor_cfg[layout.SENSOR.offset(name)] = value
        self._rail_cfg = np.zeros(layout.RAIL_SIZE)
        if rail is not None:
            joint, carriage = model.joint("rail"), model.joint("carriage")
            for name, value in (
                ("enabled", 1.0),
                ("qpos", joint.qposadr[0]),
                ("dof", joint.dofadr[0]),
                ("actuator", model.actuator("rail_support").id),
                ("mass", rail.carried_mass),
                ("kp", rail.kp),
                ("kd", rail.kd),
                ("carriage_qpos", carriage.qposadr[0]),
                ("carriage_dof", carriage.dofadr[0]),
                ("carriage_actuator", model.actuator("carriage_drive").id),
                ("carriage_kp", rail.carriage_kp),
                ("carriage_kd", rail.carriage_kd),
            ):
                self._rail_cfg[layout.RAIL.offset(name)] = value
        self.table = np.zeros((1, self.n_legs, layout.REF_SIZE))
        self.rail_schedule = np.zeros((1, layout.SCHEDULE_SIZE))
        self.accumulated = np.zeros((self.n_legs, layout.ACC_SIZE))
        self._zero_blend = np.zeros(self.n_legs)
        self._zero_command = np.zeros((self.n_legs, 3))
        # _data_arrays(model, data), made by the first advance
        self._data_arrays: tuple[Any, ...] | None = None
        self.tick = 0
        self._setup_body(body)
        self.set_signal_chain()

    def __getstate__(self) -> dict:
        """A copy (``copy.deepcopy``, pickle) drops the views of this MjData's arrays (its own
        MjData makes its own at its first advance)."""
        state = self.__dict__.copy()
        state["_data_arrays"] = None
        return state

    def _setup_body(self, body: BodyLayer | None) -> None:
        self.body = body
        self._body_cfg = np.zeros(layout.BODY_CONFIG_SIZE)
        self._body_state = np.zeros(layout.BODY_STATE_SIZE)
        self._plan = np.zeros((1, self.n_legs, layout.PLAN_SIZE))
        self.plan: BodyPlan | None = None
        self._landing: SensedLanding | None = None
        self._force_loop: StanceForceLoop | None = None
        self._feedback: VelocityFeedback | None = None
        if body is None:
            return
        if not isinstance(body, BodyLayer):
            raise TypeError(f"body must be a BodyLayer or None, got {type(body).__name__}")
        if self.n_legs != N_LEGS:
            raise ValueError(f"the body layer drives six legs, got {self.n_legs} prefixes")
        if self.rail is not None:
            raise ValueError("the body layer walks a free body: rail must be None")
        adr = {}
        for name in ("imu_quat", "imu_gyro"):
            try:
                adr[name] = int(self.model.sensor(name).adr[0])
            except KeyError:
                raise ValueError(
                    f"the body layer needs the model's {name!r} sensor (hexapod_env.assets."
                    "load_hexapod has it)"
                ) from None
        self.controller.set_feed_forward(body.load_feed_forward)
        self._hips = hip_positions(body.body)
        cfg = self._body_cfg
        cfg[layout.BC_ENABLED] = 1.0
        cfg[layout.BC_QUAT] = adr["imu_quat"]
        cfg[layout.BC_GYRO] = adr["imu_gyro"]
        p = body.posture
        for col, value in (
            (layout.BC_KP_HEIGHT, p.kp_height),
            (layout.BC_KI_HEIGHT, p.ki_height),
            (layout.BC_KP_PITCH, p.kp_pitch),
            (layout.BC_KI_PITCH, p.ki_pitch),
            (layout.BC_KD_PITCH, p.kd_pitch),
            (layout.BC_KP_ROLL, p.kp_roll),
            (layout.BC_KI_ROLL, p.ki_roll),
            (layout.BC_KD_ROLL, p.kd_roll),
            (layout.BC_MAX_SHIFT, p.max_shift),
        ):
            cfg[col] = value
        cfg[layout.BODY_CONFIG.slice("hips")] = self._hips.ravel()
        self._posture = PostureController(p, self._hips, 0.0)
        if body.landing is not None:
            landing.pack_config(cfg, body.landing)
        if body.stance_force is not None:
            fp = body.stance_force
            cfg[layout.BC_FORCE_LOOP] = 1.0
            cfg[layout.BC_FORCE_GAIN] = fp.gain
            cfg[layout.BC_FORCE_LIMIT] = fp.limit
            cfg[layout.BC_FORCE_DECAY] = math.exp(-self.dt / fp.decay_time)
        if body.velocity_feedback is not None:
            velocity_feedback.pack_config(cfg, body.velocity_feedback, self.dt)

    def set_signal_chain(
        self,
        actuator_lag: float = 0.0,
        actuator_delay_ticks: int = 0,
        sensor_latency_ticks: int = 0,
        encoder_resolution: float = 0.0,
    ) -> None:
        """Set the non-ideal parts of the loop (all 0: the ideal loop, the default).

        Args:
            actuator_lag: time constant T of a first-order lag on the commanded torque, s
                (exact discretisation: the applied torque reaches 1 - 1/e of a step after T).
            actuator_delay_ticks: dead time on the commanded torque, ticks (zero torque until
                the first command arrives).
            sensor_latency_ticks: the controller sees the joint, force and proximity readings of
                that many ticks ago (the first reading until one is that old).
            encoder_resolution: joint angles are measured rounded to this step, rad (speeds
                are not quantised).

        Takes effect at the next :meth:`reset`, which clears the delay lines and the lag.
        """
        for name, value, upper in (
            ("actuator_lag", actuator_lag, 1.0),
            ("encoder_resolution", encoder_resolution, 0.1),
        ):
            if not (math.isfinite(value) and 0.0 <= value <= upper):
                raise ValueError(f"{name} must be in [0, {upper}], got {value!r}")
        for name, value in (
            ("actuator_delay_ticks", actuator_delay_ticks),
            ("sensor_latency_ticks", sensor_latency_ticks),
        ):
            if not (isinstance(value, (int, np.integer)) and 0 <= value <= 1000):
                raise ValueError(f"{name} must be an int in [0, 1000], got {value!r}")
        chain = np.zeros(layout.REALISM_SIZE)
        chain[layout.X_LAG_ALPHA] = -math.expm1(-self.dt / actuator_lag) if actuator_lag else 0.0
        chain[layout.X_DEAD_TICKS] = actuator_delay_ticks
        chain[layout.X_SENSOR_TICKS] = sensor_latency_ticks
        chain[layout.X_RESOLUTION] = encoder_resolution
        chain[layout.X_PLANT : layout.X_PLANT + 3] = self.params.lengths
        self._chain = chain
        self.signal_chain = {
            "actuator_lag": float(actuator_lag),
            "actuator_delay_ticks": int(actuator_delay_ticks),
            "sensor_latency_ticks": int(sensor_latency_ticks),
            "encoder_resolution": float(encoder_resolution),
        }
        self._sensor_buffer = np.zeros(
            (int(sensor_latency_ticks) + 1, self.n_legs, layout.READING_SIZE)
        )
        self._torque_buffer = np.zeros((int(actuator_delay_ticks) + 1, self.n_legs, 3))
        self._actuator = np.zeros((self.n_legs, 3))

    # --- episode ---------------------------------------------------------------------------------
    def reset(
        self, qpos: np.ndarray, qvel: np.ndarray, references: list[FootReference] | BodyPlan
    ) -> None:
        """Start an episode from (qpos, qvel) with one foot reference per leg, or, with a body
        layer, the episode's :class:`hexapod_env.body_plan.BodyPlan` (the table then has one row per
        plan row, each computed by its tick; rows of ticks not yet run are 0, except the next
        tick's, which holds the plan with the current posture shift until its tick replaces it).

        Raises ``UnreachableTargetError`` when a planned foot, shifted by up to the posture's
        ``max_shift``, is out of the leg's reach (checked here so no tick can fail)."""
        if self.body is not None:
            if not isinstance(references, BodyPlan):
                raise TypeError(
                    "a simulation with a body layer resets from a hexapod_env.body_plan.BodyPlan, "
                    f"got {type(references).__name__}"
                )
        elif isinstance(references, BodyPlan):
            raise TypeError("a BodyPlan needs LegSimulation(..., body=BodyLayer())")
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[:] = qpos
        self.data.qvel[:] = qvel
        mujoco.mj_forward(self.model, self.data)
        self.controller.reset()
        self._sensor_buffer[:] = 0.0
        self._torque_buffer[:] = 0.0
        self._actuator[:] = 0.0
        self.tick = 0
        if isinstance(references, BodyPlan):  # a body layer's (checked above)
            self._reset_body(references)
            return
        self.table = reference_table(references, self.controller.params, self.dt)
        phase = self.table[:, 0, layout.R_PHASE]
        self.rail_schedule = np.zeros((len(phase), layout.SCHEDULE_SIZE))
        if self.rail is not None:
            self.rail_schedule[:, layout.SCHED_SHARE] = load_share(
                phase, self.dt, self.rail.ramp_in, self.rail.ramp_out
            )
            foot_speed = references[0].sample(np.arange(len(phase)) * self.dt).velocity[:, 0]
            body_speed = np.where(phase == Phase.SUPPORT, -foot_speed, 0.0)
            body_x = np.concatenate([[0.0], np.cumsum(0.5 * (body_speed[1:] + body_speed[:-1]))])
            self.rail_schedule[:, layout.SCHED_X] = body_x * self.dt
            self.rail_schedule[:, layout.SCHED_XD] = body_speed

    def _reset_body(self, plan: BodyPlan) -> None:
        assert self.body is not None  # reset() checked that a plan comes with a body layer
        if abs(plan.dt - self.dt) > 1e-12:
            raise ValueError(f"the plan ticks every {plan.dt} s but the simulation {self.dt} s")
        if plan.position.shape[1:] != (N_LEGS, 3):
            raise ValueError(f"plan.position must be (T, 6, 3), got {plan.position.shape}")
        self.check_reach(plan)
        n = plan.n_ticks
        self.plan = plan
        self._plan = _pack_plan(plan)
        self._body_cfg[layout.BC_NOMINAL_HEIGHT] = plan.nominal_height
        self._body_cfg[layout.BC_FOOT_RADIUS] = self.controller.params.foot_radius
        self._posture = PostureController(self.body.posture, self._hips, plan.nominal_height)
        self.table = np.zeros((n, N_LEGS, layout.REF_SIZE))
        self.rail_schedule = np.zeros((n, layout.SCHEDULE_SIZE))
        state = self._body_state
        state[:] = 0.0
        if self.body.stance_force is not None:
            self._force_loop = StanceForceLoop(self.body.stance_force, self.dt, N_LEGS)
        walk = plan.walk
        swing_fraction = 1.0 - walk.duty
        swing_time = walk.cycle * swing_fraction
        cfg = self._body_cfg
        cfg[layout.BC_SWING_FRACTION], cfg[layout.BC_SWING_TIME] = swing_fraction, swing_time
        if self.body.velocity_feedback is not None:
            self._feedback = VelocityFeedback(
                self.body.velocity_feedback, self.dt, swing_fraction, swing_time, N_LEGS
            )
        if self.body.landing is not None:
            cfg[layout.BC_FOOT_DEPTH] = walk.foot_depth
            self._landing = SensedLanding(
                self.body.landing, walk.foot_depth, swing_fraction, swing_time, self.dt, N_LEGS
            )
            self._landing.reset(plan.stance[0])
            self._store_landing()
        # the readout before the first tick: the estimates of the initial state
        q, _ = self.joint_readings()
        height, roll, pitch, _, _ = self._body_estimates(q, self.plan.stance[0])
        state[layout.BS_HEIGHT], state[layout.BS_ROLL], state[layout.BS_PITCH] = height, roll, pitch
        self._body_row_numpy(self._plan[0], np.zeros(N_LEGS), self.table[0])
        if self._landing is not None:
            self._landing_row_numpy(self._plan[0], np.zeros(N_LEGS), self.table[0])

    def replace_plan(self, plan: BodyPlan) -> None:
        """Walk on ``plan`` from the next tick, mid-episode: the body layer's state (posture
        integrators, landing, force loop, velocity feedback) carries on, and the next reference
        row is previewed from the new plan. ``plan`` must be as long as the one it replaces and
        equal to it up to the current tick (a command changed from now on: the planner's rows
        before the change do not depend on it), within every leg's reach. Raises RuntimeError
        without a body layer or before a reset, ValueError / UnreachableTargetError otherwise."""
        if self.body is None or self.plan is None:
            raise RuntimeError("replace_plan needs a body layer and a reset with a BodyPlan")
        if plan.n_ticks != self.plan.n_ticks or abs(plan.dt - self.dt) > 1e-12:
            raise ValueError(
                f"the new plan must have the episode's {self.plan.n_ticks} ticks of {self.dt} s, "
                f"got {plan.n_ticks} of {plan.dt}"
            )
        done = min(self.tick, plan.n_ticks)
        if not np.array_equal(plan.position[:done], self.plan.position[:done]):
            raise ValueError("the new plan differs from the current one before the current tick")
        self.check_reach(plan)
        self.plan = plan
        self._plan = _pack_plan(plan)
        self.preview_next_row()

    def check_reach(self, plan: BodyPlan) -> None:
        """:func:`check_plan_reach` of ``plan`` on this simulation's hips, posture shift and
        leg model (UnreachableTargetError). Raises RuntimeError without a body layer."""
        if self.body is None:
            raise RuntimeError("check_reach needs a body layer")
        check_plan_reach(plan, self._hips, self.body.posture.max_shift, self.controller.params)

    def _store_landing(self) -> None:
        """The numpy landing's state into the body state's columns (what the compiled loop
        reads and writes)."""
        assert self._landing is not None
        landing.store_state(self._landing, self._body_state)

    def _load_landing(self) -> None:
        """The body state's landing columns into the numpy landing (after compiled ticks)."""
        assert self._landing is not None
        landing.load_state(self._landing, self._body_state)

    def _stance_force_numpy(self, force, plan_row, shift) -> None:
        """The numpy oracle of :func:`hexapod_env.compiled.body_layer.stance_force_tick`."""
        loop = self._force_loop
        assert loop is not None and self.body is not None
        state = self._body_state
        load = plan_row[:, layout.PL_LOAD].copy()
        carrying = (plan_row[:, layout.PL_STANCE] > 0.5) & (load > 0.0)
        if self.body.landing is not None:
            carrying &= state[layout.BODY_STATE.slice("landed")] > 0.5
            ramp = self.body.landing.load_ramp
            if ramp > 0.0:
                load *= np.minimum(state[layout.BODY_STATE.slice("since")] / ramp, 1.0)
        loop.offset = state[layout.BODY_STATE.slice("force_offset")].copy()
        shift += loop.update(carrying, force, load)
        state[layout.BODY_STATE.slice("force_offset")] = loop.offset

    def _velocity_feedback_numpy(self, q, qd, force, plan_row, out_row) -> None:
        """The numpy oracle of :func:`hexapod_env.compiled.body_layer.velocity_feedback_tick`:
        ``out_row`` is ``plan_row`` with the velocity feedback's offsets (x, y) and rates."""
        loop = self._feedback
        assert loop is not None
        velocity_feedback.load_state(loop, self._body_state)
        flip = np.array([1.0, -1.0])
        jac = jacobian(q, self.controller.params)  # (6, 3, 3), paper frame
        foot_vel = np.einsum("lij,lj->li", jac, qd)[:, :2] * flip
        pos = plan_row[:, layout.PL_POS : layout.PL_POS + 2]
        vel = plan_row[:, layout.PL_VEL : layout.PL_VEL + 2]
        offset, rate = loop.update(
            plan_row[:, layout.PL_STANCE] > 0.5,
            plan_row[:, layout.PL_CYCLE],
            force,
            pos,
            vel,
            foot_vel,
        )
        out_row[:] = plan_row
        out_row[:, layout.PL_POS : layout.PL_POS + 2] += offset
        out_row[:, layout.PL_VEL : layout.PL_VEL + 2] += rate
        velocity_feedback.store_state(loop, self._body_state)

    def _corrected_plan_row(self, plan_row: np.ndarray) -> np.ndarray:
        """``plan_row`` with the velocity feedback's current offsets on x and y (the plan row
        itself without velocity feedback): what a preview between steps reads."""
        if self._feedback is None:
            return plan_row
        row = plan_row.copy()
        offset = self._body_state[layout.BODY_STATE.slice("vf_offset")].reshape(N_LEGS, 2)
        row[:, layout.PL_POS : layout.PL_POS + 2] += offset
        return row

    def _landing_update_numpy(self, q, force, gap, plan_row, shift) -> None:
        """The numpy oracle of :func:`hexapod_env.compiled.body_layer.landing_update`."""
        self._load_landing()
        assert self._landing is not None
        foot_z = forward_kinematics(q, self.controller.params)[:, 2]
        self._landing.update(
            plan_row[:, layout.PL_STANCE] > 0.5,
            plan_row[:, layout.PL_CYCLE],
            foot_z,
            force,
            gap,
            shift,
        )
        self._store_landing()

    def _landing_row_numpy(self, plan_row: np.ndarray, shift: np.ndarray, row: np.ndarray) -> None:
        """The numpy oracle of :func:`hexapod_env.compiled.body_layer.landing_row` on the row
        :meth:`_body_row_numpy` wrote."""
        self._load_landing()
        land = self._landing
        assert land is not None
        stance = plan_row[:, layout.PL_STANCE] > 0.5
        hip_z = self._hips[:, 2]
        z, vz, az = land.z_rows(
            stance,
            plan_row[:, layout.PL_CYCLE],
            hip_z - plan_row[:, layout.PL_POS + 2],
            -plan_row[:, layout.PL_VEL + 2],
            -plan_row[:, layout.PL_ACC + 2],
        )
        params = self.controller.params
        pos = row[:, layout.R_POS : layout.R_POS + 3].copy()
        pos[:, 2] = z + shift
        reach = REACH_SHARE * (params.l2 + params.l3)
        deepest = params.l1 + np.sqrt(np.maximum(reach**2 - pos[:, 0] ** 2 - pos[:, 1] ** 2, 0.0))
        clip = pos[:, 2] > deepest
        pos[:, 2] = np.where(clip, deepest, pos[:, 2])
        flip = np.array([1.0, -1.0, -1.0])
        vel = plan_row[:, layout.PL_VEL : layout.PL_VEL + 3] * flip
        acc = plan_row[:, layout.PL_ACC : layout.PL_ACC + 3] * flip
        vel[:, 2] = np.where(clip, 0.0, vz)
        acc[:, 2] = np.where(clip, 0.0, az)
        q, qd, qdd = joint_space_reference(pos, vel, acc, params)
        row[:, layout.R_POS : layout.R_POS + 3] = pos
        row[:, layout.R_Q : layout.R_Q + 3] = q
        row[:, layout.R_QD : layout.R_QD + 3] = qd
        row[:, layout.R_QDD : layout.R_QDD + 3] = qdd
        row[:, layout.R_LOAD] = land.loads(stance, plan_row[:, layout.PL_LOAD])

    def _body_estimates(self, q: np.ndarray, stance: np.ndarray):
        """(height, roll, pitch, roll rate, pitch rate) from the joint readings and the IMU;
        ``stance`` (6,): the legs planned in stance."""
        sd = self.data.sensordata
        quat = int(self._body_cfg[layout.BC_QUAT])
        gyro = int(self._body_cfg[layout.BC_GYRO])
        roll, pitch, _ = attitude_from_quaternion(sd[quat : quat + 4])
        height = body_height_from_feet(
            forward_kinematics(q, self.controller.params),
            stance,
            roll,
            pitch,
            self._hips,
            self.controller.params.foot_radius,
        )
        return height, roll, pitch, sd[gyro], sd[gyro + 1]

    def _body_row_numpy(self, plan_row: np.ndarray, shift: np.ndarray, row: np.ndarray) -> None:
        """The numpy oracle of :func:`hexapod_env.compiled.body_layer.body_row`: the reference
        ``row`` (6, REF_SIZE) from the packed ``plan_row`` (6, PLAN_SIZE) and the posture
        ``shift`` (6,), with the analytic IK of :mod:`hexapod_env.kinematics`."""
        flip = np.array([1.0, -1.0, -1.0])
        pos = (plan_row[:, layout.PL_POS : layout.PL_POS + 3] - self._hips) * flip
        pos[:, 2] += shift
        vel = plan_row[:, layout.PL_VEL : layout.PL_VEL + 3] * flip
        acc = plan_row[:, layout.PL_ACC : layout.PL_ACC + 3] * flip
        q, qd, qdd = joint_space_reference(pos, vel, acc, self.controller.params)
        row[:, layout.R_POS : layout.R_POS + 3] = pos
        row[:, layout.R_Q : layout.R_Q + 3] = q
        row[:, layout.R_QD : layout.R_QD + 3] = qd
        row[:, layout.R_QDD : layout.R_QDD + 3] = qdd
        row[:, layout.R_PHASE] = np.where(
            plan_row[:, layout.PL_STANCE] > 0.5, float(Phase.SUPPORT), float(Phase.SWING)
        )
        row[:, layout.R_CYCLE] = plan_row[:, layout.PL_CYCLE]
        row[:, layout.R_LOAD] = plan_row[:, layout.PL_LOAD]
        row[:, layout.R_SHIFT] = shift

    def _posture_tick_numpy(self, q: np.ndarray, plan_row: np.ndarray, shift: np.ndarray) -> None:
        """The numpy oracle of :func:`hexapod_env.compiled.body_layer.posture_tick`: the
        estimates from the joint readings ``q`` of the legs ``plan_row`` plans in stance and the
        IMU, the :class:`~hexapod_env.posture.PostureController` update into ``shift`` (6,) and
        the body state."""
        stance = plan_row[:, layout.PL_STANCE] > 0.5
        height, roll, pitch, roll_rate, pitch_rate = self._body_estimates(q, stance)
        shift[:] = self._posture.update(self.dt, height, roll, pitch, roll_rate, pitch_rate)
        state = self._body_state
        state[layout.BODY_STATE.slice("integral")] = self._posture.integral
        state[layout.BS_HEIGHT], state[layout.BS_ROLL], state[layout.BS_PITCH] = height, roll, pitch

    def body_readout(self) -> dict:
        """The body layer at the last tick run (after a reset: the initial state, no shift).

        ``height``: the torso height estimate from the planned stance feet, m (NaN when none);
        ``roll``, ``pitch``: from the IMU, rad; ``shift`` (6,): the posture shift along each
        leg's paper z, m; ``load`` (6,): the planned vertical foot forces, N; ``command`` (3,):
        the planned body velocity (vx, vy, yaw rate). Raises RuntimeError without a body layer
        or before the first reset.
        """
        height, shift, load = self.posture_readout()
        assert self.plan is not None  # posture_readout raised before the first reset
        last = max(self.tick - 1, 0)
        state = self._body_state
        return {
            "height": height,
            "roll": float(state[layout.BS_ROLL]),
            "pitch": float(state[layout.BS_PITCH]),
            "shift": shift,
            "load": load,
            "command": self.plan.command[min(last, self.plan.n_ticks - 1)].copy(),
        }

    def posture_readout(self) -> tuple[float, np.ndarray, np.ndarray]:
        """(``height``, ``shift``, ``load``) of :meth:`body_readout` alone (what an env's step
        reports, without the rest of the readout)."""
        if self.body is None or self.plan is None:
            raise RuntimeError("body_readout needs a body layer and a reset with a BodyPlan")
        table = self.table
        row = table[min(max(self.tick - 1, 0), table.shape[0] - 1)]
        return (
            float(self._body_state[layout.BS_HEIGHT]),
            row[:, layout.R_SHIFT].copy(),
            row[:, layout.R_LOAD].copy(),
        )

    @property
    def n_ticks(self) -> int:
        """Ticks in the reference table (the gait's duration / dt + 1)."""
        return self.table.shape[0]

    @property
    def time(self) -> float:
        return self.tick * self.dt

    def rail_load(self, ticks: np.ndarray) -> np.ndarray:
        """The vertical force (N) the rail hands to the leg at ``ticks``: its share of the
        carried weight (0 without a rail, in swing and homing)."""
        if self._rail_cfg[layout.RAIL_ENABLED] < 0.5:
            return np.zeros(len(ticks))
        share = self.rail_schedule[np.minimum(ticks, len(self.rail_schedule) - 1)]
        weight = self._rail_cfg[layout.RAIL_MASS] * self.controller.config[layout.C_G]
        return share[:, layout.SCHED_SHARE] * weight

    def reference_row(self, tick: int | None = None) -> np.ndarray:
        """Reference (n_legs, REF_SIZE) at ``tick`` (default: the current one)."""
        tick = self.tick if tick is None else tick
        return self.table[min(tick, self.n_ticks - 1)]

    def joint_readings(self) -> tuple[np.ndarray, np.ndarray]:
        """Joint angles and speeds (n_legs, 3), rad and rad/s, as the controller will read them
        at the next tick: the state now, quantised to the encoder resolution, or with a sensor
        latency of L ticks the reading taken L ticks before that tick (the first reading
        until one is that old). With the ideal chain: the true state now."""
        d = self.data
        latency = int(self.signal_chain["sensor_latency_ticks"])
        source = max(self.tick - latency, 0)
        if source < self.tick:  # a reading the latency line already holds
            old = self._sensor_buffer[source % len(self._sensor_buffer)]
            return old[:, layout.READING.slice("q")].copy(), old[
                :, layout.READING.slice("qd")
            ].copy()
        q, qd = d.qpos[self.qpos_adr], d.qvel[self.dof_adr]
        resolution = self.signal_chain["encoder_resolution"]
        if resolution > 0.0:
            q = resolution * np.floor(q / resolution + 0.5)
        return q, qd

    # --- stepping --------------------------------------------------------------------------------
    def advance(
        self,
        n_ticks: int,
        noise: np.ndarray,
        mode: int = MODE_DECIDE,
        blend: np.ndarray | None = None,
        command: np.ndarray | None = None,
        gain_scale: np.ndarray | None = None,
        *,
        gains: np.ndarray | None = None,
        observation: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None,
    ) -> tuple[int, str, np.ndarray]:
        """Run ``n_ticks`` ticks; returns (ticks run, status text, log (ticks, n_legs, LOG_SIZE)).

        ``noise``: standard-normal samples (n_ticks, n_legs, 2) for (force, proximity). The
        command arguments are held over the ticks (see :meth:`HybridController.tick`).
        ``gains``: the controller's effective gains (:meth:`HybridController.effective_gains`)
        when the caller already has them (then ``gain_scale`` must be None), e.g. an env whose
        action did not change. ``observation``: (low, high, out) to have the loop write the
        envs' per-leg observation after its last tick into ``out`` (n_legs,
        ``layout.OBSERVATION_SIZE``) float32, C-contiguous
        (:func:`hexapod_env.compiled.observation.step_observation`: what
        :func:`~hexapod_env.compiled.observation.leg_observation` gives from
        :meth:`joint_readings`, the last log row and :attr:`table`'s row of the last tick; not
        written when no tick ran). :attr:`accumulated` then holds the summed foot error (m) and
        motor work (J) per leg.
        """
        n = self.n_legs
        blend = self._zero_blend if blend is None else np.ascontiguousarray(blend, dtype=float)
        command = self._zero_command if command is None else np.ascontiguousarray(command, float)
        if gains is None:
            gains = self.controller.effective_gains(gain_scale, check=self._check_inputs)
        elif gain_scale is not None:
            raise ValueError("give gain_scale or gains, not both")
        log = np.zeros((n_ticks, n, layout.LOG_SIZE))
        self.accumulated = np.zeros((n, layout.ACC_SIZE))
        arguments = self.loop_arguments(
            n_ticks, noise, mode, blend, command, gains, log, self.accumulated, observation
        )
        assert self._data_arrays is not None  # loop_arguments made them
        model_ptr, data_ptr = self._data_arrays[1:3]
        if self.backend == "numba":
            ticks, status = world_loop.simulate(self._step_address, model_ptr, data_ptr, *arguments)
        else:
            ticks, status = self._python_loop()(self._python_step, 0, 0, *arguments)
        self.tick += ticks
        if ticks:
            self.preview_next_row()
        return ticks, _STATUS_TEXT[status], log[:ticks]

    def loop_arguments(
        self, n_ticks, noise, mode, blend, command, gains, log, accumulated, observation
    ) -> tuple:
        """The arguments of :func:`hexapod_env.compiled.world_loop.simulate` after its
        (``step_fn``, ``model_ptr``, ``data_ptr``), for ``n_ticks`` ticks from :attr:`tick`
        (what :meth:`advance` calls it with; the whole-episode loop of
        :mod:`hexapod_env.fixed_episode` passes its per-step arrays in place of ``noise``,
        ``log``, ``accumulated`` and the observation's ``out``)."""
        d = self.data
        arrays = self._data_arrays
        if arrays is None or arrays[0] is not d:
            arrays = self._data_arrays = _data_arrays(self.model, d)
        _, _, _, qpos, qvel, sensordata, ctrl, site_xmat, site_xpos, warnings = arrays
        controller = self.controller
        return (
            n_ticks,
            self.tick,
            controller.config,
            gains,
            controller.state,
            qpos,
            qvel,
            sensordata,
            ctrl,
            site_xmat,
            site_xpos,
            warnings,
            self.qpos_adr,
            self.dof_adr,
            self.act_adr,
            self.force_adr,
            self.range_adr,
            self.prox_site,
            self._sensor_cfg,
            noise,
            self.table,
            mode,
            blend,
            command,
            self._rail_cfg,
            self.rail_schedule,
            log,
            accumulated,
            self._chain,
            self._sensor_buffer,
            self._torque_buffer,
            self._actuator,
            self._body_cfg,
            self._body_state,
            self._plan,
            *(_NO_OBSERVATION if observation is None else observation),
        )

    def preview_next_row(self) -> None:
        """With a body layer, the next tick's reference row (:attr:`tick`, before its tick
        runs): the plan with the current posture shift (what :meth:`advance` leaves after its
        ticks, for readers between steps such as :meth:`reference_row`)."""
        if self.body is None or self.tick >= self.n_ticks:
            return
        shift = self.table[self.tick - 1, :, layout.R_SHIFT].copy()
        plan_row = self._corrected_plan_row(self._plan[min(self.tick, self._plan.shape[0] - 1)])
        row = self.table[self.tick]
        if self.backend == "numba":
            if self._landing is not None:
                landing_row(
                    self.controller.config, self._body_cfg, self._body_state, plan_row, shift, row
                )
            else:
                body_row(self.controller.config, self._body_cfg, plan_row, shift, row)
        else:
            self._body_row_numpy(plan_row, shift, row)
            if self._landing is not None:
                self._landing_row_numpy(plan_row, shift, row)

    def _python_step(self, _model_ptr, _data_ptr) -> None:
        """The Python loop's ``step_fn``: ``mj_step`` through the bindings (the pointers, which
        the compiled loop hands to MuJoCo's C symbol, are unused)."""
        mujoco.mj_step(self.model, self.data)

    def _python_loop(self):
        """The ``"python"`` backend's loop: :func:`hexapod_env.compiled.world_loop.simulate`'s
        own Python (:func:`~hexapod_env.compiled.world_loop.python_simulate`), with the
        controller's tick in the controller's own backend (the numpy reference of the paper's
        equations for ``"python"``) and the numpy body layer (:meth:`_posture_tick_numpy`,
        :meth:`_body_row_numpy`) in place of their compiled twins."""
        ctl = self.controller

        def controller_tick(cfg, gains, state, q, qd, force, gap, ref, mode, blend, cmd, tau, work):
            ctl.tick_arrays(q, qd, force, gap, ref, mode, blend, cmd, gains, tau)

        def posture_tick(cfg, body_cfg, body_state, plan_row, q, sensordata, shift, p):
            self._posture_tick_numpy(q, plan_row, shift)

        def body_row(cfg, body_cfg, plan_row, shift, ref):
            self._body_row_numpy(plan_row, shift, ref)

        def landing_update(cfg, body_cfg, body_state, plan_row, q, force, gap, shift, p):
            self._landing_update_numpy(q, force, gap, plan_row, shift)

        def stance_force_tick(cfg, body_cfg, body_state, plan_row, force, shift):
            self._stance_force_numpy(force, plan_row, shift)

        def velocity_feedback_tick(
            cfg, body_cfg, body_state, plan_row, q, qd, force, out_row, p, jac
        ):
            self._velocity_feedback_numpy(q, qd, force, plan_row, out_row)

        def landing_row(cfg, body_cfg, body_state, plan_row, shift, ref):
            self._body_row_numpy(plan_row, shift, ref)
            self._landing_row_numpy(plan_row, shift, ref)

        return world_loop.python_simulate(
            controller_tick=controller_tick,
            posture_tick=posture_tick,
            body_row=body_row,
            landing_update=landing_update,
            landing_row=landing_row,
            stance_force_tick=stance_force_tick,
            velocity_feedback_tick=velocity_feedback_tick,
        )
