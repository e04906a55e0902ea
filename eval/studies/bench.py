"""Benchmarks, side by side in one run (these machines are noisy: compare ratios, not runs).

    python -m hexapod_env.eval.studies.bench [--json PATH] [--quick] [--only SECTION ...] [--sweep]

Sections:

* ``controller``: one hybrid-controller tick (sensor beliefs -> DSmT -> Table 4 -> law ->
  torque) per leg, for 1 leg and a batch of 6: the compiled tick alone (in a compiled loop),
  through ``HybridController.tick`` from Python, and the numpy reference;
* ``physics``: the 1 kHz loop, ``LegSimulation.advance`` with the controller in the loop,
  against a bare ``mujoco.mj_step`` loop over the same model (and the hexapod model);
* ``envs``: env steps/s and physics ticks/s of every registered env in every control mode
  (Hexapod-v0 has its own section), the same model's bare ``mj_step``, Gymnasium's ``Ant-v5``
  for scale, and ``SubprocVecEnv`` with 2 workers against 1. Two comparisons with a bare
  ``mj_step`` loop per mode: the replay of the env's motor commands
  (``tick_over_bare_mj_step``), and issue 23's independent comparator
  (``tick_over_bare_mj_step_held_ctrl``: the env's own step loop against a bare loop on the
  same model from the same state with the env's last ctrl held, alternated, best of 5, of 1
  with ``--quick``);
* ``hexapod``: Hexapod-v0 (issue 9 item 6: an env tick should cost at most 2x a bare
  ``mj_step``): in every control mode, env ticks/s against a bare ``mj_step`` loop of the same
  model replaying the motor commands the env applied (``tick_over_bare_mj_step``), and the
  independent comparator with ctrl held (``tick_over_bare_mj_step_held_ctrl``, as above); the env's
  simulation alone (``LegSimulation.advance`` with the body layer: gait plan rows, posture, IK
  and six controllers in the compiled loop, no env step around it) against the same replay;
  ``plan_walk`` for one default episode; Hexapod-v1's ``set_command`` mid-episode (it replans
  the episode) against ``plan_walk``; ``SubprocVecEnv`` with 2 workers against 1;
* ``fixed_episodes``: whole fixed-controller episodes in one compiled call
  (:mod:`hexapod_env.fixed_episode`), every registered env with the built-in controller:
  ``<env id>_fixed_episode_steps_per_s`` and ``<env id>_fixed_episode_tick_over_bare_mj_step``
  (the call's cost per tick, without its reset, over a bare ``mj_step`` loop on the same model
  from the same state with the episode's last ctrl held, alternated, best of 5, of 1 with
  ``--quick``), and ``..._loop_tick_over_bare_mj_step`` (its compiled loop alone);
* ``sweep`` (only with ``--sweep``, not part of the default run): the Ray Tune sweep's total
  training env steps/s with 1 and with 2 concurrent ``train`` trials, and the ratio.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import time
import timeit
from typing import Any

import mujoco
import numba
import numpy as np

from hexapod_env.controllers import HybridController, JointReference
from hexapod_env.eval.timing import controller_inputs, controller_tick_us

__all__ = [
    "bench_controller",
    "bench_envs",
    "bench_fixed_episodes",
    "bench_hexapod",
    "bench_physics",
    "bench_sweep",
    "controller_tick_us",
    "main",
]


def _best_us(fn, number: int, repeat: int = 5) -> float:
    """Best of ``repeat`` runs of ``number`` calls, microseconds per call."""
    return min(timeit.repeat(fn, number=number, repeat=repeat)) / number * 1e6


def bench_controller(quick: bool = False) -> dict[str, float]:
    """Microseconds per leg-tick of the controller, compiled and reference."""
    out: dict[str, float] = {}
    n_iter = 20_000 if quick else 200_000
    for n_legs in (1, 6):
        for variant in ("paper", "improved"):
            c = HybridController(variant=variant, n_legs=n_legs)
            out[f"kernel_{variant}_{n_legs}leg_us_per_leg_tick"] = controller_tick_us(c, n_iter)
        c = HybridController(n_legs=n_legs)
        q, qd, force, gap, ref = controller_inputs(n_legs)
        jref = JointReference.from_rows(ref)
        out[f"tick_from_python_{n_legs}leg_us"] = _best_us(
            lambda c=c, a=(q, qd, force, gap, jref): c.tick(*a), 2000 if quick else 20000
        )
        slow = HybridController(n_legs=n_legs, backend="numpy")
        out[f"tick_numpy_reference_{n_legs}leg_us"] = _best_us(
            lambda c=slow, a=(q, qd, force, gap, jref): c.tick(*a), 200 if quick else 1000
        )
    return out


def bench_physics(quick: bool = False) -> dict[str, float]:
    """The 1 kHz loop with the controller against a bare mj_step loop on the same model."""
    from hexapod_env.assets import load_hexapod, load_leg
    from hexapod_env.kinematics import inverse_kinematics
    from hexapod_env.reference import FootReference, GaitParams
    from hexapod_env.simulation import LegSimulation

    n = 5000 if quick else 23000
    out: dict[str, float] = {}
    for variant in ("paper", "improved"):
        model = load_leg()
        sim = LegSimulation(model, [""], HybridController(variant=variant))
        ref = FootReference(GaitParams(shape="paper" if variant == "paper" else "smooth"))

        def run(sim=sim, ref=ref, model=model):
            sim.reset(inverse_kinematics(ref.start), np.zeros(model.nv), [ref])
            sim.advance(n, np.zeros((n, 1, 2)))

        run()
        out[f"leg_loop_{variant}_us_per_tick"] = (
            min(timeit.repeat(run, number=1, repeat=3)) / n * 1e6
        )
    for name, model in (("leg", load_leg()), ("hexapod", load_hexapod())):
        out[f"{name}_bare_mj_step_us"] = min(_bare_step_us(model, n) for _ in range(3))
    for variant in ("paper", "improved"):
        out[f"leg_loop_{variant}_ratio_to_bare_mj_step"] = (
            out[f"leg_loop_{variant}_us_per_tick"] / out["leg_bare_mj_step_us"]
        )
    return out


def _env_rate(env, steps: int) -> float:
    """Env steps per second with zero actions (resetting at episode ends)."""
    zero = np.zeros(env.action_space.shape, dtype=env.action_space.dtype)
    env.reset(seed=0)
    for _ in range(20):
        env.step(zero)
    start = time.perf_counter()
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(zero)
        if terminated or truncated:
            env.reset()
    return steps / (time.perf_counter() - start)


def _bare_step_us(model, n: int, hold: bool = True) -> float:
    """A bare Python ``mujoco.mj_step`` loop on ``model``, microseconds per step. With ``hold``
    the legs start at the home keyframe with their gravity torques applied, so the state (feet
    on the ground, in contact) is the one the envs spend their time in."""
    from hexapod_env.dynamics import gravity_vector
    from hexapod_env.readouts import LegReadout

    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0) if model.nkey else mujoco.mj_resetData(model, data)
    if hold:
        for prefix in _leg_prefixes(model):
            leg = LegReadout(model, prefix)
            data.ctrl[leg.actuator_ids] = gravity_vector(data.qpos[leg.qpos_adr])
    start = time.perf_counter()
    for _ in range(n):
        mujoco.mj_step(model, data)
    return (time.perf_counter() - start) / n * 1e6


def _leg_prefixes(model) -> list[str]:
    names = [model.joint(i).name for i in range(model.njnt)]
    return [n[: -len("coxa")] for n in names if n.endswith("coxa")]


def _vec_rate(env_id: str, n_envs: int, steps: int, kwargs: dict) -> float:
    import gymnasium as gym
    from stable_baselines3.common.vec_env import SubprocVecEnv

    vec = SubprocVecEnv(
        [lambda: gym.make(f"hexapod_env:{env_id}", **kwargs) for _ in range(n_envs)]
    )
    vec.reset()
    zero = np.zeros((n_envs, *vec.action_space.shape), dtype=np.float32)
    for _ in range(20):
        vec.step(zero)
    start = time.perf_counter()
    for _ in range(steps):
        vec.step(zero)
    elapsed = time.perf_counter() - start
    vec.close()
    return steps * n_envs / elapsed


def _replay_us(model, qpos0, qvel0, ctrl, act) -> float:
    """Microseconds per bare ``mujoco.mj_step`` replaying ``ctrl`` (ticks, legs, 3) on the
    actuators ``act`` (legs, 3) of ``model`` from (``qpos0``, ``qvel0``)."""
    data = mujoco.MjData(model)
    data.qpos[:], data.qvel[:] = qpos0, qvel0
    mujoco.mj_forward(model, data)
    full = np.zeros((len(ctrl), model.nu))
    full[:, np.asarray(act).reshape(-1)] = np.asarray(ctrl).reshape(len(ctrl), -1)
    start = time.perf_counter()
    for k in range(len(full)):
        data.ctrl[:] = full[k]
        mujoco.mj_step(model, data)
    return (time.perf_counter() - start) / max(len(full), 1) * 1e6


def _episode_and_replay(env, steps: int) -> tuple[float, float]:
    """(env seconds per tick, bare seconds per tick) over the same ``steps`` agent steps.

    The env runs ``steps`` zero-action steps from a seeded reset, recording the motor commands
    its controller applied at every tick; the bare loop then replays those commands with plain
    ``mujoco.mj_step`` calls from the same initial state, so both integrate the same trajectory
    (the same contacts), and the difference is the controller, the sensors and the env.
    """
    u = env.unwrapped
    zero = np.zeros(env.action_space.shape, dtype=env.action_space.dtype)
    env.reset(seed=0)
    qpos0, qvel0 = u.data.qpos.copy(), u.data.qvel.copy()
    ctrl = []
    env_time = 0.0
    ticks = 0
    for _ in range(steps):
        start = time.perf_counter()
        _, _, terminated, truncated, _ = env.step(zero)
        env_time += time.perf_counter() - start  # the step alone, not the recording below
        torque = u.last_step_ticks()["torque"]
        ctrl.append(torque)
        ticks += len(torque)
        if terminated or truncated:  # replay exactly the ticks that ran
            break
    act = np.array([leg.actuator_ids for leg in u.sim.legs])
    bare_us = _replay_us(u.model, qpos0, qvel0, np.concatenate(ctrl), act)
    return env_time / max(ticks, 1), bare_us * 1e-6


def _env_tick_rates(env, env_id: str, mode: str, steps: int, repeats: int) -> dict[str, float]:
    """An env's tick against the bare ``mj_step`` replay of its commands (best of ``repeats``
    runs of ``steps`` steps), as the ``<env_id>_<mode>_*`` entries."""
    runs = [_episode_and_replay(env, steps) for _ in range(repeats)]
    tick = min(r[0] for r in runs)
    bare = min(r[1] for r in runs)
    key = f"{env_id}_{mode}"
    return {
        f"{key}_steps_per_s": 1.0 / (tick * env.unwrapped.frame_skip),
        f"{key}_ticks_per_s": 1.0 / tick,
        f"{key}_bare_mj_step_us": bare * 1e6,
        f"{key}_tick_over_bare_mj_step": tick / bare,
        f"{key}_sim_s_per_wall_s": env.unwrapped.model.opt.timestep / tick,
    }


def _held_ctrl_comparison(env, steps: int, repeats: int = 5) -> tuple[float, float]:
    """(env seconds per tick, bare seconds per tick): the independent comparator of issue 23.

    Each of ``repeats`` alternations runs the env's own step loop (``steps`` zero-action steps
    from a seeded reset, stopping at the episode's end; only the ``env.step`` calls are timed),
    then a bare ``mujoco.mj_step`` loop of as many ticks on the same model from the same
    (qpos, qvel), its ctrl held at the last ctrl the env applied. Unlike the replay of
    :func:`_episode_and_replay`, the bare loop does not follow the env's trajectory: it is the
    plain cost of the physics from the same state. The best of each side is returned.
    """
    u = env.unwrapped
    zero = np.zeros(env.action_space.shape, dtype=env.action_space.dtype)
    data = mujoco.MjData(u.model)
    env_best = bare_best = float("inf")
    for _ in range(repeats):
        env.reset(seed=0)
        qpos0, qvel0, tick0 = u.data.qpos.copy(), u.data.qvel.copy(), u.sim.tick
        start = time.perf_counter()
        for _ in range(steps):
            _, _, terminated, truncated, _ = env.step(zero)
            if terminated or truncated:
                break
        env_s = time.perf_counter() - start
        ticks = max(u.sim.tick - tick0, 1)
        bare_s = _bare_held_s(u, data, qpos0, qvel0, ticks)
        env_best, bare_best = min(env_best, env_s / ticks), min(bare_best, bare_s / ticks)
    return env_best, bare_best


def _bare_held_s(u, data, qpos0, qvel0, ticks: int) -> float:
    """Seconds of ``ticks`` bare ``mujoco.mj_step`` calls on ``u.model`` in ``data`` from
    (``qpos0``, ``qvel0``), ctrl held at the env's last ctrl."""
    mujoco.mj_resetData(u.model, data)
    data.qpos[:], data.qvel[:], data.ctrl[:] = qpos0, qvel0, u.data.ctrl
    mujoco.mj_forward(u.model, data)
    start = time.perf_counter()
    for _ in range(ticks):
        mujoco.mj_step(u.model, data)
    return time.perf_counter() - start


