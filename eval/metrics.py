"""Metrics of a run: foot error per axis and per phase, switches, time per law, energy; for a
walking robot also the body's walk (distance, speed against the command, height, tilt, drift,
falls) and per-leg tracking.

Pure numpy on per-tick (or per-step) arrays, so the evaluation, the reproduction of the paper,
the training callbacks and the tests compute the same numbers the same way.
"""

from __future__ import annotations

import numpy as np

from hexapod_env.reference import Phase

__all__ = [
    "AXES",
    "BODY_METRICS",
    "LEG_PHASES",
    "PHASE_NAMES",
    "aggregate_body_metrics",
    "aggregate_leg_metrics",
    "body_metrics",
    "flatten_metrics",
    "jsonable",
    "leg_metrics",
    "tracking_metrics",
]

# summary entries that are not metrics (text, per-episode lists, timing of this machine)
_NOT_METRICS = frozenset(
    {
        "control_mode",
        "env_kwargs",
        "per_episode",
        "env_us_per_tick",
        "policy_us_per_step",
        "builtin_controller_us_per_leg_tick",
    }
)

AXES = ("x", "y", "z")
PHASE_NAMES = {Phase.HOMING: "homing", Phase.SWING: "swing", Phase.SUPPORT: "support"}


def _axis_stats(err_m: np.ndarray) -> dict[str, dict[str, float]]:
    if err_m.shape[0] == 0:
        return {a: {"mean_mm": float("nan"), "max_mm": float("nan")} for a in AXES}
    abs_mm = np.abs(err_m) * 1000.0
    return {
        a: {"mean_mm": float(abs_mm[:, i].mean()), "max_mm": float(abs_mm[:, i].max())}
        for i, a in enumerate(AXES)
    }


def tracking_metrics(
    reference: np.ndarray,
    foot: np.ndarray,
    phase: np.ndarray,
    law: np.ndarray,
    dt: float,
    power: np.ndarray | None = None,
    torque: np.ndarray | None = None,
) -> dict:
    """Metrics of one leg's run, arrays over ticks.

    Args:
        reference, foot: foot reference and actual foot position (n, 3), m, paper frame.
        phase: ground-truth phase per tick (:class:`~hexapod_env.reference.Phase`), (n,).
        law: applied dynamic-law weight (or law index) per tick, (n,): > 0.5 counts as dynamic.
        dt: tick length, s.
        power: optional mechanical power sum(tau q') per tick, W.
        torque: optional torques (n, 3), N m.

    Returns a dict with per-axis ``{"mean_mm", "max_mm"}`` under "x", "y", "z" (mean and max of
    |reference - foot| over the run), the same per phase under "phases", the 3-D error
    ("error_3d_mean_mm", "error_3d_max_mm"), "switches" (changes of the applied law),
    "time_kinematic_s", "time_dynamic_s", their shares of the run ("time_dynamic_fraction",
    "time_kinematic_fraction"), and "energy_J" (integral of |power|) and
    "torque_rms_Nm" when given.
    """
    err = np.asarray(reference, float) - np.asarray(foot, float)
    phase = np.asarray(phase)
    dynamic = np.nan_to_num(np.asarray(law, float), nan=0.0) > 0.5
    out: dict = _axis_stats(err)
    norm_mm = np.linalg.norm(err, axis=1) * 1000.0
    out["error_3d_mean_mm"] = float(norm_mm.mean()) if len(norm_mm) else float("nan")
    out["error_3d_max_mm"] = float(norm_mm.max()) if len(norm_mm) else float("nan")
    out["phases"] = {
        name: _axis_stats(err[phase == value]) | {"time_s": float(np.sum(phase == value) * dt)}
        for value, name in PHASE_NAMES.items()
    }
    out["switches"] = int(np.sum(dynamic[1:] != dynamic[:-1]))
    out["time_dynamic_s"] = float(dynamic.sum() * dt)
    out["time_kinematic_s"] = float((~dynamic).sum() * dt)
    out["time_dynamic_fraction"] = float(dynamic.mean()) if len(dynamic) else float("nan")
    out["time_kinematic_fraction"] = 1.0 - out["time_dynamic_fraction"]
    if power is not None:
        out["energy_J"] = float(np.sum(np.abs(power)) * dt)
    if torque is not None:
        out["torque_rms_Nm"] = float(np.sqrt(np.mean(np.square(torque)))) if len(torque) else 0.0
    return out


# how each body metric combines over episodes: the mean, or the worst episode
BODY_METRICS = {
    "distance_m": "mean",
    "walk_time_s": "mean",
    "forward_speed_mps": "mean",
    "command_speed_mps": "mean",
    "speed_error_mps": "mean",
    "speed_error_fraction": "mean",
    "height_min_mm": "min",
    "height_max_mm": "max",
    "height_mean_mm": "mean",
    "tilt_max_deg": "max",
    "tilt_mean_deg": "mean",
    "lateral_drift_m": "mean",
    "lateral_drift_max_m": "max",
    "yaw_drift_deg": "mean",
    "fell": "sum",
    "fall_time_s": "min",
}
LEG_PHASES = ("swing", "support")  # the phases a walking leg's metrics keep (no homing)


