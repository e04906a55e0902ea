"""The robot-agnostic scenario of the project's envs, in one place: what the world does to a robot.

:class:`Scenario` holds the arguments every env shares (terrain, ground contact, sensor models,
pushes, mass and friction randomisation, model error and realism), checks them, and converts
to and from env kwargs (:meth:`Scenario.from_kwargs`, :meth:`Scenario.to_kwargs`): an env's
constructor takes the scenario's kwargs under the same names and defaults. What depends on the
robot stays with its env (the leg's mount, gait and reset noise, and the checks that need its
workspace, such as a terrain that must not reach the foot's start).

:class:`ScenarioRuntime` applies one scenario to one env's model and simulation, episode after
episode, drawing everything from the env's seeded generator (``np_random``), in this order at
each reset: segment masses, foot friction, terrain (:meth:`ScenarioRuntime.randomize`); then,
after the env's own draws (its start state), model error and realism
(:meth:`ScenarioRuntime.apply_realism`, :class:`hexapod_env.realism.Realism`). An effect that is
off draws nothing, so turning realism on leaves the terrain, masses and start of a seed as they
were. Pushes are drawn before each agent step (:meth:`ScenarioRuntime.before_step`).

Each setting is declared once in :data:`SETTINGS` (:class:`hexapod_env.settings.Setting`: name,
default, allowed values, unit, doc line): :class:`Scenario`'s fields, defaults and checks, both
envs' signatures and their Arguments tables come from there. The argument checks
:func:`check_number`, :func:`check_int` and :func:`check_choice` (from
:mod:`hexapod_env.settings`) are shared with the envs: numbers are ints or floats (numpy's
too), never bools or strings, and an error names the allowed range.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar

import mujoco
import numpy as np

from hexapod_env.realism import EpisodeRealism, Realism, RealismParams
from hexapod_env.realism import allowed as realism_allowed
from hexapod_env.robot import ContactParams
from hexapod_env.sensors import ForceSensorModel, ProximitySensorModel
from hexapod_env.settings import (
    Choice,
    Flag,
    Number,
    Optional,
    Setting,
    Settings,
    Text,
    check_choice,
    check_int,
    check_number,
)
from hexapod_env.terrain import (
    MAX_SLOPE_DEG,
    MAX_STAIR_HEIGHT,
    STAIR_DEPTH_RANGE,
    STAIR_STEPS,
    TERRAINS,
    TerrainParams,
    randomize_terrain,
)

__all__ = [
    "MAX_GROUND_STIFFNESS",
    "MIN_GROUND_STIFFNESS",
    "REALISM_KWARGS",
    "SETTINGS",
    "RealismField",
    "Scenario",
    "ScenarioRuntime",
    "check_choice",
    "check_int",
    "check_number",
    "scenario_class",
]


# --- the declarations ----------------------------------------------------------------------------
# ground_stiffness's accepted range (docs/physics_integrity.md, "Ground stiffness"): MuJoCo's
# direct solref makes the contact x'' = (1 - d) a0 - k x - c x' per unit effective mass (d the
# solimp impedance, a0 the acceleration the load alone would give): a load sinks the foot by
# (1 - d) a0 / k, reached in about c / k when overdamped. Below 100 1/s^2 that is over a
# centimetre under a hexapod stance foot and seconds to settle at the default damping (1e-9 is a
# pure damper: the foot sinks at (1 - d) a0 / c for the whole episode); above 1e6 (sqrt(k) dt
# > 1 at the 1 ms step) the integration breaks down (measured: a 2 kg ball on 1e7 is ejected,
# the leg diverges at 1e12); 1e6 is also the realism draw's bound (`ground_stiffness_range`)
MIN_GROUND_STIFFNESS = 100.0  # 1/s^2
MAX_GROUND_STIFFNESS = 1e6  # 1/s^2


@dataclass(frozen=True)
class RealismField:
    """A setting that is a field of :class:`~hexapod_env.realism.RealismParams` (under the env
    kwarg's name, :data:`REALISM_KWARGS`): checked, normalised and bounded there."""

    field: str

    @property
    def annotation(self) -> str:
        # the annotation's text (the module postpones annotations)
        return str({f.name: f.type for f in dataclasses.fields(RealismParams)}[self.field])

    def __call__(self, name: str, value):
        try:
            params = RealismParams(**{self.field: value})
        except ValueError as exc:  # name the env kwarg, not the RealismParams field
            message = str(exc)
            if name != self.field and message.startswith(self.field + " "):
                message = name + message[len(self.field) :]
            raise ValueError(message) from None
        return getattr(params, self.field)

    def allowed(self) -> str:
        return realism_allowed(self.field)[0]


def _realism(name: str, field: str, doc: str) -> Setting:
    default = {f.name: f.default for f in dataclasses.fields(RealismParams)}[field]
    unit = realism_allowed(field)[1]
    return Setting(name, default, doc, RealismField(field), unit, "realism")


# the scenario's settings, in the order of the envs' kwargs; an env adds notes and its own
# defaults (Setting.but) where the robot changes them
SETTINGS = Settings(
    (
        Setting(
            "terrain",
            "flat",
            "the ground: flat, a rough heightfield (redrawn at every reset), a step (an "
            "obstacle, its height drawn at every reset), a slope or stairs (uphill ahead of a "
            "walking robot), or mixed (one of rough, step, slope, stairs drawn at every reset); "
            "docs/terrain.md",
            Choice(TERRAINS),
            group="terrain",
        ),
        Setting(
            "roughness",
            0.015,
            "height range of the rough terrain (+-)",
            Number(0, True),
            "m",
            "terrain",
        ),
        Setting(
            "step_height",
            0.03,
            "largest height of the step terrain",
            Number(0, True),
            "m",
            "terrain",
        ),
        Setting(
            "slope_deg",
            10.0,
            "incline of the slope terrain (uphill along the walk)",
            Number(0, True, MAX_SLOPE_DEG),
            "deg",
            "terrain",
        ),
        Setting(
            "stair_height",
            0.05,
            f"rise of each of the stairs' {STAIR_STEPS} steps",
            Number(0, True, MAX_STAIR_HEIGHT),
            "m",
            "terrain",
        ),
        Setting(
            "stair_depth",
            0.3,
            "tread depth of the stairs",
            Number(STAIR_DEPTH_RANGE[0], False, STAIR_DEPTH_RANGE[1]),
            "m",
            "terrain",
        ),
        Setting(
            "terrain_level",
            None,
            "curriculum level of the `terrain` kind: 0 flat ... 1 its hardest documented "
            "setting (level x rough 0.05 m, step 0.05 m, slope 20 deg, stairs 0.10 m; "
            "`hexapod_env.terrain.LEVEL_SCALE`), in place of `roughness`, `step_height`, "
            "`slope_deg` or `stair_height` (`mixed`: all four); changeable between episodes "
            "(`reset(options=...)`, `set_curriculum`); None: the kind's own kwargs",
            Optional(Number(0.0, False, 1.0)),
            group="terrain",
        ),
        Setting(
            "ground_stiffness",
            5000.0,
            "foot-ground contact stiffness k of the spring-damper (Eq. 12, `ContactParams`) per "
            "kg of effective mass: a load F sinks the foot (1 - d) F / (m_eff k), d = 0.95, in "
            f"~c / k; below {MIN_GROUND_STIFFNESS:g} the ground gives way, above "
            f"{MAX_GROUND_STIFFNESS:g} the 1 ms step cannot resolve it",
            Number(MIN_GROUND_STIFFNESS, False, MAX_GROUND_STIFFNESS),
            "1/s^2",
            "contact",
        ),
        Setting(
            "ground_damping",
            141.0,
            "foot-ground contact damping c (Eq. 12, `ContactParams`)",
            Number(0, True),
            "1/s",
            "contact",
        ),
        Setting(
            "ground_friction",
            1.0,
            "foot-ground friction coefficient",
            Number(0, True),
            group="contact",
        ),
        Setting(
            "shank_collision",
            True,
            "the femur and tibia collide with the terrain (capsules: "
            "`hexapod_env.assets.add_shank_collision`); False: only the feet touch the ground",
            Flag(),
            group="contact",
        ),
        Setting(
            "force_noise_std",
            0.0,
            "white noise on the foot force sensor",
            Number(),
            "N",
            "sensors",
        ),
        Setting(
            "proximity_noise_std",
            0.0,
            "white noise on the foot proximity sensor",
            Number(),
            "m",
            "sensors",
        ),
        Setting(
            "proximity_error_amplitude",
            0.002,
            "the paper's sinusoidal proximity error",
            Number(),
            "m",
            "sensors",
        ),
        Setting(
            "push_force",
            0.0,
            "magnitude of random pushes (0: none)",
            Number(),
            "N",
            "push",
        ),
        Setting(
            "push_probability",
            0.5,
            "pushes started per second (Poisson)",
            Number(),
            "1/s",
            "push",
        ),
        Setting("push_duration", 0.1, "how long a push lasts", Number(0, True), "s", "push"),
        Setting(
            "push_target",
            "foot",
            "the body the pushes act on, one of the env's `PUSH_TARGETS`",
            Text(),
            group="push",
        ),
        Setting(
            "mass_randomization",
            0.0,
            "r: segment masses (and inertias) x U(1 - r, 1 + r) per reset; the controller keeps "
            "the nominal model",
            Number(0, False, 1.0, True),  # a factor U(1 - r, 1 + r) must stay positive
            group="randomization",
        ),
        Setting(
            "friction_randomization",
            0.0,
            "r: foot friction x U(1 - r, 1 + r) per reset",
            Number(0, False, 1.0, True),
            group="randomization",
        ),
        # model error and realism (hexapod_env.realism.RealismParams, via REALISM_KWARGS)
        _realism(
            "mass_error",
            "mass_error",
            "model error e: the controller's link masses x (1 + U(-e, e)) per link and "
            "episode; the plant keeps the true ones",
        ),
        _realism(
            "inertia_error",
            "inertia_error",
            "model error e: the controller's bar moments x (1 + U(-e, e)) per segment and episode",
        ),
        _realism(
            "length_error",
            "length_error",
            "model error e: the controller's l_i, r_i x (1 + U(-e, e)) (FK, Jacobian, the "
            "reference's IK, f_hat)",
        ),
        _realism(
            "payload_range",
            "payload_kg",
            "a point mass U(lo, hi) at each foot, in the plant only (unknown to the controller)",
        ),
        _realism(
            "joint_friction",
            "joint_friction",
            "MuJoCo `frictionloss` += U(lo, hi) per joint and episode",
        ),
        _realism(
            "joint_damping",
            "joint_damping",
            "MuJoCo `damping` += U(lo, hi) per joint and episode",
        ),
        _realism(
            "actuator_lag",
            "actuator_lag",
            "first-order lag time constant on the applied torque",
        ),
        _realism("actuator_delay_ticks", "actuator_delay_ticks", "dead time on the torque"),
        _realism(
            "sensor_latency_ticks",
            "sensor_latency_ticks",
            "the controller reads the joints, force and proximity of that many ticks ago",
        ),
        _realism(
            "encoder_resolution",
            "encoder_resolution",
            "joint angles measured rounded to this step",
        ),
        _realism(
            "ground_stiffness_range",
            "ground_stiffness",
            "foot-ground contact stiffness drawn U(lo, hi) per episode; None: `ground_stiffness`",
        ),
        _realism(
            "ground_damping_range",
            "ground_damping",
            "foot-ground contact damping drawn U(lo, hi) per episode; None: `ground_damping`",
        ),
    )
)

# env kwarg -> hexapod_env.realism.RealismParams field (renamed where an env kwarg of the same name
# already means something else: payload_kg is the rail's platform, ground_stiffness the contact)
REALISM_KWARGS = {s.name: s.rule.field for s in SETTINGS.group("realism")}


class _ScenarioMethods:
    """What every scenario class does (:func:`scenario_class` adds the declared fields)."""

    SETTINGS: ClassVar[Settings]

    if TYPE_CHECKING:  # the fields scenario_class declares, which a type checker cannot see

        def __getattr__(self, name: str) -> Any: ...

    def __post_init__(self) -> None:
        for setting in self.SETTINGS:  # in declaration order; the checked, normalised values
            object.__setattr__(self, setting.name, setting.check(getattr(self, setting.name)))

    def _realism_params(self) -> RealismParams:
        values = {field: getattr(self, kwarg) for kwarg, field in REALISM_KWARGS.items()}
        return RealismParams(**values)

    # --- conversion ------------------------------------------------------------------------------
    @classmethod
    def names(cls) -> tuple[str, ...]:
        """The scenario's kwargs, in declaration order."""
        return cls.SETTINGS.names()

    @classmethod
    def from_kwargs(cls, kwargs: Mapping):
        """A scenario from env kwargs (missing ones take their defaults); an unknown name raises
        ``TypeError`` listing the scenario's kwargs."""
        unknown = sorted(set(kwargs) - set(cls.names()))
        if unknown:
            raise TypeError(f"unknown scenario kwargs {unknown}; the scenario takes {cls.names()}")
        return cls(**kwargs)

    def to_kwargs(self) -> dict:
        """The env kwargs of this scenario (``Scenario.from_kwargs(s.to_kwargs()) == s``)."""
        return {name: getattr(self, name) for name in self.names()}

    # --- what the scenario builds ----------------------------------------------------------------
    @property
    def terrain_params(self) -> TerrainParams:
        return TerrainParams(
            roughness=self.roughness,
            step_height=self.step_height,
            slope_deg=self.slope_deg,
            stair_height=self.stair_height,
            stair_depth=self.stair_depth,
        )

    @property
    def contact(self) -> ContactParams:
        return ContactParams(
            stiffness=self.ground_stiffness,
            damping=self.ground_damping,
            friction=self.ground_friction,
        )

    @property
    def realism(self) -> RealismParams:
        """Model error and realism as :class:`~hexapod_env.realism.RealismParams`."""
        return self._realism_params()

    def force_model(self) -> ForceSensorModel:
        return ForceSensorModel(noise_std=self.force_noise_std)

    def proximity_model(self, foot_radius: float) -> ProximitySensorModel:
        return ProximitySensorModel(
            amplitude=self.proximity_error_amplitude,
            noise_std=self.proximity_noise_std,
            foot_radius=foot_radius,
        )


def scenario_class(settings: Settings, name: str = "Scenario", doc: str | None = None) -> type:
    """A frozen dataclass with one field per setting (its default), checked at construction by
    the settings, with :class:`Scenario`'s methods: how :class:`Scenario` is built from
    :data:`SETTINGS` (and how a test builds one with a setting more)."""
    namespace = {
        "__annotations__": {s.name: s.annotation for s in settings},
        **{s.name: s.default for s in settings},
        "SETTINGS": settings,
        "__module__": __name__,
        "__qualname__": name,
        "__doc__": doc,
    }
    return dataclass(frozen=True)(type(name, (_ScenarioMethods,), namespace))


Scenario = scenario_class(
    SETTINGS,
    doc="""The shared scenario arguments of the envs, one field per declaration of
    :data:`SETTINGS` (see each env's Arguments table).

    Checked at construction by the declarations (``ValueError`` naming the allowed range);
    numbers are stored as floats, ranges as ``(lo, hi)`` tuples (lists are accepted).
    ``push_target`` is a name the env resolves to one of its bodies (the env checks it against
    its own targets).
    """,
)


class ScenarioRuntime:
    """Applies a :class:`Scenario` to one simulation, episode after episode.

    Args:
        scenario: the scenario.
        simulation: the env's :class:`~hexapod_env.simulation.LegSimulation` (its model, data
            and controller).
        segment_bodies: body ids whose mass and inertia ``mass_randomization`` scales (one
            factor each).
        foot_geoms: geom ids whose sliding friction ``friction_randomization`` scales.
        push_body: body id the pushes act on.
        push_axes: world axes of the push direction (a random direction in their plane).
        terrain_params: the terrain's shape to redraw at every reset (None: the scenario's
            :attr:`Scenario.terrain_params`; an env whose terrain covers more ground passes
            its own, with the scenario's ``roughness`` and ``step_height``).

    The nominal masses, inertias and friction are recorded here; the randomisation starts from
    them at every reset (the controller keeps its nominal model).
    """

    def __init__(
        self,
        scenario: _ScenarioMethods,  # a Scenario (a class made by scenario_class)
        simulation,
        *,
        segment_bodies,
        foot_geoms,
        push_body: int,
        push_axes: tuple[int, int] = (0, 2),
        terrain_params: TerrainParams | None = None,
    ):
        self.scenario = scenario
        self.simulation = simulation
        model = simulation.model
        self._segments = np.asarray(segment_bodies, dtype=int)
        self._feet = np.asarray(foot_geoms, dtype=int)
        self._push_body = int(push_body)
        self._push_axes = push_axes
        self.terrain_params = scenario.terrain_params if terrain_params is None else terrain_params
        if scenario.terrain_level is not None and self.terrain_params.climb_x_range is None:
            raise ValueError(
                "terrain_level is a walking robot's curriculum (the Hexapod envs); this env's "
                "terrain takes roughness and step_height: terrain_level must be None"
            )
        self._nominal_mass = model.body_mass.copy()
        self._nominal_inertia = model.body_inertia.copy()
        self._nominal_friction = model.geom_friction.copy()
        self.realism = Realism(scenario.realism, simulation)
        self.push_left = 0
        self.push = np.zeros(6)
        self.episode_realism: EpisodeRealism | None = None
        self.episode_terrain = scenario.terrain  # the kind of the episode (set at each reset)

    @property
    def nominal_mass(self) -> np.ndarray:
        return self._nominal_mass

    @property
    def push_active(self) -> bool:
        """Whether a push acts during the current agent step."""
        return self.push_left > 0

    def randomize(self, rng: np.random.Generator) -> None:
        """Start an episode: masses, friction and terrain drawn from ``rng``; no push."""
        s = self.scenario
        model = self.simulation.model
        model.body_mass[:] = self._nominal_mass
        model.body_inertia[:] = self._nominal_inertia
        model.geom_friction[:] = self._nominal_friction
        if s.mass_randomization > 0:
            r = s.mass_randomization
            scale = rng.uniform(1 - r, 1 + r, size=len(self._segments))
            model.body_mass[self._segments] *= scale
            model.body_inertia[self._segments] *= scale[:, None]
        if s.friction_randomization > 0:
            r = s.friction_randomization
            model.geom_friction[self._feet, 0] *= rng.uniform(1 - r, 1 + r, size=len(self._feet))
        if s.terrain != "flat":  # the episode's kind ("mixed" draws one)
            self.episode_terrain = randomize_terrain(model, s.terrain, rng, self.terrain_params)
        self.push_left = 0
        self.simulation.data.xfrc_applied[:] = 0.0

    def apply_realism(self, rng: np.random.Generator) -> EpisodeRealism:
        """Draw and apply the episode's model error and realism (before the simulation's
        reset: the reference's IK uses the controller's model); returns the drawn values."""
        self.episode_realism = self.realism.reset(rng)
        return self.episode_realism

    def before_step(self, rng: np.random.Generator, dt: float) -> None:
        """Pushes: one starts with probability ``push_probability`` x dt when none acts, in a
        random direction of the push plane, and lasts ``push_duration``."""
        s = self.scenario
        if s.push_force <= 0:
            return
        xfrc = self.simulation.data.xfrc_applied
        if self.push_left <= 0 and rng.uniform() < s.push_probability * dt:
            angle = rng.uniform(0, 2 * np.pi)
            push = np.zeros(6)
            push[self._push_axes[0]], push[self._push_axes[1]] = np.cos(angle), np.sin(angle)
            self.push = push * s.push_force
            self.push_left = max(1, round(s.push_duration / dt))
        if self.push_left > 0:
            xfrc[self._push_body] = self.push
            self.push_left -= 1
        else:
            xfrc[self._push_body] = 0.0


def upload_heightfield(model: mujoco.MjModel, renderer) -> None:
    """Tell the live render contexts of a Gymnasium ``MujocoRenderer`` that the heightfield
    ``terrain`` changed (a rough terrain is redrawn at every reset)."""
    hid = model.hfield("terrain").id
    for viewer in getattr(renderer, "_viewers", {}).values():
        con = getattr(viewer, "con", None)
        if con is not None:
            mujoco.mjr_uploadHField(model, con, hid)
