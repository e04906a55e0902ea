"""Evaluate controllers on the same seeds: the paper's hybrid, simpler laws, trained agents.

    python -m eval.evaluate --policy paper --policy dynamic --episodes 3 --out runs/eval

``--policy`` (repeatable) is a baseline (``paper``, ``kinematic``, ``dynamic``, ``threshold``,
``constant:a1,a2,...`` with values in [-1, 1], see :mod:`baselines`), ``builtin`` (the built-in
controller: ``gains`` mode, zero action), ``tuned:<file>`` (a tuned fixed-gain baseline, see
:mod:`baselines.tuned`), or the path of a Stable-Baselines3 model saved by :mod:`train.train`
(the ``run.json`` beside it describes its network and ``vecnormalize.json`` its observation
statistics; only the model's tensors are read, nothing is unpickled). Every policy runs the
same ``--episodes`` episodes with seeds ``--seed``, ``--seed`` + 1, ... of ``--env`` with the
given env kwargs. Each policy acts in ``--control-mode`` if given; otherwise in the mode it needs
(``paper``: the env's default, where zero action is the built-in controller; ``kinematic``,
``dynamic``, ``threshold``: ``switch``; ``builtin`` and ``tuned:``: ``gains``; a trained model:
the mode it was trained in). All modes share the physics and the seeds.

A ``tuned:`` file brings its env kwargs (variant, forced law, gain range, scenario): the command
line's scenario kwargs win over the file's (to test the same controller on another scenario),
but a command line that changes what the controller *is* (``control_mode``, ``variant``,
``law``, ``gain_range``) is refused.

It prints a comparison table (foot error per axis and per phase in mm, computed at the 1 kHz
physics rate; switches, motor energy, return, timing) and writes into ``--out``:
``metrics.json`` (strict JSON: an unvisited phase's error is ``null``), ``steps.csv`` (one row
per agent step and leg) and PNG figures (reference vs
foot per axis with the dynamic law shaded, error per axis, 3-D foot trace, DSmT masses, error per
phase). Outputs of an earlier evaluation in ``--out`` are removed first. Every file is written
atomically and never through a link (:mod:`hexapod_env.folder_files`): a full disk stops the
evaluation with one line naming the file not written and those kept (exit 1), never a partial
file.

On a walking robot (``Hexapod-v0``) the summary also has ``body`` (the walk, from the agent
steps' torso pose: ``distance_m``, ``forward_speed_mps``, ``command_speed_mps``,
``speed_error_mps`` / ``speed_error_fraction``, ``height_min_mm`` / ``height_max_mm`` against
the nominal height, ``tilt_max_deg``, ``lateral_drift_m``, ``falls``, ...; see
:func:`eval.metrics.body_metrics`, taken from the end of the stand to the episode's end) and
``legs`` (per leg: swing and support foot error per axis, switches, energy, contact share; see
:func:`eval.metrics.leg_metrics`); two more tables print them, ``steps.csv`` gains the body's
columns (``body_x`` ... ``cmd_wz``, ``fell``) and four figures per policy are added: the body's
x-y trajectory against the commanded one (``*_body_xy.png``), height and tilt over time
(``*_height_tilt.png``), the gait diagram of foot contacts against the planned support
(``*_gait.png``), and the DSmT masses of every leg (``*_dsmt.png``, one panel per leg).
The leg figures (``*_axes``, ``*_errors``, ``*_trace3d``) show the first leg (front_left).
Flattened (:func:`eval.metrics.flatten_metrics`) the new names are ``body/distance_m``,
``legs/front_left/phases/swing/z/mean_mm``, ...: the TensorBoard tags of the training's
evaluations.

    python -m eval.evaluate --env Hexapod-v0 --policy paper --policy builtin --episodes 2 \
        --out runs/eval_hexapod
"""

from __future__ import annotations

import argparse
import csv
import fnmatch
import functools
import json
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import gymnasium as gym
import numpy as np

import hexapod_env
from baselines import POLICIES, make_policy
from baselines.models import ModelError, ModelPolicy, load_trained_policy, run_metadata
from eval.contact_metrics import contact_metrics, gait_contact_metrics
from eval.metrics import (  # aggregate_metrics: re-exported, it lived here
    aggregate_metrics,
    body_metrics,
    jsonable,
    leg_metrics,
    tracking_metrics,
)
from eval.protocol import BUILTIN
from hexapod_env.cli import check_seed, parse_env_kwarg
from hexapod_env.folder_files import (
    FolderFileError,
    atomic_path,
    atomic_write,
    atomic_write_text,
    is_disk_full,
    list_inside,
    remove_inside,
)

__all__ = [
    "BUILTIN",
    "EpisodeRecord",
    "ModelPolicy",
    "aggregate_metrics",
    "episode_metrics",
    "evaluate",
    "load_policy",
    "main",
    "run_episode",
    "run_metadata",
]

