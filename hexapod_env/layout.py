"""Every column layout of the project, defined once, by name.

The compiled layer (:mod:`hexapod_env.compiled`) works on flat float64 arrays for speed; this
module names their columns. Each :class:`Layout` is an ordered table of named fields with a
size and a description; the offsets (``S_KIN_POS``, ``R_PHASE``, ``L_FOOT``, ...) are derived from
the tables, never typed as numbers, and the compiled code, the numpy controller
(:mod:`hexapod_env.controllers.hybrid`), the simulation, the envs and the baselines import them
from here (the old path ``hexapod_env.controllers.kernel`` re-exports them under the same names).

* ``STATE`` (``S_*``): controller state, (n_legs, STATE_SIZE);
* ``REFERENCE`` (``R_*``): reference of one tick, rows of the episode table (n_legs, REF_SIZE);
* ``CONFIG`` (``C_*``): controller constants (leg model, limits, belief profiles, flags);
* ``SENSOR`` (``K_*``): sensor models (:mod:`hexapod_env.sensors`);
* ``RAIL`` (``RAIL_*``) and ``SCHEDULE`` (``SCHED_*``): the rail mount's rest-of-robot support
  and carriage servo, and their per-tick schedule (load share, carriage x and x');
* ``LOG`` (``L_*``): per-tick log, (ticks, n_legs, LOG_SIZE);
* ``CHAIN`` (``X_*``): signal chain (:mod:`hexapod_env.realism`); ``READING`` (``B_*``): one
  sensor reading in the latency ring;
* ``NOISE`` (``N_*``): the pre-drawn standard-normal sensor noise of a tick;
* ``ACCUMULATOR`` (``A_*``): per-call sums for the env's reward;
* ``WORK`` (``W_*``): the compiled tick's scratch vector (a tick allocates nothing);
* ``GAINS`` (``G_*``): rows of the effective gains (``GAIN_NAMES`` is built from it);
* ``OBSERVATION`` (``O_*``): the envs' per-leg observation, with its bounds;
* ``PLAN`` (``PL_*``), ``BODY_CONFIG`` (``BC_*``), ``BODY_STATE`` (``BS_*``): the hexapod's body
  layer in the compiled loop: the packed per-tick body plan
  (:class:`hexapod_env.body_plan.BodyPlan`), its constants (posture gains, IMU addresses, hips)
  and its persistent state.

numba caches the compiled layer's machine code keyed on each source file, and freezes these
offsets into it as constants: :data:`FINGERPRINT` (a hash of every table), part of
:data:`hexapod_env.compiled.cache_guard.FINGERPRINT`, lets the layer notice at import that a
cache was built for other layouts and drop it.
"""

from __future__ import annotations

import builtins
import math
import zlib
from dataclasses import dataclass

__all__ = [
    "ACCUMULATOR",
    "BODY_CONFIG",
    "BODY_STATE",
    "CHAIN",
    "CONFIG",
    "FINGERPRINT",
    "GAINS",
    "LAYOUTS",
    "LOG",
    "NOISE",
    "OBSERVATION",
    "PLAN",
    "RAIL",
    "READING",
    "REFERENCE",
    "SCHEDULE",
    "SENSOR",
    "STATE",
    "WORK",
    "Field",
    "Layout",
]


@dataclass(frozen=True)
class Field:
    """One named field of a layout: ``size`` consecutive columns from ``offset``."""

    name: str
    size: int
    offset: int
    doc: str = ""
    low: float = -math.inf
    high: float = math.inf

    @property
    def slice(self) -> slice:
        return slice(self.offset, self.offset + self.size)


