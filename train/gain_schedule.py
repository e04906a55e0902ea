"""What gains a ``gains``-mode agent chose: the factors per phase, and their mean as one action.

    python -m hexapod_env.train.gain_schedule runs/ppo_gains_rough_payload/best/model.zip \
        [--seeds 30000 30001]

Runs the agent deterministically in the scenario it was trained in (``run.json``) on the given
seeds, prints the mean gain factor (``gain_range ** a``) of every gain in each phase, and the
mean action as a ``constant:...`` policy for :mod:`hexapod_env.eval.evaluate`: fixed gains that tell
how much of the agent's gain comes from stiffer gains alone and how much from scheduling them.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import gymnasium as gym
import numpy as np

import hexapod_env  # noqa: F401
from hexapod_env.controllers import GAIN_NAMES
from hexapod_env.eval.evaluate import load_policy, run_metadata
from hexapod_env.reference import Phase

__all__ = ["gain_schedule", "main"]


def gain_schedule(model_path: str, seeds: list[int]) -> dict:
    """Mean action per phase and overall over deterministic episodes of ``seeds``."""
    meta = run_metadata(Path(model_path))
    kwargs = dict(meta.get("env_kwargs", {}))
    if kwargs.get("control_mode") != "gains":
        raise ValueError(f"{model_path} was not trained in 'gains' mode (run.json: {kwargs})")
    env = gym.make(meta.get("env_id", "HexapodLeg-v1"), **kwargs)
    policy = load_policy(model_path, env)
    actions, phases = [], []
    for seed in seeds:
        obs, _ = env.reset(seed=seed)
        start = True
        while True:
            action, _ = policy.predict(obs, episode_start=[start], deterministic=True)
            start = False
            obs, _, terminated, truncated, info = env.step(action)
            actions.append(action)
            phases.append(info["phase"])
            if terminated or truncated:
                break
    actions, phases = np.array(actions), np.array(phases)
    base = env.unwrapped.gain_range
    out = {"mean_action": actions.mean(axis=0).tolist(), "factors": {}}
    for phase in Phase:
        mask = phases == phase
        if mask.any():
            out["factors"][phase.name.lower()] = (base ** actions[mask].mean(axis=0)).tolist()
    out["factors"]["all"] = (base ** actions.mean(axis=0)).tolist()
    return out


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("model", help="a gains-mode model saved by hexapod_env.train.train")
    parser.add_argument("--seeds", type=int, nargs="+", default=[30000, 30001, 30002])
    args = parser.parse_args(argv)
    result = gain_schedule(args.model, args.seeds)
    print(f"{'phase':<9}" + "".join(f"{n:>13}" for n in GAIN_NAMES))
    for phase, factors in result["factors"].items():
        print(f"{phase:<9}" + "".join(f"{f:13.2f}" for f in factors))
    spec = ",".join(f"{a:.4f}" for a in result["mean_action"])
    print(f"\nmean action as a fixed-gain policy: --policy constant:{spec}")
    return result


if __name__ == "__main__":
    main()
