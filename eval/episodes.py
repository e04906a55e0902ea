"""One seeded episode of one policy: run it (:func:`run_episode`, the 1 kHz ticks and one row
per agent step and leg), and its metrics (:func:`episode_metrics`: tracking per axis and phase,
energy, switches, return, contact quality; a walking robot's body and legs)."""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from hexapod_env import layout
from hexapod_env.baselines.policies import ConstantActionPolicy, PaperHybridPolicy
from hexapod_env.eval.contact_metrics import contact_metrics, gait_contact_metrics
from hexapod_env.eval.metrics import (  # aggregate_metrics: re-exported, it lived here
    body_metrics,
    calibration_floor,
    calibration_metrics,
    leg_metrics,
    tracking_metrics,
)
from hexapod_env.fixed_episode import fast_path_enabled, not_covered, run_fixed_episode

__all__ = ["BODY_SAMPLES", "EpisodeRecord", "episode_metrics", "fixed_action", "run_episode"]

# per-step body samples a walking robot's info carries: record key -> info key
BODY_SAMPLES = {
    "time": "time",
    "position": "body_position",
    "yaw": "yaw",
    "roll": "roll",
    "pitch": "pitch",
    "tilt": "tilt",
    "command": "command",
    "velocity": "body_velocity",
    "contact": "contact",
    "fell": "fell",
}


@dataclass
class EpisodeRecord:
    """One episode of one policy: per-tick arrays (ticks, n_legs, ...), per-step rows; for a
    walking robot ``body``: per-step samples (the first at reset) of :data:`BODY_SAMPLES`, and
    ``walk_start`` (s), ``nominal_height`` (m), ``leg_names``."""

    seed: int
    ticks: dict[str, np.ndarray]
    rows: list[dict] = field(default_factory=list)
    body: dict[str, np.ndarray] = field(default_factory=dict)
    walk_start: float = 0.0
    nominal_height: float = float("nan")
    gait_period: float = float("nan")
    leg_names: tuple[str, ...] = ()
    episode_return: float = 0.0
    steps: int = 0
    env_seconds: float = 0.0
    policy_seconds: float = 0.0
    diverged: bool = False
    reward_terms: dict[str, float] = field(default_factory=dict)
    # (ticks, n_legs) m, where a link-length error is drawn: |p_ref - FK_plant(q_ref)| per tick
    calibration_floor: np.ndarray | None = None


def run_episode(
    env,
    policy,
    seed: int,
    max_steps: int | None = None,
    fast: bool | None = None,
    rows: bool = True,
) -> EpisodeRecord:
    """Run one seeded episode; collect the 1 kHz ticks and one row per agent step and leg
    (``rows=False``: no rows, for callers that only need :func:`episode_metrics`).

    A fixed controller (:func:`fixed_action`: ``tuned:``,
    ``constant:``, the built-in controller) runs the whole episode in one compiled call
    (:func:`hexapod_env.fixed_episode.run_fixed_episode`), bitwise the stepped episode; any
    other policy, or an env that call does not cover, is stepped. ``fast=False`` always steps
    (None: :func:`hexapod_env.fixed_episode.fast_path_enabled`)."""
    u = env.unwrapped
    built_on = getattr(policy, "_envs", None)
    if built_on and not any(e is u for e in built_on):
        raise ValueError(
            f"{type(policy).__name__} was built on another env and reads that env's internals; "
            "build the policy on the env it runs in"
        )
    if fast is None:
        fast = fast_path_enabled()
    if fast and not_covered(env) is None:
        t0 = time.perf_counter()
        action = fixed_action(policy, env)
        t1 = time.perf_counter()
        if action is not None:
            episode = run_fixed_episode(env, action, seed, max_steps)
            record = _new_record(u, seed, episode.reset_info)
            record.policy_seconds = t1 - t0
            record.env_seconds = time.perf_counter() - t1
            for reward, info in zip(episode.rewards.tolist(), episode.infos, strict=True):
                _add_step(record, u, reward, info, rows)
            record.ticks = episode.ticks
            record.body = {k: np.array(v) for k, v in record.body.items()}
            record.calibration_floor = _calibration_floor(u, record.ticks)
            return record
    obs, info = env.reset(seed=seed)
    ticks: dict[str, list] = {}
    record = _new_record(u, seed, info)
    start_flag = np.array([True])
    while True:
        t0 = time.perf_counter()
        action, _ = policy.predict(obs, episode_start=start_flag, deterministic=True)
        t1 = time.perf_counter()
        start_flag = np.array([False])
        obs, reward, terminated, truncated, info = env.step(action)
        t2 = time.perf_counter()
        record.policy_seconds += t1 - t0
        record.env_seconds += t2 - t1
        for key, value in u.last_step_ticks().items():
            ticks.setdefault(key, []).append(value)
        _add_step(record, u, reward, info, rows)
        if terminated or truncated or (max_steps is not None and record.steps >= max_steps):
            break
    record.ticks = {k: np.concatenate(v) for k, v in ticks.items()}
    record.body = {k: np.array(v) for k, v in record.body.items()}
    record.calibration_floor = _calibration_floor(u, record.ticks)
    return record


