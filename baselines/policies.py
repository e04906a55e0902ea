"""Classical baseline policies that act through the envs' action interface.

Each speaks Stable-Baselines3's protocol,
``predict(observation, state=None, episode_start=None, deterministic=False) -> (action, state)``,
so ``evaluate_policy``, :mod:`hexapod_env.eval.evaluate` and the training callbacks treat them like
trained agents. They are built for a given env (a Gymnasium env, or an SB3 ``DummyVecEnv`` of them,
possibly inside ``VecNormalize``) of any of the project's envs, read its observation, and where they
need what the observation does not carry (the joint-space reference of the paper's dynamic law, in
``torque`` mode) read it from the env. The number of legs comes from the env (the hexapod's
observation appends body entries after its six per-leg blocks). In ``torque`` mode the policy's own
controller has the env's gains and load feed-forward (on Hexapod-v0 the planned load of the next
tick's reference row), at the agent's rate.

=====================  ======================================================================
policy                 what it does
=====================  ======================================================================
PaperHybridPolicy      the paper's controller: zero action in ``gains`` / ``residual`` (the
                       built-in controller *is* the paper's); in ``switch`` the built-in DSmT
                       decision, read from the observation; in ``torque`` a copy of the hybrid
                       controller computing the torques at the agent's rate
KinematicOnlyPolicy    the kinematic law all the time (``switch``: -1; ``torque``: own law)
DynamicOnlyPolicy      the dynamic (sliding-mode) law all the time (``switch``: +1; ``torque``)
ThresholdSwitchPolicy  the "simple trigger" the paper argues against: dynamic while the foot
                       force exceeds a threshold, kinematic otherwise
ConstantActionPolicy   one fixed action (``constant:a1,a2,...``), e.g. fixed gain factors
=====================  ======================================================================
"""

from __future__ import annotations

import numpy as np

from hexapod_env.controllers import HybridController, JointReference
from hexapod_env.decision.neutrosophic import FORCE_PROFILE
from hexapod_env.layout import OBSERVATION, R_LOAD

__all__ = [
    "POLICIES",
    "ConstantActionPolicy",
    "DynamicOnlyPolicy",
    "EnvPolicy",
    "KinematicOnlyPolicy",
    "PaperHybridPolicy",
    "ThresholdSwitchPolicy",
    "make_policy",
]

# per-leg observation entries, by name (hexapod_env.layout.OBSERVATION)
_Q = OBSERVATION.slice("joint_angles")
_QD = OBSERVATION.slice("joint_speeds")
_FORCE = OBSERVATION.offset("foot_force")
_GAP = OBSERVATION.offset("foot_proximity")
_DECIDED = OBSERVATION.offset("decided_law")


def unwrap_envs(env) -> list:
    """The in-process unwrapped envs behind a Gymnasium env or an SB3 VecEnv (DummyVecEnv,
    possibly wrapped by VecNormalize / VecMonitor); [] when they live in other processes."""
    while hasattr(env, "venv"):  # VecEnvWrapper chain
        env = env.venv
    if hasattr(env, "envs"):  # DummyVecEnv
        return [e.unwrapped for e in env.envs]
    if hasattr(env, "unwrapped") and not hasattr(env, "num_envs"):
        return [env.unwrapped]
    return []


