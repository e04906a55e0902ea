"""Tracking metrics of a run: foot error per axis and per phase, switches, time per law, energy.

Pure numpy on per-tick arrays, so the evaluation, the reproduction of the paper, the training
callbacks and the tests compute the same numbers the same way.
"""

from __future__ import annotations

import numpy as np

from hexapod_env.reference import Phase

__all__ = ["AXES", "PHASE_NAMES", "flatten_metrics", "jsonable", "tracking_metrics"]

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
