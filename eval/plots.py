"""Figures like the paper's Fig. 17-22, and the DSmT masses and per-phase errors of a run; for
a walking robot the body's trajectory, height and tilt, the gait diagram and the DSmT masses of
every leg.

Every function takes plain arrays over ticks or agent steps (times in s, foot positions in m in
the paper frame, body positions in m in the world, ``dynamic`` the applied dynamic-law weight)
and writes one PNG; matplotlib runs headless (Agg).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

__all__ = [
    "plot_axes",
    "plot_body_trajectory",
    "plot_dsmt_masses",
    "plot_dsmt_masses_legs",
    "plot_errors",
    "plot_gait_diagram",
    "plot_height_tilt",
    "plot_phase_errors",
    "plot_trace_3d",
]

AXIS_LABELS = ("OX (forward)", "OY (lateral)", "OZ (down)")
_DYN_COLOR = "#f4c27a"
_MASSES = (
    ("m(D)", "tab:orange"),
    ("m(C)", "tab:blue"),
    ("m(D∪C)", "tab:gray"),
    ("m(D∩C)", "tab:red"),
)
_SUPPORT = 2  # hexapod_env.reference.Phase.SUPPORT


def _shade_dynamic(ax, t: np.ndarray, dynamic: np.ndarray, label: bool) -> None:
    """Shade the intervals where the dynamic law runs (weight > 0.5)."""
    on = np.nan_to_num(np.asarray(dynamic, float), nan=0.0) > 0.5
    if not on.any():
        return
    edges = np.flatnonzero(np.diff(np.r_[0, on.astype(int), 0]))
    first = True
    for start, stop in zip(edges[::2], edges[1::2], strict=True):
        ax.axvspan(
            t[start],
            t[min(stop, len(t) - 1)],
            color=_DYN_COLOR,
            alpha=0.35,
            lw=0,
            label="dynamic law" if (label and first) else None,
        )
        first = False


def plot_axes(path, t, reference, foot, dynamic, title: str = "") -> Path:
    """Reference vs actual foot position per axis, dynamic law shaded (Fig. 17, 19, 20)."""
    fig, axes = plt.subplots(3, 1, figsize=(11, 7.5), sharex=True)
    for i, ax in enumerate(axes):
        _shade_dynamic(ax, t, dynamic, label=i == 0)
        ax.plot(t, reference[:, i], color="k", lw=1.0, ls="--", label="reference")
        ax.plot(t, foot[:, i], color="tab:blue", lw=1.2, label="foot")
        ax.set_ylabel(f"{AXIS_LABELS[i]} [m]")
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper right", ncol=3, fontsize=8)
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(title or "Foot reference and tracking")
    fig.tight_layout()
    return _save(fig, path)


def plot_errors(path, t, reference, foot, dynamic, title: str = "") -> Path:
    """Foot positioning error per axis in mm, dynamic law shaded (Fig. 18, 21)."""
    err_mm = (np.asarray(reference) - np.asarray(foot)) * 1000.0
    fig, axes = plt.subplots(3, 1, figsize=(11, 7.5), sharex=True)
    for i, ax in enumerate(axes):
        _shade_dynamic(ax, t, dynamic, label=i == 0)
        ax.plot(t, err_mm[:, i], color="tab:red", lw=1.0, label="error")
        ax.set_ylabel(f"{AXIS_LABELS[i]} error [mm]")
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(title or "Foot positioning error")
    fig.tight_layout()
    return _save(fig, path)


def plot_trace_3d(path, reference, foot, title: str = "") -> Path:
    """Foot trace in Cartesian coordinates with the reference pattern (Fig. 22)."""
    fig = plt.figure(figsize=(8, 6.5))
    ax = fig.add_subplot(projection="3d")
    ax.plot(reference[:, 0], reference[:, 1], reference[:, 2], "k--", lw=1.0, label="reference")
    ax.plot(foot[:, 0], foot[:, 1], foot[:, 2], color="tab:blue", lw=1.2, label="foot")
    ax.set_xlabel("OX [m]")
    ax.set_ylabel("OY [m]")
    ax.set_zlabel("OZ (down) [m]")
    ax.invert_zaxis()  # z points down in the paper frame: draw the ground at the bottom
    ax.legend()
    ax.set_title(title or "Foot trace")
    fig.tight_layout()
    return _save(fig, path)


def plot_dsmt_masses(path, t, masses, dynamic, title: str = "") -> Path:
    """Fused DSmT masses m(D), m(C), m(D u C), m(D n C) over time, dynamic law shaded."""
    fig, ax = plt.subplots(figsize=(11, 3.8))
    _shade_dynamic(ax, t, dynamic, label=True)
    for k, (name, color) in enumerate(_MASSES):
        ax.plot(t, masses[:, k], lw=1.0, label=name, color=color)
    ax.set_ylim(-0.02, 1.02)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("mass")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper right", ncol=5, fontsize=8)
    ax.set_title(title or "Fused beliefs (DSmT)")
    fig.tight_layout()
    return _save(fig, path)


def plot_dsmt_masses_legs(path, t, masses, dynamic, leg_names, title: str = "") -> Path:
    """The fused DSmT masses of every leg, one panel per leg (``masses`` (n, legs, 4),
    ``dynamic`` (n, legs)), each leg's dynamic law shaded."""
    masses, dynamic = np.asarray(masses), np.asarray(dynamic)
    n_legs = masses.shape[1]
    fig, axes = plt.subplots(n_legs, 1, figsize=(11, 1.6 * n_legs + 1.0), sharex=True)
    axes = np.atleast_1d(axes)
    for leg, ax in enumerate(axes):
        _shade_dynamic(ax, t, dynamic[:, leg], label=leg == 0)
        for k, (name, color) in enumerate(_MASSES):
            ax.plot(t, masses[:, leg, k], lw=0.8, label=name, color=color)
        ax.set_ylim(-0.02, 1.02)
        ax.set_ylabel(leg_names[leg], fontsize=8)
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper right", ncol=5, fontsize=7)
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(title or "Fused beliefs (DSmT) per leg")
    fig.tight_layout()
    return _save(fig, path)


