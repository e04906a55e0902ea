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

The argument checks :func:`check_number`, :func:`check_int` and :func:`check_choice` are shared
with the envs: numbers are ints or floats (numpy's too), never bools or strings, and an error
names the allowed range.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from collections.abc import Mapping
from dataclasses import dataclass

import mujoco
import numpy as np

from hexapod_env.realism import EpisodeRealism, Realism, RealismParams
from hexapod_env.robot import ContactParams
from hexapod_env.sensors import ForceSensorModel, ProximitySensorModel
from hexapod_env.terrain import TERRAINS, TerrainParams, randomize_terrain

__all__ = [
    "REALISM_KWARGS",
    "Scenario",
    "ScenarioRuntime",
    "check_choice",
    "check_int",
    "check_number",
]


# --- argument checks ---------------------------------------------------------------------------
def check_choice(name: str, value, allowed) -> None:
    """Raise ``ValueError`` naming the allowed values unless ``value`` is one of them."""
    if value not in allowed:
        raise ValueError(f"{name} must be one of {tuple(allowed)}, got {value!r}")


def check_number(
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


def check_int(name: str, value, minimum: int, maximum: int | None = None) -> int:
    """``value`` as an int if it is an integer (not a bool, float or string) in the range."""
    ok = isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_))
    if not (ok and minimum <= value and (maximum is None or value <= maximum)):
        allowed = f">= {minimum}" if maximum is None else f"in [{minimum}, {maximum}]"
        raise ValueError(f"{name} must be an int {allowed}, got {value!r}")
    return int(value)


# env kwarg -> hexapod_env.realism.RealismParams field (renamed where an env kwarg of the same name
# already means something else: payload_kg is the rail's platform, ground_stiffness the contact)
REALISM_KWARGS = {
    "mass_error": "mass_error",
    "inertia_error": "inertia_error",
    "length_error": "length_error",
    "payload_range": "payload_kg",
    "joint_friction": "joint_friction",
    "joint_damping": "joint_damping",
    "actuator_lag": "actuator_lag",
    "actuator_delay_ticks": "actuator_delay_ticks",
    "sensor_latency_ticks": "sensor_latency_ticks",
    "encoder_resolution": "encoder_resolution",
    "ground_stiffness_range": "ground_stiffness",
    "ground_damping_range": "ground_damping",
}


@dataclass(frozen=True)
class Scenario:
    """The shared scenario arguments of the envs (see each env's Arguments table).

    Checked at construction (``ValueError`` naming the allowed range); numbers are stored as
    floats, ranges as ``(lo, hi)`` tuples (lists are accepted). ``push_target`` is a name the
    env resolves to one of its bodies (the env checks it against its own targets).
    """

    terrain: str = "flat"
    roughness: float = 0.015
    step_height: float = 0.03
    ground_stiffness: float = 5000.0
    ground_damping: float = 141.0
    ground_friction: float = 1.0
    force_noise_std: float = 0.0
    proximity_noise_std: float = 0.0
    proximity_error_amplitude: float = 0.002
    push_force: float = 0.0
    push_probability: float = 0.5
    push_duration: float = 0.1
    push_target: str = "foot"
    mass_randomization: float = 0.0
    friction_randomization: float = 0.0
    # model error and realism (hexapod_env.realism.RealismParams, via REALISM_KWARGS)
    mass_error: float = 0.0
    inertia_error: float = 0.0
    length_error: float = 0.0
    payload_range: tuple[float, float] = (0.0, 0.0)
    joint_friction: tuple[float, float] = (0.0, 0.0)
    joint_damping: tuple[float, float] = (0.0, 0.0)
    actuator_lag: float = 0.0
    actuator_delay_ticks: int = 0
    sensor_latency_ticks: int = 0
    encoder_resolution: float = 0.0
    ground_stiffness_range: tuple[float, float] | None = None
    ground_damping_range: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        check_choice("terrain", self.terrain, TERRAINS)
        positive = ("roughness", "step_height", "ground_stiffness", "ground_damping")
        for name in (*positive, "ground_friction", "push_duration"):
            set_(self, name, check_number(name, getattr(self, name), 0, True))
        for name in (
            "force_noise_std",
            "proximity_noise_std",
            "proximity_error_amplitude",
            "push_force",
            "push_probability",
        ):
            set_(self, name, check_number(name, getattr(self, name)))
        for name in ("mass_randomization", "friction_randomization"):
            # a factor U(1 - r, 1 + r) must stay positive
            set_(self, name, check_number(name, getattr(self, name), 0, False, 1.0, True))
        if not isinstance(self.push_target, str):
            raise ValueError(f"push_target must be a str, got {self.push_target!r}")
        realism = self._realism_params()
        for kwarg, field in REALISM_KWARGS.items():  # the checked, normalised values
            set_(self, kwarg, getattr(realism, field))

    def _realism_params(self) -> RealismParams:
        values = {field: getattr(self, kwarg) for kwarg, field in REALISM_KWARGS.items()}
        try:
            return RealismParams(**values)
        except ValueError as exc:  # name the env kwarg, not the RealismParams field
            message = str(exc)
            for kwarg, field in REALISM_KWARGS.items():
                if kwarg != field and message.startswith(field + " "):
                    message = kwarg + message[len(field) :]
            raise ValueError(message) from None

    # --- conversion ------------------------------------------------------------------------------
    @classmethod
    def names(cls) -> tuple[str, ...]:
        """The scenario's kwargs, in declaration order."""
        return tuple(f.name for f in dataclasses.fields(cls))

    @classmethod
    def from_kwargs(cls, kwargs: Mapping) -> Scenario:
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
        return TerrainParams(roughness=self.roughness, step_height=self.step_height)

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
        scenario: Scenario,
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
        self._nominal_mass = model.body_mass.copy()
        self._nominal_inertia = model.body_inertia.copy()
        self._nominal_friction = model.geom_friction.copy()
        self.realism = Realism(scenario.realism, simulation)
        self.push_left = 0
        self.push = np.zeros(6)
        self.episode_realism: EpisodeRealism | None = None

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
        if s.terrain != "flat":
            randomize_terrain(model, s.terrain, rng, self.terrain_params)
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
