"""Whole episodes of a fixed controller in one compiled call, bitwise what stepping gives.

A fixed controller (the same action every step: a tuned baseline ``tuned:<file>``, the
constant floor ``constant:...``, the built-in controller's zero action;
:func:`hexapod_env.eval.episodes.fixed_action` tells them from other policies) needs no Python
between agent steps. :func:`run_fixed_episode` runs such an episode of a project env with the
compiled whole-episode loop (:func:`hexapod_env.compiled.episode_loop.simulate_episode`, which
makes each step's ``simulate`` call, the one an env step makes) and returns what stepping the
env returns: each step's observation, reward, ``terminated`` / ``truncated`` and ``info``, and
the 1 kHz ticks of ``last_step_ticks``, concatenated -- bit for bit (``tests/
test_fixed_episode.py``). The env is left as stepping leaves it.

Nothing of the reward, the observation or ``info`` is written twice. The compiled loop records,
after each step, what the env's Python reads (the step's per-leg observation, accumulators, log
and law switches; MjData's ``qpos``, ``qvel``, ``sensordata``; the body layer's state), and
each step is then replayed through the env's own code on the recorded state: its step prologue
(``HybridControlEnv._start_step``: the scenario's pushes, the env's ``_before_step`` hook, the
noise draw from the env's generator) and its epilogue (``HybridControlEnv._finish_step``: the
observation, the task's episode end and reward terms, ``info``). A reward term or info entry
added to the env's Task or ``_info`` is picked up as it is, as long as it reads the state
through those records (a new reading of other MjData arrays must be recorded here too).

Random draws: the loop needs each step's noise and pushes before it runs, so they are drawn
ahead from the env's generator (the scenario's ``before_step`` and the noise, in a step's
order), the generator and the pushes rewound, and the replay draws them again step by step and
checks that both agree. The loop stops after a step that diverges, reaches the end of the
reference or comes near a termination (conservative hints: a foot near ``max_tracking_error``,
the torso near its fall limits); the env's task decides, and the loop resumes where the
episode goes on.

Guarantee and fallback: the result is the stepped episode's, or the episode is stepped.
:func:`not_covered` says why an env is stepped (a wrapper other than Gymnasium's
``OrderEnforcing``, ``PassiveEnvChecker`` and ``TimeLimit``; ``backend="python"``;
``render_mode="human"``; an env class with a ``step`` of its own; the hexapod's torso height
measured above non-flat terrain, ``height_reference="terrain"``, which reads MjData's ``xpos``).
At run time the episode is stepped again from a fresh reset when the replay finds the
randomness drawn ahead is not the step's own (a hook that draws between the pushes and the
noise) or the episode's reference or plan replaced under the loop, and stepped from a fresh
reset to the step where it ended when a termination the hints do not foresee ended it before
the loop stopped.
``FixedEpisode.compiled`` says which path ran. The hexapod's changing command
(``command_resample_s``) is planned at reset, so the loop covers it.
"""

from __future__ import annotations

import contextlib
import math
import os
import time
from dataclasses import dataclass, field

import gymnasium as gym
import numpy as np
from gymnasium.wrappers import OrderEnforcing, PassiveEnvChecker, TimeLimit

from hexapod_env import layout
from hexapod_env.compiled.episode_loop import (
    STOP_ERROR2,
    STOP_ROOT,
    STOP_SIZE,
    STOP_UPRIGHT,
    STOP_Z_HIGH,
    STOP_Z_LOW,
    simulate_episode,
)
from hexapod_env.envs.base import _LEG_HIGH, _LEG_LOW, HybridControlEnv
from hexapod_env.envs.tasks import TrackingTask, WalkingTask
from hexapod_env.simulation import _STATUS_TEXT

__all__ = [
    "COVERED_WRAPPERS",
    "STEP_ENV_VAR",
    "FixedEpisode",
    "fast_path_enabled",
    "not_covered",
    "run_fixed_episode",
    "run_fixed_episodes",
    "stepping",
]

# the Gymnasium wrappers the compiled path runs through (gym.make's, and a TimeLimit)
COVERED_WRAPPERS = (OrderEnforcing, PassiveEnvChecker, TimeLimit)
# set to "1": the evaluation tools step fixed controllers too (worker processes inherit it)
STEP_ENV_VAR = "HEXAPOD_ENV_STEP_FIXED_EPISODES"