# CLI flag -> env kwarg (type) for the scenario arguments users change most
ENV_FLAGS = {
    "--control-mode": ("control_mode", str),
    "--variant": ("variant", str),
    "--reference-shape": ("reference_shape", str),
    "--switching-rule": ("switching_rule", str),
    "--mount": ("mount", str),
    "--payload-kg": ("payload_kg", float),
    "--terrain": ("terrain", str),
    "--roughness": ("roughness", float),
    "--step-height": ("step_height", float),
    "--force-noise": ("force_noise_std", float),
    "--proximity-noise": ("proximity_noise_std", float),
    "--push-force": ("push_force", float),
    "--mass-randomization": ("mass_randomization", float),
    "--friction-randomization": ("friction_randomization", float),
    "--frame-skip": ("frame_skip", int),
    "--reset-noise-scale": ("reset_noise_scale", float),
    "--n-steps": ("n_steps", int),
    "--law": ("law", str),
    "--mass-error": ("mass_error", float),
    "--inertia-error": ("inertia_error", float),
    "--length-error": ("length_error", float),
    "--payload-range": ("payload_range", "range"),
    "--joint-friction": ("joint_friction", "range"),
    "--joint-damping": ("joint_damping", "range"),
    "--actuator-lag": ("actuator_lag", float),
    "--actuator-delay-ticks": ("actuator_delay_ticks", int),
    "--sensor-latency-ticks": ("sensor_latency_ticks", int),
    "--encoder-resolution": ("encoder_resolution", float),
    "--ground-stiffness-range": ("ground_stiffness_range", "range"),
    "--ground-damping-range": ("ground_damping_range", "range"),
}


