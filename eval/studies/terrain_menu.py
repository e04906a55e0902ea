"""The terrain menu study: Hexapod-v1's built-in controller (zero action) walking the terrain
kinds at curriculum levels (``terrain_level``, docs/terrain.md), on test seeds no tuning or
training used; the reset cost of a level change; pictures of each kind.

    python -m hexapod_env.eval.studies.terrain_menu [--out docs/results/terrain_menu]
        [--seeds 10] [--kinds slope stairs rough step] [--levels 0.125 0.25 0.5 0.75 1.0]
        [--variants paper improved] [--landing plan|sensed] [--fresh]
    python -m hexapod_env.eval.studies.terrain_menu --sensed-ground [--seeds 10]
    MUJOCO_GL=egl python -m hexapod_env.eval.studies.terrain_menu --pictures docs/images

Each cell (kind, level, variant) walks the default command (tripod, 0.1 m/s forward, 20 s
after a 1 s stand) from ``hexapod_env.eval.protocol.TEST_SEED`` + k, k < ``--seeds``; per
cell, over the seeds:

* ``falls``: episodes that ended on ``info["fell"]``; ``terminated``: ended for another reason
  (a divergence or a rule of physics integrity: glide, contact chatter, joint range);
* ``speed_error``: (mean forward velocity - mean command) / command, heading frame, over the
  steps ``SETTLE_S`` after the walk starts (negative: slow), the mean and the worst seed
  (largest magnitude; an episode that ended early counts the steps it walked);
* ``tilt_deg``: the largest tilt of the torso (its z axis from the vertical) after the walk
  starts, the mean over the seeds and the worst seed;
* ``drift_cm``: the torso's sideways (world y) displacement at the end, the worst seed;
* ``climbed_m``: the ground's height under the torso at the end (how far up the slope or the
  stairs it got), the mean;
* ``walked``: every seed stayed up to the end with |speed error| <= 10 %, drift <= 10 cm and
  tilt <= 5 degrees.

Results go to ``--out``/terrain_menu.json (every seed's numbers, cell by cell: a rerun skips the
cells already there unless ``--fresh``, so an interrupted run resumes) and terrain_menu.md (the
table). The reset cost of a level change (``set_curriculum`` then ``reset``, against ``reset``
at the same level, and the construction) is measured once per run into the JSON's
``reset_cost``. CPU: about 1 s per 21 s episode; the default run (4 kinds x 5 levels x 2
variants x 10 seeds, 400 episodes) took 8 minutes on the shared 2-core machine. After a
controller change, ``--fresh`` reruns it all.

``--landing`` sets the env's ``landing`` for every cell (default: the env's own, by the
terrain: ``"sensed"`` on every kind here); a run records it and resumes only the same.
``--sensed-ground`` runs the ground-sensing cells instead (:data:`SENSED_GROUND_CELLS`: rough
ground with 12 kg and the step, at their default heights, both variants, both landings) into
``--out``/sensed_ground.json and .md.

``--pictures DIR`` renders each kind (flat, rough, step, slope, stairs at level 0.5) with the
robot on it into DIR/terrain_<kind>.png (480 x 320, off-screen: ``MUJOCO_GL=egl``).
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
from hexapod_env.eval.protocol import TEST_SEED
from hexapod_env.landing import LANDINGS
from hexapod_env.terrain import LEVEL_SCALE, terrain_height

__all__ = [
    "SENSED_GROUND_CELLS",
    "cell_summary",
    "main",
    "measure_reset_cost",
    "render_pictures",
    "run_episode",
    "run_sensed_ground",
]

ENV_ID = "Hexapod-v1"
KINDS = ("slope", "stairs", "rough", "step")
LEVELS = (0.125, 0.25, 0.5, 0.75, 1.0)
VARIANTS = ("paper", "improved")
SETTLE_S = 4.0  # s after the walk starts: the ramp to 0.1 m/s (1 s) and a gait cycle
SPEED_TARGET, DRIFT_TARGET_CM, TILT_TARGET_DEG = 0.10, 10.0, 5.0
PICTURE_KINDS = ("flat", "rough", "step", "slope", "stairs")
# s of simulated time of each picture: the robot on the kind's feature
PICTURE_TIME = {"flat": 6.0, "rough": 6.0, "step": 5.0, "slope": 14.0, "stairs": 13.0}
PICTURE_LEVEL = 0.5


def _kwargs(
    kind: str,
    level: float | None,
    variant: str,
    landing: str | None = None,
    payload_kg: float = 0.0,
) -> dict:
    out = {"variant": variant}
    if landing is not None:
        out["landing"] = landing
    if payload_kg:
        out["payload_kg"] = payload_kg
    if kind != "flat":
        out["terrain"] = kind
        if level is not None:
            out["terrain_level"] = level
    return out


def run_episode(
    kind: str,
    level: float | None,
    variant: str,
    seed: int,
    landing: str | None = None,
    payload_kg: float = 0.0,
) -> dict:
    """One episode of the built-in controller on ``kind`` at ``level`` (None: the kind's own
    kwargs' defaults; ``landing``: the env's ``landing`` kwarg, None its default; a payload):
    its numbers."""
    env = gym.make(ENV_ID, **_kwargs(kind, level, variant, landing, payload_kg)).unwrapped
    _, info = env.reset(seed=seed)
    zero = np.zeros(env.action_space.shape, np.float32)
    start = info["body_position"].copy()
    vel, cmd, tilt, times = [], [], [], []
    stand = env.walk.stand_time
    while True:
        _, _, terminated, truncated, info = env.step(zero)
        vel.append(info["body_velocity"][0])
        cmd.append(info["command"][0])
        tilt.append(info["tilt"])
        times.append(info["time"] - stand)
        if terminated or truncated:
            break
    t = np.array(times)
    settled = t > SETTLE_S
    end = info["body_position"]
    command = float(np.mean(np.array(cmd)[settled])) if settled.any() else math.nan
    speed = float(np.mean(np.array(vel)[settled])) if settled.any() else math.nan
    out = {
        "seed": seed,
        "fell": bool(info["fell"]),
        "terminated": bool(terminated and not info["fell"]),
        "flags": sorted(
            k for k in ("diverged", "glide", "contact_chatter", "joint_out_of_range") if info.get(k)
        ),
        "time_s": float(t[-1]),
        "speed_error": (speed - command) / command if command else math.nan,
        "tilt_deg": float(np.max(np.array(tilt)[t > 0])) if (t > 0).any() else math.nan,
        "drift_cm": 100.0 * float(end[1] - start[1]),
        "distance_m": float(end[0] - start[0]),
        "climbed_m": float(terrain_height(env.model, end[0], end[1])),
    }
    env.close()
    return out


def cell_summary(episodes: list[dict]) -> dict:
    """The cell's numbers over its seeds (the module docstring)."""
    speed = np.array([e["speed_error"] for e in episodes])
    tilt = np.array([e["tilt_deg"] for e in episodes])
    drift = np.array([abs(e["drift_cm"]) for e in episodes])
    falls = sum(e["fell"] for e in episodes)
    terminated = sum(e["terminated"] for e in episodes)
    worst_speed = float(speed[np.nanargmax(np.abs(speed))]) if np.isfinite(speed).any() else None
    walked = bool(
        falls == 0
        and terminated == 0
        and np.all(np.abs(speed) <= SPEED_TARGET)
        and np.all(drift <= DRIFT_TARGET_CM)
        and np.all(tilt <= TILT_TARGET_DEG)
    )
    return {
        "seeds": len(episodes),
        "falls": int(falls),
        "terminated": int(terminated),
        "speed_error_mean": float(np.nanmean(speed)),
        "speed_error_worst": worst_speed,
        "tilt_deg_mean": float(np.nanmean(tilt)),
        "tilt_deg_worst": float(np.nanmax(tilt)),
        "drift_cm_worst": float(np.max(drift)),
        "climbed_m_mean": float(np.mean([e["climbed_m"] for e in episodes])),
        "walked": walked,
    }


