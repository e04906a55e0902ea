"""Push tolerance: the largest single push Hexapod-v1's built-in controller survives.

    python -m hexapod_env.eval.studies.push_tolerance --out docs/results/push_tolerance
        [--seeds 5] [--variants paper improved] [--states walking standing]
        [--directions sideways forward backward] [--steps 8] [--max-force 800]
        [--phase-spread] [--rules on|off]

The built-in controller (``control_mode="gains"``, zero action) of both variants, in each gait
state of :data:`GAIT_STATES` (walking at the default command, 0.1 m/s forward; standing, the
zero command, at which the tripod steps in place; optionally ``stance``, the six-foot stand
before the first step, stretched over the whole window), gets one push on the torso:
``PUSH_DURATION_S`` (0.1 s) of a constant horizontal force at ``PUSH_TIME_S`` (3 s: the stand
ends at 1 s), in a direction of :data:`DIRECTIONS` in the torso's heading frame at the push's
start (its yaw; +x forward, +y left). The robot survives a push if no step of the
``OBSERVE_S`` (5 s) after the push's end terminates the episode. Per seed (test seeds,
``hexapod_env.eval.protocol.TEST_SEED`` + k), the force is bisected over [0, ``--max-force``]
(``--steps`` halvings after checking both ends), which assumes that every push weaker than one
the robot survives is survived too. Reported per variant x state x direction: the median,
smallest and largest survived impulse (force x duration, N s), the first failing impulse,
and what ended the episode at that push: a fall (``info["fell"]``) or a physical-state rule
(``info["joint_out_of_range"]``, ``"contact_chatter"``, ``"glide"``; several flags of one step
are joined with ``+``). A robot that survives ``--max-force`` is reported as at least that
impulse (``censored``).

The env's own pushes (``push_force``, ``push_probability``, ``push_duration``) start at random
times (Poisson) in random directions, so they cannot give one push at a chosen time and
direction. This study applies it itself: it leaves ``push_force`` at 0 (the env then never
writes MuJoCo's ``data.xfrc_applied``) and sets the torso's row of ``xfrc_applied`` between
agent steps (20 ms: the push covers five whole steps, and acts at the torso's centre of mass).

``--phase-spread`` pushes seed k of n k / n of a gait cycle (2 s) after ``PUSH_TIME_S``: at a
fixed time the seeds differ only by the reset's noise and are pushed at the same gait phase.
``--rules off`` runs Hexapod-v1 without its physical-state rules (:data:`RULES_OFF`), so only
a fall ends a trial: what a rule, not a fall, decides shows as the difference.

The episode up to the push does not depend on the push: each (variant, state, seed) is reset
and stepped to the push time once, and every trial continues a ``copy.deepcopy`` of that
state, bit for bit the trial's fresh episode (tested). Writes ``push_tolerance.json`` (the
settings, every trial) and ``push_tolerance.md`` (the table) into ``--out``
(``push_tolerance_phases.*``, ``push_tolerance_rules_off.*`` with those options). CPU: a trial
(5.1 s of simulation) costs about 0.2 s; the default run (2 variants x 3 states x 3 directions x
5 seeds, 10-11 trials each) took 1.5 CPU minutes.
"""

from __future__ import annotations

import argparse
import copy
import dataclasses
import functools
import json
import math
import statistics
import time
from collections import Counter
from pathlib import Path

import gymnasium as gym
import numpy as np

import hexapod_env  # noqa: F401  (registers the envs)
from hexapod_env.cli import check_output_folder, check_seed
from hexapod_env.eval.protocol import RESERVED_SEED, TEST_SEED

__all__ = [
    "DIRECTIONS",
    "END_FLAGS",
    "GAIT_STATES",
    "PushOutcome",
    "PushedEpisode",
    "bisect_tolerance",
    "main",
    "markdown",
    "push_and_observe",
    "run_study",
    "summarise",
]

