"""Reward and episode end as task objects the envs compose (``env.task``).

A :class:`Task` turns what happened in an agent step into named reward terms (each one an
``info["reward_*"]`` key, summed in :attr:`Task.TERMS` order, all <= 0) and says when the
episode terminates (with the termination penalty: the steps left at
:attr:`Task.step_termination_penalty`) or truncates (the end of the reference). It declares its
own settings (:attr:`Task.SETTINGS`, weights and thresholds: :mod:`hexapod_env.settings`), which
the env places in its signature, and reads the step through the env's readouts
(``env.sim.accumulated``, the torso's readouts, ...). A new robot that tracks foot references
reuses :class:`TrackingTask`; a new walking robot :class:`WalkingTask`; a new task is a subclass
with its terms, one method each, and its settings.

- :class:`TrackingTask` (HexapodLeg-v2, and the legs of Hexapod-v1): foot tracking, contact
  quality (the support force against the load the foot is meant to carry, contact breaks),
  motor energy, law switches; terminates when a foot leaves its reference by
  ``max_tracking_error``. A term whose weight is 0 is left out (of the reward and ``info``):
  ``contact_weight=0`` is the previous versions' reward, key for key.
- :class:`WalkingTask` (Hexapod-v0): the body's velocity, height and attitude on top of the legs'
  terms; terminates when the body falls, on a state no real robot reaches
  (:mod:`hexapod_env.physics_integrity`) and, optionally, on a foot error.
"""

from __future__ import annotations

import math
from typing import ClassVar

import numpy as np

from hexapod_env import layout
from hexapod_env.compiled.contact_term import contact_step
from hexapod_env.physics_integrity import INTEGRITY_SETTINGS, PhysicsIntegrity
from hexapod_env.settings import Flag, Number, Setting, Settings, Span

__all__ = [
    "CONTACT_BREAK_COST",
    "CONTACT_FORCE_N",
    "CONTACT_LOAD_SCALE",
    "HEXAPOD_REWARD_TERMS",
    "MAX_CONTACT_DEVIATION",
    "RELEASE_FORCE_N",
    "REWARD_TERMS",
    "VELOCITY_ERROR_CAP",
    "Task",
    "TrackingTask",
    "WalkingTask",
]

# the tracking task's terms, by name, in the order they are summed (each one is an info key)
REWARD_TERMS = (
    "reward_tracking",
    "reward_contact",
    "reward_energy",
    "reward_switch",
    "reward_termination",
)
HEXAPOD_REWARD_TERMS = (
    "reward_velocity",
    "reward_height",
    "reward_attitude",
    *REWARD_TERMS,  # reward_tracking, reward_contact, reward_energy, reward_switch, ...
)
# joint speed bound of the reward's energy worst case: the observation's speed range (rad/s)
MAX_JOINT_SPEED = layout.OBSERVATION["joint_speeds"].high
VELOCITY_ERROR_CAP = 0.5  # m/s (and rad/s): the velocity error the reward saturates at
_FOOT_ERROR = layout.OBSERVATION.slice("foot_error")
# the contact term (TrackingTask.contact_term): contact with hysteresis (the foot lands above
# CONTACT_FORCE_N and leaves the ground at RELEASE_FORCE_N, as hexapod_env.eval.contact_metrics
# counts it), the force deviation per CONTACT_LOAD_SCALE, each tick's deviation clipped at
# MAX_CONTACT_DEVIATION (a penetrating foot reads 1e4 N for a tick), a break at
# CONTACT_BREAK_COST (as much as CONTACT_BREAK_COST x 100 N of mean deviation over a step)
CONTACT_FORCE_N = 1.0  # N
RELEASE_FORCE_N = 0.0  # N
CONTACT_LOAD_SCALE = 100.0  # N
MAX_CONTACT_DEVIATION = 1000.0  # N
CONTACT_BREAK_COST = 0.1
_HOMING = 0  # hexapod_env.reference.Phase.HOMING: no load is planned while homing