class Layout:
    """An ordered table of named fields; offsets follow from the order and sizes.

    Args:
        name: what the layout describes (for error messages).
        entries: ``(name, size, doc)`` or ``(name, size, doc, low, high)`` tuples, in column
            order.
    """

    def __init__(self, name: str, entries):
        self.name = name
        fields, offset = [], 0
        for entry in entries:
            field_name, size, *rest = entry
            if not (isinstance(size, int) and size >= 1):
                raise ValueError(f"{name}.{field_name}: size must be an int >= 1, got {size!r}")
            fields.append(Field(field_name, size, offset, *rest))
            offset += size
        self.fields = tuple(fields)
        self.size = offset
        self._by_name = {f.name: f for f in fields}
        if len(self._by_name) != len(fields):
            raise ValueError(f"{name}: field names must be unique")

    def __getitem__(self, name: str) -> Field:
        try:
            return self._by_name[name]
        except KeyError:
            raise KeyError(f"{self.name} has no field {name!r}; fields: {self.names}") from None

    def __contains__(self, name: str) -> bool:
        return name in self._by_name

    def __iter__(self):
        return iter(self.fields)

    def __len__(self) -> int:
        return self.size

    def __repr__(self) -> str:
        inside = ", ".join(f"{f.name}[{f.offset}:{f.offset + f.size}]" for f in self.fields)
        return f"Layout({self.name!r}: {inside})"

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(f.name for f in self.fields)

    def offset(self, name: str) -> int:
        """First column of field ``name``."""
        return self[name].offset

    def slice(self, name: str) -> slice:
        """Columns of field ``name``."""
        return self[name].slice

    # builtins.slice: the method above shadows the name in the class body
    def span(self, first: str, last: str) -> builtins.slice:
        """Columns from field ``first`` through field ``last`` (contiguous by construction)."""
        return slice(self[first].offset, self[last].offset + self[last].size)


# --- controller state (per leg) -----------------------------------------------------------------
STATE = Layout(
    "state",
    (
        ("kin_pos", 3, "kinematic law, integral of the IK error (rad s)"),
        ("kin_speed", 3, "kinematic law, integral of the speed error (rad)"),
        ("smc_int", 3, "sliding-mode law, integral of e (rad s)"),
        ("s_prev", 3, "last sliding surface s"),
        ("s_dot", 3, "filtered s'"),
        ("primed", 1, "s_prev valid"),
        ("evidence", 1, "Table 4 decision (Law: 0 kinematic/C, 1 dynamic/D)"),
        ("timer", 1, "contradiction timer (s)"),
        ("offset", 3, "bumpless-transfer offset torque (improved)"),
        ("tau_prev", 3, "torque applied at the last tick"),
        ("blend", 1, "dynamic-law weight applied at the last tick (NaN: none yet / torque mode)"),
        ("switches", 1, "number of switches of the applied law"),
        ("masses", 4, "fused (D, C, D u C, D n C) of the last tick"),
        ("law", 1, "law selected by the decision (after Extenics and the homing override)"),
        ("since", 1, "time since the selected law last changed (s)"),
    ),
)
S_KIN_POS = STATE.offset("kin_pos")
S_KIN_SPEED = STATE.offset("kin_speed")
S_SMC_INT = STATE.offset("smc_int")
S_S_PREV = STATE.offset("s_prev")
S_S_DOT = STATE.offset("s_dot")
S_PRIMED = STATE.offset("primed")
S_EVIDENCE = STATE.offset("evidence")
S_TIMER = STATE.offset("timer")
S_OFFSET = STATE.offset("offset")
S_TAU_PREV = STATE.offset("tau_prev")
S_BLEND = STATE.offset("blend")
S_SWITCHES = STATE.offset("switches")
S_MASSES = STATE.offset("masses")
S_LAW = STATE.offset("law")
S_SINCE = STATE.offset("since")
STATE_SIZE = STATE.size
# what a law that takes over in the paper variant restarts from zero: the columns from S_KIN_POS
# (kinematic law) and from S_SMC_INT (sliding-mode law), contiguous by construction
S_KIN_COLUMNS = STATE.span("kin_pos", "kin_speed").stop - S_KIN_POS
S_SMC_COLUMNS = STATE.span("smc_int", "primed").stop - S_SMC_INT

# --- reference of one tick (per leg) ------------------------------------------------------------
REFERENCE = Layout(
    "reference",
    (
        ("pos", 3, "foot reference, paper frame (m)"),
        ("q", 3, "joint reference (rad)"),
        ("qd", 3, "joint speed reference (rad/s)"),
        ("qdd", 3, "joint acceleration reference (rad/s^2)"),
        ("phase", 1, "Phase (0 homing, 1 swing, 2 support)"),
        ("cycle", 1, "position in the step cycle, [0, 1) (not used by the controller)"),
        ("load", 1, "planned vertical foot force (N): the dynamic law's feed-forward in mode 2"),
        ("shift", 1, "posture shift added to the foot's paper z (m; body layer, else 0)"),
    ),
)
R_POS = REFERENCE.offset("pos")
R_Q = REFERENCE.offset("q")
R_QD = REFERENCE.offset("qd")
R_QDD = REFERENCE.offset("qdd")
R_PHASE = REFERENCE.offset("phase")
R_CYCLE = REFERENCE.offset("cycle")
R_LOAD = REFERENCE.offset("load")
R_SHIFT = REFERENCE.offset("shift")
REF_SIZE = REFERENCE.size