def _calibration_floor(u, ticks: dict) -> np.ndarray | None:
    """Where the episode drew a link-length error: the floor of each tick run (ticks, n_legs),
    m, from the episode's reference table (its joint reference came from the controller's
    lengths) and the plant's lengths (:func:`hexapod_env.eval.metrics.calibration_floor`)."""
    if not getattr(u.scenario.realism, "length_error", 0.0) > 0.0 or "time" not in ticks:
        return None
    sim = u.sim
    index = np.minimum(np.rint(ticks["time"] / sim.dt).astype(int), sim.n_ticks - 1)
    rows = sim.table[index]
    return calibration_floor(
        rows[..., layout.R_Q : layout.R_Q + 3],
        rows[..., layout.R_POS : layout.R_POS + 3],
        sim.params,
    )


def fixed_action(policy, env) -> np.ndarray | None:
    """The action ``policy`` takes at every step of ``env`` if it is a fixed controller
    (:class:`~hexapod_env.baselines.policies.ConstantActionPolicy`, the ``tuned:`` and
    ``constant:`` specs; :class:`~hexapod_env.baselines.policies.PaperHybridPolicy` in
    ``gains`` / ``residual``, the built-in controller), as its ``predict`` returns it; None
    for any other policy."""
    u = getattr(env, "unwrapped", env)
    kind = type(policy)
    if kind is PaperHybridPolicy and getattr(u, "control_mode", None) in ("gains", "residual"):
        pass
    elif kind is not ConstantActionPolicy:
        return None
    probe = np.zeros(env.observation_space.shape, dtype=np.float32)  # the action ignores it
    action, _ = policy.predict(probe, episode_start=np.array([True]), deterministic=True)
    return action


def _new_record(u, seed: int, reset_info: dict) -> EpisodeRecord:
    """The record of an episode just reset (a walking robot's first body sample: the reset's);
    ``body`` holds lists until the episode ends."""
    record = EpisodeRecord(seed=seed, ticks={}, leg_names=_leg_names(u))
    if "body_position" in reset_info:
        record.body = {key: [] for key in BODY_SAMPLES}
        record.walk_start = float(getattr(getattr(u, "walk", None), "stand_time", 0.0))
        record.nominal_height = float(u.nominal_height)
        record.gait_period = float(u.walk.cycle)
        _add_body_sample(record.body, reset_info)
    return record


def _add_step(record: EpisodeRecord, u, reward: float, info: dict, rows: bool) -> None:
    """One agent step into the record: return, reward terms, rows, body sample, divergence."""
    record.episode_return += float(reward)
    record.steps += 1
    for key, value in info.items():
        if key.startswith("reward_"):
            record.reward_terms[key] = record.reward_terms.get(key, 0.0) + float(value)
    if rows:
        record.rows.extend(_rows(u, info, reward, record.steps))
    if record.body:
        _add_body_sample(record.body, info)
    record.diverged = record.diverged or bool(info.get("diverged", False))


def _leg_names(env) -> tuple[str, ...]:
    """The legs' names (their prefixes without the trailing ``_``; ``leg<i>`` if unnamed)."""
    u = env.unwrapped
    names = [getattr(leg, "prefix", "").rstrip("_") for leg in u.sim.legs]
    return tuple(name or f"leg{i}" for i, name in enumerate(names))


def _add_body_sample(body: dict[str, list], info: dict) -> None:
    for key, info_key in BODY_SAMPLES.items():
        body[key].append(np.array(info[info_key], dtype=bool if key == "fell" else float))


def _rows(env, info: dict, reward: float, step: int) -> list[dict]:
    n = env.n_legs
    err = np.atleast_2d(info["foot_error"])
    foot = np.atleast_2d(info["foot_position"])
    ref = np.atleast_2d(info["foot_reference"])
    masses = np.atleast_2d(info["dsmt_masses"])
    out = []
    for leg in range(n):

        def pick(key, leg=leg):
            return np.atleast_1d(info[key])[leg]

        out.append(
            {
                "step": step,
                "time": info["time"],
                "leg": leg,
                "phase": int(pick("phase")),
                "ref_x": ref[leg, 0],
                "ref_y": ref[leg, 1],
                "ref_z": ref[leg, 2],
                "foot_x": foot[leg, 0],
                "foot_y": foot[leg, 1],
                "foot_z": foot[leg, 2],
                "err_x": err[leg, 0],
                "err_y": err[leg, 1],
                "err_z": err[leg, 2],
                "active_law": float(pick("active_law")),
                "decided_law": int(pick("decided_law")),
                "m_D": masses[leg, 0],
                "m_C": masses[leg, 1],
                "m_DuC": masses[leg, 2],
                "m_DnC": masses[leg, 3],
                "contact": int(pick("contact")),
                "switches": int(pick("switches")),
                "reward": reward,
                **{k: v for k, v in info.items() if k.startswith("reward_")},
                **_body_columns(info, leg),
            }
        )
    return out


