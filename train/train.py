"""Train Stable-Baselines3 agents on top of the built-in controller, judged against it.

    python -m train.train --control-mode gains --algo ppo --timesteps 500000 --out runs/ppo_gains

Each run folder (``--out``) holds ``run.json`` (what was asked), ``tb/`` (TensorBoard),
``checkpoints/`` (model, VecNormalize statistics and, for SAC/TD3, the replay buffer, with a
``latest.json`` manifest written last, so a run killed mid-write resumes from the previous
complete checkpoint), ``best/`` (the best model on the held-out seeds and its statistics),
``final/`` and, at the end, ``final_eval/metrics.json`` in :mod:`eval.evaluate`'s format for the
agent and the paper's controller on the same held-out seeds, and ``learning_curve.png``.

Hyperparameters come from ``train/configs/<env>_<mode>_<algo>.yaml`` (rl-zoo3 style; ``--config``
picks another file). In ``gains`` and ``residual`` modes the policy's last layer starts at zero,
so the untrained (deterministic) agent *is* the paper's controller and training can only be
judged by what it adds. ``--resume`` continues the latest checkpoint of ``--out`` and its
timestep count; a missing, corrupt or incompatible checkpoint is an error, never a restart.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch
import yaml
from stable_baselines3.common.callbacks import BaseCallback, CallbackList
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecNormalize

import hexapod_env
from hexapod_env.envs import CONTROL_MODES
from train.algorithms import ALGORITHMS, OFF_POLICY

__all__ = ["CONFIG_DIR", "TrainingError", "load_config", "main", "train", "zero_last_layer"]

CONFIG_DIR = Path(__file__).resolve().parent / "configs"
HELD_OUT_SEED = 10_000  # evaluation seeds start here; training seeds are far below


class TrainingError(RuntimeError):
    """A run that cannot start or resume as asked (the message says why and what to do)."""


# --- configuration --------------------------------------------------------------------------------
def load_config(env_id: str, mode: str, algo: str, path: str | Path | None = None) -> dict:
    """Hyperparameters of a run: the YAML of (env, mode, algo), or ``path``."""
    path = Path(path) if path else CONFIG_DIR / f"{env_id}_{mode}_{algo}.yaml"
    if not path.exists():
        known = sorted(p.stem for p in CONFIG_DIR.glob("*.yaml"))
        raise TrainingError(f"no config {path}; the shipped ones are {known}")
    config = yaml.safe_load(path.read_text()) or {}
    if not isinstance(config, dict):
        raise TrainingError(f"{path} must hold a mapping of hyperparameters")
    return config


def _policy_kwargs(config: dict) -> dict:
    kwargs = dict(config.get("policy_kwargs", {}) or {})
    if "activation_fn" in kwargs:
        kwargs["activation_fn"] = getattr(torch.nn, kwargs["activation_fn"])
    return kwargs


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


# --- zero-initialised policies --------------------------------------------------------------------
def zero_last_layer(model) -> None:
    """Zero the layer that outputs the action, so the deterministic action is 0 (PPO: the
    Gaussian's mean; SAC: mu before tanh; TD3: the actor's last linear before tanh)."""
    policy = model.policy
    if hasattr(policy, "action_net"):  # PPO / A2C
        layers = [policy.action_net]
    elif hasattr(policy, "actor") and hasattr(policy.actor, "mu"):
        mu = policy.actor.mu
        layers = [m for m in mu.modules() if isinstance(m, torch.nn.Linear)][-1:]
        if hasattr(policy, "actor_target"):
            layers += [
                m for m in policy.actor_target.mu.modules() if isinstance(m, torch.nn.Linear)
            ][-1:]
    else:  # pragma: no cover - other algorithms
        raise TrainingError(f"do not know how to zero the output layer of {type(policy).__name__}")
    with torch.no_grad():
        for layer in layers:
            layer.weight.zero_()
            layer.bias.zero_()


# --- evaluation on held-out seeds -----------------------------------------------------------------
class HeldOutEvaluation(BaseCallback):
    """Every ``eval_freq`` steps: the agent on fixed held-out seeds (deterministic), beside the
    paper's controller on the same seeds; logs to TensorBoard, keeps the best model."""

    def __init__(
        self,
        env_id: str,
        env_kwargs: dict,
        out: Path,
        eval_freq: int,
        episodes: int,
        history: list | None = None,
    ):
        super().__init__()
        self.env_id = env_id
        self.env_kwargs = env_kwargs
        self.out = out
        self.eval_freq = max(int(eval_freq), 1)
        self.seeds = [HELD_OUT_SEED + k for k in range(episodes)]
        self.history = history if history is not None else []
        self.best = max((h["return"] for h in self.history), default=-np.inf)
        self.baseline: dict | None = None
        self._last = 0

    def _score(self, policy) -> dict:
        from eval.evaluate import aggregate_metrics, episode_metrics, run_episode

        env = gym.make(self.env_id, **self.env_kwargs)
        per_episode = [
            episode_metrics(run_episode(env, policy, s), env.unwrapped.model.opt.timestep)
            for s in self.seeds
        ]
        env.close()
        agg = aggregate_metrics(per_episode)
        return {
            "return": agg["return"],
            "error_mm": agg["error_3d_mean_mm"],
            "energy_J": agg["energy_J"],
        }

    def _on_training_start(self) -> None:
        from baselines import PaperHybridPolicy

        env = gym.make(self.env_id, **self.env_kwargs)
        self.baseline = self._score(PaperHybridPolicy(env))
        env.close()
        self._last = self.num_timesteps

    def _on_step(self) -> bool:
        if self.num_timesteps - self._last >= self.eval_freq:
            self._last = self.num_timesteps
            self.evaluate_now()
        return True

    def evaluate_now(self, log: bool = True) -> dict:
        from eval.evaluate import ModelPolicy

        venv = self.model.get_env()
        obs_rms = venv.obs_rms if isinstance(venv, VecNormalize) else None
        clip = venv.clip_obs if isinstance(venv, VecNormalize) else 10.0
        score = self._score(ModelPolicy(self.model, obs_rms, clip))
        score["timesteps"] = int(self.num_timesteps)
        self.history.append(score)
        if log:
            for key in ("return", "error_mm", "energy_J"):
                self.logger.record(f"eval/{key}", score[key])
                self.logger.record(f"baseline/{key}", self.baseline[key])
            self.logger.dump(self.num_timesteps)
        if score["return"] > self.best:
            self.best = score["return"]
            _save_model(self.model, self.out / "best")
        (self.out / "evaluations.json").write_text(
            json.dumps({"baseline": self.baseline, "seeds": self.seeds, "history": self.history})
        )
        return score