ENV_ID = "Hexapod-v1"
PUSH_TIME_S = 3.0  # s since reset: 2 s into the walk (the stand lasts 1 s)
PUSH_DURATION_S = 0.1  # s of constant force
OBSERVE_S = 5.0  # s after the push's end in which no step may terminate
MAX_FORCE_N = 800.0  # N: the bisection's upper end (80 N s over 0.1 s; 400 N is survived)
BISECTION_STEPS = 8  # halvings of [0, MAX_FORCE_N]: 3.1 N (0.31 N s) resolution
# s of walking after the 1 s stand: covers PUSH_TIME_S + 0.1 + OBSERVE_S and a cycle (2 s) of
# --phase-spread; the trials stop at the window's end, so the rest costs no stepping
WALK_TIME_S = 10.0
SEEDS = 5

# unit push directions in the torso's heading frame (x forward, y left)
DIRECTIONS: dict[str, tuple[float, float]] = {
    "sideways": (0.0, 1.0),
    "forward": (1.0, 0.0),
    "backward": (-1.0, 0.0),
    "sideways -y": (0.0, -1.0),
}
DEFAULT_DIRECTIONS = ("sideways", "forward", "backward")

# env kwargs of each gait state; "stance" is built per run (its stand covers the window)
GAIT_STATES: dict[str, dict] = {
    "walking": {"forward_speed": 0.1},  # the env's default command
    "standing": {"forward_speed": 0.0, "stand_still": False},  # the tripod steps in place
    "stance": {"forward_speed": 0.0},  # on six feet: stand_time past the window
}
DEFAULT_STATES = ("walking", "standing", "stance")

# the info flags a terminating step can carry, the physical-state rules before the fall
END_FLAGS = ("diverged", "joint_out_of_range", "contact_chatter", "glide", "fell")
# ``--rules off``: Hexapod-v1 without its physical-state rules (only a fall or a divergence
# ends an episode), to see how much of the tolerance a rule, not a fall, decides
RULES_OFF = {"joint_range_tolerance": None, "max_impact_rate": None, "max_glide": None}


@dataclasses.dataclass(frozen=True)
class PushOutcome:
    """One trial: a push of ``force_n`` N and what followed.

    Attributes:
        force_n: the push's force, N (impulse = force_n x the push's duration).
        survived: no step terminated within the window after the push.
        end: what ended the episode (the flags of :data:`END_FLAGS` set on the terminating
            step, joined with ``+``; ``"terminated"`` if none is); None if it survived.
        end_after_push_s: s from the push's start to the end of the terminating step.
        peak_tilt_deg: the torso's largest tilt over the push and the window (to the end).
    """

    force_n: float
    survived: bool
    end: str | None
    end_after_push_s: float | None
    peak_tilt_deg: float


def _heading_rotation(yaw: float) -> np.ndarray:
    """R (2, 2): the heading frame's (x, y) to world (x, y), a rotation by ``yaw`` about z."""
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s], [s, c]])


def push_and_observe(
    env, force_world_xy: np.ndarray, push_steps: int, observe_steps: int
) -> PushOutcome:
    """Push ``env`` (an unwrapped Hexapod env, mid-episode) on its torso with the world
    horizontal force ``force_world_xy`` (2,) N for ``push_steps`` agent steps, then step on for
    ``observe_steps``; zero action throughout. ``data.xfrc_applied`` is set between steps (the
    env leaves it alone while its own ``push_force`` is 0) and cleared after the push."""
    if env.scenario.push_force != 0:
        raise ValueError("the env's own random pushes (push_force > 0) would overwrite the push")
    torso = env.model.body("torso").id
    xfrc = env.data.xfrc_applied
    action = np.zeros(env.action_space.shape)
    start = env.sim.tick * env.sim.dt
    force = float(np.hypot(*force_world_xy))
    peak_tilt = 0.0
    for k in range(push_steps + observe_steps):
        xfrc[torso] = 0.0
        if k < push_steps:
            xfrc[torso, :2] = force_world_xy
        _, _, terminated, truncated, info = env.step(action)
        peak_tilt = max(peak_tilt, float(info["tilt"]))
        if terminated:
            xfrc[torso] = 0.0
            flags = [name for name in END_FLAGS if info.get(name, False)]
            return PushOutcome(
                force, False, "+".join(flags) or "terminated", info["time"] - start, peak_tilt
            )
        if truncated:
            raise ValueError(
                f"the episode ended (truncated) {info['time'] - start:.2f} s after the push, "
                "inside the window: lengthen walk_time"
            )
    xfrc[torso] = 0.0
    return PushOutcome(force, True, None, None, peak_tilt)