# --- controller constants -----------------------------------------------------------------------
CONFIG = Layout(
    "config",
    (
        ("l1", 1, "link lengths (m)"),
        ("l2", 1, ""),
        ("l3", 1, ""),
        ("r1", 1, "centre-of-mass distances (m)"),
        ("r2", 1, ""),
        ("r3", 1, ""),
        ("m1", 1, "link masses (kg)"),
        ("m2", 1, ""),
        ("m3", 1, ""),
        ("width", 1, "bar cross-section (m)"),
        ("height", 1, ""),
        ("gravity", 1, "m/s^2"),
        ("tau_limit", 3, "motor limits (coxa, femur, tibia), N m"),
        ("dt", 1, "control tick (s)"),
        ("speed_limit", 1, "kinematic law's joint speed limit (rad/s)"),
        ("sdot_filter", 1, "time constant of the s' filter (s)"),
        ("delay", 1, "contradiction delay (s)"),
        ("blend_time", 1, "decay time constant of the bumpless offset (s)"),
        ("improved", 1, "1: the improved variant"),
        ("rule", 1, "0 dsm_classic, 1 pcr5, 2 dempster"),
        ("law_support", 1, "law for support evidence (Extenics)"),
        ("law_swing", 1, "law for swing evidence (Extenics)"),
        ("force", 6, "force profile: threshold, band, contact_above, p_D, p_C, p_U"),
        ("prox", 6, "proximity profile, as force"),
        ("min_dwell", 1, "s: the selected law is held at least this long (0 = off)"),
        ("decay", 1, "per-tick decay factor of the bumpless offset, exp(-dt / blend_time)"),
        ("inertia", 7, "bar moments I_ax1, I_ax2, I_hinge2, I_out2, I_ax3, I_hinge3, I_out3"),
        ("forced_law", 1, "-1: decide; 0 kinematic, 1 dynamic, 2 threshold at every tick"),
        (
            "feed_forward",
            1,
            "load the dynamic law feeds forward as J^T (0, 0, F): 0 none, 1 the measured foot "
            "force, 2 the reference's planned load R_LOAD",
        ),
        (
            "speed_feed_forward",
            1,
            "1: the kinematic law adds the reference's joint speed to its speed reference",
        ),
    ),
)
C_L1, C_L2, C_L3 = (CONFIG.offset(n) for n in ("l1", "l2", "l3"))
C_R1, C_R2, C_R3 = (CONFIG.offset(n) for n in ("r1", "r2", "r3"))
C_M1, C_M2, C_M3 = (CONFIG.offset(n) for n in ("m1", "m2", "m3"))
C_W, C_H, C_G = (CONFIG.offset(n) for n in ("width", "height", "gravity"))
C_TAU_LIMIT = CONFIG.offset("tau_limit")
C_DT = CONFIG.offset("dt")
C_SPEED_LIMIT = CONFIG.offset("speed_limit")
C_SDOT_FILTER = CONFIG.offset("sdot_filter")
C_DELAY = CONFIG.offset("delay")
C_BLEND_TIME = CONFIG.offset("blend_time")
C_IMPROVED = CONFIG.offset("improved")
C_RULE = CONFIG.offset("rule")
C_LAW_SUPPORT = CONFIG.offset("law_support")
C_LAW_SWING = CONFIG.offset("law_swing")
C_FORCE = CONFIG.offset("force")
C_PROX = CONFIG.offset("prox")
C_MIN_DWELL = CONFIG.offset("min_dwell")
C_DECAY = CONFIG.offset("decay")
C_INERTIA = CONFIG.offset("inertia")
C_FORCED_LAW = CONFIG.offset("forced_law")
C_FEED_FORWARD = CONFIG.offset("feed_forward")
C_SPEED_FEED_FORWARD = CONFIG.offset("speed_feed_forward")
CONFIG_SIZE = CONFIG.size
# offsets inside a belief profile (C_FORCE, C_PROX)
P_THRESHOLD, P_BAND, P_ABOVE, P_MASSES = 0, 1, 2, 3