# --- checkpoints ----------------------------------------------------------------------------------
def _save_model(model, folder: Path, tag: str = "", with_buffer: bool = False) -> dict:
    """Model (+ VecNormalize, + the replay buffer if asked) into ``folder``; returns the file
    names. Untagged saves use the names :mod:`eval.evaluate` looks for (model.zip,
    vecnormalize.pkl)."""
    folder.mkdir(parents=True, exist_ok=True)
    prefix = f"{tag}_" if tag else ""
    files = {"model": f"{prefix}model.zip"}
    _atomic(folder / files["model"], lambda p: model.save(p))
    venv = model.get_env()
    if isinstance(venv, VecNormalize):
        files["vecnormalize"] = f"{prefix}vecnormalize.pkl"
        _atomic(folder / files["vecnormalize"], venv.save)
    if with_buffer and getattr(model, "replay_buffer", None) is not None:
        files["replay_buffer"] = f"{prefix}replay_buffer.pkl"
        _atomic(folder / files["replay_buffer"], model.save_replay_buffer)
    return files


def _atomic(path: Path, write) -> None:
    tmp = path.with_name(path.name + ".tmp")
    write(str(tmp))
    written = tmp if tmp.exists() else Path(str(tmp) + ".zip")  # SB3 may append .zip
    os.replace(written, path)


class Checkpoint(BaseCallback):
    """Every ``freq`` steps: a complete checkpoint, then ``latest.json`` pointing at it."""

    def __init__(self, folder: Path, freq: int, keep: int = 2):
        super().__init__()
        self.folder = folder
        self.freq = max(int(freq), 1)
        self.keep = keep
        self._last = 0

    def _on_training_start(self) -> None:
        self._last = self.num_timesteps

    def _on_step(self) -> bool:
        if self.num_timesteps - self._last >= self.freq:
            self._last = self.num_timesteps
            self.save()
        return True

    def save(self) -> None:
        steps = int(self.num_timesteps)
        files = _save_model(self.model, self.folder, tag=f"step_{steps}", with_buffer=True)
        manifest = {"timesteps": steps, "files": files, "time": time.time()}
        _atomic(self.folder / "latest.json", lambda p: Path(p).write_text(json.dumps(manifest)))
        old = sorted(self.folder.glob("step_*_model.zip"), key=lambda p: int(p.name.split("_")[1]))
        for stale in old[: -self.keep]:
            tag = "_".join(stale.name.split("_")[:2])
            for f in self.folder.glob(f"{tag}_*"):
                f.unlink()


