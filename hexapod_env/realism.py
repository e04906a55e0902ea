"""Model error and realism: what separates the simulated leg from the ideal the controller assumes.

Out of the box the simulation is ideal: the dynamic law's H, C, G equal MuJoCo's, the joints
are frictionless, torque is applied the tick it is commanded and the controller reads exact
angles. :class:`RealismParams` holds independent magnitudes for what a real leg adds, all zero
(off) by default:

========================  ==========================================================  =========
field                     effect (drawn per episode from the reset generator)         allowed
========================  ==========================================================  =========
``mass_error``            controller's m_i = nominal x (1 + U(-e, e)), per link       [0, 0.5]
``inertia_error``         controller's bar moments x (1 + U(-e, e)), per segment      [0, 0.5]
``length_error``          controller's l_i, r_i x (1 + U(-e, e)), per link (FK,       [0, 0.1]
                          Jacobian, IK of the joint reference, f_hat)
``payload_kg``            (lo, hi): a point mass U(lo, hi) kg at each foot, in the    0..20 kg
                          plant only (unknown to the controller)
``joint_friction``        (lo, hi): MuJoCo ``dof_frictionloss`` += U(lo, hi) N m,     0..50
                          per joint
``joint_damping``         (lo, hi): ``dof_damping`` += U(lo, hi) N m s/rad, per joint 0..50
``actuator_lag``          first-order lag time constant on the torque, s              [0, 0.1]
``actuator_delay_ticks``  dead time on the torque, physics ticks                      0..100
``sensor_latency_ticks``  joint, force, proximity readings this many ticks old        0..100
``encoder_resolution``    joint angles measured rounded to this step, rad             [0, 0.01]
``ground_stiffness``      None or (lo, hi): foot-ground contact stiffness, MuJoCo     (0, 1e6]
                          direct ``solref`` -k, 1/s^2 (N/m per kg of effective mass)
``ground_damping``        None or (lo, hi): contact damping -b, 1/s                   (0, 1e4]
========================  ==========================================================  =========

Model error is on the *controller* (its :class:`~hexapod_env.robot.LegParams` differ from the
plant's; only the dynamic law and the kinematic law's FK/Jacobian use them), friction, damping,
payload and ground on the *plant* (the MjModel), lag, dead time, latency and quantisation in
the compiled 1 kHz loop (:meth:`hexapod_env.simulation.LegSimulation.set_signal_chain`).

Use: build one :class:`Realism` per simulation (it records the model's nominal values), then at
every episode, after any other randomisation of the model and before
:meth:`~hexapod_env.simulation.LegSimulation.reset`, call :meth:`Realism.reset` with the
episode's generator. A magnitude that is zero draws nothing from the generator and writes
nothing, so all-zero parameters leave every trajectory (and the generator's stream) unchanged.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, fields

import mujoco
import numpy as np

from hexapod_env.robot import ContactParams, LegParams
from hexapod_env.simulation import LegSimulation

__all__ = [
    "ControllerModel",
    "EpisodeRealism",
    "Realism",
    "RealismParams",
    "allowed",
    "draw_episode",
]


@dataclass(frozen=True)
class ControllerModel(LegParams):
    """Leg parameters with a factor on each segment's bar moments: a controller's model whose
    inertias are wrong independently of its masses (:meth:`inertia` is scaled)."""

    inertia_scale1: float = 1.0
    inertia_scale2: float = 1.0
    inertia_scale3: float = 1.0

    def inertia(self, segment: int) -> np.ndarray:
        moments = super().inertia(segment)
        return moments * getattr(self, f"inertia_scale{segment}")


_MAGNITUDES = {  # name: (upper bound, unit)
    "mass_error": (0.5, "relative"),
    "inertia_error": (0.5, "relative"),
    "length_error": (0.1, "relative"),
    "actuator_lag": (0.1, "s"),
    "encoder_resolution": (0.01, "rad"),
}
_RANGES = {  # name: (upper bound, unit); (lo, hi) with 0 <= lo <= hi <= upper
    "payload_kg": (20.0, "kg"),
    "joint_friction": (50.0, "N m"),
    "joint_damping": (50.0, "N m s/rad"),
}
_OPTIONAL_RANGES = {  # None or (lo, hi) with 0 < lo <= hi <= upper
    "ground_stiffness": (1e6, "1/s^2"),
    "ground_damping": (1e4, "1/s"),
}
_TICKS = {"actuator_delay_ticks": 100, "sensor_latency_ticks": 100}


@dataclass(frozen=True)
class RealismParams:
    """Independent error magnitudes, all off by default; see the module docstring's table.

    Ranges are (lo, hi) pairs (lists are accepted, e.g. from YAML); a draw is uniform in them.
    """

    mass_error: float = 0.0
    inertia_error: float = 0.0
    length_error: float = 0.0
    payload_kg: tuple[float, float] = (0.0, 0.0)
    joint_friction: tuple[float, float] = (0.0, 0.0)
    joint_damping: tuple[float, float] = (0.0, 0.0)
    actuator_lag: float = 0.0
    actuator_delay_ticks: int = 0
    sensor_latency_ticks: int = 0
    encoder_resolution: float = 0.0
    ground_stiffness: tuple[float, float] | None = None
    ground_damping: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        for name, (upper, unit) in _MAGNITUDES.items():
            value = getattr(self, name)
            if not (_is_number(value) and 0.0 <= value <= upper):
                raise ValueError(f"{name} must be a number in [0, {upper}] ({unit}), got {value!r}")
        for name, upper in _TICKS.items():
            value = getattr(self, name)
            if not (isinstance(value, (int, np.integer)) and not isinstance(value, bool)):
                raise ValueError(f"{name} must be an int in [0, {upper}] ticks, got {value!r}")
            if not 0 <= value <= upper:
                raise ValueError(f"{name} must be an int in [0, {upper}] ticks, got {value!r}")
        for name, (upper, unit) in _RANGES.items():
            object.__setattr__(self, name, _range(name, getattr(self, name), 0.0, upper, unit))
        for name, (upper, unit) in _OPTIONAL_RANGES.items():
            value = getattr(self, name)
            if value is not None:
                value = _range(name, value, 0.0, upper, unit, positive=True)
            object.__setattr__(self, name, value)

    @property
    def is_ideal(self) -> bool:
        """True when every effect is off (the default)."""
        return self == RealismParams()

    @property
    def model_error(self) -> bool:
        """True when the controller's model differs from the plant's."""
        return self.mass_error > 0 or self.inertia_error > 0 or self.length_error > 0

    @property
    def signal_chain(self) -> dict:
        """Keyword arguments of :meth:`LegSimulation.set_signal_chain`."""
        return {
            "actuator_lag": float(self.actuator_lag),
            "actuator_delay_ticks": int(self.actuator_delay_ticks),
            "sensor_latency_ticks": int(self.sensor_latency_ticks),
            "encoder_resolution": float(self.encoder_resolution),
        }


def allowed(field: str) -> tuple[str, str]:
    """(what :class:`RealismParams` allows for ``field``, in words; its unit): the envs'
    Arguments tables read the bounds from here."""
    if field in _MAGNITUDES:
        upper, unit = _MAGNITUDES[field]
        return f"[0, {upper:g}]", unit
    if field in _TICKS:
        return f"[0, {_TICKS[field]}]", "ticks"
    if field in _RANGES:
        upper, unit = _RANGES[field]
        return f"(lo, hi), 0 <= lo <= hi <= {upper:g}", unit
    upper, unit = _OPTIONAL_RANGES[field]
    return f"None or (lo, hi), 0 < lo <= hi <= {upper:g}".replace("e+0", "e"), unit


def _is_number(value) -> bool:
    return (
        isinstance(value, (int, float, np.integer, np.floating))
        and not isinstance(value, bool)
        and math.isfinite(value)
    )


def _range(name, value, lower, upper, unit, positive=False) -> tuple[float, float]:
    kind = "0 < lo" if positive else f"{lower} <= lo"
    message = f"{name} must be a pair (lo, hi) with {kind} <= hi <= {upper} ({unit}), got {value!r}"
    try:
        lo, hi = value
    except (TypeError, ValueError):
        raise ValueError(message) from None
    if not (_is_number(lo) and _is_number(hi)):
        raise ValueError(message)
    if not ((lo > lower if positive else lo >= lower) and lo <= hi <= upper):
        raise ValueError(message)
    return (float(lo), float(hi))


@dataclass(frozen=True)
class EpisodeRealism:
    """One episode's drawn values (what :meth:`Realism.apply` writes).

    ``controller_params``: the controller's model (the nominal one when there is no model
    error); ``payload_kg`` (n_legs,); ``joint_friction``, ``joint_damping`` (n_legs, 3) added to
    the nominal values, or None; ``ground_solref`` (n_legs, 2) MuJoCo direct solref (-k, -b) of
    each foot, or None; ``signal_chain``: keyword arguments of ``set_signal_chain``.
    """

    controller_params: LegParams
    payload_kg: np.ndarray | None
    joint_friction: np.ndarray | None
    joint_damping: np.ndarray | None
    ground_solref: np.ndarray | None
    signal_chain: dict

    def as_dict(self) -> dict:
        """JSON-friendly summary (for logs and env ``info``)."""
        out = {f.name: getattr(self, f.name) for f in fields(self)}
        p = self.controller_params
        out["controller_params"] = {f.name: getattr(p, f.name) for f in fields(p)}
        for key, value in out.items():
            if isinstance(value, np.ndarray):
                out[key] = value.tolist()
        return out


def draw_episode(
    params: RealismParams,
    rng: np.random.Generator,
    nominal: LegParams = LegParams(),
    n_legs: int = 1,
    ground: tuple[float, float] | None = None,
) -> EpisodeRealism:
    """Draw one episode's values from ``rng``.

    Draw order (each only when its magnitude is non-zero, so the off effects consume nothing):
    masses (3), inertias (3), lengths (3), payload (n_legs), joint friction (n_legs, 3), joint
    damping (n_legs, 3), ground stiffness (n_legs), ground damping (n_legs).

    Args:
        params: the magnitudes.
        rng: the episode's generator (the env's ``np_random``).
        nominal: the plant's leg parameters, which the errors are relative to.
        n_legs: legs of the simulation.
        ground: nominal (stiffness, damping) of the contact, used for the one of the two that
            has no range (default: :class:`hexapod_env.robot.ContactParams`).
    """
    controller_params = nominal
    if params.model_error:
        mass = _factors(rng, params.mass_error)
        inertia = _factors(rng, params.inertia_error)
        length = _factors(rng, params.length_error)
        values = {f.name: getattr(nominal, f.name) for f in fields(LegParams)}
        for i in range(3):
            values[f"m{i + 1}"] *= mass[i]
            values[f"l{i + 1}"] *= length[i]
            values[f"r{i + 1}"] *= length[i]
        controller_params = ControllerModel(
            **values,
            inertia_scale1=float(inertia[0]),
            inertia_scale2=float(inertia[1]),
            inertia_scale3=float(inertia[2]),
        )
    payload = _uniform(rng, params.payload_kg, (n_legs,))
    friction = _uniform(rng, params.joint_friction, (n_legs, 3))
    damping = _uniform(rng, params.joint_damping, (n_legs, 3))
    solref = None
    if params.ground_stiffness is not None or params.ground_damping is not None:
        if ground is None:
            ground = (ContactParams().stiffness, ContactParams().damping)
        k = _uniform(rng, params.ground_stiffness, (n_legs,), always=True, default=ground[0])
        b = _uniform(rng, params.ground_damping, (n_legs,), always=True, default=ground[1])
        solref = -np.column_stack([k, b])
    return EpisodeRealism(
        controller_params, payload, friction, damping, solref, params.signal_chain
    )


def _factors(rng, magnitude: float) -> np.ndarray:
    if magnitude <= 0:
        return np.ones(3)
    return 1.0 + rng.uniform(-magnitude, magnitude, size=3)


def _uniform(rng, bounds, shape, always=False, default=0.0):
    if bounds is None:
        return np.full(shape, default)
    lo, hi = bounds
    if hi <= 0 and not always:
        return None
    return rng.uniform(lo, hi, size=shape)


class Realism:
    """Applies :class:`RealismParams` to one simulation, episode after episode.

    Args:
        params: the magnitudes.
        simulation: the simulation (its model, controller and legs); its signal chain is set
            here, once.

    The constructor records the nominal values it will modify (joint friction and damping, the
    feet's solref, the shanks' centre of mass and inertia frame, the controller's model), so
    :meth:`apply` is idempotent for everything but the shank mass and inertia, which it adds
    the payload to: it takes them as they are (another randomisation may have rescaled them),
    unless they are still what it wrote at the last call, in which case it starts again from the
    values it found then.
    """

    def __init__(self, params: RealismParams, simulation: LegSimulation):
        if not isinstance(params, RealismParams):
            raise TypeError(f"params must be a RealismParams, got {type(params).__name__}")
        self.params = params
        self.simulation = simulation
        model = simulation.model
        self._dofs = np.array([leg.dof_adr for leg in simulation.legs])
        self._nominal_friction = model.dof_frictionloss[self._dofs].copy()
        self._nominal_damping = model.dof_damping[self._dofs].copy()
        prefixes = [leg.prefix for leg in simulation.legs]
        self._feet = np.array([model.geom(p + "foot").id for p in prefixes])
        self._nominal_solref = model.geom_solref[self._feet].copy()
        self._shanks = np.array([model.body(p + "tibia").id for p in prefixes])
        self._foot_points = model.site_pos[[leg.foot_site for leg in simulation.legs]].copy()
        self._nominal_ipos = model.body_ipos[self._shanks].copy()
        self._nominal_iquat = model.body_iquat[self._shanks].copy()
        self._base_mass = model.body_mass[self._shanks].copy()
        self._base_inertia = model.body_inertia[self._shanks].copy()
        # (mass, inertia) written by the last apply with a payload
        self._written: tuple[np.ndarray, np.ndarray] | None = None
        self._nominal_controller = simulation.controller.params
        self._nominal_plant = simulation.params
        ground = -self._nominal_solref[0]
        self._ground = (float(ground[0]), float(ground[1])) if np.all(ground > 0) else None
        simulation.set_signal_chain(**params.signal_chain)

    def draw(self, rng: np.random.Generator) -> EpisodeRealism:
        """One episode's values (see :func:`draw_episode`); the errors are relative to the
        plant's parameters, and without model error the controller keeps the model it had."""
        episode = draw_episode(
            self.params, rng, self._nominal_plant, self.simulation.n_legs, self._ground
        )
        if not self.params.model_error:
            episode = dataclasses.replace(episode, controller_params=self._nominal_controller)
        return episode

    def apply(self, episode: EpisodeRealism) -> None:
        """Write ``episode`` into the model, the controller and the simulation's signal chain.

        Call before :meth:`LegSimulation.reset` (the reference's IK uses the controller's model,
        and the reset clears the delay lines).
        """
        sim = self.simulation
        model = sim.model
        if episode.controller_params is not sim.controller.params:
            sim.controller.set_params(episode.controller_params)
        if episode.joint_friction is not None:
            model.dof_frictionloss[self._dofs] = self._nominal_friction + episode.joint_friction
        if episode.joint_damping is not None:
            model.dof_damping[self._dofs] = self._nominal_damping + episode.joint_damping
        if episode.ground_solref is not None:
            model.geom_solref[self._feet] = episode.ground_solref
        if episode.payload_kg is not None or self._written is not None:
            self._apply_payload(episode.payload_kg)
        if episode.signal_chain != sim.signal_chain:
            sim.set_signal_chain(**episode.signal_chain)

    def reset(self, rng: np.random.Generator) -> EpisodeRealism:
        """Draw and apply one episode; returns the drawn values."""
        episode = self.draw(rng)
        self.apply(episode)
        return episode

    def _apply_payload(self, payload) -> None:
        model = self.simulation.model
        mass = model.body_mass[self._shanks]
        inertia = model.body_inertia[self._shanks]
        written = self._written
        if written is None or not (
            np.array_equal(mass, written[0]) and np.array_equal(inertia, written[1])
        ):
            self._base_mass, self._base_inertia = mass.copy(), inertia.copy()
        payload = np.zeros(len(self._shanks)) if payload is None else payload
        for i, body in enumerate(self._shanks):
            m, ipos, moments, quat = _add_point_mass(
                self._base_mass[i],
                self._nominal_ipos[i],
                self._base_inertia[i],
                self._nominal_iquat[i],
                payload[i],
                self._foot_points[i],
            )
            model.body_mass[body] = m
            model.body_ipos[body] = ipos
            model.body_inertia[body] = moments
            model.body_iquat[body] = quat
        self._written = (
            model.body_mass[self._shanks].copy(),
            model.body_inertia[self._shanks].copy(),
        )


def _add_point_mass(mass, com, moments, quat, point_mass, point):
    """A body's (mass, com, principal moments, inertia quaternion) after adding a point mass at
    ``point`` (body frame): parallel-axis theorem, then the principal axes again."""
    if point_mass == 0.0:
        return mass, com, moments, quat
    rot = np.empty(9)
    mujoco.mju_quat2Mat(rot, np.asarray(quat, dtype=float))
    rot = rot.reshape(3, 3)
    tensor = rot @ np.diag(moments) @ rot.T
    total = mass + point_mass
    new_com = (mass * np.asarray(com) + point_mass * np.asarray(point)) / total
    for m, at in ((mass, com), (point_mass, point)):
        d = np.asarray(at) - new_com
        tensor = tensor + m * (d @ d * np.eye(3) - np.outer(d, d))
    values, vectors = np.linalg.eigh(tensor)
    if np.linalg.det(vectors) < 0:
        vectors[:, 0] = -vectors[:, 0]
    new_quat = np.empty(4)
    mujoco.mju_mat2Quat(new_quat, vectors.reshape(9))
    return total, new_com, values, new_quat