class PushedEpisode:
    """One (variant, gait state, seed) episode stepped to the push time, pushed many times.

    Args:
        variant: ``"paper"`` or ``"improved"``.
        state: a key of :data:`GAIT_STATES`.
        seed: the reset seed.
        push_time: s since reset at which the push starts (a whole number of agent steps).
        push_duration: s the push lasts (rounded to whole agent steps, at least one).
        observe: s after the push's end in which no step may terminate.
        walk_time: s of walking after the stand (``"stance"``: the stand covers the window).
        phase: the push is delayed by this fraction of the gait cycle (rounded to whole agent
            steps; ``"stance"`` has no cycle and ignores it).
        rules: False: the physical-state rules off (:data:`RULES_OFF`).

    Raises ``ValueError`` if the episode is too short for the window or ends before the push.
    """

    def __init__(
        self,
        variant: str,
        state: str,
        seed: int,
        *,
        push_time: float = PUSH_TIME_S,
        push_duration: float = PUSH_DURATION_S,
        observe: float = OBSERVE_S,
        walk_time: float = WALK_TIME_S,
        phase: float = 0.0,
        rules: bool = True,
    ):
        kwargs = {"variant": variant, "walk_time": walk_time, **GAIT_STATES[state]}
        if not rules:
            kwargs.update(RULES_OFF)
        window_end = push_time + push_duration + observe
        if state == "stance":  # six feet down until after the window, then a short walk
            kwargs.update(stand_time=min(window_end + 0.5, 10.0), walk_time=1.0)
        env = gym.make(ENV_ID, **kwargs).unwrapped
        if state != "stance":
            push_time += phase * env.walk.cycle
            window_end += phase * env.walk.cycle
        length = env.walk.stand_time + env.walk_time
        if length < window_end - 1e-9:
            raise ValueError(
                f"the episode lasts {length:g} s, the push and its window end at {window_end:g} "
                "s: lengthen walk_time"
            )
        self.dt = env.dt
        self.push_steps = max(1, round(push_duration / env.dt))
        self.observe_steps = math.ceil(observe / env.dt - 1e-9)
        self.push_duration = self.push_steps * env.dt
        self.command = [float(env.walk.forward_speed), float(env.walk.lateral_speed)]
        self.command.append(float(env.walk.yaw_rate))
        self.stand_time = float(env.walk.stand_time)
        self.push_time = round(push_time / env.dt) * env.dt
        _, info = env.reset(seed=seed)
        action = np.zeros(env.action_space.shape)
        for _ in range(round(push_time / env.dt)):
            _, _, terminated, truncated, info = env.step(action)
            if terminated or truncated:
                raise ValueError(f"{variant} {state} seed {seed} ended before the push")
        self.yaw = float(info["yaw"])
        self._snapshot = env
        self._zero: PushOutcome | None = None

    def trial(self, force_n: float, direction: tuple[float, float]) -> PushOutcome:
        """A push of ``force_n`` N along ``direction`` (heading frame, unit) from the
        snapshot; the unpushed trial is run once and reused for every direction."""
        if force_n == 0.0 and self._zero is not None:
            return self._zero
        env = copy.deepcopy(self._snapshot)
        force_xy = force_n * (_heading_rotation(self.yaw) @ np.asarray(direction, dtype=float))
        outcome = push_and_observe(env, force_xy, self.push_steps, self.observe_steps)
        env.close()
        if force_n == 0.0:
            self._zero = outcome
        return outcome