def find_checkpoint(out: Path) -> dict:
    """The manifest of the latest complete checkpoint in ``out``; TrainingError if none."""
    manifest = out / "checkpoints" / "latest.json"
    if not manifest.exists():
        raise TrainingError(
            f"--resume: no checkpoint in {out / 'checkpoints'} (none was completed before the "
            "run stopped); start a new run with another --out"
        )
    try:
        data = json.loads(manifest.read_text())
        int(data["timesteps"])
        data["files"]["model"]
    except (ValueError, KeyError, TypeError) as exc:
        raise TrainingError(
            f"--resume: {manifest} is corrupt ({exc}); delete it to start over"
        ) from exc
    return data


# --- the run --------------------------------------------------------------------------------------
def _build(args, config: dict, venv, tb: Path):
    algo = ALGORITHMS[args.algo]
    hyper = {
        k: v
        for k, v in config.items()
        if k
        not in {
            "normalize",
            "env_kwargs",
            "eval_freq",
            "eval_episodes",
            "checkpoint_freq",
            "n_envs",
            "policy_kwargs",
            "policy",
            "zero_init",
            "normalize_kwargs",
        }
    }
    if args.algo in OFF_POLICY and "action_noise_std" in hyper:
        from stable_baselines3.common.noise import NormalActionNoise

        std = float(hyper.pop("action_noise_std"))
        n = venv.action_space.shape[0]
        hyper["action_noise"] = NormalActionNoise(np.zeros(n), std * np.ones(n))
    model = algo(
        config.get("policy", "MlpPolicy"),
        venv,
        seed=args.seed,
        verbose=0,
        tensorboard_log=str(tb),
        device="cpu",
        policy_kwargs=_policy_kwargs(config),
        **hyper,
    )
    return model


def _wrap_normalize(venv, config: dict, stats: Path | None = None):
    if not config.get("normalize", True):
        return venv
    if stats is not None:
        try:
            return VecNormalize.load(str(stats), venv)
        except Exception as exc:
            raise TrainingError(f"--resume: cannot load {stats}: {exc}") from exc
    kwargs = {"norm_obs": True, "norm_reward": True, "gamma": config.get("gamma", 0.99)}
    kwargs.update(config.get("normalize_kwargs", {}) or {})
    return VecNormalize(venv, **kwargs)