class Task:
    """Reward and episode end of one env (``env``, after its ``arguments`` are checked).

    Subclasses declare :attr:`TERMS` and :attr:`SETTINGS` and implement :meth:`reward_terms`,
    :meth:`healthy` and :attr:`step_termination_penalty`.
    """

    TERMS: tuple[str, ...] = ()  # a class default; leave_out sets an instance's own
    SETTINGS: ClassVar[Settings] = Settings(())

    def __init__(self, env, arguments):
        self.env = env

    def leave_out(self, *terms: str) -> None:
        """Drop ``terms`` (weight 0) from this task's :attr:`TERMS`: not computed, not in the
        reward's sum nor in ``info``."""
        self.TERMS = tuple(t for t in self.TERMS if t not in terms)

    def reset(self) -> None:
        """Start an episode (before the env's reset info)."""

    def reward_terms(self, ticks: int, new_switches: np.ndarray, terminated: bool) -> dict:
        """The last step's terms by name (:attr:`TERMS`), all <= 0."""
        raise NotImplementedError  # pragma: no cover - abstract

    def reward(
        self, ticks: int, new_switches: np.ndarray, terminated: bool = False
    ) -> tuple[float, dict[str, float]]:
        """(reward, reward_info) of the last step, as Gymnasium's MuJoCo envs return them:
        reward_info holds the :attr:`TERMS` by name, reward their sum."""
        terms = self.reward_terms(ticks, new_switches, terminated)
        values = iter(terms.values())
        reward = next(values, 0.0)
        for value in values:  # summed in TERMS order
            reward += value
        return reward, terms

    def healthy(self, obs: np.ndarray) -> bool:
        """Whether the episode may go on after this observation."""
        raise NotImplementedError  # pragma: no cover - abstract

    def terminated(self, obs: np.ndarray) -> bool:
        """A divergence, or an unhealthy state."""
        return self.env._diverged or not self.healthy(obs)

    def truncated(self) -> bool:
        """The end of the reference (not after a divergence: that terminates)."""
        sim = self.env.sim
        return not self.env._diverged and sim.tick >= sim.n_ticks - 1

    @property
    def step_termination_penalty(self) -> float:
        """What each agent step left costs when an episode terminates early (> 0)."""
        raise NotImplementedError  # pragma: no cover - abstract

    def termination_term(self, terminated: bool) -> float:
        """Ending early must never beat doing badly: the steps left cost what staying at the
        termination threshold would have cost."""
        if not terminated:
            return 0.0
        env = self.env
        remaining = max(env.episode_steps - env._elapsed_steps, 0)
        return -remaining * self.step_termination_penalty


# bounds that keep the reward's arithmetic finite whatever the episode does (a weight of 1e307
# made the reward -inf; a threshold of 1e200 overflowed at the first step)
MAX_WEIGHT = 1e6
MAX_TRACKING_ERROR = 10.0  # m, several times any leg's reach