# --- sensor models ------------------------------------------------------------------------------
SENSOR = Layout(
    "sensor",
    (
        ("prox_amplitude", 1, "m, the proximity sensor's sinusoidal error"),
        ("prox_frequency", 1, "Hz"),
        ("prox_phase", 1, "rad"),
        ("prox_noise", 1, "m, white noise std"),
        ("prox_max", 1, "m, range"),
        ("foot_radius", 1, "m"),
        ("force_noise", 1, "N, white noise std"),
        ("force_max", 1, "N, range"),
    ),
)
K_PROX_AMPLITUDE = SENSOR.offset("prox_amplitude")
K_PROX_FREQUENCY = SENSOR.offset("prox_frequency")
K_PROX_PHASE = SENSOR.offset("prox_phase")
K_PROX_NOISE = SENSOR.offset("prox_noise")
K_PROX_MAX = SENSOR.offset("prox_max")
K_FOOT_RADIUS = SENSOR.offset("foot_radius")
K_FORCE_NOISE = SENSOR.offset("force_noise")
K_FORCE_MAX = SENSOR.offset("force_max")
SENSOR_SIZE = SENSOR.size

# --- rail mount ---------------------------------------------------------------------------------
RAIL = Layout(
    "rail",
    (
        ("enabled", 1, "1: a rail mount"),
        ("qpos", 1, "rail joint qpos address"),
        ("dof", 1, "rail joint dof address"),
        ("actuator", 1, "rest-of-robot support actuator id"),
        ("mass", 1, "carried mass (kg)"),
        ("kp", 1, "N/m"),
        ("kd", 1, "N s/m"),
        ("carriage_qpos", 1, "carriage joint qpos address"),
        ("carriage_dof", 1, "carriage joint dof address"),
        ("carriage_actuator", 1, "carriage drive actuator id"),
        ("carriage_kp", 1, "N/m"),
        ("carriage_kd", 1, "N s/m"),
    ),
)
RAIL_ENABLED = RAIL.offset("enabled")
RAIL_QPOS = RAIL.offset("qpos")
RAIL_DOF = RAIL.offset("dof")
RAIL_ACTUATOR = RAIL.offset("actuator")
RAIL_MASS = RAIL.offset("mass")
RAIL_KP = RAIL.offset("kp")
RAIL_KD = RAIL.offset("kd")
RAIL_CARRIAGE_QPOS = RAIL.offset("carriage_qpos")
RAIL_CARRIAGE_DOF = RAIL.offset("carriage_dof")
RAIL_CARRIAGE_ACTUATOR = RAIL.offset("carriage_actuator")
RAIL_CARRIAGE_KP = RAIL.offset("carriage_kp")
RAIL_CARRIAGE_KD = RAIL.offset("carriage_kd")
RAIL_SIZE = RAIL.size
SCHEDULE = Layout(
    "rail schedule",
    (
        ("share", 1, "fraction of the platform's weight the leg carries"),
        ("x", 1, "carriage position (m)"),
        ("xd", 1, "carriage speed (m/s)"),
    ),
)
SCHED_SHARE = SCHEDULE.offset("share")
SCHED_X = SCHEDULE.offset("x")
SCHED_XD = SCHEDULE.offset("xd")
SCHEDULE_SIZE = SCHEDULE.size

# --- per-tick log (per leg) ---------------------------------------------------------------------
LOG = Layout(
    "log",
    (
        ("foot", 3, "foot position (true joints, the plant's lengths), paper frame (m)"),
        ("tau", 3, "applied torque, after the actuator's dead time and lag (N m)"),
        ("force", 1, "measured foot force the controller saw (N)"),
        ("gap", 1, "measured foot-ground gap the controller saw (m)"),
        ("law", 1, "law selected by the decision"),
        ("blend", 1, "dynamic-law weight applied"),
        ("masses", 4, "fused (D, C, D u C, D n C)"),
        ("power", 1, "mechanical power sum(tau * q') (W)"),
        ("q", 3, "joint angles the controller saw (after quantisation and latency), rad"),
        ("contact", 1, "true contact force on the foot's touch sensor, no sensor model (N)"),
        ("ground", 3, "the foot's centre in the world frame (m)"),
    ),
)
L_FOOT = LOG.offset("foot")
L_TAU = LOG.offset("tau")
L_FORCE = LOG.offset("force")
L_GAP = LOG.offset("gap")
L_LAW = LOG.offset("law")
L_BLEND = LOG.offset("blend")
L_MASSES = LOG.offset("masses")
L_POWER = LOG.offset("power")
L_Q = LOG.offset("q")
L_CONTACT = LOG.offset("contact")
L_GROUND = LOG.offset("ground")
LOG_SIZE = LOG.size

