"""Ray Tune function trainables of :mod:`hexapod_env.train.sweep`: a :mod:`hexapod_env.train.train`
run, a gains search.

Each runs in one Ray worker process (plus, for ``n_envs > 1``, its ``SubprocVecEnv`` children:
one process tree with the CPUs its trial declares) and keeps its files in
``<out>/trials/<trial id>/`` on the sweep's storage:

* ``trial.json``: the trial's resolved config and name;
* ``starts.jsonl``: one line per start of the trial (pid, host, the timestep count it restored,
  or 0 for a fresh start), so a restart after a failure or a ``--resume`` is visible;
* ``run/``: the :mod:`hexapod_env.train.train` run folder (``train`` trials), whose ``best/`` and
``final/``
  models :mod:`hexapod_env.eval.aggregate` tests;
* ``done.json``: written when the trial has finished.

Each is written atomically inside the sweep folder, never through a link
(:mod:`hexapod_env.folder_files`).
"""

from __future__ import annotations

import json
import os
import socket
import time
from pathlib import Path

import yaml

from hexapod_env.folder_files import (
    atomic_write_text,
    kind_inside,
    make_dirs_inside,
    read_json_inside,
    read_text_inside,
    remove_inside,
)

__all__ = ["gains_trial", "hyperparameter_file", "train_argv", "train_trial", "trial_folder"]

RUN = "run"  # the hexapod_env.train.train run folder inside a trial's folder


def _single_thread() -> None:
    # several trials share the machine: one thread each, or torch oversubscribes the cores
    os.environ["OMP_NUM_THREADS"] = "1"
    os.environ["MKL_NUM_THREADS"] = "1"
    import torch

    torch.set_num_threads(1)


def trial_folder(out: str | Path, trial_id: str) -> Path:
    """``<out>/trials/<trial_id>``: the trial's own files (created; no link on the way)."""
    make_dirs_inside(out, f"trials/{trial_id}")
    return Path(out) / "trials" / trial_id


def _trial(folder: Path, name: str = "") -> str:
    """The name of ``name`` in trial folder ``folder`` inside sweep folder ``out``."""
    return "/".join(p for p in ("trials", folder.name, name) if p)


def _start(out: str, config: dict, restored: int) -> Path:
    from ray import tune

    ctx = tune.get_context()
    folder = trial_folder(out, ctx.get_trial_id())
    record = {"trial_id": ctx.get_trial_id(), "trial_name": ctx.get_trial_name(), "config": config}
    atomic_write_text(out, _trial(folder, "trial.json"), json.dumps(record, indent=2, default=str))
    line = {
        "pid": os.getpid(),
        "host": socket.gethostname(),
        "restored_timesteps": restored,
        "time": time.time(),
    }
    starts = _trial(folder, "starts.jsonl")  # appended by rewriting it whole, atomically
    before = read_text_inside(out, starts) if kind_inside(out, starts) is not None else ""
    atomic_write_text(out, starts, before + json.dumps(line) + "\n")
    return folder


def train_argv(config: dict, run_dir: Path, hyper_file: Path) -> list[str]:
    """The :mod:`hexapod_env.train.train` command line of a trial's config."""
    argv = [
        "--env", str(config["env_id"]),
        "--control-mode", str(config["control_mode"]),
        "--algo", str(config["algo"]),
        "--timesteps", str(int(config["timesteps"])),
        "--seed", str(int(config["seed"])),
        "--out", str(run_dir),
        "--config", str(hyper_file),
        "--no-progress",
    ]  # fmt: skip
    for key, flag in (("eval_freq", "--eval-freq"), ("eval_episodes", "--eval-episodes"),
                      ("n_envs", "--n-envs")):  # fmt: skip
        if config.get(key) is not None:
            argv += [flag, str(int(config[key]))]
    for key, value in (config.get("env_kwargs") or {}).items():
        argv += ["--env-kwarg", f"{key}={json.dumps(value)}"]  # JSON is YAML: types survive
    return argv