class EnvPolicy:
    """Base class: SB3's ``predict`` over one or a batch of observations, per-env state reset
    on ``episode_start``. Subclasses implement :meth:`_act` for one env's observation.

    Args:
        env: the env the policy acts in (Gymnasium env or DummyVecEnv).
        supported_modes: control modes the policy can act in.
    """

    name = "policy"
    supported_modes: tuple[str, ...] = ("gains", "residual", "switch", "torque")

    def __init__(self, env):
        self._envs = unwrap_envs(env)
        probe = self._envs[0] if self._envs else None
        mode = getattr(probe, "control_mode", None)
        n_legs = getattr(probe, "n_legs", None)
        if mode is None:  # a SubprocVecEnv
            mode = env.get_attr("control_mode")[0]
            n_legs = env.get_attr("n_legs")[0]
        if mode not in self.supported_modes:
            raise ValueError(
                f"{type(self).__name__} acts in control_mode {self.supported_modes}, the env uses "
                f"{mode!r}: in 'gains' and 'residual' the built-in decision picks the law"
            )
        self.control_mode = mode
        self.action_space = env.action_space
        self.observation_space = env.observation_space
        self.n_legs = int(n_legs)  # from the env: its observation may carry more than legs
        self.n_envs = getattr(env, "num_envs", 1)
        self.reset()

    def reset(self, index: int | None = None) -> None:
        """Forget the state of env ``index`` (all envs if None)."""

    def _act(self, obs: np.ndarray, index: int) -> np.ndarray:
        raise NotImplementedError

    def predict(self, observation, state=None, episode_start=None, deterministic=False):
        obs = np.asarray(observation, dtype=np.float64)
        single = obs.ndim == 1
        batch = obs[None] if single else obs
        if episode_start is not None:
            for i, start in enumerate(np.atleast_1d(episode_start)):
                if start:
                    self.reset(i)
        # the per-leg blocks come first; an env may append body entries after them
        per_leg = self.n_legs * OBSERVATION.size
        actions = np.stack(
            [self._act(o[:per_leg].reshape(self.n_legs, -1), i) for i, o in enumerate(batch)]
        )
        actions = np.clip(actions, -1.0, 1.0).astype(np.float32)
        return (actions[0] if single else actions), state

    def _env(self, index: int):
        if index >= len(self._envs):
            raise ValueError(
                f"{type(self).__name__} in {self.control_mode!r} mode reads the env's reference: "
                "it needs in-process envs (a Gymnasium env or a DummyVecEnv), not a SubprocVecEnv"
            )
        return self._envs[index]


class _OwnControllerPolicy(EnvPolicy):
    """A policy that in ``torque`` mode runs its own copy of the hybrid controller."""

    def reset(self, index: int | None = None) -> None:
        if not hasattr(self, "_controllers"):
            self._controllers = {}
        if index is None:
            self._controllers.clear()
        else:
            self._controllers.pop(index, None)

    def _controller(self, index: int) -> HybridController:
        if index not in self._controllers:
            env = self._env(index)
            self._controllers[index] = HybridController(
                env.leg_params,
                gains=env.controller.gains,  # the env's (the hexapod's paper variant: x2)
                feed_forward=env.controller.feed_forward,
                variant=env.variant,
                rule=env.switching_rule,
                n_legs=env.n_legs,
                dt=env.dt,  # one tick per agent step
                torque_limit=env.controller.torque_limit,
                force_profile=env.controller.force_profile,
                proximity_profile=env.controller.proximity_profile,
                contradiction_delay=env.controller.contradiction_delay,
            )
        return self._controllers[index]

    def _torque_action(self, obs: np.ndarray, index: int, blend) -> np.ndarray:
        env = self._env(index)
        row = env.next_reference()  # the next tick's
        tau = self._controller(index).tick(
            obs[:, _Q],
            obs[:, _QD],
            obs[:, _FORCE],
            obs[:, _GAP],
            JointReference.from_rows(row),
            blend=blend,
            load=row[:, R_LOAD],
        )
        limit = env.controller.torque_limit
        return (tau / limit).reshape(-1)


class PaperHybridPolicy(_OwnControllerPolicy):
    """The paper's hybrid controller through the env's action interface, in every mode.

    ``torque`` mode holds each torque for an agent step (20 ms by default) instead of the
    built-in 1 ms: it tracks like the built-in controller at ``frame_skip=1`` and less well at
    50 Hz (see ``tests/test_baselines.py`` for the tolerances).
    """

    name = "paper"

    def _act(self, obs, index):
        if self.control_mode in ("gains", "residual"):
            return np.zeros(self.action_space.shape[-1])
        if self.control_mode == "switch":
            return 2.0 * obs[:, _DECIDED] - 1.0
        return self._torque_action(obs, index, blend=None)