# --- signal chain -------------------------------------------------------------------------------
CHAIN = Layout(
    "signal chain",
    (
        ("lag_alpha", 1, "per-tick factor 1 - exp(-dt / T) of the first-order lag (0: none)"),
        ("dead_ticks", 1, "dead time of the commanded torque, ticks"),
        ("sensor_ticks", 1, "latency of the joint, force and proximity readings, ticks"),
        ("resolution", 1, "encoder resolution of the joint angles, rad (0: exact)"),
        ("plant", 3, "the plant's link lengths l1, l2, l3 (the logged foot position), m"),
    ),
)
X_LAG_ALPHA = CHAIN.offset("lag_alpha")
X_DEAD_TICKS = CHAIN.offset("dead_ticks")
X_SENSOR_TICKS = CHAIN.offset("sensor_ticks")
X_RESOLUTION = CHAIN.offset("resolution")
X_PLANT = CHAIN.offset("plant")
REALISM_SIZE = CHAIN.size
READING = Layout(
    "sensor reading",
    (
        ("q", 3, "joint angles (quantised), rad"),
        ("qd", 3, "joint speeds, rad/s"),
        ("force", 1, "measured foot force, N"),
        ("gap", 1, "measured foot-ground gap, m"),
    ),
)
B_Q = READING.offset("q")
B_QD = READING.offset("qd")
B_FORCE = READING.offset("force")
B_GAP = READING.offset("gap")
READING_SIZE = READING.size

# --- pre-drawn sensor noise (per tick and leg): standard-normal samples ---------------------------
NOISE = Layout(
    "noise",
    (
        ("force", 1, "of the force sensor's white noise"),
        ("proximity", 1, "of the proximity sensor's white noise"),
    ),
)
N_FORCE = NOISE.offset("force")
N_PROXIMITY = NOISE.offset("proximity")
NOISE_SIZE = NOISE.size

# --- per-call accumulators (per leg) ------------------------------------------------------------
ACCUMULATOR = Layout(
    "accumulator",
    (
        ("error", 1, "sum over ticks of |foot reference - foot| (m)"),
        ("work", 1, "sum over ticks of |power| dt (J)"),
    ),
)
A_ERROR = ACCUMULATOR.offset("error")
A_WORK = ACCUMULATOR.offset("work")
ACC_SIZE = ACCUMULATOR.size

# --- the compiled tick's scratch vector ---------------------------------------------------------
WORK = Layout(
    "work",
    (
        ("m1", 3, "force belief"),
        ("m2", 3, "proximity belief"),
        ("fused", 4, "fused masses"),
        ("tau_kin", 3, "kinematic law's torque"),
        ("tau_dyn", 3, "dynamic law's torque"),
        ("p", 3, "foot position"),
        ("jac", 9, "Jacobian"),
        ("jt", 3, "J^T de"),
        ("e", 3, "sliding-mode error"),
        ("edot", 3, ""),
        ("s", 3, "sliding surface"),
        ("qr_dot", 3, ""),
        ("qr_ddot", 3, ""),
        ("fhat", 3, "model terms"),
    ),
)
W_M1, W_M2, W_FUSED = WORK.offset("m1"), WORK.offset("m2"), WORK.offset("fused")
W_TAU_KIN, W_TAU_DYN = WORK.offset("tau_kin"), WORK.offset("tau_dyn")
W_P, W_JAC, W_JT = WORK.offset("p"), WORK.offset("jac"), WORK.offset("jt")
W_E, W_EDOT, W_S = WORK.offset("e"), WORK.offset("edot"), WORK.offset("s")
W_QR_DOT, W_QR_DDOT, W_FHAT = WORK.offset("qr_dot"), WORK.offset("qr_ddot"), WORK.offset("fhat")
WORK_SIZE = WORK.size

# --- gain rows (the order hexapod_env.controllers.gains.GAIN_NAMES is built from) ---------------
GAINS = Layout(
    "gains",
    (
        ("position_kp", 1, "kinematic law, position loop P"),
        ("position_ki", 1, "kinematic law, position loop I"),
        ("speed_kp", 1, "kinematic law, speed loop P"),
        ("speed_ki", 1, "kinematic law, speed loop I"),
        ("lambda1", 1, "sliding surface, e"),
        ("lambda2", 1, "sliding surface, integral of e"),
        ("kv", 1, "sliding-mode law, s feedback"),
        ("k_switch", 1, "sliding-mode law, switching gain"),
        ("phi", 1, "sliding-mode law, boundary layer"),
    ),
)
G_POS_KP, G_POS_KI = GAINS.offset("position_kp"), GAINS.offset("position_ki")
G_SPEED_KP, G_SPEED_KI = GAINS.offset("speed_kp"), GAINS.offset("speed_ki")
G_LAMBDA1, G_LAMBDA2 = GAINS.offset("lambda1"), GAINS.offset("lambda2")
G_KV, G_KSW, G_PHI = GAINS.offset("kv"), GAINS.offset("k_switch"), GAINS.offset("phi")