def train(args) -> dict:
    out: Path = args.out
    config = load_config(args.env, args.control_mode, args.algo, args.config)
    env_kwargs = {
        **(config.get("env_kwargs") or {}),
        **args.env_kwargs,
        "control_mode": args.control_mode,
    }
    n_envs = args.n_envs or int(config.get("n_envs", 1))
    meta = {
        "env_id": args.env,
        "algo": args.algo,
        "seed": args.seed,
        "n_envs": n_envs,
        "timesteps": args.timesteps,
        "env_kwargs": env_kwargs,
        "config": config,
        "hexapod_env": hexapod_env.__version__,
    }
    torch.set_num_threads(1)
    if args.resume:
        run_file = out / "run.json"
        if not run_file.exists():
            raise TrainingError(f"--resume: {out} holds no run (no run.json)")
        old = json.loads(run_file.read_text())
        for key in ("env_id", "algo", "env_kwargs"):
            if old.get(key) != meta[key]:
                raise TrainingError(
                    f"--resume: the run in {out} has {key}={old.get(key)!r}, this command asks "
                    f"for {meta[key]!r}; resume with the same arguments or use another --out"
                )
        manifest = find_checkpoint(out)
        ckpt = out / "checkpoints"
        files = manifest["files"]
        venv = make_vec_env(args.env, n_envs, args.seed + manifest["timesteps"], env_kwargs)
        stats = ckpt / files["vecnormalize"] if "vecnormalize" in files else None
        venv = _wrap_normalize(venv, config, stats)
        try:
            model = ALGORITHMS[args.algo].load(
                str(ckpt / files["model"]),
                env=venv,
                device="cpu",
                tensorboard_log=str(out / "tb"),
            )
        except Exception as exc:
            raise TrainingError(
                f"--resume: checkpoint {ckpt / files['model']} cannot be loaded ({exc}); it is "
                "corrupt or from an incompatible version"
            ) from exc
        if "replay_buffer" in files:
            try:
                model.load_replay_buffer(str(ckpt / files["replay_buffer"]))
            except Exception as exc:
                raise TrainingError(f"--resume: replay buffer cannot be loaded ({exc})") from exc
        history = (
            json.loads((out / "evaluations.json").read_text())["history"]
            if (out / "evaluations.json").exists()
            else []
        )
        done = int(model.num_timesteps)
        print(f"resuming {out} at {done} timesteps")
    else:
        if (out / "run.json").exists():
            raise TrainingError(f"{out} already holds a run; pass --resume or choose another --out")
        out.mkdir(parents=True, exist_ok=True)
        (out / "run.json").write_text(json.dumps(meta, indent=2))
        venv = _wrap_normalize(make_vec_env(args.env, n_envs, args.seed, env_kwargs), config)
        model = _build(args, config, venv, out / "tb")
        if config.get("zero_init", args.control_mode in ("gains", "residual")):
            zero_last_layer(model)
        history, done = [], 0
    eval_kwargs = {k: v for k, v in env_kwargs.items()}
    evaluation = HeldOutEvaluation(
        args.env,
        eval_kwargs,
        out,
        args.eval_freq or int(config.get("eval_freq", 50_000)),
        args.eval_episodes or int(config.get("eval_episodes", 3)),
        history,
    )
    checkpoint = Checkpoint(out / "checkpoints", int(config.get("checkpoint_freq", 25_000)))
    remaining = max(args.timesteps - done, 0)
    if remaining:
        model.learn(
            total_timesteps=remaining,
            callback=CallbackList([checkpoint, evaluation]),
            reset_num_timesteps=not args.resume,
            progress_bar=not args.no_progress,
            tb_log_name="run",
        )
    checkpoint.model = model
    checkpoint.save()
    _save_model(model, out / "final")
    if not (out / "best" / "model.zip").exists():  # no evaluation ran: score the final model
        evaluation.model = model
        if evaluation.baseline is None:
            evaluation._on_training_start()
        evaluation.evaluate_now(log=False)
    _learning_curve(out)
    best = out / "best" / "model.zip"
    from eval.evaluate import evaluate

    metrics = evaluate(
        args.env,
        (str(best), "paper"),
        episodes=args.eval_episodes or int(config.get("eval_episodes", 3)),
        seed=HELD_OUT_SEED,
        env_kwargs=env_kwargs,
        out=out / "final_eval",
        progress=False,
        labels=("agent", "paper"),
    )
    venv.close()
    return metrics


def _learning_curve(out: Path) -> None:
    path = out / "evaluations.json"
    if not path.exists():
        return
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    data = json.loads(path.read_text())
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
        ax.axhline(data["baseline"][key], color="k", ls="--", label="paper's controller")
        ax.set_xlabel("timesteps")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].legend()
    fig.suptitle(f"{out.name}: held-out seeds {data['seeds']}")
    fig.tight_layout()
    fig.savefig(out / "learning_curve.png", dpi=110)
    plt.close(fig)


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--env", default="HexapodLeg-v1", choices=hexapod_env.ENV_IDS)
    parser.add_argument("--control-mode", default="gains", choices=CONTROL_MODES)
    parser.add_argument("--algo", default="ppo", choices=sorted(ALGORITHMS))
    parser.add_argument("--timesteps", type=int, default=500_000)
    parser.add_argument("--n-envs", type=int, help="parallel envs (SubprocVecEnv when > 1)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--config", help="YAML of hyperparameters (default: train/configs/...)")
    parser.add_argument("--out", type=Path, required=True, help="run folder")
    parser.add_argument("--resume", action="store_true", help="continue the run in --out")
    parser.add_argument("--eval-freq", type=int, help="timesteps between held-out evaluations")
    parser.add_argument("--eval-episodes", type=int, help="held-out episodes per evaluation")
    parser.add_argument("--no-progress", action="store_true")
    parser.add_argument(
        "--env-kwarg", action="append", default=[], metavar="KEY=VALUE", help="env kwarg"
    )
    args = parser.parse_args(argv)
    if args.timesteps < 1:
        parser.error("--timesteps must be >= 1")
    if args.n_envs is not None and args.n_envs < 1:
        parser.error("--n-envs must be >= 1")
    args.env_kwargs = {}
    for item in args.env_kwarg:
        key, sep, value = item.partition("=")
        if not sep:
            parser.error(f"--env-kwarg needs KEY=VALUE, got {item!r}")
        args.env_kwargs[key] = yaml.safe_load(value)
    try:
        return train(args)
    except TrainingError as exc:
        parser.exit(2, f"error: {exc}\n")


if __name__ == "__main__":
    main()