def _held_ctrl_rates(env, env_id: str, mode: str, steps: int, repeats: int) -> dict[str, float]:
    """The ``<env_id>_<mode>_*_held_ctrl`` entries of :func:`_held_ctrl_comparison`."""
    tick, bare = _held_ctrl_comparison(env, steps, repeats)
    key = f"{env_id}_{mode}"
    return {
        f"{key}_env_us_per_tick_held_ctrl": tick * 1e6,
        f"{key}_bare_mj_step_us_held_ctrl": bare * 1e6,
        f"{key}_tick_over_bare_mj_step_held_ctrl": tick / bare,
    }


def _subproc_rates(env_id: str, steps: int, kwargs: dict) -> dict[str, float]:
    """``SubprocVecEnv`` steps per second with 1 and 2 workers, and their ratio."""
    one = _vec_rate(env_id, 1, steps, kwargs)
    two = _vec_rate(env_id, 2, steps, kwargs)
    return {
        f"{env_id}_subproc_1_worker_steps_per_s": one,
        f"{env_id}_subproc_2_workers_steps_per_s": two,
        f"{env_id}_subproc_2_over_1": two / one,
    }


def bench_envs(quick: bool = False) -> dict[str, float]:
    """Env steps/s and ticks/s per env and mode, against bare mj_step and Gymnasium's Ant-v5."""
    import gymnasium as gym

    import hexapod_env
    from hexapod_env.envs import CONTROL_MODES

    steps = 300 if quick else 1150  # the paper's episode
    repeats = 1 if quick else 3
    held_repeats = 1 if quick else 5
    out: dict[str, float] = {}
    for env_id in hexapod_env.ENV_IDS:
        if env_id == HEXAPOD_ID:  # its own section
            continue
        for mode in CONTROL_MODES:
            env = gym.make(env_id, control_mode=mode)
            out |= _env_tick_rates(env, env_id, mode, steps, repeats)
            out |= _held_ctrl_rates(env, env_id, mode, steps, held_repeats)
            env.close()
        out |= _subproc_rates(env_id, steps // 2, {"control_mode": "gains"})
    try:
        ant = gym.make("Ant-v5")
    except Exception:  # pragma: no cover - Gymnasium without the MuJoCo envs
        return out
    rate = max(_env_rate(ant, steps) for _ in range(repeats))
    out["Ant-v5_steps_per_s"] = rate
    out["Ant-v5_sim_s_per_wall_s"] = rate * ant.unwrapped.dt
    out["Ant-v5_bare_mj_step_us"] = _bare_step_us(ant.unwrapped.model, 20 * steps, hold=False)
    ant.close()
    return out


HEXAPOD_ID = "Hexapod-v0"


def _sim_and_replay(env, n_ticks: int) -> tuple[float, float]:
    """(us per tick of the env's ``LegSimulation.advance`` alone, us per bare ``mj_step``
    replaying its motor commands), over ``n_ticks`` ticks from a seeded reset: the same
    configured simulation the env steps (body layer, six controllers, sensors), called in one
    ``advance`` without the env's observation, reward and bookkeeping."""
    u = env.unwrapped
    env.reset(seed=0)
    sim = u.sim
    n_ticks = min(n_ticks, sim.n_ticks - sim.tick)
    qpos0, qvel0 = u.data.qpos.copy(), u.data.qvel.copy()
    noise = np.zeros((n_ticks, sim.n_legs, 2))
    start = time.perf_counter()
    ticks, _status, log = sim.advance(n_ticks, noise)
    sim_us = (time.perf_counter() - start) / max(ticks, 1) * 1e6
    from hexapod_env import layout

    ctrl = log[:, :, layout.L_TAU : layout.L_TAU + 3]
    act = np.array([leg.actuator_ids for leg in sim.legs])
    return sim_us, _replay_us(u.model, qpos0, qvel0, ctrl, act)


def bench_hexapod(quick: bool = False) -> dict[str, float]:
    """Hexapod-v0's cost against bare ``mj_step`` (see the module docstring), walking with the
    built-in controller's zero action (``torque`` mode: zero torque, the robot sinks down)."""
    import gymnasium as gym

    import hexapod_env  # noqa: F401  (registers the envs)
    from hexapod_env.body_plan import plan_walk
    from hexapod_env.envs import CONTROL_MODES

    # quick: 2 s of walking, 60 steps; full: the default 20 s episode (1050 steps), best of 3
    kwargs = {"walk_time": 2.0} if quick else {}
    steps = 60 if quick else 1050
    repeats = 1 if quick else 3
    held_repeats = 1 if quick else 5
    out: dict[str, float] = {}
    for mode in CONTROL_MODES:
        env = gym.make(HEXAPOD_ID, control_mode=mode, **kwargs)
        _episode_and_replay(env, 5)  # compile / plan outside the timing
        out |= _env_tick_rates(env, HEXAPOD_ID, mode, steps, repeats)
        out |= _held_ctrl_rates(env, HEXAPOD_ID, mode, steps, held_repeats)
        if mode == "gains":
            skip = env.unwrapped.frame_skip
            sims = [_sim_and_replay(env, steps * skip) for _ in range(repeats)]
            sim_us, sim_bare = min(r[0] for r in sims), min(r[1] for r in sims)
            out[f"{HEXAPOD_ID}_simulation_us_per_tick"] = sim_us
            out[f"{HEXAPOD_ID}_simulation_bare_mj_step_us"] = sim_bare
            out[f"{HEXAPOD_ID}_simulation_over_bare_mj_step"] = sim_us / sim_bare
            u = env.unwrapped
            walk, dt = u.walk, u.model.opt.timestep
            n_ticks = round((walk.stand_time + u.walk_time) / dt) + 1
            out["plan_walk_s_per_episode"] = min(
                timeit.repeat(
                    lambda w=walk, n=n_ticks, d=dt: plan_walk(w, n, d),
                    number=1,
                    repeat=1 if quick else 3,
                )
            )
            out["plan_walk_episode_s"] = (n_ticks - 1) * dt
        env.close()
    out |= _set_command_cost(kwargs, repeats)
    vec_steps = 30 if quick else 500
    vec_kwargs = {"control_mode": "gains", **kwargs}
    out |= _subproc_rates(HEXAPOD_ID, vec_steps, vec_kwargs)
    return out


def _set_command_cost(kwargs: dict, repeats: int) -> dict[str, float]:
    """Hexapod-v1's ``set_command`` mid-episode (the whole episode replanned), best of
    ``repeats`` calls alternating between two commands, against ``plan_walk`` of the same
    episode (``set_command_over_plan_walk``) and the episode's simulated time."""
    import gymnasium as gym

    from hexapod_env.body_plan import plan_walk

    env: Any = gym.make("Hexapod-v1", **kwargs).unwrapped  # the project's env (set_command)
    env.reset(seed=0)
    action = np.zeros(env.action_space.shape)
    for _ in range(5):
        env.step(action)
    commands = [(0.0, 0.1, 0.0), (0.1, 0.0, 0.0)]
    times = []
    for k in range(max(repeats, 2)):
        t0 = time.perf_counter()
        env.set_command(*commands[k % 2])
        times.append(time.perf_counter() - t0)
    plan = env._plan
    walk, dt, n_ticks = env._episode_walk, plan.dt, plan.n_ticks
    plan_s = min(
        timeit.repeat(lambda: plan_walk(walk, n_ticks, dt), number=1, repeat=max(repeats, 2))
    )
    env.close()
    return {
        "Hexapod-v1_set_command_s": min(times),
        "Hexapod-v1_set_command_over_plan_walk": min(times) / plan_s,
        "Hexapod-v1_set_command_episode_s": (n_ticks - 1) * dt,
    }


def _fixed_episode_comparison(env, repeats: int = 5) -> dict[str, float]:
    """(seconds per tick of the whole fixed-episode call without its reset, of its compiled
    loop alone, of a bare loop; steps; ticks), best of ``repeats`` alternations.

    Each alternation runs :func:`hexapod_env.fixed_episode.run_fixed_episode` with the zero
    action (the built-in controller) from a seeded reset, then a bare ``mujoco.mj_step`` loop
    of as many ticks on the same model from the reset's (qpos, qvel), its ctrl held at the
    last ctrl the episode applied (as :func:`_held_ctrl_comparison`)."""
    from hexapod_env.fixed_episode import run_fixed_episode

    u = env.unwrapped
    zero = np.zeros(env.action_space.shape, dtype=env.action_space.dtype)
    data = mujoco.MjData(u.model)
    best = {"call": math.inf, "loop": math.inf, "bare": math.inf}
    steps = ticks = 0
    for _ in range(repeats):
        env.reset(seed=0)
        qpos0, qvel0 = u.data.qpos.copy(), u.data.qvel.copy()
        episode = run_fixed_episode(env, zero, 0)
        if not episode.compiled:
            raise RuntimeError("the fixed-episode bench needs the compiled path")
        steps, ticks = episode.steps, max(u.sim.tick, 1)
        seconds = episode.seconds
        bare = _bare_held_s(u, data, qpos0, qvel0, ticks) / ticks
        call = (seconds["loop"] + seconds["replay"]) / ticks
        for key, value in (("call", call), ("loop", seconds["loop"] / ticks), ("bare", bare)):
            best[key] = min(best[key], value)
    return best | {"steps": steps, "ticks": ticks}


def bench_fixed_episodes(quick: bool = False) -> dict[str, float]:
    """Whole fixed-controller episodes in one compiled call (:mod:`hexapod_env.fixed_episode`),
    every registered env, the built-in controller (``gains``, zero action), against a bare
    ``mj_step`` loop (see :func:`_fixed_episode_comparison`): ``<env id>_fixed_episode_*``.
    ``tick_over_bare_mj_step``: the whole call (compiled loop and the env's replay of its
    records; not the reset); ``loop_tick_over_bare_mj_step``: the compiled loop alone."""
    import gymnasium as gym

    import hexapod_env

    out: dict[str, float] = {}
    for env_id in hexapod_env.ENV_IDS:
        walking = env_id.startswith("Hexapod-")
        kwargs = {"walk_time": 2.0} if walking and quick else {}
        if quick and not walking:
            kwargs = {"n_steps": 1}
        env = gym.make(env_id, control_mode="gains", **kwargs)
        _fixed_episode_comparison(env, 1)  # compile / plan outside the timing
        best = _fixed_episode_comparison(env, 1 if quick else 5)
        env.close()
        key = f"{env_id}_fixed_episode"
        out[f"{key}_steps_per_s"] = best["steps"] / (best["call"] * best["ticks"])
        out[f"{key}_us_per_tick"] = best["call"] * 1e6
        out[f"{key}_loop_us_per_tick"] = best["loop"] * 1e6
        out[f"{key}_bare_mj_step_us"] = best["bare"] * 1e6
        out[f"{key}_tick_over_bare_mj_step"] = best["call"] / best["bare"]
        out[f"{key}_loop_tick_over_bare_mj_step"] = best["loop"] / best["bare"]
    return out


SECTIONS = {
    "controller": bench_controller,
    "physics": bench_physics,
    "envs": bench_envs,
    "hexapod": bench_hexapod,
    "fixed_episodes": bench_fixed_episodes,
}


def bench_sweep(quick: bool = False) -> dict[str, float]:
    """Training throughput of :mod:`hexapod_env.train.sweep` on this machine: total PPO env steps
    per second with 1 and with 2 concurrent trials of the ``train`` trainable (``gains`` mode, one
    env per trial, 1 CPU each), in one local Ray runtime, and their ratio.

    Each trial reports at 4 evenly spaced evaluations; its rate is the timesteps between its
    first and last report over the time between them (Ray start-up, imports and the final
    evaluation left out, the short held-out evaluations in). The 2-trial figure is the sum of
    both trials' rates. Needs the ``sweep`` extra (Ray Tune) and 2 free cores to mean anything.
    """
    import tempfile
    from pathlib import Path

    import yaml

    from hexapod_env.train.ray_runtime import start_ray
    from hexapod_env.train.sweep import run_sweep

    steps = 4096 if quick else 16384
    out: dict[str, float] = {}
    started = start_ray(num_cpus=2, log_to_driver=False)  # local: loopback, no usage stats
    import ray

    try:
        with tempfile.TemporaryDirectory() as tmp:
            for trials in (1, 2):
                config = {
                    "name": f"bench_{trials}",
                    "trainable": "train",
                    "max_concurrent": trials,
                    "max_failures": 0,
                    "space": {
                        "control_mode": "gains",
                        "seed": {"grid_search": list(range(1, trials + 1))},
                        "timesteps": steps,
                        "eval_freq": steps // 4,
                        "eval_episodes": 1,
                        "env_kwargs": {"n_steps": 1},
                        "hyperparameters": {"n_steps": 512, "batch_size": 128, "n_epochs": 4},
                    },
                }
                path = Path(tmp) / f"bench_{trials}.yaml"
                path.write_text(yaml.safe_dump(config))
                start = time.perf_counter()
                results = run_sweep(path, Path(tmp) / f"bench_{trials}", aggregate=False)
                out[f"sweep_{trials}_trials_wall_s"] = time.perf_counter() - start
                rate = 0.0
                for result in results:
                    if result.error is not None:
                        raise RuntimeError(f"bench sweep trial failed: {result.error}")
                    history = result.metrics_dataframe
                    span = history["time_total_s"].iloc[-1] - history["time_total_s"].iloc[0]
                    rate += (history["timesteps"].iloc[-1] - history["timesteps"].iloc[0]) / span
                out[f"sweep_{trials}_trials_steps_per_s"] = rate
    finally:
        if started:
            ray.shutdown()
    out["sweep_2_over_1"] = out["sweep_2_trials_steps_per_s"] / out["sweep_1_trials_steps_per_s"]
    return out


def machine() -> dict[str, str]:

    return {
        "python": platform.python_version(),
        "platform": platform.platform(),
        "processor": platform.processor() or platform.machine(),
        "cpus": str(os.cpu_count()),
        "mujoco": mujoco.__version__,
        "numba": numba.__version__,
        "numpy": np.__version__,
    }


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--json", help="write the results to this JSON file")
    parser.add_argument("--quick", action="store_true", help="fewer repetitions (smoke test)")
    parser.add_argument("--only", nargs="+", choices=sorted(SECTIONS), help="sections to run")
    parser.add_argument(
        "--sweep",
        action="store_true",
        help="measure the Ray Tune sweep's throughput (1 vs 2 concurrent trials) instead "
        "(with --only: as well)",
    )
    args = parser.parse_args(argv)
    result: dict = {"machine": machine(), "date": time.strftime("%Y-%m-%d %H:%M:%S")}
    sections = {**SECTIONS, "sweep": bench_sweep}
    names = args.only or ([] if args.sweep else list(SECTIONS))
    for name in [*names, *(["sweep"] if args.sweep else [])]:
        result[name] = sections[name](args.quick)
        print(f"[{name}]")
        for key, value in result[name].items():
            print(f"  {key:52s} {value:10.3f}")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(result, fh, indent=2)
    return result


if __name__ == "__main__":
    main()