def commanded_path(t, position, yaw, command) -> np.ndarray:
    """(n, 2) world x-y the body would follow from its first sample under the command alone:
    ``command[k]`` (vx, vy, yaw rate, body frame) held over (t[k-1], t[k]]."""
    t, command = np.asarray(t, float), np.asarray(command, float)
    out = np.empty((len(t), 2))
    out[0] = np.asarray(position, float)[0, :2]
    heading = float(np.asarray(yaw, float)[0])
    for k in range(1, len(t)):
        dt = t[k] - t[k - 1]
        vx, vy, wz = command[k]
        mid = heading + 0.5 * wz * dt
        c, s = np.cos(mid), np.sin(mid)
        out[k] = out[k - 1] + dt * np.array([c * vx - s * vy, s * vx + c * vy])
        heading += wz * dt
    return out


def plot_body_trajectory(path, t, position, yaw, command, title: str = "") -> Path:
    """The torso's path: top view (world x-y, equal axes), forward and lateral displacement
    over time, each against the path the command alone would give (:func:`commanded_path`)."""
    position = np.asarray(position, float)
    ideal = commanded_path(t, position, yaw, command)
    fig = plt.figure(figsize=(11, 6.5))
    grid = fig.add_gridspec(2, 2, height_ratios=(1.0, 1.0))
    top = fig.add_subplot(grid[0, :])
    top.plot(ideal[:, 0], ideal[:, 1], "k--", lw=1.0, label="commanded")
    top.plot(position[:, 0], position[:, 1], color="tab:blue", lw=1.5, label="torso")
    top.plot(*position[0, :2], "o", color="tab:green", label="start")
    top.plot(*position[-1, :2], "s", color="tab:red", label="end")
    top.set_aspect("equal", adjustable="datalim")
    top.set_xlabel("world x [m]")
    top.set_ylabel("world y [m]")
    top.grid(alpha=0.3)
    top.legend(loc="upper left", ncol=4, fontsize=8)
    fwd = fig.add_subplot(grid[1, 0])
    fwd.plot(t, ideal[:, 0] - ideal[0, 0], "k--", lw=1.0, label="commanded")
    fwd.plot(t, position[:, 0] - position[0, 0], color="tab:blue", lw=1.2, label="torso")
    fwd.set_xlabel("time [s]")
    fwd.set_ylabel("x - x0 [m]")
    fwd.grid(alpha=0.3)
    fwd.legend(fontsize=8)
    side = fig.add_subplot(grid[1, 1])
    side.plot(t, (ideal[:, 1] - ideal[0, 1]) * 100, "k--", lw=1.0, label="commanded")
    side.plot(t, (position[:, 1] - position[0, 1]) * 100, color="tab:blue", lw=1.2, label="torso")
    side.set_xlabel("time [s]")
    side.set_ylabel("y - y0 [cm]")
    side.grid(alpha=0.3)
    fig.suptitle(title or "Body trajectory")
    fig.tight_layout()
    return _save(fig, path)


