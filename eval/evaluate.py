"""Evaluate controllers on the same seeds: the paper's hybrid, simpler laws, trained agents.

    python -m hexapod_env.eval.evaluate --policy paper --policy dynamic --episodes 3 --out runs/eval

``--policy`` (repeatable) is a baseline (``paper``, ``kinematic``, ``dynamic``, ``threshold``,
``constant:a1,a2,...`` with values in [-1, 1], see :mod:`baselines`), ``builtin`` (the built-in
controller: ``gains`` mode, zero action), ``tuned:<file>`` (a tuned fixed-gain baseline, see
:mod:`hexapod_env.baselines.tuned`; ``tuned:<name>`` a shipped one by name, e.g.
``tuned:dynamic-readme``), ``model:<name>`` (a kept model by its folder's name, e.g.
``model:ppo_gains_s1``), or the path of a Stable-Baselines3 model saved by
:mod:`hexapod_env.train.train` (the ``run.json`` beside it describes its network and
``vecnormalize.json`` its observation statistics; only the model's tensors are read, nothing is
unpickled). Every policy runs the same ``--episodes`` episodes with seeds ``--seed``, ``--seed`` +
1, ... of ``--env`` with the given env kwargs. Each policy acts in ``--control-mode`` if given;
otherwise in the mode it needs (``paper``: the env's default, where zero action is the built-in
controller; ``kinematic``, ``dynamic``, ``threshold``: ``switch``; ``builtin`` and ``tuned:``:
``gains``; a trained model: the mode it was trained in). All modes share the physics and the seeds.
A fixed controller (``builtin``, ``paper`` in ``gains`` / ``residual``, ``constant:``, ``tuned:``)
runs each episode whole in one compiled call (:mod:`hexapod_env.fixed_episode`), bitwise the stepped
one.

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
:func:`hexapod_env.eval.metrics.body_metrics`, taken from the end of the stand to the episode's end)
and ``legs`` (per leg: swing and support foot error per axis, switches, energy, contact share; see
:func:`hexapod_env.eval.metrics.leg_metrics`); two more tables print them, ``steps.csv`` gains the
body's columns (``body_x`` ... ``cmd_wz``, ``fell``) and four figures per policy are added: the
body's x-y trajectory against the commanded one (``*_body_xy.png``), height and tilt over time
(``*_height_tilt.png``), the gait diagram of foot contacts against the planned support
(``*_gait.png``), and the DSmT masses of every leg (``*_dsmt.png``, one panel per leg). The leg
figures (``*_axes``, ``*_errors``, ``*_trace3d``) show the first leg (front_left). Flattened
(:func:`hexapod_env.eval.metrics.flatten_metrics`) the new names are ``body/distance_m``,
``legs/front_left/phases/swing/z/mean_mm``, ...: the TensorBoard tags of the training's evaluations.

    hexapod-evaluate --env Hexapod-v0 --policy paper --policy builtin --episodes 2 \
        --out runs/eval_hexapod
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import fnmatch
import functools
import io
import json
import os
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np

import hexapod_env
from hexapod_env.baselines import POLICIES
from hexapod_env.baselines.models import ModelError, ModelPolicy, run_metadata
from hexapod_env.cli import check_seed, parse_env_kwarg
from hexapod_env.eval.episodes import EpisodeRecord, episode_metrics, run_episode
from hexapod_env.eval.metrics import (  # aggregate_metrics: re-exported, it lived here
    aggregate_metrics,
    flatten_metrics,
    jsonable,
)
from hexapod_env.eval.policy_specs import (
    is_baseline,
    load_policy,
    policy_env_kwargs,
    policy_mode,
    resolve_policy_spec,
)
from hexapod_env.eval.protocol import BUILTIN
from hexapod_env.eval.tables import format_table
from hexapod_env.folder_files import (
    FolderFileError,
    atomic_path,
    atomic_write,
    atomic_write_text,
    is_disk_full,
    list_inside,
    remove_inside,
)
from hexapod_env.registration import CURRENT_VERSION

__all__ = [
    "BUILTIN",
    "EpisodeRecord",
    "ModelPolicy",
    "aggregate_metrics",
    "episode_metrics",
    "episode_scores",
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


# the files an evaluation writes into --out (cleared before a new one writes)
OUTPUT_PATTERNS = ("metrics.json", "steps.csv", "*_axes.png", "*_errors.png", "*_trace3d.png")
OUTPUT_PATTERNS += ("*_dsmt.png", "phase_errors.png")
OUTPUT_PATTERNS += ("*_body_xy.png", "*_height_tilt.png", "*_gait.png")  # a walking robot's


@functools.lru_cache(maxsize=8)
def _builtin_controller_us(variant: str, rule: str, n_legs: int) -> float:
    """Compiled cost of one built-in controller tick per leg (measured once per setting)."""
    from hexapod_env.controllers import HybridController
    from hexapod_env.eval.timing import controller_tick_us

    return controller_tick_us(HybridController(variant=variant, rule=rule, n_legs=n_legs))


# the env an evaluation runs on when nothing names one: the leg's current version
DEFAULT_ENV = CURRENT_VERSION["leg"]


def evaluate(
    env_id: str = DEFAULT_ENV,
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
            kwargs = policy_env_kwargs(spec, env_id, env_kwargs, mode)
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
    ``<run>/best/model.zip`` layout of :mod:`hexapod_env.train.train`."""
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
    from hexapod_env.eval import plots as P

    def figure(name: str, plot, *args) -> None:
        with atomic_path(
            out, name
        ) as path:  # hexapod_env.eval.plots writes to a path: a private one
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


def episode_scores(
    env_id: str, spec: str, seeds: list[int], env_kwargs: dict | None = None
) -> list[dict]:
    """The flattened metrics (:func:`hexapod_env.eval.metrics.flatten_metrics`) of each episode
    of one policy ``spec`` on the consecutive ``seeds``, quietly (no table, no progress bar, no
    files): what the studies score policies with."""
    if list(seeds) != list(range(seeds[0], seeds[0] + len(seeds))):
        raise ValueError(f"seeds must be consecutive (one evaluate call), got {seeds!r}")
    with contextlib.redirect_stdout(io.StringIO()):  # evaluate prints its own table
        result = evaluate(
            env_id,
            (spec,),
            episodes=len(seeds),
            seed=seeds[0],
            env_kwargs=dict(env_kwargs or {}),
            out=None,
            progress=False,
            plots=False,
        )
    (summary,) = result["policies"].values()
    return [flatten_metrics(m) for m in summary["per_episode"]]


def _env_of_models(policies: tuple[str, ...], env_id: str | None, parser) -> str:
    """The env to evaluate on: ``env_id`` if given, else the one the model policies were
    trained on (their ``run.json``), else :data:`DEFAULT_ENV`; a model trained on another env than
    the one asked for is an argparse error naming both (instead of a tensor-shape error)."""
    trained: dict[str, str] = {}
    for spec in policies:
        if is_baseline(spec) or spec.startswith("tuned:"):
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
        return envs.pop() if envs else DEFAULT_ENV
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
        help=f"default: the env a --policy model was trained on (its run.json), else {DEFAULT_ENV}",
    )
    parser.add_argument(
        "--policy",
        action="append",
        help="baseline name, tuned:<file or name>, model:<kept model> or SB3 model path "
        "(repeatable)",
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
    # shipped files by name (tuned:<name>, model:<name>) as their paths, from any folder
    policies = tuple(resolve_policy_spec(spec) for spec in args.policy or ["paper"])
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
