"""The tables of this folder's README, rebuilt from what ``eval.evaluate`` wrote.

    python docs/results/hexapod_training/summarize.py table metrics.json [steps.csv]
    python docs/results/hexapod_training/summarize.py actions <model.zip> 10000,10001,10002

``table`` prints the comparison (Markdown) from ``metrics.json``, the learned policy's paired
return differences per seed and, with the run's ``steps.csv`` (17 MB, not kept), the per-step
forward-velocity error of each policy. ``actions`` runs a trained ``gains`` policy
(deterministic) on the given seeds of the training scenario and prints the mean, spread and
range of its 9 actions and the mean gain factors (``gain_range`` 4 ** mean).
"""

from __future__ import annotations

import argparse
import csv
import json
from collections import defaultdict

import numpy as np

NAMES = {
    "builtin": "built-in (zero action)",
    "constant": "constant x2 (`constant:0.5`)",
    "constant-2": "constant at the learned mean action",
    "trained-hexapod_gains_s0": "PPO gains (learned)",
}
LEARNED = "trained-hexapod_gains_s0"
HEADER = (
    "policy",
    "return (mean ± sd)",
    "distance m",
    "speed err % mean / worst",
    "velocity term",
    "height min / max mm",
    "tilt max °",
    "falls",
    "foot err 3-D mm",
    "swing z / support x mm",
    "energy J",
    "switches",
)
WALK_START = 2.0  # s: after the 1 s stand and the 0.1 m/s^2 ramp to 0.1 m/s


def _row(name: str, s: dict) -> tuple[str, ...]:
    b = s["body"]
    returns = [e["return"] for e in s["per_episode"]]
    swing_z = s["phases"]["swing"]["z"]["mean_mm"]
    support_x = s["phases"]["support"]["x"]["mean_mm"]
    return (
        NAMES.get(name, name),
        f"{s['return']:.0f} ± {np.std(returns):.0f}",
        f"{b['distance_m']:.3f}",
        f"{100 * b['speed_error_fraction']:+.1f} / {100 * b['speed_error_fraction_worst']:.1f}",
        f"{s['reward_velocity']:.0f}",
        f"{b['height_min_mm']:+.1f} / {b['height_max_mm']:+.1f}",
        f"{b['tilt_max_deg']:.2f}",
        f"{b['falls']:.0f}",
        f"{s['error_3d_mean_mm']:.2f}",
        f"{swing_z:.1f} / {support_x:.1f}",
        f"{s['energy_J']:.0f}",
        f"{s['switches']:.0f}",
    )


def table(metrics_path: str, steps_path: str | None) -> None:
    with open(metrics_path) as fh:
        policies = json.load(fh)["policies"]
    print("| " + " | ".join(HEADER) + " |")
    print("|" + "---|" * len(HEADER))
    for name, summary in policies.items():
        print("| " + " | ".join(_row(name, summary)) + " |")
    returns = {k: np.array([e["return"] for e in s["per_episode"]]) for k, s in policies.items()}
    print()
    for name in policies:
        if name != LEARNED and LEARNED in returns:
            d = returns[LEARNED] - returns[name]
            print(
                f"- learned - {NAMES.get(name, name)}: {d.mean():+.0f} mean, better on "
                f"{(d > 0).sum()} of {len(d)} seeds (min {d.min():+.0f}, max {d.max():+.0f})"
            )
    if steps_path is None:
        return
    error = defaultdict(list)
    with open(steps_path) as fh:
        for row in csv.DictReader(fh):  # one row per step and leg: the body's once, on leg 0
            if row["leg"] == "0" and float(row["time"]) > WALK_START:
                error[row["policy"]].append(float(row["body_vx"]) - float(row["cmd_vx"]))
    print()
    for name, values in error.items():
        v = np.array(values)
        print(
            f"- {NAMES.get(name, name)}: per-step body vx - command after t = {WALK_START:g} s: "
            f"mean {v.mean():+.4f}, sd {v.std():.4f}, mean |.| {np.abs(v).mean():.4f} m/s"
        )


def actions(model: str, seeds: list[int]) -> None:
    import gymnasium as gym

    import hexapod_env  # noqa: F401  (registers Hexapod-v0)
    from baselines.models import load_trained_policy
    from hexapod_env.controllers import GAIN_NAMES

    env = gym.make("Hexapod-v0", control_mode="gains", terrain="rough", payload_kg=12)
    policy = load_trained_policy(model, env)
    taken = []
    for seed in seeds:
        obs, _ = env.reset(seed=seed)
        start = np.array([True])
        while True:
            action, _ = policy.predict(obs, episode_start=start, deterministic=True)
            start = np.array([False])
            taken.append(np.clip(np.asarray(action, dtype=float).ravel(), -1.0, 1.0))
            obs, _, terminated, truncated, _ = env.step(action)
            if terminated or truncated:
                break
    env.close()
    a = np.array(taken)
    out = {
        "seeds": seeds,
        "steps": len(a),
        "gain_names": list(GAIN_NAMES),
        "mean": a.mean(0).round(4).tolist(),
        "std": a.std(0).round(4).tolist(),
        "min": a.min(0).round(4).tolist(),
        "max": a.max(0).round(4).tolist(),
        "mean_factor": (4.0 ** a.mean(0)).round(3).tolist(),
    }
    print(json.dumps(out, indent=1))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="what", required=True)
    t = sub.add_parser("table", help="the comparison table from eval.evaluate's metrics.json")
    t.add_argument("metrics")
    t.add_argument("steps", nargs="?")
    a = sub.add_parser("actions", help="a trained gains policy's actions on some seeds")
    a.add_argument("model")
    a.add_argument("seeds", help="comma-separated seeds")
    args = parser.parse_args()
    if args.what == "table":
        table(args.metrics, args.steps)
    else:
        actions(args.model, [int(s) for s in args.seeds.split(",")])


if __name__ == "__main__":
    main()