def _wrap_angle(angle):
    return (np.asarray(angle, float) + np.pi) % (2.0 * np.pi) - np.pi


def body_metrics(
    time: np.ndarray,
    position: np.ndarray,
    yaw: np.ndarray,
    tilt_deg: np.ndarray,
    command: np.ndarray,
    fell: np.ndarray,
    nominal_height: float,
    walk_start: float = 0.0,
) -> dict[str, float]:
    """The body's walk over one episode, from samples at the agent steps (the first at reset).

    Args:
        time: (n,) sample times, s (0 at reset, then each step's end).
        position: (n, 3) torso position, world, m (z is the torso height).
        yaw: (n,) heading, rad.
        tilt_deg: (n,) angle between the torso's z and the vertical, degrees.
        command: (n, 3) commanded (vx, vy, yaw rate) in the body frame, the step's mean (the
            reset sample's is not used).
        fell: (n,) whether the body had fallen at the sample (the env's fall criterion).
        nominal_height: the torso's standing height, m.
        walk_start: when walking starts (the gait's stand time), s: every metric but the falls
            is taken over the samples from the last one at or before it to the end.

    Returns (NaN where the episode ended before walking started):
    ``distance_m`` forward displacement along the heading at the walk's start, from there to
    the end; ``walk_time_s`` the time it took; ``forward_speed_mps`` their ratio;
    ``command_speed_mps`` the mean commanded forward speed over the same steps (with the
    start-up ramp, so comparable); ``speed_error_mps`` speed minus command and
    ``speed_error_fraction`` that over |command|; ``height_min_mm``, ``height_max_mm``,
    ``height_mean_mm`` torso height minus ``nominal_height`` (world z: on rough ground it
    includes the terrain); ``tilt_max_deg``, ``tilt_mean_deg``; ``lateral_drift_m`` |sideways
    displacement| at the end and ``lateral_drift_max_m`` its largest; ``yaw_drift_deg`` the
    heading change; ``fell`` 1.0 if the body fell at any sample (standing included), and
    ``fall_time_s`` when (NaN if it did not).
    """
    time = np.asarray(time, float)
    position = np.asarray(position, float).reshape(-1, 3)
    yaw = np.asarray(yaw, float)
    tilt_deg = np.asarray(tilt_deg, float)
    command = np.asarray(command, float).reshape(-1, 3)
    fell = np.asarray(fell, bool)
    n = len(time)
    if not (len(position) == len(yaw) == len(tilt_deg) == len(command) == len(fell) == n):
        raise ValueError("body_metrics: every array needs one entry per sample")
    nan = float("nan")
    out = dict.fromkeys(BODY_METRICS, nan)
    out["fell"] = float(fell.any())
    if fell.any():
        out["fall_time_s"] = float(time[np.argmax(fell)])
    first = int(np.searchsorted(time, walk_start + 1e-9)) - 1  # the sample at the walk's start
    if n < 2 or first < 0 or first >= n - 1:
        return out
    walk = slice(first, n)
    c, s = np.cos(yaw[first]), np.sin(yaw[first])
    delta = position[walk, :2] - position[first, :2]
    forward = delta @ np.array([c, s])
    sideways = delta @ np.array([-s, c])
    duration = float(time[-1] - time[first])
    out["distance_m"] = float(forward[-1])
    out["walk_time_s"] = duration
    out["forward_speed_mps"] = float(forward[-1] / duration)
    out["command_speed_mps"] = float(command[first + 1 :, 0].mean())
    out["speed_error_mps"] = out["forward_speed_mps"] - out["command_speed_mps"]
    if abs(out["command_speed_mps"]) > 1e-12:
        out["speed_error_fraction"] = out["speed_error_mps"] / abs(out["command_speed_mps"])
    height_mm = (position[walk, 2] - nominal_height) * 1000.0
    out["height_min_mm"] = float(height_mm.min())
    out["height_max_mm"] = float(height_mm.max())
    out["height_mean_mm"] = float(height_mm.mean())
    out["tilt_max_deg"] = float(tilt_deg[walk].max())
    out["tilt_mean_deg"] = float(tilt_deg[walk].mean())
    out["lateral_drift_m"] = float(abs(sideways[-1]))
    out["lateral_drift_max_m"] = float(np.abs(sideways).max())
    out["yaw_drift_deg"] = float(np.degrees(_wrap_angle(yaw[-1] - yaw[first])))
    return out


def _nan_reduce(values, how: str) -> float:
    """``how`` ("mean", "min", "max", "sum") over the finite values (NaN if none)."""
    finite = [v for v in values if v is not None and np.isfinite(v)]
    if not finite:
        return 0.0 if how == "sum" else float("nan")
    return float({"mean": np.mean, "min": np.min, "max": np.max, "sum": np.sum}[how](finite))


