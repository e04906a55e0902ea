"""Train Stable-Baselines3 agents on top of the built-in controller, judged against it.

    python -m hexapod_env.train.train --control-mode gains --algo ppo --timesteps 500000 \
        --out runs/ppo_gains

(``hexapod-train`` is the same command.)

Hyperparameters come from ``train/configs/<env>_<mode>_<algo>.yaml``, rl-zoo3 hyperparameter
files (``--config`` picks another): the entry under the env id is what rl-zoo3 reads
(``n_timesteps``, ``env_kwargs`` with the control mode, ``policy_kwargs``, ``normalize``,
``callback: hexapod_env.train.callbacks.ZeroInitCallback`` for the zero start, SB3 arguments);
the top-level ``hexapod_train`` entry, which rl-zoo3 never reads, holds this script's ``eval_freq``,
``eval_episodes`` and ``checkpoint_freq``. In ``gains`` and ``residual`` modes the zero start
makes the untrained (deterministic) agent *be* the built-in controller, so training can only be
judged by what it adds.

Each run folder (``--out``) holds ``run.json`` (the run record, written once the first
checkpoint exists), ``tb/`` (TensorBoard), ``checkpoints/step_<N>/`` (self-contained: model,
VecNormalize statistics as JSON, replay buffer as npz, step count and RNG state, the evaluations
and ``best/`` as of that step) with ``checkpoints/latest.json`` naming the newest,
``evaluations.json``, ``best/`` (the best model on the validation seeds), ``final/``,
``learning_curve.png`` and ``final_eval/metrics.json`` (the best model and the built-in
controller on the *test* seeds, never used for selection). The project's files are JSON / npz:
nothing this script reads back is unpickled; :mod:`hexapod_env.train.run_folder` writes and
reads them. A saved model names its TensorBoard folder relative to the run folder (``tb``).

Seeds: training envs use ``--seed`` + rank; model selection the validation seeds
``HELD_OUT_SEED`` (10000) + k; ``final_eval`` the test seeds ``--test-seed`` (``TEST_SEED``,
20000) + k; every seed must be in [0, 2**32 - 1] (numpy's and SB3's range), and ``--out`` a
folder that can be written: both are argparse errors (exit 2) before any work. ``--resume``
continues the newest intact checkpoint (one whose ``state.json`` holds a field of the wrong kind,
or whose model, buffer or statistics file is truncated, is skipped for the one before, as a
damaged ``latest.json`` is); every setting of the run must be the same (the error names the
field) except ``--timesteps``, ``--test-seed``, ``--test-episodes`` and ``--no-progress``. A
lock (``train.lock``, an OS lock released when the process dies) keeps a second process out of a
folder being trained into.

A run folder may be shared or tampered with: nothing in it is followed through a link or read
unless it is a regular file of bounded size (``--resume`` refuses a folder whose outputs are
links), and every file is written atomically. A full disk stops the run with one line that says
which file could not be written and which checkpoint is kept (exit 1); ``--resume`` continues it.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path

import gymnasium as gym
import torch
import yaml
from stable_baselines3.common.callbacks import BaseCallback, CallbackList
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecNormalize

import hexapod_env
from hexapod_env.baselines.models import (
    ALGORITHMS,
    ModelError,
    ModelPolicy,
    build_model,
    load_normalization,
    load_weights,
    make_vecnormalize,
    normalize_kwargs,
)
from hexapod_env.bounded_yaml import load_yaml
from hexapod_env.cli import (
    check_output_folder,
    check_seed,
    output_folder_problem,
    parse_env_kwarg,
    seed_problem,
)
from hexapod_env.envs import CONTROL_MODES
from hexapod_env.eval.metrics import flatten_metrics
from hexapod_env.eval.protocol import HELD_OUT_SEED, TEST_SEED
from hexapod_env.folder_files import (
    FolderFileError,
    atomic_write,
    is_disk_full,
    kind_inside,
    make_dirs_inside,
    read_json_inside,
    read_text_inside,
)
from hexapod_env.train import callbacks as project_callbacks
from hexapod_env.train.callbacks import zero_last_layer
from hexapod_env.train.run_folder import (
    LOCK_FILE,  # noqa: F401 (re-exported: tests name it as hexapod_env.train.train.LOCK_FILE)
    RUN_FORMAT,
    RunFolder,
    TrainingError,
    check_evaluations,
    check_outputs,
    check_writable,
    checkpoint_state,
    clear_outputs,
    compare_records,
    find_checkpoint,
    inside,
    load_buffer,
    lock_folder,
    read_json,
    restore_run,
    resumable_steps,
    save_model,
    set_rng_state,
    write_json,
)

# the names these had when they lived here (tests/test_trust.py reads them from
# hexapod_env.train.train)
from hexapod_env.train.run_folder import rng_state as _rng_state  # noqa: F401
from hexapod_env.train.run_folder import set_rng_state as _set_rng_state  # noqa: F401

__all__ = [
    "CONFIG_DIR",
    "HELD_OUT_SEED",
    "TEST_SEED",
    "TrainingError",
    "find_checkpoint",
    "load_config",
    "main",
    "parse_args",
    "restore_run",
    "train",
    "zero_last_layer",
]

CONFIG_DIR = Path(__file__).resolve().parent / "configs"
TRAIN_SECTION = "hexapod_train"  # the config's top-level entry for this script (rl-zoo3 skips it)
TRAIN_KEYS = {"eval_freq": 50_000, "eval_episodes": 3, "checkpoint_freq": 25_000}
CONFIG_BYTES = 2**20  # a hyperparameter file is a few hundred bytes


# --- configuration --------------------------------------------------------------------------------
def load_config(env_id: str, mode: str | None, algo: str, path: str | Path | None = None) -> dict:
    """A run's hyperparameter file (rl-zoo3 format): ``{"hyperparams": <the env-id entry>,
    "train": <eval_freq, eval_episodes, checkpoint_freq>, "path": <file>}``.

    Args:
        env_id: the env id (the file's top-level key).
        mode: control mode (picks the shipped file; checked against the file's env_kwargs).
        algo: algorithm (picks the shipped file).
        path: another file instead of ``train/configs/<env>_<mode>_<algo>.yaml``.
    """
    path = Path(path) if path else CONFIG_DIR / f"{env_id}_{mode or 'gains'}_{algo}.yaml"
    if not path.is_file():
        known = sorted(p.stem for p in CONFIG_DIR.glob("*.yaml"))
        raise TrainingError(f"no config {path}; the shipped ones are {known}")
    real = path.resolve()  # the user's file: a link to it is followed, as any path they name
    try:  # a regular file of bounded size, its YAML bounded in depth and aliases
        data = load_yaml(read_text_inside(real.parent, real.name, CONFIG_BYTES))
    except FolderFileError as exc:
        raise TrainingError(f"--config: {exc}") from None
    except (yaml.YAMLError, UnicodeDecodeError) as exc:
        raise TrainingError(f"{path} is not valid YAML ({exc})") from None
    if not isinstance(data, dict) or not isinstance(data.get(env_id), dict):
        raise TrainingError(
            f"{path} must be an rl-zoo3 hyperparameter file: a mapping with a top-level "
            f"{env_id!r} entry (found {sorted(data) if isinstance(data, dict) else data!r})"
        )
    hyper = dict(data[env_id])
    extra = data.get(TRAIN_SECTION) or {}
    if not isinstance(extra, dict) or set(extra) - set(TRAIN_KEYS):
        raise TrainingError(
            f"{path}: {TRAIN_SECTION} takes only {sorted(TRAIN_KEYS)}, got {extra!r}"
        )
    for key in ("eval_freq", "eval_episodes", "checkpoint_freq", "zero_init", "activation_fn"):
        if key in hyper:
            raise TrainingError(
                f"{path}: {key!r} under {env_id!r} would reach the algorithm; project keys go "
                f"under {TRAIN_SECTION!r}, the zero start is 'callback: "
                "hexapod_env.train.callbacks.ZeroInitCallback', activation_fn goes in policy_kwargs"
            )
    if "n_timesteps" not in hyper:
        raise TrainingError(f"{path}: the {env_id!r} entry needs n_timesteps (rl-zoo3 requires it)")
    env_kwargs = hyper.get("env_kwargs") or {}
    if not isinstance(env_kwargs, dict):
        raise TrainingError(f"{path}: env_kwargs must be a mapping")
    file_mode = env_kwargs.get("control_mode")
    if mode is not None and file_mode is not None and file_mode != mode:
        raise TrainingError(
            f"{path} is for control_mode={file_mode!r}, the run asks for {mode!r}: pick the "
            "matching file or drop one of the two"
        )
    try:
        normalize_kwargs(hyper)
    except ModelError as exc:
        raise TrainingError(f"{path}: {exc}") from None
    return {"hyperparams": hyper, "train": {**TRAIN_KEYS, **extra}, "path": str(path)}


# where a config's `callback` entries may come from: the module, and its name in older files
CALLBACK_MODULES = ("hexapod_env.train.callbacks", "train.callbacks")


def _callbacks(hyper: dict) -> list[BaseCallback]:
    """The ``callback`` entries of a config, restricted to :mod:`hexapod_env.train.callbacks`."""
    raw = hyper.get("callback")
    names = [] if raw is None else raw if isinstance(raw, list) else [raw]
    out = []
    for entry in names:
        kwargs = {}
        if isinstance(entry, dict) and len(entry) == 1:
            entry, kwargs = next(iter(entry.items()))
        module, _, cls = str(entry).rpartition(".")
        # "train.callbacks": the name before the tools moved under hexapod_env (older files)
        if module not in CALLBACK_MODULES or cls not in project_callbacks.__all__:
            classes = [n for n in project_callbacks.__all__ if n[0].isupper()]
            raise TrainingError(
                f"callback {entry!r}: hexapod_env.train.train runs only "
                f"hexapod_env.train.callbacks.{{{', '.join(classes)}}}"
            )
        out.append(getattr(project_callbacks, cls)(**(kwargs or {})))
    return out


# --- envs -----------------------------------------------------------------------------------------
def make_vec_env(env_id: str, n_envs: int, seed: int, env_kwargs: dict):
    """``n_envs`` monitored envs (SubprocVecEnv when more than one), seeded seed, seed + 1, ..."""

    def make(rank: int):
        def thunk():
            env = gym.make(f"hexapod_env:{env_id}", **env_kwargs)
            env.reset(seed=seed + rank)
            return Monitor(env)

        return thunk

    fns = [make(i) for i in range(n_envs)]
    venv = SubprocVecEnv(fns) if n_envs > 1 else DummyVecEnv(fns)
    venv.seed(seed)
    return venv


# --- evaluation on held-out seeds -----------------------------------------------------------------
def builtin_env_kwargs(env_kwargs: dict) -> dict:
    """The env of the built-in controller for a run in any mode: ``gains`` mode, zero action
    (what ``switch`` and ``torque`` agents replace; in ``residual`` mode zero action is the same
    controller)."""
    return {**env_kwargs, "control_mode": "gains"}


def score_policy(
    env_id: str, env_kwargs: dict, seeds: list[int], make_policy: Callable
) -> tuple[dict, dict]:
    """(summary, flat metrics) of a policy on ``seeds``: ``make_policy(env)`` is called with the
    env it is scored on, so a policy that reads its env's internals reads the right one."""
    from hexapod_env.eval.evaluate import episode_metrics, run_episode
    from hexapod_env.eval.metrics import aggregate_metrics

    env = gym.make(env_id, **env_kwargs)
    try:
        policy = make_policy(env)
        per_episode = [
            episode_metrics(run_episode(env, policy, s), env.unwrapped.model.opt.timestep)
            for s in seeds
        ]
    finally:
        env.close()
    summary = aggregate_metrics(per_episode)
    return summary, flatten_metrics(summary)


def _curve_point(summary: dict, flat: dict) -> dict:
    return {
        "return": summary["return"],
        "error_mm": summary["error_3d_mean_mm"],
        "energy_J": summary["energy_J"],
        "metrics": flat,
    }


class _Run(RunFolder):
    """A run folder while it trains: the held-out evaluations that fill it (the folder's
    bookkeeping is :class:`hexapod_env.train.run_folder.RunFolder`'s)."""

    def __init__(self, args, record: dict, out: Path):
        seeds = [HELD_OUT_SEED + k for k in range(int(record["train"]["eval_episodes"]))]
        super().__init__(out, record, args.keep_checkpoints, seeds)
        self.env_id = record["env_id"]
        self.env_kwargs = record["env_kwargs"]
        self.eval_freq = max(int(record["train"]["eval_freq"]), 1)
        self.checkpoint_freq = max(int(record["train"]["checkpoint_freq"]), 1)
        self.last_flat: dict = {}

    def ensure_baseline(self) -> None:
        if self.baseline is None:
            from hexapod_env.baselines import PaperHybridPolicy  # zero action in gains mode

            summary, flat = score_policy(
                self.env_id, builtin_env_kwargs(self.env_kwargs), self.seeds, PaperHybridPolicy
            )
            self.baseline = _curve_point(summary, flat)

    def evaluate(self, model, steps: int, logger=None) -> dict:
        self.ensure_baseline()
        venv = model.get_env()
        if isinstance(venv, VecNormalize) and venv.norm_obs:
            agent = ModelPolicy(model, venv.obs_rms, venv.clip_obs, venv.epsilon)
        else:
            agent = ModelPolicy(model)
        summary, flat = score_policy(self.env_id, self.env_kwargs, self.seeds, lambda env: agent)
        point = {"timesteps": steps, **_curve_point(summary, flat)}
        self.history.append(point)
        self.last_eval = steps
        self.last_flat = flat
        if logger is not None:
            for key, value in flat.items():
                logger.record(f"eval/{key}", value)
            for key, value in self.baseline["metrics"].items():
                logger.record(f"baseline/{key}", value)
            logger.record("eval/mean_reward", summary["return"])  # SB3's EvalCallback names
            logger.record("eval/mean_ep_length", summary["steps"])
            logger.dump(steps)
        if summary["return"] > self.best:
            self.best = summary["return"]
            save_model(model, self.out, "best")
        write_json(self.out, "evaluations.json", self.evaluations())
        return point

    def report_metrics(self) -> dict[str, float]:
        metrics = dict(self.last_flat)
        metrics["timesteps"] = float(self.last_eval)
        for key, value in self.baseline["metrics"].items():
            metrics[f"baseline/{key}"] = value
        return metrics


class RunCallback(BaseCallback):
    """Held-out evaluations and checkpoints at fixed multiples of ``eval_freq`` /
    ``checkpoint_freq`` timesteps (the same steps whether or not the run was resumed).

    An evaluation scores the agent (deterministic) and logs it with the built-in controller's
    score on the same validation seeds to TensorBoard (``eval/<metric>``, ``baseline/<metric>``,
    names of :func:`hexapod_env.eval.metrics.flatten_metrics`, plus SB3's ``eval/mean_reward`` and
    ``eval/mean_ep_length``), keeps the best model in ``best/``, saves a checkpoint and then calls
    ``report(metrics, checkpoint_dir)``."""

    def __init__(self, run: _Run, report: Callable | None):
        super().__init__()
        self.run = run
        self.report = report

    def _on_step(self) -> bool:
        steps, r = int(self.num_timesteps), self.run
        due_eval = steps // r.eval_freq > r.last_eval // r.eval_freq
        due_ckpt = steps // r.checkpoint_freq > r.last_checkpoint // r.checkpoint_freq
        if due_eval:
            r.evaluate(self.model, steps, self.logger)
        if due_eval or due_ckpt:
            folder = r.save_checkpoint(self.model, steps)
            if due_eval and self.report is not None:
                self.report(r.report_metrics(), folder)
        return True


# --- the run --------------------------------------------------------------------------------------
def _record(args, config: dict) -> dict:
    hyper = config["hyperparams"]
    env_kwargs = {**(hyper.get("env_kwargs") or {}), **args.env_kwargs}
    env_kwargs["control_mode"] = args.control_mode
    train_keys = dict(config["train"])
    for key in TRAIN_KEYS:
        if getattr(args, key) is not None:
            train_keys[key] = getattr(args, key)
    return {
        "format": RUN_FORMAT,
        "env_id": args.env,
        "algo": args.algo,
        "seed": args.seed,
        "n_envs": args.n_envs or int(hyper.get("n_envs", 1)),
        "timesteps": args.timesteps or int(hyper["n_timesteps"]),
        "env_kwargs": env_kwargs,
        "hyperparams": hyper,
        "train": train_keys,
        "validation_seed": HELD_OUT_SEED,
        "test_seed": args.test_seed,
        "test_episodes": args.test_episodes or int(train_keys["eval_episodes"]),
        "config_file": Path(config["path"]).name,
        "hexapod_env": hexapod_env.__version__,
    }


def _check_seeds(record: dict) -> None:
    """The run's seeds in range before any work (the test seeds' count may come from the
    config, after :func:`parse_args` checked the flags)."""
    problem = seed_problem("--seed", record["seed"]) or seed_problem(
        "--test-seed", record["test_seed"], record["test_episodes"]
    )
    if problem:
        raise TrainingError(problem)


def train(args, report: Callable | None = None) -> dict:
    """Train as ``args`` (from :func:`parse_args`) asks; returns the ``final_eval`` metrics.

    Args:
        args: the validated arguments of :func:`parse_args`.
        report: if given, called as ``report(metrics, checkpoint_dir)`` right after each
            held-out evaluation: ``metrics`` is
            :func:`hexapod_env.eval.metrics.flatten_metrics` of the agent's summary,
            ``timesteps``, and the built-in controller's under ``baseline/``;
            ``checkpoint_dir`` (a ``Path``) holds a complete checkpoint of that timestep, for
            :func:`restore_run` and ``--resume``.
    """
    out: Path = Path(args.out)
    config = load_config(args.env, args.control_mode, args.algo, args.config)
    if args.control_mode is None:
        args.control_mode = (config["hyperparams"].get("env_kwargs") or {}).get(
            "control_mode", "gains"
        )
    record = _record(args, config)
    _check_seeds(record)
    problem = output_folder_problem("--out", out)
    if problem:
        raise TrainingError(problem)
    torch.set_num_threads(1)
    out.mkdir(parents=True, exist_ok=True)
    check_writable(out)
    lock = lock_folder(out)
    try:
        if args.resume_from is not None:
            restore_run(args.resume_from, out)
        return _train_locked(args, record, out, report)
    finally:
        lock.close()


def _train_locked(args, record: dict, out: Path, report) -> dict:
    run = _Run(args, record, out)
    hyper = record["hyperparams"]
    norm = normalize_kwargs(hyper)
    extra_callbacks = _callbacks(hyper)
    try:  # bad env kwargs are the user's error: say so before anything is written
        gym.make(args.env, **record["env_kwargs"]).close()
    except (TypeError, ValueError) as exc:
        raise TrainingError(f"the env rejects env_kwargs {record['env_kwargs']}: {exc}") from None
    if args.resume:
        if kind_inside(out, "run.json") is None:
            raise TrainingError(f"--resume: {out} holds no run (no run.json)")
        check_outputs(out)  # no link among the outputs: nothing is written through one
        old = read_json(out, "run.json", "run record")
        compare_records(old, record, out)
        checkpoint = find_checkpoint(out)
        state = checkpoint_state(checkpoint, out)
        done = state["timesteps"]
        files = state["files"]
        venv = make_vec_env(args.env, record["n_envs"], args.seed + done, record["env_kwargs"])
        if norm is not None:
            if "vecnormalize" not in files:
                raise TrainingError(f"--resume: {checkpoint} holds no normalisation statistics")
            try:
                stats = load_normalization(
                    inside(checkpoint, files["vecnormalize"]), venv.observation_space.shape, out
                )
                venv = make_vecnormalize(venv, stats)
            except ModelError as exc:
                raise TrainingError(f"--resume: {exc}") from None
        model = build_model(args.algo, venv, hyper, seed=args.seed, tensorboard_log=str(out / "tb"))
        try:
            load_weights(model, inside(checkpoint, files["model"]), out)
        except ModelError as exc:
            raise TrainingError(f"--resume: checkpoint {exc}") from None
        if "replay_buffer" in files and model.replay_buffer is not None:
            buffer = inside(checkpoint, files["replay_buffer"]).relative_to(out).as_posix()
            load_buffer(model.replay_buffer, out, buffer)
        model.num_timesteps = done
        model._n_updates = int(state.get("n_updates", 0))
        run.restore(checkpoint, model)
        set_rng_state(model, state["rng"])
        print(f"resuming {out} at {done} timesteps from {checkpoint.name}")
    else:
        if kind_inside(out, "run.json") is not None:
            raise TrainingError(f"{out} already holds a run; pass --resume or choose another --out")
        clear_outputs(out)  # leftovers of a start that never reached its first checkpoint
        venv = make_vec_env(args.env, record["n_envs"], args.seed, record["env_kwargs"])
        if norm is not None:
            venv = make_vecnormalize(venv, **norm)
        model = build_model(args.algo, venv, hyper, seed=args.seed, tensorboard_log=str(out / "tb"))
        for cb in extra_callbacks:
            if hasattr(cb, "apply"):
                cb.apply(model)
        done = 0
        run.save_checkpoint(model, 0)
    target = record["timesteps"]
    if target > done:
        model.learn(
            total_timesteps=target - done,
            callback=CallbackList([*extra_callbacks, RunCallback(run, report)]),
            reset_num_timesteps=done == 0,
            progress_bar=not args.no_progress,
            tb_log_name="run",
        )
    steps = int(model.num_timesteps)
    if not run.history or run.history[-1]["timesteps"] != steps:
        # the final model is always scored (and logged) before selection ends
        run.evaluate(model, steps, getattr(model, "_logger", None))
        folder = run.save_checkpoint(model, steps)
        if report is not None:
            report(run.report_metrics(), folder)
    elif run.last_checkpoint != steps:
        run.save_checkpoint(model, steps)
    save_model(model, out, "final")
    _learning_curve(out)
    from hexapod_env.eval.evaluate import evaluate

    make_dirs_inside(out, "final_eval")  # a real folder of the run, not a link out of it
    metrics = evaluate(
        args.env,
        (str(out / "best" / "model.zip"), "builtin"),
        episodes=record["test_episodes"],
        seed=args.test_seed,
        env_kwargs={k: v for k, v in record["env_kwargs"].items() if k != "control_mode"},
        out=out / "final_eval",
        progress=False,
        labels=("agent", "builtin"),
        clear_out=True,
    )
    model.get_env().close()
    return metrics


def _learning_curve(out: Path) -> None:
    if kind_inside(out, "evaluations.json") is None:
        return
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    try:  # what the run wrote, or a checkpoint's copy: checked as a checkpoint's is
        data = check_evaluations(read_json_inside(out, "evaluations.json"), out)
    except (TrainingError, ValueError) as exc:
        print(f"warning: no learning curve: {exc}")
        return
    history = data["history"]
    if not history:
        return
    steps = [h["timesteps"] for h in history]
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.6))
    for ax, key, label in zip(
        axes,
        ("return", "error_mm", "energy_J"),
        ("return", "mean foot error [mm]", "energy [J]"),
        strict=True,
    ):
        ax.plot(steps, [h[key] for h in history], "o-", label="agent")
        ax.axhline(data["baseline"][key], color="k", ls="--", label="built-in controller")
        ax.set_xlabel("timesteps")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].legend()
    fig.suptitle(f"{out.name}: validation seeds {data['seeds']}")
    fig.tight_layout()
    try:  # written atomically, never through a link
        atomic_write(out, "learning_curve.png", lambda fh: fig.savefig(fh, format="png", dpi=110))
    finally:
        plt.close(fig)


