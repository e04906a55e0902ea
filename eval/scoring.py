"""Scoring a fixed-gain controller on seeds, the same way for tuning and for evaluation.

:func:`score_gain_factors` runs the built-in controller with constant gain factors (the
``gains`` action held fixed, see :mod:`hexapod_env.baselines.tuned`) on the given seeds and
returns the mean metrics flattened by the keys of :mod:`hexapod_env.eval.evaluate`'s
``metrics.json`` (``return``, ``energy_J``, ``x/mean_mm``, ``phases/swing/z/max_mm``, ...).
Black-box searches (the sweep engine's ``gains`` trainable, the tuning of the classical
baselines) minimise or maximise one of these keys on training seeds and re-score the winner on
validation seeds with the same function. Each episode runs whole in one compiled call
(:mod:`hexapod_env.fixed_episode`, through :func:`hexapod_env.eval.episodes.run_episode`),
bitwise the stepped episode, without the per-step rows nobody reads here.
"""

from __future__ import annotations

import math

import gymnasium as gym

from hexapod_env.baselines.policies import ConstantActionPolicy
from hexapod_env.baselines.tuned import gains_action
from hexapod_env.eval.evaluate import episode_metrics, run_episode
from hexapod_env.eval.metrics import aggregate_metrics, flatten_metrics

__all__ = ["score_gain_factors"]


def score_gain_factors(
    env_id: str,
    env_kwargs: dict,
    gain_factors: dict[str, float],
    seeds,
    max_steps: int | None = None,
) -> dict[str, float]:
    """Mean flattened metrics of the constant-gains controller over ``seeds``.

    Args:
        env_id: a registered env id (``"HexapodLeg-v1"``).
        env_kwargs: env kwargs; ``control_mode`` must be ``"gains"`` or absent.
        gain_factors: multiplier of each nominal gain (keys ``GAIN_NAMES``), within
            [1 / gain_range, gain_range] of ``env_kwargs["gain_range"]`` (default 4).
        seeds: episode seeds.
        max_steps: cut episodes after this many agent steps (None: full episodes).

    Non-finite metrics (a phase an episode never visits) are left out of the means of that key.
    """
    kwargs = dict(env_kwargs)
    mode = kwargs.setdefault("control_mode", "gains")
    if mode != "gains":
        raise ValueError(f"gain factors act in control_mode 'gains', got {mode!r}")
    seeds = [int(s) for s in seeds]
    if not seeds:
        raise ValueError("score_gain_factors needs at least one seed")
    action = gains_action(gain_factors, float(kwargs.get("gain_range", 4.0)))
    env = gym.make(env_id, **kwargs)
    try:
        policy = ConstantActionPolicy(env, action)
        dt = env.unwrapped.model.opt.timestep
        per_episode = [
            episode_metrics(run_episode(env, policy, s, max_steps, rows=False), dt) for s in seeds
        ]
    finally:
        env.close()
    summary = aggregate_metrics(per_episode)
    return {k: v for k, v in flatten_metrics(summary).items() if math.isfinite(v)}