def aggregate_body_metrics(per_episode: list[dict[str, float]]) -> dict[str, float]:
    """:func:`body_metrics` of several episodes combined: the mean, or the worst episode
    (:data:`BODY_METRICS`: lowest ``height_min_mm``, highest ``height_max_mm``,
    ``tilt_max_deg``, ``lateral_drift_max_m``, earliest ``fall_time_s``), ``falls`` the number
    of episodes that fell, and the spread over episodes: ``forward_speed_min_mps``,
    ``forward_speed_max_mps`` and ``speed_error_fraction_worst`` (the largest |fraction|).
    Episodes without a walk (NaN) are left out of the means and extremes."""
    out: dict[str, float] = {}
    for key, how in BODY_METRICS.items():
        if key == "fell":
            out["falls"] = _nan_reduce([m[key] for m in per_episode], "sum")
        else:
            out[key] = _nan_reduce([m[key] for m in per_episode], how)
    speeds = [m["forward_speed_mps"] for m in per_episode]
    out["forward_speed_min_mps"] = _nan_reduce(speeds, "min")
    out["forward_speed_max_mps"] = _nan_reduce(speeds, "max")
    fractions = [abs(m["speed_error_fraction"]) for m in per_episode]
    out["speed_error_fraction_worst"] = _nan_reduce(fractions, "max")
    return out


def leg_metrics(
    reference: np.ndarray,
    foot: np.ndarray,
    phase: np.ndarray,
    law: np.ndarray,
    dt: float,
    power: np.ndarray | None = None,
    contact: np.ndarray | None = None,
) -> dict:
    """One leg's part of a walking robot's metrics: the :func:`tracking_metrics` of its ticks
    kept to ``phases/swing`` and ``phases/support`` (x, y, z ``mean_mm`` / ``max_mm`` and
    ``time_s``), ``error_3d_mean_mm``, ``error_3d_max_mm``, ``switches``,
    ``time_dynamic_fraction``, ``energy_J`` (with ``power``), and with ``contact`` (per-step or
    per-tick booleans) ``contact_fraction``, the share of samples with the foot on the ground.
    The arguments are those of :func:`tracking_metrics`."""
    full = tracking_metrics(reference, foot, phase, law, dt, power=power)
    out: dict = {"phases": {p: full["phases"][p] for p in LEG_PHASES}}
    keep = ("error_3d_mean_mm", "error_3d_max_mm", "switches", "time_dynamic_fraction")
    out.update({k: full[k] for k in keep})
    if power is not None:
        out["energy_J"] = full["energy_J"]
    if contact is not None:
        contact = np.asarray(contact, bool)
        out["contact_fraction"] = float(contact.mean()) if contact.size else float("nan")
    return out


def aggregate_leg_metrics(per_episode: list[dict]) -> dict:
    """:func:`leg_metrics` of several episodes combined, leaf by leaf: maxima (``max_mm``,
    ``error_3d_max_mm``) from the worst episode, everything else the mean over the episodes
    that have it (a phase an episode never visited is left out)."""

    def combine(nodes: list, name: str):
        if isinstance(nodes[0], dict):
            return {k: combine([n[k] for n in nodes], k) for k in nodes[0]}
        return _nan_reduce(nodes, "max" if name.endswith("max_mm") else "mean")

    return combine(per_episode, "")


def flatten_metrics(summary: dict) -> dict[str, float]:
    """The metrics of one policy's summary (an entry of ``metrics.json``'s ``"policies"``, or of
    :func:`eval.evaluate.aggregate_metrics`) as flat ``"/"``-joined names -> floats:
    ``x/mean_mm``, ``phases/swing/z/max_mm``, ``switches``, ``energy_J``, ``return``,
    ``reward_tracking``, ``time_dynamic_fraction``, ...

    The one naming of metrics for TensorBoard (``eval/<name>``, ``baseline/<name>``), the Ray
    Tune reports and the aggregate tables. Text, per-episode lists and this machine's timings are
    left out; an unvisited phase (NaN, or null once read back from JSON) is NaN."""
    out: dict[str, float] = {}

    def walk(prefix: str, node) -> None:
        for key, value in node.items():
            if prefix == "" and key in _NOT_METRICS:
                continue
            name = f"{prefix}{key}"
            if isinstance(value, dict):
                walk(f"{name}/", value)
            elif value is None:
                out[name] = float("nan")
            elif isinstance(value, (bool, int, float, np.integer, np.floating, np.bool_)):
                out[name] = float(value)

    walk("", summary)
    return out


def jsonable(value):
    """``value`` with every non-finite float replaced by None, so ``json.dumps(...,
    allow_nan=False)`` writes strict JSON (``null`` where a metric is undefined)."""
    if isinstance(value, dict):
        return {k: jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist())
    if isinstance(value, (np.bool_,)):
        return bool(value)
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return float(value) if np.isfinite(value) else None
    return value
