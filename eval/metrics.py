"""Metrics of a run: foot error per axis and per phase, switches, time per law, energy; for a
walking robot also the body's walk (distance, speed against the command, height, tilt, drift,
falls) and per-leg tracking; and how the episodes of one policy combine into its summary.

Pure numpy on per-tick (or per-step) arrays, so the evaluation, the reproduction of the paper,
the training callbacks and the tests compute the same numbers the same way.

Every metric an episode reports is declared once in :data:`METRICS` (a :class:`Metric`: where it
sits, how episodes combine, unit, one doc line); :func:`aggregate_metrics` and its sections
(:func:`aggregate_body_metrics`, :func:`aggregate_leg_metrics`) read only that registry, and an
episode metric without a declaration raises :class:`MetricError` instead of dropping out.
"""

from __future__ import annotations

import functools
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from hexapod_env.reference import Phase

__all__ = [
    "AXES",
    "BODY_METRICS",
    "LEG_PHASES",
    "METRICS",
    "PHASE_NAMES",
    "REDUCTIONS",
    "Metric",
    "MetricError",
    "aggregate_body_metrics",
    "aggregate_leg_metrics",
    "aggregate_metrics",
    "body_metrics",
    "calibration_floor",
    "calibration_metrics",
    "flatten_metrics",
    "jsonable",
    "leg_metrics",
    "lookup_metric",
    "metrics_table",
    "reduce_episodes",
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


def calibration_floor(joint_reference: np.ndarray, reference: np.ndarray, plant) -> np.ndarray:
    """Per tick, the unobservable floor of the foot error under calibration (link-length) error,
    m: |p_ref - FK_plant(q_ref)|, with q_ref the joint reference the controller computed from
    p_ref with its own (wrong) lengths (the reference table's ``R_Q``) and FK with the plant's
    true lengths (``plant``, a :class:`~hexapod_env.robot.LegParams`): what even perfect joint
    tracking leaves. Arrays (..., 3) -> (...)."""
    from hexapod_env.kinematics import forward_kinematics

    reference = np.asarray(reference, float)
    feet = forward_kinematics(np.asarray(joint_reference, float).reshape(-1, 3), plant)
    return np.linalg.norm(reference - feet.reshape(reference.shape), axis=-1)


def calibration_metrics(floor_m: np.ndarray, error_3d_mean_mm: float) -> dict[str, float]:
    """``calibration_floor_mm`` (the mean of :func:`calibration_floor` over the ticks, given in
    m) and ``error_above_floor_mm`` (``error_3d_mean_mm`` minus it) of one run."""
    floor_mm = float(np.mean(floor_m) * 1000.0) if np.size(floor_m) else float("nan")
    return {"calibration_floor_mm": floor_mm, "error_above_floor_mm": error_3d_mean_mm - floor_mm}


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


# ---------------------------------------------------------------------------------------------
# The registry: every metric an episode reports, and how a policy's episodes combine into its
# summary (``metrics.json``'s ``"policies"`` entries, the training's evaluations, the scores).


class MetricError(LookupError):
    """Episodes whose metrics the registry cannot combine: a metric without a declaration in
    :data:`METRICS`, or one that some episodes report and others lack."""


def _reduce_count(values: Sequence) -> int:
    return int(sum(bool(v) for v in values))


def _reduce_max_abs(values: Sequence) -> float:
    return float(np.max([abs(v) for v in values]))


# how the episodes of one metric combine: name -> function of the episodes' values (in order)
REDUCTIONS: dict[str, Callable[[Sequence], float | int]] = {
    "mean": lambda values: float(np.mean(values)),
    "max": lambda values: float(np.max(values)),  # the worst episode (errors, tilt)
    "min": lambda values: float(np.min(values)),
    "sum": lambda values: float(np.sum(values)),
    "std": lambda values: float(np.std(values)),  # population spread over the episodes
    "count": _reduce_count,  # the number of episodes where it is true (an int)
    "max_abs": _reduce_max_abs,  # the largest magnitude
}
# the result of a reduction when every episode's value is undefined (skip_undefined)
_EMPTY = {"sum": 0.0, "count": 0}


@functools.cache
def _wildcard_regex(template: str) -> re.Pattern:
    """``"legs/*/phases/*/x/mean_mm"`` -> a regex of the concrete paths, one group per
    wildcard segment (``*`` stands for one name, or the rest of a name: ``reward_*``)."""
    segments = []
    for segment in template.split("/"):
        if "*" in segment:
            segments.append("(" + "[^/]+".join(re.escape(p) for p in segment.split("*")) + ")")
        else:
            segments.append(re.escape(segment))
    return re.compile("/".join(segments))


@dataclass(frozen=True)
class Metric:
    """One metric of an episode, and how the episodes of a policy combine into its summary.

    Args:
        key: where it sits in one episode's metrics
            (:func:`hexapod_env.eval.evaluate.episode_metrics`), ``"/"``-joined; a segment with
            ``*`` stands for names known at run time: a phase, a leg (``legs/*/switches``), a
            reward term (``reward_*``).
        reduce: how the episodes combine, a key of :data:`REDUCTIONS`; None: the metric stays
            per episode (``per_episode`` in ``metrics.json``) and has no summary entry.
        unit: ``"mm"``, ``"s"``, ``"J"``, ...; ``"1"`` if dimensionless, ``"count"`` for a count.
        doc: what it is, one line.
        summary: its name in the summary if not ``key`` (the same ``*`` segments, in order):
            one episode metric may have several summaries (``return`` and ``return_std``).
        skip_undefined: episodes where it is undefined (NaN or None: an unvisited phase, a walk
            that never started) are left out (NaN if none is left, 0 for a sum or a count);
            without it an undefined episode makes the summary undefined.
        default: the value of an episode that lacks it (None: every episode must report it if
            one does). Such a metric's names are listed sorted, as no one episode has them all.
    """

    key: str
    reduce: str | None
    unit: str
    doc: str
    summary: str | None = None
    skip_undefined: bool = False
    default: float | None = None

    def __post_init__(self) -> None:
        if self.reduce is not None and self.reduce not in REDUCTIONS:
            raise ValueError(
                f"metric {self.key!r}: reduce {self.reduce!r} is none of "
                f"{', '.join(REDUCTIONS)} (or None: kept per episode only)"
            )
        if not self.unit or not self.doc:
            raise ValueError(f"metric {self.key!r} needs a unit ('1' if none) and a doc line")
        if self.summary is not None and self.summary.count("*") != self.key.count("*"):
            raise ValueError(
                f"metric {self.key!r}: summary {self.summary!r} needs the same '*' segments"
            )

    @property
    def summary_name(self) -> str:
        """The name (template) of its entry in the summary."""
        return self.key if self.summary is None else self.summary

    def matches(self, path: str) -> bool:
        """Whether ``path`` (a concrete ``"/"``-joined episode metric) is this metric."""
        return _wildcard_regex(self.key).fullmatch(path) is not None

    def summary_path(self, path: str) -> str:
        """The summary name of the concrete episode metric ``path``."""
        names = iter(_wildcard_regex(self.key).fullmatch(path).groups())
        return "/".join(next(names) if "*" in s else s for s in self.summary_name.split("/"))

    def combine(self, values: Sequence) -> float | int:
        """The episodes' ``values`` of one concrete metric, reduced (see the class doc)."""
        if self.skip_undefined:
            values = [v for v in values if v is not None and np.isfinite(v)]
            if not values:
                return _EMPTY.get(self.reduce, float("nan"))
        return REDUCTIONS[self.reduce](values)


def _axis_errors(prefix: str, where: str, skip_undefined: bool) -> tuple[Metric, ...]:
    """Mean and max |reference - foot| per axis (mm) under ``prefix``; max: the worst episode."""
    return tuple(
        Metric(
            f"{prefix}{axis}/{stat}_mm",
            stat,
            "mm",
            f"{'mean' if stat == 'mean' else 'largest'} |reference - foot| along {axis}{where}",
            skip_undefined=skip_undefined,
        )
        for axis in AXES
        for stat in ("mean", "max")
    )


# The order is the summary's order. Tracking: every leg's 1 kHz ticks pooled (legs summed for
# switches and energy); an error over the whole run is undefined only if the simulation produced
# NaN, which must show in the summary, not be averaged away.
_TRACKING = (
    *_axis_errors("", " over the run", skip_undefined=False),
    *_axis_errors("phases/*/", " in the phase (undefined if unvisited)", skip_undefined=True),
    Metric("phases/*/time_s", None, "s", "time in the phase (per episode only)"),
    Metric("error_3d_mean_mm", "mean", "mm", "mean 3-D |reference - foot| over the run"),
    Metric("switches", "mean", "count", "changes of the applied law, summed over the legs"),
    Metric("energy_J", "mean", "J", "motor energy, integral of |sum tau q'|, legs summed"),
    Metric("return", "mean", "1", "episode return (sum of the rewards)"),
    Metric("steps", "mean", "count", "agent steps of the episode"),
    Metric("time_dynamic_s", "mean", "s", "time under the dynamic law"),
    Metric("time_kinematic_s", "mean", "s", "time under the kinematic law"),
    Metric("time_dynamic_fraction", "mean", "1", "share of the ticks under the dynamic law"),
    Metric("time_kinematic_fraction", "mean", "1", "share of the ticks under the kinematic law"),
    Metric(
        "reward_*",
        "mean",
        "1",
        "a reward term summed over the episode (0: never reported)",
        default=0.0,
    ),
    Metric("error_3d_max_mm", "max", "mm", "largest 3-D |reference - foot|, the worst episode"),
    Metric("return", "std", "1", "spread of the return over the episodes", summary="return_std"),
    Metric(
        "diverged",
        "count",
        "count",
        "episodes where the simulation diverged",
        summary="diverged_episodes",
    ),
    Metric("torque_rms_Nm", "mean", "N m", "RMS joint torque (tracking_metrics given torque)"),
    # calibration (link-length) error drawn: the floor no controller can see, and the rest
    Metric(
        "calibration_floor_mm",
        "mean",
        "mm",
        "mean |p_ref - FK_plant(q_ref)|: the error perfect joint tracking leaves under link-length "
        "error (only where one is drawn)",
    ),
    Metric(
        "error_above_floor_mm",
        "mean",
        "mm",
        "error_3d_mean_mm - calibration_floor_mm: the error the controller adds to the floor",
    ),
)


def _declare(prefix: str, rows, **options) -> tuple[Metric, ...]:
    """Metrics under ``prefix`` from rows ``(key, reduce, unit, doc[, summary])``."""
    return tuple(
        Metric(prefix + key, how, unit, doc, (prefix + rest[0]) if rest else None, **options)
        for key, how, unit, doc, *rest in rows
    )


# A walking robot's body, from the end of the stand (see body_metrics); no walk: undefined.
_BODY = _declare(
    "body/",
    (
        ("distance_m", "mean", "m", "forward displacement along the heading at the walk's start"),
        ("walk_time_s", "mean", "s", "time from the walk's start to the episode's end"),
        ("forward_speed_mps", "mean", "m/s", "distance_m / walk_time_s"),
        ("command_speed_mps", "mean", "m/s", "mean commanded forward speed (ramp included)"),
        ("speed_error_mps", "mean", "m/s", "forward speed minus commanded speed"),
        ("speed_error_fraction", "mean", "1", "speed error over |commanded speed|"),
        ("height_min_mm", "min", "mm", "lowest torso height minus the nominal, worst episode"),
        ("height_max_mm", "max", "mm", "highest torso height minus the nominal, worst episode"),
        ("height_mean_mm", "mean", "mm", "mean torso height minus the nominal"),
        ("tilt_max_deg", "max", "deg", "largest tilt of the torso from the vertical"),
        ("tilt_mean_deg", "mean", "deg", "mean tilt of the torso from the vertical"),
        ("lateral_drift_m", "mean", "m", "|sideways displacement| at the end"),
        ("lateral_drift_max_m", "max", "m", "largest |sideways displacement|"),
        ("yaw_drift_deg", "mean", "deg", "heading change over the walk"),
        ("fell", "sum", "count", "1 if it fell (standing included); falls: episodes", "falls"),
        ("fall_time_s", "min", "s", "when it fell, the earliest episode"),
        ("forward_speed_mps", "min", "m/s", "the slowest episode", "forward_speed_min_mps"),
        ("forward_speed_mps", "max", "m/s", "the fastest episode", "forward_speed_max_mps"),
        (
            "speed_error_fraction",
            "max_abs",
            "1",
            "the worst |speed error fraction|",
            "speed_error_fraction_worst",
        ),
    ),
    skip_undefined=True,
)
# Per leg of a walking robot (see leg_metrics): a phase an episode never visited is left out.
_LEGS = (
    *_axis_errors("legs/*/phases/*/", " in the phase, one leg", skip_undefined=True),
    *_declare(
        "legs/*/",
        (
            ("phases/*/time_s", "mean", "s", "time in the phase"),
            ("error_3d_mean_mm", "mean", "mm", "mean 3-D |reference - foot| of the leg"),
            ("error_3d_max_mm", "max", "mm", "largest 3-D |reference - foot|, worst episode"),
            ("switches", "mean", "count", "changes of the leg's applied law"),
            ("time_dynamic_fraction", "mean", "1", "share of the leg's ticks, dynamic law"),
            ("energy_J", "mean", "J", "the leg's motor energy"),
            ("contact_fraction", "mean", "1", "share of the samples with the foot down"),
            ("calibration_floor_mm", "mean", "mm", "the leg's calibration floor (length error)"),
            ("error_above_floor_mm", "mean", "mm", "the leg's error minus its floor"),
        ),
        skip_undefined=True,
    ),
)
# Contact quality from the true contact force (hexapod_env.eval.contact_metrics, where each is
# defined): the leg's under contact/, a walking robot's per leg under legs/*/contact/;
# undefined (a foot that never touched down, never supported) is left out.
_CONTACT_ROWS = (
    ("touchdowns", "mean", "count", "touchdowns (no contact -> contact)"),
    ("touchdown_peak_N", "mean", "N", "largest force in the 50 ms after a touchdown, worst one"),
    ("touchdown_impulse_Ns", "mean", "N s", "force integrated over 50 ms after a touchdown, worst"),
    ("support_force_mean_N", "mean", "N", "mean contact force over landed support"),
    ("support_force_std_N", "mean", "N", "its standard deviation over landed support"),
    ("support_force_max_N", "max", "N", "largest contact force in landed support, worst episode"),
    ("support_load_error_N", "mean", "N", "mean |contact force - intended load|, landed support"),
    ("contact_breaks", "mean", "count", "times the foot leaves the ground in landed support"),
    ("airborne_fraction", "mean", "1", "share of planned support without contact"),
    ("swing_contact_fraction", "mean", "1", "share of planned swing with contact"),
    ("slip_mm", "mean", "mm", "horizontal foot travel while in contact"),
)
_CONTACT = _declare("contact/", _CONTACT_ROWS, skip_undefined=True) + _declare(
    "legs/*/contact/",
    (
        *_CONTACT_ROWS,
        ("touchdowns_per_cycle", "mean", "count", "touchdowns per gait cycle of the walk"),
        ("landings_per_cycle", "mean", "count", "touchdowns after 20 ms off the ground, per cycle"),
        ("duty_factor", "mean", "1", "measured share of the walk's ticks with contact"),
    ),
    skip_undefined=True,
)
METRICS: tuple[Metric, ...] = _TRACKING + _BODY + _LEGS + _CONTACT


def _check_registry(metrics: Sequence[Metric]) -> None:
    names = [m.summary_name for m in metrics if m.reduce is not None]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise ValueError(f"summary names declared twice: {twice}")


_check_registry(METRICS)


def _first_reductions(section: Sequence[Metric]) -> dict[str, str | None]:
    out: dict[str, str | None] = {}
    for metric in section:
        out.setdefault(metric.key, metric.reduce)
    return out


@functools.cache
def _section(prefix: str) -> tuple[Metric, ...]:
    """The metrics under ``prefix`` (``"body"``, ``"legs/*"``), named relative to it."""
    head = prefix + "/"
    return tuple(
        Metric(
            m.key[len(head) :],
            m.reduce,
            m.unit,
            m.doc,
            None if m.summary is None else m.summary.removeprefix(head),
            m.skip_undefined,
            m.default,
        )
        for m in METRICS
        if m.key.startswith(head)
    )


# how each body metric combines over episodes (its first declaration): the mean, or the worst
BODY_METRICS = _first_reductions(_section("body"))


def _leaves(node: dict, prefix: str = ""):
    for key, value in node.items():
        if isinstance(value, dict):
            yield from _leaves(value, f"{prefix}{key}/")
        else:
            yield f"{prefix}{key}", value


def _put(tree: dict, path: str, value) -> None:
    *parents, leaf = path.split("/")
    for name in parents:
        tree = tree.setdefault(name, {})
    tree[leaf] = value


def reduce_episodes(per_episode: Sequence[dict], metrics: Sequence[Metric] = METRICS) -> dict:
    """The episodes' metrics (nested dicts, one per episode) combined into one summary by the
    declarations ``metrics``, in their order; a wildcard's names in the order the episodes
    first report them. A declared metric no episode reports is left out.

    Raises:
        MetricError: an episode reports a metric ``metrics`` does not declare, or lacks one
            another episode reports (and that has no ``default``)."""
    if not per_episode:
        raise MetricError("no episodes to combine")
    episodes = [dict(_leaves(m)) for m in per_episode]
    paths = list(dict.fromkeys(p for episode in episodes for p in episode))
    declared = [[p for p in paths if metric.matches(p)] for metric in metrics]
    undeclared = sorted(set(paths).difference(*declared))
    if undeclared:
        raise MetricError(
            f"episode metrics without a declaration: {', '.join(undeclared)}; declare each "
            "once in hexapod_env.eval.metrics.METRICS (key, reduce, unit, doc) so it reaches the "
            "summary (reduce=None keeps it per episode only)"
        )
    out: dict = {}
    for metric, found in zip(metrics, declared, strict=True):
        if metric.reduce is None:
            continue
        for path in sorted(found) if metric.default is not None else found:
            values = []
            for k, episode in enumerate(episodes):
                if path in episode:
                    values.append(episode[path])
                elif metric.default is not None:
                    values.append(metric.default)
                else:
                    raise MetricError(
                        f"episode {k} of {len(episodes)} lacks {path!r}, which another episode "
                        "reports: every episode must report it (or declare a default)"
                    )
            _put(out, metric.summary_path(path), metric.combine(values))
    return out


def aggregate_metrics(per_episode: list[dict]) -> dict:
    """The episodes of one policy (:func:`hexapod_env.eval.evaluate.episode_metrics`) combined by
    :data:`METRICS`: the mean over episodes, the worst episode for the maxima, the spread of the
    return (``return_std``), the count of diverged episodes; a phase an episode never visited is
    left out of that phase's errors; ``body`` and ``legs`` (a walking robot) as
    :func:`aggregate_body_metrics` and :func:`aggregate_leg_metrics`."""
    return reduce_episodes(per_episode, METRICS)


def aggregate_body_metrics(per_episode: list[dict[str, float]]) -> dict[str, float]:
    """:func:`body_metrics` of several episodes combined (the ``body/`` part of
    :data:`METRICS`): the mean, or the worst episode (lowest ``height_min_mm``, highest
    ``height_max_mm``, ``tilt_max_deg``, ``lateral_drift_max_m``, earliest ``fall_time_s``),
    ``falls`` the number of episodes that fell, and the spread over episodes:
    ``forward_speed_min_mps``, ``forward_speed_max_mps`` and ``speed_error_fraction_worst``
    (the largest |fraction|). Episodes without a walk (NaN) are left out of the means and
    extremes."""
    return reduce_episodes(per_episode, _section("body"))


def aggregate_leg_metrics(per_episode: list[dict]) -> dict:
    """:func:`leg_metrics` of several episodes combined (the ``legs/*/`` part of
    :data:`METRICS`), leaf by leaf: maxima (``max_mm``, ``error_3d_max_mm``) from the worst
    episode, everything else the mean over the episodes that have it (a phase an episode never
    visited is left out)."""
    return reduce_episodes(per_episode, _section("legs/*"))


def lookup_metric(name: str) -> Metric:
    """The declaration behind a summary name, flattened (:func:`flatten_metrics`):
    ``"legs/rear_left/phases/swing/z/max_mm"``, ``"return_std"``, ``"reward_tracking"``.

    Raises:
        MetricError: no metric of :data:`METRICS` has that summary name."""
    for metric in METRICS:
        if metric.reduce is not None and _wildcard_regex(metric.summary_name).fullmatch(name):
            return metric
    raise MetricError(f"{name!r} is no summary name of hexapod_env.eval.metrics.METRICS")


def flatten_metrics(summary: dict) -> dict[str, float]:
    """The metrics of one policy's summary (an entry of ``metrics.json``'s ``"policies"``, or of
    :func:`aggregate_metrics`) as flat ``"/"``-joined names -> floats:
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


def metrics_table(metrics: Sequence[Metric] = METRICS) -> str:
    """The registry as a Markdown table (``docs/metrics.md`` holds it; a test keeps it current):
    the per-episode key, how the episodes combine into the summary name, unit and doc."""
    lines = [
        "| metric | over episodes | summary name | unit | what it is |",
        "|---|---|---|---|---|",
    ]
    for m in metrics:
        how = "per episode only" if m.reduce is None else m.reduce
        summary = "" if m.reduce is None else f"`{m.summary_name}`"
        doc = m.doc.replace("|", "\\|")
        lines.append(f"| `{m.key}` | {how} | {summary} | {m.unit} | {doc} |")
    return "\n".join(lines) + "\n"