def fast_path_enabled() -> bool:
    """Whether the evaluation tools (:func:`hexapod_env.eval.episodes.run_episode`, hence
    scoring, tuning, the law study and ``eval.evaluate``) run fixed controllers through
    :func:`run_fixed_episode`: yes unless :data:`STEP_ENV_VAR` is ``"1"`` (:func:`stepping`)."""
    return os.environ.get(STEP_ENV_VAR, "") != "1"


@contextlib.contextmanager
def stepping():
    """Within the block, the evaluation tools step fixed controllers (the comparison the
    tests make: the same numbers either way)."""
    old = os.environ.get(STEP_ENV_VAR)
    os.environ[STEP_ENV_VAR] = "1"
    try:
        yield
    finally:
        if old is None:
            del os.environ[STEP_ENV_VAR]
        else:
            os.environ[STEP_ENV_VAR] = old


@dataclass
class FixedEpisode:
    """One episode of a fixed action, as stepping it returns it.

    ``observations`` (steps + 1, obs size) float32: the reset's, then each step's;
    ``rewards`` (steps,) float64, each step's reward (``float(rewards[k])`` is step ``k``'s);
    ``terminated`` / ``truncated`` (steps,) bool; ``infos``: each step's ``info``;
    ``reset_info``; ``ticks``: the episode's 1 kHz ticks (``last_step_ticks`` of every step,
    concatenated); ``compiled``: whether the compiled loop ran (False: it was stepped);
    ``seconds``: wall time of the compiled path's ``reset``, ``loop`` (the compiled calls) and
    ``replay`` (the env's code on the records, the draws, the per-tick arrays).
    """

    seed: int | None
    observations: np.ndarray
    rewards: np.ndarray
    terminated: np.ndarray
    truncated: np.ndarray
    infos: list[dict]
    reset_info: dict
    ticks: dict[str, np.ndarray] = field(default_factory=dict)
    compiled: bool = True
    seconds: dict[str, float] = field(default_factory=dict)

    @property
    def steps(self) -> int:
        return len(self.rewards)

    @property
    def episode_return(self) -> float:
        """The rewards summed in step order, as ``float`` additions."""
        total = 0.0
        for reward in self.rewards.tolist():
            total += reward
        return total


def _chain(env) -> tuple[HybridControlEnv | None, list]:
    """(the unwrapped env, the wrappers from the outside in)."""
    wrappers = []
    while isinstance(env, gym.Wrapper):
        wrappers.append(env)
        env = env.env
    return (env if isinstance(env, HybridControlEnv) else None), wrappers


def not_covered(env) -> str | None:
    """Why :func:`run_fixed_episode` steps ``env`` instead of running the compiled loop
    (None: the compiled loop covers it)."""
    u, wrappers = _chain(env)
    if u is None:
        return f"{type(getattr(env, 'unwrapped', env)).__name__} is not a project env"
    for wrapper in wrappers:
        if type(wrapper) not in COVERED_WRAPPERS:
            return f"the wrapper {type(wrapper).__name__} (only {_names(COVERED_WRAPPERS)})"
    if type(u).step is not HybridControlEnv.step:
        return f"{type(u).__name__} has its own step()"
    if u.backend != "numba":
        return f"backend={u.backend!r} (the compiled loop is the numba backend's)"
    if u.render_mode == "human":
        return "render_mode='human' renders every step"
    if getattr(u, "_terrain_reference", False):
        # ground_height reads MjData.xpos, which the loop does not record (the replay would
        # read the loop's last state)
        return "height_reference='terrain' off flat ground reads the hips' xpos every step"
    return None


def _names(classes) -> str:
    return ", ".join(c.__name__ for c in classes)


def run_fixed_episodes(env, action, seeds, max_steps: int | None = None) -> list[FixedEpisode]:
    """:func:`run_fixed_episode` for each of ``seeds`` in turn (one reset and one compiled
    call, or a few when the episode comes near a termination, per seed)."""
    return [run_fixed_episode(env, action, seed, max_steps) for seed in seeds]