def hyperparameter_file(config: dict) -> dict:
    """The rl-zoo3 hyperparameter file of a trial: the shipped file of (env, mode, algo) with
    the trial's ``hyperparameters`` over it. Keys of ``hexapod_env.train.train.TRAIN_KEYS``
    (``eval_freq``, ``eval_episodes``, ``checkpoint_freq``) go to its ``hexapod_train`` entry,
    the rest to the env's entry (a given ``policy_kwargs`` replaces the file's whole)."""
    from hexapod_env.train import train as T

    base = T.load_config(config["env_id"], config["control_mode"], config["algo"])
    hyper, train_keys = dict(base["hyperparams"]), dict(base["train"])
    for key, value in (config.get("hyperparameters") or {}).items():
        if key in T.TRAIN_KEYS:
            train_keys[key] = value
        else:
            hyper[key] = value
    return {config["env_id"]: hyper, T.TRAIN_SECTION: train_keys}


def _checkpoint_timesteps(folder: Path) -> int:
    return int(read_json_inside(folder, "state.json")["timesteps"])


def train_trial(config: dict, out: str) -> None:
    """One :func:`hexapod_env.train.train.train` run as a Tune function trainable.

    Reports ``hexapod_env.train.train``'s metrics (the flattened keys of
    :mod:`hexapod_env.eval.evaluate`'s ``metrics.json``, ``timesteps``, ``baseline/<key>``) at every
    held-out evaluation with the complete checkpoint of that timestep (a ``checkpoints/step_<N>``
    folder); restarted by Tune (a failed worker, ``--resume``) it continues from
    ``tune.get_checkpoint()`` with ``--resume-from``.

    Args:
        config: the trial's resolved space (``env_id``, ``control_mode``, ``algo``, ``seed``,
            ``timesteps``, optional ``eval_freq``, ``eval_episodes``, ``n_envs``,
            ``env_kwargs``, ``hyperparameters``).
        out: the sweep folder.
    """
    _single_thread()
    from ray import tune

    from hexapod_env.train import train as T
    from hexapod_env.train.run_folder import checkpoint_state, find_checkpoint

    checkpoint = tune.get_checkpoint()
    trial = trial_folder(out, tune.get_context().get_trial_id())
    run_dir = trial / RUN
    if checkpoint is None:
        remove_inside(out, _trial(trial, RUN))  # a restart before the first checkpoint
    hyper_file = trial / "hyperparameters.yaml"
    hyper = yaml.safe_dump(hyperparameter_file(config), sort_keys=False)
    atomic_write_text(out, _trial(trial, hyper_file.name), hyper)
    argv = train_argv(config, run_dir, hyper_file)

    def report(metrics: dict, checkpoint_dir: Path) -> None:
        tune.report(
            {k: float(v) for k, v in metrics.items()},
            checkpoint=tune.Checkpoint.from_directory(str(checkpoint_dir)),
        )

    if checkpoint is None:
        _start(out, config, 0)
        T.train(T.parse_args(argv), report=report)
    else:
        # a self-contained checkpoints/step_<N> folder of the run: hexapod_env.train.train rolls the
        # run
        # folder back to it (evaluations, best model) and continues from there
        with checkpoint.as_directory() as path:
            _start(out, config, _checkpoint_timesteps(Path(path)))
            T.train(T.parse_args([*argv, "--resume-from", str(path)]), report=report)
    steps = checkpoint_state(find_checkpoint(run_dir), run_dir)["timesteps"]
    atomic_write_text(out, _trial(trial, "done.json"), json.dumps({"timesteps": steps}))


def gains_trial(config: dict, out: str, train_seeds: list[int]) -> None:
    """Score one set of constant gain factors on the training seeds and report it once.

    Args:
        config: ``env_id``, ``env_kwargs`` (``control_mode`` is ``"gains"``), ``gain_factors``
            (the 9 factors, keys ``hexapod_env.controllers.GAIN_NAMES``).
        out: the sweep folder.
        train_seeds: the episode seeds of :func:`hexapod_env.eval.scoring.score_gain_factors`.
    """
    _single_thread()
    from ray import tune

    from hexapod_env.eval.scoring import score_gain_factors

    trial = _start(out, config, 0)
    env_kwargs = {**config["env_kwargs"], "control_mode": "gains"}
    factors = {k: float(v) for k, v in config["gain_factors"].items()}
    metrics = score_gain_factors(config["env_id"], env_kwargs, factors, train_seeds)
    atomic_write_text(out, _trial(trial, "done.json"), json.dumps({"metrics": metrics}))
    tune.report(metrics)
