"""The walk matrix: Hexapod-v1's built-in controller (zero action) walking the commands a
locomotion user asks for, on test seeds no tuning or training used.

    python -m hexapod_env.eval.studies.walk_matrix --out docs/results/walk_matrix [--seeds 10]
        [--variants paper improved] [--cells forward lateral ...] [--walk-time 12]
        [--landing plan|sensed] [--load-feed-forward plan|measured|none]
        [--gait tripod|ripple|wave]

Cells (tripod, flat ground): forward, backward, lateral, diagonal, yaw in place, forward + yaw,
the corners of the documented command set, standing (the zero command) and a changing-command
episode (``command_resample_s`` 6 s over 30 s of walking, the default ranges). Per cell and
variant, over the seeds (``hexapod_env.eval.protocol.TEST_SEED`` + k):

* ``speed_error``: |mean body velocity - mean command| / |command|, the linear part (vx, vy)
  and the yaw rate apart (|command| at least 0.05 m/s, 0.05 rad/s: a small component of a
  drawn command is judged in absolute terms), over the steps after the command's ramp has
  settled (``SETTLE_S`` after the walk starts; a changing command: the last
  ``SEGMENT_TAIL_S`` of each moving segment whose ramp has settled by then), the worst seed;
  targets 10 % (linear) and 15 % (yaw);
* ``falls``: episodes that ended on ``info["fell"]``; ``terminated``: episodes that ended for
  any other reason (a divergence, an unphysical-state rule);
* ``drift_cm_per_m``: the cross-track error at the end, against the path the body would have
  taken at the commanded velocity with its measured heading, per metre walked (target 5); for
  yaw in place and standing, ``drift_cm``: how far the torso moved (standing target 2 cm);
* ``touchdowns_per_cycle``, ``landings_per_cycle`` (touchdowns after 20 ms off the ground) and
  ``duty`` (measured over the walk, :func:`gait_contact_metrics`) per leg group (front,
  middle, rear: the mean of the two legs, the worst seed) against 1 and the planned duty;
* ``load_error``: per leg group, the mean true contact force over the planned-loaded support
  ticks against the planned share, relative (target 15 %).

Writes ``walk_matrix.json`` (every seed's numbers) and ``walk_matrix.md`` (the table) into
``--out``. CPU: about 0.6 s per 13 s episode; the default run (2 variants x 14 cells x 10
seeds, 280 episodes) took 3 CPU minutes (8 minutes of wall time on the shared 2-core machine).
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import gymnasium as gym
import numpy as np

import hexapod_env  # noqa: F401  (registers the envs)
from hexapod_env.envs.hexapod_v0 import LOAD_FEED_FORWARDS
from hexapod_env.eval.contact_metrics import gait_contact_metrics
from hexapod_env.eval.protocol import TEST_SEED
from hexapod_env.gait import GAITS
from hexapod_env.landing import LANDINGS

__all__ = ["CELLS", "main", "run_cell", "run_episode"]

ENV_ID = "Hexapod-v1"
SETTLE_S = 4.0  # s after the walk starts: the longest ramp (0.3 m/s at 0.1 m/s^2) and a cycle
SEGMENT_TAIL_S = 2.0  # s: the part of a changing command's segment that is compared
LINEAR_FLOOR, YAW_FLOOR = 0.05, 0.05  # m/s, rad/s: the smallest command size errors divide by
RESAMPLE_S, CHANGING_WALK_S = 6.0, 30.0  # s: the changing command's segments and walk
LINEAR_TARGET, YAW_TARGET, DRIFT_TARGET, STAND_TARGET, LOAD_TARGET = 0.10, 0.15, 5.0, 2.0, 0.15
GROUPS = {"front": (0, 1), "middle": (2, 3), "rear": (4, 5)}

# name -> (vx m/s, vy m/s, yaw rate rad/s), or None for the changing command
CELLS: dict[str, tuple[float, float, float] | None] = {
    "forward": (0.2, 0.0, 0.0),
    "backward": (-0.15, 0.0, 0.0),
    "lateral": (0.0, 0.1, 0.0),
    "diagonal": (0.1, 0.05, 0.0),
    "yaw in place": (0.0, 0.0, 0.15),
    "forward + yaw": (0.1, 0.0, 0.1),
    "corner +vx": (0.3, 0.0, 0.0),
    "corner -vx": (-0.2, 0.0, 0.0),
    "corner -vy": (0.0, -0.1, 0.0),
    "corner -yaw": (0.0, 0.0, -0.2),
    "corner +vx +vy +yaw": (0.2, 0.1, 0.1),
    "corner -vx -vy -yaw": (-0.2, -0.1, -0.2),
    "standing": (0.0, 0.0, 0.0),
    "changing command": None,
}


def run_episode(
    variant: str, command, seed: int, walk_time: float, env_kwargs: dict | None = None
) -> dict:
    """One episode of the built-in controller; the per-step and per-tick arrays it needs.
    ``env_kwargs``: more constructor kwargs (e.g. ``landing="sensed"``)."""
    kwargs = {"variant": variant, "walk_time": walk_time, **(env_kwargs or {})}
    if command is None:
        kwargs.update(command_resample_s=RESAMPLE_S, walk_time=CHANGING_WALK_S)
    else:
        kwargs.update(forward_speed=command[0], lateral_speed=command[1], yaw_rate=command[2])
    env = gym.make(ENV_ID, **kwargs).unwrapped
    _, info = env.reset(seed=seed)
    action = np.zeros(env.action_space.shape)
    pos, yaw, vel, cmd, force, load, ticks = [], [], [], [], [], [], []
    pos.append(info["body_position"][:2].copy())
    yaw.append(info["yaw"])
    fell = terminated = False
    while True:
        _, _, terminated, truncated, info = env.step(action)
        t = env.last_step_ticks()
        force.append(t["contact_force"])
        load.append(t["intended_load"])
        ticks.append(t["time"])
        pos.append(info["body_position"][:2].copy())
        yaw.append(info["yaw"])
        vel.append(info["body_velocity"].copy())
        cmd.append(info["command"].copy())
        if terminated or truncated:
            fell = bool(info["fell"])
            break
    out = {
        "pos": np.array(pos),
        "yaw": np.unwrap(np.array(yaw)),
        "vel": np.array(vel),
        "cmd": np.array(cmd),
        "force": np.concatenate(force),
        "load": np.concatenate(load),
        "tick_time": np.concatenate(ticks),
        "step_time": (np.arange(len(vel)) + 1.0) * env.dt - env.walk.stand_time,
        "dt_step": env.dt,
        "stand": env.walk.stand_time,
        "period": env.walk.cycle,
        "duty": env.walk.duty,
        "fell": fell,
        "terminated": bool(terminated and not fell),
        "plan_command": np.array(env._plan.command),
        "tick": env.model.opt.timestep,
    }
    env.close()
    return out


def _relative(measured: np.ndarray, commanded: np.ndarray) -> tuple[float, float]:
    """(linear, yaw) errors of the mean velocity against the mean command, relative to the
    command's size with floors (``LINEAR_FLOOR``, ``YAW_FLOOR``: a small component of a drawn
    command is judged in absolute terms); NaN where that part of the command is 0."""
    lin_c = float(np.hypot(*commanded[:2]))
    lin = (
        float(np.hypot(*(measured[:2] - commanded[:2])) / max(lin_c, LINEAR_FLOOR))
        if lin_c > 1e-9
        else math.nan
    )
    yaw = (
        float(abs(measured[2] - commanded[2]) / max(abs(commanded[2]), YAW_FLOOR))
        if abs(commanded[2]) > 1e-9
        else math.nan
    )
    return lin, yaw


def _drift(ep: dict, mask: np.ndarray) -> tuple[float, float]:
    """(cross-track error m, path length m) over the steps ``mask``: the actual displacement
    against the commanded velocity integrated with the measured heading."""
    idx = np.flatnonzero(mask)
    if idx.size == 0:
        return math.nan, 0.0
    yaw = 0.5 * (ep["yaw"][idx] + ep["yaw"][idx + 1])  # the step's mid heading
    c, s = np.cos(yaw), np.sin(yaw)
    cmd = ep["cmd"][idx]
    ideal = ep["dt_step"] * np.stack([c * cmd[:, 0] - s * cmd[:, 1], s * cmd[:, 0] + c * cmd[:, 1]])
    ideal = ideal.sum(axis=1)
    actual = ep["pos"][idx[-1] + 1] - ep["pos"][idx[0]]
    steps = np.diff(ep["pos"], axis=0)[idx]
    length = float(np.hypot(steps[:, 0], steps[:, 1]).sum())
    norm = float(np.hypot(*ideal))
    if norm < 1e-9:
        return float(np.hypot(*actual)), length
    direction = ideal / norm
    error = actual - ideal
    return float(abs(direction[0] * error[1] - direction[1] * error[0])), length


def episode_metrics(ep: dict, command) -> dict:
    """The cell's numbers of one episode."""
    t = ep["step_time"]  # s since the walk started, at each step's end
    out: dict = {"fell": ep["fell"], "terminated": ep["terminated"], "steps": len(t)}
    if command is None:  # the changing command: each segment's tail
        lin, yaw, stand = [], [], []
        seg = RESAMPLE_S
        for k in range(round(t[-1] / seg)):
            tail = (t > (k + 1) * seg - SEGMENT_TAIL_S) & (t <= (k + 1) * seg)
            rows = ep["cmd"][tail]
            if not rows.size or np.ptp(rows, axis=0).max() > 1e-9:  # the ramp has not settled
                continue
            c = rows.mean(axis=0)
            if np.allclose(c, 0.0):
                stand.append(100.0 * _drift(ep, tail)[0])
                continue
            e_lin, e_yaw = _relative(ep["vel"][tail].mean(axis=0), c)
            lin.append(e_lin)
            yaw.append(e_yaw)
        out["linear_error"] = float(np.nanmax(lin)) if np.any(np.isfinite(lin)) else math.nan
        out["yaw_error"] = float(np.nanmax(yaw)) if np.any(np.isfinite(yaw)) else math.nan
        out["segments_compared"] = len(lin)
        out["standing_drift_cm"] = float(max(stand)) if stand else math.nan
        walk = t > 0
        cross, length = _drift(ep, walk)
        out["drift_cm_per_m"] = 100.0 * cross / length if length > 0.2 else math.nan
    else:
        settled = t > SETTLE_S
        e_lin, e_yaw = _relative(ep["vel"][settled].mean(axis=0), ep["cmd"][settled].mean(axis=0))
        out["linear_error"], out["yaw_error"] = e_lin, e_yaw
        walk = t > 0
        cross, length = _drift(ep, walk)
        if math.hypot(command[0], command[1]) > 1e-9:
            out["drift_cm_per_m"] = 100.0 * cross / length if length > 0.2 else math.nan
        else:
            out["drift_cm"] = 100.0 * float(np.hypot(*(ep["pos"][-1] - ep["pos"][1])))
    walking = ep["tick_time"] >= ep["stand"]
    loaded = (ep["load"] > 1.0) & (ep["tick_time"][:, None] >= ep["stand"] + 1.0)
    for group, legs in GROUPS.items():
        gm = [
            gait_contact_metrics(ep["force"][:, i], walking, ep["tick"], ep["period"]) for i in legs
        ]
        out[f"touchdowns_per_cycle_{group}"] = float(
            np.mean([g["touchdowns_per_cycle"] for g in gm])
        )
        out[f"landings_per_cycle_{group}"] = float(np.mean([g["landings_per_cycle"] for g in gm]))
        out[f"duty_{group}"] = float(np.mean([g["duty_factor"] for g in gm]))
        measured = [ep["force"][loaded[:, i], i].mean() for i in legs if loaded[:, i].any()]
        planned = [ep["load"][loaded[:, i], i].mean() for i in legs if loaded[:, i].any()]
        out[f"load_error_{group}"] = (
            float(max(abs(m - p) / p for m, p in zip(measured, planned, strict=True)))
            if planned
            else math.nan
        )
    out["planned_duty"] = ep["duty"]
    return out