class KinematicOnlyPolicy(_OwnControllerPolicy):
    """The kinematic law (Jacobian-transpose IK + PI loops) all the time."""

    name = "kinematic"
    supported_modes = ("switch", "torque")
    weight = 0.0

    def _act(self, obs, index):
        if self.control_mode == "switch":
            return np.full(self.n_legs, 2.0 * self.weight - 1.0)
        return self._torque_action(obs, index, blend=np.full(self.n_legs, self.weight))


class DynamicOnlyPolicy(KinematicOnlyPolicy):
    """The dynamic law (PID sliding-mode control with the fuzzy gain) all the time."""

    name = "dynamic"
    weight = 1.0


class ThresholdSwitchPolicy(_OwnControllerPolicy):
    """Dynamic law while the foot force exceeds ``threshold`` (N), kinematic otherwise.

    The "simple trigger" of the paper's Sec. 4 ("a simple control switch cannot decide between
    options when the information received is inaccurate"); the default threshold is the
    force sensor's DSmT threshold X of the env's controller (X = 0 N on the fixed mount, 5 N on
    the rail; ``FORCE_PROFILE``'s 5 N for envs in other processes), the same trigger as the
    env's ``law="threshold"``.
    """

    name = "threshold"
    supported_modes = ("switch", "torque")

    def __init__(self, env, threshold: float | None = None):
        super().__init__(env)
        if threshold is None:
            controller = getattr(self._envs[0], "controller", None) if self._envs else None
            profile = controller.force_profile if controller is not None else FORCE_PROFILE
            threshold = profile.threshold
        self.threshold = float(threshold)

    def _act(self, obs, index):
        weight = (obs[:, _FORCE] > self.threshold).astype(float)
        if self.control_mode == "switch":
            return 2.0 * weight - 1.0
        return self._torque_action(obs, index, blend=weight)


class ConstantActionPolicy(EnvPolicy):
    """The same action every step, e.g. hand-picked gain factors in ``gains`` mode
    (``hexapod_env.eval.evaluate --policy constant:a1,a2,...``; one value is used for every
    dimension)."""

    name = "constant"

    def __init__(self, env, action):
        values = np.atleast_1d(np.asarray(action, dtype=float))
        shape = env.action_space.shape
        if values.size == 1:
            values = np.full(shape, values.item())
        if values.shape != shape or not np.all(np.isfinite(values)):
            raise ValueError(f"a constant action for this env has shape {shape}, got {action!r}")
        if np.any(np.abs(values) > 1.0):
            # the env would clip it: say so instead of running another action than asked
            raise ValueError(f"a constant action lies in [-1, 1], got {action!r}")
        self.action = values
        super().__init__(env)

    def _act(self, obs, index):
        return self.action


POLICIES = {
    "paper": PaperHybridPolicy,
    "kinematic": KinematicOnlyPolicy,
    "dynamic": DynamicOnlyPolicy,
    "threshold": ThresholdSwitchPolicy,
}


def make_policy(name: str, env) -> EnvPolicy:
    """The baseline called ``name`` (one of :data:`POLICIES`, or ``constant:a1,a2,...``)."""
    if name.startswith("constant:"):
        try:
            values = [float(v) for v in name.split(":", 1)[1].split(",")]
        except ValueError:
            raise ValueError(f"constant policy needs numbers, got {name!r}") from None
        return ConstantActionPolicy(env, values)
    try:
        cls = POLICIES[name]
    except KeyError:
        raise ValueError(f"unknown baseline {name!r}; choose one of {sorted(POLICIES)}") from None
    return cls(env)