# --- the envs' per-leg observation: (name, size, doc, low, high); values clipped to [low, high] -
OBSERVATION = Layout(
    "observation",
    (
        ("joint_angles", 3, "rad (the joint ranges lie inside)", -math.pi, math.pi),
        ("joint_speeds", 3, "rad/s", -100.0, 100.0),
        ("foot_reference_xz", 2, "m, paper frame", -2.0, 2.0),
        ("foot_error", 3, "m (the leg reaches 1.3 m)", -3.0, 3.0),
        ("reference_phase_sin_cos", 2, "sin, cos of the step-cycle phase", -1.0, 1.0),
        ("foot_force", 1, "N, the sensor's range", -2000.0, 2000.0),
        ("foot_proximity", 1, "m, gap (range 2 m plus errors)", -0.5, 2.5),
        ("dsmt_masses", 4, "fused DSmT masses", 0.0, 1.0),
        ("decided_law", 1, "0 kinematic, 1 dynamic", 0.0, 1.0),
        ("applied_law", 1, "applied dynamic-law weight", 0.0, 1.0),
    ),
)
O_Q = OBSERVATION.offset("joint_angles")
O_QD = OBSERVATION.offset("joint_speeds")
O_REFERENCE = OBSERVATION.offset("foot_reference_xz")
O_ERROR = OBSERVATION.offset("foot_error")
O_PHASE = OBSERVATION.offset("reference_phase_sin_cos")
O_FORCE = OBSERVATION.offset("foot_force")
O_GAP = OBSERVATION.offset("foot_proximity")
O_MASSES = OBSERVATION.offset("dsmt_masses")
O_DECIDED = OBSERVATION.offset("decided_law")
O_APPLIED = OBSERVATION.offset("applied_law")
OBSERVATION_SIZE = OBSERVATION.size