def run_cell(
    variant: str, name: str, seeds: list[int], walk_time: float, env_kwargs: dict | None = None
) -> list[dict]:
    command = CELLS[name]
    rows = []
    for seed in seeds:
        t0 = time.process_time()
        ep = run_episode(variant, command, seed, walk_time, env_kwargs)
        row = episode_metrics(ep, command)
        row.update(seed=seed, cpu_s=time.process_time() - t0)
        rows.append(row)
    return rows


def _worst(rows: list[dict], key: str, fn=max) -> float:
    values = [r[key] for r in rows if key in r and r[key] is not None and math.isfinite(r[key])]
    return float(fn(values)) if values else math.nan


def summarise(rows: list[dict]) -> dict:
    """The worst seed of each number (the falls summed)."""
    out = {
        "seeds": len(rows),
        "falls": sum(r["fell"] for r in rows),
        "terminated": sum(r["terminated"] for r in rows),
    }
    for key in rows[0]:
        if key in ("fell", "terminated", "seed", "steps", "planned_duty", "cpu_s"):
            continue
        out[key] = _worst(rows, key)
        if key.startswith("duty_"):
            out[key + "_min"] = _worst(rows, key, min)
    out["planned_duty"] = rows[0]["planned_duty"]
    out["cpu_s"] = float(sum(r["cpu_s"] for r in rows))
    return out


