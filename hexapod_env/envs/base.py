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
import functools
import inspect
import math
import os
import types
from typing import Any, ClassVar

import mujoco
import numpy as np
from gymnasium import spaces, utils
from gymnasium.envs.mujoco import MujocoEnv
from gymnasium.error import ResetNeeded

from hexapod_env import layout
from hexapod_env.compiled.controller_tick import MODE_BLEND, MODE_DECIDE, MODE_TORQUE
from hexapod_env.compiled.observation import leg_observation
from hexapod_env.controllers import GAIN_NAMES, LAWS, HybridController
from hexapod_env.controllers.hybrid import canonical_backend
from hexapod_env.envs.arguments import CONTROL_MODES, ENV_SETTINGS
from hexapod_env.envs.tasks import REWARD_TERMS, Task, TrackingTask
from hexapod_env.layout import Field, Layout
from hexapod_env.physics import LegsPhysics
from hexapod_env.reference import FootReference
from hexapod_env.robot import LegParams
from hexapod_env.scenario import (
    Scenario,
    ScenarioRuntime,
    check_choice,
    check_int,
    upload_heightfield,
)
from hexapod_env.settings import Setting, Settings, arguments_table
from hexapod_env.simulation import LegSimulation
from hexapod_env.terrain import terrain_height

__all__ = [
    "CONTROL_MODES",
    "ENV_SETTINGS",
    "LEG_OBSERVATION",
    "PRIVILEGED_ENTRIES",
    "PRIVILEGED_FEET",
    "REWARD_TERMS",
    "TERRAIN_SCAN",
    "HybridControlEnv",
    "check_law",
]


# per-leg observation: (name, size, low, high), from the named table hexapod_env.layout.OBSERVATION;
# values are clipped to [low, high]
LEG_OBSERVATION = tuple((f.name, f.size, f.low, f.high) for f in layout.OBSERVATION)
LEG_OBSERVATION_SIZE = layout.OBSERVATION_SIZE
_LEG_LOW = np.concatenate([np.full(f.size, f.low) for f in layout.OBSERVATION]).astype(np.float32)
_LEG_HIGH = np.concatenate([np.full(f.size, f.high) for f in layout.OBSERVATION]).astype(np.float32)

# the observation entries only a simulator knows (the observation's "privileged" group,
# docs/observation.md); every other entry is what the robot's own sensors and controller give
PRIVILEGED_ENTRIES = ("body_height", "body_linear_velocity")
# the privileged vector's per-foot entries (info["privileged_observation"], after the privileged
# entries of the observation), one value (or TERRAIN_SCAN row) per foot
PRIVILEGED_FEET = Layout(
    "privileged feet",
    (
        (
            "contact_force",
            1,
            "N, the true contact force on the foot (MuJoCo's touch sensor before the sensor "
            "model), one per foot",
            0.0,
            1e4,
        ),
        (
            "terrain_heights",
            5,
            "m, the ground's world z (hexapod_env.terrain.terrain_height) at the foot's "
            "TERRAIN_SCAN points minus the foot centre's world z, per foot",
            -3.0,
            3.0,
        ),
    ),
)
# the points around each foot where terrain_heights reads the ground: (forward, left) offsets,
# m, in the heading frame (the torso's yaw; the world's x, y for the single leg): under the
# foot's centre, then 10 cm forward, back, left and right of it
TERRAIN_SCAN = np.array(((0.0, 0.0), (0.1, 0.0), (-0.1, 0.0), (0.0, 0.1), (0.0, -0.1)))


# the ufunc behind np.clip, without np.clip's Python-level argument handling (numpy < 2: np.core)
_clip = (np._core if hasattr(np, "_core") else np.core).umath.clip


def check_law(law: str, control_mode: str) -> None:
    """Raise ``ValueError`` unless ``law`` is one of :data:`~hexapod_env.controllers.LAWS` and,
    when it forces a law (not ``"decide"``), ``control_mode`` runs the built-in controller."""
    check_choice("law", law, LAWS)
    if law != "decide" and control_mode in ("switch", "torque"):
        raise ValueError(
            f"law={law!r} forces the law of the built-in controller, which control_mode="
            f"{control_mode!r} replaces (switch: the action blends the laws; torque: no "
            "controller): use law='decide' there, or control_mode 'gains' or 'residual'"
        )


# render sizes: a frame of MAX_RENDER_SIZE^2 pixels is 200 MB of RGB
MAX_RENDER_SIZE = 8192


def _gymnasium_camera(values: dict, passed_on: dict, explicit: set) -> None:
    """Gymnasium's ``MujocoEnv`` camera conventions on the bound arguments (in place): a
    ``camera_id``, or a ``default_camera_config`` (which sets the free camera), given without
    a ``camera_name`` selects that camera instead of the default ``camera_name`` (``"side"``);
    both ``camera_id`` and ``camera_name`` given is Gymnasium's error. Without either the
    default camera renders, as before. ``xml_file`` is refused with the reason: the model is
    built from the robot's parameters, which the built-in controller also uses."""
    if "xml_file" in passed_on:
        raise TypeError(
            "xml_file is not accepted: the MuJoCo model is built from the robot's parameters "
            "(hexapod_env.robot: lengths, masses, inertias), which the built-in controller "
            "uses too, so another model file would leave the controller with a robot it does "
            "not model; change the robot through the env's kwargs (the model error and "
            "scenario settings), or subclass and override _build_model"
        )
    if "camera_name" not in values or "camera_name" in explicit:
        return
    if passed_on.get("camera_id") is not None or values.get("default_camera_config") is not None:
        values["camera_name"] = None