def _body_columns(info: dict, leg: int) -> dict:
    """A walking robot's body columns of ``steps.csv`` (none for a leg): torso position (world,
    m), tilt, roll, pitch, yaw (deg), body velocity and the mean command over the step (body
    frame: vx, vy m/s, wz rad/s), the fall flag, the leg's posture shift (m) and planned load
    (N)."""
    if "body_position" not in info:
        return {}
    pos, vel, cmd = info["body_position"], info["body_velocity"], info["command"]
    return {
        "body_x": pos[0],
        "body_y": pos[1],
        "body_z": pos[2],
        "tilt_deg": info["tilt"],
        "roll_deg": float(np.degrees(info["roll"])),
        "pitch_deg": float(np.degrees(info["pitch"])),
        "yaw_deg": float(np.degrees(info["yaw"])),
        "body_vx": vel[0],
        "body_vy": vel[1],
        "body_wz": vel[2],
        "cmd_vx": cmd[0],
        "cmd_vy": cmd[1],
        "cmd_wz": cmd[2],
        "fell": int(info["fell"]),
        "posture_shift": float(np.atleast_1d(info["posture_shift"])[leg]),
        "planned_load": float(np.atleast_1d(info["planned_load"])[leg]),
    }


def episode_metrics(record: EpisodeRecord, dt: float) -> dict:
    """Tracking metrics over all legs' ticks of one episode (legs pooled)."""
    t = record.ticks
    n_legs = t["foot"].shape[1]
    flat = {k: v.reshape(-1, *v.shape[2:]) if v.ndim > 1 else v for k, v in t.items()}
    legs = [slice(i, None, n_legs) for i in range(n_legs)]
    per_leg = [
        tracking_metrics(
            flat["reference"][s],
            flat["foot"][s],
            flat["phase"][s],
            flat["dynamic"][s],
            dt,
            power=flat["power"][s],
            torque=flat["torque"][s],
        )
        for s in legs
    ]
    pooled = tracking_metrics(
        flat["reference"], flat["foot"], flat["phase"], flat["dynamic"], dt, power=flat["power"]
    )
    pooled["switches"] = int(sum(m["switches"] for m in per_leg))
    pooled["energy_J"] = float(sum(m["energy_J"] for m in per_leg))
    pooled["return"] = record.episode_return
    pooled.update(record.reward_terms)  # each reward_* term summed over the episode
    pooled["steps"] = record.steps
    pooled["diverged"] = record.diverged
    floor = record.calibration_floor
    if floor is not None:
        pooled.update(calibration_metrics(floor, pooled["error_3d_mean_mm"]))
    if record.body:
        b = record.body
        pooled["body"] = body_metrics(
            b["time"],
            b["position"],
            b["yaw"],
            b["tilt"],
            b["command"],
            b["fell"],
            record.nominal_height,
            record.walk_start,
        )
    # records without the contact columns (built by hand, or by an env without them): no
    # contact section
    contact_of = _contact_quality(record, dt) if "contact_force" in t else None
    if n_legs == 1 and contact_of is not None:
        pooled["contact"] = contact_of(0)
    if n_legs > 1:
        names = record.leg_names or tuple(f"leg{i}" for i in range(n_legs))
        contact = record.body.get("contact")
        pooled["legs"] = {
            names[i]: {
                **leg_metrics(
                    flat["reference"][s],
                    flat["foot"][s],
                    flat["phase"][s],
                    flat["dynamic"][s],
                    dt,
                    power=flat["power"][s],
                    contact=None if contact is None else contact[1:, i],
                ),
                **({} if contact_of is None else {"contact": contact_of(i)}),
            }
            for i, s in enumerate(legs)
        }
        if floor is not None:
            for i, leg in enumerate(pooled["legs"].values()):
                leg.update(calibration_metrics(floor[:, i], leg["error_3d_mean_mm"]))
    return pooled


def _contact_quality(record: EpisodeRecord, dt: float):
    """leg index -> that foot's contact quality (:mod:`hexapod_env.eval.contact_metrics`) from
    the true contact force; a walking robot's leg adds its touchdowns per cycle and duty factor."""
    t = record.ticks

    def of(leg: int) -> dict:
        out = contact_metrics(
            t["phase"][:, leg],
            t["contact_force"][:, leg],
            t["ground"][:, leg, :2],
            dt,
            t["intended_load"][:, leg],
        )
        if record.body:
            walking = t["time"] >= record.walk_start
            out.update(
                gait_contact_metrics(t["contact_force"][:, leg], walking, dt, record.gait_period)
            )
        return out

    return of