def run_fixed_episode(
    env, action, seed: int | None = None, max_steps: int | None = None
) -> FixedEpisode:
    """Reset ``env`` (``env.reset(seed=seed)``, through its wrappers) and run the episode with
    ``action`` at every step until it terminates or truncates (or after ``max_steps`` steps);
    the env is left as stepping would leave it. Compiled when :func:`not_covered` says so,
    stepped otherwise: either way the same :class:`FixedEpisode`, bit for bit."""
    if max_steps is not None and max_steps < 1:
        raise ValueError(f"max_steps must be a positive int or None, got {max_steps!r}")
    if not_covered(env) is not None:
        return _stepped(env, action, seed, max_steps)
    u, _ = _chain(env)
    assert u is not None  # not_covered found the project's env
    rng_state = u.np_random.bit_generator.state if seed is None else None
    episode = _Compiled(env, u, action, seed, max_steps).run()
    if isinstance(episode, int):  # not what the loop can give: step it from the same start
        if rng_state is not None:
            u.np_random.bit_generator.state = rng_state
        cut = max_steps if episode < 0 else episode
        return _stepped(env, action, seed, cut)
    return episode


def _stepped(env, action, seed, max_steps) -> FixedEpisode:
    """The episode stepped (the fallback, and the reference the tests compare with)."""
    obs, reset_info = env.reset(seed=seed)
    u = env.unwrapped
    observations, rewards, terminated, truncated, infos = [obs], [], [], [], []
    ticks: dict[str, list] = {}
    while True:
        obs, reward, term, trunc, info = env.step(action)
        observations.append(obs)
        rewards.append(reward)
        terminated.append(term)
        truncated.append(trunc)
        infos.append(info)
        for key, value in u.last_step_ticks().items():
            ticks.setdefault(key, []).append(value)
        if term or trunc or (max_steps is not None and len(rewards) >= max_steps):
            break
    return FixedEpisode(
        seed=seed,
        observations=np.array(observations),
        rewards=np.array(rewards, dtype=float),
        terminated=np.array(terminated, dtype=bool),
        truncated=np.array(truncated, dtype=bool),
        infos=infos,
        reset_info=reset_info,
        ticks={k: np.concatenate(v) for k, v in ticks.items()},
        compiled=False,
    )


def _stops(u) -> np.ndarray:
    """The loop's stop hints for the env's task: where it may end the episode, with margins
    (the task decides; an unknown task gets none, and a termination the hints miss is caught
    by the replay)."""
    stops = np.empty(STOP_SIZE)
    stops[STOP_ERROR2] = math.inf
    stops[STOP_ROOT] = -1.0
    task = u.task
    if isinstance(task, TrackingTask) and (
        not isinstance(task, WalkingTask) or task.terminate_on_foot_error
    ):
        stops[STOP_ERROR2] = task.max_tracking_error**2 * (1.0 - 1e-4)
    if isinstance(task, WalkingTask):
        lo, hi = task.healthy_height
        stops[STOP_ROOT] = u.physics.root_qpos
        stops[STOP_Z_LOW], stops[STOP_Z_HIGH] = lo + 1e-6, hi - 1e-6
        stops[STOP_UPRIGHT] = math.cos(math.radians(task.max_tilt)) + 1e-6
    return stops