# --- the hexapod's body layer in the compiled loop (hexapod_env.compiled.body_layer) -------------
PLAN = Layout(
    "body plan",
    (
        ("pos", 3, "planned foot position, body frame (m)"),
        ("vel", 3, "planned foot velocity, body frame (m/s)"),
        ("acc", 3, "planned foot acceleration, body frame (m/s^2)"),
        ("stance", 1, "1: the foot is planned on the ground"),
        ("cycle", 1, "cycle phase, [0, 1), 0 at lift-off"),
        ("load", 1, "planned vertical foot force (N)"),
    ),
)
PL_POS = PLAN.offset("pos")
PL_VEL = PLAN.offset("vel")
PL_ACC = PLAN.offset("acc")
PL_STANCE = PLAN.offset("stance")
PL_CYCLE = PLAN.offset("cycle")
PL_LOAD = PLAN.offset("load")
PLAN_SIZE = PLAN.size
BODY_CONFIG = Layout(
    "body config",
    (
        ("enabled", 1, "1: the body layer computes each tick's reference row (0: the leg's table)"),
        ("quat_adr", 1, "sensordata address of the IMU's framequat (w, x, y, z)"),
        ("gyro_adr", 1, "sensordata address of the IMU's gyro (rad/s, body frame)"),
        ("nominal_height", 1, "target torso height above the support (m)"),
        ("kp_height", 1, "posture gains (hexapod_env.posture.PostureParams)"),
        ("ki_height", 1, "1/s"),
        ("kp_pitch", 1, ""),
        ("ki_pitch", 1, "1/s"),
        ("kd_pitch", 1, "s"),
        ("kp_roll", 1, ""),
        ("ki_roll", 1, "1/s"),
        ("kd_roll", 1, "s"),
        ("max_shift", 1, "m, clip of the posture shift"),
        ("foot_radius", 1, "m, the height estimate's sole offset"),
        ("hips", 18, "hip (joint 1) positions in the body frame, 6 x 3 (m)"),
        ("landing", 1, "1: swing feet land on the sensed ground (hexapod_env.landing)"),
        ("land_force", 1, "N, the measured foot force that lands a foot"),
        ("land_from", 1, "swing fraction from which a contact lands the foot early"),
        ("search_speed", 1, "m/s, the extension of a foot not landed at its planned touchdown"),
        ("search_depth", 1, "m, the deepest extension below the expected ground"),
        ("proximity_from", 1, "swing fraction from which the proximity reading is taken"),
        ("proximity_alpha", 1, "per-tick weight of the proximity ground estimate's filter"),
        ("proximity_range", 1, "m, the largest proximity reading taken as ground"),
        ("foot_depth", 1, "m, paper-frame z of the planned ground"),
        ("swing_fraction", 1, "1 - duty: the swing's share of the gait cycle"),
        ("swing_time", 1, "s, the swing's duration"),
        ("swing_freeze", 1, "swing fraction from which the ground estimate is frozen"),
        ("approach_lead", 1, "m, how far a landing reference leads the foot near the ground"),
        ("approach_gap", 1, "m, the proximity reading below which a foot approaches"),
        ("hand_over", 1, "1: the planned loads go to the landed feet"),
        ("press_depth", 1, "m, how far below its first touch a landed foot is held"),
        ("load_ramp", 1, "s, the time a landed foot's planned load takes to come in"),
        ("force_loop", 1, "1: the stance force loop runs (hexapod_env.stance_force)"),
        ("force_gain", 1, "m/(N s), the stance force loop's z rate per newton of load error"),
        ("force_limit", 1, "m, the stance force loop's largest offset"),
        ("force_decay", 1, "per-tick decay of the offset of a foot that does not carry"),
        ("velocity_feedback", 1, "1: the walk tracks its twist (hexapod_env.velocity_feedback)"),
        ("vf_gain", 1, "1/s, the velocity feedback's correction rate per unit of twist error"),
        ("vf_limit_linear", 1, "m/s, the largest correction of vx and of vy"),
        ("vf_limit_yaw", 1, "rad/s, the largest correction of the yaw rate"),
        ("vf_offset_limit", 1, "m, the largest offset of a support foot from its plan"),
        ("vf_contact_force", 1, "N, the force reading from which a support foot counts"),
        ("vf_decay", 1, "per-tick decay of the correction while the plan stands still"),
    ),
)
BC_ENABLED = BODY_CONFIG.offset("enabled")
BC_QUAT = BODY_CONFIG.offset("quat_adr")
BC_GYRO = BODY_CONFIG.offset("gyro_adr")
BC_NOMINAL_HEIGHT = BODY_CONFIG.offset("nominal_height")
BC_KP_HEIGHT = BODY_CONFIG.offset("kp_height")
BC_KI_HEIGHT = BODY_CONFIG.offset("ki_height")
BC_KP_PITCH = BODY_CONFIG.offset("kp_pitch")
BC_KI_PITCH = BODY_CONFIG.offset("ki_pitch")
BC_KD_PITCH = BODY_CONFIG.offset("kd_pitch")
BC_KP_ROLL = BODY_CONFIG.offset("kp_roll")
BC_KI_ROLL = BODY_CONFIG.offset("ki_roll")
BC_KD_ROLL = BODY_CONFIG.offset("kd_roll")
BC_MAX_SHIFT = BODY_CONFIG.offset("max_shift")
BC_FOOT_RADIUS = BODY_CONFIG.offset("foot_radius")
BC_HIPS = BODY_CONFIG.offset("hips")
BC_LANDING = BODY_CONFIG.offset("landing")
BC_LAND_FORCE = BODY_CONFIG.offset("land_force")
BC_LAND_FROM = BODY_CONFIG.offset("land_from")
BC_SEARCH_SPEED = BODY_CONFIG.offset("search_speed")
BC_SEARCH_DEPTH = BODY_CONFIG.offset("search_depth")
BC_PROXIMITY_FROM = BODY_CONFIG.offset("proximity_from")
BC_PROXIMITY_ALPHA = BODY_CONFIG.offset("proximity_alpha")
BC_PROXIMITY_RANGE = BODY_CONFIG.offset("proximity_range")
BC_FOOT_DEPTH = BODY_CONFIG.offset("foot_depth")
BC_SWING_FRACTION = BODY_CONFIG.offset("swing_fraction")
BC_SWING_TIME = BODY_CONFIG.offset("swing_time")
BC_SWING_FREEZE = BODY_CONFIG.offset("swing_freeze")
BC_APPROACH_LEAD = BODY_CONFIG.offset("approach_lead")
BC_APPROACH_GAP = BODY_CONFIG.offset("approach_gap")
BC_HAND_OVER = BODY_CONFIG.offset("hand_over")
BC_PRESS_DEPTH = BODY_CONFIG.offset("press_depth")
BC_LOAD_RAMP = BODY_CONFIG.offset("load_ramp")
BC_FORCE_LOOP = BODY_CONFIG.offset("force_loop")
BC_FORCE_GAIN = BODY_CONFIG.offset("force_gain")
BC_FORCE_LIMIT = BODY_CONFIG.offset("force_limit")
BC_FORCE_DECAY = BODY_CONFIG.offset("force_decay")
BC_VELOCITY_FEEDBACK = BODY_CONFIG.offset("velocity_feedback")
BC_VF_GAIN = BODY_CONFIG.offset("vf_gain")
BC_VF_LIMIT_LINEAR = BODY_CONFIG.offset("vf_limit_linear")
BC_VF_LIMIT_YAW = BODY_CONFIG.offset("vf_limit_yaw")
BC_VF_OFFSET_LIMIT = BODY_CONFIG.offset("vf_offset_limit")
BC_VF_CONTACT_FORCE = BODY_CONFIG.offset("vf_contact_force")
BC_VF_DECAY = BODY_CONFIG.offset("vf_decay")
BODY_CONFIG_SIZE = BODY_CONFIG.size
BODY_STATE = Layout(
    "body state",
    (
        ("integral", 3, "posture integrators (height m s, roll rad s, pitch rad s)"),
        ("height", 1, "torso height estimate from the stance feet (m; NaN: no stance leg)"),
        ("roll", 1, "IMU roll (rad)"),
        ("pitch", 1, "IMU pitch (rad)"),
        ("landed", 6, "per leg, 1: the foot has sensed the ground since its planned touchdown"),
        ("ground", 6, "per leg, paper z of the sensed ground less the posture shift (m)"),
        ("lift", 6, "per leg, the ground's offset from the plan at lift-off (m)"),
        ("target", 6, "per leg, the expected ground's offset from the plan at touchdown (m)"),
        ("search", 6, "per leg, the offset of a foot still searching for the ground (m)"),
        ("was_stance", 6, "per leg, 1: planned in stance at the tick before"),
        ("cap", 6, "per leg, the deepest paper z less the shift an approaching foot is sent to"),
        ("since", 6, "per leg, s since the foot landed"),
        ("force_offset", 6, "per leg, the stance force loop's paper-z offset (m)"),
        ("vf_correction", 3, "the velocity feedback's twist correction (m/s, m/s, rad/s)"),
        ("vf_offset", 12, "per leg, the support foot's (x, y) offset from its plan (m)"),
        ("vf_lift", 12, "per leg, the (x, y) offset at its last support tick (m)"),
    ),
)
BS_INTEGRAL = BODY_STATE.offset("integral")
BS_HEIGHT = BODY_STATE.offset("height")
BS_ROLL = BODY_STATE.offset("roll")
BS_PITCH = BODY_STATE.offset("pitch")
BS_LANDED = BODY_STATE.offset("landed")
BS_GROUND = BODY_STATE.offset("ground")
BS_LIFT = BODY_STATE.offset("lift")
BS_TARGET = BODY_STATE.offset("target")
BS_SEARCH = BODY_STATE.offset("search")
BS_WAS_STANCE = BODY_STATE.offset("was_stance")
BS_CAP = BODY_STATE.offset("cap")
BS_SINCE = BODY_STATE.offset("since")
BS_FORCE_OFFSET = BODY_STATE.offset("force_offset")
BS_VF_CORRECTION = BODY_STATE.offset("vf_correction")
BS_VF_OFFSET = BODY_STATE.offset("vf_offset")
BS_VF_LIFT = BODY_STATE.offset("vf_lift")
BODY_STATE_SIZE = BODY_STATE.size

LAYOUTS = (
    STATE,
    REFERENCE,
    CONFIG,
    SENSOR,
    RAIL,
    SCHEDULE,
    LOG,
    CHAIN,
    READING,
    NOISE,
    ACCUMULATOR,
    WORK,
    GAINS,
    OBSERVATION,
    PLAN,
    BODY_CONFIG,
    BODY_STATE,
)
FINGERPRINT = zlib.crc32(
    repr([(t.name, [(f.name, f.offset, f.size) for f in t]) for t in LAYOUTS]).encode()
)
