"""Ray Tune function trainables of :mod:`train.sweep`: a :mod:`train.train` run, a gains search.

Each runs in one Ray worker process (plus, for ``n_envs > 1``, its ``SubprocVecEnv`` children:
one process tree with the CPUs its trial declares) and keeps its files in
``<out>/trials/<trial id>/`` on the sweep's storage:

* ``trial.json``: the trial's resolved config and name;
* ``starts.jsonl``: one line per start of the trial (pid, host, the timestep count it restored,
  or 0 for a fresh start), so a restart after a failure or a ``--resume`` is visible;
* ``run/``: the :mod:`train.train` run folder (``train`` trials), whose ``best/`` and ``final/``
  models :mod:`eval.aggregate` tests;
* ``done.json``: written when the trial has finished.
"""

from __future__ import annotations

import json
import os
import shutil
import socket
import time
from pathlib import Path

import yaml

__all__ = ["gains_trial", "train_argv", "train_trial", "trial_folder"]

RUN = "run"  # the train.train run folder inside a trial's folder


def _single_thread() -> None:
    # several trials share the machine: one thread each, or torch oversubscribes the cores
    os.environ["OMP_NUM_THREADS"] = "1"
    os.environ["MKL_NUM_THREADS"] = "1"
    import torch

    torch.set_num_threads(1)


def trial_folder(out: str | Path, trial_id: str) -> Path:
    """``<out>/trials/<trial_id>``: the trial's own files (created)."""
    folder = Path(out) / "trials" / trial_id
    folder.mkdir(parents=True, exist_ok=True)
    return folder


def _start(out: str, config: dict, restored: int) -> Path:
    from ray import tune

    ctx = tune.get_context()
    folder = trial_folder(out, ctx.get_trial_id())
    (folder / "trial.json").write_text(
        json.dumps(
            {"trial_id": ctx.get_trial_id(), "trial_name": ctx.get_trial_name(), "config": config},
            indent=2,
            default=str,
        )
    )
    line = {
        "pid": os.getpid(),
        "host": socket.gethostname(),
        "restored_timesteps": restored,
        "time": time.time(),
    }
    with open(folder / "starts.jsonl", "a") as fh:
        fh.write(json.dumps(line) + "\n")
    return folder


def train_argv(config: dict, run_dir: Path, hyper_file: Path) -> list[str]:
    """The :mod:`train.train` command line of a trial's config."""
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
        argv += ["--env-kwarg", f"{key}={yaml.safe_dump(value, default_flow_style=True).strip()}"]
    return argv


def _hyperparameters(config: dict) -> dict:
    """The shipped config of (env, mode, algo) with the trial's hyperparameters merged over it
    (``policy_kwargs`` merged key by key)."""
    from train.train import load_config

    base = load_config(config["env_id"], config["control_mode"], config["algo"])
    hyper = dict(config.get("hyperparameters") or {})
    if "policy_kwargs" in hyper:
        hyper["policy_kwargs"] = {**(base.get("policy_kwargs") or {}), **hyper["policy_kwargs"]}
    return {**base, **hyper}


def _restore(checkpoint_dir: Path, run_dir: Path) -> int:
    """Make ``run_dir`` the run folder of the Tune checkpoint; returns its timestep count.

    The checkpoint is a copy of the run folder's ``checkpoints/`` at the report (see
    :func:`train.train.train`); anything the run wrote after it is dropped, so the run
    continues exactly from the checkpoint Tune recorded.
    """
    from train.train import find_checkpoint

    source = Path(checkpoint_dir)
    if (source / "run.json").exists():  # the checkpoint is a whole run folder
        if run_dir.exists():
            shutil.rmtree(run_dir)
        shutil.copytree(source, run_dir)
    else:  # the checkpoint is the run folder's checkpoints/ directory
        target = run_dir / "checkpoints"
        if target.exists():
            shutil.rmtree(target)
        shutil.copytree(source, target)
    return int(find_checkpoint(run_dir)["timesteps"])


def train_trial(config: dict, out: str) -> None:
    """One :func:`train.train.train` run as a Tune function trainable.

    Reports ``train.train``'s metrics (the flattened keys of :mod:`eval.evaluate`'s
    ``metrics.json``, ``timesteps``, ``baseline/<key>``) at every held-out evaluation with the
    complete checkpoint of that timestep; restarted by Tune (a failed worker, ``--resume``) it
    rebuilds its run folder from ``tune.get_checkpoint()`` and continues with ``--resume``.

    Args:
        config: the trial's resolved space (``env_id``, ``control_mode``, ``algo``, ``seed``,
            ``timesteps``, optional ``eval_freq``, ``eval_episodes``, ``n_envs``,
            ``env_kwargs``, ``hyperparameters``).
        out: the sweep folder.
    """
    _single_thread()
    from ray import tune

    from train import train as T

    checkpoint = tune.get_checkpoint()
    trial = trial_folder(out, tune.get_context().get_trial_id())
    run_dir = trial / RUN
    restored = 0
    if checkpoint is not None:
        with checkpoint.as_directory() as path:
            restored = _restore(Path(path), run_dir)
    elif run_dir.exists():  # a restart before the first checkpoint: nothing to keep
        shutil.rmtree(run_dir)
    trial = _start(out, config, restored)
    hyper_file = trial / "hyperparameters.yaml"
    hyper_file.write_text(yaml.safe_dump(_hyperparameters(config), sort_keys=False))
    args = T.parse_args(train_argv(config, run_dir, hyper_file))
    args.resume = checkpoint is not None

    def report(metrics: dict, checkpoint_dir: Path) -> None:
        tune.report(
            {k: float(v) for k, v in metrics.items()},
            checkpoint=tune.Checkpoint.from_directory(str(checkpoint_dir)),
        )

    T.train(args, report=report)
    manifest = T.find_checkpoint(run_dir)
    (trial / "done.json").write_text(json.dumps({"timesteps": manifest["timesteps"]}))


def gains_trial(config: dict, out: str, train_seeds: list[int]) -> None:
    """Score one set of constant gain factors on the training seeds and report it once.

    Args:
        config: ``env_id``, ``env_kwargs`` (``control_mode`` is ``"gains"``), ``gain_factors``
            (the 9 factors, keys ``hexapod_env.controllers.GAIN_NAMES``).
        out: the sweep folder.
        train_seeds: the episode seeds of :func:`eval.scoring.score_gain_factors`.
    """
    _single_thread()
    from ray import tune

    from eval.scoring import score_gain_factors

    trial = _start(out, config, 0)
    env_kwargs = {**config["env_kwargs"], "control_mode": "gains"}
    factors = {k: float(v) for k, v in config["gain_factors"].items()}
    metrics = score_gain_factors(config["env_id"], env_kwargs, factors, train_seeds)
    (trial / "done.json").write_text(json.dumps({"metrics": metrics}))
    tune.report(metrics)