class TrackingTask(Task):
    """Follow the foot references cheaply, carrying the load without chattering: HexapodLeg-v2's
    Rewards (HexapodLeg-v1's without the contact term)."""

    TERMS: tuple[str, ...] = REWARD_TERMS
    SETTINGS = Settings(
        (
            Setting(
                "tracking_weight",
                1.0,
                "weight of the tracking term (per cm of mean foot error)",
                Number(0, False, MAX_WEIGHT),
                group="reward",
            ),
            Setting(
                "contact_weight",
                0.25,
                "weight of the contact term (per 100 N of mean |contact force - intended load|; "
                "a contact break counts as 10 N); 0: no term",
                Number(0, False, MAX_WEIGHT),
                group="reward",
            ),
            Setting(
                "energy_weight",
                0.01,
                "weight of the energy term (per J of motor work)",
                Number(0, False, MAX_WEIGHT),
                group="reward",
            ),
            Setting(
                "switch_weight",
                0.1,
                "weight of the switch term (per law switch)",
                Number(0, False, MAX_WEIGHT),
                group="reward",
            ),
            Setting(
                "max_tracking_error",
                0.5,
                "foot error threshold of the reward and the episode end (Rewards, Episode End)",
                Number(0, True, MAX_TRACKING_ERROR),
                "m",
                "reward",
            ),
        )
    )

    def __init__(self, env, arguments):
        super().__init__(env, arguments)
        self.tracking_weight = arguments.tracking_weight
        self.contact_weight = arguments.contact_weight
        if self.contact_weight == 0.0:
            self.leave_out("reward_contact")
        self._contact_start = self._contact_end = (0, np.zeros(0, dtype=bool))
        self.energy_weight = arguments.energy_weight
        self.switch_weight = arguments.switch_weight
        self.max_tracking_error = arguments.max_tracking_error

    @property
    def step_tracking_penalty(self) -> float:
        """The tracking penalty of one step with the foot at ``max_tracking_error`` (> 0)."""
        return self.tracking_weight * self.max_tracking_error / 0.01

    @property
    def step_termination_penalty(self) -> float:
        """Here the tracking penalty at ``max_tracking_error`` (:attr:`step_tracking_penalty`)."""
        return self.step_tracking_penalty

    def reset(self) -> None:
        # the contact hysteresis's state (tick, per-leg contact) at the start and the end of
        # the last step (a step's terms can be recomputed); no foot on the ground at reset
        self._contact_start = self._contact_end = (0, np.zeros(self.env.n_legs, dtype=bool))

    def contact_term(self, ticks: int) -> float:
        """-`contact_weight` x (the mean over the step's ticks and the legs of |F - L| /
        :data:`CONTACT_LOAD_SCALE` + :data:`CONTACT_BREAK_COST` x contact breaks), from the
        step's per-tick log: F the true contact force (``layout.L_CONTACT``), L the load the foot
        is meant to carry (the reference's ``R_LOAD``: a walking leg's planned share, the rail's
        weight on a rail-mounted leg in support, 0 in swing); homing ticks count 0. Impact peaks
        enter as their force above L, a foot in the air in support as L, a foot on the ground in
        swing as F; a break is a tick where a foot meant to carry (L > :data:`CONTACT_FORCE_N`)
        leaves the ground after it landed (hysteresis: :data:`CONTACT_FORCE_N` /
        :data:`RELEASE_FORCE_N`, over the step boundaries). The ``"numba"`` backend runs the
        compiled twin (:func:`hexapod_env.compiled.contact_term.contact_step`), the ``"python"``
        backend this numpy; they agree to float rounding."""
        env = self.env
        sim = env.sim
        end = sim.tick
        start = end - ticks
        if start != self._contact_start[0]:  # a new step: it starts where the last one ended
            self._contact_start = self._contact_end
        in_contact = self._contact_start[1]
        if getattr(env, "backend", "python") == "numba":
            after = np.empty_like(in_contact)
            total, breaks = contact_step(
                env._last_log,
                sim.table,
                start,
                in_contact,
                CONTACT_FORCE_N,
                RELEASE_FORCE_N,
                MAX_CONTACT_DEVIATION,
                after,
            )
            self._contact_end = (end, after)
            return self._contact_reward(total / (ticks * env.n_legs), breaks)
        deviation_sum, breaks = self._contact_numpy(ticks, start, end, in_contact)
        return self._contact_reward(deviation_sum / (ticks * env.n_legs), breaks)

    def _contact_reward(self, mean_deviation: float, breaks: int) -> float:
        if self.env._diverged or not math.isfinite(mean_deviation):
            mean_deviation = MAX_CONTACT_DEVIATION  # the state is meaningless: the worst case
        return -self.contact_weight * (
            mean_deviation / CONTACT_LOAD_SCALE + CONTACT_BREAK_COST * int(breaks)
        )

    def _contact_numpy(self, ticks: int, start: int, end: int, in_contact: np.ndarray):
        """The numpy oracle of :meth:`contact_term`: (the summed clipped deviation, breaks)."""
        sim = self.env.sim
        log = self.env._last_log
        rows = sim.table[start:end]
        if rows.shape[0] != ticks:  # the last step may run past the table's end
            rows = sim.table[np.minimum(np.arange(start, end), sim.n_ticks - 1)]
        force = log[:, :, layout.L_CONTACT]
        load = rows[:, :, layout.R_LOAD]
        deviation = np.minimum(np.abs(force - load), MAX_CONTACT_DEVIATION)
        deviation[rows[:, :, layout.R_PHASE] == _HOMING] = 0.0
        # contact with hysteresis, carried over from the last step: 1 on, 0 off, -1 as before
        event = np.where(force > CONTACT_FORCE_N, 1, np.where(force <= RELEASE_FORCE_N, 0, -1))
        index = np.where(event >= 0, np.arange(ticks)[:, None], -1)
        last = np.maximum.accumulate(index, axis=0)
        decided = np.take_along_axis(event, np.maximum(last, 0), axis=0) == 1
        contact = np.where(last >= 0, decided, in_contact)
        before = np.concatenate((in_contact[None], contact[:-1]))
        breaks = np.count_nonzero(before & ~contact & (load > CONTACT_FORCE_N))
        self._contact_end = (end, contact[-1].copy())
        return float(np.add.reduce(deviation, axis=None)), int(breaks)

    def energy_bound(self, ticks: int) -> float:
        """Worst-case energy penalty of a step of ``ticks`` ticks: every joint at its torque
        limit and at :data:`MAX_JOINT_SPEED` (> 0 unless weight 0)."""
        env = self.env
        power = env._torque_limit_sum * MAX_JOINT_SPEED
        return self.energy_weight * power * env.model.opt.timestep * ticks

    def reward_terms(self, ticks: int, new_switches: np.ndarray, terminated: bool = False):
        env = self.env
        tracking = energy = 0.0
        one_leg = env.n_legs == 1  # a sum over one leg is its value
        if ticks:
            acc = env.sim.accumulated
            if one_leg:
                sums = acc[0].tolist()
                error_sum, work = sums[layout.A_ERROR], sums[layout.A_WORK]
            else:
                # np.add.reduce: ndarray.sum's reduction without its Python-level wrapper
                error_sum = float(np.add.reduce(acc[:, layout.A_ERROR]))
                work = float(np.add.reduce(acc[:, layout.A_WORK]))
            mean_error = error_sum / (ticks * env.n_legs)
            # after a divergence the state is meaningless: the step costs its worst case
            if env._diverged or not math.isfinite(mean_error):
                mean_error = self.max_tracking_error
            tracking = -self.tracking_weight * mean_error / 0.01  # per cm of mean error
            bound = self.energy_bound(ticks)
            energy = -min(self.energy_weight * work, bound) if math.isfinite(work) else -bound
        switches = new_switches[0].item() if one_leg else float(np.add.reduce(new_switches))
        terms = {"reward_tracking": tracking}
        if self.contact_weight != 0.0:  # else left out (TERMS)
            terms["reward_contact"] = self.contact_term(ticks) if ticks else 0.0
        terms["reward_energy"] = energy
        terms["reward_switch"] = -self.switch_weight * switches
        terms["reward_termination"] = self.termination_term(terminated)
        return terms

    def healthy(self, obs: np.ndarray) -> bool:
        """Every foot within ``max_tracking_error`` of its reference (obs holds the errors:
        one block of ``layout.OBSERVATION`` per leg)."""
        limit = self.max_tracking_error**2
        n_legs = self.env.n_legs
        if n_legs == 1:  # the float32 entries, as in the loop below
            ex, ey, ez = obs[_FOOT_ERROR]
            return not ex * ex + ey * ey + ez * ez > limit
        for leg_obs in obs.reshape(n_legs, layout.OBSERVATION_SIZE):
            ex, ey, ez = leg_obs[_FOOT_ERROR]
            if ex * ex + ey * ey + ez * ez > limit:
                return False
        return True


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


