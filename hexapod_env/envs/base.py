"""Machinery shared by the project's envs: legs under the hybrid controller, agent on top.

:class:`HybridControlEnv` is a Gymnasium ``MujocoEnv`` whose physics step runs the built-in
hybrid controller at every 1 kHz tick (through :class:`hexapod_env.simulation.LegSimulation`)
while the agent acts every ``frame_skip`` ticks, in one of four ``control_mode`` s. Subclasses
(one per robot: the single leg, the hexapod) build the model, name the legs and define the
scenario; this class owns the action decoding, the per-leg observation, the reward terms, the
episode logic, divergence handling, seeding and rendering. The public contract (spaces, info
keys, kwargs) is documented on each env class.
"""

from __future__ import annotations

import copy
import math
import numbers
import os
from typing import ClassVar

import mujoco
import numpy as np
from gymnasium import spaces, utils
from gymnasium.envs.mujoco import MujocoEnv
from gymnasium.error import ResetNeeded

from hexapod_env import layout
from hexapod_env.controllers import GAIN_NAMES, HybridController, kernel
from hexapod_env.decision.dsmt import RULES
from hexapod_env.readouts import LegReadout
from hexapod_env.reference import FootReference
from hexapod_env.simulation import SIM_BACKENDS, LegSimulation

__all__ = ["CONTROL_MODES", "LEG_OBSERVATION", "HybridControlEnv"]

CONTROL_MODES = ("gains", "residual", "switch", "torque")

# per-leg observation: (name, size, low, high), from the named table hexapod_env.layout.OBSERVATION;
# values are clipped to [low, high]
LEG_OBSERVATION = tuple((f.name, f.size, f.low, f.high) for f in layout.OBSERVATION)
LEG_OBSERVATION_SIZE = layout.OBSERVATION_SIZE
# joint speed bound of the reward's energy worst case: the observation's speed range (rad/s)
MAX_JOINT_SPEED = layout.OBSERVATION["joint_speeds"].high
_LEG_LOW = np.concatenate([np.full(f.size, f.low) for f in layout.OBSERVATION]).astype(np.float32)
_LEG_HIGH = np.concatenate([np.full(f.size, f.high) for f in layout.OBSERVATION]).astype(np.float32)
_FOOT_ERROR = layout.OBSERVATION.slice("foot_error")


def _check_choice(name: str, value, allowed) -> None:
    if value not in allowed:
        raise ValueError(f"{name} must be one of {tuple(allowed)}, got {value!r}")