def bisect_tolerance(
    episode: PushedEpisode,
    direction: tuple[float, float],
    max_force: float = MAX_FORCE_N,
    steps: int = BISECTION_STEPS,
) -> dict:
    """The largest survived force of ``episode`` along ``direction``: both ends of
    [0, ``max_force``] checked, then ``steps`` halvings. Returns the seed's row: survived and
    first failing force (N) and impulse (N s), what ended the failing trial, every trial."""
    trials = [episode.trial(0.0, direction)]
    row: dict = {"unpushed_survives": trials[0].survived, "censored": False}
    if not trials[0].survived:  # nothing to bisect: the unpushed episode ends
        lo, hi, failing = None, 0.0, trials[0]
    else:
        trials.append(episode.trial(max_force, direction))
        if trials[-1].survived:
            lo, hi, failing = max_force, None, None
            row["censored"] = True
        else:
            lo, hi, failing = 0.0, max_force, trials[-1]
            for _ in range(steps):
                mid = 0.5 * (lo + hi)
                outcome = episode.trial(mid, direction)
                trials.append(outcome)
                if outcome.survived:
                    lo = mid
                else:
                    hi, failing = mid, outcome
    duration = episode.push_duration
    row.update(
        survived_force_n=lo,
        survived_impulse_ns=None if lo is None else lo * duration,
        failed_force_n=hi,
        failed_impulse_ns=None if hi is None else hi * duration,
        end=None if failing is None else failing.end,
        end_after_push_s=None if failing is None else failing.end_after_push_s,
        trials=[dataclasses.asdict(t) for t in trials],
    )
    return row


def summarise(rows: list[dict]) -> dict:
    """A cell's numbers over its seeds: the survived impulse's median, min and max (N s; an
    unpushed failure counts as 0, a censored seed at the upper end), the first failing
    impulse's median, the ends' counts, the median time from the push to the end."""
    survived = [r["survived_impulse_ns"] or 0.0 for r in rows]
    failed = [r["failed_impulse_ns"] for r in rows if r["failed_impulse_ns"] is not None]
    times = [r["end_after_push_s"] for r in rows if r["end_after_push_s"] is not None]
    return {
        "seeds": len(rows),
        "median_impulse_ns": statistics.median(survived),
        "min_impulse_ns": min(survived),
        "max_impulse_ns": max(survived),
        "median_failed_impulse_ns": statistics.median(failed) if failed else None,
        "ends": dict(Counter(r["end"] for r in rows if r["end"] is not None)),
        "median_end_after_push_s": statistics.median(times) if times else None,
        "censored": sum(r["censored"] for r in rows),
        "unpushed_failures": sum(not r["unpushed_survives"] for r in rows),
    }