class _Compiled:
    """One episode through the compiled loop and the env's replay of its records."""

    def __init__(self, env, u: HybridControlEnv, action, seed, max_steps):
        self.env, self.u, self.action, self.seed = env, u, action, seed
        start = time.perf_counter()
        self.obs0, self.reset_info = env.reset(seed=seed)
        self.start = time.perf_counter()
        self.seconds = {"reset": self.start - start, "loop": 0.0, "replay": 0.0}
        limit = _time_limit(env)
        cap = u.episode_steps if max_steps is None else min(max_steps, u.episode_steps)
        if limit is not None:
            cap = min(cap, limit[1])
        self.time_limit = limit
        self.n = max(cap, 1)

    # --- the records ---------------------------------------------------------------------------
    def _allocate(self) -> None:
        u, n = self.u, self.n
        self.sim = sim = u.sim
        self.data = data = u.data
        self.body = sim.body is not None
        self.frame_skip = u.frame_skip
        legs, skip = u.n_legs, u.frame_skip
        self.noises = np.empty((n, skip, legs, layout.NOISE_SIZE))
        self.forces = np.empty((n, *data.xfrc_applied.shape))
        self.redrawn, self.redrawn_forces = np.empty_like(self.noises), np.empty_like(self.forces)
        self.logs = np.zeros((n * skip, legs, layout.LOG_SIZE))
        self.accs = np.zeros((n, legs, layout.ACC_SIZE))
        self.observations = np.empty((n, legs, layout.OBSERVATION_SIZE), dtype=np.float32)
        self.ticks = np.zeros(n + 1, dtype=np.int64)
        self.status = np.zeros(n + 1, dtype=np.int64)
        self.switches = np.empty((n + 1, legs))
        self.qpos = np.empty((n + 1, u.model.nq))
        self.qvel = np.empty((n + 1, u.model.nv))
        self.sensordata = np.empty((n + 1, u.model.nsensordata))
        self.body_state = np.empty((n + 1, sim._body_state.shape[0]))
        self.ticks[0] = sim.tick
        self.switches[0] = u.controller.state[:, layout.S_SWITCHES]
        self.qpos[0], self.qvel[0], self.sensordata[0] = data.qpos, data.qvel, data.sensordata
        self.body_state[0] = sim._body_state

    def _draw_ahead(self) -> None:
        """Each step's pushes and noise, drawn as the steps draw them, then rewound."""
        u = self.u
        rng, runtime, data = u.np_random, u.scenario_runtime, u.data
        rng_state = rng.bit_generator.state
        runtime_state = {k: _copy(v) for k, v in vars(runtime).items()}
        xfrc = data.xfrc_applied.copy()
        dt = u.dt
        if u.scenario.push_force > 0:
            for k in range(self.n):
                runtime.before_step(rng, dt)
                self.forces[k] = data.xfrc_applied
                rng.standard_normal(out=self.noises[k])
        else:  # no pushes: one draw is the steps' draws one after the other (checked anyway)
            self.forces[:] = data.xfrc_applied
            rng.standard_normal(out=self.noises)
        rng.bit_generator.state = rng_state
        vars(runtime).update(runtime_state)
        data.xfrc_applied[:] = xfrc

    def _loop(self, first: int) -> int:
        u = self.u
        sim = u.sim
        mode, blend, command, gains = u._step_command(self.action)
        blend = sim._zero_blend if blend is None else np.ascontiguousarray(blend, dtype=float)
        command = (
            sim._zero_command if command is None else np.ascontiguousarray(command, dtype=float)
        )
        arguments = sim.loop_arguments(
            u.frame_skip,
            self.noises,
            mode,
            blend,
            command,
            gains,
            self.logs,
            self.accs,
            (_LEG_LOW, _LEG_HIGH, self.observations),
        )
        assert sim._data_arrays is not None  # loop_arguments made them
        model_ptr, data_ptr = sim._data_arrays[1:3]
        start = time.perf_counter()
        # numba's Dispatcher type takes fewer positional arguments than a kernel can
        end = simulate_episode(  # type: ignore[call-arg]
            sim._step_address,
            model_ptr,
            data_ptr,
            *arguments,
            first,
            self.n,
            sim.n_ticks - 1,
            u.data.xfrc_applied,
            self.forces,
            self.stops,
            self.ticks,
            self.status,
            self.switches,
            self.qpos,
            self.qvel,
            self.sensordata,
            self.body_state,
        )
        self.seconds["loop"] += time.perf_counter() - start
        sim.tick = int(self.ticks[end])
        return end

    # --- the replay ----------------------------------------------------------------------------
    def _replay(self, k: int, first: bool):
        """Step ``k`` through the env's own prologue and epilogue, on the recorded state
        (``first``: the first step after a loop call, whose starting state the loop moved on);
        what the prologue drew is kept for :meth:`_draws_agree`."""
        u, sim, data = self.u, self.sim, self.data
        if first:
            self.tick_list = self.ticks.tolist()
            self.status_list = [_STATUS_TEXT[s] for s in self.status.tolist()]
            data.qpos[:], data.qvel[:] = self.qpos[k], self.qvel[k]
            data.sensordata[:] = self.sensordata[k]
            sim._body_state[:] = self.body_state[k]
            sim.tick = self.tick_list[k]
        self.redrawn[k] = u._start_step()
        self.redrawn_forces[k] = data.xfrc_applied
        k1 = k + 1
        data.qpos[:], data.qvel[:] = self.qpos[k1], self.qvel[k1]
        data.sensordata[:] = self.sensordata[k1]
        if self.body:
            sim._body_state[:] = self.body_state[k1]
        start = self.tick_list[k]
        sim.tick = end = self.tick_list[k1]
        sim.accumulated = self.accs[k]
        obs, legs_obs = u._new_observation()
        legs_obs[:] = self.observations[k]
        offset = k * self.frame_skip
        log = self.logs[offset : offset + end - start]
        new_switches = self.switches[k1] - self.switches[k]
        return u._finish_step(obs, legs_obs, end - start, self.status_list[k1], log, new_switches)

    def _draws_agree(self, steps: int) -> bool:
        """Whether the replay's own draws and pushes were the loop's, and the episode's
        reference and plan the ones the loop followed."""
        sim = self.u.sim
        return (
            sim.table is self.table
            and sim._plan is self.plan
            and np.array_equal(self.redrawn[:steps], self.noises[:steps])
            and np.array_equal(self.redrawn_forces[:steps], self.forces[:steps])
        )

    def run(self):
        """The :class:`FixedEpisode`, or an int when the episode must be stepped instead: -1
        (from the start, whole), or the steps to step (a termination the loop ran past)."""
        u = self.u
        self._allocate()
        self._draw_ahead()
        self.stops = _stops(u)
        self.table, self.plan = u.sim.table, u.sim._plan
        observations, rewards, terminated, truncated, infos = [self.obs0], [], [], [], []
        k = 0
        while True:
            end = self._loop(k)
            first = True
            while k < end:
                obs, reward, term, trunc, info = self._replay(k, first)
                first = False
                k += 1
                if self.time_limit is not None and k >= self.time_limit[1]:
                    trunc = True  # what the TimeLimit wrapper returns
                observations.append(obs)
                rewards.append(reward)
                terminated.append(term)
                truncated.append(trunc)
                infos.append(info)
                if term or trunc or k >= self.n:
                    if not self._draws_agree(k):
                        return -1
                    if k < end:  # the loop ran past the episode's end
                        return k
                    return self._finish(observations, rewards, terminated, truncated, infos)
            if not self._draws_agree(k):
                return -1

    def _finish(self, observations, rewards, terminated, truncated, infos) -> FixedEpisode:
        u = self.u
        u.sim.preview_next_row()
        for wrapper in _chain(self.env)[1]:
            if isinstance(wrapper, TimeLimit):
                # gymnasium's TimeLimit starts it as None, which its type then is
                wrapper._elapsed_steps = len(rewards)  # type: ignore[assignment]
        # the whole episode's ticks: last_step_ticks over all of them (elementwise per tick)
        last = (u._last_step_ticks, u._last_log)
        u._last_step_ticks = u._episode_ticks
        u._last_log = self.logs[: u._episode_ticks]
        ticks = u.last_step_ticks()
        u._last_step_ticks, u._last_log = last
        return FixedEpisode(
            seed=self.seed,
            observations=np.array(observations),
            rewards=np.array(rewards, dtype=float),
            terminated=np.array(terminated, dtype=bool),
            truncated=np.array(truncated, dtype=bool),
            infos=infos,
            reset_info=self.reset_info,
            ticks=ticks,
            compiled=True,
            seconds=self._timing(),
        )

    def _timing(self) -> dict[str, float]:
        total = time.perf_counter() - self.start
        return self.seconds | {"replay": total - self.seconds["loop"]}


def _time_limit(env) -> tuple[TimeLimit, int] | None:
    """(the TimeLimit wrapper, the steps it leaves) when ``env`` has one."""
    _, wrappers = _chain(env)
    limits = [w for w in wrappers if isinstance(w, TimeLimit)]
    if not limits:
        return None
    # _elapsed_steps: an int once reset (gymnasium's TimeLimit types it as its initial None)
    left = min(w._max_episode_steps - w._elapsed_steps for w in limits)  # type: ignore[operator]
    return limits[0], max(left, 1)


def _copy(value):
    return value.copy() if isinstance(value, np.ndarray) else value