class HybridControlEnv(MujocoEnv, utils.EzPickle):
    """Base class; see :class:`hexapod_env.envs.leg_v1.HexapodLegEnv` for the documented env.

    Subclasses declare their kwargs (:attr:`ARGUMENT_LAYOUT`: settings of
    :mod:`hexapod_env.settings`, the scenario's by group, with :attr:`SCENARIO_OVERRIDES`; the
    signature and the docstring's ``{arguments}`` table are generated from them), take them
    with :meth:`_bind_arguments` (which records them for EzPickle, builds ``self.scenario``
    and checks the rest into ``self.arguments``), set ``self._prefixes`` (leg name prefixes),
    ``self.leg_params`` and ``self.task`` (their :attr:`TASK`, the reward and episode end:
    :mod:`hexapod_env.envs.tasks`), then call :meth:`_build`; they declare
    :attr:`PUSH_TARGETS`, and implement
    :meth:`_build_model` (returning the compiled model), :meth:`_segment_bodies`,
    :meth:`_foot_geoms` and :meth:`_episode_setup` (the initial state and what the simulation
    follows: one foot reference per leg, or a body plan, drawing from ``self.np_random``). The
    scenario is applied here at every reset (:class:`~hexapod_env.scenario.ScenarioRuntime`);
    the physics readouts are :attr:`physics` (:class:`~hexapod_env.physics.LegsPhysics`).

    Optional hooks: :attr:`PUSH_AXES`, :meth:`_terrain_params`, :meth:`_simulation_kwargs`
    and :meth:`_per_leg_action` (an action that is not one block per leg).
    """

    # an instance variable of gymnasium.Env (set again per env in _build)
    metadata: dict[str, Any] = {"render_modes": ["human", "rgb_array", "depth_array"]}  # noqa: RUF012
    # push_target name -> body the pushes act on
    PUSH_TARGETS: ClassVar[dict[str, str]] = {}
    # joint whose position is the platform height in info (None: no platform)
    PLATFORM_JOINT: ClassVar[str | None] = None
    # what reset(options=...) and set_curriculum take (a subclass's curriculum)
    RESET_OPTIONS: ClassVar[tuple[str, ...]] = ()
    # world axes of the push directions (a random direction in their plane)
    PUSH_AXES: ClassVar[tuple[int, int]] = (0, 2)
    # the reward and episode end (hexapod_env.envs.tasks), and its terms by name, in the order
    # they are summed (each one is an info key; set from TASK)
    TASK: ClassVar[type[Task]] = TrackingTask
    REWARD_TERMS: tuple[str, ...] = REWARD_TERMS
    # the scenario class whose settings the env takes (hexapod_env.scenario.Scenario, a class
    # made by scenario_class, whose fields a type checker cannot see)
    SCENARIO: ClassVar[Any] = Scenario
    # the env's kwargs in signature order: Settings, and names of the scenario's groups (where
    # those go; a scenario group not named goes after the last one named)
    ARGUMENT_LAYOUT: ClassVar[tuple] = ()
    # {scenario setting: {"default": ..., "note": ...}}: what this robot changes
    SCENARIO_OVERRIDES: ClassVar[dict[str, dict]] = {}
    # the env's settings in signature order (generated from the two above at class creation)
    ARGUMENTS: ClassVar[Settings] = Settings(())
    # generated for each subclass by __init_subclass__ (what inspect.signature reads)
    __signature__: ClassVar[inspect.Signature]
    # set by the subclass before :meth:`_build` (see above)
    task: TrackingTask
    leg_params: LegParams
    _prefixes: tuple[str, ...]
    # the float64 values of the entries after the per-leg blocks (_body_entries), as the
    # observation has them: filled by the subclass's _finish_observation (none here)
    _body_obs: np.ndarray = np.empty(0)

    def __init_subclass__(cls, **kwargs):
        """Generate the env's settings (:attr:`ARGUMENTS`), its signature (on the class and its
        ``__init__``, for ``inspect``, ``help()`` and EzPickle) and its docstring's Arguments
        table (the ``{arguments}`` line of the docstring) from the declarations."""
        super().__init_subclass__(**kwargs)
        cls.REWARD_TERMS = cls.TASK.TERMS
        if not cls.ARGUMENT_LAYOUT:
            return
        cls.ARGUMENTS = _expand_layout(
            cls.ARGUMENT_LAYOUT, cls.SCENARIO.SETTINGS.but(cls.SCENARIO_OVERRIDES)
        )
        cls.__signature__ = cls.ARGUMENTS.signature()
        init = cls.__dict__.get("__init__")
        if init is None:  # a subclass without its own __init__: the inherited one, re-signed

            @functools.wraps(cls.__init__)
            def init(self, *args, **kwargs):
                super(cls, self).__init__(*args, **kwargs)

            cls.__init__ = init
        init.__signature__ = cls.ARGUMENTS.signature(self_parameter=True)
        if "__doc__" in cls.__dict__ and cls.__doc__ and "{arguments}" in cls.__doc__:
            cls._doc_template = cls.__doc__
        template = getattr(cls, "_doc_template", None)
        if template is not None:
            cls.__doc__ = template.replace(
                "{arguments}", arguments_table(cls.ARGUMENTS, indent="    ")
            )

    @classmethod
    def default_config(cls) -> dict[str, dict]:
        """The env's settings' defaults by group (``"terrain"``, ``"push"``, ``"reward"``, ...):
        ``gym.make(env_id, **cls.config_kwargs({"push": {"push_force": 5.0}}))``."""
        return cls.ARGUMENTS.grouped()

    @classmethod
    def config_kwargs(cls, config: dict[str, dict]) -> dict:
        """The flat kwargs of a (partial) grouped config (:meth:`default_config`)."""
        return cls.ARGUMENTS.flatten(config)

    def _bind_arguments(self, args: tuple, kwargs: dict) -> tuple[types.SimpleNamespace, dict]:
        """The constructor's arguments bound to the generated signature: every one recorded
        for EzPickle by name, the scenario's into :attr:`scenario` (checked by it), the env's
        own checked in signature order; returns (the env's own checked values, the kwargs
        passed on to Gymnasium's ``MujocoEnv``)."""
        bound = type(self).__signature__.bind(*args, **kwargs)
        explicit = set(bound.arguments)  # given by the caller, before the defaults
        bound.apply_defaults()
        values = dict(bound.arguments)
        passed_on = values.pop("kwargs")
        _gymnasium_camera(values, passed_on, explicit)
        # every argument, by name, so pickling rebuilds the same env whatever the kwargs
        utils.EzPickle.__init__(self, **values, **passed_on)
        # the robot-agnostic scenario, checked by Scenario
        names = self.SCENARIO.names()
        self.scenario = self.SCENARIO.from_kwargs({k: values[k] for k in names})
        own = {s.name: s.check(values[s.name]) for s in self.ARGUMENTS if s.name not in names}
        self.arguments = types.SimpleNamespace(**own)
        return self.arguments, passed_on

    def _build(
        self,
        *,
        scene_xml: str,
        controller_kwargs: dict,
        default_camera_config: dict | None,
        camera_name: str | None,
        **kwargs,
    ):
        """Build the env from :attr:`arguments` (checked): the subclass has set its robot."""
        a = self.arguments
        control_mode, variant, switching_rule = a.control_mode, a.variant, a.switching_rule
        frame_skip, backend = a.frame_skip, a.backend
        if not isinstance(self.scenario, self.SCENARIO):
            raise TypeError(f"scenario must be a Scenario, got {type(self.scenario).__name__}")
        check_choice("push_target", self.scenario.push_target, tuple(self.PUSH_TARGETS))
        self.force_model = self.scenario.force_model()
        self.proximity_model = self.scenario.proximity_model(self.leg_params.foot_radius)
        for size in ("width", "height"):
            if size in kwargs:
                kwargs[size] = check_int(size, kwargs[size], 1, MAX_RENDER_SIZE)
        render_mode = kwargs.get("render_mode")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode must be one of {self.metadata['render_modes']} or None, got "
                f"{render_mode!r}"
            )
        if default_camera_config is not None and not isinstance(default_camera_config, dict):
            raise ValueError(
                "default_camera_config must be a dict of MuJoCo camera attributes (distance, "
                f"azimuth, elevation, lookat, ...) or None, got {default_camera_config!r}"
            )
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
        if not isinstance(self.task, Task):
            raise TypeError(f"task must be a Task, got {type(self.task).__name__}")
        self.REWARD_TERMS = self.task.TERMS  # without the terms of weight 0 (Task.leave_out)
        self.gain_range = a.gain_range
        self._residual_fraction = a.residual_fraction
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
        check_int(
            "frame_skip", frame_skip, 1, round(self._episode_duration() / self.model.opt.timestep)
        )
        self._check_camera(camera_name, kwargs.get("camera_id"))
        self.metadata = {
            "render_modes": ["human", "rgb_array", "depth_array"],
            "render_fps": int(np.round(1.0 / self.dt)),
        }
        # "python" (= "numpy"): the Python loop with the numpy reference controller
        self.backend = canonical_backend(backend)
        torque_limit = LegsPhysics(self.model, None, self._prefixes).torque_limit()
        self.controller = HybridController(
            self.leg_params,
            variant=variant,
            rule=switching_rule,
            n_legs=self.n_legs,
            dt=self.model.opt.timestep,
            torque_limit=torque_limit[0],  # the MJCF's motors (one controller for every leg)
            backend=self.backend,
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
            backend=self.backend,
            check_inputs=False,
            **self._simulation_kwargs(),
        )
        # the sim owns an MjData; the env (renderer, set_state, users) must see the same one
        self.data = self.sim.data
        self.mujoco_renderer.data = self.data
        self.physics = LegsPhysics(self.model, self.data, self._prefixes, self.PLATFORM_JOINT)
        self.scenario_runtime = ScenarioRuntime(
            self.scenario,
            self.sim,
            segment_bodies=self._segment_bodies(),
            foot_geoms=self._foot_geoms(),
            push_body=self.model.body(self.PUSH_TARGETS[self.scenario.push_target]).id,
            push_axes=self.PUSH_AXES,
            terrain_params=self._terrain_params(),
        )
        self._torque_limit = self.physics.torque_limit().reshape(-1)
        self._force_adr0 = int(self.sim.force_adr[0])  # the first foot's touch sensor
        # per agent step: the limits per leg and their sum (the energy bound)
        self._torque_limit_legs = self._torque_limit.reshape(self.n_legs, 3)
        self._torque_limit_sum = float(self._torque_limit.sum())
        self._set_spaces()
        self._episode_ticks = 0
        self._last_step_ticks = 0
        self._switches = np.zeros(self.n_legs, dtype=int)
        self._last_log = np.zeros((1, self.n_legs, layout.LOG_SIZE))
        self._diverged = False
        self._elapsed_steps = 0
        self._needs_reset = True
        self._noise = np.empty((self.frame_skip, self.n_legs, layout.NOISE_SIZE))
        self._forget_action()

    def _check_camera(self, camera_name, camera_id) -> None:
        cameras = [self.model.camera(i).name for i in range(self.model.ncam)]
        if camera_name is not None and camera_name not in cameras:
            raise ValueError(
                f"camera_name must be one of the model's cameras {cameras} (or None: the free "
                f"camera), got {camera_name!r}"
            )
        if camera_id is not None:
            check_int("camera_id", camera_id, -1, len(cameras) - 1)

    # --- hooks for subclasses ------------------------------------------------------------------
    def _build_model(self) -> mujoco.MjModel:  # pragma: no cover - abstract
        raise NotImplementedError

    def _episode_setup(self) -> tuple[np.ndarray, np.ndarray, list[FootReference]]:
        raise NotImplementedError  # pragma: no cover - abstract

    def _segment_bodies(self) -> list[int]:  # pragma: no cover - abstract
        """Body ids the scenario's mass randomisation scales."""
        raise NotImplementedError

    def _foot_geoms(self) -> list[int]:  # pragma: no cover - abstract
        """Geom ids the scenario's friction randomisation scales."""
        raise NotImplementedError

    def _rail_support(self):
        return None

    def _simulation_kwargs(self) -> dict:
        """Extra keyword arguments of the :class:`LegSimulation` (e.g. the hexapod's body)."""
        return {}

    def _terrain_params(self):
        """The terrain's shape the scenario redraws at every reset (default: the scenario's)."""
        return self.scenario.terrain_params

    def _episode_duration(self) -> float:
        """Duration of the episode's reference, s."""
        raise NotImplementedError  # pragma: no cover - abstract

    def _episode_loads(self) -> None:
        """After the simulation's reset: the load each foot is meant to carry, into the
        reference table's ``R_LOAD`` where no body layer writes it (on a rail mount: the
        platform's weight as the rail hands it to the leg, ``LegSimulation.rail_load``), read by
        the contact term, ``last_step_ticks`` and the ``"plan"`` load feed-forward."""
        sim = self.sim
        if sim.body is None:
            sim.table[:, 0, layout.R_LOAD] = sim.rail_load(np.arange(sim.n_ticks))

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

    def __setstate__(self, state):
        """EzPickle's: rebuild from the constructor arguments (then the task reads this env,
        not the one EzPickle built)."""
        utils.EzPickle.__setstate__(self, state)
        self.task.env = self

    # --- MujocoEnv plumbing --------------------------------------------------------------------
    def _initialize_simulation(self):
        model = self._build_model()
        model.vis.global_.offwidth = max(model.vis.global_.offwidth, self.width)
        model.vis.global_.offheight = max(model.vis.global_.offheight, self.height)
        return model, mujoco.MjData(model)

    def _set_spaces(self) -> None:
        self.action_space = self._agent_action_space()
        self._set_observation_spaces()

    def _agent_action_space(self) -> spaces.Box:
        """The agent's action space: one block per leg (see Action Space)."""
        sizes = {"gains": len(GAIN_NAMES), "residual": 3, "switch": 1, "torque": 3}
        return spaces.Box(-1.0, 1.0, (self.n_legs * sizes[self.control_mode],), np.float32)

    def _body_entries(self) -> tuple[Field, ...]:
        """The entries that follow the per-leg blocks (with their bounds), in the layout of
        :attr:`_body_obs`, before the last action: here none (the hexapod's body)."""
        return ()

    def _set_observation_spaces(self) -> None:
        """The observation's space and its description, for the arguments
        ``observe_last_action`` and ``policy_observation``: ``observation_structure`` (name ->
        number of entries, Gymnasium v5's convention: the sizes sum to the space's size),
        ``observation_shapes`` (name -> shape: (n_legs, size) for a per-leg entry of several
        legs), ``observation_slices`` (name -> indices into the observation, of that shape)
        and ``observation_groups`` (name -> ``"proprioceptive"`` or ``"privileged"``); and the
        privileged vector's (``privileged_observation_space``, ``_structure``, ``_shapes``).
        The per-leg entries interleave (one block per leg): their indices are the slices', not
        a running sum of the sizes."""
        a = self.arguments
        n = self.n_legs
        fields = self._body_entries()
        dropped = PRIVILEGED_ENTRIES if a.policy_observation == "proprioceptive" else ()
        body = [f for f in fields if f.name not in dropped]
        tail = [(f.name, f.size, f.low, f.high) for f in body]
        if a.observe_last_action:
            tail.append(("last_action", int(self._action_size()), -1.0, 1.0))
        structure: dict[str, int] = {}
        shapes: dict[str, tuple[int, ...]] = {}
        slices: dict[str, np.ndarray] = {}
        for f in layout.OBSERVATION:
            index = np.arange(n)[:, None] * LEG_OBSERVATION_SIZE + np.arange(f.size) + f.offset
            structure[f.name] = n * f.size
            shapes[f.name] = (n, f.size) if n > 1 else (f.size,)
            slices[f.name] = index if n > 1 else index[0]
        offset = n * LEG_OBSERVATION_SIZE
        low, high = [np.tile(_LEG_LOW, n)], [np.tile(_LEG_HIGH, n)]
        for name, size, lo, hi in tail:
            structure[name], shapes[name] = size, (size,)
            slices[name] = np.arange(offset, offset + size)
            low.append(np.full(size, lo, dtype=np.float32))
            high.append(np.full(size, hi, dtype=np.float32))
            offset += size
        self.observation_space = spaces.Box(np.concatenate(low), np.concatenate(high))
        self.observation_structure = structure
        self.observation_shapes = shapes
        self.observation_slices = slices
        self.observation_groups = {
            name: "privileged" if name in PRIVILEGED_ENTRIES else "proprioceptive"
            for name in structure
        }
        self._observation_size = offset
        # where _finish_observation writes the body's kept entries and the last action
        start = n * LEG_OBSERVATION_SIZE
        self._body_slot = slice(start, start + sum(f.size for f in body))
        self._body_keep = None
        if len(body) < len(fields):
            self._body_keep = np.concatenate([np.arange(f.offset, f.offset + f.size) for f in body])
        self._last_action_slot = None
        if a.observe_last_action:
            index = slices["last_action"]
            self._last_action_slot = slice(int(index[0]), int(index[-1]) + 1)
        self._set_privileged_spaces(fields)

    def _set_privileged_spaces(self, fields: tuple[Field, ...]) -> None:
        """The privileged vector's space and description: the observation's privileged body
        entries, then :data:`PRIVILEGED_FEET` per foot."""
        n = self.n_legs
        head = [f for f in fields if f.name in PRIVILEGED_ENTRIES]
        structure: dict[str, int] = {}
        shapes: dict[str, tuple[int, ...]] = {}
        low, high = [], []
        for f in head:
            structure[f.name], shapes[f.name] = f.size, (f.size,)
            low.append(np.full(f.size, f.low))
            high.append(np.full(f.size, f.high))
        for f in PRIVILEGED_FEET:
            structure[f.name] = n * f.size
            shapes[f.name] = ((n, f.size) if f.size > 1 else (n,)) if n > 1 else (f.size,)
            low.append(np.full(n * f.size, f.low))
            high.append(np.full(n * f.size, f.high))
        self._privileged_low, self._privileged_high = np.concatenate(low), np.concatenate(high)
        self.privileged_observation_space = spaces.Box(
            self._privileged_low.astype(np.float32), self._privileged_high.astype(np.float32)
        )
        self.privileged_observation_structure = structure
        self.privileged_observation_shapes = shapes
        self._privileged_body = np.array(
            [i for f in head for i in range(f.offset, f.offset + f.size)], dtype=np.intp
        )
        self._privileged_info = self.arguments.privileged_info
        # flat ground is the floor's z everywhere (terrain_height's answer, without its cost)
        self._flat_ground = None
        if self.scenario.terrain == "flat":
            self._flat_ground = float(terrain_height(self.model, 0.0, 0.0))

    def _set_action_space(self):
        # MujocoEnv calls this before the controller exists; the real space is set after
        self.action_space = spaces.Box(-1.0, 1.0, (1,), np.float32)
        return self.action_space

    # --- actions -------------------------------------------------------------------------------
    def _decode_action(
        self, action
    ) -> tuple[int, np.ndarray | None, np.ndarray | None, np.ndarray | None]:
        """Checked action -> (loop mode ``MODE_*``, blend, command torque, gain scale)."""
        action = np.asarray(action, dtype=np.float64)
        if action.shape != self.action_space.shape:
            raise ValueError(
                f"action must have shape {self.action_space.shape} "
                f"(control_mode={self.control_mode!r}), got {action.shape}"
            )
        if not np.isfinite(action).all():
            raise ValueError(f"action contains NaN or inf: {action}")
        # minimum(maximum()) is np.clip on finite values (no tie with a bound of the other
        # zero sign), without np.clip's Python-level argument handling
        clipped = np.minimum(np.maximum(action, -1.0), 1.0)
        if self.control_mode == "gains":
            # the power before the per-leg layout: a shared action is raised once per gain
            return MODE_DECIDE, None, None, self._per_leg_action(self.gain_range**clipped)
        a = self._per_leg_action(clipped)
        limit = self._torque_limit_legs
        if self.control_mode == "residual":
            return MODE_DECIDE, None, a * self._residual_fraction * limit, None
        if self.control_mode == "switch":
            return MODE_BLEND, (a[:, 0] + 1.0) / 2.0, None, None
        return MODE_TORQUE, None, a * limit, None

    def _forget_action(self) -> None:
        """Drop the decoded action :meth:`_step_command` reuses (a new episode decodes anew)
        and the observation's last action (zeros until the first step)."""
        self._action_key = self._action_shape = self._action_command = None
        self._last_action = np.zeros(self._action_size(), dtype=np.float32)

    def _action_size(self) -> int:
        """Entries of the (flat Box) action."""
        shape = self.action_space.shape
        assert shape is not None  # a Box has a shape
        return int(np.prod(shape))

    def _per_leg_action(self, action: np.ndarray) -> np.ndarray:
        """The clipped action (in ``gains`` mode: the gain factors it gives, elementwise) as
        one row per leg (n_legs, per-leg size)."""
        return action.reshape(self.n_legs, -1)

    # --- episode -------------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Gymnasium's reset. The scenario is set by the constructor's kwargs; ``options`` is
        None, empty, or a dict of :attr:`RESET_OPTIONS` (none for this base class): the
        episode's curriculum, passed to :meth:`set_curriculum` before the reset's draws. Any
        other key raises, naming the accepted ones (it would be ignored otherwise)."""
        accepted = self.RESET_OPTIONS
        if options is not None and not (
            isinstance(options, dict) and set(options) <= set(accepted)
        ):
            takes = f"takes the options {accepted}" if accepted else "takes no options"
            raise ValueError(
                f"{type(self).__name__}.reset {takes} (set the rest of the scenario with the "
                f"constructor's kwargs); options must be None or {{}}"
                + (" or a dict of those" if accepted else "")
                + f", got {options!r}"
            )
        if options:
            self.set_curriculum(**options)
        return super().reset(seed=seed)

    def set_curriculum(self, **changes) -> None:
        """Change the :attr:`RESET_OPTIONS` for the next episodes (from the next reset); this
        base class has none."""
        raise ValueError(f"{type(self).__name__} has no curriculum options, got {changes!r}")

    def reset_model(self) -> np.ndarray:
        rng = self.np_random
        self.task.reset()
        # draw order: the scenario's masses, friction, terrain; the env's start; then model
        # error and realism (off: no draw), so realism leaves a seed's world as it was
        self.scenario_runtime.randomize(rng)
        if self.scenario.terrain == "rough":
            upload_heightfield(self.model, self.mujoco_renderer)
        qpos, qvel, references = self._episode_setup()
        self.scenario_runtime.apply_realism(rng)
        self.sim.reset(qpos, qvel, references)
        self._episode_loads()
        self._episode_ticks = 0
        self._last_step_ticks = 0
        self._switches[:] = 0
        self._diverged = False
        self._elapsed_steps = 0
        self._needs_reset = False
        self._forget_action()
        self._last_log = self._initial_log()
        return self._get_obs()

    def _initial_log(self) -> np.ndarray:
        """A log row describing the state right after reset (no tick has run yet)."""
        log = np.zeros((1, self.n_legs, layout.LOG_SIZE))
        physics = self.physics
        log[0, :, layout.LOG.slice("foot")] = physics.foot_position()
        ranges, cos_down = physics.proximity_range(), physics.proximity_cos_down()
        for i, force in enumerate(physics.foot_force()):
            log[0, i, layout.L_FORCE] = self.force_model.measure(float(force))
            log[0, i, layout.L_GAP] = self.proximity_model.measure(
                float(ranges[i]), float(cos_down[i]), 0.0
            )
        log[0, :, layout.L_MASSES + 2] = 1.0  # no evidence yet: all mass on D u C
        return log

    def _get_reset_info(self) -> dict:
        info = self._info(dict.fromkeys(self.task.TERMS, 0.0))
        if not self.scenario.realism.is_ideal:  # what this episode drew (JSON-friendly)
            drawn = self.scenario_runtime.episode_realism
            assert drawn is not None  # the reset drew it
            info["realism"] = drawn.as_dict()
        return info

    @property
    def episode_steps(self) -> int:
        """Agent steps from reset to the end of the reference (where the env truncates)."""
        return -(-(self.sim.n_ticks - 1) // self.frame_skip)

    def step(self, action):
        if self._needs_reset:
            raise ResetNeeded(f"call reset() before step() on {type(self).__name__}")
        mode, blend, command, gains = self._step_command(action)
        noise = self._start_step()
        state = self.controller.state
        switches_before = state[:, layout.S_SWITCHES].copy()
        obs, legs_obs = self._new_observation()
        ticks, status, log = self.sim.advance(
            self.frame_skip,
            noise,
            mode,
            blend,
            command,
            gains=gains,
            observation=(_LEG_LOW, _LEG_HIGH, legs_obs),  # packed by the loop after its last tick
        )
        new_switches = state[:, layout.S_SWITCHES] - switches_before
        return self._finish_step(obs, legs_obs, ticks, status, log, new_switches)

    def _start_step(self) -> np.ndarray:
        """What a step does before its physics: the scenario's pushes, :meth:`_before_step`,
        then the step's standard-normal sensor noise (frame_skip, n_legs, NOISE_SIZE), drawn
        into its buffer (:mod:`hexapod_env.fixed_episode` replays these too)."""
        rng = self.np_random
        self.scenario_runtime.before_step(rng, self.dt)
        self._before_step()
        if self._noise.shape[0] != self.frame_skip:
            self._noise = np.empty((self.frame_skip, self.n_legs, layout.NOISE_SIZE))
        return rng.standard_normal(out=self._noise)  # the step's own draw, into its buffer

    def _finish_step(self, obs, legs_obs, ticks, status, log, new_switches):
        """What a step does after its physics (``ticks`` run, ``status`` text, the ticks' log,
        the law switches per leg; ``legs_obs`` filled by the loop): the bookkeeping, the
        observation, the task's episode end and reward, the info; returns step()'s tuple.
        :mod:`hexapod_env.fixed_episode` calls it on each recorded step of a whole episode."""
        self._episode_ticks += ticks
        self._elapsed_steps += 1
        self._diverged = status != "ok"
        self._last_step_ticks = ticks
        if ticks:
            self._last_log = log
        # whole counts: adding them as floats and casting is astype(int) then adding
        np.add(self._switches, new_switches, out=self._switches, casting="unsafe")
        if not ticks:
            self._leg_observation(legs_obs)
        self._finish_observation(obs)  # finite even after a divergence (NaN -> 0, clipped)
        task = self.task
        terminated = task.terminated(obs)
        truncated = task.truncated()
        reward, reward_info = task.reward(ticks, new_switches, terminated)
        info = self._info(reward_info)
        if self.render_mode == "human":
            self.render()
        return obs, reward, terminated, truncated, info

    def _step_command(self, action):
        """The checked action as the loop's (mode, blend, command torque, effective gains):
        :meth:`_decode_action` and the controller's gains, reused while the action (its float64
        bytes) and the settings it is decoded with stay the same, as a constant action does."""
        action = np.asarray(action, dtype=np.float64)
        key = (action.tobytes(), self.control_mode, self.gain_range, self._residual_fraction)
        if key == self._action_key and action.shape == self._action_shape:
            return self._action_command
        mode, blend, command, gain_scale = self._decode_action(action)
        # the observation's last_action: the action as applied (clipped as _decode_action does)
        self._last_action = np.minimum(np.maximum(action, -1.0), 1.0).astype(np.float32)
        gains = self.controller.effective_gains(gain_scale, check=False)
        self._action_key, self._action_shape = key, action.shape
        self._action_command = (mode, blend, command, gains)
        return self._action_command

    # --- reward and episode end: the task's -----------------------------------------------------
    @property
    def step_tracking_penalty(self) -> float:
        """The tracking penalty of one step with the foot at ``max_tracking_error`` (> 0)."""
        return self.task.step_tracking_penalty

    @property
    def step_termination_penalty(self) -> float:
        """What each agent step left costs when an episode terminates early (> 0): the task's
        (:attr:`hexapod_env.envs.tasks.Task.step_termination_penalty`)."""
        return self.task.step_termination_penalty

    def step_energy_bound(self, ticks: int | None = None) -> float:
        """Worst-case energy penalty of a step of ``ticks`` ticks (default ``frame_skip``): every
        joint at its torque limit and at :data:`~hexapod_env.envs.tasks.MAX_JOINT_SPEED` (> 0
        unless weight 0)."""
        return self.task.energy_bound(self.frame_skip if ticks is None else ticks)

    # --- observation ---------------------------------------------------------------------------
    def _last_row(self) -> np.ndarray:
        """Reference (n_legs, REF_SIZE) of the last tick run (the first after a reset)."""
        sim = self.sim
        table = sim.table
        return table[min(max(sim.tick - 1, 0), table.shape[0] - 1)]

    def _foot_error(self) -> np.ndarray:
        """Reference minus foot (n_legs, 3) at the last tick, m, paper frame."""
        return (
            self._last_row()[:, layout.R_POS : layout.R_POS + 3]
            - self._last_log[-1, :, layout.L_FOOT : layout.L_FOOT + 3]
        )

    def _get_obs(self) -> np.ndarray:
        obs, legs_obs = self._new_observation()
        self._leg_observation(legs_obs)
        self._finish_observation(obs)
        return obs

    def _new_observation(self) -> tuple[np.ndarray, np.ndarray]:
        """A new observation (float32, unfilled) and its per-leg blocks as a (n_legs,
        LEG_OBSERVATION_SIZE) C-contiguous view (what the loop or :meth:`_leg_observation`
        fills)."""
        obs = np.empty(self._observation_size, dtype=np.float32)
        n = self.n_legs
        return obs, obs[: n * LEG_OBSERVATION_SIZE].reshape(n, LEG_OBSERVATION_SIZE)

    def _finish_observation(self, obs: np.ndarray) -> None:
        """Fill what follows the per-leg blocks of ``obs`` (and the body's entries a subclass
        writes first): the last action, with ``observe_last_action``."""
        if self._last_action_slot is not None:
            obs[self._last_action_slot] = self._last_action

    def _heading(self) -> float:
        """Yaw of the frame :data:`TERRAIN_SCAN` is expressed in, rad (the world's here)."""
        return 0.0

    def _privileged_observation(self) -> np.ndarray:
        """The privileged vector (float32, ``privileged_observation_structure``), after
        :meth:`_finish_observation`: the observation's privileged body entries (its values,
        whether or not the policy's observation holds them), each foot's true contact force
        (the touch sensor before the sensor model) and the ground's height at the
        :data:`TERRAIN_SCAN` points around each foot's centre (at the last tick, as the
        sensors; after a reset the state's), minus that centre's world z; NaN -> 0, clipped
        to ``privileged_observation_space``."""
        n = self.n_legs
        k = self._privileged_body.size
        values = np.empty(self._privileged_low.shape[0])
        values[:k] = self._body_obs[self._privileged_body]
        values[k : k + n] = self.physics.foot_force()
        if self._episode_ticks:  # the foot centres of the step's last tick
            feet = self._last_log[-1, :, layout.L_GROUND : layout.L_GROUND + 3]
        else:
            feet = self.data.site_xpos[self.sim.prox_site]
        if self._flat_ground is None:
            yaw = self._heading()
            c, s = math.cos(yaw), math.sin(yaw)
            dx = TERRAIN_SCAN[:, 0] * c - TERRAIN_SCAN[:, 1] * s
            dy = TERRAIN_SCAN[:, 0] * s + TERRAIN_SCAN[:, 1] * c
            ground = terrain_height(self.model, feet[:, 0:1] + dx, feet[:, 1:2] + dy)
            values[k + n :] = (ground - feet[:, 2:3]).reshape(-1)
        else:
            heights = values[k + n :].reshape(n, -1)
            np.subtract(self._flat_ground, feet[:, 2:3], out=heights)
        np.copyto(values, 0.0, where=np.isnan(values))
        _clip(values, self._privileged_low, self._privileged_high, out=values)
        return values.astype(np.float32)

    def _leg_observation(self, out: np.ndarray) -> None:
        """The per-leg observation blocks into ``out`` (n_legs, LEG_OBSERVATION_SIZE) float32."""
        q, qd = self.sim.joint_readings()
        leg_observation(q, qd, self._last_log[-1], self._last_row(), _LEG_LOW, _LEG_HIGH, out)

    def next_reference(self) -> np.ndarray:
        """The reference (n_legs, REF_SIZE) the controller follows at the next tick, for
        policies that compute their own torques (``baselines``)."""
        return self.sim.reference_row(self.sim.tick)

    def _cycle_phase(self) -> np.ndarray:
        return self._last_row()[:, layout.R_CYCLE]

    # --- per-tick record ------------------------------------------------------------------------
    def last_step_ticks(self) -> dict[str, np.ndarray]:
        """What happened at each 1 kHz tick of the last step (after a reset: no ticks).

        Arrays over (ticks, n_legs, ...): ``time`` (ticks,) s; ``reference`` and ``foot`` (3) m,
        paper frame; ``phase`` (ground truth); ``dynamic`` the applied dynamic-law weight (NaN in
        ``torque`` mode); ``law`` the decided law; ``masses`` (4) fused DSmT masses; ``torque``
        (3) N m; ``power`` W; ``force`` N, ``gap`` m and ``joint_angles`` (3) rad as the
        controller measured them (after the encoder's quantisation and the sensor latency);
        ``contact_force`` N, the true contact force (the touch sensor before the sensor model);
        ``ground`` (3) m, the foot's centre in the world frame; ``intended_load`` N, the vertical
        force the foot is meant to carry (a walking robot's planned share; on a rail the
        platform's weight as the rail hands it to the leg; 0 on a fixed mount).
        """
        n = self._last_step_ticks if self._episode_ticks else 0
        log = self._last_log[len(self._last_log) - n :]
        sim = self.sim
        ticks = np.arange(sim.tick - n, sim.tick)
        if sim.tick <= sim.n_ticks:  # within the table: a view of the rows, copying what is read
            rows = sim.table[sim.tick - n : sim.tick]
            reference = rows[:, :, layout.R_POS : layout.R_POS + 3].copy()
        else:  # the last step ran past the table's end: its rows read the last one
            rows = sim.table[np.minimum(ticks, sim.n_ticks - 1)]
            reference = rows[:, :, layout.R_POS : layout.R_POS + 3]
        intended = rows[:, :, layout.R_LOAD].copy()  # on a rail: its weight (_episode_loads)
        return {
            "time": ticks * sim.dt,
            "reference": reference,
            "phase": rows[:, :, layout.R_PHASE].astype(int),
            "foot": log[:, :, layout.L_FOOT : layout.L_FOOT + 3],
            "dynamic": log[:, :, layout.L_BLEND],
            "law": log[:, :, layout.L_LAW],
            "masses": log[:, :, layout.L_MASSES : layout.L_MASSES + 4],
            "torque": log[:, :, layout.L_TAU : layout.L_TAU + 3],
            "power": log[:, :, layout.L_POWER],
            "force": log[:, :, layout.L_FORCE],
            "gap": log[:, :, layout.L_GAP],
            "joint_angles": log[:, :, layout.LOG.slice("q")],
            "contact_force": log[:, :, layout.L_CONTACT],
            "ground": log[:, :, layout.L_GROUND : layout.L_GROUND + 3],
            "intended_load": intended,
        }

    # --- info ----------------------------------------------------------------------------------
    def _info(self, reward_info: dict[str, float]) -> dict:
        """The step's info. Per-leg entries are scalars / (3,) arrays for a single leg and
        (n_legs, ...) arrays otherwise; ``foot_error_x/y/z`` average over the legs."""
        if self.n_legs == 1:
            info = self._one_leg_info(reward_info)
        else:
            info = self._legs_info(reward_info)
        info["diverged"] = self._diverged
        sim = self.sim
        info["time"] = sim.tick * sim.dt
        info["push"] = self.scenario_runtime.push_active
        height = self.physics.platform_height()
        if height is not None:
            info["platform_height"] = height
        info.update(self._extra_info())
        if self._privileged_info:
            info["privileged_observation"] = self._privileged_observation()
        return info

    def _legs_info(self, reward_info: dict[str, float]) -> dict:
        """The per-leg entries of :meth:`_info`, (n_legs, ...) arrays of their own."""
        last = self._last_log[-1]
        row = self._last_row()
        foot = last[:, layout.L_FOOT : layout.L_FOOT + 3]
        ref = row[:, layout.R_POS : layout.R_POS + 3]
        err = ref - foot
        mean_x, mean_y, mean_z = (np.add.reduce(err, axis=0) / self.n_legs).tolist()
        blend = last[:, layout.L_BLEND]
        info: dict[str, Any] = dict(reward_info)
        info["foot_error"] = err
        info["foot_error_x"] = mean_x
        info["foot_error_y"] = mean_y
        info["foot_error_z"] = mean_z
        info["foot_position"] = foot.copy()
        info["foot_reference"] = ref.copy()
        info["active_law"] = np.where(np.isnan(blend), -1.0, blend)
        info["decided_law"] = last[:, layout.L_LAW].astype(int)
        info["dsmt_masses"] = last[:, layout.L_MASSES : layout.L_MASSES + 4].copy()
        info["phase"] = row[:, layout.R_PHASE].astype(int)
        info["contact"] = self.physics.foot_contact()
        info["switches"] = self._switches.copy()
        return info

    def _one_leg_info(self, reward_info: dict[str, float]) -> dict:
        """The entries of :meth:`_legs_info` for a single leg: Python scalars and (3,) / (4,)
        arrays (the mean over one leg is its value)."""
        last = self._last_log[-1, 0]
        row = self._last_row()[0]
        law, blend = last[layout.L_LAW], last[layout.L_BLEND]
        phase = row[layout.R_PHASE]
        if not (math.isfinite(law) and math.isfinite(phase)):  # astype(int)'s own conversion
            info = self._legs_info(reward_info)
            for key in _PER_LEG_INFO:
                info[key] = _per_leg(info[key], fresh=True)
            return info
        foot = last[layout.L_FOOT : layout.L_FOOT + 3].copy()
        ref = row[layout.R_POS : layout.R_POS + 3].copy()
        err = ref - foot
        error_x, error_y, error_z = err.tolist()
        info = dict(reward_info)
        info["foot_error"] = err
        info["foot_error_x"] = error_x
        info["foot_error_y"] = error_y
        info["foot_error_z"] = error_z
        info["foot_position"] = foot
        info["foot_reference"] = ref
        info["active_law"] = -1.0 if math.isnan(blend) else float(blend)
        info["decided_law"] = int(law)
        info["dsmt_masses"] = last[layout.L_MASSES : layout.L_MASSES + 4].copy()
        info["phase"] = int(phase)
        info["contact"] = bool(self.data.sensordata[self._force_adr0] > 0.0)
        info["switches"] = int(self._switches[0])
        return info

    def close(self):
        """Free the rendering contexts and drop the viewers (a later render makes new ones)."""
        super().close()
        renderer = self.mujoco_renderer
        if renderer is not None:
            renderer._viewers.clear()
            renderer.viewer = None


def _expand_layout(layout: tuple, scenario: Settings) -> Settings:
    """An env's settings in signature order: each Setting of ``layout`` as it is, each name of
    a scenario group as that group's settings, and the scenario's groups that are not named
    after the last one that is (a new group of the scenario reaches every env)."""
    named = {item for item in layout if isinstance(item, str)}
    unknown = named - {s.group for s in scenario}
    if unknown:
        raise ValueError(f"ARGUMENT_LAYOUT names no scenario group {sorted(unknown)}")
    last = max(i for i, item in enumerate(layout) if isinstance(item, str))
    rest = [s for s in scenario if s.group not in named]
    out: list[Setting] = []
    for i, item in enumerate(layout):
        out.extend(scenario.group(item) if isinstance(item, str) else (item,))
        if i == last:
            out.extend(rest)
    return Settings(out)


# the entries of HybridControlEnv._legs_info that are one leg's value for a single leg
_PER_LEG_INFO = (
    "foot_error",
    "foot_position",
    "foot_reference",
    "active_law",
    "decided_law",
    "dsmt_masses",
    "phase",
    "contact",
    "switches",
)


def _per_leg(values: np.ndarray, fresh: bool = False):
    """A per-leg array (n_legs, ...) as the single leg's value when there is one leg; a copy
    (``fresh``: ``values`` is a new array nobody else holds, returned as it is)."""
    if values.shape[0] == 1:
        one = values[0]
        return one.item() if one.ndim == 0 else one.copy()
    return values if fresh else values.copy()