def measure_reset_cost(repeats: int = 20) -> dict:
    """Seconds per ``reset()`` of Hexapod-v1 on stairs and rough ground: at the same level,
    and after ``set_curriculum`` changed it (the geometry is reshaped in place, no rebuild);
    and the construction (which compiles the model) for comparison."""
    out = {}
    for kind in ("stairs", "rough"):
        t0 = time.perf_counter()
        env = gym.make(ENV_ID, terrain=kind, terrain_level=0.5).unwrapped
        build = time.perf_counter() - t0
        env.reset(seed=TEST_SEED)
        same = changed = 0.0
        for k in range(repeats):  # interleaved: the same level, then a new one
            t0 = time.perf_counter()
            env.reset(seed=TEST_SEED + k)
            t1 = time.perf_counter()
            env.reset(seed=TEST_SEED + k, options={"terrain_level": (k % 4 + 1) / 4})
            same, changed = same + t1 - t0, changed + time.perf_counter() - t1
        same, changed = same / repeats, changed / repeats
        env.close()
        out[kind] = {"construct_s": build, "reset_s": same, "reset_new_level_s": changed}
    return out


def _landing_text(landing: str | None) -> str:
    return "by the terrain (the env's default: sensed)" if landing is None else f"`{landing}`"


def _markdown(results: dict) -> str:
    lines = [
        "# Terrain menu: the built-in controller at curriculum levels",
        "",
        "Hexapod-v1, zero action (the built-in controller), tripod, 0.1 m/s forward, 20 s walk, "
        f"seeds TEST_SEED + 0..{results['seeds'] - 1}, landing "
        f"{_landing_text(results.get('landing'))}. Written by "
        "`python -m hexapod_env.eval.studies.terrain_menu` (module docstring: the metrics). "
        "*walked*: every seed up to the end with |speed error| <= 10 %, drift <= 10 cm, tilt "
        "<= 5 deg.",
        "",
        "| kind | level | setting | variant | falls | ended early | speed error mean / worst "
        "| tilt mean / worst (deg) | drift worst (cm) | climbed (m) | walked |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]

    def order(cell: dict) -> tuple:
        kind = KINDS.index(cell["kind"]) if cell["kind"] in KINDS else len(KINDS)
        return kind, cell["kind"], cell["level"], VARIANTS.index(cell["variant"])

    for cell in sorted(results["cells"].values(), key=order):
        s = cell["summary"]
        name, hardest = LEVEL_SCALE[cell["kind"]]
        value = cell["level"] * hardest
        setting = f"{name} {value:g}" + (" deg" if name == "slope_deg" else " m")
        worst = s["speed_error_worst"]
        lines.append(
            f"| {cell['kind']} | {cell['level']:g} | {setting} | {cell['variant']} | "
            f"{s['falls']} | {s['terminated']} | {100 * s['speed_error_mean']:+.0f} % / "
            f"{100 * worst:+.0f} % | {s['tilt_deg_mean']:.1f} / {s['tilt_deg_worst']:.1f} | "
            f"{s['drift_cm_worst']:.1f} | {s['climbed_m_mean']:.2f} | "
            f"{'yes' if s['walked'] else 'no'} |"
        )
    cost = results.get("reset_cost")
    if cost:
        lines += [
            "",
            "Reset cost (s, one process; the level is reshaped in place, no rebuild):",
            "",
        ]
        lines += ["| kind | construct | reset | reset at a new level |", "|---|---|---|---|"]
        for kind, c in cost.items():
            lines.append(
                f"| {kind} | {c['construct_s']:.3f} | {c['reset_s']:.4f} | "
                f"{c['reset_new_level_s']:.4f} |"
            )
    return "\n".join(lines) + "\n"


def run_study(
    out: Path,
    seeds: int = 10,
    kinds=KINDS,
    levels=LEVELS,
    variants=VARIANTS,
    fresh: bool = False,
    landing: str | None = None,
) -> dict:
    """Run (or resume) the study into ``out``; returns the results. ``landing``: the env's
    ``landing`` kwarg for every cell (None: its default, by the terrain)."""
    out.mkdir(parents=True, exist_ok=True)
    path = out / "terrain_menu.json"
    results = {"seeds": seeds, "landing": landing, "cells": {}}
    if path.exists() and not fresh:
        results = json.loads(path.read_text())
        if results.get("seeds") != seeds:
            raise ValueError(f"{path} has {results.get('seeds')} seeds: pass --fresh to redo it")
        if results.get("landing") != landing:
            raise ValueError(
                f"{path} ran landing={results.get('landing')!r}: pass --fresh to redo it"
            )
    for kind in kinds:
        for level in levels:
            for variant in variants:
                key = f"{kind}/{level:g}/{variant}"
                if key in results["cells"]:
                    continue
                t0 = time.perf_counter()
                episodes = [
                    run_episode(kind, level, variant, TEST_SEED + k, landing) for k in range(seeds)
                ]
                summary = cell_summary(episodes)
                results["cells"][key] = {
                    "kind": kind,
                    "level": level,
                    "variant": variant,
                    "summary": summary,
                    "episodes": episodes,
                }
                path.write_text(json.dumps(results, indent=1) + "\n")  # resumable
                print(
                    f"{key}: falls {summary['falls']}, speed {summary['speed_error_worst']:+.2f}, "
                    f"tilt {summary['tilt_deg_worst']:.1f}, walked {summary['walked']} "
                    f"({time.perf_counter() - t0:.0f} s)",
                    flush=True,
                )
    if "reset_cost" not in results or fresh:
        results["reset_cost"] = measure_reset_cost()
    path.write_text(json.dumps(results, indent=1) + "\n")
    (out / "terrain_menu.md").write_text(_markdown(results))
    return results


# the ground-sensing cells: (name, kind, payload kg), each at the kind's default height
# (roughness 1.5 cm, a step of up to 3 cm), both variants, both landings
SENSED_GROUND_CELLS = (("rough + 12 kg", "rough", 12.0), ("step", "step", 0.0))


def run_sensed_ground(out: Path, seeds: int = 10) -> dict:
    """The ground-sensing cells (:data:`SENSED_GROUND_CELLS`) with ``landing="sensed"`` (the
    env's default there) and ``"plan"`` (the plan's flat ground): ``sensed_ground.json`` and
    ``sensed_ground.md`` in ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    cells = {}
    for name, kind, payload in SENSED_GROUND_CELLS:
        for landing in ("sensed", "plan"):
            for variant in VARIANTS:
                episodes = [
                    run_episode(kind, None, variant, TEST_SEED + k, landing, payload)
                    for k in range(seeds)
                ]
                cells[f"{name}/{landing}/{variant}"] = {
                    "kind": kind,
                    "payload_kg": payload,
                    "landing": landing,
                    "variant": variant,
                    "summary": cell_summary(episodes),
                    "episodes": episodes,
                }
                s = cells[f"{name}/{landing}/{variant}"]["summary"]
                print(f"{name}/{landing}/{variant}: walked {s['walked']}", flush=True)
    results = {"seeds": seeds, "cells": cells}
    (out / "sensed_ground.json").write_text(json.dumps(results, indent=1) + "\n")
    lines = [
        "# Ground it can feel: rough ground with 12 kg, and a step",
        "",
        "Hexapod-v1, zero action, tripod, 0.1 m/s forward, 20 s walk, seeds TEST_SEED + "
        f"0..{seeds - 1}; the kinds' default heights (roughness 1.5 cm, a step of up to 3 cm). "
        "Written by `python -m hexapod_env.eval.studies.terrain_menu --sensed-ground`. "
        "*walked*: every seed up to the end with |speed error| <= 10 %, drift <= 10 cm, tilt "
        "<= 5 deg.",
        "",
        "| cell | landing | variant | falls | speed error mean / worst | tilt mean / worst (deg) "
        "| drift worst (cm) | walked |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for key, cell in cells.items():
        s = cell["summary"]
        lines.append(
            f"| {key.split('/')[0]} | `{cell['landing']}` | {cell['variant']} | {s['falls']} | "
            f"{100 * s['speed_error_mean']:+.0f} % / {100 * s['speed_error_worst']:+.0f} % | "
            f"{s['tilt_deg_mean']:.1f} / {s['tilt_deg_worst']:.1f} | {s['drift_cm_worst']:.1f} | "
            f"{'yes' if s['walked'] else 'no'} |"
        )
    (out / "sensed_ground.md").write_text("\n".join(lines) + "\n")
    return results


def render_pictures(out: Path, width: int = 480, height: int = 320, seed: int = TEST_SEED) -> list:
    """Each kind with the robot on it (``PICTURE_LEVEL``; ``flat`` as is), the built-in
    `paper` controller walking, into ``out``/terrain_<kind>.png (a 256-colour PNG)."""
    from PIL import Image

    out.mkdir(parents=True, exist_ok=True)
    written = []
    for kind in PICTURE_KINDS:
        level = None if kind == "flat" else PICTURE_LEVEL
        env = gym.make(
            ENV_ID,
            render_mode="rgb_array",
            width=width,
            height=height,
            camera_name="perspective",
            **_kwargs(kind, level, "paper"),
        )
        u = env.unwrapped
        env.reset(seed=seed)
        if kind != "flat":  # the floor's mirror would show the legs through the terrain
            floor = u.model.geom("floor").id
            if u.model.geom_matid[floor] >= 0:
                u.model.mat_reflectance[u.model.geom_matid[floor]] = 0.0
        zero = np.zeros(env.action_space.shape, np.float32)
        for _ in range(round(PICTURE_TIME[kind] / u.dt)):
            _, _, terminated, truncated, _ = env.step(zero)
            if terminated or truncated:
                break
        frame = env.render()
        path = out / f"terrain_{kind}.png"
        Image.fromarray(frame).quantize(256).save(path, optimize=True)
        written.append(path)
        env.close()
    return written


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=Path("docs/results/terrain_menu"))
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--kinds", nargs="+", default=list(KINDS), choices=KINDS)
    parser.add_argument("--levels", nargs="+", type=float, default=list(LEVELS))
    parser.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=VARIANTS)
    parser.add_argument("--fresh", action="store_true", help="redo every cell")
    parser.add_argument("--pictures", type=Path, default=None, help="render into this folder")
    parser.add_argument(
        "--landing", choices=LANDINGS, default=None, help="the env's landing (default: its own)"
    )
    parser.add_argument(
        "--sensed-ground",
        action="store_true",
        help="run the ground-sensing cells (rough + 12 kg, step) instead",
    )
    args = parser.parse_args(argv)
    if args.sensed_ground:
        return run_sensed_ground(args.out, args.seeds)
    if args.pictures is not None:
        return {"pictures": [str(p) for p in render_pictures(args.pictures)]}
    if args.seeds < 1:
        parser.error("--seeds must be at least 1")
    if not all(0.0 <= v <= 1.0 for v in args.levels):
        parser.error("--levels must be in [0, 1]")
    return run_study(
        args.out, args.seeds, args.kinds, args.levels, args.variants, args.fresh, args.landing
    )


if __name__ == "__main__":
    main()