def _check_number(
    name: str,
    value,
    minimum: float = 0.0,
    strict: bool = False,
    maximum: float = math.inf,
    strict_max: bool = False,
) -> float:
    """``value`` as a float if it is a real number (not a bool or a string) in the range."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name} must be a number (int or float), got {value!r}")
    value = float(value)
    low_ok = value > minimum if strict else value >= minimum
    high_ok = value < maximum if strict_max else value <= maximum
    if not (math.isfinite(value) and low_ok and high_ok):
        low = f"{'(' if strict else '['}{minimum:g}"
        high = f"{maximum:g}{')' if strict_max or maximum == math.inf else ']'}"
        raise ValueError(f"{name} must be finite and in {low}, {high}, got {value!r}")
    return value


def _check_int(name: str, value, minimum: int, maximum: int | None = None) -> int:
    """``value`` as an int if it is an integer (not a bool, float or string) in the range."""
    ok = isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_))
    if not (ok and minimum <= value and (maximum is None or value <= maximum)):
        allowed = f">= {minimum}" if maximum is None else f"in [{minimum}, {maximum}]"
        raise ValueError(f"{name} must be an int {allowed}, got {value!r}")
    return int(value)


# render sizes: a frame of MAX_RENDER_SIZE^2 pixels is 200 MB of RGB
MAX_RENDER_SIZE = 8192


class HybridControlEnv(MujocoEnv, utils.EzPickle):
    """Base class; see :class:`hexapod_env.envs.leg_v1.HexapodLegEnv` for the documented env.

    Subclasses implement :meth:`_build_model` (returning the compiled model), set
    ``self._prefixes`` before calling ``__init__``, and implement :meth:`_episode_setup` (the
    initial state and one foot reference per leg, drawing from ``self.np_random``).
    """

    metadata: ClassVar[dict] = {"render_modes": ["human", "rgb_array", "depth_array"]}

    def __init__(
        self,
        *,
        scene_xml: str,
        control_mode: str,
        variant: str,
        switching_rule: str,
        frame_skip: int,
        tracking_weight: float,
        energy_weight: float,
        switch_weight: float,
        gain_range: float,
        residual_fraction: float,
        max_tracking_error: float,
        backend: str,
        controller_kwargs: dict,
        default_camera_config: dict | None,
        camera_name: str | None,
        **kwargs,
    ):
        _check_choice("control_mode", control_mode, CONTROL_MODES)
        _check_choice("variant", variant, ("paper", "improved"))
        _check_choice("switching_rule", switching_rule, RULES)
        _check_choice("backend", backend, SIM_BACKENDS)
        frame_skip = _check_int("frame_skip", frame_skip, 1)  # the upper bound is checked below
        for size in ("width", "height"):
            if size in kwargs:
                kwargs[size] = _check_int(size, kwargs[size], 1, MAX_RENDER_SIZE)
        if kwargs.get("render_mode") == "human" and not (
            os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
        ):
            # GLFW would abort the process when it opens the window; say so instead
            raise ValueError(
                "render_mode='human' opens a window and needs a display (DISPLAY is not set); "
                "headless, use render_mode='rgb_array' (with MUJOCO_GL=egl); Gymnasium's "
                "check_env builds the env in every render mode: pass skip_render_check=True"
            )
        self.control_mode = control_mode
        self.variant = variant
        self.switching_rule = switching_rule
        self._tracking_weight = _check_number("tracking_weight", tracking_weight)
        self._energy_weight = _check_number("energy_weight", energy_weight)
        self._switch_weight = _check_number("switch_weight", switch_weight)
        self.gain_range = _check_number("gain_range", gain_range, 1.0, strict=True)
        self._residual_fraction = _check_number("residual_fraction", residual_fraction, 0.0, True)
        self._max_tracking_error = _check_number("max_tracking_error", max_tracking_error, 0, True)
        self.n_legs = len(self._prefixes)
        MujocoEnv.__init__(
            self,
            scene_xml,
            int(frame_skip),
            observation_space=None,
            default_camera_config=default_camera_config,
            camera_name=camera_name,
            **kwargs,
        )
        # one agent step lasts at most the whole episode (the reference's ticks)
        _check_int(
            "frame_skip", frame_skip, 1, round(self._episode_duration() / self.model.opt.timestep)
        )
        self._check_camera(camera_name, kwargs.get("camera_id"))
        self.metadata = {
            "render_modes": ["human", "rgb_array", "depth_array"],
            "render_fps": int(np.round(1.0 / self.dt)),
        }
        self.controller = HybridController(
            self.leg_params,
            variant=variant,
            rule=switching_rule,
            n_legs=self.n_legs,
            dt=self.model.opt.timestep,
            torque_limit=LegReadout(self.model, self._prefixes[0]).torque_limit,
            **controller_kwargs,
        )
        self.sim = LegSimulation(
            self.model,
            list(self._prefixes),
            self.controller,
            self.leg_params,
            proximity=self.proximity_model,
            force=self.force_model,
            rail=self._rail_support(),
            backend=backend,
            check_inputs=False,
        )
        # the sim owns an MjData; the env (renderer, set_state, users) must see the same one
        self.data = self.sim.data
        self.mujoco_renderer.data = self.data
        self._torque_limit = np.concatenate([leg.torque_limit for leg in self.sim.legs])
        self._set_spaces()
        self._episode_ticks = 0
        self._last_step_ticks = 0
        self._switches = np.zeros(self.n_legs, dtype=int)
        self._last_log = np.zeros((1, self.n_legs, layout.LOG_SIZE))
        self._diverged = False
        self._elapsed_steps = 0
        self._needs_reset = True

    def _check_camera(self, camera_name, camera_id) -> None:
        cameras = [self.model.camera(i).name for i in range(self.model.ncam)]
        if camera_name is not None and camera_name not in cameras:
            raise ValueError(
                f"camera_name must be one of the model's cameras {cameras} (or None: the free "
                f"camera), got {camera_name!r}"
            )
        if camera_id is not None:
            _check_int("camera_id", camera_id, -1, len(cameras) - 1)

    # --- hooks for subclasses ------------------------------------------------------------------
    def _build_model(self) -> mujoco.MjModel:  # pragma: no cover - abstract
        raise NotImplementedError

    def _episode_setup(self) -> tuple[np.ndarray, np.ndarray, list[FootReference]]:
        raise NotImplementedError  # pragma: no cover - abstract

    def _rail_support(self):
        return None

    def _episode_duration(self) -> float:
        """Duration of the episode's reference, s."""
        raise NotImplementedError  # pragma: no cover - abstract

    def _before_step(self) -> None:
        """Called before the physics of each agent step (pushes, etc.)."""

    def _extra_info(self) -> dict:
        return {}

    def __deepcopy__(self, memo):
        """An independent copy in the same state, whose steps equal the original's (pickling,
        by contrast, rebuilds the env from its constructor arguments: it must be reset)."""
        new = object.__new__(type(self))
        memo[id(self)] = new
        renderer = self.mujoco_renderer
        # MuJoCo's mj_step entry point is stateless and a ctypes pointer cannot be copied;
        # render contexts are not copied either: the copy opens its own
        memo[id(self.sim._step_fn)] = self.sim._step_fn
        memo[id(renderer)] = None
        for key, value in self.__dict__.items():
            new.__dict__[key] = copy.deepcopy(value, memo)
        fresh = copy.copy(renderer)
        fresh.model, fresh.data, fresh._viewers, fresh.viewer = new.model, new.data, {}, None
        new.mujoco_renderer = fresh
        return new

    # --- MujocoEnv plumbing --------------------------------------------------------------------
    def _initialize_simulation(self):
        model = self._build_model()
        model.vis.global_.offwidth = max(model.vis.global_.offwidth, self.width)
        model.vis.global_.offheight = max(model.vis.global_.offheight, self.height)
        return model, mujoco.MjData(model)

    def _set_spaces(self) -> None:
        n = self.n_legs
        sizes = {"gains": len(GAIN_NAMES), "residual": 3, "switch": 1, "torque": 3}
        self.action_space = spaces.Box(-1.0, 1.0, (n * sizes[self.control_mode],), np.float32)
        self.observation_space = spaces.Box(np.tile(_LEG_LOW, n), np.tile(_LEG_HIGH, n))
        self.observation_structure = {
            name: (n, size) if n > 1 else size for name, size, _, _ in LEG_OBSERVATION
        }

    def _set_action_space(self):
        # MujocoEnv calls this before the controller exists; the real space is set after
        self.action_space = spaces.Box(-1.0, 1.0, (1,), np.float32)
        return self.action_space

    # --- actions -------------------------------------------------------------------------------
    def _decode_action(
        self, action
    ) -> tuple[int, np.ndarray | None, np.ndarray | None, np.ndarray | None]:
        """Checked action -> (kernel mode, blend, command torque, gain scale)."""
        action = np.asarray(action, dtype=np.float64)
        if action.shape != self.action_space.shape:
            raise ValueError(
                f"action must have shape {self.action_space.shape} "
                f"(control_mode={self.control_mode!r}), got {action.shape}"
            )
        if not np.all(np.isfinite(action)):
            raise ValueError(f"action contains NaN or inf: {action}")
        a = np.clip(action, -1.0, 1.0).reshape(self.n_legs, -1)
        limit = self._torque_limit.reshape(self.n_legs, 3)
        if self.control_mode == "gains":
            return kernel.MODE_DECIDE, None, None, self.gain_range**a
        if self.control_mode == "residual":
            return kernel.MODE_DECIDE, None, a * self._residual_fraction * limit, None
        if self.control_mode == "switch":
            return kernel.MODE_BLEND, (a[:, 0] + 1.0) / 2.0, None, None
        return kernel.MODE_TORQUE, None, a * limit, None

    # --- episode -------------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Gymnasium's reset. The scenario is set by the constructor's kwargs: ``options``
        must be None or empty (a non-empty dict raises, it would be ignored otherwise)."""
        if options is not None and not (isinstance(options, dict) and not options):
            raise ValueError(
                f"{type(self).__name__}.reset takes no options (set the scenario with the "
                f"constructor's kwargs); options must be None or {{}}, got {options!r}"
            )
        return super().reset(seed=seed)

    def reset_model(self) -> np.ndarray:
        qpos, qvel, references = self._episode_setup()
        self.sim.reset(qpos, qvel, references)
        self._episode_ticks = 0
        self._last_step_ticks = 0
        self._switches[:] = 0
        self._diverged = False
        self._elapsed_steps = 0
        self._needs_reset = False
        self._last_log = self._initial_log()
        return self._get_obs()

    def _initial_log(self) -> np.ndarray:
        """A log row describing the state right after reset (no tick has run yet)."""
        log = np.zeros((1, self.n_legs, layout.LOG_SIZE))
        d = self.data
        for i, leg in enumerate(self.sim.legs):
            log[0, i, layout.L_FOOT : layout.L_FOOT + 3] = leg.foot_position(d)
            log[0, i, layout.L_FORCE] = self.force_model.measure(leg.foot_force(d))
            log[0, i, layout.L_GAP] = self.proximity_model.measure(
                leg.proximity_range(d), leg.proximity_cos_down(d), 0.0
            )
        log[0, :, layout.L_MASSES + 2] = 1.0  # no evidence yet: all mass on D u C
        return log

    def _get_reset_info(self) -> dict:
        return self._info(reward_terms=(0.0, 0.0, 0.0, 0.0))

    @property
    def episode_steps(self) -> int:
        """Agent steps from reset to the end of the reference (where the env truncates)."""
        return -(-(self.sim.n_ticks - 1) // self.frame_skip)

    def step(self, action):
        if self._needs_reset:
            raise ResetNeeded(f"call reset() before step() on {type(self).__name__}")
        mode, blend, command, gain_scale = self._decode_action(action)
        self._before_step()
        noise = self.np_random.standard_normal((self.frame_skip, self.n_legs, 2))
        switches_before = self.controller.state[:, layout.S_SWITCHES].copy()
        ticks, status, log = self.sim.advance(
            self.frame_skip, noise, mode, blend, command, gain_scale
        )
        self._episode_ticks += ticks
        self._elapsed_steps += 1
        self._diverged = status != "ok"
        self._last_step_ticks = ticks
        if ticks:
            self._last_log = log
        new_switches = self.controller.state[:, layout.S_SWITCHES] - switches_before
        self._switches += new_switches.astype(int)
        obs = self._get_obs()  # finite even after a divergence (NaN -> 0, clipped)
        terminated = self._diverged or not self._is_healthy(obs)
        truncated = not self._diverged and self.sim.tick >= self.sim.n_ticks - 1
        reward_terms = self._reward_terms(ticks, new_switches, terminated)
        reward = reward_terms[0] + reward_terms[1] + reward_terms[2] + reward_terms[3]
        info = self._info(reward_terms)
        if self.render_mode == "human":
            self.render()
        return obs, reward, terminated, truncated, info

    # --- reward --------------------------------------------------------------------------------
    @property
    def step_tracking_penalty(self) -> float:
        """The tracking penalty of one step with the foot at ``max_tracking_error`` (> 0)."""
        return self._tracking_weight * self._max_tracking_error / 0.01

    def step_energy_bound(self, ticks: int | None = None) -> float:
        """Worst-case energy penalty of a step of ``ticks`` ticks (default ``frame_skip``): every
        joint at its torque limit and at :data:`MAX_JOINT_SPEED` (> 0 unless weight 0)."""
        ticks = self.frame_skip if ticks is None else ticks
        power = float(self._torque_limit.sum()) * MAX_JOINT_SPEED
        return self._energy_weight * power * self.model.opt.timestep * ticks

    def _reward_terms(
        self, ticks: int, new_switches: np.ndarray, terminated: bool = False
    ) -> tuple[float, float, float, float]:
        """(tracking, energy, switch, termination) reward terms of the last step, all <= 0."""
        tracking = energy = 0.0
        if ticks:
            acc = self.sim.accumulated
            mean_error = float(acc[:, layout.A_ERROR].sum()) / (ticks * self.n_legs)
            work = float(acc[:, layout.A_WORK].sum())
            # after a divergence the state is meaningless: the step costs its worst case
            if self._diverged or not math.isfinite(mean_error):
                mean_error = self._max_tracking_error
            tracking = -self._tracking_weight * mean_error / 0.01  # per cm of mean error
            bound = self.step_energy_bound(ticks)
            energy = -min(self._energy_weight * work, bound) if math.isfinite(work) else -bound
        switch = -self._switch_weight * float(new_switches.sum())
        # ending early must never beat tracking badly: the steps left cost what staying at the
        # termination threshold would have cost
        remaining = max(self.episode_steps - self._elapsed_steps, 0)
        termination = -remaining * self.step_tracking_penalty if terminated else 0.0
        return tracking, energy, switch, termination

    def _is_healthy(self, obs: np.ndarray) -> bool:
        """Every foot within ``max_tracking_error`` of its reference (obs holds the errors)."""
        limit = self._max_tracking_error**2
        for leg_obs in obs.reshape(self.n_legs, LEG_OBSERVATION_SIZE):
            ex, ey, ez = leg_obs[_FOOT_ERROR]
            if ex * ex + ey * ey + ez * ez > limit:
                return False
        return True

    # --- observation ---------------------------------------------------------------------------
    def _last_row(self) -> np.ndarray:
        """Reference (n_legs, REF_SIZE) of the last tick run (the first after a reset)."""
        return self.sim.table[min(max(self.sim.tick - 1, 0), self.sim.n_ticks - 1)]

    def _foot_error(self) -> np.ndarray:
        """Reference minus foot (n_legs, 3) at the last tick, m, paper frame."""
        return (
            self._last_row()[:, layout.R_POS : layout.R_POS + 3]
            - self._last_log[-1, :, layout.L_FOOT : layout.L_FOOT + 3]
        )

    def _get_obs(self) -> np.ndarray:
        obs = np.empty((self.n_legs, LEG_OBSERVATION_SIZE), dtype=np.float32)
        q, qd = self.sim.joint_readings()
        kernel.leg_observation(
            q,
            qd,
            self._last_log[-1],
            self._last_row(),
            _LEG_LOW,
            _LEG_HIGH,
            obs,
        )
        return obs.reshape(-1)

    def _cycle_phase(self) -> np.ndarray:
        return self._last_row()[:, layout.R_CYCLE]

    # --- per-tick record ------------------------------------------------------------------------
    def last_step_ticks(self) -> dict[str, np.ndarray]:
        """What happened at each 1 kHz tick of the last step (after a reset: no ticks).

        Arrays over (ticks, n_legs, ...): ``time`` (ticks,) s; ``reference`` and ``foot`` (3) m,
        paper frame; ``phase`` (ground truth); ``dynamic`` the applied dynamic-law weight (NaN in
        ``torque`` mode); ``law`` the decided law; ``masses`` (4) fused DSmT masses; ``torque``
        (3) N m; ``power`` W; ``force`` N and ``gap`` m as the controller measured them.
        """
        n = self._last_step_ticks if self._episode_ticks else 0
        log = self._last_log[len(self._last_log) - n :]
        ticks = np.arange(self.sim.tick - n, self.sim.tick)
        rows = self.sim.table[np.minimum(ticks, self.sim.n_ticks - 1)]
        return {
            "time": ticks * self.sim.dt,
            "reference": rows[:, :, layout.R_POS : layout.R_POS + 3],
            "phase": rows[:, :, layout.R_PHASE].astype(int),
            "foot": log[:, :, layout.L_FOOT : layout.L_FOOT + 3],
            "dynamic": log[:, :, layout.L_BLEND],
            "law": log[:, :, layout.L_LAW],
            "masses": log[:, :, layout.L_MASSES : layout.L_MASSES + 4],
            "torque": log[:, :, layout.L_TAU : layout.L_TAU + 3],
            "power": log[:, :, layout.L_POWER],
            "force": log[:, :, layout.L_FORCE],
            "gap": log[:, :, layout.L_GAP],
        }

    # --- info ----------------------------------------------------------------------------------
    def _info(self, reward_terms) -> dict:
        """The step's info. Per-leg entries are scalars / (3,) arrays for a single leg and
        (n_legs, ...) arrays otherwise; ``foot_error_x/y/z`` average over the legs."""
        last = self._last_log[-1]
        row = self._last_row()
        foot = last[:, layout.L_FOOT : layout.L_FOOT + 3]
        ref = row[:, layout.R_POS : layout.R_POS + 3]
        err = ref - foot
        mean_err = err.sum(axis=0) / self.n_legs
        blend = last[:, layout.L_BLEND]
        d = self.data
        info = {
            "reward_tracking": reward_terms[0],
            "reward_energy": reward_terms[1],
            "reward_switch": reward_terms[2],
            "reward_termination": reward_terms[3],
            "foot_error": _per_leg(err),
            "foot_error_x": float(mean_err[0]),
            "foot_error_y": float(mean_err[1]),
            "foot_error_z": float(mean_err[2]),
            "foot_position": _per_leg(foot),
            "foot_reference": _per_leg(ref),
            "active_law": _per_leg(np.where(np.isnan(blend), -1.0, blend)),
            "decided_law": _per_leg(last[:, layout.L_LAW].astype(int)),
            "dsmt_masses": _per_leg(last[:, layout.L_MASSES : layout.L_MASSES + 4]),
            "phase": _per_leg(row[:, layout.R_PHASE].astype(int)),
            "contact": _per_leg(d.sensordata[self.sim.force_adr] > 0.0),
            "switches": _per_leg(self._switches),
            "diverged": self._diverged,
            "time": self.sim.tick * self.sim.dt,
        }
        info.update(self._extra_info())
        return info

    def close(self):
        """Free the rendering contexts and drop the viewers (a later render makes new ones)."""
        super().close()
        renderer = self.mujoco_renderer
        if renderer is not None:
            renderer._viewers.clear()
            renderer.viewer = None


def _per_leg(values: np.ndarray):
    """A per-leg array (n_legs, ...) as the single leg's value when there is one leg."""
    if values.shape[0] == 1:
        one = values[0]
        return one.item() if one.ndim == 0 else one.copy()
    return values.copy()