def _value_range(text: str) -> tuple[float, float]:
    """``"lo,hi"`` -> (lo, hi), for the range-valued realism flags."""
    parts = text.split(",")
    try:
        lo, hi = (float(p) for p in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(f"needs two numbers 'lo,hi', got {text!r}") from None
    return lo, hi


BASELINE_MODE = {
    "kinematic": "switch",
    "dynamic": "switch",
    "threshold": "switch",
    BUILTIN: "gains",
}
# env kwargs that define a tuned controller: the command line may not change them
TUNED_CONTROLLER_KWARGS = ("control_mode", "variant", "law", "gain_range")
# the files an evaluation writes into --out (cleared before a new one writes)
OUTPUT_PATTERNS = ("metrics.json", "steps.csv", "*_axes.png", "*_errors.png", "*_trace3d.png")
OUTPUT_PATTERNS += ("*_dsmt.png", "phase_errors.png")
OUTPUT_PATTERNS += ("*_body_xy.png", "*_height_tilt.png", "*_gait.png")  # a walking robot's
# per-step body samples a walking robot's info carries: record key -> info key
BODY_SAMPLES = {
    "time": "time",
    "position": "body_position",
    "yaw": "yaw",
    "roll": "roll",
    "pitch": "pitch",
    "tilt": "tilt",
    "command": "command",
    "velocity": "body_velocity",
    "contact": "contact",
    "fell": "fell",
}


@dataclass
class EpisodeRecord:
    """One episode of one policy: per-tick arrays (ticks, n_legs, ...), per-step rows; for a
    walking robot ``body``: per-step samples (the first at reset) of :data:`BODY_SAMPLES`, and
    ``walk_start`` (s), ``nominal_height`` (m), ``leg_names``."""

    seed: int
    ticks: dict[str, np.ndarray]
    rows: list[dict] = field(default_factory=list)
    body: dict[str, np.ndarray] = field(default_factory=dict)
    walk_start: float = 0.0
    nominal_height: float = float("nan")
    gait_period: float = float("nan")
    leg_names: tuple[str, ...] = ()
    episode_return: float = 0.0
    steps: int = 0
    env_seconds: float = 0.0
    policy_seconds: float = 0.0
    diverged: bool = False
    reward_terms: dict[str, float] = field(default_factory=dict)


def _is_baseline(spec: str) -> bool:
    return spec in POLICIES or spec == BUILTIN or spec.startswith("constant:")


def load_tuned_spec(spec: str):
    """The :class:`baselines.tuned.TunedBaseline` of a ``tuned:<file>`` spec."""
    from baselines.tuned import load_tuned

    path = spec.split(":", 1)[1]
    if not path:
        raise ValueError("--policy tuned:<file> needs the file of a tuned baseline")
    return load_tuned(path)


def load_policy(spec: str, env) -> object:
    """A baseline by name, ``builtin``, ``tuned:<file>``, or a model saved by
    :mod:`train.train` by path, acting in ``env`` (a model is loaded without unpickling)."""
    if spec == BUILTIN:
        if env.unwrapped.control_mode not in ("gains", "residual"):
            raise ValueError(
                "builtin is the zero action of 'gains' / 'residual' mode, the env is in "
                f"{env.unwrapped.control_mode!r}"
            )
        return make_policy("paper", env)
    if spec.startswith("constant:"):
        _check_constant(spec, env)
        return make_policy(spec, env)
    if spec in POLICIES:
        return make_policy(spec, env)
    if spec.startswith("tuned:"):
        return load_tuned_spec(spec).policy(env)
    path = Path(spec)
    if not path.exists() and path.with_suffix(".zip").exists():
        path = path.with_suffix(".zip")
    if not path.is_file():
        raise ValueError(
            f"--policy {spec!r} is neither a baseline ({', '.join([*POLICIES, BUILTIN])}, "
            "constant:..., tuned:<file>) nor a model file"
        )
    return load_trained_policy(path, env)


def _check_constant(spec: str, env) -> None:
    try:
        values = np.array([float(v) for v in spec.split(":", 1)[1].split(",")])
    except ValueError:
        raise ValueError(f"constant policy needs numbers, got {spec!r}") from None
    low, high = env.action_space.low, env.action_space.high
    if values.size not in (1, low.size):
        raise ValueError(f"{spec!r}: give 1 or {low.size} values (the action has {low.size})")
    if not np.all(np.isfinite(values)) or np.any(values < low) or np.any(values > high):
        raise ValueError(
            f"{spec!r}: every value must lie in the action space's [{low.min():g}, "
            f"{high.max():g}] (values outside would be clipped)"
        )


def policy_mode(spec: str, explicit: str | None) -> str | None:
    """The control mode a policy acts in (None: the env's default)."""
    if spec == BUILTIN or spec.startswith("tuned:"):
        if explicit not in (None, "gains"):
            raise ValueError(f"--policy {spec} acts in 'gains' mode, --control-mode {explicit}")
        return "gains"
    if explicit is not None:
        return explicit
    if _is_baseline(spec):
        return BASELINE_MODE.get(spec)
    mode = run_metadata(Path(spec)).get("env_kwargs", {}).get("control_mode")
    if mode is not None and not isinstance(mode, str):
        raise ModelError(f"the run.json of {spec}: control_mode must be a string, got {mode!r}")
    return mode


def _policy_env_kwargs(spec: str, env_id: str, env_kwargs: dict, mode: str | None) -> dict:
    """The env kwargs a policy runs with: ``env_kwargs`` and its mode; a tuned baseline's file
    kwargs under them (see the module docstring for which wins)."""
    kwargs = dict(env_kwargs)
    if spec.startswith("tuned:"):
        tuned = load_tuned_spec(spec)
        if tuned.env_id != env_id:
            raise ValueError(f"{spec} was tuned on {tuned.env_id}, this evaluation runs {env_id}")
        file_kwargs = tuned.make_env_kwargs()
        for key in TUNED_CONTROLLER_KWARGS:
            if key in kwargs and key in file_kwargs and kwargs[key] != file_kwargs[key]:
                raise ValueError(
                    f"{spec} defines {key}={file_kwargs[key]!r}; the command line asks for "
                    f"{kwargs[key]!r}: a tuned controller runs with its own {key}"
                )
        kwargs = {**file_kwargs, **kwargs}
    return kwargs | ({"control_mode": mode} if mode else {})


def run_episode(env, policy, seed: int, max_steps: int | None = None) -> EpisodeRecord:
    """Run one seeded episode; collect the 1 kHz ticks and one row per agent step and leg."""
    u = env.unwrapped
    built_on = getattr(policy, "_envs", None)
    if built_on and not any(e is u for e in built_on):
        raise ValueError(
            f"{type(policy).__name__} was built on another env and reads that env's internals; "
            "build the policy on the env it runs in"
        )
    obs, info = env.reset(seed=seed)
    ticks: dict[str, list] = {}
    record = EpisodeRecord(seed=seed, ticks={}, leg_names=_leg_names(u))
    walking = "body_position" in info
    body: dict[str, list] = {key: [] for key in BODY_SAMPLES} if walking else {}
    if walking:
        record.walk_start = float(getattr(getattr(u, "walk", None), "stand_time", 0.0))
        record.nominal_height = float(u.nominal_height)
        record.gait_period = float(u.walk.cycle)
        _add_body_sample(body, info)
    start_flag = np.array([True])
    while True:
        t0 = time.perf_counter()
        action, _ = policy.predict(obs, episode_start=start_flag, deterministic=True)
        t1 = time.perf_counter()
        start_flag = np.array([False])
        obs, reward, terminated, truncated, info = env.step(action)
        t2 = time.perf_counter()
        record.policy_seconds += t1 - t0
        record.env_seconds += t2 - t1
        record.episode_return += float(reward)
        record.steps += 1
        for key, value in u.last_step_ticks().items():
            ticks.setdefault(key, []).append(value)
        for key, value in info.items():
            if key.startswith("reward_"):
                record.reward_terms[key] = record.reward_terms.get(key, 0.0) + float(value)
        record.rows.extend(_rows(u, info, reward, record.steps))
        if walking:
            _add_body_sample(body, info)
        record.diverged = record.diverged or bool(info.get("diverged", False))
        if terminated or truncated or (max_steps is not None and record.steps >= max_steps):
            break
    record.ticks = {k: np.concatenate(v) for k, v in ticks.items()}
    record.body = {k: np.array(v) for k, v in body.items()}
    return record


def _leg_names(env) -> tuple[str, ...]:
    """The legs' names (their prefixes without the trailing ``_``; ``leg<i>`` if unnamed)."""
    u = env.unwrapped
    names = [getattr(leg, "prefix", "").rstrip("_") for leg in u.sim.legs]
    return tuple(name or f"leg{i}" for i, name in enumerate(names))


def _add_body_sample(body: dict[str, list], info: dict) -> None:
    for key, info_key in BODY_SAMPLES.items():
        body[key].append(np.array(info[info_key], dtype=bool if key == "fell" else float))


def _rows(env, info: dict, reward: float, step: int) -> list[dict]:
    n = env.n_legs
    err = np.atleast_2d(info["foot_error"])
    foot = np.atleast_2d(info["foot_position"])
    ref = np.atleast_2d(info["foot_reference"])
    masses = np.atleast_2d(info["dsmt_masses"])
    out = []
    for leg in range(n):

        def pick(key, leg=leg):
            return np.atleast_1d(info[key])[leg]

        out.append(
            {
                "step": step,
                "time": info["time"],
                "leg": leg,
                "phase": int(pick("phase")),
                "ref_x": ref[leg, 0],
                "ref_y": ref[leg, 1],
                "ref_z": ref[leg, 2],
                "foot_x": foot[leg, 0],
                "foot_y": foot[leg, 1],
                "foot_z": foot[leg, 2],
                "err_x": err[leg, 0],
                "err_y": err[leg, 1],
                "err_z": err[leg, 2],
                "active_law": float(pick("active_law")),
                "decided_law": int(pick("decided_law")),
                "m_D": masses[leg, 0],
                "m_C": masses[leg, 1],
                "m_DuC": masses[leg, 2],
                "m_DnC": masses[leg, 3],
                "contact": int(pick("contact")),
                "switches": int(pick("switches")),
                "reward": reward,
                **{k: v for k, v in info.items() if k.startswith("reward_")},
                **_body_columns(info, leg),
            }
        )
    return out


def _body_columns(info: dict, leg: int) -> dict:
    """A walking robot's body columns of ``steps.csv`` (none for a leg): torso position (world,
    m), tilt, roll, pitch, yaw (deg), body velocity and the mean command over the step (body
    frame: vx, vy m/s, wz rad/s), the fall flag, the leg's posture shift (m) and planned load
    (N)."""
    if "body_position" not in info:
        return {}
    pos, vel, cmd = info["body_position"], info["body_velocity"], info["command"]
    return {
        "body_x": pos[0],
        "body_y": pos[1],
        "body_z": pos[2],
        "tilt_deg": info["tilt"],
        "roll_deg": float(np.degrees(info["roll"])),
        "pitch_deg": float(np.degrees(info["pitch"])),
        "yaw_deg": float(np.degrees(info["yaw"])),
        "body_vx": vel[0],
        "body_vy": vel[1],
        "body_wz": vel[2],
        "cmd_vx": cmd[0],
        "cmd_vy": cmd[1],
        "cmd_wz": cmd[2],
        "fell": int(info["fell"]),
        "posture_shift": float(np.atleast_1d(info["posture_shift"])[leg]),
        "planned_load": float(np.atleast_1d(info["planned_load"])[leg]),
    }


def episode_metrics(record: EpisodeRecord, dt: float) -> dict:
    """Tracking metrics over all legs' ticks of one episode (legs pooled)."""
    t = record.ticks
    n_legs = t["foot"].shape[1]
    flat = {k: v.reshape(-1, *v.shape[2:]) if v.ndim > 1 else v for k, v in t.items()}
    legs = [slice(i, None, n_legs) for i in range(n_legs)]
    per_leg = [
        tracking_metrics(
            flat["reference"][s],
            flat["foot"][s],
            flat["phase"][s],
            flat["dynamic"][s],
            dt,
            power=flat["power"][s],
            torque=flat["torque"][s],
        )
        for s in legs
    ]
    pooled = tracking_metrics(
        flat["reference"], flat["foot"], flat["phase"], flat["dynamic"], dt, power=flat["power"]
    )
    pooled["switches"] = int(sum(m["switches"] for m in per_leg))
    pooled["energy_J"] = float(sum(m["energy_J"] for m in per_leg))
    pooled["return"] = record.episode_return
    pooled.update(record.reward_terms)  # each reward_* term summed over the episode
    pooled["steps"] = record.steps
    pooled["diverged"] = record.diverged
    if record.body:
        b = record.body
        pooled["body"] = body_metrics(
            b["time"],
            b["position"],
            b["yaw"],
            b["tilt"],
            b["command"],
            b["fell"],
            record.nominal_height,
            record.walk_start,
        )
    # records without the contact columns (built by hand, or by an env without them): no
    # contact section
    contact_of = _contact_quality(record, dt) if "contact_force" in t else None
    if n_legs == 1 and contact_of is not None:
        pooled["contact"] = contact_of(0)
    if n_legs > 1:
        names = record.leg_names or tuple(f"leg{i}" for i in range(n_legs))
        contact = record.body.get("contact")
        pooled["legs"] = {
            names[i]: {
                **leg_metrics(
                    flat["reference"][s],
                    flat["foot"][s],
                    flat["phase"][s],
                    flat["dynamic"][s],
                    dt,
                    power=flat["power"][s],
                    contact=None if contact is None else contact[1:, i],
                ),
                **({} if contact_of is None else {"contact": contact_of(i)}),
            }
            for i, s in enumerate(legs)
        }
    return pooled


def _contact_quality(record: EpisodeRecord, dt: float):
    """leg index -> that foot's contact quality (:mod:`eval.contact_metrics`) from the true
    contact force; a walking robot's leg adds its touchdowns per cycle and duty factor."""
    t = record.ticks

    def of(leg: int) -> dict:
        out = contact_metrics(
            t["phase"][:, leg],
            t["contact_force"][:, leg],
            t["ground"][:, leg, :2],
            dt,
            t["intended_load"][:, leg],
        )
        if record.body:
            walking = t["time"] >= record.walk_start
            out.update(
                gait_contact_metrics(t["contact_force"][:, leg], walking, dt, record.gait_period)
            )
        return out

    return of


@functools.lru_cache(maxsize=8)
def _builtin_controller_us(variant: str, rule: str, n_legs: int) -> float:
    """Compiled cost of one built-in controller tick per leg (measured once per setting)."""
    from eval.timing import controller_tick_us
    from hexapod_env.controllers import HybridController

    return controller_tick_us(HybridController(variant=variant, rule=rule, n_legs=n_legs))


def evaluate(
    env_id: str = "HexapodLeg-v1",
    policies: tuple[str, ...] = ("paper",),
    episodes: int = 1,
    seed: int = 0,
    env_kwargs: dict | None = None,
    out: Path | None = None,
    max_steps: int | None = None,
    progress: bool = True,
    plots: bool = True,
    labels: tuple[str, ...] | None = None,
    clear_out: bool = True,
) -> dict:
    """Run every policy on the same seeded episodes; returns (and writes) the metrics.

    Args:
        env_id: the env to run.
        policies: policy specs (see the module docstring).
        episodes: episodes per policy, seeds ``seed``, ``seed + 1``, ...
        seed: the first episode's seed.
        env_kwargs: env kwargs of every policy (``control_mode`` forces one mode for all).
        out: folder for ``metrics.json``, ``steps.csv`` and figures (None: write nothing).
        max_steps: cut episodes after this many agent steps (>= 1).
        progress: show a progress bar.
        plots: write the figures.
        labels: names of the policies in the table and files (default: the baseline's name,
            or a model's file name, with its folder when the file is called ``model``).
        clear_out: remove the outputs of an earlier evaluation in ``out`` first.

    Every policy and its env are built, and ``out`` checked, before the first episode runs, so
    bad input fails fast (ValueError)."""
    env_kwargs = dict(env_kwargs or {})
    explicit_mode = env_kwargs.pop("control_mode", None)
    if episodes < 1:
        raise ValueError(f"episodes must be >= 1, got {episodes}")
    if max_steps is not None and max_steps < 1:
        raise ValueError(f"max_steps must be >= 1, got {max_steps}")
    if labels is not None and len(labels) != len(policies):
        raise ValueError("labels must name every policy")
    seeds = [seed + k for k in range(episodes)]
    result: dict = {
        "env": env_id,
        "env_kwargs": env_kwargs | ({"control_mode": explicit_mode} if explicit_mode else {}),
        "seeds": seeds,
        "policies": {},
    }
    if out is not None:
        _prepare_out(Path(out), clear_out)
    prepared, used = [], set()
    try:
        for index, spec in enumerate(policies):
            mode = policy_mode(spec, explicit_mode)
            kwargs = _policy_env_kwargs(spec, env_id, env_kwargs, mode)
            try:
                env = gym.make(env_id, **kwargs)
            except (TypeError, ValueError) as exc:
                raise ValueError(f"--policy {spec}: the env rejects {kwargs}: {exc}") from exc
            prepared.append((spec, env, kwargs))
            policy = load_policy(spec, env)
            label = labels[index] if labels is not None else _label(spec)
            if label in used:
                label = f"{label}-{index}"
            used.add(label)
            prepared[-1] = (spec, env, policy, label, kwargs)
        records: dict[str, EpisodeRecord] = {}
        bar = _progress(len(policies) * episodes, progress)
        for _spec, env, policy, label, kwargs in prepared:
            env.reset(seed=seeds[0])  # warm up (compiles the kernels on a fresh install) untimed
            env.step(np.zeros(env.action_space.shape, dtype=env.action_space.dtype))
            per_episode, env_s, pol_s, ticks = [], 0.0, 0.0, 0
            for k, s in enumerate(seeds):
                record = run_episode(env, policy, s, max_steps)
                per_episode.append(episode_metrics(record, env.unwrapped.model.opt.timestep))
                env_s += record.env_seconds
                pol_s += record.policy_seconds
                ticks += len(record.ticks["time"])
                if k == 0:
                    records[label] = record
                bar.update(1)
            summary = aggregate_metrics(per_episode)
            summary["control_mode"] = env.unwrapped.control_mode
            if kwargs != result["env_kwargs"] | {"control_mode": env.unwrapped.control_mode}:
                summary["env_kwargs"] = kwargs
            summary["env_us_per_tick"] = env_s / max(ticks, 1) * 1e6
            steps = max(sum(m["steps"] for m in per_episode), 1)
            summary["policy_us_per_step"] = pol_s / steps * 1e6
            u = env.unwrapped
            summary["builtin_controller_us_per_leg_tick"] = _builtin_controller_us(
                u.variant, u.switching_rule, u.n_legs
            )
            summary["per_episode"] = per_episode
            result["policies"][label] = summary
        bar.close()
    finally:
        for entry in prepared:
            entry[1].close()
    print(format_table(result))
    if out is not None:
        _write(Path(out), result, records, plots)
    return result


def _prepare_out(out: Path, clear: bool) -> None:
    """Make ``out`` (or fail now, before any episode runs) and remove an earlier evaluation's
    outputs from it."""
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ValueError(f"--out {out} cannot be created: {exc}") from None
    if not out.is_dir() or not os.access(out, os.W_OK | os.X_OK):
        raise ValueError(f"--out {out} is not a writable folder")
    if clear:  # a link among them is removed, not followed
        for name, kind in list_inside(out).items():
            if any(fnmatch.fnmatchcase(name, pattern) for pattern in OUTPUT_PATTERNS):
                if kind == "dir":
                    raise ValueError(f"--out {out}: {name} is a folder, where an output goes")
                remove_inside(out, name)


def _label(spec: str) -> str:
    """A baseline's name; for a model, its file name, or ``<run>-<folder>`` for the
    ``<run>/best/model.zip`` layout of :mod:`train.train`."""
    if spec in POLICIES or spec == BUILTIN:
        return spec
    if spec.startswith("constant:"):
        return "constant"
    if spec.startswith("tuned:"):
        return Path(spec.split(":", 1)[1]).stem
    path = Path(spec)
    if path.stem == "model":
        return f"{path.resolve().parent.parent.name}-{path.resolve().parent.name}"
    return path.stem


def _progress(total: int, enabled: bool):
    from tqdm.auto import tqdm

    return tqdm(total=total, desc="episodes", unit="ep", disable=not enabled)


def format_table(result: dict) -> str:
    """The comparison table printed by :func:`evaluate`."""
    head = (
        f"{'policy':<30}{'mode':<9}{'phase':<9}"
        + "".join(f"{a + ' mean':>9}{a + ' max':>9}" for a in "xyz")
        + f"{'switch':>8}{'energy J':>10}{'return':>10}{'env us/tick':>12}{'ctrl us':>9}"
        + f"{'policy us':>11}"
    )
    lines = [
        f"{result['env']} {result['env_kwargs']}, seeds {result['seeds']}, errors in mm",
        head,
        "-" * len(head),
    ]
    for label, m in result["policies"].items():
        for i, phase in enumerate(("all", "homing", "swing", "support")):
            stats = m if phase == "all" else m["phases"][phase]
            cells = "".join(f"{stats[a]['mean_mm']:9.2f}{stats[a]['max_mm']:9.2f}" for a in "xyz")
            tail = ""
            if i == 0:
                tail = (
                    f"{m['switches']:8.1f}{m['energy_J']:10.1f}{m['return']:10.1f}"
                    f"{m['env_us_per_tick']:12.2f}{m['builtin_controller_us_per_leg_tick']:9.2f}"
                    f"{m['policy_us_per_step']:11.1f}"
                )
            name = label if i == 0 else ""
            mode = m["control_mode"] if i == 0 else ""
            lines.append(f"{name:<30}{mode:<9}{phase:<9}{cells}{tail}")
    lines.append(
        "env us/tick: the whole env step (physics, built-in controller, sensors, bookkeeping) "
        "per 1 ms tick; ctrl us: the built-in controller per leg-tick (compiled); policy us: "
        "predict() per agent step"
    )
    lines += ["", *_contact_table(result["policies"])]
    walking = {k: m for k, m in result["policies"].items() if "body" in m}
    if walking:
        lines += ["", *_body_table(walking)]
    multi_leg = {k: m for k, m in result["policies"].items() if "legs" in m}
    if multi_leg:
        lines += ["", *_legs_table(multi_leg)]
    return "\n".join(lines)


CONTACT_COLUMNS = (
    ("touchdown_peak_N", "peak N", 1),
    ("support_force_std_N", "std N", 1),
    ("support_force_max_N", "max N", 1),
    ("support_load_error_N", "load err N", 1),
    ("contact_breaks", "breaks", 1),
    ("airborne_fraction", "airborne %", 100),
    ("swing_contact_fraction", "scuff %", 100),
    ("slip_mm", "slip mm", 1),
)


def _defined_mean(values) -> float:
    """The mean of the finite ``values`` (NaN if none)."""
    finite = [v for v in values if np.isfinite(v)]
    return float(np.mean(finite)) if finite else float("nan")


def _contact_table(policies: dict) -> list[str]:
    """Contact quality per policy (a walking robot: the mean over its legs; breaks summed)."""
    columns = CONTACT_COLUMNS
    head = f"{'policy':<30}" + "".join(f"{title:>11}" for _, title, _ in CONTACT_COLUMNS)
    lines = ["contact (true contact force): touchdown peak, landed support force", head]
    lines.append("-" * len(head))
    for label, m in policies.items():
        if "contact" in m:
            c = m["contact"]
        elif "legs" in m:
            legs = [lm["contact"] for lm in m["legs"].values() if "contact" in lm]
            c = {k: _defined_mean([lc.get(k, np.nan) for lc in legs]) for k, *_ in columns}
            c["contact_breaks"] = float(sum(lc.get("contact_breaks", 0.0) for lc in legs))
        else:
            continue
        cells = "".join(f"{scale * c.get(k, np.nan):11.1f}" for k, _, scale in columns)
        lines.append(f"{label:<30}{cells}")
    lines.append(
        "peak: largest force in the 50 ms after a touchdown; std, max, load err: the force over "
        "landed support (err: against the load the foot is meant to carry); breaks: the foot "
        "leaving the ground in landed support; airborne: planned support without contact; scuff: "
        "planned swing with contact (definitions: docs/metrics.md)"
    )
    return lines


def _body_table(policies: dict) -> list[str]:
    head = (
        f"{'policy':<30}{'distance m':>11}{'speed m/s':>10}{'min':>8}{'max':>8}{'cmd m/s':>9}"
        f"{'err %':>7}{'worst %':>8}{'height min':>11}{'max mm':>8}{'tilt max':>9}"
        f"{'drift cm':>9}{'max':>6}{'falls':>6}"
    )
    lines = ["body (the walk: from the end of the stand to the episode's end)", head]
    lines.append("-" * len(head))
    for label, m in policies.items():
        b = m["body"]
        lines.append(
            f"{label:<30}{b['distance_m']:11.3f}{b['forward_speed_mps']:10.4f}"
            f"{b['forward_speed_min_mps']:8.4f}{b['forward_speed_max_mps']:8.4f}"
            f"{b['command_speed_mps']:9.4f}{100 * b['speed_error_fraction']:7.1f}"
            f"{100 * b['speed_error_fraction_worst']:8.1f}{b['height_min_mm']:11.1f}"
            f"{b['height_max_mm']:8.1f}{b['tilt_max_deg']:9.2f}"
            f"{100 * b['lateral_drift_m']:9.1f}{100 * b['lateral_drift_max_m']:6.1f}"
            f"{int(b['falls']):6d}"
        )
    lines.append(
        "speed: distance / walk time (mean, min, max over episodes); cmd: mean commanded "
        "forward speed (start-up ramp included); err: (speed - cmd) / cmd, mean and worst "
        "episode; height: torso z - nominal, lowest / highest; tilt, drift: worst episode"
    )
    return lines


def _legs_table(policies: dict) -> list[str]:
    head = (
        f"{'policy':<30}{'leg':<14}"
        + "".join(f"{p[:5] + ' ' + a:>9}" for p in ("swing", "support") for a in "xyz")
        + f"{'3-D mean':>9}{'switch':>8}{'energy J':>10}{'contact %':>10}"
    )
    lines = ["per leg: mean |foot error| per phase and axis, mm", head, "-" * len(head)]
    for label, m in policies.items():
        for i, (leg, lm) in enumerate(m["legs"].items()):
            cells = "".join(
                f"{lm['phases'][p][a]['mean_mm']:9.2f}" for p in ("swing", "support") for a in "xyz"
            )
            contact = 100 * lm.get("contact_fraction", float("nan"))
            lines.append(
                f"{label if i == 0 else '':<30}{leg:<14}{cells}{lm['error_3d_mean_mm']:9.2f}"
                f"{lm['switches']:8.1f}{lm.get('energy_J', float('nan')):10.1f}{contact:10.1f}"
            )
    return lines


def _write(out: Path, result: dict, records: dict[str, EpisodeRecord], plots: bool) -> None:
    """The outputs, each written atomically into ``out``; if one cannot be written (a full
    disk) the error says which, and which were written before it."""
    written: list[str] = []
    try:
        _write_outputs(out, result, records, plots, written)
    except FolderFileError as exc:
        kept = ", ".join(written) if written else "none of this evaluation's files"
        raise FolderFileError(exc.path, f"{exc.reason}; kept in {out}: {kept}", exc.errno) from exc


def _write_outputs(out, result, records, plots: bool, written: list[str]) -> None:
    out.mkdir(parents=True, exist_ok=True)
    text = json.dumps(jsonable(result), indent=2, allow_nan=False)
    atomic_write_text(out, "metrics.json", text)
    written.append("metrics.json")
    rows = [
        {"policy": label, "seed": record.seed, **row}
        for label, record in records.items()
        for row in record.rows
    ]
    fields = list(dict.fromkeys(k for row in rows for k in row))  # a term may start late

    def write_csv(fh):
        writer = csv.DictWriter(fh, fieldnames=fields, restval="")
        writer.writeheader()
        writer.writerows(rows)

    atomic_write(out, "steps.csv", write_csv, text=True, newline="")
    written.append("steps.csv")
    if not plots:
        return
    from eval import plots as P

    def figure(name: str, plot, *args) -> None:
        with atomic_path(out, name) as path:  # eval.plots writes to a path: a private one
            plot(path, *args)
        written.append(name)

    for label, record in records.items():
        t = record.ticks
        leg = 0
        ref, foot, dyn = t["reference"][:, leg], t["foot"][:, leg], t["dynamic"][:, leg]
        time_s = t["time"]
        n_legs = t["foot"].shape[1]
        name = f"{label}: " if n_legs == 1 else f"{label}, {record.leg_names[leg]}: "
        figure(f"{label}_axes.png", P.plot_axes, time_s, ref, foot, dyn, f"{name}foot tracking")
        figure(f"{label}_errors.png", P.plot_errors, time_s, ref, foot, dyn, f"{name}foot error")
        figure(f"{label}_trace3d.png", P.plot_trace_3d, ref, foot, f"{name}foot trace")
        if n_legs == 1:
            figure(
                f"{label}_dsmt.png",
                P.plot_dsmt_masses,
                time_s,
                t["masses"][:, leg],
                dyn,
                f"{name}DSmT masses",
            )
        else:
            figure(
                f"{label}_dsmt.png",
                P.plot_dsmt_masses_legs,
                time_s,
                t["masses"],
                t["dynamic"],
                record.leg_names,
                f"{label}: DSmT masses per leg (seed {record.seed})",
            )
        if record.body:
            _plot_body(P, figure, label, record)
    figure(
        "phase_errors.png",
        P.plot_phase_errors,
        {label: m for label, m in result["policies"].items()},
        "Mean foot error per phase",
    )


def _plot_body(P, figure, label: str, record: EpisodeRecord) -> None:
    """The walking robot's figures of one recorded episode (``figure(name, plot, *args)``)."""
    b = record.body
    title = f"{label} (seed {record.seed})"
    figure(
        f"{label}_body_xy.png",
        P.plot_body_trajectory,
        b["time"],
        b["position"],
        b["yaw"],
        b["command"],
        title,
    )
    figure(
        f"{label}_height_tilt.png",
        P.plot_height_tilt,
        b["time"],
        b["position"][:, 2] - record.nominal_height,
        b["tilt"],
        np.degrees(b["roll"]),
        np.degrees(b["pitch"]),
        record.walk_start,
        title,
    )
    t = record.ticks
    figure(
        f"{label}_gait.png",
        P.plot_gait_diagram,
        b["time"][1:],
        b["contact"][1:],
        t["time"],
        t["phase"],
        record.leg_names,
        title,
    )


def _env_of_models(policies: tuple[str, ...], env_id: str | None, parser) -> str:
    """The env to evaluate on: ``env_id`` if given, else the one the model policies were
    trained on (their ``run.json``), else HexapodLeg-v1; a model trained on another env than
    the one asked for is an argparse error naming both (instead of a tensor-shape error)."""
    trained: dict[str, str] = {}
    for spec in policies:
        if _is_baseline(spec) or spec.startswith("tuned:"):
            continue
        try:
            meta = run_metadata(spec)
        except (ModelError, OSError):
            continue  # evaluate() reports a bad model file with its own message
        if meta.get("env_id") in hexapod_env.ENV_IDS:
            trained[spec] = meta["env_id"]
            print(
                f"{spec}: trained on {meta['env_id']} with env kwargs {meta.get('env_kwargs', {})}",
                file=sys.stderr,
            )
    envs = set(trained.values())
    if env_id is None:
        if len(envs) > 1:
            parser.error(f"the models were trained on different envs ({trained}): pass --env")
        return envs.pop() if envs else "HexapodLeg-v1"
    wrong = {spec: e for spec, e in trained.items() if e != env_id}
    if wrong:
        spec, other = next(iter(wrong.items()))
        parser.error(
            f"--policy {spec} was trained on {other} (its run.json), not --env {env_id}: "
            f"evaluate it with --env {other}"
        )
    return env_id


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--env",
        choices=hexapod_env.ENV_IDS,
        help="default: the env a --policy model was trained on (its run.json), else HexapodLeg-v1",
    )
    parser.add_argument(
        "--policy", action="append", help="baseline name or SB3 model path (repeatable)"
    )
    parser.add_argument("--episodes", type=int, default=1)
    parser.add_argument("--seed", type=int, default=0, help="seed of the first episode")
    parser.add_argument("--out", type=Path, help="folder for metrics.json, steps.csv, PNGs")
    parser.add_argument("--max-steps", type=int, help="cut episodes after this many steps")
    parser.add_argument("--no-plots", action="store_true")
    parser.add_argument("--no-progress", action="store_true")
    for flag, (_, kind) in ENV_FLAGS.items():
        parser.add_argument(flag, type=_value_range if kind == "range" else kind)
    parser.add_argument(
        "--env-kwarg", action="append", default=[], metavar="KEY=VALUE", help="any env kwarg"
    )
    args = parser.parse_args(argv)
    if args.episodes < 1:
        parser.error(f"--episodes must be >= 1, got {args.episodes}")
    if args.max_steps is not None and args.max_steps < 1:
        parser.error(f"--max-steps must be >= 1, got {args.max_steps}")
    check_seed(parser, "--seed", args.seed, args.episodes)
    env_kwargs = {
        kwarg: getattr(args, flag[2:].replace("-", "_"))
        for flag, (kwarg, _) in ENV_FLAGS.items()
        if getattr(args, flag[2:].replace("-", "_")) is not None
    }
    flag_of = {kwarg: flag for flag, (kwarg, _) in ENV_FLAGS.items()}
    for item in args.env_kwarg:
        key, parsed = parse_env_kwarg(item, parser)
        if key in env_kwargs and env_kwargs[key] != parsed:
            parser.error(
                f"{flag_of.get(key, key)} {env_kwargs[key]} conflicts with --env-kwarg "
                f"{item}: give one of them"
            )
        env_kwargs[key] = parsed
    policies = tuple(args.policy or ["paper"])
    env_id = _env_of_models(policies, args.env, parser)
    try:
        return evaluate(
            env_id,
            policies,
            args.episodes,
            args.seed,
            env_kwargs,
            args.out,
            args.max_steps,
            progress=not args.no_progress,
            plots=not args.no_plots,
        )
    except ValueError as exc:  # bad input (policy, file, env kwargs, --out): found up front
        parser.error(str(exc))
    except OSError as exc:
        if is_disk_full(exc):  # while writing the outputs: which one, and what is kept
            parser.exit(1, f"{parser.prog}: error: {exc}\n")
        if isinstance(exc, FolderFileError):  # a file refused (a link, a FIFO, ...)
            parser.error(str(exc))
        raise


if __name__ == "__main__":
    main()