def run_study(
    *,
    variants=("paper", "improved"),
    states=DEFAULT_STATES,
    directions=DEFAULT_DIRECTIONS,
    seeds: int = SEEDS,
    first_seed: int = TEST_SEED,
    steps: int = BISECTION_STEPS,
    max_force: float = MAX_FORCE_N,
    push_time: float = PUSH_TIME_S,
    push_duration: float = PUSH_DURATION_S,
    observe: float = OBSERVE_S,
    walk_time: float = WALK_TIME_S,
    phase_spread: bool = False,
    rules: bool = True,
    log=None,
) -> dict:
    """Every (variant, state, direction) cell on ``seeds`` seeds from ``first_seed``; the
    payload written to ``push_tolerance.json``; ``log`` (default: print, flushed) gets a line
    per cell. ``phase_spread``: seed k of n pushes k / n of a gait cycle after ``push_time``,
    so the seeds sample the gait's phase (at a fixed time they differ only by the reset's
    noise); ``rules``: False, the physical-state rules off."""
    log = log or functools.partial(print, flush=True)
    seed_list = [first_seed + k for k in range(seeds)]
    cpu0, wall0 = time.process_time(), time.perf_counter()
    cells, commands, durations = [], {}, set()
    for variant in variants:
        for state in states:
            rows: dict[str, list[dict]] = {d: [] for d in directions}
            for k, seed in enumerate(seed_list):
                episode = PushedEpisode(
                    variant,
                    state,
                    seed,
                    push_time=push_time,
                    push_duration=push_duration,
                    observe=observe,
                    walk_time=walk_time,
                    phase=k / seeds if phase_spread else 0.0,
                    rules=rules,
                )
                commands[state] = episode.command
                durations.add(episode.push_duration)
                for name in directions:
                    row = bisect_tolerance(episode, DIRECTIONS[name], max_force, steps)
                    rows[name].append({"seed": seed, "push_time_s": episode.push_time, **row})
            for name in directions:
                summary = summarise(rows[name])
                cells.append(
                    {"variant": variant, "state": state, "direction": name, **summary}
                    | {"per_seed": rows[name]}
                )
                log(
                    f"{variant:9s} {state:9s} {name:12s} median "
                    f"{summary['median_impulse_ns']:.2f} N s, min "
                    f"{summary['min_impulse_ns']:.2f} N s, ends {summary['ends']} "
                    f"(cpu {time.process_time() - cpu0:.0f} s)"
                )
    return {
        "env_id": ENV_ID,
        "controller": "built-in (control_mode gains, zero action)",
        "seeds": seed_list,
        "settings": {
            "push_time_s": push_time,
            "push_duration_s": sorted(durations)[0] if durations else push_duration,
            "observe_s": observe,
            "walk_time_s": walk_time,
            "max_force_n": max_force,
            "phase_spread": phase_spread,
            "physical_state_rules": rules,
            "bisection_steps": steps,
            "push_frame": "torso heading (yaw at the push's start): x forward, y left",
            "push_applied_by": "the study, through data.xfrc_applied on the torso between "
            "agent steps (the env's push_force stays 0)",
            "directions": {d: DIRECTIONS[d] for d in directions},
            "states": {s: {**GAIT_STATES[s], "command": commands.get(s)} for s in states},
        },
        "cells": cells,
        "cpu_s": time.process_time() - cpu0,
        "wall_s": time.perf_counter() - wall0,
    }


def _ns(x: float | None, censored: bool = False) -> str:
    if x is None:
        return "-"
    return f">= {x:.1f}" if censored else f"{x:.1f}"