def plot_height_tilt(
    path, t, height, tilt, roll=None, pitch=None, walk_start=None, title: str = ""
) -> Path:
    """Torso height against its nominal (``height`` in m, shown in mm, with the +-2 cm band) and
    tilt (deg, with roll and pitch if given, and the 5 degree line) over time; a dotted line where
    walking starts."""
    fig, (h_ax, t_ax) = plt.subplots(2, 1, figsize=(11, 6), sharex=True)
    h_ax.plot(t, np.asarray(height) * 1000.0, color="tab:blue", lw=1.2, label="height - nominal")
    for bound in (-20.0, 20.0):
        h_ax.axhline(bound, color="tab:red", lw=0.8, ls=":")
    h_ax.set_ylabel("height error [mm]")
    t_ax.plot(t, tilt, color="k", lw=1.2, label="tilt")
    if roll is not None:
        t_ax.plot(t, roll, color="tab:orange", lw=0.9, label="roll")
    if pitch is not None:
        t_ax.plot(t, pitch, color="tab:green", lw=0.9, label="pitch")
    t_ax.axhline(5.0, color="tab:red", lw=0.8, ls=":", label="5°")
    t_ax.set_ylabel("angle [deg]")
    t_ax.set_xlabel("time [s]")
    for ax in (h_ax, t_ax):
        if walk_start:
            ax.axvline(walk_start, color="gray", lw=0.8, ls="--")
        ax.grid(alpha=0.3)
        ax.legend(loc="upper right", ncol=4, fontsize=8)
    fig.suptitle(title or "Body height and tilt")
    fig.tight_layout()
    return _save(fig, path)


def _intervals(t: np.ndarray, on: np.ndarray, dt: float) -> list[tuple[float, float]]:
    """(start, width) of each run of True in ``on`` sampled at ``t`` (sample k covers
    [t[k] - dt, t[k]] when ``dt`` > 0, [t[k], t[k] + |dt|] otherwise)."""
    edges = np.flatnonzero(np.diff(np.r_[0, on.astype(int), 0]))
    start = t - dt if dt > 0 else t
    step = abs(dt)
    pairs = zip(edges[::2], edges[1::2], strict=True)
    return [(start[a], t[b - 1] - t[a] + step) for a, b in pairs]


def plot_gait_diagram(
    path, step_time, contact, tick_time, phase, leg_names, title: str = ""
) -> Path:
    """Gait diagram, one row per leg: the planned support (``phase`` == support per tick, light
    bars) and the measured foot contact (``contact`` per agent step, dark bars)."""
    step_time, contact = np.asarray(step_time, float), np.asarray(contact, bool)
    tick_time, phase = np.asarray(tick_time, float), np.asarray(phase)
    n_legs = contact.shape[1]
    fig, ax = plt.subplots(figsize=(11, 0.45 * n_legs + 1.6))
    step_dt = float(np.median(np.diff(step_time))) if len(step_time) > 1 else 0.0
    tick_dt = float(np.median(np.diff(tick_time))) if len(tick_time) > 1 else 0.0
    for leg in range(n_legs):
        row = n_legs - 1 - leg  # the first leg on top
        planned = _intervals(tick_time, phase[:, leg] == _SUPPORT, -tick_dt)
        ax.broken_barh(
            planned,
            (row - 0.4, 0.8),
            color="#c7d7ea",
            label="planned support" if leg == 0 else None,
        )
        measured = _intervals(step_time, contact[:, leg], step_dt)
        ax.broken_barh(
            measured, (row - 0.2, 0.4), color="k", label="foot contact" if leg == 0 else None
        )
    ax.set_yticks(range(n_legs), list(leg_names)[::-1])
    ax.set_xlabel("time [s]")
    ax.set_ylim(-0.6, n_legs - 0.4)
    ax.grid(alpha=0.3, axis="x")
    ax.legend(loc="upper right", ncol=2, fontsize=8, bbox_to_anchor=(1.0, 1.15))
    ax.set_title(title or "Gait diagram", loc="left")
    fig.tight_layout()
    return _save(fig, path)


def plot_phase_errors(path, metrics_by_label: dict[str, dict], title: str = "") -> Path:
    """Grouped bars of mean |error| per axis and phase, one group per run label."""
    phases = ("homing", "swing", "support")
    labels = list(metrics_by_label)
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.8), sharey=True)
    width = 0.8 / max(len(labels), 1)
    for a, (axis, ax) in enumerate(zip(("x", "y", "z"), axes, strict=True)):
        for j, label in enumerate(labels):
            values = [metrics_by_label[label]["phases"][p][axis]["mean_mm"] for p in phases]
            ax.bar(np.arange(3) + j * width, values, width, label=label)
        ax.set_xticks(np.arange(3) + width * (len(labels) - 1) / 2, phases)
        ax.set_title(f"{AXIS_LABELS[a]}")
        ax.grid(alpha=0.3, axis="y")
    axes[0].set_ylabel("mean |error| [mm]")
    axes[-1].legend(fontsize=8)
    fig.suptitle(title or "Error per phase")
    fig.tight_layout()
    return _save(fig, path)


def _save(fig, path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
