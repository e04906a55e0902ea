"""Tracking metrics of a run: foot error per axis and per phase, switches, time per law, energy.

Pure numpy on per-tick arrays, so the evaluation, the reproduction of the paper, the training
callbacks and the tests compute the same numbers the same way.
"""

from __future__ import annotations

import numpy as np

from hexapod_env.reference import Phase

__all__ = ["AXES", "PHASE_NAMES", "tracking_metrics"]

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
    "time_kinematic_s", "time_dynamic_s", and "energy_J" (integral of |power|) and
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
    if power is not None:
        out["energy_J"] = float(np.sum(np.abs(power)) * dt)
    if torque is not None:
        out["torque_rms_Nm"] = float(np.sqrt(np.mean(np.square(torque)))) if len(torque) else 0.0
    return out