class WalkingTask(TrackingTask):
    """Walk at the command, level and at the standing height, on legs that track their
    references: Hexapod-v0's Rewards. The body's terms saturate at the fall limits.

    Reads from the env: ``_torso`` (height m, tilt degrees, (roll, pitch, yaw) rad, read once
    per step), ``_step_start`` (tick, x, y, yaw at the step's start), ``_plan.command`` (the
    planned command per tick), ``physics.root_qpos`` and ``data.qpos`` (the torso's position).
    """

    TERMS = HEXAPOD_REWARD_TERMS
    SETTINGS = Settings(
        (
            *TrackingTask.SETTINGS,
            Setting(
                "healthy_height_range",
                (0.8, 1.5),
                "torso heights outside which the robot has fallen (lo < 1.15 < hi)",
                Span(0, 3, required=True),
                "m",
                "episode end",
            ),
            Setting(
                "max_tilt",
                30.0,
                "tilt above which the robot has fallen",
                Number(0.0, True, 90.0),
                "degrees",
                "episode end",
            ),
            Setting(
                "terminate_on_foot_error",
                False,
                "also end the episode when a foot is farther than `max_tracking_error` from its "
                "reference",
                Flag(),
                group="episode end",
            ),
            *INTEGRITY_SETTINGS,  # height_reference and the unphysical-state rules
            *(
                Setting(
                    f"{term}_weight",
                    0.1,
                    f"weight of the {term} term",
                    Number(0, False, MAX_WEIGHT),
                    group="reward",
                )
                for term in ("velocity", "height", "attitude")
            ),
        )
    )

    def __init__(self, env, arguments, nominal_height: float):
        super().__init__(env, arguments)
        self.nominal_height = nominal_height
        self.healthy_height = lo, hi = arguments.healthy_height_range
        if not lo < nominal_height < hi:
            raise ValueError(
                f"healthy_height_range must be a pair (lo, hi) with lo < {nominal_height:g}"
                f" m < hi (the torso's standing height), got "
                f"{env._ezpickle_kwargs['healthy_height_range']!r}"
            )
        self.max_tilt = arguments.max_tilt
        self.terminate_on_foot_error = arguments.terminate_on_foot_error
        self.velocity_weight = arguments.velocity_weight
        self.height_weight = arguments.height_weight
        self.attitude_weight = arguments.attitude_weight
        self.motion = self._no_motion()
        self.height_reference = arguments.height_reference
        # states no real robot reaches end the episode (hexapod_env.physics_integrity)
        self.integrity = PhysicsIntegrity(arguments)

    def reset(self) -> None:
        super().reset()
        self.motion = self._no_motion()
        self.integrity.reset()

    @property
    def height_bound(self) -> float:
        """The largest height error inside the fall limits, m."""
        lo, hi = self.healthy_height
        return max(self.nominal_height - lo, hi - self.nominal_height)

    @property
    def step_termination_penalty(self) -> float:
        """Per agent step left when the episode terminates: the velocity term at its
        saturation, height and tilt at the fall limits, tracking at `max_tracking_error`."""
        return (
            self.velocity_weight * VELOCITY_ERROR_CAP / 0.01
            + self.height_weight * self.height_bound / 0.01
            + self.attitude_weight * self.max_tilt
            + self.step_tracking_penalty
        )

    @staticmethod
    def _no_motion() -> dict:
        return {
            "body_velocity": np.zeros(3),
            "command": np.zeros(3),
            "velocity_error": 0.0,
        }

    def _step_motion(self, ticks: int) -> dict:
        """The torso's mean (vx, vy, yaw rate) over the last step, heading frame, and the
        mean command over its ticks."""
        env = self.env
        tick0, x0, y0, yaw0 = env._step_start
        root = env.physics.root_qpos
        duration = ticks * env.sim.dt
        dyaw = _wrap(env._torso[2][2] - yaw0)
        heading = yaw0 + 0.5 * dyaw
        x, y = env.data.qpos[root : root + 2].tolist()
        dx, dy = x - x0, y - y0
        c, s = math.cos(heading), math.sin(heading)
        velocity = np.array(
            [(c * dx + s * dy) / duration, (-s * dx + c * dy) / duration, dyaw / duration]
        )
        plan = env._plan
        rows = plan.command[min(tick0, plan.n_ticks - 1) : tick0 + ticks]
        command = np.add.reduce(rows, axis=0) / rows.shape[0]  # rows.mean(axis=0)
        error = velocity - command
        return {
            "body_velocity": velocity,
            "command": command,
            "velocity_error": math.sqrt(error.dot(error)),  # np.linalg.norm(error)
        }

    def reward_terms(self, ticks: int, new_switches: np.ndarray, terminated: bool = False):
        env = self.env
        base = super().reward_terms(ticks, new_switches, terminated)
        velocity_cap = self.velocity_weight * VELOCITY_ERROR_CAP / 0.01
        height_cap = self.height_weight * self.height_bound / 0.01
        tilt_cap = self.attitude_weight * self.max_tilt
        if ticks and not env._diverged:
            self.motion = self._step_motion(ticks)
        elif ticks:
            self.motion = self._no_motion()
        height, tilt, _ = env._torso
        height_error = abs(height - self.nominal_height)
        velocity_error = self.motion["velocity_error"]
        if env._diverged or not all(map(math.isfinite, (height_error, tilt, velocity_error))):
            velocity, height, attitude = -velocity_cap, -height_cap, -tilt_cap
        else:
            velocity = -self.velocity_weight * min(velocity_error, VELOCITY_ERROR_CAP) / 0.01
            height = -min(self.height_weight * height_error / 0.01, height_cap)
            attitude = -min(self.attitude_weight * tilt, tilt_cap)
        base["reward_tracking"] = max(base["reward_tracking"], -self.step_tracking_penalty)
        return {
            "reward_velocity": velocity,
            "reward_height": height,
            "reward_attitude": attitude,
            **base,  # reward_tracking, reward_contact (unless left out), reward_energy, ...
        }

    def fallen(self) -> bool:
        """The torso outside the fall limits (height range, tilt)."""
        lo, hi = self.healthy_height
        height, tilt, _ = self.env._torso
        return not (lo <= height <= hi and tilt <= self.max_tilt)

    def terminated(self, obs: np.ndarray) -> bool:
        """A divergence, an unhealthy state, or a state no real robot reaches (the rules of
        :mod:`hexapod_env.physics_integrity`, read from the step here)."""
        if self.env._diverged:
            return True
        self.integrity.update(self.env)
        return not self.healthy(obs) or self.integrity.violated

    def healthy(self, obs: np.ndarray) -> bool:
        if self.fallen():
            return False
        if self.terminate_on_foot_error:
            return super().healthy(obs[: self.env.n_legs * layout.OBSERVATION_SIZE])
        return True