def _pct(x: float) -> str:
    return "-" if not math.isfinite(x) else f"{100 * x:.1f}"


def _num(x: float, digits: int = 2) -> str:
    return "-" if not math.isfinite(x) else f"{x:.{digits}f}"


def markdown(results: dict) -> str:
    lines = [
        "| variant | cell | command (vx, vy, yaw) | seeds | falls | other ends | "
        "speed err lin / yaw (%) | drift (cm/m, or cm) | touchdowns/cycle F / M / R | "
        "landings/cycle F / M / R | duty F / M / R (planned) | load err F / M / R (%) |",
        "|" + " --- |" * 12,
    ]
    for variant, cells in results.items():
        for name, s in cells.items():
            command = CELLS[name]
            shown = (
                f"schedule ({RESAMPLE_S:g} s)"
                if command is None
                else ", ".join(f"{c:g}" for c in command)
            )
            if "refused" in s:
                lines.append(
                    f"| {variant} | {name} | {shown} | - | - | - | refused at construction: "
                    "outside the gait's workspace | - | - | - | - | - |"
                )
                continue
            drift = s.get("drift_cm_per_m", math.nan)
            drift_text = _num(drift, 1)
            if "drift_cm" in s:
                drift_text = f"{_num(s['drift_cm'], 1)} cm"
            if command is None and math.isfinite(s.get("standing_drift_cm", math.nan)):
                drift_text += f" (standing {_num(s['standing_drift_cm'], 1)} cm)"
            tpc = " / ".join(_num(s[f"touchdowns_per_cycle_{g}"]) for g in GROUPS)
            lpc = " / ".join(_num(s.get(f"landings_per_cycle_{g}", math.nan)) for g in GROUPS)
            duty = " / ".join(_num(s[f"duty_{g}_min"]) for g in GROUPS)
            load = " / ".join(_pct(s[f"load_error_{g}"]) for g in GROUPS)
            lines.append(
                f"| {variant} | {name} | {shown} | {s['seeds']} | {s['falls']} | "
                f"{s['terminated']} | {_pct(s['linear_error'])} / {_pct(s['yaw_error'])} | "
                f"{drift_text} | {tpc} | {lpc} | {duty} ({s['planned_duty']:g}) | {load} |"
            )
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, required=True, help="folder for the JSON and table")
    parser.add_argument("--seeds", type=int, default=10, help="test seeds per cell (from 20000)")
    parser.add_argument("--variants", nargs="+", default=["paper", "improved"])
    parser.add_argument("--cells", nargs="+", default=list(CELLS), choices=list(CELLS))
    parser.add_argument("--walk-time", type=float, default=12.0, help="s of walking per episode")
    parser.add_argument(
        "--landing", choices=LANDINGS, default=None, help="the env's landing (default: its own)"
    )
    parser.add_argument(
        "--load-feed-forward",
        choices=LOAD_FEED_FORWARDS,
        default=None,
        help="the env's load_feed_forward (default: the variant's own)",
    )
    parser.add_argument(
        "--gait", choices=GAITS, default=None, help="the gait (default: the env's, tripod)"
    )
    args = parser.parse_args(argv)
    env_kwargs = {} if args.landing is None else {"landing": args.landing}
    if args.gait is not None:
        env_kwargs["gait"] = args.gait
    if args.load_feed_forward is not None:
        env_kwargs["load_feed_forward"] = args.load_feed_forward
    if not 1 <= args.seeds <= 1000:
        parser.error("--seeds must be in [1, 1000]")
    if not 6.0 <= args.walk_time <= 60.0:
        parser.error("--walk-time must be in [6, 60] s")
    seeds = [TEST_SEED + k for k in range(args.seeds)]
    results: dict = {}
    per_seed: dict = {}
    for variant in args.variants:
        for name in args.cells:
            try:
                rows = run_cell(variant, name, seeds, args.walk_time, env_kwargs)
            except ValueError as error:  # outside this gait's workspace: refused at construction
                results.setdefault(variant, {})[name] = {"refused": str(error)}
                print(f"{variant:9s} {name:22s} refused: {error}", flush=True)
                continue
            per_seed.setdefault(variant, {})[name] = rows
            results.setdefault(variant, {})[name] = summarise(rows)
            s = results[variant][name]
            print(
                f"{variant:9s} {name:22s} falls {s['falls']} lin {_pct(s['linear_error'])} % "
                f"yaw {_pct(s['yaw_error'])} % cpu {s['cpu_s']:.0f} s",
                flush=True,
            )
    args.out.mkdir(parents=True, exist_ok=True)
    payload = {
        "env_id": ENV_ID,
        "seeds": seeds,
        "walk_time_s": args.walk_time,
        "env_kwargs": env_kwargs,
        "targets": {
            "linear_speed": LINEAR_TARGET,
            "yaw_rate": YAW_TARGET,
            "drift_cm_per_m": DRIFT_TARGET,
            "standing_drift_cm": STAND_TARGET,
            "load": LOAD_TARGET,
            "touchdowns_per_cycle": 1.2,
            "landings_per_cycle": 1.2,
            "duty": 0.05,
        },
        "cells": {n: CELLS[n] for n in args.cells},
        "summary": results,
        "per_seed": per_seed,
    }
    if args.gait is not None:
        payload["gait"] = args.gait
    (args.out / "walk_matrix.json").write_text(json.dumps(payload, indent=1, default=float))
    (args.out / "walk_matrix.md").write_text(markdown(results))
    return payload


if __name__ == "__main__":
    main()
