"""Figures like the paper's Fig. 17-22, and the DSmT masses and per-phase errors of a run.

Every function takes plain arrays over ticks (times in s, positions in m in the paper frame,
``dynamic`` the applied dynamic-law weight) and writes one PNG; matplotlib runs headless (Agg).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

__all__ = ["plot_axes", "plot_dsmt_masses", "plot_errors", "plot_phase_errors", "plot_trace_3d"]

AXIS_LABELS = ("OX (forward)", "OY (lateral)", "OZ (down)")
_DYN_COLOR = "#f4c27a"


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
    for k, (name, color) in enumerate(
        (
            ("m(D)", "tab:orange"),
            ("m(C)", "tab:blue"),
            ("m(D∪C)", "tab:gray"),
            ("m(D∩C)", "tab:red"),
        )
    ):
        ax.plot(t, masses[:, k], lw=1.0, label=name, color=color)
    ax.set_ylim(-0.02, 1.02)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("mass")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper right", ncol=5, fontsize=8)
    ax.set_title(title or "Fused beliefs (DSmT)")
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