# --- command line ---------------------------------------------------------------------------------
def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--env", default="HexapodLeg-v1", choices=hexapod_env.ENV_IDS)
    parser.add_argument(
        "--control-mode", choices=CONTROL_MODES, help="default: the config's, else gains"
    )
    parser.add_argument("--algo", default="ppo", choices=sorted(ALGORITHMS))
    parser.add_argument("--timesteps", type=int, help="default: the config's n_timesteps")
    parser.add_argument("--n-envs", type=int, help="parallel envs (SubprocVecEnv when > 1)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--config", help="rl-zoo3 hyperparameter file (default: train/configs/)")
    parser.add_argument("--out", type=Path, required=True, help="run folder")
    parser.add_argument("--resume", action="store_true", help="continue the run in --out")
    parser.add_argument(
        "--resume-from",
        type=Path,
        help="a checkpoint folder (checkpoints/step_<N>, e.g. restored by Ray Tune) to continue "
        "into --out (implies --resume)",
    )
    parser.add_argument("--eval-freq", type=int, help="timesteps between held-out evaluations")
    parser.add_argument("--eval-episodes", type=int, help="validation episodes per evaluation")
    parser.add_argument("--checkpoint-freq", type=int, help="timesteps between checkpoints")
    parser.add_argument("--keep-checkpoints", type=int, default=2, help="checkpoints kept")
    parser.add_argument(
        "--test-seed", type=int, default=TEST_SEED, help="first test seed of final_eval"
    )
    parser.add_argument("--test-episodes", type=int, help="final_eval episodes")
    parser.add_argument("--no-progress", action="store_true")
    parser.add_argument(
        "--env-kwarg", action="append", default=[], metavar="KEY=VALUE", help="env kwarg"
    )
    return parser


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    """The arguments of a run, validated as :func:`main` does (argparse errors exit with 2).

    Args:
        argv: command-line arguments (default: ``sys.argv[1:]``).
    """
    parser = _parser()
    args = parser.parse_args(argv)
    for name in ("timesteps", "n_envs", "eval_freq", "eval_episodes", "checkpoint_freq"):
        value = getattr(args, name)
        if value is not None and value < 1:
            parser.error(f"--{name.replace('_', '-')} must be >= 1, got {value}")
    if args.keep_checkpoints < 1:
        parser.error("--keep-checkpoints must be >= 1")
    if args.test_episodes is not None and args.test_episodes < 1:
        parser.error("--test-episodes must be >= 1")
    check_seed(parser, "--seed", args.seed)
    check_seed(parser, "--test-seed", args.test_seed, args.test_episodes or 1)
    if HELD_OUT_SEED <= args.test_seed < HELD_OUT_SEED + 1000:
        parser.error(f"--test-seed {args.test_seed} overlaps the validation seeds {HELD_OUT_SEED}+")
    if args.resume_from is not None:
        args.resume = True
    check_output_folder(parser, "--out", args.out)  # before any work: not after training
    args.env_kwargs = dict(parse_env_kwarg(item, parser) for item in args.env_kwarg)
    mode_kwarg = args.env_kwargs.pop("control_mode", None)
    if mode_kwarg is not None:
        if args.control_mode is not None and mode_kwarg != args.control_mode:
            parser.error(
                f"--control-mode {args.control_mode} conflicts with --env-kwarg "
                f"control_mode={mode_kwarg}: give one of them"
            )
        if mode_kwarg not in CONTROL_MODES:
            parser.error(f"control_mode {mode_kwarg!r}: choose one of {CONTROL_MODES}")
        args.control_mode = mode_kwarg
    return args


def disk_full_message(exc: OSError, out: Path) -> str:
    """The one line a run stopped by a full disk ends with: the file, and what is kept."""
    cause = str(exc) if isinstance(exc, FolderFileError) else f"the disk is full ({exc})"
    steps = resumable_steps(out)
    if steps is None:
        kept = "no checkpoint is complete yet: free some space and start the run again"
    else:
        kept = (
            f"kept: the checkpoint at {steps} timesteps (checkpoints/step_{steps}); free some "
            "space and continue with --resume"
        )
    return f"{cause}; {kept}"


def main(argv: list[str] | None = None) -> dict:
    args = parse_args(argv)
    prog = Path(sys.argv[0]).name
    try:
        return train(args)
    except (TrainingError, ModelError) as exc:
        _parser().exit(2, f"{prog}: error: {exc}\n")
    except OSError as exc:
        if is_disk_full(exc):  # during the work: say what stopped it and what is kept
            _parser().exit(1, f"{prog}: error: {disk_full_message(exc, Path(args.out))}\n")
        if isinstance(exc, FolderFileError):  # a file of the run folder refused
            _parser().exit(2, f"{prog}: error: {exc}\n")
        raise


if __name__ == "__main__":
    main()