def markdown(payload: dict) -> str:
    """The README's table of ``payload`` (:func:`run_study`)."""
    s = payload["settings"]
    lines = [
        f"{payload['env_id']}, built-in controller; one push of {s['push_duration_s']:g} s on "
        f"the torso at t = {s['push_time_s']:g} s, survived if no termination within "
        f"{s['observe_s']:g} s after it; force bisected over [0, {s['max_force_n']:g}] N "
        f"({s['bisection_steps']} halvings: "
        f"{s['max_force_n'] * s['push_duration_s'] / 2 ** s['bisection_steps']:.2f} N s); "
        f"test seeds {payload['seeds'][0]}-{payload['seeds'][-1]}"
        + (", seed k of n pushed k / n of a gait cycle later" if s["phase_spread"] else "")
        + ("" if s["physical_state_rules"] else ", the physical-state rules off")
        + ".",
        "",
        "| variant | gait state | push | seeds | survived impulse median (N s) | min | max | "
        "first failing, median (N s) | what ends the episode above it | end after push (s) |",
        "|" + " --- |" * 10,
    ]
    for c in payload["cells"]:
        censored = c["censored"] == c["seeds"]
        ends = ", ".join(f"{k} {v}" for k, v in sorted(c["ends"].items())) or "-"
        if c["censored"]:
            ends += f" ({c['censored']} survive {s['max_force_n']:g} N)"
        if c["unpushed_failures"]:
            ends += f" ({c['unpushed_failures']} end unpushed)"
        end_t = c["median_end_after_push_s"]
        lines.append(
            f"| {c['variant']} | {c['state']} | {c['direction']} | {c['seeds']} | "
            f"{_ns(c['median_impulse_ns'], censored)} | {_ns(c['min_impulse_ns'])} | "
            f"{_ns(c['max_impulse_ns'])} | {_ns(c['median_failed_impulse_ns'])} | {ends} | "
            f"{'-' if end_t is None else f'{end_t:.2f}'} |"
        )
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, required=True, help="folder for the JSON and table")
    parser.add_argument("--seeds", type=int, default=SEEDS, help="test seeds per cell")
    parser.add_argument("--seed", type=int, default=TEST_SEED, help="the first seed")
    parser.add_argument("--variants", nargs="+", default=["paper", "improved"])
    parser.add_argument(
        "--states", nargs="+", default=list(DEFAULT_STATES), choices=list(GAIT_STATES)
    )
    parser.add_argument(
        "--directions", nargs="+", default=list(DEFAULT_DIRECTIONS), choices=list(DIRECTIONS)
    )
    parser.add_argument("--steps", type=int, default=BISECTION_STEPS, help="bisection halvings")
    parser.add_argument("--max-force", type=float, default=MAX_FORCE_N, help="N, upper end")
    parser.add_argument("--push-time", type=float, default=PUSH_TIME_S, help="s since reset")
    parser.add_argument("--observe", type=float, default=OBSERVE_S, help="s after the push")
    parser.add_argument("--walk-time", type=float, default=WALK_TIME_S, help="s of walking")
    parser.add_argument(
        "--phase-spread",
        action="store_true",
        help="seed k of n pushes k / n of a gait cycle later (files *_phases.*)",
    )
    parser.add_argument(
        "--rules",
        choices=("on", "off"),
        default="on",
        help="the physical-state rules (files *_rules_off.* when off)",
    )
    args = parser.parse_args(argv)
    if not 1 <= args.seeds <= 1000:
        parser.error("--seeds must be in [1, 1000]")
    check_seed(parser, "--seed", args.seed, args.seeds)
    if args.seed + args.seeds > RESERVED_SEED:
        parser.error(f"--seed: seeds from {RESERVED_SEED} are reserved for independent checks")
    if not 0 <= args.steps <= 20:
        parser.error("--steps must be in [0, 20]")
    if not 0 < args.max_force <= 1e5:
        parser.error("--max-force must be in (0, 1e5] N")
    if not 0 < args.observe <= 30 or not 0 < args.push_time <= 20:
        parser.error("--observe must be in (0, 30] s and --push-time in (0, 20] s")
    for variant in args.variants:
        if variant not in ("paper", "improved"):
            parser.error(f"--variants: {variant!r} is not one of paper, improved")
    check_output_folder(parser, "--out", args.out)
    try:
        payload = run_study(
            variants=args.variants,
            states=args.states,
            directions=args.directions,
            seeds=args.seeds,
            first_seed=args.seed,
            steps=args.steps,
            max_force=args.max_force,
            push_time=args.push_time,
            observe=args.observe,
            walk_time=args.walk_time,
            phase_spread=args.phase_spread,
            rules=args.rules == "on",
        )
    except ValueError as exc:
        parser.error(str(exc))
    stem = "push_tolerance" + ("_phases" if args.phase_spread else "")
    stem += "_rules_off" if args.rules == "off" else ""
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / f"{stem}.json").write_text(json.dumps(payload, indent=1))
    (args.out / f"{stem}.md").write_text(markdown(payload))
    return payload


if __name__ == "__main__":
    main()
